/* src/raster/order.c: visibility by drawing order for the raster modes: the painter's algorithm
 * with the Newell-Newell-Sancha tests, and BSP trees (Fuchs, Kedem, Naylor 1980), both splitting
 * polygons.  Screen space (x, y raster px, z in [0, 1]): perspective maps planes to planes and z
 * is affine there, so plane tests and splits are exact up to rounding; the viewer is at
 * z = -infinity.  "On a plane" is a first-order rounding bound with EPS = 2^-22 (side()).
 * Output is back to front (test/unit/test_visibility.c checks it against the Z-buffer). */
#include "order_impl.h"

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
int ut__ord_classify(const ord *o, const poly *a, const poly *pl, double s[3], int c[3])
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
bool ut__ord_can_precede(const ord *o, size_t ai, size_t bi)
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
    ab = ut__ord_classify(o, a, b, NULL, c);
    ba = ut__ord_classify(o, b, a, NULL, c);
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
ut_status ut__ord_split(ord *o, size_t ai, size_t pi, bool *split, size_t *nf, size_t *nb)
{
    poly a = o->p[ai];
    ut__rvert fv[4], bv[4];
    double s[3];
    int c[3], k, f = 0, b = 0, pass;
    ut_status st;
    *nf = *nb = 0;
    *split = false;
    if (ut__ord_classify(o, &a, &o->p[pi], s, c) != (FRONT_BIT | BACK_BIT))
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

ut_status ut__ord_emit(ord *o, const poly *q)
{
    ut_status st = ut__grow(o->ctx, (void **)&o->out, &o->cap_out, o->n_out + 1, sizeof *o->out);
    if (st != UT_OK)
        return st;
    o->out[o->n_out++] = q->t;
    o->st->polygons_out++;
    return UT_OK;
}

void ut__ord_warn(ord *o, const char *what)
{
    o->st->warnings++;
    if (o->ctx->log_fn)
        o->ctx->log_fn(o->ctx->log_user, what);
}

/* Scale, stats, pool of the non-degenerate input. */
ut_status ut__ord_init(ord *o, ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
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

void ut__ord_free(ord *o)
{
    ut__free(o->ctx, o->p);
    ut__free(o->ctx, o->h);
    ut__free(o->ctx, o->out);
}

ut_status ut__ord_finish(ord *o, ut__rtri **out, size_t *n_out)
{
    *out = o->out;
    *n_out = o->n_out;
    o->out = NULL;
    ut__ord_free(o);
    return UT_OK;
}

/* Plain order: farthest zmax first, then input index. */
int ut__ord_zkey_cmp(const void *pa, const void *pb)
{
    const zkey *a = pa, *b = pb;
    if (a->z != b->z)
        return a->z > b->z ? -1 : 1;
    if (a->idx != b->idx)
        return a->idx < b->idx ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

/* Emit ids[0..m) (pool entries) sorted far to near by zmax. */
ut_status ut__ord_emit_sorted(ord *o, const size_t *ids, size_t m)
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
    qsort(k, m, sizeof *k, ut__ord_zkey_cmp);
    for (i = 0; i < m && st == UT_OK; i++)
        st = ut__ord_emit(o, &o->p[k[i].id]);
    ut__free(o->ctx, k);
    return st;
}

bool ut__ord_straddles(const ord *o, size_t a, size_t pl)
{
    int c[3];
    return ut__ord_classify(o, &o->p[a], &o->p[pl], NULL, c) == (FRONT_BIT | BACK_BIT);
}
