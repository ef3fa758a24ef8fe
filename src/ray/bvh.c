/* src/ray/bvh.c: bounding volume hierarchy, built top-down with the surface area heuristic
 * over 16 centroid bins per axis (Wald 2007), depth-first node order (left child next to
 * its parent).  Boxes are the primitives' padded boxes (stored in float, rounded outwards:
 * 32-byte nodes), so the slab test (in double, with tfar scaled up by 1 + 4 eps, Ize 2013)
 * never culls a primitive that the exhaustive loop would hit: the same closest hit as
 * --accel none.  Traversal prunes a node only when its entry is strictly beyond the best
 * t, so ties (resolved by primitive index) are seen.  The binary tree is then collapsed
 * into a 4-wide one, rt->bvh4 (four children's boxes in two cache lines, their slab tests
 * in SSE2 lanes where available, the scalar test's operations), which traversal reads with
 * rt->leaf or rt->leaf_f (triangles' corners in leaf order); the OpenCL kernel walks the
 * same quads in the same order: the same visits and counts. */
#include "ray.h"
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

#define BINS 16
#define LEAF_MAX 4
#define DEPTH_SAH UT__BVH_DEPTH_SAH  /* from this depth on: middle splits (isect.h) */
#define STACK UT__BVH_STACK

typedef struct build {
    ut__rt   *rt;
    double  (*cen)[3];
    size_t    cap;
} build;

static double area(const double lo[3], const double hi[3])
{
    double x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    if (!(x >= 0))
        return 0;
    return 2 * (x * y + y * z + z * x);
}

static inline void box_empty(double lo[3], double hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
}

static inline void box_add(double lo[3], double hi[3], const double *b)
{
    int k;
    for (k = 0; k < 3; k++) {
        if (b[k] < lo[k])
            lo[k] = b[k];
        if (b[3 + k] > hi[k])
            hi[k] = b[3 + k];
    }
}

/* Split [a, b) of rt->order; returns the split point (a < m < b) or b for a leaf. */
static size_t split(build *bd, size_t a, size_t b, int depth)
{
    ut__rt *rt = bd->rt;
    uint32_t *ord = rt->order;
    double clo[3], chi[3], best = HUGE_VAL, leaf_cost;
    int axis, best_axis = -1, best_bin = 0, k;
    size_t i, n = b - a, m;
    double nlo[3], nhi[3];
    box_empty(clo, chi);
    box_empty(nlo, nhi);
    for (i = a; i < b; i++) {
        const double *c = bd->cen[ord[i]];
        box_add(nlo, nhi, rt->box[ord[i]]);
        for (k = 0; k < 3; k++) {
            if (c[k] < clo[k]) clo[k] = c[k];
            if (c[k] > chi[k]) chi[k] = c[k];
        }
    }
    if (n <= 1)
        return b;
    leaf_cost = (double)n;
    if (depth < DEPTH_SAH) {
        for (axis = 0; axis < 3; axis++) {
            double ext = chi[axis] - clo[axis], blo[BINS][3], bhi[BINS][3], s;
            double llo[3], lhi[3], rcost[BINS];
            size_t cnt[BINS], nl = 0, nr;
            int j;
            if (!(ext > 0))
                continue;
            s = BINS / ext;
            for (j = 0; j < BINS; j++) {
                box_empty(blo[j], bhi[j]);
                cnt[j] = 0;
            }
            for (i = a; i < b; i++) {
                int bin = (int)((bd->cen[ord[i]][axis] - clo[axis]) * s);
                bin = bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin;
                cnt[bin]++;
                box_add(blo[bin], bhi[bin], rt->box[ord[i]]);
            }
            box_empty(llo, lhi);
            for (j = BINS - 1, nr = 0; j > 0; j--) {   /* right sweep */
                double bx[6];
                memcpy(bx, blo[j], sizeof blo[j]);
                memcpy(bx + 3, bhi[j], sizeof bhi[j]);
                if (cnt[j])
                    box_add(llo, lhi, bx);
                nr += cnt[j];
                rcost[j] = nr ? area(llo, lhi) * (double)nr : 0;
            }
            box_empty(llo, lhi);
            for (j = 0; j < BINS - 1; j++) {           /* left sweep: split after bin j */
                double bx[6], c;
                memcpy(bx, blo[j], sizeof blo[j]);
                memcpy(bx + 3, bhi[j], sizeof bhi[j]);
                if (cnt[j])
                    box_add(llo, lhi, bx);
                nl += cnt[j];
                if (nl == 0 || nl == n)
                    continue;
                c = 0.125 + (area(llo, lhi) * (double)nl + rcost[j + 1]) / area(nlo, nhi);
                if (c < best) {
                    best = c;
                    best_axis = axis;
                    best_bin = j;
                }
            }
        }
    }
    if (best_axis >= 0 && (best < leaf_cost || n > LEAF_MAX)) {
        double s = BINS / (chi[best_axis] - clo[best_axis]);
        size_t lo_i = a, hi_i = b;
        while (lo_i < hi_i) {            /* partition by bin */
            int bin = (int)((bd->cen[ord[lo_i]][best_axis] - clo[best_axis]) * s);
            bin = bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin;
            if (bin <= best_bin) {
                lo_i++;
            } else {
                uint32_t t = ord[lo_i];
                ord[lo_i] = ord[--hi_i];
                ord[hi_i] = t;
            }
        }
        if (lo_i > a && lo_i < b)
            return lo_i;
    }
    if (n <= LEAF_MAX)
        return b;
    /* The fallback (depth >= DEPTH_SAH, or no SAH split that separates the range): split
     * at the middle slot, m = a + n / 2, so each such level halves the range and the tree
     * stays within DEPTH_SAH + 64 levels.  A range of at most 64 primitives is first put in
     * centroid order along its widest centroid axis (insertion sort); a longer one is split
     * in the order the levels above left it, which bounds the depth but not the quality. */
    axis = chi[0] - clo[0] >= chi[1] - clo[1] ? (chi[0] - clo[0] >= chi[2] - clo[2] ? 0 : 2)
                                              : (chi[1] - clo[1] >= chi[2] - clo[2] ? 1 : 2);
    m = a + n / 2;
    if (n <= 64) {
        size_t x, y;
        for (x = a + 1; x < b; x++)
            for (y = x; y > a && bd->cen[ord[y]][axis] < bd->cen[ord[y - 1]][axis]; y--) {
                uint32_t t = ord[y];
                ord[y] = ord[y - 1];
                ord[y - 1] = t;
            }
    }
    return m;
}

/* The float nearest x on its side: (double)round_down(x) <= x <= (double)round_up(x).
 * Beyond the float range: the infinity on that side. */
static float round_down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -HUGE_VALF) : f;
}

static float round_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, HUGE_VALF) : f;
}

static ut_status node_new(build *bd, size_t *idx)
{
    ut__rt *rt = bd->rt;
    ut_status st = ut__grow(rt->ctx, (void **)&rt->nodes, &bd->cap, rt->n_nodes + 1,
                            sizeof *rt->nodes);
    if (st != UT_OK)
        return st;
    *idx = rt->n_nodes++;
    return UT_OK;
}

static ut_status build_rec(build *bd, size_t node, size_t a, size_t b, int depth)
{
    ut__rt *rt = bd->rt;
    size_t m, i, l, r;
    ut_status st;
    double lo[3], hi[3];
    box_empty(lo, hi);
    for (i = a; i < b; i++)
        box_add(lo, hi, rt->box[rt->order[i]]);
    for (i = 0; i < 3; i++) {
        rt->nodes[node].lo[i] = round_down(lo[i]);
        rt->nodes[node].hi[i] = round_up(hi[i]);
    }
    m = split(bd, a, b, depth);
    if (m >= b) {
        rt->nodes[node].start = (uint32_t)a;
        rt->nodes[node].count = (uint32_t)(b - a);
        return UT_OK;
    }
    if ((st = node_new(bd, &l)) != UT_OK)
        return st;
    rt->nodes[node].count = 0;
    if ((st = build_rec(bd, l, a, m, depth + 1)) != UT_OK)
        return st;
    if ((st = node_new(bd, &r)) != UT_OK)
        return st;
    rt->nodes[node].start = (uint32_t)r;
    return build_rec(bd, r, m, b, depth + 1);
}

static double float_area(const ut__bvh_node *nd)
{
    double lo[3], hi[3];
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = nd->lo[k];
        hi[k] = nd->hi[k];
    }
    return area(lo, hi);
}

/* Quad *next for the interior node `node` of rt->nodes, then its interior children's quads
 * in slot order (depth first).  The recursion is as deep as rt->nodes (<= DEPTH_SAH + 64). */
static void quad_build(ut__rt *rt, size_t node, uint32_t *next)
{
    ut__bvh_quad *q = &rt->bvh4[*next];
    size_t ch[4];
    int n = 2, c, k;
    (*next)++;
    ch[0] = node + 1;
    ch[1] = rt->nodes[node].start;
    while (n < 4) {
        int best = -1, j;
        double ba = -1;
        for (c = 0; c < n; c++) {
            double a = rt->nodes[ch[c]].count ? -1 : float_area(&rt->nodes[ch[c]]);
            if (a > ba) {
                ba = a;
                best = c;
            }
        }
        if (best < 0)
            break;
        for (j = n; j > best + 1; j--)        /* its children in its place, in order */
            ch[j] = ch[j - 1];
        ch[best + 1] = rt->nodes[ch[best]].start;
        ch[best] = ch[best] + 1;
        n++;
    }
    for (c = 0; c < 4; c++) {
        for (k = 0; k < 3; k++) {
            q->b[k][c] = c < n ? rt->nodes[ch[c]].lo[k] : HUGE_VALF;
            q->b[3 + k][c] = c < n ? rt->nodes[ch[c]].hi[k] : -HUGE_VALF;
        }
        q->count[c] = c < n ? rt->nodes[ch[c]].count : UT__QUAD_EMPTY;
        q->ref[c] = c < n && rt->nodes[ch[c]].count ? rt->nodes[ch[c]].start : 0;
    }
    for (c = 0; c < n; c++)
        if (!rt->nodes[ch[c]].count) {
            q->ref[c] = *next;
            quad_build(rt, ch[c], next);
        }
}

/* rt->bvh4 from rt->nodes: at most one quad per interior node. */
static ut_status quads_build(ut__rt *rt)
{
    size_t n_int = 0, i;
    uint32_t next = 0;
    uintptr_t at;
    for (i = 0; i < rt->n_nodes; i++)
        n_int += !rt->nodes[i].count;
    /* one quad more than needed: room to align to 64 bytes */
    rt->bvh4_mem = ut__calloc(rt->ctx, n_int + 2, sizeof *rt->bvh4);
    if (!rt->bvh4_mem)
        return ut__nomem(rt->ctx, "the BVH");
    at = ((uintptr_t)rt->bvh4_mem + 63) & ~(uintptr_t)63;
    rt->bvh4 = (ut__bvh_quad *)at;
    if (!rt->nodes[0].count)
        quad_build(rt, 0, &next);
    rt->n_bvh4 = next;
    rt->cap_bvh4 = n_int + 2;
    return UT_OK;
}

size_t ut__bvh_size(const ut__rt *rt)
{
    return rt->n_nodes ? rt->n_bvh4 + (rt->n_nodes + 1) / 2 : 0;
}

static bool is_float(double v)
{
    return (double)(float)v == v;
}

/* rt->leaf or rt->leaf_f: the leaf slots with their triangles' corners (floats when every
 * corner is a float exactly). */
static ut_status leaf_build(ut__rt *rt)
{
    size_t i;
    bool exact = rt->n_prims < (size_t)1 << UT__PK_SHIFT;
    for (i = 0; i < rt->n_prims && exact; i++) {
        const ut__prim *p = &rt->prims[i];
        int k;
        for (k = 0; k < 3 && p->kind == UT__PRIM_TRI; k++)
            exact &= is_float(p->p[k].x) && is_float(p->p[k].y) && is_float(p->p[k].z);
    }
    if (exact)
        rt->leaf_f = ut__calloc(rt->ctx, rt->n_prims, sizeof *rt->leaf_f);
    else
        rt->leaf = ut__calloc(rt->ctx, rt->n_prims, sizeof *rt->leaf);
    if (!rt->leaf_f && !rt->leaf)
        return ut__nomem(rt->ctx, "the BVH");
    for (i = 0; i < rt->n_prims; i++) {
        const ut__prim *p = &rt->prims[rt->order[i]];
        int k;
        if (exact)
            rt->leaf_f[i].pk = rt->order[i] | (uint32_t)p->kind << UT__PK_SHIFT;
        else {
            rt->leaf[i].prim = rt->order[i];
            rt->leaf[i].kind = p->kind;
        }
        for (k = 0; k < 9 && p->kind == UT__PRIM_TRI; k++) {
            ut_vec3d c = p->p[k / 3];                 /* corner k / 3, axis k % 3 */
            double v = k % 3 == 0 ? c.x : k % 3 == 1 ? c.y : c.z;
            if (exact)
                rt->leaf_f[i].v[k] = (float)v;
            else
                rt->leaf[i].v[k] = v;
        }
    }
    return UT_OK;
}

ut_status ut__bvh_build(ut__rt *rt)
{
    build bd;
    size_t i, root;
    ut_status st;
    memset(&bd, 0, sizeof bd);
    bd.rt = rt;
    if (rt->n_prims == 0)
        return UT_OK;
    rt->order = ut__calloc(rt->ctx, rt->n_prims, sizeof *rt->order);
    bd.cen = ut__calloc(rt->ctx, rt->n_prims, sizeof *bd.cen);
    if (!rt->order || !bd.cen) {
        ut__free(rt->ctx, bd.cen);
        return ut__nomem(rt->ctx, "the BVH");
    }
    for (i = 0; i < rt->n_prims; i++) {
        int k;
        rt->order[i] = (uint32_t)i;
        for (k = 0; k < 3; k++)
            bd.cen[i][k] = 0.5 * (rt->box[i][k] + rt->box[i][3 + k]);
    }
    if ((st = node_new(&bd, &root)) == UT_OK)
        st = build_rec(&bd, root, 0, rt->n_prims, 0);
    ut__free(rt->ctx, bd.cen);
    if (st == UT_OK)
        st = quads_build(rt);
    if (st == UT_OK)
        st = leaf_build(rt);
    rt->accel_bytes = bd.cap * sizeof *rt->nodes +
                      rt->n_prims * (sizeof *rt->order +
                                     (rt->leaf_f ? sizeof *rt->leaf_f : sizeof *rt->leaf)) +
                      rt->cap_bvh4 * sizeof *rt->bvh4;
    return st;
}

/* The ray as the quad's slab tests read it: origin, 1/d, and per axis the byte offset in a
 * quad of its near plane (lo[k] where 1/d >= 0, else hi[k]) and of its far plane. */
typedef struct sray {
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128d o2[3], inv2[3], tmin2;  /* the same, in both lanes */
#endif
    double o[3], inv[3], tmin;
    size_t qnk[3], qfk[3];
} sray;

static void sray_init(sray *s, const ut__ray *r)
{
    int k;
    for (k = 0; k < 3; k++) {
        size_t qlo = offsetof(ut__bvh_quad, b) + (size_t)k * 4 * sizeof(float);
        size_t qhi = qlo + 3 * 4 * sizeof(float);
        bool neg = signbit(r->inv[k]) != 0;
        s->o[k] = ut__v3_comp(r->o, k);
        s->inv[k] = r->inv[k];
        s->qnk[k] = neg ? qhi : qlo;
        s->qfk[k] = neg ? qlo : qhi;
    }
    s->tmin = r->tmin;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    for (k = 0; k < 3; k++) {
        s->o2[k] = _mm_set1_pd(s->o[k]);
        s->inv2[k] = _mm_set1_pd(s->inv[k]);
    }
    s->tmin2 = _mm_set1_pd(s->tmin);
#endif
}

/* ut__slab (isect.h) for the four children of a quad at once, with the same operations in
 * the same order (SSE2 lanes compute what the scalar code does: max_pd(a, b) is
 * a > b ? a : b, min_pd(a, b) is a < b ? a : b).  Returns bit c set where child c is
 * entered (ut__slab would give other than HUGE_VAL), and then t[c] is its entry distance.
 * A lane's entry of +inf (the origin outside a slab that d is parallel to, or an unused
 * slot's empty box) is a miss, as in ut__slab: hence the far distance capped at DBL_MAX. */
static inline int slab4(const ut__bvh_quad *q, const sray *s, const ut__ray *r, double tmax,
                        double t[4])
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128d tn0 = s->tmin2, tn1 = s->tmin2, m0 = _mm_set1_pd(HUGE_VAL), m1 = m0, e, c;
    int k;
    (void)r;
    for (k = 0; k < 3; k++) {
        __m128 n4 = _mm_load_ps((const float *)((const char *)q + s->qnk[k]));
        __m128 f4 = _mm_load_ps((const float *)((const char *)q + s->qfk[k]));
        tn0 = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(n4), s->o2[k]), s->inv2[k]), tn0);
        tn1 = _mm_max_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(n4, n4)), s->o2[k]),
                                    s->inv2[k]), tn1);
        m0 = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(f4), s->o2[k]), s->inv2[k]), m0);
        m1 = _mm_min_pd(_mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(f4, f4)), s->o2[k]),
                                   s->inv2[k]), m1);
    }
    e = _mm_set1_pd(1 + 4 * DBL_EPSILON);
    c = _mm_min_pd(_mm_set1_pd(tmax), _mm_set1_pd(DBL_MAX));
    m0 = _mm_min_pd(_mm_mul_pd(m0, e), c);
    m1 = _mm_min_pd(_mm_mul_pd(m1, e), c);
    _mm_storeu_pd(t, tn0);
    _mm_storeu_pd(t + 2, tn1);
    return _mm_movemask_pd(_mm_cmple_pd(tn0, m0)) | _mm_movemask_pd(_mm_cmple_pd(tn1, m1)) << 2;
#else
    int c, mask = 0;
    for (c = 0; c < 4; c++) {             /* child c's planes: b[p][c], 4 floats apart */
        t[c] = ut__slab(&q->b[0][c], 4, r, tmax);
        mask |= (t[c] != HUGE_VAL) << c;
    }
    (void)s;
    return mask;
#endif
}

/* The children a quad has (slots 0 and 1 always; the rest until the first unused one). */
static inline size_t quad_children(const ut__bvh_quad *q)
{
    return 2 + (size_t)(q->count[2] != UT__QUAD_EMPTY) + (size_t)(q->count[3] != UT__QUAD_EMPTY);
}

/* Start fetching what a node waiting on the stack will read: its quad (two lines), or its
 * leaf slots (large scenes do not fit in the caches, and a popped node's data is then on
 * its way). */
#ifdef __GNUC__
#define PREFETCH_NODE(rt, ref, count)                                                      \
    ((count) ? __builtin_prefetch((rt)->leaf_f ? (const void *)((rt)->leaf_f + (ref))      \
                                               : (const void *)((rt)->leaf + (ref)))       \
             : (__builtin_prefetch(&(rt)->bvh4[ref]),                                     \
                __builtin_prefetch((const char *)&(rt)->bvh4[ref] + 64)))
#else
#define PREFETCH_NODE(rt, ref, count) ((void)0)
#endif

/* A traversal stack entry: a quad (count 0) or a leaf, and the entry distance. */
typedef struct entry {
    uint32_t ref, count;
    double   near;
} entry;

/* Closest hit: of the children entered, the nearest (ties: the lower slot) is gone on into
 * at once and the others wait, the farthest deepest, so they are popped nearest first: the
 * order of pushing them all sorted and popping.  Any hit: the lowest slot entered is gone
 * into and the others wait in slot order.  A quad costs one box test per child it has, in
 * node_tests (and the root's box one).  A quad leaves at most 3 entries waiting, and a
 * walk passes through at most DEPTH_SAH + 64 quads (each spans one binary level or more):
 * under STACK. */
bool ut__bvh_closest(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    bool hit = false;
    sray s;
    if (!rt->n_nodes)
        return false;
    sray_init(&s, r);
    if (ut__slab(rt->nodes[0].lo, 1, r, h->t) == HUGE_VAL) {
        tc->cnt->node_tests += nt;
        return false;
    }
    ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    count = rt->nodes[0].count;
    for (;;) {
        if (count) {
            hit |= rt->leaf_f ? ut__leaf_hit_f(tc, rt->leaf_f + ref, count, r, h)
                              : ut__leaf_hit(tc, rt->leaf + ref, count, r, h);
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += quad_children(q);
            mask = slab4(q, &s, r, h->t, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp].count = q->count[c];         \
                     stack[sp++].near = t[c]; PREFETCH_NODE(rt, q->ref[c], q->count[c]); \
                   } while (0)
#define TWO(a, b) do { if (t[a] <= t[b]) { WAIT(b); TAKE(a); } else { WAIT(a); TAKE(b); } \
                     } while (0)
            UT__QUAD_CLOSEST_SWITCH(mask, t)          /* isect.h: the visiting order */
#undef TWO
#undef TAKE
#undef WAIT
        }
        do {        /* a node entered beyond the best hit found since its push is pruned */
            if (sp == 0) {
                tc->cnt->node_tests += nt;
                return hit;
            }
            sp--;
        } while (stack[sp].near > h->t);
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}

bool ut__bvh_any(const ut__tctx *tc, const ut__ray *r)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    sray s;
    if (!rt->n_nodes)
        return false;
    sray_init(&s, r);
    if (ut__slab(rt->nodes[0].lo, 1, r, r->tmax) == HUGE_VAL) {
        tc->cnt->node_tests += nt;
        return false;
    }
    ref = rt->nodes[0].count ? rt->nodes[0].start : 0;
    count = rt->nodes[0].count;
    for (;;) {
        if (count) {
            if (rt->leaf_f ? ut__leaf_any_f(tc, rt->leaf_f + ref, count, r)
                           : ut__leaf_any(tc, rt->leaf + ref, count, r)) {
                tc->cnt->node_tests += nt;
                return true;
            }
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += quad_children(q);
            mask = slab4(q, &s, r, r->tmax, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp++].count = q->count[c]; } while (0)
            UT__QUAD_ANY_SWITCH(mask)
#undef TAKE
#undef WAIT
        }
        if (sp == 0) {
            tc->cnt->node_tests += nt;
            return false;
        }
        sp--;
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}
