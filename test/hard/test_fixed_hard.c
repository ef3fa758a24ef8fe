/* test/hard/test_fixed_hard.c: the fixed path's hard cases: watertight fans and
 * grids at every subpixel setting 4..8 (oracle: exact integer point-in-polygon on vertices
 * the test snaps itself), coordinates at the edge of the fixed range (exact or rejected,
 * never wrapped), and Z precision at 16 and 24 bits with near/far = 1e4 (z-fighting
 * measured as the fraction of pixels where the nearer of two surfaces wins). */
#include "helpers.h"
#include "raster/raster.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 96
#define H 96

static double rnd(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* The test's own snap: floor(v 2^S + 0.5), v rounded to float first as the rasterizer sees it */
static int64_t snapq(double v, int S)
{
    return (int64_t)floor((double)(float)v * (double)(1 << S) + 0.5);
}

/* Exact orientation of p against a->b, all on the Q.S grid. */
static int64_t orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py)
{
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

static void fan_case(int n, double cx, double cy, double r, double rot, int S, int *doubles,
                     int *holes, int *outside)
{
    uint32_t cover[W * H];
    float px[64], py[64];
    int64_t qx[64], qy[64];
    int i, x, y;
    memset(cover, 0, sizeof cover);
    for (i = 0; i < n; i++) {
        double a = rot + 2 * 3.14159265358979323846 * i / n;
        px[i] = (float)(cx + r * cos(a));
        py[i] = (float)(cy + r * sin(a));
        qx[i] = snapq(px[i], S);
        qy[i] = snapq(py[i], S);
    }
    for (i = 0; i < n; i++) {
        ut__rtri t;
        int j = (i + 1) % n;
        memset(&t, 0, sizeof t);
        t.v[0].x = (float)cx; t.v[0].y = (float)cy;
        t.v[1].x = px[i]; t.v[1].y = py[i];
        t.v[2].x = px[j]; t.v[2].y = py[j];
        ut__raster_cover_fixed(&t, W, H, S, cover);
    }
    *doubles = *holes = *outside = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int64_t sx = ((int64_t)x << S) + (1 << (S - 1));
            int64_t sy = ((int64_t)y << S) + (1 << (S - 1));
            bool in = true, strictly = true;
            for (i = 0; i < n; i++) {
                int j = (i + 1) % n;
                int64_t e = orient(qx[i], qy[i], qx[j], qy[j], sx, sy);
                if (e < 0) in = false;
                if (e <= 0) strictly = false;
            }
            if (cover[y * W + x] > 1)
                (*doubles)++;
            if (strictly && cover[y * W + x] == 0)
                (*holes)++;
            if (!in && cover[y * W + x] != 0)
                (*outside)++;
        }
}

static void test_fan_watertight_all_s(void **state)
{
    int S, k, total = 0;
    (void)state;
    for (S = 4; S <= 8; S++) {
        uint64_t seed = 4242 + (uint64_t)S;
        for (k = 0; k < 12; k++) {
            int doubles, holes, outside;
            int n = 3 + (int)(rnd(&seed) * 40);
            double cx = 30 + rnd(&seed) * 36, cy = 30 + rnd(&seed) * 36;
            if (k % 3 == 0) {             /* centre on a pixel centre: ties everywhere */
                cx = floor(cx) + 0.5;
                cy = floor(cy) + 0.5;
            }
            fan_case(n, cx, cy, 10 + rnd(&seed) * 25, rnd(&seed), S, &doubles, &holes,
                     &outside);
            total += doubles + holes + outside;
            if (doubles || holes || outside)
                print_error("S=%d fan %d (n=%d): %d doubles, %d holes, %d outside\n", S, k, n,
                            doubles, holes, outside);
        }
    }
    assert_int_equal(total, 0);
}

/* A jittered grid split into triangles (both diagonals), corners on pixel centres and edges
 * included: every pixel centre strictly inside the snapped rectangle once, nothing outside. */
static void test_grid_watertight_all_s(void **state)
{
    enum { N = 9 };
    int S, bad = 0;
    (void)state;
    for (S = 4; S <= 8; S++) {
        double gx[N + 1][N + 1], gy[N + 1][N + 1];
        uint32_t cover[W * H];
        uint64_t seed = 777 + (uint64_t)S;
        int i, j, x, y;
        int64_t x0, y0, x1, y1;
        memset(cover, 0, sizeof cover);
        for (i = 0; i <= N; i++)
            for (j = 0; j <= N; j++) {
                double jx = (i == 0 || i == N) ? 0 : (rnd(&seed) - 0.5) * 6;
                double jy = (j == 0 || j == N) ? 0 : (rnd(&seed) - 0.5) * 6;
                if ((i + j) % 5 == 0 && i > 0 && i < N && j > 0 && j < N) {
                    jx = floor(jx) + 0.5;
                    jy = floor(jy);
                }
                gx[i][j] = 4 + i * 9.5 + jx + 0.013 * S;
                gy[i][j] = 3 + j * 9.5 + jy;
            }
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++) {
                ut__rtri a, b;
                memset(&a, 0, sizeof a);
                memset(&b, 0, sizeof b);
                a.v[0].x = (float)gx[i][j];         a.v[0].y = (float)gy[i][j];
                a.v[1].x = (float)gx[i + 1][j];     a.v[1].y = (float)gy[i + 1][j];
                a.v[2].x = (float)gx[(i + j) % 2 ? i : i + 1][j + 1];
                a.v[2].y = (float)gy[(i + j) % 2 ? i : i + 1][j + 1];
                b.v[0].x = (float)gx[(i + j) % 2 ? i + 1 : i][j];
                b.v[0].y = (float)gy[(i + j) % 2 ? i + 1 : i][j];
                b.v[1].x = (float)gx[i + 1][j + 1]; b.v[1].y = (float)gy[i + 1][j + 1];
                b.v[2].x = (float)gx[i][j + 1];     b.v[2].y = (float)gy[i][j + 1];
                ut__raster_cover_fixed(&a, W, H, S, cover);
                ut__raster_cover_fixed(&b, W, H, S, cover);
            }
        x0 = snapq(gx[0][0], S);
        y0 = snapq(gy[0][0], S);
        x1 = snapq(gx[N][N], S);
        y1 = snapq(gy[N][N], S);
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                int64_t sx = ((int64_t)x << S) + (1 << (S - 1));
                int64_t sy = ((int64_t)y << S) + (1 << (S - 1));
                bool in = sx > x0 && sx < x1 && sy > y0 && sy < y1;
                bool out = sx < x0 || sx > x1 || sy < y0 || sy > y1;
                uint32_t c = cover[y * W + x];
                if (c > 1 || (in && c != 1) || (out && c != 0))
                    bad++;
            }
    }
    assert_int_equal(bad, 0);
}

/* Draw tris flat into a w x h RGBA8 frame at S subpixel bits; returns the counts. */
static ut__raster_counts draw(const ut__rtri *t, size_t n, int w, int h, int S, int zbits,
                              int threads, uint8_t *rgba)
{
    ut_context *ctx = NULL;
    ut__raster_desc d;
    ut__raster_counts c;
    assert_int_equal(ut_context_create(&(ut_context_desc){ .threads = 3 }, &ctx), UT_OK);
    memset(&d, 0, sizeof d);
    d.w = w;
    d.h = h;
    d.ss = 1;
    d.depth_test = true;
    d.subpixel_bits = S;
    d.zbits = zbits;
    d.threads = threads;
    d.background[3] = 1;
    d.out_u8 = rgba;
    assert_int_equal(ut__raster_draw_fixed(ctx, &d, t, n, NULL, 0, NULL, &c), UT_OK);
    ut_context_destroy(ctx);
    return c;
}

/* An 8192-wide target at 8 subpixel bits (2^21 grid units) with triangles reaching far past
 * it (vertices up to 2.5e5 px: 2^26 units, the edge of the range) drawn into 48 rows: every
 * pixel matches the exact integer oracle; a vertex beyond the range rejects the triangle
 * (nothing drawn, counted), it never wraps into the frame. */
static void test_extreme_coordinates(void **state)
{
    enum { WW = 8192, HH = 48 };
    static const double v[3][3][2] = {
        { { -250000.0, -7.25 }, { 250000.0, 3.5 }, { 4000.0, 8190.0 } },
        { { 8191.9, 47.9 }, { -240000.0, 20.0 }, { 8191.0, -200000.0 } },
        { { 0.5, 0.5 }, { 8191.5, 40.5 }, { 100.0, 200000.0 } },
    };
    uint8_t *img = malloc((size_t)WW * HH * 4);
    int k, x, y, bad = 0;
    const int S = 8;
    (void)state;
    assert_non_null(img);
    for (k = 0; k < 3; k++) {
        ut__rtri t;
        int64_t qx[3], qy[3], area;
        ut__raster_counts c;
        memset(&t, 0, sizeof t);
        for (x = 0; x < 3; x++) {
            t.v[x].x = (float)v[k][x][0];
            t.v[x].y = (float)v[k][x][1];
            t.v[x].z = 0.5f;
            qx[x] = snapq(v[k][x][0], S);
            qy[x] = snapq(v[k][x][1], S);
        }
        t.rgba[0] = t.rgba[3] = 1;
        c = draw(&t, 1, WW, HH, S, 24, 2, img);
        assert_int_equal(c.tris_degenerate, 0);
        area = orient(qx[0], qy[0], qx[1], qy[1], qx[2], qy[2]);
        for (y = 0; y < HH; y++)
            for (x = 0; x < WW; x++) {
                int64_t sx = ((int64_t)x << S) + 128, sy = ((int64_t)y << S) + 128;
                int i;
                bool in = true;
                for (i = 0; i < 3; i++) {
                    int j = (i + 1) % 3;
                    int64_t ax = qx[i], ay = qy[i], bx = qx[j], by = qy[j], e;
                    if (area < 0) {
                        ax = qx[j]; ay = qy[j]; bx = qx[i]; by = qy[i];
                    }
                    e = orient(ax, ay, bx, by, sx, sy);
                    if (e < 0 || (e == 0 && !(by < ay || (by == ay && bx > ax))))
                        in = false;
                }
                if ((img[4 * ((size_t)y * WW + x)] == 255) != in)
                    bad++;
            }
    }
    assert_int_equal(bad, 0);
    {   /* beyond the range: 1e7 px = 2^31 grid units at S = 8 */
        ut__rtri t;
        ut__raster_counts c;
        memset(&t, 0, sizeof t);
        t.v[0].x = 10.0f;   t.v[0].y = 10.0f;
        t.v[1].x = 1.0e7f;  t.v[1].y = 20.0f;
        t.v[2].x = 30.0f;   t.v[2].y = 40.0f;
        t.rgba[0] = t.rgba[3] = 1;
        c = draw(&t, 1, WW, HH, S, 24, 1, img);
        assert_int_equal(c.tris_degenerate, 1);
        assert_int_equal(c.pixels_shaded, 0);
        for (x = 0; x < WW * HH; x++)
            bad += img[4 * x] != 0;
        assert_int_equal(bad, 0);
    }
    free(img);
}

/* Screen depth of eye distance d for hither n and yon f: the usual projective map
 * z = f (d - n) / (d (f - n)), 0 at the near and 1 at the far plane. */
static double zmap(double d, double n, double f)
{
    return f * (d - n) / (d * (f - n));
}

/* Two slanted full-frame surfaces 1% of the distance apart (eye distance d .. 1.5 d across
 * the frame), the far one drawn first: the fraction of pixels where the near one wins
 * (a tie keeps the far one: the test is "less").  Near/far = 1e4. */
static double z_fight(int zbits, double d)
{
    enum { ZW = 256, ZH = 16 };
    uint8_t img[ZW * ZH * 4];
    ut__rtri t[4];
    double n = 1, f = 1e4;
    int k, i, ok = 0;
    memset(t, 0, sizeof t);
    for (k = 0; k < 2; k++) {        /* k = 0: the far surface (blue), 1: the near (red) */
        double off = k == 0 ? 1.01 : 1.0;
        float zl = (float)zmap(d * off, n, f), zr = (float)zmap(1.5 * d * off, n, f);
        for (i = 0; i < 2; i++) {
            ut__rtri *q = &t[2 * k + i];
            q->v[0].x = 0;  q->v[0].y = 0;  q->v[0].z = zl;
            q->v[1].x = ZW; q->v[1].y = i ? ZH : 0;  q->v[1].z = zr;
            q->v[2].x = i ? 0 : ZW; q->v[2].y = ZH;  q->v[2].z = i ? zl : zr;
            q->rgba[k == 0 ? 2 : 0] = 1;
            q->rgba[3] = 1;
        }
    }
    draw(t, 4, ZW, ZH, 8, zbits, 1, img);
    for (i = 0; i < ZW * ZH; i++)
        ok += img[4 * i] == 255;
    return (double)ok / (ZW * ZH);
}

static void test_z_precision(void **state)
{
    static const double dist[5] = { 10, 100, 300, 1000, 5000 };
    double fr[2][5];
    int b, k;
    (void)state;
    for (b = 0; b < 2; b++)
        for (k = 0; k < 5; k++) {
            fr[b][k] = z_fight(b ? 24 : 16, dist[k]);
            print_message("z-fighting: %d-bit Z, near/far 1e4, surfaces at d = %g and 1.01 d: "
                          "%.1f%% resolved\n", b ? 24 : 16, dist[k], 100 * fr[b][k]);
        }
    /* resolution ~ d^2 2^-zbits (n = 1): 1% of d is resolved while d < 2^zbits / 100
     * (vertex Z is rounded to zbits before it is interpolated) */
    for (k = 0; k < 5; k++)
        assert_true(fr[1][k] >= 0.999);
    assert_true(fr[0][0] >= 0.999 && fr[0][1] >= 0.999);
    /* 16 bits from d = 1000 on: vertex Z rounds to whole units, so the two planes differ by
     * 0 or 1 unit at the ends and cross over mid-frame (measured: 50% at 1000 and 5000) */
    assert_true(fr[0][3] < 0.9 && fr[0][4] < 0.9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fan_watertight_all_s),
        cmocka_unit_test(test_grid_watertight_all_s),
        cmocka_unit_test(test_extreme_coordinates),
        cmocka_unit_test(test_z_precision),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
