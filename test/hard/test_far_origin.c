/* test/hard/test_far_origin.c: scenes far from the world origin, and singular transforms.
 * The same scene (camera,
 * light, a cube of triangles, a sphere; in .utah and in NFF with a cone and a polygon)
 * moved by D along every axis renders as it does at the origin on every path (float,
 * fixed, reference, ray, painter, BSP, the OpenCL engine) while D is at most 2^26 times
 * the scene's size; beyond that the scene carries a warning.  The oracle is the scene's
 * own image at D = 0.  A transform that flattens (scale 0 along an axis) flattens spheres,
 * cones, quadrics and meshes alike in every mode: ray mode traces the flattened
 * tessellation the rasterizer draws. */
#include "helpers.h"
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 48

static void utah_text(double d, char *buf, size_t cap)
{
    static const double c[8][3] = { { -1, -1, -1 }, { 1, -1, -1 }, { 1, 1, -1 }, { -1, 1, -1 },
                                    { -1, -1, 1 },  { 1, -1, 1 },  { 1, 1, 1 },  { -1, 1, 1 } };
    static const int f[12][3] = { { 0, 2, 1 }, { 0, 3, 2 }, { 4, 5, 6 }, { 4, 6, 7 },
                                  { 0, 1, 5 }, { 0, 5, 4 }, { 3, 6, 2 }, { 3, 7, 6 },
                                  { 0, 4, 7 }, { 0, 7, 3 }, { 1, 2, 6 }, { 1, 6, 5 } };
    size_t n;
    int i, k;
    n = (size_t)snprintf(buf, cap, "size %d %d\nbackground 0.1 0.1 0.1\n"
                         "camera from %.17g %.17g %.17g at %.17g %.17g %.17g up 0 1 0 angle 45\n"
                         "light point %.17g %.17g %.17g\nambient 0.3\n"
                         "material m color 0.8 0.4 0.2 ks 0.5 shine 30\nuse m\n"
                         "sphere %.17g %.17g %.17g 0.6\n", W, H, d + 3.1, d + 2.2, d + 4.3, d,
                         d, d, d + 4, d + 6, d + 2, d + 1.9, d + 0.3, d - 0.4);
    for (i = 0; i < 12; i++) {
        n += (size_t)snprintf(buf + n, cap - n, "triangle");
        for (k = 0; k < 3; k++)
            n += (size_t)snprintf(buf + n, cap - n, " %.17g %.17g %.17g",
                                  d + 0.5 * c[f[i][k]][0] - 0.4, d + 0.5 * c[f[i][k]][1],
                                  d + 0.5 * c[f[i][k]][2] + 0.2);
        n += (size_t)snprintf(buf + n, cap - n, "\n");
    }
}

static void nff_text(double d, char *buf, size_t cap)
{
    snprintf(buf, cap, "v\nfrom %.17g %.17g %.17g\nat %.17g %.17g %.17g\nup 0 1 0\nangle 45\n"
             "hither 0.1\nresolution %d %d\nb 0.1 0.1 0.1\nl %.17g %.17g %.17g\n"
             "f 0.3 0.6 0.9 0.8 0.2 20 0 1\n"
             "c %.17g %.17g %.17g 0.5 %.17g %.17g %.17g 0.1\n"
             "p 4\n%.17g %.17g %.17g\n%.17g %.17g %.17g\n%.17g %.17g %.17g\n%.17g %.17g %.17g\n"
             "s %.17g %.17g %.17g 0.4\n",
             d + 2.5, d + 3, d + 4, d, d, d, W, H, d - 3, d + 5, d + 4,
             d - 0.8, d - 1, d, d - 0.8, d + 0.6, d,
             d - 2, d - 1, d - 2, d + 2, d - 1, d - 2, d + 2, d - 1, d + 2, d - 2, d - 1, d + 2,
             d + 0.7, d - 0.2, d + 0.5);
}

typedef struct path_case { const char *name; ut_mode mode; ut_path path; ut_visibility vis;
                           ut_engine engine; } path_case;

static ut_image *render_case(ut_context *ctx, const char *name, const char *text,
                             const path_case *pc)
{
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = pc->mode;
    o.raster.path = pc->path;
    o.raster.visibility = pc->vis;
    o.engine.kind = pc->engine;
    if (th_load(ctx, name, text, &sc) != UT_OK)
        fail_msg("load %s: %s", name, ut_last_error(ctx));
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    if (ut_render(ctx, sc, &o, img, NULL) != UT_OK)
        fail_msg("render %s %s: %s", name, pc->name, ut_last_error(ctx));
    ut_scene_free(sc);
    return img;
}

static void test_far_scene_renders_as_at_origin(void **state)
{
    static const path_case cases[] = {
        { "flat", UT_MODE_FLAT, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "gouraud", UT_MODE_GOURAUD, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "phong", UT_MODE_PHONG, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "fixed", UT_MODE_GOURAUD, UT_PATH_FIXED, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "ref", UT_MODE_PHONG, UT_PATH_REF, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "painter", UT_MODE_FLAT, UT_PATH_FLOAT, UT_VISIBILITY_PAINTER, UT_ENGINE_CPU },
        { "bsp", UT_MODE_FLAT, UT_PATH_FLOAT, UT_VISIBILITY_BSP, UT_ENGINE_CPU },
        { "ray", UT_MODE_RAY, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "cl phong", UT_MODE_PHONG, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CL },
        { "cl ray", UT_MODE_RAY, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CL },
    };
    static const double offsets[] = { 1e4, 1e6, 1e8 };
    static char a[8192], b[8192];
    ut_context *ctx = th_ctx();
    size_t c, i;
    int fmt;
    (void)state;
    for (fmt = 0; fmt < 2; fmt++)
        for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
            const char *name = fmt ? "far.nff" : "far.utah";
            ut_image *ref;
            if (cases[c].engine == UT_ENGINE_CL && !ut_feature_available(UT_FEATURE_OPENCL))
                continue;
            (fmt ? nff_text : utah_text)(0, a, sizeof a);
            ref = render_case(ctx, name, a, &cases[c]);
            for (i = 0; i < sizeof offsets / sizeof offsets[0]; i++) {
                ut_image *img;
                ut_diff d;
                (fmt ? nff_text : utah_text)(offsets[i], b, sizeof b);
                img = render_case(ctx, name, b, &cases[c]);
                assert_int_equal(ut_image_diff(ref, img, &d), UT_OK);
                if (d.pixels_differing > W * H / 500 || d.rmse_all > 2e-3)
                    fail_msg("%s %s at %g: %lu pixels differ from the origin's image (rmse "
                             "%g)", name, cases[c].name, offsets[i],
                             (unsigned long)d.pixels_differing, d.rmse_all);
                ut_image_free(img);
            }
            ut_image_free(ref);
        }
    ut_context_destroy(ctx);
}

/* The warning: none at 1e8 (about 2^25 times the scene's size), one at 1e10. */
static void test_far_scene_warning(void **state)
{
    static char t[8192];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    const char *w;
    (void)state;
    utah_text(1e8, t, sizeof t);
    assert_int_equal(th_load(ctx, "far.utah", t, &sc), UT_OK);
    assert_null(ut_scene_warning(sc, 0));
    ut_scene_free(sc);
    utah_text(1e10, t, sizeof t);
    assert_int_equal(th_load(ctx, "far.utah", t, &sc), UT_OK);
    w = ut_scene_warning(sc, 0);
    assert_non_null(w);
    assert_non_null(strstr(w, "from the world origin"));
    assert_null(ut_scene_warning(sc, 1));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Pixels of a that differ from the background colour bg by more than 1/255. */
static int covered(const ut_image *a, const float bg[3])
{
    int x, y, n = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float p[4];
            ut_image_get(a, x, y, p);
            n += fabsf(p[0] - bg[0]) > 1.0f / 255 || fabsf(p[1] - bg[1]) > 1.0f / 255 ||
                 fabsf(p[2] - bg[2]) > 1.0f / 255;
        }
    return n;
}

static void test_singular_transform_alike(void **state)
{
    static const path_case cases[] = {
        { "flat", UT_MODE_FLAT, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "phong", UT_MODE_PHONG, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "fixed", UT_MODE_GOURAUD, UT_PATH_FIXED, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "ref", UT_MODE_PHONG, UT_PATH_REF, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "bsp", UT_MODE_FLAT, UT_PATH_FLOAT, UT_VISIBILITY_BSP, UT_ENGINE_CPU },
        { "ray", UT_MODE_RAY, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CPU },
        { "cl ray", UT_MODE_RAY, UT_PATH_FLOAT, UT_VISIBILITY_ZBUFFER, UT_ENGINE_CL },
    };
    static const char text[] =
        "size 64 48\nbackground 0 0 0\ncamera from 1 1.5 5 at 0 0 0 up 0 1 0 angle 50\n"
        "light directional -1 -2 -1\nambient 0.3\nmaterial m color 0.9 0.6 0.3\nuse m\n"
        "scale 1 1 0\nsphere -0.8 0.5 0 0.7\ntriangle 0.2 0 -1.6 1.2 0 -1.6 0.7 2 -0.9\n"
        "quadric 1 0 1 0 0 0 -0.8 0 0 0.48 bounds 0.3 -1 -0.5 1.3 1 0.5\n";
    static const float bg[3] = { 0, 0, 0 };
    ut_context *ctx = th_ctx();
    ut_image *base = NULL;
    int n0 = 0;
    size_t c;
    (void)state;
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ut_image *img;
        ut_diff d;
        int n;
        if (cases[c].engine == UT_ENGINE_CL && !ut_feature_available(UT_FEATURE_OPENCL))
            continue;
        img = render_case(ctx, "flat.utah", text, &cases[c]);
        n = covered(img, bg);
        print_message("singular %s: %d pixels covered\n", cases[c].name, n);
        if (!base) {
            base = img;
            n0 = n;
            assert_true(n0 > 100);
            continue;
        }
        /* the same flattened shapes: coverage within the edge pixels, colours within the
         * shading models' differences (face normals everywhere, no NaN) */
        assert_true(abs(n - n0) <= n0 / 20);
        assert_int_equal(ut_image_diff(base, img, &d), UT_OK);
        assert_true(d.pixels_differing <= (size_t)(n0 / 10));
        ut_image_free(img);
    }
    ut_image_free(base);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_far_scene_renders_as_at_origin),
        cmocka_unit_test(test_far_scene_warning),
        cmocka_unit_test(test_singular_transform_alike),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
