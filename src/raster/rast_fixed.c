/* src/raster/rast_fixed.c: the fixed-point path (--path fixed): vertices snapped to a grid of
 * 2^-S sample (S = subpixel bits, 4..8), integer edge functions with the top-left rule stepped
 * along rows, integer Z of zbits bits, Gouraud colours as stepped fixed-point plane equations,
 * integer RGBA8 samples and an integer box resolve.  Everything after the snap is integer
 * arithmetic, so the image is bit-identical across compilers, optimisation levels, thread
 * counts and machines (test/unit/test_raster_fixed.c, test/hard/test_fixed_hard.c).
 * Bands, binning and per-worker scratch mirror rast.c; docs/rendering.md, "Fixed-point path". */
#include "raster.h"
#include <math.h>
#include <string.h>

#define BAND_ROWS 16
#define SETUP_CHUNK 4096
/* Snapped coordinates must satisfy |X|, |Y| < 2^26 (Q.S sample units): at S = 8 that is
 * 2^18 samples, room for an 8192 x 8192 target at up to 16 x 16 supersampling (2^17).
 * Triangles with a vertex beyond it are rejected (counted in tris_degenerate), never
 * wrapped; render.c clips to the view volume first, so only absurd input gets there. */
#define Q_LIMIT ((int64_t)1 << 26)
#define ZF 24                  /* fractional bits of the stepped Z */
#define CF 16                  /* fractional bits of colours, in units of 1/255 */
#define C_MAX ((int64_t)4 * 255 << CF)   /* colours saturate at 4.0 before interpolation */
#define STEP_MAX ((int64_t)1 << 62)
#define NF 16                  /* extra fractional bits of stepped Q1.14 normals (Phong) */

/* The exact per-row starts and steps: 128-bit products and round(n / d) (src/core/clc.h). */
static int64_t div128_round(ut__i128 n, int64_t d)
{
    return ut__div128_round(n, d, STEP_MAX);
}

typedef struct fsetup {
    int64_t A[3], B[3], C[3];  /* edge k opposite vertex k, C with the top-left bias */
    int     bias[3];           /* 1 on edges that are neither top nor left */
    int64_t area2;             /* doubled area in Q.S^2, > 0 */
    int64_t Z[3];              /* vertex depths, 0 .. 2^zbits - 1 */
    int64_t zdx;               /* Z step per sample in x, Q.ZF */
    int64_t col[3][3];         /* vertex colours (Gouraud), Q.CF units of 1/255 */
    int64_t cdx[3];
    int32_t nq[3][3];          /* Phong: vertex normals, Q1.14 */
    int64_t ndx[3];            /* Phong: normal step per sample, Q.(14 + NF) */
    int32_t Cq[3];             /* object colour, Q.14 (fixed lighting) */
    uint32_t prim;
    uint32_t op_mul, op_add, op_look;   /* lighting done at setup */
    uint8_t rgba[4];           /* flat colour; alpha for Gouraud */
    int     x0, y0, x1, y1;    /* sample bounding box, inclusive */
    int     valid;
} fsetup;

typedef struct fjob {
    const ut__raster_desc *d;
    const ut__rtri *tris;
    size_t          n_tris;
    int             S, zbits;
    fsetup         *setups;
    uint32_t       *bin_tris;
    size_t         *bin_start;
    uint8_t        *scratch_color;   /* per worker, RGBA8 samples */
    uint32_t       *scratch_depth;
    size_t          scratch_px;
    uint8_t        *out_u8;
    float          *out;
    ut__raster_counts *counts;       /* per band */
    int64_t        *rec;             /* OpenCL records (ut__raster_prepare_fixed) */
    size_t         *chunk_ops;       /* their setup operations: mul, add, look-up per chunk */
} fjob;

/* x * ss * 2^S rounded to the grid: both products are exact in double (a float times a small
 * integer, then a power of two), written as separate statements so nothing contracts. */
static bool snap(float v, int ss, int S, int64_t *q)
{
    double t = (double)v;
    t = t * (double)ss;
    t = t * (double)(1 << S);
    t = t + 0.5;
    t = floor(t);
    if (!(t > -(double)Q_LIMIT && t < (double)Q_LIMIT))    /* also NaN */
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

static uint8_t unorm8(float c)
{
    return (uint8_t)quant_unit(c, 255.0, 255);
}

/* Edge a->b (STYLE.md): w(p) = A px + B py + C, w > 0 inside for the orientation with
 * (v1 - v0) x (v2 - v0) > 0 in y-down Q.S coordinates.  |X|, |Y| < 2^26 gives |A|, |B| < 2^27,
 * |C| < 2^54 and |w| < 2^56 at any sample of the frame: exact in int64.  Top-left: w == 0 is
 * inside only on a top (dy == 0, dx > 0) or left (dy < 0) edge; the others get C - 1. */
static void edge_setup(fsetup *s, int k, int64_t ax, int64_t ay, int64_t bx, int64_t by)
{
    int64_t dx = bx - ax, dy = by - ay;
    bool top_left = dy < 0 || (dy == 0 && dx > 0);
    s->A[k] = -dy;
    s->B[k] = dx;
    s->bias[k] = top_left ? 0 : 1;
    s->C[k] = dy * ax - dx * ay - s->bias[k];
}

static bool smooth(const ut__raster_desc *d)
{
    return d->color_attr || (d->lightfx && d->fixed_light == UT__FL_GOURAUD);
}

static int32_t q14_normal(float v)
{
    double t = (double)v;
    t = t * 16384.0;
    t = floor(t + 0.5);
    return !(t > -32768) ? -32768 : t > 32768 ? 32768 : (int32_t)t;
}

/* Fixed-point lighting at setup: flat (once per face) or Gouraud (once per vertex). */
static void light_setup(const ut__raster_desc *d, const ut__rtri *t, fsetup *s)
{
    uint64_t ops[UT_OPS_N] = { 0, 0, 0 };
    int64_t out[3];
    int k, ch;
    for (ch = 0; ch < 3; ch++)
        s->Cq[ch] = (int32_t)quant_unit(t->rgba[ch], 16384.0, 4 * 16384);
    if (d->fixed_light == UT__FL_FLAT) {
        ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow, t->prim, s->nq[0], s->Cq, out,
                     ops);
        for (ch = 0; ch < 3; ch++) {
            int64_t v = (out[ch] + ((int64_t)1 << (CF - 1))) >> CF;
            s->rgba[ch] = (uint8_t)(v > 255 ? 255 : v);
        }
    } else if (d->fixed_light == UT__FL_GOURAUD) {
        for (k = 0; k < 3; k++) {
            ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow, t->prim, s->nq[k],
                         s->Cq, out, ops);
            for (ch = 0; ch < 3; ch++)
                s->col[k][ch] = out[ch] > C_MAX ? C_MAX : out[ch];
        }
    }
    s->op_mul = (uint32_t)ops[UT_OPS_MUL];
    s->op_add = (uint32_t)ops[UT_OPS_ADD];
    s->op_look = (uint32_t)ops[UT_OPS_LOOK];
}

static void tri_setup(const fjob *j, const ut__rtri *t, fsetup *s)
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
        /* Z = round(z (2^zbits - 1)), clamped: exact in double for zbits <= 32 */
        s->Z[k] = quant_unit(v->z, (double)zmax, zmax);
        for (c = 0; c < 3; c++) {
            s->col[k][c] = d->color_attr ? quant_unit(v->a[c], 255.0 * (1 << CF), C_MAX) : 0;
            s->nq[k][c] = d->lightfx ? q14_normal(v->a[c]) : 0;
        }
    }
    s->prim = t->prim;
    for (c = 0; c < 4; c++)
        s->rgba[c] = unorm8(t->rgba[c]);
    if (d->lightfx)
        light_setup(d, t, s);
    edge_setup(s, 0, Xo[1], Yo[1], Xo[2], Yo[2]);
    edge_setup(s, 1, Xo[2], Yo[2], Xo[0], Yo[0]);
    edge_setup(s, 2, Xo[0], Yo[0], Xo[1], Yo[1]);
    /* dz per sample = sum A_k Z_k 2^S / area2, |num| < 3 2^59 2^(S+ZF) < 2^93 */
    acc = ut__add128(ut__add128(ut__mul128(s->A[0], s->Z[0]), ut__mul128(s->A[1], s->Z[1])),
                 ut__mul128(s->A[2], s->Z[2]));
    s->zdx = div128_round(ut__shl128(acc, S + ZF), s->area2);
    for (c = 0; c < 3 && smooth(d); c++) {
        acc = ut__add128(ut__add128(ut__mul128(s->A[0], s->col[0][c]), ut__mul128(s->A[1], s->col[1][c])),
                     ut__mul128(s->A[2], s->col[2][c]));
        s->cdx[c] = div128_round(ut__shl128(acc, S), s->area2);
    }
    for (c = 0; c < 3 && d->lightfx && d->fixed_light == UT__FL_PHONG; c++) {
        acc = ut__add128(ut__add128(ut__mul128(s->A[0], s->nq[0][c]), ut__mul128(s->A[1], s->nq[1][c])),
                     ut__mul128(s->A[2], s->nq[2][c]));
        s->ndx[c] = div128_round(ut__shl128(acc, S + NF), s->area2);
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

/* Setup operation counts (counted as written above): area 2 mul 5 add, edges 3 x (2 mul,
 * 4 add), Z step 3 mul 2 add 1 div, colour steps 3 x (3 mul 2 add 1 div). */
#define SETUP_MUL 11
#define SETUP_ADD 19
#define SETUP_MUL_GOURAUD 9
#define SETUP_ADD_GOURAUD 6

static void setup_chunk(void *user, size_t chunk, int worker)
{
    fjob *j = user;
    size_t i, end = (chunk + 1) * SETUP_CHUNK;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    for (i = chunk * SETUP_CHUNK; i < end; i++)
        tri_setup(j, &j->tris[i], &j->setups[i]);
}

/* Exact covered span of sample row ys (Q.S centre yc): for each edge with A != 0 the
 * samples with A Xc + r >= 0, r = B yc + C, solved in integers (no widening needed). */
static void row_span(const fsetup *s, int S, int64_t yc, int *xa, int *xb)
{
    int64_t lo = s->x0, hi = s->x1, half = (int64_t)1 << (S - 1), one = (int64_t)1 << S;
    int k;
    for (k = 0; k < 3; k++) {
        int64_t A = s->A[k], r = s->B[k] * yc + s->C[k], x;
        if (A > 0) {                      /* Xc >= ceil(-r / A) */
            x = -ut__floor_div(r, A);
            x = -ut__floor_div(-(x - half), one);
            if (x > lo) lo = x;
        } else if (A < 0) {               /* Xc <= floor(r / -A) */
            x = ut__floor_div(r, -A);
            x = ut__floor_div(x - half, one);
            if (x < hi) hi = x;
        } else if (r < 0) {
            lo = hi + 1;
        }
    }
    *xa = lo > hi ? 1 : (int)lo;
    *xb = lo > hi ? 0 : (int)hi;
}

/* The value of (w0 v0 + w1 v1 + w2 v2) 2^shift / area2 at a sample from its unbiased edge
 * values, rounded: exact up to the final rounding (|num| < 3 2^56 2^32 2^24 < 2^115). */
static int64_t plane_at(const fsetup *s, const int64_t w[3], const int64_t v[3], int shift)
{
    ut__i128 acc = ut__add128(ut__add128(ut__mul128(w[0] + s->bias[0], v[0]), ut__mul128(w[1] + s->bias[1], v[1])),
                      ut__mul128(w[2] + s->bias[2], v[2]));
    if (shift)
        acc = ut__shl128(acc, shift);
    return div128_round(acc, s->area2);
}

static void draw_tri(fjob *j, size_t ti, int W, int row0, int row1, uint8_t *col,
                     uint32_t *dep, ut__raster_counts *c, int band)
{
    const ut__raster_desc *d = j->d;
    const fsetup *s = &j->setups[ti];
    int S = j->S, y, ya, yb, k;
    int64_t half = (int64_t)1 << (S - 1);
    uint32_t zfar = (uint32_t)(((uint64_t)1 << j->zbits) - 1);
    bool gouraud = smooth(d), phong = d->lightfx && d->fixed_light == UT__FL_PHONG;
    ya = s->y0 > row0 ? s->y0 : row0;
    yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    for (y = ya; y <= yb; y++) {
        int64_t yc = ((int64_t)y << S) + half, xc, w[3], dw[3], z, cc[3] = { 0, 0, 0 };
        int64_t nn[3] = { 0, 0, 0 };
        int xa, xb, x, covered = 0, first = -1, last = -1;
        row_span(s, S, yc, &xa, &xb);
        c->ops[UT_OPS_MUL] += 3;
        c->ops[UT_OPS_ADD] += 3;
        if (xa > xb)
            continue;
        xc = ((int64_t)xa << S) + half;
        for (k = 0; k < 3; k++) {
            w[k] = s->A[k] * xc + s->B[k] * yc + s->C[k];
            dw[k] = s->A[k] * ((int64_t)1 << S);
        }
        z = plane_at(s, w, s->Z, ZF);
        c->ops[UT_OPS_MUL] += 6 + 3;
        c->ops[UT_OPS_ADD] += 6 + 2;
        if (gouraud) {
            for (k = 0; k < 3; k++) {
                int64_t v[3];
                v[0] = s->col[0][k];
                v[1] = s->col[1][k];
                v[2] = s->col[2][k];
                cc[k] = plane_at(s, w, v, 0);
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
                nn[k] = plane_at(s, w, v, NF);
            }
            c->ops[UT_OPS_MUL] += 9;
            c->ops[UT_OPS_ADD] += 6;
        }
        for (x = xa; x <= xb; x++) {
            size_t o = (size_t)(y - row0) * (size_t)W + (size_t)x;
            if ((w[0] | w[1] | w[2]) >= 0) {        /* all three >= 0: inside */
                int64_t zr = z < 0 ? 0 : (z + ((int64_t)1 << (ZF - 1))) >> ZF;
                uint32_t zi = zr > (int64_t)zfar ? zfar : (uint32_t)zr;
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
                            for (k = 0; k < 3; k++) {
                                int64_t v = cc[k] < 0 ? 0
                                                      : (cc[k] + ((int64_t)1 << (CF - 1))) >> CF;
                                p[k] = (uint8_t)(v > 255 ? 255 : v);
                            }
                            p[3] = s->rgba[3];
                        } else if (phong) {
                            int32_t n[3];
                            int64_t o3[3];
                            for (k = 0; k < 3; k++)
                                n[k] = (int32_t)ut__floor_div(nn[k] + ((int64_t)1 << (NF - 1)),
                                                          (int64_t)1 << NF);
                            ut__lfx_normalize(d->lightfx->hdr, n, c->ops);
                            ut__lfx_eval(d->lightfx->hdr, d->lightfx->coef, d->lightfx->pow,
                                         s->prim, n, s->Cq, o3, c->ops);
                            for (k = 0; k < 3; k++) {
                                int64_t v = (o3[k] + ((int64_t)1 << (CF - 1))) >> CF;
                                p[k] = (uint8_t)(v > 255 ? 255 : v);
                            }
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
    fjob *j = user;
    const ut__raster_desc *d = j->d;
    ut__raster_counts *c = &j->counts[band];
    int S = d->ss, W = d->w * S, x, y, k, sx, sy;
    int prow0 = (int)band * BAND_ROWS, prow1 = prow0 + BAND_ROWS, row0, row1;
    uint8_t *col = j->scratch_color + (size_t)worker * j->scratch_px * 4;
    uint32_t *dep = j->scratch_depth + (size_t)worker * j->scratch_px;
    uint8_t bg[4];
    uint32_t zfar = (uint32_t)(((uint64_t)1 << j->zbits) - 1);
    size_t n, i;
    if (prow1 > d->h)
        prow1 = d->h;
    row0 = prow0 * S;
    row1 = prow1 * S;
    n = (size_t)(row1 - row0) * (size_t)W;
    for (k = 0; k < 4; k++)
        bg[k] = unorm8(d->background[k]);
    for (i = 0; i < n; i++) {
        memcpy(&col[4 * i], bg, 4);
        dep[i] = zfar;
    }
    for (i = j->bin_start[band]; i < j->bin_start[band + 1]; i++)
        draw_tri(j, j->bin_tris[i], W, row0, row1, col, dep, c, (int)band);
    /* integer box resolve: (sum + n/2) / n per channel */
    for (y = prow0; y < prow1; y++)
        for (x = 0; x < d->w; x++)
            for (k = 0; k < 4; k++) {
                unsigned sum = 0, cnt = (unsigned)(S * S), v;
                size_t o = 4 * ((size_t)y * (size_t)d->w + (size_t)x) + (size_t)k;
                for (sy = 0; sy < S; sy++)
                    for (sx = 0; sx < S; sx++)
                        sum += col[4 * ((size_t)((y - prow0) * S + sy) * W + x * S + sx) + k];
                v = (sum + cnt / 2) / cnt;
                if (j->out_u8)
                    j->out_u8[o] = (uint8_t)v;
                if (j->out)
                    j->out[o] = (float)v / 255.0f;   /* output conversion only */
            }
}

static bool tri_rows(const void *user, size_t i, int *r0, int *r1)
{
    const fsetup *s = &((const fjob *)user)->setups[i];
    *r0 = s->y0;
    *r1 = s->y1;
    return s->valid;
}

/* The description checks both entry points make; sets j->S and j->zbits. */
static ut_status check_desc(ut_context *ctx, const ut__raster_desc *d, size_t n_tris,
                            fjob *j)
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

ut_status ut__raster_draw_fixed(ut_context *ctx, const ut__raster_desc *d,
                                const ut__rtri *tris, size_t n_tris, const ut__rline *lines,
                                size_t n_lines, float *out, ut__raster_counts *counts)
{
    fjob j;
    int b, n_bands, threads = d->threads > 0 ? d->threads : ctx->threads;
    ut_status st;
    size_t i;
    (void)lines;
    memset(counts, 0, sizeof *counts);
    memset(&j, 0, sizeof j);
    if ((st = check_desc(ctx, d, n_tris, &j)) != UT_OK)
        return st;
    if (!out && !d->out_u8)
        return ut__fail(ctx, UT_ERR_ARG, "raster fixed: bad description");
    if (n_lines || d->shade || d->interleave != UT__IL_BANDS ||
        (d->color_attr && d->interp != UT__INTERP_AFFINE) || d->offset_factor != 0 ||
        d->offset_units != 0)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED,
                        "--path fixed draws unlit, flat and screen-affine gouraud triangles "
                        "only (no lines, shaders, interleaves or depth offsets yet; issue #4)");
    j.d = d;
    j.tris = tris;
    j.n_tris = n_tris;
    j.out = out;
    j.out_u8 = d->out_u8;
    n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    j.setups = ut__alloc_array(ctx, n_tris ? n_tris : 1, sizeof *j.setups);
    if (!j.setups) {
        st = ut__nomem(ctx, "triangle setup");
        goto done;
    }
    if ((st = ut__parallel_for(ctx, threads, (n_tris + SETUP_CHUNK - 1) / SETUP_CHUNK,
                               setup_chunk, &j)) != UT_OK ||
        (st = ut__bin(ctx, n_tris, tri_rows, &j, BAND_ROWS * d->ss, n_bands, &j.bin_tris,
                      &j.bin_start)) != UT_OK)
        goto done;
    for (i = 0; i < n_tris; i++) {
        counts->tris_degenerate += !j.setups[i].valid;
        bool extra = smooth(d) || (d->lightfx && d->fixed_light == UT__FL_PHONG);
        counts->ops[UT_OPS_MUL] += SETUP_MUL + (extra ? SETUP_MUL_GOURAUD : 0) + j.setups[i].op_mul;
        counts->ops[UT_OPS_ADD] += SETUP_ADD + (extra ? SETUP_ADD_GOURAUD : 0) + j.setups[i].op_add;
        counts->ops[UT_OPS_LOOK] += j.setups[i].op_look;
    }
    if (threads > n_bands)
        threads = n_bands;
    if (threads < 1)
        threads = 1;
    j.scratch_px = (size_t)d->w * d->ss * (size_t)BAND_ROWS * d->ss;
    j.scratch_color = ut__alloc_array(ctx, (size_t)threads * j.scratch_px, 4);
    j.scratch_depth = ut__alloc_array(ctx, (size_t)threads * j.scratch_px, sizeof(uint32_t));
    j.counts = ut__calloc(ctx, (size_t)n_bands, sizeof *j.counts);
    if (!j.scratch_color || !j.scratch_depth || !j.counts) {
        st = ut__nomem(ctx, "raster sample buffers");
        goto done;
    }
    st = ut__parallel_for_progress(ctx, threads, (size_t)n_bands, draw_band, &j, d->progress,
                                   d->progress_user);
    for (b = 0; b < n_bands; b++) {
        counts->pixels_shaded += j.counts[b].pixels_shaded;
        counts->depth_tests += j.counts[b].depth_tests;
        counts->depth_passes += j.counts[b].depth_passes;
        counts->ops[UT_OPS_MUL] += j.counts[b].ops[UT_OPS_MUL];
        counts->ops[UT_OPS_ADD] += j.counts[b].ops[UT_OPS_ADD];
        counts->ops[UT_OPS_LOOK] += j.counts[b].ops[UT_OPS_LOOK];
    }
    counts->scratch_bytes = (size_t)threads * j.scratch_px * 8 + n_tris * sizeof *j.setups +
                            j.bin_start[n_bands] * 4;
    if (st == UT_OK && d->filter != UT__FILTER_BOX && out)
        st = ut__resolve_tent(ctx, d->w, d->h, d->filter, out);
done:
    ut__free(ctx, j.setups);
    ut__free(ctx, j.bin_tris);
    ut__free(ctx, j.bin_start);
    ut__free(ctx, j.scratch_color);
    ut__free(ctx, j.scratch_depth);
    ut__free(ctx, j.counts);
    return st;
}

/* ---- the OpenCL engine's records (raster.h, "the OpenCL engine's view") ---- */

/* Setup and packing in one pass, no setup array. */
static void pack_chunk(void *user, size_t chunk, int worker)
{
    const fjob *j = user;
    int64_t *rec = j->rec;
    size_t i, end = (chunk + 1) * SETUP_CHUNK, *ops = j->chunk_ops + 3 * chunk;
    int k, c;
    fsetup st;
    const fsetup *s = &st;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    ops[0] = ops[1] = ops[2] = 0;
    for (i = chunk * SETUP_CHUNK; i < end; i++) {
        int64_t *r = rec + i * UT__FXR_N;
        tri_setup(j, &j->tris[i], &st);
        ops[0] += st.op_mul;
        ops[1] += st.op_add;
        ops[2] += st.op_look;
        if (!s->valid) {
            r[UT__FXR_BOX + 0] = -1;     /* draws nothing (tri_rows_rec) */
            continue;
        }
        for (k = 0; k < 3; k++) {
            r[UT__FXR_A + k] = s->A[k];
            r[UT__FXR_B + k] = s->B[k];
            r[UT__FXR_C + k] = s->C[k];
            r[UT__FXR_BIAS + k] = s->bias[k];
            r[UT__FXR_Z + k] = s->Z[k];
            r[UT__FXR_CDX + k] = s->cdx[k];
            r[UT__FXR_NDX + k] = s->ndx[k];
            r[UT__FXR_CQ + k] = s->Cq[k];
            for (c = 0; c < 3; c++) {
                r[UT__FXR_COL + 3 * k + c] = s->col[k][c];
                r[UT__FXR_NQ + 3 * k + c] = s->nq[k][c];
            }
        }
        r[UT__FXR_AREA2] = s->area2;
        r[UT__FXR_ZDX] = s->zdx;
        r[UT__FXR_PRIM] = s->prim;
        r[UT__FXR_RGBA] = (int64_t)((uint32_t)s->rgba[0] | (uint32_t)s->rgba[1] << 8 |
                                    (uint32_t)s->rgba[2] << 16 | (uint32_t)s->rgba[3] << 24);
        r[UT__FXR_BOX + 0] = s->x0;
        r[UT__FXR_BOX + 1] = s->y0;
        r[UT__FXR_BOX + 2] = s->x1;
        r[UT__FXR_BOX + 3] = s->y1;
    }
}

static bool tri_rows_rec(const void *user, size_t i, int *r0, int *r1)
{
    const int64_t *r = ((const fjob *)user)->rec + i * UT__FXR_N;
    if (r[UT__FXR_BOX + 0] < 0)
        return false;
    *r0 = (int)r[UT__FXR_BOX + 1];
    *r1 = (int)r[UT__FXR_BOX + 3];
    return true;
}

/* p->rec: the caller's memory when big enough, else allocated (not zeroed: every record is
 * written, an invalid one marked by its box) */
static int64_t *prep_rec(ut_context *ctx, ut__raster_prep *p, size_t n)
{
    if (p->rec && p->rec_cap >= (n ? n : 1) * UT__FXR_N * sizeof(int64_t)) {
        p->rec_owned = false;
        return p->rec;
    }
    p->rec_owned = true;
    return ut__alloc_array(ctx, n ? n : 1, UT__FXR_N * sizeof(int64_t));
}

ut_status ut__raster_prepare_fixed(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p)
{
    fjob j;
    int threads = d->threads > 0 ? d->threads : ctx->threads;
    size_t i, chunks = (n + SETUP_CHUNK - 1) / SETUP_CHUNK;
    bool extra = smooth(d) || (d->lightfx && d->fixed_light == UT__FL_PHONG);
    ut_status st;
    void *mine = p->rec;
    size_t cap = p->rec_cap;
    memset(p, 0, sizeof *p);
    memset(&j, 0, sizeof j);
    if ((st = check_desc(ctx, d, n, &j)) != UT_OK)
        return st;
    p->rec = mine;
    p->rec_cap = cap;
    j.d = d;
    j.tris = tris;
    j.n_tris = n;
    p->n_bands = (d->h + BAND_ROWS - 1) / BAND_ROWS;
    p->rec = prep_rec(ctx, p, n);
    j.chunk_ops = ut__calloc(ctx, chunks ? 3 * chunks : 3, sizeof *j.chunk_ops);
    if (!p->rec || !j.chunk_ops) {
        st = ut__nomem(ctx, "triangle setup");
        goto done;
    }
    j.rec = p->rec;
    if ((st = ut__parallel_for(ctx, threads, chunks, pack_chunk, &j)) != UT_OK ||
        (st = ut__bin(ctx, n, tri_rows_rec, &j, BAND_ROWS * d->ss, p->n_bands, &p->bin_tris,
                      &p->bin_start)) != UT_OK)
        goto done;
    /* counted as the C path counts them: the setup of every triangle, drawn or not */
    p->ops[UT_OPS_MUL] = n * (SETUP_MUL + (extra ? SETUP_MUL_GOURAUD : 0));
    p->ops[UT_OPS_ADD] = n * (SETUP_ADD + (extra ? SETUP_ADD_GOURAUD : 0));
    for (i = 0; i < chunks; i++) {
        p->ops[UT_OPS_MUL] += j.chunk_ops[3 * i];
        p->ops[UT_OPS_ADD] += j.chunk_ops[3 * i + 1];
        p->ops[UT_OPS_LOOK] += j.chunk_ops[3 * i + 2];
    }
    for (i = 0; i < n; i++)
        p->n_degenerate += p->rec[i * UT__FXR_N + UT__FXR_BOX] < 0;
    p->bytes = n * UT__FXR_N * sizeof(int64_t) + p->bin_start[p->n_bands] * 4 +
               ((size_t)p->n_bands + 1) * sizeof(size_t);
done:
    ut__free(ctx, j.chunk_ops);
    if (st != UT_OK)
        ut__raster_prep_free(ctx, p);
    return st;
}

void ut__raster_cover_fixed(const ut__rtri *tri, int w, int h, int subpixel_bits,
                            uint32_t *cover)
{
    ut__raster_desc d;
    fjob j;
    fsetup s;
    int x, y, k;
    memset(&d, 0, sizeof d);
    memset(&j, 0, sizeof j);
    d.w = w;
    d.h = h;
    d.ss = 1;
    j.d = &d;
    j.S = subpixel_bits;
    j.zbits = 24;
    tri_setup(&j, tri, &s);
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
