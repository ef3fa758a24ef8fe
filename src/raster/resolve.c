/* src/raster/resolve.c: from samples to pixels: the weighted mean (box or tent,
 * src/core/tent.h) of a band's rows into floats or straight into 8-bit RGBA (the whole-pixel
 * blurs after it: src/core/filter.c); bytes by core's ut__unorm8_row, round(clamp(c) * 255). */
#include "rast_impl.h"
#include "../core/tent.h"

/* Fill n items of `size` bytes with copies of *item: one, then doubling copies up to a
 * block of about FILL_BLOCK bytes, then that block copied over the rest (its source stays
 * in L1 while the writes stream). */
#define FILL_BLOCK 4096
void ut__rast_fill(void *dst, const void *item, size_t size, size_t n)
{
    char *d = dst;
    size_t done = 1, block, total;
    if (n == 0)
        return;
    memcpy(d, item, size);
    block = FILL_BLOCK / size > 1 ? FILL_BLOCK / size : 1;      /* items */
    while (done < n && done < block) {
        size_t k = done < n - done ? done : n - done;
        memcpy(d + size * done, d, size * k);
        done += k;
    }
    block = done * size;                                         /* bytes */
    for (total = n * size, done *= size; done < total; done += block)
        memcpy(d + done, d, block < total - done ? block : total - done);
}

/* Resolve of output rows [prow0, prow1) (those in the scissor, into its pixels) whose
 * samples start at col: each pixel's S x S
 * samples weighted by the filter's w_x w_y (src/core/tent.h; exact small integers, so box is
 * the plain sum) in row order, divided once by the weights' total, into floats or straight
 * into 8-bit RGBA (round(clamp(c) * 255), ut__unorm8) while the rows are still in cache. */
void ut__rast_resolve_rows(const ut__rast_job *j, const float *col, int prow0, int prow1)
{
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S, x, y, k, sy, sx, cx0, cy0, cx1, cy1, cw;
    int ya = prow0, yb = prow1;
    float wt[16 * 16], tot;
    ut__raster_clip(d, &cx0, &cy0, &cx1, &cy1);       /* out holds the scissor's pixels */
    cw = cx1 - cx0;
    ya = ya > cy0 ? ya : cy0;
    yb = yb < cy1 ? yb : cy1;
    for (sy = 0; sy < S; sy++)
        for (sx = 0; sx < S; sx++)
            wt[sy * S + sx] = (float)(ut__tent_w((int)d->filter, S, sy) *
                                      ut__tent_w((int)d->filter, S, sx));
    tot = (float)(ut__tent_sum((int)d->filter, S) * ut__tent_sum((int)d->filter, S));
    for (y = ya; y < yb; y++) {
        float *fo = j->out ? j->out + 4 * (size_t)(y - cy0) * (size_t)cw : NULL;
        uint8_t *bo = j->out_u8 ? j->out_u8 + 4 * (size_t)(y - cy0) * (size_t)cw : NULL;
        const float *src = &col[4 * ((size_t)((y - prow0) * S) * (size_t)W + (size_t)cx0)];
        if (S == 1) {
            if (fo)
                memcpy(fo, src, 4 * sizeof(float) * (size_t)cw);
            if (bo)
                ut__unorm8_row(src, bo, 4 * (size_t)cw);
            continue;
        }
        for (x = cx0; x < cx1; x++) {
            float acc[4] = { 0, 0, 0, 0 };
            for (sy = 0; sy < S; sy++)
                for (sx = 0; sx < S; sx++) {
                    const float *p = &col[4 * ((size_t)((y - prow0) * S + sy) * W + x * S + sx)];
                    for (k = 0; k < 4; k++)
                        acc[k] += wt[sy * S + sx] * p[k];
                }
            for (k = 0; k < 4; k++) {
                float v = acc[k] / tot;
                if (fo)
                    fo[4 * (x - cx0) + k] = v;
                if (bo)
                    bo[4 * (x - cx0) + k] = ut__to_u8(v);
            }
        }
    }
}

void ut__raster_test_u8(const float *src, uint8_t *dst, size_t n)
{
    ut__unorm8_row(src, dst, n);
}
