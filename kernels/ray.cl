/* kernels/ray.cl: the Whitted ray tracer on OpenCL (docs/opencl.md, "Ray kernels").  An item
 * is one pixel (ss x ss samples at sub-pixel centres, box mean) or, under --spd, one pixel
 * corner: one per work-item (ut_k_ray_trace), or on CPU devices blocks of them taken from a
 * counter by one work-item per compute unit (ut_k_ray_trace_blocks).  Double precision
 * throughout, no contraction; the primitive tests, hit points, normals, offsets and slab
 * tests are src/ray/isect.h's and the lighting src/shade/phong.h's, the code the C tracer
 * runs, and the walks keep bvh.c's and trace.c's order of operations, so a hit, a normal
 * and a colour equal the C tracer's (up to pow()'s ulps where a specular exponent is
 * not a whole number).  Shade()'s recursion becomes a loop over an explicit stack of pending
 * rays, each with its depth and its weight (the product of the Ks / T factors above it), and
 * the colour is accumulated as weight x local light, which only reorders additions.  The
 * data layout and the arguments are src/cl/ray_abi.h's. */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF
#include "../src/core/clc.h"
#include "../src/shade/phong.h"
#include "../src/ray/isect.h"
#include "../src/cl/ray_abi.h"


typedef struct scene {
    __global const int    *pi;
    __global const double *pd;
    __global const float  *node_d;  /* root box, quad boxes: the C BVH's floats */
    __global const uint   *node_u;
    __global const double *leaf;    /* per leaf slot: prim, kind, 0, triangle corners */
    __global const double *quads;
    __global const double *xfs;
    __global const double *mats;
    __global const double *lights;
    __global const double *view;
    __global const int    *cfg;
    uint                  *occ;     /* the shadow cache: per light below UT_RY_OCC, the
                                     * primitive that last blocked a shadow ray towards it
                                     * (0xffffffff: none), when cfg's shadow cache is on */
} scene;

typedef ut__hit hit;

typedef ut__ray ray;

static double3 load3(__global const double *p) { return ut__v3_load(p); }

/* the ray in object space for transform xf (its inverse), or as it is (xf < 0) */
static void to_object(const scene *sc, int xf, const ray *r, double3 *o, double3 *d)
{
    if (xf < 0) {
        *o = r->o;
        *d = r->d;
        return;
    }
    *o = ut__m4_point_rows(sc->xfs + (size_t)xf * UT_RY_XF_N + 16, r->o);
    *d = ut__m4_vector_rows(sc->xfs + (size_t)xf * UT_RY_XF_N + 16, r->d);
}

/* prim.c's prim_roots and ut__prim_hit's triangle case */
static int prim_roots(const scene *sc, uint *cnt, uint i, const ray *r, double tmax,
                      double t[2], double b[3])
{
    __global const int *pi = sc->pi + (size_t)i * UT_RY_PI_N;
    __global const double *pd = sc->pd + (size_t)i * UT_RY_PD_N;
    int kind = pi[UT_RY_PI_KIND];
    double3 o, d;
    cnt[UT_RY_K_TESTS + kind]++;
    if (kind == UT__PRIM_TRI)
        return ut__tri_test(pd + UT_RY_PD_P, pd + UT_RY_PD_P + 3, pd + UT_RY_PD_P + 6, r, tmax,
                            t, b) ? 1 : 0;
    to_object(sc, pi[UT_RY_PI_XF], r, &o, &d);
    if (kind == UT__PRIM_SPHERE)
        return ut__keep_in(r->tmin, tmax, t,
                           ut__sphere_roots(o, d, load3(pd + UT_RY_PD_P), pd[UT_RY_PD_R0], t));
    if (kind == UT__PRIM_QUADRIC)
        return ut__quadric_box_roots(sc->quads + (size_t)pi[UT_RY_PI_QUAD] * 10,
                                     load3(pd + UT_RY_PD_P), load3(pd + UT_RY_PD_P + 3), o, d,
                                     r->tmin, tmax, t);
    return ut__keep_in(r->tmin, tmax, t,
                       ut__cone_roots(load3(pd + UT_RY_PD_P), load3(pd + UT_RY_PD_P + 3),
                                      pd[UT_RY_PD_R0], pd[UT_RY_PD_R1], o, d, t, true));
}

static bool prim_hit(const scene *sc, uint *cnt, uint i, const ray *r, hit *h)
{
    double t[2], b[3] = { 0, 0, 0 };
    int n = prim_roots(sc, cnt, i, r, h->t, t, b);
    return n > 0 && ut__hit_update(h, t[0], i, b);
}

static bool prim_any(const scene *sc, uint *cnt, uint i, const ray *r)
{
    double t[2], b[3];
    int n = prim_roots(sc, cnt, i, r, r->tmax, t, b), k;
    for (k = 0; k < n; k++)
        if (t[k] < r->tmax)
            return true;
    return false;
}

/* prim_hit / prim_any of a leaf slot: triangles straight from the slot's own copy of
 * their corners (laid out as in pd, at UT_RY_PD_P), the other kinds through the primitive */
static bool leaf_hit(const scene *sc, uint *cnt, __global const double *lp, const ray *r,
                     hit *h)
{
    uint i = (uint)lp[0];
    double t, b[3];
    int kind = (int)lp[1];
    if (kind == UT_RY_LEAF_SPHERE) {   /* prim_roots' sphere case, the ray in world space */
        double ts[2], zero[3] = { 0, 0, 0 };
        int n;
        cnt[UT_RY_K_TESTS + UT__PRIM_SPHERE]++;
        n = ut__keep_in(r->tmin, h->t, ts,
                        ut__sphere_roots(r->o, r->d, load3(lp + UT_RY_PD_P), lp[2], ts));
        return n > 0 && ut__hit_update(h, ts[0], i, zero);
    }
    if (kind != UT__PRIM_TRI)
        return prim_hit(sc, cnt, i, r, h);
    cnt[UT_RY_K_TESTS + UT__PRIM_TRI]++;
    return ut__tri_test(lp + UT_RY_PD_P, lp + UT_RY_PD_P + 3, lp + UT_RY_PD_P + 6, r, h->t, &t,
                        b) && ut__hit_update(h, t, i, b);
}

static bool leaf_any(const scene *sc, uint *cnt, __global const double *lp, const ray *r)
{
    double t, b[3];
    int kind = (int)lp[1];
    if (kind == UT_RY_LEAF_SPHERE) {
        double ts[2];
        int n, k;
        cnt[UT_RY_K_TESTS + UT__PRIM_SPHERE]++;
        n = ut__keep_in(r->tmin, r->tmax, ts,
                        ut__sphere_roots(r->o, r->d, load3(lp + UT_RY_PD_P), lp[2], ts));
        for (k = 0; k < n; k++)
            if (ts[k] < r->tmax)
                return true;
        return false;
    }
    if (kind != UT__PRIM_TRI)
        return prim_any(sc, cnt, (uint)lp[0], r);
    cnt[UT_RY_K_TESTS + UT__PRIM_TRI]++;
    return ut__tri_test(lp + UT_RY_PD_P, lp + UT_RY_PD_P + 3, lp + UT_RY_PD_P + 6, r, r->tmax,
                        &t, b) && t < r->tmax;
}

/* leaf_any, and the blocking primitive into *who when it is hit */
static bool leaf_any_who(const scene *sc, uint *cnt, __global const double *lp, const ray *r,
                         uint *who)
{
    if (!leaf_any(sc, cnt, lp, r))
        return false;
    *who = (uint)lp[0];
    return true;
}

/* ut__slab (src/ray/isect.h) for the four children of a quad at once (bvh.c's slab4): the
 * same per-lane operations in the same order (FP_CONTRACT is off), as double4 lanes.  t
 * gets each child's entry distance, HUGE_VAL where ut__slab would give it: a miss, or an
 * entry of +inf (an unused slot's empty box). */
static double4 slab_quad(__global const float *q, const ray *r, double tmax)
{
    double4 ox = (double4)(r->o.x), oy = (double4)(r->o.y), oz = (double4)(r->o.z);
    double4 ix = (double4)(r->inv[0]), iy = (double4)(r->inv[1]), iz = (double4)(r->inv[2]);
    double4 nx = (convert_double4(vload4(r->nk[0], q)) - ox) * ix;
    double4 fx = (convert_double4(vload4(r->fk[0], q)) - ox) * ix;
    double4 ny = (convert_double4(vload4(r->nk[1], q)) - oy) * iy;
    double4 fy = (convert_double4(vload4(r->fk[1], q)) - oy) * iy;
    double4 nz = (convert_double4(vload4(r->nk[2], q)) - oz) * iz;
    double4 fz = (convert_double4(vload4(r->fk[2], q)) - oz) * iz;
    double4 tn = (double4)(r->tmin), m = (double4)(HUGE_VAL), tf;
    /* select(b, a, c): a where c, else b: a > tn ? a : tn, and NaN loses */
    tn = select(tn, nx, nx > tn);
    tn = select(tn, ny, ny > tn);
    tn = select(tn, nz, nz > tn);
    m = select(m, fx, fx < m);
    m = select(m, fy, fy < m);
    m = select(m, fz, fz < m);
    m *= 1 + 4 * DBL_EPSILON;
    tf = select((double4)(tmax), m, m < tmax);
    return select((double4)(HUGE_VAL), tn, tn <= tf);
}

/* The 4-wide BVH of bvh.c (ut__bvh_quad): node_d holds the root's box, then 24 floats per
 * quad; node_u the root's leaf start and count (0 0: quad 0), then per quad ref[4] and
 * count[4] (UT__QUAD_EMPTY: an unused slot; unused slots come last). */
#define QD(sc, q) ((sc)->node_d + UT_RY_NODE_D((size_t)(q)))
#define QU(sc, q) ((sc)->node_u + UT_RY_NODE_U((size_t)(q)))
/* the children a quad has: slots 0 and 1, then up to the first unused one */
#define QUAD_CHILDREN(qu) (2 + ((qu)[6] != UT__QUAD_EMPTY) + ((qu)[7] != UT__QUAD_EMPTY))

/* Quad q's box tests, counted once per child it has: *t4 gets each child's entry distance
 * (HUGE_VAL where it is not entered), *qu the quad's ref[4], count[4]; returns the entered
 * children as a mask, bit c for child c (bvh.c's slab4). */
static int quad_mask(const scene *sc, uint *cnt, uint q, const ray *r, double tmax,
                     double4 *t4, __global const uint **qu)
{
    long4 in;
    *qu = QU(sc, q);
    *t4 = slab_quad(QD(sc, q), r, tmax);
    cnt[UT_RY_K_NODES] += (uint)QUAD_CHILDREN(*qu);
    in = *t4 != (double4)(HUGE_VAL);           /* -1 per entered lane */
    return (int)(in.s0 & 1) | (int)(in.s1 & 2) | (int)(in.s2 & 4) | (int)(in.s3 & 8);
}

/* Both walks' start: false when there is no tree or the ray misses the root box before
 * tmax; else the root's ref and count (a leaf when count > 0), its box test counted */
static bool bvh_root(const scene *sc, uint *cnt, const ray *r, double tmax, uint *ref,
                     uint *count)
{
    if (sc->cfg[UT_RY_C_NNODES] == 0)
        return false;
    cnt[UT_RY_K_NODES]++;
    if (ut__slab(sc->node_d, 1, r, tmax) == HUGE_VAL)
        return false;
    *ref = sc->node_u[0];
    *count = sc->node_u[1];
    return true;
}

/* ut__bvh_closest: of a quad's children entered, the nearest (ties: the lower slot) is gone
 * on into and the others wait, farthest deepest; a node is pruned only when entered beyond
 * the best t.  As in bvh.c, a switch on the mask: each case names its children as
 * constants, so the next node's address does not wait on the order of the slab tests
 * (3 % faster on the SPD scenes than a loop over the children). */
static bool bvh_closest(const scene *sc, uint *cnt, const ray *r, hit *h)
{
    uint sref[UT__BVH_STACK], scount[UT__BVH_STACK];
    double near[UT__BVH_STACK];
    uint ref, count;
    int sp = 0;
    bool any = false;
    if (!bvh_root(sc, cnt, r, h->t, &ref, &count))
        return false;
    for (;;) {
        if (count) {
            uint i;
            for (i = 0; i < count; i++)
                any |= leaf_hit(sc, cnt, sc->leaf + (size_t)(ref + i) * UT_RY_LEAF_N, r, h);
        } else {
            double4 t4;
            double t[4];
            __global const uint *qu;
            int mask = quad_mask(sc, cnt, ref, r, h->t, &t4, &qu);
            if (sp + 3 > UT__BVH_STACK)              /* cannot happen (the build's depth bound) */
                return any;
            vstore4(t4, 0, t);
#define TAKE(c) do { ref = qu[c]; count = qu[4 + (c)]; } while (0)
#define WAIT(c) do { sref[sp] = qu[c]; scount[sp] = qu[4 + (c)]; near[sp++] = t[c]; } while (0)
#define TWO(a, b) do { if (t[a] <= t[b]) { WAIT(b); TAKE(a); } else { WAIT(a); TAKE(b); } \
                     } while (0)
            UT__QUAD_CLOSEST_SWITCH(mask, t)          /* src/ray/isect.h */
#undef TWO
#undef WAIT
#undef TAKE
        }
        do {
            if (sp == 0)
                return any;
            sp--;
        } while (near[sp] > h->t);
        ref = sref[sp];
        count = scount[sp];
    }
}

/* ut__bvh_any: the lowest slot entered first, the others waiting in slot order; the
 * blocking primitive into *who */
static bool bvh_any(const scene *sc, uint *cnt, const ray *r, uint *who)
{
    uint sref[UT__BVH_STACK], scount[UT__BVH_STACK];
    uint ref, count;
    int sp = 0;
    if (!bvh_root(sc, cnt, r, r->tmax, &ref, &count))
        return false;
    for (;;) {
        if (count) {
            uint i;
            for (i = 0; i < count; i++)
                if (leaf_any_who(sc, cnt, sc->leaf + (size_t)(ref + i) * UT_RY_LEAF_N, r, who))
                    return true;
        } else {
            double4 t4;
            __global const uint *qu;
            int mask = quad_mask(sc, cnt, ref, r, r->tmax, &t4, &qu);
            if (sp + 3 > UT__BVH_STACK)
                return false;
#define TAKE(c) do { ref = qu[c]; count = qu[4 + (c)]; } while (0)
#define WAIT(c) do { sref[sp] = qu[c]; scount[sp++] = qu[4 + (c)]; } while (0)
            UT__QUAD_ANY_SWITCH(mask)
#undef WAIT
#undef TAKE
        }
        if (sp == 0)
            return false;
        sp--;
        ref = sref[sp];
        count = scount[sp];
    }
}

/* trace.c's shadow_test: whether shadow ray s towards light i is blocked, the primitive
 * that last blocked one towards that light in this block of items tested first when the
 * cache is on (the same answer as the BVH's alone; only the tests counted change) */
static bool shadow_blocked(const scene *sc, uint *cnt, int i, const ray *s)
{
    bool cache = sc->cfg[UT_RY_C_SHADOW_CACHE] != 0 && i < UT_RY_OCC;
    uint who = 0xffffffffu;
    if (cache && sc->occ[i] != 0xffffffffu && prim_any(sc, cnt, sc->occ[i], s))
        return true;
    if (!bvh_any(sc, cnt, s, &who))
        return false;
    if (cache)
        sc->occ[i] = who;
    return true;
}

/* An empty shadow cache. */
static void forget_occluders(const scene *sc)
{
    int i;
    for (i = 0; i < UT_RY_OCC; i++)
        sc->occ[i] = 0xffffffffu;
}

/* ut__prim_surface (prim.c) */
static void prim_surface(const scene *sc, const ray *r, const hit *h, double3 *pt, double3 *ng,
                         double3 *ns)
{
    __global const int *pi = sc->pi + (size_t)h->prim * UT_RY_PI_N;
    __global const double *pd = sc->pd + (size_t)h->prim * UT_RY_PD_N;
    double3 p0 = load3(pd + UT_RY_PD_P), p1 = load3(pd + UT_RY_PD_P + 3), o, d, q, n;
    int kind = pi[UT_RY_PI_KIND], xf = pi[UT_RY_PI_XF];
    if (kind == UT__PRIM_TRI) {
        ut__tri_surface(p0, p1, load3(pd + UT_RY_PD_P + 6), pi[UT_RY_PI_FLIP] != 0,
                        pi[UT_RY_PI_HAS_N] != 0, load3(pd + UT_RY_PD_NRM),
                        load3(pd + UT_RY_PD_NRM + 3), load3(pd + UT_RY_PD_NRM + 6), h->b, pt, ng,
                        ns);
        return;
    }
    to_object(sc, xf, r, &o, &d);
    q = ut__v3_add(o, ut__v3_scale(d, h->t));
    if (kind == UT__PRIM_QUADRIC)
        n = ut__quadric_surface(sc->quads + (size_t)pi[UT_RY_PI_QUAD] * 10, d, q);
    else if (kind == UT__PRIM_SPHERE)
        n = ut__sphere_surface(p0, pd[UT_RY_PD_R0], &q);
    else
        n = ut__cone_surface(p0, p1, pd[UT_RY_PD_R0], pd[UT_RY_PD_R1], d, &q);
    if (xf >= 0) {
        __global const double *x = sc->xfs + (size_t)xf * UT_RY_XF_N;
        q = ut__m4_point_rows(x, q);
        n = ut__v3_normalize(ut__m4_vector_t_rows(x + 16, n));
    }
    *pt = q;
    *ng = *ns = n;
}

typedef struct pending {
    double3 o, d;
    double  tmin, tmax, weight;
    int     depth;
} pending;

/* shade() of trace.c for one eye ray, its recursion unrolled through a stack of pending
 * rays; the result is the sum over the ray tree of weight x (local light or background). */
static void trace_tree(const scene *sc, uint *cnt, const ray *eye, double out[3])
{
    __global const double *vw = sc->view;
    pending st[UT__RAY_STACK];
    int sp = 0, model = sc->cfg[UT_RY_C_MODEL], maxd = sc->cfg[UT_RY_C_DEPTH];
    int spd = sc->cfg[UT_RY_C_SPD];
    int nl = sc->cfg[UT_RY_C_NLIGHTS];
    out[0] = out[1] = out[2] = 0;
    st[0].o = eye->o;
    st[0].d = eye->d;
    st[0].tmin = eye->tmin;
    st[0].tmax = eye->tmax;
    st[0].weight = 1.0;
    st[0].depth = 1;
    sp = 1;
    while (sp > 0) {
        pending e = st[--sp];
        ray r;
        hit h;
        double3 p, ng, ns, dn, nf, nsf, C, V;
        __global const int *pi;
        __global const double *pd, *m;
        double rgb[3], kr, kt, scale, wt = e.weight;
        bool entering;
        int i, depth = e.depth;
        r.o = e.o;
        r.d = e.d;
        r.tmin = e.tmin;
        r.tmax = e.tmax;
        ut__ray_setup(&r);
        h.t = r.tmax;
        h.prim = 0xffffffffu;
        if (!bvh_closest(sc, cnt, &r, &h)) {
            out[0] += wt * vw[UT_RY_V_BG];
            out[1] += wt * vw[UT_RY_V_BG + 1];
            out[2] += wt * vw[UT_RY_V_BG + 2];
            continue;
        }
        if (depth == 1)
            cnt[UT_RY_K_EYE_HIT]++;
        pi = sc->pi + (size_t)h.prim * UT_RY_PI_N;
        pd = sc->pd + (size_t)h.prim * UT_RY_PD_N;
        m = sc->mats + (size_t)pi[UT_RY_PI_MAT] * UT_MT_N;
        scale = pd[UT_RY_PD_SCALE];
        prim_surface(sc, &r, &h, &p, &ng, &ns);
        dn = ut__v3_normalize(r.d);
        entering = ut__v3_dot(dn, ng) < 0;
        nf = entering ? ng : ng * -1;
        nsf = entering ? ns : ns * -1;
        C = load3(pd + (entering ? UT_RY_PD_FRONT : UT_RY_PD_BACK));
        V = dn * -1;
        ut__light_ambient(model, vw[UT_RY_V_AMBIENT], m, C, rgb);     /* src/shade/phong.h */
        for (i = 0; i < nl; i++) {
            __global const double *l = sc->lights + (size_t)i * UT_LT_N;
            bool dir = l[UT_LT_KIND] != 0;
            double3 L = dir ? load3(l + UT_LT_DIR) * -1 : load3(l + UT_LT_POS) - p;
            ray s;
            if (!(ut__v3_dot(nsf, L) > 0))        /* facing away: no shadow ray (SPD rule 10) */
                continue;
            s.o = ut__offset(p, ut__v3_dot(L, nf) >= 0 ? nf : nf * -1, scale);
            if (dir) {
                s.d = ut__v3_normalize(L);
                s.tmax = HUGE_VAL;
            } else {
                s.d = load3(l + UT_LT_POS) - s.o;
                s.tmax = 1;
            }
            s.tmin = 0;
            ut__ray_setup(&s);
            cnt[UT_RY_K_SHADOW]++;
            if (!shadow_blocked(sc, cnt, i, &s))
                ut__light_term(l, m, model, C, p, nsf, V, rgb);
        }
        /* light.c returns floats */
        out[0] += wt * (double)(float)rgb[0];
        out[1] += wt * (double)(float)rgb[1];
        out[2] += wt * (double)(float)rgb[2];
        if (depth >= maxd)
            continue;
        kr = m[UT_MT_KS];
        kt = m[UT_MT_TRANSMIT];
        if (kt > 0) {
            double eta = entering ? 1.0 / m[UT_MT_IOR] : m[UT_MT_IOR];
            double3 tdir;
            if (!ut__transmit_dir(dn, nsf, nf, eta, &tdir)) {
                kr += kt;
                kt = 0;
            } else if (spd || wt * kt >= UT__RAY_CUTOFF) {
                cnt[UT_RY_K_REFRACT]++;
                if (sp < UT__RAY_STACK) {
                    st[sp].o = ut__offset(p, nf * -1, scale);
                    st[sp].d = tdir;
                    st[sp].tmin = 0;
                    st[sp].tmax = HUGE_VAL;
                    st[sp].weight = wt * kt;
                    st[sp].depth = depth + 1;
                    sp++;
                }
            }
        }
        if ((kr > 0 && (spd || wt * kr >= UT__RAY_CUTOFF)) || (spd && m[UT_MT_TRANSMIT] > 0)) {
            cnt[UT_RY_K_REFLECT]++;
            if (sp < UT__RAY_STACK) {
                st[sp].o = ut__offset(p, nf, scale);
                st[sp].d = ut__reflect_dir(dn, nsf, nf);
                st[sp].tmin = 0;
                st[sp].tmax = HUGE_VAL;
                st[sp].weight = wt * kr;
                st[sp].depth = depth + 1;
                sp++;
            }
        }
    }
}

/* trace.c's eye_ray: raster point (x, y) of the whole frame, row 0 at the top */
static void eye_ray(const scene *sc, double x, double y, ray *r)
{
    __global const double *v = sc->view;
    double nx = 2 * x / sc->cfg[UT_RY_C_FULL_W] - 1, ny = 1 - 2 * y / sc->cfg[UT_RY_C_FULL_H];
    double3 from = load3(v + UT_RY_V_FROM), fwd = load3(v + UT_RY_V_FWD);
    double3 right = load3(v + UT_RY_V_RIGHT), up = load3(v + UT_RY_V_UP);
    if (sc->cfg[UT_RY_C_ORTHO]) {
        r->o = from + (right * (nx * v[UT_RY_V_HALF_H] * v[UT_RY_V_ASPECT]) +
                       up * (ny * v[UT_RY_V_HALF_H]));
        r->d = fwd;
        r->tmin = v[UT_RY_V_HITHER];
        r->tmax = v[UT_RY_V_YON];
    } else {
        double3 d = fwd + (right * (nx * v[UT_RY_V_TAN_H] * v[UT_RY_V_ASPECT]) +
                           up * (ny * v[UT_RY_V_TAN_H]));
        double len = ut__v3_length(d);
        r->o = from;
        r->d = d * (1 / len);
        r->tmin = v[UT_RY_V_HITHER] * len;
        r->tmax = v[UT_RY_V_YON] * len;
    }
}

/* One item (a pixel, or a corner under --spd; row-major in the image): its colour into rgb
 * (3 floats per item), its rays and tests counted in cnt; its ray positions are the frame's
 * (a region's item at the region's offset), so each ray is the whole frame's. */
static void trace_item(const scene *sc, uint *cnt, int item, __global float *rgb)
{
    int row = sc->cfg[UT_RY_C_ROW], x = item % row + sc->cfg[UT_RY_C_OFF_X];
    int y = item / row + sc->cfg[UT_RY_C_OFF_Y];
    double acc[3] = { 0, 0, 0 }, c[3];
    ray r;
    if (sc->cfg[UT_RY_C_SPD]) {
        eye_ray(sc, x, y, &r);
        cnt[UT_RY_K_EYE]++;
        trace_tree(sc, cnt, &r, acc);
    } else {
        int ss = sc->cfg[UT_RY_C_SS], f = sc->cfg[UT_RY_C_FILTER], a, b;
        int tw = ut__tent_sum(f, ss);
        for (b = 0; b < ss; b++)
            for (a = 0; a < ss; a++) {
                eye_ray(sc, ut__subsample(x, a, ss), ut__subsample(y, b, ss), &r);
                cnt[UT_RY_K_EYE]++;
                trace_tree(sc, cnt, &r, c);
                ut__acc3(acc, c, ut__tent_w(f, ss, b) * ut__tent_w(f, ss, a));
            }
        ut__div3(acc, tw * tw);
    }
    rgb[3 * (size_t)item] = (float)acc[0];
    rgb[3 * (size_t)item + 1] = (float)acc[1];
    rgb[3 * (size_t)item + 2] = (float)acc[2];
}

/* Place i of the tiled walk (UT_RY_TILE_W x UT_RY_TILE_H tiles of UT_RY_BLOCK places, row
 * after row of tiles) as an item (row-major in the grid), or -1 past the grid's edge. */
static int tiled_item(const scene *sc, int i)
{
    int row = sc->cfg[UT_RY_C_ROW], rows = sc->cfg[UT_RY_C_ITEMS] / row;
    int tiles = (row + UT_RY_TILE_W - 1) / UT_RY_TILE_W, t = i / UT_RY_BLOCK;
    int j = i % UT_RY_BLOCK;
    int x = t % tiles * UT_RY_TILE_W + j % UT_RY_TILE_W;
    int y = t / tiles * UT_RY_TILE_H + j / UT_RY_TILE_W;
    return x < row && y < rows ? y * row + x : -1;
}

#define SCENE_INIT(sc)                                                                     \
    do {                                                                                   \
        (sc).pi = pi; (sc).pd = pd; (sc).node_d = node_d; (sc).node_u = node_u;            \
        (sc).leaf = leaf; (sc).quads = quads; (sc).xfs = xfs; (sc).mats = mats;            \
        (sc).lights = lights; (sc).view = view; (sc).cfg = cfg;                            \
    } while (0)

/* Items first .. first + count - 1, one per work-item; counts: UT_RY_K_N sums per work-group, at
 * group (first / local size) + group id; scratch: UT_RY_K_N uints per work-item of the group. */
__kernel void ut_k_ray_trace(UT_RY_TRACE_ARGS(UT_RY_PARAM, UT_RY_COMMA))
{
    scene sc;
    uint cnt[UT_RY_K_N], occ[UT_RY_OCC];
    int gid = (int)get_global_id(0), lid = (int)get_local_id(0), lsz = (int)get_local_size(0);
    int item = first + gid, k;
    SCENE_INIT(sc);
    sc.occ = occ;                         /* a cache per item */
    forget_occluders(&sc);
    for (k = 0; k < UT_RY_K_N; k++)
        cnt[k] = 0;
    if (gid < count && item < cfg[UT_RY_C_ITEMS])
        trace_item(&sc, cnt, item, rgb);
    for (k = 0; k < UT_RY_K_N; k++)
        scratch[lid * UT_RY_K_N + k] = cnt[k];
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid == 0) {
        ulong sum[UT_RY_K_N];
        int i;
        for (k = 0; k < UT_RY_K_N; k++)
            sum[k] = 0;
        for (i = 0; i < lsz; i++)
            for (k = 0; k < UT_RY_K_N; k++)
                sum[k] += scratch[i * UT_RY_K_N + k];
        for (k = 0; k < UT_RY_K_N; k++)
            counts[(size_t)(first / lsz + (int)get_group_id(0)) * UT_RY_K_N + k] = sum[k];
    }
}

/* CPU devices: enqueue `run` of a render, a few work-items (one per compute unit), each
 * taking blocks of `block` places of first .. first + count - 1 (tiled_item: a block is a
 * tile of items) from the shared counter next[run] (0 at the start) until none is left, so
 * the threads finish within a block of each other.  counts: UT_RY_K_N sums per work-item,
 * at slot run * global size + global id. */
__kernel void ut_k_ray_trace_blocks(UT_RY_BLOCKS_ARGS(UT_RY_PARAM, UT_RY_COMMA))
{
    scene sc;
    ulong sum[UT_RY_K_N];
    uint occ[UT_RY_OCC];
    int k, b, n_blocks = (count + block - 1) / block;
    SCENE_INIT(sc);
    sc.occ = occ;
    for (k = 0; k < UT_RY_K_N; k++)
        sum[k] = 0;
    while ((b = atomic_inc(next + run)) < n_blocks) {
        int i0 = first + b * block, i1 = min(i0 + block, first + count), item;
        forget_occluders(&sc);            /* a cache per block: whichever thread takes it */
        for (item = i0; item < i1; item++) {
            uint cnt[UT_RY_K_N];          /* an item's counts, as ut_k_ray_trace's work-items */
            int pos = tiled_item(&sc, item);
            if (pos < 0)
                continue;
            for (k = 0; k < UT_RY_K_N; k++)
                cnt[k] = 0;
            trace_item(&sc, cnt, pos, rgb);
            for (k = 0; k < UT_RY_K_N; k++)
                sum[k] += cnt[k];
        }
    }
    for (k = 0; k < UT_RY_K_N; k++)
        counts[((size_t)run * get_global_size(0) + get_global_id(0)) * UT_RY_K_N + k] = sum[k];
}

/* Test kernel: ut__spow(x[i], n[i]) (src/shade/phong.h) for the host's check against pow(). */
__kernel void ut_ray_pow_test(__global const double *x, __global const double *n,
                              __global double *out)
{
    size_t i = get_global_id(0);
    out[i] = ut__spow(x[i], n[i]);
}
