/* test/unit/test_ray.c: the ray tracer (src/ray) against analytic oracles: quadratic and
 * quadric roots, sphere hit distances and normals, Snell's law and total internal
 * reflection, a Lambert-lit sphere per pixel, glass of IOR 1 as if absent, ray counts of a
 * matte scene, identical images for every accelerator and thread count, the blur filters
 * against the filtered box image, and every SPD scene rendering. */
#include "helpers.h"
#include "ray/ray.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ut__ray mkray(ut_vec3d o, ut_vec3d d)
{
    ut__ray r;
    r.o = o;
    r.d = d;
    r.tmin = 0;
    r.tmax = HUGE_VAL;
    ut__ray_setup(&r);
    return r;
}

/* The course's warning: roots 100 and 100.001 must both be found, apart. */
static void test_quadratic_close_roots(void **state)
{
    double t[2];
    (void)state;
    assert_int_equal(ut__quadratic(1, -200.001, 100 * 100.001, t), 2);
    print_message("roots %.12f %.12f\n", t[0], t[1]);
    assert_true(fabs(t[0] - 100) < 1e-9);
    assert_true(fabs(t[1] - 100.001) < 1e-9);
    /* linear (a = 0) and no-root cases */
    assert_int_equal(ut__quadratic(0, 2, -4, t), 1);
    assert_true(t[0] == 2);
    assert_int_equal(ut__quadratic(1, 0, 1, t), 0);
    /* small root of a large-b equation without cancellation: t^2 - 1e8 t + 1 */
    assert_int_equal(ut__quadratic(1, -1e8, 1, t), 2);
    assert_true(fabs(t[0] - 1e-8) < 1e-20);
}

/* A sphere as a quadric: x^2 + y^2 + z^2 - 2 cx x - 2 cy y + (cx^2 + cy^2 - r^2) = 0 with
 * the ray along +x at y = 0 crossing it at exactly 100 and 100.001 (a nearly tangent ray). */
static void test_quadric_tangent(void **state)
{
    double cx = 100.0005, cy = 1, r2 = 0.0005 * 0.0005 + 1, q[10] = { 1, 1, 1, 0, 0, 0, 0, 0,
                                                                       0, 0 };
    double t[2];
    ut__ray r = mkray(ut_v3d(0, 0, 0), ut_v3d(1, 0, 0));
    ut_vec3d n;
    (void)state;
    q[6] = -2 * cx;
    q[7] = -2 * cy;
    q[9] = cx * cx + cy * cy - r2;
    assert_int_equal(ut__ray_quadric(q, &r, t), 2);
    print_message("quadric roots %.9f %.9f\n", t[0], t[1]);
    assert_true(fabs(t[0] - 100) < 1e-6 && fabs(t[1] - 100.001) < 1e-6);
    /* from just past the first root (the offset origin), only the second is found */
    r = mkray(ut__offset(ut_v3d(t[0], 0, 0), ut_v3d(1, 0, 0), 100), ut_v3d(1, 0, 0));
    assert_int_equal(ut__ray_quadric(q, &r, t), 1);
    assert_true(fabs(r.o.x + t[0] - 100.001) < 1e-6);
    n = ut__quadric_normal(q, ut_v3d(100, 0, 0));
    assert_true(n.x < 0);                  /* outward at the entry */
    /* the degenerate linear case: the plane x = 5 (G = 1, J = -5) */
    memset(q, 0, sizeof q);
    q[6] = 1;
    q[9] = -5;
    r = mkray(ut_v3d(0, 1, 2), ut_v3d(2, 0, 0));
    assert_int_equal(ut__ray_quadric(q, &r, t), 1);
    assert_true(t[0] == 2.5);
}

static ut_scene *scene_of(ut_context *ctx)
{
    ut_scene *sc = NULL;
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    return sc;
}

/* Unit sphere at (0, 0, -5): rays from the origin hit at t = 5 - sqrt(1 - s^2) with the
 * normal (x, y, z - (-5)); also grazing rays from 1e4 away (relative error stated). */
static void test_sphere_hits(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = scene_of(ctx);
    ut__rt rt;
    ut__rcount cnt;
    ut__tctx tc;
    int i;
    double worst = 0, worst_graze = 0;
    (void)state;
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(0, 0, -5), 1, -1, NULL), UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 16, UT_ACCEL_BVH, &rt), UT_OK);
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = &rt;
    tc.cnt = &cnt;
    for (i = 0; i < 100; i++) {
        double s = i / 100.0, want = 5 - sqrt(1 - s * s);
        ut__ray r = mkray(ut_v3d(s, 0, 0), ut_v3d(0, 0, -1));
        ut__hit h = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } };
        ut_vec3d p, ng, ns;
        assert_true(ut__rt_closest(&tc, &r, &h));
        if (fabs(h.t - want) > worst)
            worst = fabs(h.t - want);
        ut__prim_surface(&rt, &r, &h, &p, &ng, &ns);
        assert_true(fabs(ng.x - s) < 1e-12 && fabs(ng.z - sqrt(1 - s * s)) < 1e-12);
    }
    /* grazing: from z = 1e4 at height 1 - 1e-k; the hit z = -5 + sqrt(1 - y^2) */
    for (i = 2; i <= 12; i++) {
        double y = 1 - pow(10, -i), z = -5 + sqrt((1 - y) * (1 + y)), err;
        ut__ray r = mkray(ut_v3d(0, y, 1e4), ut_v3d(0, 0, -1));
        ut__hit h = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } };
        ut_vec3d p, ng, ns;
        assert_true(ut__rt_closest(&tc, &r, &h));
        ut__prim_surface(&rt, &r, &h, &p, &ng, &ns);
        err = fabs(ut_v3d_length(ut_v3d_sub(p, ut_v3d(0, 0, -5))) - 1);
        if (err > worst_graze)
            worst_graze = err;
        assert_true(fabs(p.z - z) < 1e-6);   /* the ray's t is accurate to ~1e-12 of 1e4 */
    }
    print_message("sphere: worst |t - t*| %.2e; grazing from 1e4: worst ||p - c| - r| %.2e\n",
                  worst, worst_graze);
    assert_true(worst < 1e-14 * 8);
    assert_true(worst_graze < 1e-15 * 8);
    /* a ray missing by 1e-9 misses; a ray through the centre from inside hits once */
    {
        ut__ray r = mkray(ut_v3d(0, 1 + 1e-9, 1e4), ut_v3d(0, 0, -1));
        ut__hit h = { HUGE_VAL, UINT32_MAX, { 0, 0, 0 } };
        assert_false(ut__rt_closest(&tc, &r, &h));
        r = mkray(ut_v3d(0, 0, -5), ut_v3d(0, 0, 1));
        assert_true(ut__rt_closest(&tc, &r, &h));
        assert_true(fabs(h.t - 1) < 1e-15);
    }
    ut__rt_free(&rt);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Snell: n1 sin(i) = n2 sin(t); total internal reflection above asin(n2 / n1). */
static void test_snell_and_tir(void **state)
{
    int i;
    double crit = asin(1 / 1.5);
    (void)state;
    for (i = 0; i < 90; i++) {
        double a = i * 3.14159265358979323846 / 180;
        ut_vec3d d = ut_v3d(sin(a), -cos(a), 0), n = ut_v3d(0, 1, 0), t = ut_v3d(0, 0, 0);
        assert_true(ut__refract(d, n, 1 / 1.5, &t));         /* air into glass: always */
        assert_true(fabs(t.x - sin(a) / 1.5) < 1e-12 && t.y < 0 && t.z == 0);
        if (a < crit - 1e-9) {                               /* glass into air */
            assert_true(ut__refract(d, n, 1.5, &t));
            assert_true(fabs(t.x - 1.5 * sin(a)) < 1e-12);
        } else if (a > crit + 1e-9) {
            assert_false(ut__refract(d, n, 1.5, &t));
        }
    }
    /* around the critical angle */
    {
        ut_vec3d n = ut_v3d(0, 1, 0), t;
        double lo = crit - 1e-7, hi = crit + 1e-7;
        assert_true(ut__refract(ut_v3d(sin(lo), -cos(lo), 0), n, 1.5, &t));
        assert_true(t.x > 0.9999);                            /* nearly grazing out */
        assert_false(ut__refract(ut_v3d(sin(hi), -cos(hi), 0), n, 1.5, &t));
    }
}

static ut_image *render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o, int w,
                        int h, ut_pixel_format fmt, ut_render_stats *rs)
{
    ut_image *img = NULL;
    ut_render_opts oo = *o;
    ut_status st;
    assert_int_equal(ut_image_create(ctx, w, h, fmt, &img), UT_OK);
    oo.mode = UT_MODE_RAY;
    st = ut_render(ctx, sc, &oo, img, rs);
    if (st != UT_OK)
        print_message("render: %s\n", ut_last_error(ctx));
    assert_int_equal(st, UT_OK);
    return img;
}

/* A diffuse sphere (ka 0, kd 1, ks 0) at 1e5 lit by one point light, under an orthographic
 * camera: every pixel equals kd C max(0, N.L) at the analytic hit point (within float
 * rounding), so no acne: the unlit fraction is the analytic one.  A blocker sphere casts
 * a shadow: pixels whose analytic segment to the light crosses it are 0 (no leaks). */
static void test_lambert_far_from_origin(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = scene_of(ctx);
    ut_material m = ut_material_default();
    ut_light l;
    ut_camera cam;
    ut_render_opts o;
    ut_render_stats rs;
    ut_image *img;
    const double C = 1e5, B = 0.45;
    ut_vec3d Lp = ut_v3d(C + 30, C + 20, C + 40), bc;
    int x, y, n_sphere = 0, n_dark = 0, n_shadow = 0, want_dark = 0;
    double worst = 0;
    (void)state;
    m.color = ut_v3f_from_d(ut_v3d(1, 1, 1));
    m.ka = 0;
    m.kd = 1;
    m.ks = 0;
    assert_int_equal(ut_scene_add_material(sc, &m, NULL), UT_OK);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(C, C, C), 1, 0, NULL), UT_OK);
    /* blocker on the way to the light, off the axis so its shadow is partial */
    bc = ut_v3d_add(ut_v3d(C, C, C), ut_v3d_scale(ut_v3d_normalize(ut_v3d(30, 20, 40)), 1.8));
    bc.x += 0.3;
    assert_int_equal(ut_scene_add_sphere(sc, bc, B, 0, NULL), UT_OK);
    memset(&l, 0, sizeof l);
    l.kind = UT_LIGHT_KIND_POINT;
    l.position = Lp;
    l.color = ut_v3f_from_d(ut_v3d(1, 1, 1));
    assert_int_equal(ut_scene_add_light(sc, &l), UT_OK);
    memset(&cam, 0, sizeof cam);
    cam.from = ut_v3d(C, C, C + 10);
    cam.at = ut_v3d(C, C, C);
    cam.up = ut_v3d(0, 1, 0);
    cam.projection = UT_PROJECTION_ORTHO;
    cam.ortho_height = 2.5;
    cam.hither = 0.5;
    cam.yon = 100;
    cam.fov_deg = 30;
    assert_int_equal(ut_scene_set_camera(sc, &cam), UT_OK);
    memset(&o, 0, sizeof o);
    img = render(ctx, sc, &o, 64, 64, UT_PIXEL_FORMAT_RGBAF32, &rs);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            double dx = (2 * (x + 0.5) / 64 - 1) * 1.25, dy = (1 - 2 * (y + 0.5) / 64) * 1.25;
            double r2 = dx * dx + dy * dy, want, ndl, dist, tt;
            ut_vec3d N, P, L, toc;
            float c[4];
            bool blocked_here;
            if (r2 > 0.97)
                continue;                          /* off the sphere or at its silhouette */
            /* is this pixel covered by the blocker as seen from the eye? */
            toc = ut_v3d_sub(ut_v3d(C + dx, C + dy, 0), ut_v3d(bc.x, bc.y, 0));
            if (ut_v3d_length(toc) < B + 0.02)
                continue;
            N = ut_v3d(dx, dy, sqrt(1 - r2));
            P = ut_v3d_add(ut_v3d(C, C, C), N);
            L = ut_v3d_sub(Lp, P);
            ndl = ut_v3d_dot(N, ut_v3d_normalize(L));
            if (fabs(ndl) < 1e-3)
                continue;                          /* the terminator */
            /* the segment P -> light against the blocker (relative coordinates) */
            toc = ut_v3d_sub(bc, P);
            tt = ut_v3d_dot(toc, L) / ut_v3d_dot(L, L);
            tt = tt < 0 ? 0 : tt > 1 ? 1 : tt;
            dist = ut_v3d_length(ut_v3d_sub(toc, ut_v3d_scale(L, tt)));
            if (fabs(dist - B) < 0.02)
                continue;                          /* the penumbra-free shadow edge */
            blocked_here = dist < B;
            want = ndl > 0 && !blocked_here ? ndl : 0;
            ut_image_get(img, x, y, c);
            n_sphere++;
            want_dark += want == 0;
            n_shadow += blocked_here && ndl > 0;
            n_dark += c[0] == 0;
            if (fabs(c[0] - want) > worst)
                worst = fabs(c[0] - want);
        }
    print_message("lambert at 1e5: %d pixels, %d dark (analytic %d, %d in the cast shadow), "
                  "worst error %.2e\n", n_sphere, n_dark, want_dark, n_shadow, worst);
    assert_true(n_sphere > 1500);
    assert_true(n_shadow > 20);
    assert_int_equal(n_dark, want_dark);
    assert_true(worst < 1e-5);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Glass (T = 1, ka = kd = ks = 0) with IOR 1 renders as if absent (the floor behind it is
 * two self-lit halves, ka 1 kd 0, so shadows play no part); IOR 1.5 does not. */
#define FLOOR "f 1 0 0 1 0 1 0 1\np 4 -6 -6 -3 0 -6 -3 0 6 -3 -6 6 -3\n" \
              "f 0 1 0 1 0 1 0 1\np 4 0 -6 -3 6 -6 -3 6 6 -3 0 6 -3\n"
#define VIEW  "v\nfrom 0 0 8\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nb 0.2 0.4 0.8\nl 5 5 5\n"

static ut_scene *glass_scene(ut_context *ctx, const char *ior)
{
    ut_scene *sc = NULL;
    char buf[512];
    size_t i;
    if (ior)
        snprintf(buf, sizeof buf, VIEW "f 1 1 1 0 0 1 1 %s\ns 0 0 0 1.5\n" FLOOR, ior);
    else
        snprintf(buf, sizeof buf, VIEW FLOOR);
    assert_int_equal(th_load(ctx, "g.nff", buf, &sc), UT_OK);
    for (i = 0; i < sc->n_materials; i++) {
        bool glass = sc->materials[i].transmit > 0;
        sc->materials[i].ka = glass ? 0 : 1;
        sc->materials[i].kd = 0;
    }
    return sc;
}

static void test_glass_ior_one(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_image *a, *b;
    ut_render_opts o;
    ut_render_stats rs;
    int x, y, differ = 0;
    (void)state;
    memset(&o, 0, sizeof o);
    sc = glass_scene(ctx, "1.0");
    a = render(ctx, sc, &o, 32, 32, UT_PIXEL_FORMAT_RGBAF32, &rs);
    assert_true(rs.ray.refract > 100);
    ut_scene_free(sc);
    sc = glass_scene(ctx, NULL);
    b = render(ctx, sc, &o, 32, 32, UT_PIXEL_FORMAT_RGBAF32, &rs);
    ut_scene_free(sc);
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++) {
            float ca[4], cb[4];
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            assert_true(fabs(ca[0] - cb[0]) < 1e-6 && fabs(ca[1] - cb[1]) < 1e-6 &&
                        fabs(ca[2] - cb[2]) < 1e-6);
        }
    ut_image_free(a);
    sc = glass_scene(ctx, "1.5");
    a = render(ctx, sc, &o, 32, 32, UT_PIXEL_FORMAT_RGBAF32, &rs);
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++) {
            float ca[4], cb[4];
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            differ += fabs(ca[0] - cb[0]) > 1e-3 || fabs(ca[1] - cb[1]) > 1e-3;
        }
    print_message("glass ior 1.5: %d of 1024 pixels differ from no glass\n", differ);
    assert_true(differ > 50);
    ut_image_free(a);
    ut_image_free(b);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A matte scene: no secondary rays at all, and the plan says so. */
static void test_matte_counts(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img;
    ut_render_opts o;
    ut_render_stats rs;
    (void)state;
    assert_int_equal(th_load(ctx, "m.nff", "v\nfrom 0 0 8\nat 0 0 0\nup 0 1 0\nangle 40\n"
                             "l 5 5 5\nl -5 5 5\nf 1 1 1 1 0 1 0 1\ns 0 0 0 1.5\n", &sc), UT_OK);
    memset(&o, 0, sizeof o);
    img = render(ctx, sc, &o, 32, 32, UT_PIXEL_FORMAT_RGBA8, &rs);
    print_message("matte: eye %lu hit %lu shadow %lu reflect %lu refract %lu\n",
                  (unsigned long)rs.ray.eye, (unsigned long)rs.ray.eye_hit,
                  (unsigned long)rs.ray.shadow, (unsigned long)rs.ray.reflect,
                  (unsigned long)rs.ray.refract);
    assert_int_equal(rs.ray.eye, 32 * 32);
    assert_true(rs.ray.eye_hit > 100 && rs.ray.eye_hit < 1024);
    assert_true(rs.ray.shadow > 0 && rs.ray.shadow <= 2 * rs.ray.eye_hit);
    assert_int_equal(rs.ray.reflect, 0);
    assert_int_equal(rs.ray.refract, 0);
    assert_false(rs.plan.secondary_rays);
    assert_true(rs.plan.shadow_rays);
    assert_true(rs.ray.tests_sphere > 0);
    ut_image_free(img);
    /* --spd: 513 x 513 corner rays for 512 x 512 */
    o.ray.spd = true;
    img = render(ctx, sc, &o, 512, 512, UT_PIXEL_FORMAT_RGBA8, &rs);
    assert_int_equal(rs.ray.eye, 513 * 513);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static bool same_pixels(const ut_image *a, const ut_image *b)
{
    ut_diff d;
    assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
    return d.max_abs_all == 0;
}

/* bvh, grid and none give the same image (same closest hits); 1 and 2 threads too; the
 * counts of rays do not depend on either. */
/* sc traced at w x h with the BVH equals its trace with --accel none, pixel for pixel and
 * in shadow rays and eye hits; returns the eye hits. */
static size_t bvh_as_none(ut_context *ctx, const ut_scene *sc, int w, int h)
{
    ut_render_opts o;
    ut_render_stats r0, r1;
    ut_image *ref, *img;
    memset(&o, 0, sizeof o);
    o.ray.accel = UT_ACCEL_NONE;
    ref = render(ctx, sc, &o, w, h, UT_PIXEL_FORMAT_RGBAF32, &r0);
    o.ray.accel = UT_ACCEL_BVH;
    img = render(ctx, sc, &o, w, h, UT_PIXEL_FORMAT_RGBAF32, &r1);
    assert_true(same_pixels(ref, img));
    assert_int_equal(r0.ray.shadow, r1.ray.shadow);
    assert_int_equal(r0.ray.eye_hit, r1.ray.eye_hit);
    ut_image_free(ref);
    ut_image_free(img);
    return r1.ray.eye_hit;
}

static void test_accels_and_threads_identical(void **state)
{
    static const char *const scenes[] = { "scenes/balls-s1.nff", "scenes/teapot-s1.nff",
                                          "scenes/rings-s1.nff", "scenes/mount-s1.nff" };
    ut_context *ctx = th_ctx();
    size_t s;
    (void)state;
    for (s = 0; s < sizeof scenes / sizeof scenes[0]; s++) {
        ut_scene *sc = NULL;
        ut_render_opts o;
        ut_render_stats r0, r1;
        ut_image *ref, *img;
        int a;
        assert_int_equal(ut_scene_load(ctx, scenes[s], &sc), UT_OK);
        memset(&o, 0, sizeof o);
        o.ray.accel = UT_ACCEL_NONE;
        o.threads = 1;
        ref = render(ctx, sc, &o, 40, 40, UT_PIXEL_FORMAT_RGBAF32, &r0);
        for (a = 0; a < 3; a++) {
            o.ray.accel = a == 0 ? UT_ACCEL_BVH : UT_ACCEL_GRID;
            o.threads = a == 2 ? 2 : 1;
            img = render(ctx, sc, &o, 40, 40, UT_PIXEL_FORMAT_RGBAF32, &r1);
            assert_true(same_pixels(ref, img));
            assert_int_equal(r0.ray.eye_hit, r1.ray.eye_hit);
            assert_int_equal(r0.ray.shadow, r1.ray.shadow);
            assert_int_equal(r0.ray.reflect, r1.ray.reflect);
            assert_int_equal(r0.ray.refract, r1.ray.refract);
            if (a == 0)
                assert_true(r1.ray.tests_sphere + r1.ray.tests_triangle + r1.ray.tests_cone <
                            r0.ray.tests_sphere + r0.ray.tests_triangle + r0.ray.tests_cone);
            ut_image_free(img);
        }
        print_message("%s: hit %lu reflect %lu refract %lu shadow %lu: identical\n", scenes[s],
                      (unsigned long)r0.ray.eye_hit, (unsigned long)r0.ray.reflect,
                      (unsigned long)r0.ray.refract, (unsigned long)r0.ray.shadow);
        ut_image_free(ref);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

/* The BVH keeps its triangles' corners as floats when every corner is a float exactly
 * (the teapot turned by a whole multiple of 90 degrees), else as doubles (turned by 37):
 * either way the image equals --accel none's (which reads the primitives' double corners)
 * and its shadow-ray count too, and the float records take 36 bytes less per triangle. */
static void test_bvh_leaf_formats(void **state)
{
    static const char fmt[] =
        "size 48 40\ncamera from 0 4 9 at 0 1 0 up 0 1 0 angle 35\n"
        "light point 4 8 6\nmaterial m color 0.9 0.8 0.7 kd 0.7 ks 0.3 shine 20\n"
        "render tess 6\nrotate x %d\ninclude scenes/teapot.bpt\n";
    static const int angles[2] = { -90, -37 };
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        ut_context *ctx = th_ctx();
        ut_scene *sc = NULL;
        ut__rt rt;
        size_t hits;
        char text[512];
        snprintf(text, sizeof text, fmt, angles[k]);
        assert_int_equal(th_load(ctx, "t.utah", text, &sc), UT_OK);
        assert_int_equal(ut__rt_build(ctx, sc, 6, UT_ACCEL_BVH, &rt), UT_OK);
        assert_true(rt.n_prims > 1000);
        if (k == 0)
            assert_true(rt.leaf_f != NULL && rt.leaf == NULL);
        else
            assert_true(rt.leaf_f == NULL && rt.leaf != NULL);
        ut__rt_free(&rt);
        hits = bvh_as_none(ctx, sc, 48, 40);
        print_message("rotate %d: %s leaf records, %lu eye hits, identical to --accel none\n",
                      angles[k], k == 0 ? "float" : "double", (unsigned long)hits);
        ut_scene_free(sc);
        ut_context_destroy(ctx);
    }
}

/* The 4-wide BVH (rt.bvh4) walked from the root: every leaf slot is under exactly one
 * child, every child's float box holds the padded boxes of all primitives under it, slots
 * 0 and 1 are used and the unused ones come last with an empty box, quads come after their
 * parent (depth-first order) and each is reached once; then a scene of one sphere (the
 * root a leaf, no quads) traced as with --accel none. */
typedef struct q4_walk {
    const ut__rt  *rt;
    unsigned char *slot, *seen;   /* leaf slots and quads reached */
    int            depth;         /* the deepest quad reached */
} q4_walk;

static void q4_box_holds(const ut__rt *rt, const float lo[3], const float hi[3], size_t a,
                         size_t n)
{
    size_t i;
    int k;
    for (i = a; i < a + n; i++)
        for (k = 0; k < 3; k++) {
            assert_true((double)lo[k] <= rt->box[rt->order[i]][k]);
            assert_true((double)hi[k] >= rt->box[rt->order[i]][3 + k]);
        }
}

/* the first and one-past-last leaf slot under quad qi */
static void q4_visit(q4_walk *w, uint32_t qi, int depth, size_t *first, size_t *end)
{
    const ut__bvh_quad *q = &w->rt->bvh4[qi];
    int c, k, n = 0;
    assert_true(qi < w->rt->n_bvh4);
    assert_false(w->seen[qi]);
    w->seen[qi] = 1;
    assert_true(depth <= 48 + 64);
    if (depth > w->depth)
        w->depth = depth;
    *first = SIZE_MAX;
    *end = 0;
    for (c = 0; c < 4; c++) {
        float lo[3], hi[3];
        size_t a, b, i;
        if (q->count[c] == UT__QUAD_EMPTY) {
            assert_true(c >= 2);
            for (k = 0; k < 3; k++)
                assert_true(q->b[k][c] == HUGE_VALF && q->b[3 + k][c] == -HUGE_VALF);
            continue;
        }
        assert_int_equal(n, c);           /* no used slot after an unused one */
        n++;
        for (k = 0; k < 3; k++) {
            lo[k] = q->b[k][c];
            hi[k] = q->b[3 + k][c];
        }
        if (q->count[c]) {
            assert_true(q->count[c] <= 4);
            a = q->ref[c];
            b = a + q->count[c];
            assert_true(b <= w->rt->n_prims);
            for (i = a; i < b; i++) {
                assert_false(w->slot[i]);
                w->slot[i] = 1;
            }
        } else {
            assert_true(q->ref[c] > qi);
            q4_visit(w, q->ref[c], depth + 1, &a, &b);
        }
        q4_box_holds(w->rt, lo, hi, a, b - a);
        if (a < *first)
            *first = a;
        if (b > *end)
            *end = b;
    }
    assert_true(n >= 2);
}

static void test_bvh4_structure(void **state)
{
    static const char teapot[] =
        "size 48 40\ncamera from 0 4 9 at 0 1 0 up 0 1 0 angle 35\n"
        "light point 4 8 6\nrender tess 6\nrotate x -37\ninclude scenes/teapot.bpt\n";
    static const char one[] =
        "v\nfrom 0 0 6\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 32 32\n"
        "b 0 0 0\nl 3 3 6\nf 1 0.5 0.2 0.7 0.3 20 0 1\ns 0 0 0 1\n";
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut__rt rt;
    q4_walk w;
    size_t i, a, b, n4 = 0;
    (void)state;
    assert_int_equal(th_load(ctx, "t.utah", teapot, &sc), UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 6, UT_ACCEL_BVH, &rt), UT_OK);
    assert_true(rt.n_prims > 1000 && rt.n_bvh4 > 0);
    assert_int_equal(rt.nodes[0].count, 0);
    memset(&w, 0, sizeof w);
    w.rt = &rt;
    w.slot = calloc(rt.n_prims, 1);
    w.seen = calloc(rt.n_bvh4, 1);
    assert_non_null(w.slot);
    assert_non_null(w.seen);
    q4_visit(&w, 0, 0, &a, &b);
    assert_true(a == 0 && b == rt.n_prims);
    for (i = 0; i < rt.n_prims; i++)
        assert_true(w.slot[i]);
    for (i = 0; i < rt.n_bvh4; i++) {
        assert_true(w.seen[i]);
        n4 += rt.bvh4[i].count[3] != UT__QUAD_EMPTY;
    }
    print_message("%lu primitives: %lu quads (%lu with 4 children) from %lu binary nodes, "
                  "depth %d\n", (unsigned long)rt.n_prims, (unsigned long)rt.n_bvh4,
                  (unsigned long)n4, (unsigned long)rt.n_nodes, w.depth);
    assert_true(rt.n_bvh4 <= rt.n_nodes / 2);
    free(w.slot);
    free(w.seen);
    ut__rt_free(&rt);
    ut_scene_free(sc);
    sc = NULL;
    assert_int_equal(th_load(ctx, "one.nff", one, &sc), UT_OK);
    assert_int_equal(ut__rt_build(ctx, sc, 0, UT_ACCEL_BVH, &rt), UT_OK);
    assert_int_equal(rt.n_prims, 1);
    assert_int_equal(rt.n_bvh4, 0);
    assert_int_equal(rt.nodes[0].count, 1);
    assert_int_equal(ut__bvh_size(&rt), 1);
    ut__rt_free(&rt);
    assert_true(bvh_as_none(ctx, sc, 32, 32) > 0);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* --filter blur3 / blur5: the box-resolved image (same rays) filtered by the separable
 * (1 2 1)/4 or (1 2 4 2 1)/10 over pixels, rows then columns, clamped at the borders; the
 * expected image is computed here in double from the box render. */
static void test_blur_filters(void **state)
{
    static const double k3[3] = { 1, 2, 1 }, k5[5] = { 1, 2, 4, 2, 1 };
    enum { W = 24, H = 20 };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_render_stats rs;
    ut_image *box, *tent;
    int f;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/balls-s1.nff", &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.raster.supersample = 2;
    box = render(ctx, sc, &o, W, H, UT_PIXEL_FORMAT_RGBAF32, &rs);
    for (f = 0; f < 2; f++) {
        const double *k = f ? k5 : k3;
        int r = f ? 2 : 1, x, y, c, i;
        double norm = f ? 10 : 4, tmp[H][W][4], worst = 0;
        o.raster.filter = f ? UT_FILTER_BLUR5 : UT_FILTER_BLUR3;
        tent = render(ctx, sc, &o, W, H, UT_PIXEL_FORMAT_RGBAF32, &rs);
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++)
                for (c = 0; c < 4; c++) {
                    double acc = 0;
                    for (i = -r; i <= r; i++) {
                        float v[4];
                        int xx = x + i < 0 ? 0 : x + i >= W ? W - 1 : x + i;
                        ut_image_get(box, xx, y, v);
                        acc += k[i + r] * v[c];
                    }
                    tmp[y][x][c] = acc / norm;
                }
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                float v[4];
                ut_image_get(tent, x, y, v);
                for (c = 0; c < 4; c++) {
                    double acc = 0, e;
                    for (i = -r; i <= r; i++) {
                        int yy = y + i < 0 ? 0 : y + i >= H ? H - 1 : y + i;
                        acc += k[i + r] * tmp[yy][x][c];
                    }
                    e = fabs(acc / norm - v[c]);
                    worst = e > worst ? e : worst;
                }
            }
        print_message("blur%d: max |ray - filtered box| = %.3g\n", f ? 5 : 3, worst);
        assert_true(worst < 1e-6);   /* float accumulation of at most 25 terms in [0, 1] */
        assert_false(same_pixels(box, tent));
        ut_image_free(tent);
    }
    ut_image_free(box);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Every SPD scene of ../shared/data/nff at size 1 renders (32 x 32) and hits something. */
static void test_every_spd_scene(void **state)
{
    static const char *const names[] = { "balls", "gears", "jacks", "lattice", "mount", "rings",
                                         "shells", "sombrero", "teapot", "tetra", "tree" };
    ut_context *ctx = th_ctx();
    size_t i, done = 0;
    (void)state;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        char rel[64];
        ut_scene *sc = NULL;
        ut_render_opts o;
        ut_render_stats rs;
        ut_image *img;
        FILE *f;
        snprintf(rel, sizeof rel, "data/nff/%s-s1.nff", names[i]);
        if (!(f = fopen(th_shared(rel), "r")))
            continue;
        fclose(f);
        assert_int_equal(ut_scene_load(ctx, th_shared(rel), &sc), UT_OK);
        memset(&o, 0, sizeof o);
        img = render(ctx, sc, &o, 32, 32, UT_PIXEL_FORMAT_RGBA8, &rs);
        assert_true(rs.ray.eye_hit > 0);
        ut_image_free(img);
        ut_scene_free(sc);
        done++;
    }
    if (done == 0)
        print_message("SKIP: no ../shared/data/nff scenes\n");
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quadratic_close_roots),
        cmocka_unit_test(test_quadric_tangent),
        cmocka_unit_test(test_sphere_hits),
        cmocka_unit_test(test_snell_and_tir),
        cmocka_unit_test(test_lambert_far_from_origin),
        cmocka_unit_test(test_glass_ior_one),
        cmocka_unit_test(test_matte_counts),
        cmocka_unit_test(test_accels_and_threads_identical),
        cmocka_unit_test(test_bvh_leaf_formats),
        cmocka_unit_test(test_bvh4_structure),
        cmocka_unit_test(test_blur_filters),
        cmocka_unit_test(test_every_spd_scene),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
