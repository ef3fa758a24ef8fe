/* src/volume/mc_weld.c: marching cubes' chunks welded into one mesh (mc_chunked.c's chunked
 * path makes them): a chunk's bottom-layer vertices are the previous chunk's top-layer
 * ones, the rest keep their order; and the arrays of either path become the mesh without a
 * copy. */
#include "volume.h"
#include <math.h>
#include <string.h>

/* The mesh ut_mesh_create makes of these arrays (the indices in range by construction),
 * taking them over instead of copying them; false (nothing taken) where ut_mesh_create
 * would fail (a position or normal not finite, too many vertices) or memory runs out. */
static bool adopt(ut_context *ctx, ut_vec3f *pos, ut_vec3f *nrm, uint32_t *tri,
                  uint32_t *tri_n, size_t nv, size_t nt, ut_mesh **out)
{
    ut_mesh *m;
    if (nv >= UT_NO_INDEX || ut__v3f_finite_prefix(pos, nv) < nv ||
        ut__v3f_finite_prefix(nrm, nv) < nv)
        return false;
    if (!(m = ut__calloc(ctx, 1, sizeof *m)))
        return false;
    if (nt && tri_n)
        m->nrm_idx = tri_n;
    else if (nt && !(m->nrm_idx = ut__alloc_array(ctx, 3 * nt, sizeof *m->nrm_idx))) {
        ut__free(ctx, m);
        return false;
    } else if (nt)
        memcpy(m->nrm_idx, tri, 3 * nt * sizeof *tri);
    if (!nt)
        ut__free(ctx, tri_n);
    m->ctx = ctx;
    m->n_positions = m->n_normals = nv;
    m->n_tris = nt;
    if (nv) {
        m->positions = pos;
        m->normals = nrm;
    } else {
        ut__free(ctx, pos);
        ut__free(ctx, nrm);
    }
    if (nt)
        m->pos_idx = tri;
    else
        ut__free(ctx, tri);
    *out = m;
    return true;
}

/* The chunks welded in order into one vertex and triangle list: a chunk's bottom-layer
 * vertices are the previous chunk's top-layer ones; the rest keep their order. */
ut_status ut__mc_weld(ut_context *ctx, ut__mc_chunk *ch, size_t n, size_t layer,
                      ut_mesh **out)
{
    size_t nv = 0, nt = 0, c, i, l;
    ut_vec3f *pos = NULL, *nrm = NULL;
    uint32_t *tri = NULL, *map = NULL, *prev = NULL;
    ut_status st = UT_OK;
    for (c = 0; c < n; c++) {
        nv += ch[c].n_v;
        nt += ch[c].n_t;
    }
    if (!(pos = ut__alloc_array(ctx, nv ? nv : 1, sizeof *pos)) ||
        !(nrm = ut__alloc_array(ctx, nv ? nv : 1, sizeof *nrm)) ||
        !(tri = ut__alloc_array(ctx, nt ? 3 * nt : 1, sizeof *tri)))
        st = ut__nomem(ctx, "the isosurface");
    for (nv = nt = 0, c = 0; st == UT_OK && c < n; c++) {
        ut__mc_chunk *k = &ch[c];
        if (!(map = ut__alloc_array(ctx, k->n_v ? k->n_v : 1, sizeof *map))) {
            st = ut__nomem(ctx, "the isosurface's vertex map");
            break;
        }
        for (i = 0; i < k->n_v; i++)
            map[i] = UINT32_MAX;
        for (l = 0; c > 0 && l < layer; l++) {      /* the weld with the chunk below */
            if (k->bot[0][l] >= 0 && ch[c - 1].top[0][l] >= 0)
                map[k->bot[0][l]] = prev[ch[c - 1].top[0][l]];
            if (k->bot[1][l] >= 0 && ch[c - 1].top[1][l] >= 0)
                map[k->bot[1][l]] = prev[ch[c - 1].top[1][l]];
        }
        for (i = 0; i < k->n_v; i++)
            if (map[i] == UINT32_MAX) {
                pos[nv] = k->pos[i];
                nrm[nv] = k->nrm[i];
                map[i] = (uint32_t)nv++;
            }
        for (i = 0; i < 3 * k->n_t; i++)
            tri[3 * nt + i] = map[k->tri[i]];
        nt += k->n_t;
        ut__free(ctx, prev);
        prev = map;
        map = NULL;
    }
    ut__free(ctx, prev);
    if (st == UT_OK)
        return ut__mc_mesh(ctx, pos, nrm, tri, NULL, nv, nt, out);
    ut__free(ctx, pos);
    ut__free(ctx, nrm);
    ut__free(ctx, tri);
    return st;
}

ut_status ut__mc_mesh(ut_context *ctx, ut_vec3f *pos, ut_vec3f *nrm, uint32_t *tri,
                      uint32_t *tri_n, size_t nv, size_t nt, ut_mesh **out)
{
    ut_mesh_desc md;
    ut_status st;
    if (adopt(ctx, pos, nrm, tri, tri_n, nv, nt, out))
        return UT_OK;
    memset(&md, 0, sizeof md);          /* not adopted: ut_mesh_create says why */
    md.n_positions = md.n_normals = nv;
    md.positions = pos;
    md.normals = nrm;
    md.n_tris = nt;
    md.pos_idx = md.nrm_idx = tri;
    st = ut_mesh_create(ctx, &md, out);
    ut__free(ctx, pos);
    ut__free(ctx, nrm);
    ut__free(ctx, tri);
    ut__free(ctx, tri_n);
    return st;
}
