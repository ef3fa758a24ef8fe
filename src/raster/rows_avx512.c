/* src/raster/rows_avx512.c: the float path's rows eight samples at a time in AVX-512 lanes,
 * compiled for that target alone (GNU C on x86-64) and chosen at run time
 * (ut__rast_rows_pick); elsewhere, or built with -DUT_NO_SIMD or -DUT_NO_WIDE, only
 * the availability check, which says no. */
#include "rast_impl.h"
/* No fused multiply-adds anywhere here (the AVX-512 target has FMA): clang contracts
 * a * b + c within an expression unless told not to; GCC does not under -std=c99. */
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#ifdef UT__WIDE
#include <immintrin.h>
#define UT__TARGET_WIDE __attribute__((target("avx512f")))

/* Can this CPU, under this OS, run ut__rast_draw_tri_wide?  (The compiler's run-time check reads
 * CPUID and whether the OS saves the AVX-512 registers.)  And is the rounding mode
 * round-to-nearest (MXCSR.RC = 0)?  The wide lanes round to nearest whatever the mode;
 * the scalar and SSE2 code follow it, so under another mode only they run. */
bool ut__rast_wide_available(void)
{
    return __builtin_cpu_supports("avx512f") != 0 && (_mm_getcsr() & 0x6000u) == 0;
}

#define WIDE_RN (_MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)
#define WADD(a, b) _mm512_add_round_pd((a), (b), WIDE_RN)
#define WMUL(a, b) _mm512_mul_round_pd((a), (b), WIDE_RN)
#define WADDF(a, b) _mm512_add_round_ps((a), (b), WIDE_RN)
#define WMULF(a, b) _mm512_mul_round_ps((a), (b), WIDE_RN)

/* Bit i set: lane i of e is inside the edge (> 0, or == 0 on a top-left edge). */
UT__TARGET_WIDE static inline unsigned wide_inside(__m512d e, unsigned tl)
{
    const __m512d zero = _mm512_setzero_pd();
    return (unsigned)_mm512_cmp_pd_mask(e, zero, _CMP_GT_OQ) |
           ((unsigned)_mm512_cmp_pd_mask(e, zero, _CMP_EQ_OQ) & tl);
}

/* draw_tri where a row's samples can go eight at a time through AVX-512 lanes: bands (no
 * interleave), and triangles that write depth only, or one sample per pixel straight into
 * RGBA8 (job.direct8) with a flat or a plain Gouraud colour.  Each lane does what draw_tri
 * does for its sample, in the same order: the edge values (A px + B py) + C, the depth
 * (float)((w0 z0 + w1 z1 + w2 z2) / area2) and its "less" test, gouraud_u8's float sums and
 * to_u8's rounding.  The sums and products are the embedded round-to-nearest forms, which
 * a compiler cannot contract into fused multiply-adds (this target has FMA, SSE2 has not),
 * so the image is bit-identical to draw_tri's.  Lanes past the row's run, outside an edge
 * or failing the depth test are masked off, and masked loads and stores do not touch their
 * memory.  Covered samples form one run per row (the edge values are monotone along it),
 * so first / last / covered are the span hook's as draw_tri finds them. */
UT__TARGET_WIDE void ut__rast_draw_tri_wide(const ut__rast_job *j, size_t ti,
                                            const ut__rast_setup *s, int W, int row0, int row1,
                                            uint8_t *col8, float *dep, ut__raster_counts *c,
                                            int owner)
{
    const ut__raster_desc *d = j->d;
    const bool narrow = s->x1 - s->x0 < UT_NARROW, depth = d->depth_test && dep;
    const int kind = ut__rast_wide_kind(j, col8);
    const __m512d offs = _mm512_set_pd(7.5, 6.5, 5.5, 4.5, 3.5, 2.5, 1.5, 0.5);
    const __m512d A0 = _mm512_set1_pd(s->e[0].A), A1 = _mm512_set1_pd(s->e[1].A);
    const __m512d A2 = _mm512_set1_pd(s->e[2].A);
    const __m512d C0 = _mm512_set1_pd(s->e[0].C), C1 = _mm512_set1_pd(s->e[1].C);
    const __m512d C2 = _mm512_set1_pd(s->e[2].C);
    const __m512d Z0 = _mm512_set1_pd((double)s->z[0]), Z1 = _mm512_set1_pd((double)s->z[1]);
    const __m512d Z2 = _mm512_set1_pd((double)s->z[2]), IA = _mm512_set1_pd(s->inv_area);
    const __m512d k255 = _mm512_set1_pd(255.0), half = _mm512_set1_pd(0.5);
    const __m512 fzero = _mm512_setzero_ps(), fone = _mm512_set1_ps(1.0f);
    const __m512 gis = _mm512_set1_ps(s->inv_area_f);
    const unsigned tl0 = s->e[0].top_left ? 0xFFu : 0, tl1 = s->e[1].top_left ? 0xFFu : 0;
    const unsigned tl2 = s->e[2].top_left ? 0xFFu : 0;
    __m512 g[3][3];                 /* Gouraud: corner k's channel ch, edge order */
    const uint32_t word = ut__rast_wide_word(j, ti, kind);
    size_t tests = 0, passes = 0, shaded = 0;
    int y, ya, yb, k, ch;
    for (k = 0; k < 3; k++)
        for (ch = 0; ch < 3; ch++)
            g[k][ch] = _mm512_set1_ps(kind == 2 ? s->v[k]->a[ch] : 0.0f);
    ut__rast_rows_of(j, s, row0, row1, &ya, &yb);
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        const __m512d R0 = _mm512_set1_pd(s->e[0].B * py), R1 = _mm512_set1_pd(s->e[1].B * py);
        const __m512d R2 = _mm512_set1_pd(s->e[2].B * py);
        uint8_t *brow = col8 ? col8 + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        float *drow = dep ? dep + (size_t)(y - row0) * (size_t)W : NULL;
        int xa, xb, xs, first = -1, last = -1, covered = 0;
        ut__rast_run_of(j, s, narrow, py, &xa, &xb);
        /* chunks from the run's first sample: a narrow triangle's row is one chunk (chunks
         * at columns 8 k, whose depth loads a store could forward to, made more of them
         * and measured slower) */
        for (xs = xa; xs <= xb; xs += 8) {
            __m512d px = WADD(_mm512_set1_pd((double)xs), offs);
            __m512d w0 = WADD(WADD(WMUL(A0, px), R0), C0);
            __m512d w1 = WADD(WADD(WMUL(A1, px), R1), C1);
            __m512d w2 = WADD(WADD(WMUL(A2, px), R2), C2);
            unsigned m = xb - xs >= 7 ? 0xFFu : (1u << (xb - xs + 1)) - 1, pass;
            m &= wide_inside(w0, tl0) & wide_inside(w1, tl1) & wide_inside(w2, tl2);
            if (!m)
                continue;
            if (first < 0)
                first = xs + __builtin_ctz(m);
            last = xs + 31 - __builtin_clz(m);
            covered += __builtin_popcount(m);
            pass = m;
            if (depth) {
                __m512d zd = WMUL(WADD(WADD(WMUL(w0, Z0), WMUL(w1, Z1)), WMUL(w2, Z2)), IA);
                __m512 z = _mm512_castps256_ps512(_mm512_cvt_roundpd_ps(zd, WIDE_RN));
                __m512 old = _mm512_maskz_loadu_ps((__mmask16)m, drow + xs);
                pass = (unsigned)_mm512_mask_cmp_ps_mask((__mmask16)m, z, old, _CMP_LT_OQ);
                _mm512_mask_storeu_ps(drow + xs, (__mmask16)pass, z);
                tests += (size_t)__builtin_popcount(m);
                passes += (size_t)__builtin_popcount(pass);
            }
            if (kind && pass) {
                __m256i px8 = _mm256_set1_epi32((int)word);
                if (kind == 2) {
                    __m512 f0 = _mm512_castps256_ps512(_mm512_cvt_roundpd_ps(w0, WIDE_RN));
                    __m512 f1 = _mm512_castps256_ps512(_mm512_cvt_roundpd_ps(w1, WIDE_RN));
                    __m512 f2 = _mm512_castps256_ps512(_mm512_cvt_roundpd_ps(w2, WIDE_RN));
                    for (ch = 0; ch < 3; ch++) {
                        __m512 v = WMULF(WADDF(WADDF(WMULF(f0, g[0][ch]), WMULF(f1, g[1][ch])),
                                               WMULF(f2, g[2][ch])), gis);
                        __m512d dv;
                        __m256i b;
                        v = _mm512_min_ps(_mm512_max_ps(v, fzero), fone);  /* NaN -> 0 */
                        dv = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
                        b = _mm512_cvttpd_epi32(WADD(WMUL(dv, k255), half));
                        px8 = _mm256_or_si256(px8, _mm256_slli_epi32(b, 8 * ch));
                    }
                }
                _mm512_mask_storeu_epi32(brow + 4 * xs, (__mmask16)pass,
                                         _mm512_castsi256_si512(px8));
                shaded += (size_t)__builtin_popcount(pass);
            }
        }
        if (d->span && covered)
            ut__span_report(d, y, first, last, covered, ti, !d->shade && !d->color_attr,
                            owner);
    }
    c->depth_tests += tests;
    c->depth_passes += passes;
    c->pixels_shaded += shaded;
}
#undef WADD
#undef WMUL
#undef WADDF
#undef WMULF
#else
bool ut__rast_wide_available(void)
{
    return false;
}
#endif

