/* src/geom/curve.c: cubic Bezier curves (Bernstein and matrix forms, derivatives, de Casteljau
 * subdivision in float and exact integer shift-and-add form, flattening) and B-splines of any
 * degree (Cox-de Boor, the uniform cubic matrix form, Boehm knot insertion, conversions to
 * Bezier).  All in double; docs/rendering.md "Curves and surfaces" has the formulas.  The
 * fixed-point subdivision is exact (test_curves.c checks it against rational arithmetic). */
#include "geom.h"
#include <math.h>
#include <string.h>

/* M_B, the cubic Bezier basis matrix: Q(t) = [t^3 t^2 t 1] M_B G_B. */
static const double MB[4][4] = {
    { -1, 3, -3, 1 }, { 3, -6, 3, 0 }, { -3, 3, 0, 0 }, { 1, 0, 0, 0 } };
/* M_B^-1 (rows: the Bezier points as combinations of the monomial coefficients). */
static const double MB_INV[4][4] = {
    { 0, 0, 0, 1 }, { 0, 0, 1.0 / 3, 1 }, { 0, 1.0 / 3, 2.0 / 3, 1 }, { 1, 1, 1, 1 } };
/* M_S, the uniform cubic B-spline basis matrix (times 6 below). */
static const double MS6[4][4] = {
    { -1, 3, -3, 1 }, { 3, -6, 3, 0 }, { -3, 0, 3, 0 }, { 1, 4, 1, 0 } };
/* M_I, the interpolating cubic through q0..q3 at t = 0, 1/3, 2/3, 1 (times 2). */
static const double MI2[4][4] = {
    { -9, 27, -27, 9 }, { 18, -45, 36, -9 }, { -11, 18, -9, 2 }, { 2, 0, 0, 0 } };

static ut_vec3d comb4(const double w[4], const ut_vec3d p[4])
{
    ut_vec3d r;
    r.x = w[0] * p[0].x + w[1] * p[1].x + w[2] * p[2].x + w[3] * p[3].x;
    r.y = w[0] * p[0].y + w[1] * p[1].y + w[2] * p[2].y + w[3] * p[3].y;
    r.z = w[0] * p[0].z + w[1] * p[1].z + w[2] * p[2].z + w[3] * p[3].z;
    return r;
}

ut_vec3d ut__bez3_bernstein(const ut_vec3d p[4], double t)
{
    double s = 1 - t, w[4];
    w[0] = s * s * s;
    w[1] = 3 * t * s * s;
    w[2] = 3 * t * t * s;
    w[3] = t * t * t;
    return comb4(w, p);
}

/* T M_B G_B: the monomial coefficients M_B G_B, then Horner in t. */
ut_vec3d ut__bez3_matrix(const ut_vec3d p[4], double t)
{
    ut_vec3d a[4], r;
    int i;
    for (i = 0; i < 4; i++)
        a[i] = comb4(MB[i], p);
    r = a[0];
    for (i = 1; i < 4; i++)
        r = ut_v3d_add(ut_v3d_scale(r, t), a[i]);
    return r;
}

/* Q'(t) = 3 [(1-t)^2 (p1-p0) + 2 t (1-t) (p2-p1) + t^2 (p3-p2)]: Q'(0) = 3 (p1 - p0),
 * Q'(1) = 3 (p3 - p2). */
ut_vec3d ut__bez3_deriv(const ut_vec3d p[4], double t)
{
    double s = 1 - t;
    ut_vec3d d0 = ut_v3d_sub(p[1], p[0]), d1 = ut_v3d_sub(p[2], p[1]), d2 = ut_v3d_sub(p[3], p[2]);
    return ut_v3d_scale(ut_v3d_add(ut_v3d_add(ut_v3d_scale(d0, s * s), ut_v3d_scale(d1, 2 * t * s)),
                                   ut_v3d_scale(d2, t * t)), 3);
}

static ut_vec3d mid(ut_vec3d a, ut_vec3d b)
{
    return ut_v3d_scale(ut_v3d_add(a, b), 0.5);
}

/* de Casteljau at t = 1/2 as shifts and adds: l = (p0, (p0+p1)/2, ...), r the mirror. */
void ut__bez3_split(const ut_vec3d p[4], ut_vec3d l[4], ut_vec3d r[4])
{
    ut_vec3d a = mid(p[0], p[1]), b = mid(p[1], p[2]), c = mid(p[2], p[3]);
    ut_vec3d ab = mid(a, b), bc = mid(b, c), abc = mid(ab, bc);
    ut_vec3d p0 = p[0], p3 = p[3];
    l[0] = p0; l[1] = a; l[2] = ab; l[3] = abc;
    r[0] = abc; r[1] = bc; r[2] = c; r[3] = p3;
}

/* Exact integer form: the halves' points times 8 (3 more fraction bits), by adds and shifts
 * only: 8 l = (8 p0, 4 (p0+p1), 2 (p0+2p1+p2), p0+3p1+3p2+p3).  |p| < 2^59 keeps every sum
 * in int64 (the largest, 8 |p|, is < 2^62). */
void ut__bez3_split_q(const int64_t p[4], int64_t l[4], int64_t r[4])
{
    int64_t a = p[0] + p[1], b = p[1] + p[2], c = p[2] + p[3];
    int64_t ab = a + b, bc = b + c, abc = ab + bc;
    int64_t p0 = p[0], p3 = p[3];
    l[0] = p0 * 8; l[1] = a * 4; l[2] = ab * 2; l[3] = abc;
    r[0] = abc; r[1] = bc * 2; r[2] = c * 4; r[3] = p3 * 8;
}

/* Distance from q to the segment a-b. */
static double seg_dist(ut_vec3d q, ut_vec3d a, ut_vec3d b)
{
    ut_vec3d ab = ut_v3d_sub(b, a), aq = ut_v3d_sub(q, a);
    double l2 = ut_v3d_dot(ab, ab), t = l2 > 0 ? ut_v3d_dot(aq, ab) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return ut_v3d_length(ut_v3d_sub(aq, ut_v3d_scale(ab, t)));
}

typedef struct flat_out {
    ut_context *ctx;
    ut_vec3d *pts;
    size_t n, cap;
} flat_out;

/* The curve lies in the hull of its control points, so when p1 and p2 are within tol of the
 * chord p0-p3, so is the whole piece. */
static ut_status flatten(flat_out *o, const ut_vec3d p[4], double tol, int depth)
{
    ut_vec3d l[4], r[4];
    ut_status st;
    if (depth >= UT__CURVE_MAX_DEPTH ||
        (seg_dist(p[1], p[0], p[3]) <= tol && seg_dist(p[2], p[0], p[3]) <= tol)) {
        if ((st = ut__grow(o->ctx, (void **)&o->pts, &o->cap, o->n + 1, sizeof *o->pts)))
            return st;
        o->pts[o->n++] = p[3];
        return UT_OK;
    }
    ut__bez3_split(p, l, r);
    if ((st = flatten(o, l, tol, depth + 1)) != UT_OK)
        return st;
    return flatten(o, r, tol, depth + 1);
}

ut_status ut__bez3_flatten(ut_context *ctx, const ut_vec3d p[4], double tol, ut_vec3d **pts,
                           size_t *n)
{
    flat_out o;
    ut_status st;
    double ext = 0;
    int i;
    *pts = NULL;
    *n = 0;
    memset(&o, 0, sizeof o);
    o.ctx = ctx;
    for (i = 0; i < 4; i++)
        ext = fmax(ext, fmax(fabs(p[i].x), fmax(fabs(p[i].y), fabs(p[i].z))));
    if (!(tol >= ext * 1e-12))       /* below double resolution: depth-capped anyway */
        tol = ext * 1e-12;
    if ((st = ut__grow(ctx, (void **)&o.pts, &o.cap, 16, sizeof *o.pts)) != UT_OK)
        return st;
    o.pts[o.n++] = p[0];
    if ((st = flatten(&o, p, tol, 0)) != UT_OK) {
        ut__free(ctx, o.pts);
        return st;
    }
    *pts = o.pts;
    *n = o.n;
    return UT_OK;
}

/* ---- B-splines ---- */

bool ut__bspline_valid(int deg, const double *knots, size_t n_knots, size_t n_ctrl)
{
    size_t i;
    if (deg < 0 || deg > UT__BSPLINE_MAX_DEG || n_ctrl < (size_t)deg + 1 ||
        n_knots != n_ctrl + (size_t)deg + 1)
        return false;
    for (i = 0; i < n_knots; i++)
        if (!isfinite(knots[i]) || (i > 0 && knots[i] < knots[i - 1]))
            return false;
    return knots[n_ctrl] > knots[deg];
}

/* The span k (deg <= k < n_ctrl, knots[k] < knots[k+1]) that holds t, with the domain
 * [knots[deg], knots[n_ctrl]] closed on the right: t at the last knot belongs to the last
 * non-empty span, so the end point is not dropped. */
static size_t find_span(int deg, const double *knots, size_t n_ctrl, double t)
{
    size_t lo = (size_t)deg, hi = n_ctrl, k;
    if (t >= knots[hi]) {
        k = hi - 1;
        while (k > lo && !(knots[k] < knots[k + 1]))
            k--;
        return k;
    }
    if (t <= knots[lo]) {
        k = lo;
        while (k + 1 < hi && !(knots[k] < knots[k + 1]))
            k++;
        return k;
    }
    while (hi - lo > 1) {      /* knots[lo] <= t < knots[hi] */
        size_t m = (lo + hi) / 2;
        if (t < knots[m])
            hi = m;
        else
            lo = m;
    }
    return lo;
}

/* Cox-de Boor: N_{i,0} = 1 on the span that holds t (see find_span), else 0;
 * N_{i,p} = (t - t_i)/(t_{i+p} - t_i) N_{i,p-1} + (t_{i+p+1} - t)/(t_{i+p+1} - t_{i+1})
 * N_{i+1,p-1}, each quotient with a zero denominator taken as 0. */
void ut__bspline_basis(int deg, const double *knots, size_t n_ctrl, double t, double *n_out)
{
    size_t nk = n_ctrl + (size_t)deg + 1, i, span = find_span(deg, knots, n_ctrl, t);
    double N[UT__BSPLINE_MAX_CTRL + UT__BSPLINE_MAX_DEG + 2];
    int p;
    for (i = 0; i + 1 < nk; i++)
        N[i] = i == span ? 1 : 0;
    for (p = 1; p <= deg; p++)
        for (i = 0; i + (size_t)p + 1 < nk; i++) {
            double d1 = knots[i + (size_t)p] - knots[i];
            double d2 = knots[i + (size_t)p + 1] - knots[i + 1];
            double a = d1 > 0 ? (t - knots[i]) / d1 * N[i] : 0;
            double b = d2 > 0 ? (knots[i + (size_t)p + 1] - t) / d2 * N[i + 1] : 0;
            N[i] = a + b;
        }
    for (i = 0; i < n_ctrl; i++)
        n_out[i] = N[i];
}

ut_vec3d ut__bspline_eval(int deg, const double *knots, size_t n_ctrl, const ut_vec3d *ctrl,
                          double t)
{
    double N[UT__BSPLINE_MAX_CTRL];
    ut_vec3d r = ut_v3d(0, 0, 0);
    size_t i;
    ut__bspline_basis(deg, knots, n_ctrl, t, N);
    for (i = 0; i < n_ctrl; i++)
        if (N[i] != 0)
            r = ut_v3d_add(r, ut_v3d_scale(ctrl[i], N[i]));
    return r;
}

/* Uniform cubic segment: T M_S G_S with G_S = (p0, p1, p2, p3). */
ut_vec3d ut__bs3_matrix(const ut_vec3d p[4], double t)
{
    ut_vec3d a[4], r;
    int i, j;
    for (i = 0; i < 4; i++) {
        double w[4];
        for (j = 0; j < 4; j++)
            w[j] = MS6[i][j] / 6;
        a[i] = comb4(w, p);
    }
    r = a[0];
    for (i = 1; i < 4; i++)
        r = ut_v3d_add(ut_v3d_scale(r, t), a[i]);
    return r;
}

/* out = M_B^-1 * (scale * M) as 4x4 weights, applied to g. */
static void convert(const double m[4][4], double scale, const ut_vec3d g[4], ut_vec3d q[4])
{
    int i, j, k;
    for (i = 0; i < 4; i++) {
        double w[4];
        for (j = 0; j < 4; j++) {
            w[j] = 0;
            for (k = 0; k < 4; k++)
                w[j] += MB_INV[i][k] * m[k][j] * scale;
        }
        q[i] = comb4(w, g);
    }
}

void ut__bs3_to_bezier(const ut_vec3d p[4], ut_vec3d q[4])
{
    convert(MS6, 1.0 / 6, p, q);
}

void ut__interp3_to_bezier(const ut_vec3d q[4], ut_vec3d p[4])
{
    convert(MI2, 0.5, q, p);
}

/* Boehm: with t_k <= t < t_{k+1}, Q_i = P_i for i <= k - deg, Q_i = (1 - a_i) P_{i-1} +
 * a_i P_i with a_i = (t - t_i) / (t_{i+deg} - t_i) for k - deg < i <= k, Q_i = P_{i-1} after;
 * the knot t goes in after t_k.  None of those denominators is 0 (t_i <= t < t_{k+1} <=
 * t_{i+deg}). */
bool ut__bspline_insert(int deg, const double *knots, size_t n_ctrl, const ut_vec3d *ctrl,
                        double t, double *knots_out, ut_vec3d *ctrl_out)
{
    size_t nk = n_ctrl + (size_t)deg + 1, k, i;
    if (!(t >= knots[deg] && t < knots[n_ctrl]) || n_ctrl + 1 > UT__BSPLINE_MAX_CTRL)
        return false;
    k = (size_t)deg;
    while (k + 1 < n_ctrl && knots[k + 1] <= t)
        k++;
    for (i = 0; i <= k; i++)
        knots_out[i] = knots[i];
    knots_out[k + 1] = t;
    for (i = k + 1; i < nk; i++)
        knots_out[i + 1] = knots[i];
    for (i = 0; i <= n_ctrl; i++) {
        if (i + (size_t)deg <= k)
            ctrl_out[i] = ctrl[i];
        else if (i > k)
            ctrl_out[i] = ctrl[i - 1];
        else {
            double a = (t - knots[i]) / (knots[i + (size_t)deg] - knots[i]);
            ctrl_out[i] = ut_v3d_add(ut_v3d_scale(ctrl[i - 1], 1 - a), ut_v3d_scale(ctrl[i], a));
        }
    }
    return true;
}
