/* src/raster/rast.c: float-path rasterization of triangles and lines into bands of samples,
 * with the top-left rule, per-sample depth "less", flat / attribute / shader colour,
 * slope-scaled depth offset, supersampling and the resolve filters.  See raster.h. */
#include "raster.h"
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>

#define BAND_ROWS 16

/* Edge a->b as E(p) = sign * (A px + B py + C) with A, B, C computed in double from the
 * endpoints in canonical (lexicographic) order: the triangle on the other side of a shared
 * edge computes the same A, B, C and the opposite sign, so the two values at any sample are
 * exact negations.  Products of float coordinates are exact in double; a sum rounds once,
 * so |E| errs by about 2^-52 of its terms (far below a sample at any coordinate < 2^24). */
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

/* Fill n RGBA samples with one colour: one sample, then doubling copies. */
static void fill4(float *dst, const float rgba[4], size_t n)
{
    size_t done = 1;
    if (n == 0)
        return;
    memcpy(dst, rgba, 4 * sizeof(float));
    while (done < n) {
        size_t k = done < n - done ? done : n - done;
        memcpy(dst + 4 * done, dst, 4 * sizeof(float) * k);
        done += k;
    }
}

typedef struct edge {
    double A, B, C;
    double sign;            /* +1 if the triangle's edge runs a->b, -1 if b->a */
    bool   top_left;        /* in the triangle's own direction */
} edge;

static double edge_eval(const edge *e, double px, double py)
{
    return e->sign * (e->A * px + e->B * py + e->C);
}

static bool lex_less(float ax, float ay, float bx, float by)
{
    return ax < bx || (ax == bx && ay < by);
}

static void edge_setup(edge *e, float ax, float ay, float bx, float by)
{
    float dx = bx - ax, dy = by - ay;
    double cax, cay, cbx, cby;
    e->top_left = dy < 0 || (dy == 0 && dx > 0);
    if (lex_less(ax, ay, bx, by)) {
        cax = ax; cay = ay; cbx = bx; cby = by; e->sign = 1;
    } else {
        cax = bx; cay = by; cbx = ax; cby = ay; e->sign = -1;
    }
    /* (b - a) x (p - a) = (cay - cby) px + (cbx - cax) py + ((cby - cay) cax - (cbx - cax) cay) */
    e->A = cay - cby;
    e->B = cbx - cax;
    e->C = (cby - cay) * cax - (cbx - cax) * cay;
}

static bool inside(const edge *e, double v)
{
    return v > 0 || (v == 0 && e->top_left);
}

typedef struct setup {
    edge  e[3];
    const ut__rvert *v[3];  /* in edge order: e[k] is opposite v[k] */
    float z[3];
    double inv_area;        /* 1 / (w0 + w1 + w2): the edge values sum to the doubled area */
    int   x0, y0, x1, y1;   /* sample bounding box, inclusive */
    bool  valid;
} setup;

/* The scaled corners of t (x, y times s samples per pixel), its doubled signed area and
 * its sample box inside [0, W) x [0, H) (box[] = x0, y0, x1, y1): false if degenerate, not
 * finite or off screen.  tri_setup's first half, and all the OpenCL engine's host needs of
 * a triangle (its kernel does the rest, kernels/zbuf.cl). */
static bool tri_box(const ut__rtri *t, float s, int W, int H, float x[3], float y[3],
                    double *area, int box[4])
{
    float minx, maxx, miny, maxy;
    int k;
    for (k = 0; k < 3; k++) {
        x[k] = t->v[k].x * s;
        y[k] = t->v[k].y * s;
        if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(t->v[k].z))
            return false;
    }
    *area = ((double)x[1] - x[0]) * ((double)y[2] - y[0]) -
            ((double)y[1] - y[0]) * ((double)x[2] - x[0]);
    if (*area == 0 || !isfinite(*area))
        return false;
    minx = fminf(x[0], fminf(x[1], x[2]));
    maxx = fmaxf(x[0], fmaxf(x[1], x[2]));
    miny = fminf(y[0], fminf(y[1], y[2]));
    maxy = fmaxf(y[0], fmaxf(y[1], y[2]));
    /* centres px + 0.5 in [minx, maxx] */
    if (maxx < 0.5f || maxy < 0.5f || minx > W - 0.5f || miny > H - 0.5f)
        return false;
    box[0] = minx <= 0.5f ? 0 : (int)ceilf(minx - 0.5f);
    box[1] = miny <= 0.5f ? 0 : (int)ceilf(miny - 0.5f);
    box[2] = maxx >= W - 0.5f ? W - 1 : (int)floorf(maxx - 0.5f);
    box[3] = maxy >= H - 0.5f ? H - 1 : (int)floorf(maxy - 0.5f);
    return box[0] <= box[2] && box[1] <= box[3];
}

/* Scale the triangle by s (samples per pixel), orient it so that E01(v2) > 0, build its
 * edges and bounding box inside [0, W) x [0, H) samples; false if degenerate, not finite or
 * off screen. */
static bool tri_setup(const ut__rtri *t, float s, int W, int H, float zoff, setup *st)
{
    float x[3], y[3], xo[3], yo[3];
    double area;
    int k, ord[3] = { 0, 1, 2 }, box[4];
    st->valid = false;
    if (!tri_box(t, s, W, H, x, y, &area, box))
        return false;
    if (area < 0) {
        ord[1] = 2;
        ord[2] = 1;
    }
    st->inv_area = 1.0 / fabs(area);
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
    st->x0 = box[0];
    st->y0 = box[1];
    st->x1 = box[2];
    st->y1 = box[3];
    st->valid = true;
    return true;
}

/* The samples of row py that can be inside: the interval where every edge function is >= 0,
 * widened by one sample on each side (the exact per-sample test decides). */
static void row_span(const setup *s, double py, int *xa, int *xb)
{
    double lo = s->x0, hi = s->x1 + 1.0;
    int k;
    for (k = 0; k < 3; k++) {
        const edge *e = &s->e[k];
        double a = e->sign * e->A, r = e->sign * (e->B * py + e->C);
        if (a > 0) {
            double xm = -r / a - 0.5;         /* centre x + 0.5 >= -r / a */
            if (xm > lo) lo = xm;
        } else if (a < 0) {
            double xm = -r / a - 0.5;
            if (xm < hi) hi = xm;
        }
    }
    if (!(lo <= hi + 2)) {              /* empty (or NaN) */
        *xa = 1;
        *xb = 0;
        return;
    }
    *xa = lo <= s->x0 ? s->x0 : lo >= s->x1 ? s->x1 : (int)floor(lo) - 1;
    *xb = hi >= s->x1 ? s->x1 : hi <= s->x0 ? s->x0 : (int)ceil(hi) + 1;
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
    setup           *setups;         /* one per triangle */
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
        float is = (float)s->inv_area;          /* affine: one reciprocal per triangle */
        for (k = 0; k < d->n_attr; k++)
            attr[k] = (w0 * s->v[0]->a[k] + w1 * s->v[1]->a[k] + w2 * s->v[2]->a[k]) * is;
    }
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

/* Draw triangle ti's samples in rows [row0, row1) (buffer row 0 = sample row row0); owner is
 * the band or, with an interleave, the engine (which then draws only its own samples). */
static void draw_tri(job *j, size_t ti, int W, int row0, int row1, float *col, float *dep,
                     ut__raster_counts *c, int owner)
{
    const ut__raster_desc *d = j->d;
    const setup *s = &j->setups[ti];
    const ut__rtri *t = &j->tris[ti];
    bool il = d->interleave != UT__IL_BANDS;
    int x, y, ya, yb;
    ya = s->y0 > row0 ? s->y0 : row0;
    yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        int xa, xb, first = -1, last = -1, covered = 0;
        row_span(s, py, &xa, &xb);
        for (x = xa; x <= xb; x++) {
            double px = x + 0.5, w0, w1, w2;
            float z;
            size_t o;
            if (il && !owns(d, owner, x, y))
                continue;
            w0 = edge_eval(&s->e[0], px, py);
            if (!inside(&s->e[0], w0))
                continue;
            w1 = edge_eval(&s->e[1], px, py);
            if (!inside(&s->e[1], w1))
                continue;
            w2 = edge_eval(&s->e[2], px, py);
            if (!inside(&s->e[2], w2))
                continue;
            if (first < 0)
                first = x;
            last = x;
            covered++;
            z = (float)((w0 * s->z[0] + w1 * s->z[1] + w2 * s->z[2]) * s->inv_area);
            o = (size_t)(y - row0) * (size_t)W + (size_t)x;
            if (d->depth_test) {
                c->depth_tests++;
                if (!(z < dep[o]))
                    continue;
                c->depth_passes++;
                dep[o] = z;
            }
            if (!d->tris_depth_only) {
                shade_sample(d, s, t, (float)px, (float)py, (float)w0, (float)w1, (float)w2,
                             &col[4 * o]);
                c->pixels_shaded++;
            }
        }
        if (d->span && covered) {
            ut__span sp;
            sp.y = y;
            sp.first = first;
            sp.last = last;
            sp.covered = covered;
            sp.tri = (uint32_t)ti;
            sp.flat = !d->shade && !d->color_attr;
            sp.owner = owner;
            d->span(d->span_user, &sp);
        }
    }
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
                for (x = 0; x < 4 * d->w; x++)
                    bo[x] = to_u8(src[x]);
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

static void draw_band(void *user, size_t band, int worker)
{
    job *j = user;
    const ut__raster_desc *d = j->d;
    ut__raster_counts *c = &j->counts[band];
    int S = d->ss, W = d->w * S;
    int prow0 = (int)band * BAND_ROWS, prow1 = prow0 + BAND_ROWS;
    int row0, row1;
    float *col = j->scratch_color + (size_t)worker * j->scratch_px * 4;
    float *dep = j->scratch_depth ? j->scratch_depth + (size_t)worker * j->scratch_px : NULL;
    size_t n, i;
    if (prow1 > d->h)
        prow1 = d->h;
    row0 = prow0 * S;
    row1 = prow1 * S;
    n = (size_t)(row1 - row0) * (size_t)W;
    fill4(col, d->background, n);
    for (i = 0; dep && i < n; i++)
        dep[i] = 1.0f;
    for (i = j->bin_tri_start[band]; i < j->bin_tri_start[band + 1]; i++)
        draw_tri(j, j->bin_tris[i], W, row0, row1, col, dep, c, (int)band);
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
            draw_tri(j, i, W, 0, d->h * S, j->scratch_color, j->scratch_depth, &j->counts[e],
                     (int)e);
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

#define SETUP_CHUNK 4096

static void setup_chunk(void *user, size_t chunk, int worker)
{
    job *j = user;
    const ut__raster_desc *d = j->d;
    size_t i, end = (chunk + 1) * SETUP_CHUNK;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    for (i = chunk * SETUP_CHUNK; i < end; i++) {
        const ut__rtri *t = &j->tris[i];
        float zoff = d->depth_test ? depth_offset(t, d->offset_factor, d->offset_units) : 0;
        tri_setup(t, (float)d->ss, d->w * d->ss, d->h * d->ss, zoff, &j->setups[i]);
    }
}

/* Sample rows a line can touch: its y extent widened by its width. */
static bool line_rows(const ut__raster_desc *d, const ut__rline *l, int *r0, int *r1)
{
    float S = (float)d->ss, y0 = fminf(l->y[0], l->y[1]) * S - S, y1 = fmaxf(l->y[0], l->y[1]) * S + S;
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
    size_t i, *fill;
    int pass, b;
    *items = NULL;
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
            int r0, r1;
            if (!rows(user, i, &r0, &r1))
                continue;
            for (b = r0 / rows_per_band; b <= r1 / rows_per_band && b < n_bands; b++) {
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

static bool tri_rows(const void *user, size_t i, int *r0, int *r1)
{
    const setup *s = &((const job *)user)->setups[i];
    *r0 = s->y0;
    *r1 = s->y1;
    return s->valid;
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
    counts->scratch_bytes = n * 5 * sizeof(float) + j->n_tris * sizeof *j->setups;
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
    size_t i;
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
    n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    j.setups = ut__alloc_array(ctx, n_tris ? n_tris : 1, sizeof *j.setups);
    if (!j.setups) {
        st = ut__nomem(ctx, "triangle setup");
        goto done;
    }
    if ((st = ut__parallel_for(ctx, threads, (n_tris + SETUP_CHUNK - 1) / SETUP_CHUNK,
                               setup_chunk, &j)) != UT_OK ||
        (st = ut__bin(ctx, n_tris, tri_rows, &j, BAND_ROWS * d->ss, n_bands, &j.bin_tris,
                      &j.bin_tri_start)) != UT_OK ||
        (st = ut__bin(ctx, n_lines, line_rows_of, &j, BAND_ROWS * d->ss, n_bands,
                      &j.bin_lines, &j.bin_line_start)) != UT_OK)
        goto done;
    for (i = 0; i < n_tris; i++)
        counts->tris_degenerate += !j.setups[i].valid;
    if (d->interleave != UT__IL_BANDS) {
        st = draw_interleaved(ctx, &j, threads, counts);
        goto done;
    }
    if (threads > n_bands)
        threads = n_bands;
    j.scratch_px = (size_t)d->w * d->ss * (size_t)BAND_ROWS * d->ss;
    j.scratch_color = ut__alloc_array(ctx, (size_t)threads * j.scratch_px, 4 * sizeof(float));
    j.scratch_depth = need_depth ? ut__alloc_array(ctx, (size_t)threads * j.scratch_px,
                                                   sizeof(float))
                                 : NULL;
    j.counts = ut__calloc(ctx, (size_t)n_bands, sizeof *j.counts);
    if (!j.scratch_color || (need_depth && !j.scratch_depth) || !j.counts) {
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
    counts->scratch_bytes = (size_t)threads * j.scratch_px * (4 + (need_depth ? 1 : 0)) *
                                sizeof(float) +
                            n_tris * sizeof *j.setups +
                            (j.bin_tri_start[n_bands] + j.bin_line_start[n_bands]) * 4;
    if (st == UT_OK && d->filter != UT__FILTER_BOX && out)
        st = ut__resolve_tent(ctx, d->w, d->h, d->filter, out);
done:
    ut__free(ctx, j.setups);
    ut__free(ctx, j.bin_tris);
    ut__free(ctx, j.bin_tri_start);
    ut__free(ctx, j.bin_lines);
    ut__free(ctx, j.bin_line_start);
    ut__free(ctx, j.scratch_color);
    ut__free(ctx, j.scratch_depth);
    ut__free(ctx, j.counts);
    return st;
}

void ut__raster_cover(const ut__rtri *tri, int w, int h, uint32_t *cover)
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

/* ---- the OpenCL engine's view (raster.h): the float path's kernel sets up triangles
 * itself from the ut__rtri array; the host only bins them ---- */

typedef struct bin_job {
    const ut__raster_desc *d;
    const ut__rtri *tris;
    size_t          n;
    int32_t        *rows;        /* per triangle: first and last sample row, or -1 */
} bin_job;

static void box_chunk(void *user, size_t chunk, int worker)
{
    bin_job *bj = user;
    const ut__raster_desc *d = bj->d;
    size_t i, end = (chunk + 1) * SETUP_CHUNK;
    (void)worker;
    if (end > bj->n)
        end = bj->n;
    for (i = chunk * SETUP_CHUNK; i < end; i++) {
        float x[3], y[3];
        double area;
        int box[4];
        bool ok = tri_box(&bj->tris[i], (float)d->ss, d->w * d->ss, d->h * d->ss, x, y, &area,
                          box);
        bj->rows[2 * i] = ok ? box[1] : -1;
        bj->rows[2 * i + 1] = ok ? box[3] : -1;
    }
}

static bool tri_rows_box(const void *user, size_t i, int *r0, int *r1)
{
    const bin_job *bj = user;
    *r0 = bj->rows[2 * i];
    *r1 = bj->rows[2 * i + 1];
    return *r0 >= 0;
}

void ut__raster_prep_free(ut_context *ctx, ut__raster_prep *p)
{
    if (p->rec_owned)
        ut__free(ctx, p->rec);
    ut__free(ctx, p->bin_tris);
    ut__free(ctx, p->bin_start);
    memset(p, 0, sizeof *p);
}

ut_status ut__raster_prepare_float(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p)
{
    bin_job bj;
    ut_status st;
    int threads = d->threads > 0 ? d->threads : ctx->threads;
    size_t i;
    memset(p, 0, sizeof *p);
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || d->n_attr < 0 ||
        d->n_attr > UT__RA_MAX || n >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad description");
    bj.d = d;
    bj.tris = tris;
    bj.n = n;
    if (!(bj.rows = ut__alloc_array(ctx, n ? 2 * n : 2, sizeof *bj.rows)))
        return ut__nomem(ctx, "raster bins");
    p->n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    if ((st = ut__parallel_for(ctx, threads, (n + SETUP_CHUNK - 1) / SETUP_CHUNK, box_chunk,
                               &bj)) != UT_OK ||
        (st = ut__bin(ctx, n, tri_rows_box, &bj, BAND_ROWS * d->ss, p->n_bands, &p->bin_tris,
                      &p->bin_start)) != UT_OK) {
        ut__free(ctx, bj.rows);
        ut__raster_prep_free(ctx, p);
        return st;
    }
    for (i = 0; i < n; i++)
        p->n_degenerate += bj.rows[2 * i] < 0;
    ut__free(ctx, bj.rows);
    p->bytes = p->bin_start[p->n_bands] * 4 + ((size_t)p->n_bands + 1) * sizeof(size_t) +
               2 * n * sizeof *bj.rows;
    return UT_OK;
}
