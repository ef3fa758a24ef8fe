/* test/unit/test_lighting.c: the illumination models against hand-computed values:
 * ambient, diffuse, attenuation (1/d^2 form and the clamped c1 + c2 d + c3 d^2 form),
 * halfway and mirror specular, several coloured lights, the hw2 formula as the course writes
 * it (also rendered on the float, fixed and reference paths), lights behind. */
#include "helpers.h"
#include "shade/shade.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static ut_light point(double x, double y, double z, float r, float g, float b)
{
    ut_light l;
    memset(&l, 0, sizeof l);
    l.kind = UT_LIGHT_KIND_POINT;
    l.position = ut_v3d(x, y, z);
    l.color.x = r; l.color.y = g; l.color.z = b;
    return l;
}

/* The lights of a test, with the ambient and the model. */
typedef struct lenv {
    const ut_light *lights;
    size_t          n;
    double          ambient;
    ut_lighting     model;
} lenv;

/* ut__light_eval through the records ut__lightenv_init packs (material m as the scene's
 * only material). */
static void eval(const lenv *e, const ut_material *m, ut_vec3f C, ut_vec3d P, ut_vec3d N,
                 ut_vec3d V, float out[4])
{
    ut_context *ctx = th_ctx();
    ut__lightenv env;
    assert_int_equal(ut__lightenv_init(ctx, &env, e->lights, e->n, m, 1, e->ambient, e->model),
                     UT_OK);
    ut__light_eval(&env, ut__lightenv_material(&env, 0), C, P, N, V, out);
    ut__lightenv_free(ctx, &env);
    ut_context_destroy(ctx);
}

static void near(double got, double want, const char *what)
{
    if (fabs(got - want) > 1e-6 * (1 + fabs(want)))
        fail_msg("%s: got %.9g, want %.9g", what, got, want);
}

static void test_phong_terms(void **state)
{
    ut_light l = point(0, 3, 4, 1, 0.5f, 0.25f);       /* distance 5 from the origin */
    lenv env = { &l, 1, 0.5, UT_LIGHTING_PHONG };
    ut_material m = ut_material_default();
    ut_vec3f C = { 0.8f, 0.6f, 0.4f };
    ut_vec3d P = ut_v3d(0, 0, 0), N = ut_v3d(0, 0, 1), V = ut_v3d(0, 0, 1);
    float out[4];
    double ndl = 4.0 / 5, ndh, Hl;
    (void)state;
    m.ka = 0.2f; m.kd = 0.7f; m.ks = 0.5f; m.shine = 10;
    /* H = normalize(L + V) = normalize((0, 0.6, 0.8) + (0, 0, 1)) */
    Hl = sqrt(0.36 + 1.8 * 1.8);
    ndh = 1.8 / Hl;
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8 + 1.0 * (0.7 * 0.8 * ndl + 0.5 * pow(ndh, 10)), "red");
    near(out[1], 0.5 * 0.2 * 0.6 + 0.5 * (0.7 * 0.6 * ndl + 0.5 * pow(ndh, 10)), "green");
    /* mirror form: R = 2 (N.L) N - L = (0, -0.6, 0.8); R.V = 0.8 */
    env.model = UT_LIGHTING_PHONG_REFLECT;
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8 + (0.7 * 0.8 * ndl + 0.5 * pow(0.8, 10)), "red, R.V");
    /* attenuation: 1/d^2 is c3 = 1 (f = 1/25); the clamped form never exceeds 1 */
    env.model = UT_LIGHTING_PHONG;
    m.ks = 0;
    l.c3 = 1;
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8 + (0.7 * 0.8 * ndl) / 25, "1/d^2");
    l.c3 = 0;
    l.c1 = 0.1;                                  /* 1 / 0.1 = 10, clamped to 1 */
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8 + 0.7 * 0.8 * ndl, "clamped");
    l.c1 = 1; l.c2 = 0.2; l.c3 = 0.04;            /* 1 + 1 + 1 = 3 */
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8 + 0.7 * 0.8 * ndl / 3, "c1 + c2 d + c3 d^2");
    /* a light behind the surface adds nothing */
    l = point(0, 0, -4, 1, 1, 1);
    eval(&env, &m, C, P, N, V, out);
    near(out[0], 0.5 * 0.2 * 0.8, "behind");
}

static void test_several_lights(void **state)
{
    ut_light ls[3];
    lenv env = { ls, 3, 0, UT_LIGHTING_PHONG };
    ut_material m = ut_material_default();
    ut_vec3f C = { 1, 1, 1 };
    float out[4];
    (void)state;
    m.ka = 0; m.kd = 1; m.ks = 0;
    ls[0] = point(0, 0, 10, 1, 0, 0);
    ls[1] = point(10, 0, 10, 0, 1, 0);           /* 45 degrees: N.L = 1/sqrt 2 */
    memset(&ls[2], 0, sizeof ls[2]);
    ls[2].kind = UT_LIGHT_KIND_DIRECTIONAL;
    ls[2].direction = ut_v3d(0, -1, -1);         /* travels down and in: N.L = 1/sqrt 2 */
    ls[2].color.z = 1;
    eval(&env, &m, C, ut_v3d(0, 0, 0), ut_v3d(0, 0, 1), ut_v3d(0, 0, 1), out);
    near(out[0], 1, "light 1");
    near(out[1], 1 / sqrt(2.0), "light 2");
    near(out[2], 1 / sqrt(2.0), "light 3");
}

/* hw2: I = 0.2 Ia + 0.6 Ia Ip (N.L) + 0.2 Ip cos^n(alpha), Ia the object colour,
 * Ip = (R/MAX, G/MAX, B/MAX) with MAX = 1 (colours are stored in [0, 1]), alpha between R
 * and V: a light at half intensity gives half the diffuse and specular terms. */
static void test_hw2(void **state)
{
    ut_light l = point(0, 3, 4, 0.5f, 0.25f, 0.125f);     /* Ip = (0.5, 0.25, 0.125) */
    lenv env = { &l, 1, 7, UT_LIGHTING_HW2 };       /* Ia of the scene is ignored */
    ut_material m = ut_material_default();
    ut_vec3f C = { 0.8f, 0.6f, 0.4f };
    float out[4];
    double ndl = 0.8, rv = 0.8, n = 20;
    (void)state;
    m.shine = (float)n;
    eval(&env, &m, C, ut_v3d(0, 0, 0), ut_v3d(0, 0, 1), ut_v3d(0, 0, 1), out);
    near(out[0], 0.2 * 0.8 + 0.6 * 0.8 * 0.5 * ndl + 0.2 * 0.5 * pow(rv, n), "hw2 red");
    near(out[1], 0.2 * 0.6 + 0.6 * 0.6 * 0.25 * ndl + 0.2 * 0.25 * pow(rv, n), "hw2 green");
    near(out[2], 0.2 * 0.4 + 0.6 * 0.4 * 0.125 * ndl + 0.2 * 0.125 * pow(rv, n), "hw2 blue");
}

/* The hw2 formula through every raster path: a flat white-lit square facing an orthographic
 * eye, a directional light along the view (N.L = R.V = 1), C = (0.8, 0.6, 0.4),
 * Ip = (0.5, 0.25, 0.125): I = 0.2 C + 0.6 C Ip + 0.2 Ip; then the light at full intensity
 * (1, 0.5, 0.25) gives its own, brighter value.  The fixed path within one 8-bit step. */
static void test_hw2_rendered(void **state)
{
    static const ut_path paths[3] = { UT_PATH_FLOAT, UT_PATH_FIXED, UT_PATH_REF };
    static const double C[3] = { 0.8, 0.6, 0.4 }, Ip[3] = { 0.5, 0.25, 0.125 };
    ut_context *ctx = th_ctx();
    int p, scale, k;
    (void)state;
    for (scale = 1; scale <= 2; scale++)
        for (p = 0; p < 3; p++) {
            ut_render_opts o = { .mode = UT_MODE_FLAT, .lighting = UT_LIGHTING_HW2 };
            char text[512];
            ut_image *img;
            float c[4];
            snprintf(text, sizeof text, "size 16 16\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 "
                     "0 up 0 1 0 ortho 16 hither 1 yon 100\nlight directional 0 0 -1 color %g %g "
                     "%g\nmaterial m color 0.8 0.6 0.4 shine 8\ntriangle -6 -6 0 6 -6 0 6 6 0\n"
                     "triangle -6 -6 0 6 6 0 -6 6 0\n", scale * Ip[0], scale * Ip[1],
                     scale * Ip[2]);
            o.raster.path = paths[p];
            img = th_render(ctx, text, &o, NULL);
            assert_non_null(img);
            ut_image_get(img, 8, 8, c);
            for (k = 0; k < 3; k++) {
                double want = 0.2 * C[k] + 0.6 * C[k] * scale * Ip[k] + 0.2 * scale * Ip[k];
                double tol = paths[p] == UT_PATH_FIXED ? 1.0 / 255 : 1e-6;
                if (fabs(c[k] - want) > tol)
                    print_message("path %d scale %d channel %d: %.7g, want %.7g\n", p, scale, k,
                                  c[k], want);
                assert_true(fabs(c[k] - want) <= tol);
            }
            ut_image_free(img);
        }
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_phong_terms),
        cmocka_unit_test(test_several_lights),
        cmocka_unit_test(test_hw2),
        cmocka_unit_test(test_hw2_rendered),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
