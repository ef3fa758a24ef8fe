/* src/raster/bands.c: the band driver both number paths draw through (raster.h, "the
 * bands"): per-worker scratch, the bands on the pool with the caller's progress, and the
 * sum of the per-band counters. */
#include "raster.h"
#include "edges.h"
#include <string.h>

void ut__band_rows(const ut__raster_desc *d, size_t band, int *prow0, int *prow1, int *row0,
                   int *row1)
{
    *prow0 = (int)band * UT_BAND_ROWS;
    *prow1 = *prow0 + UT_BAND_ROWS;
    if (*prow1 > d->h)
        *prow1 = d->h;
    *row0 = *prow0 * d->ss;
    *row1 = *prow1 * d->ss;
}

void *ut__band_color(const ut__bands *b, int worker)
{
    return b->color ? (char *)b->color + (size_t)worker * b->px * b->color_size : NULL;
}

void *ut__band_depth(const ut__bands *b, int worker)
{
    return b->depth ? (char *)b->depth + (size_t)worker * b->px * b->depth_size : NULL;
}

ut_status ut__bands_init(ut_context *ctx, const ut__raster_desc *d, int threads,
                         size_t color_size, size_t depth_size, ut__bands *b)
{
    memset(b, 0, sizeof *b);
    b->n_bands = (d->h + UT_BAND_ROWS - 1) / UT_BAND_ROWS;
    {
        int cx0, cy0, cx1, cy1;
        ut__raster_clip(d, &cx0, &cy0, &cx1, &cy1);
        b->band0 = cy0 / UT_BAND_ROWS;
        b->n_run = (cy1 + UT_BAND_ROWS - 1) / UT_BAND_ROWS - b->band0;
    }
    b->threads = threads > 0 ? threads : ctx->threads;
    if (b->threads > b->n_run)            /* workers beyond the bands would idle */
        b->threads = b->n_run;
    if (b->threads < 1)
        b->threads = 1;
    b->px = (size_t)d->w * d->ss * (size_t)UT_BAND_ROWS * d->ss;
    b->color_size = color_size;
    b->depth_size = depth_size;
    if (color_size && !(b->color = ut__alloc_array(ctx, (size_t)b->threads * b->px,
                                                   color_size)))
        goto nomem;
    if (depth_size && !(b->depth = ut__alloc_array(ctx, (size_t)b->threads * b->px,
                                                   depth_size)))
        goto nomem;
    if (!(b->counts = ut__calloc(ctx, (size_t)b->n_bands, sizeof *b->counts)))
        goto nomem;
    return UT_OK;
nomem:
    ut__free(ctx, b->color);
    ut__free(ctx, b->depth);
    memset(b, 0, sizeof *b);
    return ut__nomem(ctx, "raster sample buffers");
}

/* The bands run are band0 .. band0 + n_run - 1: task i is band band0 + i. */
typedef struct band_task {
    ut__task_fn fn;
    void       *job;
    size_t      band0;
} band_task;

static void run_band(void *user, size_t i, int worker)
{
    const band_task *t = user;
    t->fn(t->job, t->band0 + i, worker);
}

ut_status ut__bands_run(ut_context *ctx, const ut__raster_desc *d, ut__bands *b,
                        ut__task_fn fn, void *job)
{
    band_task t;
    if (b->band0 == 0 && b->n_run == b->n_bands)
        return ut__parallel_for_progress(ctx, b->threads, (size_t)b->n_bands, fn, job,
                                         d->progress, d->progress_user);
    t.fn = fn;
    t.job = job;
    t.band0 = (size_t)b->band0;
    return ut__parallel_for_progress(ctx, b->threads, (size_t)b->n_run, run_band, &t,
                                     d->progress, d->progress_user);
}

bool ut__raster_clip_ok(const ut__raster_desc *d)
{
    int x0, y0, x1, y1;
    ut__raster_clip(d, &x0, &y0, &x1, &y1);
    return x0 >= 0 && y0 >= 0 && x0 < x1 && y0 < y1 && x1 <= d->w && y1 <= d->h &&
           (d->interleave == UT__IL_BANDS || (x1 - x0 == d->w && y1 - y0 == d->h));
}

void ut__bands_finish(ut_context *ctx, ut__bands *b, ut__raster_counts *total)
{
    int i, k;
    for (i = 0; b->counts && i < b->n_bands; i++) {
        const ut__raster_counts *c = &b->counts[i];
        total->pixels_shaded += c->pixels_shaded;
        total->depth_tests += c->depth_tests;
        total->depth_passes += c->depth_passes;
        total->line_pixels += c->line_pixels;
        for (k = 0; k < UT_OPS_N; k++)
            total->ops[k] += c->ops[k];
    }
    total->scratch_bytes = (size_t)b->threads * b->px * (b->color_size + b->depth_size);
    ut__free(ctx, b->color);
    ut__free(ctx, b->depth);
    ut__free(ctx, b->counts);
    memset(b, 0, sizeof *b);
}
