/* test/unit/test_isosurface.c: the .utah `isosurface` statement (src/io/rd_volume.c): the
 * mesh it adds is ut_scene_isosurface's (same triangles), lies on the analytic sphere
 * |p| = R of the sphere field (vertices within 0.002 of R, area within 1 % of 4 pi R^2), sits
 * where its volume's transform put the volume, picks the volume asked for, carries the
 * current material, and covers the pixels the analytic sphere covers when drawn (raster and
 * ray modes); bad statements fail with FILE:LINE. */
#include "helpers.h"
#include "volume/volume.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

/* The mesh's area, and the least and largest |p - c| of its vertices. */
static double mesh_area(const ut_mesh *m, ut_vec3d c, double *rmin, double *rmax)
{
    ut_mesh_desc d;
    double area = 0;
    size_t i;
    ut_mesh_get(m, &d);
    *rmin = HUGE_VAL;
    *rmax = 0;
    for (i = 0; i < d.n_positions; i++) {
        double x = d.positions[i].x + d.origin.x - c.x, y = d.positions[i].y + d.origin.y - c.y;
        double z = d.positions[i].z + d.origin.z - c.z, r = sqrt(x * x + y * y + z * z);
        *rmin = fmin(*rmin, r);
        *rmax = fmax(*rmax, r);
    }
    for (i = 0; i < d.n_tris; i++) {
        ut_vec3f a = d.positions[d.pos_idx[3 * i]], b = d.positions[d.pos_idx[3 * i + 1]];
        ut_vec3f e = d.positions[d.pos_idx[3 * i + 2]];
        double u[3] = { b.x - a.x, b.y - a.y, b.z - a.z }, v[3] = { e.x - a.x, e.y - a.y,
                                                                  e.z - a.z };
        double n[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0] };
        area += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return area;
}

static void test_sphere(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "s.utah", "field sphere 33 radius 0.7\nisosurface 0\n");
    const ut_mesh *m = th_only_mesh(sc);
    ut_mesh *ref = NULL;
    ut_mesh_desc a, b;
    double rmin, rmax, area = mesh_area(m, ut_v3d(0, 0, 0), &rmin, &rmax);
    (void)state;
    assert_int_equal(ut_scene_isosurface(ctx, sc, 0, 0, &ref), UT_OK);
    ut_mesh_get(m, &a);
    ut_mesh_get(ref, &b);
    assert_int_equal(a.n_tris, b.n_tris);
    assert_int_equal(a.n_positions, b.n_positions);
    print_message("sphere R 0.7 at 33^3: %lu triangles, |p| in [%.5f, %.5f], area %.5f "
                  "(4 pi R^2 = %.5f)\n", (unsigned long)a.n_tris, rmin, rmax, area,
                  4 * pi * 0.49);
    assert_true(rmin > 0.698 && rmax < 0.702);
    assert_true(fabs(area - 4 * pi * 0.49) < 0.01 * 4 * pi * 0.49);
    ut_mesh_free(ref);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The volume's transform places the surface; `volume N` picks the volume. */
static void test_placement(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "p.utah", "translate 3 0 0\nfield sphere 17 radius 0.5\n"
                              "identity\nfield marschner-lobb 9\nisosurface 0 volume 1\n");
    double rmin, rmax;
    (void)state;
    mesh_area(th_only_mesh(sc), ut_v3d(3, 0, 0), &rmin, &rmax);
    assert_true(rmin > 0.49 && rmax < 0.51);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Drawn as the analytic sphere is: coverage of the isosurface and of `sphere 0 0 0 0.7`
 * differs on at most 3 % of the sphere's pixels, and the pixels take the material's red. */
static void coverage(ut_context *ctx, ut_mode mode)
{
    static const char *head = "size 64 64\ncamera from 0 0 3 at 0 0 0 angle 40\n"
                              "light directional 0 0 -1\nmaterial red color 1 0 0 ka 1 kd 0\n"
                              "use red\n";
    char t1[512], t2[512];
    ut_render_opts o;
    ut_image *a, *b;
    int x, y;
    long in = 0, differ = 0;
    memset(&o, 0, sizeof o);
    o.mode = mode;
    snprintf(t1, sizeof t1, "%sfield sphere 33 radius 0.7\nisosurface 0\n", head);
    snprintf(t2, sizeof t2, "%ssphere 0 0 0 0.7\n", head);
    a = th_render(ctx, t1, &o, NULL);
    b = th_render(ctx, t2, &o, NULL);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            float ca[4], cb[4];
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            in += cb[0] > 0.5f;
            differ += (ca[0] > 0.5f) != (cb[0] > 0.5f);
            if (ca[0] > 0.5f)
                assert_true(ca[1] < 0.1f && ca[2] < 0.1f);
        }
    print_message("mode %d: %ld sphere pixels, %ld covered differently\n", (int)mode, in,
                  differ);
    assert_true(in > 500);
    assert_true(differ <= 0.03 * in);
    ut_image_free(a);
    ut_image_free(b);
}

static void test_renders(void **state)
{
    ut_context *ctx = th_ctx();
    (void)state;
    coverage(ctx, UT_MODE_FLAT);
    coverage(ctx, UT_MODE_PHONG);
    coverage(ctx, UT_MODE_RAY);
    ut_context_destroy(ctx);
}

static void test_errors(void **state)
{
    (void)state;
    th_expect_fail("e.utah", "isosurface 0\n", UT_ERR_PARSE,
                   "e.utah:1: expected a volume or field statement before 'isosurface'");
    th_expect_fail("e.utah", "field sphere 5\nisosurface 0 volume 2\n", UT_ERR_RANGE,
                   "e.utah:2: expected a volume number in 1..1, found '2'");
    th_expect_fail("e.utah", "field sphere 5\nisosurface x\n", UT_ERR_PARSE,
                   "e.utah:2: expected an isovalue");
    th_expect_fail("e.utah", "field sphere 5\nisosurface 0 extra\n", UT_ERR_PARSE, "e.utah:2:");
}

/* Vertices beyond float range: the surface is refused with the mesh's reason, on every path
 * and with one thread or two (the arrays handed over only when every float is finite). */
static void test_not_finite(void **state)
{
    static const char *text = "translate 3e38 3e38 3e38\nscale 1e38 1e38 1e38\n"
                              "field sphere 9 radius 0.5\n";
    int path, threads;
    (void)state;
    for (threads = 1; threads <= 2; threads++)
        for (path = UT__MC_FAST; path <= UT__MC_CHUNKED; path++) {
            ut_context_desc cd;
            ut_context *ctx;
            ut_scene *sc;
            ut_mesh *m = NULL;
            memset(&cd, 0, sizeof cd);
            cd.threads = threads;
            assert_int_equal(ut_context_create(&cd, &ctx), UT_OK);
            sc = th_load_ok(ctx, "f.utah", text);
            assert_int_equal(ut__isosurface(ctx, sc, 0, 0, NULL, path, &m), UT_ERR_RANGE);
            assert_null(m);
            assert_non_null(strstr(ut_last_error(ctx), "is not finite"));
            ut_scene_free(sc);
            ut_context_destroy(ctx);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_not_finite),
        cmocka_unit_test(test_placement),
        cmocka_unit_test(test_renders),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
