/* src/ray/bvh.c: the bounding volume hierarchy's traversal (bvh_build.c builds it).  The
 * slab test (in double, with tfar scaled up by 1 + 4 eps, Ize 2013, on float boxes rounded
 * outwards) never culls a primitive that the exhaustive loop would hit: the same closest
 * hit as --accel none.  Traversal prunes a node only when its entry is strictly beyond the
 * best t, so ties (resolved by primitive index) are seen.  The walk reads the 4-wide BVH,
 * rt->bvh4 (four children's boxes in two cache lines, their slab tests in SSE2 lanes where
 * available, the scalar test's operations), and rt->leaf or rt->leaf_f (triangles' corners
 * in leaf order); the OpenCL kernel walks the same quads in the same order: the same visits
 * and counts. */
#include "ray.h"
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

#define STACK UT__BVH_STACK

/* The ray as the quad's slab tests read it: origin, 1/d, and per axis the byte offset in a
 * quad of its near plane (lo[k] where 1/d >= 0, else hi[k]) and of its far plane. */
typedef struct sray {
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128d o2[3], inv2[3], tmin2;  /* the same, in both lanes */
#endif
    double o[3], inv[3], tmin;
    size_t qnk[3], qfk[3];
} sray;

static void sray_init(sray *s, const ut__ray *r)
{
    int k;
    for (k = 0; k < 3; k++) {
        size_t qlo = offsetof(ut__bvh_quad, b) + (size_t)k * 4 * sizeof(float);
        size_t qhi = qlo + 3 * 4 * sizeof(float);
        bool neg = signbit(r->inv[k]) != 0;
        s->o[k] = ut__v3_comp(r->o, k);
        s->inv[k] = r->inv[k];
        s->qnk[k] = neg ? qhi : qlo;
        s->qfk[k] = neg ? qlo : qhi;
    }
    s->tmin = r->tmin;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    for (k = 0; k < 3; k++) {
        s->o2[k] = _mm_set1_pd(s->o[k]);
        s->inv2[k] = _mm_set1_pd(s->inv[k]);
    }
    s->tmin2 = _mm_set1_pd(s->tmin);
#endif
}

/* ut__slab (isect.h) for the four children of a quad at once, with the same operations in
 * the same order (SSE2 lanes compute what the scalar code does: max_pd(a, b) is
 * a > b ? a : b, min_pd(a, b) is a < b ? a : b).  Returns bit c set where child c is
 * entered (ut__slab would give other than HUGE_VAL), and then t[c] is its entry distance.
 * A lane's entry of +inf (the origin outside a slab that d is parallel to, or an unused
 * slot's empty box) is a miss, as in ut__slab: hence the far distance capped at DBL_MAX. */
static inline int slab4(const ut__bvh_quad *q, const sray *s, const ut__ray *r, double tmax,
                        double t[4])
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128d tn0 = s->tmin2, tn1 = s->tmin2, m0 = _mm_set1_pd(HUGE_VAL), m1 = m0, e, c;
    int k;
    (void)r;
    for (k = 0; k < 3; k++) {
        __m128 n4 = _mm_load_ps((const float *)((const char *)q + s->qnk[k]));
        __m128 f4 = _mm_load_ps((const float *)((const char *)q + s->qfk[k]));
        tn0 = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(n4), s->o2[k]), s->inv2[k]), tn0);
        tn1 = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(n4, n4)), s->o2[k]),
                                    s->inv2[k]), tn1);
        m0 = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(f4), s->o2[k]), s->inv2[k]), m0);
        m1 = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(f4, f4)), s->o2[k]),
                                   s->inv2[k]), m1);
    }
    e = _mm_set1_pd(1 + 4 * DBL_EPSILON);
    c = _mm_min_pd(_mm_set1_pd(tmax), _mm_set1_pd(DBL_MAX));
    m0 = _mm_min_pd(_mm_mul_pd(m0, e), c);
    m1 = _mm_min_pd(_mm_mul_pd(m1, e), c);
    _mm_storeu_pd(t, tn0);
    _mm_storeu_pd(t + 2, tn1);
    return _mm_movemask_pd(_mm_cmple_pd(tn0, m0)) | _mm_movemask_pd(_mm_cmple_pd(tn1, m1)) << 2;
#else
    int c, mask = 0;
    for (c = 0; c < 4; c++) {             /* child c's planes: b[p][c], 4 floats apart */
        t[c] = ut__slab(&q->b[0][c], 4, r, tmax);
        mask |= (t[c] != HUGE_VAL) << c;
    }
    (void)s;
    return mask;
#endif
}

/* The children a quad has (slots 0 and 1 always; the rest until the first unused one). */
static inline size_t quad_children(const ut__bvh_quad *q)
{
    return 2 + (size_t)(q->count[2] != UT__QUAD_EMPTY) + (size_t)(q->count[3] != UT__QUAD_EMPTY);
}

/* Start fetching what a node waiting on the stack will read: its quad (two lines), or its
 * leaf slots (large scenes do not fit in the caches, and a popped node's data is then on
 * its way). */
#ifdef __GNUC__
#define PREFETCH_NODE(rt, ref, count)                                                      \
    ((count) ? __builtin_prefetch((rt)->leaf_f ? (const void *)((rt)->leaf_f + (ref))      \
                                               : (const void *)((rt)->leaf + (ref)))       \
             : (__builtin_prefetch(&(rt)->bvh4[ref]),                                     \
                __builtin_prefetch((const char *)&(rt)->bvh4[ref] + 64)))
#else
#define PREFETCH_NODE(rt, ref, count) ((void)0)
#endif

/* A traversal stack entry: a quad (count 0) or a leaf, and the entry distance. */
typedef struct entry {
    uint32_t ref, count;
    double   near;
} entry;

/* Closest hit: of the children entered, the nearest (ties: the lower slot) is gone on into
 * at once and the others wait, the farthest deepest, so they are popped nearest first: the
 * order of pushing them all sorted and popping.  Any hit: the lowest slot entered is gone
 * into and the others wait in slot order.  A quad costs one box test per child it has, in
 * node_tests (and the root's box one).  A quad leaves at most 3 entries waiting, and a
 * walk passes through at most DEPTH_SAH + 64 quads (each spans one binary level or more):
 * under STACK. */
bool ut__bvh_closest(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    bool hit = false;
    sray s;
    if (!rt->n_nodes)
        return false;
    sray_init(&s, r);
    if (ut__slab(rt->nodes[0].lo, 1, r, h->t) == HUGE_VAL) {
        tc->cnt->node_tests += nt;
        return false;
    }
    ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    count = rt->nodes[0].count;
    for (;;) {
        if (count) {
            hit |= rt->leaf_f ? ut__leaf_hit_f(tc, rt->leaf_f + ref, count, r, h)
                              : ut__leaf_hit(tc, rt->leaf + ref, count, r, h);
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += quad_children(q);
            mask = slab4(q, &s, r, h->t, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp].count = q->count[c];         \
                     stack[sp++].near = t[c]; PREFETCH_NODE(rt, q->ref[c], q->count[c]); \
                   } while (0)
#define TWO(a, b) do { if (t[a] <= t[b]) { WAIT(b); TAKE(a); } else { WAIT(a); TAKE(b); } \
                     } while (0)
            UT__QUAD_CLOSEST_SWITCH(mask, t)          /* isect.h: the visiting order */
#undef TWO
#undef TAKE
#undef WAIT
        }
        do {        /* a node entered beyond the best hit found since its push is pruned */
            if (sp == 0) {
                tc->cnt->node_tests += nt;
                return hit;
            }
            sp--;
        } while (stack[sp].near > h->t);
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}

bool ut__bvh_any(const ut__tctx *tc, const ut__ray *r)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    sray s;
    if (!rt->n_nodes)
        return false;
    sray_init(&s, r);
    if (ut__slab(rt->nodes[0].lo, 1, r, r->tmax) == HUGE_VAL) {
        tc->cnt->node_tests += nt;
        return false;
    }
    ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    count = rt->nodes[0].count;
    for (;;) {
        if (count) {
            if (rt->leaf_f ? ut__leaf_any_f(tc, rt->leaf_f + ref, count, r)
                           : ut__leaf_any(tc, rt->leaf + ref, count, r)) {
                tc->cnt->node_tests += nt;
                return true;
            }
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += quad_children(q);
            mask = slab4(q, &s, r, r->tmax, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp++].count = q->count[c]; } while (0)
            UT__QUAD_ANY_SWITCH(mask)
#undef TAKE
#undef WAIT
        }
        if (sp == 0) {
            tc->cnt->node_tests += nt;
            return false;
        }
        sp--;
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}
