/* src/raster/rast.c: float-path rasterization of triangles and lines into bands of samples,
 * with the top-left rule, per-sample depth "less", flat / attribute / shader colour,
 * slope-scaled depth offset, supersampling and the resolve filters.  See raster.h. */
#include "raster.h"
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif
/* UT__WIDE: an AVX-512 row loop, compiled for that target alone and chosen at run time
 * (wide_available), where GNU C on x86-64 can do both; see draw_tri_wide. */
#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__) && !defined(UT_NO_SIMD) && \
    !defined(UT_NO_WIDE) && !defined(_WIN32)     /* (MinGW: no 64-byte stack alignment) */
#define UT__WIDE 1
#include <immintrin.h>
#define UT__TARGET_WIDE __attribute__((target("avx512f")))
#endif
/* No fused multiply-adds anywhere here (the AVX-512 target has FMA): clang contracts
 * a * b + c within an expression unless told not to; GCC does not under -std=c99. */
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#define BAND_ROWS 16
#define NARROW 8              /* row masks: at most this many candidates (draw_tri) */
#define PREFETCH 6            /* triangles ahead */

/* round(clamp(c) * 255), as ut__unorm8 (src/core/image.c), inlined for the resolve loop:
 * the product is exact in double, so floor(p + 0.5) rounds correctly (ties up). */
static uint8_t to_u8(float c)
{
    if (!(c > 0.0f))                        /* also NaN */
        return 0;
    if (c >= 1.0f)
        return 255;
    return (uint8_t)((double)c * 255 + 0.5);
}

/* to_u8 over n floats (n a multiple of 4).  The SSE2 lanes compute what to_u8 does:
 * max_ps(c, 0) is 0 for NaN (it returns its second operand then), the clamped value times
 * 255 is exact in double, and truncating c 255 + 0.5 >= 0 is its floor. */
static void to_u8_row(const float *src, uint8_t *dst, size_t n)
{
    size_t i = 0;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128d k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    for (; i + 8 <= n; i += 8) {
        __m128 a = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(src + i), zero), one);
        __m128 b = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(src + i + 4), zero), one);
        __m128i a0 = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(a), k255), half));
        __m128i a1 = _mm_cvttpd_epi32(_mm_add_pd(
            _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(a, a)), k255), half));
        __m128i b0 = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(b), k255), half));
        __m128i b1 = _mm_cvttpd_epi32(_mm_add_pd(
            _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(b, b)), k255), half));
        __m128i ia = _mm_unpacklo_epi64(a0, a1), ib = _mm_unpacklo_epi64(b0, b1);
        __m128i p = _mm_packus_epi16(_mm_packs_epi32(ia, ib), _mm_setzero_si128());
        _mm_storel_epi64((__m128i *)(void *)(dst + i), p);
    }
#endif
    for (; i < n; i++)
        dst[i] = to_u8(src[i]);
}

/* Fill n items of `size` bytes with copies of *item: one, then doubling copies. */
static void fill_copies(void *dst, const void *item, size_t size, size_t n)
{
    char *d = dst;
    size_t done = 1;
    if (n == 0)
        return;
    memcpy(d, item, size);
    while (done < n) {
        size_t k = done < n - done ? done : n - done;
        memcpy(d + size * done, d, size * k);
        done += k;
    }
}

/* Fill n RGBA samples with one colour. */
static void fill4(float *dst, const float rgba[4], size_t n)
{
    fill_copies(dst, rgba, 4 * sizeof(float), n);
}

/* Edge a->b as E(p) = (A px + B py) + C, evaluated in that order, with A, B, C computed in
 * double from the endpoints in canonical (lexicographic) order and then multiplied by the
 * sign (+1 if the triangle's edge runs as the canonical one, -1 if not).  The triangle on
 * the other side of a shared edge computes the same canonical values and the opposite sign,
 * and rounding to nearest is symmetric, so the two values at any sample are exact
 * negations.  Products of float coordinates (and of centres x + 1/2) are exact in double, so
 * B py may be computed once per row without changing a bit; a sum rounds once, so |E| errs
 * by about 2^-52 of its terms (far below a sample at any coordinate < 2^24). */
typedef struct edge {
    double A, B, C;
    bool   top_left;        /* in the triangle's own direction */
} edge;

static double edge_eval(const edge *e, double px, double py)
{
    return e->A * px + e->B * py + e->C;
}

static bool lex_less(float ax, float ay, float bx, float by)
{
    return ax < bx || (ax == bx && ay < by);
}

/* per-triangle setup pieces, inlined into their one or two callers (1.5 % of a frame's
 * instructions were the calls) */
static UT__INLINE void edge_setup(edge *e, float ax, float ay, float bx, float by)
{
    float dx = bx - ax, dy = by - ay;
    double cax, cay, cbx, cby, sign;
    e->top_left = dy < 0 || (dy == 0 && dx > 0);
    if (lex_less(ax, ay, bx, by)) {
        cax = ax; cay = ay; cbx = bx; cby = by; sign = 1;
    } else {
        cax = bx; cay = by; cbx = ax; cby = ay; sign = -1;
    }
    /* (b - a) x (p - a) = (cay - cby) px + (cbx - cax) py + ((cby - cay) cax - (cbx - cax) cay) */
    e->A = sign * (cay - cby);
    e->B = sign * (cbx - cax);
    e->C = sign * ((cby - cay) * cax - (cbx - cax) * cay);
}

static bool inside(const edge *e, double v)
{
    return v > 0 || (v == 0 && e->top_left);
}

/* The row span's bounds: the crossing of edge k with row py is about m py + q (centre
 * x + 1/2 = -(B py + C) / A).  lo[k] holds (m, q) for an edge with A > 0 (it bounds the
 * span on the left), else (0, -SPAN_FAR); hi[k] the same for A < 0 on the right.  An edge
 * whose crossing may be more than a quarter sample off (see span_lines) bounds nothing:
 * the exact tests at the span's ends decide. */
#define SPAN_FAR 1e30
typedef struct setup {
    edge  e[3];
    double lo[3][2], hi[3][2];
    const ut__rvert *v[3];  /* in edge order: e[k] is opposite v[k] */
    float z[3];
    double inv_area;        /* 1 / (w0 + w1 + w2): the edge values sum to the doubled area */
    float inv_area_f;       /* (float)inv_area, for the float attribute interpolation */
    int   x0, y0, x1, y1;   /* sample bounding box, inclusive */
    bool  valid;
} setup;

/* Fill s->lo and s->hi from the edges (vertices xo, yo in edge order).  For coordinates
 * below M = max |x|, |y| + 1, |B| <= 2M, |py| <= M and |C| <= 4 M^2, so the crossing
 * -(B py + C) / A rounds B py + C with an error of at most 2^-52 (|B py| + |C|) < 2^-49 M^2,
 * and m py + q adds about as much again: under 2^-48 M^2 / |A| in all, a quarter sample when
 * |A| >= 2^-46 M^2 (inside the row span's one sample of widening).  Flatter edges, or M
 * over 2^20, get no line. */
static void span_lines(setup *s, const float *xo, const float *yo)
{
    double M = 1, lim;
    int k;
    for (k = 0; k < 3; k++) {
        double ax = fabs(xo[k]), ay = fabs(yo[k]);
        M = ax + 1 > M ? ax + 1 : M;
        M = ay + 1 > M ? ay + 1 : M;
    }
    lim = M * M * (1.0 / 70368744177664.0);         /* 2^-46 M^2 */
    for (k = 0; k < 3; k++) {
        const edge *e = &s->e[k];
        double m = 0, q = 0;
        bool line = M <= 1048576.0 && fabs(e->A) >= lim;
        if (line) {
            double ia = -1.0 / e->A;
            m = e->B * ia;
            q = e->C * ia - 0.5;
        }
        s->lo[k][0] = line && e->A > 0 ? m : 0;
        s->lo[k][1] = line && e->A > 0 ? q : -SPAN_FAR;
        s->hi[k][0] = line && e->A < 0 ? m : 0;
        s->hi[k][1] = line && e->A < 0 ? q : SPAN_FAR;
    }
}

/* ceilf(v) for 0 <= v < 2^31 */
static int ceil_pos(float v)
{
    int i = (int)v;
    return i + ((float)i < v);
}

/* The scaled corners of t (x, y times s samples per pixel), its doubled signed area and
 * its sample box inside [0, W) x [0, H) (box[] = x0, y0, x1, y1): false if degenerate, not
 * finite or off screen.  tri_setup's first half, and all the OpenCL engine's host needs of
 * a triangle (its kernel does the rest, kernels/zbuf.cl). */
static UT__INLINE double tri_scaled(const ut__rtri *t, float s, float x[3], float y[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        x[k] = t->v[k].x * s;
        y[k] = t->v[k].y * s;
    }
    return ((double)x[1] - x[0]) * ((double)y[2] - y[0]) -
           ((double)y[1] - y[0]) * ((double)x[2] - x[0]);
}

static UT__INLINE bool tri_box(const ut__rtri *t, float s, int W, int H, float x[3],
                               float y[3], double *area, int box[4])
{
    float minx, maxx, miny, maxy;
    int k;
    *area = tri_scaled(t, s, x, y);
    for (k = 0; k < 3; k++)
        if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(t->v[k].z))
            return false;
    if (*area == 0 || !isfinite(*area))
        return false;
    /* finite: plain comparisons give fminf's and fmaxf's values, without their calls */
    minx = x[0] < x[1] ? x[0] : x[1];
    minx = x[2] < minx ? x[2] : minx;
    maxx = x[0] > x[1] ? x[0] : x[1];
    maxx = x[2] > maxx ? x[2] : maxx;
    miny = y[0] < y[1] ? y[0] : y[1];
    miny = y[2] < miny ? y[2] : miny;
    maxy = y[0] > y[1] ? y[0] : y[1];
    maxy = y[2] > maxy ? y[2] : maxy;
    /* centres px + 0.5 in [minx, maxx] */
    if (maxx < 0.5f || maxy < 0.5f || minx > W - 0.5f || miny > H - 0.5f)
        return false;
    /* ceilf and floorf of values in (0, W) and [0, H): truncation does it (inline, where
     * SSE2 has no rounding instruction) */
    box[0] = minx <= 0.5f ? 0 : ceil_pos(minx - 0.5f);
    box[1] = miny <= 0.5f ? 0 : ceil_pos(miny - 0.5f);
    box[2] = maxx >= W - 0.5f ? W - 1 : (int)(maxx - 0.5f);
    box[3] = maxy >= H - 0.5f ? H - 1 : (int)(maxy - 0.5f);
    return box[0] <= box[2] && box[1] <= box[3];
}

/* tri_setup's second half, from tri_box's outputs: orient the triangle so that E01(v2) > 0,
 * build its edges (and, when wider than a row mask, its row-span lines). */
static UT__INLINE void tri_setup_boxed(const ut__rtri *t, const float x[3], const float y[3],
                                       double area, const int box[4], float zoff, setup *st)
{
    float xo[3], yo[3];
    int k, ord[3] = { 0, 1, 2 };
    if (area < 0) {
        ord[1] = 2;
        ord[2] = 1;
    }
    st->inv_area = 1.0 / fabs(area);
    st->inv_area_f = (float)st->inv_area;
    for (k = 0; k < 3; k++) {
        xo[k] = x[ord[k]];
        yo[k] = y[ord[k]];
        st->v[k] = &t->v[ord[k]];
        st->z[k] = t->v[ord[k]].z + zoff;
    }
    /* edge k is opposite vertex k: e0 = v1->v2, e1 = v2->v0, e2 = v0->v1 */
    edge_setup(&st->e[0], xo[1], yo[1], xo[2], yo[2]);
    edge_setup(&st->e[1], xo[2], yo[2], xo[0], yo[0]);
    edge_setup(&st->e[2], xo[0], yo[0], xo[1], yo[1]);
    if (box[2] - box[0] >= NARROW)      /* narrower ones use their box, not row spans */
        span_lines(st, xo, yo);
    st->x0 = box[0];
    st->y0 = box[1];
    st->x1 = box[2];
    st->y1 = box[3];
    st->valid = true;
}

/* Scale the triangle by s (samples per pixel), orient it, build its edges and bounding box
 * inside [0, W) x [0, H) samples; false if degenerate, not finite or off screen. */
static bool tri_setup(const ut__rtri *t, float s, int W, int H, float zoff, setup *st)
{
    float x[3], y[3];
    double area;
    int box[4];
    st->valid = false;
    if (!tri_box(t, s, W, H, x, y, &area, box))
        return false;
    tri_setup_boxed(t, x, y, area, box, zoff, st);
    return true;
}

/* The samples of row py that can be inside: the interval where every edge function is >= 0,
 * widened by one sample on each side (the exact per-sample test decides, so the crossing
 * may be found by a multiplication with -1/A, a few ulps off).  Inlined: draw_tri_wide's
 * call into SSE2 code with the AVX-512 registers in use cost a fifth of a frame. */
static UT__INLINE void row_span(const setup *s, double py, int *xa, int *xb)
{
    double lo = s->x0, hi = s->x1 + 1.0, v;
    int k;
    for (k = 0; k < 3; k++) {         /* branch-free: max and min over the three lines */
        v = s->lo[k][0] * py + s->lo[k][1];
        lo = v > lo ? v : lo;
        v = s->hi[k][0] * py + s->hi[k][1];
        hi = v < hi ? v : hi;
    }
    if (!(lo <= hi + 2)) {              /* empty (or NaN) */
        *xa = 1;
        *xb = 0;
        return;
    }
    /* x0 <= lo and lo <= hi + 2 <= x1 + 3 here, so truncation is floor */
    *xa = (int)lo - 1;
    *xb = hi >= s->x1 ? s->x1 : (int)hi + 1;
    if (*xa < s->x0) *xa = s->x0;
    if (*xb > s->x1) *xb = s->x1;
}

/* Slope-scaled offset (glPolygonOffset's form): factor * max(|dz/dx|, |dz/dy|) per output
 * pixel + units * 2^-23 (the float depth resolution just below 1). */
static float depth_offset(const ut__rtri *t, float factor, float units)
{
    float x1 = t->v[1].x - t->v[0].x, y1 = t->v[1].y - t->v[0].y;
    float x2 = t->v[2].x - t->v[0].x, y2 = t->v[2].y - t->v[0].y;
    float z1 = t->v[1].z - t->v[0].z, z2 = t->v[2].z - t->v[0].z;
    float area = x1 * y2 - y1 * x2, dzdx, dzdy, m;
    if (factor == 0 && units == 0)
        return 0;
    if (area == 0 || !isfinite(area))
        return units * (1.0f / 8388608.0f);
    dzdx = (z1 * y2 - z2 * y1) / area;
    dzdy = (z2 * x1 - z1 * x2) / area;
    m = fmaxf(fabsf(dzdx), fabsf(dzdy));
    return factor * m + units * (1.0f / 8388608.0f);
}


typedef struct job {
    const ut__raster_desc *d;
    const ut__rtri  *tris;
    size_t           n_tris;
    const ut__rline *lines;
    size_t           n_lines;
    float           *out;            /* RGBA floats, or NULL */
    uint8_t         *out_u8;         /* RGBA bytes, or NULL */
    bool             plain_gouraud;  /* screen-linear colour attributes, no shader: the
                                        samples take gouraud_sample / gouraud_u8 */
    bool             wide;           /* draw_tri_wide may run (the CPU has AVX-512) */
    bool             direct8;        /* one sample per pixel, box, bytes only, no lines:
                                        bands shade straight into out_u8 (what the resolve
                                        would write: to_u8 of each sample) */
    setup           *setups;         /* interleaves: one per triangle (every engine draws
                                        every triangle); bands set up as they draw */
    const int32_t   *boxes;          /* per triangle: its sample box x0, y0, x1, y1, or
                                        y0 = -1 when not drawn (binning and bands' setups) */
    int32_t         *own_boxes;      /* boxes, when made here (else the caller's) */
    uint32_t        *bin_tris;       /* triangle indices by band, in drawing order */
    size_t          *bin_tri_start;  /* n_bands + 1 */
    uint32_t        *bin_lines;
    size_t          *bin_line_start;
    float           *scratch_color;  /* per worker */
    float           *scratch_depth;
    size_t           scratch_px;     /* samples per worker */
    ut__raster_counts *counts;       /* per band */
} job;

/* Attributes at sample position (px, py) from its edge values w0, w1, w2. */
static void interp_attr(const ut__raster_desc *d, const setup *s, float w0, float w1, float w2,
                        float *attr)
{
    int k;
    if (d->interp == UT__INTERP_PERSPECTIVE) {
        float q0 = w0 * s->v[0]->inv_w, q1 = w1 * s->v[1]->inv_w, q2 = w2 * s->v[2]->inv_w;
        float iq = 1.0f / (q0 + q1 + q2);
        for (k = 0; k < d->n_attr; k++)
            attr[k] = (q0 * s->v[0]->a[k] + q1 * s->v[1]->a[k] + q2 * s->v[2]->a[k]) * iq;
    } else {
        float is = s->inv_area_f;               /* affine: one reciprocal per triangle */
        for (k = 0; k < d->n_attr; k++)
            attr[k] = (w0 * s->v[0]->a[k] + w1 * s->v[1]->a[k] + w2 * s->v[2]->a[k]) * is;
    }
}

/* Gouraud's plane equations straight into the sample (interp_attr's arithmetic). */
static inline void gouraud_sample(const setup *s, const ut__rtri *t, float w0, float w1,
                                  float w2, float *dst)
{
    float is = s->inv_area_f;
    const float *a0 = s->v[0]->a, *a1 = s->v[1]->a, *a2 = s->v[2]->a;
    dst[0] = (w0 * a0[0] + w1 * a1[0] + w2 * a2[0]) * is;
    dst[1] = (w0 * a0[1] + w1 * a1[1] + w2 * a2[1]) * is;
    dst[2] = (w0 * a0[2] + w1 * a1[2] + w2 * a2[2]) * is;
    dst[3] = t->rgba[3];
}

/* gouraud_sample then to_u8 of each channel, into dst[0..3]; in SSE2 lanes where available,
 * which do the same single-precision products and sums in the same order (and to_u8_row's
 * conversion). */
static inline void gouraud_u8(const setup *s, const ut__rtri *t, float w0, float w1, float w2,
                              uint8_t *dst)
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128d k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    const __m128 rgb = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    __m128 c = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(w0), _mm_loadu_ps(s->v[0]->a)),
                                     _mm_mul_ps(_mm_set1_ps(w1), _mm_loadu_ps(s->v[1]->a))),
                          _mm_mul_ps(_mm_set1_ps(w2), _mm_loadu_ps(s->v[2]->a)));
    __m128i lo, hi, p;
    c = _mm_mul_ps(c, _mm_set1_ps(s->inv_area_f));
    c = _mm_or_ps(_mm_and_ps(rgb, c), _mm_andnot_ps(rgb, _mm_set1_ps(t->rgba[3])));
    c = _mm_min_ps(_mm_max_ps(c, zero), one);
    lo = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(c), k255), half));
    hi = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(c, c)), k255),
                                     half));
    p = _mm_packs_epi32(_mm_unpacklo_epi64(lo, hi), _mm_setzero_si128());
    p = _mm_packus_epi16(p, _mm_setzero_si128());
    {
        int32_t v = _mm_cvtsi128_si32(p);
        memcpy(dst, &v, 4);
    }
#else
    float c[4];
    gouraud_sample(s, t, w0, w1, w2, c);
    to_u8_row(c, dst, 4);
#endif
}

static void shade_sample(const ut__raster_desc *d, const setup *s, const ut__rtri *t, float px,
                         float py, float w0, float w1, float w2, float *dst)
{
    float attr[UT__RA_MAX];
    if (d->n_attr > 0)
        interp_attr(d, s, w0, w1, w2, attr);
    if (d->shade) {
        float ax[UT__RA_MAX], ay[UT__RA_MAX];
        int k;
        if (d->derivs && d->n_attr > 0) {
            /* one output pixel over = ss samples; the interpolant is exact off the triangle */
            float S = (float)d->ss;
            interp_attr(d, s, edge_eval(&s->e[0], px + S, py), edge_eval(&s->e[1], px + S, py),
                        edge_eval(&s->e[2], px + S, py), ax);
            interp_attr(d, s, edge_eval(&s->e[0], px, py + S), edge_eval(&s->e[1], px, py + S),
                        edge_eval(&s->e[2], px, py + S), ay);
            for (k = 0; k < d->n_attr; k++) {
                ax[k] -= attr[k];
                ay[k] -= attr[k];
            }
            d->shade(d->shade_user, t, attr, ax, ay, dst);
        } else {
            d->shade(d->shade_user, t, attr, NULL, NULL, dst);
        }
    } else if (d->color_attr) {
        dst[0] = attr[0];
        dst[1] = attr[1];
        dst[2] = attr[2];
        dst[3] = t->rgba[3];
    } else {
        memcpy(dst, t->rgba, 4 * sizeof(float));
    }
}

/* Does sample (x, y) belong to owner e under the description's interleave?  Ownership is
 * by output pixel, so all samples of a pixel go to one engine. */
static bool owns(const ut__raster_desc *d, int e, int x, int y)
{
    int px = x / d->ss, py = y / d->ss;
    switch (d->interleave) {
    case UT__IL_SGI: return (py % 4) * 5 + (px % 5) == e;
    case UT__IL_SCANLINE: return py % d->engines == e;
    case UT__IL_TILES: {
        int tiles_x = (d->w + 15) / 16;
        return ((py / 16) * tiles_x + px / 16) % d->engines == e;
    }
    default: return true;
    }
}

void ut__span_report(const ut__raster_desc *d, int y, int first, int last, int covered,
                     size_t ti, bool flat, int owner)
{
    ut__span sp;
    sp.y = y;
    sp.first = first;
    sp.last = last;
    sp.covered = covered;
    sp.tri = (uint32_t)ti;
    sp.flat = flat;
    sp.owner = owner;
    d->span(d->span_user, &sp);
}

/* Per-sample counters of one triangle. */
typedef struct tri_counts { size_t tests, passes, shaded; } tri_counts;

/* The covered sample x of a row (edge values w0, w1, w2): depth test, then shade.  Inlined
 * into both of draw_tri's loops (a call per sample cost about 5 % of a frame's
 * instructions). */
static UT__INLINE void draw_sample(const job *j, const setup *s, const ut__rtri *t, int x,
                                   double py, double w0, double w1, double w2, float *crow,
                                   uint8_t *brow, float *drow, tri_counts *n)
{
    const ut__raster_desc *d = j->d;
    float z = (float)((w0 * s->z[0] + w1 * s->z[1] + w2 * s->z[2]) * s->inv_area);
    if (d->depth_test) {
        n->tests++;
        if (!(z < drow[x]))
            return;
        n->passes++;
        drow[x] = z;
    }
    if (!d->tris_depth_only) {
        if (brow) {           /* straight into the 8-bit image (job.direct8) */
            float c[4];
            if (j->plain_gouraud) {
                gouraud_u8(s, t, (float)w0, (float)w1, (float)w2, &brow[4 * x]);
            } else {
                shade_sample(d, s, t, (float)(x + 0.5), (float)py, (float)w0, (float)w1,
                             (float)w2, c);
                to_u8_row(c, &brow[4 * x], 4);
            }
        } else if (j->plain_gouraud) {
            gouraud_sample(s, t, (float)w0, (float)w1, (float)w2, &crow[4 * x]);
        } else {
            shade_sample(d, s, t, (float)(x + 0.5), (float)py, (float)w0, (float)w1,
                         (float)w2, &crow[4 * x]);
        }
        n->shaded++;
    }
}

/* Bit i set: sample xa + i of the row is inside all three edges (i < n <= NARROW); w[k][i]
 * gets edge k's value there, (A_k (xa + i + 1/2) + B_k py) + C_k with r[k] = B_k py: the
 * same exact product and sums, in the same order, as the per-sample test, and SSE2 lanes
 * round as scalar code does.  Lanes past n may be set: the caller masks them. */
static unsigned row_mask(const setup *s, int xa, int n, const double r[3],
                         double w[3][NARROW])
{
    unsigned m = 0;
    int i;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128d zero = _mm_setzero_pd(), two = _mm_set1_pd(2.0);
    const __m128d a0 = _mm_set1_pd(s->e[0].A), a1 = _mm_set1_pd(s->e[1].A);
    const __m128d a2 = _mm_set1_pd(s->e[2].A);
    const __m128d b0 = _mm_set1_pd(r[0]), b1 = _mm_set1_pd(r[1]), b2 = _mm_set1_pd(r[2]);
    const __m128d c0 = _mm_set1_pd(s->e[0].C), c1 = _mm_set1_pd(s->e[1].C);
    const __m128d c2 = _mm_set1_pd(s->e[2].C);
    const __m128d t0 = _mm_castsi128_pd(_mm_set1_epi32(s->e[0].top_left ? -1 : 0));
    const __m128d t1 = _mm_castsi128_pd(_mm_set1_epi32(s->e[1].top_left ? -1 : 0));
    const __m128d t2 = _mm_castsi128_pd(_mm_set1_epi32(s->e[2].top_left ? -1 : 0));
    __m128d px = _mm_set_pd(xa + 1.5, xa + 0.5);
    for (i = 0; i < n; i += 2) {          /* the three edges on two samples at a time */
        __m128d e0 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a0, px), b0), c0);
        __m128d e1 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a1, px), b1), c1);
        __m128d e2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a2, px), b2), c2);
        __m128d in0 = _mm_or_pd(_mm_cmpgt_pd(e0, zero), _mm_and_pd(_mm_cmpeq_pd(e0, zero), t0));
        __m128d in1 = _mm_or_pd(_mm_cmpgt_pd(e1, zero), _mm_and_pd(_mm_cmpeq_pd(e1, zero), t1));
        __m128d in2 = _mm_or_pd(_mm_cmpgt_pd(e2, zero), _mm_and_pd(_mm_cmpeq_pd(e2, zero), t2));
        _mm_storeu_pd(&w[0][i], e0);
        _mm_storeu_pd(&w[1][i], e1);
        _mm_storeu_pd(&w[2][i], e2);
        m |= (unsigned)_mm_movemask_pd(_mm_and_pd(_mm_and_pd(in0, in1), in2)) << i;
        px = _mm_add_pd(px, two);
    }
#else
    for (i = 0; i < n; i++) {
        double px = xa + i + 0.5;
        bool in = true;
        int k;
        for (k = 0; k < 3; k++) {
            double e = s->e[k].A * px + r[k] + s->e[k].C;
            w[k][i] = e;
            in &= inside(&s->e[k], e);
        }
        m |= (unsigned)in << i;
    }
#endif
    return m;
}

static int lowest_bit(unsigned m)      /* m != 0 */
{
#ifdef __GNUC__
    return __builtin_ctz(m);
#else
    int i = 0;
    while (!(m & 1u)) {
        m >>= 1;
        i++;
    }
    return i;
#endif
}

#ifdef UT__WIDE
/* Can this CPU, under this OS, run draw_tri_wide?  (The compiler's run-time check reads
 * CPUID and whether the OS saves the AVX-512 registers.)  And is the rounding mode
 * round-to-nearest (MXCSR.RC = 0)?  The wide lanes round to nearest whatever the mode;
 * the scalar and SSE2 code follow it, so under another mode only they run. */
static bool wide_available(void)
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
UT__TARGET_WIDE static void draw_tri_wide(const job *j, size_t ti, const setup *s, int W,
                                          int row0, int row1, uint8_t *col8, float *dep,
                                          ut__raster_counts *c, int owner)
{
    const ut__raster_desc *d = j->d;
    const ut__rtri *t = &j->tris[ti];
    const bool narrow = s->x1 - s->x0 < NARROW, depth = d->depth_test && dep;
    const int kind = !col8 || d->tris_depth_only ? 0 : j->plain_gouraud ? 2 : 1;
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
    uint32_t word = 0;              /* flat: the RGBA8 colour; Gouraud: alpha << 24 */
    size_t tests = 0, passes = 0, shaded = 0;
    int y, ya, yb, k, ch;
    for (k = 0; k < 3; k++)
        for (ch = 0; ch < 3; ch++)
            g[k][ch] = _mm512_set1_ps(kind == 2 ? s->v[k]->a[ch] : 0.0f);
    if (kind == 1)
        word = (uint32_t)to_u8(t->rgba[0]) | (uint32_t)to_u8(t->rgba[1]) << 8 |
               (uint32_t)to_u8(t->rgba[2]) << 16 | (uint32_t)to_u8(t->rgba[3]) << 24;
    else if (kind == 2)
        word = (uint32_t)to_u8(t->rgba[3]) << 24;
    ya = s->y0 > row0 ? s->y0 : row0;
    yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        const __m512d R0 = _mm512_set1_pd(s->e[0].B * py), R1 = _mm512_set1_pd(s->e[1].B * py);
        const __m512d R2 = _mm512_set1_pd(s->e[2].B * py);
        uint8_t *brow = col8 ? col8 + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        float *drow = dep ? dep + (size_t)(y - row0) * (size_t)W : NULL;
        int xa, xb, xs, first = -1, last = -1, covered = 0;
        if (narrow) {
            xa = s->x0;
            xb = s->x1;
        } else {
            row_span(s, py, &xa, &xb);
        }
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
static bool wide_available(void)
{
    return false;
}
#endif

/* Draw triangle ti's samples in rows [row0, row1) (buffer row 0 = sample row row0); owner is
 * the band or, with an interleave, the engine (which then draws only its own samples).
 * A row whose candidates (the box of a triangle at most NARROW samples wide, else the
 * row span) number at most NARROW is tested all at once into a bit mask, without a branch
 * per sample (most rows, in a fine mesh); a longer one finds the ends of its covered run
 * and fills between. */
static void draw_tri(job *j, size_t ti, const setup *s, int W, int row0, int row1, float *col,
                     uint8_t *col8, float *dep, ut__raster_counts *c, int owner)
{
    const ut__raster_desc *d = j->d;
    const ut__rtri *t = &j->tris[ti];
    const edge *e0 = &s->e[0], *e1 = &s->e[1], *e2 = &s->e[2];
    bool il = d->interleave != UT__IL_BANDS, narrow = s->x1 - s->x0 < NARROW;
    tri_counts n = { 0, 0, 0 };
#ifdef UT__WIDE
    if (j->wide && !il &&
        (d->tris_depth_only || (col8 && !d->shade && (j->plain_gouraud || !d->color_attr)))) {
        draw_tri_wide(j, ti, s, W, row0, row1, col8, dep, c, owner);
        return;
    }
#endif
#define INSIDE1(e, r, px) inside((e), (e)->A * (px) + (r) + (e)->C)
#define INSIDE3(x) (INSIDE1(e0, r0, (x) + 0.5) & INSIDE1(e1, r1, (x) + 0.5) & \
                    INSIDE1(e2, r2, (x) + 0.5))     /* one branch, not three */
    int x, y, ya, yb, i;
    ya = s->y0 > row0 ? s->y0 : row0;
    yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        double r0 = e0->B * py, r1 = e1->B * py, r2 = e2->B * py;     /* exact */
        int xa, xb, first = -1, last = -1, covered = 0;
        float *crow = col ? col + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        uint8_t *brow = col8 ? col8 + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        float *drow = dep ? dep + (size_t)(y - row0) * (size_t)W : NULL;
        if (narrow) {
            xa = s->x0;
            xb = s->x1;
        } else {
            row_span(s, py, &xa, &xb);
        }
        if (!il && xb - xa < NARROW) {
            /* a short run: all its candidates at once, a branch per covered sample only */
            double r[3], w[3][NARROW];
            unsigned m;
            r[0] = r0;
            r[1] = r1;
            r[2] = r2;
            m = xa > xb ? 0 : row_mask(s, xa, xb - xa + 1, r, w) & ((2u << (xb - xa)) - 1);
            while (m) {
                i = lowest_bit(m);
                m &= m - 1;
                if (first < 0)
                    first = xa + i;
                last = xa + i;
                covered++;
                draw_sample(j, s, t, xa + i, py, w[0][i], w[1][i], w[2][i], crow, brow, drow,
                            &n);
            }
        } else {
            /* Each edge value is monotone along the row (an exact product, then two
             * roundings, and rounding is monotone), so the covered samples form one
             * interval: find its ends, and the samples between need no test. */
            if (!il) {
                while (xa <= xb && !INSIDE3(xa))
                    xa++;
                while (xb > xa && !INSIDE3(xb))
                    xb--;
            }
            for (x = xa; x <= xb; x++) {
                double px = x + 0.5;
                if (il && (!owns(d, owner, x, y) || !INSIDE3(x)))
                    continue;
                if (first < 0)
                    first = x;
                last = x;
                covered++;
                draw_sample(j, s, t, x, py, e0->A * px + r0 + e0->C, e1->A * px + r1 + e1->C,
                            e2->A * px + r2 + e2->C, crow, brow, drow, &n);
            }
        }
        if (d->span && covered)
            ut__span_report(d, y, first, last, covered, ti, !d->shade && !d->color_attr,
                            owner);
    }
    c->depth_tests += n.tests;
    c->depth_passes += n.passes;
    c->pixels_shaded += n.shaded;
#undef INSIDE3
#undef INSIDE1
}

/* A line of one output pixel's width (ss samples) by a DDA over sample centres along its
 * major axis.  Endpoints are ordered along that axis first, so a segment drawn from either
 * end covers the same samples; the interval is half-open [start, end), so segments meeting
 * at a vertex do not both draw it. */
static void draw_line(job *j, const ut__rline *l, int W, int row0, int row1, float *col,
                      float *dep, ut__raster_counts *c)
{
    const ut__raster_desc *d = j->d;
    float S = (float)d->ss;
    float x0 = l->x[0] * S, y0 = l->y[0] * S, z0 = l->z[0];
    float x1 = l->x[1] * S, y1 = l->y[1] * S, z1 = l->z[1];
    int H = d->h * d->ss, half = d->ss / 2, i, k;
    bool xmajor;
    if (!isfinite(x0) || !isfinite(y0) || !isfinite(x1) || !isfinite(y1))
        return;
    xmajor = fabsf(x1 - x0) >= fabsf(y1 - y0);
    if ((xmajor && (x1 < x0 || (x1 == x0 && y1 < y0))) || (!xmajor && y1 < y0)) {
        float t;
        t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
        t = z0; z0 = z1; z1 = t;
    }
    {
        float a = xmajor ? x0 : y0, b = xmajor ? x1 : y1;
        float lo = xmajor ? 0 : (float)row0, hi = xmajor ? (float)W : (float)row1;
        int i0, i1;
        if (b - a <= 0 || a >= hi || b <= lo)
            return;
        i0 = (int)ceilf(fmaxf(a - 0.5f, lo - 1));
        i1 = (int)ceilf(fminf(b - 0.5f, hi)) - 1;     /* last centre < b */
        if (i0 < (int)lo) i0 = (int)lo;
        for (i = i0; i <= i1; i++) {
            float cm = i + 0.5f, t = (cm - a) / (b - a), minor, z;
            int m;
            if (t < 0 || t >= 1)
                continue;
            minor = xmajor ? y0 + t * (y1 - y0) : x0 + t * (x1 - x0);
            z = z0 + t * (z1 - z0);
            if (!(minor > -2.0f * S) || !(minor < (xmajor ? (float)H : (float)W) + 2.0f * S))
                continue;
            m = (int)floorf(minor) - half;
            for (k = 0; k < d->ss; k++, m++) {
                int x = xmajor ? i : m, y = xmajor ? m : i;
                size_t o;
                if (x < 0 || x >= W || y < row0 || y >= row1 || y >= H)
                    continue;
                o = (size_t)(y - row0) * (size_t)W + (size_t)x;
                if (d->lines_depth_test) {
                    c->depth_tests++;
                    if (!(z <= dep[o]))
                        continue;
                    c->depth_passes++;
                }
                memcpy(&col[4 * o], l->rgba, 4 * sizeof(float));
                c->line_pixels++;
            }
        }
    }
}

/* Box resolve of output rows [prow0, prow1) whose samples start at col: the mean of each
 * pixel's S x S samples, into floats or straight into 8-bit RGBA (round(clamp(c) * 255),
 * ut__unorm8) while the rows are still in cache. */
static void resolve_rows(job *j, const float *col, int prow0, int prow1)
{
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S, x, y, k;
    for (y = prow0; y < prow1; y++) {
        float *fo = j->out ? j->out + 4 * (size_t)y * (size_t)d->w : NULL;
        uint8_t *bo = j->out_u8 ? j->out_u8 + 4 * (size_t)y * (size_t)d->w : NULL;
        const float *src = &col[4 * (size_t)((y - prow0) * S) * (size_t)W];
        if (S == 1) {
            if (fo)
                memcpy(fo, src, 4 * sizeof(float) * (size_t)d->w);
            if (bo)
                to_u8_row(src, bo, 4 * (size_t)d->w);
            continue;
        }
        for (x = 0; x < d->w; x++) {
            float acc[4] = { 0, 0, 0, 0 };
            int sy, sx;
            for (sy = 0; sy < S; sy++)
                for (sx = 0; sx < S; sx++) {
                    const float *p = &col[4 * ((size_t)((y - prow0) * S + sy) * W + x * S + sx)];
                    for (k = 0; k < 4; k++)
                        acc[k] += p[k];
                }
            for (k = 0; k < 4; k++) {
                float v = acc[k] / (float)(S * S);
                if (fo)
                    fo[4 * x + k] = v;
                if (bo)
                    bo[4 * x + k] = to_u8(v);
            }
        }
    }
}

#define SETUP_CHUNK 4096

/* Start fetching a triangle's three cache lines (172 bytes). */
static void prefetch_tri(const ut__rtri *t)
{
#ifdef __GNUC__
    const char *p = (const char *)t;
    __builtin_prefetch(p);
    __builtin_prefetch(p + 64);
    __builtin_prefetch(p + 128);
#else
    (void)t;
#endif
}

/* Triangle i's setup (it is drawn: j->boxes has its box), its depth offset included. */
static void setup_of(const job *j, size_t i, setup *s)
{
    const ut__raster_desc *d = j->d;
    const ut__rtri *t = &j->tris[i];
    float zoff = d->depth_test ? depth_offset(t, d->offset_factor, d->offset_units) : 0;
    float x[3], y[3];
    double area = tri_scaled(t, (float)d->ss, x, y);
    tri_setup_boxed(t, x, y, area, &j->boxes[4 * i], zoff, s);
}

static void draw_band(void *user, size_t band, int worker)
{
    job *j = user;
    const ut__raster_desc *d = j->d;
    ut__raster_counts *c = &j->counts[band];
    int S = d->ss, W = d->w * S;
    int prow0 = (int)band * BAND_ROWS, prow1 = prow0 + BAND_ROWS;
    int row0, row1;
    float *col = j->direct8 ? NULL : j->scratch_color + (size_t)worker * j->scratch_px * 4;
    float *dep = j->scratch_depth ? j->scratch_depth + (size_t)worker * j->scratch_px : NULL;
    uint8_t *col8 = j->direct8 ? j->out_u8 + 4 * (size_t)prow0 * (size_t)d->w : NULL;
    size_t n, i;
    if (prow1 > d->h)
        prow1 = d->h;
    row0 = prow0 * S;
    row1 = prow1 * S;
    n = (size_t)(row1 - row0) * (size_t)W;
    if (col8) {
        uint8_t bg[4];
        for (i = 0; i < 4; i++)
            bg[i] = to_u8(d->background[i]);
        fill_copies(col8, bg, 4, n);
    } else {
        fill4(col, d->background, n);
    }
    if (dep) {
        float one = 1.0f;
        fill_copies(dep, &one, sizeof one, n);
    }
    for (i = j->bin_tri_start[band]; i < j->bin_tri_start[band + 1]; i++) {
        setup s;
        /* a band's triangles lie all over the array: fetch a few ahead */
        if (i + PREFETCH < j->bin_tri_start[band + 1])
            prefetch_tri(&j->tris[j->bin_tris[i + PREFETCH]]);
        /* set up here, not in a per-triangle array: a triangle is small and most lie in
         * one band, so this is about as much arithmetic and far less memory traffic */
        setup_of(j, j->bin_tris[i], &s);
        draw_tri(j, j->bin_tris[i], &s, W, row0, row1, col, col8, dep, c, (int)band);
    }
    if (col8)               /* direct8 has no lines, and its samples are the pixels */
        return;
    for (i = j->bin_line_start[band]; i < j->bin_line_start[band + 1]; i++)
        draw_line(j, &j->lines[j->bin_lines[i]], W, row0, row1, col, dep, c);
    resolve_rows(j, col, prow0, prow1);
}

/* One image engine of an interleave: its own samples of every triangle, in order, into the
 * shared full-frame buffers (j->scratch_*, one frame). */
static void draw_engine(void *user, size_t e, int worker)
{
    job *j = user;
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S;
    size_t i;
    (void)worker;
    for (i = 0; i < j->n_tris; i++)
        if (j->setups[i].valid)
            draw_tri(j, i, &j->setups[i], W, 0, d->h * S, j->scratch_color, NULL,
                     j->scratch_depth, &j->counts[e], (int)e);
}

/* The separable pixel-level tent after the box resolve, clamped at the borders (raster.h). */
ut_status ut__resolve_tent(ut_context *ctx, int w, int h, ut__filter f, float *rgba)
{
    static const float k3[3] = { 1, 2, 1 }, k5[5] = { 1, 2, 4, 2, 1 };
    const float *kw = f == UT__FILTER_TENT3 ? k3 : k5;
    int r = f == UT__FILTER_TENT3 ? 1 : 2, pass, x, y, i, c;
    float norm = f == UT__FILTER_TENT3 ? 4.0f : 10.0f;
    size_t npx = (size_t)w * (size_t)h;
    float *tmp;
    if (f == UT__FILTER_BOX || w < 1 || h < 1)
        return UT_OK;
    if (!(tmp = ut__calloc(ctx, npx, 4 * sizeof(float))))
        return ut__nomem(ctx, "the resolve filter buffer");
    for (pass = 0; pass < 2; pass++) {
        const float *src = pass ? tmp : rgba;
        float *dst = pass ? rgba : tmp;
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++)
                for (c = 0; c < 4; c++) {
                    float acc = 0;
                    for (i = -r; i <= r; i++) {
                        int xx = pass ? x : x + i, yy = pass ? y + i : y;
                        if (xx < 0) xx = 0;
                        if (xx >= w) xx = w - 1;
                        if (yy < 0) yy = 0;
                        if (yy >= h) yy = h - 1;
                        acc += kw[i + r] * src[4 * ((size_t)yy * w + xx) + c];
                    }
                    dst[4 * ((size_t)y * w + x) + c] = acc / norm;
                }
    }
    ut__free(ctx, tmp);
    return UT_OK;
}

/* Interleaves: every triangle's setup (every engine draws every triangle). */
static void setup_chunk(void *user, size_t chunk, int worker)
{
    job *j = user;
    size_t i, end = (chunk + 1) * SETUP_CHUNK;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    for (i = chunk * SETUP_CHUNK; i < end; i++) {
        j->setups[i].valid = j->boxes[4 * i + 1] >= 0;
        if (j->setups[i].valid)
            setup_of(j, i, &j->setups[i]);
    }
}

void ut__raster_boxes(const ut__rtri *tris, size_t n, int w, int h, int ss, int32_t *boxes)
{
    size_t i;
    for (i = 0; i < n; i++) {
        float x[3], y[3];
        double area;
        int box[4];
        if (i + 2 * PREFETCH < n)   /* a stream the hardware may not run far enough ahead on */
            prefetch_tri(&tris[i + 2 * PREFETCH]);
        if (!tri_box(&tris[i], (float)ss, w * ss, h * ss, x, y, &area, box)) {
            box[0] = box[2] = box[3] = 0;
            box[1] = -1;
        }
        memcpy(&boxes[4 * i], box, sizeof box);
    }
}

/* The box pass shared by both engines' float paths: each triangle's sample box (box[1] = -1
 * when it is not drawn), then the bins of the bands its rows touch. */
typedef struct box_job {
    const ut__raster_desc *d;
    const ut__rtri *tris;
    size_t          n;
    int32_t        *boxes;       /* 4 per triangle */
    const int32_t  *use;         /* the boxes binned: boxes, or the caller's d->boxes */
} box_job;

static void box_chunk(void *user, size_t chunk, int worker)
{
    box_job *bj = user;
    size_t a = chunk * SETUP_CHUNK, end = a + SETUP_CHUNK;
    (void)worker;
    if (end > bj->n)
        end = bj->n;
    ut__raster_boxes(bj->tris + a, end - a, bj->d->w, bj->d->h, bj->d->ss, bj->boxes + 4 * a);
}

/* ut__bin's body, inlined where rows is a known function (the triangles' box_rows: a call
 * per triangle and pass cost about as much as the rest of the loop) */
static UT__INLINE ut_status bin_impl(ut_context *ctx, size_t n, ut__rows_fn rows,
                                    const void *user, int rows_per_band, int n_bands,
                                    uint32_t **items, size_t **start)
{
    size_t i, *fill;
    int pass, b, shift = -1;
    *items = NULL;
    for (b = 0; b < 30; b++)
        if (rows_per_band == 1 << b)
            shift = b;
    *start = ut__calloc(ctx, (size_t)n_bands + 1, sizeof **start);
    fill = ut__calloc(ctx, (size_t)n_bands + 1, sizeof *fill);
    if (!*start || !fill) {
        ut__free(ctx, fill);
        return ut__nomem(ctx, "raster bins");
    }
    for (pass = 0; pass < 2; pass++) {      /* 0: count per band; 1: place in order */
        if (pass == 1) {
            for (b = 0; b < n_bands; b++)
                (*start)[b + 1] += (*start)[b];
            *items = ut__alloc_array(ctx, (*start)[n_bands] ? (*start)[n_bands] : 1,
                                     sizeof **items);
            if (!*items) {
                ut__free(ctx, fill);
                return ut__nomem(ctx, "raster bins");
            }
            memcpy(fill, *start, (size_t)n_bands * sizeof *fill);
        }
        for (i = 0; i < n; i++) {
            int r0, r1, b1;
            if (!rows(user, i, &r0, &r1))
                continue;
            /* a shift where the band height is a power of two (an integer division costs
             * more than the rest of this loop); rows above the screen go to band 0 */
            r0 = r0 < 0 ? 0 : r0;
            r1 = r1 < 0 ? 0 : r1;
            b = shift >= 0 ? r0 >> shift : r0 / rows_per_band;
            b1 = shift >= 0 ? r1 >> shift : r1 / rows_per_band;
            for (; b <= b1 && b < n_bands; b++) {
                if (pass == 0)
                    (*start)[b + 1]++;
                else
                    (*items)[fill[b]++] = (uint32_t)i;
            }
        }
    }
    ut__free(ctx, fill);
    return UT_OK;
}

static bool box_rows(const void *user, size_t i, int *r0, int *r1)
{
    const int32_t *box = &((const box_job *)user)->use[4 * i];
    *r0 = box[1];
    *r1 = box[3];
    return *r0 >= 0;
}

/* *boxes (d->boxes, or made here: then also *owned, which the caller frees) and the bins of
 * the n triangles; *n_skipped counts those not drawn.  On failure nothing is left
 * allocated. */
static ut_status box_and_bin(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                             size_t n, int threads, int n_bands, const int32_t **boxes,
                             int32_t **owned, uint32_t **items, size_t **start,
                             size_t *n_skipped)
{
    box_job bj;
    ut_status st = UT_OK;
    size_t i;
    *items = NULL;
    *start = NULL;
    *owned = NULL;
    bj.d = d;
    bj.tris = tris;
    bj.n = n;
    bj.boxes = NULL;
    if (d->boxes) {
        bj.use = d->boxes;
    } else {
        if (!(bj.boxes = *owned = ut__alloc_array(ctx, n ? 4 * n : 4, sizeof **owned)))
            return ut__nomem(ctx, "raster bins");
        bj.use = bj.boxes;
        st = ut__parallel_for(ctx, threads, (n + SETUP_CHUNK - 1) / SETUP_CHUNK, box_chunk,
                              &bj);
    }
    if (st != UT_OK ||
        (st = bin_impl(ctx, n, box_rows, &bj, BAND_ROWS * d->ss, n_bands, items, start)) !=
            UT_OK) {
        ut__free(ctx, *owned);
        ut__free(ctx, *items);
        ut__free(ctx, *start);
        *owned = NULL;
        *items = NULL;
        *start = NULL;
        return st;
    }
    *boxes = bj.use;
    *n_skipped = 0;
    for (i = 0; i < n; i++)
        *n_skipped += bj.use[4 * i + 1] < 0;
    return UT_OK;
}

/* Sample rows a line can touch: its y extent widened by its width. */
static bool line_rows(const ut__raster_desc *d, const ut__rline *l, int *r0, int *r1)
{
    float S = (float)d->ss;
    float y0 = fminf(l->y[0], l->y[1]) * S - S, y1 = fmaxf(l->y[0], l->y[1]) * S + S;
    float H = (float)(d->h * d->ss);
    if (!(y1 >= 0) || !(y0 < H))
        return false;
    *r0 = y0 <= 0 ? 0 : (int)y0;
    *r1 = y1 >= H ? d->h * d->ss - 1 : (int)y1;
    return true;
}

ut_status ut__bin(ut_context *ctx, size_t n, ut__rows_fn rows, const void *user,
                  int rows_per_band, int n_bands, uint32_t **items, size_t **start)
{
    return bin_impl(ctx, n, rows, user, rows_per_band, n_bands, items, start);
}

static bool line_rows_of(const void *user, size_t i, int *r0, int *r1)
{
    const job *j = user;
    return line_rows(j->d, &j->lines[i], r0, r1);
}

/* The interleaved split: one full frame of samples, `engines` work items, then the lines
 * (on this thread: a line crosses every engine's pixels) and the resolve. */
static ut_status draw_interleaved(ut_context *ctx, job *j, int threads, ut__raster_counts *counts)
{
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S, H = d->h * S, e;
    size_t n = (size_t)W * (size_t)H, i;
    ut_status st;
    if (d->engines < 1 || d->engines > 1024)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad engine count %d", d->engines);
    j->scratch_px = n;
    j->scratch_color = ut__calloc(ctx, n, 4 * sizeof(float));
    j->scratch_depth = ut__calloc(ctx, n, sizeof(float));
    j->counts = ut__calloc(ctx, (size_t)d->engines + 1, sizeof *j->counts);
    if (!j->scratch_color || !j->scratch_depth || !j->counts)
        return ut__nomem(ctx, "the interleaved frame buffers");
    fill4(j->scratch_color, d->background, n);
    for (i = 0; i < n; i++)
        j->scratch_depth[i] = 1.0f;
    if ((st = ut__parallel_for(ctx, threads, (size_t)d->engines, draw_engine, j)) != UT_OK)
        return st;
    for (i = 0; i < j->n_lines; i++)
        draw_line(j, &j->lines[i], W, 0, H, j->scratch_color, j->scratch_depth,
                  &j->counts[d->engines]);
    resolve_rows(j, j->scratch_color, 0, d->h);
    for (e = 0; e <= d->engines; e++) {
        counts->pixels_shaded += j->counts[e].pixels_shaded;
        counts->depth_tests += j->counts[e].depth_tests;
        counts->depth_passes += j->counts[e].depth_passes;
        counts->line_pixels += j->counts[e].line_pixels;
        if (d->engine_samples && e < d->engines)
            d->engine_samples[e] = j->counts[e].pixels_shaded;
    }
    counts->scratch_bytes = n * 5 * sizeof(float) +
                            j->n_tris * (sizeof *j->setups +
                                         (j->own_boxes ? 4 * sizeof *j->boxes : 0));
    if (d->filter != UT__FILTER_BOX && j->out)
        st = ut__resolve_tent(ctx, d->w, d->h, d->filter, j->out);
    return st;
}

ut_status ut__raster_draw(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                          size_t n_tris, const ut__rline *lines, size_t n_lines, float *out,
                          ut__raster_counts *counts)
{
    job j;
    int b, n_bands, threads = d->threads > 0 ? d->threads : ctx->threads;
    ut_status st;
    bool need_depth = d->depth_test || d->lines_depth_test;
    memset(counts, 0, sizeof *counts);
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || d->n_attr < 0 ||
        d->n_attr > UT__RA_MAX || n_tris >= UINT32_MAX || n_lines >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad description");
    memset(&j, 0, sizeof j);
    j.d = d;
    j.tris = tris;
    j.n_tris = n_tris;
    j.lines = lines;
    j.n_lines = n_lines;
    j.out = out;
    j.out_u8 = d->out_u8;
    j.plain_gouraud = !d->shade && d->color_attr && d->interp == UT__INTERP_AFFINE;
    j.wide = wide_available() && !ut__test_off(ctx, "wide-rows");
    n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    if ((st = box_and_bin(ctx, d, tris, n_tris, threads, n_bands, &j.boxes, &j.own_boxes,
                          &j.bin_tris, &j.bin_tri_start, &counts->tris_degenerate)) != UT_OK ||
        (st = ut__bin(ctx, n_lines, line_rows_of, &j, BAND_ROWS * d->ss, n_bands,
                      &j.bin_lines, &j.bin_line_start)) != UT_OK)
        goto done;
    if (d->interleave != UT__IL_BANDS) {
        if (!(j.setups = ut__alloc_array(ctx, n_tris ? n_tris : 1, sizeof *j.setups))) {
            st = ut__nomem(ctx, "triangle setup");
            goto done;
        }
        if ((st = ut__parallel_for(ctx, threads, (n_tris + SETUP_CHUNK - 1) / SETUP_CHUNK,
                                   setup_chunk, &j)) != UT_OK)
            goto done;
        st = draw_interleaved(ctx, &j, threads, counts);
        goto done;
    }
    if (threads > n_bands)
        threads = n_bands;
    j.scratch_px = (size_t)d->w * d->ss * (size_t)BAND_ROWS * d->ss;
    j.direct8 = d->ss == 1 && d->filter == UT__FILTER_BOX && !out && j.out_u8 && !n_lines;
    j.scratch_color = j.direct8 ? NULL
                                : ut__alloc_array(ctx, (size_t)threads * j.scratch_px,
                                                  4 * sizeof(float));
    j.scratch_depth = need_depth ? ut__alloc_array(ctx, (size_t)threads * j.scratch_px,
                                                   sizeof(float))
                                 : NULL;
    j.counts = ut__calloc(ctx, (size_t)n_bands, sizeof *j.counts);
    if ((!j.direct8 && !j.scratch_color) || (need_depth && !j.scratch_depth) || !j.counts) {
        st = ut__nomem(ctx, "raster sample buffers");
        goto done;
    }
    st = ut__parallel_for_progress(ctx, threads, (size_t)n_bands, draw_band, &j, d->progress,
                                   d->progress_user);
    for (b = 0; b < n_bands; b++) {
        counts->pixels_shaded += j.counts[b].pixels_shaded;
        counts->depth_tests += j.counts[b].depth_tests;
        counts->depth_passes += j.counts[b].depth_passes;
        counts->line_pixels += j.counts[b].line_pixels;
    }
    counts->scratch_bytes = (size_t)threads * j.scratch_px *
                                ((j.direct8 ? 0 : 4) + (need_depth ? 1 : 0)) * sizeof(float) +
                            (j.own_boxes ? n_tris * 4 * sizeof *j.boxes : 0) +
                            (j.bin_tri_start[n_bands] + j.bin_line_start[n_bands]) * 4;
    if (st == UT_OK && d->filter != UT__FILTER_BOX && out)
        st = ut__resolve_tent(ctx, d->w, d->h, d->filter, out);
done:
    ut__free(ctx, j.setups);
    ut__free(ctx, j.own_boxes);
    ut__free(ctx, j.bin_tris);
    ut__free(ctx, j.bin_tri_start);
    ut__free(ctx, j.bin_lines);
    ut__free(ctx, j.bin_line_start);
    ut__free(ctx, j.scratch_color);
    ut__free(ctx, j.scratch_depth);
    ut__free(ctx, j.counts);
    return st;
}

/* ---- immediate drawing (raster.h): each triangle set up and drawn as it comes ---- */

struct ut__raster_imm {
    job               j;           /* the description and the band state draw_tri reads */
    float            *depth;       /* w * h, or NULL without a depth test */
    ut__raster_counts counts;
};

bool ut__raster_imm_ok(const ut__raster_desc *d, int threads)
{
    return threads == 1 && d->ss == 1 && d->filter == UT__FILTER_BOX && d->out_u8 &&
           d->interleave == UT__IL_BANDS && !d->span && !d->tris_depth_only &&
           !d->lines_depth_test && d->w >= 1 && d->h >= 1 && d->n_attr >= 0 &&
           d->n_attr <= UT__RA_MAX;
}

ut_status ut__raster_imm_begin(ut_context *ctx, const ut__raster_desc *d, ut__raster_imm **out)
{
    ut__raster_imm *im;
    size_t n = (size_t)d->w * (size_t)d->h;
    uint8_t bg[4];
    int k;
    *out = NULL;
    if (!ut__raster_imm_ok(d, 1))
        return ut__fail(ctx, UT_ERR_ARG, "raster: no immediate drawing for this description");
    if (!(im = ut__calloc(ctx, 1, sizeof *im)))
        return ut__nomem(ctx, "the immediate rasterizer");
    if (d->depth_test && !(im->depth = ut__alloc_array(ctx, n, sizeof *im->depth))) {
        ut__free(ctx, im);
        return ut__nomem(ctx, "the depth buffer");
    }
    im->j.d = d;
    im->j.out_u8 = d->out_u8;
    im->j.direct8 = true;
    im->j.plain_gouraud = !d->shade && d->color_attr && d->interp == UT__INTERP_AFFINE;
    im->j.wide = wide_available() && !ut__test_off(ctx, "wide-rows");
    for (k = 0; k < 4; k++)
        bg[k] = to_u8(d->background[k]);
    fill_copies(d->out_u8, bg, 4, n);
    if (im->depth) {
        float one = 1.0f;
        fill_copies(im->depth, &one, sizeof one, n);
    }
    im->counts.scratch_bytes = im->depth ? n * sizeof *im->depth : 0;
    *out = im;
    return UT_OK;
}

void ut__raster_imm_draw(ut__raster_imm *im, const ut__rtri *tris, size_t n)
{
    const ut__raster_desc *d = im->j.d;
    size_t i;
    im->j.tris = tris;
    im->j.n_tris = n;
    for (i = 0; i < n; i++) {
        /* setup_of's setup from tri_box's box, which is what the bands bin by */
        float zoff = d->depth_test ? depth_offset(&tris[i], d->offset_factor, d->offset_units)
                                   : 0;
        setup s;
        if (!tri_setup(&tris[i], 1.0f, d->w, d->h, zoff, &s)) {
            im->counts.tris_degenerate++;
            continue;
        }
        draw_tri(&im->j, i, &s, d->w, 0, d->h, NULL, d->out_u8, im->depth, &im->counts, 0);
    }
}

void ut__raster_imm_end(ut_context *ctx, ut__raster_imm *im, ut__raster_counts *counts)
{
    if (!im)
        return;
    if (counts)
        *counts = im->counts;
    ut__free(ctx, im->depth);
    ut__free(ctx, im);
}

/* ut__raster_cover's span hook: each run adds 1 over [first, last]; a run whose covered
 * count is not its length (a hole: impossible for one triangle) adds 1000 more at its
 * first sample, so that the caller's "covered once" check fails. */
typedef struct cover_job { uint32_t *cover; int w; } cover_job;
static void cover_span(void *user, const ut__span *sp)
{
    const cover_job *cj = user;
    uint32_t *row = cj->cover + (size_t)sp->y * (size_t)cj->w;
    int x;
    for (x = sp->first; x <= sp->last; x++)
        row[x]++;
    if (sp->covered != sp->last - sp->first + 1)
        row[sp->first] += 1000;
}

bool ut__raster_wide(void)
{
    return wide_available();
}

void ut__raster_cover(const ut__rtri *tri, int w, int h, bool wide, uint32_t *cover)
{
    ut__raster_desc d;
    cover_job cj;
    job j;
    setup s;
    ut__raster_counts c;
    memset(&d, 0, sizeof d);
    memset(&j, 0, sizeof j);
    memset(&c, 0, sizeof c);
    d.w = w;
    d.h = h;
    d.ss = 1;
    d.tris_depth_only = true;          /* no depth test: nothing written but the spans */
    d.span = cover_span;
    d.span_user = &cj;
    cj.cover = cover;
    cj.w = w;
    j.d = &d;
    j.tris = tri;
    j.n_tris = 1;
    j.wide = wide && wide_available();
    if (tri_setup(tri, 1.0f, w, h, 0, &s))
        draw_tri(&j, 0, &s, w, 0, h, NULL, NULL, NULL, &c, 0);
}

void ut__raster_cover_ref(const ut__rtri *tri, int w, int h, uint32_t *cover)
{
    setup s;
    int x, y;
    if (!tri_setup(tri, 1.0f, w, h, 0, &s))
        return;
    for (y = s.y0; y <= s.y1; y++)
        for (x = s.x0; x <= s.x1; x++) {
            double px = x + 0.5, py = y + 0.5;
            if (inside(&s.e[0], edge_eval(&s.e[0], px, py)) &&
                inside(&s.e[1], edge_eval(&s.e[1], px, py)) &&
                inside(&s.e[2], edge_eval(&s.e[2], px, py)))
                cover[(size_t)y * (size_t)w + (size_t)x]++;
        }
}

void ut__raster_test_u8(const float *src, uint8_t *dst, size_t n)
{
    to_u8_row(src, dst, n);
}

/* ---- the OpenCL engine's view (raster.h): the float path's kernel sets up triangles
 * itself from the ut__rtri array; the host only bins them ---- */

void ut__raster_prep_free(ut_context *ctx, ut__raster_prep *p)
{
    if (p->rec_owned)
        ut__free(ctx, p->rec);
    ut__free(ctx, p->bin_tris);
    ut__free(ctx, p->bin_start);
    ut__free(ctx, p->boxes_owned);
    memset(p, 0, sizeof *p);
}

ut_status ut__raster_prepare_float(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p)
{
    const int32_t *boxes;
    int32_t *owned;
    ut_status st;
    int threads = d->threads > 0 ? d->threads : ctx->threads;
    memset(p, 0, sizeof *p);
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || d->n_attr < 0 ||
        d->n_attr > UT__RA_MAX || n >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad description");
    p->n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    if ((st = box_and_bin(ctx, d, tris, n, threads, p->n_bands, &boxes, &owned, &p->bin_tris,
                          &p->bin_start, &p->n_degenerate)) != UT_OK)
        return st;
    p->bytes = p->bin_start[p->n_bands] * 4 + ((size_t)p->n_bands + 1) * sizeof(size_t) +
               (owned ? 4 * n * sizeof *boxes : 0);
    p->boxes = boxes;
    p->boxes_owned = owned;
    return UT_OK;
}
