/* test/unit/test_cl_raster.c: the Z-buffer kernels (--engine cl, kernels/zbuf.cl) against the
 * C paths: the fixed path bit-identical (every byte, and the same counters) over scenes,
 * modes, supersampling, filters, subpixel and Z bits, painter order and hard geometry; the
 * float path within 1/255 on >= 99.9 % of pixels (measured and printed); the kernel's
 * 128 / 64 division against the compiler's __int128; the build log naming file:line; the
 * binary cache (miss, hit, disabled, corrupt entry); lazy creation; refusals.  Without an
 * OpenCL platform every test prints SKIP with the reason. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include "cl_helpers.h"
#include "cl/cl.h"
#include "core/core.h"
#include "core/image_impl.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Skip (with the reason) when no OpenCL device can be used. */
static bool no_cl(void)
{
    ut_context *ctx = th_ctx();
    ut_cl_device_info d;
    size_t n = 0;
    ut_status st = ut_cl_devices(ctx, &d, 1, &n);
    if (st != UT_OK || n == 0) {
        print_message("SKIP: no OpenCL device: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return true;
    }
    ut_context_destroy(ctx);
    return false;
}
#define NEED_CL() do { if (no_cl()) { skip(); return; } } while (0)

static ut_scene *load_file(ut_context *ctx, const char *path)
{
    ut_scene *sc = NULL;
    ut_status st = ut_scene_load(ctx, path, &sc);
    if (st != UT_OK)
        fail_msg("%s: %s", path, ut_last_error(ctx));
    return sc;
}

static ut_scene *load_text(ut_context *ctx, const char *name, const char *text)
{
    ut_scene *sc = NULL;
    if (th_load(ctx, name, text, &sc) != UT_OK)
        fail_msg("%s: %s", name, ut_last_error(ctx));
    return sc;
}

/* Render sc with o on engine e into a new image of fmt. */
static ut_image *render(ut_context *ctx, const ut_scene *sc, ut_render_opts o, ut_engine e,
                        ut_pixel_format fmt, ut_render_stats *rs)
{
    ut_render_opts r;
    ut_image *img;
    ut_status st;
    o.engine.kind = e;
    if ((st = ut_render_opts_resolve(ctx, sc, &o, &r)) != UT_OK)
        fail_msg("resolve: %s", ut_last_error(ctx));
    img = th_image(ctx, r.width, r.height, fmt);
    if ((st = ut_render(ctx, sc, &r, img, rs)) != UT_OK)
        fail_msg("render (%s): %s", e == UT_ENGINE_CL ? "cl" : "cpu", ut_last_error(ctx));
    return img;
}

/* A soup of interpenetrating, sliver and huge triangles with per-face colours (.tri). */
static char *soup_text(unsigned seed, int n)
{
    size_t cap = (size_t)n * 400 + 64, len = 0;
    char *s = malloc(cap);
    int i, k;
    assert_non_null(s);
    for (i = 0; i < n; i++) {
        seed = seed * 1103515245u + 12345u;
        len += (size_t)snprintf(s + len, cap - len, "Triangle %u %u %u 128 128 128\n",
                                (seed >> 8) % 256, (seed >> 12) % 256, (seed >> 16) % 256);
        for (k = 0; k < 3; k++) {
            double v[3];
            int c;
            for (c = 0; c < 3; c++) {
                seed = seed * 1103515245u + 12345u;
                v[c] = ((seed >> 8) % 20000) / 10000.0 - 1.0;
            }
            if (i % 17 == 3 && k == 2)            /* a sliver: nearly collinear */
                for (c = 0; c < 3; c++)
                    v[c] = 0.5 * v[c] + 1e-5 * c;
            if (i % 23 == 5 && k == 1)            /* huge: clipped by the view volume */
                v[0] = 1e6, v[2] = -1e6;
            /* normals: some zero-length (the renderer falls back to the face normal) */
            len += (size_t)snprintf(s + len, cap - len, "%.6f %.6f %.6f  %.3f %.3f %.3f\n",
                                    v[0], v[1], v[2], i % 11 == 2 ? 0.0 : v[1], 0.0,
                                    i % 11 == 2 ? 0.0 : 1.0);
        }
    }
    return s;
}

typedef struct variant {
    const char *name;
    ut_mode mode;
    int ss, sub, zbits;
    ut_filter filter;
    ut_visibility vis;
    bool persp;
} variant;

static const variant variants[] = {
    { "unlit", UT_MODE_UNLIT, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "flat", UT_MODE_FLAT, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "gouraud", UT_MODE_GOURAUD, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "phong", UT_MODE_PHONG, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "gouraud ss3 tent3", UT_MODE_GOURAUD, 3, 0, 0, UT_FILTER_TENT3, UT_VISIBILITY_ZBUFFER,
      false },
    { "phong ss2 tent5", UT_MODE_PHONG, 2, 0, 0, UT_FILTER_TENT5, UT_VISIBILITY_ZBUFFER, false },
    { "flat ss5 tent5", UT_MODE_FLAT, 5, 0, 0, UT_FILTER_TENT5, UT_VISIBILITY_ZBUFFER, false },
    { "gouraud ss2 blur3", UT_MODE_GOURAUD, 2, 0, 0, UT_FILTER_BLUR3, UT_VISIBILITY_ZBUFFER,
      false },
    { "flat sub4 z16", UT_MODE_FLAT, 1, 4, 16, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "gouraud z32", UT_MODE_GOURAUD, 1, 6, 32, UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, false },
    { "flat painter", UT_MODE_FLAT, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_PAINTER, false },
    { "gouraud bsp", UT_MODE_GOURAUD, 1, 0, 0, UT_FILTER_BOX, UT_VISIBILITY_BSP, false },
};
#define N_VARIANTS (sizeof variants / sizeof variants[0])

static ut_scene **test_scenes(ut_context *ctx, size_t *n, char **soup)
{
    ut_scene **s = calloc(4, sizeof *s);
    assert_non_null(s);
    s[0] = load_file(ctx, "scenes/demo.utah");
    s[1] = load_file(ctx, "scenes/cube.utah");
    s[2] = load_file(ctx, "scenes/quadric.utah");
    *soup = soup_text(7u, 300);
    s[3] = load_text(ctx, "soup.tri", *soup);
    *n = 4;
    return s;
}

static const char *scene_names[] = { "demo (teapot)", "cube", "quadric", "soup" };

static void free_scenes(ut_scene **sc, size_t n, char *soup)
{
    size_t i;
    for (i = 0; i < n; i++)
        ut_scene_free(sc[i]);
    free(sc);
    free(soup);
}

/* A context whose OpenCL state uses the GPU work split when rows_split is set. */
static ut_context *cl_ctx(bool rows_split)
{
    ut_context *ctx = th_ctx();
    if (rows_split) {
        ut__cl *cl;
        assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
        ut__cl_test_gpu_split(cl, true);
    }
    return ctx;
}

/* The kernel the last OpenCL render of ctx ran: the one-item-per-compute-unit variant
 * (bands from a counter) on a CPU device unless the hook asks for the GPU split. */
static void expect_kernel(ut_context *ctx, bool fixed)
{
    ut__cl *cl;
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    assert_string_equal(ut__cl_test_last_kernel(cl),
                        ut__cl_is_cpu(cl) ? (fixed ? "ut_zbuf_fixed1" : "ut_zbuf_float1")
                                          : (fixed ? "ut_zbuf_fixed" : "ut_zbuf_float"));
}

/* A progress hook: with one, the OpenCL engine draws the bands in chunks of ceil(bands / 8)
 * (5 enqueues for these frames' 10 bands, each with its counters and band counter),
 * without it in one. */
static bool no_progress(void *user, double fraction)
{
    (void)user;
    (void)fraction;
    return true;
}

/* The 200 x 150 render of variant va on path p. */
static ut_render_opts variant_opts(const variant *va, ut_path p)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.raster.path = p;
    o.mode = va->mode;
    o.raster.supersample = va->ss;
    o.raster.filter = va->filter;
    o.fixed.subpixel_bits = p == UT_PATH_FIXED ? va->sub : 0;
    o.fixed.zbits = p == UT_PATH_FIXED ? va->zbits : 0;
    o.raster.visibility = va->vis;
    o.raster.perspective_color = va->persp;
    o.width = 200;
    o.height = 150;
    return o;
}

static void fixed_bit_identical(bool rows_split)
{
    ut_context *ctx;
    ut_scene **sc;
    char *soup;
    size_t n, i, v, total = 0;
    NEED_CL();
    ctx = cl_ctx(rows_split);
    sc = test_scenes(ctx, &n, &soup);
    for (i = 0; i < n; i++)
        for (v = 0; v < N_VARIANTS; v++) {
            const variant *va = &variants[v];
            ut_render_opts o;
            ut_render_stats a, b;
            ut_image *ic, *ig;
            size_t bytes;
            o = variant_opts(va, UT_PATH_FIXED);
            if (v & 1)
                o.progress.fn = no_progress;
            ic = render(ctx, sc[i], o, UT_ENGINE_CPU, UT_PIXEL_FORMAT_RGBA8, &a);
            ig = render(ctx, sc[i], o, UT_ENGINE_CL, UT_PIXEL_FORMAT_RGBA8, &b);
            expect_kernel(ctx, true);
            bytes = (size_t)ic->height * ic->stride;
            if (memcmp(ic->data, ig->data, bytes) != 0)
                fail_msg("fixed path, %s, %s: the OpenCL image differs from the C one",
                         scene_names[i], va->name);
            /* the same work, counted the same way */
            assert_int_equal(a.raster.pixels_shaded, b.raster.pixels_shaded);
            assert_int_equal(a.raster.depth_tests, b.raster.depth_tests);
            assert_int_equal(a.raster.depth_passes, b.raster.depth_passes);
            assert_int_equal(a.raster.fixed_muls, b.raster.fixed_muls);
            assert_int_equal(a.raster.fixed_adds, b.raster.fixed_adds);
            assert_int_equal(a.raster.fixed_lookups, b.raster.fixed_lookups);
            assert_int_equal(a.raster.triangles_drawn, b.raster.triangles_drawn);
            assert_string_equal(a.engine, "cpu");
            assert_true(strcmp(b.engine, "cpu") != 0);
            total += a.raster.pixels_shaded;
            ut_image_free(ic);
            ut_image_free(ig);
        }
    print_message("fixed path (%s): %lu scene x variant renders, %lu shaded samples, all "
                  "bit-identical\n", rows_split ? "a work-item per sample row" :
                  "bands from a counter", (unsigned long)(n * N_VARIANTS),
                  (unsigned long)total);
    free_scenes(sc, n, soup);
    ut_context_destroy(ctx);
}

static void test_fixed_bit_identical(void **state)
{
    (void)state;
    fixed_bit_identical(false);
}

/* The GPU work split (16 x ss items per band, a barrier before the resolve), run on PoCL. */
static void test_fixed_bit_identical_rows(void **state)
{
    (void)state;
    fixed_bit_identical(true);
}

/* The float path: |C - CL| <= 1/255 on >= 99.9 % of pixels, into RGBAF32 and RGBA8 images
 * (RGBA8 at one sample per pixel: both engines shade straight into the bytes); on the row
 * split as well (the second pass) with RGBA8 targets. */
static void float_within(bool rows_split)
{
    ut_context *ctx;
    ut_scene **sc;
    char *soup;
    size_t n, i, v, worst_i = 0, worst_v = 0;
    int eight;
    double worst_frac = 1, worst_max = 0;
    NEED_CL();
    ctx = cl_ctx(rows_split);
    sc = test_scenes(ctx, &n, &soup);
    for (eight = rows_split; eight <= 1; eight++) {
        for (i = 0; i < n; i++)
            for (v = 0; v < N_VARIANTS + 1; v++) {
                variant va = v < N_VARIANTS
                                 ? variants[v]
                                 : (variant){ "gouraud perspective", UT_MODE_GOURAUD, 2, 0, 0,
                                              UT_FILTER_BOX, UT_VISIBILITY_ZBUFFER, true };
                ut_render_opts o;
                ut_render_stats a, b;
                ut_image *ic, *ig;
                size_t px, np, ok = 0;
                double mx = 0, frac;
                o = variant_opts(&va, UT_PATH_FLOAT);
                if (v & 1)
                    o.progress.fn = no_progress;
                if (i == 0 && v == 3)
                    o.lighting = UT_LIGHTING_PHONG_REFLECT;
                if (i == 2 && v == 3)
                    o.lighting = UT_LIGHTING_HW2;
                ic = render(ctx, sc[i], o, UT_ENGINE_CPU, eight ? UT_PIXEL_FORMAT_RGBA8
                                                                : UT_PIXEL_FORMAT_RGBAF32, &a);
                ig = render(ctx, sc[i], o, UT_ENGINE_CL, eight ? UT_PIXEL_FORMAT_RGBA8
                                                               : UT_PIXEL_FORMAT_RGBAF32, &b);
                expect_kernel(ctx, false);
                np = (size_t)ic->width * (size_t)ic->height;
                for (px = 0; px < np; px++) {
                    double d = 0;
                    int c;
                    for (c = 0; c < 4; c++) {
                        double pc, qc;
                        if (eight) {
                            pc = ic->data[4 * px + (size_t)c] / 255.0;
                            qc = ig->data[4 * px + (size_t)c] / 255.0;
                        } else {
                            pc = ((const float *)(void *)ic->data)[4 * px + (size_t)c];
                            qc = ((const float *)(void *)ig->data)[4 * px + (size_t)c];
                        }
                        if (fabs(pc - qc) > d)
                            d = fabs(pc - qc);
                    }
                    if (!(d == d))
                        d = 1;
                    ok += d <= 1.0 / 255;
                    if (d > mx)
                        mx = d;
                }
                frac = (double)ok / (double)np;
                if (frac < worst_frac || (frac == worst_frac && mx > worst_max)) {
                    worst_frac = frac;
                    worst_max = mx;
                    worst_i = i;
                    worst_v = v;
                }
                if (frac < 0.999)
                    fail_msg("float path, %s, %s: %.4f%% of pixels within 1/255 (max diff %.3g)",
                             scene_names[i], va.name, 100 * frac, mx);
                /* the same edge and depth arithmetic: the same samples tested and passed */
                assert_int_equal(a.raster.depth_tests, b.raster.depth_tests);
                assert_int_equal(a.raster.depth_passes, b.raster.depth_passes);
                assert_int_equal(a.raster.pixels_shaded, b.raster.pixels_shaded);
                ut_image_free(ic);
                ut_image_free(ig);
            }
    }
    print_message("float path (%s): worst case %s / %s: %.4f%% of pixels within 1/255, "
                  "max difference %.3g\n", rows_split ? "row split, RGBA8"
                                                       : "band, floats and RGBA8",
                  scene_names[worst_i],
                  worst_v < N_VARIANTS ? variants[worst_v].name : "gouraud perspective",
                  100 * worst_frac, worst_max);
    free_scenes(sc, n, soup);
    ut_context_destroy(ctx);
}

static void test_float_within_1_255(void **state)
{
    (void)state;
    float_within(false);
}

static void test_float_within_1_255_rows(void **state)
{
    (void)state;
    float_within(true);
}

/* Sizes that do not fill bands: 1 x 1, 7 x 3 at ss 2, 33 x 17, and 1024 x 40 at ss 4 (the
 * last band 8 rows of 16): the fixed path stays identical. */
static void test_fixed_sizes(void **state)
{
    static const int sizes[][3] = { { 1, 1, 1 }, { 7, 3, 2 }, { 33, 17, 1 }, { 1024, 40, 4 } };
    ut_context *ctx;
    ut_scene *sc;
    size_t i;
    (void)state;
    NEED_CL();
    ctx = th_ctx();
    sc = load_file(ctx, "scenes/demo.utah");
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        ut_render_opts o;
        ut_image *ic, *ig;
        memset(&o, 0, sizeof o);
        o.raster.path = UT_PATH_FIXED;
        o.mode = UT_MODE_GOURAUD;
        o.width = sizes[i][0];
        o.height = sizes[i][1];
        o.raster.supersample = sizes[i][2];
        ic = render(ctx, sc, o, UT_ENGINE_CPU, UT_PIXEL_FORMAT_RGBA8, NULL);
        ig = render(ctx, sc, o, UT_ENGINE_CL, UT_PIXEL_FORMAT_RGBA8, NULL);
        assert_memory_equal(ic->data, ig->data, (size_t)ic->height * ic->stride);
        ut_image_free(ic);
        ut_image_free(ig);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

#ifdef UT_HAVE_CL
/* The kernel's round(n / d) against __int128 on edge cases and random values. */
static void test_div128_kernel(void **state)
{
#if defined(__SIZEOF_INT128__)
    enum { N = 4096 };
    __extension__ typedef __int128 i128t;
    ut_context *ctx;
    ut__cl *cl;
    cl_program prog;
    uint64_t *num = calloc(2 * N, sizeof *num), seed = 88172645463325252ull;
    int64_t *den = calloc(N, sizeof *den), *got = calloc(N, sizeof *got);
    size_t i, global = N, bad = 0;
    (void)state;
    NEED_CL();
    assert_true(num && den && got);
    ctx = th_ctx();
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    assert_int_equal(ut__cl_program(ctx, cl, UT__CL_PROG_ZBUF, &prog, NULL), UT_OK);
    for (i = 0; i < N; i++) {
        i128t v;
        int sh;
        seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17;
        sh = (int)(seed % 100);
        v = (i128t)(int64_t)seed;
        seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17;
        v = v * (int64_t)(seed >> (seed % 40));        /* products as plane_at makes them */
        if (sh < 40 && v < ((i128t)1 << 80) && v > -((i128t)1 << 80))
            v = v * ((i128t)1 << (sh % 40));
        if (i < 8)                                    /* ties, zeros, saturation */
            v = (i128t)(i % 2 ? -1 : 1) * (i < 4 ? (int64_t)(i + 1) * 5 : 0);
        num[2 * i] = (uint64_t)(int64_t)(v < 0 ? -((-v - 1) / ((i128t)1 << 64)) - 1
                                               : v / ((i128t)1 << 64));
        num[2 * i + 1] = (uint64_t)v;
        seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17;
        den[i] = i < 8 ? 10 : (int64_t)(seed >> (1 + seed % 62)) + 1;
    }
    th_cl_run3(ctx, cl, prog, "ut_zbuf_div_test", global, num, 16 * N, den, 8 * N, got, 8 * N);
    for (i = 0; i < N; i++) {
        const i128t lim = (i128t)1 << 62;
        i128t v = (i128t)(int64_t)num[2 * i] * ((i128t)1 << 64) +
                                   (i128t)num[2 * i + 1], q;
        v += den[i] / 2;
        q = v / den[i];
        if (v % den[i] != 0 && v < 0)
            q -= 1;
        q = q >= lim ? lim : q <= -lim ? -lim : q;
        if ((int64_t)q != got[i] && bad++ < 5)
            print_message("div %lu: want %lld got %lld\n", (unsigned long)i, (long long)q,
                          (long long)got[i]);
    }
    assert_int_equal(bad, 0);
    free(num);
    free(den);
    free(got);
    ut_context_destroy(ctx);
#else
    (void)state;
    print_message("SKIP: the compiler has no __int128 to check the kernel against\n");
    skip();
#endif
}

static void test_build_log(void **state)
{
    ut_context *ctx;
    ut__cl *cl;
    cl_program p = NULL;
    (void)state;
    NEED_CL();
    ctx = th_ctx();
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    assert_int_equal(ut__cl_build_source(ctx, cl, "bad.cl",
                                         "#line 1 \"kernels/bad.cl\"\n"
                                         "__kernel void f(__global int *x)\n{\n"
                                         "    x[0] = undeclared_y;\n}\n", &p),
                     UT_ERR_UNSUPPORTED);
    assert_null(p);
    print_message("%s\n", ut_last_error(ctx));
    assert_non_null(strstr(ut_last_error(ctx), "kernels/bad.cl:3:"));
    assert_non_null(strstr(ut_last_error(ctx), "building bad.cl"));
    ut_context_destroy(ctx);
}
#endif

/* One flat render on a fresh context whose binary cache is cache_dir (NULL: none): the
 * cache state it reports. */
static int cache_state(const char *scene, const char *cache_dir, double *build_ms)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    ut_scene *sc;
    ut_render_opts o;
    ut_render_stats rs;
    ut_image *img;
    int c;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    d.cl_cache_dir = cache_dir;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    sc = load_file(ctx, scene);
    memset(&o, 0, sizeof o);
    o.raster.path = UT_PATH_FIXED;
    o.width = 32;
    o.height = 24;
    img = render(ctx, sc, o, UT_ENGINE_CL, UT_PIXEL_FORMAT_RGBA8, &rs);
    c = rs.cl.cache;
    *build_ms = rs.cl.build_ms;
    /* built once per context: a second render neither builds nor looks in the cache */
    ut_image_free(img);
    img = render(ctx, sc, o, UT_ENGINE_CL, UT_PIXEL_FORMAT_RGBA8, &rs);
    assert_int_equal(rs.cl.cache, 0);
    assert_true(rs.cl.build_ms == 0);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return c;
}

static void test_binary_cache(void **state)
{
    char dir[512], path[600], cmd[700];
    double miss_ms, hit_ms, off_ms;
    FILE *f;
    (void)state;
    NEED_CL();
    snprintf(dir, sizeof dir, "%s/clcache", th_tmpdir());
    snprintf(path, sizeof path, "%s/utah", dir);        /* made by the first build */
    assert_int_equal(cache_state("scenes/cube.utah", path, &miss_ms), 2);  /* built, stored */
    assert_int_equal(cache_state("scenes/cube.utah", path, &hit_ms), 1);   /* loaded */
    print_message("first build %.1f ms, from the cache %.1f ms\n", miss_ms, hit_ms);
    /* a corrupt entry is rebuilt and replaced */
    snprintf(cmd, sizeof cmd, "for f in %s/utah/zbuf-*.bin; do printf garbage > \"$f\"; done",
             dir);
    assert_int_equal(system(cmd), 0);
    assert_int_equal(cache_state("scenes/cube.utah", path, &miss_ms), 2);
    assert_int_equal(cache_state("scenes/cube.utah", path, &hit_ms), 1);
    assert_int_equal(cache_state("scenes/cube.utah", NULL, &off_ms), 0);  /* no cache */
    f = fopen(path, "r");
    assert_non_null(f);
    fclose(f);
}

/* "Model only what the scene needs": no OpenCL state unless a render asks for it. */
static void test_lazy_and_refusals(void **state)
{
    ut_context *ctx;
    ut_scene *sc;
    ut_render_opts o, r;
    ut_render_plan plan;
    ut_image *img;
    (void)state;
    ctx = th_ctx();
    sc = load_file(ctx, "scenes/cube.utah");
    memset(&o, 0, sizeof o);
    o.width = 16;
    o.height = 16;
    img = render(ctx, sc, o, UT_ENGINE_CPU, UT_PIXEL_FORMAT_RGBA8, NULL);
    assert_false(ut__cl_created(ctx));
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, &r), UT_OK);
    assert_int_equal(ut_render_plan_make(ctx, sc, &r, UT_PIXEL_FORMAT_RGBA8, &plan), UT_OK);
    assert_false(plan.opencl);
    o.engine.kind = UT_ENGINE_CL;
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, &r), UT_OK);
    assert_int_equal(ut_render_plan_make(ctx, sc, &r, UT_PIXEL_FORMAT_RGBA8, &plan), UT_OK);
    assert_true(plan.opencl);
    assert_false(ut__cl_created(ctx));                  /* planning creates nothing */
#ifdef UT_HAVE_CL
    {
        /* refused with a reason: lines, the CPU oracle, hardware models, other accelerators */
        static const struct { ut_mode m; ut_path p; ut_hw hw; const char *want; } bad[] = {
            { UT_MODE_WIRE, UT_PATH_FLOAT, UT_HW_NONE, "wire and hidden" },
            { UT_MODE_HIDDEN, UT_PATH_FLOAT, UT_HW_NONE, "wire and hidden" },
            { UT_MODE_FLAT, UT_PATH_REF, UT_HW_NONE, "oracle" },
            { UT_MODE_FLAT, UT_PATH_FLOAT, UT_HW_TMS34020, "--hw" },
        };
        size_t i;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            o.mode = bad[i].m;
            o.raster.path = bad[i].p;
            o.fb.hw = bad[i].hw;
            assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, &r), UT_OK);
            assert_int_equal(ut_render(ctx, sc, &r, img, NULL), UT_ERR_UNSUPPORTED);
            assert_non_null(strstr(ut_last_error(ctx), bad[i].want));
        }
        assert_false(ut__cl_created(ctx));
        o.mode = UT_MODE_RAY;
        o.raster.path = UT_PATH_DEFAULT;
        o.fb.hw = UT_HW_NONE;
        o.ray.accel = UT_ACCEL_GRID;
        assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, &r), UT_OK);
        assert_int_equal(ut_render(ctx, sc, &r, img, NULL), UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "--accel bvh"));
        o.ray.accel = UT_ACCEL_DEFAULT;
        if (!no_cl()) {                     /* textures: refused once the device is up */
            ut_scene *tex = load_file(ctx, "scenes/spot.utah");
            o.mode = UT_MODE_PHONG;
            assert_int_equal(ut_render_opts_resolve(ctx, tex, &o, &r), UT_OK);
            ut_image_free(img);
            img = th_image(ctx, r.width, r.height, UT_PIXEL_FORMAT_RGBA8);
            assert_int_equal(ut_render(ctx, tex, &r, img, NULL), UT_ERR_UNSUPPORTED);
            assert_non_null(strstr(ut_last_error(ctx), "textures"));
            ut_scene_free(tex);
            /* a device number that does not exist, as an option and as the context's */
            o.mode = UT_MODE_FLAT;
            o.engine.cl_device = 64;
            assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, &r), UT_OK);
            assert_int_equal(ut_render(ctx, sc, &r, img, NULL), UT_ERR_RANGE);
            assert_non_null(strstr(ut_last_error(ctx), "--cl-device 63"));
            o.engine.cl_device = 0;
            {
                ut_context *c2 = NULL;
                ut_context_desc d;
                memset(&d, 0, sizeof d);
                d.cl_device = 65;
                assert_int_equal(ut_context_create(&d, &c2), UT_OK);
                assert_int_equal(ut_render_opts_resolve(c2, sc, &o, &r), UT_OK);
                assert_int_equal(ut_render(c2, sc, &r, img, NULL), UT_ERR_RANGE);
                assert_non_null(strstr(ut_last_error(c2), "OpenCL device 64"));
                ut_context_destroy(c2);
            }
        }
    }
#else
    /* built without OpenCL: UT_ERR_UNSUPPORTED naming the packages */
    assert_int_equal(ut_render(ctx, sc, &r, img, NULL), UT_ERR_UNSUPPORTED);
    assert_non_null(strstr(ut_last_error(ctx), "pocl-opencl-icd"));
#endif
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lazy_and_refusals),
        cmocka_unit_test(test_fixed_bit_identical),
        cmocka_unit_test(test_fixed_bit_identical_rows),
        cmocka_unit_test(test_float_within_1_255),
        cmocka_unit_test(test_float_within_1_255_rows),
        cmocka_unit_test(test_fixed_sizes),
#ifdef UT_HAVE_CL
        cmocka_unit_test(test_div128_kernel),
        cmocka_unit_test(test_build_log),
#endif
        cmocka_unit_test(test_binary_cache),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
