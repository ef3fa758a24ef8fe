/* bench/bench_radiosity.c: radiosity (docs/radiosity.md) in a closed unit box, white walls
 * (rho 0.7), one red and one green wall, the middle of the ceiling's 3 x 3 tiles emitting.  The
 * box is convex, so the analytic form factors' direct (LU) solve on the same elements is the
 * reference:
 * error = RMS over elements of |B - B_ref| / mean B_ref.  Rows: each form-factor method with
 * Gauss-Seidel at three element sizes, 1 and 2 threads; hemicube and plane at N = 16, 64,
 * 256; each solver with analytic form
 * factors; progressive refinement's error against time as its tolerance falls.  Times are the
 * whole ut_radiosity_solve (meshing, form factors, solve): median, min, max of --reps runs.
 * Display rows: solve and draw (--mode radiosity, --mode ray --radiosity), image error. */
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
    for (e = 0; e < 3; e++)
        free(r[e].b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
