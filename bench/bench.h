/* bench/bench.h: the timing harness of `make bench`: each row is the median, min and max of
 * at least 5 repetitions, printed as a table row and appended to --csv FILE if given (RFC 4180
 * CSV; tools/report.sh plots it).
 * Header-only (static functions) so each bench program is one file. */
#ifndef UT_BENCH_H
#define UT_BENCH_H
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct bench_ctx {
    FILE *csv;
    int   reps;
} bench_ctx;

static double bench_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* --csv FILE (appends; writes the header if the file is new), --reps N (>= 5). */
static void bench_init(bench_ctx *b, int argc, char **argv)
{
    int i;
    b->csv = NULL;
    b->reps = 5;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--csv") && i + 1 < argc) {
            FILE *t = fopen(argv[++i], "r");
            int fresh = !t;
            if (t)
                fclose(t);
            b->csv = fopen(argv[i], "a");
            if (!b->csv) {
                fprintf(stderr, "bench: cannot open %s\n", argv[i]);
                exit(1);
            }
            if (fresh)
                fprintf(b->csv, "suite,row,median_ms,min_ms,max_ms,reps,throughput,unit,error,"
                                "error_unit\n");
        } else if (!strcmp(argv[i], "--reps") && i + 1 < argc) {
            b->reps = atoi(argv[++i]);
            if (b->reps < 5)
                b->reps = 5;
        }
    }
}

static int bench_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

typedef struct bench_result { double median, min, max; } bench_result;

static bench_result bench_stats(double *t, int n)
{
    bench_result r;
    qsort(t, (size_t)n, sizeof *t, bench_cmp);
    r.min = t[0];
    r.max = t[n - 1];
    r.median = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
    return r;
}

/* A physical limit: the times of reps (at most 64) memcpy calls of bytes between two
 * buffers touched before (all zeros when they cannot be had). */
static inline bench_result bench_memcpy_limit(size_t bytes, int reps)
{
    double t[64];
    char *a = malloc(bytes), *b = malloc(bytes);
    int r;
    reps = reps < 1 ? 1 : reps > 64 ? 64 : reps;
    if (!a || !b) {
        free(a);
        free(b);
        memset(t, 0, sizeof t);
        return bench_stats(t, reps);
    }
    memset(a, 1, bytes);
    memset(b, 2, bytes);
    for (r = 0; r < reps; r++) {
        double t0 = bench_now_ms();
        memcpy(b, a, bytes);
        t[r] = bench_now_ms() - t0;
        a[r % bytes] = b[(r * 7) % bytes];       /* keep the copies observable */
    }
    free(a);
    free(b);
    return bench_stats(t, reps);
}

static void bench_header(const char *suite)
{
    printf("\n== %s ==\n%-44s %10s %10s %10s %12s %-8s %12s\n", suite, "row", "median ms",
           "min ms", "max ms", "throughput", "unit", "error");
}

/* A CSV field, then sep (0: none): quoted when it holds a comma, a quote or a newline, a
 * quote doubled (RFC 4180; row names such as "fixed gouraud, C 1T" hold commas). */
static void bench_csv_field(FILE *f, const char *s, int sep)
{
    if (strpbrk(s, ",\"\n")) {
        fputc('"', f);
        for (; *s; s++) {
            if (*s == '"')
                fputc('"', f);
            fputc(*s, f);
        }
        fputc('"', f);
    } else {
        fputs(s, f);
    }
    if (sep)
        fputc(sep, f);
}

/* One row: work = units of work per repetition for throughput (e.g. MB): thr = work/median s.
 * err < 0 prints "-" (no error figure applies, e.g. lossless I/O). */
static void bench_row(bench_ctx *b, const char *suite, const char *row, bench_result r,
                      double work, const char *unit, double err, const char *err_unit)
{
    double thr = r.median > 0 ? work / (r.median / 1e3) : 0;
    char e[32];
    if (err < 0)
        snprintf(e, sizeof e, "-");
    else
        snprintf(e, sizeof e, "%.3g %s", err, err_unit);
    printf("%-44s %10.3f %10.3f %10.3f %12.2f %-8s %12s\n", row, r.median, r.min, r.max, thr,
           unit, e);
    if (b->csv) {
        bench_csv_field(b->csv, suite, ',');
        bench_csv_field(b->csv, row, ',');
        fprintf(b->csv, "%.4f,%.4f,%.4f,%d,%.4f,", r.median, r.min, r.max, b->reps, thr);
        bench_csv_field(b->csv, unit, ',');
        fprintf(b->csv, "%.6g,", err);
        bench_csv_field(b->csv, err_unit ? err_unit : "", '\n');
    }
    fflush(stdout);
}
#endif
