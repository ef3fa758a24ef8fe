/* src/raster/immediate.c: immediate drawing (raster.h): one thread, each triangle set up
 * and drawn as it comes into RGBA8 and one full-frame depth buffer (a scissor's: its rows,
 * whole width, its columns copied out at the end), with the bands' setup, rows and
 * samples. */
#include "rast_impl.h"

struct ut__raster_imm {
    ut__rast_job      j;           /* the description and the band state draw_tri reads */
    float            *depth;       /* w * rows, or NULL without a depth test */
    uint8_t          *rows;        /* a scissor's rows, whole width (else d->out_u8) */
    int               row0, row1;  /* the rows drawn: the scissor's, or all */
    ut__raster_counts counts;
};

bool ut__raster_imm_ok(const ut__raster_desc *d, int threads)
{
    return threads == 1 && d->ss == 1 && !ut__filter_blurs(d->filter) &&
           d->interleave == UT__IL_BANDS && !d->span && !d->tris_depth_only &&
           !d->lines_depth_test && d->w >= 1 && d->h >= 1 && d->n_attr >= 0 &&
           d->n_attr <= UT__RA_MAX;
}

ut_status ut__raster_imm_begin(ut_context *ctx, const ut__raster_desc *d, ut__raster_imm **out)
{
    ut__raster_imm *im;
    size_t n;
    uint8_t bg[4];
    int k, cx0, cx1;
    *out = NULL;
    if (!ut__raster_imm_ok(d, 1) || !d->out_u8 || !ut__raster_clip_ok(d))
        return ut__fail(ctx, UT_ERR_ARG, "raster: no immediate drawing for this description");
    if (!(im = ut__calloc(ctx, 1, sizeof *im)))
        return ut__nomem(ctx, "the immediate rasterizer");
    ut__rast_clip_init(&im->j, d);
    ut__raster_clip(d, &cx0, &im->row0, &cx1, &im->row1);
    n = (size_t)d->w * (size_t)(im->row1 - im->row0);
    if ((im->j.clip && !(im->rows = ut__alloc_array(ctx, n, 4))) ||
        (d->depth_test && !(im->depth = ut__alloc_array(ctx, n, sizeof *im->depth)))) {
        const char *what = im->j.clip && !im->rows ? "the region's colour rows"
                                                   : "the depth buffer";
        ut__free(ctx, im->rows);
        ut__free(ctx, im);
        return ut__nomem(ctx, what);
    }
    im->j.d = d;
    im->j.out_u8 = d->out_u8;
    im->j.direct8 = true;
    im->j.plain_gouraud = !d->shade && d->color_attr && d->interp == UT__INTERP_AFFINE;
    im->j.wide = ut__rast_rows_pick(ctx);
    for (k = 0; k < 4; k++)
        bg[k] = ut__to_u8(d->background[k]);
    ut__rast_fill(im->rows ? im->rows : d->out_u8, bg, 4, n);
    if (im->depth) {
        float one = 1.0f;
        ut__rast_fill(im->depth, &one, sizeof one, n);
    }
    im->counts.scratch_bytes = (im->depth ? n * sizeof *im->depth : 0) + (im->rows ? n * 4 : 0);
    *out = im;
    return UT_OK;
}

void ut__raster_imm_draw(ut__raster_imm *im, const ut__rtri *tris, size_t n)
{
    const ut__raster_desc *d = im->j.d;
    size_t i;
    im->j.tris = tris;
    im->j.n_tris = n;
    for (i = 0; i < n; i++) {
        /* setup_of's setup from tri_box's box, which is what the bands bin by */
        float zoff =
            d->depth_test ? ut__rast_depth_offset(&tris[i], d->offset_factor, d->offset_units) : 0;
        ut__rast_setup s;
        if (!ut__rast_setup_tri(&tris[i], 1.0f, d->w, d->h, zoff, &s)) {
            im->counts.tris_degenerate++;
            continue;
        }
        ut__rast_draw_tri(&im->j, i, &s, d->w, im->row0, im->row1, NULL,
                          im->rows ? im->rows : d->out_u8, im->depth, &im->counts, 0);
    }
}

void ut__raster_imm_end(ut_context *ctx, ut__raster_imm *im, ut__raster_counts *counts)
{
    if (!im)
        return;
    if (counts)
        *counts = im->counts;
    if (im->rows) {              /* the scissor's columns of its rows */
        const ut__raster_desc *d = im->j.d;
        int cx0, cy0, cx1, cy1, y;
        ut__raster_clip(d, &cx0, &cy0, &cx1, &cy1);
        for (y = cy0; y < cy1; y++)
            memcpy(d->out_u8 + 4 * (size_t)(y - cy0) * (size_t)(cx1 - cx0),
                   im->rows + 4 * ((size_t)(y - cy0) * (size_t)d->w + (size_t)cx0),
                   4 * (size_t)(cx1 - cx0));
    }
    ut__free(ctx, im->rows);
    ut__free(ctx, im->depth);
    ut__free(ctx, im);
}

