/* bench/bench_frames.c: frames of a camera flying round a still scene in one process, as
 * `utah render --frames` draws them, with the trees kept on the context across frames and
 * with them rebuilt every frame (the test switch "kept-trees" off): the world-space BSP on
 * the teapot at --tess 13 (10816 triangles, 512 x 384 flat) and the BVH on the teapot at
 * --tess 40 (102400 triangles, 256 x 192 ray traced, 2 threads).  Per-frame ms over the
 * frames (the kept run's median is a frame that took the tree; its max the frame that built
 * it); error: % of pixels of all frames that differ from the rebuilt frames' (0: the same
 * tree, the same image).
 * Usage: bench_frames [--csv FILE] [--reps N] (reps: frames, at least 8). */
#include "bench.h"
#include "utah.h"
#include "core/core.h"
#include <math.h>

#define FRAMES_MAX 64

typedef struct fly {
    const char *name;
    ut_mode     mode;
    int         tess, w, h, threads;
} fly;

static const fly flies[] = {
    { "world bsp", UT_MODE_FLAT, 13, 512, 384, 1 },
    { "bvh ray", UT_MODE_RAY, 40, 256, 192, 2 },
};

/* Frame i of n: the camera on a circle round the teapot, a little above it. */
static ut_camera frame_camera(int i, int n)
{
    double a = 2 * 3.14159265358979 * (double)i / (double)n;
    ut_camera c;
    memset(&c, 0, sizeof c);
    c.from = ut_v3d(0.25 + 9.5 * sin(a), 3.6, 9.5 * cos(a));
    c.at = ut_v3d(0.25, 1.2, 0);
    c.up = ut_v3d(0, 1, 0);
    c.fov_deg = 34;
    c.hither = 0.1;
    c.yon = 1000;
    return c;
}

/* The n frames into img[] (kept: trees kept across them, else rebuilt), per-frame ms into
 * ms[], the frames that took a kept tree into *taken. */
static int run_frames(ut_context *ctx, ut_scene *sc, const fly *f, bool kept, int n,
                      ut_image **img, double *ms, int *taken)
{
    ut_render_opts o;
    int i;
    memset(&o, 0, sizeof o);
    o.width = f->w;
    o.height = f->h;
    o.mode = f->mode;
    o.tess.n = f->tess;
    o.threads = f->threads;
    o.raster.visibility = f->mode == UT_MODE_RAY ? UT_VISIBILITY_DEFAULT : UT_VISIBILITY_BSP;
    o.raster.bsp_space = UT_BSP_SPACE_WORLD;
    o.ray.accel = UT_ACCEL_BVH;
    ut__test_switch(ctx, "kept-trees", kept);
    *taken = 0;
    for (i = 0; i < n; i++) {
        ut_camera cam = frame_camera(i, n);
        ut_render_stats rs;
        double t0;
        t0 = bench_now_ms();
        if (ut_scene_set_camera(sc, &cam) != UT_OK || ut_render(ctx, sc, &o, img[i], &rs) !=
            UT_OK) {
            printf("frames: %s: %s\n", f->name, ut_last_error(ctx));
            return 1;
        }
        ms[i] = bench_now_ms() - t0;
        *taken += rs.raster.bsp_world_reused != 0 || rs.ray.accel_reused;
    }
    return 0;
}

static int fly_rows(bench_ctx *b, ut_context *ctx, ut_scene *sc, const fly *f, int n)
{
    ut_image *ref[FRAMES_MAX], *img[FRAMES_MAX];
    double ms[2][FRAMES_MAX], differ = 0;
    int i, k, taken[2], rc = 0;
    for (i = 0; i < n; i++) {
        ref[i] = img[i] = NULL;
        if (ut_image_create(ctx, f->w, f->h, UT_PIXEL_FORMAT_RGBA8, &ref[i]) != UT_OK ||
            ut_image_create(ctx, f->w, f->h, UT_PIXEL_FORMAT_RGBA8, &img[i]) != UT_OK)
            rc = 1;
    }
    for (k = 0; k < 2 && rc == 0; k++)
        rc = run_frames(ctx, sc, f, k == 1, n, k ? img : ref, ms[k], &taken[k]);
    for (i = 0; i < n && rc == 0; i++) {
        ut_diff d;
        if ((rc = ut_image_diff(ref[i], img[i], &d) != UT_OK) == 0)
            differ += (double)d.pixels_differing;
    }
    for (k = 0; k < 2 && rc == 0; k++) {
        char label[96];
        snprintf(label, sizeof label, "%s x%d, tree %s (%d taken)", f->name, n,
                 k ? "kept" : "per frame", taken[k]);
        bench_row(b, "frames", label, bench_stats(ms[k], n), 1, "frames/s",
                  k ? 100 * differ / ((double)n * f->w * f->h) : -1, "% px");
    }
    for (i = 0; i < n; i++) {
        ut_image_free(ref[i]);
        ut_image_free(img[i]);
    }
    return rc;
}

int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_context_desc cd;
    ut_scene *sc = NULL;
    size_t i;
    int rc = 0, n;
    bench_init(&b, argc, argv);
    n = b.reps < 8 ? 8 : b.reps > FRAMES_MAX ? FRAMES_MAX : b.reps;
    memset(&cd, 0, sizeof cd);
    cd.threads = 2;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    if (ut_scene_load(ctx, "scenes/demo.utah", &sc) != UT_OK) {
        printf("frames: skipped: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("frames: a camera round the still teapot in one process; per-frame ms; "
                 "error = % px != rebuilt");
    for (i = 0; i < sizeof flies / sizeof flies[0] && rc == 0; i++)
        rc = fly_rows(&b, ctx, sc, &flies[i], n);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return rc;
}
