/* test/unit/test_image_exr.c: OpenEXR files: write + read round trips (float exact, half
 * within 2^-11 relative, RGB without alpha), reader inputs made independently by OpenEXRCore
 * called directly (scanline and tiled, data windows, channel types) and malformed files.
 * Prints "SKIP: ..." and skips when EXR is not built in. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef UT_HAVE_EXR
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <openexr.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif

/* ---- EXR -------------------------------------------------------------------------------- */

static void check_exr_round_trip(bool use_float)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir(use_float ? "exrf" : "exrh");
    ut_image *img = th_gradient_hdr(ctx, 67, 35), *rd = NULL;
    ut_write_opts o = {0};
    int x, y, c, inexact = 0;
    o.exr_float = use_float;
    assert_int_equal(ut_image_write(img, th_join(dir, "a.exr"), &o), UT_OK);
    assert_int_equal(th_count_entries(dir), 1);
    assert_int_equal(ut_image_read(ctx, th_join(dir, "a.exr"), &rd), UT_OK);
    assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBAF32);
    assert_int_equal(ut_image_width(rd), 67);
    assert_int_equal(ut_image_height(rd), 35);
    for (y = 0; y < 35; y++)
        for (x = 0; x < 67; x++) {
            float a[4], b[4];
            ut_image_get(img, x, y, a);
            ut_image_get(rd, x, y, b);
            for (c = 0; c < 4; c++) {
                /* half: 11 significant bits, round to nearest: |error| <= 2^-11 |v| for
                 * normal values; below 2^-14 the spacing is 2^-24 (subnormals). */
                double tol = use_float ? 0 : fmax(fabs(a[c]) * ldexp(1, -11), ldexp(1, -25));
                if (fabs((double)a[c] - b[c]) > tol)
                    fail_msg("%s (%d, %d) channel %d: wrote %.9g, read %.9g",
                             use_float ? "float" : "half", x, y, c, a[c], b[c]);
                inexact += a[c] != b[c];
            }
        }
    if (!use_float)
        assert_true(inexact > 0);   /* it really was stored as half */
    ut_image_free(rd);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_exr_float_exact(void **state)
{
    (void)state;
    if (!th_need(UT_FEATURE_EXR, "exr float round trip"))
        skip();
    check_exr_round_trip(true);
}

static void test_exr_half(void **state)
{
    (void)state;
    if (!th_need(UT_FEATURE_EXR, "exr half round trip"))
        skip();
    check_exr_round_trip(false);
}

/* An image without alpha writes R, G, B only; reading gives alpha 1. */
static void test_exr_rgb_only(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    float c[4];
    (void)state;
    if (!th_need(UT_FEATURE_EXR, "exr rgb"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("exrrgb");
    img = th_image(ctx, 3, 2, UT_PIXEL_FORMAT_RGB565);
    {
        float v[4] = {1, 0, 1, 0};
        ut_image_set(img, 2, 1, v);
    }
    assert_int_equal(ut_image_write(img, th_join(dir, "a.exr"), NULL), UT_OK);
    assert_int_equal(ut_image_read(ctx, th_join(dir, "a.exr"), &rd), UT_OK);
    ut_image_get(rd, 2, 1, c);
    assert_true(c[0] == 1.0f && c[1] == 0.0f && c[2] == 1.0f && c[3] == 1.0f);
    ut_image_get(rd, 0, 0, c);
    assert_true(c[0] == 0.0f && c[3] == 1.0f);
    ut_image_free(rd);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

#ifdef UT_HAVE_EXR
typedef struct tchan { const char *name; exr_pixel_type_t type; } tchan;

/* The value the direct writer stores in channel `name` at data-window pixel (x, y): exact in
 * half (below 2048, multiples of 1/4), float and uint. */
static float tval(const char *name, int x, int y)
{
    switch (name[0]) {
    case 'R': return 0.25f * x - 3.0f;
    case 'G': return 0.5f * y;
    case 'B': return (float)((x + 2 * y) % 7);
    case 'A': return (float)(x + 10 * y);
    case 'Y': return (float)(x + 100 * y);
    default: return -1.0f;
    }
}

/* Write an EXR with OpenEXRCore directly: data window origin (ox, oy), scanline or tiled. */
static void exr_direct(const char *path, int w, int h, int ox, int oy, int tile_w, int tile_h,
                       exr_compression_t comp, const tchan *ch, int nch)
{
    exr_context_t ec = NULL;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_attr_box2i_t dw;
    exr_attr_v2f_t centre;
    int part = 0, c, tx, ty, cw, chh, x0, y0;
    bool tiled = tile_w > 0;
    void *planes[8];
    memset(&centre, 0, sizeof centre);
    assert_int_equal(exr_start_write(&ec, path, EXR_WRITE_FILE_DIRECTLY, &init), 0);
    assert_int_equal(exr_add_part(ec, "p", tiled ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE,
                                  &part), 0);
    dw.min.x = ox;
    dw.min.y = oy;
    dw.max.x = ox + w - 1;
    dw.max.y = oy + h - 1;
    assert_int_equal(exr_initialize_required_attr(ec, part, &dw, &dw, 1.0f, &centre, 1.0f,
                                                  EXR_LINEORDER_INCREASING_Y, comp), 0);
    if (tiled)
        assert_int_equal(exr_set_tile_descriptor(ec, part, (uint32_t)tile_w, (uint32_t)tile_h,
                                                 EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN), 0);
    for (c = 0; c < nch; c++)
        assert_int_equal(exr_add_channel(ec, part, ch[c].name, ch[c].type,
                                         EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1), 0);
    assert_int_equal(exr_write_header(ec), 0);
    for (c = 0; c < nch; c++)
        planes[c] = malloc((size_t)w * h * 4);
    if (!tiled) {
        int32_t lpc = 1;
        assert_int_equal(exr_get_scanlines_per_chunk(ec, part, &lpc), 0);
        tile_w = w;
        tile_h = lpc;
    }
    for (ty = 0; ty * tile_h < h; ty++)
        for (tx = 0; tx * tile_w < w; tx++) {
            exr_chunk_info_t ci;
            exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
            int yy, xx;
            x0 = tx * tile_w;
            y0 = ty * tile_h;
            if (tiled)
                assert_int_equal(exr_write_tile_chunk_info(ec, part, tx, ty, 0, 0, &ci), 0);
            else
                assert_int_equal(exr_write_scanline_chunk_info(ec, part, oy + y0, &ci), 0);
            cw = ci.width;
            chh = ci.height;
            assert_int_equal(exr_encoding_initialize(ec, part, &ci, &enc), 0);
            for (c = 0; c < enc.channel_count; c++) {
                exr_coding_channel_info_t *e = &enc.channels[c];
                int k, src;
                for (src = 0; src < nch && strcmp(ch[src].name, e->channel_name); src++)
                    ;
                assert_true(src < nch);
                for (yy = 0; yy < chh; yy++)
                    for (xx = 0; xx < cw; xx++) {
                        float v = tval(ch[src].name, x0 + xx, y0 + yy);
                        k = yy * cw + xx;
                        if (ch[src].type == EXR_PIXEL_UINT)
                            ((uint32_t *)planes[src])[k] = (uint32_t)v;
                        else
                            ((float *)planes[src])[k] = v;
                    }
                e->encode_from_ptr = planes[src];
                e->user_pixel_stride = 4;
                e->user_line_stride = cw * 4;
                e->user_bytes_per_element = 4;
                e->user_data_type = ch[src].type == EXR_PIXEL_UINT ? EXR_PIXEL_UINT
                                                                   : EXR_PIXEL_FLOAT;
            }
            assert_int_equal(exr_encoding_choose_default_routines(ec, part, &enc), 0);
            assert_int_equal(exr_encoding_run(ec, part, &enc), 0);
            exr_encoding_destroy(ec, &enc);
        }
    assert_int_equal(exr_finish(&ec), 0);
    for (c = 0; c < nch; c++)
        free(planes[c]);
}
#endif

static void test_exr_reader_variants(void **state)
{
#ifdef UT_HAVE_EXR
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("exrvar");
    ut_image *rd = NULL;
    float c[4];
    int x, y;
    (void)state;
    {   /* tiled, 16 x 8 tiles (partial at the edges), data window at (5, -3), mixed types
         * (half A, float RGB), ZIP, plus an extra channel Z that is ignored */
        tchan ch[5] = {{"R", EXR_PIXEL_FLOAT}, {"G", EXR_PIXEL_FLOAT}, {"B", EXR_PIXEL_HALF},
                       {"A", EXR_PIXEL_HALF}, {"Z", EXR_PIXEL_FLOAT}};
        exr_direct(th_join(dir, "tiled.exr"), 37, 23, 5, -3, 16, 8, EXR_COMPRESSION_ZIP, ch, 5);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "tiled.exr"), &rd), UT_OK);
        assert_int_equal(ut_image_width(rd), 37);
        assert_int_equal(ut_image_height(rd), 23);
        for (y = 0; y < 23; y++)
            for (x = 0; x < 37; x++) {
                ut_image_get(rd, x, y, c);
                if (c[0] != tval("R", x, y) || c[1] != tval("G", x, y) ||
                    c[2] != tval("B", x, y) || c[3] != tval("A", x, y))
                    fail_msg("tiled (%d, %d): %g %g %g %g", x, y, c[0], c[1], c[2], c[3]);
            }
        ut_image_free(rd);
    }
    {   /* scanline, uncompressed, grey: Y as uint, no alpha */
        tchan ch[1] = {{"Y", EXR_PIXEL_UINT}};
        exr_direct(th_join(dir, "grey.exr"), 11, 4, 0, 0, 0, 0, EXR_COMPRESSION_NONE, ch, 1);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "grey.exr"), &rd), UT_OK);
        for (y = 0; y < 4; y++)
            for (x = 0; x < 11; x++) {
                float v = tval("Y", x, y);
                ut_image_get(rd, x, y, c);
                if (c[0] != v || c[1] != v || c[2] != v || c[3] != 1.0f)
                    fail_msg("grey (%d, %d): %g %g %g %g", x, y, c[0], c[1], c[2], c[3]);
            }
        ut_image_free(rd);
    }
    {   /* PIZ scanline with RGB half, odd window */
        tchan ch[3] = {{"R", EXR_PIXEL_HALF}, {"G", EXR_PIXEL_HALF}, {"B", EXR_PIXEL_HALF}};
        exr_direct(th_join(dir, "piz.exr"), 40, 33, -7, 2, 0, 0, EXR_COMPRESSION_PIZ, ch, 3);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "piz.exr"), &rd), UT_OK);
        for (y = 0; y < 33; y++)
            for (x = 0; x < 40; x++) {
                ut_image_get(rd, x, y, c);
                if (c[0] != tval("R", x, y) || c[1] != tval("G", x, y) ||
                    c[2] != tval("B", x, y) || c[3] != 1.0f)
                    fail_msg("piz (%d, %d): %g %g %g %g", x, y, c[0], c[1], c[2], c[3]);
            }
        ut_image_free(rd);
    }
    {   /* no colour channels at all */
        tchan ch[1] = {{"Z", EXR_PIXEL_FLOAT}};
        exr_direct(th_join(dir, "z.exr"), 2, 2, 0, 0, 0, 0, EXR_COMPRESSION_NONE, ch, 1);
        th_expect_status(ctx, ut_image_read(ctx, th_join(dir, "z.exr"), &rd), UT_ERR_PARSE,
                      "z.exr: expected EXR channels R, G and B (or Y)");
        assert_null(rd);
    }
    th_remove_tree(dir);
    ut_context_destroy(ctx);
#else
    (void)state;
    th_need(UT_FEATURE_EXR, "exr reader variants");
    skip();
#endif
}

static void test_exr_bad_files(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = (ut_image *)1;
    unsigned char *file;
    size_t n, cut;
    (void)state;
    if (!th_need(UT_FEATURE_EXR, "exr bad files"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("exrbad");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "text.exr", "P6\n1 1\n255\nabc", 14, &rd),
                  UT_ERR_PARSE, "text.exr: not a readable OpenEXR file");
    assert_null(rd);
    img = th_gradient_hdr(ctx, 30, 40);
    assert_int_equal(ut_image_write(img, th_join(dir, "good.exr"), NULL), UT_OK);
    file = th_slurp(th_join(dir, "good.exr"), &n);
    /* Every truncation point fails cleanly (a parse error naming the file), never crashes. */
    for (cut = 0; cut < n; cut += cut < 400 ? 7 : 97) {
        ut_status st = th_read_bytes(ctx, dir, "cut.exr", file, cut, &rd);
        if (st != UT_ERR_PARSE || !strstr(ut_last_error(ctx), "cut.exr"))
            fail_msg("cut at %zu of %zu: %s '%s'", cut, n, ut_status_name(st),
                     ut_last_error(ctx));
        assert_null(rd);
    }
    free(file);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exr_float_exact),
        cmocka_unit_test(test_exr_half),
        cmocka_unit_test(test_exr_rgb_only),
        cmocka_unit_test(test_exr_reader_variants),
        cmocka_unit_test(test_exr_bad_files),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
