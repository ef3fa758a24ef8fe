/* src/ray/prim.c: ray-primitive intersection in double precision: quadratic roots without
 * cancellation, spheres (the discriminant from the perpendicular distance, Haines et al.,
 * Ray Tracing Gems ch. 7, so rays from far away stay accurate), NFF cones with two radii
 * (open), general quadrics, watertight triangles (Woop, Benthin & Wald, JCGT 2013) with a
 * top-left rule on exact zeros, and the self-intersection offset (Wächter & Binder, Ray
 * Tracing Gems ch. 6).  No epsilon anywhere: a hit counts when tmin < t <= tmax. */
#include "ray.h"
#include <math.h>

void ut__ray_setup(ut__ray *r)
{
    double d[3] = { r->d.x, r->d.y, r->d.z };
    int k, t;
    r->kz = fabs(d[0]) >= fabs(d[1]) ? (fabs(d[0]) >= fabs(d[2]) ? 0 : 2)
                                     : (fabs(d[1]) >= fabs(d[2]) ? 1 : 2);
    r->kx = (r->kz + 1) % 3;
    r->ky = (r->kx + 1) % 3;
    if (d[r->kz] < 0) {          /* keep the winding: swap x and y */
        t = r->kx;
        r->kx = r->ky;
        r->ky = t;
    }
    r->sx = d[r->kx] / d[r->kz];
    r->sy = d[r->ky] / d[r->kz];
    r->sz = 1.0 / d[r->kz];
    for (k = 0; k < 3; k++)
        r->inv[k] = d[k] != 0 ? 1.0 / d[k] : (signbit(d[k]) ? -HUGE_VAL : HUGE_VAL);
}

int ut__quadratic(double a, double b, double c, double t[2])
{
    double disc, q, s, t0, t1;
    if (a == 0) {
        if (b == 0)
            return 0;
        t[0] = -c / b;
        return isfinite(t[0]) ? 1 : 0;
    }
    disc = b * b - 4 * a * c;
    if (!(disc >= 0))
        return 0;
    s = sqrt(disc);
    q = -0.5 * (b + (b < 0 ? -s : s));
    if (q == 0) {               /* b == 0 and disc == 0: c == 0, the double root 0 */
        t[0] = 0;
        return 1;
    }
    t0 = q / a;
    t1 = c / q;
    if (t0 > t1) {
        s = t0;
        t0 = t1;
        t1 = s;
    }
    t[0] = t0;
    t[1] = t1;
    return t0 == t1 ? 1 : 2;
}

static int keep_in(const ut__ray *r, double tmax, double *t, int n)
{
    int i, m = 0;
    for (i = 0; i < n; i++)
        if (t[i] > r->tmin && t[i] <= tmax)
            t[m++] = t[i];
    return m;
}

int ut__ray_quadric(const double q[10], const ut__ray *r, double t[2])
{
    ut_vec3d o = r->o, d = r->d;
    double a = q[0] * d.x * d.x + q[1] * d.y * d.y + q[2] * d.z * d.z + q[3] * d.x * d.y +
               q[4] * d.x * d.z + q[5] * d.y * d.z;
    double b = 2 * (q[0] * o.x * d.x + q[1] * o.y * d.y + q[2] * o.z * d.z) +
               q[3] * (o.x * d.y + o.y * d.x) + q[4] * (o.x * d.z + o.z * d.x) +
               q[5] * (o.y * d.z + o.z * d.y) + q[6] * d.x + q[7] * d.y + q[8] * d.z;
    double c = q[0] * o.x * o.x + q[1] * o.y * o.y + q[2] * o.z * o.z + q[3] * o.x * o.y +
               q[4] * o.x * o.z + q[5] * o.y * o.z + q[6] * o.x + q[7] * o.y + q[8] * o.z +
               q[9];
    return keep_in(r, r->tmax, t, ut__quadratic(a, b, c, t));
}

ut_vec3d ut__quadric_normal(const double q[10], ut_vec3d p)
{
    return ut_v3d(2 * q[0] * p.x + q[3] * p.y + q[4] * p.z + q[6],
                  2 * q[1] * p.y + q[3] * p.x + q[5] * p.z + q[7],
                  2 * q[2] * p.z + q[4] * p.x + q[5] * p.y + q[8]);
}

/* Sphere roots: a = d.d, b' = oc.d, l = oc - (b'/a) d (the perpendicular from the centre to
 * the line); disc/4 = a (r^2 - l.l) has no cancellation for rays from far away. */
static int sphere_roots(ut_vec3d o, ut_vec3d d, ut_vec3d c, double rad, double t[2])
{
    ut_vec3d oc = ut_v3d_sub(o, c), l;
    double a = ut_v3d_dot(d, d), b = ut_v3d_dot(oc, d), disc, q, cc, s;
    if (!(a > 0))
        return 0;
    l = ut_v3d_sub(oc, ut_v3d_scale(d, b / a));
    disc = a * (rad * rad - ut_v3d_dot(l, l));
    if (!(disc >= 0))
        return 0;
    if (disc == 0) {            /* tangent: one touching point, never two hits */
        t[0] = -b / a;
        return 1;
    }
    cc = ut_v3d_dot(oc, oc) - rad * rad;
    s = sqrt(disc);
    q = -(b + (b < 0 ? -s : s));
    if (q == 0) {
        t[0] = 0;
        return 1;
    }
    t[0] = q / a;
    t[1] = cc / q;
    if (t[0] > t[1]) {
        s = t[0];
        t[0] = t[1];
        t[1] = s;
    }
    return t[0] == t[1] ? 1 : 2;
}

/* The NFF cone between base p0 (radius r0) and apex p1 (radius r1), open: points whose
 * distance from the axis is r0 + k s at axial distance s in [0, h], k = (r1 - r0) / h. */
static int cone_roots(const ut__prim *p, ut_vec3d o, ut_vec3d d, double t[2], bool clip)
{
    ut_vec3d ax = ut_v3d_sub(p->p[1], p->p[0]), w, wp, dp;
    double h = ut_v3d_length(ax), k, wa, da, rw, ts[2];
    int n, i, m = 0;
    if (!(h > 0))
        return 0;
    ax = ut_v3d_scale(ax, 1 / h);
    k = (p->r1 - p->r0) / h;
    w = ut_v3d_sub(o, p->p[0]);
    wa = ut_v3d_dot(w, ax);
    da = ut_v3d_dot(d, ax);
    wp = ut_v3d_sub(w, ut_v3d_scale(ax, wa));
    dp = ut_v3d_sub(d, ut_v3d_scale(ax, da));
    rw = p->r0 + k * wa;
    n = ut__quadratic(ut_v3d_dot(dp, dp) - k * k * da * da,
                      2 * (ut_v3d_dot(wp, dp) - k * rw * da), ut_v3d_dot(wp, wp) - rw * rw, ts);
    for (i = 0; i < n; i++) {
        double s = wa + ts[i] * da;
        if (!clip || (s >= 0 && s <= h && p->r0 + k * s >= 0))
            t[m++] = ts[i];
    }
    return m;
}

static void to_object(const ut__rt *rt, const ut__prim *p, const ut__ray *r, ut_vec3d *o,
                      ut_vec3d *d)
{
    if (p->xf < 0) {
        *o = r->o;
        *d = r->d;
        return;
    }
    *o = ut_m4d_apply_point(&rt->xfs[p->xf].inv, r->o);
    *d = ut_m4d_apply_vector(&rt->xfs[p->xf].inv, r->d);
}

/* Woop et al.'s watertight test.  The edge functions of a shared edge are exact negations
 * in the two triangles (same products, operands swapped), so no ray slips between them;
 * an exact zero is inside only on a "top-left" edge of the projected triangle (oriented
 * positively), so a ray through an edge or a vertex of a closed mesh hits once. */
static bool edge_owns(double px, double py, double qx, double qy)
{
    double dx = qx - px, dy = qy - py;
    return dy > 0 || (dy == 0 && dx > 0);
}

/* Zeros: the edge B->C (U), C->A (V), A->B (W), reversed when the triangle is negative;
 * the ray is inside only where each zero lies on an edge the triangle owns. */
static UT__COLD bool zeros_owned(bool pos, double U, double V, double W, double ax,
                                 double ay, double bx, double by, double cx, double cy)
{
    if (U == 0 && !(pos ? edge_owns(bx, by, cx, cy) : edge_owns(cx, cy, bx, by)))
        return false;
    if (V == 0 && !(pos ? edge_owns(cx, cy, ax, ay) : edge_owns(ax, ay, cx, cy)))
        return false;
    if (W == 0 && !(pos ? edge_owns(ax, ay, bx, by) : edge_owns(bx, by, ax, ay)))
        return false;
    return true;
}

static UT__INLINE bool tri_test(const double *a, const double *bb, const double *c,
                                const ut__ray *r, double tmax, double *t_out, double b[3])
{
    const double *o = &r->o.x;
    double az = a[r->kz] - o[r->kz], bz = bb[r->kz] - o[r->kz], cz = c[r->kz] - o[r->kz];
    double ax = a[r->kx] - o[r->kx] - r->sx * az, ay = a[r->ky] - o[r->ky] - r->sy * az;
    double bx = bb[r->kx] - o[r->kx] - r->sx * bz, by = bb[r->ky] - o[r->ky] - r->sy * bz;
    double cx = c[r->kx] - o[r->kx] - r->sx * cz, cy = c[r->ky] - o[r->ky] - r->sy * cz;
    double U = cx * by - cy * bx, V = ax * cy - ay * cx, W = bx * ay - by * ax;
    double det, T;
    bool pos;
    if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
        return false;
    det = U + V + W;
    if (det == 0 || !isfinite(det))
        return false;
    pos = det > 0;
    if ((U == 0 || V == 0 || W == 0) && !zeros_owned(pos, U, V, W, ax, ay, bx, by, cx, cy))
        return false;
    T = r->sz * (U * az + V * bz + W * cz);
    /* t = T / det compared after the division: the comparison must be the same whichever
     * h->t it meets (T > tmax det can differ from T / det > tmax by rounding) */
    *t_out = T / det;
    if (!(*t_out > r->tmin && *t_out <= tmax))
        return false;
    b[0] = U / det;
    b[1] = V / det;
    b[2] = W / det;
    return true;
}

/* A quadric's roots in (tmin, tmax] whose points lie inside its object-space box (p[0] lo,
 * p[1] hi): the surface is the part of f = 0 in the box, as the rasterizer's tessellation.
 * The box test has a relative slack of 2^-40 so that a hit on a face of the box survives. */
static int quadric_roots(const ut__quad *qd, const ut__prim *p, const ut__ray *r, ut_vec3d o,
                         ut_vec3d d, double tmax, double t[2])
{
    ut__ray lr = *r;
    double tt[2];
    int n, i, m = 0;
    lr.o = o;
    lr.d = d;
    lr.tmax = tmax;
    n = ut__ray_quadric(qd->q, &lr, tt);
    for (i = 0; i < n; i++) {
        ut_vec3d x = ut_v3d_add(o, ut_v3d_scale(d, tt[i]));
        double sl = 0x1p-40 * (fabs(p->p[0].x) + fabs(p->p[1].x) + fabs(p->p[0].y) +
                               fabs(p->p[1].y) + fabs(p->p[0].z) + fabs(p->p[1].z));
        if (x.x >= p->p[0].x - sl && x.x <= p->p[1].x + sl && x.y >= p->p[0].y - sl &&
            x.y <= p->p[1].y + sl && x.z >= p->p[0].z - sl && x.z <= p->p[1].z + sl)
            t[m++] = tt[i];
    }
    return m;
}

/* The roots of a sphere, cone or quadric (triangles go to tri_test). */
static int prim_roots(const ut__tctx *tc, const ut__prim *p, const ut__ray *r, double tmax,
                      double t[2])
{
    ut_vec3d o, d;
    tc->cnt->tests[p->kind]++;
    to_object(tc->rt, p, r, &o, &d);
    if (p->kind == UT__PRIM_SPHERE)
        return keep_in(r, tmax, t, sphere_roots(o, d, p->p[0], p->r0, t));
    if (p->kind == UT__PRIM_QUADRIC)
        return quadric_roots(&tc->rt->quads[p->quad], p, r, o, d, tmax, t);
    return keep_in(r, tmax, t, cone_roots(p, o, d, t, true));
}

bool ut__prim_hit(const ut__tctx *tc, uint32_t i, const ut__ray *r, ut__hit *h)
{
    const ut__prim *p = &tc->rt->prims[i];
    double t[2], b[3] = { 0, 0, 0 };
    int n;
    if (p->kind == UT__PRIM_TRI) {     /* the common case without prim_roots' dispatch */
        tc->cnt->tests[UT__PRIM_TRI]++;
        n = tri_test(&p->p[0].x, &p->p[1].x, &p->p[2].x, r, h->t, t, b) ? 1 : 0;
    } else {
        n = prim_roots(tc, p, r, h->t, t);
    }
    if (n == 0 || !(t[0] < h->t || (t[0] == h->t && i < h->prim)))
        return false;
    h->t = t[0];
    h->prim = i;
    h->b[0] = b[0];
    h->b[1] = b[1];
    h->b[2] = b[2];
    return true;
}

bool ut__prim_any(const ut__tctx *tc, uint32_t i, const ut__ray *r)
{
    const ut__prim *p = &tc->rt->prims[i];
    double t[2], b[3];
    int n, k;
    if (p->kind == UT__PRIM_TRI) {
        tc->cnt->tests[UT__PRIM_TRI]++;
        return tri_test(&p->p[0].x, &p->p[1].x, &p->p[2].x, r, r->tmax, t, b) &&
               t[0] < r->tmax;
    }
    n = prim_roots(tc, p, r, r->tmax, t);
    for (k = 0; k < n; k++)
        if (t[k] < r->tmax)
            return true;
    return false;
}

/* One leaf slot (corners v, for a triangle) for ut__leaf_hit / _any, and their float
 * twins (the corners widened to double first: the same numbers). */
static UT__INLINE bool slot_hit(const ut__tctx *tc, const double *v, uint32_t prim,
                                uint32_t kind, const ut__ray *r, ut__hit *h, size_t *tris)
{
    double t, b[3];
    if (kind != UT__PRIM_TRI)
        return ut__prim_hit(tc, prim, r, h);
    (*tris)++;
    if (!tri_test(v, v + 3, v + 6, r, h->t, &t, b) ||
        !(t < h->t || (t == h->t && prim < h->prim)))
        return false;
    h->t = t;
    h->prim = prim;
    h->b[0] = b[0];
    h->b[1] = b[1];
    h->b[2] = b[2];
    return true;
}

static UT__INLINE bool slot_any(const ut__tctx *tc, const double *v, uint32_t prim,
                                uint32_t kind, const ut__ray *r, size_t *tris)
{
    double t, b[3];
    if (kind != UT__PRIM_TRI)
        return ut__prim_any(tc, prim, r);
    (*tris)++;
    return tri_test(v, v + 3, v + 6, r, r->tmax, &t, b) && t < r->tmax;
}

static UT__INLINE void widen(const float *f, double *v)
{
    int k;
    for (k = 0; k < 9; k++)
        v[k] = f[k];
}

bool ut__leaf_hit(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r,
                  ut__hit *h)
{
    uint32_t j;
    size_t tris = 0;
    bool hit = false;
    for (j = 0; j < n; j++)
        hit |= slot_hit(tc, lp[j].v, lp[j].prim, lp[j].kind, r, h, &tris);
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return hit;
}

bool ut__leaf_any(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r)
{
    uint32_t j;
    size_t tris = 0;
    bool any = false;
    for (j = 0; j < n && !any; j++)
        any = slot_any(tc, lp[j].v, lp[j].prim, lp[j].kind, r, &tris);
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return any;
}

bool ut__leaf_hit_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r, ut__hit *h)
{
    uint32_t j;
    size_t tris = 0;
    bool hit = false;
    for (j = 0; j < n; j++) {
        double v[9];
        widen(lp[j].v, v);
        hit |= slot_hit(tc, v, lp[j].pk & ((1u << UT__PK_SHIFT) - 1),
                        lp[j].pk >> UT__PK_SHIFT, r, h, &tris);
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return hit;
}

bool ut__leaf_any_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r)
{
    uint32_t j;
    size_t tris = 0;
    bool any = false;
    for (j = 0; j < n && !any; j++) {
        double v[9];
        widen(lp[j].v, v);
        any = slot_any(tc, v, lp[j].pk & ((1u << UT__PK_SHIFT) - 1), lp[j].pk >> UT__PK_SHIFT,
                       r, &tris);
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return any;
}

void ut__prim_surface(const ut__rt *rt, const ut__ray *r, const ut__hit *h, ut_vec3d *pt,
                      ut_vec3d *ng, ut_vec3d *ns)
{
    const ut__prim *p = &rt->prims[h->prim];
    ut_vec3d o, d, q, n;
    if (p->kind == UT__PRIM_TRI) {
        *pt = ut_v3d_add(ut_v3d_add(ut_v3d_scale(p->p[0], h->b[0]),
                                    ut_v3d_scale(p->p[1], h->b[1])),
                         ut_v3d_scale(p->p[2], h->b[2]));
        *ng = ut_v3d_normalize(ut_v3d_cross(ut_v3d_sub(p->p[1], p->p[0]),
                                            ut_v3d_sub(p->p[2], p->p[0])));
        if (p->flip_front)
            *ng = ut_v3d_scale(*ng, -1);
        *ns = *ng;
        if (p->has_n) {
            ut_vec3d m = ut_v3d_add(ut_v3d_add(ut_v3d_scale(ut_v3d_from_f(p->n[0]), h->b[0]),
                                               ut_v3d_scale(ut_v3d_from_f(p->n[1]), h->b[1])),
                                    ut_v3d_scale(ut_v3d_from_f(p->n[2]), h->b[2]));
            m = ut_v3d_normalize(m);
            if (m.x != 0 || m.y != 0 || m.z != 0)
                *ns = m;
        }
        return;
    }
    to_object(rt, p, r, &o, &d);
    q = ut_v3d_add(o, ut_v3d_scale(d, h->t));
    if (p->kind == UT__PRIM_QUADRIC) {      /* the gradient, towards f > 0 */
        n = ut_v3d_normalize(ut__quadric_normal(rt->quads[p->quad].q, q));
        if (n.x == 0 && n.y == 0 && n.z == 0)  /* a singular point (a cone's apex) */
            n = ut_v3d_normalize(ut_v3d_scale(d, -1));
    } else if (p->kind == UT__PRIM_SPHERE) {       /* reproject: error ~ ulp(|centre| + r) */
        n = ut_v3d_normalize(ut_v3d_sub(q, p->p[0]));
        if (n.x == 0 && n.y == 0 && n.z == 0)
            n = ut_v3d(0, 0, 1);
        q = ut_v3d_add(p->p[0], ut_v3d_scale(n, p->r0));
    } else {                                 /* refine: re-solve from the first estimate */
        double t[2];
        int k = cone_roots(p, q, d, t, false);
        ut_vec3d ax = ut_v3d_normalize(ut_v3d_sub(p->p[1], p->p[0])), w;
        double hgt = ut_v3d_length(ut_v3d_sub(p->p[1], p->p[0])), s, rad;
        if (k > 0) {
            double best = k > 1 && fabs(t[1]) < fabs(t[0]) ? t[1] : t[0];
            q = ut_v3d_add(q, ut_v3d_scale(d, best));
        }
        w = ut_v3d_sub(q, p->p[0]);
        s = ut_v3d_dot(w, ax);
        rad = p->r0 + (p->r1 - p->r0) / hgt * s;
        n = ut_v3d_sub(ut_v3d_sub(w, ut_v3d_scale(ax, s)),
                       ut_v3d_scale(ax, rad * (p->r1 - p->r0) / hgt));
        n = ut_v3d_normalize(n);
        if (n.x == 0 && n.y == 0 && n.z == 0)
            n = ax;
    }
    if (p->xf >= 0) {
        ut_mat4d nt = ut_m4d_transpose(&rt->xfs[p->xf].inv);
        q = ut_m4d_apply_point(&rt->xfs[p->xf].fwd, q);
        n = ut_v3d_normalize(ut_m4d_apply_vector(&nt, n));
    }
    *pt = q;
    *ng = *ns = n;
}

ut_vec3d ut__offset(ut_vec3d p, ut_vec3d n, double scale)
{
    double m = fmax(fabs(p.x), fmax(fabs(p.y), fabs(p.z)));
    double s = fmax(m, scale) * 0x1p-40;
    if (!(s > 0))
        s = 0x1p-1000;
    return ut_v3d_add(p, ut_v3d_scale(n, s));
}

bool ut__refract(ut_vec3d d, ut_vec3d n, double eta, ut_vec3d *t)
{
    double ci = -ut_v3d_dot(d, n), k = 1 - eta * eta * (1 - ci * ci);
    if (k < 0)
        return false;
    *t = ut_v3d_normalize(ut_v3d_add(ut_v3d_scale(d, eta), ut_v3d_scale(n, eta * ci - sqrt(k))));
    return true;
}
