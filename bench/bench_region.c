/* bench/bench_region.c: a 1024 x 1024 region of an 8192 x 8192 raster frame (the teapot,
 * tessellated once), drawn through the rasterizers' scissor (ut_render_opts.region) against
 * the whole frame drawn and the region cut out of it: time, and the peak of the context's
 * live allocations (a counting allocator).  Error: the largest difference of the region's
 * pixels from the whole frame's (0: bit for bit). */
#include "bench_scenes.h"

#define FULL 8192
#define PART 1024
#define X0 3584            /* the region: the middle of the frame, where the teapot is */
#define Y0 3584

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

/* The region of img (FULL x FULL) into part. */
static void crop(const ut_image *img, ut_image *part)
{
    size_t px = ut_image_pixel_size(ut_image_format(img));
    int y;
    for (y = 0; y < PART; y++)
        memcpy((char *)ut_image_data(part) + (size_t)y * ut_image_stride(part),
               (const char *)ut_image_cdata(img) + (size_t)(Y0 + y) * ut_image_stride(img) +
               (size_t)X0 * px, (size_t)PART * px);
}

/* One row: reps of the region drawn whole-frame-and-cut (whole) or through the scissor;
 * the peak is over them, the error against ref (the cut of a whole frame). */
static void region_row(bench_ctx *b, ut_context *ctx, peak_alloc *pa, ut_scene *sc,
                       ut_render_opts o, ut_pixel_format fmt, bool whole, const char *name,
                       ut_image *ref)
{
    ut_image *part = NULL, *img = NULL;
    double t[64], rmse = 0, pct = 0, maxd = -1;     /* -1: the reference itself */
    char row[96];
    size_t base;
    int r;
    if (ut_image_create(ctx, PART, PART, fmt, &part) != UT_OK)
        exit(1);
    base = pa->live;
    pa->peak = pa->live;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        ut_status st;
        if (whole) {
            o.region = (ut_region){ 0, 0, 0, 0 };
            if (ut_image_create(ctx, FULL, FULL, fmt, &img) != UT_OK)
                exit(1);
            st = ut_render(ctx, sc, &o, img, NULL);
            crop(img, part);
            ut_image_free(img);
        } else {
            o.region = (ut_region){ X0, Y0, X0 + PART, Y0 + PART };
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
    snprintf(row, sizeof row, "%s (peak %.0f MiB)", name,
             (double)(pa->peak - base) / (1024.0 * 1024.0));
    bench_row(b, "region", row, bench_stats(t, r), (double)PART * PART / 1e6, "Mpx/s", maxd,
              "max");
    ut_image_free(part);
}

int main(int argc, char **argv)
{
    static const struct { ut_mode mode; ut_pixel_format fmt; const char *name; } cases[] = {
        { UT_MODE_FLAT, UT_PIXEL_FORMAT_RGBA8, "flat 8-bit" },
        { UT_MODE_GOURAUD, UT_PIXEL_FORMAT_RGBAF32, "gouraud float" },
    };
    bench_ctx b;
    peak_alloc pa = { 0, 0 };
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_scene *sc;
    size_t i;
    bench_init(&b, argc, argv);
    memset(&d, 0, sizeof d);
    d.allocator.alloc_fn = pa_alloc;
    d.allocator.realloc_fn = pa_realloc;
    d.allocator.free_fn = pa_free;
    d.allocator.user = &pa;
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 1;
    sc = bench_teapot(ctx, FULL, FULL, 12);
    bench_header("region: 1024 x 1024 of an 8192 x 8192 frame (teapot)");
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ut_render_opts o;
        ut_image *ref = NULL, *img = NULL;
        char name[64];
        memset(&o, 0, sizeof o);
        o.width = FULL;
        o.height = FULL;
        o.mode = cases[i].mode;
        /* the reference: the region cut from one whole frame */
        if (ut_image_create(ctx, PART, PART, cases[i].fmt, &ref) != UT_OK ||
            ut_image_create(ctx, FULL, FULL, cases[i].fmt, &img) != UT_OK ||
            ut_render(ctx, sc, &o, img, NULL) != UT_OK)
            return 1;
        crop(img, ref);
        ut_image_free(img);
        snprintf(name, sizeof name, "%s, whole + cut", cases[i].name);
        region_row(&b, ctx, &pa, sc, o, cases[i].fmt, true, name, NULL);
        snprintf(name, sizeof name, "%s, scissor", cases[i].name);
        region_row(&b, ctx, &pa, sc, o, cases[i].fmt, false, name, ref);
        ut_image_free(ref);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
