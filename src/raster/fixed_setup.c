/* src/raster/fixed_setup.c: the fixed-point path's triangle setup (--path fixed; docs/
 * rendering.md, "Fixed-point path"): vertices snapped to a grid of 2^-S sample (S =
 * subpixel bits, 4..8), integer edge functions with the top-left rule, integer Z of zbits
 * bits, Gouraud colours and Phong normals as fixed-point plane equations with exact 128-bit
 * steps, the one-time lighting per face or vertex (src/shade/fixed.h); and the same setups
 * packed into the kernels' records.  Everything after the snap is integer arithmetic, so
 * the image is bit-identical across compilers, optimisation levels, thread counts and
 * machines (test/unit/test_raster_fixed.c, test/hard/test_fixed_hard.c). */
#include "fixed_impl.h"

/* x * ss * 2^S rounded to the grid: both products are exact in double (a float times a small
 * integer, then a power of two), written as separate statements so nothing contracts. */
static bool snap(float v, int ss, int S, int64_t *q)
{
    double t = (double)v;
    t = t * (double)ss;
    t = t * (double)(1 << S);
    t = t + 0.5;
    t = floor(t);
    if (!(t > -(double)UT__FX_Q_LIMIT && t < (double)UT__FX_Q_LIMIT))    /* also NaN */
        return false;
    *q = (int64_t)t;
    return true;
}

static int64_t quant_unit(float c, double scale, int64_t hi)
{
    double t;
    if (!(c > 0))
        return 0;
    t = (double)c;
    t = t * scale;
    t = floor(t + 0.5);
    return t >= (double)hi ? hi : (int64_t)t;
}

uint8_t ut__fx_unorm8(float c)
{
    return (uint8_t)quant_unit(c, 255.0, 255);
}

/* Edge a->b (STYLE.md): w(p) = A px + B py + C, w > 0 inside for the orientation with
 * (v1 - v0) x (v2 - v0) > 0 in y-down Q.S coordinates.  |X|, |Y| < 2^26 gives |A|, |B| < 2^27,
 * |C| < 2^54 and |w| < 2^56 at any sample of the frame: exact in int64.  Top-left: w == 0 is
 * inside only on a top (dy == 0, dx > 0) or left (dy < 0) edge; the others get C - 1. */
static void edge_setup(ut__fx_setup *s, int k, int64_t ax, int64_t ay, int64_t bx, int64_t by)
{
    int64_t dx = bx - ax, dy = by - ay;
    bool top_left = dy < 0 || (dy == 0 && dx > 0);
    s->A[k] = -dy;
    s->B[k] = dx;
    s->bias[k] = top_left ? 0 : 1;
    s->C[k] = dy * ax - dx * ay - s->bias[k];
}

static int32_t q14_normal(float v)
{
    double t = (double)v;
    t = t * 16384.0;
    t = floor(t + 0.5);
    return !(t > -32768) ? -32768 : t > 32768 ? 32768 : (int32_t)t;
}

/* Fixed-point lighting at setup: flat (once per face) or Gouraud (once per vertex). */
static void light_setup(const ut__raster_desc *d, const ut__rtri *t, ut__fx_setup *s)
{
    uint64_t ops[UT_OPS_N] = { 0, 0, 0 };
    int64_t out[3];
    int k, ch;
    for (ch = 0; ch < 3; ch++)
        s->Cq[ch] = (int32_t)quant_unit(t->rgba[ch], 16384.0, 4 * 16384);
    if (d->fixed_light == UT__FL_FLAT) {
        ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow, t->prim, s->nq[0], s->Cq,
                     out, ops);
        for (ch = 0; ch < 3; ch++) {
            int64_t v = (out[ch] + ((int64_t)1 << (UT_FX_CF - 1))) >> UT_FX_CF;
            s->rgba[ch] = (uint8_t)(v > 255 ? 255 : v);
        }
    } else if (d->fixed_light == UT__FL_GOURAUD) {
        for (k = 0; k < 3; k++) {
            ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow, t->prim, s->nq[k],
                         s->Cq, out, ops);
            for (ch = 0; ch < 3; ch++)
                s->col[k][ch] = out[ch] > UT__FX_C_MAX ? UT__FX_C_MAX : out[ch];
        }
    }
    s->op_mul = (uint32_t)ops[UT_OPS_MUL];
    s->op_add = (uint32_t)ops[UT_OPS_ADD];
    s->op_look = (uint32_t)ops[UT_OPS_LOOK];
}

void ut__fx_tri_setup(const ut__fx_job *j, const ut__rtri *t, ut__fx_setup *s)
{
    const ut__raster_desc *d = j->d;
    int S = j->S, W = d->w * d->ss, H = d->h * d->ss, k, c, ord[3] = { 0, 1, 2 };
    int64_t X[3], Y[3], Xo[3], Yo[3], minx, maxx, miny, maxy, half = (int64_t)1 << (S - 1);
    int64_t zmax = (int64_t)(((uint64_t)1 << j->zbits) - 1);
    ut__i128 acc;
    memset(s, 0, sizeof *s);
    for (k = 0; k < 3; k++)
        if (!snap(t->v[k].x, d->ss, S, &X[k]) || !snap(t->v[k].y, d->ss, S, &Y[k]) ||
            !isfinite(t->v[k].z))
            return;
    s->area2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
    if (s->area2 == 0)
        return;
    if (s->area2 < 0) {
        ord[1] = 2;
        ord[2] = 1;
        s->area2 = -s->area2;
    }
    for (k = 0; k < 3; k++) {
        const ut__rvert *v = &t->v[ord[k]];
        Xo[k] = X[ord[k]];
        Yo[k] = Y[ord[k]];
        /* Z = round(z (2^zbits - 1)), exact in double for zbits <= 32, at most 2^zbits - 2
         * (the clear's value stays farther than anything inside the frustum); z from 1/w
         * under perspective, where the float z near 1 keeps only 24 bits */
        if (d->z_hither > 0) {
            double z = d->z_scale * (1.0 - d->z_hither * (double)v->inv_w);
            z = floor(z * (double)zmax + 0.5);
            s->Z[k] = !(z > 0) ? 0 : z >= (double)(zmax - 1) ? zmax - 1 : (int64_t)z;
        } else {
            s->Z[k] = quant_unit(v->z, (double)zmax, zmax - 1);
        }
        for (c = 0; c < 3; c++) {
            s->col[k][c] =
                d->color_attr ? quant_unit(v->a[c], 255.0 * (1 << UT_FX_CF), UT__FX_C_MAX) : 0;
            s->nq[k][c] = d->lightfx ? q14_normal(v->a[c]) : 0;
        }
    }
    s->prim = t->prim;
    for (c = 0; c < 4; c++)
        s->rgba[c] = ut__fx_unorm8(t->rgba[c]);
    if (d->lightfx)
        light_setup(d, t, s);
    edge_setup(s, 0, Xo[1], Yo[1], Xo[2], Yo[2]);
    edge_setup(s, 1, Xo[2], Yo[2], Xo[0], Yo[0]);
    edge_setup(s, 2, Xo[0], Yo[0], Xo[1], Yo[1]);
    /* dz per sample = sum A_k Z_k 2^S / area2, |num| < 3 2^59 2^(S+UT_FX_ZF) < 2^93 */
    acc = ut__add128(ut__add128(ut__mul128(s->A[0], s->Z[0]), ut__mul128(s->A[1], s->Z[1])),
                 ut__mul128(s->A[2], s->Z[2]));
    s->zdx = ut__div128_round(ut__shl128(acc, S + UT_FX_ZF), s->area2, UT_FX_STEP_MAX);
    for (c = 0; c < 3 && ut__fx_smooth(d); c++) {
        acc = ut__add128(
            ut__add128(ut__mul128(s->A[0], s->col[0][c]), ut__mul128(s->A[1], s->col[1][c])),
            ut__mul128(s->A[2], s->col[2][c]));
        s->cdx[c] = ut__div128_round(ut__shl128(acc, S), s->area2, UT_FX_STEP_MAX);
    }
    for (c = 0; c < 3 && d->lightfx && d->fixed_light == UT__FL_PHONG; c++) {
        acc = ut__add128(
            ut__add128(ut__mul128(s->A[0], s->nq[0][c]), ut__mul128(s->A[1], s->nq[1][c])),
            ut__mul128(s->A[2], s->nq[2][c]));
        s->ndx[c] = ut__div128_round(ut__shl128(acc, S + UT_FX_NF), s->area2, UT_FX_STEP_MAX);
    }
    minx = maxx = X[0];
    miny = maxy = Y[0];
    for (k = 1; k < 3; k++) {
        if (X[k] < minx) minx = X[k];
        if (X[k] > maxx) maxx = X[k];
        if (Y[k] < miny) miny = Y[k];
        if (Y[k] > maxy) maxy = Y[k];
    }
    /* samples whose centre (x << S) + half lies in [min, max] */
    minx = -ut__floor_div(-(minx - half), (int64_t)1 << S);
    miny = -ut__floor_div(-(miny - half), (int64_t)1 << S);
    maxx = ut__floor_div(maxx - half, (int64_t)1 << S);
    maxy = ut__floor_div(maxy - half, (int64_t)1 << S);
    if (minx < 0) minx = 0;
    if (miny < 0) miny = 0;
    if (maxx > W - 1) maxx = W - 1;
    if (maxy > H - 1) maxy = H - 1;
    if (minx > maxx || miny > maxy)
        return;
    s->x0 = (int)minx;
    s->y0 = (int)miny;
    s->x1 = (int)maxx;
    s->y1 = (int)maxy;
    s->valid = 1;
}

/* The description checks both entry points make; sets j->S and j->zbits. */
ut_status ut__fx_check_desc(ut_context *ctx, const ut__raster_desc *d, size_t n_tris,
                            ut__fx_job *j)
{
    j->S = d->subpixel_bits ? d->subpixel_bits : 8;
    j->zbits = d->zbits ? d->zbits : 24;
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || n_tris >= UINT32_MAX ||
        j->S < 4 || j->S > 8 || (j->zbits != 16 && j->zbits != 24 && j->zbits != 32))
        return ut__fail(ctx, UT_ERR_ARG, "raster fixed: bad description");
    if (d->fixed_light != UT__FL_NONE && !d->lightfx)
        return ut__fail(ctx, UT_ERR_ARG, "raster fixed: lighting without its tables");
    return UT_OK;
}

/* ---- the OpenCL engine's records (raster.h, "the OpenCL engine's view") ---- */

/* Setup and packing in one pass, no setup array. */
static void pack_chunk(void *user, size_t chunk, int worker)
{
    const ut__fx_job *j = user;
    int64_t *rec = j->rec;
    size_t i, end = (chunk + 1) * UT__FX_SETUP_CHUNK, *ops = j->chunk_ops + 3 * chunk;
    int k, c;
    ut__fx_setup st;
    const ut__fx_setup *s = &st;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    ops[0] = ops[1] = ops[2] = 0;
    for (i = chunk * UT__FX_SETUP_CHUNK; i < end; i++) {
        int64_t *r = rec + i * UT_FXR_N;
        ut__fx_tri_setup(j, &j->tris[i], &st);
        ops[0] += st.op_mul;
        ops[1] += st.op_add;
        ops[2] += st.op_look;
        if (!s->valid) {
            r[UT_FXR_BOX + 0] = -1;     /* draws nothing (tri_rows_rec) */
            continue;
        }
        for (k = 0; k < 3; k++) {
            r[UT_FXR_A + k] = s->A[k];
            r[UT_FXR_B + k] = s->B[k];
            r[UT_FXR_C + k] = s->C[k];
            r[UT_FXR_BIAS + k] = s->bias[k];
            r[UT_FXR_Z + k] = s->Z[k];
            r[UT_FXR_CDX + k] = s->cdx[k];
            r[UT_FXR_NDX + k] = s->ndx[k];
            r[UT_FXR_CQ + k] = s->Cq[k];
            for (c = 0; c < 3; c++) {
                r[UT_FXR_COL + 3 * k + c] = s->col[k][c];
                r[UT_FXR_NQ + 3 * k + c] = s->nq[k][c];
            }
        }
        r[UT_FXR_AREA2] = s->area2;
        r[UT_FXR_ZDX] = s->zdx;
        r[UT_FXR_PRIM] = s->prim;
        r[UT_FXR_RGBA] = (int64_t)((uint32_t)s->rgba[0] | (uint32_t)s->rgba[1] << 8 |
                                    (uint32_t)s->rgba[2] << 16 | (uint32_t)s->rgba[3] << 24);
        r[UT_FXR_BOX + 0] = s->x0;
        r[UT_FXR_BOX + 1] = s->y0;
        r[UT_FXR_BOX + 2] = s->x1;
        r[UT_FXR_BOX + 3] = s->y1;
    }
}

static bool tri_rows_rec(const void *user, size_t i, int *r0, int *r1)
{
    const int64_t *r = ((const ut__fx_job *)user)->rec + i * UT_FXR_N;
    if (r[UT_FXR_BOX + 0] < 0)
        return false;
    *r0 = (int)r[UT_FXR_BOX + 1];
    *r1 = (int)r[UT_FXR_BOX + 3];
    return true;
}

/* p->rec: the caller's memory when big enough, else allocated (not zeroed: every record is
 * written, an invalid one marked by its box) */
static int64_t *prep_rec(ut_context *ctx, ut__raster_prep *p, size_t n)
{
    if (p->rec && p->rec_cap >= (n ? n : 1) * UT_FXR_N * sizeof(int64_t)) {
        p->rec_owned = false;
        return p->rec;
    }
    p->rec_owned = true;
    return ut__alloc_array(ctx, n ? n : 1, UT_FXR_N * sizeof(int64_t));
}

ut_status ut__raster_prepare_fixed(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p)
{
    ut__fx_job j;
    int threads = d->threads > 0 ? d->threads : ctx->threads;
    size_t i, chunks = (n + UT__FX_SETUP_CHUNK - 1) / UT__FX_SETUP_CHUNK;
    bool extra = ut__fx_smooth(d) || (d->lightfx && d->fixed_light == UT__FL_PHONG);
    ut_status st;
    void *mine = p->rec;
    size_t cap = p->rec_cap;
    memset(p, 0, sizeof *p);
    memset(&j, 0, sizeof j);
    if ((st = ut__fx_check_desc(ctx, d, n, &j)) != UT_OK)
        return st;
    p->rec = mine;
    p->rec_cap = cap;
    j.d = d;
    j.tris = tris;
    j.n_tris = n;
    p->n_bands = (d->h + UT_BAND_ROWS - 1) / UT_BAND_ROWS;
    p->rec = prep_rec(ctx, p, n);
    j.chunk_ops = ut__calloc(ctx, chunks ? 3 * chunks : 3, sizeof *j.chunk_ops);
    if (!p->rec || !j.chunk_ops) {
        st = ut__nomem(ctx, "triangle setup");
        goto done;
    }
    j.rec = p->rec;
    if ((st = ut__parallel_for(ctx, threads, chunks, pack_chunk, &j)) != UT_OK ||
        (st = ut__bin(ctx, n, tri_rows_rec, &j, UT_BAND_ROWS * d->ss, p->n_bands, &p->bin_tris,
                      &p->bin_start)) != UT_OK)
        goto done;
    /* counted as the C path counts them: the setup of every triangle, drawn or not */
    p->ops[UT_OPS_MUL] = n * (UT__FX_SETUP_MUL + (extra ? UT__FX_SETUP_MUL_GOURAUD : 0));
    p->ops[UT_OPS_ADD] = n * (UT__FX_SETUP_ADD + (extra ? UT__FX_SETUP_ADD_GOURAUD : 0));
    for (i = 0; i < chunks; i++) {
        p->ops[UT_OPS_MUL] += j.chunk_ops[3 * i];
        p->ops[UT_OPS_ADD] += j.chunk_ops[3 * i + 1];
        p->ops[UT_OPS_LOOK] += j.chunk_ops[3 * i + 2];
    }
    for (i = 0; i < n; i++)
        p->n_degenerate += p->rec[i * UT_FXR_N + UT_FXR_BOX] < 0;
    p->bytes = n * UT_FXR_N * sizeof(int64_t) + p->bin_start[p->n_bands] * 4 +
               ((size_t)p->n_bands + 1) * sizeof(size_t);
done:
    ut__free(ctx, j.chunk_ops);
    if (st != UT_OK)
        ut__raster_prep_free(ctx, p);
    return st;
}

