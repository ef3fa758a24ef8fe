/* src/radiosity/substruct.c: substructuring (Cohen, Greenberg, Immel & Brock 1986;
 * docs/radiosity.md, "Substructuring"): coarse patches over fine elements.  Element-to-patch
 * form factors F_eq (n_e x n_p doubles, never n_e^2), the patch system with
 * F_pq = sum_{e in p} (A_e / A_p) F_eq, then every element gathered from the patches:
 * B_e = E_e + rho_e sum_q F_eq B_q.  Adaptive passes split elements, compute the new rows
 * only and solve the patch system again.  Rows run on the workers; each row depends on its
 * element and patch indices alone, so the result does not depend on the thread count. */
#include "radiosity.h"
#include <math.h>
#include <string.h>

/* The state of one substructured solve. */
typedef struct sub {
    ut_context   *ctx;
    ut_radiosity *rad;
    ut__ffctx     ff;
    double       *feq;                 /* n_el x n_pat, row-major */
    size_t       *todo, n_todo;        /* the rows to compute */
} sub;

/* Row todo[k]: F from the element's centroid to every patch but its own, and whether the
 * element is buried: under 5 % of the unoccluded form factors reach anything (the floor
 * under a block, the ceiling above the light). */
static void row_task(void *user, size_t k, int worker)
{
    sub *S = user;
    ut_radiosity *rad = S->rad;
    size_t i = S->todo[k], q, np = rad->n_pat;
    ut__rel *e = &rad->el[i];
    double *row = S->feq + i * np, seen = 0, open = 0, un;
    for (q = 0; q < np; q++) {
        row[q] = q == e->sp ? 0 : ut__ff_pair(&S->ff, e, i, &rad->pat[q], q, worker, &un);
        seen += row[q];
        open += q == e->sp ? 0 : un;
    }
    e->buried = S->ff.method == UT_FF_RAY && seen < 0.05 * open;
}

static ut_status rows(sub *S, int threads, ut_radiosity_stats *s)
{
    double t0 = ut__now_ms();
    ut_status st = ut__parallel_for(S->ctx, threads, S->n_todo, row_task, S);
    s->ff_ms += ut__now_ms() - t0;
    return st;
}

/* Every element whose longest edge exceeds max_edge split 1 -> 4 until none does. */
static ut_status refine(ut_radiosity *rad, double max_edge)
{
    for (;;) {
        bool *split = ut__alloc_array(rad->ctx, rad->n_el, sizeof *split);
        size_t i, n = 0;
        ut_status st;
        if (!split)
            return ut__nomem(rad->ctx, "the substructuring's splits");
        for (i = 0; i < rad->n_el; i++) {
            const ut__rel *e = &rad->el[i];
            double len = 0;
            int k;
            for (k = 0; k < e->nv; k++)
                len = fmax(len, ut_v3d_length(ut__v3_sub(rad->vtx[e->v[(k + 1) % e->nv]].p,
                                                         rad->vtx[e->v[k]].p)));
            split[i] = len > max_edge * (1 + 1e-9);
            n += split[i];
        }
        st = n ? ut__rad_split(rad, split) : UT_OK;
        ut__free(rad->ctx, split);
        if (st != UT_OK || !n)
            return st;
    }
}

/* The patch system from the rows, solved; then every element gathered from it. */
static ut_status solve_patches(sub *S, const ut_radiosity_opts *o, ut_radiosity_stats *s)
{
    ut_radiosity *rad = S->rad, tmp;
    size_t np = rad->n_pat, i, q;
    double *fpq = ut__calloc(S->ctx, np * np, sizeof *fpq), t0;
    ut__solve_in in;
    ut_status st;
    int c;
    if (!fpq)
        return ut__nomem(S->ctx, "the patch form factors");
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        double w = rad->pat[e->sp].area > 0 ? e->area / rad->pat[e->sp].area : 0;
        for (q = 0; q < np; q++)
            fpq[e->sp * np + q] += w * S->feq[i * np + q];
    }
    tmp = *rad;
    tmp.el = rad->pat;
    tmp.n_el = np;
    in.solver = o->solver;
    in.tol = o->tolerance;
    in.max_iter = o->max_iterations;
    in.ff = &S->ff;
    st = ut__rad_solve_matrix(S->ctx, &tmp, fpq, &in, s);
    ut__free(S->ctx, fpq);
    if (st != UT_OK)
        return st;
    t0 = ut__now_ms();
    for (i = 0; i < rad->n_el; i++) {
        ut__rel *e = &rad->el[i];
        const double *row = S->feq + i * np;
        for (c = 0; c < 3; c++) {
            double g = 0;
            for (q = 0; q < np; q++)
                g += row[q] * rad->pat[q].b[c];
            e->b[c] = e->e[c] + e->rho[c] * g;
        }
    }
    s->solve_ms += ut__now_ms() - t0;
    return UT_OK;
}

/* The row buffer and the row list for n_el elements; rows of the elements flagged in
 * split[] (NULL: all) and of those from n_old on are to be computed. */
static ut_status plan(sub *S, const bool *split, size_t n_old)
{
    ut_radiosity *rad = S->rad;
    size_t n = rad->n_el, i;
    void *p;
    ut_status st;
    if ((st = ut__mem_check(S->ctx, (double)n * rad->n_pat * sizeof(double),
                            "the element-to-patch form factors")) != UT_OK)
        return st;
    if (!(p = ut__realloc(S->ctx, S->feq, n * rad->n_pat * sizeof *S->feq)))
        return ut__nomem(S->ctx, "the element-to-patch form factors");
    S->feq = p;
    ut__free(S->ctx, S->todo);
    if (!(S->todo = ut__alloc_array(S->ctx, n, sizeof *S->todo)))
        return ut__nomem(S->ctx, "the element-to-patch rows");
    for (i = 0, S->n_todo = 0; i < n; i++)
        if (!split || i >= n_old || split[i])
            S->todo[S->n_todo++] = i;
    return UT_OK;
}

static ut_status passes(sub *S, const ut_radiosity_opts *o, ut_radiosity_stats *s)
{
    ut_radiosity *rad = S->rad;
    ut_status st = plan(S, NULL, 0);
    int pass;
    for (pass = 0; st == UT_OK; pass++) {
        bool *split;
        size_t n, n_old = rad->n_el;
        if ((st = rows(S, o->threads, s)) != UT_OK ||
            (st = solve_patches(S, o, s)) != UT_OK || (st = ut__rad_vertices(rad)) != UT_OK)
            return st;
        if (!(o->adapt > 0) || pass >= o->adapt_levels)
            return UT_OK;
        if (!(split = ut__alloc_array(S->ctx, n_old, sizeof *split)))
            return ut__nomem(S->ctx, "the adaptive subdivision's marks");
        n = ut__rad_mark_splits(rad, o->adapt, split);
        st = n ? ut__rad_split(rad, split) : UT_OK;
        if (st == UT_OK && n)
            st = plan(S, split, n_old);
        ut__free(S->ctx, split);
        s->split += n;
        if (!n)
            return st;
    }
    return st;
}

ut_status ut__rad_substruct(ut_context *ctx, ut_radiosity *rad, const ut_radiosity_opts *o,
                            ut_radiosity_stats *s)
{
    sub S;
    ut_status st;
    size_t i;
    if (!(rad->pat = ut__alloc_array(ctx, rad->n_el, sizeof *rad->pat)))
        return ut__nomem(ctx, "the radiosity patches");
    for (i = 0; i < rad->n_el; i++)
        rad->el[i].sp = (uint32_t)i;
    memcpy(rad->pat, rad->el, rad->n_el * sizeof *rad->pat);
    rad->n_pat = rad->n_el;
    if ((st = refine(rad, o->max_edge)) != UT_OK)
        return st;
    memset(&S, 0, sizeof S);
    S.ctx = ctx;
    S.rad = rad;
    if ((st = ut__ff_init(ctx, &S.ff, rad, o->form_factors, o->resolution, o->samples,
                          o->threads)) == UT_OK)
        st = passes(&S, o, s);
    ut__ff_free(ctx, &S.ff);
    ut__free(ctx, S.feq);
    ut__free(ctx, S.todo);
    return st;
}
