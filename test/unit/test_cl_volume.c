/* test/unit/test_cl_volume.c: --engine cl --mode volume (kernels/volume.cl) against the C
 * caster (src/volume/cast.c), the oracle: on Marschner-Lobb 41^3 (every method, every
 * filter, Sobel, gradient opacity, --path ref, alpha, orthographic) and on a small CT-like
 * head in each stored voxel type (u16 big-endian as CThead, i16, u8, f64; slices twice as
 * far apart as the pixels), and with two volumes, the two images agree within 1/255 on
 * >= 99.9% of pixels (the fraction and the largest difference printed), the same rays
 * cross a volume, and skipping passes over the same share of samples.  Scenes with geometry
 * and splatting are refused with UT_ERR_UNSUPPORTED.  Both work splits run: many pixels a
 * work-item in groups of one (CPU devices) and one a work-item in groups of 64 (others).
 * Without an OpenCL platform each test prints "SKIP: reason" and skips. */
#include "helpers.h"
#include "cl_helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *ml_scene =
    "camera from 2.2 -3 1.5 at 0 0 0 up 0 0 1 angle 40\n"
    "light directional -1 1 -1\nlight point 3 -2 2 color 0.5 0.4 0.3\n"
    "material m color 0.8 0.7 0.6 ka 0.3 kd 0.7 ks 0.4 shine 20\nuse m\n"
    "field marschner-lobb 41\n"
    "transfer 0 0 0 0 0\ntransfer 0.4 0 0 0 0\ntransfer 0.5 0.9 0.6 0.3 0.3\n"
    "transfer 0.6 0 0 0 0\n";

/* Skip (with the library's reason) unless --engine cl --mode volume runs here. */
static void need_cl(ut_context *ctx)
{
    th_cl_need(ctx, "p.utah", "size 4 4\nfield sphere 3\n", UT_MODE_VOLUME, "--mode volume");
}

/* Render sc with o on both engines and compare. */
static void compare(ut_context *ctx, const char *name, const ut_scene *sc, ut_render_opts o)
{
    int w = o.width ? o.width : 36, h = o.height ? o.height : 30, x, y;
    ut_image *a = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBAF32);
    ut_image *b = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBAF32);
    ut_render_stats sa, sb;
    double worst, lo = INFINITY, hi = -INFINITY;
    long bad;
    o.mode = UT_MODE_VOLUME;
    o.width = w;
    o.height = h;
    bad = th_cl_both(ctx, name, sc, o, a, b, &sa, &sb, &worst);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float cb[4];
            ut_image_get(b, x, y, cb);
            lo = fmin(lo, (double)cb[0] + cb[1] + cb[2]);
            hi = fmax(hi, (double)cb[0] + cb[1] + cb[2]);
        }
    print_message("%-24s %dx%d on %s: %.4f%% within 1/255, max |diff| %.3g; hit %lu samples "
                  "%lu skipped %lu ended %lu (C: %lu %lu %lu %lu)\n", name, w, h, sb.engine,
                  100.0 * (1 - (double)bad / ((double)w * h)), worst,
                  (unsigned long)sb.volume.rays_hit, (unsigned long)sb.volume.samples,
                  (unsigned long)sb.volume.samples_skipped,
                  (unsigned long)sb.volume.rays_terminated, (unsigned long)sa.volume.rays_hit,
                  (unsigned long)sa.volume.samples, (unsigned long)sa.volume.samples_skipped,
                  (unsigned long)sa.volume.rays_terminated);
    assert_true(bad <= 0.001 * w * h);
    assert_true(hi - lo > 1e-3);       /* the OpenCL image is not one flat colour */
    assert_int_equal(sb.volume.rays, sa.volume.rays);
    assert_int_equal(sb.volume.rays_hit, sa.volume.rays_hit);
    assert_true(fabs((double)sb.volume.samples - (double)sa.volume.samples) <=
                0.001 * (double)sa.volume.samples);
    assert_true(fabs((double)sb.volume.samples_skipped - (double)sa.volume.samples_skipped) <=
                0.001 * (double)(sa.volume.samples + sa.volume.samples_skipped));
    ut_image_free(a);
    ut_image_free(b);
}

static void test_marschner_lobb(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    static const ut_volume_method methods[] = { UT_VOLUME_COMPOSITE, UT_VOLUME_MIP,
                                                UT_VOLUME_MINIP, UT_VOLUME_AVERAGE,
                                                UT_VOLUME_ISO };
    static const char *const names[] = { "ml composite", "ml mip", "ml minip", "ml average",
                                         "ml iso" };
    size_t i;
    (void)state;
    need_cl(ctx);
    sc = th_load_ok(ctx, "ml.utah", ml_scene);
    for (i = 0; i < 5; i++) {
        memset(&o, 0, sizeof o);
        o.volume.method = methods[i];
        compare(ctx, names[i], sc, o);
    }
    memset(&o, 0, sizeof o);
    o.volume.interp = UT_INTERP_TRICUBIC;
    compare(ctx, "ml composite tricubic", sc, o);
    o.volume.interp = UT_INTERP_NEAREST;
    o.volume.step = 1;
    compare(ctx, "ml composite nearest", sc, o);
    memset(&o, 0, sizeof o);
    o.volume.sobel = true;
    o.volume.gradient_opacity = true;
    compare(ctx, "ml sobel grad-opacity", sc, o);
    memset(&o, 0, sizeof o);
    o.volume.method = UT_VOLUME_ISO;
    o.volume.has_iso = true;
    o.volume.iso = 0.3;
    o.volume.interp = UT_INTERP_TRICUBIC;
    compare(ctx, "ml iso 0.3 tricubic", sc, o);
    memset(&o, 0, sizeof o);
    o.raster.path = UT_PATH_REF;
    o.width = 24;
    o.height = 20;
    compare(ctx, "ml composite ref", sc, o);
    memset(&o, 0, sizeof o);
    o.alpha = true;
    o.volume.no_skip = true;
    compare(ctx, "ml composite alpha", sc, o);
    ut_scene_free(sc);
    sc = th_load_ok(ctx, "o.utah", "camera from 0 -4 0 at 0 0 0 up 0 0 1 ortho 2.4\n"
                    "field marschner-lobb 41\n");
    memset(&o, 0, sizeof o);
    compare(ctx, "ml ortho default ramp", sc, o);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The other work split: one pixel a work-item, work-groups of 64. */
static void test_gpu_split(void **state)
{
#ifdef UT_HAVE_CL
    ut_context *ctx = th_ctx();
    ut__cl *cl = NULL;
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    ut__cl_test_gpu_split(cl, true);
    sc = th_load_ok(ctx, "ml.utah", ml_scene);
    memset(&o, 0, sizeof o);
    compare(ctx, "ml composite, per pixel", sc, o);
    o.volume.method = UT_VOLUME_ISO;
    compare(ctx, "ml iso, per pixel", sc, o);
    ut__cl_test_gpu_split(cl, false);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
#else
    (void)state;
    print_message("SKIP: --engine cl --mode volume: built without OpenCL\n");
    skip();
#endif
}

/* A CT-like head of n x n x (n / 2) voxels: air 0, an ellipsoid of soft tissue 1000 with a
 * skull shell 2000 and a denser core, ripples in the tissue; spacing 1 1 2. */
static double head(int i, int j, int k, int n)
{
    double x = (i - 0.5 * (n - 1)) / (0.45 * n), y = (j - 0.5 * (n - 1)) / (0.4 * n);
    double z = (2 * k - 0.5 * (n - 1)) / (0.42 * n), r = sqrt(x * x + y * y + z * z);
    if (r > 1)
        return 0;
    if (r > 0.85)
        return 2000 + 300 * sin(9 * x);
    return 1000 + 200 * sin(7 * x + 5 * y) * cos(6 * z) + (r < 0.3 ? 1500 : 0);
}

/* The head written as type (u16 big-endian, i16 or u8 scaled to 0..255, f64) and rendered. */
static void head_case(ut_context *ctx, const char *type, int bytes, bool big, double scale)
{
    enum { N = 32 };
    static unsigned char raw[N * N * (N / 2) * 8];
    char path[512], text[2048], name[64];
    int i, j, k, b;
    size_t at = 0;
    ut_scene *sc;
    ut_render_opts o;
    for (k = 0; k < N / 2; k++)
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++) {
                double v = head(i, j, k, N) * scale;
                unsigned char w[8];
                if (bytes == 8) {
                    memcpy(w, &v, 8);
                } else {
                    long q = lround(v);
                    for (b = 0; b < bytes; b++)
                        w[b] = (unsigned char)((unsigned long)q >> (8 * b));
                }
                for (b = 0; b < bytes; b++)
                    raw[at++] = w[big ? bytes - 1 - b : b];
            }
    snprintf(path, sizeof path, "%s/head_%s.raw", th_tmpdir(), type);
    th_write_bytes(path, raw, at);
    snprintf(text, sizeof text,
             "size 40 40\ncamera from 16 -60 12 at 16 16 16 up 0 0 -1 angle 36\n"
             "light directional 0.4 1 -0.5 color 0.9 0.9 0.9\nbackground 0 0 0\n"
             "material t color 1 1 1 ka 0.3 kd 0.8 ks 0.2 shine 24\nuse t\n"
             "transfer 0 0 0 0 0\ntransfer %g 0 0 0 0\ntransfer %g 0.95 0.7 0.55 0.2\n"
             "transfer %g 0.95 0.7 0.55 0\ntransfer %g 1 0.98 0.92 0.5\n"
             "volume %s dims %d %d %d type %s%s spacing 1 1 2\n",
             550 * scale, 800 * scale, 1000 * scale, 1800 * scale, path, N, N, N / 2, type,
             big ? " endian big" : "");
    sc = th_load_ok(ctx, "head.utah", text);
    memset(&o, 0, sizeof o);
    snprintf(name, sizeof name, "head %s composite", type);
    compare(ctx, name, sc, o);
    o.volume.method = UT_VOLUME_MIP;
    snprintf(name, sizeof name, "head %s mip", type);
    compare(ctx, name, sc, o);
    o.volume.method = UT_VOLUME_ISO;
    o.volume.has_iso = true;
    o.volume.iso = 1500 * scale;
    snprintf(name, sizeof name, "head %s iso", type);
    compare(ctx, name, sc, o);
    ut_scene_free(sc);
}

static void test_head_types(void **state)
{
    ut_context *ctx = th_ctx();
    (void)state;
    need_cl(ctx);
    head_case(ctx, "u16", 2, true, 1);
    head_case(ctx, "i16", 2, false, 1);
    head_case(ctx, "u8", 1, false, 255.0 / 3500);
    head_case(ctx, "f64", 8, false, 1.0 / 3500);
    ut_context_destroy(ctx);
}

/* Two volumes side by side and overlapping in depth: drawn in order of entry. */
static void test_two_volumes(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    sc = th_load_ok(ctx, "two.utah", "camera from 0.5 -5 1 at 0.5 0 0 up 0 0 1 angle 40\n"
                    "transfer -1 0 0 0 0\ntransfer 0 0.2 0.5 0.9 0.1\ntransfer 0.7 1 0.8 0 0.6\n"
                    "field sphere 17\ntranslate 1 1 0\nfield marschner-lobb 21\n");
    memset(&o, 0, sizeof o);
    compare(ctx, "two volumes", sc, o);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_image *img;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    sc = th_load_ok(ctx, "g.utah", "field sphere 9\nsphere 0 0 0 0.3\n");
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.engine.kind = UT_ENGINE_CL;
    o.width = o.height = 8;
    th_expect_status(ctx, ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED,
                     "geometry in the volume runs on --engine cpu");
    ut_scene_free(sc);
    sc = th_load_ok(ctx, "s.utah", "field sphere 9\n");
    o.volume.method = UT_VOLUME_SPLAT;
    th_expect_status(ctx, ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED,
                     "--volume splat runs on --engine cpu");
    ut_scene_free(sc);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_marschner_lobb),
        cmocka_unit_test(test_gpu_split),
        cmocka_unit_test(test_head_types),
        cmocka_unit_test(test_two_volumes),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
