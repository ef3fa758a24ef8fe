/* test/unit/test_earclip.c: the polygon ear-clipper of the readers and the mesh builder,
 * whose oracle is exact: k - 2 triangles, total area equal to the shoelace area, and every
 * sample point of the polygon covered exactly once; concave and degenerate polygons, the
 * gears scene's faces, an OBJ concave face and faces with mixed colours. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define POLY_CAP 20010
typedef struct poly2 { int k; double x[POLY_CAP], y[POLY_CAP]; } poly2;

static double shoelace(const poly2 *p)
{
    double a = 0;
    int i;
    for (i = 0; i < p->k; i++) {
        int j = (i + 1) % p->k;
        a += p->x[i] * p->y[j] - p->x[j] * p->y[i];
    }
    return 0.5 * a;
}

/* Even-odd point in polygon (bridge edges walked twice cancel). */
static bool inside_poly(const poly2 *p, double x, double y)
{
    bool in = false;
    int i, j;
    for (i = 0, j = p->k - 1; i < p->k; j = i++)
        if ((p->y[i] > y) != (p->y[j] > y) &&
            x < (p->x[j] - p->x[i]) * (y - p->y[i]) / (p->y[j] - p->y[i]) + p->x[i])
            in = !in;
    return in;
}

static double orient2(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Triangulate p (in the plane z = z0, or reversed) with the builder and check the oracle:
 * k-2 triangles, each keeping the polygon's winding, total area == shoelace area exactly
 * (integer coordinates), and every sample point covered by exactly one triangle when inside
 * the polygon and by none outside. */
static void check_polygon(const poly2 *p, bool reversed)
{
    ut_context *ctx = th_ctx();
    ut__mesh_builder mb;
    uint32_t *idx = malloc(sizeof *idx * (size_t)p->k);
    double area = 0, want = shoelace(p);
    double lo_x = 1e9, lo_y = 1e9, hi_x = -1e9, hi_y = -1e9, sx, sy, step_x, step_y;
    int n_inside = 0;
    size_t t;
    int i;
    ut__mb_init(&mb, ctx);
    for (i = 0; i < p->k; i++) {
        ut_vec3f v;
        int s = reversed ? p->k - 1 - i : i;
        v.x = (float)p->x[s];
        v.y = (float)p->y[s];
        v.z = 2.0f;
        assert_int_equal(ut__mb_position(&mb, v), UT_OK);
        idx[i] = (uint32_t)i;
        if (p->x[i] < lo_x) lo_x = p->x[i];
        if (p->x[i] > hi_x) hi_x = p->x[i];
        if (p->y[i] < lo_y) lo_y = p->y[i];
        if (p->y[i] > hi_y) hi_y = p->y[i];
    }
    assert_int_equal(ut__mb_polygon(&mb, (size_t)p->k, idx, NULL, NULL, NULL, NULL), UT_OK);
    assert_int_equal(mb.n_tris, (size_t)p->k - 2);
    for (t = 0; t < mb.n_tris; t++) {
        ut_vec3d a = mb.positions[mb.pos_idx[3 * t]], b = mb.positions[mb.pos_idx[3 * t + 1]];
        ut_vec3d c = mb.positions[mb.pos_idx[3 * t + 2]];
        double o = orient2(a.x, a.y, b.x, b.y, c.x, c.y);
        if (reversed)
            o = -o;
        if (o < 0)
            fail_msg("triangle %lu is flipped (%g)", (unsigned long)t, o);
        area += 0.5 * o;
    }
    if (area != want)
        fail_msg("triangles cover area %.17g, the polygon has %.17g", area, want);
    /* Coverage at off-lattice sample points; a sample within rounding of some triangle's
     * edge line is skipped (it would belong to the boundary, not to one triangle). */
    step_x = (hi_x - lo_x) / 120 > 0.5 ? (hi_x - lo_x) / 120 : 0.5;
    step_y = (hi_y - lo_y) / 120 > 0.5 ? (hi_y - lo_y) / 120 : 0.5;
    for (sy = lo_y - 0.5 + 0.1234567; sy < hi_y + 0.5; sy += step_y)
        for (sx = lo_x - 0.5 + 0.0987654; sx < hi_x + 0.5; sx += step_x) {
            int hits = 0;
            bool edge = false;
            for (t = 0; t < mb.n_tris; t++) {
                ut_vec3d a = mb.positions[mb.pos_idx[3 * t]];
                ut_vec3d b = mb.positions[mb.pos_idx[3 * t + 1]];
                ut_vec3d c = mb.positions[mb.pos_idx[3 * t + 2]];
                double w0 = orient2(a.x, a.y, b.x, b.y, sx, sy);
                double w1 = orient2(b.x, b.y, c.x, c.y, sx, sy);
                double w2 = orient2(c.x, c.y, a.x, a.y, sx, sy);
                if (fabs(w0) < 1e-7 || fabs(w1) < 1e-7 || fabs(w2) < 1e-7)
                    edge = true;
                if ((w0 > 0 && w1 > 0 && w2 > 0) || (w0 < 0 && w1 < 0 && w2 < 0))
                    hits++;
            }
            if (!edge && hits != (inside_poly(p, sx, sy) ? 1 : 0))
                fail_msg("sample (%g, %g): covered %d times, inside = %d", sx, sy, hits,
                         (int)inside_poly(p, sx, sy));
            n_inside += !edge && hits == 1;
        }
    assert_true(n_inside >= 40);                 /* the coverage check did look inside */
    free(idx);
    ut__mb_free(&mb);
    ut_context_destroy(ctx);
}

static void add_pt(poly2 *p, double x, double y)
{
    p->x[p->k] = x;
    p->y[p->k] = y;
    p->k++;
}

static void test_earclip_concave(void **state)
{
    poly2 *pp = calloc(1, sizeof *pp);
    int i;
    (void)state;
    assert_non_null(pp);
#define p (*pp)
    /* a comb: three teeth, two deep slots */
    memset(&p, 0, sizeof p);
    add_pt(&p, 0, 0); add_pt(&p, 10, 0); add_pt(&p, 10, 10); add_pt(&p, 8, 10);
    add_pt(&p, 8, 2); add_pt(&p, 6, 2); add_pt(&p, 6, 10); add_pt(&p, 4, 10);
    add_pt(&p, 4, 2); add_pt(&p, 2, 2); add_pt(&p, 2, 10); add_pt(&p, 0, 10);
    assert_true(shoelace(&p) == 68);
    check_polygon(&p, false);
    check_polygon(&p, true);                     /* clockwise: winding kept */
    /* an L with collinear vertices on its edges */
    memset(&p, 0, sizeof p);
    add_pt(&p, 0, 0); add_pt(&p, 3, 0); add_pt(&p, 6, 0); add_pt(&p, 6, 3);
    add_pt(&p, 3, 3); add_pt(&p, 3, 6); add_pt(&p, 3, 9); add_pt(&p, 0, 9); add_pt(&p, 0, 4);
    check_polygon(&p, false);
    /* a square with a square hole, joined by a bridge (duplicated vertices) */
    memset(&p, 0, sizeof p);
    add_pt(&p, 0, 0); add_pt(&p, 10, 0); add_pt(&p, 10, 10); add_pt(&p, 0, 10);
    add_pt(&p, 0, 0); add_pt(&p, 3, 3); add_pt(&p, 3, 7); add_pt(&p, 7, 7); add_pt(&p, 7, 3);
    add_pt(&p, 3, 3);
    assert_true(shoelace(&p) == 84);
    check_polygon(&p, false);
    /* a 50-point star, integer coordinates (above the clipper's small-polygon size) */
    memset(&p, 0, sizeof p);
    for (i = 0; i < 100; i++) {
        double r = (i & 1) ? 120 : 300, a = 2 * 3.14159265358979323846 * i / 100;
        add_pt(&p, floor(r * cos(a) + 0.5), floor(r * sin(a) + 0.5));
    }
    check_polygon(&p, false);
    /* a zigzag of 60 teeth */
    memset(&p, 0, sizeof p);
    add_pt(&p, 0, 0);
    add_pt(&p, 60, 0);
    for (i = 60; i >= 0; i--)
        add_pt(&p, i, (i & 1) ? 9 : 3);
    check_polygon(&p, false);
    check_polygon(&p, true);
    /* 5000 teeth: the reflex-corner grid keeps this fast, and exact (no fan fallback) */
    memset(&p, 0, sizeof p);
    add_pt(&p, 0, 0);
    add_pt(&p, 10000, 0);
    for (i = 10000; i >= 0; i--)
        add_pt(&p, i, (i & 1) ? 9 : 3);
    check_polygon(&p, false);
#undef p
    free(pp);
}

/* Degenerate polygons still give k - 2 triangles and no error. */
static void test_earclip_degenerate(void **state)
{
    ut_context *ctx = th_ctx();
    ut__mesh_builder mb;
    uint32_t idx[6] = { 0, 1, 2, 3, 4, 5 };
    int i;
    (void)state;
    ut__mb_init(&mb, ctx);
    for (i = 0; i < 6; i++) {                    /* all on one line */
        ut_vec3f v = { (float)i, (float)(2 * i), 0 };
        assert_int_equal(ut__mb_position(&mb, v), UT_OK);
    }
    assert_int_equal(ut__mb_polygon(&mb, 6, idx, NULL, NULL, NULL, NULL), UT_OK);
    assert_int_equal(mb.n_tris, 4);
    for (i = 0; i < 6; i++) {                    /* a bow tie: self-intersecting */
        static const float xy[6][2] = {
            { 0, 0 }, { 4, 4 }, { 4, 0 }, { 0, 4 }, { 2, 5 }, { 1, 6 }
        };
        ut_vec3f v = { xy[i][0], xy[i][1], 1 };
        assert_int_equal(ut__mb_position(&mb, v), UT_OK);
        idx[i] = (uint32_t)(6 + i);
    }
    assert_int_equal(ut__mb_polygon(&mb, 6, idx, NULL, NULL, NULL, NULL), UT_OK);
    assert_int_equal(mb.n_tris, 8);
    ut__mb_free(&mb);
    ut_context_destroy(ctx);
}

/* The gear faces of gears-s1 (concave 144-gons, tilted planes not needed: z = const):
 * 142 triangles whose areas add up to the polygon's Newell area. */
static void test_earclip_gear(void **state)
{
    ut_context *ctx = th_ctx();
    char *text = (char *)th_slurp(th_shared("data/nff/gears-s1.nff"), NULL);
    const char *q = text;
    int faces = 0;
    (void)state;
    while ((q = strstr(q, "\np 144\n")) != NULL) {
        ut__mesh_builder mb;
        uint32_t idx[144];
        ut_vec3d nw = { 0, 0, 0 };
        double area = 0;
        size_t t;
        int i;
        char *e;
        q += 7;
        ut__mb_init(&mb, ctx);
        for (i = 0; i < 144; i++) {
            ut_vec3f v;
            v.x = strtof(q, &e);
            v.y = strtof(e, &e);
            v.z = strtof(e, &e);
            q = e;
            assert_int_equal(ut__mb_position(&mb, v), UT_OK);
            idx[i] = (uint32_t)i;
        }
        for (i = 0; i < 144; i++) {
            ut_vec3d a = mb.positions[i],
                     b = mb.positions[(i + 1) % 144];
            nw = ut_v3d_add(nw, ut_v3d_cross(a, b));
        }
        assert_int_equal(ut__mb_polygon(&mb, 144, idx, NULL, NULL, NULL, NULL), UT_OK);
        assert_int_equal(mb.n_tris, 142);
        for (t = 0; t < mb.n_tris; t++) {
            ut_vec3d a = mb.positions[mb.pos_idx[3 * t]];
            ut_vec3d b = mb.positions[mb.pos_idx[3 * t + 1]];
            ut_vec3d c = mb.positions[mb.pos_idx[3 * t + 2]];
            ut_vec3d n = ut_v3d_cross(ut_v3d_sub(b, a), ut_v3d_sub(c, a));
            assert_true(ut_v3d_dot(n, nw) >= 0);        /* winding kept */
            area += 0.5 * ut_v3d_length(n);
        }
        if (fabs(area - 0.5 * ut_v3d_length(nw)) > 1e-9 * area)
            fail_msg("gear face %d: triangles %.12g, polygon %.12g", faces, area,
                     0.5 * ut_v3d_length(nw));
        ut__mb_free(&mb);
        faces++;
    }
    assert_int_equal(faces, 2);
    free(text);
    ut_context_destroy(ctx);
}

/* Through the .obj reader: a concave face in a tilted plane keeps k - 2 triangles. */
static void test_obj_concave_face(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    /* the comb in the plane x + y + z = 0 direction (x, y) -> (x, y, -x-y) */
    sc = th_load_ok(ctx, "comb.obj",
                 "v 0 0 0\nv 10 0 -10\nv 10 10 -20\nv 8 10 -18\nv 8 2 -10\nv 6 2 -8\n"
                 "v 6 10 -16\nv 4 10 -14\nv 4 2 -6\nv 2 2 -4\nv 2 10 -12\nv 0 10 -10\n"
                 "f 1 2 3 4 5 6 7 8 9 10 11 12\n");
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, 10);
    {
        double area = 0;
        size_t t;
        for (t = 0; t < m->n_tris; t++) {
            ut_vec3d a = ut_v3d_from_f(m->positions[m->pos_idx[3 * t]]);
            ut_vec3d b = ut_v3d_from_f(m->positions[m->pos_idx[3 * t + 1]]);
            ut_vec3d c = ut_v3d_from_f(m->positions[m->pos_idx[3 * t + 2]]);
            ut_vec3d n = ut_v3d_cross(ut_v3d_sub(b, a), ut_v3d_sub(c, a));
            assert_true(n.x > 0 && n.y > 0 && n.z > 0);   /* the polygon's normal (1,1,1) */
            area += n.z * 0.5;                              /* projected area onto z = 0 */
        }
        assert_true(area == 68);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Mixed colours in one builder: the triangles without get 0.8 grey, never garbage. */
static void test_builder_mixed_colours(void **state)
{
    ut_context *ctx = th_ctx();
    ut__mesh_builder mb;
    ut_mesh *m = NULL;
    uint32_t v[3] = { 0, 1, 2 };
    ut_vec3f red = { 1, 0, 0 }, blue = { 0, 0, 1 };
    int i;
    (void)state;
    ut__mb_init(&mb, ctx);
    for (i = 0; i < 3; i++) {
        ut_vec3f p = { (float)i, (float)(i * i), 0 };
        assert_int_equal(ut__mb_position(&mb, p), UT_OK);
    }
    assert_int_equal(ut__mb_tri(&mb, v, NULL, NULL, NULL, NULL), UT_OK);
    assert_int_equal(ut__mb_tri(&mb, v, NULL, NULL, &red, &blue), UT_OK);
    assert_int_equal(ut__mb_tri(&mb, v, NULL, NULL, &red, NULL), UT_OK);
    assert_int_equal(ut__mb_tri(&mb, v, NULL, NULL, NULL, NULL), UT_OK);
    assert_int_equal(ut__mb_finish(&mb, &m), UT_OK);
    ut__mb_free(&mb);
    assert_non_null(m);
    assert_int_equal(m->n_tris, 4);
    assert_true(th_v3_eq(m->front[0], 0.8f, 0.8f, 0.8f) && th_v3_eq(m->back[0], 0.8f, 0.8f, 0.8f));
    assert_true(th_v3_eq(m->front[1], 1, 0, 0) && th_v3_eq(m->back[1], 0, 0, 1));
    assert_true(th_v3_eq(m->front[2], 1, 0, 0) && th_v3_eq(m->back[2], 1, 0, 0));
    assert_true(th_v3_eq(m->front[3], 0.8f, 0.8f, 0.8f) && th_v3_eq(m->back[3], 0.8f, 0.8f, 0.8f));
    assert_null(m->nrm_idx);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_earclip_concave),
        cmocka_unit_test(test_earclip_degenerate),
        cmocka_unit_test(test_earclip_gear),
        cmocka_unit_test(test_obj_concave_face),
        cmocka_unit_test(test_builder_mixed_colours),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
