/* src/radiosity/twopass.c: the diffuse term of the two-pass method (docs/radiosity.md,
 * "Two-pass: radiosity and ray tracing"): the element mesh of a solution as a traceable
 * scene of its own, and the lookup the ray tracer calls at a hit on a solved surface: a
 * short ray along the surface normal through the hit point finds the element triangle
 * there, and the radiance is its corners' vertex radiosities times scale / pi, interpolated
 * with the hit's barycentric coordinates (the values the raster display interpolates). */
#include "radiosity.h"
#include "../scene/scene_impl.h"
#include <math.h>
#include <string.h>

static ut_status element_rt(ut_context *ctx, ut__rad_term *t, size_t nt)
{
    ut_mesh *m = NULL;
    ut_scene *es = NULL;
    ut_status st;
    if ((st = ut_radiosity_mesh(t->rad, &m, NULL)) != UT_OK)
        return st;
    if ((st = ut_scene_create(ctx, &es)) == UT_OK &&
        (st = ut_scene_add_mesh(es, m, -1, NULL)) == UT_OK)
        st = ut__rt_build(ctx, es, 1, UT_ACCEL_BVH, &t->rt);
    ut_scene_free(es);
    ut_mesh_free(m);
    if (st == UT_OK && t->rt.n_prims != nt)    /* every corner is finite: none dropped */
        st = ut__fail(ctx, UT_ERR_RANGE, "radiosity: %lu of %lu element triangles traceable",
                      (unsigned long)t->rt.n_prims, (unsigned long)nt);
    return st;
}

ut_status ut__rad_term_init(ut_context *ctx, ut__rad_term *t, const ut_radiosity *rad,
                            const ut_scene *sc, double scale)
{
    size_t i, nt = 0, k = 0;
    ut_status st;
    memset(t, 0, sizeof *t);
    t->rad = rad;
    t->scale = scale;
    t->eps = 1e-5 * rad->diag;
    if (!(scale >= 0) || !isfinite(scale))
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: expected a finite scale >= 0, found %g",
                        scale);
    for (i = 0; i < rad->n_el; i++)
        nt += (size_t)rad->el[i].nv - 2;
    t->n_obj = sc->n_objects;
    t->tri_v = ut__alloc_array(ctx, 3 * (nt ? nt : 1), sizeof *t->tri_v);
    t->solved = ut__calloc(ctx, t->n_obj ? t->n_obj : 1, sizeof *t->solved);
    if (!t->tri_v || !t->solved)
        return ut__nomem(ctx, "the two-pass element table");
    for (i = 0; i < rad->n_el; i++) {      /* the fans of ut_radiosity_mesh, in its order */
        const ut__rel *e = &rad->el[i];
        int f;
        for (f = 1; f + 1 < e->nv; f++) {
            t->tri_v[k++] = e->v[0];
            t->tri_v[k++] = e->v[f];
            t->tri_v[k++] = e->v[f + 1];
        }
    }
    for (i = 0; i < sc->n_objects; i++)    /* the objects ut__rad_mesh takes patches from */
        t->solved[i] = sc->objects[i].kind == UT__OBJ_MESH && sc->objects[i].mesh;
    if ((st = element_rt(ctx, t, nt)) != UT_OK)
        return st;
    return UT_OK;
}

void ut__rad_term_free(ut__rad_term *t)
{
    ut_context *ctx = t->rad ? t->rad->ctx : NULL;
    if (!ctx)
        return;
    ut__rt_free(&t->rt);
    ut__free(ctx, t->tri_v);
    ut__free(ctx, t->solved);
    memset(t, 0, sizeof *t);
}

/* The element triangle met by a ray through p along ng, from eps above to eps below. */
static bool find(const ut__rad_term *t, ut_vec3d p, ut_vec3d ng, ut__hit *h)
{
    ut__rcount cnt;
    ut__tctx tc;
    ut__ray r;
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &t->rt;
    tc.cnt = &cnt;
    r.o = ut_v3d_add(p, ut_v3d_scale(ng, t->eps));
    r.d = ut_v3d_scale(ng, -2 * t->eps);
    r.tmin = 0;
    r.tmax = 1;
    ut__ray_setup(&r);
    h->t = r.tmax;
    h->prim = UINT32_MAX;
    return ut__rt_closest(&tc, &r, h) && h->prim < t->rt.n_prims;
}

bool ut__rad_term_at(const void *user, uint32_t obj, ut_vec3d p, ut_vec3d ng, ut_vec3d in,
                     double rgb[3])
{
    const ut__rad_term *t = user;
    const uint32_t *v;
    ut__hit h;
    double s;
    int k;
    if (obj >= t->n_obj || !t->solved[obj])
        return false;
    /* a point on the outer edge of a surface may fall to the neighbour's side of the tie
     * rule: then the point 1e-6 of the way towards the inside */
    if (!find(t, p, ng, &h) &&
        !find(t, ut_v3d_add(p, ut_v3d_scale(ut_v3d_sub(in, p), 1e-6)), ng, &h))
        return false;
    v = t->tri_v + 3 * (size_t)h.prim;
    s = t->scale / UT__RAD_PI;
    rgb[0] = rgb[1] = rgb[2] = 0;
    for (k = 0; k < 3; k++) {
        ut_vec3f c = t->rad->vrgb[v[k]];
        rgb[0] += h.b[k] * c.x;
        rgb[1] += h.b[k] * c.y;
        rgb[2] += h.b[k] * c.z;
    }
    for (k = 0; k < 3; k++)
        rgb[k] *= s;
    return true;
}
