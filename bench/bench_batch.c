/* bench/bench_batch.c: what batch renders cost beyond the frames' own work, `make bench`
 * suite "batch" (docs/batch.md, "Scale").  The real CLI (build/utah beside this program's
 * folder, or $UTAH) runs as child processes, timed from fork to exit (wall, and the CPU time
 * of user + system, which a loaded machine does not inflate):
 * - an animation, scenes/teapot_turn.utah at 160 x 120, 48 frames: one process for the
 *   sequence against 48 one-frame processes (the error: frames whose bytes differ between the
 *   two, must be 0); ms per frame;
 * - an unanimated scene (scenes/cube.utah) as 200 frames at 64 x 48: drawn once and written
 *   200 times; ms per frame;
 * - the cost of one process: `utah render scenes/cube.utah` at 1 x 1 (start-up, load, write);
 * - `utah stitch` of 16 parts (4 x 4 regions of a 4096 x 4096 flat cube render, made
 *   beforehand) into PPM and into PNG: Mpixel/s and the process's peak resident memory, the
 *   error being the pixels of the stitched frame that differ from the whole frame rendered
 *   at once (must be 0).
 * Usage: bench_batch [--csv FILE] [--reps N] */
#define _DEFAULT_SOURCE              /* wait4: the one child's peak memory */
#include "bench_proc.h"
#include "utah.h"
#include <stdarg.h>
#include <sys/stat.h>

#define MAX_ARGS 40
#define ANIM_FRAMES 48
#define STILL_FRAMES 200
#define BIG 4096

/* Runs CLI with the NULL-terminated arguments (stdout and stderr to /dev/null); its wall and
 * CPU ms and its peak resident KiB. */
static bool run_cli(const char *cli, double *wall, double *cpu, long *rss_kib, ...)
{
    char *argv[MAX_ARGS + 2];
    int n = 0, status = 0;
    double t0, c0;
    pid_t pid;
    struct rusage ru;
    va_list ap;
    argv[n++] = (char *)cli;
    va_start(ap, rss_kib);
    while (n <= MAX_ARGS && (argv[n] = va_arg(ap, char *)) != NULL)
        n++;
    va_end(ap);
    argv[n] = NULL;
    t0 = bench_now_ms();
    c0 = children_cpu_ms();
    pid = fork();
    if (pid == 0) {
        int fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
        }
        execv(cli, argv);
        _exit(127);
    }
    if (pid < 0 || wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0)
        return false;
    if (wall)
        *wall = bench_now_ms() - t0;
    if (cpu)
        *cpu = children_cpu_ms() - c0;
    if (rss_kib)
        *rss_kib = ru.ru_maxrss;
    return true;
}

/* Two files' bytes equal. */
static bool same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    bool same = fa && fb;
    int ca, cb;
    while (same) {
        ca = getc(fa);
        cb = getc(fb);
        if (ca != cb)
            same = false;
        if (ca == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* Pixels that differ between two image files of the same size (all of them when either
 * cannot be read or the sizes differ). */
static double differing_pixels(ut_context *ctx, const char *a, const char *b)
{
    ut_image *ia = NULL, *ib = NULL;
    double bad = (double)BIG * BIG;
    if (ut_image_read(ctx, a, &ia) == UT_OK && ut_image_read(ctx, b, &ib) == UT_OK &&
        ut_image_width(ia) == ut_image_width(ib) && ut_image_height(ia) == ut_image_height(ib) &&
        ut_image_format(ia) == ut_image_format(ib) &&
        ut_image_stride(ia) == ut_image_stride(ib)) {
        const unsigned char *pa = ut_image_cdata(ia), *pb = ut_image_cdata(ib);
        size_t stride = ut_image_stride(ia), bpp = stride / (size_t)ut_image_width(ia);
        size_t i, n = (size_t)ut_image_width(ia) * (size_t)ut_image_height(ia);
        bad = 0;
        for (i = 0; i < n; i++)
            bad += memcmp(pa + i * bpp, pb + i * bpp, bpp) != 0;
    }
    ut_image_free(ia);
    ut_image_free(ib);
    return bad;
}

static void row_of(bench_ctx *b, const char *name, double *t, int reps, double work,
                   const char *unit, double err, const char *err_unit)
{
    bench_row(b, "batch", name, bench_stats(t, reps), work, unit, err, err_unit);
}

/* The animation rows: one process for the sequence, then one process per frame. */
static void anim_rows(bench_ctx *b, const char *cli, const char *dir)
{
    double wall[64], cpu[64], pwall[64], pcpu[64];
    char one[512], many[512], fa[600], fb[600], num[16];
    int r, f, reps = b->reps < 64 ? b->reps : 64, bad = 0;
    bool ok = true;
    snprintf(one, sizeof one, "%s/one%%04d.ppm", dir);
    snprintf(many, sizeof many, "%s/many%%04d.ppm", dir);
    for (r = 0; r < reps && ok; r++) {
        double w = 0, c = 0;
        ok = run_cli(cli, &wall[r], &cpu[r], NULL, "render", "scenes/teapot_turn.utah",
                     "--frames", "1-48", "-o", one, "-W", "160", "-H", "120", "--threads", "1",
                     "--quiet", (char *)NULL);
        for (f = 1; f <= ANIM_FRAMES && ok; f++) {
            double fw, fc;
            snprintf(num, sizeof num, "%d", f);
            ok = run_cli(cli, &fw, &fc, NULL, "render", "scenes/teapot_turn.utah", "--frames",
                         "1-48", "--frame", num, "-o", many, "-W", "160", "-H", "120",
                         "--threads", "1", "--quiet", (char *)NULL);
            w += fw;
            c += fc;
        }
        pwall[r] = w;
        pcpu[r] = c;
    }
    if (!ok) {
        printf("(animation rows skipped: %s failed on scenes/teapot_turn.utah)\n", cli);
        return;
    }
    for (f = 1; f <= ANIM_FRAMES; f++) {
        snprintf(fa, sizeof fa, "%s/one%04d.ppm", dir, f);
        snprintf(fb, sizeof fb, "%s/many%04d.ppm", dir, f);
        bad += !same_file(fa, fb);
    }
    for (r = 0; r < reps; r++) {
        wall[r] /= ANIM_FRAMES;
        cpu[r] /= ANIM_FRAMES;
        pwall[r] /= ANIM_FRAMES;
        pcpu[r] /= ANIM_FRAMES;
    }
    row_of(b, "turn 160x120 x48, 1 process, wall/frame", wall, reps, 1, "frames/s",
           bad, "frames differ");
    row_of(b, "turn 160x120 x48, 1 process, CPU/frame", cpu, reps, 1, "frames/s",
           bad, "frames differ");
    row_of(b, "turn 160x120 x48, 48 procs, wall/frame", pwall, reps, 1, "frames/s",
           bad, "frames differ");
    row_of(b, "turn 160x120 x48, 48 procs, CPU/frame", pcpu, reps, 1, "frames/s",
           bad, "frames differ");
}

/* An unanimated scene as 200 frames, and one process at 1 x 1. */
static void still_rows(bench_ctx *b, const char *cli, const char *dir)
{
    double wall[64], cpu[64], w1[64], c1[64];
    char seq[512], px[512];
    int r, reps = b->reps < 64 ? b->reps : 64;
    bool ok = true;
    snprintf(seq, sizeof seq, "%s/still%%04d.ppm", dir);
    snprintf(px, sizeof px, "%s/px.ppm", dir);
    for (r = 0; r < reps && ok; r++) {
        ok = run_cli(cli, &wall[r], &cpu[r], NULL, "render", "scenes/cube.utah", "--frames",
                     "1-200", "-o", seq, "-W", "64", "-H", "48", "--threads", "1", "--quiet",
                     (char *)NULL) &&
             run_cli(cli, &w1[r], &c1[r], NULL, "render", "scenes/cube.utah", "-o", px, "-W",
                     "1", "-H", "1", "--threads", "1", "--quiet", (char *)NULL);
        wall[r] /= STILL_FRAMES;
        cpu[r] /= STILL_FRAMES;
    }
    if (!ok) {
        printf("(still-scene rows skipped: %s failed on scenes/cube.utah)\n", cli);
        return;
    }
    row_of(b, "cube 64x48 still x200, wall/frame", wall, reps, 1, "frames/s", -1, NULL);
    row_of(b, "cube 64x48 still x200, CPU/frame", cpu, reps, 1, "frames/s", -1, NULL);
    row_of(b, "one process: cube 1x1, wall", w1, reps, 1, "proc/s", -1, NULL);
    row_of(b, "one process: cube 1x1, CPU", c1, reps, 1, "proc/s", -1, NULL);
}

/* 16 region parts of the 4096^2 frame and the whole frame, EXT (ppm or png); false on a
 * failure. */
static bool make_parts(const char *cli, const char *dir, const char *ext, char parts[16][512],
                       char *whole, size_t whole_size)
{
    int i, step = BIG / 4;
    char size[16];
    snprintf(size, sizeof size, "%d", BIG);
    snprintf(whole, whole_size, "%s/whole.%s", dir, ext);
    if (!run_cli(cli, NULL, NULL, NULL, "render", "scenes/cube.utah", "-o", whole, "-W", size,
                 "-H", size, "--mode", "flat", "--quiet", (char *)NULL))
        return false;
    for (i = 0; i < 16; i++) {
        char reg[64];
        int x = i % 4 * step, y = i / 4 * step;
        snprintf(parts[i], 512, "%s/part%02d.%s", dir, i, ext);
        snprintf(reg, sizeof reg, "%d,%d,%d,%d", x, y, x + step, y + step);
        if (!run_cli(cli, NULL, NULL, NULL, "render", "scenes/cube.utah", "-o", parts[i], "-W",
                     size, "-H", size, "--mode", "flat", "--region", reg, "--quiet",
                     (char *)NULL))
            return false;
    }
    return true;
}

static void stitch_rows(bench_ctx *b, const char *cli, const char *dir, ut_context *ctx)
{
    static const char *const exts[] = { "ppm", "png" };
    size_t e;
    for (e = 0; e < 2; e++) {
        char parts[16][512], whole[512], out[512], name[96];
        double wall[64], cpu[64], bad;
        long rss = 0;
        int r, reps = b->reps < 64 ? b->reps : 64;
        bool ok = make_parts(cli, dir, exts[e], parts, whole, sizeof whole);
        snprintf(out, sizeof out, "%s/stitched.%s", dir, exts[e]);
        for (r = 0; r < reps && ok; r++)
            ok = run_cli(cli, &wall[r], &cpu[r], &rss, "stitch", out, parts[0], parts[1],
                         parts[2], parts[3], parts[4], parts[5], parts[6], parts[7], parts[8],
                         parts[9], parts[10], parts[11], parts[12], parts[13], parts[14],
                         parts[15], (char *)NULL);
        if (!ok) {
            printf("(stitch %s rows skipped: %s failed; a build without libpng writes no PNG)\n",
                   exts[e], cli);
            continue;
        }
        bad = differing_pixels(ctx, out, whole);
        snprintf(name, sizeof name, "stitch 16 -> 4096^2 %s, wall, %ld MiB", exts[e],
                 rss / 1024);
        row_of(b, name, wall, reps, (double)BIG * BIG / 1e6, "Mpix/s", bad, "px differ");
        snprintf(name, sizeof name, "stitch 16 -> 4096^2 %s, CPU", exts[e]);
        row_of(b, name, cpu, reps, (double)BIG * BIG / 1e6, "Mpix/s", bad, "px differ");
    }
}

int main(int argc, char **argv)
{
    bench_ctx b;
    char cli[4096], dir[] = "/tmp/utah-bench-batch-XXXXXX", cmd[600];
    const char *env = getenv("UTAH"), *slash = strrchr(argv[0], '/');
    ut_context *ctx = NULL;
    bench_init(&b, argc, argv);
    if (env && *env)
        snprintf(cli, sizeof cli, "%s", env);
    else if (slash)
        snprintf(cli, sizeof cli, "%.*s/../utah", (int)(slash - argv[0]), argv[0]);
    else
        snprintf(cli, sizeof cli, "build/utah");
    bench_header("batch: animation, still frames, process cost, stitch (the CLI as a child)");
    if (access(cli, X_OK) != 0 || !mkdtemp(dir)) {
        printf("SKIP: no utah CLI at %s (set UTAH=PATH) or no temporary folder\n", cli);
        return 0;
    }
    if (ut_context_create(NULL, &ctx) != UT_OK) {
        fprintf(stderr, "bench_batch: no context\n");
        return 1;
    }
    anim_rows(&b, cli, dir);
    still_rows(&b, cli, dir);
    stitch_rows(&b, cli, dir, ctx);
    ut_context_destroy(ctx);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "bench_batch: could not remove %s\n", dir);
    return 0;
}
