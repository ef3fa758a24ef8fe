/* test/unit/test_render_basic.c: the unlit/flat Z-buffer float path against analytic
 * oracles: exact coverage under an orthographic camera (1 world unit = 1 pixel), the depth
 * test, flat lighting values, clipping behind the eye, background, thread determinism. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64

/* Orthographic camera on +z looking at the origin, view height 64: raster x = X + 32,
 * raster y = 32 - Y. */
static const char ortho_cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 "
                                "0 ortho 64 hither 1 yon 100\n";

static void test_coverage_exact(void **state)
{
    ut_context *ctx = th_ctx();
    /* world vertices; raster = (X + 32, 32 - Y) */
    double X[3] = { -20.3, 25.1, 3.77 }, Y[3] = { -17.9, -5.2, 22.6 };
    double rx[3], ry[3], mind = 1e9;
    char text[512];
    ut_image *img;
    int x, y, k, mismatches = 0, covered = 0;
    (void)state;
    for (k = 0; k < 3; k++) {
        rx[k] = X[k] + 32;
        ry[k] = 32 - Y[k];
    }
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle %g %g 0 %g %g 0 %g %g 0\n",
             ortho_cam, X[0], Y[0], X[1], Y[1], X[2], Y[2]);
    img = th_render(ctx, text, &(ut_render_opts){ .mode = UT_MODE_UNLIT }, NULL);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float c[4];
            bool want = th_inside_topleft(rx, ry, x + 0.5, y + 0.5, NULL), got;
            ut_image_get(img, x, y, c);
            got = c[0] > 0.5f;
            covered += got;
            mismatches += want != got;
            /* distance of this centre to the nearest edge line (to show the test is sharp) */
            for (k = 0; k < 3; k++) {
                int a = k, b = (k + 1) % 3;
                double ex = rx[b] - rx[a], ey = ry[b] - ry[a];
                double d = fabs(ex * (y + 0.5 - ry[a]) - ey * (x + 0.5 - rx[a])) /
                           sqrt(ex * ex + ey * ey);
                if (d < mind)
                    mind = d;
            }
        }
    print_message("coverage: %d pixels, %d mismatches, nearest centre %.4f px from an edge\n",
                  covered, mismatches, mind);
    assert_true(covered > 500);
    assert_int_equal(mismatches, 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Two overlapping squares at different depths: the nearer wins whatever the order. */
static void test_depth_order(void **state)
{
    ut_context *ctx = th_ctx();
    const char *near_sq =
        "use near\ntriangle -10 -10 2 10 -10 2 10 10 2\ntriangle -10 -10 2 10 10 2 -10 10 2\n";
    const char *far_sq =
        "use far\ntriangle -5 -5 -3 25 -5 -3 25 25 -3\ntriangle -5 -5 -3 25 25 -3 -5 25 -3\n";
    char a[1024], b[1024];
    ut_image *ia, *ib;
    ut_diff d;
    float c[4];
    (void)state;
    snprintf(a, sizeof a, "%smaterial near color 1 0 0\nmaterial far color 0 1 0\n%s%s", ortho_cam,
             near_sq, far_sq);
    snprintf(b, sizeof b, "%smaterial near color 1 0 0\nmaterial far color 0 1 0\n%s%s", ortho_cam,
             far_sq, near_sq);
    ia = th_render(ctx, a, &(ut_render_opts){ .mode = UT_MODE_UNLIT }, NULL);
    ib = th_render(ctx, b, &(ut_render_opts){ .mode = UT_MODE_UNLIT }, NULL);
    assert_int_equal(ut_image_diff(ia, ib, &d), UT_OK);
    assert_true(d.max_abs_all == 0);
    ut_image_get(ia, 32 + 2, 32 - 2, c);    /* world (2, 2): both squares, near is red */
    assert_true(c[0] == 1 && c[1] == 0);
    ut_image_get(ia, 32 + 20, 32 - 20, c);  /* world (20, 20): only the far one */
    assert_true(c[0] == 0 && c[1] == 1);
    ut_image_free(ia);
    ut_image_free(ib);
    ut_context_destroy(ctx);
}

/* Flat shading of a plane facing +z: I = Ia ka C + kd C (N.L) with a directional light. */
static void test_flat_lighting(void **state)
{
    ut_context *ctx = th_ctx();
    char text[1024];
    ut_image *img;
    float c[4];
    double ndl = cos(60 * 3.14159265358979323846 / 180), want_r;
    (void)state;
    /* light travels along -z tilted 60 degrees towards -x: N.L = cos 60 = 0.5 */
    snprintf(text, sizeof text,
             "%sambient 0.5\nlight directional %.17g 0 %.17g color 1 1 1\n"
             "material m color 0.8 0.4 0.2 ka 0.2 kd 0.7 ks 0\n"
             "triangle -30 -30 0 30 -30 0 30 30 0\n",
             ortho_cam, -sin(60 * 3.14159265358979323846 / 180), -ndl);
    img = th_render(ctx, text, &(ut_render_opts){ .mode = UT_MODE_FLAT }, NULL);
    ut_image_get(img, 50, 40, c);
    want_r = 0.5 * 0.2 * 0.8 + 0.7 * 0.8 * ndl;
    print_message("flat: got %.6f %.6f %.6f, want %.6f\n", c[0], c[1], c[2], want_r);
    assert_true(fabs(c[0] - want_r) < 1e-5);
    assert_true(fabs(c[1] - want_r / 2) < 1e-5);
    assert_true(fabs(c[2] - want_r / 4) < 1e-5);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* A ground plane below a perspective camera, with corners behind the eye: what shows is
 * below the horizon only (a triangle crossing w = 0 must not come back mirrored above it),
 * and a triangle wholly behind the eye draws nothing. */
static void test_clip_behind_eye(void **state)
{
    ut_context *ctx = th_ctx();
    const char *cam = "size 64 64\nbackground 0 0 0\ncamera from 0 0 0 at 0 0 -1 up 0 1 0 angle 90 "
                      "hither 0.1 yon 1000\nmaterial m color 1 1 1\n";
    char text[1024];
    ut_image *img;
    int x, y, below = 0, above = 0;
    (void)state;
    snprintf(text, sizeof text, "%striangle -5 -1 -10 5 -1 -10 0 -1 30\n", cam);
    img = th_render(ctx, text, &(ut_render_opts){ .mode = UT_MODE_UNLIT }, NULL);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float c[4];
            ut_image_get(img, x, y, c);
            if (c[0] > 0.5f && y >= H / 2)
                below++;
            else if (c[0] > 0.5f)
                above++;
        }
    print_message("behind-eye: %d pixels below the horizon, %d above\n", below, above);
    assert_true(below > 100);
    assert_int_equal(above, 0);
    ut_image_free(img);
    snprintf(text, sizeof text, "%striangle -5 -1 10 5 -1 10 0 3 30\n", cam);
    img = th_render(ctx, text, &(ut_render_opts){ .mode = UT_MODE_UNLIT }, NULL);
    for (y = 0, above = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float c[4];
            ut_image_get(img, x, y, c);
            above += c[0] > 0.5f;
        }
    assert_int_equal(above, 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

static void test_background_default(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img;
    uint8_t *p;
    ut_image *img8 = NULL;
    (void)state;
    img = th_render(ctx, "size 8 4\ncamera from 0 0 5 at 0 0 0\n", NULL, NULL);
    assert_int_equal(ut_image_width(img), 8);
    assert_int_equal(ut_image_height(img), 4);
    assert_int_equal(ut_image_convert(img, UT_PIXEL_FORMAT_RGBA8, &img8), UT_OK);
    p = ut_image_data(img8);
    assert_int_equal(p[0], 20);
    assert_int_equal(p[1], 92);
    assert_int_equal(p[2], 192);
    ut_image_free(img8);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* The same image for 1 and 2 threads (bands are owned by one thread each). */
static void test_threads_deterministic(void **state)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    ut_scene *sc = NULL;
    ut_image *a = NULL, *b = NULL;
    ut_diff df;
    (void)state;
    memset(&d, 0, sizeof d);
    d.threads = 2;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_int_equal(ut_scene_load(ctx, "scenes/demo.utah", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 160, 120, UT_PIXEL_FORMAT_RGBAF32, &a), UT_OK);
    assert_int_equal(ut_image_create(ctx, 160, 120, UT_PIXEL_FORMAT_RGBAF32, &b), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .threads = 1 }, a, NULL), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .threads = 2 }, b, NULL), UT_OK);
    assert_int_equal(ut_image_diff(a, b, &df), UT_OK);
    assert_true(df.max_abs_all == 0);
    ut_image_free(a);
    ut_image_free(b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Curves are lines of wire and hidden modes: the other modes draw none of them, whatever the
 * thread count and number path (a scene of a triangle and a curve across it renders as the
 * triangle alone, at 1 and 2 threads, on the float and the fixed paths), and say so in
 * stats.warning; a scene of curves alone is refused in them; wire draws them. */
static void test_curves_only_in_line_modes(void **state)
{
    static const char text[] = "size 48 32\nbackground 0 0 0\n"
                               "camera from 0 0 10 at 0 0 0 up 0 1 0 ortho 32 hither 1 yon 100\n"
                               "triangle -10 -10 0 10 -10 0 0 10 0\n"
                               "bezier -20 0 1 -5 12 1 5 -12 1 20 0 1\n";
    static const char plain[] = "size 48 32\nbackground 0 0 0\n"
                                "camera from 0 0 10 at 0 0 0 up 0 1 0 ortho 32 hither 1 yon 100\n"
                                "triangle -10 -10 0 10 -10 0 0 10 0\n";
    static const ut_path paths[2] = { UT_PATH_FLOAT, UT_PATH_FIXED };
    static const ut_mode modes[3] = { UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD };
    ut_context *ctx = NULL;
    ut_context_desc d;
    int p, m, t;
    (void)state;
    memset(&d, 0, sizeof d);
    d.threads = 2;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    for (p = 0; p < 2; p++)
        for (m = 0; m < 3; m++)
            for (t = 1; t <= 2; t++) {
                ut_render_opts o;
                ut_image *a, *b;
                ut_diff df;
                memset(&o, 0, sizeof o);
                o.mode = modes[m];
                o.threads = t;
                o.raster.path = paths[p];
                a = th_render(ctx, text, &o, NULL);
                b = th_render(ctx, plain, &o, NULL);
                assert_int_equal(ut_image_diff(a, b, &df), UT_OK);
                assert_true(df.max_abs_all == 0);
                ut_image_free(a);
                ut_image_free(b);
            }
    {
        ut_render_opts o;
        ut_image *a, *b;
        ut_diff df;
        memset(&o, 0, sizeof o);
        o.mode = UT_MODE_WIRE;
        a = th_render(ctx, text, &o, NULL);
        b = th_render(ctx, plain, &o, NULL);
        assert_int_equal(ut_image_diff(a, b, &df), UT_OK);
        assert_true(df.max_abs_all > 0.5);      /* the curve's lines are drawn */
        ut_image_free(a);
        ut_image_free(b);
    }
    {   /* said, not silent: a filled mode warns that it left the curve out, and refuses a
         * scene of curves alone */
        ut_render_opts o;
        ut_render_stats st;
        ut_render_plan pl;
        ut_scene *sc = NULL;
        ut_image *a;
        memset(&o, 0, sizeof o);
        o.mode = UT_MODE_FLAT;
        a = th_render(ctx, text, &o, &st);
        assert_non_null(st.warning);
        assert_non_null(strstr(st.warning, "curves"));
        ut_image_free(a);
        assert_int_equal(th_load(ctx, "c.utah", "bezier -20 0 1 -5 12 1 5 -12 1 20 0 1\n", &sc),
                         UT_OK);
        assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &pl), UT_OK);
        assert_false(pl.supported);
        assert_non_null(strstr(pl.why_unsupported, "only curves"));
        o.mode = UT_MODE_WIRE;
        assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &pl), UT_OK);
        assert_true(pl.supported);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

static void test_unsupported_modes(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    float c[4];
    (void)state;
    assert_int_equal(th_load(ctx, "t.utah", "triangle 0 0 0 1 0 0 0 1 0\n", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 4, 4, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    memset(&o, 0, sizeof o);
    o.engine.kind = UT_ENGINE_CL;         /* lines do not go to the kernels (or no OpenCL at all) */
    o.mode = UT_MODE_WIRE;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED);
    assert_non_null(strstr(ut_last_error(ctx), "OpenCL") ? strstr(ut_last_error(ctx), "OpenCL")
                                                          : strstr(ut_last_error(ctx), "wire"));
    ut_image_get(img, 0, 0, c);
    assert_true(c[0] == 0 && c[3] == 0);        /* left untouched */
    o.engine.kind = UT_ENGINE_DEFAULT;
    o.mode = UT_MODE_FLAT;
    o.fixed.subpixel_bits = 9;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_RANGE);
    assert_non_null(strstr(ut_last_error(ctx), "subpixel_bits"));
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A triangle without vertex normals is shaded with its face normal turned to the viewer,
 * whichever side is seen: from behind, Gouraud and Phong give the colour flat mode gives
 * (the face is flat, the light is the headlight along the view), and the colour seen from
 * the front; on the float and the reference paths.  (The corner normal used to be turned a
 * second time, so a back face without normals was lit from behind: ambient only.) */
static void test_back_face_without_normals(void **state)
{
    static const char fmt[] =
        "size 64 64\nbackground 0 0 0\ncamera from 0 0 %d at 0 0 0 up 0 1 0 ortho 64 "
        "hither 1 yon 100\nmaterial m color 0.8 0.6 0.4 ka 0.3 kd 0.7 ks 0.4 shine 8\n"
        "triangle -20 -15 0 20 -15 0 0 18 0\n";
    static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    static const ut_path paths[2] = { UT_PATH_FLOAT, UT_PATH_REF };
    int p, m, side;
    (void)state;
    for (p = 0; p < 2; p++) {
        float want[4] = { 0, 0, 0, 0 };
        for (side = 0; side < 2; side++)
            for (m = 0; m < 3; m++) {
                ut_context *ctx = th_ctx();
                char text[512];
                ut_render_opts o = { 0 };
                ut_image *img;
                float c[4];
                int k;
                snprintf(text, sizeof text, fmt, side ? -10 : 10);
                o.mode = modes[m];
                o.raster.path = paths[p];
                img = th_render(ctx, text, &o, NULL);
                ut_image_get(img, 32, 32, c);
                if (side == 0 && m == 0)
                    memcpy(want, c, sizeof want);
                for (k = 0; k < 3; k++)
                    if (fabsf(c[k] - want[k]) > 1e-5f)
                        fail_msg("%s path, %s seen from the %s: channel %d is %g, the front's "
                                 "flat colour is %g", p ? "ref" : "float",
                                 ut_mode_name(o.mode), side ? "back" : "front", k, c[k],
                                 want[k]);
                ut_image_free(img);
                ut_context_destroy(ctx);
            }
        assert_true(want[0] > 0.5f);        /* lit, not ambient only (0.3 x 0.8) */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coverage_exact),
        cmocka_unit_test(test_depth_order),
        cmocka_unit_test(test_flat_lighting),
        cmocka_unit_test(test_clip_behind_eye),
        cmocka_unit_test(test_background_default),
        cmocka_unit_test(test_threads_deterministic),
        cmocka_unit_test(test_curves_only_in_line_modes),
        cmocka_unit_test(test_unsupported_modes),
        cmocka_unit_test(test_back_face_without_normals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
