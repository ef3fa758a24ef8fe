/* test/unit/test_raster_fixed.c: the fixed-point path (--path fixed, src/raster/fixed.c).
 * A pinned checksum whose expected image the test computes itself with integers (snap,
 * top-left coverage, constant-depth Z), bit-identity over 1, 2 and 3 threads, Gouraud plane
 * equations within one 8-bit step of the exact barycentric blend, fixed against float on the
 * teapot within stated tolerances, and the operation counts against the course's model. */
#include "helpers.h"
#include "raster/raster.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 80
#define H 56

static uint64_t fnv(const uint8_t *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < n; i++)
        h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

static ut_context *ctx_threads(int n)
{
    ut_context *ctx = NULL;
    assert_int_equal(ut_context_create(&(ut_context_desc){ .threads = n }, &ctx), UT_OK);
    return ctx;
}

/* Vertices on the 2^-4 grid (k / 16 px), so snapping at S = 4 is exact; each triangle at a
 * constant depth, so Z is exact: the expected image follows from integers alone. */
enum { NT = 24 };
typedef struct itri { int64_t x[3], y[3]; uint32_t z; uint8_t c[4]; } itri;

static void make_scene(ut__rtri *t, itri *it)
{
    uint64_t s = 99;
    int i, k;
    memset(t, 0, NT * sizeof *t);
    for (i = 0; i < NT; i++) {
        double z;
        for (k = 0; k < 3; k++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            it[i].x[k] = (int64_t)((s >> 20) % (uint64_t)(W * 16 + 160)) - 80;
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            it[i].y[k] = (int64_t)((s >> 20) % (uint64_t)(H * 16 + 160)) - 80;
            if (i % 4 == 0 && k < 2)       /* edges through pixel centres: ties */
                it[i].y[k] = (it[i].y[k] & ~(int64_t)15) + 8;
            if (i % 4 == 0 && k == 1)
                it[i].y[k] = it[i].y[0];
            if (i % 4 == 1 && k == 2)
                it[i].x[k] = it[i].x[0] = (it[i].x[0] & ~(int64_t)15) + 8;
        }
        for (k = 0; k < 3; k++) {
            t[i].v[k].x = (float)it[i].x[k] / 16;
            t[i].v[k].y = (float)it[i].y[k] / 16;
        }
        z = (double)((i * 7) % NT) / NT;
        it[i].z = (uint32_t)floor(z * 16777215.0 + 0.5);
        for (k = 0; k < 3; k++)
            t[i].v[k].z = (float)z;
        for (k = 0; k < 4; k++) {
            it[i].c[k] = (uint8_t)(k == 3 ? 255 : (37 * i + 91 * k) % 256);
            t[i].rgba[k] = it[i].c[k] / 255.0f;
        }
    }
}

/* The oracle: pixel centre (16x + 8, 16y + 8) is inside when, for the triangle turned so its
 * signed area is positive, every edge value is > 0, or == 0 on a top or left edge. */
static void expect_image(const itri *it, uint8_t *img)
{
    static uint32_t zb[W * H];
    int x, y, i, k;
    for (i = 0; i < W * H; i++) {
        img[4 * i] = img[4 * i + 1] = img[4 * i + 2] = 0;
        img[4 * i + 3] = 255;
        zb[i] = 0xffffff;
    }
    for (i = 0; i < NT; i++) {
        int64_t ax[3], ay[3], area;
        area = (it[i].x[1] - it[i].x[0]) * (it[i].y[2] - it[i].y[0]) -
               (it[i].y[1] - it[i].y[0]) * (it[i].x[2] - it[i].x[0]);
        if (area == 0)
            continue;
        for (k = 0; k < 3; k++) {
            int src = area > 0 ? k : (3 - k) % 3;    /* reversed order: 0, 2, 1 */
            ax[k] = it[i].x[src];
            ay[k] = it[i].y[src];
        }
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                int64_t px = 16 * x + 8, py = 16 * y + 8;
                bool in = true;
                for (k = 0; k < 3 && in; k++) {
                    int64_t bx = ax[(k + 1) % 3], by = ay[(k + 1) % 3];
                    int64_t e = (bx - ax[k]) * (py - ay[k]) - (by - ay[k]) * (px - ax[k]);
                    bool top = by == ay[k] && bx > ax[k], left = by < ay[k];
                    in = e > 0 || (e == 0 && (top || left));
                }
                if (in && it[i].z < zb[y * W + x]) {
                    zb[y * W + x] = it[i].z;
                    memcpy(&img[4 * (y * W + x)], it[i].c, 4);
                }
            }
    }
}

static uint64_t render_raster(const ut__rtri *t, size_t n, int S, int threads, uint8_t *img)
{
    ut_context *ctx = ctx_threads(3);
    ut__raster_desc d;
    ut__raster_counts c;
    memset(&d, 0, sizeof d);
    d.w = W;
    d.h = H;
    d.ss = 1;
    d.depth_test = true;
    d.subpixel_bits = S;
    d.threads = threads;
    d.background[3] = 1;
    d.out_u8 = img;
    assert_int_equal(ut__raster_draw_fixed(ctx, &d, t, n, NULL, 0, NULL, &c), UT_OK);
    ut_context_destroy(ctx);
    return fnv(img, (size_t)W * H * 4);
}

static void test_pinned_checksum(void **state)
{
    static ut__rtri t[NT];
    static itri it[NT];
    static uint8_t want[W * H * 4], got[W * H * 4];
    uint64_t hw, h1, h2, h3;
    (void)state;
    make_scene(t, it);
    expect_image(it, want);
    hw = fnv(want, sizeof want);
    h1 = render_raster(t, NT, 4, 1, got);
    h2 = render_raster(t, NT, 4, 2, got);
    h3 = render_raster(t, NT, 4, 3, got);
    print_message("fixed flat scene: oracle %016llx, render %016llx\n", (unsigned long long)hw,
                  (unsigned long long)h1);
    assert_true(hw == h1);
    assert_true(h1 == h2 && h2 == h3);
    /* the same vertices on finer grids snap exactly as well: the same image */
    assert_true(render_raster(t, NT, 8, 2, got) == hw);
}

/* Gouraud: each interior pixel within one 8-bit step of the exact barycentric blend of the
 * vertex colours at its centre (the plane stepping errs by < 2^-8 of a step). */
static void test_gouraud_plane(void **state)
{
    static uint8_t img[W * H * 4];
    ut_context *ctx = ctx_threads(1);
    ut__raster_desc d;
    ut__raster_counts c;
    ut__rtri t;
    const double X[3] = { 3.3, 77.1, 30.6 }, Y[3] = { 4.2, 15.9, 53.7 };
    const double C[3][3] = { { 1, 0, 0.2 }, { 0, 1, 0.5 }, { 0.1, 0.3, 1 } };
    int x, y, k, worst = 0, checked = 0;
    (void)state;
    memset(&t, 0, sizeof t);
    for (k = 0; k < 3; k++) {
        t.v[k].x = (float)X[k];
        t.v[k].y = (float)Y[k];
        t.v[k].z = 0.5f;
        t.v[k].a[0] = (float)C[k][0];
        t.v[k].a[1] = (float)C[k][1];
        t.v[k].a[2] = (float)C[k][2];
    }
    t.rgba[3] = 1;
    memset(&d, 0, sizeof d);
    d.w = W;
    d.h = H;
    d.ss = 1;
    d.depth_test = true;
    d.n_attr = 3;
    d.color_attr = true;
    d.out_u8 = img;
    assert_int_equal(ut__raster_draw_fixed(ctx, &d, &t, 1, NULL, 0, NULL, &c), UT_OK);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double px = x + 0.5, py = y + 0.5, l[3];
            double den = (Y[1] - Y[2]) * (X[0] - X[2]) + (X[2] - X[1]) * (Y[0] - Y[2]);
            int ch;
            l[0] = ((Y[1] - Y[2]) * (px - X[2]) + (X[2] - X[1]) * (py - Y[2])) / den;
            l[1] = ((Y[2] - Y[0]) * (px - X[2]) + (X[0] - X[2]) * (py - Y[2])) / den;
            l[2] = 1 - l[0] - l[1];
            if (l[0] < 0.02 || l[1] < 0.02 || l[2] < 0.02)
                continue;
            for (ch = 0; ch < 3; ch++) {
                double want = 255 * (l[0] * C[0][ch] + l[1] * C[1][ch] + l[2] * C[2][ch]);
                int e = abs(img[4 * (y * W + x) + ch] - (int)floor(want + 0.5));
                if (e > worst)
                    worst = e;
            }
            checked++;
        }
    print_message("gouraud: %d pixels, worst %d 8-bit steps from the exact blend\n", checked,
                  worst);
    assert_true(checked > 1000);
    assert_true(worst <= 1);
    ut_context_destroy(ctx);
}

static double rmse8(const ut_image *a, const ut_image *b, int *maxabs, double *differ)
{
    size_t n = (size_t)ut_image_width(a) * (size_t)ut_image_height(a), i;
    const uint8_t *pa = ut_image_cdata(a), *pb = ut_image_cdata(b);
    double s = 0;
    size_t nd = 0;
    *maxabs = 0;
    for (i = 0; i < n; i++) {
        int k, dpx = 0;
        for (k = 0; k < 3; k++) {
            int e = abs(pa[4 * i + k] - pb[4 * i + k]);
            s += (double)e * e;
            if (e > *maxabs)
                *maxabs = e;
            dpx |= e > 1;
        }
        nd += dpx;
    }
    *differ = (double)nd / (double)n;
    return sqrt(s / (3.0 * (double)n)) / 255;
}

static ut_status render_scene(ut_context *ctx, const ut_scene *sc, ut_mode m, ut_path p,
                              int threads, ut_image *img, ut_render_stats *st)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = m;
    o.raster.path = p;
    o.width = ut_image_width(img);
    o.height = ut_image_height(img);
    o.threads = threads;
    return ut_render(ctx, sc, &o, img, st);
}

/* The teapot (scenes/demo.utah, 120 x 90): fixed against float, and fixed bit-identical over
 * 1, 2 and 3 threads.  Tolerances: unlit differs only by snapping (edge pixels): RMSE < 0.01;
 * the lit modes add the one-time lighting's lights at infinity (demo.utah's point lights are
 * 13 and 10 units from the look-at point): RMSE < 0.06, max < 0.6. */
static void test_teapot_fixed_vs_float(void **state)
{
    static const ut_mode modes[4] = { UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
                                      UT_MODE_PHONG };
    ut_context *ctx = ctx_threads(3);
    ut_scene *sc = NULL;
    ut_image *a = NULL, *b = NULL;
    int k;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/demo.utah", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 120, 90, UT_PIXEL_FORMAT_RGBA8, &a), UT_OK);
    assert_int_equal(ut_image_create(ctx, 120, 90, UT_PIXEL_FORMAT_RGBA8, &b), UT_OK);
    for (k = 0; k < 4; k++) {
        uint64_t h[3];
        int mx, th;
        double differ, r;
        for (th = 1; th <= 3; th++) {
            assert_int_equal(render_scene(ctx, sc, modes[k], UT_PATH_FIXED, th, a, NULL), UT_OK);
            h[th - 1] = fnv(ut_image_cdata(a), (size_t)120 * 90 * 4);
        }
        assert_true(h[0] == h[1] && h[1] == h[2]);
        assert_int_equal(render_scene(ctx, sc, modes[k], UT_PATH_FLOAT, 2, b, NULL), UT_OK);
        r = rmse8(a, b, &mx, &differ);
        print_message("teapot %s: fixed vs float rmse %.4f, max %d/255, %.1f%% pixels > 1/255\n",
                      ut_mode_name(modes[k]), r, mx, 100 * differ);
        assert_true(r < (k == 0 ? 0.01 : 0.06));
        assert_true(mx < (k == 0 ? 255 : 153));
    }
    {   /* what the fixed path does not draw is refused with a message */
        ut_render_opts o;
        memset(&o, 0, sizeof o);
        o.mode = UT_MODE_WIRE;
        o.raster.path = UT_PATH_FIXED;
        assert_int_equal(ut_render(ctx, sc, &o, a, NULL), UT_ERR_UNSUPPORTED);
        assert_non_null(strstr(ut_last_error(ctx), "--path fixed"));
    }
    ut_image_free(a);
    ut_image_free(b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Operation counts against the course's model on a grid of N equal right triangles of area
 * A = 32 px (8 x 8 cells, h = 8 rows each, R = N h rows), lit by one directional light along
 * the view (N.L = N.H = 1).  Constants (counted as fixed.c / light_fixed.c execute):
 *   lighting L (one light, specular): 21 multiplications, 19 additions, 1 look-up;
 *   setup 11 mul 19 add (+ 9 mul 6 add with colour or normal planes);
 *   per row 12 mul 11 add (+ 9 mul 6 add); per sample 4 adds (+ 3 per plane stepped);
 *   renormalise (Phong) 9 mul 6 add 1 look-up.
 *   flat:    N (L + setup) + R row + N A 4            look-ups == N
 *   gouraud: N (3 L + setup) + R row + N A 7          look-ups == 3 N
 *   phong:   N setup + R row + N A (L + renorm + 7)   look-ups == 2 N A
 * which is the course's flat ~ N x lighting, Gouraud ~ N (3 lighting + A interpolation),
 * Phong ~ (interpolation + lighting) N A, plus the per-row span set-up it leaves out.  Each
 * total must lie within 15% of its model, look-ups exactly. */
static void test_op_counts(void **state)
{
    ut_context *ctx = ctx_threads(2);
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    char obj[16384], utah[1024], path[600];
    size_t len = 0;
    FILE *f;
    int i, j, m;
    const double N = 128, A = 32, R = 128 * 8;
    (void)state;
    snprintf(path, sizeof path, "%s/grid.obj", th_tmpdir());
    for (j = 0; j <= 8; j++)
        for (i = 0; i <= 8; i++)
            len += (size_t)snprintf(obj + len, sizeof obj - len, "v %d %d 0\n", 8 * i - 32,
                                    8 * j - 32);
    len += (size_t)snprintf(obj + len, sizeof obj - len, "vn 0 0 1\n");
    for (j = 0; j < 8; j++)
        for (i = 0; i < 8; i++) {
            int v = j * 9 + i + 1;
            len += (size_t)snprintf(obj + len, sizeof obj - len,
                                    "f %d//1 %d//1 %d//1\nf %d//1 %d//1 %d//1\n", v, v + 1,
                                    v + 10, v, v + 10, v + 9);
        }
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(obj, f);
    fclose(f);
    snprintf(utah, sizeof utah, "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 "
             "up 0 1 0 ortho 64 hither 1 yon 100\nlight directional 0 0 -1\nmaterial m color "
             "1 0.5 0.25 ka 0.1 kd 0.7 ks 0.3 shine 8\ninclude %s\n", path);
    assert_int_equal(th_load(ctx, "grid.utah", utah, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, 64, 64, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    for (m = 0; m < 3; m++) {
        static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
        ut_render_stats st;
        double NA, mul_model, add_model, look_model;
        assert_int_equal(render_scene(ctx, sc, modes[m], UT_PATH_FIXED, 2, img, &st), UT_OK);
        NA = (double)st.raster.pixels_shaded;
        assert_true(fabs(NA - N * A) < 1);          /* the grid covers 64 x 64 once */
        assert_int_equal(st.raster.triangles_drawn, (size_t)N);
        if (m == 0) {
            mul_model = N * (21 + 11) + R * 12;
            add_model = N * (19 + 19) + R * 11 + NA * 4;
            look_model = N;
        } else if (m == 1) {
            mul_model = N * (3 * 21 + 20) + R * 21;
            add_model = N * (3 * 19 + 25) + R * 17 + NA * 7;
            look_model = 3 * N;
        } else {
            mul_model = N * 20 + R * 21 + NA * (21 + 9);
            add_model = N * 25 + R * 17 + NA * (19 + 6 + 7);
            look_model = 2 * NA;
        }
        print_message("ops %s: mul %lu (model %.0f), add %lu (model %.0f), look-up %lu "
                      "(model %.0f)\n", ut_mode_name(modes[m]), (unsigned long)st.raster.fixed_muls,
                      mul_model, (unsigned long)st.raster.fixed_adds, add_model,
                      (unsigned long)st.raster.fixed_lookups, look_model);
        assert_true(fabs((double)st.raster.fixed_lookups - look_model) < 0.5);
        assert_true(fabs((double)st.raster.fixed_muls - mul_model) < 0.15 * mul_model);
        assert_true(fabs((double)st.raster.fixed_adds - add_model) < 0.15 * add_model);
    }
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pinned_checksum),
        cmocka_unit_test(test_gouraud_plane),
        cmocka_unit_test(test_teapot_fixed_vs_float),
        cmocka_unit_test(test_op_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
