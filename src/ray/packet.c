/* src/ray/packet.c: packets of UT__PACKET (8) rays through the 4-wide BVH, closest hit and
 * any hit (docs/rendering.md, "Ray packets").  A quad's child is entered by the packet when
 * any of its live lanes enters it, by ut__slab's test for each lane with that lane's own
 * limit (closest hit: its best t so far; any hit: its tmax); a leaf's slots are tested for
 * each lane that entered it with the single-ray leaf functions.  A waiting node is popped for
 * the lanes whose entry is not beyond their best t (ties kept), so every primitive that the
 * single-ray walk could find nearest is tested for that lane and the closest-hit rule of
 * ut__hit_update (least t, then least primitive index) gives each lane what ut__bvh_closest
 * gives: the same t, primitive and barycentrics.  The lanes' box tests run in AVX2 (four
 * lanes a register), SSE2 (two) or plain C (ut__slab itself), chosen when the BVH is built
 * (rt->packet); all three compute ut__slab's numbers. */
#include "ray.h"
#include "../core/core.h"
#include <float.h>
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#define PK_SSE2 1
#endif
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#define N UT__PACKET
#define ALL ((1u << N) - 1)

/* The packet's rays as the lane tests read them: per axis origins, 1/d and an all-ones or
 * all-zeros mask where 1/d is negative (the near plane is then the box's hi). */
typedef struct pray {
    double o[3][N], inv[3][N], neg[3][N], tmin[N], lim[N];
} pray;

static void pray_init(pray *p, const ut__ray *r)
{
    int i, k;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            uint64_t m = signbit(r[i].inv[k]) ? ~(uint64_t)0 : 0;
            p->o[k][i] = ut__v3_comp(r[i].o, k);
            p->inv[k][i] = r[i].inv[k];
            memcpy(&p->neg[k][i], &m, sizeof m);
        }
        p->tmin[i] = r[i].tmin;
    }
}

/* Bit i set where lane i enters child c of q below its limit p->lim[i]; near[i] is then its
 * entry distance. */
typedef unsigned (*slab8_fn)(const pray *p, const ut__ray *r, const ut__bvh_quad *q, int c,
                             double near[N]);

static unsigned slab8_c(const pray *p, const ut__ray *r, const ut__bvh_quad *q, int c,
                        double near[N])
{
    unsigned m = 0;
    int i;
    for (i = 0; i < N; i++) {
        near[i] = ut__slab(&q->b[0][c], 4, &r[i], p->lim[i]);
        m |= (unsigned)(near[i] != HUGE_VAL) << i;
    }
    return m;
}

#ifdef PK_SSE2
/* ut__slab in two lanes: max_pd(a, b) is a > b ? a : b, min_pd(a, b) is a < b ? a : b, the
 * scalar test's selections operand for operand. */
static unsigned slab8_sse2(const pray *p, const ut__ray *r, const ut__bvh_quad *q, int c,
                           double near[N])
{
    unsigned m = 0;
    int j, k;
    (void)r;
    for (j = 0; j < N; j += 2) {
        __m128d tn = _mm_loadu_pd(p->tmin + j), mf = _mm_set1_pd(HUGE_VAL), tf;
        for (k = 0; k < 3; k++) {
            __m128d lo = _mm_set1_pd((double)q->b[k][c]), hi = _mm_set1_pd((double)q->b[3 + k][c]);
            __m128d ng = _mm_loadu_pd(p->neg[k] + j), o = _mm_loadu_pd(p->o[k] + j);
            __m128d inv = _mm_loadu_pd(p->inv[k] + j);
            __m128d n = _mm_or_pd(_mm_and_pd(ng, hi), _mm_andnot_pd(ng, lo));
            __m128d f = _mm_or_pd(_mm_and_pd(ng, lo), _mm_andnot_pd(ng, hi));
            tn = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(n, o), inv), tn);
            mf = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(f, o), inv), mf);
        }
        mf = _mm_mul_pd(mf, _mm_set1_pd(1 + 4 * DBL_EPSILON));
        tf = _mm_min_pd(mf, _mm_loadu_pd(p->lim + j));
        _mm_storeu_pd(near + j, tn);
        m |= (unsigned)_mm_movemask_pd(_mm_cmple_pd(tn, tf)) << j;
    }
    return m;
}
#endif

#ifdef UT__RAY_AVX
#include <immintrin.h>
#define AVX2 __attribute__((target("avx2")))

bool ut__packet_avx2_available(void)
{
    return __builtin_cpu_supports("avx2") != 0;
}

/* The same in four lanes (no fused multiply-add). */
AVX2 static unsigned slab8_avx2(const pray *p, const ut__ray *r, const ut__bvh_quad *q, int c,
                                double near[N])
{
    unsigned m = 0;
    int j, k;
    (void)r;
    for (j = 0; j < N; j += 4) {
        __m256d tn = _mm256_loadu_pd(p->tmin + j), mf = _mm256_set1_pd(HUGE_VAL), tf;
        for (k = 0; k < 3; k++) {
            __m256d lo = _mm256_set1_pd((double)q->b[k][c]);
            __m256d hi = _mm256_set1_pd((double)q->b[3 + k][c]);
            __m256d ng = _mm256_loadu_pd(p->neg[k] + j), o = _mm256_loadu_pd(p->o[k] + j);
            __m256d inv = _mm256_loadu_pd(p->inv[k] + j);
            __m256d n = _mm256_blendv_pd(lo, hi, ng), f = _mm256_blendv_pd(hi, lo, ng);
            tn = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(n, o), inv), tn);
            mf = _mm256_min_pd(_mm256_mul_pd(_mm256_sub_pd(f, o), inv), mf);
        }
        mf = _mm256_mul_pd(mf, _mm256_set1_pd(1 + 4 * DBL_EPSILON));
        tf = _mm256_min_pd(mf, _mm256_loadu_pd(p->lim + j));
        _mm256_storeu_pd(near + j, tn);
        m |= (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(tn, tf, _CMP_LE_OQ)) << j;
    }
    return m;
}
#else
bool ut__packet_avx2_available(void)
{
    return false;
}
#endif

int ut__packet_isa(const ut_context *ctx)
{
#ifdef PK_SSE2
    if (ut__test_off(ctx, "sse2-packet"))
        return UT__PACKET_C;
    if (ut__packet_avx2_available() && !ut__test_off(ctx, "avx2-packet"))
        return UT__PACKET_AVX2;
    return UT__PACKET_SSE2;
#else
    (void)ctx;
    return UT__PACKET_C;
#endif
}

static slab8_fn pick(const ut__rt *rt)
{
#ifdef UT__RAY_AVX
    if (rt->packet == UT__PACKET_AVX2)
        return slab8_avx2;
#endif
#ifdef PK_SSE2
    if (rt->packet >= UT__PACKET_SSE2)
        return slab8_sse2;
#endif
    (void)rt;
    return slab8_c;
}

/* A waiting node: a quad (count 0) or a leaf, the lanes that entered it and their entry. */
typedef struct pentry {
    uint32_t ref, count;
    unsigned mask;
    double   near[N];
} pentry;

static int popcount8(unsigned m)
{
    int n = 0;
    for (; m; m &= m - 1)
        n++;
    return n;
}

/* The least entry over the lanes of m (the order children are visited in). */
static double key(const double near[N], unsigned m)
{
    double k = HUGE_VAL;
    int i;
    for (i = 0; i < N; i++)
        if ((m >> i & 1) && near[i] < k)
            k = near[i];
    return k;
}

/* The root's box for each lane of live (one box test each, counted): the lanes that enter. */
static unsigned root_lanes(const ut__tctx *tc, const ut__ray *r, const double lim[N],
                           unsigned live)
{
    unsigned m = 0;
    int i;
    for (i = 0; i < N; i++)
        if ((live >> i & 1) && ut__slab(tc->rt->nodes[0].lo, 1, &r[i], lim[i]) != HUGE_VAL)
            m |= 1u << i;
    tc->cnt->node_tests += (size_t)popcount8(live);
    return m;
}

/* The entered children of quad q for the lanes of mask, into the stack: closest hit visits
 * them by least entry (ties: the lower slot), any hit in slot order.  Returns how many were
 * pushed (the last pushed is visited first). */
static int push_children(const ut__bvh_quad *q, const pray *p, const ut__ray *r, slab8_fn f,
                         unsigned mask, bool closest, pentry *st)
{
    int c, n = 0, j, o[4];
    pentry e[4];
    double k[4];
    for (c = 0; c < 4 && q->count[c] != UT__QUAD_EMPTY; c++) {
        e[c].mask = f(p, r, q, c, e[c].near) & mask;
        e[c].ref = q->ref[c];
        e[c].count = q->count[c];
        if (!e[c].mask)
            continue;
        k[c] = closest ? key(e[c].near, e[c].mask) : (double)c;
        for (j = n; j > 0 && k[o[j - 1]] > k[c]; j--)
            o[j] = o[j - 1];
        o[j] = c;
        n++;
    }
    for (j = n - 1; j >= 0; j--)
        *st++ = e[o[j]];
    return n;
}

unsigned ut__bvh_closest8(const ut__tctx *tc, const ut__ray r[UT__PACKET],
                          ut__hit h[UT__PACKET])
{
    const ut__rt *rt = tc->rt;
    slab8_fn f = pick(rt);
    pentry stack[UT__BVH_STACK];
    pray p;
    unsigned hit = 0;
    int sp = 0, i;
    if (!rt->n_nodes)
        return 0;
    for (i = 0; i < N; i++)
        p.lim[i] = h[i].t;
    stack[0].mask = root_lanes(tc, r, p.lim, ALL);
    if (!stack[0].mask)
        return 0;
    pray_init(&p, r);
    stack[0].ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    stack[0].count = rt->nodes[0].count;
    for (i = 0; i < N; i++)
        stack[0].near[i] = -HUGE_VAL;
    sp = 1;
    while (sp > 0) {
        pentry *e = &stack[--sp];
        unsigned m = 0;
        for (i = 0; i < N; i++)   /* a lane whose entry is beyond its best hit is pruned */
            if ((e->mask >> i & 1) && !(e->near[i] > h[i].t))
                m |= 1u << i;
        if (!m)
            continue;
        if (e->count) {
            for (i = 0; i < N; i++)
                if (m >> i & 1) {
                    bool got = rt->leaf_f
                                   ? ut__leaf_hit_f(tc, rt->leaf_f + e->ref, e->count, &r[i], &h[i])
                                   : ut__leaf_hit(tc, rt->leaf + e->ref, e->count, &r[i], &h[i]);
                    if (got) {
                        hit |= 1u << i;
                        p.lim[i] = h[i].t;
                    }
                }
        } else {
            const ut__bvh_quad *q = &rt->bvh4[e->ref];
            tc->cnt->node_tests += (size_t)popcount8(m) * (2 + (q->count[2] != UT__QUAD_EMPTY) +
                                                           (q->count[3] != UT__QUAD_EMPTY));
            sp += push_children(q, &p, r, f, m, true, stack + sp);
        }
    }
    return hit;
}

unsigned ut__bvh_any8(const ut__tctx *tc, const ut__ray r[UT__PACKET])
{
    const ut__rt *rt = tc->rt;
    slab8_fn f = pick(rt);
    pentry stack[UT__BVH_STACK];
    pray p;
    unsigned done = 0;
    int sp = 0, i;
    if (!rt->n_nodes)
        return 0;
    for (i = 0; i < N; i++)
        p.lim[i] = r[i].tmax;
    stack[0].mask = root_lanes(tc, r, p.lim, ALL);
    if (!stack[0].mask)
        return 0;
    pray_init(&p, r);
    stack[0].ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    stack[0].count = rt->nodes[0].count;
    sp = 1;
    while (sp > 0) {
        pentry *e = &stack[--sp];
        unsigned m = e->mask & ~done;
        if (!m)
            continue;
        if (e->count) {
            for (i = 0; i < N; i++)
                if ((m >> i & 1) &&
                    (rt->leaf_f ? ut__leaf_any_f(tc, rt->leaf_f + e->ref, e->count, &r[i])
                                : ut__leaf_any(tc, rt->leaf + e->ref, e->count, &r[i])))
                    done |= 1u << i;
            if (done == ALL)
                break;
        } else {
            const ut__bvh_quad *q = &rt->bvh4[e->ref];
            tc->cnt->node_tests += (size_t)popcount8(m) * (2 + (q->count[2] != UT__QUAD_EMPTY) +
                                                           (q->count[3] != UT__QUAD_EMPTY));
            sp += push_children(q, &p, r, f, m, false, stack + sp);
        }
    }
    return done;
}
