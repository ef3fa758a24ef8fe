/* test/unit/test_embedding.c: what a program embedding utah relies on: the runtime version
 * matches the header; the progress callback sees rising fractions ending at exactly 1 and
 * can cancel (UT_ERR_CANCELLED, at any thread count); one image side given keeps the scene's
 * aspect; a frame that draws nothing says why. */
#include "helpers.h"
#include <string.h>

static void test_version(void **state)
{
    (void)state;
    assert_string_equal(ut_version(), UT_VERSION_STRING);
    assert_int_equal(ut_version_number(),
                     UT_VERSION_MAJOR * 10000 + UT_VERSION_MINOR * 100 + UT_VERSION_PATCH);
}

typedef struct seen { double last; int calls, stop_after; bool rising; } seen;

static bool watch(void *user, double f)
{
    seen *s = user;
    s->rising &= f > s->last && f >= 0 && f <= 1;
    s->last = f;
    s->calls++;
    return s->stop_after == 0 || s->calls < s->stop_after;
}

static const char scene[] = "size 96 64\nlight point 2 3 4\n"
                            "revolve 64 smooth 0 -1 0.5 -0.5 0.8 0 0.5 0.5 0 1\n";

static void test_progress_and_cancel(void **state)
{
    static const ut_mode modes[] = { UT_MODE_GOURAUD, UT_MODE_RAY };
    int threads, m;
    (void)state;
    for (threads = 1; threads <= 3; threads += 2)
        for (m = 0; m < 2; m++) {
            ut_context_desc d;
            ut_context *ctx = NULL;
            ut_scene *sc = NULL;
            ut_render_opts o;
            ut_image *img;
            seen s = { -1, 0, 0, true };
            memset(&d, 0, sizeof d);
            d.threads = threads;
            assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
            assert_int_equal(th_load(ctx, "p.utah", scene, &sc), UT_OK);
            img = th_image(ctx, 96, 64, UT_PIXEL_FORMAT_RGBAF32);
            memset(&o, 0, sizeof o);
            o.mode = modes[m];
            o.threads = threads;
            o.progress.fn = watch;
            o.progress.user = &s;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
            assert_true(s.rising);
            assert_true(s.last == 1.0);          /* the last call is exactly 1 */
            /* cancel at the second call: the render stops with UT_ERR_CANCELLED */
            s.last = -1;
            s.calls = 0;
            s.stop_after = 2;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_CANCELLED);
            assert_int_equal(s.calls, 2);
            assert_non_null(strstr(ut_last_error(ctx), "cancelled"));
            /* and the context renders normally afterwards */
            s.stop_after = 0;
            s.last = -1;
            assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
            ut_image_free(img);
            ut_scene_free(sc);
            ut_context_destroy(ctx);
        }
}

static void test_one_side_keeps_aspect(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts in, out;
    (void)state;
    assert_int_equal(th_load(ctx, "a.utah", "size 640 480\nsphere 0 0 0 1\n", &sc), UT_OK);
    memset(&in, 0, sizeof in);
    in.width = 1280;
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.height, 960);
    memset(&in, 0, sizeof in);
    in.height = 101;                              /* 134.67 rounds to 135 */
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.width, 135);
    ut_scene_free(sc);
    assert_int_equal(th_load(ctx, "b.utah", "sphere 0 0 0 1\n", &sc), UT_OK);
    memset(&in, 0, sizeof in);
    in.width = 300;                               /* no scene size: square */
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &in, &out), UT_OK);
    assert_int_equal(out.height, 300);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static const char *warning_of(const char *text, ut_mode mode)
{
    ut_context *ctx = th_ctx();
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img;
    memset(&o, 0, sizeof o);
    o.mode = mode;
    img = th_render(ctx, text, &o, &st);
    ut_image_free(img);
    ut_context_destroy(ctx);
    return st.warning;                            /* a static string */
}

static void test_empty_frame_warning(void **state)
{
    const char *w;
    (void)state;
    /* flat in y = 0, seen from +z by the object view: edge-on */
    w = warning_of("triangle 0 0 0 1 0 0 0 0 1\n", UT_MODE_FLAT);
    assert_non_null(w);
    assert_non_null(strstr(w, "edge-on"));
    /* the camera looks away from the triangle: clipped */
    w = warning_of("camera from 0 0 5 at 0 0 10\ntriangle 0 0 0 1 0 0 0 1 0\n", UT_MODE_FLAT);
    assert_non_null(w);
    assert_non_null(strstr(w, "outside the view volume"));
    w = warning_of("camera from 0 0 5 at 0 0 10\nsphere 0 0 0 1\n", UT_MODE_RAY);
    assert_non_null(w);
    assert_non_null(strstr(w, "no eye ray"));
    /* a visible triangle: no warning */
    assert_null(warning_of("triangle 0 0 0 1 0 0 0 1 0\n", UT_MODE_FLAT));
    assert_null(warning_of("sphere 0 0 0 1\n", UT_MODE_RAY));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_progress_and_cancel),
        cmocka_unit_test(test_one_side_keeps_aspect),
        cmocka_unit_test(test_empty_frame_warning),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
