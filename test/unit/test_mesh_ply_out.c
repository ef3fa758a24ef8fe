/* test/unit/test_mesh_ply_out.c: the binary PLY writer (ut_mesh_write_ply).  Oracles: the
 * header text and byte layout the PLY format defines (written out by hand here), and the
 * PLY reader, which must give back the very same floats (positions bit for bit, normals,
 * indices) and accept the float colour properties (kept as the mean colour of each face).
 * Normals that differ between the corners of one position are not written; a NaN colour is
 * refused before any file exists. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A tetrahedron with positions no short decimal holds exactly. */
static const ut_vec3f tet_p[4] = { { 0.1f, -1.0f / 3.0f, 1e-30f }, { 12345.678f, 0.2f, -7.5f },
                                   { -0.3f, 1e7f + 1.0f, 2.0f / 3.0f }, { 5.0f, 6.0f, 1e-7f } };
static const uint32_t tet_t[12] = { 0, 1, 2, 0, 3, 1, 1, 3, 2, 2, 3, 0 };
static const ut_vec3f tet_n[4] = { { 0, 0, 1 }, { 0.6f, 0.8f, 0 }, { -1, 0, 0 }, { 0, 0.1f, 0 } };
static const ut_vec3f tet_rgb[4] = { { 1, 0, 0 }, { 0, 0.5f, 0 }, { 0, 0, 0.25f },
                                     { 0.1f, 0.2f, 0.3f } };

static ut_mesh *tet(ut_context *ctx, bool split_normal)
{
    uint32_t nidx[12];
    ut_vec3f n[5];
    ut_mesh *m = NULL;
    int i;
    memcpy(n, tet_n, sizeof tet_n);
    n[4] = (ut_vec3f){ 0, 1, 0 };
    for (i = 0; i < 12; i++)
        nidx[i] = tet_t[i];           /* one normal per position ... */
    if (split_normal)
        nidx[3] = 4;                  /* ... except position 0 in its second triangle */
    ut_mesh_desc d = { .n_positions = 4, .positions = tet_p, .n_normals = 5, .normals = n,
                       .n_tris = 4, .pos_idx = tet_t, .nrm_idx = nidx };
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    return m;
}

static const char head_full[] =
    "ply\nformat binary_little_endian 1.0\ncomment utah mesh\nelement vertex 4\n"
    "property float x\nproperty float y\nproperty float z\nproperty float nx\n"
    "property float ny\nproperty float nz\nproperty float red\nproperty float green\n"
    "property float blue\nelement face 4\nproperty list uchar int vertex_indices\n"
    "end_header\n";
static const char head_bare[] =
    "ply\nformat binary_little_endian 1.0\ncomment utah mesh\nelement vertex 4\n"
    "property float x\nproperty float y\nproperty float z\nelement face 4\n"
    "property list uchar int vertex_indices\nend_header\n";

static float le_f32(const unsigned char *b)
{
    uint32_t v = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                 (uint32_t)b[3] << 24;
    float f;
    memcpy(&f, &v, sizeof f);
    return f;
}

static void test_ply_bytes(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *m = tet(ctx, false);
    const char *path = th_join(th_fresh_dir("ply_bytes"), "t.ply");
    size_t n, h = sizeof head_full - 1, i;
    unsigned char *b;
    (void)state;
    assert_int_equal(ut_mesh_write_ply(ctx, m, tet_rgb, path, NULL), UT_OK);
    b = th_slurp(path, &n);
    assert_int_equal(n, h + 4 * 36 + 4 * 13);
    assert_memory_equal(b, head_full, h);
    for (i = 0; i < 4; i++) {               /* x y z nx ny nz r g b, little-endian floats */
        const unsigned char *v = b + h + 36 * i;
        assert_true(le_f32(v) == tet_p[i].x && le_f32(v + 8) == tet_p[i].z);
        assert_true(le_f32(v + 16) == tet_n[i].y && le_f32(v + 32) == tet_rgb[i].z);
    }
    for (i = 0; i < 4; i++) {               /* count 3, then three little-endian ints */
        const unsigned char *f = b + h + 4 * 36 + 13 * i;
        assert_int_equal(f[0], 3);
        assert_int_equal(f[1] | f[2] << 8 | f[3] << 16 | f[4] << 24, (int)tet_t[3 * i]);
        assert_int_equal(f[9], tet_t[3 * i + 2]);
    }
    free(b);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_ply_read_back(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *m = tet(ctx, false);
    const char *path = th_join(th_fresh_dir("ply_back"), "t.ply");
    ut_scene *sc = NULL;
    ut_mesh_desc d;
    size_t i, c;
    (void)state;
    assert_int_equal(ut_mesh_write_ply(ctx, m, tet_rgb, path, NULL), UT_OK);
    assert_int_equal(ut_scene_load(ctx, path, &sc), UT_OK);
    ut_mesh_get(th_only_mesh(sc), &d);
    assert_int_equal(d.n_positions, 4);
    assert_int_equal(d.n_tris, 4);
    assert_true(d.origin.x == 0 && d.origin.y == 0 && d.origin.z == 0);
    assert_memory_equal(d.positions, tet_p, sizeof tet_p);     /* bit for bit */
    assert_memory_equal(d.pos_idx, tet_t, sizeof tet_t);
    assert_non_null(d.nrm_idx);
    for (i = 0; i < 12; i++)
        assert_memory_equal(&d.normals[d.nrm_idx[i]], &tet_n[tet_t[i]], sizeof tet_n[0]);
    assert_non_null(d.front);                /* face colour = mean of its vertices' colours */
    for (i = 0; i < 4; i++)
        for (c = 0; c < 3; c++) {
            const float *v0 = &tet_rgb[tet_t[3 * i]].x, *v1 = &tet_rgb[tet_t[3 * i + 1]].x;
            const float *v2 = &tet_rgb[tet_t[3 * i + 2]].x, *f = &d.front[i].x;
            assert_true(fabs(f[c] - (v0[c] + v1[c] + v2[c]) / 3.0) < 1e-6);
        }
    ut_scene_free(sc);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_ply_no_normals_no_rgb(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *m = tet(ctx, true);
    const char *path = th_join(th_fresh_dir("ply_bare"), "t.ply");
    size_t n, h = sizeof head_bare - 1;
    unsigned char *b;
    (void)state;
    assert_int_equal(ut_mesh_write_ply(ctx, m, NULL, path, NULL), UT_OK);
    b = th_slurp(path, &n);
    assert_int_equal(n, h + 4 * 12 + 4 * 13);
    assert_memory_equal(b, head_bare, h);
    assert_true(le_f32(b + h + 12 + 4) == tet_p[1].y);
    free(b);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_ply_refuses(void **state)
{
    ut_context *ctx = th_ctx();
    ut_mesh *m = tet(ctx, false);
    const char *dir = th_fresh_dir("ply_bad");
    ut_vec3f rgb[4];
    (void)state;
    memcpy(rgb, tet_rgb, sizeof rgb);
    rgb[2].y = NAN;
    th_expect_status(ctx, ut_mesh_write_ply(ctx, m, rgb, th_join(dir, "t.ply"), NULL),
                     UT_ERR_RANGE, "expected finite vertex colours");
    assert_int_equal(th_count_entries(dir), 0);
    th_expect_status(ctx, ut_mesh_write_ply(ctx, m, NULL, th_join(dir, "no/t.ply"), NULL),
                     UT_ERR_IO, "cannot write");
    assert_int_equal(th_count_entries(dir), 0);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ply_bytes),
        cmocka_unit_test(test_ply_read_back),
        cmocka_unit_test(test_ply_no_normals_no_rgb),
        cmocka_unit_test(test_ply_refuses),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
