/* test/unit/test_scene_bounds.c: the scene's bounding box (ut_scene_get_info) of meshes
 * under the identity, a rotation with a translation and a projective transform, against
 * the box of every vertex put through the public ut_m4d_apply_point in double, bit for bit:
 * signed zeros, coordinates near float's range, and a mesh whose every vertex is -0 among
 * them. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define NV 200

/* The reference: each vertex through ut_m4d_apply_point, the box grown by < and >. */
static void ref_box(const ut_vec3f *p, size_t n, const ut_mat4d *xf, ut_vec3d *lo,
                    ut_vec3d *hi)
{
    size_t i;
    *lo = ut_v3d(HUGE_VAL, HUGE_VAL, HUGE_VAL);
    *hi = ut_v3d(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    for (i = 0; i < n; i++) {
        ut_vec3d q = ut_m4d_apply_point(xf, ut_v3d(p[i].x, p[i].y, p[i].z));
        if (q.x < lo->x) lo->x = q.x;
        if (q.y < lo->y) lo->y = q.y;
        if (q.z < lo->z) lo->z = q.z;
        if (q.x > hi->x) hi->x = q.x;
        if (q.y > hi->y) hi->y = q.y;
        if (q.z > hi->z) hi->z = q.z;
    }
}

static void check(const ut_vec3f *p, size_t n, const ut_mat4d *xf, const char *what)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_mesh *m = NULL;
    uint32_t idx[3] = { 0, 1, 2 };
    ut_mesh_desc d;
    ut_scene_info inf;
    ut_vec3d lo, hi;
    memset(&d, 0, sizeof d);
    d.n_positions = n;
    d.positions = p;
    d.n_tris = 1;
    d.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    assert_int_equal(ut_scene_add_mesh(sc, m, -1, xf), UT_OK);
    ut_scene_get_info(sc, &inf);
    ref_box(p, n, xf, &lo, &hi);
    if (memcmp(&inf.bounds_min, &lo, sizeof lo) || memcmp(&inf.bounds_max, &hi, sizeof hi))
        fail_msg("%s: box (%.17g %.17g %.17g)-(%.17g %.17g %.17g), expected "
                 "(%.17g %.17g %.17g)-(%.17g %.17g %.17g)", what, inf.bounds_min.x,
                 inf.bounds_min.y, inf.bounds_min.z, inf.bounds_max.x, inf.bounds_max.y,
                 inf.bounds_max.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    ut_scene_free(sc);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_bounds_bits(void **state)
{
    ut_vec3f p[NV], zeros[3];
    ut_mat4d id = ut_m4d_identity(), rt = ut_m4d_identity(), pr = ut_m4d_identity();
    size_t i;
    (void)state;
    for (i = 0; i < NV; i++) {
        double t = (double)i * 0.37;
        p[i].x = (float)(sin(t) * 3.1 - 0.25);
        p[i].y = (float)(cos(1.7 * t) * 1e-3);
        p[i].z = (float)(i % 7 == 0 ? -0.0 : i % 11 == 0 ? 3.0e38 : t - 20);
    }
    p[5].x = -0.0f;                        /* signed zeros at the box's edge */
    p[5].y = -0.0f;
    for (i = 0; i < 3; i++)
        zeros[i].x = zeros[i].y = zeros[i].z = -0.0f;
    rt.m[0][0] = 0.6;  rt.m[0][1] = -0.8; rt.m[0][3] = 1.5;
    rt.m[1][0] = 0.8;  rt.m[1][1] = 0.6;  rt.m[1][3] = -2;
    rt.m[2][3] = 1e-9;
    pr.m[3][2] = -0.5;                     /* w' = 1 - z/2: a divide */
    pr.m[3][3] = 2;
    check(p, NV, NULL, "no transform");
    check(p, NV, &id, "the identity");
    check(p, NV, &rt, "rotation and translation");
    check(p, NV, &pr, "projective");
    check(zeros, 3, &id, "every vertex -0");
    check(zeros, 3, &rt, "every vertex -0, moved");
}

/* ut_mesh_create names the first position, colour or normal that is not finite, wherever it
 * sits among the floats read four at a time (every index of 1 to 13 vertices, NaN, +inf
 * and -inf in each of its three coordinates), and takes every finite one. */
static void test_create_finite(void **state)
{
    static const float bad[3] = { NAN, INFINITY, -INFINITY };
    ut_context *ctx = th_ctx();
    ut_vec3f p[13], n[13], c[13];
    uint32_t idx[3] = { 0, 0, 0 };
    int nv, at, k, which;
    (void)state;
    for (nv = 1; nv <= 13; nv++)
        for (which = 0; which < 3; which++)
            for (at = -1; at < nv; at++)
                for (k = 0; k < 9; k++) {
                    ut_mesh_desc d;
                    ut_mesh *m = NULL;
                    char want[64];
                    int q;
                    ut_vec3f *v = which == 0 ? p : which == 1 ? c : n;
                    for (q = 0; q < nv; q++) {
                        p[q] = n[q] = c[q] = (ut_vec3f){ (float)q, 0.5f, -1.0f };
                        n[q].z = 3.0e38f;                  /* large, finite */
                    }
                    if (at >= 0)
                        (&v[at].x)[k % 3] = bad[k / 3];
                    memset(&d, 0, sizeof d);
                    d.n_positions = d.n_normals = (size_t)nv;
                    d.positions = p;
                    d.normals = n;
                    d.colors = c;
                    d.n_tris = 1;
                    d.pos_idx = idx;
                    if (at < 0) {
                        assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
                        ut_mesh_free(m);
                        break;
                    }
                    snprintf(want, sizeof want, "mesh: %s %d is not finite",
                             which == 0 ? "position" : which == 1 ? "colour" : "normal", at);
                    th_expect_status(ctx, ut_mesh_create(ctx, &d, &m), UT_ERR_RANGE, want);
                    assert_null(m);
                }
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bounds_bits),
        cmocka_unit_test(test_create_finite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
