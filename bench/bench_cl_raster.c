/* bench/bench_cl_raster.c: the Z-buffer kernels against the C rasterizer.
 *  - the 100k-triangle teapot at 1024^2, fixed and float Gouraud, float Phong, fixed Phong:
 *    the whole render on the C path at 1 and 2 threads and on --engine cl (PoCL uses every
 *    core: 2 here), and for the kernels the kernel, transfer (upload + download) and host
 *    setup time, each with its error against the C image; the C 2-thread and OpenCL renders
 *    alternate rep by rep, and the target line gives the median of their per-rep ratios;
 *  - the first program build with an empty binary cache (and an empty PoCL kernel cache, in a
 *    fresh process) and with a warm one.
 * Without an OpenCL device the rows are skipped with the reason.
 * Usage: bench_cl_raster [--csv FILE] [--reps N] */
#include "bench_scenes.h"
#include <sys/wait.h>
#include <unistd.h>

#define SUITE "cl_raster"
/* the C / OpenCL pairs the target is judged by: at least this many (a median of 5 pairs
 * moved by several hundredths between runs) */
#define PAIR_REPS 15

static void render_once(ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_image *img,
                        ut_render_stats *rs)
{
    ut_status st = ut_render(ctx, sc, &o, img, rs);
    if (st != UT_OK) {
        fprintf(stderr, "bench_cl_raster: %s\n", ut_last_error(ctx));
        exit(st == UT_ERR_UNSUPPORTED ? 0 : 1);
    }
}

/* In a child (fresh driver state): the build time of the first render with the caches under
 * dir, written to fd. */
static int build_child(const char *dir, int fd)
{
    ut_context *ctx = NULL;
    ut_scene *sc;
    ut_render_opts o;
    ut_render_stats rs;
    ut_image *img = NULL;
    char pocl[600], cache[600];
    ut_context_desc cd;
    double ms;
    snprintf(pocl, sizeof pocl, "%s/pocl", dir);
    snprintf(cache, sizeof cache, "%s/utah", dir);
    setenv("POCL_CACHE_DIR", pocl, 1);
    memset(&cd, 0, sizeof cd);
    cd.cl_cache_dir = cache;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    sc = bench_teapot(ctx, 64, 64, 4);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    o.raster.path = UT_PATH_FIXED;
    o.engine.kind = UT_ENGINE_CL;
    o.width = o.height = 64;
    if (ut_image_create(ctx, 64, 64, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        return 1;
    render_once(ctx, sc, o, img, &rs);
    ms = rs.cl.build_ms;
    if (write(fd, &ms, sizeof ms) != (ssize_t)sizeof ms)
        return 1;
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}

static double build_ms(const char *dir)
{
    int fds[2], status;
    double ms = -1;
    pid_t pid;
    if (pipe(fds) != 0)
        return -1;
    pid = fork();
    if (pid == 0) {
        close(fds[0]);
        _exit(build_child(dir, fds[1]));
    }
    close(fds[1]);
    if (pid < 0 || read(fds[0], &ms, sizeof ms) != (ssize_t)sizeof ms)
        ms = -1;
    close(fds[0]);
    if (pid > 0)
        waitpid(pid, &status, 0);
    return ms;
}

/* The tables in the order they are printed (long: one row after another, each a few lines of
 * options, a timing and an error). */
int main(int argc, char **argv)
{
    static const struct { const char *name; ut_mode mode; ut_path path; } cases[] = {
        { "fixed gouraud", UT_MODE_GOURAUD, UT_PATH_FIXED },
        { "float gouraud", UT_MODE_GOURAUD, UT_PATH_FLOAT },
        { "fixed phong", UT_MODE_PHONG, UT_PATH_FIXED },
        { "float phong", UT_MODE_PHONG, UT_PATH_FLOAT },
    };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_scene *sc;
    ut_cl_device_info dev;
    size_t nd = 0, c;
    double ratio[4] = { 0, 0, 0, 0 };
    int met = 0;
    char tmpl[] = "/tmp/utah-bench-cl.XXXXXX", row[160];
    const int size = 1024;
    bench_init(&b, argc, argv);
    bench_header("OpenCL Z-buffer kernels vs C: teapot 100k triangles at 1024^2");
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    /* first build, in children that start the driver fresh: before this process touches
     * OpenCL (a driver's threads do not survive fork) */
    if (mkdtemp(tmpl)) {
        double cold = build_ms(tmpl), warm = build_ms(tmpl);
        bench_result r;
        char cmd[600];
        if (cold >= 0 && warm >= 0) {
            r.median = r.min = r.max = cold;
            bench_row(&b, SUITE, "first build, empty caches", r, 0, "-", -1, NULL);
            r.median = r.min = r.max = warm;
            bench_row(&b, SUITE, "first build, binary cache", r, 0, "-", -1, NULL);
        }
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpl);
        if (system(cmd) != 0)
            fprintf(stderr, "bench_cl_raster: could not remove %s\n", tmpl);
    }
    if (ut_cl_devices(ctx, &dev, 1, &nd) != UT_OK || nd == 0) {
        printf("SKIP: no OpenCL device: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    printf("device 0: %s (%s)\n", dev.name, dev.driver);
    sc = bench_teapot(ctx, size, size, 40);
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ut_render_opts o, r, r2;
        ut_render_stats rs;
        ut_image *ref = NULL, *img = NULL;
        double t[64], tc[64], q[64], kern[64], xfer[64], setup[64], rmse, mx, pct;
        int rep;
        bench_result br;
        memset(&o, 0, sizeof o);
        o.mode = cases[c].mode;
        o.raster.path = cases[c].path;
        o.width = o.height = size;
        if (ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
            ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
            return 1;
        /* the C path at 1 thread; then the C path at 2 threads and the OpenCL engine in
         * alternation, rep by rep, so that both sample the same phases of a noisy machine:
         * the target is judged by the median of the per-rep ratios */
        o.threads = 1;
        o.engine.kind = UT_ENGINE_CPU;
        ut_render_opts_resolve(ctx, sc, &o, &r);
        render_once(ctx, sc, r, ref, &rs);  /* warm-up */
        for (rep = 0; rep < b.reps && rep < 64; rep++) {
            double t0 = bench_now_ms();
            render_once(ctx, sc, r, ref, &rs);
            t[rep] = bench_now_ms() - t0;
        }
        br = bench_stats(t, rep);
        snprintf(row, sizeof row, "%s, C 1T", cases[c].name);
        bench_row(&b, SUITE, row, br, 100000.0 / 1e6, "Mtri/s", -1, NULL);
        o.threads = 2;
        ut_render_opts_resolve(ctx, sc, &o, &r2);
        o.engine.kind = UT_ENGINE_CL;
        ut_render_opts_resolve(ctx, sc, &o, &r);
        render_once(ctx, sc, r2, ref, &rs);
        render_once(ctx, sc, r, img, &rs);      /* warm-up: builds the program */
        for (rep = 0; rep < (b.reps > PAIR_REPS ? b.reps : PAIR_REPS) && rep < 64; rep++) {
            double t0 = bench_now_ms();
            render_once(ctx, sc, r2, ref, &rs);
            tc[rep] = bench_now_ms() - t0;
            t0 = bench_now_ms();
            render_once(ctx, sc, r, img, &rs);
            t[rep] = bench_now_ms() - t0;
            q[rep] = t[rep] / tc[rep];
            kern[rep] = rs.cl.kernel_ms;
            xfer[rep] = rs.cl.upload_ms + rs.cl.download_ms;
            setup[rep] = rs.setup_ms + (rs.render_ms - rs.cl.kernel_ms - rs.cl.upload_ms -
                                        rs.cl.download_ms);
        }
        br = bench_stats(tc, rep);
        snprintf(row, sizeof row, "%s, C 2T", cases[c].name);
        bench_row(&b, SUITE, row, br, 100000.0 / 1e6, "Mtri/s", -1, NULL);
        bench_compare(ref, img, &rmse, &mx, &pct);
        br = bench_stats(t, rep);
        snprintf(row, sizeof row, "%s, OpenCL (PoCL, all cores)", cases[c].name);
        bench_row(&b, SUITE, row, br, 100000.0 / 1e6, "Mtri/s", pct, "% > 1/255");
        br = bench_stats(kern, rep);
        snprintf(row, sizeof row, "  %s, kernels", cases[c].name);
        bench_row(&b, SUITE, row, br, 0, "-", mx * 255, "max (/255)");
        br = bench_stats(xfer, rep);
        snprintf(row, sizeof row, "  %s, transfers", cases[c].name);
        bench_row(&b, SUITE, row, br, 0, "-", -1, NULL);
        br = bench_stats(setup, rep);
        snprintf(row, sizeof row, "  %s, host setup + packing", cases[c].name);
        bench_row(&b, SUITE, row, br, 0, "-", -1, NULL);
        ratio[c] = bench_stats(q, rep).median;
        ut_image_free(ref);
        ut_image_free(img);
    }
    printf("target: OpenCL whole render no slower than C at 2 threads (the median of the "
           "per-rep ratios OpenCL / C, each pair taken a moment apart):");
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        printf(" %s %.2f", cases[c].name, ratio[c]);
        met += ratio[c] <= 1.0;
    }
    printf(": %s (%d of %d)\n", met == (int)(sizeof cases / sizeof cases[0]) ? "MET" : "NOT MET",
           met, (int)(sizeof cases / sizeof cases[0]));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
