/* src/ray/bvh.c: bounding volume hierarchy, built top-down with the surface area heuristic
 * over 16 centroid bins per axis (Wald 2007), depth-first node order (left child next to
 * its parent).  Boxes are the primitives' padded boxes, so the slab test (with tfar scaled
 * up by 1 + 4 eps, Ize 2013) never culls a primitive that the exhaustive loop would hit:
 * the same closest hit as --accel none.  Traversal prunes a node only when its entry is
 * strictly beyond the best t, so ties (resolved by primitive index) are seen. */
#include "ray.h"
#include <float.h>
#include <math.h>
#include <string.h>

#define BINS 16
#define LEAF_MAX 4
#define DEPTH_SAH 48          /* below this depth: median splits (depth stays O(log n)) */
#define STACK 128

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

static void box_empty(double lo[3], double hi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
}

static void box_add(double lo[3], double hi[3], const double *b)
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
    /* median split by index order along the widest centroid axis (keeps leaves small) */
    axis = chi[0] - clo[0] >= chi[1] - clo[1] ? (chi[0] - clo[0] >= chi[2] - clo[2] ? 0 : 2)
                                              : (chi[1] - clo[1] >= chi[2] - clo[2] ? 1 : 2);
    m = a + n / 2;
    {
        /* nth_element by a simple selection would be O(n^2); sort the range instead */
        size_t x, y;
        for (x = a + 1; x < b && n <= 64; x++)
            for (y = x; y > a && bd->cen[ord[y]][axis] < bd->cen[ord[y - 1]][axis]; y--) {
                uint32_t t = ord[y];
                ord[y] = ord[y - 1];
                ord[y - 1] = t;
            }
    }
    return m;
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
    memcpy(rt->nodes[node].lo, lo, sizeof lo);
    memcpy(rt->nodes[node].hi, hi, sizeof hi);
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
    rt->accel_bytes = bd.cap * sizeof *rt->nodes + rt->n_prims * sizeof *rt->order;
    return st;
}

/* Entry distance of the ray into the node's box, or HUGE_VAL when it misses in
 * (tmin, tmax].  NaN slabs (0 * inf: the origin on a slab plane and d parallel to it) are
 * skipped, which keeps the test conservative. */
static double slab(const ut__bvh_node *nd, const ut__ray *r, double tmax)
{
    const double *o = &r->o.x;
    double tn = r->tmin, tf = tmax;
    int k;
    for (k = 0; k < 3; k++) {
        double t0 = (nd->lo[k] - o[k]) * r->inv[k], t1 = (nd->hi[k] - o[k]) * r->inv[k];
        double a = t0 < t1 ? t0 : t1, b = t0 < t1 ? t1 : t0;
        if (t0 != t0 || t1 != t1)
            continue;
        b *= 1 + 4 * DBL_EPSILON;
        if (a > tn)
            tn = a;
        if (b < tf)
            tf = b;
    }
    return tn <= tf ? tn : HUGE_VAL;
}

bool ut__bvh_closest(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__rt *rt = tc->rt;
    uint32_t stack[STACK];
    double near[STACK];
    int sp = 0;
    bool hit = false;
    if (!rt->n_nodes)
        return false;
    tc->cnt->node_tests++;
    near[0] = slab(&rt->nodes[0], r, h->t);
    if (near[0] == HUGE_VAL)
        return false;
    stack[sp++] = 0;
    while (sp > 0) {
        const ut__bvh_node *nd;
        sp--;
        if (near[sp] > h->t)      /* entered beyond the best hit found since the push */
            continue;
        nd = &rt->nodes[stack[sp]];
        if (nd->count) {
            uint32_t i;
            for (i = 0; i < nd->count; i++)
                hit |= ut__prim_hit(tc, rt->order[nd->start + i], r, h);
            continue;
        }
        {
            uint32_t l = (uint32_t)(nd - rt->nodes) + 1, rr = nd->start;
            double tl, tr;
            tc->cnt->node_tests += 2;
            tl = slab(&rt->nodes[l], r, h->t);
            tr = slab(&rt->nodes[rr], r, h->t);
            /* the nearer child on top (depth <= DEPTH_SAH + 64 < STACK: no overflow) */
            if (tl <= tr) {
                if (tr != HUGE_VAL) { near[sp] = tr; stack[sp++] = rr; }
                if (tl != HUGE_VAL) { near[sp] = tl; stack[sp++] = l; }
            } else {
                if (tl != HUGE_VAL) { near[sp] = tl; stack[sp++] = l; }
                if (tr != HUGE_VAL) { near[sp] = tr; stack[sp++] = rr; }
            }
        }
    }
    return hit;
}

bool ut__bvh_any(const ut__tctx *tc, const ut__ray *r)
{
    const ut__rt *rt = tc->rt;
    uint32_t stack[STACK];
    int sp = 0;
    if (!rt->n_nodes)
        return false;
    tc->cnt->node_tests++;
    if (slab(&rt->nodes[0], r, r->tmax) == HUGE_VAL)
        return false;
    stack[sp++] = 0;
    while (sp > 0) {
        const ut__bvh_node *nd = &rt->nodes[stack[--sp]];
        if (nd->count) {
            uint32_t i;
            for (i = 0; i < nd->count; i++)
                if (ut__prim_any(tc, rt->order[nd->start + i], r))
                    return true;
            continue;
        }
        {
            uint32_t l = (uint32_t)(nd - rt->nodes) + 1, rr = nd->start;
            tc->cnt->node_tests += 2;
            if (slab(&rt->nodes[rr], r, r->tmax) != HUGE_VAL)
                stack[sp++] = rr;
            if (slab(&rt->nodes[l], r, r->tmax) != HUGE_VAL)
                stack[sp++] = l;
        }
    }
    return false;
}
