/* test/unit/test_api_null.c: the NULL-argument contract of every public function (the headers
 * under include/utah), header by header.  Each status-returning function is called with each
 * pointer argument NULL in turn and must return UT_ERR_ARG (or, for an argument its header
 * says may be NULL, UT_OK), leave its out pointer NULL and not crash; a function that returns
 * no status must do what its header says it does with NULL (a no-op, zeros, the identity). */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char scene_text[] = "camera from 0 0 5 at 0 0 0 up 0 1 0 angle 40\n"
                                 "light point 2 3 4\n"
                                 "sphere 0 0 0 1\n";

/* A mesh of one triangle. */
static ut_mesh *one_tri(ut_context *ctx)
{
    static const ut_vec3f p[3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } };
    static const uint32_t idx[3] = { 0, 1, 2 };
    ut_mesh_desc d;
    ut_mesh *m = NULL;
    memset(&d, 0, sizeof d);
    d.n_positions = 3;
    d.positions = p;
    d.n_tris = 1;
    d.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    return m;
}

static bool all_zero(const void *p, size_t n)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++)
        if (b[i])
            return false;
    return true;
}

static bool is_identity(const ut_mat4d *m)
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (m->m[i][j] != (i == j ? 1.0 : 0.0))
                return false;
    return true;
}

/* ---- core.h ----------------------------------------------------------------------------- */

static void test_core(void **state)
{
    ut_context *ctx = (ut_context *)1;
    (void)state;
    assert_int_equal(ut_context_create(NULL, NULL), UT_ERR_ARG);
    assert_int_equal(ut_context_create(NULL, &ctx), UT_OK);    /* desc may be NULL */
    assert_non_null(ctx);
    ut_context_destroy(ctx);
    ut_context_destroy(NULL);
    assert_non_null(ut_last_error(NULL));
    ut_clear_error(NULL);
    assert_int_equal(ut_context_threads(NULL), 1);
    assert_non_null(ut_status_name((ut_status)99));
    assert_non_null(ut_feature_package((ut_feature)0));
    assert_non_null(ut_version());
    assert_false(ut_feature_available((ut_feature)0));
}

/* The matrix section's rule: a NULL matrix argument reads as the identity; a bool function
 * with a NULL out returns false and writes nothing. */
static void test_matrix(void **state)
{
    ut_mat4d t = ut_m4d_translate(1, 2, 3), r, s = ut_m4d_scale(2, 2, 2);
    ut_vec3d p;
    ut_vec4d q;
    ut_mat4f f;
    (void)state;
    r = ut_m4d_mul(NULL, &t);
    assert_memory_equal(&r, &t, sizeof r);
    r = ut_m4d_mul(&t, NULL);
    assert_memory_equal(&r, &t, sizeof r);
    r = ut_m4d_mul(NULL, NULL);
    assert_true(is_identity(&r));
    r = ut_m4d_transpose(NULL);
    assert_true(is_identity(&r));
    memset(&r, 0, sizeof r);
    assert_true(ut_m4d_invert(NULL, &r));
    assert_true(is_identity(&r));
    assert_false(ut_m4d_invert(&t, NULL));
    memset(&r, 0, sizeof r);
    assert_true(ut_m4d_normal_matrix(NULL, &r));
    assert_true(is_identity(&r));
    assert_false(ut_m4d_normal_matrix(&s, NULL));
    assert_false(ut_m4d_look_at(ut_v3d(0, 0, 1), ut_v3d(0, 0, 0), ut_v3d(0, 1, 0), NULL));
    p = ut_m4d_apply_point(NULL, ut_v3d(1, 2, 3));
    assert_true(p.x == 1 && p.y == 2 && p.z == 3);
    p = ut_m4d_apply_vector(NULL, ut_v3d(4, 5, 6));
    assert_true(p.x == 4 && p.y == 5 && p.z == 6);
    q = ut_m4d_apply4(NULL, (ut_vec4d){ 1, 2, 3, 4 });
    assert_true(q.x == 1 && q.y == 2 && q.z == 3 && q.w == 4);
    f = ut_m4f_from_d(NULL);
    assert_true(f.m[0][0] == 1 && f.m[3][3] == 1 && f.m[0][3] == 0 && f.m[1][0] == 0);
}

/* ---- image.h ---------------------------------------------------------------------------- */

static void test_image(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8), *out = (ut_image *)1;
    unsigned char px[4 * 4 * 3];
    const float one[4] = { 1, 1, 1, 1 };
    float c[4] = { 9, 9, 9, 9 };
    (void)state;
    assert_int_equal(ut_image_create(NULL, 4, 3, UT_PIXEL_FORMAT_RGBA8, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_image_create(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8, NULL), UT_ERR_ARG);
    out = (ut_image *)1;
    assert_int_equal(ut_image_wrap(NULL, 4, 3, UT_PIXEL_FORMAT_RGBA8, px, 0, &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_image *)1;
    assert_int_equal(ut_image_wrap(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8, NULL, 0, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_image_wrap(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8, px, 0, NULL), UT_ERR_ARG);
    ut_image_free(NULL);
    assert_int_equal(ut_image_width(NULL), 0);
    assert_int_equal(ut_image_height(NULL), 0);
    assert_int_equal(ut_image_format(NULL), UT_PIXEL_FORMAT_DEFAULT);
    assert_int_equal(ut_image_stride(NULL), 0);
    assert_null(ut_image_data(NULL));
    assert_null(ut_image_cdata(NULL));
    ut_image_get(NULL, 0, 0, c);
    assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0);
    ut_image_get(img, 0, 0, NULL);
    ut_image_set(NULL, 0, 0, one);
    ut_image_set(img, 0, 0, NULL);
    ut_image_fill(NULL, one);
    ut_image_fill(img, NULL);
    assert_true(all_zero(ut_image_cdata(img), 4 * 4 * 3));     /* nothing was written */
    out = (ut_image *)1;
    assert_int_equal(ut_image_convert(NULL, UT_PIXEL_FORMAT_RGBAF32, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_image_convert(img, UT_PIXEL_FORMAT_RGBAF32, NULL), UT_ERR_ARG);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

static void test_image_files(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = th_image(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8), *b, *out = (ut_image *)1;
    const char *dir = th_fresh_dir("null_files");
    const char *path = th_join(dir, "a.ppm");
    ut_write_opts o;
    void *data = (void *)1;
    size_t size = 7;
    ut_diff d;
    (void)state;
    memset(&o, 0, sizeof o);
    o.format = UT_FILE_FORMAT_PPM;
    assert_int_equal(ut_file_format_from_path(NULL), UT_FILE_FORMAT_DEFAULT);
    assert_int_equal(ut_image_write(NULL, path, NULL), UT_ERR_ARG);
    assert_int_equal(ut_image_write(img, NULL, NULL), UT_ERR_ARG);
    assert_int_equal(th_count_entries(dir), 0);
    assert_int_equal(ut_image_write(img, path, NULL), UT_OK);  /* opts may be NULL */
    assert_int_equal(ut_image_encode(NULL, &o, &data, &size), UT_ERR_ARG);
    assert_null(data);
    assert_int_equal(size, 0);
    data = (void *)1;
    assert_int_equal(ut_image_encode(img, NULL, &data, &size), UT_ERR_ARG);
    assert_null(data);
    assert_int_equal(ut_image_encode(img, &o, NULL, &size), UT_ERR_ARG);
    assert_int_equal(ut_image_encode(img, &o, &data, NULL), UT_ERR_ARG);
    assert_null(data);
    ut_buffer_free(ctx, NULL);
    ut_buffer_free(NULL, NULL);
    assert_int_equal(ut_image_read(NULL, path, &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_image *)1;
    assert_int_equal(ut_image_read(ctx, NULL, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_image_read(ctx, path, NULL), UT_ERR_ARG);
    out = (ut_image *)1;
    assert_int_equal(ut_image_read_rgbx(NULL, path, 4, 3, &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_image *)1;
    assert_int_equal(ut_image_read_rgbx(ctx, NULL, 4, 3, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_image_read_rgbx(ctx, path, 4, 3, NULL), UT_ERR_ARG);
    b = th_image(ctx, 4, 3, UT_PIXEL_FORMAT_RGBA8);
    assert_int_equal(ut_image_diff(NULL, b, &d), UT_ERR_ARG);
    assert_int_equal(ut_image_diff(img, NULL, &d), UT_ERR_ARG);
    assert_int_equal(ut_image_diff(img, b, NULL), UT_ERR_ARG);
    ut_image_free(b);
    ut_image_free(img);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

/* ---- scene.h ---------------------------------------------------------------------------- */

static void test_mesh(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *m = one_tri(ctx), *out = (ut_mesh *)1;
    ut_mesh_desc d;
    (void)state;
    memset(&d, 0, sizeof d);
    assert_int_equal(ut_mesh_create(NULL, &d, &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_mesh *)1;
    assert_int_equal(ut_mesh_create(ctx, NULL, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_mesh_create(ctx, &d, NULL), UT_ERR_ARG);
    d.n_positions = 3;                 /* a count without its array */
    out = (ut_mesh *)1;
    assert_int_equal(ut_mesh_create(ctx, &d, &out), UT_ERR_ARG);
    assert_null(out);
    ut_mesh_free(NULL);
    memset(&d, 0xff, sizeof d);
    ut_mesh_get(NULL, &d);
    assert_true(all_zero(&d, sizeof d));
    ut_mesh_get(m, NULL);
    out = (ut_mesh *)1;
    assert_int_equal(ut_mesh_smooth_normals(NULL, 60, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_mesh_smooth_normals(m, 60, NULL), UT_ERR_ARG);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_scene_load(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *out = (ut_scene *)1;
    (void)state;
    assert_int_equal(ut_scene_create(NULL, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_scene_create(ctx, NULL), UT_ERR_ARG);
    ut_scene_free(NULL);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load(NULL, "a.utah", &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load(ctx, NULL, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_scene_load(ctx, "a.utah", NULL), UT_ERR_ARG);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load_frame(NULL, "a.utah", NULL, &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load_frame(ctx, NULL, NULL, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_scene_load_frame(ctx, "a.utah", NULL, NULL), UT_ERR_ARG);
    assert_null(ut_scene_file(NULL, 0));
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load_memory(NULL, "a.utah", scene_text, sizeof scene_text - 1,
                                          &out), UT_ERR_ARG);
    assert_null(out);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load_memory(ctx, NULL, scene_text, sizeof scene_text - 1, &out),
                     UT_ERR_ARG);
    assert_null(out);
    out = (ut_scene *)1;
    assert_int_equal(ut_scene_load_memory(ctx, "a.utah", NULL, 5, &out), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_scene_load_memory(ctx, "a.utah", scene_text, sizeof scene_text - 1,
                                          NULL), UT_ERR_ARG);
    /* data NULL with size 0 is an empty file */
    assert_int_equal(ut_scene_load_memory(ctx, "a.utah", NULL, 0, &out), UT_OK);
    assert_non_null(out);
    ut_scene_free(out);
    ut_context_destroy(ctx);
}

static void test_scene_build(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "a.utah", scene_text);
    ut_mesh *m = one_tri(ctx);
    ut_material mat = ut_material_default();
    ut_light l;
    ut_camera cam;
    ut_image *img = th_image(ctx, 2, 2, UT_PIXEL_FORMAT_RGBA8);
    ut_mat4d id = ut_m4d_identity();
    int idx = -5;
    (void)state;
    assert_int_equal(ut_scene_add_material(NULL, &mat, &idx), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_material(sc, NULL, &idx), UT_ERR_ARG);
    assert_int_equal(idx, -5);
    assert_int_equal(ut_scene_add_material(sc, &mat, NULL), UT_OK);   /* may be NULL */
    assert_int_equal(ut_scene_add_mesh(NULL, m, -1, &id), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_mesh(sc, NULL, -1, &id), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_mesh(sc, m, -1, NULL), UT_OK);      /* identity */
    assert_int_equal(ut_scene_add_sphere(NULL, ut_v3d(0, 0, 0), 1, -1, &id), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(0, 0, 0), 1, -1, NULL), UT_OK);
    assert_true(ut_scene_get_light(sc, 0, &l));
    assert_int_equal(ut_scene_add_light(NULL, &l), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_light(sc, NULL), UT_ERR_ARG);
    assert_int_equal(ut_scene_view(sc, UT_VIEW_CAMERA, 1, &cam), UT_OK);
    assert_int_equal(ut_scene_set_camera(NULL, &cam), UT_ERR_ARG);
    assert_int_equal(ut_scene_set_camera(sc, NULL), UT_ERR_ARG);
    ut_scene_set_background(NULL, ut_v3f_from_d(ut_v3d(1, 0, 0)));
    assert_int_equal(ut_scene_transform_objects(NULL, &id), UT_ERR_ARG);
    assert_int_equal(ut_scene_transform_objects(sc, NULL), UT_ERR_ARG);
    ut_scene_set_size(NULL, 4, 4);
    assert_int_equal(ut_scene_set_crease(NULL, 30), UT_ERR_ARG);
    idx = -5;
    assert_int_equal(ut_scene_add_texture(NULL, img, NULL, &idx), UT_ERR_ARG);
    assert_int_equal(ut_scene_add_texture(sc, NULL, NULL, &idx), UT_ERR_ARG);
    assert_int_equal(idx, -5);
    assert_int_equal(ut_scene_add_texture(sc, img, NULL, NULL), UT_OK);  /* o, index_out */
    assert_int_equal(ut_scene_set_material_texture(NULL, 0, 0), UT_ERR_ARG);
    assert_int_equal(ut_scene_material_texture(NULL, 0), -1);
    assert_int_equal(ut_scene_view(NULL, UT_VIEW_DEFAULT, 1, &cam), UT_ERR_ARG);
    assert_int_equal(ut_scene_view(sc, UT_VIEW_DEFAULT, 1, NULL), UT_ERR_ARG);
    ut_image_free(img);
    ut_mesh_free(m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_scene_query(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "a.utah", scene_text);
    ut_scene_info inf;
    ut_light l;
    ut_material mat;
    (void)state;
    memset(&inf, 0xff, sizeof inf);
    ut_scene_get_info(NULL, &inf);              /* an empty scene's info */
    assert_int_equal(inf.objects, 0);
    assert_int_equal(inf.lights, 0);
    assert_false(inf.has_camera);
    assert_true(inf.bounds_min.x > inf.bounds_max.x);
    ut_scene_get_info(sc, NULL);
    assert_null(ut_scene_warning(NULL, 0));
    assert_false(ut_scene_get_light(NULL, 0, &l));
    assert_false(ut_scene_get_light(sc, 0, NULL));
    assert_false(ut_scene_get_material(NULL, 0, &mat));
    assert_true(ut_scene_add_material(sc, &(ut_material){ { 1, 0, 0 }, 0, 1, 0, 1, 0, 1,
                                                          { 0, 0, 0 } },
                                      NULL) == UT_OK);
    assert_false(ut_scene_get_material(sc, 0, NULL));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- render.h --------------------------------------------------------------------------- */

static void test_parse(void **state)
{
    int v = 12345;
    (void)state;
#define PARSE_NULL(fn, type, word)                                                          \
    do {                                                                                    \
        type x = (type)v;                                                                   \
        assert_true(fn(word, &x));                                                          \
        assert_false(fn(NULL, &x));                                                         \
        assert_false(fn(word, NULL));                                                       \
        assert_false(fn(NULL, NULL));                                                       \
    } while (0)
    PARSE_NULL(ut_mode_parse, ut_mode, "flat");
    PARSE_NULL(ut_visibility_parse, ut_visibility, "painter");
    PARSE_NULL(ut_path_parse, ut_path, "fixed");
    PARSE_NULL(ut_view_parse, ut_view, "object");
    PARSE_NULL(ut_filter_parse, ut_filter, "box");
    PARSE_NULL(ut_aa_parse, ut_aa, "area");
    PARSE_NULL(ut_fb_format_parse, ut_fb_format, "rgb555");
    PARSE_NULL(ut_bsp_root_parse, ut_bsp_root, "first");
    PARSE_NULL(ut_hw_parse, ut_hw, "none");
    PARSE_NULL(ut_lighting_parse, ut_lighting, "phong");
    PARSE_NULL(ut_accel_parse, ut_accel, "bvh");
    PARSE_NULL(ut_engine_parse, ut_engine, "cpu");
#undef PARSE_NULL
    assert_non_null(ut_mode_name((ut_mode)99));
    assert_non_null(ut_visibility_name((ut_visibility)99));
    assert_non_null(ut_path_name((ut_path)99));
    assert_non_null(ut_view_name((ut_view)99));
}

static void test_render(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "a.utah", scene_text);
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBA8);
    ut_render_opts o, r;
    ut_render_plan p;
    ut_render_stats st;
    (void)state;
    memset(&o, 0, sizeof o);
    o.width = o.height = 8;
    assert_int_equal(ut_render_opts_resolve(NULL, sc, &o, &r), UT_OK);  /* ctx may be NULL */
    assert_int_equal(r.threads, 1);
    assert_int_equal(ut_render_opts_resolve(ctx, NULL, &o, &r), UT_OK);
    assert_int_equal(ut_render_opts_resolve(ctx, sc, NULL, &r), UT_OK);
    assert_int_equal(ut_render_opts_resolve(ctx, sc, &o, NULL), UT_ERR_ARG);
    memset(&r, 0xff, sizeof r);
    ut_scene_render_settings(NULL, &r);
    assert_true(all_zero(&r, sizeof r));
    ut_scene_render_settings(sc, NULL);
    assert_int_equal(ut_render_plan_make(NULL, sc, &o, UT_PIXEL_FORMAT_RGBA8, &p), UT_ERR_ARG);
    assert_int_equal(ut_render_plan_make(ctx, NULL, &o, UT_PIXEL_FORMAT_RGBA8, &p), UT_ERR_ARG);
    assert_int_equal(ut_render_plan_make(ctx, sc, NULL, UT_PIXEL_FORMAT_RGBA8, &p), UT_OK);
    assert_int_equal(ut_render_plan_make(ctx, sc, &o, UT_PIXEL_FORMAT_RGBA8, NULL), UT_ERR_ARG);
    assert_int_equal(ut_render(NULL, sc, &o, img, &st), UT_ERR_ARG);
    assert_int_equal(ut_render(ctx, NULL, &o, img, &st), UT_ERR_ARG);
    assert_int_equal(ut_render(ctx, sc, &o, NULL, &st), UT_ERR_ARG);
    assert_true(all_zero(ut_image_cdata(img), 8 * 8 * 4));    /* untouched so far */
    assert_int_equal(ut_render(ctx, sc, NULL, img, &st), UT_OK);        /* opts, stats */
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_cl_devices(void **state)
{
    ut_context *ctx = th_ctx();
    ut_cl_device_info info[2];
    size_t n = 77;
    ut_status st;
    (void)state;
    assert_int_equal(ut_cl_devices(NULL, info, 2, &n), UT_ERR_ARG);
    assert_int_equal(ut_cl_devices(ctx, info, 2, NULL), UT_ERR_ARG);
    assert_int_equal(ut_cl_devices(ctx, NULL, 2, &n), UT_ERR_ARG);
    /* NULL out with cap 0 only counts (UT_ERR_UNSUPPORTED without OpenCL or a platform) */
    st = ut_cl_devices(ctx, NULL, 0, &n);
    assert_true(st == UT_OK || st == UT_ERR_UNSUPPORTED);
    if (st != UT_OK)
        assert_int_equal(n, 0);
    ut_context_destroy(ctx);
}

/* ---- hw.h ------------------------------------------------------------------------------- */

static void test_hw(void **state)
{
    ut_hw_figures figs;
    ut_hw_report r;
    char buf[64];
    size_t need;
    (void)state;
    assert_int_equal(ut_hw_model_figures(NULL, NULL, &figs), UT_ERR_ARG);
    assert_int_equal(ut_hw_model_figures("tms34020", NULL, NULL), UT_ERR_ARG);
    assert_int_equal(ut_hw_model_figures("vram", NULL, &figs), UT_OK);   /* vram may be NULL */
    assert_true(ut_hw_figure_rel_diff(NULL) == 0);
    memset(buf, 'x', sizeof buf);
    assert_int_equal(ut_hw_report_text(NULL, buf, sizeof buf), 0);
    assert_int_equal(buf[0], '\0');
    assert_int_equal(ut_hw_report_json(NULL, buf, sizeof buf), 4);
    assert_string_equal(buf, "null");
    memset(&r, 0, sizeof r);
    r.machine = "tms34020";
    /* buf NULL: the length is counted and nothing is written, whatever cap says */
    need = ut_hw_report_text(&r, NULL, 0);
    assert_true(need > 0);
    assert_int_equal(ut_hw_report_text(&r, NULL, sizeof buf), need);
    need = ut_hw_report_json(&r, NULL, 0);
    assert_true(need > 0);
    assert_int_equal(ut_hw_report_json(&r, NULL, sizeof buf), need);
    assert_int_equal(ut_hw_report_json(NULL, NULL, sizeof buf), 4);
}

/* ---- geom.h ----------------------------------------------------------------------------- */

static void test_geom(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "a.utah", scene_text);
    ut_mesh *m = one_tri(ctx), *out = (ut_mesh *)1;
    ut_tess_opts o;
    ut_tess_stats s;
    const char *dir = th_fresh_dir("null_geom");
    (void)state;
    memset(&o, 0, sizeof o);
    assert_int_equal(ut_scene_tessellate(NULL, sc, &o, &out, &s), UT_ERR_ARG);
    assert_null(out);
    out = (ut_mesh *)1;
    assert_int_equal(ut_scene_tessellate(ctx, NULL, &o, &out, &s), UT_ERR_ARG);
    assert_null(out);
    assert_int_equal(ut_scene_tessellate(ctx, sc, &o, NULL, &s), UT_ERR_ARG);
    assert_int_equal(ut_scene_tessellate(ctx, sc, NULL, &out, NULL), UT_OK);  /* opts, stats */
    assert_non_null(out);
    ut_mesh_free(out);
    assert_int_equal(ut_mesh_write_obj(NULL, m, th_join(dir, "a.obj")), UT_ERR_ARG);
    assert_int_equal(ut_mesh_write_obj(ctx, NULL, th_join(dir, "a.obj")), UT_ERR_ARG);
    assert_int_equal(ut_mesh_write_obj(ctx, m, NULL), UT_ERR_ARG);
    assert_int_equal(th_count_entries(dir), 0);
    th_remove_tree(dir);
    ut_mesh_free(m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_core),
        cmocka_unit_test(test_matrix),
        cmocka_unit_test(test_image),
        cmocka_unit_test(test_image_files),
        cmocka_unit_test(test_mesh),
        cmocka_unit_test(test_scene_load),
        cmocka_unit_test(test_scene_build),
        cmocka_unit_test(test_scene_query),
        cmocka_unit_test(test_parse),
        cmocka_unit_test(test_render),
        cmocka_unit_test(test_cl_devices),
        cmocka_unit_test(test_hw),
        cmocka_unit_test(test_geom),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
