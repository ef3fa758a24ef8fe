/* test/unit/test_ray_quadric.c: the ray tracer intersects .utah quadrics directly, not
 * through a tessellation: a quadric sphere traces like the sphere
 * primitive, and the surface is exactly the part of f = 0 inside the object's box. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static ut_image *trace(ut_context *ctx, const char *text, ut_render_stats *st)
{
    return th_render(ctx, text, &(ut_render_opts){ .mode = UT_MODE_RAY }, st);
}

static const char head[] =
    "size 64 64\nbackground 0 0 0\ncamera from 0.3 0.2 6 at 0 0 0 angle 40\n"
    "light point 3 4 5\nmaterial m color 0.9 0.6 0.3 ka 0.2 kd 0.8 ks 0\nuse m\n";

static void test_quadric_sphere_is_a_sphere(void **state)
{
    ut_context *ctx = th_ctx();
    char a[512], b[512];
    ut_image *ia, *ib;
    ut_render_stats sa, sb;
    ut_diff d;
    (void)state;
    snprintf(a, sizeof a, "%squadric 1 1 1 0 0 0 0 0 0 -1 bounds -2 -2 -2 2 2 2\n", head);
    snprintf(b, sizeof b, "%ssphere 0 0 0 1\n", head);
    ia = trace(ctx, a, &sa);
    ib = trace(ctx, b, &sb);
    assert_int_equal(ut_image_diff(ia, ib, &d), UT_OK);
    print_message("quadric vs sphere: max abs %.3g, %lu quadric tests, %lu triangle tests\n",
                  d.max_abs_all, (unsigned long)sa.ray.tests_quadric,
                  (unsigned long)sa.ray.tests_triangle);
    assert_true(d.max_abs_all < 1e-5);
    assert_true(sa.ray.tests_quadric > 0);
    assert_int_equal(sa.ray.tests_triangle, 0);        /* not its tessellation */
    ut_image_free(ia);
    ut_image_free(ib);
    ut_context_destroy(ctx);
}

/* The cylinder x^2 + z^2 = 1 cut by its box |y| <= 1, seen along -z under an orthographic
 * camera 4 units high: world (x, y) -> raster (32 + 16 x, 32 - 16 y).  Exactly the 32 x 32
 * pixels whose centres have |x| < 1 and |y| < 1 are lit; everything outside stays black
 * (the infinite cylinder beyond the box is not there). */
static void test_quadric_box(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img;
    int x, y, lit = 0, wrong = 0;
    (void)state;
    img = trace(ctx, "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 ortho 4 "
                     "hither 1 yon 100\nlight directional 0 0 -1\nmaterial m color 1 1 1 ka 1 "
                     "kd 0\nuse m\nquadric 1 0 1 0 0 0 0 0 0 -1 bounds -3 -1 -3 3 1 3\n", NULL);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            float c[4];
            bool in = fabs((x + 0.5 - 32) / 16) < 1 && fabs((32 - y - 0.5) / 16) < 1;
            ut_image_get(img, x, y, c);
            lit += c[0] > 0.05f;
            wrong += (c[0] > 0.05f) != in;
        }
    print_message("bounded cylinder: %d lit, %d wrong\n", lit, wrong);
    assert_int_equal(lit, 32 * 32);
    assert_int_equal(wrong, 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quadric_sphere_is_a_sphere),
        cmocka_unit_test(test_quadric_box),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
