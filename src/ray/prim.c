/* src/ray/prim.c: a primitive of the traceable scene against a ray: the dispatch by kind
 * and transform, the leaf slots of the BVH, and the surface at a hit, over the
 * intersection arithmetic of isect.h (which the kernel runs too). */
#include "ray.h"
#include <math.h>

int ut__ray_quadric(const double q[10], const ut__ray *r, double t[2])
{
    return ut__quadric_roots(q, r->o, r->d, r->tmin, r->tmax, t);
}

/* r in object space for primitive p (the inverse of its transform, when it has one). */
static void to_object(const ut__rt *rt, const ut__prim *p, const ut__ray *r, ut_vec3d *o,
                      ut_vec3d *d)
{
    if (p->xf < 0) {
        *o = r->o;
        *d = r->d;
        return;
    }
    *o = ut__m4_point_rows(&rt->xfs[p->xf].inv.m[0][0], r->o);
    *d = ut__m4_vector_rows(&rt->xfs[p->xf].inv.m[0][0], r->d);
}

/* The roots of a sphere, cone or quadric (triangles go to ut__tri_test). */
static int prim_roots(const ut__tctx *tc, const ut__prim *p, const ut__ray *r, double tmax,
                      double t[2])
{
    ut_vec3d o, d;
    tc->cnt->tests[p->kind]++;
    to_object(tc->rt, p, r, &o, &d);
    if (p->kind == UT__PRIM_SPHERE)
        return ut__keep_in(r->tmin, tmax, t, ut__sphere_roots(o, d, p->p[0], p->r0, t));
    if (p->kind == UT__PRIM_QUADRIC)
        return ut__quadric_box_roots(tc->rt->quads[p->quad].q, p->p[0], p->p[1], o, d, r->tmin,
                                     tmax, t);
    return ut__keep_in(r->tmin, tmax, t,
                       ut__cone_roots_c(p->p[0], p->p[1], p->r0, p->p[2], o, d, t, true));
}

bool ut__prim_hit(const ut__tctx *tc, uint32_t i, const ut__ray *r, ut__hit *h)
{
    const ut__prim *p = &tc->rt->prims[i];
    double t[2], b[3] = { 0, 0, 0 };
    int n;
    if (p->kind == UT__PRIM_TRI) {     /* the common case without prim_roots' dispatch */
        tc->cnt->tests[UT__PRIM_TRI]++;
        n = ut__tri_test(&p->p[0].x, &p->p[1].x, &p->p[2].x, r, h->t, t, b) ? 1 : 0;
    } else {
        n = prim_roots(tc, p, r, h->t, t);
    }
    return n > 0 && ut__hit_update(h, t[0], i, b);
}

bool ut__prim_any(const ut__tctx *tc, uint32_t i, const ut__ray *r)
{
    const ut__prim *p = &tc->rt->prims[i];
    double t[2], b[3];
    int n, k;
    if (p->kind == UT__PRIM_TRI) {
        tc->cnt->tests[UT__PRIM_TRI]++;
        if (!ut__tri_test(&p->p[0].x, &p->p[1].x, &p->p[2].x, r, r->tmax, t, b) ||
            !(t[0] < r->tmax))
            return false;
        tc->cnt->occluder = i;
        return true;
    }
    n = prim_roots(tc, p, r, r->tmax, t);
    for (k = 0; k < n; k++)
        if (t[k] < r->tmax) {
            tc->cnt->occluder = i;
            return true;
        }
    return false;
}

/* One leaf slot (corners v, for a triangle) for ut__leaf_hit / _any, and their float
 * twins (the corners widened to double first: the same numbers). */
static UT__INLINE bool slot_hit(const ut__tctx *tc, const double *v, uint32_t prim,
                                uint32_t kind, const ut__ray *r, ut__hit *h, size_t *tris)
{
    double t, b[3];
    if (kind != UT__PRIM_TRI)
        return ut__prim_hit(tc, prim, r, h);
    (*tris)++;
    return ut__tri_test(v, v + 3, v + 6, r, h->t, &t, b) && ut__hit_update(h, t, prim, b);
}

static UT__INLINE bool slot_any(const ut__tctx *tc, const double *v, uint32_t prim,
                                uint32_t kind, const ut__ray *r, size_t *tris)
{
    double t, b[3];
    if (kind != UT__PRIM_TRI)
        return ut__prim_any(tc, prim, r);
    (*tris)++;
    if (!ut__tri_test(v, v + 3, v + 6, r, r->tmax, &t, b) || !(t < r->tmax))
        return false;
    tc->cnt->occluder = prim;
    return true;
}

bool ut__leaf_hit(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r,
                  ut__hit *h)
{
    uint32_t j;
    size_t tris = 0;
    bool hit = false;
    for (j = 0; j < n; j++)
        hit |= slot_hit(tc, lp[j].v, lp[j].prim, lp[j].kind, r, h, &tris);
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return hit;
}

bool ut__leaf_any(const ut__tctx *tc, const ut__bvh_prim *lp, uint32_t n, const ut__ray *r)
{
    uint32_t j;
    size_t tris = 0;
    bool any = false;
    for (j = 0; j < n && !any; j++)
        any = slot_any(tc, lp[j].v, lp[j].prim, lp[j].kind, r, &tris);
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return any;
}

bool ut__leaf_hit_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r, ut__hit *h)
{
    uint32_t j;
    size_t tris = 0;
    bool hit = false;
    for (j = 0; j < n; j++) {
        double v[9];
        uint32_t prim, kind;
        ut__primf_unpack(&lp[j], v, &prim, &kind);
        hit |= slot_hit(tc, v, prim, kind, r, h, &tris);
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return hit;
}

bool ut__leaf_any_f(const ut__tctx *tc, const ut__bvh_primf *lp, uint32_t n,
                    const ut__ray *r)
{
    uint32_t j;
    size_t tris = 0;
    bool any = false;
    for (j = 0; j < n && !any; j++) {
        double v[9];
        uint32_t prim, kind;
        ut__primf_unpack(&lp[j], v, &prim, &kind);
        any = slot_any(tc, v, prim, kind, r, &tris);
    }
    tc->cnt->tests[UT__PRIM_TRI] += tris;
    return any;
}

void ut__prim_surface(const ut__rt *rt, const ut__ray *r, const ut__hit *h, ut_vec3d *pt,
                      ut_vec3d *ng, ut_vec3d *ns)
{
    const ut__prim *p = &rt->prims[h->prim];
    ut_vec3d o, d, q, n;
    if (p->kind == UT__PRIM_TRI) {
        ut__tri_surface(p->p[0], p->p[1], p->p[2], p->flip_front, p->has_n,
                        ut__v3(p->n[0].x, p->n[0].y, p->n[0].z),
                        ut__v3(p->n[1].x, p->n[1].y, p->n[1].z),
                        ut__v3(p->n[2].x, p->n[2].y, p->n[2].z), h->b, pt, ng, ns);
        return;
    }
    to_object(rt, p, r, &o, &d);
    q = ut__v3_add(o, ut__v3_scale(d, h->t));
    if (p->kind == UT__PRIM_QUADRIC)
        n = ut__quadric_surface(rt->quads[p->quad].q, d, q);
    else if (p->kind == UT__PRIM_SPHERE)
        n = ut__sphere_surface(p->p[0], p->r0, &q);
    else
        n = ut__cone_surface(p->p[0], p->p[1], p->r0, p->r1, d, &q);
    if (p->xf >= 0) {                    /* back to world space; the normal by the inverse
                                            transpose */
        q = ut__m4_point_rows(&rt->xfs[p->xf].fwd.m[0][0], q);
        n = ut__v3_normalize(ut__m4_vector_t_rows(&rt->xfs[p->xf].inv.m[0][0], n));
    }
    *pt = q;
    *ng = *ns = n;
}
