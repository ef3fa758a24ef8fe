/* bench/bench_fixed.c: the fixed-point path against float (and ref, when built): ms per frame and
 * error (RMSE, max abs, % of pixels with a channel off by more than 1/255) for subpixel bits 4, 6,
 * 8 x Z bits 16, 24, 32 on
 *  - the teapot as a mesh of 10k and 100k triangles (uniform --tess 13 and 40), 256^2,
 *    gouraud (every S x Z) and flat / phong (S 8, Z 24);
 *  - bench_ref.c's z-fighting scene (near/far 1e4) for every Z at S = 8.
 * Usage: bench_fixed [--csv FILE] [--reps N] [--quick] */
#include "bench_scenes.h"

#define SUITE "fixed"

/* float and ref rows, then fixed rows for S in s_list x Z in z_list with their error
 * against float and against ref (when ref renders). */
static void rows(bench_ctx *b, ut_context *ctx, ut_scene *sc, const char *name, ut_mode mode,
                 int size, double tris, const int *s_list, int ns, const int *z_list, int nz)
{
    ut_image *fl = NULL, *ref = NULL, *img = NULL;
    ut_render_opts o;
    bench_result r;
    char row[128];
    bool have_ref;
    int i, j;
    if (ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &fl) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        exit(1);
    memset(&o, 0, sizeof o);
    o.mode = mode;
    o.raster.path = UT_PATH_FLOAT;
    snprintf(row, sizeof row, "%s %s float", name, ut_mode_name(mode));
    if (!bench_time_render(b, ctx, sc, o, fl, &r))
        exit(1);
    bench_row(b, SUITE, row, r, tris / 1e6, "Mtri/s", -1, NULL);
    o.raster.path = UT_PATH_REF;
    snprintf(row, sizeof row, "%s %s ref", name, ut_mode_name(mode));
    have_ref = bench_time_render(b, ctx, sc, o, ref, &r);
    if (have_ref) {
        double rmse, mx, pct;
        bench_row(b, SUITE, row, r, tris / 1e6, "Mtri/s", -1, NULL);
        bench_compare(fl, ref, &rmse, &mx, &pct);
        printf("%-44s float vs ref: rmse %.4f, max abs %.3f, %.2f%% pixels off\n", "", rmse,
               mx, pct);
    } else {
        printf("%-44s skipped: %s\n", row, ut_last_error(ctx));
    }
    for (i = 0; i < ns; i++)
        for (j = 0; j < nz; j++) {
            double rmse, mx, pct;
            o.raster.path = UT_PATH_FIXED;
            o.fixed.subpixel_bits = s_list[i];
            o.fixed.zbits = z_list[j];
            snprintf(row, sizeof row, "%s %s fixed S%d Z%d", name, ut_mode_name(mode),
                     s_list[i], z_list[j]);
            if (!bench_time_render(b, ctx, sc, o, img, &r)) {
                printf("%-44s skipped: %s\n", row, ut_last_error(ctx));
                continue;
            }
            bench_compare(img, fl, &rmse, &mx, &pct);
            bench_row(b, SUITE, row, r, tris / 1e6, "Mtri/s", rmse, "rmse/flt");
            printf("%-44s vs float: max abs %.3f, %.2f%% pixels off", "", mx, pct);
            if (have_ref) {
                bench_compare(img, ref, &rmse, &mx, &pct);
                printf("; vs ref: rmse %.4f, max abs %.3f, %.2f%% off", rmse, mx, pct);
            }
            printf("\n");
        }
    ut_image_free(fl);
    ut_image_free(ref);
    ut_image_free(img);
}

int main(int argc, char **argv)
{
    static const int tess[2] = { 13, 40 }, s_all[3] = { 4, 6, 8 }, z_all[3] = { 16, 24, 32 };
    static const int s8[1] = { 8 }, z24[1] = { 24 };
    bench_ctx b;
    ut_context *ctx = NULL;
    int i, quick = 0;
    char text[1024];
    ut_scene *sc;
    bench_init(&b, argc, argv);
    for (i = 1; i < argc; i++)
        quick |= !strcmp(argv[i], "--quick");
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    bench_header("fixed-point path against float and ref (256^2, all threads)");
    for (i = 0; i < (quick ? 1 : 2); i++) {
        char name[32];
        double tris = 2.0 * 32 * tess[i] * tess[i];
        sc = bench_teapot(ctx, 256, 256, tess[i]);
        snprintf(name, sizeof name, "teapot %zuk", (2 * 32 * (size_t)tess[i] * tess[i] + 500) /
                 1000);
        rows(&b, ctx, sc, name, UT_MODE_GOURAUD, 256, tris, s_all, 3, z_all, 3);
        rows(&b, ctx, sc, name, UT_MODE_FLAT, 256, tris, s8, 1, z24, 1);
        rows(&b, ctx, sc, name, UT_MODE_PHONG, 256, tris, s8, 1, z24, 1);
        ut_scene_free(sc);
    }
    snprintf(text, sizeof text, bench_zfight_fmt, 256, 256);
    sc = bench_load(ctx, text);
    rows(&b, ctx, sc, "z-fight 1e4", UT_MODE_FLAT, 256, 4, s8, 1, z_all, 3);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
