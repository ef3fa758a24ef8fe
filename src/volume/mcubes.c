/* src/volume/mcubes.c: marching cubes (Lorensen and Cline 1987) with the face ambiguity
 * resolved by the asymptotic decider (Nielson and Hamann 1991) instead of a case table:
 * per cell, each face's crossings are paired into segments oriented with the region above
 * the isovalue on their left seen from outside the cell, the segments chain into closed
 * loops, and each loop is fanned into triangles.  A face is shared by two cells that see
 * the same four values, so they pair its crossings alike: the surface has no cracks.
 * Vertices sit on grid edges (linear interpolation) and are welded by edge; normals are the
 * negated gradient (toward lower values).  A voxel is "above" when v > iso. */
#include "volume.h"
#include <math.h>
#include <string.h>

/* the cell's corners: bit 0 x, bit 1 y, bit 2 z; edges as (lower, upper) corner pairs */
static const int edge_corners[12][2] = {
    { 0, 1 }, { 2, 3 }, { 4, 5 }, { 6, 7 },     /* x */
    { 0, 2 }, { 1, 3 }, { 4, 6 }, { 5, 7 },     /* y */
    { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 }      /* z */
};
/* faces, corners counter-clockwise seen from outside (outward normal by the right hand) */
static const int face_corners[6][4] = {
    { 0, 4, 6, 2 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 }, { 2, 6, 7, 3 }, { 0, 2, 3, 1 },
    { 4, 5, 7, 6 }
};

static int edge_of(int a, int b)
{
    int e;
    for (e = 0; e < 12; e++)
        if ((edge_corners[e][0] == a && edge_corners[e][1] == b) ||
            (edge_corners[e][0] == b && edge_corners[e][1] == a))
            return e;
    return -1;
}

typedef struct mc {
    ut_context       *ctx;
    const ut__volume *v;
    double            iso;
    ut_vec3f         *pos, *nrm;
    size_t            n_v, cap_pos, cap_nrm;
    uint32_t         *tri;
    size_t            n_t, cap_tri;
    int32_t          *xe[2], *ye[2], *ze;    /* vertex per grid edge of the slab, or -1 */
} mc;

static double val(const mc *m, int i, int j, int k)
{
    const ut__volume *v = m->v;
    return ut__voxel(v, (size_t)i + (size_t)v->n[0] * ((size_t)j + (size_t)v->n[1] * k)) -
           m->iso;
}

/* The vertex on the grid edge from (i, j, k) along axis, made once. */
static ut_status vertex(mc *m, int32_t *slot, int i, int j, int k, int axis, uint32_t *out)
{
    const ut__volume *v = m->v;
    double fa, fb, t, x[3] = { i, j, k };
    ut_vec3d p, g, gw;
    int d[3] = { axis == 0, axis == 1, axis == 2 };
    if (*slot >= 0) {
        *out = (uint32_t)*slot;
        return UT_OK;
    }
    if (ut__grow(m->ctx, (void **)&m->pos, &m->cap_pos, m->n_v + 1, sizeof *m->pos) != UT_OK ||
        ut__grow(m->ctx, (void **)&m->nrm, &m->cap_nrm, m->n_v + 1, sizeof *m->nrm) != UT_OK)
        return UT_ERR_NOMEM;
    fa = val(m, i, j, k);
    fb = val(m, i + d[0], j + d[1], k + d[2]);
    t = fa / (fa - fb);                            /* the signs differ: fa != fb */
    x[axis] += t;
    p = ut_m4d_apply_point(&v->i2w, ut_v3d(x[0], x[1], x[2]));
    g.x = ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0] + 0.5, x[1], x[2]) -
          ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0] - 0.5, x[1], x[2]);
    g.y = ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0], x[1] + 0.5, x[2]) -
          ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0], x[1] - 0.5, x[2]);
    g.z = ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0], x[1], x[2] + 0.5) -
          ut__vol_sample(v, UT_INTERP_TRILINEAR, x[0], x[1], x[2] - 0.5);
    gw.x = -(v->w2i.m[0][0] * g.x + v->w2i.m[1][0] * g.y + v->w2i.m[2][0] * g.z);
    gw.y = -(v->w2i.m[0][1] * g.x + v->w2i.m[1][1] * g.y + v->w2i.m[2][1] * g.z);
    gw.z = -(v->w2i.m[0][2] * g.x + v->w2i.m[1][2] * g.y + v->w2i.m[2][2] * g.z);
    m->pos[m->n_v] = ut_v3f_from_d(p);
    m->nrm[m->n_v] = ut_v3f_from_d(ut_v3d_length(gw) > 0 ? ut_v3d_normalize(gw) : gw);
    *slot = (int32_t)m->n_v;
    *out = (uint32_t)m->n_v++;
    return UT_OK;
}

/* Grid-edge slot of cell edge e of cell (i, j) in the slab. */
static int32_t *slot_of(mc *m, int e, int i, int j, int nx, int *gi, int *gj, int *gk,
                        int *axis)
{
    int a = edge_corners[e][0];
    int dx = a & 1, dy = (a >> 1) & 1, dz = (a >> 2) & 1;
    *gi = i + dx;
    *gj = j + dy;
    *gk = dz;
    *axis = e / 4;
    if (*axis == 0)
        return &m->xe[dz][(size_t)(j + dy) * nx + i];
    if (*axis == 1)
        return &m->ye[dz][(size_t)j * nx + i + dx];
    return &m->ze[(size_t)(j + dy) * nx + i + dx];
}

/* The segments of one face into next[]: from each exit crossing to an enter crossing.
 * Returns the mask of the crossed cell edges when the face has 4 crossings, else 0. */
static int face_segments(const double f[8], int face, int next[12])
{
    const int *c = face_corners[face];
    int cross[4], type[4], n = 0, k, q;      /* type 1: enter (below -> above), 0: exit */
    double s, den;
    bool join;
    for (k = 0; k < 4; k++) {
        int a = c[k], b = c[(k + 1) & 3];
        if ((f[a] > 0) != (f[b] > 0)) {
            cross[n] = edge_of(a, b);
            type[n++] = f[b] > 0;
        }
    }
    if (n == 2) {
        if (type[0])
            next[cross[1]] = cross[0];
        else
            next[cross[0]] = cross[1];
        return 0;
    }
    if (n != 4)
        return 0;
    /* the bilinear interpolant's value at its saddle: above joins the above corners */
    den = f[c[0]] + f[c[2]] - f[c[1]] - f[c[3]];
    s = den != 0 ? (f[c[0]] * f[c[2]] - f[c[1]] * f[c[3]]) / den : 0;
    join = s > 0;
    for (k = 0; k < 4; k++)
        if (!type[k]) {
            q = join ? (k + 1) & 3 : (k + 3) & 3;   /* the following or the preceding enter */
            next[cross[k]] = cross[q];
        }
    return 1 << cross[0] | 1 << cross[1] | 1 << cross[2] | 1 << cross[3];
}

/* A vertex at the mean of a loop's vertices (its normal the mean normal). */
static ut_status centre(mc *m, const uint32_t *loop, int n, uint32_t *out)
{
    ut_vec3d p = { 0, 0, 0 }, q = { 0, 0, 0 };
    int k;
    if (ut__grow(m->ctx, (void **)&m->pos, &m->cap_pos, m->n_v + 1, sizeof *m->pos) != UT_OK ||
        ut__grow(m->ctx, (void **)&m->nrm, &m->cap_nrm, m->n_v + 1, sizeof *m->nrm) != UT_OK)
        return UT_ERR_NOMEM;
    for (k = 0; k < n; k++) {
        p = ut_v3d_add(p, ut_v3d_from_f(m->pos[loop[k]]));
        q = ut_v3d_add(q, ut_v3d_from_f(m->nrm[loop[k]]));
    }
    m->pos[m->n_v] = ut_v3f_from_d(ut_v3d_scale(p, 1.0 / n));
    m->nrm[m->n_v] = ut_v3f_from_d(ut_v3d_length(q) > 0 ? ut_v3d_normalize(q) : q);
    *out = (uint32_t)m->n_v++;
    return UT_OK;
}

static ut_status emit(mc *m, uint32_t a, uint32_t b, uint32_t c, bool flip)
{
    uint32_t *tr;
    if (ut__grow(m->ctx, (void **)&m->tri, &m->cap_tri, 3 * (m->n_t + 1), sizeof *m->tri) !=
        UT_OK)
        return ut__nomem(m->ctx, "the isosurface's triangles");
    tr = m->tri + 3 * m->n_t++;
    tr[0] = a;
    tr[1] = flip ? c : b;
    tr[2] = flip ? b : c;
    return UT_OK;
}

/* One cell's loops, fanned from their first vertex, or from a vertex at their centre when
 * the loop passes an ambiguous face twice (a fan diagonal would then lie in that face and
 * could meet the neighbour's: the centre keeps every edge to two triangles). */
static ut_status cell(mc *m, int i, int j, int k, bool flip)
{
    double f[8];
    int next[12], c, e, nx = m->v->n[0], quads[6], nq = 0;
    uint32_t loop[12], mid;
    bool seen[12];
    ut_status st = UT_OK;
    for (c = 0; c < 8; c++)
        f[c] = val(m, i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
    for (e = 0; e < 12; e++) {
        next[e] = -1;
        seen[e] = false;
    }
    for (c = 0; c < 6; c++)
        if ((quads[nq] = face_segments(f, c, next)) != 0)
            nq++;
    for (e = 0; e < 12 && st == UT_OK; e++) {
        int n = 0, x = e, t, mask = 0;
        bool twice = false;
        if (next[e] < 0 || seen[e])
            continue;
        while (x >= 0 && !seen[x] && n < 12) {
            int gi, gj, gk, axis;
            int32_t *slot = slot_of(m, x, i, j, nx, &gi, &gj, &gk, &axis);
            seen[x] = true;
            mask |= 1 << x;
            if (vertex(m, slot, gi, gj, k + gk, axis, &loop[n++]) != UT_OK)
                return ut__nomem(m->ctx, "the isosurface's vertices");
            x = next[x];
        }
        for (t = 0; t < nq; t++)
            twice |= (quads[t] & mask) == quads[t];
        if (twice && n > 3) {
            if (centre(m, loop, n, &mid) != UT_OK)
                return ut__nomem(m->ctx, "the isosurface's vertices");
            for (t = 0; t < n && st == UT_OK; t++)
                st = emit(m, mid, loop[t], loop[(t + 1) % n], flip);
        } else {
            for (t = 1; t + 1 < n && st == UT_OK; t++)
                st = emit(m, loop[0], loop[t], loop[t + 1], flip);
        }
    }
    return st;
}

ut_status ut_scene_isosurface(ut_context *ctx, const ut_scene *sc, size_t volume, double iso,
                              ut_mesh **out)
{
    mc m;
    ut_mesh_desc md;
    ut_status st = UT_OK;
    size_t layer, l;
    int i, j, k, s;
    bool flip;
    double det;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !sc)
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_isosurface: NULL argument");
    if (volume >= sc->n_volumes)
        return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_isosurface: volume %lu of %lu",
                        (unsigned long)volume, (unsigned long)sc->n_volumes);
    if (!isfinite(iso))
        return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_isosurface: the isovalue must be finite");
    memset(&m, 0, sizeof m);
    m.ctx = ctx;
    m.v = sc->volumes[volume];
    m.iso = iso;
    layer = (size_t)m.v->n[0] * (size_t)m.v->n[1];
    for (s = 0; s < 2; s++)
        if (!(m.xe[s] = ut__alloc_array(ctx, layer, sizeof(int32_t))) ||
            !(m.ye[s] = ut__alloc_array(ctx, layer, sizeof(int32_t))))
            st = ut__nomem(ctx, "the isosurface's edge slots");
    if (st == UT_OK && !(m.ze = ut__alloc_array(ctx, layer, sizeof(int32_t))))
        st = ut__nomem(ctx, "the isosurface's edge slots");
    /* the loops wind with their right-hand normals toward higher values in index space:
     * turned around, unless a mirroring index-to-world transform turns them already */
    det = m.v->i2w.m[0][0] * (m.v->i2w.m[1][1] * m.v->i2w.m[2][2] -
                              m.v->i2w.m[1][2] * m.v->i2w.m[2][1]) -
          m.v->i2w.m[0][1] * (m.v->i2w.m[1][0] * m.v->i2w.m[2][2] -
                              m.v->i2w.m[1][2] * m.v->i2w.m[2][0]) +
          m.v->i2w.m[0][2] * (m.v->i2w.m[1][0] * m.v->i2w.m[2][1] -
                              m.v->i2w.m[1][1] * m.v->i2w.m[2][0]);
    flip = !(det < 0);
    for (l = 0; st == UT_OK && l < layer; l++)
        m.xe[0][l] = m.ye[0][l] = -1;
    for (k = 0; st == UT_OK && k + 1 < m.v->n[2]; k++) {
        int32_t *t;
        for (l = 0; l < layer; l++)
            m.xe[1][l] = m.ye[1][l] = m.ze[l] = -1;
        for (j = 0; st == UT_OK && j + 1 < m.v->n[1]; j++)
            for (i = 0; st == UT_OK && i + 1 < m.v->n[0]; i++)
                st = cell(&m, i, j, k, flip);
        t = m.xe[0]; m.xe[0] = m.xe[1]; m.xe[1] = t;
        t = m.ye[0]; m.ye[0] = m.ye[1]; m.ye[1] = t;
    }
    if (st == UT_OK) {
        memset(&md, 0, sizeof md);
        md.n_positions = md.n_normals = m.n_v;
        md.positions = m.pos;
        md.normals = m.nrm;
        md.n_tris = m.n_t;
        md.pos_idx = md.nrm_idx = m.tri;
        st = ut_mesh_create(ctx, &md, out);
    }
    for (s = 0; s < 2; s++) {
        ut__free(ctx, m.xe[s]);
        ut__free(ctx, m.ye[s]);
    }
    ut__free(ctx, m.ze);
    ut__free(ctx, m.pos);
    ut__free(ctx, m.nrm);
    ut__free(ctx, m.tri);
    return st;
}
