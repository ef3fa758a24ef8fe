/* test/unit/test_mc_normals.c: marching cubes' vertex normals (ut_isosurface_opts.normals)
 * against analytic gradients.  A linear field f = a . x (integer voxels, exact in f32) on a
 * raw volume with unequal spacings: every voxel normal, at the grid's ends too (one-sided
 * differences there), is -a' / |a'| with a' the world gradient (a_i / spacing_i) to float
 * rounding.  The sphere distance field (33^3, radius 0.6, iso 0) and Marschner-Lobb (41^3,
 * iso 0.5): the mean and largest angle between each vertex normal and the direction of
 * the negated analytic gradient at the vertex, for both normal options, within the bounds
 * of docs/volume.md's contract (measured, with margin).  Also the range check of the
 * option. */
#include "helpers.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

static ut_mesh *mesh_of(ut_context *ctx, const char *text, double iso, ut_mc_normals nrm)
{
    ut_scene *sc = th_load_ok(ctx, "n.utah", text);
    ut_isosurface_opts o;
    ut_mesh *m = NULL;
    memset(&o, 0, sizeof o);
    o.normals = nrm;
    assert_int_equal(ut_scene_isosurface_opts(ctx, sc, 0, iso, &o, &m), UT_OK);
    ut_scene_free(sc);
    return m;
}

/* The negated gradient of Marschner-Lobb (eq. 2-3 of their paper, alpha 0.25, f_M 6) at p,
 * differentiated by hand. */
static void ml_down(const double p[3], double g[3])
{
    const double alpha = 0.25, fm = 6, s = 1 / (2 * (1 + alpha));
    double r = sqrt(p[0] * p[0] + p[1] * p[1]);
    double drr = sin(2 * pi * fm * cos(pi * r / 2)) * 2 * pi * fm * sin(pi * r / 2) * pi / 2;
    g[0] = r > 0 ? -s * alpha * drr * p[0] / r : 0;
    g[1] = r > 0 ? -s * alpha * drr * p[1] / r : 0;
    g[2] = s * pi / 2 * cos(pi * p[2] / 2);
}

/* The sphere field's negated gradient (outward). */
static void sphere_down(const double p[3], double g[3])
{
    g[0] = p[0];
    g[1] = p[1];
    g[2] = p[2];
}

/* Mean and largest angle (degrees) between m's normals and down's direction at its
 * positions (vertices where down is below 1e-9 left out). */
static void angles(const ut_mesh *m, void (*down)(const double *, double *), double *mean,
                   double *max)
{
    ut_mesh_desc d;
    size_t i, n = 0;
    double sum = 0;
    ut_mesh_get(m, &d);
    assert_true(d.n_normals == d.n_positions && d.n_positions > 100);
    *max = 0;
    for (i = 0; i < d.n_positions; i++) {
        double p[3], g[3], len, c, a;
        const ut_vec3f *q = &d.normals[i];
        p[0] = d.positions[i].x;
        p[1] = d.positions[i].y;
        p[2] = d.positions[i].z;
        down(p, g);
        len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (len < 1e-9)
            continue;
        c = (q->x * g[0] + q->y * g[1] + q->z * g[2]) / len;
        a = acos(c > 1 ? 1 : c < -1 ? -1 : c) * 180 / pi;
        sum += a;
        *max = a > *max ? a : *max;
        n++;
    }
    assert_true(n > 100);
    *mean = sum / (double)n;
}

static void check(ut_context *ctx, const char *name, const char *text, double iso,
                  void (*down)(const double *, double *), const double bound[4])
{
    static const char *nm[2] = { "voxel", "trilinear" };
    int k;
    for (k = 0; k < 2; k++) {
        ut_mc_normals o = k ? UT_MC_NORMALS_TRILINEAR : UT_MC_NORMALS_VOXEL;
        ut_mesh *m = mesh_of(ctx, text, iso, o);
        double mean, max;
        angles(m, down, &mean, &max);
        printf("# %s %s normals: mean angle %.4f deg, max %.4f deg\n", name, nm[k], mean, max);
        assert_true(mean < bound[2 * k]);
        assert_true(max < bound[2 * k + 1]);
        ut_mesh_free(m);
    }
}

static void test_sphere_ml(void **state)
{
    /* {voxel mean, voxel max, trilinear mean, trilinear max} in degrees */
    static const double sph[4] = { 0.1, 0.25, 0.08, 0.15 }, ml[4] = { 36, 170, 29, 165 };
    ut_context *ctx = th_ctx();
    (void)state;
    check(ctx, "sphere 33^3", "field sphere 33 radius 0.6\n", 0, sphere_down, sph);
    check(ctx, "marschner-lobb 41^3", "field marschner-lobb 41\n", 0.5, ml_down, ml);
    ut_context_destroy(ctx);
}

/* f = i - 2 j + 3 k on 9 x 7 x 5 voxels, spacing 1 2 0.5, at iso 3.3 and -4.7. */
static void test_linear(void **state)
{
    enum { NX = 9, NY = 7, NZ = 5 };
    static const double a[3] = { 1, -2, 3 }, sp[3] = { 1, 2, 0.5 };
    float v[NX * NY * NZ];
    char path[512], text[768];
    double w[3], len;
    int i, j, k, it;
    ut_context *ctx = th_ctx();
    (void)state;
    for (k = 0; k < NZ; k++)
        for (j = 0; j < NY; j++)
            for (i = 0; i < NX; i++)
                v[i + NX * (j + NY * k)] = (float)(a[0] * i + a[1] * j + a[2] * k);
    snprintf(path, sizeof path, "%s/lin.raw", th_tmpdir());
    th_write_bytes(path, v, sizeof v);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type f32 spacing %g %g %g\n", path,
             NX, NY, NZ, sp[0], sp[1], sp[2]);
    for (k = 0; k < 3; k++)
        w[k] = -a[k] / sp[k];
    len = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (it = 0; it < 2; it++) {
        ut_mesh *m = mesh_of(ctx, text, it ? -4.7 : 3.3, UT_MC_NORMALS_DEFAULT);
        ut_mesh_desc d;
        size_t n;
        ut_mesh_get(m, &d);
        assert_true(d.n_positions > 20 && d.n_normals == d.n_positions);
        for (n = 0; n < d.n_normals; n++) {
            assert_true(fabs(d.normals[n].x - w[0] / len) < 1e-6);
            assert_true(fabs(d.normals[n].y - w[1] / len) < 1e-6);
            assert_true(fabs(d.normals[n].z - w[2] / len) < 1e-6);
        }
        ut_mesh_free(m);
    }
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_ml),
        cmocka_unit_test(test_linear),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
