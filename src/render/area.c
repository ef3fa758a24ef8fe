/* src/render/area.c: exact area coverage (--aa area, docs/rendering.md "Exact area
 * coverage"): every pixel is the integral of the visible surface's colour over its square,
 * computed in double from the reference path's screen triangles (ref.c).  Per pixel (as an
 * A-buffer keeps fragments): each triangle clipped to the square; the square cut into
 * vertical slabs at every fragment corner, every crossing of two fragments' edges and every
 * crossing (inside the square) of a line where two fragments' depth planes meet inside both
 * with those edges, the other such lines and the square's top and bottom.  In a slab these
 * boundaries do not cross, so between two neighbours lies a trapezoid with one visible
 * fragment (the nearest at its middle, the first drawn on a tie, as the Z-buffer's "less"),
 * whose colour (constant, or screen-affine for gouraud) is integrated exactly.
 * No order of whole triangles is needed, so interpenetration and cyclic overlap need no
 * special case.  Error: rounding only (about 1e-15 of a pixel's area per boundary). */
#include "ref.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PMAX 8                        /* a triangle clipped to a square: at most 7 corners */

typedef struct frag {
    const ut__ref_tri *t;
    double px[PMAX], py[PMAX];        /* the clipped convex polygon */
    int    n;
    double minx, maxx, zlo, zhi;      /* x extent; depth range over the polygon */
    double A, B, C;                   /* depth z = A x + B y + C */
    double cr[3][3];                  /* gouraud: channel k = cr[k][0] x + cr[k][1] y + cr[k][2] */
    double lo[3], hi[3];              /* the slab's cross-section at xa, xm, xb */
    bool   in;                        /* spans the slab */
} frag;

typedef struct eqline { int i, j; double a, b, c; } eqline;   /* a x + b y + c = 0 */
typedef struct bound { double y[3]; } bound;                   /* at xa, xm, xb */

struct ut__area {
    ut_context *ctx;
    bool        gouraud;
    frag       *f;
    size_t      cap_f;
    eqline     *e;
    size_t      cap_e;
    double     *ev;                   /* slab positions */
    size_t      cap_ev;
    bound      *bd;
    size_t      cap_bd;
    size_t      fragments, pieces;
};

/* ---- one fragment ---- */

/* Sutherland-Hodgman against the half-plane s * (coordinate k - v) <= 0. */
static int clip_axis(double *x, double *y, int n, int k, double v, double s)
{
    double ox[PMAX], oy[PMAX];
    int i, m = 0;
    for (i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double ci = k ? y[i] : x[i], cj = k ? y[j] : x[j];
        bool ini = s * (ci - v) <= 0, inj = s * (cj - v) <= 0;
        if (ini && m < PMAX) {
            ox[m] = x[i];
            oy[m++] = y[i];
        }
        if (ini != inj && m < PMAX) {
            double t = (v - ci) / (cj - ci);
            ox[m] = k ? x[i] + t * (x[j] - x[i]) : v;
            oy[m++] = k ? v : y[i] + t * (y[j] - y[i]);
        }
    }
    memcpy(x, ox, sizeof ox);
    memcpy(y, oy, sizeof oy);
    return m;
}

static double poly_area(const frag *f)
{
    double a = 0;
    int i;
    for (i = 0; i < f->n; i++) {
        int j = (i + 1) % f->n;
        a += f->px[i] * f->py[j] - f->px[j] * f->py[i];
    }
    return 0.5 * fabs(a);
}

/* The plane v = P x + Q y + R through the triangle's corners' values v[3]. */
static void plane(const ut__ref_tri *t, const double v[3], double *P, double *Q, double *R)
{
    double x1 = t->x[1] - t->x[0], y1 = t->y[1] - t->y[0];
    double x2 = t->x[2] - t->x[0], y2 = t->y[2] - t->y[0];
    double d = x1 * y2 - x2 * y1, v1 = v[1] - v[0], v2 = v[2] - v[0];
    *P = (v1 * y2 - v2 * y1) / d;
    *Q = (x1 * v2 - x2 * v1) / d;
    *R = v[0] - *P * t->x[0] - *Q * t->y[0];
}

/* t clipped to the square of pixel (x, y) into f; false when nothing of it is inside. */
static bool make_frag(const ut__ref_tri *t, int x, int y, bool gouraud, frag *f)
{
    int k;
    memcpy(f->px, t->x, 3 * sizeof(double));
    memcpy(f->py, t->y, 3 * sizeof(double));
    f->n = 3;
    f->n = clip_axis(f->px, f->py, f->n, 0, x, -1);
    f->n = f->n ? clip_axis(f->px, f->py, f->n, 0, x + 1, 1) : 0;
    f->n = f->n ? clip_axis(f->px, f->py, f->n, 1, y, -1) : 0;
    f->n = f->n ? clip_axis(f->px, f->py, f->n, 1, y + 1, 1) : 0;
    if (f->n < 3 || !(poly_area(f) > 0))
        return false;
    f->t = t;
    plane(t, t->z, &f->A, &f->B, &f->C);
    if (gouraud)
        for (k = 0; k < 3; k++) {
            double v[3] = { t->a[0][k], t->a[1][k], t->a[2][k] };
            plane(t, v, &f->cr[k][0], &f->cr[k][1], &f->cr[k][2]);
        }
    f->minx = f->maxx = f->px[0];
    f->zlo = f->zhi = f->A * f->px[0] + f->B * f->py[0] + f->C;
    for (k = 1; k < f->n; k++) {
        double z = f->A * f->px[k] + f->B * f->py[k] + f->C;
        f->minx = fmin(f->minx, f->px[k]);
        f->maxx = fmax(f->maxx, f->px[k]);
        f->zlo = fmin(f->zlo, z);
        f->zhi = fmax(f->zhi, z);
    }
    return true;
}

/* The colour of f at (x, y) (alpha 1: the triangle's). */
static void colour_at(const frag *f, bool gouraud, double x, double y, double rgba[4])
{
    int k;
    memcpy(rgba, f->t->rgba, 4 * sizeof(double));
    if (gouraud)
        for (k = 0; k < 3; k++)
            rgba[k] = f->cr[k][0] * x + f->cr[k][1] * y + f->cr[k][2];
}

/* The cross-section [lo, hi] of the convex polygon at x (within its x extent). */
static void section(const frag *f, double x, double *lo, double *hi)
{
    int i;
    *lo = INFINITY;
    *hi = -INFINITY;
    for (i = 0; i < f->n; i++) {
        int j = (i + 1) % f->n;
        double xi = f->px[i], xj = f->px[j], yi = f->py[i], yj = f->py[j], yy;
        if (x < fmin(xi, xj) || x > fmax(xi, xj))
            continue;
        if (xi == xj) {
            *lo = fmin(*lo, fmin(yi, yj));
            *hi = fmax(*hi, fmax(yi, yj));
            continue;
        }
        yy = yi + (x - xi) * (yj - yi) / (xj - xi);
        *lo = fmin(*lo, yy);
        *hi = fmax(*hi, yy);
    }
}

/* ---- the slabs of one pixel ---- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int cmp_bound(const void *a, const void *b)
{
    const bound *p = a, *q = b;
    return p->y[1] < q->y[1] ? -1 : p->y[1] > q->y[1];
}

/* Whether the plane difference d = a x + b y + c changes sign over f's corners (beyond
 * rounding): only then can the two planes' order change inside f. */
static bool crosses(const frag *f, double a, double b, double c, double eps)
{
    bool pos = false, neg = false;
    int v;
    for (v = 0; v < f->n; v++) {
        double d = a * f->px[v] + b * f->py[v] + c;
        pos |= d > eps;
        neg |= d < -eps;
    }
    return pos && neg;
}

/* The depth lines of the pairs whose planes cross inside both fragments; false: no memory. */
static bool depth_lines(ut__area *s, size_t k, size_t *n_e)
{
    size_t i, j;
    *n_e = 0;
    for (i = 0; i < k; i++)
        for (j = i + 1; j < k; j++) {
            const frag *p = &s->f[i], *q = &s->f[j];
            double a = p->A - q->A, b = p->B - q->B, c = p->C - q->C;
            double eps = 1e-12 * (fabs(p->zlo) + fabs(p->zhi) + fabs(q->zlo) + fabs(q->zhi));
            if (p->zhi < q->zlo || q->zhi < p->zlo || (a == 0 && b == 0) ||
                !crosses(p, a, b, c, eps) || !crosses(q, a, b, c, eps))
                continue;
            if (ut__grow(s->ctx, (void **)&s->e, &s->cap_e, *n_e + 1, sizeof *s->e) != UT_OK)
                return false;
            s->e[*n_e].i = (int)i;
            s->e[*n_e].j = (int)j;
            s->e[*n_e].a = a;
            s->e[*n_e].b = b;
            s->e[*n_e].c = c;
            (*n_e)++;
        }
    return true;
}

/* Append x to the slab positions when it lies strictly inside (x0, x0 + 1). */
static void put_x(ut__area *s, size_t *n, double x, int x0)
{
    if (x > x0 && x < x0 + 1)
        s->ev[(*n)++] = x;
}

/* Crossings of the depth line e with every polygon edge, every other depth line (j > i)
 * and the square's top and bottom, inside the square. */
static void line_crossings(ut__area *s, size_t k, size_t n_e, size_t i, int x, int y,
                           size_t *n)
{
    const eqline *e = &s->e[i];
    size_t f, j;
    int v;
    for (f = 0; f < k; f++)
        for (v = 0; v < s->f[f].n; v++) {
            int w = (v + 1) % s->f[f].n;
            double d0 = e->a * s->f[f].px[v] + e->b * s->f[f].py[v] + e->c;
            double d1 = e->a * s->f[f].px[w] + e->b * s->f[f].py[w] + e->c;
            if ((d0 < 0 && d1 > 0) || (d0 > 0 && d1 < 0))
                put_x(s, n, s->f[f].px[v] + d0 / (d0 - d1) * (s->f[f].px[w] - s->f[f].px[v]), x);
        }
    for (j = i + 1; j < n_e; j++) {
        const eqline *g = &s->e[j];
        double det = e->a * g->b - g->a * e->b, cx, cy;
        if (det == 0)
            continue;
        cx = (e->b * g->c - g->b * e->c) / det;
        cy = (g->a * e->c - e->a * g->c) / det;
        if (cy >= y && cy <= y + 1)
            put_x(s, n, cx, x);
    }
    if (e->a != 0) {                                /* (a horizontal one meets neither) */
        put_x(s, n, -(e->b * y + e->c) / e->a, x);
        put_x(s, n, -(e->b * (y + 1) + e->c) / e->a, x);
    }
}

/* The slab positions in [x, x + 1], sorted: the square's sides, the fragments' corners,
 * the crossings of their edges with each other and every crossing of a depth line. */
static bool slab_positions(ut__area *s, size_t k, size_t n_e, int x, int y, size_t *n_ev)
{
    size_t i, j, n = 0, edges = (size_t)PMAX * k;
    size_t need = 2 + edges + n_e + edges * edges / 2 + n_e * (edges + n_e + 2);
    int v, u;
    if (ut__grow(s->ctx, (void **)&s->ev, &s->cap_ev, need, sizeof *s->ev) != UT_OK)
        return false;
    s->ev[n++] = x;
    s->ev[n++] = x + 1;
    for (i = 0; i < k; i++)
        for (v = 0; v < s->f[i].n; v++)
            put_x(s, &n, s->f[i].px[v], x);
    for (i = 0; i < k; i++)                         /* proper crossings of two edges */
        for (j = i + 1; j < k; j++)
            for (v = 0; v < s->f[i].n; v++)
                for (u = 0; u < s->f[j].n; u++) {
                    const frag *p = &s->f[i], *q = &s->f[j];
                    int v1 = (v + 1) % p->n, u1 = (u + 1) % q->n;
                    double rx = p->px[v1] - p->px[v], ry = p->py[v1] - p->py[v];
                    double qx = q->px[u1] - q->px[u], qy = q->py[u1] - q->py[u];
                    double wx = q->px[u] - p->px[v], wy = q->py[u] - p->py[v];
                    double det = rx * qy - ry * qx, t, r;
                    if (det == 0)
                        continue;
                    t = (wx * qy - wy * qx) / det;
                    r = (wx * ry - wy * rx) / det;
                    if (t > 0 && t < 1 && r > 0 && r < 1)
                        put_x(s, &n, p->px[v] + t * rx, x);
                }
    for (i = 0; i < n_e; i++) {
        if (s->e[i].b == 0)                         /* a vertical depth line */
            put_x(s, &n, -s->e[i].c / s->e[i].a, x);
        line_crossings(s, k, n_e, i, x, y, &n);
    }
    qsort(s->ev, n, sizeof *s->ev, cmp_double);
    for (i = j = 0; i < n; i++)
        if (j == 0 || s->ev[i] != s->ev[j - 1])
            s->ev[j++] = s->ev[i];
    *n_ev = j;
    return true;
}

/* Add the integral of the visible colour over the trapezoid between boundaries b0 < b1
 * of slab [xa, xb] to acc; returns the area it covered (0: background). */
static double trapezoid(ut__area *s, size_t k, double xa, double xb, const bound *b0,
                        const bound *b1, double acc[4])
{
    double xm = 0.5 * (xa + xb), ym = 0.5 * (b0->y[1] + b1->y[1]), zbest = INFINITY;
    double area = (xb - xa) * ((b1->y[0] - b0->y[0]) + (b1->y[2] - b0->y[2])) * 0.5;
    double c1[4], c2[4], a1, a2;
    const frag *best = NULL;
    size_t i;
    int c;
    if (!(area > 0))
        return 0;
    for (i = 0; i < k; i++) {
        const frag *f = &s->f[i];
        double z;
        if (!f->in || !(f->lo[1] < ym && ym < f->hi[1]))
            continue;
        z = f->A * xm + f->B * ym + f->C;
        if (z < zbest) {
            zbest = z;
            best = f;
        }
    }
    if (!best)
        return 0;
    s->pieces++;
    /* two triangles of the trapezoid, each its area times the colour at its centroid */
    a1 = 0.5 * (xb - xa) * (b1->y[2] - b0->y[2]);
    a2 = 0.5 * (xb - xa) * (b1->y[0] - b0->y[0]);
    colour_at(best, s->gouraud, (xa + 2 * xb) / 3, (b0->y[0] + b0->y[2] + b1->y[2]) / 3, c1);
    colour_at(best, s->gouraud, (2 * xa + xb) / 3, (b0->y[0] + b1->y[2] + b1->y[0]) / 3, c2);
    for (c = 0; c < 4; c++)
        acc[c] += a1 * c1[c] + a2 * c2[c];
    return area;
}

/* The general case: every slab of the pixel; returns the covered area, false on no memory. */
static bool slabs(ut__area *s, size_t k, int x, int y, double acc[4], double *covered)
{
    size_t n_e, n_ev, i, j, nb;
    *covered = 0;
    if (!depth_lines(s, k, &n_e) || !slab_positions(s, k, n_e, x, y, &n_ev) ||
        ut__grow(s->ctx, (void **)&s->bd, &s->cap_bd, 2 + 2 * k + n_e, sizeof *s->bd) != UT_OK)
        return false;
    for (i = 0; i + 1 < n_ev; i++) {
        double xs[3] = { s->ev[i], 0.5 * (s->ev[i] + s->ev[i + 1]), s->ev[i + 1] };
        int q;
        nb = 0;
        for (q = 0; q < 3; q++) {
            s->bd[0].y[q] = y;
            s->bd[1].y[q] = y + 1;
        }
        nb = 2;
        for (j = 0; j < k; j++) {
            frag *f = &s->f[j];
            f->in = f->minx <= xs[0] && f->maxx >= xs[2];
            if (!f->in)
                continue;
            for (q = 0; q < 3; q++) {
                section(f, xs[q], &f->lo[q], &f->hi[q]);
                s->bd[nb].y[q] = f->lo[q];
                s->bd[nb + 1].y[q] = f->hi[q];
            }
            nb += 2;
        }
        for (j = 0; j < n_e; j++) {
            const eqline *e = &s->e[j];
            if (e->b == 0 || !s->f[e->i].in || !s->f[e->j].in)
                continue;
            for (q = 0; q < 3; q++)
                s->bd[nb].y[q] = -(e->a * xs[q] + e->c) / e->b;
            nb++;
        }
        qsort(s->bd, nb, sizeof *s->bd, cmp_bound);
        for (j = 0; j + 1 < nb; j++) {
            double ym = 0.5 * (s->bd[j].y[1] + s->bd[j + 1].y[1]);
            if (ym > y && ym < y + 1)
                *covered += trapezoid(s, k, xs[0], xs[2], &s->bd[j], &s->bd[j + 1], acc);
        }
    }
    return true;
}

/* Fragment f covers the whole square and lies in front of every other fragment there
 * (planes: in front at the four corners is in front everywhere). */
static bool dominates(const ut__area *s, size_t k, size_t i, int x, int y)
{
    const frag *f = &s->f[i];
    size_t j;
    int c;
    if (poly_area(f) < 1 - 1e-12)
        return false;
    for (j = 0; j < k; j++)
        for (c = 0; c < 4 && j != i; c++) {
            const frag *g = &s->f[j];
            double cx = x + (c & 1), cy = y + (c >> 1);
            double zf = f->A * cx + f->B * cy + f->C, zg = g->A * cx + g->B * cy + g->C;
            if (!(zf < zg || (zf == zg && i < j)))
                return false;
        }
    return true;
}

/* Pixel (x, y) from the fragments s->f[0..k) (in drawing order) over background bg. */
static bool pixel(ut__area *s, size_t k, int x, int y, const double bg[4], float out[4])
{
    double acc[4] = { 0, 0, 0, 0 }, covered = 0;
    size_t i;
    int c;
    for (i = 0; i < k; i++)
        if (dominates(s, k, i, x, y)) {
            colour_at(&s->f[i], s->gouraud, x + 0.5, y + 0.5, acc);
            covered = 1;
            break;
        }
    if (i == k && k > 0 && !slabs(s, k, x, y, acc, &covered))
        return false;
    if (covered > 1)
        covered = 1;
    for (c = 0; c < 4; c++)
        out[c] = (float)(acc[c] + (1 - covered) * bg[c]);
    return true;
}

/* ---- the image ---- */

ut_status ut__area_new(ut_context *ctx, bool gouraud, ut__area **out)
{
    ut__area *s = ut__calloc(ctx, 1, sizeof *s);
    *out = NULL;
    if (!s)
        return ut__nomem(ctx, "the area coverage state");
    s->ctx = ctx;
    s->gouraud = gouraud;
    *out = s;
    return UT_OK;
}

void ut__area_free(ut__area *s)
{
    if (!s)
        return;
    ut__free(s->ctx, s->f);
    ut__free(s->ctx, s->e);
    ut__free(s->ctx, s->ev);
    ut__free(s->ctx, s->bd);
    ut__free(s->ctx, s);
}

/* One row: the triangles whose boxes meet it (list[0..n)), their pixels in x order. */
static ut_status draw_row(ut__area *s, const ut__ref_tri *t, const size_t *list, size_t n,
                          int w, int y, const double bg[4], float *out)
{
    int x;
    for (x = 0; x < w; x++) {
        size_t i, k = 0;
        for (i = 0; i < n; i++) {
            const ut__ref_tri *u = &t[list[i]];
            double lo = fmin(u->x[0], fmin(u->x[1], u->x[2]));
            double hi = fmax(u->x[0], fmax(u->x[1], u->x[2]));
            if (hi <= x || lo >= x + 1)
                continue;
            if (ut__grow(s->ctx, (void **)&s->f, &s->cap_f, k + 1, sizeof *s->f) != UT_OK)
                return UT_ERR_NOMEM;
            k += make_frag(u, x, y, s->gouraud, &s->f[k]);
        }
        s->fragments += k;
        if (!pixel(s, k, x, y, bg, out + 4 * (size_t)x))
            return UT_ERR_NOMEM;
    }
    return UT_OK;
}

ut_status ut__area_draw(ut__area *s, const ut__ref_tri *t, size_t n, int w, int h,
                        const double bg[4], float *out, ut_raster_stats *st)
{
    size_t *list = NULL, cap = 0, i, m;
    ut_status rc = UT_OK;
    int y;
    for (y = 0; y < h && rc == UT_OK; y++) {
        for (i = m = 0; i < n; i++) {      /* the triangles meeting row y, in drawing order */
            double lo = fmin(t[i].y[0], fmin(t[i].y[1], t[i].y[2]));
            double hi = fmax(t[i].y[0], fmax(t[i].y[1], t[i].y[2]));
            if (hi <= y || lo >= y + 1)
                continue;
            if ((rc = ut__grow(s->ctx, (void **)&list, &cap, m + 1, sizeof *list)) != UT_OK)
                break;
            list[m++] = i;
        }
        if (rc == UT_OK)
            rc = draw_row(s, t, list, m, w, y, bg, out + 4 * (size_t)y * (size_t)w);
    }
    ut__free(s->ctx, list);
    st->depth_tests += s->fragments;
    st->pixels_shaded += s->pieces;
    return rc == UT_OK ? UT_OK : ut__nomem(s->ctx, "the area coverage fragments");
}
