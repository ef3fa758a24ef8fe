/* test/unit/test_shadow_cache.c: the Whitted tracer's shadow cache (src/ray/trace.c,
 * shadow_test): with it on (the default) and off (test switch "shadow-cache"), the images
 * and ray counts are the same byte for byte, on SPD scenes whose shadows fall on other
 * objects (balls: spheres on a plane; teapot: a mesh over its ground), on one thread and two,
 * with --spd corner rays and with pixel centres; the cache ran (the primitive tests
 * counted differ) and what it counts does not depend on the thread count (each task starts
 * with an empty cache). */
#include "helpers.h"
#include "core/core.h"
#include <string.h>

static size_t prim_tests(const ut_render_stats *rs)
{
    return rs->ray.tests_triangle + rs->ray.tests_sphere + rs->ray.tests_cone +
           rs->ray.tests_quadric;
}

static void test_cache_on_off(void **state)
{
    static const char *const files[2] = { "scenes/balls-s1.nff", "scenes/teapot-s1.nff" };
    ut_context *ctx = th_ctx();
    int f, v;
    (void)state;
    for (f = 0; f < 2; f++)
        for (v = 0; v < 2; v++) {
            ut_scene *sc = NULL;
            ut_render_opts o;
            ut_render_stats rs[3];
            ut_image *img[3];
            int k;
            assert_int_equal(ut_scene_load(ctx, files[f], &sc), UT_OK);
            memset(&o, 0, sizeof o);
            o.mode = UT_MODE_RAY;
            o.width = 61;
            o.height = 47;
            o.ray.spd = v == 1;
            for (k = 0; k < 3; k++) {        /* cache on 1 thread, off, on 2 threads */
                o.threads = k == 2 ? 2 : 1;
                ut__test_switch(ctx, "shadow-cache", k != 1);
                img[k] = th_render_scene(ctx, sc, &o, &rs[k]);
            }
            for (k = 1; k < 3; k++) {
                assert_memory_equal(ut_image_cdata(img[0]), ut_image_cdata(img[k]),
                                    (size_t)o.height * ut_image_stride(img[0]));
                assert_int_equal(rs[0].ray.eye, rs[k].ray.eye);
                assert_int_equal(rs[0].ray.eye_hit, rs[k].ray.eye_hit);
                assert_int_equal(rs[0].ray.shadow, rs[k].ray.shadow);
                assert_int_equal(rs[0].ray.reflect, rs[k].ray.reflect);
                assert_int_equal(rs[0].ray.refract, rs[k].ray.refract);
            }
            assert_true(rs[0].ray.shadow > 0);
            /* the cache ran, and counts the same on one thread and two */
            assert_true(prim_tests(&rs[0]) != prim_tests(&rs[1]));
            assert_int_equal(prim_tests(&rs[0]), prim_tests(&rs[2]));
            assert_int_equal(rs[0].ray.node_tests, rs[2].ray.node_tests);
            print_message("%s%s: primitive tests %lu cached, %lu not; node tests %lu, %lu\n",
                          files[f], v ? " --spd" : "", (unsigned long)prim_tests(&rs[0]),
                          (unsigned long)prim_tests(&rs[1]),
                          (unsigned long)rs[0].ray.node_tests,
                          (unsigned long)rs[1].ray.node_tests);
            for (k = 0; k < 3; k++)
                ut_image_free(img[k]);
            ut_scene_free(sc);
        }
    ut__test_switch(ctx, "shadow-cache", true);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cache_on_off),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
