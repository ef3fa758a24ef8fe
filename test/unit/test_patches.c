/* test/unit/test_patches.c: patch evaluation (Bernstein vs the matrix form S M G M^T T^T,
 * B-spline patches vs their Bezier conversion), limit normals at the teapot's poles, and the
 * adaptive tessellation of the teapot: error below tol against dense exact sampling, and
 * watertight (every mesh edge used twice except along the teapot's genuine open boundaries,
 * which are found from the patch data: patch sides no other patch shares). */
#include "helpers.h"
#include "geom/geom.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ut_scene *load_teapot(ut_context *ctx)
{
    ut_scene *sc = NULL;
    assert_int_equal(ut_scene_load(ctx, "scenes/teapot.bpt", &sc), UT_OK);
    assert_int_equal(sc->n_objects, 1);
    assert_int_equal(sc->objects[0].kind, UT__OBJ_PATCHES);
    return sc;
}

static void test_matrix_form(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_teapot(ctx);
    const ut__patch_set *ps = &sc->objects[0].patches;
    double worst = 0;
    size_t k;
    int i, j;
    (void)state;
    for (k = 0; k < ps->n; k++)
        for (i = 0; i <= 8; i++)
            for (j = 0; j <= 8; j++) {
                ut_vec3d a, b;
                ut__patch_eval(ps->cp + ps->first[k], 3, 3, i / 7.0, j / 9.0, &a, NULL, NULL);
                b = ut__patch_eval_matrix(ps->cp + ps->first[k], false, i / 7.0, j / 9.0);
                worst = fmax(worst, ut_v3d_length(ut_v3d_sub(a, b)));
            }
    printf("Bernstein vs matrix form, teapot: max |diff| %.3g\n", worst);
    assert_true(worst < 1e-13);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_bspline_patch(void **state)
{
    ut_vec3d g[16], bz[16];
    double worst = 0;
    int i, j;
    (void)state;
    for (i = 0; i < 16; i++)
        g[i] = ut_v3d(i % 4 + 0.3 * sin(i), i / 4 + 0.2 * cos(3 * i), 0.5 * sin(1.7 * i));
    ut__bspatch_to_bezier(g, bz);
    for (i = 0; i <= 10; i++)
        for (j = 0; j <= 10; j++) {
            ut_vec3d a = ut__patch_eval_matrix(g, true, i / 10.0, j / 10.0), b;
            ut__patch_eval(bz, 3, 3, i / 10.0, j / 10.0, &b, NULL, NULL);
            worst = fmax(worst, ut_v3d_length(ut_v3d_sub(a, b)));
        }
    assert_true(worst < 1e-13);
    /* a uniform B-spline patch with all 16 points equal is that point (partition of unity) */
    for (i = 0; i < 16; i++)
        g[i] = ut_v3d(2, -3, 5);
    {
        ut_vec3d a = ut__patch_eval_matrix(g, true, 0.37, 1.0);
        assert_true(ut_v3d_length(ut_v3d_sub(a, ut_v3d(2, -3, 5))) < 1e-14);
    }
}

/* Patches 21-24 and 29-32 (1-based) have a pole in their first row. */
static void test_pole_normals(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_teapot(ctx);
    const ut__patch_set *ps = &sc->objects[0].patches;
    static const int poles[] = { 21, 22, 23, 24, 29, 30, 31, 32 };
    size_t q;
    int j;
    (void)state;
    for (q = 0; q < sizeof poles / sizeof poles[0]; q++) {
        const ut_vec3d *cp = ps->cp + ps->first[poles[q] - 1];
        ut_vec3d n0 = ut__patch_normal(cp, 3, 3, 0, 0);
        /* the pole is one point: its normal must not depend on v, and lie along the axis z */
        assert_true(ut_v3d_length(ut_v3d_sub(cp[0], cp[3])) == 0);
        for (j = 0; j <= 16; j++) {
            ut_vec3d n = ut__patch_normal(cp, 3, 3, 0, j / 16.0), near;
            assert_true(isfinite(n.x) && isfinite(n.y) && isfinite(n.z));
            assert_true(fabs(ut_v3d_length(n) - 1) < 1e-12);
            assert_true(ut_v3d_dot(n, n0) > 1 - 1e-9);
            assert_true(fabs(fabs(n.z) - 1) < 1e-9);
            /* the limit: the regular normal just off the pole agrees */
            near = ut__patch_normal(cp, 3, 3, 1e-4, j / 16.0);
            assert_true(ut_v3d_dot(n, near) > 0.999);
        }
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- watertightness ---- */

typedef struct ekey { float a[3], b[3]; uint32_t t; } ekey;

static int cmp_key(const void *x, const void *y)
{
    return memcmp(x, y, 6 * sizeof(float));
}

static void put(float *d, ut_vec3f v)
{
    d[0] = v.x == 0 ? 0 : v.x;
    d[1] = v.y == 0 ? 0 : v.y;
    d[2] = v.z == 0 ? 0 : v.z;
}

static int side_of(ut_vec2d uv)
{
    return uv.x == 0 ? 0 : uv.x == 1 ? 1 : uv.y == 0 ? 2 : uv.y == 1 ? 3 : -1;
}

static bool on_side(ut_vec2d uv, int s)
{
    return s == 0 ? uv.x == 0 : s == 1 ? uv.x == 1 : s == 2 ? uv.y == 0 : uv.y == 1;
}

static void side_pts(const ut__patch_set *ps, size_t k, int s, ut_vec3d out[4])
{
    const ut_vec3d *cp = ps->cp + ps->first[k];
    int i;
    for (i = 0; i < 4; i++)
        out[i] = s == 0 ? cp[i] : s == 1 ? cp[12 + i] : s == 2 ? cp[4 * i] : cp[4 * i + 3];
}

static bool same_curve(const ut_vec3d a[4], const ut_vec3d b[4])
{
    int i, fw = 1, bw = 1;
    for (i = 0; i < 4; i++) {
        fw &= memcmp(&a[i], &b[i], sizeof a[i]) == 0;
        bw &= memcmp(&a[i], &b[3 - i], sizeof a[i]) == 0;
    }
    return fw || bw;
}

/* open[4k + s]: side s of patch k is shared by no other patch side (and is not a point). */
static void open_sides(const ut__patch_set *ps, bool *open, int *n_open)
{
    size_t k, l;
    int s, t;
    *n_open = 0;
    for (k = 0; k < ps->n; k++)
        for (s = 0; s < 4; s++) {
            ut_vec3d a[4], b[4];
            bool shared = false, point;
            side_pts(ps, k, s, a);
            point = !memcmp(&a[0], &a[1], sizeof a[0]) && !memcmp(&a[0], &a[2], sizeof a[0]) &&
                    !memcmp(&a[0], &a[3], sizeof a[0]);
            for (l = 0; l < ps->n && !shared; l++)
                for (t = 0; t < 4 && !shared; t++) {
                    if (l == k && t == s)
                        continue;
                    side_pts(ps, l, t, b);
                    shared = same_curve(a, b);
                }
            open[4 * k + s] = !shared && !point;
            *n_open += open[4 * k + s];
        }
}

/* Every edge is used exactly twice, except edges lying along an open side (used once). */
static void check_watertight(const ut__patch_set *ps, const ut__pmesh *m, size_t *boundary)
{
    ekey *keys = calloc(3 * m->n_t, sizeof *keys);
    bool *open = calloc(4 * ps->n, sizeof *open);
    size_t i, n = 0, bad = 0;
    int n_open;
    assert_non_null(keys);
    assert_non_null(open);
    open_sides(ps, open, &n_open);
    for (i = 0; i < m->n_t; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            ut_vec3f a = m->pos[m->tri[3 * i + k]], b = m->pos[m->tri[3 * i + (k + 1) % 3]];
            ekey *e = &keys[n++];
            put(e->a, a);
            put(e->b, b);
            if (memcmp(e->a, e->b, sizeof e->a) > 0) {
                put(e->a, b);
                put(e->b, a);
            }
            e->t = (uint32_t)(3 * i + k);
        }
    }
    qsort(keys, n, sizeof *keys, cmp_key);
    *boundary = 0;
    for (i = 0; i < n;) {
        size_t j = i;
        while (j < n && !cmp_key(&keys[i], &keys[j]))
            j++;
        if (j - i == 1) {
            /* a single use: both ends on one open side of the triangle's patch */
            uint32_t c = keys[i].t, v0 = m->tri[c], v1 = m->tri[c - c % 3 + (c % 3 + 1) % 3];
            int s = side_of(m->uv[v0]), s2;
            bool ok = false;
            for (s2 = 0; s2 < 4; s2++)
                ok |= on_side(m->uv[v0], s2) && on_side(m->uv[v1], s2) &&
                      open[4 * m->patch[v0] + s2];
            (void)s;
            if (!ok)
                bad++;
            (*boundary)++;
        } else if (j - i != 2) {
            bad++;
        }
        i = j;
    }
    if (bad)
        printf("watertight: %lu bad edges\n", (unsigned long)bad);
    assert_int_equal(bad, 0);
    free(keys);
    free(open);
}

static void test_teapot_adaptive(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_teapot(ctx);
    const ut__patch_set *ps = &sc->objects[0].patches;
    static const double tols[] = { 1e-1, 1e-2 };
    bool open[128];
    int n_open;
    size_t i;
    (void)state;
    open_sides(ps, open, &n_open);
    printf("teapot: %d open patch sides (rim top, lid edge, spout and handle ends)\n", n_open);
    assert_true(n_open > 0 && n_open < 40);
    for (i = 0; i < sizeof tols / sizeof tols[0]; i++) {
        ut__pmesh m;
        ut__tess_err e;
        size_t boundary;
        assert_int_equal(ut__pmesh_build(ctx, ps, 0, tols[i], false, &m), UT_OK);
        ut__pmesh_error(ps, &m, false, &e);
        check_watertight(ps, &m, &boundary);
        printf("tol %g: %lu triangles, max %.3g rms %.3g, normal %.3g deg, %lu open edges\n",
               tols[i], (unsigned long)m.n_t, e.max_dist, e.rms_dist, e.max_angle_deg,
               (unsigned long)boundary);
        assert_true(e.max_dist <= tols[i]);
        assert_true(e.max_dist > tols[i] / 20);      /* not wastefully fine */
        ut__pmesh_free(&m);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_teapot_uniform(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_teapot(ctx);
    const ut__patch_set *ps = &sc->objects[0].patches;
    ut__pmesh m;
    size_t boundary;
    (void)state;
    assert_int_equal(ut__pmesh_build(ctx, ps, 7, 0, false, &m), UT_OK);
    check_watertight(ps, &m, &boundary);
    /* 32 patches x 7 x 7 x 2, less the triangles at the 8 poles (7 each) */
    assert_int_equal(m.n_t, 32 * 7 * 7 * 2 - 8 * 7);
    ut__pmesh_free(&m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matrix_form),
        cmocka_unit_test(test_bspline_patch),
        cmocka_unit_test(test_pole_normals),
        cmocka_unit_test(test_teapot_adaptive),
        cmocka_unit_test(test_teapot_uniform),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
