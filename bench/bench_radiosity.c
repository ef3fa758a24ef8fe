/* bench/bench_radiosity.c: radiosity (docs/radiosity.md) in a closed unit box, white walls
 * (rho 0.7), one red and one green wall, the middle of the ceiling's 3 x 3 tiles emitting.  The
 * box is convex, so the analytic form factors' direct (LU) solve on the same elements is the
 * reference:
 * error = RMS over elements of |B - B_ref| / mean B_ref.  Rows: each form-factor method with
 * Gauss-Seidel at three element sizes, 1 and 2 threads; hemicube and plane at N = 16, 64,
 * 256; each solver with analytic form
 * factors; progressive refinement's error against time as its tolerance falls.  Times are the
 * whole ut_radiosity_solve (meshing, form factors, solve): median, min, max of --reps runs.
 * Display rows: solve and draw (--mode radiosity, --mode ray --radiosity), image error.
 * The Cornell rows: scenes/cornell.utah solved and drawn with --aa area against Mitsuba 3's
 * reference (docs/cornell.md), per form-factor method, solver, element size and thread count,
 * with the target line against bench/cornell_mitsuba.tsv (`bench_radiosity cornell`: those
 * rows only). */
#include "bench.h"
#include "utah.h"
#include <math.h>

static void quad(char *buf, size_t cap, const double p[3], const double a[3], const double b[3])
{
    size_t n = strlen(buf);
    snprintf(buf + n, cap - n,
             "triangle %g %g %g  %g %g %g  %g %g %g\ntriangle %g %g %g  %g %g %g  %g %g %g\n",
             p[0], p[1], p[2], p[0] + a[0], p[1] + a[1], p[2] + a[2],
             p[0] + a[0] + b[0], p[1] + a[1] + b[1], p[2] + a[2] + b[2],
             p[0], p[1], p[2], p[0] + a[0] + b[0], p[1] + a[1] + b[1], p[2] + a[2] + b[2],
             p[0] + b[0], p[1] + b[1], p[2] + b[2]);
}

/* The unit box with inward walls; the ceiling is 3 x 3 tiles, the middle one the emitter,
 * so the enclosure stays convex and unoccluded (the analytic form factors are exact). */
static void box_text(char *buf, size_t cap)
{
    static const double P[6][3] = { { 0, 0, 0 }, { 0, 1, 0 }, { 0, 0, 0 }, { 1, 0, 0 },
                                    { 0, 0, 0 }, { 0, 0, 1 } };
    static const double A[6][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 },
                                    { 1, 0, 0 }, { 0, 1, 0 } };
    static const double B[6][3] = { { 1, 0, 0 }, { 0, 0, 1 }, { 0, 0, 1 }, { 0, 1, 0 },
                                    { 0, 1, 0 }, { 1, 0, 0 } };
    static const char *mat[6] = { "material w reflectance 0.7 0.7 0.7", "",
                                  "material r reflectance 0.7 0.1 0.1",
                                  "material g reflectance 0.1 0.7 0.1", "use w", "" };
    int i, u, v;
    buf[0] = 0;
    for (i = 0; i < 6; i++) {
        size_t n = strlen(buf);
        snprintf(buf + n, cap - n, "%s\n", mat[i]);
        if (i != 1) {
            quad(buf, cap, P[i], A[i], B[i]);
            continue;
        }
        for (u = 0; u < 3; u++)
            for (v = 0; v < 3; v++) {
                const double p[3] = { u / 3.0, 1, v / 3.0 }, a[3] = { 1 / 3.0, 0, 0 };
                const double b[3] = { 0, 0, 1 / 3.0 };
                n = strlen(buf);
                snprintf(buf + n, cap - n, "%s\n", u == 1 && v == 1 ? "use e" : "use w");
                quad(buf, cap, p, a, b);
            }
    }
}

typedef struct ref { double *b; size_t n; double mean; } ref;

static double error_of(const ut_radiosity *rad, const ref *r)
{
    size_t i, n = ut_radiosity_elements(rad);
    double s = 0;
    if (n != r->n || !(r->mean > 0))
        return -1;
    for (i = 0; i < n; i++) {
        ut_vec3d b;
        ut_radiosity_element(rad, i, &b, NULL, NULL);
        s += (b.x - r->b[3 * i]) * (b.x - r->b[3 * i]) + (b.y - r->b[3 * i + 1]) *
             (b.y - r->b[3 * i + 1]) + (b.z - r->b[3 * i + 2]) * (b.z - r->b[3 * i + 2]);
    }
    return sqrt(s / (3.0 * n)) / r->mean;
}

static ut_radiosity *solve(ut_context *ctx, const ut_scene *sc, const ut_radiosity_opts *o,
                           ut_radiosity_stats *st)
{
    ut_radiosity *rad = NULL;
    if (ut_radiosity_solve(ctx, sc, o, &rad, st) != UT_OK) {
        fprintf(stderr, "bench_radiosity: %s\n", ut_last_error(ctx));
        exit(1);
    }
    return rad;
}

static void make_ref(ut_context *ctx, const ut_scene *sc, double edge, ref *r)
{
    ut_radiosity_opts o;
    ut_radiosity *rad;
    size_t i;
    memset(&o, 0, sizeof o);
    o.form_factors = UT_FF_ANALYTIC;
    o.solver = UT_RAD_SOLVER_DIRECT;
    o.max_edge = edge;
    rad = solve(ctx, sc, &o, NULL);
    r->n = ut_radiosity_elements(rad);
    r->b = malloc(3 * r->n * sizeof *r->b);
    if (!r->b)
        exit(1);
    for (i = 0, r->mean = 0; i < r->n; i++) {
        ut_vec3d b;
        ut_radiosity_element(rad, i, &b, NULL, NULL);
        r->b[3 * i] = b.x, r->b[3 * i + 1] = b.y, r->b[3 * i + 2] = b.z;
        r->mean += (b.x + b.y + b.z) / (3.0 * r->n);
    }
    ut_radiosity_free(rad);
}

static void row(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const ut_radiosity_opts *o,
                const ref *r, const char *what)
{
    static const char *ff[] = { "ray", "hemicube", "plane", "analytic", "ray" };
    static const char *sv[] = { "gauss-seidel", "jacobi", "gauss-seidel", "progressive",
                                "direct" };
    double t[64], err = -1;
    ut_radiosity_stats st;
    char label[128];
    int k, reps = b->reps < 64 ? b->reps : 64;
    for (k = 0; k < reps; k++) {
        double t0 = bench_now_ms();
        ut_radiosity *rad = solve(ctx, sc, o, &st);
        t[k] = bench_now_ms() - t0;
        if (k == 0)
            err = error_of(rad, r);
        ut_radiosity_free(rad);
    }
    snprintf(label, sizeof label, "%s %s/%s %lu el %dt it %d", what, ff[o->form_factors],
             sv[o->solver], (unsigned long)st.elements, o->threads, st.iterations);
    bench_row(b, "radiosity", label, bench_stats(t, reps), (double)st.elements, "el/s", err,
              "rel rms");
}

/* The image of sc with o (RGBAF32, 128 x 128), and its time. */
static ut_image *draw(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o, double *ms)
{
    ut_image *img = NULL;
    double t0 = bench_now_ms();
    if (ut_image_create(ctx, 128, 128, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK ||
        ut_render(ctx, sc, o, img, NULL) != UT_OK) {
        fprintf(stderr, "bench_radiosity: %s\n", ut_last_error(ctx));
        exit(1);
    }
    *ms = bench_now_ms() - t0;
    return img;
}

/* RMS over pixels and channels of a - b, over the mean of b. */
static double image_error(const ut_image *a, const ut_image *b)
{
    double s = 0, m = 0;
    int x, y, k;
    for (y = 0; y < 128; y++)
        for (x = 0; x < 128; x++) {
            float pa[4], pb[4];
            ut_image_get(a, x, y, pa);
            ut_image_get(b, x, y, pb);
            for (k = 0; k < 3; k++) {
                s += ((double)pa[k] - pb[k]) * ((double)pa[k] - pb[k]);
                m += pb[k];
            }
        }
    return m > 0 ? sqrt(s / (3.0 * 128 * 128)) / (m / (3.0 * 128 * 128)) : -1;
}

/* Drawing the solution, solve included: --mode radiosity (screen-linear and perspective-
 * correct colours) and the two-pass --mode ray --radiosity, against the perspective-correct
 * raster image of the direct solve (analytic form factors, LU) of the same elements. */
static void display_rows(bench_ctx *b, ut_context *ctx, const ut_scene *sc)
{
    static const char *what[3] = { "raster", "raster persp", "ray --radiosity" };
    ut_render_opts o, ro;
    ut_image *want;
    double t[64], ms;
    int k, i, reps = b->reps < 64 ? b->reps : 64;
    memset(&ro, 0, sizeof ro);
    ro.mode = UT_MODE_RADIOSITY;
    ro.threads = 1;
    ro.raster.perspective_color = true;
    ro.radiosity.form_factors = UT_FF_ANALYTIC;
    ro.radiosity.solver = UT_RAD_SOLVER_DIRECT;
    ro.radiosity.max_edge = 0.25;
    want = draw(ctx, sc, &ro, &ms);
    for (i = 0; i < 3; i++) {
        double err = -1;
        char label[96];
        o = ro;
        o.radiosity.solver = UT_RAD_SOLVER_GAUSS_SEIDEL;
        o.radiosity.tolerance = 1e-6;
        o.raster.perspective_color = i == 1;
        if (i == 2) {
            o.mode = UT_MODE_RAY;
            o.ray.radiosity = true;
        }
        for (k = 0; k < reps; k++) {
            ut_image *img = draw(ctx, sc, &o, &t[k]);
            if (k == 0)
                err = image_error(img, want);
            ut_image_free(img);
        }
        snprintf(label, sizeof label, "display %s 128x128 analytic/gauss-seidel 1t", what[i]);
        bench_row(b, "radiosity", label, bench_stats(t, reps), 128.0 * 128.0, "px/s", err,
                  "rel rms");
    }
    ut_image_free(want);
}

/* ---- the Cornell box against Mitsuba 3's reference (docs/cornell.md) ---- */

typedef struct cref {
    float *px;                 /* 256 x 256 RGB of the reference */
    unsigned char *light;      /* 1: the emitter or within 2 px of it */
    int w, h;
    double noise;              /* the reference's own noise, relative to mean_all */
    double mean_all;           /* the reference's mean over every pixel and channel */
} cref;

/* The reference image, its noise figure and its emitter mask (R above 1: the light, 150
 * times brighter than any wall, dilated by 2 px).  false when a file is missing. */
static bool cornell_ref(ut_context *ctx, cref *r)
{
    ut_image *img = NULL;
    const float *d;
    FILE *f;
    char line[256];
    int x, y, i, j;
    memset(r, 0, sizeof *r);
    if (ut_image_read(ctx, "test/data/cornell_ref_256.exr", &img) != UT_OK)
        return false;
    if (ut_image_format(img) != UT_PIXEL_FORMAT_RGBAF32) {
        ut_image_free(img);
        return false;
    }
    r->w = ut_image_width(img);
    r->h = ut_image_height(img);
    r->px = malloc((size_t)r->w * r->h * 3 * sizeof *r->px);
    r->light = calloc((size_t)r->w * r->h, 1);
    d = ut_image_data(img);
    for (i = 0; r->px && r->light && i < r->w * r->h; i++) {
        for (j = 0; j < 3; j++)
            r->mean_all += r->px[3 * i + j] = d[4 * i + j];
        if (d[4 * i] > 1)
            for (y = i / r->w - 2; y <= i / r->w + 2; y++)
                for (x = i % r->w - 2; x <= i % r->w + 2; x++)
                    if (x >= 0 && y >= 0 && x < r->w && y < r->h)
                        r->light[y * r->w + x] = 1;
    }
    ut_image_free(img);
    r->mean_all /= 3.0 * r->w * r->h;
    if ((f = fopen("test/data/cornell_ref_256.txt", "r")) != NULL) {
        while (fgets(line, sizeof line, f))
            if (sscanf(line, "relative_noise %lf", &r->noise) == 1)
                break;
        fclose(f);
    }
    return r->px && r->light && r->noise > 0;
}

/* Relative RMSE of img against the reference (R, G, B): over every pixel with the
 * reference's noise taken out in quadrature (noise-free), or (no_light) off the emitter mask,
 * relative to the mean there, the reference's noise included (an upper bound: the noise
 * figure is the whole image's, most of it on the light's edges, so it cannot be rescaled). */
static double cornell_err(const cref *r, ut_image *img, bool no_light)
{
    const float *a = ut_image_data(img);
    double sse = 0, sum = 0, e, s;
    long n = 0;
    int i, j;
    for (i = 0; i < r->w * r->h; i++) {
        if (no_light && r->light[i])
            continue;
        for (j = 0; j < 3; j++) {
            double t = a[4 * i + j] - r->px[3 * i + j];
            sse += t * t;
            sum += r->px[3 * i + j];
            n++;
        }
    }
    if (!n || !(sum > 0))
        return 0;
    e = sqrt(sse / n) / (sum / n);
    if (no_light)
        return e;      /* the reference's noise lies mostly on the light's edges: kept in */
    s = r->noise * r->mean_all / (sum / n);
    return sqrt(e * e > s * s ? e * e - s * s : 0);
}

/* Mitsuba 3's CPU (or wall) seconds on one thread to a noise-free relative RMSE of target,
 * from bench/cornell_mitsuba.tsv: log-log interpolation between its rows, past the last one
 * the path tracer's t^(-1/2).  0 when the file is missing. */
static double mitsuba_s(double target, bool wall_s)
{
    FILE *f = fopen("bench/cornell_mitsuba.tsv", "r");
    char line[512];
    double pt = 0, pe = 0, t = 0;
    if (!f)
        return 0;
    while (fgets(line, sizeof line, f)) {
        double spp, th, wall, cpu, e, en;
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf %lf", &spp, &th, &wall, &cpu,
                                     &e, &en) != 6 || th != 1 || !(cpu > 0 && en > 0))
            continue;
        if (wall_s)
            cpu = wall;
        if (pt > 0 && pe >= target && en <= target) {
            t = exp(log(pt) + (log(target) - log(pe)) * (log(cpu) - log(pt)) /
                                  (log(en) - log(pe)));
            break;
        }
        pt = cpu;
        pe = en;
    }
    fclose(f);
    if (t == 0 && pt > 0)
        t = pe <= target ? pt : pt * (pe / target) * (pe / target);
    return t;
}

typedef struct crow {
    const char *name;
    ut_ff_method ff;
    ut_rad_solver solver;
    double edge;
    int samples, threads;
    double patch_edge, adapt;      /* substructuring and adaptive subdivision; 0: off */
    int adapt_levels;
} crow;

/* One setting: the solve and the --aa area render at 256 x 256, wall time (median of up to
 * 3 runs) and process CPU seconds; two rows, the whole image's error and the error off the
 * emitter.  Returns the CPU seconds of the last run, *err the whole image's error, *wall
 * the median wall seconds. */
static double cornell_row(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const cref *r,
                          const crow *c, double *err, double *wall)
{
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img = NULL;
    double t[3], cpu = 0, e0 = -1, e1 = -1;
    char label[128];
    int k, reps = b->reps < 3 ? b->reps : 3;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RADIOSITY;
    o.width = r->w;
    o.height = r->h;
    o.threads = c->threads;
    o.raster.aa = UT_AA_AREA;
    o.radiosity.form_factors = c->ff;
    o.radiosity.solver = c->solver;
    o.radiosity.max_edge = c->edge;
    o.radiosity.samples = c->samples;
    o.radiosity.resolution = 32;
    o.radiosity.threads = c->threads;
    o.radiosity.patch_edge = c->patch_edge;
    o.radiosity.adapt = c->adapt;
    o.radiosity.adapt_levels = c->adapt_levels;
    memset(&st, 0, sizeof st);
    if (ut_image_create(ctx, r->w, r->h, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK)
        return 0;
    for (k = 0; k < reps; k++) {
        double t0 = bench_now_ms();
        clock_t c0 = clock();
        if (ut_render(ctx, sc, &o, img, &st) != UT_OK) {
            fprintf(stderr, "bench_radiosity: cornell: %s\n", ut_last_error(ctx));
            ut_image_free(img);
            return 0;
        }
        cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
        t[k] = bench_now_ms() - t0;
    }
    e0 = cornell_err(r, img, false);
    e1 = cornell_err(r, img, true);
    ut_image_free(img);
    snprintf(label, sizeof label, "cornell %s %lu el %lu pat %dt cpu %.2fs", c->name,
             (unsigned long)st.radiosity.elements, (unsigned long)st.radiosity.patches,
             c->threads, cpu);
    *wall = bench_stats(t, reps).median / 1000;
    bench_row(b, "radiosity", label, bench_stats(t, reps), (double)st.radiosity.elements,
              "el/s", e0, "rel rmse");
    snprintf(label, sizeof label, "cornell %s %dt, no emitter", c->name, c->threads);
    bench_row(b, "radiosity", label, bench_stats(t, reps), (double)st.radiosity.elements,
              "el/s", e1, "rel rmse");
    *err = e0;
    return cpu;
}

static void cornell(bench_ctx *b, ut_context *ctx)
{
    static const crow rows[] = {
        { "ray4/gs e120", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 120, 4, 1, 0, 0, 0 },
        { "ray4/gs e70", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 4, 1, 0, 0, 0 },
        { "ray4/gs e70", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 4, 2, 0, 0, 0 },
        { "ray16/gs e70", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 16, 1, 0, 0, 0 },
        { "ray4/jacobi e70", UT_FF_RAY, UT_RAD_SOLVER_JACOBI, 70, 4, 1, 0, 0, 0 },
        { "ray4/prog e70", UT_FF_RAY, UT_RAD_SOLVER_PROGRESSIVE, 70, 4, 1, 0, 0, 0 },
        { "hemi32/gs e70", UT_FF_HEMICUBE, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 0, 1, 0, 0, 0 },
        { "analytic/gs e70", UT_FF_ANALYTIC, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 0, 1, 0, 0, 0 },
        { "ray4/gs e50", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 50, 4, 1, 0, 0, 0 },
        { "ray4/gs e50", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 50, 4, 2, 0, 0, 0 },
        { "hemi32/gs e50", UT_FF_HEMICUBE, UT_RAD_SOLVER_GAUSS_SEIDEL, 50, 0, 1, 0, 0, 0 },
        { "ray4/gs e35", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 35, 4, 1, 0, 0, 0 },
        /* substructured: patches of edge p over elements of edge e, adaptive passes a */
        { "sub p140 e70 a.03x1", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 70, 4, 1, 140, 0.03, 1 },
        { "sub p140 e35", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 35, 4, 1, 140, 0, 0 },
        { "sub p70 e35", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 35, 4, 1, 70, 0, 0 },
        { "sub p70 e35 a.02x2", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 35, 4, 1, 70, 0.02, 2 },
        { "sub p100 e25 a.02x2", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 25, 4, 1, 100, 0.02, 2 },
        { "sub p100 e25 a.02x2", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 25, 4, 2, 100, 0.02, 2 },
        { "sub p70 e17.5", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 17.5, 4, 1, 70, 0, 0 },
        { "sub p70 e17.5 a.02x1", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 17.5, 4, 1, 70, 0.02, 1 },
        { "sub p70 e17.5 a.02x1", UT_FF_RAY, UT_RAD_SOLVER_GAUSS_SEIDEL, 17.5, 4, 2, 70, 0.02, 1 },
    };
    ut_scene *sc = NULL;
    cref r;
    double best_e = INFINITY, best_t = 0, best_w = 0, mit = mitsuba_s(0.02, false);
    double mit_w = mitsuba_s(0.02, true);
    char rt[64];
    size_t i;
    if (!cornell_ref(ctx, &r) || ut_scene_load(ctx, "scenes/cornell.utah", &sc) != UT_OK) {
        printf("radiosity: cornell: skipped: the reference (test/data/cornell_ref_256.exr, "
               "OpenEXR) or scenes/cornell.utah cannot be read\n");
        free(r.px);
        free(r.light);
        return;
    }
    bench_header("radiosity: Cornell box, 256 x 256, --aa area; error = noise-free relative "
                 "RMSE against Mitsuba 3 (3072 spp, its noise taken out); cpu: process CPU s");
    for (i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        double e, w = 0, t = cornell_row(b, ctx, sc, &r, &rows[i], &e, &w);
        if (rows[i].threads == 1 && t > 0 && e <= 0.02 && (best_t == 0 || t < best_t))
            best_t = t, best_w = w;
        if (rows[i].threads == 1 && t > 0 && e < best_e)
            best_e = e;
    }
    if (best_t > 0)
        snprintf(rt, sizeof rt, "%.2f (wall %.2f)", best_t, best_w);
    else
        snprintf(rt, sizeof rt, "no row within 2 %%, the best %.3f", best_e);
    printf("Cornell box within 2 %% RMSE of the path-traced reference in less time than "
           "Mitsuba 3 needs for the same error: %s (compared in CPU s on 1 thread: radiosity "
           "%s, Mitsuba %.0f (wall %.0f) from bench/cornell_mitsuba.tsv)\n",
           best_t > 0 && mit > 0 && best_t < mit && best_w < mit_w ? "MET" : "NOT MET", rt, mit,
           mit_w);
    ut_scene_free(sc);
    free(r.px);
    free(r.light);
}

int main(int argc, char **argv)
{
    static const double edges[3] = { 0.5, 0.25, 0.125 };
    static const ut_ff_method ffs[4] = { UT_FF_ANALYTIC, UT_FF_RAY, UT_FF_HEMICUBE,
                                         UT_FF_PLANE };
    static const ut_rad_solver svs[4] = { UT_RAD_SOLVER_JACOBI, UT_RAD_SOLVER_GAUSS_SEIDEL,
                                          UT_RAD_SOLVER_PROGRESSIVE, UT_RAD_SOLVER_DIRECT };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    char text[16384];
    ref r[3];
    int e, f, th, s;
    bench_init(&b, argc, argv);
    strcpy(text, "camera from 0.47 0.52 0.05 at 0.5 0.5 1 up 0 1 0 angle 90 hither 0.01\n"
           "material e reflectance 0 0 0 emit 10 10 10\n");
    box_text(text + strlen(text), sizeof text - strlen(text));
    if (ut_context_create(NULL, &ctx) != UT_OK ||
        ut_scene_load_memory(ctx, "box.utah", text, strlen(text), &sc) != UT_OK) {
        printf("radiosity: skipped: %s\n", ctx ? ut_last_error(ctx) : "no context");
        ut_context_destroy(ctx);
        return 0;
    }
    if (!strcmp(argv[argc - 1], "cornell")) {    /* the Cornell rows only */
        cornell(&b, ctx);
        ut_scene_free(sc);
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("radiosity: closed box with a ceiling emitter; error = RMS |B - B_direct| / "
                 "mean B (direct: analytic form factors, LU, same elements)");
    for (e = 0; e < 3; e++)
        make_ref(ctx, sc, edges[e], &r[e]);
    for (e = 0; e < 3; e++)
        for (f = 0; f < 4; f++)
            for (th = 1; th <= 2; th++) {
                ut_radiosity_opts o;
                memset(&o, 0, sizeof o);
                o.form_factors = ffs[f];
                o.solver = UT_RAD_SOLVER_GAUSS_SEIDEL;
                o.max_edge = edges[e];
                o.threads = th;
                o.tolerance = 1e-6;
                row(&b, ctx, sc, &o, &r[e], "ff");
            }
    for (s = 16; s <= 256; s *= 4) {           /* the item buffers' aliasing against N */
        for (f = 2; f < 4; f++) {
            ut_radiosity_opts o;
            char what[32];
            memset(&o, 0, sizeof o);
            o.form_factors = ffs[f];
            o.resolution = s;
            o.max_edge = edges[1];
            o.threads = 1;
            o.tolerance = 1e-6;
            snprintf(what, sizeof what, "N %d", s);
            row(&b, ctx, sc, &o, &r[1], what);
        }
    }
    for (s = 0; s < 4; s++) {
        ut_radiosity_opts o;
        memset(&o, 0, sizeof o);
        o.form_factors = UT_FF_ANALYTIC;
        o.solver = svs[s];
        o.max_edge = edges[1];
        o.threads = 1;
        o.tolerance = 1e-6;
        row(&b, ctx, sc, &o, &r[1], "solver");
    }
    for (s = 1; s <= 5; s++) {
        ut_radiosity_opts o;
        char what[32];
        memset(&o, 0, sizeof o);
        o.form_factors = UT_FF_ANALYTIC;
        o.solver = UT_RAD_SOLVER_PROGRESSIVE;
        o.max_edge = edges[2];
        o.threads = 1;
        o.tolerance = pow(10, -s);
        snprintf(what, sizeof what, "tol 1e-%d", s);
        row(&b, ctx, sc, &o, &r[2], what);
    }
    display_rows(&b, ctx, sc);
    cornell(&b, ctx);
    for (e = 0; e < 3; e++)
        free(r[e].b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
