/* bench/bench_ref.c: the number paths against the double-precision reference:
 * ms per frame of the float, fixed (when built) and ref paths, and each fast path's
 * error against ref (RMSE, max abs, % of pixels with a channel off by more than 1/255), on
 *  - the teapot as a mesh of 10k and 100k triangles (uniform --tess 13 and 40), 256^2,
 *    flat / gouraud / phong;
 *  - a z-fighting scene: two surfaces crossing at a grazing slope (1/500) 50 units away with
 *    near/far = 1e4 (hither 0.1, yon 1000), where float depth cannot separate them.
 * Usage: bench_ref [--csv FILE] [--reps N] [--quick] */
#include "bench_scenes.h"

#define SUITE "ref"

/* Rows for every path on one scene and mode: ref first (the yardstick), then the others with
 * their error against it. */
static void rows(bench_ctx *b, ut_context *ctx, ut_scene *sc, const char *name, ut_mode mode,
                 int size, double tris)
{
    static const ut_path paths[3] = { UT_PATH_REF, UT_PATH_FLOAT, UT_PATH_FIXED };
    static const char *const pname[3] = { "ref", "float", "fixed" };
    ut_image *ref = NULL, *img = NULL;
    int p;
    if (ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBAF32, &ref) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK)
        exit(1);
    for (p = 0; p < 3; p++) {
        ut_render_opts o;
        bench_result r;
        char row[128];
        double rmse = 0, max_abs = 0, pct = 0;
        memset(&o, 0, sizeof o);
        o.mode = mode;
        o.raster.path = paths[p];
        snprintf(row, sizeof row, "%s %s %s", name, ut_mode_name(mode), pname[p]);
        if (!bench_time_render(b, ctx, sc, o, p ? img : ref, &r)) {
            printf("%-44s skipped: %s\n", row, ut_last_error(ctx));
            continue;
        }
        if (p)
            bench_compare(img, ref, &rmse, &max_abs, &pct);
        bench_row(b, SUITE, row, r, tris / 1e6, "Mtri/s", rmse, "rmse");
        if (p)
            printf("%-44s max abs %.3g, %.3f%% pixels off by > 1/255\n", "", max_abs, pct);
    }
    ut_image_free(ref);
    ut_image_free(img);
}

int main(int argc, char **argv)
{
    static const int tess[2] = { 13, 40 };
    static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    bench_ctx b;
    ut_context *ctx = NULL;
    int i, m, quick = 0;
    char text[1024];
    ut_scene *sc;
    bench_init(&b, argc, argv);
    for (i = 1; i < argc; i++)
        quick |= !strcmp(argv[i], "--quick");
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    bench_header("number paths against ref (256^2, all threads)");
    for (i = 0; i < (quick ? 1 : 2); i++) {
        char name[32];
        sc = bench_teapot(ctx, 256, 256, tess[i]);
        snprintf(name, sizeof name, "teapot %zuk", (2 * 32 * (size_t)tess[i] * tess[i] + 500) /
                 1000);
        for (m = 0; m < 3; m++)
            rows(&b, ctx, sc, name, modes[m], 256, 2.0 * 32 * tess[i] * tess[i]);
        ut_scene_free(sc);
    }
    snprintf(text, sizeof text, bench_zfight_fmt, 256, 256);
    sc = bench_load(ctx, text);
    rows(&b, ctx, sc, "z-fight 1e4", UT_MODE_FLAT, 256, 4);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
