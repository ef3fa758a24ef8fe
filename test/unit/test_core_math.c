/* test/unit/test_core_math.c: vectors and matrices against analytic values; the context's
 * allocation hooks, its memory budget and the scratch it keeps across renders. */
#include "helpers.h"
#include "core/image_impl.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void assert_vec_near(ut_vec3d a, ut_vec3d b, double eps)
{
    if (fabs(a.x - b.x) > eps || fabs(a.y - b.y) > eps || fabs(a.z - b.z) > eps)
        fail_msg("(%g %g %g) != (%g %g %g) within %g", a.x, a.y, a.z, b.x, b.y, b.z, eps);
}

static void test_rotations(void **state)
{
    ut_mat4d r = ut_m4d_rotate_z(90);
    (void)state;
    /* exact at multiples of 90 degrees */
    assert_true(ut_m4d_apply_point(&r, ut_v3d(1, 0, 0)).y == 1.0);
    assert_true(ut_m4d_apply_point(&r, ut_v3d(1, 0, 0)).x == 0.0);
    /* 120 degrees about (1,1,1) cycles the axes x -> y -> z */
    r = ut_m4d_rotate_axis(ut_v3d(1, 1, 1), 120);
    assert_vec_near(ut_m4d_apply_point(&r, ut_v3d(1, 0, 0)), ut_v3d(0, 1, 0), 1e-15);
    assert_vec_near(ut_m4d_apply_point(&r, ut_v3d(0, 1, 0)), ut_v3d(0, 0, 1), 1e-15);
    /* right-hand rule about x: y -> z */
    r = ut_m4d_rotate_x(90);
    assert_vec_near(ut_m4d_apply_point(&r, ut_v3d(0, 1, 0)), ut_v3d(0, 0, 1), 0);
    /* zero axis: identity */
    r = ut_m4d_rotate_axis(ut_v3d(0, 0, 0), 33);
    assert_vec_near(ut_m4d_apply_point(&r, ut_v3d(1, 2, 3)), ut_v3d(1, 2, 3), 0);
}

static ut_mat4d composed(void)
{
    ut_mat4d a = ut_m4d_rotate_axis(ut_v3d(0.3, -1, 2), 37);
    ut_mat4d b = ut_m4d_scale(2, 0.5, 3);
    ut_mat4d c = ut_m4d_shear(0.4, 0, -0.2, 0.7, 0.1, 0);
    ut_mat4d d = ut_m4d_translate(1, -2, 5);
    ut_mat4d m = ut_m4d_mul(&b, &c);
    m = ut_m4d_mul(&a, &m);
    return ut_m4d_mul(&d, &m);
}

static void test_inverse(void **state)
{
    ut_mat4d m = composed(), inv, p;
    int i, j;
    (void)state;
    assert_true(ut_m4d_invert(&m, &inv));
    p = ut_m4d_mul(&m, &inv);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            assert_true(fabs(p.m[i][j] - (i == j)) < 1e-13);
    /* singular */
    m = ut_m4d_scale(1, 0, 1);
    assert_false(ut_m4d_invert(&m, &inv));
}

/* Normals by the inverse transpose stay perpendicular to transformed tangents under
 * non-uniform scale plus shear (a plain transform of the normal would not). */
static void test_normal_matrix(void **state)
{
    ut_mat4d m = composed(), nm;
    ut_vec3d n = ut_v3d_normalize(ut_v3d(1, 2, -0.5));
    ut_vec3d t1 = ut_v3d_cross(n, ut_v3d(0, 0, 1)), t2 = ut_v3d_cross(n, t1);
    ut_vec3d n2, a, b, wrong;
    (void)state;
    assert_true(ut_m4d_normal_matrix(&m, &nm));
    n2 = ut_m4d_apply_vector(&nm, n);
    a = ut_m4d_apply_vector(&m, t1);
    b = ut_m4d_apply_vector(&m, t2);
    assert_true(fabs(ut_v3d_dot(n2, a)) < 1e-12 * ut_v3d_length(n2) * ut_v3d_length(a));
    assert_true(fabs(ut_v3d_dot(n2, b)) < 1e-12 * ut_v3d_length(n2) * ut_v3d_length(b));
    /* the oracle can fail: the naive transform of n is not perpendicular */
    wrong = ut_m4d_apply_vector(&m, n);
    assert_true(fabs(ut_v3d_dot(ut_v3d_normalize(wrong), ut_v3d_normalize(a))) > 1e-3);
}

static void test_camera_matrices(void **state)
{
    ut_mat4d v, p;
    ut_vec3d q;
    ut_vec4d c;
    (void)state;
    assert_true(ut_m4d_look_at(ut_v3d(1, 2, 3), ut_v3d(1, 2, -7), ut_v3d(0, 1, 0), &v));
    assert_vec_near(ut_m4d_apply_point(&v, ut_v3d(1, 2, 3)), ut_v3d(0, 0, 0), 1e-15);
    assert_vec_near(ut_m4d_apply_point(&v, ut_v3d(1, 2, -7)), ut_v3d(0, 0, -10), 1e-14);
    assert_false(ut_m4d_look_at(ut_v3d(0, 0, 0), ut_v3d(0, 5, 0), ut_v3d(0, 1, 0), &v));
    p = ut_m4d_perspective(90, 2, 1, 100);
    q = ut_m4d_apply_point(&p, ut_v3d(0, 0, -1));
    assert_true(fabs(q.z + 1) < 1e-14);
    q = ut_m4d_apply_point(&p, ut_v3d(0, 0, -100));
    assert_true(fabs(q.z - 1) < 1e-13);
    /* 90 degrees: at depth d, y = d maps to the top edge; aspect 2: x = 2d to the right edge */
    q = ut_m4d_apply_point(&p, ut_v3d(8, 4, -4));
    assert_true(fabs(q.y - 1) < 1e-14 && fabs(q.x - 1) < 1e-14);
    c = ut_m4d_apply4(&p, (ut_vec4d){ 0, 0, -5, 1 });
    assert_true(c.w == 5);
}

static void test_normalize_zero(void **state)
{
    ut_vec3d z = ut_v3d_normalize(ut_v3d(0, 0, 0));
    ut_vec3d n = ut_v3d_normalize(ut_v3d(NAN, 0, 1));
    (void)state;
    assert_true(z.x == 0 && z.y == 0 && z.z == 0);
    assert_true(n.x == 0 && n.y == 0 && n.z == 0);
}

static void *count_alloc(size_t n, void *u) { (*(int *)u)++; return malloc(n); }
static void *count_realloc(void *p, size_t n, void *u)
{
    if (!p)
        (*(int *)u)++;
    return realloc(p, n);
}
static void count_free(void *p, void *u) { if (p) (*(int *)u)--; free(p); }

static void test_context_hooks(void **state)
{
    int live = 0;
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    (void)state;
    memset(&d, 0, sizeof d);
    d.allocator.alloc_fn = count_alloc;
    /* one hook alone is refused */
    assert_int_equal(ut_context_create(&d, &ctx), UT_ERR_ARG);
    assert_null(ctx);
    d.allocator.realloc_fn = count_realloc;
    d.allocator.free_fn = count_free;
    d.allocator.user = &live;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_int_equal(th_load(ctx, "t.utah", "sphere 0 0 0 1\nlight point 1 1 1\n", &sc), UT_OK);
    assert_true(live > 1);
    ut_scene_free(sc);
    assert_int_equal(ut_last_error(ctx)[0], '\0');
    assert_int_equal(th_load(ctx, "t.utah", "bogus\n", &sc), UT_ERR_PARSE);
    assert_non_null(strstr(ut_last_error(ctx), "t.utah:1:"));
    ut_context_destroy(ctx);
    assert_int_equal(live, 0);    /* every allocation went through the hooks and came back */
}

/* Scratch kept across renders (ut__keep_arena, ut__keep_take / ut__keep_give): an arena
 * slot keeps its block while it is long enough and replaces it when not; a take/give slot
 * hands its block over once, a replaced block is freed, giving nothing or the slot's own
 * block changes nothing; ut__keep_trim frees the blocks over UT__KEEP_MAX; the destroy
 * frees what is kept.  Renders reuse the last render's triangle array and chunk block (the
 * same blocks: no new allocation for an equal scene), and what they held does not reach
 * the next image (A, then B, then A again gives A's bytes; also for the ray tracer's kept
 * --spd corners, which a render without --spd leaves kept). */
static void test_kept_scratch(void **state)
{
    static const char a_text[] = "camera from 0 0 6 at 0 0 0 up 0 1 0 angle 40\n"
                                 "light point 3 4 6\n"
                                 "sphere 0 0 0 1.5\nsphere 1.2 0.8 1 0.6\n";
    static const char b_text[] = "camera from 0 0 6 at 0 0 0 up 0 1 0 angle 40\n"
                                 "light point -3 4 6\n"
                                 "sphere 0.5 -0.3 0 1.2\n";
    static const ut__keep_tag tag_a = { "test a" }, tag_b = { "test b" };
    int live = 0, before, i;
    size_t bytes = 7;
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_scene *a = NULL, *b = NULL;
    ut_image *a1, *a2, *bi;
    ut_render_opts o;
    void *p, *tris, *chunks;
    (void)state;
    memset(&d, 0, sizeof d);
    d.allocator.alloc_fn = count_alloc;
    d.allocator.realloc_fn = count_realloc;
    d.allocator.free_fn = count_free;
    d.allocator.user = &live;
    d.threads = 2;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    /* the mechanism, with tags of this test's own */
    assert_null(ut__keep_take(ctx, &tag_a, &bytes));
    assert_int_equal(bytes, 0);
    p = ut__alloc(ctx, 100);
    assert_non_null(p);
    ut__keep_give(ctx, &tag_a, p, 100);
    assert_ptr_equal(ut__keep_take(ctx, &tag_a, &bytes), p);
    assert_int_equal(bytes, 100);
    assert_null(ut__keep_take(ctx, &tag_a, &bytes));
    ut__keep_give(ctx, &tag_a, p, 100);
    before = live;
    ut__keep_give(ctx, &tag_a, ut__alloc(ctx, 8), 8);      /* replaces p: freed */
    assert_int_equal(live, before);
    p = ut__keep_arena(ctx, &tag_b, 64);
    assert_non_null(p);
    assert_ptr_equal(ut__keep_arena(ctx, &tag_b, 32), p);    /* long enough */
    assert_int_equal(live, before + 1);
    assert_true(ut__keep_arena(ctx, &tag_b, 4096) != NULL);  /* replaced */
    assert_int_equal(live, before + 1);
    for (i = 0; i < UT__KEEP_SLOTS; i++)      /* as a huge scene's would be */
        if (ctx->keep[i].tag == &tag_b)
            ctx->keep[i].bytes = UT__KEEP_MAX + 1;
    ut__keep_trim(ctx);
    assert_int_equal(live, before);
    assert_null(ut__keep_find(ctx, "test b"));
    p = ut__keep_find(ctx, "test a");              /* small: kept */
    assert_non_null(p);
    ut__keep_give(ctx, &tag_a, NULL, 0);         /* nothing given: kept as it is */
    ut__keep_give(ctx, &tag_a, p, 8);            /* its own block: no double free */
    assert_ptr_equal(ut__keep_find(ctx, "test a"), p);
    assert_int_equal(live, before);
    /* every slot taken: a block given for one more tag is freed, an arena not had */
    {
        static const ut__keep_tag many[UT__KEEP_SLOTS] = { { "m" } };
        int taken = 0;
        for (i = 0; i < UT__KEEP_SLOTS; i++)
            if (ut__keep_arena(ctx, &many[i], 16))
                taken++;
        assert_int_equal(taken, UT__KEEP_SLOTS - 1);   /* tag_a holds the one left */
        before = live;
        ut__keep_give(ctx, &tag_b, ut__alloc(ctx, 8), 8);
        assert_int_equal(live, before);
        for (i = 0; i < UT__KEEP_SLOTS; i++)
            if (ctx->keep[i].tag != &tag_a) {
                ut__free(ctx, ctx->keep[i].p);
                ctx->keep[i].tag = NULL;
                ctx->keep[i].p = NULL;
            }
    }
    /* renders */
    assert_int_equal(th_load(ctx, "a.utah", a_text, &a), UT_OK);
    assert_int_equal(th_load(ctx, "b.utah", b_text, &b), UT_OK);
    a1 = th_image(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8);
    a2 = th_image(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8);
    bi = th_image(ctx, 96, 72, UT_PIXEL_FORMAT_RGBA8);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_GOURAUD;
    o.threads = 2;
    assert_int_equal(ut_render(ctx, a, &o, a1, NULL), UT_OK);
    tris = ut__keep_find(ctx, "prepared triangles");
    chunks = ut__keep_find(ctx, "prepared triangles' chunks");
    assert_non_null(tris);
    assert_non_null(chunks);
    assert_int_equal(ut_render(ctx, a, &o, a2, NULL), UT_OK);
    assert_ptr_equal(ut__keep_find(ctx, "prepared triangles"), tris);
    assert_ptr_equal(ut__keep_find(ctx, "prepared triangles' chunks"), chunks);
    assert_int_equal(ut_render(ctx, b, &o, bi, NULL), UT_OK);
    memset(a2->data, 0, (size_t)a2->stride * (size_t)a2->height);
    assert_int_equal(ut_render(ctx, a, &o, a2, NULL), UT_OK);
    assert_memory_equal(a1->data, a2->data, (size_t)a1->stride * (size_t)a1->height);
    assert_memory_not_equal(a1->data, bi->data, (size_t)a1->stride * (size_t)a1->height);
    /* the ray tracer's --spd corners: A, B at another size, A */
    o.mode = UT_MODE_RAY;
    o.ray.spd = true;
    assert_int_equal(ut_render(ctx, a, &o, a1, NULL), UT_OK);
    assert_non_null(ut__keep_find(ctx, "the SPD corner colours"));
    {
        ut_image *small = th_image(ctx, 40, 30, UT_PIXEL_FORMAT_RGBA8);
        assert_int_equal(ut_render(ctx, b, &o, small, NULL), UT_OK);
        ut_image_free(small);
    }
    memset(a2->data, 0, (size_t)a2->stride * (size_t)a2->height);
    assert_int_equal(ut_render(ctx, a, &o, a2, NULL), UT_OK);
    assert_memory_equal(a1->data, a2->data, (size_t)a1->stride * (size_t)a1->height);
    p = ut__keep_find(ctx, "the SPD corner colours");
    o.ray.spd = false;                  /* a render that takes no corners leaves them kept */
    assert_int_equal(ut_render(ctx, a, &o, a2, NULL), UT_OK);
    assert_ptr_equal(ut__keep_find(ctx, "the SPD corner colours"), p);
    ut_image_free(a1);
    ut_image_free(a2);
    ut_image_free(bi);
    ut_scene_free(a);
    ut_scene_free(b);
    assert_true(live > 0);        /* the kept blocks (and the pool) */
    ut_context_destroy(ctx);
    assert_int_equal(live, 0);
}

/* Errors are sticky: the first failure's message stays until it is read or cleared. */
static void test_sticky_error(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    (void)state;
    assert_string_equal(ut_last_error(ctx), "");
    assert_int_equal(th_load(ctx, "first.utah", "bogus\n", &sc), UT_ERR_PARSE);
    assert_int_equal(th_load(ctx, "second.utah", "bogus\n", &sc), UT_ERR_PARSE);
    assert_non_null(strstr(ut_last_error(ctx), "first.utah:1:"));   /* not overwritten */
    assert_non_null(strstr(ut_last_error(ctx), "first.utah:1:"));   /* still readable */
    assert_int_equal(th_load(ctx, "third.utah", "bogus\n", &sc), UT_ERR_PARSE);
    assert_non_null(strstr(ut_last_error(ctx), "third.utah:1:"));   /* read: recorded anew */
    assert_int_equal(th_load(ctx, "fourth.utah", "bogus\n", &sc), UT_ERR_PARSE);
    ut_clear_error(ctx);
    assert_string_equal(ut_last_error(ctx), "");
    assert_int_equal(th_load(ctx, "fifth.utah", "bogus\n", &sc), UT_ERR_PARSE);
    assert_non_null(strstr(ut_last_error(ctx), "fifth.utah:1:"));
    ut_context_destroy(ctx);
}

/* The context's description: a negative OpenCL device is out of range; the cache folder
 * is copied (the caller's string may go away). */
static void test_context_desc(void **state)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    char dir[64];
    (void)state;
    memset(&d, 0, sizeof d);
    d.cl_device = -1;
    assert_int_equal(ut_context_create(&d, &ctx), UT_ERR_RANGE);
    assert_null(ctx);
    d.cl_device = 3;
    strcpy(dir, "/tmp/somewhere");
    d.cl_cache_dir = dir;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    dir[0] = 'X';
    assert_string_equal(ctx->cl_cache_dir, "/tmp/somewhere");
    assert_int_equal(ctx->cl_device, 3);
    ut_context_destroy(ctx);
}

/* Bytes the hooks hold (each block's size in a header of the test's own). */
static void *bytes_alloc(size_t n, void *u)
{
    size_t *p = malloc(n + 16);
    if (!p)
        return NULL;
    *p = n;
    *(size_t *)u += n;
    return (char *)p + 16;
}
static void bytes_free(void *p, void *u)
{
    if (p) {
        size_t *b = (size_t *)((char *)p - 16);
        *(size_t *)u -= *b;
        free(b);
    }
}
static void *bytes_realloc(void *p, size_t n, void *u)
{
    void *q = bytes_alloc(n, u);
    if (q && p) {
        size_t old = *(size_t *)((char *)p - 16);
        memcpy(q, p, old < n ? old : n);
        bytes_free(p, u);
    }
    return q;
}

/* The memory budget: live and peak bytes follow every allocation, reallocation and free
 * (the hooks' own count agrees, less the library's 16-byte headers); a request past the
 * budget fails before the hooks see it, with the need and the budget in the message; an
 * image larger than the budget is refused before it is allocated; (size_t)-1 is no
 * budget and 0 the default (at least 64 MiB). */
static void test_memory_budget(void **state)
{
    size_t held = 0, held0;
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_memory_info mi;
    ut_image *img = NULL;
    void *a, *b;
    (void)state;
    memset(&d, 0, sizeof d);
    d.allocator.alloc_fn = bytes_alloc;
    d.allocator.realloc_fn = bytes_realloc;
    d.allocator.free_fn = bytes_free;
    d.allocator.user = &held;
    d.max_memory = (size_t)4 << 20;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    held0 = held;                                /* the context itself */
    assert_int_equal(ut_context_memory(ctx, &mi), UT_OK);
    assert_int_equal(mi.live, 0);
    assert_int_equal(mi.budget, (size_t)4 << 20);
    a = ut__alloc(ctx, 1000);
    b = ut__alloc(ctx, (size_t)2 << 20);
    assert_non_null(a);
    assert_non_null(b);
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 1000 + ((size_t)2 << 20));
    assert_int_equal(held - held0, mi.live + 2 * 16);
    a = ut__realloc(ctx, a, 5000);               /* grows by 4000 */
    assert_non_null(a);
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 5000 + ((size_t)2 << 20));
    assert_null(ut__alloc(ctx, (size_t)2 << 20));  /* 2 MiB more would pass 4 MiB */
    assert_null(ut__realloc(ctx, b, (size_t)5 << 20));
    assert_int_equal(ut__nomem(ctx, "a test block"), UT_ERR_NOMEM);
    assert_non_null(strstr(ut_last_error(ctx), "a test block needs 3 MiB more"));
    assert_non_null(strstr(ut_last_error(ctx), "memory budget of 4 MiB"));
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 5000 + ((size_t)2 << 20));   /* the refusals took nothing */
    assert_int_equal(mi.peak, mi.live);
    ut__free(ctx, b);
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 5000);
    assert_int_equal(mi.peak, 5000 + ((size_t)2 << 20));
    ut_context_reset_peak(ctx);
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.peak, 5000);
    a = ut__realloc(ctx, a, 10);                 /* shrinking gives back */
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 10);
    /* an image of 1024 x 1024 floats is 16 MiB: refused before allocating */
    assert_int_equal(ut_image_create(ctx, 1024, 1024, UT_PIXEL_FORMAT_RGBAF32, &img),
                     UT_ERR_NOMEM);
    assert_null(img);
    assert_non_null(strstr(ut_last_error(ctx), "a 1024 x 1024 image of 16-byte pixels needs "
                                               "16 MiB"));
    assert_int_equal(ut_image_create(ctx, 256, 256, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    ut_image_free(img);
    ut__free(ctx, a);
    ut_context_memory(ctx, &mi);
    assert_int_equal(mi.live, 0);
    assert_int_equal(held, held0);
    ut_context_destroy(ctx);
    assert_int_equal(held, 0);
    d.max_memory = (size_t)-1;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_non_null(a = ut__alloc(ctx, (size_t)64 << 20));
    ut__free(ctx, a);
    ut_context_destroy(ctx);
    d.max_memory = 0;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    ut_context_memory(ctx, &mi);
    assert_true(mi.budget >= (size_t)64 << 20);
    ut_context_destroy(ctx);
    assert_int_equal(ut_context_memory(NULL, &mi), UT_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_memory_budget),
        cmocka_unit_test(test_rotations),
        cmocka_unit_test(test_inverse),
        cmocka_unit_test(test_normal_matrix),
        cmocka_unit_test(test_camera_matrices),
        cmocka_unit_test(test_normalize_zero),
        cmocka_unit_test(test_context_hooks),
        cmocka_unit_test(test_sticky_error),
        cmocka_unit_test(test_context_desc),
        cmocka_unit_test(test_kept_scratch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
