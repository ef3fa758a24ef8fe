/* test/unit/test_scene_utah.c: the .utah scene format: statements, transform order,
 * push/pop, materials, includes (cycles, depth, the include chain in messages), render
 * settings, and its errors (FILE:LINE), numbers beyond float range and camera errors. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void bounds_of(const char *text, ut_vec3d *lo, ut_vec3d *hi)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_scene_info inf;
    if (th_load(ctx, "t.utah", text, &sc) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    ut_scene_get_info(sc, &inf);
    *lo = inf.bounds_min;
    *hi = inf.bounds_max;
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Transforms apply in reading order: scale 2 then translate 1 maps x = 1 to 3 (the other
 * order would give 4). */
static void test_transform_order(void **state)
{
    ut_vec3d lo, hi;
    (void)state;
    bounds_of("scale 2\ntranslate 1 0 0\ntriangle 1 0 0 1 1 0 1 0 1\n", &lo, &hi);
    assert_true(lo.x == 3 && hi.x == 3 && hi.y == 2 && hi.z == 2);
    bounds_of("translate 1 0 0\nscale 2\ntriangle 1 0 0 1 1 0 1 0 1\n", &lo, &hi);
    assert_true(lo.x == 4);
    /* rotate z 90 takes +x to +y; push/pop restores */
    bounds_of(
        "push\nrotate z 90\ntriangle 1 0 0 1 0 0.5 1 0 1\npop\ntriangle 5 0 0 5 0 1 5 0.5 0\n", &lo,
        &hi);
    assert_true(fabs(lo.x) < 1e-15 && hi.x == 5 && fabs(lo.y - 0) < 1e-15 && hi.y == 1);
}

static void test_statements(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_scene_info inf;
    ut_render_opts o;
    ut_material m;
    ut_light l;
    ut_camera cam;
    (void)state;
    assert_int_equal(th_load(ctx, "t.utah",
                             "# comment\n\nsize 320 200\nbackground 0.1 0.2 0.3\n"
                             "camera from 0 0 5 at 0 0 0 up 0 1 0 angle 40 hither 0.5 yon 50\n"
                             "light point 1 2 3 color 0.5 0.5 1 atten 1 0.1 0.01\n"
                             "light directional 0 -1 0\n"
                             "material red color 1 0 0 ka 0.1 kd 0.7 ks 0.2 shine 20  # trailing\n"
                             "use red\nsphere 0 0 0 1\n"
                             "render mode unlit\nrender ss 2\nrender view object\n", &sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.spheres, 1);
    assert_int_equal(inf.lights, 2);
    assert_int_equal(inf.materials, 1);
    assert_int_equal(inf.width, 320);
    assert_true(inf.has_background && fabsf(inf.background.z - 0.3f) < 1e-7f);
    assert_true(ut_scene_get_material(sc, 0, &m) && m.color.x == 1 && fabsf(m.ks - 0.2f) < 1e-7f);
    assert_true(ut_scene_get_light(sc, 0, &l) && l.c2 == 0.1 && l.kind == UT_LIGHT_KIND_POINT);
    assert_true(ut_scene_get_light(sc, 1, &l) && l.kind == UT_LIGHT_KIND_DIRECTIONAL);
    assert_int_equal(ut_scene_view(sc, UT_VIEW_CAMERA, 1.6, &cam), UT_OK);
    assert_true(cam.fov_deg == 40 && cam.hither == 0.5 && cam.yon == 50);
    ut_scene_render_settings(sc, &o);
    assert_int_equal(o.mode, UT_MODE_UNLIT);
    assert_int_equal(o.raster.supersample, 2);
    assert_int_equal(o.view, UT_VIEW_OBJECT);
    assert_int_equal(o.width, 320);
    assert_int_equal(o.height, 200);
    /* The object view frames the bounds' bounding sphere (radius sqrt 3 for the unit
     * sphere's box) so that it fills 90% of the image height: tan(seen half angle) =
     * 0.9 tan(fov / 2). */
    assert_int_equal(ut_scene_view(sc, UT_VIEW_OBJECT, 1.6, &cam), UT_OK);
    {
        double d = ut_v3d_length(ut_v3d_sub(cam.from, cam.at)), r = sqrt(3.0);
        double pi = 3.14159265358979323846;
        assert_true(fabs(tan(asin(r / d)) - 0.9 * tan(cam.fov_deg * pi / 360)) < 1e-12);
        assert_true(cam.hither < d - r && cam.yon > d + r);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_include(void **state)
{
    char dir[512], sub[600], path[700], text[2400];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_scene_info inf;
    (void)state;
    snprintf(dir, sizeof dir, "%s/inc", th_tmpdir());
    snprintf(sub, sizeof sub, "mkdir -p %s/sub", dir);
    assert_int_equal(system(sub), 0);
    snprintf(path, sizeof path, "%s/sub/part.utah", dir);
    /* the included file's own transform changes stay inside it */
    write_file(path, "translate 100 0 0\ntriangle 0 0 0 1 0 0 0 1 0\ninclude tri.tri\n");
    snprintf(path, sizeof path, "%s/sub/tri.tri", dir);
    write_file(path, "Triangle 255 0 0 0 0 255\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n");
    snprintf(path, sizeof path, "%s/main.utah", dir);
    write_file(path, "translate 0 0 -7\ninclude sub/part.utah\ntriangle 0 0 0 1 0 0 0 1 0\n");
    assert_int_equal(ut_scene_load(ctx, path, &sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.triangles, 3);
    assert_true(inf.bounds_min.x == 0 && inf.bounds_max.x == 101 && inf.bounds_min.z == -7);
    ut_scene_free(sc);
    /* a file including itself is a cycle, found at once and named once */
    snprintf(path, sizeof path, "%s/loop.utah", dir);
    write_file(path, "include loop.utah\n");
    assert_int_equal(ut_scene_load(ctx, path, &sc), UT_ERR_PARSE);
    assert_null(sc);
    snprintf(text, sizeof text, "%s:1: include cycle: %s -> %s/loop.utah", path, path, dir);
    assert_string_equal(ut_last_error(ctx), text);
    /* a missing include names the including file and line */
    snprintf(path, sizeof path, "%s/missing.utah", dir);
    write_file(path, "\n\ninclude nowhere.tri\n");
    assert_int_equal(ut_scene_load(ctx, path, &sc), UT_ERR_IO);
    snprintf(text, sizeof text, "missing.utah:3");
    assert_non_null(strstr(ut_last_error(ctx), text));
    ut_context_destroy(ctx);
}

/* Occurrences of needle in hay. */
static int count_of(const char *hay, const char *needle)
{
    int n = 0;
    for (; (hay = strstr(hay, needle)) != NULL; hay++)
        n++;
    return n;
}

/* The include stack in messages: a cycle through two files is named as a cycle, an error
 * three files down gives the chain once (innermost first), and 17 distinct nested files
 * exceed the depth with one compact chain line. */
static void test_include_chain(void **state)
{
    char dir[512], a[600], b[600], c[600], want[4096];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    const char *msg;
    int i;
    (void)state;
    snprintf(dir, sizeof dir, "%s/chain", th_tmpdir());
    snprintf(a, sizeof a, "mkdir -p %s", dir);
    assert_int_equal(system(a), 0);
    snprintf(a, sizeof a, "%s/a.utah", dir);
    snprintf(b, sizeof b, "%s/b.utah", dir);
    snprintf(c, sizeof c, "%s/c.utah", dir);
    write_file(a, "sphere 0 0 0 1\ninclude b.utah\n");
    write_file(b, "# b\n\ninclude a.utah\n");
    assert_int_equal(ut_scene_load(ctx, a, &sc), UT_ERR_PARSE);
    assert_null(sc);
    snprintf(want, sizeof want, "%s:3: include cycle: %s -> %s -> %s", b, a, b, a);
    assert_string_equal(ut_last_error(ctx), want);
    /* an error in c, included by b (line 3), included by a (line 2) */
    write_file(b, "# b\n\ninclude c.utah\n");
    write_file(c, "sphere 0 0 0 1\nsphere 0 0 0 -1\n");
    assert_int_equal(ut_scene_load(ctx, a, &sc), UT_ERR_PARSE);
    msg = ut_last_error(ctx);
    snprintf(want, sizeof want, "%s:2: expected a radius > 0, found -1 (included from %s:3 <- "
             "%s:2)", c, b, a);
    assert_string_equal(msg, want);
    /* l0 includes l1 ... l17: the 17th include is one too deep */
    for (i = 0; i < 18; i++) {
        char f[600], t[64];
        snprintf(f, sizeof f, "%s/l%d.utah", dir, i);
        snprintf(t, sizeof t, i < 17 ? "include l%d.utah\n" : "sphere 0 0 0 %d\n", i + 1);
        write_file(f, t);
    }
    snprintf(a, sizeof a, "%s/l0.utah", dir);
    assert_int_equal(ut_scene_load(ctx, a, &sc), UT_ERR_RANGE);
    msg = ut_last_error(ctx);
    snprintf(want, sizeof want, "%s/l16.utah:1: expected includes nested at most 16 deep, found "
             "17: %s/l0.utah -> ", dir, dir);
    assert_int_equal(strncmp(msg, want, strlen(want)), 0);
    assert_non_null(strstr(msg, "-> ... (11 more) -> "));
    assert_int_equal(count_of(msg, " -> "), 7);          /* six files, the ellipsis, l17 */
    assert_int_equal(count_of(msg, "included from"), 0);
    assert_int_equal(count_of(msg, "\n"), 0);
    /* 16 deep is allowed */
    snprintf(a, sizeof a, "%s/l1.utah", dir);
    assert_int_equal(ut_scene_load(ctx, a, &sc), UT_OK);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_errors(void **state)
{
    (void)state;
    th_expect_fail("e.utah", "size 10 10\nfrobnicate 1\n", UT_ERR_PARSE,
                   "e.utah:2: expected a statement");
    th_expect_fail("e.utah", "sphere 0 0 x 1\n", UT_ERR_PARSE,
                   "e.utah:1: expected the sphere centre");
    th_expect_fail("e.utah", "sphere 0 0 0 nan\n", UT_ERR_PARSE, "e.utah:1:");
    th_expect_fail("e.utah", "sphere 0 0 0 inf\n", UT_ERR_PARSE, "e.utah:1:");
    th_expect_fail("e.utah", "sphere 0 0 0 1e999\n", UT_ERR_PARSE, "e.utah:1:");
    th_expect_fail("e.utah", "sphere 0 0 0 -1\n", UT_ERR_PARSE, "expected a radius > 0");
    th_expect_fail("e.utah", "use nothing\n", UT_ERR_PARSE,
                   "e.utah:1: expected a defined material");
    th_expect_fail("e.utah", "pop\n", UT_ERR_PARSE, "e.utah:1: expected a 'push'");
    th_expect_fail("e.utah", "size 10 10 10\n", UT_ERR_PARSE, "expected end of line after 'size'");
    th_expect_fail("e.utah", "size 0 10\n", UT_ERR_RANGE,
                   "e.utah:1: expected the width in 1..65536");
    th_expect_fail("e.utah", "render mode sideways\n", UT_ERR_PARSE, "e.utah:1:");
    th_expect_fail("e.utah", "render colour red\n", UT_ERR_PARSE, "expected a render setting");
    th_expect_fail("e.utah", "camera from 0 0 0 at 0 0 0\n", UT_ERR_RANGE, "e.utah:1:");
    th_expect_fail("e.utah", "camera at 0 0 0\n", UT_ERR_PARSE, "expected 'from X Y Z'");
    th_expect_fail("e.utah", "light spot 0 0 0\n", UT_ERR_PARSE, "e.utah:1:");
    th_expect_fail("e.utah", "\n\ntriangle 0 0 0 1 1\n", UT_ERR_PARSE,
                   "e.utah:3: expected 9 numbers");
    th_expect_fail("e.utah", "\ninclude a.xyz\n", UT_ERR_PARSE, "e.utah:2: expected a scene file");
    th_expect_fail("e.utah", "triangle 0 0 0 1e39 0 0 0 1 0\n", UT_ERR_PARSE,
                   "e.utah:1: expected 9 numbers after 'triangle', found 1e+39 (beyond float");
    th_expect_fail("e.utah", "sphere 0 0 0 1\nbackground 1 4e38 0\n", UT_ERR_PARSE,
                   "e.utah:2: expected the background colour (3 numbers), found 4e+38");
    th_expect_fail("e.utah", "sphere 0 0 0 1\nlight point 0 0 0 color 1 1 -1e39\n",
                   UT_ERR_PARSE, "e.utah:2: expected the light colour");
    th_expect_fail("e.utah", "camera from 0 0 0 at 0 0 -1e39\n", UT_ERR_PARSE,
                   "e.utah:1: expected 3 numbers after 'at', found -1e+39 (beyond float range)");
    th_expect_fail("e.utah", "scale 4e38\n", UT_ERR_PARSE, "e.utah:1: expected a scale factor");
    /* camera errors, at the camera's line */
    th_expect_fail("e.utah", "\ncamera from 1 2 3 at 1 2 3\n", UT_ERR_RANGE,
                   "e.utah:2: expected a camera 'at' apart from 'from', found both 1 2 3");
    th_expect_fail("e.utah", "camera from 0 0 0 at 0 5 0 up 0 -1 0\n", UT_ERR_RANGE,
                   "e.utah:1: expected a camera 'up' not parallel to the view direction, found "
                   "up 0 -1 0");
    th_expect_fail("e.utah", "camera from 0 0 1 at 0 0 0 angle 180\n", UT_ERR_RANGE,
                   "e.utah:1: expected a camera angle in (0, 180) degrees, found 180");
    th_expect_fail("e.utah", "camera from 0 0 1 at 0 0 0 angle 0\n", UT_ERR_RANGE,
                   "e.utah:1: expected a camera angle in (0, 180) degrees, found 0");
    th_expect_fail("e.utah", "camera from 0 0 1 at 0 0 0 ortho -2\n", UT_ERR_RANGE,
                   "e.utah:1: expected an ortho view height > 0, found -2");
    /* light errors, at the light's line */
    th_expect_fail("e.utah", "\nlight directional 0 -0 0\n", UT_ERR_RANGE,
                   "e.utah:2: expected a directional light with a non-zero direction, found 0 "
                   "0 0");
    th_expect_fail("e.utah", "light point 0 0 1 atten 1 -0.5 0\n", UT_ERR_RANGE,
                   "e.utah:1: expected light attenuation coefficients >= 0, found 1 -0.5 0");
    th_expect_fail("e.xyz", "", UT_ERR_ARG, "unknown scene extension");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_transform_order),
        cmocka_unit_test(test_statements),
        cmocka_unit_test(test_include),
        cmocka_unit_test(test_include_chain),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
