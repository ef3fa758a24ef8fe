/* test/hard/test_watertight.c: shared edges cover every pixel exactly once in the float
 * path (DESIGN.md, top-left rule).  Oracles: exact point-in-polygon (a convex fan) and
 * point-in-rectangle (a jittered grid), evaluated in double at pixel centres; and the rule
 * itself (every sample of the box tested against the three edges, ut__raster_cover_ref),
 * which the rasterizer's row masks, spans and run ends (ut__raster_cover) must match.  Every
 * case runs through both row loops: the SSE2 (or scalar) rows and, where the CPU has
 * AVX-512 or AVX2 (ut__raster_wide), the widest rows; elsewhere the second run repeats the
 * first. */
#include "helpers.h"
#include "raster/raster.h"
#include "core/image_impl.h"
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
static void fan_case(bool wide, int n, double cx, double cy, double r, double rot,
                     const int (*dirs)[2], int *doubles, int *holes, int *outside)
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
        ut__raster_cover(&t, W, H, wide, cover);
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

/* Fans of radius 10 to 35 (triangles wider than a row mask: runs found by their ends) and,
 * from case 40 on, of radius 2 to 6 (narrow: row masks). */
static void test_fan_watertight(void **state)
{
    uint64_t seed = 12345;
    int k;
    (void)state;
    for (k = 0; k < 80; k++) {
        int doubles, holes, outside;
        int n = 3 + (int)(rnd(&seed) * 40);
        double cx = 30 + rnd(&seed) * 36, cy = 30 + rnd(&seed) * 36;
        double r = k < 40 ? 10 + rnd(&seed) * 25 : 2 + rnd(&seed) * 4;
        /* every 4th case: the centre exactly on a pixel centre, the worst case for ties */
        if (k % 4 == 0) {
            cx = floor(cx) + 0.5;
            cy = floor(cy) + 0.5;
        }
        double rot = rnd(&seed);
        int wide;
        for (wide = 0; wide < 2; wide++) {
            fan_case(wide, n, cx, cy, r, rot, NULL, &doubles, &holes, &outside);
            if (doubles || holes || outside)
                fail_msg("fan %d (n=%d, %s rows): %d doubles, %d holes, %d outside", k, n,
                         wide ? "wide" : "SSE2", doubles, holes, outside);
        }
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
    for (k = 0; k < 12; k++) {
        int doubles, holes, outside;
        double r = 20.3 + 4.1 * (k / 2), c = 47.5 + ((k / 2) % 3);
        fan_case(k & 1, 24, c, c, r, 0, dirs, &doubles, &holes, &outside);
        total += doubles + holes + outside;
        if (doubles || holes || outside)
            print_error("fan through centres r=%g: %d doubles, %d holes, %d outside\n", r,
                        doubles, holes, outside);
    }
    assert_int_equal(total, 0);
}

/* A jittered grid of N x N cells of `cell` pixels split into triangles (both diagonals),
 * integer and half-integer corners included: every pixel of the rectangle once, nothing
 * outside.  Returns the pixels that are wrong. */
#define GRID_MAX 40
static int grid_case(bool wide, int N, double cell, double jitter, uint64_t seed)
{
    double gx[GRID_MAX + 1][GRID_MAX + 1], gy[GRID_MAX + 1][GRID_MAX + 1];
    uint32_t cover[W * H];
    int i, j, x, y, bad = 0;
    memset(cover, 0, sizeof cover);
    for (i = 0; i <= N; i++)
        for (j = 0; j <= N; j++) {
            double jx = (i == 0 || i == N) ? 0 : (rnd(&seed) - 0.5) * jitter;
            double jy = (j == 0 || j == N) ? 0 : (rnd(&seed) - 0.5) * jitter;
            if (jitter >= 2 && (i + j) % 5 == 0 && i > 0 && i < N && j > 0 && j < N) {
                jx = floor(jx) + 0.5;     /* interior vertices on pixel centres and edges */
                jy = floor(jy);
            }
            gx[i][j] = 4 + i * cell + jx;
            gy[i][j] = 3 + j * cell + jy;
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
            ut__raster_cover(&a, W, H, wide, cover);
            ut__raster_cover(&b, W, H, wide, cover);
        }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double qx = x + 0.5, qy = y + 0.5;
            /* rectangle [4, 4 + cell N) x [3, 3 + cell N): left and top edges inclusive */
            bool in = qx >= 4 && qx < 4 + cell * N && qy >= 3 && qy < 3 + cell * N;
            if (cover[y * W + x] != (uint32_t)in)
                bad++;
        }
    return bad;
}

/* 9.5-pixel cells (wider than a row mask), and cells of 2.25 pixels (jittered by at most
 * 0.4, so that every quad stays convex), 2 (integer corners) and 2.5 (corners alternately
 * on pixel edges and centres), which row masks draw. */
static void test_grid_watertight(void **state)
{
    int wide;
    (void)state;
    for (wide = 0; wide < 2; wide++) {
        assert_int_equal(grid_case(wide, 9, 9.5, 6, 777), 0);
        assert_int_equal(grid_case(wide, GRID_MAX, 2.25, 0.8, 778), 0);
        assert_int_equal(grid_case(wide, GRID_MAX, 2.0, 0, 779), 0);
        assert_int_equal(grid_case(wide, 36, 2.5, 0, 780), 0);
    }
}

/* The rasterizer against the rule: random triangles of every shape (tiny, narrow, wide,
 * slivers, horizontal and vertical edges, corners on pixel centres and edges, corners far
 * outside the image, a million pixels away) cover exactly the pixels the per-sample edge
 * test gives. */
static void test_draw_matches_rule(void **state)
{
    static uint32_t a[W * H], b[W * H];
    uint64_t seed = 4242;
    int k, i, wide, bad = 0;
    (void)state;
    print_message("wide rows: %s\n", ut__raster_wide() ? ut__raster_wide()
                  : "none on this CPU or build: the SSE2 (or scalar) rows only");
    for (k = 0; k < 6000; k++) {
        ut__rtri t;
        double cx = -10 + rnd(&seed) * (W + 20), cy = -10 + rnd(&seed) * (H + 20);
        double size = k % 3 == 0 ? rnd(&seed) * 3 : k % 3 == 1 ? rnd(&seed) * 12
                                                                : rnd(&seed) * 150;
        int v;
        memset(&t, 0, sizeof t);
        for (v = 0; v < 3; v++) {
            double x = cx + (rnd(&seed) - 0.5) * size, y = cy + (rnd(&seed) - 0.5) * size;
            if (k % 7 == 0 && v > 0)        /* sliver: nearly on the line of v0 and v1 */
                x = t.v[0].x + (t.v[1].x - t.v[0].x) * 2 + rnd(&seed) * 0.01, y = cy;
            if (k % 5 == 0) {               /* on pixel centres or edges */
                x = floor(x) + (v & 1 ? 0.5 : 0);
                y = floor(y) + (v == 2 ? 0.5 : 0);
            }
            if (k % 11 == 0 && v == 1)      /* an edge exactly horizontal */
                y = t.v[0].y;
            if (k % 13 == 0 && v == 2)      /* an edge exactly vertical */
                x = t.v[1].x;
            if (k % 17 == 0 && v == 2)      /* far away */
                x = cx + (rnd(&seed) - 0.5) * 2e6;
            t.v[v].x = (float)x;
            t.v[v].y = (float)y;
        }
        memset(b, 0, sizeof b);
        ut__raster_cover_ref(&t, W, H, b);
        for (wide = 0; wide < 2; wide++) {
            memset(a, 0, sizeof a);
            ut__raster_cover(&t, W, H, wide, a);
            for (i = 0; i < W * H; i++)
                if (a[i] != b[i]) {
                    if (bad < 5)
                        print_error("triangle %d (%.9g %.9g, %.9g %.9g, %.9g %.9g), %s rows: "
                                    "pixel %d %d drawn %u times, the rule says %u\n", k,
                                    t.v[0].x, t.v[0].y, t.v[1].x, t.v[1].y, t.v[2].x,
                                    t.v[2].y, wide ? "wide" : "SSE2", i % W, i / W, a[i],
                                    b[i]);
                    bad++;
                }
        }
    }
    assert_int_equal(bad, 0);
}

/* The resolve's float -> byte conversion against ut__unorm8 (round(clamp(c) * 255), NaN
 * to 0): the rounding ties k + 1/2 and their float neighbours, specials, and a sweep. */
static void test_u8_conversion(void **state)
{
    enum { N = 4096 };
    static float src[N];
    static uint8_t dst[N];
    size_t n = 0, i;
    int k;
    (void)state;
    for (k = 0; k < 255 && n + 3 <= N; k++) {
        float tie = (float)((k + 0.5) / 255.0);
        src[n++] = tie;
        src[n++] = nextafterf(tie, 0);
        src[n++] = nextafterf(tie, 1);
    }
    src[n++] = NAN;
    src[n++] = INFINITY;
    src[n++] = -INFINITY;
    src[n++] = -0.0f;
    src[n++] = 1.0f;
    src[n++] = nextafterf(1.0f, 0);
    src[n++] = 1e-40f;
    src[n++] = 3.5f;
    while (n < N) {
        src[n] = (float)((double)n / (N - 300) * 1.2 - 0.1);
        n++;
    }
    for (k = 0; k < 3; k++) {          /* every alignment and tail length */
        ut__raster_test_u8(src + k, dst + k, N - 2 * (size_t)k - 1);
        for (i = (size_t)k; i < N - (size_t)k - 1; i++)
            if (dst[i] != ut__unorm8(src[i]))
                fail_msg("u8(%.9g) = %u, ut__unorm8 says %u", src[i], dst[i],
                         ut__unorm8(src[i]));
    }
}

/* Zero-area and NaN triangles cover nothing and do not crash. */
static void test_degenerate(void **state)
{
    uint32_t cover[W * H];
    ut__rtri t;
    int i, sum = 0, wide;
    (void)state;
    for (wide = 0; wide < 2; wide++) {
        memset(cover, 0, sizeof cover);
        memset(&t, 0, sizeof t);
        t.v[0].x = 10; t.v[0].y = 10; t.v[1].x = 50; t.v[1].y = 50;
        t.v[2].x = 30; t.v[2].y = 30;
        ut__raster_cover(&t, W, H, wide, cover);
        t.v[2].x = NAN;
        ut__raster_cover(&t, W, H, wide, cover);
        t.v[2].x = 1e30f; t.v[2].y = -1e30f;
        ut__raster_cover(&t, W, H, wide, cover);
        for (i = 0; i < W * H; i++)
            sum += (int)cover[i] > 1;
    }
    assert_int_equal(sum, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fan_watertight),
        cmocka_unit_test(test_fan_through_centres),
        cmocka_unit_test(test_grid_watertight),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_draw_matches_rule),
        cmocka_unit_test(test_u8_conversion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
