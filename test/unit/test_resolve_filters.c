/* test/unit/test_resolve_filters.c: the resolve filters over a pixel's own samples against
 * the course's matrices, on the float, fixed and ref paths and in ray mode.  Oracle: an
 * orthographic camera (1 world unit = 1 pixel: raster x = X + 32, raster y = 32 - Y), a white
 * quarter-plane x < 20.6, y < 30.6 on black, and the weights written out here as the course
 * gives them ((1 2 1), (1 2 4 2 1)) or as the discrete tent min(i + 1, N - i): a pixel is
 * the weighted share of its sample centres x + (i + 0.5) / N inside, computed analytically. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char scene_text[] =
    "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 ortho 64 hither 1 "
    "yon 100\nmaterial m color 1 1 1\n"
    "triangle -40 40 0 -40 1.4 0 -11.4 1.4 0\ntriangle -40 40 0 -11.4 1.4 0 -11.4 40 0\n";
/* the weight of sample i of n for the named filter, written from the course's text */
static double weight(ut_filter f, int n, int i)
{
    static const double w3[3] = { 1, 2, 1 }, w5[5] = { 1, 2, 4, 2, 1 };
    if (f == UT_FILTER_BOX || f == UT_FILTER_BLUR3 || f == UT_FILTER_BLUR5)
        return 1;
    if (n == 3)
        return w3[i];
    if (n == 5 && f == UT_FILTER_TENT5)
        return w5[i];
    return i + 1 < n - i ? i + 1 : n - i;
}

/* the weighted share of the n samples of pixel p whose centres lie below edge e */
static double share(ut_filter f, int n, int p, double e)
{
    double in = 0, all = 0;
    int i;
    for (i = 0; i < n; i++) {
        all += weight(f, n, i);
        in += p + (i + 0.5) / n < e ? weight(f, n, i) : 0;
    }
    return in / all;
}

/* Every pixel of the quarter-plane's boundary row and column, and its corner, at every N
 * from 1 to 6 and every in-pixel filter, on the float, fixed and ref paths. */
static void test_quarter_plane(void **state)
{
    static const ut_filter filters[3] = { UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_TENT5 };
    static const ut_path paths[3] = { UT_PATH_FLOAT, UT_PATH_FIXED, UT_PATH_REF };
    ut_context *ctx = th_ctx();
    int n, fi, pi, checked = 0;
    (void)state;
    for (pi = 0; pi < 3; pi++)
        for (fi = 0; fi < 3; fi++)
            for (n = 1; n <= 6; n++) {
                ut_render_opts o = { .mode = UT_MODE_UNLIT };
                /* the fixed path resolves to bytes: half a step of 1/255 */
                double tol = paths[pi] == UT_PATH_FIXED ? 0.5 / 255 + 1e-6 : 1e-6;
                ut_image *img;
                int x, y;
                o.raster.path = paths[pi];
                o.raster.filter = filters[fi];
                o.raster.supersample = n;
                img = th_render(ctx, scene_text, &o, NULL);
                assert_non_null(img);
                for (y = 28; y <= 32; y++)
                    for (x = 18; x <= 22; x++) {
                        float c[4];
                        double want = share(filters[fi], n, x, 20.6) *
                                      share(filters[fi], n, y, 30.6);
                        ut_image_get(img, x, y, c);
                        if (fabs(c[0] - want) > tol)
                            print_message("path %d filter %d ss %d (%d, %d): %.9g, want %.9g\n",
                                          pi, fi, n, x, y, c[0], want);
                        assert_true(fabs(c[0] - want) <= tol);
                        checked++;
                    }
                ut_image_free(img);
            }
    print_message("%d pixels as the weights say\n", checked);
    ut_context_destroy(ctx);
}

/* The course's numbers themselves: at the corner pixel (20, 30) the 3 x 3 samples inside are
 * the top-left 2 x 2, (1 + 2)^2 / 16 = 0.5625 under tent3 (box: 4/9); under tent5 at 5 x 5
 * the 3 x 3 of (1 2 4)^2 / 100 = 0.49 (box: 9/25). */
static void test_course_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_FLAT };
    ut_image *img;
    float c[4];
    (void)state;
    o.raster.supersample = 3;
    o.raster.filter = UT_FILTER_TENT3;
    img = th_render(ctx, scene_text, &o, NULL);
    ut_image_get(img, 20, 30, c);
    assert_true(fabsf(c[0] - 0.5625f) < 1e-6f);
    ut_image_free(img);
    o.raster.supersample = 5;
    o.raster.filter = UT_FILTER_TENT5;
    img = th_render(ctx, scene_text, &o, NULL);
    ut_image_get(img, 20, 30, c);
    assert_true(fabsf(c[0] - 0.49f) < 1e-6f);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Ray mode weighs its eye rays alike: the quarter-plane lit by a directional light along
 * the view is one colour C inside, so each boundary pixel is C times the weighted share. */
static void test_ray_mode(void **state)
{
    static const ut_filter filters[3] = { UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_TENT5 };
    ut_context *ctx = th_ctx();
    char text[1024];
    int n, fi;
    (void)state;
    snprintf(text, sizeof text, "%slight directional 0 0 -1\n", scene_text);
    for (fi = 0; fi < 3; fi++)
        for (n = 2; n <= 5; n++) {
            ut_render_opts o = { .mode = UT_MODE_RAY };
            float inside[4], c[4];
            ut_image *img;
            int x, y;
            o.raster.filter = filters[fi];
            o.raster.supersample = n;
            img = th_render(ctx, text, &o, NULL);
            assert_non_null(img);
            ut_image_get(img, 10, 10, inside);
            assert_true(inside[0] > 0.1f);
            for (y = 29; y <= 31; y++)
                for (x = 19; x <= 21; x++) {
                    double want = inside[0] * share(filters[fi], n, x, 20.6) *
                                  share(filters[fi], n, y, 30.6);
                    ut_image_get(img, x, y, c);
                    assert_true(fabs(c[0] - want) <= 1e-6);
                }
            ut_image_free(img);
        }
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quarter_plane),
        cmocka_unit_test(test_course_values),
        cmocka_unit_test(test_ray_mode),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
