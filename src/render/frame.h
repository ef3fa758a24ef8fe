/* src/render/frame.h: the frame descriptor and the table of renderers.  ut_render resolves
 * its options once, against the scene and the target's pixel format, into a ut__frame that
 * holds every decision of the render (plan.c): which renderer draws it on which engine, the
 * number path, the visibility method, immediate drawing or bands, the buffers, the
 * interleave of a machine model, the attributes interpolated and the shading.  The renderer
 * then reads the frame, never the options again, and the public plan (stats.plan) is a copy
 * of the frame's decisions as the frame ran.  Never installed. */
#ifndef UT_SRC_RENDER_FRAME_H
#define UT_SRC_RENDER_FRAME_H
#include "../scene/scene_impl.h"
#include "../core/image_impl.h"
#include "../raster/raster.h"

typedef struct ut__frame ut__frame;
struct ut__ray_desc;              /* src/ray/ray.h */

/* A renderer: the kind of frame it draws and its engine; refuse says why it cannot draw
 * resolved options o (NULL: it can); render draws the frame f into img (of f's size and
 * target format), filling the counters of stats it owns and its report.  The table
 * (plan.c) holds the raster paths (float, fixed) and the reference on the CPU, the ray
 * tracer, and the OpenCL engines of the float and fixed rasterizers and of the tracer;
 * volume and radiosity renderers are further rows of the same table. */
typedef struct ut__renderer {
    const char *name;            /* "raster-float", "raster-fixed", "reference", "ray" */
    ut_engine   engine;
    const char *(*refuse)(const ut_render_opts *o);
    ut_status   (*render)(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                          ut_render_stats *stats, ut__report *rep);
} ut__renderer;

/* The per-sample shader of a raster frame (shaders.c). */
typedef enum ut__shader {
    UT__SHADER_NONE = 0,         /* the interpolated colour, or the face's */
    UT__SHADER_PHONG,            /* normal and position interpolated, lit per sample */
    UT__SHADER_TEXTURE           /* unlit or gouraud colour times the texture */
} ut__shader;

struct ut__frame {
    ut_render_opts      o;        /* the resolved options */
    ut_pixel_format     target;   /* RGBA8 or RGBAF32 */
    const ut__renderer *renderer; /* NULL: nothing draws these options (why_unsupported) */
    const char         *why_unsupported;
    /* a raster frame */
    bool            faces;        /* triangles are rasterized (not --mode wire) */
    bool            edges;        /* wire and hidden: the edges, each drawn once */
    bool            appel;        /* hidden --lines appel: no faces drawn; the visible pieces
                                     of the edges found in double (appel.c) */
    bool            order;        /* painter or BSP: visibility by drawing order */
    bool            wbsp;         /* BSP in world space: drawn in the order prepared */
    bool            immediate;    /* triangles drawn as they are prepared (raster.h) */
    bool            textured;     /* a material has a texture, in a mode that samples it */
    bool            corner_cache; /* the vertex front end's cache of transformed corners */
    bool            boxes;        /* triangles boxed as they are emitted (they are binned
                                     in emitted order: no painter, BSP, fixed or wire) */
    bool            fixed_light;  /* the fixed path lights from normals (src/shade/fixed.h) */
    bool            hw;           /* a machine model rides along (src/hw) */
    bool            vertex_colors; /* unlit, and a mesh has vertex colours: attr[0..2] are
                                     the corners' colours (flat triangles repeat theirs) */
    ut__shader      shader;
    ut__raster_desc rd;           /* the rasterizer's description, without the pointers a
                                     frame sets as it runs (shader, output, boxes, tables,
                                     progress, span hook) */
    ut_render_plan  plan;         /* what the frame models (ut__frame_summary) */
};

/* f from options in (resolved here against sc) for a target of format target: every
 * decision, and f->plan.  Options no renderer draws give f->renderer NULL and
 * f->why_unsupported (not an error); impossible values give UT_ERR_RANGE. */
ut_status ut__frame_plan(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                         ut_pixel_format target, ut__frame *f);
/* Re-plan f for bands instead of immediate drawing (when the full-frame depth buffer the
 * immediate rasterizer needs cannot be had), f->plan with it. */
void      ut__frame_bands(ut__frame *f);

/* The renderers' render functions (frame.c, draw.c). */
ut_status ut__render_raster(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep);
/* Does o ask for a region of the frame (ut_render_opts.region not all 0)? */
bool      ut__has_region(const ut_render_opts *o);
/* area_lines.c: --aa area of the lines of wire and hidden appel */
ut_status ut__render_area_lines(ut_context *ctx, const ut_scene *sc, ut__frame *f,
                                ut_image *img, ut_render_stats *stats, ut__report *rep);
ut_status ut__render_reference(ut_context *ctx, const ut_scene *sc, ut__frame *f,
                               ut_image *img, ut_render_stats *stats, ut__report *rep);
ut_status ut__render_ray_cpu(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                             ut_render_stats *stats, ut__report *rep);
/* --mode ray --radiosity (twopass.c): solve f's radiosity, then trace d with the solution
 * as the solved surfaces' diffuse term; the solve's figures into stats->radiosity. */
ut_status ut__render_twopass(ut_context *ctx, const ut_scene *sc, const ut__frame *f,
                             struct ut__ray_desc *d, ut_image *img, ut_render_stats *stats,
                             ut__report *rep);
ut_status ut__render_volume(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep);
ut_status ut__render_ray_cl(ut_context *ctx, const ut_scene *sc, ut__frame *f, ut_image *img,
                            ut_render_stats *stats, ut__report *rep);
#endif
