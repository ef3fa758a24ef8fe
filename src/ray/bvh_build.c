/* src/ray/bvh_build.c: the bounding volume hierarchy's build, top-down, each range split by
 * bvh_split.c, depth-first node order (left child next to its parent).  The top levels are
 * split on the calling thread (large ranges binned in fixed chunks on the workers); the
 * subtrees below (from depth 4, or of at most 8192 references) are built on the context's
 * workers, largest first, into slots fixed by their ranges, then compacted in depth-first
 * order (the top nodes here, each subtree on a worker): the same tree, byte for byte,
 * whatever the thread count.  Node boxes are float boxes rounded outwards (32-byte nodes).
 * The binary tree is then collapsed into the 4-wide one that is walked and the leaf slots
 * are filled (bvh_slots.c). */
#include "ray.h"
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef ut__bvh_ref bref;          /* ray.h */
typedef ut__bvh_bounds bounds;

static const ut__keep_tag keep_scratch = { "the BVH build's scratch" };

void ut__bvh_scratch_drop(ut_context *ctx)
{
    size_t bytes;
    ut__free(ctx, ut__keep_take(ctx, &keep_scratch, &bytes));
}

/* A subtree left for the parallel phase: range [a, b) of the references, rooted at slot
 * base of the scratch nodes, at depth depth; its node count once built, and the first of
 * the depth-first slots it takes in rt->nodes.  The same for a node of the top levels
 * waiting to be split, then m and the sides' bounds lb, rb. */
typedef struct task {
    size_t a, b, base, n_nodes, out, m;
    int    depth;
    bounds bd, lb, rb;
} task;

/* The build: nodes go to scratch slots laid out by range (a subtree of n references at slot
 * s takes slots s .. s + 2n - 2: a top node's left child at s + 1, its right child at
 * s + 2 n_left), so any subtree can be built on its own, depth first from its first slot; the
 * depth-first array is compacted from them, the top nodes here and each subtree copied by a
 * worker into the slots its node count reserves.  The
 * top levels split at most 2^TASK_DEPTH - 1 nodes, so a level holds at most LEVEL_MAX and
 * at most 2 (LEVEL_MAX - 1) subtrees are left. */
#define TASK_DEPTH 4              /* subtrees from this depth on are built in parallel */
#define TASK_MIN 8192             /* ... and ranges of at most this many references */
#define LEVEL_MAX (1 << TASK_DEPTH)
#define TASKS_MAX (2 * LEVEL_MAX)
typedef struct build {
    ut__rt       *rt;
    bref         *ref;
    ut__bvh_node *tmp;
    task          tasks[TASKS_MAX];
    size_t        n_tasks, n_top; /* subtrees left to the workers, nodes built here */
    size_t        run[TASKS_MAX]; /* the tasks by decreasing size (ties: in order) */
    task          level[2][LEVEL_MAX];  /* a top level's nodes, the next level's */
    task         *lv;             /* the level being split */
    ut__bvh_pbin  pb;             /* the top levels' binning */
    bool          chunked;        /* large ranges binned in chunks (test switch
                                   * "chunked-bins" off: in one pass, the same bins) */
} build;

/* The node of references [a, b) at scratch slot base (binned on pb's workers, or here when
 * it is NULL): its box and split; returns the left count m, or b - a for a leaf. */
static size_t node_split(build *bd, ut__bvh_pbin *pb, size_t base, size_t a, size_t b,
                         int depth, const bounds *nb, bounds *lb, bounds *rb)
{
    ut__bvh_node *nd = &bd->tmp[base];
    size_t m;
    memcpy(nd->lo, nb->lo, sizeof nd->lo);
    memcpy(nd->hi, nb->hi, sizeof nd->hi);
    m = ut__bvh_split(pb, bd->ref + a, b - a, depth, nb, lb, rb);
    nd->count = m >= b - a ? (uint32_t)(b - a) : 0;
    nd->start = (uint32_t)(m >= b - a ? a : base + 2 * m);
    return m;
}

/* The subtree of references [a, b), its nodes in depth-first order from scratch slot *next
 * on (within the 2 (b - a) - 1 slots its range has). */
static void build_rec(build *bd, size_t a, size_t b, int depth, const bounds *nb, size_t *next)
{
    bounds lb, rb;
    size_t me = (*next)++;
    size_t m = node_split(bd, NULL, me, a, b, depth, nb, &lb, &rb);
    if (m >= b - a)
        return;
    build_rec(bd, a, a + m, depth + 1, &lb, next);
    bd->tmp[me].start = (uint32_t)*next;
    build_rec(bd, a + m, b, depth + 1, &rb, next);
}

static void top_run(void *user, size_t i, int worker)
{
    build *bd = user;
    task *t = &bd->lv[i];
    (void)worker;
    t->m = node_split(bd, NULL, t->base, t->a, t->b, t->depth, &t->bd, &t->lb, &t->rb);
}

/* The child of top node t on side `right` as a node of the next level. */
static void top_child(const task *t, bool right, task *c)
{
    memset(c, 0, sizeof *c);
    c->a = right ? t->a + t->m : t->a;
    c->b = right ? t->b : t->a + t->m;
    c->base = right ? t->base + 2 * t->m : t->base + 1;
    c->depth = t->depth + 1;
    c->bd = right ? t->rb : t->lb;
}

/* The top levels, level by level: a level's nodes at TASK_DEPTH or of at most TASK_MIN
 * references left in bd->tasks (in depth-first order at the end), the others split, one on
 * this thread (binned in chunks on the workers), several on the workers at once. */
static ut_status build_top(build *bd, const bounds *root)
{
    task *lv = bd->level[0], *nxt;
    size_t n = 1, i, j;
    ut_status st = UT_OK;
    memset(lv, 0, sizeof *lv);
    lv->b = bd->rt->n_prims;
    lv->bd = *root;
    while (n && st == UT_OK) {
        size_t ns = 0;
        for (i = 0; i < n; i++) {
            if (lv[i].depth >= TASK_DEPTH || lv[i].b - lv[i].a <= TASK_MIN)
                bd->tasks[bd->n_tasks++] = lv[i];
            else
                lv[ns++] = lv[i];
        }
        bd->lv = lv;
        if (ns == 1)
            lv->m = node_split(bd, bd->chunked ? &bd->pb : NULL, lv->base, lv->a, lv->b,
                               lv->depth, &lv->bd, &lv->lb, &lv->rb);
        else if (ns > 1)
            st = ut__parallel_for(bd->rt->ctx, bd->pb.threads, ns, top_run, bd);
        bd->n_top += ns;
        nxt = lv == bd->level[0] ? bd->level[1] : bd->level[0];
        for (i = n = 0; i < ns; i++)
            if (lv[i].m < lv[i].b - lv[i].a) {
                top_child(&lv[i], false, &nxt[n++]);
                top_child(&lv[i], true, &nxt[n++]);
            }
        lv = nxt;
    }
    for (i = 1; i < bd->n_tasks; i++)      /* depth first: by slot */
        for (j = i; j > 0 && bd->tasks[j - 1].base > bd->tasks[j].base; j--) {
            task t = bd->tasks[j];
            bd->tasks[j] = bd->tasks[j - 1];
            bd->tasks[j - 1] = t;
        }
    return st;
}

static void task_run(void *user, size_t i, int worker)
{
    build *bd = user;
    task *t = &bd->tasks[bd->run[i]];
    (void)worker;
    size_t next = t->base;
    build_rec(bd, t->a, t->b, t->depth, &t->bd, &next);
    t->n_nodes = next - t->base;
}

/* bd->run: the tasks, largest range first (the workers finish together). */
static void task_order(build *bd)
{
    size_t i, j;
    for (i = 0; i < bd->n_tasks; i++) {
        size_t x = i, n = bd->tasks[i].b - bd->tasks[i].a;
        for (j = i; j > 0 && bd->tasks[bd->run[j - 1]].b - bd->tasks[bd->run[j - 1]].a < n;
             j--)
            bd->run[j] = bd->run[j - 1];
        bd->run[j] = x;
    }
}

/* The top node at scratch slot old and its subtree into rt->nodes from *next on, depth
 * first, the subtrees left to the workers only given their slots (*ti: the next task, in the
 * order build_top leaves them, which is depth first). */
static void compact_top(build *bd, size_t old, size_t *next, size_t *ti)
{
    ut__bvh_node *out = bd->rt->nodes;
    size_t me;
    if (*ti < bd->n_tasks && bd->tasks[*ti].base == old) {
        bd->tasks[*ti].out = *next;
        *next += bd->tasks[(*ti)++].n_nodes;
        return;
    }
    me = (*next)++;
    out[me] = bd->tmp[old];
    if (!bd->tmp[old].count) {
        compact_top(bd, old + 1, next, ti);
        out[me].start = (uint32_t)*next;
        compact_top(bd, bd->tmp[old].start, next, ti);
    }
}

/* Subtree i's nodes (depth first already) to their place, interior children moved along. */
static void compact_run(void *user, size_t i, int worker)
{
    build *bd = user;
    const task *t = &bd->tasks[i];
    ut__bvh_node *out = bd->rt->nodes + t->out;
    size_t j;
    (void)worker;
    memcpy(out, bd->tmp + t->base, t->n_nodes * sizeof *out);
    for (j = 0; j < t->n_nodes; j++)
        if (!out[j].count)
            out[j].start = (uint32_t)(out[j].start - t->base + t->out);
}

/* The leaf order from the references, in chunks of UT__BVH_CHUNK on the workers. */
typedef struct fill {
    ut__rt     *rt;
    const bref *ref;
} fill;

static void order_run(void *user, size_t c, int worker)
{
    const fill *f = user;
    size_t i, a = c * UT__BVH_CHUNK, b = ut__bvh_chunk_end(c, f->rt->n_prims);
    (void)worker;
    for (i = a; i < b; i++)
        f->rt->order[i] = f->ref[i].id;
}

/* The capacity rt->nodes has: that of an array grown one node at a time by ut__grow (16,
 * doubled), so the reported accelerator bytes do not depend on how the nodes were made. */
static size_t node_cap(size_t n)
{
    size_t cap = 16;
    while (cap < n)
        cap *= 2;
    return cap;
}

/* rt->nodes depth first from the scratch slots and rt->order from the references. */
static ut_status nodes_make(build *bd, int threads, size_t *cap)
{
    ut__rt *rt = bd->rt;
    size_t i, next = 0, ti = 0;
    ut_status st;
    fill fl;
    rt->n_nodes = bd->n_top;
    for (i = 0; i < bd->n_tasks; i++)
        rt->n_nodes += bd->tasks[i].n_nodes;
    *cap = node_cap(rt->n_nodes);
    rt->nodes = ut__alloc_array(rt->ctx, *cap, sizeof *rt->nodes);  /* n_nodes filled */
    if (!rt->nodes)
        return ut__nomem(rt->ctx, "the BVH");
    compact_top(bd, 0, &next, &ti);
    fl.rt = rt;
    fl.ref = bd->ref;
    st = ut__parallel_for(rt->ctx, threads, bd->n_tasks, compact_run, bd);
    if (st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, ut__bvh_chunks(rt->n_prims), order_run, &fl);
    return st;
}

ut_status ut__bvh_build(ut__rt *rt, int threads)
{
    build bd;
    bounds root;
    void *own = NULL;             /* the scratch when it is not the context's */
    size_t cap = 0;
    ut_status st = UT_OK;
    double t0 = ut__now_ms(), t1;
    memset(&bd, 0, sizeof bd);
    memset(rt->phase_ms, 0, sizeof rt->phase_ms);
    bd.rt = rt;
    rt->walk_avx = ut__bvh_avx_available() && !ut__test_off(rt->ctx, "avx-walk");
    rt->packet = ut__packet_isa(rt->ctx);
    if (rt->n_prims == 0)
        return UT_OK;
    rt->order = ut__alloc_array(rt->ctx, rt->n_prims, sizeof *rt->order);
    /* one block kept across builds: the references and the scratch nodes (32 + 64 bytes a
     * primitive), later the collapse's subtrees (fewer quads than primitives); this build's
     * own when the context has no slot left to keep it in */
    if (rt->n_prims <= SIZE_MAX / sizeof(ut__bvh_quad) &&
        !(bd.ref = ut__keep_arena(rt->ctx, &keep_scratch, rt->n_prims * sizeof(ut__bvh_quad))))
        if ((own = bd.ref = ut__alloc_array(rt->ctx, rt->n_prims, sizeof(ut__bvh_quad))))
            ut__mem_refusal_forget(rt->ctx);    /* the kept block's refusal explains nothing */
    if (!rt->order || !bd.ref)
        st = ut__nomem(rt->ctx, "the BVH");
    else
        bd.tmp = (ut__bvh_node *)(void *)(bd.ref + rt->n_prims);
    if (st == UT_OK)
        st = ut__bvh_refs(rt, threads, bd.ref, &root);
    t1 = ut__now_ms();
    rt->phase_ms[UT__BVH_PH_REFS] = t1 - t0;
    if (st == UT_OK) {
        bd.pb.ctx = rt->ctx;
        bd.pb.threads = threads;
        bd.chunked = !ut__test_off(rt->ctx, "chunked-bins");
        st = build_top(&bd, &root);
        if (st == UT_OK)
            st = bd.pb.st;
        task_order(&bd);
        rt->phase_ms[UT__BVH_PH_TOP] = (t0 = ut__now_ms()) - t1;
    }
    if (bd.n_tasks && st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, bd.n_tasks, task_run, &bd);
    rt->phase_ms[UT__BVH_PH_SUBTREES] = (t1 = ut__now_ms()) - t0;
    if (st == UT_OK)
        st = nodes_make(&bd, threads, &cap);
    rt->phase_ms[UT__BVH_PH_NODES] = (t0 = ut__now_ms()) - t1;
    if (st == UT_OK)
        st = ut__bvh_quads(rt, threads, (ut__bvh_quad *)(void *)bd.ref);
    rt->phase_ms[UT__BVH_PH_QUADS] = (t1 = ut__now_ms()) - t0;
    ut__free(rt->ctx, own);
    if (st == UT_OK)
        st = ut__bvh_leaves(rt, threads);
    rt->phase_ms[UT__BVH_PH_LEAVES] = ut__now_ms() - t1;
    rt->accel_bytes = cap * sizeof *rt->nodes +
                      rt->n_prims * (sizeof *rt->order +
                                     (rt->leaf_f ? sizeof *rt->leaf_f : sizeof *rt->leaf)) +
                      rt->cap_bvh4 * sizeof *rt->bvh4;
    return st;
}
