/* src/geom/mesh_out.c: ut_scene_tessellate: every object of a scene as one world-space mesh
 * (patches through patch.c, with the error measured on request).  Equal positions (bit for
 * bit, -0 = +0) are merged into one index, so a crack-free tessellation comes out as an
 * indexed mesh whose interior edges are each shared by two triangles. */
#include "geom.h"
#include "core/hash.h"
#include <math.h>
#include <string.h>

typedef struct acc {
    ut_context *ctx;
    ut_vec3f *pos, *nrm;
    size_t n_pos, cap_pos, n_nrm, cap_nrm;
    uint32_t *pi, *ni;
    size_t n_idx, cap_pi, cap_ni;
    uint32_t *hash;              /* position index + 1, 0 = empty; size n_hash (power of 2) */
    size_t n_hash;
} acc;

static size_t hash3(ut_vec3f p)
{
    uint64_t h = UT__FNV_BASIS;
    h = ut__fnv_word(h, ut__float_key(p.x));
    h = ut__fnv_word(h, ut__float_key(p.y));
    h = ut__fnv_word(h, ut__float_key(p.z));
    return (size_t)ut__fnv_fold(h);
}

static bool eq3(ut_vec3f a, ut_vec3f b)
{
    return ut__float_key(a.x) == ut__float_key(b.x) && ut__float_key(a.y) == ut__float_key(b.y) &&
           ut__float_key(a.z) == ut__float_key(b.z);
}

static ut_status rehash(acc *a, size_t n)
{
    uint32_t *h = ut__calloc(a->ctx, n, sizeof *h);
    size_t i;
    if (!h)
        return ut__nomem(a->ctx, "the vertex hash");
    for (i = 0; i < a->n_pos; i++) {
        size_t k = hash3(a->pos[i]) & (n - 1);
        while (h[k])
            k = (k + 1) & (n - 1);
        h[k] = (uint32_t)i + 1;
    }
    ut__free(a->ctx, a->hash);
    a->hash = h;
    a->n_hash = n;
    return UT_OK;
}

static ut_status add_pos(acc *a, ut_vec3f p, uint32_t *idx)
{
    size_t k;
    ut_status st;
    if (2 * (a->n_pos + 1) > a->n_hash &&
        (st = rehash(a, a->n_hash ? 2 * a->n_hash : 4096)) != UT_OK)
        return st;
    for (k = hash3(p) & (a->n_hash - 1); a->hash[k]; k = (k + 1) & (a->n_hash - 1))
        if (eq3(a->pos[a->hash[k] - 1], p)) {
            *idx = a->hash[k] - 1;
            return UT_OK;
        }
    if (a->n_pos >= 0xfffffff0u)
        return ut__fail(a->ctx, UT_ERR_RANGE, "tessellation: more than 2^32 vertices");
    if ((st = ut__grow(a->ctx, (void **)&a->pos, &a->cap_pos, a->n_pos + 1, sizeof *a->pos)))
        return st;
    a->pos[a->n_pos] = p;
    a->hash[k] = (uint32_t)(++a->n_pos);
    *idx = (uint32_t)(a->n_pos - 1);
    return UT_OK;
}

static ut_status add_nrm(acc *a, ut_vec3f n, uint32_t *idx)
{
    ut_status st;
    if ((st = ut__grow(a->ctx, (void **)&a->nrm, &a->cap_nrm, a->n_nrm + 1, sizeof *a->nrm)))
        return st;
    a->nrm[a->n_nrm] = n;
    *idx = (uint32_t)a->n_nrm++;
    return UT_OK;
}

static ut_status add_corner(acc *a, uint32_t p, uint32_t n)
{
    ut_status st;
    if ((st = ut__grow(a->ctx, (void **)&a->pi, &a->cap_pi, a->n_idx + 1, sizeof *a->pi)) ||
        (st = ut__grow(a->ctx, (void **)&a->ni, &a->cap_ni, a->n_idx + 1, sizeof *a->ni)))
        return st;
    a->pi[a->n_idx] = p;
    a->ni[a->n_idx++] = n;
    return UT_OK;
}

static ut_vec3f xf_point(const ut_mat4d *xf, ut_vec3f p)
{
    return ut_v3f_from_d(ut_m4d_apply_point(xf, ut_v3d_from_f(p)));
}

static ut_vec3f xf_normal(const ut_mat4d *nm, bool ok, ut_vec3f n)
{
    ut_vec3d d = ut_v3d_from_f(n);
    if (ok)
        d = ut_v3d_normalize(ut_m4d_apply_vector(nm, d));
    return ut_v3f_from_d(d);
}

/* Triangles (3 positions and normals each, from indexed arrays or a soup). */
static ut_status add_tris(acc *a, const ut__object *o, size_t n_tris, const ut_vec3f *pos,
                          const ut_vec3f *nrm, const uint32_t *pidx, const uint32_t *nidx)
{
    ut_mat4d nm;
    bool ok = ut_m4d_normal_matrix(&o->xf, &nm);
    size_t t;
    int k;
    ut_status st = UT_OK;
    uint32_t *nmap = NULL;
    size_t n_src_nrm = 0;
    /* indexed normals: add each once */
    if (nidx && nrm) {
        for (t = 0; t < 3 * n_tris; t++)
            if (nidx[t] != UT_NO_INDEX && nidx[t] + 1 > n_src_nrm)
                n_src_nrm = nidx[t] + 1;
        if (n_src_nrm && !(nmap = ut__calloc(a->ctx, n_src_nrm, sizeof *nmap)))
            return ut__nomem(a->ctx, "a normal map");
        for (t = 0; t < n_src_nrm && st == UT_OK; t++)
            st = add_nrm(a, xf_normal(&nm, ok, nrm[t]), &nmap[t]);
    }
    for (t = 0; t < n_tris && st == UT_OK; t++)
        for (k = 0; k < 3 && st == UT_OK; k++) {
            size_t c = 3 * t + (size_t)k;
            uint32_t p = 0, n = UT_NO_INDEX;
            st = add_pos(a, xf_point(&o->xf, pos[pidx ? pidx[c] : c]), &p);
            if (st == UT_OK && nrm && nidx && nidx[c] != UT_NO_INDEX)
                n = nmap[nidx[c]];
            else if (st == UT_OK && nrm && !nidx)
                st = add_nrm(a, xf_normal(&nm, ok, nrm[c]), &n);
            if (st == UT_OK)
                st = add_corner(a, p, n);
        }
    ut__free(a->ctx, nmap);
    return st;
}

static double box_diag(const ut__patch_set *ps)
{
    ut_vec3d lo = ps->cp[0], hi = ps->cp[0];
    size_t i;
    for (i = 1; i < ps->n_cp; i++) {
        lo.x = fmin(lo.x, ps->cp[i].x); lo.y = fmin(lo.y, ps->cp[i].y);
        lo.z = fmin(lo.z, ps->cp[i].z); hi.x = fmax(hi.x, ps->cp[i].x);
        hi.y = fmax(hi.y, ps->cp[i].y); hi.z = fmax(hi.z, ps->cp[i].z);
    }
    return ut_v3d_length(ut_v3d_sub(hi, lo));
}

ut_status ut_scene_tessellate(ut_context *ctx, const ut_scene *sc, const ut_tess_opts *opts,
                              ut_mesh **out, ut_tess_stats *stats)
{
    ut_tess_opts o;
    ut_tess_stats s;
    acc a;
    size_t i, n_err = 0;
    double sum2 = 0, t_ms = 0;
    ut_status st = UT_OK;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !sc)
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_tessellate: NULL argument");
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (o.tess < 0 || o.tess > UT__PATCH_MAX_N)
        return ut__fail(ctx, UT_ERR_RANGE, "tessellation option tess = %d must be 0..%d", o.tess,
                        UT__PATCH_MAX_N);
    if (o.tol < 0 || !isfinite(o.tol))
        return ut__fail(ctx, UT_ERR_RANGE, "tessellation option tol = %g must be >= 0", o.tol);
    if ((st = ut__scene_normals(sc)) != UT_OK)
        return st;
    memset(&s, 0, sizeof s);
    memset(&a, 0, sizeof a);
    a.ctx = ctx;
    for (i = 0; i < sc->n_objects && st == UT_OK; i++) {
        const ut__object *ob = &sc->objects[i];
        ut__tess soup;
        memset(&soup, 0, sizeof soup);
        if (ob->kind == UT__OBJ_MESH) {
            const ut_mesh *m = ob->mesh;
            st = add_tris(&a, ob, m->n_tris, m->positions, m->nrm_idx ? m->normals : NULL,
                          m->pos_idx, m->nrm_idx);
        } else if (ob->kind == UT__OBJ_PATCHES) {
            ut__pmesh pm;
            double t0 = ut__now_ms(), tol = o.tol > 0 ? o.tol : 1e-3 * box_diag(&ob->patches);
            st = ut__pmesh_build(ctx, &ob->patches, o.tess, o.tess > 0 ? 0 : tol, o.flip, &pm);
            t_ms += ut__now_ms() - t0;
            if (st != UT_OK)
                break;
            s.patches += ob->patches.n;
            s.tol = fmax(s.tol, pm.tol);
            s.tol_clamped |= pm.clamped;
            if (o.measure) {
                ut__tess_err e;
                ut__pmesh_error(&ob->patches, &pm, o.flip, &e);
                s.max_error = fmax(s.max_error, e.max_dist);
                s.max_normal_deg = fmax(s.max_normal_deg, e.max_angle_deg);
                sum2 += e.rms_dist * e.rms_dist * (double)e.samples;
                n_err += e.samples;
            }
            st = add_tris(&a, ob, pm.n_t, pm.pos, pm.nrm, pm.tri, pm.tri);
            ut__pmesh_free(&pm);
        } else {
            ut__object at = *ob;           /* the soup is relative to its origin */
            st = ut__tess_object(ctx, ob, 32, &soup);
            if (st == UT_OK) {
                ut_mat4d to = ut_m4d_translate(soup.origin.x, soup.origin.y, soup.origin.z);
                at.xf = ut_m4d_mul(&ob->xf, &to);
                st = add_tris(&a, &at, soup.n_tris, soup.pos, soup.nrm, NULL, NULL);
            }
            ut__tess_free(&soup);
        }
    }
    if (st == UT_OK) {
        ut_mesh_desc d;
        memset(&d, 0, sizeof d);
        d.n_positions = a.n_pos;
        d.positions = a.pos;
        d.n_normals = a.n_nrm;
        d.normals = a.nrm;
        d.n_tris = a.n_idx / 3;
        d.pos_idx = a.pi;
        d.nrm_idx = a.n_nrm ? a.ni : NULL;
        st = ut_mesh_create(ctx, &d, out);
        s.triangles = d.n_tris;
        s.vertices = a.n_pos;
    }
    s.samples = n_err;
    s.rms_error = n_err ? sqrt(sum2 / (double)n_err) : 0;
    s.ms = t_ms;
    if (stats)
        *stats = s;
    ut__free(ctx, a.pos);
    ut__free(ctx, a.nrm);
    ut__free(ctx, a.pi);
    ut__free(ctx, a.ni);
    ut__free(ctx, a.hash);
    return st;
}
