/* src/geom/wbsp.c: the world-space BSP tree (wbsp.h; Fuchs, Kedem, Naylor 1980): built once
 * over world-space triangles with the fewest-splits root rule, walked back to front for each
 * view by the viewer's side of every plane.  Built and walked without recursion. */
#include "wbsp.h"
#include <math.h>
#include <string.h>

#define WNIL ((size_t)-1)

typedef struct wnode {
    double n[3], d;           /* the root's plane */
    size_t first, count;      /* node polygons: np[first .. first + count) */
    size_t front, back;       /* children or WNIL */
} wnode;

typedef struct wtask { size_t lo, hi, parent, depth; int side; } wtask;

struct ut__wbsp {
    ut__wbsp_piece *pc;
    size_t          n_pc, cap_pc;
    wnode          *nodes;
    size_t          n_nodes, cap_nodes;
    size_t         *np;
    size_t          n_np, cap_np;
    double          tol;
    size_t          splits, max_splits, depth, dropped;
};

/* The build's scratch. */
typedef struct wscratch {
    size_t *wl, *fr, *bk;
    size_t  cap_wl, cap_fr, cap_bk;
    wtask  *tasks;
    size_t  n_tasks, cap_tasks;
} wscratch;

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int side_of(const ut__wbsp *b, const double n[3], double d, const double p[3])
{
    double s = dot3(n, p) - d;
    return s > b->tol ? 1 : s < -b->tol ? -1 : 0;
}

/* FRONT 1 | BACK 2 of piece q's corners against the plane (0: in the plane). */
static int classify(const ut__wbsp *b, const ut__wbsp_piece *q, const double n[3], double d)
{
    int k, c = 0;
    for (k = 0; k < 3; k++) {
        int s = side_of(b, n, d, q->p[k]);
        c |= s > 0 ? 1 : s < 0 ? 2 : 0;
    }
    return c;
}

static ut_status push(ut_context *ctx, size_t **a, size_t *n, size_t *cap, size_t v)
{
    ut_status st = ut__grow(ctx, (void **)a, cap, *n + 1, sizeof **a);
    if (st == UT_OK)
        (*a)[(*n)++] = v;
    return st;
}

/* The candidate of l[0 .. m) whose plane splits the fewest (wbsp.h). */
static size_t choose_root(const ut__wbsp *b, const size_t *l, size_t m)
{
    size_t best = l[0], best_splits = (size_t)-1, c, j;
    size_t ns = m <= UT__WBSP_SAMPLE ? m : UT__WBSP_SAMPLE;
    size_t nc = m < UT__WBSP_CANDIDATES ? m : UT__WBSP_CANDIDATES;
    for (c = 0; c < nc; c++) {
        size_t cand = l[c * m / nc], splits = 0;
        const ut__wbsp_piece *r = &b->pc[cand];
        for (j = 0; j < ns && splits < best_splits; j++) {
            size_t q = l[j * m / ns];
            if (q != cand && classify(b, &b->pc[q], r->n, r->d) == 3)
                splits++;
        }
        if (splits < best_splits) {
            best_splits = splits;
            best = cand;
        }
    }
    return best;
}

typedef struct wvert { double p[3], w[3]; } wvert;

static ut_status add_fan(ut_context *ctx, ut__wbsp *b, const ut__wbsp_piece *src,
                         const wvert *v, int nv, size_t **ids, size_t *n_ids, size_t *cap)
{
    int k;
    ut_status st;
    for (k = 1; k + 1 < nv; k++) {
        ut__wbsp_piece *q;
        int c;
        if ((st = ut__grow(ctx, (void **)&b->pc, &b->cap_pc, b->n_pc + 1, sizeof *b->pc)) !=
            UT_OK)
            return st;
        q = &b->pc[b->n_pc];
        *q = *src;
        for (c = 0; c < 3; c++) {
            const wvert *s = &v[c == 0 ? 0 : k + c - 1];
            memcpy(q->p[c], s->p, sizeof s->p);
            memcpy(q->w[c], s->w, sizeof s->w);
        }
        if ((st = push(ctx, ids, n_ids, cap, b->n_pc)) != UT_OK)
            return st;
        b->n_pc++;
    }
    return UT_OK;
}

/* Split piece qi by the plane: front pieces onto *fr, back ones onto *bk. */
static ut_status split(ut_context *ctx, ut__wbsp *b, size_t qi, const double n[3], double d,
                       wscratch *s, size_t *nf, size_t *nb)
{
    ut__wbsp_piece q = b->pc[qi];
    wvert fv[4], bv[4];
    double sd[3];
    int k, j, nfv = 0, nbv = 0;
    ut_status st;
    for (k = 0; k < 3; k++) {
        int sk = side_of(b, n, d, q.p[k]);
        sd[k] = sk ? dot3(n, q.p[k]) - d : 0;
    }
    for (k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3;
        wvert a;
        memcpy(a.p, q.p[k], sizeof a.p);
        memcpy(a.w, q.w[k], sizeof a.w);
        if (sd[k] >= 0)
            fv[nfv++] = a;
        if (sd[k] <= 0)
            bv[nbv++] = a;
        if ((sd[k] > 0 && sd[k1] < 0) || (sd[k] < 0 && sd[k1] > 0)) {
            /* from the corner on the front side, so both neighbours cut an edge alike */
            int f = sd[k] > 0 ? k : k1, g = f == k ? k1 : k;
            double t = sd[f] / (sd[f] - sd[g]);
            wvert x;
            for (j = 0; j < 3; j++) {
                x.p[j] = q.p[f][j] + t * (q.p[g][j] - q.p[f][j]);
                x.w[j] = q.w[f][j] + t * (q.w[g][j] - q.w[f][j]);
            }
            fv[nfv++] = x;
            bv[nbv++] = x;
        }
    }
    b->splits++;
    if ((st = add_fan(ctx, b, &q, fv, nfv, &s->fr, nf, &s->cap_fr)) != UT_OK)
        return st;
    return add_fan(ctx, b, &q, bv, nbv, &s->bk, nb, &s->cap_bk);
}

/* One subtree: its node, its polygons partitioned, its children's tasks pushed. */
static ut_status build_task(ut_context *ctx, ut__wbsp *b, wscratch *s, wtask t)
{
    size_t i, root, node, nf = 0, nbk = 0, first = b->n_np;
    double n[3], d;
    ut_status st;
    if ((st = ut__grow(ctx, (void **)&b->nodes, &b->cap_nodes, b->n_nodes + 1,
                       sizeof *b->nodes)) != UT_OK)
        return st;
    node = b->n_nodes++;
    if (t.parent != WNIL) {
        if (t.side)
            b->nodes[t.parent].back = node;
        else
            b->nodes[t.parent].front = node;
    }
    b->depth = t.depth > b->depth ? t.depth : b->depth;
    root = choose_root(b, &s->wl[t.lo], t.hi - t.lo);
    memcpy(n, b->pc[root].n, sizeof n);
    d = b->pc[root].d;
    for (i = t.lo; i < t.hi && st == UT_OK; i++) {
        size_t q = s->wl[i];
        int c = q == root ? 0 : classify(b, &b->pc[q], n, d);
        if (c == 0)
            st = push(ctx, &b->np, &b->n_np, &b->cap_np, q);
        else if (c == 1)
            st = push(ctx, &s->fr, &nf, &s->cap_fr, q);
        else if (c == 2)
            st = push(ctx, &s->bk, &nbk, &s->cap_bk, q);
        else if (b->splits >= b->max_splits)
            return ut__fail(ctx, UT_ERR_RANGE, "world BSP: more than %lu splits",
                            (unsigned long)b->max_splits);
        else
            st = split(ctx, b, q, n, d, s, &nf, &nbk);
    }
    if (st != UT_OK)
        return st;
    b->nodes[node] = (wnode){ { n[0], n[1], n[2] }, d, first, b->n_np - first, WNIL, WNIL };
    /* every pending range lies below t.lo, so the children may grow past t.hi */
    if ((st = ut__grow(ctx, (void **)&s->wl, &s->cap_wl, t.lo + nf + nbk, sizeof *s->wl)) !=
            UT_OK ||
        (st = ut__grow(ctx, (void **)&s->tasks, &s->cap_tasks, s->n_tasks + 2,
                       sizeof *s->tasks)) != UT_OK)
        return st;
    if (nf)
        memcpy(&s->wl[t.lo], s->fr, nf * sizeof *s->wl);
    if (nbk)
        memcpy(&s->wl[t.lo + nf], s->bk, nbk * sizeof *s->wl);
    if (nf)
        s->tasks[s->n_tasks++] = (wtask){ t.lo, t.lo + nf, node, t.depth + 1, 0 };
    if (nbk)
        s->tasks[s->n_tasks++] = (wtask){ t.lo + nf, t.lo + nf + nbk, node, t.depth + 1, 1 };
    return UT_OK;
}

/* The source triangles as pieces (non-degenerate ones), and the side tolerance. */
static ut_status init_pieces(ut_context *ctx, ut__wbsp *b, const double (*tri)[3][3],
                             size_t n)
{
    size_t i;
    int k, j;
    double S = 0;
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                if (isfinite(tri[i][k][j]) && fabs(tri[i][k][j]) > S)
                    S = fabs(tri[i][k][j]);
    b->tol = S * (1.0 / 1073741824.0);
    b->max_splits = 16 * n + 1024;
    if (n && !(b->pc = ut__alloc_array(ctx, n, sizeof *b->pc)))
        return ut__nomem(ctx, "the world BSP's polygons");
    b->cap_pc = n;
    for (i = 0; i < n; i++) {
        const double (*v)[3] = tri[i];
        ut__wbsp_piece *q = &b->pc[b->n_pc];
        double e1[3], e2[3], len, sum = 0;
        for (j = 0; j < 3; j++) {
            sum += v[0][j] + v[1][j] + v[2][j];
            e1[j] = v[1][j] - v[0][j];
            e2[j] = v[2][j] - v[0][j];
        }
        q->n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        q->n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        q->n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        len = sqrt(dot3(q->n, q->n));
        if (!(len > 0) || !isfinite(len) || !isfinite(sum)) {
            b->dropped++;
            continue;
        }
        for (j = 0; j < 3; j++)
            q->n[j] /= len;
        q->d = dot3(q->n, v[0]);
        memcpy(q->p, v, sizeof q->p);
        memset(q->w, 0, sizeof q->w);
        for (k = 0; k < 3; k++)
            q->w[k][k] = 1;
        q->src = (uint32_t)i;
        b->n_pc++;
    }
    return UT_OK;
}

void ut__wbsp_free(ut_context *ctx, ut__wbsp *b)
{
    if (!b)
        return;
    ut__free(ctx, b->pc);
    ut__free(ctx, b->nodes);
    ut__free(ctx, b->np);
    ut__free(ctx, b);
}

ut_status ut__wbsp_build(ut_context *ctx, const double (*tri)[3][3], size_t n, ut__wbsp **out)
{
    ut__wbsp *b;
    wscratch s;
    ut_status st;
    size_t i, n0;
    *out = NULL;
    if (n > UINT32_MAX)
        return ut__fail(ctx, UT_ERR_RANGE, "world BSP: %lu triangles is too many",
                        (unsigned long)n);
    if (!(b = ut__calloc(ctx, 1, sizeof *b)))
        return ut__nomem(ctx, "the world BSP");
    memset(&s, 0, sizeof s);
    if ((st = init_pieces(ctx, b, tri, n)) != UT_OK)
        goto done;
    n0 = b->n_pc;
    if (n0) {
        if ((st = ut__grow(ctx, (void **)&s.wl, &s.cap_wl, n0, sizeof *s.wl)) != UT_OK ||
            (st = ut__grow(ctx, (void **)&s.tasks, &s.cap_tasks, 1, sizeof *s.tasks)) != UT_OK)
            goto done;
        for (i = 0; i < n0; i++)
            s.wl[i] = i;
        s.tasks[s.n_tasks++] = (wtask){ 0, n0, WNIL, 1, 0 };
    }
    while (s.n_tasks && st == UT_OK)
        st = build_task(ctx, b, &s, s.tasks[--s.n_tasks]);
done:
    ut__free(ctx, s.wl);
    ut__free(ctx, s.fr);
    ut__free(ctx, s.bk);
    ut__free(ctx, s.tasks);
    if (st != UT_OK)
        ut__wbsp_free(ctx, b);
    else
        *out = b;
    return st;
}

void ut__wbsp_stats_get(const ut__wbsp *b, ut__wbsp_stats *st)
{
    st->nodes = b->n_nodes;
    st->pieces = b->n_np;
    st->splits = b->splits;
    st->depth = b->depth;
    st->dropped = b->dropped;
}

size_t ut__wbsp_bytes(const ut__wbsp *b)
{
    return sizeof *b + b->cap_pc * sizeof *b->pc + b->cap_nodes * sizeof *b->nodes +
           b->cap_np * sizeof *b->np;
}

const ut__wbsp_piece *ut__wbsp_piece_at(const ut__wbsp *b, size_t i)
{
    return &b->pc[b->np[i]];
}

/* Is the node's front the viewer's far side? */
static bool front_is_far(const wnode *nd, bool ortho, const double v[3])
{
    double s = dot3(nd->n, v);
    return ortho ? s > 0 : s - nd->d < 0;
}

ut_status ut__wbsp_order(ut_context *ctx, const ut__wbsp *b, bool ortho, const double v[3],
                         size_t *order)
{
    size_t *stack = NULL, n = 0, cap = 0, n_out = 0;
    ut_status st = UT_OK;
    if (!b->n_nodes)
        return UT_OK;
    /* entries: node * 2 + stage (0: descend into the far side, 1: draw, then the near side) */
    if ((st = push(ctx, &stack, &n, &cap, 0)) != UT_OK)
        return st;
    while (n && st == UT_OK) {
        size_t e = stack[--n], id = e / 2;
        const wnode *nd = &b->nodes[id];
        bool ff = front_is_far(nd, ortho, v);
        size_t far = ff ? nd->front : nd->back, near = ff ? nd->back : nd->front;
        if (e % 2 == 0) {
            st = push(ctx, &stack, &n, &cap, id * 2 + 1);
            if (st == UT_OK && far != WNIL)
                st = push(ctx, &stack, &n, &cap, far * 2);
        } else {
            size_t k;
            for (k = nd->count; k-- > 0;)
                order[n_out++] = nd->first + k;
            if (near != WNIL)
                st = push(ctx, &stack, &n, &cap, near * 2);
        }
    }
    ut__free(ctx, stack);
    return st;
}
