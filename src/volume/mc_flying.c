/* src/volume/mc_flying.c: marching cubes by flying edges (Schroeder, Maynard and Geveci
 * 2015), the default path.  Every grid edge's vertex belongs to the voxel at its lower
 * end (its +x, +y and +z edges), and each voxel row (j, k) numbers its vertices in one
 * block: its crossed x edges in order of i, then its y edges, then its z edges, then the
 * extra vertices (loop centres, tube rings) of the cells (i, j, k) of the row.  Four passes
 * over the rows, each on the worker pool, one task a layer of rows:
 *   1. per voxel row, the signs (v > iso) of its voxels, its crossed x edges and their
 *      trim [lo, hi] (the voxels from the first crossing's to the last one's);
 *   2. per row, its crossed y and z edges, and over the cells of the row between the
 *      trims of its four voxel rows (outside them the four rows are constant along x: the
 *      cells there cross nothing, or all of them do when the rows differ at the grid's
 *      ends) the triangles of the one-loop cases (the constant table, mc_table.c) and the
 *      number of the other cells; then (pass_learn) what the walk learns of those cells,
 *      from the configuration table (mc_config.c) and the interior test, kept for pass 4,
 *      with their triangles and extra vertices counted (the table's counts; a cell with
 *      a tube replayed in counting mode);
 *   3. prefix sums: each row's first vertex and first triangle;
 *   4. per row, the positions and normals of its edge vertices (mc_fe_tmpl.h, one body
 *      per voxel type); then, once every row's are written, per row of cells the
 *      triangles (and the extra vertices, made from the edge vertices; the walked cells
 *      replayed from pass 2), the cell edges' vertex ids from running counters along the
 *      row and the rows' first vertices: no hashing and no weld.
 * The vertex positions, normals and triangles are those of the chunked path (mc_chunked.c)
 * (the same arithmetic on the same values); the order of vertices and triangles is the
 * row order above, the same for any thread count. */
#include "mc_fe.h"
#include "../core/mat.h"
#include <math.h>
#include <string.h>

/* The rows, the workers' cell lists and the signs, and the walked cells' records, kept on
 * the context across calls (ut__keep_arena): blocks that would otherwise come back as
 * fresh pages every call.  Where the context has no slot left, scratch of the call's own
 * (scratch). */
static const ut__keep_tag keep_signs = { "isosurface signs" };
static const ut__keep_tag keep_walks = { "isosurface walks" };

/* The voxels [*a, *b] where sign rows s, t (rows u, w) may differ: each row is constant up
 * to its trim and beyond it, so outside the union of the trims they differ everywhere or
 * nowhere, as at the grid's ends. */
static void span(const fe_row *u, const fe_row *w, const unsigned char *s,
                 const unsigned char *t, int n, int *a, int *b)
{
    *a = u->lo < w->lo ? u->lo : w->lo;
    *b = u->hi > w->hi ? u->hi : w->hi;
    if (s[0] != t[0])
        *a = 0;
    if (s[n - 1] != t[n - 1])
        *b = n - 1;
}

/* The voxels where sign rows s, t (rows u, w) differ. */
static uint32_t differ(const fe_row *u, const fe_row *w, const unsigned char *s,
                       const unsigned char *t, int n)
{
    int a, b;
    span(u, w, s, t, n, &a, &b);
    return a <= b ? count_differ(s + a, t + a, b - a + 1) : 0;
}

/* The cells [*lo, *hi) of the row of cells on voxel rows r[0..3] (j, k), (j + 1, k),
 * (j, k + 1), (j + 1, k + 1) that may cross the isovalue: the union of the rows' trims,
 * to the grid's ends where the four rows differ there (they are constant beyond). */
static void trim(const fe_job *jb, const size_t r[4], const unsigned char *s[4], int *lo,
                 int *hi)
{
    int q, a = jb->nx, b = -1, e = jb->nx - 1;
    for (q = 0; q < 4; q++) {
        const fe_row *w = &jb->row[r[q]];
        a = a < w->lo ? a : w->lo;
        b = b > w->hi ? b : w->hi;
    }
    if (s[0][0] != s[1][0] || s[0][0] != s[2][0] || s[0][0] != s[3][0])
        a = 0;
    if (s[0][e] != s[1][e] || s[0][e] != s[2][e] || s[0][e] != s[3][e])
        b = e;
    *lo = a;
    *hi = b;
}

/* The cell's values minus iso, corner c = x + 2y + 4z (ut__voxel's, one switch a cell). */
static void cell_values(const fe_job *jb, int i, int j, int k, double f[8])
{
    size_t sy = (size_t)jb->nx, sz = sy * (size_t)jb->ny;
    size_t o = (size_t)i + sy * (size_t)j + sz * (size_t)k, at[8];
    int c;
    at[0] = o;
    at[2] = o + sy;
    at[4] = o + sz;
    at[6] = at[4] + sy;
    for (c = 0; c < 8; c += 2)
        at[c + 1] = at[c] + 1;
    switch (jb->v->type) {
#define VALUES_CASE(E, T, S)                                                              \
    case E:                                                                               \
        for (c = 0; c < 8; c++)                                                           \
            f[c] = (double)((const T *)jb->v->data)[at[c]] - jb->iso;                     \
        return;
    UT__VOXEL_TYPES(VALUES_CASE)
#undef VALUES_CASE
    case UT_VOXEL_DEFAULT: break;
    }
    for (c = 0; c < 8; c++)
        f[c] = ut__voxel(jb->v, at[c]) - jb->iso;
}

/* The voxel rows of the row of cells (j, k) and their signs. */
static void cell_rows(const fe_job *jb, int j, size_t k, size_t r[4], const unsigned char *s[4])
{
    int q;
    r[0] = (size_t)j + (size_t)jb->ny * k;
    r[1] = r[0] + 1;
    r[2] = r[0] + (size_t)jb->ny;
    r[3] = r[2] + 1;
    for (q = 0; q < 4; q++)
        s[q] = jb->sign + r[q] * (size_t)jb->nx;
}

#if !defined(__SSE2__) || defined(UT_NO_SIMD)
/* The signs of voxel i of sign rows s as bits 0..3 (the plain C twins'). */
static int column(const unsigned char *s[4], int i)
{
    return s[0][i] | s[1][i] << 1 | s[2][i] << 2 | s[3][i] << 3;
}
#endif

/* The codes (low column << 4 | high column) of the 16 cells from i of the row of cells on
 * sign rows s into code (the reads past the row stay in the sign block: FE_PAD). */
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
/* The low and high columns (column()) of the 16 cells from i of sign rows s. */
static inline void columns16(const unsigned char *s[4], int i, __m128i *l, __m128i *h)
{
    int q;
    *l = *h = _mm_setzero_si128();
    for (q = 3; q >= 0; q--) {                 /* row q's sign as bit q */
        *l = _mm_add_epi8(_mm_add_epi8(*l, *l),
                          _mm_loadu_si128((const __m128i *)(const void *)(s[q] + i)));
        *h = _mm_add_epi8(_mm_add_epi8(*h, *h),
                          _mm_loadu_si128((const __m128i *)(const void *)(s[q] + i + 1)));
    }
}
#endif

static void cell_codes(const unsigned char *s[4], int i, unsigned char code[16])
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128i l, h;
    columns16(s, i, &l, &h);
    _mm_storeu_si128((__m128i *)(void *)code, _mm_or_si128(_mm_slli_epi16(l, 4), h));
#else
    int q;
    for (q = 0; q < 16; q++)
        code[q] = (unsigned char)(column(s, i + q) << 4 | column(s, i + q + 1));
#endif
}

/* The cell walk of jb's volume and table with the cell edges' vertex ids from ids, counting
 * (the caller sets the arrays to fill). */
static void walker(const fe_job *jb, const uint32_t *ids, ut__mc *m)
{
    memset(m, 0, sizeof *m);
    m->v = jb->v;
    m->iso = jb->iso;
    m->edges = jb->edges;
    m->lorensen = jb->lorensen;
    m->trilinear_n = jb->trilinear_n;
    m->face_table = true;
    m->ids = ids;
}

/* Pass 2 on layer k: per row its crossed y and z edges, the triangles of its cells of the
 * one-loop table and the cells that take the walk (counted, not yet walked). */
static void pass_count(void *user, size_t k, int worker)
{
    const fe_job *jb = user;
    int j, i, lo, hi, nx = jb->nx;
    (void)worker;
    for (j = 0; j < jb->ny; j++) {
        size_t r[4], nt = 0;
        const unsigned char *s[4];
        fe_row *w = &jb->row[(size_t)j + (size_t)jb->ny * k];
        const unsigned char *s0 = jb->sign + (size_t)nx * ((size_t)j + (size_t)jb->ny * k);
        uint32_t nw = 0;
        w->cy = w->cz = w->ce = w->nw = 0;
        w->nt = 0;
        w->wlo = nx;
        w->whi = -1;
        if (j + 1 < jb->ny)
            w->cy = differ(w, w + 1, s0, s0 + nx, nx);
        if ((int)k + 1 < jb->nz)
            w->cz = differ(w, w + jb->ny, s0, s0 + (size_t)nx * (size_t)jb->ny, nx);
        if (j + 1 >= jb->ny || (int)k + 1 >= jb->nz)
            continue;
        cell_rows(jb, j, k, r, s);
        trim(jb, r, s, &lo, &hi);
        w->clo = lo;                               /* for pass 4 */
        w->chi = hi;
        for (i = lo; i < hi; i += 16) {            /* 16 cells at a time */
            unsigned char code[16];
            int q, e = hi - i < 16 ? hi - i : 16;
            cell_codes(s, i, code);
            for (q = 0; q < e; q++) {
                unsigned u = jb->info[code[q]];
                nt += u & 127;                     /* 0 for cells that cross nothing */
                if (!(u & 128))
                    continue;
                w->wlo = nw++ ? w->wlo : i + q;
                w->whi = i + q;
            }
        }
        w->nt = nt;
        w->nw = nw;
    }
}

/* Pass 2 continued on layer k: the walked cells of each row, counting (their triangles and
 * extra vertices), what the walk learns of each kept for pass 4: from the configuration
 * table (mc_config.c) and the interior test, or (the general path) by the walk itself. */
static void pass_learn(void *user, size_t k, int worker)
{
    const fe_job *jb = user;
    int j, i, n, q;
    uint32_t ids[12] = { 0 }, *cells = jb->cells + (size_t)worker * (size_t)jb->nx;
    const uint16_t *first;
    const ut__mc_config *cf = ut__mc_config_table(&first);
    ut__mc m;
    walker(jb, ids, &m);                       /* once a layer: the rows reset the counts */
    for (j = 0; j + 1 < jb->ny; j++) {
        size_t r[4];
        const unsigned char *s[4];
        fe_row *w = &jb->row[(size_t)j + (size_t)jb->ny * k];
        ut__mc_walk *rec = jb->walks + w->w0;
        unsigned char *cnt = jb->counts[w->w0];
        if (!w->nw)
            continue;
        cell_rows(jb, j, k, r, s);
        m.n_v = m.n_t = 0;
        for (n = 0, i = w->wlo; i <= w->whi; i += 16) {
            unsigned char code[16];
            int e = w->whi - i < 15 ? w->whi - i + 1 : 16;
            cell_codes(s, i, code);
            for (q = 0; q < e; q++) {                     /* every cell written, the count */
                cells[n] = (uint32_t)(i + q) << 8 | jb->case_of[code[q]];
                n += jb->info[code[q]] >> 7;              /* moving past the walked ones */
            }
        }
        for (q = 0; q < n; q++) {
            int c = (int)(cells[q] & 255);
            size_t t0 = m.n_t, v0 = m.n_v;
            double f[8];
            i = (int)(cells[q] >> 8);
            cell_values(jb, i, j, (int)k, f);
            if (jb->general) {
                ut__mc_cell_learn(&m, f, i, j, (int)k, jb->flip, rec);
            } else {         /* counted by the table, or with a tube by replaying it */
                const ut__mc_config *e = ut__mc_cell_config(cf, first, c, f, jb->lorensen, rec);
                if (rec->tube[0] < 0) {
                    m.n_t += e->n_t[jb->lorensen];
                    m.n_v += e->n_v[jb->lorensen];
                } else {
                    ut__mc_cell_replay(&m, rec, i, j, (int)k, jb->flip);     /* m.pos NULL */
                }
            }
            cnt[0] = (unsigned char)(m.n_t - t0);
            cnt[1] = (unsigned char)(m.n_v - v0);
            rec++;
            cnt += 2;
        }
        w->nt += m.n_t;
        w->ce = (uint32_t)m.n_v;
    }
}

/* The vertex of the grid edge from voxel (i, j, k) (offset o) along axis into slot n. */
static void edge_vertex(const fe_job *jb, size_t n, int i, int j, int k, int axis, size_t o,
                        size_t step)
{
    const ut__volume *v = jb->v;
    double fa = ut__voxel(v, o) - jb->iso, fb = ut__voxel(v, o + step) - jb->iso;
    ut__mc_edge_vertex(v, jb->trilinear_n, i, j, k, axis, fa, fb, &jb->pos[n], &jb->nrm[n]);
}

/* A difference along one axis at a voxel (index i of n, stride s) as c (v[o + up] -
 * v[o - down]): mc_normal.c's diff, 0.5 (v[o + s] - v[o - s]) inside, v[o + s] - v[o] and
 * v[o] - v[o - s] (times 1, exact) at the ends, 0 (0 times 0) on an axis of one voxel. */
typedef struct fe_diff { double c; size_t up, down; } fe_diff;

static inline fe_diff diff_of(int i, int n, size_t s)
{
    fe_diff d;
    d.c = i > 0 && i + 1 < n ? 0.5 : n < 2 ? 0 : 1;
    d.up = i + 1 < n ? s : 0;
    d.down = i > 0 && n >= 2 ? s : 0;
    return d;
}

/* Vertex n at index point (x, y, z), parameter t along its grid edge, whose voxels have the
 * gradients ga, gb: ut__mc_edge_vertex's position, and its normal; with voxel normals the
 * normal's world gradient into *gw instead, made unit later (ut__mc_unit, batch_normals). */
UT_INL_HOT void put_vertex(const fe_job *jb, size_t n, double x, double y, double z,
                              double t, ut_vec3d ga, ut_vec3d gb, ut_vec3d *gw)
{
    const ut__volume *v = jb->v;
    const double (*a)[4] = v->i2w.m;
    ut_vec3f *pos = &jb->pos[n];
    if (jb->diagonal) {          /* the terms +0.0 * (x, y or z >= +0) are +0.0: in order, */
        pos->x = (float)((a[0][0] * x + 0.0) + a[0][3]);     /* adding them is adding +0.0 */
        pos->y = (float)((0.0 + a[1][1] * y) + a[1][3]);
        pos->z = (float)((0.0 + a[2][2] * z) + a[2][3]);
    } else if (jb->affine) {     /* w = 0 x + 0 y + 0 z + 1 = 1: ut__m4_point divides by none */
        pos->x = (float)(a[0][0] * x + a[0][1] * y + a[0][2] * z + a[0][3]);
        pos->y = (float)(a[1][0] * x + a[1][1] * y + a[1][2] * z + a[1][3]);
        pos->z = (float)(a[2][0] * x + a[2][1] * y + a[2][2] * z + a[2][3]);
    } else {
        ut_vec3d p = ut__m4_point(&v->i2w, ut_v3d(x, y, z));
        pos->x = (float)p.x;
        pos->y = (float)p.y;
        pos->z = (float)p.z;
    }
    if (jb->trilinear_n) {
        double q[3];
        q[0] = x;
        q[1] = y;
        q[2] = z;
        jb->nrm[n] = ut__mc_normal(v, q);
    } else {
        *gw = ut__mc_world_gradient(v, ga.x + t * (gb.x - ga.x), ga.y + t * (gb.y - ga.y),
                                    ga.z + t * (gb.z - ga.z));
    }
}

/* The normals of vertices n .. n + nb - 1 from their world gradients gw (put_vertex), when
 * the normals are the voxels' (else put_vertex wrote them). */
#define FE_BATCH 64
static void batch_normals(const fe_job *jb, size_t n, const ut_vec3d *gw, int nb)
{
    int q;
    if (!jb->trilinear_n)
        for (q = 0; q < nb; q++)
            jb->nrm[n + (size_t)q] = ut__mc_unit(gw[q]);
}

/* The voxels i in [a, b] of sign row s where the row step on differs into c; their number.
 * SSE2: 16 voxels compared at a time, the differing ones taken from the mask (the sign
 * block's FE_PAD bytes cover the reads past the grid's last row); plain C: branch-free,
 * every voxel written, the count moving past the crossing ones. */
static int crossings(const unsigned char *s, size_t step, int a, int b, uint32_t *c)
{
    int i, n = 0;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    for (i = a; i <= b; i += 16) {
        __m128i u = _mm_loadu_si128((const __m128i *)(const void *)(s + i));
        __m128i w = _mm_loadu_si128((const __m128i *)(const void *)(s + i + step));
        unsigned m = ~(unsigned)_mm_movemask_epi8(_mm_cmpeq_epi8(u, w)) & 0xffffu;
        if (b - i < 15)
            m &= (2u << (b - i)) - 1;
        for (; m; m &= m - 1)
            c[n++] = (uint32_t)(i + ut__lowest_bit(m));
    }
#else
    for (i = a; i <= b; i++) {
        c[n] = (uint32_t)i;
        n += s[i] != s[i + step];
    }
#endif
    return n;
}

#define UT_VOXEL_TMPL "mc_fe_tmpl.h"
#include "voxel_each.h"

/* Pass 4, the edge vertices of layer k's voxel rows: one body per voxel type. */
static void pass_vertices(void *user, size_t k, int worker)
{
    const fe_job *jb = user;
    int j, i, nx = jb->nx;
    size_t sy = (size_t)nx, sz = sy * (size_t)jb->ny;
    switch (jb->v->type) {
#define LAYER_CASE(E, T, S)                                                               \
    case E: layer_##S(jb, (int)k, jb->cells + (size_t)worker * (size_t)nx); return;
    UT__VOXEL_TYPES(LAYER_CASE)
#undef LAYER_CASE
    case UT_VOXEL_DEFAULT: break;          /* below: through ut__voxel */
    }
    for (j = 0; j < jb->ny; j++) {
        size_t r = (size_t)j + (size_t)jb->ny * k, base = r * sy, n = jb->row[r].v0;
        const unsigned char *s = jb->sign + base;
        const fe_row *w = &jb->row[r];
        int a = 0, b = -1;
        for (i = w->lo; i < w->hi; i++)
            if (s[i] != s[i + 1])
                edge_vertex(jb, n++, i, j, (int)k, 0, base + (size_t)i, 1);
        if (w->cy)
            span(w, w + 1, s, s + sy, nx, &a, &b);
        for (i = a; w->cy && i <= b; i++)
            if (s[i] != s[i + sy])
                edge_vertex(jb, n++, i, j, (int)k, 1, base + (size_t)i, sy);
        if (w->cz)
            span(w, w + jb->ny, s, s + sz, nx, &a, &b);
        for (i = a; w->cz && i <= b; i++)
            if (s[i] != s[i + sz])
                edge_vertex(jb, n++, i, j, (int)k, 2, base + (size_t)i, sz);
    }
}

/* The cells [lo, hi) of the row of cells on sign rows s that cross the isovalue (their 8
 * corners not all on one side) into c, as i << 8 | low column << 4 | high column; their
 * number.  Branch-free: every cell is written, the count moves past the crossing ones. */
static int crossing_cells(const unsigned char *s[4], int lo, int hi, uint32_t *c)
{
    int i, n = 0;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128i zero = _mm_setzero_si128(), all = _mm_set1_epi8(15);
    for (i = lo; i < hi; i += 16) {            /* 16 cells: their columns at i and i + 1 */
        __m128i l, h, x, y;
        unsigned char code[16];
        unsigned m;
        int q;
        columns16(s, i, &l, &h);
        x = _mm_or_si128(l, h);
        y = _mm_and_si128(l, h);
        m = (unsigned)_mm_movemask_epi8(_mm_or_si128(_mm_cmpeq_epi8(x, zero),
                                                      _mm_cmpeq_epi8(y, all)));
        m = ~m & 0xffffu;
        if (hi - i < 16)
            m &= (1u << (hi - i)) - 1;
        _mm_storeu_si128((__m128i *)(void *)code,
                         _mm_or_si128(_mm_slli_epi16(l, 4), h));   /* no carry across bytes */
        for (; m; m &= m - 1) {
            q = ut__lowest_bit(m);
            c[n++] = (uint32_t)(i + q) << 8 | code[q];
        }
    }
#else
    int cl = column(s, lo), ch;
    for (i = lo; i < hi; i++, cl = ch) {
        ch = column(s, i + 1);
        c[n] = (uint32_t)i << 8 | (uint32_t)(cl << 4 | ch);
        n += (cl | ch) != 0 && (cl & ch) != 15;
    }
#endif
    return n;
}

/* The running vertex ids of pass 4 along a row of cells: the next x edge of voxel rows
 * 0..3, and the y edges at voxel i of rows 0 and 2 and the z edges at voxel i of rows 0 and
 * 1 (ids_cell: a cell's 12 cell-edge ids, then past the edges it crosses).  SSE2: the three
 * groups of four as vectors, a cell's offsets and steps from tables of its columns; plain C:
 * one by one. */
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
typedef struct fe_ids {
    __m128i x, y, z;                 /* x0..x3; y0, y0, y1, y1; z0, z0, z1, z1 */
} fe_ids;
/* per low column cl: its y edges crossed (a: row 0, b: row 2) and z edges (c: row 0, e:
 * row 1): the second id of each pair is one on (yo, zo); the pairs move on (ys, zs) */
#define FE_A(cl) (((cl) ^ (cl) >> 1) & 1)
#define FE_B(cl) (((cl) >> 2 ^ (cl) >> 3) & 1)
#define FE_C(cl) (((cl) ^ (cl) >> 2) & 1)
#define FE_E(cl) (((cl) >> 1 ^ (cl) >> 3) & 1)
#define FE_16(X) X(0), X(1), X(2), X(3), X(4), X(5), X(6), X(7), X(8), X(9), X(10), X(11),   \
                 X(12), X(13), X(14), X(15)
#define FE_YO(cl) { 0, FE_A(cl), 0, FE_B(cl) }
#define FE_YS(cl) { FE_A(cl), FE_A(cl), FE_B(cl), FE_B(cl) }
#define FE_ZO(cl) { 0, FE_C(cl), 0, FE_E(cl) }
#define FE_ZS(cl) { FE_C(cl), FE_C(cl), FE_E(cl), FE_E(cl) }
#define FE_DX(d)  { (d) & 1, (d) >> 1 & 1, (d) >> 2 & 1, (d) >> 3 & 1 }
static const uint32_t fe_yo[16][4] = { FE_16(FE_YO) }, fe_ys[16][4] = { FE_16(FE_YS) };
static const uint32_t fe_zo[16][4] = { FE_16(FE_ZO) }, fe_zs[16][4] = { FE_16(FE_ZS) };
static const uint32_t fe_dx[16][4] = { FE_16(FE_DX) };

static inline __m128i fe_row4(const uint32_t *p)
{
    return _mm_loadu_si128((const __m128i *)(const void *)p);
}

static inline void ids_start(fe_ids *c, uint32_t x0, uint32_t x1, uint32_t x2, uint32_t x3,
                             uint32_t y0, uint32_t y1, uint32_t z0, uint32_t z1)
{
    c->x = _mm_setr_epi32((int)x0, (int)x1, (int)x2, (int)x3);
    c->y = _mm_setr_epi32((int)y0, (int)y0, (int)y1, (int)y1);
    c->z = _mm_setr_epi32((int)z0, (int)z0, (int)z1, (int)z1);
}

/* The ids of the cell of columns cl (low) and ch into ids, then past its crossed edges. */
static inline void ids_cell(fe_ids *c, int cl, int ch, uint32_t ids[12])
{
    _mm_storeu_si128((__m128i *)(void *)ids, c->x);
    _mm_storeu_si128((__m128i *)(void *)(ids + 4), _mm_add_epi32(c->y, fe_row4(fe_yo[cl])));
    _mm_storeu_si128((__m128i *)(void *)(ids + 8), _mm_add_epi32(c->z, fe_row4(fe_zo[cl])));
    c->x = _mm_add_epi32(c->x, fe_row4(fe_dx[cl ^ ch]));
    c->y = _mm_add_epi32(c->y, fe_row4(fe_ys[cl]));
    c->z = _mm_add_epi32(c->z, fe_row4(fe_zs[cl]));
}
#else
typedef struct fe_ids {
    uint32_t x0, x1, x2, x3, y0, y1, z0, z1;
} fe_ids;

static inline void ids_start(fe_ids *c, uint32_t x0, uint32_t x1, uint32_t x2, uint32_t x3,
                             uint32_t y0, uint32_t y1, uint32_t z0, uint32_t z1)
{
    c->x0 = x0;
    c->x1 = x1;
    c->x2 = x2;
    c->x3 = x3;
    c->y0 = y0;
    c->y1 = y1;
    c->z0 = z0;
    c->z1 = z1;
}

static inline void ids_cell(fe_ids *c, int cl, int ch, uint32_t ids[12])
{
    int d = cl ^ ch;
    ids[0] = c->x0;
    ids[1] = c->x1;
    ids[2] = c->x2;
    ids[3] = c->x3;
    ids[4] = c->y0;
    ids[5] = c->y0 += (uint32_t)((cl ^ cl >> 1) & 1);
    ids[6] = c->y1;
    ids[7] = c->y1 += (uint32_t)((cl >> 2 ^ cl >> 3) & 1);
    ids[8] = c->z0;
    ids[9] = c->z0 += (uint32_t)((cl ^ cl >> 2) & 1);
    ids[10] = c->z1;
    ids[11] = c->z1 += (uint32_t)((cl >> 1 ^ cl >> 3) & 1);
    c->x0 += (uint32_t)(d & 1);                  /* the crossed x edges */
    c->x1 += (uint32_t)(d >> 1 & 1);
    c->x2 += (uint32_t)(d >> 2 & 1);
    c->x3 += (uint32_t)(d >> 3 & 1);
}
#endif

/* Pass 4, the triangles (and extra vertices) of layer k's rows of cells.  Cell edge e's
 * vertex: x edges 0..3 on voxel rows 0..3, y edges 4, 5 (voxels i, i + 1) on row 0 and
 * 6, 7 on row 2, z edges 8, 9 on row 0 and 10, 11 on row 1.  Along the row, the ids of
 * the next x edge of each voxel row (x0..x3) and of the y and z edges at voxel i (y0, y1,
 * z0, z1) move past the edges a crossing cell crosses; a cell that crosses nothing has
 * none crossed at its corners, so it is passed over. */
static void pass_triangles(void *user, size_t k, int worker)
{
    const fe_job *jb = user;
    int j, lo, hi, t, q, n;
    uint32_t *cells = jb->cells + (size_t)worker * (size_t)jb->nx, ids[12];
    fe_defer *defer = jb->defer + (size_t)worker * (size_t)jb->nx;
    uint32_t *const tri = jb->tri, *const tri_n = jb->tri_n;
    const ut__mc_case *const cases = jb->edges->cases;
    const int o1 = jb->flip, o2 = !jb->flip;   /* a fan's triangle t: corners 0, t + o1, t + o2 */
    size_t nt, nv, t0;
    ut__mc m;
    walker(jb, NULL, &m);                      /* once a layer: the rows set the counts */
    m.pos = jb->pos;
    m.nrm = jb->nrm;
    m.tri = tri;
    for (j = 0; j + 1 < jb->ny; j++) {
        size_t r[4];
        const unsigned char *s[4];
        uint32_t x0, x2, y0;
        size_t w0 = jb->row[(size_t)j + (size_t)jb->ny * k].w0;
        const unsigned char *cnt = jb->counts[w0];
        int nd = 0;
        fe_ids run;
        cell_rows(jb, j, k, r, s);
        lo = jb->row[r[0]].clo;                /* trim's, from pass 2 */
        hi = jb->row[r[0]].chi;
        if (lo >= hi)
            continue;
        n = crossing_cells(s, lo, hi, cells);
        x0 = (uint32_t)jb->row[r[0]].v0;
        x2 = (uint32_t)jb->row[r[2]].v0;
        y0 = x0 + jb->row[r[0]].cx;
        ids_start(&run, x0, (uint32_t)jb->row[r[1]].v0, x2, (uint32_t)jb->row[r[3]].v0, y0,
                  x2 + jb->row[r[2]].cx, y0 + jb->row[r[0]].cy,
                  (uint32_t)jb->row[r[1]].v0 + jb->row[r[1]].cx + jb->row[r[1]].cy);
        nv = (size_t)y0 + jb->row[r[0]].cy + jb->row[r[0]].cz;
        nt = jb->row[r[0]].t0;
        for (q = 0; q < n; q++) {
            int i = (int)(cells[q] >> 8), c = jb->case_of[cells[q] & 255];
            const ut__mc_case *cs = &cases[c];
            ids_cell(&run, (int)(cells[q] >> 4 & 15), (int)(cells[q] & 15), ids);
            if (!(jb->info[cells[q] & 255] & 128)) {
                uint32_t *tr = tri + 3 * nt, a = ids[cs->e[0]];
                for (t = 1; t + 1 < cs->n; t++, tr += 3) {
                    tr[0] = a;
                    tr[1] = ids[cs->e[t + o1]];
                    tr[2] = ids[cs->e[t + o2]];
                }
                nt += (size_t)(cs->n - 2);
            } else {                           /* made after the row (below) */
                fe_defer *dd = defer + nd++;
                dd->t = nt;
                dd->v = nv;
                dd->i = i;
                memcpy(dd->ids, ids, sizeof ids);
                nt += cnt[0];
                nv += cnt[1];
                cnt += 2;
            }
        }
        for (q = 0; q < nd; q++) {             /* the walked cells into their places */
            const fe_defer *dd = defer + q;
            m.ids = dd->ids;
            m.n_t = dd->t;
            m.n_v = dd->v;
            ut__mc_cell_replay(&m, jb->walks + w0 + (size_t)q, dd->i, j, (int)k, jb->flip);
        }
        t0 = jb->row[r[0]].t0;                 /* the normal indices: the same */
        memcpy(tri_n + 3 * t0, tri + 3 * t0, 3 * (nt - t0) * sizeof *tri);
    }
}

/* The kept block of tag, at least bytes long, or where no slot is left one of the call's
 * own (*own set: the caller frees it); NULL when memory runs out. */
static void *scratch(ut_context *ctx, const ut__keep_tag *tag, size_t bytes, bool *own)
{
    void *p = ut__keep_arena(ctx, tag, bytes);
    *own = false;
    if (!p && (p = ut__alloc_array(ctx, bytes ? bytes : 1, 1)) != NULL)
        *own = true;
    return p;
}

/* The walked cells' records (each row's first), then pass_learn. */
static ut_status learn(ut_context *ctx, fe_job *jb, int threads)
{
    size_t n = 0, r, n_rows = (size_t)jb->ny * (size_t)jb->nz;
    for (r = 0; r < n_rows; r++) {
        jb->row[r].w0 = n;
        n += jb->row[r].nw;
    }
    if (!n)
        return UT_OK;
    if (!(jb->walks = scratch(ctx, &keep_walks, n * (sizeof *jb->walks + sizeof *jb->counts),
                              &jb->own_walks)))
        return ut__nomem(ctx, "the isosurface's walked cells");
    jb->counts = (unsigned char (*)[2])(void *)(jb->walks + n);
    return ut__parallel_for(ctx, threads, (size_t)jb->nz - 1, pass_learn, jb);
}

/* Passes 3 and 4 and the mesh, on jb's counted rows. */
static ut_status fill(ut_context *ctx, fe_job *jb, int threads, ut_mesh **out)
{
    size_t nv = 0, nt = 0, r, n_rows = (size_t)jb->ny * (size_t)jb->nz;
    ut_status st = UT_OK;
    for (r = 0; r < n_rows; r++) {
        fe_row *w = &jb->row[r];
        w->v0 = nv;
        w->t0 = nt;
        nv += (size_t)w->cx + w->cy + w->cz + w->ce;
        nt += w->nt;
    }
    if (nv >= UT_NO_INDEX)
        return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_isosurface: %lu vertices, more than a "
                        "mesh holds", (unsigned long)nv);
    jb->pos = ut__alloc_array(ctx, nv ? nv : 1, sizeof *jb->pos);
    jb->nrm = ut__alloc_array(ctx, nv ? nv : 1, sizeof *jb->nrm);
    jb->tri = ut__alloc_array(ctx, nt ? 3 * nt : 1, sizeof *jb->tri);
    jb->tri_n = ut__alloc_array(ctx, nt ? 3 * nt : 1, sizeof *jb->tri_n);
    if (!jb->pos || !jb->nrm || !jb->tri || !jb->tri_n)
        st = ut__nomem(ctx, "the isosurface");
    if (st == UT_OK && nv)
        st = ut__parallel_for(ctx, threads, (size_t)jb->nz, pass_vertices, jb);
    if (st == UT_OK && nt)
        st = ut__parallel_for(ctx, threads, (size_t)jb->nz - 1, pass_triangles, jb);
    if (st == UT_OK) {
        st = ut__mc_mesh(ctx, jb->pos, jb->nrm, jb->tri, jb->tri_n, nv, nt, out);
        jb->pos = jb->nrm = NULL;
        jb->tri = jb->tri_n = NULL;
    }
    ut__free(ctx, jb->pos);
    ut__free(ctx, jb->nrm);
    ut__free(ctx, jb->tri);
    ut__free(ctx, jb->tri_n);
    return st;
}

/* Flying edges on v (the file's comment). */
static ut_status flying(ut_context *ctx, const ut__volume *v, double iso, bool lorensen,
                        bool trilinear_n, bool general, ut_mesh **out)
{
    fe_job jb;
    ut_status st = UT_OK;
    size_t rows, cells;
    int c, threads = ut_context_threads(ctx);
    bool own_row = false;
    memset(&jb, 0, sizeof jb);
    jb.v = v;
    jb.iso = iso;
    jb.lorensen = lorensen;
    jb.trilinear_n = trilinear_n;
    jb.general = general;
    jb.nx = v->n[0];
    jb.ny = v->n[1];
    jb.nz = v->n[2];
    /* the loops wind with their right-hand normals toward higher values in index space:
     * turned around, unless a mirroring index-to-world transform turns them already */
    jb.flip = ut__mc_keeps_hand(v);
    jb.th_f = (float)iso;            /* round to nearest, then down where it went up */
    if ((double)jb.th_f > iso)
        jb.th_f = nextafterf(jb.th_f, -INFINITY);
    jb.th_i = floor(iso) > 0x1p40 ? (int64_t)1 << 40 : floor(iso) < -0x1p40
              ? -((int64_t)1 << 40) : (int64_t)floor(iso);
    jb.affine = v->i2w.m[3][0] == 0 && v->i2w.m[3][1] == 0 && v->i2w.m[3][2] == 0 &&
                v->i2w.m[3][3] == 1;
    jb.diagonal = jb.affine;
    for (c = 0; c < 9; c++)          /* bit for bit +0.0 (not -0.0) off the diagonal */
        if (c % 4 && (v->i2w.m[c / 3][c % 3] != 0 || signbit(v->i2w.m[c / 3][c % 3])))
            jb.diagonal = false;
    if (jb.nx < 2 || jb.ny < 2 || jb.nz < 2)      /* no cells */
        return ut__mc_mesh(ctx, NULL, NULL, NULL, NULL, 0, 0, out);
    threads = threads < 1 ? 1 : threads > jb.nz ? jb.nz : threads;
    if ((double)jb.nx * jb.ny * jb.nz < FE_SMALL)
        threads = 1;
    jb.edges = ut__mc_table();
    for (c = 0; c < 256; c++) {                  /* c: low column << 4 | high column */
        int e = jb.edges->spread[c >> 4] | jb.edges->spread[c & 15] << 1;
        int n = jb.edges->cases[e].n;
        bool crosses = e != 0 && e != 255, walk = crosses && (!n || general);
        jb.case_of[c] = (unsigned char)e;
        jb.info[c] = (unsigned char)((crosses && n && !general ? n - 2 : 0) | walk << 7);
    }
    rows = (size_t)jb.ny * (size_t)jb.nz;
    cells = (size_t)threads * (size_t)jb.nx;
    jb.row = scratch(ctx, &keep_signs, rows * sizeof *jb.row + cells * sizeof *jb.defer +
                     cells * sizeof *jb.cells + rows * (size_t)jb.nx + FE_PAD, &own_row);
    if (!jb.row) {
        st = ut__nomem(ctx, "the isosurface's signs");
    } else {
        jb.defer = (fe_defer *)(void *)(jb.row + rows);
        jb.cells = (uint32_t *)(void *)(jb.defer + cells);
        jb.sign = (unsigned char *)(jb.cells + cells);
        memset(jb.sign + rows * (size_t)jb.nx, 0, FE_PAD);
    }
    if (st == UT_OK)
        st = ut__parallel_for(ctx, threads, (size_t)jb.nz, ut__fe_pass_signs, &jb);
    if (st == UT_OK)
        st = ut__parallel_for(ctx, threads, (size_t)jb.nz, pass_count, &jb);
    if (st == UT_OK)
        st = learn(ctx, &jb, threads);
    if (st == UT_OK)
        st = fill(ctx, &jb, threads, out);
    if (own_row)
        ut__free(ctx, jb.row);
    if (jb.own_walks)
        ut__free(ctx, jb.walks);
    ut__keep_trim(ctx);              /* the kept blocks stay unless they are huge */
    return st;
}

ut_status ut_scene_isosurface(ut_context *ctx, const ut_scene *sc, size_t volume, double iso,
                              ut_mesh **out)
{
    return ut_scene_isosurface_opts(ctx, sc, volume, iso, NULL, out);
}

ut_status ut_scene_isosurface_opts(ut_context *ctx, const ut_scene *sc, size_t volume,
                                   double iso, const ut_isosurface_opts *opts, ut_mesh **out)
{
    return ut__isosurface(ctx, sc, volume, iso, opts, UT__MC_FAST, out);
}

ut_status ut__isosurface(ut_context *ctx, const ut_scene *sc, size_t volume, double iso,
                         const ut_isosurface_opts *opts, int path, ut_mesh **out)
{
    bool lorensen, tri_n;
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
    if (opts && (opts->table < UT_MC_DEFAULT || opts->table > UT_MC_LORENSEN))
        return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_isosurface: table %d is not a "
                        "ut_mc_table", (int)opts->table);
    if (opts && (opts->normals < UT_MC_NORMALS_DEFAULT ||
                 opts->normals > UT_MC_NORMALS_TRILINEAR))
        return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_isosurface: normals %d is not a "
                        "ut_mc_normals", (int)opts->normals);
    lorensen = opts && opts->table == UT_MC_LORENSEN;
    tri_n = opts && opts->normals == UT_MC_NORMALS_TRILINEAR;
    if (path == UT__MC_CHUNKED)
        return ut__mc_chunked(ctx, sc->volumes[volume], iso, lorensen, tri_n, out);
    return flying(ctx, sc->volumes[volume], iso, lorensen, tri_n, path == UT__MC_GENERAL,
                  out);
}
