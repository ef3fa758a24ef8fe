/* test/hard/test_fb_hard.c: 16-bit framebuffer hard cases (src/hw/fmt555.c).  Oracles are
 * exact integers: round(v * 31 / 255) = (v * 31 + 127) / 255 (no ties: 255 is odd), expansion
 * by high-bit replication, and the mean of a dithered flat region against its input. */
#include "helpers.h"
#include "hw/hw.h"
#include <math.h>
#include <string.h>

/* Every 8-bit value through 5-5-5 and 5-6-5 without dither: the exact rounded level, and
 * expansion by replication (31 -> 255, 63 -> 255; each level maps back to itself). */
static void test_round_trip_every_value(void **state)
{
    uint8_t px[256 * 4];
    int v, f;
    (void)state;
    for (v = 0; v < 256; v++) {
        unsigned q5 = (unsigned)(v * 31 + 127) / 255, q6 = (unsigned)(v * 63 + 127) / 255;
        assert_int_equal(ut__fb_quantize((float)v / 255.0f, 5, false, 0, 0), q5);
        assert_int_equal(ut__fb_quantize((float)v / 255.0f, 6, false, 0, 0), q6);
    }
    assert_int_equal(ut__fb_expand(31, 5), 255);
    assert_int_equal(ut__fb_expand(63, 6), 255);
    assert_int_equal(ut__fb_expand(16, 5), 132);
    for (v = 0; v < 32; v++)       /* the levels are fixed points of quantise o expand */
        assert_int_equal(ut__fb_quantize(ut__fb_expand((unsigned)v, 5) / 255.0f, 5, false, 0, 0),
                         v);
    for (f = 0; f < 2; f++) {
        ut_fb_format fmt = f ? UT_FB_FORMAT_RGB565 : UT_FB_FORMAT_RGB555;
        for (v = 0; v < 256; v++) {
            px[4 * v] = px[4 * v + 1] = px[4 * v + 2] = (uint8_t)v;
            px[4 * v + 3] = (uint8_t)(255 - v);
        }
        ut__fb_apply_u8(px, 256, 1, 0, 0, fmt, false);
        for (v = 0; v < 256; v++) {
            unsigned q5 = (unsigned)(v * 31 + 127) / 255, q6 = (unsigned)(v * 63 + 127) / 255;
            assert_int_equal(px[4 * v], (q5 << 3) | (q5 >> 2));
            assert_int_equal(px[4 * v + 1], fmt == UT_FB_FORMAT_RGB565 ? (q6 << 2) | (q6 >> 4)
                                                                : (q5 << 3) | (q5 >> 2));
            assert_int_equal(px[4 * v + 2], (q5 << 3) | (q5 >> 2));
            assert_int_equal(px[4 * v + 3], 255 - v);       /* alpha is kept */
        }
    }
    /* the packed words: 0RRRRRGGGGGBBBBB and RRRRRGGGGGGBBBBB */
    assert_int_equal(ut__fb_pack((const float[3]){ 1, 0, 0 }, UT_FB_FORMAT_RGB555, false, 0, 0),
                     0x7c00);
    assert_int_equal(ut__fb_pack((const float[3]){ 0, 1, 0 }, UT_FB_FORMAT_RGB565, false, 0, 0),
                     0x07e0);
    assert_int_equal(ut__fb_pack((const float[3]){ 0, 0, 1 }, UT_FB_FORMAT_RGB555, false, 0, 0),
                     0x001f);
}

/* Ordered dither keeps the mean: a 64 x 64 constant image of every 8-bit value v, dithered
 * to 5 (and 6) bits and expanded, has a mean within 1/255 of v (bound in hw.h: 9/32 of a
 * step; measured worst printed).  Values on a level are not dithered at all. */
static void test_dither_keeps_mean(void **state)
{
    static float img[64 * 64 * 4];
    double worst = 0;
    int v, i, f;
    (void)state;
    for (f = 0; f < 2; f++)
        for (v = 0; v < 256; v++) {
            double sum = 0, mean;
            for (i = 0; i < 64 * 64; i++) {
                img[4 * i] = img[4 * i + 1] = img[4 * i + 2] = (float)v / 255.0f;
                img[4 * i + 3] = 1;
            }
            ut__fb_apply_f32(img, 64, 64, 0, 0, f ? UT_FB_FORMAT_RGB565 : UT_FB_FORMAT_RGB555,
                             true);
            for (i = 0; i < 64 * 64; i++)
                sum += img[4 * i + (f ? 1 : 0)] * 255.0;
            mean = sum / (64 * 64);
            if (fabs(mean - v) > worst)
                worst = fabs(mean - v);
            assert_true(fabs(mean - v) <= 1.0);
        }
    print_message("dither: worst |mean - v| = %.4f / 255\n", worst);
    assert_true(worst <= 9.0 / 32 + 1e-9);
    /* a value on a level gives that level everywhere; one between levels gives both */
    for (i = 0; i < 16; i++)
        assert_int_equal(ut__fb_quantize(132 / 255.0f, 5, true, i & 3, i >> 2), 16);
    {
        int lo = 0, hi = 0;
        for (i = 0; i < 16; i++) {
            unsigned q = ut__fb_quantize(128 / 255.0f, 5, true, i & 3, i >> 2);
            lo += q == 15;
            hi += q == 16;
        }
        assert_int_equal(lo + hi, 16);
        assert_true(lo > 0 && hi > 0);
    }
}

/* The 8-bit path (a lookup table) and the float path give the same dithered image. */
static void test_u8_equals_f32(void **state)
{
    static uint8_t b8[256 * 8 * 4];
    static float bf[256 * 8 * 4];
    int i, f;
    (void)state;
    for (f = 0; f < 2; f++) {
        for (i = 0; i < 256 * 8 * 4; i++) {
            b8[i] = (uint8_t)((i / 4 + i % 4 * 77) % 256);
            bf[i] = (float)b8[i] / 255.0f;
        }
        ut__fb_apply_u8(b8, 256, 8, 0, 0, f ? UT_FB_FORMAT_RGB565 : UT_FB_FORMAT_RGB555, true);
        ut__fb_apply_f32(bf, 256, 8, 0, 0, f ? UT_FB_FORMAT_RGB565 : UT_FB_FORMAT_RGB555, true);
        for (i = 0; i < 256 * 8 * 4; i++)
            if (i % 4 != 3)
                assert_int_equal(b8[i], lrintf(bf[i] * 255));
    }
}

/* Out-of-range and NaN inputs saturate (NaN -> 0), with and without dither. */
static void test_saturation(void **state)
{
    (void)state;
    assert_int_equal(ut__fb_quantize(-1.0f, 5, false, 0, 0), 0);
    assert_int_equal(ut__fb_quantize(2.0f, 5, true, 1, 2), 31);
    assert_int_equal(ut__fb_quantize(NAN, 6, true, 3, 3), 0);
    assert_int_equal(ut__fb_quantize(1.0f, 6, true, 3, 3), 63);
}

/* Through ut_render: --fb rgb555 leaves only expanded 5-bit levels in the image, and
 * --dither changes a Gouraud render but keeps its mean colour near the undithered one. */
static void test_render_fb(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *a = NULL, *b = NULL, *c8 = NULL;
    double ma = 0, mb = 0, m8 = 0;
    size_t i, n = 96 * 72 * 4, differ = 0;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/cube.utah", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8, &a), UT_OK);
    assert_int_equal(ut_image_create(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8, &b), UT_OK);
    assert_int_equal(ut_image_create(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8, &c8), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_GOURAUD }, c8, NULL),
                     UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .fb.format = UT_FB_FORMAT_RGB555,
                                                           .mode = UT_MODE_GOURAUD }, a, NULL),
                     UT_OK);
    assert_int_equal(ut_render(ctx, sc,
                               &(ut_render_opts){ .fb.format = UT_FB_FORMAT_RGB555,
                                                  .fb.dither = true,
                                                  .mode = UT_MODE_GOURAUD },
                               b, NULL),
                     UT_OK);
    for (i = 0; i < n; i++) {
        float ca[4], cb[4], c[4];
        int k = (int)(i % 4), x = (int)(i / 4 % 96), y = (int)(i / 4 / 96);
        unsigned va, vb;
        if (k == 3)
            continue;
        ut_image_get(a, x, y, ca);
        ut_image_get(b, x, y, cb);
        ut_image_get(c8, x, y, c);
        m8 += lrintf(c[k] * 255);
        va = (unsigned)lrintf(ca[k] * 255);
        vb = (unsigned)lrintf(cb[k] * 255);
        assert_int_equal(va, ((va >> 3) << 3) | (va >> 5));
        assert_int_equal(vb, ((vb >> 3) << 3) | (vb >> 5));
        differ += va != vb;
        ma += va;
        mb += vb;
    }
    assert_true(differ > 0);
    ma /= (double)(n * 3 / 4);
    mb /= (double)(n * 3 / 4);
    m8 /= (double)(n * 3 / 4);
    print_message("mean channel: rgba8 %.3f, rgb555 %.3f, rgb555 dithered %.3f\n", m8, ma, mb);
    assert_true(fabs(mb - m8) < 0.5);
    ut_image_free(c8);
    ut_image_free(a);
    ut_image_free(b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_every_value),
        cmocka_unit_test(test_dither_keeps_mean),
        cmocka_unit_test(test_u8_equals_f32),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_render_fb),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
