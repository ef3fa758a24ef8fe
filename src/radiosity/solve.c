/* src/radiosity/solve.c: B = E + rho F B (docs/radiosity.md, "Solvers"), the three channels
 * together: Jacobi and Gauss-Seidel sweeps on the dense F until the relative residual
 * max |B - E - rho F B| / max B is below the tolerance; LU with partial pivoting in double as
 * the exact reference; progressive refinement (Cohen, Chen, Wallace & Greenberg 1988)
 * shooting the element of most unshot power with one row of F per shot, until the unshot
 * power is below the tolerance times the emitted power.  Energy: every solver reports
 * emitted = absorbed + escaped (+ unshot), the difference being rounding and the residual. */
#include "radiosity.h"
#include <math.h>
#include <string.h>

typedef struct rows_job {
    const ut__ffctx *ff;
    double          *F;
    size_t           n;
} rows_job;

static void row_task(void *user, size_t i, int worker)
{
    rows_job *j = user;
    ut__ff_row_point(j->ff, i, j->F + i * j->n, worker);
}

static ut_status matrix(ut_context *ctx, const ut__ffctx *ff, size_t n, double **out)
{
    double *F;
    ut_status st;
    size_t i;
    *out = NULL;
    if ((st = ut__mem_check(ctx, (double)n * n * sizeof(double), "the form-factor matrix")))
        return st;
    if (!(F = ut__alloc_array(ctx, n * n, sizeof *F)))
        return ut__nomem(ctx, "the form-factor matrix");
    if (ut__ff_parallel(ff)) {
        rows_job job = { ff, F, n };
        st = ut__parallel_for(ctx, ff->threads, n, row_task, &job);
    } else {
        for (i = 0, st = UT_OK; i < n && st == UT_OK; i++)
            st = ut__ff_row_cube(ctx, ff, i, F + i * n);
    }
    if (st != UT_OK) {
        ut__free(ctx, F);
        return st;
    }
    *out = F;
    return UT_OK;
}

static void ff_checks(const ut_radiosity *rad, const double *F, ut_radiosity_stats *s)
{
    size_t n = rad->n_el, i, j;
    s->reciprocity = 0;
    s->row_min = HUGE_VAL;
    s->row_max = -HUGE_VAL;
    for (i = 0; i < n; i++) {
        double sum = 0;
        for (j = 0; j < n; j++) {
            double a = rad->el[i].area * F[i * n + j], b = rad->el[j].area * F[j * n + i];
            double m = fmax(a, b);
            sum += F[i * n + j];
            if (j > i && m > 1e-9 * rad->el[i].area && fabs(a - b) / m > s->reciprocity)
                s->reciprocity = fabs(a - b) / m;
        }
        s->row_min = fmin(s->row_min, sum);
        s->row_max = fmax(s->row_max, sum);
    }
}

/* max over i, c of |B - E - rho F B| / max B (0 when B is all 0). */
static double residual(const ut_radiosity *rad, const double *F)
{
    size_t n = rad->n_el, i, j;
    double worst = 0, bmax = 0;
    int c;
    for (i = 0; i < n; i++) {
        const ut__rel *e = &rad->el[i];
        for (c = 0; c < 3; c++) {
            double g = 0;
            for (j = 0; j < n; j++)
                g += F[i * n + j] * rad->el[j].b[c];
            worst = fmax(worst, fabs(e->b[c] - e->e[c] - e->rho[c] * g));
            bmax = fmax(bmax, e->b[c]);
        }
    }
    return bmax > 0 ? worst / bmax : worst;
}

static void energy(const ut_radiosity *rad, const double *F, ut_radiosity_stats *s)
{
    size_t n = rad->n_el, i, j;
    int c;
    s->emitted = s->absorbed = s->escaped = 0;
    for (i = 0; i < n; i++) {
        const ut__rel *e = &rad->el[i];
        double out = 0;                  /* the power fraction leaving the others toward i */
        for (j = 0; j < n; j++)
            out += rad->el[j].area * F[j * n + i];
        for (c = 0; c < 3; c++) {
            double h = 0;
            for (j = 0; j < n; j++)
                h += F[i * n + j] * rad->el[j].b[c];
            s->emitted += e->e[c] * e->area;
            s->absorbed += (1 - e->rho[c]) * h * e->area;
            s->escaped += e->b[c] * (e->area - out);
        }
    }
    s->balance = s->emitted - s->absorbed - s->escaped;
}

static ut_status sweeps(ut_context *ctx, ut_radiosity *rad, const double *F,
                        const ut__solve_in *in, ut_radiosity_stats *s)
{
    size_t n = rad->n_el, i, j;
    bool jacobi = in->solver == UT_RAD_SOLVER_JACOBI;
    double (*nb)[3] = jacobi ? ut__alloc_array(ctx, n, sizeof *nb) : NULL;
    int it, c;
    if (jacobi && !nb)
        return ut__nomem(ctx, "the Jacobi iterate");
    for (i = 0; i < n; i++)
        memcpy(rad->el[i].b, rad->el[i].e, sizeof rad->el[i].b);
    s->residual = residual(rad, F);
    for (it = 0; it < in->max_iter && !(s->residual <= in->tol); it++) {
        for (i = 0; i < n; i++) {
            ut__rel *e = &rad->el[i];
            for (c = 0; c < 3; c++) {
                double g = 0;
                for (j = 0; j < n; j++)
                    g += F[i * n + j] * rad->el[j].b[c];
                if (jacobi)
                    nb[i][c] = e->e[c] + e->rho[c] * g;
                else
                    e->b[c] = e->e[c] + e->rho[c] * g;
            }
        }
        for (i = 0; jacobi && i < n; i++)
            memcpy(rad->el[i].b, nb[i], sizeof nb[i]);
        s->residual = residual(rad, F);
        if (!isfinite(s->residual) || s->residual > 1e12) {
            ut__free(ctx, nb);
            return ut__fail(ctx, UT_ERR_RANGE, "radiosity: the %s iteration diverges (the "
                            "form factors' row sums reach %.6g: rho F has a spectral radius "
                            ">= 1)", jacobi ? "Jacobi" : "Gauss-Seidel", s->row_max);
        }
    }
    s->iterations = it;
    s->converged = s->residual <= in->tol;
    ut__free(ctx, nb);
    return UT_OK;
}

ut_status ut__rad_direct(ut_context *ctx, size_t n, const double *F, const double (*rho)[3],
                         const double (*e)[3], double (*b)[3])
{
    double *A = ut__alloc_array(ctx, n * n, sizeof *A);
    size_t i, j, k;
    int c;
    if (!A)
        return ut__nomem(ctx, "the direct solve's matrix");
    for (c = 0; c < 3; c++) {
        for (i = 0; i < n; i++) {
            for (j = 0; j < n; j++)
                A[i * n + j] = (i == j) - rho[i][c] * F[i * n + j];
            b[i][c] = e[i][c];
        }
        for (k = 0; k < n; k++) {                /* LU with partial pivoting, in place */
            size_t p = k;
            for (i = k + 1; i < n; i++)
                if (fabs(A[i * n + k]) > fabs(A[p * n + k]))
                    p = i;
            if (p != k) {
                double t;
                for (j = 0; j < n; j++) {
                    t = A[k * n + j], A[k * n + j] = A[p * n + j], A[p * n + j] = t;
                }
                t = b[k][c], b[k][c] = b[p][c], b[p][c] = t;
            }
            if (A[k * n + k] == 0) {
                ut__free(ctx, A);
                return ut__fail(ctx, UT_ERR_RANGE, "radiosity: I - rho F is singular");
            }
            for (i = k + 1; i < n; i++) {
                double l = A[i * n + k] / A[k * n + k];
                if (l == 0)
                    continue;
                for (j = k + 1; j < n; j++)
                    A[i * n + j] -= l * A[k * n + j];
                b[i][c] -= l * b[k][c];
            }
        }
        for (i = n; i-- > 0;) {
            double s = b[i][c];
            for (j = i + 1; j < n; j++)
                s -= A[i * n + j] * b[j][c];
            b[i][c] = s / A[i * n + i];
        }
    }
    ut__free(ctx, A);
    return UT_OK;
}

static ut_status direct(ut_context *ctx, ut_radiosity *rad, const double *F,
                        ut_radiosity_stats *s)
{
    size_t n = rad->n_el, i;
    double (*rho)[3] = ut__alloc_array(ctx, n, sizeof *rho);
    double (*e)[3] = ut__alloc_array(ctx, n, sizeof *e);
    double (*b)[3] = ut__alloc_array(ctx, n, sizeof *b);
    ut_status st;
    if (!rho || !e || !b) {
        st = ut__nomem(ctx, "the direct solve");
        goto done;
    }
    for (i = 0; i < n; i++) {
        memcpy(rho[i], rad->el[i].rho, sizeof rho[i]);
        memcpy(e[i], rad->el[i].e, sizeof e[i]);
    }
    if ((st = ut__rad_direct(ctx, n, F, (const double (*)[3])rho, (const double (*)[3])e,
                             b)) != UT_OK)
        goto done;
    for (i = 0; i < n; i++)
        memcpy(rad->el[i].b, b[i], sizeof b[i]);
    s->iterations = 1;
    s->residual = residual(rad, F);
    s->converged = true;
done:
    ut__free(ctx, rho);
    ut__free(ctx, e);
    ut__free(ctx, b);
    return st;
}

/* Progressive refinement: no n x n matrix, one row or column of F per shot; the power
 * P_i = dB_i A_i of the shooter reaches j as P_i g_j (ut__ff_shot), of which rho_j is
 * reflected into dB_j and the rest absorbed; P_i (1 - sum_j g_j) escapes.  When it stops,
 * the ambient term (Cohen et al. 1988, eq. 6: the unshot power spread over the area, times
 * 1 / (1 - mean rho)) is added, rho_j times it, to each element, as the estimate of what the
 * remaining shots bring. */
static ut_status progressive(ut_context *ctx, ut_radiosity *rad, const ut__solve_in *in,
                             ut_radiosity_stats *s)
{
    size_t n = rad->n_el, i, j;
    double (*du)[3] = ut__alloc_array(ctx, n, sizeof *du);
    double *row = ut__alloc_array(ctx, n, sizeof *row);
    double area = 0, rho_a[3] = { 0, 0, 0 }, unshot = 0, t0;
    ut_status st = UT_OK;
    int it = 0, c;
    if (!du || !row) {
        st = ut__nomem(ctx, "progressive refinement's unshot radiosity");
        goto done;
    }
    s->emitted = s->absorbed = s->escaped = 0;
    for (i = 0; i < n; i++) {
        ut__rel *e = &rad->el[i];
        memcpy(e->b, e->e, sizeof e->b);
        memcpy(du[i], e->e, sizeof du[i]);
        area += e->area;
        for (c = 0; c < 3; c++) {
            s->emitted += e->e[c] * e->area;
            rho_a[c] += e->rho[c] * e->area;
        }
    }
    for (;; it++) {
        size_t best = 0;
        double bp = -1, sum = 0;
        for (i = 0, unshot = 0; i < n; i++) {
            double p = (du[i][0] + du[i][1] + du[i][2]) * rad->el[i].area;
            unshot += p;
            if (p > bp)
                bp = p, best = i;
        }
        if (!(unshot > in->tol * s->emitted) || it >= in->max_iter)
            break;
        t0 = ut__now_ms();
        if ((st = ut__ff_shot(ctx, in->ff, best, row)) != UT_OK)
            goto done;
        s->ff_ms += ut__now_ms() - t0;
        for (j = 0; j < n; j++) {
            ut__rel *e = &rad->el[j];
            sum += row[j];
            for (c = 0; c < 3; c++) {
                double p = du[best][c] * rad->el[best].area * row[j];   /* power arriving */
                double r = e->area > 0 ? e->rho[c] * p / e->area : 0;
                e->b[c] += r;
                du[j][c] += r;
                s->absorbed += p - r * e->area;
            }
        }
        for (c = 0; c < 3; c++) {
            s->escaped += du[best][c] * rad->el[best].area * (1 - sum);
            du[best][c] = 0;
        }
    }
    s->iterations = it;
    s->residual = s->emitted > 0 ? unshot / s->emitted : 0;
    s->converged = !(unshot > in->tol * s->emitted);
    s->balance = s->emitted - s->absorbed - s->escaped - unshot;
    for (c = 0; c < 3 && area > 0; c++) {
        double un = 0, amb;
        for (i = 0; i < n; i++)
            un += du[i][c] * rad->el[i].area;
        amb = un / area / (1 - rho_a[c] / area);
        for (i = 0; i < n; i++)
            rad->el[i].b[c] += rad->el[i].rho[c] * amb;
    }
done:
    ut__free(ctx, du);
    ut__free(ctx, row);
    return st;
}

ut_status ut__rad_solve(ut_context *ctx, ut_radiosity *rad, const ut__solve_in *in,
                        ut_radiosity_stats *s)
{
    double *F = NULL, t0 = ut__now_ms();
    ut_status st;
    if (in->solver == UT_RAD_SOLVER_PROGRESSIVE) {
        st = progressive(ctx, rad, in, s);
        s->solve_ms += ut__now_ms() - t0 - s->ff_ms;
        s->reciprocity = s->row_min = s->row_max = 0;
        return st;
    }
    if ((st = matrix(ctx, in->ff, rad->n_el, &F)) != UT_OK)
        return st;
    s->ff_ms += ut__now_ms() - t0;
    st = ut__rad_solve_matrix(ctx, rad, F, in, s);
    ut__free(ctx, F);
    return st;
}

ut_status ut__rad_solve_matrix(ut_context *ctx, ut_radiosity *rad, const double *F,
                               const ut__solve_in *in, ut_radiosity_stats *s)
{
    double t0 = ut__now_ms();
    ut_status st;
    ff_checks(rad, F, s);
    if (in->solver == UT_RAD_SOLVER_DIRECT)
        st = direct(ctx, rad, F, s);
    else
        st = sweeps(ctx, rad, F, in, s);
    if (st == UT_OK)
        energy(rad, F, s);
    s->solve_ms += ut__now_ms() - t0;
    return st;
}
