/* bench/bench_visibility.c: visibility methods on the teapot (scenes/demo.utah, flat, uniform
 * --tess 8, 16 and 40, i.e. about 4k, 16k and 100k triangles; painter and BSP not at 40) at
 * 512 x 384, one thread: Z-buffer, painter
 * (Newell-Newell-Sancha with splitting), BSP (root heuristic 0 and 1), and on the reference
 * path's double-precision geometry its Z-buffer, the scan-line method and Warnock's (with
 * the scratch each allocates).  Each row: median,
 * min and max ms per frame (bench/bench.h), Mtriangles/s of input, and the error against the
 * Z-buffer image: the percentage of pixels differing (ut_image_diff's pixels_differing). */
#include "bench.h"
#include "utah.h"

typedef struct method { const char *name; ut_visibility vis; int heuristic; bool ref; } method;

static const method methods[] = {
    { "zbuffer", UT_VISIBILITY_ZBUFFER, 0, false },
    { "painter", UT_VISIBILITY_PAINTER, 0, false },
    { "bsp h0", UT_VISIBILITY_BSP, 0, false },
    { "bsp h1", UT_VISIBILITY_BSP, 1, false },
    { "zbuffer --path ref", UT_VISIBILITY_ZBUFFER, 0, true },
    { "scanline", UT_VISIBILITY_SCANLINE, 0, false },
    { "warnock", UT_VISIBILITY_WARNOCK, 0, false },
};

int main(int argc, char **argv)
{
    enum { W = 512, H = 384 };
    static const int tess[3] = { 8, 16, 40 };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_context_desc cd;
    ut_scene *sc = NULL;
    ut_image *ref = NULL, *img = NULL;
    int ti;
    size_t mi;
    bench_init(&b, argc, argv);
    memset(&cd, 0, sizeof cd);
    cd.threads = 1;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    if (ut_scene_load(ctx, "scenes/demo.utah", &sc) != UT_OK) {
        printf("visibility: skipped: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    if (ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        return 1;
    bench_header("visibility: teapot 512x384 flat, 1 thread; error = % pixels != zbuffer");
    for (ti = 0; ti < 3; ti++)
        for (mi = 0; mi < sizeof methods / sizeof methods[0]; mi++) {
            const method *m = &methods[mi];
            if (ti == 2 && (m->vis == UT_VISIBILITY_PAINTER || m->vis == UT_VISIBILITY_BSP))
                continue;                      /* minutes per frame at 100k */
            ut_render_opts o;
            ut_render_stats rs;
            double t[64], err = 0;
            char label[64];
            int r;
            memset(&o, 0, sizeof o);
            o.width = W;
            o.height = H;
            o.tess.n = tess[ti];
            o.threads = 1;
            o.raster.visibility = m->vis;
            o.raster.bsp_root = m->heuristic ? UT_BSP_ROOT_FEWEST_SPLITS : UT_BSP_ROOT_FIRST;
            o.raster.path = m->ref ? UT_PATH_REF : UT_PATH_FLOAT;
            for (r = 0; r < b.reps && r < 64; r++) {
                double t0 = bench_now_ms();
                if (ut_render(ctx, sc, &o, mi == 0 ? ref : img, &rs) != UT_OK) {
                    printf("visibility: FAILED: %s\n", ut_last_error(ctx));
                    return 1;
                }
                t[r] = bench_now_ms() - t0;
            }
            if (mi != 0) {
                ut_diff d;
                if (ut_image_diff(ref, img, &d) != UT_OK)
                    return 1;
                err = 100.0 * (double)d.pixels_differing / ((double)W * H);
            }
            if (mi == 0) {
                snprintf(label, sizeof label, "tess %d (%lu tri) %s", tess[ti],
                         (unsigned long)rs.raster.triangles_in, m->name);
                err = -1;      /* the reference */
            } else if (m->ref || m->vis == UT_VISIBILITY_SCANLINE ||
                       m->vis == UT_VISIBILITY_WARNOCK) {
                snprintf(label, sizeof label, "tess %d %s (%.0f KiB)", tess[ti], m->name,
                         (double)rs.bytes_allocated / 1024);
            } else if (m->vis == UT_VISIBILITY_PAINTER) {
                snprintf(label, sizeof label, "tess %d %s (%lu splits)", tess[ti], m->name,
                         (unsigned long)rs.raster.order_splits);
            } else {
                snprintf(label, sizeof label, "tess %d %s (%lu splits, %lu nodes)", tess[ti],
                         m->name, (unsigned long)rs.raster.order_splits,
                         (unsigned long)rs.raster.bsp_nodes);
            }
            bench_row(&b, "visibility", label, bench_stats(t, r),
                      (double)rs.raster.triangles_in / 1e6, "Mtri/s", err, "% px");
        }
    ut_image_free(ref);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
