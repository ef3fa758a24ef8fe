/* src/shade/light.c: the frame's lighting records and local illumination (the formulas:
 * phong.h; docs/rendering.md, "Lighting"), the same code the kernels run. */
#include "shade.h"
#include "pow.h"
#include <string.h>

typedef char lighting_models_match[UT_LM_PHONG == UT_LIGHTING_PHONG &&
                                   UT_LM_HW2 == UT_LIGHTING_HW2 &&
                                   UT_LM_PHONG_REFLECT == UT_LIGHTING_PHONG_REFLECT ? 1 : -1];

void ut__light_pack(const ut_light *l, double rec[UT_LT_N])
{
    ut__d3 to = ut__lunit(ut__v3(-l->direction.x, -l->direction.y, -l->direction.z));
    memset(rec, 0, UT_LT_N * sizeof *rec);
    rec[UT_LT_KIND] = l->kind == UT_LIGHT_KIND_DIRECTIONAL ? 1 : 0;
    rec[UT_LT_POS] = l->position.x;
    rec[UT_LT_POS + 1] = l->position.y;
    rec[UT_LT_POS + 2] = l->position.z;
    rec[UT_LT_DIR] = l->direction.x;
    rec[UT_LT_DIR + 1] = l->direction.y;
    rec[UT_LT_DIR + 2] = l->direction.z;
    rec[UT_LT_COLOR] = l->color.x;
    rec[UT_LT_COLOR + 1] = l->color.y;
    rec[UT_LT_COLOR + 2] = l->color.z;
    rec[UT_LT_C1] = l->c1;
    rec[UT_LT_C2] = l->c2;
    rec[UT_LT_C3] = l->c3;
    rec[UT_LT_TO] = to.x;
    rec[UT_LT_TO + 1] = to.y;
    rec[UT_LT_TO + 2] = to.z;
}

void ut__material_pack(const ut_material *m, double rec[UT_MT_N])
{
    memset(rec, 0, UT_MT_N * sizeof *rec);
    rec[UT_MT_KA] = m->ka;
    rec[UT_MT_KD] = m->kd;
    rec[UT_MT_KS] = m->ks;
    rec[UT_MT_SHINE] = m->shine;
    rec[UT_MT_TRANSMIT] = m->transmit;
    rec[UT_MT_IOR] = m->ior;
}

ut_status ut__lightenv_init(ut_context *ctx, ut__lightenv *env, const ut_light *lights,
                            size_t n_lights, const ut_material *mats, size_t n_mats,
                            double ambient, ut_lighting model)
{
    size_t i;
    memset(env, 0, sizeof *env);
    env->lights = ut__calloc(ctx, n_lights ? n_lights : 1, UT_LT_N * sizeof(double));
    env->materials = ut__calloc(ctx, n_mats + 1, UT_MT_N * sizeof(double));
    if (!env->lights || !env->materials) {
        ut__lightenv_free(ctx, env);
        return ut__nomem(ctx, "the lighting records");
    }
    for (i = 0; i < n_lights; i++)
        ut__light_pack(&lights[i], env->lights + i * UT_LT_N);
    for (i = 0; i <= n_mats; i++) {
        ut_material m = i < n_mats ? mats[i] : ut_material_default();
        ut__material_pack(&m, env->materials + i * UT_MT_N);
    }
    env->n_lights = n_lights;
    env->n_materials = n_mats;
    env->ambient = ambient;
    env->model = model;
    return UT_OK;
}

void ut__lightenv_free(ut_context *ctx, ut__lightenv *env)
{
    ut__free(ctx, env->lights);
    ut__free(ctx, env->materials);
    memset(env, 0, sizeof *env);
}

const double *ut__lightenv_material(const ut__lightenv *env, long i)
{
    size_t k = i >= 0 && (size_t)i < env->n_materials ? (size_t)i : env->n_materials;
    return env->materials + k * UT_MT_N;
}

void ut__light_eval(const ut__lightenv *env, const double *m, ut_vec3f C, ut_vec3d P,
                    ut_vec3d N, ut_vec3d V, float out[4])
{
    double rgb[3];
    ut__d3 Cd = ut__v3(C.x, C.y, C.z);
    size_t i;
    ut__light_ambient((int)env->model, env->ambient, m, Cd, rgb);
    for (i = 0; i < env->n_lights; i++)
        ut__light_term(env->lights + i * UT_LT_N, m, (int)env->model, Cd, P, N, V, rgb);
    out[0] = (float)rgb[0];
    out[1] = (float)rgb[1];
    out[2] = (float)rgb[2];
    out[3] = 1;
}

void ut__light_eval_some(const ut__lightenv *env, const double *m, ut_vec3f C, ut_vec3d P,
                         ut_vec3d N, ut_vec3d V, const uint32_t *vis, size_t n_vis,
                         float out[4])
{
    double rgb[3];
    ut__d3 Cd = ut__v3(C.x, C.y, C.z);
    size_t i;
    ut__light_ambient((int)env->model, env->ambient, m, Cd, rgb);
    for (i = 0; i < n_vis; i++)
        ut__light_term(env->lights + (size_t)vis[i] * UT_LT_N, m, (int)env->model, Cd, P, N,
                       V, rgb);
    out[0] = (float)rgb[0];
    out[1] = (float)rgb[1];
    out[2] = (float)rgb[2];
    out[3] = 1;
}

double ut__pow_pos_c(double x, double n)
{
    return ut__pow_pos(x, n);
}
