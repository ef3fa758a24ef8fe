/* test/unit/test_hw.c: the hardware models (src/hw, docs/hardware.md).  Oracles: the seed
 * figures within stated tolerances, and exact counts derived by hand from the timing tables
 * for scenes whose spans are known (one triangle covering the whole screen: one span of W
 * pixels per row). */
#include "helpers.h"
#include "raster/raster.h"
#include "hw/hw.h"
#include <math.h>
#include <string.h>

/* The figure of machine m whose label starts with what; fails the test if there is none. */
static ut_hw_figure figure(const char *m, const char *what)
{
    ut_hw_figures f;
    ut_hw_vram_desc vd = { 1280, 1024, 32, 60 };
    size_t i;
    assert_int_equal(ut_hw_model_figures(m, &vd, &f), UT_OK);
    for (i = 0; i < f.n; i++)
        if (!strncmp(f.f[i].what, what, strlen(what)))
            return f.f[i];
    fail_msg("no figure '%s' in %s", what, m);
    return f.f[0];
}

static void near_rel(double got, double want, double tol)
{
    if (fabs(got - want) > tol * fabs(want))
        fail_msg("%g is not within %g%% of %g", got, tol * 100, want);
}

/* Seed figures from the models: TMS34020 block fill 160 M (peak exact, screen clear within
 * 3 %), PIXBLT 18 M within 2 %; VRAM 12.7 ns within 0.5 %; SGI 100K quads/s within 5 %; i860
 * 500K transforms/s within 10 % (464K: 28 FLOPs at 13 MFLOPS) and 50K triangles/s within 5 %. */
static void test_seed_figures(void **state)
{
    ut_hw_figures f;
    (void)state;
    near_rel(figure("tms34020", "VFILL block-write fill, 8 bpp, peak").model, 160, 1e-9);
    near_rel(figure("tms34020", "VFILL 640x480x8 screen clear").model, 160, 0.03);
    near_rel(figure("tms34020", "PIXBLT 640x480x8").model, 18, 0.02);
    near_rel(figure("vram", "access time a refresh needs").model, 12.7, 0.005);
    near_rel(figure("sgi-gtx", "Gouraud Z-buffered lit 100-pixel quads").model, 1e5, 0.05);
    near_rel(figure("i860", "vector transformations").model, 5e5, 0.10);
    near_rel(figure("i860", "Gouraud Z-buffered 100-pixel triangles").model, 5e4, 0.05);
    /* the DRAM cycle sits in the seed's 100-200 ns range */
    assert_true(ut_hw_figure_rel_diff(&(ut_hw_figure){ "", "", 150, 100, 200 }) == 0);
    near_rel(ut_hw_figure_rel_diff(&(ut_hw_figure){ "", "", 220, 100, 200 }), 0.1, 1e-9);
    assert_int_equal(ut_hw_model_figures("vax", NULL, &f), UT_ERR_ARG);
    assert_int_equal(ut_hw_model_figures("vram", &(ut_hw_vram_desc){ 0, 0, 64, 0 }, &f),
                     UT_ERR_RANGE);
}

/* By hand from ut__tms: a VFILL row of W px at 8 bpp is 1 + ceil(W / 16) states; PIXBLT 9
 * states per 16 px (4 long words read in 5 states, written in 4). */
static void test_tms_formulas(void **state)
{
    (void)state;
    assert_int_equal(ut__tms_vfill_states(640, 480, 8), 6 + 480 * (1 + 40));
    assert_int_equal(ut__tms_vfill_states(640, 480, 16), 6 + 480 * (1 + 80));
    assert_int_equal(ut__tms_fill_states(640, 1, 8), 6 + 1 + 160);
    assert_int_equal(ut__tms_pixblt_states(640, 2, 8), 7 + 2 * 40 * 9);
}

#define SW 64
#define SH 32

/* One triangle (0,0) (2w,0) (0,2h) covers every pixel centre of the w x h screen. */
static void screen_tri(ut__rtri *t, int w, int h)
{
    memset(t, 0, sizeof *t);
    t->v[1].x = (float)(2 * w);
    t->v[2].y = (float)(2 * h);
    t->v[0].inv_w = t->v[1].inv_w = t->v[2].inv_w = 1;
    t->v[0].a[0] = t->v[1].a[0] = 1;      /* a colour ramp for the shaded case */
    t->rgba[0] = t->rgba[3] = 1;
}

static void run_model(ut_hw hw, ut_fb_format fb, bool shaded, bool zbuf, const ut__rtri *t,
                      size_t n, int w, int h, ut_hw_report *r)
{
    ut_context *ctx = th_ctx();
    ut__raster_desc d;
    ut__raster_counts rc;
    ut__hw_run *run = NULL;
    ut_render_opts o;
    float *img = test_calloc((size_t)w * (size_t)h, 4 * sizeof(float));
    assert_non_null(img);
    memset(&d, 0, sizeof d);
    memset(&o, 0, sizeof o);
    d.w = w; d.h = h; d.ss = 1; d.threads = 2; d.depth_test = zbuf;
    if (shaded) {
        d.n_attr = 3;
        d.color_attr = true;
    }
    o.fb.hw = hw;
    o.fb.format = fb;
    assert_int_equal(ut__hw_begin(ctx, o.fb.hw, o.fb.format, &d, &run), UT_OK);
    assert_non_null(run);
    assert_int_equal(ut__raster_draw(ctx, &d, t, n, NULL, 0, img, &rc), UT_OK);
    ut__hw_end(run, t, n, &rc, 0, r);
    ut__hw_free(run);
    test_free(img);
    ut_context_destroy(ctx);
}

/* Full-screen flat triangle, 64 x 32, 8 bpp, no Z: the clear is 32 rows of 4 block writes
 * (6 + 32 * 5 states); each of the 32 spans is one VFILL of 4 block writes (span 10 + VFILL 6
 * + burst 1 + 4 states); the colour register is loaded once per 16-row band (2 x 3 states);
 * triangle setup 100.  Gouraud: 2048 DRAV pixels of 5 states, block writes only in the clear. */
static void test_tms_full_screen(void **state)
{
    ut__rtri t;
    ut_hw_report r;
    (void)state;
    screen_tri(&t, SW, SH);
    run_model(UT_HW_TMS34020, UT_FB_FORMAT_RGBA8, false, false, &t, 1, SW, SH, &r);
    assert_string_equal(r.machine, "tms34020");
    assert_int_equal(r.bpp, 8);
    assert_int_equal(r.spans, SH);
    assert_int_equal(r.flat_spans, SH);
    assert_int_equal(r.block_writes, 32 * 4 + 32 * 4);
    assert_int_equal(r.pixel_writes, 0);
    assert_int_equal(r.color_loads, 2);
    assert_int_equal(r.clear_states, 6 + 32 * 5);
    assert_int_equal(r.states, 166 + 100 + 32 * 21 + 2 * 3);
    near_rel(r.time_ms, 944 * 100e-6, 1e-9);
    assert_int_equal(r.pixels, SW * SH);
    /* 16 bpp (5-5-5): 8 pixels per block write */
    run_model(UT_HW_TMS34020, UT_FB_FORMAT_RGB555, false, false, &t, 1, SW, SH, &r);
    assert_int_equal(r.bpp, 16);
    assert_int_equal(r.block_writes, 32 * 8 + 32 * 8);
    /* Gouraud: per-pixel writes */
    run_model(UT_HW_TMS34020, UT_FB_FORMAT_RGBA8, true, false, &t, 1, SW, SH, &r);
    assert_int_equal(r.flat_spans, 0);
    assert_int_equal(r.pixel_writes, SW * SH);
    assert_int_equal(r.block_writes, 32 * 4);
    assert_int_equal(r.states, 166 + 100 + 32 * (10 + 64 * 5));
}

/* SGI: a full-screen quad (here one covering triangle) gives every engine W * H / 20 pixels;
 * the interleave really split the work (engine_samples from the rasterizer agree). */
static void test_sgi_full_screen(void **state)
{
    ut__rtri t;
    ut_hw_report r;
    int e;
    (void)state;
    screen_tri(&t, 100, 60);
    run_model(UT_HW_SGI_GTX, UT_FB_FORMAT_RGBA8, true, true, &t, 1, 100, 60, &r);
    assert_string_equal(r.machine, "sgi-gtx");
    assert_int_equal(r.engines, 20);
    for (e = 0; e < 20; e++)
        assert_int_equal(r.engine_pixels[e], 100 * 60 / 20);
    near_rel(r.imbalance, 1.0, 1e-12);
    assert_true(r.time_ms > 0);
}

/* Thin triangles: 60 slivers 1 px wide, 30-90 px long, at angles from 0 to 177 degrees in
 * 3-degree steps, over a 320 x 240 screen.  A near-horizontal sliver falls on one or two
 * scanline engines (y mod 20) but spreads over 5-10 engines of the 4 x 5 pattern, which owns
 * every 5th column and every 4th row.  Measured (frame level, max / mean of the engines'
 * covered pixels): 4x5 1.125, scanline 1.359, 16x16 tiles 1.482. */
static void test_sgi_thin_triangles(void **state)
{
    static ut__rtri t[60];
    ut_hw_report r;
    int i;
    (void)state;
    memset(t, 0, sizeof t);
    for (i = 0; i < 60; i++) {
        double a = i * 3.0 * 3.14159265358979 / 180, len = 30 + (i * 37) % 61;
        double cx = 40 + (i * 53) % 240, cy = 30 + (i * 29) % 180;
        double dx = cos(a) * len / 2, dy = sin(a) * len / 2, nx = -sin(a) * 0.5,
               ny = cos(a) * 0.5;
        t[i].v[0].x = (float)(cx - dx - nx); t[i].v[0].y = (float)(cy - dy - ny);
        t[i].v[1].x = (float)(cx + dx - nx); t[i].v[1].y = (float)(cy + dy - ny);
        t[i].v[2].x = (float)(cx + dx + nx); t[i].v[2].y = (float)(cy + dy + ny);
        t[i].v[0].inv_w = t[i].v[1].inv_w = t[i].v[2].inv_w = 1;
        t[i].rgba[3] = 1;
    }
    run_model(UT_HW_SGI_GTX, UT_FB_FORMAT_RGBA8, false, true, t, 60, 320, 240, &r);
    print_message("thin triangles: imbalance 4x5 %.3f, scanline %.3f, tiles %.3f\n",
                  r.imbalance, r.imbalance_scanline, r.imbalance_tiles);
    assert_true(r.pixels > 1000);
    assert_true(r.imbalance < r.imbalance_scanline);
    assert_true(r.imbalance < r.imbalance_tiles);
}

/* i860 op counts for known spans (8 px per colour word at 8 bpp, 4 Z per word):
 * 0..15 Gouraud Z: 2 colour words, 4 Z words: faddp 4, form 2, faddz 8, fzchks 4 -> FP 18;
 * core pst.d 2 + Z load/store 8 + loop 4 = 14; clocks 24 + 18.  Misaligned 3..10: colour
 * words 2, Z words 0..2 = 3.  Flat 16 bpp no Z 0..15: 4 stores + 4 loop = 8 core. */
static void test_i860_spans(void **state)
{
    ut__hw_counts c;
    (void)state;
    memset(&c, 0, sizeof c);
    assert_int_equal(ut__i860_span_clocks(0, 15, 8, true, false, &c), 24 + 18);
    assert_int_equal(c.pixel_ops, 4 + 2 + 2);
    assert_int_equal(c.z_ops, 12);
    assert_int_equal(c.mem_cycles, 2 + 8);
    memset(&c, 0, sizeof c);
    assert_int_equal(ut__i860_span_clocks(3, 10, 8, true, false, &c), 24 + (4 + 2 + 9));
    assert_int_equal(c.z_ops, 9);
    memset(&c, 0, sizeof c);
    assert_int_equal(ut__i860_span_clocks(0, 15, 16, false, true, &c), 24 + 8);
    assert_int_equal(c.pixel_ops, 4);
    assert_int_equal(c.z_ops, 0);
    assert_int_equal(ut__geom_vertex_flops(0), 28 + 6 + 8);
    assert_int_equal(ut__geom_vertex_flops(2), 28 + 6 + 8 + 15 + 80);
}

/* The i860 frame report of the full-screen flat triangle at 8 bpp without Z: 32 spans of 8
 * colour words: 32 * (24 + 16) clocks + (3 * 42 + 47) FLOPs at 13 MFLOPS (532 clocks). */
static void test_i860_full_screen(void **state)
{
    ut__rtri t;
    ut_hw_report r;
    (void)state;
    screen_tri(&t, SW, SH);
    run_model(UT_HW_I860, UT_FB_FORMAT_RGBA8, false, false, &t, 1, SW, SH, &r);
    assert_string_equal(r.machine, "i860");
    assert_int_equal(r.flops, 3 * 42 + 47);
    assert_int_equal(r.vertices, 3);
    assert_int_equal(r.pixel_ops, 32 * 8);
    assert_int_equal(r.states, 32 * (24 + 16) + 532);
}

/* Through ut_render: --hw fills stats.hw; --hw none leaves it empty. */
static void test_render_report(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_stats st;
    char buf[4096];
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/cube.utah", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 64, 48, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .fb.hw = UT_HW_SGI_GTX }, img, &st),
                     UT_OK);
    assert_string_equal(st.hw.machine, "sgi-gtx");
    assert_int_equal(st.hw.pixels, st.raster.depth_tests);
    assert_true(ut_hw_report_json(&st.hw, buf, sizeof buf) < sizeof buf);
    assert_non_null(strstr(buf, "\"engine_pixels\":["));
    assert_true(ut_hw_report_text(&st.hw, buf, sizeof buf) > 0);
    assert_non_null(strstr(buf, "imbalance"));
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .fb.hw = UT_HW_TMS34020 }, img, &st),
                     UT_OK);
    assert_string_equal(st.hw.machine, "tms34020");
    assert_true(st.hw.block_writes > 0);
    assert_int_equal(ut_render(ctx, sc, NULL, img, &st), UT_OK);
    assert_null(st.hw.machine);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seed_figures),
        cmocka_unit_test(test_tms_formulas),
        cmocka_unit_test(test_tms_full_screen),
        cmocka_unit_test(test_sgi_full_screen),
        cmocka_unit_test(test_sgi_thin_triangles),
        cmocka_unit_test(test_i860_spans),
        cmocka_unit_test(test_i860_full_screen),
        cmocka_unit_test(test_render_report),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
