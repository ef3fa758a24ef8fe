/* src/render/render.c: ut_render: options, the plan (what to model), then the float raster
 * path here — camera, per-object transform + tessellation, lighting in world space (flat: per
 * face, gouraud: per vertex, phong: per sample through a shader), homogeneous clipping,
 * divide and viewport, painter/BSP ordering when asked, raster with supersampling and
 * resolve, framebuffer format and hardware models — or the ray tracer (src/ray), the
 * reference path (ref.c) and the fixed-point raster (src/raster/rast_fixed.c).  OpenCL
 * (issue #7) is refused with a message. */
#include "../scene/scene_impl.h"
#include "../core/image_impl.h"
#include "../core/mat.h"
#include "../geom/geom.h"
#include "../raster/raster.h"
#include "../shade/shade.h"
#include "ref.h"
#include "../hw/hw.h"
#include "../ray/ray.h"
#include "../cl/cl.h"
#include <math.h>
#include <string.h>

static const char *unsupported_reason(const ut_render_opts *o)
{
    if (o->engine.kind == UT_ENGINE_CL) {       /* src/cl: kernels/zbuf.cl and kernels/ray.cl */
        if (!ut_feature_available(UT_FEATURE_OPENCL))
            return "--engine cl needs OpenCL: install ocl-icd-opencl-dev opencl-headers "
                   "pocl-opencl-icd and rebuild";
        if (o->fb.hw != UT_HW_NONE)
            return "--hw models run on --engine cpu (their span hooks and interleaves are C)";
        if (o->mode == UT_MODE_RAY) {
            if (o->ray.accel != UT_ACCEL_BVH)
                return "--engine cl traces a BVH: use --accel bvh (the default) or --engine "
                       "cpu";
        } else if (o->mode != UT_MODE_UNLIT && o->mode != UT_MODE_FLAT &&
                   o->mode != UT_MODE_GOURAUD && o->mode != UT_MODE_PHONG) {
            return "--engine cl draws triangles (unlit, flat, gouraud, phong) and rays: --mode "
                   "wire and hidden draw lines on --engine cpu";
        } else if (o->raster.path == UT_PATH_REF) {
            return "--path ref is the CPU's double-precision oracle: use --engine cpu";
        }
    }
    if (o->mode == UT_MODE_RAY && o->fb.hw != UT_HW_NONE)
        return "--hw models raster hardware: use a raster mode, not --mode ray";
    if (o->raster.visibility != UT_VISIBILITY_ZBUFFER && o->mode == UT_MODE_HIDDEN)
        return "--mode hidden tests its lines against a Z-buffer of the faces: use "
               "--visibility zbuffer";
    if (o->raster.path == UT_PATH_REF) {          /* src/render/ref.c: the double-precision oracle */
        if (o->mode != UT_MODE_UNLIT && o->mode != UT_MODE_FLAT && o->mode != UT_MODE_GOURAUD &&
            o->mode != UT_MODE_PHONG)
            return "--path ref draws --mode unlit, flat, gouraud and phong only: use --path "
                   "float";
        if (o->raster.visibility != UT_VISIBILITY_ZBUFFER)
            return "--path ref resolves visibility with its Z-buffer only: use --visibility "
                   "zbuffer";
        if (o->fb.format > UT_FB_FORMAT_RGBA8 || o->fb.hw != UT_HW_NONE)
            return "--path ref renders plain RGBA: no --fb or --hw";
        return NULL;
    }
    if (o->raster.path == UT_PATH_FIXED) {        /* src/raster/rast_fixed.c */
        if (o->mode != UT_MODE_UNLIT && o->mode != UT_MODE_FLAT && o->mode != UT_MODE_GOURAUD &&
            o->mode != UT_MODE_PHONG)
            return "--path fixed draws --mode unlit, flat, gouraud and phong only (wire, "
                   "hidden and ray are not built on it yet; issue #4): use --path float";
        if (o->raster.perspective_color)
            return "--path fixed interpolates gouraud colours screen-affine only: drop "
                   "perspective colours or use --path float";
        if (o->fb.hw == UT_HW_SGI_GTX)
            return "--path fixed runs in bands: no --hw sgi-gtx (its image-engine interleave "
                   "is on the float path)";
    }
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

static bool has_curves(const ut_scene *sc)
{
    size_t i;
    for (i = 0; i < sc->n_objects; i++)
        if (sc->objects[i].kind == UT__OBJ_CURVE)
            return true;
    return false;
}

/* Options and scene that allow immediate drawing (raster.h), given a Z-buffer: what is
 * left to check is the image (RGBA8, box resolve) in ut__raster_imm_ok. */
static bool immediate_candidate(const ut_render_opts *o, const ut_scene *sc)
{
    return o->threads == 1 && o->raster.supersample == 1 && o->raster.filter == UT_FILTER_BOX &&
           o->raster.path == UT_PATH_FLOAT && o->engine.kind != UT_ENGINE_CL && o->mode != UT_MODE_HIDDEN &&
           !ut__hw_models(o) && !(sc && has_curves(sc));
}

ut_status ut_render_plan_make(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                              ut_render_plan *p)
{
    ut_render_opts o;
    ut_status st;
    size_t i, samples;
    bool raster;
    if (!p)
        return UT_ERR_ARG;
    memset(p, 0, sizeof *p);
    if ((st = ut_render_opts_resolve(ctx, sc, in, &o)) != UT_OK)
        return st;
    p->why_unsupported = unsupported_reason(&o);
    p->supported = p->why_unsupported == NULL;
    raster = o.mode != UT_MODE_RAY;
    samples = (size_t)o.raster.supersample * (size_t)o.raster.supersample;
    /* Wire needs no depth; painter and BSP draw in order (no Z-buffer). */
    p->zbuffer = raster && o.mode != UT_MODE_WIRE && o.raster.visibility == UT_VISIBILITY_ZBUFFER;
    if (p->zbuffer)   /* per worker band: 16 rows of samples */
        p->zbuffer_bytes = (size_t)o.width * 16 * samples * sizeof(float) *
                           (size_t)(o.threads < (o.height + 15) / 16 ? o.threads
                                                                      : (o.height + 15) / 16);
    p->immediate = p->zbuffer && immediate_candidate(&o, sc);   /* the image unseen */
    if (raster)
        p->sample_buffer_bytes = (size_t)o.width * 16 * samples * 4 * sizeof(float) *
                                 (size_t)(o.threads < (o.height + 15) / 16 ? o.threads
                                                                          : (o.height + 15) / 16);
    p->lighting = o.mode == UT_MODE_FLAT || o.mode == UT_MODE_GOURAUD ||
                  o.mode == UT_MODE_PHONG || o.mode == UT_MODE_RAY;
    p->lights_used = p->lighting ? (sc && sc->n_lights ? sc->n_lights : 1) : 0;
    p->opencl = o.engine.kind == UT_ENGINE_CL;
    if (sc)
        for (i = 0; i < sc->n_objects; i++) {
            if (o.mode != UT_MODE_RAY || sc->objects[i].kind == UT__OBJ_MESH ||
                sc->objects[i].kind == UT__OBJ_PATCHES)   /* ray: spheres, cones analytic */
                p->triangles_in += object_tris(&sc->objects[i], o.tess.n ? o.tess.n
                                               : o.mode == UT_MODE_RAY ? 16 : 8);
            if (sc->objects[i].kind != UT__OBJ_MESH)
                p->tessellation = true;
        }
    if (o.mode == UT_MODE_RAY && sc) {
        /* exact: patches are tessellated; shadow rays go to every light (the headlight when
         * none); secondary rays only if a material some object uses has ks or T > 0 */
        p->tessellation = false;
        p->shadow_rays = sc->n_objects > 0;
        p->sample_buffer_bytes = o.ray.spd ? (size_t)(o.width + 1) * (size_t)(o.height + 1) * 3 *
                                         sizeof(float) : 0;
        for (i = 0; i < sc->n_objects; i++) {
            int mi = sc->objects[i].material;
            ut_material m = mi >= 0 && (size_t)mi < sc->n_materials ? sc->materials[mi]
                                                                    : ut_material_default();
            if (sc->objects[i].kind == UT__OBJ_PATCHES)
                p->tessellation = true;
            if (m.ks > 0 || m.transmit > 0)
                p->secondary_rays = true;
        }
        if (o.ray.depth <= 1)
            p->secondary_rays = false;
    }
    return UT_OK;
}

/* ---- the edge set of wire/hidden modes: each world-space edge drawn once ---- */

typedef struct edge_key { uint32_t b[6]; } edge_key;
typedef struct edge_set {
    edge_key *keys;
    uint8_t  *used;
    size_t    cap, n;
} edge_set;

static uint32_t fbits(float f)
{
    uint32_t u;
    if (f == 0)
        f = 0;            /* -0 and +0 are one point */
    memcpy(&u, &f, sizeof u);
    return u;
}

static uint64_t key_hash(const edge_key *k)
{
    uint64_t h = 1469598103934665603ull;
    int i;
    for (i = 0; i < 6; i++) {
        h ^= k->b[i];
        h *= 1099511628211ull;
    }
    return h ^ (h >> 29);
}

/* Insert; *fresh tells whether the edge was new. */
static ut_status edge_insert(ut_context *ctx, edge_set *s, const edge_key *k, bool *fresh)
{
    size_t i;
    if (2 * (s->n + 1) > s->cap) {
        edge_set g;
        size_t j;
        g.cap = s->cap ? 2 * s->cap : 1024;
        g.n = 0;
        g.keys = ut__calloc(ctx, g.cap, sizeof *g.keys);
        g.used = ut__calloc(ctx, g.cap, 1);
        if (!g.keys || !g.used) {
            ut__free(ctx, g.keys);
            ut__free(ctx, g.used);
            return ut__nomem(ctx, "the wireframe edge set");
        }
        for (j = 0; j < s->cap; j++)
            if (s->used[j]) {
                size_t p = (size_t)key_hash(&s->keys[j]) & (g.cap - 1);
                while (g.used[p])
                    p = (p + 1) & (g.cap - 1);
                g.used[p] = 1;
                g.keys[p] = s->keys[j];
                g.n++;
            }
        ut__free(ctx, s->keys);
        ut__free(ctx, s->used);
        *s = g;
    }
    i = (size_t)key_hash(k) & (s->cap - 1);
    while (s->used[i]) {
        if (!memcmp(&s->keys[i], k, sizeof *k)) {
            *fresh = false;
            return UT_OK;
        }
        i = (i + 1) & (s->cap - 1);
    }
    s->used[i] = 1;
    s->keys[i] = *k;
    s->n++;
    *fresh = true;
    return UT_OK;
}

/* ---- preparation ---- */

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
    const void *tag;            /* the object (its material and transform) */
    uint32_t    b[7];           /* the bits of the object-space position and normal (0
                                   without normals), and whether there is a normal */
} cc_key;
typedef struct cc_slot {
    cc_key   key;
    ut_vec3d w, vn, vu;         /* world position, transformed normal, its unit vector */
    float    pos[4];            /* clip space */
    float    xyzw[4];           /* raster x, y, z, 1/w (raster_pos) */
    unsigned outcode;           /* ut__clip_outcode(pos) */
    float    col[2][3], colc[2][3];   /* Gouraud colour of the front (0) and back (1) side,
                                         and the face colour it was lit with */
    bool     lit[2], used;
} cc_slot;

/* The vertex stage's small hot functions (the corner cache's, corner(), to_raster) are
 * UT__INLINE: -O2 left them calls inside the larger prep_range and emit_clipped. */

static uint32_t cc_bits(float f)        /* all bits: -0 is not +0 here */
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* The key of a corner, built in place (whole words, hashed and compared as they are). */
static UT__INLINE void cc_make(cc_key *k, const void *tag, ut_vec3f p, const ut_vec3f *n)
{
    k->tag = tag;
    k->b[0] = cc_bits(p.x);
    k->b[1] = cc_bits(p.y);
    k->b[2] = cc_bits(p.z);
    k->b[3] = n ? cc_bits(n->x) : 0;
    k->b[4] = n ? cc_bits(n->y) : 0;
    k->b[5] = n ? cc_bits(n->z) : 0;
    k->b[6] = n != NULL;
}

/* The slot: the top bits of 64-bit multiplications (low bits of a product see only the
 * low bits of its factors, and floats such as 0.5 have none set). */
static UT__INLINE uint32_t cc_hash(const cc_key *k)
{
    /* a multilinear sum (independent products, no chain through the words), then a mix */
    uint64_t h = k->b[0] * 0x9E3779B97F4A7C15ull + k->b[1] * 0xC2B2AE3D27D4EB4Full +
                 k->b[2] * 0x165667B19E3779F9ull + k->b[3] * 0xD6E8FEB86659FD93ull +
                 k->b[4] * 0xFF51AFD7ED558CCDull + k->b[5] * 0xC4CEB9FE1A85EC53ull +
                 k->b[6] * 0x94D049BB133111EBull;
    h ^= h >> 31;
    return (uint32_t)((h * 0x9E3779B97F4A7C15ull) >> (64 - CC_BITS));
}
typedef char cc_slots_are_2_to_the_bits[CC_SLOTS == 1 << CC_BITS ? 1 : -1];

static UT__INLINE bool cc_equal(const cc_key *a, const cc_key *b)
{
    /* written out: -O2 keeps the 7-word loop a loop, at 3 times the instructions */
    uint32_t diff = (a->b[0] ^ b->b[0]) | (a->b[1] ^ b->b[1]) | (a->b[2] ^ b->b[2]) |
                    (a->b[3] ^ b->b[3]) | (a->b[4] ^ b->b[4]) | (a->b[5] ^ b->b[5]) |
                    (a->b[6] ^ b->b[6]);
    return diff == 0 && a->tag == b->tag;
}

typedef struct prep {
    ut_context     *ctx;
    const ut_scene *sc;
    ut_render_opts  o;
    ut_camera       cam;
    ut_mat4d        vp;          /* world -> clip */
    ut_vec3d        eye, view_dir;
    bool            ortho;
    ut_light        headlight;   /* used when the scene has no lights */
    ut__lightenv    env;
    double          cue_near, cue_far;   /* depth cueing range (eye distance) */
    ut__rtri       *tris;
    size_t          n_tris, cap_tris;
    ut__rline      *lines;
    size_t          n_lines, cap_lines;
    edge_set        edges;
    bool            textured;    /* some material has a texture: emit_tri adds uvs */
    ut_render_stats *stats;
    bool            fixed_cap;   /* a worker's chunk: tris has a fixed capacity (no allocation
                                    on workers); overflow is flagged and redone serially */
    bool            overflow;
    cc_slot        *cc;          /* the corner cache (CC_SLOTS) of this thread, or NULL */
    bool            want_boxes;  /* the float rasterizer bins tris in this order and the
                                    preparation is serial: make their boxes
                                    (ut__raster_boxes) in blocks while they are hot */
    int32_t        *boxes;       /* 4 per triangle of tris[0 .. n_boxed) */
    size_t          n_boxed, cap_boxes;
    ut__raster_imm *imm;         /* immediate drawing: tris holds one block at a time, drawn
                                    and dropped (imm_flush); n_imm counts those drawn */
    size_t          n_imm;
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
 * screen-linear like the colours (rast.c has one interpolation mode per draw), or (u, v, 1)
 * under perspective_color; phong (u, v) after normal and position. */
#define TEX_PRIM 0x80000000u

/* The texture colour at a sample: uv from a[k], a[k + 1] (divided by a[k + 2] if homog),
 * footprint from the exact interpolant one output pixel over, scaled to one sample. */
static void tex_lookup(const phong_env *pe, const ut__rtri *t, const float *a, const float *dx,
                       const float *dy, int k, bool homog, float rgba[4])
{
    const ut__texture *tex = ut__scene_material_texture(pe->pr->sc, (int)(t->prim & ~TEX_PRIM));
    float q = homog ? a[k + 2] : 1, u = a[k] / q, v = a[k + 1] / q, d[4];
    if (!tex) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 1;
        return;
    }
    if (dx && dy) {
        float qx = homog ? a[k + 2] + dx[k + 2] : 1, qy = homog ? a[k + 2] + dy[k + 2] : 1;
        d[0] = ((a[k] + dx[k]) / qx - u) * pe->fp_scale;
        d[1] = ((a[k + 1] + dx[k + 1]) / qx - v) * pe->fp_scale;
        d[2] = ((a[k] + dy[k]) / qy - u) * pe->fp_scale;
        d[3] = ((a[k + 1] + dy[k + 1]) / qy - v) * pe->fp_scale;
    }
    ut__texture_sample(tex, u, v, dx && dy ? d : NULL, rgba);
}

/* Textured unlit (C = the texture) and gouraud (the lit colour times the texture); other
 * triangles of the draw come out as without a shader. */
static void tex_shade(const void *user, const ut__rtri *t, const float *a, const float *dadx,
                      const float *dady, float rgba[4])
{
    const phong_env *pe = user;
    float tc[4];
    int k;
    if (pe->pr->o.mode == UT_MODE_UNLIT) {
        if (!(t->prim & TEX_PRIM)) {
            memcpy(rgba, t->rgba, 4 * sizeof(float));
            return;
        }
        tex_lookup(pe, t, a, dadx, dady, 0, false, tc);
        for (k = 0; k < 3; k++)
            rgba[k] = tc[k];
    } else {
        for (k = 0; k < 3; k++)
            rgba[k] = a[k];
        if (t->prim & TEX_PRIM) {
            tex_lookup(pe, t, a, dadx, dady, 3, true, tc);
            for (k = 0; k < 3; k++)
                rgba[k] *= tc[k];
        }
    }
    rgba[3] = t->rgba[3];
}

static ut_vec3d to_eye(const prep *pr, ut_vec3d p)
{
    return pr->ortho ? ut__v3_scale(pr->view_dir, -1) : ut__v3_normalize(ut__v3_sub(pr->eye, p));
}

static void phong_shade(const void *user, const ut__rtri *t, const float *a, const float *dadx,
                        const float *dady, float rgba[4])
{
    const phong_env *pe = user;
    uint32_t mi = t->prim & ~TEX_PRIM;
    const double *m = ut__lightenv_material(&pe->pr->env, (long)mi);
    ut_vec3d n = ut__v3_normalize(ut__v3(a[0], a[1], a[2]));
    ut_vec3d p = ut__v3(a[3], a[4], a[5]);
    ut_vec3f c = { t->rgba[0], t->rgba[1], t->rgba[2] };
    if (t->prim & TEX_PRIM) {     /* C per sample */
        float tc[4];
        tex_lookup(pe, t, a, dadx, dady, 6, false, tc);
        c.x = tc[0];
        c.y = tc[1];
        c.z = tc[2];
    }
    if (n.x == 0 && n.y == 0 && n.z == 0)    /* opposite normals cancelled: face the eye */
        n = to_eye(pe->pr, p);
    ut__light_eval(&pe->pr->env, m, c, p, n, to_eye(pe->pr, p), rgba);
}

static ut_vec4d clip_of(const prep *pr, ut_vec3d w)
{
    return ut__m4_point4(&pr->vp, w);
}

static void set_pos_f(float pos[4], ut_vec4d c)
{
    pos[0] = (float)c.x;
    pos[1] = (float)c.y;
    pos[2] = (float)c.z;
    pos[3] = (float)c.w;
}

static void set_pos(ut__cvert *v, ut_vec4d c)
{
    set_pos_f(v->pos, c);
}

/* Raster x, y, z and 1/w of clip-space pos (xyzw[4]). */
static void raster_pos(const prep *pr, const float pos[4], float xyzw[4])
{
    float iw = 1.0f / pos[3];
    xyzw[0] = (pos[0] * iw + 1.0f) * 0.5f * (float)pr->o.width;
    xyzw[1] = (1.0f - pos[1] * iw) * 0.5f * (float)pr->o.height;
    xyzw[2] = pos[2] * iw * 0.5f + 0.5f;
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

/* sl: the corners' cache slots (their outcodes and raster positions), or NULL */
static ut_status emit_clipped(prep *pr, ut__cvert in[3], int n_attr, const float rgba[4],
                              uint32_t prim, cc_slot *const *sl)
{
    ut__cvert clipped[UT__CLIP_MAX];
    const ut__cvert *out = in;
    const float *xyzw[3] = { NULL, NULL, NULL };
    unsigned codes = 0;
    int k, n = 3;
    ut_status st;
    for (k = 0; k < 3; k++) {
        if (sl && sl[k]) {
            codes |= sl[k]->outcode;
            xyzw[k] = sl[k]->xyzw;
        } else {
            codes |= ut__clip_outcode(in[k].pos);
        }
    }
    /* most triangles lie inside every plane: they go straight through */
    if (codes) {
        out = clipped;
        n = ut__clip_polygon(in, 3, n_attr, clipped);
        xyzw[0] = xyzw[1] = xyzw[2] = NULL;
    }
    if (n == 0) {
        pr->stats->raster.triangles_clipped_away++;
        return UT_OK;
    }
    if (n > 3)
        pr->stats->raster.triangles_split += (size_t)(n - 3);
    if (pr->fixed_cap) {
        if (pr->n_tris + (size_t)(n - 2) > pr->cap_tris) {
            pr->overflow = true;
            return UT_ERR_NOMEM;         /* not recorded: the chunk is redone serially */
        }
    } else if (pr->n_tris + (size_t)(n - 2) > pr->cap_tris &&   /* (room reserved: no call) */
               (st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris,
                              pr->n_tris + (size_t)(n - 2), sizeof *pr->tris)) != UT_OK) {
        return st;
    }
    for (k = 1; k + 1 < n; k++) {
        ut__rtri *t = &pr->tris[pr->n_tris++];
        to_raster(pr, &out[0], xyzw[0], &t->v[0], n_attr);
        to_raster(pr, &out[k], n == 3 ? xyzw[1] : NULL, &t->v[1], n_attr);
        to_raster(pr, &out[k + 1], n == 3 ? xyzw[2] : NULL, &t->v[2], n_attr);
        memcpy(t->rgba, rgba, sizeof t->rgba);
        t->prim = prim;
    }
    return UT_OK;
}

static float cue(const prep *pr, ut_vec3d p)
{
    double d, t;
    if (!pr->o.lines.depth_cue)
        return 1;
    d = pr->ortho ? ut__v3_dot(ut__v3_sub(p, pr->eye), pr->view_dir)
                  : ut_v3d_length(ut__v3_sub(p, pr->eye));
    t = (d - pr->cue_near) / (pr->cue_far - pr->cue_near);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return (float)(1 - 0.75 * t);
}

/* The world segment a-b as a clipped screen line of colour c times `shade` and the depth cue
 * (nothing when it is clipped away). */
static ut_status emit_line(prep *pr, ut_vec3d a, ut_vec3d b, ut_vec3f c, float shade)
{
    ut__cvert ca, cb, out[2];
    ut__rvert r0, r1;
    ut__rline *l;
    ut_status st;
    float f;
    set_pos(&ca, clip_of(pr, a));
    set_pos(&cb, clip_of(pr, b));
    ca.attr[0] = cue(pr, a);
    cb.attr[0] = cue(pr, b);
    if (!ut__clip_line(&ca, &cb, 1, out))
        return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&pr->lines, &pr->cap_lines, pr->n_lines + 1,
                       sizeof *pr->lines)) != UT_OK)
        return st;
    l = &pr->lines[pr->n_lines++];
    to_raster(pr, &out[0], NULL, &r0, 1);
    to_raster(pr, &out[1], NULL, &r1, 1);
    l->x[0] = r0.x; l->y[0] = r0.y; l->z[0] = r0.z;
    l->x[1] = r1.x; l->y[1] = r1.y; l->z[1] = r1.z;
    f = 0.5f * (r0.a[0] + r1.a[0]) * shade;
    l->rgba[0] = c.x * f;
    l->rgba[1] = c.y * f;
    l->rgba[2] = c.z * f;
    l->rgba[3] = 1;
    return UT_OK;
}

/* The three edges of a world triangle as lines, each world edge once. */
static ut_status emit_edges(prep *pr, const ut_vec3d w[3], ut_vec3f c)
{
    int k;
    for (k = 0; k < 3; k++) {
        ut_vec3d a = w[k], b = w[(k + 1) % 3];
        edge_key key;
        bool fresh;
        ut_status st;
        uint32_t ka[3] = { fbits((float)a.x), fbits((float)a.y), fbits((float)a.z) };
        uint32_t kb[3] = { fbits((float)b.x), fbits((float)b.y), fbits((float)b.z) };
        bool swap = memcmp(ka, kb, sizeof ka) > 0;
        memcpy(key.b, swap ? kb : ka, sizeof ka);
        memcpy(key.b + 3, swap ? ka : kb, sizeof ka);
        if ((st = edge_insert(pr->ctx, &pr->edges, &key, &fresh)) != UT_OK)
            return st;
        if (fresh && (st = emit_line(pr, a, b, c, 1.0f)) != UT_OK)
            return st;
    }
    return UT_OK;
}

/* A curve object (issue #5) as lines in the object's colour: its polyline within the tolerance
 * (--tol, else a tenth of a pixel), and its control polygon at half intensity when asked;
 * wire/hidden only. */
static ut_status emit_curve(prep *pr, const ut__object *o)
{
    ut_material m = o->material >= 0 ? pr->sc->materials[o->material] : ut_material_default();
    double tol = pr->o.tess.tol > 0 ? pr->o.tess.tol : ut__tess_screen_tol(o, &pr->cam, pr->o.height);
    ut_vec3d *pts = NULL;
    size_t n = 0, i;
    int pass;
    ut_status st = ut__curve_polyline(pr->ctx, &o->curve, tol, &pts, &n);
    for (pass = 0; pass < 2 && st == UT_OK; pass++) {
        const ut_vec3d *q = pass ? o->curve.ctrl : pts;
        size_t nq = pass ? (o->curve.control ? o->curve.n_ctrl : 0) : n;
        for (i = 0; i + 1 < nq && st == UT_OK; i++)
            st = emit_line(pr, ut__m4_point(&o->xf, q[i]), ut__m4_point(&o->xf, q[i + 1]),
                           m.color, pass ? 0.5f : 1.0f);
    }
    ut__free(pr->ctx, pts);
    return st;
}

/* One world-space triangle with optional vertex normals.  The front is the side its vertex
 * normals point to when it has them, else the counter-clockwise side; the side facing the
 * viewer is shaded (its colour, and normals flipped towards the viewer). */
/* sl: the corners' cache slots (prep_range filled w, vn and pos in them), or NULL */
static ut_status emit_tri(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn_in, int material,
                          const double *m, ut_vec3f front, ut_vec3f back,
                          const ut_vec2f *uv, cc_slot *const *sl)
{
    ut_vec3d ng = ut__v3_cross(ut__v3_sub(w[1], w[0]), ut__v3_sub(w[2], w[0]));
    ut_vec3d cen = ut__v3_scale(ut__v3_add(ut__v3_add(w[0], w[1]), w[2]), 1.0 / 3);
    ut_vec3d vn[3];
    bool own_n[3];                /* vn[k] is the corner's own unit normal, not the face's */
    ut__cvert cv[3];
    ut_mode mode = pr->o.mode;
    ut_vec3f c;
    float rgba[4] = { 0, 0, 0, 1 };
    bool facing;
    int k, n_attr = 0;
    uint32_t prim = material >= 0 ? (uint32_t)material : (uint32_t)pr->sc->n_materials;
    const ut__texture *tex = uv && pr->textured ? ut__scene_material_texture(pr->sc, material)
                                                : NULL;
    size_t n_before = pr->n_tris, i;
    ut_status st;
    if (tex)
        prim |= TEX_PRIM;
    pr->stats->raster.triangles_in++;
    for (k = 0; k < 3; k++)
        if (!isfinite(w[k].x) || !isfinite(w[k].y) || !isfinite(w[k].z)) {
            pr->stats->raster.triangles_culled++;
            return UT_OK;
        }
    ng = ut__v3_normalize(ng);
    if (vn_in) {
        ut_vec3d avg = ut__v3_add(ut__v3_add(vn_in[0], vn_in[1]), vn_in[2]);
        if (ut__v3_dot(avg, ng) < 0)
            ng = ut__v3_scale(ng, -1);
    }
    facing = pr->ortho ? ut__v3_dot(ng, pr->view_dir) <= 0
                       : ut__v3_dot(ng, ut__v3_sub(pr->eye, cen)) >= 0;
    if (!facing)
        ng = ut__v3_scale(ng, -1);
    c = facing ? front : back;
    for (k = 0; k < 3; k++) {
        /* zero-length or NaN vertex normals, or none, fall back to the face normal (which
         * already faces the viewer: it is not turned again): no NaN pixels */
        vn[k] = !vn_in ? ng : sl && sl[k] ? sl[k]->vu : ut__v3_normalize(vn_in[k]);
        own_n[k] = vn_in && !(vn[k].x == 0 && vn[k].y == 0 && vn[k].z == 0);
        if (!own_n[k])
            vn[k] = ng;
        else if (!facing)
            vn[k] = ut__v3_scale(vn[k], -1);
        if (sl && sl[k])
            memcpy(cv[k].pos, sl[k]->pos, sizeof cv[k].pos);
        else
            set_pos(&cv[k], clip_of(pr, w[k]));
    }
    if (pr->o.raster.path == UT_PATH_FIXED && !tex &&
        (mode == UT_MODE_FLAT || mode == UT_MODE_GOURAUD || mode == UT_MODE_PHONG)) {
        /* fixed path: the normal (face or vertex) as attributes and the object colour; the
         * rasterizer lights them in integers (src/shade/fixed.h) */
        for (k = 0; k < 3; k++) {
            ut_vec3d n = mode == UT_MODE_FLAT ? ng : vn[k];
            cv[k].attr[0] = (float)n.x;
            cv[k].attr[1] = (float)n.y;
            cv[k].attr[2] = (float)n.z;
        }
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z;
        return emit_clipped(pr, cv, 3, rgba, prim, sl);
    }
    switch (mode) {
    case UT_MODE_WIRE:
        return emit_edges(pr, w, front);
    case UT_MODE_HIDDEN:
        if ((st = emit_edges(pr, w, front)) != UT_OK)
            return st;
        break;
    case UT_MODE_UNLIT:
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z;
        for (k = 0; k < 3 && tex; k++) {
            cv[k].attr[0] = uv[k].x;
            cv[k].attr[1] = uv[k].y;
        }
        n_attr = tex ? 2 : 0;
        break;
    case UT_MODE_GOURAUD:
        for (k = 0; k < 3; k++) {
            float col[4];
            ut_vec3f white = { 1, 1, 1 };
            int side = !facing;
            cc_slot *slot = NULL;
            /* cacheable: untextured, and the corner's own normal (not the face's) */
            if (sl && sl[k] && !tex && own_n[k]) {
                slot = sl[k];
                if (slot->lit[side] && slot->colc[side][0] == c.x &&
                    slot->colc[side][1] == c.y && slot->colc[side][2] == c.z) {
                    cv[k].attr[0] = slot->col[side][0];
                    cv[k].attr[1] = slot->col[side][1];
                    cv[k].attr[2] = slot->col[side][2];
                    continue;
                }
            }
            ut__light_eval(&pr->env, m, tex ? white : c, w[k], vn[k], to_eye(pr, w[k]), col);
            cv[k].attr[0] = col[0];
            cv[k].attr[1] = col[1];
            cv[k].attr[2] = col[2];
            if (slot) {
                slot->lit[side] = true;
                memcpy(slot->col[side], col, sizeof slot->col[side]);
                slot->colc[side][0] = c.x;
                slot->colc[side][1] = c.y;
                slot->colc[side][2] = c.z;
            }
            if (tex) {    /* (u, v, 1); made (u/w, v/w, 1/w) below when screen-linear */
                cv[k].attr[3] = uv[k].x;
                cv[k].attr[4] = uv[k].y;
                cv[k].attr[5] = 1;
            }
        }
        n_attr = tex ? 6 : 3;
        break;
    case UT_MODE_PHONG:
        for (k = 0; k < 3; k++) {
            cv[k].attr[0] = (float)vn[k].x;
            cv[k].attr[1] = (float)vn[k].y;
            cv[k].attr[2] = (float)vn[k].z;
            cv[k].attr[3] = (float)w[k].x;
            cv[k].attr[4] = (float)w[k].y;
            cv[k].attr[5] = (float)w[k].z;
            if (tex) {
                cv[k].attr[6] = uv[k].x;
                cv[k].attr[7] = uv[k].y;
            }
        }
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z;
        n_attr = tex ? 8 : 6;
        break;
    default:   /* flat: once per face at the centroid with the face normal */
        if (tex) {
            /* C = the texture at the centroid's uv, its footprint the face's uv extent */
            float fp[4] = { 0, 0, 0, 0 }, tc[4];
            float u0 = fminf(uv[0].x, fminf(uv[1].x, uv[2].x));
            float v0 = fminf(uv[0].y, fminf(uv[1].y, uv[2].y));
            fp[0] = fmaxf(uv[0].x, fmaxf(uv[1].x, uv[2].x)) - u0;
            fp[3] = fmaxf(uv[0].y, fmaxf(uv[1].y, uv[2].y)) - v0;
            ut__texture_sample(tex, (uv[0].x + uv[1].x + uv[2].x) / 3,
                               (uv[0].y + uv[1].y + uv[2].y) / 3, fp, tc);
            c.x = tc[0];
            c.y = tc[1];
            c.z = tc[2];
        }
        ut__light_eval(&pr->env, m, c, cen, ng, to_eye(pr, cen), rgba);
        break;
    }
    st = emit_clipped(pr, cv, n_attr, rgba, prim, sl);
    if (tex && mode == UT_MODE_GOURAUD && !pr->o.raster.perspective_color)
        for (i = n_before; i < pr->n_tris; i++)
            for (k = 0; k < 3; k++) {
                ut__rvert *r = &pr->tris[i].v[k];
                r->a[3] *= r->inv_w;
                r->a[4] *= r->inv_w;
                r->a[5] = r->inv_w;
            }
    return st;
}

/* The object-space box a uv map (planar/spherical/cylindrical) is taken over: the whole
 * mesh's or tessellation's, computed once per object; false when no map applies. */
static bool map_box(const prep *pr, const ut__object *o, const ut__tess *t, ut_vec3d box[2])
{
    if (!pr->textured || o->uv_map == UT__MAP_NONE)
        return false;
    if (t)
        ut__points_box(t->pos, 3 * t->n_tris, &box[0], &box[1]);
    else
        ut__points_box(o->mesh->positions, o->mesh->n_positions, &box[0], &box[1]);
    return true;
}

/* Corner k of a triangle: its world position *w and transformed normal *vn (when nf is not
 * NULL) from object-space pf and nf, through the corner cache when there is one (the slot
 * is returned, with pos filled too), else computed (NULL).  sl[0 .. k) are the slots the
 * triangle's earlier corners hold: a different corner mapping there is not cached. */
static UT__INLINE cc_slot *corner(prep *pr, const ut__object *o, const ut_mat4d *nm,
                                  ut_vec3f pf, const ut_vec3f *nf, cc_slot *const *sl,
                                  int k, ut_vec3d *w, ut_vec3d *vn)
{
    cc_key key;
    cc_slot *slot = NULL;
    int i;
    if (pr->cc) {
        cc_make(&key, o, pf, nf);
        slot = &pr->cc[cc_hash(&key)];
        if (slot->used && cc_equal(&slot->key, &key)) {
            *w = slot->w;
            *vn = slot->vn;
            pr->stats->raster.corners_reused++;
            return slot;
        }
        for (i = 0; i < k; i++)
            if (sl[i] == slot)
                slot = NULL;
    }
    *w = ut__m4_point(&o->xf, ut__v3_from_f(pf));
    *vn = nf ? ut__m4_vector(nm, ut__v3_from_f(*nf)) : ut__v3(0, 0, 0);
    if (!pr->cc || !slot)
        return NULL;
    slot->key = key;
    slot->w = *w;
    slot->vn = *vn;
    slot->vu = ut__v3_normalize(*vn);
    set_pos_f(slot->pos, clip_of(pr, *w));
    raster_pos(pr, slot->pos, slot->xyzw);
    slot->outcode = ut__clip_outcode(slot->pos);
    slot->lit[0] = slot->lit[1] = false;
    slot->used = true;
    return slot;
}

#define PREP_AHEAD 8           /* triangles */

/* Triangles [a, b) of object o: a mesh's own, or those of its tessellation t; box is the
 * uv map's box (map_box) or NULL. */
static ut_status prep_range(prep *pr, const ut__object *o, const ut__tess *t, size_t a, size_t b,
                            const ut_vec3d *box)
{
    ut_material mat = o->material >= 0 ? pr->sc->materials[o->material]
                                       : ut_material_default();
    const double *m = ut__lightenv_material(&pr->env, o->material);
    const ut_mesh *me = t ? NULL : o->mesh;
    ut_mat4d nm;
    bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
    bool map = box != NULL;
    ut_vec3d lo = map ? box[0] : ut__v3(0, 0, 0), hi = map ? box[1] : ut__v3(0, 0, 0);
    ut_status st = UT_OK;
    size_t i;
    for (i = a; i < b && st == UT_OK; i++) {
        ut_vec3d w[3], vn[3], p[3];
        ut_vec2f uv[3];
        bool has_n, has_uv = false;
        int k;
        cc_slot *sl[3] = { NULL, NULL, NULL };
        if (!me) {
            for (k = 0; k < 3; k++) {
                p[k] = ut__v3_from_f(t->pos[3 * i + k]);
                sl[k] = corner(pr, o, &nm, t->pos[3 * i + k],
                               have_nm && t->nrm ? &t->nrm[3 * i + k] : NULL, sl, k, &w[k],
                               &vn[k]);
            }
            if (map)
                ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
            st = emit_tri(pr, w, t->nrm ? vn : NULL, o->material, m, mat.color, mat.color,
                          map ? uv : NULL, sl);
            continue;
        }
#ifdef __GNUC__
        if (i + PREP_AHEAD < b) {     /* streams the hardware prefetcher runs too short on */
            __builtin_prefetch(&me->positions[me->pos_idx[3 * (i + PREP_AHEAD)]]);
            if (me->nrm_idx && me->nrm_idx[3 * (i + PREP_AHEAD)] != UT_NO_INDEX)
                __builtin_prefetch(&me->normals[me->nrm_idx[3 * (i + PREP_AHEAD)]]);
        }
        if (pr->n_tris + PREP_AHEAD < pr->cap_tris)
            __builtin_prefetch((const char *)&pr->tris[pr->n_tris + PREP_AHEAD], 1);
#endif
        has_n = me->nrm_idx != NULL && have_nm;
        has_uv = pr->textured && me->uv_idx != NULL;
        for (k = 0; k < 3; k++) {
            const ut_vec3f *nf = NULL;
            p[k] = ut__v3_from_f(me->positions[me->pos_idx[3 * i + k]]);
            if (has_uv) {        /* the mesh's own uvs win over a map */
                uint32_t ti = me->uv_idx[3 * i + k];
                if (ti == UT_NO_INDEX)
                    has_uv = false;
                else
                    uv[k] = me->uvs[ti];
            }
            if (has_n) {
                uint32_t ni = me->nrm_idx[3 * i + k];
                if (ni == UT_NO_INDEX)
                    has_n = false;
                else
                    nf = &me->normals[ni];
            }
            sl[k] = corner(pr, o, &nm, me->positions[me->pos_idx[3 * i + k]], nf, sl, k,
                           &w[k], &vn[k]);
        }
        if (!has_uv && map) {
            ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
            has_uv = true;
        }
        /* A material set on the object (.utah "use") wins over per-face colours. */
        if (me->front && o->material < 0)
            st = emit_tri(pr, w, has_n ? vn : NULL, o->material, m, me->front[i],
                          me->back ? me->back[i] : me->front[i], has_uv ? uv : NULL, sl);
        else
            st = emit_tri(pr, w, has_n ? vn : NULL, o->material, m, mat.color, mat.color,
                          has_uv ? uv : NULL, sl);
    }
    return st;
}

/* ---- preparation in parallel: chunks of triangles, each into its own fixed array ---- */

#define PREP_CHUNK 8192

/* Kept across renders (ut__keep_*): the prepared triangles, and the chunks' arrays. */
static const ut__keep_tag keep_tris = { "prepared triangles" };
static const ut__keep_tag keep_chunks = { "prepared triangles' chunks" };
#define BOX_BLOCK 2048          /* triangles prepared, then boxed while in the cache */

/* The boxes of tris[n_boxed .. n_tris) (pr->boxes grown to hold them). */
static ut_status box_new(prep *pr)
{
    ut_status st;
    if (!pr->want_boxes || pr->n_boxed == pr->n_tris)
        return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&pr->boxes, &pr->cap_boxes, 4 * pr->n_tris,
                       sizeof *pr->boxes)) != UT_OK)
        return st;
    ut__raster_boxes(pr->tris + pr->n_boxed, pr->n_tris - pr->n_boxed, pr->o.width,
                     pr->o.height, pr->o.raster.supersample, pr->boxes + 4 * pr->n_boxed);
    pr->n_boxed = pr->n_tris;
    return UT_OK;
}

/* Immediate drawing: tris[0 .. n_tris) drawn now, then dropped. */
static void imm_flush(prep *pr)
{
    ut__raster_imm_draw(pr->imm, pr->tris, pr->n_tris);
    pr->n_imm += pr->n_tris;
    pr->n_tris = 0;
}

typedef struct prep_work {
    const ut__object *o;
    const ut__tess   *t;          /* NULL: the mesh itself */
    size_t            a, b;
    ut_vec3d          box[2];     /* the uv map's box */
    bool              mapped;
    ut__rtri         *tris;       /* fixed capacity, in the main thread's block */
    size_t            n_tris, cap;
    bool              own;        /* tris its own allocation (an overflow redone) */
    ut_render_stats   st;         /* the counters emit_* keep */
    size_t            dst;        /* where its triangles go in pr->tris */
    ut_status         status;
    bool              overflow;
} prep_work;

typedef struct prep_job {
    const prep *pr;
    prep_work  *w;
    cc_slot    *cc;            /* threads x CC_SLOTS, or NULL */
} prep_job;

static void prep_chunk(void *user, size_t i, int worker)
{
    prep_job *j = user;
    prep_work *w = &j->w[i];
    prep local = *j->pr;
    local.tris = w->tris;
    local.n_tris = 0;
    local.cap_tris = w->cap;
    local.fixed_cap = true;
    local.overflow = false;
    local.stats = &w->st;
    local.cc = j->cc ? j->cc + (size_t)worker * CC_SLOTS : NULL;
    w->status = prep_range(&local, w->o, w->t, w->a, w->b, w->mapped ? w->box : NULL);
    w->n_tris = local.n_tris;
    w->overflow = local.overflow;
}

static void place_chunk(void *user, size_t i, int worker)
{
    prep_job *j = user;
    const prep_work *w = &j->w[i];
    (void)worker;
    if (w->n_tris)
        memcpy(j->pr->tris + w->dst, w->tris, w->n_tris * sizeof *w->tris);
}

static void add_counts(ut_render_stats *to, const ut_render_stats *from)
{
    to->raster.triangles_in += from->raster.triangles_in;
    to->raster.triangles_clipped_away += from->raster.triangles_clipped_away;
    to->raster.triangles_split += from->raster.triangles_split;
    to->raster.corners_reused += from->raster.corners_reused;
    to->raster.triangles_culled += from->raster.triangles_culled;
}

/* Every object's triangles into pr->tris, in scene order.  Wire and hidden modes (one shared
 * edge set) and one-thread renders run on the calling thread, straight into pr->tris; the
 * others in chunks on the pool, then copied into place in order (in parallel too), so the
 * result does not depend on the thread count. */
static ut_status prep_scene(prep *pr)
{
    const ut_scene *sc = pr->sc;
    ut__tess *tess = NULL;
    cc_slot *cc = NULL;
    prep_work *work = NULL;
    ut__rtri *block = NULL;       /* every chunk's array, one kept block (keep_chunks) */
    size_t n_work = 0, cap_work = 0, i, total = 0, need = 0;
    ut_status st = UT_OK;
    bool serial_edges = pr->o.mode == UT_MODE_WIRE || pr->o.mode == UT_MODE_HIDDEN;
    bool serial = serial_edges || pr->o.threads <= 1, use_cc;
    tess = ut__calloc(pr->ctx, sc->n_objects ? sc->n_objects : 1, sizeof *tess);
    if (!tess)
        return ut__nomem(pr->ctx, "tessellations");
    /* the triangle array of the last render, kept (ut__keep_give in ut_render) */
    if (!pr->tris) {
        size_t bytes;
        pr->tris = ut__keep_take(pr->ctx, &keep_tris, &bytes);
        pr->cap_tris = bytes / sizeof *pr->tris;
    }
    /* boxes at emit time on the serial path only: on the pool the raster's box pass runs in
     * parallel anyway, and a per-chunk box array there changed the allocator's choices so
     * that every frame faulted in fresh pages (7000 more faults a frame, 2 threads) */
    pr->want_boxes &= serial;
    /* the corner caches, one per thread (workers may not allocate; the parallel case
     * allocates them below, one per worker that runs); not for textures (corners there
     * carry uvs too) nor the edge modes */
    use_cc = !pr->textured && !serial_edges && !ut__test_off(pr->ctx, "corner-cache");
    if (use_cc && serial && !(cc = ut__calloc(pr->ctx, CC_SLOTS, sizeof *cc))) {
        ut__free(pr->ctx, tess);
        return ut__nomem(pr->ctx, "the corner cache");
    }
    pr->cc = cc;
    for (i = 0; i < sc->n_objects && st == UT_OK; i++) {
        const ut__object *o = &sc->objects[i];
        size_t n, a;
        const ut__tess *ot;
        ut_vec3d box[2] = { { 0, 0, 0 }, { 0, 0, 0 } };
        bool mapped;
        if (o->kind == UT__OBJ_SPHERE)
            st = ut__tess_sphere(pr->ctx, o->centre, o->radius, 32, &tess[i]);
        else if (o->kind == UT__OBJ_CONE)
            st = ut__tess_cone(pr->ctx, o->base, o->base_radius, o->apex, o->apex_radius, 32,
                               &tess[i]);
        else if (o->kind == UT__OBJ_PATCHES && pr->o.tess.n > 0)      /* uniform N x N */
            st = ut__tess_patches(pr->ctx, &o->patches, pr->o.tess.n, &tess[i]);
        else if (o->kind == UT__OBJ_PATCHES)      /* adaptive: --tol, else 0.1 px (issue #5) */
            st = ut__tess_patches_tol(pr->ctx, &o->patches, pr->o.tess.tol > 0 ? pr->o.tess.tol
                                      : ut__tess_screen_tol(o, &pr->cam, pr->o.height),
                                      &tess[i]);
        else if (o->kind == UT__OBJ_QUADRIC)
            st = ut__tess_object(pr->ctx, o, 32, &tess[i]);
        else if (o->kind == UT__OBJ_CURVE && serial)
            st = emit_curve(pr, o);
        if (st != UT_OK)
            break;
        n = o->kind == UT__OBJ_MESH ? o->mesh->n_tris : tess[i].n_tris;
        ot = o->kind == UT__OBJ_MESH ? NULL : &tess[i];
        mapped = map_box(pr, o, ot, box);
        if (serial) {     /* room for all (or a block), most triangles staying one */
            size_t m = pr->imm ? (n < BOX_BLOCK ? n : BOX_BLOCK) : n;
            if ((st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris,
                               pr->n_tris + m + m / 8 + 16, sizeof *pr->tris)) != UT_OK)
                break;
            for (a = 0; a < n && st == UT_OK; a += BOX_BLOCK) {  /* boxed or drawn while hot */
                size_t b = a + BOX_BLOCK < n ? a + BOX_BLOCK : n;
                if ((st = prep_range(pr, o, ot, a, b, mapped ? box : NULL)) != UT_OK)
                    break;
                if (!pr->imm) {
                    st = box_new(pr);
                    continue;
                }
                imm_flush(pr);
                if (pr->o.progress.fn)       /* objects done, and this one's share */
                    pr->o.progress.fn(pr->o.progress.user, ((double)i + (double)b / (double)n) /
                                                            (double)sc->n_objects);
            }
            continue;
        }
        for (a = 0; a < n && st == UT_OK; a += PREP_CHUNK) {
            prep_work *w;
            if ((st = ut__grow(pr->ctx, (void **)&work, &cap_work, n_work + 1,
                               sizeof *work)) != UT_OK)
                break;
            w = &work[n_work++];
            memset(w, 0, sizeof *w);
            w->o = o;
            w->t = ot;
            w->mapped = mapped;
            w->box[0] = box[0];
            w->box[1] = box[1];
            w->a = a;
            w->b = a + PREP_CHUNK < n ? a + PREP_CHUNK : n;
            /* most triangles stay one triangle; a clipped one becomes up to 7 */
            w->cap = (w->b - w->a) + (w->b - w->a) / 4 + 16;
            need += w->cap;
        }
    }
    if (st == UT_OK && n_work) {        /* the chunks' arrays: parts of one kept block */
        size_t at = 0;
        if (need > (size_t)-1 / sizeof *block ||
            !(block = ut__keep_arena(pr->ctx, &keep_chunks, need * sizeof *block)))
            st = ut__nomem(pr->ctx, "prepared triangles");
        for (i = 0; i < n_work && st == UT_OK; i++) {
            work[i].tris = block + at;
            at += work[i].cap;
        }
    }
    if (st == UT_OK && n_work) {
        prep_job job;
        /* workers beyond the chunks would idle: as many threads as chunks, at most */
        int nth = (size_t)pr->o.threads < n_work ? pr->o.threads : (int)n_work;
        job.pr = pr;
        job.w = work;
        job.cc = NULL;
        if (use_cc && !(cc = ut__calloc(pr->ctx, (size_t)nth * CC_SLOTS, sizeof *cc)))
            st = ut__nomem(pr->ctx, "the corner cache");
        job.cc = cc;
        if (st == UT_OK)
            st = ut__parallel_for(pr->ctx, nth, n_work, prep_chunk, &job);
        /* chunks that overflowed their array are redone here, growing as needed */
        for (i = 0; i < n_work && st == UT_OK; i++) {
            prep_work *w = &work[i];
            if (w->overflow) {
                prep local = *pr;
                local.tris = NULL;
                local.n_tris = local.cap_tris = 0;
                memset(&w->st, 0, sizeof w->st);
                local.stats = &w->st;
                w->status = prep_range(&local, w->o, w->t, w->a, w->b, w->mapped ? w->box : NULL);
                w->tris = local.tris;
                w->own = true;
                w->n_tris = local.n_tris;
            }
            if (w->status != UT_OK)
                st = w->status;
            total += w->n_tris;
        }
        if (st == UT_OK)
            st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris, pr->n_tris + total,
                          sizeof *pr->tris);
        for (i = 0; i < n_work && st == UT_OK; i++) {
            work[i].dst = pr->n_tris;
            pr->n_tris += work[i].n_tris;
            add_counts(pr->stats, &work[i].st);
        }
        if (st == UT_OK)
            st = ut__parallel_for(pr->ctx, pr->o.threads, n_work, place_chunk, &job);
    }
    if (st == UT_OK && pr->imm)
        imm_flush(pr);
    else if (st == UT_OK)
        st = box_new(pr);                /* any left (curves) */
    for (i = 0; i < n_work; i++)
        if (work[i].own)
            ut__free(pr->ctx, work[i].tris);
    ut__free(pr->ctx, work);
    ut__free(pr->ctx, cc);
    pr->cc = NULL;
    for (i = 0; i < sc->n_objects; i++)
        ut__tess_free(&tess[i]);
    ut__free(pr->ctx, tess);
    return st;
}

static ut_status resolve_request(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                                 const ut_image *img, ut_render_opts *o)
{
    ut_render_opts req;
    memset(&req, 0, sizeof req);
    if (in)
        req = *in;
    if (req.width && req.width != img->width)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts width %d differs from the image's %d",
                        req.width, img->width);
    if (req.height && req.height != img->height)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts height %d differs from the image's %d",
                        req.height, img->height);
    req.width = img->width;
    req.height = img->height;
    return ut_render_opts_resolve(ctx, sc, &req, o);
}

static ut_status prep_camera(prep *pr)
{
    ut_mat4d view, proj;
    double aspect = (double)pr->o.width / pr->o.height;
    ut_status st;
    ut_scene_info inf;
    if ((st = ut_scene_view(pr->sc, pr->o.view, aspect, &pr->cam)) != UT_OK)
        return st;
    if (!ut_m4d_look_at(pr->cam.from, pr->cam.at, pr->cam.up, &view))
        return ut__fail(pr->ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to "
                        "the view direction");
    pr->ortho = pr->cam.projection == UT_PROJECTION_ORTHO;
    proj = pr->ortho ? ut_m4d_ortho(pr->cam.ortho_height, aspect, pr->cam.hither, pr->cam.yon)
                     : ut_m4d_perspective(pr->cam.fov_deg, aspect, pr->cam.hither, pr->cam.yon);
    pr->vp = ut_m4d_mul(&proj, &view);
    pr->eye = pr->cam.from;
    pr->view_dir = ut__v3_normalize(ut__v3_sub(pr->cam.at, pr->cam.from));
    /* No lights in the scene: a white headlight along the view direction. */
    memset(&pr->headlight, 0, sizeof pr->headlight);
    pr->headlight.kind = UT_LIGHT_KIND_DIRECTIONAL;
    pr->headlight.direction = pr->view_dir;
    pr->headlight.color.x = pr->headlight.color.y = pr->headlight.color.z = 1;
    if ((st = ut__lightenv_init(pr->ctx, &pr->env, pr->sc->n_lights ? pr->sc->lights
                                                                    : &pr->headlight,
                                pr->sc->n_lights ? pr->sc->n_lights : 1, pr->sc->materials,
                                pr->sc->n_materials, pr->sc->ambient, pr->o.lighting)) != UT_OK)
        return st;
    /* depth cueing over the scene's bounding sphere (bounds cost a pass over every vertex:
     * only when asked) */
    if (pr->o.lines.depth_cue)
        ut_scene_get_info(pr->sc, &inf);
    if (pr->o.lines.depth_cue && inf.bounds_min.x <= inf.bounds_max.x) {
        ut_vec3d c = ut__v3_scale(ut__v3_add(inf.bounds_min, inf.bounds_max), 0.5);
        double r = 0.5 * ut_v3d_length(ut__v3_sub(inf.bounds_max, inf.bounds_min));
        double d = pr->ortho ? ut__v3_dot(ut__v3_sub(c, pr->eye), pr->view_dir)
                             : ut_v3d_length(ut__v3_sub(c, pr->eye));
        pr->cue_near = d - r > 0 ? d - r : 0;
        pr->cue_far = d + r > pr->cue_near ? d + r : pr->cue_near + 1;
    } else {
        pr->cue_near = 0;
        pr->cue_far = 1;
    }
    return UT_OK;
}

/* The framebuffer format: quantise (dither) to 5-5-5 / 5-6-5 and expand back in place. */
/* The Z-buffer kernels: the phong shading packed for the device (src/cl/cl.h). */
static ut_status cl_draw(prep *pr, const ut__raster_desc *rd, const ut__rtri *tris, size_t n,
                         float *out, ut__raster_counts *rc, ut_render_stats *stats)
{
    ut_context *ctx = pr->ctx;
    ut__cl_shading sh;
    ut__cl_times t;
    ut_status st;
    memset(&sh, 0, sizeof sh);
    memset(&t, 0, sizeof t);
    if (rd->shade && pr->o.raster.path != UT_PATH_FIXED) {
        sh.phong = true;
        sh.ortho = pr->ortho;
        sh.eye = pr->eye;
        sh.view_dir = pr->view_dir;
        sh.env = &pr->env;
    }
    st = ut__cl_raster_draw(ctx, pr->o.engine.cl_device, pr->o.raster.path == UT_PATH_FIXED, rd, tris, n, out,
                            rc, &sh, &t, &stats->engine);
    stats->cl.build_ms = t.build_ms;
    stats->cl.upload_ms = t.upload_ms;
    stats->cl.kernel_ms = t.kernel_ms;
    stats->cl.download_ms = t.download_ms;
    stats->cl.cache = t.cache;
    return st;
}

static void apply_fb(ut_image *img, const ut_render_opts *o)
{
    if (img->format == UT_PIXEL_FORMAT_RGBA8)
        ut__fb_apply_u8(img->data, img->width, img->height, o->fb.format, o->fb.dither);
    else
        ut__fb_apply_f32((float *)(void *)img->data, img->width, img->height, o->fb.format, o->fb.dither);
}

/* Band progress -> the caller's fraction: setup counts as the first 10%. */
static void band_progress(void *user, size_t done, size_t n)
{
    const ut_render_opts *o = user;
    o->progress.fn(o->progress.user, 0.1 + 0.9 * (double)done / (double)n);
}

static ut_status render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                        ut_image *img, ut_render_stats *stats_out);

ut_status ut_render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in, ut_image *img,
                    ut_render_stats *stats_out)
{
    ut_status st = render(ctx, sc, in, img, stats_out);
    if (ctx)
        ut__keep_trim(ctx);          /* a huge scene's scratch is not kept */
    return st;
}

static ut_status render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                        ut_image *img, ut_render_stats *stats_out)
{
    prep pr;
    ut_render_stats stats;
    ut_status st;
    ut__raster_desc rd;
    ut__raster_counts rc;
    phong_env pe;
    ut__lightfx lfx;
    float *out = NULL;
    ut__rtri *ordered = NULL;     /* painter/bsp: pr.tris in drawing order */
    ut__hw_run *hw = NULL;        /* --hw: the cycle model riding along (src/hw) */
    const ut__rtri *draw_tris;
    size_t n_draw = 0;
    double t0 = ut__now_ms(), t1;
    size_t i;
    ut_vec3f bg;
    if (!ctx || !sc || !img)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: NULL argument");
    memset(&stats, 0, sizeof stats);
    memset(&pr, 0, sizeof pr);
    memset(&lfx, 0, sizeof lfx);
    if (img->format != UT_PIXEL_FORMAT_RGBA8 && img->format != UT_PIXEL_FORMAT_RGBAF32)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: the target must be RGBA8 or RGBAF32");
    if ((st = resolve_request(ctx, sc, in, img, &pr.o)) != UT_OK)
        return st;
    if ((st = ut_render_plan_make(ctx, sc, &pr.o, &stats.plan)) != UT_OK)
        return st;
    if (!stats.plan.supported)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s", stats.plan.why_unsupported);
    if (pr.o.raster.path == UT_PATH_REF) {     /* src/render/ref.c */
        stats.engine = "cpu";
        st = ut__render_ref(ctx, sc, &pr.o, img, &stats);
        if (stats_out)
            *stats_out = stats;
        return st;
    }
    if (pr.o.mode == UT_MODE_RAY) {     /* src/ray/trace.c, or src/cl/cl_ray.c */
        stats.engine = "cpu";
        st = pr.o.engine.kind == UT_ENGINE_CL ? ut__cl_render_ray(ctx, sc, &pr.o, img, &stats)
                                         : ut__render_ray(ctx, sc, &pr.o, img, &stats);
        if (st == UT_OK)                /* the framebuffer format (src/hw/fmt555.c) */
            apply_fb(img, &pr.o);
        if (stats_out)
            *stats_out = stats;
        return st;
    }
    stats.engine = "cpu";
    pr.ctx = ctx;
    pr.sc = sc;
    pr.stats = &stats;
    for (i = 0; i < sc->n_materials; i++)
        pr.textured |= ut_scene_material_texture(sc, i) >= 0;
    pr.textured &= pr.o.mode == UT_MODE_UNLIT || pr.o.mode == UT_MODE_FLAT ||
                   pr.o.mode == UT_MODE_GOURAUD || pr.o.mode == UT_MODE_PHONG;
    if ((st = prep_camera(&pr)) != UT_OK)
        return st;
    /* the float rasterizer (either engine) bins the triangles in emitted order: their boxes
     * are made as they are emitted (painter and BSP reorder and split them) */
    pr.want_boxes = pr.o.raster.path != UT_PATH_FIXED && pr.o.mode != UT_MODE_WIRE &&
                    pr.o.raster.visibility != UT_VISIBILITY_PAINTER && pr.o.raster.visibility != UT_VISIBILITY_BSP;
    memset(&rd, 0, sizeof rd);
    rd.w = pr.o.width;
    rd.h = pr.o.height;
    rd.ss = pr.o.raster.supersample;
    rd.filter = pr.o.raster.filter == UT_FILTER_TENT3   ? UT__FILTER_TENT3
                : pr.o.raster.filter == UT_FILTER_TENT5 ? UT__FILTER_TENT5
                                                 : UT__FILTER_BOX;
    rd.depth_test = stats.plan.zbuffer;
    rd.tris_depth_only = pr.o.mode == UT_MODE_HIDDEN;
    rd.lines_depth_test = pr.o.mode == UT_MODE_HIDDEN;
    if (pr.o.mode == UT_MODE_HIDDEN) {
        rd.offset_factor = pr.o.lines.offset > 0 ? pr.o.lines.offset : 1.0f;
        rd.offset_units = 4;
    }
    rd.threads = pr.o.threads;
    if (pr.o.raster.path == UT_PATH_FIXED && !pr.textured && pr.o.mode != UT_MODE_UNLIT) {
        /* fixed path: one time lighting from the normals emit_tri passes (src/shade) */
        ut_vec3d view = pr.ortho ? ut__v3_scale(pr.view_dir, -1)
                                 : ut__v3_sub(pr.eye, pr.cam.at);
        if ((st = ut__lightfx_build(ctx, &pr.env, pr.cam.at,
                                    view, &lfx)) != UT_OK)
            goto done;
        rd.n_attr = 3;
        rd.lightfx = &lfx;
        rd.fixed_light = pr.o.mode == UT_MODE_FLAT      ? UT__FL_FLAT
                         : pr.o.mode == UT_MODE_GOURAUD ? UT__FL_GOURAUD
                                                        : UT__FL_PHONG;
    } else if (pr.o.mode == UT_MODE_GOURAUD) {
        rd.n_attr = 3;
        rd.color_attr = true;
        rd.interp = pr.o.raster.perspective_color ? UT__INTERP_PERSPECTIVE : UT__INTERP_AFFINE;
    } else if (pr.o.mode == UT_MODE_PHONG) {
        rd.n_attr = 6;
        rd.interp = UT__INTERP_PERSPECTIVE;
        pe.pr = &pr;
        rd.shade = phong_shade;
        rd.shade_user = &pe;
    }
    if (pr.textured && pr.o.mode != UT_MODE_FLAT) {   /* uvs, a sampling shader, footprints */
        pe.pr = &pr;
        pe.fp_scale = 1.0f / (float)pr.o.raster.supersample;
        for (i = 0; i < sc->n_textures; i++)    /* nearest and bilinear need no footprint */
            rd.derivs |= ut__texture_filter(sc->textures[i]) >= UT_TEX_FILTER_TRILINEAR;
        rd.shade_user = &pe;
        if (pr.o.mode == UT_MODE_UNLIT) {
            rd.n_attr = 2;
            rd.interp = UT__INTERP_PERSPECTIVE;
            rd.shade = tex_shade;
        } else if (pr.o.mode == UT_MODE_GOURAUD) {
            rd.n_attr = 6;
            rd.color_attr = false;
            rd.shade = tex_shade;
        } else {
            rd.n_attr = 8;
        }
    }
    bg = sc->has_background ? sc->background
                            : ut_v3f_from_d(ut__v3(20 / 255.0, 92 / 255.0, 192 / 255.0));
    rd.background[0] = bg.x;
    rd.background[1] = bg.y;
    rd.background[2] = bg.z;
    rd.background[3] = 1;
    /* The raster resolves straight into the image: floats for RGBAF32, bytes for RGBA8 (a
     * float buffer only for the tent filters, which need the neighbouring pixels). */
    if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
        out = (float *)(void *)img->data;
    } else if (rd.filter == UT__FILTER_BOX) {
        rd.out_u8 = img->data;
    } else if (!(out = ut__calloc(ctx, (size_t)rd.w * (size_t)rd.h, 4 * sizeof(float)))) {
        st = ut__nomem(ctx, "the colour buffer");
        goto done;
    }
    /* one thread, one sample per pixel into RGBA8, Z-buffer, no lines: the triangles are
     * drawn as they are prepared, a block at a time while in the cache (nothing kept,
     * boxed or binned; the image and counters are the bands', raster.h) */
    if (stats.plan.immediate && !out && !ut__test_off(ctx, "immediate") &&
        ut__raster_imm_ok(&rd, pr.o.threads)) {
        /* its full-frame depth buffer may not fit where the bands' would: then the bands */
        bool had = ut__error_pending(ctx);
        if ((st = ut__raster_imm_begin(ctx, &rd, &pr.imm)) != UT_OK && st != UT_ERR_NOMEM)
            goto done;
        if (st != UT_OK && !had)
            ut__error_drop(ctx);
        st = UT_OK;
        if (pr.imm) {
            pr.want_boxes = false;
            stats.plan.zbuffer_bytes = (size_t)rd.w * (size_t)rd.h * sizeof(float);
        }
    }
    stats.plan.immediate = pr.imm != NULL;      /* what runs (the plan cannot see img) */
    if ((st = prep_scene(&pr)) != UT_OK)
        goto done;
    t1 = ut__now_ms();
    stats.setup_ms = t1 - t0;
    if (pr.o.progress.fn && !pr.imm) {
        pr.o.progress.fn(pr.o.progress.user, 0.1);
        rd.progress = band_progress;
        rd.progress_user = &pr.o;
    } else if (pr.o.progress.fn) {      /* drawn: the blocks reported their share as they went */
        pr.o.progress.fn(pr.o.progress.user, 1.0);
    }

    if (pr.imm) {            /* drawn as they were prepared */
        ut__raster_imm_end(ctx, pr.imm, &rc);
        pr.imm = NULL;
        draw_tris = NULL;
        n_draw = pr.n_imm;
    } else {
        draw_tris = pr.tris;
        n_draw = pr.n_tris;
        if (pr.o.mode != UT_MODE_WIRE &&
            (pr.o.raster.visibility == UT_VISIBILITY_PAINTER || pr.o.raster.visibility == UT_VISIBILITY_BSP)) {
            /* visibility by drawing order (src/raster/order.c): no Z-buffer */
            ut__order_stats os;
            st = pr.o.raster.visibility == UT_VISIBILITY_PAINTER
                     ? ut__order_painter(ctx, pr.tris, pr.n_tris, rd.interp, rd.n_attr,
                                         &ordered, &n_draw, &os)
                     : ut__order_bsp(ctx, pr.tris, pr.n_tris, rd.interp, rd.n_attr,
                                     pr.o.raster.bsp_root == UT_BSP_ROOT_FEWEST_SPLITS, &ordered, &n_draw, &os);
            if (st != UT_OK)
                goto done;
            draw_tris = ordered;
            rd.depth_test = false;
            stats.raster.order_splits = os.splits;
            stats.raster.bsp_nodes = os.nodes;
        }
        if ((st = ut__hw_begin(ctx, &pr.o, &rd, &hw)) != UT_OK)    /* span hook, interleave */
            goto done;
        if (pr.want_boxes && draw_tris == pr.tris && pr.n_boxed == n_draw &&
            rd.w == pr.o.width && rd.h == pr.o.height && rd.ss == pr.o.raster.supersample)
            rd.boxes = pr.boxes;
        if (pr.o.engine.kind == UT_ENGINE_CL) {  /* kernels/zbuf.cl (src/cl/cl_raster.c) */
            rd.subpixel_bits = pr.o.fixed.subpixel_bits;
            rd.zbits = pr.o.fixed.zbits;
            st = pr.textured ? ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl draws no "
                                        "textures yet: use --engine cpu")
                             : cl_draw(&pr, &rd, draw_tris, n_draw, out, &rc, &stats);
        } else if (pr.o.raster.path == UT_PATH_FIXED) {  /* integers from the snap (rast_fixed.c) */
            rd.subpixel_bits = pr.o.fixed.subpixel_bits;
            rd.zbits = pr.o.fixed.zbits;
            st = pr.textured ? ut__fail(ctx, UT_ERR_UNSUPPORTED, "--path fixed draws no "
                                        "textures yet (issue #4): use --path float")
                             : ut__raster_draw_fixed(ctx, &rd, draw_tris, n_draw, pr.lines,
                                                     pr.n_lines, out, &rc);
        } else {
            st = ut__raster_draw(ctx, &rd, draw_tris, n_draw, pr.lines, pr.n_lines, out, &rc);
        }
    }
    if (st == UT_OK && out && img->format == UT_PIXEL_FORMAT_RGBA8) {
        size_t n = (size_t)rd.w * (size_t)rd.h * 4;
        for (i = 0; i < n; i++)
            img->data[i] = ut__unorm8(out[i]);
    }
    if (st == UT_OK) {
        apply_fb(img, &pr.o);
        ut__hw_end(hw, draw_tris, n_draw, &rc,
                   stats.plan.lighting ? (int)stats.plan.lights_used : 0, &stats.hw);
    }
    stats.render_ms = ut__now_ms() - t1;
    stats.raster.triangles_drawn = n_draw - rc.tris_degenerate;
    stats.raster.lines_drawn = pr.n_lines;
    stats.raster.pixels_shaded = rc.pixels_shaded;
    stats.raster.depth_tests = rc.depth_tests;
    stats.raster.depth_passes = rc.depth_passes;
    stats.raster.fixed_muls = rc.ops[UT_OPS_MUL];
    stats.raster.fixed_adds = rc.ops[UT_OPS_ADD];
    stats.raster.fixed_lookups = rc.ops[UT_OPS_LOOK];
    stats.bytes_allocated = (out && img->format == UT_PIXEL_FORMAT_RGBA8
                                 ? (size_t)rd.w * rd.h * 4 * sizeof(float) : 0) +
                            rc.scratch_bytes +
                            pr.cap_tris * sizeof *pr.tris + pr.cap_boxes * sizeof *pr.boxes +
                            pr.cap_lines * sizeof *pr.lines +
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
    ut__keep_give(ctx, &keep_tris, pr.tris, pr.cap_tris * sizeof *pr.tris);
    ut__free(ctx, pr.boxes);
    ut__free(ctx, pr.lines);
    ut__free(ctx, pr.edges.keys);
    ut__free(ctx, pr.edges.used);
    if (stats_out)
        *stats_out = stats;
    return st;
}
