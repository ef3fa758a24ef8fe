/* src/render/frame.c: ut_render: the options resolved into a frame descriptor for the target
 * image (plan.c), the frame handed to its renderer (the raster frame: draw.c; the reference:
 * ref.c; the ray tracer: src/ray, or its kernels: src/cl), the framebuffer format applied,
 * and the statistics with the frame's decisions as the public plan. */
#include "frame.h"
#include "ref.h"
#include "../hw/hw.h"
#include "../ray/ray.h"
#include "../cl/cl.h"
#include "../volume/volume.h"
#include <string.h>

ut_status ut__render_reference(ut_context *ctx, const ut_scene *sc, ut__frame *f,
                               ut_image *img, ut_render_stats *stats, ut__report *rep)
{
    ut__ref_desc d;
    memset(&d, 0, sizeof d);
    d.width = f->o.width;
    d.height = f->o.height;
    d.ss = f->o.raster.supersample;
    d.filter = ut__filter_of(f->o.raster.filter);
    d.mode = f->o.mode;
    d.view = f->o.view;
    d.lighting = f->o.lighting;
    d.perspective_color = f->o.raster.perspective_color;
    d.tess = f->o.tess.n;
    d.tol = f->o.tess.tol;
    d.threads = f->o.threads;
    d.alpha = f->o.alpha;
    return ut__render_ref(ctx, sc, &d, img, &stats->raster, rep);
}

static void ray_desc(const ut__frame *f, ut__ray_desc *d)
{
    memset(d, 0, sizeof *d);
    d->width = f->o.width;
    d->height = f->o.height;
    d->ss = f->o.raster.supersample;
    d->filter = ut__filter_of(f->o.raster.filter);
    d->spd = f->o.ray.spd;
    d->depth = f->o.ray.depth;
    d->accel = f->o.ray.accel;
    d->tess = f->o.tess.n ? f->o.tess.n : 16;
    d->threads = f->o.threads;
    d->lighting = f->o.lighting;
    d->view = f->o.view;
    d->cl_device = f->o.engine.cl_device;
    d->progress = f->o.progress;
    d->alpha = f->o.alpha;
}

ut_status ut__render_ray_cpu(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                             ut_render_stats *stats, ut__report *rep)
{
    ut__ray_desc d;
    ray_desc(f, &d);
    return ut__render_ray(ctx, sc, &d, img, &stats->ray, rep);
}

ut_status ut__render_ray_cl(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep)
{
    ut__ray_desc d;
    ray_desc(f, &d);
    return ut__cl_render_ray(ctx, sc, &d, img, &stats->ray, rep);
}

ut_status ut__render_volume(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep)
{
    ut__vol_desc d;
    memset(&d, 0, sizeof d);
    d.width = f->o.width;
    d.height = f->o.height;
    d.threads = f->o.threads;
    d.view = f->o.view;
    d.method = f->o.volume.method;
    d.interp = f->o.volume.interp;
    d.step = f->o.volume.step;
    d.has_iso = f->o.volume.has_iso;
    d.iso = f->o.volume.iso;
    d.no_skip = f->o.volume.no_skip;
    d.sobel = f->o.volume.sobel;
    d.gradient_opacity = f->o.volume.gradient_opacity;
    d.ref = f->o.raster.path == UT_PATH_REF;
    d.alpha = f->o.alpha;
    d.progress = f->o.progress;
    return ut__volume_render(ctx, sc, &d, img, &stats->volume, rep);
}

/* The framebuffer format: quantise (dither) to 5-5-5 / 5-6-5 and expand back in place. */
static void apply_fb(ut_image *img, const ut_render_opts *o)
{
    if (img->format == UT_PIXEL_FORMAT_RGBA8)
        ut__fb_apply_u8(img->data, img->width, img->height, o->fb.format, o->fb.dither);
    else
        ut__fb_apply_f32((float *)(void *)img->data, img->width, img->height, o->fb.format,
                         o->fb.dither);
}

/* The caller's options with the image's size (a size they set must match it). */
static ut_status request(ut_context *ctx, const ut_render_opts *in, const ut_image *img,
                         ut_render_opts *req)
{
    memset(req, 0, sizeof *req);
    if (in)
        *req = *in;
    if (req->width && req->width != img->width)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts width %d differs from the image's %d",
                        req->width, img->width);
    if (req->height && req->height != img->height)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts height %d differs from the image's %d",
                        req->height, img->height);
    req->width = img->width;
    req->height = img->height;
    return UT_OK;
}

/* The caller's progress callback behind one that keeps the fractions rising, turns a false
 * return into a cancelled render, and remembers the last fraction. */
typedef struct progress_wrap {
    ut_context *ctx;
    ut_progress user;
    double      last;
} progress_wrap;

static bool wrapped_progress(void *u, double f)
{
    progress_wrap *w = u;
    if (w->ctx->cancelled)
        return false;
    if (!(f > w->last))
        return true;
    w->last = f > 1 ? 1 : f;
    if (!w->user.fn(w->user.user, w->last)) {
        ut__cancel(w->ctx);
        return false;
    }
    return true;
}

/* What the frame drew of the scene but not as asked: curves in a filled mode, textures on
 * analytic primitives in ray mode; or NULL. */
static const char *scene_warning(const ut__frame *f, const ut_scene *sc)
{
    bool filled = f->o.mode != UT_MODE_WIRE && f->o.mode != UT_MODE_HIDDEN;
    size_t i;
    for (i = 0; i < sc->n_objects; i++) {
        const ut__object *o = &sc->objects[i];
        if (filled && o->kind == UT__OBJ_CURVE)
            return "the scene's curves are drawn only by --mode wire and hidden";
        if (f->o.mode == UT_MODE_RAY && o->uv_map != UT__MAP_NONE &&
            (o->kind == UT__OBJ_SPHERE || o->kind == UT__OBJ_CONE ||
             o->kind == UT__OBJ_QUADRIC) && ut__scene_material_texture(sc, o->material))
            return "--mode ray does not sample textures on analytic spheres, cones and "
                   "quadrics: they show their material colour";
    }
    return NULL;
}

/* Why a frame with geometry drew nothing (or what it left out), or NULL. */
static const char *frame_warning(const ut__frame *f, const ut_scene *sc,
                                 const ut_render_stats *s)
{
    const ut_raster_stats *r = &s->raster;
    if (f->o.mode == UT_MODE_VOLUME)
        return s->volume.rays_hit == 0 ? "no eye ray crosses a volume: it is behind the eye or "
                                         "outside the view (try --view object)"
                                       : NULL;
    if (f->o.mode == UT_MODE_RAY)
        return s->ray.primitives > 0 && s->ray.eye > 0 && s->ray.eye_hit == 0
                   ? "no eye ray hit an object: the objects are behind the eye or outside the "
                     "view (try --view object)"
                   : scene_warning(f, sc);
    if (r->triangles_in == 0 || r->pixels_shaded > 0 || r->lines_drawn > 0)
        return scene_warning(f, sc);
    if (r->triangles_clipped_away >= r->triangles_in)
        return "every triangle is outside the view volume (behind the eye, beyond the near or "
               "far plane, or off screen): check the camera, or try --view object";
    return "no triangle covers a pixel sample: the geometry is edge-on to the view or smaller "
           "than a pixel (try --rotate or another view)";
}

static ut_status render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                        ut_image *img, ut_render_stats *stats_out)
{
    progress_wrap pw;
    ut__frame f;
    ut_render_opts req;
    ut_render_stats stats;
    ut__report rep;
    ut_status st;
    if (!ctx || !sc || !img)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: NULL argument");
    if (img->format != UT_PIXEL_FORMAT_RGBA8 && img->format != UT_PIXEL_FORMAT_RGBAF32)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: the target must be RGBA8 or RGBAF32");
    if ((st = request(ctx, in, img, &req)) != UT_OK)
        return st;
    ut__cancel_reset(ctx);
    memset(&pw, 0, sizeof pw);
    if (req.progress.fn) {
        pw.ctx = ctx;
        pw.user = req.progress;
        req.progress.fn = wrapped_progress;
        req.progress.user = &pw;
    }
    if ((st = ut__frame_plan(ctx, sc, &req, img->format, &f)) != UT_OK)
        return st;
    if (!f.renderer)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s", f.why_unsupported);
    memset(&stats, 0, sizeof stats);
    memset(&rep, 0, sizeof rep);
    st = f.renderer->render(ctx, sc, &f, img, &stats, &rep);
    if (ctx->cancelled) {
        ut__cancel_reset(ctx);
        if (st == UT_OK)
            st = ut__fail(ctx, UT_ERR_CANCELLED, "ut_render: cancelled by the progress callback "
                          "at %.0f%%", 100 * pw.last);
    }
    if (st == UT_OK && f.renderer->render != ut__render_reference)
        apply_fb(img, &f.o);      /* the framebuffer format (src/hw/fmt555.c) */
    if (st == UT_OK && pw.user.fn && pw.last < 1)
        (void)pw.user.fn(pw.user.user, 1.0);
    stats.plan = f.plan;          /* the decisions as the frame ran */
    stats.engine = rep.engine ? rep.engine : "cpu";
    stats.setup_ms = rep.setup_ms;
    stats.render_ms = rep.render_ms;
    stats.bytes_allocated = rep.bytes_allocated;
    stats.cl = rep.cl;
    stats.warning = st == UT_OK ? frame_warning(&f, sc, &stats) : NULL;
    if (stats_out)
        *stats_out = stats;
    return st;
}

ut_status ut_render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in, ut_image *img,
                    ut_render_stats *stats_out)
{
    ut_status st;
    if (img && !ut__image_contiguous(img)) {   /* a wrapped image with padded rows */
        ut_image *tmp = NULL;
        int y;
        if ((st = ut_image_create(img->ctx, img->width, img->height, img->format, &tmp)) !=
            UT_OK)
            return st;
        st = render(ctx, sc, in, tmp, stats_out);
        for (y = 0; st == UT_OK && y < img->height; y++)
            memcpy(img->data + (size_t)y * img->stride, tmp->data + (size_t)y * tmp->stride,
                   tmp->stride);
        ut_image_free(tmp);
    } else {
        st = render(ctx, sc, in, img, stats_out);
    }
    if (ctx)
        ut__keep_trim(ctx);          /* a huge scene's scratch is not kept */
    return st;
}
