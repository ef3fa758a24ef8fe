/* src/render/light.h: the local illumination models shared by the rasterizer's shading
 * modes (and later the ray tracer), in double precision.  Never installed. */
#ifndef UT_SRC_RENDER_LIGHT_H
#define UT_SRC_RENDER_LIGHT_H
#include "../scene/scene_impl.h"

typedef struct ut__lightenv {
    const ut_light *lights;
    size_t          n_lights;
    double          ambient;        /* Ia, the scene's global ambient intensity */
    ut_lighting     model;          /* UT_LIGHTING_PHONG or UT_LIGHTING_HW2 */
} ut__lightenv;

/* Radiance leaving point P with unit normal N (facing the viewer) towards the unit vector V
 * (from P to the eye), for object colour C and material m.  docs/rendering.md gives the
 * formulas; out is linear RGB (not clamped) with alpha 1. */
void ut__light_eval(const ut__lightenv *env, const ut_material *m, ut_vec3f C, ut_vec3d P,
                    ut_vec3d N, ut_vec3d V, float out[4]);
#endif
