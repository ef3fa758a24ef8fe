/* utah/render.h: rendering a scene into an image, the options that steer it, what a render
 * will model, and the statistics it reports.  Options are zero-default structs. */
#ifndef UTAH_RENDER_H
#define UTAH_RENDER_H
#include "core.h"
#include "image.h"
#include "scene.h"
#include "hw.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef enum ut_mode {
    UT_MODE_DEFAULT = 0,     /* the scene's "render mode", else UT_MODE_FLAT */
    UT_MODE_WIRE, UT_MODE_HIDDEN, UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
    UT_MODE_PHONG, UT_MODE_RAY
} ut_mode;
typedef enum ut_visibility { UT_VIS_DEFAULT = 0, UT_VIS_ZBUFFER, UT_VIS_PAINTER, UT_VIS_BSP }
    ut_visibility;
typedef enum ut_path { UT_PATH_DEFAULT = 0, UT_PATH_FLOAT, UT_PATH_FIXED, UT_PATH_REF } ut_path;
typedef enum ut_filter { UT_FILTER_DEFAULT = 0, UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_TENT5 }
    ut_filter;
typedef enum ut_fb_format { UT_FB_DEFAULT = 0, UT_FB_RGBA8, UT_FB_RGB555, UT_FB_RGB565 }
    ut_fb_format;
typedef enum ut_hw { UT_HW_DEFAULT = 0, UT_HW_NONE, UT_HW_TMS34020, UT_HW_SGI_GTX, UT_HW_I860 }
    ut_hw;
/* phong: specular by the halfway vector, ks (N.H)^n; phong-reflect: by the mirror vector,
 * ks (R.V)^n; hw2: the course's homework-2 formula (docs/rendering.md). */
typedef enum ut_lighting { UT_LIGHTING_DEFAULT = 0, UT_LIGHTING_PHONG, UT_LIGHTING_HW2,
                           UT_LIGHTING_PHONG_REFLECT } ut_lighting;
typedef enum ut_accel { UT_ACCEL_DEFAULT = 0, UT_ACCEL_BVH, UT_ACCEL_GRID, UT_ACCEL_NONE }
    ut_accel;
typedef enum ut_engine { UT_ENGINE_DEFAULT = 0, UT_ENGINE_CPU, UT_ENGINE_CL } ut_engine;

/* Every field: 0 = the documented default (ut_render_opts_resolve fills them in). */
typedef struct ut_render_opts {
    int           width, height;   /* px; 0 -> the scene's size, else 256 x 256 */
    ut_mode       mode;            /* 0 -> the scene's, else flat */
    ut_visibility visibility;      /* 0 -> zbuffer */
    ut_view       view;            /* 0 -> camera if the scene has one, else object */
    ut_path       path;            /* 0 -> float */
    int           subpixel_bits;   /* fixed path; 0 -> 8; outside 4..8 -> UT_ERR_RANGE */
    int           supersample;     /* N x N samples per pixel; 0 -> 1; 1..16 */
    ut_filter     filter;          /* 0 -> box */
    ut_fb_format  fb;              /* 0 -> rgba8 */
    ut_hw         hw;              /* 0 -> none */
    ut_lighting   lighting;        /* 0 -> phong */
    int           zbits;           /* fixed path; 0 -> 24; 16, 24 or 32 */
    bool          dither;
    ut_accel      accel;           /* ray mode; 0 -> bvh */
    bool          spd;             /* SPD timing protocol (ray mode) */
    int           tess;            /* patches: uniform N x N per patch; 0 -> adaptive/8 */
    double        tol;             /* patches: adaptive tolerance, object units; 0 -> auto */
    ut_engine     engine;          /* 0 -> cpu */
    int           cl_device;       /* OpenCL device N + 1 (ut_cl_devices' numbering); 0 ->
                                      UTAH_CL_DEVICE, else the first CPU device */
    int           threads;         /* 0 -> the context's */
    int           depth;           /* ray recursion depth counting the eye ray; 0 -> 5 */
    bool          srgb;            /* (for writers) */
    bool          perspective_color; /* gouraud: perspective-correct colours (default: screen-
                                        linear plane equations, c = Ax + By + C, as Gouraud) */
    bool          depth_cue;       /* hidden/wire: line intensity falls off with depth */
    float         line_offset;     /* hidden: slope factor of the faces' depth offset; 0 -> 1 */
    int           bsp_heuristic;   /* bsp root choice: 0 the lowest-numbered polygon, 1 the
                                      fewest splits among 8 sampled candidates */
    /* Progress: called on the thread that called ut_render, with the fraction done in
     * [0, 1], a few hundred times at most per render.  NULL: none. */
    void        (*progress)(void *user, double fraction);
    void         *progress_user;
} ut_render_opts;

/* *out = *in with every default filled in from the scene (sc may be NULL) and every value
 * checked: an impossible value gives UT_ERR_RANGE naming the field.  in may be NULL. */
ut_status ut_render_opts_resolve(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                                 ut_render_opts *out);
/* The render settings stored in the scene (from .utah "render" statements, NFF resolution),
 * as an opts struct whose unset fields are 0. */
void ut_scene_render_settings(const ut_scene *sc, ut_render_opts *out);

/* Names for the enums, as the CLI spells them ("zbuffer", "flat", ...). */
const char *ut_mode_name(ut_mode m);
const char *ut_visibility_name(ut_visibility v);
const char *ut_path_name(ut_path p);
const char *ut_view_name(ut_view v);
/* Parse a CLI spelling into an enum value; false if unknown. */
bool ut_mode_parse(const char *s, ut_mode *out);
bool ut_visibility_parse(const char *s, ut_visibility *out);
bool ut_path_parse(const char *s, ut_path *out);
bool ut_view_parse(const char *s, ut_view *out);
bool ut_filter_parse(const char *s, ut_filter *out);
bool ut_fb_parse(const char *s, ut_fb_format *out);
bool ut_hw_parse(const char *s, ut_hw *out);
bool ut_lighting_parse(const char *s, ut_lighting *out);
bool ut_accel_parse(const char *s, ut_accel *out);
bool ut_engine_parse(const char *s, ut_engine *out);

/* What a render of a scene with resolved options will model ("model only what a scene
 * needs"): the state and passes it will allocate and run. */
typedef struct ut_render_plan {
    bool   supported;             /* false: this mode/path/engine is not built yet */
    bool   zbuffer;               /* a depth buffer is allocated */
    size_t zbuffer_bytes;
    bool   immediate;             /* one thread, one sample per pixel, box filter, Z-buffer,
                                     C float path, no lines, curves or --hw: rendered into
                                     an RGBA8 image, the triangles are drawn as they are
                                     prepared (no bins) with one full-frame depth buffer.
                                     The plan cannot see the image: zbuffer_bytes is the
                                     bands' figure; ut_render's stats.plan says what ran
                                     (then zbuffer_bytes = width x height floats) */
    size_t sample_buffer_bytes;   /* colour samples (supersampling) */
    bool   lighting;              /* lights are evaluated */
    size_t lights_used;
    bool   secondary_rays;        /* ray mode: reflection/refraction rays are traced */
    bool   shadow_rays;
    bool   opencl;                /* an OpenCL context is created */
    bool   tessellation;          /* patches or primitives are tessellated */
    size_t triangles_in;          /* triangles the rasterizer receives before clipping */
    const char *why_unsupported;  /* when !supported: what is missing */
} ut_render_plan;
ut_status ut_render_plan_make(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                              ut_render_plan *out);

typedef struct ut_render_stats {
    double setup_ms, render_ms;   /* scene preparation (transform, tessellate); rasterize/trace */
    size_t triangles_in, triangles_clipped_away, triangles_culled, triangles_drawn;
    size_t triangles_split;       /* extra triangles the clipper produced */
    size_t corners_reused;        /* raster modes: triangle corners whose transform (and
                                     Gouraud light) came from the corner cache, equal to
                                     an earlier corner bit for bit */
    size_t lines_drawn;           /* wire/hidden: unique edges that survived clipping */
    size_t pixels_shaded, depth_tests, depth_passes;
    size_t bytes_allocated;       /* peak transient memory of the render */
    size_t order_splits;          /* painter/bsp: polygons split to resolve visibility */
    size_t bsp_nodes;             /* bsp: nodes of the tree */
    ut_render_plan plan;
    const char *engine;           /* "cpu" or the OpenCL device that actually ran (owned by
                                     the context) */
    /* --engine cl: program build or binary-cache load (0 when built earlier in this
     * context), host-to-device and device-to-host copies, kernels (ms), and the binary
     * cache: 0 not consulted, 1 hit, 2 miss (built from source, then stored) */
    double cl_build_ms, cl_upload_ms, cl_kernel_ms, cl_download_ms;
    int    cl_cache;
    /* ray mode (docs/rendering.md, "Ray tracing"); setup_ms is the preprocessing (scene
     * flattening, tessellation, accelerator build), render_ms the ray tracing */
    size_t rays_eye, rays_eye_hit;              /* eye rays traced, and those hitting */
    size_t rays_reflect, rays_refract, rays_shadow;
    size_t tests_triangle, tests_sphere, tests_cone;  /* ray-primitive intersection tests */
    size_t tests_quadric;
    size_t accel_node_tests;      /* BVH nodes or grid cells visited */
    size_t accel_nodes;           /* BVH nodes or grid cells */
    size_t accel_bytes;           /* memory of the accelerator */
    double accel_build_ms;        /* accelerator build (part of setup_ms) */
    size_t primitives;            /* traced primitives: triangles, spheres, cones */
    ut_hw_report hw;              /* --hw: the cycle report of the frame (utah/hw.h) */
    /* --path fixed: integer multiplications, additions and table look-ups of the frame
     * (setup, span setup and stepping; docs/rendering.md, "Fixed-point path") */
    size_t fixed_muls, fixed_adds, fixed_lookups;
} ut_render_stats;

/* Render sc into img (RGBA8 or RGBAF32; its size is the render size, and opts->width/height,
 * if set, must match).  opts may be NULL; stats may be NULL.  A mode not built yet gives
 * UT_ERR_UNSUPPORTED and leaves img untouched. */
ut_status ut_render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                    ut_image *img, ut_render_stats *stats);

/* The OpenCL devices --engine cl can use, numbered as --cl-device N and UTAH_CL_DEVICE take
 * them (from 0: platforms in the ICD loader's order, then their devices; the opts field
 * cl_device holds N + 1, so that 0 stays "the default": the first CPU device).  Fills up to
 * cap entries; *n gets the count.  Built without OpenCL, or no platform: UT_ERR_UNSUPPORTED
 * naming what to install. */
typedef struct ut_cl_device_info {
    char name[128], platform[128], version[96], driver[96];
    bool cpu;                     /* CL_DEVICE_TYPE_CPU (the default device kind) */
    bool fp64;                    /* cl_khr_fp64: the float path and the ray kernels need it */
} ut_cl_device_info;
ut_status ut_cl_devices(ut_context *ctx, ut_cl_device_info *out, size_t cap, size_t *n);

#ifdef __cplusplus
}
#endif
#endif
