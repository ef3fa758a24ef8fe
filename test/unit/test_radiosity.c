/* test/unit/test_radiosity.c: the radiosity solver (docs/radiosity.md) against closed forms:
 * the point-to-polygon contour integral against the differential-area-to-rectangle and
 * -to-disc formulas; element sums of it against the parallel and perpendicular rectangle
 * formulas (Howell's catalogue, C-11 and C-14); hemicube and plane converging on them as N
 * grows; ray visibility against a full blocker; solvers against hand-solved systems and the
 * uniform closed box B = E / (1 - rho); energy balance; the hard cases (no emitter, rho 0,
 * rho 1, zero-area and sliver triangles, coplanar patches); the .utah syntax; substructuring
 * against the uniform box and the full-matrix solve, the same bytes at any thread count,
 * buried elements and outline cuts. */
#include "helpers.h"
#include "radiosity/radiosity.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ".utah" text of a quad p0, p0 + e1, p0 + e1 + e2, p0 + e2 (front: e1 x e2) */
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

/* The unit cube's six walls facing in; wall 0 (the floor) gets material mats[0], etc. */
static void cube(char *buf, size_t cap, const char *const mats[6])
{
    static const double P[6][3] = { { 0, 0, 0 }, { 0, 1, 0 }, { 0, 0, 0 }, { 1, 0, 0 },
                                    { 0, 0, 0 }, { 0, 0, 1 } };
    static const double A[6][3] = { { 0, 0, 1 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 },
                                    { 1, 0, 0 }, { 0, 1, 0 } };
    static const double B[6][3] = { { 1, 0, 0 }, { 0, 0, 1 }, { 0, 0, 1 }, { 0, 1, 0 },
                                    { 0, 1, 0 }, { 1, 0, 0 } };
    int w;
    for (w = 0; w < 6; w++) {
        size_t n = strlen(buf);
        snprintf(buf + n, cap - n, "%s\n", mats[w]);
        quad(buf, cap, P[w], A[w], B[w]);
    }
}

static ut_radiosity *solve(ut_context *ctx, const char *text, const ut_radiosity_opts *o,
                           ut_radiosity_stats *s)
{
    ut_scene *sc = th_load_ok(ctx, "r.utah", text);
    ut_radiosity *rad = NULL;
    ut_status st = ut_radiosity_solve(ctx, sc, o, &rad, s);
    if (st != UT_OK)
        print_error("solve: %s\n", ut_last_error(ctx));
    assert_int_equal(st, UT_OK);
    ut_scene_free(sc);
    return rad;
}

/* Form factor from the elements of patch p to those of patch q: sum_k A_k sum_m F_km / A_p. */
static double patch_ff_n(ut_context *ctx, ut_radiosity *rad, ut_ff_method m, int res,
                         int samples, size_t p, size_t q)
{
    ut__ffctx f;
    double *row = malloc(rad->n_el * sizeof *row), sum = 0, area = 0;
    size_t i, j;
    assert_non_null(row);
    assert_int_equal(ut__ff_init(ctx, &f, rad, m, res, samples, 1), UT_OK);
    for (i = 0; i < rad->n_el; i++) {
        if (rad->el[i].patch != p)
            continue;
        assert_int_equal(ut__ff_row(ctx, &f, i, row), UT_OK);
        for (j = 0; j < rad->n_el; j++)
            if (rad->el[j].patch == q)
                sum += rad->el[i].area * row[j];
        area += rad->el[i].area;
    }
    ut__ff_free(ctx, &f);
    free(row);
    return sum / area;
}

static double patch_ff(ut_context *ctx, ut_radiosity *rad, ut_ff_method m, int res, size_t p,
                       size_t q)
{
    return patch_ff_n(ctx, rad, m, res, 16, p, q);
}

/* dA at a corner of an a x b rectangle, parallel, at distance c (Howell B-3) */
static void test_point_polygon(void **state)
{
    double a = 1.3, b = 0.7, c = 0.9, A = a / c, B = b / c, want, got;
    ut_vec3d q[4] = { { 0, 0, c }, { a, 0, c }, { a, b, c }, { 0, b, c } }, disc[256];
    ut_vec3d p = { 0, 0, 0 }, n = { 0, 0, 1 }, tilt = { 0, 0, -1 };
    double R = 0.8, h = 0.6;
    int k;
    (void)state;
    want = (A / sqrt(1 + A * A) * atan(B / sqrt(1 + A * A)) +
            B / sqrt(1 + B * B) * atan(A / sqrt(1 + B * B))) / (2 * PI);
    got = ut_ff_point_polygon(p, n, q, 4);
    print_message("dA-rectangle: %.15f want %.15f\n", got, want);
    assert_true(fabs(got - want) < 1e-13);
    assert_true(ut_ff_point_polygon(p, tilt, q, 4) == 0);        /* behind the plane */
    {   /* edge-on: the polygon lies in the plane of dA */
        ut_vec3d flat[3] = { { 1, 0, 0 }, { 2, 0, 0 }, { 1, 1, 0 } };
        assert_true(ut_ff_point_polygon(p, n, flat, 3) == 0);
    }
    /* coaxial disc radius R at height h: R^2 / (R^2 + h^2); a regular 256-gon inscribed
     * has the area fraction sin(2 pi / 256) / (2 pi / 256) of the disc and, to first order,
     * the form factor of the disc of that area */
    for (k = 0; k < 256; k++)
        disc[k] = ut_v3d(R * cos(2 * PI * k / 256), R * sin(2 * PI * k / 256), h);
    {
        double r2 = R * R * sin(2 * PI / 256) / (2 * PI / 256);
        want = r2 / (r2 + h * h);
    }
    got = ut_ff_point_polygon(p, n, disc, 256);
    print_message("dA-disc: %.9f want %.9f\n", got, want);
    assert_true(fabs(got - want) < 2e-6);
}

static double parallel_rects(double X, double Y)
{
    double x2 = 1 + X * X, y2 = 1 + Y * Y;
    return 2 / (PI * X * Y) *
           (0.5 * log(x2 * y2 / (x2 + Y * Y)) + X * sqrt(y2) * atan(X / sqrt(y2)) +
            Y * sqrt(x2) * atan(Y / sqrt(x2)) - X * atan(X) - Y * atan(Y));
}

/* from the w x l rectangle to the h x l one, sharing the edge of length l, at right angles */
static double perpendicular_rects(double w, double h, double l)
{
    double W = w / l, H = h / l, W2 = W * W, H2 = H * H, S = W2 + H2;
    double t = log((1 + W2) * (1 + H2) / (1 + S)) +
               W2 * log(W2 * (1 + S) / ((1 + W2) * S)) + H2 * log(H2 * (1 + S) / ((1 + H2) * S));
    return (W * atan(1 / W) + H * atan(1 / H) - sqrt(S) * atan(1 / sqrt(S)) + 0.25 * t) /
           (PI * W);
}

static const char two_squares[] =
    "material a reflectance 0.5 0.5 0.5 emit 1 1 1\n"
    "triangle 0 0 0  1 0 0  1 1 0\ntriangle 0 0 0  1 1 0  0 1 0\n"
    "material b reflectance 0.5 0.5 0.5\n"
    "triangle 0 0 0.5  0 1 0.5  1 1 0.5\ntriangle 0 0 0.5  1 1 0.5  1 0 0.5\n";

static void test_closed_forms(void **state)
{
    ut_context *ctx = th_ctx();
    /* the meshes are what is tested here: a loose progressive solve (a few shots, no
     * matrix) keeps it quick */
    ut_radiosity_opts o = { .form_factors = UT_FF_ANALYTIC, .solver = UT_RAD_SOLVER_PROGRESSIVE,
                            .max_edge = 1.0 / 12, .tolerance = 0.9 };
    double coarse;
    ut_radiosity *rad;
    double want = parallel_rects(2, 2), got, perr[3], herr[3], res[3] = { 8, 32, 128 };
    char buf[2048] = "material a reflectance 0.5 0.5 0.5\n";
    int k;
    (void)state;
    rad = solve(ctx, two_squares, &o, NULL);
    assert_int_equal(rad->n_patches, 2);
    got = patch_ff(ctx, rad, UT_FF_ANALYTIC, 0, 0, 1);
    print_message("parallel squares X = Y = 2: analytic %.6f want %.6f\n", got, want);
    assert_true(fabs(got - want) < 2e-3 * want);
    ut_radiosity_free(rad);
    /* the centroid rule converges as h^2: twice the element size, about four times the error */
    o.max_edge = 1.0 / 6;
    rad = solve(ctx, two_squares, &o, NULL);
    coarse = patch_ff(ctx, rad, UT_FF_ANALYTIC, 0, 0, 1);
    print_message("  h = 1/6: %.6f (error ratio %.2f)\n", coarse,
                  fabs(coarse - want) / fabs(got - want));
    assert_true(fabs(coarse - want) > 3 * fabs(got - want));
    ut_radiosity_free(rad);
    /* hemicube and plane converge on it as N grows (coarser elements: fewer rows) */
    rad = solve(ctx, two_squares, &o, NULL);
    want = patch_ff(ctx, rad, UT_FF_ANALYTIC, 0, 0, 1);
    for (k = 0; k < 3; k++) {
        herr[k] = fabs(patch_ff(ctx, rad, UT_FF_HEMICUBE, (int)res[k], 0, 1) - want);
        perr[k] = fabs(patch_ff(ctx, rad, UT_FF_PLANE, (int)res[k], 0, 1) - want);
        print_message("N %3.0f: hemicube error %.2e, plane error %.2e\n", res[k], herr[k],
                      perr[k]);
    }
    assert_true(herr[2] < herr[1] && herr[1] < herr[0] && herr[2] < 2e-3);
    /* the plane misses what lies beyond its 3 x 3 square: at most the cosine-weighted
     * share outside the inscribed disc, 1 / (1 + 3^2) of the hemisphere */
    assert_true(perr[2] < 0.1 * want && perr[1] < 0.1 * want);
    ut_radiosity_free(rad);
    /* perpendicular: floor 1 x 1 and wall 0.5 high sharing the edge x = 0..1 */
    {
        const double p0[3] = { 0, 0, 0 }, e1[3] = { 0, 0, 1 }, e2[3] = { 1, 0, 0 };
        const double p1[3] = { 0, 0, 0 }, f1[3] = { 1, 0, 0 }, f2[3] = { 0, 0.5, 0 };
        quad(buf, sizeof buf, p0, e1, e2);
        quad(buf, sizeof buf, p1, f1, f2);
    }
    o.max_edge = 1.0 / 16;
    rad = solve(ctx, buf, &o, NULL);
    want = perpendicular_rects(1, 0.5, 1);
    got = patch_ff(ctx, rad, UT_FF_ANALYTIC, 0, 0, 1);
    print_message("perpendicular: analytic %.6f want %.6f\n", got, want);
    assert_true(fabs(got - want) < 5e-3 * want);
    ut_radiosity_free(rad);
    ut_context_destroy(ctx);
}

/* ray: a blocker between the squares hides all of one from the other; without it, the ray
 * form factors equal the analytic ones */
static void test_ray_visibility(void **state)
{
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_RAY, .solver = UT_RAD_SOLVER_DIRECT,
                            .max_edge = 0.25 };
    char buf[2048];
    ut_radiosity *rad;
    double a, r;
    (void)state;
    rad = solve(ctx, two_squares, &o, NULL);
    a = patch_ff(ctx, rad, UT_FF_ANALYTIC, 0, 0, 1);
    r = patch_ff(ctx, rad, UT_FF_RAY, 0, 0, 1);
    assert_true(fabs(a - r) < 1e-12);
    ut_radiosity_free(rad);
    snprintf(buf, sizeof buf, "%smaterial c reflectance 0 0 0\n"
             "triangle -2 -2 0.25  3 -2 0.25  3 3 0.25\ntriangle -2 -2 0.25  3 3 0.25  -2 3 0.25\n",
             two_squares);
    o.max_edge = 0.5;
    rad = solve(ctx, buf, &o, NULL);
    r = patch_ff(ctx, rad, UT_FF_RAY, 0, 0, 1);
    print_message("blocked: ray %.3g (analytic %.3g)\n", r, a);
    assert_true(r == 0);
    assert_true(patch_ff(ctx, rad, UT_FF_HEMICUBE, 32, 0, 1) == 0);
    ut_radiosity_free(rad);
    /* a blocker 1e-4 in front of the far square: the item buffer's depth still tells them
     * apart (both the blocker and the square face the first one) */
    snprintf(buf, sizeof buf, "%smaterial c reflectance 0 0 0\n"
             "triangle -2 -2 0.4999  -2 3 0.4999  3 3 0.4999\n"
             "triangle -2 -2 0.4999  3 3 0.4999  3 -2 0.4999\n", two_squares);
    rad = solve(ctx, buf, &o, NULL);
    assert_true(patch_ff(ctx, rad, UT_FF_HEMICUBE, 32, 0, 1) == 0);
    assert_true(patch_ff(ctx, rad, UT_FF_PLANE, 32, 0, 1) == 0);
    assert_true(patch_ff(ctx, rad, UT_FF_HEMICUBE, 32, 0, 2) > 0.5);
    ut_radiosity_free(rad);
    /* half blocked: a blocker over x < 0.5 halfway up hides from a point (x, y, 0) the part
     * x < 1 - x of the far square, so each element's exact form factor is the contour
     * integral over the rest; the ray estimate converges on it as the samples grow */
    snprintf(buf, sizeof buf, "%smaterial c reflectance 0 0 0\n"
             "triangle -2 -2 0.25  0.5 -2 0.25  0.5 3 0.25\n"
             "triangle -2 -2 0.25  0.5 3 0.25  -2 3 0.25\n", two_squares);
    rad = solve(ctx, buf, &o, NULL);
    {   /* RMS over the near square's elements of the error of their row sums to the far one */
        double err[3], *row = malloc(rad->n_el * sizeof *row), fmean = 0;
        int n[3] = { 4, 32, 256 }, k, cnt = 0;
        size_t i, j;
        assert_non_null(row);
        for (k = 0; k < 3; k++) {
            ut__ffctx f;
            double se = 0;
            assert_int_equal(ut__ff_init(ctx, &f, rad, UT_FF_RAY, 0, n[k], 1), UT_OK);
            for (i = 0, cnt = 0, fmean = 0; i < rad->n_el; i++) {
                ut_vec3d c = rad->el[i].c, nz = { 0, 0, 1 };
                ut_vec3d vis[4] = { { 1 - c.x, 0, 0.5 }, { 1, 0, 0.5 }, { 1, 1, 0.5 },
                                    { 1 - c.x, 1, 0.5 } };
                double exact, got = 0;
                if (rad->el[i].patch != 0)
                    continue;
                exact = ut_ff_point_polygon(c, nz, vis, 4);
                assert_int_equal(ut__ff_row(ctx, &f, i, row), UT_OK);
                for (j = 0; j < rad->n_el; j++)
                    if (rad->el[j].patch == 1)
                        got += row[j];
                se += (got - exact) * (got - exact);
                fmean += exact;
                cnt++;
            }
            ut__ff_free(ctx, &f);
            err[k] = sqrt(se / cnt);
            print_message("half blocked: %3d samples, RMS error %.2e of %.4f\n", n[k], err[k],
                          fmean / cnt);
        }
        free(row);
        assert_true(err[2] < err[1] && err[1] < err[0] && err[2] < 0.02 * fmean / cnt);
    }
    ut_radiosity_free(rad);
    ut_context_destroy(ctx);
}

/* Hand-solved: two patches B1 = (E1 + r1 F12 E2) / (1 - r1 r2 F12 F21), and a three-patch
 * system with exact rational answer (F = 1/2 off the diagonal, rho = 1/2, E = (1, 0, 0)):
 * B1 = 1 + (B2 + B3) / 4 and B2 = B3 = (B1 + B2) / 4, so B2 = B1 / 3, B1 = 6/5, B2 = B3 = 2/5. */
static void test_hand_solved(void **state)
{
    ut_context *ctx = th_ctx();
    double F2[4] = { 0, 0.3, 0.6, 0 }, rho2[2][3] = { { 0.5, 0.2, 0 }, { 0.8, 0.4, 0.9 } };
    double e2[2][3] = { { 1, 2, 3 }, { 0.5, 0, 1 } }, b2[2][3];
    double F3[9] = { 0, 0.5, 0.5, 0.5, 0, 0.5, 0.5, 0.5, 0 }, rho3[3][3], e3[3][3], b3[3][3];
    int c, i;
    (void)state;
    assert_int_equal(ut__rad_direct(ctx, 2, F2, (const double (*)[3])rho2,
                                    (const double (*)[3])e2, b2), UT_OK);
    for (c = 0; c < 3; c++) {
        double r1 = rho2[0][c], r2 = rho2[1][c];
        double B1 = (e2[0][c] + r1 * 0.3 * e2[1][c]) / (1 - r1 * r2 * 0.3 * 0.6);
        double B2 = e2[1][c] + r2 * 0.6 * B1;
        assert_true(fabs(b2[0][c] - B1) < 1e-14 && fabs(b2[1][c] - B2) < 1e-14);
    }
    for (i = 0; i < 3; i++)
        for (c = 0; c < 3; c++) {
            rho3[i][c] = 0.5;
            e3[i][c] = i == 0;
        }
    assert_int_equal(ut__rad_direct(ctx, 3, F3, (const double (*)[3])rho3,
                                    (const double (*)[3])e3, b3), UT_OK);
    /* B1 = 1 + (B2 + B3) / 4, B2 = B3 = (B1 + B2) / 4  ->  B2 = B1 / 3, B1 = 6/5... */
    for (c = 0; c < 3; c++) {
        assert_true(fabs(b3[0][c] - 6.0 / 5) < 1e-14);
        assert_true(fabs(b3[1][c] - 2.0 / 5) < 1e-14 && fabs(b3[2][c] - 2.0 / 5) < 1e-14);
    }
    ut_context_destroy(ctx);
}

/* A closed box whose walls all emit E with one rho: B = E / (1 - rho) on every element, for
 * every solver (analytic rows of a convex enclosure sum to 1); one emitter: the solvers
 * agree with the direct solve, and the energy balances. */
static void test_closed_box(void **state)
{
    static const char *const all[6] = { "material w reflectance 0.6 0.5 0.4 emit 1 2 3",
                                        "", "", "", "", "" };
    static const char *const one[6] = { "material w reflectance 0.6 0.5 0.4",
                                         "material e reflectance 0.6 0.5 0.4 emit 1 1 1",
                                         "use w", "", "", "" };
    const ut_rad_solver sv[4] = { UT_RAD_SOLVER_DIRECT, UT_RAD_SOLVER_JACOBI,
                                  UT_RAD_SOLVER_GAUSS_SEIDEL, UT_RAD_SOLVER_PROGRESSIVE };
    ut_context *ctx = th_ctx();
    char buf[8192] = "";
    double ref[512][3];
    size_t i, nref = 0;
    int s, c;
    (void)state;
    cube(buf, sizeof buf, all);
    for (s = 0; s < 4; s++) {
        ut_radiosity_opts o = { .form_factors = UT_FF_ANALYTIC, .solver = sv[s],
                                .max_edge = 0.34, .tolerance = 1e-10 };
        ut_radiosity_stats st;
        ut_radiosity *rad = solve(ctx, buf, &o, &st);
        double worst = 0;
        for (i = 0; i < rad->n_el; i++)
            for (c = 0; c < 3; c++)
                worst = fmax(worst, fabs(rad->el[i].b[c] * (1 - rad->el[i].rho[c]) - (c + 1)));
        print_message("uniform box, solver %d: %zu elements, max |B (1 - rho) - E| %.2e, rows "
                      "%.12f..%.12f, escaped %.2e\n", s, rad->n_el, worst, st.row_min,
                      st.row_max, st.escaped);
        assert_true(worst < 1e-8);
        ut_radiosity_free(rad);
    }
    buf[0] = 0;
    cube(buf, sizeof buf, one);
    for (s = 0; s < 4; s++) {
        ut_radiosity_opts o = { .form_factors = UT_FF_ANALYTIC, .solver = sv[s],
                                .max_edge = 0.34, .tolerance = 1e-9 };
        ut_radiosity_stats st;
        ut_radiosity *rad = solve(ctx, buf, &o, &st);
        double worst = 0;
        assert_true(rad->n_el <= 512);
        for (i = 0; i < rad->n_el; i++)
            for (c = 0; c < 3; c++) {
                if (s == 0)      /* the direct solve: the reference; its balance is checked */
                    ref[i][c] = rad->el[i].b[c], nref = rad->n_el;
                worst = fmax(worst, fabs(rad->el[i].b[c] - ref[i][c]));
            }
        assert_int_equal(rad->n_el, nref);
        print_message("one emitter, solver %d: max |B - B_direct| %.2e, %d iterations, "
                      "emitted %.6f absorbed %.6f escaped %.2e balance %.2e\n", s, worst,
                      st.iterations, st.emitted, st.absorbed, st.escaped, st.balance);
        assert_true(worst < 1e-6);
        assert_true(fabs(st.balance) < 1e-6 * st.emitted);
        assert_true(fabs(st.escaped) < 1e-9 * st.emitted);
        ut_radiosity_free(rad);
    }
    ut_context_destroy(ctx);
}

/* An open scene loses energy (reported); no emitter gives black; rho 0 emitters; rho 1 is
 * refused; zero-area and sliver triangles give no NaN; coplanar patches do not exchange. */
static void test_hard_cases(void **state)
{
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_RAY, .solver = UT_RAD_SOLVER_GAUSS_SEIDEL,
                            .max_edge = 0.25, .tolerance = 1e-9 };
    ut_radiosity_stats st;
    ut_radiosity *rad;
    ut_scene *sc;
    size_t i;
    int c;
    (void)state;
    rad = solve(ctx, two_squares, &o, &st);
    print_message("open: emitted %.6f absorbed %.6f escaped %.6f\n", st.emitted, st.absorbed,
                  st.escaped);
    assert_true(st.escaped > 0.5 * st.emitted);
    assert_true(fabs(st.balance) < 1e-6 * st.emitted);
    ut_radiosity_free(rad);
    rad = solve(ctx, "material a reflectance 0.5 0.5 0.5\n"
                "triangle 0 0 0  1 0 0  0 1 0\ntriangle 0 0 1  0 1 1  1 0 1\n"
                "triangle 0 0 0  0 0 0  1 1 1\n"                    /* zero area */
                "triangle 0 0 0.5  1 0 0.5  0.5 1e-9 0.5\n", &o, &st);   /* sliver */
    for (i = 0; i < rad->n_el; i++)
        for (c = 0; c < 3; c++)
            assert_true(rad->el[i].b[c] == 0);
    assert_true(st.emitted == 0 && isfinite(st.residual));
    ut_radiosity_free(rad);
    /* rho 0 emitter facing a grey square: B = E there, E rho F on the other */
    rad = solve(ctx, "material a reflectance 0 0 0 emit 1 1 1\n"
                "triangle 0 0 0  0 1 0  1 1 0\ntriangle 0 0 0  1 1 0  1 0 0\n"
                "material b reflectance 0.5 0.5 0.5\n"
                "triangle 0 0 0  1 0 0  1 1 0\ntriangle 0 0 0  1 1 0  0 1 0\n", &o, &st);
    for (i = 0; i < rad->n_el; i++)
        for (c = 0; c < 3; c++) {
            assert_true(isfinite(rad->el[i].b[c]));
            if (rad->el[i].patch == 0)
                assert_true(rad->el[i].b[c] == 1);
            else
                assert_true(rad->el[i].b[c] == 0);     /* coplanar, facing away: no exchange */
        }
    ut_radiosity_free(rad);
    {   /* rho close to 1 in a closed box: too few sweeps say so (converged false, finite
         * residual); the direct solve still gives the bounded answer */
        static const char *const hi[6] = { "material w reflectance 0.999 0.999 0.999",
                                           "material e reflectance 0.999 0.999 0.999 emit 1 1 1",
                                           "use w", "", "", "" };
        char buf[8192] = "";
        ut_radiosity_opts g = { .form_factors = UT_FF_ANALYTIC, .max_edge = 0.5,
                                .max_iterations = 5, .tolerance = 1e-9 };
        cube(buf, sizeof buf, hi);
        rad = solve(ctx, buf, &g, &st);
        assert_false(st.converged);
        assert_true(isfinite(st.residual) && st.residual > 1e-9 && st.iterations == 5);
        ut_radiosity_free(rad);
        g.solver = UT_RAD_SOLVER_DIRECT;
        rad = solve(ctx, buf, &g, &st);
        assert_true(st.converged && st.residual < 1e-9);
        /* bounded and balanced: every watt emitted is absorbed or escapes */
        print_message("rho 0.999: emitted %.6f absorbed %.6f escaped %.3g balance %.3g\n",
                      st.emitted, st.absorbed, st.escaped, st.balance);
        assert_true(fabs(st.balance) < 1e-6 * st.emitted);
        for (i = 0; i < rad->n_el; i++)
            assert_true(isfinite(rad->el[i].b[0]) && rad->el[i].b[0] > 0);
        ut_radiosity_free(rad);
    }
    sc = th_load_ok(ctx, "r.utah", "material a color 1 1 1 kd 1\ntriangle 0 0 0 1 0 0 0 1 0\n");
    assert_int_equal(ut_radiosity_solve(ctx, sc, &o, &rad, NULL), UT_ERR_RANGE);
    assert_null(rad);
    assert_non_null(strstr(ut_last_error(ctx), "material 'a'"));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_syntax(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_material m;
    (void)state;
    sc = th_load_ok(ctx, "m.utah", "material a reflectance 0.25 0.5 0.75 emit 2 0 1\n");
    assert_true(ut_scene_get_material(sc, 0, &m));
    assert_true(m.kd == 1 && m.color.x == 0.25f && m.color.z == 0.75f);
    assert_true(m.emit.x == 2 && m.emit.y == 0 && m.emit.z == 1);
    ut_scene_free(sc);
    th_expect_fail("m.utah", "\nmaterial a emit 1 -1 0\n", UT_ERR_PARSE, "m.utah:2:");
    th_expect_fail("m.utah", "material a reflectance 0.5 1 0.5\n", UT_ERR_PARSE, "[0, 1)");
    th_expect_fail("m.utah", "material a emit 1 1\n", UT_ERR_PARSE, "m.utah:1:");
    assert_true(ut_material_default().emit.x == 0);
    ut_context_destroy(ctx);
}

/* ---- substructuring (patch_edge): Cohen, Greenberg, Immel & Brock 1986 ---- */

/* The block [3/8, 5/8] x [0, 1/4] x [3/8, 5/8] on the cube's floor, open at the bottom. */
static void block(char *buf, size_t cap)
{
    const double s = 0.25, h = 0.25, x0 = 0.375, x1 = 0.625;
    const double P[5][3] = { { x0, h, x0 }, { x0, 0, x0 }, { x1, 0, x0 }, { x0, 0, x0 },
                             { x0, 0, x1 } };
    const double A[5][3] = { { 0, 0, s }, { 0, 0, s }, { 0, h, 0 }, { 0, h, 0 }, { s, 0, 0 } };
    const double B[5][3] = { { s, 0, 0 }, { 0, h, 0 }, { 0, 0, s }, { s, 0, 0 }, { 0, h, 0 } };
    int k;
    strncat(buf, "use w\n", cap - strlen(buf) - 1);
    for (k = 0; k < 5; k++)
        quad(buf, cap, P[k], A[k], B[k]);
}

/* The unit cube lit by its ceiling, with the block on its floor. */
static void block_box(char *buf, size_t cap)
{
    static const char *const one[6] = { "material w reflectance 0.6 0.5 0.4",
                                         "material e reflectance 0.6 0.5 0.4 emit 1 1 1",
                                         "use w", "", "", "" };
    cube(buf, cap, one);
    block(buf, cap);
}

/* The element of rad whose polygon holds the point p (none: -1). */
static long element_at(const ut_radiosity *rad, ut_vec3d p)
{
    size_t i;
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        bool in = fabs(ut__v3_dot(e->n, ut__v3_sub(p, e->c))) < 1e-9;
        int k;
        for (k = 0; k < e->nv && in; k++) {
            ut_vec3d a = rad->vtx[e->v[k]].p, b = rad->vtx[e->v[(k + 1) % e->nv]].p;
            in = ut__v3_dot(ut__v3_cross(ut__v3_sub(b, a), ut__v3_sub(p, a)), e->n) > 0;
        }
        if (in)
            return (long)i;
    }
    return -1;
}

/* Uniform closed box: the element-to-patch rows sum to 1, so the patches and the gathered
 * elements give B = E / (1 - rho).  With patches as fine as the elements the substructured
 * solve is the full-matrix one (F_pq = F_eq, the same rays).  With an occluding block,
 * elements under patches four times their size, against the full-matrix solve at the
 * elements' size (the reference), score better than the full-matrix solve at the patches'
 * size. */
static void test_substruct(void **state)
{
    static const char *const all[6] = { "material w reflectance 0.6 0.5 0.4 emit 1 2 3",
                                        "", "", "", "", "" };
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_ANALYTIC, .max_edge = 0.25,
                            .patch_edge = 0.5, .tolerance = 1e-10 };
    ut_radiosity_stats st;
    ut_radiosity *rad, *full, *coarse;
    char buf[16384] = "";
    double worst = 0, bmax = 0, e_sub = 0, e_coarse = 0;
    size_t i;
    int c;
    (void)state;
    cube(buf, sizeof buf, all);
    rad = solve(ctx, buf, &o, &st);
    assert_int_equal(rad->n_pat, 24);
    assert_int_equal(rad->n_el, 96);
    assert_int_equal(st.patches, 24);
    for (i = 0; i < rad->n_el; i++)
        for (c = 0; c < 3; c++)
            worst = fmax(worst, fabs(rad->el[i].b[c] * (1 - rad->el[i].rho[c]) - (c + 1)));
    print_message("substructured uniform box: max |B (1 - rho) - E| %.2e, patch rows "
                  "%.12f..%.12f\n", worst, st.row_min, st.row_max);
    assert_true(worst < 1e-8);
    ut_radiosity_free(rad);
    buf[0] = 0;
    block_box(buf, sizeof buf);
    o.form_factors = UT_FF_RAY;
    o.solver = UT_RAD_SOLVER_DIRECT;
    o.samples = 16;
    o.patch_edge = 0.25;
    rad = solve(ctx, buf, &o, &st);
    o.patch_edge = 0;
    full = solve(ctx, buf, &o, NULL);
    assert_int_equal(rad->n_el, full->n_el);
    for (i = 0, worst = 0; i < rad->n_el; i++)
        for (c = 0; c < 3; c++) {
            worst = fmax(worst, fabs(rad->el[i].b[c] - full->el[i].b[c]));
            bmax = fmax(bmax, full->el[i].b[c]);
        }
    print_message("patches = elements: max |B_sub - B_full| %.2e of %.3f\n", worst, bmax);
    assert_true(worst < 1e-12 * bmax);
    ut_radiosity_free(rad);
    ut_radiosity_free(full);
    o.max_edge = 0.125;
    o.samples = 4;
    full = solve(ctx, buf, &o, NULL);
    o.patch_edge = 0.5;
    rad = solve(ctx, buf, &o, &st);
    o.max_edge = 0.5;
    o.patch_edge = 0;
    coarse = solve(ctx, buf, &o, NULL);
    assert_int_equal(rad->n_el, full->n_el);
    for (i = 0; i < full->n_el; i++) {      /* RMS over the fine elements, per channel */
        long k = element_at(rad, full->el[i].c), m = element_at(coarse, full->el[i].c);
        assert_true(k >= 0 && m >= 0);
        for (c = 0; c < 3; c++) {
            double r = full->el[i].b[c];
            e_sub += (rad->el[k].b[c] - r) * (rad->el[k].b[c] - r);
            e_coarse += (coarse->el[m].b[c] - r) * (coarse->el[m].b[c] - r);
        }
    }
    e_sub = sqrt(e_sub / (3.0 * full->n_el)) / bmax;
    e_coarse = sqrt(e_coarse / (3.0 * full->n_el)) / bmax;
    print_message("block box, %zu elements under %zu patches: RMS error %.4f of max B "
                  "(full matrix at the patches' size: %.4f)\n", rad->n_el, rad->n_pat, e_sub,
                  e_coarse);
    assert_true(e_sub < 0.5 * e_coarse && e_sub < 0.01);
    ut_radiosity_free(rad);
    ut_radiosity_free(full);
    ut_radiosity_free(coarse);
    ut_context_destroy(ctx);
}

/* The same bytes for every thread count, full matrix and substructured, adaptive passes
 * included. */
static void test_threads(void **state)
{
    ut_context *ctx = th_ctx();
    char buf[16384] = "";
    int m, t;
    (void)state;
    block_box(buf, sizeof buf);
    for (m = 0; m < 2; m++) {
        ut_radiosity *r1 = NULL;
        for (t = 1; t <= 3; t++) {
            ut_radiosity_opts o = { .form_factors = UT_FF_RAY, .max_edge = 0.25, .samples = 4,
                                    .patch_edge = m ? 0.5 : 0, .adapt = 0.05,
                                    .adapt_levels = 1, .threads = t };
            ut_radiosity_stats st;
            ut_radiosity *rad = solve(ctx, buf, &o, &st);
            size_t i;
            if (!r1) {
                r1 = rad;
                print_message("%s: %zu elements, %zu split\n", m ? "substructured" : "full",
                              rad->n_el, st.split);
                assert_true(st.split > 0);
                continue;
            }
            assert_int_equal(rad->n_el, r1->n_el);
            assert_int_equal(rad->n_vtx, r1->n_vtx);
            for (i = 0; i < rad->n_el; i++)
                assert_memory_equal(rad->el[i].b, r1->el[i].b, sizeof rad->el[i].b);
            assert_memory_equal(rad->vrgb, r1->vrgb, rad->n_vtx * sizeof *rad->vrgb);
            ut_radiosity_free(rad);
        }
        ut_radiosity_free(r1);
    }
    ut_context_destroy(ctx);
}

/* The floor elements under the open-bottom block, and only they, are buried; the vertices
 * on the block's outline take the mean of the visible floor around them, never the black
 * under it. */
static void test_buried(void **state)
{
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_RAY, .max_edge = 0.125, .samples = 4,
                            .patch_edge = 0.5 };
    ut_radiosity *rad;
    char buf[16384] = "";
    double lo = HUGE_VAL, vlo = HUGE_VAL;
    size_t i, under = 0;
    int k;
    (void)state;
    block_box(buf, sizeof buf);
    rad = solve(ctx, buf, &o, NULL);
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        bool floor = e->n.y > 0.5 && fabs(e->c.y) < 1e-12;
        bool in = floor && e->c.x > 0.375 && e->c.x < 0.625 && e->c.z > 0.375 &&
                  e->c.z < 0.625;
        assert_true(e->buried == in);
        under += in;
        if (floor && !in)
            lo = fmin(lo, e->b[0]);
    }
    assert_int_equal(under, 4);
    for (i = 0; i < rad->n_el; i++)
        for (k = 0; k < rad->el[i].nv && rad->el[i].buried; k++) {
            ut_vec3d p = rad->vtx[rad->el[i].v[k]].p;
            if (fabs(fabs(p.x - 0.5) - 0.125) < 1e-12 || fabs(fabs(p.z - 0.5) - 0.125) < 1e-12)
                vlo = fmin(vlo, rad->vrgb[rad->el[i].v[k]].x);
        }
    print_message("floor: least visible B %.4f, least vertex on the outline %.4f\n", lo, vlo);
    assert_true(lo > 0 && vlo >= lo * (1 - 1e-6) && vlo < HUGE_VAL);
    ut_radiosity_free(rad);
    ut_context_destroy(ctx);
}

/* A light [0.3, 0.7]^2 hung 1e-3 under the ceiling: with patches, the ceiling's grid lines
 * pass through its outline, so no ceiling element straddles it, and the elements above it
 * (seeing only the light's back) are buried. */
static void test_outline(void **state)
{
    static const char *const walls[6] = { "material w reflectance 0.6 0.5 0.4",
                                          "", "", "", "", "" };
    const double p[3] = { 0.3, 0.999, 0.3 }, a[3] = { 0.4, 0, 0 }, b[3] = { 0, 0, 0.4 };
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_RAY, .max_edge = 0.25, .samples = 4,
                            .patch_edge = 0.5 };
    ut_radiosity *rad;
    char buf[16384] = "";
    size_t i, above = 0;
    int k, m;
    (void)state;
    cube(buf, sizeof buf, walls);
    strcat(buf, "material e reflectance 0.5 0.5 0.5 emit 1 1 1\n");
    quad(buf, sizeof buf, p, a, b);
    rad = solve(ctx, buf, &o, NULL);
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        bool in = true;
        if (!(e->n.y < -0.5 && e->c.y == 1))
            continue;                                   /* the ceiling's elements only */
        for (m = 0; m < 4; m++) {                       /* x = 0.3, x = 0.7, z = 0.3, 0.7 */
            double lim = m & 1 ? 0.7 : 0.3;
            int lo = 0, hi = 0;
            for (k = 0; k < e->nv; k++) {
                ut_vec3d q = rad->vtx[e->v[k]].p;
                double x = m < 2 ? q.x : q.z;
                lo += x < lim - 1e-6;                   /* the scene's floats */
                hi += x > lim + 1e-6;
            }
            assert_false(lo && hi);
            in = in && (m & 1 ? lo > 0 : hi > 0);
        }
        assert_true(e->buried == in);
        above += in;
    }
    print_message("ceiling: %zu elements above the light, none across its outline\n", above);
    assert_true(above >= 4);
    ut_radiosity_free(rad);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_point_polygon),
        cmocka_unit_test(test_closed_forms),
        cmocka_unit_test(test_ray_visibility),
        cmocka_unit_test(test_hand_solved),
        cmocka_unit_test(test_closed_box),
        cmocka_unit_test(test_hard_cases),
        cmocka_unit_test(test_syntax),
        cmocka_unit_test(test_substruct),
        cmocka_unit_test(test_threads),
        cmocka_unit_test(test_buried),
        cmocka_unit_test(test_outline),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
