/* src/render/opts.c: render options: CLI spellings of the enums, default resolution and range
 * checks (zero means default; an impossible value is UT_ERR_RANGE naming the field). */
#include "../scene/scene_impl.h"
#include "../ray/isect.h"
#include <math.h>
#include <string.h>

typedef struct name_map { const char *name; int value; } name_map;

static const name_map modes[] = {
    { "wire", UT_MODE_WIRE }, { "hidden", UT_MODE_HIDDEN }, { "unlit", UT_MODE_UNLIT },
    { "flat", UT_MODE_FLAT }, { "gouraud", UT_MODE_GOURAUD }, { "phong", UT_MODE_PHONG },
    { "ray", UT_MODE_RAY }, { "volume", UT_MODE_VOLUME }, { "radiosity", UT_MODE_RADIOSITY },
    { NULL, 0 }
};
static const name_map vmethods[] = {
    { "composite", UT_VOLUME_COMPOSITE }, { "mip", UT_VOLUME_MIP }, { "minip", UT_VOLUME_MINIP },
    { "average", UT_VOLUME_AVERAGE }, { "iso", UT_VOLUME_ISO }, { "splat", UT_VOLUME_SPLAT },
    { NULL, 0 }
};
static const name_map vinterps[] = {
    { "nearest", UT_INTERP_NEAREST }, { "trilinear", UT_INTERP_TRILINEAR },
    { "tricubic", UT_INTERP_TRICUBIC }, { NULL, 0 }
};
static const name_map visibilities[] = {
    { "zbuffer", UT_VISIBILITY_ZBUFFER }, { "painter", UT_VISIBILITY_PAINTER },
    { "bsp", UT_VISIBILITY_BSP }, { "scanline", UT_VISIBILITY_SCANLINE },
    { "warnock", UT_VISIBILITY_WARNOCK }, { NULL, 0 }
};
static const name_map paths[] = {
    { "float", UT_PATH_FLOAT }, { "fixed", UT_PATH_FIXED }, { "ref", UT_PATH_REF }, { NULL, 0 }
};
static const name_map views[] = {
    { "object", UT_VIEW_OBJECT }, { "camera", UT_VIEW_CAMERA }, { NULL, 0 }
};
static const name_map filters[] = {
    { "box", UT_FILTER_BOX }, { "tent3", UT_FILTER_TENT3 }, { "tent5", UT_FILTER_TENT5 },
    { "blur3", UT_FILTER_BLUR3 }, { "blur5", UT_FILTER_BLUR5 }, { NULL, 0 }
};
static const name_map aas[] = {
    { "samples", UT_AA_SAMPLES }, { "area", UT_AA_AREA }, { NULL, 0 }
};
static const name_map line_methods[] = {
    { "appel", UT_LINES_APPEL }, { "zbuffer", UT_LINES_ZBUFFER }, { NULL, 0 }
};
static const name_map fbs[] = {
    { "rgba8", UT_FB_FORMAT_RGBA8 }, { "rgb555", UT_FB_FORMAT_RGB555 },
    { "rgb565", UT_FB_FORMAT_RGB565 }, { NULL, 0 }
};
static const name_map bsp_roots[] = {
    { "first", UT_BSP_ROOT_FIRST }, { "fewest-splits", UT_BSP_ROOT_FEWEST_SPLITS }, { NULL, 0 }
};
static const name_map bsp_spaces[] = {
    { "world", UT_BSP_SPACE_WORLD }, { "screen", UT_BSP_SPACE_SCREEN }, { NULL, 0 }
};
static const name_map hws[] = {
    { "none", UT_HW_NONE }, { "tms34020", UT_HW_TMS34020 }, { "sgi-gtx", UT_HW_SGI_GTX },
    { "i860", UT_HW_I860 }, { NULL, 0 }
};
static const name_map lightings[] = {
    { "phong", UT_LIGHTING_PHONG }, { "hw2", UT_LIGHTING_HW2 },
    { "phong-reflect", UT_LIGHTING_PHONG_REFLECT }, { NULL, 0 }
};
static const name_map accels[] = {
    { "bvh", UT_ACCEL_BVH }, { "grid", UT_ACCEL_GRID }, { "none", UT_ACCEL_NONE }, { NULL, 0 }
};
static const name_map engines[] = {
    { "cpu", UT_ENGINE_CPU }, { "cl", UT_ENGINE_CL }, { NULL, 0 }
};

static bool parse(const name_map *m, const char *s, int *out)
{
    for (; s && m->name; m++)
        if (!strcmp(m->name, s)) {
            *out = m->value;
            return true;
        }
    return false;
}

static const char *name_of(const name_map *m, int v)
{
    for (; m->name; m++)
        if (m->value == v)
            return m->name;
    return "default";
}

#define PARSER(fn, type, table)                         \
    bool fn(const char *s, type *out)                   \
    {                                                   \
        int v;                                          \
        if (!s || !out || !parse(table, s, &v))         \
            return false;                               \
        *out = (type)v;                                 \
        return true;                                    \
    }
PARSER(ut_mode_parse, ut_mode, modes)
PARSER(ut_visibility_parse, ut_visibility, visibilities)
PARSER(ut_path_parse, ut_path, paths)
PARSER(ut_view_parse, ut_view, views)
PARSER(ut_filter_parse, ut_filter, filters)
PARSER(ut_fb_format_parse, ut_fb_format, fbs)
PARSER(ut_aa_parse, ut_aa, aas)
PARSER(ut_line_method_parse, ut_line_method, line_methods)
PARSER(ut_bsp_root_parse, ut_bsp_root, bsp_roots)
PARSER(ut_bsp_space_parse, ut_bsp_space, bsp_spaces)
PARSER(ut_hw_parse, ut_hw, hws)
PARSER(ut_lighting_parse, ut_lighting, lightings)
PARSER(ut_accel_parse, ut_accel, accels)
PARSER(ut_engine_parse, ut_engine, engines)
PARSER(ut_volume_method_parse, ut_volume_method, vmethods)
PARSER(ut_volume_interp_parse, ut_volume_interp, vinterps)
#undef PARSER

const char *ut_mode_name(ut_mode m) { return name_of(modes, m); }
const char *ut_visibility_name(ut_visibility v) { return name_of(visibilities, v); }
const char *ut_path_name(ut_path p) { return name_of(paths, p); }
const char *ut_view_name(ut_view v) { return name_of(views, v); }
const char *ut_line_method_name(ut_line_method m) { return name_of(line_methods, m); }
const char *ut_volume_method_name(ut_volume_method m) { return name_of(vmethods, m); }
const char *ut_volume_interp_name(ut_volume_interp m) { return name_of(vinterps, m); }

void ut_scene_render_settings(const ut_scene *sc, ut_render_opts *out)
{
    if (!out)
        return;
    memset(out, 0, sizeof *out);
    if (!sc)
        return;
    *out = sc->settings;
    if (sc->width > 0 && sc->height > 0) {
        out->width = sc->width;
        out->height = sc->height;
    }
}

static ut_status bad(ut_context *ctx, const char *field, long v, const char *allowed)
{
    return ut__fail(ctx, UT_ERR_RANGE, "render option %s = %ld is out of range (%s)", field, v,
                    allowed);
}

/* The volume options: the caller's, else the scene's, else the defaults; then checked. */
static ut_status volume_opts(ut_context *ctx, ut_render_opts *o, const ut_render_opts *s)
{
    ut_volume_opts *v = &o->volume;
    if (!v->method) v->method = s->volume.method;
    if (!v->interp) v->interp = s->volume.interp;
    if (v->step == 0) v->step = s->volume.step;
    if (!v->sobel) v->sobel = s->volume.sobel;
    if (!v->gradient_opacity) v->gradient_opacity = s->volume.gradient_opacity;
    if (!v->has_iso && s->volume.has_iso) {
        v->has_iso = true;
        v->iso = s->volume.iso;
    }
    if (!v->method) v->method = UT_VOLUME_COMPOSITE;
    if (!v->interp) v->interp = UT_INTERP_TRILINEAR;
    if (v->step == 0) v->step = 0.5;
    if ((int)v->method < 0 || v->method > UT_VOLUME_SPLAT)
        return bad(ctx, "volume.method", v->method, "enum");
    if ((int)v->interp < 0 || v->interp > UT_INTERP_TRICUBIC)
        return bad(ctx, "volume.interp", v->interp, "enum");
    if (!(v->step >= 1.0 / 64 && v->step <= 16))
        return ut__fail(ctx, UT_ERR_RANGE, "render option volume.step = %g must be in "
                        "1/64..16 voxels", v->step);
    if (v->has_iso && !isfinite(v->iso))
        return ut__fail(ctx, UT_ERR_RANGE, "render option volume.iso must be finite");
    return UT_OK;
}

ut_status ut_render_opts_resolve(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                                 ut_render_opts *out)
{
    ut_render_opts o, s;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    memset(&o, 0, sizeof o);
    if (in)
        o = *in;
    ut_scene_render_settings(sc, &s);
    /* the caller's fields win; the scene's settings fill the rest; then the defaults */
#define FILL(f) if (!o.f) o.f = s.f
    FILL(mode); FILL(view); FILL(lighting);
    FILL(raster.visibility); FILL(raster.path); FILL(raster.supersample); FILL(raster.filter);
    FILL(raster.bsp_root); FILL(raster.bsp_space); FILL(raster.aa);
    FILL(fixed.subpixel_bits); FILL(fixed.zbits);
    FILL(fb.format); FILL(fb.dither); FILL(fb.hw);
    if (!o.fb.range_lo && !o.fb.range_hi) {
        o.fb.range_lo = s.fb.range_lo;
        o.fb.range_hi = s.fb.range_hi;
    }
    FILL(ray.accel); FILL(ray.depth); FILL(tess.n); FILL(engine.kind);
    if (!(o.tess.tol > 0)) o.tess.tol = s.tess.tol;
#undef FILL
    if (!o.width && !o.height && o.ray.spd)   /* the SPD timing protocol renders 512 x 512 */
        o.width = o.height = 512;
    if (!o.width && !o.height) {
        o.width = s.width;
        o.height = s.height;
    }
    if (o.width < 0 || o.width > 65536)
        return bad(ctx, "width", o.width, "1..65536");
    if (o.height < 0 || o.height > 65536)
        return bad(ctx, "height", o.height, "1..65536");
    /* one side given: the other keeps the scene's aspect (else the square), rounded, >= 1 */
    if (!o.width && !o.height) {
        o.width = o.height = 256;
    } else if (!o.width || !o.height) {
        double aspect = s.width > 0 && s.height > 0 ? (double)s.width / s.height : 1;
        long v = o.width ? lround(o.width / aspect) : lround(o.height * aspect);
        v = v < 1 ? 1 : v > 65536 ? 65536 : v;
        if (!o.width)
            o.width = (int)v;
        else
            o.height = (int)v;
    }
    if (!o.mode) o.mode = UT_MODE_FLAT;
    if (!o.view) o.view = (sc && sc->has_camera) ? UT_VIEW_CAMERA : UT_VIEW_OBJECT;
    if (!o.lighting) o.lighting = UT_LIGHTING_PHONG;
    if (!o.threads) o.threads = ut_context_threads(ctx);
    if (!o.raster.visibility) o.raster.visibility = UT_VISIBILITY_ZBUFFER;
    if (!o.raster.path) o.raster.path = UT_PATH_FLOAT;
    if (!o.raster.supersample) o.raster.supersample = 1;
    if (!o.raster.filter) o.raster.filter = UT_FILTER_BOX;
    if (!o.raster.bsp_root) o.raster.bsp_root = UT_BSP_ROOT_FIRST;
    if (!o.raster.bsp_space) o.raster.bsp_space = UT_BSP_SPACE_WORLD;
    if (!o.raster.aa) o.raster.aa = UT_AA_SAMPLES;
    if (!o.lines.method) o.lines.method = UT_LINES_APPEL;
    if (!o.fixed.subpixel_bits) o.fixed.subpixel_bits = 8;
    if (!o.fixed.zbits) o.fixed.zbits = 24;
    if (!o.fb.format) o.fb.format = UT_FB_FORMAT_RGBA8;
    if (!o.fb.hw) o.fb.hw = UT_HW_NONE;
    if (!o.fb.range_hi) o.fb.range_hi = 255;
    if (!o.ray.accel) o.ray.accel = UT_ACCEL_BVH;
    if (!o.ray.depth) o.ray.depth = 5;
    if (!o.engine.kind) o.engine.kind = UT_ENGINE_CPU;
    if ((int)o.mode < 0 || o.mode > UT_MODE_RADIOSITY) return bad(ctx, "mode", o.mode, "enum");
    if (!isfinite(o.exposure) || fabs(o.exposure) > 64)
        return ut__fail(ctx, UT_ERR_RANGE, "render option exposure = %g must be in -64..64 "
                        "stops", o.exposure);
    if ((st = volume_opts(ctx, &o, &s)) != UT_OK)
        return st;
    if ((int)o.view < 0 || o.view > UT_VIEW_CAMERA) return bad(ctx, "view", o.view, "enum");
    if ((int)o.lighting < 0 || o.lighting > UT_LIGHTING_PHONG_REFLECT)
        return bad(ctx, "lighting", o.lighting, "enum");
    if (o.threads < 1 || o.threads > 256) return bad(ctx, "threads", o.threads, "1..256");
    if ((int)o.raster.visibility < 0 || o.raster.visibility > UT_VISIBILITY_WARNOCK)
        return bad(ctx, "raster.visibility", o.raster.visibility, "enum");
    if ((int)o.raster.path < 0 || o.raster.path > UT_PATH_REF)
        return bad(ctx, "raster.path", o.raster.path, "enum");
    if (o.raster.supersample < 1 || o.raster.supersample > 16)
        return bad(ctx, "raster.supersample", o.raster.supersample, "1..16");
    if ((int)o.raster.filter < 0 || o.raster.filter > UT_FILTER_BLUR5)
        return bad(ctx, "raster.filter", o.raster.filter, "enum");
    if ((int)o.raster.bsp_root < 0 || o.raster.bsp_root > UT_BSP_ROOT_FEWEST_SPLITS)
        return bad(ctx, "raster.bsp_root", o.raster.bsp_root, "enum");
    if ((int)o.raster.bsp_space < 0 || o.raster.bsp_space > UT_BSP_SPACE_SCREEN)
        return bad(ctx, "raster.bsp_space", o.raster.bsp_space, "enum");
    if ((int)o.raster.aa < 0 || o.raster.aa > UT_AA_AREA)
        return bad(ctx, "raster.aa", o.raster.aa, "enum");
    if (o.fixed.subpixel_bits < 4 || o.fixed.subpixel_bits > 8)
        return bad(ctx, "fixed.subpixel_bits", o.fixed.subpixel_bits, "4..8");
    if (o.fixed.zbits != 16 && o.fixed.zbits != 24 && o.fixed.zbits != 32)
        return bad(ctx, "fixed.zbits", o.fixed.zbits, "16, 24 or 32");
    if (!(o.lines.offset >= 0) || !isfinite(o.lines.offset))
        return ut__fail(ctx, UT_ERR_RANGE, "render option lines.offset = %g must be >= 0",
                        (double)o.lines.offset);
    if ((int)o.lines.method < 0 || o.lines.method > UT_LINES_ZBUFFER)
        return bad(ctx, "lines.method", o.lines.method, "enum");
    if ((int)o.fb.format < 0 || o.fb.format > UT_FB_FORMAT_RGB565)
        return bad(ctx, "fb.format", o.fb.format, "enum");
    if ((int)o.fb.hw < 0 || o.fb.hw > UT_HW_I860) return bad(ctx, "fb.hw", o.fb.hw, "enum");
    if (o.fb.range_hi < 1 || o.fb.range_hi > 255)
        return bad(ctx, "fb.range_hi", o.fb.range_hi, "1..255");
    if (o.fb.range_lo < 0 || o.fb.range_lo >= o.fb.range_hi)
        return ut__fail(ctx, UT_ERR_RANGE, "render option fb.range_lo = %d must be in 0..%d "
                        "(below fb.range_hi)", o.fb.range_lo, o.fb.range_hi - 1);
    if ((int)o.ray.accel < 0 || o.ray.accel > UT_ACCEL_NONE)
        return bad(ctx, "ray.accel", o.ray.accel, "enum");
    if (o.ray.depth < 1 || o.ray.depth > UT__TRACE_DEPTH_MAX)
        return bad(ctx, "ray.depth", o.ray.depth, "1..64");
    if (o.tess.n < 0 || o.tess.n > 1024) return bad(ctx, "tess.n", o.tess.n, "1..1024");
    if (o.tess.tol < 0 || !isfinite(o.tess.tol))
        return ut__fail(ctx, UT_ERR_RANGE, "render option tess.tol = %g must be >= 0",
                        o.tess.tol);
    if ((int)o.engine.kind < 0 || o.engine.kind > UT_ENGINE_CL)
        return bad(ctx, "engine.kind", o.engine.kind, "enum");
    if (o.engine.cl_device < 0) return bad(ctx, "engine.cl_device", o.engine.cl_device, ">= 0");
    *out = o;
    return UT_OK;
}
