/* src/radiosity/ff.c: form factors F_ij from element i (its centroid) to element j
 * (docs/radiosity.md, "Form factors"): the analytic point-to-polygon contour integral
 * (Lambert; Nishita & Nakamae 1985) of the part of j in front of i's plane, exact for the
 * differential area; the ray method multiplies it by j's visible fraction, the
 * cos cos / r^2-weighted share of `samples` stratified points on j that a BVH shadow ray
 * reaches (Wallace, Elmquist & Haines 1989). */
#include "radiosity.h"
#include <math.h>
#include <string.h>

#define MAX_POLY 1024

double ut_ff_point_polygon(ut_vec3d p, ut_vec3d n, const ut_vec3d *q, int k)
{
    ut_vec3d c[MAX_POLY + 1];
    double sum = 0, nl = sqrt(ut__v3_dot(n, n));
    int m = 0, i;
    if (!q || k < 3 || k > MAX_POLY || !(nl > 0))
        return 0;
    n = ut__v3_scale(n, 1 / nl);
    /* Sutherland-Hodgman against the plane through p: keep n . (x - p) >= 0 */
    for (i = 0; i < k; i++) {
        ut_vec3d a = ut__v3_sub(q[i], p), b = ut__v3_sub(q[(i + 1) % k], p);
        double da = ut__v3_dot(n, a), db = ut__v3_dot(n, b);
        if (da >= 0)
            c[m++] = a;
        if ((da >= 0) != (db >= 0) && m <= MAX_POLY) {
            double t = da / (da - db);
            c[m++] = ut__v3_add(a, ut__v3_scale(ut__v3_sub(b, a), t));
        }
    }
    if (m < 3)
        return 0;
    for (i = 0; i < m; i++) {
        ut_vec3d a = c[i], b = c[(i + 1) % m], x = ut__v3_cross(a, b);
        double s = sqrt(ut__v3_dot(x, x));
        if (s > 0)
            sum += atan2(s, ut__v3_dot(a, b)) * ut__v3_dot(n, x) / s;
    }
    return fabs(sum) / (2 * UT__RAD_PI);
}

static void corners(const ut_radiosity *rad, const ut__rel *e, ut_vec3d q[4])
{
    int k;
    for (k = 0; k < e->nv; k++)
        q[k] = rad->vtx[e->v[k]].p;
}

/* Sample point s of count on element e: stratified in u, a golden-ratio sequence in v with a
 * hashed offset, mapped bilinearly onto a quad or folded onto a triangle. */
static ut_vec3d sample_point(const ut_vec3d q[4], int nv, int s, int count, uint32_t seed)
{
    uint32_t h = seed * 2654435761u ^ (uint32_t)s * 40503u;
    double ju, u, v;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    ju = (h & 0xffff) / 65536.0;
    u = (s + ju) / count;
    v = fmod((s + 1) * 0.6180339887498949 + (h >> 16) / 65536.0, 1.0);
    if (nv == 4) {
        ut_vec3d a = ut__v3_add(q[0], ut__v3_scale(ut__v3_sub(q[1], q[0]), u));
        ut_vec3d b = ut__v3_add(q[3], ut__v3_scale(ut__v3_sub(q[2], q[3]), u));
        return ut__v3_add(a, ut__v3_scale(ut__v3_sub(b, a), v));
    }
    if (u + v > 1)
        u = 1 - u, v = 1 - v;
    return ut__v3_add(q[0], ut__v3_add(ut__v3_scale(ut__v3_sub(q[1], q[0]), u),
                                   ut__v3_scale(ut__v3_sub(q[2], q[0]), v)));
}

static double visible(const ut__ffctx *f, const ut__rel *ei, const ut__rel *ej, size_t i,
                      size_t j, int worker)
{
    const ut_radiosity *rad = f->rad;
    ut__rcount cnt;
    ut__tctx tc;
    ut_vec3d q[4], o = ut__v3_add(ei->c, ut__v3_scale(ei->n, 1e-7 * rad->diag));
    double wv = 0, wall = 0;
    int s;
    (void)worker;
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rad->rt;
    tc.cnt = &cnt;
    corners(rad, ej, q);
    for (s = 0; s < f->samples; s++) {
        ut_vec3d t = sample_point(q, ej->nv, s, f->samples, (uint32_t)(i * 7919u + j));
        ut_vec3d d = ut__v3_sub(ut__v3_add(t, ut__v3_scale(ej->n, 1e-7 * rad->diag)), o);
        double r2 = ut__v3_dot(d, d), ci, cj, w;
        ut__ray r;
        if (!(r2 > 0))
            continue;
        ci = ut__v3_dot(ei->n, d);
        cj = -ut__v3_dot(ej->n, d);
        if (ci <= 0 || cj <= 0)
            continue;
        w = ci * cj / (r2 * r2);
        wall += w;
        memset(&r, 0, sizeof r);
        r.o = ut__v3(o.x, o.y, o.z);
        r.d = ut__v3(d.x, d.y, d.z);
        r.tmin = 0;
        r.tmax = 1;
        ut__ray_setup(&r);
        if (!ut__rt_any(&tc, &r))
            wv += w;
    }
    return wall > 0 ? wv / wall : 1;
}

double ut__ff_pair(const ut__ffctx *f, const ut__rel *ei, size_t i, const ut__rel *ej,
                   size_t j, int worker, double *unoccluded)
{
    ut_vec3d q[4];
    double F;
    *unoccluded = 0;
    if (ut__v3_dot(ej->n, ut__v3_sub(ei->c, ej->c)) <= 0)
        return 0;                                /* i is behind j's front side */
    corners(f->rad, ej, q);
    F = *unoccluded = ut_ff_point_polygon(ei->c, ei->n, q, ej->nv);
    if (F > 0 && f->method == UT_FF_RAY)
        F *= visible(f, ei, ej, i, j, worker);
    return F;
}

void ut__ff_row_point(const ut__ffctx *f, size_t i, double *row, int worker)
{
    const ut_radiosity *rad = f->rad;
    const ut__rel *ei = &rad->el[i];
    double un;
    size_t j;
    for (j = 0; j < rad->n_el; j++)
        row[j] = j == i ? 0 : ut__ff_pair(f, ei, i, &rad->el[j], j, worker, &un);
}

/* F_ji for every j: element j's centroid to polygon i (the column of the same matrix the
 * rows fill, so shooting solves the gathering system exactly). */
static void col_point(const ut__ffctx *f, size_t i, double *col)
{
    const ut_radiosity *rad = f->rad;
    const ut__rel *ei = &rad->el[i];
    ut_vec3d q[4];
    size_t j;
    corners(rad, ei, q);
    for (j = 0; j < rad->n_el; j++) {
        const ut__rel *ej = &rad->el[j];
        double F;
        col[j] = 0;
        if (j == i || ut__v3_dot(ei->n, ut__v3_sub(ej->c, ei->c)) <= 0)
            continue;
        F = ut_ff_point_polygon(ej->c, ej->n, q, ei->nv);
        if (F > 0 && f->method == UT_FF_RAY)
            F *= visible(f, ej, ei, j, i, 0);
        col[j] = F;
    }
}

ut_status ut__ff_shot(ut_context *ctx, const ut__ffctx *f, size_t i, double *gain)
{
    const ut_radiosity *rad = f->rad;
    size_t j;
    ut_status st;
    if (ut__ff_parallel(f)) {
        col_point(f, i, gain);
        for (j = 0; j < rad->n_el; j++)
            gain[j] = rad->el[i].area > 0 ? gain[j] * rad->el[j].area / rad->el[i].area : 0;
        return UT_OK;
    }
    if ((st = ut__ff_row_cube(ctx, f, i, gain)) != UT_OK)
        return st;
    return UT_OK;
}

bool ut__ff_parallel(const ut__ffctx *f)
{
    return f->method == UT_FF_ANALYTIC || f->method == UT_FF_RAY;
}

ut_status ut__ff_row(ut_context *ctx, const ut__ffctx *f, size_t i, double *row)
{
    if (ut__ff_parallel(f)) {
        ut__ff_row_point(f, i, row, 0);
        return UT_OK;
    }
    return ut__ff_row_cube(ctx, f, i, row);
}

ut_status ut__ff_init(ut_context *ctx, ut__ffctx *f, const ut_radiosity *rad, ut_ff_method m,
                      int res, int samples, int threads)
{
    memset(f, 0, sizeof *f);
    f->rad = rad;
    f->method = m;
    f->res = res;
    f->samples = samples;
    f->threads = threads;
    if (m == UT_FF_HEMICUBE || m == UT_FF_PLANE)
        return ut__ff_cube_tables(ctx, f);
    return UT_OK;
}

void ut__ff_free(ut_context *ctx, ut__ffctx *f)
{
    ut__free(ctx, f->dtop);
    ut__free(ctx, f->dside);
    f->dtop = f->dside = NULL;
    ut__ff_cube_scratch_free(ctx, f);
}
