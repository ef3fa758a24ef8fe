/* test/unit/test_splat_threads.c: splatting on the worker pool (src/volume/splat.c) gives
 * the same image, bit for bit, on 1, 2, 3 and 5 threads (each pixel composites the same
 * splats in the same order), for a perspective and an orthographic view, several volumes
 * and alpha; and the image is not empty. */
#include "helpers.h"
#include <string.h>

static ut_image *splat(ut_context *ctx, const ut_scene *sc, int threads, bool alpha)
{
    ut_image *img = th_image(ctx, 40, 33, UT_PIXEL_FORMAT_RGBAF32);
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.volume.method = UT_VOLUME_SPLAT;
    o.width = 40;
    o.height = 33;
    o.threads = threads;
    o.alpha = alpha;
    if (ut_render(ctx, sc, &o, img, NULL) != UT_OK)
        fail_msg("splat on %d threads: %s", threads, ut_last_error(ctx));
    return img;
}

static void same_for_threads(ut_context *ctx, const char *text, bool alpha)
{
    static const int threads[] = { 2, 3, 5 };
    ut_scene *sc = th_load_ok(ctx, "s.utah", text);
    ut_image *one = splat(ctx, sc, 1, alpha);
    double lit = 0;
    size_t i;
    int x, y;
    for (y = 0; y < 33; y++)
        for (x = 0; x < 40; x++) {
            float c[4];
            ut_image_get(one, x, y, c);
            lit += alpha ? c[3] : c[0] + c[1];
        }
    assert_true(lit > 1);
    for (i = 0; i < sizeof threads / sizeof threads[0]; i++) {
        ut_image *img = splat(ctx, sc, threads[i], alpha);
        for (y = 0; y < 33; y++)
            assert_memory_equal((const char *)ut_image_cdata(one) + (size_t)y *
                                                                    ut_image_stride(one),
                                (const char *)ut_image_cdata(img) + (size_t)y *
                                                                    ut_image_stride(img),
                                40 * 16);
        ut_image_free(img);
    }
    ut_image_free(one);
    ut_scene_free(sc);
}

static void test_threads(void **state)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    (void)state;
    memset(&d, 0, sizeof d);
    d.threads = 5;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    same_for_threads(ctx, "camera from 2 -3 1.5 at 0 0 0 up 0 0 1 angle 40\n"
                     "light directional -1 1 -1\nfield marschner-lobb 25\n"
                     "transfer 0 0 0 0 0\ntransfer 0.4 0 0 0 0\n"
                     "transfer 0.5 0.9 0.6 0.3 0.3\ntransfer 0.6 0 0 0 0\n", false);
    same_for_threads(ctx, "camera from 0 -4 0.5 at 0 0 0 up 0 0 1 ortho 2.5\n"
                     "field sphere 17 radius 0.8\ntranslate 0.5 0.5 0\nfield sphere 9\n",
                     true);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
