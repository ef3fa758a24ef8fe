/* src/render/area_lines.c: exact area coverage of lines (--aa area in --mode wire and hidden
 * --lines appel, docs/rendering.md "Exact area coverage of lines").  A line is the region
 * the raster's DDA fills as its samples grow dense: along the major axis the ends' span,
 * across it one pixel centred on the segment (a parallelogram; butt ends square to the major
 * axis).  Each pixel gets, in double, the exact area of the union of the lines in its square,
 * the line drawn last on top where lines overlap (the raster's overwrite order), and the
 * uncovered rest is background.  Error: rounding only (about 1e-15 of a pixel per piece),
 * except in a pixel holding more than EXACT_MAX pieces, integrated on a GRID^2 lattice. */
#include "render_impl.h"
#include "../core/image_impl.h"

#define LP 12                        /* a parallelogram clipped to a square: at most 8 corners */
#define EXACT_MAX 32                 /* pieces in a pixel that get the exact union */
#define GRID 64                      /* the sample lattice of a pixel holding more */

typedef struct lpoly {
    double x[LP], y[LP];
    int    n;
    double xmin, xmax;
    double lo, hi;                   /* the cross-section at the slab's middle */
    bool   in;
    size_t line;
} lpoly;

typedef struct lscratch {
    ut_context *ctx;
    lpoly      *p;
    size_t      cap_p;
    double     *xs, *ev, *acc;
    size_t      cap_xs, cap_ev, cap_acc;
} lscratch;

/* The corners of line l's region in order around it; false when it is empty (no extent
 * along its major axis, so the DDA draws nothing). */
static bool line_shape(const ut_line2d *l, double x[4], double y[4])
{
    double dx = l->x1 - l->x0, dy = l->y1 - l->y0;
    bool xmajor = fabs(dx) >= fabs(dy);
    if (!(xmajor ? dx != 0 : dy != 0) || !isfinite(dx) || !isfinite(dy))
        return false;
    if (xmajor) {
        x[0] = l->x0, y[0] = l->y0 - 0.5;
        x[1] = l->x1, y[1] = l->y1 - 0.5;
        x[2] = l->x1, y[2] = l->y1 + 0.5;
        x[3] = l->x0, y[3] = l->y0 + 0.5;
    } else {
        x[0] = l->x0 - 0.5, y[0] = l->y0;
        x[1] = l->x0 + 0.5, y[1] = l->y0;
        x[2] = l->x1 + 0.5, y[2] = l->y1;
        x[3] = l->x1 - 0.5, y[3] = l->y1;
    }
    return true;
}

/* Sutherland-Hodgman against one axis-aligned half-plane: coordinate (0 x, 1 y) of each
 * corner >= v (keep_above) or <= v. */
static void clip_axis(lpoly *p, int axis, double v, bool keep_above)
{
    double ox[LP], oy[LP];
    int n = 0, i;
    for (i = 0; i < p->n; i++) {
        int j = (i + 1) % p->n;
        double ci = axis ? p->y[i] : p->x[i], cj = axis ? p->y[j] : p->x[j];
        bool ii = keep_above ? ci >= v : ci <= v, ij = keep_above ? cj >= v : cj <= v;
        if (ii) {
            ox[n] = p->x[i], oy[n] = p->y[i], n++;
        }
        if (ii != ij && n < LP) {
            double t = (v - ci) / (cj - ci);
            ox[n] = axis ? p->x[i] + t * (p->x[j] - p->x[i]) : v;
            oy[n] = axis ? v : p->y[i] + t * (p->y[j] - p->y[i]);
            n++;
        }
    }
    memcpy(p->x, ox, sizeof ox);
    memcpy(p->y, oy, sizeof oy);
    p->n = n;
}

static double poly_area(const lpoly *p)
{
    double a = 0;
    int i;
    for (i = 0; i < p->n; i++) {
        int j = (i + 1) % p->n;
        a += p->x[i] * p->y[j] - p->x[j] * p->y[i];
    }
    return 0.5 * fabs(a);
}

/* Line i's region inside [x0, x1] x [y0, y1] into *p; false when it has no area there. */
static bool clip_line(const ut_line2d *l, double x0, double y0, double x1, double y1,
                      lpoly *p)
{
    int k;
    if (!line_shape(l, p->x, p->y))
        return false;
    p->n = 4;
    clip_axis(p, 1, y0, true);
    clip_axis(p, 1, y1, false);
    clip_axis(p, 0, x0, true);
    clip_axis(p, 0, x1, false);
    if (p->n < 3)
        return false;
    p->xmin = p->xmax = p->x[0];
    for (k = 1; k < p->n; k++) {
        p->xmin = fmin(p->xmin, p->x[k]);
        p->xmax = fmax(p->xmax, p->x[k]);
    }
    return p->xmax > p->xmin && poly_area(p) > 0;
}

/* Where segment a0-a1 crosses b0-b1 strictly inside both: its x in *x. */
static bool seg_cross_x(double ax0, double ay0, double ax1, double ay1, double bx0, double by0,
                        double bx1, double by1, double *x)
{
    double dax = ax1 - ax0, day = ay1 - ay0, dbx = bx1 - bx0, dby = by1 - by0;
    double d = dax * dby - day * dbx, t, u;
    if (d == 0)
        return false;
    t = ((bx0 - ax0) * dby - (by0 - ay0) * dbx) / d;
    u = ((bx0 - ax0) * day - (by0 - ay0) * dax) / d;
    if (!(t > 0 && t < 1 && u > 0 && u < 1))
        return false;
    *x = ax0 + t * dax;
    return true;
}

/* Ascending, in place: Shell's sort with Ciura's gaps (a pixel holds tens of values). */
static void sort_doubles(double *a, size_t n)
{
    static const size_t gaps[8] = { 701, 301, 132, 57, 23, 10, 4, 1 };
    size_t g, i, j;
    for (g = 0; g < 8; g++)
        for (i = gaps[g]; i < n; i++) {
            double v = a[i];
            for (j = i; j >= gaps[g] && a[j - gaps[g]] > v; j -= gaps[g])
                a[j] = a[j - gaps[g]];
            a[j] = v;
        }
}

/* Does side i of p lie on the square's outline (both ends on one of its sides)?  Such a side
 * meets another piece's side only at a corner of that piece, already a break. */
static bool on_outline(const lpoly *p, int i, double px, double py)
{
    int j = (i + 1) % p->n;
    return (p->x[i] == p->x[j] && (p->x[i] == px || p->x[i] == px + 1)) ||
           (p->y[i] == p->y[j] && (p->y[i] == py || p->y[i] == py + 1));
}

/* The slab breaks of the k pieces inside [px, px + 1] x [py, py + 1]: its sides, every
 * corner and every crossing of two pieces' sides, sorted, into s->xs; their number in *n. */
static ut_status slab_breaks(lscratch *s, size_t k, double px, double py, size_t *n)
{
    size_t a, b, m = 0, need = 2;
    int i, j;
    for (a = 0; a < k; a++)
        need += (size_t)s->p[a].n * (1 + LP * (k - a));
    if (ut__grow(s->ctx, (void **)&s->xs, &s->cap_xs, need, sizeof *s->xs) != UT_OK)
        return UT_ERR_NOMEM;
    s->xs[m++] = px;
    s->xs[m++] = px + 1;
    for (a = 0; a < k; a++) {
        const lpoly *p = &s->p[a];
        for (i = 0; i < p->n; i++)
            s->xs[m++] = p->x[i];
        for (b = a + 1; b < k; b++) {
            const lpoly *q = &s->p[b];
            for (i = 0; i < p->n; i++)
                for (j = 0; j < q->n && !on_outline(p, i, px, py); j++) {
                    int i1 = (i + 1) % p->n, j1 = (j + 1) % q->n;
                    double x;
                    if (!on_outline(q, j, px, py) &&
                        seg_cross_x(p->x[i], p->y[i], p->x[i1], p->y[i1], q->x[j], q->y[j],
                                    q->x[j1], q->y[j1], &x) && x > px && x < px + 1)
                        s->xs[m++] = x;
                }
        }
    }
    sort_doubles(s->xs, m);
    *n = m;
    return UT_OK;
}

/* Piece p's cross-section [lo, hi] at x (not a corner's x). */
static void cross_section(lpoly *p, double x)
{
    int i;
    p->in = x > p->xmin && x < p->xmax;
    p->lo = HUGE_VAL;
    p->hi = -HUGE_VAL;
    for (i = 0; p->in && i < p->n; i++) {
        int j = (i + 1) % p->n;
        double xa = p->x[i], xb = p->x[j], y;
        if (!((xa < x && x < xb) || (xb < x && x < xa)))
            continue;
        y = p->y[i] + (x - xa) * (p->y[j] - p->y[i]) / (xb - xa);
        p->lo = fmin(p->lo, y);
        p->hi = fmax(p->hi, y);
    }
    p->in &= p->hi > p->lo;
}

/* The k pieces' visible areas in s->acc (the later piece on top).  Between two breaks no
 * two sides cross, so each piece's cross-section has linear ends there and their order is
 * fixed: each run between neighbouring ends is a trapezoid, of area width x its height at
 * the slab's middle.  Work: O(c) slabs for c corners and crossings (c <= 8k + 64k^2 / 2),
 * each O(k^2). */
static ut_status pixel_union(lscratch *s, size_t k, double px, double py)
{
    size_t nb, b, i, j, m;
    ut_status st;
    if ((st = slab_breaks(s, k, px, py, &nb)) != UT_OK)
        return st;
    if (ut__grow(s->ctx, (void **)&s->ev, &s->cap_ev, 2 * k, sizeof *s->ev) != UT_OK)
        return UT_ERR_NOMEM;
    for (b = 0; b + 1 < nb; b++) {
        double xa = s->xs[b], xb = s->xs[b + 1], xm = 0.5 * (xa + xb), w = xb - xa;
        if (!(w > 0) || xa < px || xb > px + 1)
            continue;
        for (i = m = 0; i < k; i++) {
            cross_section(&s->p[i], xm);
            if (s->p[i].in) {
                s->ev[m++] = s->p[i].lo;
                s->ev[m++] = s->p[i].hi;
            }
        }
        sort_doubles(s->ev, m);
        for (j = 0; j + 1 < m; j++) {
            double g = s->ev[j + 1] - s->ev[j], y = 0.5 * (s->ev[j] + s->ev[j + 1]);
            if (!(g > 0))
                continue;
            for (i = k; i-- > 0;)
                if (s->p[i].in && s->p[i].lo <= y && y <= s->p[i].hi) {
                    s->acc[i] += w * g;
                    break;
                }
        }
    }
    return UT_OK;
}

/* Does piece p (convex, either winding) hold the point (x, y)? */
static bool piece_holds(const lpoly *p, double x, double y)
{
    int i, pos = 0, neg = 0;
    for (i = 0; i < p->n; i++) {
        int j = (i + 1) % p->n;
        double c = (p->x[j] - p->x[i]) * (y - p->y[i]) - (p->y[j] - p->y[i]) * (x - p->x[i]);
        pos += c > 0;
        neg += c < 0;
    }
    return !(pos && neg);
}

/* The k pieces' visible areas in s->acc on a GRID x GRID lattice of the pixel's sample
 * points (the topmost piece holding each): for pixels holding more than EXACT_MAX pieces,
 * where the exact union's O(k^4) work is unbounded in practice (the apex of a fan). */
static void pixel_grid(lscratch *s, size_t k, double px, double py)
{
    const double cell = 1.0 / GRID;
    int u, v;
    size_t i;
    for (v = 0; v < GRID; v++)
        for (u = 0; u < GRID; u++) {
            double x = px + (u + 0.5) * cell, y = py + (v + 0.5) * cell;
            for (i = k; i-- > 0;)
                if (x > s->p[i].xmin && x < s->p[i].xmax && piece_holds(&s->p[i], x, y)) {
                    s->acc[i] += cell * cell;
                    break;
                }
        }
}

/* Pixel (px, py) of the lines idx[0, k) (in drawing order) into out[4]. */
static ut_status shade_pixel(lscratch *s, const ut_line2d *l, const size_t *idx, size_t k,
                             int px, int py, const float bg[4], float out[4], size_t *shaded)
{
    double c[3] = { 0, 0, 0 }, cov = 0;
    size_t i, m = 0;
    ut_status st;
    if (ut__grow(s->ctx, (void **)&s->p, &s->cap_p, k, sizeof *s->p) != UT_OK ||
        ut__grow(s->ctx, (void **)&s->acc, &s->cap_acc, k, sizeof *s->acc) != UT_OK)
        return UT_ERR_NOMEM;
    for (i = 0; i < k; i++)
        if (clip_line(&l[idx[i]], px, py, px + 1.0, py + 1.0, &s->p[m])) {
            s->p[m].line = idx[i];
            s->acc[m++] = 0;
        }
    if (m == 1)
        s->acc[0] = poly_area(&s->p[0]);
    else if (m > EXACT_MAX)
        pixel_grid(s, m, px, py);
    else if (m > 1 && (st = pixel_union(s, m, px, py)) != UT_OK)
        return st;
    for (i = 0; i < m; i++) {
        const float *rgb = l[s->p[i].line].rgb;
        c[0] += s->acc[i] * rgb[0];
        c[1] += s->acc[i] * rgb[1];
        c[2] += s->acc[i] * rgb[2];
        cov += s->acc[i];
    }
    cov = fmin(cov, 1);
    *shaded += m > 0;
    out[0] = (float)(c[0] + (1 - cov) * bg[0]);
    out[1] = (float)(c[1] + (1 - cov) * bg[1]);
    out[2] = (float)(c[2] + (1 - cov) * bg[2]);
    out[3] = (float)(cov + (1 - cov) * bg[3]);
    return UT_OK;
}

/* Line l's rows (clamped to [0, h)): false when it meets none. */
static bool line_rows(const ut_line2d *l, int h, int *r0, int *r1)
{
    double x[4], y[4], lo, hi;
    int k;
    if (!line_shape(l, x, y))
        return false;
    lo = hi = y[0];
    for (k = 1; k < 4; k++) {
        lo = fmin(lo, y[k]);
        hi = fmax(hi, y[k]);
    }
    if (!(hi > 0) || !(lo < h))
        return false;
    *r0 = lo <= 0 ? 0 : (int)lo;
    *r1 = hi >= h ? h - 1 : (int)ceil(hi) - 1;
    return *r1 >= *r0;
}

/* Line l's columns in row y (clamped to [0, w)): false when it meets none. */
static bool line_cols(const ut_line2d *l, int y, int w, int *c0, int *c1)
{
    lpoly p;
    if (!clip_line(l, -HUGE_VAL, y, HUGE_VAL, y + 1.0, &p) || !(p.xmax > 0) || !(p.xmin < w))
        return false;
    *c0 = p.xmin <= 0 ? 0 : (int)p.xmin;
    *c1 = p.xmax >= w ? w - 1 : (int)ceil(p.xmax) - 1;
    return *c1 >= *c0;
}

typedef struct lbins {
    size_t *row_at, *row_ent;        /* CSR: row y's lines row_ent[row_at[y], row_at[y + 1]) */
    size_t *col_at, *col_ent;        /* the same for the columns of the current row */
    int    *cr;                      /* the current row's entries' column ranges */
    size_t  cap_col_ent, cap_cr;
} lbins;

static ut_status bin_rows(ut_context *ctx, const ut_line2d *l, size_t n, int h, lbins *b)
{
    size_t i, total = 0;
    int y, r0, r1;
    if (!(b->row_at = ut__calloc(ctx, (size_t)h + 1, sizeof *b->row_at)))
        return ut__nomem(ctx, "the line rows");
    for (i = 0; i < n; i++)
        if (line_rows(&l[i], h, &r0, &r1))
            for (y = r0; y <= r1; y++)
                b->row_at[y + 1]++;
    for (y = 0; y < h; y++)
        b->row_at[y + 1] += b->row_at[y];
    total = b->row_at[h];
    if (!(b->row_ent = ut__alloc_array(ctx, total ? total : 1, sizeof *b->row_ent)))
        return ut__nomem(ctx, "the line rows");
    for (i = 0; i < n; i++)
        if (line_rows(&l[i], h, &r0, &r1))
            for (y = r0; y <= r1; y++)
                b->row_ent[b->row_at[y]++] = i;
    for (y = h; y > 0; y--)                   /* the fill moved each start to the next's */
        b->row_at[y] = b->row_at[y - 1];
    b->row_at[0] = 0;
    return UT_OK;
}

/* Row y's lines into per-column lists (b->col_at, b->col_ent), in drawing order. */
static ut_status bin_cols(ut_context *ctx, const ut_line2d *l, int y, int w, lbins *b)
{
    size_t e0 = b->row_at[y], m = b->row_at[y + 1] - e0, e, total;
    int x;
    if (ut__grow(ctx, (void **)&b->cr, &b->cap_cr, 2 * m + 2, sizeof *b->cr) != UT_OK)
        return UT_ERR_NOMEM;
    memset(b->col_at, 0, ((size_t)w + 1) * sizeof *b->col_at);
    for (e = 0; e < m; e++) {
        int *c = &b->cr[2 * e];
        if (!line_cols(&l[b->row_ent[e0 + e]], y, w, &c[0], &c[1]))
            c[0] = 1, c[1] = 0;
        for (x = c[0]; x <= c[1]; x++)
            b->col_at[x + 1]++;
    }
    for (x = 0; x < w; x++)
        b->col_at[x + 1] += b->col_at[x];
    total = b->col_at[w];
    if (ut__grow(ctx, (void **)&b->col_ent, &b->cap_col_ent, total + 1, sizeof *b->col_ent) !=
        UT_OK)
        return UT_ERR_NOMEM;
    for (e = 0; e < m; e++)
        for (x = b->cr[2 * e]; x <= b->cr[2 * e + 1]; x++)
            b->col_ent[b->col_at[x]++] = b->row_ent[e0 + e];
    for (x = w; x > 0; x--)
        b->col_at[x] = b->col_at[x - 1];
    b->col_at[0] = 0;
    return UT_OK;
}

ut_status ut__area_lines_draw(ut_context *ctx, const ut_line2d *l, size_t n, int w, int h,
                              const float bg[4], float *out, size_t *pixels_shaded)
{
    lscratch s;
    lbins b;
    ut_status st;
    int x, y;
    memset(&s, 0, sizeof s);
    memset(&b, 0, sizeof b);
    s.ctx = ctx;
    *pixels_shaded = 0;
    st = bin_rows(ctx, l, n, h, &b);
    if (st == UT_OK && !(b.col_at = ut__alloc_array(ctx, (size_t)w + 1, sizeof *b.col_at)))
        st = ut__nomem(ctx, "the line columns");
    for (y = 0; y < h && st == UT_OK; y++) {
        if ((st = bin_cols(ctx, l, y, w, &b)) != UT_OK)
            break;
        for (x = 0; x < w && st == UT_OK && !ctx->cancelled; x++) {
            size_t a = b.col_at[x], k = b.col_at[x + 1] - a;
            float *o = &out[4 * ((size_t)y * (size_t)w + (size_t)x)];
            if (!k)
                memcpy(o, bg, 4 * sizeof *o);
            else
                st = shade_pixel(&s, l, &b.col_ent[a], k, x, y, bg, o, pixels_shaded);
        }
        if (ctx->cancelled)
            break;
    }
    ut__free(ctx, b.row_at);
    ut__free(ctx, b.row_ent);
    ut__free(ctx, b.col_at);
    ut__free(ctx, b.col_ent);
    ut__free(ctx, b.cr);
    ut__free(ctx, s.p);
    ut__free(ctx, s.xs);
    ut__free(ctx, s.ev);
    ut__free(ctx, s.acc);
    return st;
}

ut_status ut__render_area_lines(ut_context *ctx, const ut_scene *sc, ut__frame *f,
                                ut_image *img, ut_render_stats *stats, ut__report *rep)
{
    size_t px = (size_t)f->o.width * (size_t)f->o.height, n = 0, i;
    ut_line2d *l = NULL;
    float *out = NULL;
    double t0 = ut__now_ms(), t1;
    ut_status st = ut__lines_collect(ctx, sc, f, &l, &n, &stats->raster);
    t1 = ut__now_ms();
    if (st == UT_OK) {
        out = img->format == UT_PIXEL_FORMAT_RGBAF32
                  ? (float *)(void *)img->data
                  : ut__alloc_array(ctx, px * 4, sizeof *out);
        if (!out)
            st = ut__nomem(ctx, "the line coverage image");
    }
    if (st == UT_OK)
        st = ut__area_lines_draw(ctx, l, n, f->o.width, f->o.height, f->rd.background, out,
                                 &stats->raster.pixels_shaded);
    if (st == UT_OK && !ctx->cancelled && img->format == UT_PIXEL_FORMAT_RGBA8)
        for (i = 0; i < 4 * px; i++)
            img->data[i] = ut__unorm8(out[i]);
    if (out && img->format != UT_PIXEL_FORMAT_RGBAF32)
        ut__free(ctx, out);
    ut__free(ctx, l);
    rep->setup_ms = t1 - t0;
    rep->render_ms = ut__now_ms() - t1;
    rep->bytes_allocated = n * sizeof *l +
                           (img->format == UT_PIXEL_FORMAT_RGBA8 ? px * 4 * sizeof(float) : 0);
    return st;
}
