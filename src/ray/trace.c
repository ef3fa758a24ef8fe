/* src/ray/trace.c: the Whitted ray tracer (docs/rendering.md, "Ray tracing"): the scene
 * flattened into world-space primitives, the accelerator, eye rays through the rasterizer's
 * camera (pixel centres, N x N regular supersampling with the box filter, then the raster's
 * tent3/tent5 pass if asked; --spd: the 513 x 513 pixel corners), local light from
 * ut__light_eval with shadow rays, mirror reflection weighted by Ks and Snell refraction
 * weighted by T, 16 x 16 tiles on the worker pool.
 * Every pixel depends on its own rays only: the image is the same for any thread count. */
#include "ray.h"
#include "../core/image_impl.h"
#include "../geom/geom.h"
#include "../shade/shade.h"
#include <math.h>
#include <string.h>

#define TILE 16
/* the --spd corner colours, kept across renders (ut__keep_arena) */
static const ut__keep_tag keep_corners = { "the SPD corner colours" };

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
static ut_status add_tri(ut__rt *rt, const ut_vec3d w[3], const ut_vec3d *vn, int material,
                         ut_vec3f front, ut_vec3f back)
{
    ut__prim p;
    int k;
    memset(&p, 0, sizeof p);
    for (k = 0; k < 3; k++) {
        if (!finite3(w[k]))
            return UT_OK;
        p.p[k] = w[k];
    }
    p.kind = UT__PRIM_TRI;
    p.xf = -1;
    p.material = material;
    p.front = front;
    p.back = back;
    if (vn) {
        ut_vec3d ng = ut_v3d_cross(ut_v3d_sub(w[1], w[0]), ut_v3d_sub(w[2], w[0]));
        ut_vec3d avg = ut_v3d_add(ut_v3d_add(vn[0], vn[1]), vn[2]);
        p.has_n = 1;
        for (k = 0; k < 3; k++)
            p.n[k] = ut_v3f_from_d(vn[k]);
        p.flip_front = ut_v3d_dot(avg, ng) < 0;
    }
    return push_prim(rt, &p);
}

static ut_status add_object(ut__rt *rt, const ut_scene *sc, const ut__object *o, int tess)
{
    ut_material m = o->material >= 0 ? sc->materials[o->material] : ut_material_default();
    ut_mat4d nm;
    bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
    ut_status st = UT_OK;
    size_t i;
    int k;
    if (o->kind == UT__OBJ_CURVE)
        return UT_OK;                     /* lines: nothing to trace */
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
    if (o->kind == UT__OBJ_PATCHES) {
        ut__tess t;
        if ((st = ut__tess_patches(rt->ctx, &o->patches, tess, &t)) != UT_OK)
            return st;
        for (i = 0; i < t.n_tris && st == UT_OK; i++) {
            ut_vec3d w[3], vn[3];
            for (k = 0; k < 3; k++) {
                w[k] = ut_m4d_apply_point(&o->xf, ut_v3d_from_f(t.pos[3 * i + k]));
                if (t.nrm && have_nm)
                    vn[k] = ut_m4d_apply_vector(&nm, ut_v3d_from_f(t.nrm[3 * i + k]));
            }
            st = add_tri(rt, w, t.nrm && have_nm ? vn : NULL, o->material, m.color, m.color);
        }
        ut__tess_free(&t);
        return st;
    }
    {
        const ut_mesh *me = o->mesh;
        for (i = 0; i < me->n_tris && st == UT_OK; i++) {
            ut_vec3d w[3], vn[3];
            bool has_n = me->nrm_idx != NULL && have_nm;
            for (k = 0; k < 3; k++) {
                uint32_t pi = me->pos_idx[3 * i + k];
                w[k] = ut_m4d_apply_point(&o->xf, ut_v3d_from_f(me->positions[pi]));
                if (has_n) {
                    uint32_t ni = me->nrm_idx[3 * i + k];
                    if (ni == UT_NO_INDEX)
                        has_n = false;
                    else
                        vn[k] = ut_m4d_apply_vector(&nm, ut_v3d_from_f(me->normals[ni]));
                }
            }
            /* a material set on the object wins over per-face colours (as the rasterizer) */
            if (me->front && o->material < 0)
                st = add_tri(rt, w, has_n ? vn : NULL, o->material, me->front[i],
                             me->back ? me->back[i] : me->front[i]);
            else
                st = add_tri(rt, w, has_n ? vn : NULL, o->material, m.color, m.color);
        }
    }
    return st;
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
            lo = ut_v3d(fmin(lo.x, p->p[k].x), fmin(lo.y, p->p[k].y), fmin(lo.z, p->p[k].z));
            hi = ut_v3d(fmax(hi.x, p->p[k].x), fmax(hi.y, p->p[k].y), fmax(hi.z, p->p[k].z));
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
    ut__free(rt->ctx, rt->nodes);
    ut__free(rt->ctx, rt->order);
    ut__free(rt->ctx, rt->leaf);
    ut__free(rt->ctx, rt->leaf_f);
    ut__free(rt->ctx, rt->bvh4_mem);
    ut__free(rt->ctx, rt->grid.start);
    ut__free(rt->ctx, rt->grid.refs);
    memset(rt, 0, sizeof *rt);
}

ut_status ut__rt_build(ut_context *ctx, const ut_scene *sc, int tess, ut_accel accel,
                       ut__rt *rt)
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
        st = ut__bvh_build(rt);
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

/* ---- shading ---- */

typedef struct worker {
    ut__tctx   tc;
    ut__rcount cnt;
    uint32_t  *vis;               /* the lights a shadow ray reached (n_lights) */
    size_t     eye, eye_hit, reflect, refract, shadow;
    char       pad[64];           /* keeps the next worker's tc off this one's counters */
} worker;

typedef struct job {
    const ut__rt   *rt;
    const ut_scene *sc;
    const ut__ray_desc *d;
    ut_image       *img;
    worker         *w;
    const ut_light *lights;       /* the scene's, or the headlight */
    size_t          n_lights;
    ut__lightenv    env;          /* the same lights and the materials as records */
    ut_vec3d        bg;
    ut_vec3d        from, fwd, right, up;
    double          tan_h, aspect, half_h;   /* perspective: tan(fov/2); ortho: height/2 */
    bool            ortho;
    double          hither, yon;
    int             tiles_x;
    float          *corners;      /* --spd: (W+1) x (H+1) RGB */
    float          *pix;          /* tent filters: the box-resolved W x H RGBA, or NULL */
} job;

static void shade(const job *jb, worker *w, const ut__ray *r, int depth, double weight,
                  double out[3]);

static void spawn(const job *jb, worker *w, ut_vec3d p, ut_vec3d side, double scale,
                  ut_vec3d dir, int depth, double weight, double out[3])
{
    ut__ray s;
    s.o = ut__offset(p, side, scale);
    s.d = dir;
    s.tmin = 0;
    s.tmax = HUGE_VAL;
    ut__ray_setup(&s);
    shade(jb, w, &s, depth, weight, out);
}

/* Whitted: I = Ia ka C + sum over lights reached (N.L > 0, shadow ray unblocked) of
 * Il (kd C N.L + ks (N.H)^shine) [src/shade/phong.h] + ks I(reflected) + T I(refracted). */
static void shade(const job *jb, worker *w, const ut__ray *r, int depth, double weight,
                  double out[3])
{
    const ut__rt *rt = jb->rt;
    const ut__prim *pr;
    const double *m;
    ut__hit h;
    ut_vec3d p, ng, ns, dn, nf, nsf, V;
    ut_vec3f C;
    float col[4];
    double kr, kt;
    bool entering;
    size_t i, nv = 0;
    h.t = r->tmax;
    h.prim = UINT32_MAX;
    if (!ut__rt_closest(&w->tc, r, &h)) {
        out[0] = jb->bg.x;
        out[1] = jb->bg.y;
        out[2] = jb->bg.z;
        return;
    }
    if (depth == 1)
        w->eye_hit++;
    pr = &rt->prims[h.prim];
    ut__prim_surface(rt, r, &h, &p, &ng, &ns);
    dn = ut_v3d_normalize(r->d);
    entering = ut_v3d_dot(dn, ng) < 0;
    nf = entering ? ng : ut_v3d_scale(ng, -1);        /* faces the incoming ray */
    nsf = entering ? ns : ut_v3d_scale(ns, -1);
    V = ut_v3d_scale(dn, -1);
    m = ut__lightenv_material(&jb->env, pr->material);
    C = entering ? pr->front : pr->back;
    for (i = 0; i < jb->n_lights; i++) {
        const ut_light *l = &jb->lights[i];
        ut__ray s;
        ut_vec3d L = l->kind == UT_LIGHT_KIND_DIRECTIONAL ? ut_v3d_scale(l->direction, -1)
                                                     : ut_v3d_sub(l->position, p);
        if (!(ut_v3d_dot(nsf, L) > 0))    /* facing away: no shadow ray (SPD rule 10) */
            continue;
        s.o = ut__offset(p, ut_v3d_dot(L, nf) >= 0 ? nf : ut_v3d_scale(nf, -1), pr->scale);
        if (l->kind == UT_LIGHT_KIND_DIRECTIONAL) {
            s.d = ut_v3d_normalize(L);
            s.tmax = HUGE_VAL;
        } else {
            s.d = ut_v3d_sub(l->position, s.o);     /* the light at t = 1 */
            s.tmax = 1;
        }
        s.tmin = 0;
        ut__ray_setup(&s);
        w->shadow++;
        if (!ut__rt_any(&w->tc, &s))
            w->vis[nv++] = (uint32_t)i;
    }
    /* the local light of the lights reached (phong.h), a float colour */
    ut__light_eval_some(&jb->env, m, C, p, nsf, V, w->vis, nv, col);
    out[0] = col[0];
    out[1] = col[1];
    out[2] = col[2];
    if (depth >= jb->d->depth)
        return;
    kr = m[UT_MT_KS];
    kt = m[UT_MT_TRANSMIT];
    if (kt > 0) {
        double eta = entering ? 1.0 / m[UT_MT_IOR] : m[UT_MT_IOR];
        ut_vec3d tdir;
        if (!ut__transmit_dir(dn, nsf, nf, eta, &tdir)) {  /* total internal reflection */
            kr += kt;
            kt = 0;
        } else if (jb->d->spd || weight * kt >= UT__RAY_CUTOFF) {
            double c3[3];
            w->refract++;
            spawn(jb, w, p, ut_v3d_scale(nf, -1), pr->scale, tdir, depth + 1, weight * kt, c3);
            for (i = 0; i < 3; i++)
                out[i] += kt * c3[i];
        }
    }
    /* SPD rule 8: rays hitting reflective or transmitting surfaces spawn reflection rays,
     * so under --spd a transmitter with Ks = 0 spawns one too (of weight 0) */
    if ((kr > 0 && (jb->d->spd || weight * kr >= UT__RAY_CUTOFF)) ||
        (jb->d->spd && m[UT_MT_TRANSMIT] > 0)) {
        double c3[3];
        w->reflect++;
        spawn(jb, w, p, nf, pr->scale, ut__reflect_dir(dn, nsf, nf), depth + 1, weight * kr,
              c3);
        for (i = 0; i < 3; i++)
            out[i] += kr * c3[i];
    }
}

/* The eye ray through raster point (x, y) (row 0 at the top), as the rasterizer's camera. */
static void eye_ray(const job *jb, double x, double y, ut__ray *r)
{
    double nx = 2 * x / jb->d->width - 1, ny = 1 - 2 * y / jb->d->height;
    if (jb->ortho) {
        r->o = ut_v3d_add(jb->from, ut_v3d_add(ut_v3d_scale(jb->right, nx * jb->half_h *
                                                                        jb->aspect),
                                               ut_v3d_scale(jb->up, ny * jb->half_h)));
        r->d = jb->fwd;
        r->tmin = jb->hither;
        r->tmax = jb->yon;
    } else {
        ut_vec3d d = ut_v3d_add(jb->fwd,
                                ut_v3d_add(ut_v3d_scale(jb->right, nx * jb->tan_h * jb->aspect),
                                           ut_v3d_scale(jb->up, ny * jb->tan_h)));
        double len = ut_v3d_length(d);
        r->o = jb->from;
        r->d = ut_v3d_scale(d, 1 / len);
        r->tmin = jb->hither * len;      /* view depth = t / len along the unit ray */
        r->tmax = jb->yon * len;
    }
    ut__ray_setup(r);
}

static void sample(const job *jb, worker *w, double x, double y, double c[3])
{
    ut__ray r;
    eye_ray(jb, x, y, &r);
    w->eye++;
    shade(jb, w, &r, 1, 1.0, c);
}

static void store_pixel(ut_image *img, int x, int y, const float v[4])
{
    int k;
    if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
        memcpy(img->data + (size_t)y * img->stride + (size_t)x * 16, v, 4 * sizeof *v);
    } else {
        uint8_t *d = img->data + (size_t)y * img->stride + (size_t)x * 4;
        for (k = 0; k < 4; k++)
            d[k] = ut__unorm8(v[k]);
    }
}

/* The box-resolved colour of pixel (x, y): into the image, or into jb->pix for the tent. */
static void put_pixel(const job *jb, int x, int y, const double c[3])
{
    float v[4];
    v[0] = (float)c[0];
    v[1] = (float)c[1];
    v[2] = (float)c[2];
    v[3] = 1;
    if (jb->pix)
        memcpy(jb->pix + 4 * ((size_t)y * jb->d->width + x), v, sizeof v);
    else
        store_pixel(jb->img, x, y, v);
}

static void tile_task(void *user, size_t i, int wi)
{
    const job *jb = user;
    worker *w = &jb->w[wi];
    int tx = (int)(i % (size_t)jb->tiles_x) * TILE, ty = (int)(i / (size_t)jb->tiles_x) * TILE;
    int ss = jb->d->ss, x, y, a, b;
    for (y = ty; y < ty + TILE && y < jb->d->height; y++)
        for (x = tx; x < tx + TILE && x < jb->d->width; x++) {
            double acc[3] = { 0, 0, 0 }, c[3];
            for (b = 0; b < ss; b++)
                for (a = 0; a < ss; a++) {
                    sample(jb, w, ut__subsample(x, a, ss), ut__subsample(y, b, ss), c);
                    ut__acc3(acc, c);
                }
            ut__div3(acc, ss * ss);
            put_pixel(jb, x, y, acc);
        }
}

/* --spd: tiles of pixel corners (W + 1) x (H + 1), each corner traced once. */
static void corner_task(void *user, size_t i, int wi)
{
    const job *jb = user;
    worker *w = &jb->w[wi];
    int W1 = jb->d->width + 1, H1 = jb->d->height + 1;
    int tx = (int)(i % (size_t)jb->tiles_x) * TILE, ty = (int)(i / (size_t)jb->tiles_x) * TILE;
    int x, y;
    for (y = ty; y < ty + TILE && y < H1; y++)
        for (x = tx; x < tx + TILE && x < W1; x++) {
            double c[3];
            float *d = jb->corners + 3 * ((size_t)y * W1 + x);
            sample(jb, w, x, y, c);
            d[0] = (float)c[0];
            d[1] = (float)c[1];
            d[2] = (float)c[2];
        }
}

/* The image from colours traced elsewhere (the OpenCL engine), as tile_task / corner_task
 * and the passes after them would store them: rgb holds W x H box-resolved pixels or, under
 * --spd, (W + 1) x (H + 1) corners, each already rounded to float. */
ut_status ut__ray_finish(ut_context *ctx, const ut__ray_desc *d, const float *rgb,
                         ut_image *img)
{
    job jb;
    ut_status st = UT_OK;
    int x, y, k, W1 = d->width + 1;
    memset(&jb, 0, sizeof jb);
    jb.d = d;
    jb.img = img;
    if (d->filter != UT__FILTER_BOX) {
        size_t n = (size_t)d->width * (size_t)d->height * 4;
        if (!(jb.pix = ut__calloc(ctx, n, sizeof *jb.pix)))
            return ut__nomem(ctx, "the tent filter's image");
    }
    for (y = 0; y < d->height; y++)
        for (x = 0; x < d->width; x++) {
            double c[3];
            if (d->spd) {
                const float *a = rgb + 3 * ((size_t)y * W1 + x), *b = a + 3 * W1;
                for (k = 0; k < 3; k++)
                    c[k] = 0.25 * ((double)a[k] + a[k + 3] + b[k] + b[k + 3]);
            } else {
                const float *a = rgb + 3 * ((size_t)y * d->width + x);
                for (k = 0; k < 3; k++)
                    c[k] = a[k];
            }
            put_pixel(&jb, x, y, c);
        }
    if (jb.pix) {
        st = ut__resolve_tent(ctx, d->width, d->height,
                              d->filter,
                              jb.pix);
        for (y = 0; st == UT_OK && y < d->height; y++)
            for (x = 0; x < d->width; x++)
                store_pixel(img, x, y, jb.pix + 4 * ((size_t)y * d->width + x));
    }
    ut__free(ctx, jb.pix);
    return st;
}

static void tile_progress(void *user, size_t done, size_t n)
{
    const ut__ray_desc *d = user;
    d->progress.fn(d->progress.user, 0.1 + 0.9 * (double)done / (double)n);
}

ut_status ut__rview_setup(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                          ut__rview *v)
{
    ut_camera cam;
    ut_status st;
    memset(v, 0, sizeof *v);
    if ((st = ut_scene_view(sc, d->view, (double)d->width / d->height, &cam)) != UT_OK)
        return st;
    v->from = cam.from;
    v->fwd = ut_v3d_normalize(ut_v3d_sub(cam.at, cam.from));
    v->right = ut_v3d_normalize(ut_v3d_cross(v->fwd, cam.up));
    if (v->right.x == 0 && v->right.y == 0 && v->right.z == 0)
        return ut__fail(ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to the "
                        "view direction");
    v->up = ut_v3d_cross(v->right, v->fwd);
    v->ortho = cam.projection == UT_PROJECTION_ORTHO;
    v->tan_h = tan(cam.fov_deg * 3.14159265358979323846 / 360);
    v->half_h = cam.ortho_height / 2;
    v->aspect = (double)d->width / d->height;
    v->hither = cam.hither;
    v->yon = cam.yon > cam.hither ? cam.yon : HUGE_VAL;
    v->bg = sc->has_background ? ut_v3d_from_f(sc->background)
                               : ut_v3d(20 / 255.0, 92 / 255.0, 192 / 255.0);
    v->ambient = sc->ambient;
    if (sc->n_lights) {
        v->lights = sc->lights;
        v->n_lights = sc->n_lights;
    } else {                    /* as the rasterizer: a white headlight along the view */
        memset(&v->head, 0, sizeof v->head);
        v->head.kind = UT_LIGHT_KIND_DIRECTIONAL;
        v->head.direction = v->fwd;
        v->head.color.x = v->head.color.y = v->head.color.z = 1;
        v->lights = &v->head;
        v->n_lights = 1;
    }
    return UT_OK;
}

void ut__rview_free(ut_context *ctx, ut__rview *v)
{
    (void)ctx;
    memset(v, 0, sizeof *v);
}

/* The workers' scratch: the lights a shadow ray reached and, for the grid, the mailboxes;
 * *scratch grows by their bytes. */
static ut_status workers(ut_context *ctx, job *jb, const ut__rt *rt, int threads,
                         size_t *scratch)
{
    int k;
    if (!(jb->w = ut__calloc(ctx, (size_t)threads, sizeof *jb->w)))
        return ut__nomem(ctx, "ray workers");
    for (k = 0; k < threads; k++) {
        worker *w = &jb->w[k];
        w->tc.rt = rt;
        w->tc.cnt = &w->cnt;
        w->vis = ut__calloc(ctx, jb->n_lights, sizeof *w->vis);
        if (jb->d->accel == UT_ACCEL_GRID)
            w->tc.mail = ut__calloc(ctx, rt->n_prims ? rt->n_prims : 1, sizeof *w->tc.mail);
        if (!w->vis || (jb->d->accel == UT_ACCEL_GRID && !w->tc.mail))
            return ut__nomem(ctx, "ray worker scratch");
        *scratch += jb->n_lights * sizeof *w->vis +
                    (jb->d->accel == UT_ACCEL_GRID ? rt->n_prims * sizeof *w->tc.mail : 0);
    }
    return UT_OK;
}

/* The workers' counters summed, and the scene's and the accelerator's figures. */
static void count(const job *jb, const ut__rt *rt, int threads, ut_ray_stats *stats)
{
    const ut__ray_desc *d = jb->d;
    size_t i;
    int k;
    for (k = 0; k < threads; k++) {
        const worker *w = &jb->w[k];
        stats->eye += w->eye;
        stats->eye_hit += w->eye_hit;
        stats->reflect += w->reflect;
        stats->refract += w->refract;
        stats->shadow += w->shadow;
        stats->tests_triangle += w->cnt.tests[UT__PRIM_TRI];
        stats->tests_sphere += w->cnt.tests[UT__PRIM_SPHERE];
        stats->tests_cone += w->cnt.tests[UT__PRIM_CONE];
        stats->tests_quadric += w->cnt.tests[UT__PRIM_QUADRIC];
        stats->node_tests += w->cnt.node_tests;
    }
    for (i = 0; i < rt->n_prims; i++)
        stats->triangles += rt->prims[i].kind == UT__PRIM_TRI;
    stats->primitives = rt->n_prims;
    stats->nodes = d->accel == UT_ACCEL_BVH    ? ut__bvh_size(rt)
                   : d->accel == UT_ACCEL_GRID ? (size_t)rt->grid.n[0] * rt->grid.n[1] *
                                                     rt->grid.n[2]
                                               : 0;
    stats->accel_bytes = rt->accel_bytes;
    stats->build_ms = rt->build_ms;
}

ut_status ut__render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                         ut_image *img, ut_ray_stats *stats, ut__report *rep)
{
    ut__rt rt;
    job jb;
    ut__rview v;
    ut_status st;
    double t0 = ut__now_ms(), t1;
    int threads = d->threads, k;
    size_t n_tiles, scratch = 0;
    int tess = d->tess ? d->tess : 16;
    memset(&jb, 0, sizeof jb);
    memset(&rt, 0, sizeof rt);
    if ((st = ut__rview_setup(ctx, sc, d, &v)) != UT_OK)
        return st;
    jb.from = v.from;
    jb.fwd = v.fwd;
    jb.right = v.right;
    jb.up = v.up;
    jb.ortho = v.ortho;
    jb.tan_h = v.tan_h;
    jb.half_h = v.half_h;
    jb.aspect = v.aspect;
    jb.hither = v.hither;
    jb.yon = v.yon;
    jb.d = d;
    jb.sc = sc;
    jb.img = img;
    jb.bg = v.bg;
    jb.lights = v.lights;
    jb.n_lights = v.n_lights;
    if ((st = ut__lightenv_init(ctx, &jb.env, v.lights, v.n_lights, sc->materials,
                                sc->n_materials, v.ambient, d->lighting)) != UT_OK ||
        (st = ut__rt_build(ctx, sc, tess, d->accel, &rt)) != UT_OK)
        goto done;
    jb.rt = &rt;
    if ((st = workers(ctx, &jb, &rt, threads, &scratch)) != UT_OK)
        goto done;
    if (d->filter != UT__FILTER_BOX) {
        size_t n = (size_t)d->width * (size_t)d->height * 4;
        if (!(jb.pix = ut__calloc(ctx, n, sizeof *jb.pix))) {
            st = ut__nomem(ctx, "the tent filter's image");
            goto done;
        }
        scratch += 2 * n * sizeof *jb.pix;
    }
    if (d->spd) {
        /* kept across renders (ut__keep_arena): every corner is written before it is read */
        size_t n = (size_t)(d->width + 1) * (size_t)(d->height + 1) * 3;
        if (n > (size_t)-1 / sizeof *jb.corners ||
            !(jb.corners = ut__keep_arena(ctx, &keep_corners, n * sizeof *jb.corners))) {
            st = ut__nomem(ctx, "the SPD corner colours");
            goto done;
        }
        scratch += n * sizeof *jb.corners;
        jb.tiles_x = (d->width + 1 + TILE - 1) / TILE;
        n_tiles = (size_t)jb.tiles_x * (size_t)((d->height + 1 + TILE - 1) / TILE);
    } else {
        jb.tiles_x = (d->width + TILE - 1) / TILE;
        n_tiles = (size_t)jb.tiles_x * (size_t)((d->height + TILE - 1) / TILE);
    }
    t1 = ut__now_ms();
    rep->setup_ms = t1 - t0;
    if (d->progress.fn)
        d->progress.fn(d->progress.user, 0.1);
    st = ut__parallel_for_progress(ctx, threads, n_tiles, d->spd ? corner_task : tile_task, &jb,
                                   d->progress.fn ? tile_progress : NULL, (void *)d);
    if (st == UT_OK && d->spd) {   /* each pixel: the mean of its four corners */
        int x, y, W1 = d->width + 1;
        for (y = 0; y < d->height; y++)
            for (x = 0; x < d->width; x++) {
                const float *a = jb.corners + 3 * ((size_t)y * W1 + x), *b = a + 3 * W1;
                double c[3];
                for (k = 0; k < 3; k++)
                    c[k] = 0.25 * ((double)a[k] + a[k + 3] + b[k] + b[k + 3]);
                put_pixel(&jb, x, y, c);
            }
    }
    if (st == UT_OK && jb.pix) {   /* the tent over the box-resolved pixels, as the raster */
        int x, y;
        st = ut__resolve_tent(ctx, d->width, d->height,
                              d->filter,
                              jb.pix);
        for (y = 0; st == UT_OK && y < d->height; y++)
            for (x = 0; x < d->width; x++)
                store_pixel(img, x, y, jb.pix + 4 * ((size_t)y * d->width + x));
    }
    rep->render_ms = ut__now_ms() - t1;
    count(&jb, &rt, threads, stats);
    rep->bytes_allocated = rt.cap_prims * sizeof *rt.prims + rt.n_prims * sizeof *rt.box +
                             rt.cap_xfs * sizeof *rt.xfs + rt.accel_bytes + scratch +
                             (size_t)threads * sizeof *jb.w;
done:
    if (jb.w)
        for (k = 0; k < threads; k++) {
            ut__free(ctx, jb.w[k].vis);
            ut__free(ctx, jb.w[k].tc.mail);
        }
    ut__lightenv_free(ctx, &jb.env);
    ut__free(ctx, jb.w);
    ut__free(ctx, jb.pix);
    ut__rview_free(ctx, &v);
    ut__rt_free(&rt);
    return st;
}
