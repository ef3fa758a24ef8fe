/* src/geom/tess.c: uniform tessellation of Bezier patches, spheres and NFF cones into
 * triangle soups for the rasterizer.  Patches go through patch.c (uniform or adaptive,
 * crack-free); spheres and cones are plain latitude/longitude grids. */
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
        t->pos[k + i] = ut_v3f_from_d(ut_v3d_sub(p[i], t->origin));
        t->nrm[k + i] = ut_v3f_from_d(n[i]);
    }
    t->n_tris++;
}

/* Uniform n x n per patch through the crack-free tessellator of patch.c (its side rule
 * makes shared boundaries share their vertices; normals are limit normals at poles). */
ut_status ut__tess_patches(ut_context *ctx, const ut__patch_set *ps, int n, ut__tess *out)
{
    ut__pmesh m;
    ut_status st = ut__pmesh_build(ctx, ps, n < 1 ? 1 : n, 0, false, &m);
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if (st != UT_OK)
        return st;
    st = ut__pmesh_soup(&m, out);
    ut__pmesh_free(&m);
    return st;
}

ut_status ut__tess_sphere(ut_context *ctx, ut_vec3d c, double r, int seg, ut__tess *out)
{
    int i, j, rings = seg / 2 > 2 ? seg / 2 : 2;
    ut_status st;
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    out->origin = ut__far_origin(c, 2 * r);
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
    out->origin = ut__far_origin(base, len + 2 * fmax(rb, ra));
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
        ut_vec3d b0 = ut_v3d_add(base, ut_v3d_scale(d0, rb));
        ut_vec3d b1 = ut_v3d_add(base, ut_v3d_scale(d1, rb));
        ut_vec3d t0 = ut_v3d_add(apex, ut_v3d_scale(d0, ra));
        ut_vec3d t1 = ut_v3d_add(apex, ut_v3d_scale(d1, ra));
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

ut_status ut__tess_object(ut_context *ctx, const ut__object *o, int segments, ut__tess *out)
{
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    switch (o->kind) {
    case UT__OBJ_SPHERE:
        return ut__tess_sphere(ctx, o->centre, o->radius, segments, out);
    case UT__OBJ_CONE:
        return ut__tess_cone(ctx, o->base, o->base_radius, o->apex, o->apex_radius, segments,
                             out);
    case UT__OBJ_QUADRIC: {          /* its load-time tessellation, as a soup */
        const ut_mesh *m = o->mesh;
        size_t i;
        if (!m->n_tris)
            return UT_OK;
        out->pos = ut__calloc(ctx, 3 * m->n_tris, sizeof *out->pos);
        out->nrm = ut__calloc(ctx, 3 * m->n_tris, sizeof *out->nrm);
        if (!out->pos || !out->nrm) {
            ut__tess_free(out);
            return ut__nomem(ctx, "quadric triangles");
        }
        for (i = 0; i < 3 * m->n_tris; i++) {
            uint32_t ni = m->nrm_idx ? m->nrm_idx[i] : UT_NO_INDEX;
            out->pos[i] = m->positions[m->pos_idx[i]];
            if (ni != UT_NO_INDEX)
                out->nrm[i] = m->normals[ni];
        }
        out->n_tris = m->n_tris;
        out->cap = 3 * m->n_tris;
        return UT_OK;
    }
    default:
        return UT_OK;
    }
}
