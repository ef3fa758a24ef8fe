/* src/render/plan.c: from options to a frame descriptor (frame.h): the table of renderers
 * and what each refuses, then every decision of a frame, and the public plan, which is the
 * frame's decisions as ut_render_plan reports them ("model only what a scene needs"). */
#include "frame.h"
#include "../hw/hw.h"
#include <string.h>

static bool triangle_mode(ut_mode m)
{
    return m == UT_MODE_UNLIT || m == UT_MODE_FLAT || m == UT_MODE_GOURAUD ||
           m == UT_MODE_PHONG;
}

static bool line_mode(ut_mode m)
{
    return m == UT_MODE_WIRE || m == UT_MODE_HIDDEN;
}

/* the scan-line and Warnock methods (hsr.c) */
static bool hsr_visibility(ut_visibility v)
{
    return v == UT_VISIBILITY_SCANLINE || v == UT_VISIBILITY_WARNOCK;
}

/* drawn from the reference path's double-precision geometry (ref.c): --path ref, --aa area,
 * the scan-line and Warnock methods */
static bool on_reference(const ut_render_opts *o)
{
    return o->mode != UT_MODE_RAY && (o->raster.path == UT_PATH_REF ||
                                      (o->raster.aa == UT_AA_AREA && !line_mode(o->mode)) ||
                                      hsr_visibility(o->raster.visibility));
}

/* The OpenCL engine (src/cl: kernels/zbuf.cl and kernels/ray.cl). */
static const char *refuse_cl(const ut_render_opts *o)
{
    if (!ut_feature_available(UT_FEATURE_OPENCL))
        return "--engine cl needs OpenCL: install ocl-icd-opencl-dev opencl-headers "
               "pocl-opencl-icd and rebuild";
    if (o->fb.hw != UT_HW_NONE)
        return "--hw models run on --engine cpu (their span hooks and interleaves are C)";
    if (o->mode == UT_MODE_VOLUME)
        return o->volume.method == UT_VOLUME_SPLAT ? "--volume splat runs on --engine cpu"
                                                   : NULL;
    if (o->mode == UT_MODE_RAY && o->ray.radiosity)
        return "--mode ray --radiosity runs on --engine cpu (the solve and its lookup are C)";
    if (o->mode == UT_MODE_RAY)
        return o->ray.accel != UT_ACCEL_BVH
                   ? "--engine cl traces a BVH: use --accel bvh (the default) or --engine cpu"
                   : NULL;
    if (!triangle_mode(o->mode))
        return "--engine cl draws triangles (unlit, flat, gouraud, phong) and rays: --mode "
               "wire and hidden draw lines on --engine cpu";
    if (o->raster.path == UT_PATH_REF)
        return "--path ref is the CPU's double-precision oracle: use --engine cpu";
    if (o->raster.aa == UT_AA_AREA)
        return "--aa area is computed in double on the CPU: use --engine cpu";
    if (hsr_visibility(o->raster.visibility))
        return "--visibility scanline and warnock run on the CPU: use --engine cpu";
    return NULL;
}

/* What every renderer refuses. */
static const char *refuse_any(const ut_render_opts *o)
{
    if (o->mode == UT_MODE_RAY && o->fb.hw != UT_HW_NONE)
        return "--hw models raster hardware: use a raster mode, not --mode ray";
    if (o->mode == UT_MODE_RAY && o->raster.aa == UT_AA_AREA)
        return "--aa area is for the raster modes unlit, flat and gouraud: ray mode "
               "anti-aliases with --ss N";
    if (o->ray.radiosity && o->mode != UT_MODE_RAY)
        return "--radiosity is the diffuse term of --mode ray (--mode radiosity draws the "
               "solution with the rasterizer)";
    if (o->ray.radiosity && o->raster.path != UT_PATH_FLOAT)
        return "--mode ray --radiosity traces in double and interpolates the solution: drop "
               "--path";
    if (o->raster.visibility != UT_VISIBILITY_ZBUFFER && o->mode == UT_MODE_HIDDEN)
        return "--mode hidden finds its visible lines itself (--lines appel, or zbuffer: "
               "against a Z-buffer of the faces): use --visibility zbuffer";
    return NULL;
}

static const char *refuse_nothing(const ut_render_opts *o)
{
    (void)o;
    return NULL;
}

/* src/render/ref.c: the double-precision oracle */
static const char *refuse_reference(const ut_render_opts *o)
{
    if (!triangle_mode(o->mode))
        return "--path ref draws --mode unlit, flat, gouraud and phong only: use --path float";
    if (o->raster.visibility != UT_VISIBILITY_ZBUFFER)
        return "--path ref resolves visibility with its Z-buffer only: use --visibility "
               "zbuffer";
    if (o->fb.format > UT_FB_FORMAT_RGBA8 || o->fb.hw != UT_HW_NONE)
        return "--path ref renders plain RGBA: no --fb or --hw";
    return NULL;
}

/* src/render/area.c: exact area coverage */
static const char *refuse_area(const ut_render_opts *o)
{
    if (o->mode != UT_MODE_UNLIT && o->mode != UT_MODE_FLAT && o->mode != UT_MODE_GOURAUD)
        return "--aa area integrates colours that are constant or screen-linear over a "
               "triangle: use --mode unlit, flat or gouraud (or the lines of wire and hidden), "
               "or --ss N for the others";
    if (o->raster.perspective_color)
        return "--aa area integrates screen-linear gouraud colours: drop perspective colours "
               "or use --ss N";
    if (o->raster.path == UT_PATH_FIXED)
        return "--aa area is exact in double: use --path float (the default) or ref";
    if (o->raster.visibility != UT_VISIBILITY_ZBUFFER)
        return "--aa area resolves visibility exactly within each pixel: drop --visibility";
    if (o->raster.supersample != 1 || o->raster.filter != UT_FILTER_BOX)
        return "--aa area integrates each pixel exactly: drop --ss and --filter";
    if (o->fb.format > UT_FB_FORMAT_RGBA8 || o->fb.hw != UT_HW_NONE)
        return "--aa area renders plain RGBA: no --fb or --hw";
    return NULL;
}

/* src/render/area_lines.c: exact area coverage of the lines of wire and hidden appel */
static const char *refuse_area_lines(const ut_render_opts *o)
{
    if (o->mode == UT_MODE_HIDDEN && o->lines.method != UT_LINES_APPEL)
        return "--aa area covers exact vector lines: --lines zbuffer decides visibility per "
               "pixel; use --lines appel (the default) or --ss N with --lines zbuffer";
    if (o->raster.path != UT_PATH_FLOAT)
        return "--aa area of lines is exact in double: use --path float (the default)";
    if (o->raster.supersample != 1 || o->raster.filter != UT_FILTER_BOX)
        return "--aa area integrates each pixel exactly: drop --ss and --filter";
    if (o->fb.format > UT_FB_FORMAT_RGBA8 || o->fb.hw != UT_HW_NONE)
        return "--aa area renders plain RGBA: no --fb or --hw";
    return NULL;
}

/* src/render/hsr.c: scan-line and Warnock visibility */
static const char *refuse_hsr(const ut_render_opts *o)
{
    if (!triangle_mode(o->mode))
        return "--visibility scanline and warnock fill triangles (--mode unlit, flat, gouraud, "
               "phong): wire and hidden use --visibility zbuffer";
    if (o->raster.path == UT_PATH_FIXED)
        return "--visibility scanline and warnock run in double: use --path float (the "
               "default) or ref";
    if (o->fb.format > UT_FB_FORMAT_RGBA8 || o->fb.hw != UT_HW_NONE)
        return "--visibility scanline and warnock render plain RGBA: no --fb or --hw";
    return NULL;
}

/* src/raster/fixed*.c */
static const char *refuse_fixed(const ut_render_opts *o)
{
    if (!triangle_mode(o->mode))
        return "--path fixed draws --mode unlit, flat, gouraud and phong only (wire, hidden "
               "and ray run on the float path): use --path float";
    if (o->raster.perspective_color)
        return "--path fixed interpolates gouraud colours screen-affine only: drop "
               "perspective colours or use --path float";
    if (o->fb.hw == UT_HW_SGI_GTX)
        return "--path fixed runs in bands: no --hw sgi-gtx (its image-engine interleave is "
               "on the float path)";
    return NULL;
}

/* src/volume: the volume ray caster */
static const char *refuse_volume(const ut_render_opts *o)
{
    if (o->fb.hw != UT_HW_NONE || o->fb.format > UT_FB_FORMAT_RGBA8)
        return "--mode volume renders plain RGBA: no --fb or --hw";
    if (o->raster.supersample > 1 || o->raster.filter > UT_FILTER_BOX)
        return "--mode volume casts one ray through each pixel centre: no --ss or --filter";
    if (o->raster.path == UT_PATH_FIXED)
        return "--mode volume has no fixed-point path: use --path float or ref";
    return NULL;
}

static const ut__renderer renderers[] = {
    { "raster-float", UT_ENGINE_CPU, refuse_nothing, ut__render_raster },
    { "raster-float", UT_ENGINE_CL, refuse_nothing, ut__render_raster },
    { "raster-fixed", UT_ENGINE_CPU, refuse_fixed, ut__render_raster },
    { "raster-fixed", UT_ENGINE_CL, refuse_fixed, ut__render_raster },
    { "reference", UT_ENGINE_CPU, refuse_reference, ut__render_reference },
    { "area", UT_ENGINE_CPU, refuse_area, ut__render_reference },
    { "area-lines", UT_ENGINE_CPU, refuse_area_lines, ut__render_area_lines },
    { "scanline", UT_ENGINE_CPU, refuse_hsr, ut__render_reference },
    { "warnock", UT_ENGINE_CPU, refuse_hsr, ut__render_reference },
    { "ray", UT_ENGINE_CPU, refuse_nothing, ut__render_ray_cpu },
    { "ray", UT_ENGINE_CL, refuse_nothing, ut__render_ray_cl },
    { "volume", UT_ENGINE_CPU, refuse_volume, ut__render_volume },
    { "volume", UT_ENGINE_CL, refuse_volume, ut__render_volume },
};

static const char *kind_of(const ut_render_opts *o)
{
    return o->mode == UT_MODE_VOLUME              ? "volume"
           : o->mode == UT_MODE_RAY               ? "ray"
           : o->raster.aa == UT_AA_AREA && line_mode(o->mode) ? "area-lines"
           : o->raster.aa == UT_AA_AREA           ? "area"
           : o->raster.visibility == UT_VISIBILITY_SCANLINE ? "scanline"
           : o->raster.visibility == UT_VISIBILITY_WARNOCK  ? "warnock"
           : o->raster.path == UT_PATH_REF        ? "reference"
           : o->raster.path == UT_PATH_FIXED      ? "raster-fixed"
                                                  : "raster-float";
}

/* The renderer for o and why it cannot draw o (NULL: it can). */
static const ut__renderer *choose(const ut_render_opts *o, const char **why)
{
    const char *kind = kind_of(o);
    size_t i;
    *why = o->engine.kind == UT_ENGINE_CL ? refuse_cl(o) : NULL;
    if (!*why)
        *why = refuse_any(o);
    for (i = 0; i < sizeof renderers / sizeof renderers[0]; i++)
        if (!strcmp(renderers[i].name, kind) && renderers[i].engine == o->engine.kind) {
            if (!*why)
                *why = renderers[i].refuse(o);
            return &renderers[i];
        }
    if (!*why)
        *why = "no renderer draws these options on this engine";
    return NULL;
}

static size_t object_tris(const ut__object *o, int tess)
{
    switch (o->kind) {
    case UT__OBJ_MESH: return o->mesh->n_tris;
    case UT__OBJ_SPHERE: return 2 * 32 * 15;
    case UT__OBJ_CONE: return 2 * 32;
    case UT__OBJ_PATCHES: return 2 * (size_t)tess * (size_t)tess * o->patches.n;
    case UT__OBJ_CURVE: return 0;
    case UT__OBJ_QUADRIC: return o->mesh->n_tris;
    }
    return 0;
}

static bool has_vertex_colors(const ut_scene *sc)
{
    size_t i;
    for (i = 0; sc && i < sc->n_objects; i++)
        if (sc->objects[i].kind == UT__OBJ_MESH && sc->objects[i].mesh &&
            sc->objects[i].mesh->colors)
            return true;
    return false;
}

/* The raster decisions: visibility, lines, attributes, shading and the rasterizer's
 * description. */
static void plan_raster(const ut_scene *sc, ut__frame *f)
{
    const ut_render_opts *o = &f->o;
    ut__raster_desc *rd = &f->rd;
    ut_vec3f bg;
    size_t i;
    bool fixed = o->raster.path == UT_PATH_FIXED;
    f->appel = o->mode == UT_MODE_HIDDEN && o->lines.method == UT_LINES_APPEL;
    f->faces = o->mode != UT_MODE_WIRE && !f->appel;
    f->edges = o->mode == UT_MODE_WIRE || o->mode == UT_MODE_HIDDEN;
    f->order = f->faces && (o->raster.visibility == UT_VISIBILITY_PAINTER ||
                            o->raster.visibility == UT_VISIBILITY_BSP);
    /* hidden draws each face's edges as it goes: its tree stays in screen space */
    f->wbsp = f->order && o->raster.visibility == UT_VISIBILITY_BSP &&
              o->raster.bsp_space != UT_BSP_SPACE_SCREEN && o->mode != UT_MODE_HIDDEN;
    f->corner_cache = !f->textured && !f->edges;
    /* the float rasterizer (either engine) bins the triangles in emitted order: their boxes
     * are made as they are emitted (painter and BSP reorder and split them) */
    f->boxes = !fixed && f->faces && !f->order;
    f->hw = ut__hw_models(o->fb.hw);
    memset(rd, 0, sizeof *rd);
    rd->w = o->width;
    rd->h = o->height;
    rd->ss = o->raster.supersample;
    rd->filter = ut__filter_of(o->raster.filter);
    rd->depth_test = f->faces && o->raster.visibility == UT_VISIBILITY_ZBUFFER;
    rd->tris_depth_only = o->mode == UT_MODE_HIDDEN && !f->appel;
    rd->lines_depth_test = o->mode == UT_MODE_HIDDEN && !f->appel;
    if (o->mode == UT_MODE_HIDDEN && !f->appel) {
        rd->offset_factor = o->lines.offset > 0 ? o->lines.offset : 1.0f;
        rd->offset_units = 4;
    }
    rd->threads = o->threads;
    if (fixed || o->engine.kind == UT_ENGINE_CL) {
        rd->subpixel_bits = o->fixed.subpixel_bits;
        rd->zbits = o->fixed.zbits;
    }
    if (fixed && !f->textured && o->mode != UT_MODE_UNLIT) {
        /* the fixed path lights in integers from the normals the vertex stage passes */
        f->fixed_light = true;
        rd->n_attr = 3;
        rd->fixed_light = o->mode == UT_MODE_FLAT      ? UT__FL_FLAT
                          : o->mode == UT_MODE_GOURAUD ? UT__FL_GOURAUD
                                                       : UT__FL_PHONG;
    } else if (o->mode == UT_MODE_GOURAUD) {
        rd->n_attr = 3;
        rd->color_attr = true;
        rd->interp = o->raster.perspective_color ? UT__INTERP_PERSPECTIVE : UT__INTERP_AFFINE;
    } else if (o->mode == UT_MODE_PHONG) {
        rd->n_attr = 6;
        rd->interp = UT__INTERP_PERSPECTIVE;
        f->shader = UT__SHADER_PHONG;
    } else if (o->mode == UT_MODE_UNLIT && !fixed && !f->textured && has_vertex_colors(sc)) {
        f->vertex_colors = true;         /* a radiosity solution: Gouraud, no lighting */
        rd->n_attr = 3;
        rd->color_attr = true;
        rd->interp = o->raster.perspective_color ? UT__INTERP_PERSPECTIVE : UT__INTERP_AFFINE;
    }
    if (f->textured && o->mode != UT_MODE_FLAT) {   /* uvs, a sampling shader, footprints */
        for (i = 0; i < sc->n_textures; i++)        /* nearest and bilinear need none */
            rd->derivs |= ut__texture_filter(sc->textures[i]) >= UT_TEX_FILTER_TRILINEAR;
        if (o->mode == UT_MODE_UNLIT) {
            rd->n_attr = 2;
            rd->interp = UT__INTERP_PERSPECTIVE;
            f->shader = UT__SHADER_TEXTURE;
        } else if (o->mode == UT_MODE_GOURAUD) {
            rd->n_attr = 6;
            rd->color_attr = false;
            f->shader = UT__SHADER_TEXTURE;
        } else {
            rd->n_attr = 8;
        }
    }
    bg = sc && sc->has_background ? sc->background
                                  : ut_v3f_from_d(ut__v3(20 / 255.0, 92 / 255.0, 192 / 255.0));
    rd->background[0] = o->alpha ? 0 : bg.x;   /* alpha: transparent black, coverage */
    rd->background[1] = o->alpha ? 0 : bg.y;
    rd->background[2] = o->alpha ? 0 : bg.z;
    rd->background[3] = o->alpha ? 0 : 1;
    /* one thread, one sample per pixel into RGBA8, a Z-buffer, the C float path and no
     * lines or machine model: the triangles are drawn as they are prepared */
    f->immediate = rd->depth_test && f->target == UT_PIXEL_FORMAT_RGBA8 && !fixed &&
                   o->engine.kind != UT_ENGINE_CL && o->mode != UT_MODE_HIDDEN && !f->hw &&
                   ut__raster_imm_ok(rd, o->threads);
}

/* The buffers of f->plan from the decisions. */
static void plan_buffers(ut__frame *f)
{
    const ut_render_opts *o = &f->o;
    ut_render_plan *p = &f->plan;
    size_t samples = (size_t)o->raster.supersample * (size_t)o->raster.supersample;
    size_t bands = (size_t)(o->height + 15) / 16, workers;
    workers = (size_t)o->threads < bands ? (size_t)o->threads : bands;
    p->immediate = f->immediate;
    size_t rows = ut__has_region(o) ? (size_t)(o->region.y1 - o->region.y0)
                                    : (size_t)o->height;     /* a region's scissor: its rows */
    p->zbuffer_bytes = !p->zbuffer  ? 0
                       : f->immediate ? (size_t)o->width * rows * sizeof(float)
                                      : (size_t)o->width * 16 * samples * sizeof(float) * workers;
    if (o->mode != UT_MODE_RAY)
        p->sample_buffer_bytes = (size_t)o->width * 16 * samples * 4 * sizeof(float) * workers;
}

/* What a ray frame models: exact (patches are tessellated; shadow rays go to every light,
 * the headlight when there is none; secondary rays only if a material some object uses
 * has ks or T > 0 and the depth allows them). */
static void plan_ray(const ut_scene *sc, ut__frame *f)
{
    const ut_render_opts *o = &f->o;
    ut_render_plan *p = &f->plan;
    size_t i;
    p->tessellation = false;
    p->shadow_rays = sc->n_objects > 0;
    p->sample_buffer_bytes = o->ray.spd ? (size_t)(o->width + 1) * (size_t)(o->height + 1) * 3 *
                                              sizeof(float)
                                        : 0;
    for (i = 0; i < sc->n_objects; i++) {
        int mi = sc->objects[i].material;
        ut_material m = mi >= 0 && (size_t)mi < sc->n_materials ? sc->materials[mi]
                                                                : ut_material_default();
        if (sc->objects[i].kind == UT__OBJ_PATCHES)
            p->tessellation = true;
        if (m.ks > 0 || m.transmit > 0)
            p->secondary_rays = true;
    }
    if (o->ray.depth <= 1)
        p->secondary_rays = false;
}

/* Does the scene hold curves and nothing else? */
static bool only_curves(const ut_scene *sc)
{
    size_t i;
    for (i = 0; i < sc->n_objects; i++)
        if (sc->objects[i].kind != UT__OBJ_CURVE)
            return false;
    return sc->n_objects > 0;
}

ut_status ut__frame_plan(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                         ut_pixel_format target, ut__frame *f)
{
    ut_render_plan *p = &f->plan;
    const ut_render_opts *o = &f->o;
    ut_status st;
    size_t i;
    memset(f, 0, sizeof *f);
    if ((st = ut_render_opts_resolve(ctx, sc, in, &f->o)) != UT_OK)
        return st;
    f->target = target == UT_PIXEL_FORMAT_DEFAULT ? UT_PIXEL_FORMAT_RGBA8 : target;
    f->renderer = choose(o, &f->why_unsupported);
    for (i = 0; sc && i < sc->n_materials; i++)
        f->textured |= ut_scene_material_texture(sc, i) >= 0;
    f->textured &= triangle_mode(o->mode) || o->mode == UT_MODE_RAY;
    if (o->mode != UT_MODE_RAY && o->mode != UT_MODE_VOLUME && !on_reference(o)) {
        plan_raster(sc, f);
        if (f->immediate && ut__test_off(ctx, "immediate"))
            f->immediate = false;
    } else if (o->mode == UT_MODE_UNLIT && o->raster.path != UT_PATH_FIXED && !f->textured &&
               has_vertex_colors(sc)) {
        f->vertex_colors = true;         /* the reference path's unlit radiosity display */
    }
    if (!f->why_unsupported && f->textured && o->engine.kind == UT_ENGINE_CL)
        f->why_unsupported = "--engine cl draws no textures yet: use --engine cpu";
    else if (!f->why_unsupported && f->textured && o->mode != UT_MODE_RAY &&
             o->raster.path == UT_PATH_FIXED)
        f->why_unsupported = "--path fixed draws no textures yet: use --path float";
    else if (!f->why_unsupported && f->textured && hsr_visibility(o->raster.visibility) &&
             o->mode != UT_MODE_RAY)
        f->why_unsupported = "--visibility scanline and warnock do not sample textures: use "
                             "--visibility zbuffer for a textured scene";
    else if (!f->why_unsupported && f->textured && o->mode != UT_MODE_RAY &&
             o->raster.aa == UT_AA_AREA)
        f->why_unsupported = "--aa area does not sample textures: use --ss N for a textured "
                             "scene";
    else if (!f->why_unsupported && f->textured && o->mode != UT_MODE_RAY &&
             o->raster.path == UT_PATH_REF)
        f->why_unsupported = "--path ref does not sample textures: use --path float for a "
                             "textured scene";
    if (!f->why_unsupported && o->alpha && o->mode == UT_MODE_RAY &&
        o->engine.kind == UT_ENGINE_CL)
        f->why_unsupported = "alpha (coverage) is not drawn by the OpenCL ray kernels yet: use "
                             "--engine cpu";
    if (!f->why_unsupported && o->mode == UT_MODE_VOLUME && sc && !sc->n_volumes)
        f->why_unsupported = "--mode volume draws volumes, and the scene holds none (add a "
                             "'volume' or 'field' statement, or load a .nrrd, .nhdr or .mhd)";
    if (!f->why_unsupported && sc && o->mode != UT_MODE_WIRE && o->mode != UT_MODE_HIDDEN &&
        o->mode != UT_MODE_VOLUME && only_curves(sc))
        f->why_unsupported = "the scene holds only curves, which --mode wire and hidden draw "
                             "as lines: a filled mode has nothing to draw";
    if (f->why_unsupported)
        f->renderer = NULL;
    p->supported = f->renderer != NULL;
    p->why_unsupported = f->why_unsupported;
    p->renderer = f->renderer ? f->renderer->name : kind_of(o);
    /* wire needs no depth; painter and BSP draw in order (no Z-buffer) */
    p->zbuffer = o->mode != UT_MODE_RAY && o->mode != UT_MODE_VOLUME && o->mode != UT_MODE_WIRE &&
                 o->raster.visibility == UT_VISIBILITY_ZBUFFER && o->raster.aa != UT_AA_AREA;
    p->lighting = o->mode == UT_MODE_FLAT || o->mode == UT_MODE_GOURAUD ||
                  o->mode == UT_MODE_PHONG || o->mode == UT_MODE_RAY ||
                  (o->mode == UT_MODE_VOLUME && (o->volume.method == UT_VOLUME_COMPOSITE ||
                                                 o->volume.method == UT_VOLUME_ISO ||
                                                 o->volume.method == UT_VOLUME_SPLAT));
    p->lights_used = p->lighting ? (sc && sc->n_lights ? sc->n_lights : 1) : 0;
    p->opencl = o->engine.kind == UT_ENGINE_CL;
    for (i = 0; sc && i < sc->n_objects; i++) {
        if (o->mode != UT_MODE_RAY || sc->objects[i].kind == UT__OBJ_MESH ||
            sc->objects[i].kind == UT__OBJ_PATCHES)   /* ray: spheres, cones analytic */
            p->triangles_in += object_tris(&sc->objects[i], o->tess.n ? o->tess.n
                                           : o->mode == UT_MODE_RAY ? 16 : 8);
        if (sc->objects[i].kind != UT__OBJ_MESH)
            p->tessellation = true;
    }
    if (o->mode == UT_MODE_VOLUME)
        p->triangles_in = 0;
    plan_buffers(f);
    if (o->mode == UT_MODE_VOLUME)
        p->sample_buffer_bytes = 0;
    if (o->mode == UT_MODE_RAY && sc)
        plan_ray(sc, f);
    return UT_OK;
}

void ut__frame_bands(ut__frame *f)
{
    f->immediate = false;
    plan_buffers(f);
}

ut_status ut_render_plan_make(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                              ut_pixel_format target, ut_render_plan *out)
{
    ut__frame f;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!ctx || !sc)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render_plan_make: NULL argument");
    if (target != UT_PIXEL_FORMAT_DEFAULT && target != UT_PIXEL_FORMAT_RGBA8 &&
        target != UT_PIXEL_FORMAT_RGBAF32)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render_plan_make: the target must be RGBA8 or "
                        "RGBAF32");
    {   /* --mode radiosity draws the solution's scene unlit (frame.c) */
        ut_render_opts o;
        if ((st = ut_render_opts_resolve(ctx, sc, opts, &o)) != UT_OK)
            return st;
        if (o.mode == UT_MODE_RADIOSITY)
            o.mode = UT_MODE_UNLIT;
        if ((st = ut__frame_plan(ctx, sc, &o, target, &f)) != UT_OK)
            return st;
    }
    *out = f.plan;
    return UT_OK;
}
