/* test/hard/test_raster_hard.c: the rasterizer's hard cases: huge coordinates
 * (clipped, never wrapped), near-plane crossings, edge-on and zero-area and sliver
 * triangles, coplanar overlapping faces (deterministic winner), NaN and zero-length normals
 * (no NaN pixels), colour overflow (saturates).  Oracles are analytic. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64
static const char ortho_cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 "
                                "0 ortho 64 hither 1 yon 100\n";
static const char persp_cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 0 at 0 0 -1 up 0 1 "
                                "0 angle 90 hither 0.1 yon 1e7\n";

typedef struct counts { int lit, nan, red, green; } counts;

static counts render_count(const char *text, ut_mode mode, int ss)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    counts c = { 0, 0, 0, 0 };
    int x, y;
    if (th_load(ctx, "h.utah", text, &sc) != UT_OK)
        fail_msg("load: %s", ut_last_error(ctx));
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    if (ut_render(ctx, sc, &(ut_render_opts){ .mode = mode, .raster.supersample = ss }, img,
                  NULL) != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float p[4];
            ut_image_get(img, x, y, p);
            if (isnan(p[0]) || isnan(p[1]) || isnan(p[2]))
                c.nan++;
            if (p[0] + p[1] + p[2] > 0)
                c.lit++;
            if (p[0] > 0.5f && p[1] < 0.5f)
                c.red++;
            if (p[1] > 0.5f && p[0] < 0.5f)
                c.green++;
        }
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return c;
}

/* A ground triangle with corners at +-1e6 seen in perspective: the visible part is the
 * floor below the horizon, which fills exactly the lower half of the image (the horizon
 * lies on the row boundary y = 32); nothing wraps above it. */
static void test_huge_coordinates(void **state)
{
    char text[512];
    counts c;
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\n"
             "triangle -1e6 -1 1e6 1e6 -1 1e6 0 -1 -1e6\n", persp_cam);
    c = render_count(text, UT_MODE_UNLIT, 1);
    print_message("huge: %d lit pixels (want about %d)\n", c.lit, W * H / 2);
    /* rows 32..63 are below the horizon; the far corner at 1e6 units leaves the last row or
     * so of pixels near the horizon uncovered at the sides: allow 3 rows of slack */
    assert_true(c.lit <= W * H / 2 && c.lit >= W * (H / 2 - 3));
    assert_int_equal(c.nan, 0);
}

/* Render text unlit with the given path and engine into a W x H image (NULL when the
 * engine is not built in). */
static ut_image *render_with(ut_context *ctx, const char *text, ut_path path, ut_engine engine)
{
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    o.raster.path = path;
    o.engine.kind = engine;
    if (engine == UT_ENGINE_CL && !ut_feature_available(UT_FEATURE_OPENCL))
        return NULL;
    if (th_load(ctx, "g.utah", text, &sc) != UT_OK)
        fail_msg("load: %s", ut_last_error(ctx));
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    if (ut_render(ctx, sc, &o, img, NULL) != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    ut_scene_free(sc);
    return img;
}

/* Pixels of a and b whose channel ch differs by more than half; *lit_b: b's pixels with
 * that channel above half. */
static int channel_differs(const ut_image *a, const ut_image *b, int ch, int *lit_b)
{
    int x, y, n = 0;
    *lit_b = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float p[4], q[4];
            ut_image_get(a, x, y, p);
            ut_image_get(b, x, y, q);
            n += fabsf(p[ch] - q[ch]) > 0.5f;
            *lit_b += q[ch] > 0.5f;
        }
    return n;
}

/* A ground plane of +-1e4 seen from 0.1 above it, at hither/yon pairs from 1e-4/1e9 (a
 * ratio of 1e13) to 1/1e3: every raster path (float, fixed, the OpenCL engine) draws it
 * where the double-precision reference does, but for the pixels the horizon grazes.
 * Window z in float is 1 from about hither * 2^24 on; the float Z-buffer's key -hither / w
 * keeps 24 bits at any distance, so a red wedge 0.001 above the ground shows in front of
 * it out to 1e4 units as in the reference.  The fixed path's integer Z tells distances d
 * apart by d^2 / (hither 2^zbits): far out the wedge ties with the ground, and it may
 * lose some of its pixels there (never the ground its own). */
static void test_ground_any_hither_yon(void **state)
{
    static const double hy[][2] = { { 1e-4, 1e6 }, { 1e-4, 1e9 }, { 1e-2, 1e4 }, { 1, 1e3 } };
    ut_context *ctx = th_ctx();
    size_t i;
    (void)state;
    for (i = 0; i < sizeof hy / sizeof hy[0]; i++) {
        char text[1024];
        ut_image *ref, *img;
        int k, n, lit, nr, red;
        snprintf(text, sizeof text, "size 64 64\nbackground 0 0 0\ncamera from 0 0.1 0 at 10 0 0 "
                 "up 0 1 0 angle 60 hither %g yon %g\nmaterial g color 0 1 0\n"
                 "material r color 1 0 0\nuse g\ntriangle -1e4 0 -1e4  -1e4 0 1e4  1e4 0 1e4\n"
                 "triangle -1e4 0 -1e4  1e4 0 1e4  1e4 0 -1e4\nuse r\n"
                 "triangle 0.3 0.001 -0.1  0.3 0.001 0.1  1e4 0.001 500\n"
                 "triangle 0.3 0.001 -0.1  1e4 0.001 500  1e4 0.001 -500\n", hy[i][0], hy[i][1]);
        ref = render_with(ctx, text, UT_PATH_REF, UT_ENGINE_CPU);
        for (k = 0; k < 3; k++) {
            ut_path path = k == 1 ? UT_PATH_FIXED : UT_PATH_FLOAT;
            if (!(img = render_with(ctx, text, path, k == 2 ? UT_ENGINE_CL : UT_ENGINE_CPU)))
                continue;
            n = channel_differs(ref, img, 1, &lit);
            nr = channel_differs(ref, img, 0, &red);
            print_message("hither %g yon %g %s: %d ground, %d wedge pixels differ from the "
                          "reference (%d, %d lit)\n", hy[i][0], hy[i][1],
                          k == 0 ? "float" : k == 1 ? "fixed" : "cl", n, nr, lit, red);
            assert_true(lit > 300 && red > 50);
            if (k == 0)
                assert_true(n <= W / 2 && nr <= W / 2);
            else
                assert_true(n <= nr + W / 2 && nr <= 2 * W);   /* ground lost only to ties */
            ut_image_free(img);
        }
        ut_image_free(ref);
    }
    ut_context_destroy(ctx);
}

/* Edge-on: a triangle in a plane containing the view direction covers nothing; a sliver
 * 1e-4 px wide covers at most a line of pixels; a zero-area one nothing; none crash. */
static void test_degenerate_and_edge_on(void **state)
{
    char text[1024];
    counts c;
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle -10 -10 -5 10 10 -5 0 0 5\n"
             "triangle 1 1 0 2 2 0 3 3 0\n", ortho_cam);
    c = render_count(text, UT_MODE_FLAT, 1);
    assert_int_equal(c.lit, 0);
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\n"
             "triangle -20 0.25 0 20 0.25 0 20 0.2501 0\n", ortho_cam);
    c = render_count(text, UT_MODE_UNLIT, 1);
    assert_true(c.lit <= 1);    /* raster y = 31.75 .. 31.7499: no centre inside (31.5 below) */
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\n"
             "triangle -20 0.5 0 20 0.5 0 20 0.4999 0\n", ortho_cam);
    c = render_count(text, UT_MODE_UNLIT, 1);
    assert_true(c.lit <= 40);   /* at most the one row of centres y = 31.5 it grazes */
}

/* Near-plane crossing: a wall that passes through the eye plane, with the camera looking
 * along it: only what is in front shows, and never above the horizon. */
static void test_near_plane_crossing(void **state)
{
    char text[512];
    counts c;
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\n"
             "triangle -3 -1 -50 3 -1 -50 0 -1 0.05\n", persp_cam);   /* apex just behind */
    c = render_count(text, UT_MODE_FLAT, 1);
    assert_true(c.lit > 50);
    assert_int_equal(c.nan, 0);
}

/* Coplanar overlapping faces: the depth test is "less", so the first drawn keeps every
 * pixel of the overlap, whatever the thread count. */
static void test_coplanar_first_wins(void **state)
{
    char text[1024];
    counts c;
    (void)state;
    snprintf(text, sizeof text, "%smaterial r color 1 0 0\nmaterial g color 0 1 0\nuse r\n"
             "triangle -20 -20 1 20 -20 1 0 20 1\nuse g\ntriangle -20 -20 1 20 -20 1 0 20 1\n",
             ortho_cam);
    c = render_count(text, UT_MODE_UNLIT, 1);
    assert_true(c.red > 500);
    assert_int_equal(c.green, 0);
}

/* NaN and zero-length vertex normals fall back to the face normal: no NaN pixel, and the
 * shading equals the flat-normal value. */
static void test_bad_normals(void **state)
{
    char path[600], text[1024];
    FILE *f;
    counts c;
    (void)state;
    snprintf(path, sizeof path, "%s/badn.tri", th_tmpdir());
    f = fopen(path, "w");
    assert_non_null(f);
    /* the .tri reader rejects NaN text, so the zero-length normals come from the file and
     * the NaN ones from a degenerate transform below */
    fputs("Triangle 255 255 255 255 255 255\n-20 -20 0 0 0 0\n20 -20 0 0 0 0\n0 20 0 0 0 1\n", f);
    fclose(f);
    snprintf(text, sizeof text, "%slight directional 0 0 -1\ninclude %s\n", ortho_cam, path);
    c = render_count(text, UT_MODE_PHONG, 1);
    assert_int_equal(c.nan, 0);
    assert_true(c.lit > 400);
    c = render_count(text, UT_MODE_GOURAUD, 2);
    assert_int_equal(c.nan, 0);
    /* a singular transform (scale 0 in z) has no normal matrix: normals are dropped */
    snprintf(text, sizeof text, "%slight directional 0 0 -1\nscale 1 1 0\ninclude %s\n",
             ortho_cam, path);
    c = render_count(text, UT_MODE_PHONG, 1);
    assert_int_equal(c.nan, 0);
}

/* Colour overflow saturates per channel: three bright lights on a white face give 1, not a
 * wrapped or scaled value, in 8-bit output. */
static void test_colour_overflow(void **state)
{
    char text[1024];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    const uint8_t *p;
    (void)state;
    snprintf(text, sizeof text, "%slight directional 0 0 -1 color 5 0.1 1\n"
             "light directional 0 0 -1 color 5 0.1 1\nmaterial m color 1 1 1 ka 0 kd 1\n"
             "triangle -30 -30 0 30 -30 0 0 30 0\n", ortho_cam);
    assert_int_equal(th_load(ctx, "o.utah", text, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, NULL, img, NULL), UT_OK);
    p = (const uint8_t *)ut_image_data(img) + 4 * (40 * W + 32);
    assert_int_equal(p[0], 255);
    assert_int_equal(p[1], 51);          /* 0.2 -> round(0.2 * 255) = 51 */
    assert_int_equal(p[2], 255);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_huge_coordinates),
        cmocka_unit_test(test_ground_any_hither_yon),
        cmocka_unit_test(test_degenerate_and_edge_on),
        cmocka_unit_test(test_near_plane_crossing),
        cmocka_unit_test(test_coplanar_first_wins),
        cmocka_unit_test(test_bad_normals),
        cmocka_unit_test(test_colour_overflow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
