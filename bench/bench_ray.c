/* bench/bench_ray.c: the Whitted ray tracer on the SPD scenes (../shared/data/nff):
 * (1) size-2 scenes at 256 x 256, one thread: BVH, grid, and no accelerator on the small
 * ones; (2) the SPD benchmark sizes under --spd (512 x 512, 513 x 513 corner rays, depth 5,
 * no cut-off), 2 threads: BVH, and the grid where it takes under a few seconds.  Each row:
 * median/min/max ms of a whole render (bench/bench.h), Mrays/s (eye + reflection +
 * refraction + shadow rays), the build time in the label, and the error against the BVH
 * image: the percentage of pixels that differ (must be 0: same closest hits). */
#include "bench.h"
#include "utah.h"

typedef struct row_scene { const char *file; int none; int grid; } row_scene;

static const row_scene small[] = {
    { "balls-s2.nff", 1, 1 }, { "teapot-s2.nff", 0, 1 }, { "gears-s1.nff", 0, 1 },
    { "mount-s2.nff", 0, 1 }, { "rings-s2.nff", 0, 1 }, { "tetra-s2.nff", 1, 1 },
    { "tree-s2.nff", 1, 1 },
};
/* grid off for balls and tree: their ground polygon makes the uniform grid a "teapot in a
 * stadium" (6 s and 24 s a frame; docs/rendering.md) */
static const row_scene spd[] = {
    { "bench/balls.nff", 0, 0 }, { "bench/gears.nff", 0, 1 }, { "bench/mount.nff", 0, 1 },
    { "bench/rings.nff", 0, 1 }, { "bench/teapot-s12.nff", 0, 1 }, { "bench/tetra.nff", 0, 1 },
    { "bench/tree.nff", 0, 0 },
};

static const char *shared_root(void)
{
    const char *r = getenv("UT_SHARED");
    return r ? r : "../shared";
}

static int run_row(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const char *name,
                   ut_accel accel, bool is_spd, int size, int threads, ut_image *ref,
                   ut_image *img)
{
    ut_render_opts o;
    ut_render_stats rs;
    double t[64], err = 0, rays;
    char label[96];
    int r;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.accel = accel;
    o.spd = is_spd;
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
    rays = (double)(rs.rays_eye + rs.rays_reflect + rs.rays_refract + rs.rays_shadow);
    snprintf(label, sizeof label, "%s %s (%lu prim, build %.1f ms)", name,
             accel == UT_ACCEL_BVH ? "bvh" : accel == UT_ACCEL_GRID ? "grid" : "none",
             (unsigned long)rs.primitives, rs.accel_build_ms);
    bench_row(b, "ray", label, bench_stats(t, r), rays / 1e6, "Mrays/s", err, "% px");
    return 0;
}

static int suite(bench_ctx *b, ut_context *ctx, const row_scene *rows, size_t n, bool is_spd,
                 int size, int threads)
{
    ut_image *ref = NULL, *img = NULL;
    size_t i;
    int rc = 0;
    if (ut_image_create(ctx, size, size, UT_PIXEL_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, size, size, UT_PIXEL_RGBA8, &img) != UT_OK)
        return 1;
    for (i = 0; i < n && rc == 0; i++) {
        char path[512];
        ut_scene *sc = NULL;
        snprintf(path, sizeof path, "%s/data/nff/%s", shared_root(), rows[i].file);
        if (ut_scene_load(ctx, path, &sc) != UT_OK) {
            printf("ray: %s skipped: %s\n", rows[i].file, ut_last_error(ctx));
            continue;
        }
        rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_BVH, is_spd, size, threads, ref, img);
        if (rc == 0 && rows[i].grid)
            rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_GRID, is_spd, size, threads, ref,
                         img);
        if (rc == 0 && rows[i].none)
            rc = run_row(b, ctx, sc, rows[i].file, UT_ACCEL_NONE, is_spd, size, threads, ref,
                         img);
        ut_scene_free(sc);
    }
    ut_image_free(ref);
    ut_image_free(img);
    return rc;
}

int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    int rc;
    bench_init(&b, argc, argv);
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    bench_header("ray: SPD scenes 256x256, 1 thread; error = % pixels != bvh");
    rc = suite(&b, ctx, small, sizeof small / sizeof small[0], false, 256, 1);
    if (rc == 0) {
        bench_header("ray: SPD benchmark sizes, --spd 512x512 corners, depth 5, 2 threads");
        rc = suite(&b, ctx, spd, sizeof spd / sizeof spd[0], true, 512, 2);
    }
    ut_context_destroy(ctx);
    return rc;
}
