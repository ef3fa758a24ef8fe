/* bench/bench_region.c: the middle eighth (each way) of a frame of the teapot, tessellated
 * once, drawn as a region (ut_render_opts.region) against the whole frame drawn and the
 * region cut out of it, for each renderer that draws regions: the C raster paths (8192^2
 * frames), the reference path (1024^2), the OpenCL Z-buffer kernels (4096^2) and ray kernel
 * (1024^2).  Time, and the peak of the context's live allocations (a counting allocator;
 * an OpenCL driver's own device memory is not in it).  Error: the largest difference of the
 * region's pixels from the whole frame's (0: bit for bit).  Without an OpenCL platform the
 * CL rows are skipped with the reason printed. */
#include "bench_scenes.h"

/* a case's frame: full x full, the region part x part at (x0, x0) */
typedef struct frame { int full, part, x0; } frame;

/* Live bytes and their peak: each block carries its size in front. */
typedef struct peak_alloc { size_t live, peak; } peak_alloc;
#define HDR 16

static void *pa_alloc(size_t n, void *user)
{
    peak_alloc *p = user;
    unsigned char *b = malloc(n + HDR);
    if (!b)
        return NULL;
    memcpy(b, &n, sizeof n);
    p->live += n;
    if (p->live > p->peak)
        p->peak = p->live;
    return b + HDR;
}

static void pa_free(void *q, void *user)
{
    peak_alloc *p = user;
    size_t n;
    if (!q)
        return;
    memcpy(&n, (unsigned char *)q - HDR, sizeof n);
    p->live -= n;
    free((unsigned char *)q - HDR);
}

static void *pa_realloc(void *q, size_t n, void *user)
{
    peak_alloc *p = user;
    size_t old = 0;
    unsigned char *b;
    if (!q)
        return pa_alloc(n, user);
    memcpy(&old, (unsigned char *)q - HDR, sizeof old);
    if (!(b = realloc((unsigned char *)q - HDR, n + HDR)))
        return NULL;
    memcpy(b, &n, sizeof n);
    p->live = p->live - old + n;
    if (p->live > p->peak)
        p->peak = p->live;
    return b + HDR;
}

/* The region of img (the whole frame) into part. */
static void crop(const frame *f, const ut_image *img, ut_image *part)
{
    size_t px = ut_image_pixel_size(ut_image_format(img));
    int y;
    for (y = 0; y < f->part; y++)
        memcpy((char *)ut_image_data(part) + (size_t)y * ut_image_stride(part),
               (const char *)ut_image_cdata(img) + (size_t)(f->x0 + y) * ut_image_stride(img) +
               (size_t)f->x0 * px, (size_t)f->part * px);
}

/* One row: reps of the region drawn whole-frame-and-cut (whole) or through the scissor;
 * the peak is over them, the error against ref (the cut of a whole frame). */
static void region_row(bench_ctx *b, ut_context *ctx, peak_alloc *pa, ut_scene *sc,
                       const frame *f, ut_render_opts o, ut_pixel_format fmt, bool whole,
                       const char *name, ut_image *ref)
{
    ut_image *part = NULL, *img = NULL;
    double t[64], rmse = 0, pct = 0, maxd = -1;     /* -1: the reference itself */
    char row[96];
    size_t base;
    int r;
    if (ut_image_create(ctx, f->part, f->part, fmt, &part) != UT_OK)
        exit(1);
    base = pa->live;
    pa->peak = pa->live;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        ut_status st;
        if (whole) {
            o.region = (ut_region){ 0, 0, 0, 0 };
            if (ut_image_create(ctx, f->full, f->full, fmt, &img) != UT_OK)
                exit(1);
            st = ut_render(ctx, sc, &o, img, NULL);
            crop(f, img, part);
            ut_image_free(img);
        } else {
            o.region = (ut_region){ f->x0, f->x0, f->x0 + f->part, f->x0 + f->part };
            st = ut_render(ctx, sc, &o, part, NULL);
        }
        if (st != UT_OK) {
            fprintf(stderr, "bench_region: %s\n", ut_last_error(ctx));
            exit(1);
        }
        t[r] = bench_now_ms() - t0;
    }
    if (ref) {
        bench_compare(ref, part, &rmse, &maxd, &pct);
    } else {
        ut_image_free(part);
        part = NULL;
    }
    snprintf(row, sizeof row, "%s (peak %.1f MiB)", name,
             (double)(pa->peak - base) / (1024.0 * 1024.0));
    bench_row(b, "region", row, bench_stats(t, r), (double)f->part * f->part / 1e6, "Mpx/s",
              maxd, "max");
    ut_image_free(part);
}

/* One case: what is drawn, into which format, in which frame. */
typedef struct rcase {
    ut_mode mode;
    ut_path path;
    ut_engine engine;
    int ss;
    ut_filter filter;
    ut_pixel_format fmt;
    frame f;
    const char *name;
} rcase;

/* Case c's reference (its region cut from one whole frame), then its two rows; false when
 * the renderer is refused here (no OpenCL platform: the reason printed). */
static bool region_case(bench_ctx *b, ut_context *ctx, peak_alloc *pa, ut_scene *sc,
                        const rcase *c)
{
    ut_render_opts o;
    ut_image *ref = NULL, *img = NULL;
    ut_status st;
    char name[80];
    memset(&o, 0, sizeof o);
    o.width = c->f.full;
    o.height = c->f.full;
    o.mode = c->mode;
    o.raster.path = c->path;
    o.raster.supersample = c->ss;
    o.raster.filter = c->filter;
    o.engine.kind = c->engine;
    if (ut_image_create(ctx, c->f.part, c->f.part, c->fmt, &ref) != UT_OK ||
        ut_image_create(ctx, c->f.full, c->f.full, c->fmt, &img) != UT_OK)
        exit(1);
    if ((st = ut_render(ctx, sc, &o, img, NULL)) != UT_OK) {
        if (st != UT_ERR_UNSUPPORTED) {
            fprintf(stderr, "bench_region: %s\n", ut_last_error(ctx));
            exit(1);
        }
        printf("%-44s skipped: %s\n", c->name, ut_last_error(ctx));
        ut_image_free(img);
        ut_image_free(ref);
        return false;
    }
    crop(&c->f, img, ref);
    ut_image_free(img);
    snprintf(name, sizeof name, "%s %d^2, whole + cut", c->name, c->f.full);
    region_row(b, ctx, pa, sc, &c->f, o, c->fmt, true, name, NULL);
    snprintf(name, sizeof name, "%s %d^2, region", c->name, c->f.full);
    region_row(b, ctx, pa, sc, &c->f, o, c->fmt, false, name, ref);
    ut_image_free(ref);
    return true;
}

int main(int argc, char **argv)
{
    static const rcase cases[] = {
        { UT_MODE_FLAT, UT_PATH_DEFAULT, UT_ENGINE_DEFAULT, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBA8, { 8192, 1024, 3584 }, "flat 8-bit" },
        { UT_MODE_GOURAUD, UT_PATH_DEFAULT, UT_ENGINE_DEFAULT, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBAF32, { 8192, 1024, 3584 }, "gouraud float" },
        { UT_MODE_PHONG, UT_PATH_REF, UT_ENGINE_DEFAULT, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBAF32, { 1024, 128, 448 }, "ref phong float" },
        { UT_MODE_GOURAUD, UT_PATH_REF, UT_ENGINE_DEFAULT, 2, UT_FILTER_TENT3,
          UT_PIXEL_FORMAT_RGBA8, { 1024, 128, 448 }, "ref gouraud ss2 tent3 8-bit" },
        { UT_MODE_PHONG, UT_PATH_DEFAULT, UT_ENGINE_CL, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBA8, { 4096, 512, 1792 }, "CL phong 8-bit" },
        { UT_MODE_GOURAUD, UT_PATH_FIXED, UT_ENGINE_CL, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBA8, { 4096, 512, 1792 }, "CL fixed gouraud 8-bit" },
        { UT_MODE_RAY, UT_PATH_DEFAULT, UT_ENGINE_CL, 0, UT_FILTER_DEFAULT,
          UT_PIXEL_FORMAT_RGBA8, { 1024, 128, 448 }, "CL ray 8-bit" },
    };
    bench_ctx b;
    peak_alloc pa = { 0, 0 };
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_scene *sc;
    size_t i;
    bool cl = true;
    bench_init(&b, argc, argv);
    memset(&d, 0, sizeof d);
    d.allocator.alloc_fn = pa_alloc;
    d.allocator.realloc_fn = pa_realloc;
    d.allocator.free_fn = pa_free;
    d.allocator.user = &pa;
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 1;
    sc = bench_teapot(ctx, 8192, 8192, 12);
    bench_header("region: the middle eighth of a frame (teapot), region vs whole + cut");
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (cl || cases[i].engine != UT_ENGINE_CL)
            cl = region_case(&b, ctx, &pa, sc, &cases[i]) || cases[i].engine != UT_ENGINE_CL;
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
