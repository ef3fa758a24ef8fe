/* test/unit/test_render_region.c: ut_render_opts.region.  A region's image holds exactly the
 * whole frame's pixels there (bit for bit, RGBAF32), for every renderer and the filters that
 * reach across pixels, for regions at the frame's edges, inside it and one pixel small; the
 * CPU ray tracer traces only the region's eye rays (its count is w * h * ss^2); bad regions
 * are refused. */
#include "helpers.h"
#include "cl_helpers.h"
#include <string.h>

#define W 48
#define H 36

static const char scene[] =
    "background 0.1 0.2 0.3\n"
    "camera from 0.5 1.5 6 at 0 0.3 0 angle 40\n"
    "light point 3 4 5\n"
    "material red color 0.9 0.2 0.1 ks 0.5 shine 20\n"
    "sphere -0.6 0.2 0 0.8\n"
    "material blue color 0.1 0.3 0.9 transmit 0.4 ior 1.3\n"
    "sphere 0.8 0.4 -0.5 0.6\n"
    "triangle -3 -1 -3  3 -1 -3  0 -1 3\n";

static const ut_region regions[] = {
    { 0, 0, W, H }, { 0, 0, 17, 11 }, { 17, 0, W, 11 }, { 5, 9, 29, 30 }, { 47, 35, 48, 36 },
    { 20, 20, 21, 21 }, { 0, 12, W, 13 }, { 3, 5, 22, 18 }, { 0, 0, 1, 1 }, { 47, 0, 48, 36 },
};

/* Region r of full equals part, pixel for pixel, bit for bit. */
static void same_pixels(const ut_image *full, const ut_image *part, const ut_region *r)
{
    size_t px = ut_image_pixel_size(ut_image_format(full));
    size_t row = (size_t)(r->x1 - r->x0) * px;
    int y;
    for (y = r->y0; y < r->y1; y++)
        assert_memory_equal((const char *)ut_image_cdata(full) + (size_t)y *
                            ut_image_stride(full) + (size_t)r->x0 * px,
                            (const char *)ut_image_cdata(part) + (size_t)(y - r->y0) *
                            ut_image_stride(part), row);
}

/* The four parts of a split at an odd column and row: a raster frame that draws only its
 * region shades each sample of the whole frame in exactly one of them. */
static const ut_region quarters[] = {
    { 0, 0, 19, 13 }, { 19, 0, W, 13 }, { 0, 13, 19, H }, { 19, 13, W, H },
};

static bool raster_mode(ut_mode m)
{
    return m != UT_MODE_RAY && m != UT_MODE_VOLUME && m != UT_MODE_RADIOSITY;
}

/* The frame's edges and corners, a 1 x 1 pixel, odd offsets: with the quarters, the raster
 * cases' regions (a shorter list than every renderer's, for the suite's time). */
static const ut_region few[] = {
    { 0, 0, 1, 1 }, { 47, 0, 48, 36 }, { 3, 5, 22, 18 }, { 20, 35, 48, 36 },
};

static void check_list(ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_pixel_format fmt,
                       const ut_region *list, size_t n_list)
{
    ut_image *full = th_image(ctx, W, H, fmt);
    ut_render_stats fs;
    size_t i, shaded = 0;
    bool scissor = raster_mode(o.mode) && !o.fb.hw && o.engine.kind != UT_ENGINE_CL &&
                   o.raster.aa != UT_AA_AREA && o.raster.visibility != UT_VISIBILITY_SCANLINE &&
                   o.raster.visibility != UT_VISIBILITY_WARNOCK &&
                   o.raster.filter != UT_FILTER_BLUR3 && o.raster.filter != UT_FILTER_BLUR5;
    o.width = W;
    o.height = H;
    assert_int_equal(ut_render(ctx, sc, &o, full, &fs), UT_OK);
    for (i = 0; i < n_list + 4; i++) {
        const ut_region *r = i < 4 ? &quarters[i] : &list[i - 4];
        ut_image *part = th_image(ctx, r->x1 - r->x0, r->y1 - r->y0, fmt);
        ut_render_stats rs;
        o.region = *r;
        assert_int_equal(ut_render(ctx, sc, &o, part, &rs), UT_OK);
        same_pixels(full, part, r);
        if (i < 4)
            shaded += rs.raster.pixels_shaded;
        if (o.mode == UT_MODE_RAY && !o.ray.spd && o.raster.filter <= UT_FILTER_BOX) {
            int ss = o.raster.supersample ? o.raster.supersample : 1;
            assert_int_equal(rs.ray.eye, (size_t)(r->x1 - r->x0) * (size_t)(r->y1 - r->y0) *
                                         (size_t)(ss * ss));
        }
        ut_image_free(part);
    }
    if (scissor)
        assert_int_equal(shaded, fs.raster.pixels_shaded);
    ut_image_free(full);
}

static void check_fmt(ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_pixel_format fmt)
{
    check_list(ctx, sc, o, fmt, few, sizeof few / sizeof few[0]);
}

static void check_opts(ut_context *ctx, ut_scene *sc, ut_render_opts o)
{
    check_list(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32, regions, sizeof regions / sizeof regions[0]);
}

static void test_region_every_renderer(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "r.utah", scene);
    ut_render_opts o;
    (void)state;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    check_opts(ctx, sc, o);
    o.raster.supersample = 3;
    o.raster.filter = UT_FILTER_TENT5;
    check_opts(ctx, sc, o);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_PHONG;
    o.raster.path = UT_PATH_FIXED;
    check_opts(ctx, sc, o);
    o.raster.path = UT_PATH_REF;
    check_opts(ctx, sc, o);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    check_opts(ctx, sc, o);
    o.raster.supersample = 2;
    check_opts(ctx, sc, o);
    o.raster.filter = UT_FILTER_TENT3;
    check_opts(ctx, sc, o);
    o.raster.filter = UT_FILTER_TENT5;
    o.alpha = true;
    check_opts(ctx, sc, o);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.ray.spd = true;
    o.raster.filter = UT_FILTER_TENT3;
    check_opts(ctx, sc, o);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.fb.format = UT_FB_FORMAT_RGB565;
    o.fb.dither = true;
    check_opts(ctx, sc, o);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The raster frame's scissor in each of its paths: the float rows (floats, and bytes
 * through the resolve), immediate drawing (one thread, RGBA8), the fixed path, the
 * supersample tents, the whole-pixel blurs (which read the region grown by their reach),
 * lines and depth-only triangles, drawing order, and the 16-bit framebuffers' dither at
 * frame positions. */
static void test_region_raster(void **state)
{
    static const ut_mode modes[] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    static const ut_filter filters[] = { UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_BLUR3,
                                         UT_FILTER_BLUR5 };
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "r.utah", scene);
    ut_render_opts o;
    size_t m, k;
    (void)state;
    for (m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        memset(&o, 0, sizeof o);
        o.mode = modes[m];
        o.threads = 1;                                  /* immediate drawing */
        check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
        o.threads = 0;
        check_fmt(ctx, sc, o, m == 1 ? UT_PIXEL_FORMAT_RGBAF32 : UT_PIXEL_FORMAT_RGBA8);
        o.raster.path = UT_PATH_FIXED;
        check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    }
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    for (k = 1; k < sizeof filters / sizeof filters[0]; k++) {
        o.raster.filter = filters[k];
        o.raster.supersample = k == 1 ? 3 : 1;
        o.raster.path = UT_PATH_FLOAT;
        check_fmt(ctx, sc, o, k == 2 ? UT_PIXEL_FORMAT_RGBAF32 : UT_PIXEL_FORMAT_RGBA8);
        o.raster.path = UT_PATH_FIXED;
        check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    }
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_HIDDEN;                            /* depth-only triangles and lines */
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.mode = UT_MODE_WIRE;
    o.raster.supersample = 3;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    o.raster.visibility = UT_VISIBILITY_PAINTER;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.raster.visibility = UT_VISIBILITY_DEFAULT;
    o.fb.format = UT_FB_FORMAT_RGB555;
    o.fb.dither = true;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.raster.path = UT_PATH_FIXED;
    o.fb.format = UT_FB_FORMAT_RGB565;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The reference path draws only the region with its Z-buffer (the quarters' shaded samples
 * add up to the whole frame's), with supersample tents and the whole-pixel blurs, into
 * floats and bytes; scan-line, Warnock and --aa area draw the whole frame and cut it. */
static void test_region_ref(void **state)
{
    static const ut_filter filters[] = { UT_FILTER_BOX, UT_FILTER_TENT3, UT_FILTER_BLUR3,
                                         UT_FILTER_BLUR5 };
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "r.utah", scene);
    ut_render_opts o;
    size_t k;
    (void)state;
    memset(&o, 0, sizeof o);
    o.raster.path = UT_PATH_REF;
    for (k = 0; k < sizeof filters / sizeof filters[0]; k++) {
        o.mode = k & 1 ? UT_MODE_PHONG : UT_MODE_GOURAUD;
        o.raster.filter = filters[k];
        o.raster.supersample = k == 1 ? 3 : 1;
        check_fmt(ctx, sc, o, k & 2 ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32);
    }
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_FLAT;
    o.raster.path = UT_PATH_REF;
    o.raster.visibility = UT_VISIBILITY_WARNOCK;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.raster.visibility = UT_VISIBILITY_DEFAULT;
    o.raster.aa = UT_AA_AREA;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The OpenCL ray tracer traces only the region's items (its eye ray count is the region's),
 * with the pixel tents' reach and --spd corners; skipped without an OpenCL platform. */
static void test_region_cl_ray(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    th_cl_need(ctx, "p.utah", scene, UT_MODE_RAY, "--mode ray");
    sc = th_load_ok(ctx, "r.utah", scene);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.engine.kind = UT_ENGINE_CL;
    check_opts(ctx, sc, o);
    o.raster.supersample = 2;
    o.raster.filter = UT_FILTER_TENT5;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.engine.kind = UT_ENGINE_CL;
    o.ray.spd = true;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The Z-buffer kernels draw only the bands the region's rows meet, those rows alone, at
 * the frame's width: the shaded samples of three strips (cut at odd rows) add up to the
 * whole frame's. */
static void strips_add_up(ut_context *ctx, ut_scene *sc, ut_render_opts o)
{
    static const ut_region strips[] = { { 0, 0, W, 7 }, { 0, 7, W, 29 }, { 0, 29, W, H } };
    ut_image *full = th_image(ctx, W, H, UT_PIXEL_FORMAT_RGBA8);
    ut_render_stats fs, rs;
    size_t i, shaded = 0;
    o.width = W;
    o.height = H;
    assert_int_equal(ut_render(ctx, sc, &o, full, &fs), UT_OK);
    for (i = 0; i < sizeof strips / sizeof strips[0]; i++) {
        ut_image *part = th_image(ctx, W, strips[i].y1 - strips[i].y0, UT_PIXEL_FORMAT_RGBA8);
        o.region = strips[i];
        assert_int_equal(ut_render(ctx, sc, &o, part, &rs), UT_OK);
        same_pixels(full, part, &strips[i]);
        shaded += rs.raster.pixels_shaded;
        ut_image_free(part);
    }
    assert_true(fs.raster.pixels_shaded > 0);
    assert_int_equal(shaded, fs.raster.pixels_shaded);
    ut_image_free(full);
}

/* test_region_cl_raster's cases on the context's OpenCL device as it is set. */
static void cl_raster_cases(ut_context *ctx, ut_scene *sc)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.engine.kind = UT_ENGINE_CL;
    o.mode = UT_MODE_GOURAUD;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    strips_add_up(ctx, sc, o);
    o.mode = UT_MODE_PHONG;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    o.raster.supersample = 3;
    o.raster.filter = UT_FILTER_TENT3;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.raster.supersample = 1;
    o.raster.filter = UT_FILTER_BLUR5;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    memset(&o, 0, sizeof o);
    o.engine.kind = UT_ENGINE_CL;
    o.mode = UT_MODE_GOURAUD;
    o.raster.path = UT_PATH_FIXED;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBA8);
    o.mode = UT_MODE_FLAT;
    o.raster.supersample = 2;
    check_fmt(ctx, sc, o, UT_PIXEL_FORMAT_RGBAF32);
    strips_add_up(ctx, sc, o);
}

/* The OpenCL Z-buffer kernels under a region: the float path into bytes (shaded straight
 * into the image, Gouraud and Phong lanes) and floats, supersample tents, the blurs' reach,
 * the fixed path; both the one-item-per-compute-unit kernels and (the test hook's split on
 * a CPU device) the work-group kernels; skipped without an OpenCL platform. */
static void test_region_cl_raster(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut__cl *cl;
    int split;
    (void)state;
    th_cl_need(ctx, "p.utah", scene, UT_MODE_GOURAUD, "--mode gouraud");
    sc = th_load_ok(ctx, "r.utah", scene);
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    for (split = 0; split < 2; split++) {
        ut__cl_test_gpu_split(cl, split != 0);
        cl_raster_cases(ctx, sc);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_region_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "r.utah", scene);
    ut_image *img = th_image(ctx, 10, 10, UT_PIXEL_FORMAT_RGBAF32);
    ut_render_opts o;
    static const ut_region bad[] = { { 0, 0, 0, 10 }, { 5, 0, 4, 10 }, { -1, 0, 9, 10 },
                                     { 40, 0, 50, 10 }, { 0, 30, 10, 40 } };
    size_t i;
    (void)state;
    memset(&o, 0, sizeof o);
    o.width = W;
    o.height = H;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        o.region = bad[i];
        th_expect_status(ctx, ut_render(ctx, sc, &o, img, NULL), UT_ERR_RANGE, "region");
    }
    o.region = (ut_region){ 0, 0, 10, 9 };           /* the image is not the region's size */
    th_expect_status(ctx, ut_render(ctx, sc, &o, img, NULL), UT_ERR_ARG, "its region");
    o.width = 0;                                      /* the frame's size is not given */
    o.region = (ut_region){ 0, 0, 10, 10 };
    th_expect_status(ctx, ut_render(ctx, sc, &o, img, NULL), UT_ERR_ARG, "width and height");
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_region_every_renderer),
        cmocka_unit_test(test_region_raster),
        cmocka_unit_test(test_region_ref),
        cmocka_unit_test(test_region_cl_ray),
        cmocka_unit_test(test_region_cl_raster),
        cmocka_unit_test(test_region_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
