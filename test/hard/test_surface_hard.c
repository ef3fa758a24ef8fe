/* test/hard/test_surface_hard.c: the hard cases of curves and surfaces: coincident control points,
 * a patch whose corners all coincide, cusps, parameters exactly at knots and at 1.0, very small and
 * very large patches (1e-6 and 1e6 units), and a tolerance below float resolution (clamped with a
 * warning; it terminates). */
#include "helpers.h"
#include "geom/geom.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static bool unit_finite(ut_vec3f n)
{
    double l = sqrt((double)n.x * n.x + (double)n.y * n.y + (double)n.z * n.z);
    return isfinite(n.x) && isfinite(n.y) && isfinite(n.z) && fabs(l - 1) < 1e-5;
}

static void one_patch(ut__patch_set *ps, ut_vec3d *cp, int *du, int *dv, size_t *first)
{
    memset(ps, 0, sizeof *ps);
    *du = *dv = 3;
    *first = 0;
    ps->n = 1;
    ps->du = du;
    ps->dv = dv;
    ps->first = first;
    ps->n_cp = 16;
    ps->cp = cp;
}

static void check_mesh(const ut__pmesh *m)
{
    size_t i;
    for (i = 0; i < m->n_v; i++) {
        assert_true(unit_finite(m->nrm[i]));
        assert_true(isfinite(m->pos[i].x) && isfinite(m->pos[i].y) && isfinite(m->pos[i].z));
    }
}

/* All 16 points equal: a point.  Every triangle is degenerate and dropped; normals at
 * every parameter are still finite unit vectors. */
static void test_coincident_points(void **state)
{
    ut_context *ctx = th_ctx();
    ut_vec3d cp[16];
    ut__patch_set ps;
    ut__pmesh m;
    int du, dv, i;
    size_t first;
    (void)state;
    for (i = 0; i < 16; i++)
        cp[i] = ut_v3d(1, 2, 3);
    one_patch(&ps, cp, &du, &dv, &first);
    assert_int_equal(ut__pmesh_build(ctx, &ps, 0, 1e-3, false, &m), UT_OK);
    assert_int_equal(m.n_t, 0);
    check_mesh(&m);
    ut__pmesh_free(&m);
    assert_int_equal(ut__pmesh_build(ctx, &ps, 5, 0, false, &m), UT_OK);
    assert_int_equal(m.n_t, 0);
    ut__pmesh_free(&m);
    for (i = 0; i <= 4; i++) {
        ut_vec3d n = ut__patch_normal(cp, 3, 3, i / 4.0, 1 - i / 4.0);
        assert_true(isfinite(n.x) && fabs(ut_v3d_length(n) - 1) < 1e-12);
    }
    ut_context_destroy(ctx);
}

/* Four corners in one point, the inner points spread: a closed bag.  Normals finite, the
 * error below tol. */
static void test_corners_coincide(void **state)
{
    ut_context *ctx = th_ctx();
    ut_vec3d cp[16];
    ut__patch_set ps;
    ut__pmesh m;
    ut__tess_err e;
    int du, dv, i, j;
    size_t first;
    (void)state;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            bool corner = (i == 0 || i == 3) && (j == 0 || j == 3);
            double z = 1 + (i == 1 || i == 2) * (j % 3 != 0);
            cp[4 * i + j] = corner ? ut_v3d(0, 0, 0) : ut_v3d(i - 1.5, j - 1.5, z);
        }
    one_patch(&ps, cp, &du, &dv, &first);
    assert_int_equal(ut__pmesh_build(ctx, &ps, 0, 1e-3, false, &m), UT_OK);
    assert_true(m.n_t > 0);
    check_mesh(&m);
    ut__pmesh_error(&ps, &m, false, &e);
    printf("corners coincide: %lu triangles, max error %.3g\n", (unsigned long)m.n_t,
           e.max_dist);
    assert_true(e.max_dist <= 1e-3);
    ut__pmesh_free(&m);
    ut_context_destroy(ctx);
}

/* A cusp: the planar cubic (0,0) (1,1) (0,1) (1,0) has Q' = 0 at t = 1/2.  Flattening
 * stays within tol around it; a patch swept from it has finite unit normals. */
static void test_cusp(void **state)
{
    ut_context *ctx = th_ctx();
    const ut_vec3d c[4] = { { 0, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 }, { 1, 0, 0 } };
    ut_vec3d cp[16], *pts;
    ut__patch_set ps;
    ut__pmesh m;
    ut__tess_err e;
    size_t n, first;
    int du, dv, i, j;
    (void)state;
    assert_true(ut_v3d_length(ut__bez3_deriv(c, 0.5)) < 1e-15);
    assert_int_equal(ut__bez3_flatten(ctx, c, 1e-4, &pts, &n), UT_OK);
    assert_true(n > 2 && n < 10000);
    ut__free(ctx, pts);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            cp[4 * i + j] = ut_v3d(c[j].x, c[j].y, i);
    one_patch(&ps, cp, &du, &dv, &first);
    assert_int_equal(ut__pmesh_build(ctx, &ps, 0, 1e-3, false, &m), UT_OK);
    check_mesh(&m);
    ut__pmesh_error(&ps, &m, false, &e);
    assert_true(e.max_dist <= 1e-3);
    ut__pmesh_free(&m);
    ut_context_destroy(ctx);
}

/* At 1.0 and exactly at every knot, the B-spline equals its limits; the patch at (1, 1) is
 * its corner exactly. */
static void test_params_at_knots(void **state)
{
    static const double knots[] = { 0, 0, 0, 0, 0.25, 0.5, 0.5, 0.75, 1, 1, 1, 1 };
    ut_vec3d c[8], cp[16];
    int i;
    (void)state;
    for (i = 0; i < 8; i++)
        c[i] = ut_v3d(i, i * i % 3, 1.0 / (i + 1));
    for (i = 3; i <= 8; i++) {
        double t = knots[i];
        ut_vec3d at = ut__bspline_eval(3, knots, 8, c, t);
        ut_vec3d lo = ut__bspline_eval(3, knots, 8, c, t > 0 ? nextafter(t, 0) : t);
        assert_true(ut_v3d_length(ut_v3d_sub(at, lo)) < 1e-12);
    }
    assert_true(ut_v3d_length(ut_v3d_sub(ut__bspline_eval(3, knots, 8, c, 1.0), c[7])) == 0);
    for (i = 0; i < 16; i++)
        cp[i] = ut_v3d(i % 4, i / 4, sin(i));
    {
        ut_vec3d p;
        ut__patch_eval(cp, 3, 3, 1.0, 1.0, &p, NULL, NULL);
        assert_true(ut_v3d_length(ut_v3d_sub(p, cp[15])) == 0);
        p = ut__patch_eval_matrix(cp, false, 1.0, 1.0);
        assert_true(ut_v3d_length(ut_v3d_sub(p, cp[15])) < 1e-14);
    }
}

/* The teapot at 1e-6 and 1e6 units with the tolerance scaled alike: the same triangle count
 * (within rounding of the bound), error below tol, normals finite. */
static void test_scale(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    static const double scales[] = { 1, 1e-6, 1e6 };
    size_t base = 0, k, i;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/teapot.bpt", &sc), UT_OK);
    for (k = 0; k < 3; k++) {
        ut__patch_set ps = sc->objects[0].patches;
        ut_vec3d *cp = test_malloc(ps.n_cp * sizeof *cp);
        ut__pmesh m;
        ut__tess_err e;
        for (i = 0; i < ps.n_cp; i++)
            cp[i] = ut_v3d_scale(ps.cp[i], scales[k]);
        ps.cp = cp;
        assert_int_equal(ut__pmesh_build(ctx, &ps, 0, 1e-2 * scales[k], false, &m), UT_OK);
        assert_false(m.clamped);
        check_mesh(&m);
        ut__pmesh_error(&ps, &m, false, &e);
        printf("scale %g: %lu triangles, max error %.3g (tol %.3g)\n", scales[k],
               (unsigned long)m.n_t, e.max_dist, 1e-2 * scales[k]);
        assert_true(e.max_dist <= 1e-2 * scales[k]);
        if (k == 0)
            base = m.n_t;
        assert_true(m.n_t > base * 0.99 && m.n_t < base * 1.01);
        ut__pmesh_free(&m);
        test_free(cp);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void count_log(void *user, const char *line)
{
    if (strstr(line, "clamped"))
        (*(int *)user)++;
}

/* tol = 1e-12 on a patch of size 1: below float resolution; clamped (with a warning through
 * the log hook) and it terminates with a bounded mesh. */
static void test_tol_below_float(void **state)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    ut_vec3d cp[16];
    ut__patch_set ps;
    ut__pmesh m;
    int du, dv, i, warned = 0;
    size_t first;
    (void)state;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    d.log_fn = count_log;
    d.log_user = &warned;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    for (i = 0; i < 16; i++)
        cp[i] = ut_v3d((i % 4) / 3.0, (i / 4) / 3.0, 0.3 * ((i % 4) == 1) * ((i / 4) == 2));
    one_patch(&ps, cp, &du, &dv, &first);
    assert_int_equal(ut__pmesh_build(ctx, &ps, 0, 1e-12, false, &m), UT_OK);
    assert_true(m.clamped);
    assert_int_equal(warned, 1);
    assert_true(m.tol > 1e-12 && m.tol < 1e-5);
    assert_true(m.n_t <= 2 * (size_t)UT__PATCH_MAX_N * UT__PATCH_MAX_N + 8 * UT__PATCH_MAX_N);
    check_mesh(&m);
    ut__pmesh_free(&m);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coincident_points),
        cmocka_unit_test(test_corners_coincide),
        cmocka_unit_test(test_cusp),
        cmocka_unit_test(test_params_at_knots),
        cmocka_unit_test(test_scale),
        cmocka_unit_test(test_tol_below_float),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
