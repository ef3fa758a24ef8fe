/* test/unit/test_area.c: exact area coverage (--aa area, src/render/area.c) against
 * analytic and brute-force oracles under an orthographic camera (1 world unit = 1 pixel:
 * raster x = X + 32, raster y = 32 - Y, nearer = larger Z): half-plane edges at known
 * positions give the analytic covered fraction (in colour, and in alpha); triangles that
 * interpenetrate and cross each other's planes give each triangle's visible area as a
 * 64 x 64-sample brute force with exact point-in-triangle and depth tests finds it; gouraud
 * pixels are the integral of the affine colour; the sampled filters' error against it falls
 * as N grows; combinations it does not draw are refused. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 "
                          "ortho 64 hither 1 yon 100\n";

/* the integral over v in [v0, v1] of clamp(a + b v, 0, 1): exact, by pieces */
static double clamp_integral(double a, double b, double v0, double v1)
{
    double cut[4] = { v0, v1, v0, v0 }, sum = 0;
    int n = 2, i, j;
    if (b != 0) {
        double c0 = -a / b, c1 = (1 - a) / b;
        if (c0 > v0 && c0 < v1) cut[n++] = c0;
        if (c1 > v0 && c1 < v1) cut[n++] = c1;
    }
    for (i = 0; i < n; i++)                       /* sort the few cuts */
        for (j = i + 1; j < n; j++)
            if (cut[j] < cut[i]) {
                double t = cut[i];
                cut[i] = cut[j];
                cut[j] = t;
            }
    for (i = 0; i + 1 < n; i++) {
        double fa = a + b * cut[i], fb = a + b * cut[i + 1];
        fa = fa < 0 ? 0 : fa > 1 ? 1 : fa;
        fb = fb < 0 ? 0 : fb > 1 ? 1 : fb;
        sum += 0.5 * (fa + fb) * (cut[i + 1] - cut[i]);   /* linear between cuts */
    }
    return sum;
}

/* White left of the raster line x = x0 + s y (a quad of two triangles, its diagonal through
 * the image): pixel (px, py) is the integral over its rows of clamp(x0 + s v - px, 0, 1). */
static void test_half_planes(void **state)
{
    static const double cases[6][2] = { { 20.1, 0 }, { 20.25, 0 }, { 20.6, 0 }, { 20.9, 0 },
                                         { 14.3, 0.37 }, { 40.7, -0.61 } };
    ut_context *ctx = th_ctx();
    int c, checked = 0;
    (void)state;
    for (c = 0; c < 6; c++) {
        double x0 = cases[c][0], s = cases[c][1], worst = 0;
        double X[4] = { -8, x0 - 8 * s, x0 + 72 * s, -8 }, Y[4] = { -8, -8, 72, 72 };
        char text[1024];
        ut_render_opts o = { .mode = UT_MODE_UNLIT, .raster.aa = UT_AA_AREA };
        ut_image *img;
        int x, y, k;
        for (k = 0; k < 4; k++) {               /* to world */
            X[k] -= 32;
            Y[k] = 32 - Y[k];
        }
        snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle %.17g %.17g 0 %.17g "
                 "%.17g 0 %.17g %.17g 0\ntriangle %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g 0\n",
                 cam, X[0], Y[0], X[1], Y[1], X[2], Y[2], X[0], Y[0], X[2], Y[2], X[3], Y[3]);
        img = th_render(ctx, text, &o, NULL);
        /* the edge through the corners as the scene stores them (floats) */
        {
            double x1 = (double)(float)X[1] + 32, y1 = 32 - (double)(float)Y[1];
            double x2 = (double)(float)X[2] + 32, y2 = 32 - (double)(float)Y[2];
            s = (x2 - x1) / (y2 - y1);
            x0 = x1 - s * y1;
        }
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                float v[4];
                double want = clamp_integral(x0 - x, s, y, y + 1);
                ut_image_get(img, x, y, v);
                worst = fmax(worst, fabs(v[0] - want));
                checked++;
            }
        print_message("edge x = %g + %g y: max |area - analytic| = %.3g\n", x0, s, worst);
        assert_true(worst < 1e-6);              /* the float output's rounding */
        ut_image_free(img);
        o.alpha = true;                         /* coverage in alpha: the same fraction */
        img = th_render(ctx, text, &o, NULL);
        for (y = 0; y < 64; y += 7)
            for (x = 0; x < 64; x++) {
                float v[4];
                ut_image_get(img, x, y, v);
                assert_true(fabs(v[3] - clamp_integral(x0 - x, s, y, y + 1)) < 1e-6);
            }
        ut_image_free(img);
    }
    print_message("%d pixels\n", checked);
    ut_context_destroy(ctx);
}

typedef struct wtri { double x[3], y[3], z[3]; } wtri;   /* raster x, y; world Z */

/* Interpenetrating triangles (a, b cross in depth; c, d, e tilted so that their planes
 * cross inside each other) in red, green, blue, plus a grey one behind them all. */
static const wtri tris[6] = {
    { { 6, 40, 20 }, { 8, 12, 44 }, { 3, -3, 0 } },
    { { 10, 44, 30 }, { 40, 30, 4 }, { -3, 3, 0.5 } },
    { { 30, 62, 46 }, { 34, 38, 60 }, { 1, 1, -1 } },
    { { 60, 52, 34 }, { 36, 62, 50 }, { 1, -1, 1 } },
    { { 40, 34, 62 }, { 62, 40, 54 }, { -1, 1, 1 } },
    { { 2, 62, 2 }, { 2, 2, 62 }, { -5, -5, -5 } },
};
static const char *const colours[6] = { "1 0 0", "0 1 0", "0 0 1", "1 0 0", "0 1 0",
                                        "0.25 0.25 0.25" };

/* The six triangles as .utah text after cam (raster x right, y down, to world x, y up). */
static void tris_text(char *text, size_t cap)
{
    size_t len = (size_t)snprintf(text, cap, "%s", cam);
    int i;
    for (i = 0; i < 6 && len < cap; i++)
        len += (size_t)snprintf(text + len, cap - len, "material m%d color %s\ntriangle "
                                "%g %g %g %g %g %g %g %g %g\n", i, colours[i],
                                tris[i].x[0] - 32, 32 - tris[i].y[0], tris[i].z[0],
                                tris[i].x[1] - 32, 32 - tris[i].y[1], tris[i].z[1],
                                tris[i].x[2] - 32, 32 - tris[i].y[2], tris[i].z[2]);
}

/* The visible colour at raster (px, py) by exact point-in-triangle and the planes' depth. */
static void brute(double px, double py, double rgb[3])
{
    static const double col[6][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 1, 0, 0 },
                                      { 0, 1, 0 }, { 0.25, 0.25, 0.25 } };
    double best = -INFINITY;
    int i, k;
    rgb[0] = rgb[1] = rgb[2] = 0;
    for (i = 0; i < 6; i++) {
        const wtri *t = &tris[i];
        double d = (t->x[1] - t->x[0]) * (t->y[2] - t->y[0]) -
                   (t->x[2] - t->x[0]) * (t->y[1] - t->y[0]), l[3], z;
        for (k = 0; k < 3; k++) {
            int a = (k + 1) % 3, b = (k + 2) % 3;
            l[k] = ((t->x[b] - t->x[a]) * (py - t->y[a]) -
                    (t->y[b] - t->y[a]) * (px - t->x[a])) / d;
        }
        if (l[0] < 0 || l[1] < 0 || l[2] < 0)
            continue;
        z = l[0] * t->z[0] + l[1] * t->z[1] + l[2] * t->z[2];
        if (z > best) {
            best = z;
            for (k = 0; k < 3; k++)
                rgb[k] = col[i][k];
        }
    }
}

static void test_overlaps(void **state)
{
    enum { N = 64 };
    ut_context *ctx = th_ctx();
    char text[2048];
    ut_render_opts o = { .mode = UT_MODE_UNLIT, .raster.aa = UT_AA_AREA };
    ut_image *img;
    double worst = 0, sum = 0;
    int x, y, k, a, b;
    (void)state;
    tris_text(text, sizeof text);
    img = th_render(ctx, text, &o, NULL);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            double want[3] = { 0, 0, 0 }, c[3];
            float v[4];
            for (b = 0; b < N; b++)
                for (a = 0; a < N; a++) {
                    brute(x + (a + 0.5) / N, y + (b + 0.5) / N, c);
                    for (k = 0; k < 3; k++)
                        want[k] += c[k] / (N * N);
                }
            ut_image_get(img, x, y, v);
            for (k = 0; k < 3; k++) {
                worst = fmax(worst, fabs(v[k] - want[k]));
                sum += fabs(v[k] - want[k]);
            }
        }
    print_message("overlaps: max |area - 64x64 brute force| = %.3g, mean %.3g\n", worst,
                  sum / (3 * 64 * 64));
    /* a 64 x 64 grid errs by about (boundary length in the pixel) / 64 at worst, far less
     * on average */
    assert_true(worst < 0.02);
    assert_true(sum / (3 * 64 * 64) < 2e-4);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Gouraud: a lit triangle's colours are screen-affine, so a pixel wholly inside is the
 * colour at its centre (the reference path's value) and a pixel cut by its edge x = 20.6 is
 * 0.6 times the colour at the covered part's centre (20.3, y + 0.5), extrapolated along the
 * row from the reference path's values at 18.5 and 19.5.  The triangle's other sides: the
 * bottom y = 62 and the hypotenuse x = 2 + 18.6 (62 - y) / 60 (raster). */
static void test_gouraud(void **state)
{
    char text[1024];
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_GOURAUD };
    ut_image *ref, *area;
    int x, y, k, inside = 0;
    (void)state;
    snprintf(text, sizeof text, "%slight point -20 10 30\nmaterial m color 0.9 0.7 0.5\n"
             "triangle -30 -30 -1 -11.4 -30 1 -11.4 30 2\n", cam);
    o.raster.path = UT_PATH_REF;
    ref = th_render(ctx, text, &o, NULL);
    o.raster.path = UT_PATH_DEFAULT;
    o.raster.aa = UT_AA_AREA;
    area = th_render(ctx, text, &o, NULL);
    for (y = 11; y < 61; y++) {
        float r18[4], r19[4], a[4];
        for (x = 0; x < 20; x++) {
            if (x < 2 + 18.6 * (62 - y) / 60)   /* the pixel's top left corner is outside */
                continue;
            ut_image_get(ref, x, y, r19);
            ut_image_get(area, x, y, a);
            for (k = 0; k < 3; k++)
                assert_true(fabs(a[k] - r19[k]) < 1e-6);
            inside++;
        }
        ut_image_get(ref, 18, y, r18);
        ut_image_get(ref, 19, y, r19);
        ut_image_get(area, 20, y, a);
        for (k = 0; k < 3; k++) {
            double c = r19[k] + 0.8 * ((double)r19[k] - r18[k]);
            assert_true(fabs(a[k] - 0.6 * c) < 2e-6);
        }
    }
    print_message("gouraud: %d whole pixels and 50 edge pixels as integrated\n", inside);
    ut_image_free(ref);
    ut_image_free(area);
    ut_context_destroy(ctx);
}

/* The box filter's RMSE against exact area coverage falls as N grows (1, 2, 4, 8) on the
 * overlapping triangles; a tent's is below no anti-aliasing's. */
static void test_filters_converge(void **state)
{
    static const int ns[4] = { 1, 2, 4, 8 };
    char text[2048];
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_UNLIT, .raster.aa = UT_AA_AREA };
    ut_image *exact, *img;
    ut_diff d;
    double prev = INFINITY, e1 = 0;
    int i;
    (void)state;
    tris_text(text, sizeof text);
    exact = th_render(ctx, text, &o, NULL);
    o.raster.aa = UT_AA_SAMPLES;
    for (i = 0; i < 4; i++) {
        o.raster.supersample = ns[i];
        img = th_render(ctx, text, &o, NULL);
        assert_int_equal(ut_image_diff(img, exact, &d), UT_OK);
        print_message("--ss %d box: rmse %.5f against exact area\n", ns[i], d.rmse_all);
        assert_true(d.rmse_all < prev);
        prev = d.rmse_all;
        e1 = i == 0 ? d.rmse_all : e1;
        ut_image_free(img);
    }
    o.raster.supersample = 3;
    o.raster.filter = UT_FILTER_TENT3;
    img = th_render(ctx, text, &o, NULL);
    assert_int_equal(ut_image_diff(img, exact, &d), UT_OK);
    print_message("--ss 3 tent3: rmse %.5f\n", d.rmse_all);
    assert_true(d.rmse_all < e1);
    ut_image_free(img);
    ut_image_free(exact);
    ut_context_destroy(ctx);
}

/* What it does not draw is refused (UT_ERR_UNSUPPORTED) with what works instead. */
static void test_refused(void **state)
{
    static const ut_render_opts bad[] = {
        { .mode = UT_MODE_PHONG, .raster.aa = UT_AA_AREA },
        { .mode = UT_MODE_HIDDEN, .raster.aa = UT_AA_AREA, .lines.method = UT_LINES_ZBUFFER },
        { .mode = UT_MODE_RAY, .raster.aa = UT_AA_AREA },
        { .mode = UT_MODE_FLAT, .raster.aa = UT_AA_AREA, .raster.supersample = 2 },
        { .mode = UT_MODE_FLAT, .raster.aa = UT_AA_AREA, .raster.path = UT_PATH_FIXED },
        { .mode = UT_MODE_FLAT, .raster.aa = UT_AA_AREA,
          .raster.visibility = UT_VISIBILITY_PAINTER },
        { .mode = UT_MODE_GOURAUD, .raster.aa = UT_AA_AREA, .raster.perspective_color = true },
        { .mode = UT_MODE_FLAT, .raster.aa = UT_AA_AREA, .fb.format = UT_FB_FORMAT_RGB565 },
    };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    size_t i;
    (void)state;
    assert_int_equal(th_load(ctx, "r.utah", "triangle 0 0 0 1 0 0 0 1 0\n", &sc), UT_OK);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(ut_render(ctx, sc, &bad[i], img, NULL), UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "--aa area"));
    }
    ut_scene_free(sc);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_half_planes),
        cmocka_unit_test(test_overlaps),
        cmocka_unit_test(test_gouraud),
        cmocka_unit_test(test_filters_converge),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
