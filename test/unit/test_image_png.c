/* test/unit/test_image_png.c: PNG files: write + read round trips (8-bit exact at every
 * deflate level, 16-bit within 1/65535, the sRGB curve), reader inputs made independently by
 * libpng called directly (bit depths, colour types, interlace), malformed files and a huge
 * chunk under a capped allocator.  Prints "SKIP: ..." and skips when PNG is not built in. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef UT_HAVE_PNG
#include <png.h>
#endif

/* ---- PNG -------------------------------------------------------------------------------- */

static void test_png_8bit_exact(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    const unsigned char *a, *b;
    size_t i;
    int alpha;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png 8-bit round trip"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("png8");
    img = th_pattern8(ctx, 61, 17);
    a = ut_image_cdata(img);
    for (alpha = 0; alpha < 2; alpha++) {
        ut_write_opts o = {0};
        o.png_alpha = alpha;
        assert_int_equal(ut_image_write(img, th_join(dir, "a.png"), &o), UT_OK);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "a.png"), &rd), UT_OK);
        assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
        assert_int_equal(ut_image_width(rd), 61);
        assert_int_equal(ut_image_height(rd), 17);
        b = ut_image_cdata(rd);
        for (i = 0; i < 61 * 17; i++) {
            assert_memory_equal(a + 4 * i, b + 4 * i, 3);
            assert_int_equal(b[4 * i + 3], alpha ? a[4 * i + 3] : 255);
        }
        ut_image_free(rd);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* Every png_level gives the same pixels back; level 0 (UT_PNG_LEVEL_STORE) stores them
 * (the file holds at least the raw samples); levels outside the range are refused, with no
 * file written. */
static void test_png_levels(void **state)
{
    static const int bad[] = { 10, -2, 99 };
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    int level;
    size_t i;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png levels"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("pnglevel");
    img = th_pattern8(ctx, 61, 17);
    for (level = 0; level <= 9; level++) {
        ut_write_opts o = {0};
        struct stat sb;
        o.png_level = level == 0 ? UT_PNG_LEVEL_STORE : level;
        assert_int_equal(ut_image_write(img, th_join(dir, "l.png"), &o), UT_OK);
        assert_int_equal(stat(th_join(dir, "l.png"), &sb), 0);
        if (level == 0)
            assert_true(sb.st_size > 61 * 17 * 3);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "l.png"), &rd), UT_OK);
        for (i = 0; i < 61 * 17; i++)
            assert_memory_equal((const unsigned char *)ut_image_cdata(img) + 4 * i,
                                (const unsigned char *)ut_image_cdata(rd) + 4 * i, 3);
        ut_image_free(rd);
    }
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ut_write_opts o = {0};
        o.png_level = bad[i];
        assert_int_equal(ut_image_write(img, th_join(dir, "bad.png"), &o), UT_ERR_RANGE);
        assert_non_null(strstr(ut_last_error(ctx), "png_level"));
        assert_int_equal(access(th_join(dir, "bad.png"), F_OK), -1);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_png_16bit(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    ut_write_opts o = {0};
    int x, y, c, exact = 0, level;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png 16-bit round trip"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("png16");
    img = th_image(ctx, 257, 9, UT_PIXEL_FORMAT_RGBAF32);
    for (y = 0; y < 9; y++)
        for (x = 0; x < 257; x++) {
            float v[4] = {x / 256.0f, (float)y / 8, (float)((x * 7919 + y * 104729) % 65536) /
                          65535.0f, 1.0f - x / 256.0f};
            ut_image_set(img, x, y, v);
        }
    o.png_bits = 16;
    o.png_alpha = true;
    for (level = 1; level <= 2; level++) {     /* utah's deflate (the default), zlib's */
        o.png_level = level;
        exact = 0;
        assert_int_equal(ut_image_write(img, th_join(dir, "a.png"), &o), UT_OK);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "a.png"), &rd), UT_OK);
        assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBAF32);
        for (y = 0; y < 9; y++)
            for (x = 0; x < 257; x++) {
                float a[4], b[4];
                ut_image_get(img, x, y, a);
                ut_image_get(rd, x, y, b);
                for (c = 0; c < 4; c++) {
                    /* Quantized to v / 65535: at most half a step off (plus float rounding). */
                    if (fabs((double)a[c] - b[c]) > 0.5 / 65535 + 1e-7)
                        fail_msg("(%d, %d) channel %d: wrote %.9g, read %.9g", x, y, c, a[c], b[c]);
                    exact += a[c] == b[c];
                }
            }
        assert_true(exact > 0);
        /* An 8-bit reader would see only 256 levels: a 16-bit file keeps the in-between value. */
        {
            float b[4];
            ut_image_get(rd, 1, 0, b);
            assert_true(fabs(b[0] - 1 / 256.0) < 1e-5);
        }
        ut_image_free(rd);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_png_srgb(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    ut_write_opts o = {0};
    static const float lin[4] = {0.002f, 0.2f, 1.0f, 0.5f};
    const unsigned char *b;
    int i;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png srgb"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("pngsrgb");
    img = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBAF32);
    ut_image_set(img, 0, 0, lin);
    o.srgb = true;
    o.png_alpha = true;
    assert_int_equal(ut_image_write(img, th_join(dir, "s.png"), &o), UT_OK);
    assert_int_equal(ut_image_read(ctx, th_join(dir, "s.png"), &rd), UT_OK);
    b = ut_image_cdata(rd);
    for (i = 0; i < 3; i++) {
        /* IEC 61966-2-1, in double. */
        double c = lin[i], s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1 / 2.4) - 0.055;
        assert_int_equal(b[i], (int)floor(s * 255 + 0.5));
    }
    assert_int_equal(b[0], 7);           /* 0.0258 * 255 = 6.59 */
    assert_int_equal(b[1], 124);         /* 0.4845 * 255 = 123.6 */
    assert_int_equal(b[3], 128);         /* alpha stays linear */
    ut_image_free(rd);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* CRC-32 as PNG chunks use it (ISO 3309, reflected polynomial 0xedb88320). */
static uint32_t crc32_png(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
}

#ifdef UT_HAVE_PNG
/* Write a PNG with libpng directly (an oracle independent of utah's writer). */
static void png_direct(const char *path, int w, int h, int bits, int ctype, int interlace,
                       const unsigned char *rows, size_t rowbytes, const png_color *pal,
                       int npal, const unsigned char *trns, int ntrns)
{
    FILE *fp = fopen(path, "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    int y, pass, passes;
    assert_non_null(fp);
    if (setjmp(png_jmpbuf(png)))
        fail_msg("libpng failed writing the test file");
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, bits, ctype, interlace,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (pal)
        png_set_PLTE(png, info, pal, npal);
    if (trns)
        png_set_tRNS(png, info, trns, ntrns, NULL);
    png_write_info(png, info);
    passes = png_set_interlace_handling(png);
    for (pass = 0; pass < passes; pass++)
        for (y = 0; y < h; y++)
            png_write_row(png, rows + (size_t)y * rowbytes);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    fclose(fp);
}
#endif

static void test_png_reader_variants(void **state)
{
#ifdef UT_HAVE_PNG
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("pngvar");
    ut_image *rd = NULL;
    const unsigned char *b;
    float c[4];
    int i;
    (void)state;
    {   /* grey 8-bit: (v, v, v, 255) */
        unsigned char rows[2 * 3] = {0, 1, 127, 128, 254, 255};
        png_direct(th_join(dir, "g8.png"), 3, 2, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, rows,
                   3, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "g8.png"), &rd), UT_OK);
        assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
        b = ut_image_cdata(rd);
        for (i = 0; i < 6; i++) {
            assert_int_equal(b[4 * i], rows[i]);
            assert_int_equal(b[4 * i + 1], rows[i]);
            assert_int_equal(b[4 * i + 2], rows[i]);
            assert_int_equal(b[4 * i + 3], 255);
        }
        ut_image_free(rd);
    }
    {   /* grey 1-bit: bits 1,0,1 -> 255, 0, 255 */
        unsigned char rows[1] = {0xa0};
        png_direct(th_join(dir, "g1.png"), 3, 1, 1, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, rows,
                   1, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "g1.png"), &rd), UT_OK);
        b = ut_image_cdata(rd);
        assert_int_equal(b[0], 255);
        assert_int_equal(b[4], 0);
        assert_int_equal(b[8], 255);
        assert_int_equal(b[9], 255);
        ut_image_free(rd);
    }
    {   /* grey + alpha, 16-bit big-endian: floats v / 65535 */
        unsigned char rows[4] = {0x12, 0x34, 0xff, 0x00};
        png_direct(th_join(dir, "ga16.png"), 1, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA,
                   PNG_INTERLACE_NONE, rows, 4, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "ga16.png"), &rd), UT_OK);
        assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBAF32);
        ut_image_get(rd, 0, 0, c);
        assert_true(c[0] == (float)(0x1234 / 65535.0) && c[1] == c[0] && c[2] == c[0]);
        assert_true(c[3] == (float)(0xff00 / 65535.0));
        ut_image_free(rd);
    }
    {   /* palette with tRNS: entry 1 is half transparent, entries past tRNS are opaque */
        png_color pal[3] = {{10, 20, 30}, {40, 50, 60}, {70, 80, 90}};
        unsigned char trns[2] = {255, 128};
        unsigned char rows[3] = {0, 1, 2};
        png_direct(th_join(dir, "pal.png"), 3, 1, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                   rows, 3, pal, 3, trns, 2);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "pal.png"), &rd), UT_OK);
        assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
        b = ut_image_cdata(rd);
        {
            static const unsigned char want[12] = {10, 20, 30, 255, 40, 50, 60, 128,
                                                   70, 80, 90, 255};
            assert_memory_equal(b, want, 12);
        }
        ut_image_free(rd);
    }
    {   /* RGB 8-bit, Adam7 interlaced */
        unsigned char rows[9 * 5 * 3];
        for (i = 0; i < 9 * 5 * 3; i++)
            rows[i] = (unsigned char)(i * 5 + 3);
        png_direct(th_join(dir, "il.png"), 9, 5, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7,
                   rows, 27, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, th_join(dir, "il.png"), &rd), UT_OK);
        b = ut_image_cdata(rd);
        for (i = 0; i < 45; i++) {
            assert_memory_equal(b + 4 * i, rows + 3 * i, 3);
            assert_int_equal(b[4 * i + 3], 255);
        }
        ut_image_free(rd);
    }
    th_remove_tree(dir);
    ut_context_destroy(ctx);
#else
    (void)state;
    th_need(UT_FEATURE_PNG, "png reader variants");
    skip();
#endif
}

static void test_png_bad_files(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img = NULL, *rd = (ut_image *)1;
    unsigned char *file;
    size_t n;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png bad files"))
        skip();
    ctx = th_ctx();
    dir = th_fresh_dir("pngbad");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "text.png", "P6\n1 1\n255\nabc", 14, &rd),
                  UT_ERR_PARSE, "text.png: not a PNG file");
    assert_null(rd);
    img = th_pattern8(ctx, 40, 40);
    assert_int_equal(ut_image_write(img, th_join(dir, "good.png"), NULL), UT_OK);
    file = th_slurp(th_join(dir, "good.png"), &n);
    /* Truncated in the middle of the image data. */
    th_expect_status(ctx, th_read_bytes(ctx, dir, "cut.png", file, n / 2, &rd), UT_ERR_PARSE,
                  "cut.png: bad PNG data");
    assert_null(rd);
    /* A flipped byte inside IDAT breaks its CRC (a critical chunk: an error, not a warning). */
    file[n - 20] ^= 0x55;
    th_expect_status(ctx, th_read_bytes(ctx, dir, "crc.png", file, n, &rd), UT_ERR_PARSE,
                  "crc.png: bad PNG data");
    free(file);
    {   /* A 65536 x 65536 header on a tiny file is refused before allocating 16 GiB. */
        ut_image *one = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBA8);
        unsigned char *f;
        assert_int_equal(ut_image_write(one, th_join(dir, "one.png"), NULL), UT_OK);
        f = th_slurp(th_join(dir, "one.png"), &n);
        /* IHDR data starts at byte 16: width, height big-endian; fix its CRC too. */
        f[16] = 0; f[17] = 1; f[18] = 0; f[19] = 0;
        f[20] = 0; f[21] = 1; f[22] = 0; f[23] = 0;
        {
            uint32_t crc = crc32_png(f + 12, 17);
            f[29] = (unsigned char)(crc >> 24);
            f[30] = (unsigned char)(crc >> 16);
            f[31] = (unsigned char)(crc >> 8);
            f[32] = (unsigned char)crc;
        }
        th_expect_status(ctx, th_read_bytes(ctx, dir, "huge.png", f, n, &rd), UT_ERR_PARSE,
                      "huge.png: bad PNG data: the declared size");
        free(f);
        ut_image_free(one);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* An allocator that records the largest request. */
static void *max_alloc(size_t n, void *user)
{
    size_t *mx = user;
    if (n > *mx)
        *mx = n;
    return malloc(n);
}
static void *max_realloc(void *p, size_t n, void *user)
{
    size_t *mx = user;
    if (n > *mx)
        *mx = n;
    return realloc(p, n);
}
static void max_free(void *p, void *user) { (void)user; free(p); }

/* A 45-byte file whose sPLT chunk declares 2 GiB (found by fuzz_png): libpng 1.6 would
 * allocate the declared length; the reader refuses that and reports bad data. */
static void test_png_huge_chunk(void **state)
{
    static const unsigned char f[] = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
        0x44, 0x52, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x01, 0x08, 0x03, 0x00, 0x00,
        0x00, 0xce, 0xe2, 0xff, 0xff, 0x7e, 0x00, 0x00, 0xf0, 0x73, 0x50, 0x4c, 0x54, 0x45,
        0x0a};
    size_t mx = 0;
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_image *rd = (ut_image *)1;
    const char *dir;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "png huge chunk"))
        skip();
    memset(&d, 0, sizeof d);
    d.threads = 1;
    d.allocator.alloc_fn = max_alloc;
    d.allocator.realloc_fn = max_realloc;
    d.allocator.free_fn = max_free;
    d.allocator.user = &mx;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    dir = th_fresh_dir("pnghuge");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "splt.png", f, sizeof f, &rd), UT_ERR_PARSE,
                  "splt.png: bad PNG data");
    assert_null(rd);
    assert_true(mx < (16u << 20));
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_png_8bit_exact),
        cmocka_unit_test(test_png_levels),
        cmocka_unit_test(test_png_16bit),
        cmocka_unit_test(test_png_srgb),
        cmocka_unit_test(test_png_reader_variants),
        cmocka_unit_test(test_png_bad_files),
        cmocka_unit_test(test_png_huge_chunk),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
