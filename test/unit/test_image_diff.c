/* test/unit/test_image_diff.c: ut_image_diff against analytic values: identity (rmse 0, psnr
 * infinite), a constant offset in one channel (its rmse is the offset, the overall rmse is
 * offset / sqrt(channels)), the max-abs location and the 1/510 differing-pixel threshold. */
#include "helpers.h"
#include <math.h>
#include <string.h>

/* Pixel values with variation in every channel, all well inside [0.1, 0.8]. */
static void fill_pattern(ut_image *img)
{
    int x, y;
    for (y = 0; y < ut_image_height(img); y++)
        for (x = 0; x < ut_image_width(img); x++) {
            float c[4] = {0.1f + 0.01f * x, 0.2f + 0.02f * y, 0.5f, 0.25f + 0.001f * (x * y)};
            ut_image_set(img, x, y, c);
        }
}

static void test_identity(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 17, 9, UT_PIXEL_FORMAT_RGBAF32);
    ut_diff d;
    int c;
    (void)state;
    fill_pattern(a);
    assert_int_equal(ut_image_diff(a, a, &d), UT_OK);
    assert_int_equal(d.channels, 4);
    for (c = 0; c < 4; c++) {
        assert_true(d.rmse[c] == 0.0);
        assert_true(d.max_abs[c] == 0.0);
    }
    assert_true(d.rmse_all == 0.0 && d.max_abs_all == 0.0);
    assert_true(isinf(d.psnr) && d.psnr > 0);
    assert_int_equal(d.pixels_differing, 0);
    assert_int_equal(d.worst_x, 0);
    assert_int_equal(d.worst_y, 0);
    ut_image_free(a);
    ut_context_destroy(ctx);
}

/* A constant offset of 0.1 in green: rmse[G] = max_abs[G] = 0.1, the other channels 0,
 * rmse_all = 0.1 / sqrt(3) over R, G, B (a has no alpha, so alpha is not compared),
 * psnr = 20 log10(sqrt(3) / 0.1), and every pixel differs. */
static void test_constant_offset(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 16, 8, UT_PIXEL_FORMAT_RGB565),
             *b = th_image(ctx, 16, 8, UT_PIXEL_FORMAT_RGBAF32);
    ut_diff d;
    int x, y;
    (void)state;
    fill_pattern(a);                       /* quantized to 5/6/5 bits */
    for (y = 0; y < 8; y++)
        for (x = 0; x < 16; x++) {
            float c[4];
            ut_image_get(a, x, y, c);      /* b holds a's values exactly, plus the offset */
            c[1] += 0.1f;
            c[3] = 0.3f;                   /* would differ, but is not compared */
            ut_image_set(b, x, y, c);
        }
    assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
    assert_int_equal(d.channels, 3);
    assert_true(fabs(d.rmse[1] - 0.1) < 1e-7);
    assert_true(fabs(d.max_abs[1] - 0.1) < 1e-7);
    assert_true(d.rmse[0] == 0.0 && d.rmse[2] == 0.0 && d.rmse[3] == 0.0);
    assert_true(d.max_abs[0] == 0.0 && d.max_abs[3] == 0.0);
    assert_true(fabs(d.rmse_all - 0.1 / sqrt(3.0)) < 1e-7);
    assert_true(fabs(d.max_abs_all - 0.1) < 1e-7);
    assert_true(fabs(d.psnr - 20.0 * log10(sqrt(3.0) / 0.1)) < 1e-5);
    assert_int_equal(d.pixels_differing, 16 * 8);
    /* Symmetric. */
    assert_int_equal(ut_image_diff(b, a, &d), UT_OK);
    assert_true(fabs(d.rmse_all - 0.1 / sqrt(3.0)) < 1e-7);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

/* Two RGBA images: 4 channels; the same offset gives 0.1 / sqrt(4). */
static void test_four_channels(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 5, 5, UT_PIXEL_FORMAT_RGBAF32),
             *b = th_image(ctx, 5, 5, UT_PIXEL_FORMAT_RGBAF32);
    ut_diff d;
    static const float ca[4] = {0.25f, 0.5f, 0.75f, 0.5f}, cb[4] = {0.25f, 0.5f, 0.75f, 0.625f};
    (void)state;
    ut_image_fill(a, ca);
    ut_image_fill(b, cb);                   /* alpha off by 0.125, exact in float */
    assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
    assert_int_equal(d.channels, 4);
    assert_true(d.rmse[3] == 0.125 && d.max_abs[3] == 0.125);
    assert_true(d.rmse_all == 0.125 / 2);
    assert_true(fabs(d.psnr - 20.0 * log10(16.0)) < 1e-9);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

/* The worst pixel is where max_abs_all occurs, the first one in scan order on ties. */
static void test_worst_location(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 10, 8, UT_PIXEL_FORMAT_RGBAF32),
             *b = th_image(ctx, 10, 8, UT_PIXEL_FORMAT_RGBAF32);
    ut_diff d;
    float c[4] = {0.5f, 0.5f, 0.5f, 1.0f};
    (void)state;
    ut_image_fill(a, c);
    ut_image_fill(b, c);
    c[2] = 0.75f;                           /* 0.25 in blue at (7, 6) and (5, 3) */
    ut_image_set(b, 7, 6, c);
    ut_image_set(b, 5, 3, c);
    c[2] = 0.5f;
    c[0] = 0.625f;                          /* a smaller one earlier, at (1, 0) */
    ut_image_set(b, 1, 0, c);
    assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
    assert_true(d.max_abs_all == 0.25 && d.max_abs[2] == 0.25 && d.max_abs[0] == 0.125);
    assert_int_equal(d.worst_x, 5);
    assert_int_equal(d.worst_y, 3);
    assert_int_equal(d.pixels_differing, 3);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

/* pixels_differing counts differences above half an 8-bit step: one step (1/255) counts, a
 * difference of exactly 1/510 does not. */
static void test_differing_threshold(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 8, 4, UT_PIXEL_FORMAT_RGBA8),
             *b = th_image(ctx, 8, 4, UT_PIXEL_FORMAT_RGBA8);
    ut_image *f = th_image(ctx, 2, 1, UT_PIXEL_FORMAT_RGBAF32),
             *g = th_image(ctx, 2, 1, UT_PIXEL_FORMAT_RGBAF32);
    unsigned char *pb = ut_image_data(b);
    ut_diff d;
    float c[4] = {0, 0, 0, 0};
    double want;
    (void)state;
    pb[4 * 3 + 0] = 1;                      /* pixel 3: red one step */
    pb[4 * 9 + 2] = 1;                      /* pixel 9: blue one step */
    pb[4 * 9 + 3] = 1;                      /*          and alpha */
    assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
    assert_int_equal(d.pixels_differing, 2);
    want = sqrt(3.0 / (32.0 * 4)) / 255.0;
    assert_true(fabs(d.rmse_all - want) < 1e-6 * want);   /* v / 255 is a float */
    assert_true(fabs(d.max_abs_all - 1 / 255.0) < 1e-9);
    /* Exactly half a step (as a double of the float) is not a difference. */
    ut_image_set(f, 0, 0, c);
    ut_image_set(f, 1, 0, c);
    c[0] = (float)(1.0 / 510.0);
    ut_image_set(g, 0, 0, c);
    c[0] = (float)(1.0 / 255.0);
    ut_image_set(g, 1, 0, c);
    assert_int_equal(ut_image_diff(f, g, &d), UT_OK);
    assert_int_equal(d.pixels_differing, (float)(1.0 / 510.0) > 1.0 / 510.0 ? 2 : 1);
    ut_image_free(a);
    ut_image_free(b);
    ut_image_free(f);
    ut_image_free(g);
    ut_context_destroy(ctx);
}

static void test_errors_and_nan(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *a = th_image(ctx, 4, 3, UT_PIXEL_FORMAT_RGBAF32),
             *b = th_image(ctx, 3, 4, UT_PIXEL_FORMAT_RGBAF32);
    ut_image *c2 = th_image(ctx, 4, 3, UT_PIXEL_FORMAT_RGBAF32);
    ut_diff d;
    float *p;
    (void)state;
    assert_int_equal(ut_image_diff(a, b, &d), UT_ERR_ARG);
    assert_non_null(strstr(ut_last_error(ctx), "4 x 3 against 3 x 4"));
    assert_int_equal(ut_image_diff(a, NULL, &d), UT_ERR_ARG);
    assert_int_equal(ut_image_diff(a, c2, NULL), UT_ERR_ARG);
    assert_int_equal(ut_image_diff(NULL, a, &d), UT_ERR_ARG);
    /* A NaN written straight into the data (set would store 0) never passes a tolerance. */
    p = ut_image_data(a);
    p[5] = NAN;
    assert_int_equal(ut_image_diff(a, c2, &d), UT_OK);
    assert_true(isinf(d.rmse[1]) && isinf(d.rmse_all));
    assert_true(d.psnr < 0 || isnan(d.psnr) || isinf(d.psnr));
    assert_false(d.rmse_all <= 0.5);
    assert_int_equal(d.worst_x, 1);
    assert_int_equal(d.worst_y, 0);
    /* NaN against NaN counts as equal. */
    ((float *)ut_image_data(c2))[5] = NAN;
    assert_int_equal(ut_image_diff(a, c2, &d), UT_OK);
    assert_true(d.rmse_all == 0.0);
    ut_image_free(a);
    ut_image_free(b);
    ut_image_free(c2);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identity),
        cmocka_unit_test(test_constant_offset),
        cmocka_unit_test(test_four_channels),
        cmocka_unit_test(test_worst_location),
        cmocka_unit_test(test_differing_threshold),
        cmocka_unit_test(test_errors_and_nan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
