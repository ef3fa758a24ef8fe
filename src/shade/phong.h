/* src/shade/phong.h: local illumination in double precision, one light at a time, for the
 * float rasterizer's shading, the reference path, the ray tracer and their OpenCL kernels
 * (shared with the kernels: src/core/clc.h).  Lights and materials are records of doubles
 * (the layouts below), packed once per render (ut__lightenv_init), so that C and kernels
 * read the same numbers:
 *   phong:         I = Ia ka C + sum f_att Ip (kd C max(0, N.L) + ks (N.H)^n), H the unit
 *                  halfway vector of L and V;
 *   phong-reflect: the same with ks (R.V)^n, R = 2 (N.L) N - L;
 *   hw2 (the course's homework 2): I = 0.2 C + sum f_att (0.6 C Ip N.L + 0.2 Ip (R.V)^n),
 *                  Ip = (R/MAX, G/MAX, B/MAX) = the light's RGB, colours being stored with
 *                  MAX = 1 (docs/rendering.md, "Lighting").
 * f_att = 1 / (c1 + c2 d + c3 d^2), at most 1 (1 when c1 = c2 = c3 = 0); kd C is a float
 * product (the material and colour are floats).  Nothing is clamped here: saturation
 * happens at output.  docs/rendering.md, "Lighting". */
#ifndef UT_SRC_SHADE_PHONG_H
#define UT_SRC_SHADE_PHONG_H
#include "../core/clc.h"

/* the lighting models: ut_lighting's values (include/utah/render.h) */
#define UT_LM_PHONG 1
#define UT_LM_HW2 2
#define UT_LM_PHONG_REFLECT 3

/* A light record: kind (0 point, 1 directional), position xyz, direction xyz (where a
 * directional light shines to), colour rgb, c1 c2 c3, and the unit vector towards a
 * directional light (ut__lunit of -direction). */
#define UT_LT_KIND 0
#define UT_LT_POS 1
#define UT_LT_DIR 4
#define UT_LT_COLOR 7
#define UT_LT_C1 10
#define UT_LT_C2 11
#define UT_LT_C3 12
#define UT_LT_TO 13
#define UT_LT_N 16
/* A material record: ka kd ks shine transmit ior (the floats of ut_material, exactly). */
#define UT_MT_KA 0
#define UT_MT_KD 1
#define UT_MT_KS 2
#define UT_MT_SHINE 3
#define UT_MT_TRANSMIT 4
#define UT_MT_IOR 5
#define UT_MT_N 8

#ifdef UT_HAVE_F64
#ifdef UT__CL
#include "pow.h"
#endif

/* a / |a| as a * (1 / sqrt(a.a)), or 0 for a zero or non-finite vector (the rounding of
 * the lighting's own unit vectors; ut__v3_normalize divides by sqrt first) */
UT_INL ut__d3 ut__lunit(ut__d3 a)
{
    double l2 = a.x * a.x + a.y * a.y + a.z * a.z, s;
    if (!(l2 > 0) || !(l2 < HUGE_VAL))
        return ut__v3(0, 0, 0);
    s = 1.0 / sqrt(l2);
    return ut__v3_scale(a, s);
}

/* Whether x^n is taken by squaring: n a whole number in [0, 65536) (the conversion, not
 * floor(), which costs a dozen instructions in a kernel). */
UT_INL bool ut__spow_whole(double n)
{
    return n >= 0 && n < 65536 && n == (double)(ut_u32)n;
}

/* r = x^e by squaring, for whole e >= 0 (x and r of any arithmetic type, scalar or vector;
 * x is consumed): the products ut__spow rounds, in its order. */
#define UT__POW_BY_SQUARING(r, x, e)                                                        \
    do {                                                                                  \
        while (e) {                                                                       \
            if (e & 1)                                                                    \
                r *= x;                                                                   \
            x *= x;                                                                       \
            e >>= 1;                                                                      \
        }                                                                                 \
    } while (0)

/* x^n for the specular term: by squaring when n is a whole number (log2(n) + popcount(n)
 * products, each rounded: a relative error of about n 2^-53); else the C library's pow() in
 * C and ut__pow_pos (src/shade/pow.h) in a kernel, within a few ulps of each other. */
UT_INL double ut__spow(double x, double n)
{
    if (ut__spow_whole(n)) {
        ut_u32 e = (ut_u32)n;
        double r = 1;
        UT__POW_BY_SQUARING(r, x, e);
        return r;
    }
#ifdef UT__CL
    if (x > 0 && x < HUGE_VAL && n == n && fabs(n) < 65536)
        return ut__pow_pos(x, n);
#endif
    return pow(x, n);
}

/* The ambient term into rgb: 0.2 C (hw2), else Ia ka C. */
UT_INL void ut__light_ambient(int model, double ambient, UT_G const double *m, ut__d3 C,
                              double rgb[3])
{
    if (model == UT_LM_HW2) {
        rgb[0] = 0.2 * C.x;
        rgb[1] = 0.2 * C.y;
        rgb[2] = 0.2 * C.z;
    } else {
        rgb[0] = ambient * m[UT_MT_KA] * C.x;
        rgb[1] = ambient * m[UT_MT_KA] * C.y;
        rgb[2] = ambient * m[UT_MT_KA] * C.z;
    }
}

/* Light l's term added to rgb: P the point, N the unit normal (facing the viewer), V the
 * unit vector from P to the eye, C the object colour (float values), m the material. */
UT_INL void ut__light_term(UT_G const double *l, UT_G const double *m, int model, ut__d3 C,
                           ut__d3 P, ut__d3 N, ut__d3 V, double rgb[3])
{
    ut__d3 L;
    double att = 1, ndl, spec = 0;
    double ir = l[UT_LT_COLOR], ig = l[UT_LT_COLOR + 1], ib = l[UT_LT_COLOR + 2];
    double ks = m[UT_MT_KS], shine = m[UT_MT_SHINE];
    float kd = (float)m[UT_MT_KD];
    if (l[UT_LT_KIND] != 0) {
        L = ut__v3_load(l + UT_LT_TO);
    } else {
        ut__d3 toL = ut__v3(l[UT_LT_POS] - P.x, l[UT_LT_POS + 1] - P.y, l[UT_LT_POS + 2] - P.z);
        double d = sqrt(ut__v3_dot(toL, toL));
        L = ut__lunit(toL);
        if (l[UT_LT_C1] > 0 || l[UT_LT_C2] > 0 || l[UT_LT_C3] > 0) {
            double den = l[UT_LT_C1] + l[UT_LT_C2] * d + l[UT_LT_C3] * d * d;
            att = den > 1 ? 1 / den : 1;
        }
    }
    ndl = ut__v3_dot(N, L);
    if (!(ndl > 0))
        return;
    if (model == UT_LM_HW2) {
        ut__d3 R = ut__v3(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
        double rv = ut__v3_dot(R, V);
        spec = rv > 0 ? 0.2 * ut__spow(rv, shine) : 0;
        rgb[0] += att * (0.6 * C.x * ir * ndl + spec * ir);
        rgb[1] += att * (0.6 * C.y * ig * ndl + spec * ig);
        rgb[2] += att * (0.6 * C.z * ib * ndl + spec * ib);
        return;
    }
    if (ks > 0 && model == UT_LM_PHONG_REFLECT) {
        ut__d3 R = ut__v3(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
        double rv = ut__v3_dot(R, V);
        spec = rv > 0 ? ks * ut__spow(rv, shine) : 0;
    } else if (ks > 0) {
        ut__d3 h = ut__lunit(ut__v3(L.x + V.x, L.y + V.y, L.z + V.z));
        double ndh = ut__v3_dot(N, h);
        spec = ndh > 0 ? ks * ut__spow(ndh, shine) : 0;
    }
    rgb[0] += att * ir * ((double)(kd * (float)C.x) * ndl + spec);
    rgb[1] += att * ig * ((double)(kd * (float)C.y) * ndl + spec);
    rgb[2] += att * ib * ((double)(kd * (float)C.z) * ndl + spec);
}
#endif
#endif
