/* src/scene/mesh_builder.c: the growable mesh every reader fills (ut__mb_*), and polygon
 * triangulation by ear clipping in the polygon's Newell plane.  A k-gon always becomes k-2
 * triangles with the polygon's own winding; concave simple polygons are exact (the triangles
 * tile the polygon), degenerate or self-intersecting ones fall back to a fan or to clipping the
 * most convex corner, so every input gives some triangulation and none is rejected. */
#include "scene_impl.h"
#include <math.h>
#include <string.h>

/* Work bound for one polygon's ear search: ear tests, grid cells visited and reflex corners
 * tested.  With the reflex grid a simple polygon needs a few per corner; the cap (2^26, well
 * under a second) only trips on adversarial input (long self-intersecting polygons, or tens of
 * thousands of corners whose ears are long thin triangles), whose remainder is then finished
 * as a fan from where clipping stopped.  Known limit: such a remainder may overlap. */
#define EAR_WORK_LIMIT ((size_t)1 << 26)
/* Polygons up to this many corners triangulate without a heap allocation. */
#define SMALL_POLY 64

void ut__mb_init(ut__mesh_builder *mb, ut_context *ctx)
{
    memset(mb, 0, sizeof *mb);
    mb->ctx = ctx;
}

void ut__mb_free(ut__mesh_builder *mb)
{
    ut_context *ctx = mb->ctx;
    ut__free(ctx, mb->positions);
    ut__free(ctx, mb->normals);
    ut__free(ctx, mb->uvs);
    ut__free(ctx, mb->pos_idx);
    ut__free(ctx, mb->nrm_idx);
    ut__free(ctx, mb->uv_idx);
    ut__free(ctx, mb->front);
    ut__free(ctx, mb->back);
    ut__free(ctx, mb->colors);
    ut__mb_init(mb, ctx);
}

/* Indices are uint32 with UT_NO_INDEX reserved: at most 2^32 - 1 elements of each kind. */
static ut_status too_many(ut__mesh_builder *mb, const char *what)
{
    return ut__fail(mb->ctx, UT_ERR_RANGE, "mesh: more than %lu %s", (unsigned long)UT_NO_INDEX - 1,
                    what);
}

ut_status ut__mb_position(ut__mesh_builder *mb, ut_vec3f p)
{
    return ut__mb_position_d(mb, ut_v3d_from_f(p));
}

ut_status ut__mb_position_d(ut__mesh_builder *mb, ut_vec3d p)
{
    ut_status st;
    if (mb->n_positions >= (size_t)UT_NO_INDEX - 1)
        return too_many(mb, "positions");
    st = ut__grow(mb->ctx, (void **)&mb->positions, &mb->cap_p, mb->n_positions + 1,
                  sizeof *mb->positions);
    if (st != UT_OK)
        return st;
    mb->positions[mb->n_positions++] = p;
    return UT_OK;
}

ut_status ut__mb_normal(ut__mesh_builder *mb, ut_vec3f n)
{
    ut_status st;
    if (mb->n_normals >= (size_t)UT_NO_INDEX - 1)
        return too_many(mb, "normals");
    st = ut__grow(mb->ctx, (void **)&mb->normals, &mb->cap_n, mb->n_normals + 1,
                  sizeof *mb->normals);
    if (st != UT_OK)
        return st;
    mb->normals[mb->n_normals++] = n;
    return UT_OK;
}

ut_status ut__mb_uv(ut__mesh_builder *mb, ut_vec2f t)
{
    ut_status st;
    if (mb->n_uvs >= (size_t)UT_NO_INDEX - 1)
        return too_many(mb, "uvs");
    st = ut__grow(mb->ctx, (void **)&mb->uvs, &mb->cap_t, mb->n_uvs + 1, sizeof *mb->uvs);
    if (st != UT_OK)
        return st;
    mb->uvs[mb->n_uvs++] = t;
    return UT_OK;
}

/* One array's room for need elements, only where the room is short. */
static ut_status reserve_one(ut_context *ctx, void **p, size_t *cap, size_t need, size_t elem)
{
    return need <= *cap ? UT_OK : ut__grow_to(ctx, p, cap, need, elem);
}

ut_status ut__mb_reserve(ut__mesh_builder *mb, size_t positions, size_t normals, size_t tris,
                         bool colours)
{
    ut_context *ctx = mb->ctx;
    size_t room = ctx->mem_live < ctx->mem_budget ? ctx->mem_budget - ctx->mem_live : 0;
    size_t np = mb->n_positions + positions, nn = mb->n_normals + normals;
    size_t nt = mb->n_tris + tris;
    double bytes = (double)np * sizeof(ut_vec3d) + (double)nn * sizeof(ut_vec3f) +
                   (double)nt * 3 * sizeof(uint32_t) * (1 + (normals > 0)) +
                   (colours ? (double)nt * 2 * sizeof(ut_vec3f) : 0);
    ut_status st;
    if (bytes > 0.5 * (double)room || np >= (size_t)UT_NO_INDEX || nn >= (size_t)UT_NO_INDEX ||
        nt >= (size_t)UT_NO_INDEX)
        return UT_OK;                    /* a hint only: the arrays grow as they fill */
    if ((st = reserve_one(ctx, (void **)&mb->positions, &mb->cap_p, np,
                          sizeof *mb->positions)) != UT_OK ||
        (normals && (st = reserve_one(ctx, (void **)&mb->normals, &mb->cap_n, nn,
                                      sizeof *mb->normals)) != UT_OK) ||
        (st = reserve_one(ctx, (void **)&mb->pos_idx, &mb->cap_i, 3 * nt,
                          sizeof(uint32_t))) != UT_OK ||
        (normals && (st = reserve_one(ctx, (void **)&mb->nrm_idx, &mb->cap_ni, 3 * nt,
                                      sizeof(uint32_t))) != UT_OK))
        return st;
    if (colours &&
        ((st = reserve_one(ctx, (void **)&mb->front, &mb->cap_f, nt, sizeof(ut_vec3f))) ||
         (st = reserve_one(ctx, (void **)&mb->back, &mb->cap_b, nt, sizeof(ut_vec3f)))))
        return st;
    return UT_OK;
}

/* Readers check indices against the file and report FILE:LINE; these checks guard the
 * builder's own invariant (every stored index is in range) against a reader's mistake. */
static ut_status check_corner(ut__mesh_builder *mb, const uint32_t v[3], const uint32_t *n,
                              const uint32_t *t)
{
    int i;
    for (i = 0; i < 3; i++) {
        if (v[i] >= mb->n_positions)
            return ut__fail(mb->ctx, UT_ERR_ARG, "mesh builder: position index %lu out of range "
                            "(%lu positions)", (unsigned long)v[i],
                            (unsigned long)mb->n_positions);
        if (n && n[i] != UT_NO_INDEX && n[i] >= mb->n_normals)
            return ut__fail(mb->ctx, UT_ERR_ARG, "mesh builder: normal index %lu out of range "
                            "(%lu normals)", (unsigned long)n[i], (unsigned long)mb->n_normals);
        if (t && t[i] != UT_NO_INDEX && t[i] >= mb->n_uvs)
            return ut__fail(mb->ctx, UT_ERR_ARG, "mesh builder: uv index %lu out of range "
                            "(%lu uvs)", (unsigned long)t[i], (unsigned long)mb->n_uvs);
    }
    return UT_OK;
}

/* Start an optional per-corner index array at the first triangle that has one: the
 * triangles before it get UT_NO_INDEX. */
static ut_status start_index(ut__mesh_builder *mb, uint32_t **arr, size_t *cap, bool *has)
{
    size_t i;
    ut_status st;
    if (*has)
        return UT_OK;
    st = ut__grow(mb->ctx, (void **)arr, cap, 3 * (mb->n_tris + 1), sizeof **arr);
    if (st != UT_OK)
        return st;
    for (i = 0; i < 3 * mb->n_tris; i++)
        (*arr)[i] = UT_NO_INDEX;
    *has = true;
    return UT_OK;
}

ut_status ut__mb_tri(ut__mesh_builder *mb, const uint32_t v[3], const uint32_t *n,
                     const uint32_t *t, const ut_vec3f *front, const ut_vec3f *back)
{
    static const ut_vec3f grey = { 0.8f, 0.8f, 0.8f };   /* ut_material_default's colour */
    ut_context *ctx = mb->ctx;
    size_t k = mb->n_tris, i;
    ut_status st;
    if ((st = check_corner(mb, v, n, t)) != UT_OK)
        return st;
    if (k >= ((size_t)-1) / 4 || k >= (size_t)UT_NO_INDEX)
        return too_many(mb, "triangles");
    /* The common triangle: room in every array it writes, its index arrays already started
     * where it has them, no colours. */
    if (!front && !back && !mb->has_colors && 3 * (k + 1) <= mb->cap_i &&
        (n ? mb->has_nrm_idx : !mb->has_nrm_idx) && (t ? mb->has_uv_idx : !mb->has_uv_idx) &&
        (!n || 3 * (k + 1) <= mb->cap_ni) && (!t || 3 * (k + 1) <= mb->cap_ti)) {
        uint32_t *pi = mb->pos_idx + 3 * k;
        pi[0] = v[0];
        pi[1] = v[1];
        pi[2] = v[2];
        if (n) {
            uint32_t *ni = mb->nrm_idx + 3 * k;
            ni[0] = n[0];
            ni[1] = n[1];
            ni[2] = n[2];
        }
        if (t) {
            uint32_t *ti = mb->uv_idx + 3 * k;
            ti[0] = t[0];
            ti[1] = t[1];
            ti[2] = t[2];
        }
        mb->n_tris = k + 1;
        return UT_OK;
    }
    /* Make every array large enough before writing anything, so a failure leaves the builder
     * exactly as it was. */
    if ((st = ut__grow(ctx, (void **)&mb->pos_idx, &mb->cap_i, 3 * (k + 1), sizeof(uint32_t))))
        return st;
    if (n && (st = start_index(mb, &mb->nrm_idx, &mb->cap_ni, &mb->has_nrm_idx)))
        return st;
    if (mb->has_nrm_idx &&
        (st = ut__grow(ctx, (void **)&mb->nrm_idx, &mb->cap_ni, 3 * (k + 1), sizeof(uint32_t))))
        return st;
    if (t && (st = start_index(mb, &mb->uv_idx, &mb->cap_ti, &mb->has_uv_idx)))
        return st;
    if (mb->has_uv_idx &&
        (st = ut__grow(ctx, (void **)&mb->uv_idx, &mb->cap_ti, 3 * (k + 1), sizeof(uint32_t))))
        return st;
    if (front || back || mb->has_colors) {
        if ((st = ut__grow(ctx, (void **)&mb->front, &mb->cap_f, k + 1, sizeof(ut_vec3f))) ||
            (st = ut__grow(ctx, (void **)&mb->back, &mb->cap_b, k + 1, sizeof(ut_vec3f))))
            return st;
        if (!mb->has_colors) {
            for (i = 0; i < k; i++)
                mb->front[i] = mb->back[i] = grey;
            mb->has_colors = true;
        }
    }
    for (i = 0; i < 3; i++) {
        mb->pos_idx[3 * k + i] = v[i];
        if (mb->has_nrm_idx)
            mb->nrm_idx[3 * k + i] = n ? n[i] : UT_NO_INDEX;
        if (mb->has_uv_idx)
            mb->uv_idx[3 * k + i] = t ? t[i] : UT_NO_INDEX;
    }
    if (mb->has_colors) {
        /* One colour given: both faces use it; none: the default grey. */
        mb->front[k] = front ? *front : back ? *back : grey;
        mb->back[k] = back ? *back : front ? *front : grey;
    }
    mb->n_tris = k + 1;
    return UT_OK;
}

ut_vec3f ut__mean_colour(const ut_vec3f *vcol, const uint32_t *idx, size_t k)
{
    ut_vec3f c = { 0, 0, 0 };
    size_t i;
    for (i = 0; i < k; i++) {
        c.x += vcol[idx[i]].x / (float)k;
        c.y += vcol[idx[i]].y / (float)k;
        c.z += vcol[idx[i]].z / (float)k;
    }
    return c;
}

/* ---- polygons ---- */

typedef struct pt2 { double x, y; } pt2;

/* Twice the signed area of (a, b, c): > 0 when counter-clockwise. */
static double orient(pt2 a, pt2 b, pt2 c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

static bool same_pt(pt2 a, pt2 b) { return a.x == b.x && a.y == b.y; }

/* The scratch state of one ear-clipping run over the k corners 0..k-1.  Reflex corners
 * are kept in a uniform g x g grid over the polygon's box, so an ear test looks only at the
 * reflex corners near its triangle: expected O(1) per test, O(k) per polygon for polygons
 * whose ears are small (the usual case; a gear face or a 30000-tooth comb alike).  Grid
 * entries are never removed: a clipped or no-longer-reflex corner is skipped by its flags.
 * A corner is entered when it first becomes reflex: k at the start, at most 2 per clip after,
 * so 3k entries always suffice. */
typedef struct ear_state {
    size_t  k;
    pt2    *p;                 /* corners projected to the plane, counter-clockwise overall */
    size_t *next, *prev;       /* the remaining polygon as a circular list */
    size_t *cell_head;         /* g*g lists of grid entries; (size_t)-1 ends a list */
    size_t *ent_corner, *ent_next, n_ent;
    bool   *reflex, *gone;
    size_t  g;
    double  x0, y0, sx, sy;    /* cell of (x, y): (x - x0) * sx, (y - y0) * sy, clamped */
    size_t  work;              /* point-in-triangle tests so far */
} ear_state;

#define NO_ENTRY ((size_t)-1)

static size_t cell_of(double v, double v0, double s, size_t g)
{
    double c = (v - v0) * s;
    if (!(c > 0))
        return 0;
    return c >= (double)(g - 1) ? g - 1 : (size_t)c;
}

static double corner(const ear_state *es, size_t i)
{
    return orient(es->p[es->prev[i]], es->p[i], es->p[es->next[i]]);
}

/* Reflex here means "not strictly convex": collinear corners count, so they block ears
 * through them (the conservative choice). */
static void update_reflex(ear_state *es, size_t i)
{
    bool r = !(corner(es, i) > 0);
    if (r && !es->reflex[i]) {
        size_t c = cell_of(es->p[i].y, es->y0, es->sy, es->g) * es->g +
                   cell_of(es->p[i].x, es->x0, es->sx, es->g);
        es->ent_corner[es->n_ent] = i;
        es->ent_next[es->n_ent] = es->cell_head[c];
        es->cell_head[c] = es->n_ent++;
    }
    es->reflex[i] = r;
}

/* Corner i is an ear when it is strictly convex and no reflex corner lies in the closed
 * triangle (prev, i, next).  Only reflex corners can lie inside an ear of a simple polygon
 * (Eberly, "Triangulation by Ear Clipping", 2002); corners coinciding with the triangle's own
 * corners are skipped so that polygons with duplicated (bridge) vertices still clip. */
static bool is_ear(ear_state *es, size_t i)
{
    size_t a = es->prev[i], c = es->next[i], cx0, cx1, cy0, cy1, cx, cy;
    pt2 A = es->p[a], B = es->p[i], C = es->p[c];
    es->work++;
    if (!(orient(A, B, C) > 0))
        return false;
    cx0 = cell_of(fmin(A.x, fmin(B.x, C.x)), es->x0, es->sx, es->g);
    cx1 = cell_of(fmax(A.x, fmax(B.x, C.x)), es->x0, es->sx, es->g);
    cy0 = cell_of(fmin(A.y, fmin(B.y, C.y)), es->y0, es->sy, es->g);
    cy1 = cell_of(fmax(A.y, fmax(B.y, C.y)), es->y0, es->sy, es->g);
    es->work += (cx1 - cx0 + 1) * (cy1 - cy0 + 1);        /* cells visited count as work */
    for (cy = cy0; cy <= cy1; cy++)
        for (cx = cx0; cx <= cx1; cx++) {
            size_t e;
            for (e = es->cell_head[cy * es->g + cx]; e != NO_ENTRY; e = es->ent_next[e]) {
                size_t r = es->ent_corner[e];
                pt2 R;
                if (es->gone[r] || !es->reflex[r] || r == a || r == i || r == c)
                    continue;
                es->work++;
                R = es->p[r];
                if (same_pt(R, A) || same_pt(R, B) || same_pt(R, C))
                    continue;
                if (orient(A, B, R) >= 0 && orient(B, C, R) >= 0 && orient(C, A, R) >= 0)
                    return false;
            }
        }
    return true;
}

static ut_status emit(ut__mesh_builder *mb, size_t a, size_t b, size_t c, const uint32_t *v,
                      const uint32_t *n, const uint32_t *t, const ut_vec3f *front,
                      const ut_vec3f *back)
{
    uint32_t vv[3], nn[3], tt[3];
    vv[0] = v[a]; vv[1] = v[b]; vv[2] = v[c];
    if (n) { nn[0] = n[a]; nn[1] = n[b]; nn[2] = n[c]; }
    if (t) { tt[0] = t[a]; tt[1] = t[b]; tt[2] = t[c]; }
    return ut__mb_tri(mb, vv, n ? nn : NULL, t ? tt : NULL, front, back);
}

/* Unlink corner i after emitting its triangle, and refresh its neighbours. */
static void clip(ear_state *es, size_t i)
{
    size_t a = es->prev[i], c = es->next[i];
    es->next[a] = c;
    es->prev[c] = a;
    es->gone[i] = true;
    update_reflex(es, a);
    update_reflex(es, c);
}

static ut_status ear_clip(ut__mesh_builder *mb, ear_state *es, const uint32_t *v,
                          const uint32_t *n, const uint32_t *t, const ut_vec3f *front,
                          const ut_vec3f *back)
{
    size_t left = es->k, cur = 0, fails = 0, i;
    ut_status st;
    for (i = 0; i < es->k; i++) {
        es->next[i] = i + 1 < es->k ? i + 1 : 0;
        es->prev[i] = i ? i - 1 : es->k - 1;
        es->gone[i] = false;
        es->reflex[i] = false;
    }
    for (i = 0; i < es->g * es->g; i++)
        es->cell_head[i] = NO_ENTRY;
    es->n_ent = 0;
    for (i = 0; i < es->k; i++)
        update_reflex(es, i);
    while (left > 3) {
        if (es->work > EAR_WORK_LIMIT) {
            /* Adversarial input: finish the remaining polygon as a fan from cur. */
            size_t a = es->next[cur], b = es->next[a];
            while (b != cur) {
                if ((st = emit(mb, cur, a, b, v, n, t, front, back)) != UT_OK)
                    return st;
                a = b;
                b = es->next[b];
            }
            return UT_OK;
        }
        if (is_ear(es, cur)) {
            size_t nx = es->next[cur];
            if ((st = emit(mb, es->prev[cur], cur, nx, v, n, t, front, back)) != UT_OK)
                return st;
            clip(es, cur);
            left--;
            fails = 0;
            /* Clipping can only create ears at the two neighbours; going on forward (as
             * mapbox/earcut does) rather than back keeps a corner whose triangle is large and
             * blocked from being retested after every clip (O(k^2) on long flat runs). */
            cur = nx;
            continue;
        }
        cur = es->next[cur];
        if (++fails < left)
            continue;
        /* A full turn with no ear: the polygon is not simple (or is degenerate to rounding).
         * Clip the most convex corner, or any corner when all are flat or reflex; this still
         * gives k-2 triangles and keeps the area where the polygon is sane. */
        {
            size_t best = cur, j = cur;
            double best_c = -HUGE_VAL;
            do {
                double cj = corner(es, j);
                if (cj > best_c) {
                    best_c = cj;
                    best = j;
                }
                j = es->next[j];
            } while (j != cur);
            es->work += left;
            cur = es->next[best];
            if ((st = emit(mb, es->prev[best], best, cur, v, n, t, front, back)) != UT_OK)
                return st;
            clip(es, best);
            left--;
            fails = 0;
        }
    }
    return emit(mb, es->prev[cur], cur, es->next[cur], v, n, t, front, back);
}

static ut_status fan(ut__mesh_builder *mb, size_t k, const uint32_t *v, const uint32_t *n,
                     const uint32_t *t, const ut_vec3f *front, const ut_vec3f *back)
{
    size_t i;
    ut_status st;
    for (i = 1; i + 1 < k; i++)
        if ((st = emit(mb, 0, i, i + 1, v, n, t, front, back)) != UT_OK)
            return st;
    return UT_OK;
}

ut_status ut__mb_polygon(ut__mesh_builder *mb, size_t k, const uint32_t *v, const uint32_t *n,
                         const uint32_t *t, const ut_vec3f *front, const ut_vec3f *back)
{
    double nx = 0, ny = 0, nz = 0, ext, len, lo_u, hi_u, lo_v, hi_v;
    ut_vec3d lo, hi;
    size_t i, g;
    int axis, u_ax, v_ax;
    ut_status st;
    ear_state es;
    pt2 small_p[SMALL_POLY];
    size_t small_i[8 * SMALL_POLY + 1];
    bool small_b[2 * SMALL_POLY];
    void *heap = NULL;
    if (k < 3)
        return ut__fail(mb->ctx, UT_ERR_ARG, "mesh builder: a polygon needs 3 corners, got %lu",
                        (unsigned long)k);
    if (k == 3)                          /* its corners checked there, with the same message */
        return ut__mb_tri(mb, v, n, t, front, back);
    for (i = 0; i < k; i++)
        if (v[i] >= mb->n_positions)
            return ut__fail(mb->ctx, UT_ERR_ARG, "mesh builder: position index %lu out of range "
                            "(%lu positions)", (unsigned long)v[i],
                            (unsigned long)mb->n_positions);

    /* Newell's normal: exact for planar polygons, the least-squares plane's normal
     * direction otherwise (Sutherland, Sproull & Schumacker 1974; Tampieri, Graphics Gems III). */
    lo = hi = mb->positions[v[0]];
    for (i = 0; i < k; i++) {
        ut_vec3d a = mb->positions[v[i]];
        ut_vec3d b = mb->positions[v[i + 1 < k ? i + 1 : 0]];
        nx += (a.y - b.y) * (a.z + b.z);
        ny += (a.z - b.z) * (a.x + b.x);
        nz += (a.x - b.x) * (a.y + b.y);
        lo.x = fmin(lo.x, a.x); lo.y = fmin(lo.y, a.y); lo.z = fmin(lo.z, a.z);
        hi.x = fmax(hi.x, a.x); hi.y = fmax(hi.y, a.y); hi.z = fmax(hi.z, a.z);
    }
    ext = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z));
    len = sqrt(nx * nx + ny * ny + nz * nz);
    /* |N| is twice the area: below 1e-12 of the extent squared the polygon is flat to
     * rounding (a line or a point) and any fan is as good as another. */
    if (!(len > 1e-12 * ext * ext) || !isfinite(len))
        return fan(mb, k, v, n, t, front, back);

    /* Project by dropping the dominant axis; (u, v) follow it cyclically so the projection
     * keeps the winding seen from +axis, and flipping v when N points along -axis makes the
     * polygon counter-clockwise in 2D. */
    axis = (fabs(nx) >= fabs(ny) && fabs(nx) >= fabs(nz)) ? 0 : fabs(ny) >= fabs(nz) ? 1 : 2;
    u_ax = (axis + 1) % 3;
    v_ax = (axis + 2) % 3;
    /* about 2 corners per cell; 1 cell (a plain list) for small polygons */
    g = 1;
    if (k > SMALL_POLY) {
        g = (size_t)sqrt((double)k / 2);
        if (g > 1024)
            g = 1024;
        if (g < 1)
            g = 1;
    }
    if (k <= SMALL_POLY) {
        es.p = small_p;
        es.next = small_i;
        es.prev = small_i + k;
        es.ent_corner = small_i + 2 * k;
        es.ent_next = small_i + 5 * k;
        es.cell_head = small_i + 8 * k;
        es.reflex = small_b;
        es.gone = small_b + k;
    } else {
        size_t per = sizeof(pt2) + 8 * sizeof(size_t) + 2, bytes;
        if (k > ((size_t)-1 - g * g * sizeof(size_t)) / per)
            return ut__nomem(mb->ctx, "a polygon");
        bytes = k * per + g * g * sizeof(size_t);
        heap = ut__alloc(mb->ctx, bytes);
        if (!heap)
            return ut__nomem(mb->ctx, "a polygon");
        es.p = heap;
        es.next = (size_t *)(es.p + k);
        es.prev = es.next + k;
        es.ent_corner = es.prev + k;
        es.ent_next = es.ent_corner + 3 * k;
        es.cell_head = es.ent_next + 3 * k;
        es.reflex = (bool *)(es.cell_head + g * g);
        es.gone = es.reflex + k;
    }
    {
        double sgn = (axis == 0 ? nx : axis == 1 ? ny : nz) < 0 ? -1.0 : 1.0;
        for (i = 0; i < k; i++) {
            ut_vec3d q = mb->positions[v[i]];
            double c[3];
            c[0] = q.x; c[1] = q.y; c[2] = q.z;
            es.p[i].x = c[u_ax];
            es.p[i].y = sgn * c[v_ax];
        }
    }
    lo_u = hi_u = es.p[0].x;
    lo_v = hi_v = es.p[0].y;
    for (i = 1; i < k; i++) {
        lo_u = fmin(lo_u, es.p[i].x); hi_u = fmax(hi_u, es.p[i].x);
        lo_v = fmin(lo_v, es.p[i].y); hi_v = fmax(hi_v, es.p[i].y);
    }
    es.k = k;
    es.g = g;
    es.x0 = lo_u;
    es.y0 = lo_v;
    es.sx = hi_u > lo_u ? (double)g / (hi_u - lo_u) : 0;
    es.sy = hi_v > lo_v ? (double)g / (hi_v - lo_v) : 0;
    es.work = 0;
    st = ear_clip(mb, &es, v, n, t, front, back);
    ut__free(mb->ctx, heap);
    return st;
}

/* ---- finishing ---- */

/* Give back unused capacity; on failure the larger block is kept (harmless). */
static void *shrink(ut_context *ctx, void *p, size_t n, size_t elem)
{
    void *q;
    if (!p || n == 0)
        return p;
    q = ut__realloc(ctx, p, n * elem);
    return q ? q : p;
}

/* fmin and fmax inline, as x86-64 glibc computes them (minsd/maxsd: the second operand when
 * they are equal, zeros of either sign included; a NaN operand gives the other). */
static double min_d(double a, double b) { return a < b ? a : b == b ? b : a; }
static double max_d(double a, double b) { return a > b ? a : b == b ? b : a; }

/* The origin a mesh's float positions are relative to, ut__far_origin of its box, and the
 * float positions f: taken in one pass as p - 0 (the same bits as p), then again as p - o
 * where the origin is not 0. */
static ut_vec3d floats_and_origin(const ut_vec3d *p, size_t n, ut_vec3f *f)
{
    ut_vec3d lo, hi, o;
    size_t i;
    if (!n)
        return ut_v3d(0, 0, 0);
    lo = hi = p[0];
    for (i = 0; i < n; i++) {
        lo.x = min_d(lo.x, p[i].x); lo.y = min_d(lo.y, p[i].y); lo.z = min_d(lo.z, p[i].z);
        hi.x = max_d(hi.x, p[i].x); hi.y = max_d(hi.y, p[i].y); hi.z = max_d(hi.z, p[i].z);
        f[i].x = (float)p[i].x;
        f[i].y = (float)p[i].y;
        f[i].z = (float)p[i].z;
    }
    o = ut__far_origin(ut_v3d(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * (lo.z + hi.z)),
                       fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z)));
    if (o.x != 0 || o.y != 0 || o.z != 0)
        for (i = 0; i < n; i++) {               /* ut_v3f_from_d(p - o), inline */
            f[i].x = (float)(p[i].x - o.x);
            f[i].y = (float)(p[i].y - o.y);
            f[i].z = (float)(p[i].z - o.z);
        }
    return o;
}

ut_status ut__mb_finish(ut__mesh_builder *mb, ut_mesh **out)
{
    ut_context *ctx = mb->ctx;
    ut_mesh *m;
    size_t nt = mb->n_tris;
    *out = NULL;
    m = ut__calloc(ctx, 1, sizeof *m);
    if (!m)
        return ut__nomem(ctx, "a mesh");
    m->ctx = ctx;
    m->n_positions = mb->n_positions;
    m->n_normals = mb->n_normals;
    m->n_uvs = mb->n_uvs;
    m->n_tris = nt;
    if (mb->n_positions &&
        !(m->positions = ut__alloc_array(ctx, mb->n_positions, sizeof *m->positions))) {
        ut__free(ctx, m);
        return ut__nomem(ctx, "mesh positions");
    }
    m->origin = floats_and_origin(mb->positions, mb->n_positions, m->positions);
    ut__free(ctx, mb->positions);
    m->normals = shrink(ctx, mb->normals, mb->n_normals, sizeof(ut_vec3f));
    m->uvs = shrink(ctx, mb->uvs, mb->n_uvs, sizeof(ut_vec2f));
    m->pos_idx = shrink(ctx, mb->pos_idx, 3 * nt, sizeof(uint32_t));
    m->nrm_idx = mb->has_nrm_idx ? shrink(ctx, mb->nrm_idx, 3 * nt, sizeof(uint32_t)) : NULL;
    m->uv_idx = mb->has_uv_idx ? shrink(ctx, mb->uv_idx, 3 * nt, sizeof(uint32_t)) : NULL;
    m->front = mb->has_colors ? shrink(ctx, mb->front, nt, sizeof(ut_vec3f)) : NULL;
    m->back = mb->has_colors ? shrink(ctx, mb->back, nt, sizeof(ut_vec3f)) : NULL;
    m->colors = mb->n_positions ? mb->colors : NULL;
    if (!mb->n_positions)
        ut__free(ctx, mb->colors);
    /* Arrays that were allocated but carry nothing (never, as written) go back now. */
    if (!mb->has_nrm_idx)
        ut__free(ctx, mb->nrm_idx);
    if (!mb->has_uv_idx)
        ut__free(ctx, mb->uv_idx);
    if (!mb->has_colors) {
        ut__free(ctx, mb->front);
        ut__free(ctx, mb->back);
    }
    if (m->n_normals == 0 && m->normals) {
        ut__free(ctx, m->normals);
        m->normals = NULL;
    }
    if (m->n_uvs == 0 && m->uvs) {
        ut__free(ctx, m->uvs);
        m->uvs = NULL;
    }
    if (m->n_positions == 0 && m->positions) {
        ut__free(ctx, m->positions);
        m->positions = NULL;
    }
    if (nt == 0 && m->pos_idx) {
        ut__free(ctx, m->pos_idx);
        m->pos_idx = NULL;
    }
    ut__mb_init(mb, ctx);
    *out = m;
    return UT_OK;
}
