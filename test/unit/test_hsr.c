/* test/unit/test_hsr.c: the scan-line and Warnock visibility methods (src/render/hsr.c)
 * against the Z-buffer image of the same double-precision geometry (--path ref): every pixel
 * that differs lies within one pixel of an edge (a neighbour in the Z-buffer image has
 * another colour), on the cube, the teapot, interpenetrating triangles, cyclically
 * overlapping bars, coplanar overlaps and long slivers, at 1 and 2 x 2 samples; the images
 * are the same for 1 and 3 threads; the methods keep no Z-buffer. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 "
                          "ortho 64 hither 1 yon 100\n";

/* a triangle in raster x, y (world = x - 32, 32 - y) and world Z, appended to text */
static size_t tri(char *text, size_t len, size_t cap, const char *colour, const double x[3],
                  const double y[3], const double z[3])
{
    static int m;
    return len + (size_t)snprintf(text + len, cap - len, "material t%d color %s\ntriangle %.17g "
                                  "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", m++,
                                  colour, x[0] - 32, 32 - y[0], z[0], x[1] - 32, 32 - y[1], z[1],
                                  x[2] - 32, 32 - y[2], z[2]);
}

/* Three bars along the sides of a triangle, each passing its corners, its depth falling from
 * 1 at its start to -1 at its end: at every corner the next bar's start lies over the last
 * one's end, so each bar is in front of one and behind the other (a cycle, no
 * intersections); then interpenetrating, coplanar and sliver triangles. */
static void mixed_scene(char *text, size_t cap)
{
    static const double P[3][2] = { { 32, 6 }, { 58, 52 }, { 6, 52 } };
    static const char *const col[3] = { "1 0 0", "0 1 0", "0 0 1" };
    size_t len = (size_t)snprintf(text, cap, "%s", cam);
    int i;
    for (i = 0; i < 3; i++) {
        const double *a = P[i], *b = P[(i + 1) % 3];
        double dx = b[0] - a[0], dy = b[1] - a[1], L = sqrt(dx * dx + dy * dy);
        double ux = dx / L, uy = dy / L, nx = -uy * 2.5, ny = ux * 2.5;
        double sx = a[0] - 7 * ux, sy = a[1] - 7 * uy, ex = b[0] + 7 * ux, ey = b[1] + 7 * uy;
        double X1[3] = { sx - nx, ex - nx, ex + nx }, Y1[3] = { sy - ny, ey - ny, ey + ny };
        double X2[3] = { sx - nx, ex + nx, sx + nx }, Y2[3] = { sy - ny, ey + ny, sy + ny };
        double Z1[3] = { 1, -1, -1 }, Z2[3] = { 1, -1, 1 };
        len = tri(text, len, cap, col[i], X1, Y1, Z1);
        len = tri(text, len, cap, col[i], X2, Y2, Z2);
    }
    {
        double X[3] = { 14, 40, 26 }, Y[3] = { 20, 24, 44 }, Z[3] = { 3, -3, 0 };
        double X2[3] = { 18, 46, 30 }, Y2[3] = { 40, 30, 14 }, Z2[3] = { -3, 3, 0.5 };
        /* two coplanar, then two slivers */
        double X3[3] = { 20, 44, 20 }, Y3[3] = { 26, 26, 40 }, Z3[3] = { 0, 0, 0 };
        double X4[3] = { 24, 48, 24 }, Y4[3] = { 28, 28, 42 }, Z4[3] = { 0, 0, 0 };
        double X5[3] = { 1, 63, 1 }, Y5[3] = { 33, 34.5, 33.4 }, Z5[3] = { 4, -4, 4 };
        double X6[3] = { 2, 62.5, 62.5 }, Y6[3] = { 10, 60, 60.6 }, Z6[3] = { -4, 4, 4 };
        len = tri(text, len, cap, "1 1 0", X, Y, Z);
        len = tri(text, len, cap, "0 1 1", X2, Y2, Z2);
        len = tri(text, len, cap, "1 0 1", X3, Y3, Z3);
        len = tri(text, len, cap, "0.5 0.5 1", X4, Y4, Z4);
        len = tri(text, len, cap, "1 0.5 0", X5, Y5, Z5);
        len = tri(text, len, cap, "0.5 1 0.5", X6, Y6, Z6);
    }
}

/* Pixels of img that differ from zb, and of those the ones with no neighbour (3 x 3) of
 * another colour in zb. */
static void compare(const ut_image *img, const ut_image *zb, int *differ, int *interior)
{
    int w = ut_image_width(zb), h = ut_image_height(zb), x, y, dx, dy;
    *differ = *interior = 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float a[4], b[4], c[4];
            bool edge = false;
            ut_image_get(img, x, y, a);
            ut_image_get(zb, x, y, b);
            if (memcmp(a, b, sizeof a) == 0)
                continue;
            (*differ)++;
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++) {
                    if (x + dx < 0 || y + dy < 0 || x + dx >= w || y + dy >= h)
                        continue;
                    ut_image_get(zb, x + dx, y + dy, c);
                    edge |= memcmp(b, c, sizeof b) != 0;
                }
            *interior += !edge;
        }
}

static ut_scene *load_text(ut_context *ctx, const char *text)
{
    ut_scene *sc = NULL;
    assert_int_equal(th_load(ctx, "h.utah", text, &sc), UT_OK);
    return sc;
}

static void test_against_zbuffer(void **state)
{
    static const ut_visibility vis[2] = { UT_VISIBILITY_SCANLINE, UT_VISIBILITY_WARNOCK };
    static char text[8192];
    ut_context *ctx = th_ctx();
    ut_scene *scenes[3];
    static const char *const names[3] = { "cube", "teapot", "bars, crossings, slivers" };
    int s, v, ss, total = 0;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/cube.utah", &scenes[0]), UT_OK);
    assert_int_equal(ut_scene_load(ctx, "scenes/demo.utah", &scenes[1]), UT_OK);
    mixed_scene(text, sizeof text);
    scenes[2] = load_text(ctx, text);
    for (s = 0; s < 3; s++)
        for (ss = 1; ss <= 2; ss++) {
            ut_render_opts o = { .mode = UT_MODE_FLAT, .width = 96, .height = 72 };
            ut_image *zb = th_image(ctx, 96, 72, UT_PIXEL_FORMAT_RGBAF32);
            o.raster.path = UT_PATH_REF;
            o.raster.supersample = ss;
            assert_int_equal(ut_render(ctx, scenes[s], &o, zb, NULL), UT_OK);
            for (v = 0; v < 2; v++) {
                ut_image *img = th_image(ctx, 96, 72, UT_PIXEL_FORMAT_RGBAF32);
                ut_render_stats st;
                int differ, interior;
                o.raster.visibility = vis[v];
                assert_int_equal(ut_render(ctx, scenes[s], &o, img, &st), UT_OK);
                assert_false(st.plan.zbuffer);
                assert_string_equal(st.plan.renderer, v ? "warnock" : "scanline");
                compare(img, zb, &differ, &interior);
                print_message("%-26s ss %d %-8s: %d pixels differ from the Z-buffer, %d away "
                              "from an edge\n", names[s], ss, v ? "warnock" : "scanline", differ,
                              interior);
                assert_int_equal(interior, 0);
                assert_true(differ <= 16);
                total += differ;
                ut_image_free(img);
            }
            o.raster.visibility = UT_VISIBILITY_DEFAULT;
            ut_image_free(zb);
        }
    print_message("%d differing pixels in all\n", total);
    for (s = 0; s < 3; s++)
        ut_scene_free(scenes[s]);
    ut_context_destroy(ctx);
}

/* The same image for 1 and 3 threads (bands are independent). */
static void test_threads(void **state)
{
    static const ut_visibility vis[2] = { UT_VISIBILITY_SCANLINE, UT_VISIBILITY_WARNOCK };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    int v;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/demo.utah", &sc), UT_OK);
    for (v = 0; v < 2; v++) {
        ut_render_opts o = { .mode = UT_MODE_GOURAUD, .threads = 1 };
        ut_image *a = th_image(ctx, 80, 60, UT_PIXEL_FORMAT_RGBAF32);
        ut_image *b = th_image(ctx, 80, 60, UT_PIXEL_FORMAT_RGBAF32);
        o.raster.visibility = vis[v];
        assert_int_equal(ut_render(ctx, sc, &o, a, NULL), UT_OK);
        o.threads = 3;
        assert_int_equal(ut_render(ctx, sc, &o, b, NULL), UT_OK);
        assert_memory_equal(ut_image_data(a), ut_image_data(b), 80 * 60 * 4 * sizeof(float));
        ut_image_free(a);
        ut_image_free(b);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* What they do not draw is refused, naming the method. */
static void test_refused(void **state)
{
    static const ut_render_opts bad[] = {
        { .mode = UT_MODE_WIRE, .raster.visibility = UT_VISIBILITY_SCANLINE },
        { .mode = UT_MODE_FLAT, .raster.visibility = UT_VISIBILITY_WARNOCK,
          .raster.path = UT_PATH_FIXED },
        { .mode = UT_MODE_FLAT, .raster.visibility = UT_VISIBILITY_SCANLINE,
          .fb.format = UT_FB_FORMAT_RGB555 },
    };
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_text(ctx, "triangle 0 0 0 1 0 0 0 1 0\n");
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(ut_render(ctx, sc, &bad[i], img, NULL), UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "scanline and warnock"));
    }
    ut_scene_free(sc);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_zbuffer),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
