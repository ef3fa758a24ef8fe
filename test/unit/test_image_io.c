/* test/unit/test_image_io.c: image files: PPM write + read round trips (8-bit exact), the
 * PPM reader on hand-written bytes, the raw RGBx byte layout, and atomic output in every
 * format (no partial or clobbered file on any failure, including every allocation failure).
 * PNG: test_image_png.c; EXR: test_image_exr.c. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- PPM -------------------------------------------------------------------------------- */

static void test_ppm_round_trip(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("ppm_rt");
    const char *path = th_join(dir, "a.ppm");
    ut_image *img = th_pattern8(ctx, 13, 7), *rd = NULL;
    const unsigned char *a, *b;
    unsigned char *file;
    size_t n, i;
    static const char head[] = "P6\n13 7\n255\n";
    (void)state;
    assert_int_equal(ut_image_write(img, path, NULL), UT_OK);
    file = th_slurp(path, &n);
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
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_ppm_reader(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("ppm_rd");
    ut_image *img = NULL;
    float c[4];
    (void)state;
    {   /* comments anywhere in the header, CR LF, maxval 15 (1 byte per sample) */
        static const char f[] = "P6 # a comment\r\n# another\n 2\t1\n#c\n15\n"
                                "\x0f\x00\x05\x01\x02\x03";
        assert_int_equal(th_read_bytes(ctx, dir, "c.ppm", f, sizeof f - 1, &img), UT_OK);
        assert_int_equal(ut_image_format(img), UT_PIXEL_FORMAT_RGBAF32);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f && c[1] == 0.0f && c[2] == 5.0f / 15.0f && c[3] == 1.0f);
        ut_image_get(img, 1, 0, c);
        assert_true(c[0] == 1.0f / 15.0f && c[2] == 3.0f / 15.0f);
        ut_image_free(img);
    }
    {   /* maxval 65535: 2 bytes per sample, big-endian */
        static const unsigned char f[] = "P6\n1 1\n65535\n\xff\xff\x80\x00\x00\x01";
        assert_int_equal(th_read_bytes(ctx, dir, "w.ppm", f, sizeof f - 1, &img), UT_OK);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f);
        assert_true(c[1] == (float)(32768.0 / 65535.0));
        assert_true(c[2] == (float)(1.0 / 65535.0));
        ut_image_free(img);
    }
    {   /* maxval 1000 also uses 2 bytes */
        static const unsigned char f[] = "P6\n1 1\n1000\n\x03\xe8\x01\xf4\x00\x00";
        assert_int_equal(th_read_bytes(ctx, dir, "k.ppm", f, sizeof f - 1, &img), UT_OK);
        ut_image_get(img, 0, 0, c);
        assert_true(c[0] == 1.0f && c[1] == 0.5f && c[2] == 0.0f);
        ut_image_free(img);
    }
    {   /* truncated pixel data: the exact message */
        static const char f[] = "P6\n2 2\n255\n\x01\x02\x03\x04\x05";
        img = (ut_image *)1;
        th_expect_status(ctx, th_read_bytes(ctx, dir, "t.ppm", f, sizeof f - 1, &img), UT_ERR_PARSE,
                      "t.ppm: expected 12 bytes of pixel data, found 5");
        assert_null(img);
    }
    th_expect_status(ctx, th_read_bytes(ctx, dir, "p3.ppm", "P3\n1 1\n255\n1 2 3\n", 17, &img),
                  UT_ERR_PARSE, "p3.ppm:1: expected the binary PPM magic number P6, found P3");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "z.ppm", "P6\n1 1\n0\n\0\0\0", 12, &img),
                  UT_ERR_PARSE, "z.ppm:3: expected a maxval in 1..65535, found 0");
    th_expect_status(ctx,
                     th_read_bytes(ctx, dir, "m.ppm", "P6\n1 1\n65536\n\0\0\0\0\0\0", 19, &img),
                     UT_ERR_PARSE, "m.ppm:3: expected a maxval");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "big.ppm", "P6\n70000 1\n255\n", 15, &img),
                  UT_ERR_RANGE, "big.ppm:2: expected a width in 1..65536, found 70000");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "ov.ppm", "P6\n99999999999999999999 1\n255\n", 31,
                                  &img),
                  UT_ERR_RANGE, "ov.ppm:2: expected a width in 1..65536, found more than");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "zw.ppm", "P6\n0 1\n255\n", 11, &img),
                  UT_ERR_PARSE, "zw.ppm:2: expected a width");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "x.ppm", "P6\n1 x\n255\n", 11, &img),
                  UT_ERR_PARSE, "x.ppm:2: expected a height, found 'x'");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "e.ppm", "P6\n1 1", 6, &img),
                  UT_ERR_PARSE, "e.ppm:2: expected a maxval, found end of file");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "s.ppm", "P6\n1 1\n10\n\x0b\x00\x00", 13, &img),
                  UT_ERR_PARSE, "exceeds the maxval 10");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "png.ppm", "\x89PNG\r\n\x1a\n", 8, &img),
                  UT_ERR_PARSE, "png.ppm:1: expected the PPM magic number P6");
    th_expect_status(ctx, th_read_bytes(ctx, dir, "empty.ppm", "", 0, &img), UT_ERR_PARSE,
                  "empty.ppm:1:");
    th_expect_status(ctx, ut_image_read(ctx, th_join(dir, "missing.ppm"), &img), UT_ERR_IO,
                  "missing.ppm");
    th_expect_status(ctx, ut_image_read(ctx, th_join(dir, "a.xyz"), &img), UT_ERR_ARG,
                  "unknown image extension '.xyz'");
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- raw RGBx --------------------------------------------------------------------------- */

static void test_rgbx_layout(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("rgbx");
    const char *path = th_join(dir, "a.rgbx");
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
    file = th_slurp(path, &n);
    assert_int_equal(n, 16);
    assert_memory_equal(file, want, 16);
    free(file);
    assert_int_equal(ut_image_read_rgbx(ctx, path, 2, 2, &rd), UT_OK);
    assert_int_equal(ut_image_format(rd), UT_PIXEL_FORMAT_RGBA8);
    assert_memory_equal(ut_image_cdata(rd), want, 16);
    ut_image_free(rd);
    th_expect_status(ctx, ut_image_read_rgbx(ctx, path, 3, 2, &rd), UT_ERR_PARSE,
                  "expected 24 bytes of raw RGBx data (3 x 2 x 4), found 16");
    assert_null(rd);
    th_expect_status(ctx, ut_image_read_rgbx(ctx, path, 0, 2, &rd), UT_ERR_RANGE, "0 x 2");
    th_expect_status(ctx, ut_image_read(ctx, path, &rd), UT_ERR_ARG, "ut_image_read_rgbx");
    /* The explicit format wins over the extension. */
    {
        ut_write_opts o = {0};
        o.format = UT_FILE_FORMAT_RGBX;
        assert_int_equal(ut_image_write(img, th_join(dir, "raw.bin"), &o), UT_OK);
        file = th_slurp(th_join(dir, "raw.bin"), &n);
        assert_int_equal(n, 16);
        assert_memory_equal(file, want, 16);
        free(file);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- atomic output ---------------------------------------------------------------------- */

static void test_write_missing_dir(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("missing");
    const char *sub = th_join(dir, "no/such/dir");
    ut_image *img = th_pattern8(ctx, 4, 4);
    char path[700];
    (void)state;
    snprintf(path, sizeof path, "%s/out.ppm", sub);
    th_expect_status(ctx, ut_image_write(img, path, NULL), UT_ERR_IO, "out.ppm: cannot write: ");
    assert_non_null(strstr(ut_last_error(ctx), "No such file or directory"));
    assert_int_equal(th_count_entries(dir), 0);
    /* A parent that is a regular file. */
    th_write_bytes(th_join(dir, "file"), "x", 1);
    th_expect_status(ctx, ut_image_write(img, th_join(dir, "file/out.rgbx"), NULL), UT_ERR_IO,
                  "file/out.rgbx: cannot write: Not a directory");
    assert_int_equal(th_count_entries(dir), 1);
    /* No extension; a path naming a directory. */
    th_expect_status(ctx, ut_image_write(img, th_join(dir, "noext"), NULL), UT_ERR_ARG,
                  "noext: no output extension (expected .png .exr .ppm .rgbx)");
    {
        ut_write_opts o = {0};
        o.format = UT_FILE_FORMAT_PPM;
        snprintf(path, sizeof path, "%s/", dir);
        th_expect_status(ctx, ut_image_write(img, path, &o), UT_ERR_IO,
                      "cannot write: is a directory");
    }
    assert_int_equal(th_count_entries(dir), 1);
    th_expect_status(ctx, ut_image_write(img, "", NULL), UT_ERR_ARG, "empty");
    /* A target that is a directory: the data is complete but the final rename fails; the
     * temporary must go too. */
    snprintf(path, sizeof path, "%s/d.ppm", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    th_write_bytes(th_join(path, "inside"), "x", 1);
    th_expect_status(ctx, ut_image_write(img, path, NULL), UT_ERR_IO, "d.ppm: cannot write: ");
    assert_int_equal(th_count_entries(dir), 2);
    assert_int_equal(th_count_entries(path), 1);
    th_remove_tree(path);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static const char old_content[] = "the old file, which must survive\n";

static void expect_old_file(const char *dir, const char *path)
{
    size_t n;
    unsigned char *f = th_slurp(path, &n);
    assert_int_equal(n, sizeof old_content - 1);
    assert_memory_equal(f, old_content, n);
    free(f);
    assert_int_equal(th_count_entries(dir), 1);       /* no temporary left behind */
}

static void test_write_keeps_old_file(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("keep");
    ut_image *img = th_pattern8(ctx, 4, 4);
    ut_write_opts o = {0};
    const char *xyz = th_join(dir, "a.xyz"), *png = th_join(dir, "a.png"),
               *exr = th_join(dir, "a.exr");
    (void)state;
    th_write_bytes(xyz, old_content, sizeof old_content - 1);
    th_expect_status(ctx, ut_image_write(img, xyz, NULL), UT_ERR_ARG,
                  "a.xyz: unknown output extension '.xyz' (expected .png .exr .ppm .rgbx)");
    expect_old_file(dir, xyz);
    o.format = (ut_file_format)42;
    th_expect_status(ctx, ut_image_write(img, xyz, &o), UT_ERR_RANGE, "format");
    expect_old_file(dir, xyz);
    remove(xyz);

    th_write_bytes(png, old_content, sizeof old_content - 1);
    memset(&o, 0, sizeof o);
    o.png_bits = 12;
    if (ut_feature_available(UT_FEATURE_PNG))
        th_expect_status(ctx, ut_image_write(img, png, &o), UT_ERR_RANGE, "png_bits is 12");
    else
        th_expect_status(ctx, ut_image_write(img, png, &o), UT_ERR_UNSUPPORTED,
                      "PNG output needs libpng: install libpng-dev");
    expect_old_file(dir, png);
    remove(png);

    if (!ut_feature_available(UT_FEATURE_EXR)) {
        th_write_bytes(exr, old_content, sizeof old_content - 1);
        th_expect_status(ctx, ut_image_write(img, exr, NULL), UT_ERR_UNSUPPORTED,
                      "install libopenexr-dev");
        expect_old_file(dir, exr);
        remove(exr);
    }
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

static void test_write_clean_and_mode(void **state)
{
    ut_context *ctx = th_ctx();
    const char *dir = th_fresh_dir("clean");
    ut_image *img = th_pattern8(ctx, 5, 3);
    static const char *const names[4] = {"a.ppm", "a.rgbx", "a.png", "a.exr"};
    mode_t old = umask(027);
    int i, files = 0;
    (void)state;
    for (i = 0; i < 4; i++) {
        struct stat sb;
        if ((i == 2 && !ut_feature_available(UT_FEATURE_PNG)) ||
            (i == 3 && !ut_feature_available(UT_FEATURE_EXR)))
            continue;
        assert_int_equal(ut_image_write(img, th_join(dir, names[i]), NULL), UT_OK);
        files++;
        assert_int_equal(th_count_entries(dir), files);    /* only the targets, no temp files */
        assert_int_equal(stat(th_join(dir, names[i]), &sb), 0);
        assert_int_equal(sb.st_mode & 0777, 0640);       /* 0666 & ~umask, like a new file */
        /* Overwriting an existing file replaces it. */
        assert_int_equal(ut_image_write(img, th_join(dir, names[i]), NULL), UT_OK);
        assert_int_equal(th_count_entries(dir), files);
    }
    umask(old);
    /* A relative path (no directory part) writes in the current directory. */
    {
        char cwd[1024];
        assert_non_null(getcwd(cwd, sizeof cwd));
        assert_int_equal(chdir(dir), 0);
        assert_int_equal(ut_image_write(img, "rel.ppm", NULL), UT_OK);
        assert_int_equal(chdir(cwd), 0);
        assert_int_equal(th_count_entries(dir), files + 1);
    }
    ut_image_free(img);
    th_remove_tree(dir);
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
    const char *dir = th_fresh_dir("allocfail");
    static const char *const names[4] = {"a.ppm", "a.rgbx", "a.png", "a.exr"};
    int i;
    (void)state;
    for (i = 0; i < 4; i++) {
        const char *path = th_join(dir, names[i]);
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
        th_write_bytes(path, old_content, sizeof old_content - 1);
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
        assert_int_equal(th_count_entries(dir), 1);
        remove(path);
        fa.fail_at = 0;
        ut_image_free(img);
        ut_context_destroy(ctx);
    }
    th_remove_tree(dir);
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
    const char *dir = th_fresh_dir("logonce");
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
    fa.fail_at = 4;                        /* path, temp name, file buffer, the PPM row */
    assert_int_equal(ut_image_write(img, th_join(dir, "x.ppm"), NULL), UT_ERR_NOMEM);
    assert_int_equal(rec.n, 1);
    assert_non_null(strstr(rec.last, "x.ppm: out of memory"));
    assert_int_equal(th_count_entries(dir), 0);
    fa.fail_at = 0;
    ut_image_free(img);
    ut_context_destroy(ctx);
    th_remove_tree(dir);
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
