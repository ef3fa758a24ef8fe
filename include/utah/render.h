/* utah/render.h: rendering a scene into an image, the options that steer it, what a render
 * will model, and the statistics it reports.  Options are zero-default structs. */
#ifndef UTAH_RENDER_H
#define UTAH_RENDER_H
#include "core.h"
#include "image.h"
#include "scene.h"
#include "hw.h"
#include "radiosity.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef enum ut_mode {
    UT_MODE_DEFAULT = 0,     /* the scene's "render mode", else UT_MODE_FLAT */
    UT_MODE_WIRE, UT_MODE_HIDDEN, UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
    UT_MODE_PHONG, UT_MODE_RAY, UT_MODE_VOLUME,
    UT_MODE_RADIOSITY        /* solve (utah/radiosity.h), draw the vertex radiances B / pi unlit,
                                Gouraud-interpolated, on the float path (docs/radiosity.md) */
} ut_mode;
typedef enum ut_visibility {
    UT_VISIBILITY_DEFAULT = 0, UT_VISIBILITY_ZBUFFER, UT_VISIBILITY_PAINTER, UT_VISIBILITY_BSP,
    UT_VISIBILITY_SCANLINE, UT_VISIBILITY_WARNOCK
} ut_visibility;
typedef enum ut_path { UT_PATH_DEFAULT = 0, UT_PATH_FLOAT, UT_PATH_FIXED, UT_PATH_REF } ut_path;
/* samples: the --ss N x N samples and --filter; area: each pixel the exact area of the
 * visible triangle pieces in it (unlit, flat, gouraud; docs/rendering.md) */
typedef enum ut_aa { UT_AA_DEFAULT = 0, UT_AA_SAMPLES, UT_AA_AREA } ut_aa;
/* how a pixel's N x N samples become its colour: box, their mean; tent3 / tent5, their mean
 * weighted by a separable tent over the pixel's own samples, (1 2 1) x (1 2 1) / 16 at N = 3,
 * (1 2 4 2 1) x (1 2 4 2 1) / 100 for tent5 at N = 5, min(i + 1, N - i) per axis at other N
 * (docs/rendering.md, "Resolve filters"); blur3 / blur5, the box mean, then (1 2 1) / 4 or
 * (1 2 4 2 1) / 10 over whole neighbouring pixels */
typedef enum ut_filter {
    UT_FILTER_DEFAULT = 0, UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_TENT5, UT_FILTER_BLUR3,
    UT_FILTER_BLUR5
} ut_filter;
/* the BSP tree's root at each level: the lowest-numbered polygon, or the one of 8 sampled
 * candidates that splits the fewest others */
typedef enum ut_bsp_root { UT_BSP_ROOT_DEFAULT = 0, UT_BSP_ROOT_FIRST, UT_BSP_ROOT_FEWEST_SPLITS }
    ut_bsp_root;
/* where the BSP tree is built: world, once over the world triangles (kept on the context),
 * walked back to front per view, the pieces then clipped and projected; screen, per frame over
 * the projected, clipped triangles (docs/rendering.md, "BSP visibility") */
typedef enum ut_bsp_space { UT_BSP_SPACE_DEFAULT = 0, UT_BSP_SPACE_WORLD, UT_BSP_SPACE_SCREEN }
    ut_bsp_space;
typedef enum ut_fb_format {
    UT_FB_FORMAT_DEFAULT = 0, UT_FB_FORMAT_RGBA8, UT_FB_FORMAT_RGB555, UT_FB_FORMAT_RGB565
} ut_fb_format;
typedef enum ut_hw { UT_HW_DEFAULT = 0, UT_HW_NONE, UT_HW_TMS34020, UT_HW_SGI_GTX, UT_HW_I860 }
    ut_hw;
/* phong: specular by the halfway vector, ks (N.H)^n; phong-reflect: by the mirror vector,
 * ks (R.V)^n; hw2: the course's homework-2 formula (docs/rendering.md). */
typedef enum ut_lighting { UT_LIGHTING_DEFAULT = 0, UT_LIGHTING_PHONG, UT_LIGHTING_HW2,
                           UT_LIGHTING_PHONG_REFLECT } ut_lighting;
typedef enum ut_accel { UT_ACCEL_DEFAULT = 0, UT_ACCEL_BVH, UT_ACCEL_GRID, UT_ACCEL_NONE }
    ut_accel;
typedef enum ut_engine { UT_ENGINE_DEFAULT = 0, UT_ENGINE_CPU, UT_ENGINE_CL } ut_engine;

/* The raster modes' choices. */
typedef struct ut_raster_opts {
    ut_visibility visibility;      /* 0 -> zbuffer */
    ut_path       path;            /* 0 -> float */
    int           supersample;     /* N x N samples per pixel; 0 -> 1; 1..16 */
    ut_filter     filter;          /* resolve of the samples; 0 -> box */
    bool          perspective_color; /* gouraud: perspective-correct colours (default: screen-
                                        linear plane equations, c = Ax + By + C, as Gouraud) */
    ut_bsp_root   bsp_root;        /* 0 -> first (screen space) */
    ut_bsp_space  bsp_space;       /* 0 -> world */
    ut_aa         aa;              /* 0 -> samples */
} ut_raster_opts;
/* The fixed-point path's precision. */
typedef struct ut_fixed_opts {
    int subpixel_bits;             /* 0 -> 8; 4..8 */
    int zbits;                     /* 0 -> 24; 16, 24 or 32 */
} ut_fixed_opts;
/* How --mode hidden removes hidden lines (docs/rendering.md, "Hidden lines"): Appel's
 * quantitative invisibility, in double, giving exact visible segments; or a Z-buffer of the
 * faces that the lines are depth-tested against, pixel by pixel. */
typedef enum ut_line_method {
    UT_LINES_DEFAULT = 0,          /* appel */
    UT_LINES_APPEL,
    UT_LINES_ZBUFFER
} ut_line_method;
/* The line modes (wire, hidden). */
typedef struct ut_line_opts {
    bool  depth_cue;               /* line intensity falls off with depth */
    float offset;                  /* hidden zbuffer: slope factor of the faces' depth offset;
                                      0 -> 1 */
    ut_line_method method;         /* hidden: 0 -> appel */
} ut_line_opts;
/* The framebuffer the image is quantised to, and the hardware whose drawing is modelled. */
typedef struct ut_fb_opts {
    ut_fb_format format;           /* 0 -> rgba8 */
    bool         dither;           /* ordered 4 x 4 dither before a 5-bit quantisation */
    ut_hw        hw;               /* 0 -> none */
    /* The output range in 8-bit levels: each colour channel c (alpha kept) becomes
     * (lo + clamp(c, 0, 1) (hi - lo)) / 255, on an RGBA8 target round(lo + v (hi - lo) / 255)
     * of the byte v the render gives, before the framebuffer format; the course's "better
     * results" range is 32, 230.  Both 0 -> 0, 255 (no mapping); hi 0 -> 255;
     * 0 <= lo < hi <= 255. */
    int          range_lo, range_hi;
} ut_fb_opts;
/* The ray tracer's choices. */
typedef struct ut_ray_opts {
    ut_accel accel;                /* 0 -> bvh */
    int      depth;                /* recursion depth counting the eye ray; 0 -> 5; 1..64 */
    bool     spd;                  /* the SPD timing protocol */
    bool     radiosity;            /* the two-pass method (docs/radiosity.md): solve the
                                      meshes' radiosity with ut_render_opts.radiosity first;
                                      their diffuse and ambient terms are then the solution's
                                      interpolated radiance B / pi; CPU engine, float path */
} ut_ray_opts;
/* Tessellation of patches (and of the raster modes' spheres and cones: fixed). */
typedef struct ut_render_tess_opts {
    int    n;                      /* uniform N x N per patch; 0 -> adaptive (raster) / 16 (ray) */
    double tol;                    /* adaptive tolerance, object units; 0 -> auto */
} ut_render_tess_opts;
/* Where the render runs. */
typedef struct ut_engine_opts {
    ut_engine kind;                /* 0 -> cpu */
    int       cl_device;           /* OpenCL device N + 1 (ut_cl_devices' numbering); 0 -> the
                                      context's (ut_context_desc.cl_device) */
} ut_engine_opts;
/* --mode volume (docs/volume.md): how a ray turns samples into a colour, the
 * reconstruction filter, the step along the ray, the isovalue. */
typedef enum ut_volume_method {
    UT_VOLUME_DEFAULT = 0, UT_VOLUME_COMPOSITE, UT_VOLUME_MIP, UT_VOLUME_MINIP,
    UT_VOLUME_AVERAGE, UT_VOLUME_ISO, UT_VOLUME_SPLAT
} ut_volume_method;
typedef enum ut_volume_interp {
    UT_INTERP_DEFAULT = 0, UT_INTERP_NEAREST, UT_INTERP_TRILINEAR, UT_INTERP_TRICUBIC
} ut_volume_interp;
typedef struct ut_volume_opts {
    ut_volume_method method;       /* 0 -> composite */
    ut_volume_interp interp;       /* 0 -> trilinear */
    double           step;         /* samples apart along a ray, in voxels of the finest
                                      spacing; 0 -> 0.5; 1/64..16 (--path ref: 1/16 or finer) */
    bool             has_iso;      /* iso holds the isovalue (else the middle of the range) */
    double           iso;
    bool             no_skip;      /* no empty-space skipping (the image is the same) */
    bool             sobel;        /* gradients by the 3D Sobel operator (default: central
                                      differences) */
    bool             gradient_opacity;  /* composite: opacity scaled by the gradient's size,
                                      full at a change of an eighth of the range a voxel */
} ut_volume_opts;

/* Progress: called on the thread that called ut_render, with the fraction done in [0, 1]
 * (never decreasing, the last call 1 on success), a few hundred times at most per render.
 * Return true to go on, false to cancel: the CPU engines stop within a band, tile or
 * preparation chunk (the OpenCL engines after their current enqueue), ut_render returns
 * UT_ERR_CANCELLED and the image's contents are unspecified.  fn NULL: none. */
typedef struct ut_progress {
    bool (*fn)(void *user, double fraction);
    void  *user;
} ut_progress;

/* Every field: 0 = the documented default (ut_render_opts_resolve fills them in). */
/* A part of the frame in pixels: columns x0 .. x1 - 1, rows y0 .. y1 - 1 (row 0 the top). */
typedef struct ut_region { int x0, y0, x1, y1; } ut_region;

typedef struct ut_render_opts {
    int            width, height;  /* px; both 0 -> the scene's size, else 256 x 256; one
                                      0 -> from the other at the scene's aspect (else 1) */
    ut_mode        mode;           /* 0 -> the scene's, else flat */
    ut_view        view;           /* 0 -> camera if the scene has one, else object */
    ut_lighting    lighting;       /* 0 -> phong */
    int            threads;        /* 0 -> the context's */
    /* Coverage in alpha, for compositing: the background is transparent black, so a pixel's
     * alpha is the fraction of its samples that the scene covers and its colour is
     * premultiplied by it (eye rays that miss count as uncovered; reflections still see the
     * background; under --spd, the fraction of the pixel's four corner rays that hit).
     * false: an opaque background, alpha 1 everywhere.  Not on the OpenCL ray engine
     * (refused). */
    bool           alpha;
    ut_raster_opts raster;
    ut_fixed_opts  fixed;
    ut_line_opts   lines;
    ut_fb_opts     fb;
    ut_ray_opts    ray;
    ut_render_tess_opts tess;
    ut_engine_opts engine;
    ut_progress    progress;
    /* Only this part of the width x height frame, drawn into an image of its size with the
     * same values as those pixels of the whole frame (width and height must then be set:
     * they name the whole frame).  The ray tracers (C and OpenCL) trace only the region's
     * rays; the C raster paths, the reference path's Z-buffer and the OpenCL Z-buffer
     * kernels draw only its rows (the kernels at the frame's width) and pixels; --aa area,
     * scan-line and Warnock visibility and --hw models (whose cycle counts are the whole
     * frame's) draw the whole frame into scratch and copy it out.  All 0: the whole frame;
     * outside it or empty: UT_ERR_RANGE naming "region". */
    ut_region      region;
    ut_volume_opts volume;
    ut_radiosity_opts radiosity;   /* --mode radiosity: the solve */
    double         exposure;       /* --mode radiosity: radiosities drawn times 2^exposure */
} ut_render_opts;

/* The lines of a wire or hidden render as vectors (ut_render_lines): each a segment in px
 * of the width x height frame (x right, y down, the frame's corner at 0, 0) in its colour
 * after the depth cue. */
typedef struct ut_line2d {
    double x0, y0, x1, y1;
    float  rgb[3];
} ut_line2d;
typedef struct ut_line_set {
    ut_line2d *lines;             /* allocated on the context: ut_line_set_free */
    size_t     n;
    int        width, height;     /* the frame, px */
    float      background[3];     /* the frame's background colour */
} ut_line_set;
/* The lines ut_render would draw for sc with opts, as vectors: --mode wire (every edge,
 * clipped, ends in float precision as the rasterizer gets them) and --mode hidden with
 * --lines appel (the visible pieces, ends in double).  Other modes, and hidden with --lines
 * zbuffer (whose visibility is decided per pixel), give UT_ERR_UNSUPPORTED saying which
 * work; so do --path ref, --engine cl, --hw, --aa area and a region.  opts may be NULL
 * (the scene's settings).  On failure *out is zeroed. */
ut_status ut_render_lines(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                          ut_line_set *out);
void      ut_line_set_free(ut_context *ctx, ut_line_set *s);     /* NULL-safe; zeroes *s */
/* Write s as SVG 1.1 to path (atomically, as ut_image_write: a temporary renamed at the
 * end, opts->force as there; the format field is ignored): a rect of the background, then
 * each line as <line> with stroke rgb(r,g,b) in 0..255 (round(255 clamp(c))) and width 1,
 * coordinates with %.6f; the same set gives the same bytes. */
ut_status ut_line_set_write_svg(ut_context *ctx, const ut_line_set *s, const char *path,
                                const ut_write_opts *opts);

/* *out = *in with every default filled in from the scene (sc may be NULL) and every value
 * checked: an impossible value gives UT_ERR_RANGE naming the field.  in may be NULL; so may
 * ctx (threads 0 then resolves to 1, and a failure is not recorded). */
ut_status ut_render_opts_resolve(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                                 ut_render_opts *out);
/* The render settings stored in the scene (from .utah "render" statements, NFF resolution),
 * as an opts struct whose unset fields are 0 (all of them for a NULL sc; a NULL out:
 * no-op). */
void ut_scene_render_settings(const ut_scene *sc, ut_render_opts *out);

/* Names for the enums, as the CLI spells them ("zbuffer", "flat", ...). */
const char *ut_mode_name(ut_mode m);
const char *ut_visibility_name(ut_visibility v);
const char *ut_path_name(ut_path p);
const char *ut_view_name(ut_view v);
/* Parse a CLI spelling into an enum value; false (and *out untouched) if unknown or s or
 * out is NULL. */
bool ut_mode_parse(const char *s, ut_mode *out);
bool ut_visibility_parse(const char *s, ut_visibility *out);
bool ut_path_parse(const char *s, ut_path *out);
bool ut_view_parse(const char *s, ut_view *out);
bool ut_filter_parse(const char *s, ut_filter *out);
bool ut_aa_parse(const char *s, ut_aa *out);               /* "samples", "area" */
bool ut_line_method_parse(const char *s, ut_line_method *out);   /* "appel", "zbuffer" */
const char *ut_line_method_name(ut_line_method m);
bool ut_fb_format_parse(const char *s, ut_fb_format *out);
bool ut_bsp_root_parse(const char *s, ut_bsp_root *out);   /* "first", "fewest-splits" */
bool ut_bsp_space_parse(const char *s, ut_bsp_space *out); /* "world", "screen" */
bool ut_hw_parse(const char *s, ut_hw *out);
bool ut_lighting_parse(const char *s, ut_lighting *out);
bool ut_accel_parse(const char *s, ut_accel *out);
bool ut_engine_parse(const char *s, ut_engine *out);
bool ut_volume_method_parse(const char *s, ut_volume_method *out);  /* composite mip ... */
bool ut_volume_interp_parse(const char *s, ut_volume_interp *out);  /* nearest trilinear .. */
const char *ut_volume_method_name(ut_volume_method m);
const char *ut_volume_interp_name(ut_volume_interp m);

/* What a render of a scene with resolved options will model ("model only what a scene
 * needs"): the state and passes it will allocate and run. */
typedef struct ut_render_plan {
    bool   supported;             /* false: this mode/path/engine is not built yet */
    const char *renderer;         /* "raster-float", "raster-fixed", "reference" or "ray" */
    bool   zbuffer;               /* a depth buffer is allocated */
    size_t zbuffer_bytes;
    bool   immediate;             /* one thread, one sample per pixel, box filter, Z-buffer,
                                     C float path, no lines or --hw, into an RGBA8
                                     target: the triangles are drawn as they are prepared
                                     (no bins) with one full-frame depth buffer (then
                                     zbuffer_bytes = width x height floats).  ut_render
                                     falls back to bands when that buffer cannot be had, and
                                     its stats.plan says so */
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
/* The plan of rendering sc with opts (may be NULL) into an image of pixel format target
 * (RGBA8, RGBAF32; 0: RGBA8): what ut_render would model, decided as ut_render decides it. */
ut_status ut_render_plan_make(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                              ut_pixel_format target, ut_render_plan *out);

/* The raster modes' counts (docs/rendering.md). */
typedef struct ut_raster_stats {
    size_t triangles_in;          /* triangles the front end receives before clipping */
    size_t triangles_clipped_away, triangles_culled, triangles_drawn;
    size_t triangles_split;       /* extra triangles the clipper produced */
    size_t corners_reused;        /* triangle corners whose transform (and Gouraud light) came
                                     from the corner cache, equal to an earlier corner bit for
                                     bit */
    size_t lines_drawn;           /* wire/hidden: unique edges that survived clipping (hidden
                                     appel: visible segments) */
    size_t hidden_contour_edges;  /* hidden appel: face edges of nonzero weight (silhouettes
                                     and borders) */
    size_t hidden_intersections;  /* hidden appel: intersection lines of crossing faces */
    size_t hidden_recounts;       /* hidden appel: lines whose carried QI failed its check
                                     and was counted directly piece by piece */
    size_t pixels_shaded, depth_tests, depth_passes;
    size_t order_splits;          /* painter/bsp: polygons split to resolve visibility */
    size_t bsp_nodes;             /* bsp: nodes of the tree */
    size_t bsp_world_builds;      /* bsp in world space: trees built (0 or 1; 0 when over the
                                     split bound, the screen-space tree then drawing) */
    size_t bsp_pieces;            /* bsp in world space: pieces walked */
    size_t bsp_depth;             /* bsp in world space: the tree's depth (nodes, root 1) */
    double bsp_build_ms;          /* bsp in world space: the tree's build time (or the time
                                     to find the kept one equal) */
    size_t bsp_world_reused;      /* bsp in world space: trees taken from the context, kept
                                     from an earlier render of the same world triangles (0 or
                                     1; bsp_world_builds is then 0) */
    /* the fixed path: integer multiplications, additions and table look-ups of the frame
     * (setup, span setup and stepping; docs/rendering.md, "Fixed-point path") */
    size_t fixed_muls, fixed_adds, fixed_lookups;
} ut_raster_stats;
/* The ray tracer's counts (docs/rendering.md, "Ray tracing"). */
typedef struct ut_ray_stats {
    size_t primitives;            /* traced primitives: triangles, spheres, cones, quadrics */
    size_t triangles;             /* of which triangles (patches tessellated, meshes) */
    size_t eye, eye_hit;          /* eye rays traced, and those hitting */
    size_t reflect, refract, shadow;
    size_t tests_triangle, tests_sphere, tests_cone, tests_quadric;  /* intersection tests */
    size_t node_tests;            /* BVH nodes or grid cells visited */
    size_t nodes;                 /* BVH nodes or grid cells */
    size_t accel_bytes;           /* memory of the accelerator */
    double build_ms;              /* accelerator build (part of setup_ms) */
    bool   accel_reused;          /* the BVH was taken from the context, kept from an earlier
                                     render of the same primitive boxes and triangles */
} ut_ray_stats;
/* --engine cl: program build or binary-cache load (0 when built earlier in this context),
 * host-to-device and device-to-host copies, kernels (ms), and the binary cache: 0 not
 * consulted, 1 hit, 2 miss (built from source, then stored). */
typedef struct ut_cl_stats {
    double build_ms, upload_ms, kernel_ms, download_ms;
    int    cache;
} ut_cl_stats;

/* --mode volume's counts. */
typedef struct ut_volume_stats {
    size_t rays, rays_hit;        /* eye rays, and those crossing a volume's box */
    size_t samples;               /* reconstructed samples */
    size_t samples_skipped;       /* sample positions passed over in empty blocks */
    size_t rays_terminated;       /* stopped early at opacity >= 0.99 (composite) */
    size_t blocks, blocks_empty;  /* min/max blocks, and those empty for the frame */
    size_t volume_bytes;          /* the voxels in memory */
    size_t accel_bytes;           /* the min/max blocks */
} ut_volume_stats;

typedef struct ut_render_stats {
    ut_render_plan  plan;         /* what the render modelled */
    const char     *engine;       /* "cpu" or the OpenCL device that ran (owned by the
                                     context) */
    double          setup_ms;     /* scene preparation: transform, tessellate; ray mode: scene
                                     flattening, tessellation, accelerator build */
    double          render_ms;    /* rasterize or trace */
    size_t          bytes_allocated;  /* peak transient memory of the render */
    ut_raster_stats raster;
    ut_ray_stats    ray;
    ut_cl_stats     cl;
    ut_volume_stats volume;
    ut_hw_report    hw;           /* --hw: the cycle report of the frame (utah/hw.h) */
    ut_radiosity_stats radiosity; /* --mode radiosity: the solve */
    /* Why a render of a scene with geometry drew nothing (every triangle clipped away, edge-on
     * or below the sample spacing; no eye ray hit), else what it left out (curves in a filled
     * mode; textures on analytic primitives in ray mode), or NULL.  A static string. */
    const char     *warning;
} ut_render_stats;

/* Render sc into img (RGBA8 or RGBAF32; its size is the render size, and opts->width/height,
 * if set, must match; with opts->region, img is the region's size).  opts may be NULL;
 * stats may be NULL.  A mode not built yet gives UT_ERR_UNSUPPORTED and leaves img
 * untouched. */
ut_status ut_render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *opts,
                    ut_image *img, ut_render_stats *stats);

/* The OpenCL devices --engine cl can use, numbered as --cl-device N and UTAH_CL_DEVICE take
 * them (from 0: platforms in the ICD loader's order, then their devices; the opts field
 * cl_device holds N + 1, so that 0 stays "the default": the first CPU device).  Fills up to
 * cap entries (out may be NULL when cap is 0); *n gets the count.  Built without OpenCL, or
 * no platform: UT_ERR_UNSUPPORTED naming what to install. */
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
