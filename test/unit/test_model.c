/* test/unit/test_model.c: modelling statements of .utah (revolve, extrude, quadric, bezier,
 * bspline, bspatch) against analytic values: volumes by the divergence theorem over the
 * closed meshes (which also checks that every triangle faces outwards), vertices of a quadric
 * on its surface, unit gradient normals, and parse errors naming FILE:LINE. */
#include "helpers.h"
#include "geom/geom.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846

static ut_scene *load(ut_context *ctx, const char *text)
{
    ut_scene *sc = NULL;
    assert_int_equal(th_load(ctx, "m.utah", text, &sc), UT_OK);
    return sc;
}

/* Signed volume sum p0 . (p1 x p2) / 6: positive when every face points outwards. */
static double volume(const ut_mesh *m)
{
    double v = 0;
    size_t i;
    for (i = 0; i < m->n_tris; i++) {
        ut_vec3d a = ut_v3d_from_f(m->positions[m->pos_idx[3 * i]]);
        ut_vec3d b = ut_v3d_from_f(m->positions[m->pos_idx[3 * i + 1]]);
        ut_vec3d c = ut_v3d_from_f(m->positions[m->pos_idx[3 * i + 2]]);
        v += ut_v3d_dot(a, ut_v3d_cross(b, c)) / 6;
    }
    return v;
}

static void test_revolve_tube(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load(ctx, "revolve 48 0.8 0 1 0 1 2 0.8 2 0.8 0\n");
    double want = 24 * sin(2 * PI / 48) * (1 - 0.64) * 2, got;
    (void)state;
    assert_int_equal(sc->objects[0].kind, UT__OBJ_MESH);
    got = volume(sc->objects[0].mesh);
    printf("tube volume %.9g, polygonal prism %.9g\n", got, want);
    assert_true(fabs(got - want) < 1e-5 * want);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_extrude_hole(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load(ctx, "extrude 3 0 0 6 0 6 2 2 2 2 5 0 5 hole 0.5 0.5 5.5 0.5 5.5 1.5 "
                        "0.5 1.5\n");
    double want = (6 * 2 + 2 * 3 - 5 * 1) * 3.0, got;
    (void)state;
    got = volume(sc->objects[0].mesh);
    printf("building volume %.9g (want %.9g), %lu triangles\n", got, want,
           (unsigned long)sc->objects[0].mesh->n_tris);
    assert_true(fabs(got - want) < 1e-4);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_quadric_sphere(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load(ctx, "quadric 1 1 1 0 0 0 0 0 0 -1 bounds -1.2 -1.2 -1.2 1.2 1.2 1.2 "
                        "cells 24\n");
    const ut__object *o = &sc->objects[0];
    const ut_mesh *m = o->mesh;
    double v;
    size_t i;
    (void)state;
    assert_int_equal(o->kind, UT__OBJ_QUADRIC);
    assert_true(o->quadric[9] == -1 && o->q_hi.x == 1.2);
    assert_true(m->n_tris > 1000);
    for (i = 0; i < m->n_positions; i++) {
        ut_vec3d p = ut_v3d_from_f(m->positions[i]);
        assert_true(fabs(ut_v3d_length(p) - 1) < 1e-6);     /* exact roots, float storage */
    }
    for (i = 0; i < m->n_normals; i++) {
        ut_vec3d n = ut_v3d_from_f(m->normals[i]);
        assert_true(fabs(ut_v3d_length(n) - 1) < 1e-6);
    }
    v = volume(m);
    printf("sphere by marching tetrahedra: volume %.6g (4/3 pi = %.6g)\n", v, 4 * PI / 3);
    assert_true(v > 0.97 * 4 * PI / 3 && v < 4 * PI / 3);   /* inscribed: a bit less */
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_curve_statements(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load(ctx, "bezier 0 0 0 1 1 0 2 1 0 3 0 0 control\n"
                        "bspline 3 clamped points 0 0 0 1 1 0 2 -1 0 3 1 0 4 0 0\n"
                        "bspline 2 knots 0 0 0 1 1 1 points 0 0 0 1 1 0 2 0 0\n"
                        "bspatch 0 0 0 1 0 0 2 0 0 3 0 0 0 1 0 1 1 1 2 1 1 3 1 0 0 2 0 1 2 1 2 2 1 "
                        "3 2 0 0 3 0 1 3 0 2 3 0 3 3 0\n");
    ut_scene_info inf;
    ut_vec3d *pts;
    size_t n;
    (void)state;
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.curves, 3);
    assert_int_equal(inf.patches, 1);
    assert_true(sc->objects[0].curve.control);
    assert_true(sc->objects[1].curve.knots[0] == 0 && sc->objects[1].curve.knots[8] == 2);
    /* the clamped B-spline polyline ends at the last control point */
    assert_int_equal(ut__curve_polyline(ctx, &sc->objects[1].curve, 1e-3, &pts, &n), UT_OK);
    assert_true(ut_v3d_length(ut_v3d_sub(pts[n - 1], ut_v3d(4, 0, 0))) < 1e-12);
    assert_true(ut_v3d_length(pts[0]) < 1e-12);
    ut__free(ctx, pts);
    ut_scene_free(sc);
    th_expect_fail("c.utah", "bezier 0 0 0 1 1 1 2 2 2\n", UT_ERR_PARSE, "c.utah:1:");
    th_expect_fail("c.utah", "\nbspline 3 knots 0 1 2 points 0 0 0 1 1 1 2 2 2 3 3 3\n",
                   UT_ERR_PARSE, "c.utah:2:");
    th_expect_fail("c.utah", "quadric 1 1 1 0 0 0 0 0 0 -1\n", UT_ERR_PARSE, "c.utah:1:");
    th_expect_fail("c.utah", "extrude 1 0 0 1 0\n", UT_ERR_PARSE, "c.utah:1:");
    ut_context_destroy(ctx);
}

/* Curves render as lines in wire mode, and a tessellated scene of every kind comes out of
 * ut_scene_tessellate and ut_mesh_write_obj. */
static void test_curve_render_and_obj(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load(ctx, "size 64 48\ncamera from 0 0 10 at 0 0 0 up 0 1 0 angle 45\n"
                        "bezier -3 0 0 -1 3 0 1 -3 0 3 0 0 control\n"
                        "revolve 8 0 0 1 0 1 1 0 1\n");
    ut_image *img = NULL;
    ut_render_stats rs;
    ut_mesh *m = NULL;
    ut_tess_stats ts;
    char path[600];
    (void)state;
    assert_int_equal(ut_image_create(ctx, 64, 48, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_WIRE }, img, &rs),
                     UT_OK);
    assert_true(rs.raster.lines_drawn > 3 + 10);
    assert_int_equal(ut_scene_tessellate(ctx, sc, NULL, &m, &ts), UT_OK);
    assert_int_equal(ts.triangles, 8 + 16 + 8);     /* fans at r = 0 */
    snprintf(path, sizeof path, "%s/m.obj", th_tmpdir());
    assert_int_equal(ut_mesh_write_obj(ctx, m, path), UT_OK);
    ut_mesh_free(m);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_revolve_tube),
        cmocka_unit_test(test_extrude_hole),
        cmocka_unit_test(test_quadric_sphere),
        cmocka_unit_test(test_curve_statements),
        cmocka_unit_test(test_curve_render_and_obj),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
