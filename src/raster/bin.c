/* src/raster/bin.c: binning, shared by the float and fixed paths and both engines: a
 * triangle's sample box (its setup's first half), and a counting sort of primitives into the
 * bands of rows they touch, in drawing order. */
#include "rast_impl.h"

void ut__raster_boxes(const ut__rtri *tris, size_t n, int w, int h, int ss, int32_t *boxes)
{
    size_t i;
    for (i = 0; i < n; i++) {
        float x[3], y[3];
        double area;
        int box[4];
        if (i + 2 * UT__PREFETCH < n)   /* a stream the hardware may not run far enough ahead on */
            ut__rast_prefetch(&tris[i + 2 * UT__PREFETCH]);
        if (!ut__rast_box(&tris[i], (float)ss, w * ss, h * ss, x, y, &area, box)) {
            box[0] = box[2] = box[3] = 0;
            box[1] = -1;
        }
        memcpy(&boxes[4 * i], box, sizeof box);
    }
}

/* The box pass shared by both engines' float paths: each triangle's sample box (box[1] = -1
 * when it is not drawn), then the bins of the bands its rows touch. */
typedef struct box_job {
    const ut__raster_desc *d;
    const ut__rtri *tris;
    size_t          n;
    int32_t        *boxes;       /* 4 per triangle */
    const int32_t  *use;         /* the boxes binned: boxes, or the caller's d->boxes */
} box_job;

static void box_chunk(void *user, size_t chunk, int worker)
{
    box_job *bj = user;
    size_t a = chunk * UT__SETUP_CHUNK, end = a + UT__SETUP_CHUNK;
    (void)worker;
    if (end > bj->n)
        end = bj->n;
    ut__raster_boxes(bj->tris + a, end - a, bj->d->w, bj->d->h, bj->d->ss, bj->boxes + 4 * a);
}

/* ut__bin's body, inlined where rows is a known function (the triangles' box_rows: a call
 * per triangle and pass cost about as much as the rest of the loop) */
static UT__INLINE ut_status bin_impl(ut_context *ctx, size_t n, ut__rows_fn rows,
                                    const void *user, int rows_per_band, int n_bands,
                                    uint32_t **items, size_t **start)
{
    size_t i, *fill;
    int pass, b, shift = -1;
    *items = NULL;
    for (b = 0; b < 30; b++)
        if (rows_per_band == 1 << b)
            shift = b;
    *start = ut__calloc(ctx, (size_t)n_bands + 1, sizeof **start);
    fill = ut__calloc(ctx, (size_t)n_bands + 1, sizeof *fill);
    if (!*start || !fill) {
        ut__free(ctx, fill);
        return ut__nomem(ctx, "raster bins");
    }
    for (pass = 0; pass < 2; pass++) {      /* 0: count per band; 1: place in order */
        if (pass == 1) {
            for (b = 0; b < n_bands; b++)
                (*start)[b + 1] += (*start)[b];
            *items = ut__alloc_array(ctx, (*start)[n_bands] ? (*start)[n_bands] : 1,
                                     sizeof **items);
            if (!*items) {
                ut__free(ctx, fill);
                return ut__nomem(ctx, "raster bins");
            }
            memcpy(fill, *start, (size_t)n_bands * sizeof *fill);
        }
        for (i = 0; i < n; i++) {
            int r0, r1, b1;
            if (!rows(user, i, &r0, &r1))
                continue;
            /* a shift where the band height is a power of two (an integer division costs
             * more than the rest of this loop); rows above the screen go to band 0 */
            r0 = r0 < 0 ? 0 : r0;
            r1 = r1 < 0 ? 0 : r1;
            b = shift >= 0 ? r0 >> shift : r0 / rows_per_band;
            b1 = shift >= 0 ? r1 >> shift : r1 / rows_per_band;
            for (; b <= b1 && b < n_bands; b++) {
                if (pass == 0)
                    (*start)[b + 1]++;
                else
                    (*items)[fill[b]++] = (uint32_t)i;
            }
        }
    }
    ut__free(ctx, fill);
    return UT_OK;
}

static bool box_rows(const void *user, size_t i, int *r0, int *r1)
{
    const int32_t *box = &((const box_job *)user)->use[4 * i];
    *r0 = box[1];
    *r1 = box[3];
    return *r0 >= 0;
}

/* *boxes (d->boxes, or made here: then also *owned, which the caller frees) and the bins of
 * the n triangles; *n_skipped counts those not drawn.  On failure nothing is left
 * allocated. */
ut_status ut__rast_box_and_bin(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                             size_t n, int threads, int n_bands, const int32_t **boxes,
                             int32_t **owned, uint32_t **items, size_t **start,
                             size_t *n_skipped)
{
    box_job bj;
    ut_status st = UT_OK;
    size_t i;
    *items = NULL;
    *start = NULL;
    *owned = NULL;
    bj.d = d;
    bj.tris = tris;
    bj.n = n;
    bj.boxes = NULL;
    if (d->boxes) {
        bj.use = d->boxes;
    } else {
        if (!(bj.boxes = *owned = ut__alloc_array(ctx, n ? 4 * n : 4, sizeof **owned)))
            return ut__nomem(ctx, "raster bins");
        bj.use = bj.boxes;
        st = ut__parallel_for(ctx, threads, (n + UT__SETUP_CHUNK - 1) / UT__SETUP_CHUNK, box_chunk,
                              &bj);
    }
    if (st != UT_OK ||
        (st = bin_impl(ctx, n, box_rows, &bj, UT_BAND_ROWS * d->ss, n_bands, items, start)) !=
            UT_OK) {
        ut__free(ctx, *owned);
        ut__free(ctx, *items);
        ut__free(ctx, *start);
        *owned = NULL;
        *items = NULL;
        *start = NULL;
        return st;
    }
    *boxes = bj.use;
    *n_skipped = 0;
    for (i = 0; i < n; i++)
        *n_skipped += bj.use[4 * i + 1] < 0;
    return UT_OK;
}

ut_status ut__bin(ut_context *ctx, size_t n, ut__rows_fn rows, const void *user,
                  int rows_per_band, int n_bands, uint32_t **items, size_t **start)
{
    return bin_impl(ctx, n, rows, user, rows_per_band, n_bands, items, start);
}

/* ---- the OpenCL engine's view (raster.h): the float path's kernel sets up triangles
 * itself from the ut__rtri array; the host only bins them ---- */

void ut__raster_prep_free(ut_context *ctx, ut__raster_prep *p)
{
    if (p->rec_owned)
        ut__free(ctx, p->rec);
    ut__free(ctx, p->bin_tris);
    ut__free(ctx, p->bin_start);
    ut__free(ctx, p->boxes_owned);
    memset(p, 0, sizeof *p);
}

ut_status ut__raster_prepare_float(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p)
{
    const int32_t *boxes = NULL;
    int32_t *owned = NULL;
    ut_status st;
    int threads = d->threads > 0 ? d->threads : ctx->threads;
    memset(p, 0, sizeof *p);
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || d->n_attr < 0 ||
        d->n_attr > UT__RA_MAX || n >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad description");
    p->n_bands = (d->h + UT_BAND_ROWS - 1) / UT_BAND_ROWS;
    if ((st = ut__rast_box_and_bin(ctx, d, tris, n, threads, p->n_bands, &boxes, &owned,
                                   &p->bin_tris, &p->bin_start, &p->n_degenerate)) != UT_OK)
        return st;
    p->bytes = p->bin_start[p->n_bands] * 4 + ((size_t)p->n_bands + 1) * sizeof(size_t) +
               (owned ? 4 * n * sizeof *boxes : 0);
    p->boxes = boxes;
    p->boxes_owned = owned;
    return UT_OK;
}
