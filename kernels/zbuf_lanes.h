/* kernels/zbuf_lanes.h: the float Z-buffer kernel's eight-lane rows (included by zbuf.cl,
 * inside its cl_khr_fp64 part): one sample per pixel into RGBA8, eight samples of a row at
 * a time as vector lanes, for plain Gouraud (g8_row) and for Phong (p8_row); each lane does
 * the operations float_sample does for its sample, in the same order, so the bytes are the
 * scalar row's. */

/* Lanes set (-1) in m. */
static int lanes8(int8 m)
{
    return -(m.s0 + m.s1 + m.s2 + m.s3 + m.s4 + m.s5 + m.s6 + m.s7);
}

/* Bit i set: lane i of m is set (-1): an OR tree, no branch per lane. */
static uint bits8(int8 m)
{
    int8 b = m & (int8)(1, 2, 4, 8, 16, 32, 64, 128);
    int4 h = b.lo | b.hi;
    int2 q = h.lo | h.hi;
    return (uint)(q.x | q.y);
}

/* to_u8 of eight floats: fmax(NaN, 0) is 0, and the clamped value times 255 is exact in
 * double, so truncating it + 1/2 (the conversion's default rounding) is to_u8's. */
static uint8 u8x8(float8 c)
{
    double8 d = convert_double8(fmin(fmax(c, 0.0f), 1.0f)) * 255.0 + 0.5;
    return convert_uint8(d);
}

/* The common case's triangle (depth test, Gouraud, one sample per pixel into RGBA8: rows.c's
 * gouraud_u8): what g8_row needs of setup_fl's record, as named fields that stay in
 * registers (the record is an array indexed at run time, which stays in memory: its setup
 * took most of the kernel's time). */
typedef struct g8tri {
    double A[3], B[3], C[3];
    double bias[3];                /* > bias: inside (UT_TL_BIAS on a top-left edge) */
    double z[3], ia;
    float4 c[3];
    float  isf;
    uint   alpha;                  /* to_u8 of alpha, << 24 */
    int    x0, y0, x1, y1;
    double span[12];               /* the row-span lines, when x1 - x0 >= UT_NARROW */
} g8tri;

/* setup_fl for g8tri: the same operations in the same order, the sample box (x0, y0, x1,
 * y1) from the host's ut__raster_boxes, which the triangle was binned by (a triangle
 * that box rejected, degenerate, not finite or off screen, is in no bin); flattened, its
 * calls inlined (PoCL kept ut__tri_edges a call) */
static __attribute__((flatten)) void setup_g8(__global const float *t, __global const int *box,
                                               float sc, g8tri *q)
{
    float x[3], y[3], xo[3], yo[3];
    __global const float *v[3];
    ut__edge e[3];
    double area;
    int k, ord[3];
    for (k = 0; k < 3; k++) {
        x[k] = t[12 * k + 0] * sc;
        y[k] = t[12 * k + 1] * sc;
    }
    area = ut__tri_area2(x, y);
    q->x0 = box[0];
    q->y0 = box[1];
    q->x1 = box[2];
    q->y1 = box[3];
    ut__tri_order(area, ord);
    for (k = 0; k < 3; k++) {
        xo[k] = x[ord[k]];
        yo[k] = y[ord[k]];
        v[k] = t + 12 * ord[k];
    }
    q->ia = 1.0 / fabs(area);
    q->isf = (float)q->ia;
    q->alpha = (uint)ut__to_u8(t[UT_RT_RGBA + 3]) << 24;
    for (k = 0; k < 3; k++) {
        q->z[k] = v[k][2] + 0.0f;
        q->c[k] = (float4)(v[k][4], v[k][5], v[k][6], 0);
    }
    ut__tri_edges(xo, yo, e);
    for (k = 0; k < 3; k++) {           /* as named fields (the mask wants -1 or 0) */
        q->A[k] = e[k].A;
        q->B[k] = e[k].B;
        q->C[k] = e[k].C;
        q->bias[k] = ut__edge_bias(&e[k]);
    }
    if (q->x1 - q->x0 >= UT_NARROW)        /* narrow ones use their box */
        ut__span_lines(xo, yo, e, q->span);
}

/* gouraud_u8's colour channels of eight samples from their edge values */
static void g8_colour(const g8tri *q, double8 a0, double8 a1, double8 a2, float8 *cr,
                      float8 *cg, float8 *cb)
{
    float8 f0 = convert_float8(a0), f1 = convert_float8(a1), f2 = convert_float8(a2);
    *cr = (f0 * q->c[0].x + f1 * q->c[1].x + f2 * q->c[2].x) * q->isf;
    *cg = (f0 * q->c[0].y + f1 * q->c[1].y + f2 * q->c[2].y) * q->isf;
    *cb = (f0 * q->c[0].z + f1 * q->c[1].z + f2 * q->c[2].z) * q->isf;
}

/* Bit i set: lane i of m is set (-1). */
static uint bits4(int4 m)
{
    int4 b = m & (int4)(1, 2, 4, 8);
    int2 h = b.lo | b.hi;
    return (uint)(h.x | h.y);
}

/* u8x8 for four floats */
static uint4 u8x4(float4 c)
{
    double4 d = convert_double4(fmin(fmax(c, 0.0f), 1.0f)) * 255.0 + 0.5;
    return convert_uint4(d);
}

/* g8_row's chunk at xs when at most four candidates are left (xb - xs < 4) and four lanes
 * fit in the row (xs + 4 <= W): the same operations in four lanes, half the work of eight
 * (most rows of a fine mesh are this short).  r0 .. r2: the edges' B py. */
static void g4_chunk(const g8tri *q, int xs, int xb, double r0, double r1, double r2,
                     __global uint *row8, __global float *drow, int8 *vtests, int8 *vpasses)
{
    double4 px = (double)xs + (double4)(0.5, 1.5, 2.5, 3.5);
    double4 a0 = q->A[0] * px + r0 + q->C[0], a1 = q->A[1] * px + r1 + q->C[1];
    double4 a2 = q->A[2] * px + r2 + q->C[2];
    int4 in = convert_int4((a0 > q->bias[0]) & (a1 > q->bias[1]) & (a2 > q->bias[2])) &
              ((int4)(0, 1, 2, 3) <= (int4)(xb - xs));
    float4 z = convert_float4((a0 * q->z[0] + a1 * q->z[1] + a2 * q->z[2]) * q->ia);
    float4 old = vload4(0, drow + xs), f0, f1, f2, cr, cg, cb;
    int4 pass = in & (z < old);
    uint4 c4;
    *vtests -= (int8)(in, (int4)0);
    if (!bits4(pass))
        return;
    *vpasses -= (int8)(pass, (int4)0);
    f0 = convert_float4(a0);
    f1 = convert_float4(a1);
    f2 = convert_float4(a2);
    cr = (f0 * q->c[0].x + f1 * q->c[1].x + f2 * q->c[2].x) * q->isf;
    cg = (f0 * q->c[0].y + f1 * q->c[1].y + f2 * q->c[2].y) * q->isf;
    cb = (f0 * q->c[0].z + f1 * q->c[1].z + f2 * q->c[2].z) * q->isf;
    c4 = u8x4(cr) | (u8x4(cg) << 8) | (u8x4(cb) << 16) | (uint4)q->alpha;
    vstore4(select(old, z, pass), 0, drow + xs);
    vstore4(select(vload4(0, row8 + xs), c4, pass), 0, row8 + xs);
}

/* float_row for the common case, eight samples at a time as lanes, as rows.c's
 * draw_tri_wide: each lane does gouraud_u8's operations in its order.  A chunk inside
 * the row is loaded, tested and stored whole (its lanes outside the run, or failing the
 * test, keep what they held); a last chunk of at most four candidates goes through
 * g4_chunk, and one that runs past the row's end sample by sample. */
static void g8_row(const g8tri *q, int y, int yb, int W, __global uchar *out8,
                   __global float *dep, ulong *cnt, int8 *vtests, int8 *vpasses)
{
    double py = y + 0.5;
    double r0 = q->B[0] * py, r1 = q->B[1] * py, r2 = q->B[2] * py;
    __global uint *row8 = (__global uint *)out8 + (size_t)yb * (size_t)W;
    __global float *drow = dep + (size_t)yb * (size_t)W;
    uint alpha = q->alpha;
    int xa, xb, xs, i;
    if (q->x1 - q->x0 < UT_NARROW) {
        xa = q->x0;
        xb = q->x1;
    } else {
        ut__row_span(q->span, q->x0, q->x1, py, &xa, &xb);
    }
    for (xs = xa; xs <= xb; xs += 8) {
        double8 px, a0, a1, a2;
        if (xb - xs < 4 && xs + 4 <= W) {
            g4_chunk(q, xs, xb, r0, r1, r2, row8, drow, vtests, vpasses);
            continue;
        }
        px = (double)xs + (double8)(0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5);
        a0 = q->A[0] * px + r0 + q->C[0];
        a1 = q->A[1] * px + r1 + q->C[1];
        a2 = q->A[2] * px + r2 + q->C[2];
        /* inside: > 0, or >= 0 on a top-left edge, as one comparison (edges.h); the lanes
         * as 32-bit masks, untested here (a row's chunk is rarely empty, and PoCL's any()
         * is a branch per lane) */
        int8 in = convert_int8((a0 > q->bias[0]) & (a1 > q->bias[1]) & (a2 > q->bias[2])) &
                  ((int8)(0, 1, 2, 3, 4, 5, 6, 7) <= (int8)(xb - xs));
        double8 zd;
        float8 z, cr, cg, cb;
        zd = (a0 * q->z[0] + a1 * q->z[1] + a2 * q->z[2]) * q->ia;
        z = convert_float8(zd);
        if (xs + 8 <= W) {
            float8 old = vload8(0, drow + xs);
            int8 pass = in & (z < old);
            uint8 c8;
            *vtests -= in;                    /* lanes are -1 or 0: summed at the end */
            if (!bits8(pass))
                continue;
            *vpasses -= pass;
            g8_colour(q, a0, a1, a2, &cr, &cg, &cb);
            c8 = u8x8(cr) | (u8x8(cg) << 8) | (u8x8(cb) << 16) | (uint8)alpha;
            vstore8(select(old, z, pass), 0, drow + xs);
            vstore8(select(vload8(0, row8 + xs), c8, pass), 0, row8 + xs);
        } else {                        /* the row's end: lane by lane */
            float zz[8], rr[8], gg[8], bb[8];
            int m[8];
            g8_colour(q, a0, a1, a2, &cr, &cg, &cb);
            vstore8(z, 0, zz);
            vstore8(cr, 0, rr);
            vstore8(cg, 0, gg);
            vstore8(cb, 0, bb);
            vstore8(in, 0, m);
            for (i = 0; i < 8; i++) {
                size_t o = (size_t)(xs + i);
                if (!m[i])
                    continue;
                cnt[UT_ZB_C_TESTS] += 1;
                if (!(zz[i] < drow[o]))
                    continue;
                cnt[UT_ZB_C_PASSES] += 1;
                cnt[UT_ZB_C_SHADED] += 1;
                drow[o] = zz[i];
                row8[o] = (uint)ut__to_u8(rr[i]) | (uint)ut__to_u8(gg[i]) << 8 |
                          (uint)ut__to_u8(bb[i]) << 16 | alpha;
            }
        }
    }
}

/* ---- Phong into RGBA8, eight samples as lanes: float_sample's UT_ZB_F_PHONG | UT_ZB_F_PERSPECTIVE
 * case with its lighting (src/shade/phong.h) done lane by lane, each lane with the scalar
 * code's operations in its order (sqrt and division are correctly rounded in double;
 * lanes that a test rules out compute and are then discarded by select) ---- */

typedef struct v3x8 { double8 x, y, z; } v3x8;

static double8 dot8(v3x8 a, v3x8 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

static v3x8 sel3(v3x8 a, v3x8 b, long8 c)     /* c ? b : a, lane by lane */
{
    v3x8 r;
    r.x = select(a.x, b.x, c);
    r.y = select(a.y, b.y, c);
    r.z = select(a.z, b.z, c);
    return r;
}

static v3x8 bcast3(double3 a)
{
    v3x8 r;
    r.x = (double8)a.x;
    r.y = (double8)a.y;
    r.z = (double8)a.z;
    return r;
}

/* ut__v3_normalize */
static v3x8 normalize8(v3x8 a)
{
    double8 l = sqrt(a.x * a.x + a.y * a.y + a.z * a.z), il = 1.0 / l;
    v3x8 r, zero = bcast3((double3)(0, 0, 0));
    r.x = a.x * il;
    r.y = a.y * il;
    r.z = a.z * il;
    return sel3(zero, r, (l > 0) & isfinite(l));
}

/* ut__lunit (src/shade/phong.h) */
static v3x8 lunit8(v3x8 a)
{
    double8 l2 = a.x * a.x + a.y * a.y + a.z * a.z, s = 1.0 / sqrt(l2);
    v3x8 r, zero = bcast3((double3)(0, 0, 0));
    r.x = a.x * s;
    r.y = a.y * s;
    r.z = a.z * s;
    return sel3(zero, r, (l2 > 0) & (l2 < HUGE_VAL));
}

/* to_eye */
static v3x8 to_eye8(__global const double *env, v3x8 p)
{
    v3x8 d;
    if (env[UT_ZB_EV_ORTHO] != 0)
        return bcast3(
            (double3)(-env[UT_ZB_EV_VIEW + 0], -env[UT_ZB_EV_VIEW + 1], -env[UT_ZB_EV_VIEW + 2]));
    d.x = env[UT_ZB_EV_EYE + 0] - p.x;
    d.y = env[UT_ZB_EV_EYE + 1] - p.y;
    d.z = env[UT_ZB_EV_EYE + 2] - p.z;
    return normalize8(d);
}

/* spow: by squaring (the same for every lane) when n is a whole number, else lane by
 * lane */
static double8 spow8(double8 x, double n)
{
    if (ut__spow_whole(n)) {
        uint e = (uint)n;
        double8 r = (double8)1;
        UT__POW_BY_SQUARING(r, x, e);
        return r;
    } else {
        double xs[8], rs[8];
        int i;
        vstore8(x, 0, xs);
        for (i = 0; i < 8; i++)
            rs[i] = ut__spow(xs[i], n);
        return vload8(0, rs);
    }
}

/* R = 2 (N.L) N - L, the mirror of L about N */
static v3x8 mirror8(double8 ndl, v3x8 N, v3x8 L)
{
    v3x8 R;
    R.x = 2 * ndl * N.x - L.x;
    R.y = 2 * ndl * N.y - L.y;
    R.z = 2 * ndl * N.z - L.z;
    return R;
}

/* light_term: lanes whose N.L is not positive add nothing */
static void light_term8(__global const double *l, __global const double *m, int model,
                        double3 C, v3x8 P, v3x8 N, v3x8 V, double8 *rgb)
{
    v3x8 L;
    double8 att = (double8)1, ndl, spec = (double8)0;
    double ir = l[UT_LT_COLOR], ig = l[UT_LT_COLOR + 1], ib = l[UT_LT_COLOR + 2];
    double ks = m[UT_MT_KS], shine = m[UT_MT_SHINE];
    float kd = (float)m[UT_MT_KD];
    long8 on;
    if (l[UT_LT_KIND] != 0) {               /* directional */
        L = bcast3(ut__v3_load(l + UT_LT_TO));
    } else {
        v3x8 toL;
        double8 d;
        toL.x = l[UT_LT_POS] - P.x;
        toL.y = l[UT_LT_POS + 1] - P.y;
        toL.z = l[UT_LT_POS + 2] - P.z;
        d = sqrt(dot8(toL, toL));
        L = lunit8(toL);
        if (l[UT_LT_C1] > 0 || l[UT_LT_C2] > 0 || l[UT_LT_C3] > 0) {
            double8 den = l[UT_LT_C1] + l[UT_LT_C2] * d + l[UT_LT_C3] * d * d;
            att = select((double8)1, 1 / den, den > 1);
        }
    }
    ndl = dot8(N, L);
    on = ndl > 0;
    if (model == UT_LM_HW2) {
        double8 rv = dot8(mirror8(ndl, N, L), V);
        double mx = fmax(ir, fmax(ig, ib));
        if (mx > 0) { ir /= mx; ig /= mx; ib /= mx; }
        spec = select((double8)0, 0.2 * spow8(rv, shine), rv > 0);
        rgb[0] = select(rgb[0], rgb[0] + att * (0.6 * C.x * ir * ndl + spec * ir), on);
        rgb[1] = select(rgb[1], rgb[1] + att * (0.6 * C.y * ig * ndl + spec * ig), on);
        rgb[2] = select(rgb[2], rgb[2] + att * (0.6 * C.z * ib * ndl + spec * ib), on);
        return;
    }
    if (ks > 0 && model == UT_LM_PHONG_REFLECT) {
        double8 rv = dot8(mirror8(ndl, N, L), V);
        spec = select((double8)0, ks * spow8(rv, shine), rv > 0);
    } else if (ks > 0) {
        v3x8 hv, lv;
        double8 ndh;
        lv.x = L.x + V.x;
        lv.y = L.y + V.y;
        lv.z = L.z + V.z;
        hv = lunit8(lv);
        ndh = dot8(N, hv);
        spec = select((double8)0, ks * spow8(ndh, shine), ndh > 0);
    }
    rgb[0] = select(rgb[0], rgb[0] + att * ir * ((double)(kd * (float)C.x) * ndl + spec), on);
    rgb[1] = select(rgb[1], rgb[1] + att * ig * ((double)(kd * (float)C.y) * ndl + spec), on);
    rgb[2] = select(rgb[2], rgb[2] + att * ib * ((double)(kd * (float)C.z) * ndl + spec), on);
}

/* A triangle's Phong constants: its material, object colour and ambient term, made once
 * per triangle (float_sample makes them per sample; the values are the same) */
typedef struct p8mat {
    __global const double *m;
    double3 C;
    double8 amb[3];
} p8mat;

static p8mat phong8_material(const flsetup *s, __global const double *env,
                             __global const double *mats)
{
    p8mat q;
    uint mi = s->prim, nm = (uint)env[UT_ZB_EV_NMAT];
    double amb[3];
    int k;
    q.m = mats + UT_MT_N * (size_t)(mi < nm ? mi : nm);
    q.C = convert_double3(s->rgba.xyz);
    ut__light_ambient((int)env[UT_ZB_EV_MODEL], env[UT_ZB_EV_AMB], q.m, q.C, amb);
    for (k = 0; k < 3; k++)
        q.amb[k] = (double8)amb[k];
    return q;
}

/* float_sample's Phong colour for eight samples (edge values a0, a1, a2) of the triangle
 * record s (6 attributes: the normal, then the position relative to the eye), as RGBA8
 * words */
static uint8 phong8_colour(const flsetup *s, const p8mat *pm, double8 a0, double8 a1,
                           double8 a2, __global const double *env,
                           __global const double *lights)
{
    const double *v0 = s->vert[0], *v1 = s->vert[1], *v2 = s->vert[2];
    float8 fw0 = convert_float8(a0), fw1 = convert_float8(a1), fw2 = convert_float8(a2);
    float8 q0 = fw0 * (float)v0[0], q1 = fw1 * (float)v1[0], q2 = fw2 * (float)v2[0];
    float8 iq = 1.0f / (q0 + q1 + q2), at[6];
    int k, i, nl = (int)env[UT_ZB_EV_NL], model = (int)env[UT_ZB_EV_MODEL];
    double8 rgb[3];
    v3x8 N, P, V;
    for (k = 0; k < 6; k++)
        at[k] = (q0 * (float)v0[1 + k] + q1 * (float)v1[1 + k] + q2 * (float)v2[1 + k]) * iq;
    N.x = convert_double8(at[0]);
    N.y = convert_double8(at[1]);
    N.z = convert_double8(at[2]);
    P.x = env[UT_ZB_EV_EYE + 0] + convert_double8(at[3]);   /* eye-relative in the record */
    P.y = env[UT_ZB_EV_EYE + 1] + convert_double8(at[4]);
    P.z = env[UT_ZB_EV_EYE + 2] + convert_double8(at[5]);
    N = normalize8(N);
    V = to_eye8(env, P);
    N = sel3(N, V, (N.x == 0) & (N.y == 0) & (N.z == 0));
    for (k = 0; k < 3; k++)
        rgb[k] = pm->amb[k];
    for (i = 0; i < nl; i++)
        light_term8(lights + (size_t)i * UT_LT_N, pm->m, model, pm->C, P, N, V, rgb);
    return u8x8(convert_float8(rgb[0])) | (u8x8(convert_float8(rgb[1])) << 8) |
           (u8x8(convert_float8(rgb[2])) << 16) | (uint8)((uint)ut__to_u8(1.0f) << 24);
}

/* float_row for Phong into RGBA8 (depth test, one sample per pixel): eight samples at a
 * time as g8_row does, the row's partial end through float_sample */
static void p8_row(const flsetup *s, const p8mat *pm, int y, int yb, int W,
                   __global uchar *out8, __global float *dep, __global const double *env,
                   __global const double *mats, __global const double *lights, ulong *cnt,
                   int8 *vtests, int8 *vpasses)
{
    double py = y + 0.5;
    const ut__edge *e0 = &s->e[0], *e1 = &s->e[1], *e2 = &s->e[2];
    double r0 = e0->B * py, r1 = e1->B * py, r2 = e2->B * py;
    double b0 = ut__edge_bias(e0), b1 = ut__edge_bias(e1), b2 = ut__edge_bias(e2);
    double z0 = s->z[0], z1 = s->z[1], z2 = s->z[2], ia = s->inv_area;
    __global uint *row8 = (__global uint *)out8 + (size_t)yb * (size_t)W;
    __global float *drow = dep + (size_t)yb * (size_t)W;
    int x0 = s->x0, x1 = s->x1, xa, xb, xs, i;
    if (x1 - x0 < UT_NARROW) {
        xa = x0;
        xb = x1;
    } else {
        ut__row_span(s->span, x0, x1, py, &xa, &xb);
    }
    for (xs = xa; xs <= xb; xs += 8) {
        double8 px = (double)xs + (double8)(0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5);
        double8 a0 = e0->A * px + r0 + e0->C, a1 = e1->A * px + r1 + e1->C;
        double8 a2 = e2->A * px + r2 + e2->C;
        int8 in = convert_int8((a0 > b0) & (a1 > b1) & (a2 > b2)) &
                  ((int8)(0, 1, 2, 3, 4, 5, 6, 7) <= (int8)(xb - xs));
        if (xs + 8 <= W) {
            float8 z = convert_float8((a0 * z0 + a1 * z1 + a2 * z2) * ia);
            float8 old = vload8(0, drow + xs);
            int8 pass = in & (z < old);
            *vtests -= in;
            if (!bits8(pass))
                continue;
            *vpasses -= pass;
            vstore8(select(old, z, pass), 0, drow + xs);
            vstore8(select(vload8(0, row8 + xs),
                           phong8_colour(s, pm, a0, a1, a2, env, lights), pass),
                    0, row8 + xs);
        } else {                        /* the row's end: float_sample, lane by lane */
            double w[3][8];
            int m[8];
            vstore8(a0, 0, w[0]);
            vstore8(a1, 0, w[1]);
            vstore8(a2, 0, w[2]);
            vstore8(in, 0, m);
            for (i = 0; i < 8; i++)
                if (m[i])
                    float_sample(s, 6, UT_ZB_F_DEPTH_TEST | UT_ZB_F_PHONG | UT_ZB_F_PERSPECTIVE,
                                 xs + i, yb, W, w[0][i], w[1][i], w[2][i], NULL, out8, dep, env,
                                 mats, lights, cnt);
        }
    }
}
