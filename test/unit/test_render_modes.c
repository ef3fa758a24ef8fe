/* test/unit/test_render_modes.c: gouraud, phong, wire, hidden and supersampling against
 * analytic oracles under an orthographic camera (1 world unit = 1 pixel: raster x = X + 32,
 * raster y = 32 - Y), plus perspective-correct interpolation checked by reprojection. */
#include "helpers.h"
#include "raster/raster.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64
static const char ortho_cam[] =
    "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 0 ortho 64 hither 1 yon 100\n";

/* Gouraud: colours are screen-linear plane equations of the vertex colours.  Vertex normals
 * tilt per corner (an .obj with vn); the light is directional along -z, ka = 0, ambient 1:
 * vertex colour = kd C (N_k . L).  Every covered pixel equals the barycentric blend of the
 * three vertex colours at its centre. */
static void test_gouraud_plane_equations(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    const double X[3] = { -25, 27, 2 }, Y[3] = { -20, -15, 26 };
    const double N[3][3] = { { 0, 0, 1 }, { 0.6, 0, 0.8 }, { 0, -0.8, 0.6 } };
    char obj[512], utah[1024], path[600];
    FILE *f;
    int x, y, checked = 0;
    double worst = 0;
    (void)state;
    snprintf(path, sizeof path, "%s/g.obj", th_tmpdir());
    snprintf(obj, sizeof obj, "v %g %g 0\nv %g %g 0\nv %g %g 0\nvn %g %g %g\nvn %g %g %g\n"
             "vn %g %g %g\nf 1//1 2//2 3//3\n", X[0], Y[0], X[1], Y[1], X[2], Y[2], N[0][0],
             N[0][1], N[0][2], N[1][0], N[1][1], N[1][2], N[2][0], N[2][1], N[2][2]);
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(obj, f);
    fclose(f);
    snprintf(utah, sizeof utah, "%slight directional 0 0 -1\nmaterial m color 1 0.5 0.25 ka 0 "
             "kd 0.8 ks 0\ninclude %s\n", ortho_cam, path);
    assert_int_equal(th_load(ctx, "g.utah", utah, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_GOURAUD }, img, NULL),
                     UT_OK);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5);   /* world coordinates of the centre */
            double d = (Y[1] - Y[2]) * (X[0] - X[2]) + (X[2] - X[1]) * (Y[0] - Y[2]);
            double l0 = ((Y[1] - Y[2]) * (px - X[2]) + (X[2] - X[1]) * (py - Y[2])) / d;
            double l1 = ((Y[2] - Y[0]) * (px - X[2]) + (X[0] - X[2]) * (py - Y[2])) / d;
            double l2 = 1 - l0 - l1, want;
            float c[4];
            if (l0 < 0.01 || l1 < 0.01 || l2 < 0.01)
                continue;                           /* interior pixels only */
            want = 0.8 * (l0 * N[0][2] + l1 * N[1][2] + l2 * N[2][2]);   /* red channel */
            ut_image_get(img, x, y, c);
            if (fabs(c[0] - want) > worst)
                worst = fabs(c[0] - want);
            assert_true(fabs(c[1] - want / 2) < 1e-5);
            checked++;
        }
    print_message("gouraud: %d pixels, worst error %.2e\n", checked, worst);
    assert_true(checked > 400);
    assert_true(worst < 1e-5);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Phong: per-pixel lighting.  A point light 3 units above a plane: each pixel is the
 * analytic kd C (N . L(p)) at the pixel centre's world point p; flat would be one value. */
static void test_phong_per_pixel(void **state)
{
    char text[512];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    int x, y, n = 0;
    double worst = 0;
    (void)state;
    snprintf(text, sizeof text, "%slight point 4 -3 3\nmaterial m color 1 1 1 ka 0 kd 1 ks 0\n"
             "triangle -32 -32 0 32 -32 0 32 32 0\ntriangle -32 -32 0 32 32 0 -32 32 0\n",
             ortho_cam);
    assert_int_equal(th_load(ctx, "p.utah", text, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_PHONG }, img, NULL),
                     UT_OK);
    for (y = 0; y < H; y += 3)
        for (x = 0; x < W; x += 3) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5);
            double lx = 4 - px, ly = -3 - py, lz = 3, want = lz / sqrt(lx * lx + ly * ly + lz * lz);
            float c[4];
            ut_image_get(img, x, y, c);
            if (fabs(c[0] - want) > worst)
                worst = fabs(c[0] - want);
            n++;
        }
    print_message("phong: %d pixels, worst error %.2e\n", n, worst);
    assert_true(worst < 2e-5);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Perspective-correct attributes: a shader that receives the interpolated world position of
 * a receding quad; projected back, it must land on the pixel centre it was shaded for. */
static void reproj_shade(const void *user, const ut__rtri *t, const float *a, const float *dx,
                         const float *dy, float rgba[4])
{
    (void)user; (void)t; (void)dx; (void)dy;
    rgba[0] = a[0]; rgba[1] = a[1]; rgba[2] = a[2]; rgba[3] = 1;
}

static void test_perspective_correct(void **state)
{
    /* camera at the origin looking down -z, 90-degree fov, 64 x 64: a world point (x, y, z)
     * projects to raster (32 + 32 x / -z, 32 - 32 y / -z); the quad recedes from z = -2 to -40 */
    ut_context *ctx = th_ctx();
    ut__rtri t[2];
    ut__raster_desc d;
    ut__raster_counts rc;
    float out[W * H * 4];
    const double P[4][3] = { { -3, -2, -2 }, { 3, -2, -2 }, { 3, -2, -40 }, { -3, -2, -40 } };
    const int tri[2][3] = { { 0, 1, 2 }, { 0, 2, 3 } };
    int i, k, x, y, n = 0;
    double worst = 0;
    (void)state;
    memset(t, 0, sizeof t);
    for (i = 0; i < 2; i++)
        for (k = 0; k < 3; k++) {
            const double *p = P[tri[i][k]];
            ut__rvert *v = &t[i].v[k];
            v->x = (float)(32 + 32 * p[0] / -p[2]);
            v->y = (float)(32 - 32 * p[1] / -p[2]);
            v->z = 0.5f;
            v->inv_w = (float)(1 / -p[2]);
            v->a[0] = (float)p[0]; v->a[1] = (float)p[1]; v->a[2] = (float)p[2];
        }
    memset(&d, 0, sizeof d);
    d.w = W; d.h = H; d.ss = 1; d.n_attr = 3; d.interp = UT__INTERP_PERSPECTIVE;
    d.shade = reproj_shade; d.threads = 1;
    d.background[2] = 1e9f;          /* marks uncovered pixels */
    assert_int_equal(ut__raster_draw(ctx, &d, t, 2, NULL, 0, out, &rc), UT_OK);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            const float *c = &out[4 * (y * W + x)];
            double rx, ry, e;
            if (c[2] > 1e8f)
                continue;
            rx = 32 + 32 * c[0] / -c[2];
            ry = 32 - 32 * c[1] / -c[2];
            e = fmax(fabs(rx - (x + 0.5)), fabs(ry - (y + 0.5)));
            if (e > worst)
                worst = e;
            n++;
        }
    print_message("perspective-correct: %d pixels, worst reprojection %.2e px\n", n, worst);
    assert_true(n > 300);
    assert_true(worst < 1e-3);
    /* the oracle is sharp: affine interpolation misses by whole pixels */
    d.interp = UT__INTERP_AFFINE;
    assert_int_equal(ut__raster_draw(ctx, &d, t, 2, NULL, 0, out, &rc), UT_OK);
    for (y = 0, worst = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            const float *c = &out[4 * (y * W + x)];
            if (c[2] < 1e8f)
                worst = fmax(worst, fabs(32 - 32 * c[1] / -c[2] - (y + 0.5)));
        }
    assert_true(worst > 1);
    ut_context_destroy(ctx);
}

/* Wire: a quad of two triangles has 5 unique edges, drawn once each; hidden mode removes the
 * edges of the cube's back faces. */
static void test_wire_and_hidden(void **state)
{
    char text[512];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_stats st;
    int x, y, wire_px = 0, hidden_px = 0;
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle -20 -20 0 20 -20 0 20 20 0\n"
             "triangle -20 -20 0 20 20 0 -20 20 0\n", ortho_cam);
    assert_int_equal(th_load(ctx, "w.utah", text, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_WIRE }, img, &st),
                     UT_OK);
    assert_int_equal(st.lines_drawn, 5);
    assert_false(st.plan.zbuffer);               /* wire models no Z-buffer */
    ut_image_free(img);
    ut_scene_free(sc);
    /* The cube has 12 + 6 (face diagonals) = 18 unique edges.  Seen from a corner, three
     * faces are visible: hidden mode keeps their 9 outline edges and 3 diagonals, so it must
     * light clearly fewer pixels than wire (which draws all 18), yet more than a third. */
    assert_int_equal(th_load(ctx, "c.utah", "size 64 64\nbackground 0 0 0\ncamera from 3 2.5 4 "
                             "at 0 0 0 angle 40\ninclude scenes/cube.tri\n", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_WIRE }, img, &st),
                     UT_OK);
    assert_int_equal(st.lines_drawn, 18);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float c[4];
            ut_image_get(img, x, y, c);
            wire_px += c[0] + c[1] + c[2] > 0;
        }
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_HIDDEN }, img, &st),
                     UT_OK);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            float c[4];
            ut_image_get(img, x, y, c);
            hidden_px += c[0] + c[1] + c[2] > 0;
        }
    print_message("cube: wire %d line pixels, hidden %d\n", wire_px, hidden_px);
    assert_true(hidden_px < wire_px * 0.8 && hidden_px > wire_px * 0.3);
    assert_true(st.plan.zbuffer);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Supersampling: a vertical edge at X = 20.25 - 32 (raster 20.25).  With 4 x 4 box samples
 * (at 20.125, 20.375, ...) pixel column 20 sees 1 of 4 sample columns: 0.25 exactly; the
 * tent3 resolve then blends columns 19, 20, 21 as (1 2 1)/4: (1 + 0.5 + 0) / 4 = 0.375. */
static void test_supersampling(void **state)
{
    char text[512];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    float c[4];
    (void)state;
    snprintf(text, sizeof text, "%smaterial m color 1 1 1\ntriangle -40 -60 0 -11.75 -60 0 "
             "-11.75 60 0\ntriangle -40 -60 0 -11.75 60 0 -40 60 0\n", ortho_cam);
    assert_int_equal(th_load(ctx, "s.utah", text, &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_UNLIT,
                                                           .supersample = 4 }, img, NULL), UT_OK);
    ut_image_get(img, 20, 30, c);
    assert_true(c[0] == 0.25f);
    ut_image_get(img, 19, 30, c);
    assert_true(c[0] == 1.0f);
    ut_image_get(img, 21, 30, c);
    assert_true(c[0] == 0.0f);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_UNLIT, .supersample = 4,
                                                           .filter = UT_FILTER_TENT3 }, img, NULL),
                     UT_OK);
    ut_image_get(img, 20, 30, c);
    assert_true(fabsf(c[0] - 0.375f) < 1e-7f);
    ut_image_get(img, 21, 30, c);
    assert_true(fabsf(c[0] - 0.0625f) < 1e-7f);     /* (0.25 * 1 + 0 * 2 + 0 * 1) / 4 */
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gouraud_plane_equations),
        cmocka_unit_test(test_phong_per_pixel),
        cmocka_unit_test(test_perspective_correct),
        cmocka_unit_test(test_wire_and_hidden),
        cmocka_unit_test(test_supersampling),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
