/* src/geom/patch.c: Bezier and B-spline patches: evaluation (Bernstein and the matrix form
 * S M G M^T T^T), limit normals at collapsed edges, and crack-free uniform or adaptive
 * tessellation with its error measured against the exact surface (docs/rendering.md,
 * "Curves and surfaces").  Evaluation in double; mesh positions are stored as float, so
 * tolerances below about 2^-20 of the patch set's extent are clamped (with a warning). */
#include "geom.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXD 8                 /* degree 7 + 1 */

static const double MB[4][4] = {
    { -1, 3, -3, 1 }, { 3, -6, 3, 0 }, { -3, 3, 0, 0 }, { 1, 0, 0, 0 } };
static const double MS[4][4] = {
    { -1 / 6.0, 3 / 6.0, -3 / 6.0, 1 / 6.0 }, { 3 / 6.0, -6 / 6.0, 3 / 6.0, 0 },
    { -3 / 6.0, 0, 3 / 6.0, 0 }, { 1 / 6.0, 4 / 6.0, 1 / 6.0, 0 } };
static const double MB_INV[4][4] = {
    { 0, 0, 0, 1 }, { 0, 0, 1.0 / 3, 1 }, { 0, 1.0 / 3, 2.0 / 3, 1 }, { 1, 1, 1, 1 } };

/* Bernstein basis of degree d at t and its derivative (d/dt B_{i,d} = d (B_{i-1,d-1} -
 * B_{i,d-1})); B by the recurrence B_{i,k} = (1-t) B_{i,k-1} + t B_{i-1,k-1}. */
static void basis(int d, double t, double *b)
{
    int i, k;
    b[0] = 1;
    for (i = 1; i <= d; i++)
        b[i] = 0;
    for (k = 1; k <= d; k++)
        for (i = k; i >= 0; i--)
            b[i] = (1 - t) * b[i] + (i > 0 ? t * b[i - 1] : 0);
}

static void bernstein(int d, double t, double *b, double *db)
{
    double lower[MAXD];
    int i;
    basis(d, t, b);
    basis(d - 1, t, lower);
    for (i = 0; i <= d; i++)
        db[i] = d * ((i > 0 ? lower[i - 1] : 0) - (i < d ? lower[i] : 0));
}

static void eval_full(const ut_vec3d *cp, int du, int dv, double u, double v, ut_vec3d *p,
                      ut_vec3d *pu, ut_vec3d *pv, ut_vec3d *puv)
{
    double bu[MAXD], dbu[MAXD], bv[MAXD], dbv[MAXD];
    ut_vec3d P = { 0, 0, 0 }, Pu = P, Pv = P, Puv = P;
    int i, j;
    bernstein(du, u, bu, dbu);
    bernstein(dv, v, bv, dbv);
    for (i = 0; i <= du; i++)
        for (j = 0; j <= dv; j++) {
            ut_vec3d c = cp[i * (dv + 1) + j];
            P = ut_v3d_add(P, ut_v3d_scale(c, bu[i] * bv[j]));
            Pu = ut_v3d_add(Pu, ut_v3d_scale(c, dbu[i] * bv[j]));
            Pv = ut_v3d_add(Pv, ut_v3d_scale(c, bu[i] * dbv[j]));
            Puv = ut_v3d_add(Puv, ut_v3d_scale(c, dbu[i] * dbv[j]));
        }
    if (p) *p = P;
    if (pu) *pu = Pu;
    if (pv) *pv = Pv;
    if (puv) *puv = Puv;
}

void ut__patch_eval(const ut_vec3d *cp, int du, int dv, double u, double v, ut_vec3d *p,
                    ut_vec3d *pu, ut_vec3d *pv)
{
    eval_full(cp, du, dv, u, v, p, pu, pv, NULL);
}

ut_vec3d ut__patch_eval_matrix(const ut_vec3d g[16], bool bspline, double u, double v)
{
    const double (*M)[4] = bspline ? MS : MB;
    double S[4] = { u * u * u, u * u, u, 1 }, T[4] = { v * v * v, v * v, v, 1 };
    double sm[4], tm[4], r[3] = { 0, 0, 0 };
    int i, j;
    for (j = 0; j < 4; j++) {            /* S M and T M (so S M G M^T T^T = (S M) G (T M)^T) */
        sm[j] = tm[j] = 0;
        for (i = 0; i < 4; i++) {
            sm[j] += S[i] * M[i][j];
            tm[j] += T[i] * M[i][j];
        }
    }
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double w = sm[i] * tm[j];
            r[0] += w * g[4 * i + j].x;
            r[1] += w * g[4 * i + j].y;
            r[2] += w * g[4 * i + j].z;
        }
    return ut_v3d(r[0], r[1], r[2]);
}

void ut__bspatch_to_bezier(const ut_vec3d g[16], ut_vec3d out[16])
{
    double C[4][4];
    int i, j, k, l;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            C[i][j] = 0;
            for (k = 0; k < 4; k++)
                C[i][j] += MB_INV[i][k] * MS[k][j];
        }
    for (i = 0; i < 4; i++)             /* out = C G C^T */
        for (j = 0; j < 4; j++) {
            ut_vec3d s = { 0, 0, 0 };
            for (k = 0; k < 4; k++)
                for (l = 0; l < 4; l++)
                    s = ut_v3d_add(s, ut_v3d_scale(g[4 * k + l], C[i][k] * C[j][l]));
            out[4 * i + j] = s;
        }
}

static double net_size2(const ut_vec3d *cp, int du, int dv)
{
    ut_vec3d lo = cp[0], hi = cp[0];
    int i, n = (du + 1) * (dv + 1);
    for (i = 1; i < n; i++) {
        lo.x = fmin(lo.x, cp[i].x); lo.y = fmin(lo.y, cp[i].y); lo.z = fmin(lo.z, cp[i].z);
        hi.x = fmax(hi.x, cp[i].x); hi.y = fmax(hi.y, cp[i].y); hi.z = fmax(hi.z, cp[i].z);
    }
    return ut_v3d_dot(ut_v3d_sub(hi, lo), ut_v3d_sub(hi, lo));
}

/* A collapsed edge u = 0 (row 0 one point) makes dQ/dv vanish there: dQ/dv(u, v) =
 * u d2Q/dudv(0, v) + O(u^2), so the limit of dQ/du x dQ/dv is along dQ/du x d2Q/dudv (the
 * sign flips at u = 1, where dQ/dv = -(1-u) d2Q/dudv + ...); likewise for v.  Where that
 * vanishes too (a corner where two edges collapse, a cusp) step into the patch; then the
 * control net's diagonals; then +z.  The test is relative to the net's size, so it holds
 * for patches of 1e-6 and of 1e6 units. */
ut_vec3d ut__patch_normal(const ut_vec3d *cp, int du, int dv, double u, double v)
{
    ut_vec3d p, pu, pv, puv, n;
    double L2 = net_size2(cp, du, dv), tiny = 1e-20 * L2 * L2;
    int k;
    eval_full(cp, du, dv, u, v, &p, &pu, &pv, &puv);
    n = ut_v3d_cross(pu, pv);
    if (!(ut_v3d_dot(n, n) > tiny)) {
        if (ut_v3d_dot(pv, pv) <= ut_v3d_dot(pu, pu))
            n = ut_v3d_scale(ut_v3d_cross(pu, puv), u < 0.5 ? 1 : -1);
        else
            n = ut_v3d_scale(ut_v3d_cross(puv, pv), v < 0.5 ? 1 : -1);
    }
    for (k = 1; k <= 6 && !(ut_v3d_dot(n, n) > tiny); k++) {
        double e = pow(10.0, -k);
        double uu = u < 0.5 ? u + e : u - e, vv = v < 0.5 ? v + e : v - e;
        eval_full(cp, du, dv, uu, vv, &p, &pu, &pv, NULL);
        n = ut_v3d_cross(pu, pv);
    }
    if (!(ut_v3d_dot(n, n) > tiny)) {
        int c = (du + 1) * (dv + 1);
        n = ut_v3d_cross(ut_v3d_sub(cp[c - 1], cp[0]), ut_v3d_sub(cp[dv], cp[du * (dv + 1)]));
    }
    n = ut_v3d_normalize(n);
    if (n.x == 0 && n.y == 0 && n.z == 0)
        n = ut_v3d(0, 0, 1);
    return n;
}

/* ---- tessellation ---- */

void ut__pmesh_free(ut__pmesh *m)
{
    if (!m || !m->ctx)
        return;
    ut__free(m->ctx, m->pos);
    ut__free(m->ctx, m->nrm);
    ut__free(m->ctx, m->uv);
    ut__free(m->ctx, m->patch);
    ut__free(m->ctx, m->tri);
    memset(m, 0, sizeof *m);
}

typedef struct builder {
    ut__pmesh *m;
    const ut_vec3d *cp;
    int du, dv;
    uint32_t patch;
    bool flip;
} builder;

static ut_status reserve(ut__pmesh *m, size_t nv, size_t nt)
{
    ut_context *ctx = m->ctx;
    size_t cap = m->cap_v;
    ut_status st;
    if (m->n_v + nv > 0xfffffff0u)
        return ut__fail(ctx, UT_ERR_RANGE, "tessellation: more than 2^32 vertices");
    if (m->n_v + nv > cap) {
        size_t nc = cap ? cap : 1024;
        while (nc < m->n_v + nv)
            nc *= 2;
        {
            ut_vec3f *p = ut__realloc(ctx, m->pos, nc * sizeof *p);
            if (!p) return ut__nomem(ctx, "tessellation vertices");
            m->pos = p;
        }
        {
            ut_vec3f *p = ut__realloc(ctx, m->nrm, nc * sizeof *p);
            if (!p) return ut__nomem(ctx, "tessellation normals");
            m->nrm = p;
        }
        {
            ut_vec2d *p = ut__realloc(ctx, m->uv, nc * sizeof *p);
            if (!p) return ut__nomem(ctx, "tessellation parameters");
            m->uv = p;
        }
        {
            uint32_t *p = ut__realloc(ctx, m->patch, nc * sizeof *p);
            if (!p) return ut__nomem(ctx, "tessellation patch ids");
            m->patch = p;
        }
        m->cap_v = nc;
    }
    if ((st = ut__grow(ctx, (void **)&m->tri, &m->cap_t, 3 * (m->n_t + nt), sizeof *m->tri)))
        return st;
    return UT_OK;
}

static uint32_t vertex(builder *b, ut_vec3d p, double u, double v)
{
    ut__pmesh *m = b->m;
    ut_vec3d n = ut__patch_normal(b->cp, b->du, b->dv, u, v);
    uint32_t i = (uint32_t)m->n_v++;
    if (b->flip)
        n = ut_v3d_scale(n, -1);
    m->pos[i] = ut_v3f_from_d(p);
    m->nrm[i] = ut_v3f_from_d(n);
    m->uv[i].x = u;
    m->uv[i].y = v;
    m->patch[i] = b->patch;
    return i;
}

static bool same_pos(ut_vec3f a, ut_vec3f b)
{
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

/* One triangle, counter-clockwise in (u, v) (clockwise with flip); triangles with two equal
 * positions (at a collapsed edge) are left out, which keeps every other edge paired. */
static void tri(builder *b, uint32_t i0, uint32_t i1, uint32_t i2)
{
    ut__pmesh *m = b->m;
    const ut_vec2d *a = &m->uv[i0], *c = &m->uv[i1], *d = &m->uv[i2];
    double area = (c->x - a->x) * (d->y - a->y) - (c->y - a->y) * (d->x - a->x);
    uint32_t *t;
    if (same_pos(m->pos[i0], m->pos[i1]) || same_pos(m->pos[i1], m->pos[i2]) ||
        same_pos(m->pos[i0], m->pos[i2]))
        return;
    if ((area < 0) != b->flip) {
        uint32_t s = i1;
        i1 = i2;
        i2 = s;
    }
    t = m->tri + 3 * m->n_t++;
    t[0] = i0;
    t[1] = i1;
    t[2] = i2;
}

/* Side s of a patch: 0 u = 0, 1 u = 1 (parameter v), 2 v = 0, 3 v = 1 (parameter u). */
static int side_points(const ut_vec3d *cp, int du, int dv, int s, ut_vec3d *out)
{
    int k, d = s < 2 ? dv : du;
    for (k = 0; k <= d; k++)
        out[k] = s == 0 ? cp[k] : s == 1 ? cp[du * (dv + 1) + k]
               : s == 2 ? cp[k * (dv + 1)] : cp[k * (dv + 1) + dv];
    return d;
}

static int cmp3(ut_vec3d a, ut_vec3d b)
{
    if (a.x != b.x) return a.x < b.x ? -1 : 1;
    if (a.y != b.y) return a.y < b.y ? -1 : 1;
    if (a.z != b.z) return a.z < b.z ? -1 : 1;
    return 0;
}

/* The canonical direction of a side: the lexicographically smaller end first (ties broken
 * inwards), so both patches sharing the curve see the same point sequence. */
static bool reversed(const ut_vec3d *c, int d)
{
    int k;
    for (k = 0; k < d - k; k++) {
        int r = cmp3(c[k], c[d - k]);
        if (r)
            return r > 0;
    }
    return false;
}

static double max_d2(const ut_vec3d *c, int d, int stride)
{
    double m = 0;
    int k;
    for (k = 0; k + 2 <= d; k++) {
        ut_vec3d a = c[k * stride], b = c[(k + 1) * stride], e = c[(k + 2) * stride];
        ut_vec3d dd = ut_v3d_add(ut_v3d_sub(a, ut_v3d_scale(b, 2)), e);
        m = fmax(m, ut_v3d_length(dd));
    }
    return m;
}

static bool side_collapsed(const ut_vec3d *cp, int du, int dv, int s)
{
    ut_vec3d c[MAXD];
    int d = side_points(cp, du, dv, s, c), k;
    for (k = 1; k <= d; k++)
        if (cmp3(c[k], c[0]))
            return false;
    return true;
}

/* Segments n with d(d-1) max|D2 P| / (8 n^2) <= tol: the bound on the distance between a
 * degree-d Bezier curve and its n-segment uniform interpolant. */
static int count_for(double m2, double tol)
{
    double n = ceil(sqrt(m2 / tol));
    if (!(n >= 1))
        return 1;
    return n > UT__PATCH_MAX_N ? UT__PATCH_MAX_N : (int)n;
}

typedef struct side {
    int      n;                       /* segments */
    uint32_t v[UT__PATCH_MAX_N + 1];  /* vertex indices in the patch's own direction */
} side;

static void make_side(builder *b, int s, side *out, int n)
{
    ut_vec3d c[MAXD], e[MAXD];
    int d = side_points(b->cp, b->du, b->dv, s, c), k;
    bool rev = reversed(c, d);
    for (k = 0; k <= d; k++)
        e[k] = rev ? c[d - k] : c[k];
    out->n = n;
    for (k = 0; k <= n; k++) {
        /* canonical sample j = k or n - k at t = j / n, de Casteljau-free Bernstein sum */
        int j = rev ? n - k : k, i;
        double t = (double)j / n, w[MAXD];
        ut_vec3d p = { 0, 0, 0 };
        double par = (double)k / n;
        basis(d, t, w);
        for (i = 0; i <= d; i++)
            p = ut_v3d_add(p, ut_v3d_scale(e[i], w[i]));
        out->v[k] = s == 0 ? vertex(b, p, 0, par) : s == 1 ? vertex(b, p, 1, par)
                  : s == 2 ? vertex(b, p, par, 0) : vertex(b, p, par, 1);
    }
}

/* Triangulate the strip between an outer side (a[0..na]) and an inner row (in[0..ni-1] at
 * parameters (first + k) / nin): advance along whichever has the nearer next parameter. */
static void zip(builder *b, const uint32_t *a, int na, const uint32_t *in, int ni, int nin)
{
    int i = 0, j = 0;
    while (i < na || j < ni - 1) {
        double pa = i < na ? (double)(i + 1) / na : 2;
        double pb = j < ni - 1 ? (double)(j + 2) / nin : 2;
        if (i < na && (j >= ni - 1 || pa <= pb)) {
            tri(b, a[i], a[i + 1], in[j]);
            i++;
        } else {
            tri(b, a[i], in[j], in[j + 1]);
            j++;
        }
    }
}

/* The counts one patch needs on its own: grid nu x nv and per side the larger of the side
 * curve's bound and the grid's count along it. */
typedef struct plan {
    int nu, nv, sn[4];
} plan;

static void plan_patch(const ut_vec3d *cp, int du, int dv, double tol, plan *pl)
{
    double muu = 0, mvv = 0, muv = 0;
    int i, j, s;
    for (j = 0; j <= dv; j++)
        muu = fmax(muu, max_d2(cp + j, du, dv + 1));
    for (i = 0; i <= du; i++)
        mvv = fmax(mvv, max_d2(cp + i * (dv + 1), dv, 1));
    for (i = 0; i < du; i++)
        for (j = 0; j < dv; j++) {
            const ut_vec3d *q = cp + i * (dv + 1) + j;
            ut_vec3d t = ut_v3d_sub(ut_v3d_add(q[dv + 2], q[0]), ut_v3d_add(q[dv + 1], q[1]));
            muv = fmax(muv, ut_v3d_length(t));
        }
    muu *= du * (du - 1);
    mvv *= dv * (dv - 1);
    muv *= du * dv;
    /* (1/8)(Muu/nu^2 + 2 Muv/(nu nv) + Mvv/nv^2) <= tol with nu^2 >= (Muu+Muv)/(2 tol),
     * nv^2 >= (Mvv+Muv)/(2 tol) (the bound of Filip, Magedson and Markot 1986 with
     * |Q_uu| <= du(du-1) max|D2_u P|, |Q_uv| <= du dv max|D_u D_v P|, ...) */
    pl->nu = count_for((muu + muv) / 2, tol);
    pl->nv = count_for((mvv + muv) / 2, tol);
    for (s = 0; s < 4; s++) {
        ut_vec3d c[MAXD], e[MAXD];
        int d = side_points(cp, du, dv, s, c), k, g = s < 2 ? pl->nv : pl->nu, n;
        bool rev = reversed(c, d);
        for (k = 0; k <= d; k++)
            e[k] = rev ? c[d - k] : c[k];
        n = count_for(d * (d - 1) * max_d2(e, d, 1) / 8, tol);
        pl->sn[s] = n > g ? n : g;
    }
}

static ut_status patch_tess(builder *b, const plan *pl)
{
    ut__pmesh *m = b->m;
    const ut_vec3d *cp = b->cp;
    int du = b->du, dv = b->dv, nu = pl->nu, nv = pl->nv, sn[4], s, a, c;
    size_t nvert, ntri;
    side *sd = NULL;
    uint32_t *grid = NULL;
    ut_status st;
    bool plain;
    for (s = 0; s < 4; s++)
        sn[s] = pl->sn[s];
    /* A collapsed side (one point: a pole) makes no edges of its own (its triangles are
     * dropped), so its count is free: give it the grid's, so that each triangle of the fan
     * around the pole has a pole vertex with its own parameter. */
    for (s = 0; s < 4; s++)
        if (side_collapsed(cp, du, dv, s))
            sn[s] = s < 2 ? nv : nu;
    plain = sn[0] == nv && sn[1] == nv && sn[2] == nu && sn[3] == nu;
    if (!plain) {
        nu = nu < 2 ? 2 : nu;
        nv = nv < 2 ? 2 : nv;
    }
    nvert = (size_t)(nu + 1) * (size_t)(nv + 1) + (size_t)(sn[0] + sn[1] + sn[2] + sn[3] + 4);
    ntri = 2 * (size_t)nu * (size_t)nv + 2 * (size_t)(sn[0] + sn[1] + sn[2] + sn[3]) + 8;
    if ((st = reserve(m, nvert, ntri)) != UT_OK)
        return st;
    sd = ut__calloc(m->ctx, 4, sizeof *sd);
    grid = ut__calloc(m->ctx, (size_t)(nu + 1) * (size_t)(nv + 1), sizeof *grid);
    if (!sd || !grid) {
        ut__free(m->ctx, sd);
        ut__free(m->ctx, grid);
        return ut__nomem(m->ctx, "patch tessellation");
    }
    for (s = 0; s < 4; s++)
        make_side(b, s, &sd[s], sn[s]);
    for (a = 1; a < nu; a++)
        for (c = 1; c < nv; c++) {
            double u = (double)a / nu, v = (double)c / nv;
            ut_vec3d p;
            eval_full(cp, du, dv, u, v, &p, NULL, NULL, NULL);
            grid[a * (nv + 1) + c] = vertex(b, p, u, v);
        }
    if (plain) {
        for (c = 0; c <= nv; c++) {
            grid[c] = sd[0].v[c];
            grid[nu * (nv + 1) + c] = sd[1].v[c];
        }
        for (a = 0; a <= nu; a++) {
            grid[a * (nv + 1)] = sd[2].v[a];
            grid[a * (nv + 1) + nv] = sd[3].v[a];
        }
        for (a = 0; a < nu; a++)
            for (c = 0; c < nv; c++) {
                uint32_t g00 = grid[a * (nv + 1) + c], g01 = grid[a * (nv + 1) + c + 1];
                uint32_t g10 = grid[(a + 1) * (nv + 1) + c], g11 = grid[(a + 1) * (nv + 1) + c + 1];
                tri(b, g00, g10, g11);
                tri(b, g00, g11, g01);
            }
    } else {
        uint32_t *row = grid;         /* reuse: inner rows are contiguous; columns copied */
        uint32_t col[UT__PATCH_MAX_N + 1];
        memset(col, 0, sizeof col);
        for (a = 1; a + 1 < nu; a++)
            for (c = 1; c + 1 < nv; c++) {
                uint32_t g00 = grid[a * (nv + 1) + c], g01 = grid[a * (nv + 1) + c + 1];
                uint32_t g10 = grid[(a + 1) * (nv + 1) + c], g11 = grid[(a + 1) * (nv + 1) + c + 1];
                tri(b, g00, g10, g11);
                tri(b, g00, g11, g01);
            }
        zip(b, sd[0].v, sd[0].n, row + 1 * (nv + 1) + 1, nv - 1, nv);
        zip(b, sd[1].v, sd[1].n, row + (nu - 1) * (nv + 1) + 1, nv - 1, nv);
        for (a = 1; a < nu; a++)
            col[a - 1] = grid[a * (nv + 1) + 1];
        zip(b, sd[2].v, sd[2].n, col, nu - 1, nu);
        for (a = 1; a < nu; a++)
            col[a - 1] = grid[a * (nv + 1) + nv - 1];
        zip(b, sd[3].v, sd[3].n, col, nu - 1, nu);
    }
    ut__free(m->ctx, sd);
    ut__free(m->ctx, grid);
    return UT_OK;
}

/* A side as a sort key: its degree and canonical control points (-0 as +0). */
typedef struct skey {
    double   c[3 * MAXD + 1];
    size_t   slot;                /* 4 * patch + side */
} skey;

static int cmp_skey(const void *x, const void *y)
{
    const skey *a = x, *b = y;
    int i;
    for (i = 0; i < 3 * MAXD + 1; i++)
        if (a->c[i] != b->c[i])
            return a->c[i] < b->c[i] ? -1 : 1;
    return 0;
}

/* Patches sharing a side (the same canonical control points) all take the largest count any
 * of them needs there: the count still depends only on the side's curve and the patches
 * that share it, so both sides of a seam get the same vertices.  Sorting keeps it
 * O(s log s) in the number of sides. */
static ut_status share_sides(ut_context *ctx, const ut__patch_set *ps, plan *plans)
{
    skey *keys = ut__calloc(ctx, 4 * ps->n + 1, sizeof *keys);
    size_t i, j, n = 4 * ps->n;
    if (!keys)
        return ut__nomem(ctx, "tessellation side keys");
    for (i = 0; i < n; i++) {
        ut_vec3d c[MAXD];
        size_t k = i / 4;
        int s = (int)(i % 4), d = side_points(ps->cp + ps->first[k], ps->du[k], ps->dv[k], s, c);
        bool rev = reversed(c, d);
        int q;
        keys[i].c[0] = d;
        for (q = 0; q <= d; q++) {
            ut_vec3d e = rev ? c[d - q] : c[q];
            keys[i].c[1 + 3 * q] = e.x + 0.0;
            keys[i].c[2 + 3 * q] = e.y + 0.0;
            keys[i].c[3 + 3 * q] = e.z + 0.0;
        }
        keys[i].slot = i;
    }
    qsort(keys, n, sizeof *keys, cmp_skey);
    for (i = 0; i < n; i = j) {
        int best = 0;
        size_t q;
        for (j = i; j < n && !cmp_skey(&keys[i], &keys[j]); j++)
            best = plans[keys[j].slot / 4].sn[keys[j].slot % 4] > best
                       ? plans[keys[j].slot / 4].sn[keys[j].slot % 4] : best;
        for (q = i; q < j; q++)
            plans[keys[q].slot / 4].sn[keys[q].slot % 4] = best;
    }
    ut__free(ctx, keys);
    return UT_OK;
}

ut_status ut__pmesh_build(ut_context *ctx, const ut__patch_set *ps, int n, double tol, bool flip,
                          ut__pmesh *out)
{
    size_t k;
    ut_status st = UT_OK;
    double ext = 0;
    plan *plans = NULL;
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if (n > UT__PATCH_MAX_N)
        n = UT__PATCH_MAX_N;
    for (k = 0; k < ps->n_cp; k++)
        ext = fmax(ext, fmax(fabs(ps->cp[k].x), fmax(fabs(ps->cp[k].y), fabs(ps->cp[k].z))));
    if (n <= 0) {
        double tmin = ext * 0x1p-20;      /* 8 float spacings of the largest coordinate */
        if (!(tol > 0) || !isfinite(tol))
            return ut__fail(ctx, UT_ERR_RANGE, "tessellation: tolerance %g must be > 0", tol);
        if (tol < tmin) {
            char msg[200];
            snprintf(msg, sizeof msg, "tessellation: tolerance %g is below the float resolution "
                     "of the patches (extent %g); clamped to %g", tol, ext, tmin);
            if (ctx->log_fn)
                ctx->log_fn(ctx->log_user, msg);
            tol = tmin;
            out->clamped = true;
        }
        out->tol = tol;
    }
    if (!(plans = ut__calloc(ctx, ps->n ? ps->n : 1, sizeof *plans)))
        return ut__nomem(ctx, "tessellation plans");
    for (k = 0; k < ps->n; k++) {
        if (n > 0) {
            plans[k].nu = plans[k].nv = n;
            plans[k].sn[0] = plans[k].sn[1] = plans[k].sn[2] = plans[k].sn[3] = n;
        } else {
            plan_patch(ps->cp + ps->first[k], ps->du[k], ps->dv[k], tol, &plans[k]);
        }
    }
    if (n <= 0)
        st = share_sides(ctx, ps, plans);
    if (st == UT_OK) {
        /* what the mesh and its triangle soup will take: per vertex a position, normal,
         * uv and patch; per triangle three indices and, in the soup, three corners */
        double bytes = 0;
        for (k = 0; k < ps->n; k++) {
            double nv = (plans[k].nu + 1.0) * (plans[k].nv + 1.0);
            double nt = 2.0 * plans[k].nu * plans[k].nv;
            bytes += nv * (2 * sizeof(ut_vec3f) + sizeof(ut_vec2d) + 4) +
                     nt * (3 * 4 + 3 * 2 * sizeof(ut_vec3f));
        }
        st = ut__mem_check(ctx, bytes, "the tessellation");
    }
    for (k = 0; k < ps->n && st == UT_OK; k++) {
        builder b;
        b.m = out;
        b.cp = ps->cp + ps->first[k];
        b.du = ps->du[k];
        b.dv = ps->dv[k];
        b.patch = (uint32_t)k;
        b.flip = flip;
        st = patch_tess(&b, &plans[k]);
    }
    ut__free(ctx, plans);
    if (st != UT_OK)
        ut__pmesh_free(out);
    return st;
}

ut_status ut__pmesh_soup(const ut__pmesh *m, ut__tess *out)
{
    size_t i;
    memset(out, 0, sizeof *out);
    out->ctx = m->ctx;
    if (!m->n_t)
        return UT_OK;
    out->pos = ut__calloc(m->ctx, 3 * m->n_t, sizeof *out->pos);
    out->nrm = ut__calloc(m->ctx, 3 * m->n_t, sizeof *out->nrm);
    if (!out->pos || !out->nrm) {
        ut__tess_free(out);
        return ut__nomem(m->ctx, "patch triangles");
    }
    for (i = 0; i < 3 * m->n_t; i++) {
        out->pos[i] = m->pos[m->tri[i]];
        out->nrm[i] = m->nrm[m->tri[i]];
    }
    out->n_tris = m->n_t;
    out->cap = 3 * m->n_t;
    return UT_OK;
}

ut_status ut__tess_patches_tol(ut_context *ctx, const ut__patch_set *ps, double tol,
                               ut__tess *out)
{
    ut__pmesh m;
    ut_status st = ut__pmesh_build(ctx, ps, 0, tol, false, &m);
    memset(out, 0, sizeof *out);
    out->ctx = ctx;
    if (st != UT_OK)
        return st;
    st = ut__pmesh_soup(&m, out);
    ut__pmesh_free(&m);
    return st;
}

void ut__pmesh_error(const ut__patch_set *ps, const ut__pmesh *m, bool flip, ut__tess_err *e)
{
    /* barycentric sample pattern: the order-4 lattice without the corners, plus one point
     * next to each corner (big meshes: the order-2 lattice, the centroid and the three) */
    static const double full[][3] = {
        { .75, .25, 0 }, { .5, .5, 0 }, { .25, .75, 0 }, { 0, .75, .25 }, { 0, .5, .5 },
        { 0, .25, .75 }, { .25, 0, .75 }, { .5, 0, .5 }, { .75, 0, .25 }, { .5, .25, .25 },
        { .25, .5, .25 }, { .25, .25, .5 }, { .96, .02, .02 }, { .02, .96, .02 },
        { .02, .02, .96 } };
    static const double lite[][3] = {
        { .5, .5, 0 }, { 0, .5, .5 }, { .5, 0, .5 }, { 1 / 3.0, 1 / 3.0, 1 / 3.0 },
        { .96, .02, .02 }, { .02, .96, .02 }, { .02, .02, .96 } };
    bool big = m->n_t > 400000;
    const double (*pat)[3] = big ? lite : full;
    size_t np = big ? sizeof lite / sizeof lite[0] : sizeof full / sizeof full[0], t, s;
    double sum2 = 0, maxd = 0, mina = 1;
    memset(e, 0, sizeof *e);
    for (t = 0; t < m->n_t; t++) {
        const uint32_t *ix = m->tri + 3 * t;
        uint32_t pi = m->patch[ix[0]];
        const ut_vec3d *cp = ps->cp + ps->first[pi];
        int du = ps->du[pi], dv = ps->dv[pi];
        for (s = 0; s < np; s++) {
            double u = 0, v = 0, d, c;
            ut_vec3d q = { 0, 0, 0 }, nq = { 0, 0, 0 }, p, n;
            int k;
            for (k = 0; k < 3; k++) {
                double w = pat[s][k];
                u += w * m->uv[ix[k]].x;
                v += w * m->uv[ix[k]].y;
                q = ut_v3d_add(q, ut_v3d_scale(ut_v3d_from_f(m->pos[ix[k]]), w));
                nq = ut_v3d_add(nq, ut_v3d_scale(ut_v3d_from_f(m->nrm[ix[k]]), w));
            }
            eval_full(cp, du, dv, u, v, &p, NULL, NULL, NULL);
            n = ut__patch_normal(cp, du, dv, u, v);
            if (flip)
                n = ut_v3d_scale(n, -1);
            d = ut_v3d_length(ut_v3d_sub(p, q));
            sum2 += d * d;
            maxd = fmax(maxd, d);
            c = ut_v3d_dot(ut_v3d_normalize(nq), n);
            mina = fmin(mina, c);
            e->samples++;
        }
    }
    e->max_dist = maxd;
    e->rms_dist = e->samples ? sqrt(sum2 / (double)e->samples) : 0;
    e->max_angle_deg = acos(mina > 1 ? 1 : mina < -1 ? -1 : mina) * (180 / 3.14159265358979323846);
}

/* The largest singular value of the upper 3x3 of xf (power iteration on A^T A): how much
 * the object transform can stretch a length. */
static double max_stretch(const ut_mat4d *xf)
{
    double v[3] = { 0.577, 0.577, 0.578 }, s = 0;
    int it, i, j, k;
    for (it = 0; it < 32; it++) {
        double w[3] = { 0, 0, 0 }, z[3] = { 0, 0, 0 }, l;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                w[i] += xf->m[i][j] * v[j];
        for (k = 0; k < 3; k++)
            for (i = 0; i < 3; i++)
                z[k] += xf->m[i][k] * w[i];
        l = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
        if (!(l > 0))
            return 1;
        s = sqrt(l);
        for (k = 0; k < 3; k++)
            v[k] = z[k] / l;
    }
    return s > 0 && isfinite(s) ? s : 1;
}

double ut__tess_screen_tol(const ut__object *o, const ut_camera *cam, int height)
{
    ut_vec3d lo, hi, q;
    double d, px;
    if (!ut__object_bounds(o, &lo, &hi) || height <= 0)
        return 1e-3;
    /* the nearest point of the object's world box to the eye */
    q.x = fmin(fmax(cam->from.x, lo.x), hi.x);
    q.y = fmin(fmax(cam->from.y, lo.y), hi.y);
    q.z = fmin(fmax(cam->from.z, lo.z), hi.z);
    d = fmax(ut_v3d_length(ut_v3d_sub(q, cam->from)), cam->hither);
    px = cam->projection == UT_PROJECTION_ORTHO
             ? cam->ortho_height / height
             : 2 * d * tan(cam->fov_deg * (3.14159265358979323846 / 360)) / height;
    px /= max_stretch(&o->xf);
    return px > 0 && isfinite(px) ? 0.1 * px : 1e-3;
}
