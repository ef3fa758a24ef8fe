/* src/shade/fixed.h: the fixed path's lighting, the course's "one time lighting"
 * (docs/rendering.md, "Fixed-point path"): lights and viewer at infinity for the frame, so
 * every light vector L_i, halfway vector H_i and the view vector V are computed once per
 * render and quantized to Q1.14 (light_fixed.c builds them); per normal, N.L_i and N.H_i
 * (or R.V from N.L and N.V) are 3 multiplications and 2 additions each, (x)^n a look-up in
 * the material's power table, colours a few multiplications.  Integers only, the same in C
 * and in the kernels (shared with them: src/core/clc.h).
 * The tables: a header of UT_LFX_H_N int32 (the layout below), per material UT_LFX_COEF
 * int32 coefficients (ambient rgb, then per light kd rgb and ks rgb, Q.14, the light's
 * colour and attenuation folded in) and UT_LFX_POW + 1 uint16 powers (Q.14); the last
 * material is the default one.  Operations are counted into ops[UT_OPS_MUL],
 * ops[UT_OPS_ADD] and ops[UT_OPS_LOOK]. */
#ifndef UT_SRC_SHADE_FIXED_H
#define UT_SRC_SHADE_FIXED_H
#include "../core/clc.h"

#define UT_LFX_LIGHTS 8
#define UT_LFX_POW 4096                 /* power-table steps over [0, 1] */
#define UT_LFX_RSQ 1024                 /* reciprocal-square-root table steps over [0, 1] */
#define UT_LFX_COEF (3 + 6 * UT_LFX_LIGHTS)   /* int32 coefficients per material */
/* the header: light count, reflect (R.V instead of N.H), materials (with the default),
 * L[8][3], H[8][3], V[3], L.V[8] (Q1.14), rsq[i] = 1 / sqrt(i / UT_LFX_RSQ) in Q.14 */
#define UT_LFX_H_NL 0
#define UT_LFX_H_REFLECT 1
#define UT_LFX_H_NMAT 2
#define UT_LFX_H_L 3
#define UT_LFX_H_H (UT_LFX_H_L + 3 * UT_LFX_LIGHTS)
#define UT_LFX_H_V (UT_LFX_H_H + 3 * UT_LFX_LIGHTS)
#define UT_LFX_H_LV (UT_LFX_H_V + 3)
#define UT_LFX_H_RSQ (UT_LFX_H_LV + UT_LFX_LIGHTS)
#define UT_LFX_H_N (UT_LFX_H_RSQ + UT_LFX_RSQ + 1)
#define UT_LFX_ONE 16384                /* 1.0 in Q.14 */

/* counters of integer operations */
#define UT_OPS_MUL 0
#define UT_OPS_ADD 1
#define UT_OPS_LOOK 2
#define UT_OPS_N 3

/* floor(v / 2^s) (>> of a negative value is the implementation's choice in C) */
UT_INL ut_i64 ut__sra(ut_i64 v, int s)
{
    return ut__floor_div(v, (ut_i64)1 << s);
}

/* out = the colour lit from unit normal n (Q1.14) and object colour C (Q.14), in units of
 * 2^-16 / 255 (the fixed path's colour format), unclamped and >= 0.  |n| <= 2^14 (plus
 * rounding), so each dot product is < 2^30 and every sum stays under 2^50: int64. */
UT_INL void ut__lfx_eval(UT_G const ut_i32 *lh, UT_G const ut_i32 *coef,
                         UT_G const ut_u16 *pow_all, ut_u32 material, const ut_i32 n[3],
                         const ut_i32 C[3], ut_i64 out[3], ut_u64 *ops)
{
    ut_u32 n_mat = (ut_u32)lh[UT_LFX_H_NMAT];
    ut_u32 m = material < n_mat ? material : n_mat - 1;
    UT_G const ut_i32 *cf = coef + (size_t)m * UT_LFX_COEF;
    UT_G const ut_u16 *pw = pow_all + (size_t)m * (UT_LFX_POW + 1);
    ut_i64 D[3] = { 0, 0, 0 }, S[3] = { 0, 0, 0 }, ndv = 0;
    ut_u64 mul = 0, add = 0, look = 0;
    int k, c, nl = lh[UT_LFX_H_NL];
    bool reflect = lh[UT_LFX_H_REFLECT] != 0;
    if (reflect) {
        ndv = ut__sra((ut_i64)n[0] * lh[UT_LFX_H_V] + (ut_i64)n[1] * lh[UT_LFX_H_V + 1] +
                      (ut_i64)n[2] * lh[UT_LFX_H_V + 2], 14);
        mul += 3;
        add += 2;
    }
    for (k = 0; k < nl; k++) {
        UT_G const ut_i32 *Lk = lh + UT_LFX_H_L + 3 * k;
        ut_i64 ndl = ut__sra((ut_i64)n[0] * Lk[0] + (ut_i64)n[1] * Lk[1] +
                             (ut_i64)n[2] * Lk[2], 14), x;
        UT_G const ut_i32 *kd = cf + 3 + 6 * k, *ks = kd + 3;
        mul += 3;
        add += 2;
        if (ndl <= 0)
            continue;
        for (c = 0; c < 3; c++)
            D[c] += ndl * kd[c];
        mul += 3;
        add += 3;
        if (!(ks[0] | ks[1] | ks[2]))
            continue;
        if (reflect) {                    /* R.V = 2 (N.L)(N.V) - L.V */
            x = ut__sra(2 * ndl * ndv, 14) - lh[UT_LFX_H_LV + k];
            mul += 2;
            add += 1;
        } else {
            UT_G const ut_i32 *Hk = lh + UT_LFX_H_H + 3 * k;
            x = ut__sra((ut_i64)n[0] * Hk[0] + (ut_i64)n[1] * Hk[1] + (ut_i64)n[2] * Hk[2],
                        14);
            mul += 3;
            add += 2;
        }
        if (x <= 0)
            continue;
        if (x > UT_LFX_ONE)
            x = UT_LFX_ONE;
        {
            ut_i64 p = pw[(x * UT_LFX_POW + UT_LFX_ONE / 2) / UT_LFX_ONE];  /* POW | ONE */
            look += 1;
            for (c = 0; c < 3; c++)
                S[c] += p * ks[c];
            mul += 3;
            add += 3;
        }
    }
    for (c = 0; c < 3; c++) {             /* I (Q.28) = amb C + (D >> 14) C + S */
        ut_i64 I = (ut_i64)cf[c] * C[c] + ut__sra(D[c], 14) * C[c] + S[c];
        out[c] = I <= 0 ? 0 : (I * 255 + 2048) >> 12;          /* to 2^-16 / 255 units */
    }
    mul += 9;
    add += 9;
    ops[UT_OPS_MUL] += mul;
    ops[UT_OPS_ADD] += add;
    ops[UT_OPS_LOOK] += look;
}

/* n renormalised: y0 = rsq[round(|n|^2 RSQ)], then Newton y <- y (3 - |n|^2 y^2) / 2, twice
 * when the table step is coarse (|n|^2 < 1/4): relative error below 2^-12 for
 * |n| >= 1/32.  A zero vector stays zero. */
UT_INL void ut__lfx_normalize(UT_G const ut_i32 *lh, ut_i32 n[3], ut_u64 *ops)
{
    ut_i64 n2 = (ut_i64)n[0] * n[0] + (ut_i64)n[1] * n[1] + (ut_i64)n[2] * n[2];
    ut_i64 idx, y, t;
    int c, it;
    if (n2 == 0)
        return;
    idx = (n2 * UT_LFX_RSQ + ((ut_i64)1 << 27)) >> 28;
    if (idx > UT_LFX_RSQ)
        idx = UT_LFX_RSQ;
    y = lh[UT_LFX_H_RSQ + idx];
    for (it = 0; it < (idx < UT_LFX_RSQ / 4 ? 2 : 1); it++) {
        t = ((n2 * y) >> 14) * y >> 14;                  /* |n|^2 y^2, Q.28 */
        y = (y * (((ut_i64)3 << 28) - t)) >> 29;
        if (y < 0)
            y = 0;
        ops[UT_OPS_MUL] += 3;
        ops[UT_OPS_ADD] += 1;
    }
    for (c = 0; c < 3; c++)
        n[c] = (ut_i32)ut__sra((ut_i64)n[c] * y + (1 << 13), 14);
    ops[UT_OPS_MUL] += 3 + 3;
    ops[UT_OPS_ADD] += 2 + 3;
    ops[UT_OPS_LOOK] += 1;
}
#endif
