/* src/volume/mc_chunked.c: the chunked slab walk of marching cubes, the tests' reference
 * driver (mcubes.c's comment): chunks of 8 slabs on the worker pool in two passes (count,
 * then fill the arrays the count sized: workers never allocate), each slab's cells in order
 * with per-layer edge slots (a vertex made on a grid edge's first use), the chunks welded
 * in order by edge (mc_weld.c), so the mesh is the same, byte for byte, for any thread
 * count. */
#include "volume.h"
#include <string.h>

typedef ut__mc_case mc_case;
typedef ut__mc_edges mc_edges;
typedef ut__mc mc;

/* n voxels of type T from src into dst, minus iso. */
#define MC_LOAD(T)                                                                        \
    do {                                                                                  \
        const T *src_ = (const T *)v->data + base;                                        \
        for (q = 0; q < n; q++)                                                           \
            l[q] = (double)src_[q] - m->iso;                                              \
    } while (0)

/* Layer k of the volume minus the isovalue into l, and per voxel row of the layer its
 * kind into row: 1 all above, 2 none above, 0 mixed. */
static void load_layer(const mc *m, int k, double *l, unsigned char *row)
{
    const ut__volume *v = m->v;
    int nx = v->n[0], ny = v->n[1], i, j, above;
    size_t n = (size_t)nx * (size_t)ny, base = n * (size_t)k, q;
    switch (v->type) {
#define LOAD_CASE(E, T, S)                                                                \
    case E: MC_LOAD(T); break;
    UT__VOXEL_TYPES(LOAD_CASE)
#undef LOAD_CASE
    case UT_VOXEL_DEFAULT:
        for (q = 0; q < n; q++)
            l[q] = ut__voxel(v, base + q) - m->iso;
        break;
    }
    for (j = 0; j < ny; j++) {
        const double *r = l + (size_t)j * nx;
        for (above = 0, i = 0; i < nx; i++)
            above += r[i] > 0;
        row[j] = above == nx ? 1 : above == 0 ? 2 : 0;
    }
}
#undef MC_LOAD

/* The cells of slab k in order, from the layers in m->lv: a row of cells whose four voxel
 * rows are uniform of one kind, and a cell whose corners lie on one side, cross nothing. */
static void slab(mc *m, int k, const unsigned char *rb, const unsigned char *rt, bool flip)
{
    int nx = m->v->n[0], ny = m->v->n[1], i, j, lo, hi;
    double f[8];
    const mc_case *cs;
    m->row_lo = ny;
    m->row_hi = -1;
    for (j = 0; j + 1 < ny; j++) {
        const double *p0, *p1, *p2, *p3;
        if (rb[j] && rb[j] == rb[j + 1] && rb[j] == rt[j] && rb[j] == rt[j + 1])
            continue;
        p0 = m->lv[0] + (size_t)j * nx;
        p1 = p0 + nx;
        p2 = m->lv[1] + (size_t)j * nx;
        p3 = p2 + nx;
        /* the signs of the cell's low-x and high-x corner columns, carried along the row */
        lo = (p0[0] > 0) | (p1[0] > 0) << 1 | (p2[0] > 0) << 2 | (p3[0] > 0) << 3;
        for (i = 0; i + 1 < nx; i++, lo = hi) {
            hi = (p0[i + 1] > 0) | (p1[i + 1] > 0) << 1 | (p2[i + 1] > 0) << 2 |
                 (p3[i + 1] > 0) << 3;
            if ((lo == 0 && hi == 0) || (lo == 15 && hi == 15))
                continue;
            f[0] = p0[i];
            f[1] = p0[i + 1];
            f[2] = p1[i];
            f[3] = p1[i + 1];
            f[4] = p2[i];
            f[5] = p2[i + 1];
            f[6] = p3[i];
            f[7] = p3[i + 1];
            cs = &m->edges->cases[m->edges->spread[lo] | m->edges->spread[hi] << 1];
            if (cs->n)
                ut__mc_loop_cell(m, cs, f, i, j, k, flip);
            else
                ut__mc_cell(m, f, i, j, k, flip);
            m->row_lo = m->row_lo < j ? m->row_lo : j;
            m->row_hi = j;
        }
    }
}

/* Edge slot rows [lo, hi] of a layer of rows of nx slots back to none (-1). */
static void clear_rows(int32_t *s, int nx, const int r[2])
{
    if (r[0] <= r[1])
        memset(s + (size_t)r[0] * nx, 0xff, (size_t)(r[1] - r[0] + 1) * nx * sizeof *s);
}

#define CHUNK 8                  /* slabs a chunk: fixed, so the mesh is the same for any
                                    thread count */


typedef struct mc_job {
    const ut__volume *v;
    double            iso;
    bool              flip, fill, lorensen, trilinear_n;
    ut__mc_chunk         *ch;
    int32_t          *slots;          /* per worker: 5 layers of edge slots */
    double           *vals;           /* per worker: 2 layers of voxels minus iso */
    unsigned char    *rows;           /* per worker: 2 layers of voxel row kinds */
    mc_edges          edges;
    size_t            layer;
} mc_job;

static void chunk_task(void *user, size_t ci, int worker)
{
    const mc_job *jb = user;
    ut__mc_chunk *c = &jb->ch[ci];
    mc m;
    size_t layer = jb->layer;
    int k, nx = jb->v->n[0], ny = jb->v->n[1], db[2], dt[2];
    int32_t *t, *sl = jb->slots + (size_t)worker * 5 * layer;
    double *lv[2], *td;
    unsigned char *rw[2], *tr;
    lv[0] = jb->vals + (size_t)worker * 2 * layer;
    lv[1] = lv[0] + layer;
    rw[0] = jb->rows + (size_t)worker * 2 * ny;
    rw[1] = rw[0] + ny;
    memset(&m, 0, sizeof m);
    m.edges = &jb->edges;
    m.v = jb->v;
    m.iso = jb->iso;
    m.lorensen = jb->lorensen;
    m.trilinear_n = jb->trilinear_n;
    if (jb->fill) {
        m.pos = c->pos;
        m.nrm = c->nrm;
        m.tri = c->tri;
    }
    m.xe[0] = sl;
    m.xe[1] = sl + layer;
    m.ye[0] = sl + 2 * layer;
    m.ye[1] = sl + 3 * layer;
    m.ze = sl + 4 * layer;
    memset(sl, 0xff, 5 * layer * sizeof *sl);        /* every slot none */
    db[0] = dt[0] = ny;
    db[1] = dt[1] = -1;
    load_layer(&m, c->k0, lv[0], rw[0]);
    for (k = c->k0; k < c->k1; k++) {
        clear_rows(m.xe[1], nx, dt);
        clear_rows(m.ye[1], nx, dt);
        clear_rows(m.ze, nx, dt);
        load_layer(&m, k + 1, lv[1], rw[1]);
        m.lv[0] = lv[0];
        m.lv[1] = lv[1];
        slab(&m, k, rw[0], rw[1], jb->flip);
        if (m.row_lo <= m.row_hi) {      /* rows j and j + 1 of slots for each row j of cells */
            db[0] = db[0] < m.row_lo ? db[0] : m.row_lo;
            db[1] = db[1] > m.row_hi + 1 ? db[1] : m.row_hi + 1;
        }
        dt[0] = db[0];                   /* the bottom layer becomes the top one, cleared */
        dt[1] = db[1];
        db[0] = m.row_lo;
        db[1] = m.row_lo <= m.row_hi ? m.row_hi + 1 : -1;
        td = lv[0]; lv[0] = lv[1]; lv[1] = td;
        tr = rw[0]; rw[0] = rw[1]; rw[1] = tr;
        if (jb->fill && k == c->k0) {
            memcpy(c->bot[0], m.xe[0], layer * sizeof *m.xe[0]);
            memcpy(c->bot[1], m.ye[0], layer * sizeof *m.ye[0]);
        }
        t = m.xe[0]; m.xe[0] = m.xe[1]; m.xe[1] = t;
        t = m.ye[0]; m.ye[0] = m.ye[1]; m.ye[1] = t;
    }
    if (jb->fill) {
        memcpy(c->top[0], m.xe[0], layer * sizeof *m.xe[0]);
        memcpy(c->top[1], m.ye[0], layer * sizeof *m.ye[0]);
    }
    c->n_v = m.n_v;
    c->n_t = m.n_t;
}

/* Each chunk's arrays at the sizes the counting pass found, and its layer slots. */
static ut_status chunk_arrays(ut_context *ctx, ut__mc_chunk *c, size_t layer)
{
    int s;
    c->pos = ut__alloc_array(ctx, c->n_v ? c->n_v : 1, sizeof *c->pos);
    c->nrm = ut__alloc_array(ctx, c->n_v ? c->n_v : 1, sizeof *c->nrm);
    c->tri = ut__alloc_array(ctx, c->n_t ? 3 * c->n_t : 1, sizeof *c->tri);
    for (s = 0; s < 2; s++) {
        c->bot[s] = ut__alloc_array(ctx, layer, sizeof *c->bot[s]);
        c->top[s] = ut__alloc_array(ctx, layer, sizeof *c->top[s]);
    }
    if (!c->pos || !c->nrm || !c->tri || !c->bot[0] || !c->bot[1] || !c->top[0] || !c->top[1])
        return ut__nomem(ctx, "the isosurface's chunks");
    c->n_v = c->n_t = 0;
    return UT_OK;
}

ut_status ut__mc_chunked(ut_context *ctx, const ut__volume *v, double iso, bool lorensen,
                         bool trilinear_n, ut_mesh **out)
{
    mc_job jb;
    ut_status st = UT_OK;
    size_t n_ch = 0, c;
    int threads, s;
    memset(&jb, 0, sizeof jb);
    jb.lorensen = lorensen;
    jb.trilinear_n = trilinear_n;
    jb.v = v;
    jb.iso = iso;
    jb.layer = (size_t)jb.v->n[0] * (size_t)jb.v->n[1];
    ut__mc_tables(&jb.edges);
    jb.flip = ut__mc_keeps_hand(v);      /* mc_flying.c's ut__isosurface says why */
    n_ch = jb.v->n[2] > 1 ? (size_t)(jb.v->n[2] - 2) / CHUNK + 1 : 0;
    threads = ut_context_threads(ctx);
    threads = threads < 1 ? 1 : (size_t)threads > n_ch && n_ch ? (int)n_ch : threads;
    if (n_ch && (!(jb.ch = ut__calloc(ctx, n_ch, sizeof *jb.ch)) ||
                 !(jb.slots = ut__alloc_array(ctx, (size_t)threads * 5, jb.layer *
                                              sizeof *jb.slots)) ||
                 !(jb.vals = ut__alloc_array(ctx, (size_t)threads * 2, jb.layer *
                                             sizeof *jb.vals)) ||
                 !(jb.rows = ut__alloc_array(ctx, (size_t)threads * 2, (size_t)jb.v->n[1]))))
        st = ut__nomem(ctx, "the isosurface's edge slots");
    for (c = 0; st == UT_OK && c < n_ch; c++) {
        jb.ch[c].k0 = (int)c * CHUNK;
        jb.ch[c].k1 = jb.ch[c].k0 + CHUNK < jb.v->n[2] - 1 ? jb.ch[c].k0 + CHUNK
                                                           : jb.v->n[2] - 1;
    }
    if (st == UT_OK && n_ch)                        /* count, then fill */
        st = ut__parallel_for(ctx, threads, n_ch, chunk_task, &jb);
    for (c = 0; st == UT_OK && c < n_ch; c++)
        st = chunk_arrays(ctx, &jb.ch[c], jb.layer);
    jb.fill = true;
    if (st == UT_OK && n_ch)
        st = ut__parallel_for(ctx, threads, n_ch, chunk_task, &jb);
    if (st == UT_OK)
        st = ut__mc_weld(ctx, jb.ch, n_ch, jb.layer, out);
    for (c = 0; jb.ch && c < n_ch; c++) {
        ut__free(ctx, jb.ch[c].pos);
        ut__free(ctx, jb.ch[c].nrm);
        ut__free(ctx, jb.ch[c].tri);
        for (s = 0; s < 2; s++) {
            ut__free(ctx, jb.ch[c].bot[s]);
            ut__free(ctx, jb.ch[c].top[s]);
        }
    }
    ut__free(ctx, jb.ch);
    ut__free(ctx, jb.slots);
    ut__free(ctx, jb.vals);
    ut__free(ctx, jb.rows);
    return st;
}
