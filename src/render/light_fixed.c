/* src/render/light_fixed.c: the fixed path's lighting, the course's "one time lighting"
 * (docs/rendering.md, "Fixed-point path").  Building (once per render, from the scene, in
 * double) quantizes the frame-constant vectors and coefficients to Q1.14 and builds each
 * material's power table with integer arithmetic only (so tables are identical everywhere);
 * evaluating (per face, vertex or sample, in the rasterizer's workers) is integers only.
 * Lights and viewer at infinity: a point light's L is its direction from the camera's look-at
 * point, its attenuation the value there; V is the direction to the eye from that point. */
#include "light.h"
#include <math.h>
#include <string.h>

#define ONE 16384                          /* 1.0 in Q.14 */
#define COEF_MAX ((int32_t)1 << 20)        /* coefficients saturate at 64.0 */

/* floor(v / 2^s): C99 leaves >> of negative values to the implementation */
static int64_t sra(int64_t v, int s)
{
    int64_t d = (int64_t)1 << s, q = v / d;
    return (v % d != 0 && v < 0) ? q - 1 : q;
}

static int32_t q14(double v)
{
    double t = floor(v * ONE + 0.5);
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

/* tab[i] = round((i / UT__LFX_POW)^n 2^14) by squaring in Q.30, each product rounded once
 * (relative error below 2^-28 per step, far under the Q.14 output step). */
static void pow_table(uint16_t *tab, int n)
{
    int i;
    for (i = 0; i <= UT__LFX_POW; i++) {
        uint64_t x = ((uint64_t)i << 30) / UT__LFX_POW, r = (uint64_t)1 << 30;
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

ut_status ut__lightfx_build(ut_context *ctx, const ut__lightenv *env, const ut_material *mats,
                            size_t n_mats, ut_vec3d at, ut_vec3d view, ut__lightfx *lf)
{
    size_t m, i;
    int k, c;
    double att[UT__LFX_LIGHTS];
    ut_vec3d Vd = ut_v3d_normalize(view);
    memset(lf, 0, sizeof *lf);
    if (env->n_lights > UT__LFX_LIGHTS)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--path fixed lights with at most %d lights, "
                        "the scene has %lu: use --path float", UT__LFX_LIGHTS,
                        (unsigned long)env->n_lights);
    lf->n_lights = (int)env->n_lights;
    lf->reflect = env->model != UT_LIGHTING_PHONG;
    q14v(Vd, lf->V);
    for (i = 0; i < env->n_lights; i++) {
        const ut_light *l = &env->lights[i];
        ut_vec3d L;
        att[i] = 1;
        if (l->kind == UT_LIGHT_DIRECTIONAL) {
            L = ut_v3d(-l->direction.x, -l->direction.y, -l->direction.z);
        } else {
            L = ut_v3d_sub(l->position, at);
            if (l->c1 > 0 || l->c2 > 0 || l->c3 > 0) {
                double d = sqrt(ut_v3d_dot(L, L));
                double den = l->c1 + l->c2 * d + l->c3 * d * d;
                att[i] = den > 1 ? 1 / den : 1;
            }
        }
        L = ut_v3d_normalize(L);
        q14v(L, lf->L[i]);
        q14v(ut_v3d_add(L, Vd), lf->H[i]);
        lf->LV[i] = q14(ut_v3d_dot(L, Vd));
    }
    lf->n_mat = n_mats + 1;
    lf->coef = ut__calloc(ctx, lf->n_mat, UT__LFX_COEF(UT__LFX_LIGHTS) * sizeof(int32_t));
    lf->pow = ut__calloc(ctx, lf->n_mat, (UT__LFX_POW + 1) * sizeof(uint16_t));
    if (!lf->coef || !lf->pow) {
        ut__lightfx_free(ctx, lf);
        return ut__nomem(ctx, "the fixed-point lighting tables");
    }
    for (m = 0; m < lf->n_mat; m++) {
        ut_material mt = m < n_mats ? mats[m] : ut_material_default();
        int32_t *cf = lf->coef + m * UT__LFX_COEF(UT__LFX_LIGHTS);
        bool hw2 = env->model == UT_LIGHTING_HW2;
        for (c = 0; c < 3; c++)
            cf[c] = coef(hw2 ? 0.2 : env->ambient * mt.ka);
        for (k = 0; k < lf->n_lights; k++) {
            const ut_light *l = &env->lights[k];
            double ip[3] = { l->color.x, l->color.y, l->color.z };
            double mx = fmax(ip[0], fmax(ip[1], ip[2]));
            for (c = 0; c < 3; c++) {
                double I = hw2 && mx > 0 ? ip[c] / mx : ip[c];
                cf[3 + 6 * k + c] = coef(att[k] * I * (hw2 ? 0.6 : mt.kd));
                cf[6 + 6 * k + c] = coef(att[k] * I * (hw2 ? 0.2 : mt.ks));
            }
        }
        pow_table(lf->pow + m * (UT__LFX_POW + 1),
                  mt.shine > 0 ? (mt.shine < 4096 ? (int)floor(mt.shine + 0.5) : 4096) : 0);
    }
    for (i = 1; i <= UT__LFX_RSQ; i++)   /* 2^14 / sqrt(i / RSQ) = sqrt(2^28 RSQ / i) */
        lf->rsq[i] = (int32_t)isqrt64(((uint64_t)1 << 28) * UT__LFX_RSQ / i);
    lf->rsq[0] = lf->rsq[1];
    return UT_OK;
}

void ut__lightfx_free(ut_context *ctx, ut__lightfx *lf)
{
    ut__free(ctx, lf->coef);
    ut__free(ctx, lf->pow);
    lf->coef = NULL;
    lf->pow = NULL;
}

/* |n| <= 2^14 (+ rounding), so each dot product is < 2^30 and every sum below stays under
 * 2^50: int64 throughout. */
void ut__lightfx_eval(const ut__lightfx *lf, uint32_t material, const int32_t n[3],
                      const int32_t C[3], int64_t out[3], ut__raster_counts *cnt)
{
    size_t m = material < lf->n_mat ? material : lf->n_mat - 1;
    const int32_t *cf = lf->coef + m * UT__LFX_COEF(UT__LFX_LIGHTS);
    const uint16_t *pw = lf->pow + m * (UT__LFX_POW + 1);
    int64_t D[3] = { 0, 0, 0 }, S[3] = { 0, 0, 0 }, ndv = 0;
    size_t mul = 0, add = 0, look = 0;
    int k, c;
    if (lf->reflect) {
        ndv = sra((int64_t)n[0] * lf->V[0] + (int64_t)n[1] * lf->V[1] +
                  (int64_t)n[2] * lf->V[2], 14);
        mul += 3;
        add += 2;
    }
    for (k = 0; k < lf->n_lights; k++) {
        int64_t ndl = sra((int64_t)n[0] * lf->L[k][0] + (int64_t)n[1] * lf->L[k][1] +
                          (int64_t)n[2] * lf->L[k][2], 14), x;
        const int32_t *kd = cf + 3 + 6 * k, *ks = kd + 3;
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
        if (lf->reflect) {                 /* R.V = 2 (N.L)(N.V) - L.V */
            x = sra(2 * ndl * ndv, 14) - lf->LV[k];
            mul += 2;
            add += 1;
        } else {
            x = sra((int64_t)n[0] * lf->H[k][0] + (int64_t)n[1] * lf->H[k][1] +
                    (int64_t)n[2] * lf->H[k][2], 14);
            mul += 3;
            add += 2;
        }
        if (x <= 0)
            continue;
        if (x > ONE)
            x = ONE;
        {
            int64_t p = pw[(x * UT__LFX_POW + ONE / 2) / ONE];    /* a shift: POW | ONE */
            look += 1;
            for (c = 0; c < 3; c++)
                S[c] += p * ks[c];
            mul += 3;
            add += 3;
        }
    }
    for (c = 0; c < 3; c++) {             /* I (Q.28) = amb C + (D >> 14) C + S */
        int64_t I = (int64_t)cf[c] * C[c] + sra(D[c], 14) * C[c] + S[c];
        out[c] = I <= 0 ? 0 : (I * 255 + 2048) >> 12;          /* to 2^-16 / 255 units */
    }
    mul += 9;
    add += 9;
    if (cnt) {
        cnt->ops_mul += mul;
        cnt->ops_add += add;
        cnt->ops_lookup += look;
    }
}

/* y0 = rsq[round(|n|^2 RSQ)] then Newton y <- y (3 - |n|^2 y^2) / 2, twice when the table
 * step is coarse (|n|^2 < 1/4): relative error below 2^-12 for |n| >= 1/32. */
void ut__lightfx_normalize(const ut__lightfx *lf, int32_t n[3], ut__raster_counts *cnt)
{
    int64_t n2 = (int64_t)n[0] * n[0] + (int64_t)n[1] * n[1] + (int64_t)n[2] * n[2];
    int64_t idx, y, t;
    int c, it;
    if (n2 == 0)
        return;
    idx = (n2 * UT__LFX_RSQ + ((int64_t)1 << 27)) >> 28;
    if (idx > UT__LFX_RSQ)
        idx = UT__LFX_RSQ;
    y = lf->rsq[idx];
    for (it = 0; it < (idx < UT__LFX_RSQ / 4 ? 2 : 1); it++) {
        t = ((n2 * y) >> 14) * y >> 14;                  /* |n|^2 y^2, Q.28 */
        y = (y * (((int64_t)3 << 28) - t)) >> 29;
        if (y < 0)
            y = 0;
        if (cnt) {
            cnt->ops_mul += 3;
            cnt->ops_add += 1;
        }
    }
    for (c = 0; c < 3; c++)
        n[c] = (int32_t)sra((int64_t)n[c] * y + (1 << 13), 14);
    if (cnt) {
        cnt->ops_mul += 3 + 3;
        cnt->ops_add += 2 + 3;
        cnt->ops_lookup += 1;
    }
}
