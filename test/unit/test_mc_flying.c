/* test/unit/test_mc_flying.c: marching cubes by flying edges (the default path, mc_flying.c)
 * against the chunked slab walk with its weld (ut__isosurface's UT__MC_CHUNKED path, kept as
 * the reference).  The two number vertices and order triangles differently, so the meshes
 * are compared as sets: every vertex (position and normal, as bits) sorted, and every
 * triangle as its three vertices rotated to start at the smallest (the winding kept),
 * sorted.  Both tables, 1, 2 and 3 threads, on fields and noise (tubes and samples equal to
 * the isovalue among them). */
#include "helpers.h"
#include "mc_cases.h"
#include "volume/volume.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct vtx { float p[3], n[3]; } vtx;
typedef struct tri3 { vtx v[3]; } tri3;

static int vtx_cmp(const void *a, const void *b)
{
    return memcmp(a, b, sizeof(vtx));
}

static int tri_cmp(const void *a, const void *b)
{
    return memcmp(a, b, sizeof(tri3));
}

static vtx vertex_of(const ut_mesh_desc *d, uint32_t i)
{
    vtx v;
    memset(&v, 0, sizeof v);
    v.p[0] = d->positions[i].x;
    v.p[1] = d->positions[i].y;
    v.p[2] = d->positions[i].z;
    v.n[0] = d->normals[i].x;
    v.n[1] = d->normals[i].y;
    v.n[2] = d->normals[i].z;
    return v;
}

/* The mesh's sorted vertices and canonical triangles (malloc'd). */
static void canon(const ut_mesh *m, vtx **vs, tri3 **ts, size_t *nv, size_t *nt)
{
    ut_mesh_desc d;
    size_t i;
    int c, lo;
    ut_mesh_get(m, &d);
    assert_int_equal(d.n_positions, d.n_normals);
    *nv = d.n_positions;
    *nt = d.n_tris;
    *vs = malloc((*nv ? *nv : 1) * sizeof **vs);
    *ts = malloc((*nt ? *nt : 1) * sizeof **ts);
    assert_non_null(*vs);
    assert_non_null(*ts);
    for (i = 0; i < *nv; i++)
        (*vs)[i] = vertex_of(&d, (uint32_t)i);
    for (i = 0; i < *nt; i++) {
        vtx t[3];
        for (c = 0; c < 3; c++) {
            assert_true(d.pos_idx[3 * i + c] == d.nrm_idx[3 * i + c]);
            t[c] = vertex_of(&d, d.pos_idx[3 * i + c]);
        }
        for (lo = 0, c = 1; c < 3; c++)
            if (vtx_cmp(&t[c], &t[lo]) < 0)
                lo = c;
        for (c = 0; c < 3; c++)
            (*ts)[i].v[c] = t[(lo + c) % 3];
    }
    qsort(*vs, *nv, sizeof **vs, vtx_cmp);
    qsort(*ts, *nt, sizeof **ts, tri_cmp);
}

static void same_sets(const ut_mesh *a, const ut_mesh *b)
{
    vtx *va, *vb;
    tri3 *ta, *tb;
    size_t nva, nvb, nta, ntb;
    canon(a, &va, &ta, &nva, &nta);
    canon(b, &vb, &tb, &nvb, &ntb);
    assert_int_equal(nva, nvb);
    assert_int_equal(nta, ntb);
    assert_memory_equal(va, vb, nva * sizeof *va);
    assert_memory_equal(ta, tb, nta * sizeof *ta);
    free(va);
    free(vb);
    free(ta);
    free(tb);
}

/* The chunked path on one thread against flying edges on 1, 2 and 3. */
static size_t compare(const char *text, double iso)
{
    return mc_compare(text, iso, UT__MC_CHUNKED, UT__MC_FAST, 3, same_sets);
}

static void test_fields(void **state)
{
    (void)state;
    mc_fields(compare);
    assert_true(compare("field marschner-lobb 9 2 7\n", 0.5) > 0);  /* one row of cells */
    assert_int_equal(compare("field marschner-lobb 9 1 7\n", 0.5), 0);      /* no cells */
}

/* Raw noise, the u8 noise under a mirroring transform (which turns the winding) and under a
 * rotation (positions by the whole matrix, not its diagonal), and rows
 * constant along x whose signs alternate in y and z (no x crossing: the trims widen to the
 * grid's ends). */
static void test_noise(void **state)
{
    static unsigned char b[MC_NX * MC_NY * MC_NZ];
    char path[512], text[768];
    int i;
    (void)state;
    mc_noise(compare, "mc_flying", 91, b);
    snprintf(path, sizeof path, "%s/mc_flying_b.raw", th_tmpdir());
    snprintf(text, sizeof text, "scale -1 1 2\nvolume %s dims %d %d %d type u8\n", path, MC_NX,
             MC_NY, MC_NZ);
    assert_true(compare(text, 1.5) > 1000);
    snprintf(text, sizeof text, "rotate 37 1 2 3\ntranslate 0.5 -2 3\nvolume %s dims %d %d %d "
             "type u8\n", path, MC_NX, MC_NY, MC_NZ);     /* a transform off the diagonal */
    assert_true(compare(text, 1.5) > 1000);
    for (i = 0; i < MC_NX * MC_NY * MC_NZ; i++)
        b[i] = (unsigned char)((i / MC_NX + i / (MC_NX * MC_NY)) % 3 == 0 ? 2 : 0);
    snprintf(path, sizeof path, "%s/mc_flying_r.raw", th_tmpdir());
    th_write_bytes(path, b, sizeof b);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type u8\n", path, MC_NX, MC_NY, MC_NZ);
    assert_true(compare(text, 1) > 100);
}

/* Noise of every voxel type, its values v0 + (0..4) d straddling where the comparisons of
 * the signs pass (an unsigned type's top bit, 0 for the signed ones), at an isovalue equal
 * to a voxel value, at one between them (for f32 one that no float holds) and at one beyond
 * the type's range either way (no triangles); x runs 19 voxels, 16 at once and 3 more;
 * one thread (the threads are test_noise's). */
static void test_types(void **state)
{
    static const struct { const char *name; size_t size; double v0, d, iso[4]; } ty[] = {
        { "u8", 1, 126, 1, { 127, 127.5, -3, 300 } },
        { "i8", 1, -2, 1, { 0, -0.5, -200, 200 } },
        { "u16", 2, 32766, 1, { 32767, 32768.5, -1, 70000 } },
        { "i16", 2, -2, 1, { 1, 0.5, -40000, 40000 } },
        { "u32", 4, 2147483646.0, 1, { 2147483647.0, 2147483648.5, -1, 5e9 } },
        { "i32", 4, -2, 1, { -1, -1.5, -3e9, 3e9 } },
        { "f32", 4, -0.6, 0.3, { 0, 0.3, -1e39, 1e39 } },
        { "f64", 8, -0.6, 0.3, { 0, 0.1, -1e300, 1e300 } },
    };
    enum { NY = 6, NZ = 7 };                  /* x: MC_NX, 19 */
    static unsigned char b[MC_NX * NY * NZ * 8];
    char path[512], text[768];
    unsigned seed = 7;
    size_t t, i;
    int q;
    (void)state;
    for (t = 0; t < sizeof ty / sizeof ty[0]; t++) {
        for (i = 0; i < (size_t)MC_NX * NY * NZ; i++) {
            double x = ty[t].v0 + ty[t].d * (double)(mc_rnd(&seed) % 5);
            unsigned char *o = b + i * ty[t].size;
            uint8_t u8 = (uint8_t)x;
            int8_t i8 = (int8_t)x;
            uint16_t u16 = (uint16_t)x;
            int16_t i16 = (int16_t)x;
            uint32_t u32 = (uint32_t)x;
            int32_t i32 = (int32_t)x;
            float f32 = (float)x;
            const void *src[8] = { &u8, &i8, &u16, &i16, &u32, &i32, &f32, &x };
            memcpy(o, src[t], ty[t].size);
        }
        snprintf(path, sizeof path, "%s/mc_flying_%s.raw", th_tmpdir(), ty[t].name);
        th_write_bytes(path, b, (size_t)MC_NX * NY * NZ * ty[t].size);
        snprintf(text, sizeof text, "volume %s dims %d %d %d type %s\n", path, MC_NX, NY, NZ,
                 ty[t].name);
        for (q = 0; q < 4; q++) {
            size_t n = mc_compare(text, ty[t].iso[q], UT__MC_CHUNKED, UT__MC_FAST, 1,
                                  same_sets);
            if (q < 2)
                assert_true(n > 200);
            else
                assert_int_equal(n, 0);
        }
    }
}

/* The constant tables flying edges reads (mc_table.c) are those ut__mc_tables builds from
 * the face pairing, entry for entry (a case's edges up to its n; 0 past it; the segments of
 * its faces with 2 crossings, its faces with 4). */
static void test_table(void **state)
{
    const ut__mc_edges *k = ut__mc_table();
    ut__mc_edges *t = calloc(1, sizeof *t);
    int c, e, one_loop = 0;
    (void)state;
    assert_non_null(t);
    ut__mc_tables(t);
    assert_memory_equal(k->of, t->of, sizeof t->of);
    assert_memory_equal(k->spread, t->spread, sizeof t->spread);
    for (c = 0; c < 256; c++) {
        assert_int_equal(k->cases[c].n, t->cases[c].n);
        for (e = 0; e < 12; e++) {
            assert_int_equal(k->cases[c].e[e], e < t->cases[c].n ? t->cases[c].e[e] : 0);
            assert_int_equal(k->cases[c].next[e], t->cases[c].next[e]);
        }
        assert_int_equal(k->cases[c].amb, t->cases[c].amb);
        one_loop += k->cases[c].n > 0;
    }
    assert_true(one_loop > 100 && one_loop < 254);    /* not 0, 255 nor the walked cases */
    free(t);
}

/* The constant configurations (mc_config.c) are those ut__mc_configs builds, entry for
 * entry; every case has one per subset of its faces of 4 crossings joined, the checkerboard
 * cases (all six faces ambiguous) 64, and a one-loop case's one entry holds its loop. */
static void test_configs(void **state)
{
    const uint16_t *kf;
    const ut__mc_config *k = ut__mc_config_table(&kf);
    const ut__mc_edges *e = ut__mc_table();
    ut__mc_config *t = calloc(UT__MC_CONFIGS, sizeof *t);
    uint16_t first[257];
    int c, q, tunnels = 0;
    (void)state;
    assert_non_null(t);
    assert_true(ut__mc_configs(NULL, first) <= UT__MC_PAIRS);
    assert_int_equal(first[256], UT__MC_CONFIGS);
    (void)ut__mc_configs(t, first);
    assert_memory_equal(kf, first, sizeof first);
    assert_memory_equal(k, t, UT__MC_CONFIGS * sizeof *t);
    for (c = 0; c < 256; c++) {
        int amb = 0;
        for (q = 0; q < 6; q++)
            amb += e->cases[c].amb >> q & 1;
        assert_int_equal(first[c + 1] - first[c], 1 << amb);
        if (e->cases[c].n) {
            const ut__mc_walk *w = &t[first[c]].w;
            assert_int_equal(w->n, 1);
            assert_int_equal(w->start[1], e->cases[c].n);
            for (q = 0; q < e->cases[c].n; q++)
                assert_int_equal(w->e[q], e->cases[c].e[q]);
        }
        for (q = first[c]; q < first[c + 1]; q++)
            tunnels += t[q].n_pair > 0;
    }
    assert_int_equal(first[0x69 + 1] - first[0x69], 64);
    assert_true(tunnels > 0);
    free(t);
}

/* The scratch a context keeps between calls (the signs, rows and walked cells) holds
 * whatever the last call left: meshes made after a larger and a smaller volume on one
 * context equal those of a fresh context, byte for byte. */
static void test_kept(void **state)
{
    static const char *const text[3] = { "field marschner-lobb 23 21 19\n",
                                          "field marschner-lobb 12 14 9\n",
                                          "field sphere 17 15 13\n" };
    ut_context *one, *fresh;
    ut_scene *sc[3];
    ut_mesh *m[3], *f;
    ut_mesh_desc a, b;
    int i, r;
    (void)state;
    assert_int_equal(ut_context_create(NULL, &one), UT_OK);
    for (i = 0; i < 3; i++)
        sc[i] = th_load_ok(one, "kept.utah", text[i]);
    for (r = 0; r < 2; r++)                   /* the second round after all three */
        for (i = 0; i < 3; i++) {
            if (r)
                ut_mesh_free(m[i]);
            assert_int_equal(ut_scene_isosurface(one, sc[i], 0, i < 2 ? 0.5 : 0, &m[i]),
                             UT_OK);
        }
    for (i = 0; i < 3; i++) {
        assert_int_equal(ut_context_create(NULL, &fresh), UT_OK);
        assert_int_equal(ut_scene_isosurface(fresh, sc[i], 0, i < 2 ? 0.5 : 0, &f), UT_OK);
        ut_mesh_get(m[i], &a);
        ut_mesh_get(f, &b);
        assert_true(a.n_tris > 100);
        assert_int_equal(a.n_positions, b.n_positions);
        assert_int_equal(a.n_tris, b.n_tris);
        assert_memory_equal(a.positions, b.positions, a.n_positions * sizeof *a.positions);
        assert_memory_equal(a.normals, b.normals, a.n_normals * sizeof *a.normals);
        assert_memory_equal(a.pos_idx, b.pos_idx, 3 * a.n_tris * sizeof *a.pos_idx);
        assert_memory_equal(a.nrm_idx, b.nrm_idx, 3 * a.n_tris * sizeof *a.nrm_idx);
        ut_mesh_free(f);
        ut_context_destroy(fresh);
        ut_mesh_free(m[i]);
        ut_scene_free(sc[i]);
    }
    ut_context_destroy(one);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fields),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_types),
        cmocka_unit_test(test_table),
        cmocka_unit_test(test_configs),
        cmocka_unit_test(test_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
