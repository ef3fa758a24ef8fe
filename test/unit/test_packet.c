/* test/unit/test_packet.c: the BVH's ray packets (src/ray/packet.c).  Each lane of a packet
 * gets what the single-ray walk gives that ray (closest hit: t bit for bit, primitive and
 * barycentrics; any hit: occluded or not), for every lane test (AVX2 where the CPU has it,
 * SSE2, plain C, forced through the test switches), on coherent 4 x 2 packets from an eye
 * and incoherent ones from anywhere over a torus of 7200 triangles (shared edges and
 * vertices) beside a 16 x 16 grid of unit squares, degenerate and duplicated triangles:
 * rays straight down through the grid's vertices and edges, rays grazing the grid's plane
 * and axis-parallel rays included.  The Whitted tracer's image and ray counts are the same
 * byte for byte with its eye-ray and shadow-ray packets on and off (test switch
 * "single-rays" off and on), on the SPD teapot and balls scenes at odd sizes, with supersampling, a
 * tent filter, coverage alpha and --spd corner rays. */
#include "helpers.h"
#include "ray/ray.h"
#include "core/core.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static double urand(uint32_t *s)
{
    *s = *s * 1103515245u + 12345u;
    return (double)(*s >> 8) / 16777216.0;
}

#define TU 120
#define TV 30
#define GRID 16

/* The torus (TU x TV quads, two triangles each, indexed), the grid, 40 degenerate
 * triangles (corners on a line, or one point), 40 copies of torus triangles and a copy of
 * the grid (ties everywhere on it, to the lower index). */
static ut_scene *scene_new(ut_context *ctx)
{
    size_t nv = TU * TV + (GRID + 1) * (GRID + 1) + 3 * 40;
    size_t nt = 2 * TU * TV + 4 * GRID * GRID + 40 + 40, v = 0, t = 0, i;
    ut_vec3f *pos = malloc(nv * sizeof *pos);
    uint32_t *idx = malloc(3 * nt * sizeof *idx);
    ut_mesh_desc md;
    ut_mesh *mesh = NULL;
    ut_scene *sc = NULL;
    int a, b;
    assert_true(pos && idx);
    for (a = 0; a < TU; a++)
        for (b = 0; b < TV; b++) {
            double u = 6.283185307179586 * a / TU, w = 6.283185307179586 * b / TV;
            double r = 4 + 1.5 * cos(w);
            pos[v++] = (ut_vec3f){ (float)(8 + r * cos(u)), (float)(8 + r * sin(u)),
                                   (float)(3 + 1.5 * sin(w)) };
        }
    for (a = 0; a < TU; a++)
        for (b = 0; b < TV; b++) {
            uint32_t p00 = (uint32_t)(a * TV + b), p01 = (uint32_t)(a * TV + (b + 1) % TV);
            uint32_t p10 = (uint32_t)((a + 1) % TU * TV + b);
            uint32_t p11 = (uint32_t)((a + 1) % TU * TV + (b + 1) % TV);
            uint32_t q[6] = { p00, p10, p11, p00, p11, p01 };
            memcpy(idx + 3 * t, q, sizeof q);
            t += 2;
        }
    for (a = 0; a <= GRID; a++)
        for (b = 0; b <= GRID; b++)
            pos[v++] = (ut_vec3f){ (float)b, (float)a, 0 };
    for (a = 0; a < GRID; a++)
        for (b = 0; b < GRID; b++) {
            uint32_t g = (uint32_t)(TU * TV + a * (GRID + 1) + b), G = GRID + 1;
            uint32_t q[6] = { g, g + 1, g + G + 1, g, g + G + 1, g + G };
            memcpy(idx + 3 * t, q, sizeof q);
            t += 2;
        }
    for (i = 0; i < 40; i++) {   /* degenerate: on the grid's plane and above it */
        float x = (float)(i % 8) * 2 + 0.5f, y = (float)(i / 8) * 3 + 0.5f;
        float z = i % 2 ? 0 : 1;
        pos[v] = (ut_vec3f){ x, y, z };
        pos[v + 1] = (ut_vec3f){ x + 1, y + 1, z };
        pos[v + 2] = i % 4 == 0 ? pos[v] : (ut_vec3f){ x + 0.5f, y + 0.5f, z };
        idx[3 * t] = (uint32_t)v;
        idx[3 * t + 1] = (uint32_t)v + 1;
        idx[3 * t + 2] = (uint32_t)v + 2;
        v += 3;
        t++;
    }
    for (i = 0; i < 40; i++, t++)  /* duplicates: the same t, the lower index wins */
        memcpy(idx + 3 * t, idx + 3 * (i * 97), 3 * sizeof *idx);
    /* the grid again */
    memcpy(idx + 3 * t, idx + 3 * 2 * TU * TV, 3 * 2 * GRID * GRID * sizeof *idx);
    memset(&md, 0, sizeof md);
    md.n_positions = nv;
    md.positions = pos;
    md.n_tris = nt;
    md.pos_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &md, &mesh), UT_OK);
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    assert_int_equal(ut_scene_add_mesh(sc, mesh, -1, NULL), UT_OK);
    ut_mesh_free(mesh);
    free(pos);
    free(idx);
    return sc;
}

static void ray_set(ut__ray *r, ut__d3 o, ut__d3 d, double tmax)
{
    r->o = o;
    r->d = d;
    r->tmin = 0;
    r->tmax = tmax;
    ut__ray_setup(r);
}

/* Packet kind k (0..5) number n: coherent from an eye, incoherent, straight down through
 * grid vertices / edges / diagonals, grazing the grid's plane, axis-parallel. */
static void make_packet(int k, int n, uint32_t *s, ut__ray r[UT__PACKET])
{
    int i;
    ut__d3 eye = ut__v3(8 + 20 * (urand(s) - 0.5), 8 + 20 * (urand(s) - 0.5), 12 + 8 * urand(s));
    ut__d3 aim = ut__v3(16 * urand(s), 16 * urand(s), 3 * urand(s));
    for (i = 0; i < UT__PACKET; i++) {
        double tmax = n % 3 == 0 ? HUGE_VAL : 40 * urand(s);
        int gx = (int)(urand(s) * GRID), gy = (int)(urand(s) * GRID);
        ut__d3 o, d;
        switch (k) {
        case 0:
            o = eye;
            d = ut__v3_sub(ut__v3(aim.x + 0.02 * (i % 4), aim.y + 0.02 * (i / 4), aim.z), eye);
            break;
        case 1:
            o = ut__v3(24 * urand(s) - 4, 24 * urand(s) - 4, 10 * urand(s) - 2);
            d = ut__v3(urand(s) - 0.5, urand(s) - 0.5, urand(s) - 0.5);
            break;
        case 2:
            o = ut__v3(gx + (n % 3) * 0.5 * (i & 1), gy + (n % 3 == 2 ? 0.5 : 0), 2 + i);
            d = ut__v3(0, 0, -1);
            break;
        case 3:
            o = ut__v3(gx + 0.25 * (i % 4), gy + 0.25 * (i % 4), 5);
            d = ut__v3(0.001 * (n % 2), 0, -1);
            break;
        case 4:
            o = ut__v3(-1, gy + (i % 2) * 0.5, 0);
            d = ut__v3(1, 0.01 * (i / 2) * (n % 2), 0);
            break;
        default:
            o = ut__v3(gx + 0.5, gy, 0.5 + i);
            d = i % 3 == 0 ? ut__v3(1, 0, 0) : i % 3 == 1 ? ut__v3(0, -1, 0) : ut__v3(0, 0, -1);
            break;
        }
        ray_set(&r[i], o, d, tmax);
    }
}

/* The closest hit over every primitive (the reference the BVH walks answer to). */
static void brute(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    uint32_t i;
    h->t = r->tmax;
    h->prim = UINT32_MAX;
    for (i = 0; i < tc->rt->n_prims; i++)
        ut__prim_hit(tc, i, r, h);
}

static void check_packet(const ut__tctx *tc, const ut__ray r[UT__PACKET], bool exhaustive,
                         size_t *hits)
{
    ut__hit hs[UT__PACKET], hp[UT__PACKET];
    unsigned got, occl;
    int i;
    for (i = 0; i < UT__PACKET; i++) {
        hs[i].t = hp[i].t = r[i].tmax;
        hs[i].prim = hp[i].prim = UINT32_MAX;
        memset(hs[i].b, 0, sizeof hs[i].b);
        memset(hp[i].b, 0, sizeof hp[i].b);
    }
    got = ut__bvh_closest8(tc, r, hp);
    occl = ut__bvh_any8(tc, r);
    for (i = 0; i < UT__PACKET; i++) {
        bool one = ut__bvh_closest(tc, &r[i], &hs[i]);
        assert_int_equal(one, got >> i & 1);
        assert_memory_equal(&hs[i].t, &hp[i].t, sizeof hs[i].t);
        assert_int_equal(hs[i].prim, hp[i].prim);
        assert_memory_equal(hs[i].b, hp[i].b, sizeof hs[i].b);
        assert_int_equal(ut__bvh_any(tc, &r[i]), occl >> i & 1);
        *hits += one;
        if (exhaustive) {
            ut__hit hb;
            brute(tc, &r[i], &hb);
            assert_memory_equal(&hb.t, &hp[i].t, sizeof hb.t);
            assert_int_equal(hb.prim, hp[i].prim);
        }
    }
}

static void test_packet_equals_single(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = scene_new(ctx);
    int isa, top = UT__PACKET_C;
    (void)state;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    top = ut__packet_avx2_available() ? UT__PACKET_AVX2 : UT__PACKET_SSE2;
#endif
    for (isa = top; isa >= UT__PACKET_C; isa--) {
        ut__rt rt;
        ut__rcount cnt;
        ut__tctx tc;
        uint32_t s = 12345;
        size_t hits = 0, n_rays = 0;
        int k, n;
        ut__test_switch(ctx, "avx2-packet", isa == UT__PACKET_AVX2);
        ut__test_switch(ctx, "sse2-packet", isa >= UT__PACKET_SSE2);
        assert_int_equal(ut__rt_build(ctx, sc, 0, UT_ACCEL_BVH, &rt), UT_OK);
        assert_int_equal(rt.packet, isa);
        memset(&cnt, 0, sizeof cnt);
        memset(&tc, 0, sizeof tc);
        tc.rt = &rt;
        tc.cnt = &cnt;
        for (k = 0; k < 6; k++)
            for (n = 0; n < 60; n++) {
                ut__ray r[UT__PACKET];
                make_packet(k, n, &s, r);
                check_packet(&tc, r, isa == top && k >= 2 && n < 20, &hits);
                n_rays += UT__PACKET;
            }
        print_message("lanes %d: %lu of %lu rays hit\n", isa, (unsigned long)hits,
                      (unsigned long)n_rays);
        assert_true(hits > n_rays / 4 && hits < n_rays);   /* both kinds of result seen */
        ut__rt_free(&rt);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_tracer_packets_on_off(void **state)
{
    static const char *const files[2] = { "scenes/teapot-s1.nff", "scenes/balls-s1.nff" };
    ut_context *ctx = th_ctx();
    int f, v;
    (void)state;
    for (f = 0; f < 2; f++)
        for (v = 0; v < 4; v++) {
            ut_scene *sc = NULL;
            ut_render_opts o;
            ut_render_stats rs[2];
            ut_image *img[2];
            int k;
            assert_int_equal(ut_scene_load(ctx, files[f], &sc), UT_OK);
            memset(&o, 0, sizeof o);
            o.mode = UT_MODE_RAY;
            o.width = v == 1 ? 29 : 45;
            o.height = v == 1 ? 23 : 38;
            o.alpha = v == 2;
            o.ray.spd = v == 3;            /* corner rays, in 4 x 2 blocks of corners */
            o.raster.supersample = v == 1 ? 2 : 1;
            o.raster.filter = v == 1 ? UT_FILTER_TENT3 : UT_FILTER_DEFAULT;
            o.threads = 2;
            for (k = 0; k < 2; k++) {
                ut__test_switch(ctx, "single-rays", k != 0);   /* k = 0: packets */
                img[k] = th_render_scene(ctx, sc, &o, &rs[k]);
            }
            assert_memory_equal(ut_image_cdata(img[0]), ut_image_cdata(img[1]),
                                (size_t)o.height * ut_image_stride(img[0]));
            assert_int_equal(rs[0].ray.eye, rs[1].ray.eye);
            assert_int_equal(rs[0].ray.eye_hit, rs[1].ray.eye_hit);
            assert_int_equal(rs[0].ray.shadow, rs[1].ray.shadow);
            assert_int_equal(rs[0].ray.reflect, rs[1].ray.reflect);
            assert_int_equal(rs[0].ray.refract, rs[1].ray.refract);
            assert_true(rs[0].ray.eye_hit > 0 && rs[0].ray.shadow > 0);
            /* the packets ran: their walk counts box tests per lane of each quad it visits */
            assert_true(rs[0].ray.node_tests != rs[1].ray.node_tests);
            print_message("%s v%d: node tests %lu packets, %lu single\n", files[f], v,
                          (unsigned long)rs[0].ray.node_tests,
                          (unsigned long)rs[1].ray.node_tests);
            for (k = 0; k < 2; k++)
                ut_image_free(img[k]);
            ut_scene_free(sc);
        }
    ut__test_switch(ctx, "single-rays", true);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_packet_equals_single),
        cmocka_unit_test(test_tracer_packets_on_off),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
