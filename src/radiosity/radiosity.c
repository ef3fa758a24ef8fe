/* src/radiosity/radiosity.c: ut_radiosity_solve (docs/radiosity.md): options, meshing, the
 * occluders' BVH for the ray method, the solve, adaptive passes, vertex radiosities; and the
 * solution's accessors. */
#include "radiosity.h"
#include "../scene/scene_impl.h"
#include <math.h>
#include <string.h>

static ut_status resolve(ut_context *ctx, const ut_scene *sc, const ut_radiosity_opts *in,
                         ut_radiosity_opts *o, double *diag)
{
    ut_scene_info info;
    double dx, dy, dz;
    memset(o, 0, sizeof *o);
    if (in)
        *o = *in;
    ut_scene_get_info(sc, &info);
    dx = info.bounds_max.x - info.bounds_min.x;
    dy = info.bounds_max.y - info.bounds_min.y;
    dz = info.bounds_max.z - info.bounds_min.z;
    *diag = info.bounds_max.x >= info.bounds_min.x ? sqrt(dx * dx + dy * dy + dz * dz) : 0;
    if (!(*diag > 0))
        *diag = 1;
    if ((int)o->form_factors < 0 || o->form_factors > UT_FF_RAY)
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: form_factors %d is not a method",
                        (int)o->form_factors);
    if ((int)o->solver < 0 || o->solver > UT_RAD_SOLVER_DIRECT)
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: solver %d is not a solver", (int)o->solver);
    if (!(o->max_edge >= 0) || !(o->tolerance >= 0) || o->tolerance >= 1 || !(o->adapt >= 0))
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: expected max_edge >= 0, tolerance in "
                        "[0, 1) and adapt >= 0");
    if (o->max_iterations < 0 || o->resolution < 0 || o->resolution > 4096 ||
        o->resolution % 2 || (o->resolution && o->resolution < 2) || o->samples < 0 ||
        o->samples > 4096 || o->adapt_levels < 0 || o->adapt_levels > 8)
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: expected max_iterations >= 0, "
                        "resolution even in 2..4096, samples in 1..4096, adapt_levels in 1..8");
    if (!(o->patch_edge >= 0))
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: expected patch_edge >= 0");
    if (o->patch_edge > 0 && ((o->form_factors != UT_FF_DEFAULT &&
        o->form_factors != UT_FF_RAY && o->form_factors != UT_FF_ANALYTIC) ||
        o->solver == UT_RAD_SOLVER_PROGRESSIVE))
        return ut__fail(ctx, UT_ERR_ARG, "radiosity: patches (patch_edge > 0) take the ray or "
                        "analytic form factors and a matrix solver (jacobi, gauss-seidel, direct)");
    if (!o->form_factors) o->form_factors = UT_FF_RAY;
    if (!o->solver) o->solver = UT_RAD_SOLVER_GAUSS_SEIDEL;
    if (!o->max_edge) o->max_edge = *diag / 8;
    if (!o->tolerance) o->tolerance = 1e-4;
    if (!o->max_iterations) o->max_iterations = 100000;
    if (!o->resolution) o->resolution = 64;
    if (!o->samples) o->samples = 16;
    if (!o->adapt_levels) o->adapt_levels = 2;
    return UT_OK;
}

void ut_radiosity_free(ut_radiosity *rad)
{
    ut_context *ctx;
    if (!rad)
        return;
    ctx = rad->ctx;
    if (rad->has_rt)
        ut__rt_free(&rad->rt);
    ut__free(ctx, rad->vtx);
    ut__free(ctx, rad->hash);
    ut__free(ctx, rad->el);
    ut__free(ctx, rad->pat);
    ut__free(ctx, rad->vrgb);
    ut__free(ctx, rad);
}

/* Elements whose radiosity differs from one of their vertices' by more than adapt times the
 * largest reflected radiosity B - E (emitters' own exitance would swamp the walls'). */
size_t ut__rad_mark_splits(const ut_radiosity *rad, double adapt, bool *split)
{
    size_t i, n = 0;
    double bmax = 0;
    int k, c;
    for (i = 0; i < rad->n_el; i++)
        for (c = 0; c < 3; c++)
            bmax = fmax(bmax, rad->el[i].b[c] - rad->el[i].e[c]);
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        split[i] = false;
        for (k = 0; k < e->nv && !split[i]; k++) {
            const ut_vec3f v = rad->vrgb[e->v[k]];
            double d = fmax(fabs(v.x - e->b[0]), fmax(fabs(v.y - e->b[1]), fabs(v.z - e->b[2])));
            split[i] = d > adapt * bmax && e->area > 1e-12 * rad->diag * rad->diag;
        }
        n += split[i];
    }
    return n;
}

static ut_status solve_passes(ut_context *ctx, ut_radiosity *rad, const ut_radiosity_opts *o,
                              ut_radiosity_stats *s)
{
    ut__ffctx ff;
    ut__solve_in in;
    ut_status st;
    int pass;
    for (pass = 0;; pass++) {
        bool *split;
        size_t n;
        if ((st = ut__ff_init(ctx, &ff, rad, o->form_factors, o->resolution, o->samples,
                              o->threads)) != UT_OK) {
            ut__ff_free(ctx, &ff);
            return st;
        }
        in.solver = o->solver;
        in.tol = o->tolerance;
        in.max_iter = o->max_iterations;
        in.ff = &ff;
        s->ff_ms = s->solve_ms = 0;
        st = ut__rad_solve(ctx, rad, &in, s);
        ut__ff_free(ctx, &ff);
        if (st == UT_OK)
            st = ut__rad_vertices(rad);
        if (st != UT_OK || !(o->adapt > 0) || pass >= o->adapt_levels)
            return st;
        if (!(split = ut__alloc_array(ctx, rad->n_el, sizeof *split)))
            return ut__nomem(ctx, "the adaptive subdivision's marks");
        n = ut__rad_mark_splits(rad, o->adapt, split);
        st = n ? ut__rad_split(rad, split) : UT_OK;
        ut__free(ctx, split);
        s->split += n;
        if (st != UT_OK || !n)
            return st;
    }
}

ut_status ut_radiosity_solve(ut_context *ctx, const ut_scene *sc, const ut_radiosity_opts *opts,
                             ut_radiosity **out, ut_radiosity_stats *stats)
{
    ut_radiosity *rad = NULL;
    ut_radiosity_opts o;
    ut_radiosity_stats s;
    ut_status st;
    double diag;
    if (out)
        *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    if (!sc || !out)
        return ut__fail(ctx, UT_ERR_ARG, "ut_radiosity_solve: NULL %s", sc ? "out" : "scene");
    if ((st = resolve(ctx, sc, opts, &o, &diag)) != UT_OK || (st = ut__scene_normals(sc)) != UT_OK)
        return st;
    if (!(rad = ut__calloc(ctx, 1, sizeof *rad)))
        return ut__nomem(ctx, "the radiosity solution");
    memset(&s, 0, sizeof s);
    rad->ctx = ctx;
    rad->diag = diag;
    if (o.patch_edge > 0 && o.patch_edge < o.max_edge)
        o.patch_edge = o.max_edge;
    rad->cut_outlines = o.patch_edge > 0;
    if ((st = ut__rad_mesh(rad, sc, o.patch_edge > 0 ? o.patch_edge : o.max_edge)) != UT_OK)
        goto fail;
    if (o.form_factors == UT_FF_RAY) {
        if ((st = ut__rt_build(ctx, sc, 8, UT_ACCEL_BVH, &rad->rt)) != UT_OK) {
            ut__rt_free(&rad->rt);
            goto fail;
        }
        rad->has_rt = true;
    }
    st = o.patch_edge > 0 ? ut__rad_substruct(ctx, rad, &o, &s) : solve_passes(ctx, rad, &o, &s);
    if (st != UT_OK)
        goto fail;
    s.patches = o.patch_edge > 0 ? rad->n_pat : rad->n_patches;
    s.elements = rad->n_el;
    s.vertices = rad->n_vtx;
    s.t_vertices = rad->t_vertices;
    if (stats)
        *stats = s;
    *out = rad;
    return UT_OK;
fail:
    ut_radiosity_free(rad);
    return st;
}

size_t ut_radiosity_elements(const ut_radiosity *rad)
{
    return rad ? rad->n_el : 0;
}

bool ut_radiosity_element(const ut_radiosity *rad, size_t i, ut_vec3d *b, double *area,
                          size_t *patch)
{
    if (!rad || i >= rad->n_el)
        return false;
    if (b)
        *b = ut__v3(rad->el[i].b[0], rad->el[i].b[1], rad->el[i].b[2]);
    if (area)
        *area = rad->el[i].area;
    if (patch)
        *patch = rad->el[i].patch;
    return true;
}

ut_status ut_radiosity_mesh(const ut_radiosity *rad, ut_mesh **out, const ut_vec3f **vertex_rgb)
{
    ut_context *ctx;
    ut_mesh_desc d;
    ut_vec3f *pos;
    uint32_t *idx;
    size_t i, nt = 0, k;
    ut_status st;
    if (out)
        *out = NULL;
    if (vertex_rgb)
        *vertex_rgb = NULL;
    if (!rad || !out)
        return rad ? ut__fail(rad->ctx, UT_ERR_ARG, "ut_radiosity_mesh: NULL out") : UT_ERR_ARG;
    ctx = rad->ctx;
    for (i = 0; i < rad->n_el; i++)
        nt += (size_t)rad->el[i].nv - 2;
    pos = ut__alloc_array(ctx, rad->n_vtx, sizeof *pos);
    idx = ut__alloc_array(ctx, 3 * nt, sizeof *idx);
    if (!pos || !idx) {
        ut__free(ctx, pos);
        ut__free(ctx, idx);
        return ut__nomem(ctx, "the radiosity mesh");
    }
    for (i = 0; i < rad->n_vtx; i++)
        pos[i] = ut_v3f_from_d(rad->vtx[i].p);
    for (i = 0, k = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        int t;
        for (t = 1; t + 1 < e->nv; t++) {
            idx[k++] = e->v[0];
            idx[k++] = e->v[t];
            idx[k++] = e->v[t + 1];
        }
    }
    memset(&d, 0, sizeof d);
    d.n_positions = rad->n_vtx;
    d.positions = pos;
    d.n_tris = nt;
    d.pos_idx = idx;
    st = ut_mesh_create(ctx, &d, out);
    ut__free(ctx, pos);
    ut__free(ctx, idx);
    if (st == UT_OK && vertex_rgb)
        *vertex_rgb = rad->vrgb;
    return st;
}
