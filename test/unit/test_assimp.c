/* test/unit/test_assimp.c: formats read through assimp (FEATURES=assimp) on Debian's
 * assimp-testmodels: a glTF 2.0 box (text and binary: 12 triangles, unit-cube bounds, its
 * texture from beside the file or embedded in it), a Collada duck and a 3DS and
 * FBX cube, and bad input failing with the file's name.
 * Without the feature, a .gltf fails with UT_ERR_UNSUPPORTED naming the package; with it,
 * the library is not mapped until a file needs it, and a library that cannot be loaded fails
 * the same way, naming the file, the library and the package. */
#include "helpers.h"
#include "io/io.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define MODELS "/usr/share/assimp/models/"

static bool have_models(void)
{
    if (access(MODELS "glTF2/BoxTextured-glTF/BoxTextured.gltf", R_OK) == 0)
        return true;
    printf("SKIP: test_assimp: %s not found: apt-get install assimp-testmodels\n", MODELS);
    return false;
}

static void test_without_assimp(void **state)
{
    ut_context *ctx;
    ut_scene *sc = NULL;
    (void)state;
    if (ut_feature_available(UT_FEATURE_ASSIMP)) {
        printf("  (assimp is built in: the refusal is tested by a build without it)\n");
        return;
    }
    ctx = th_ctx();
    assert_int_equal(ut_scene_load_memory(ctx, "box.gltf", "{}", 2, &sc), UT_ERR_UNSUPPORTED);
    assert_non_null(strstr(ut_last_error(ctx), "libassimp-dev"));
    assert_null(sc);
    ut_context_destroy(ctx);
}

#ifdef UT_HAVE_ASSIMP
/* Whether /proc/self/maps names a file containing lib (false where there is no /proc). */
static bool mapped(const char *lib)
{
    char line[1024];
    bool found = false;
    FILE *f = fopen("/proc/self/maps", "r");
    if (!f)
        return false;
    while (!found && fgets(line, sizeof line, f))
        found = strstr(line, lib) != NULL;
    fclose(f);
    return found;
}
#endif

static void test_loaded_on_demand(void **state)
{
    (void)state;
    if (!th_need(UT_FEATURE_ASSIMP, "test_loaded_on_demand"))
        return;
#ifdef UT_HAVE_ASSIMP
    {
        static const char obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        ut_context *ctx = th_ctx();
        ut_scene *sc = NULL;
        assert_int_equal(ut_scene_load_memory(ctx, "a.obj", obj, strlen(obj), &sc), UT_OK);
        ut_scene_free(sc);
        assert_false(mapped("libassimp"));            /* the program is not linked with it */
        assert_int_equal(ut__assimp_load(ctx, "x.gltf", "libutah-absent.so.9"),
                         UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "x.gltf:1: expected assimp at run time"));
        assert_non_null(strstr(ut_last_error(ctx), "libutah-absent.so.9"));
        assert_non_null(strstr(ut_last_error(ctx), "libassimp-dev"));
        assert_int_equal(ut__assimp_load(ctx, "x.gltf", UT_ASSIMP_SONAME), UT_OK);
        if (access("/proc/self/maps", R_OK) == 0)
            assert_true(mapped("libassimp"));
        /* loaded once per context: the name is not looked at again */
        assert_int_equal(ut__assimp_load(ctx, "x.gltf", "libutah-absent.so.9"), UT_OK);
        ut_context_destroy(ctx);
    }
#endif
}

static ut_scene *load(ut_context *ctx, const char *rel, ut_scene_info *inf)
{
    char path[512];
    ut_scene *sc = NULL;
    snprintf(path, sizeof path, MODELS "%s", rel);
    if (ut_scene_load(ctx, path, &sc) != UT_OK)
        fail_msg("%s: %s", rel, ut_last_error(ctx));
    ut_scene_get_info(sc, inf);
    return sc;
}

static void test_gltf(void **state)
{
    static const char *const files[] = { "glTF2/BoxTextured-glTF/BoxTextured.gltf",
                                         "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb" };
    ut_context *ctx;
    size_t i;
    (void)state;
    if (!th_need(UT_FEATURE_ASSIMP, "test_gltf") || !have_models())
        return;
    ctx = th_ctx();
    for (i = 0; i < 2; i++) {
        ut_scene_info inf;
        ut_scene *sc = load(ctx, files[i], &inf);
        assert_int_equal(inf.triangles, 12);
        /* the box spans -0.5 .. 0.5 on every axis (the node transforms applied) */
        assert_true(fabs(inf.bounds_min.x + 0.5) < 1e-6 && fabs(inf.bounds_max.y - 0.5) < 1e-6);
        assert_true(fabs(inf.bounds_max.z - 0.5) < 1e-6);
        /* the texture (a PNG beside the .gltf, embedded in the .glb) is attached to the box's
         * material when this build reads PNG, else a warning says why not */
        if (!ut_feature_available(UT_FEATURE_PNG)) {
            assert_int_equal(inf.textures, 0);
            assert_non_null(ut_scene_warning(sc, 0));
        } else {
            assert_int_equal(inf.textures, 1);
            assert_true(sc->objects[0].material >= 0);
            assert_int_equal(ut_scene_material_texture(sc, (size_t)sc->objects[0].material), 0);
            assert_non_null(sc->objects[0].mesh->uv_idx);
        }
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

static void test_other_formats(void **state)
{
    ut_context *ctx;
    ut_scene_info inf;
    ut_scene *sc;
    (void)state;
    if (!th_need(UT_FEATURE_ASSIMP, "test_other_formats") || !have_models())
        return;
    ctx = th_ctx();
    sc = load(ctx, "Collada/duck.dae", &inf);
    assert_int_equal(inf.triangles, 4212);
    assert_non_null(ut_scene_warning(sc, 0));         /* its .tga texture is not read */
    assert_non_null(strstr(ut_scene_warning(sc, 0), "duckCM.tga"));
    ut_scene_free(sc);
    sc = load(ctx, "3DS/cube_with_diffuse_texture.3DS", &inf);
    assert_int_equal(inf.triangles, 12);
    ut_scene_free(sc);
    sc = load(ctx, "FBX/box.fbx", &inf);
    assert_int_equal(inf.triangles, 12);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_bad_input(void **state)
{
    ut_context *ctx;
    ut_scene *sc = NULL;
    ut_status st;
    (void)state;
    if (!th_need(UT_FEATURE_ASSIMP, "test_bad_input"))
        return;
    ctx = th_ctx();
    st = ut_scene_load_memory(ctx, "bad.gltf", "{ \"asset\": 7 }", 14, &sc);
    assert_int_equal(st, UT_ERR_PARSE);
    assert_null(sc);
    assert_non_null(strstr(ut_last_error(ctx), "bad.gltf:1: expected a file assimp can read"));
    st = ut_scene_load(ctx, "/nonexistent/x.dae", &sc);
    assert_int_equal(st, UT_ERR_IO);
    assert_null(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_without_assimp),
        cmocka_unit_test(test_loaded_on_demand),
        cmocka_unit_test(test_gltf),
        cmocka_unit_test(test_other_formats),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
