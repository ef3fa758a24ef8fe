/* test/unit/test_scene_emit.c: the radiosity fields of a .utah material.  `emit R G B` is
 * stored as given (radiant exitance), `reflectance R G B` sets colour = RGB and kd = 1 (so
 * rho = kd * colour = RGB exactly), later fields apply after it, every other material keeps
 * emit 0; the bounds (emit >= 0, reflectance in [0, 1)) are errors at FILE:LINE. */
#include "helpers.h"
#include <string.h>

static void test_emit_reflectance_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "e.utah",
                              "material lamp reflectance 0.25 0.5 0 emit 3 0 12.5\n"
                              "material wall reflectance 0.75 0.125 0.5 ka 0.2\n"
                              "material dim reflectance 0.5 0.5 0.5 kd 0.5\n"
                              "material plain color 0.2 0.3 0.4\n"
                              "sphere 0 0 0 1\n");
    ut_material m;
    (void)state;
    assert_true(ut_scene_get_material(sc, 0, &m));
    assert_true(th_v3_eq(m.emit, 3, 0, 12.5f) && th_v3_eq(m.color, 0.25f, 0.5f, 0));
    assert_true(m.kd == 1.0f);
    assert_true(ut_scene_get_material(sc, 1, &m));
    assert_true(th_v3_eq(m.emit, 0, 0, 0) && th_v3_eq(m.color, 0.75f, 0.125f, 0.5f));
    assert_true(m.kd == 1.0f && m.ka == 0.2f);
    assert_true(ut_scene_get_material(sc, 2, &m));
    assert_true(m.kd == 0.5f);                          /* the later kd wins: rho = 0.25 */
    assert_true(ut_scene_get_material(sc, 3, &m));
    assert_true(th_v3_eq(m.emit, 0, 0, 0) && m.kd == ut_material_default().kd);
    assert_true(th_v3_eq(ut_material_default().emit, 0, 0, 0));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_emit_reflectance_errors(void **state)
{
    (void)state;
    th_expect_fail("e.utah", "sphere 0 0 0 1\nmaterial m emit 0 0 -1\n", UT_ERR_PARSE,
                   "e.utah:2: expected emit (3 numbers) >= 0, found 0 0 -1");
    th_expect_fail("e.utah", "material m reflectance 0 0 1\n", UT_ERR_PARSE,
                   "e.utah:1: expected a reflectance in [0, 1), found 0 0 1");
    th_expect_fail("e.utah", "material m reflectance 0.5 -0.25 0\n", UT_ERR_PARSE,
                   "e.utah:1: expected a reflectance in [0, 1), found 0.5 -0.25 0");
    th_expect_fail("e.utah", "\n\nmaterial m emit 1 2\n", UT_ERR_PARSE, "e.utah:3:");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_emit_reflectance_values),
        cmocka_unit_test(test_emit_reflectance_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
