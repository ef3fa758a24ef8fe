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
    { "ray", UT_MODE_RAY }, { NULL, 0 }
};
static const name_map visibilities[] = {
    { "zbuffer", UT_VIS_ZBUFFER }, { "painter", UT_VIS_PAINTER }, { "bsp", UT_VIS_BSP },
    { NULL, 0 }
};
static const name_map paths[] = {
    { "float", UT_PATH_FLOAT }, { "fixed", UT_PATH_FIXED }, { "ref", UT_PATH_REF }, { NULL, 0 }
};
static const name_map views[] = {
    { "object", UT_VIEW_OBJECT }, { "camera", UT_VIEW_CAMERA }, { NULL, 0 }
};
static const name_map filters[] = {
    { "box", UT_FILTER_BOX }, { "tent3", UT_FILTER_TENT3 }, { "tent5", UT_FILTER_TENT5 },
    { NULL, 0 }
};
static const name_map fbs[] = {
    { "rgba8", UT_FB_RGBA8 }, { "rgb555", UT_FB_RGB555 }, { "rgb565", UT_FB_RGB565 }, { NULL, 0 }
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
        if (!parse(table, s, &v))                       \
            return false;                               \
        *out = (type)v;                                 \
        return true;                                    \
    }
PARSER(ut_mode_parse, ut_mode, modes)
PARSER(ut_visibility_parse, ut_visibility, visibilities)
PARSER(ut_path_parse, ut_path, paths)
PARSER(ut_view_parse, ut_view, views)
PARSER(ut_filter_parse, ut_filter, filters)
PARSER(ut_fb_parse, ut_fb_format, fbs)
PARSER(ut_hw_parse, ut_hw, hws)
PARSER(ut_lighting_parse, ut_lighting, lightings)
PARSER(ut_accel_parse, ut_accel, accels)
PARSER(ut_engine_parse, ut_engine, engines)
#undef PARSER

const char *ut_mode_name(ut_mode m) { return name_of(modes, m); }
const char *ut_visibility_name(ut_visibility v) { return name_of(visibilities, v); }
const char *ut_path_name(ut_path p) { return name_of(paths, p); }
const char *ut_view_name(ut_view v) { return name_of(views, v); }

void ut_scene_render_settings(const ut_scene *sc, ut_render_opts *out)
{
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

ut_status ut_render_opts_resolve(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                                 ut_render_opts *out)
{
    ut_render_opts o, s;
    if (!out)
        return UT_ERR_ARG;
    memset(&o, 0, sizeof o);
    if (in)
        o = *in;
    ut_scene_render_settings(sc, &s);
    /* the caller's fields win; the scene's settings fill the rest; then the defaults */
#define FILL(f) if (!o.f) o.f = s.f
    FILL(mode); FILL(visibility); FILL(view); FILL(path); FILL(subpixel_bits);
    FILL(supersample); FILL(filter); FILL(fb); FILL(hw); FILL(lighting); FILL(zbits);
    FILL(accel); FILL(tess); FILL(engine); FILL(depth); FILL(bsp_heuristic);
    if (!o.dither) o.dither = s.dither;
    if (!(o.tol > 0)) o.tol = s.tol;
#undef FILL
    if (!o.width && !o.height && o.spd)     /* the SPD timing protocol renders 512 x 512 */
        o.width = o.height = 512;
    if (!o.width && !o.height) {
        o.width = s.width;
        o.height = s.height;
    }
    if (o.width < 0 || o.width > 65536)
        return bad(ctx, "width", o.width, "1..65536");
    if (o.height < 0 || o.height > 65536)
        return bad(ctx, "height", o.height, "1..65536");
    if (!o.width && !o.height)
        o.width = o.height = 256;
    else if (!o.width)
        o.width = o.height;
    else if (!o.height)
        o.height = o.width;
    if (!o.mode) o.mode = UT_MODE_FLAT;
    if (!o.visibility) o.visibility = UT_VIS_ZBUFFER;
    if (!o.view) o.view = (sc && sc->has_camera) ? UT_VIEW_CAMERA : UT_VIEW_OBJECT;
    if (!o.path) o.path = UT_PATH_FLOAT;
    if (!o.subpixel_bits) o.subpixel_bits = 8;
    if (!o.supersample) o.supersample = 1;
    if (!o.filter) o.filter = UT_FILTER_BOX;
    if (!o.fb) o.fb = UT_FB_RGBA8;
    if (!o.hw) o.hw = UT_HW_NONE;
    if (!o.lighting) o.lighting = UT_LIGHTING_PHONG;
    if (!o.zbits) o.zbits = 24;
    if (!o.accel) o.accel = UT_ACCEL_BVH;
    if (!o.engine) o.engine = UT_ENGINE_CPU;
    if (!o.threads) o.threads = ut_context_threads(ctx);
    if (!o.depth) o.depth = 5;
    if ((int)o.mode < 0 || o.mode > UT_MODE_RAY) return bad(ctx, "mode", o.mode, "enum");
    if ((int)o.visibility < 0 || o.visibility > UT_VIS_BSP)
        return bad(ctx, "visibility", o.visibility, "enum");
    if ((int)o.view < 0 || o.view > UT_VIEW_CAMERA) return bad(ctx, "view", o.view, "enum");
    if ((int)o.path < 0 || o.path > UT_PATH_REF) return bad(ctx, "path", o.path, "enum");
    if (o.subpixel_bits < 4 || o.subpixel_bits > 8)
        return bad(ctx, "subpixel_bits", o.subpixel_bits, "4..8");
    if (o.supersample < 1 || o.supersample > 16)
        return bad(ctx, "supersample", o.supersample, "1..16");
    if ((int)o.filter < 0 || o.filter > UT_FILTER_TENT5)
        return bad(ctx, "filter", o.filter, "enum");
    if ((int)o.fb < 0 || o.fb > UT_FB_RGB565) return bad(ctx, "fb", o.fb, "enum");
    if ((int)o.hw < 0 || o.hw > UT_HW_I860) return bad(ctx, "hw", o.hw, "enum");
    if ((int)o.lighting < 0 || o.lighting > UT_LIGHTING_PHONG_REFLECT)
        return bad(ctx, "lighting", o.lighting, "enum");
    if (o.zbits != 16 && o.zbits != 24 && o.zbits != 32)
        return bad(ctx, "zbits", o.zbits, "16, 24 or 32");
    if ((int)o.accel < 0 || o.accel > UT_ACCEL_NONE) return bad(ctx, "accel", o.accel, "enum");
    if ((int)o.engine < 0 || o.engine > UT_ENGINE_CL) return bad(ctx, "engine", o.engine, "enum");
    if (o.threads < 1 || o.threads > 256) return bad(ctx, "threads", o.threads, "1..256");
    if (o.depth < 1 || o.depth > UT__TRACE_DEPTH_MAX) return bad(ctx, "depth", o.depth, "1..64");
    if (o.tess < 0 || o.tess > 1024) return bad(ctx, "tess", o.tess, "1..1024");
    if (o.cl_device < 0) return bad(ctx, "cl_device", o.cl_device, ">= 0");
    if (o.bsp_heuristic < 0 || o.bsp_heuristic > 1)
        return bad(ctx, "bsp_heuristic", o.bsp_heuristic, "0 or 1");
    if (o.tol < 0 || !isfinite(o.tol))
        return ut__fail(ctx, UT_ERR_RANGE, "render option tol = %g must be >= 0", o.tol);
    *out = o;
    return UT_OK;
}
