/* src/ray/bvh_keep.c: the BVH kept on the context across renders.  The tree (bvh_build.c)
 * is a function of the primitives' padded boxes alone, and its leaf slots of their kinds and
 * triangle corners; the kept tree carries a copy of exactly those bytes, and a later build
 * whose primitives give the same bytes (compared in full, so no collision can hand back a
 * wrong tree) borrows it instead of building.  Colours, materials, lights and the camera are
 * not part of the key: they do not enter the tree.  One tree is kept; a different one
 * replaces it, and a tree still borrowed when it is replaced lives until its last borrower
 * lets go (ut__rt_free).  The test switch "kept-trees" off builds every time. */
#include "ray.h"
#include <string.h>

/* What the tree is built from, per primitive: its padded box, its kind and, for a
 * triangle, its corners (zero otherwise), as the builder reads them. */
typedef struct bvh_key {
    double   box[6];
    double   p[9];
    uint32_t kind, pad;
} bvh_key;

struct ut__bvh_share {
    size_t         refs;            /* ut__rt values borrowing it */
    bool           kept;            /* still the context's kept tree */
    size_t         n;               /* primitives */
    bvh_key       *key;
    ut__bvh_node  *nodes;   size_t n_nodes;
    uint32_t      *order;
    ut__bvh_prim  *leaf;
    ut__bvh_primf *leaf_f;
    void          *bvh4_mem;
    ut__bvh_quad  *bvh4;    size_t n_bvh4, cap_bvh4;
    size_t         accel_bytes;
};

typedef struct bvh_keep { ut__bvh_share *cur; } bvh_keep;

static void share_free(ut_context *ctx, ut__bvh_share *s)
{
    ut__free(ctx, s->key);
    ut__free(ctx, s->nodes);
    ut__free(ctx, s->order);
    ut__free(ctx, s->leaf);
    ut__free(ctx, s->leaf_f);
    ut__free(ctx, s->bvh4_mem);
    ut__free(ctx, s);
}

static void keep_destroy(ut_context *ctx, void *state)
{
    bvh_keep *k = state;
    if (k->cur) {
        k->cur->kept = false;
        if (!k->cur->refs)
            share_free(ctx, k->cur);
    }
    ut__free(ctx, k);
}

static const ut__ext_class keep_class = { "the kept BVH", keep_destroy };

static void key_of(const ut__rt *rt, size_t i, bvh_key *k)
{
    const ut__prim *p = &rt->prims[i];
    int c;
    memset(k, 0, sizeof *k);
    memcpy(k->box, rt->box[i], sizeof k->box);
    k->kind = p->kind;
    for (c = 0; c < 3 && p->kind == UT__PRIM_TRI; c++) {
        k->p[3 * c] = p->p[c].x;
        k->p[3 * c + 1] = p->p[c].y;
        k->p[3 * c + 2] = p->p[c].z;
    }
}

static bool same_key(const ut__rt *rt, const ut__bvh_share *s)
{
    size_t i;
    if (s->n != rt->n_prims)
        return false;
    for (i = 0; i < s->n; i++) {
        bvh_key k;
        key_of(rt, i, &k);
        if (memcmp(&k, &s->key[i], sizeof k))
            return false;
    }
    return true;
}

static void attach(ut__rt *rt, ut__bvh_share *s)
{
    rt->nodes = s->nodes;
    rt->n_nodes = s->n_nodes;
    rt->order = s->order;
    rt->leaf = s->leaf;
    rt->leaf_f = s->leaf_f;
    rt->bvh4_mem = s->bvh4_mem;
    rt->bvh4 = s->bvh4;
    rt->n_bvh4 = s->n_bvh4;
    rt->cap_bvh4 = s->cap_bvh4;
    rt->accel_bytes = s->accel_bytes;
    rt->share = s;
    s->refs++;
}

/* rt's freshly built tree handed to a new share (rt then borrows it), or nothing kept when
 * the share or its key cannot be had: rt keeps its own tree, and the render goes on. */
static void keep_new(ut__rt *rt, bvh_keep *k)
{
    ut_context *ctx = rt->ctx;
    ut__bvh_share *s = ut__calloc(ctx, 1, sizeof *s);
    size_t i;
    if (s && rt->n_prims && !(s->key = ut__alloc_array(ctx, rt->n_prims, sizeof *s->key))) {
        ut__free(ctx, s);
        s = NULL;
    }
    if (!s) {
        ut__mem_refusal_forget(ctx);    /* no failure to explain: the tree is just not kept */
        return;
    }
    s->n = rt->n_prims;
    for (i = 0; i < s->n; i++)
        key_of(rt, i, &s->key[i]);
    s->nodes = rt->nodes;
    s->n_nodes = rt->n_nodes;
    s->order = rt->order;
    s->leaf = rt->leaf;
    s->leaf_f = rt->leaf_f;
    s->bvh4_mem = rt->bvh4_mem;
    s->bvh4 = rt->bvh4;
    s->n_bvh4 = rt->n_bvh4;
    s->cap_bvh4 = rt->cap_bvh4;
    s->accel_bytes = rt->accel_bytes;
    s->kept = true;
    s->refs = 1;
    rt->share = s;
    k->cur = s;
}

ut_status ut__bvh_build_kept(ut__rt *rt, int threads)
{
    ut_context *ctx = rt->ctx;
    bvh_keep *k;
    ut_status st;
    if (ut__test_off(ctx, "kept-trees"))
        return ut__bvh_build(rt, threads);
    k = ut__ext_get(ctx, &keep_class);
    if (k && k->cur && same_key(rt, k->cur)) {
        rt->walk_avx = ut__bvh_avx_available() && !ut__test_off(ctx, "avx-walk");
        rt->packet = ut__packet_isa(ctx);
        attach(rt, k->cur);
        rt->accel_reused = true;
        return UT_OK;
    }
    if (k && k->cur) {                  /* another tree: the old one goes before the build */
        k->cur->kept = false;
        if (!k->cur->refs)
            share_free(ctx, k->cur);
        k->cur = NULL;
    }
    if ((st = ut__bvh_build(rt, threads)) != UT_OK || !rt->n_prims)
        return st;
    if (!k) {
        if (!(k = ut__calloc(ctx, 1, sizeof *k))) {
            ut__mem_refusal_forget(ctx);
            return UT_OK;
        }
        if (ut__ext_set(ctx, &keep_class, k) != UT_OK) {   /* no slot: k is destroyed */
            ut__error_drop(ctx);
            return UT_OK;
        }
    }
    keep_new(rt, k);
    return UT_OK;
}

void ut__bvh_release(ut__rt *rt)
{
    ut__bvh_share *s = rt->share;
    if (!s)
        return;
    rt->share = NULL;
    if (--s->refs == 0 && !s->kept)
        share_free(rt->ctx, s);
}

size_t ut__bvh_kept_bytes(const ut_context *ctx)
{
    const bvh_keep *k = ut__ext_get(ctx, &keep_class);
    const ut__bvh_share *s = k ? k->cur : NULL;
    return s ? s->accel_bytes + s->n * sizeof *s->key : 0;
}

void ut__bvh_kept_drop(ut_context *ctx)
{
    ut__bvh_scratch_drop(ctx);
    (void)ut__ext_set(ctx, &keep_class, NULL);
}
