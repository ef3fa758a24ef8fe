/* src/ray/rt_scene.c: the traceable scene: every object flattened into world-space
 * primitives (analytic spheres, cones and quadrics, with their transforms; mesh and patch
 * triangles with their normals, and their uvs when the material is textured), the padded
 * boxes, the accelerator over them, and the closest-hit and any-hit queries the tracer uses. */
#include "ray.h"
#include "../geom/geom.h"
#include "../core/mat.h"
#include <math.h>
#include <string.h>

/* ---- building the traceable scene ---- */

static ut_status push_prim(ut__rt *rt, const ut__prim *p)
{
    ut_status st = ut__grow(rt->ctx, (void **)&rt->prims, &rt->cap_prims, rt->n_prims + 1,
                            sizeof *rt->prims);
    if (st != UT_OK)
        return st;
    rt->prims[rt->n_prims++] = *p;
    return UT_OK;
}

static bool is_identity(const ut_mat4d *m)
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (m->m[i][j] != (i == j ? 1.0 : 0.0))
                return false;
    return true;
}

static bool finite3(ut_vec3d v)
{
    return isfinite(v.x) && isfinite(v.y) && isfinite(v.z);
}

/* One world triangle; vn may be NULL.  Non-finite corners are dropped. */
static ut_status add_tri(ut__rt *rt, const ut_vec3d w[3], const ut_vec3d *vn,
                         const ut_vec2f *uv, int material, ut_vec3f front, ut_vec3f back)
{
    ut__prim p;
    int k;
    memset(&p, 0, sizeof p);
    for (k = 0; k < 3; k++) {
        if (!finite3(w[k]))
            return UT_OK;
        p.p[k] = w[k];
    }
    if (uv) {                     /* the uv gradients in the plane, for texture footprints */
        ut_vec3d e1 = ut__v3_sub(w[1], w[0]), e2 = ut__v3_sub(w[2], w[0]);
        double a = ut__v3_dot(e1, e1), c = ut__v3_dot(e2, e2), b = ut__v3_dot(e1, e2);
        double det = a * c - b * b;
        double du1 = uv[1].x - uv[0].x, du2 = uv[2].x - uv[0].x;
        double dv1 = uv[1].y - uv[0].y, dv2 = uv[2].y - uv[0].y;
        p.has_uv = 1;
        memcpy(p.uv, uv, sizeof p.uv);
        if (det > 0) {
            ut_vec3d gu = ut__v3_add(ut__v3_scale(e1, du1 * c - du2 * b),
                                     ut__v3_scale(e2, du2 * a - du1 * b));
            ut_vec3d gv = ut__v3_add(ut__v3_scale(e1, dv1 * c - dv2 * b),
                                     ut__v3_scale(e2, dv2 * a - dv1 * b));
            p.uv_grad[0] = (float)(ut__v3_length(gu) / det);
            p.uv_grad[1] = (float)(ut__v3_length(gv) / det);
        }
    }
    p.kind = UT__PRIM_TRI;
    p.xf = -1;
    p.material = material;
    p.front = front;
    p.back = back;
    if (vn) {
        ut_vec3d ng = ut__v3_cross(ut__v3_sub(w[1], w[0]), ut__v3_sub(w[2], w[0]));
        ut_vec3d avg = ut__v3_add(ut__v3_add(vn[0], vn[1]), vn[2]);
        p.has_n = 1;
        for (k = 0; k < 3; k++)
            p.n[k] = ut_v3f_from_d(vn[k]);
        p.flip_front = ut__v3_dot(avg, ng) < 0;
    }
    return push_prim(rt, &p);
}

/* Does the object's material carry a texture (then its triangles carry uvs)? */
static bool textured(const ut_scene *sc, const ut__object *o)
{
    return ut__scene_material_texture(sc, o->material) != NULL;
}

/* The triangles of a patch set's tessellation (uvs from the object's uv map, if any). */
static ut_status add_patch_tris(ut__rt *rt, const ut_scene *sc, const ut__object *o, int tess,
                                const ut_mat4d *nm, bool have_nm, ut_vec3f colour)
{
    ut__tess t;
    ut_vec3d lo, hi;
    bool map = textured(sc, o) && o->uv_map != UT__MAP_NONE;
    ut_status st;
    size_t i;
    int k;
    if ((st = ut__tess_patches(rt->ctx, &o->patches, tess, &t)) != UT_OK)
        return st;
    if (map)
        ut__points_box(t.pos, 3 * t.n_tris, &lo, &hi);
    for (i = 0; i < t.n_tris && st == UT_OK; i++) {
        ut_vec3d w[3], vn[3], p[3];
        ut_vec2f uv[3];
        for (k = 0; k < 3; k++) {
            p[k] = ut__v3_from_f(t.pos[3 * i + k]);
            w[k] = ut_m4d_apply_point(&o->xf, p[k]);
            if (t.nrm && have_nm)
                vn[k] = ut_m4d_apply_vector(nm, ut__v3_from_f(t.nrm[3 * i + k]));
        }
        if (map)
            ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
        st = add_tri(rt, w, t.nrm && have_nm ? vn : NULL, map ? uv : NULL, o->material, colour,
                     colour);
    }
    ut__tess_free(&t);
    return st;
}

/* A mesh's triangles: its own uvs where a corner has them, else the object's uv map, when
 * the material is textured (as the rasterizer). */
static ut_status add_mesh_tris(ut__rt *rt, const ut_scene *sc, const ut__object *o,
                               const ut_mat4d *nm, bool have_nm, ut_vec3f colour)
{
    const ut_mesh *me = o->mesh;
    bool tex = textured(sc, o), map = tex && o->uv_map != UT__MAP_NONE;
    ut_vec3d lo, hi;
    ut_status st = UT_OK;
    size_t i;
    int k;
    if (map)
        ut__points_box(me->positions, me->n_positions, &lo, &hi);
    for (i = 0; i < me->n_tris && st == UT_OK; i++) {
        ut_vec3d w[3], vn[3], p[3];
        ut_vec2f uv[3];
        bool has_n = me->nrm_idx != NULL && have_nm, has_uv = tex && me->uv_idx != NULL;
        for (k = 0; k < 3; k++) {
            uint32_t pi = me->pos_idx[3 * i + k];
            p[k] = ut__v3_from_f(me->positions[pi]);
            w[k] = ut_m4d_apply_point(&o->xf, p[k]);
            if (has_n) {
                uint32_t ni = me->nrm_idx[3 * i + k];
                if (ni == UT_NO_INDEX)
                    has_n = false;
                else
                    vn[k] = ut_m4d_apply_vector(nm, ut__v3_from_f(me->normals[ni]));
            }
            if (has_uv) {
                uint32_t ti = me->uv_idx[3 * i + k];
                if (ti == UT_NO_INDEX)
                    has_uv = false;
                else
                    uv[k] = me->uvs[ti];
            }
        }
        if (!has_uv && map) {
            ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
            has_uv = true;
        }
        /* a material set on the object wins over per-face colours (as the rasterizer) */
        if (me->front && o->material < 0)
            st = add_tri(rt, w, has_n ? vn : NULL, has_uv ? uv : NULL, o->material,
                         me->front[i], me->back ? me->back[i] : me->front[i]);
        else
            st = add_tri(rt, w, has_n ? vn : NULL, has_uv ? uv : NULL, o->material, colour,
                         colour);
    }
    return st;
}

/* A sphere, cone or quadric under a singular transform (one that flattens it): its
 * rasterizer tessellation in world space, with face normals, so that ray mode draws the
 * flattened shape the raster modes draw. */
static ut_status add_flattened(ut__rt *rt, const ut__object *o, ut_vec3f colour)
{
    ut__tess t;
    ut_mat4d to, xf;
    ut_status st = ut__tess_object(rt->ctx, o, 32, &t);
    size_t i;
    int k;
    to = ut_m4d_translate(t.origin.x, t.origin.y, t.origin.z);
    xf = ut_m4d_mul(&o->xf, &to);
    for (i = 0; i < t.n_tris && st == UT_OK; i++) {
        ut_vec3d w[3];
        for (k = 0; k < 3; k++)
            w[k] = ut_m4d_apply_point(&xf, ut__v3_from_f(t.pos[3 * i + k]));
        st = add_tri(rt, w, NULL, NULL, o->material, colour, colour);
    }
    ut__tess_free(&t);
    return st;
}

static ut_status add_object(ut__rt *rt, const ut_scene *sc, const ut__object *o, int tess)
{
    ut_material m = o->material >= 0 ? sc->materials[o->material] : ut_material_default();
    ut_mat4d nm;
    bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
    ut_status st = UT_OK;
    if (o->kind == UT__OBJ_CURVE)
        return UT_OK;                     /* lines: nothing to trace */
    if ((o->kind == UT__OBJ_SPHERE || o->kind == UT__OBJ_CONE || o->kind == UT__OBJ_QUADRIC) &&
        !have_nm)
        return add_flattened(rt, o, m.color);
    if (o->kind == UT__OBJ_SPHERE || o->kind == UT__OBJ_CONE || o->kind == UT__OBJ_QUADRIC) {
        ut__prim p;
        memset(&p, 0, sizeof p);
        p.kind = o->kind == UT__OBJ_SPHERE ? UT__PRIM_SPHERE
                 : o->kind == UT__OBJ_CONE ? UT__PRIM_CONE : UT__PRIM_QUADRIC;
        p.material = o->material;
        p.front = p.back = m.color;
        p.xf = -1;
        if (o->kind == UT__OBJ_SPHERE) {
            p.p[0] = o->centre;
            p.r0 = o->radius;
        } else if (o->kind == UT__OBJ_QUADRIC) {
            /* f = a x^2 + b y^2 + c z^2 + 2d xy + 2e yz + 2f xz + 2g x + 2h y + 2j z + k
             * (scene order a..k) into x^2 y^2 z^2 xy xz yz x y z 1 */
            const double *c = o->quadric;
            ut__quad qd = { { c[0], c[1], c[2], 2 * c[3], 2 * c[5], 2 * c[4], 2 * c[6],
                              2 * c[7], 2 * c[8], c[9] } };
            if ((st = ut__grow(rt->ctx, (void **)&rt->quads, &rt->cap_quads, rt->n_quads + 1,
                               sizeof *rt->quads)) != UT_OK)
                return st;
            rt->quads[rt->n_quads] = qd;
            p.quad = (int32_t)rt->n_quads++;
            p.p[0] = o->q_lo;
            p.p[1] = o->q_hi;
        } else {
            p.p[0] = o->base;
            p.p[1] = o->apex;
            p.r0 = o->base_radius;
            p.r1 = o->apex_radius;
            p.p[2] = ut__cone_consts(p.p[0], p.p[1], p.r0, p.r1);
        }
        if (!is_identity(&o->xf)) {
            ut__xf x;
            x.fwd = o->xf;
            if (!ut_m4d_invert(&o->xf, &x.inv))
                return ut__fail(rt->ctx, UT_ERR_RANGE, "ray: an object's transform is "
                                "singular");
            if ((st = ut__grow(rt->ctx, (void **)&rt->xfs, &rt->cap_xfs, rt->n_xfs + 1,
                               sizeof *rt->xfs)) != UT_OK)
                return st;
            rt->xfs[rt->n_xfs] = x;
            p.xf = (int32_t)rt->n_xfs++;
        }
        return push_prim(rt, &p);
    }
    if (o->kind == UT__OBJ_PATCHES)
        return add_patch_tris(rt, sc, o, tess, &nm, have_nm, m.color);
    return add_mesh_tris(rt, sc, o, &nm, have_nm, m.color);
}

/* Padded world box of primitive i: 2^-30 of the largest coordinate, far above the rounding
 * of any box or slab computation, so accelerators never lose a hit the exhaustive loop
 * finds.  Sets the primitive's offset scale. */
static void prim_box(ut__rt *rt, const ut__object *o, size_t i)
{
    ut__prim *p = &rt->prims[i];
    ut_vec3d lo, hi;
    double s, pad;
    int k;
    if (p->kind == UT__PRIM_TRI) {
        lo = hi = p->p[0];
        for (k = 1; k < 3; k++) {
            lo = ut__v3(fmin(lo.x, p->p[k].x), fmin(lo.y, p->p[k].y), fmin(lo.z, p->p[k].z));
            hi = ut__v3(fmax(hi.x, p->p[k].x), fmax(hi.y, p->p[k].y), fmax(hi.z, p->p[k].z));
        }
    } else {
        ut__object_bounds(o, &lo, &hi);
    }
    s = fmax(fmax(fmax(fabs(lo.x), fabs(lo.y)), fmax(fabs(lo.z), fabs(hi.x))),
             fmax(fabs(hi.y), fabs(hi.z)));
    p->scale = s;
    pad = s * 0x1p-30 + 0x1p-900;
    rt->box[i][0] = lo.x - pad;
    rt->box[i][1] = lo.y - pad;
    rt->box[i][2] = lo.z - pad;
    rt->box[i][3] = hi.x + pad;
    rt->box[i][4] = hi.y + pad;
    rt->box[i][5] = hi.z + pad;
    for (k = 0; k < 3; k++) {
        if (rt->box[i][k] < rt->lo[k])
            rt->lo[k] = rt->box[i][k];
        if (rt->box[i][3 + k] > rt->hi[k])
            rt->hi[k] = rt->box[i][3 + k];
    }
}

void ut__rt_free(ut__rt *rt)
{
    ut__free(rt->ctx, rt->prims);
    ut__free(rt->ctx, rt->xfs);
    ut__free(rt->ctx, rt->quads);
    ut__free(rt->ctx, rt->box);
    if (rt->share) {
        ut__bvh_release(rt);             /* the kept tree's arrays are not rt's */
    } else {
        ut__free(rt->ctx, rt->nodes);
        ut__free(rt->ctx, rt->order);
        ut__free(rt->ctx, rt->leaf);
        ut__free(rt->ctx, rt->leaf_f);
        ut__free(rt->ctx, rt->bvh4_mem);
    }
    ut__free(rt->ctx, rt->grid.start);
    ut__free(rt->ctx, rt->grid.refs);
    memset(rt, 0, sizeof *rt);
}

ut_status ut__rt_build(ut_context *ctx, const ut_scene *sc, int tess, ut_accel accel,
                       ut__rt *rt)
{
    return ut__rt_build_threads(ctx, sc, tess, accel, 1, rt);
}

ut_status ut__rt_build_threads(ut_context *ctx, const ut_scene *sc, int tess, ut_accel accel,
                               int threads, ut__rt *rt)
{
    size_t i;
    ut_status st = UT_OK;
    double t0;
    int k;
    memset(rt, 0, sizeof *rt);
    rt->ctx = ctx;
    rt->accel = accel;
    for (k = 0; k < 3; k++) {
        rt->lo[k] = HUGE_VAL;
        rt->hi[k] = -HUGE_VAL;
    }
    for (i = 0; i < sc->n_objects && st == UT_OK; i++) {
        size_t before = rt->n_prims, j;
        st = add_object(rt, sc, &sc->objects[i], tess);
        for (j = before; j < rt->n_prims; j++)
            rt->prims[j].obj = (uint32_t)i;
    }
    if (st != UT_OK)
        return st;
    if (rt->n_prims >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_RANGE, "ray: more than 2^32 primitives");
    rt->box = ut__calloc(ctx, rt->n_prims ? rt->n_prims : 1, sizeof *rt->box);
    if (!rt->box)
        return ut__nomem(ctx, "primitive boxes");
    for (i = 0; i < rt->n_prims; i++)
        prim_box(rt, &sc->objects[rt->prims[i].obj], i);
    t0 = ut__now_ms();
    if (accel == UT_ACCEL_BVH)
        st = ut__bvh_build_kept(rt, threads);
    else if (accel == UT_ACCEL_GRID)
        st = ut__grid_build(rt);
    rt->build_ms = ut__now_ms() - t0;
    return st;
}

bool ut__rt_closest(ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__rt *rt = tc->rt;
    uint32_t i;
    bool hit = false;
    if (rt->accel == UT_ACCEL_BVH)
        return ut__bvh_closest(tc, r, h);
    if (rt->accel == UT_ACCEL_GRID)
        return ut__grid_closest(tc, r, h);
    for (i = 0; i < rt->n_prims; i++)
        hit |= ut__prim_hit(tc, i, r, h);
    return hit;
}

bool ut__rt_any(ut__tctx *tc, const ut__ray *r)
{
    const ut__rt *rt = tc->rt;
    uint32_t i;
    if (rt->accel == UT_ACCEL_BVH)
        return ut__bvh_any(tc, r);
    if (rt->accel == UT_ACCEL_GRID)
        return ut__grid_any(tc, r);
    for (i = 0; i < rt->n_prims; i++)
        if (ut__prim_any(tc, i, r))
            return true;
    return false;
}

