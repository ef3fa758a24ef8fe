/* bench/bench_io.c: image writer throughput, `make bench` suite "io".  Each row writes a
 * 1024 x 1024 synthetic render (smooth gradients, hard edges, a little noise) through
 * ut_image_write (temp file + rename included) at least 5 times; throughput is MB/s of raw
 * pixel data (1024 * 1024 * channels * bytes per channel, MB = 10^6 bytes).  The error column
 * is the rmse of the file read back against the image written (0 for lossless rows).
 * Then PNG's deflate levels on a rendered image (the bench teapot, Gouraud, 1024 x 1024,
 * RGBA8): one row per png_level with its time and the file's size in KiB in the error column
 * (the pixels are the same at every level), the measurement behind UT_PNG_LEVEL_DEFAULT,
 * and the target line: the default level's write in 15 ms or less.
 * Rows whose feature is not built in print a SKIP line. */
#include "bench.h"
#include "bench_scenes.h"
#include "utah.h"
#include <math.h>
#include <unistd.h>

#define N 1024

typedef struct row {
    const char   *name;
    ut_feature    feature;          /* 0: always available */
    const char   *file;
    ut_write_opts opts;
    bool          float_src;        /* RGBAF32 source (else RGBA8) */
    double        raw_bytes;
} row;

/* A deterministic image with what renders have: gradients, edges and fine noise. */
static void fill(ut_image *img)
{
    int x, y;
    uint32_t h = 12345u;
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            double dx = x - N / 2.0, dy = y - N / 3.0;
            bool disc = dx * dx + dy * dy < (N / 4.0) * (N / 4.0);
            float c[4];
            h = h * 1664525u + 1013904223u;
            c[0] = disc ? 0.9f : 0.98f * x / N;
            c[1] = disc ? 0.2f + 0.5f * (float)y / N : (float)y / N;
            c[2] = ((x / 64 + y / 64) & 1) ? 0.75f : 0.25f;
            c[0] += (float)(h >> 24) / (255.0f * 64.0f);   /* ~1.5 % noise */
            c[3] = 1.0f;
            ut_image_set(img, x, y, c);
        }
}

/* png_level rows: STORE, 1..9 on a render of the teapot; the size of each file in KiB. */
static int png_levels(bench_ctx *b, ut_context *ctx, const char *dir, double *t)
{
    ut_scene *sc = bench_teapot(ctx, N, N, 40);
    ut_image *img = NULL;
    ut_render_opts o;
    char path[512];
    int level, i;
    double def_ms = 0, def_kib = 0;
    bench_result res;
    memset(&o, 0, sizeof o);
    o.width = o.height = N;
    o.mode = UT_MODE_GOURAUD;
    if (ut_image_create(ctx, N, N, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK ||
        ut_render(ctx, sc, &o, img, NULL) != UT_OK) {
        fprintf(stderr, "bench_io: %s\n", ut_last_error(ctx));
        return 1;
    }
    snprintf(path, sizeof path, "%s/level.png", dir);
    for (level = 0; level <= 9; level++) {
        ut_write_opts w;
        FILE *f;
        double kib = -1;
        char name[64];
        memset(&w, 0, sizeof w);
        w.png_level = level == 0 ? UT_PNG_LEVEL_STORE : level;
        for (i = 0; i < b->reps; i++) {
            double t0 = bench_now_ms();
            if (ut_image_write(img, path, &w) != UT_OK) {
                fprintf(stderr, "bench_io: %s\n", ut_last_error(ctx));
                return 1;
            }
            t[i] = bench_now_ms() - t0;
        }
        if ((f = fopen(path, "rb")) != NULL) {
            fseek(f, 0, SEEK_END);
            kib = ftell(f) / 1024.0;
            fclose(f);
        }
        snprintf(name, sizeof name, "png teapot render, --png-level %d%s", level,
                 level == UT_PNG_LEVEL_DEFAULT ? " (default)" : "");
        res = bench_stats(t, b->reps);
        bench_row(b, "io", name, res, N * N * 3.0 / 1e6, "MB/s", kib, "KiB");
        if (level == UT_PNG_LEVEL_DEFAULT) {
            def_ms = res.median;
            def_kib = kib;
        }
    }
    printf("target: PNG write of the %d^2 teapot render in 15 ms or less (the default level, "
           "%d): %s (median %.1f ms, %.0f KiB)\n", N, UT_PNG_LEVEL_DEFAULT,
           def_ms <= 15 ? "MET" : "NOT MET", def_ms, def_kib);
    remove(path);
    ut_image_free(img);
    ut_scene_free(sc);
    return 0;
}

int main(int argc, char **argv)
{
    static const char suite[] = "io";
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_image *img8 = NULL, *imgf = NULL;
    char dir[256], path[512];
    const char *tmp = getenv("TMPDIR");
    row rows[5];
    double *t;
    int r, i;
    bench_init(&b, argc, argv);
    memset(rows, 0, sizeof rows);
    rows[0].name = "png write 1024x1024 rgba8 8-bit";
    rows[0].feature = UT_FEATURE_PNG;
    rows[0].file = "a.png";
    rows[0].raw_bytes = N * N * 3.0;
    rows[1].name = "png write 1024x1024 16-bit";
    rows[1].feature = UT_FEATURE_PNG;
    rows[1].file = "b.png";
    rows[1].opts.png_bits = 16;
    rows[1].float_src = true;
    rows[1].raw_bytes = N * N * 3.0 * 2;
    rows[2].name = "exr write 1024x1024 half";
    rows[2].feature = UT_FEATURE_EXR;
    rows[2].file = "c.exr";
    rows[2].float_src = true;
    rows[2].raw_bytes = N * N * 4.0 * 2;
    rows[3].name = "exr write 1024x1024 float";
    rows[3].feature = UT_FEATURE_EXR;
    rows[3].file = "d.exr";
    rows[3].opts.exr_float = true;
    rows[3].float_src = true;
    rows[3].raw_bytes = N * N * 4.0 * 4;
    rows[4].name = "ppm write 1024x1024";
    rows[4].file = "e.ppm";
    rows[4].raw_bytes = N * N * 3.0;

    snprintf(dir, sizeof dir, "%s/utah-bench-io-XXXXXX", tmp ? tmp : "/tmp");
    if (!mkdtemp(dir)) {
        fprintf(stderr, "bench_io: cannot make a temporary directory in %s\n", tmp ? tmp : "/tmp");
        return 1;
    }
    t = malloc(sizeof *t * (size_t)b.reps);
    if (!t || ut_context_create(NULL, &ctx) != UT_OK ||
        ut_image_create(ctx, N, N, UT_PIXEL_FORMAT_RGBAF32, &imgf) != UT_OK) {
        fprintf(stderr, "bench_io: setup failed\n");
        rmdir(dir);
        return 1;
    }
    fill(imgf);
    if (ut_image_convert(imgf, UT_PIXEL_FORMAT_RGBA8, &img8) != UT_OK) {
        fprintf(stderr, "bench_io: %s\n", ut_last_error(ctx));
        rmdir(dir);
        return 1;
    }
    bench_header("io: image writers (1024 x 1024, MB/s of raw pixel data)");
    for (r = 0; r < 5; r++) {
        const row *w = &rows[r];
        const ut_image *src = w->float_src ? imgf : img8;
        ut_image *back = NULL;
        ut_diff d;
        double err = -1;
        if (w->feature && !ut_feature_available(w->feature)) {
            printf("SKIP: %s: %s not built in (install %s)\n", w->name,
                   w->feature == UT_FEATURE_PNG ? "libpng" : "OpenEXR",
                   ut_feature_package(w->feature));
            continue;
        }
        snprintf(path, sizeof path, "%s/%s", dir, w->file);
        for (i = 0; i < b.reps; i++) {
            double t0 = bench_now_ms();
            if (ut_image_write(src, path, &w->opts) != UT_OK) {
                fprintf(stderr, "bench_io: %s\n", ut_last_error(ctx));
                remove(path);
                rmdir(dir);
                return 1;
            }
            t[i] = bench_now_ms() - t0;
        }
        if (ut_image_read(ctx, path, &back) == UT_OK && ut_image_diff(src, back, &d) == UT_OK)
            err = d.rmse_all;
        ut_image_free(back);
        remove(path);
        bench_row(&b, suite, w->name, bench_stats(t, b.reps), w->raw_bytes / 1e6, "MB/s", err,
                  "rmse");
    }
    if (ut_feature_available(UT_FEATURE_PNG) && png_levels(&b, ctx, dir, t) != 0) {
        rmdir(dir);
        return 1;
    }
    rmdir(dir);
    free(t);
    ut_image_free(img8);
    ut_image_free(imgf);
    ut_context_destroy(ctx);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
