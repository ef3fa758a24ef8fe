/* src/volume/mcubes.c: marching cubes (Lorensen and Cline 1987) with the face ambiguity resolved
 * by the asymptotic decider (Nielson and Hamann 1991) instead of a case table: per cell, each
 * face's crossings are paired into segments oriented with the region above the isovalue on their
 * left seen from outside the cell, the segments chain into closed loops, and each loop is fanned
 * into triangles.  A face is shared by two cells that see the same four values, so they pair its
 * crossings alike: the surface has no cracks. Vertices sit on grid edges (linear interpolation),
 * one per crossed edge; normals are the negated gradient (toward lower values; mc_normal.c).  A
 * voxel is "above" when v > iso.  A cell whose faces have at most two crossings each and whose
 * crossings make one loop (the case's corner signs say so) takes its loop's edges from a
 * 256-case table built from the same pairing, so it gets the same vertices and triangles in the
 * same order without walking its faces.  The plain Lorensen-Cline table (UT_MC_LORENSEN) is the
 * same pairing with one fixed rule on ambiguous faces, the above corners joined (as the classic
 * 256-case table of Lorensen and Cline, in Bourke's public form, triangulates them: its
 * triangles per case are these loops' n - 2), and every loop fanned from its first vertex.  The
 * cell walk (ut__mc_cell) and the tables serve both drivers: flying edges (mc_flying.c, the
 * default, which hands the walk each cell edge's vertex id and takes the walk's results per
 * configuration from a table, mc_config.c, that ut__mc_configs builds here) and the chunked
 * slab walk (mc_chunked.c, the tests' reference, which makes a vertex on a grid edge's first
 * use and welds its chunks in order by edge; flying edges needs no weld). */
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

typedef ut__mc_case mc_case;
typedef ut__mc_edges mc_edges;
typedef ut__mc mc;

static void edge_table(mc_edges *t)
{
    int a, b, e;
    for (a = 0; a < 8; a++)
        for (b = 0; b < 8; b++)
            t->of[a][b] = -1;
    for (e = 0; e < 12; e++) {
        t->of[edge_corners[e][0]][edge_corners[e][1]] = (signed char)e;
        t->of[edge_corners[e][1]][edge_corners[e][0]] = (signed char)e;
    }
}

/* The vertex on the grid edge from (i, j, k) along axis, made once; fa and fb: the values
 * minus iso at its ends. */
static void vertex(mc *m, int32_t *slot, int i, int j, int k, int axis, double fa, double fb,
                   uint32_t *out)
{
    if (*slot >= 0) {
        *out = (uint32_t)*slot;
        return;
    }
    *slot = (int32_t)m->n_v;
    *out = (uint32_t)m->n_v++;
    if (!m->pos)
        return;
    ut__mc_edge_vertex(m->v, m->trilinear_n, i, j, k, axis, fa, fb, &m->pos[*out],
                       &m->nrm[*out]);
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

/* Whether the bilinear interpolant on face c (corners in cyclic order, their four signs
 * alternating) joins the above corners: its value at the saddle, (f0 f2 - f1 f3) /
 * (f0 + f2 - f1 - f3), is above zero, i.e. numerator and denominator have one sign (no
 * division: a quotient that would underflow to 0 keeps its sign). */
static bool face_join(const double f[8], const int *c)
{
    double den = f[c[0]] + f[c[2]] - f[c[1]] - f[c[3]];
    double num = f[c[0]] * f[c[2]] - f[c[1]] * f[c[3]];
    return (num > 0 && den > 0) || (num < 0 && den < 0);
}

/* The faces of cell f with 4 crossings (their signs alternate), as bits. */
static unsigned amb_faces(const double f[8])
{
    unsigned amb = 0;
    int c;
    for (c = 0; c < 6; c++) {
        const int *q = face_corners[c];
        bool s0 = f[q[0]] > 0;
        if (s0 != (f[q[1]] > 0) && s0 == (f[q[2]] > 0) && s0 != (f[q[3]] > 0))
            amb |= 1u << c;
    }
    return amb;
}

/* Of the faces amb, those whose above corners the decider joins (the plain table: all). */
static unsigned face_joins(bool lorensen, const double f[8], unsigned amb)
{
    unsigned joins = 0;
    int c;
    for (c = 0; c < 6; c++)
        if (amb >> c & 1 && (lorensen || face_join(f, face_corners[c])))
            joins |= 1u << c;
    return joins;
}

/* The segments of one face into next[]: from each exit crossing to an enter crossing, a
 * face of 4 crossings paired as join says (its above corners joined, or its below ones).
 * Returns the mask of the crossed cell edges when the face has 4 crossings, else 0. */
static int face_segments(const mc *m, const double f[8], int face, int next[12], bool join)
{
    const int *c = face_corners[face];
    int cross[4], type[4], n = 0, k, q;      /* type 1: enter (below -> above), 0: exit */
    for (k = 0; k < 4; k++) {
        int a = c[k], b = c[(k + 1) & 3];
        if ((f[a] > 0) != (f[b] > 0)) {
            cross[n] = m->edges->of[a][b];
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
    for (k = 0; k < 4; k++)
        if (!type[k]) {
            q = join ? (k + 1) & 3 : (k + 3) & 3;   /* the following or the preceding enter */
            next[cross[k]] = cross[q];
        }
    return 1 << cross[0] | 1 << cross[1] | 1 << cross[2] | 1 << cross[3];
}

/* The one-loop cases into t->cases (face_segments on corner values +-1, which see the
 * signs only where a face has 2 crossings), and t->spread. */
static void case_table(mc_edges *t)
{
    mc m;
    double f[8];
    int c, e, face, next[12], quads;
    memset(&m, 0, sizeof m);
    m.edges = t;
    for (c = 0; c < 16; c++)
        t->spread[c] = (unsigned char)((c & 1) | (c & 2) << 1 | (c & 4) << 2 | (c & 8) << 3);
    for (c = 0; c < 256; c++) {
        mc_case *k = &t->cases[c];
        int x = -1, loops = 0;
        bool seen[12];
        for (e = 0; e < 8; e++)
            f[e] = c >> e & 1 ? 1 : -1;
        for (e = 0; e < 12; e++) {
            next[e] = -1;
            seen[e] = false;
        }
        for (quads = 0, face = 0; face < 6; face++)
            quads |= face_segments(&m, f, face, next, false);
        k->n = 0;
        for (e = 0; e < 12 && !quads; e++)
            if (next[e] >= 0 && !seen[e]) {
                for (loops++, x = e; x >= 0 && !seen[x] && k->n < 12; x = next[x]) {
                    seen[x] = true;
                    k->e[k->n++] = (signed char)x;
                }
            }
        if (quads || loops != 1)
            k->n = 0;
        for (e = 0; e < 12; e++)
            next[e] = -1;
        k->amb = 0;
        for (face = 0; face < 6; face++) {
            int q, n = 0;
            for (q = 0; q < 4; q++)
                n += (c >> face_corners[face][q] & 1) != (c >> face_corners[face][(q + 1) & 3] & 1);
            if (n == 4)
                k->amb |= (unsigned char)(1 << face);
            else if (n == 2)
                (void)face_segments(&m, f, face, next, false);
        }
        for (e = 0; e < 12; e++)
            k->next[e] = (signed char)next[e];
    }
}

/* A vertex at the mean of a loop's vertices (its normal the mean normal). */
static uint32_t centre(mc *m, const uint32_t *loop, int n)
{
    ut_vec3d p = { 0, 0, 0 }, q = { 0, 0, 0 };
    int k;
    if (m->pos) {
        for (k = 0; k < n; k++) {        /* ut_v3d_add of the doubles, inline */
            const ut_vec3f *a = &m->pos[loop[k]], *b = &m->nrm[loop[k]];
            p.x += (double)a->x;
            p.y += (double)a->y;
            p.z += (double)a->z;
            q.x += (double)b->x;
            q.y += (double)b->y;
            q.z += (double)b->z;
        }
        m->pos[m->n_v] = ut_v3f_from_d(ut__v3_scale(p, 1.0 / n));
        m->nrm[m->n_v] = ut__mc_unit(q);  /* ut_v3d_normalize where |q| > 0, else q */
    }
    return (uint32_t)m->n_v++;
}

static void emit(mc *m, uint32_t a, uint32_t b, uint32_t c, bool flip)
{
    if (m->pos) {
        uint32_t *tr = m->tri + 3 * m->n_t;
        tr[0] = a;
        tr[1] = flip ? c : b;
        tr[2] = flip ? b : c;
    }
    m->n_t++;
}

/* A cell's loops: their vertices one loop after the other. */
typedef struct mc_loops {
    uint32_t v[12];
    int      start[5], n;   /* loop l is v[start[l] .. start[l + 1]) */
    int      first[4];      /* the cell edge of each loop's first vertex */
    bool     twice[4];      /* the loop passes an ambiguous face twice */
} mc_loops;


/* The regions of the cell's boundary into p (a union-find over the corners): corners on
 * one side joined by the cell edges, and on each face of 4 crossings the diagonal pair that
 * the decider joins (joins). */
static void boundary_regions(const double f[8], unsigned joins, int p[8])
{
    int c, e;
    for (c = 0; c < 8; c++)
        p[c] = c;
    for (e = 0; e < 12; e++)
        if ((f[edge_corners[e][0]] > 0) == (f[edge_corners[e][1]] > 0))
            ut__uf_join(p, edge_corners[e][0], edge_corners[e][1]);
    for (c = 0; c < 6; c++) {
        const int *q = face_corners[c];
        bool s0 = f[q[0]] > 0;
        if (s0 != (f[q[1]] > 0) && s0 == (f[q[2]] > 0) && s0 != (f[q[3]] > 0)) {
            bool first = (joins >> c & 1) == s0;     /* the joined pair is q0, q2 */
            ut__uf_join(p, first ? q[0] : q[1], first ? q[2] : q[3]);
        }
    }
}

/* The corner of cell edge e on the given side. */
static int side_of(const double f[8], int e, bool above)
{
    return (f[edge_corners[e][0]] > 0) == above ? edge_corners[e][0] : edge_corners[e][1];
}

/* Whether side s (1 above, 0 below) holds exactly two corners of the cell and they are
 * diagonal on a face F (case 3 of Lorensen and Cline, or its complement): the interpolant
 * never joins them inside the cell once F separates them (Chernyaev's case 3 has no
 * interior test).  Proof, with g the values signed so that s is positive (g > 0 at the two
 * corners P, Q; g < 0 at the other six, where the interior test counts a sample at the
 * isovalue): in the slices parallel to F, t in [0, 1] from F, the corners move along the
 * four edges off F, g_P(t) = g_P (1 - t / t_P) <= g_P (1 - t) while positive (t_P <= 1: the
 * far corner is negative), likewise Q, and |g_R(t)| >= |g_R| (1 - t) for the two negative
 * corners R, S of F.  A slice joins P and Q only where its saddle is positive,
 * g_P(t) g_Q(t) > g_R(t) g_S(t); but g_P(t) g_Q(t) - g_R(t) g_S(t) <=
 * (g_P g_Q - g_R g_S) (1 - t)^2 <= 0, F's own decision.  (test_mc33 checks it against the
 * interior test on random cells.) */
static bool two_on_a_face(const double f[8], int s)
{
    int c, n = 0, x = 0;
    for (c = 0; c < 8; c++)
        if ((f[c] > 0) == (s == 1)) {
            x ^= c;
            n++;
        }
    return n == 2 && (x == 3 || x == 5 || x == 6);
}

/* The pairs of loops a < b of L that may bound a tunnel of the trilinear interpolant, in the
 * order Marching Cubes 33's interior test tries them, into pr (side, a, b and the two corners
 * the test asks about): their corners on a side s apart on the boundary but next to one
 * region of the other side; the above side first.  What the signs and joins say, before the
 * values decide (tube_of); their number. */
static int tube_pairs(const double f[8], const mc_loops *L, unsigned joins,
                      unsigned char pr[][5])
{
    int p[8], a, b, s, n = 0;
    boundary_regions(f, joins, p);
    for (s = 1; s >= 0; s--) {
        if (two_on_a_face(f, s))
            continue;
        for (a = 0; a < L->n; a++)
            for (b = a + 1; b < L->n; b++) {
                int ca = side_of(f, L->first[a], s), cb = side_of(f, L->first[b], s);
                int za = side_of(f, L->first[a], !s), zb = side_of(f, L->first[b], !s);
                if (ut__uf_root(p, ca) == ut__uf_root(p, cb) ||
                    ut__uf_root(p, za) != ut__uf_root(p, zb))
                    continue;
                pr[n][0] = (unsigned char)s;
                pr[n][1] = (unsigned char)a;
                pr[n][2] = (unsigned char)b;
                pr[n][3] = (unsigned char)ca;
                pr[n++][4] = (unsigned char)cb;
            }
    }
    return n;
}

/* Marching Cubes 33's interior test on the candidate pairs pr (tube_pairs): the first two
 * loops whose corners the interpolant joins inside the cell (ut__mc_interior), into tube;
 * false when none does (the loops bound discs; the interpolant has at most one tunnel in a
 * cell). */
static bool tube_of(const double f[8], const unsigned char (*pr)[5], int n, int tube[2])
{
    signed char comp[8];
    int q, side = -1;                /* comp holds side's interior (made on first need) */
    for (q = 0; q < n; q++) {
        int ca = pr[q][3], cb = pr[q][4];
        if (side != pr[q][0]) {
            side = pr[q][0];
            ut__mc_interior(f, side, comp);
        }
        if (comp[ca] >= 0 && comp[ca] == comp[cb]) {
            tube[0] = pr[q][1];
            tube[1] = pr[q][2];
            return true;
        }
    }
    return false;
}

/* A vertex inside cell (i, j, k), halfway from vertex a to the cell's centre. */
static uint32_t ring_vertex(mc *m, uint32_t a, int i, int j, int k)
{
    const ut__volume *v = m->v;
    ut_vec3d p;
    double x[3];
    int c[3];
    c[0] = i;
    c[1] = j;
    c[2] = k;
    if (m->pos) {
        p = ut_m4d_apply_point(&v->w2i, ut_v3d_from_f(m->pos[a]));
        x[0] = 0.5 * (p.x + i + 0.5);
        x[1] = 0.5 * (p.y + j + 0.5);
        x[2] = 0.5 * (p.z + k + 0.5);
        m->pos[m->n_v] = ut_v3f_from_d(ut_m4d_apply_point(&v->i2w, ut_v3d(x[0], x[1], x[2])));
        m->nrm[m->n_v] = ut__mc_cell_normal(m->v, m->trilinear_n, x, c);
    }
    return (uint32_t)m->n_v++;
}

/* The tube between loops la and lb: a ring of vertices inside the cell, one per vertex of
 * la, a strip from la to the ring and one from the ring to lb (lb walked backwards from its
 * vertex nearest the ring's first, merging the two by their lengths).  Every triangle has
 * a ring vertex, so none lies in a cell face; the loops keep the orientation their discs
 * gave them, so the neighbours' triangles still meet theirs the opposite way. */
static void tube(mc *m, const mc_loops *L, int la, int lb, const int cell_ijk[3], bool flip)
{
    const uint32_t *A = L->v + L->start[la], *B = L->v + L->start[lb];
    int na = L->start[la + 1] - L->start[la], nb = L->start[lb + 1] - L->start[lb];
    int t, s = 0, ri = 0, ci = 0;
    uint32_t r0 = (uint32_t)m->n_v;
    double best = -1;
    for (t = 0; t < na; t++)
        (void)ring_vertex(m, A[t], cell_ijk[0], cell_ijk[1], cell_ijk[2]);
    for (t = 0; m->pos && t < nb; t++) {
        double d = ut_v3d_length(ut_v3d_sub(ut_v3d_from_f(m->pos[B[t]]),
                                            ut_v3d_from_f(m->pos[r0])));
        if (best < 0 || d < best) {
            best = d;
            s = t;
        }
    }
    for (t = 0; t < na; t++) {
        uint32_t r = r0 + (uint32_t)t, rn = r0 + (uint32_t)((t + 1) % na);
        emit(m, A[t], A[(t + 1) % na], rn, flip);
        emit(m, A[t], rn, r, flip);
    }
    while (ri < na || ci < nb) {
        uint32_t r = r0 + (uint32_t)(ri % na), c = B[((s - ci) % nb + nb) % nb];
        if (ci == nb || (ri < na && (ri + 1) * nb <= (ci + 1) * na)) {
            emit(m, r, r0 + (uint32_t)((ri + 1) % na), c, flip);
            ri++;
        } else {
            emit(m, B[((s - ci - 1) % nb + nb) % nb], c, r, flip);
            ci++;
        }
    }
}

/* Loop l as a disc: fanned from its first vertex, or from a vertex at its centre when the
 * loop passes an ambiguous face twice (a fan diagonal would then lie in that face and
 * could meet the neighbour's: the centre keeps every edge to two triangles). */
static void disc(mc *m, const mc_loops *L, int l, bool flip)
{
    const uint32_t *loop = L->v + L->start[l];
    int n = L->start[l + 1] - L->start[l], t;
    uint32_t mid;
    if (L->twice[l] && n > 3 && !m->lorensen) {
        mid = centre(m, loop, n);
        for (t = 0; t < n; t++)
            emit(m, mid, loop[t], loop[t + 1 < n ? t + 1 : 0], flip);
    } else {
        for (t = 1; t + 1 < n; t++)
            emit(m, loop[0], loop[t], loop[t + 1], flip);
    }
}

void ut__mc_loop_cell(mc *m, const mc_case *cs, const double f[8], int i, int j, int k,
                      bool flip)
{
    uint32_t lv[12];
    int t, nx = m->v->n[0];
    for (t = 0; t < cs->n; t++) {
        int gi, gj, gk, axis, x = cs->e[t];
        int32_t *slot = slot_of(m, x, i, j, nx, &gi, &gj, &gk, &axis);
        vertex(m, slot, gi, gj, k + gk, axis, f[edge_corners[x][0]], f[edge_corners[x][1]],
               &lv[t]);
    }
    for (t = 1; t + 1 < cs->n; t++)
        emit(m, lv[0], lv[t], lv[t + 1], flip);
}

/* A cell's face segments, its faces of 4 crossings paired as joins says, chained into loops
 * into L (the vertex ids of their cell edges from m->ids, or made on first use). */
static void cell_loops(mc *m, const double f[8], unsigned joins, int i, int j, int k,
                       mc_loops *L)
{
    int next[12], c, e, nx = m->ids ? 0 : m->v->n[0], quads[6], nq = 0;
    bool seen[12];
    if (m->face_table) {                 /* the case's faces of 2 crossings, then the rest */
        const mc_case *cs = &m->edges->cases[(f[0] > 0) | (f[1] > 0) << 1 | (f[2] > 0) << 2 |
                                             (f[3] > 0) << 3 | (f[4] > 0) << 4 |
                                             (f[5] > 0) << 5 | (f[6] > 0) << 6 |
                                             (f[7] > 0) << 7];
        for (e = 0; e < 12; e++) {
            next[e] = cs->next[e];
            seen[e] = false;
        }
        for (c = 0; c < 6; c++)
            if (cs->amb >> c & 1)
                quads[nq++] = face_segments(m, f, c, next, joins >> c & 1);
    } else {
        for (e = 0; e < 12; e++) {
            next[e] = -1;
            seen[e] = false;
        }
        for (c = 0; c < 6; c++)
            if ((quads[nq] = face_segments(m, f, c, next, joins >> c & 1)) != 0)
                nq++;
    }
    L->n = 0;
    L->start[0] = 0;
    for (e = 0; e < 12; e++) {
        int n = L->start[L->n], x = e, t, mask = 0;
        bool twice = false;
        if (next[e] < 0 || seen[e])
            continue;
        L->first[L->n] = e;
        while (x >= 0 && !seen[x] && n < 12) {
            int gi, gj, gk, axis;
            seen[x] = true;
            mask |= 1 << x;
            if (m->ids) {
                L->v[n++] = m->ids[x];
            } else {
                int32_t *slot = slot_of(m, x, i, j, nx, &gi, &gj, &gk, &axis);
                vertex(m, slot, gi, gj, k + gk, axis, f[edge_corners[x][0]],
                       f[edge_corners[x][1]], &L->v[n++]);
            }
            x = next[x];
        }
        for (t = 0; t < nq; t++)
            twice |= (quads[t] & mask) == quads[t];
        L->twice[L->n] = twice;
        L->start[++L->n] = n;
    }
}

/* A cell's loops into L (cell_loops, the decider's joins) and the two loops that bound a
 * tunnel of the trilinear interpolant into tb (tube_of; -1 when none). */
static void cell_walk(mc *m, const double f[8], int i, int j, int k, mc_loops *L, int tb[2])
{
    unsigned joins = face_joins(m->lorensen, f, amb_faces(f));
    unsigned char pr[12][5];
    cell_loops(m, f, joins, i, j, k, L);
    tb[0] = tb[1] = -1;
    if (!m->lorensen && L->n > 1 &&
        !tube_of(f, (const unsigned char (*)[5])pr, tube_pairs(f, L, joins, pr), tb))
        tb[0] = tb[1] = -1;
}

/* The loops L of cell (i, j, k) as triangles: each loop a disc, except the tube tb. */
static void cell_emit(mc *m, const mc_loops *L, const int tb[2], int i, int j, int k,
                      bool flip)
{
    int l, ijk[3];
    ijk[0] = i;
    ijk[1] = j;
    ijk[2] = k;
    for (l = 0; l < L->n; l++) {
        if (l == tb[0])
            tube(m, L, tb[0], tb[1], ijk, flip);
        else if (l != tb[1])
            disc(m, L, l, flip);
    }
}

/* Loops L as walk record w, tube tb. */
static void walk_record(const mc_loops *L, const int tb[2], ut__mc_walk *w)
{
    int n;
    memset(w, 0, sizeof *w);
    for (n = 0; n < L->start[L->n]; n++)
        w->e[n] = (unsigned char)L->v[n];
    for (n = 0; n <= L->n; n++)
        w->start[n] = (unsigned char)L->start[n];
    w->n = (unsigned char)L->n;
    for (n = 0; n < L->n; n++)
        w->twice |= (unsigned char)(L->twice[n] << n);
    w->tube[0] = (signed char)tb[0];
    w->tube[1] = (signed char)tb[1];
}

int ut__mc_configs(ut__mc_config *t, uint16_t first[257])
{
    static const uint32_t edge_ids[12] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11 };
    static const int none[2] = { -1, -1 };
    mc_edges e;
    mc m;
    int c, q, n = 0, most = 0;
    memset(&m, 0, sizeof m);
    ut__mc_tables(&e);
    m.edges = &e;
    m.ids = edge_ids;
    for (c = 0; c < 256; c++) {
        double f[8];
        unsigned amb, bits, joins, face, na = 0;
        for (q = 0; q < 8; q++)
            f[q] = c >> q & 1 ? 1 : -1;
        amb = amb_faces(f);
        first[c] = (uint16_t)n;
        for (face = 0; face < 6; face++)
            na += amb >> face & 1;
        for (bits = 0; bits < 1u << na; bits++, n++) {
            mc_loops L;
            unsigned char pr[12][5];
            int np;
            for (joins = 0, q = 0, face = 0; face < 6; face++)
                if (amb >> face & 1)
                    joins |= (bits >> q++ & 1) << face;
            cell_loops(&m, f, joins, 0, 0, 0, &L);
            np = L.n > 1 ? tube_pairs(f, &L, joins, pr) : 0;
            most = np > most ? np : most;
            if (!t)
                continue;
            walk_record(&L, none, &t[n].w);
            memset(t[n].pair, 0, sizeof t[n].pair);
            t[n].n_pair = (unsigned char)np;
            for (q = 0; q < np && q < UT__MC_PAIRS; q++)
                memcpy(t[n].pair[q], pr[q], sizeof pr[q]);
            for (q = 0; q < 2; q++) {             /* the replay's count, without a tube */
                m.lorensen = q == 1;
                m.n_t = m.n_v = 0;
                ut__mc_cell_replay(&m, &t[n].w, 0, 0, 0, false);
                t[n].n_t[q] = (unsigned char)m.n_t;
                t[n].n_v[q] = (unsigned char)m.n_v;
            }
            m.lorensen = false;
        }
    }
    first[256] = (uint16_t)n;
    return most;
}

const ut__mc_config *ut__mc_cell_config(const ut__mc_config *t, const uint16_t *first, int c,
                                        const double f[8], bool lorensen, ut__mc_walk *w)
{
    unsigned amb = ut__mc_table()->cases[c].amb, joins = face_joins(lorensen, f, amb);
    unsigned bits = 0;
    int face, q = 0, tb[2];
    const ut__mc_config *k;
    for (face = 0; face < 6; face++)             /* the joins of the faces amb, compacted */
        if (amb >> face & 1)
            bits |= (joins >> face & 1) << q++;
    k = &t[first[c] + bits];
    *w = k->w;
    if (!lorensen && k->n_pair && tube_of(f, k->pair, k->n_pair, tb)) {
        w->tube[0] = (signed char)tb[0];
        w->tube[1] = (signed char)tb[1];
    }
    return k;
}

/* One cell: its face segments chained into loops, each loop a disc, except two loops that
 * bound a tunnel of the trilinear interpolant (find_tube), joined by a tube. */
void ut__mc_cell(mc *m, const double f[8], int i, int j, int k, bool flip)
{
    mc_loops L;
    int tb[2];
    cell_walk(m, f, i, j, k, &L, tb);
    cell_emit(m, &L, tb, i, j, k, flip);
}

void ut__mc_cell_learn(mc *m, const double f[8], int i, int j, int k, bool flip,
                       ut__mc_walk *w)
{
    static const uint32_t edge_ids[12] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11 };
    const uint32_t *ids = m->ids;
    mc_loops L;
    int tb[2];
    m->ids = edge_ids;
    cell_walk(m, f, i, j, k, &L, tb);
    m->ids = ids;
    walk_record(&L, tb, w);
    cell_emit(m, &L, tb, i, j, k, flip);
}

void ut__mc_cell_replay(mc *m, const ut__mc_walk *w, int i, int j, int k, bool flip)
{
    mc_loops L;
    int tb[2], n;
    for (n = 0; n < w->start[w->n]; n++)
        L.v[n] = m->ids[w->e[n]];
    for (n = 0; n <= w->n; n++)
        L.start[n] = w->start[n];
    L.n = w->n;
    for (n = 0; n < L.n; n++)
        L.twice[n] = w->twice >> n & 1;
    tb[0] = w->tube[0];
    tb[1] = w->tube[1];
    cell_emit(m, &L, tb, i, j, k, flip);
}

bool ut__mc_keeps_hand(const ut__volume *v)
{
    const ut_mat4d *a = &v->i2w;
    return !(a->m[0][0] * (a->m[1][1] * a->m[2][2] - a->m[1][2] * a->m[2][1]) -
             a->m[0][1] * (a->m[1][0] * a->m[2][2] - a->m[1][2] * a->m[2][0]) +
             a->m[0][2] * (a->m[1][0] * a->m[2][1] - a->m[1][1] * a->m[2][0]) < 0);
}

void ut__mc_tables(mc_edges *t)
{
    edge_table(t);
    case_table(t);
}
