/* test/unit/test_image_io.c: image files: write + read round trips (PPM and PNG 8-bit exact,
 * PNG 16-bit within 1/65535, EXR float exact, EXR half within 2^-11 relative), the raw RGBx
 * byte layout, reader inputs made independently (by libpng and OpenEXRCore called directly,
 * or by hand-written bytes), malformed files, and atomic output (no partial or clobbered
 * file on any failure, including every allocation failure).  PNG and EXR cases print
 * "SKIP: ..." and skip when the feature is not built in. */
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

/* ---- helpers ---------------------------------------------------------------------------- */

static bool need(ut_feature f, const char *test)
{
    if (ut_feature_available(f))
        return true;
    printf("SKIP: %s: %s not built in (install %s and rebuild)\n", test,
           f == UT_FEATURE_PNG ? "libpng" : "OpenEXR", ut_feature_package(f));
    return false;
}

/* A fresh directory under the test tmpdir. */
static const char *fresh_dir(const char *name)
{
    static char buf[8][512];
    static int k;
    char *d = buf[k++ & 7];
    snprintf(d, sizeof buf[0], "%s/%s", th_tmpdir(), name);
    mkdir(th_tmpdir(), 0777);
    assert_int_equal(mkdir(d, 0777), 0);
    return d;
}

static const char *join(const char *dir, const char *file)
{
    static char buf[8][1024];
    static int k;
    char *p = buf[k++ & 7];
    snprintf(p, sizeof buf[0], "%s/%s", dir, file);
    return p;
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    assert_non_null(d);
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(data, 1, n, fp), n);
    assert_int_equal(fclose(fp), 0);
}

/* The whole file (malloc'd); *n its size. */
static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    unsigned char *buf;
    long len;
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    len = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = malloc((size_t)len + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)len, fp), (size_t)len);
    fclose(fp);
    *n = (size_t)len;
    return buf;
}

static void remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d)
        return;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            remove(join(dir, e->d_name));
    closedir(d);
    rmdir(dir);
}

/* A deterministic RGBA8 pattern that hits every byte value in every channel. */
static ut_image *pattern8(ut_context *ctx, int w, int h)
{
    ut_image *img = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBA8);
    unsigned char *p = ut_image_data(img);
    size_t i;
    for (i = 0; i < (size_t)w * h * 4; i++)
        p[i] = (unsigned char)((i * 37u + (i >> 8) * 11u) & 255);
    return img;
}

/* An HDR gradient with negative values and values above 1. */
static ut_image *gradient_hdr(ut_context *ctx, int w, int h)
{
    ut_image *img = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBAF32);
    int x, y;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float c[4];
            c[0] = -2.0f + 6.0f * x / (w - 1);                 /* -2 .. 4 */
            c[1] = 100.0f * y / (h - 1) - 0.37f;               /* up to ~100 */
            c[2] = 0.001f * (x + 1) * (y + 1);
            c[3] = (float)(x + y) / (w + h);
            ut_image_set(img, x, y, c);
        }
    return img;
}

static void expect_status(ut_context *ctx, ut_status got, ut_status want, const char *msg)
{
    if (got != want || !strstr(ut_last_error(ctx), msg))
        print_error("got %s '%s', wanted %s containing '%s'\n", ut_status_name(got),
                    ut_last_error(ctx), ut_status_name(want), msg);
    assert_int_equal(got, want);
    assert_non_null(strstr(ut_last_error(ctx), msg));
}

/* ---- PPM -------------------------------------------------------------------------------- */

static void test_ppm_round_trip(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("ppm_rt");
    const char *path = join(dir, "a.ppm");
    ut_image *img = pattern8(ctx, 13, 7), *rd = NULL;
    const unsigned char *a, *b;
    unsigned char *file;
    size_t n, i;
    static const char head[] = "P6\n13 7\n255\n";
    (void)state;
    assert_int_equal(ut_image_write(img, path, NULL), UT_OK);
    file = slurp(path, &n);
    assert_int_equal(n, sizeof head - 1 + 13 * 7 * 3);
    assert_memory_equal(file, head, sizeof head - 1);
    a = ut_image_cdata(img);
    for (i = 0; i < 13 * 7; i++)                /* R, G, B of each pixel, alpha dropped */
        assert_memory_equal(file + sizeof head - 1 + 3 * i, a + 4 * i, 3);
    free(file);
    assert_int_equal(ut_image_read(ctx, path, &rd), UT_OK);
    assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
    assert_int_equal(ut_image_width(rd), 13);
    assert_int_equal(ut_image_height(rd), 7);
    b = ut_image_cdata(rd);
    for (i = 0; i < 13 * 7; i++) {
        assert_memory_equal(a + 4 * i, b + 4 * i, 3);
        assert_int_equal(b[4 * i + 3], 255);
    }
    ut_image_free(img);
    ut_image_free(rd);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

static ut_status read_bytes(ut_context *ctx, const char *dir, const char *name,
                            const void *data, size_t n, ut_image **out)
{
    const char *p = join(dir, name);
    write_bytes(p, data, n);
    return ut_image_read(ctx, p, out);
}

static void test_ppm_reader(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("ppm_rd");
    ut_image *img = NULL;
    float c[4];
    (void)state;
    {   /* comments anywhere in the header, CR LF, maxval 15 (1 byte per sample) */
        static const char f[] = "P6 # a comment\r\n# another\n 2\t1\n#c\n15\n"
                                "\x0f\x00\x05\x01\x02\x03";
        assert_int_equal(read_bytes(ctx, dir, "c.ppm", f, sizeof f - 1, &img), UT_OK);
        assert_int_equal(ut_image_format(img), UT_PIXEL_FORMAT_RGBAF32);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f && c[1] == 0.0f && c[2] == 5.0f / 15.0f && c[3] == 1.0f);
        ut_image_get(img, 1, 0, c);
        assert_true(c[0] == 1.0f / 15.0f && c[2] == 3.0f / 15.0f);
        ut_image_free(img);
    }
    {   /* maxval 65535: 2 bytes per sample, big-endian */
        static const unsigned char f[] = "P6\n1 1\n65535\n\xff\xff\x80\x00\x00\x01";
        assert_int_equal(read_bytes(ctx, dir, "w.ppm", f, sizeof f - 1, &img), UT_OK);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f);
        assert_true(c[1] == (float)(32768.0 / 65535.0));
        assert_true(c[2] == (float)(1.0 / 65535.0));
        ut_image_free(img);
    }
    {   /* maxval 1000 also uses 2 bytes */
        static const unsigned char f[] = "P6\n1 1\n1000\n\x03\xe8\x01\xf4\x00\x00";
        assert_int_equal(read_bytes(ctx, dir, "k.ppm", f, sizeof f - 1, &img), UT_OK);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f && c[1] == 0.5f && c[2] == 0.0f);
        ut_image_free(img);
    }
    {   /* truncated pixel data: the exact message */
        static const char f[] = "P6\n2 2\n255\n\x01\x02\x03\x04\x05";
        img = (ut_image *)1;
        expect_status(ctx, read_bytes(ctx, dir, "t.ppm", f, sizeof f - 1, &img), UT_ERR_PARSE,
                      "t.ppm: expected 12 bytes of pixel data, found 5");
        assert_null(img);
    }
    expect_status(ctx, read_bytes(ctx, dir, "p3.ppm", "P3\n1 1\n255\n1 2 3\n", 17, &img),
                  UT_ERR_PARSE, "p3.ppm:1: expected the binary PPM magic number P6, found P3");
    expect_status(ctx, read_bytes(ctx, dir, "z.ppm", "P6\n1 1\n0\n\0\0\0", 12, &img),
                  UT_ERR_PARSE, "z.ppm:3: expected a maxval in 1..65535, found 0");
    expect_status(ctx, read_bytes(ctx, dir, "m.ppm", "P6\n1 1\n65536\n\0\0\0\0\0\0", 19, &img),
                  UT_ERR_PARSE, "m.ppm:3: expected a maxval");
    expect_status(ctx, read_bytes(ctx, dir, "big.ppm", "P6\n70000 1\n255\n", 15, &img),
                  UT_ERR_RANGE, "big.ppm:2: expected a width in 1..65536, found 70000");
    expect_status(ctx, read_bytes(ctx, dir, "ov.ppm", "P6\n99999999999999999999 1\n255\n", 31,
                                  &img),
                  UT_ERR_RANGE, "ov.ppm:2: expected a width in 1..65536, found more than");
    expect_status(ctx, read_bytes(ctx, dir, "zw.ppm", "P6\n0 1\n255\n", 11, &img),
                  UT_ERR_PARSE, "zw.ppm:2: expected a width");
    expect_status(ctx, read_bytes(ctx, dir, "x.ppm", "P6\n1 x\n255\n", 11, &img),
                  UT_ERR_PARSE, "x.ppm:2: expected a height, found 'x'");
    expect_status(ctx, read_bytes(ctx, dir, "e.ppm", "P6\n1 1", 6, &img),
                  UT_ERR_PARSE, "e.ppm:2: expected a maxval, found end of file");
    expect_status(ctx, read_bytes(ctx, dir, "s.ppm", "P6\n1 1\n10\n\x0b\x00\x00", 13, &img),
                  UT_ERR_PARSE, "exceeds the maxval 10");
    expect_status(ctx, read_bytes(ctx, dir, "png.ppm", "\x89PNG\r\n\x1a\n", 8, &img),
                  UT_ERR_PARSE, "png.ppm:1: expected the PPM magic number P6");
    expect_status(ctx, read_bytes(ctx, dir, "empty.ppm", "", 0, &img), UT_ERR_PARSE,
                  "empty.ppm:1:");
    expect_status(ctx, ut_image_read(ctx, join(dir, "missing.ppm"), &img), UT_ERR_IO,
                  "missing.ppm");
    expect_status(ctx, ut_image_read(ctx, join(dir, "a.xyz"), &img), UT_ERR_ARG,
                  "unknown image extension '.xyz'");
    remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- raw RGBx --------------------------------------------------------------------------- */

static void test_rgbx_layout(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("rgbx");
    const char *path = join(dir, "a.rgbx");
    ut_image *img = th_image(ctx, 2, 2, UT_PIXEL_FORMAT_RGBAF32), *rd = NULL;
    /* (0,0) red, (1,0) green, (0,1) blue, (1,1) a mix with a transparent alpha. */
    static const float px[4][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0.5f},
                                   {0.5f, 0.25f, 0.125f, 0}};
    /* round(c * 255): 0.5 -> 128 (127.5 rounds up), 0.25 -> 64 (63.75), 0.125 -> 32 (31.875);
     * x = 255 whatever the alpha; row 0 first. */
    static const unsigned char want[16] = {255, 0, 0, 255, 0, 255, 0, 255,
                                           0, 0, 255, 255, 128, 64, 32, 255};
    unsigned char *file;
    size_t n;
    (void)state;
    ut_image_set(img, 0, 0, px[0]);
    ut_image_set(img, 1, 0, px[1]);
    ut_image_set(img, 0, 1, px[2]);
    ut_image_set(img, 1, 1, px[3]);
    assert_int_equal(ut_image_write(img, path, NULL), UT_OK);
    file = slurp(path, &n);
    assert_int_equal(n, 16);
    assert_memory_equal(file, want, 16);
    free(file);
    assert_int_equal(ut_image_read_rgbx(ctx, path, 2, 2, &rd), UT_OK);
    assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
    assert_memory_equal(ut_image_cdata(rd), want, 16);
    ut_image_free(rd);
    expect_status(ctx, ut_image_read_rgbx(ctx, path, 3, 2, &rd), UT_ERR_PARSE,
                  "expected 24 bytes of raw RGBx data (3 x 2 x 4), found 16");
    assert_null(rd);
    expect_status(ctx, ut_image_read_rgbx(ctx, path, 0, 2, &rd), UT_ERR_RANGE, "0 x 2");
    expect_status(ctx, ut_image_read(ctx, path, &rd), UT_ERR_ARG, "ut_image_read_rgbx");
    /* The explicit format wins over the extension. */
    {
        ut_write_opts o = {0};
        o.format = UT_FILE_FORMAT_RGBX;
        assert_int_equal(ut_image_write(img, join(dir, "raw.bin"), &o), UT_OK);
        file = slurp(join(dir, "raw.bin"), &n);
        assert_int_equal(n, 16);
        assert_memory_equal(file, want, 16);
        free(file);
    }
    ut_image_free(img);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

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
    if (!need(UT_FEATURE_PNG, "png 8-bit round trip"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("png8");
    img = pattern8(ctx, 61, 17);
    a = ut_image_cdata(img);
    for (alpha = 0; alpha < 2; alpha++) {
        ut_write_opts o = {0};
        o.png_alpha = alpha;
        assert_int_equal(ut_image_write(img, join(dir, "a.png"), &o), UT_OK);
        assert_int_equal(ut_image_read(ctx, join(dir, "a.png"), &rd), UT_OK);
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
    remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_png_16bit(void **state)
{
    ut_context *ctx;
    const char *dir;
    ut_image *img, *rd = NULL;
    ut_write_opts o = {0};
    int x, y, c, exact = 0;
    (void)state;
    if (!need(UT_FEATURE_PNG, "png 16-bit round trip"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("png16");
    img = th_image(ctx, 257, 9, UT_PIXEL_FORMAT_RGBAF32);
    for (y = 0; y < 9; y++)
        for (x = 0; x < 257; x++) {
            float v[4] = {x / 256.0f, (float)y / 8, (float)((x * 7919 + y * 104729) % 65536) /
                          65535.0f, 1.0f - x / 256.0f};
            ut_image_set(img, x, y, v);
        }
    o.png_bits = 16;
    o.png_alpha = true;
    assert_int_equal(ut_image_write(img, join(dir, "a.png"), &o), UT_OK);
    assert_int_equal(ut_image_read(ctx, join(dir, "a.png"), &rd), UT_OK);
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
    ut_image_free(img);
    remove_tree(dir);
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
    if (!need(UT_FEATURE_PNG, "png srgb"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("pngsrgb");
    img = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBAF32);
    ut_image_set(img, 0, 0, lin);
    o.srgb = true;
    o.png_alpha = true;
    assert_int_equal(ut_image_write(img, join(dir, "s.png"), &o), UT_OK);
    assert_int_equal(ut_image_read(ctx, join(dir, "s.png"), &rd), UT_OK);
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
    remove_tree(dir);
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
    const char *dir = fresh_dir("pngvar");
    ut_image *rd = NULL;
    const unsigned char *b;
    float c[4];
    int i;
    (void)state;
    {   /* grey 8-bit: (v, v, v, 255) */
        unsigned char rows[2 * 3] = {0, 1, 127, 128, 254, 255};
        png_direct(join(dir, "g8.png"), 3, 2, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, rows,
                   3, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, join(dir, "g8.png"), &rd), UT_OK);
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
        png_direct(join(dir, "g1.png"), 3, 1, 1, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, rows,
                   1, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, join(dir, "g1.png"), &rd), UT_OK);
        b = ut_image_cdata(rd);
        assert_int_equal(b[0], 255);
        assert_int_equal(b[4], 0);
        assert_int_equal(b[8], 255);
        assert_int_equal(b[9], 255);
        ut_image_free(rd);
    }
    {   /* grey + alpha, 16-bit big-endian: floats v / 65535 */
        unsigned char rows[4] = {0x12, 0x34, 0xff, 0x00};
        png_direct(join(dir, "ga16.png"), 1, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA,
                   PNG_INTERLACE_NONE, rows, 4, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, join(dir, "ga16.png"), &rd), UT_OK);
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
        png_direct(join(dir, "pal.png"), 3, 1, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                   rows, 3, pal, 3, trns, 2);
        assert_int_equal(ut_image_read(ctx, join(dir, "pal.png"), &rd), UT_OK);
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
        png_direct(join(dir, "il.png"), 9, 5, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7,
                   rows, 27, NULL, 0, NULL, 0);
        assert_int_equal(ut_image_read(ctx, join(dir, "il.png"), &rd), UT_OK);
        b = ut_image_cdata(rd);
        for (i = 0; i < 45; i++) {
            assert_memory_equal(b + 4 * i, rows + 3 * i, 3);
            assert_int_equal(b[4 * i + 3], 255);
        }
        ut_image_free(rd);
    }
    remove_tree(dir);
    ut_context_destroy(ctx);
#else
    (void)state;
    need(UT_FEATURE_PNG, "png reader variants");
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
    if (!need(UT_FEATURE_PNG, "png bad files"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("pngbad");
    expect_status(ctx, read_bytes(ctx, dir, "text.png", "P6\n1 1\n255\nabc", 14, &rd),
                  UT_ERR_PARSE, "text.png: not a PNG file");
    assert_null(rd);
    img = pattern8(ctx, 40, 40);
    assert_int_equal(ut_image_write(img, join(dir, "good.png"), NULL), UT_OK);
    file = slurp(join(dir, "good.png"), &n);
    /* Truncated in the middle of the image data. */
    expect_status(ctx, read_bytes(ctx, dir, "cut.png", file, n / 2, &rd), UT_ERR_PARSE,
                  "cut.png: bad PNG data");
    assert_null(rd);
    /* A flipped byte inside IDAT breaks its CRC (a critical chunk: an error, not a warning). */
    file[n - 20] ^= 0x55;
    expect_status(ctx, read_bytes(ctx, dir, "crc.png", file, n, &rd), UT_ERR_PARSE,
                  "crc.png: bad PNG data");
    free(file);
    {   /* A 65536 x 65536 header on a tiny file is refused before allocating 16 GiB. */
        ut_image *one = th_image(ctx, 1, 1, UT_PIXEL_FORMAT_RGBA8);
        unsigned char *f;
        assert_int_equal(ut_image_write(one, join(dir, "one.png"), NULL), UT_OK);
        f = slurp(join(dir, "one.png"), &n);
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
        expect_status(ctx, read_bytes(ctx, dir, "huge.png", f, n, &rd), UT_ERR_PARSE,
                      "huge.png: bad PNG data: the declared size");
        free(f);
        ut_image_free(one);
    }
    ut_image_free(img);
    remove_tree(dir);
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
    if (!need(UT_FEATURE_PNG, "png huge chunk"))
        skip();
    memset(&d, 0, sizeof d);
    d.threads = 1;
    d.allocator.alloc_fn = max_alloc;
    d.allocator.realloc_fn = max_realloc;
    d.allocator.free_fn = max_free;
    d.allocator.user = &mx;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    dir = fresh_dir("pnghuge");
    expect_status(ctx, read_bytes(ctx, dir, "splt.png", f, sizeof f, &rd), UT_ERR_PARSE,
                  "splt.png: bad PNG data");
    assert_null(rd);
    assert_true(mx < (16u << 20));
    remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- EXR -------------------------------------------------------------------------------- */

static void check_exr_round_trip(bool use_float)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir(use_float ? "exrf" : "exrh");
    ut_image *img = gradient_hdr(ctx, 67, 35), *rd = NULL;
    ut_write_opts o = {0};
    int x, y, c, inexact = 0;
    o.exr_float = use_float;
    assert_int_equal(ut_image_write(img, join(dir, "a.exr"), &o), UT_OK);
    assert_int_equal(count_entries(dir), 1);
    assert_int_equal(ut_image_read(ctx, join(dir, "a.exr"), &rd), UT_OK);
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
    remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_exr_float_exact(void **state)
{
    (void)state;
    if (!need(UT_FEATURE_EXR, "exr float round trip"))
        skip();
    check_exr_round_trip(true);
}

static void test_exr_half(void **state)
{
    (void)state;
    if (!need(UT_FEATURE_EXR, "exr half round trip"))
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
    if (!need(UT_FEATURE_EXR, "exr rgb"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("exrrgb");
    img = th_image(ctx, 3, 2, UT_PIXEL_FORMAT_RGB565);
    {
        float v[4] = {1, 0, 1, 0};
        ut_image_set(img, 2, 1, v);
    }
    assert_int_equal(ut_image_write(img, join(dir, "a.exr"), NULL), UT_OK);
    assert_int_equal(ut_image_read(ctx, join(dir, "a.exr"), &rd), UT_OK);
    ut_image_get(rd, 2, 1, c);
    assert_true(c[0] == 1.0f && c[1] == 0.0f && c[2] == 1.0f && c[3] == 1.0f);
    ut_image_get(rd, 0, 0, c);
    assert_true(c[0] == 0.0f && c[3] == 1.0f);
    ut_image_free(rd);
    ut_image_free(img);
    remove_tree(dir);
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
    const char *dir = fresh_dir("exrvar");
    ut_image *rd = NULL;
    float c[4];
    int x, y;
    (void)state;
    {   /* tiled, 16 x 8 tiles (partial at the edges), data window at (5, -3), mixed types
         * (half A, float RGB), ZIP, plus an extra channel Z that is ignored */
        tchan ch[5] = {{"R", EXR_PIXEL_FLOAT}, {"G", EXR_PIXEL_FLOAT}, {"B", EXR_PIXEL_HALF},
                       {"A", EXR_PIXEL_HALF}, {"Z", EXR_PIXEL_FLOAT}};
        exr_direct(join(dir, "tiled.exr"), 37, 23, 5, -3, 16, 8, EXR_COMPRESSION_ZIP, ch, 5);
        assert_int_equal(ut_image_read(ctx, join(dir, "tiled.exr"), &rd), UT_OK);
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
        exr_direct(join(dir, "grey.exr"), 11, 4, 0, 0, 0, 0, EXR_COMPRESSION_NONE, ch, 1);
        assert_int_equal(ut_image_read(ctx, join(dir, "grey.exr"), &rd), UT_OK);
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
        exr_direct(join(dir, "piz.exr"), 40, 33, -7, 2, 0, 0, EXR_COMPRESSION_PIZ, ch, 3);
        assert_int_equal(ut_image_read(ctx, join(dir, "piz.exr"), &rd), UT_OK);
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
        exr_direct(join(dir, "z.exr"), 2, 2, 0, 0, 0, 0, EXR_COMPRESSION_NONE, ch, 1);
        expect_status(ctx, ut_image_read(ctx, join(dir, "z.exr"), &rd), UT_ERR_PARSE,
                      "z.exr: expected EXR channels R, G and B (or Y)");
        assert_null(rd);
    }
    remove_tree(dir);
    ut_context_destroy(ctx);
#else
    (void)state;
    need(UT_FEATURE_EXR, "exr reader variants");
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
    if (!need(UT_FEATURE_EXR, "exr bad files"))
        skip();
    ctx = th_ctx();
    dir = fresh_dir("exrbad");
    expect_status(ctx, read_bytes(ctx, dir, "text.exr", "P6\n1 1\n255\nabc", 14, &rd),
                  UT_ERR_PARSE, "text.exr: not a readable OpenEXR file");
    assert_null(rd);
    img = gradient_hdr(ctx, 30, 40);
    assert_int_equal(ut_image_write(img, join(dir, "good.exr"), NULL), UT_OK);
    file = slurp(join(dir, "good.exr"), &n);
    /* Every truncation point fails cleanly (a parse error naming the file), never crashes. */
    for (cut = 0; cut < n; cut += cut < 400 ? 7 : 97) {
        ut_status st = read_bytes(ctx, dir, "cut.exr", file, cut, &rd);
        if (st != UT_ERR_PARSE || !strstr(ut_last_error(ctx), "cut.exr"))
            fail_msg("cut at %zu of %zu: %s '%s'", cut, n, ut_status_name(st),
                     ut_last_error(ctx));
        assert_null(rd);
    }
    free(file);
    ut_image_free(img);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- atomic output ---------------------------------------------------------------------- */

static void test_write_missing_dir(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("missing");
    const char *sub = join(dir, "no/such/dir");
    ut_image *img = pattern8(ctx, 4, 4);
    char path[700];
    (void)state;
    snprintf(path, sizeof path, "%s/out.ppm", sub);
    expect_status(ctx, ut_image_write(img, path, NULL), UT_ERR_IO, "out.ppm: cannot write: ");
    assert_non_null(strstr(ut_last_error(ctx), "No such file or directory"));
    assert_int_equal(count_entries(dir), 0);
    /* A parent that is a regular file. */
    write_bytes(join(dir, "file"), "x", 1);
    expect_status(ctx, ut_image_write(img, join(dir, "file/out.rgbx"), NULL), UT_ERR_IO,
                  "file/out.rgbx: cannot write: Not a directory");
    assert_int_equal(count_entries(dir), 1);
    /* No extension; a path naming a directory. */
    expect_status(ctx, ut_image_write(img, join(dir, "noext"), NULL), UT_ERR_ARG,
                  "noext: no output extension (expected .png .exr .ppm .rgbx)");
    {
        ut_write_opts o = {0};
        o.format = UT_FILE_FORMAT_PPM;
        snprintf(path, sizeof path, "%s/", dir);
        expect_status(ctx, ut_image_write(img, path, &o), UT_ERR_IO,
                      "cannot write: is a directory");
    }
    assert_int_equal(count_entries(dir), 1);
    expect_status(ctx, ut_image_write(img, "", NULL), UT_ERR_ARG, "empty");
    /* A target that is a directory: the data is complete but the final rename fails; the
     * temporary must go too. */
    snprintf(path, sizeof path, "%s/d.ppm", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    write_bytes(join(path, "inside"), "x", 1);
    expect_status(ctx, ut_image_write(img, path, NULL), UT_ERR_IO, "d.ppm: cannot write: ");
    assert_int_equal(count_entries(dir), 2);
    assert_int_equal(count_entries(path), 1);
    remove_tree(path);
    ut_image_free(img);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

static const char old_content[] = "the old file, which must survive\n";

static void expect_old_file(const char *dir, const char *path)
{
    size_t n;
    unsigned char *f = slurp(path, &n);
    assert_int_equal(n, sizeof old_content - 1);
    assert_memory_equal(f, old_content, n);
    free(f);
    assert_int_equal(count_entries(dir), 1);       /* no temporary left behind */
}

static void test_write_keeps_old_file(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("keep");
    ut_image *img = pattern8(ctx, 4, 4);
    ut_write_opts o = {0};
    const char *xyz = join(dir, "a.xyz"), *png = join(dir, "a.png"), *exr = join(dir, "a.exr");
    (void)state;
    write_bytes(xyz, old_content, sizeof old_content - 1);
    expect_status(ctx, ut_image_write(img, xyz, NULL), UT_ERR_ARG,
                  "a.xyz: unknown output extension '.xyz' (expected .png .exr .ppm .rgbx)");
    expect_old_file(dir, xyz);
    o.format = (ut_file_format)42;
    expect_status(ctx, ut_image_write(img, xyz, &o), UT_ERR_RANGE, "format");
    expect_old_file(dir, xyz);
    remove(xyz);

    write_bytes(png, old_content, sizeof old_content - 1);
    memset(&o, 0, sizeof o);
    o.png_bits = 12;
    if (ut_feature_available(UT_FEATURE_PNG))
        expect_status(ctx, ut_image_write(img, png, &o), UT_ERR_RANGE, "png_bits is 12");
    else
        expect_status(ctx, ut_image_write(img, png, &o), UT_ERR_UNSUPPORTED,
                      "PNG output needs libpng: install libpng-dev");
    expect_old_file(dir, png);
    remove(png);

    if (!ut_feature_available(UT_FEATURE_EXR)) {
        write_bytes(exr, old_content, sizeof old_content - 1);
        expect_status(ctx, ut_image_write(img, exr, NULL), UT_ERR_UNSUPPORTED,
                      "install libopenexr-dev");
        expect_old_file(dir, exr);
        remove(exr);
    }
    ut_image_free(img);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_write_clean_and_mode(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = fresh_dir("clean");
    ut_image *img = pattern8(ctx, 5, 3);
    static const char *const names[4] = {"a.ppm", "a.rgbx", "a.png", "a.exr"};
    mode_t old = umask(027);
    int i, files = 0;
    (void)state;
    for (i = 0; i < 4; i++) {
        struct stat sb;
        if ((i == 2 && !ut_feature_available(UT_FEATURE_PNG)) ||
            (i == 3 && !ut_feature_available(UT_FEATURE_EXR)))
            continue;
        assert_int_equal(ut_image_write(img, join(dir, names[i]), NULL), UT_OK);
        files++;
        assert_int_equal(count_entries(dir), files);    /* only the targets, no temp files */
        assert_int_equal(stat(join(dir, names[i]), &sb), 0);
        assert_int_equal(sb.st_mode & 0777, 0640);       /* 0666 & ~umask, like a new file */
        /* Overwriting an existing file replaces it. */
        assert_int_equal(ut_image_write(img, join(dir, names[i]), NULL), UT_OK);
        assert_int_equal(count_entries(dir), files);
    }
    umask(old);
    /* A relative path (no directory part) writes in the current directory. */
    {
        char cwd[1024];
        assert_non_null(getcwd(cwd, sizeof cwd));
        assert_int_equal(chdir(dir), 0);
        assert_int_equal(ut_image_write(img, "rel.ppm", NULL), UT_OK);
        assert_int_equal(chdir(cwd), 0);
        assert_int_equal(count_entries(dir), files + 1);
    }
    ut_image_free(img);
    remove_tree(dir);
    ut_context_destroy(ctx);
}

/* An allocator that fails the k-th allocation. */
typedef struct fail_alloc { int count, fail_at; } fail_alloc;
static void *fa_alloc(size_t n, void *user)
{
    fail_alloc *fa = user;
    if (++fa->count == fa->fail_at)
        return NULL;
    return malloc(n);
}
static void *fa_realloc(void *p, size_t n, void *user)
{
    fail_alloc *fa = user;
    if (++fa->count == fa->fail_at)
        return NULL;
    return realloc(p, n);
}
static void fa_free(void *p, void *user) { (void)user; free(p); }

/* Every allocation failure while writing leaves the old file intact and no temporary. */
static void test_write_alloc_failures(void **state)
{
    const char *dir = fresh_dir("allocfail");
    static const char *const names[4] = {"a.ppm", "a.rgbx", "a.png", "a.exr"};
    int i;
    (void)state;
    for (i = 0; i < 4; i++) {
        const char *path = join(dir, names[i]);
        fail_alloc fa = {0, 0};
        ut_context_desc d;
        ut_context *ctx = NULL;
        ut_image *img = NULL;
        ut_write_opts o = {0};
        int k, failures = 0;
        if ((i == 2 && !ut_feature_available(UT_FEATURE_PNG)) ||
            (i == 3 && !ut_feature_available(UT_FEATURE_EXR)))
            continue;
        memset(&d, 0, sizeof d);
        d.threads = 1;
        d.allocator.alloc_fn = fa_alloc;
        d.allocator.realloc_fn = fa_realloc;
        d.allocator.free_fn = fa_free;
        d.allocator.user = &fa;
        assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
        assert_int_equal(ut_image_create(ctx, 9, 7, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
        o.png_bits = 16;
        write_bytes(path, old_content, sizeof old_content - 1);
        for (k = 1; k < 10000; k++) {
            ut_status st;
            fa.count = 0;
            fa.fail_at = k;
            st = ut_image_write(img, path, &o);
            if (st == UT_OK)
                break;
            failures++;
            if (st != UT_ERR_NOMEM)
                fail_msg("%s, allocation %d failing: %s '%s'", names[i], k,
                         ut_status_name(st), ut_last_error(ctx));
            assert_non_null(strstr(ut_last_error(ctx), names[i]));
            expect_old_file(dir, path);
        }
        assert_true(failures >= 2);        /* name buffers, rows */
        assert_int_equal(count_entries(dir), 1);
        remove(path);
        fa.fail_at = 0;
        ut_image_free(img);
        ut_context_destroy(ctx);
    }
    remove_tree(dir);
}

/* The log hook sees one message, with the path, for a failed write. */
typedef struct log_rec { int n; char last[1024]; } log_rec;
static void log_fn(void *user, const char *line)
{
    log_rec *r = user;
    r->n++;
    snprintf(r->last, sizeof r->last, "%s", line);
}

static void test_write_log_once(void **state)
{
    const char *dir = fresh_dir("logonce");
    log_rec rec = {0, ""};
    fail_alloc fa = {0, 0};
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_image *img = NULL;
    (void)state;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    d.log_fn = log_fn;
    d.log_user = &rec;
    d.allocator.alloc_fn = fa_alloc;
    d.allocator.realloc_fn = fa_realloc;
    d.allocator.free_fn = fa_free;
    d.allocator.user = &fa;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_int_equal(ut_image_create(ctx, 9, 7, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    fa.count = 0;
    fa.fail_at = 3;                        /* path, temp name, then the PPM row buffer */
    assert_int_equal(ut_image_write(img, join(dir, "x.ppm"), NULL), UT_ERR_NOMEM);
    assert_int_equal(rec.n, 1);
    assert_non_null(strstr(rec.last, "x.ppm: out of memory"));
    assert_int_equal(count_entries(dir), 0);
    fa.fail_at = 0;
    ut_image_free(img);
    ut_context_destroy(ctx);
    remove_tree(dir);
}

static void test_format_from_path(void **state)
{
    (void)state;
    assert_int_equal(ut_file_format_from_path("a.png"), UT_FILE_FORMAT_PNG);
    assert_int_equal(ut_file_format_from_path("dir.x/A.PNG"), UT_FILE_FORMAT_PNG);
    assert_int_equal(ut_file_format_from_path("a.Exr"), UT_FILE_FORMAT_EXR);
    assert_int_equal(ut_file_format_from_path("a.ppm"), UT_FILE_FORMAT_PPM);
    assert_int_equal(ut_file_format_from_path("a.rgbx"), UT_FILE_FORMAT_RGBX);
    assert_int_equal(ut_file_format_from_path("a.jpg"), UT_FILE_FORMAT_DEFAULT);
    assert_int_equal(ut_file_format_from_path("png"), UT_FILE_FORMAT_DEFAULT);
    assert_int_equal(ut_file_format_from_path("x.png/file"), UT_FILE_FORMAT_DEFAULT);
    assert_int_equal(ut_file_format_from_path(NULL), UT_FILE_FORMAT_DEFAULT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ppm_round_trip),
        cmocka_unit_test(test_ppm_reader),
        cmocka_unit_test(test_rgbx_layout),
        cmocka_unit_test(test_png_8bit_exact),
        cmocka_unit_test(test_png_16bit),
        cmocka_unit_test(test_png_srgb),
        cmocka_unit_test(test_png_reader_variants),
        cmocka_unit_test(test_png_bad_files),
        cmocka_unit_test(test_png_huge_chunk),
        cmocka_unit_test(test_exr_float_exact),
        cmocka_unit_test(test_exr_half),
        cmocka_unit_test(test_exr_rgb_only),
        cmocka_unit_test(test_exr_reader_variants),
        cmocka_unit_test(test_exr_bad_files),
        cmocka_unit_test(test_write_missing_dir),
        cmocka_unit_test(test_write_keeps_old_file),
        cmocka_unit_test(test_write_clean_and_mode),
        cmocka_unit_test(test_write_alloc_failures),
        cmocka_unit_test(test_write_log_once),
        cmocka_unit_test(test_format_from_path),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
