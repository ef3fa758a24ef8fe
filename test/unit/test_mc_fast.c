/* test/unit/test_mc_fast.c: marching cubes' one-loop case table against the general
 * per-cell path (ut__isosurface's UT__MC_GENERAL path: flying edges with every crossed
 * cell's faces walked and its loops chained).  Both must give the same mesh bytes:
 * positions, normals and triangle indices in the same order, on volumes where most cells
 * are one-loop cases (Marschner-Lobb, a sphere field with non-cubic voxels) and where many
 * are not (uniform noise at 0, small integers at isovalues equal to samples), for both
 * tables and for 1, 2 and 3 threads. */
#include "helpers.h"
#include "volume/volume.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ut_context *ctx_of(int threads)
{
    ut_context *ctx = NULL;
    ut_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.threads = threads;
    assert_int_equal(ut_context_create(&cd, &ctx), UT_OK);
    return ctx;
}

static void same_mesh(const ut_mesh *a, const ut_mesh *b)
{
    ut_mesh_desc p, q;
    ut_mesh_get(a, &p);
    ut_mesh_get(b, &q);
    assert_int_equal(p.n_positions, q.n_positions);
    assert_int_equal(p.n_normals, q.n_normals);
    assert_int_equal(p.n_tris, q.n_tris);
    if (p.n_positions) {
        assert_memory_equal(p.positions, q.positions, p.n_positions * sizeof *p.positions);
        assert_memory_equal(p.normals, q.normals, p.n_normals * sizeof *p.normals);
    }
    if (p.n_tris) {
        assert_memory_equal(p.pos_idx, q.pos_idx, 3 * p.n_tris * sizeof *p.pos_idx);
        assert_memory_equal(p.nrm_idx, q.nrm_idx, 3 * p.n_tris * sizeof *p.nrm_idx);
    }
}

/* The scene text's volume at iso, both tables: the reference on one thread against the
 * case table on 1, 2 and 3; returns the reference's triangle count (decider). */
static size_t compare(const char *text, double iso)
{
    ut_context *ctx[3];
    ut_scene *sc[3];
    ut_isosurface_opts o;
    ut_mesh *ref = NULL, *m = NULL;
    ut_mesh_desc d;
    size_t n_tris = 0;
    int t, table;
    for (t = 0; t < 3; t++) {
        ctx[t] = ctx_of(t + 1);
        sc[t] = th_load_ok(ctx[t], "mc_fast.utah", text);
    }
    for (table = UT_MC_DECIDER; table <= UT_MC_LORENSEN; table++) {
        memset(&o, 0, sizeof o);
        o.table = (ut_mc_table)table;
        assert_int_equal(ut__isosurface(ctx[0], sc[0], 0, iso, &o, UT__MC_GENERAL, &ref), UT_OK);
        for (t = 0; t < 3; t++) {
            assert_int_equal(ut__isosurface(ctx[t], sc[t], 0, iso, &o, UT__MC_FAST, &m), UT_OK);
            same_mesh(ref, m);
            ut_mesh_free(m);
            m = NULL;
        }
        ut_mesh_get(ref, &d);
        if (table == UT_MC_DECIDER)
            n_tris = d.n_tris;
        ut_mesh_free(ref);
        ref = NULL;
    }
    for (t = 0; t < 3; t++) {
        ut_scene_free(sc[t]);
        ut_context_destroy(ctx[t]);
    }
    return n_tris;
}

static void test_fields(void **state)
{
    (void)state;
    assert_true(compare("field marschner-lobb 33\n", 0.5) > 1000);
    assert_true(compare("field marschner-lobb 20 17 23\n", 0.25) > 100);
    assert_true(compare("field sphere 19 21 17\n", 0) > 100);
}

static unsigned rnd(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return *s >> 16;
}

/* Raw voxels of noise into a file, meshed through a volume statement. */
static void test_noise(void **state)
{
    enum { NX = 19, NY = 14, NZ = 21 };
    static float f[NX * NY * NZ];
    static unsigned char b[NX * NY * NZ];
    char path[512], text[768];
    unsigned s = 77;
    int i;
    (void)state;
    for (i = 0; i < NX * NY * NZ; i++) {
        f[i] = (float)((double)(rnd(&s) % 4097) / 2048.0 - 1);
        b[i] = (unsigned char)(rnd(&s) % 4);
    }
    snprintf(path, sizeof path, "%s/mc_fast_f.raw", th_tmpdir());
    th_write_bytes(path, f, sizeof f);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type f32 spacing 1 2 0.5\n", path,
             NX, NY, NZ);
    assert_true(compare(text, 0) > 1000);
    snprintf(path, sizeof path, "%s/mc_fast_b.raw", th_tmpdir());
    th_write_bytes(path, b, sizeof b);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type u8\n", path, NX, NY, NZ);
    assert_true(compare(text, 1) > 1000);
    assert_true(compare(text, 1.5) > 1000);
    snprintf(path, sizeof path, "%s/mc_fast_8.raw", th_tmpdir());
    b[0] = b[3] = b[5] = b[6] = 0;            /* above at 1, 2, 4, 7: every face ambiguous */
    b[1] = b[2] = b[4] = b[7] = 3;
    th_write_bytes(path, b, 8);
    snprintf(text, sizeof text, "volume %s dims 2 2 2 type u8\n", path);
    assert_true(compare(text, 1.5) > 0);
    th_write_bytes(path, b, 1);
    snprintf(text, sizeof text, "volume %s dims 1 1 1 type u8\n", path);
    assert_int_equal(compare(text, 1.5), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fields),
        cmocka_unit_test(test_noise),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
