/* test/unit/test_area_lines.c: exact area coverage of lines (--aa area in --mode wire and
 * hidden --lines appel, src/render/area_lines.c).  A line is the parallelogram one pixel
 * across its major axis between its ends.  Oracles: the analytic integral over each pixel
 * of the band's height (piecewise linear, integrated between its kinks), the 45-degree
 * line's 3/4 and 1/8 corners, two crossing bands' union by inclusion-exclusion in exact
 * dyadic numbers, and a 64 x 64-sample brute force (exact point-in-parallelogram, the last
 * line on top) on random lines, and a 256 x 256 one at the apex of a fan; alpha over a
 * clear background is the union's area; the sampled lines (--ss N) of a render converge
 * to it. */
#include "helpers.h"
#include "render/render_impl.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define N 24

static const float black[4] = { 0, 0, 0, 1 }, clear[4] = { 0, 0, 0, 0 };

/* The area of {u in [u0, u1] x [v0, v0 + 1] : |v - (m0 + s (u - ua))| <= 1/2, u in [ua, ub]}
 * for the band of an x-major line (u its major, v its minor coordinate): the height of the
 * band inside the pixel's rows is piecewise linear in u with kinks where its edges pass
 * v0 or v0 + 1, so the trapezoid rule between the kinks is exact. */
static double band_area(double ua, double ub, double m0, double s, double u0, double v0)
{
    double cut[8], sum = 0, lo = fmax(u0, ua), hi = fmin(u0 + 1, ub);
    double edge[4] = { v0 + 0.5, v0 - 0.5, v0 + 1.5, v0 + 0.5 };  /* m where an edge kinks */
    int n = 0, i, j;
    if (!(hi > lo))
        return 0;
    cut[n++] = lo;
    cut[n++] = hi;
    for (i = 0; i < 4 && s != 0; i++) {
        double u = ua + (edge[i] - m0) / s;
        if (u > lo && u < hi)
            cut[n++] = u;
    }
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++)
            if (cut[j] < cut[i]) {
                double t = cut[i];
                cut[i] = cut[j];
                cut[j] = t;
            }
    for (i = 0; i + 1 < n; i++) {
        double h[2];
        int e;
        for (e = 0; e < 2; e++) {
            double m = m0 + s * (cut[i + e] - ua);
            h[e] = fmax(0, fmin(v0 + 1, m + 0.5) - fmax(v0, m - 0.5));
        }
        sum += 0.5 * (h[0] + h[1]) * (cut[i + 1] - cut[i]);
    }
    return sum;
}

static float *draw_over(const ut_line2d *l, size_t n, const float bg[4])
{
    ut_context *ctx = th_ctx();
    float *out = test_malloc(N * N * 4 * sizeof *out);
    size_t shaded;
    assert_int_equal(ut__area_lines_draw(ctx, l, n, N, N, bg, out, &shaded), UT_OK);
    ut_context_destroy(ctx);
    return out;
}

static float *draw(const ut_line2d *l, size_t n)
{
    return draw_over(l, n, black);
}

static ut_line2d line(double x0, double y0, double x1, double y1, float r, float g, float b)
{
    ut_line2d l;
    l.x0 = x0, l.y0 = y0, l.x1 = x1, l.y1 = y1;
    l.rgb[0] = r, l.rgb[1] = g, l.rgb[2] = b;
    return l;
}

/* Single lines at sub-pixel positions, x-major and y-major (the same band transposed),
 * against band_area; the 45-degree line through pixel corners: 3/4 on it, 1/8 beside. */
static void test_single_lines(void **state)
{
    static const double cases[6][4] = {        /* x0, y0, x1, y1 */
        { 3.25, 10.3, 19.7, 10.3 }, { 1.6, 4.1, 22.9, 12.35 }, { 20.2, 2.7, 0.4, 9.95 },
        { 2.5, 2.5, 21.5, 21.5 },   { 7.0, 7.0, 7.75, 7.0 },   { -3.3, 30.1, 27.2, 0.6 } };
    int c, t, x, y;
    double worst = 0;
    (void)state;
    for (c = 0; c < 6; c++)
        for (t = 0; t < 2; t++) {
            const double *q = cases[c];
            ut_line2d l = t ? line(q[1], q[0], q[3], q[2], 1, 1, 1)   /* transposed */
                            : line(q[0], q[1], q[2], q[3], 1, 1, 1);
            double ua = q[0] < q[2] ? q[0] : q[2], ub = q[0] < q[2] ? q[2] : q[0];
            double s = (q[3] - q[1]) / (q[2] - q[0]), m0 = q[0] < q[2] ? q[1] : q[3];
            float *img = draw(&l, 1);
            for (y = 0; y < N; y++)
                for (x = 0; x < N; x++) {
                    double want = t ? band_area(ua, ub, m0, s, y, x)
                                    : band_area(ua, ub, m0, s, x, y);
                    worst = fmax(worst, fabs(img[4 * (y * N + x)] - want));
                    assert_true(fabs(img[4 * (y * N + x) + 3] - 1) < 1e-6);
                }
            if (c == 3 && t == 0)
                for (x = 4; x < 20; x++) {
                    assert_true(fabs(img[4 * (x * N + x)] - 0.75) < 1e-6);
                    assert_true(fabs(img[4 * (x * N + x + 1)] - 0.125) < 1e-6);
                    assert_true(fabs(img[4 * ((x + 1) * N + x)] - 0.125) < 1e-6);
                    assert_true(img[4 * ((x + 2) * N + x)] == 0);
                }
            test_free(img);
        }
    print_message("single lines: max |coverage - analytic| = %.3g\n", worst);
    assert_true(worst < 1e-6);                   /* the float output's rounding */
}

/* Crossing lines cover their union, not the sum: a horizontal and a vertical band (dyadic:
 * exact), the later line's colour on top; a horizontal and a 45-degree band meet in a
 * parallelogram of area 1, so the image holds L1 + L2 - 1 in all. */
static void test_crossings(void **state)
{
    ut_line2d l[2];
    float *img;
    double sum = 0;
    int i;
    (void)state;
    l[0] = line(0, 8, 24, 8, 1, 0, 0);           /* rows 7.5 .. 8.5, red, drawn first */
    l[1] = line(8.25, 0, 8.25, 24, 0, 1, 0);     /* columns 7.75 .. 8.75, green, on top */
    img = draw(l, 2);
    /* pixel (8, 7): red 0.5 of it, green 0.75, both 0.375 */
    assert_true(fabs(img[4 * (7 * N + 8) + 0] - (0.5 - 0.375)) < 1e-7);
    assert_true(fabs(img[4 * (7 * N + 8) + 1] - 0.75) < 1e-7);
    assert_true(fabs(img[4 * (8 * N + 7) + 0] - (0.5 - 0.125)) < 1e-7);  /* (7, 8) */
    assert_true(fabs(img[4 * (8 * N + 7) + 1] - 0.25) < 1e-7);
    test_free(img);
    img = draw_over(l, 2, clear);                /* alpha: the union's area */
    assert_true(fabs(img[4 * (7 * N + 8) + 3] - 0.875) < 1e-7);
    assert_true(fabs(img[4 * (8 * N + 7) + 3] - 0.625) < 1e-7);
    assert_true(img[4 * (3 * N + 3) + 3] == 0);
    test_free(img);
    l[0] = line(2, 12.3, 22, 12.3, 1, 1, 1);     /* 20 long */
    l[1] = line(3, 2.5, 19, 18.5, 1, 1, 1);      /* 16 long (x-major band, height 1) */
    img = draw(l, 2);
    for (i = 0; i < N * N; i++) {
        sum += img[4 * i];
        assert_true(img[4 * i] <= 1 + 1e-6);
    }
    print_message("two crossing lines: covered %.9f, union 35\n", sum);
    assert_true(fabs(sum - (20 + 16 - 1)) < 1e-4);
    test_free(img);
}

/* Is (x, y) in line l's parallelogram (the oracle's own reading of the shape)? */
static bool inside(const ut_line2d *l, double x, double y)
{
    double dx = l->x1 - l->x0, dy = l->y1 - l->y0;
    if (fabs(dx) >= fabs(dy)) {
        double t = (x - l->x0) / dx;
        return t >= 0 && t <= 1 && fabs(y - (l->y0 + t * dy)) <= 0.5;
    }
    {
        double t = (y - l->y0) / dy;
        return t >= 0 && t <= 1 && fabs(x - (l->x0 + t * dx)) <= 0.5;
    }
}

/* Random lines of random colours: each pixel against 64 x 64 samples (the last line holding
 * a sample gives its colour), within the sampling's error. */
static void test_random_lines(void **state)
{
    uint64_t r = 12345;
    ut_line2d l[12];
    float *img;
    double worst = 0, mean = 0;
    int i, x, y, a, b;
    (void)state;
    for (i = 0; i < 12; i++) {
        double v[7];
        int k;
        for (k = 0; k < 7; k++) {
            r = r * 6364136223846793005ull + 1442695040888963407ull;
            v[k] = (double)(r >> 11) / 9007199254740992.0;
        }
        l[i] = line(v[0] * 28 - 2, v[1] * 28 - 2, v[2] * 28 - 2, v[3] * 28 - 2, (float)v[4],
                    (float)v[5], (float)v[6]);
    }
    img = draw(l, 12);
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            double sum = 0, e;
            for (a = 0; a < 64; a++)
                for (b = 0; b < 64; b++)
                    for (i = 11; i >= 0; i--)
                        if (inside(&l[i], x + (a + 0.5) / 64, y + (b + 0.5) / 64)) {
                            sum += l[i].rgb[0];
                            break;
                        }
            e = fabs(img[4 * (y * N + x)] - sum / 4096);
            worst = fmax(worst, e);
            mean += e / (N * N);
        }
    print_message("random lines vs 64 x 64 samples: max %.4f, mean %.2g\n", worst, mean);
    assert_true(worst < 0.05);
    assert_true(mean < 2e-3);
    test_free(img);
}

/* A fan of 40 lines from one point inside pixel (12, 11): that pixel holds more pieces than
 * the exact union takes and is integrated on its sample lattice; against a 256 x 256-sample
 * oracle it agrees within the lattice's error, and the render ends (bounded work). */
static void test_fan(void **state)
{
    const int n = 40, px = 12, py = 11;
    ut_line2d l[40];
    float *img;
    double sum = 0, e;
    int i, a, b, through = 0;
    (void)state;
    for (i = 0; i < n; i++) {
        double t = 6.283185307179586 * (i + 0.25) / n;
        l[i] = line(px + 0.3, py + 0.7, px + 0.3 + 10 * cos(t), py + 0.7 + 10 * sin(t),
                    (float)((i * 37 % 40) / 39.0), 0, 0);
    }
    for (i = 0; i < n; i++) {              /* the construction: every line crosses the pixel */
        bool hit = false;
        for (a = 0; a < 16 && !hit; a++)
            for (b = 0; b < 16 && !hit; b++)
                hit = inside(&l[i], px + (a + 0.5) / 16, py + (b + 0.5) / 16);
        through += hit;
    }
    assert_true(through > 32);
    img = draw(l, (size_t)n);
    for (a = 0; a < 256; a++)
        for (b = 0; b < 256; b++)
            for (i = n - 1; i >= 0; i--)
                if (inside(&l[i], px + (a + 0.5) / 256, py + (b + 0.5) / 256)) {
                    sum += l[i].rgb[0];
                    break;
                }
    e = fabs(img[4 * (py * N + px)] - sum / 65536);
    print_message("fan apex (%d lines) vs 256 x 256 samples: %.4f\n", through, e);
    assert_true(e < 0.02);
    test_free(img);
}

/* A render's sampled lines (--ss N) converge to --aa area as N grows, in wire and hidden
 * (three faces of a cube and the far one, whose edges hidden drops). */
static void test_ss_converge(void **state)
{
    ut_context *ctx = th_ctx();
    int m;
    (void)state;
    for (m = 0; m < 2; m++) {
        ut_render_opts o = { .mode = m ? UT_MODE_HIDDEN : UT_MODE_WIRE };
        static const char scene[] =
            "size 48 48\nbackground 0 0 0\ncamera from 2.3 1.7 3.1 at 0 0 0 up 0 1 0 angle 40 "
            "hither 0.1 yon 100\nmaterial m color 1 1 1\n"
            "triangle -1 -1 1 1 -1 1 1 1 1\ntriangle -1 -1 1 1 1 1 -1 1 1\n"
            "triangle 1 -1 1 1 -1 -1 1 1 -1\ntriangle 1 -1 1 1 1 -1 1 1 1\n"
            "triangle -1 1 1 1 1 1 1 1 -1\ntriangle -1 1 1 1 1 -1 -1 1 -1\n"
            "triangle -1 -1 -1 1 -1 -1 1 1 -1\ntriangle -1 -1 -1 1 1 -1 -1 1 -1\n";
        ut_image *ref, *img;
        double prev = 1e9;
        int n;
        o.raster.aa = UT_AA_AREA;
        ref = th_render(ctx, scene, &o, NULL);
        o.raster.aa = UT_AA_SAMPLES;
        for (n = 1; n <= 16; n *= 2) {
            ut_diff d;
            o.raster.supersample = n;
            img = th_render(ctx, scene, &o, NULL);
            assert_int_equal(ut_image_diff(img, ref, &d), UT_OK);
            print_message("%s --ss %d: rmse %.5f against --aa area\n", m ? "hidden" : "wire",
                          n, d.rmse_all);
            if (n > 1)
                assert_true(d.rmse_all < prev);
            prev = d.rmse_all;
            ut_image_free(img);
        }
        assert_true(prev < 0.02);              /* about 0.2 / N: the edge samples */
        ut_image_free(ref);
    }
    ut_context_destroy(ctx);
}

/* --lines zbuffer decides visibility per pixel: refused with what works. */
static void test_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "t.utah", "size 8 8\ntriangle 0 0 0 1 0 0 0 1 0\n");
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBA8);
    ut_render_opts o = { .mode = UT_MODE_HIDDEN, .lines.method = UT_LINES_ZBUFFER,
                         .raster.aa = UT_AA_AREA };
    (void)state;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED);
    assert_non_null(strstr(ut_last_error(ctx), "--lines appel"));
    o.lines.method = UT_LINES_APPEL;
    o.raster.supersample = 2;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_lines),
        cmocka_unit_test(test_crossings),
        cmocka_unit_test(test_random_lines),
        cmocka_unit_test(test_fan),
        cmocka_unit_test(test_ss_converge),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
