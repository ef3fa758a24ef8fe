/* src/shade/light_fixed.c: the tables of the fixed path's lighting (fixed.h evaluates them),
 * built once per render from the frame's lighting records in double: the frame-constant
 * vectors and coefficients quantized to Q1.14, each material's power table made with
 * integer arithmetic only (so the tables are identical everywhere).  Lights and viewer at
 * infinity: a point light's L is its direction from the camera's look-at point, its
 * attenuation the value there; V is the direction to the eye from that point. */
#include "shade.h"
#include <math.h>
#include <string.h>

#define COEF_MAX ((int32_t)1 << 20)        /* coefficients saturate at 64.0 */

static int32_t q14(double v)
{
    double t = floor(v * UT_LFX_ONE + 0.5);
    if (!(t > -COEF_MAX))
        return t > 0 ? COEF_MAX : -COEF_MAX;   /* NaN -> the large negative end is never lit */
    return t >= COEF_MAX ? COEF_MAX : (int32_t)t;
}

static int32_t coef(double v)
{
    return v > 0 ? q14(v) : 0;
}

static void q14v(ut_vec3d v, int32_t out[3])
{
    v = ut_v3d_normalize(v);
    out[0] = q14(v.x);
    out[1] = q14(v.y);
    out[2] = q14(v.z);
}

static uint64_t isqrt64(uint64_t v)       /* floor(sqrt(v)), bit by bit */
{
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > v)
        bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

/* tab[i] = round((i / UT_LFX_POW)^n 2^14) by squaring in Q.30, each product rounded once
 * (relative error below 2^-28 per step, far under the Q.14 output step). */
static void pow_table(uint16_t *tab, int n)
{
    int i;
    for (i = 0; i <= UT_LFX_POW; i++) {
        uint64_t x = ((uint64_t)i << 30) / UT_LFX_POW, r = (uint64_t)1 << 30;
        int e = n;
        while (e > 0) {
            if (e & 1)
                r = (r * x + ((uint64_t)1 << 29)) >> 30;
            x = (x * x + ((uint64_t)1 << 29)) >> 30;
            e >>= 1;
        }
        tab[i] = (uint16_t)((r + ((uint64_t)1 << 15)) >> 16);
    }
}

ut_status ut__lightfx_build(ut_context *ctx, const ut__lightenv *env, ut_vec3d at,
                            ut_vec3d view, ut__lightfx *lf)
{
    size_t m, i;
    int k, c;
    double att[UT_LFX_LIGHTS];
    int32_t *h = lf->hdr, rsq[UT_LFX_RSQ + 1];
    ut_vec3d Vd = ut_v3d_normalize(view);
    bool hw2 = env->model == UT_LIGHTING_HW2;
    memset(lf, 0, sizeof *lf);
    if (env->n_lights > UT_LFX_LIGHTS)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--path fixed lights with at most %d lights, "
                        "the scene has %lu: use --path float", UT_LFX_LIGHTS,
                        (unsigned long)env->n_lights);
    h[UT_LFX_H_NL] = (int32_t)env->n_lights;
    h[UT_LFX_H_REFLECT] = env->model != UT_LIGHTING_PHONG;
    q14v(Vd, h + UT_LFX_H_V);
    for (i = 0; i < env->n_lights; i++) {
        const double *l = env->lights + i * UT_LT_N;
        ut_vec3d L;
        att[i] = 1;
        if (l[UT_LT_KIND] != 0) {
            L = ut_v3d(-l[UT_LT_DIR], -l[UT_LT_DIR + 1], -l[UT_LT_DIR + 2]);
        } else {
            L = ut_v3d_sub(ut_v3d(l[UT_LT_POS], l[UT_LT_POS + 1], l[UT_LT_POS + 2]), at);
            if (l[UT_LT_C1] > 0 || l[UT_LT_C2] > 0 || l[UT_LT_C3] > 0) {
                double d = sqrt(ut_v3d_dot(L, L));
                double den = l[UT_LT_C1] + l[UT_LT_C2] * d + l[UT_LT_C3] * d * d;
                att[i] = den > 1 ? 1 / den : 1;
            }
        }
        L = ut_v3d_normalize(L);
        q14v(L, h + UT_LFX_H_L + 3 * i);
        q14v(ut_v3d_add(L, Vd), h + UT_LFX_H_H + 3 * i);
        h[UT_LFX_H_LV + i] = q14(ut_v3d_dot(L, Vd));
    }
    lf->n_mat = env->n_materials + 1;
    h[UT_LFX_H_NMAT] = (int32_t)lf->n_mat;
    lf->coef = ut__calloc(ctx, lf->n_mat, UT_LFX_COEF * sizeof(int32_t));
    lf->pow = ut__calloc(ctx, lf->n_mat, (UT_LFX_POW + 1) * sizeof(uint16_t));
    if (!lf->coef || !lf->pow) {
        ut__lightfx_free(ctx, lf);
        return ut__nomem(ctx, "the fixed-point lighting tables");
    }
    for (m = 0; m < lf->n_mat; m++) {
        const double *mt = env->materials + m * UT_MT_N;
        int32_t *cf = lf->coef + m * UT_LFX_COEF;
        double shine = mt[UT_MT_SHINE];
        for (c = 0; c < 3; c++)
            cf[c] = coef(hw2 ? 0.2 : env->ambient * mt[UT_MT_KA]);
        for (k = 0; k < (int)env->n_lights; k++) {
            const double *l = env->lights + (size_t)k * UT_LT_N;
            double ip[3] = { l[UT_LT_COLOR], l[UT_LT_COLOR + 1], l[UT_LT_COLOR + 2] };
            for (c = 0; c < 3; c++) {
                double I = ip[c];   /* hw2 too: Ip = RGB / MAX, MAX = 1 (phong.h) */
                cf[3 + 6 * k + c] = coef(att[k] * I * (hw2 ? 0.6 : mt[UT_MT_KD]));
                cf[6 + 6 * k + c] = coef(att[k] * I * (hw2 ? 0.2 : mt[UT_MT_KS]));
            }
        }
        pow_table(lf->pow + m * (UT_LFX_POW + 1),
                  shine > 0 ? (shine < 4096 ? (int)floor(shine + 0.5) : 4096) : 0);
    }
    for (i = 1; i <= UT_LFX_RSQ; i++)   /* 2^14 / sqrt(i / RSQ) = sqrt(2^28 RSQ / i) */
        rsq[i] = (int32_t)isqrt64(((uint64_t)1 << 28) * UT_LFX_RSQ / i);
    rsq[0] = rsq[1];
    memcpy(h + UT_LFX_H_RSQ, rsq, sizeof rsq);
    return UT_OK;
}

void ut__lightfx_free(ut_context *ctx, ut__lightfx *lf)
{
    ut__free(ctx, lf->coef);
    ut__free(ctx, lf->pow);
    lf->coef = NULL;
    lf->pow = NULL;
}
