/* test/unit/test_mc_lorensen.c: the plain Lorensen-Cline table (ut_scene_isosurface_opts
 * with UT_MC_LORENSEN) against an independent count of the classic table's triangles.
 * The classic 256-case table (Lorensen and Cline 1987, in the form Paul Bourke published)
 * keeps the corners below the isovalue apart on an ambiguous face and draws each crossing
 * polygon with n - 2 triangles, so a cell with E crossed edges and R regions (the corners
 * above the isovalue joined by cell edges and face diagonals, those below by cell edges
 * only; the surface pieces are discs cutting the cube into R parts) has E - 2 (R - 1)
 * triangles; the formula reproduces Bourke's table for all 256 cases (checked when it was
 * written).  Checked: every one of the 256 cases on a 2 x 2 x 2 volume, Marschner-Lobb
 * 41^3 at 0.5 and a sphere field 41^3 at 0 (written by the test as f32 raw files, so the
 * count reads the very voxels the library reads), and the range check of the table. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

/* Corners c = x + 2y + 4z; a and b share a cell edge (one bit apart) or a face diagonal. */
static bool edge_adj(int a, int b) { int d = a ^ b; return d == 1 || d == 2 || d == 4; }
static bool diag_adj(int a, int b) { int d = a ^ b; return d == 3 || d == 5 || d == 6; }

/* Components of the corners in mask under edges (and face diagonals when diag). */
static int components(int mask, bool diag)
{
    int n = 0, left = mask;
    while (left) {
        int stack[8], top = 0, c;
        for (c = 0; !(left >> c & 1); c++)
            ;
        left &= ~(1 << c);
        stack[top++] = c;
        n++;
        while (top) {
            int a = stack[--top], b;
            for (b = 0; b < 8; b++)
                if ((left >> b & 1) && (edge_adj(a, b) || (diag && diag_adj(a, b)))) {
                    left &= ~(1 << b);
                    stack[top++] = b;
                }
        }
    }
    return n;
}

/* The classic table's triangles for a cell whose corners in `above` lie above. */
static int classic_tris(int above)
{
    int below = ~above & 0xff, e = 0, a, b, r;
    for (a = 0; a < 8; a++)
        for (b = a + 1; b < 8; b++)
            e += edge_adj(a, b) && ((above >> a & 1) != (above >> b & 1));
    if (!e)
        return 0;
    r = components(above, true) + components(below, false);
    return e - 2 * (r - 1);
}

/* Load nx x ny x nz f32 voxels v (x fastest) as a raw volume and mesh it at iso. */
static size_t mesh_tris(ut_context *ctx, const float *v, int nx, int ny, int nz, double iso,
                        ut_mc_table table)
{
    char path[512], text[768];
    ut_scene *sc;
    ut_mesh *m = NULL;
    ut_mesh_desc d;
    ut_isosurface_opts o;
    snprintf(path, sizeof path, "%s/lc.raw", th_tmpdir());
    th_write_bytes(path, v, (size_t)nx * ny * nz * sizeof *v);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type f32\n", path, nx, ny, nz);
    sc = th_load_ok(ctx, "lc.utah", text);
    memset(&o, 0, sizeof o);
    o.table = table;
    assert_int_equal(ut_scene_isosurface_opts(ctx, sc, 0, iso, &o, &m), UT_OK);
    ut_mesh_get(m, &d);
    ut_mesh_free(m);
    ut_scene_free(sc);
    return d.n_tris;
}

/* The reference count over every cell of the grid. */
static size_t classic_grid(const float *v, int nx, int ny, int nz, double iso)
{
    size_t n = 0;
    int i, j, k, c;
    for (k = 0; k + 1 < nz; k++)
        for (j = 0; j + 1 < ny; j++)
            for (i = 0; i + 1 < nx; i++) {
                int above = 0;
                for (c = 0; c < 8; c++) {
                    size_t at = (size_t)(i + (c & 1)) +
                                (size_t)nx * ((size_t)(j + (c >> 1 & 1)) +
                                              (size_t)ny * (size_t)(k + (c >> 2)));
                    above |= (v[at] > iso) << c;
                }
                n += (size_t)classic_tris(above);
            }
    return n;
}

static void test_all_cases(void **state)
{
    ut_context *ctx = th_ctx();
    int mask, c, differ = 0;
    (void)state;
    for (mask = 0; mask < 256; mask++) {
        float v[8];
        size_t got;
        for (c = 0; c < 8; c++)
            v[c] = (mask >> c & 1) ? 1.0f + 0.125f * c : -1.0f - 0.0625f * c;
        got = mesh_tris(ctx, v, 2, 2, 2, 0, UT_MC_LORENSEN);
        if (got != (size_t)classic_tris(mask))
            fail_msg("case %d: %lu triangles, the classic table has %d", mask,
                     (unsigned long)got, classic_tris(mask));
        differ += got != mesh_tris(ctx, v, 2, 2, 2, 0, UT_MC_DECIDER);
    }
    print_message("256 cases equal to the classic table; %d differ from the decider's\n",
                  differ);
    assert_true(differ > 0);          /* the option changes something */
    ut_context_destroy(ctx);
}

static void test_fields(void **state)
{
    enum { N = 41 };
    ut_context *ctx = th_ctx();
    float *ml = malloc(sizeof *ml * N * N * N), *sp = malloc(sizeof *sp * N * N * N);
    int i, j, k;
    size_t want, got, dec;
    (void)state;
    assert_non_null(ml);
    assert_non_null(sp);
    for (k = 0; k < N; k++)
        for (j = 0; j < N; j++)
            for (i = 0; i < N; i++) {
                double x = -1 + 2.0 * i / (N - 1), y = -1 + 2.0 * j / (N - 1);
                double z = -1 + 2.0 * k / (N - 1), r = sqrt(x * x + y * y);
                size_t at = (size_t)i + N * ((size_t)j + N * (size_t)k);
                ml[at] = (float)((1 - sin(pi * z / 2) +
                                  0.25 * (1 + cos(2 * pi * 6 * cos(pi * r / 2)))) / 2.5);
                sp[at] = (float)(0.73 - sqrt(x * x + y * y + z * z));
            }
    want = classic_grid(ml, N, N, N, 0.5);
    got = mesh_tris(ctx, ml, N, N, N, 0.5, UT_MC_LORENSEN);
    dec = mesh_tris(ctx, ml, N, N, N, 0.5, UT_MC_DECIDER);
    print_message("Marschner-Lobb 41^3 at 0.5: %lu triangles, the classic table %lu, the "
                  "decider %lu\n", (unsigned long)got, (unsigned long)want, (unsigned long)dec);
    assert_int_equal(got, want);
    assert_true(want > 10000);
    want = classic_grid(sp, N, N, N, 0);
    got = mesh_tris(ctx, sp, N, N, N, 0, UT_MC_LORENSEN);
    print_message("sphere 41^3 at 0: %lu triangles, the classic table %lu\n",
                  (unsigned long)got, (unsigned long)want);
    assert_int_equal(got, want);
    assert_true(want > 1000);
    free(ml);
    free(sp);
    ut_context_destroy(ctx);
}

static void test_bad_options(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "b.utah", "field sphere 5\n");
    ut_isosurface_opts o;
    ut_mesh *m = (ut_mesh *)&o;
    (void)state;
    memset(&o, 0, sizeof o);
    o.table = (ut_mc_table)7;
    th_expect_status(ctx, ut_scene_isosurface_opts(ctx, sc, 0, 0, &o, &m), UT_ERR_RANGE,
                     "ut_mc_table");
    assert_null(m);
    o.table = UT_MC_DEFAULT;                 /* a bad normal option the same way */
    o.normals = (ut_mc_normals)3;
    m = (ut_mesh *)&o;
    th_expect_status(ctx, ut_scene_isosurface_opts(ctx, sc, 0, 0, &o, &m), UT_ERR_RANGE,
                     "ut_mc_normals");
    assert_null(m);
    assert_int_equal(ut_scene_isosurface_opts(ctx, sc, 0, 0, NULL, NULL), UT_ERR_ARG);
    assert_int_equal(ut_scene_isosurface_opts(ctx, NULL, 0, 0, NULL, &m), UT_ERR_ARG);
    assert_null(m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_all_cases),
        cmocka_unit_test(test_fields),
        cmocka_unit_test(test_bad_options),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
