/* src/render/shaders.c: the raster frame's per-sample shaders, run by the rasterizers'
 * workers: Phong (the interpolated normal and position lit per sample, src/shade) and
 * texturing (unlit or Gouraud colours times the texture, sampled with the footprint of
 * the interpolants one pixel over).  Read-only on the frame's state. */
#include "render_impl.h"


/* The texture colour at a sample: uv from a[k], a[k + 1] (divided by a[k + 2] if homog),
 * footprint from the exact interpolant one output pixel over, scaled to one sample. */
static void tex_lookup(const phong_env *pe, const ut__rtri *t, const float *a, const float *dx,
                       const float *dy, int k, bool homog, float rgba[4])
{
    const ut__texture *tex = ut__scene_material_texture(pe->pr->sc, (int)(t->prim & ~TEX_PRIM));
    float q = homog ? a[k + 2] : 1, u = a[k] / q, v = a[k + 1] / q, d[4];
    if (!tex) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 1;
        return;
    }
    if (dx && dy) {
        float qx = homog ? a[k + 2] + dx[k + 2] : 1, qy = homog ? a[k + 2] + dy[k + 2] : 1;
        d[0] = ((a[k] + dx[k]) / qx - u) * pe->fp_scale;
        d[1] = ((a[k + 1] + dx[k + 1]) / qx - v) * pe->fp_scale;
        d[2] = ((a[k] + dy[k]) / qy - u) * pe->fp_scale;
        d[3] = ((a[k + 1] + dy[k + 1]) / qy - v) * pe->fp_scale;
    }
    ut__texture_sample(tex, u, v, dx && dy ? d : NULL, rgba);
}

/* Textured unlit (C = the texture) and gouraud (the lit colour times the texture); other
 * triangles of the draw come out as without a shader. */
void ut__tex_shade(const void *user, const ut__rtri *t, const float *a, const float *dadx,
                   const float *dady, float rgba[4])
{
    const phong_env *pe = user;
    float tc[4];
    int k;
    if (pe->pr->o.mode == UT_MODE_UNLIT) {
        if (!(t->prim & TEX_PRIM)) {
            memcpy(rgba, t->rgba, 4 * sizeof(float));
            return;
        }
        tex_lookup(pe, t, a, dadx, dady, 0, false, tc);
        for (k = 0; k < 3; k++)
            rgba[k] = tc[k];
    } else {
        for (k = 0; k < 3; k++)
            rgba[k] = a[k];
        if (t->prim & TEX_PRIM) {
            tex_lookup(pe, t, a, dadx, dady, 3, true, tc);
            for (k = 0; k < 3; k++)
                rgba[k] *= tc[k];
        }
    }
    rgba[3] = t->rgba[3];
}


void ut__phong_shade(const void *user, const ut__rtri *t, const float *a, const float *dadx,
                     const float *dady, float rgba[4])
{
    const phong_env *pe = user;
    uint32_t mi = t->prim & ~TEX_PRIM;
    const double *m = ut__lightenv_material(&pe->pr->env, (long)mi);
    ut_vec3d n = ut__v3_normalize(ut__v3(a[0], a[1], a[2]));
    ut_vec3d p = ut__v3(pe->pr->eye.x + a[3], pe->pr->eye.y + a[4], pe->pr->eye.z + a[5]);
    ut_vec3f c = { t->rgba[0], t->rgba[1], t->rgba[2] };
    if (t->prim & TEX_PRIM) {     /* C per sample */
        float tc[4];
        tex_lookup(pe, t, a, dadx, dady, 6, false, tc);
        c.x = tc[0];
        c.y = tc[1];
        c.z = tc[2];
    }
    if (n.x == 0 && n.y == 0 && n.z == 0)    /* opposite normals cancelled: face the eye */
        n = to_eye(pe->pr, p);
    ut__light_eval(&pe->pr->env, m, c, p, n, to_eye(pe->pr, p), rgba);
}
