/* test/unit/test_image_formats.c: every pixel format's get/set round trip and conversions.
 * Oracles are exact integers: round(c * 255) for 8 bits, high-bit replication
 * (c << 3 | c >> 2) for 5-bit fields and (c << 2 | c >> 4) for 6-bit ones. */
#include "helpers.h"
#include <math.h>
#include <string.h>

static void test_create_limits(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = (ut_image *)1;
    (void)state;
    assert_int_equal(ut_image_create(ctx, 0, 4, UT_PIXEL_FORMAT_RGBA8, &img), UT_ERR_RANGE);
    assert_null(img);
    assert_non_null(strstr(ut_last_error(ctx), "width"));
    assert_int_equal(ut_image_create(ctx, 4, 65537, UT_PIXEL_FORMAT_RGBA8, &img), UT_ERR_RANGE);
    assert_non_null(strstr(ut_last_error(ctx), "height"));
    assert_int_equal(ut_image_create(ctx, 4, 4, (ut_pixel_format)99, &img), UT_ERR_RANGE);
    assert_int_equal(ut_image_create(ctx, 4, 4, UT_PIXEL_FORMAT_RGBA8, NULL), UT_ERR_ARG);
    /* The default format is RGBA8; sizes and strides follow the pixel size; zero-filled. */
    img = th_image(ctx, 3, 2, UT_PIXEL_FORMAT_DEFAULT);
    assert_int_equal(ut_image_format(img), UT_PIXEL_FORMAT_RGBA8);
    assert_int_equal(ut_image_width(img), 3);
    assert_int_equal(ut_image_height(img), 2);
    assert_int_equal(ut_image_stride(img), 12);
    {
        const unsigned char *p = ut_image_cdata(img);
        int i;
        for (i = 0; i < 24; i++)
            assert_int_equal(p[i], 0);
    }
    ut_image_free(img);
    assert_int_equal(ut_image_pixel_size(UT_PIXEL_FORMAT_RGB555), 2);
    assert_int_equal(ut_image_pixel_size(UT_PIXEL_FORMAT_RGB565), 2);
    assert_int_equal(ut_image_pixel_size(UT_PIXEL_FORMAT_RGBAF32), 16);
    assert_int_equal(ut_image_pixel_size(UT_PIXEL_FORMAT_DEPTH32F), 4);
    assert_int_equal(ut_image_pixel_size(UT_PIXEL_FORMAT_DEFAULT), 0);
    ut_image_free(NULL);
    ut_context_destroy(ctx);
}

/* All 256 8-bit values: set(v / 255) stores v; get gives v / 255; set(get) is the identity. */
static void test_rgba8_all_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 256, 1, UT_PIXEL_FORMAT_RGBA8);
    const unsigned char *p = ut_image_cdata(img);
    int v;
    (void)state;
    for (v = 0; v < 256; v++) {
        float c[4] = {v / 255.0f, (255 - v) / 255.0f, v / 255.0f, (255 - v) / 255.0f};
        ut_image_set(img, v, 0, c);
    }
    for (v = 0; v < 256; v++) {
        float c[4];
        assert_int_equal(p[4 * v + 0], v);
        assert_int_equal(p[4 * v + 1], 255 - v);
        assert_int_equal(p[4 * v + 2], v);
        assert_int_equal(p[4 * v + 3], 255 - v);
        ut_image_get(img, v, 0, c);
        assert_true(c[0] == v / 255.0f);
        assert_true(c[1] == (255 - v) / 255.0f);
        ut_image_set(img, v, 0, c);
        assert_int_equal(p[4 * v + 0], v);
        assert_int_equal(p[4 * v + 3], 255 - v);
    }
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* round(c * 255) next to the rounding boundaries (k + 0.5) / 255: mid is the float nearest
 * the boundary, so the float below it lies below the boundary (-> k) and the float above it
 * lies above (-> k + 1), whatever the side mid itself falls on. */
static void test_rgba8_rounding(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBA8);
    const unsigned char *p = ut_image_cdata(img);
    int k;
    (void)state;
    for (k = 0; k < 255; k++) {
        float mid = (float)((k + 0.5) / 255.0);
        float c[4] = {nextafterf(mid, 0.0f), nextafterf(mid, 1.0f), 0, 0};
        ut_image_set(img, 0, 0, c);
        assert_int_equal(p[0], k);
        assert_int_equal(p[1], k + 1);
    }
    ut_image_free(img);
    ut_context_destroy(ctx);
}

static void test_clamp_and_nan(void **state)
{
    ut_context *ctx = th_ctx();
    ut_pixel_format fmts[3] = { UT_PIXEL_FORMAT_RGBA8, UT_PIXEL_FORMAT_RGB555,
                                UT_PIXEL_FORMAT_RGB565 };
    int f;
    (void)state;
    for (f = 0; f < 3; f++) {
        ut_image *img = th_image(ctx, 1, 1, fmts[f]);
        float c[4] = {-0.5f, 7.0f, NAN, INFINITY}, g[4];
        ut_image_set(img, 0, 0, c);
        ut_image_get(img, 0, 0, g);
        assert_true(g[0] == 0.0f);               /* clamped below */
        assert_true(g[1] == 1.0f);               /* clamped above */
        assert_true(g[2] == 0.0f);               /* NaN stores as 0 */
        if (fmts[f] == UT_PIXEL_FORMAT_RGBA8)
            assert_true(g[3] == 1.0f);           /* +Inf clamps to 1 */
        else
            assert_true(g[3] == 1.0f);           /* no alpha: reads as 1 */
        c[1] = -INFINITY;
        ut_image_set(img, 0, 0, c);
        ut_image_get(img, 0, 0, g);
        assert_true(g[1] == 0.0f);
        ut_image_free(img);
    }
    {   /* float formats keep HDR and negative values, but not NaN */
        ut_image *img = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBAF32);
        float c[4] = {-2.5f, 1e6f, NAN, 0.25f}, g[4];
        ut_image_set(img, 0, 0, c);
        ut_image_get(img, 0, 0, g);
        assert_true(g[0] == -2.5f && g[1] == 1e6f && g[2] == 0.0f && g[3] == 0.25f);
        ut_image_free(img);
        img = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_DEPTH32F);
        c[0] = 12.5f;
        ut_image_set(img, 0, 0, c);
        ut_image_get(img, 0, 0, g);
        assert_true(g[0] == 12.5f && g[1] == 12.5f && g[2] == 12.5f && g[3] == 1.0f);
        c[0] = NAN;
        ut_image_set(img, 0, 0, c);
        ut_image_get(img, 0, 0, g);
        assert_true(g[0] == 0.0f);
        ut_image_free(img);
    }
    ut_context_destroy(ctx);
}

/* Every 5-bit value in every field of RGB555 and RGB565, and every 6-bit green of RGB565:
 * the stored bit pattern, the high-bit-replicated read and the set(get) identity. */
static void test_packed_all_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *i555 = th_image(ctx, 64, 1, UT_PIXEL_FORMAT_RGB555);
    ut_image *i565 = th_image(ctx, 64, 1, UT_PIXEL_FORMAT_RGB565);
    const uint16_t *p555 = ut_image_cdata(i555), *p565 = ut_image_cdata(i565);
    int v;
    (void)state;
    for (v = 0; v < 32; v++) {
        float e5 = (float)((v << 3) | (v >> 2)) / 255.0f;
        float c[4] = {e5, e5, e5, 1.0f}, g[4];
        int e = (v << 3) | (v >> 2);
        if (v == 31)
            assert_int_equal(e, 255);
        /* From the exact 8-bit expansion, each field stores v. */
        ut_image_set(i555, v, 0, c);
        assert_int_equal(p555[v], (v << 10) | (v << 5) | v);
        assert_int_equal(p555[v] >> 15, 0);      /* bit 15 unused */
        ut_image_get(i555, v, 0, g);
        assert_true(g[0] == e / 255.0f && g[1] == e / 255.0f && g[2] == e / 255.0f);
        assert_true(g[3] == 1.0f);
        /* Fields independently: red only, green only, blue only. */
        {
            float r[4] = {e5, 0, 0, 1}, gr[4] = {0, e5, 0, 1}, b[4] = {0, 0, e5, 1};
            ut_image_set(i555, v, 0, r);
            assert_int_equal(p555[v], v << 10);
            ut_image_set(i555, v, 0, gr);
            assert_int_equal(p555[v], v << 5);
            ut_image_set(i555, v, 0, b);
            assert_int_equal(p555[v], v);
            ut_image_set(i565, v, 0, r);
            assert_int_equal(p565[v], v << 11);
            ut_image_set(i565, v, 0, b);
            assert_int_equal(p565[v], v);
        }
        /* The 8-bit-style value v / 31 also lands on v. */
        {
            float q[4] = {v / 31.0f, v / 31.0f, v / 31.0f, 1};
            ut_image_set(i565, v, 0, q);
            assert_int_equal(p565[v] >> 11, v);
            assert_int_equal(p565[v] & 31, v);
            ut_image_get(i565, v, 0, g);
            assert_true(g[0] == e / 255.0f && g[2] == e / 255.0f);
            ut_image_set(i565, v, 0, g);
            assert_int_equal(p565[v] >> 11, v);
        }
    }
    for (v = 0; v < 64; v++) {
        int e = (v << 2) | (v >> 4);
        float c[4] = {0, e / 255.0f, 0, 1}, g[4];
        if (v == 63)
            assert_int_equal(e, 255);
        ut_image_set(i565, v, 0, c);
        assert_int_equal(p565[v], v << 5);
        ut_image_get(i565, v, 0, g);
        assert_true(g[1] == e / 255.0f);
        ut_image_set(i565, v, 0, g);
        assert_int_equal(p565[v], v << 5);
    }
    ut_image_free(i555);
    ut_image_free(i565);
    ut_context_destroy(ctx);
}

static void test_out_of_range_and_fill(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 3, 2, UT_PIXEL_FORMAT_RGBAF32);
    float c[4] = {0.1f, 0.2f, 0.3f, 0.4f}, g[4] = {9, 9, 9, 9};
    int x, y;
    (void)state;
    ut_image_set(img, -1, 0, c);                 /* no-ops */
    ut_image_set(img, 3, 0, c);
    ut_image_set(img, 0, 2, c);
    ut_image_get(img, 0, -1, g);
    assert_true(g[0] == 0 && g[1] == 0 && g[2] == 0 && g[3] == 0);
    ut_image_get(img, 0, 0, g);
    assert_true(g[0] == 0 && g[3] == 0);
    ut_image_fill(img, c);
    for (y = 0; y < 2; y++)
        for (x = 0; x < 3; x++) {
            ut_image_get(img, x, y, g);
            assert_true(g[0] == 0.1f && g[1] == 0.2f && g[2] == 0.3f && g[3] == 0.4f);
        }
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Row 0 is the top row: pixel (x, y) lives at byte y * stride + x * size. */
static void test_layout(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 5, 3, UT_PIXEL_FORMAT_RGBA8);
    const unsigned char *p = ut_image_cdata(img);
    float c[4] = {1, 0, 0, 1};
    (void)state;
    ut_image_set(img, 4, 2, c);
    assert_int_equal(p[2 * 20 + 4 * 4], 255);
    assert_int_equal(p[2 * 20 + 4 * 4 + 1], 0);
    assert_int_equal(p[2 * 20 + 4 * 4 + 3], 255);
    assert_int_equal(p[0], 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

static void test_convert(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *src = th_image(ctx, 32, 2, UT_PIXEL_FORMAT_RGBA8), *f = NULL, *back = NULL,
             *p565 = NULL;
    const unsigned char *a, *b;
    int x, i;
    (void)state;
    for (x = 0; x < 32; x++) {
        float c[4] = {x / 31.0f, (31 - x) / 31.0f, 0.5f, x / 31.0f};
        ut_image_set(src, x, 0, c);
        ut_image_set(src, x, 1, c);
    }
    assert_int_equal(ut_image_convert(src, UT_PIXEL_FORMAT_RGBAF32, &f), UT_OK);
    assert_int_equal(ut_image_format(f), UT_PIXEL_FORMAT_RGBAF32);
    assert_int_equal(ut_image_convert(f, UT_PIXEL_FORMAT_RGBA8, &back), UT_OK);
    a = ut_image_cdata(src);
    b = ut_image_cdata(back);
    for (i = 0; i < 32 * 2 * 4; i++)
        assert_int_equal(a[i], b[i]);            /* 8 -> float -> 8 is exact */
    /* RGBA8 -> RGB565: each field is round(v8 / 255 * 31), alpha is lost (reads 1). */
    assert_int_equal(ut_image_convert(src, UT_PIXEL_FORMAT_RGB565, &p565), UT_OK);
    for (x = 0; x < 32; x++) {
        float g[4];
        uint16_t v = ((const uint16_t *)ut_image_cdata(p565))[x];
        int want_r = (int)floor(a[4 * x] / 255.0 * 31 + 0.5);
        assert_int_equal(v >> 11, want_r);
        ut_image_get(p565, x, 0, g);
        assert_true(g[3] == 1.0f);
    }
    ut_image_free(src);
    ut_image_free(f);
    ut_image_free(back);
    ut_image_free(p565);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_limits),
        cmocka_unit_test(test_rgba8_all_values),
        cmocka_unit_test(test_rgba8_rounding),
        cmocka_unit_test(test_clamp_and_nan),
        cmocka_unit_test(test_packed_all_values),
        cmocka_unit_test(test_out_of_range_and_fill),
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_convert),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
