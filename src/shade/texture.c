/* src/shade/texture.c: texture sampling (nearest, bilinear, trilinear, area) with repeat
 * and clamp, over the levels and summed-area table src/scene/texture.c builds
 * (conventions and precision: src/scene/texture.h).  Reads only: thread-safe. */
#include "shade.h"
#include <math.h>
#include <string.h>

/* ---- point samplers ---- */

static int wrap_i(int i, int n, bool repeat)
{
    if (repeat) {
        i %= n;
        return i < 0 ? i + n : i;
    }
    return i < 0 ? 0 : i >= n ? n - 1 : i;
}

/* A coordinate reduced to [0, 1] (repeat: its fraction; clamp: clamped), so that texel-space
 * values stay small and convert to int safely; NaN becomes 0. */
static double reduce(double u, bool repeat)
{
    if (!(u == u) || !isfinite(u))
        return 0;
    if (repeat)
        return u - floor(u);
    return u < 0 ? 0 : u > 1 ? 1 : u;
}

static const float *texel(const ut__texture *t, int k, int i, int j)
{
    return t->level[k] + 4 * ((size_t)j * (size_t)t->w[k] + (size_t)i);
}

static void nearest(const ut__texture *t, double u, double v, float rgba[4])
{
    int i = (int)floor(reduce(u, t->repeat) * t->w[0]);
    int j = (int)floor((1 - reduce(v, t->repeat)) * t->h[0]);
    memcpy(rgba, texel(t, 0, wrap_i(i, t->w[0], t->repeat), wrap_i(j, t->h[0], t->repeat)),
           4 * sizeof(float));
}

/* Bilinear in level k between the four texel centres around (s, t) = (u w, (1 - v) h). */
static void bilinear(const ut__texture *t, int k, double u, double v, double out[4])
{
    double s = reduce(u, t->repeat) * t->w[k] - 0.5, r = (1 - reduce(v, t->repeat)) * t->h[k] - 0.5;
    double fs = floor(s), fr = floor(r), a = s - fs, b = r - fr;
    int i0 = (int)fs, j0 = (int)fr, c;
    int ia = wrap_i(i0, t->w[k], t->repeat), ib = wrap_i(i0 + 1, t->w[k], t->repeat);
    int ja = wrap_i(j0, t->h[k], t->repeat), jb = wrap_i(j0 + 1, t->h[k], t->repeat);
    const float *p00 = texel(t, k, ia, ja), *p10 = texel(t, k, ib, ja);
    const float *p01 = texel(t, k, ia, jb), *p11 = texel(t, k, ib, jb);
    for (c = 0; c < 4; c++)
        out[c] = (1 - b) * ((1 - a) * p00[c] + a * p10[c]) + b * ((1 - a) * p01[c] + a * p11[c]);
}

/* ---- the area filter ---- */

/* F(x, y), 0 <= x <= W, 0 <= y <= H: the integral of level 0 over [0, x] x [0, y], the
 * bilinear interpolation of the table within texel (i, j), whose cross term is the texel. */
static void sat_f(const ut__texture *t, double x, double y, double out[4])
{
    int W = t->w[0], H = t->h[0], i = (int)x, j = (int)y, c;
    size_t sw = (size_t)W + 1;
    double a, b;
    const double *s00, *s10, *s01;
    const float *f;
    if (i >= W) i = W - 1;
    if (j >= H) j = H - 1;
    if (i < 0) i = 0;
    if (j < 0) j = 0;
    a = x - i;
    b = y - j;
    s00 = t->sat + 4 * ((size_t)j * sw + (size_t)i);
    s10 = s00 + 4;
    s01 = s00 + 4 * sw;
    f = texel(t, 0, i, j);
    for (c = 0; c < 4; c++)
        out[c] = s00[c] + a * (s10[c] - s00[c]) + b * (s01[c] - s00[c]) + a * b * f[c];
}

/* G(x, y): F extended to the whole plane by the wrap mode (signed integrals for x, y < 0). */
static void sat_g(const ut__texture *t, double x, double y, double out[4])
{
    double W = t->w[0], H = t->h[0], f[4];
    int c;
    if (t->repeat) {
        /* k whole periods plus the remainder: kx ky T + kx F(W, ry) + ky F(rx, H) + F(rx, ry) */
        double kx = floor(x / W), ky = floor(y / H), rx = x - kx * W, ry = y - ky * H;
        double tot[4], fw[4], fh[4];
        if (rx >= W) rx = W;       /* rounding of x - kx W */
        if (ry >= H) ry = H;
        if (rx < 0) rx = 0;
        if (ry < 0) ry = 0;
        sat_f(t, W, H, tot);
        sat_f(t, W, ry, fw);
        sat_f(t, rx, H, fh);
        sat_f(t, rx, ry, f);
        for (c = 0; c < 4; c++)
            out[c] = kx * ky * tot[c] + kx * fw[c] + ky * fh[c] + f[c];
    } else {
        /* [0, cx] x [0, cy] inside, plus the strips where the edge column ec / row er
         * extends: (x - cx) colsum(ec, cy) + (y - cy) rowsum(er, cx) + corner texel */
        double cx = x < 0 ? 0 : x > W ? W : x, cy = y < 0 ? 0 : y > H ? H : y;
        int ec = x < 0 ? 0 : t->w[0] - 1, er = y < 0 ? 0 : t->h[0] - 1;
        double c0[4], c1[4], r0[4], r1[4];
        const float *corner = texel(t, 0, ec, er);
        sat_f(t, cx, cy, f);
        for (c = 0; c < 4; c++)
            out[c] = f[c];
        if (x != cx) {
            sat_f(t, ec, cy, c0);
            sat_f(t, ec + 1, cy, c1);
            for (c = 0; c < 4; c++)
                out[c] += (x - cx) * (c1[c] - c0[c]);
        }
        if (y != cy) {
            sat_f(t, cx, er, r0);
            sat_f(t, cx, er + 1, r1);
            for (c = 0; c < 4; c++)
                out[c] += (y - cy) * (r1[c] - r0[c]);
        }
        if (x != cx && y != cy)
            for (c = 0; c < 4; c++)
                out[c] += (x - cx) * (y - cy) * corner[c];
    }
}

/* The direct sum over the texels the box touches, weighted by overlap (small boxes). */
static void box_direct(const ut__texture *t, double s0, double t0, double s1, double t1,
                       double acc[4])
{
    int i0 = (int)floor(s0), i1 = (int)ceil(s1), j0 = (int)floor(t0), j1 = (int)ceil(t1);
    int i, j, c;
    for (c = 0; c < 4; c++)
        acc[c] = 0;
    for (j = j0; j < j1; j++) {
        double wy = fmin(t1, j + 1.0) - fmax(t0, (double)j);
        int jj = wrap_i(j, t->h[0], t->repeat);
        for (i = i0; i < i1; i++) {
            double wt = wy * (fmin(s1, i + 1.0) - fmax(s0, (double)i));
            const float *p = texel(t, 0, wrap_i(i, t->w[0], t->repeat), jj);
            for (c = 0; c < 4; c++)
                acc[c] += wt * p[c];
        }
    }
}

void ut__texture_box(const ut__texture *t, double s0, double t0, double s1, double t1,
                     float rgba[4])
{
    double W = t->w[0], H = t->h[0], acc[4], area, m;
    int c;
    if (!isfinite(s0) || !isfinite(s1) || !isfinite(t0) || !isfinite(t1)) {
        s0 = t0 = 0;
        s1 = t1 = 1;
    }
    if (s1 - s0 < 1e-4) {
        m = 0.5 * (s0 + s1);
        s0 = m - 0.5e-4;
        s1 = m + 0.5e-4;
    }
    if (t1 - t0 < 1e-4) {
        m = 0.5 * (t0 + t1);
        t0 = m - 0.5e-4;
        t1 = m + 0.5e-4;
    }
    if (t->repeat) {
        /* shift by whole periods so that the box starts in [0, W) x [0, H) */
        double ks = floor(s0 / W) * W, kt = floor(t0 / H) * H;
        s0 -= ks; s1 -= ks;
        t0 -= kt; t1 -= kt;
    }
    area = (s1 - s0) * (t1 - t0);
    if ((s1 - s0 <= 2 && t1 - t0 <= 2) || !t->sat) {
        box_direct(t, s0, t0, s1, t1, acc);
    } else {
        double g11[4], g01[4], g10[4], g00[4];
        sat_g(t, s1, t1, g11);
        sat_g(t, s0, t1, g01);
        sat_g(t, s1, t0, g10);
        sat_g(t, s0, t0, g00);
        for (c = 0; c < 4; c++)
            acc[c] = g11[c] - g01[c] - g10[c] + g00[c];
    }
    for (c = 0; c < 4; c++)
        rgba[c] = (float)(acc[c] / area);
}

/* ---- sampling ---- */

static bool finite_fp(const float *d)
{
    return d && isfinite(d[0]) && isfinite(d[1]) && isfinite(d[2]) && isfinite(d[3]);
}

void ut__texture_sample(const ut__texture *t, float u, float v, const float *d, float rgba[4])
{
    double out[4], W = t->w[0], H = t->h[0];
    int c;
    switch (t->filter) {
    case UT_TEX_FILTER_NEAREST:
        nearest(t, u, v, rgba);
        return;
    case UT_TEX_FILTER_AREA: {
        double hs = 0.5, ht = 0.5, s, tt;
        if (finite_fp(d)) {
            hs = 0.5 * W * (fabs(d[0]) + fabs(d[2]));
            ht = 0.5 * H * (fabs(d[1]) + fabs(d[3]));
            /* past 2^20 texels a box is the whole texture many times over: keep it finite */
            if (hs > 1048576.0) hs = 1048576.0;
            if (ht > 1048576.0) ht = 1048576.0;
        }
        /* repeat: reduce the centre to one period (the box keeps its size) */
        s = t->repeat ? reduce(u, true) * W : (isfinite(u) ? (double)u * W : 0);
        tt = t->repeat ? (1 - reduce(v, true)) * H : (isfinite(v) ? (1 - (double)v) * H : 0);
        if (!t->repeat) {   /* beyond 2 texture sizes out, clamp's value no longer changes */
            s = s < -2 * W - hs ? -2 * W - hs : s > 3 * W + hs ? 3 * W + hs : s;
            tt = tt < -2 * H - ht ? -2 * H - ht : tt > 3 * H + ht ? 3 * H + ht : tt;
        }
        ut__texture_box(t, s - hs, tt - ht, s + hs, tt + ht, rgba);
        return;
    }
    case UT_TEX_FILTER_TRILINEAR: {
        double rho = 0, lambda, f, lo[4], hi[4];
        int l0;
        if (finite_fp(d))
            rho = fmax(fmax(fabs(d[0]) * W, fabs(d[1]) * H), fmax(fabs(d[2]) * W,
                                                               fabs(d[3]) * H));
        lambda = rho > 0 ? log2(rho) : 0;
        if (!(lambda > 0) || t->n_levels == 1) {
            bilinear(t, 0, u, v, out);
        } else if (lambda >= t->n_levels - 1) {
            bilinear(t, t->n_levels - 1, u, v, out);
        } else {
            l0 = (int)floor(lambda);
            f = lambda - l0;
            bilinear(t, l0, u, v, lo);
            bilinear(t, l0 + 1, u, v, hi);
            for (c = 0; c < 4; c++)
                out[c] = (1 - f) * lo[c] + f * hi[c];
        }
        break;
    }
    default:
        bilinear(t, 0, u, v, out);
        break;
    }
    for (c = 0; c < 4; c++)
        rgba[c] = (float)out[c];
}
