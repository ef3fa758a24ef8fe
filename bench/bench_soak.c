/* bench/bench_soak.c: the soak loop of test/soak.h, `make bench` suite "soak": one context,
 * 2 worker threads, 1000 iterations (--soak-iterations N) of mixed small scenes (every reader,
 * mode, path and visibility, image writes and reads, a tessellation) into a temporary folder.
 * The row gives the median, min and max ms of one iteration and iterations per second; the
 * line below it holds what test_api_soak asserts: the bytes live through the allocator hooks
 * after the first cycle and after the last, the resident set (/proc/self/statm) at the same
 * points, and the open file descriptors before the first iteration and after the last. */
#include "bench.h"
#include "../test/soak.h"

/* Remove what the soak wrote into dir, then dir. */
static void clean(const char *dir)
{
    static const char *const exts[] = { "ppm", "rgbx", "png", "exr" };
    char path[512];
    int i;
    size_t e;
    for (i = 0; i < SOAK_CYCLE; i++)
        for (e = 0; e < sizeof exts / sizeof exts[0]; e++) {
            snprintf(path, sizeof path, "%s/out%d.%s", dir, i, exts[e]);
            remove(path);
        }
    snprintf(path, sizeof path, "%s/mesh.obj", dir);
    remove(path);
    rmdir(dir);
}

int main(int argc, char **argv)
{
    static const char suite[] = "soak";
    bench_ctx b;
    soak_figures f;
    bench_result r;
    char dir[256], err[1024];
    const char *tmp = getenv("TMPDIR");
    double *times, t0, wall;
    int i, iterations = 1000;
    ut_status st;
    bench_init(&b, argc, argv);
    for (i = 1; i + 1 < argc; i++)
        if (!strcmp(argv[i], "--soak-iterations"))
            iterations = atoi(argv[i + 1]);
    snprintf(dir, sizeof dir, "%s/utah-bench-soak-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
    if (!(times = malloc((size_t)soak_rounded(iterations) * sizeof *times)) || !mkdtemp(dir)) {
        fprintf(stderr, "bench_soak: no memory, or no folder %s\n", dir);
        return 1;
    }
    t0 = bench_now_ms();
    st = soak_run(dir, iterations, 2, &f, times, err, sizeof err);
    wall = bench_now_ms() - t0;
    clean(dir);
    if (st != UT_OK) {
        fprintf(stderr, "bench_soak: %s\n", err);
        free(times);
        return 1;
    }
    r = bench_stats(times, f.iterations);
    free(times);
    bench_header(suite);
    snprintf(err, sizeof err, "soak iteration (%d mixed scenes, %.1f s)", f.iterations,
             wall / 1e3);
    bench_row(&b, suite, err, r, 1, "iter/s", -1, NULL);
    printf("%-12s %10s %10s %14s %14s %13s %13s %9s %9s\n", "iterations", "median ms", "max ms",
           "live B start", "live B end", "RSS KiB start", "RSS KiB end", "fds start", "fds end");
    printf("%-12d %10.3f %10.3f %14lu %14lu %13ld %13ld %9d %9d\n", f.iterations, r.median,
           r.max, (unsigned long)f.live_start, (unsigned long)f.live_end, f.rss_start_kb,
           f.rss_end_kb, f.fds_start, f.fds_end);
    return 0;
}
