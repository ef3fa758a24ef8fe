/* src/raster/order.c: visibility by drawing order for the raster modes: the painter's algorithm
 * with the Newell-Newell-Sancha tests, and BSP trees (Fuchs, Kedem, Naylor 1980), both splitting
 * polygons.  Screen space (x, y raster px, z in [0, 1]): perspective maps planes to planes and z
 * is affine there, so plane tests and splits are exact up to rounding; the viewer is at
 * z = -infinity.  "On a plane" is a first-order rounding bound with EPS = 2^-22 (side()).
 * Output is back to front (test/unit/test_visibility.c checks it against the Z-buffer). */
#include "raster.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NIL ((size_t)-1)
/* Each screen coordinate is taken to be off by up to 2 EPS S (S: the largest magnitude on that
 * axis), 4 to 8 float spacings: they come from a few float operations (divide, viewport).  A
 * looser band orders nearly touching surfaces by index instead of depth: at 2^-19 the teapot
 * differs from the Z-buffer on 0.1 % (painter) and 0.5 % (BSP) of its pixels, at 2^-22 on
 * 0.003 % and 0.016 % (docs/rendering.md). */
#define EPS (1.0 / 4194304.0)
#define FRONT_BIT 1           /* some vertex strictly on the viewer's side */
#define BACK_BIT 2            /* some vertex strictly on the far side */

/* A convex screen-space piece (always a triangle here) with its supporting plane.  Pieces of
 * a split keep their parent's plane, so the pieces of one polygon are exactly coplanar. */
typedef struct poly {
    ut__rtri t;
    double   n[3], o[3];      /* plane: s(p) = n . (p - o); n[2] < 0, so s > 0 faces the viewer */
    double   b[3];            /* per-axis rounding bound of n (side_tol) */
    double   ext[3];          /* extent of the polygon that defined the plane */
    double   tol_max;         /* the largest tolerance side() can give for this plane */
    double   area2;           /* signed doubled area in x, y */
    uint32_t idx;             /* input index; pieces keep their original's */
} poly;

/* What the painter's scan touches, kept small and apart from the polygons (cache). */
typedef struct phot {
    float  lo[3], hi[3];      /* extents (exact: the coordinates are floats) */
    size_t next, prev;        /* painter's list */
    bool   marked;            /* painter: moved to the front once */
} phot;

typedef struct ord {
    ut_context      *ctx;
    ut__interp       interp;
    int              n_attr;
    double           S[3];    /* coordinate magnitudes: max |x|, |y|, |z| over the input */
    poly            *p;
    phot            *h;       /* h[i] belongs to p[i] */
    size_t           n, cap, cap_h;
    size_t           max_splits;
    ut__order_stats *st;
    ut__rtri        *out;
    size_t           n_out, cap_out;
} ord;

static double vc(const ut__rvert *v, int k) { return k == 0 ? v->x : k == 1 ? v->y : v->z; }

/* Fill a pool entry from t; false (nothing appended) if t is degenerate in x, y or not
 * finite.  parent: inherit its plane (a piece of a split). */
static ut_status add_poly(ord *o, const ut__rtri *t, uint32_t idx, const poly *parent,
                          bool *added)
{
    poly q;
    phot hq;
    double e1[3], e2[3], a2;
    int k, j;
    *added = false;
    for (k = 0; k < 3; k++)
        if (!isfinite(t->v[k].x) || !isfinite(t->v[k].y) || !isfinite(t->v[k].z) ||
            !isfinite(t->v[k].inv_w))
            return UT_OK;
    for (k = 0; k < 3; k++) {
        e1[k] = vc(&t->v[1], k) - vc(&t->v[0], k);
        e2[k] = vc(&t->v[2], k) - vc(&t->v[0], k);
    }
    a2 = e1[0] * e2[1] - e1[1] * e2[0];
    if (a2 == 0 || !isfinite(a2))
        return UT_OK;
    memset(&q, 0, sizeof q);
    q.t = *t;
    q.area2 = a2;
    q.idx = idx;
    memset(&hq, 0, sizeof hq);
    hq.next = hq.prev = NIL;
    for (k = 0; k < 3; k++) {
        float c0 = k == 0 ? t->v[0].x : k == 1 ? t->v[0].y : t->v[0].z;
        hq.lo[k] = hq.hi[k] = c0;
        for (j = 1; j < 3; j++) {
            float c = k == 0 ? t->v[j].x : k == 1 ? t->v[j].y : t->v[j].z;
            hq.lo[k] = c < hq.lo[k] ? c : hq.lo[k];
            hq.hi[k] = c > hq.hi[k] ? c : hq.hi[k];
        }
    }
    if (parent) {
        memcpy(q.n, parent->n, sizeof q.n);
        memcpy(q.o, parent->o, sizeof q.o);
        memcpy(q.b, parent->b, sizeof q.b);
        memcpy(q.ext, parent->ext, sizeof q.ext);
        q.tol_max = parent->tol_max;
    } else {
        double s = a2 > 0 ? -1 : 1;   /* orient n[2] = -|a2| < 0: towards the viewer */
        const double *S = o->S;
        q.n[0] = s * (e1[1] * e2[2] - e1[2] * e2[1]);
        q.n[1] = s * (e1[2] * e2[0] - e1[0] * e2[2]);
        q.n[2] = s * a2;
        for (k = 0; k < 3; k++) {
            q.o[k] = vc(&t->v[0], k);
            q.ext[k] = (double)hq.hi[k] - hq.lo[k];
        }
        /* |error of n_i| <~ u * b_i with each coordinate off by u * S (first order) */
        q.b[0] = 2 * (S[1] * (fabs(e1[2]) + fabs(e2[2])) + S[2] * (fabs(e1[1]) + fabs(e2[1])));
        q.b[1] = 2 * (S[2] * (fabs(e1[0]) + fabs(e2[0])) + S[0] * (fabs(e1[2]) + fabs(e2[2])));
        q.b[2] = 2 * (S[0] * (fabs(e1[1]) + fabs(e2[1])) + S[1] * (fabs(e1[0]) + fabs(e2[0])));
        q.tol_max = EPS * (2 * (fabs(q.n[0]) * S[0] + fabs(q.n[1]) * S[1] + fabs(q.n[2]) * S[2]) +
                           q.ext[0] * q.b[0] + q.ext[1] * q.b[1] + q.ext[2] * q.b[2]);
    }
    if (o->n == (size_t)UINT32_MAX)
        return ut__fail(o->ctx, UT_ERR_RANGE, "visibility order: too many polygons");
    {
        ut_status st = ut__grow(o->ctx, (void **)&o->p, &o->cap, o->n + 1, sizeof *o->p);
        if (st == UT_OK)
            st = ut__grow(o->ctx, (void **)&o->h, &o->cap_h, o->n + 1, sizeof *o->h);
        if (st != UT_OK)
            return st;
    }
    o->h[o->n] = hq;
    o->p[o->n++] = q;
    *added = true;
    return UT_OK;
}

/* Signed distance (scaled by |n|) of vertex v from pl's plane, and its tolerance: the first-
 * order bound of the error of n . (p - o) when every coordinate is off by up to EPS * S_axis:
 * from p and o, 2 EPS sum |n_i| S_i, and from n's own error, EPS b_i per unit of |p_i - o_i|,
 * the latter counted only out to the plane polygon's extent.  Farther out the sign decides:
 * a plane's tilt is not forgiven across the screen (a wrong "on" misplaces a polygon, a wrong
 * side costs at most a needless split).  |s| <= tol counts as on the plane. */
static double dmin(double a, double b) { return a < b ? a : b; }

static double side(const poly *pl, const ut__rvert *v, const double S[3], double *tol)
{
    double d0 = v->x - pl->o[0], d1 = v->y - pl->o[1], d2 = v->z - pl->o[2];
    double s = pl->n[0] * d0 + pl->n[1] * d1 + pl->n[2] * d2;
    if (fabs(s) > pl->tol_max) {      /* decided whatever the point: skip the bound */
        *tol = pl->tol_max;
        return s;
    }
    *tol = EPS * (2 * (fabs(pl->n[0]) * S[0] + fabs(pl->n[1]) * S[1] + fabs(pl->n[2]) * S[2]) +
                  dmin(fabs(d0), pl->ext[0]) * pl->b[0] + dmin(fabs(d1), pl->ext[1]) * pl->b[1] +
                  dmin(fabs(d2), pl->ext[2]) * pl->b[2]);
    return s;
}

/* FRONT_BIT | BACK_BIT of a's vertices against pl's plane (0: coplanar). */
static int classify(const ord *o, const poly *a, const poly *pl, double s[3], int c[3])
{
    int k, bits = 0;
    for (k = 0; k < 3; k++) {
        double tol, v = side(pl, &a->t.v[k], o->S, &tol);
        c[k] = v > tol ? 1 : v < -tol ? -1 : 0;
        if (s)
            s[k] = v;
        bits |= c[k] > 0 ? FRONT_BIT : c[k] < 0 ? BACK_BIT : 0;
    }
    return bits;
}

/* Do the x, y projections of a and b share interior points?  Separating axes: two convex
 * polygons are disjoint iff one of their edges separates them.  Touching (within the edge
 * function's rounding bound, EPS-scaled) is not overlapping. */
static bool overlap2d(const ord *o, const poly *a, const poly *b)
{
    int pass, k, j;
    for (pass = 0; pass < 2; pass++) {
        const poly *t = pass ? b : a, *u = pass ? a : b;
        double sg = t->area2 > 0 ? 1 : -1;
        for (k = 0; k < 3; k++) {
            const ut__rvert *p0 = &t->t.v[k], *p1 = &t->t.v[(k + 1) % 3];
            double ex = (double)p1->x - p0->x, ey = (double)p1->y - p0->y;
            bool separated = true;
            for (j = 0; j < 3 && separated; j++) {
                double dx = (double)u->t.v[j].x - p0->x, dy = (double)u->t.v[j].y - p0->y;
                double w = sg * (ex * dy - ey * dx);
                double tol = EPS * 2 * ((fabs(ex) + fabs(dx)) * o->S[1] +
                                        (fabs(ey) + fabs(dy)) * o->S[0]);
                if (w > tol)
                    separated = false;
            }
            if (separated)
                return false;
        }
    }
    return true;
}

/* Newell-Newell-Sancha: may a be drawn before b (a never hides b)?  In order: b entirely
 * nearer in z; x or y extents disjoint; a wholly behind b's plane; b wholly in front of a's
 * plane; projections disjoint.  Coplanar pairs (either one lies in the other's plane): the
 * higher input index goes first, so the lower-numbered face is drawn last and wins, as the
 * Z-buffer's "less" test keeps the first of exactly equal depths. */
static bool can_precede(const ord *o, size_t ai, size_t bi)
{
    const poly *a = &o->p[ai], *b = &o->p[bi];
    const phot *ha = &o->h[ai], *hb = &o->h[bi];
    double tx = EPS * 2 * o->S[0], ty = EPS * 2 * o->S[1], tz = EPS * 2 * o->S[2];
    int ab, ba, c[3];
    if (hb->hi[2] <= ha->lo[2] + tz)
        return true;
    if (ha->hi[0] <= hb->lo[0] + tx || hb->hi[0] <= ha->lo[0] + tx)
        return true;
    if (ha->hi[1] <= hb->lo[1] + ty || hb->hi[1] <= ha->lo[1] + ty)
        return true;
    ab = classify(o, a, b, NULL, c);
    ba = classify(o, b, a, NULL, c);
    if (ab == 0 || ba == 0) {
        if (a->idx >= b->idx)
            return true;
    } else {
        if (!(ab & FRONT_BIT))
            return true;      /* a behind (or on) b's plane */
        if (!(ba & BACK_BIT))
            return true;      /* b in front of (or on) a's plane */
    }
    return !overlap2d(o, a, b);
}

static void lerp_vert(const ord *o, const ut__rvert *a, const ut__rvert *b, double t,
                      ut__rvert *m)
{
    double iw = a->inv_w + t * ((double)b->inv_w - a->inv_w);
    int k;
    m->x = (float)(a->x + t * ((double)b->x - a->x));
    m->y = (float)(a->y + t * ((double)b->y - a->y));
    m->z = (float)(a->z + t * ((double)b->z - a->z));
    m->inv_w = (float)iw;
    for (k = 0; k < UT__RA_MAX; k++) {
        if (k >= o->n_attr)
            m->a[k] = 0;
        else if (o->interp == UT__INTERP_PERSPECTIVE && iw != 0) {
            /* a/w is affine in screen space: the perspective-correct interpolant is kept */
            double qa = (double)a->a[k] * a->inv_w, qb = (double)b->a[k] * b->inv_w;
            m->a[k] = (float)((qa + t * (qb - qa)) / iw);
        } else {
            m->a[k] = (float)(a->a[k] + t * ((double)b->a[k] - a->a[k]));
        }
    }
}

/* Split pool entry ai by the plane of pool entry pi.  The pieces (fans, in ai's plane) are
 * appended to the pool: the front (viewer side) ones first, *nf of them, then *nb back ones;
 * degenerate pieces are dropped.  *split is false (nothing appended) if ai does not straddle
 * the plane. */
static ut_status split_poly(ord *o, size_t ai, size_t pi, bool *split, size_t *nf, size_t *nb)
{
    poly a = o->p[ai];
    ut__rvert fv[4], bv[4];
    double s[3];
    int c[3], k, f = 0, b = 0, pass;
    ut_status st;
    *nf = *nb = 0;
    *split = false;
    if (classify(o, &a, &o->p[pi], s, c) != (FRONT_BIT | BACK_BIT))
        return UT_OK;
    for (k = 0; k < 3; k++) {
        int j = (k + 1) % 3;
        if (c[k] >= 0)
            fv[f++] = a.t.v[k];
        if (c[k] <= 0)
            bv[b++] = a.t.v[k];
        if (c[k] * c[j] < 0) {
            /* one crossing point, computed once, shared by both pieces (watertight) */
            ut__rvert m;
            lerp_vert(o, &a.t.v[k], &a.t.v[j], s[k] / (s[k] - s[j]), &m);
            fv[f++] = m;
            bv[b++] = m;
        }
    }
    o->st->splits++;
    *split = true;
    for (pass = 0; pass < 2; pass++) {
        const ut__rvert *v = pass ? bv : fv;
        int nv = pass ? b : f;
        for (k = 1; k + 1 < nv; k++) {
            ut__rtri t = a.t;
            bool added;
            t.v[0] = v[0];
            t.v[1] = v[k];
            t.v[2] = v[k + 1];
            if ((st = add_poly(o, &t, a.idx, &a, &added)) != UT_OK)
                return st;
            if (added)
                (*(pass ? nb : nf))++;
        }
    }
    return UT_OK;
}

static ut_status emit(ord *o, const poly *q)
{
    ut_status st = ut__grow(o->ctx, (void **)&o->out, &o->cap_out, o->n_out + 1, sizeof *o->out);
    if (st != UT_OK)
        return st;
    o->out[o->n_out++] = q->t;
    o->st->polygons_out++;
    return UT_OK;
}

static void warn(ord *o, const char *what)
{
    o->st->warnings++;
    if (o->ctx->log_fn)
        o->ctx->log_fn(o->ctx->log_user, what);
}

/* Scale, stats, pool of the non-degenerate input. */
static ut_status ord_init(ord *o, ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                          int n_attr, ut__order_stats *st)
{
    size_t i;
    int k, j;
    ut_status s;
    memset(o, 0, sizeof *o);
    memset(st, 0, sizeof *st);
    o->ctx = ctx;
    o->interp = interp;
    o->n_attr = n_attr < 0 ? 0 : n_attr > UT__RA_MAX ? UT__RA_MAX : n_attr;
    o->st = st;
    o->max_splits = n < ((size_t)-1 - 1024) / 16 ? 16 * n + 1024 : (size_t)-1;
    o->S[0] = o->S[1] = o->S[2] = 1e-30;
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++) {
                double c = fabs(vc(&in[i].v[k], j));
                if (isfinite(c) && c > o->S[j])
                    o->S[j] = c;
            }
    if (n > (size_t)UINT32_MAX)
        return ut__fail(ctx, UT_ERR_RANGE, "visibility order: too many triangles (%lu)",
                        (unsigned long)n);
    for (i = 0; i < n; i++) {
        bool added;
        if ((s = add_poly(o, &in[i], (uint32_t)i, NULL, &added)) != UT_OK)
            return s;
        if (!added)
            st->dropped++;
    }
    return UT_OK;
}

static void ord_free(ord *o)
{
    ut__free(o->ctx, o->p);
    ut__free(o->ctx, o->h);
    ut__free(o->ctx, o->out);
}

static ut_status ord_finish(ord *o, ut__rtri **out, size_t *n_out)
{
    *out = o->out;
    *n_out = o->n_out;
    o->out = NULL;
    ord_free(o);
    return UT_OK;
}

/* Plain order: farthest zmax first, then input index. */
typedef struct zkey { double z; uint32_t idx; size_t id; } zkey;

static int zkey_cmp(const void *pa, const void *pb)
{
    const zkey *a = pa, *b = pb;
    if (a->z != b->z)
        return a->z > b->z ? -1 : 1;
    if (a->idx != b->idx)
        return a->idx < b->idx ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

/* Emit ids[0..m) (pool entries) sorted far to near by zmax. */
static ut_status emit_sorted(ord *o, const size_t *ids, size_t m)
{
    zkey *k = ut__calloc(o->ctx, m ? m : 1, sizeof *k);
    size_t i;
    ut_status st = UT_OK;
    if (!k)
        return ut__nomem(o->ctx, "the depth-sort keys");
    for (i = 0; i < m; i++) {
        k[i].z = o->h[ids[i]].hi[2];
        k[i].idx = o->p[ids[i]].idx;
        k[i].id = ids[i];
    }
    qsort(k, m, sizeof *k, zkey_cmp);
    for (i = 0; i < m && st == UT_OK; i++)
        st = emit(o, &o->p[k[i].id]);
    ut__free(o->ctx, k);
    return st;
}

/* ---- painter ---- */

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
    ut_status st = split_poly(o, ai, pi, done, &nf, &nb);
    if (st != UT_OK || !*done)
        return st;
    pl_unlink(o, L, ai);
    for (i = first; i < o->n; i++)
        pl_insert_sorted(o, L, i);
    return UT_OK;
}

static bool straddles(const ord *o, size_t a, size_t pl)
{
    int c[3];
    return classify(o, &o->p[a], &o->p[pl], NULL, c) == (FRONT_BIT | BACK_BIT);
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
    if (straddles(o, P, Q))
        return pl_split(o, L, P, Q, done);
    if (straddles(o, Q, P))
        return pl_split(o, L, Q, P, done);
    for (a = L->head; a != NIL && a != L->sorted && na < 64; a = o->h[a].next, na++)
        for (b = L->head, nb = 0; b != NIL && b != L->sorted && nb < 64; b = o->h[b].next, nb++)
            if (a != b && extents_overlap(&o->h[a], &o->h[b]) && straddles(o, a, b))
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
    if ((st = ord_init(&o, ctx, in, n, interp, n_attr, stats)) != UT_OK)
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
    qsort(keys, o.n, sizeof *keys, zkey_cmp);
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
                can_precede(&o, P, Q))
                continue;
            if (!o.h[Q].marked && can_precede(&o, Q, P)) {
                pl_unlink(&o, &L, Q);
                pl_insert_before(&o, &L, Q, L.head);
                o.h[Q].marked = true;
                acted = true;
                break;
            }
            if (stats->splits >= o.max_splits) {
                /* bounded work: what is left goes out in plain depth order */
                size_t m = 0, j, *ids;
                warn(&o, "painter: split limit reached, the rest is drawn in depth order");
                for (j = L.head; j != NIL; j = o.h[j].next)
                    m++;
                ids = ut__calloc(ctx, m ? m : 1, sizeof *ids);
                if (!ids) {
                    st = ut__nomem(ctx, "the painter's fallback list");
                    goto fail;
                }
                for (m = 0, j = L.head; j != NIL; j = o.h[j].next)
                    ids[m++] = j;
                st = emit_sorted(&o, ids, m);
                ut__free(ctx, ids);
                if (st != UT_OK)
                    goto fail;
                return ord_finish(&o, out, n_out);
            }
            if ((st = pl_resolve(&o, &L, P, Q, &acted)) != UT_OK)
                goto fail;
            if (acted)
                break;
            /* no split separates them (rounding): accept P before Q */
            warn(&o, "painter: an unresolvable pair was drawn in depth order");
        }
        if (acted)
            continue;
        if ((st = emit(&o, &o.p[P])) != UT_OK)
            goto fail;
        pl_unlink(&o, &L, P);
    }
    return ord_finish(&o, out, n_out);
fail:
    ut__free(ctx, keys);
    ord_free(&o);
    return st;
}

/* ---- BSP ---- */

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
            if (q != cand && straddles(o, q, cand))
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
            int c[3], cls = q == root ? 0 : classify(o, &o->p[q], &o->p[root], NULL, c);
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
                if ((st = split_poly(o, q, root, &split, &pf, &pb)) != UT_OK)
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
                st = emit(o, &o->p[b->np[bn->first + k]]);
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
    if ((st = ord_init(&o, ctx, in, n, interp, n_attr, stats)) != UT_OK)
        goto fail;
    {
        size_t n_in = o.n;
        if ((st = bsp_build(&o, &b, heuristic, &capped)) != UT_OK)
            goto fail;
        stats->nodes = b.n_nodes;
        if (capped) {
            size_t i, *ids;
            warn(&o, "bsp: split limit reached, drawing in plain depth order");
            ids = ut__calloc(ctx, n_in ? n_in : 1, sizeof *ids);
            if (!ids) {
                st = ut__nomem(ctx, "the BSP fallback list");
                goto fail;
            }
            for (i = 0; i < n_in; i++)
                ids[i] = i;
            st = emit_sorted(&o, ids, n_in);
            ut__free(ctx, ids);
        } else {
            st = bsp_draw(&o, &b);
        }
        if (st != UT_OK)
            goto fail;
    }
    bsp_free(ctx, &b);
    return ord_finish(&o, out, n_out);
fail:
    bsp_free(ctx, &b);
    ord_free(&o);
    return st;
}
