/* test/unit/test_embedding.c: what a program embedding utah relies on: the runtime version
 * matches the header; the progress callback sees rising fractions ending at exactly 1 and
 * can cancel (UT_ERR_CANCELLED, at any thread count); one image side given keeps the scene's
 * aspect; a frame that draws nothing says why; rendering into the caller's buffer with a
 * padded stride (the padding untouched, the pixels those of an ordinary image); encoding to
 * memory gives the bytes of the file; alpha is the exact sample coverage on every path. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void test_version(void **state)
{
    (void)state;
    assert_string_equal(ut_version(), UT_VERSION_STRING);
    assert_int_equal(ut_version_number(),
                     UT_VERSION_MAJOR * 10000 + UT_VERSION_MINOR * 100 + UT_VERSION_PATCH);
}

typedef struct seen { double last; int calls, stop_after; bool rising; } seen;

static bool watch(void *user, double f)
{
    seen *s = user;
    s->rising &= f > s->last && f >= 0 && f <= 1;
    s->last = f;
    s->calls++;
    return s->stop_after == 0 || s->calls < s->stop_after;
}

static const char scene[] = "size 96 64\nlight point 2 3 4\n"
                            "revolve 64 smooth 0 -1 0.5 -0.5 0.8 0 0.5 0.5 0 1\n";

static void test_progress_and_cancel(void **state)
{
    static const ut_mode modes[] = { UT_MODE_GOURAUD, UT_MODE_RAY };
    int threads, m;
    (void)state;
    for (threads = 1; threads <= 3; threads += 2)
        for (m = 0; m < 2; m++) {
            ut_context_desc d;
            ut_context *ctx = NULL;
            ut_scene *sc = NULL;
            ut_render_opts o;
            ut_image *img;
            seen s = { -1, 0, 0, true };
            memset(&d, 0, sizeof d);
            d.threads = threads;
            assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
            assert_int_equal(th_load(ctx, "p.utah", scene, &sc), UT_OK);
            img = th_image(ctx, 96, 64, UT_PIXEL_FORMAT_RGBAF32);
            memset(&o, 0, sizeof o);
            o.mode = modes[m];
            o.threads = threads;
            o.progress.fn = watch;
            o.progress.user = &s;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
            assert_true(s.rising);
            assert_true(s.last == 1.0);          /* the last call is exactly 1 */
            /* cancel at the second call: the render stops with UT_ERR_CANCELLED */
            s.last = -1;
            s.calls = 0;
            s.stop_after = 2;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_CANCELLED);
            assert_int_equal(s.calls, 2);
            assert_non_null(strstr(ut_last_error(ctx), "cancelled"));
            /* and the context renders normally afterwards */
            s.stop_after = 0;
            s.last = -1;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
            ut_image_free(img);
            ut_scene_free(sc);
            ut_context_destroy(ctx);
        }
}

static void test_one_side_keeps_aspect(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts in, out;
    (void)state;
    assert_int_equal(th_load(ctx, "a.utah", "size 640 480\nsphere 0 0 0 1\n", &sc), UT_OK);
    memset(&in, 0, sizeof in);
    in.width = 1280;
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.height, 960);
    memset(&in, 0, sizeof in);
    in.height = 101;                              /* 134.67 rounds to 135 */
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.width, 135);
    ut_scene_free(sc);
    assert_int_equal(th_load(ctx, "b.utah", "sphere 0 0 0 1\n", &sc), UT_OK);
    memset(&in, 0, sizeof in);
    in.width = 300;                               /* no scene size: square */
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.height, 300);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static const char *warning_of(const char *text, ut_mode mode)
{
    ut_context *ctx = th_ctx();
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img;
    memset(&o, 0, sizeof o);
    o.mode = mode;
    img = th_render(ctx, text, &o, &st);
    ut_image_free(img);
    ut_context_destroy(ctx);
    return st.warning;                            /* a static string */
}

static void test_empty_frame_warning(void **state)
{
    const char *w;
    (void)state;
    /* flat in y = 0, seen from +z by the object view: edge-on */
    w = warning_of("triangle 0 0 0 1 0 0 0 0 1\n", UT_MODE_FLAT);
    assert_non_null(w);
    assert_non_null(strstr(w, "edge-on"));
    /* the camera looks away from the triangle: clipped */
    w = warning_of("camera from 0 0 5 at 0 0 10\ntriangle 0 0 0 1 0 0 0 1 0\n", UT_MODE_FLAT);
    assert_non_null(w);
    assert_non_null(strstr(w, "outside the view volume"));
    w = warning_of("camera from 0 0 5 at 0 0 10\nsphere 0 0 0 1\n", UT_MODE_RAY);
    assert_non_null(w);
    assert_non_null(strstr(w, "no eye ray"));
    /* a visible triangle: no warning */
    assert_null(warning_of("triangle 0 0 0 1 0 0 0 1 0\n", UT_MODE_FLAT));
    assert_null(warning_of("sphere 0 0 0 1\n", UT_MODE_RAY));
}

static const char quad_scene[] =
    "size 8 8\nbackground 0.2 0.4 0.6\n"
    "camera from 0 0 10 at 0 0 0 up 0 1 0 ortho 8 hither 1 yon 100\n"
    "material m color 0.5 0.25 1 ka 1 kd 0\nuse m\n"
    "triangle -10 -10 0 0.25 -10 0 0.25 10 0\ntriangle -10 -10 0 0.25 10 0 -10 10 0\n";

/* The quad covers x < 0.25 in world units: pixels 0..3 of each row (x in [-4, 0)), and of
 * pixel 4 ([0, 1)) the first of its 4 x 4 sample columns (0.125): alpha 1, 1/4, then 0, the
 * colour premultiplied (unlit: the material colour times alpha); under --spd the ray tracer
 * counts the pixel's corner rays instead. */
static void test_alpha_coverage(void **state)
{
    static const struct { ut_mode mode; ut_path path; ut_engine engine; bool spd; } runs[] = {
        { UT_MODE_UNLIT, UT_PATH_FLOAT, UT_ENGINE_CPU, false },
        { UT_MODE_UNLIT, UT_PATH_FIXED, UT_ENGINE_CPU, false },
        { UT_MODE_UNLIT, UT_PATH_REF, UT_ENGINE_CPU, false },
        { UT_MODE_RAY, UT_PATH_FLOAT, UT_ENGINE_CPU, false },
        { UT_MODE_RAY, UT_PATH_FLOAT, UT_ENGINE_CPU, true },
        { UT_MODE_UNLIT, UT_PATH_FLOAT, UT_ENGINE_CL, false },
        { UT_MODE_UNLIT, UT_PATH_FIXED, UT_ENGINE_CL, false }
    };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    size_t r;
    (void)state;
    assert_int_equal(th_load(ctx, "a.utah", quad_scene, &sc), UT_OK);
    for (r = 0; r < sizeof runs / sizeof runs[0]; r++) {
        ut_render_opts o;
        ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
        int x, y;
        if (runs[r].engine == UT_ENGINE_CL && !ut_feature_available(UT_FEATURE_OPENCL)) {
            ut_image_free(img);
            continue;
        }
        memset(&o, 0, sizeof o);
        o.mode = runs[r].mode;
        o.raster.path = runs[r].path;
        o.raster.supersample = 4;
        o.engine.kind = runs[r].engine;
        o.ray.spd = runs[r].spd;
        o.width = o.height = 8;
        o.alpha = true;
        /* the ray tracer lights: ka 1 with the scene's ambient 1 and kd 0 is the colour */
        if (ut_render(ctx, sc, &o, img, NULL) != UT_OK)
            fail_msg("run %lu: %s", (unsigned long)r, ut_last_error(ctx));
        for (y = 0; y < 8; y++)
            for (x = 0; x < 8; x++) {
                /* --spd: pixel 4's corners at x = 0 (inside) and 1 (outside): 2 of 4 hit */
                float p[4], a = x < 4 ? 1.0f : x == 4 ? (runs[r].spd ? 0.5f : 0.25f) : 0.0f;
                float tol = runs[r].path == UT_PATH_FIXED ? 1.5f / 255 : 1e-6f;
                ut_image_get(img, x, y, p);
                if (fabsf(p[3] - a) > tol || fabsf(p[0] - 0.5f * a) > tol ||
                    fabsf(p[1] - 0.25f * a) > tol || fabsf(p[2] - a) > tol)
                    fail_msg("run %lu pixel (%d, %d): %g %g %g %g, expected alpha %g",
                             (unsigned long)r, x, y, p[0], p[1], p[2], p[3], a);
            }
        /* without alpha: the opaque background and alpha 1 everywhere */
        o.alpha = false;
        assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
        for (x = 0; x < 8; x++) {
            float p[4];
            ut_image_get(img, x, 3, p);
            assert_true(p[3] == 1);
            if (x > 4)
                assert_true(fabsf(p[2] - 0.6f) < 1.5f / 255);
        }
        ut_image_free(img);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A caller's RGBAF32 buffer with 3 spare floats' worth of padding per row: the render equals
 * an ordinary image's, the padding keeps its canary, and RGBA8 wraps work as well. */
static void test_wrap_stride(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *plain, *wrap = NULL, *plain8, *wrap8 = NULL;
    const int W = 8, H = 8;
    size_t stride = (size_t)W * 16 + 12, stride8 = (size_t)W * 4 + 3, i;
    unsigned char *buf = malloc(stride * H), *buf8 = malloc(stride8 * H);
    int x, y;
    (void)state;
    assert_non_null(buf);
    assert_non_null(buf8);
    memset(buf, 0xab, stride * H);
    memset(buf8, 0xab, stride8 * H);
    assert_int_equal(th_load(ctx, "w.utah", quad_scene, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    o.raster.supersample = 2;
    plain = th_image(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32);
    plain8 = th_image(ctx, W, H, UT_PIXEL_FORMAT_RGBA8);
    assert_int_equal(ut_image_wrap(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, buf, stride, &wrap),
                     UT_OK);
    assert_int_equal(ut_image_wrap(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, buf8, stride8, &wrap8),
                     UT_OK);
    assert_int_equal(ut_image_stride(wrap), stride);
    assert_int_equal(ut_render(ctx, sc, &o, plain, NULL), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &o, wrap, NULL), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &o, plain8, NULL), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &o, wrap8, NULL), UT_OK);
    for (y = 0; y < H; y++) {
        assert_memory_equal(buf + (size_t)y * stride,
                            (const unsigned char *)ut_image_cdata(plain) + (size_t)y * W * 16,
                            (size_t)W * 16);
        assert_memory_equal(buf8 + (size_t)y * stride8,
                            (const unsigned char *)ut_image_cdata(plain8) + (size_t)y * W * 4,
                            (size_t)W * 4);
        for (i = (size_t)W * 16; i < stride; i++)
            assert_int_equal(buf[(size_t)y * stride + i], 0xab);
        for (i = (size_t)W * 4; i < stride8; i++)
            assert_int_equal(buf8[(size_t)y * stride8 + i], 0xab);
    }
    {   /* the image calls honour the stride too */
        float c[4] = { 0.25f, 0.5f, 0.75f, 1 }, p[4];
        ut_image_fill(wrap, c);
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                ut_image_get(wrap, x, y, p);
                assert_true(p[0] == 0.25f && p[3] == 1);
            }
        assert_int_equal(buf[stride - 1], 0xab);
    }
    ut_image_free(wrap8);
    assert_int_equal(ut_image_wrap(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, buf, W * 16 - 4, &wrap8),
                     UT_ERR_RANGE);              /* shorter than a row */
    assert_null(wrap8);
    assert_int_equal(ut_image_wrap(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, buf, W * 16 + 2, &wrap8),
                     UT_ERR_RANGE);              /* not a whole number of floats */
    ut_image_free(wrap);
    ut_image_free(plain);
    ut_image_free(plain8);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    free(buf);
    free(buf8);
}

/* ut_image_encode gives exactly the bytes ut_image_write puts in the file, for every format
 * this build writes; PNG with straight alpha divides premultiplied colours by alpha. */
static void test_encode_memory(void **state)
{
    static const struct { ut_file_format f; const char *ext; ut_feature need; } fmts[] = {
        { UT_FILE_FORMAT_PPM, "ppm", 0 }, { UT_FILE_FORMAT_RGBX, "rgbx", 0 },
        { UT_FILE_FORMAT_PNG, "png", UT_FEATURE_PNG },
        { UT_FILE_FORMAT_EXR, "exr", UT_FEATURE_EXR }
    };
    ut_context *ctx = th_ctx();
    ut_image *img = th_gradient_hdr(ctx, 13, 7);
    const char *dir = th_fresh_dir("encode");
    size_t i;
    (void)state;
    for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
        ut_write_opts o;
        void *data = NULL;
        size_t n = 0, fn = 0;
        char name[32];
        unsigned char *file;
        memset(&o, 0, sizeof o);
        o.format = fmts[i].f;
        if (fmts[i].need && !ut_feature_available(fmts[i].need)) {
            assert_int_equal(ut_image_encode(img, &o, &data, &n), UT_ERR_UNSUPPORTED);
            assert_null(data);
            continue;
        }
        snprintf(name, sizeof name, "e.%s", fmts[i].ext);
        assert_int_equal(ut_image_write(img, th_join(dir, name), &o), UT_OK);
        assert_int_equal(ut_image_encode(img, &o, &data, &n), UT_OK);
        file = th_slurp(th_join(dir, name), &fn);
        assert_int_equal(n, fn);
        assert_memory_equal(data, file, n);
        free(file);
        ut_buffer_free(ctx, data);
    }
    {
        ut_write_opts o;
        void *data = NULL;
        size_t n;
        memset(&o, 0, sizeof o);
        assert_int_equal(ut_image_encode(img, &o, &data, &n), UT_ERR_ARG);   /* no format */
    }
    if (ut_feature_available(UT_FEATURE_PNG)) {     /* straight alpha in PNG */
        ut_image *pm = th_image(ctx, 2, 1, UT_PIXEL_FORMAT_RGBAF32), *back = NULL;
        float a[4] = { 0.2f, 0.1f, 0.05f, 0.25f }, z[4] = { 0, 0, 0, 0 }, p[4];
        ut_write_opts o;
        ut_image_set(pm, 0, 0, a);
        ut_image_set(pm, 1, 0, z);
        memset(&o, 0, sizeof o);
        o.png_alpha = true;
        o.premultiplied = true;
        assert_int_equal(ut_image_write(pm, th_join(dir, "a.png"), &o), UT_OK);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "a.png"), &back), UT_OK);
        ut_image_get(back, 0, 0, p);
        assert_true(fabsf(p[0] - 0.8f) < 1.0f / 255 && fabsf(p[1] - 0.4f) < 1.0f / 255);
        assert_true(fabsf(p[3] - 0.25f) < 1.0f / 255);
        ut_image_get(back, 1, 0, p);
        assert_true(p[0] == 0 && p[3] == 0);
        ut_image_free(back);
        ut_image_free(pm);
    }
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alpha_coverage),
        cmocka_unit_test(test_wrap_stride),
        cmocka_unit_test(test_encode_memory),
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_progress_and_cancel),
        cmocka_unit_test(test_one_side_keeps_aspect),
        cmocka_unit_test(test_empty_frame_warning),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
