/* bench/bench_visibility.c: visibility methods on the teapot (scenes/demo.utah, flat, uniform
 * --tess 8, 16 and 40, i.e. about 4k, 16k and 100k triangles; painter and BSP not at 40) at
 * 512 x 384, one thread: Z-buffer, painter
 * (Newell-Newell-Sancha with splitting), BSP in screen space (root heuristic 0 and 1) and in
 * world space (the label shows the tree's build time within the frame), and on the reference
 * path's double-precision geometry its Z-buffer, the scan-line method and Warnock's (with
 * the scratch each allocates).  Each row: median,
 * min and max ms per frame (bench/bench.h), Mtriangles/s of input, and the error against the
 * Z-buffer image: the percentage of pixels differing (ut_image_diff's pixels_differing).
 * Hidden lines: Appel's method (--lines appel) against the Z-buffer method (--lines
 * zbuffer) on the cube and the teapot at --tess 4, 12 and 40 (about 1k, 9k and 100k
 * triangles), error = % pixels differing between the two images; and Appel's core
 * (ut__hidden_lines) on random scenes of 10 and 40 triangles against a brute-force oracle
 * (every face tested at 2001 samples per line), error = % samples misclassified.
 * Line anti-aliasing: wire and hidden on the teapot at --tess 4 and 12, --ss 1 .. 8 against
 * --aa area (the exact coverage), error = RMSE.
 * World-space BSP core (src/geom/wbsp.h) on random soups of 1k, 10k and 100k small
 * triangles in the unit cube: the build and one back-to-front walk (a perspective eye)
 * timed apart; error = % of 256 rays from the eye whose last-drawn hit is not the nearest
 * (brute-force ray casting in double). */
#include "bench.h"
#include "utah.h"
#include "geom/geom.h"
#include "geom/wbsp.h"
#include <math.h>

typedef struct method {
    const char *name; ut_visibility vis; int heuristic; bool ref; ut_bsp_space space;
} method;

static const method methods[] = {
    { "zbuffer", UT_VISIBILITY_ZBUFFER, 0, false, UT_BSP_SPACE_SCREEN },
    { "painter", UT_VISIBILITY_PAINTER, 0, false, UT_BSP_SPACE_SCREEN },
    { "bsp screen h0", UT_VISIBILITY_BSP, 0, false, UT_BSP_SPACE_SCREEN },
    { "bsp screen h1", UT_VISIBILITY_BSP, 1, false, UT_BSP_SPACE_SCREEN },
    { "bsp world", UT_VISIBILITY_BSP, 0, false, UT_BSP_SPACE_WORLD },
    { "zbuffer --path ref", UT_VISIBILITY_ZBUFFER, 0, true, UT_BSP_SPACE_SCREEN },
    { "scanline", UT_VISIBILITY_SCANLINE, 0, false, UT_BSP_SPACE_SCREEN },
    { "warnock", UT_VISIBILITY_WARNOCK, 0, false, UT_BSP_SPACE_SCREEN },
};

/* ---- hidden lines ---- */

typedef struct rscene {
    double   v[120][3];
    uint32_t t[40][3], e[120][2];
    size_t   nt;
} rscene;

static uint64_t rs_next(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 11;
}

/* n random triangles in front of the eye, projected onto 256 x 256 px, depth -1/Z. */
static void rs_make(rscene *r, size_t n, uint64_t seed)
{
    size_t i;
    int k;
    r->nt = n;
    for (i = 0; i < n; i++) {
        double c[3];
        for (k = 0; k < 3; k++)
            c[k] = (double)rs_next(&seed) / 9007199254740992.0 * 2 - 1;
        for (k = 0; k < 3; k++) {
            double *p = r->v[3 * i + (size_t)k], d[3];
            int j;
            for (j = 0; j < 3; j++)
                d[j] = c[j] + (double)rs_next(&seed) / 9007199254740992.0 - 0.5;
            d[2] += 5;
            p[0] = 128 + 200 * d[0] / d[2];
            p[1] = 128 - 200 * d[1] / d[2];
            p[2] = -1 / d[2];
            r->t[i][k] = (uint32_t)(3 * i + (size_t)k);
            r->e[3 * i + (size_t)k][0] = (uint32_t)(3 * i + (size_t)k);
            r->e[3 * i + (size_t)k][1] = (uint32_t)(3 * i + (size_t)(k + 1) % 3);
        }
    }
}

/* Is point x of a line of face `own` behind another face of r (strictly inside it)? */
static bool rs_hidden(const rscene *r, size_t own, const double x[3])
{
    size_t i;
    for (i = 0; i < r->nt; i++) {
        const double *a = r->v[r->t[i][0]], *b = r->v[r->t[i][1]], *c = r->v[r->t[i][2]];
        double A = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]), w[3];
        if (i == own || A == 0)
            continue;
        w[0] = ((b[0] - x[0]) * (c[1] - x[1]) - (b[1] - x[1]) * (c[0] - x[0])) / A;
        w[1] = ((c[0] - x[0]) * (a[1] - x[1]) - (c[1] - x[1]) * (a[0] - x[0])) / A;
        w[2] = 1 - w[0] - w[1];
        if (w[0] > 0 && w[1] > 0 && w[2] > 0 &&
            w[0] * a[2] + w[1] * b[2] + w[2] * c[2] < x[2] - 1e-12)
            return true;
    }
    return false;
}

/* Percentage of the mesh-edge samples where out's pieces and the oracle disagree. */
static double rs_error(const rscene *r, const ut__hl_out *o)
{
    size_t e, j, bad = 0, n = 0;
    int i;
    for (e = 0; e < 3 * r->nt; e++)
        for (i = 0; i < 2001; i++) {
            double t = (i + 0.5) / 2001, x[3];
            const double *p = r->v[r->e[e][0]], *q = r->v[r->e[e][1]];
            bool drawn = false;
            int k;
            for (k = 0; k < 3; k++)
                x[k] = p[k] + t * (q[k] - p[k]);
            for (j = 0; j < o->n; j++)
                drawn |= o->seg[j].src == e && o->seg[j].t[0] <= t && t <= o->seg[j].t[1];
            bad += drawn == rs_hidden(r, e / 3, x);
            n++;
        }
    return 100.0 * (double)bad / (double)n;
}

static int bench_hidden_oracle(bench_ctx *b, ut_context *ctx)
{
    static rscene r;
    static const size_t sizes[2] = { 10, 40 };
    int si, rep;
    for (si = 0; si < 2; si++) {
        ut__hl_in in;
        ut__hl_out o;
        double t[64], err;
        char label[64];
        rs_make(&r, sizes[si], 99 + (uint64_t)si);
        memset(&in, 0, sizeof in);
        in.v = (const double (*)[3])r.v;
        in.n_v = 3 * r.nt;
        in.tri = (const uint32_t (*)[3])r.t;
        in.n_tri = r.nt;
        in.edge = (const uint32_t (*)[2])r.e;
        in.n_edge = 3 * r.nt;
        in.width = in.height = 256;
        in.no_intersections = true;          /* the oracle checks the mesh edges */
        for (rep = 0; rep < b->reps && rep < 64; rep++) {
            double t0 = bench_now_ms();
            if (ut__hidden_lines(ctx, &in, &o) != UT_OK)
                return 1;
            t[rep] = bench_now_ms() - t0;
            if (rep + 1 < b->reps && rep + 1 < 64)
                ut__hl_out_free(ctx, &o);
        }
        err = rs_error(&r, &o);
        ut__hl_out_free(ctx, &o);
        snprintf(label, sizeof label, "appel core, %lu random tri (oracle)",
                 (unsigned long)r.nt);
        bench_row(b, "visibility", label, bench_stats(t, rep), (double)r.nt / 1e6, "Mtri/s",
                  err, "% samples");
    }
    return 0;
}

/* --mode hidden, appel against zbuffer, at 512 x 384 on one thread. */
static int bench_hidden(bench_ctx *b, ut_context *ctx, ut_scene *cube, ut_scene *teapot)
{
    enum { W = 512, H = 384 };
    static const int tess[4] = { 0, 4, 12, 40 };
    ut_image *img[2] = { NULL, NULL };
    int ti, mi;
    if (ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img[0]) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img[1]) != UT_OK)
        return 1;
    bench_header("hidden lines: --mode hidden 512x384, 1 thread; error = % pixels appel != "
                 "zbuffer");
    for (ti = 0; ti < 4; ti++)
        for (mi = 1; mi >= 0; mi--) {        /* zbuffer first: appel's reference */
            ut_render_opts o;
            ut_render_stats rs;
            double t[64], err = -1;
            char label[80];
            int r;
            memset(&o, 0, sizeof o);
            o.width = W;
            o.height = H;
            o.mode = UT_MODE_HIDDEN;
            o.tess.n = tess[ti];
            o.threads = 1;
            o.lines.method = mi ? UT_LINES_ZBUFFER : UT_LINES_APPEL;
            for (r = 0; r < b->reps && r < 64; r++) {
                double t0 = bench_now_ms();
                if (ut_render(ctx, ti ? teapot : cube, &o, img[mi], &rs) != UT_OK) {
                    printf("visibility: FAILED: %s\n", ut_last_error(ctx));
                    return 1;
                }
                t[r] = bench_now_ms() - t0;
            }
            if (!mi) {
                ut_diff d;
                if (ut_image_diff(img[1], img[0], &d) != UT_OK)
                    return 1;
                err = 100.0 * (double)d.pixels_differing / ((double)W * H);
            }
            snprintf(label, sizeof label, "%s %lu tri %s", ti ? "teapot" : "cube",
                     (unsigned long)rs.raster.triangles_in, mi ? "zbuffer" : "appel");
            if (!mi)
                snprintf(label + strlen(label), sizeof label - strlen(label),
                         " (%lu contour, %lu isect)",
                         (unsigned long)rs.raster.hidden_contour_edges,
                         (unsigned long)rs.raster.hidden_intersections);
            bench_row(b, "visibility", label, bench_stats(t, r),
                      (double)rs.raster.triangles_in / 1e6, "Mtri/s", err, "% px");
        }
    ut_image_free(img[0]);
    ut_image_free(img[1]);
    return 0;
}

/* Moller-Trumbore in double: the ray parameter of the hit inside p, or -1. */
static double wb_hit(const double o[3], const double d[3], const double p[3][3])
{
    double e1[3], e2[3], tv[3], pv[3], qv[3], det, u, v;
    int j;
    for (j = 0; j < 3; j++) {
        e1[j] = p[1][j] - p[0][j];
        e2[j] = p[2][j] - p[0][j];
        tv[j] = o[j] - p[0][j];
    }
    pv[0] = d[1] * e2[2] - d[2] * e2[1];
    pv[1] = d[2] * e2[0] - d[0] * e2[2];
    pv[2] = d[0] * e2[1] - d[1] * e2[0];
    det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
    if (fabs(det) < 1e-300)
        return -1;
    u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
    qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
    qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
    qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
    v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
    if (u <= 0 || v <= 0 || u + v >= 1)
        return -1;
    return (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
}

/* % of rays from eye whose last-drawn hit is not the nearest (1e-9 slack). */
static double wb_error(const ut__wbsp *w, const size_t *order, size_t n, const double eye[3])
{
    uint64_t seed = 5;
    int r, bad = 0;
    for (r = 0; r < 256; r++) {
        double d[3], tmin = INFINITY, tlast = -1;
        size_t i;
        int j;
        for (j = 0; j < 3; j++)
            d[j] = (double)rs_next(&seed) / 9007199254740992.0 - eye[j];
        for (i = 0; i < n; i++) {
            double t = wb_hit(eye, d, ut__wbsp_piece_at(w, order[i])->p);
            if (t > 0) {
                tmin = t < tmin ? t : tmin;
                tlast = t;
            }
        }
        bad += tlast > tmin + 1e-9;
    }
    return 100.0 * bad / 256;
}

static int bench_world_bsp(bench_ctx *b, ut_context *ctx)
{
    static const size_t sizes[3] = { 1000, 10000, 100000 };
    static const double eye[3] = { 0.3, 0.6, 3 };
    int si;
    for (si = 0; si < 3; si++) {
        size_t n = sizes[si], i, *order = NULL;
        double (*t)[3][3] = malloc(n * sizeof *t), tb[64], tw[64], err;
        double s = 0.5 / cbrt((double)n);      /* triangle size: a few overlap */
        uint64_t seed = 41 + (uint64_t)si;
        ut__wbsp *w = NULL;
        ut__wbsp_stats st;
        char label[96];
        int rep, k, j;
        if (!t)
            return 1;
        for (i = 0; i < n; i++)
            for (j = 0; j < 3; j++) {
                double c = (1 - s) * (double)rs_next(&seed) / 9007199254740992.0;
                for (k = 0; k < 3; k++)
                    t[i][k][j] = c + s * (double)rs_next(&seed) / 9007199254740992.0;
            }
        for (rep = 0; rep < b->reps && rep < 64; rep++) {
            double t0 = bench_now_ms();
            ut__wbsp_free(ctx, w);
            if (ut__wbsp_build(ctx, (const double (*)[3][3])t, n, &w) != UT_OK)
                return 1;
            tb[rep] = bench_now_ms() - t0;
        }
        ut__wbsp_stats_get(w, &st);
        if (!(order = malloc((st.pieces + 1) * sizeof *order)))
            return 1;
        for (rep = 0; rep < b->reps && rep < 64; rep++) {
            double t0 = bench_now_ms();
            if (ut__wbsp_order(ctx, w, false, eye, order) != UT_OK)
                return 1;
            tw[rep] = bench_now_ms() - t0;
        }
        err = wb_error(w, order, st.pieces, eye);
        snprintf(label, sizeof label, "world bsp build, %lu tri (%lu splits, depth %lu)",
                 (unsigned long)n, (unsigned long)st.splits, (unsigned long)st.depth);
        bench_row(b, "visibility", label, bench_stats(tb, rep), (double)n / 1e6, "Mtri/s",
                  -1, "% rays");
        snprintf(label, sizeof label, "world bsp walk, %lu tri (%lu pieces)", (unsigned long)n,
                 (unsigned long)st.pieces);
        bench_row(b, "visibility", label, bench_stats(tw, rep), (double)n / 1e6, "Mtri/s",
                  err, "% rays");
        ut__wbsp_free(ctx, w);
        free(order);
        free(t);
    }
    return 0;
}

/* Line anti-aliasing: --mode wire and hidden (appel) on the teapot at --tess 4 and 12,
 * 512 x 384, one thread: --aa area (the exact coverage, the reference) and --ss 1, 2, 4, 8,
 * error = RMSE of all channels against it. */
static int bench_line_aa(bench_ctx *b, ut_context *ctx, ut_scene *teapot)
{
    enum { W = 512, H = 384 };
    static const int tess[2] = { 4, 12 }, ss[5] = { 0, 1, 2, 4, 8 };
    ut_image *img[2] = { NULL, NULL };
    int ti, mode, si;
    if (ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img[0]) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img[1]) != UT_OK)
        return 1;
    bench_header("line AA: teapot 512x384, 1 thread; error = rmse against --aa area");
    for (ti = 0; ti < 2; ti++)
        for (mode = 0; mode < 2; mode++)
            for (si = 0; si < 5; si++) {     /* --aa area first: the reference */
                ut_render_opts o;
                ut_render_stats rs;
                double t[64], err = -1;
                char label[80];
                int r;
                memset(&o, 0, sizeof o);
                o.width = W;
                o.height = H;
                o.mode = mode ? UT_MODE_HIDDEN : UT_MODE_WIRE;
                o.tess.n = tess[ti];
                o.threads = 1;
                o.raster.aa = si ? UT_AA_SAMPLES : UT_AA_AREA;
                o.raster.supersample = si ? ss[si] : 0;
                for (r = 0; r < b->reps && r < 64; r++) {
                    double t0 = bench_now_ms();
                    if (ut_render(ctx, teapot, &o, img[si > 0], &rs) != UT_OK) {
                        printf("visibility: FAILED: %s\n", ut_last_error(ctx));
                        return 1;
                    }
                    t[r] = bench_now_ms() - t0;
                }
                if (si) {
                    ut_diff d;
                    if (ut_image_diff(img[1], img[0], &d) != UT_OK)
                        return 1;
                    err = d.rmse_all;
                }
                snprintf(label, sizeof label, "%s %lu tri ", mode ? "hidden" : "wire",
                         (unsigned long)rs.raster.triangles_in);
                if (si)
                    snprintf(label + strlen(label), sizeof label - strlen(label), "--ss %d",
                             ss[si]);
                else
                    snprintf(label + strlen(label), sizeof label - strlen(label), "--aa area");
                bench_row(b, "visibility", label, bench_stats(t, r),
                          (double)rs.raster.triangles_in / 1e6, "Mtri/s", err, "rmse");
            }
    ut_image_free(img[0]);
    ut_image_free(img[1]);
    return 0;
}

int main(int argc, char **argv)
{
    enum { W = 512, H = 384 };
    static const int tess[3] = { 8, 16, 40 };
    bench_ctx b;
    ut_context *ctx = NULL;
    ut_context_desc cd;
    ut_scene *sc = NULL;
    ut_image *ref = NULL, *img = NULL;
    int ti;
    size_t mi;
    bench_init(&b, argc, argv);
    memset(&cd, 0, sizeof cd);
    cd.threads = 1;
    if (ut_context_create(&cd, &ctx) != UT_OK)
        return 1;
    ut__test_switch(ctx, "kept-trees", false);   /* each rep builds its tree (bench_frames) */
    if (ut_scene_load(ctx, "scenes/demo.utah", &sc) != UT_OK) {
        printf("visibility: skipped: %s\n", ut_last_error(ctx));
        ut_context_destroy(ctx);
        return 0;
    }
    if (ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &ref) != UT_OK ||
        ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK)
        return 1;
    bench_header("visibility: teapot 512x384 flat, 1 thread; error = % pixels != zbuffer");
    for (ti = 0; ti < 3; ti++)
        for (mi = 0; mi < sizeof methods / sizeof methods[0]; mi++) {
            const method *m = &methods[mi];
            if (ti == 2 && (m->vis == UT_VISIBILITY_PAINTER || m->vis == UT_VISIBILITY_BSP))
                continue;                      /* minutes per frame at 100k */
            ut_render_opts o;
            ut_render_stats rs;
            double t[64], err = 0;
            char label[64];
            int r;
            memset(&o, 0, sizeof o);
            o.width = W;
            o.height = H;
            o.tess.n = tess[ti];
            o.threads = 1;
            o.raster.visibility = m->vis;
            o.raster.bsp_root = m->heuristic ? UT_BSP_ROOT_FEWEST_SPLITS : UT_BSP_ROOT_FIRST;
            o.raster.bsp_space = m->space;
            o.raster.path = m->ref ? UT_PATH_REF : UT_PATH_FLOAT;
            for (r = 0; r < b.reps && r < 64; r++) {
                double t0 = bench_now_ms();
                if (ut_render(ctx, sc, &o, mi == 0 ? ref : img, &rs) != UT_OK) {
                    printf("visibility: FAILED: %s\n", ut_last_error(ctx));
                    return 1;
                }
                t[r] = bench_now_ms() - t0;
            }
            if (mi != 0) {
                ut_diff d;
                if (ut_image_diff(ref, img, &d) != UT_OK)
                    return 1;
                err = 100.0 * (double)d.pixels_differing / ((double)W * H);
            }
            if (mi == 0) {
                snprintf(label, sizeof label, "tess %d (%lu tri) %s", tess[ti],
                         (unsigned long)rs.raster.triangles_in, m->name);
                err = -1;      /* the reference */
            } else if (m->ref || m->vis == UT_VISIBILITY_SCANLINE ||
                       m->vis == UT_VISIBILITY_WARNOCK) {
                snprintf(label, sizeof label, "tess %d %s (%.0f KiB)", tess[ti], m->name,
                         (double)rs.bytes_allocated / 1024);
            } else if (m->vis == UT_VISIBILITY_PAINTER) {
                snprintf(label, sizeof label, "tess %d %s (%lu splits)", tess[ti], m->name,
                         (unsigned long)rs.raster.order_splits);
            } else if (m->space == UT_BSP_SPACE_WORLD) {
                snprintf(label, sizeof label, "tess %d %s (%lu splits, build %.0f ms)",
                         tess[ti], m->name, (unsigned long)rs.raster.order_splits,
                         rs.raster.bsp_build_ms);
            } else {
                snprintf(label, sizeof label, "tess %d %s (%lu splits, %lu nodes)", tess[ti],
                         m->name, (unsigned long)rs.raster.order_splits,
                         (unsigned long)rs.raster.bsp_nodes);
            }
            bench_row(&b, "visibility", label, bench_stats(t, r),
                      (double)rs.raster.triangles_in / 1e6, "Mtri/s", err, "% px");
        }
    ut_image_free(ref);
    ut_image_free(img);
    {
        ut_scene *cube = NULL;
        int rc = 0;
        if (ut_scene_load(ctx, "scenes/cube.utah", &cube) != UT_OK)
            printf("hidden lines: skipped: %s\n", ut_last_error(ctx));
        else
            rc = bench_hidden(&b, ctx, cube, sc) || bench_line_aa(&b, ctx, sc) ||
                 bench_hidden_oracle(&b, ctx) ||
                 bench_world_bsp(&b, ctx);
        ut_scene_free(cube);
        ut_scene_free(sc);
        ut_context_destroy(ctx);
        return rc;
    }
}
