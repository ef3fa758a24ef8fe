/* src/geom/hidden.c: Appel's hidden lines in screen space, in double: the visible pieces of
 * a set of edges among triangles, by quantitative invisibility (QI, the number of faces in
 * front of a point) counted directly at one point of each edge and propagated along it,
 * changed where it passes behind a contour edge or pierces a face; intersection lines of
 * faces are added as edges.  Numeric contract and limits: docs/rendering.md, "Hidden
 * lines"; the oracle is test/unit/test_hidden_lines.c's dense sampling. */
#include "hidden_impl.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void span3(const double *const *p, int np, double lo[3], double hi[3])
{
    int i, k;
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = p[0][k];
    for (i = 1; i < np; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], p[i][k]);
            hi[k] = fmax(hi[k], p[i][k]);
        }
}

static double orient(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* ---- the grid over the image ---- */

static int cell_of(const hl_grid *g, double x, bool is_y)
{
    double c = x / (is_y ? g->ch : g->cw);
    if (!(c >= 0))
        return 0;
    return c >= g->n ? g->n - 1 : (int)c;
}

static void box_of(const hl_grid *g, const double *const *p, int np, int box[4])
{
    double lo[2] = { p[0][0], p[0][1] }, hi[2] = { p[0][0], p[0][1] };
    int i, k;
    for (i = 1; i < np; i++)
        for (k = 0; k < 2; k++) {
            lo[k] = fmin(lo[k], p[i][k]);
            hi[k] = fmax(hi[k], p[i][k]);
        }
    box[0] = cell_of(g, lo[0], false);
    box[1] = cell_of(g, lo[1], true);
    box[2] = cell_of(g, hi[0], false);
    box[3] = cell_of(g, hi[1], true);
}

/* Each item's cells: counted into start[cell + 1] (ids NULL), or its id placed at
 * start[cell]++. */
static void grid_pass(hl_grid *g, size_t n, const int *boxes, size_t stride, uint32_t *ids)
{
    size_t i;
    int x, y;
    for (i = 0; i < n; i++) {
        const int *b = boxes + i * stride;
        if (b[0] < 0)
            continue;
        for (y = b[1]; y <= b[3]; y++)
            for (x = b[0]; x <= b[2]; x++) {
                if (ids)
                    ids[g->start[y * g->n + x]++] = (uint32_t)i;
                else
                    g->start[y * g->n + x + 1]++;
            }
    }
}

/* The grid of n items with cell boxes from boxes (4 ints each, item stride `stride` ints). */
static ut_status grid_fill(hl *h, hl_grid *g, size_t n, const int *boxes, size_t stride)
{
    size_t total = 0;
    int x;
    g->start = ut__calloc(h->ctx, (size_t)g->cells + 1, sizeof *g->start);
    if (!g->start)
        return ut__nomem(h->ctx, "the hidden-line grid");
    grid_pass(g, n, boxes, stride, NULL);
    for (x = 0; x < g->cells; x++) {
        total += g->start[x + 1];
        if (total > UINT32_MAX)
            return ut__fail(h->ctx, UT_ERR_RANGE, "hidden lines: more than 2^32 grid entries");
        g->start[x + 1] = (uint32_t)total;
    }
    if (!(g->ids = ut__calloc(h->ctx, total ? total : 1, sizeof *g->ids)))
        return ut__nomem(h->ctx, "the hidden-line grid");
    grid_pass(g, n, boxes, stride, g->ids);
    for (x = g->cells; x > 0; x--)
        g->start[x] = g->start[x - 1];
    g->start[0] = 0;
    return UT_OK;
}

/* ---- faces, their edges and the contour ---- */

static uint64_t pair_hash(uint32_t a, uint32_t b)
{
    uint64_t k = ((uint64_t)a << 32 | b) * 0x9e3779b97f4a7c15ull;
    return k ^ (k >> 31);
}

/* The edge a < b in the set (index into h->e), added with weight 0 when new. */
static ut_status edge_find(hl *h, uint32_t *tab, size_t cap, uint32_t a, uint32_t b,
                           uint32_t *out)
{
    size_t i = (size_t)pair_hash(a, b) & (cap - 1);
    while (tab[i] != HL_NONE) {
        const hl_edge *e = &h->e[tab[i]];
        if (e->a == a && e->b == b) {
            *out = tab[i];
            return UT_OK;
        }
        i = (i + 1) & (cap - 1);
    }
    if (ut__grow(h->ctx, (void **)&h->e, &h->cap_e, h->n_e + 1, sizeof *h->e) != UT_OK)
        return ut__nomem(h->ctx, "the hidden-line edges");
    h->e[h->n_e].a = a;
    h->e[h->n_e].b = b;
    h->e[h->n_e].weight = 0;
    h->e[h->n_e].face[0] = h->e[h->n_e].face[1] = HL_NONE;
    h->e[h->n_e].n_faces = 0;
    *out = tab[i] = (uint32_t)h->n_e++;
    return UT_OK;
}

/* Each face's signed area and cells; each face edge with its weight: a face lies left of
 * its edge a -> b (a < b) when its corners run a -> b and its area is positive, or b -> a
 * and negative.  Crossing an edge of weight w into its left side adds w faces. */
static ut_status build_faces(hl *h)
{
    const ut__hl_in *in = h->in;
    size_t cap = 16, i;
    uint32_t *tab;
    ut_status st = UT_OK;
    int k;
    while (cap < 4 * in->n_tri + 16)
        cap *= 2;
    h->f = ut__calloc(h->ctx, in->n_tri ? in->n_tri : 1, sizeof *h->f);
    tab = ut__alloc_array(h->ctx, cap, sizeof *tab);
    if (!h->f || !tab) {
        ut__free(h->ctx, tab);
        return ut__nomem(h->ctx, "the hidden-line faces");
    }
    memset(tab, 0xff, cap * sizeof *tab);
    for (i = 0; i < in->n_tri && st == UT_OK; i++) {
        hl_face *f = &h->f[i];
        const double *p[3];
        for (k = 0; k < 3; k++) {
            f->v[k] = in->tri[i][k];
            p[k] = vtx(h, f->v[k]);
        }
        f->area2 = orient(p[0], p[1], p[2]);
        span3(p, 3, f->lo, f->hi);
        if (!isfinite(f->area2))
            f->area2 = 0;
        box_of(&h->gf, p, 3, f->box);
        if (f->area2 == 0) {
            f->box[0] = -1;
            continue;
        }
        for (k = 0; k < 3 && st == UT_OK; k++) {
            uint32_t a = f->v[k], b = f->v[(k + 1) % 3], id = 0;
            bool fwd = a < b;
            if (a == b)
                continue;
            if ((st = edge_find(h, tab, cap, fwd ? a : b, fwd ? b : a, &id)) == UT_OK) {
                hl_edge *e = &h->e[id];
                e->weight += fwd == (f->area2 > 0) ? 1 : -1;
                if (e->n_faces < 2)
                    e->face[e->n_faces] = (uint32_t)i;
                e->n_faces++;
            }
        }
    }
    ut__free(h->ctx, tab);
    return st;
}

static ut_status build_contour(hl *h)
{
    size_t i, n = 0;
    int *boxes;
    ut_status st;
    for (i = 0; i < h->n_e; i++)
        n += h->e[i].weight != 0;
    h->contour = ut__calloc(h->ctx, n ? n : 1, sizeof *h->contour);
    boxes = ut__calloc(h->ctx, n ? n : 1, 4 * sizeof *boxes);
    if (!h->contour || !boxes) {
        ut__free(h->ctx, boxes);
        return ut__nomem(h->ctx, "the hidden-line contour");
    }
    for (i = 0; i < h->n_e; i++)
        if (h->e[i].weight != 0) {
            const double *p[2] = { vtx(h, h->e[i].a), vtx(h, h->e[i].b) };
            box_of(&h->gc, p, 2, boxes + 4 * h->n_contour);
            h->contour[h->n_contour++] = (uint32_t)i;
        }
    h->out->contour_edges = h->n_contour;
    st = grid_fill(h, &h->gc, h->n_contour, boxes, 4);
    ut__free(h->ctx, boxes);
    return st;
}

/* ---- one line's quantitative invisibility ---- */

static void line_box(hl_line *l)
{
    const double *pq[2];
    pq[0] = l->p;
    pq[1] = l->q;
    span3(pq, 2, l->lo, l->hi);
}

static bool own_face(const hl_line *l, const hl_face *f, uint32_t id)
{
    int k, n = 0;
    if (l->va == HL_NONE)
        return id == l->own[0] || id == l->own[1];
    for (k = 0; k < 3; k++)
        n += f->v[k] == l->va || f->v[k] == l->vb;
    return n == 2;
}

static bool shares_vertex(const hl_line *l, const hl_face *f)
{
    int k;
    for (k = 0; k < 3 && l->va != HL_NONE; k++)
        if (f->v[k] == l->va || f->v[k] == l->vb)
            return true;
    return false;
}

/* Is p inside face f?  Each edge's side is taken along the edge in index order, with a
 * point on the edge's line on its left: of two faces sharing an edge, exactly one holds a
 * point of it.  *z: the face's depth at p (barycentric, exact at the corners). */
static bool face_holds(const hl *h, const hl_face *f, const double *p, double *z)
{
    double o[3], zz = 0;
    int k;
    for (k = 0; k < 3; k++) {
        uint32_t a = f->v[(k + 1) % 3], b = f->v[(k + 2) % 3];
        bool fwd = a < b;
        double s = fwd ? orient(vtx(h, a), vtx(h, b), p) : orient(vtx(h, b), vtx(h, a), p);
        bool left_in = fwd == (f->area2 > 0);
        if ((s >= 0) != left_in)
            return false;
        o[k] = fwd ? s : -s;
    }
    for (k = 0; k < 3; k++)
        zz += o[k] * vtx(h, f->v[k])[2];
    *z = zz / f->area2;
    return true;
}

/* QI at parameter t of l: the faces, other than its own, that hold the point and lie in
 * front of it (a direct count over the point's grid cell). */
static int qi_direct(hl *h, const hl_line *l, double t)
{
    double p[3];
    uint32_t c, j;
    int k, n = 0;
    for (k = 0; k < 3; k++)
        p[k] = l->p[k] + t * (l->q[k] - l->p[k]);
    c = (uint32_t)(cell_of(&h->gf, p[1], true) * h->gf.n + cell_of(&h->gf, p[0], false));
    for (j = h->gf.start[c]; j < h->gf.start[c + 1]; j++) {
        uint32_t id = h->gf.ids[j];
        const hl_face *f = &h->f[id];
        double z;
        if (f->lo[0] > p[0] || f->hi[0] < p[0] || f->lo[1] > p[1] || f->hi[1] < p[1] ||
            f->lo[2] >= p[2])
            continue;
        if (!own_face(l, f, id) && face_holds(h, f, p, &z) && z < p[2] - h->eps_z)
            n++;
    }
    h->out->direct_counts++;
    return n;
}

static ut_status add_brk(hl *h, double t, int d)
{
    if (ut__grow(h->ctx, (void **)&h->brk, &h->cap_brk, h->n_brk + 1, sizeof *h->brk))
        return ut__nomem(h->ctx, "the hidden-line breakpoints");
    h->brk[h->n_brk].t = t;
    h->brk[h->n_brk++].d = d;
    return UT_OK;
}

/* l's depth less face f's plane at x (l's end), as pierce measures it */
static double off_plane(const hl *h, const hl_face *f, const double *x)
{
    const double *a = vtx(h, f->v[0]), *b = vtx(h, f->v[1]), *c = vtx(h, f->v[2]);
    double za = orient(b, c, x) * a[2] + orient(c, a, x) * b[2] + orient(a, b, x) * c[2];
    return x[2] - za / f->area2;
}

/* Does l lie in the plane of every face of edge c (within eps_z at both ends)?  Those
 * faces are never in front of l, so l passing c at their depth changes nothing. */
static bool coplanar_with(const hl *h, const hl_line *l, const hl_edge *c)
{
    uint32_t k;
    if (c->n_faces == 0 || c->n_faces > 2)
        return false;
    for (k = 0; k < c->n_faces; k++) {
        const hl_face *f = &h->f[c->face[k]];
        if (!(fabs(off_plane(h, f, l->p)) <= h->eps_z && fabs(off_plane(h, f, l->q)) <= h->eps_z))
            return false;
    }
    return true;
}

/* Where l passes behind contour edge c: its own ends on l's line count as on the left of
 * l (so that a contour vertex on l is crossed by exactly the contour edges leaving it to
 * the right), l's ends never (t in (0, 1)); the change is c's weight, signed by the side
 * l enters. */
static ut_status cross_contour(hl *h, const hl_line *l, const hl_edge *c)
{
    const double *c0 = vtx(h, c->a), *c1 = vtx(h, c->b);
    double o0, o1, q0, q1, t, s, zc, zl;
    if (fmin(c0[2], c1[2]) > l->hi[2] || fmax(c0[0], c1[0]) < l->lo[0] ||
        fmin(c0[0], c1[0]) > l->hi[0] || fmax(c0[1], c1[1]) < l->lo[1] ||
        fmin(c0[1], c1[1]) > l->hi[1])
        return UT_OK;                    /* behind l, or beside it */
    if (l->va != HL_NONE &&
        (c->a == l->va || c->a == l->vb || c->b == l->va || c->b == l->vb))
        return UT_OK;                    /* meets l at an end of l, or along it */
    o0 = orient(l->p, l->q, c0);
    o1 = orient(l->p, l->q, c1);
    if ((o0 >= 0) == (o1 >= 0))
        return UT_OK;
    q0 = orient(c0, c1, l->p);
    q1 = orient(c0, c1, l->q);
    if (!((q0 < 0 && q1 > 0) || (q0 > 0 && q1 < 0)))
        return UT_OK;
    t = q0 / (q0 - q1);
    s = o0 / (o0 - o1);
    zc = c0[2] + s * (c1[2] - c0[2]);
    zl = l->p[2] + t * (l->q[2] - l->p[2]);
    if (!(t > 0 && t < 1))
        return UT_OK;
    if (fabs(zc - zl) <= HL_TIE * fmax(fabs(zc), fabs(zl)) + h->eps_z) {
        if (t <= HL_TIE || t >= 1 - HL_TIE || coplanar_with(h, l, c))
            return UT_OK;                /* where l ends, or c's faces hold l's plane */
        h->tie = true;                   /* l meets c in space: which side is a guess */
        return add_brk(h, t, 0);
    }
    if (!(zc < zl))
        return UT_OK;
    return add_brk(h, t, q0 < 0 ? c->weight : -c->weight);
}

/* Where l pierces face f (not its own, no common vertex): QI rises by one where l passes
 * to behind f by more than eps_z inside f's outline (the rule of qi_direct), and falls
 * where it comes back; a line within eps_z of f's plane all along (coplanar) never. */
static ut_status pierce(hl *h, const hl_line *l, const hl_face *f)
{
    double d[2], p[3], t, z;
    int k, e;
    for (e = 0; e < 2; e++)
        d[e] = off_plane(h, f, e ? l->q : l->p) - h->eps_z;
    if (!((d[0] < 0 && d[1] > 0) || (d[0] > 0 && d[1] < 0)))
        return UT_OK;
    t = d[0] / (d[0] - d[1]);
    if (!(t > 0 && t < 1))
        return UT_OK;
    for (k = 0; k < 3; k++)
        p[k] = l->p[k] + t * (l->q[k] - l->p[k]);
    for (k = 0; k < 3; k++) {            /* on the outline: a tie */
        const double *u = vtx(h, f->v[(k + 1) % 3]), *v = vtx(h, f->v[(k + 2) % 3]);
        if (fabs(orient(u, v, p)) <= HL_TIE * fabs(f->area2)) {
            if (t <= HL_TIE || t >= 1 - HL_TIE)
                return UT_OK;
            h->tie = true;
            return add_brk(h, t, 0);
        }
    }
    if (!face_holds(h, f, p, &z))
        return UT_OK;
    return add_brk(h, t, d[0] < 0 ? 1 : -1);
}

static int brk_cmp(const void *a, const void *b)
{
    double x = ((const hl_brk *)a)->t, y = ((const hl_brk *)b)->t;
    return (x > y) - (x < y);
}

/* The breakpoints of l from the contour edges and faces of the cells its box covers. */
static ut_status breakpoints(hl *h, const hl_line *l)
{
    const double *pq[2] = { l->p, l->q };
    int box[4], x, y;
    ut_status st = UT_OK;
    h->n_brk = 0;
    h->tie = false;
    if (++h->tick == 0) {
        memset(h->stamp_f, 0, h->in->n_tri * sizeof *h->stamp_f);
        memset(h->stamp_c, 0, (h->n_contour ? h->n_contour : 1) * sizeof *h->stamp_c);
        h->tick = 1;
    }
    box_of(&h->gf, pq, 2, box);
    for (y = box[1]; y <= box[3] && st == UT_OK; y++)
        for (x = box[0]; x <= box[2] && st == UT_OK; x++) {
            uint32_t c = (uint32_t)(y * h->gf.n + x), j;
            for (j = h->gc.start[c]; j < h->gc.start[c + 1] && st == UT_OK; j++) {
                uint32_t id = h->gc.ids[j];
                if (h->stamp_c[id] != h->tick) {
                    h->stamp_c[id] = h->tick;
                    st = cross_contour(h, l, &h->e[h->contour[id]]);
                }
            }
            for (j = h->gf.start[c]; j < h->gf.start[c + 1] && st == UT_OK; j++) {
                uint32_t id = h->gf.ids[j];
                const hl_face *f = &h->f[id];
                if (h->stamp_f[id] != h->tick) {
                    h->stamp_f[id] = h->tick;
                    if (boxes_meet(f->lo, f->hi, l->lo, l->hi) && l->lo[2] <= f->hi[2] &&
                        !own_face(l, f, id) && !shares_vertex(l, f))
                        st = pierce(h, l, f);
                }
            }
        }
    if (st == UT_OK && h->n_brk > 0) {
        /* coincident breakpoints (contour edges that lie on each other, as coplanar faces
         * meeting along a collinear piece of edge give) are one, their changes summed, and
         * those at an end of l are dropped: no piece between them */
        double len = hypot(l->q[0] - l->p[0], l->q[1] - l->p[1]);
        double tol = HL_MERGE * fmax(h->in->width, h->in->height) / len;
        size_t i, j = 0;
        qsort(h->brk, h->n_brk, sizeof *h->brk, brk_cmp);
        for (i = 0; i < h->n_brk; i++)
            if (h->brk[i].t <= tol || h->brk[i].t >= 1 - tol)
                continue;
            else if (j && h->brk[i].t - h->brk[j - 1].t <= tol)
                h->brk[j - 1].d += h->brk[i].d;
            else
                h->brk[j++] = h->brk[i];
        h->n_brk = j;
    }
    return st;
}

static ut_status emit(hl *h, const hl_line *l, uint32_t src, double t0, double t1)
{
    ut__hl_out *o = h->out;
    ut__hl_seg *s;
    int k;
    if (!(t1 > t0))
        return UT_OK;
    if (ut__grow(h->ctx, (void **)&o->seg, &o->cap, o->n + 1, sizeof *o->seg) != UT_OK)
        return ut__nomem(h->ctx, "the visible segments");
    s = &o->seg[o->n++];
    s->src = src;
    s->t[0] = t0;
    s->t[1] = t1;
    for (k = 0; k < 3; k++) {
        s->p[0][k] = l->p[k] + t0 * (l->q[k] - l->p[k]);
        s->p[1][k] = l->p[k] + t1 * (l->q[k] - l->p[k]);
    }
    return UT_OK;
}

/* The visible pieces of l: QI counted at the middle of its longest piece between
 * breakpoints and carried to the others through the breakpoints' changes; a direct count
 * at the farther end piece checks the carry, and where they differ (or a count goes
 * negative) every piece is counted directly. */
static ut_status hl_line_run(hl *h, const hl_line *l, uint32_t src)
{
    size_t n, i, best = 0;
    int *qi, base, bad;
    ut_status st;
    double run0 = -1;
    if (!(hypot(l->q[0] - l->p[0], l->q[1] - l->p[1]) >
          2 * HL_MERGE * fmax(h->in->width, h->in->height)))
        return UT_OK;                            /* a point: no piece to draw */
    if ((st = breakpoints(h, l)) != UT_OK)
        return st;
    n = h->n_brk + 1;                            /* pieces */
    if (ut__grow(h->ctx, (void **)&h->qi, &h->cap_qi, n, sizeof *h->qi) != UT_OK)
        return ut__nomem(h->ctx, "the hidden-line pieces");
    qi = h->qi;
    for (i = 0; i < n; i++) {
        double a = i ? h->brk[i - 1].t : 0, b = i < h->n_brk ? h->brk[i].t : 1;
        double besta = best ? h->brk[best - 1].t : 0;
        double bestb = best < h->n_brk ? h->brk[best].t : 1;
        if (b - a > bestb - besta)
            best = i;
    }
#define PIECE_MID(i) (0.5 * (((i) ? h->brk[(i) - 1].t : 0) + ((i) < h->n_brk ? h->brk[i].t : 1)))
    base = qi_direct(h, l, PIECE_MID(best));
    qi[best] = base;
    for (i = best + 1; i < n; i++)
        qi[i] = qi[i - 1] + h->brk[i - 1].d;
    for (i = best; i-- > 0;)
        qi[i] = qi[i + 1] - h->brk[i].d;
    bad = h->tie;
    for (i = 0; i < n; i++)
        bad |= qi[i] < 0;
    if (n > 1) {
        size_t far = best < n / 2 ? n - 1 : 0;
        bad |= qi_direct(h, l, PIECE_MID(far)) != qi[far];
    }
    if (bad) {
        h->out->recounts++;
        for (i = 0; i < n; i++)
            qi[i] = qi_direct(h, l, PIECE_MID(i));
    }
#undef PIECE_MID
    for (i = 0; i < n && st == UT_OK; i++) {
        double a = i ? h->brk[i - 1].t : 0;
        if (qi[i] == 0 && run0 < 0)
            run0 = a;
        if (qi[i] != 0 && run0 >= 0) {
            st = emit(h, l, src, run0, a);
            run0 = -1;
        }
    }
    if (st == UT_OK && run0 >= 0)
        st = emit(h, l, src, run0, 1);
    return st;
}

/* ---- the whole ---- */

static ut_status hl_setup(hl *h)
{
    const ut__hl_in *in = h->in;
    double n = ceil(sqrt((double)in->n_tri / 2));
    ut_status st;
    int *boxes;
    size_t i;
    h->gf.n = n < 1 ? 1 : n > 1024 ? 1024 : (int)n;
    h->gf.cells = h->gf.n * h->gf.n;
    h->gf.cw = in->width / h->gf.n;
    h->gf.ch = in->height / h->gf.n;
    h->gc = h->gf;
    h->gc.start = h->gc.ids = NULL;
    {   /* the coplanar tolerance: of the depth span (the largest |z| when it is 0, else 1) */
        double lo = INFINITY, hi = -INFINITY, m = 0;
        for (i = 0; i < in->n_v; i++)
            if (isfinite(in->v[i][2])) {
                lo = fmin(lo, in->v[i][2]);
                hi = fmax(hi, in->v[i][2]);
                m = fmax(m, fabs(in->v[i][2]));
            }
        h->eps_z = HL_COPLANAR * (hi > lo ? hi - lo : m > 0 ? m : 1);
    }
    if ((st = build_faces(h)) != UT_OK)
        return st;
    if (!(boxes = ut__calloc(h->ctx, in->n_tri ? in->n_tri : 1, 4 * sizeof *boxes)))
        return ut__nomem(h->ctx, "the hidden-line grid");
    for (i = 0; i < in->n_tri; i++)
        memcpy(boxes + 4 * i, h->f[i].box, 4 * sizeof *boxes);
    st = grid_fill(h, &h->gf, in->n_tri, boxes, 4);
    ut__free(h->ctx, boxes);
    if (st == UT_OK)
        st = build_contour(h);
    h->stamp_f = ut__calloc(h->ctx, in->n_tri ? in->n_tri : 1, sizeof *h->stamp_f);
    h->stamp_c = ut__calloc(h->ctx, h->n_contour ? h->n_contour : 1, sizeof *h->stamp_c);
    if (st == UT_OK && (!h->stamp_f || !h->stamp_c))
        st = ut__nomem(h->ctx, "the hidden-line stamps");
    return st;
}

ut_status ut__hidden_lines(ut_context *ctx, const ut__hl_in *in, ut__hl_out *out)
{
    hl h;
    size_t i;
    ut_status st;
    memset(out, 0, sizeof *out);
    memset(&h, 0, sizeof h);
    h.ctx = ctx;
    h.in = in;
    h.out = out;
    if (!(in->width > 0) || !(in->height > 0))
        return ut__fail(ctx, UT_ERR_RANGE, "hidden lines: an image of %g x %g px",
                        in->width, in->height);
    st = hl_setup(&h);
    if (st == UT_OK && !in->no_intersections)
        st = ut__hl_intersections(&h);
    for (i = 0; i < in->n_edge && st == UT_OK; i++) {
        hl_line l;
        l.va = in->edge[i][0];
        l.vb = in->edge[i][1];
        l.p = vtx(&h, l.va);
        l.q = vtx(&h, l.vb);
        line_box(&l);
        if (l.va != l.vb)
            st = hl_line_run(&h, &l, (uint32_t)i);
    }
    for (i = 0; i < out->n_isect && st == UT_OK; i++) {
        hl_line l;
        l.va = l.vb = HL_NONE;
        l.own[0] = out->isect[i].face[0];
        l.own[1] = out->isect[i].face[1];
        l.p = out->isect[i].p[0];
        l.q = out->isect[i].p[1];
        line_box(&l);
        st = hl_line_run(&h, &l, (uint32_t)(in->n_edge + i));
    }
    ut__free(ctx, h.f);
    ut__free(ctx, h.e);
    ut__free(ctx, h.contour);
    ut__free(ctx, h.gf.start);
    ut__free(ctx, h.gf.ids);
    ut__free(ctx, h.gc.start);
    ut__free(ctx, h.gc.ids);
    ut__free(ctx, h.stamp_f);
    ut__free(ctx, h.stamp_c);
    ut__free(ctx, h.brk);
    ut__free(ctx, h.qi);
    if (st != UT_OK)
        ut__hl_out_free(ctx, out);
    return st;
}

void ut__hl_out_free(ut_context *ctx, ut__hl_out *out)
{
    ut__free(ctx, out->seg);
    ut__free(ctx, out->isect);
    memset(out, 0, sizeof *out);
}
