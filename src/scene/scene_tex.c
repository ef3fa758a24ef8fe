/* src/scene/scene_tex.c: a scene's textures and the material -> texture table.  The scene
 * owns its textures (src/scene/texture.c); materials refer to them through a table parallel
 * to the materials holding texture index + 1, so that 0 (and a table shorter than the
 * material list) means "no texture" and ut_material keeps its public layout.  Also the
 * .utah "map" formulas (docs/formats.md), which the renderer applies per triangle. */
#include "scene_impl.h"
#include "texture.h"
#include <math.h>
#include <string.h>

void ut__scene_free_textures(ut_scene *sc)
{
    size_t i;
    for (i = 0; i < sc->n_textures; i++) {
        ut__texture_free(sc->textures[i]);
        ut__free(sc->ctx, sc->texture_names ? sc->texture_names[i] : NULL);
    }
    ut__free(sc->ctx, sc->textures);
    ut__free(sc->ctx, sc->texture_names);
    ut__free(sc->ctx, sc->material_tex);
    sc->textures = NULL;
    sc->texture_names = NULL;
    sc->material_tex = NULL;
    sc->n_textures = sc->cap_textures = sc->cap_texture_names = 0;
    sc->n_material_tex = sc->cap_material_tex = 0;
}

ut_status ut_scene_add_texture(ut_scene *sc, const ut_image *img, const ut_texture_opts *o,
                               int *index_out)
{
    ut__texture *t = NULL;
    ut_status st;
    if (!sc)
        return UT_ERR_ARG;
    if (!img)
        return ut__fail(sc->ctx, UT_ERR_ARG, "ut_scene_add_texture: NULL image");
    if (sc->n_textures >= 1u << 24)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "more than 2^24 textures");
    /* room first, so that a failure after building the texture cannot happen */
    if ((st = ut__grow(sc->ctx, (void **)&sc->textures, &sc->cap_textures, sc->n_textures + 1,
                       sizeof *sc->textures)) != UT_OK ||
        (st = ut__grow(sc->ctx, (void **)&sc->texture_names, &sc->cap_texture_names,
                       sc->n_textures + 1, sizeof *sc->texture_names)) != UT_OK)
        return st;
    if ((st = ut__texture_create(sc->ctx, img, o, &t)) != UT_OK)
        return st;
    sc->textures[sc->n_textures] = t;
    sc->texture_names[sc->n_textures] = NULL;
    if (index_out)
        *index_out = (int)sc->n_textures;
    sc->n_textures++;
    return UT_OK;
}

ut_status ut_scene_set_material_texture(ut_scene *sc, int material, int texture)
{
    ut_status st;
    size_t i;
    if (!sc)
        return UT_ERR_ARG;
    if (material < 0 || (size_t)material >= sc->n_materials)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "material index %d out of range (%lu materials)",
                        material, (unsigned long)sc->n_materials);
    if (texture < -1 || (texture >= 0 && (size_t)texture >= sc->n_textures))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "texture index %d out of range (%lu textures)",
                        texture, (unsigned long)sc->n_textures);
    if ((size_t)material >= sc->n_material_tex) {
        if (texture < 0)
            return UT_OK;          /* beyond the table already means none */
        if ((st = ut__grow(sc->ctx, (void **)&sc->material_tex, &sc->cap_material_tex,
                           (size_t)material + 1, sizeof *sc->material_tex)) != UT_OK)
            return st;
        for (i = sc->n_material_tex; i <= (size_t)material; i++)
            sc->material_tex[i] = 0;
        sc->n_material_tex = (size_t)material + 1;
    }
    sc->material_tex[material] = texture + 1;
    return UT_OK;
}

int ut_scene_material_texture(const ut_scene *sc, size_t i)
{
    if (!sc || i >= sc->n_material_tex || i >= sc->n_materials)
        return -1;
    return sc->material_tex[i] - 1;
}

const ut__texture *ut__scene_material_texture(const ut_scene *sc, int i)
{
    int t;
    if (i < 0)
        return NULL;
    t = ut_scene_material_texture(sc, (size_t)i);
    return t >= 0 ? sc->textures[t] : NULL;
}

/* Generated uvs (.utah "map", docs/formats.md) of one triangle from its object-space corners
 * p and the object's object-space box [lo, hi].  Axis a, then b = a + 1, c = a + 2 (mod 3):
 * planar u = (p_b - lo_b) / ext_b, v = (p_c - lo_c) / ext_c; about the box centre m, with
 * d = p - m: cylindrical and spherical u = 1/2 + atan2(d_c, d_b) / 2 pi, cylindrical
 * v = (p_a - lo_a) / ext_a, spherical v = 1/2 + asin(d_a / |d|) / pi.  Across the seam
 * (u spanning more than 1/2) the small u gain 1; a corner on the axis takes the mean u of
 * the others (known inaccuracy: a pole's texel is then the triangle's, not a point's). */
void ut__map_uvs(ut__uv_map kind, int axis, ut_vec3d lo, ut_vec3d hi, const ut_vec3d p[3],
                    ut_vec2f uv[3])
{
    const double two_pi = 6.283185307179586;
    double l[3] = { lo.x, lo.y, lo.z }, h[3] = { hi.x, hi.y, hi.z }, e[3], u[3], v[3];
    int a = axis, b = (axis + 1) % 3, c = (axis + 2) % 3, k, n_off = 0;
    bool on_axis[3] = { false, false, false };
    double umin = 1e300, umax = -1e300, usum = 0;
    for (k = 0; k < 3; k++)
        e[k] = h[k] - l[k] > 0 ? h[k] - l[k] : 1;
    for (k = 0; k < 3; k++) {
        double q[3] = { p[k].x, p[k].y, p[k].z }, d[3], r, len;
        int i;
        for (i = 0; i < 3; i++)
            d[i] = q[i] - 0.5 * (l[i] + h[i]);
        if (kind == UT__MAP_PLANAR) {
            u[k] = (q[b] - l[b]) / e[b];
            v[k] = (q[c] - l[c]) / e[c];
            continue;
        }
        r = sqrt(d[b] * d[b] + d[c] * d[c]);
        len = sqrt(r * r + d[a] * d[a]);
        on_axis[k] = !(r > 1e-9 * (len > 0 ? len : 1));
        u[k] = on_axis[k] ? 0.5 : 0.5 + atan2(d[c], d[b]) / two_pi;
        v[k] = kind == UT__MAP_CYLINDRICAL ? (q[a] - l[a]) / e[a]
                                           : (len > 0 ? 0.5 + asin(d[a] / len) / (two_pi / 2)
                                                      : 0.5);
    }
    if (kind != UT__MAP_PLANAR) {
        for (k = 0; k < 3; k++)
            if (!on_axis[k]) {
                umin = u[k] < umin ? u[k] : umin;
                umax = u[k] > umax ? u[k] : umax;
            }
        for (k = 0; k < 3; k++)
            if (!on_axis[k]) {
                if (umax - umin > 0.5 && u[k] < 0.5)
                    u[k] += 1;
                usum += u[k];
                n_off++;
            }
        for (k = 0; k < 3; k++)
            if (on_axis[k] && n_off > 0)
                u[k] = usum / n_off;
    }
    for (k = 0; k < 3; k++) {
        uv[k].x = (float)u[k];
        uv[k].y = (float)v[k];
    }
}

void ut__points_box(const ut_vec3f *pts, size_t n, ut_vec3d *lo, ut_vec3d *hi)
{
    size_t i;
    *lo = ut_v3d(HUGE_VAL, HUGE_VAL, HUGE_VAL);
    *hi = ut_v3d(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    for (i = 0; i < n; i++) {
        ut_vec3d q = ut_v3d_from_f(pts[i]);
        lo->x = q.x < lo->x ? q.x : lo->x;
        lo->y = q.y < lo->y ? q.y : lo->y;
        lo->z = q.z < lo->z ? q.z : lo->z;
        hi->x = q.x > hi->x ? q.x : hi->x;
        hi->y = q.y > hi->y ? q.y : hi->y;
        hi->z = q.z > hi->z ? q.z : hi->z;
    }
}
