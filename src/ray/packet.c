/* src/ray/packet.c: packets of UT__PACKET (8) rays through the 4-wide BVH, closest hit and
 * any hit (docs/rendering.md, "Ray packets").  A quad's child is entered by the packet when
 * any of its live lanes enters it, by ut__slab's test for each lane with that lane's own
 * limit (closest hit: its best t so far; any hit: its tmax); a leaf's slots are tested for
 * each lane that entered it with the single-ray leaf functions, or with the AVX2 lane tests
 * and lanes that share their triangle-test axes, each triangle once for four lanes
 * (tri4_avx2: ut__tri_test's operations per lane).  A waiting node is popped for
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

static int popcount8(unsigned m)
{
    int n = 0;
    for (; m; m &= m - 1)
        n++;
    return n;
}

/* The packet's rays as the lane tests read them: per axis origins, 1/d and an all-ones or
 * all-zeros mask where 1/d is negative (the near plane is then the box's hi). */
typedef struct pray {
    double o[3][N], inv[3][N], neg[3][N], tmin[N], lim[N];
    double s[3][N];             /* the triangle test's shear constants sx, sy, sz */
    bool   same_k;              /* every lane has lane 0's kx, ky, kz */
    bool   uniform;             /* every lane has lane 0's signs of 1/d: then per axis k */
    int    sel[3];              /* the near plane, k (lo) or 3 + k (hi) */
} pray;

/* A waiting node: a quad (count 0) or a leaf, the lanes that entered it and their entry. */
typedef struct pentry {
    uint32_t ref, count;
    unsigned mask;
    double   near[N];
} pentry;

static void pray_init(pray *p, const ut__ray *r)
{
    int i, k;
    p->same_k = p->uniform = true;
    for (k = 0; k < 3; k++)
        p->sel[k] = signbit(r[0].inv[k]) ? 3 + k : k;
    for (i = 0; i < N; i++) {
        for (k = 0; k < 3; k++) {
            uint64_t m = signbit(r[i].inv[k]) ? ~(uint64_t)0 : 0;
            p->o[k][i] = ut__v3_comp(r[i].o, k);
            p->inv[k][i] = r[i].inv[k];
            memcpy(&p->neg[k][i], &m, sizeof m);
            p->uniform &= (m ? 3 + k : k) == p->sel[k];
        }
        p->s[0][i] = r[i].sx;
        p->s[1][i] = r[i].sy;
        p->s[2][i] = r[i].sz;
        p->tmin[i] = r[i].tmin;
        p->same_k &= r[i].kx == r[0].kx && r[i].ky == r[0].ky && r[i].kz == r[0].kz;
    }
}

/* The children e[0 .. nc - 1] that some lane entered (a mask) onto the stack st, ordered by
 * k (ascending, ties to the lower slot: a stable insertion sort), the first pushed last so
 * that it is popped first.  Returns how many were pushed. */
static UT__INLINE int push_sorted(const pentry *e, const double *k, int nc, pentry *st)
{
    int c, j, n = 0, o[4];
    for (c = 0; c < nc; c++) {
        if (!e[c].mask)
            continue;
        for (j = n; j > 0 && k[o[j - 1]] > k[c]; j--)
            o[j] = o[j - 1];
        o[j] = c;
        n++;
    }
    for (j = n - 1; j >= 0; j--)
        *st++ = e[o[j]];
    return n;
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
        tf = _mm_min_pd(mf, _mm_min_pd(_mm_loadu_pd(p->lim + j), _mm_set1_pd(DBL_MAX)));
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

/* The lanes of the 4-bit mask m as an all-ones / all-zeros lane mask. */
AVX2 static inline __m256d lanes_of(unsigned m)
{
    const __m256i bit = _mm256_set_epi64x(8, 4, 2, 1);
    return _mm256_castsi256_pd(_mm256_cmpeq_epi64(
        _mm256_and_si256(_mm256_set1_epi64x((long long)m), bit), bit));
}

/* The least of the four lanes of x. */
AVX2 static inline double hmin4(__m256d x)
{
    __m128d m = _mm_min_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
    return _mm_cvtsd_f64(_mm_min_sd(m, _mm_unpackhi_pd(m, m)));
}

/* ut__slab for four lanes (origins ox, 1/d iv, negative-direction masks ng, tmin, limits
 * lim) against box c of pl (pl[plane][c] in double: planes lo x y z, hi x y z): ut__slab's
 * operations per lane, the limit capped at DBL_MAX so that an entry of +inf is a miss, as
 * there.  sel: when every lane has the same signs of 1/d, the near plane of each axis (k
 * or 3 + k; the far one is the other), else NULL (per lane by ng).  Returns the lanes that
 * enter (bits 0..3), their entries in *near. */
AVX2 static inline unsigned box4_avx2(const double (*pl)[4], int c, const int *sel,
                                      const __m256d ox[3], const __m256d iv[3],
                                      const __m256d ng[3], __m256d tmin, __m256d lim,
                                      __m256d *near)
{
    __m256d tn = tmin, mf = _mm256_set1_pd(HUGE_VAL), n, f;
#define AXIS(k)                                                                               \
    do {                                                                                      \
        if (sel) {                                                                            \
            n = _mm256_broadcast_sd(&pl[sel[k]][c]);                                          \
            f = _mm256_broadcast_sd(&pl[2 * (k) + 3 - sel[k]][c]);  /* the other plane */   \
        } else {                                                                              \
            __m256d lo = _mm256_broadcast_sd(&pl[k][c]);                                      \
            __m256d hi = _mm256_broadcast_sd(&pl[3 + (k)][c]);                                \
            n = _mm256_blendv_pd(lo, hi, ng[k]);                                              \
            f = _mm256_blendv_pd(hi, lo, ng[k]);                                              \
        }                                                                                     \
        tn = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(n, ox[k]), iv[k]), tn);                \
        mf = _mm256_min_pd(_mm256_mul_pd(_mm256_sub_pd(f, ox[k]), iv[k]), mf);                \
    } while (0)
    AXIS(0);
    AXIS(1);
    AXIS(2);
#undef AXIS
    mf = _mm256_min_pd(_mm256_mul_pd(mf, _mm256_set1_pd(1 + 4 * DBL_EPSILON)),
                       _mm256_min_pd(lim, _mm256_set1_pd(DBL_MAX)));
    *near = tn;
    return (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(tn, mf, _CMP_LE_OQ));
}

/* Group g's rays (lanes 4g .. 4g + 3) in registers for box4_avx2. */
AVX2 static inline void group_avx2(const pray *p, int g, __m256d ox[3], __m256d iv[3],
                                   __m256d ng[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        ox[k] = _mm256_loadu_pd(p->o[k] + 4 * g);
        iv[k] = _mm256_loadu_pd(p->inv[k] + 4 * g);
        ng[k] = _mm256_loadu_pd(p->neg[k] + 4 * g);
    }
}

/* The lanes that enter the root's box (nodes[0]: lo then hi, stride 1), below p->lim. */
AVX2 static unsigned root_avx2(const pray *p, const float *box)
{
    double pl[6][4];
    unsigned m = 0;
    int g, k;
    for (k = 0; k < 6; k++)
        pl[k][0] = box[k];
    for (g = 0; g < 2; g++) {
        __m256d ox[3], iv[3], ng[3], near;
        group_avx2(p, g, ox, iv, ng);
        m |= box4_avx2((const double (*)[4])pl, 0, p->uniform ? p->sel : NULL, ox, iv, ng,
                       _mm256_loadu_pd(p->tmin + 4 * g), _mm256_loadu_pd(p->lim + 4 * g),
                       &near) << 4 * g;
    }
    return m;
}

/* push_children with every child's box tested in one pass over the lanes (box4_avx2, each
 * group of four lanes' rays loaded once for all the children) and the least entry over a
 * child's lanes taken in lanes (the same least value as key's). */
AVX2 static int push_children_avx2(const ut__bvh_quad *q, const pray *p, unsigned mask,
                                   bool closest, pentry *st)
{
    const __m256d inf = _mm256_set1_pd(HUGE_VAL);
    int c, g, nc = ut__quad_children(q);
    pentry e[4];
    double key4[4];
    unsigned em[4] = { 0, 0, 0, 0 };
    __m256d near[4][2];
    double pl[6][4] __attribute__((aligned(32)));
    const int *sel = p->uniform ? p->sel : NULL;
    for (c = 0; c < 6; c++)                 /* the planes in double, once for both groups */
        _mm256_store_pd(pl[c], _mm256_cvtps_pd(_mm_load_ps(q->b[c])));
    for (g = 0; g < 2; g++) {
        __m256d ox[3], iv[3], ng[3], tmin = _mm256_loadu_pd(p->tmin + 4 * g);
        __m256d lim = _mm256_loadu_pd(p->lim + 4 * g);
        group_avx2(p, g, ox, iv, ng);
        for (c = 0; c < nc; c++)
            em[c] |= box4_avx2((const double (*)[4])pl, c, sel, ox, iv, ng, tmin, lim,
                               &near[c][g]) << 4 * g;
    }
    for (c = 0; c < nc; c++) {
        if (!(e[c].mask = em[c] & mask))
            continue;
        e[c].ref = q->ref[c];
        e[c].count = q->count[c];
        _mm256_storeu_pd(e[c].near, near[c][0]);
        _mm256_storeu_pd(e[c].near + 4, near[c][1]);
        key4[c] = !closest ? (double)c
                  : hmin4(_mm256_min_pd(_mm256_blendv_pd(inf, near[c][0], lanes_of(e[c].mask & 15)),
                                        _mm256_blendv_pd(inf, near[c][1],
                                                         lanes_of(e[c].mask >> 4))));
    }
    return push_sorted(e, key4, nc, st);
}

/* The lanes of e whose entry is not beyond their limit (!(near > lim): ties kept). */
AVX2 static unsigned unpruned_avx2(const pray *p, const pentry *e)
{
    unsigned a = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(
        _mm256_loadu_pd(e->near), _mm256_loadu_pd(p->lim), _CMP_NGT_UQ));
    unsigned b = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(
        _mm256_loadu_pd(e->near + 4), _mm256_loadu_pd(p->lim + 4), _CMP_NGT_UQ));
    return (a | b << 4) & e->mask;
}

/* ut__tri_test (isect.h) for lanes j .. j + 3 against the triangle of corners v (9 doubles),
 * the lanes sharing lane 0's axes (p->same_k, r[0]): per lane the same operations in
 * the same order, the limit lim[] (t <= lim, or t < lim when strict: the any-hit test).
 * Returns the lanes of gm (bits 0..3) that hit, their t and barycentrics in t[] and b[][];
 * a lane that passes the sign and determinant tests with an exact zero among U, V, W is
 * decided by ut__tri_test itself (the edge ownership rule), on the rays r. */
AVX2 static unsigned tri4_avx2(const pray *p, int j, const ut__ray *r, const double *v,
                               const double *lim, bool strict, unsigned gm, double t[4],
                               double b[3][4])
{
    const __m256d z = _mm256_setzero_pd();
    const __m256d sign = _mm256_set1_pd(-0.0), inf = _mm256_set1_pd(HUGE_VAL);
    int kx = r[0].kx, ky = r[0].ky, kz = r[0].kz, i;
    __m256d ox = _mm256_loadu_pd(p->o[kx] + j), oy = _mm256_loadu_pd(p->o[ky] + j);
    __m256d oz = _mm256_loadu_pd(p->o[kz] + j);
    __m256d sx = _mm256_loadu_pd(p->s[0] + j), sy = _mm256_loadu_pd(p->s[1] + j);
    __m256d az = _mm256_sub_pd(_mm256_set1_pd(v[kz]), oz);
    __m256d bz = _mm256_sub_pd(_mm256_set1_pd(v[3 + kz]), oz);
    __m256d cz = _mm256_sub_pd(_mm256_set1_pd(v[6 + kz]), oz);
    __m256d ax = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[kx]), ox), _mm256_mul_pd(sx, az));
    __m256d ay = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[ky]), oy), _mm256_mul_pd(sy, az));
    __m256d bx = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[3 + kx]), ox),
                               _mm256_mul_pd(sx, bz));
    __m256d by = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[3 + ky]), oy),
                               _mm256_mul_pd(sy, bz));
    __m256d cx = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[6 + kx]), ox),
                               _mm256_mul_pd(sx, cz));
    __m256d cy = _mm256_sub_pd(_mm256_sub_pd(_mm256_set1_pd(v[6 + ky]), oy),
                               _mm256_mul_pd(sy, cz));
    __m256d U = _mm256_sub_pd(_mm256_mul_pd(cx, by), _mm256_mul_pd(cy, bx));
    __m256d V = _mm256_sub_pd(_mm256_mul_pd(ax, cy), _mm256_mul_pd(ay, cx));
    __m256d W = _mm256_sub_pd(_mm256_mul_pd(bx, ay), _mm256_mul_pd(by, ax));
    __m256d neg = _mm256_or_pd(_mm256_or_pd(_mm256_cmp_pd(U, z, _CMP_LT_OQ),
                                            _mm256_cmp_pd(V, z, _CMP_LT_OQ)),
                               _mm256_cmp_pd(W, z, _CMP_LT_OQ));
    __m256d pos = _mm256_or_pd(_mm256_or_pd(_mm256_cmp_pd(U, z, _CMP_GT_OQ),
                                            _mm256_cmp_pd(V, z, _CMP_GT_OQ)),
                               _mm256_cmp_pd(W, z, _CMP_GT_OQ));
    __m256d det = _mm256_add_pd(_mm256_add_pd(U, V), W);
    __m256d pass = _mm256_andnot_pd(_mm256_and_pd(neg, pos),
                                    _mm256_and_pd(_mm256_cmp_pd(det, z, _CMP_NEQ_OQ),
                                                  _mm256_cmp_pd(_mm256_andnot_pd(sign, det),
                                                                inf, _CMP_LT_OQ)));
    __m256d zr = _mm256_or_pd(_mm256_or_pd(_mm256_cmp_pd(U, z, _CMP_EQ_OQ),
                                           _mm256_cmp_pd(V, z, _CMP_EQ_OQ)),
                              _mm256_cmp_pd(W, z, _CMP_EQ_OQ));
    __m256d T, tt, in;
    unsigned hits, m = 0, zero = (unsigned)_mm256_movemask_pd(_mm256_and_pd(pass, zr)) & gm;
    for (i = 0; zero && i < 4; i++) {
        double bb[3];
        if ((zero >> i & 1) &&
            ut__tri_test(v, v + 3, v + 6, &r[j + i], lim[i], &t[i], bb) &&
            (!strict || t[i] < lim[i])) {
            b[0][i] = bb[0], b[1][i] = bb[1], b[2][i] = bb[2];
            m |= 1u << i;
        }
    }
    pass = _mm256_andnot_pd(zr, pass);
    if (!(_mm256_movemask_pd(pass) & (int)gm))
        return m;
    T = _mm256_mul_pd(_mm256_loadu_pd(p->s[2] + j),
                      _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(U, az), _mm256_mul_pd(V, bz)),
                                    _mm256_mul_pd(W, cz)));
    tt = _mm256_div_pd(T, det);
    in = _mm256_and_pd(_mm256_cmp_pd(tt, _mm256_loadu_pd(p->tmin + j), _CMP_GT_OQ),
                       strict ? _mm256_cmp_pd(tt, _mm256_loadu_pd(lim), _CMP_LT_OQ)
                              : _mm256_cmp_pd(tt, _mm256_loadu_pd(lim), _CMP_LE_OQ));
    hits = (unsigned)_mm256_movemask_pd(_mm256_and_pd(pass, in)) & gm;
    if (hits) {
        double tv[4], bv[3][4];
        _mm256_storeu_pd(tv, tt);
        _mm256_storeu_pd(bv[0], _mm256_div_pd(U, det));
        _mm256_storeu_pd(bv[1], _mm256_div_pd(V, det));
        _mm256_storeu_pd(bv[2], _mm256_div_pd(W, det));
        for (i = 0; i < 4; i++)
            if (hits >> i & 1) {
                t[i] = tv[i];
                b[0][i] = bv[0][i], b[1][i] = bv[1][i], b[2][i] = bv[2][i];
                m |= 1u << i;
            }
    }
    return m;
}

/* Leaf slot j of the leaf at ref: its corners as doubles into v, its primitive and kind. */
static UT__INLINE void leaf_slot(const ut__rt *rt, uint32_t ref, uint32_t j, double v[9],
                                 uint32_t *prim, uint32_t *kind)
{
    if (rt->leaf_f) {
        ut__primf_unpack(rt->leaf_f + ref + j, v, prim, kind);
    } else {
        const ut__bvh_prim *s = rt->leaf + ref + j;
        memcpy(v, s->v, 9 * sizeof *v);
        *prim = s->prim;
        *kind = s->kind;
    }
}

/* The leaf's slots for the lanes of m, closest hit (ut__leaf_hit per lane: the same tests,
 * hits and counts), the lanes sharing their axes: a triangle for four lanes at a time
 * (tri4_avx2), any other primitive lane by lane.  Returns the lanes whose hit changed. */
AVX2 static unsigned leaf_closest_avx2(const ut__tctx *tc, pray *p, const ut__ray *r,
                                       ut__hit *h, uint32_t ref, uint32_t count, unsigned m)
{
    unsigned hit = 0;
    size_t tris = 0;
    uint32_t j;
    for (j = 0; j < count; j++) {
        double v[9];
        uint32_t prim, kind;
        int g, i;
        leaf_slot(tc->rt, ref, j, v, &prim, &kind);
        if (kind != UT__PRIM_TRI) {
            for (i = 0; i < N; i++)
                if ((m >> i & 1) && ut__prim_hit(tc, prim, &r[i], &h[i])) {
                    hit |= 1u << i;
                    p->lim[i] = h[i].t;
                }
            continue;
        }
        tris += (size_t)popcount8(m);
        for (g = 0; g < N; g += 4) {
            unsigned gm = m >> g & 15, ok;
            double t[4], b[3][4];
            if (!gm)
                continue;
            ok = tri4_avx2(p, g, r, v, p->lim + g, false, gm, t, b);
            for (i = 0; ok >> i; i++) {
                double bb[3];
                bb[0] = b[0][i], bb[1] = b[1][i], bb[2] = b[2][i];
                if ((ok >> i & 1) && ut__hit_update(&h[g + i], t[i], prim, bb)) {
                    hit |= 1u << (g + i);
                    p->lim[g + i] = h[g + i].t;
                }
            }
        }
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return hit;
}

/* The same for any hit (ut__leaf_any per lane: each lane stops at its first hit, so its
 * tests are counted up to there).  Returns the lanes found occluded. */
AVX2 static unsigned leaf_any_avx2(const ut__tctx *tc, const pray *p, const ut__ray *r,
                                   uint32_t ref, uint32_t count, unsigned m)
{
    unsigned done = 0;
    size_t tris = 0;
    uint32_t j;
    for (j = 0; j < count && m; j++) {
        double v[9];
        uint32_t prim, kind;
        int g, i;
        leaf_slot(tc->rt, ref, j, v, &prim, &kind);
        if (kind != UT__PRIM_TRI) {
            for (i = 0; i < N; i++)
                if ((m >> i & 1) && ut__prim_any(tc, prim, &r[i]))
                    done |= 1u << i;
            m &= ~done;
            continue;
        }
        tris += (size_t)popcount8(m);
        for (g = 0; g < N; g += 4) {
            double t[4], b[3][4];
            if (m >> g & 15)
                done |= tri4_avx2(p, g, r, v, p->lim + g, true, m >> g & 15, t, b) << g;
        }
        m &= ~done;
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return done;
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
#ifdef PK_SSE2
    if (rt->packet >= UT__PACKET_SSE2)
        return slab8_sse2;
#endif
    (void)rt;
    return slab8_c;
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

/* The root's box for each lane (one box test each, counted): the lanes that enter. */
static unsigned root_lanes(const ut__tctx *tc, const ut__ray *r, const pray *p)
{
    unsigned m = 0;
    int i;
    tc->cnt->node_tests += N;
#ifdef UT__RAY_AVX
    if (tc->rt->packet == UT__PACKET_AVX2)
        return root_avx2(p, tc->rt->nodes[0].lo);
#endif
    for (i = 0; i < N; i++)
        if (ut__slab(tc->rt->nodes[0].lo, 1, &r[i], p->lim[i]) != HUGE_VAL)
            m |= 1u << i;
    return m;
}

/* The entered children of quad q for the lanes of mask, into the stack: closest hit visits
 * them by least entry (ties: the lower slot), any hit in slot order.  Returns how many were
 * pushed (the last pushed is visited first). */
static int push_children(const ut__bvh_quad *q, const pray *p, const ut__ray *r, slab8_fn f,
                         unsigned mask, bool closest, pentry *st)
{
    int c;
    pentry e[4];
    double k[4];
    for (c = 0; c < 4 && q->count[c] != UT__QUAD_EMPTY; c++) {
        e[c].mask = f(p, r, q, c, e[c].near) & mask;
        e[c].ref = q->ref[c];
        e[c].count = q->count[c];
        k[c] = !e[c].mask ? 0 : closest ? key(e[c].near, e[c].mask) : (double)c;
    }
    return push_sorted(e, k, c, st);
}

/* The entered children of q into the stack (push_children, or its AVX2 form). */
static int push_quad(const ut__rt *rt, const ut__bvh_quad *q, const pray *p, const ut__ray *r,
                     slab8_fn f, unsigned mask, bool closest, pentry *st)
{
#ifdef UT__RAY_AVX
    if (rt->packet == UT__PACKET_AVX2)
        return push_children_avx2(q, p, mask, closest, st);
#endif
    (void)rt;
    return push_children(q, p, r, f, mask, closest, st);
}

/* The lanes of e whose entry is not beyond their best hit so far, p->lim (closest hit: a
 * lane entered beyond it is pruned; an entry equal to it is kept). */
static unsigned unpruned(const ut__rt *rt, const pray *p, const pentry *e)
{
    unsigned m = 0;
    int i;
#ifdef UT__RAY_AVX
    if (rt->packet == UT__PACKET_AVX2)
        return unpruned_avx2(p, e);
#endif
    (void)rt;
    for (i = 0; i < N; i++)
        if ((e->mask >> i & 1) && !(e->near[i] > p->lim[i]))
            m |= 1u << i;
    return m;
}

/* Leaf e for the lanes of m, closest hit: four lanes a triangle (leaf_closest_avx2) where
 * the AVX2 lane tests run and the lanes share their axes, else lane by lane through the
 * single-ray leaf functions.  Returns the lanes whose hit changed (their p->lim follows). */
static unsigned leaf_closest(const ut__tctx *tc, pray *p, const ut__ray *r, ut__hit *h,
                             const pentry *e, unsigned m)
{
    const ut__rt *rt = tc->rt;
    unsigned hit = 0;
    int i;
#ifdef UT__RAY_AVX
    if (rt->packet == UT__PACKET_AVX2 && p->same_k)
        return leaf_closest_avx2(tc, p, r, h, e->ref, e->count, m);
#endif
    for (i = 0; i < N; i++)
        if ((m >> i & 1) &&
            (rt->leaf_f ? ut__leaf_hit_f(tc, rt->leaf_f + e->ref, e->count, &r[i], &h[i])
                        : ut__leaf_hit(tc, rt->leaf + e->ref, e->count, &r[i], &h[i]))) {
            hit |= 1u << i;
            p->lim[i] = h[i].t;
        }
    return hit;
}

/* The same for any hit: the lanes of m found occluded. */
static unsigned leaf_any(const ut__tctx *tc, const pray *p, const ut__ray *r,
                         const pentry *e, unsigned m)
{
    const ut__rt *rt = tc->rt;
    unsigned done = 0;
    int i;
#ifdef UT__RAY_AVX
    if (rt->packet == UT__PACKET_AVX2 && p->same_k)
        return leaf_any_avx2(tc, p, r, e->ref, e->count, m);
#endif
    (void)p;
    for (i = 0; i < N; i++)
        if ((m >> i & 1) && (rt->leaf_f ? ut__leaf_any_f(tc, rt->leaf_f + e->ref, e->count, &r[i])
                                        : ut__leaf_any(tc, rt->leaf + e->ref, e->count, &r[i])))
            done |= 1u << i;
    return done;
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
    pray_init(&p, r);
    stack[0].mask = root_lanes(tc, r, &p);
    if (!stack[0].mask)
        return 0;
    stack[0].ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    stack[0].count = rt->nodes[0].count;
    for (i = 0; i < N; i++)
        stack[0].near[i] = -HUGE_VAL;
    sp = 1;
    while (sp > 0) {
        pentry *e = &stack[--sp];
        unsigned m = unpruned(rt, &p, e);
        if (!m)
            continue;
        if (e->count) {
            hit |= leaf_closest(tc, &p, r, h, e, m);
        } else {
            const ut__bvh_quad *q = &rt->bvh4[e->ref];
            tc->cnt->node_tests += (size_t)(popcount8(m) * ut__quad_children(q));
            sp += push_quad(rt, q, &p, r, f, m, true, stack + sp);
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
    pray_init(&p, r);
    stack[0].mask = root_lanes(tc, r, &p);
    if (!stack[0].mask)
        return 0;
    stack[0].ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    stack[0].count = rt->nodes[0].count;
    sp = 1;
    while (sp > 0) {
        pentry *e = &stack[--sp];
        unsigned m = e->mask & ~done;
        if (!m)
            continue;
        if (e->count) {
            done |= leaf_any(tc, &p, r, e, m);
            if (done == ALL)
                break;
        } else {
            const ut__bvh_quad *q = &rt->bvh4[e->ref];
            tc->cnt->node_tests += (size_t)(popcount8(m) * ut__quad_children(q));
            sp += push_quad(rt, q, &p, r, f, m, false, stack + sp);
        }
    }
    return done;
}
