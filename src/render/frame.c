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
#include "../geom/wbsp.h"
#include <math.h>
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
    d.area = f->o.raster.aa == UT_AA_AREA;
    d.vertex_colors = f->vertex_colors;
    d.visibility = f->o.raster.visibility;
    d.region = f->o.region;        /* a region: the Z-buffer method draws only it (ref.c) */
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
    if (ut__has_region(&f->o)) {        /* only the region's rays (frame.c render) */
        d->full_w = f->o.width;
        d->full_h = f->o.height;
        d->off_x = f->o.region.x0;
        d->off_y = f->o.region.y0;
        d->width = f->o.region.x1 - f->o.region.x0;
        d->height = f->o.region.y1 - f->o.region.y0;
    }
}

ut_status ut__render_ray_cpu(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                             ut_render_stats *stats, ut__report *rep)
{
    ut__ray_desc d;
    ray_desc(f, &d);
    if (f->o.ray.radiosity)
        return ut__render_twopass(ctx, sc, f, &d, img, stats, rep);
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
    d.cl_device = f->o.engine.cl_device;
    if (f->o.engine.kind == UT_ENGINE_CL)
        return ut__cl_render_volume(ctx, sc, &d, img, &stats->volume, rep);
    return ut__volume_render(ctx, sc, &d, img, &stats->volume, rep);
}

/* The framebuffer format: quantise (dither) to 5-5-5 / 5-6-5 and expand back in place; the
 * image's pixel (0, 0) is the frame's (x0, y0), where the dither pattern is anchored. */
static void apply_fb(ut_image *img, const ut_render_opts *o, int x0, int y0)
{
    if (img->format == UT_PIXEL_FORMAT_RGBA8)
        ut__fb_apply_u8(img->data, img->width, img->height, x0, y0, o->fb.format,
                        o->fb.dither);
    else
        ut__fb_apply_f32((float *)(void *)img->data, img->width, img->height, x0, y0,
                         o->fb.format, o->fb.dither);
}

bool ut__has_region(const ut_render_opts *o)
{
    const ut_region *r = &o->region;
    return r->x0 || r->y0 || r->x1 || r->y1;
}

/* A region: inside the frame the caller sized, and the image its size. */
static ut_status request_region(ut_context *ctx, const ut_render_opts *in, const ut_image *img)
{
    const ut_region *r = &in->region;
    if (!in->width || !in->height)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: a region needs opts width and height "
                        "(the whole frame's size)");
    if (r->x0 < 0 || r->y0 < 0 || r->x1 <= r->x0 || r->y1 <= r->y0 || r->x1 > in->width ||
        r->y1 > in->height)
        return ut__fail(ctx, UT_ERR_RANGE, "ut_render: region %d,%d,%d,%d is empty or outside "
                        "the %d x %d frame", r->x0, r->y0, r->x1, r->y1, in->width, in->height);
    if (img->width != r->x1 - r->x0 || img->height != r->y1 - r->y0)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: the image is %d x %d, its region %d x %d",
                        img->width, img->height, r->x1 - r->x0, r->y1 - r->y0);
    return UT_OK;
}

/* The output range (ut_fb_opts.range_lo/hi): colour channels to [lo, hi] of 255, alpha kept;
 * bytes by round(lo + v (hi - lo) / 255) in integers, ties up. */
static void apply_range(ut_image *img, const ut_render_opts *o)
{
    int lo = o->fb.range_lo, hi = o->fb.range_hi;
    size_t n = (size_t)img->width * (size_t)img->height, i;
    int k;
    if (lo == 0 && hi == 255)
        return;
    if (img->format == UT_PIXEL_FORMAT_RGBA8) {
        uint8_t map[256];
        for (i = 0; i < 256; i++)
            map[i] = (uint8_t)((2 * (255 * lo + (int)i * (hi - lo)) + 255) / 510);
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++)
                img->data[4 * i + k] = map[img->data[4 * i + k]];
    } else {
        float *p = (float *)(void *)img->data;
        for (i = 0; i < n; i++)
            for (k = 0; k < 3; k++) {
                float c = p[4 * i + k];
                c = c > 0 ? (c < 1 ? c : 1) : 0;   /* NaN -> 0 */
                p[4 * i + k] = (float)((lo + (double)c * (hi - lo)) / 255);
            }
    }
}

/* The caller's options with the image's size (a size they set must match it). */
static ut_status request(ut_context *ctx, const ut_render_opts *in, const ut_image *img,
                         ut_render_opts *req)
{
    memset(req, 0, sizeof *req);
    if (in)
        *req = *in;
    if (in && ut__has_region(in))
        return request_region(ctx, in, img);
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

static void copy_region(const ut_image *full, const ut_region *r, ut_image *img)
{
    size_t px = ut_image_pixel_size(img->format);
    int y;
    for (y = r->y0; y < r->y1; y++)
        memcpy(img->data + (size_t)(y - r->y0) * img->stride,
               full->data + (size_t)y * full->stride + (size_t)r->x0 * px,
               (size_t)(r->x1 - r->x0) * px);
}

/* The caller's progress callback behind one that keeps the fractions rising (a retry's
 * fractions f are reported as base + (1 - base) f, base the last fraction of the failed run,
 * so the caller still hears from it and can cancel), turns a false return into a cancelled
 * render, and remembers the last fraction. */
typedef struct progress_wrap {
    ut_context *ctx;
    ut_progress user;
    double      base, last;
} progress_wrap;

static bool wrapped_progress(void *u, double f)
{
    progress_wrap *w = u;
    if (w->ctx->cancelled)
        return false;
    f = f >= 1 ? 1 : w->base + (1 - w->base) * f;   /* the end is exactly 1 */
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

/* How far a kept pixel of a region reads its neighbours in the renderer that draws only
 * the region (-1: the renderer draws the whole frame).  The ray tracers' (C and OpenCL)
 * pixel tents reach 1 (tent3) or 2 (tent5) pixels; the raster frame's and the reference
 * path's whole-pixel blurs 1 (blur3) or 2 (blur5), their supersample tents none.  The
 * raster frame (C paths and OpenCL kernels) draws a region through the rasterizers'
 * scissor, except under a machine model (--hw, whose cycle counts are the whole frame's);
 * the reference path with its Z-buffer (not --aa area, scan-line or Warnock). */
static int region_reach(const ut__frame *f)
{
    ut__filter flt = ut__filter_of(f->o.raster.filter);
    ut_visibility vis = f->o.raster.visibility;
    if (f->renderer->render == ut__render_reference && f->o.raster.aa != UT_AA_AREA &&
        vis != UT_VISIBILITY_SCANLINE && vis != UT_VISIBILITY_WARNOCK)
        return flt == UT__FILTER_BLUR5 ? 2 : flt == UT__FILTER_BLUR3 ? 1 : 0;
    if (f->renderer->render == ut__render_ray_cpu || f->renderer->render == ut__render_ray_cl)
        return flt == UT__FILTER_TENT5 ? 2 : flt == UT__FILTER_TENT3 ? 1 : 0;
    if (f->renderer->render == ut__render_raster &&
        (f->o.fb.hw == UT_HW_NONE || f->o.fb.hw == UT_HW_DEFAULT))
        return flt == UT__FILTER_BLUR5 ? 2 : flt == UT__FILTER_BLUR3 ? 1 : 0;
    return -1;
}

/* A region of the frame.  A renderer that draws regions itself draws the region grown by
 * its reach (clamped to the frame, whose borders its filters clamp at too), so that every
 * pixel kept sees the neighbours it sees in the whole frame; the others draw the whole
 * frame.  The kept pixels are then the whole frame's, bit for bit (the framebuffer format
 * is applied afterwards, at their frame positions: render). */
static ut_status render_region(ut_context *ctx, const ut_scene *sc, ut__frame *f,
                               ut_image *img, ut_render_stats *stats, ut__report *rep)
{
    ut_region r = f->o.region, g;
    int reach = region_reach(f);
    ut_image *tmp = NULL;
    ut_status st;
    bool whole = reach < 0;
    g.x0 = whole || r.x0 < reach ? 0 : r.x0 - reach;
    g.y0 = whole || r.y0 < reach ? 0 : r.y0 - reach;
    g.x1 = whole || r.x1 + reach > f->o.width ? f->o.width : r.x1 + reach;
    g.y1 = whole || r.y1 + reach > f->o.height ? f->o.height : r.y1 + reach;
    if (!memcmp(&g, &r, sizeof g))
        return f->renderer->render(ctx, sc, f, img, stats, rep);
    if ((st = ut_image_create(ctx, g.x1 - g.x0, g.y1 - g.y0, img->format, &tmp)) != UT_OK)
        return st;
    if (whole)
        memset(&f->o.region, 0, sizeof f->o.region);     /* the renderer draws it all */
    else
        f->o.region = g;
    st = f->renderer->render(ctx, sc, f, tmp, stats, rep);
    r.x0 -= g.x0;
    r.x1 -= g.x0;
    r.y0 -= g.y0;
    r.y1 -= g.y0;
    if (st == UT_OK)
        copy_region(tmp, &r, img);
    ut_image_free(tmp);
    return st;
}

static ut_status render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                        ut_image *img, ut_render_stats *stats_out);

/* --mode radiosity: solve, then draw the solution's scene in the unlit mode, whose vertex
 * colours the float rasterizer interpolates (plan.c). */
static const char *refuse_radiosity(const ut_render_opts *o)
{
    if (o->raster.path != UT_PATH_FLOAT)
        return "--mode radiosity draws on the float path: drop --path";
    if (o->raster.visibility == UT_VISIBILITY_SCANLINE ||
        o->raster.visibility == UT_VISIBILITY_WARNOCK)
        return "--mode radiosity draws with the Z-buffer: drop --visibility scanline/warnock";
    if (o->engine.kind == UT_ENGINE_CL)
        return "--mode radiosity runs on the CPU: drop --engine cl";
    return NULL;
}

static ut_status render_radiosity(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                                  ut_image *img, ut_render_stats *stats_out)
{
    ut_radiosity *rad = NULL;
    ut_radiosity_stats rs;
    ut_scene *disp = NULL;
    ut_render_opts r = *o;
    const char *why = refuse_radiosity(o);
    ut_status st;
    if (why)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s", why);
    if (!r.radiosity.threads)
        r.radiosity.threads = o->threads;
    if ((st = ut_radiosity_solve(ctx, sc, &r.radiosity, &rad, &rs)) != UT_OK)
        return st;
    st = ut_radiosity_scene(rad, sc, pow(2.0, o->exposure), &disp);
    ut_radiosity_free(rad);
    if (st != UT_OK)
        return st;
    r.mode = UT_MODE_UNLIT;
    st = render(ctx, disp, &r, img, stats_out);
    ut_scene_free(disp);
    if (stats_out)
        stats_out->radiosity = rs;
    return st;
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
    {
        ut_render_opts full;
        if ((st = ut_render_opts_resolve(ctx, sc, &req, &full)) != UT_OK)
            return st;
        if (full.mode != UT_MODE_FLAT && full.mode != UT_MODE_UNLIT &&
            full.mode != UT_MODE_WIRE && full.mode != UT_MODE_HIDDEN &&
            (st = ut__scene_normals(sc)) != UT_OK)    /* the other modes read vertex normals */
            return st;
        if (full.mode == UT_MODE_RADIOSITY)
            return render_radiosity(ctx, sc, &full, img, stats_out);
    }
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
    if (ut__has_region(&f.o))
        st = render_region(ctx, sc, &f, img, &stats, &rep);
    else
        st = f.renderer->render(ctx, sc, &f, img, &stats, &rep);
    if (ctx->cancelled) {
        ut__cancel_reset(ctx);
        if (st == UT_OK)
            st = ut__fail(ctx, UT_ERR_CANCELLED, "ut_render: cancelled by the progress callback "
                          "at %.0f%%", 100 * pw.last);
    }
    if (st == UT_OK)
        apply_range(img, &f.o);
    if (st == UT_OK && f.renderer->render != ut__render_reference)
        apply_fb(img, &f.o, req.region.x0, req.region.y0);   /* src/hw/fmt555.c */
    if (st == UT_OK && pw.user.fn && pw.last < 1)
        (void)pw.user.fn(pw.user.user, 1.0);
    stats.plan = f.plan;          /* the decisions as the frame ran */
    stats.engine = rep.engine ? rep.engine : "cpu";
    stats.setup_ms = rep.setup_ms;
    stats.render_ms = rep.render_ms;
    stats.bytes_allocated = rep.bytes_allocated;
    stats.cl = rep.cl;
    /* a region may well miss every object: only the whole frame's emptiness is news */
    stats.warning = st != UT_OK ? NULL : ut__has_region(&req) ? scene_warning(&f, sc)
                                                               : frame_warning(&f, sc, &stats);
    if (stats_out)
        *stats_out = stats;
    return st;
}

/* The render of ut_render; one that runs out of memory (not cancelled) while the context
 * keeps trees or scratch from earlier renders (the world BSP, the BVH, kept blocks) runs
 * again without them, as a fresh context would run it, its progress fractions still rising
 * across both runs. */
static ut_status render_kept(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                             ut_image *img, ut_render_stats *stats_out)
{
    bool kept = ctx && (ut__wbsp_kept_bytes(ctx) || ut__bvh_kept_bytes(ctx) ||
                        ut__keep_any(ctx));
    bool had = ctx && ut__error_pending(ctx);
    ut_render_opts o;
    progress_wrap rise;
    ut_status st;
    if (!kept)
        return render(ctx, sc, in, img, stats_out);
    if (in)
        o = *in;
    else
        memset(&o, 0, sizeof o);
    memset(&rise, 0, sizeof rise);
    if (o.progress.fn) {
        rise.ctx = ctx;
        rise.user = o.progress;
        o.progress.fn = wrapped_progress;
        o.progress.user = &rise;
    }
    st = render(ctx, sc, &o, img, stats_out);
    if (st == UT_ERR_NOMEM && !ctx->cancelled) {
        ut__wbsp_kept_drop(ctx);
        ut__bvh_kept_drop(ctx);
        (void)ut__keep_drop(ctx);
        if (!had)                    /* a failure unread before this call stays the one read */
            ut__error_drop(ctx);
        rise.base = rise.last;
        st = render(ctx, sc, &o, img, stats_out);
    }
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
        st = render_kept(ctx, sc, in, tmp, stats_out);
        for (y = 0; st == UT_OK && y < img->height; y++)
            memcpy(img->data + (size_t)y * img->stride, tmp->data + (size_t)y * tmp->stride,
                   tmp->stride);
        ut_image_free(tmp);
    } else {
        st = render_kept(ctx, sc, in, img, stats_out);
    }
    if (ctx)
        ut__keep_trim(ctx);          /* a huge scene's scratch is not kept */
    return st;
}
