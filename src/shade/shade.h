/* src/shade/shade.h: lighting and texture sampling for every renderer (the float and fixed
 * rasterizers, the reference path, the ray tracer) and, through the shared headers
 * phong.h, fixed.h and pow.h, for the OpenCL kernels.  It knows scenes' lights, materials
 * and textures, and nothing of the renderers.  Never installed. */
#ifndef UT_SRC_SHADE_H
#define UT_SRC_SHADE_H
#include "../scene/scene_impl.h"
#include "../scene/texture.h"
#include "phong.h"
#include "fixed.h"

/* ---- float lighting (phong.h) ---- */

/* A frame's lights and materials as the records phong.h reads, with the ambient intensity
 * and the model: what ut__light_eval needs, and what the kernels are handed. */
typedef struct ut__lightenv {
    double     *lights;               /* n_lights x UT_LT_N */
    size_t      n_lights;
    double     *materials;            /* (n_materials + 1) x UT_MT_N; the last one is
                                         ut_material_default() */
    size_t      n_materials;
    double      ambient;              /* Ia, the scene's global ambient intensity */
    ut_lighting model;                /* UT_LIGHTING_PHONG, _HW2 or _PHONG_REFLECT */
} ut__lightenv;

/* Pack lights[0 .. n_lights) (n_lights >= 1) and materials mats[0 .. n_mats) (then the
 * default material) into env.  UT_ERR_NOMEM leaves env empty; free with ut__lightenv_free
 * (a zeroed env: no-op). */
ut_status ut__lightenv_init(ut_context *ctx, ut__lightenv *env, const ut_light *lights,
                            size_t n_lights, const ut_material *mats, size_t n_mats,
                            double ambient, ut_lighting model);
void      ut__lightenv_free(ut_context *ctx, ut__lightenv *env);
/* One light's and one material's record. */
void ut__light_pack(const ut_light *l, double rec[UT_LT_N]);
void ut__material_pack(const ut_material *m, double rec[UT_MT_N]);
/* The record of material i: the default one when i < 0 or i >= env->n_materials. */
const double *ut__lightenv_material(const ut__lightenv *env, long i);

/* Radiance leaving point P with unit normal N (facing the viewer) towards the unit vector V
 * (from P to the eye), for object colour C and material record m: the ambient term, then
 * every light's in order (phong.h), as linear RGB (not clamped) with alpha 1. */
void ut__light_eval(const ut__lightenv *env, const double *m, ut_vec3f C, ut_vec3d P,
                    ut_vec3d N, ut_vec3d V, float out[4]);
/* The same over the lights lights[vis[0 .. n_vis)] only, in that order (the ray tracer's
 * lights that its shadow rays reached).  Out of line on purpose, as ut__light_eval: GCC
 * 12's SLP vectorizer, given double -> float -> double in one function, drops the rounding
 * to float in the vector lanes (-O2, x86-64), so the float colour is made here and
 * returned through memory. */
void ut__light_eval_some(const ut__lightenv *env, const double *m, ut_vec3f C, ut_vec3d P,
                         ut_vec3d N, ut_vec3d V, const uint32_t *vis, size_t n_vis,
                         float out[4]);
/* ut__pow_pos (pow.h) as compiled in C, for its tests. */
double ut__pow_pos_c(double x, double n);

/* ---- fixed lighting (fixed.h) ---- */

/* The tables fixed.h reads: the header, then per material the coefficients and powers. */
typedef struct ut__lightfx {
    ut_i32  hdr[UT_LFX_H_N];
    ut_i32 *coef;                     /* n_mat x UT_LFX_COEF */
    ut_u16 *pow;                      /* n_mat x (UT_LFX_POW + 1) */
    size_t  n_mat;                    /* materials + 1: the last is the default */
} ut__lightfx;

/* The fixed path's tables from env: frame-constant light, halfway and view vectors in Q1.14
 * (lights and viewer at infinity, seen from `at`: a point light's L is its direction from
 * `at`, its attenuation the value there; view = the vector from `at` to the eye), and per
 * material of env (the default last) its coefficients and power table, built with integer
 * arithmetic only so that they are the same everywhere.  More than UT_LFX_LIGHTS lights:
 * UT_ERR_UNSUPPORTED; UT_ERR_NOMEM leaves nothing allocated.  Free with ut__lightfx_free
 * (a zeroed lf: no-op). */
ut_status ut__lightfx_build(ut_context *ctx, const ut__lightenv *env, ut_vec3d at,
                            ut_vec3d view, ut__lightfx *lf);
void      ut__lightfx_free(ut_context *ctx, ut__lightfx *lf);

/* ---- texture sampling (texture.c; conventions: src/scene/texture.h) ---- */

/* The filtered colour at (u, v).  d is the footprint of the sample: d[0] = du/dx,
 * d[1] = dv/dx, d[2] = du/dy, d[3] = dv/dy, in uv units per pixel (or per sample under
 * supersampling); NULL (or a non-finite entry) means a point footprint: trilinear then reads
 * level 0 and area averages a one-texel box.  Nearest and bilinear ignore d.
 * Area: the pixel's footprint is the quadrilateral its four corners (+-1/2, +-1/2) map to;
 * its axis-aligned bounding box in texel space is [s - hs, s + hs] x [t - ht, t + ht] with
 * hs = W (|du/dx| + |du/dy|) / 2, ht = H (|dv/dx| + |dv/dy|) / 2, and the result is the exact
 * mean of the texture over that box (ut__texture_box).  Thread-safe (reads only). */
void ut__texture_sample(const ut__texture *t, float u, float v, const float *d, float rgba[4]);
/* The exact mean of the texture (level 0, wrapped or clamped by its wrap mode, each texel a
 * constant over its square) over the texel-space box [s0, s1] x [t0, t1] (s0 <= s1, t0 <= t1;
 * a box narrower than 1e-4 texel is widened to that about its centre).  Boxes within a 2 x 2
 * texel span are summed directly; larger ones use the summed-area table: the integral
 * F(s, t) over [0, s] x [0, t] is the bilinear interpolation of the table (exact, since F is
 * bilinear within each texel), extended periodically for repeat (k whole periods plus the
 * remainder: a box across the edge is split at it) or by the edge texels for clamp.
 * Only for textures built with UT_TEX_FILTER_AREA (others: the direct sum, any box size). */
void ut__texture_box(const ut__texture *t, double s0, double t0, double s1, double t1,
                     float rgba[4]);
#endif
