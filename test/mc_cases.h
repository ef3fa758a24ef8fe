/* test/mc_cases.h: the volumes that two marching cubes comparisons share (test_mc_fast.c,
 * test_mc_flying.c), each meshed through the test's compare(text, iso), which compares two
 * paths and returns the reference's triangle count: Marschner-Lobb and sphere fields, and
 * raw noise written to files named by tag (f32 in [-1, 1], spacing 1 2 0.5, at 0; u8
 * voxels 0..3 at 1, equal to samples, and at 1.5).  Header-only (static functions). */
#ifndef UT_TEST_MC_CASES_H
#define UT_TEST_MC_CASES_H
#include "helpers.h"
#include "volume/volume.h"
#include <stdio.h>
#include <string.h>

enum { MC_NX = 19, MC_NY = 14, MC_NZ = 21 };
typedef size_t (*mc_compare_fn)(const char *text, double iso);

/* How a test compares a path's mesh with the reference's. */
typedef void (*mc_same_fn)(const ut_mesh *ref, const ut_mesh *m);

/* The scene text's volume at iso, both tables (the decider with both normals): path ref
 * (UT__MC_*) on one thread against path on 1 .. n_threads threads (one for the trilinear
 * normals), by same; returns the reference's triangle count (decider). */
static size_t mc_compare(const char *text, double iso, int ref_path, int path, int n_threads,
                         mc_same_fn same)
{
    ut_context *ctx[4];
    ut_context_desc cd;
    ut_scene *sc[4];
    ut_isosurface_opts o;
    ut_mesh *ref = NULL, *m = NULL;
    ut_mesh_desc d;
    size_t n_tris = 0;
    int t, table;
    assert_true(n_threads >= 1 && n_threads <= 4);
    for (t = 0; t < n_threads; t++) {
        memset(&cd, 0, sizeof cd);
        cd.threads = t + 1;
        assert_int_equal(ut_context_create(&cd, &ctx[t]), UT_OK);
        sc[t] = th_load_ok(ctx[t], "mc_cases.utah", text);
    }
    for (table = 0; table < 3; table++) {   /* decider, voxel and trilinear; lorensen */
        memset(&o, 0, sizeof o);
        o.table = table < 2 ? UT_MC_DECIDER : UT_MC_LORENSEN;
        o.normals = table == 1 ? UT_MC_NORMALS_TRILINEAR : UT_MC_NORMALS_VOXEL;
        assert_int_equal(ut__isosurface(ctx[0], sc[0], 0, iso, &o, ref_path, &ref), UT_OK);
        for (t = 0; t < (table == 1 ? 1 : n_threads); t++) {    /* trilinear: 1 thread */
            assert_int_equal(ut__isosurface(ctx[t], sc[t], 0, iso, &o, path, &m), UT_OK);
            same(ref, m);
            ut_mesh_free(m);
            m = NULL;
        }
        ut_mesh_get(ref, &d);
        if (table == 0)
            n_tris = d.n_tris;
        ut_mesh_free(ref);
        ref = NULL;
    }
    for (t = 0; t < n_threads; t++) {
        ut_scene_free(sc[t]);
        ut_context_destroy(ctx[t]);
    }
    return n_tris;
}

static unsigned mc_rnd(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return *s >> 16;
}

static void mc_fields(mc_compare_fn compare)
{
    assert_true(compare("field marschner-lobb 33\n", 0.5) > 1000);
    assert_true(compare("field marschner-lobb 20 17 23\n", 0.25) > 100);
    assert_true(compare("field sphere 19 21 17\n", 0) > 100);
}

/* The noise volumes from seed; the u8 voxels are left in b (MC_NX x MC_NY x MC_NZ). */
static void mc_noise(mc_compare_fn compare, const char *tag, unsigned seed, unsigned char *b)
{
    static float f[MC_NX * MC_NY * MC_NZ];
    char path[512], text[768];
    int i;
    for (i = 0; i < MC_NX * MC_NY * MC_NZ; i++) {
        f[i] = (float)((double)(mc_rnd(&seed) % 4097) / 2048.0 - 1);
        b[i] = (unsigned char)(mc_rnd(&seed) % 4);
    }
    snprintf(path, sizeof path, "%s/%s_f.raw", th_tmpdir(), tag);
    th_write_bytes(path, f, sizeof f);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type f32 spacing 1 2 0.5\n", path,
             MC_NX, MC_NY, MC_NZ);
    assert_true(compare(text, 0) > 1000);
    snprintf(path, sizeof path, "%s/%s_b.raw", th_tmpdir(), tag);
    th_write_bytes(path, b, (size_t)MC_NX * MC_NY * MC_NZ);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type u8\n", path, MC_NX, MC_NY, MC_NZ);
    assert_true(compare(text, 1) > 1000);
    assert_true(compare(text, 1.5) > 1000);
}
#endif
