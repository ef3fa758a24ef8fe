/* src/ray/bvh_slots.c: the last steps of the BVH build (bvh_build.c): the binary tree
 * (rt->nodes) collapsed into the 4-wide one that is walked (rt->bvh4), and the leaf slots
 * with their triangles' corners (rt->leaf or rt->leaf_f) in rt->order, filled in chunks on
 * the context's workers (each slot is written by one chunk alone: the same bytes whatever
 * the thread count).  The collapse builds its top quads on the calling thread and the
 * subtrees below them on the workers, each into scratch room of one quad per interior node,
 * then copies every piece to its depth-first place: the quads of the collapse done in one
 * recursion from the root (test switch "parallel-quads" off), byte for byte.  bvh.c walks
 * them. */
#include "ray.h"
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

/* The children of a quad for the interior node `node` into ch (slot order); returns their
 * count (2 to 4). */
static int quad_children(const ut__rt *rt, size_t node, size_t ch[4])
{
    int n = 2, c;
    double area[4];
    ch[0] = node + 1;
    ch[1] = rt->nodes[node].start;
    for (c = 0; c < 2; c++) {                 /* -1: a leaf, never opened */
        const ut__bvh_node *cn = &rt->nodes[ch[c]];
        area[c] = cn->count ? -1 : ut__fbox_area(cn->lo, cn->hi);
    }
    while (n < 4) {
        int best = -1, j;
        double ba = -1;
        for (c = 0; c < n; c++)
            if (area[c] > ba) {
                ba = area[c];
                best = c;
            }
        if (best < 0)
            break;
        for (j = n; j > best + 1; j--) {      /* its children in its place, in order */
            ch[j] = ch[j - 1];
            area[j] = area[j - 1];
        }
        ch[best + 1] = rt->nodes[ch[best]].start;
        ch[best] = ch[best] + 1;
        for (c = best; c < best + 2; c++) {
            const ut__bvh_node *cn = &rt->nodes[ch[c]];
            area[c] = cn->count ? -1 : ut__fbox_area(cn->lo, cn->hi);
        }
        n++;
    }
    return n;
}

/* q's boxes, counts and leaf refs for the n children ch (interior refs left 0). */
static void quad_fill(const ut__rt *rt, ut__bvh_quad *q, const size_t ch[4], int n)
{
    int c, k;
    for (c = 0; c < 4; c++) {
        for (k = 0; k < 3; k++) {
            q->b[k][c] = c < n ? rt->nodes[ch[c]].lo[k] : HUGE_VALF;
            q->b[3 + k][c] = c < n ? rt->nodes[ch[c]].hi[k] : -HUGE_VALF;
        }
        q->count[c] = c < n ? rt->nodes[ch[c]].count : UT__QUAD_EMPTY;
        q->ref[c] = c < n && rt->nodes[ch[c]].count ? rt->nodes[ch[c]].start : 0;
    }
}

/* Quad out[*next] for the interior node `node` of rt->nodes, then its interior children's
 * quads in slot order (depth first).  The recursion is as deep as rt->nodes
 * (<= UT__BVH_DEPTH_MAX). */
static void quad_build(const ut__rt *rt, ut__bvh_quad *out, size_t node, uint32_t *next)
{
    ut__bvh_quad *q = &out[*next];
    size_t ch[4];
    int n = quad_children(rt, node, ch), c;
    (*next)++;
    quad_fill(rt, q, ch, n);
    for (c = 0; c < n; c++)
        if (!rt->nodes[ch[c]].count) {
            q->ref[c] = *next;
            quad_build(rt, out, ch[c], next);
        }
}

/* The nodes of the subtree at `node` (depth-first: its left child's subtree is
 * start - node - 1 nodes). */
static size_t subtree_nodes(const ut__rt *rt, size_t node)
{
    size_t s = 1;
    while (!rt->nodes[node].count) {
        s += rt->nodes[node].start - node;
        node = rt->nodes[node].start;
    }
    return s;
}

/* A piece of the collapse in depth-first order: a top quad (built here, its interior
 * children's refs the pieces' indices until placed) or a subtree's quads (built on a worker
 * into the scratch from prov on, room for one quad per interior node, n of them used); fin:
 * where its quads start in rt->bvh4. */
typedef struct qseg {
    ut__bvh_quad q;
    uint32_t     node, prov, n, fin;
    bool         top;
} qseg;

#define QSEG_MIN 1024             /* subtrees of at most max(this, nodes / 128) nodes */
typedef struct qcol {
    ut__rt       *rt;
    ut__bvh_quad *scr;
    qseg         *seg;
    size_t        n_seg, cap_seg, small;
    uint32_t      prov;           /* room reserved so far */
} qcol;

static ut_status qseg_new(qcol *qc, size_t *at)
{
    ut_status st = ut__grow(qc->rt->ctx, (void **)&qc->seg, &qc->cap_seg, qc->n_seg + 1,
                            sizeof *qc->seg);
    if (st != UT_OK)
        return st;
    *at = qc->n_seg++;
    memset(&qc->seg[*at], 0, sizeof qc->seg[*at]);
    return UT_OK;
}

/* The top quad of the interior node `node` and, in slot order, its interior children: top
 * quads again, or subtrees of at most qc->small nodes left to the workers.  The recursion is
 * as deep as rt->nodes. */
static ut_status qseg_top(qcol *qc, size_t node)
{
    const ut__rt *rt = qc->rt;
    size_t ch[4], me, at;
    int n = quad_children(rt, node, ch), c;
    ut_status st = qseg_new(qc, &me);
    if (st != UT_OK)
        return st;
    qc->seg[me].top = true;
    qc->seg[me].n = 1;
    quad_fill(rt, &qc->seg[me].q, ch, n);
    for (c = 0; c < n && st == UT_OK; c++) {
        size_t sz;
        if (rt->nodes[ch[c]].count)
            continue;
        sz = subtree_nodes(rt, ch[c]);
        qc->seg[me].q.ref[c] = (uint32_t)qc->n_seg;
        if (sz > qc->small) {
            st = qseg_top(qc, ch[c]);
            continue;
        }
        if ((st = qseg_new(qc, &at)) != UT_OK)
            return st;
        qc->seg[at].node = (uint32_t)ch[c];
        qc->seg[at].prov = qc->prov;
        qc->prov += (uint32_t)((sz - 1) / 2);
    }
    return st;
}

static void qseg_run(void *user, size_t i, int worker)
{
    qcol *qc = user;
    qseg *sg = &qc->seg[i];
    uint32_t next = sg->prov;
    (void)worker;
    if (sg->top)
        return;
    quad_build(qc->rt, qc->scr, sg->node, &next);
    sg->n = next - sg->prov;
}

/* Piece i into rt->bvh4 at its place: a subtree's quads with their interior refs moved by
 * fin - prov, a top quad with its children's places. */
static void qseg_place(void *user, size_t i, int worker)
{
    qcol *qc = user;
    const qseg *sg = &qc->seg[i];
    ut__bvh_quad *out = &qc->rt->bvh4[sg->fin];
    size_t j;
    int c;
    (void)worker;
    if (sg->top) {
        *out = sg->q;
        for (c = 0; c < 4; c++)
            if (out->count[c] == 0)
                out->ref[c] = qc->seg[sg->q.ref[c]].fin;
        return;
    }
    memcpy(out, &qc->scr[sg->prov], sg->n * sizeof *out);
    for (j = 0; j < sg->n; j++)
        for (c = 0; c < 4; c++)
            if (out[j].count[c] == 0)
                out[j].ref[c] = out[j].ref[c] - sg->prov + sg->fin;
}

/* The collapse from the root: top quads here, the subtrees below into scr on up to
 * `threads` workers, then every piece at its place in depth-first order. */
static ut_status quads_parallel(ut__rt *rt, int threads, ut__bvh_quad *scr)
{
    qcol qc;
    ut_status st;
    size_t i;
    uint32_t fin = 0;
    memset(&qc, 0, sizeof qc);
    qc.rt = rt;
    qc.scr = scr;
    qc.small = rt->n_nodes / 128 > QSEG_MIN ? rt->n_nodes / 128 : QSEG_MIN;
    st = qseg_top(&qc, 0);
    if (st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, qc.n_seg, qseg_run, &qc);
    for (i = 0; i < qc.n_seg && st == UT_OK; i++) {
        qc.seg[i].fin = fin;
        fin += qc.seg[i].n;
    }
    rt->n_bvh4 = fin;
    if (st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, qc.n_seg, qseg_place, &qc);
    ut__free(rt->ctx, qc.seg);
    return st;
}

ut_status ut__bvh_quads(ut__rt *rt, int threads, ut__bvh_quad *scratch)
{
    size_t n_int = (rt->n_nodes - 1) / 2;     /* every interior node has two children */
    uint32_t next = 0;
    uintptr_t at;
    /* one quad more than needed: room to align to 64 bytes; the quads are written before
     * they are read (every byte of the n_bvh4 used) */
    rt->bvh4_mem = ut__alloc_array(rt->ctx, n_int + 2, sizeof *rt->bvh4);
    if (!rt->bvh4_mem)
        return ut__nomem(rt->ctx, "the BVH");
    at = ((uintptr_t)rt->bvh4_mem + 63) & ~(uintptr_t)63;
    rt->bvh4 = (ut__bvh_quad *)at;
    rt->cap_bvh4 = n_int + 2;
    rt->n_bvh4 = 0;
    if (rt->nodes[0].count)
        return UT_OK;
    if (threads != 1 && !ut__test_off(rt->ctx, "parallel-quads"))
        return quads_parallel(rt, threads, scratch);
    quad_build(rt, rt->bvh4, 0, &next);
    rt->n_bvh4 = next;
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

/* Leaf slots c UT__BVH_CHUNK .. of rt->leaf or rt->leaf_f (whichever is allocated): every
 * byte (a primitive other than a triangle has zero corners); for rt->leaf_f, flag[c] says
 * whether every corner there is a float. */
typedef struct leaf_job {
    ut__rt        *rt;
    unsigned char *flag;
} leaf_job;

static void leaf_run(void *user, size_t c, int worker)
{
    const leaf_job *lj = user;
    ut__rt *rt = lj->rt;
    size_t i, a = c * UT__BVH_CHUNK, b = ut__bvh_chunk_end(c, rt->n_prims);
    bool exact = true;
    (void)worker;
    for (i = a; i < b; i++) {
        const ut__prim *p = &rt->prims[rt->order[i]];
        bool tri = p->kind == UT__PRIM_TRI;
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
        for (k = 0; k < 9; k++) {
            ut_vec3d cn = p->p[k / 3];                /* corner k / 3, axis k % 3 */
            double v = !tri ? 0 : k % 3 == 0 ? cn.x : k % 3 == 1 ? cn.y : cn.z;
            if (rt->leaf_f) {
                rt->leaf_f[i].v[k] = (float)v;
                exact &= is_float(v);
            } else
                rt->leaf[i].v[k] = v;
        }
    }
    lj->flag[c] = exact;
}

/* The float slots where every corner is a float and there are fewer than 2^28 primitives
 * (filled, then dropped for the double ones when a chunk finds a corner that is not). */
ut_status ut__bvh_leaves(ut__rt *rt, int threads)
{
    size_t c, chunks = ut__bvh_chunks(rt->n_prims);
    bool exact = rt->n_prims < (size_t)1 << UT__PK_SHIFT;
    leaf_job lj;
    ut_status st = UT_OK;
    lj.rt = rt;
    lj.flag = ut__alloc(rt->ctx, chunks);
    if (!lj.flag)
        return ut__nomem(rt->ctx, "the BVH");
    memset(lj.flag, 0, chunks);
    if (exact && !(rt->leaf_f = ut__alloc_array(rt->ctx, rt->n_prims, sizeof *rt->leaf_f)))
        st = ut__nomem(rt->ctx, "the BVH");
    if (exact && st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, chunks, leaf_run, &lj);
    for (c = 0; c < chunks && exact; c++)
        exact = lj.flag[c] != 0;
    if (st == UT_OK && !exact) {
        ut__free(rt->ctx, rt->leaf_f);
        rt->leaf_f = NULL;
        if (!(rt->leaf = ut__alloc_array(rt->ctx, rt->n_prims, sizeof *rt->leaf)))
            st = ut__nomem(rt->ctx, "the BVH");
        if (st == UT_OK)
            st = ut__parallel_for(rt->ctx, threads, chunks, leaf_run, &lj);
    }
    ut__free(rt->ctx, lj.flag);
    return st;
}
