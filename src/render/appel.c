/* src/render/appel.c: --mode hidden --lines appel: the scene's triangles clipped in double
 * (clip space, the six planes) into an indexed screen-space mesh, corners shared where their
 * screen positions are equal bit for bit; its edges (and curves) as the lines to draw; then
 * Appel's method (src/geom/hidden.c) and its visible pieces as lines of the frame, or as
 * vectors.  Depth cue: each piece's colour times the mean of the cue at its two ends, the
 * rule of every raster line (lines.c). */
#include "render_impl.h"
#include "core/hash.h"

struct ut__appel {
    double    (*v)[3];
    size_t      n_v, cap_v;
    uint32_t   *vtab;                /* vertex index by position bits; UINT32_MAX: empty */
    size_t      cap_vtab;
    uint32_t  (*tri)[3];
    ut_vec3f   *tri_col;
    size_t      n_tri, cap_tri, cap_tri_col;
    uint32_t  (*edge)[2];
    ut_vec3f   *edge_col;
    size_t      n_edge, cap_edge, cap_edge_col;
    uint64_t   *etab;                /* edge pairs (a << 32 | b) + 1; 0: empty */
    size_t      cap_etab;
};

/* A clip-space corner; orig: the side from it to the next corner lies on a world edge. */
typedef struct acv { double c[4]; bool orig; } acv;

static double pdist(const double c[4], int plane)
{
    switch (plane) {
    case 0: return c[3] + c[0];
    case 1: return c[3] - c[0];
    case 2: return c[3] + c[1];
    case 3: return c[3] - c[1];
    case 4: return c[3] + c[2];
    default: return c[3] - c[2];
    }
}

/* The crossing of plane by in-out, from the inside corner (so a shared side is cut alike). */
static void cut(const acv *in, const acv *out, int plane, acv *x)
{
    double di = pdist(in->c, plane), d0 = pdist(out->c, plane), t = di / (di - d0);
    int k;
    for (k = 0; k < 4; k++)
        x->c[k] = in->c[k] + t * (out->c[k] - in->c[k]);
}

/* Sutherland-Hodgman in double against the six planes; returns the corners left (buf holds
 * 16). */
static int clip_poly(acv *buf, int n)
{
    acv tmp[16];
    int plane, i;
    for (plane = 0; plane < 6 && n >= 3; plane++) {
        int m = 0;
        for (i = 0; i < n; i++) {
            const acv *a = &buf[i], *b = &buf[(i + 1) % n];
            bool ia = pdist(a->c, plane) >= 0, ib = pdist(b->c, plane) >= 0;
            if (ia)
                tmp[m++] = *a;
            if (ia != ib && m < 16) {
                cut(ia ? a : b, ia ? b : a, plane, &tmp[m]);
                tmp[m].orig = ia ? false : a->orig;
                m++;
            }
        }
        memcpy(buf, tmp, (size_t)m * sizeof *buf);
        n = m;
    }
    return n >= 3 ? n : 0;
}

static uint64_t bits_hash(const double p[3])
{
    uint64_t h = UT__FNV_BASIS;
    int k;
    for (k = 0; k < 3; k++)
        h = ut__fnv_word(h, ut__double_key(p[k]));
    return ut__fnv_fold(h);
}

static ut_status vtab_grow(ut_context *ctx, ut__appel *a)
{
    size_t cap = a->cap_vtab ? 2 * a->cap_vtab : 1024, i;
    uint32_t *t = ut__alloc_array(ctx, cap, sizeof *t);
    if (!t)
        return ut__nomem(ctx, "the hidden-line vertices");
    memset(t, 0xff, cap * sizeof *t);
    for (i = 0; i < a->n_v; i++) {
        size_t j = (size_t)bits_hash(a->v[i]) & (cap - 1);
        while (t[j] != UINT32_MAX)
            j = (j + 1) & (cap - 1);
        t[j] = (uint32_t)i;
    }
    ut__free(ctx, a->vtab);
    a->vtab = t;
    a->cap_vtab = cap;
    return UT_OK;
}

/* The index of the screen point of clip-space c (added when new). */
static ut_status vertex_of(prep *pr, const double c[4], uint32_t *out)
{
    ut__appel *a = pr->appel;
    double p[3];
    size_t j;
    ut_status st;
    p[0] = (c[0] / c[3] + 1) * 0.5 * pr->o.width;
    p[1] = (1 - c[1] / c[3]) * 0.5 * pr->o.height;
    p[2] = c[2] / c[3];
    if (2 * (a->n_v + 1) > a->cap_vtab && (st = vtab_grow(pr->ctx, a)) != UT_OK)
        return st;
    for (j = (size_t)bits_hash(p) & (a->cap_vtab - 1); a->vtab[j] != UINT32_MAX;
         j = (j + 1) & (a->cap_vtab - 1))
        if (!memcmp(a->v[a->vtab[j]], p, sizeof p)) {
            *out = a->vtab[j];
            return UT_OK;
        }
    if (a->n_v >= UINT32_MAX - 1)
        return ut__fail(pr->ctx, UT_ERR_RANGE, "hidden lines: more than 2^32 vertices");
    if ((st = ut__grow(pr->ctx, (void **)&a->v, &a->cap_v, a->n_v + 1, sizeof *a->v)))
        return st;
    memcpy(a->v[a->n_v], p, sizeof p);
    *out = a->vtab[j] = (uint32_t)a->n_v++;
    return UT_OK;
}

static ut_status etab_grow(ut_context *ctx, ut__appel *a)
{
    size_t cap = a->cap_etab ? 2 * a->cap_etab : 1024, i;
    uint64_t *t = ut__calloc(ctx, cap, sizeof *t);
    if (!t)
        return ut__nomem(ctx, "the hidden-line edges");
    for (i = 0; i < a->cap_etab; i++)
        if (a->etab[i]) {
            size_t j = (size_t)((a->etab[i] * 0x9e3779b97f4a7c15ull) >> 20) & (cap - 1);
            while (t[j])
                j = (j + 1) & (cap - 1);
            t[j] = a->etab[i];
        }
    ut__free(ctx, a->etab);
    a->etab = t;
    a->cap_etab = cap;
    return UT_OK;
}

/* Line u-v to draw in colour c, once whichever faces share it. */
static ut_status add_edge(prep *pr, uint32_t u, uint32_t v, ut_vec3f c)
{
    ut__appel *a = pr->appel;
    uint64_t key = ((uint64_t)(u < v ? u : v) << 32 | (u < v ? v : u)) + 1;
    size_t j;
    ut_status st;
    if (u == v)
        return UT_OK;
    if (2 * (a->n_edge + 1) > a->cap_etab && (st = etab_grow(pr->ctx, a)) != UT_OK)
        return st;
    for (j = (size_t)((key * 0x9e3779b97f4a7c15ull) >> 20) & (a->cap_etab - 1); a->etab[j];
         j = (j + 1) & (a->cap_etab - 1))
        if (a->etab[j] == key)
            return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&a->edge, &a->cap_edge, a->n_edge + 1,
                       sizeof *a->edge)) != UT_OK ||
        (st = ut__grow(pr->ctx, (void **)&a->edge_col, &a->cap_edge_col, a->n_edge + 1,
                       sizeof *a->edge_col)) != UT_OK)
        return st;
    a->etab[j] = key;
    a->edge[a->n_edge][0] = u;
    a->edge[a->n_edge][1] = v;
    a->edge_col[a->n_edge++] = c;
    return UT_OK;
}

static ut_status appel_begin(prep *pr)
{
    if (!pr->appel && !(pr->appel = ut__calloc(pr->ctx, 1, sizeof *pr->appel)))
        return ut__nomem(pr->ctx, "the hidden-line mesh");
    return UT_OK;
}

ut_status ut__appel_add(prep *pr, const ut_vec3d w[3], ut_vec3f c)
{
    acv buf[16];
    uint32_t id[16];
    int n, k;
    ut_status st;
    ut__appel *a;
    if ((st = appel_begin(pr)) != UT_OK)
        return st;
    a = pr->appel;
    for (k = 0; k < 3; k++) {
        ut_vec4d q = clip_of(pr, w[k]);
        buf[k].c[0] = q.x; buf[k].c[1] = q.y; buf[k].c[2] = q.z; buf[k].c[3] = q.w;
        buf[k].orig = true;
    }
    if (!(n = clip_poly(buf, 3))) {
        pr->counts->clipped_away++;
        return UT_OK;
    }
    for (k = 0; k < n; k++)
        if (!(buf[k].c[3] > 0) || (st = vertex_of(pr, buf[k].c, &id[k])) != UT_OK)
            return buf[k].c[3] > 0 ? st : UT_OK;
    for (k = 0; k < n; k++)
        if (buf[k].orig && (st = add_edge(pr, id[k], id[(k + 1) % n], c)) != UT_OK)
            return st;
    for (k = 1; k + 1 < n; k++) {
        if ((st = ut__grow(pr->ctx, (void **)&a->tri, &a->cap_tri, a->n_tri + 1,
                           sizeof *a->tri)) != UT_OK ||
            (st = ut__grow(pr->ctx, (void **)&a->tri_col, &a->cap_tri_col, a->n_tri + 1,
                           sizeof *a->tri_col)) != UT_OK)
            return st;
        a->tri[a->n_tri][0] = id[0];
        a->tri[a->n_tri][1] = id[k];
        a->tri[a->n_tri][2] = id[k + 1];
        a->tri_col[a->n_tri++] = c;
    }
    return UT_OK;
}

ut_status ut__appel_add_line(prep *pr, ut_vec3d p, ut_vec3d q, ut_vec3f c)
{
    double e[2][4], t0 = 0, t1 = 1, d0[4], d1[4];
    ut_vec4d a = clip_of(pr, p), b = clip_of(pr, q);
    uint32_t u, v;
    ut_status st;
    int plane, k;
    if ((st = appel_begin(pr)) != UT_OK)
        return st;
    d0[0] = a.x; d0[1] = a.y; d0[2] = a.z; d0[3] = a.w;
    d1[0] = b.x; d1[1] = b.y; d1[2] = b.z; d1[3] = b.w;
    for (plane = 0; plane < 6; plane++) {        /* Liang-Barsky */
        double da = pdist(d0, plane), db = pdist(d1, plane);
        if (!(da >= 0) && !(db >= 0))
            return UT_OK;
        if (!(da >= 0))
            t0 = fmax(t0, da / (da - db));
        else if (!(db >= 0))
            t1 = fmin(t1, da / (da - db));
    }
    if (!(t1 > t0))
        return UT_OK;
    for (k = 0; k < 4; k++) {
        e[0][k] = d0[k] + t0 * (d1[k] - d0[k]);
        e[1][k] = d0[k] + t1 * (d1[k] - d0[k]);
    }
    if (!(e[0][3] > 0) || !(e[1][3] > 0))
        return UT_OK;
    if ((st = vertex_of(pr, e[0], &u)) != UT_OK || (st = vertex_of(pr, e[1], &v)) != UT_OK)
        return st;
    return add_edge(pr, u, v, c);
}

/* The world point of screen point s (x, y px, NDC z) by the inverse of the view. */
static ut_vec3d unproject(const prep *pr, const ut_mat4d *inv, const double s[3])
{
    double x = 2 * s[0] / pr->o.width - 1, y = 1 - 2 * s[1] / pr->o.height;
    ut_vec4d h = ut__m4_point4(inv, ut__v3(x, y, s[2]));
    return ut__v3(h.x / h.w, h.y / h.w, h.z / h.w);
}

/* One visible piece as a raster line (and a vector when asked). */
static ut_status piece_out(prep *pr, const ut_mat4d *inv, bool have_inv, const double p[2][3],
                           ut_vec3f c)
{
    ut__rline *l;
    ut_status st;
    float f = 1;
    int e;
    if (pr->o.lines.depth_cue && have_inv)
        f = 0.5f * (ut__line_cue(pr, unproject(pr, inv, p[0])) +
                    ut__line_cue(pr, unproject(pr, inv, p[1])));
    if ((st = ut__grow(pr->ctx, (void **)&pr->lines, &pr->cap_lines, pr->n_lines + 1,
                       sizeof *pr->lines)) != UT_OK)
        return st;
    l = &pr->lines[pr->n_lines++];
    for (e = 0; e < 2; e++) {
        l->x[e] = (float)p[e][0];
        l->y[e] = (float)p[e][1];
        l->z[e] = (float)p[e][2];
    }
    l->rgba[0] = c.x * f;
    l->rgba[1] = c.y * f;
    l->rgba[2] = c.z * f;
    l->rgba[3] = 1;
    return ut__vec_add(pr, p[0][0], p[0][1], p[1][0], p[1][1], l->rgba);
}

ut_status ut__appel_finish(prep *pr, ut_raster_stats *rs)
{
    ut__appel *a = pr->appel;
    ut__hl_in in;
    ut__hl_out out;
    ut_mat4d inv;
    bool have_inv;
    size_t i;
    ut_status st = UT_OK;
    if (!a)
        return UT_OK;
    memset(&in, 0, sizeof in);
    in.v = (const double (*)[3])a->v;
    in.n_v = a->n_v;
    in.tri = (const uint32_t (*)[3])a->tri;
    in.n_tri = a->n_tri;
    in.edge = (const uint32_t (*)[2])a->edge;
    in.n_edge = a->n_edge;
    in.width = pr->o.width;
    in.height = pr->o.height;
    if ((st = ut__hidden_lines(pr->ctx, &in, &out)) != UT_OK)
        return st;
    have_inv = ut_m4d_invert(&pr->vp, &inv);
    for (i = 0; i < out.n && st == UT_OK; i++) {
        uint32_t s = out.seg[i].src;
        ut_vec3f c = s < a->n_edge ? a->edge_col[s]
                                   : a->tri_col[out.isect[s - a->n_edge].face[0]];
        st = piece_out(pr, &inv, have_inv, (const double (*)[3])out.seg[i].p, c);
    }
    rs->hidden_contour_edges = out.contour_edges;
    rs->hidden_intersections = out.n_isect;
    rs->hidden_recounts = out.recounts;
    ut__hl_out_free(pr->ctx, &out);
    return st;
}

void ut__appel_free(prep *pr)
{
    ut__appel *a = pr->appel;
    if (!a)
        return;
    ut__free(pr->ctx, a->v);
    ut__free(pr->ctx, a->vtab);
    ut__free(pr->ctx, a->tri);
    ut__free(pr->ctx, a->tri_col);
    ut__free(pr->ctx, a->edge);
    ut__free(pr->ctx, a->edge_col);
    ut__free(pr->ctx, a->etab);
    ut__free(pr->ctx, a);
    pr->appel = NULL;
}
