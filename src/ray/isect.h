/* src/ray/isect.h: the ray tracer's leaf arithmetic in double precision, shared with the ray
 * kernel (src/core/clc.h): the ray and its watertight-test constants, quadratic roots
 * without cancellation, spheres (the discriminant from the perpendicular distance, Haines
 * et al., Ray Tracing Gems ch. 7, so rays from far away stay accurate), NFF cones with two
 * radii (open), general quadrics clipped to a box, watertight triangles (Woop, Benthin &
 * Wald, JCGT 2013) with a top-left rule on exact zeros, hit points and normals, the
 * self-intersection offset (Waechter & Binder, Ray Tracing Gems ch. 6), refraction, the slab
 * test of a BVH box and the order in which a 4-wide node's children are visited.  No
 * epsilon anywhere: a hit counts when tmin < t <= tmax.  Never installed. */
#ifndef UT_SRC_RAY_ISECT_H
#define UT_SRC_RAY_ISECT_H
#include "../core/clc.h"
#include "../core/tent.h"
#ifdef UT_HAVE_F64
#ifndef UT__CL
#include <float.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif
#endif

/* The primitive kinds (the C tracer's ut__prim.kind, the kernel's PI_KIND). */
typedef enum ut__prim_kind { UT__PRIM_TRI = 0, UT__PRIM_SPHERE, UT__PRIM_CONE,
                             UT__PRIM_QUADRIC } ut__prim_kind;
#define UT__PRIM_KINDS 4

/* Bounds both tracers keep: the recursion depth (ut_render_opts.depth <= 64), the binary
 * BVH's depth (SAH splits above UT__BVH_DEPTH_SAH, median splits below, at most 64 more
 * levels), the 4-wide walk's stack (three children wait per quad), the explicit ray stack
 * of the kernel (one pending sibling per level) and the weight below which a secondary ray
 * is not traced (except under --spd).  An unused child slot of a 4-wide node has count
 * UT__QUAD_EMPTY. */
#define UT__TRACE_DEPTH_MAX 64
#define UT__BVH_DEPTH_SAH 48
#define UT__BVH_DEPTH_MAX (UT__BVH_DEPTH_SAH + 64)
#define UT__BVH_STACK (3 * UT__BVH_DEPTH_MAX + 4)
#define UT__RAY_STACK (UT__TRACE_DEPTH_MAX + 2)
#define UT__RAY_CUTOFF (1.0 / 256)
#define UT__QUAD_EMPTY 0xffffffffu

/* A ray o + t d, t in (tmin, tmax]; d need not be unit.  ut__ray_setup fills the rest. */
typedef struct ut__ray {
    ut__d3 o, d;
    double tmin, tmax;
    int    kx, ky, kz;          /* watertight triangle test: axes, kz = max |d| */
    double sx, sy, sz;          /* shear constants */
    double inv[3];              /* 1/d per axis (+-HUGE_VAL for 0) */
    int    nk[3], fk[3];        /* per axis the box plane (lo k or hi 3 + k) met first, last */
} ut__ray;

UT_INL_HOT void ut__ray_setup(ut__ray *r)
{
    double d[3];
    int k, t;
    d[0] = r->d.x;
    d[1] = r->d.y;
    d[2] = r->d.z;
    r->kz = fabs(d[0]) >= fabs(d[1]) ? (fabs(d[0]) >= fabs(d[2]) ? 0 : 2)
                                     : (fabs(d[1]) >= fabs(d[2]) ? 1 : 2);
    r->kx = (r->kz + 1) % 3;
    r->ky = (r->kx + 1) % 3;
    if (d[r->kz] < 0) {          /* keep the winding: swap x and y */
        t = r->kx;
        r->kx = r->ky;
        r->ky = t;
    }
#if !defined(UT__CL) && defined(__SSE2__) && !defined(UT_NO_SIMD)
    {   /* the same quotients, two to an instruction (1 / +-0 is +-inf: HUGE_VAL) */
        double q[2];
        __m128d one = _mm_set1_pd(1.0);
        _mm_storeu_pd(q, _mm_div_pd(_mm_set_pd(d[r->ky], d[r->kx]), _mm_set1_pd(d[r->kz])));
        r->sx = q[0];
        r->sy = q[1];
        _mm_storeu_pd(q, _mm_div_pd(one, _mm_set_pd(d[1], d[0])));
        r->inv[0] = q[0];
        r->inv[1] = q[1];
        r->inv[2] = 1.0 / d[2];
    }
#elif defined(UT__CL)
    {   /* the same, two to a double2 division */
        double2 s = (double2)(d[r->kx], d[r->ky]) / (double2)(d[r->kz], d[r->kz]);
        double2 i01 = (double2)(1.0, 1.0) / (double2)(d[0], d[1]);
        r->sx = s.x;
        r->sy = s.y;
        r->inv[0] = i01.x;
        r->inv[1] = i01.y;
        r->inv[2] = 1.0 / d[2];
    }
#else
    r->sx = d[r->kx] / d[r->kz];
    r->sy = d[r->ky] / d[r->kz];
    for (k = 0; k < 3; k++)
        r->inv[k] = d[k] != 0 ? 1.0 / d[k] : (signbit(d[k]) ? -HUGE_VAL : HUGE_VAL);
#endif
    r->sz = r->inv[r->kz];       /* 1 / d[kz], the same quotient */
    for (k = 0; k < 3; k++) {
        bool neg = signbit(r->inv[k]) != 0;
        r->nk[k] = neg ? 3 + k : k;
        r->fk[k] = neg ? k : 3 + k;
    }
}

/* The closest hit so far: its distance, primitive and a triangle's barycentrics of its
 * corners p[0], p[1], p[2]. */
typedef struct ut__hit {
    double t;
    ut_u32 prim;                /* 0xffffffff: none */
    double b[3];
} ut__hit;

/* The closest-hit rule of every accelerator and of the kernel: a root t of primitive prim
 * replaces h when it is nearer, or as near with a smaller primitive index, so that ties
 * resolve the same whatever order primitives are met in.  Returns whether h changed. */
UT_INL bool ut__hit_update(ut__hit *h, double t, ut_u32 prim, const double b[3])
{
    if (!(t < h->t || (t == h->t && prim < h->prim)))
        return false;
    h->t = t;
    h->prim = prim;
    h->b[0] = b[0];
    h->b[1] = b[1];
    h->b[2] = b[2];
    return true;
}

/* Real roots of a t^2 + b t + c = 0, ascending, by q = -(b + sign(b) sqrt(disc)) / 2,
 * t = q/a and c/q (no cancellation); a == 0: the linear root -c/b.  Returns the count (0, 1
 * or 2); a double root counts once. */
UT_INL int ut__quadratic(double a, double b, double c, double t[2])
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

/* The roots t[0 .. n) inside (tmin, tmax], kept in order; returns their count. */
UT_INL int ut__keep_in(double tmin, double tmax, double *t, int n)
{
    int i, m = 0;
    for (i = 0; i < n; i++)
        if (t[i] > tmin && t[i] <= tmax)
            t[m++] = t[i];
    return m;
}

/* Roots t in (tmin, tmax] of the quadric A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x +
 * H y + I z + J = 0 (q[0..9] = A..J) along o + t d, ascending; returns the count.  The
 * degenerate linear case (the quadratic term vanishing along d: planes, a ray parallel to a
 * cone's side) gives one root. */
UT_INL int ut__quadric_roots(UT_G const double *q, ut__d3 o, ut__d3 d, double tmin,
                             double tmax, double t[2])
{
    double a = q[0] * d.x * d.x + q[1] * d.y * d.y + q[2] * d.z * d.z + q[3] * d.x * d.y +
               q[4] * d.x * d.z + q[5] * d.y * d.z;
    double b = 2 * (q[0] * o.x * d.x + q[1] * o.y * d.y + q[2] * o.z * d.z) +
               q[3] * (o.x * d.y + o.y * d.x) + q[4] * (o.x * d.z + o.z * d.x) +
               q[5] * (o.y * d.z + o.z * d.y) + q[6] * d.x + q[7] * d.y + q[8] * d.z;
    double c = q[0] * o.x * o.x + q[1] * o.y * o.y + q[2] * o.z * o.z + q[3] * o.x * o.y +
               q[4] * o.x * o.z + q[5] * o.y * o.z + q[6] * o.x + q[7] * o.y + q[8] * o.z +
               q[9];
    return ut__keep_in(tmin, tmax, t, ut__quadratic(a, b, c, t));
}

/* The quadric's gradient (unnormalised outward normal) at p. */
UT_INL ut__d3 ut__quadric_normal(UT_G const double *q, ut__d3 p)
{
    return ut__v3(2 * q[0] * p.x + q[3] * p.y + q[4] * p.z + q[6],
                  2 * q[1] * p.y + q[3] * p.x + q[5] * p.z + q[7],
                  2 * q[2] * p.z + q[4] * p.x + q[5] * p.y + q[8]);
}

/* A quadric's roots in (tmin, tmax] whose points lie inside its object-space box lo..hi:
 * the surface is the part of f = 0 in the box, as the rasterizer's tessellation.  The box
 * test has a relative slack of 2^-40 so that a hit on a face of the box survives. */
UT_INL int ut__quadric_box_roots(UT_G const double *q, ut__d3 lo, ut__d3 hi, ut__d3 o,
                                 ut__d3 d, double tmin, double tmax, double t[2])
{
    double tt[2];
    int n = ut__quadric_roots(q, o, d, tmin, tmax, tt), i, m = 0;
    for (i = 0; i < n; i++) {
        ut__d3 x = ut__v3_add(o, ut__v3_scale(d, tt[i]));
        double sl = 0x1p-40 * (fabs(lo.x) + fabs(hi.x) + fabs(lo.y) + fabs(hi.y) + fabs(lo.z) +
                               fabs(hi.z));
        if (x.x >= lo.x - sl && x.x <= hi.x + sl && x.y >= lo.y - sl && x.y <= hi.y + sl &&
            x.z >= lo.z - sl && x.z <= hi.z + sl)
            t[m++] = tt[i];
    }
    return m;
}

/* Sphere roots: a = d.d, b' = oc.d, l = oc - (b'/a) d (the perpendicular from the centre to
 * the line); disc/4 = a (r^2 - l.l) has no cancellation for rays from far away. */
UT_INL int ut__sphere_roots(ut__d3 o, ut__d3 d, ut__d3 c, double rad, double t[2])
{
    ut__d3 oc = ut__v3_sub(o, c), l;
    double a = ut__v3_dot(d, d), b = ut__v3_dot(oc, d), disc, q, cc, s;
    if (!(a > 0))
        return 0;
    l = ut__v3_sub(oc, ut__v3_scale(d, b / a));
    disc = a * (rad * rad - ut__v3_dot(l, l));
    if (!(disc >= 0))
        return 0;
    if (disc == 0) {            /* tangent: one touching point, never two hits */
        t[0] = -b / a;
        return 1;
    }
    cc = ut__v3_dot(oc, oc) - rad * rad;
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

/* The constants of the cone below that depend on it alone: (h, 1 / h, k), h = |p1 - p0|,
 * k = (r1 - r0) / h (the C tracer keeps them with the cone; ut__cone_roots makes them). */
UT_INL ut__d3 ut__cone_consts(ut__d3 p0, ut__d3 p1, double r0, double r1)
{
    double h = ut__v3_length(ut__v3_sub(p1, p0));
    return ut__v3(h, 1 / h, (r1 - r0) / h);
}

/* The NFF cone between base p0 (radius r0) and apex p1 (radius r1), open: points whose
 * distance from the axis is r0 + k s at axial distance s in [0, h], k = (r1 - r0) / h,
 * with c its ut__cone_consts; clip false: the whole infinite cone (for refining a hit). */
UT_INL int ut__cone_roots_c(ut__d3 p0, ut__d3 p1, double r0, ut__d3 c, ut__d3 o, ut__d3 d,
                            double t[2], bool clip)
{
    ut__d3 ax, w, wp, dp;
    double h = c.x, k = c.z, wa, da, rw, ts[2];
    int n, i, m = 0;
    if (!(h > 0))
        return 0;
    ax = ut__v3_scale(ut__v3_sub(p1, p0), c.y);
    w = ut__v3_sub(o, p0);
    wa = ut__v3_dot(w, ax);
    da = ut__v3_dot(d, ax);
    wp = ut__v3_sub(w, ut__v3_scale(ax, wa));
    dp = ut__v3_sub(d, ut__v3_scale(ax, da));
    rw = r0 + k * wa;
    n = ut__quadratic(ut__v3_dot(dp, dp) - k * k * da * da,
                      2 * (ut__v3_dot(wp, dp) - k * rw * da), ut__v3_dot(wp, wp) - rw * rw, ts);
    for (i = 0; i < n; i++) {
        double s = wa + ts[i] * da;
        if (!clip || (s >= 0 && s <= h && r0 + k * s >= 0))
            t[m++] = ts[i];
    }
    return m;
}

UT_INL int ut__cone_roots(ut__d3 p0, ut__d3 p1, double r0, double r1, ut__d3 o, ut__d3 d,
                          double t[2], bool clip)
{
    return ut__cone_roots_c(p0, p1, r0, ut__cone_consts(p0, p1, r0, r1), o, d, t, clip);
}

/* Woop et al.'s watertight test.  The edge functions of a shared edge are exact negations
 * in the two triangles (same products, operands swapped), so no ray slips between them;
 * an exact zero is inside only on a "top-left" edge of the projected triangle (oriented
 * positively), so a ray through an edge or a vertex of a closed mesh hits once. */
UT_INL bool ut__edge_owns(double px, double py, double qx, double qy)
{
    double dx = qx - px, dy = qy - py;
    return dy > 0 || (dy == 0 && dx > 0);
}

/* Zeros: the edge B->C (U), C->A (V), A->B (W), reversed when the triangle is negative;
 * the ray is inside only where each zero lies on an edge the triangle owns. */
UT_INL_COLD bool ut__zeros_owned(bool pos, double U, double V, double W, double ax, double ay,
                            double bx, double by, double cx, double cy)
{
    if (U == 0 && !(pos ? ut__edge_owns(bx, by, cx, cy) : ut__edge_owns(cx, cy, bx, by)))
        return false;
    if (V == 0 && !(pos ? ut__edge_owns(cx, cy, ax, ay) : ut__edge_owns(ax, ay, cx, cy)))
        return false;
    if (W == 0 && !(pos ? ut__edge_owns(ax, ay, bx, by) : ut__edge_owns(bx, by, ax, ay)))
        return false;
    return true;
}

/* The triangle a, b, c (three doubles each) against r up to tmax: true with *t_out and the
 * barycentrics of a, b, c when hit. */
UT_INL_HOT bool ut__tri_test(UT_G const double *a, UT_G const double *bb, UT_G const double *c,
                         const ut__ray *r, double tmax, double *t_out, double b[3])
{
    double ox = ut__v3_comp(r->o, r->kx), oy = ut__v3_comp(r->o, r->ky);
    double oz = ut__v3_comp(r->o, r->kz);
    double az = a[r->kz] - oz, bz = bb[r->kz] - oz, cz = c[r->kz] - oz;
    double ax = a[r->kx] - ox - r->sx * az, ay = a[r->ky] - oy - r->sy * az;
    double bx = bb[r->kx] - ox - r->sx * bz, by = bb[r->ky] - oy - r->sy * bz;
    double cx = c[r->kx] - ox - r->sx * cz, cy = c[r->ky] - oy - r->sy * cz;
    double U = cx * by - cy * bx, V = ax * cy - ay * cx, W = bx * ay - by * ax;
    double det, T;
    bool pos;
    if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
        return false;
    det = U + V + W;
    if (det == 0 || !isfinite(det))
        return false;
    pos = det > 0;
    if ((U == 0 || V == 0 || W == 0) && !ut__zeros_owned(pos, U, V, W, ax, ay, bx, by, cx, cy))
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

/* ---- 4 x 4 matrices as 16 doubles, row-major (m[row * 4 + col]) ---- */

/* M (x, y, z, 1) divided by w' (unless w' is 1 or 0) */
UT_INL ut__d3 ut__m4_point_rows(UT_G const double *a, ut__d3 p)
{
    double x = a[0] * p.x + a[1] * p.y + a[2] * p.z + a[3];
    double y = a[4] * p.x + a[5] * p.y + a[6] * p.z + a[7];
    double z = a[8] * p.x + a[9] * p.y + a[10] * p.z + a[11];
    double w = a[12] * p.x + a[13] * p.y + a[14] * p.z + a[15];
    if (w != 1 && w != 0) {
        x /= w;
        y /= w;
        z /= w;
    }
    return ut__v3(x, y, z);
}

/* M (x, y, z, 0) */
UT_INL ut__d3 ut__m4_vector_rows(UT_G const double *a, ut__d3 v)
{
    return ut__v3(a[0] * v.x + a[1] * v.y + a[2] * v.z, a[4] * v.x + a[5] * v.y + a[6] * v.z,
                  a[8] * v.x + a[9] * v.y + a[10] * v.z);
}

/* M^T (x, y, z, 0): a normal through the inverse transpose, from the inverse */
UT_INL ut__d3 ut__m4_vector_t_rows(UT_G const double *a, ut__d3 v)
{
    return ut__v3(a[0] * v.x + a[4] * v.y + a[8] * v.z, a[1] * v.x + a[5] * v.y + a[9] * v.z,
                  a[2] * v.x + a[6] * v.y + a[10] * v.z);
}

/* ---- hit points and normals ---- */

/* A triangle hit at barycentrics b: the point, the unit geometric normal (towards the front:
 * flipped when the front is the clockwise side) and the shading normal (the corner normals
 * interpolated and normalised, when there are any and they do not cancel). */
UT_INL void ut__tri_surface(ut__d3 p0, ut__d3 p1, ut__d3 p2, bool flip, bool has_n, ut__d3 n0,
                            ut__d3 n1, ut__d3 n2, const double b[3], ut__d3 *pt, ut__d3 *ng,
                            ut__d3 *ns)
{
    *pt = ut__v3_add(ut__v3_add(ut__v3_scale(p0, b[0]), ut__v3_scale(p1, b[1])),
                     ut__v3_scale(p2, b[2]));
    *ng = ut__v3_normalize(ut__v3_cross(ut__v3_sub(p1, p0), ut__v3_sub(p2, p0)));
    if (flip)
        *ng = ut__v3_scale(*ng, -1);
    *ns = *ng;
    if (has_n) {
        ut__d3 m = ut__v3_add(ut__v3_add(ut__v3_scale(n0, b[0]), ut__v3_scale(n1, b[1])),
                              ut__v3_scale(n2, b[2]));
        m = ut__v3_normalize(m);
        if (!ut__v3_zero(m))
            *ns = m;
    }
}

/* A sphere hit q (object space): the unit outward normal, and q reprojected onto the
 * surface (its error ~ ulp(|centre| + r)). */
UT_INL ut__d3 ut__sphere_surface(ut__d3 c, double rad, ut__d3 *q)
{
    ut__d3 n = ut__v3_normalize(ut__v3_sub(*q, c));
    if (ut__v3_zero(n))
        n = ut__v3(0, 0, 1);
    *q = ut__v3_add(c, ut__v3_scale(n, rad));
    return n;
}

/* A cone hit q (object space) refined by re-solving from it along d; the unit outward
 * normal. */
UT_INL ut__d3 ut__cone_surface(ut__d3 p0, ut__d3 p1, double r0, double r1, ut__d3 d,
                               ut__d3 *q)
{
    double t[2], hgt, s, rad;
    int k = ut__cone_roots(p0, p1, r0, r1, *q, d, t, false);
    ut__d3 ax = ut__v3_normalize(ut__v3_sub(p1, p0)), w, n;
    hgt = ut__v3_length(ut__v3_sub(p1, p0));
    if (k > 0) {
        double best = k > 1 && fabs(t[1]) < fabs(t[0]) ? t[1] : t[0];
        *q = ut__v3_add(*q, ut__v3_scale(d, best));
    }
    w = ut__v3_sub(*q, p0);
    s = ut__v3_dot(w, ax);
    rad = r0 + (r1 - r0) / hgt * s;
    n = ut__v3_sub(ut__v3_sub(w, ut__v3_scale(ax, s)), ut__v3_scale(ax, rad * (r1 - r0) / hgt));
    n = ut__v3_normalize(n);
    if (ut__v3_zero(n))
        n = ax;
    return n;
}

/* A quadric hit q (object space): the unit gradient, towards f > 0; at a singular point
 * (a cone's apex) the reverse of d. */
UT_INL ut__d3 ut__quadric_surface(UT_G const double *q, ut__d3 d, ut__d3 p)
{
    ut__d3 n = ut__v3_normalize(ut__quadric_normal(q, p));
    if (ut__v3_zero(n))
        n = ut__v3_normalize(ut__v3_scale(d, -1));
    return n;
}

/* Supersampling (not under --spd): sample a of ss across the pixel from x sits at the centre
 * of its 1/ss part; a pixel is the mean of its ss x ss samples weighted by the filter's
 * w_x w_y (src/core/tent.h; box: all 1), summed in row order then divided once by the
 * weights' total. */
UT_INL double ut__subsample(int x, int a, int ss)
{
    return x + (a + 0.5) / ss;
}

/* acc += w c, w the sample's exact integer weight */
UT_INL void ut__acc3(double acc[3], const double c[3], int w)
{
    acc[0] += w * c[0];
    acc[1] += w * c[1];
    acc[2] += w * c[2];
}

UT_INL void ut__div3(double acc[3], int n)
{
    acc[0] /= n;
    acc[1] /= n;
    acc[2] /= n;
}

/* p moved off its surface along unit n by an amount proportional to the magnitude of the
 * coordinates involved (scale), 2^-40 of it: about 4000 times the double rounding error of
 * the hit point, so no self-hit, without a global epsilon. */
UT_INL ut__d3 ut__offset(ut__d3 p, ut__d3 n, double scale)
{
    double m = fmax(fabs(p.x), fmax(fabs(p.y), fabs(p.z)));
    double s = fmax(m, scale) * 0x1p-40;
    if (!(s > 0))
        s = 0x1p-1000;
    return ut__v3_add(p, ut__v3_scale(n, s));
}

/* Snell's law: the unit direction refracted from unit d at unit normal n (facing against
 * d), eta = n1 / n2.  false: total internal reflection (*t untouched). */
UT_INL bool ut__refract(ut__d3 d, ut__d3 n, double eta, ut__d3 *t)
{
    double ci = -ut__v3_dot(d, n), k = 1 - eta * eta * (1 - ci * ci);
    if (k < 0)
        return false;
    *t = ut__v3_normalize(ut__v3_add(ut__v3_scale(d, eta), ut__v3_scale(n, eta * ci - sqrt(k))));
    return true;
}

/* The transmitted direction at a hit (unit direction dn, shading normal nsf and geometric
 * normal nf, both facing against dn): refracted about the shading normal, or about the
 * geometric one when the shading normal is turned away from dn or would bend the ray back
 * out of the face.  false: total internal reflection. */
UT_INL bool ut__transmit_dir(ut__d3 dn, ut__d3 nsf, ut__d3 nf, double eta, ut__d3 *tdir)
{
    ut__d3 n = nsf;
    if (!(ut__v3_dot(dn, nsf) < 0))
        n = nf;
    if (ut__refract(dn, n, eta, tdir) && !(ut__v3_dot(*tdir, nf) < 0))
        n = nf;
    return ut__refract(dn, n, eta, tdir);
}

/* The mirror direction at a hit: about the shading normal, or about the geometric one when
 * that points below the surface; unit. */
UT_INL ut__d3 ut__reflect_dir(ut__d3 dn, ut__d3 nsf, ut__d3 nf)
{
    ut__d3 rdir = ut__v3_sub(dn, ut__v3_scale(nsf, 2 * ut__v3_dot(dn, nsf)));
    if (!(ut__v3_dot(rdir, nf) > 0))
        rdir = ut__v3_sub(dn, ut__v3_scale(nf, 2 * ut__v3_dot(dn, nf)));
    return ut__v3_normalize(rdir);
}

/* ---- BVH boxes ---- */

/* Entry distance of r into the box whose plane p (lo x y z, hi x y z) is planes[p * stride],
 * or HUGE_VAL when it misses in (tmin, tmax].  NaN slabs (0 * inf: the origin on a slab
 * plane and d parallel to it) are skipped, which keeps the test conservative: the
 * comparisons below are false for a NaN.  The near plane of an axis is picked by the sign of
 * 1/d, so its distance is the lesser of the two; where one plane gives NaN the other gives
 * an infinity that changes nothing (d is 0 on that axis), which is the same as skipping the
 * axis.  The far distance is scaled up by 1 + 4 eps (Ize 2013) once, after the minimum:
 * rounding is monotonic, so this is the value that scaling each axis gives.  An entry of
 * +inf (an unused slot's empty box) is a miss. */
UT_INL double ut__slab(UT_G const float *planes, int stride, const ut__ray *r, double tmax)
{
    double nx = ((double)planes[stride * r->nk[0]] - r->o.x) * r->inv[0];
    double fx = ((double)planes[stride * r->fk[0]] - r->o.x) * r->inv[0];
    double ny = ((double)planes[stride * r->nk[1]] - r->o.y) * r->inv[1];
    double fy = ((double)planes[stride * r->fk[1]] - r->o.y) * r->inv[1];
    double nz = ((double)planes[stride * r->nk[2]] - r->o.z) * r->inv[2];
    double fz = ((double)planes[stride * r->fk[2]] - r->o.z) * r->inv[2];
    double tn = r->tmin, m = HUGE_VAL, tf;
    tn = nx > tn ? nx : tn;
    tn = ny > tn ? ny : tn;
    tn = nz > tn ? nz : tn;
    m = fx < m ? fx : m;
    m = fy < m ? fy : m;
    m = fz < m ? fz : m;
    m *= 1 + 4 * DBL_EPSILON;
    tf = m < tmax ? m : tmax;
    return tn <= tf ? tn : HUGE_VAL;
}

/* The order a 4-wide node's entered children are visited in (both walks, in C and in the
 * kernel: the same visits and counts).  mask has bit c set for each child c entered, t[c]
 * its entry distance.  The caller defines TAKE(c) (go on into child c), WAIT(c) (push it)
 * and, for the closest-hit walk, TWO(a, b) (the nearer into, the other pushed; ties: the
 * lower slot).  Closest hit: the nearest child entered is gone on into and the others wait,
 * farthest deepest, so they are popped nearest first; any hit: the lowest slot is gone into
 * and the others wait in slot order.  Branches, not selects or look-ups: each case names
 * its children as constants, so the next node's address does not wait for the slab tests.
 * Three or four children, closest hit: a stable insertion sort by distance. */
#define UT__QUAD_CLOSEST_SWITCH(mask, t)                                                    \
    switch (mask) {                                                                       \
    case 0x1: TAKE(0); continue;                                                          \
    case 0x2: TAKE(1); continue;                                                          \
    case 0x4: TAKE(2); continue;                                                          \
    case 0x8: TAKE(3); continue;                                                          \
    case 0x3: TWO(0, 1); continue;                                                        \
    case 0x5: TWO(0, 2); continue;                                                        \
    case 0x6: TWO(1, 2); continue;                                                        \
    case 0x9: TWO(0, 3); continue;                                                        \
    case 0xa: TWO(1, 3); continue;                                                        \
    case 0xc: TWO(2, 3); continue;                                                        \
    case 0x0: break;                                                                      \
    default: {                                                                            \
        int o_[4], n_ = 0, c_, j_;                                                        \
        for (c_ = 0; c_ < 4; c_++)                                                        \
            if ((mask) >> c_ & 1) {                                                       \
                for (j_ = n_; j_ > 0 && (t)[o_[j_ - 1]] > (t)[c_]; j_--)                  \
                    o_[j_] = o_[j_ - 1];                                                  \
                o_[j_] = c_;                                                              \
                n_++;                                                                     \
            }                                                                             \
        for (j_ = n_ - 1; j_ > 0; j_--)                                                   \
            WAIT(o_[j_]);                                                                 \
        TAKE(o_[0]);                                                                      \
        continue;                                                                         \
    }                                                                                     \
    }
#define UT__QUAD_ANY_SWITCH(mask)                                                           \
    switch (mask) {                                                                       \
    case 0x1: TAKE(0); continue;                                                          \
    case 0x2: TAKE(1); continue;                                                          \
    case 0x4: TAKE(2); continue;                                                          \
    case 0x8: TAKE(3); continue;                                                          \
    case 0x3: WAIT(1); TAKE(0); continue;                                                 \
    case 0x5: WAIT(2); TAKE(0); continue;                                                 \
    case 0x6: WAIT(2); TAKE(1); continue;                                                 \
    case 0x9: WAIT(3); TAKE(0); continue;                                                 \
    case 0xa: WAIT(3); TAKE(1); continue;                                                 \
    case 0xc: WAIT(3); TAKE(2); continue;                                                 \
    case 0x7: WAIT(2); WAIT(1); TAKE(0); continue;                                        \
    case 0xb: WAIT(3); WAIT(1); TAKE(0); continue;                                        \
    case 0xd: WAIT(3); WAIT(2); TAKE(0); continue;                                        \
    case 0xe: WAIT(3); WAIT(2); TAKE(1); continue;                                        \
    case 0xf: WAIT(3); WAIT(2); WAIT(1); TAKE(0); continue;                               \
    default: break;                                                                       \
    }
#endif
#endif
