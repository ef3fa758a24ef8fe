/* tools/cli_radiosity.c: the radiosity options of utah render --mode radiosity and utah
 * solve (docs/radiosity.md), their --stats fields, and utah solve SCENE -o OUT.utah|OUT.ply. */
#include "cli.h"

static const char *const ff_names[] = { "ray", "hemicube", "plane", "analytic", "ray" };
static const char *const solver_names[] = { "gauss-seidel", "jacobi", "gauss-seidel",
                                            "progressive", "direct" };

static bool pick(const char *v, const char *const *names, int n, int *out)
{
    int i;
    for (i = 1; v && i < n; i++)
        if (!strcmp(v, names[i])) {
            *out = i;
            return true;
        }
    return false;
}

int radiosity_opt(cli *c, const char *a, const char *v, bool *ok)
{
    ut_radiosity_opts *r = &c->o.radiosity;
    int k = 0;
    if (!strcmp(a, "--form-factors")) {
        if (!pick(v, ff_names, 5, &k)) {
            fprintf(stderr, "utah %s: unknown value for --form-factors: '%s' (expected one of: "
                    "hemicube plane analytic ray)\n", c->cmd, v ? v : "(none)");
            return EXIT_USAGE;
        }
        r->form_factors = (ut_ff_method)k;
    } else if (!strcmp(a, "--solver")) {
        if (!pick(v, solver_names, 5, &k)) {
            fprintf(stderr, "utah %s: unknown value for --solver: '%s' (expected one of: "
                    "jacobi gauss-seidel progressive direct)\n", c->cmd, v ? v : "(none)");
            return EXIT_USAGE;
        }
        r->solver = (ut_rad_solver)k;
    } else if (!strcmp(a, "--max-edge")) {
        *ok = parse_num(v, &r->max_edge) && r->max_edge > 0;
    } else if (!strcmp(a, "--patch-edge")) {
        *ok = parse_num(v, &r->patch_edge) && r->patch_edge > 0;
    } else if (!strcmp(a, "--tolerance")) {
        *ok = parse_num(v, &r->tolerance) && r->tolerance > 0 && r->tolerance < 1;
    } else if (!strcmp(a, "--ff-res")) {
        *ok = parse_int(v, 2, 4096, &r->resolution) && r->resolution % 2 == 0;
    } else if (!strcmp(a, "--samples")) {
        *ok = parse_int(v, 1, 4096, &r->samples);
    } else if (!strcmp(a, "--adapt")) {
        *ok = parse_num(v, &r->adapt) && r->adapt > 0;
    } else if (!strcmp(a, "--adapt-levels")) {
        *ok = parse_int(v, 1, 8, &r->adapt_levels);
    } else if (!strcmp(a, "--max-iterations")) {
        *ok = parse_int(v, 1, 100000000, &r->max_iterations);
    } else if (!strcmp(a, "--exposure")) {
        *ok = parse_num(v, &c->o.exposure) && fabs(c->o.exposure) <= 64;
    } else {
        return -1;
    }
    return 0;
}

void radiosity_json(jw *w, const ut_radiosity_opts *o, const ut_radiosity_stats *s)
{
    jw_object(w, "radiosity");
    jw_str(w, "form_factors", ff_names[o->form_factors <= UT_FF_RAY ? o->form_factors : 0]);
    jw_str(w, "solver", solver_names[o->solver <= UT_RAD_SOLVER_DIRECT ? o->solver : 0]);
    jw_int(w, "patches", (unsigned long)s->patches);
    jw_int(w, "elements", (unsigned long)s->elements);
    jw_int(w, "vertices", (unsigned long)s->vertices);
    jw_int(w, "t_vertices", (unsigned long)s->t_vertices);
    jw_int(w, "split", (unsigned long)s->split);
    jw_num(w, "form_factor_ms", s->ff_ms, 3);
    jw_num(w, "solve_ms", s->solve_ms, 3);
    jw_sint(w, "iterations", s->iterations);
    jw_numg(w, "residual", s->residual);
    jw_bool(w, "converged", s->converged);
    jw_numg(w, "reciprocity", s->reciprocity);
    jw_numg(w, "row_sum_min", s->row_min);
    jw_numg(w, "row_sum_max", s->row_max);
    jw_numg(w, "emitted", s->emitted);
    jw_numg(w, "absorbed", s->absorbed);
    jw_numg(w, "escaped", s->escaped);
    jw_numg(w, "balance", s->balance);
    jw_end(w);
}

void radiosity_warn(const cli *c, const ut_radiosity_stats *s)
{
    if (!s->converged && !c->quiet)
        fprintf(stderr, "utah %s: warning: the radiosity solve stopped after %d iterations at "
                "residual %.3g, above the tolerance (raise --max-iterations, or lower the "
                "reflectances)\n", c->cmd, s->iterations, s->residual);
}

static bool ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), k = strlen(tail);
    return n > k && !strcmp(s + n - k, tail);
}

int cmd_solve(ut_context *ctx, cli *c)
{
    ut_scene *sc = NULL;
    ut_radiosity *rad = NULL;
    ut_radiosity_stats s;
    ut_radiosity_opts o = c->o.radiosity;
    ut_status st;
    double t0 = now_ms();
    int rc;
    if (!c->scene || !c->out)
        return usage_error(c->cmd, "needs SCENE and -o OUT.utah|OUT.ply%s", "");
    if (!ends_with(c->out, ".utah") && !ends_with(c->out, ".ply"))
        return usage_error(c->cmd, "the output must be a .utah or .ply file, not '%s'", c->out);
    if ((rc = check_target(c->out, c->w.force)) != 0)
        return rc;
    if ((st = ut_scene_load(ctx, c->scene, &sc)) != UT_OK)
        return fail(ctx, st);
    if ((rc = scene_setup(ctx, c, sc)) != 0)
        return rc;
    if (!o.threads)
        o.threads = c->o.threads;
    st = ut_radiosity_solve(ctx, sc, &o, &rad, &s);
    if (st == UT_OK) {
        c->w.temp_fn = cli_temp_hook;
        st = ut_radiosity_write(rad, sc, c->out, &c->w);
    }
    ut_radiosity_free(rad);
    ut_scene_free(sc);
    if (st != UT_OK)
        return fail(ctx, st);
    radiosity_warn(c, &s);
    if (c->stats) {
        jw w;
        jw_begin(&w, stdout);
        jw_str(&w, "input", c->scene);
        jw_str(&w, "output", c->out);
        jw_num(&w, "total_ms", now_ms() - t0, 3);
        radiosity_json(&w, &o, &s);
        jw_end(&w);
    }
    return 0;
}
