/* test/hard/test_wide_rows.c: the wide rows (AVX-512 or AVX2, src/raster/rows_avx512.c and
 * rows_avx2.c) against the SSE2 rows on the shapes where lanes could part from the scalar
 * arithmetic: narrow triangles (one row-mask chunk), triangles starting at every x mod 8,
 * edges through sample centres (top-left ties), equal depths (the "less" test's ties),
 * Gouraud colours over 1, under 0 and on the byte rounding's half-way points, triangles cut
 * by the image's sides; flat, Gouraud and depth-only triangles, with and without the depth
 * test, at 1 and 2 threads.  The bytes, the counters and the span hook's runs must be the
 * same.  Where the CPU has AVX-512, the AVX2 rows (test switch "avx512-rows" off) are
 * compared too; where it has neither, every render takes the SSE2 rows and the test says so. */
#include "helpers.h"
#include "raster/raster.h"
#include <stdio.h>
#include <string.h>

#define W 61
#define H 47
#define N_TRIS 700

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 33;
}

/* A value in [lo, lo + span) on a grid of 1/q. */
static float grid(uint64_t *s, float lo, int span, int q)
{
    return lo + (float)(lcg(s) % (uint64_t)(span * q)) / (float)q;
}

/* Colour attributes: uniform in [-0.25, 1.25], or on a byte's half-way point (k + 1/2) / 255
 * (to_u8's ties), or exactly k / 255. */
static float colour(uint64_t *s)
{
    switch (lcg(s) % 3) {
    case 0: return ((float)(lcg(s) % 1500) - 250.0f) / 1000.0f;
    case 1: return ((float)(lcg(s) % 255) + 0.5f) / 255.0f;
    default: return (float)(lcg(s) % 256) / 255.0f;
    }
}

static void make_tris(ut__rtri *t, int n, uint64_t seed)
{
    uint64_t s = seed;
    int i, k;
    memset(t, 0, (size_t)n * sizeof *t);
    for (i = 0; i < n; i++) {
        int shape = (int)(lcg(&s) % 3);
        float x0 = grid(&s, -4.0f, W + 4, 4), y0 = grid(&s, -4.0f, H + 4, 4);
        float z = (float)(lcg(&s) % 4) / 4.0f;       /* four depths: many ties */
        for (k = 0; k < 3; k++) {
            ut__rvert *v = &t[i].v[k];
            if (shape == 0) {            /* narrow: under 3 samples wide, up to 24 tall */
                v->x = x0 + (k == 1 ? grid(&s, 0.0f, 3, 8) : 0.0f);
                v->y = y0 + (k == 2 ? grid(&s, 0.0f, 24, 2) : grid(&s, 0.0f, 2, 2));
            } else if (shape == 1) {     /* corners on sample centres: edges through them */
                v->x = (float)(int)x0 + 0.5f + (float)(lcg(&s) % 14);
                v->y = (float)(int)y0 + 0.5f + (float)(lcg(&s) % 14);
            } else {                     /* any size up to 40 samples, quarter-sample grid */
                v->x = x0 + grid(&s, -20.0f, 40, 4);
                v->y = y0 + grid(&s, -20.0f, 40, 4);
            }
            v->z = k == 0 || lcg(&s) % 2 ? z : z + 0.125f;
            v->inv_w = 1;
            v->a[0] = colour(&s);
            v->a[1] = colour(&s);
            v->a[2] = colour(&s);
        }
        for (k = 0; k < 4; k++)
            t[i].rgba[k] = colour(&s);
    }
}

/* The span hook's runs folded into one number (1 thread: one owner, in drawing order). */
typedef struct span_sum { uint64_t h; size_t runs; } span_sum;
static void on_span(void *user, const ut__span *sp)
{
    span_sum *ss = user;
    ss->h = ss->h * 1000003u + (uint64_t)(sp->y * 65536 + sp->first * 256 + sp->last) +
            ((uint64_t)sp->covered << 40) + ((uint64_t)sp->tri << 48);
    ss->runs++;
}

typedef struct result {
    uint8_t img[W * H * 4];
    ut__raster_counts rc;
    span_sum spans;
} result;

/* kind 0 flat, 1 Gouraud, 2 depth only; rows: 0 SSE2, 1 the widest, 2 AVX2 (switches). */
static void draw(const ut__rtri *t, int kind, bool depth, int threads, int rows, result *r)
{
    ut_context *ctx = th_ctx();
    ut__raster_desc d;
    memset(&d, 0, sizeof d);
    memset(r, 0, sizeof *r);
    d.w = W;
    d.h = H;
    d.ss = 1;
    d.depth_test = depth;
    d.tris_depth_only = kind == 2;
    d.color_attr = kind == 1;
    d.n_attr = kind == 1 ? 3 : 0;
    d.background[0] = 0.25f;
    d.background[3] = 1.0f;
    d.threads = threads;
    d.out_u8 = r->img;
    if (threads == 1) {
        d.span = on_span;
        d.span_user = &r->spans;
    }
    ut__test_switch(ctx, "wide-rows", rows != 0);
    ut__test_switch(ctx, "avx512-rows", rows != 2);
    assert_int_equal(ut__raster_draw(ctx, &d, t, N_TRIS, NULL, 0, NULL, &r->rc), UT_OK);
    ut_context_destroy(ctx);
}

static void test_wide_rows_hard_shapes(void **state)
{
    static ut__rtri tris[N_TRIS];
    static result ref, got;
    static const char *const kinds[3] = { "flat", "gouraud", "depth only" };
    const char *wide = ut__raster_wide();
    int seed, kind, depth, threads, rows, n = 0;
    (void)state;
    print_message("wide rows: %s\n", wide ? wide : "none on this CPU or build (SSE2 only)");
    for (seed = 1; seed <= 3; seed++) {
        make_tris(tris, N_TRIS, (uint64_t)seed * 7919u);
        for (kind = 0; kind < 3; kind++)
            for (depth = 0; depth < 2; depth++)
                for (threads = 1; threads <= 2; threads++) {
                    if (kind == 2 && !depth)
                        continue;                 /* depth-only triangles need the test */
                    draw(tris, kind, depth, threads, 0, &ref);
                    assert_true(ref.rc.pixels_shaded + ref.rc.depth_tests > 2000);
                    if (depth)
                        assert_true(ref.rc.depth_passes < ref.rc.depth_tests);   /* ties */
                    for (rows = 1; rows <= 2; rows++) {
                        draw(tris, kind, depth, threads, rows, &got);
                        if (memcmp(ref.img, got.img, sizeof ref.img) != 0)
                            fail_msg("seed %d %s depth %d %dT rows %d: bytes differ", seed,
                                     kinds[kind], depth, threads, rows);
                        assert_int_equal(got.rc.pixels_shaded, ref.rc.pixels_shaded);
                        assert_int_equal(got.rc.depth_tests, ref.rc.depth_tests);
                        assert_int_equal(got.rc.depth_passes, ref.rc.depth_passes);
                        assert_int_equal(got.spans.runs, ref.spans.runs);
                        assert_true(got.spans.h == ref.spans.h);
                        n++;
                    }
                }
    }
    print_message("%d renders compared with the SSE2 rows\n", n);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wide_rows_hard_shapes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
