/* test/unit/test_output_range.c: the output range (ut_fb_opts.range_lo/hi, the course's
 * "better results: 32 <= R, G, B <= 230") against its definition: on RGBAF32 each colour
 * channel is (lo + clamp(c) (hi - lo)) / 255, on RGBA8 each byte v of the plain render
 * becomes round(lo + v (hi - lo) / 255) (computed here in double), alpha untouched, on every
 * path; impossible ranges are refused naming the field. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char scene_text[] =
    "size 24 16\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 ortho 24 hither 1 "
    "yon 100\nmaterial m color 0.8 0.6 0.4\nlight directional 0 -0.3 -1 color 1.5 1 0.5\n"
    "triangle -9 -7 0 10 -5 0 2 7 0\n";

static void test_range_f32(void **state)
{
    static const ut_path paths[3] = { UT_PATH_FLOAT, UT_PATH_FIXED, UT_PATH_REF };
    ut_context *ctx = th_ctx();
    int p, x, y, k;
    (void)state;
    for (p = 0; p < 3; p++) {
        ut_render_opts o = { .mode = UT_MODE_GOURAUD };
        ut_image *plain, *mapped;
        o.raster.path = paths[p];
        plain = th_render(ctx, scene_text, &o, NULL);
        o.fb.range_lo = 32;
        o.fb.range_hi = 230;
        mapped = th_render(ctx, scene_text, &o, NULL);
        assert_non_null(plain);
        assert_non_null(mapped);
        for (y = 0; y < 16; y++)
            for (x = 0; x < 24; x++) {
                float a[4], b[4];
                ut_image_get(plain, x, y, a);
                ut_image_get(mapped, x, y, b);
                for (k = 0; k < 3; k++) {
                    double c = a[k] < 0 ? 0 : a[k] > 1 ? 1 : a[k];
                    assert_true(fabs(b[k] - (32 + c * 198) / 255) < 1e-6);
                }
                assert_true(a[3] == b[3]);
            }
        ut_image_free(plain);
        ut_image_free(mapped);
    }
    ut_context_destroy(ctx);
}

static void test_range_u8(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *plain = th_image(ctx, 24, 16, UT_PIXEL_FORMAT_RGBA8);
    ut_image *mapped = th_image(ctx, 24, 16, UT_PIXEL_FORMAT_RGBA8);
    ut_render_opts o = { .mode = UT_MODE_GOURAUD };
    const uint8_t *a, *b;
    int lo, i, saw_lo = 0, saw_hi = 0;
    (void)state;
    assert_int_equal(th_load(ctx, "r.utah", scene_text, &sc), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &o, plain, NULL), UT_OK);
    for (lo = 0; lo <= 32; lo += 32) {
        int hi = lo ? 230 : 100;
        o.fb.range_lo = lo;
        o.fb.range_hi = hi;
        assert_int_equal(ut_render(ctx, sc, &o, mapped, NULL), UT_OK);
        a = ut_image_data(plain);
        b = ut_image_data(mapped);
        for (i = 0; i < 24 * 16 * 4; i++) {
            int want = i % 4 == 3 ? a[i] : (int)floor(lo + a[i] * (hi - lo) / 255.0 + 0.5);
            assert_int_equal(b[i], want);
            saw_lo += i % 4 != 3 && b[i] == lo;
            saw_hi += i % 4 != 3 && a[i] == 255 && b[i] == hi;
        }
    }
    assert_true(saw_lo > 0);     /* the black background */
    assert_true(saw_hi > 0);     /* the saturated red of the 1.5 light */
    ut_image_free(plain);
    ut_image_free(mapped);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_range_refused(void **state)
{
    static const int bad[4][2] = { { 230, 32 }, { 40, 40 }, { -1, 200 }, { 0, 256 } };
    ut_context *ctx = th_ctx();
    ut_render_opts o, out;
    int i;
    (void)state;
    for (i = 0; i < 4; i++) {
        memset(&o, 0, sizeof o);
        o.fb.range_lo = bad[i][0];
        o.fb.range_hi = bad[i][1];
        assert_int_equal(ut_render_opts_resolve(ctx, NULL, &o, &out), UT_ERR_RANGE);
        assert_non_null(strstr(ut_last_error(ctx), "fb.range"));
    }
    memset(&o, 0, sizeof o);
    assert_int_equal(ut_render_opts_resolve(ctx, NULL, &o, &out), UT_OK);
    assert_int_equal(out.fb.range_lo, 0);
    assert_int_equal(out.fb.range_hi, 255);
    ut_context_destroy(ctx);
}

/* The .utah setting "render range LO HI" is the option's default; a bad one is refused with
 * its line. */
static void test_range_setting(void **state)
{
    char text[1024];
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_GOURAUD };
    ut_image *a, *b;
    int x, y;
    (void)state;
    snprintf(text, sizeof text, "%srender range 32 230\n", scene_text);
    a = th_render(ctx, text, &o, NULL);
    o.fb.range_lo = 32;
    o.fb.range_hi = 230;
    b = th_render(ctx, scene_text, &o, NULL);
    for (y = 0; y < 16; y++)
        for (x = 0; x < 24; x++) {
            float ca[4], cb[4];
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            assert_true(memcmp(ca, cb, sizeof ca) == 0);
        }
    ut_image_free(a);
    ut_image_free(b);
    th_expect_fail("r.utah", "render range 230 32\n", UT_ERR_RANGE, "r.utah:1:");
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_range_f32),
        cmocka_unit_test(test_range_u8),
        cmocka_unit_test(test_range_refused),
        cmocka_unit_test(test_range_setting),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
