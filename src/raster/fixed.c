/* src/raster/fixed.c: ut__raster_draw_fixed, the fixed-point path's drawing (raster.h):
 * the setups (fixed_setup.c) binned into bands of integer RGBA8 samples and integer depths
 * (the band driver of bands.c), each row's exact span and its starting plane values
 * (src/raster/edges.h) then stepped along the row, the fixed Phong lighting per sample, and
 * an integer resolve weighted by the filter (src/core/tent.h). */
#include "fixed_impl.h"
#include "../core/tent.h"

static void setup_chunk(void *user, size_t chunk, int worker)
{
    ut__fx_job *j = user;
    size_t i, end = (chunk + 1) * UT__FX_SETUP_CHUNK;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    for (i = chunk * UT__FX_SETUP_CHUNK; i < end; i++)
        ut__fx_tri_setup(j, &j->tris[i], &j->setups[i]);
}

/* The scissor's part of a row whose values w, cc, nn, z are those at column *xa: stepped
 * to its first column in one go (integer steps, so n of them at once are exactly n one at
 * a time), and *xb cut to its last. */
static void clip_row(const ut__fx_job *j, const ut__fx_setup *s, bool gouraud, bool phong,
                     const int64_t dw[3], int64_t w[3], int64_t cc[3], int64_t nn[3],
                     int64_t *z, int *xa, int *xb)
{
    int64_t n = *xa < j->sx0 ? j->sx0 - *xa : 0;
    int k;
    for (k = 0; k < 3; k++) {
        w[k] += n * dw[k];
        cc[k] += gouraud ? n * s->cdx[k] : 0;
        nn[k] += phong ? n * s->ndx[k] : 0;
    }
    *z += n * s->zdx;
    *xa += (int)n;
    *xb = *xb < j->sx1 ? *xb : j->sx1;
}

static void draw_tri(ut__fx_job *j, size_t ti, int W, int row0, int row1, uint8_t *col,
                     uint32_t *dep, ut__raster_counts *c, int band)
{
    const ut__raster_desc *d = j->d;
    const ut__fx_setup *s = &j->setups[ti];
    int S = j->S, y, ya, yb, k;
    int64_t half = (int64_t)1 << (S - 1);
    uint32_t zfar = (uint32_t)(((uint64_t)1 << j->zbits) - 1);
    bool gouraud = ut__fx_smooth(d), phong = d->lightfx && d->fixed_light == UT__FL_PHONG;
    ya = s->y0 > row0 ? s->y0 : row0;
    yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    if (j->clip) {
        ya = ya > j->sy0 ? ya : j->sy0;
        yb = yb < j->sy1 ? yb : j->sy1;
    }
    for (y = ya; y <= yb; y++) {
        int64_t yc = ((int64_t)y << S) + half, xc, w[3], dw[3], z, cc[3] = { 0, 0, 0 };
        int64_t nn[3] = { 0, 0, 0 };
        int xa, xb, x, covered = 0, first = -1, last = -1;
        ut__fx_row_span(s->A, s->B, s->C, s->x0, s->x1, S, yc, &xa, &xb);
        c->ops[UT_OPS_MUL] += 3;
        c->ops[UT_OPS_ADD] += 3;
        if (xa > xb)
            continue;
        xc = ((int64_t)xa << S) + half;
        for (k = 0; k < 3; k++) {
            w[k] = s->A[k] * xc + s->B[k] * yc + s->C[k];
            dw[k] = s->A[k] * ((int64_t)1 << S);
        }
        z = ut__fx_plane_at(w, s->bias, s->Z, UT_FX_ZF, s->area2);
        c->ops[UT_OPS_MUL] += 6 + 3;
        c->ops[UT_OPS_ADD] += 6 + 2;
        if (gouraud) {
            for (k = 0; k < 3; k++) {
                int64_t v[3];
                v[0] = s->col[0][k];
                v[1] = s->col[1][k];
                v[2] = s->col[2][k];
                cc[k] = ut__fx_plane_at(w, s->bias, v, 0, s->area2);
            }
            c->ops[UT_OPS_MUL] += 9;
            c->ops[UT_OPS_ADD] += 6;
        }
        if (phong) {
            for (k = 0; k < 3; k++) {
                int64_t v[3];
                v[0] = s->nq[0][k];
                v[1] = s->nq[1][k];
                v[2] = s->nq[2][k];
                nn[k] = ut__fx_plane_at(w, s->bias, v, UT_FX_NF, s->area2);
            }
            c->ops[UT_OPS_MUL] += 9;
            c->ops[UT_OPS_ADD] += 6;
        }
        if (j->clip)
            clip_row(j, s, gouraud, phong, dw, w, cc, nn, &z, &xa, &xb);
        for (x = xa; x <= xb; x++) {
            size_t o = (size_t)(y - row0) * (size_t)W + (size_t)x;
            if ((w[0] | w[1] | w[2]) >= 0) {        /* all three >= 0: inside */
                int64_t zr = z < 0 ? 0 : (z + ((int64_t)1 << (UT_FX_ZF - 1))) >> UT_FX_ZF;
                uint32_t zi = zr >= (int64_t)zfar ? zfar - 1 : (uint32_t)zr;
                covered++;
                if (first < 0)
                    first = x;
                last = x;
                if (!d->depth_test || (c->depth_tests++, zi < dep[o])) {
                    uint8_t *p = &col[4 * o];
                    if (d->depth_test) {
                        c->depth_passes++;
                        dep[o] = zi;
                    }
                    if (!d->tris_depth_only) {
                        if (gouraud) {
                            for (k = 0; k < 3; k++)
                                p[k] = ut__fx_u8(cc[k]);
                            p[3] = s->rgba[3];
                        } else if (phong) {
                            int32_t n[3];
                            int64_t o3[3];
                            for (k = 0; k < 3; k++)
                                n[k] = (int32_t)ut__floor_div(
                                    nn[k] + ((int64_t)1 << (UT_FX_NF - 1)), (int64_t)1 << UT_FX_NF);
                            ut__lfx_normalize(d->lightfx->hdr, n, c->ops);
                            ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow,
                                         s->prim, n, s->Cq, o3, c->ops);
                            for (k = 0; k < 3; k++)
                                p[k] = ut__fx_u8(o3[k]);
                            p[3] = s->rgba[3];
                        } else {
                            memcpy(p, s->rgba, 4);
                        }
                        c->pixels_shaded++;
                    }
                }
            }
            w[0] += dw[0];
            w[1] += dw[1];
            w[2] += dw[2];
            z += s->zdx;
            c->ops[UT_OPS_ADD] += 4;
            if (gouraud) {
                cc[0] += s->cdx[0];
                cc[1] += s->cdx[1];
                cc[2] += s->cdx[2];
                c->ops[UT_OPS_ADD] += 3;
            }
            if (phong) {
                nn[0] += s->ndx[0];
                nn[1] += s->ndx[1];
                nn[2] += s->ndx[2];
                c->ops[UT_OPS_ADD] += 3;
            }
        }
        if (d->span && covered)
            ut__span_report(d, y, first, last, covered, ti, !gouraud && !phong, band);
    }
}

static void draw_band(void *user, size_t band, int worker)
{
    ut__fx_job *j = user;
    const ut__raster_desc *d = j->d;
    ut__raster_counts *c = &j->bands.counts[band];
    int S = d->ss, W = d->w * S, x, y, k, sx, sy, prow0, prow1, row0, row1;
    int cx0, cy0, cx1, cy1, tw = ut__tent_sum((int)d->filter, S);
    uint8_t *col = ut__band_color(&j->bands, worker);
    uint32_t *dep = ut__band_depth(&j->bands, worker);
    uint8_t bg[4];
    uint32_t zfar = (uint32_t)(((uint64_t)1 << j->zbits) - 1);
    size_t n, i;
    ut__band_rows(d, band, &prow0, &prow1, &row0, &row1);
    n = (size_t)(row1 - row0) * (size_t)W;
    for (k = 0; k < 4; k++)
        bg[k] = ut__fx_unorm8(d->background[k]);
    for (i = 0; i < n; i++) {
        memcpy(&col[4 * i], bg, 4);
        dep[i] = zfar;
    }
    for (i = j->bin_start[band]; i < j->bin_start[band + 1]; i++)
        draw_tri(j, j->bin_tris[i], W, row0, row1, col, dep, c, (int)band);
    /* integer resolve of the scissor's pixels (into out of its size): (sum w c + n/2) / n
     * per channel, w the filter's w_x w_y and n their total (src/core/tent.h; box: w = 1,
     * n = S^2) */
    ut__raster_clip(d, &cx0, &cy0, &cx1, &cy1);
    for (y = prow0 > cy0 ? prow0 : cy0; y < prow1 && y < cy1; y++)
        for (x = cx0; x < cx1; x++)
            for (k = 0; k < 4; k++) {
                unsigned sum = 0, cnt = (unsigned)(tw * tw), v;
                size_t o = 4 * ((size_t)(y - cy0) * (size_t)(cx1 - cx0) + (size_t)(x - cx0)) +
                           (size_t)k;
                for (sy = 0; sy < S; sy++)
                    for (sx = 0; sx < S; sx++)
                        sum += (unsigned)(ut__tent_w((int)d->filter, S, sy) *
                                          ut__tent_w((int)d->filter, S, sx)) *
                               col[4 * ((size_t)((y - prow0) * S + sy) * W + x * S + sx) + k];
                v = (sum + cnt / 2) / cnt;
                if (j->out_u8)
                    j->out_u8[o] = (uint8_t)v;
                if (j->out)
                    j->out[o] = (float)v / 255.0f;   /* output conversion only */
            }
}

static bool tri_rows(const void *user, size_t i, int *r0, int *r1)
{
    const ut__fx_setup *s = &((const ut__fx_job *)user)->setups[i];
    *r0 = s->y0;
    *r1 = s->y1;
    return s->valid;
}

static const ut__keep_tag keep_setups = { "the fixed path's triangle setups" };

ut_status ut__raster_draw_fixed(ut_context *ctx, const ut__raster_desc *d,
                                const ut__rtri *tris, size_t n_tris, const ut__rline *lines,
                                size_t n_lines, float *out, ut__raster_counts *counts)
{
    ut__fx_job j;
    ut__fx_setup *owned = NULL;
    int n_bands, threads = d->threads > 0 ? d->threads : ctx->threads;
    ut_status st;
    size_t i;
    bool extra;
    (void)lines;
    memset(counts, 0, sizeof *counts);
    memset(&j, 0, sizeof j);
    if ((st = ut__fx_check_desc(ctx, d, n_tris, &j)) != UT_OK)
        return st;
    if ((!out && !d->out_u8) || !ut__raster_clip_ok(d))
        return ut__fail(ctx, UT_ERR_ARG, "raster fixed: bad description");
    if (n_lines || d->shade || d->interleave != UT__IL_BANDS ||
        (d->color_attr && d->interp != UT__INTERP_AFFINE) || d->offset_factor != 0 ||
        d->offset_units != 0)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED,
                        "--path fixed draws unlit, flat and screen-affine gouraud triangles "
                        "only (no lines, shaders, interleaves or depth offsets): use --path float");
    j.d = d;
    j.tris = tris;
    j.n_tris = n_tris;
    j.out = out;
    j.out_u8 = d->out_u8;
    {
        int sx[2], sy[2];
        j.clip = ut__raster_clip_samples(d, sx, sy);
        j.sx0 = sx[0];
        j.sx1 = sx[1];
        j.sy0 = sy[0];
        j.sy1 = sy[1];
    }
    n_bands = (d->h + UT_BAND_ROWS - 1) / UT_BAND_ROWS;
    /* kept across renders (each setup is written whole before it is read): no fresh pages
     * to fault in every frame; an array of its own when no kept block can be had */
    j.setups = (n_tris ? n_tris : 1) <= SIZE_MAX / sizeof *j.setups
                   ? ut__keep_arena(ctx, &keep_setups, (n_tris ? n_tris : 1) * sizeof *j.setups)
                   : NULL;
    if (!j.setups)
        j.setups = owned = ut__alloc_array(ctx, n_tris ? n_tris : 1, sizeof *j.setups);
    if (!j.setups) {
        st = ut__nomem(ctx, "triangle setup");
        goto done;
    }
    if ((st = ut__parallel_for(ctx, threads,
                               (n_tris + UT__FX_SETUP_CHUNK - 1) / UT__FX_SETUP_CHUNK,
                               setup_chunk, &j)) != UT_OK ||
        (st = ut__bin(ctx, n_tris, tri_rows, &j, UT_BAND_ROWS * d->ss, n_bands, &j.bin_tris,
                      &j.bin_start)) != UT_OK)
        goto done;
    extra = ut__fx_smooth(d) || (d->lightfx && d->fixed_light == UT__FL_PHONG);
    for (i = 0; i < n_tris; i++) {
        counts->tris_degenerate += !j.setups[i].valid;
        counts->ops[UT_OPS_MUL] += UT__FX_SETUP_MUL + (extra ? UT__FX_SETUP_MUL_GOURAUD : 0) +
                                   j.setups[i].op_mul;
        counts->ops[UT_OPS_ADD] += UT__FX_SETUP_ADD + (extra ? UT__FX_SETUP_ADD_GOURAUD : 0) +
                                   j.setups[i].op_add;
        counts->ops[UT_OPS_LOOK] += j.setups[i].op_look;
    }
    if ((st = ut__bands_init(ctx, d, threads, 4, sizeof(uint32_t), &j.bands)) != UT_OK)
        goto done;
    st = ut__bands_run(ctx, d, &j.bands, draw_band, &j);
    ut__bands_finish(ctx, &j.bands, counts);
    counts->scratch_bytes += n_tris * sizeof *j.setups + j.bin_start[n_bands] * 4;
    if (st == UT_OK && ut__filter_blurs(d->filter) && out)
        st = ut__resolve_blur(ctx, (j.sx1 + 1 - j.sx0) / d->ss, (j.sy1 + 1 - j.sy0) / d->ss,
                              d->filter, out);
done:
    ut__free(ctx, owned);
    ut__free(ctx, j.bin_tris);
    ut__free(ctx, j.bin_start);
    return st;
}

void ut__raster_cover_fixed(const ut__rtri *tri, int w, int h, int subpixel_bits,
                            uint32_t *cover)
{
    ut__raster_desc d;
    ut__fx_job j;
    ut__fx_setup s;
    int x, y, k;
    memset(&d, 0, sizeof d);
    memset(&j, 0, sizeof j);
    d.w = w;
    d.h = h;
    d.ss = 1;
    j.d = &d;
    j.S = subpixel_bits;
    j.zbits = 24;
    ut__fx_tri_setup(&j, tri, &s);
    if (!s.valid)
        return;
    for (y = s.y0; y <= s.y1; y++) {
        int64_t yc = ((int64_t)y << j.S) + (1 << (j.S - 1)), w_[3];
        int64_t xc = ((int64_t)s.x0 << j.S) + (1 << (j.S - 1));
        for (k = 0; k < 3; k++)
            w_[k] = s.A[k] * xc + s.B[k] * yc + s.C[k];
        for (x = s.x0; x <= s.x1; x++) {
            if ((w_[0] | w_[1] | w_[2]) >= 0)
                cover[(size_t)y * (size_t)w + (size_t)x]++;
            for (k = 0; k < 3; k++)
                w_[k] += s.A[k] * ((int64_t)1 << j.S);
        }
    }
}
