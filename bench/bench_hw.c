/* bench/bench_hw.c: framebuffer formats and the hardware models on the teapot
 * (scenes/demo.utah, Gouraud, 640 x 480, 2 threads).  Rows: rgba8, rgb555 and rgb565 with and
 * without ordered dither (host ms per frame, RMSE against rgba8 in 8-bit steps), then each
 * `--hw` model (host ms; the error column holds the EMULATED frame time) with its cycle report
 * printed under the row (docs/hardware.md). */
#include "bench.h"
#include "utah.h"

typedef struct row { const char *name; ut_fb_format fb; bool dither; ut_hw hw; } row;

static const row rows[] = {
    { "rgba8", UT_FB_FORMAT_RGBA8, false, UT_HW_NONE },
    { "rgb555", UT_FB_FORMAT_RGB555, false, UT_HW_NONE },
    { "rgb555 dither", UT_FB_FORMAT_RGB555, true, UT_HW_NONE },
    { "rgb565", UT_FB_FORMAT_RGB565, false, UT_HW_NONE },
    { "rgb565 dither", UT_FB_FORMAT_RGB565, true, UT_HW_NONE },
    { "hw tms34020 (8 bpp, double-buffered)", UT_FB_FORMAT_RGBA8, false, UT_HW_TMS34020 },
    { "hw tms34020 (16 bpp, 5-5-5)", UT_FB_FORMAT_RGB555, false, UT_HW_TMS34020 },
    { "hw sgi-gtx (20 engines, 4x5)", UT_FB_FORMAT_RGBA8, false, UT_HW_SGI_GTX },
    { "hw i860 (8 bpp)", UT_FB_FORMAT_RGBA8, false, UT_HW_I860 },
};

int main(int argc, char **argv)
{
    enum { W = 640, H = 480 };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    ut_image *ref = NULL, *img = NULL;
    size_t ri;
    bench_init(&b, argc, argv);
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    if (ut_scene_load(ctx, "scenes/demo.utah", &sc) != UT_OK) {
        printf("hw: skipped: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    if (ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        return 1;
    bench_header("hw: teapot 640x480 gouraud, 2 threads; error = RMSE vs rgba8 (8-bit steps) "
                 "or emulated ms");
    for (ri = 0; ri < sizeof rows / sizeof rows[0]; ri++) {
        const row *w = &rows[ri];
        ut_render_opts o;
        ut_render_stats rs;
        double t[64], err = -1;
        int r;
        memset(&o, 0, sizeof o);
        o.width = W;
        o.height = H;
        o.mode = UT_MODE_GOURAUD;
        o.threads = 2;
        o.fb.format = w->fb;
        o.fb.dither = w->dither;
        o.fb.hw = w->hw;
        for (r = 0; r < b.reps && r < 64; r++) {
            double t0 = bench_now_ms();
            if (ut_render(ctx, sc, &o, ri == 0 ? ref : img, &rs) != UT_OK) {
                printf("hw: FAILED: %s\n", ut_last_error(ctx));
                return 1;
            }
            t[r] = bench_now_ms() - t0;
        }
        if (ri > 0 && w->hw == UT_HW_NONE) {
            ut_diff d;
            if (ut_image_diff(ref, img, &d) != UT_OK)
                return 1;
            err = d.rmse_all * 255;
        } else if (w->hw != UT_HW_NONE) {
            err = rs.hw.time_ms;
        }
        bench_row(&b, "hw", w->name, bench_stats(t, r), (double)W * H / 1e6, "Mpx/s", err,
                  w->hw != UT_HW_NONE ? "emu ms" : "steps");
        if (w->hw != UT_HW_NONE) {
            char text[4096];
            ut_hw_report_text(&rs.hw, text, sizeof text);
            fputs(text, stdout);
        }
    }
    ut_image_free(ref);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
