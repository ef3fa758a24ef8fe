/* bench/bench_process.c: the whole `utah render` process, `make bench` suite "process".  The
 * Newell teapot tessellated by `utah mesh --tess 40` (102,080 triangles, an 8 MB OBJ) is
 * rendered by the real CLI as a child process (fork, exec, wait: start-up, dynamic linking
 * and exit included), Gouraud at 1024 x 1024 and one thread, into PNG, PPM and RGBx, at
 * least 5 times each.  Rows: the phases its --stats line reports (parse, setup, render,
 * write), the whole process by the wall clock and its CPU time (user + system: what a
 * loaded machine does not inflate by time slicing), medians with min and max; then the
 * physical limits beside them (the OBJ read from the page cache, memcpy of 64 MiB and of
 * one 1024^2 RGBA8 image) and the targets: the PNG process in at most 100 ms, the whole
 * process at most 2x the raster time (setup + render: the drawing itself), the OBJ parsed at
 * 300 MB/s or more.  Then what lies outside the phases: the CLI's start-up and exit
 * (`utah --version`) beside an empty process (/bin/true), and a fresh 1024^2 RGBA8 image
 * made and freed through the default allocation hooks (2 MiB pages where the kernel has
 * transparent huge pages) beside the same 4 MiB through malloc and memset (4 KiB pages;
 * malloc's mmap threshold is fixed at 1 MiB, so every such block is fresh pages).  The
 * CLI is the `utah` beside this program's folder (build/utah), or $UTAH. */
#include "bench.h"
#include "utah.h"
#include <fcntl.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <stdbool.h>
#include <stddef.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define REPS_MAX 64
#define TESS 40                      /* 32 patches x 40 x 40 x 2 = 102,400 (102,080 kept) */

typedef struct phases { double parse, setup, render, write, wall, cpu; } phases;

/* User + system time of the waited-for children so far, ms. */
static double children_cpu_ms(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0)
        return 0;
    return (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
}

/* Run argv (argv[0] the program) with stdout into out_path and stderr to /dev/null; the
 * wall time from fork to its exit, or < 0 when it cannot run or exits non-zero. */
static double run_child(char *const argv[], const char *out_path)
{
    double t0 = bench_now_ms();
    int status = 0;
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        int fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int nul = open("/dev/null", O_WRONLY);
        if (fd < 0 || nul < 0 || dup2(fd, 1) < 0 || dup2(nul, 2) < 0)
            _exit(127);
        execv(argv[0], argv);
        _exit(127);
    }
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return -1;
    return bench_now_ms() - t0;
}

/* The number after "key": in the JSON line of path; -1 if absent. */
static double json_num(const char *text, const char *key)
{
    char pat[64];
    const char *p;
    snprintf(pat, sizeof pat, "\"%s\":", key);
    p = strstr(text, pat);
    return p ? atof(p + strlen(pat)) : -1;
}

static bool read_text(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f)
        return false;
    n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
    fclose(f);
    return n > 0;
}

static bench_result stats_of(const phases *p, int n, size_t field)
{
    double t[REPS_MAX];
    int i;
    for (i = 0; i < n; i++)
        t[i] = *(const double *)(const void *)((const char *)&p[i] + field);
    return bench_stats(t, n);
}

/* reps renders of obj into out; false when one fails. */
static bool time_process(const char *cli, const char *obj, const char *out, const char *log,
                         int reps, phases *p)
{
    char *argv[] = { (char *)cli, "render", (char *)obj, "-o", (char *)out, "--mode",
                     "gouraud", "-W", "1024", "-H", "1024", "--threads", "1", "--stats",
                     "--quiet", NULL };
    char text[4096];
    int r;
    for (r = 0; r < reps; r++) {
        double c0 = children_cpu_ms();
        p[r].wall = run_child(argv, log);
        p[r].cpu = children_cpu_ms() - c0;
        if (p[r].wall < 0 || !read_text(log, text, sizeof text))
            return false;
        p[r].parse = json_num(text, "parse_ms");
        p[r].setup = json_num(text, "setup_ms");
        p[r].render = json_num(text, "render_ms");
        p[r].write = json_num(text, "write_ms");
    }
    return true;
}

/* The file read whole into a buffer already touched (page-cache speed), median ms. */
static bench_result read_limit(const char *path, size_t bytes, int reps)
{
    double t[REPS_MAX];
    char *buf = malloc(bytes + 1);
    int r;
    if (buf)
        memset(buf, 0, bytes + 1);
    for (r = 0; r < reps; r++) {
        double t0 = bench_now_ms();
        FILE *f = fopen(path, "rb");
        size_t got = f && buf ? fread(buf, 1, bytes, f) : 0;
        if (f)
            fclose(f);
        t[r] = got == bytes ? bench_now_ms() - t0 : 0;
    }
    free(buf);
    return bench_stats(t, reps);
}

/* The process rows beyond the phases: start-up and exit, and fresh pages. */
static void outside_rows(bench_ctx *b, char *cli, int reps)
{
    char *ver_argv[] = { cli, "--version", NULL }, *true_argv[] = { "/bin/true", NULL };
    double t[REPS_MAX], u[REPS_MAX];
    ut_context *ctx = NULL;
    void *(*volatile set)(void *, int, size_t) = memset;
    volatile unsigned char sink = 0;
    int r, n = 0;
    for (r = 0; r < reps; r++) {
        t[r] = run_child(ver_argv, "/dev/null");
        u[r] = access(true_argv[0], X_OK) == 0 ? run_child(true_argv, "/dev/null") : 0;
    }
    bench_row(b, "process", "start-up and exit: utah --version", bench_stats(t, reps), 0, "-",
              -1, NULL);
    bench_row(b, "process", "limit: an empty process (/bin/true)", bench_stats(u, reps), 0,
              "-", -1, NULL);
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return;
    for (r = 0; r < reps; r++) {
        ut_image *img = NULL;
        char *p;
        double t0 = bench_now_ms();
        if (ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
            break;
        ut_image_free(img);
        t[r] = bench_now_ms() - t0;
        t0 = bench_now_ms();
        if (!(p = malloc((size_t)4 << 20)))
            break;
        set(p, 0, (size_t)4 << 20);                  /* through a pointer: not elided */
        sink ^= (unsigned char)p[r];
        free(p);
        u[r] = bench_now_ms() - t0;
        n++;
    }
    ut_context_destroy(ctx);
    if (n == 0 || sink)
        return;
    bench_row(b, "process", "1024^2 RGBA8 image made + freed (2 MiB pages)",
              bench_stats(t, n), 4 * 1.048576, "MB/s", -1, NULL);
    bench_row(b, "process", "  the same 4 MiB, malloc + memset (4 KiB)", bench_stats(u, n),
              4 * 1.048576, "MB/s", -1, NULL);
}

static void cli_path(const char *argv0, char *out, size_t cap)
{
    const char *env = getenv("UTAH");
    const char *slash = strrchr(argv0, '/');
    if (env && *env)
        snprintf(out, cap, "%s", env);
    else if (slash)
        snprintf(out, cap, "%.*s/../utah", (int)(slash - argv0), argv0);
    else
        snprintf(out, cap, "build/utah");
}

static void phase_rows(bench_ctx *b, const char *fmt, const phases *p, int n)
{
    static const char *const names[] = { "parse", "setup", "render", "write", "whole process",
                                         "whole process, CPU time" };
    static const size_t fields[] = { offsetof(phases, parse), offsetof(phases, setup),
                                     offsetof(phases, render), offsetof(phases, write),
                                     offsetof(phases, wall), offsetof(phases, cpu) };
    int k;
    for (k = 0; k < 6; k++) {
        char row[80];
        snprintf(row, sizeof row, "%s: %s", fmt, names[k]);
        bench_row(b, "process", row, stats_of(p, n, fields[k]), 0, "-", -1, NULL);
    }
}

int main(int argc, char **argv)
{
    static const char *const exts[] = { "png", "ppm", "rgbx" };
    bench_ctx b;
    char cli[1024], dir[] = "/tmp/utah-bench-process-XXXXXX", obj[128], out[128], log[128];
    char *mesh_argv[] = { cli, "mesh", "scenes/teapot.bpt", "-o", obj, "--tess", "40",
                          "--force", NULL };
    phases p[REPS_MAX];
    struct stat sb;
    bench_result png_wall = { 0, 0, 0 }, png_raster = { 0, 0, 0 }, rd, mc;
    double png_parse = 0, png_cpu = 0;
    int reps, k;
    bool ok = true;
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 1 << 20);    /* blocks of 1 MiB and more: fresh pages each */
#endif
    bench_init(&b, argc, argv);
    reps = b.reps < REPS_MAX ? b.reps : REPS_MAX;
    cli_path(argv[0], cli, sizeof cli);
    bench_header("process: utah render of the 102k-triangle teapot OBJ, gouraud 1024^2, "
                 "1 thread");
    if (access(cli, X_OK) != 0 || !mkdtemp(dir)) {
        printf("SKIP: no utah CLI at %s (set UTAH=PATH)\n", cli);
        return 0;
    }
    snprintf(obj, sizeof obj, "%s/teapot_100k.obj", dir);
    snprintf(log, sizeof log, "%s/stats.json", dir);
    if (run_child(mesh_argv, log) < 0 || stat(obj, &sb) != 0) {
        fprintf(stderr, "bench_process: %s mesh scenes/teapot.bpt failed\n", cli);
        rmdir(dir);
        return 1;
    }
    for (k = 0; k < 3 && ok; k++) {
        if (k == 0 && !ut_feature_available(UT_FEATURE_PNG)) {
            printf("SKIP: png rows: PNG not built in (install %s)\n",
                   ut_feature_package(UT_FEATURE_PNG));
            continue;
        }
        snprintf(out, sizeof out, "%s/x.%s", dir, exts[k]);
        ok = time_process(cli, obj, out, log, reps, p);
        if (!ok) {
            fprintf(stderr, "bench_process: %s render %s -o %s failed\n", cli, obj, out);
            break;
        }
        phase_rows(&b, exts[k], p, reps);
        if (k == 0) {
            double t[REPS_MAX];
            int r;
            png_wall = stats_of(p, reps, offsetof(phases, wall));
            png_parse = stats_of(p, reps, offsetof(phases, parse)).median;
            png_cpu = stats_of(p, reps, offsetof(phases, cpu)).median;
            for (r = 0; r < reps; r++)
                t[r] = p[r].setup + p[r].render;
            png_raster = bench_stats(t, reps);
        }
        remove(out);
    }
    rd = read_limit(obj, (size_t)sb.st_size, reps);
    bench_row(&b, "process", "limit: the OBJ read from the page cache", rd,
              (double)sb.st_size / 1e6, "MB/s", -1, NULL);
    mc = bench_memcpy_limit((size_t)64 << 20, reps);
    bench_row(&b, "process", "limit: memcpy 64 MiB", mc, 64 * 1.048576, "MB/s", -1, NULL);
    bench_row(&b, "process", "limit: memcpy one 1024^2 RGBA8 image",
              bench_memcpy_limit((size_t)4 << 20, reps), 4 * 1.048576, "MB/s", -1, NULL);
    outside_rows(&b, cli, reps);
    remove(obj);
    remove(log);
    rmdir(dir);
    if (!ok)
        return 1;
    if (png_wall.median <= 0) {
        printf("target: whole process, PNG: not measured (no PNG)\n");
        return 0;
    }
    printf("target: whole process, PNG, at most 100 ms: %s (median %.1f ms; CPU time %.1f "
           "ms)\n", png_wall.median <= 100 ? "MET" : "NOT MET", png_wall.median, png_cpu);
    printf("target: whole process at most 2x the raster time (setup + render, median %.1f ms): "
           "%s (%.2fx)\n", png_raster.median,
           png_wall.median <= 2 * png_raster.median ? "MET" : "NOT MET",
           png_raster.median > 0 ? png_wall.median / png_raster.median : 0);
    printf("target: the OBJ parsed at 300 MB/s or more: %s (%.0f MB/s, %.1f ms; the page "
           "cache gives it in %.1f ms)\n",
           png_parse > 0 && sb.st_size / 1e3 / png_parse >= 300 ? "MET" : "NOT MET",
           png_parse > 0 ? sb.st_size / 1e3 / png_parse : 0, png_parse, rd.median);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
