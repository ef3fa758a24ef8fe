/* test/unit/test_twopass.c: --mode ray --radiosity, the two-pass method (docs/radiosity.md,
 * "Two-pass"): in a matte closed box the traced image is the --mode radiosity raster image
 * (both interpolate the same vertex radiances; the raster perspective-correct, as the
 * tracer's barycentrics in world space); a plane mirror floor shows the walls' radiosity at
 * the mirrored point: each mirror pixel equals the pixel of the camera mirrored in the floor
 * (looking up through it, the floor behind its hither plane), mirrored left-right; an
 * emitter shows E / pi; a scene without emitters is black on its meshes (no NaN) while a
 * matte sphere, not in the solve, keeps exactly the local shading of --mode ray; --engine cl
 * and --path fixed are refused. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846
#define N 64

/* The unit box [0, 1]^3, every face counter-clockwise seen from inside; FLOOR, RED, GREEN
 * name the materials of the floor (y = 0) and the walls x = 0 and x = 1; the others are
 * white; a 0.2 x 0.2 emitter hangs 0.01 below the ceiling, facing down. */
static void box(char *out, size_t n, const char *head, const char *floor_mat)
{
    snprintf(out, n,
             "%sbackground 0 0 0\n"
             "material white reflectance 0.7 0.7 0.7\n"
             "material red reflectance 0.6 0.1 0.1\n"
             "material green reflectance 0.1 0.6 0.1\n"
             "material mirror ka 0 kd 0 ks 1\n"
             "material lamp reflectance 0 0 0 emit 4 3 2\n"
             "use %s\n"
             "triangle 0 0 0  0 0 1  1 0 1\ntriangle 0 0 0  1 0 1  1 0 0\n"
             "use white\n"
             "triangle 0 1 0  1 1 0  1 1 1\ntriangle 0 1 0  1 1 1  0 1 1\n"
             "use red\n"
             "triangle 0 0 0  0 1 0  0 1 1\ntriangle 0 0 0  0 1 1  0 0 1\n"
             "use green\n"
             "triangle 1 0 0  1 0 1  1 1 1\ntriangle 1 0 0  1 1 1  1 1 0\n"
             "use white\n"
             "triangle 0 0 0  1 0 0  1 1 0\ntriangle 0 0 0  1 1 0  0 1 0\n"
             "triangle 0 0 1  0 1 1  1 1 1\ntriangle 0 0 1  1 1 1  1 0 1\n"
             "use lamp\n"
             "triangle 0.4 0.99 0.4  0.6 0.99 0.4  0.6 0.99 0.6\n"
             "triangle 0.4 0.99 0.4  0.6 0.99 0.6  0.4 0.99 0.6\n",
             head, floor_mat);
}

static void solve_opts(ut_render_opts *o)
{
    o->radiosity.form_factors = UT_FF_ANALYTIC;
    o->radiosity.max_edge = 0.25;
    o->radiosity.tolerance = 1e-6;
}

/* (a) Matte: every pixel of the two images, RMSE and the share of pixels within 1e-3. */
static void test_matte_equals_raster(void **state)
{
    char text[4096];
    ut_context *ctx = th_ctx();
    ut_render_opts ro = { .mode = UT_MODE_RADIOSITY, .width = N, .height = N };
    ut_render_opts rt = { .mode = UT_MODE_RAY, .width = N, .height = N };
    ut_render_stats rs;
    ut_image *a, *b;
    double se = 0, peak = 0;
    int x, y, k, close = 0;
    (void)state;
    box(text, sizeof text, "camera from 0.9 0.8 0.1 at 0.2 0.3 0.9 up 0 1 0 angle 80 "
        "hither 0.01\n", "white");
    solve_opts(&ro);
    solve_opts(&rt);
    ro.raster.perspective_color = true;
    rt.ray.radiosity = true;
    a = th_render(ctx, text, &ro, NULL);
    b = th_render(ctx, text, &rt, &rs);
    assert_true(rs.radiosity.elements > 90 && rs.radiosity.converged);
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            float pa[4], pb[4];
            double worst = 0;
            ut_image_get(a, x, y, pa);
            ut_image_get(b, x, y, pb);
            for (k = 0; k < 3; k++) {
                double d = (double)pa[k] - pb[k];
                se += d * d;
                worst = fmax(worst, fabs(d));
                peak = fmax(peak, pa[k]);
            }
            close += worst < 1e-3;
        }
    se = sqrt(se / (3.0 * N * N));
    print_message("matte: rmse %.2e (peak %.3f), %d of %d pixels within 1e-3\n", se, peak,
                  close, N * N);
    assert_true(peak > 0.01);
    assert_true(se < 2e-3);
    assert_true(close > 0.95 * N * N);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

/* (b) The floor is a mirror (kd 0, ks 1); a directional light from below adds no highlight
 * to it.  Camera at (0.5, 0.6, 0.5) looking down, up +z: pixel (x, y) reflects to the ray of
 * pixel (N - 1 - x, y) of the camera at (0.5, -0.6, 0.5) looking up. */
static void test_mirror_sees_radiosity(void **state)
{
    char text[4096];
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_RAY, .width = N, .height = N };
    ut_image *m, *r;
    double worst = 0, se = 0, peak = 0;
    int x, y, k, n = 0, same = 0;
    (void)state;
    solve_opts(&o);
    o.ray.radiosity = true;
    box(text, sizeof text, "light directional 0 1 0\ncamera from 0.5 0.6 0.5 at 0.5 0 0.5 "
        "up 0 0 1 angle 90 hither 0.01\n", "mirror");
    m = th_render(ctx, text, &o, NULL);
    box(text, sizeof text, "light directional 0 1 0\ncamera from 0.5 -0.6 0.5 at 0.5 1 0.5 "
        "up 0 0 1 angle 90 hither 0.6001\n", "mirror");
    r = th_render(ctx, text, &o, NULL);
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            double nx = 2 * (x + 0.5) / N - 1, ny = 1 - 2 * (y + 0.5) / N;
            double fx = 0.5 - 0.6 * nx, fz = 0.5 + 0.6 * ny;   /* the floor point seen */
            float pm[4], pr[4];
            if (fx < 0.05 || fx > 0.95 || fz < 0.05 || fz > 0.95)
                continue;
            ut_image_get(m, x, y, pm);
            ut_image_get(r, N - 1 - x, y, pr);
            for (k = 0; k < 3; k++) {
                double d = (double)pm[k] - pr[k];
                worst = fmax(worst, fabs(d));
                se += d * d;
                peak = fmax(peak, pr[k]);
                same += fabs(d) < 1e-5;
            }
            n++;
        }
    se = sqrt(se / (3.0 * n));
    print_message("mirror: %d pixels, rmse %.2e, worst %.2e (peak %.3f), %d of %d channels "
                  "within 1e-5\n", n, se, worst, peak, same, 3 * n);
    assert_true(n > 0.5 * N * N);
    assert_true(peak > 0.05);
    assert_true(se < 5e-4);       /* the lamp's edge: rays a rounding apart on either side */
    assert_true(worst < 2e-2);
    assert_true(same > 0.99 * 3 * n);
    ut_image_free(m);
    ut_image_free(r);
    ut_context_destroy(ctx);
}

/* (c) Looking up at the lamp from below: its pixels are E / pi (rho 0, so B = E). */
static void test_emitter_shows_emission(void **state)
{
    char text[4096];
    const double E[3] = { 4, 3, 2 };
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_RAY, .width = 16, .height = 16 };
    ut_image *img;
    double worst = 0;
    int x, y, k;
    (void)state;
    solve_opts(&o);
    o.ray.radiosity = true;
    box(text, sizeof text, "camera from 0.5 0.5 0.5 at 0.5 1 0.5 up 0 0 1 angle 10\n", "white");
    img = th_render(ctx, text, &o, NULL);
    for (y = 0; y < 16; y++)
        for (x = 0; x < 16; x++) {
            float p[4];
            ut_image_get(img, x, y, p);
            for (k = 0; k < 3; k++)
                worst = fmax(worst, fabs(p[k] - E[k] / PI));
        }
    print_message("lamp: worst |pixel - E / pi| %.2e\n", worst);
    assert_true(worst < 1e-6);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* (c) No emitter: the box is black (finite), the matte sphere exactly --mode ray's (a
 * reflective one would mirror the black walls). */
static void test_no_emitter_black(void **state)
{
    static const char scene[] =
        "size 32 32\nbackground 0.2 0.3 0.4\nlight point 0.5 0.9 0.1\n"
        "camera from 0.5 0.5 0.05 at 0.5 0.5 1 up 0 1 0 angle 90 hither 0.01\n"
        "material w reflectance 0.5 0.5 0.5\n"
        "triangle 0 0 0  0 0 1  1 0 1\ntriangle 0 0 0  1 0 1  1 0 0\n"
        "triangle 0 1 0  1 1 0  1 1 1\ntriangle 0 1 0  1 1 1  0 1 1\n"
        "triangle 0 0 0  0 1 0  0 1 1\ntriangle 0 0 0  0 1 1  0 0 1\n"
        "triangle 1 0 0  1 0 1  1 1 1\ntriangle 1 0 0  1 1 1  1 1 0\n"
        "triangle 0 0 1  0 1 1  1 1 1\ntriangle 0 0 1  1 1 1  1 0 1\n"
        "material s color 0.9 0.5 0.2\nsphere 0.5 0.5 0.7 0.15\n";
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_RAY };
    ut_image *a, *b;
    int x, y, k, sphere = 0, black = 0;
    (void)state;
    a = th_render(ctx, scene, &o, NULL);
    solve_opts(&o);
    o.ray.radiosity = true;
    b = th_render(ctx, scene, &o, NULL);
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++) {
            float pa[4], pb[4];
            double dx = x + 0.5 - 16, dy = y + 0.5 - 16;
            ut_image_get(a, x, y, pa);
            ut_image_get(b, x, y, pb);
            for (k = 0; k < 3; k++)
                assert_true(isfinite(pb[k]));
            if (dx * dx + dy * dy < 3.0 * 3.0) {   /* inside the sphere's disc (radius 3.8 px) */
                for (k = 0; k < 3; k++)
                    assert_true(pa[k] == pb[k]);
                sphere++;
            } else if (dx * dx + dy * dy > 5.0 * 5.0) {   /* clear of it: the box */
                assert_true(pb[0] == 0 && pb[1] == 0 && pb[2] == 0);
                black++;
            }
        }
    print_message("no emitter: %d sphere pixels as --mode ray, %d box pixels black\n", sphere,
                  black);
    assert_true(sphere > 20 && black > 800);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

static void refused(ut_render_opts o, const char *why)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "t.utah", "size 8 8\nmaterial e reflectance 0 0 0 emit 1 1 1"
                              "\ntriangle 0 0 0  1 0 0  0 1 0\n");
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    ut_status st = ut_render(ctx, sc, &o, img, NULL);
    th_expect_status(ctx, st, UT_ERR_UNSUPPORTED, why);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_refused(void **state)
{
    ut_render_opts o = { .mode = UT_MODE_RAY, .width = 8, .height = 8 };
    (void)state;
    o.ray.radiosity = true;
    o.raster.path = UT_PATH_FIXED;
    refused(o, "drop --path");
    o.raster.path = UT_PATH_DEFAULT;
    o.engine.kind = UT_ENGINE_CL;
    refused(o, ut_feature_available(UT_FEATURE_OPENCL) ? "--engine cpu" : "OpenCL");
    o.engine.kind = UT_ENGINE_DEFAULT;
    o.mode = UT_MODE_FLAT;
    refused(o, "--mode ray");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matte_equals_raster),
        cmocka_unit_test(test_mirror_sees_radiosity),
        cmocka_unit_test(test_emitter_shows_emission),
        cmocka_unit_test(test_no_emitter_black),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
