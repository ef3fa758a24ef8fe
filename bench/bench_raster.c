/* bench/bench_raster.c: rasterizer speed against error.
 *  - the teapot at about 1k, 10k, 100k and 1M triangles (uniform --tess 4, 13, 40, 125),
 *    256^2 and 1024^2, flat / gouraud / phong, 1 and 2 threads: ms per frame, Mtri/s, Mpix/s;
 *  - every --ss / --filter setting on the 10k teapot at 256^2 with its RMSE against a 16 x 16
 *    box-filtered reference;
 *  - Mesa's llvmpipe through OSMesa as a peer row (same mesh, size, Gouraud fixed-function
 *    lighting, LP_NUM_THREADS 1 and 2), when built with OSMesa (skipped cleanly if not);
 *  - the llvmpipe target (gouraud, the 100k and the 1k teapot at 1024^2, utah vs llvmpipe at
 *    1 and 2 threads; goals 2x and 1.5x llvmpipe's frame rate) frame by frame, so that
 *    both sides sample the same phases of a noisy machine:
 *    PAIRS x (a utah frame, an llvmpipe frame), judged by the median of the pairs' ratios;
 *    and, for reference, in alternating rounds of each side's frames back to back;
 *  - the one-thread paths (bands or immediate drawing, SSE2, AVX-512 or AVX2 rows) side by
 *    side, each with the bytes its image differs from the SSE2 bands' in.
 * Usage: bench_raster [--csv FILE] [--reps N] [--quick | --target] */
#include "bench_scenes.h"
#include "raster/raster.h"
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef UT_BENCH_OSMESA
#include <GL/osmesa.h>
#include <GL/gl.h>
#endif

/* The bytes in which two RGBA8 images of one size differ. */
static size_t bytes_differ(const ut_image *a, const ut_image *b)
{
    size_t n = 0;
    int x, y, k;
    for (y = 0; y < ut_image_height(a); y++)
        for (x = 0; x < ut_image_width(a); x++) {
            float p[4], q[4];
            ut_image_get(a, x, y, p);
            ut_image_get(b, x, y, q);
            for (k = 0; k < 4; k++)
                n += p[k] != q[k];
        }
    return n;
}

/* A unit sphere as a latitude/longitude mesh of 2 * seg * (seg / 2) triangles, seen by the
 * teapot's camera (scaled and moved to where the teapot sits). */
static ut_scene *sphere_scene(ut_context *ctx, int w, int h, int seg)
{
    ut_scene *sc = bench_teapot_patches(ctx, w, h, 4);
    ut__tess t;
    ut_mat4d s = ut_m4d_scale(2, 2, 2), tr = ut_m4d_translate(0.25, 1.2, 0);
    if (ut__tess_sphere(ctx, ut_v3d(0, 0, 0), 1, seg, &t) != UT_OK)
        exit(1);
    bench_soup_to_mesh(ctx, sc, &t);
    sc->objects[0].xf = ut_m4d_mul(&tr, &s);
    return sc;
}

static bench_result time_render(bench_ctx *b, ut_context *ctx, ut_scene *sc, ut_render_opts o,
                                ut_image *img, ut_render_stats *st)
{
    double t[64];
    int r;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        if (ut_render(ctx, sc, &o, img, st) != UT_OK) {
            fprintf(stderr, "bench_raster: %s\n", ut_last_error(ctx));
            exit(1);
        }
        t[r] = bench_now_ms() - t0;
    }
    return bench_stats(t, r);
}

#ifdef UT_BENCH_OSMESA
/* The peer: the same tessellated teapot drawn by llvmpipe with fixed-function Gouraud
 * lighting.  Runs in a child so that LP_NUM_THREADS applies to a fresh driver.  With
 * cmd < 0 the child draws reps frames and writes their median, min and max ms to fd;
 * otherwise it draws one frame per byte read from cmd and writes that frame's ms (a double)
 * to fd, until cmd closes. */
static int peer_child(int tess, int size, int reps, int fd, int cmd)
{
    ut_context *ctx = NULL;
    ut_scene *sc;
    ut__tess t;
    ut__patch_set ps;
    OSMesaContext om;
    unsigned char *buf;
    double times[64];
    int r;
    bench_result br;
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    sc = bench_teapot_patches(ctx, size, size, tess);
    ps = sc->objects[0].patches;
    if (ut__tess_patches(ctx, &ps, tess, &t) != UT_OK)
        return 1;
    om = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    buf = malloc((size_t)size * size * 4);
    if (!om || !buf || !OSMesaMakeCurrent(om, buf, GL_UNSIGNED_BYTE, size, size))
        return 1;
    glViewport(0, 0, size, size);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glShadeModel(GL_SMOOTH);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glFrustum(-0.306, 0.306, -0.306, 0.306, 1, 100);     /* 34 degrees */
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glTranslated(0, -1.2, -10);
    glRotated(-90, 1, 0, 0);
    {
        GLfloat pos[4] = { 0.5f, 0.7f, 0.5f, 0 }, dif[4] = { 0.78f, 0.75f, 0.66f, 1 };
        glLightfv(GL_LIGHT0, GL_POSITION, pos);
        glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
    }
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, t.pos);
    glNormalPointer(GL_FLOAT, 0, t.nrm);
    for (r = 0; cmd >= 0 || (r < reps && r < 64); r++) {
        double t0;
        char c;
        if (cmd >= 0 && read(cmd, &c, 1) != 1)
            break;
        t0 = bench_now_ms();
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glDrawArrays(GL_TRIANGLES, 0, (GLsizei)(3 * t.n_tris));
        glFinish();
        times[r % 64] = bench_now_ms() - t0;
        if (cmd >= 0 && write(fd, &times[r % 64], sizeof times[0]) != (ssize_t)sizeof times[0])
            return 1;
    }
    if (cmd < 0) {
        br = bench_stats(times, r);
        if (write(fd, &br, sizeof br) != (ssize_t)sizeof br)
            return 1;
    }
    OSMesaDestroyContext(om);
    free(buf);
    ut__tess_free(&t);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}

/* Fork the peer child with LP_NUM_THREADS = threads: peer_child(..., fd, cmd), after
 * closing the n_shut descriptors shut (the parent's pipe ends).  Returns the pid (< 0:
 * failed). */
static pid_t peer_fork(int tess, int size, int threads, int reps, int fd, int cmd,
                       const int *shut, int n_shut)
{
    pid_t pid = fork();
    if (pid == 0) {
        char n[8];
        int i;
        snprintf(n, sizeof n, "%d", threads);
        setenv("LP_NUM_THREADS", n, 1);
        for (i = 0; i < n_shut; i++)
            close(shut[i]);
        _exit(peer_child(tess, size, reps, fd, cmd));
    }
    return pid;
}

/* llvmpipe's frame times (median, min, max of reps) in a fresh child; false if it failed. */
static bool peer_run(int tess, int size, int threads, int reps, bench_result *br)
{
    int fds[2], status;
    pid_t pid;
    bool ok;
    if (pipe(fds) != 0)
        return false;
    pid = peer_fork(tess, size, threads, reps, fds[1], -1, &fds[0], 1);
    close(fds[1]);
    ok = pid >= 0 && read(fds[0], br, sizeof *br) == (ssize_t)sizeof *br;
    close(fds[0]);
    if (pid > 0)
        waitpid(pid, &status, 0);
    return ok;
}

static void peer_row(bench_ctx *b, int tess, int size, int threads, size_t tris)
{
    bench_result br;
    char label[96];
    snprintf(label, sizeof label, "llvmpipe gouraud %zuk tris %d^2 %dT", tris / 1000, size,
             threads);
    if (!peer_run(tess, size, threads, b->reps, &br))
        printf("%-44s skipped: the OSMesa child failed\n", label);
    else
        bench_row(b, "raster", label, br, (double)tris / 1e6, "Mtri/s", -1, "");
}

/* The same comparison in alternating rounds (each side's frames back to back, so with warm
 * caches): ROUNDS x (utah reps, llvmpipe reps in a fresh child), medians of the round
 * medians.  Printed for reference; the target is judged by the pairs (below). */
#define ROUNDS 5
static void target_rounds(bench_ctx *b, ut_context *ctx)
{
    ut_scene *sc = bench_teapot(ctx, 1024, 1024, 40);
    ut_image *img = NULL;
    size_t tris = 2 * 32 * 40 * 40;
    int th, r;
    bench_header("raster: target, gouraud 102k tris 1024^2, utah and llvmpipe in alternating "
                 "rounds (medians of round medians)");
    if (ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        exit(1);
    for (th = 1; th <= 2; th++) {
        double mu[ROUNDS], ml[ROUNDS];
        bench_result ru, rl;
        char label[96];
        for (r = 0; r < ROUNDS; r++) {
            ut_render_opts o = { 0 };
            ut_render_stats st;
            bench_result x;
            o.mode = UT_MODE_GOURAUD;
            o.threads = th;
            mu[r] = time_render(b, ctx, sc, o, img, &st).median;
            if (!peer_run(40, 1024, th, b->reps, &x)) {
                printf("llvmpipe target rounds: skipped: the OSMesa child failed\n");
                ut_image_free(img);
                ut_scene_free(sc);
                return;
            }
            ml[r] = x.median;
        }
        ru = bench_stats(mu, ROUNDS);
        rl = bench_stats(ml, ROUNDS);
        snprintf(label, sizeof label, "utah gouraud 102k tris 1024^2 %dT", th);
        bench_row(b, "raster", label, ru, (double)tris / 1e6, "Mtri/s", -1, "");
        snprintf(label, sizeof label, "llvmpipe gouraud 102k tris 1024^2 %dT", th);
        bench_row(b, "raster", label, rl, (double)tris / 1e6, "Mtri/s", -1, "");
        printf("rounds %dT: utah %.1f ms, llvmpipe %.1f ms: utah is %.2fx llvmpipe's speed\n",
               th, ru.median, rl.median, rl.median / ru.median);
    }
    ut_image_free(img);
    ut_scene_free(sc);
}
/* The llvmpipe target in pairs (see the top of the file): llvmpipe in a child that draws a
 * frame when told, utah's frame then llvmpipe's, PAIRS times; the target is judged by the
 * median over the pairs of llvmpipe's time / utah's (utah's speed relative to llvmpipe's),
 * each pair taken a moment apart, which a phase change of the machine moves far less than
 * a ratio of medians taken minutes apart. */
#define PAIRS 21
static bool peer_pairs(int tess, int size, int threads, ut_context *ctx, ut_scene *sc,
                       ut_render_opts o, ut_image *img, double *tu, double *tl, double *q)
{
    int to[2], from[2], status, r;
    pid_t pid;
    bool ok = true;
    char go = 1;
    signal(SIGPIPE, SIG_IGN);     /* a child that died: a failed write, not a killed bench */
    if (pipe(to) != 0)
        return false;
    if (pipe(from) != 0) {
        close(to[0]);
        close(to[1]);
        return false;
    }
    {
        int shut[2];
        shut[0] = to[1];
        shut[1] = from[0];
        pid = peer_fork(tess, size, threads, 0, from[1], to[0], shut, 2);
    }
    close(to[0]);
    close(from[1]);
    for (r = -2; ok && pid >= 0 && r < PAIRS; r++) {    /* two warm-up pairs */
        double t0 = bench_now_ms(), ms;
        if (ut_render(ctx, sc, &o, img, NULL) != UT_OK) {
            fprintf(stderr, "bench_raster: %s\n", ut_last_error(ctx));
            exit(1);
        }
        ms = bench_now_ms() - t0;
        ok = write(to[1], &go, 1) == 1 && read(from[0], &t0, sizeof t0) == (ssize_t)sizeof t0;
        if (ok && r >= 0) {
            tu[r] = ms;
            tl[r] = t0;
            q[r] = t0 / ms;
        }
    }
    close(to[1]);
    close(from[0]);
    if (pid > 0)
        waitpid(pid, &status, 0);
    return ok && pid >= 0;
}

/* The raster target: utah at least 2x llvmpipe's frame rate on the 102k teapot
 * and 1.5x on the fill-bound 1k teapot, 1024^2, Gouraud, at 1 and 2 threads, in pairs;
 * and, printed with it, whether utah is at least as fast as llvmpipe. */
static void target_pairs(bench_ctx *b, ut_context *ctx)
{
    static const struct { int tess; double goal; } cases[2] = { { 40, 2.0 }, { 4, 1.5 } };
    ut_image *img = NULL;
    int th, c;
    bool met_par = true, met[2] = { true, true };
    bench_header("raster: target, gouraud teapot 1024^2, utah and llvmpipe frame by frame "
                 "(the ratio: the median over the pairs)");
    if (ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        exit(1);
    for (c = 0; c < 2; c++) {
        int tess = cases[c].tess;
        size_t tris = 2 * 32 * (size_t)tess * (size_t)tess;
        ut_scene *sc = bench_teapot(ctx, 1024, 1024, tess);
        for (th = 1; th <= 2; th++) {
            double tu[PAIRS], tl[PAIRS], q[PAIRS], ratio;
            bench_result ru, rl;
            ut_render_opts o = { 0 };
            char label[96];
            o.mode = UT_MODE_GOURAUD;
            o.threads = th;
            if (!sc || !peer_pairs(tess, 1024, th, ctx, sc, o, img, tu, tl, q)) {
                printf("llvmpipe target pairs: skipped: the OSMesa child failed\n");
                ut_image_free(img);
                ut_scene_free(sc);
                return;
            }
            ru = bench_stats(tu, PAIRS);
            rl = bench_stats(tl, PAIRS);
            ratio = bench_stats(q, PAIRS).median;
            snprintf(label, sizeof label, "utah gouraud %zuk tris 1024^2 %dT", tris / 1000, th);
            bench_row(b, "raster", label, ru, (double)tris / 1e6, "Mtri/s", -1, "");
            snprintf(label, sizeof label, "llvmpipe gouraud %zuk tris 1024^2 %dT", tris / 1000,
                     th);
            bench_row(b, "raster", label, rl, (double)tris / 1e6, "Mtri/s", -1, "");
            printf("target %zuk %dT: utah %.1f ms, llvmpipe %.1f ms (medians); utah is %.2fx "
                   "llvmpipe's speed (the median of %d pairs; goal %.1fx): %s\n", tris / 1000,
                   th, ru.median, rl.median, ratio, PAIRS, cases[c].goal,
                   ratio >= cases[c].goal ? "MET" : "NOT MET");
            met[c] &= ratio >= cases[c].goal;
            met_par &= c > 0 || ratio >= 1.0;
        }
        ut_scene_free(sc);
    }
    printf("target: the float Gouraud path at least as fast as llvmpipe (100k teapot, "
           "1024^2, equal threads): %s\n", met_par ? "MET" : "NOT MET");
    printf("target: at least 2x llvmpipe on the 102k teapot (1024^2, 1 and 2 threads): %s\n",
           met[0] ? "MET" : "NOT MET");
    printf("target: at least 1.5x llvmpipe on the 1k teapot (1024^2, 1 and 2 threads): %s\n",
           met[1] ? "MET" : "NOT MET");
    ut_image_free(img);
}
#endif

static double cpu_ms(void)       /* the process's CPU time */
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* The one-thread float path's speed-ups, each off and on, taken in turn frame by frame: the
 * triangles drawn through 16-row bands or immediately as they are prepared, and rows of SSE2
 * lanes or the widest the CPU has (AVX-512 or AVX2), and the AVX2 rows where AVX-512 is there
 * too.  The error column: the bytes that differ from the bands' SSE2 image (0: identical).
 * Then the stages of the bands' frames (wide rows) and the immediate frame's CPU time. */
#define N_ROWS_VARIANTS 6
static void path_rows(bench_ctx *b, ut_context *ctx)
{
    static const char *const names[N_ROWS_VARIANTS] = {
        "bands, SSE2 rows", "bands, wide rows", "bands, AVX2 rows",
        "immediate, SSE2 rows", "immediate, wide rows", "immediate, AVX2 rows" };
    const char *wide = ut__raster_wide();
    ut_scene *sc = bench_teapot(ctx, 1024, 1024, 40);
    ut_image *img = NULL, *ref = NULL;
    double t[N_ROWS_VARIANTS][64], differ[N_ROWS_VARIANTS] = { 0 };
    double stage[3][64];    /* bands, wide rows: setup_ms, render_ms; immediate: CPU ms */
    int v, r, n = b->reps < 12 ? 12 : b->reps < 64 ? b->reps & ~1 : 64;
    bool avx2_too = wide && !strcmp(wide, "AVX-512");
    bench_header("raster: the 1-thread paths, gouraud 102k tris 1024^2 (identical images)");
    if (ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK ||
        ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK)
        exit(1);
    printf("wide rows: %s\n", wide ? wide : "none on this CPU or build: those rows take the "
           "SSE2 rows");
    /* rounds of each variant's frames, 2 in a block after an untimed one (a variant's
     * first frame after another's pays for the allocator's change of mind: the bands keep
     * 17.5 MB of triangles, immediate drawing a 4 MB depth buffer), so that every variant
     * samples every phase of a noisy machine */
    for (r = 0; r + 1 < n || r == 0; r += 2)
        for (v = 0; v < N_ROWS_VARIANTS; v++) {
            int k;
            ut_render_opts o = { 0 };
            if (v % 3 == 2 && !avx2_too)
                continue;
            o.mode = UT_MODE_GOURAUD;
            o.threads = 1;
            ut__test_switch(ctx, "immediate", v >= 3);
            ut__test_switch(ctx, "wide-rows", v % 3 != 0);
            ut__test_switch(ctx, "avx512-rows", v % 3 != 2);
            for (k = -1; k < 2 && r + k < n; k++) {
                ut_render_stats st;
                double t0 = bench_now_ms(), c0 = cpu_ms();
                if (ut_render(ctx, sc, &o, v ? img : ref, &st) != UT_OK) {
                    fprintf(stderr, "bench_raster: %s\n", ut_last_error(ctx));
                    exit(1);
                }
                if (k < 0)
                    continue;
                t[v][r + k] = bench_now_ms() - t0;
                if (v == 1) {
                    stage[0][r + k] = st.setup_ms;
                    stage[1][r + k] = st.render_ms;
                } else if (v == 4) {
                    stage[2][r + k] = cpu_ms() - c0;
                }
            }
            if (v && r == 0)
                differ[v] = (double)bytes_differ(ref, img);
        }
    ut__test_switch(ctx, "immediate", true);
    ut__test_switch(ctx, "wide-rows", true);
    ut__test_switch(ctx, "avx512-rows", true);
    for (v = 0; v < N_ROWS_VARIANTS; v++) {
        char label[96];
        if (v % 3 == 2 && !avx2_too)
            continue;
        snprintf(label, sizeof label, "gouraud 1T %s%s%s%s", names[v], v % 3 == 1 ? " (" : "",
                 v % 3 == 1 ? (wide ? wide : "SSE2") : "", v % 3 == 1 ? ")" : "");
        bench_row(b, "raster", label, bench_stats(t[v], n), 2 * 32 * 40 * 40 / 1e6, "Mtri/s",
                  differ[v], "bytes differ");
    }
    /* where a frame's time goes: the bands' vertex stage (with boxes) and raster, wall; the
     * immediate frame in CPU time (a loaded machine inflates wall times) */
    bench_row(b, "raster", "gouraud 1T bands: vertex stage (setup_ms)", bench_stats(stage[0], n),
              2 * 32 * 40 * 40 / 1e6, "Mtri/s", -1, "");
    bench_row(b, "raster", "gouraud 1T bands: raster (render_ms)", bench_stats(stage[1], n),
              2 * 32 * 40 * 40 / 1e6, "Mtri/s", -1, "");
    bench_row(b, "raster", "gouraud 1T immediate, wide rows: CPU ms", bench_stats(stage[2], n),
              2 * 32 * 40 * 40 / 1e6, "Mtri/s", differ[4], "bytes differ");
    ut_image_free(img);
    ut_image_free(ref);
    ut_scene_free(sc);
}

/* The tables in the order they are printed (long: one row after another, each a few lines of
 * options, a timing and an error). */
/* The supersampling rows: the in-pixel weights at each N (tent3 and tent5 differ only at
 * N = 5), and the whole-pixel blurs after a box resolve. */
typedef struct ss_row { int ss; ut_filter f; const char *name; } ss_row;
static const ss_row ss_all[] = {
    { 1, UT_FILTER_BOX, "box" }, { 1, UT_FILTER_BLUR3, "blur3" },
    { 1, UT_FILTER_BLUR5, "blur5" }, { 2, UT_FILTER_BOX, "box" },
    { 3, UT_FILTER_BOX, "box" }, { 3, UT_FILTER_TENT3, "tent3" },
    { 4, UT_FILTER_BOX, "box" }, { 4, UT_FILTER_TENT3, "tent3" },
    { 4, UT_FILTER_BLUR3, "blur3" }, { 4, UT_FILTER_BLUR5, "blur5" },
    { 5, UT_FILTER_BOX, "box" }, { 5, UT_FILTER_TENT3, "tent3" },
    { 5, UT_FILTER_TENT5, "tent5" }, { 8, UT_FILTER_BOX, "box" },
    { 8, UT_FILTER_TENT3, "tent3" },
};
static const ss_row ss_tent[] = {
    { 3, UT_FILTER_TENT3, "tent3" }, { 4, UT_FILTER_TENT3, "tent3" },
    { 5, UT_FILTER_TENT3, "tent3" }, { 5, UT_FILTER_TENT5, "tent5" },
    { 8, UT_FILTER_TENT3, "tent3" },
};

/* rows[0..n) on the 10k teapot, each with its RMSE against the reference: exact area
 * coverage (--aa area; then first a row of its own time, with its RMSE against --ss 16
 * box), or --ss 16 with ref_filter */
static int ss_rows(bench_ctx *b, ut_context *ctx, bool area, ut_filter ref_filter,
                   const ss_row *rows, size_t n)
{
    ut_scene *sc = bench_teapot(ctx, 256, 256, 13);
    ut_image *ref = NULL, *img = NULL;
    ut_render_opts o = { 0 };
    ut_render_stats st;
    size_t k;
    int rc = 1;
    o.mode = UT_MODE_GOURAUD;
    o.raster.supersample = area ? 1 : 16;
    o.raster.filter = area ? UT_FILTER_BOX : ref_filter;
    o.raster.aa = area ? UT_AA_AREA : UT_AA_SAMPLES;
    if (!sc || ut_image_create(ctx, 256, 256, UT_PIXEL_FORMAT_RGBAF32, &ref) != UT_OK ||
        ut_image_create(ctx, 256, 256, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK ||
        ut_render(ctx, sc, &o, ref, &st) != UT_OK)
        goto done;
    if (area) {
        ut_diff d;
        bench_result r = time_render(b, ctx, sc, o, ref, &st);
        ut_render_opts o16 = o;
        o16.raster.aa = UT_AA_SAMPLES;
        o16.raster.supersample = 16;
        if (ut_render(ctx, sc, &o16, img, &st) != UT_OK || ut_image_diff(img, ref, &d) != UT_OK)
            goto done;
        bench_row(b, "supersample", "--aa area (rmse: --ss 16 box)", r, 256.0 * 256 / 1e6,
                  "Mpix/s", d.rmse_all, "rmse");
        o.raster.aa = UT_AA_SAMPLES;
    }
    for (k = 0; k < n; k++) {
        ut_diff d;
        char label[96];
        bench_result r;
        o.raster.supersample = rows[k].ss;
        o.raster.filter = rows[k].f;
        r = time_render(b, ctx, sc, o, img, &st);
        if (ut_image_diff(img, ref, &d) != UT_OK)
            goto done;
        snprintf(label, sizeof label, "--ss %d --filter %s", rows[k].ss, rows[k].name);
        bench_row(b, "supersample", label, r, 256.0 * 256 / 1e6, "Mpix/s", d.rmse_all, "rmse");
    }
    rc = 0;
done:
    ut_image_free(ref);
    ut_image_free(img);
    ut_scene_free(sc);
    return rc;
}

/* --aa area and --ss 4 box on the teapot at about 1k, 10k and 100k triangles (quick: not
 * 100k): times, and the supersampled image's RMSE against the exact one. */
static int area_rows(bench_ctx *b, ut_context *ctx, bool quick)
{
    static const int tess[3] = { 4, 13, 40 };
    int i, k;
    for (i = 0; i < (quick ? 2 : 3); i++) {
        ut_scene *sc = bench_teapot(ctx, 256, 256, tess[i]);
        ut_image *area = NULL, *img = NULL;
        ut_render_stats st;
        ut_diff d;
        if (!sc || ut_image_create(ctx, 256, 256, UT_PIXEL_FORMAT_RGBAF32, &area) != UT_OK ||
            ut_image_create(ctx, 256, 256, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK)
            return 1;
        for (k = 0; k < 2; k++) {
            ut_render_opts o = { 0 };
            bench_result r;
            char label[96];
            o.mode = UT_MODE_GOURAUD;
            o.raster.aa = k ? UT_AA_SAMPLES : UT_AA_AREA;
            o.raster.supersample = k ? 4 : 1;
            r = time_render(b, ctx, sc, o, k ? img : area, &st);
            if (k && ut_image_diff(img, area, &d) != UT_OK)
                return 1;
            snprintf(label, sizeof label, "%6.1fk tris %s", (double)st.raster.triangles_in / 1000,
                     k ? "--ss 4" : "--aa area");
            bench_row(b, "area", label, r, 256.0 * 256 / 1e6, "Mpix/s", k ? d.rmse_all : -1,
                      k ? "rmse" : "");
        }
        ut_image_free(area);
        ut_image_free(img);
        ut_scene_free(sc);
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const int tess[4] = { 4, 13, 40, 125 }, sizes[2] = { 256, 1024 };
    static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_context_desc cd;
    int i, s, m, th;
    bool quick = false, target_only = false;
    memset(&cd, 0, sizeof cd);
    cd.threads = 2;
    for (i = 1; i < argc; i++) {
        quick |= !strcmp(argv[i], "--quick");
        target_only |= !strcmp(argv[i], "--target");
    }
    bench_init(&b, argc, argv);
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    if (target_only) {
        path_rows(&b, ctx);
#ifdef UT_BENCH_OSMESA
        target_rounds(&b, ctx);
        target_pairs(&b, ctx);
#else
        printf("target: skipped: built without OSMesa (apt-get install libosmesa6-dev)\n");
#endif
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("raster: teapot, ms per frame (Mtri/s; Mpix/s of shaded samples after the row)");
    for (i = 0; i < (quick ? 2 : 4); i++)
        for (s = 0; s < 2; s++) {
            ut_scene *sc = bench_teapot(ctx, sizes[s], sizes[s], tess[i]);
            ut_image *img = NULL;
            if (ut_image_create(ctx, sizes[s], sizes[s], UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
                return 1;
            for (m = 0; m < 3; m++)
                for (th = 1; th <= 2; th++) {
                    ut_render_stats st;
                    ut_render_opts o = { 0 };
                    bench_result r;
                    char label[96];
                    o.mode = modes[m];
                    o.threads = th;
                    /* the 1M-triangle rows: gouraud only, to keep make bench short */
                    if (i == 3 && modes[m] != UT_MODE_GOURAUD)
                        continue;
                    r = time_render(&b, ctx, sc, o, img, &st);
                    snprintf(label, sizeof label, "%-7s %6.1fk tris %4d^2 %dT",
                             ut_mode_name(o.mode), (double)st.raster.triangles_in / 1000, sizes[s],
                             th);
                    bench_row(&b, "raster", label, r, (double)st.raster.triangles_in / 1e6,
                              "Mtri/s", -1, "");
                    printf("%-44s %10s %10s %10s %12.2f Mpix/s\n", "", "", "", "",
                           (double)st.raster.pixels_shaded / 1e6 / (r.median / 1e3));
                }
#ifdef UT_BENCH_OSMESA
            if (i == 2 || i == 3)
                for (th = 1; th <= 2; th++) {
                    peer_row(&b, tess[i], sizes[s], th, 2 * 32 * (size_t)tess[i] * tess[i]);
                }
#else
            if (i == 2 && s == 1)
                printf("%-44s skipped: built without OSMesa (apt-get install libosmesa6-dev)\n",
                       "llvmpipe peer");
#endif
            ut_image_free(img);
            ut_scene_free(sc);
        }

    if (!quick)
        path_rows(&b, ctx);
#ifdef UT_BENCH_OSMESA
    if (!quick) {
        target_rounds(&b, ctx);
        target_pairs(&b, ctx);
    }
#endif

    bench_header("raster: sphere, gouraud, 1024^2");
    {
        static const int segs[3] = { 32, 100, 316 };     /* about 1k, 10k, 100k triangles */
        for (i = 0; i < (quick ? 2 : 3); i++) {
            ut_scene *sc = sphere_scene(ctx, 1024, 1024, segs[i]);
            ut_image *img = NULL;
            if (ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
                return 1;
            for (th = 1; th <= 2; th++) {
                ut_render_stats st;
                ut_render_opts o = { 0 };
                bench_result r;
                char label[96];
                o.mode = UT_MODE_GOURAUD;
                o.threads = th;
                r = time_render(&b, ctx, sc, o, img, &st);
                snprintf(label, sizeof label, "sphere  %6.1fk tris 1024^2 %dT",
                         (double)st.raster.triangles_in / 1000, th);
                bench_row(&b, "raster", label, r, (double)st.raster.triangles_in / 1e6, "Mtri/s",
                          -1, "");
            }
            ut_image_free(img);
            ut_scene_free(sc);
        }
    }

    bench_header("raster: supersampling, teapot 10k tris 256^2 gouraud, RMSE vs exact area");
    if (ss_rows(&b, ctx, true, UT_FILTER_BOX, ss_all, sizeof ss_all / sizeof ss_all[0]) != 0)
        return 1;
    /* a weighted filter converges to its own continuous kernel, not to the box area */
    bench_header("raster: tent filters, teapot 10k tris 256^2 gouraud, RMSE vs 16x16 tent3");
    if (ss_rows(&b, ctx, false, UT_FILTER_TENT3, ss_tent, sizeof ss_tent / sizeof ss_tent[0]) !=
        0)
        return 1;
    bench_header("raster: exact area coverage, teapot 256^2 gouraud, RMSE of --ss 4 vs it");
    if (area_rows(&b, ctx, quick) != 0)
        return 1;
    ut_context_destroy(ctx);
    return 0;
}
