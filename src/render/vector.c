/* src/render/vector.c: ut_render_lines, the lines of --mode wire and of --mode hidden
 * --lines appel as vectors: the raster frame's front end (prepare.c) without the
 * rasterizer (ut__lines_collect, which --aa area of lines draws from too).  Wire's ends are
 * the float clipper's (as the rasterizer gets them), Appel's pieces are in double. */
#include "render_impl.h"

ut_status ut__vec_add(prep *pr, double x0, double y0, double x1, double y1,
                      const float rgba[4])
{
    ut_line2d *l;
    ut_status st;
    if (!pr->want_vec)
        return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&pr->vec, &pr->cap_vec, pr->n_vec + 1,
                       sizeof *pr->vec)) != UT_OK)
        return st;
    l = &pr->vec[pr->n_vec++];
    l->x0 = x0;
    l->y0 = y0;
    l->x1 = x1;
    l->y1 = y1;
    memcpy(l->rgb, rgba, sizeof l->rgb);
    return UT_OK;
}

static const char *why_not_vectors(const ut_render_opts *o)
{
    if (o->mode != UT_MODE_WIRE && o->mode != UT_MODE_HIDDEN)
        return "vector output (SVG) is for the line modes: --mode wire, or --mode hidden "
               "with --lines appel; render a filled mode to .png, .exr, .ppm or .rgbx";
    if (o->mode == UT_MODE_HIDDEN && o->lines.method != UT_LINES_APPEL)
        return "--lines zbuffer decides visibility per pixel: vector output (SVG) of "
               "--mode hidden needs --lines appel (the default)";
    if (o->raster.path == UT_PATH_REF || o->engine.kind == UT_ENGINE_CL || o->fb.hw != UT_HW_NONE ||
        ut__has_region(o) || o->raster.aa == UT_AA_AREA)
        return "vector output (SVG) is made by the CPU front end of the whole frame: no "
               "--path ref, --engine cl, --hw, --aa area or --region";
    return NULL;
}

ut_status ut__lines_collect(ut_context *ctx, const ut_scene *sc, const ut__frame *f,
                            ut_line2d **lines, size_t *n, ut_raster_stats *rs)
{
    ut__prep_counts pc;
    prep pr;
    ut_status st;
    size_t i;
    *lines = NULL;
    *n = 0;
    memset(&pr, 0, sizeof pr);
    memset(&pc, 0, sizeof pc);
    pr.ctx = ctx;
    pr.sc = sc;
    pr.f = f;
    pr.o = f->o;
    pr.counts = &pc;
    pr.want_vec = true;
    if ((st = ut__prep_camera(&pr)) == UT_OK && (st = ut__prep_scene(&pr)) == UT_OK)
        st = f->appel ? ut__appel_finish(&pr, rs) : UT_OK;
    for (i = 0; i < pr.n_lines && st == UT_OK && !f->appel; i++) {
        const ut__rline *l = &pr.lines[i];
        st = ut__vec_add(&pr, l->x[0], l->y[0], l->x[1], l->y[1], l->rgba);
    }
    rs->triangles_in = pc.triangles_in;
    rs->triangles_clipped_away = pc.clipped_away;
    rs->lines_drawn = pr.n_vec;
    if (st == UT_OK) {
        *lines = pr.vec;
        *n = pr.n_vec;
        pr.vec = NULL;
    }
    ut__lightenv_free(ctx, &pr.env);
    ut__prep_free(&pr);
    return st;
}

ut_status ut_render_lines(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                          ut_line_set *out)
{
    ut__frame f;
    ut_raster_stats rs;
    ut_status st;
    const char *why;
    if (out)
        memset(out, 0, sizeof *out);
    if (!ctx || !sc || !out)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render_lines: NULL argument");
    if ((st = ut__frame_plan(ctx, sc, opts, UT_PIXEL_FORMAT_RGBA8, &f)) != UT_OK)
        return st;
    if ((why = why_not_vectors(&f.o)) != NULL || (why = f.why_unsupported) != NULL)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s", why);
    memset(&rs, 0, sizeof rs);
    if ((st = ut__lines_collect(ctx, sc, &f, &out->lines, &out->n, &rs)) != UT_OK)
        return st;
    out->width = f.o.width;
    out->height = f.o.height;
    memcpy(out->background, f.rd.background, sizeof out->background);
    return UT_OK;
}

void ut_line_set_free(ut_context *ctx, ut_line_set *s)
{
    if (!s)
        return;
    ut__free(ctx, s->lines);
    memset(s, 0, sizeof *s);
}
