/* src/raster/bsp.c: the BSP tree (ut__order_bsp; Fuchs, Kedem, Naylor 1980): built over
 * the polygons' planes, splitting those that straddle a root's plane, then walked back to
 * front from the viewer at z = -infinity. */
#include "order_impl.h"

typedef struct bnode {
    size_t plane;             /* pool entry whose plane splits */
    size_t first, count;      /* coplanar polygons: node_polys[first .. first + count) */
    size_t front, back;       /* child nodes or NIL */
} bnode;

typedef struct btask { size_t lo, hi, parent, depth; int side; } btask;

typedef struct bsp {
    bnode  *nodes;
    size_t  n_nodes, cap_nodes;
    size_t *wl;               /* work lists, used as a stack of ranges */
    size_t  cap_wl;
    size_t *np;               /* node polygons */
    size_t  n_np, cap_np;
    size_t *fr, *bk;          /* partition scratch */
    size_t  cap_fr, cap_bk;
    btask  *tasks;
    size_t  n_tasks, cap_tasks;
} bsp;

static void bsp_free(ut_context *ctx, bsp *b)
{
    ut__free(ctx, b->nodes);
    ut__free(ctx, b->wl);
    ut__free(ctx, b->np);
    ut__free(ctx, b->fr);
    ut__free(ctx, b->bk);
    ut__free(ctx, b->tasks);
}

static ut_status push_id(ut_context *ctx, size_t **a, size_t *n, size_t *cap, size_t id)
{
    ut_status st = ut__grow(ctx, (void **)a, cap, *n + 1, sizeof **a);
    if (st == UT_OK)
        (*a)[(*n)++] = id;
    return st;
}

/* Heuristic 1: among up to 8 candidates spread evenly over the list (the first is the lowest-
 * numbered), the one whose plane splits the fewest polygons, counted over the whole list when
 * it holds <= 512, else over 512 evenly spaced ones; ties go to the lower-numbered. */
static size_t choose_root(const ord *o, const size_t *l, size_t m, int heuristic)
{
    size_t best = l[0], best_splits = (size_t)-1, c, j, ns = m <= 512 ? m : 512;
    size_t nc = m < 8 ? m : 8;
    if (heuristic != 1)
        return l[0];
    for (c = 0; c < nc; c++) {
        size_t cand = l[c * m / nc], splits = 0;
        for (j = 0; j < ns && splits < best_splits; j++) {
            size_t q = l[j * m / ns];
            if (q != cand && ut__ord_straddles(o, q, cand))
                splits++;
        }
        if (splits < best_splits) {
            best_splits = splits;
            best = cand;
        }
    }
    return best;
}

static ut_status bsp_build(ord *o, bsp *b, int heuristic, bool *capped)
{
    ut_context *ctx = o->ctx;
    ut_status st;
    size_t i;
    *capped = false;
    if ((st = ut__grow(ctx, (void **)&b->wl, &b->cap_wl, o->n ? o->n : 1, sizeof *b->wl)) !=
        UT_OK)
        return st;
    for (i = 0; i < o->n; i++)
        b->wl[i] = i;
    if (!o->n)
        return UT_OK;
    if ((st = ut__grow(ctx, (void **)&b->tasks, &b->cap_tasks, 1, sizeof *b->tasks)) != UT_OK)
        return st;
    b->tasks[b->n_tasks++] = (btask){ 0, o->n, NIL, 1, 0 };
    while (b->n_tasks) {
        btask t = b->tasks[--b->n_tasks];
        size_t m = t.hi - t.lo, root, node, nf = 0, nbk = 0, first = b->n_np;
        if ((st = ut__grow(ctx, (void **)&b->nodes, &b->cap_nodes, b->n_nodes + 1,
                           sizeof *b->nodes)) != UT_OK)
            return st;
        node = b->n_nodes++;
        if (t.parent != NIL) {
            if (t.side)
                b->nodes[t.parent].back = node;
            else
                b->nodes[t.parent].front = node;
        }
        o->st->depth = t.depth > o->st->depth ? t.depth : o->st->depth;
        root = choose_root(o, &b->wl[t.lo], m, heuristic);
        for (i = t.lo; i < t.hi; i++) {
            size_t q = b->wl[i];
            int c[3], cls = q == root ? 0 : ut__ord_classify(o, &o->p[q], &o->p[root], NULL, c);
            if (cls == 0)
                st = push_id(ctx, &b->np, &b->n_np, &b->cap_np, q);
            else if (cls == FRONT_BIT)
                st = push_id(ctx, &b->fr, &nf, &b->cap_fr, q);
            else if (cls == BACK_BIT)
                st = push_id(ctx, &b->bk, &nbk, &b->cap_bk, q);
            else {
                size_t pf, pb, k, base = o->n;
                bool split;
                if (o->st->splits >= o->max_splits) {
                    *capped = true;
                    return UT_OK;
                }
                if ((st = ut__ord_split(o, q, root, &split, &pf, &pb)) != UT_OK)
                    return st;
                for (k = 0; k < pf && st == UT_OK; k++)
                    st = push_id(ctx, &b->fr, &nf, &b->cap_fr, base + k);
                for (k = 0; k < pb && st == UT_OK; k++)
                    st = push_id(ctx, &b->bk, &nbk, &b->cap_bk, base + pf + k);
            }
            if (st != UT_OK)
                return st;
        }
        b->nodes[node] = (bnode){ root, first, b->n_np - first, NIL, NIL };
        if ((st = ut__grow(ctx, (void **)&b->wl, &b->cap_wl, t.lo + nf + nbk,
                           sizeof *b->wl)) != UT_OK ||
            (st = ut__grow(ctx, (void **)&b->tasks, &b->cap_tasks, b->n_tasks + 2,
                           sizeof *b->tasks)) != UT_OK)
            return st;
        if (nf)
            memcpy(&b->wl[t.lo], b->fr, nf * sizeof *b->wl);
        if (nbk)
            memcpy(&b->wl[t.lo + nf], b->bk, nbk * sizeof *b->wl);
        /* the back range lies on top of the stack of ranges: pushed last, processed first */
        if (nf)
            b->tasks[b->n_tasks++] = (btask){ t.lo, t.lo + nf, node, t.depth + 1, 0 };
        if (nbk)
            b->tasks[b->n_tasks++] = (btask){ t.lo + nf, t.lo + nf + nbk, node, t.depth + 1, 1 };
    }
    return UT_OK;
}

/* Back to front for a viewer at z = -infinity (on every plane's positive side): the far
 * (back) subtree, the node's own polygons in descending input order (the lowest-numbered of
 * coplanar faces is drawn last and wins, as with the Z-buffer), then the near subtree. */
static ut_status bsp_draw(ord *o, bsp *b)
{
    ut_context *ctx = o->ctx;
    size_t *stack = NULL, n = 0, cap = 0;
    ut_status st = UT_OK;
    if (!b->n_nodes)
        return UT_OK;
    /* entries: node * 2 + stage (0: descend into back, 1: draw, then descend into front) */
    if ((st = push_id(ctx, &stack, &n, &cap, 0)) != UT_OK)
        return st;
    while (n && st == UT_OK) {
        size_t e = stack[--n], nd = e / 2;
        const bnode *bn = &b->nodes[nd];
        if (e % 2 == 0) {
            st = push_id(ctx, &stack, &n, &cap, nd * 2 + 1);
            if (st == UT_OK && bn->back != NIL)
                st = push_id(ctx, &stack, &n, &cap, bn->back * 2);
        } else {
            size_t k;
            for (k = bn->count; k-- > 0 && st == UT_OK;)
                st = ut__ord_emit(o, &o->p[b->np[bn->first + k]]);
            if (st == UT_OK && bn->front != NIL)
                st = push_id(ctx, &stack, &n, &cap, bn->front * 2);
        }
    }
    ut__free(ctx, stack);
    return st;
}

ut_status ut__order_bsp(ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                        int n_attr, int heuristic, ut__rtri **out, size_t *n_out,
                        ut__order_stats *stats)
{
    ord o;
    bsp b;
    ut__order_stats dummy;
    ut_status st;
    bool capped;
    *out = NULL;
    *n_out = 0;
    if (!stats)
        stats = &dummy;
    memset(&b, 0, sizeof b);
    if (heuristic < 0 || heuristic > 1) {
        memset(stats, 0, sizeof *stats);
        return ut__fail(ctx, UT_ERR_RANGE, "bsp heuristic %d is out of range (0..1)", heuristic);
    }
    if ((st = ut__ord_init(&o, ctx, in, n, interp, n_attr, stats)) != UT_OK)
        goto fail;
    {
        size_t n_in = o.n;
        if ((st = bsp_build(&o, &b, heuristic, &capped)) != UT_OK)
            goto fail;
        stats->nodes = b.n_nodes;
        if (capped) {
            size_t i, *ids;
            ut__ord_warn(&o, "bsp: split limit reached, drawing in plain depth order");
            ids = ut__calloc(ctx, n_in ? n_in : 1, sizeof *ids);
            if (!ids) {
                st = ut__nomem(ctx, "the BSP fallback list");
                goto fail;
            }
            for (i = 0; i < n_in; i++)
                ids[i] = i;
            st = ut__ord_emit_sorted(&o, ids, n_in);
            ut__free(ctx, ids);
        } else {
            st = bsp_draw(&o, &b);
        }
        if (st != UT_OK)
            goto fail;
    }
    bsp_free(ctx, &b);
    return ut__ord_finish(&o, out, n_out);
fail:
    bsp_free(ctx, &b);
    ut__ord_free(&o);
    return st;
}
