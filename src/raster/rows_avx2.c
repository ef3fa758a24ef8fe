/* src/raster/rows_avx2.c: the float path's rows four samples at a time in AVX2 double lanes,
 * compiled for that target alone (GNU C on x86-64) and chosen at run time
 * (ut__rast_avx2_available) where the AVX-512 rows are not; elsewhere, or built with
 * -DUT_NO_SIMD or -DUT_NO_WIDE, only the availability check, which says no. */
#include "rast_impl.h"
/* No fused multiply-adds anywhere here: the target is AVX2 alone (no FMA), and clang is told
 * not to contract a * b + c within an expression. */
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#ifdef UT__WIDE
#include <immintrin.h>
#define UT__TARGET_AVX2 __attribute__((target("avx2")))

/* Can this CPU, under this OS, run ut__rast_draw_tri_avx2 (the compiler's check reads CPUID
 * and whether the OS saves the YMM registers), in round-to-nearest (MXCSR.RC = 0), the mode
 * the AVX-512 rows need too, so that both wide paths run under the same conditions? */
bool ut__rast_avx2_available(void)
{
    return __builtin_cpu_supports("avx2") != 0 && (_mm_getcsr() & 0x6000u) == 0;
}

/* Entry m: lane i all ones where bit i of m is set (the mask of a masked load, store or
 * blend). */
#define L4(m) { -((m) & 1), -(((m) >> 1) & 1), -(((m) >> 2) & 1), -(((m) >> 3) & 1) }
static const int32_t avx2_lane_masks[16][4] = {
    L4(0), L4(1), L4(2), L4(3), L4(4), L4(5), L4(6), L4(7),
    L4(8), L4(9), L4(10), L4(11), L4(12), L4(13), L4(14), L4(15)
};
#undef L4

UT__TARGET_AVX2 static inline __m128i avx2_lanes(unsigned m)
{
    return _mm_loadu_si128((const __m128i *)(const void *)avx2_lane_masks[m]);
}

/* Gouraud: the three colour bytes of four samples (f0, f1, f2: their edge values as floats)
 * shifted into place and or-ed into px, gouraud_u8's float sums and to_u8's rounding. */
UT__TARGET_AVX2 static inline __m128i avx2_gouraud(const __m128 g[3][3], __m128 gis, __m128 f0,
                                                   __m128 f1, __m128 f2, __m128i px)
{
    const __m128 fzero = _mm_setzero_ps(), fone = _mm_set1_ps(1.0f);
    const __m256d k255 = _mm256_set1_pd(255.0), half = _mm256_set1_pd(0.5);
#define AVX2_CHANNEL(ch)                                                                       \
    do {                                                                                       \
        __m128 v = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(f0, g[0][ch]),                  \
                                                    _mm_mul_ps(f1, g[1][ch])),                 \
                                         _mm_mul_ps(f2, g[2][ch])), gis);                      \
        __m128i b;                                                                             \
        v = _mm_min_ps(_mm_max_ps(v, fzero), fone);              /* NaN -> 0 */                \
        b = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_cvtps_pd(v), k255), half)); \
        px = _mm_or_si128(px, _mm_slli_epi32(b, 8 * (ch)));                                    \
    } while (0)
    AVX2_CHANNEL(0);         /* written out: a loop kept the shift and the loads per channel */
    AVX2_CHANNEL(1);
    AVX2_CHANNEL(2);
#undef AVX2_CHANNEL
    return px;
}

/* One triangle's constants for its rows: the edges' A and C and thresholds, the corners'
 * depths, 1 / area, the Gouraud corners (g[k][ch]: corner k's channel ch, edge order), the
 * base pixel word and the kind (ut__rast_wide_kind). */
typedef struct {
    __m256d A[3], C[3], T[3], Z[3], IA;
    __m128  g[3][3], gis;
    uint32_t word;
    int      kind;
    bool     depth;
} avx2_tri;

/* The samples xs .. xs + 3 of a row (px: their centres, R: the edges' B * y; bit i of m: lane
 * i a candidate; full: all four lanes inside the buffer's row), drawn as draw_tri draws
 * them.  Returns the inside mask; adds the inside lanes to *inside and, with the depth test,
 * the passing ones to *passes. */
UT__TARGET_AVX2 static inline __attribute__((always_inline)) unsigned
avx2_quad(const avx2_tri *t, __m256d px, const __m256d R[3], int xs, unsigned m, bool full,
          float *drow, uint8_t *brow, size_t *inside, size_t *passes)
{
    __m256d w0 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(t->A[0], px), R[0]), t->C[0]);
    __m256d w1 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(t->A[1], px), R[1]), t->C[1]);
    __m256d w2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(t->A[2], px), R[2]), t->C[2]);
    unsigned pass;
    m &= (unsigned)_mm256_movemask_pd(_mm256_and_pd(
        _mm256_and_pd(_mm256_cmp_pd(w0, t->T[0], _CMP_GT_OQ),
                      _mm256_cmp_pd(w1, t->T[1], _CMP_GT_OQ)),
        _mm256_cmp_pd(w2, t->T[2], _CMP_GT_OQ)));
    if (!m)
        return 0;
    *inside += (size_t)__builtin_popcount(m);
    pass = m;
    if (t->depth) {
        __m256d zd = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(w0, t->Z[0]),
                                                               _mm256_mul_pd(w1, t->Z[1])),
                                                 _mm256_mul_pd(w2, t->Z[2])), t->IA);
        __m128 z = _mm256_cvtpd_ps(zd);
        __m128 old = full ? _mm_loadu_ps(drow + xs) : _mm_maskload_ps(drow + xs, avx2_lanes(m));
        pass = m & (unsigned)_mm_movemask_ps(_mm_cmp_ps(z, old, _CMP_LT_OQ));
        if (full)
            _mm_storeu_ps(drow + xs, _mm_blendv_ps(old, z, _mm_castsi128_ps(avx2_lanes(pass))));
        else
            _mm_maskstore_ps(drow + xs, avx2_lanes(pass), z);
        *passes += (size_t)__builtin_popcount(pass);
    }
    if (t->kind && pass) {
        __m128i px4 = _mm_set1_epi32((int)t->word);
        if (t->kind == 2)
            px4 = avx2_gouraud(t->g, t->gis, _mm256_cvtpd_ps(w0), _mm256_cvtpd_ps(w1),
                               _mm256_cvtpd_ps(w2), px4);
        if (full) {
            __m128i *p = (__m128i *)(void *)(brow + 4 * xs);
            _mm_storeu_si128(p, _mm_blendv_epi8(_mm_loadu_si128(p), px4, avx2_lanes(pass)));
        } else {
            _mm_maskstore_epi32((int *)(void *)(brow + 4 * xs), avx2_lanes(pass), px4);
        }
    }
    return m;
}

/* ut__rast_draw_tri_wide's rows (the same triangles, the same contract: each lane does what
 * draw_tri does for its sample, in the same order) four samples at a time: the edge values
 * and depths in double lanes, the Gouraud sums in float lanes, masks by compare and movemask.
 * Four lanes inside the buffer's row load, blend and store whole: the caller owns the rows
 * (a band's, or the one-thread immediate frame), so lanes left out are rewritten with their
 * own values (masked loads after masked stores stalled); at the row's end masked loads and
 * stores (vmaskmov) do not touch the memory past it.  A row's whole quads come first, then
 * its last, partial one.  This target has no FMA, so nothing is contracted and the image is
 * bit-identical to draw_tri's. */
UT__TARGET_AVX2 void ut__rast_draw_tri_avx2(const ut__rast_job *j, size_t ti,
                                            const ut__rast_setup *s, int W, int row0, int row1,
                                            uint8_t *col8, float *dep, ut__raster_counts *c,
                                            int owner)
{
    const ut__raster_desc *d = j->d;
    const bool narrow = s->x1 - s->x0 < UT_NARROW, span = d->span != NULL;
    const __m256d offs = _mm256_set_pd(3.5, 2.5, 1.5, 0.5), four = _mm256_set1_pd(4.0);
    avx2_tri t;
    size_t inside = 0, passes = 0;
    int y, ya, yb, k, ch;
    t.depth = d->depth_test && dep;
    t.kind = ut__rast_wide_kind(j, col8);
    t.word = ut__rast_wide_word(j, ti, t.kind);
    for (k = 0; k < 3; k++) {
        t.A[k] = _mm256_set1_pd(s->e[k].A);
        t.C[k] = _mm256_set1_pd(s->e[k].C);
        t.T[k] = _mm256_set1_pd(ut__edge_bias(&s->e[k]));   /* > T: inside */
        t.Z[k] = _mm256_set1_pd((double)s->z[k]);
        for (ch = 0; ch < 3; ch++)
            t.g[k][ch] = _mm_set1_ps(t.kind == 2 ? s->v[k]->a[ch] : 0.0f);
    }
    t.IA = _mm256_set1_pd(s->inv_area);
    t.gis = _mm_set1_ps(s->inv_area_f);
    ut__rast_rows_of(j, s, row0, row1, &ya, &yb);
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        uint8_t *brow = col8 ? col8 + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        float *drow = dep ? dep + (size_t)(y - row0) * (size_t)W : NULL;
        int xa, xb, xs, first = -1, last = -1, covered = 0;
        __m256d R[3], px;
        unsigned m;
        ut__rast_run_of(j, s, narrow, py, &xa, &xb);
        if (xa > xb)
            continue;
        if (y < yb) {    /* the next row's ends, while this one is drawn */
            if (drow) {
                _mm_prefetch((const char *)(drow + W + xa), _MM_HINT_T0);
                _mm_prefetch((const char *)(drow + W + xb), _MM_HINT_T0);
            }
            if (brow) {
                _mm_prefetch((const char *)(brow + 4 * (W + xa)), _MM_HINT_T0);
                _mm_prefetch((const char *)(brow + 4 * (W + xb)), _MM_HINT_T0);
            }
        }
        for (k = 0; k < 3; k++)
            R[k] = _mm256_set1_pd(s->e[k].B * py);
        px = _mm256_add_pd(_mm256_set1_pd((double)xa), offs);     /* exact: x + 1/2 */
        for (xs = xa; xs <= xb; xs += 4, px = _mm256_add_pd(px, four)) {
            m = xb - xs >= 3 ? avx2_quad(&t, px, R, xs, 0xFu, true, drow, brow, &inside, &passes)
                             : avx2_quad(&t, px, R, xs, (1u << (xb - xs + 1)) - 1, xs + 3 < W,
                                         drow, brow, &inside, &passes);
            if (span && m) {
                if (first < 0)
                    first = xs + __builtin_ctz(m);
                last = xs + 31 - __builtin_clz(m);
                covered += __builtin_popcount(m);
            }
        }
        if (span && covered)
            ut__span_report(d, y, first, last, covered, ti, !d->shade && !d->color_attr,
                            owner);
    }
    if (t.depth) {
        c->depth_tests += inside;
        c->depth_passes += passes;
    }
    c->pixels_shaded += t.kind ? (t.depth ? passes : inside) : 0;
}
#else
bool ut__rast_avx2_available(void)
{
    return false;
}
#endif
