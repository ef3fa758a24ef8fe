/* src/radiosity/mesh.c: patches and elements (docs/radiosity.md, "Meshing"): the scene's
 * mesh triangles in world space (double), consecutive coplanar pairs that form a convex quad
 * merged into one quad patch, each patch cut into a uniform grid of elements with edges
 * <= max_edge; points on a patch edge are computed from the edge's endpoints in a canonical
 * order, so neighbours with the same cut share them bit for bit and weld. */
#include "radiosity.h"
#include "../scene/scene_impl.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint64_t mix(uint64_t h, double d)
{
    uint64_t u;
    if (d == 0)
        d = 0;                                   /* -0 and +0 weld */
    memcpy(&u, &d, sizeof u);
    h ^= u + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    return h * 0xff51afd7ed558ccdull;
}

static ut_status rehash(ut_radiosity *rad, size_t cap)
{
    uint32_t *h = ut__calloc(rad->ctx, cap, sizeof *h);
    size_t i;
    if (!h)
        return ut__nomem(rad->ctx, "the radiosity vertex table");
    for (i = 0; i < rad->n_vtx; i++) {
        const ut_vec3d p = rad->vtx[i].p;
        size_t k = (size_t)(mix(mix(mix(0, p.x), p.y), p.z) & (cap - 1));
        while (h[k])
            k = (k + 1) & (cap - 1);
        h[k] = (uint32_t)(i + 1);
    }
    ut__free(rad->ctx, rad->hash);
    rad->hash = h;
    rad->hash_cap = cap;
    return UT_OK;
}

/* The vertex at exactly p on the surface (n, material), made when there is none. */
static ut_status vertex(ut_radiosity *rad, ut_vec3d p, ut_vec3d n, int material, uint32_t *out)
{
    size_t k;
    ut_status st;
    if (2 * (rad->n_vtx + 1) > rad->hash_cap &&
        (st = rehash(rad, rad->hash_cap ? 2 * rad->hash_cap : 1024)) != UT_OK)
        return st;
    k = (size_t)(mix(mix(mix(0, p.x), p.y), p.z) & (rad->hash_cap - 1));
    for (; rad->hash[k]; k = (k + 1) & (rad->hash_cap - 1)) {
        const ut__rvtx *v = &rad->vtx[rad->hash[k] - 1];
        if (v->p.x == p.x && v->p.y == p.y && v->p.z == p.z && v->material == material &&
            ut__v3_dot(v->n, n) > 1 - 1e-6) {
            *out = rad->hash[k] - 1;
            return UT_OK;
        }
    }
    if (rad->n_vtx >= UT_NO_INDEX - 1)
        return ut__fail(rad->ctx, UT_ERR_RANGE, "radiosity: more than 2^32 vertices");
    if ((st = ut__grow(rad->ctx, (void **)&rad->vtx, &rad->cap_vtx, rad->n_vtx + 1,
                       sizeof *rad->vtx)) != UT_OK)
        return st;
    rad->vtx[rad->n_vtx].p = p;
    rad->vtx[rad->n_vtx].n = n;
    rad->vtx[rad->n_vtx].material = material;
    rad->hash[k] = (uint32_t)(rad->n_vtx + 1);
    *out = (uint32_t)rad->n_vtx++;
    return UT_OK;
}

/* Newell normal (length = twice the area), area centroid of a convex polygon. */
static void polygon_shape(const ut_vec3d *q, int k, ut_vec3d *n2, ut_vec3d *c)
{
    ut_vec3d s = ut__v3(0, 0, 0), acc = ut__v3(0, 0, 0);
    double wsum = 0;
    int i;
    for (i = 0; i < k; i++) {
        ut_vec3d a = q[i], b = q[(i + 1) % k];
        s = ut__v3_add(s, ut__v3_cross(a, b));
    }
    for (i = 1; i + 1 < k; i++) {                /* fan triangles from q[0] */
        double w = sqrt(ut__v3_dot(ut__v3_cross(ut__v3_sub(q[i], q[0]), ut__v3_sub(q[i + 1], q[0])),
                                 ut__v3_cross(ut__v3_sub(q[i], q[0]), ut__v3_sub(q[i + 1], q[0]))));
        acc = ut__v3_add(acc, ut__v3_scale(ut__v3_add(ut__v3_add(q[0], q[i]), q[i + 1]), w / 3));
        wsum += w;
    }
    *n2 = s;
    if (wsum > 0) {
        *c = ut__v3_scale(acc, 1 / wsum);
    } else {
        for (i = 0, acc = ut__v3(0, 0, 0); i < k; i++)
            acc = ut__v3_add(acc, q[i]);
        *c = ut__v3_scale(acc, 1.0 / k);
    }
}

typedef struct surf {
    uint32_t patch, sp;
    int      material, level;
    ut_vec3d n;                       /* the patch's unit normal */
    double   rho[3], e[3];
} surf;

static ut_status element(ut_radiosity *rad, const surf *s, const ut_vec3d *q, int k)
{
    ut__rel *el;
    ut_vec3d n2, c;
    ut_status st;
    int i;
    if ((st = ut__grow(rad->ctx, (void **)&rad->el, &rad->cap_el, rad->n_el + 1,
                       sizeof *rad->el)) != UT_OK)
        return st;
    el = &rad->el[rad->n_el];
    memset(el, 0, sizeof *el);
    for (i = 0; i < k; i++)
        if ((st = vertex(rad, q[i], s->n, s->material, &el->v[i])) != UT_OK)
            return st;
    polygon_shape(q, k, &n2, &c);
    el->nv = k;
    el->patch = s->patch;
    el->sp = s->sp;
    el->level = s->level;
    el->area = 0.5 * sqrt(ut__v3_dot(n2, n2));
    el->n = s->n;                     /* the patch's: slivers keep a sound normal */
    el->c = c;
    for (i = 0; i < 3; i++) {
        el->rho[i] = s->rho[i];
        el->e[i] = s->e[i];
    }
    rad->n_el++;
    return UT_OK;
}

/* The point i/n of the way along edge a-b, from the endpoints in lexicographic order. */
static ut_vec3d edge_point(ut_vec3d a, ut_vec3d b, int i, int n)
{
    bool swap = a.x > b.x || (a.x == b.x && (a.y > b.y || (a.y == b.y && a.z > b.z)));
    double t = (double)(swap ? n - i : i) / n;
    ut_vec3d p = swap ? b : a, q = swap ? a : b;
    if (i == 0)
        return a;
    if (i == n)
        return b;
    return ut__v3(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.z + t * (q.z - p.z));
}

static int cuts(double len, double max_edge)
{
    double n = ceil(len / max_edge - 1e-9);
    return n < 1 ? 1 : n > 4096 ? 4096 : (int)n;
}

static ut_status tri_patch(ut_radiosity *rad, const surf *s, const ut_vec3d P[3], double L)
{
    double l0 = ut_v3d_length(ut__v3_sub(P[1], P[0])), l1 = ut_v3d_length(ut__v3_sub(P[2], P[1]));
    double l2 = ut_v3d_length(ut__v3_sub(P[0], P[2]));
    int n = cuts(fmax(l0, fmax(l1, l2)), L), i, j;
    ut_status st;
    for (j = 0; j < n; j++)
        for (i = 0; i + j < n; i++) {
            /* grid point (i, j) = P0 + i/n (P1 - P0) + j/n (P2 - P0) */
            ut_vec3d g[4];
            int ij[4][2] = { { i, j }, { i + 1, j }, { i, j + 1 }, { i + 1, j + 1 } }, k;
            for (k = 0; k < 4; k++) {
                int a = ij[k][0], b = ij[k][1];
                if (a + b > n)
                    continue;
                if (b == 0)
                    g[k] = edge_point(P[0], P[1], a, n);
                else if (a == 0)
                    g[k] = edge_point(P[0], P[2], b, n);
                else if (a + b == n)
                    g[k] = edge_point(P[1], P[2], b, n);
                else
                    g[k] = ut__v3_add(
                        P[0], ut__v3_add(ut__v3_scale(ut__v3_sub(P[1], P[0]), (double)a / n),
                                         ut__v3_scale(ut__v3_sub(P[2], P[0]), (double)b / n)));
            }
            {
                ut_vec3d up[3] = { g[0], g[1], g[2] };
                if ((st = element(rad, s, up, 3)) != UT_OK)
                    return st;
            }
            if (i + j + 2 <= n) {
                ut_vec3d dn[3] = { g[1], g[3], g[2] };
                if ((st = element(rad, s, dn, 3)) != UT_OK)
                    return st;
            }
        }
    return UT_OK;
}

/* The point t of the way along edge a-b (t in [0, 1]), from the endpoints in lexicographic
 * order, as edge_point. */
static ut_vec3d edge_at(ut_vec3d a, ut_vec3d b, double t)
{
    bool swap = a.x > b.x || (a.x == b.x && (a.y > b.y || (a.y == b.y && a.z > b.z)));
    ut_vec3d p = swap ? b : a, q = swap ? a : b;
    if (t == 0 || t == 1)
        return t == 0 ? a : b;
    t = swap ? 1 - t : t;
    return ut__v3(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.z + t * (q.z - p.z));
}

/* A quad's grid: nu x nv cells, uniform, or at the parameters us[0..nu], vs[0..nv]. */
typedef struct qgrid {
    int nu, nv;
    const double *us, *vs;
} qgrid;

static ut_vec3d grid_edge(ut_vec3d a, ut_vec3d b, const double *ts, int i, int n)
{
    return ts ? edge_at(a, b, ts[i]) : edge_point(a, b, i, n);
}

/* A bilinear grid point of the planar quad P (u along P0-P1, v along P0-P3). */
static ut_vec3d quad_point(const ut_vec3d P[4], const qgrid *g, int i, int j)
{
    double u = g->us ? g->us[i] : (double)i / g->nu, v = g->vs ? g->vs[j] : (double)j / g->nv;
    ut_vec3d a, b;
    if (j == 0)
        return grid_edge(P[0], P[1], g->us, i, g->nu);
    if (j == g->nv)
        return grid_edge(P[3], P[2], g->us, i, g->nu);
    if (i == 0)
        return grid_edge(P[0], P[3], g->vs, j, g->nv);
    if (i == g->nu)
        return grid_edge(P[1], P[2], g->vs, j, g->nv);
    a = ut__v3_add(P[0], ut__v3_scale(ut__v3_sub(P[1], P[0]), u));
    b = ut__v3_add(P[3], ut__v3_scale(ut__v3_sub(P[2], P[3]), u));
    return ut__v3_add(a, ut__v3_scale(ut__v3_sub(b, a), v));
}

static ut_status grid_elements(ut_radiosity *rad, const surf *s, const ut_vec3d P[4],
                               const qgrid *g)
{
    int i, j;
    ut_status st;
    for (j = 0; j < g->nv; j++)
        for (i = 0; i < g->nu; i++) {
            ut_vec3d q[4] = { quad_point(P, g, i, j), quad_point(P, g, i + 1, j),
                              quad_point(P, g, i + 1, j + 1), quad_point(P, g, i, j + 1) };
            if ((st = element(rad, s, q, 4)) != UT_OK)
                return st;
        }
    return UT_OK;
}

/* One world triangle of a mesh object, before pairing into quads. */
typedef struct wtri {
    ut_vec3d p[3];
    int      material;
    bool     has_front;
    ut_vec3f front;
} wtri;

/* ---- outlines: grid lines through the corners of a parallel polygon just in front ---- */

#define MAX_CUTS 32

typedef struct cutset {
    double u[MAX_CUTS], v[MAX_CUTS];
    int    nu, nv;
    bool   over;                     /* more than MAX_CUTS in a direction: the quad gets none */
} cutset;

static void add_cut(cutset *cs, double *c, int *n, double x)
{
    int i, k;
    for (i = 0; i < *n; i++)
        if (fabs(c[i] - x) < 1e-9)
            return;
    if (*n >= MAX_CUTS) {            /* which to keep would depend on the triangles' order */
        cs->over = true;
        return;
    }
    for (k = (*n)++; k > 0 && c[k - 1] > x; k--)       /* sorted */
        c[k] = c[k - 1];
    c[k] = x;
}

/* The parameters (u along P0-P1, v along P0-P3 of the parallelogram P) of the corners of
 * the scene's triangles parallel to P within 1e-3 scene diagonals of its plane, strictly
 * inside it: the outline of a light hung just under a ceiling. */
static void outline_cuts(const ut_radiosity *rad, const ut_vec3d P[4], ut_vec3d n,
                         const wtri *w, size_t nw, cutset *cs)
{
    ut_vec3d e1 = ut__v3_sub(P[1], P[0]), e2 = ut__v3_sub(P[3], P[0]);
    double g = ut__v3_dot(e1, e1), h = ut__v3_dot(e1, e2), k = ut__v3_dot(e2, e2);
    double det = g * k - h * h, tol = 1e-3 * rad->diag;
    size_t t;
    int c;
    cs->nu = cs->nv = 0;
    cs->over = false;
    for (t = 0; t < nw && det > 0; t++) {
        ut_vec3d n2, ct;
        double len;
        polygon_shape(w[t].p, 3, &n2, &ct);
        len = sqrt(ut__v3_dot(n2, n2));
        if (!(len > 0) || fabs(ut__v3_dot(n2, n)) < (1 - 1e-9) * len)
            continue;
        for (c = 0; c < 3; c++)
            if (!(fabs(ut__v3_dot(ut__v3_sub(w[t].p[c], P[0]), n)) <= tol))
                break;
        for (c = c < 3 ? 3 : 0; c < 3; c++) {
            ut_vec3d d = ut__v3_sub(w[t].p[c], P[0]);
            double a = ut__v3_dot(d, e1), b = ut__v3_dot(d, e2);
            double u = (a * k - b * h) / det, v = (b * g - a * h) / det;
            if (u > 1e-6 && u < 1 - 1e-6 && v > 1e-6 && v < 1 - 1e-6) {
                add_cut(cs, cs->u, &cs->nu, u);
                add_cut(cs, cs->v, &cs->nv, v);
            }
        }
    }
    if (cs->over)
        cs->nu = cs->nv = 0;
}

/* Grid parameters 0 = t[0] < ... < t[m] = 1 through the cuts c[0..nc), every interval cut
 * uniformly to pieces of at most L along an edge of length len; t NULL: the count m only. */
static int breaks(const double *c, int nc, double len, double L, double *t)
{
    double prev = 0;
    int m = 0, i, j;
    if (t)
        t[0] = 0;
    for (i = 0; i <= nc; i++) {
        double next = i < nc ? c[i] : 1;
        int k = cuts((next - prev) * len, L);
        for (j = 1; j <= k; j++, m++)
            if (t)
                t[m + 1] = j == k ? next : prev + (next - prev) * j / k;
        prev = next;
    }
    return m;
}

/* A quad patch on a uniform grid of edges <= L; with cuts (the outline of a parallel
 * polygon in front, see outline_cuts), the grid lines pass through them. */
static ut_status quad_patch(ut_radiosity *rad, const surf *s, const ut_vec3d P[4], double L,
                            const cutset *cs)
{
    double lu = fmax(ut_v3d_length(ut__v3_sub(P[1], P[0])), ut_v3d_length(ut__v3_sub(P[2], P[3])));
    double lv = fmax(ut_v3d_length(ut__v3_sub(P[3], P[0])), ut_v3d_length(ut__v3_sub(P[2], P[1])));
    qgrid g = { cuts(lu, L), cuts(lv, L), NULL, NULL };
    double *us, *vs;
    ut_status st;
    if (!cs || (!cs->nu && !cs->nv))
        return grid_elements(rad, s, P, &g);
    g.nu = breaks(cs->u, cs->nu, lu, L, NULL);
    g.nv = breaks(cs->v, cs->nv, lv, L, NULL);
    us = ut__alloc_array(rad->ctx, (size_t)g.nu + 1, sizeof *us);
    vs = ut__alloc_array(rad->ctx, (size_t)g.nv + 1, sizeof *vs);
    if (!us || !vs) {
        st = ut__nomem(rad->ctx, "the outline's grid");
    } else {
        breaks(cs->u, cs->nu, lu, L, us);
        breaks(cs->v, cs->nv, lv, L, vs);
        g.us = us;
        g.vs = vs;
        st = grid_elements(rad, s, P, &g);
    }
    ut__free(rad->ctx, us);
    ut__free(rad->ctx, vs);
    return st;
}
static bool same_point(ut_vec3d a, ut_vec3d b)
{
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

/* Whether triangles A and B (same plane) share an edge so that they form a convex quad;
 * Q gets its corners in A's winding. */
static bool make_quad(const ut_vec3d A[3], const ut_vec3d B[3], ut_vec3d n, ut_vec3d Q[4])
{
    int r, t, k;
    for (r = 0; r < 3; r++)
        for (t = 0; t < 3; t++) {
            /* A's edge A[r+2] -> A[r] is B's edge B[t] -> B[t+1] reversed: quad A[r] A[r+1]
             * A[r+2] B[t+2] */
            if (!same_point(A[r], B[t]) || !same_point(A[(r + 2) % 3], B[(t + 1) % 3]))
                continue;
            Q[0] = A[r], Q[1] = A[(r + 1) % 3], Q[2] = A[(r + 2) % 3], Q[3] = B[(t + 2) % 3];
            for (k = 0; k < 4; k++) {
                ut_vec3d e0 = ut__v3_sub(Q[(k + 1) % 4], Q[k]), e1 = ut__v3_sub(Q[(k + 2) % 4],
                                                                           Q[(k + 1) % 4]);
                ut_vec3d c = ut__v3_cross(e0, e1);
                if (ut__v3_dot(c, n) <= 0)
                    return false;
            }
            return true;
        }
    return false;
}

/* rho = kd * color and E of material m (-1: the default), checked. */
static ut_status material(ut_radiosity *rad, const ut_scene *sc, int m, const ut_vec3f *front,
                          surf *s)
{
    static const char *chan[3] = { "red", "green", "blue" };
    ut_material mat = m >= 0 && (size_t)m < sc->n_materials ? sc->materials[m]
                                                             : ut_material_default();
    ut_vec3f col = front ? *front : mat.color;
    double c[3] = { col.x, col.y, col.z }, e[3] = { mat.emit.x, mat.emit.y, mat.emit.z };
    int k;
    for (k = 0; k < 3; k++) {
        s->rho[k] = (double)mat.kd * c[k];
        s->e[k] = e[k];
        if (!(s->rho[k] < 1) || !(e[k] >= 0) || !isfinite(e[k])) {
            const char *name = m >= 0 && sc->material_names && sc->material_names[m]
                                   ? sc->material_names[m] : "default";
            if (!(e[k] >= 0) || !isfinite(e[k]))
                return ut__fail(rad->ctx, UT_ERR_RANGE, "radiosity: material '%s': expected "
                                "emit >= 0, found %g (%s)", name, e[k], chan[k]);
            return ut__fail(rad->ctx, UT_ERR_RANGE, "radiosity: material '%s': expected the "
                            "reflectance kd * color < 1, found %g in the %s channel (the "
                            "solution would not be bounded)", name, s->rho[k], chan[k]);
        }
        if (s->rho[k] < 0)
            s->rho[k] = 0;
    }
    s->material = m;
    return UT_OK;
}

static ut_vec3d world(const ut__object *o, const ut_mesh *me, uint32_t i)
{
    ut_vec3f p = me->positions[i];
    ut_vec3d q = ut__v3(me->origin.x + p.x, me->origin.y + p.y, me->origin.z + p.z);
    return ut_m4d_apply_point(&o->xf, q);
}


static ut_status collect(ut_radiosity *rad, const ut_scene *sc, wtri **out, size_t *n_out)
{
    size_t i, t, n = 0, k;
    wtri *w;
    for (i = 0; i < sc->n_objects; i++)
        if (sc->objects[i].kind == UT__OBJ_MESH && sc->objects[i].mesh)
            n += sc->objects[i].mesh->n_tris;
    *out = NULL;
    *n_out = 0;
    if (!(w = ut__alloc_array(rad->ctx, n ? n : 1, sizeof *w)))
        return ut__nomem(rad->ctx, "the radiosity patches");
    for (i = 0, k = 0; i < sc->n_objects; i++) {
        const ut__object *o = &sc->objects[i];
        const ut_mesh *me = o->mesh;
        if (o->kind != UT__OBJ_MESH || !me) {
            rad->skipped_objects += o->kind != UT__OBJ_CURVE;
            continue;
        }
        for (t = 0; t < me->n_tris; t++, k++) {
            int c;
            for (c = 0; c < 3; c++)
                w[k].p[c] = world(o, me, me->pos_idx[3 * t + c]);
            w[k].material = o->material;
            w[k].has_front = me->front != NULL;
            if (me->front)
                w[k].front = me->front[t];
        }
    }
    *out = w;
    *n_out = n;
    return UT_OK;
}

static bool same_surface(const wtri *a, const wtri *b)
{
    return a->material == b->material && a->has_front == b->has_front &&
           (!a->has_front || !memcmp(&a->front, &b->front, sizeof a->front));
}

static ut_status patches(ut_radiosity *rad, const ut_scene *sc, const wtri *w, size_t n,
                         double L)
{
    size_t t;
    ut_status st;
    for (t = 0; t < n; t++) {
        ut_vec3d Q[4], n2, m2, c;
        surf s;
        double len;
        polygon_shape(w[t].p, 3, &n2, &c);
        len = sqrt(ut__v3_dot(n2, n2));
        if (!(len > 1e-14 * rad->diag * rad->diag))
            continue;                            /* zero area: nothing to light or see */
        memset(&s, 0, sizeof s);
        s.n = ut__v3_scale(n2, 1 / len);
        if ((st = material(rad, sc, w[t].material, w[t].has_front ? &w[t].front : NULL, &s)))
            return st;
        s.patch = (uint32_t)rad->n_patches++;
        if (t + 1 < n && same_surface(&w[t], &w[t + 1])) {
            polygon_shape(w[t + 1].p, 3, &m2, &c);
            if (ut__v3_dot(m2, m2) > 0 &&
                ut__v3_dot(m2, s.n) > (1 - 1e-9) * sqrt(ut__v3_dot(m2, m2)) &&
                make_quad(w[t].p, w[t + 1].p, s.n, Q)) {
                cutset cs;
                if (rad->cut_outlines)
                    outline_cuts(rad, Q, s.n, w, n, &cs);
                if ((st = quad_patch(rad, &s, Q, L, rad->cut_outlines ? &cs : NULL)) != UT_OK)
                    return st;
                t++;
                continue;
            }
        }
        if ((st = tri_patch(rad, &s, w[t].p, L)) != UT_OK)
            return st;
    }
    return UT_OK;
}

ut_status ut__rad_mesh(ut_radiosity *rad, const ut_scene *sc, double max_edge)
{
    wtri *w = NULL;
    size_t n = 0;
    ut_status st = collect(rad, sc, &w, &n);
    if (st == UT_OK)
        st = patches(rad, sc, w, n, max_edge);
    ut__free(rad->ctx, w);
    if (st == UT_OK && !rad->n_el)
        return ut__fail(rad->ctx, UT_ERR_RANGE, "radiosity: the scene has no mesh triangles of "
                        "nonzero area to solve");
    return st;
}

/* ---- adaptive subdivision ---- */

static ut_vec3d mid(ut_vec3d a, ut_vec3d b)
{
    return edge_point(a, b, 1, 2);
}

ut_status ut__rad_split(ut_radiosity *rad, const bool *split)
{
    size_t n = rad->n_el, i;
    ut_status st;
    for (i = 0; i < n; i++) {
        ut__rel p = rad->el[i];
        ut_vec3d q[4], m[4], ch[4][4];
        surf s;
        int k, nch;
        size_t first = rad->n_el;
        if (!split[i])
            continue;
        for (k = 0; k < p.nv; k++)
            q[k] = rad->vtx[p.v[k]].p;
        for (k = 0; k < p.nv; k++)
            m[k] = mid(q[k], q[(k + 1) % p.nv]);
        memset(&s, 0, sizeof s);
        s.patch = p.patch;
        s.material = rad->vtx[p.v[0]].material;
        s.sp = p.sp;
        s.level = p.level + 1;
        s.n = p.n;
        memcpy(s.rho, p.rho, sizeof s.rho);
        memcpy(s.e, p.e, sizeof s.e);
        if (p.nv == 3) {
            ut_vec3d t[4][3] = { { q[0], m[0], m[2] }, { m[0], q[1], m[1] },
                                 { m[2], m[1], q[2] }, { m[0], m[1], m[2] } };
            for (nch = 0; nch < 4; nch++)
                for (k = 0; k < 3; k++)
                    ch[nch][k] = t[nch][k];
        } else {
            ut_vec3d c = ut__v3_scale(ut__v3_add(ut__v3_add(q[0], q[1]), ut__v3_add(q[2], q[3])),
                                      0.25);
            for (nch = 0; nch < 4; nch++) {
                ch[nch][0] = q[nch];
                ch[nch][1] = m[nch];
                ch[nch][2] = c;
                ch[nch][3] = m[(nch + 3) % 4];
            }
        }
        for (nch = 0; nch < 4; nch++)
            if ((st = element(rad, &s, ch[nch], p.nv)) != UT_OK)
                return st;
        for (k = 0; k < 4; k++)
            memcpy(rad->el[first + k].b, p.b, sizeof p.b);
        /* the first child takes the parent's slot, so indices of others stay valid */
        rad->el[i] = rad->el[first];
        rad->el[first] = rad->el[rad->n_el - 1];
        rad->n_el--;
    }
    return UT_OK;
}

/* ---- vertex radiosities ---- */

typedef struct cellv { uint64_t key; uint32_t v; } cellv;
typedef struct redge { double len; uint32_t a, b; } redge;

static int cmp_cell(const void *x, const void *y)
{
    const cellv *a = x, *b = y;
    return a->key < b->key ? -1 : a->key > b->key ? 1 : (a->v > b->v) - (a->v < b->v);
}

static int cmp_edge(const void *x, const void *y)
{
    const redge *a = x, *b = y;
    if (a->len != b->len)
        return a->len > b->len ? -1 : 1;
    return a->a != b->a ? (a->a > b->a) - (a->a < b->a) : (a->b > b->b) - (a->b < b->b);
}

static uint64_t cell_key(long x, long y, long z)
{
    return ((uint64_t)(x & 0x1fffff) << 42) | ((uint64_t)(y & 0x1fffff) << 21) |
           (uint64_t)(z & 0x1fffff);
}

/* Vertices lying inside an element edge a-b of their own surface (a T-junction) take the
 * colour interpolated along that edge, longest edges first, so Gouraud shading is
 * continuous across it. */
static void t_vertex_edge(ut_radiosity *rad, const cellv *cv, size_t n_cv, double h,
                          const redge *e, double (*acc)[3])
{
    ut_vec3d a = rad->vtx[e->a].p, b = rad->vtx[e->b].p, d = ut__v3_sub(b, a);
    double lo[3] = { fmin(a.x, b.x), fmin(a.y, b.y), fmin(a.z, b.z) };
    double hi[3] = { fmax(a.x, b.x), fmax(a.y, b.y), fmax(a.z, b.z) };
    double dd = ut__v3_dot(d, d), eps = 1e-9 * rad->diag;
    long c0[3], c1[3], x, y, z;
    int k;
    for (k = 0; k < 3; k++) {
        c0[k] = (long)floor((lo[k] - eps) / h);
        c1[k] = (long)floor((hi[k] + eps) / h);
    }
    if ((c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1) > 65536)
        return;
    for (x = c0[0]; x <= c1[0]; x++)
        for (y = c0[1]; y <= c1[1]; y++)
            for (z = c0[2]; z <= c1[2]; z++) {
                cellv want = { cell_key(x, y, z), 0 };
                size_t l = 0, r = n_cv;
                while (l < r) {                          /* first entry >= want */
                    size_t m = l + (r - l) / 2;
                    if (cmp_cell(&cv[m], &want) < 0) l = m + 1; else r = m;
                }
                for (; l < n_cv && cv[l].key == want.key; l++) {
                    uint32_t v = cv[l].v;
                    const ut__rvtx *p = &rad->vtx[v];
                    ut_vec3d w = ut__v3_sub(p->p, a), off;
                    double t;
                    if (v == e->a || v == e->b || p->material != rad->vtx[e->a].material ||
                        ut__v3_dot(p->n, rad->vtx[e->a].n) < 1 - 1e-6)
                        continue;
                    t = ut__v3_dot(w, d) / dd;
                    off = ut__v3_sub(w, ut__v3_scale(d, t));
                    if (t <= 1e-9 || t >= 1 - 1e-9 || ut__v3_dot(off, off) > eps * eps)
                        continue;
                    for (k = 0; k < 3; k++)
                        acc[v][k] = (1 - t) * acc[e->a][k] + t * acc[e->b][k];
                    rad->t_vertices++;
                }
            }
}

static ut_status t_vertices(ut_radiosity *rad, double (*acc)[3])
{
    ut_context *ctx = rad->ctx;
    size_t ne = 0, i, cap = 0;
    redge *e = NULL;
    cellv *cv = ut__alloc_array(ctx, rad->n_vtx ? rad->n_vtx : 1, sizeof *cv);
    double h, sum = 0;
    int k;
    for (i = 0; i < rad->n_el; i++)
        cap += (size_t)rad->el[i].nv;
    e = ut__alloc_array(ctx, cap ? cap : 1, sizeof *e);
    if (!cv || !e) {
        ut__free(ctx, cv);
        ut__free(ctx, e);
        return ut__nomem(ctx, "the T-vertex search");
    }
    for (i = 0; i < rad->n_el; i++)
        for (k = 0; k < rad->el[i].nv; k++) {
            uint32_t a = rad->el[i].v[k], b = rad->el[i].v[(k + 1) % rad->el[i].nv];
            e[ne].a = a < b ? a : b;
            e[ne].b = a < b ? b : a;
            e[ne].len = ut_v3d_length(ut__v3_sub(rad->vtx[b].p, rad->vtx[a].p));
            sum += e[ne++].len;
        }
    h = 2 * sum / (double)(ne ? ne : 1);
    if (!(h > 0))
        h = 1;
    for (i = 0; i < rad->n_vtx; i++) {
        ut_vec3d p = rad->vtx[i].p;
        cv[i].key = cell_key((long)floor(p.x / h), (long)floor(p.y / h), (long)floor(p.z / h));
        cv[i].v = (uint32_t)i;
    }
    qsort(cv, rad->n_vtx, sizeof *cv, cmp_cell);
    qsort(e, ne, sizeof *e, cmp_edge);
    rad->t_vertices = 0;
    for (i = 0; i < ne; i++)
        if (!i || e[i].a != e[i - 1].a || e[i].b != e[i - 1].b)
            t_vertex_edge(rad, cv, rad->n_vtx, h, &e[i], acc);
    ut__free(ctx, cv);
    ut__free(ctx, e);
    return UT_OK;
}

ut_status ut__rad_vertices(ut_radiosity *rad)
{
    ut_context *ctx = rad->ctx;
    double (*acc)[3] = ut__calloc(ctx, rad->n_vtx, sizeof *acc);
    double *wsum = ut__calloc(ctx, rad->n_vtx, sizeof *wsum);
    ut_vec3f *rgb = ut__alloc_array(ctx, rad->n_vtx, sizeof *rgb);
    size_t i;
    ut_status st = UT_OK;
    int k, c;
    if (!acc || !wsum || !rgb) {
        st = ut__nomem(ctx, "the vertex radiosities");
        goto done;
    }
    /* Buried elements (under another object, seeing almost nothing) count only at vertices
     * no other element touches; their weights go in negative so the two passes stay apart. */
    for (i = 0; i < 2 * rad->n_el; i++) {
        const ut__rel *el = &rad->el[i % rad->n_el];
        double w = i < rad->n_el ? el->area : -el->area;
        for (k = 0; k < el->nv; k++) {
            if (el->buried != (i >= rad->n_el) || (el->buried && wsum[el->v[k]] > 0))
                continue;
            for (c = 0; c < 3; c++)
                acc[el->v[k]][c] += w * el->b[c];
            wsum[el->v[k]] += w;
        }
    }
    for (i = 0; i < rad->n_vtx; i++)
        for (c = 0; c < 3; c++)
            acc[i][c] = wsum[i] != 0 ? acc[i][c] / wsum[i] : 0;
    if ((st = t_vertices(rad, acc)) != UT_OK)
        goto done;
    for (i = 0; i < rad->n_vtx; i++) {
        rgb[i].x = (float)acc[i][0];
        rgb[i].y = (float)acc[i][1];
        rgb[i].z = (float)acc[i][2];
    }
    ut__free(ctx, rad->vrgb);
    rad->vrgb = rgb;
    rgb = NULL;
done:
    ut__free(ctx, acc);
    ut__free(ctx, wsum);
    ut__free(ctx, rgb);
    return st;
}
