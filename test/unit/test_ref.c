/* test/unit/test_ref.c: the reference path (--path ref, src/render/ref.c) against analytic
 * oracles under an orthographic camera (1 world unit = 1 pixel: raster x = X + 32, raster
 * y = 32 - Y): exact coverage with centres on edges, flat, gouraud and phong values, clipping
 * behind the eye, supersampling; then the float path measured against it on the teapot. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64
static const char ortho_cam[] = "size 64 64\nbackground 0 0 0\n"
                                "camera from 0 0 10 at 0 0 0 up 0 1 0 ortho 64 hither 1 yon 100\n";

/* Render .utah text on the reference path. */
static ut_image *render_text(ut_context *ctx, const char *text, ut_render_opts o)
{
    o.raster.path = UT_PATH_REF;
    return th_render(ctx, text, &o, NULL);
}

/* A triangle whose edges run through pixel centres (a vertical, a horizontal and a diagonal
 * edge), and one in general position: coverage equals the oracle at every pixel. */
static void test_coverage_exact(void **state)
{
    static const double tris[2][6] = { { -21.5, 26.5, -1.5, 26.5, -21.5, 6.5 },
                                       { -20.25, -17.75, 25.0, -5.25, 3.75, 22.5 } };
    ut_context *ctx = th_ctx();
    int t;
    (void)state;
    for (t = 0; t < 2; t++) {
        const double *v = tris[t];
        double rx[3], ry[3];
        char text[512];
        ut_image *img;
        int x, y, k, bad = 0, covered = 0, on = 0;
        for (k = 0; k < 3; k++) {
            rx[k] = v[2 * k] + 32;
            ry[k] = 32 - v[2 * k + 1];
        }
        snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle %.17g %.17g 0 %.17g "
                 "%.17g 0 %.17g %.17g 0\n", ortho_cam, v[0], v[1], v[2], v[3], v[4], v[5]);
        img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_UNLIT });
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                float c[4];
                bool want = th_inside_topleft(rx, ry, x + 0.5, y + 0.5, &on);
                ut_image_get(img, x, y, c);
                covered += c[0] > 0.5f;
                bad += want != (c[0] > 0.5f);
            }
        print_message("ref coverage %d: %d pixels, %d centres on an edge, %d mismatches\n", t,
                      covered, on, bad);
        assert_true(covered > 150);
        assert_true(t == 1 || on > 40);
        assert_int_equal(bad, 0);
        ut_image_free(img);
    }
    ut_context_destroy(ctx);
}

/* Flat: I = Ia ka C + kd C (N . L) with a directional light at 60 degrees. */
static void test_flat_value(void **state)
{
    ut_context *ctx = th_ctx();
    const double pi = 3.14159265358979323846, ndl = cos(60 * pi / 180);
    double want = 0.5 * 0.2 * 0.8 + 0.7 * 0.8 * ndl;
    char text[1024];
    ut_image *img;
    float c[4];
    (void)state;
    snprintf(text, sizeof text, "%sambient 0.5\nlight directional %.17g 0 %.17g color 1 1 1\n"
             "material m color 0.8 0.4 0.2 ka 0.2 kd 0.7 ks 0\ntriangle -30 -30 0 30 -30 0 "
             "30 30 0\n", ortho_cam, -sin(60 * pi / 180), -ndl);
    img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_FLAT });
    ut_image_get(img, 50, 40, c);
    print_message("ref flat: %.9f, want %.9f\n", c[0], want);
    assert_true(fabs(c[0] - want) < 1e-7);
    assert_true(fabs(c[1] - want / 2) < 1e-7);
    assert_true(fabs(c[2] - want / 4) < 1e-7);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Gouraud: the screen-linear blend of the vertex colours kd C (N_k . L) at every centre. */
static void test_gouraud_planes(void **state)
{
    ut_context *ctx = th_ctx();
    const double X[3] = { -25, 27, 2 }, Y[3] = { -20, -15, 26 };
    const double N[3][3] = { { 0, 0, 1 }, { 0.6, 0, 0.8 }, { 0, -0.8, 0.6 } };
    char text[1024], path[600];
    ut_image *img;
    FILE *f;
    int x, y, n = 0;
    double worst = 0;
    (void)state;
    snprintf(path, sizeof path, "%s/ref_g.obj", th_tmpdir());
    f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "v %g %g 0\nv %g %g 0\nv %g %g 0\nvn %g %g %g\nvn %g %g %g\nvn %g %g %g\n"
            "f 1//1 2//2 3//3\n", X[0], Y[0], X[1], Y[1], X[2], Y[2], N[0][0], N[0][1], N[0][2],
            N[1][0], N[1][1], N[1][2], N[2][0], N[2][1], N[2][2]);
    fclose(f);
    snprintf(text, sizeof text, "%slight directional 0 0 -1\nmaterial m color 1 0.5 0.25 ka 0 "
             "kd 0.8 ks 0\ninclude %s\n", ortho_cam, path);
    img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_GOURAUD });
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5);
            double d = (Y[1] - Y[2]) * (X[0] - X[2]) + (X[2] - X[1]) * (Y[0] - Y[2]);
            double l0 = ((Y[1] - Y[2]) * (px - X[2]) + (X[2] - X[1]) * (py - Y[2])) / d;
            double l1 = ((Y[2] - Y[0]) * (px - X[2]) + (X[0] - X[2]) * (py - Y[2])) / d;
            double l2 = 1 - l0 - l1, want = 0.8 * (l0 * N[0][2] + l1 * N[1][2] + l2 * N[2][2]);
            float c[4];
            if (l0 < 0.01 || l1 < 0.01 || l2 < 0.01)
                continue;
            ut_image_get(img, x, y, c);
            worst = fmax(worst, fabs(c[0] - want));
            worst = fmax(worst, fabs(c[1] - want / 2));
            n++;
        }
    print_message("ref gouraud: %d pixels, worst error %.2e\n", n, worst);
    assert_true(n > 400);
    assert_true(worst < 2e-7);   /* the float output's rounding */
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Phong: kd C (N . L(p)) at each pixel centre's world point, a point light 3 above. */
static void test_phong_per_pixel(void **state)
{
    ut_context *ctx = th_ctx();
    char text[512];
    ut_image *img;
    int x, y;
    double worst = 0;
    (void)state;
    snprintf(text, sizeof text, "%slight point 4 -3 3\nmaterial m color 1 1 1 ka 0 kd 1 ks 0\n"
             "triangle -32 -32 0 32 -32 0 32 32 0\ntriangle -32 -32 0 32 32 0 -32 32 0\n",
             ortho_cam);
    img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_PHONG });
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5), lx = 4 - px, ly = -3 - py;
            double want = 3 / sqrt(lx * lx + ly * ly + 9);
            float c[4];
            ut_image_get(img, x, y, c);
            worst = fmax(worst, fabs(c[0] - want));
        }
    print_message("ref phong: worst error %.2e\n", worst);
    assert_true(worst < 2e-7);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* A ground plane crossing w = 0 shows below the horizon only; one behind the eye not at all. */
static void test_clip_behind_eye(void **state)
{
    ut_context *ctx = th_ctx();
    static const char cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 0 at 0 0 -1 up 0 1 "
                              "0 angle 90 hither 0.1 yon 1000\nmaterial m color 1 1 1\n";
    static const char *const tri[2] = { "triangle -5 -1 -10 5 -1 -10 0 -1 30\n",
                                        "triangle -5 -1 10 5 -1 10 0 3 30\n" };
    int t;
    (void)state;
    for (t = 0; t < 2; t++) {
        char text[1024];
        ut_image *img;
        int x, y, below = 0, above = 0;
        snprintf(text, sizeof text, "%s%s", cam, tri[t]);
        img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_UNLIT });
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                float c[4];
                ut_image_get(img, x, y, c);
                if (c[0] > 0.5f)
                    *(y >= H / 2 ? &below : &above) += 1;
            }
        print_message("ref behind-eye %d: %d below the horizon, %d above\n", t, below, above);
        assert_int_equal(above, 0);
        assert_true(t == 1 ? below == 0 : below > 100);
        ut_image_free(img);
    }
    ut_context_destroy(ctx);
}

/* 4 x 4 samples: a pixel a quarter covered is 0.25 (box), blur3 blends its neighbours. */
static void test_supersampling(void **state)
{
    ut_context *ctx = th_ctx();
    char text[512];
    ut_image *img;
    float c[4];
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle -40 -60 0 -11.75 -60 0 "
             "-11.75 60 0\ntriangle -40 -60 0 -11.75 60 0 -40 60 0\n", ortho_cam);
    img =
        render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_UNLIT, .raster.supersample = 4 });
    ut_image_get(img, 20, 30, c);
    assert_true(c[0] == 0.25f);
    ut_image_get(img, 19, 30, c);
    assert_true(c[0] == 1.0f);
    ut_image_free(img);
    img = render_text(ctx, text, (ut_render_opts){ .mode = UT_MODE_UNLIT, .raster.supersample = 4,
                                                   .raster.filter = UT_FILTER_BLUR3 });
    ut_image_get(img, 20, 30, c);
    assert_true(fabsf(c[0] - 0.375f) < 1e-7f);
    ut_image_get(img, 21, 30, c);
    assert_true(fabsf(c[0] - 0.0625f) < 1e-7f);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Modes and options the reference path does not draw are refused, naming the path. */
static void test_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    static const ut_render_opts bad[] = {
        { .mode = UT_MODE_WIRE, .raster.path = UT_PATH_REF },
        { .mode = UT_MODE_FLAT,
          .raster.visibility = UT_VISIBILITY_PAINTER,
          .raster.path = UT_PATH_REF },
        { .mode = UT_MODE_FLAT, .fb.format = UT_FB_FORMAT_RGB555, .raster.path = UT_PATH_REF },
        { .mode = UT_MODE_FLAT, .fb.hw = UT_HW_TMS34020, .raster.path = UT_PATH_REF },
    };
    size_t i;
    (void)state;
    assert_int_equal(th_load(ctx, "x.utah", ortho_cam, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(ut_render(ctx, sc, &bad[i], img, NULL), UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "--path ref"));
    }
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

typedef struct err { double rmse, max_abs, pct; } err;

/* RMSE and max abs over RGB, and the share of pixels with a channel off by more than 1/255. */
static err compare(const ut_image *a, const ut_image *b)
{
    err e = { 0, 0, 0 };
    int x, y, k, w = ut_image_width(a), h = ut_image_height(a);
    double sum = 0;
    size_t n = 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float ca[4], cb[4];
            bool off = false;
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            for (k = 0; k < 3; k++) {
                double d = fabs((double)ca[k] - cb[k]);
                sum += d * d;
                e.max_abs = fmax(e.max_abs, d);
                off |= d > 1.0 / 255;
            }
            n += off;
        }
    e.rmse = sqrt(sum / (3.0 * w * h));
    e.pct = 100.0 * (double)n / ((double)w * h);
    return e;
}

/* The float path's error on the teapot (scenes/demo.utah at 160 x 120, float images), per
 * mode, and the ref path's independence of the thread count.  Measured: flat 0 (both light once per
 * face in double and every coverage decision agrees), gouraud RMSE 1.6e-7 and max 8.0e-6,
 * phong 1.6e-7 and 8.6e-6 (float interpolation and float vertices), no pixel beyond 1/255.  The
 * bounds leave ten times that: RMSE < 2e-6, max < 1e-4, and still no pixel beyond 1/255 (a sample
 * that flips coverage on the silhouette would break all three: the float path then no longer agrees
 * with exact coverage here). */
static void test_float_vs_ref_teapot(void **state)
{
    static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *f = NULL, *r = NULL, *r1 = NULL;
    ut_diff d;
    double any = 0;
    int i;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/demo.utah", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 160, 120, UT_PIXEL_FORMAT_RGBAF32, &f), UT_OK);
    assert_int_equal(ut_image_create(ctx, 160, 120, UT_PIXEL_FORMAT_RGBAF32, &r), UT_OK);
    assert_int_equal(ut_image_create(ctx, 160, 120, UT_PIXEL_FORMAT_RGBAF32, &r1), UT_OK);
    for (i = 0; i < 3; i++) {
        err e;
        assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = modes[i],
                                   .raster.path = UT_PATH_FLOAT }, f, NULL), UT_OK);
        assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = modes[i],
                                   .raster.path = UT_PATH_REF, .threads = 3 }, r, NULL), UT_OK);
        assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = modes[i],
                                   .raster.path = UT_PATH_REF, .threads = 1 }, r1, NULL), UT_OK);
        assert_int_equal(ut_image_diff(r, r1, &d), UT_OK);
        assert_true(d.max_abs_all == 0);
        e = compare(f, r);
        print_message("float vs ref, teapot 160x120 %s: rmse %.3g, max abs %.3g, %.4f%% of "
                      "pixels beyond 1/255\n", ut_mode_name(modes[i]), e.rmse, e.max_abs, e.pct);
        assert_true(e.rmse < 2e-6);
        assert_true(e.max_abs < 1e-4);
        assert_true(e.pct == 0);
        if (modes[i] != UT_MODE_FLAT)
            any += e.rmse;
        {   /* the teapot is in the picture: a good share of pixels is not the background */
            float bg[4], c[4];
            int x, y, lit = 0;
            ut_image_get(r, 0, 0, bg);
            for (y = 0; y < 120; y++)
                for (x = 0; x < 160; x++) {
                    ut_image_get(r, x, y, c);
                    lit += c[0] != bg[0] || c[1] != bg[1] || c[2] != bg[2];
                }
            assert_true(lit > 3000);
        }
    }
    /* the float path's error is measured, not zero: float interpolation differs from double */
    assert_true(any > 0);
    ut_image_free(f);
    ut_image_free(r);
    ut_image_free(r1);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coverage_exact),
        cmocka_unit_test(test_flat_value),
        cmocka_unit_test(test_gouraud_planes),
        cmocka_unit_test(test_phong_per_pixel),
        cmocka_unit_test(test_clip_behind_eye),
        cmocka_unit_test(test_supersampling),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_float_vs_ref_teapot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
