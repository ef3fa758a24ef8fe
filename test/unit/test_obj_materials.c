/* test/unit/test_obj_materials.c: OBJ material libraries and vertex colours.  Each .mtl field
 * is checked against the mapping docs/formats.md gives (Kd, Ka, Ks, Ns, d / Tr, Ni, illum,
 * map_Kd), usemtl splits the faces into one mesh per material, a rendered unlit pixel has the
 * material's colour, and what cannot be honoured (a missing library, an unknown material,
 * map_d) is a scene warning, not a failure. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static void write_text(const char *path, const char *text)
{
    th_write_bytes(path, text, strlen(text));
}

static const char quad_obj[] =
    "mtllib m.mtl\n"
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 -1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl red\nf 1/1 5/2 6/3 4/4\n"
    "usemtl blue\nf 5/1 2/2 3/3 6/4\n";

static const char quad_mtl[] =
    "# two materials\n"
    "newmtl red\nKa 0.2 0 0\nKd 0.8 0 0\nKs 0.5 0.5 0.5\nNs 80\nd 0.75\nNi 1.5\nillum 2\n"
    "map_Ks ignored.png\nbump -bm 0.5 ignored.png\n"
    "newmtl blue\nKd 0 0 0.6\nKs 1 1 1\nTr 0.25\nillum 1\n"
    "newmtl glow\nKd 0.3 0.6 0.9\nillum 0\n";

static int material_of(const ut_scene *sc, const char *name)
{
    size_t i;
    for (i = 0; i < sc->n_materials; i++)
        if (sc->material_names[i] && !strcmp(sc->material_names[i], name))
            return (int)i;
    fail_msg("no material %s", name);
    return -1;
}

static void test_mtl_fields(void **state)
{
    const char *dir = th_fresh_dir("mtl");
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_material m;
    int red, blue, glow;
    (void)state;
    write_text(th_join(dir, "q.obj"), quad_obj);
    write_text(th_join(dir, "m.mtl"), quad_mtl);
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "q.obj"), &sc), UT_OK);
    red = material_of(sc, "red");
    blue = material_of(sc, "blue");
    glow = material_of(sc, "glow");
    /* Kd is the colour with kd 1; ka = mean(Ka) / mean(Kd); ks = mean(Ks); Ns; d -> 1 - d */
    assert_true(ut_scene_get_material(sc, (size_t)red, &m));
    assert_true(th_v3_eq(m.color, 0.8f, 0, 0));
    assert_true(m.kd == 1);
    assert_true(fabsf(m.ka - 0.25f) < 1e-6f);
    assert_true(fabsf(m.ks - 0.5f) < 1e-6f);
    assert_true(m.shine == 80);
    assert_true(fabsf(m.transmit - 0.25f) < 1e-6f);
    assert_true(fabsf(m.ior - 1.5f) < 1e-6f);
    /* illum 1: no specular term; Ka absent: the MTL default 0.2 */
    assert_true(ut_scene_get_material(sc, (size_t)blue, &m));
    assert_true(m.ks == 0);
    assert_true(fabsf(m.ka - 0.2f / 0.2f) < 1e-6f);
    assert_true(fabsf(m.transmit - 0.25f) < 1e-6f);
    /* illum 0: the constant colour */
    assert_true(ut_scene_get_material(sc, (size_t)glow, &m));
    assert_true(m.ka == 1 && m.kd == 0 && m.ks == 0);
    /* one mesh per material used, each with only its own vertices */
    assert_int_equal(sc->n_objects, 2);
    assert_int_equal(sc->objects[0].material, red);
    assert_int_equal(sc->objects[1].material, blue);
    assert_int_equal(sc->objects[0].mesh->n_positions, 4);
    assert_int_equal(sc->objects[0].mesh->n_tris, 2);
    assert_int_equal(sc->objects[1].mesh->n_uvs, 4);
    assert_null(ut_scene_warning(sc, 0));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* An unlit render: left half the red material's colour, right half blue's. */
static void test_mtl_render(void **state)
{
    const char *dir = th_fresh_dir("mtl_render");
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *img = th_image(ctx, 64, 64, UT_PIXEL_FORMAT_RGBAF32);
    float px[4];
    (void)state;
    write_text(th_join(dir, "q.obj"), quad_obj);
    write_text(th_join(dir, "m.mtl"), quad_mtl);
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "q.obj"), &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.width = o.height = 64;
    o.mode = UT_MODE_UNLIT;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    ut_image_get(img, 16, 32, px);
    assert_true(fabsf(px[0] - 0.8f) < 1e-6f && px[1] == 0 && px[2] == 0);
    ut_image_get(img, 48, 32, px);
    assert_true(px[0] == 0 && px[1] == 0 && fabsf(px[2] - 0.6f) < 1e-6f);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A textured material: map_Kd read relative to the library (PPM, so no feature needed). */
static void test_mtl_texture(void **state)
{
    const char *dir = th_fresh_dir("mtl_tex");
    static const unsigned char ppm[] = "P6\n2 1\n255\n\xff\x00\x00\x00\xff\x00";
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *img = th_image(ctx, 64, 64, UT_PIXEL_FORMAT_RGBAF32);
    float left[4], right[4];
    int t;
    (void)state;
    write_text(th_join(dir, "q.obj"), "mtllib sub/t.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
               "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl tex\nf 1/1 2/2 3/3 4/4\n");
    assert_int_equal(mkdir(th_join(dir, "sub"), 0755), 0);
    write_text(th_join(dir, "sub/t.mtl"),
               "newmtl tex\nKd 1 1 1\nmap_Kd -clamp on -o 0 0 tex.ppm\n");
    th_write_bytes(th_join(dir, "sub/tex.ppm"), ppm, sizeof ppm - 1);
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "q.obj"), &sc), UT_OK);
    t = ut_scene_material_texture(sc, 0);
    assert_true(t >= 0);
    assert_non_null(ut_scene_warning(sc, 0));       /* -o is not applied */
    assert_non_null(strstr(ut_scene_warning(sc, 0), "-o"));
    memset(&o, 0, sizeof o);
    o.width = o.height = 64;
    o.mode = UT_MODE_UNLIT;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    ut_image_get(img, 20, 32, left);            /* clamped: pure texels off the middle */
    ut_image_get(img, 44, 32, right);
    assert_true(left[0] > 0.9f && left[1] < 0.1f);
    assert_true(right[1] > 0.9f && right[0] < 0.1f);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_mtl_warnings_and_errors(void **state)
{
    const char *dir = th_fresh_dir("mtl_warn");
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    const char *w0, *w1;
    ut_status st;
    (void)state;
    write_text(th_join(dir, "a.obj"), "mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
               "usemtl not a name\nf 1 2 3\n");
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "a.obj"), &sc), UT_OK);
    w0 = ut_scene_warning(sc, 0);
    w1 = ut_scene_warning(sc, 1);
    assert_non_null(w0);
    assert_non_null(w1);
    assert_non_null(strstr(w0, "a.obj:1: material library not read"));
    assert_non_null(strstr(w1, "a.obj:5: usemtl 'not a name'"));
    assert_null(ut_scene_warning(sc, 2));
    assert_int_equal(sc->objects[0].material, -1);
    ut_scene_free(sc);
    sc = NULL;
    /* a malformed library is an error naming its line and the mtllib */
    write_text(th_join(dir, "b.obj"), "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write_text(th_join(dir, "bad.mtl"), "newmtl x\nKd 1 0 zero\n");
    st = ut_scene_load(ctx, th_join(dir, "b.obj"), &sc);
    assert_int_equal(st, UT_ERR_PARSE);
    assert_null(sc);
    assert_non_null(strstr(ut_last_error(ctx), "bad.mtl:2:"));
    assert_non_null(strstr(ut_last_error(ctx), "b.obj:1"));
    write_text(th_join(dir, "bad.mtl"), "Kd 1 0 0\n");
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "b.obj"), &sc), UT_ERR_PARSE);
    assert_non_null(strstr(ut_last_error(ctx), "bad.mtl:1: expected 'newmtl'"));
    write_text(th_join(dir, "bad.mtl"), "newmtl x\nd 1.5\n");
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "b.obj"), &sc), UT_ERR_RANGE);
    write_text(th_join(dir, "bad.mtl"), "newmtl x\nmap_d mask.png\n");
    assert_int_equal(ut_scene_load(ctx, th_join(dir, "b.obj"), &sc), UT_OK);
    assert_non_null(strstr(ut_scene_warning(sc, 0), "map_d"));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Vertex colours: each face takes the mean of its corners' colours (0..1 or 0..255). */
static void test_vertex_colours(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    sc = th_load_ok(ctx, "c.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\n"
                    "v 1 1 0 255 255 255\nf 1 2 3\nf 2 4 3\n");
    m = th_only_mesh(sc);
    assert_non_null(m->front);
    assert_true(fabsf(m->front[0].x - 1.0f / 3) < 1e-6f && fabsf(m->front[0].z - 1.0f / 3) < 1e-6f);
    assert_true(fabsf(m->front[1].x - 1.0f / 3) < 1e-6f && fabsf(m->front[1].y - 2.0f / 3) < 1e-6f);
    ut_scene_free(sc);
    /* a face with a corner of no colour has none: the mesh keeps the material's */
    sc = th_load_ok(ctx, "d.obj", "v 0 0 0\nv 1 0 0 1 0 0\nv 0 1 0 0 1 0\nv 1 1 0\n"
                    "f 1 2 3\nf 2 4 3\n");
    assert_null(th_only_mesh(sc)->front);
    ut_scene_free(sc);
    th_expect_fail("c.obj", "v 0 0 0 1 0 300\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", UT_ERR_RANGE,
                   "c.obj:1:");
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mtl_fields),
        cmocka_unit_test(test_mtl_render),
        cmocka_unit_test(test_mtl_texture),
        cmocka_unit_test(test_mtl_warnings_and_errors),
        cmocka_unit_test(test_vertex_colours),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
