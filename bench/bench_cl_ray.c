/* bench/bench_cl_ray.c: the C ray tracer against --engine cl (kernels/ray.cl).  (1) First
 * program build with a cold binary cache (the context's cl_cache_dir and POCL_CACHE_DIR in a
 * fresh temporary folder, so PoCL's own kernel cache is cold too, a fresh context) and then
 * warm (a fresh context again): the build (or cache load) and the whole
 * first render of a 16 x 16 frame, which includes PoCL's code generation for the work-group
 * size.  (2) SPD balls and teapot (../shared/data/nff/bench) ray traced under --spd at
 * 512 x 512 (513 x 513 corners, depth 5): the C engine on 2 threads, the OpenCL engine on
 * the first CPU device; rows: whole render (wall time around ut_render), kernel, transfer
 * (upload + download), setup; medians over --reps runs.  The error of the CL rows: the
 * percentage of pixels more than 1/255 from the C image, and the max difference.  Without
 * an OpenCL platform every CL row is skipped with the reason printed.
 * Usage: bench_cl_ray [--csv FILE] [--reps N] */
#include "bench_scenes.h"
#include <math.h>
#include <unistd.h>

static const char *shared_root(void)
{
    const char *r = getenv("UT_SHARED");
    return r ? r : "../shared";
}

static const char tiny[] = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 30\nl 1 1 5\n"
                           "f 1 0 0 1 0 1 0 1\ns 0 0 0 1\n";

/* One fresh context rendering a 16 x 16 frame on the CL engine: the program build (or cache
 * load) ms, the whole first render ms, the cache result.  false: no OpenCL (reason printed). */
static bool first_build(const char *dir, double *build_ms, double *first_ms, int *cache)
{
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    ut_render_stats rs;
    ut_status st;
    double t0;
    char path[1200], cache_dir[1100];
    ut_context_desc cd;
    FILE *f;
    memset(&cd, 0, sizeof cd);
    snprintf(cache_dir, sizeof cache_dir, "%s/utah", dir);
    cd.cl_cache_dir = cache_dir;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return false;
    snprintf(path, sizeof path, "%s/tiny.nff", dir);
    if (!(f = fopen(path, "w"))) {
        ut_context_destroy(ctx);
        return false;
    }
    fputs(tiny, f);
    fclose(f);
    if (ut_scene_load(ctx, path, &sc) != UT_OK ||
        ut_image_create(ctx, 16, 16, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK) {
        ut_scene_free(sc);
        ut_context_destroy(ctx);
        return false;
    }
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.engine.kind = UT_ENGINE_CL;
    t0 = bench_now_ms();
    st = ut_render(ctx, sc, &o, img, &rs);
    *first_ms = bench_now_ms() - t0;
    *build_ms = rs.cl.build_ms;
    *cache = rs.cl.cache;
    if (st != UT_OK)
        printf("SKIP: --engine cl --mode ray: %s\n", ut_last_error(ctx));
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return st == UT_OK;
}

#define MAX_REPS 64
/* the C / OpenCL pairs the target is judged by: at least this many (a median of 5 pairs
 * moved by several hundredths between runs) */
#define PAIR_REPS 11

/* C vs CL on one SPD scene; returns 0, or 1 on a library failure (no OpenCL is a skip). */
static int scene_rows(bench_ctx *b, ut_context *ctx, const char *file, const char *label,
                      bool have_cl, double *ratio)
{
    enum { W = 512, H = 512 };
    char path[1024], row[96];
    ut_scene *sc = NULL;
    ut_image *ref = NULL, *img = NULL;
    double wall[2][MAX_REPS], kern[MAX_REPS], xfer[MAX_REPS], setup[2][MAX_REPS], q[MAX_REPS];
    double pct = 0, mx = 0, rmse = 0;
    int reps = b->reps > PAIR_REPS ? (b->reps < MAX_REPS ? b->reps : MAX_REPS) : PAIR_REPS;
    int e, i, rc = 0;
    snprintf(path, sizeof path, "%s/data/nff/bench/%s", shared_root(), file);
    if (access(path, R_OK) != 0) {
        printf("SKIP: %s not found (the shared data folder; set UT_SHARED)\n", path);
        return 0;
    }
    if (ut_scene_load(ctx, path, &sc) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &ref) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK) {
        fprintf(stderr, "bench_cl_ray: %s: %s\n", file, ut_last_error(ctx));
        rc = 1;
        goto done;
    }
    /* C and CL in alternation, rep by rep (one warm-up pair: PoCL's code generation), so
     * both sample the same phases of a noisy machine; the target is judged by the median
     * of the per-rep ratios of the whole render (setup included) */
    for (i = -1; i < reps; i++)
        for (e = 0; e < (have_cl ? 2 : 1); e++) {
            ut_render_opts o;
            ut_render_stats rs;
            double t0;
            memset(&o, 0, sizeof o);
            o.mode = UT_MODE_RAY;
            o.ray.spd = true;
            o.width = W;
            o.height = H;
            o.threads = 2;
            o.engine.kind = e ? UT_ENGINE_CL : UT_ENGINE_CPU;
            t0 = bench_now_ms();
            if (ut_render(ctx, sc, &o, e ? img : ref, &rs) != UT_OK) {
                fprintf(stderr, "bench_cl_ray: %s: %s\n", file, ut_last_error(ctx));
                rc = 1;
                goto done;
            }
            if (i < 0)
                continue;
            wall[e][i] = bench_now_ms() - t0;
            setup[e][i] = rs.setup_ms;
            if (e) {
                kern[i] = rs.cl.kernel_ms;
                xfer[i] = rs.cl.upload_ms + rs.cl.download_ms;
                q[i] = wall[1][i] / wall[0][i];
            }
        }
    snprintf(row, sizeof row, "%s C 2 threads: render", label);
    bench_row(b, "cl_ray", row, bench_stats(wall[0], reps), 513.0 * 513 / 1e6, "Meye/s", -1,
              NULL);
    snprintf(row, sizeof row, "%s C 2 threads: setup", label);
    bench_row(b, "cl_ray", row, bench_stats(setup[0], reps), 0, "-", -1, NULL);
    if (!have_cl) {
        printf("SKIP: %s CL rows: no OpenCL (the reason is printed above)\n", label);
        goto done;
    }
    bench_compare(ref, img, &rmse, &mx, &pct);
    snprintf(row, sizeof row, "%s CL: render", label);
    bench_row(b, "cl_ray", row, bench_stats(wall[1], reps), 513.0 * 513 / 1e6, "Meye/s", pct,
              "%>1/255");
    snprintf(row, sizeof row, "%s CL: kernel", label);
    bench_row(b, "cl_ray", row, bench_stats(kern, reps), 513.0 * 513 / 1e6, "Meye/s", mx,
              "max");
    snprintf(row, sizeof row, "%s CL: transfer (up + down)", label);
    bench_row(b, "cl_ray", row, bench_stats(xfer, reps), 0, "-", -1, NULL);
    snprintf(row, sizeof row, "%s CL: setup", label);
    bench_row(b, "cl_ray", row, bench_stats(setup[1], reps), 0, "-", -1, NULL);
    *ratio = bench_stats(q, reps).median;
done:
    ut_image_free(img);
    ut_image_free(ref);
    ut_scene_free(sc);
    return rc;
}

int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    char dir[] = "/tmp/utah-bench-cl-XXXXXX", cmd[128];
    bool have_cl = false;
    double ratio[2] = { 0, 0 };
    int rc = 0, k;
    bench_init(&b, argc, argv);
    if (!mkdtemp(dir)) {
        fprintf(stderr, "bench_cl_ray: cannot make a temporary folder\n");
        return 1;
    }
    setenv("POCL_CACHE_DIR", dir, 1);       /* PoCL's own cache cold too, before OpenCL starts */
    bench_header("cl_ray: first build of kernels/ray.cl, fresh context, 16x16 first render");
    for (k = 0; k < 2; k++) {
        double build[MAX_REPS], first[MAX_REPS];
        int cache = 0;
        char row[96];
        if (!first_build(dir, &build[0], &first[0], &cache))
            break;
        have_cl = true;
        /* cold: one run (only the first one is cold); warm: b.reps fresh contexts */
        if (k == 1) {
            int i, reps = b.reps < MAX_REPS ? b.reps : MAX_REPS;
            for (i = 1; i < reps; i++)
                if (!first_build(dir, &build[i], &first[i], &cache))
                    break;
            snprintf(row, sizeof row, "warm cache (%s): build", cache == 1 ? "hit" : "no hit");
            bench_row(&b, "cl_ray", row, bench_stats(build, i), 0, "-", -1, NULL);
            bench_row(&b, "cl_ray", "warm cache: first render", bench_stats(first, i), 0, "-",
                      -1, NULL);
        } else {
            bench_result r;
            snprintf(row, sizeof row, "cold cache (%s, 1 run): build",
                     cache == 2 ? "miss" : "unexpected hit");
            r.median = r.min = r.max = build[0];
            bench_row(&b, "cl_ray", row, r, 0, "-", -1, NULL);
            r.median = r.min = r.max = first[0];
            bench_row(&b, "cl_ray", "cold cache (1 run): first render", r, 0, "-", -1, NULL);
        }
    }
    if (ut_context_create(NULL, &ctx) != UT_OK) {
        rc = 1;
        goto done;
    }
    ut__test_switch(ctx, "kept-trees", false);   /* each rep builds its tree (bench_frames) */
    bench_header("cl_ray: --spd 512x512 (513x513 corners), depth 5: C (2 threads) vs CL");
    rc = scene_rows(&b, ctx, "balls.nff", "balls", have_cl, &ratio[0]);
    if (rc == 0)
        rc = scene_rows(&b, ctx, "teapot-s12.nff", "teapot", have_cl, &ratio[1]);
    if (rc == 0 && have_cl && ratio[0] > 0 && ratio[1] > 0)
        printf("target: the OpenCL ray render no slower than C at 2 threads (the median of the "
               "per-rep ratios OpenCL / C, each pair taken a moment apart): balls %.2f teapot "
               "%.2f: %s\n", ratio[0], ratio[1],
               ratio[0] <= 1 && ratio[1] <= 1 ? "MET" : "NOT MET");
    ut_context_destroy(ctx);
done:
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "bench_cl_ray: could not remove %s\n", dir);
    return rc;
}
