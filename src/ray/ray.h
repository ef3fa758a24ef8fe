/* src/ray/ray.h: the Whitted ray tracer's internals (docs/rendering.md, "Ray tracing"):
 * primitives and their intersection (prim.c), BVH and grid (bvh.c, grid.c), shading and the
 * tile loop (trace.c).  Double precision throughout.  Contracts: quadratic roots without
 * cancellation; triangles watertight (Woop, Benthin & Wald 2013, with a top-left tie rule
 * for rays exactly on an edge or vertex: one hit); closest hit = least t, ties to the least
 * primitive index, for every accelerator.  Never installed. */
#ifndef UT_SRC_RAY_H
#define UT_SRC_RAY_H
#include "../scene/scene_impl.h"
#include "isect.h"
#include "../core/image_impl.h"
#include <string.h>

/* The ray, the primitive tests and the slab test: isect.h (shared with the kernel). */

/* What a ray render is asked for (the render layer fills it from its frame descriptor). */
typedef struct ut__ray_desc {
    int         width, height;    /* the image drawn: the whole frame, or a region of it */
    int         full_w, full_h;   /* a region's frame (0: width x height, no region) */
    int         off_x, off_y;     /* the region's first pixel in the frame */
    int         ss;               /* ss x ss eye rays per pixel (not under spd) */
    ut__filter  filter;           /* after the box mean of the samples */
    bool        spd;              /* the SPD protocol: pixel corners, every secondary ray
                                     whatever its weight (NFF lights are scaled at load) */
    int         depth;            /* recursion depth counting the eye ray, 1..64 */
    bool        alpha;            /* eye rays that miss: transparent black (coverage; under
                                     spd, a pixel's alpha is its four corners' hit fraction) */
    ut_accel    accel;
    int         tess;             /* patches: tess x tess per patch */
    int         threads;
    ut_lighting lighting;
    ut_view     view;
    int         cl_device;        /* the OpenCL engine's device, N + 1 (0: the context's) */
    ut_progress progress;
    /* The two-pass method (docs/radiosity.md): when set, a hit on a primitive of scene
     * object obj at p (unit geometric normal ng; in: a triangle's centroid, else p) asks
     * diffuse(diffuse_user, ...) for the radiance of its diffuse and ambient terms; on true
     * the lights add only their highlights.  Called from the workers: thread-safe. */
    bool (*diffuse)(const void *user, uint32_t obj, ut_vec3d p, ut_vec3d ng, ut_vec3d in,
                    double rgb[3]);
    const void *diffuse_user;
} ut__ray_desc;

/* Roots t in (tmin, tmax] of the quadric q (isect.h's ut__quadric_roots) along r. */
int ut__ray_quadric(const double q[10], const ut__ray *r, double t[2]);


/* One traceable primitive in world space (objects with a non-identity transform keep their
 * object-space sphere/cone and an index into the transforms). */
typedef struct ut__prim {
    uint8_t  kind;                /* ut__prim_kind */
    uint8_t  has_n;               /* triangle: corner normals */
    uint8_t  flip_front;          /* triangle: the front is the clockwise side */
    uint8_t  has_uv;              /* triangle: corner uvs for its material's texture */
    int32_t  xf;                  /* sphere/cone: index into ut__rt.xfs, or -1 */
    int32_t  material;            /* scene material index, or -1 */
    ut_vec3f front, back;         /* colours of the front and back side */
    ut_vec3d p[3];                /* triangle corners; sphere p[0] centre; cone p[0] base,
                                     p[1] apex (object space when xf >= 0), p[2] its
                                     ut__cone_consts */
    ut_vec3f n[3];                /* triangle corner normals (world, unnormalised) */
    ut_vec2f uv[3];               /* triangle corner texture coordinates (has_uv) */
    float    uv_grad[2];          /* |grad u|, |grad v| in the triangle's plane (per world
                                     unit; 0 for a degenerate triangle) */
    double   r0, r1;              /* sphere radius; cone base and apex radii */
    int32_t  quad;                /* quadric: index into ut__rt.quads (its p[0], p[1] are the
                                     object-space box lo, hi) */
    double   scale;               /* max |coordinate| of the world box: the offset scale */
    uint32_t obj;                 /* the scene object it came from */
} ut__prim;

typedef struct ut__xf { ut_mat4d fwd, inv; } ut__xf;
/* Quadric coefficients in ut__ray_quadric's order (x^2 y^2 z^2 xy xz yz x y z 1). */
typedef struct ut__quad { double q[10]; } ut__quad;

/* 32 bytes.  The box is stored in float, rounded outwards from the double box of the
 * node's primitives (so it still holds them), and tested in double. */
typedef struct ut__bvh_node {
    float    lo[3], hi[3];
    uint32_t start;               /* leaf: first index; interior: the right child */
    uint32_t count;               /* leaf: primitives (> 0); interior: 0 */
} ut__bvh_node;

/* The BVH's leaf slots in order (one per rt->order entry): the primitive, its kind, and a
 * triangle's corners copied (p[0..2] as 9 doubles), so a leaf reads one contiguous run. */
typedef struct ut__bvh_prim {
    double   v[9];
    uint32_t prim;
    uint32_t kind;                /* ut__prim_kind */
} ut__bvh_prim;
/* The same in 40 bytes instead of 80, used when every triangle's world corners are floats
 * exactly (meshes and tessellations under transforms that keep them so: none, or whole
 * multiples of 90 degrees) and there are fewer than 2^28 primitives: read back as doubles
 * they are the same numbers, so tests, hits and counts are those of ut__bvh_prim.  pk is
 * the primitive index with its kind in the top 4 bits. */
typedef struct ut__bvh_primf {
    float    v[9];
    uint32_t pk;
} ut__bvh_primf;
#define UT__PK_SHIFT 28

/* A float slot read back: its corners as doubles (the same numbers), primitive and kind. */
static inline void ut__primf_unpack(const ut__bvh_primf *s, double v[9], uint32_t *prim,
                                    uint32_t *kind)
{
    int k;
    for (k = 0; k < 9; k++)
        v[k] = s->v[k];
    *prim = s->pk & ((1u << UT__PK_SHIFT) - 1);
    *kind = s->pk >> UT__PK_SHIFT;
}

/* What both traversals read (the C one and the OpenCL kernel): the BVH with up to four
 * children per interior node, from collapsing rt->nodes (a node's two children, then, while
 * there are fewer than four, the interior child with the largest box area replaced in
 * place by its two).  128 bytes (two cache lines, 64-byte aligned): the children's float
 * boxes side by side (b[plane][child], planes lo x y z then hi x y z, the boxes of
 * rt->nodes), and per child a leaf's first rt->order slot and count, or an interior
 * child's quad index and count 0.  Children fill slots 0, 1, ... in the left-to-right order
 * of the binary tree; an unused slot has count UT__QUAD_EMPTY and an empty box (lo +inf,
 * hi -inf), which the slab test never enters.  Quad 0 is the root's, in depth-first
 * order. */
typedef struct ut__bvh_quad {
    float    b[6][4];
    uint32_t ref[4];
    uint32_t count[4];
} ut__bvh_quad;

/* The children a quad has (slots 0 and 1 always; the rest until the first unused one). */
static inline int ut__quad_children(const ut__bvh_quad *q)
{
    return 2 + (q->count[2] != UT__QUAD_EMPTY) + (q->count[3] != UT__QUAD_EMPTY);
}

typedef struct ut__grid {
    double    lo[3], hi[3], cell[3], inv_cell[3];
    int       n[3];
    uint32_t *start;              /* n cells + 1 */
    uint32_t *refs;
} ut__grid;

typedef struct ut__bvh_share ut__bvh_share;   /* a kept BVH (bvh_keep.c) */
/* The BVH build's steps as timed in ut__rt.phase_ms: the references and the root's bounds,
 * the top levels, the subtrees on the workers, the depth-first nodes and leaf order, the
 * 4-wide collapse, the leaf slots. */
enum { UT__BVH_PH_REFS, UT__BVH_PH_TOP, UT__BVH_PH_SUBTREES, UT__BVH_PH_NODES,
       UT__BVH_PH_QUADS, UT__BVH_PH_LEAVES, UT__BVH_PHASES };
typedef struct ut__rt {
    ut_context   *ctx;
    ut__prim     *prims;   size_t n_prims, cap_prims;
    ut__xf       *xfs;     size_t n_xfs, cap_xfs;
    ut__quad     *quads;   size_t n_quads, cap_quads;
    double       (*box)[6];      /* padded world box per primitive: lo xyz, hi xyz */
    double        lo[3], hi[3];  /* all primitives */
    ut_accel      accel;
    ut__bvh_node *nodes;   size_t n_nodes;
    uint32_t     *order;         /* BVH leaf primitive indices */
    ut__bvh_prim *leaf;          /* the same slots with their triangles' corners, or NULL */
    ut__bvh_primf *leaf_f;       /* instead of leaf when all corners are floats exactly */
    ut__bvh_quad *bvh4;          /* the 4-wide BVH that is walked (64-byte aligned) */
    size_t        n_bvh4, cap_bvh4;  /* quads used, allocated */
    void         *bvh4_mem;      /* the allocation that holds it */
    bool          walk_avx;      /* the BVH walks test a quad's boxes in AVX lanes (bvh.c) */
    int           packet;        /* the packet walks' lane tests: ut__packet_isa (packet.c) */
    ut__grid      grid;
    size_t        accel_bytes;
    double        build_ms;
    double        phase_ms[UT__BVH_PHASES];  /* the BVH build's steps (wall ms, bvh_build.c) */
    ut__bvh_share *share;        /* the kept BVH that nodes .. bvh4_mem belong to, or NULL */
    bool          accel_reused;  /* the BVH is the context's kept one, not built here */
} ut__rt;

/* Per-worker counters and scratch (no allocation on workers). */
typedef struct ut__rcount {
    size_t   tests[UT__PRIM_KINDS];
    size_t   node_tests;          /* BVH nodes or grid cells visited */
    uint32_t occluder;            /* the primitive of the last any-hit test that hit */
} ut__rcount;
typedef struct ut__tctx {
    const ut__rt *rt;
    ut__rcount   *cnt;
    uint32_t     *mail;           /* grid: last ray id per primitive (n_prims) */
    uint32_t      ray_id;
} ut__tctx;

/* Intersect primitive i; update h when it is hit in (tmin, h->t] and closer than h, or as
 * close with a smaller index.  Returns whether h changed. */
bool ut__prim_hit(const ut__tctx *tc, uint32_t i, const ut__ray *r, ut__hit *h);
/* Whether primitive i is hit in (tmin, tmax). */
bool ut__prim_any(const ut__tctx *tc, uint32_t i, const ut__ray *r);
/* ut__prim_hit / ut__prim_any over the n BVH leaf slots lp[0..n-1], in order. */
bool ut__leaf_hit(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r,
                  ut__hit *h);
bool ut__leaf_any(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r);
bool ut__leaf_hit_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r, ut__hit *h);
bool ut__leaf_any_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r);
/* World hit point (accurate: barycentric for triangles, reprojected for spheres, refined
 * for cones), unit geometric normal (outward / front side) and unit shading normal. */
void ut__prim_surface(const ut__rt *rt, const ut__ray *r, const ut__hit *h, ut_vec3d *p,
                      ut_vec3d *ng, ut_vec3d *ns);
/* Scene flattening (trace.c) and accelerators. */
/* UT__RAY_AVX: bvh.c also has walks whose box tests run in AVX lanes, compiled for that
 * target alone and chosen at run time (ut__bvh_avx_available, and the test switch
 * "avx-walk" off on the context gives the SSE2 walks), where GNU C on x86-64 can do both. */
#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__) && !defined(UT_NO_SIMD) && \
    !defined(UT_NO_WIDE) && !defined(_WIN32)
#define UT__RAY_AVX 1
#endif
bool      ut__bvh_avx_available(void);
ut_status ut__bvh_build(ut__rt *rt, int threads);  /* threads: 0 for the context's */
size_t    ut__bvh_size(const ut__rt *rt);   /* nodes of the 4-wide BVH, leaves included */
/* The area of the float box lo .. hi (0 when empty), in double. */
static inline double ut__fbox_area(const float lo[3], const float hi[3])
{
    double x = (double)hi[0] - lo[0], y = (double)hi[1] - lo[1], z = (double)hi[2] - lo[2];
    if (!(x >= 0))
        return 0;
    return 2 * (x * y + y * z + z * x);
}
/* nextafterf(f, -inf) (down) or nextafterf(f, +inf) (up) for f not NaN and not the infinity
 * on that side: one step of the bit pattern (zeros step to the least subnormal). */
static inline float ut__float_step(float f, bool up)
{
    uint32_t u;
    if (f == 0)
        u = up ? 1u : 0x80000001u;
    else {
        memcpy(&u, &f, sizeof u);
        u = (f > 0) == up ? u + 1 : u - 1;
    }
    memcpy(&f, &u, sizeof f);
    return f;
}

/* The float nearest x on its side: (double)ut__round_down_f(x) <= x <=
 * (double)ut__round_up_f(x).
 * Beyond the float range: the infinity on that side. */
static inline float ut__round_down_f(double x)
{
    float f = (float)x;
    return (double)f > x ? ut__float_step(f, false) : f;
}

static inline float ut__round_up_f(double x)
{
    float f = (float)x;
    return (double)f < x ? ut__float_step(f, true) : f;
}

/* The builder's work on the workers goes in chunks of this many references or leaf slots. */
#define UT__BVH_CHUNK 16384
static inline size_t ut__bvh_chunks(size_t n) { return (n + UT__BVH_CHUNK - 1) / UT__BVH_CHUNK; }
/* The end of chunk c of n items (its start: c UT__BVH_CHUNK). */
static inline size_t ut__bvh_chunk_end(size_t c, size_t n)
{
    return (c + 1) * UT__BVH_CHUNK < n ? (c + 1) * UT__BVH_CHUNK : n;
}
/* The BVH builder's pieces (bvh_split.c: the references and the split of one range;
 * bvh_build.c: the tree). */
#define UT__BVH_BINS 16
/* A primitive reference while building: its padded box rounded outwards to float (lo xyz,
 * hi xyz, so the union of a range's boxes is the float box of its double boxes rounded
 * outwards, the node's box) and its index.  32 bytes; the lane after lo holds the index's
 * bits (masked off before any arithmetic), the lane after hi is 0.  The references of a
 * node's range are contiguous, so a pass over a node reads them in order. */
typedef struct ut__bvh_ref {
    float    lo[3];
    uint32_t id;
    float    hi[3];
    float    zero;
} ut__bvh_ref;

/* A range's box and the box of its centroids (lanes x y z and an unused one).  A centroid
 * is 0.5f (lo + hi) per axis in float, always computed the same way. */
typedef struct ut__bvh_bounds {
    float lo[4], hi[4], clo[4], chi[4];
} ut__bvh_bounds;

/* Per axis and bin: the count and the union of the boxes (lanes x y z and an unused one;
 * set only where the count is not 0). */
typedef struct ut__bvh_bins {
    float    lo[3][UT__BVH_BINS][4], hi[3][UT__BVH_BINS][4];
    uint32_t cnt[3][UT__BVH_BINS];
} ut__bvh_bins;

/* Binning a large range on the context's workers: PAR_CHUNKS fixed chunks of the range,
 * each into its own bin set, merged in chunk order (so the bins are those of one pass,
 * whatever the thread count). */
#define UT__BVH_PAR_CHUNKS 8
#define UT__BVH_PAR_MIN 16384             /* ranges of at least this many references */
typedef struct ut__bvh_pbin {
    ut_context   *ctx;
    int           threads;
    ut_status     st;             /* the first failure to run on the workers */
    const ut__bvh_ref *ref;
    size_t        n;
    const ut__bvh_bounds *bd;
    const float  *s;
    ut__bvh_bins  set[UT__BVH_PAR_CHUNKS];
} ut__bvh_pbin;

/* The references of rt's primitives into ref (n_prims of them) and their bounds into *root,
 * on up to `threads` workers. */
ut_status ut__bvh_refs(ut__rt *rt, int threads, ut__bvh_ref *ref, ut__bvh_bounds *root);
/* Split ref[0 .. n) (bounds bd) at depth depth (binned on pb's workers, or here when it is
 * NULL); returns the left count m (0 < m < n), with the two sides' bounds in lb and rb, or n
 * for a leaf. */
size_t ut__bvh_split(ut__bvh_pbin *pb, ut__bvh_ref *ref, size_t n, int depth,
                     const ut__bvh_bounds *bd, ut__bvh_bounds *lb, ut__bvh_bounds *rb);
/* The build's last steps (bvh_slots.c), each on up to `threads` workers: rt->bvh4 from
 * rt->nodes (at most one quad per interior node; scratch: room for n_prims quads), and the
 * leaf slots rt->leaf or rt->leaf_f from rt->order. */
ut_status ut__bvh_quads(ut__rt *rt, int threads, ut__bvh_quad *scratch);
ut_status ut__bvh_leaves(ut__rt *rt, int threads);
bool      ut__bvh_closest(const ut__tctx *tc, const ut__ray *r, ut__hit *h);
bool      ut__bvh_any(const ut__tctx *tc, const ut__ray *r);
/* Packets of UT__PACKET rays through the BVH (packet.c): each lane's result is what
 * ut__bvh_closest / ut__bvh_any give that ray (t, primitive and barycentrics bit for bit);
 * node_tests counts each quad's children once per lane that visits it, and the root's box
 * once per lane.  closest8 returns the lanes whose h changed, any8 the lanes occluded.  The
 * lanes' box tests: AVX2 where the CPU has it, else SSE2, else plain C (test switches
 * "avx2-packet" and "sse2-packet" off take the next one down). */
#define UT__PACKET 8
enum { UT__PACKET_C = 0, UT__PACKET_SSE2, UT__PACKET_AVX2 };
bool      ut__packet_avx2_available(void);
int       ut__packet_isa(const ut_context *ctx);
unsigned  ut__bvh_closest8(const ut__tctx *tc, const ut__ray r[UT__PACKET],
                           ut__hit h[UT__PACKET]);
unsigned  ut__bvh_any8(const ut__tctx *tc, const ut__ray r[UT__PACKET]);
/* ut__bvh_build through the tree kept on rt's context (bvh_keep.c): when the last tree kept
 * was built from the same bytes of boxes, kinds and triangle corners, rt borrows it
 * (rt->accel_reused) until ut__rt_free; otherwise the tree is built and kept in its place.
 * The same tree either way.  Test switch "kept-trees" off: always built, nothing kept. */
ut_status ut__bvh_build_kept(ut__rt *rt, int threads);
void      ut__bvh_release(ut__rt *rt);               /* ut__rt_free's part */
size_t    ut__bvh_kept_bytes(const ut_context *ctx); /* 0: none kept */
void      ut__bvh_kept_drop(ut_context *ctx);        /* borrowers keep theirs until freed */
/* The build's scratch (references, scratch nodes, the collapse's subtrees: 128 bytes a
 * primitive) is one block kept on the context across builds (ut__keep_arena);
 * ut__bvh_kept_drop frees it with the kept tree. */
void      ut__bvh_scratch_drop(ut_context *ctx);
ut_status ut__grid_build(ut__rt *rt);
bool      ut__grid_closest(ut__tctx *tc, const ut__ray *r, ut__hit *h);
bool      ut__grid_any(ut__tctx *tc, const ut__ray *r);
void      ut__rt_free(ut__rt *rt);
/* Closest hit / occlusion through the chosen accelerator (or all primitives). */
bool      ut__rt_closest(ut__tctx *tc, const ut__ray *r, ut__hit *h);
bool      ut__rt_any(ut__tctx *tc, const ut__ray *r);

/* Build the traceable scene for sc (patches tessellated uniformly, tess x tess per patch)
 * and its accelerator; rt is zeroed first and freed by ut__rt_free even on failure.  The BVH
 * is built on up to `threads` threads (0: the context's count; ut__rt_build: 1), the same
 * tree whatever the count. */
ut_status ut__rt_build(ut_context *ctx, const ut_scene *sc, int tess, ut_accel accel,
                       ut__rt *rt);
ut_status ut__rt_build_threads(ut_context *ctx, const ut_scene *sc, int tess, ut_accel accel,
                               int threads, ut__rt *rt);

/* The view of a ray-traced frame, shared by the C tracer and the OpenCL engine: the eye-ray
 * basis (as the rasterizer's camera), the background, and the lights (the scene's, or the
 * headlight) with the ambient.  lights may point into v itself: do not copy a ut__rview.
 * Free with ut__rview_free (also after a failed setup). */
typedef struct ut__rview {
    ut_vec3d        from, fwd, right, up;
    double          tan_h, aspect, half_h;   /* perspective: tan(fov/2); ortho: height/2 */
    bool            ortho;
    double          hither, yon;
    ut_vec3d        bg;
    double          ambient;
    const ut_light *lights;
    size_t          n_lights;
    ut_light        head;
} ut__rview;
ut_status ut__rview_setup(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                          ut__rview *v);
void      ut__rview_free(ut_context *ctx, ut__rview *v);
/* The image from traced colours (W x H pixels, or (W + 1) x (H + 1) corners under --spd,
 * RGB floats): corner means, the tent filter if asked, stored as ut__render_ray does. */
ut_status ut__ray_finish(ut_context *ctx, const ut__ray_desc *d, const float *rgb,
                         ut_image *img);

/* The ray renderer: img RGBA8 or RGBAF32 of d's size; the counters into *stats (zeroed by
 * the caller), the times and scratch into *rep. */
ut_status ut__render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                         ut_image *img, ut_ray_stats *stats, ut__report *rep);
#endif
