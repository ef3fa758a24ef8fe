/* src/raster/painter.c: the painter's algorithm (ut__order_painter): polygons sorted by
 * their farthest depth, then each checked against the ones it overlaps in depth with the
 * Newell-Newell-Sancha tests, moved behind one that must be drawn first, or split by its
 * plane when the pair cycles. */
#include "order_impl.h"

/* The list: marked (moved) polygons first, then the unmarked ones sorted by zmax, far first. */
typedef struct plist { size_t head, tail, sorted; } plist;

static void pl_unlink(ord *o, plist *L, size_t i)
{
    phot *q = &o->h[i];
    if (L->sorted == i)
        L->sorted = q->next;
    if (q->prev != NIL)
        o->h[q->prev].next = q->next;
    else
        L->head = q->next;
    if (q->next != NIL)
        o->h[q->next].prev = q->prev;
    else
        L->tail = q->prev;
    q->next = q->prev = NIL;
}

/* Insert i before node at (NIL: at the tail). */
static void pl_insert_before(ord *o, plist *L, size_t i, size_t at)
{
    phot *q = &o->h[i];
    q->next = at;
    q->prev = at == NIL ? L->tail : o->h[at].prev;
    if (q->prev != NIL)
        o->h[q->prev].next = i;
    else
        L->head = i;
    if (at != NIL)
        o->h[at].prev = i;
    else
        L->tail = i;
}

static void pl_insert_sorted(ord *o, plist *L, size_t i)
{
    size_t at = L->sorted;
    while (at != NIL && o->h[at].hi[2] >= o->h[i].hi[2])
        at = o->h[at].next;
    pl_insert_before(o, L, i, at);
    if (at == L->sorted)
        L->sorted = i;
}

/* Replace pool entry ai in the list by its pieces split by pi's plane; *done false if ai does
 * not straddle that plane. */
static ut_status pl_split(ord *o, plist *L, size_t ai, size_t pi, bool *done)
{
    size_t nf, nb, first = o->n, i;
    ut_status st = ut__ord_split(o, ai, pi, done, &nf, &nb);
    if (st != UT_OK || !*done)
        return st;
    pl_unlink(o, L, ai);
    for (i = first; i < o->n; i++)
        pl_insert_sorted(o, L, i);
    return UT_OK;
}

static bool extents_overlap(const phot *a, const phot *b)
{
    return a->lo[0] < b->hi[0] && b->lo[0] < a->hi[0] && a->lo[1] < b->hi[1] &&
           b->lo[1] < a->hi[1];
}

/* A cycle (Q moved once already) or interpenetration (neither order provable): split P by
 * Q's plane if P straddles it, else Q by P's; else the cycle runs through other polygons:
 * split the first straddling pair among the moved polygons (the list's front, P included when
 * it was moved; at most 64 of them).  *done false: nothing to split. */
static ut_status pl_resolve(ord *o, plist *L, size_t P, size_t Q, bool *done)
{
    size_t a, b;
    int na = 0, nb;
    *done = false;
    if (ut__ord_straddles(o, P, Q))
        return pl_split(o, L, P, Q, done);
    if (ut__ord_straddles(o, Q, P))
        return pl_split(o, L, Q, P, done);
    for (a = L->head; a != NIL && a != L->sorted && na < 64; a = o->h[a].next, na++)
        for (b = L->head, nb = 0; b != NIL && b != L->sorted && nb < 64; b = o->h[b].next, nb++)
            if (a != b && extents_overlap(&o->h[a], &o->h[b]) && ut__ord_straddles(o, a, b))
                return pl_split(o, L, a, b, done);
    return UT_OK;
}

ut_status ut__order_painter(ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                            int n_attr, ut__rtri **out, size_t *n_out, ut__order_stats *stats)
{
    ord o;
    ut__order_stats dummy;
    ut_status st;
    plist L;
    size_t i;
    zkey *keys = NULL;
    *out = NULL;
    *n_out = 0;
    if (!stats)
        stats = &dummy;
    if ((st = ut__ord_init(&o, ctx, in, n, interp, n_attr, stats)) != UT_OK)
        goto fail;
    /* the initial depth sort: farthest zmax first */
    keys = ut__calloc(ctx, o.n ? o.n : 1, sizeof *keys);
    if (!keys) {
        st = ut__nomem(ctx, "the depth-sort keys");
        goto fail;
    }
    for (i = 0; i < o.n; i++) {
        keys[i].z = o.h[i].hi[2];
        keys[i].idx = o.p[i].idx;
        keys[i].id = i;
    }
    qsort(keys, o.n, sizeof *keys, ut__ord_zkey_cmp);
    {
        /* renumber the pool in sorted order: the scans then walk memory forwards */
        poly *p2 = ut__calloc(ctx, o.cap ? o.cap : 1, sizeof *p2);
        phot *h2 = ut__calloc(ctx, o.cap_h ? o.cap_h : 1, sizeof *h2);
        if (!p2 || !h2) {
            ut__free(ctx, p2);
            ut__free(ctx, h2);
            st = ut__nomem(ctx, "the painter's list");
            goto fail;
        }
        for (i = 0; i < o.n; i++) {
            p2[i] = o.p[keys[i].id];
            h2[i] = o.h[keys[i].id];
        }
        ut__free(ctx, o.p);
        ut__free(ctx, o.h);
        o.p = p2;
        o.h = h2;
    }
    L.head = L.tail = L.sorted = NIL;
    for (i = 0; i < o.n; i++)
        pl_insert_before(&o, &L, i, NIL);
    L.sorted = L.head;
    ut__free(ctx, keys);
    keys = NULL;
    while (L.head != NIL) {
        size_t P = L.head, Q;
        bool acted = false;
        double zstop = o.h[P].lo[2] + EPS * 2 * o.S[2];
        double tx = EPS * 2 * o.S[0], ty = EPS * 2 * o.S[1];
        for (Q = o.h[P].next; Q != NIL && !acted; Q = o.h[Q].next) {
            /* the sorted part from here on is entirely nearer than P */
            if (!o.h[Q].marked && o.h[Q].hi[2] <= zstop)
                break;
            stats->tests++;
            /* the extent tests inline (most pairs end here), then the rest */
            if (o.h[Q].hi[0] <= o.h[P].lo[0] + tx || o.h[P].hi[0] <= o.h[Q].lo[0] + tx ||
                o.h[Q].hi[1] <= o.h[P].lo[1] + ty || o.h[P].hi[1] <= o.h[Q].lo[1] + ty ||
                ut__ord_can_precede(&o, P, Q))
                continue;
            if (!o.h[Q].marked && ut__ord_can_precede(&o, Q, P)) {
                pl_unlink(&o, &L, Q);
                pl_insert_before(&o, &L, Q, L.head);
                o.h[Q].marked = true;
                acted = true;
                break;
            }
            if (stats->splits >= o.max_splits) {
                /* bounded work: what is left goes out in plain depth order */
                size_t m = 0, j, *ids;
                ut__ord_warn(&o, "painter: split limit reached, the rest is drawn in depth order");
                for (j = L.head; j != NIL; j = o.h[j].next)
                    m++;
                ids = ut__calloc(ctx, m ? m : 1, sizeof *ids);
                if (!ids) {
                    st = ut__nomem(ctx, "the painter's fallback list");
                    goto fail;
                }
                for (m = 0, j = L.head; j != NIL; j = o.h[j].next)
                    ids[m++] = j;
                st = ut__ord_emit_sorted(&o, ids, m);
                ut__free(ctx, ids);
                if (st != UT_OK)
                    goto fail;
                return ut__ord_finish(&o, out, n_out);
            }
            if ((st = pl_resolve(&o, &L, P, Q, &acted)) != UT_OK)
                goto fail;
            if (acted)
                break;
            /* no split separates them (rounding): accept P before Q */
            ut__ord_warn(&o, "painter: an unresolvable pair was drawn in depth order");
        }
        if (acted)
            continue;
        if ((st = ut__ord_emit(&o, &o.p[P])) != UT_OK)
            goto fail;
        pl_unlink(&o, &L, P);
    }
    return ut__ord_finish(&o, out, n_out);
fail:
    ut__free(ctx, keys);
    ut__ord_free(&o);
    return st;
}
