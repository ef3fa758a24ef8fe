/* bench/bench_ray.c: the Whitted ray tracer:
 * (1) raw ray throughput on the teapot at about 1k, 10k, 100k and 1M triangles (uniform
 * tessellation 4, 13, 40, 125 of scenes/teapot.bpt, BVH), one ray per pixel centre of a
 * 512 x 512 view, 1 and 2 threads: primary rays (closest hit) and shadow rays (any hit)
 * from the primary hits to the one light; Embree 3 as the peer row (rtcIntersect1 /
 * rtcOccluded1 on the same triangles and rays) when built with it (skipped cleanly if not),
 * and the primary rays in 4 x 4 blocks: utah's packets beside rtcIntersect16
 * (bench_ray_packet.h); the rays' directions are made before the timing, and the rows'
 * physical floor (the same loop with the walk left out, setup_only) comes first;
 * (2) size-2 SPD scenes at 256 x 256, one thread: BVH, grid, and no accelerator on the
 * small ones; (3) the SPD benchmark sizes under --spd (512 x 512, 513 x 513 corner rays,
 * depth 5, no cut-off) at 1 thread (BVH; each followed by the whole `utah render --spd`
 * process of the CLI beside the bench, PPM out, wall and CPU time, its image against the
 * library's) and 2 threads (BVH, and the grid where it takes under a few seconds), then
 * POV-Ray 3.7 on the same scenes (../shared/data/pov, one ray per pixel centre, AA off, its
 * reported trace time and trace CPU time) when installed; the target (each whole
 * process at most a third of POV-Ray's trace time) is printed as MET / NOT MET.  Each
 * row: median/min/max ms (bench/bench.h), Mrays/s, the build time in the label, and an
 * error: against the BVH image, the percentage of pixels that differ (must be 0: same
 * closest hits); for Embree, the percentage of rays whose hit primitive (or occlusion)
 * differs from utah's.  The targets are printed as MET / NOT MET with their numbers.
 * Usage: bench_ray [--csv FILE] [--reps N] [--suite rays | spd] */
#include "bench.h"
#include "utah.h"
#include "ray/ray.h"
#include "bench_proc.h"
#include <math.h>
#include <unistd.h>
#ifdef UT_BENCH_EMBREE
#include <embree3/rtcore.h>
#endif

typedef struct row_scene { const char *file; int none; int grid; const char *pov; } row_scene;

static const row_scene small[] = {
    { "balls-s2.nff", 1, 1, NULL }, { "teapot-s2.nff", 0, 1, NULL },
    { "gears-s1.nff", 0, 1, NULL }, { "mount-s2.nff", 0, 1, NULL },
    { "rings-s2.nff", 0, 1, NULL }, { "tetra-s2.nff", 1, 1, NULL },
    { "tree-s2.nff", 1, 1, NULL },
};
/* grid off for balls and tree: their ground polygon makes the uniform grid a "teapot in a
 * stadium" (6 s and 24 s a frame; docs/rendering.md) */
static const row_scene spd[] = {
    { "bench/balls.nff", 0, 0, "balls-s4" }, { "bench/gears.nff", 0, 1, "gears-s4" },
    { "bench/mount.nff", 0, 1, "mount-s6" }, { "bench/rings.nff", 0, 1, "rings-s7" },
    { "bench/teapot-s12.nff", 0, 1, "teapot-s12" }, { "bench/tetra.nff", 0, 1, "tetra-s6" },
    { "bench/tree.nff", 0, 0, "tree-s11" },
};
#define N_SPD (sizeof spd / sizeof spd[0])

static const char *shared_root(void)
{
    const char *r = getenv("UT_SHARED");
    return r ? r : "../shared";
}

/* ---- raw ray throughput on the teapot ---- */

#define RAY_W 512
#define RAY_H 512
static const int teapot_tess[4] = { 4, 13, 40, 125 };   /* 32 patches x 2 x tess^2 triangles */

/* bench_raster's teapot scene (camera, light); the patches are tessellated by ut__rt_build */
static const char teapot_fmt[] =
    "size %d %d\ncamera from 0.4 3.6 9.6 at 0.25 1.2 0 up 0 1 0 angle 34\n"
    "light directional -0.5 -0.7 -0.5 color 1 0.95 0.85\n"
    "material porcelain color 0.92 0.88 0.78 ka 0.25 kd 0.85 ks 0.35 shine 60\n"
    "rotate x -90\ninclude scenes/teapot.bpt\n";

typedef struct rayjob {
    const ut__rt *rt;
    struct {                                     /* per worker, cache lines apart */
        char pad0[64]; ut__tctx tc; ut__rcount c; char pad1[64];
    } wk[2];
    ut_vec3d      from, fwd, right, up, ldir;    /* ldir: unit, towards the light */
    double        tan_h, aspect;
    ut_vec3d     *dir;                           /* primary ray directions, per pixel */
    ut__hit      *hit;                           /* utah's primary hits, per pixel */
    ut_vec3d     *org;                           /* shadow ray origins (hit pixels) */
    uint8_t      *occl;                          /* utah's shadow results */
    uint32_t     *prim_peer;                     /* the peer's hit primitive per pixel */
    uint8_t      *occl_peer;
#ifdef UT_BENCH_EMBREE
    RTCScene      es;
#endif
} rayjob;

/* The pinhole rays through the pixel centres (x + 0.5, y + 0.5), as src/ray/trace.c makes
 * them, into j->dir (untimed: the rows time the rays' walks, not their making). */
static void make_dirs(rayjob *j)
{
    int x, y;
    for (y = 0; y < RAY_H; y++)
        for (x = 0; x < RAY_W; x++) {
            double nx = 2 * (x + 0.5) / RAY_W - 1, ny = 1 - 2 * (y + 0.5) / RAY_H;
            ut_vec3d u = ut_v3d_add(ut_v3d_scale(j->right, nx * j->tan_h * j->aspect),
                                    ut_v3d_scale(j->up, ny * j->tan_h));
            j->dir[(size_t)y * RAY_W + (size_t)x] = ut_v3d_normalize(ut_v3d_add(j->fwd, u));
        }
}

static void primary_dir(const rayjob *j, int x, int y, ut_vec3d *d)
{
    *d = j->dir[(size_t)y * RAY_W + (size_t)x];
}

/* The primary ray of pixel (x, y), set up. */
static void primary_ray(const rayjob *j, int x, int y, ut__ray *r)
{
    r->o = j->from;
    primary_dir(j, x, y, &r->d);
    r->tmin = 0;
    r->tmax = HUGE_VAL;
    ut__ray_setup(r);
}

static void utah_primary(void *user, size_t y, int wk)
{
    rayjob *j = user;
    int x;
    for (x = 0; x < RAY_W; x++) {
        ut__ray r;
        ut__hit *h = &j->hit[y * RAY_W + (size_t)x];
        primary_ray(j, x, (int)y, &r);
        h->t = r.tmax;
        h->prim = UINT32_MAX;
        ut__rt_closest(&j->wk[wk].tc, &r, h);
    }
}

/* utah_primary's loop with the walk left out: each ray made and set up, a miss stored with
 * a sum of its shear and 1/d along its major axis (the physical floor under the primary
 * rows: the rays' making and the hits' stores). */
static void setup_only(void *user, size_t y, int wk)
{
    rayjob *j = user;
    int x;
    (void)wk;
    for (x = 0; x < RAY_W; x++) {
        ut__ray r;
        ut__hit *h = &j->hit[y * RAY_W + (size_t)x];
        primary_ray(j, x, (int)y, &r);
        h->t = r.sx + r.sy + r.sz + r.inv[r.kz];
        h->prim = UINT32_MAX;
    }
}

static void utah_shadow(void *user, size_t y, int wk)
{
    rayjob *j = user;
    size_t i;
    for (i = y * RAY_W; i < (y + 1) * RAY_W; i++) {
        ut__ray r;
        if (j->hit[i].prim == UINT32_MAX)
            continue;
        r.o = j->org[i];
        r.d = j->ldir;
        r.tmin = 0;
        r.tmax = HUGE_VAL;
        ut__ray_setup(&r);
        j->occl[i] = ut__rt_any(&j->wk[wk].tc, &r);
    }
}

/* Shadow origins: utah's hit points moved off the surface towards the light (untimed). */
static size_t shadow_origins(rayjob *j)
{
    size_t n = 0;
    int x, y;
    for (y = 0; y < RAY_H; y++)
        for (x = 0; x < RAY_W; x++) {
            size_t i = (size_t)y * RAY_W + (size_t)x;
            ut__ray r;
            ut_vec3d p, ng, ns;
            if (j->hit[i].prim == UINT32_MAX)
                continue;
            primary_ray(j, x, y, &r);
            ut__prim_surface(j->rt, &r, &j->hit[i], &p, &ng, &ns);
            if (ut_v3d_dot(ng, j->ldir) < 0)
                ng = ut_v3d_scale(ng, -1);
            j->org[i] = ut__offset(p, ng, j->rt->prims[j->hit[i].prim].scale);
            n++;
        }
    return n;
}

static bench_result time_pass(bench_ctx *b, ut_context *ctx, int threads, ut__task_fn fn,
                              rayjob *j)
{
    double t[64];
    int r;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        if (ut__parallel_for(ctx, threads, RAY_H, fn, j) != UT_OK) {
            printf("ray: FAILED: %s\n", ut_last_error(ctx));
            exit(1);
        }
        t[r] = bench_now_ms() - t0;
    }
    return bench_stats(t, r);
}

#include "bench_ray_embree.h"

/* Per size and thread count: utah's and the peer's primary-ray Mrays/s, and the shadow rays. */
/* ratio: utah's speed over the peer's, the median of rep-by-rep pairs (time_pair) */
typedef struct ray_rates {
    double utah[4][2], peer[4][2], ratio[4][2];
    double pk[4][2], p16[4][2], pratio[4][2];     /* 4x4-block packets, rtcIntersect16 */
} ray_rates;
#include "bench_ray_packet.h"

/* The suite's rows (long: one table row after another, in the order printed). */
static int ray_suite(bench_ctx *b, ut_context *ctx, ray_rates *rates)
{
    rayjob j;
    size_t npx = (size_t)RAY_W * RAY_H;
    int s, th, rc = 0;
#ifdef UT_BENCH_EMBREE
    RTCDevice dev = rtcNewDevice(NULL);
    if (!dev) {
        printf("embree: skipped: rtcNewDevice failed\n");
    }
#endif
    memset(rates, 0, sizeof *rates);
    memset(&j, 0, sizeof j);
    j.hit = malloc(npx * sizeof *j.hit);
    j.org = malloc(npx * sizeof *j.org);
    j.occl = malloc(npx);
    j.prim_peer = malloc(npx * sizeof *j.prim_peer);
    j.occl_peer = malloc(npx);
    j.dir = malloc(npx * sizeof *j.dir);
    if (!j.dir || !j.hit || !j.org || !j.occl || !j.prim_peer || !j.occl_peer) {
        printf("ray: out of memory\n");
        rc = 1;
    }
    for (s = 0; s < 4 && rc == 0; s++) {
        char text[1024], label[96];
        ut_scene *sc = NULL;
        ut_camera cam;
        ut__rt rt;
        size_t n_hit;
        snprintf(text, sizeof text, teapot_fmt, RAY_W, RAY_H);
        if (ut_scene_load_memory(ctx, "bench.utah", text, strlen(text), &sc) != UT_OK ||
            ut_scene_view(sc, UT_VIEW_DEFAULT, (double)RAY_W / RAY_H, &cam) != UT_OK ||
            ut__rt_build(ctx, sc, teapot_tess[s], UT_ACCEL_BVH, &rt) != UT_OK) {
            printf("ray: teapot: %s\n", ut_last_error(ctx));
            ut_scene_free(sc);
            rc = 1;
            break;
        }
        j.rt = &rt;
        for (th = 0; th < 2; th++) {
            j.wk[th].tc.rt = &rt;
            j.wk[th].tc.cnt = &j.wk[th].c;
        }
        j.from = cam.from;
        j.fwd = ut_v3d_normalize(ut_v3d_sub(cam.at, cam.from));
        j.right = ut_v3d_normalize(ut_v3d_cross(j.fwd, cam.up));
        j.up = ut_v3d_cross(j.right, j.fwd);
        j.tan_h = tan(cam.fov_deg * 3.14159265358979323846 / 360);
        j.aspect = (double)RAY_W / RAY_H;
        j.ldir = ut_v3d_normalize(ut_v3d_scale(sc->lights[0].direction, -1));
        make_dirs(&j);
        for (th = 1; s == 0 && th <= 2; th++) {
            snprintf(label, sizeof label, "limit: primary rays made, no walk %dt", th);
            bench_row(b, "ray", label, time_pass(b, ctx, th, setup_only, &j),
                      (double)npx / 1e6, "Mrays/s", -1, NULL);
        }
        {
            bool peer = false;
            double ems = 0;
            bench_result pu[2], pp[2], su[2], sp[2];
#ifdef UT_BENCH_EMBREE
            if (dev && embree_build(&rt, dev, &j.es, &ems) != 0)
                printf("embree: skipped: scene build failed (error %d)\n",
                       (int)rtcGetDeviceError(dev));
            else
                peer = dev != NULL;
#endif
            /* utah and the peer alternate rep by rep (time_pair) */
            for (th = 1; th <= 2; th++) {
#ifdef UT_BENCH_EMBREE
                if (peer)
                    time_pair(b, ctx, th, utah_primary, embree_primary, &j, &pu[th - 1],
                              &pp[th - 1], &rates->ratio[s][th - 1]);
                else
#endif
                    pu[th - 1] = time_pass(b, ctx, th, utah_primary, &j);
                snprintf(label, sizeof label, "teapot %lu tri primary %dt (build %.0f ms)",
                         (unsigned long)rt.n_prims, th, rt.build_ms);
                bench_row(b, "ray", label, pu[th - 1], (double)npx / 1e6, "Mrays/s", -1, NULL);
                rates->utah[s][th - 1] = (double)npx / 1e3 / pu[th - 1].median;
            }
            rc |= packet_rows(b, ctx, &j, s, peer, rates->pk, rates->p16, rates->pratio);
            n_hit = shadow_origins(&j);
            for (th = 1; th <= 2; th++) {
#ifdef UT_BENCH_EMBREE
                if (peer)
                    time_pair(b, ctx, th, utah_shadow, embree_shadow, &j, &su[th - 1],
                              &sp[th - 1], NULL);
                else
#endif
                    su[th - 1] = time_pass(b, ctx, th, utah_shadow, &j);
                snprintf(label, sizeof label, "teapot %lu tri shadow %dt (%lu rays)",
                         (unsigned long)rt.n_prims, th, (unsigned long)n_hit);
                bench_row(b, "ray", label, su[th - 1], (double)n_hit / 1e6, "Mrays/s", -1,
                          NULL);
            }
            for (th = 1; peer && th <= 2; th++) {
                size_t i, diff = 0;
                for (i = 0; i < npx; i++)
                    diff += j.prim_peer[i] != j.hit[i].prim;
                snprintf(label, sizeof label, "embree %lu tri primary %dt (build %.0f ms)",
                         (unsigned long)rt.n_prims, th, ems);
                bench_row(b, "ray", label, pp[th - 1], (double)npx / 1e6, "Mrays/s",
                          100.0 * (double)diff / (double)npx, "% rays");
                rates->peer[s][th - 1] = (double)npx / 1e3 / pp[th - 1].median;
            }
            for (th = 1; peer && th <= 2; th++) {
                size_t i, diff = 0;
                for (i = 0; i < npx; i++)
                    diff += j.hit[i].prim != UINT32_MAX && j.occl_peer[i] != j.occl[i];
                snprintf(label, sizeof label, "embree %lu tri shadow %dt (%lu rays)",
                         (unsigned long)rt.n_prims, th, (unsigned long)n_hit);
                bench_row(b, "ray", label, sp[th - 1], (double)n_hit / 1e6, "Mrays/s",
                          n_hit ? 100.0 * (double)diff / (double)n_hit : 0, "% rays");
            }
#ifdef UT_BENCH_EMBREE
            if (peer) {
                rtcReleaseScene(j.es);
                j.es = NULL;
            }
#endif
            (void)ems, (void)pp, (void)sp;
        }
        ut__rt_free(&rt);
        ut_scene_free(sc);
    }
#ifdef UT_BENCH_EMBREE
    if (dev)
        rtcReleaseDevice(dev);
#else
    printf("embree: skipped: built without Embree 3 (no <embree3/rtcore.h>; Debian "
           "libembree-dev)\n");
#endif
    free(j.hit);
    free(j.org);
    free(j.occl);
    free(j.prim_peer);
    free(j.occl_peer);
    free(j.dir);
    return rc;
}

/* ---- whole renders of the SPD scenes ---- */

/* The whole-process row of one SPD scene at 512^2, 1 thread: error = % pixels of its PPM
 * that differ from ref (the library's --spd BVH image); *wall_ms gets the median. */
static int process_row(bench_ctx *b, ut_context *ctx, const char *cli, const char *scene,
                       const char *name, const ut_image *ref, double *wall_ms, double *cpu_ms)
{
    char out[] = "/tmp/utah-bench-spd-XXXXXX", label[96], path[64];
    double t[64], c[64], err = -1;
    ut_image *img = NULL;
    ut_diff d;
    int r, fd = mkstemp(out);
    if (fd < 0 || close(fd) != 0)
        return 1;
    remove(out);
    snprintf(path, sizeof path, "%s.ppm", out);
    for (r = 0; r < b->reps && r < 64; r++)
        if (!utah_process(cli, scene, path, &t[r], &c[r])) {
            printf("ray: %s: the utah process failed (%s)\n", name, cli);
            remove(path);
            return 0;
        }
    if (ut_image_read(ctx, path, &img) == UT_OK && ut_image_diff(ref, img, &d) == UT_OK)
        err = 100.0 * (double)d.pixels_differing / (512.0 * 512);
    ut_image_free(img);
    remove(path);
    *cpu_ms = bench_stats(c, r).median;
    snprintf(label, sizeof label, "%s whole process 1t (CPU %.0f ms)", name, *cpu_ms);
    {
        bench_result res = bench_stats(t, r);
        bench_row(b, "ray", label, res, 513.0 * 513 / 1e6, "Meye/s", err < 0 ? 100 : err,
                  "% px");
        *wall_ms = res.median;
    }
    return 0;
}


static int run_row(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const char *name,
                   ut_accel accel, bool is_spd, int size, int threads, ut_image *ref,
                   ut_image *img, double *median_ms)
{
    ut_render_opts o;
    ut_render_stats rs;
    double t[64], err = 0, rays;
    char label[96];
    bench_result res;
    int r;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.ray.accel = accel;
    o.ray.spd = is_spd;
    o.threads = threads;
    o.width = o.height = size;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        if (ut_render(ctx, sc, &o, accel == UT_ACCEL_BVH ? ref : img, &rs) != UT_OK) {
            printf("ray: FAILED: %s\n", ut_last_error(ctx));
            return 1;
        }
        t[r] = bench_now_ms() - t0;
    }
    if (accel != UT_ACCEL_BVH) {
        ut_diff d;
        if (ut_image_diff(ref, img, &d) != UT_OK)
            return 1;
        err = 100.0 * (double)d.pixels_differing / ((double)size * size);
    }
    rays = (double)(rs.ray.eye + rs.ray.reflect + rs.ray.refract + rs.ray.shadow);
    snprintf(label, sizeof label, "%s %s %dt (%lu prim, build %.1f ms)", name,
             accel == UT_ACCEL_BVH ? "bvh" : accel == UT_ACCEL_GRID ? "grid" : "none", threads,
             (unsigned long)rs.ray.primitives, rs.ray.build_ms);
    res = bench_stats(t, r);
    bench_row(b, "ray", label, res, rays / 1e6, "Mrays/s", err, "% px");
    if (median_ms && accel == UT_ACCEL_BVH)
        *median_ms = res.median;
    return 0;
}

/* alt: also the grid and no-accelerator rows the table asks for; medians: the BVH row's
 * median ms per scene, or NULL. */
/* cli (may be NULL): the CLI whose whole process is timed after each scene's BVH row, into
 * proc[0][i] (wall ms) and proc[1][i] (CPU ms). */
static int suite(bench_ctx *b, ut_context *ctx, const row_scene *rows, size_t n, bool is_spd,
                 int size, int threads, bool alt, double *medians, const char *cli,
                 double proc[2][N_SPD])
{
    ut_image *ref = NULL, *img = NULL;
    size_t i;
    int rc = 0;
    if (ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK) {
        ut_image_free(ref);
        return 1;
    }
    for (i = 0; i < n && rc == 0; i++) {
        char path[512];
        ut_scene *sc = NULL;
        double *m = medians ? &medians[i] : NULL;
        snprintf(path, sizeof path, "%s/data/nff/%s", shared_root(), rows[i].file);
        if (ut_scene_load(ctx, path, &sc) != UT_OK) {
            printf("ray: %s skipped: %s\n", rows[i].file, ut_last_error(ctx));
            continue;
        }
        rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_BVH, is_spd, size, threads, ref, img,
                     m);
        if (rc == 0 && cli && i < N_SPD)
            rc = process_row(b, ctx, cli, path, rows[i].file, ref, &proc[0][i], &proc[1][i]);
        if (rc == 0 && alt && rows[i].grid)
            rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_GRID, is_spd, size, threads, ref,
                         img, NULL);
        if (rc == 0 && alt && rows[i].none)
            rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_NONE, is_spd, size, threads, ref,
                         img, NULL);
        ut_scene_free(sc);
    }
    ut_image_free(ref);
    ut_image_free(img);
    return rc;
}

/* ---- POV-Ray on the same scenes ---- */

#define POV_REPS 3
/* One POV-Ray run in dir: its reported trace time in ms, or < 0 on failure. */
/* One POV-Ray run: its reported trace time (wall) in ms, and into *cpu its trace CPU ms
 * (the "CPU-seconds total" line after it); -1 on failure. */
static double povray_once(const char *dir, const char *name, int threads, double *cpu)
{
    char cmd[1024], line[512];
    double sec = -1;
    int after_trace = 0;
    FILE *p;
    snprintf(cmd, sizeof cmd, "cd '%s' && povray +I%s.pov +O%s.png +FN +W512 +H512 -A -D "
             "+WT%d 2>&1", dir, name, name, threads);
    *cpu = -1;
    if (!(p = popen(cmd, "r")))
        return -1;
    while (fgets(line, sizeof line, p)) {
        const char *q = strstr(line, "Trace Time:");
        if (q && (q = strrchr(q, '(')) != NULL) {
            sec = atof(q + 1);
            after_trace = 1;
        } else if (after_trace && (q = strstr(line, " with ")) != NULL &&
                   strstr(line, "CPU-seconds")) {
            *cpu = atof(q + 6) * 1e3;
            after_trace = 0;
        }
    }
    return pclose(p) == 0 ? sec * 1e3 : -1;
}

/* Issue target 6: each SPD scene's whole utah process (--spd, 512^2, 1 thread) in at most a
 * third of POV-Ray's trace time; judged by the wall medians, the CPU times beside them (a
 * loaded machine stretches wall time, both programs run on one thread). */
static void third_target(const double proc[2][N_SPD], const double *pov, const double *pov_cpu)
{
    size_t i;
    int n = 0, met = 0;
    printf("target: SPD whole utah process <= 1/3 of POV-Ray's trace time, 1 thread:\n");
    for (i = 0; i < N_SPD; i++) {
        if (pov[i] <= 0 || proc[0][i] <= 0)
            continue;
        n++;
        met += proc[0][i] * 3 <= pov[i];
        printf("  %-12s utah %7.0f ms (CPU %6.0f), POV-Ray trace %7.0f ms (CPU %6.0f): "
               "%.2f of it (CPU %.2f)\n", spd[i].pov, proc[0][i], proc[1][i], pov[i],
               pov_cpu[i], proc[0][i] / pov[i], pov_cpu[i] > 0 ? proc[1][i] / pov_cpu[i] : 0);
    }
    printf("target: SPD whole process at most a third of POV-Ray: %s (%d of %d)\n",
           n == 0 ? "not measured" : met == n ? "MET" : "NOT MET", met, n);
}

/* POV-Ray rows and the "faster than POV-Ray" target against utah's --spd BVH medians. */
static void povray_suite(bench_ctx *b, const double utah_ms[2][N_SPD],
                         const double proc[2][N_SPD])
{
    char dir[] = "/tmp/utah-bench-pov-XXXXXX", cmd[1024], path[600];
    double pov_ms[2][N_SPD], pov_cpu[N_SPD];
    bench_ctx pb = *b;
    size_t i;
    int th, met[2] = { 0, 0 }, n[2] = { 0, 0 };
    for (i = 0; i < N_SPD; i++)
        pov_cpu[i] = -1;
    if (system("command -v povray >/dev/null 2>&1") != 0) {
        printf("povray: skipped: povray not installed (Debian povray)\n"
               "target: whole SPD renders faster than POV-Ray: not measured\n");
        return;
    }
    if (!mkdtemp(dir)) {
        printf("povray: skipped: cannot make a temporary folder\n");
        return;
    }
    pb.reps = POV_REPS;
    printf("povray: %d repetitions a row (0.5 to 3 s a run: 5 would take the bench past 3 "
           "minutes); time = POV-Ray's reported trace time\n", POV_REPS);
    for (th = 1; th <= 2; th++)
        for (i = 0; i < N_SPD; i++) {
            double t[POV_REPS];
            char label[96];
            int r;
            pov_ms[th - 1][i] = -1;
            snprintf(path, sizeof path, "%s/%s.pov", dir, spd[i].pov);
            snprintf(cmd, sizeof cmd, "gunzip -c '%s/data/pov/%s.pov.gz' > '%s'", shared_root(),
                     spd[i].pov, path);
            if (system(cmd) != 0) {
                printf("povray: %s skipped: cannot unpack it\n", spd[i].pov);
                continue;
            }
            double c[POV_REPS];
            for (r = 0; r < POV_REPS; r++)
                if ((t[r] = povray_once(dir, spd[i].pov, th, &c[r])) < 0)
                    break;
            if (th == 1 && r == POV_REPS)
                pov_cpu[i] = bench_stats(c, POV_REPS).median;
            remove(path);
            snprintf(path, sizeof path, "%s/%s.png", dir, spd[i].pov);
            remove(path);
            if (r < POV_REPS) {
                printf("povray: %s failed\n", spd[i].pov);
                continue;
            }
            snprintf(label, sizeof label, "povray %s %dt (+A off, 512^2 centres)", spd[i].pov,
                     th);
            {
                bench_result res = bench_stats(t, POV_REPS);
                bench_row(&pb, "ray", label, res, 512.0 * 512 / 1e6, "Meye/s", -1, NULL);
                pov_ms[th - 1][i] = res.median;
            }
        }
    rmdir(dir);
    for (th = 0; th < 2; th++) {
        printf("target: SPD --spd render faster than POV-Ray, %d thread%s:", th + 1,
               th ? "s" : "");
        for (i = 0; i < N_SPD; i++) {
            if (pov_ms[th][i] < 0 || utah_ms[th][i] <= 0)
                continue;
            n[th]++;
            met[th] += utah_ms[th][i] < pov_ms[th][i];
            printf(" %s %.0f/%.0f ms", spd[i].pov, utah_ms[th][i], pov_ms[th][i]);
        }
        printf(" (utah/POV-Ray): %s (%d of %d faster)\n",
               n[th] && met[th] == n[th] ? "MET" : "NOT MET", met[th], n[th]);
    }
    third_target(proc, pov_ms[0], pov_cpu);
}

/* One target line per thread count: utah's rate u over the peer's p per teapot size, and
 * the median of the paired ratios q; judged on the 100k teapot (the scene). */
static void rate_target(const char *what, double need, const double u[4][2],
                        const double p[4][2], const double q[4][2])
{
    static const char *const sizes[4] = { "1k", "10k", "100k", "1M" };
    int s, th, ok = 1, any = 0;
    for (th = 0; th < 2; th++) {
        printf("target: %s >= %.1fx, %d thread%s:", what, need, th + 1, th ? "s" : "");
        for (s = 0; s < 4; s++) {
            if (p[s][th] <= 0)
                continue;
            if (s == 2) {
                any = 1;
                ok &= q[s][th] >= need;
            }
            printf(" %s %.2f/%.2f (%.2f)", sizes[s], u[s][th], p[s][th], q[s][th]);
        }
        printf(" Mrays/s\n");
    }
    printf("target: %s >= %.1fx on the 100k teapot: %s\n", what, need,
           any ? (ok ? "MET" : "NOT MET") : "not measured (no Embree)");
}

static void ray_target(const ray_rates *r)
{
    printf("(utah/Embree Mrays/s, wall; in brackets the median of utah/Embree over the reps,\n"
           "  each taken a moment after the other: the ratio the targets are judged by)\n");
    rate_target("primary rays / Embree rtcIntersect1", 1.0, r->utah, r->peer, r->ratio);
    rate_target("4x4 packets / Embree rtcIntersect16", 0.8, r->pk, r->p16, r->pratio);
}

/* --suite rays | spd (the SPD tables and POV-Ray): only that part (default: all). */
int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    ray_rates rates;
    double spd_ms[2][N_SPD], proc[2][N_SPD];
    char cli[600];
    const char *only = "";
    int rc = 0, i;
    bench_init(&b, argc, argv);
    for (i = 1; i + 1 < argc; i++)
        if (!strcmp(argv[i], "--suite"))
            only = argv[i + 1];
    memset(spd_ms, 0, sizeof spd_ms);
    memset(proc, 0, sizeof proc);
    {   /* the CLI beside the bench folder: $(BUILD)/utah for $(BUILD)/bench/bench_ray */
        const char *sl = strrchr(argv[0], '/');
        snprintf(cli, sizeof cli, "%.*s/../utah", sl ? (int)(sl - argv[0]) : 1,
                 sl ? argv[0] : ".");
    }
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    ut__test_switch(ctx, "kept-trees", false);   /* each rep builds its tree (bench_frames) */
    memset(&rates, 0, sizeof rates);
    if (strcmp(only, "spd")) {
        bench_header("ray: teapot, 512x512 rays, BVH; error = % rays != utah (Embree rows)");
        rc = ray_suite(&b, ctx, &rates);
        if (rc == 0 && !strcmp(only, "rays"))
            ray_target(&rates);
    }
    if (rc == 0 && strcmp(only, "rays")) {
        bench_header("ray: SPD scenes 256x256, 1 thread; error = % pixels != bvh");
        rc = suite(&b, ctx, small, sizeof small / sizeof small[0], false, 256, 1, true, NULL,
                   NULL, proc);
    }
    if (rc == 0 && strcmp(only, "rays")) {
        bench_header("ray: SPD benchmark sizes, --spd 512x512 corners, depth 5, 1 thread; "
                     "whole process: the CLI, PPM out");
        rc = suite(&b, ctx, spd, N_SPD, true, 512, 1, false, spd_ms[0],
                   access(cli, X_OK) == 0 ? cli : NULL, proc);
        if (access(cli, X_OK) != 0)
            printf("ray: whole-process rows skipped: no CLI at %s\n", cli);
    }
    if (rc == 0 && strcmp(only, "rays")) {
        bench_header("ray: SPD benchmark sizes, --spd 512x512 corners, depth 5, 2 threads");
        rc = suite(&b, ctx, spd, N_SPD, true, 512, 2, true, spd_ms[1], NULL, proc);
    }
    if (rc == 0 && strcmp(only, "rays")) {
        bench_header("ray: POV-Ray 3.7 on the same SPD scenes, 512x512");
        povray_suite(&b, (const double (*)[N_SPD])spd_ms, (const double (*)[N_SPD])proc);
    }
    if (rc == 0 && !strcmp(only, ""))
        ray_target(&rates);      /* next to the POV-Ray target */
    ut_context_destroy(ctx);
    return rc;
}
