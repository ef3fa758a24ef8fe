/* tools/cli_tools.c: the utah commands that need no scene: hw (the machine models'
 * reports) and bench (runs the suites make bench built). */
#include "cli.h"
#include <limits.h>
#include <unistd.h>

/* utah hw tms34020|sgi-gtx|i860|vram [-W N -H N --bpp N --hz F]: each model's headline
 * figures beside the seed figures (docs/hardware.md). */
int cmd_hw(int argc, char **argv)
{
    ut_hw_vram_desc vd;
    ut_hw_figures f;
    ut_status st;
    const char *m = argc > 2 ? argv[2] : NULL;
    size_t i;
    int k;
    memset(&vd, 0, sizeof vd);
    if (!m || m[0] == '-')
        return usage_error("hw", "needs a report: tms34020 | sgi-gtx | i860 | vram%s", "");
    if (argc > 3 && strcmp(m, "vram") && (!strcmp(m, "tms34020") || !strcmp(m, "sgi-gtx") ||
                                          !strcmp(m, "i860")))
        return usage_error("hw", "the %s report takes no options: its figures are the published "
                           "cases (-W -H --bpp --hz are for the vram report)", m);
    for (k = 3; k < argc; k += 2) {   /* option, value */
        const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
        char *end = NULL;
        if (!v)
            return usage_error("hw", "'%s' needs a value", a);
        if (!strcmp(a, "-W") || !strcmp(a, "-H") || !strcmp(a, "--bpp")) {
            int n;
            if (!parse_int(v, 1, 16384, &n))
                return usage_error("hw", "bad value for %s", a);
            *(!strcmp(a, "-W") ? &vd.width : !strcmp(a, "-H") ? &vd.height : &vd.bpp) = n;
        } else if (!strcmp(a, "--hz")) {
            vd.hz = strtod(v, &end);
            if (end == v || *end || !(vd.hz > 0))
                return usage_error("hw", "bad value for %s", a);
        } else {
            return usage_error("hw", "unknown option '%s'", a);
        }
    }
    st = ut_hw_model_figures(m, &vd, &f);
    if (st == UT_ERR_ARG)
        return usage_error("hw", "unknown report '%s' (tms34020 | sgi-gtx | i860 | vram)", m);
    if (st != UT_OK)                    /* the flags' values: bad usage, as any bad value */
        return usage_error("hw", "%s: -W, -H, --bpp or --hz out of range for the model", m);
    printf("%-60s %14s %-9s %14s %8s\n", m, "model", "unit", "seed", "diff");
    for (i = 0; i < f.n; i++) {
        const ut_hw_figure *g = &f.f[i];
        char seed[48] = "-", diff[24] = "-";
        if (g->seed_lo != 0 || g->seed_hi != 0) {
            if (g->seed_lo == g->seed_hi)
                snprintf(seed, sizeof seed, "%.6g", g->seed_lo);
            else
                snprintf(seed, sizeof seed, "%.6g-%.6g", g->seed_lo, g->seed_hi);
            snprintf(diff, sizeof diff, "%+.1f%%", 100 * ut_hw_figure_rel_diff(g));
        }
        printf("%-60s %14.*f %-9s %14s %8s\n", g->what,
               g->model >= 1000 ? 0 : g->model >= 10 ? 2 : 4, g->model, g->unit, seed, diff);
    }
    return 0;
}

/* utah bench [SUITE] [--csv F] [--reps N]: run the speed-against-error programs that
 * `make bench` builds beside this binary (build/bench/bench_SUITE; all of them when SUITE is
 * omitted), passing the options through.  Exit 3 when they are not built. */
int cmd_bench(int argc, char **argv)
{
    static const char *const suites[] = { "parse", "io", "raster", "visibility", "texture",
                                          "tess", "ray", "hw", "fixed", "ref", "radiosity" };
    const char *suite = argc > 2 && argv[2][0] != '-' ? argv[2] : NULL;
    char dir[PATH_MAX], path[PATH_MAX + 64], cmd[4 * PATH_MAX];
    const char *slash = strrchr(argv[0], '/');
    size_t i, n = 0, ran = 0;
    int k, rc = 0;
    if (slash && (size_t)(slash - argv[0]) < sizeof dir) {
        memcpy(dir, argv[0], (size_t)(slash - argv[0]));
        dir[slash - argv[0]] = '\0';
    } else {
        strcpy(dir, ".");
    }
    for (i = 0; i < sizeof suites / sizeof suites[0]; i++) {
        size_t len;
        if (suite && strcmp(suite, suites[i]))
            continue;
        n++;
        snprintf(path, sizeof path, "%s/bench/bench_%s", dir, suites[i]);
        if (access(path, X_OK) != 0)
            continue;
        len = (size_t)snprintf(cmd, sizeof cmd, "'%s'", path);
        for (k = suite ? 3 : 2; k < argc && len < sizeof cmd; k++) {
            if (strchr(argv[k], '\'')) {
                fprintf(stderr, "utah bench: quotes in arguments are not supported\n");
                return EXIT_USAGE;
            }
            len += (size_t)snprintf(cmd + len, sizeof cmd - len, " '%s'", argv[k]);
        }
        if (len >= sizeof cmd)
            return EXIT_USAGE;
        ran++;
        if (system(cmd) != 0)
            rc = EXIT_BAD_INPUT;
    }
    if (suite && n == 0) {
        fprintf(stderr, "utah bench: unknown suite '%s' (parse io raster visibility texture tess "
                        "ray hw fixed ref)\n", suite);
        return EXIT_USAGE;
    }
    if (ran == 0) {
        fprintf(stderr, "utah bench: no bench programs beside %s: run 'make bench' first\n",
                argv[0]);
        return EXIT_MISSING;
    }
    return rc;
}
