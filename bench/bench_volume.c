/* bench/bench_volume.c: the volume ray caster and marching cubes, speed against error.
 *  - CThead (scenes/cthead.utah, its data from ../shared/data) at 512^2: composite at steps
 *    1, 0.5, 0.25 (trilinear), nearest and tricubic at 0.5, skipping off, --engine cl;
 *    steps 0.25 ... 16 on 1 and on 2 threads, each beside VTK's mapper on as many threads;
 *    MIP and iso, also on --engine cl; each fast row with its RMSE against
 *    --path ref (the same method and filter at 1/16-voxel steps, rendered once and timed
 *    once: a note line, not a row; tricubic is measured against the trilinear reference,
 *    and so is splatting, on all threads and on one);
 *  - marching cubes on Marschner-Lobb 41^3 and 128^3 (iso 0.5) and on CThead (iso 1500),
 *    all threads and (CThead) one: ms and triangles, and on the sphere field 128^3 the
 *    relative area error; the plain Lorensen-Cline table (--mc lorensen) beside the
 *    decider on Marschner-Lobb 128^3, the sphere, CThead and 64^3 of noise (where the
 *    interior test makes tubes).
 *  - the peers, through bench/volume_peer.py (python3, VTK, scikit-image; docs/volume.md):
 *    vtkFixedPointVolumeRayCastMapper on CThead (time, RMSE against --path ref; its target
 *    line judged by the median of VTK_PAIRS pairs of one utah and one VTK frame) and
 *    marching cubes on one thread beside vtkFlyingEdges3D and scikit-image on
 *    Marschner-Lobb 41^3, 128^3, 256^3 and CThead, each with its target line, judged by
 *    the median of three paired rounds (a block of utah runs, VTK's runs, the next block:
 *    a change of the host's speed between the two sides shows in one round, not in the
 *    verdict); each one-thread utah row also through the general per-cell path (no
 *    one-loop case table), with the default mesh's largest position or normal difference
 *    from it.
 * Without the CThead data, python3 or a module their rows are skipped with the reason.
 * Usage: bench_volume [--csv FILE] [--reps N] [--quick] [--target] [--mc-target]
 * (--quick: 256^2; --target: only the reference, the step rows and the ray caster's target
 * lines; --mc-target: only the one-thread marching cubes rows beside the peers) */
#include "bench_scenes.h"
#include "scene/scene_impl.h"
#include "scene/volume.h"
#include "volume/volume.h"
#include <unistd.h>

#define SUITE "volume"

static void render_ref(ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_image *ref,
                       const char *name)
{
    double t0 = bench_now_ms();
    o.raster.path = UT_PATH_REF;
    if (ut_render(ctx, sc, &o, ref, NULL) != UT_OK) {
        fprintf(stderr, "bench_volume: %s\n", ut_last_error(ctx));
        exit(1);
    }
    printf("%-44s %10.3f ms (one run: the yardstick)\n", name, bench_now_ms() - t0);
}

/* One timed row of opts o, its error against ref; its median ms (-1 when skipped) and, with
 * err, its RMSE into *err. */
static double row_err(bench_ctx *b, ut_context *ctx, ut_scene *sc, ut_render_opts o,
                      ut_image *img, const ut_image *ref, const char *name, int size,
                      double *err)
{
    bench_result r;
    double rmse, max_abs, pct;
    if (!bench_time_render(b, ctx, sc, o, img, &r)) {
        printf("%-44s skipped: %s\n", name, ut_last_error(ctx));
        return -1;
    }
    bench_compare(img, ref, &rmse, &max_abs, &pct);
    bench_row(b, SUITE, name, r, (double)size * size / 1e6, "Mray/s", rmse, "rmse");
    printf("%-44s max abs %.3g, %.3f%% pixels off by > 1/255\n", "", max_abs, pct);
    if (err)
        *err = rmse;
    return r.median;
}

static void row(bench_ctx *b, ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_image *img,
                const ut_image *ref, const char *name, int size)
{
    (void)row_err(b, ctx, sc, o, img, ref, name, size, NULL);
}

/* The same row on --engine cl (the OpenCL device's own threads: PoCL runs one per core),
 * against the same reference; skipped with the reason without a platform. */
static void cl_row(bench_ctx *b, ut_context *ctx, ut_scene *sc, ut_render_opts o,
                   ut_image *img, const ut_image *ref, const char *what, int size)
{
    char name[96];
    o.engine.kind = UT_ENGINE_CL;
    snprintf(name, sizeof name, "cthead %d %s --engine cl", size, what);
    row(b, ctx, sc, o, img, ref, name, size);
}

/* ---- the peers: bench/volume_peer.py (VTK, scikit-image), fed through a temporary
 * directory: the volume as a raw file (u16 as stored, anything else as f32, native byte
 * order, x fastest) and the rest as JSON; the script times only the render or extract
 * calls and prints "NAME ms MEDIAN MIN MAX tris COUNT" or "NAME skipped: REASON". */
typedef struct peer {
    char dir[32];                 /* the temporary directory; "" when the peers are off */
    char why[96];                 /* why they are off */
    char raw[64], json[64], img[64];
} peer;

typedef struct peer_line {
    char         name[48];
    bench_result r;
    long         tris;
    double       cpu;             /* the median CPU ms of the calling thread (-1: none) */
} peer_line;

static void peer_open(peer *p)
{
    memset(p, 0, sizeof *p);
    if (system("command -v python3 >/dev/null 2>&1") != 0) {
        snprintf(p->why, sizeof p->why, "python3 is absent");
        return;
    }
    strcpy(p->dir, "/tmp/utah_peer_XXXXXX");
    if (!mkdtemp(p->dir)) {
        snprintf(p->why, sizeof p->why, "no temporary directory");
        p->dir[0] = '\0';
        return;
    }
    snprintf(p->raw, sizeof p->raw, "%s/volume.raw", p->dir);
    snprintf(p->json, sizeof p->json, "%s/peer.json", p->dir);
    snprintf(p->img, sizeof p->img, "%s/image.f32", p->dir);
}

static void peer_close(peer *p)
{
    if (!p->dir[0])
        return;
    remove(p->raw);
    remove(p->json);
    remove(p->img);
    rmdir(p->dir);
}

/* Volume 0 of sc into p->raw, and the JSON's volume fields (dims, dtype, spacing, origin,
 * reps, iso) into f, left open for the caller's fields and the closing brace. */
static FILE *peer_volume(const peer *p, const ut_scene *sc, int reps, double iso)
{
    const ut__volume *v = sc->volumes[0];
    FILE *f = fopen(p->raw, "wb");
    size_t i, ok = 1;
    bool u16 = v->type == UT_VOXEL_U16;
    if (!f)
        return NULL;
    if (u16)
        ok = fwrite(v->data, 2, v->count, f) == v->count;
    for (i = 0; !u16 && ok && i < v->count; i++) {
        float x = (float)ut__voxel(v, i);
        ok = fwrite(&x, sizeof x, 1, f) == 1;
    }
    if (fclose(f) != 0 || !ok || !(f = fopen(p->json, "w")))
        return NULL;
    fprintf(f, "{\"dims\": [%d, %d, %d], \"dtype\": \"%s\", \"reps\": %d, \"iso\": %.17g,\n",
            v->n[0], v->n[1], v->n[2], u16 ? "u16" : "f32", reps, iso);
    fprintf(f, " \"spacing\": [%.17g, %.17g, %.17g], \"origin\": [%.17g, %.17g, %.17g]",
            v->i2w.m[0][0], v->i2w.m[1][1], v->i2w.m[2][2], v->i2w.m[0][3], v->i2w.m[1][3],
            v->i2w.m[2][3]);
    return f;
}

/* Runs the script's mode; its lines into out (at most max), the skipped ones printed. */
static int peer_run(const peer *p, const char *mode, peer_line *out, int max)
{
    char cmd[256], line[256];
    int n = 0, st;
    FILE *f;
    snprintf(cmd, sizeof cmd, "python3 bench/volume_peer.py %s %s %s %s 2>/dev/null", mode,
             p->raw, p->json, strcmp(mode, "render") ? "" : p->img);
    if (!(f = popen(cmd, "r"))) {
        printf("%-44s skipped: cannot run python3\n", mode);
        return 0;
    }
    while (fgets(line, sizeof line, f)) {
        peer_line *l = &out[n];
        line[strcspn(line, "\n")] = '\0';
        l->cpu = -1;
        if (n < max && sscanf(line, "%47s ms %lf %lf %lf tris %ld cpu %lf", l->name,
                              &l->r.median, &l->r.min, &l->r.max, &l->tris, &l->cpu) >= 5)
            n++;
        else if (strstr(line, "skipped:"))
            printf("%-44s %s\n", "", line);
    }
    st = pclose(f);
    if (n == 0 && st != 0)
        printf("%-44s bench/volume_peer.py %s gave no row (exit status %d)\n", "", mode, st);
    return n;
}

#include "bench_volume_vtk.h"

/* The target rows on o.threads threads (1 or 2, as VTK's): composite trilinear at every
 * step of steps[] beside VTK's mapper, and the target line, which takes the fastest step
 * whose RMSE against ref is at most VTK's. */
static void target_rows(bench_ctx *b, ut_context *ctx, const peer *p, ut_scene *sc,
                        ut_render_opts o, ut_image *img, const ut_image *ref, int size)
{
    static const double steps[] = { 0.25, 0.5, 1, 2, 3, 4, 6, 8, 12, 16 };
    enum { N_STEPS = sizeof steps / sizeof steps[0] };
    double ms[N_STEPS], err[N_STEPS];
    char name[96];
    int i;
    for (i = 0; i < N_STEPS; i++) {
        o.volume.step = steps[i];
        err[i] = 0;
        snprintf(name, sizeof name, "cthead %d composite step %g %d thread%s", size, steps[i],
                 o.threads, o.threads > 1 ? "s" : "");
        ms[i] = row_err(b, ctx, sc, o, img, ref, name, size, &err[i]);
    }
    vtk_render_row(b, ctx, p, sc, &o, img, ref, N_STEPS, steps, ms, err);
}

static void cthead_rows(bench_ctx *b, ut_context *ctx, const peer *p, int size, bool target)
{
    static const double steps[3] = { 1, 0.5, 0.25 };
    ut_scene *sc = NULL;
    ut_image *img = NULL, *ref = NULL;
    ut_render_opts o;
    char name[96];
    int i;
    FILE *f = fopen("../shared/data/cthead_256x256x113_uint16_be.raw", "rb");
    if (!f) {
        printf("%-44s skipped: ../shared/data/cthead_256x256x113_uint16_be.raw is absent\n",
               "cthead");
        return;
    }
    fclose(f);
    if (ut_scene_load(ctx, "scenes/cthead.utah", &sc) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBAF32, &ref) != UT_OK) {
        fprintf(stderr, "bench_volume: %s\n", ut_last_error(ctx));
        exit(1);
    }
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.width = o.height = size;
    snprintf(name, sizeof name, "cthead %d composite trilinear ref", size);
    render_ref(ctx, sc, o, ref, name);
    for (i = 0; i < 3; i++) {
        o.volume.step = steps[i];
        snprintf(name, sizeof name, "cthead %d composite trilinear step %g", size, steps[i]);
        row(b, ctx, sc, o, img, ref, name, size);
    }
    for (o.threads = 1; o.threads <= 2; o.threads++)
        target_rows(b, ctx, p, sc, o, img, ref, size);
    o.threads = 0;
    if (target) {
        ut_image_free(img);
        ut_image_free(ref);
        ut_scene_free(sc);
        return;
    }
    o.volume.step = 0.5;
    o.volume.no_skip = true;
    snprintf(name, sizeof name, "cthead %d composite step 0.5 no skipping", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.volume.no_skip = false;
    cl_row(b, ctx, sc, o, img, ref, "composite step 0.5", size);
    /* tricubic against the trilinear reference (its own at 1/16 voxel takes minutes):
     * the figure holds the filters' difference too */
    o.volume.interp = UT_INTERP_TRICUBIC;
    snprintf(name, sizeof name, "cthead %d tricubic step 0.5 (vs trilinear)", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.volume.interp = UT_INTERP_NEAREST;
    snprintf(name, sizeof name, "cthead %d composite nearest ref", size);
    render_ref(ctx, sc, o, ref, name);
    snprintf(name, sizeof name, "cthead %d composite nearest step 0.5", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.volume.interp = UT_INTERP_TRILINEAR;
    /* splatting against the composite ray caster's reference (rendered again: the nearest
     * reference holds the buffer now) */
    snprintf(name, sizeof name, "cthead %d composite trilinear ref", size);
    render_ref(ctx, sc, o, ref, name);
    o.volume.method = UT_VOLUME_SPLAT;
    snprintf(name, sizeof name, "cthead %d splat (vs the ray caster's ref)", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.threads = 1;
    snprintf(name, sizeof name, "cthead %d splat 1 thread", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.threads = 0;
    for (i = 0; i < 2; i++) {
        o.volume.method = i ? UT_VOLUME_ISO : UT_VOLUME_MIP;
        o.volume.has_iso = true;
        o.volume.iso = 1500;
        snprintf(name, sizeof name, "cthead %d %s ref", size, i ? "iso 1500" : "mip");
        render_ref(ctx, sc, o, ref, name);
        snprintf(name, sizeof name, "cthead %d %s step 0.5", size, i ? "iso 1500" : "mip");
        row(b, ctx, sc, o, img, ref, name, size);
        cl_row(b, ctx, sc, o, img, ref, i ? "iso 1500 step 0.5" : "mip step 0.5", size);
    }
    ut_image_free(img);
    ut_image_free(ref);
    ut_scene_free(sc);
}

/* Marching cubes of volume 0 of the scene text (or file) at iso with the table's rule for
 * ambiguous faces; err: printed when >= 0. */
static double mc_row(bench_ctx *b, ut_context *ctx, ut_scene *sc, double iso, const char *name,
                   double area_want, ut_mc_table table)
{
    ut_isosurface_opts io;
    double t[64], err = -1;
    bench_result r;
    ut_mesh *m = NULL;
    ut_mesh_desc d;
    int k;
    size_t i;
    memset(&io, 0, sizeof io);
    io.table = table;
    for (k = 0; k < b->reps && k < 64; k++) {
        double t0 = bench_now_ms();
        ut_mesh_free(m);
        if (ut_scene_isosurface_opts(ctx, sc, 0, iso, &io, &m) != UT_OK) {
            fprintf(stderr, "bench_volume: %s\n", ut_last_error(ctx));
            exit(1);
        }
        t[k] = bench_now_ms() - t0;
    }
    r = bench_stats(t, k);
    ut_mesh_get(m, &d);
    if (area_want > 0) {
        double a = 0;
        for (i = 0; i < d.n_tris; i++) {
            ut_vec3d p = ut_v3d_from_f(d.positions[d.pos_idx[3 * i]]);
            ut_vec3d q = ut_v3d_from_f(d.positions[d.pos_idx[3 * i + 1]]);
            ut_vec3d s = ut_v3d_from_f(d.positions[d.pos_idx[3 * i + 2]]);
            a += 0.5 * ut_v3d_length(ut_v3d_cross(ut_v3d_sub(q, p), ut_v3d_sub(s, p)));
        }
        err = fabs(a / area_want - 1);
    }
    bench_row(b, SUITE, name, r, (double)d.n_tris / 1e6, "Mtri/s", err, "rel area");
    printf("%-44s %lu triangles, %lu vertices\n", "", (unsigned long)d.n_tris,
           (unsigned long)d.n_positions);
    ut_mesh_free(m);
    return r.median;
}
/* Marching cubes on 64^3 voxels of uniform noise in [-1, 1] at 0 (a fixed LCG), where the
 * interior test finds tunnels: the default beside --mc lorensen; skipped with the reason
 * when the raw file cannot be written. */
static void mc_noise_rows(bench_ctx *b, ut_context *ctx)
{
    enum { N = 64 };
    char dir[32] = "/tmp/utah_mc_XXXXXX", path[64], text[160];
    unsigned s = 2024;
    size_t i, ok;
    float *v;
    FILE *f;
    ut_scene *sc;
    if (!mkdtemp(dir) || !(v = malloc(sizeof *v * N * N * N))) {
        printf("%-44s skipped: no temporary directory or memory\n", "noise 64^3");
        return;
    }
    for (i = 0; i < (size_t)N * N * N; i++) {
        s = s * 1664525u + 1013904223u;
        v[i] = (float)((s >> 8) % 4096) / 2048.0f - 1.0f;
    }
    snprintf(path, sizeof path, "%s/noise.raw", dir);
    ok = (f = fopen(path, "wb")) && fwrite(v, sizeof *v, (size_t)N * N * N, f) == (size_t)N * N * N;
    if (f && fclose(f) != 0)
        ok = 0;
    free(v);
    if (ok) {
        snprintf(text, sizeof text, "volume %s dims %d %d %d type f32\n", path, N, N, N);
        sc = bench_load(ctx, text);
        mc_row(b, ctx, sc, 0, "noise 64^3 iso 0 (tunnels as tubes)", -1, UT_MC_DECIDER);
        mc_row(b, ctx, sc, 0, "noise 64^3 iso 0 --mc lorensen", -1, UT_MC_LORENSEN);
        ut_scene_free(sc);
    } else {
        printf("%-44s skipped: cannot write %s\n", "noise 64^3", path);
    }
    remove(path);
    rmdir(dir);
}

/* The largest difference of mesh b's positions and normals from a's (HUGE_VAL when their
 * counts or triangles differ). */
static double mesh_diff(const ut_mesh *a, const ut_mesh *b)
{
    ut_mesh_desc p, q;
    double e = 0;
    size_t i;
    ut_mesh_get(a, &p);
    ut_mesh_get(b, &q);
    if (p.n_positions != q.n_positions || p.n_tris != q.n_tris ||
        (p.n_tris && memcmp(p.pos_idx, q.pos_idx, 3 * p.n_tris * sizeof *p.pos_idx)))
        return HUGE_VAL;
    for (i = 0; i < p.n_positions; i++) {
        e = fmax(e, ut_v3d_length(ut_v3d_sub(ut_v3d_from_f(p.positions[i]),
                                             ut_v3d_from_f(q.positions[i]))));
        e = fmax(e, ut_v3d_length(ut_v3d_sub(ut_v3d_from_f(p.normals[i]),
                                             ut_v3d_from_f(q.normals[i]))));
    }
    return e;
}

/* The calling thread's CPU time in ms. */
static double mc_cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* Up to n runs of marching cubes on path (UT__MC_*) with options o at iso: wall ms into t
 * and CPU ms into c from t[*k], c[*k] on; the last mesh into *m.  One untimed run first, as
 * the peers' script warms each timed block up.  Each run's mesh is freed after the next one
 * is made, as vtkFlyingEdges3D's Update makes its new output arrays while the old ones are
 * held. */
static void mc_runs(ut_context *ctx, ut_scene *sc, double iso, int path,
                    const ut_isosurface_opts *o, int n, double *t, double *c, int *k,
                    ut_mesh **m)
{
    int e = *k + n, warm = 1;
    while (*k < e && *k < 64) {
        double t0, c0;
        ut_mesh *prev = *m;
        *m = NULL;
        t0 = bench_now_ms();
        c0 = mc_cpu_ms();
        if (ut__isosurface(ctx, sc, 0, iso, o, path, m) != UT_OK) {
            fprintf(stderr, "bench_volume: %s\n", ut_last_error(ctx));
            exit(1);
        }
        c[*k] = mc_cpu_ms() - c0;
        t[*k] = bench_now_ms() - t0;
        ut_mesh_free(prev);
        if (!warm)                        /* the warm-up's sample is overwritten */
            ++*k;
        warm = 0;
    }
}

/* A path's rows (wall and CPU) from the samples of mc_runs, with err in the error column. */
static void mc_path_rows(bench_ctx *b, const char *name, double *t, double *c, int n,
                         const ut_mesh *m, double err, const char *what, double *cpu)
{
    char rn[160];
    bench_result r;
    ut_mesh_desc d;
    ut_mesh_get(m, &d);
    r = bench_stats(t, n);
    bench_row(b, SUITE, name, r, (double)d.n_tris / 1e6, "Mtri/s", err, what);
    r = bench_stats(c, n);
    snprintf(rn, sizeof rn, "%.140s, CPU", name);
    bench_row(b, SUITE, rn, r, (double)d.n_tris / 1e6, "Mtri/s", err, what);
    *cpu = r.median;
}

/* 0 when two meshes have the same vertex and triangle counts, else HUGE_VAL (the chunked
 * path's mesh is the same set of triangles over the same vertices in another order, as
 * test_mc_flying checks). */
static double mc_count_diff(const ut_mesh *a, const ut_mesh *b)
{
    ut_mesh_desc p, q;
    ut_mesh_get(a, &p);
    ut_mesh_get(b, &q);
    return p.n_positions == q.n_positions && p.n_tris == q.n_tris ? 0 : HUGE_VAL;
}

/* The negated analytic gradient of Marschner-Lobb (alpha 0.25, f_M 6) at p. */
static void ml_down(const double p[3], double g[3])
{
    const double pi = 3.14159265358979323846, alpha = 0.25, fm = 6, s = 1 / (2 * (1 + alpha));
    double r = sqrt(p[0] * p[0] + p[1] * p[1]);
    double drr = sin(2 * pi * fm * cos(pi * r / 2)) * 2 * pi * fm * sin(pi * r / 2) * pi / 2;
    g[0] = r > 0 ? -s * alpha * drr * p[0] / r : 0;
    g[1] = r > 0 ? -s * alpha * drr * p[1] / r : 0;
    g[2] = s * pi / 2 * cos(pi * p[2] / 2);
}

/* The mean angle in degrees between m's normals and the negated analytic gradient at its
 * vertices: Marschner-Lobb (ml) or the sphere field about the origin (outward); vertices
 * where that gradient is below 1e-9 left out. */
static double mc_angle(const ut_mesh *m, bool ml)
{
    ut_mesh_desc d;
    size_t i, n = 0;
    double sum = 0;
    ut_mesh_get(m, &d);
    for (i = 0; i < d.n_positions; i++) {
        double p[3], g[3], len, c;
        p[0] = d.positions[i].x;
        p[1] = d.positions[i].y;
        p[2] = d.positions[i].z;
        if (ml)
            ml_down(p, g);
        else
            memcpy(g, p, sizeof g);
        len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (len < 1e-9)
            continue;
        c = (d.normals[i].x * g[0] + d.normals[i].y * g[1] + d.normals[i].z * g[2]) / len;
        sum += acos(c > 1 ? 1 : c < -1 ? -1 : c) * 57.29577951308232;
        n++;
    }
    return n ? sum / (double)n : -1;
}

/* Marching cubes on one thread beside vtkFlyingEdges3D (VTK's SMP sequential) and
 * scikit-image's marching_cubes on volume 0 of sc at iso: utah's default path before and
 * after the peers (the medians over both blocks, so that the load on the machine falls on
 * both alike), its general path (every cell walked face by face: the same bytes) and the
 * chunked slab walk with its weld (the same triangles as a set); counts the volumes where
 * VTK ran (fe) and those where utah's CPU median was above VTK's (slower). */
/* The median of the n samples at c (copied: c keeps its order). */
static double mc_median(const double *c, int n)
{
    double s[64];
    memcpy(s, c, (size_t)n * sizeof *s);
    return bench_stats(s, n).median;
}

/* The paired runs against the peers: MC_ROUNDS rounds of a block of h utah runs and a run of
 * the peers' script (the first with scikit-image too, the rest vtkFlyingEdges3D only), and a
 * last utah block.  The peers' lines of the first round into l (their number into *n); per
 * round utah's CPU median (the mean of the medians of the blocks around it) over VTK's into
 * ratio (-1: no VTK line); the utah samples into t, c from *k on. */
#define MC_ROUNDS 3
static void mc_paired(const peer *p, ut_context *one, ut_scene *sc, double iso, int h,
                      int reps, double *t, double *c, int *k, ut_mesh **m, peer_line l[2],
                      int *n, double ratio[MC_ROUNDS])
{
    double u[MC_ROUNDS + 1];
    int r, q, k0 = *k;
    *n = 0;
    mc_runs(one, sc, iso, UT__MC_FAST, NULL, h, t, c, k, m);
    u[0] = mc_median(c + k0, *k - k0);
    for (r = 0; r < MC_ROUNDS; r++) {
        peer_line lr[2];
        FILE *f = NULL;
        int nr = 0;
        ratio[r] = -1;
        if (p->dir[0] && (f = peer_volume(p, sc, reps, iso)) &&
            fprintf(f, ", \"skimage\": %s}\n", r ? "false" : "true") >= 0) {
            if (fclose(f) == 0)
                nr = peer_run(p, "mc", lr, 2);
        } else {
            if (f)
                fclose(f);
            if (!r)
                printf("%-44s skipped: %s\n", "", p->dir[0] ? "cannot write the volume" : p->why);
        }
        k0 = *k;
        mc_runs(one, sc, iso, UT__MC_FAST, NULL, h, t, c, k, m);
        u[r + 1] = mc_median(c + k0, *k - k0);
        for (q = 0; q < nr; q++)
            if (!strcmp(lr[q].name, "vtkFlyingEdges3D") && lr[q].cpu > 0)
                ratio[r] = 0.5 * (u[r] + u[r + 1]) / lr[q].cpu;
        if (!r) {
            memcpy(l, lr, sizeof lr);
            *n = nr;
        }
    }
}

static void mc_peer_rows(bench_ctx *b, ut_context *one, const peer *p, ut_scene *sc,
                         double iso, const char *name, int *fe, int *slower)
{
    peer_line l[2];
    char rn[160];
    double t[64], c[64], cpu, ocpu, ratio[MC_ROUNDS], rs[MC_ROUNDS];
    int n = 0, i, k = 0, h = b->reps < 16 ? b->reps : 16, nr = 0;   /* four blocks in t[64] */
    bool ml = !strncmp(name, "marschner", 9);
    const char *ang = ml ? "mean angle deg" : "";
    ut_mesh *m = NULL, *o = NULL;
    ut_isosurface_opts tn;
    memset(&tn, 0, sizeof tn);
    tn.normals = UT_MC_NORMALS_TRILINEAR;
    mc_paired(p, one, sc, iso, h, b->reps, t, c, &k, &m, l, &n, ratio);
    snprintf(rn, sizeof rn, "%s, 1 thread", name);
    mc_path_rows(b, rn, t, c, k, m, ml ? mc_angle(m, true) : -1, ang, &cpu);
    k = 0;
    mc_runs(one, sc, iso, UT__MC_FAST, &tn, h, t, c, &k, &o);
    snprintf(rn, sizeof rn, "%s, 1 thread, --mc-normals trilinear", name);
    mc_path_rows(b, rn, t, c, k, o, ml ? mc_angle(o, true) : -1, ang, &ocpu);
    k = 0;
    mc_runs(one, sc, iso, UT__MC_GENERAL, NULL, h, t, c, &k, &o);
    snprintf(rn, sizeof rn, "%s, 1 thread, general path", name);
    mc_path_rows(b, rn, t, c, k, o, mesh_diff(o, m), "max |d| default", &ocpu);
    k = 0;
    mc_runs(one, sc, iso, UT__MC_CHUNKED, NULL, h, t, c, &k, &o);
    snprintf(rn, sizeof rn, "%s, 1 thread, chunked path", name);
    mc_path_rows(b, rn, t, c, k, o, mc_count_diff(o, m), "counts differ", &ocpu);
    printf("%-44s flying edges %.2fx the chunked path's CPU time\n", "", cpu / ocpu);
    ut_mesh_free(m);
    ut_mesh_free(o);
    for (i = 0; i < n; i++) {
        snprintf(rn, sizeof rn, "%.63s %.47s", name, l[i].name);
        bench_row(b, SUITE, rn, l[i].r, (double)l[i].tris / 1e6, "Mtri/s", -1, "");
        if (l[i].cpu > 0)
            printf("%-44s %ld triangles, CPU %.3f ms; utah %.2fx its CPU time\n", "",
                   l[i].tris, l[i].cpu, cpu / l[i].cpu);
        else
            printf("%-44s %ld triangles (the peer gave no CPU time)\n", "", l[i].tris);
    }
    for (i = 0; i < MC_ROUNDS; i++)
        if (ratio[i] > 0)
            rs[nr++] = ratio[i];
    if (nr) {
        printf("%-44s paired with vtkFlyingEdges3D, utah's CPU time over VTK's:", "");
        for (i = 0; i < MC_ROUNDS; i++)
            if (ratio[i] > 0)
                printf(" %.2fx", ratio[i]);
            else
                printf(" -");
        printf("; median %.2fx\n", mc_median(rs, nr));
        ++*fe;
        *slower += mc_median(rs, nr) > 1;
    }
}

/* The sphere field 128^3 (radius 0.7) on one thread with both normals, the mean angle to
 * the analytic normal (radial) in the error column. */
static void mc_sphere_rows(bench_ctx *b, ut_context *one)
{
    ut_scene *sc = bench_load(one, "field sphere 128 radius 0.7\n");
    ut_isosurface_opts o;
    double t[64], c[64], cpu;
    int k, q;
    ut_mesh *m = NULL;
    for (q = 0; q < 2; q++) {
        memset(&o, 0, sizeof o);
        o.normals = q ? UT_MC_NORMALS_TRILINEAR : UT_MC_NORMALS_VOXEL;
        k = 0;
        mc_runs(one, sc, 0, UT__MC_FAST, &o, b->reps, t, c, &k, &m);
        mc_path_rows(b, q ? "sphere 128^3, 1 thread, --mc-normals trilinear" :
                     "sphere 128^3, 1 thread", t, c, k, m, mc_angle(m, false),
                     "mean angle deg", &cpu);
    }
    ut_mesh_free(m);
    ut_scene_free(sc);
}

/* The one-thread marching cubes rows with their peers, and the target line. */
static void mc_peers(bench_ctx *b, const peer *p)
{
    static const int ml[3] = { 41, 128, 256 };
    ut_context *one = NULL;
    ut_context_desc cd;
    ut_scene *sc = NULL;
    char text[64], name[64];
    int i, fe = 0, slower = 0;
    memset(&cd, 0, sizeof cd);
    cd.threads = 1;
    if (ut_context_create(&cd, &one) != UT_OK)
        exit(1);
    bench_header("marching cubes, 1 thread, against vtkFlyingEdges3D and scikit-image");
    for (i = 0; i < 3; i++) {
        snprintf(text, sizeof text, "field marschner-lobb %d\n", ml[i]);
        snprintf(name, sizeof name, "marschner-lobb %d^3 iso 0.5", ml[i]);
        sc = bench_load(one, text);
        mc_peer_rows(b, one, p, sc, 0.5, name, &fe, &slower);
        ut_scene_free(sc);
    }
    if (ut_scene_load(one, "scenes/cthead.utah", &sc) == UT_OK) {
        mc_peer_rows(b, one, p, sc, 1500, "cthead iso 1500", &fe, &slower);
        ut_scene_free(sc);
    } else {
        printf("%-44s skipped: %s\n", "cthead iso 1500", ut_last_error(one));
    }
    mc_sphere_rows(b, one);
    ut_context_destroy(one);
    printf("target: marching cubes at least as fast as vtkFlyingEdges3D at one thread "
           "(paired CPU medians): %s", fe && !slower ? "MET" : "NOT MET");
    printf(fe ? " (slower on %d of %d volumes)\n" : " (no vtkFlyingEdges3D rows)\n", slower,
           fe);
}


int main(int argc, char **argv)
{
    bench_ctx b;
    peer p;
    ut_context *ctx = NULL;
    ut_scene *sc;
    int i, quick = 0, target = 0, mc_only = 0;
    bench_init(&b, argc, argv);
    for (i = 1; i < argc; i++) {
        quick |= !strcmp(argv[i], "--quick");
        target |= !strcmp(argv[i], "--target");
        mc_only |= !strcmp(argv[i], "--mc-target");
    }
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    peer_open(&p);
    if (mc_only) {
        mc_peers(&b, &p);
        peer_close(&p);
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("volume ray casting against --path ref (all threads unless said)");
    cthead_rows(&b, ctx, &p, quick ? 256 : 512, target);
    if (target) {
        peer_close(&p);
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("marching cubes (all threads)");
    sc = bench_load(ctx, "field marschner-lobb 41\n");
    mc_row(&b, ctx, sc, 0.5, "marschner-lobb 41^3 iso 0.5", -1, UT_MC_DECIDER);
    ut_scene_free(sc);
    sc = bench_load(ctx, "field marschner-lobb 128\n");
    mc_row(&b, ctx, sc, 0.5, "marschner-lobb 128^3 iso 0.5", -1, UT_MC_DECIDER);
    mc_row(&b, ctx, sc, 0.5, "marschner-lobb 128^3 iso 0.5 --mc lorensen", -1, UT_MC_LORENSEN);
    ut_scene_free(sc);
    sc = bench_load(ctx, "field sphere 128 radius 0.7\n");
    mc_row(&b, ctx, sc, 0, "sphere 128^3 (area vs 4 pi r^2)", 4 * 3.14159265358979 * 0.49,
           UT_MC_DECIDER);
    mc_row(&b, ctx, sc, 0, "sphere 128^3 --mc lorensen (area)", 4 * 3.14159265358979 * 0.49,
           UT_MC_LORENSEN);
    ut_scene_free(sc);
    mc_noise_rows(&b, ctx);
    if (ut_scene_load(ctx, "scenes/cthead.utah", &sc) == UT_OK) {
        ut_context *one = NULL;
        ut_context_desc cd;
        mc_row(&b, ctx, sc, 1500, "cthead iso 1500", -1, UT_MC_DECIDER);
        mc_row(&b, ctx, sc, 1500, "cthead iso 1500 --mc lorensen", -1, UT_MC_LORENSEN);
        memset(&cd, 0, sizeof cd);
        cd.threads = 1;
        if (ut_context_create(&cd, &one) == UT_OK)
            mc_row(&b, one, sc, 1500, "cthead iso 1500, 1 thread", -1, UT_MC_DECIDER);
        ut_context_destroy(one);
        ut_scene_free(sc);
    } else {
        printf("%-44s skipped: %s\n", "cthead iso 1500", ut_last_error(ctx));
    }
    mc_peers(&b, &p);
    peer_close(&p);
    ut_context_destroy(ctx);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
