/* src/geom/tess.c: uniform tessellation of Bezier patches, spheres and NFF cones into
 * triangle soups for the rasterizer.  Adaptive, error-bounded tessellation is issue #5;
 * this is the plain uniform grid, exact at its vertices (Bernstein evaluation in double). */
#include "geom.h"
#include <math.h>
#include <string.h>

#define UT_PI 3.14159265358979323846

void ut__tess_free(ut__tess *t)
{
    if (!t || !t->ctx)
        return;
    ut__free(t->ctx, t->pos);
    ut__free(t->ctx, t->nrm);
    memset(t, 0, sizeof *t);
}

static ut_status tess_reserve(ut__tess *t, size_t more)
{
    size_t cap_before = t->cap;
    ut_status st = ut__grow(t->ctx, (void **)&t->pos, &t->cap, 3 * (t->n_tris + more),
                            sizeof *t->pos);
    if (st != UT_OK)
        return st;
    if (t->cap != cap_before || !t->nrm) {
        ut_vec3f *n = ut__realloc(t->ctx, t->nrm, t->cap * sizeof *n);
        if (!n)
            return ut__nomem(t->ctx, "tessellation normals");
        t->nrm = n;
    }
    return UT_OK;
}

static void tess_tri(ut__tess *t, const ut_vec3d p[3], const ut_vec3d n[3])
{
    size_t k = 3 * t->n_tris;
    int i;
    for (i = 0; i < 3; i++) {
        t->pos[k + i] = ut_v3f_from_d(p[i]);
        t->nrm[k + i] = ut_v3f_from_d(n[i]);
    }
    t->n_tris++;
}

/* Bernstein basis B_{i,d}(t), i = 0..d, by the recurrence B_{i,k} = (1-t) B_{i,k-1} +
 * t B_{i-1,k-1}. */
static void basis(int d, double t, double *b)
{
    int i, k;
    b[0] = 1;
    for (i = 1; i <= d; i++)
        b[i] = 0;
    for (k = 1; k <= d; k++)
        for (i = k; i >= 0; i--)
            b[i] = (1 - t) * b[i] + (i > 0 ? t * b[i - 1] : 0);
}

/* The basis and its derivative d/dt B_{i,d} = d (B_{i-1,d-1} - B_{i,d-1}). */
static void bernstein(int d, double t, double *b, double *db)
{
    double lower[8];
    int i;
    basis(d, t, b);
    basis(d - 1, t, lower);
    for (i = 0; i <= d; i++)
        db[i] = d * ((i > 0 ? lower[i - 1] : 0) - (i < d ? lower[i] : 0));
}

static void patch_eval(const ut_vec3d *cp, int du, int dv, double u, double v, ut_vec3d *p,
                       ut_vec3d *pu, ut_vec3d *pv)
{
    double bu[8], dbu[8], bv[8], dbv[8];
    int i, j;
    bernstein(du, u, bu, dbu);
    bernstein(dv, v, bv, dbv);
    *p = *pu = *pv = ut_v3d(0, 0, 0);
    for (i = 0; i <= du; i++)
        for (j = 0; j <= dv; j++) {
            ut_vec3d c = cp[i * (dv + 1) + j];
            *p = ut_v3d_add(*p, ut_v3d_scale(c, bu[i] * bv[j]));
            *pu = ut_v3d_add(*pu, ut_v3d_scale(c, dbu[i] * bv[j]));
            *pv = ut_v3d_add(*pv, ut_v3d_scale(c, bu[i] * dbv[j]));
        }
}

/* Normal at (u, v): dQ/du x dQ/dv from the evaluation at hand; where that vanishes (a
 * collapsed edge: the teapot's lid and bottom poles) step a little into the patch and take
 * the limit direction there.  Never NaN, never zero. */
static ut_vec3d patch_normal(const ut_vec3d *cp, int du, int dv, double u, double v,
                             ut_vec3d pu, ut_vec3d pv)
{
    ut_vec3d p, n = ut_v3d_cross(pu, pv);
    int k;
    for (k = 1; k <= 4 && !(ut_v3d_length(n) > 1e-12 * (ut_v3d_dot(pu, pu) + ut_v3d_dot(pv, pv)
                                                        + 1e-300)); k++) {
        double e = pow(10.0, -2.0 * k);
        double uu = u < 0.5 ? u + e : u - e, vv = v < 0.5 ? v + e : v - e;
        patch_eval(cp, du, dv, uu, vv, &p, &pu, &pv);
        n = ut_v3d_cross(pu, pv);
    }
    n = ut_v3d_normalize(n);
    if (ut_v3d_length(n) == 0)
        n = ut_v3d(0, 0, 1);
    return n;
}

/* Each patch is evaluated once on its (n+1) x (n+1) grid; every quad of the grid becomes two
 * triangles sharing the grid's vertices (so the mesh is watertight inside a patch, and across
 * patches wherever the boundary curves agree, as the teapot's do). */
ut_status ut__tess_patches(ut_context *ctx, const ut__patch_set *ps, int n, ut__tess *out)
{
    size_t k, g;
    ut_status st;
    ut_vec3d *gp = NULL, *gn = NULL;
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if (n < 1)
        n = 1;
    g = (size_t)(n + 1) * (size_t)(n + 1);
    gp = ut__calloc(ctx, g, sizeof *gp);
    gn = ut__calloc(ctx, g, sizeof *gn);
    if (!gp || !gn) {
        ut__free(ctx, gp);
        ut__free(ctx, gn);
        return ut__nomem(ctx, "patch tessellation");
    }
    for (k = 0; k < ps->n; k++) {
        const ut_vec3d *cp = ps->cp + ps->first[k];
        int du = ps->du[k], dv = ps->dv[k], i, j;
        if ((st = tess_reserve(out, 2 * (size_t)n * (size_t)n)) != UT_OK) {
            ut__free(ctx, gp);
            ut__free(ctx, gn);
            ut__tess_free(out);
            return st;
        }
        for (i = 0; i <= n; i++)
            for (j = 0; j <= n; j++) {
                double u = (double)i / n, v = (double)j / n;
                ut_vec3d pu, pv;
                size_t o = (size_t)i * (size_t)(n + 1) + (size_t)j;
                patch_eval(cp, du, dv, u, v, &gp[o], &pu, &pv);
                gn[o] = patch_normal(cp, du, dv, u, v, pu, pv);
            }
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                size_t a = (size_t)i * (size_t)(n + 1) + (size_t)j, b = a + (size_t)(n + 1);
                ut_vec3d tp[3], tn[3];
                /* corners (u0,v0)=a, (u1,v0)=b, (u1,v1)=b+1, (u0,v1)=a+1 */
                tp[0] = gp[a]; tp[1] = gp[b]; tp[2] = gp[b + 1];
                tn[0] = gn[a]; tn[1] = gn[b]; tn[2] = gn[b + 1];
                tess_tri(out, tp, tn);
                tp[0] = gp[a]; tp[1] = gp[b + 1]; tp[2] = gp[a + 1];
                tn[0] = gn[a]; tn[1] = gn[b + 1]; tn[2] = gn[a + 1];
                tess_tri(out, tp, tn);
            }
    }
    ut__free(ctx, gp);
    ut__free(ctx, gn);
    return UT_OK;
}

ut_status ut__tess_sphere(ut_context *ctx, ut_vec3d c, double r, int seg, ut__tess *out)
{
    int i, j, rings = seg / 2 > 2 ? seg / 2 : 2;
    ut_status st;
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if ((st = tess_reserve(out, 2 * (size_t)seg * (size_t)rings)) != UT_OK)
        return st;
    for (i = 0; i < rings; i++)
        for (j = 0; j < seg; j++) {
            ut_vec3d n[4], p[4], tp[3], tn[3];
            int k;
            for (k = 0; k < 4; k++) {
                int ii = i + (k >= 2), jj = j + (k == 1 || k == 2);
                double th = UT_PI * ii / rings, ph = 2 * UT_PI * jj / seg;
                n[k] = ut_v3d(sin(th) * cos(ph), cos(th), -sin(th) * sin(ph));
                p[k] = ut_v3d_add(c, ut_v3d_scale(n[k], r));
            }
            /* counter-clockwise seen from outside */
            if (i > 0) {
                tp[0] = p[0]; tp[1] = p[3]; tp[2] = p[2];
                tn[0] = n[0]; tn[1] = n[3]; tn[2] = n[2];
                tess_tri(out, tp, tn);
            }
            if (i < rings - 1) {
                tp[0] = p[0]; tp[1] = p[2]; tp[2] = p[1];
                tn[0] = n[0]; tn[1] = n[2]; tn[2] = n[1];
                tess_tri(out, tp, tn);
            }
        }
    return UT_OK;
}

ut_status ut__tess_cone(ut_context *ctx, ut_vec3d base, double rb, ut_vec3d apex, double ra,
                        int seg, ut__tess *out)
{
    ut_vec3d ax = ut_v3d_sub(apex, base), u, v, a;
    double len = ut_v3d_length(ax);
    int j;
    ut_status st;
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if (!(len > 0))
        return UT_OK;
    a = ut_v3d_scale(ax, 1 / len);
    u = fabs(a.x) < 0.9 ? ut_v3d(1, 0, 0) : ut_v3d(0, 1, 0);
    u = ut_v3d_normalize(ut_v3d_cross(a, u));
    v = ut_v3d_cross(a, u);
    if ((st = tess_reserve(out, 2 * (size_t)seg)) != UT_OK)
        return st;
    for (j = 0; j < seg; j++) {
        double p0 = 2 * UT_PI * j / seg, p1 = 2 * UT_PI * (j + 1) / seg;
        ut_vec3d d0 = ut_v3d_add(ut_v3d_scale(u, cos(p0)), ut_v3d_scale(v, sin(p0)));
        ut_vec3d d1 = ut_v3d_add(ut_v3d_scale(u, cos(p1)), ut_v3d_scale(v, sin(p1)));
        /* side normal tilts by the radius change along the axis */
        double slope = (rb - ra) / len;
        ut_vec3d n0 = ut_v3d_normalize(ut_v3d_add(d0, ut_v3d_scale(a, slope)));
        ut_vec3d n1 = ut_v3d_normalize(ut_v3d_add(d1, ut_v3d_scale(a, slope)));
        ut_vec3d b0 = ut_v3d_add(base, ut_v3d_scale(d0, rb)), b1 = ut_v3d_add(base, ut_v3d_scale(d1, rb));
        ut_vec3d t0 = ut_v3d_add(apex, ut_v3d_scale(d0, ra)), t1 = ut_v3d_add(apex, ut_v3d_scale(d1, ra));
        ut_vec3d tp[3], tn[3];
        if (rb > 0) {
            tp[0] = b0; tp[1] = b1; tp[2] = t1;
            tn[0] = n0; tn[1] = n1; tn[2] = n1;
            tess_tri(out, tp, tn);
        }
        if (ra > 0) {
            tp[0] = b0; tp[1] = t1; tp[2] = t0;
            tn[0] = n0; tn[1] = n1; tn[2] = n0;
            tess_tri(out, tp, tn);
        }
    }
    return UT_OK;
}
