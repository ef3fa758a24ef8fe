/* src/geom/hidden_isect.c: the intersection lines of Appel's hidden lines: each pair of
 * faces whose boxes meet, tested once (Moller's interval overlap of each face's cut by the
 * other's plane) in double; coplanar and touching faces give none (docs/rendering.md
 * "Hidden lines (Appel)"). */
#include "hidden_impl.h"
#include <math.h>
#include <string.h>

static void cross3(const double *a, const double *b, const double *c, double n[3])
{
    double u[3], v[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The piece of triangle p on the plane where d (signed distances of its corners) is 0;
 * false unless it is a segment. */
static bool plane_cut(const double *const p[3], const double d[3], double out[2][3])
{
    int k, i, n = 0;
    for (k = 0; k < 3 && n < 3; k++) {
        int j = (k + 1) % 3;
        if (d[k] == 0) {
            memcpy(out[n < 2 ? n : 1], p[k], 3 * sizeof(double));
            n++;
        }
        if (n < 3 && ((d[k] < 0 && d[j] > 0) || (d[k] > 0 && d[j] < 0))) {
            double t = d[k] / (d[k] - d[j]);
            for (i = 0; i < 3; i++)
                out[n < 2 ? n : 1][i] = p[k][i] + t * (p[j][i] - p[k][i]);
            n++;
        }
    }
    return n == 2;
}

/* The segment where faces f and g cross (none when they only touch, share a corner or are
 * coplanar: every corner of one within eps_z in depth of the other's plane): the overlap,
 * along the line of the two planes, of each face's cut by the other's plane (Moller's
 * interval test). */
static bool face_cross(const hl *h, const hl_face *f, const hl_face *g, double seg[2][3])
{
    const double *pf[3], *pg[3];
    double nf[3], ng[3], dir[3], df[3], dg[3], cf[2][3], cg[2][3], sf[2], sg[2];
    int k, j;
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            if (f->v[k] == g->v[j])
                return false;
    for (k = 0; k < 3; k++) {
        pf[k] = vtx(h, f->v[k]);
        pg[k] = vtx(h, g->v[k]);
    }
    cross3(pf[0], pf[1], pf[2], nf);
    cross3(pg[0], pg[1], pg[2], ng);
    for (k = 0; k < 3; k++) {
        double t0[3], t1[3];
        for (j = 0; j < 3; j++) {
            t0[j] = pg[k][j] - pf[0][j];
            t1[j] = pf[k][j] - pg[0][j];
        }
        dg[k] = dot3(nf, t0);
        df[k] = dot3(ng, t1);
    }
    {   /* depth off the other's plane = d / (its normal's z, the face's doubled area): a
         * corner within eps_z is on the plane, and a face with no corners on both sides of
         * the other's plane touches it at most (coplanar, or along a side or a corner) */
        double ef = h->eps_z * fabs(nf[2]), eg = h->eps_z * fabs(ng[2]);
        int sides_f = 0, sides_g = 0;
        for (k = 0; k < 3; k++) {
            if (fabs(dg[k]) <= ef)
                dg[k] = 0;
            if (fabs(df[k]) <= eg)
                df[k] = 0;
            sides_g |= dg[k] < 0 ? 1 : dg[k] > 0 ? 2 : 0;
            sides_f |= df[k] < 0 ? 1 : df[k] > 0 ? 2 : 0;
        }
        if (sides_f != 3 || sides_g != 3)
            return false;
    }
    if (!plane_cut(pg, dg, cg) || !plane_cut(pf, df, cf))
        return false;
    dir[0] = nf[1] * ng[2] - nf[2] * ng[1];
    dir[1] = nf[2] * ng[0] - nf[0] * ng[2];
    dir[2] = nf[0] * ng[1] - nf[1] * ng[0];
    for (k = 0; k < 2; k++) {
        sf[k] = dot3(dir, cf[k]);
        sg[k] = dot3(dir, cg[k]);
    }
    {
        int fl = sf[0] > sf[1], gl = sg[0] > sg[1];
        const double *lo = sf[fl] > sg[gl] ? cf[fl] : cg[gl];
        const double *hi = sf[!fl] < sg[!gl] ? cf[!fl] : cg[!gl];
        double slo = fmax(sf[fl], sg[gl]), shi = fmin(sf[!fl], sg[!gl]);
        if (!(shi > slo))
            return false;
        memcpy(seg[0], lo, sizeof seg[0]);
        memcpy(seg[1], hi, sizeof seg[1]);
    }
    return true;
}

/* Every crossing of two faces as an extra line, each pair once: in the first grid cell
 * both faces' boxes share. */
ut_status ut__hl_intersections(hl *h)
{
    ut__hl_out *o = h->out;
    int x, y;
    for (y = 0; y < h->gf.n; y++)
        for (x = 0; x < h->gf.n; x++) {
            uint32_t c = (uint32_t)(y * h->gf.n + x), i, j;
            for (i = h->gf.start[c]; i < h->gf.start[c + 1]; i++)
                for (j = i + 1; j < h->gf.start[c + 1]; j++) {
                    uint32_t a = h->gf.ids[i], b = h->gf.ids[j];
                    const hl_face *f = &h->f[a], *g = &h->f[b];
                    double seg[2][3];
                    if (x != (f->box[0] > g->box[0] ? f->box[0] : g->box[0]) ||
                        y != (f->box[1] > g->box[1] ? f->box[1] : g->box[1]) ||
                        !boxes_meet(f->lo, f->hi, g->lo, g->hi) || g->lo[2] > f->hi[2] ||
                        !face_cross(h, f, g, seg))
                        continue;
                    if (ut__grow(h->ctx, (void **)&o->isect, &o->cap_isect, o->n_isect + 1,
                                 sizeof *o->isect) != UT_OK)
                        return ut__nomem(h->ctx, "the intersection lines");
                    memcpy(o->isect[o->n_isect].p, seg, sizeof seg);
                    o->isect[o->n_isect].face[0] = a;
                    o->isect[o->n_isect++].face[1] = b;
                }
        }
    return UT_OK;
}
