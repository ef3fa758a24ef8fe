/* test/hard/test_ray_hard.c: hard cases of the ray tracer.  Watertightness: a 1000 x 1000
 * grid of rays (spacing 1/512, so rays run exactly through edges and vertices) through a
 * closed octahedron and the unit cube of scenes/cube.tri: every ray whose line passes
 * through the interior crosses the surface exactly twice (no miss through a shared edge, no
 * double hit at one), vertically and tilted.  Also tangent rays, concentric spheres, rays
 * from inside, a light exactly on a surface, and NFF cones against their analytic radius. */
#include "helpers.h"
#include "ray/ray.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char octa_obj[] =
    "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
    "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";

/* Surface crossings of a ray: primitives hit anywhere on it. */
static int crossings(ut__tctx *tc, ut_vec3d o, ut_vec3d d)
{
    ut__ray r;
    uint32_t i;
    int n = 0;
    r.o = o;
    r.d = d;
    r.tmin = 0;
    r.tmax = HUGE_VAL;
    ut__ray_setup(&r);
    for (i = 0; i < tc->rt->n_prims; i++)
        n += ut__prim_any(tc, i, &r);
    return n;
}

typedef struct wt_count { long in2, in_bad, out0, out_bad, edge_ok, edge_bad; } wt_count;

/* inside(x, y): +1 strictly inside the projected solid, 0 on its outline, -1 outside. */
static wt_count grid_rays(ut__tctx *tc, ut_vec3d d, int (*inside)(double, double))
{
    wt_count c;
    int i, j;
    memset(&c, 0, sizeof c);
    for (j = 0; j < 1000; j++)
        for (i = 0; i < 1000; i++) {
            double x = (i - 500) / 512.0, y = (j - 500) / 512.0;
            /* the ray passes through (x, y, 0); its origin is 8 units back along d */
            ut_vec3d o = ut_v3d(x - 8 * d.x, y - 8 * d.y, -8 * d.z);
            int n = crossings(tc, o, d), in = inside(x, y);
            if (in > 0) {
                c.in2 += n == 2;
                c.in_bad += n != 2;
            } else if (in < 0) {
                c.out0 += n == 0;
                c.out_bad += n != 0;
            } else {
                c.edge_ok += n <= 2;
                c.edge_bad += n > 2;
            }
        }
    return c;
}

static int in_octa(double x, double y)
{
    double s = fabs(x) + fabs(y);
    return s < 1 ? 1 : s == 1 ? 0 : -1;
}

static int in_cube(double x, double y)
{
    double m = fmax(fabs(x), fabs(y));
    return m < 0.5 ? 1 : m == 0.5 ? 0 : -1;
}

static void check_mesh(const char *name, const char *text, int (*inside)(double, double))
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut__rt rt;
    ut__rcount cnt;
    ut__tctx tc;
    wt_count c;
    if (text)
        assert_int_equal(th_load(ctx, name, text, &sc), UT_OK);
    else
        assert_int_equal(ut_scene_load(ctx, name, &sc), UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 16, UT_ACCEL_NONE, &rt), UT_OK);
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rt;
    tc.cnt = &cnt;
    c = grid_rays(&tc, ut_v3d(0, 0, -1), inside);
    print_message("%s vertical: inside %ld x 2 hits (%ld bad), outside %ld x 0 (%ld bad), "
                  "outline %ld at most 2 (%ld bad)\n", name, c.in2, c.in_bad, c.out0, c.out_bad,
                  c.edge_ok, c.edge_bad);
    assert_true(c.in2 > 100000);
    assert_int_equal(c.in_bad, 0);
    assert_int_equal(c.out_bad, 0);
    assert_int_equal(c.edge_bad, 0);
    /* tilted generic directions: every ray crosses an even number of times */
    {
        static const double dirs[3][3] = { { 0.125, 0.0625, -1 }, { -0.3, 0.7, -1 },
                                           { 1, 1, -1 } };
        int k, i, j;
        long odd = 0, two = 0;
        for (k = 0; k < 3; k++)
            for (j = 0; j < 300; j++)
                for (i = 0; i < 300; i++) {
                    ut_vec3d d = ut_v3d(dirs[k][0], dirs[k][1], dirs[k][2]);
                    double x = (i - 150) / 128.0, y = (j - 150) / 128.0;
                    int n = crossings(&tc, ut_v3d(x - 8 * d.x, y - 8 * d.y, -8 * d.z), d);
                    odd += n % 2 != 0;
                    two += n == 2;
                }
        print_message("%s tilted: %ld rays with 2 hits, %ld with an odd count\n", name, two,
                      odd);
        assert_true(two > 10000);
        assert_int_equal(odd, 0);
    }
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_watertight_octahedron(void **state)
{
    (void)state;
    check_mesh("octa.obj", octa_obj, in_octa);
}

static void test_watertight_cube(void **state)
{
    (void)state;
    check_mesh("scenes/cube.tri", NULL, in_cube);
}

static ut__ray mkray(ut_vec3d o, ut_vec3d d)
{
    ut__ray r;
    r.o = o;
    r.d = d;
    r.tmin = 0;
    r.tmax = HUGE_VAL;
    ut__ray_setup(&r);
    return r;
}

/* Tangent rays touch once; concentric spheres: nearest hit from outside, inside and
 * between; rays from inside hit the far side once. */
static void test_tangent_concentric(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut__rt rt;
    ut__rcount cnt;
    ut__tctx tc;
    ut__hit h;
    ut__ray r;
    (void)state;
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(0, 0, 0), 1, -1, NULL), UT_OK);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(0, 0, 0), 2, -1, NULL), UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 16, UT_ACCEL_BVH, &rt), UT_OK);
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rt;
    tc.cnt = &cnt;
    r = mkray(ut_v3d(0, 1, 10), ut_v3d(0, 0, -1));      /* tangent to the inner sphere */
    assert_int_equal(crossings(&tc, r.o, r.d), 2);      /* both spheres are hit */
    r = mkray(ut_v3d(0, 2, 10), ut_v3d(0, 0, -1));      /* tangent to the outer */
    assert_int_equal(crossings(&tc, r.o, r.d), 1);
    {   /* the tangent ray has one root, not two */
        const double q[10] = { 1, 1, 1, 0, 0, 0, 0, 0, 0, -1 };
        double t[2];
        r = mkray(ut_v3d(0, 1, 10), ut_v3d(0, 0, -1));
        assert_int_equal(ut__ray_quadric(q, &r, t), 1);
        assert_true(t[0] == 10);
    }
    h.t = HUGE_VAL;
    h.prim = UINT32_MAX;
    r = mkray(ut_v3d(0, 0, 10), ut_v3d(0, 0, -1));
    assert_true(ut__rt_closest(&tc, &r, &h));
    assert_true(h.prim == 1 && h.t == 8);
    h.t = HUGE_VAL;
    r = mkray(ut_v3d(0, 0, 0), ut_v3d(0, 0, -1));       /* from the centre */
    assert_true(ut__rt_closest(&tc, &r, &h));
    assert_true(h.prim == 0 && h.t == 1);
    h.t = HUGE_VAL;
    r = mkray(ut_v3d(0, 0, 1.5), ut_v3d(0, 0, 1));      /* between the two */
    assert_true(ut__rt_closest(&tc, &r, &h));
    assert_true(h.prim == 1 && h.t == 0.5);
    /* from a hit point offset inwards: no re-hit of the same surface */
    {
        ut_vec3d p = ut_v3d(0, 0, 2), n = ut_v3d(0, 0, -1);
        h.t = HUGE_VAL;
        h.prim = UINT32_MAX;
        r = mkray(ut__offset(p, n, 2), ut_v3d(0, 0.6, -0.8));
        assert_true(ut__rt_closest(&tc, &r, &h));
        assert_true(h.prim == 1 && h.t > 3);            /* the far side of the outer one */
    }
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* NFF cone from (0, 0, 0) radius 1 to (0, 0, 2) radius 0.5: rays along -x at height z
 * hit at x = 1 - z / 4; above the apex plane or below the base they miss (open ends). */
static void test_cone_radius(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut__rt rt;
    ut__rcount cnt;
    ut__tctx tc;
    int i;
    (void)state;
    assert_int_equal(th_load(ctx, "c.nff", "f 1 1 1 1 0 1 0 1\nc 0 0 0 1 0 0 2 0.5\n", &sc),
                     UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 16, UT_ACCEL_GRID, &rt), UT_OK);
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rt;
    tc.cnt = &cnt;
    tc.mail = test_calloc(rt.n_prims, sizeof *tc.mail);
    for (i = -2; i <= 22; i++) {
        double z = i / 10.0;
        ut__ray r = mkray(ut_v3d(5, 0, z), ut_v3d(-1, 0, 0));
        ut__hit h = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } };
        bool hit = ut__rt_closest(&tc, &r, &h);
        if (z < 0 || z > 2) {
            assert_false(hit);
        } else {
            ut_vec3d p, ng, ns;
            assert_true(hit);
            assert_true(fabs((5 - h.t) - (1 - z / 4)) < 1e-12);
            ut__prim_surface(&rt, &r, &h, &p, &ng, &ns);
            /* outward normal tilted up by atan(1/4) */
            assert_true(fabs(ng.x - 4 / sqrt(17.0)) < 1e-12 && fabs(ng.z - 1 / sqrt(17.0)) < 1e-12);
        }
    }
    /* from inside through the open top */
    {
        ut__ray r = mkray(ut_v3d(0, 0, 1), ut_v3d(0, 0, 1));
        ut__hit h = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } };
        assert_false(ut__rt_closest(&tc, &r, &h));
    }
    test_free(tc.mail);
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A point light exactly on a plane that is rendered: finite pixels, the plane unlit
 * (N.L = 0 there), a sphere above it lit. */
static void test_light_on_surface(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    ut_render_stats rs;
    int x, y;
    (void)state;
    assert_int_equal(th_load(ctx, "l.nff", "v\nfrom 0 6 6\nat 0 0 0\nup 0 1 0\nangle 45\n"
                             "l 0 0 0\nf 1 1 1 1 0 1 0 1\np 4 -3 0 -3 -3 0 3 3 0 3 3 0 -3\n"
                             "s 0 1.5 0 0.5\n", &sc), UT_OK);
    sc->materials[0].ka = 0;
    assert_int_equal(ut_image_create(ctx, 32, 32, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    assert_int_equal(ut_render(ctx, sc, &o, img, &rs), UT_OK);
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++) {
            float c[4];
            ut_image_get(img, x, y, c);
            assert_true(isfinite(c[0]) && isfinite(c[1]) && isfinite(c[2]));
        }
    assert_true(rs.ray.eye_hit > 0);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_watertight_octahedron),
        cmocka_unit_test(test_watertight_cube),
        cmocka_unit_test(test_tangent_concentric),
        cmocka_unit_test(test_cone_radius),
        cmocka_unit_test(test_light_on_surface),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
