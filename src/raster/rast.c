/* src/raster/rast.c: float-path triangle rasterization with the top-left rule, depth test
 * "less" and flat colour.  Precision: edge functions in float on coordinates < 2^16 px carry
 * a relative error of about 2^-22 of |E|; the canonical edge order makes the error identical
 * on both sides of a shared edge, which is what watertightness needs.  Band-parallel. */
#include "raster.h"
#include <math.h>
#include <string.h>

#define BAND_ROWS 16

typedef struct edge {
    float ax, ay, bx, by;   /* canonical endpoints */
    float sign;             /* +1 if the triangle's edge runs a->b, -1 if b->a */
    bool  top_left;         /* in the triangle's own direction */
} edge;

/* E(p) for the triangle's direction: (b - a) x (p - a) with the canonical a, b. */
static float edge_eval(const edge *e, float px, float py)
{
    float v = (e->bx - e->ax) * (py - e->ay) - (e->by - e->ay) * (px - e->ax);
    return e->sign * v;
}

static bool lex_less(float ax, float ay, float bx, float by)
{
    return ax < bx || (ax == bx && ay < by);
}

static void edge_setup(edge *e, float ax, float ay, float bx, float by)
{
    float dx = bx - ax, dy = by - ay;
    e->top_left = dy < 0 || (dy == 0 && dx > 0);
    if (lex_less(ax, ay, bx, by)) {
        e->ax = ax; e->ay = ay; e->bx = bx; e->by = by; e->sign = 1;
    } else {
        e->ax = bx; e->ay = by; e->bx = ax; e->by = ay; e->sign = -1;
    }
}

static bool inside(const edge *e, float v)
{
    return v > 0 || (v == 0 && e->top_left);
}

typedef struct setup {
    edge  e[3];
    float z[3];
    int   x0, y0, x1, y1;   /* pixel bounding box, inclusive */
} setup;

/* Orient the triangle so that E01(v2) > 0 and build its edges; false if degenerate or
 * not finite. */
static bool tri_setup(const ut__rtri *t, int w, int h, setup *s)
{
    float x[3], y[3], area;
    int i0 = 0, i1 = 1, i2 = 2, k;
    float minx, maxx, miny, maxy;
    for (k = 0; k < 3; k++)
        if (!isfinite(t->x[k]) || !isfinite(t->y[k]) || !isfinite(t->z[k]))
            return false;
    area = (t->x[1] - t->x[0]) * (t->y[2] - t->y[0]) - (t->y[1] - t->y[0]) * (t->x[2] - t->x[0]);
    if (area == 0 || !isfinite(area))
        return false;
    if (area < 0) {
        i1 = 2;
        i2 = 1;
    }
    x[0] = t->x[i0]; y[0] = t->y[i0]; s->z[0] = t->z[i0];
    x[1] = t->x[i1]; y[1] = t->y[i1]; s->z[1] = t->z[i1];
    x[2] = t->x[i2]; y[2] = t->y[i2]; s->z[2] = t->z[i2];
    /* edge k is opposite vertex k: e0 = v1->v2, e1 = v2->v0, e2 = v0->v1 */
    edge_setup(&s->e[0], x[1], y[1], x[2], y[2]);
    edge_setup(&s->e[1], x[2], y[2], x[0], y[0]);
    edge_setup(&s->e[2], x[0], y[0], x[1], y[1]);
    minx = fminf(x[0], fminf(x[1], x[2]));
    maxx = fmaxf(x[0], fmaxf(x[1], x[2]));
    miny = fminf(y[0], fminf(y[1], y[2]));
    maxy = fmaxf(y[0], fmaxf(y[1], y[2]));
    /* centres px + 0.5 in [minx, maxx] */
    if (maxx < 0.5f || maxy < 0.5f || minx > w - 0.5f || miny > h - 0.5f)
        return false;
    s->x0 = minx <= 0.5f ? 0 : (int)ceilf(minx - 0.5f);
    s->y0 = miny <= 0.5f ? 0 : (int)ceilf(miny - 0.5f);
    s->x1 = maxx >= w - 0.5f ? w - 1 : (int)floorf(maxx - 0.5f);
    s->y1 = maxy >= h - 0.5f ? h - 1 : (int)floorf(maxy - 0.5f);
    return s->x0 <= s->x1 && s->y0 <= s->y1;
}

typedef struct band_job {
    ut__target       *t;
    const ut__rtri   *tris;
    size_t            n;
    int               n_bands;
    ut__raster_counts *counts;   /* one per band */
} band_job;

static void draw_band(void *user, size_t band)
{
    band_job *j = user;
    ut__target *t = j->t;
    ut__raster_counts *c = &j->counts[band];
    int by0 = (int)band * BAND_ROWS, by1 = by0 + BAND_ROWS - 1;
    size_t i;
    if (by1 >= t->h)
        by1 = t->h - 1;
    for (i = 0; i < j->n; i++) {
        setup s;
        int x, y, ya, yb;
        if (!tri_setup(&j->tris[i], t->w, t->h, &s)) {
            if (band == 0)
                c->tris_degenerate++;
            continue;
        }
        ya = s.y0 > by0 ? s.y0 : by0;
        yb = s.y1 < by1 ? s.y1 : by1;
        for (y = ya; y <= yb; y++) {
            float py = y + 0.5f;
            for (x = s.x0; x <= s.x1; x++) {
                float px = x + 0.5f;
                float w0 = edge_eval(&s.e[0], px, py);
                float w1, w2, sum, z;
                size_t o;
                if (!inside(&s.e[0], w0))
                    continue;
                w1 = edge_eval(&s.e[1], px, py);
                if (!inside(&s.e[1], w1))
                    continue;
                w2 = edge_eval(&s.e[2], px, py);
                if (!inside(&s.e[2], w2))
                    continue;
                sum = w0 + w1 + w2;
                z = (w0 * s.z[0] + w1 * s.z[1] + w2 * s.z[2]) / sum;
                o = (size_t)y * (size_t)t->w + (size_t)x;
                if (t->depth) {
                    c->depth_tests++;
                    if (!(z < t->depth[o]))
                        continue;
                    c->depth_passes++;
                    t->depth[o] = z;
                }
                memcpy(&t->color[4 * o], j->tris[i].rgba, 4 * sizeof(float));
                c->pixels_shaded++;
            }
        }
    }
}

ut_status ut__raster_flat(ut_context *ctx, int threads, ut__target *t, const ut__rtri *tris,
                          size_t n, ut__raster_counts *counts)
{
    band_job j;
    int b;
    ut_status st;
    j.t = t;
    j.tris = tris;
    j.n = n;
    j.n_bands = (t->h + BAND_ROWS - 1) / BAND_ROWS;
    j.counts = ut__calloc(ctx, (size_t)j.n_bands, sizeof *j.counts);
    if (!j.counts)
        return ut__nomem(ctx, "raster band counters");
    st = ut__parallel_for(ctx, threads, (size_t)j.n_bands, draw_band, &j);
    memset(counts, 0, sizeof *counts);
    for (b = 0; b < j.n_bands; b++) {
        counts->pixels_shaded += j.counts[b].pixels_shaded;
        counts->depth_tests += j.counts[b].depth_tests;
        counts->depth_passes += j.counts[b].depth_passes;
        counts->tris_degenerate += j.counts[b].tris_degenerate;
    }
    ut__free(ctx, j.counts);
    return st;
}

void ut__raster_cover(const ut__rtri *tri, int w, int h, uint32_t *cover)
{
    setup s;
    int x, y;
    if (!tri_setup(tri, w, h, &s))
        return;
    for (y = s.y0; y <= s.y1; y++)
        for (x = s.x0; x <= s.x1; x++) {
            float px = x + 0.5f, py = y + 0.5f;
            if (inside(&s.e[0], edge_eval(&s.e[0], px, py)) &&
                inside(&s.e[1], edge_eval(&s.e[1], px, py)) &&
                inside(&s.e[2], edge_eval(&s.e[2], px, py)))
                cover[(size_t)y * (size_t)w + (size_t)x]++;
        }
}
