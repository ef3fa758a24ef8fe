/* src/render/light.h: the local illumination models shared by the rasterizer's shading
 * modes (and later the ray tracer), in double precision.  Never installed. */
#ifndef UT_SRC_RENDER_LIGHT_H
#define UT_SRC_RENDER_LIGHT_H
#include "../scene/scene_impl.h"
#include "../raster/raster.h"

#define UT__ENV_DIRS 8
typedef struct ut__lightenv {
    const ut_light *lights;
    size_t          n_lights;
    double          ambient;        /* Ia, the scene's global ambient intensity */
    ut_lighting     model;          /* UT_LIGHTING_PHONG or UT_LIGHTING_HW2 */
    /* lights[0 .. n_dirs) as ut__lightenv_dirs left them: dir[i] is the unit vector towards
     * a directional light i (what ut__light_eval would compute for it each call); 0 or a
     * zeroed env: none, computed per call */
    size_t          n_dirs;
    ut_vec3d        dir[UT__ENV_DIRS];
} ut__lightenv;

/* Fill env->dir for its first UT__ENV_DIRS lights (after lights and n_lights are set). */
void ut__lightenv_dirs(ut__lightenv *env);

/* Radiance leaving point P with unit normal N (facing the viewer) towards the unit vector V
 * (from P to the eye), for object colour C and material m.  docs/rendering.md gives the
 * formulas; out is linear RGB (not clamped) with alpha 1. */
void ut__light_eval(const ut__lightenv *env, const ut_material *m, ut_vec3f C, ut_vec3d P,
                    ut_vec3d N, ut_vec3d V, float out[4]);
/* The fixed path's lighting tables (light_fixed.c): frame-constant light, halfway and view
 * vectors in Q1.14 (lights and viewer at infinity, seen from `at`; view = unit vector from
 * `at` to the eye), per-material coefficients and power tables for mats[0..n_mats) plus the
 * default material at index n_mats.  More than UT__LFX_LIGHTS lights: UT_ERR_UNSUPPORTED;
 * UT_ERR_NOMEM leaves nothing allocated.  Free with ut__lightfx_free (NULL members: no-op). */
ut_status ut__lightfx_build(ut_context *ctx, const ut__lightenv *env, const ut_material *mats,
                            size_t n_mats, ut_vec3d at, ut_vec3d view, ut__lightfx *lf);
void ut__lightfx_free(ut_context *ctx, ut__lightfx *lf);
#endif
