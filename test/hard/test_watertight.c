/* test/hard/test_watertight.c: shared edges cover every pixel exactly once in the float
 * path (DESIGN.md, top-left rule).  Oracles: exact point-in-polygon (a convex fan) and
 * point-in-rectangle (a jittered grid), evaluated in double at pixel centres. */
#include "helpers.h"
#include "raster/raster.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define W 96
#define H 96

/* Deterministic LCG so the test needs no global state. */
static double rnd(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* Rim points of a fan: n points on a circle (dirs NULL), or along integer directions. */
static void fan_case(int n, double cx, double cy, double r, double rot, const int (*dirs)[2],
                     int *doubles, int *holes, int *outside)
{
    uint32_t cover[W * H];
    double px[64], py[64];
    int i, x, y;
    memset(cover, 0, sizeof cover);
    for (i = 0; i < n; i++) {
        double a = rot + 2 * 3.14159265358979323846 * i / n;
        double dx = cos(a), dy = sin(a);
        if (dirs) {
            double l = sqrt((double)(dirs[i][0] * dirs[i][0] + dirs[i][1] * dirs[i][1]));
            dx = dirs[i][0] / l;
            dy = dirs[i][1] / l;
        }
        /* points rounded to float so the oracle sees the triangles the rasterizer gets */
        px[i] = (float)(cx + r * dx);
        py[i] = (float)(cy + r * dy);
    }
    for (i = 0; i < n; i++) {
        ut__rtri t;
        int j = (i + 1) % n;
        memset(&t, 0, sizeof t);
        t.v[0].x = (float)cx; t.v[0].y = (float)cy;
        t.v[1].x = (float)px[i]; t.v[1].y = (float)py[i];
        t.v[2].x = (float)px[j]; t.v[2].y = (float)py[j];
        ut__raster_cover(&t, W, H, cover);
    }
    *doubles = *holes = *outside = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double qx = x + 0.5, qy = y + 0.5;
            bool in = true, strictly = true;
            for (i = 0; i < n; i++) {
                int j = (i + 1) % n;
                double e = (px[j] - px[i]) * (qy - py[i]) - (py[j] - py[i]) * (qx - px[i]);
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

static void test_fan_watertight(void **state)
{
    uint64_t seed = 12345;
    int k;
    (void)state;
    for (k = 0; k < 40; k++) {
        int doubles, holes, outside;
        int n = 3 + (int)(rnd(&seed) * 40);
        double cx = 30 + rnd(&seed) * 36, cy = 30 + rnd(&seed) * 36;
        /* every 4th case: the centre exactly on a pixel centre, the worst case for ties */
        if (k % 4 == 0) {
            cx = floor(cx) + 0.5;
            cy = floor(cy) + 0.5;
        }
        fan_case(n, cx, cy, 10 + rnd(&seed) * 25, rnd(&seed), NULL, &doubles, &holes, &outside);
        if (doubles || holes || outside)
            fail_msg("fan %d (n=%d): %d doubles, %d holes, %d outside", k, n, doubles, holes,
                     outside);
    }
}

/* The sharp case: spokes from a pixel centre along integer directions pass, in exact
 * arithmetic, through further pixel centres; with the rim rounded to float those centres
 * lie within rounding distance of the shared edges, where only a consistent evaluation of
 * both sides keeps the fan watertight. */
static void test_fan_through_centres(void **state)
{
    static const int dirs[24][2] = {
        { 1, 0 }, { 3, 1 }, { 2, 1 }, { 1, 1 }, { 1, 2 }, { 1, 3 }, { 0, 1 }, { -1, 3 },
        { -1, 2 }, { -1, 1 }, { -2, 1 }, { -3, 1 }, { -1, 0 }, { -3, -1 }, { -2, -1 },
        { -1, -1 }, { -1, -2 }, { -1, -3 }, { 0, -1 }, { 1, -3 }, { 1, -2 }, { 1, -1 },
        { 2, -1 }, { 3, -1 }
    };
    int k, total = 0;
    (void)state;
    for (k = 0; k < 6; k++) {
        int doubles, holes, outside;
        double r = 20.3 + 4.1 * k, c = 47.5 + (k % 3);
        fan_case(24, c, c, r, 0, dirs, &doubles, &holes, &outside);
        total += doubles + holes + outside;
        if (doubles || holes || outside)
            print_error("fan through centres r=%g: %d doubles, %d holes, %d outside\n", r,
                        doubles, holes, outside);
    }
    assert_int_equal(total, 0);
}

/* A jittered grid of vertices split into triangles (both diagonals), integer and half-
 * integer corners included: every pixel of the rectangle once, nothing outside. */
static void test_grid_watertight(void **state)
{
    enum { N = 9 };
    double gx[N + 1][N + 1], gy[N + 1][N + 1];
    uint32_t cover[W * H];
    uint64_t seed = 777;
    int i, j, x, y, bad = 0;
    (void)state;
    memset(cover, 0, sizeof cover);
    for (i = 0; i <= N; i++)
        for (j = 0; j <= N; j++) {
            double jx = (i == 0 || i == N) ? 0 : (rnd(&seed) - 0.5) * 6;
            double jy = (j == 0 || j == N) ? 0 : (rnd(&seed) - 0.5) * 6;
            if ((i + j) % 5 == 0 && i > 0 && i < N && j > 0 && j < N) {
                jx = floor(jx) + 0.5;     /* interior vertices on pixel centres and edges */
                jy = floor(jy);
            }
            gx[i][j] = 4 + i * 9.5 + jx;
            gy[i][j] = 3 + j * 9.5 + jy;
        }
    for (i = 0; i < N; i++)
        for (j = 0; j < N; j++) {
            ut__rtri a, b;
            memset(&a, 0, sizeof a);
            memset(&b, 0, sizeof b);
            if ((i + j) & 1) {
                a.v[0].x = (float)gx[i][j]; a.v[0].y = (float)gy[i][j];
                a.v[1].x = (float)gx[i + 1][j]; a.v[1].y = (float)gy[i + 1][j];
                a.v[2].x = (float)gx[i + 1][j + 1]; a.v[2].y = (float)gy[i + 1][j + 1];
                b.v[0].x = (float)gx[i][j]; b.v[0].y = (float)gy[i][j];
                b.v[1].x = (float)gx[i + 1][j + 1]; b.v[1].y = (float)gy[i + 1][j + 1];
                b.v[2].x = (float)gx[i][j + 1]; b.v[2].y = (float)gy[i][j + 1];
            } else {
                a.v[0].x = (float)gx[i][j]; a.v[0].y = (float)gy[i][j];
                a.v[1].x = (float)gx[i + 1][j]; a.v[1].y = (float)gy[i + 1][j];
                a.v[2].x = (float)gx[i][j + 1]; a.v[2].y = (float)gy[i][j + 1];
                b.v[0].x = (float)gx[i + 1][j]; b.v[0].y = (float)gy[i + 1][j];
                b.v[1].x = (float)gx[i + 1][j + 1]; b.v[1].y = (float)gy[i + 1][j + 1];
                b.v[2].x = (float)gx[i][j + 1]; b.v[2].y = (float)gy[i][j + 1];
            }
            ut__raster_cover(&a, W, H, cover);
            ut__raster_cover(&b, W, H, cover);
        }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double qx = x + 0.5, qy = y + 0.5;
            /* rectangle [4, 4 + 9.5 N) x [3, 3 + 9.5 N): left and top edges inclusive */
            bool in = qx >= 4 && qx < 4 + 9.5 * N && qy >= 3 && qy < 3 + 9.5 * N;
            if (cover[y * W + x] != (uint32_t)in)
                bad++;
        }
    assert_int_equal(bad, 0);
}

/* Zero-area and NaN triangles cover nothing and do not crash. */
static void test_degenerate(void **state)
{
    uint32_t cover[W * H];
    ut__rtri t;
    int i, sum = 0;
    (void)state;
    memset(cover, 0, sizeof cover);
    memset(&t, 0, sizeof t);
    t.v[0].x = 10; t.v[0].y = 10; t.v[1].x = 50; t.v[1].y = 50; t.v[2].x = 30; t.v[2].y = 30;
    ut__raster_cover(&t, W, H, cover);
    t.v[2].x = NAN;
    ut__raster_cover(&t, W, H, cover);
    t.v[2].x = 1e30f; t.v[2].y = -1e30f;
    ut__raster_cover(&t, W, H, cover);
    for (i = 0; i < W * H; i++)
        sum += (int)cover[i] > 1;
    assert_int_equal(sum, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fan_watertight),
        cmocka_unit_test(test_fan_through_centres),
        cmocka_unit_test(test_grid_watertight),
        cmocka_unit_test(test_degenerate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
