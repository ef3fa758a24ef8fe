/* test/unit/test_mc_fast.c: marching cubes' one-loop case table against the general
 * per-cell path (ut__isosurface's UT__MC_GENERAL path: flying edges with every crossed
 * cell's faces walked and its loops chained).  Both must give the same mesh bytes:
 * positions, normals and triangle indices in the same order, on volumes where most cells
 * are one-loop cases (Marschner-Lobb, a sphere field with non-cubic voxels) and where many
 * are not (uniform noise at 0, small integers at isovalues equal to samples), for both
 * tables and for 1, 2 and 3 threads. */
#include "helpers.h"
#include "mc_cases.h"
#include "volume/volume.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* The general path on one thread against the case table on 1, 2 and 3. */
static size_t compare(const char *text, double iso)
{
    return mc_compare(text, iso, UT__MC_GENERAL, UT__MC_FAST, 3, same_mesh);
}

static void test_fields(void **state)
{
    (void)state;
    mc_fields(compare);
}

/* Raw voxels of noise into files, meshed through volume statements; a 2^3 checkerboard and
 * a single voxel. */
static void test_noise(void **state)
{
    static unsigned char b[MC_NX * MC_NY * MC_NZ];
    char path[512], text[768];
    (void)state;
    mc_noise(compare, "mc_fast", 77, b);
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
