/* src/render/light.c: local illumination (docs/rendering.md, "Lighting").
 * phong: I = Ia ka C + sum f_att Ip (kd C max(0, N.L) + ks (N.H)^n), halfway vector H;
 * phong-reflect: the same with ks (R.V)^n, R = 2 (N.L) N - L.
 * hw2 (the course's homework 2 preset): I = 0.2 C + sum (0.6 C Ip' (N.L) + 0.2 Ip' (R.V)^n),
 * Ip' = light RGB / max(R, G, B), R the mirror of L about N; saturation happens at output. */
#include "light.h"
#include "../core/mat.h"
#include <math.h>

/* a / |a| (0 for a zero or NaN vector), inlined here: this is per-vertex / per-sample work */
static ut_vec3d unit(ut_vec3d a)
{
    double l2 = a.x * a.x + a.y * a.y + a.z * a.z, s;
    if (!(l2 > 0) || !(l2 < HUGE_VAL)) {
        a.x = a.y = a.z = 0;
        return a;
    }
    s = 1.0 / sqrt(l2);
    a.x *= s;
    a.y *= s;
    a.z *= s;
    return a;
}

/* x^n for the specular term: by squaring when n is a whole number (the common case: glibc's
 * pow is several times slower), else pow.  Squaring rounds at each of its
 * log2(n) + popcount(n) products: a relative error of about n 2^-53, far below the float
 * output.  kernels/light.cl has the same function, so both engines round alike. */
static double spow(double x, double n)
{
    if (n == floor(n) && n >= 0 && n < 65536) {
        unsigned e = (unsigned)n;
        double r = 1;
        while (e) {
            if (e & 1)
                r *= x;
            x *= x;
            e >>= 1;
        }
        return r;
    }
    return pow(x, n);
}

static double dot(ut_vec3d a, ut_vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

void ut__lightenv_dirs(ut__lightenv *env)
{
    size_t i;
    env->n_dirs = env->n_lights < UT__ENV_DIRS ? env->n_lights : UT__ENV_DIRS;
    for (i = 0; i < env->n_dirs; i++) {
        const ut_light *l = &env->lights[i];
        env->dir[i] = unit(ut__v3(-l->direction.x, -l->direction.y, -l->direction.z));
    }
}

void ut__light_eval(const ut__lightenv *env, const ut_material *m, ut_vec3f C, ut_vec3d P,
                    ut_vec3d N, ut_vec3d V, float out[4])
{
    double r, g, b;
    size_t i;
    bool hw2 = env->model == UT_LIGHTING_HW2;
    if (hw2) {
        r = 0.2 * C.x; g = 0.2 * C.y; b = 0.2 * C.z;
    } else {
        r = env->ambient * m->ka * C.x;
        g = env->ambient * m->ka * C.y;
        b = env->ambient * m->ka * C.z;
    }
    for (i = 0; i < env->n_lights; i++) {
        const ut_light *l = &env->lights[i];
        ut_vec3d L;
        double att = 1, ndl, spec = 0, ir = l->color.x, ig = l->color.y, ib = l->color.z;
        if (l->kind == UT_LIGHT_DIRECTIONAL) {
            L = i < env->n_dirs ? env->dir[i]
                                : unit(ut__v3(-l->direction.x, -l->direction.y, -l->direction.z));
        } else {
            ut_vec3d toL = ut__v3(l->position.x - P.x, l->position.y - P.y, l->position.z - P.z);
            double d = sqrt(dot(toL, toL));
            L = unit(toL);
            if (l->c1 > 0 || l->c2 > 0 || l->c3 > 0) {
                double den = l->c1 + l->c2 * d + l->c3 * d * d;
                att = den > 1 ? 1 / den : 1;
            }
        }
        ndl = dot(N, L);
        if (!(ndl > 0))
            continue;
        if (hw2) {
            double mx = fmax(ir, fmax(ig, ib));
            ut_vec3d R = ut__v3(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
            double rv = dot(R, V);
            if (mx > 0) { ir /= mx; ig /= mx; ib /= mx; }
            spec = rv > 0 ? 0.2 * spow(rv, m->shine) : 0;
            r += att * (0.6 * C.x * ir * ndl + spec * ir);
            g += att * (0.6 * C.y * ig * ndl + spec * ig);
            b += att * (0.6 * C.z * ib * ndl + spec * ib);
            continue;
        }
        if (m->ks > 0 && env->model == UT_LIGHTING_PHONG_REFLECT) {
            ut_vec3d R = ut__v3(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
            double rv = dot(R, V);
            spec = rv > 0 ? m->ks * spow(rv, m->shine) : 0;
        } else if (m->ks > 0) {
            ut_vec3d h = unit(ut__v3(L.x + V.x, L.y + V.y, L.z + V.z));
            double ndh = dot(N, h);
            spec = ndh > 0 ? m->ks * spow(ndh, m->shine) : 0;
        }
        r += att * ir * (m->kd * C.x * ndl + spec);
        g += att * ig * (m->kd * C.y * ndl + spec);
        b += att * ib * (m->kd * C.z * ndl + spec);
    }
    out[0] = (float)r;
    out[1] = (float)g;
    out[2] = (float)b;
    out[3] = 1;
}
