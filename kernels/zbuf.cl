/* kernels/zbuf.cl: the Z-buffer kernels of --engine cl (docs/opencl.md, "Z-buffer kernels").
 * OpenCL C 1.2.  The host (src/cl/cl_raster.c) hands over the C path's own triangle setups,
 * packed (src/raster/raster.h, "the OpenCL engine's view"), and its band bins.  On GPUs
 * (ut_zbuf_fixed, ut_zbuf_float) one work-group per band of 16 output rows; its L = 16 x ss
 * work-items split the band's sample rows (row r to item r mod L) and each walks the band's
 * triangles in drawing order, doing for its rows exactly what the C loop does (so the
 * per-sample depth test sees the same order); a barrier; then the items resolve the band's
 * output rows.  On CPU devices (ut_zbuf_fixed1, ut_zbuf_float1) one work-item per compute
 * unit draws whole bands, taken from a counter: the C loop itself, each triangle read once.
 *   ut_zbuf_fixed: the fixed-point path (src/raster/fixed.c) line for line: integer
 *     edges, the exact 128-bit row starts (64 x 64 products by mul_hi, 128 / 64 division
 *     by Knuth's algorithm D in 32-bit digits, Hacker's Delight's divlu), integer Z and
 *     colours, the fixed lighting tables: the image is bit-identical to the C fixed path.
 *   ut_zbuf_float: the float path (src/raster/rows.c): edge functions in double from the
 *     same canonical endpoints, attributes in float, the phong shader's lighting in double
 *     (src/shade/phong.h); needs cl_khr_fp64.
 * FP_CONTRACT is off so that no multiply-add is fused where the C code rounds twice. */
#pragma OPENCL FP_CONTRACT OFF
#include "../src/core/clc.h"
#include "../src/core/tent.h"
#include "../src/shade/fixed.h"
#include "../src/shade/phong.h"
#include "../src/raster/edges.h"
#include "../src/raster/records.h"
#include "../src/cl/zbuf_abi.h"

/* ---- exact integer helpers (src/core/clc.h) ---- */

static long div128_round(ut__i128 n, long d)
{
    return ut__div128_round(n, d, UT_FX_STEP_MAX);
}

/* Test kernel: div128_round of (hi, lo) / d for the host's check against __int128. */
__kernel void ut_zbuf_div_test(__global const ulong *num, __global const long *den,
                               __global long *out)
{
    size_t i = get_global_id(0);
    ut__i128 n;
    n.hi = num[2 * i];
    n.lo = num[2 * i + 1];
    out[i] = div128_round(n, den[i]);
}

/* ---- the fixed path ---- */

/* fixed.c's draw_tri for one sample row y (buffer row y - row0). */
static void fixed_row(__global const long *s, int S, int zbits, int flags, int y, int yb, int W,
                      __global uchar *col, __global uint *dep, __global const int *lh,
                      __global const int *coef, __global const ushort *pw, ulong *cnt)
{
    long hsub = (long)1 << (S - 1);
    long yc = ((long)y << S) + hsub, xc, w[3], dw[3], z, cc[3] = { 0, 0, 0 },
         nn[3] = { 0, 0, 0 };
    uint zfar = (uint)(((ulong)1 << zbits) - 1);
    bool gouraud = (flags & UT_ZB_F_GOURAUD) != 0, phong = (flags & UT_ZB_F_PHONG) != 0;
    bool dtest = (flags & UT_ZB_F_DEPTH_TEST) != 0;
    int xa, xb, x, k;
    uint rgba = (uint)s[UT_FXR_RGBA];
    ut__fx_row_span(s + UT_FXR_A, s + UT_FXR_B, s + UT_FXR_C, s[UT_FXR_BOX + 0], s[UT_FXR_BOX + 2],
                    S, yc, &xa, &xb);
    cnt[UT_ZB_C_MUL] += 3;
    cnt[UT_ZB_C_ADD] += 3;
    if (xa > xb)
        return;
    xc = ((long)xa << S) + hsub;
    for (k = 0; k < 3; k++) {
        w[k] = s[UT_FXR_A + k] * xc + s[UT_FXR_B + k] * yc + s[UT_FXR_C + k];
        dw[k] = s[UT_FXR_A + k] * ((long)1 << S);
    }
    {
        long v[3];
        v[0] = s[UT_FXR_Z + 0];
        v[1] = s[UT_FXR_Z + 1];
        v[2] = s[UT_FXR_Z + 2];
        z = ut__fx_plane_at(w, s + UT_FXR_BIAS, v, UT_FX_ZF, s[UT_FXR_AREA2]);
    }
    cnt[UT_ZB_C_MUL] += 6 + 3;
    cnt[UT_ZB_C_ADD] += 6 + 2;
    if (gouraud) {
        for (k = 0; k < 3; k++) {
            long v[3];
            v[0] = s[UT_FXR_COL + 0 * 3 + k];
            v[1] = s[UT_FXR_COL + 1 * 3 + k];
            v[2] = s[UT_FXR_COL + 2 * 3 + k];
            cc[k] = ut__fx_plane_at(w, s + UT_FXR_BIAS, v, 0, s[UT_FXR_AREA2]);
        }
        cnt[UT_ZB_C_MUL] += 9;
        cnt[UT_ZB_C_ADD] += 6;
    }
    if (phong) {
        for (k = 0; k < 3; k++) {
            long v[3];
            v[0] = s[UT_FXR_NQ + 0 * 3 + k];
            v[1] = s[UT_FXR_NQ + 1 * 3 + k];
            v[2] = s[UT_FXR_NQ + 2 * 3 + k];
            nn[k] = ut__fx_plane_at(w, s + UT_FXR_BIAS, v, UT_FX_NF, s[UT_FXR_AREA2]);
        }
        cnt[UT_ZB_C_MUL] += 9;
        cnt[UT_ZB_C_ADD] += 6;
    }
    for (x = xa; x <= xb; x++) {
        size_t o = (size_t)yb * (size_t)W + (size_t)x;
        if ((w[0] | w[1] | w[2]) >= 0) {
            long zr = z < 0 ? 0 : (z + ((long)1 << (UT_FX_ZF - 1))) >> UT_FX_ZF;
            uint zi = zr >= (long)zfar ? zfar - 1 : (uint)zr;
            bool pass = true;
            if (dtest) {
                cnt[UT_ZB_C_TESTS] += 1;
                pass = zi < dep[o];
            }
            if (pass) {
                __global uchar *p = col + 4 * o;
                if (dtest) {
                    cnt[UT_ZB_C_PASSES] += 1;
                    dep[o] = zi;
                }
                if (!(flags & UT_ZB_F_DEPTH_ONLY)) {
                    if (gouraud) {
                        for (k = 0; k < 3; k++)
                            p[k] = ut__fx_u8(cc[k]);
                        p[3] = (uchar)(rgba >> 24);
                    } else if (phong) {
                        int n[3], Cq[3];
                        long o3[3];
                        for (k = 0; k < 3; k++) {
                            n[k] = (int)ut__floor_div(nn[k] + ((long)1 << (UT_FX_NF - 1)),
                                                      (long)1 << UT_FX_NF);
                            Cq[k] = (int)s[UT_FXR_CQ + k];
                        }
                        ut__lfx_normalize(lh, n, cnt + UT_ZB_C_MUL);
                        ut__lfx_eval(lh, coef, pw, (uint)s[UT_FXR_PRIM], n, Cq, o3,
                                     cnt + UT_ZB_C_MUL);
                        for (k = 0; k < 3; k++)
                            p[k] = ut__fx_u8(o3[k]);
                        p[3] = (uchar)(rgba >> 24);
                    } else {
                        p[0] = (uchar)(rgba & 255);
                        p[1] = (uchar)((rgba >> 8) & 255);
                        p[2] = (uchar)((rgba >> 16) & 255);
                        p[3] = (uchar)(rgba >> 24);
                    }
                    cnt[UT_ZB_C_SHADED] += 1;
                }
            }
        }
        w[0] += dw[0];
        w[1] += dw[1];
        w[2] += dw[2];
        z += s[UT_FXR_ZDX];
        cnt[UT_ZB_C_ADD] += 4;
        if (gouraud) {
            cc[0] += s[UT_FXR_CDX + 0];
            cc[1] += s[UT_FXR_CDX + 1];
            cc[2] += s[UT_FXR_CDX + 2];
            cnt[UT_ZB_C_ADD] += 3;
        }
        if (phong) {
            nn[0] += s[UT_FXR_NDX + 0];
            nn[1] += s[UT_FXR_NDX + 1];
            nn[2] += s[UT_FXR_NDX + 2];
            cnt[UT_ZB_C_ADD] += 3;
        }
    }
}

/* Band order[band0 + g] into scratch slot si (L work-items of a group splitting its sample
 * rows, or one item drawing it all), its counters added to cnt.  out: w x h RGBA8. */
static void zbuf_fixed_body(__global const long *rec, __global const uint *bin_tris,
                            __global const uint *bin_start, int w, int h, int ss, int S,
                            int zbits, int flags, int band0, uint bg,
                            __global uchar *col_all, __global uint *dep_all,
                            __global uchar *out, __global ulong *counts,
                            __global const int *lh, __global const int *coef,
                            __global const ushort *pw, __global const uint *order,
                            int4 clip, int g, int si, ulong *cnt, bool sync)
{
    /* band order[band0 + g] with scratch slot si, its counters added to cnt; without the
     * barrier one item draws the band (CPU devices): L = 1 known here lets the compiler
     * drop the row interleave's arithmetic */
    int lid = sync ? (int)get_local_id(0) : 0;
    int L = sync ? (int)get_local_size(0) : 1;
    int band = (int)order[band0 + g], W = w * ss, prow0 = band * UT_BAND_ROWS;
    int prow1 = prow0 + UT_BAND_ROWS, r, cw = clip.z - clip.x;
    size_t slot = (size_t)UT_BAND_ROWS * ss * (size_t)W;
    __global uchar *col = col_all + (size_t)si * slot * 4;
    __global uint *dep = dep_all + (size_t)si * slot;
    uint zfar = (uint)(((ulong)1 << zbits) - 1), i;
    int row0, row1, y, x, k;
    prow0 = max(prow0, clip.y);                  /* the band's rows of the scissor */
    prow1 = min(min(prow1, h), clip.w);
    row0 = prow0 * ss;
    row1 = prow1 * ss;
    for (y = lid; y < row1 - row0; y += L) {
        __global uchar *crow = col + (size_t)y * W * 4;
        __global uint *drow = dep + (size_t)y * W;
        for (x = 0; x < W; x++) {
            crow[4 * x + 0] = (uchar)(bg & 255);
            crow[4 * x + 1] = (uchar)((bg >> 8) & 255);
            crow[4 * x + 2] = (uchar)((bg >> 16) & 255);
            crow[4 * x + 3] = (uchar)(bg >> 24);
            drow[x] = zfar;
        }
    }
    for (i = bin_start[band]; i < bin_start[band + 1]; i++) {
        __global const long *s = rec + (size_t)bin_tris[i] * UT_FXR_N;
        int ya = (int)s[UT_FXR_BOX + 1] > row0 ? (int)s[UT_FXR_BOX + 1] : row0;
        int yb = (int)s[UT_FXR_BOX + 3] < row1 - 1 ? (int)s[UT_FXR_BOX + 3] : row1 - 1;
        for (y = ya + (int)((uint)(lid - (ya - row0) % L + L) % (uint)L); y <= yb; y += L)
            fixed_row(s, S, zbits, flags, y, y - row0, W, col, dep, lh, coef, pw, cnt);
    }
    if (sync)
        barrier(CLK_GLOBAL_MEM_FENCE);
    for (r = lid; r < prow1 - prow0; r += L) {   /* integer weighted resolve of output row */
        int py = prow0 + r, sx, sy, f = flags >> UT_ZB_F_FILTER_SHIFT;
        uint n = (uint)(ut__tent_sum(f, ss) * ut__tent_sum(f, ss));
        for (x = clip.x; x < clip.z; x++)
            for (k = 0; k < 4; k++) {
                uint sum = 0;
                for (sy = 0; sy < ss; sy++)
                    for (sx = 0; sx < ss; sx++)
                        sum += (uint)(ut__tent_w(f, ss, sy) * ut__tent_w(f, ss, sx)) *
                               col[4 * ((size_t)(r * ss + sy) * W + x * ss + sx) + k];
                out[4 * ((size_t)(py - clip.y) * cw + x - clip.x) + k] =
                    (uchar)((sum + n / 2) / n);
            }
    }
}

/* The two entry points, with the barrier (work-groups of 16 x ss items, a group per band,
 * for GPUs) and without (CPU devices: one item per compute unit, each drawing the bands it
 * takes from the counter next[band0] until the groups bands from band0 are all taken, so
 * that the threads finish within a band of each other): the same body.  counts: UT_ZB_C_N sums
 * per work-item. */
#define FIXED_PARAMS UT_ZB_FIXED_ARGS(UT_ZB_PARAM, UT_ZB_COMMA)
#define FIXED_ARGS tris, bin_tris, bin_start, w, h, ss, S, zbits, flags, band0, bg, col_all, \
                   dep_all, out, counts, lh, coef, pw, order, clip
/* Every entry point's end: this work-item's counters to its slot of counts. */
static void put_counts(__global ulong *counts, const ulong *cnt)
{
    int k;
    for (k = 0; k < UT_ZB_C_N; k++)
        counts[get_global_id(0) * UT_ZB_C_N + k] = cnt[k];
}

__kernel void ut_zbuf_fixed(FIXED_PARAMS)
{
    ulong cnt[UT_ZB_C_N] = { 0, 0, 0, 0, 0, 0 };
    int g = (int)get_group_id(0);
    zbuf_fixed_body(FIXED_ARGS, g, g, cnt, true);
    put_counts(counts, cnt);
}
__kernel void ut_zbuf_fixed1(FIXED_PARAMS)
{
    ulong cnt[UT_ZB_C_N] = { 0, 0, 0, 0, 0, 0 };
    int b, si = (int)get_global_id(0);
    while ((b = atomic_inc(next + band0)) < groups)
        zbuf_fixed_body(FIXED_ARGS, b, si, cnt, false);
    put_counts(counts, cnt);
}

/* ---- the float path ---- */
#ifdef cl_khr_fp64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

/* env: the shading header (src/cl/zbuf_abi.h, UT_ZB_EV_*); mats and lights: the material
 * and light records of src/shade/phong.h (UT_MT_*, UT_LT_*), the default material last */

static double3 to_eye(__global const double *env, double3 p)
{
    if (env[UT_ZB_EV_ORTHO] != 0)
        return (double3)(-env[UT_ZB_EV_VIEW + 0], -env[UT_ZB_EV_VIEW + 1], -env[UT_ZB_EV_VIEW + 2]);
    return ut__v3_normalize((double3)(env[UT_ZB_EV_EYE + 0] - p.x, env[UT_ZB_EV_EYE + 1] - p.y,
                                env[UT_ZB_EV_EYE + 2] - p.z));
}

/* shade/light.c's ut__light_eval, from the terms of src/shade/phong.h */
static float4 light_eval(__global const double *env, __global const double *m,
                         __global const double *lights, float3 C, double3 P, double3 N,
                         double3 V)
{
    double rgb[3];
    double3 Cd = convert_double3(C);
    int i, nl = (int)env[UT_ZB_EV_NL], model = (int)env[UT_ZB_EV_MODEL];
    ut__light_ambient(model, env[UT_ZB_EV_AMB], m, Cd, rgb);
    for (i = 0; i < nl; i++)
        ut__light_term(lights + (size_t)i * UT_LT_N, m, model, Cd, P, N, V, rgb);
    return (float4)((float)rgb[0], (float)rgb[1], (float)rgb[2], 1.0f);
}

/* The float path's triangle: rast_impl.h's setup, the edge arithmetic src/raster/edges.h's;
 * the corners in edge order, each with 1/w and its attributes as doubles. */
typedef struct flsetup {
    ut__edge e[3];
    double   span[12];
    double   inv_area, z[3];
    int      x0, y0, x1, y1;
    float4   rgba;
    uint     prim;
    double   vert[3][9];
} flsetup;

/* ut__rast_setup_tri for the triangle t (the ut__rtri as 41 words: per vertex x y z 1/w
 * and 8 attributes, then rgba and prim) at sc samples per pixel; false when it draws
 * nothing.  Float where the C code is float, double where it is double, in its order. */
static bool setup_fl(__global const float *t, float sc, int W, int H, int na, flsetup *r)
{
    float x[3], y[3], xo[3], yo[3];
    double area;
    int k, a, ord[3], box[4];
    for (k = 0; k < 3; k++) {
        x[k] = t[12 * k + 0] * sc;
        y[k] = t[12 * k + 1] * sc;
        if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(t[12 * k + 2]))
            return false;
    }
    area = ut__tri_area2(x, y);
    if (area == 0 || !isfinite(area))
        return false;
    ut__tri_order(area, ord);
    r->inv_area = 1.0 / fabs(area);
    for (k = 0; k < 3; k++) {
        __global const float *v = t + 12 * ord[k];
        xo[k] = x[ord[k]];
        yo[k] = y[ord[k]];
        r->z[k] = v[2] + 0.0f;
        r->vert[k][0] = v[3];
        for (a = 0; a < na; a++)
            r->vert[k][1 + a] = v[4 + a];
    }
    ut__tri_edges(xo, yo, r->e);
    if (!ut__tri_box(x, y, W, H, box))
        return false;
    r->x0 = box[0];
    r->y0 = box[1];
    r->x1 = box[2];
    r->y1 = box[3];
    r->rgba = vload4(0, t + UT_RT_RGBA);
    r->prim = as_uint(t[UT_RT_PRIM]);
    if (r->x1 - r->x0 >= UT_NARROW)        /* narrower ones use their box */
        ut__span_lines(xo, yo, r->e, r->span);
    return true;
}

/* rows.c's draw_sample + shade_sample: the covered sample x of row yb (edge values w0, w1,
 * w2): depth test, then shade into col (floats) or, with out8 (one sample per pixel, RGBA8
 * out: rows.c's direct8), straight into the image bytes. */
static void float_sample(const flsetup *s, int na, int flags, int x, int yb, int W, double w0,
                         double w1, double w2, __global float4 *col, __global uchar *out8,
                         __global float *dep, __global const double *env,
                         __global const double *mats, __global const double *lights,
                         ulong *cnt)
{
    const double *v0 = s->vert[0], *v1 = s->vert[1], *v2 = s->vert[2];
    float4 flat = s->rgba;
    float4 c;
    float z;
    size_t o = (size_t)yb * (size_t)W + (size_t)x;
    int k;
    z = (float)((w0 * s->z[0] + w1 * s->z[1] + w2 * s->z[2]) * s->inv_area);
    if (flags & UT_ZB_F_DEPTH_TEST) {
        cnt[UT_ZB_C_TESTS] += 1;
        if (!(z < dep[o]))
            return;
        cnt[UT_ZB_C_PASSES] += 1;
        dep[o] = z;
    }
    if (flags & UT_ZB_F_DEPTH_ONLY)
        return;
    if (flags & (UT_ZB_F_GOURAUD | UT_ZB_F_PHONG)) {
        float attr[8];
        float fw0 = (float)w0, fw1 = (float)w1, fw2 = (float)w2;
        if (flags & UT_ZB_F_PERSPECTIVE) {
            float q0 = fw0 * (float)v0[0], q1 = fw1 * (float)v1[0], q2 = fw2 * (float)v2[0];
            float iq = 1.0f / (q0 + q1 + q2);
            for (k = 0; k < na; k++)
                attr[k] = (q0 * (float)v0[1 + k] + q1 * (float)v1[1 + k] +
                           q2 * (float)v2[1 + k]) * iq;
        } else {
            float is = (float)s->inv_area;
            for (k = 0; k < na; k++)
                attr[k] = (fw0 * (float)v0[1 + k] + fw1 * (float)v1[1 + k] +
                           fw2 * (float)v2[1 + k]) * is;
        }
        if (flags & UT_ZB_F_PHONG) {
            uint mi = s->prim, nm = (uint)env[UT_ZB_EV_NMAT];
            __global const double *m = mats + UT_MT_N * (size_t)(mi < nm ? mi : nm);
            double3 n = ut__v3_normalize((double3)(attr[0], attr[1], attr[2]));
            double3 p = (double3)(env[UT_ZB_EV_EYE + 0] + attr[3], env[UT_ZB_EV_EYE + 1] + attr[4],
                                  env[UT_ZB_EV_EYE + 2] + attr[5]);
            if (n.x == 0 && n.y == 0 && n.z == 0)
                n = to_eye(env, p);
            c = light_eval(env, m, lights, flat.xyz, p, n, to_eye(env, p));
        } else {
            c = (float4)(attr[0], attr[1], attr[2], flat.w);
        }
    } else {
        c = flat;
    }
    if (out8) {
        out8[4 * o + 0] = ut__to_u8(c.x);
        out8[4 * o + 1] = ut__to_u8(c.y);
        out8[4 * o + 2] = ut__to_u8(c.z);
        out8[4 * o + 3] = ut__to_u8(c.w);
    } else {
        col[o] = c;
    }
    cnt[UT_ZB_C_SHADED] += 1;
}

#include "zbuf_lanes.h"

/* rows.c's ut__rast_draw_tri for one sample row y (buffer row yb): a run of at most UT_NARROW
 * candidates is tested whole into a bit mask; a longer one is narrowed from its ends (each
 * edge value is monotone along the row, so everything between is inside).  The edge values
 * are the per-sample test's: (A px + B py) + C with B py computed once (an exact product). */
static void float_row(const flsetup *s, int na, int flags, int y, int yb, int W,
                      __global float4 *col, __global uchar *out8, __global float *dep,
                      __global const double *env, __global const double *mats,
                      __global const double *lights, ulong *cnt)
{
    double py = y + 0.5;
    const ut__edge *e0 = &s->e[0], *e1 = &s->e[1], *e2 = &s->e[2];
    double r0 = e0->B * py, r1 = e1->B * py, r2 = e2->B * py;
    int x0 = s->x0, x1 = s->x1, xa, xb, x, i;
    bool tl0 = e0->top_left, tl1 = e1->top_left, tl2 = e2->top_left;
#define SAMPLE(x, w0, w1, w2)                                                             \
    float_sample(s, na, flags, x, yb, W, w0, w1, w2, col, out8, dep, env, mats, lights, cnt)
#define IN1(e, r, tl, px) ut__inside((e)->A * (px) + (r) + (e)->C, (tl))
#define IN3(x) (IN1(e0, r0, tl0, (x) + 0.5) & IN1(e1, r1, tl1, (x) + 0.5) &                \
                IN1(e2, r2, tl2, (x) + 0.5))
    if (x1 - x0 < UT_NARROW) {
        xa = x0;
        xb = x1;
    } else {
        ut__row_span(s->span, x0, x1, py, &xa, &xb);
    }
    if (xb - xa < UT_NARROW) {
        /* the C row mask's sums, eight lanes at once (the same per-lane operations, in the
         * same order; FP_CONTRACT is off); lanes past the run are masked off */
        double w[3][UT_NARROW];
        double8 px = (double)xa + (double8)(0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5);
        double8 a0 = e0->A * px + r0 + e0->C, a1 = e1->A * px + r1 + e1->C;
        double8 a2 = e2->A * px + r2 + e2->C;
        long8 in = ((a0 > 0) | ((a0 == 0) & (long8)(tl0 ? -1 : 0))) &
                   ((a1 > 0) | ((a1 == 0) & (long8)(tl1 ? -1 : 0))) &
                   ((a2 > 0) | ((a2 == 0) & (long8)(tl2 ? -1 : 0))) &
                   ((long8)(0, 1, 2, 3, 4, 5, 6, 7) <= (long8)(xb - xa)) &
                   (long8)(1, 2, 4, 8, 16, 32, 64, 128);
        uint m = (uint)(in.s0 | in.s1 | in.s2 | in.s3 | in.s4 | in.s5 | in.s6 | in.s7);
        vstore8(a0, 0, w[0]);
        vstore8(a1, 0, w[1]);
        vstore8(a2, 0, w[2]);
        while (m) {
            i = 31 - clz(m & -m);
            m &= m - 1;
            SAMPLE(xa + i, w[0][i], w[1][i], w[2][i]);
        }
        return;
    }
    UT__NARROW_RUN(xa, xb, IN3);
    for (x = xa; x <= xb; x++) {
        double px = x + 0.5;
        SAMPLE(x, e0->A * px + r0 + e0->C, e1->A * px + r1 + e1->C, e2->A * px + r2 + e2->C);
    }
#undef SAMPLE
#undef IN3
#undef IN1
}

#define PREFETCH_TRIS 6
#ifdef __clang__
#define PREFETCH_G(p) __builtin_prefetch((p))
#else
#define PREFETCH_G(p) prefetch((p), UT_RT_N)
#endif
static void zbuf_float_body(__global const float *tris, int na,
                            __global const uint *bin_tris, __global const uint *bin_start,
                            int w, int h, int ss, int flags, int band0, float4 bg,
                            __global float4 *col_all, __global float *dep_all,
                            __global float4 *out, __global uchar *out8,
                            __global ulong *counts, __global const double *env,
                            __global const double *mats,
                            __global const double *lights, __global const uint *order,
                            __global const int *boxes, int4 clip, int g, int si,
                            ulong *cnt, bool sync)
{
    /* as zbuf_fixed_body: band order[band0 + g], scratch slot si, counters added to cnt */
    int lid = sync ? (int)get_local_id(0) : 0;
    int L = sync ? (int)get_local_size(0) : 1;
    int band = (int)order[band0 + g], W = w * ss, prow0 = band * UT_BAND_ROWS;
    int prow1 = prow0 + UT_BAND_ROWS, r, cw = clip.z - clip.x;
    size_t slot = (size_t)UT_BAND_ROWS * ss * (size_t)W;
    __global float4 *col = col_all + (size_t)si * slot;
    __global float *dep = dep_all + (size_t)si * slot;
    int row0, row1, y, x, k;
    uint i;
    /* one sample per pixel into bytes: shade straight into the image (rows.c's direct8);
     * under a narrower scissor into the band's scratch, whose columns are copied out */
    bool direct8 = ss == 1 && (flags & UT_ZB_F_OUT8) != 0, narrow = clip.x > 0 || cw < w;
    __global uchar *band8;
    prow0 = max(prow0, clip.y);                  /* the band's rows of the scissor */
    prow1 = min(min(prow1, h), clip.w);
    band8 = !direct8 ? NULL
            : narrow ? (__global uchar *)col
                     : out8 + 4 * (size_t)(prow0 - clip.y) * (size_t)w;
    uchar4 bg8 = (uchar4)(ut__to_u8(bg.x), ut__to_u8(bg.y), ut__to_u8(bg.z), ut__to_u8(bg.w));
    /* the common case: its own setup and rows (setup_g8, g8_row) */
    int8 vtests = (int8)0, vpasses = (int8)0;       /* g8_row's, p8_row's counters */
    p8mat pm;                                        /* p8_row's triangle constants */
    /* Phong into bytes, eight samples as lanes (p8_row) */
    bool p8 = direct8 && na == 6 &&
              (flags & (UT_ZB_F_DEPTH_TEST | UT_ZB_F_DEPTH_ONLY | UT_ZB_F_GOURAUD | UT_ZB_F_PHONG |
                        UT_ZB_F_PERSPECTIVE)) ==
                  (UT_ZB_F_DEPTH_TEST | UT_ZB_F_PHONG | UT_ZB_F_PERSPECTIVE);
    bool g8 = direct8 &&
              (flags & (UT_ZB_F_DEPTH_TEST | UT_ZB_F_DEPTH_ONLY | UT_ZB_F_GOURAUD | UT_ZB_F_PHONG |
                        UT_ZB_F_PERSPECTIVE)) == (UT_ZB_F_DEPTH_TEST | UT_ZB_F_GOURAUD);
    row0 = prow0 * ss;
    row1 = prow1 * ss;
    for (y = lid; y < row1 - row0; y += L)
        for (x = 0; x < W; x++) {
            if (direct8)
                vstore4(bg8, (size_t)y * W + x, band8);
            else
                col[(size_t)y * W + x] = bg;
            dep[(size_t)y * W + x] = 1.0f;
        }
    for (i = bin_start[band]; i < bin_start[band + 1]; i++) {
        flsetup s;
        int ya, yb;
        if (i + PREFETCH_TRIS < bin_start[band + 1]) {  /* a band's triangles lie all over */
            /* all three cache lines of the 164-byte record (clang's prefetch takes one) */
            __global const float *pf = tris + (size_t)bin_tris[i + PREFETCH_TRIS] * UT_RT_N;
            PREFETCH_G(pf);
            PREFETCH_G(pf + 16);
            PREFETCH_G(pf + 32);
        }
        if (g8) {
            g8tri q;
            setup_g8(tris + (size_t)bin_tris[i] * UT_RT_N, boxes + 4 * (size_t)bin_tris[i],
                     (float)ss, &q);
            ya = q.y0 > row0 ? q.y0 : row0;
            yb = q.y1 < row1 - 1 ? q.y1 : row1 - 1;
            /* this item's first row (L rows apart; one item per band on CPUs) */
            y = L == 1 ? ya : ya + (int)((uint)(lid - (ya - row0) % L + L) % (uint)L);
            for (; y <= yb; y += L)
                g8_row(&q, y, y - row0, W, band8, dep, cnt, &vtests, &vpasses);
            continue;
        }
        if (!setup_fl(tris + (size_t)bin_tris[i] * UT_RT_N, (float)ss, W, h * ss, na, &s))
            continue;
        ya = s.y0 > row0 ? s.y0 : row0;
        yb = s.y1 < row1 - 1 ? s.y1 : row1 - 1;
        if (p8)
            pm = phong8_material(&s, env, mats);
        for (y = ya + (int)((uint)(lid - (ya - row0) % L + L) % (uint)L); y <= yb; y += L)
            if (p8)
                p8_row(&s, &pm, y, y - row0, W, band8, dep, env, mats, lights, cnt, &vtests,
                       &vpasses);
            else
                float_row(&s, na, flags, y, y - row0, W, col, band8, dep, env, mats, lights,
                          cnt);
    }
    cnt[UT_ZB_C_TESTS] += (ulong)lanes8(-vtests);
    cnt[UT_ZB_C_PASSES] += (ulong)lanes8(-vpasses);
    cnt[UT_ZB_C_SHADED] += (ulong)lanes8(-vpasses);
    if (sync)
        barrier(CLK_GLOBAL_MEM_FENCE);
    for (r = direct8 && !narrow ? prow1 - prow0 : lid; r < prow1 - prow0; r += L) {
        /* weighted resolve, as resolve.c's ut__rast_resolve_rows (for direct8 the scissor's
         * columns of the band's scratch, else none) */
        int py = prow0 + r, sx, sy, f = flags >> UT_ZB_F_FILTER_SHIFT;
        float tot = (float)(ut__tent_sum(f, ss) * ut__tent_sum(f, ss));
        for (x = clip.x; x < clip.z; x++) {
            float4 acc = (float4)(0, 0, 0, 0), v;
            size_t o = (size_t)(py - clip.y) * cw + x - clip.x;
            if (direct8) {
                for (k = 0; k < 4; k++)
                    out8[4 * o + k] = band8[4 * ((size_t)r * W + x) + k];
                continue;
            }
            if (ss == 1) {
                v = col[(size_t)r * W + x];
            } else {
                for (sy = 0; sy < ss; sy++)
                    for (sx = 0; sx < ss; sx++)
                        acc += (float)(ut__tent_w(f, ss, sy) * ut__tent_w(f, ss, sx)) *
                               col[(size_t)(r * ss + sy) * W + x * ss + sx];
                v = acc / tot;
            }
            if (flags & UT_ZB_F_OUT8) {
                out8[4 * o + 0] = ut__to_u8(v.x);
                out8[4 * o + 1] = ut__to_u8(v.y);
                out8[4 * o + 2] = ut__to_u8(v.z);
                out8[4 * o + 3] = ut__to_u8(v.w);
            } else {
                out[o] = v;
            }
        }
    }
}

/* the two entry points, as for the fixed path */
#define FLOAT_PARAMS UT_ZB_FLOAT_ARGS(UT_ZB_PARAM, UT_ZB_COMMA)
#define FLOAT_ARGS tris, na, bin_tris, bin_start, w, h, ss, flags, band0, bg, col_all, dep_all, \
                   out, out8, counts, env, mats, lights, order, boxes, clip
__kernel void ut_zbuf_float(FLOAT_PARAMS)
{
    ulong cnt[UT_ZB_C_N] = { 0, 0, 0, 0, 0, 0 };
    int g = (int)get_group_id(0);
    zbuf_float_body(FLOAT_ARGS, g, g, cnt, true);
    put_counts(counts, cnt);
}
__kernel void ut_zbuf_float1(FLOAT_PARAMS)
{
    ulong cnt[UT_ZB_C_N] = { 0, 0, 0, 0, 0, 0 };
    int b, si = (int)get_global_id(0);
    while ((b = atomic_inc(next + band0)) < groups)
        zbuf_float_body(FLOAT_ARGS, b, si, cnt, false);
    put_counts(counts, cnt);
}
#endif
