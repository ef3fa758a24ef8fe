/* test/helpers.c: see helpers.h. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include "scene/scene_impl.h"
#include <dirent.h>
#include <sys/stat.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

ut_context *th_ctx(void)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_non_null(ctx);
    return ctx;
}

ut_status th_load(ut_context *ctx, const char *name, const char *text, ut_scene **out)
{
    return ut_scene_load_memory(ctx, name, text, strlen(text), out);
}

void th_expect_fail(const char *name, const char *text, ut_status st, const char *want)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = (ut_scene *)1;
    ut_status got = th_load(ctx, name, text, &sc);
    if (got != st || !strstr(ut_last_error(ctx), want))
        print_error("loading %s: got %s '%s', wanted %s containing '%s'\n", name,
                    ut_status_name(got), ut_last_error(ctx), ut_status_name(st), want);
    assert_int_equal(got, st);
    assert_null(sc);
    assert_non_null(strstr(ut_last_error(ctx), want));
    ut_context_destroy(ctx);
}

bool th_inside_topleft(const double x[3], const double y[3], double px, double py,
                       int *on_edge)
{
    double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    int k;
    for (k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double ax = x[a], ay = y[a], bx = x[b], by = y[b], e, dx, dy;
        if (area < 0) {       /* orient so that the interior is on the positive side */
            double t = ax;
            ax = bx; bx = t;
            t = ay; ay = by; by = t;
        }
        dx = bx - ax;
        dy = by - ay;
        e = dx * (py - ay) - dy * (px - ax);
        if (on_edge)
            *on_edge += e == 0;
        /* e == 0 is inside only on a top edge (dy == 0, dx > 0) or a left edge (dy < 0) */
        if (e < 0 || (e == 0 && !(dy < 0 || (dy == 0 && dx > 0))))
            return false;
    }
    return true;
}

ut_image *th_image(ut_context *ctx, int w, int h, ut_pixel_format fmt)
{
    ut_image *img = NULL;
    assert_int_equal(ut_image_create(ctx, w, h, fmt, &img), UT_OK);
    assert_non_null(img);
    return img;
}

ut_image *th_render(ut_context *ctx, const char *text, const ut_render_opts *opts,
                    ut_render_stats *stats)
{
    ut_scene *sc = NULL;
    ut_image *img;
    ut_render_opts o, res;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (th_load(ctx, "t.utah", text, &sc) != UT_OK)
        fail_msg("load: %s", ut_last_error(ctx));
    if (ut_render_opts_resolve(ctx, sc, &o, &res) != UT_OK)
        fail_msg("options: %s", ut_last_error(ctx));
    img = th_image(ctx, res.width, res.height, UT_PIXEL_FORMAT_RGBAF32);
    if (ut_render(ctx, sc, &o, img, stats) != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    ut_scene_free(sc);
    return img;
}

ut_image *th_render_scene(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                          ut_render_stats *stats)
{
    ut_image *img = th_image(ctx, o->width, o->height, UT_PIXEL_FORMAT_RGBAF32);
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (ut_render(ctx, sc, o, img, stats) != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    return img;
}

const char *th_shared(const char *rel)
{
    static char buf[4][512];
    static int k;
    const char *root = getenv("UT_SHARED");
    char *b = buf[k++ & 3];
    /* the copies in test/data (test/data/PROVENANCE.md) first: "data/x" is test/data/x */
    snprintf(b, sizeof buf[0], "test/%s", rel);
    if (!strncmp(rel, "data/", 5) && access(b, R_OK) == 0)
        return b;
    snprintf(b, sizeof buf[0], "%s/%s", root ? root : "../shared", rel);
    if (access(b, R_OK) != 0) {
        /* only what may not be copied (the bunny) is left outside test/data */
        print_message("SKIP: %s not found (not copied into test/data: it stays in the shared "
                      "data folder, ../shared or $UT_SHARED)\n", b);
        skip();
    }
    return b;
}

const char *th_tmpdir(void)
{
    static char dir[256];
    if (!dir[0]) {
        const char *base = getenv("UT_TEST_TMP");
        snprintf(dir, sizeof dir, "%s/ut-test-XXXXXX", base ? base : "/tmp");
        if (!mkdtemp(dir))
            fail_msg("mkdtemp failed");
    }
    return dir;
}

/* ---- files and images for the image I/O tests ---- */

bool th_need(ut_feature f, const char *test)
{
    if (ut_feature_available(f))
        return true;
    printf("SKIP: %s: %s not built in (install %s and rebuild)\n", test,
           f == UT_FEATURE_PNG ? "libpng" : f == UT_FEATURE_EXR ? "OpenEXR"
           : f == UT_FEATURE_ASSIMP ? "assimp" : "OpenCL", ut_feature_package(f));
    return false;
}

/* A fresh directory under the test tmpdir. */
const char *th_fresh_dir(const char *name)
{
    static char buf[8][512];
    static int k;
    char *d = buf[k++ & 7];
    snprintf(d, sizeof buf[0], "%s/%s", th_tmpdir(), name);
    mkdir(th_tmpdir(), 0777);
    assert_int_equal(mkdir(d, 0777), 0);
    return d;
}

const char *th_join(const char *dir, const char *file)
{
    static char buf[8][1024];
    static int k;
    char *p = buf[k++ & 7];
    snprintf(p, sizeof buf[0], "%s/%s", dir, file);
    return p;
}

int th_count_entries(const char *dir)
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

void th_write_bytes(const char *path, const void *data, size_t n)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(data, 1, n, fp), n);
    assert_int_equal(fclose(fp), 0);
}

/* The whole file (malloc'd); *n its size. */
unsigned char *th_slurp(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    unsigned char *buf;
    long len;
    if (!fp)
        fail_msg("cannot open %s", path);
    fseek(fp, 0, SEEK_END);
    len = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    buf = malloc((size_t)len + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)len, fp), (size_t)len);
    buf[len] = '\0';
    fclose(fp);
    if (n)
        *n = (size_t)len;
    return buf;
}

void th_remove_tree(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d)
        return;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            remove(th_join(dir, e->d_name));
    closedir(d);
    rmdir(dir);
}

/* A deterministic RGBA8 pattern that hits every byte value in every channel. */
ut_image *th_pattern8(ut_context *ctx, int w, int h)
{
    ut_image *img = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBA8);
    unsigned char *p = ut_image_data(img);
    size_t i;
    for (i = 0; i < (size_t)w * h * 4; i++)
        p[i] = (unsigned char)((i * 37u + (i >> 8) * 11u) & 255);
    return img;
}

/* An HDR gradient with negative values and values above 1. */
ut_image *th_gradient_hdr(ut_context *ctx, int w, int h)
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

void th_expect_status(ut_context *ctx, ut_status got, ut_status want, const char *msg)
{
    if (got != want || !strstr(ut_last_error(ctx), msg))
        print_error("got %s '%s', wanted %s containing '%s'\n", ut_status_name(got),
                    ut_last_error(ctx), ut_status_name(want), msg);
    assert_int_equal(got, want);
    assert_non_null(strstr(ut_last_error(ctx), msg));
}

ut_status th_read_bytes(ut_context *ctx, const char *dir, const char *name,
                        const void *data, size_t n, ut_image **out)
{
    const char *p = th_join(dir, name);
    th_write_bytes(p, data, n);
    return ut_image_read(ctx, p, out);
}

ut_scene *th_load_ok(ut_context *ctx, const char *name, const char *text)
{
    ut_scene *sc = NULL;
    if (th_load(ctx, name, text, &sc) != UT_OK)
        fail_msg("loading %s: %s", name, ut_last_error(ctx));
    assert_non_null(sc);
    return sc;
}

const ut_mesh *th_only_mesh(const ut_scene *sc)
{
    const ut_mesh *m = NULL;
    size_t i;
    assert_int_equal(ut__scene_normals(sc), UT_OK);      /* the mesh as a render reads it */
    for (i = 0; i < sc->n_objects; i++)
        if (sc->objects[i].kind == UT__OBJ_MESH) {
            assert_null(m);
            m = sc->objects[i].mesh;
        }
    assert_non_null(m);
    return m;
}

bool th_v3_eq(ut_vec3f a, float x, float y, float z)
{
    return a.x == x && a.y == y && a.z == z;
}

ut_context *th_counting_ctx(th_counting *c, int threads)
{
    ut_context_desc d = th_counting_desc(c, threads);
    ut_context *ctx = NULL;
    assert_true(th_counting_init(c));
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    return ctx;
}
