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

/* A walk's start: false when there is no tree or the ray misses the root's box (one box
 * test, counted), else the root as the node to visit first. */
static inline bool bvh_start(const ut__tctx *tc, const ut__ray *r, double tmax, uint32_t *ref,
                             uint32_t *count)
{
    const ut__rt *rt = tc->rt;
    if (!rt->n_nodes)
        return false;
    if (ut__slab(rt->nodes[0].lo, 1, r, tmax) == HUGE_VAL) {
        tc->cnt->node_tests++;
        return false;
    }
    *ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    *count = rt->nodes[0].count;
    return true;
}

#define WALK_FN(name) walk_##name
#define WALK_ATTR
#define WALK_SRAY sray
#define WALK_SRAY_INIT sray_init
#define WALK_SLAB4 slab4
#include "bvh_walk.h"
#undef WALK_FN
#undef WALK_ATTR
#undef WALK_SRAY
#undef WALK_SRAY_INIT
#undef WALK_SLAB4

#ifdef UT__RAY_AVX
#include <immintrin.h>
#define AVX __attribute__((target("avx")))

bool ut__bvh_avx_available(void)
{
    return __builtin_cpu_supports("avx") != 0;
}

/* The ray in four lanes for slab4_avx. */
typedef struct sray4 {
    __m256d o[3], inv[3], tmin;
    size_t  qnk[3], qfk[3];
} sray4;

AVX static inline void sray4_init(sray4 *s, const ut__ray *r)
{
    sray s1;
    int k;
    sray_init(&s1, r);
    for (k = 0; k < 3; k++) {
        s->o[k] = _mm256_set1_pd(s1.o[k]);
        s->inv[k] = _mm256_set1_pd(s1.inv[k]);
        s->qnk[k] = s1.qnk[k];
        s->qfk[k] = s1.qfk[k];
    }
    s->tmin = _mm256_set1_pd(s1.tmin);
}

/* slab4 with the four children in the four lanes of one AVX register: per lane the same
 * operations in the same order (no fused multiply-add: the target is AVX alone). */
AVX static inline int slab4_avx(const ut__bvh_quad *q, const sray4 *s, const ut__ray *r,
                                  double tmax, double t[4])
{
    __m256d tn = s->tmin, m = _mm256_set1_pd(HUGE_VAL);
    int k;
    (void)r;
    for (k = 0; k < 3; k++) {
        __m256d n4 = _mm256_cvtps_pd(_mm_load_ps((const float *)((const char *)q + s->qnk[k])));
        __m256d f4 = _mm256_cvtps_pd(_mm_load_ps((const float *)((const char *)q + s->qfk[k])));
        tn = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(n4, s->o[k]), s->inv[k]), tn);
        m = _mm256_min_pd(_mm256_mul_pd(_mm256_sub_pd(f4, s->o[k]), s->inv[k]), m);
    }
    m = _mm256_min_pd(_mm256_mul_pd(m, _mm256_set1_pd(1 + 4 * DBL_EPSILON)),
                      _mm256_set1_pd(tmax < DBL_MAX ? tmax : DBL_MAX));
    _mm256_storeu_pd(t, tn);
    return _mm256_movemask_pd(_mm256_cmp_pd(tn, m, _CMP_LE_OQ));
}

#define WALK_FN(name) walk_avx_##name
#define WALK_ATTR AVX
#define WALK_SRAY sray4
#define WALK_SRAY_INIT sray4_init
#define WALK_SLAB4 slab4_avx
#include "bvh_walk.h"
#else
bool ut__bvh_avx_available(void)
{
    return false;
}
#endif

bool ut__bvh_closest(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
#ifdef UT__RAY_AVX
    if (tc->rt->walk_avx)
        return walk_avx_closest(tc, r, h);
#endif
    return walk_closest(tc, r, h);
}

bool ut__bvh_any(const ut__tctx *tc, const ut__ray *r)
{
#ifdef UT__RAY_AVX
    if (tc->rt->walk_avx)
        return walk_avx_any(tc, r);
#endif
    return walk_any(tc, r);
}
