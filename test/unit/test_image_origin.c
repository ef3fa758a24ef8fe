/* test/unit/test_image_origin.c: partial images (ut_write_opts.origin, ut_image_read_origin;
 * docs/formats.md, "Partial images").  Each format's bytes are checked against its own
 * specification, not against our reader: the PPM header text, the PNG chunk list (oFFs: two
 * big-endian int32 and unit 0 = pixel, tEXt "utah-region", both before IDAT, CRCs checked),
 * the EXR header's dataWindow / displayWindow box2i attributes (max inclusive); then each
 * reads back with its place and pixels; malformed or disagreeing metadata is refused. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define PW 43
#define PH 29

static const ut_image_origin at = { true, 37, 0, 80, 60 };

static ut_image *pattern(ut_context *ctx)
{
    return th_pattern8(ctx, PW, PH);
}

static unsigned long be32(const unsigned char *p)
{
    return (unsigned long)p[0] << 24 | (unsigned long)p[1] << 16 | (unsigned long)p[2] << 8 |
           p[3];
}

static long le32(const unsigned char *p)
{
    unsigned long v = (unsigned long)p[3] << 24 | (unsigned long)p[2] << 16 |
                      (unsigned long)p[1] << 8 | p[0];
    return v >= 0x80000000ul ? (long)(v - 0x80000000ul) - 0x7fffffffL - 1 : (long)v;
}

/* CRC-32 of ISO 3309 / PNG (reflected polynomial 0xedb88320), bit by bit. */
static unsigned long crc32_png(const unsigned char *p, size_t n)
{
    unsigned long c = 0xfffffffful;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = c & 1 ? (c >> 1) ^ 0xedb88320ul : c >> 1;
    }
    return c ^ 0xfffffffful;
}

/* Rewrite every chunk's CRC (after a test edits a chunk's data in place). */
static void png_fix_crcs(unsigned char *b, size_t n)
{
    size_t at_ = 8;
    while (at_ + 12 <= n) {
        size_t len = be32(b + at_);
        unsigned long c = crc32_png(b + at_ + 4, len + 4);
        b[at_ + 8 + len] = (unsigned char)(c >> 24);
        b[at_ + 9 + len] = (unsigned char)(c >> 16);
        b[at_ + 10 + len] = (unsigned char)(c >> 8);
        b[at_ + 11 + len] = (unsigned char)c;
        at_ += 12 + len;
    }
}

static void encode(ut_image *img, ut_file_format f, const ut_image_origin *o, void **data,
                   size_t *n)
{
    ut_write_opts w;
    memset(&w, 0, sizeof w);
    w.format = f;
    if (o)
        w.origin = *o;
    assert_int_equal(ut_image_encode(img, &w, data, n), UT_OK);
}

static void read_back(ut_context *ctx, const char *name, const void *data, size_t n,
                      ut_status want, ut_image_origin *o, ut_image **img)
{
    const char *p = th_join(th_fresh_dir(name), name);   /* each name read once */
    ut_status st;
    th_write_bytes(p, data, n);
    st = ut_image_read_origin(ctx, p, img, o);
    if (st != want)
        fail_msg("%s: status %d, expected %d (%s)", name, st, want, ut_last_error(ctx));
}

/* The same 8-bit colours (an EXR's half holds k / 255 to within 2^-11 relative, well inside
 * the rounding to 8 bits). */
static void same_pixels(const ut_image *a, const ut_image *b)
{
    int x, y;
    assert_int_equal(ut_image_width(a), ut_image_width(b));
    assert_int_equal(ut_image_height(a), ut_image_height(b));
    for (y = 0; y < ut_image_height(a); y++)
        for (x = 0; x < ut_image_width(a); x++) {
            float p[4], q[4];
            ut_image_get(a, x, y, p);
            ut_image_get(b, x, y, q);
            assert_int_equal(lrintf(p[0] * 255), lrintf(q[0] * 255));
            assert_int_equal(lrintf(p[1] * 255), lrintf(q[1] * 255));
            assert_int_equal(lrintf(p[2] * 255), lrintf(q[2] * 255));
        }
}

static void expect_origin(const ut_image_origin *o, int x, int y, int fw, int fh)
{
    assert_true(o->placed);
    assert_int_equal(o->x, x);
    assert_int_equal(o->y, y);
    assert_int_equal(o->full_width, fw);
    assert_int_equal(o->full_height, fh);
}

static void test_ppm_part(void **state)
{
    static const char head[] = "P6\n# utah-region full 80 60 region 37 0 80 29\n43 29\n255\n";
    ut_context *ctx = th_ctx();
    ut_image *img = pattern(ctx), *back = NULL;
    ut_image_origin o;
    unsigned char *b;
    void *data = NULL;
    size_t n = 0;
    (void)state;
    encode(img, UT_FILE_FORMAT_PPM, &at, &data, &n);
    b = data;
    assert_true(n == sizeof head - 1 + (size_t)PW * PH * 3);
    assert_memory_equal(b, head, sizeof head - 1);
    read_back(ctx, "p.ppm", data, n, UT_OK, &o, &back);
    expect_origin(&o, 37, 0, 80, 60);
    same_pixels(img, back);
    ut_image_free(back);
    /* the comment must describe this image inside its frame */
    b[35] = '1';                       /* "region 17 0 80 29": 63 wide, not 43 */
    read_back(ctx, "bad.ppm", data, n, UT_ERR_PARSE, &o, &back);
    assert_null(back);
    assert_false(o.placed);
    assert_non_null(strstr(ut_last_error(ctx), "bad.ppm:2: expected 'full W H region"));
    ut_buffer_free(ctx, data);
    /* no metadata: read, and not placed */
    encode(img, UT_FILE_FORMAT_PPM, NULL, &data, &n);
    read_back(ctx, "plain.ppm", data, n, UT_OK, &o, &back);
    assert_false(o.placed);
    ut_image_free(back);
    ut_buffer_free(ctx, data);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* The chunk of type t in a PNG's chunk list: its data offset (0: none), and whether it
 * comes before the first IDAT; every CRC checked on the way. */
static size_t png_chunk(const unsigned char *b, size_t n, const char *t, size_t *len,
                        bool *before_idat)
{
    size_t p = 8;
    bool idat = false;
    assert_memory_equal(b, "\x89PNG\r\n\x1a\n", 8);
    while (p + 12 <= n) {
        size_t l = be32(b + p);
        assert_true(p + 12 + l <= n);
        assert_true(crc32_png(b + p + 4, l + 4) == be32(b + p + 8 + l));
        if (!memcmp(b + p + 4, t, 4)) {
            *len = l;
            *before_idat = !idat;
            return p + 8;
        }
        idat = idat || !memcmp(b + p + 4, "IDAT", 4);
        p += 12 + l;
    }
    return 0;
}

static void test_png_part(void **state)
{
    static const char text[] = "utah-region\0full 80 60 region 37 0 80 29";
    ut_context *ctx;
    ut_image *img, *back = NULL;
    ut_image_origin o;
    unsigned char *b;
    void *data = NULL;
    size_t n = 0, off, len = 0;
    bool early = false;
    (void)state;
    if (!th_need(UT_FEATURE_PNG, "test_png_part"))
        return;
    ctx = th_ctx();
    img = pattern(ctx);
    encode(img, UT_FILE_FORMAT_PNG, &at, &data, &n);
    b = data;
    off = png_chunk(b, n, "oFFs", &len, &early);
    assert_true(off && early && len == 9);
    assert_true(be32(b + off) == 37 && be32(b + off + 4) == 0 && b[off + 8] == 0);
    off = png_chunk(b, n, "tEXt", &len, &early);
    assert_true(off && early && len == sizeof text - 1);
    assert_memory_equal(b + off, text, sizeof text - 1);
    read_back(ctx, "p.png", data, n, UT_OK, &o, &back);
    expect_origin(&o, 37, 0, 80, 60);
    same_pixels(img, back);
    ut_image_free(back);
    /* the oFFs chunk and the text disagree: refused */
    off = png_chunk(b, n, "oFFs", &len, &early);
    b[off + 3] = 36;
    png_fix_crcs(b, n);
    read_back(ctx, "offs.png", data, n, UT_ERR_PARSE, &o, &back);
    assert_non_null(strstr(ut_last_error(ctx), "oFFs chunk puts the image at (36, 0)"));
    /* a text that does not fit the image: refused */
    b[off + 3] = 37;
    png_fix_crcs(b, n);
    off = png_chunk(b, n, "tEXt", &len, &early);
    b[off + len - 1] = '8';            /* "region 37 0 80 28": 28 rows, the image has 29 */
    png_fix_crcs(b, n);
    read_back(ctx, "text.png", data, n, UT_ERR_PARSE, &o, &back);
    assert_non_null(strstr(ut_last_error(ctx), "expected one utah-region text"));
    ut_buffer_free(ctx, data);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* An EXR header attribute's value (OpenEXR file layout: magic, version, then name\0 type\0
 * int32 size, value, up to an empty name); NULL if absent. */
static const unsigned char *exr_attr(const unsigned char *b, size_t n, const char *name,
                                     const char *type, long size)
{
    size_t p = 8;
    assert_true(n > 8 && le32(b) == 20000630L);
    while (p < n && b[p]) {
        const char *nm = (const char *)b + p, *ty;
        long sz;
        p += strlen(nm) + 1;
        ty = (const char *)b + p;
        p += strlen(ty) + 1;
        sz = le32(b + p);
        p += 4;
        if (!strcmp(nm, name)) {
            assert_string_equal(ty, type);
            assert_true(sz == size);
            return b + p;
        }
        p += (size_t)sz;
    }
    return NULL;
}

static void test_exr_part(void **state)
{
    ut_context *ctx;
    ut_image *img, *back = NULL;
    ut_image_origin o;
    const unsigned char *w;
    void *data = NULL;
    size_t n = 0;
    (void)state;
    if (!th_need(UT_FEATURE_EXR, "test_exr_part"))
        return;
    ctx = th_ctx();
    img = pattern(ctx);
    encode(img, UT_FILE_FORMAT_EXR, &at, &data, &n);
    w = exr_attr(data, n, "dataWindow", "box2i", 16);
    assert_non_null(w);
    assert_true(le32(w) == 37 && le32(w + 4) == 0 && le32(w + 8) == 79 && le32(w + 12) == 28);
    w = exr_attr(data, n, "displayWindow", "box2i", 16);
    assert_non_null(w);
    assert_true(le32(w) == 0 && le32(w + 4) == 0 && le32(w + 8) == 79 && le32(w + 12) == 59);
    read_back(ctx, "p.exr", data, n, UT_OK, &o, &back);
    expect_origin(&o, 37, 0, 80, 60);
    same_pixels(img, back);
    ut_image_free(back);
    ut_buffer_free(ctx, data);
    /* a whole image: both windows the image, placed at (0, 0) of itself */
    encode(img, UT_FILE_FORMAT_EXR, NULL, &data, &n);
    w = exr_attr(data, n, "dataWindow", "box2i", 16);
    assert_true(le32(w) == 0 && le32(w + 8) == PW - 1 && le32(w + 12) == PH - 1);
    read_back(ctx, "whole.exr", data, n, UT_OK, &o, &back);
    expect_origin(&o, 0, 0, PW, PH);
    ut_image_free(back);
    ut_buffer_free(ctx, data);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* An origin that puts the image outside its frame is refused before anything is written. */
static void test_bad_origin(void **state)
{
    static const ut_image_origin bad[] = {
        { true, 38, 0, 80, 60 }, { true, -1, 0, 80, 60 }, { true, 0, 0, 0, 60 },
        { true, 0, 40, 80, 60 }, { true, 0, 0, 70000, 60 },
    };
    ut_context *ctx = th_ctx();
    ut_image *img = pattern(ctx);
    const char *dir = th_fresh_dir("badorigin");
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ut_write_opts w;
        void *data = NULL;
        size_t n = 0;
        memset(&w, 0, sizeof w);
        w.origin = bad[i];
        th_expect_status(ctx, ut_image_write(img, th_join(dir, "o.ppm"), &w), UT_ERR_RANGE,
                         "origin");
        w.format = UT_FILE_FORMAT_PPM;
        th_expect_status(ctx, ut_image_encode(img, &w, &data, &n), UT_ERR_RANGE, "origin");
        assert_null(data);
    }
    assert_int_equal(th_count_entries(dir), 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ppm_part),
        cmocka_unit_test(test_png_part),
        cmocka_unit_test(test_exr_part),
        cmocka_unit_test(test_bad_origin),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
