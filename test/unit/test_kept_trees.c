/* test/unit/test_kept_trees.c: the world BSP and the BVH kept on the context across renders
 * (src/geom/wbsp_keep.c, src/ray/bvh_keep.c).  Oracle: a fresh context rendering the same
 * frame (nothing kept), compared byte for byte; the stats say whether the tree was built or
 * taken.  A moving camera over still geometry takes the tree, moved geometry builds it, the
 * test switch "kept-trees" off builds every time, a borrowed BVH outlives its replacement,
 * and a render that only fits in the budget without the kept tree still runs. */
#include "helpers.h"
#include "core/core.h"
#include "geom/wbsp.h"
#include "ray/ray.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 40
#define H 32

/* Two quadrilaterals through each other, a triangle through both (centre x2, half size
 * r2) and a row of small triangles behind them; the camera at (ex, ey, 6); the light colour
 * lc. */
static void scene_text(char *buf, size_t cap, double ex, double ey, double x2, double r2,
                       double lc)
{
    int n = snprintf(buf, cap,
                     "v\nfrom %g %g 6\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\n"
                     "resolution %d %d\nb 0.1 0.1 0.1\nl 3 4 5 %g %g %g\n"
                     "f 0.9 0.5 0.2 0.7 0.3 20 0 1\n"
                     "p 4\n-2 -1.5 -0.4\n2 -1.5 0.3\n2 1.5 0.3\n-2 1.5 -0.4\n"
                     "p 4\n-1.5 -1 0.8\n1.5 -1 -0.8\n1.5 1 -0.8\n-1.5 1 0.8\n"
                     "f 0.2 0.6 0.9 0.8 0 1 0 1\n"
                     "p 3\n%g %g -1\n%g %g 1\n%g %g 0\n",
                     ex, ey, W, H, lc, lc, lc, x2 - r2, -r2, x2 + r2, -r2, x2, r2);
    int i;
    for (i = 0; i < 8 && n > 0 && (size_t)n < cap; i++)
        n += snprintf(buf + n, cap - (size_t)n, "p 3\n%g -1.6 -1.5\n%g -1.6 -1.5\n%g 1.4 -1\n",
                      -2 + 0.5 * i, -1.6 + 0.5 * i, -1.8 + 0.5 * i);
}

typedef struct shot {
    ut_image       *img;
    ut_render_stats rs;
} shot;

static shot render_text(ut_context *ctx, const char *text, const ut_render_opts *o)
{
    shot s;
    ut_scene *sc = th_load_ok(ctx, "k.nff", text);
    ut_render_opts oo = *o;
    oo.width = W;
    oo.height = H;
    s.img = th_image(ctx, W, H, UT_PIXEL_FORMAT_RGBA8);
    assert_int_equal(ut_render(ctx, sc, &oo, s.img, &s.rs), UT_OK);
    ut_scene_free(sc);
    return s;
}

static bool same_pixels(ut_image *a, ut_image *b)
{
    return !memcmp(ut_image_data(a), ut_image_data(b), (size_t)W * H * 4);
}

/* The frame text rendered on a fresh context equals shot s. */
static void assert_fresh_equal(const char *text, const ut_render_opts *o, shot *s)
{
    ut_context *ctx = th_ctx();
    shot f = render_text(ctx, text, o);
    assert_true(same_pixels(f.img, s->img));
    ut_image_free(f.img);
    ut_context_destroy(ctx);
}

static ut_render_opts bsp_opts(void)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    o.raster.visibility = UT_VISIBILITY_BSP;
    o.raster.bsp_space = UT_BSP_SPACE_WORLD;
    return o;
}

static ut_render_opts ray_opts(void)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.ray.accel = UT_ACCEL_BVH;
    return o;
}

/* Frames 0, 1: the camera moves (and the light's colour), frame 2: one triangle moves, frame
 * 3: it grows.  With kept trees: 0 builds, 1 takes, 2 and 3 build; every frame equals a
 * fresh context's.  With the switch off: every frame builds, the same images. */
static void run_frames(const ut_render_opts *o, bool bsp)
{
    static const double cam[4][2] = { { 0, 0 }, { 1.5, 0.8 }, { 1.5, 0.8 }, { 1.5, 0.8 } };
    static const double x2[4] = { -0.8, -0.8, -0.5, -0.5 }, r2[4] = { 0.6, 0.6, 0.6, 0.7 };
    int kept;
    for (kept = 1; kept >= 0; kept--) {
        ut_context *ctx = th_ctx();
        shot s[4];
        int i;
        if (!kept)
            ut__test_switch(ctx, "kept-trees", false);
        for (i = 0; i < 4; i++) {
            char text[1024];
            bool take = kept && i == 1;
            scene_text(text, sizeof text, cam[i][0], cam[i][1], x2[i], r2[i], i ? 0.8 : 1);
            s[i] = render_text(ctx, text, o);
            if (bsp) {
                assert_int_equal(s[i].rs.raster.bsp_world_reused, take);
                assert_int_equal(s[i].rs.raster.bsp_world_builds, !take);
                assert_true(s[i].rs.raster.bsp_nodes > 0 && s[i].rs.raster.order_splits > 0);
            } else {
                assert_int_equal(s[i].rs.ray.accel_reused, take);
            }
            assert_fresh_equal(text, o, &s[i]);
        }
        /* the oracle can tell the frames apart: each moved something on screen */
        for (i = 1; i < 4; i++)
            assert_false(same_pixels(s[i - 1].img, s[i].img));
        assert_int_equal(s[1].rs.raster.bsp_nodes, s[0].rs.raster.bsp_nodes);
        for (i = 0; i < 4; i++)
            ut_image_free(s[i].img);
        assert_true(kept ? (bsp ? ut__wbsp_kept_bytes(ctx) : ut__bvh_kept_bytes(ctx)) > 0
                         : ut__wbsp_kept_bytes(ctx) + ut__bvh_kept_bytes(ctx) == 0);
        ut_context_destroy(ctx);
    }
}

static void test_bsp_frames(void **state)
{
    ut_render_opts o = bsp_opts();
    (void)state;
    run_frames(&o, true);
}

static void test_bvh_frames(void **state)
{
    ut_render_opts o = ray_opts();
    (void)state;
    run_frames(&o, false);
}

/* Two traceable scenes borrow one kept BVH; a third scene replaces it while they hold it;
 * each still walks its own tree, and once all are freed and the keep dropped, the context
 * holds no more bytes than before. */
static void test_bvh_borrowed(void **state)
{
    ut_context *ctx = th_ctx();
    char ta[1024], tb[1024];
    ut_scene *a, *b;
    ut__rt rt[3];
    ut_memory_info m0, m1;
    (void)state;
    scene_text(ta, sizeof ta, 0, 0, -0.8, 0.6, 1);
    scene_text(tb, sizeof tb, 0, 0, -0.5, 0.6, 1);
    a = th_load_ok(ctx, "a.nff", ta);
    b = th_load_ok(ctx, "b.nff", tb);
    assert_int_equal(ut_context_memory(ctx, &m0), UT_OK);
    assert_int_equal(ut__rt_build(ctx, a, 4, UT_ACCEL_BVH, &rt[0]), UT_OK);
    assert_int_equal(ut__rt_build(ctx, a, 4, UT_ACCEL_BVH, &rt[1]), UT_OK);
    assert_int_equal(ut__rt_build(ctx, b, 4, UT_ACCEL_BVH, &rt[2]), UT_OK);
    assert_false(rt[0].accel_reused);
    assert_true(rt[1].accel_reused);
    assert_false(rt[2].accel_reused);
    assert_ptr_equal(rt[1].nodes, rt[0].nodes);
    assert_ptr_not_equal(rt[2].nodes, rt[0].nodes);
    assert_true(rt[0].n_nodes > 0);
    ut__rt_free(&rt[0]);                 /* rt[1] still reads the replaced tree */
    {
        ut__rt fresh;
        ut__test_switch(ctx, "kept-trees", false);
        assert_int_equal(ut__rt_build(ctx, a, 4, UT_ACCEL_BVH, &fresh), UT_OK);
        ut__test_switch(ctx, "kept-trees", true);
        assert_int_equal(fresh.n_nodes, rt[1].n_nodes);
        assert_memory_equal(fresh.nodes, rt[1].nodes, fresh.n_nodes * sizeof *fresh.nodes);
        assert_memory_equal(fresh.order, rt[1].order, fresh.n_prims * sizeof *fresh.order);
        assert_int_equal(fresh.n_bvh4, rt[1].n_bvh4);
        assert_memory_equal(fresh.bvh4, rt[1].bvh4, fresh.n_bvh4 * sizeof *fresh.bvh4);
        ut__rt_free(&fresh);
    }
    ut__rt_free(&rt[1]);
    ut__rt_free(&rt[2]);
    ut__bvh_kept_drop(ctx);
    assert_int_equal(ut_context_memory(ctx, &m1), UT_OK);
    assert_int_equal(m1.live, m0.live);
    ut_scene_free(a);
    ut_scene_free(b);
    ut_context_destroy(ctx);
}

/* One context's run: scenes x (a BSP frame) and y (a larger Z-buffer frame) loaded, then
 * the frames asked for; the peak bytes, the kept BSP's bytes after x and after y, and y's
 * pixels (malloc'd; NULL when y is not rendered). */
typedef struct budget_run {
    size_t         peak, kept_x, kept_y;
    unsigned char *y_px;
    double         last;             /* y's last progress fraction */
    bool           fell;             /* y's progress fractions ever fell */
} budget_run;

static bool on_progress(void *user, double f)
{
    budget_run *r = user;
    r->fell |= f < r->last;
    r->last = f;
    return true;
}

static budget_run run_budget(size_t budget, bool render_x, bool render_y, int wy)
{
    char tx[1024];
    ut_context_desc d;
    ut_context *ctx;
    ut_scene *x, *y;
    ut_render_opts ox = bsp_opts(), oy;
    ut_memory_info m;
    budget_run r;
    memset(&d, 0, sizeof d);
    memset(&r, 0, sizeof r);
    d.threads = 1;
    d.max_memory = budget;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    scene_text(tx, sizeof tx, 0, 0, -0.8, 0.6, 1);
    x = th_load_ok(ctx, "x.nff", tx);
    y = th_load_ok(ctx, "y.nff", tx);
    memset(&oy, 0, sizeof oy);
    oy.width = oy.height = wy;
    oy.progress.fn = on_progress;
    oy.progress.user = &r;
    ox.width = W;
    ox.height = H;
    if (render_x) {
        ut_image *img = th_image(ctx, W, H, UT_PIXEL_FORMAT_RGBA8);
        assert_int_equal(ut_render(ctx, x, &ox, img, NULL), UT_OK);
        ut_image_free(img);
    }
    r.kept_x = ut__wbsp_kept_bytes(ctx);
    if (render_y) {
        ut_image *img = th_image(ctx, wy, wy, UT_PIXEL_FORMAT_RGBA8);
        size_t n = (size_t)wy * wy * 4;
        assert_int_equal(ut_render(ctx, y, &oy, img, NULL), UT_OK);
        r.y_px = malloc(n);
        assert_non_null(r.y_px);
        memcpy(r.y_px, ut_image_data(img), n);
        ut_image_free(img);
    }
    r.kept_y = ut__wbsp_kept_bytes(ctx);
    assert_int_equal(ut_context_memory(ctx, &m), UT_OK);
    r.peak = m.peak;
    ut_scene_free(x);
    ut_scene_free(y);
    ut_context_destroy(ctx);
    return r;
}

/* The budget leaves room for y's render (a 160 x 160 Z-buffer frame, the larger peak) or for
 * x's kept tree beside it, not both: y runs (again, without the tree) and equals y on a
 * context that never kept one. */
static void test_budget_drops_kept(void **state)
{
    budget_run fy, fx, t;
    size_t budget;
    (void)state;
    fy = run_budget((size_t)-1, false, true, 160);
    fx = run_budget((size_t)-1, true, false, 160);
    print_message("peak y %lu, peak x %lu, kept %lu bytes\n", (unsigned long)fy.peak,
                  (unsigned long)fx.peak, (unsigned long)fx.kept_x);
    assert_true(fx.kept_x > 0);
    assert_true(fy.peak > fx.peak);
    budget = fy.peak + fx.kept_x / 2;
    t = run_budget(budget, true, true, 160);
    assert_true(t.kept_x > 0);
    assert_int_equal(t.kept_y, 0);       /* dropped for y's render */
    assert_memory_equal(t.y_px, fy.y_px, (size_t)160 * 160 * 4);
    assert_false(t.fell);                /* rising across both runs, ending at 1 */
    assert_true(t.last == 1);
    free(t.y_px);
    free(fy.y_px);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bsp_frames),
        cmocka_unit_test(test_bvh_frames),
        cmocka_unit_test(test_bvh_borrowed),
        cmocka_unit_test(test_budget_drops_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
