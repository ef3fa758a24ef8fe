/* bench/bench_tess.c: the Newell teapot (scenes/teapot.bpt) tessellated adaptively at
 * tolerances 1e-1 .. 1e-4 and uniformly at N = 4, 8, 16, 32 (ut_scene_tessellate, one
 * thread): per row the triangle count, the time (median, min, max ms of 5+ runs; throughput
 * in ktriangles/s) and the error against the exact surface: max distance in the error
 * column, RMS and the max normal angle in the label.  For tol >= 1e-3 a second line gives the
 * smallest uniform N reaching the same max error and the triangle ratio uniform/adaptive.
 * Then curve evaluation: Bernstein, matrix and de Casteljau forms, Mpoints/s, with their
 * error against a long double evaluation.  Then generated vertex normals
 * (ut_mesh_smooth_normals, crease 60) on latitude-longitude unit spheres, shared and repeated
 * (STL-like) corners: time, ktriangles/s and the largest angle to the analytic normal. */
#include "bench.h"
#include "utah.h"
#include "geom/geom.h"
#include <math.h>

static ut_status tess(ut_context *ctx, const ut_scene *sc, int n, double tol, bool measure,
                      ut_tess_stats *ts)
{
    ut_tess_opts o;
    ut_mesh *m = NULL;
    ut_status st;
    memset(&o, 0, sizeof o);
    o.tess = n;
    o.tol = tol;
    o.measure = measure;
    st = ut_scene_tessellate(ctx, sc, &o, &m, ts);
    ut_mesh_free(m);
    return st;
}

static void tess_row(bench_ctx *b, ut_context *ctx, const ut_scene *sc, int n, double tol,
                     ut_tess_stats *out)
{
    double t[64];
    ut_tess_stats ts;
    char label[96];
    int r;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        if (tess(ctx, sc, n, tol, false, &ts) != UT_OK)
            exit(1);
        t[r] = bench_now_ms() - t0;
    }
    if (tess(ctx, sc, n, tol, true, &ts) != UT_OK)
        exit(1);
    if (n)
        snprintf(label, sizeof label, "uniform N=%d: %lu tris rms %.2g nrm %.2gdeg", n,
                 (unsigned long)ts.triangles, ts.rms_error, ts.max_normal_deg);
    else
        snprintf(label, sizeof label, "tol %.0e: %lu tris rms %.2g nrm %.2gdeg", tol,
                 (unsigned long)ts.triangles, ts.rms_error, ts.max_normal_deg);
    bench_row(b, "tess", label, bench_stats(t, r < 64 ? r : 64), (double)ts.triangles / 1e3,
              "ktri/s", ts.max_error, "units");
    *out = ts;
}

/* The smallest uniform N whose max error is <= err (bisection on N). */
static int uniform_for(ut_context *ctx, const ut_scene *sc, double err, ut_tess_stats *best)
{
    int lo = 1, hi = 2;
    ut_tess_stats ts;
    for (;;) {
        if (tess(ctx, sc, hi, 0, true, &ts) != UT_OK)
            exit(1);
        if (ts.max_error <= err || hi >= 1024)
            break;
        lo = hi;
        hi *= 2;
    }
    *best = ts;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (tess(ctx, sc, mid, 0, true, &ts) != UT_OK)
            exit(1);
        if (ts.max_error <= err) {
            hi = mid;
            *best = ts;
        } else {
            lo = mid;
        }
    }
    return hi;
}

static void curve_rows(bench_ctx *b)
{
    static const ut_vec3d P[4] = { { 0, 0, 0 }, { 1, 2, -1 }, { 3, 3, 0.5 }, { 4, -1, 2 } };
    const int n = 1000000;
    int form, r, i;
    for (form = 0; form < 3; form++) {
        double t[64], err = 0, sink = 0;
        for (r = 0; r < b->reps && r < 64; r++) {
            double t0 = bench_now_ms();
            for (i = 0; i < n; i++) {
                double u = (i + 0.5) / n;
                ut_vec3d q;
                if (form == 0)
                    q = ut__bez3_bernstein(P, u);
                else if (form == 1)
                    q = ut__bez3_matrix(P, u);
                else {
                    ut_vec3d a[4];
                    int k, j;
                    memcpy(a, P, sizeof a);
                    for (k = 1; k < 4; k++)
                        for (j = 0; j < 4 - k; j++)
                            a[j] = ut_v3d_add(ut_v3d_scale(a[j], 1 - u), ut_v3d_scale(a[j + 1], u));
                    q = a[0];
                }
                sink += q.x;
            }
            t[r] = bench_now_ms() - t0;
        }
        for (i = 0; i < 10000; i++) {       /* error against long double Bernstein */
            long double u = (i + 0.5L) / 10000, s = 1 - u, w[4];
            double uu = (double)u, d = 0;
            ut_vec3d q = form == 0 ? ut__bez3_bernstein(P, uu) : ut__bez3_matrix(P, uu);
            w[0] = s * s * s;
            w[1] = 3 * u * s * s;
            w[2] = 3 * u * u * s;
            w[3] = u * u * u;
            if (form == 2) {
                ut_vec3d a[4];
                int k, j;
                memcpy(a, P, sizeof a);
                for (k = 1; k < 4; k++)
                    for (j = 0; j < 4 - k; j++)
                        a[j] = ut_v3d_add(ut_v3d_scale(a[j], 1 - uu), ut_v3d_scale(a[j + 1], uu));
                q = a[0];
            }
            d = fabs((double)(w[0] * P[0].x + w[1] * P[1].x + w[2] * P[2].x + w[3] * P[3].x) - q.x);
            err = fmax(err, d);
        }
        bench_row(b, "curve", form == 0 ? "cubic Bezier: Bernstein" : form == 1
                                  ? "cubic Bezier: matrix T M_B G_B" : "cubic Bezier: de Casteljau",
                  bench_stats(t, r), n / 1e6 + 0 * sink, "Mpt/s", err, "abs");
    }
}

/* A rings x 2 rings lat-long unit sphere: poles single vertices; soup: every corner its own
 * position (the normals then rest on welding). */
static ut_mesh *sphere(ut_context *ctx, int rings, bool soup)
{
    int m = 2 * rings, i, j;
    size_t np = (size_t)(rings - 1) * (size_t)m + 2, t = 0;
    size_t nt = 2 * (size_t)m * (size_t)(rings - 1);
    ut_vec3f *p = malloc(np * sizeof *p), *q = malloc(3 * nt * sizeof *q);
    uint32_t *idx = malloc(3 * nt * sizeof *idx), *seq = malloc(3 * nt * sizeof *seq);
    ut_mesh_desc d;
    ut_mesh *me = NULL;
    if (!p || !q || !idx || !seq)
        exit(1);
    p[0] = (ut_vec3f){ 0, 1, 0 };
    p[np - 1] = (ut_vec3f){ 0, -1, 0 };
    for (i = 1; i < rings; i++)
        for (j = 0; j < m; j++) {
            double th = 3.14159265358979323846 * i / rings, ph = 6.28318530717958647692 * j / m;
            p[1 + (size_t)(i - 1) * (size_t)m + (size_t)j] = (ut_vec3f){
                (float)(sin(th) * cos(ph)), (float)cos(th), (float)(-sin(th) * sin(ph)) };
        }
#define R(i, j) (uint32_t)(1 + (size_t)((i) - 1) * (size_t)m + (size_t)((j) % m))
    for (j = 0; j < m; j++) {
        uint32_t a[6] = { 0, R(1, j), R(1, j + 1), (uint32_t)(np - 1), R(rings - 1, j + 1),
                          R(rings - 1, j) };
        memcpy(&idx[3 * t], a, sizeof a);
        t += 2;
    }
    for (i = 1; i < rings - 1; i++)
        for (j = 0; j < m; j++) {
            uint32_t a[6] = { R(i, j), R(i + 1, j), R(i + 1, j + 1), R(i, j), R(i + 1, j + 1),
                              R(i, j + 1) };
            memcpy(&idx[3 * t], a, sizeof a);
            t += 2;
        }
#undef R
    for (t = 0; t < 3 * nt; t++) {
        q[t] = p[idx[t]];
        seq[t] = (uint32_t)t;
    }
    memset(&d, 0, sizeof d);
    d.n_positions = soup ? 3 * nt : np;
    d.positions = soup ? q : p;
    d.n_tris = nt;
    d.pos_idx = soup ? seq : idx;
    if (ut_mesh_create(ctx, &d, &me) != UT_OK)
        exit(1);
    free(p);
    free(q);
    free(idx);
    free(seq);
    return me;
}

static void normal_rows(bench_ctx *b, ut_context *ctx)
{
    static const int rings[] = { 16, 64, 256 };
    size_t i;
    int soup;
    for (soup = 0; soup < 2; soup++)
        for (i = 0; i < 3; i++) {
            ut_mesh *me = sphere(ctx, rings[i], soup != 0), *out = NULL;
            ut_mesh_desc d;
            double t[64], worst = 0;
            char label[96];
            size_t c;
            int r;
            for (r = 0; r < b->reps && r < 64; r++) {
                double t0 = bench_now_ms();
                if (ut_mesh_smooth_normals(me, 60, &out) != UT_OK)
                    exit(1);
                t[r] = bench_now_ms() - t0;
                if (r + 1 < b->reps && r + 1 < 64)
                    ut_mesh_free(out);
            }
            ut_mesh_get(out, &d);
            for (c = 0; c < 3 * d.n_tris; c++) {      /* the analytic normal is the position */
                ut_vec3f n = d.normals[d.nrm_idx[c]], p = d.positions[d.pos_idx[c]];
                double dot = ((double)n.x * p.x + (double)n.y * p.y + (double)n.z * p.z) /
                             sqrt((double)p.x * p.x + (double)p.y * p.y + (double)p.z * p.z);
                worst = fmax(worst, acos(fmin(1, dot)) * 180 / 3.14159265358979323846);
            }
            snprintf(label, sizeof label, "sphere %dx%d %s: %lu tris", rings[i], 2 * rings[i],
                     soup ? "soup" : "shared", (unsigned long)d.n_tris);
            bench_row(b, "normals", label, bench_stats(t, r), (double)d.n_tris / 1e3, "ktri/s",
                      worst, "deg");
            ut_mesh_free(out);
            ut_mesh_free(me);
        }
}

int main(int argc, char **argv)
{
    static const double tols[] = { 1e-1, 1e-2, 1e-3, 1e-4 };
    static const int ns[] = { 4, 8, 16, 32 };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_context_desc cd;
    ut_scene *sc = NULL;
    ut_tess_stats ad[4], us;
    size_t i;
    bench_init(&b, argc, argv);
    memset(&cd, 0, sizeof cd);
    cd.threads = 1;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    if (ut_scene_load(ctx, "scenes/teapot.bpt", &sc) != UT_OK) {
        printf("tess: skipped: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    bench_header("tess: teapot, 1 thread; error = max distance to the exact surface");
    for (i = 0; i < 4; i++)
        tess_row(&b, ctx, sc, 0, tols[i], &ad[i]);
    for (i = 0; i < 4; i++)
        tess_row(&b, ctx, sc, ns[i], 0, &us);
    for (i = 0; i < 3; i++) {
        int n = uniform_for(ctx, sc, ad[i].max_error, &us);
        printf("tol %.0e: adaptive %lu tris (max %.3g); uniform needs N=%d, %lu tris: "
               "ratio %.2f\n", tols[i], (unsigned long)ad[i].triangles, ad[i].max_error, n,
               (unsigned long)us.triangles, (double)us.triangles / (double)ad[i].triangles);
    }
    bench_header("curve: 1M evaluations of one cubic; error against long double");
    curve_rows(&b);
    bench_header("normals: generated, crease 60, 1 thread; error = max angle to the analytic");
    normal_rows(&b, ctx);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
