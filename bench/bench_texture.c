/* bench/bench_texture.c: texture filtering speed against error (docs/rendering.md, "Textures").
 * Spot with its 1024^2 texture (scenes/spot.utah's view), unlit so that only the texture varies, at
 * 512^2 (texels about 1:1 to 4:1 minified) and 128^2 (strongly minified), 1 thread: for each filter
 * the median ms per frame and the RMSE against a 16 x 16-supersampled render with the area filter
 * (each sample averaging its own 1/16-pixel footprint: the box-filtered pixel of the
 * box-reconstructed texture).  The full-image RMSE includes the silhouette aliasing every 1-sample
 * render shares; the "interior" rows count only pixels whose 3 x 3 neighbourhood is covered by
 * Spot, which isolates the filter. Usage: bench_texture [--csv FILE] [--reps N] */
#include "bench.h"
#include "utah.h"
#include <math.h>

static const char *const filters[4] = { "nearest", "bilinear", "trilinear", "area" };

static ut_scene *spot(ut_context *ctx, const char *filter, bool textured)
{
    char text[1024];
    ut_scene *sc = NULL;
    /* paths relative to the working directory (make bench runs from the top) */
    snprintf(text, sizeof text,
             "background 0 0 0\ncamera from -2.3 0.9 -2.1 at 0 0.12 0.15 up 0 1 0 angle 36\n"
             "%s%s%s\nmaterial cow color 1 1 1%s\ninclude scenes/spot_triangulated.obj\n",
             textured ? "texture spot scenes/spot_texture.png filter " : "",
             textured ? filter : "", textured ? " wrap repeat" : "",
             textured ? " texture spot" : "");
    if (ut_scene_load_memory(ctx, "bench.utah", text, strlen(text), &sc) != UT_OK) {
        fprintf(stderr, "bench_texture: %s\n", ut_last_error(ctx));
        exit(1);
    }
    return sc;
}

static ut_image *image(ut_context *ctx, int n)
{
    ut_image *img = NULL;
    if (ut_image_create(ctx, n, n, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK) {
        fprintf(stderr, "bench_texture: %s\n", ut_last_error(ctx));
        exit(1);
    }
    return img;
}

static void render(ut_context *ctx, const ut_scene *sc, int ss, int threads, ut_image *img)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    o.raster.supersample = ss;
    o.threads = threads;
    if (ut_render(ctx, sc, &o, img, NULL) != UT_OK) {
        fprintf(stderr, "bench_texture: %s\n", ut_last_error(ctx));
        exit(1);
    }
}

/* RMSE over the RGB of pixels whose 3 x 3 neighbourhood is all covered (mask != 0). */
static double interior_rmse(const ut_image *a, const ut_image *b, const unsigned char *mask,
                            int n)
{
    double acc = 0;
    long cnt = 0;
    int x, y, dx, dy, c;
    for (y = 1; y < n - 1; y++)
        for (x = 1; x < n - 1; x++) {
            bool in = true;
            float p[4], q[4];
            for (dy = -1; dy <= 1; dy++)
                for (dx = -1; dx <= 1; dx++)
                    in = in && mask[(y + dy) * n + x + dx];
            if (!in)
                continue;
            ut_image_get(a, x, y, p);
            ut_image_get(b, x, y, q);
            for (c = 0; c < 3; c++)
                acc += (double)(p[c] - q[c]) * (p[c] - q[c]);
            cnt += 3;
        }
    return cnt ? sqrt(acc / cnt) : 0;
}

int main(int argc, char **argv)
{
    static const int sizes[2] = { 512, 128 };
    bench_ctx b;
    ut_context *ctx = NULL;
    int si, f, r;
    bench_init(&b, argc, argv);
    if (!ut_feature_available(UT_FEATURE_PNG)) {
        printf("SKIP: bench_texture: the Spot texture is a PNG and PNG support is off "
               "(apt-get install libpng-dev)\n");
        return 0;
    }
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    bench_header("texture filters (Spot, unlit, 1 thread)");
    for (si = 0; si < 2; si++) {
        int n = sizes[si];
        ut_image *ref = image(ctx, n), *img = image(ctx, n);
        unsigned char *mask = calloc((size_t)n * n, 1);
        ut_scene *sc = spot(ctx, "area", true), *plain = spot(ctx, "", false);
        double t0 = bench_now_ms();
        int x, y;
        if (!mask)
            return 1;
        render(ctx, sc, 16, 0, ref);
        printf("(reference: %d^2 at 16 x 16 samples, area filter, %.0f ms on %d threads)\n", n,
               bench_now_ms() - t0, ut_context_threads(ctx));
        render(ctx, plain, 1, 0, img);     /* coverage: the untextured cow is 0.8 grey */
        for (y = 0; y < n; y++)
            for (x = 0; x < n; x++) {
                float p[4];
                ut_image_get(img, x, y, p);
                mask[y * n + x] = p[0] > 0.01f;
            }
        ut_scene_free(sc);
        {   /* the untextured frame, for the cost of texturing */
            double *t = calloc((size_t)b.reps, sizeof *t);
            char row[96];
            if (!t)
                return 1;
            for (r = 0; r < b.reps; r++) {
                double s = bench_now_ms();
                render(ctx, plain, 1, 1, img);
                t[r] = bench_now_ms() - s;
            }
            snprintf(row, sizeof row, "spot %d^2 untextured", n);
            bench_row(&b, "texture", row, bench_stats(t, b.reps), (double)n * n / 1e6,
                      "Mpix/s", -1, NULL);
            free(t);
        }
        ut_scene_free(plain);
        for (f = 0; f < 4; f++) {
            double *t = calloc((size_t)b.reps, sizeof *t);
            char row[96];
            ut_diff d;
            bench_result res;
            if (!t)
                return 1;
            sc = spot(ctx, filters[f], true);
            render(ctx, sc, 1, 1, img);              /* warm-up */
            for (r = 0; r < b.reps; r++) {
                double s = bench_now_ms();
                render(ctx, sc, 1, 1, img);
                t[r] = bench_now_ms() - s;
            }
            res = bench_stats(t, b.reps);
            if (ut_image_diff(img, ref, &d) != UT_OK)
                return 1;
            snprintf(row, sizeof row, "spot %d^2 %s", n, filters[f]);
            bench_row(&b, "texture", row, res, (double)n * n / 1e6, "Mpix/s", d.rmse_all,
                      "rmse");
            snprintf(row, sizeof row, "spot %d^2 %s, interior pixels", n, filters[f]);
            bench_row(&b, "texture", row, res, (double)n * n / 1e6, "Mpix/s",
                      interior_rmse(img, ref, mask, n), "rmse");
            ut_scene_free(sc);
            free(t);
        }
        free(mask);
        ut_image_free(ref);
        ut_image_free(img);
    }
    ut_context_destroy(ctx);
    return 0;
}
