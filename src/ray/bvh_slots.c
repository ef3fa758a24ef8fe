/* src/ray/bvh_slots.c: the last steps of the BVH build (bvh_build.c): the binary tree
 * (rt->nodes) collapsed into the 4-wide one that is walked (rt->bvh4), and the leaf slots
 * with their triangles' corners (rt->leaf or rt->leaf_f) in rt->order, filled in chunks on
 * the context's workers (each slot is written by one chunk alone: the same bytes whatever
 * the thread count).  bvh.c walks them. */
#include "ray.h"
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif


/* Quad *next for the interior node `node` of rt->nodes, then its interior children's quads
 * in slot order (depth first).  The recursion is as deep as rt->nodes (<= UT__BVH_DEPTH_MAX). */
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
            const ut__bvh_node *cn = &rt->nodes[ch[c]];
            double a = cn->count ? -1 : ut__fbox_area(cn->lo, cn->hi);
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

ut_status ut__bvh_quads(ut__rt *rt)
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


/* Leaf slots c UT__BVH_CHUNK .. of rt->leaf or rt->leaf_f (whichever is allocated). */
static void leaf_run(void *user, size_t c, int worker)
{
    ut__rt *rt = user;
    size_t i, a = c * UT__BVH_CHUNK;
    size_t b = a + UT__BVH_CHUNK < rt->n_prims ? a + UT__BVH_CHUNK : rt->n_prims;
    (void)worker;
    for (i = a; i < b; i++) {
        const ut__prim *p = &rt->prims[rt->order[i]];
        int k;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
        if (i + 8 < b) {       /* the slots read the primitives in tree order: fetch ahead */
            const ut__prim *q = &rt->prims[rt->order[i + 8]];
            _mm_prefetch((const char *)q, _MM_HINT_T0);
            _mm_prefetch((const char *)&q->p[2], _MM_HINT_T0);
        }
#endif
        if (rt->leaf_f)
            rt->leaf_f[i].pk = rt->order[i] | (uint32_t)p->kind << UT__PK_SHIFT;
        else {
            rt->leaf[i].prim = rt->order[i];
            rt->leaf[i].kind = p->kind;
        }
        for (k = 0; k < 9 && p->kind == UT__PRIM_TRI; k++) {
            ut_vec3d cn = p->p[k / 3];                /* corner k / 3, axis k % 3 */
            double v = k % 3 == 0 ? cn.x : k % 3 == 1 ? cn.y : cn.z;
            if (rt->leaf_f)
                rt->leaf_f[i].v[k] = (float)v;
            else
                rt->leaf[i].v[k] = v;
        }
    }
}

ut_status ut__bvh_leaves(ut__rt *rt, int threads)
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
    return ut__parallel_for(rt->ctx, threads, ut__bvh_chunks(rt->n_prims), leaf_run, rt);
}
