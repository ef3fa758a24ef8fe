/* test/unit/test_cl_ray.c: --engine cl --mode ray (kernels/ray.cl) against the C ray tracer
 * (src/ray), the oracle: for SPD balls and teapot, cones and spheres under object transforms,
 * quadrics, refraction with total internal reflection, shading normals, --spd, --ss 2, the
 * tent3 filter and the phong-reflect / hw2 lighting, the two images agree within 1/255 on
 * >= 99.9% of pixels (measured fraction and max difference printed) and every ray and test
 * count is equal (both without their shadow caches, which count tests differently); the
 * kernel's image and ray counts are the same with its cache as without.  Without an OpenCL
 * platform each test prints "SKIP: reason" and skips. */
#include "helpers.h"
#include "cl_helpers.h"
#ifdef UT_HAVE_CL
#include "cl/cl.h"
#include "shade/shade.h"
#endif
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Skip (with the library's reason) unless --engine cl --mode ray runs here. */
static void need_cl(ut_context *ctx)
{
    th_cl_need(ctx, "p.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 30\n"
               "l 1 1 5\nf 1 0 0 1 0 1 0 1\ns 0 0 0 1\n", UT_MODE_RAY, "--mode ray");
}

/* Render sc on both engines with o (mode ray) at w x h and compare; true when the kernel's
 * shadow cache changed the primitive tests it counted (it found occluders to keep). */
static bool compare(ut_context *ctx, const char *name, const ut_scene *sc, ut_render_opts o,
                    int w, int h)
{
    ut_image *a = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBAF32), *b = th_image(ctx, w, h,
                                                                       UT_PIXEL_FORMAT_RGBAF32);
    ut_render_stats sa, sb;
    double worst;
    long bad;
    o.mode = UT_MODE_RAY;
    o.width = w;
    o.height = h;
    /* the kernel walks as the single-ray walk does (the C engine's default); the two shadow
     * caches are emptied at different places (per tile, per block of items), so the counts
     * are compared with both off */
    ut__test_switch(ctx, "shadow-cache", false);
    bad = th_cl_both(ctx, name, sc, o, a, b, &sa, &sb, &worst);
    ut__test_switch(ctx, "shadow-cache", true);
    print_message("%-22s %dx%d on %s: %.4f%% within 1/255, max |diff| %.3g; eye %lu hit %lu "
                  "shadow %lu reflect %lu refract %lu (C: %lu %lu %lu %lu %lu); kernel %.1f ms\n",
                  name, w, h, sb.engine, 100.0 * (1 - (double)bad / ((double)w * h)), worst,
                  (unsigned long)sb.ray.eye, (unsigned long)sb.ray.eye_hit,
                  (unsigned long)sb.ray.shadow, (unsigned long)sb.ray.reflect,
                  (unsigned long)sb.ray.refract, (unsigned long)sa.ray.eye,
                  (unsigned long)sa.ray.eye_hit, (unsigned long)sa.ray.shadow,
                  (unsigned long)sa.ray.reflect, (unsigned long)sa.ray.refract,
                  sb.cl.kernel_ms);
    assert_true((double)bad <= 0.001 * w * h);
    assert_int_equal(sa.ray.eye, sb.ray.eye);
    assert_int_equal(sa.ray.eye_hit, sb.ray.eye_hit);
    assert_int_equal(sa.ray.shadow, sb.ray.shadow);
    assert_int_equal(sa.ray.reflect, sb.ray.reflect);
    assert_int_equal(sa.ray.refract, sb.ray.refract);
    assert_int_equal(sa.ray.tests_triangle, sb.ray.tests_triangle);
    assert_int_equal(sa.ray.tests_sphere, sb.ray.tests_sphere);
    assert_int_equal(sa.ray.tests_cone, sb.ray.tests_cone);
    assert_int_equal(sa.ray.tests_quadric, sb.ray.tests_quadric);
    assert_int_equal(sa.ray.node_tests, sb.ray.node_tests);
    assert_int_equal(sa.ray.nodes, sb.ray.nodes);
    assert_int_equal(sa.ray.primitives, sb.ray.primitives);
    assert_int_equal(sa.ray.triangles, sb.ray.triangles);
    assert_true(sb.engine != NULL && strcmp(sb.engine, "cpu") != 0);
    assert_true(sb.cl.kernel_ms > 0);
    /* the kernel's shadow cache (on by default): the same image and ray counts */
    o.engine.kind = UT_ENGINE_CL;
    if (ut_render(ctx, sc, &o, a, &sa) != UT_OK)
        fail_msg("%s, CL with the shadow cache: %s", name, ut_last_error(ctx));
    assert_memory_equal(ut_image_cdata(a), ut_image_cdata(b), (size_t)h * ut_image_stride(a));
    assert_int_equal(sa.ray.eye, sb.ray.eye);
    assert_int_equal(sa.ray.shadow, sb.ray.shadow);
    assert_int_equal(sa.ray.reflect, sb.ray.reflect);
    assert_int_equal(sa.ray.refract, sb.ray.refract);
    ut_image_free(a);
    ut_image_free(b);
    return sa.ray.tests_triangle + sa.ray.tests_sphere + sa.ray.tests_cone +
               sa.ray.tests_quadric !=
           sb.ray.tests_triangle + sb.ray.tests_sphere + sb.ray.tests_cone + sb.ray.tests_quadric;
}

static ut_scene *load_file(ut_context *ctx, const char *path)
{
    ut_scene *sc = NULL;
    if (ut_scene_load(ctx, path, &sc) != UT_OK)
        fail_msg("load %s: %s", path, ut_last_error(ctx));
    return sc;
}

static ut_scene *load_text(ut_context *ctx, const char *name, const char *text)
{
    ut_scene *sc = NULL;
    if (th_load(ctx, name, text, &sc) != UT_OK)
        fail_msg("load %s: %s", name, ut_last_error(ctx));
    return sc;
}

/* SPD balls and teapot (size 1): plain, --spd, --ss 2, tent3, phong-reflect, hw2. */
static void test_spd_scenes(void **state)
{
    static const char *const names[] = { "data/nff/balls-s1.nff", "data/nff/teapot-s1.nff" };
    ut_context *ctx = th_ctx();
    size_t i;
    (void)state;
    need_cl(ctx);
    for (i = 0; i < 2; i++) {
        ut_scene *sc = load_file(ctx, th_shared(names[i]));
        ut_render_opts o;
        char label[64];
        const char *base = strrchr(names[i], '/') + 1;
        bool cached;
        memset(&o, 0, sizeof o);
        snprintf(label, sizeof label, "%s", base);
        cached = compare(ctx, label, sc, o, 96, 96);
        if (i == 0)               /* balls: the spheres' shadows on the plane */
            assert_true(cached);
        o.ray.spd = true;
        snprintf(label, sizeof label, "%s --spd", base);
        compare(ctx, label, sc, o, 96, 96);
        memset(&o, 0, sizeof o);
        o.raster.supersample = 2;
        snprintf(label, sizeof label, "%s --ss 2", base);
        compare(ctx, label, sc, o, 64, 48);
        o.raster.supersample = 3;
        o.raster.filter = UT_FILTER_TENT3;
        snprintf(label, sizeof label, "%s --ss 3 tent3", base);
        compare(ctx, label, sc, o, 64, 48);
        memset(&o, 0, sizeof o);
        o.lighting = UT_LIGHTING_PHONG_REFLECT;
        snprintf(label, sizeof label, "%s phong-reflect", base);
        compare(ctx, label, sc, o, 64, 64);
        o.lighting = UT_LIGHTING_HW2;
        snprintf(label, sizeof label, "%s hw2", base);
        compare(ctx, label, sc, o, 64, 64);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

/* NFF cones (open, two radii, one to a point) and spheres, plain and then under a rotation
 * and a non-uniform scale (object transforms: rays to object space, normals back by the
 * inverse transpose); a hexagon for the floor. */
static void test_cones_spheres_transformed(void **state)
{
    static const char text[] =
        "b 0.1 0.1 0.2\nv\nfrom 4 -6 3\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.1\n"
        "l 5 -5 8\nl -4 -2 6 0.8 0.7 0.6\n"
        "f 0.9 0.4 0.2 0.7 0.3 20 0 1\nc 0 0 0 0.8 0 0 1.6 0.2\nc 1.5 0 0 0.5 1.5 0 1.2 0\n"
        "f 0.3 0.8 0.4 0.8 0.2 10 0 1\ns -1.4 0.5 0.6 0.6\ns 0.6 1.4 0.4 0.4\n"
        "f 0.7 0.7 0.7 0.9 0 1 0 1\np 6\n3 0 -0.3\n1.5 2.6 -0.3\n-1.5 2.6 -0.3\n-3 0 -0.3\n"
        "-1.5 -2.6 -0.3\n1.5 -2.6 -0.3\n";
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    ut_mat4d r, s, m;
    (void)state;
    need_cl(ctx);
    sc = load_text(ctx, "c.nff", text);
    memset(&o, 0, sizeof o);
    compare(ctx, "cones, spheres", sc, o, 96, 80);
    r = ut_m4d_rotate_z(25);
    s = ut_m4d_scale(1.3, 0.8, 1.1);
    m = ut_m4d_mul(&r, &s);
    assert_int_equal(ut_scene_transform_objects(sc, &m), UT_OK);
    compare(ctx, "cones, spheres xf", sc, o, 96, 80);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* .utah quadrics (an ellipsoid and a hyperboloid cut by their boxes), then a sphere and
 * a quadric under a transform stack, then spheres through an orthographic camera. */
static void test_quadrics(void **state)
{
    static const char text[] =
        "size 64 64\nbackground 0 0 0\ncamera from 0.5 2 8 at 0 0 0 up 0 1 0 angle 40\n"
        "light point 4 6 8 color 1 1 1\nlight directional -1 -1 -0.5 color 0.3 0.3 0.4\n"
        "material a color 0.8 0.3 0.2 ka 0.2 kd 0.7 ks 0.4 shine 30\n"
        "material b color 0.2 0.7 0.3 ka 0.2 kd 0.7 ks 0.3 shine 12\nuse a\n"
        "push\nrotate z 30\nscale 1 0.6 1\nsphere -1.5 1.2 0 0.9\n"
        "quadric 1 -1 1 0 0 0 -2 0 0 3.5 bounds 0.4 -1.5 -1.6 3.6 1.5 1.6\npop\nuse b\n"
        "quadric 0.25 1 1 0 0 0 0.5 0 0 0 bounds -4.1 -1.1 -1.1 0.1 1.1 1.1\n";
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    sc = load_file(ctx, "scenes/quadric.utah");
    memset(&o, 0, sizeof o);
    compare(ctx, "scenes/quadric.utah", sc, o, 100, 75);
    ut_scene_free(sc);
    sc = load_text(ctx, "q.utah", text);
    compare(ctx, "quadrics, xf stack", sc, o, 80, 80);
    ut_scene_free(sc);
    sc = load_text(ctx, "o.utah", "size 64 48\ncamera from 1 2 6 at 0 0 0 up 0 1 0 ortho 4\n"
                   "light point 3 4 5\nmaterial m color 0.9 0.6 0.3 ka 0.2 kd 0.8 ks 0.5 "
                   "shine 20\nuse m\nsphere 0 0 0 1\nsphere 1.2 0.3 -1 0.7\n");
    compare(ctx, "ortho camera", sc, o, 64, 48);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Glass: a sphere of IOR 1.5 and a glass slab seen at a grazing angle (total internal
 * reflection inside it) over a chequer of polygons; --spd too (its rule 8 reflection rays of
 * weight 0 from a transmitter with Ks = 0). */
static void test_refraction_tir(void **state)
{
    char text[4096];
    size_t n;
    int i, j;
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    n = (size_t)snprintf(text, sizeof text,
                         "b 0.2 0.3 0.5\nv\nfrom 0 -7 2.5\nat 0 0 0.3\nup 0 0 1\nangle 35\n"
                         "hither 0.1\nl 3 -4 6\nl -5 -3 4\n"
                         "f 0.9 0.9 0.9 0.1 0.1 30 0.9 1.5\ns -0.9 0 0.8 0.8\n"
                         "f 0.8 0.9 1 0 0 1 0.95 1.33\n"
                         "p 4\n0.3 -1 0.2\n2.5 -1 0.2\n2.5 1 1.4\n0.3 1 1.4\n"
                         "p 4\n0.3 -1 0\n0.3 1 1.2\n2.5 1 1.2\n2.5 -1 0\n");
    for (j = -3; j < 3 && n < sizeof text - 200; j++)
        for (i = -3; i < 3; i++)
            n += (size_t)snprintf(text + n, sizeof text - n,
                                  "f %s 0.8 0 1 0 1\np 4\n%d %d -0.5\n%d %d -0.5\n%d %d -0.5\n"
                                  "%d %d -0.5\n", (i + j) & 1 ? "0.9 0.2 0.2" : "0.9 0.9 0.8",
                                  i, j, i + 1, j, i + 1, j + 1, i, j + 1);
    sc = load_text(ctx, "g.nff", text);
    memset(&o, 0, sizeof o);
    compare(ctx, "glass, TIR", sc, o, 96, 72);
    o.ray.depth = 9;
    compare(ctx, "glass, TIR depth 9", sc, o, 96, 72);
    memset(&o, 0, sizeof o);
    o.ray.spd = true;
    compare(ctx, "glass, TIR --spd", sc, o, 64, 48);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Both work splits of the kernel: on a CPU device the blocks taken from a counter
 * (ut_k_ray_trace_blocks), and, through the test hook, a work-item per item
 * (ut_k_ray_trace, as on a GPU).  Each at a size of two enqueues (over 131072 corners under
 * --spd: the second enqueue's counter and counter slots), and on small frames. */
static void test_work_splits(void **state)
{
#ifdef UT_HAVE_CL
    ut_context *ctx = th_ctx();
    ut_scene *balls, *teapot;
    ut_render_opts o;
    ut__cl *cl;
    int gpu;
    (void)state;
    need_cl(ctx);
    assert_int_equal(ut__cl_acquire(ctx, 0, &cl), UT_OK);
    balls = load_file(ctx, th_shared("data/nff/balls-s1.nff"));
    teapot = load_file(ctx, th_shared("data/nff/teapot-s1.nff"));
    for (gpu = 0; gpu < 2; gpu++) {
        ut__cl_test_gpu_split(cl, gpu != 0);
        print_message("%s\n", ut__cl_is_cpu(cl) ? "blocks from a counter (CPU device)"
                                                 : "a work-item per item");
        memset(&o, 0, sizeof o);
        o.ray.spd = true;
        compare(ctx, gpu ? "balls 2 runs, per item" : "balls 2 runs, blocks", balls, o, 368,
                360);
        /* the kernel that ran: blocks on a CPU device unless the hook is on */
        assert_string_equal(ut__cl_test_last_kernel(cl), ut__cl_is_cpu(cl)
                                                             ? "ut_k_ray_trace_blocks"
                                                             : "ut_k_ray_trace");
        if (!gpu && strstr(ut__cl_device_name(cl), "pthread"))   /* PoCL's CPU device */
            assert_true(ut__cl_is_cpu(cl));
        compare(ctx, gpu ? "teapot --spd, per item" : "teapot --spd, blocks", teapot, o, 96,
                96);
        memset(&o, 0, sizeof o);
        o.raster.supersample = 2;
        compare(ctx, gpu ? "teapot --ss 2, per item" : "teapot --ss 2, blocks", teapot, o, 64,
                48);
    }
    ut_scene_free(balls);
    ut_scene_free(teapot);
    ut_context_destroy(ctx);
#else
    (void)state;
    print_message("SKIP: built without OpenCL\n");
    skip();
#endif
}

/* Shading normals: the teapot from its Bezier patches (tessellated, vertex normals) in
 * scenes/demo.utah, and an NFF pp mesh with normals that disagree with the faces. */
static void test_shading_normals(void **state)
{
    static const char text[] =
        "v\nfrom 0 -4 2\nat 0 0 0\nup 0 0 1\nangle 40\nl 2 -3 4\n"
        "f 0.7 0.6 0.9 0.7 0.4 25 0 1\n"
        "pp 3\n-1 0 0 -0.5 -0.4 0.8\n1 0 0 0.5 -0.4 0.8\n0 1 1.2 0 0.3 1\n"
        "pp 3\n-1 0 0 -0.5 -0.4 0.8\n0 -1 1.2 0 -0.9 0.4\n1 0 0 0.5 -0.4 0.8\n"
        "pp 4\n-2 -2 -0.3 0.2 0 1\n2 -2 -0.3 -0.2 0 1\n2 2 -0.3 -0.2 0.1 1\n-2 2 -0.3 0.2 0.1 1\n";
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_render_opts o;
    (void)state;
    need_cl(ctx);
    sc = load_file(ctx, "scenes/demo.utah");
    memset(&o, 0, sizeof o);
    o.tess.n = 6;
    compare(ctx, "scenes/demo.utah", sc, o, 96, 72);
    ut_scene_free(sc);
    sc = load_text(ctx, "n.nff", text);
    memset(&o, 0, sizeof o);
    compare(ctx, "pp normals", sc, o, 64, 64);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* The specular power's inputs: every exponent of ns with NX bases each: a log-spaced sweep
 * of (0, 1], dense next to 1 (cosines of small angles), some above 1 (rounding past 1, and
 * far), and 256 spread over ut__pow_pos's 128 table buckets of [0.75, 1.5) (one to three
 * in each), scaled by 1, 1/2 or 1/4 in turn. */
static const double pow_ns[] = { 4.81884, 3.0827, 0.5, 1e-3, 1.5, 7.25, 20.0, 60.0, 100.25,
                                 1000.7, 3.0, 0.0, 2.0000001, 64.5 };
enum { POW_NX = 768, POW_N = POW_NX * (int)(sizeof pow_ns / sizeof pow_ns[0]) };
static void pow_inputs(double *x, double *n)
{
    size_t i;
    for (i = 0; i < POW_N; i++) {
        size_t j = i % POW_NX;
        x[i] = j < 256 ? pow(10, -30.0 * (double)j / 255) : j < 448 ? 1 - (double)(j - 255) * 1e-3
               : j < 509 ? 1 + (double)(j - 447) * 0.05
               : j < 512 ? 2.0309 + (double)(j - 509) * 0.0007   /* x^1000.7 near DBL_MAX */
                         : ldexp(0.75 + ((double)(j - 512) + 0.5) * (0.75 / 256), -(int)(j % 3));
        n[i] = pow_ns[i / POW_NX];
    }
}

/* What the kernels' ut__spow gives (src/shade/phong.h): squaring for whole exponents,
 * ut__pow_pos for the others (x > 0 finite), as compiled in C. */
static double kernel_spow(double x, double n)
{
    if (ut__spow_whole(n) || !(x > 0 && x < HUGE_VAL && fabs(n) < 65536))
        return ut__spow(x, n);
    return ut__pow_pos_c(x, n);
}

/* got against pow() within a few ulps times (1 + |n log x|); the worst relative errors (all
 * cases, and specular bases and exponents: x in [0.3, 1], n in [1, 10]) are printed. */
static void check_pow(const char *what, const double *x, const double *n, const double *got)
{
    double worst = 0, worst_spec = 0;
    size_t i, bad = 0;
    for (i = 0; i < POW_N; i++) {
        double want = pow(x[i], n[i]);
        double tol = 8 * DBL_EPSILON * (1 + fabs(n[i] * log(x[i]))) * want + DBL_MIN;
        double rel = want > DBL_MIN ? fabs(got[i] - want) / want : 0;
        if (rel > worst && want > DBL_MIN)
            worst = rel;
        if (x[i] >= 0.3 && x[i] <= 1 && n[i] >= 1 && n[i] <= 10 && rel > worst_spec)
            worst_spec = rel;
        if (!(want == HUGE_VAL ? got[i] == HUGE_VAL : fabs(got[i] - want) <= tol) &&
            bad++ < 5)
            print_message("%s: pow(%.17g, %.17g): want %.17g got %.17g\n", what, x[i], n[i],
                          want, got[i]);
    }
    print_message("%s: %d bases x %d exponents: worst relative error %.3g against pow(), "
                  "%.3g for specular bases and exponents\n", what, POW_NX,
                  (int)(sizeof pow_ns / sizeof pow_ns[0]), worst, worst_spec);
    assert_int_equal(bad, 0);
}

/* ut__pow_pos compiled as C: within a few ulps of the C library's pow(). */
static void test_pow_c(void **state)
{
    double *x = calloc(POW_N, sizeof *x), *n = calloc(POW_N, sizeof *n);
    double *got = calloc(POW_N, sizeof *got);
    size_t i;
    (void)state;
    assert_true(x && n && got);
    pow_inputs(x, n);
    for (i = 0; i < POW_N; i++)
        got[i] = kernel_spow(x[i], n[i]);
    check_pow("C", x, n, got);
    free(x);
    free(n);
    free(got);
}

/* The kernel's ut__spow: the C compilation's bits exactly (one source), so also within a
 * few ulps of pow(). */
static void test_kernel_pow(void **state)
{
#ifdef UT_HAVE_CL
    ut_context *ctx = th_ctx();
    ut__cl *cl;
    cl_program prog;
    double *x = calloc(POW_N, sizeof *x), *n = calloc(POW_N, sizeof *n);
    double *got = calloc(POW_N, sizeof *got);
    size_t i, global = POW_N, differ = 0;
    ut_status st;
    (void)state;
    assert_true(x && n && got);
    st = ut__cl_acquire(ctx, 0, &cl);
    if (st == UT_OK)
        st = ut__cl_program(ctx, cl, UT__CL_PROG_RAY, &prog, NULL);
    if (st != UT_OK) {
        print_message("SKIP: the ray program: %s\n", ut_last_error(ctx));
        free(x);
        free(n);
        free(got);
        ut_context_destroy(ctx);
        skip();
        return;
    }
    pow_inputs(x, n);
    th_cl_run3(ctx, cl, prog, "ut_ray_pow_test", global, x, 8 * POW_N, n, 8 * POW_N, got,
               8 * POW_N);
    for (i = 0; i < POW_N; i++) {
        double c = kernel_spow(x[i], n[i]);
        if (memcmp(&c, &got[i], sizeof c) != 0 && differ++ < 5)
            print_message("spow(%.17g, %.17g): C %.17g, kernel %.17g\n", x[i], n[i], c, got[i]);
    }
    assert_int_equal(differ, 0);
    check_pow("kernel", x, n, got);
    free(x);
    free(n);
    free(got);
    ut_context_destroy(ctx);
#else
    (void)state;
    print_message("SKIP: built without OpenCL\n");
    skip();
#endif
}

/* --accel grid (or none) with --engine cl is refused: the kernel traverses the BVH only. */
static void test_accel_grid_refused(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_text(ctx, "p.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 30\n"
                             "l 1 1 5\nf 1 0 0 1 0 1 0 1\ns 0 0 0 1\n");
    ut_image *img = th_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    ut_render_opts o;
    (void)state;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_RAY;
    o.engine.kind = UT_ENGINE_CL;
    o.ray.accel = UT_ACCEL_GRID;
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_ERR_UNSUPPORTED);
    print_message("--accel grid --engine cl: %s\n", ut_last_error(ctx));
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accel_grid_refused),
        cmocka_unit_test(test_pow_c),
        cmocka_unit_test(test_kernel_pow),
        cmocka_unit_test(test_spd_scenes),
        cmocka_unit_test(test_cones_spheres_transformed),
        cmocka_unit_test(test_quadrics),
        cmocka_unit_test(test_refraction_tir),
        cmocka_unit_test(test_shading_normals),
        cmocka_unit_test(test_work_splits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
