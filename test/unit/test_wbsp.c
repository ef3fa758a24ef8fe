/* test/unit/test_wbsp.c: the world-space BSP tree (src/geom/wbsp.h) against a ray-casting
 * oracle in double: along every sample ray from the viewer, the piece drawn last among those
 * the ray hits is the nearest hit (within a tolerance), for interpenetrating, cyclically
 * overlapping, coplanar and random triangles, perspective and orthographic views from both
 * sides of the root's plane and from an eye exactly on it.  Pieces tile their source
 * triangles (areas add up) and their barycentric weights reproduce their corners; the
 * fewest-splits root rule avoids the splits the first polygon's plane would make. */
#include "helpers.h"
#include "geom/wbsp.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef double tri3[3][3];

static double rnd(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)((*s >> 11) & 0xFFFFFFFFUL) / 4294967296.0;
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Moller-Trumbore: the ray parameter of the hit strictly inside the triangle, or -1. */
static double hit(const double o[3], const double d[3], const double p[3][3])
{
    double e1[3], e2[3], pv[3], tv[3], qv[3], det, u, v, t;
    int j;
    for (j = 0; j < 3; j++) {
        e1[j] = p[1][j] - p[0][j];
        e2[j] = p[2][j] - p[0][j];
        tv[j] = o[j] - p[0][j];
    }
    cross(d, e2, pv);
    det = dot(e1, pv);
    if (fabs(det) < 1e-300)
        return -1;
    u = dot(tv, pv) / det;
    cross(tv, e1, qv);
    v = dot(d, qv) / det;
    t = dot(e2, qv) / det;
    if (u <= 1e-9 || v <= 1e-9 || u + v >= 1 - 1e-9 || t <= 0)
        return -1;
    return t;
}

static double area(const double p[3][3])
{
    double e1[3], e2[3], c[3];
    int j;
    for (j = 0; j < 3; j++) {
        e1[j] = p[1][j] - p[0][j];
        e2[j] = p[2][j] - p[0][j];
    }
    cross(e1, e2, c);
    return 0.5 * sqrt(dot(c, c));
}

/* Pieces tile their sources; weights reproduce corners. */
static void check_pieces(const ut__wbsp *b, const tri3 *t, size_t n)
{
    ut__wbsp_stats st;
    double *sum = calloc(n, sizeof *sum);
    size_t i;
    assert_non_null(sum);
    ut__wbsp_stats_get(b, &st);
    for (i = 0; i < st.pieces; i++) {
        const ut__wbsp_piece *q = ut__wbsp_piece_at(b, i);
        int k, j;
        assert_true(q->src < n);
        sum[q->src] += area(q->p);
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++) {
                double r = q->w[k][0] * t[q->src][0][j] + q->w[k][1] * t[q->src][1][j] +
                           q->w[k][2] * t[q->src][2][j];
                assert_true(fabs(r - q->p[k][j]) <= 1e-12 * (1 + fabs(r)));
            }
    }
    for (i = 0; i < n; i++)
        assert_true(fabs(sum[i] - area(t[i])) <= 1e-9 * (1 + area(t[i])));
    free(sum);
}

/* The oracle for one view: rays from the eye (or, ortho, along dir) through points of the
 * box [lo, hi]^3; returns the number of rays that hit something. */
static size_t check_view(const ut__wbsp *b, bool ortho, const double v[3], double lo,
                         double hi, unsigned long seed)
{
    ut_context *ctx = th_ctx();
    ut__wbsp_stats st;
    size_t *order, *rank, i, r, hits = 0;
    ut__wbsp_stats_get(b, &st);
    order = calloc(st.pieces + 1, sizeof *order);
    rank = calloc(st.pieces + 1, sizeof *rank);
    assert_non_null(order);
    assert_non_null(rank);
    assert_int_equal(ut__wbsp_order(ctx, b, ortho, v, order), UT_OK);
    for (i = 0; i < st.pieces; i++)
        rank[order[i]] = i + 1;
    for (i = 0; i < st.pieces; i++)
        assert_true(rank[i] > 0);          /* a permutation */
    for (r = 0; r < 600; r++) {
        double p[3], o[3], d[3], tmin = INFINITY, tlast = 0;
        size_t best = 0;
        int j;
        for (j = 0; j < 3; j++)
            p[j] = lo + (hi - lo) * rnd(&seed);
        for (j = 0; j < 3; j++) {
            d[j] = ortho ? v[j] : p[j] - v[j];
            o[j] = ortho ? p[j] - 100 * v[j] : v[j];
        }
        for (i = 0; i < st.pieces; i++) {
            const ut__wbsp_piece *q = ut__wbsp_piece_at(b, i);
            double t = hit(o, d, q->p);
            if (t < 0)
                continue;
            tmin = t < tmin ? t : tmin;
            if (rank[i] > best) {
                best = rank[i];
                tlast = t;
            }
        }
        if (!best)
            continue;
        hits++;
        assert_true(tlast <= tmin + 1e-9);
    }
    free(order);
    free(rank);
    ut_context_destroy(ctx);
    return hits;
}

static ut__wbsp *build(ut_context *ctx, const tri3 *t, size_t n)
{
    ut__wbsp *b = NULL;
    assert_int_equal(ut__wbsp_build(ctx, (const double (*)[3][3])t, n, &b), UT_OK);
    assert_non_null(b);
    check_pieces(b, t, n);
    return b;
}

/* Views around the box [-2, 2]^3: six eyes, four directions. */
static void check_views(const ut__wbsp *b)
{
    static const double eyes[][3] = { { 0, 0, 9 }, { 0, 0, -9 }, { 7, 3, 2 }, { -6, -5, 4 },
                                      { 1, 8, -3 }, { 0.3, -7, 0.2 } };
    static const double dirs[][3] = { { 0, 0, -1 }, { 0, 0, 1 }, { 1, -2, 0.5 }, { -1, 1, 3 } };
    size_t i, hits = 0;
    for (i = 0; i < sizeof eyes / sizeof eyes[0]; i++)
        hits += check_view(b, false, eyes[i], -2, 2, 17 + i);
    for (i = 0; i < sizeof dirs / sizeof dirs[0]; i++)
        hits += check_view(b, true, dirs[i], -2, 2, 91 + i);
    assert_true(hits > 500);               /* the oracle saw the geometry */
}

static void test_wbsp_random(void **state)
{
    enum { N = 100 };
    tri3 *t = malloc(N * sizeof *t);
    unsigned long s = 7;
    ut_context *ctx = th_ctx();
    ut__wbsp *b;
    ut__wbsp_stats st;
    size_t i;
    int k, j;
    (void)state;
    assert_non_null(t);
    for (i = 0; i < N; i++) {
        double c[3];
        for (j = 0; j < 3; j++)
            c[j] = -1.5 + 3 * rnd(&s);
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                t[i][k][j] = c[j] - 0.5 + rnd(&s);
    }
    b = build(ctx, (const tri3 *)t, N);
    ut__wbsp_stats_get(b, &st);
    assert_true(st.splits > 0);            /* they interpenetrate */
    assert_true(st.pieces >= N);
    check_views(b);
    ut__wbsp_free(ctx, b);
    ut_context_destroy(ctx);
    free(t);
}

/* Three bars each over the next (no order of the whole triangles is right), and a pair
 * piercing each other. */
static void test_wbsp_cyclic_piercing(void **state)
{
    static const tri3 t[] = {
        { { -1.5, -0.3, 0.0 }, { 1.5, -0.3, 0.6 }, { 1.5, 0.3, 0.6 } },
        { { 0.3, -1.5, 0.0 }, { 0.3, 1.5, 0.6 }, { -0.3, 1.5, 0.6 } },
        { { 1.2, 1.2, 0.0 }, { -1.2, -0.8, 0.6 }, { -0.8, -1.2, 0.6 } },
        { { -1, -1, -1.5 }, { 1, -1, -0.5 }, { 0, 1, -1.0 } },
        { { -1, 0, -0.5 }, { 1, 0, -1.5 }, { 0, 0.2, -1.8 } },
    };
    ut_context *ctx = th_ctx();
    ut__wbsp *b;
    (void)state;
    b = build(ctx, t, sizeof t / sizeof t[0]);
    check_views(b);
    ut__wbsp_free(ctx, b);
    ut_context_destroy(ctx);
}

/* The position (1-based) each source's last piece takes in the order for eye. */
static void last_drawn(ut_context *ctx, const ut__wbsp *b, const double eye[3], size_t *last,
                       size_t n_src)
{
    ut__wbsp_stats st;
    size_t order[64], i;
    ut__wbsp_stats_get(b, &st);
    assert_true(st.pieces <= 64);
    memset(last, 0, n_src * sizeof *last);
    assert_int_equal(ut__wbsp_order(ctx, b, false, eye, order), UT_OK);
    for (i = 0; i < st.pieces; i++) {
        uint32_t s = ut__wbsp_piece_at(b, order[i])->src;
        assert_true(s < n_src);
        last[s] = i + 1;
    }
}

/* Coplanar overlapping faces (both windings): the lowest-numbered is drawn last; the
 * nearer plane after the farther from either side. */
static void test_wbsp_coplanar(void **state)
{
    static const tri3 t[] = {
        { { -1, -1, 0 }, { 1, -1, 0 }, { 0, 1, 0 } },
        { { -1, 1, 0 }, { 0, -1, 0 }, { 1, 1, 0 } },
        { { -1, -1, 0.5 }, { 1, -1, 0.5 }, { 0, 1, 0.5 } },
        { { 1, -1, 0.5 }, { -1, -1, 0.5 }, { 0, 1, 0.5 } },
    };
    static const double up[3] = { 0.1, 0.2, 5 }, dn[3] = { 0.1, 0.2, -5 };
    ut_context *ctx = th_ctx();
    ut__wbsp *b = build(ctx, t, 4);
    ut__wbsp_stats st;
    size_t last[4];
    (void)state;
    ut__wbsp_stats_get(b, &st);
    assert_int_equal(st.splits, 0);
    last_drawn(ctx, b, up, last, 4);
    assert_true(last[0] > last[1] && last[2] > last[3]);
    assert_true(last[3] > last[0]);        /* z = 0.5 is nearer to z = 5 */
    last_drawn(ctx, b, dn, last, 4);
    assert_true(last[0] > last[1] && last[2] > last[3]);
    assert_true(last[1] > last[2]);        /* z = 0 is nearer to z = -5 */
    check_views(b);
    ut__wbsp_free(ctx, b);
    ut_context_destroy(ctx);
}

/* A first polygon whose plane (x = 0) would split all five others, which split nothing: the
 * root is the lowest-numbered of those (z = 1) and nothing is split.  Views from above and
 * below the root plane and from an eye exactly on it (z = 1, also on the plane of the last
 * piece drawn edge-on). */
static void test_wbsp_root_rule(void **state)
{
    tri3 t[6];
    static const double eyes[][3] = { { 2.5, 0.2, 1 }, { 3, 1, 1 }, { 0, 0, 9 }, { 0, 0, -9 },
                                      { 0.4, 0.1, 3 } };
    ut_context *ctx = th_ctx();
    ut__wbsp *b, *b2;
    ut__wbsp_stats st, st2;
    size_t i, hits = 0, o1[16], o2[16];
    int k;
    (void)state;
    t[0][0][0] = 0, t[0][0][1] = -1, t[0][0][2] = 0;
    t[0][1][0] = 0, t[0][1][1] = 1, t[0][1][2] = 0;
    t[0][2][0] = 0, t[0][2][1] = 0, t[0][2][2] = 0.5;
    for (k = 1; k < 6; k++) {
        double z = k;
        double c[3][3] = { { -1.5, -1, z }, { 1.5, -1, z }, { 0, 1.5, z } };
        memcpy(t[k], c, sizeof c);
    }
    b = build(ctx, (const tri3 *)t, 6);
    ut__wbsp_stats_get(b, &st);
    assert_int_equal(st.splits, 0);
    assert_int_equal(st.pieces, 6);
    assert_int_equal(st.nodes, 6);
    for (i = 0; i < sizeof eyes / sizeof eyes[0]; i++)
        hits += check_view(b, false, eyes[i], -2, 6, 5 + i);
    assert_true(hits > 200);
    /* deterministic: the same tree and order again */
    b2 = build(ctx, (const tri3 *)t, 6);
    ut__wbsp_stats_get(b2, &st2);
    assert_memory_equal(&st, &st2, sizeof st);
    assert_int_equal(ut__wbsp_order(ctx, b, false, eyes[2], o1), UT_OK);
    assert_int_equal(ut__wbsp_order(ctx, b2, false, eyes[2], o2), UT_OK);
    assert_memory_equal(o1, o2, st.pieces * sizeof *o1);
    ut__wbsp_free(ctx, b2);
    ut__wbsp_free(ctx, b);
    ut_context_destroy(ctx);
}

/* Degenerate and non-finite triangles are dropped; none at all is an empty tree. */
static void test_wbsp_degenerate(void **state)
{
    tri3 t[3] = { { { 0, 0, 0 }, { 1, 1, 1 }, { 2, 2, 2 } },
                  { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } },
                  { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 } } };
    ut_context *ctx = th_ctx();
    ut__wbsp *b;
    ut__wbsp_stats st;
    static const double eye[3] = { 0, 0, 1 };
    size_t order[4];
    (void)state;
    t[2][1][0] = NAN;
    assert_int_equal(ut__wbsp_build(ctx, (const double (*)[3][3])t, 3, &b), UT_OK);
    ut__wbsp_stats_get(b, &st);
    assert_int_equal(st.dropped, 2);
    assert_int_equal(st.pieces, 1);
    assert_int_equal(ut__wbsp_piece_at(b, 0)->src, 1);
    ut__wbsp_free(ctx, b);
    assert_int_equal(ut__wbsp_build(ctx, (const double (*)[3][3])t, 0, &b), UT_OK);
    ut__wbsp_stats_get(b, &st);
    assert_int_equal(st.pieces, 0);
    assert_int_equal(ut__wbsp_order(ctx, b, false, eye, order), UT_OK);
    ut__wbsp_free(ctx, b);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wbsp_random),
        cmocka_unit_test(test_wbsp_cyclic_piercing),
        cmocka_unit_test(test_wbsp_coplanar),
        cmocka_unit_test(test_wbsp_root_rule),
        cmocka_unit_test(test_wbsp_degenerate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
