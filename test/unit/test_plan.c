/* test/unit/test_plan.c: the plan a render reports is the one it ran: ut_render_plan_make
 * for a target format decides as ut_render decides (renderer, immediate drawing, buffer
 * sizes), stats.plan equals it field by field, the renderer is chosen from mode, path and
 * engine, and a scene the chosen renderer cannot draw (textures on the fixed path) is
 * refused by the plan, before anything is drawn. */
#include "helpers.h"
#include "core/core.h"
#include <string.h>

static const char scene[] = "size 32 24\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 40\n"
                            "triangle -1 -1 0 1 -1 0 0 1 0\n";

static void plans_equal(const ut_render_plan *a, const ut_render_plan *b)
{
    assert_int_equal(a->supported, b->supported);
    assert_string_equal(a->renderer, b->renderer);
    assert_int_equal(a->zbuffer, b->zbuffer);
    assert_int_equal(a->zbuffer_bytes, b->zbuffer_bytes);
    assert_int_equal(a->immediate, b->immediate);
    assert_int_equal(a->sample_buffer_bytes, b->sample_buffer_bytes);
    assert_int_equal(a->lighting, b->lighting);
    assert_int_equal(a->lights_used, b->lights_used);
    assert_int_equal(a->secondary_rays, b->secondary_rays);
    assert_int_equal(a->shadow_rays, b->shadow_rays);
    assert_int_equal(a->opencl, b->opencl);
    assert_int_equal(a->tessellation, b->tessellation);
    assert_int_equal(a->triangles_in, b->triangles_in);
}

/* One thread into RGBA8: immediate drawing with a full-frame depth buffer; into floats, or
 * on two threads: bands, each worker's 16 rows of depths. */
static void test_plan_is_what_ran(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_render_plan p;
    ut_render_stats st;
    ut_image *img = NULL;
    int t, f;
    (void)state;
    assert_int_equal(th_load(ctx, "p.utah", scene, &sc), UT_OK);
    for (t = 1; t <= 2; t++)
        for (f = 0; f < 2; f++) {
            ut_pixel_format fmt = f ? UT_PIXEL_FORMAT_RGBAF32 : UT_PIXEL_FORMAT_RGBA8;
            bool imm = t == 1 && !f;
            memset(&o, 0, sizeof o);
            o.threads = t;
            assert_int_equal(ut_render_plan_make(ctx, sc, &o, fmt, &p), UT_OK);
            assert_true(p.supported);
            assert_string_equal(p.renderer, "raster-float");
            assert_int_equal(p.immediate, imm);
            /* 24 rows: two bands of 16, one per worker */
            assert_int_equal(p.zbuffer_bytes, imm ? 32u * 24 * sizeof(float)
                                                  : 32u * 16 * sizeof(float) * (size_t)t);
            assert_int_equal(ut_image_create(ctx, 32, 24, fmt, &img), UT_OK);
            assert_int_equal(ut_render(ctx, sc, &o, img, &st), UT_OK);
            plans_equal(&p, &st.plan);
            ut_image_free(img);
        }
    /* the test switch that turns immediate drawing off is part of the decision */
    memset(&o, 0, sizeof o);
    o.threads = 1;
    ut__test_switch(ctx, "immediate", false);
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, UT_PIXEL_FORMAT_RGBA8, &p), UT_OK);
    assert_false(p.immediate);
    ut__test_switch(ctx, "immediate", true);
    /* a bad target */
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, UT_PIXEL_FORMAT_RGB565, &p), UT_ERR_ARG);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_renderer_choice(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_render_plan p;
    (void)state;
    assert_int_equal(th_load(ctx, "p.utah", scene, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.raster.path = UT_PATH_FIXED;
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_string_equal(p.renderer, "raster-fixed");
    assert_false(p.immediate);                  /* the fixed path runs in bands */
    o.raster.path = UT_PATH_REF;
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_string_equal(p.renderer, "reference");
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_string_equal(p.renderer, "ray");
    assert_false(p.zbuffer);
    o.mode = UT_MODE_WIRE;
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_string_equal(p.renderer, "raster-float");
    assert_false(p.zbuffer);                    /* wire needs no depth */
    o.mode = UT_MODE_HIDDEN;
    o.raster.visibility = UT_VISIBILITY_BSP;    /* hidden lines test against a Z-buffer */
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_false(p.supported);
    assert_non_null(strstr(p.why_unsupported, "zbuffer"));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A textured material on the fixed path: the plan refuses it, ut_render leaves the image
 * untouched. */
static void test_textured_fixed_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *tex = NULL, *img = NULL;
    ut_material mat = ut_material_default();
    ut_render_opts o;
    ut_render_plan p;
    float c[4];
    int mi, ti;
    (void)state;
    assert_int_equal(th_load(ctx, "p.utah", scene, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 4, 4, UT_PIXEL_FORMAT_RGBA8, &tex), UT_OK);
    assert_int_equal(ut_scene_add_texture(sc, tex, NULL, &ti), UT_OK);
    assert_int_equal(ut_scene_add_material(sc, &mat, &mi), UT_OK);
    assert_int_equal(ut_scene_set_material_texture(sc, mi, ti), UT_OK);
    memset(&o, 0, sizeof o);
    o.raster.path = UT_PATH_FIXED;
    o.mode = UT_MODE_GOURAUD;
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_false(p.supported);
    assert_non_null(strstr(p.why_unsupported, "textures"));
    assert_int_equal(ut_image_create(ctx, 32, 24, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED);
    assert_non_null(strstr(ut_last_error(ctx), "textures"));
    ut_image_get(img, 5, 5, c);
    assert_true(c[0] == 0 && c[3] == 0);
    o.raster.path = UT_PATH_FLOAT;              /* the float path samples them */
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_true(p.supported);
    o.mode = UT_MODE_RAY;                       /* so does the C ray tracer, */
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_true(p.supported);
    o.engine.kind = UT_ENGINE_CL;               /* not the ray kernels: refused, not dropped */
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, 0, &p), UT_OK);
    assert_false(p.supported);
    if (ut_feature_available(UT_FEATURE_OPENCL))  /* else it says OpenCL is missing */
        assert_non_null(strstr(p.why_unsupported, "textures"));
    ut_image_free(img);
    ut_image_free(tex);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan_is_what_ran),
        cmocka_unit_test(test_renderer_choice),
        cmocka_unit_test(test_textured_fixed_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
