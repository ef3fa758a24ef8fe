/* test/unit/test_bvh_build.c: the BVH builder (src/ray/bvh.c).  The tree does not depend on
 * the thread count (nodes, leaf order, 4-wide quads and leaf slots byte for byte at 1, 2
 * and 3 threads, on a scene large enough to be built in parallel subtrees); every node's
 * float box holds the double boxes of the primitives under it and the leaves hold each
 * primitive once; two far-apart clusters are split apart at the root (the SAH cut a hand
 * count gives), and two triangles whose boxes share a centroid are split when the SAH says
 * so; and closest hits through the BVH equal those of the exhaustive loop (t and
 * primitive) on rays through shared edges and vertices, along a grid line, and onto
 * degenerate and duplicated triangles; the walks with AVX box tests give what the SSE2 (or
 * plain C) ones give, ray by ray, with the same counts; the 4-wide collapse on the workers
 * gives the quads of one recursion; a context with no keep slot left still builds the same
 * tree, its scratch its own. */
#include "helpers.h"
#include "ray/ray.h"
#include "core/core.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A deterministic pseudo-random number in [0, 1). */
static double rnd(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

/* A scene of one mesh from n triangles' corners (9 floats each). */
static ut_scene *soup_scene(ut_context *ctx, const float *v, size_t n)
{
    ut_scene *sc = NULL;
    ut_mesh *mesh = NULL;
    ut_mesh_desc md;
    uint32_t *idx = malloc(3 * n * sizeof *idx);
    size_t i;
    assert_non_null(idx);
    for (i = 0; i < 3 * n; i++)
        idx[i] = (uint32_t)i;
    memset(&md, 0, sizeof md);
    md.n_positions = 3 * n;
    md.positions = (const ut_vec3f *)v;
    md.n_tris = n;
    md.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &md, &mesh), UT_OK);
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    assert_int_equal(ut_scene_add_mesh(sc, mesh, -1, NULL), UT_OK);
    ut_mesh_free(mesh);
    free(idx);
    return sc;
}

/* n triangles: small random ones in clusters, every 97th degenerate (a line), every 89th a
 * copy of the one before, and a 16 x 16 grid of unit squares (two triangles each, shared
 * edges) in the plane z = 0 at the start. */
static float *make_soup(size_t n, uint32_t seed)
{
    float *v = malloc(9 * n * sizeof *v);
    size_t i, g = 0;
    int x, y, k;
    assert_non_null(v);
    for (y = 0; y < 16 && g + 2 <= n; y++)
        for (x = 0; x < 16 && g + 2 <= n; x++, g += 2) {
            float q[12] = { (float)x, (float)y, 0, (float)x + 1, (float)y, 0,
                            (float)x + 1, (float)y + 1, 0, (float)x, (float)y + 1, 0 };
            static const int tri[6] = { 0, 1, 2, 0, 2, 3 };
            for (k = 0; k < 9; k++) {
                v[9 * g + k] = q[3 * tri[k / 3] + k % 3];
                v[9 * (g + 1) + k] = q[3 * tri[3 + k / 3] + k % 3];
            }
        }
    for (i = g; i < n; i++) {
        double c[3], r = 0.05 + 0.5 * rnd(&seed);
        int cl = (int)(rnd(&seed) * 7);
        for (k = 0; k < 3; k++)
            c[k] = 2.5 * cl + 20 * rnd(&seed) - 2 + (k == 2 ? 1 : 0);
        for (k = 0; k < 9; k++)
            v[9 * i + k] = (float)(c[k % 3] + r * (rnd(&seed) - 0.5));
        if (i % 97 == 0)
            for (k = 0; k < 3; k++)
                v[9 * i + 6 + k] = 0.5f * (v[9 * i + k] + v[9 * i + 3 + k]);
        if (i % 89 == 0 && i > g)
            memcpy(&v[9 * i], &v[9 * (i - 1)], 9 * sizeof *v);
    }
    return v;
}

/* A test's soup of n triangles (make_soup) in a scene on its own context. */
typedef struct soup {
    ut_context *ctx;
    float      *v;
    ut_scene   *sc;
    size_t      n;
} soup;

static soup soup_new(size_t n, uint32_t seed)
{
    soup so;
    so.ctx = th_ctx();
    so.n = n;
    so.v = make_soup(n, seed);
    so.sc = soup_scene(so.ctx, so.v, n);
    return so;
}

static void soup_free(soup *so)
{
    ut_scene_free(so->sc);
    free(so->v);
    ut_context_destroy(so->ctx);
}

static void test_build_independent_of_threads(void **state)
{
    soup so = soup_new(24000, 7);
    ut__rt rt[3];
    int th;
    (void)state;
    ut__test_switch(so.ctx, "kept-trees", false);   /* three builds, not one kept */
    for (th = 0; th < 3; th++)
        assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, th + 1, &rt[th]),
                         UT_OK);
    print_message("%lu nodes, %lu quads\n", (unsigned long)rt[0].n_nodes,
                  (unsigned long)rt[0].n_bvh4);
    for (th = 1; th < 3; th++) {
        assert_int_equal(rt[th].n_nodes, rt[0].n_nodes);
        assert_int_equal(rt[th].n_bvh4, rt[0].n_bvh4);
        assert_int_equal(rt[th].accel_bytes, rt[0].accel_bytes);
        assert_memory_equal(rt[th].nodes, rt[0].nodes, rt[0].n_nodes * sizeof *rt[0].nodes);
        assert_memory_equal(rt[th].order, rt[0].order, so.n * sizeof *rt[0].order);
        assert_memory_equal(rt[th].bvh4, rt[0].bvh4, rt[0].n_bvh4 * sizeof *rt[0].bvh4);
        assert_non_null(rt[th].leaf_f);
        assert_memory_equal(rt[th].leaf_f, rt[0].leaf_f, so.n * sizeof *rt[0].leaf_f);
    }
    for (th = 0; th < 3; th++)
        ut__rt_free(&rt[th]);
    soup_free(&so);
}

/* Node i's subtree: every primitive's double box inside the float box, leaf slots counted
 * into seen[]. */
static void check_subtree(const ut__rt *rt, size_t i, unsigned char *seen)
{
    const ut__bvh_node *nd = &rt->nodes[i];
    size_t a = 0, b = 0, j;
    int k;
    if (nd->count) {
        a = nd->start;
        b = a + nd->count;
        assert_true(b <= rt->n_prims);
    } else {
        assert_true(nd->start > i + 1 && nd->start < rt->n_nodes);
        check_subtree(rt, i + 1, seen);
        check_subtree(rt, nd->start, seen);
        return;
    }
    for (j = a; j < b; j++) {
        uint32_t p = rt->order[j];
        seen[p]++;
        for (k = 0; k < 3; k++) {
            assert_true((double)nd->lo[k] <= rt->box[p][k]);
            assert_true((double)nd->hi[k] >= rt->box[p][3 + k]);
        }
    }
}

static void test_boxes_hold_their_primitives(void **state)
{
    soup so = soup_new(12000, 11);
    size_t i;
    ut__rt rt;
    unsigned char *seen = calloc(so.n, 1);
    (void)state;
    assert_non_null(seen);
    assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, 2, &rt), UT_OK);
    check_subtree(&rt, 0, seen);
    for (i = 0; i < so.n; i++)
        assert_int_equal(seen[i], 1);
    ut__rt_free(&rt);
    free(seen);
    soup_free(&so);
}

/* The soup's tree at 2 threads (no kept tree) with test switch sw on (rt[0]) and off (rt[1]). */
static void build_switched(soup *so, const char *sw, ut__rt rt[2])
{
    int k;
    ut__test_switch(so->ctx, "kept-trees", false);
    for (k = 0; k < 2; k++) {
        ut__test_switch(so->ctx, sw, k == 0);
        assert_int_equal(ut__rt_build_threads(so->ctx, so->sc, 0, UT_ACCEL_BVH, 2, &rt[k]),
                         UT_OK);
    }
}

/* Ranges of 16384 references or more are binned in chunks on the workers: the 24000-triangle
 * soup's tree holds every primitive once, inside its boxes, and equals the tree binned in one
 * pass (test switch "chunked-bins" off) node for node. */
static void test_chunked_bins(void **state)
{
    soup so = soup_new(24000, 13);
    ut__rt rt[2];
    size_t i;
    unsigned char *seen = calloc(so.n, 1);
    int k;
    (void)state;
    assert_non_null(seen);
    build_switched(&so, "chunked-bins", rt);
    check_subtree(&rt[0], 0, seen);
    for (i = 0; i < so.n; i++)
        assert_int_equal(seen[i], 1);
    assert_int_equal(rt[1].n_nodes, rt[0].n_nodes);
    assert_memory_equal(rt[1].nodes, rt[0].nodes, rt[0].n_nodes * sizeof *rt[0].nodes);
    assert_memory_equal(rt[1].order, rt[0].order, so.n * sizeof *rt[0].order);
    for (k = 0; k < 2; k++)
        ut__rt_free(&rt[k]);
    free(seen);
    soup_free(&so);
}

/* The 4-wide collapse runs its subtrees on the workers and closes the gaps between them: the
 * 24000-triangle soup's quads (about 40000 binary nodes, so subtrees of at most 1024 nodes go
 * to the workers) equal byte for byte those of the collapse done in one recursion from the
 * root (test switch "parallel-quads" off), at 2 threads. */
static void test_parallel_quads(void **state)
{
    soup so = soup_new(24000, 17);
    ut__rt rt[2];
    int k;
    (void)state;
    build_switched(&so, "parallel-quads", rt);
    assert_true(rt[0].n_nodes > 8 * 1024);
    assert_int_equal(rt[1].n_bvh4, rt[0].n_bvh4);
    assert_int_equal(rt[1].cap_bvh4, rt[0].cap_bvh4);
    assert_memory_equal(rt[1].bvh4, rt[0].bvh4, rt[0].n_bvh4 * sizeof *rt[0].bvh4);
    for (k = 0; k < 2; k++)
        ut__rt_free(&rt[k]);
    soup_free(&so);
}

/* The build's scratch is a block the context keeps; with every keep slot held by other
 * tags it is the build's own: the same tree, and nothing of it left allocated. */
static const ut__keep_tag other_tags[UT__KEEP_SLOTS] = {
    { "t0" }, { "t1" }, { "t2" }, { "t3" }, { "t4" }, { "t5" }, { "t6" }, { "t7" },
    { "t8" }, { "t9" }, { "t10" }, { "t11" }, { "t12" }, { "t13" }, { "t14" }, { "t15" }
};

static void test_scratch_without_keep_slot(void **state)
{
    soup so = soup_new(3000, 19);
    ut__rt rt[2];
    ut_memory_info m0, m1;
    int k;
    (void)state;
    ut__test_switch(so.ctx, "kept-trees", false);
    assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, 2, &rt[0]), UT_OK);
    assert_non_null(ut__keep_find(so.ctx, "the BVH build's scratch"));
    ut__bvh_scratch_drop(so.ctx);
    assert_null(ut__keep_find(so.ctx, "the BVH build's scratch"));
    for (k = 0; k < UT__KEEP_SLOTS; k++)
        assert_non_null(ut__keep_arena(so.ctx, &other_tags[k], 64));
    assert_int_equal(ut_context_memory(so.ctx, &m0), UT_OK);
    assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, 2, &rt[1]), UT_OK);
    assert_null(ut__keep_find(so.ctx, "the BVH build's scratch"));
    assert_int_equal(rt[1].n_nodes, rt[0].n_nodes);
    assert_memory_equal(rt[1].nodes, rt[0].nodes, rt[0].n_nodes * sizeof *rt[0].nodes);
    assert_int_equal(rt[1].n_bvh4, rt[0].n_bvh4);
    assert_memory_equal(rt[1].bvh4, rt[0].bvh4, rt[0].n_bvh4 * sizeof *rt[0].bvh4);
    ut__rt_free(&rt[1]);
    assert_int_equal(ut_context_memory(so.ctx, &m1), UT_OK);
    assert_int_equal(m1.live, m0.live);
    ut__rt_free(&rt[0]);
    soup_free(&so);
}

/* Two clusters of 8 unit triangles, at x = 0 and x = 100: any cut that mixes them pays the
 * area of a box spanning both, so the root's children are the two clusters. */
static void test_far_clusters_split_at_root(void **state)
{
    ut_context *ctx = th_ctx();
    float v[16 * 9];
    ut_scene *sc;
    ut__rt rt;
    int i, k, side;
    (void)state;
    for (i = 0; i < 16; i++) {
        float x = (i < 8 ? 0.0f : 100.0f) + 0.1f * (float)(i % 8), y = (float)(i % 3);
        float t[9] = { x, y, 0, x + 1, y, 0, x, y + 1, 0.5f };
        memcpy(&v[9 * i], t, sizeof t);
    }
    sc = soup_scene(ctx, v, 16);
    assert_int_equal(ut__rt_build_threads(ctx, sc, 0, UT_ACCEL_BVH, 1, &rt), UT_OK);
    assert_int_equal(rt.nodes[0].count, 0);
    for (side = 0; side < 2; side++) {
        const ut__bvh_node *c = &rt.nodes[side ? rt.nodes[0].start : 1];
        bool far = c->lo[0] > 50;
        assert_true(far ? c->lo[0] >= 99 && c->hi[0] <= 102 : c->hi[0] <= 2);
        for (k = 0; k < 3; k++)
            assert_true(c->lo[k] <= c->hi[k]);
    }
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Two thin triangles crossing at the origin (one along x, one along y, 2 long and 0.02
 * wide): their boxes have the same centroid, so no centroid bin separates them, yet a split
 * costs 0.125 + (A_x + A_y) / A_root, about 0.145 (each box's area about 0.08 against 8),
 * below the 2 of one leaf: the root is split into the two triangles. */
static void test_crossed_pair_split(void **state)
{
    ut_context *ctx = th_ctx();
    const float v[18] = { -1, -0.01f, 0, 1, -0.01f, 0, 0, 0.01f, 0,
                          -0.01f, -1, 0, -0.01f, 1, 0, 0.01f, 0, 0 };
    ut_scene *sc;
    ut__rt rt;
    int side, along_x = 0;
    (void)state;
    sc = soup_scene(ctx, v, 2);
    assert_int_equal(ut__rt_build_threads(ctx, sc, 0, UT_ACCEL_BVH, 1, &rt), UT_OK);
    assert_int_equal(rt.n_nodes, 3);
    assert_int_equal(rt.nodes[0].count, 0);
    for (side = 0; side < 2; side++) {
        const ut__bvh_node *c = &rt.nodes[side ? rt.nodes[0].start : 1];
        double wx = (double)c->hi[0] - c->lo[0], wy = (double)c->hi[1] - c->lo[1];
        assert_int_equal(c->count, 1);
        assert_true((wx > 1.9 && wy < 0.1) || (wy > 1.9 && wx < 0.1));
        along_x += wx > 1.9;
    }
    assert_int_equal(along_x, 1);
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Closest hit by every primitive in turn (the reference). */
static void brute(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    uint32_t i;
    for (i = 0; i < tc->rt->n_prims; i++)
        ut__prim_hit(tc, i, r, h);
}

static void test_bvh_hits_equal_exhaustive(void **state)
{
    soup so = soup_new(3000, 3);
    ut__rt rt;
    ut__rcount cnt;
    ut__tctx tc;
    uint32_t seed = 5;
    int i, hits = 0;
    (void)state;
    assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, 2, &rt), UT_OK);
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rt;
    tc.cnt = &cnt;
    for (i = 0; i < 1500; i++) {
        ut__ray r;
        ut__hit a = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } }, b = a;
        double ox, oy;
        if (i < 289) {            /* straight down through the grid's vertices */
            ox = i % 17;
            oy = i / 17;
            r.o = ut__v3(ox, oy, 30);
            r.d = ut__v3(0, 0, -1);
        } else if (i < 500) {     /* through its edges, slanted */
            ox = (i % 16) + 0.5 * (i % 2);
            oy = (i / 16) % 16 + 0.5 * (1 - i % 2);
            r.o = ut__v3(ox - 3, oy + 2, 12);
            r.d = ut__v3(3, -2, -12);
        } else if (i < 600) {     /* grazing along the grid line y = 8 in its plane */
            r.o = ut__v3(-5, 8, 0);
            r.d = ut__v3(1, 0, 1e-3 * (i - 550));
        } else {                  /* random rays at the clusters, degenerate ones included */
            uint32_t t = (uint32_t)(rnd(&seed) * (double)so.n);
            const float *p = &so.v[9 * t];
            double w0 = rnd(&seed), w1 = rnd(&seed) * (1 - w0);
            double tx = p[0] + w0 * (p[3] - p[0]) + w1 * (p[6] - p[0]);
            double ty = p[1] + w0 * (p[4] - p[1]) + w1 * (p[7] - p[1]);
            double tz = p[2] + w0 * (p[5] - p[2]) + w1 * (p[8] - p[2]);
            r.o = ut__v3(40 * rnd(&seed) - 10, 40 * rnd(&seed) - 10, 40);
            r.d = ut__v3(tx - r.o.x, ty - r.o.y, tz - r.o.z);
        }
        r.tmin = 0;
        r.tmax = HUGE_VAL;
        ut__ray_setup(&r);
        ut__bvh_closest(&tc, &r, &a);
        brute(&tc, &r, &b);
        assert_int_equal(a.prim, b.prim);
        assert_true(a.t == b.t || (a.prim == UINT32_MAX && b.prim == UINT32_MAX));
        hits += a.prim != UINT32_MAX;
    }
    print_message("%d of 1500 rays hit\n", hits);
    assert_true(hits > 1000);
    ut__rt_free(&rt);
    soup_free(&so);
}

/* The walks with AVX box tests and the SSE2 (or plain C) ones: the same hits, distances,
 * occlusion and counts, ray by ray. */
static void test_avx_walk_equals_sse2(void **state)
{
    soup so = soup_new(3000, 9);
    ut__rt rt[2];
    ut__rcount cnt[2];
    ut__tctx tc[2];
    uint32_t seed = 17;
    int i, w;
    (void)state;
    if (!ut__bvh_avx_available())
        print_message("SKIP: the AVX walk: this CPU has no AVX (the SSE2 walk is checked "
                      "against the exhaustive loop above)\n");
    for (w = 0; w < 2; w++) {
        ut__test_switch(so.ctx, "avx-walk", w == 0);
        assert_int_equal(ut__rt_build_threads(so.ctx, so.sc, 0, UT_ACCEL_BVH, 1, &rt[w]), UT_OK);
        memset(&cnt[w], 0, sizeof cnt[w]);
        memset(&tc[w], 0, sizeof tc[w]);
        tc[w].rt = &rt[w];
        tc[w].cnt = &cnt[w];
    }
    ut__test_switch(so.ctx, "avx-walk", true);
    assert_true(rt[0].walk_avx == ut__bvh_avx_available());
    assert_false(rt[1].walk_avx);
    for (i = 0; i < 2000; i++) {
        ut__ray r;
        ut__hit h[2] = { { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } },
                         { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } } };
        bool any[2];
        const float *p = &so.v[9 * (size_t)(rnd(&seed) * (double)so.n)];
        r.o = ut__v3(30 * rnd(&seed) - 5, 30 * rnd(&seed) - 5, i % 2 ? 30 : 0.5);
        if (i % 2)                /* at a corner of a triangle (shared by its neighbours') */
            r.d = ut__v3(p[0] - r.o.x, p[1] - r.o.y, p[2] - r.o.z);
        else                      /* anywhere, some nearly parallel to the grid's plane */
            r.d = ut__v3(rnd(&seed) - 0.5, rnd(&seed) - 0.5, i % 3 ? -1 : 1e-9 * (i % 5));
        r.tmin = 0;
        r.tmax = i % 4 ? HUGE_VAL : 10 * rnd(&seed);
        ut__ray_setup(&r);
        for (w = 0; w < 2; w++) {
            ut__bvh_closest(&tc[w], &r, &h[w]);
            any[w] = ut__bvh_any(&tc[w], &r);
        }
        assert_int_equal(h[0].prim, h[1].prim);
        assert_true(h[0].t == h[1].t || h[0].prim == UINT32_MAX);
        assert_int_equal(any[0], any[1]);
    }
    assert_int_equal(cnt[0].node_tests, cnt[1].node_tests);
    assert_int_equal(cnt[0].tests[UT__PRIM_TRI], cnt[1].tests[UT__PRIM_TRI]);
    print_message("%lu node tests, %lu triangle tests\n", (unsigned long)cnt[0].node_tests,
                  (unsigned long)cnt[0].tests[UT__PRIM_TRI]);
    for (w = 0; w < 2; w++)
        ut__rt_free(&rt[w]);
    soup_free(&so);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_independent_of_threads),
        cmocka_unit_test(test_boxes_hold_their_primitives),
        cmocka_unit_test(test_chunked_bins),
        cmocka_unit_test(test_parallel_quads),
        cmocka_unit_test(test_scratch_without_keep_slot),
        cmocka_unit_test(test_far_clusters_split_at_root),
        cmocka_unit_test(test_crossed_pair_split),
        cmocka_unit_test(test_bvh_hits_equal_exhaustive),
        cmocka_unit_test(test_avx_walk_equals_sse2),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
