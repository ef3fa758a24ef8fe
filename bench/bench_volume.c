/* bench/bench_volume.c: the volume ray caster and marching cubes, speed against error.
 *  - CThead (scenes/cthead.utah, its data from ../shared/data) at 512^2: composite at steps
 *    1, 0.5, 0.25 (trilinear), nearest and tricubic at 0.5, skipping off, 1 and 2 threads,
 *    --engine cl; MIP and iso, also on --engine cl; each fast row with its RMSE against
 *    --path ref (the same method and filter at 1/16-voxel steps, rendered once and timed
 *    once: a note line, not a row; tricubic is measured against the trilinear reference,
 *    and so is splatting, on all threads and on one);
 *  - marching cubes on Marschner-Lobb 41^3 and 128^3 (iso 0.5) and on CThead (iso 1500),
 *    all threads and (CThead) one: ms and triangles, and on the sphere field 128^3 the
 *    relative area error; the plain Lorensen-Cline table (--mc lorensen) beside the
 *    decider on Marschner-Lobb 128^3, the sphere and CThead.
 * Without the CThead data its rows are skipped with the reason.
 * Usage: bench_volume [--csv FILE] [--reps N] [--quick] (--quick: 256^2) */
#include "bench_scenes.h"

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

/* One timed row of opts o, its error against ref. */
static void row(bench_ctx *b, ut_context *ctx, ut_scene *sc, ut_render_opts o, ut_image *img,
                const ut_image *ref, const char *name, int size)
{
    bench_result r;
    double rmse, max_abs, pct;
    if (!bench_time_render(b, ctx, sc, o, img, &r)) {
        printf("%-44s skipped: %s\n", name, ut_last_error(ctx));
        return;
    }
    bench_compare(img, ref, &rmse, &max_abs, &pct);
    bench_row(b, SUITE, name, r, (double)size * size / 1e6, "Mray/s", rmse, "rmse");
    printf("%-44s max abs %.3g, %.3f%% pixels off by > 1/255\n", "", max_abs, pct);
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

static void cthead_rows(bench_ctx *b, ut_context *ctx, int size)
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
    o.volume.step = 0.5;
    o.volume.no_skip = true;
    snprintf(name, sizeof name, "cthead %d composite step 0.5 no skipping", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.volume.no_skip = false;
    o.threads = 1;
    snprintf(name, sizeof name, "cthead %d composite step 0.5 1 thread", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.threads = 2;
    snprintf(name, sizeof name, "cthead %d composite step 0.5 2 threads", size);
    row(b, ctx, sc, o, img, ref, name, size);
    o.threads = 0;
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
static void mc_row(bench_ctx *b, ut_context *ctx, ut_scene *sc, double iso, const char *name,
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
}

int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_scene *sc;
    int i, quick = 0;
    bench_init(&b, argc, argv);
    for (i = 1; i < argc; i++)
        quick |= !strcmp(argv[i], "--quick");
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    bench_header("volume ray casting against --path ref (all threads unless said)");
    cthead_rows(&b, ctx, quick ? 256 : 512);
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
    ut_context_destroy(ctx);
    if (b.csv)
        fclose(b.csv);
    return 0;
}
