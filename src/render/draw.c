/* src/render/draw.c: a raster frame, as its descriptor says: the camera and the lights,
 * immediate drawing or the whole scene prepared (render_impl.h), painter or BSP order when
 * asked, the machine model's span hook and interleave, then the float or fixed rasterizer
 * on the CPU (src/raster) or on OpenCL (src/cl/cl_raster.c), resolved straight into the
 * image. */
#include "render_impl.h"
#include "../hw/hw.h"
#include "../cl/cl.h"

/* The Z-buffer kernels: the phong shading packed for the device (src/cl/cl.h). */
static ut_status cl_draw(prep *pr, const ut__raster_desc *rd, const ut__rtri *tris, size_t n,
                         float *out, ut__raster_counts *rc, ut__report *rep)
{
    ut__cl_shading sh;
    ut__cl_times t;
    ut_status st;
    bool fixed = pr->o.raster.path == UT_PATH_FIXED;
    memset(&sh, 0, sizeof sh);
    memset(&t, 0, sizeof t);
    if (rd->shade && !fixed) {
        sh.phong = true;
        sh.ortho = pr->ortho;
        sh.eye = pr->eye;
        sh.view_dir = pr->view_dir;
        sh.env = &pr->env;
    }
    st = ut__cl_raster_draw(pr->ctx, pr->o.engine.cl_device, fixed, rd, tris, n, out, rc, &sh,
                            &t, &rep->engine);
    rep->cl.build_ms = t.build_ms;
    rep->cl.upload_ms = t.upload_ms;
    rep->cl.kernel_ms = t.kernel_ms;
    rep->cl.download_ms = t.download_ms;
    rep->cl.cache = t.cache;
    return st;
}

/* Band progress -> the caller's fraction: setup counts as the first 10%. */
static void band_progress(void *user, size_t done, size_t n)
{
    const ut_progress *p = user;
    p->fn(p->user, 0.1 + 0.9 * (double)done / (double)n);
}

/* The full-frame depth buffer of immediate drawing, or, when it cannot be had, f re-planned
 * for bands (*imm NULL). */
static ut_status begin_immediate(ut_context *ctx, ut__frame *f, const ut__raster_desc *rd,
                                 ut__raster_imm **imm)
{
    bool had = ut__error_pending(ctx);
    ut_status st = ut__raster_imm_begin(ctx, rd, imm);
    if (st == UT_ERR_NOMEM) {
        if (!had)
            ut__error_drop(ctx);
        ut__frame_bands(f);
        return UT_OK;
    }
    return st;
}

/* The prepared triangles drawn (or, immediate, the drawing finished): order, machine model,
 * rasterizer. */
static ut_status draw(prep *pr, ut__frame *f, ut__raster_desc *rd, float *out,
                      ut__raster_counts *rc, ut_render_stats *stats, ut__report *rep,
                      ut__rtri **ordered, size_t *n_draw, ut__hw_run **hw)
{
    ut_context *ctx = pr->ctx;
    const ut__rtri *tris = pr->tris;
    ut_status st;
    *n_draw = pr->n_tris;
    if (pr->imm) {                   /* drawn as they were prepared */
        ut__raster_imm_end(ctx, pr->imm, rc);
        pr->imm = NULL;
        *n_draw = pr->n_imm;
        return UT_OK;
    }
    if (f->wbsp && !pr->wbsp_screen) {   /* prepared back to front (wbsp_prep.c) */
        rd->depth_test = false;
        stats->raster.order_splits = pr->counts->bsp_splits;
        stats->raster.bsp_nodes = pr->counts->bsp_nodes;
        stats->raster.bsp_world_builds = pr->counts->bsp_builds;
        stats->raster.bsp_pieces = pr->counts->bsp_pieces;
        stats->raster.bsp_depth = pr->counts->bsp_depth;
        stats->raster.bsp_build_ms = pr->counts->bsp_build_ms;
        stats->raster.bsp_world_reused = pr->counts->bsp_reused;
    } else if (f->order) {           /* visibility by drawing order (src/raster/order.c) */
        ut__order_stats os;
        st = f->o.raster.visibility == UT_VISIBILITY_PAINTER
                 ? ut__order_painter(ctx, pr->tris, pr->n_tris, rd->interp, rd->n_attr,
                                     ordered, n_draw, &os)
                 : ut__order_bsp(ctx, pr->tris, pr->n_tris, rd->interp, rd->n_attr,
                                 f->o.raster.bsp_root == UT_BSP_ROOT_FEWEST_SPLITS, ordered,
                                 n_draw, &os);
        if (st != UT_OK)
            return st;
        tris = *ordered;
        rd->depth_test = false;
        stats->raster.order_splits = os.splits;
        stats->raster.bsp_nodes = os.nodes;
    }
    if ((st = ut__hw_begin(ctx, f->o.fb.hw, f->o.fb.format, rd, hw)) != UT_OK)
        return st;                   /* the span hook, the interleave */
    if (pr->want_boxes && tris == pr->tris && pr->n_boxed == *n_draw)
        rd->boxes = pr->boxes;
    if (f->o.engine.kind == UT_ENGINE_CL)      /* kernels/zbuf.cl (src/cl/cl_raster.c) */
        return cl_draw(pr, rd, tris, *n_draw, out, rc, rep);
    if (f->o.raster.path == UT_PATH_FIXED)     /* integers from the snap (src/raster/fixed*) */
        return ut__raster_draw_fixed(ctx, rd, tris, *n_draw, pr->lines, pr->n_lines, out, rc);
    return ut__raster_draw(ctx, rd, tris, *n_draw, pr->lines, pr->n_lines, out, rc);
}

ut_status ut__render_raster(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep)
{
    prep pr;
    ut__raster_desc rd = f->rd;
    ut__raster_counts rc;
    ut__prep_counts pc;
    phong_env pe;
    ut__lightfx lfx;
    float *out = NULL;
    ut__rtri *ordered = NULL;     /* painter/bsp: pr.tris in drawing order */
    ut__hw_run *hw = NULL;        /* --hw: the cycle model riding along (src/hw) */
    size_t n_draw = 0, i;
    double t0 = ut__now_ms(), t1;
    ut_status st;
    memset(&pr, 0, sizeof pr);
    memset(&lfx, 0, sizeof lfx);
    memset(&rc, 0, sizeof rc);
    memset(&pc, 0, sizeof pc);
    pr.ctx = ctx;
    pr.sc = sc;
    pr.f = f;
    pr.o = f->o;
    pr.counts = &pc;
    pr.textured = f->textured;
    if ((st = ut__prep_camera(&pr)) != UT_OK)
        goto done;
    if (!pr.ortho && rd.depth_test && f->o.raster.path != UT_PATH_FIXED)
        pr.depth_key = pr.cam.hither;            /* the float Z-buffer: -hither / w */
    if (!pr.ortho && f->o.raster.path == UT_PATH_FIXED) {
        rd.z_hither = pr.cam.hither;             /* the fixed setup: Z from 1/w in double */
        rd.z_scale = pr.cam.yon / (pr.cam.yon - pr.cam.hither);
    }
    if (f->fixed_light) {
        /* the fixed path: one time lighting from the normals the vertex stage passes */
        ut_vec3d view = pr.ortho ? ut__v3_scale(pr.view_dir, -1)
                                 : ut__v3_sub(pr.eye, pr.cam.at);
        if ((st = ut__lightfx_build(ctx, &pr.env, pr.cam.at, view, &lfx)) != UT_OK)
            goto done;
        rd.lightfx = &lfx;
    }
    pe.pr = &pr;
    pe.fp_scale = 1.0f / (float)rd.ss;
    rd.shade = f->shader == UT__SHADER_PHONG     ? ut__phong_shade
               : f->shader == UT__SHADER_TEXTURE ? ut__tex_shade
                                                 : NULL;
    rd.shade_user = f->shader != UT__SHADER_NONE ? &pe : NULL;
    /* A region: the rasterizer's scissor, the image its size (frame.c). */
    if (ut__has_region(&f->o)) {
        rd.clip_x0 = f->o.region.x0;
        rd.clip_y0 = f->o.region.y0;
        rd.clip_x1 = f->o.region.x1;
        rd.clip_y1 = f->o.region.y1;
    }
    /* The raster resolves straight into the image: floats for RGBAF32, bytes for RGBA8 (a
     * float buffer only for the blur filters, which need the neighbouring pixels). */
    if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
        out = (float *)(void *)img->data;
    } else if (!ut__filter_blurs(rd.filter)) {
        rd.out_u8 = img->data;
    } else if (!(out = ut__calloc(ctx, (size_t)img->width * (size_t)img->height,
                                  4 * sizeof(float)))) {
        st = ut__nomem(ctx, "the colour buffer");
        goto done;
    }
    if (f->immediate && (st = begin_immediate(ctx, f, &rd, &pr.imm)) != UT_OK)
        goto done;
    pr.want_boxes = f->boxes && !pr.imm;
    if ((st = ut__prep_scene(&pr)) != UT_OK ||
        (f->appel && (st = ut__appel_finish(&pr, &stats->raster)) != UT_OK))
        goto done;
    t1 = ut__now_ms();
    rep->setup_ms = t1 - t0;
    if (f->o.progress.fn && !f->immediate) {
        f->o.progress.fn(f->o.progress.user, 0.1);
        rd.progress = band_progress;
        rd.progress_user = &f->o.progress;
    } else if (f->o.progress.fn) {   /* drawn: the blocks reported their share as they went */
        f->o.progress.fn(f->o.progress.user, 1.0);
    }
    st = draw(&pr, f, &rd, out, &rc, stats, rep, &ordered, &n_draw, &hw);
    if (st == UT_OK && out && img->format == UT_PIXEL_FORMAT_RGBA8) {
        size_t n = (size_t)img->width * (size_t)img->height * 4;
        for (i = 0; i < n; i++)
            img->data[i] = ut__unorm8(out[i]);
    }
    if (st == UT_OK)
        ut__hw_end(hw, ordered ? ordered : pr.tris, n_draw, &rc,
                   f->plan.lighting ? (int)f->plan.lights_used : 0, &stats->hw);
    rep->render_ms = ut__now_ms() - t1;
    stats->raster.triangles_in = pc.triangles_in;
    stats->raster.triangles_clipped_away = pc.clipped_away;
    stats->raster.triangles_culled = pc.culled;
    stats->raster.triangles_split = pc.split;
    stats->raster.corners_reused = pc.corners_reused;
    stats->raster.triangles_drawn = n_draw - rc.tris_degenerate;
    stats->raster.lines_drawn = pr.n_lines;
    stats->raster.pixels_shaded = rc.pixels_shaded;
    stats->raster.depth_tests = rc.depth_tests;
    stats->raster.depth_passes = rc.depth_passes;
    stats->raster.fixed_muls = rc.ops[UT_OPS_MUL];
    stats->raster.fixed_adds = rc.ops[UT_OPS_ADD];
    stats->raster.fixed_lookups = rc.ops[UT_OPS_LOOK];
    rep->bytes_allocated = (out && img->format == UT_PIXEL_FORMAT_RGBA8
                                ? (size_t)img->width * (size_t)img->height * 4 *
                                  sizeof(float) : 0) +
                           rc.scratch_bytes + pr.cap_tris * sizeof *pr.tris +
                           pr.cap_boxes * sizeof *pr.boxes + pr.cap_lines * sizeof *pr.lines +
                           pr.edges.cap * (sizeof(edge_key) + 1) +
                           (ordered ? n_draw * sizeof *ordered : 0);
done:
    ut__raster_imm_end(ctx, pr.imm, NULL);
    ut__hw_free(hw);
    ut__lightfx_free(ctx, &lfx);
    ut__lightenv_free(ctx, &pr.env);
    ut__free(ctx, ordered);
    if (out && img->format != UT_PIXEL_FORMAT_RGBAF32)
        ut__free(ctx, out);
    ut__prep_free(&pr);
    return st;
}
