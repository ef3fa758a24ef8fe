/* test/unit/test_curves.c: cubic Bezier forms against each other and against exact values,
 * the derivative formulas, the exact integer de Casteljau against rational arithmetic,
 * flattening within its tolerance, Cox-de Boor (partition of unity, clamped ends, the last
 * knot, repeated knots of full multiplicity), Boehm knot insertion and the conversions. */
#include "helpers.h"
#include "geom/geom.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const ut_vec3d P[4] = { { 0, 0, 0 }, { 1, 2, -1 }, { 3, 3, 0.5 }, { 4, -1, 2 } };

static double dist(ut_vec3d a, ut_vec3d b)
{
    return ut_v3d_length(ut_v3d_sub(a, b));
}

static ut_vec3d casteljau(const ut_vec3d p[4], double t)
{
    ut_vec3d q[4];
    int i, k;
    memcpy(q, p, sizeof q);
    for (k = 1; k < 4; k++)
        for (i = 0; i < 4 - k; i++)
            q[i] = ut_v3d_add(ut_v3d_scale(q[i], 1 - t), ut_v3d_scale(q[i + 1], t));
    return q[0];
}

static void test_bezier_forms(void **state)
{
    double worst = 0;
    int i;
    (void)state;
    for (i = 0; i <= 100; i++) {
        double t = i / 100.0;
        ut_vec3d a = ut__bez3_bernstein(P, t), b = ut__bez3_matrix(P, t), c = casteljau(P, t);
        worst = fmax(worst, fmax(dist(a, b), dist(a, c)));
    }
    printf("Bernstein / matrix / de Casteljau: max |diff| %.3g\n", worst);
    assert_true(worst < 1e-14);
    /* end points are interpolated exactly */
    assert_true(dist(ut__bez3_bernstein(P, 0), P[0]) == 0);
    assert_true(dist(ut__bez3_bernstein(P, 1), P[3]) == 0);
    assert_true(dist(ut__bez3_matrix(P, 1), P[3]) < 1e-15);
}

static void test_bezier_derivative(void **state)
{
    int i;
    (void)state;
    assert_true(dist(ut__bez3_deriv(P, 0), ut_v3d_scale(ut_v3d_sub(P[1], P[0]), 3)) < 1e-15);
    assert_true(dist(ut__bez3_deriv(P, 1), ut_v3d_scale(ut_v3d_sub(P[3], P[2]), 3)) < 1e-15);
    for (i = 1; i < 10; i++) {       /* against a central difference */
        double t = i / 10.0, h = 1e-5;
        ut_vec3d fd = ut_v3d_scale(ut_v3d_sub(ut__bez3_bernstein(P, t + h),
                                              ut__bez3_bernstein(P, t - h)), 0.5 / h);
        assert_true(dist(fd, ut__bez3_deriv(P, t)) < 1e-8);
    }
}

static void test_split(void **state)
{
    ut_vec3d l[4], r[4];
    int i;
    (void)state;
    ut__bez3_split(P, l, r);
    for (i = 0; i <= 20; i++) {
        double t = i / 20.0;
        assert_true(dist(ut__bez3_bernstein(l, t), ut__bez3_bernstein(P, t / 2)) < 1e-14);
        assert_true(dist(ut__bez3_bernstein(r, t), ut__bez3_bernstein(P, 0.5 + t / 2)) < 1e-14);
    }
}

/* Rationals num/den with den a power of two here; reduced by gcd. */
typedef struct rat { int64_t n, d; } rat;
static int64_t gcd64(int64_t a, int64_t b)
{
    if (a < 0) a = -a;
    while (b) { int64_t t = a % b; a = b; b = t; }
    return a ? a : 1;
}
static rat rmid(rat a, rat b)           /* (a + b) / 2 exactly */
{
    rat r;
    int64_t g;
    r.n = a.n * b.d + b.n * a.d;
    r.d = 2 * a.d * b.d;
    g = gcd64(r.n, r.d);
    r.n /= g;
    r.d /= g;
    return r;
}

/* Three levels of subdivision of integer points (up to 2^40; every product below < 2^62),
 * every point compared as
 * q / 8^level == the rational de Casteljau value: exact equality, no tolerance. */
static void test_split_fixed_exact(void **state)
{
    int64_t p[4] = { -1099511627775LL, 123456789012LL, 987654321098LL, -5LL };
    int64_t cur[4], l[4], r[4];
    rat q[4];
    int lev, i, path;
    (void)state;
    for (path = 0; path < 8; path++) {        /* every left/right path of depth 3 */
        int64_t scale = 1;
        memcpy(cur, p, sizeof cur);
        for (i = 0; i < 4; i++) {
            q[i].n = p[i];
            q[i].d = 1;
        }
        for (lev = 0; lev < 3; lev++) {
            rat a = rmid(q[0], q[1]), b = rmid(q[1], q[2]), c = rmid(q[2], q[3]);
            rat ab = rmid(a, b), bc = rmid(b, c), abc = rmid(ab, bc);
            bool right = (path >> lev) & 1;
            ut__bez3_split_q(cur, l, r);
            memcpy(cur, right ? r : l, sizeof cur);
            if (right) { q[0] = abc; q[1] = bc; q[2] = c; }
            else { q[1] = a; q[2] = ab; q[3] = abc; }
            scale *= 8;
            for (i = 0; i < 4; i++)       /* cur / scale == q.n / q.d, cross-multiplied */
                assert_true(cur[i] * q[i].d == q[i].n * scale);
        }
    }
}

static void test_flatten(void **state)
{
    ut_context *ctx = th_ctx();
    static const double tols[] = { 0.1, 1e-3, 1e-6 };
    size_t k, i;
    (void)state;
    for (k = 0; k < 3; k++) {
        ut_vec3d *pts;
        size_t n;
        double worst = 0;
        assert_int_equal(ut__bez3_flatten(ctx, P, tols[k], &pts, &n), UT_OK);
        assert_true(n >= 2);
        assert_true(dist(pts[0], P[0]) == 0 && dist(pts[n - 1], P[3]) == 0);
        /* dense samples of the curve are within tol of the polyline */
        for (i = 0; i <= 2000; i++) {
            ut_vec3d c = ut__bez3_bernstein(P, i / 2000.0);
            double best = HUGE_VAL;
            size_t j;
            for (j = 0; j + 1 < n; j++) {
                ut_vec3d ab = ut_v3d_sub(pts[j + 1], pts[j]), ac = ut_v3d_sub(c, pts[j]);
                double l2 = ut_v3d_dot(ab, ab), t = l2 > 0 ? ut_v3d_dot(ac, ab) / l2 : 0;
                t = t < 0 ? 0 : t > 1 ? 1 : t;
                best = fmin(best, ut_v3d_length(ut_v3d_sub(ac, ut_v3d_scale(ab, t))));
            }
            worst = fmax(worst, best);
        }
        printf("flatten tol %g: %lu points, max distance %.3g\n", tols[k], (unsigned long)n,
               worst);
        assert_true(worst <= tols[k]);
        ut__free(ctx, pts);
    }
    ut_context_destroy(ctx);
}

/* ---- B-splines ---- */

static void check_unity(int deg, const double *knots, size_t n_ctrl)
{
    double N[64];
    int i;
    size_t j;
    for (i = 0; i <= 200; i++) {
        double a = knots[deg], b = knots[n_ctrl], t = a + (b - a) * i / 200.0, s = 0;
        ut__bspline_basis(deg, knots, n_ctrl, t, N);
        for (j = 0; j < n_ctrl; j++) {
            assert_true(N[j] >= -1e-15);
            s += N[j];
        }
        assert_true(fabs(s - 1) < 1e-14);
    }
}

static void test_cox_de_boor(void **state)
{
    static const double clamped[] = { 0, 0, 0, 0, 1, 2, 2, 3, 4, 4, 4, 4 };   /* deg 3, 8 pts */
    static const double uniform[] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 };         /* deg 3, 6 pts */
    static const double full[] = { 0, 0, 0, 1, 1, 1, 2, 2, 2 };               /* deg 2, 6 pts */
    static const double lin[] = { 0, 0, 0.5, 1, 1 };                          /* deg 1, 3 pts */
    ut_vec3d c[8];
    double N[16];
    int i;
    (void)state;
    for (i = 0; i < 8; i++)
        c[i] = ut_v3d(i, (i * 7) % 5, -i * 0.5);
    assert_true(ut__bspline_valid(3, clamped, 12, 8));
    assert_false(ut__bspline_valid(3, clamped, 11, 8));
    check_unity(3, clamped, 8);
    check_unity(3, uniform, 6);
    check_unity(2, full, 6);
    check_unity(1, lin, 3);
    /* clamped ends interpolate; the last knot gives the last point (closed right end) */
    assert_true(dist(ut__bspline_eval(3, clamped, 8, c, 0), c[0]) < 1e-15);
    assert_true(dist(ut__bspline_eval(3, clamped, 8, c, 4), c[7]) < 1e-15);
    ut__bspline_basis(3, clamped, 8, 4, N);
    assert_true(N[7] == 1);
    /* full multiplicity deg + 1 = 3 at t = 1: two independent Bezier pieces (c0 c1 c2 on
     * [0, 1), c3 c4 c5 on [1, 2]); the half-open basis gives t = 1 to the second piece, the
     * left limit is c2, and the end t = 2 is c5 (not dropped) */
    assert_true(dist(ut__bspline_eval(2, full, 6, c, 1), c[3]) < 1e-15);
    assert_true(dist(ut__bspline_eval(2, full, 6, c, nextafter(1, 0)), c[2]) < 1e-12);
    assert_true(dist(ut__bspline_eval(2, full, 6, c, 2), c[5]) < 1e-15);
    ut__bspline_basis(2, full, 6, 1.0, N);
    assert_true(N[3] == 1 && N[2] == 0);
    /* exactly at an interior knot: continuous from both sides */
    {
        ut_vec3d at = ut__bspline_eval(3, clamped, 8, c, 2);
        ut_vec3d lo = ut__bspline_eval(3, clamped, 8, c, nextafter(2, 0));
        ut_vec3d hi = ut__bspline_eval(3, clamped, 8, c, nextafter(2, 3));
        assert_true(dist(at, lo) < 1e-12 && dist(at, hi) < 1e-12);
    }
    /* degree 1: the polyline */
    assert_true(dist(ut__bspline_eval(1, lin, 3, c, 0.25), ut_v3d_scale(ut_v3d_add(c[0], c[1]),
                                                                      0.5)) < 1e-15);
    assert_true(dist(ut__bspline_eval(1, lin, 3, c, 1), c[2]) < 1e-15);
}

/* A uniform cubic segment by the matrix form equals Cox-de Boor on the uniform knots. */
static void test_uniform_matrix(void **state)
{
    static const double uniform[] = { 0, 1, 2, 3, 4, 5, 6, 7 };   /* deg 3, 4 pts: [3, 4] */
    ut_vec3d q[4];
    int i;
    (void)state;
    ut__bs3_to_bezier(P, q);
    for (i = 0; i <= 50; i++) {
        double t = i / 50.0;
        ut_vec3d a = ut__bs3_matrix(P, t), b = ut__bspline_eval(3, uniform, 4, P, 3 + t);
        assert_true(dist(a, b) < 1e-13);
        assert_true(dist(a, ut__bez3_bernstein(q, t)) < 1e-13);   /* q = M_B^-1 M_S p */
    }
    /* the closed form: q0 = (p0 + 4 p1 + p2) / 6 */
    assert_true(dist(q[0], ut_v3d_scale(ut_v3d_add(ut_v3d_add(P[0], ut_v3d_scale(P[1], 4)), P[2]),
                                        1.0 / 6)) < 1e-14);
}

static void test_interp_to_bezier(void **state)
{
    ut_vec3d p[4];
    int k;
    (void)state;
    ut__interp3_to_bezier(P, p);        /* P as the 4 points to interpolate */
    for (k = 0; k < 4; k++)
        assert_true(dist(ut__bez3_bernstein(p, k / 3.0), P[k]) < 1e-13);
}

/* Insert knots one after another (a new one, one at an existing knot twice to full
 * multiplicity 3 = deg, one next to the end, one at the start): the curve never changes. */
static void test_knot_insertion(void **state)
{
    static const double knots[] = { 0, 0, 0, 0, 1, 2, 3, 3, 3, 3 };   /* deg 3, 6 pts */
    static const double ins[] = { 0.5, 1, 1, 2.999, 0 };
    double k1[32], k2[32];
    ut_vec3d c0[6], c1[32], c2[32];
    size_t n = 6, j;
    int i;
    (void)state;
    memcpy(k1, knots, sizeof knots);
    for (i = 0; i < 6; i++)
        c0[i] = c1[i] = ut_v3d(i, sin(i), cos(2 * i));
    for (j = 0; j < sizeof ins / sizeof ins[0]; j++) {
        double worst = 0;
        assert_true(ut__bspline_insert(3, k1, n, c1, ins[j], k2, c2));
        n++;
        assert_true(ut__bspline_valid(3, k2, n + 4, n));
        for (i = 0; i <= 300; i++) {
            double t = 3.0 * i / 300;
            worst = fmax(worst, dist(ut__bspline_eval(3, k2, n, c2, t),
                                     ut__bspline_eval(3, knots, 6, c0, t)));
        }
        assert_true(worst < 1e-13);
        memcpy(k1, k2, sizeof k2);
        memcpy(c1, c2, sizeof c2);
    }
    assert_false(ut__bspline_insert(3, k1, n, c1, 3.0, k2, c2));   /* outside [t_p, t_n) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bezier_forms),
        cmocka_unit_test(test_bezier_derivative),
        cmocka_unit_test(test_split),
        cmocka_unit_test(test_split_fixed_exact),
        cmocka_unit_test(test_flatten),
        cmocka_unit_test(test_cox_de_boor),
        cmocka_unit_test(test_uniform_matrix),
        cmocka_unit_test(test_interp_to_bezier),
        cmocka_unit_test(test_knot_insertion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
