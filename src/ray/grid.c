/* src/ray/grid.c: the uniform grid of the course: each cell lists the primitives whose
 * (padded) boxes overlap it, about 3 cells per primitive (Cleary & Wyvill's cube-root rule),
 * at most 256 per axis; traversal by 3D-DDA (Amanatides & Woo 1987) with mailboxing.  The
 * walk stops once the best hit lies before the current cell's exit, so the closest hit
 * equals --accel none's (a primitive hit at or before that t overlaps a visited cell). */
#include "ray.h"
#include <math.h>
#include <string.h>

#define GRID_MAX 256

static int clampi(double v, int n)
{
    if (!(v >= 0))
        return 0;
    if (v >= n)
        return n - 1;
    return (int)v;
}

ut_status ut__grid_build(ut__rt *rt)
{
    ut__grid *g = &rt->grid;
    double ext[3], mx = 0, vol = 1, f;
    size_t i, n_cells, total = 0;
    int k;
    if (rt->n_prims == 0)
        return UT_OK;
    for (k = 0; k < 3; k++) {
        g->lo[k] = rt->lo[k];
        g->hi[k] = rt->hi[k];
        ext[k] = g->hi[k] - g->lo[k];
        if (ext[k] > mx)
            mx = ext[k];
    }
    if (!(mx > 0))
        mx = 1;
    for (k = 0; k < 3; k++)
        vol *= fmax(ext[k], mx / GRID_MAX);
    f = cbrt(3.0 * (double)rt->n_prims / vol);
    n_cells = 1;
    for (k = 0; k < 3; k++) {
        double nk = floor(fmax(ext[k], 0) * f + 0.5);
        g->n[k] = nk < 1 ? 1 : nk > GRID_MAX ? GRID_MAX : (int)nk;
        if (!(ext[k] > 0)) {        /* flat: one cell of a nominal width */
            ext[k] = mx / GRID_MAX;
            g->hi[k] = g->lo[k] + ext[k];
            g->n[k] = 1;
        }
        g->cell[k] = ext[k] / g->n[k];
        g->inv_cell[k] = g->n[k] / ext[k];
        n_cells *= (size_t)g->n[k];
    }
    g->start = ut__calloc(rt->ctx, n_cells + 1, sizeof *g->start);
    if (!g->start)
        return ut__nomem(rt->ctx, "the grid cells");
    for (i = 0; i < rt->n_prims; i++) {          /* count */
        int a[3], b[3], x, y, z;
        for (k = 0; k < 3; k++) {
            a[k] = clampi((rt->box[i][k] - g->lo[k]) * g->inv_cell[k], g->n[k]);
            b[k] = clampi((rt->box[i][3 + k] - g->lo[k]) * g->inv_cell[k], g->n[k]);
        }
        for (z = a[2]; z <= b[2]; z++)
            for (y = a[1]; y <= b[1]; y++)
                for (x = a[0]; x <= b[0]; x++)
                    g->start[((size_t)z * g->n[1] + y) * g->n[0] + x + 1]++;
        total += (size_t)(b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
        if (total >= UINT32_MAX)
            return ut__fail(rt->ctx, UT_ERR_NOMEM, "the grid needs more than 2^32 references");
    }
    for (i = 0; i < n_cells; i++)
        g->start[i + 1] += g->start[i];
    g->refs = ut__calloc(rt->ctx, total ? total : 1, sizeof *g->refs);
    if (!g->refs)
        return ut__nomem(rt->ctx, "the grid references");
    for (i = 0; i < rt->n_prims; i++) {          /* fill, in primitive order */
        int a[3], b[3], x, y, z;
        for (k = 0; k < 3; k++) {
            a[k] = clampi((rt->box[i][k] - g->lo[k]) * g->inv_cell[k], g->n[k]);
            b[k] = clampi((rt->box[i][3 + k] - g->lo[k]) * g->inv_cell[k], g->n[k]);
        }
        for (z = a[2]; z <= b[2]; z++)
            for (y = a[1]; y <= b[1]; y++)
                for (x = a[0]; x <= b[0]; x++)
                    g->refs[g->start[((size_t)z * g->n[1] + y) * g->n[0] + x]++] = (uint32_t)i;
    }
    for (i = n_cells; i > 0; i--)                /* the fill advanced start[] by one cell */
        g->start[i] = g->start[i - 1];
    g->start[0] = 0;
    rt->accel_bytes = (n_cells + 1) * sizeof *g->start + total * sizeof *g->refs +
                      rt->n_prims * sizeof(uint32_t);
    return UT_OK;
}

typedef struct walk {
    int    c[3], step[3];
    double next[3], delta[3];
    double t;                 /* entry of the current cell */
} walk;

/* Set up the DDA over [t0, t1] of the ray; false when it misses the grid. */
static bool walk_init(const ut__grid *g, const ut__ray *r, double t1, walk *w)
{
    const double *o = &r->o.x, *d = &r->d.x;
    double t0 = r->tmin;
    int k;
    for (k = 0; k < 3; k++) {
        double a = (g->lo[k] - o[k]) * r->inv[k], b = (g->hi[k] - o[k]) * r->inv[k];
        if (a != a || b != b)
            continue;
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        if (a > t0)
            t0 = a;
        if (b < t1)
            t1 = b;
    }
    if (!(t0 <= t1 * (1 + 1e-12) + 1e-300))
        return false;
    w->t = t0;
    for (k = 0; k < 3; k++) {
        double p = o[k] + t0 * d[k];
        w->c[k] = clampi((p - g->lo[k]) * g->inv_cell[k], g->n[k]);
        if (d[k] > 0) {
            w->step[k] = 1;
            w->next[k] = (g->lo[k] + (w->c[k] + 1) * g->cell[k] - o[k]) * r->inv[k];
            w->delta[k] = g->cell[k] * r->inv[k];
        } else if (d[k] < 0) {
            w->step[k] = -1;
            w->next[k] = (g->lo[k] + w->c[k] * g->cell[k] - o[k]) * r->inv[k];
            w->delta[k] = -g->cell[k] * r->inv[k];
        } else {
            w->step[k] = 0;
            w->next[k] = HUGE_VAL;
            w->delta[k] = 0;
        }
    }
    return true;
}

/* Exit distance of the current cell; advances to the next cell (false: left the grid). */
static bool walk_step(const ut__grid *g, walk *w, double *exit_t)
{
    int k = w->next[0] < w->next[1] ? (w->next[0] < w->next[2] ? 0 : 2)
                                    : (w->next[1] < w->next[2] ? 1 : 2);
    *exit_t = w->next[k];
    if (w->step[k] == 0)
        return false;
    w->c[k] += w->step[k];
    w->next[k] += w->delta[k];
    return w->c[k] >= 0 && w->c[k] < g->n[k];
}

static void new_ray(ut__tctx *tc)
{
    if (++tc->ray_id == 0) {    /* wrapped: forget every mark */
        memset(tc->mail, 0, tc->rt->n_prims * sizeof *tc->mail);
        tc->ray_id = 1;
    }
}

bool ut__grid_closest(ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__grid *g = &tc->rt->grid;
    walk w;
    bool hit = false, more = true;
    if (!g->start || !walk_init(g, r, h->t, &w))
        return false;
    new_ray(tc);
    while (more) {
        size_t cell = ((size_t)w.c[2] * g->n[1] + w.c[1]) * g->n[0] + w.c[0];
        uint32_t j;
        double exit_t;
        tc->cnt->node_tests++;
        for (j = g->start[cell]; j < g->start[cell + 1]; j++) {
            uint32_t p = g->refs[j];
            if (tc->mail[p] == tc->ray_id)
                continue;
            tc->mail[p] = tc->ray_id;
            hit |= ut__prim_hit(tc, p, r, h);
        }
        more = walk_step(g, &w, &exit_t);
        if (h->t <= exit_t)
            break;
    }
    return hit;
}

bool ut__grid_any(ut__tctx *tc, const ut__ray *r)
{
    const ut__grid *g = &tc->rt->grid;
    walk w;
    bool more = true;
    if (!g->start || !walk_init(g, r, r->tmax, &w))
        return false;
    new_ray(tc);
    while (more) {
        size_t cell = ((size_t)w.c[2] * g->n[1] + w.c[1]) * g->n[0] + w.c[0];
        uint32_t j;
        double exit_t;
        tc->cnt->node_tests++;
        for (j = g->start[cell]; j < g->start[cell + 1]; j++) {
            uint32_t p = g->refs[j];
            if (tc->mail[p] == tc->ray_id)
                continue;
            tc->mail[p] = tc->ray_id;
            if (ut__prim_any(tc, p, r))
                return true;
        }
        more = walk_step(g, &w, &exit_t);
        if (exit_t >= r->tmax)
            break;
    }
    return false;
}
