/* test/unit/test_radiosity_display.c: drawing a radiosity solution (docs/radiosity.md,
 * "Display"): a mesh's vertex colours in the unlit mode are the barycentric blend of the
 * corners' colours at every covered pixel centre (orthographic camera, 1 unit = 1 pixel:
 * raster x = X + 32, raster y = 32 - Y); vertex radiosities are the area-weighted means of
 * the elements around each vertex; after adaptive subdivision every vertex that lies inside
 * another element's edge carries the colour interpolated along that edge (no Gouraud seam);
 * --mode radiosity of a uniform closed box draws E / (1 - rho) everywhere. */
#include "helpers.h"
#include "radiosity/radiosity.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 "
                          "ortho 64 hither 1 yon 100\n";

static void test_vertex_colors(void **state)
{
    const double X[3] = { -25, 27, 2 }, Y[3] = { -20, -15, 26 };
    const double C[3][3] = { { 1, 0, 0 }, { 0, 0.5, 0 }, { 0.25, 0.25, 1 } };
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_UNLIT };
    char text[1024];
    ut_image *img;
    int x, y, n = 0, k;
    double worst = 0;
    (void)state;
    snprintf(text, sizeof text, "%smesh 3 1\n%g %g 0 %g %g %g\n%g %g 0 %g %g %g\n"
             "%g %g 0 %g %g %g\n0 1 2\n", cam, X[0], Y[0], C[0][0], C[0][1], C[0][2], X[1],
             Y[1], C[1][0], C[1][1], C[1][2], X[2], Y[2], C[2][0], C[2][1], C[2][2]);
    img = th_render(ctx, text, &o, NULL);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5), l[3], d;
            float rgba[4];
            d = (Y[1] - Y[2]) * (X[0] - X[2]) + (X[2] - X[1]) * (Y[0] - Y[2]);
            l[0] = ((Y[1] - Y[2]) * (px - X[2]) + (X[2] - X[1]) * (py - Y[2])) / d;
            l[1] = ((Y[2] - Y[0]) * (px - X[2]) + (X[0] - X[2]) * (py - Y[2])) / d;
            l[2] = 1 - l[0] - l[1];
            if (l[0] < 1e-3 || l[1] < 1e-3 || l[2] < 1e-3)
                continue;                        /* clear of the edges */
            ut_image_get(img, x, y, rgba);
            for (k = 0; k < 3; k++) {
                double want = l[0] * C[0][k] + l[1] * C[1][k] + l[2] * C[2][k];
                worst = fmax(worst, fabs(rgba[k] - want));
            }
            n++;
        }
    print_message("vertex colours: %d pixels, worst |c - barycentric| %.2e\n", n, worst);
    assert_true(n > 500);
    assert_true(worst < 1e-5);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Two coplanar grey squares side by side lit by an emitter above one of them: the adaptive
 * passes split the lit side; every vertex inside an element edge of its own surface must
 * then have the colour interpolated along that edge, and each other vertex the area-
 * weighted mean of its elements. */
static void test_vertices_and_t_junctions(void **state)
{
    ut_context *ctx = th_ctx();
    ut_radiosity_opts o = { .form_factors = UT_FF_ANALYTIC, .solver = UT_RAD_SOLVER_DIRECT,
                            .max_edge = 0.5, .adapt = 0.02, .adapt_levels = 2 };
    ut_radiosity_stats st;
    ut_scene *sc = th_load_ok(ctx, "t.utah",
        "material g reflectance 0.5 0.5 0.5\n"
        "triangle 0 0 0  1 0 0  1 1 0\ntriangle 0 0 0  1 1 0  0 1 0\n"
        "triangle 1 0 0  2 0 0  2 1 0\ntriangle 1 0 0  2 1 0  1 1 0\n"
        "material e reflectance 0 0 0 emit 4 4 4\n"
        "triangle 0.2 0.2 0.3  0.2 0.4 0.3  0.4 0.4 0.3\n"
        "triangle 0.2 0.2 0.3  0.4 0.4 0.3  0.4 0.2 0.3\n");
    ut_radiosity *rad = NULL;
    size_t i, v, t_checked = 0, m_checked = 0;
    int k, c;
    (void)state;
    assert_int_equal(ut_radiosity_solve(ctx, sc, &o, &rad, &st), UT_OK);
    print_message("adaptive: %zu elements, %zu split, %zu T-vertices\n", st.elements, st.split,
                  st.t_vertices);
    assert_true(st.split > 0 && st.t_vertices > 0);
    for (v = 0; v < rad->n_vtx; v++) {
        bool on_edge = false;
        double acc[3] = { 0, 0, 0 }, w = 0;
        for (i = 0; i < rad->n_el && !on_edge; i++) {
            const ut__rel *e = &rad->el[i];
            for (k = 0; k < e->nv; k++) {
                uint32_t a = e->v[k], b = e->v[(k + 1) % e->nv];
                ut_vec3d pa = rad->vtx[a].p, pb = rad->vtx[b].p, pv = rad->vtx[v].p;
                double t, dx = pb.x - pa.x, dy = pb.y - pa.y, cr;
                if (a == v || b == v || rad->vtx[a].material != rad->vtx[v].material)
                    continue;
                t = ((pv.x - pa.x) * dx + (pv.y - pa.y) * dy) / (dx * dx + dy * dy);
                cr = (pv.x - pa.x) * dy - (pv.y - pa.y) * dx;
                if (pv.z != pa.z || pb.z != pa.z || fabs(cr) > 1e-12 || t <= 1e-9 ||
                    t >= 1 - 1e-9)
                    continue;
                on_edge = true;
                assert_true(fabs(rad->vrgb[v].x - ((1 - t) * rad->vrgb[a].x +
                                                   t * rad->vrgb[b].x)) < 1e-5);
                t_checked++;
                break;
            }
            for (k = 0; k < e->nv; k++)
                if (e->v[k] == v) {
                    for (c = 0; c < 3; c++)
                        acc[c] += e->area * e->b[c];
                    w += e->area;
                }
        }
        if (!on_edge && w > 0) {
            assert_true(fabs(rad->vrgb[v].x - acc[0] / w) < 1e-5 * (1 + acc[0] / w));
            m_checked++;
        }
    }
    print_message("checked %zu T-vertices, %zu averaged vertices\n", t_checked, m_checked);
    assert_true(t_checked > 0 && m_checked > 0);
    ut_radiosity_free(rad);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* --mode radiosity of a closed box whose walls all emit 0.1 with rho 0.5 (viewed from
 * inside): every pixel is the radiance B / pi with B = E / (1 - rho) = 0.2 (analytic form
 * factors sum to 1). */
static void test_render_uniform_box(void **state)
{
    static const char box[] =
        "size 32 32\ncamera from 0.5 0.5 0.5 at 0.5 0.5 0 angle 90\n"
        "material w reflectance 0.5 0.5 0.5 emit 0.1 0.1 0.1\n"
        "triangle 0 0 0  0 0 1  1 0 1\ntriangle 0 0 0  1 0 1  1 0 0\n"
        "triangle 0 1 0  1 1 0  1 1 1\ntriangle 0 1 0  1 1 1  0 1 1\n"
        "triangle 0 0 0  0 1 0  0 1 1\ntriangle 0 0 0  0 1 1  0 0 1\n"
        "triangle 1 0 0  1 0 1  1 1 1\ntriangle 1 0 0  1 1 1  1 1 0\n"
        "triangle 0 0 0  1 0 0  1 1 0\ntriangle 0 0 0  1 1 0  0 1 0\n"
        "triangle 0 0 1  0 1 1  1 1 1\ntriangle 0 0 1  1 1 1  1 0 1\n";
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_RADIOSITY };
    ut_render_stats rs;
    ut_image *img;
    int x, y, k;
    double worst = 0;
    (void)state;
    o.radiosity.form_factors = UT_FF_ANALYTIC;
    o.radiosity.max_edge = 0.5;
    o.radiosity.tolerance = 1e-9;
    img = th_render(ctx, box, &o, &rs);
    for (y = 0; y < 32; y++)
        for (x = 0; x < 32; x++) {
            float rgba[4];
            ut_image_get(img, x, y, rgba);
            for (k = 0; k < 3; k++)
                worst = fmax(worst, fabs(rgba[k] - 0.2 / 3.14159265358979323846));
        }
    print_message("uniform box: %zu elements, worst |pixel - 0.2 / pi| %.2e\n",
                  rs.radiosity.elements, worst);
    assert_true(rs.radiosity.elements == 24 && rs.radiosity.converged);
    assert_true(worst < 1e-6);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vertex_colors),
        cmocka_unit_test(test_vertices_and_t_junctions),
        cmocka_unit_test(test_render_uniform_box),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
