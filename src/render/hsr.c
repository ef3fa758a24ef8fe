/* src/render/hsr.c: visible-surface methods that keep no Z-buffer, over the reference path's
 * screen triangles (ref.h, docs/rendering.md "Scan-line and Warnock visibility"): the
 * scan-line method (an edge table, an active triangle list, spans compared piece by piece)
 * and Warnock's area subdivision.  Coverage and depth at a sample are the reference path's
 * own (ut__ref_cover: the top-left rule, depth "less", the first drawn on a tie), so an
 * image differs from the Z-buffer's only where rounding decides a near-tie of depths. */
#include "ref.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the doubled signed area of t (ut__ref_cover's orientation), 0 for a degenerate one */
static double area2(const ut__ref_tri *t)
{
    double a = ut__ref_edge(t->x[0], t->y[0], t->x[1], t->y[1], t->x[2], t->y[2]);
    return isfinite(a) ? a : 0;
}

/* t's depth plane at (px, py), inside t or not (barycentric extrapolation) */
static double plane_z(const ut__ref_tri *t, double area, double px, double py)
{
    double l0 = ut__ref_edge(t->x[1], t->y[1], t->x[2], t->y[2], px, py) / area;
    double l1 = ut__ref_edge(t->x[2], t->y[2], t->x[0], t->y[0], px, py) / area;
    return l0 * t->z[0] + l1 * t->z[1] + (1 - l0 - l1) * t->z[2];
}

typedef struct hsr {
    const ut__ref_tri *t;
    int                W, y0;
    double            *col;
    ut__ref_shade_fn   shade;
    const void        *user;
    size_t            *cnt;
} hsr;

/* Shade the sample (x, y) with triangle i when it covers it. */
static void put(const hsr *h, uint32_t i, int x, int y)
{
    const ut__ref_tri *t = &h->t[i];
    double l[3], z, rgba[4];
    if (!ut__ref_cover(t, area2(t), x + 0.5, y + 0.5, l, &z))
        return;
    h->shade(h->user, t, l, rgba);
    memcpy(h->col + 4 * ((size_t)(y - h->y0) * (size_t)h->W + (size_t)x), rgba, sizeof rgba);
    h->cnt[0]++;
}

/* The nearest of ids[0..m) covering sample (x, y) (the first on a tie), or UINT32_MAX. */
static uint32_t nearest(const hsr *h, const uint32_t *ids, size_t m, int x, int y)
{
    uint32_t best = UINT32_MAX;
    double zb = INFINITY, l[3], z;
    size_t i;
    for (i = 0; i < m; i++) {
        const ut__ref_tri *t = &h->t[ids[i]];
        h->cnt[1]++;
        if (ut__ref_cover(t, area2(t), x + 0.5, y + 0.5, l, &z) && z < zb) {
            zb = z;
            best = ids[i];
        }
    }
    return best;
}

size_t ut__hsr_scratch(size_t n, int W, int rows)
{
    size_t levels = 2, m = (size_t)(W > rows ? W : rows);
    while (m > 1) {
        levels++;
        m = (m + 1) / 2;
    }
    return (size_t)rows + 7 * n + 64 > levels * n ? (size_t)rows + 7 * n + 64 : levels * n;
}

/* ---- the scan-line method ---- */

/* The samples of row y that t covers, [*xa, *xb] (empty: *xa > *xb): the row's crossing
 * of t's edges, then settled by ut__ref_cover itself at both ends. */
static void span(const ut__ref_tri *t, int y, int *xa, int *xb)
{
    double py = y + 0.5, lo = INFINITY, hi = -INFINITY, area = area2(t), l[3], z;
    int k, a, b;
    for (k = 0; k < 3; k++) {
        int j = (k + 1) % 3;
        if ((t->y[k] <= py && py <= t->y[j]) || (t->y[j] <= py && py <= t->y[k])) {
            double x = t->y[k] == t->y[j] ? t->x[k]
                                          : t->x[k] + (py - t->y[k]) * (t->x[j] - t->x[k]) /
                                                          (t->y[j] - t->y[k]);
            lo = fmin(lo, t->y[k] == t->y[j] ? fmin(t->x[k], t->x[j]) : x);
            hi = fmax(hi, t->y[k] == t->y[j] ? fmax(t->x[k], t->x[j]) : x);
        }
    }
    *xa = 1;
    *xb = 0;
    if (!(lo <= hi) || area == 0)
        return;
    a = (int)fmax(fmin(ceil(lo - 0.5), (double)t->x1 + 1), (double)t->x0);
    b = (int)fmin(fmax(floor(hi - 0.5), (double)t->x0 - 1), (double)t->x1);
    while (a <= b && !ut__ref_cover(t, area, a + 0.5, py, l, &z))
        a++;
    while (a > t->x0 && ut__ref_cover(t, area, a - 0.5, py, l, &z))
        a--;
    while (b >= a && !ut__ref_cover(t, area, b + 0.5, py, l, &z))
        b--;
    while (b >= a && b < t->x1 && ut__ref_cover(t, area, b + 1.5, py, l, &z))
        b++;
    *xa = a;
    *xb = b;
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return x < y ? -1 : x > y;
}

/* The piece [u0, u1) of row y, covered by ids[0..m): its nearest triangle at both ends
 * (by linearity then nearest throughout), else split where the two ends' planes cross. */
static void piece(const hsr *h, const uint32_t *ids, size_t m, int y, int u0, int u1)
{
    while (u0 < u1) {
        uint32_t a = nearest(h, ids, m, u0, y), b = nearest(h, ids, m, u1 - 1, y);
        int x, mid;
        double za0, za1, zb0, zb1, d0, d1, s;
        h->cnt[2]++;
        if (a == b || u1 - u0 <= 2) {
            for (x = u0; x < u1; x++) {
                uint32_t c = a == b       ? a
                             : x == u0     ? a
                             : x == u1 - 1 ? b
                                           : nearest(h, ids, m, x, y);
                if (c != UINT32_MAX)
                    put(h, c, x, y);
            }
            return;
        }
        if (a == UINT32_MAX || b == UINT32_MAX) {   /* a rounding edge case: bisect */
            mid = u0 + (u1 - u0) / 2;
        } else {
            za0 = plane_z(&h->t[a], area2(&h->t[a]), u0 + 0.5, y + 0.5);
            za1 = plane_z(&h->t[a], area2(&h->t[a]), u1 - 0.5, y + 0.5);
            zb0 = plane_z(&h->t[b], area2(&h->t[b]), u0 + 0.5, y + 0.5);
            zb1 = plane_z(&h->t[b], area2(&h->t[b]), u1 - 0.5, y + 0.5);
            d0 = za0 - zb0;
            d1 = za1 - zb1;
            s = d0 != d1 ? d0 / (d0 - d1) : 0.5;         /* where a's and b's planes cross */
            mid = u0 + (int)floor(s * (u1 - 1 - u0)) + 1;
            mid = mid <= u0 ? u0 + 1 : mid >= u1 ? u1 - 1 : mid;
        }
        piece(h, ids, m, y, u0, mid);
        u0 = mid;
    }
}

void ut__hsr_scanline(const ut__ref_tri *t, const uint32_t *list, size_t n, int W, int y0,
                      int y1, double *col, ut__ref_shade_fn shade, const void *user,
                      uint32_t *scratch, size_t cnt[3])
{
    hsr h = { t, W, y0, col, shade, user, cnt };
    uint32_t *head = scratch, *next = head + (y1 - y0), *act = next + n, *cov = act + n;
    int *xa = (int *)(void *)(cov + n), *xb = xa + n, *ev = xb + n;
    size_t na = 0, i, j;
    int y, k;
    for (y = y0; y < y1; y++)
        head[y - y0] = UINT32_MAX;
    for (i = n; i-- > 0;) {            /* the edge table: by first row, in drawing order */
        int r = t[list[i]].y0 > y0 ? t[list[i]].y0 : y0;
        if (r >= y1 || t[list[i]].y1 < y0)
            continue;
        next[i] = head[r - y0];
        head[r - y0] = (uint32_t)i;
    }
    for (y = y0; y < y1; y++) {
        size_t ne = 0, m;
        for (i = head[y - y0]; i != UINT32_MAX; i = next[i]) {   /* join, keeping the order */
            for (j = na; j > 0 && act[j - 1] > i; j--)
                act[j] = act[j - 1];
            act[j] = (uint32_t)i;
            na++;
        }
        for (i = 0; i < na; i++) {
            span(&t[list[act[i]]], y, &xa[i], &xb[i]);
            if (xa[i] <= xb[i]) {
                ev[ne++] = xa[i];
                ev[ne++] = xb[i] + 1;
            }
        }
        qsort(ev, ne, sizeof *ev, cmp_int);
        for (k = 0; k + 1 < (int)ne; k++) {          /* the pieces between span ends */
            if (ev[k] == ev[k + 1])
                continue;
            for (i = m = 0; i < na; i++)
                if (xa[i] <= ev[k] && xb[i] >= ev[k + 1] - 1)
                    cov[m++] = list[act[i]];
            if (m)
                piece(&h, cov, m, y, ev[k], ev[k + 1]);
        }
        for (i = j = 0; i < na; i++)                  /* leave the ones that end here */
            if (t[list[act[i]]].y1 > y)
                act[j++] = act[i];
        na = j;
    }
}

/* ---- Warnock's area subdivision ---- */

/* Window [x0, x1) x [y0, y1) with candidates ids[0..m) (in drawing order); the children's
 * lists go after them in scratch. */
static void window(const hsr *h, const uint32_t *ids, size_t m, int x0, int y0, int x1,
                   int y1, uint32_t *out)
{
    size_t n = 0, i, j;
    int x, y, c, xm, ym;
    for (i = 0; i < m; i++) {             /* disjoint ones leave */
        const ut__ref_tri *t = &h->t[ids[i]];
        if (t->x1 >= x0 && t->x0 < x1 && t->y1 >= y0 && t->y0 < y1 && area2(t) != 0)
            out[n++] = ids[i];
    }
    h->cnt[2]++;
    if (n == 0)
        return;
    if (x1 - x0 == 1 && y1 - y0 == 1) {   /* one sample: the nearest at its centre */
        uint32_t b = nearest(h, out, n, x0, y0);
        if (b != UINT32_MAX)
            put(h, b, x0, y0);
        return;
    }
    if (n == 1) {                         /* one triangle: drawn */
        for (y = y0; y < y1; y++)
            for (x = x0; x < x1; x++)
                put(h, out[0], x, y);
        return;
    }
    for (i = 0; i < n; i++) {             /* a surrounding triangle in front of the rest */
        const ut__ref_tri *s = &h->t[out[i]];
        double as = area2(s), zmax = -INFINITY, l[3], z;
        for (c = 0; c < 4; c++) {
            if (!ut__ref_cover(s, as, c & 1 ? x1 - 0.5 : x0 + 0.5, c & 2 ? y1 - 0.5 : y0 + 0.5,
                               l, &z))
                break;
            zmax = fmax(zmax, z);
        }
        if (c < 4)
            continue;
        for (j = 0; j < n; j++) {
            const ut__ref_tri *t = &h->t[out[j]];
            double at = area2(t);
            for (c = 0; c < 4 && j != i; c++) {
                double zt = plane_z(t, at, c & 1 ? x1 - 0.5 : x0 + 0.5,
                                    c & 2 ? y1 - 0.5 : y0 + 0.5);
                h->cnt[1]++;
                if (!(zmax < zt || (zmax == zt && i < j)))
                    break;
            }
            if (c < 4 && j != i)
                break;
        }
        if (j == n) {
            for (y = y0; y < y1; y++)
                for (x = x0; x < x1; x++)
                    put(h, out[i], x, y);
            return;
        }
    }
    xm = x1 - x0 > 1 ? x0 + (x1 - x0) / 2 : x1;
    ym = y1 - y0 > 1 ? y0 + (y1 - y0) / 2 : y1;
    window(h, out, n, x0, y0, xm, ym, out + n);
    if (xm < x1)
        window(h, out, n, xm, y0, x1, ym, out + n);
    if (ym < y1)
        window(h, out, n, x0, ym, xm, y1, out + n);
    if (xm < x1 && ym < y1)
        window(h, out, n, xm, ym, x1, y1, out + n);
}

void ut__hsr_warnock(const ut__ref_tri *t, const uint32_t *list, size_t n, int W, int y0,
                     int y1, double *col, ut__ref_shade_fn shade, const void *user,
                     uint32_t *scratch, size_t cnt[3])
{
    hsr h = { t, W, y0, col, shade, user, cnt };
    window(&h, list, n, 0, y0, W, y1, scratch);
}
