/* src/raster/edges.h: the rasterizers' leaf arithmetic, shared with the Z-buffer kernels
 * (src/core/clc.h): the band geometry, the float path's triangle setup (sample box, edge
 * functions from canonical endpoints, row-span lines) and the fixed path's exact row spans
 * and plane values.  DESIGN.md's conventions: samples at pixel centres, y down, top-left
 * rule, so a pixel centre on an edge shared by two triangles belongs to exactly one. */
#ifndef UT_SRC_RASTER_EDGES_H
#define UT_SRC_RASTER_EDGES_H
#include "../core/clc.h"

#define UT_BAND_ROWS 16        /* output rows per band (the unit of binning and of work) */
#define UT_NARROW 8            /* a row of at most this many candidates is tested whole */
#define UT_SPAN_FAR 1e30       /* a row-span bound that bounds nothing */

/* ---- the float path ---- */
#ifdef UT_HAVE_F64

/* round(clamp(c) * 255): the product is exact in double, so c 255 + 1/2 truncated is the
 * rounding (ties up); NaN gives 0. */
UT_INL ut_u8 ut__to_u8(float c)
{
    if (!(c > 0.0f))
        return 0;
    if (c >= 1.0f)
        return 255;
    return (ut_u8)((double)c * 255 + 0.5);
}

/* Edge a->b as E(p) = (A px + B py) + C, evaluated in that order, with A, B, C computed in
 * double from the endpoints in canonical (lexicographic) order and then multiplied by the
 * sign (+1 if the triangle's edge runs as the canonical one, -1 if not).  The triangle on
 * the other side of a shared edge computes the same canonical values and the opposite sign,
 * and rounding to nearest is symmetric, so the two values at any sample are exact
 * negations.  Products of float coordinates (and of centres x + 1/2) are exact in double, so
 * B py may be computed once per row without changing a bit; a sum rounds once, so |E| errs
 * by about 2^-52 of its terms (far below a sample at any coordinate < 2^24). */
typedef struct ut__edge {
    double A, B, C;
    bool   top_left;            /* in the triangle's own direction */
} ut__edge;

UT_INL void ut__edge_setup(ut__edge *e, float ax, float ay, float bx, float by)
{
    float dx = bx - ax, dy = by - ay;
    double cax, cay, cbx, cby, sign;
    e->top_left = dy < 0 || (dy == 0 && dx > 0);
    if (ax < bx || (ax == bx && ay < by)) {
        cax = ax; cay = ay; cbx = bx; cby = by; sign = 1;
    } else {
        cax = bx; cay = by; cbx = ax; cby = ay; sign = -1;
    }
    /* (b - a) x (p - a) = (cay - cby) px + (cbx - cax) py + ((cby - cay) cax - (cbx - cax) cay) */
    e->A = sign * (cay - cby);
    e->B = sign * (cbx - cax);
    e->C = sign * ((cby - cay) * cax - (cbx - cax) * cay);
}

/* Inside an edge: E > 0, or E == 0 on a top or left edge. */
UT_INL bool ut__inside(double v, bool top_left)
{
    return v > 0 || (v == 0 && top_left);
}

/* The same as one comparison, E > the edge's bias: 0, or UT_TL_BIAS on a top or left edge.
 * Every value E takes is a whole multiple of 2^-298: the corners are floats (multiples of
 * 2^-149); A and B are their differences (2^-149), C a difference of products of those
 * with corners (2^-298), A px and B py products with centres x + 1/2 (2^-150); rounding a
 * multiple of 2^-298 keeps it one (below 2^53 multiples it is exact; above, its ulp is
 * coarser), so the sums are multiples too, rounded or fused.  No E lies strictly between
 * -2^-298 and 0, so E > -2^-512 is E >= 0 (-0 included, NaN neither); the bias is a normal
 * number, so flushing denormals to zero changes nothing. */
#define UT_TL_BIAS (-0x1p-512)

/* The edge's bias: E > it is ut__inside(E, e->top_left). */
UT_INL double ut__edge_bias(const ut__edge *e)
{
    return e->top_left ? UT_TL_BIAS : 0.0;
}

/* The doubled signed area of the corners x, y (in samples): exact products in double. */
UT_INL double ut__tri_area2(const float x[3], const float y[3])
{
    return ((double)x[1] - x[0]) * ((double)y[2] - y[0]) -
           ((double)y[1] - y[0]) * ((double)x[2] - x[0]);
}

/* ceilf(v) for 0 <= v < 2^31 (truncation: a rounding instruction SSE2 lacks) */
UT_INL int ut__ceil_pos(float v)
{
    int i = (int)v;
    return i + ((float)i < v ? 1 : 0);
}

/* The sample box of finite corners x, y inside [0, W) x [0, H): the samples whose centres
 * px + 1/2 lie in the corners' extent; box = x0, y0, x1, y1 (inclusive).  False when it is
 * empty (off screen). */
UT_INL bool ut__tri_box(const float x[3], const float y[3], int W, int H, int box[4])
{
    /* finite: plain comparisons give fminf's and fmaxf's values, without their calls */
    float minx = x[0] < x[1] ? x[0] : x[1], maxx = x[0] > x[1] ? x[0] : x[1];
    float miny = y[0] < y[1] ? y[0] : y[1], maxy = y[0] > y[1] ? y[0] : y[1];
    minx = x[2] < minx ? x[2] : minx;
    maxx = x[2] > maxx ? x[2] : maxx;
    miny = y[2] < miny ? y[2] : miny;
    maxy = y[2] > maxy ? y[2] : maxy;
    if (maxx < 0.5f || maxy < 0.5f || minx > W - 0.5f || miny > H - 0.5f)
        return false;
    /* ceilf and floorf of values in (0, W) and [0, H): truncation does it */
    box[0] = minx <= 0.5f ? 0 : ut__ceil_pos(minx - 0.5f);
    box[1] = miny <= 0.5f ? 0 : ut__ceil_pos(miny - 0.5f);
    box[2] = maxx >= W - 0.5f ? W - 1 : (int)(maxx - 0.5f);
    box[3] = maxy >= H - 0.5f ? H - 1 : (int)(maxy - 0.5f);
    return box[0] <= box[2] && box[1] <= box[3];
}

/* The corners in edge order: ord = 0 1 2, or 0 2 1 when the area is negative, so that
 * E01(v2) > 0; edge k is opposite corner k: e0 = v1->v2, e1 = v2->v0, e2 = v0->v1. */
UT_INL void ut__tri_order(double area2, int ord[3])
{
    ord[0] = 0;
    ord[1] = area2 < 0 ? 2 : 1;
    ord[2] = area2 < 0 ? 1 : 2;
}

UT_INL void ut__tri_edges(const float xo[3], const float yo[3], ut__edge e[3])
{
    ut__edge_setup(&e[0], xo[1], yo[1], xo[2], yo[2]);
    ut__edge_setup(&e[1], xo[2], yo[2], xo[0], yo[0]);
    ut__edge_setup(&e[2], xo[0], yo[0], xo[1], yo[1]);
}

/* The row span's bounds: the crossing of edge k with row py is about m py + q (centre
 * x + 1/2 = -(B py + C) / A).  span[4k .. 4k+1] holds (m, q) for an edge with A > 0 (it
 * bounds the span on the left), else (0, -UT_SPAN_FAR); span[4k+2 .. 4k+3] the same for
 * A < 0 on the right.  For coordinates below M = max |x|, |y| + 1, |B| <= 2M, |py| <= M and
 * |C| <= 4 M^2, so the crossing -(B py + C) / A rounds B py + C with an error of at most
 * 2^-52 (|B py| + |C|) < 2^-49 M^2, and m py + q adds about as much again: under
 * 2^-48 M^2 / |A| in all, a quarter sample when |A| >= 2^-46 M^2 (inside the row span's one
 * sample of widening).  Flatter edges, or M over 2^20, get no line: the exact tests at the
 * span's ends decide. */
UT_INL void ut__span_lines(const float xo[3], const float yo[3], const ut__edge e[3],
                           double span[12])
{
    double M = 1, lim;
    int k;
    for (k = 0; k < 3; k++) {
        double ax = fabs((double)xo[k]), ay = fabs((double)yo[k]);
        M = ax + 1 > M ? ax + 1 : M;
        M = ay + 1 > M ? ay + 1 : M;
    }
    lim = M * M * (1.0 / 70368744177664.0);         /* 2^-46 M^2 */
    for (k = 0; k < 3; k++) {
        double m = 0, q = 0;
        bool line = M <= 1048576.0 && fabs(e[k].A) >= lim;
        if (line) {
            double ia = -1.0 / e[k].A;
            m = e[k].B * ia;
            q = e[k].C * ia - 0.5;
        }
        span[4 * k + 0] = line && e[k].A > 0 ? m : 0;
        span[4 * k + 1] = line && e[k].A > 0 ? q : -UT_SPAN_FAR;
        span[4 * k + 2] = line && e[k].A < 0 ? m : 0;
        span[4 * k + 3] = line && e[k].A < 0 ? q : UT_SPAN_FAR;
    }
}

/* The samples of row py that can be inside, within the box's columns x0..x1: the interval
 * where every edge function is >= 0, widened by one sample on each side (the exact
 * per-sample test decides, so the crossing may be found by a multiplication with -1/A, a
 * few ulps off); *xa > *xb when empty. */
UT_INL void ut__row_span(const double span[12], int x0, int x1, double py, int *xa, int *xb)
{
    double lo = x0, hi = x1 + 1.0, v;
    int k;
    for (k = 0; k < 3; k++) {         /* branch-free: max and min over the three lines */
        v = span[4 * k + 0] * py + span[4 * k + 1];
        lo = v > lo ? v : lo;
        v = span[4 * k + 2] * py + span[4 * k + 3];
        hi = v < hi ? v : hi;
    }
    if (!(lo <= hi + 2)) {              /* empty (or NaN) */
        *xa = 1;
        *xb = 0;
        return;
    }
    /* x0 <= lo and lo <= hi + 2 <= x1 + 3 here, so truncation is floor */
    *xa = (int)lo - 1;
    *xb = hi >= x1 ? x1 : (int)hi + 1;
    if (*xa < x0) *xa = x0;
    if (*xb > x1) *xb = x1;
}
#endif

/* ---- the fixed path: integers from the snap (Q.S sample units, S = subpixel bits) ---- */

#define UT_FX_ZF 24                    /* fractional bits of the stepped Z */
#define UT_FX_CF 16                    /* fractional bits of colours, in units of 1/255 */
#define UT_FX_NF 16                    /* extra fractional bits of stepped Q1.14 normals */
#define UT_FX_STEP_MAX ((ut_i64)1 << 62)

/* Exact covered span of the sample row whose centre is yc (Q.S): for each edge with A != 0
 * the samples with A Xc + r >= 0, r = B yc + C (C with the top-left bias), solved in
 * integers within the box's columns x0..x1; *xa > *xb when empty. */
UT_INL void ut__fx_row_span(UT_G const ut_i64 *A, UT_G const ut_i64 *B, UT_G const ut_i64 *C,
                            ut_i64 x0, ut_i64 x1, int S, ut_i64 yc, int *xa, int *xb)
{
    ut_i64 lo = x0, hi = x1, hs = (ut_i64)1 << (S - 1), one = (ut_i64)1 << S;
    int k;
    for (k = 0; k < 3; k++) {
        ut_i64 a = A[k], r = B[k] * yc + C[k], x;
        if (a > 0) {                      /* Xc >= ceil(-r / A) */
            x = -ut__floor_div(r, a);
            x = -ut__floor_div(-(x - hs), one);
            if (x > lo) lo = x;
        } else if (a < 0) {               /* Xc <= floor(r / -A) */
            x = ut__floor_div(r, -a);
            x = ut__floor_div(x - hs, one);
            if (x < hi) hi = x;
        } else if (r < 0) {
            lo = hi + 1;
        }
    }
    *xa = lo > hi ? 1 : (int)lo;
    *xb = lo > hi ? 0 : (int)hi;
}

/* The value of (w0 v0 + w1 v1 + w2 v2) 2^shift / area2 at a sample from its edge values
 * (w + bias: the unbiased values), rounded: exact up to the final rounding
 * (|num| < 3 2^56 2^32 2^24 < 2^115). */
UT_INL ut_i64 ut__fx_plane_at(const ut_i64 w[3], UT_G const ut_i64 *bias, const ut_i64 v[3],
                              int shift, ut_i64 area2)
{
    ut__i128 acc = ut__add128(ut__add128(ut__mul128(w[0] + bias[0], v[0]),
                                         ut__mul128(w[1] + bias[1], v[1])),
                              ut__mul128(w[2] + bias[2], v[2]));
    if (shift)
        acc = ut__shl128(acc, shift);
    return ut__div128_round(acc, area2, UT_FX_STEP_MAX);
}

/* A colour channel (Q.CF, units of 1/255) as a byte: rounded, negative 0, saturated at 255. */
UT_INL ut_u8 ut__fx_u8(ut_i64 c)
{
    ut_i64 v = c < 0 ? 0 : (c + ((ut_i64)1 << (UT_FX_CF - 1))) >> UT_FX_CF;
    return (ut_u8)(v > 255 ? 255 : v);
}

/* Narrow the candidate run [xa, xb] of a row from its ends to the first and last sample that
 * INSIDE(x) accepts: each edge value is monotone along a row, so the samples between are
 * inside too (the float rows of rows.c and kernels/zbuf.cl). */
#define UT__NARROW_RUN(xa, xb, INSIDE)                                                      \
    do {                                                                                    \
        while ((xa) <= (xb) && !INSIDE(xa))                                                 \
            (xa)++;                                                                         \
        while ((xb) > (xa) && !INSIDE(xb))                                                  \
            (xb)--;                                                                         \
    } while (0)

#endif
