/* src/render/render_impl.h: the raster frame's front end, shared by its stage files: the
 * camera and the vertex stage (vertex.c: transforms, the corner cache, lighting per face or
 * vertex, clipping, the divide and the viewport), lines (lines.c: the edges of wire and
 * hidden modes, curves), the per-sample shaders (shaders.c) and the preparation of a whole
 * scene, on the pool (prepare.c).  Never installed. */
#ifndef UT_SRC_RENDER_IMPL_H
#define UT_SRC_RENDER_IMPL_H
#include "frame.h"
#include "../core/mat.h"
#include "../geom/geom.h"
#include "../shade/shade.h"
#include <math.h>
#include <string.h>

/* The edges of wire and hidden modes, each world-space edge once (lines.c): an open
 * addressing set of the float bits of its two ends, in order. */
typedef struct edge_key { uint32_t b[6]; } edge_key;
typedef struct edge_set {
    edge_key *keys;
    uint8_t  *used;
    size_t    cap, n;
} edge_set;

/* The corner cache (a post-transform vertex cache, keyed by value).  A corner's world
 * position, transformed normal (raw and unit) and clip-space position are functions of its
 * object-space position and normal, for one object; its Gouraud colour adds the side the
 * face shows and the face colour.  A tessellated surface repeats each vertex in up to six
 * triangles of its triangle soup (an indexed mesh in as many), so a corner equal, bit for
 * bit, to one seen a little earlier takes the stored results: the same bits as computing
 * them again, so the image does not depend on hits.  Direct-mapped, one per worker. */
#define CC_SLOTS 1024
#define CC_BITS 10             /* log2 CC_SLOTS */
typedef struct cc_key {
    const void *tag;            /* the object (its material and transform), one byte on when
                                   the corner has a normal; NULL: the slot is unused */
    uint32_t    b[6];           /* the bits of the object-space position and normal (0
                                   without normals) */
} cc_key;
typedef struct cc_slot {        /* 192 bytes on LP64: three cache lines (the table is
                                   64-aligned) */
    cc_key   key;
    ut_vec3d w, vn, vu;         /* world position, transformed normal, its unit vector */
    float    pos[4];            /* clip space */
    float    xyzw[4];           /* raster x, y, z, 1/w (raster_pos) */
    float    col[2][3], colc[2][3];   /* Gouraud colour of the front (0) and back (1) side,
                                         and the face colour it was lit with */
    uint8_t  outcode;           /* ut__clip_outcode(pos): 6 bits */
    bool     lit[2];
} cc_slot;
#define CC_ALIGN 64

/* The front end's counters (each chunk of the pool keeps its own; summed in order). */
typedef struct ut__prep_counts {
    size_t triangles_in, clipped_away, culled, split, corners_reused;
    size_t bsp_builds, bsp_nodes, bsp_splits, bsp_pieces;    /* world BSP (wbsp_prep.c) */
    size_t bsp_reused, bsp_depth;          /* ... trees taken from the context; tree depth */
    double bsp_build_ms;
} ut__prep_counts;

typedef struct ut__wcap ut__wcap;

typedef struct ut__appel ut__appel;

typedef struct prep {
    ut_context     *ctx;
    const ut_scene *sc;
    const ut__frame *f;
    ut_render_opts  o;           /* f->o */
    ut_camera       cam;
    ut_mat4d        vp;          /* world -> clip */
    ut_vec3d        eye, view_dir;
    bool            ortho;
    double          depth_key;   /* > 0: raster z is the float Z-buffer's key -depth_key / w
                                    (depth_key = hither), else window z (raster_pos) */
    ut_light        headlight;   /* used when the scene has no lights */
    ut__lightenv    env;
    double          cue_near, cue_far;   /* depth cueing range (eye distance) */
    ut__rtri       *tris;
    size_t          n_tris, cap_tris;
    ut__rline      *lines;
    size_t          n_lines, cap_lines;
    edge_set        edges;
    bool            textured;    /* f->textured: emit_tri adds uvs */
    ut__prep_counts *counts;
    bool            fixed_cap;   /* a worker's chunk: tris has a fixed capacity (no allocation
                                    on workers); overflow is flagged and redone serially */
    bool            overflow;
    cc_slot        *cc;          /* the corner cache (CC_SLOTS) of this thread, or NULL */
    bool            want_boxes;  /* the float rasterizer bins tris in this order and the
                                    preparation is serial: make their boxes
                                    (ut__raster_boxes) in blocks while they are hot */
    int32_t        *boxes;       /* 4 per triangle of tris[0 .. n_boxed) */
    size_t          n_boxed, cap_boxes;
    ut__appel      *appel;       /* hidden --lines appel: the screen-space mesh (appel.c) */
    bool            want_vec;    /* ut_render_lines: the lines kept as vectors in vec too */
    ut_line2d      *vec;
    size_t          n_vec, cap_vec;
    ut__raster_imm *imm;         /* immediate drawing: tris holds one block at a time, drawn
                                    and dropped (prepare.c); n_imm counts those drawn */
    size_t          n_imm;
    const ut_vec3f *vcol;        /* the current triangle's three vertex colours (unlit frames
                                    with vertex colours), or NULL: its flat colour */
    ut__wcap       *wcap;        /* world BSP: the vertex stage's triangles captured here in
                                    world space (wbsp_prep.c), or NULL */
    const ut_vec3d *face_w;      /* world BSP: the source triangle of the piece emitted: its
                                    normal and centre decide facing and flat lighting */
    bool            wbsp_screen; /* world BSP over its split bound: the triangles were emitted
                                    in scene order for the screen-space tree */
    bool            vn_raw;      /* world BSP: the corner normals are interpolants of unit
                                    normals, used as they are (not normalised) */
} prep;

/* The phong shader's view of the scene: shared, read-only, used from worker threads. */
typedef struct phong_env {
    const prep     *pr;             /* prim = material index; n_materials means the default */
    float           fp_scale;       /* texture footprint per sample: 1 / supersampling */
} phong_env;

/* Textures (docs/rendering.md, "Textures").  A triangle's prim is its material index (or
 * n_materials: the default); TEX_PRIM marks the ones carrying uv attributes of a textured
 * material (materials number < 2^24, so the bit is free).  Attribute layouts: unlit (u, v);
 * gouraud the lit colour for C = white, then (u', v', q) with u = u'/q: (u/w, v/w, 1/w),
 * screen-linear like the colours (the rasterizer has one interpolation mode per draw), or (u, v, 1)
 * under perspective_color; phong (u, v) after normal and position. */
#define TEX_PRIM 0x80000000u

/* ---- the vertex stage's small functions, inlined into its loops ---- */

static UT__INLINE ut_vec4d clip_of(const prep *pr, ut_vec3d w)
{
    return ut__m4_point4(&pr->vp, w);
}

static UT__INLINE void set_pos_f(float pos[4], ut_vec4d c)
{
    pos[0] = (float)c.x;
    pos[1] = (float)c.y;
    pos[2] = (float)c.z;
    pos[3] = (float)c.w;
}

static UT__INLINE void set_pos(ut__cvert *v, ut_vec4d c)
{
    set_pos_f(v->pos, c);
}

/* Raster x, y, z and 1/w of clip-space pos (xyzw[4]). */
static UT__INLINE void raster_pos(const prep *pr, const float pos[4], float xyzw[4])
{
    float iw = 1.0f / pos[3];
    xyzw[0] = (pos[0] * iw + 1.0f) * 0.5f * (float)pr->o.width;
    xyzw[1] = (1.0f - pos[1] * iw) * 0.5f * (float)pr->o.height;
    /* the key is formed from w alone, in double: clip-space z of a far vertex has lost the
     * hither offset to float rounding (z_clip = w - 2 hither when yon >> hither) */
    xyzw[2] = pr->depth_key > 0 ? (float)(-pr->depth_key * (double)iw)
                                : pos[2] * iw * 0.5f + 0.5f;
    xyzw[3] = iw;
}

/* The raster vertex of c: its position as raster_pos gives it (xyzw, when not NULL, holds
 * that already) and its attributes. */
static UT__INLINE void to_raster(const prep *pr, const ut__cvert *c, const float *xyzw,
                                 ut__rvert *r, int n_attr)
{
    float p[4];
    int k;
    if (!xyzw) {
        raster_pos(pr, c->pos, p);
        xyzw = p;
    }
    r->x = xyzw[0];
    r->y = xyzw[1];
    r->z = xyzw[2];
    r->inv_w = xyzw[3];
    memset(r->a, 0, sizeof r->a);       /* a fixed size: a few stores, no loop */
    for (k = 0; k < n_attr; k++)
        r->a[k] = c->attr[k];
}

/* The unit vector from p to the eye (orthographic: against the view direction). */
static UT__INLINE ut_vec3d to_eye(const prep *pr, ut_vec3d p)
{
    return pr->ortho ? ut__v3_scale(pr->view_dir, -1)
                     : ut__v3_normalize(ut__v3_sub(pr->eye, p));
}

/* ---- the stages ---- */

/* vertex.c: the camera, the lights as records and the depth-cue range into pr. */
ut_status ut__prep_camera(prep *pr);
/* vertex.c: triangles [a, b) of object o (a mesh's own, or those of its tessellation t)
 * through the vertex stage into pr->tris; box: the uv map's box (ut__map_box), or NULL. */
ut_status ut__prep_range(prep *pr, const ut__object *o, const ut__tess *t, size_t a, size_t b,
                         const ut_vec3d *box);
/* vertex.c: one world triangle through the vertex stage (facing, lighting, clipping,
 * projection) into pr->tris, with pr->vcol as its vertex colours. */
ut_status ut__emit_world_tri(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn, int material,
                             const double *m, ut_vec3f front, ut_vec3f back, const ut_vec2f *uv);
/* wbsp_prep.c: the capture begun (pr->wcap); a triangle captured; the tree built over the
 * captured triangles and its pieces emitted back to front (the capture freed); the capture
 * freed. */
ut_status ut__wcap_begin(prep *pr);
ut_status ut__wcap_add(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn, int material,
                       const double *m, ut_vec3f front, ut_vec3f back, const ut_vec2f *uv);
ut_status ut__wcap_finish(prep *pr);
void      ut__wcap_free(prep *pr);
/* vertex.c: the object-space box a uv map is taken over; false when no map applies. */
bool      ut__map_box(const prep *pr, const ut__object *o, const ut__tess *t, ut_vec3d box[2]);
/* lines.c: the world segment a-b as a clipped screen line of colour c times shade and the
 * depth cue; the three edges of a world triangle, each world edge once; a curve object. */
ut_status ut__emit_line(prep *pr, ut_vec3d a, ut_vec3d b, ut_vec3f c, float shade);
ut_status ut__emit_edges(prep *pr, const ut_vec3d w[3], ut_vec3f c);
ut_status ut__emit_curve(prep *pr, const ut__object *o);
/* lines.c: the depth cue at world point p (1 without --depth-cue). */
float     ut__line_cue(const prep *pr, ut_vec3d p);
/* appel.c: a world triangle of colour c, and a world segment (a curve's) to draw, into the
 * hidden-line mesh; then the visible pieces as lines (and vectors), counted into rs. */
ut_status ut__appel_add(prep *pr, const ut_vec3d w[3], ut_vec3f c);
ut_status ut__appel_add_line(prep *pr, ut_vec3d p, ut_vec3d q, ut_vec3f c);
ut_status ut__appel_finish(prep *pr, ut_raster_stats *rs);
void      ut__appel_free(prep *pr);
/* vector.c: the lines of frame f (wire, or hidden appel's visible pieces) as vectors in
 * px, in drawing order, into *lines (allocated on ctx, *n of them); rs gets the front end's
 * and Appel's counts. */
ut_status ut__lines_collect(ut_context *ctx, const ut_scene *sc, const ut__frame *f,
                            ut_line2d **lines, size_t *n, ut_raster_stats *rs);
/* area_lines.c: the exact coverage of lines l[0, n) (each a parallelogram one pixel across
 * its major axis, the later on top) in colour over bg into the w x h RGBA floats out;
 * *pixels_shaded counts the pixels some line covers. */
ut_status ut__area_lines_draw(ut_context *ctx, const ut_line2d *l, size_t n, int w, int h,
                              const float bg[4], float *out, size_t *pixels_shaded);
/* vector.c: a line in px of colour rgba into pr->vec when pr->want_vec (else nothing). */
ut_status ut__vec_add(prep *pr, double x0, double y0, double x1, double y1,
                      const float rgba[4]);
/* shaders.c: the per-sample shaders (ut__shade_fn; user a phong_env). */
void      ut__phong_shade(const void *user, const ut__rtri *t, const float *a,
                          const float *dadx, const float *dady, float rgba[4]);
void      ut__tex_shade(const void *user, const ut__rtri *t, const float *a, const float *dadx,
                        const float *dady, float rgba[4]);
/* prepare.c: every object's triangles into pr->tris, in scene order (immediate: drawn as
 * they come); then what pr holds freed or kept for the next frame. */
ut_status ut__prep_scene(prep *pr);
void      ut__prep_free(prep *pr);
#endif
