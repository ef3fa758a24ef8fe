/* test/unit/test_normals.c: generated vertex normals against analytic ones: a latitude-
 * longitude sphere and a torus (the error falls as the tessellation refines), the cube's
 * creases (kept below 90 degrees, the exact diagonal above), welding of repeated positions,
 * given and zero-length normals, crowded vertices, the loaders' crease settings, and the
 * shaded image of a mesh without normals against the same mesh with its analytic ones. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

typedef struct grid {
    ut_vec3f *p;
    uint32_t *idx;
    ut_vec3f *n;                 /* analytic normals, per position */
    size_t n_p, n_t;
} grid;

static void grid_free(grid *g)
{
    free(g->p);
    free(g->idx);
    free(g->n);
}

/* A latitude-longitude sphere of radius 1: poles single vertices, rings of m positions. */
static grid sphere_grid(int rings, int m)
{
    grid g;
    int i, j;
    size_t t = 0;
    g.n_p = (size_t)(rings - 1) * (size_t)m + 2;
    g.n_t = 2 * (size_t)m * (size_t)(rings - 1);
    g.p = calloc(g.n_p, sizeof *g.p);
    g.n = calloc(g.n_p, sizeof *g.n);
    g.idx = calloc(3 * g.n_t, sizeof *g.idx);
    assert_non_null(g.p);
    assert_non_null(g.n);
    assert_non_null(g.idx);
    g.p[0] = (ut_vec3f){ 0, 1, 0 };
    g.p[g.n_p - 1] = (ut_vec3f){ 0, -1, 0 };
    for (i = 1; i < rings; i++)
        for (j = 0; j < m; j++) {
            double th = PI * i / rings, ph = 2 * PI * j / m;
            g.p[1 + (size_t)(i - 1) * (size_t)m + (size_t)j] = (ut_vec3f){
                (float)(sin(th) * cos(ph)), (float)cos(th), (float)(-sin(th) * sin(ph)) };
        }
    for (i = 0; i < (int)g.n_p; i++) {
        ut_vec3d d = ut_v3d_normalize(ut_v3d_from_f(g.p[i]));
        g.n[i] = ut_v3f_from_d(d);
    }
#define RING(i, j) (uint32_t)(1 + (size_t)((i) - 1) * (size_t)m + (size_t)(((j) % m + m) % m))
    for (j = 0; j < m; j++) {                            /* caps, counter-clockwise outside */
        uint32_t a[3] = { 0, RING(1, j), RING(1, j + 1) };
        uint32_t b[3] = { (uint32_t)(g.n_p - 1), RING(rings - 1, j + 1), RING(rings - 1, j) };
        memcpy(&g.idx[3 * t++], a, sizeof a);
        memcpy(&g.idx[3 * t++], b, sizeof b);
    }
    for (i = 1; i < rings - 1; i++)
        for (j = 0; j < m; j++) {
            uint32_t a[3] = { RING(i, j), RING(i + 1, j), RING(i + 1, j + 1) };
            uint32_t b[3] = { RING(i, j), RING(i + 1, j + 1), RING(i, j + 1) };
            memcpy(&g.idx[3 * t++], a, sizeof a);
            memcpy(&g.idx[3 * t++], b, sizeof b);
        }
#undef RING
    assert_int_equal(t, g.n_t);
    return g;
}

/* A torus of radii R = 1, r = 0.4 about y, u around y, v around the tube. */
static grid torus_grid(int nu, int nv)
{
    grid g;
    int i, j;
    size_t t = 0;
    g.n_p = (size_t)nu * (size_t)nv;
    g.n_t = 2 * g.n_p;
    g.p = calloc(g.n_p, sizeof *g.p);
    g.n = calloc(g.n_p, sizeof *g.n);
    g.idx = calloc(3 * g.n_t, sizeof *g.idx);
    assert_non_null(g.p);
    assert_non_null(g.n);
    assert_non_null(g.idx);
    for (i = 0; i < nu; i++)
        for (j = 0; j < nv; j++) {
            double u = 2 * PI * i / nu, v = 2 * PI * j / nv;
            ut_vec3d nn = ut_v3d(cos(v) * cos(u), sin(v), -cos(v) * sin(u));
            g.p[(size_t)i * (size_t)nv + (size_t)j] =
                ut_v3f_from_d(ut_v3d((1 + 0.4 * cos(v)) * cos(u), 0.4 * sin(v),
                                     -(1 + 0.4 * cos(v)) * sin(u)));
            g.n[(size_t)i * (size_t)nv + (size_t)j] = ut_v3f_from_d(nn);
        }
#define AT(i, j) (uint32_t)((size_t)((i) % nu) * (size_t)nv + (size_t)((j) % nv))
    for (i = 0; i < nu; i++)
        for (j = 0; j < nv; j++) {
            uint32_t a[3] = { AT(i, j), AT(i + 1, j), AT(i + 1, j + 1) };
            uint32_t b[3] = { AT(i, j), AT(i + 1, j + 1), AT(i, j + 1) };
            memcpy(&g.idx[3 * t++], a, sizeof a);
            memcpy(&g.idx[3 * t++], b, sizeof b);
        }
#undef AT
    return g;
}

static ut_mesh *mesh_of(ut_context *ctx, const grid *g, bool with_normals)
{
    ut_mesh_desc d;
    ut_mesh *m = NULL;
    memset(&d, 0, sizeof d);
    d.n_positions = g->n_p;
    d.positions = g->p;
    d.n_tris = g->n_t;
    d.pos_idx = g->idx;
    if (with_normals) {
        d.n_normals = g->n_p;
        d.normals = g->n;
        d.nrm_idx = g->idx;
    }
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    return m;
}

/* The largest angle (degrees) between a corner's generated normal and the analytic one. */
static double max_error_deg(const ut_mesh *m, const grid *g)
{
    double worst = 0;
    size_t c;
    assert_non_null(m->nrm_idx);
    for (c = 0; c < 3 * m->n_tris; c++) {
        ut_vec3d a, b;
        double cosv;
        assert_true(m->nrm_idx[c] < m->n_normals);
        a = ut_v3d_from_f(m->normals[m->nrm_idx[c]]);
        b = ut_v3d_from_f(g->n[m->pos_idx[c]]);
        assert_true(fabs(ut_v3d_length(a) - 1) < 1e-6);
        cosv = ut_v3d_dot(a, b) / ut_v3d_length(b);
        worst = fmax(worst, acos(fmin(1, cosv)) * 180 / PI);
    }
    return worst;
}

static double smooth_error(ut_context *ctx, const grid *g, double crease)
{
    ut_mesh *m = mesh_of(ctx, g, false), *s = NULL;
    double e;
    assert_int_equal(ut_mesh_smooth_normals(m, crease, &s), UT_OK);
    e = max_error_deg(s, g);
    ut_mesh_free(s);
    ut_mesh_free(m);
    return e;
}

/* Angle weighting makes the normal at a ring vertex of the regular grid the symmetric mean:
 * the error is second order in the step, so a grid twice as fine is about 4 times better. */
static void test_sphere_and_torus(void **state)
{
    ut_context *ctx = th_ctx();
    grid s8 = sphere_grid(8, 16), s32 = sphere_grid(32, 64);
    grid t16 = torus_grid(16, 12), t64 = torus_grid(64, 48);
    double es8 = smooth_error(ctx, &s8, 60), es32 = smooth_error(ctx, &s32, 60);
    double et16 = smooth_error(ctx, &t16, 60), et64 = smooth_error(ctx, &t64, 60);
    (void)state;
    printf("  sphere 8x16 %.4f deg, 32x64 %.4f deg; torus 16x12 %.4f deg, 64x48 %.4f deg\n",
           es8, es32, et16, et64);
    assert_true(es8 < 3.0);
    assert_true(es32 < es8 / 8);
    assert_true(et16 < 6.0);
    assert_true(et64 < et16 / 8);
    grid_free(&s8);
    grid_free(&s32);
    grid_free(&t16);
    grid_free(&t64);
    ut_context_destroy(ctx);
}

/* The unit cube from 8 shared corners; faces counter-clockwise seen from outside. */
static ut_mesh *cube(ut_context *ctx, bool soup)
{
    static const float v[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
                                   { 0, 0, 1 }, { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
    static const uint32_t f[12][3] = { { 0, 2, 1 }, { 0, 3, 2 }, { 4, 5, 6 }, { 4, 6, 7 },
                                       { 0, 1, 5 }, { 0, 5, 4 }, { 3, 7, 6 }, { 3, 6, 2 },
                                       { 0, 4, 7 }, { 0, 7, 3 }, { 1, 2, 6 }, { 1, 6, 5 } };
    ut_vec3f p[36];
    uint32_t idx[36];
    ut_mesh_desc d;
    ut_mesh *m = NULL;
    size_t i;
    for (i = 0; i < 36; i++) {
        uint32_t k = f[i / 3][i % 3];
        p[i] = (ut_vec3f){ v[k][0], v[k][1], v[k][2] };
        idx[i] = soup ? (uint32_t)i : k;
    }
    if (!soup)
        for (i = 0; i < 8; i++)
            p[i] = (ut_vec3f){ v[i][0], v[i][1], v[i][2] };
    memset(&d, 0, sizeof d);
    d.n_positions = soup ? 36 : 8;
    d.positions = p;
    d.n_tris = 12;
    d.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    return m;
}

static void test_cube_creases(void **state)
{
    ut_context *ctx = th_ctx();
    int soup;
    (void)state;
    for (soup = 0; soup < 2; soup++) {
        ut_mesh *m = cube(ctx, soup != 0), *sharp = NULL, *round = NULL;
        size_t c;
        /* below 90 degrees every edge is a crease: each corner's group is its own face (and
         * its coplanar partner), whose normal is the face normal exactly */
        assert_int_equal(ut_mesh_smooth_normals(m, 60, &sharp), UT_OK);
        if (sharp->nrm_idx)
            for (c = 0; c < 36; c++) {
                ut_vec3f n = sharp->normals[sharp->nrm_idx[c]];
                ut_vec3d a = ut_v3d_from_f(sharp->positions[sharp->pos_idx[c - c % 3]]);
                ut_vec3d b = ut_v3d_from_f(sharp->positions[sharp->pos_idx[c - c % 3 + 1]]);
                ut_vec3d e = ut_v3d_from_f(sharp->positions[sharp->pos_idx[c - c % 3 + 2]]);
                ut_vec3d fn = ut_v3d_normalize(ut_v3d_cross(ut_v3d_sub(b, a), ut_v3d_sub(e, a)));
                assert_true(th_v3_eq(n, (float)fn.x, (float)fn.y, (float)fn.z));
            }
        /* above 90: three faces meet at each corner with equal angle weight (90 degrees each,
         * split 45 + 45 over a face's two triangles or taken whole): the exact diagonal */
        assert_int_equal(ut_mesh_smooth_normals(m, 100, &round), UT_OK);
        assert_non_null(round->nrm_idx);
        for (c = 0; c < 36; c++) {
            ut_vec3f n = round->normals[round->nrm_idx[c]];
            ut_vec3f p = round->positions[round->pos_idx[c]];
            float k = (float)(1 / sqrt(3.0));
            assert_true(fabsf(n.x - (p.x ? k : -k)) < 1e-6f);
            assert_true(fabsf(n.y - (p.y ? k : -k)) < 1e-6f);
            assert_true(fabsf(n.z - (p.z ? k : -k)) < 1e-6f);
        }
        if (!soup)                       /* one normal per corner of the cube, shared */
            assert_int_equal(round->n_normals, 8);
        ut_mesh_free(sharp);
        ut_mesh_free(round);
        ut_mesh_free(m);
    }
    ut_context_destroy(ctx);
}

/* A position repeated per triangle smooths as a shared one. */
static void test_weld(void **state)
{
    ut_context *ctx = th_ctx();
    grid g = sphere_grid(8, 16), soup;
    ut_mesh *a, *b, *sa = NULL, *sb = NULL;
    size_t c;
    (void)state;
    soup = g;
    soup.n_p = 3 * g.n_t;
    soup.p = calloc(soup.n_p, sizeof *soup.p);
    soup.idx = calloc(3 * g.n_t, sizeof *soup.idx);
    assert_non_null(soup.p);
    assert_non_null(soup.idx);
    for (c = 0; c < 3 * g.n_t; c++) {
        soup.p[c] = g.p[g.idx[c]];
        soup.idx[c] = (uint32_t)c;
    }
    a = mesh_of(ctx, &g, false);
    b = mesh_of(ctx, &soup, false);
    assert_int_equal(ut_mesh_smooth_normals(a, 60, &sa), UT_OK);
    assert_int_equal(ut_mesh_smooth_normals(b, 60, &sb), UT_OK);
    for (c = 0; c < 3 * g.n_t; c++) {
        ut_vec3f x = sa->normals[sa->nrm_idx[c]], y = sb->normals[sb->nrm_idx[c]];
        assert_true(th_v3_eq(x, y.x, y.y, y.z));
    }
    ut_mesh_free(sa);
    ut_mesh_free(sb);
    ut_mesh_free(a);
    ut_mesh_free(b);
    free(soup.p);
    free(soup.idx);
    grid_free(&g);
    ut_context_destroy(ctx);
}

/* Given normals stay; a zero-length one is replaced (also where every corner has one, and
 * nothing changes where none is zero); a bad crease is refused. */
static void test_given_and_zero(void **state)
{
    ut_context *ctx = th_ctx();
    grid g = sphere_grid(8, 16);
    ut_mesh_desc d;
    ut_mesh *m = NULL, *s = NULL;
    uint32_t *ni = calloc(3 * g.n_t, sizeof *ni);
    ut_vec3f *nn = calloc(g.n_p, sizeof *nn);
    size_t c;
    (void)state;
    assert_non_null(ni);
    assert_non_null(nn);
    memcpy(nn, g.n, g.n_p * sizeof *nn);
    nn[5] = (ut_vec3f){ 0, 0, 0 };
    for (c = 0; c < 3 * g.n_t; c++)          /* the first half of the triangles given */
        ni[c] = c < 3 * (g.n_t / 2) ? g.idx[c] : UT_NO_INDEX;
    memset(&d, 0, sizeof d);
    d.n_positions = g.n_p;
    d.positions = g.p;
    d.n_tris = g.n_t;
    d.pos_idx = g.idx;
    d.n_normals = g.n_p;
    d.normals = nn;
    d.nrm_idx = ni;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    assert_int_equal(ut_mesh_smooth_normals(m, 60, &s), UT_OK);
    for (c = 0; c < 3 * g.n_t; c++) {
        ut_vec3f n = s->normals[s->nrm_idx[c]];
        if (ni[c] != UT_NO_INDEX && g.idx[c] != 5) {
            assert_int_equal(s->nrm_idx[c], ni[c]);       /* kept, index and value */
            assert_true(th_v3_eq(n, g.n[g.idx[c]].x, g.n[g.idx[c]].y, g.n[g.idx[c]].z));
        } else {
            ut_vec3d a = ut_v3d_from_f(n), b = ut_v3d_from_f(g.n[g.idx[c]]);
            assert_true(ut_v3d_dot(a, b) > cos(3.0 * PI / 180));
        }
    }
    ut_mesh_free(s);
    s = NULL;
    for (c = 0; c < 2; c++) {                /* every corner given: none zero, then one */
        ut_mesh *a = NULL, *b = NULL;
        size_t q;
        memcpy(nn, g.n, g.n_p * sizeof *nn);
        if (c)
            nn[5] = (ut_vec3f){ 0, 0, 0 };
        d.nrm_idx = g.idx;
        assert_int_equal(ut_mesh_create(ctx, &d, &a), UT_OK);
        assert_int_equal(ut_mesh_smooth_normals(a, 60, &b), UT_OK);
        for (q = 0; q < 3 * g.n_t; q++) {
            ut_vec3f n = b->normals[b->nrm_idx[q]];
            if (c && g.idx[q] == 5) {
                assert_true(ut_v3d_dot(ut_v3d_from_f(n), ut_v3d_from_f(g.n[5])) >
                            cos(3.0 * PI / 180));
            } else {                          /* kept, index and value */
                assert_int_equal(b->nrm_idx[q], g.idx[q]);
                assert_true(th_v3_eq(n, g.n[g.idx[q]].x, g.n[g.idx[q]].y, g.n[g.idx[q]].z));
            }
        }
        ut_mesh_free(a);
        ut_mesh_free(b);
    }
    d.nrm_idx = ni;
    assert_int_equal(ut_mesh_smooth_normals(m, 181, &s), UT_ERR_RANGE);
    assert_null(s);
    assert_int_equal(ut_mesh_smooth_normals(m, NAN, &s), UT_ERR_RANGE);
    ut_mesh_free(m);
    free(ni);
    free(nn);
    grid_free(&g);
    ut_context_destroy(ctx);
}

/* A fan of n triangles about one vertex: flat (every normal +z) or a cone of half-angle
 * 45 degrees (faces spread far wider than any crease: the corners keep face normals). */
static ut_mesh *fan(ut_context *ctx, size_t n, bool cone)
{
    ut_vec3f *p = calloc(n + 1, sizeof *p);
    uint32_t *idx = calloc(3 * n, sizeof *idx);
    ut_mesh_desc d;
    ut_mesh *m = NULL;
    size_t i;
    assert_non_null(p);
    assert_non_null(idx);
    p[0] = (ut_vec3f){ 0, 0, cone ? 1.0f : 0.0f };
    for (i = 0; i < n; i++) {
        double a = 2 * PI * (double)i / (double)n;
        p[i + 1] = (ut_vec3f){ (float)cos(a), (float)sin(a), 0 };
        idx[3 * i] = 0;
        idx[3 * i + 1] = (uint32_t)(i + 1);
        idx[3 * i + 2] = (uint32_t)((i + 1) % n + 1);
    }
    memset(&d, 0, sizeof d);
    d.n_positions = n + 1;
    d.positions = p;
    d.n_tris = n;
    d.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    free(p);
    free(idx);
    return m;
}

static void test_crowded_vertex(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *flat = fan(ctx, 5000, false), *cone = fan(ctx, 5000, true), *s = NULL;
    size_t c;
    (void)state;
    assert_int_equal(ut_mesh_smooth_normals(flat, 30, &s), UT_OK);
    assert_non_null(s->nrm_idx);
    for (c = 0; c < 3 * s->n_tris; c++) {
        ut_vec3f n = s->normals[s->nrm_idx[c]];
        assert_true(fabsf(n.x) < 1e-6f && fabsf(n.y) < 1e-6f && fabsf(n.z - 1) < 1e-6f);
    }
    ut_mesh_free(s);
    s = NULL;
    /* the apex is crowded and spread: faceted there; the rim corners are smooth */
    assert_int_equal(ut_mesh_smooth_normals(cone, 30, &s), UT_OK);
    assert_non_null(s->nrm_idx);
    for (c = 0; c < 3 * s->n_tris; c += 3) {
        ut_vec3d n = ut_v3d_from_f(s->normals[s->nrm_idx[c]]);
        assert_true(isfinite(n.x) && fabs(ut_v3d_length(n) - 1) < 1e-6);
        assert_true(fabs(n.z - sqrt(0.5)) < 1e-3);       /* the face normal's z: cos 45 */
    }
    ut_mesh_free(s);
    ut_mesh_free(flat);
    ut_mesh_free(cone);
    ut_context_destroy(ctx);
}

static const char octa_obj[] =
    "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n"
    "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";

/* Loaders: an OBJ without vn is smoothed at the default crease; .utah "crease" sets it for
 * what follows; ut_scene_set_crease overrides; NFF polygons stay flat. */
static void test_loader_crease(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_scene_info inf;
    char text[512];
    (void)state;
    /* the octahedron: adjacent face normals 70.5 degrees apart, opposite ones around a
     * vertex 109.5 */
    sc = th_load_ok(ctx, "o.obj", octa_obj);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.pending_normal_meshes, 1);           /* generated when needed */
    assert_int_equal(ut_scene_generate_normals(sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.pending_normal_meshes, 0);
    assert_int_equal(inf.smoothed_meshes, 0);                 /* 70.5 > 60: every edge sharp */
    assert_int_equal(ut_scene_set_crease(sc, 120), UT_OK);
    assert_int_equal(ut_scene_generate_normals(sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.smoothed_meshes, 1);
    assert_int_equal(inf.generated_normals, 6);               /* the 6 axis directions */
    assert_true(th_v3_eq(th_only_mesh(sc)->normals[th_only_mesh(sc)->nrm_idx[0]], 1, 0, 0));
    assert_int_equal(ut_scene_set_crease(sc, UT_CREASE_OFF), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.smoothed_meshes, 0);
    assert_int_equal(inf.pending_normal_meshes, 0);
    assert_null(th_only_mesh(sc)->nrm_idx);
    assert_int_equal(ut_scene_set_crease(sc, 200), UT_ERR_RANGE);
    ut_scene_free(sc);

    snprintf(text, sizeof text, "crease 75\ntriangle 0 0 0 1 0 0 0 1 0\n");
    sc = th_load_ok(ctx, "c.utah", text);
    ut_scene_free(sc);
    /* a surface of revolution brings its own normals: none counted as generated */
    sc = th_load_ok(ctx, "r.utah", "revolve 12 0.8 0 1 0 1 2 0.8 2 0.8 0\n");
    assert_int_equal(ut_scene_generate_normals(sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.smoothed_meshes, 0);
    assert_int_equal(inf.generated_normals, 0);
    ut_scene_free(sc);
    th_expect_fail("c.utah", "crease 190\n", UT_ERR_RANGE, "c.utah:1:");
    th_expect_fail("c.utah", "crease soft\n", UT_ERR_PARSE, "c.utah:1:");
    /* NFF "p" polygons are flat by the format: no normals even at 180 */
    sc = th_load_ok(ctx, "o.nff", "f 1 1 1 1 0 0 0 0\np 3\n0 0 0\n1 0 0\n0 1 0\n"
                                  "p 3\n0 0 0\n0 1 0\n-1 0 0.2\n");
    assert_int_equal(ut_scene_set_crease(sc, 180), UT_OK);
    assert_int_equal(ut_scene_generate_normals(sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.smoothed_meshes, 0);
    assert_int_equal(inf.pending_normal_meshes, 0);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Rendering: the sphere without normals, Gouraud-shaded, against the same sphere with its
 * analytic normals (close) and against flat shading (far). */
static ut_image *render_mesh(ut_context *ctx, ut_mesh *m, ut_mode mode)
{
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *img = th_image(ctx, 96, 96, UT_PIXEL_FORMAT_RGBAF32);
    ut_light l;
    memset(&l, 0, sizeof l);
    l.kind = UT_LIGHT_KIND_DIRECTIONAL;
    l.direction = ut_v3d(-1, -1, -1);
    l.color = (ut_vec3f){ 1, 1, 1 };
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    assert_int_equal(ut_scene_add_mesh(sc, m, -1, NULL), UT_OK);
    assert_int_equal(ut_scene_add_light(sc, &l), UT_OK);
    memset(&o, 0, sizeof o);
    o.width = o.height = 96;
    o.mode = mode;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    ut_scene_free(sc);
    return img;
}

static void test_render_smooth(void **state)
{
    ut_context *ctx = th_ctx();
    grid g = sphere_grid(16, 32);
    ut_mesh *bare = mesh_of(ctx, &g, false), *exact = mesh_of(ctx, &g, true);
    ut_image *a = render_mesh(ctx, bare, UT_MODE_GOURAUD);
    ut_image *b = render_mesh(ctx, exact, UT_MODE_GOURAUD);
    ut_image *f = render_mesh(ctx, bare, UT_MODE_FLAT);
    ut_diff smooth, flat;
    (void)state;
    assert_int_equal(ut_image_diff(a, b, &smooth), UT_OK);
    assert_int_equal(ut_image_diff(f, b, &flat), UT_OK);
    printf("  gouraud generated vs analytic %.1f dB, flat vs analytic %.1f dB\n", smooth.psnr,
           flat.psnr);
    assert_true(smooth.psnr > 45);
    assert_true(flat.psnr < smooth.psnr - 10);
    ut_image_free(a);
    ut_image_free(b);
    ut_image_free(f);
    ut_mesh_free(bare);
    ut_mesh_free(exact);
    grid_free(&g);
    ut_context_destroy(ctx);
}

/* A low square pyramid without vn: its four faces within the default crease of each other. */
static const char *const pyramid_obj =
    "v 0 0 0.1\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\n"
    "f 1 2 3\nf 1 3 4\nf 1 4 5\nf 1 5 2\n";

static ut_image *render_scene(ut_context *ctx, const ut_scene *sc, ut_mode mode)
{
    ut_render_opts o;
    ut_image *img = th_image(ctx, 24, 24, UT_PIXEL_FORMAT_RGBAF32);
    memset(&o, 0, sizeof o);
    o.width = o.height = 24;
    o.mode = mode;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    return img;
}

/* Normals only where a render reads them: flat, unlit, wire and hidden renders leave them
 * pending (and draw the same bytes as after generating them); Gouraud generates them: the
 * apex's by symmetry +z, one per rim vertex. */
static void test_render_needs(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "p.obj", pyramid_obj), *done = th_load_ok(ctx, "p.obj",
                                                                             pyramid_obj);
    const ut_mode lazy[] = { UT_MODE_FLAT, UT_MODE_UNLIT, UT_MODE_WIRE, UT_MODE_HIDDEN };
    ut_scene_info inf;
    size_t i;
    (void)state;
    assert_int_equal(ut_scene_generate_normals(done), UT_OK);
    for (i = 0; i < sizeof lazy / sizeof lazy[0]; i++) {
        ut_image *a = render_scene(ctx, sc, lazy[i]), *b = render_scene(ctx, done, lazy[i]);
        ut_diff d;
        assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
        assert_true(d.max_abs_all == 0);
        ut_image_free(a);
        ut_image_free(b);
        ut_scene_get_info(sc, &inf);
        assert_int_equal(inf.pending_normal_meshes, 1);
        assert_int_equal(inf.generated_normals, 0);
    }
    ut_image_free(render_scene(ctx, sc, UT_MODE_GOURAUD));
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.pending_normal_meshes, 0);
    assert_int_equal(inf.smoothed_meshes, 1);
    assert_int_equal(inf.generated_normals, 5);
    assert_true(th_v3_eq(th_only_mesh(sc)->normals[th_only_mesh(sc)->nrm_idx[0]], 0, 0, 1));
    ut_scene_free(sc);
    ut_scene_free(done);
    ut_context_destroy(ctx);
}

/* A crumpled grid (random heights, so creases of every angle), every third triangle on a
 * repeated copy of its positions (welded), one degenerate triangle, and a fan of FAN
 * triangles around one extra vertex (more corners than the grouped form takes). */
#define CRUMPLE_N 9
#define FAN 70
static grid crumpled_grid(unsigned seed)
{
    const size_t n = CRUMPLE_N, n_grid = (CRUMPLE_N + 1) * (CRUMPLE_N + 1);
    grid g;
    size_t i, j, t = 0;
    g.n_p = 2 * n_grid + 1 + FAN;
    g.n_t = 2 * n * n + 1 + FAN;
    g.p = calloc(g.n_p, sizeof *g.p);
    g.n = NULL;
    g.idx = calloc(3 * g.n_t, sizeof *g.idx);
    assert_non_null(g.p);
    assert_non_null(g.idx);
    for (i = 0; i < n_grid; i++) {
        seed = seed * 1103515245u + 12345u;
        g.p[i] = (ut_vec3f){ (float)(i % (n + 1)), (float)(i / (n + 1)),
                             (float)((seed >> 16) % 1000) / 700.0f };
        g.p[n_grid + i] = g.p[i];
    }
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            uint32_t a = (uint32_t)(j * (n + 1) + i), q[4];
            int h;
            q[0] = a; q[1] = a + 1; q[2] = a + (uint32_t)n + 2; q[3] = a + (uint32_t)n + 1;
            for (h = 0; h < 2; h++, t++) {            /* triangles 0 1 2 and 0 2 3 */
                uint32_t off = t % 3 == 0 ? (uint32_t)n_grid : 0;
                g.idx[3 * t] = q[0] + off;
                g.idx[3 * t + 1] = q[1 + h] + off;
                g.idx[3 * t + 2] = q[2 + h] + off;
            }
        }
    g.idx[3 * t] = g.idx[3 * t + 1] = 0;                     /* degenerate */
    g.idx[3 * t + 2] = 1;
    t++;
    g.p[2 * n_grid] = (ut_vec3f){ 0, 0, 5 };
    for (i = 0; i < FAN; i++) {
        double a = 6.283185307179586 * (double)i / FAN;
        g.p[2 * n_grid + 1 + i] = (ut_vec3f){ (float)cos(a), (float)sin(a), (float)(i % 3) };
        g.idx[3 * t] = (uint32_t)(2 * n_grid);
        g.idx[3 * t + 1] = (uint32_t)(2 * n_grid + 1 + i);
        g.idx[3 * t + 2] = (uint32_t)(2 * n_grid + 1 + (i + 1) % FAN);
        t++;
    }
    assert_int_equal(t, g.n_t);
    return g;
}

/* The grouped smoothing gives the plain pair-by-pair form's normals and indices bit for bit,
 * at creases from all-sharp to all-smooth. */
static void test_grouped_plain(void **state)
{
    static const double creases[] = { 0, 10, 30, 45, 60, 90, 120, 180 };
    ut_context *ctx = th_ctx();
    unsigned seed;
    size_t i, smoothed = 0;
    (void)state;
    for (seed = 1; seed <= 3; seed++) {
        grid g = seed == 3 ? sphere_grid(8, 12) : crumpled_grid(seed);
        for (i = 0; i < sizeof creases / sizeof creases[0]; i++) {
            ut_mesh *a = mesh_of(ctx, &g, false), *b = mesh_of(ctx, &g, false);
            assert_int_equal(ut__mesh_smooth(a, 0, creases[i], NULL), UT_OK);
            assert_int_equal(ut__mesh_smooth_plain(b, 0, creases[i]), UT_OK);
            assert_int_equal(a->n_normals, b->n_normals);
            assert_true((a->nrm_idx == NULL) == (b->nrm_idx == NULL));
            if (a->n_normals)
                assert_memory_equal(a->normals, b->normals, a->n_normals * sizeof *a->normals);
            if (a->nrm_idx)
                assert_memory_equal(a->nrm_idx, b->nrm_idx, 3 * a->n_tris * sizeof *a->nrm_idx);
            smoothed += a->n_normals > 0;
            ut_mesh_free(a);
            ut_mesh_free(b);
        }
        grid_free(&g);
    }
    assert_true(smoothed >= 20);              /* the comparison saw generated normals */
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_and_torus),
        cmocka_unit_test(test_cube_creases),
        cmocka_unit_test(test_weld),
        cmocka_unit_test(test_given_and_zero),
        cmocka_unit_test(test_crowded_vertex),
        cmocka_unit_test(test_loader_crease),
        cmocka_unit_test(test_render_smooth),
        cmocka_unit_test(test_render_needs),
        cmocka_unit_test(test_grouped_plain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
