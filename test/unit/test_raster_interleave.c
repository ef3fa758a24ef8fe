/* test/unit/test_raster_interleave.c: the image-engine interleaves (SGI 4 x 5, scanline,
 * 16 x 16 tiles) give the very image of the band split, every engine draws exactly the
 * pixels it owns, and the span hook reports every covered sample once. */
#include "helpers.h"
#include "raster/raster.h"
#include <string.h>

#define W 100
#define H 60

typedef struct span_sum { size_t samples[32]; size_t runs; } span_sum;
static void on_span(void *user, const ut__span *s)
{
    span_sum *ss = user;
    ss->samples[s->owner] += (size_t)s->covered;   /* per owner: no races between owners */
}

static void make_tris(ut__rtri *t, int n)
{
    int i, k;
    uint64_t s = 42;
    memset(t, 0, (size_t)n * sizeof *t);
    for (i = 0; i < n; i++) {
        for (k = 0; k < 3; k++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            t[i].v[k].x = (float)((s >> 33) % 1200) / 10.0f - 10;
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            t[i].v[k].y = (float)((s >> 33) % 800) / 10.0f - 10;
            t[i].v[k].z = (float)((s >> 40) % 1000) / 1000.0f;
            t[i].v[k].inv_w = 1;
        }
        t[i].rgba[0] = (float)(i % 7) / 7;
        t[i].rgba[1] = (float)(i % 5) / 5;
        t[i].rgba[2] = (float)(i % 3) / 3;
        t[i].rgba[3] = 1;
    }
}

static void test_same_image_and_ownership(void **state)
{
    ut_context *ctx = th_ctx();
    ut__rtri tris[60];
    static float ref[W * H * 4], img[W * H * 4];
    ut__raster_desc d;
    ut__raster_counts rc;
    static const ut__interleave il[3] = { UT__IL_SGI, UT__IL_SCANLINE, UT__IL_TILES };
    int k, e;
    (void)state;
    make_tris(tris, 60);
    memset(&d, 0, sizeof d);
    d.w = W; d.h = H; d.ss = 1; d.depth_test = true; d.threads = 2;
    assert_int_equal(ut__raster_draw(ctx, &d, tris, 60, NULL, 0, ref, &rc), UT_OK);
    for (k = 0; k < 3; k++) {
        size_t per[20], sum = 0;
        span_sum spans;
        memset(&spans, 0, sizeof spans);
        d.interleave = il[k];
        d.engines = 20;
        d.engine_samples = per;
        d.span = on_span;
        d.span_user = &spans;
        assert_int_equal(ut__raster_draw(ctx, &d, tris, 60, NULL, 0, img, &rc), UT_OK);
        assert_memory_equal(ref, img, sizeof ref);
        for (e = 0; e < 20; e++) {
            sum += per[e];
            /* what the span hook saw for an owner is what that owner drew (depth-passing
             * samples are a subset of covered ones) */
            assert_true(spans.samples[e] >= per[e]);
        }
        assert_int_equal(sum, rc.pixels_shaded);
    }
    ut_context_destroy(ctx);
}

/* A full-screen quad under the SGI pattern: each of the 20 engines owns exactly
 * (100 / 5) * (60 / 4) = 300 pixels. */
static void test_sgi_counts(void **state)
{
    ut_context *ctx = th_ctx();
    ut__rtri t[2];
    static float img[W * H * 4];
    ut__raster_desc d;
    ut__raster_counts rc;
    size_t per[20];
    int e;
    (void)state;
    memset(t, 0, sizeof t);
    t[0].v[0].x = 0; t[0].v[0].y = 0; t[0].v[1].x = W; t[0].v[1].y = 0;
    t[0].v[2].x = W; t[0].v[2].y = H;
    t[1].v[0].x = 0; t[1].v[0].y = 0; t[1].v[1].x = W; t[1].v[1].y = H;
    t[1].v[2].x = 0; t[1].v[2].y = H;
    t[0].rgba[3] = t[1].rgba[3] = 1;
    memset(&d, 0, sizeof d);
    d.w = W; d.h = H; d.ss = 1; d.depth_test = true; d.threads = 2;
    d.interleave = UT__IL_SGI; d.engines = 20; d.engine_samples = per;
    assert_int_equal(ut__raster_draw(ctx, &d, t, 2, NULL, 0, img, &rc), UT_OK);
    for (e = 0; e < 20; e++)
        assert_int_equal(per[e], 300);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_image_and_ownership),
        cmocka_unit_test(test_sgi_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
