/* test/unit/test_render_modes.c: gouraud, phong, wire, hidden and supersampling against
 * analytic oracles under an orthographic camera (1 world unit = 1 pixel: raster x = X + 32,
 * raster y = 32 - Y), plus perspective-correct interpolation checked by reprojection. */
#include "helpers.h"
#include "raster/raster.h"
#include "core/core.h"
#include "core/image_impl.h"
#include <fenv.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <xmmintrin.h>
#endif
#include <math.h>
#include <stdio.h>
#include <string.h>

#define W 64
#define H 64
static const char ortho_cam[] = "size 64 64\nbackground 0 0 0\ncamera from 0 0 10 at 0 0 0 up 0 1 "
                                "0 ortho 64 hither 1 yon 100\n";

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
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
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
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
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
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_WIRE }, img, &st),
                     UT_OK);
    assert_int_equal(st.raster.lines_drawn, 5);
    assert_false(st.plan.zbuffer);               /* wire models no Z-buffer */
    ut_image_free(img);
    ut_scene_free(sc);
    /* The cube has 12 + 6 (face diagonals) = 18 unique edges.  Seen from a corner, three
     * faces are visible: hidden mode keeps their 9 outline edges and 3 diagonals, so it must
     * light clearly fewer pixels than wire (which draws all 18), yet more than a third. */
    assert_int_equal(th_load(ctx, "c.utah", "size 64 64\nbackground 0 0 0\ncamera from 3 2.5 4 "
                             "at 0 0 0 angle 40\ninclude scenes/cube.tri\n", &sc), UT_OK);
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_WIRE }, img, &st),
                     UT_OK);
    assert_int_equal(st.raster.lines_drawn, 18);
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
 * blur3 then blends columns 19, 20, 21 as (1 2 1)/4: (1 + 0.5 + 0) / 4 = 0.375. */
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
    assert_int_equal(ut_image_create(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc,
                               &(ut_render_opts){ .mode = UT_MODE_UNLIT, .raster.supersample = 4 },
                               img, NULL),
                     UT_OK);
    ut_image_get(img, 20, 30, c);
    assert_true(c[0] == 0.25f);
    ut_image_get(img, 19, 30, c);
    assert_true(c[0] == 1.0f);
    ut_image_get(img, 21, 30, c);
    assert_true(c[0] == 0.0f);
    assert_int_equal(ut_render(ctx, sc,
                               &(ut_render_opts){ .mode = UT_MODE_UNLIT,
                                                  .raster.supersample = 4,
                                                  .raster.filter = UT_FILTER_BLUR3 },
                               img, NULL),
                     UT_OK);
    ut_image_get(img, 20, 30, c);
    assert_true(fabsf(c[0] - 0.375f) < 1e-7f);
    ut_image_get(img, 21, 30, c);
    assert_true(fabsf(c[0] - 0.0625f) < 1e-7f);     /* (0.25 * 1 + 0 * 2 + 0 * 1) / 4 */
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Pixels of a and b (the same size) that differ in any bit. */
static size_t pixels_differ(const ut_image *a, const ut_image *b)
{
    size_t n = 0;
    int x, y;
    for (y = 0; y < ut_image_height(a); y++)
        for (x = 0; x < ut_image_width(a); x++) {
            float ca[4], cb[4];
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            n += memcmp(ca, cb, sizeof ca) != 0;
        }
    return n;
}

/* text rendered on ctx in mode at th threads (the fixed or float path) with the corner cache
 * (*on, *st_on), then without it (*off, *st_off); the options it used. */
static ut_render_opts cache_pair(ut_context *ctx, const char *text, ut_mode mode, int th,
                                 int fixed, ut_image **on, ut_image **off,
                                 ut_render_stats *st_on, ut_render_stats *st_off)
{
    ut_render_opts o = { 0 };
    o.mode = mode;
    o.threads = th;
    o.raster.path = fixed ? UT_PATH_FIXED : UT_PATH_FLOAT;
    *on = th_render(ctx, text, &o, st_on);
    ut__test_switch(ctx, "corner-cache", false);
    *off = th_render(ctx, text, &o, st_off);
    return o;
}

/* The corner cache (src/render/vertex.c) changes nothing: every raster mode renders the
 * same floats with and without it, at 1 and 2 threads.  The scene repeats corners in every
 * way the cache keys on: the teapot's triangle soup (each vertex in up to six triangles),
 * drawn twice (equal object-space corners in two objects with different transforms); a
 * wavy indexed sheet seen from both sides (one corner lit as front and as back) with
 * zero-length normals in it (the face-normal fallback); two .tri triangles sharing corners
 * but not their face colours; and a cube (one position, three normals). */
static void test_corner_cache_invisible(void **state)
{
    static const ut_mode modes[4] = { UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
                                      UT_MODE_PHONG };
    char obj[512], tri[512], text[2048];
    FILE *f;
    int i, j, m, th, fixed;
    (void)state;
    snprintf(obj, sizeof obj, "%s/sheet.obj", th_tmpdir());
    snprintf(tri, sizeof tri, "%s/pair.tri", th_tmpdir());
    f = fopen(obj, "w");
    assert_non_null(f);
    for (j = 0; j <= 10; j++)              /* z = 0.9 sin 4x: steep enough to show backs */
        for (i = 0; i <= 10; i++) {
            double x = i * 0.2 - 1, y = j * 0.2 - 1, dz = 3.6 * cos(4 * x);
            bool zero = (i + j) % 7 == 0;
            fprintf(f, "v %.9g %.9g %.9g\nvn %.9g 0 %.9g\n", x, y, 0.9 * sin(4 * x),
                    zero ? 0.0 : -dz, zero ? 0.0 : 1.0);
        }
    for (j = 0; j < 10; j++)
        for (i = 0; i < 10; i++) {
            int a = j * 11 + i + 1, b = a + 1, c = a + 11, d = c + 1;
            fprintf(f, "f %d//%d %d//%d %d//%d\nf %d//%d %d//%d %d//%d\n", a, a, b, b, d, d,
                    a, a, d, d, c, c);
        }
    fclose(f);
    f = fopen(tri, "w");
    assert_non_null(f);
    fprintf(f, "Triangle 250 40 40 40 40 250\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n"
               "Triangle 40 250 40 250 250 40\n0 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n");
    fclose(f);
    /* the .tri objects come before the first material, which would override their face
     * colours; transforms apply in reading order */
    snprintf(text, sizeof text,
             "size 96 80\ncamera from 0 1.5 5 at 0 0 0 up 0 1 0 angle 50\n"
             "light directional -0.3 -1 -0.4 color 1 0.9 0.8\n"
             "light point 2 3 2 color 0.5 0.6 0.9 atten 1 0.1 0.02\nambient 0.3\n"
             "push\nscale 0.8\ntranslate -1.9 0.6 0\ninclude %s\npop\n"
             "push\nscale 0.6\nrotate y 30\ntranslate 1.6 0.8 0\ninclude scenes/cube.tri\n"
             "pop\nmaterial porcelain color 0.9 0.85 0.8 ka 0.2 kd 0.8 ks 0.4 shine 30\n"
             "material blue color 0.2 0.3 0.9 ks 0.5 shine 7.5\nrender tess 6\n"
             "push\nuse porcelain\nrotate x -90\nscale 0.35\ntranslate -1.4 -1.2 0\n"
             "include scenes/teapot.bpt\npop\n"
             "push\nuse porcelain\nrotate x -90\nscale 0.3\ntranslate 1.3 -1.2 0\n"
             "include scenes/teapot.bpt\npop\n"
             "push\nuse blue\nscale 0.8\nrotate y 60\ntranslate 0 -0.1 0\ninclude %s\npop\n",
             tri, obj);
    for (fixed = 0; fixed < 2; fixed++)
        for (m = 0; m < 4; m++)
            for (th = 1; th <= 2; th++) {
                ut_render_stats st_on, st_off;
                ut_context *ctx = th_ctx();
                ut_image *on, *off;
                size_t diff = 0;
                ut_render_opts o = cache_pair(ctx, text, modes[m], th, fixed, &on, &off,
                                              &st_on, &st_off);
                diff = pixels_differ(on, off);
                print_message("%s %s %dT: %zu of %zu corners reused, %zu pixels differ\n",
                              fixed ? "fixed" : "float", ut_mode_name(o.mode), th,
                              st_on.raster.corners_reused, 3 * st_on.raster.triangles_in, diff);
                assert_true(st_on.raster.corners_reused >
                            st_on.raster.triangles_in); /* it is used */
                assert_int_equal(st_off.raster.corners_reused, 0);
                assert_int_equal(diff, 0);
                assert_int_equal(st_on.raster.pixels_shaded, st_off.raster.pixels_shaded);
                ut_image_free(on);
                ut_image_free(off);
                ut_context_destroy(ctx);
            }
}

/* Triangles wholly outside one clip plane are dropped before facing and lighting: three
 * teapots (--tess 4: about a thousand triangles each), one far left of the view (every
 * triangle off screen: all clipped away, nothing drawn, the oracle being the geometry),
 * one across the right edge (some of each) and one behind the camera.  Each mode on both
 * paths (at 1 or 2 threads, by turns) gives the image and counts it gives with the corner
 * cache off (where every triangle reaches the clipper); wire keeps every edge (lines clip
 * alone). */
static void test_off_screen_dropped(void **state)
{
    static const ut_mode modes[5] = { UT_MODE_WIRE, UT_MODE_UNLIT, UT_MODE_FLAT,
                                      UT_MODE_GOURAUD, UT_MODE_PHONG };
    static const char head[] =
        "size 64 48\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 40\n"
        "light directional -0.3 -1 -0.4\nrender tess 4\n"
        "push\nrotate x -90\nscale 0.3\ntranslate -20 0 0\ninclude scenes/teapot.bpt\npop\n";
    static const char rest[] =
        "push\nrotate x -90\nscale 0.3\ntranslate 2.4 -0.3 0\ninclude scenes/teapot.bpt\n"
        "pop\npush\nrotate x -90\nscale 0.3\ntranslate 0 0 8\ninclude scenes/teapot.bpt\npop\n";
    char text[1024];
    int m, th, fixed, all;
    (void)state;
    for (all = 0; all < 2; all++)
        for (fixed = 0; fixed < 2; fixed++)
            for (m = 0; m < 5; m++) {
                ut_render_opts o;
                ut_render_stats a, b;
                ut_context *ctx;
                ut_image *on, *off;
                th = 1 + (m + fixed) % 2;       /* 1 or 2 threads, by turns */
                if (fixed && modes[m] == UT_MODE_WIRE)      /* (float lines only) */
                    continue;
                ctx = th_ctx();
                snprintf(text, sizeof text, "%s%s", head, all ? rest : "");
                o = cache_pair(ctx, text, modes[m], th, fixed, &on, &off, &a, &b);
                print_message("%s %s %dT %s: %zu in, %zu clipped away, %zu drawn\n",
                              fixed ? "fixed" : "float", ut_mode_name(o.mode), th,
                              all ? "three teapots" : "the left one", a.raster.triangles_in,
                              a.raster.triangles_clipped_away, a.raster.triangles_drawn);
                assert_int_equal(pixels_differ(on, off), 0);
                assert_int_equal(a.raster.triangles_in, b.raster.triangles_in);
                assert_int_equal(a.raster.triangles_clipped_away,
                                 b.raster.triangles_clipped_away);
                assert_int_equal(a.raster.triangles_culled, b.raster.triangles_culled);
                assert_int_equal(a.raster.triangles_drawn, b.raster.triangles_drawn);
                assert_int_equal(a.raster.triangles_split, b.raster.triangles_split);
                assert_int_equal(a.raster.pixels_shaded, b.raster.pixels_shaded);
                assert_int_equal(a.raster.lines_drawn, b.raster.lines_drawn);
                if (!all && o.mode != UT_MODE_WIRE) {
                    assert_true(a.raster.triangles_in > 900);
                    assert_int_equal(a.raster.triangles_clipped_away,
                                     a.raster.triangles_in);
                    assert_int_equal(a.raster.triangles_drawn, 0);
                    assert_int_equal(a.raster.pixels_shaded, 0);
                }
                if (all && o.mode != UT_MODE_WIRE)
                    assert_true(a.raster.triangles_clipped_away > 900 &&
                                a.raster.triangles_drawn > 0);
                ut_image_free(on);
                ut_image_free(off);
                ut_context_destroy(ctx);
            }
}

/* One sample per pixel into RGBA8 shades straight into the bytes (no float buffer): the
 * bytes equal ut__unorm8 of the same render into RGBAF32, colour overflow (a light of
 * intensity 3) and the background included. */
static void test_rgba8_equals_float(void **state)
{
    static const char text[] =
        "size 90 70\nbackground 0.3 0.6 0.9\ncamera from 0 1 4 at 0 0 0 up 0 1 0 angle 45\n"
        "light directional -0.5 -1 -0.7 color 3 2 1\nrender tess 5\nrotate x -90\n"
        "include scenes/teapot.bpt\n";
    static const ut_mode modes[3] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    int m, ss;
    (void)state;
    for (m = 0; m < 3; m++)
        for (ss = 1; ss <= 2; ss++) {
            ut_context *ctx = th_ctx();
            ut_scene *sc = NULL;
            ut_image *f32 = th_image(ctx, 90, 70, UT_PIXEL_FORMAT_RGBAF32);
            ut_image *u8 = th_image(ctx, 90, 70, UT_PIXEL_FORMAT_RGBA8);
            ut_render_opts o = { 0 };
            int x, y, k, bad = 0, saturated = 0;
            o.mode = modes[m];
            o.raster.supersample = ss;
            assert_int_equal(th_load(ctx, "t.utah", text, &sc), UT_OK);
            assert_int_equal(ut_render(ctx, sc, &o, f32, NULL), UT_OK);
            assert_int_equal(ut_render(ctx, sc, &o, u8, NULL), UT_OK);
            for (y = 0; y < 70; y++)
                for (x = 0; x < 90; x++) {
                    float c[4], b[4];
                    ut_image_get(f32, x, y, c);
                    ut_image_get(u8, x, y, b);
                    for (k = 0; k < 4; k++) {
                        saturated += c[k] > 1;
                        bad += (int)lrintf(b[k] * 255) != ut__unorm8(c[k]);
                    }
                }
            print_message("%s ss %d: %d channels over 1, %d bytes differ\n",
                          ut_mode_name(o.mode), ss, saturated, bad);
            assert_true(saturated > 0);
            assert_int_equal(bad, 0);
            ut_image_free(f32);
            ut_image_free(u8);
            ut_scene_free(sc);
            ut_context_destroy(ctx);
        }
}

/* The wide rows (AVX-512 or AVX2: src/raster/rows_avx512.c, rows_avx2.c) give the image the SSE2
 * rows give, byte for byte, with the same counters: flat, Gouraud (colour overflow: a light of
 * intensity 3) and unlit straight into RGBA8, hidden lines (triangles writing depth only), the
 * Z-buffer and, but for hidden lines, painter's order (no depth test), coarse (long rows) and fine
 * (row masks) tessellations, 1 and 2 threads, and the 16k-triangle teapot at 1024^2.  Where the
 * CPU has AVX-512 the AVX2 rows (test switch "avx512-rows" off) are compared too; where it has
 * neither, every render takes the SSE2 rows and the test says so. */
/* Render text (w x h) with the SSE2 rows and then with each wide path; all must agree. */
static int wide_rows_case(const char *text, int w, int h, ut_mode mode, bool painter, int th)
{
    const char *wide = ut__raster_wide();
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_image *ref = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBA8);
    ut_image *img = th_image(ctx, w, h, UT_PIXEL_FORMAT_RGBA8);
    ut_render_opts o = { 0 };
    ut_render_stats st_ref, st;
    int rows, n = 0;
    o.mode = mode;
    o.lines.method = UT_LINES_ZBUFFER;    /* hidden: depth-only triangles */
    o.raster.visibility = painter ? UT_VISIBILITY_PAINTER : UT_VISIBILITY_ZBUFFER;
    o.threads = th;
    assert_int_equal(th_load(ctx, "t.utah", text, &sc), UT_OK);
    ut__test_switch(ctx, "wide-rows", false);
    if (ut_render(ctx, sc, &o, ref, &st_ref) != UT_OK)
        fail_msg("%s: %s", ut_mode_name(o.mode), ut_last_error(ctx));
    assert_true(st_ref.raster.pixels_shaded + st_ref.raster.depth_tests > 1000);
    ut__test_switch(ctx, "wide-rows", true);
    /* the widest rows, then (where those are AVX-512) AVX2 */
    for (rows = 0; rows < (wide && !strcmp(wide, "AVX-512") ? 2 : 1); rows++) {
        size_t diff;
        ut__test_switch(ctx, "avx512-rows", rows == 0);
        assert_int_equal(ut_render(ctx, sc, &o, img, &st), UT_OK);
        diff = pixels_differ(ref, img);
        if (diff)
            print_error("%s %s %dx%d %dT %s: %zu pixels differ\n", ut_mode_name(o.mode),
                        painter ? "painter" : "zbuffer", w, h, th,
                        rows ? "AVX2" : "widest", diff);
        assert_int_equal(diff, 0);
        assert_int_equal(st.raster.pixels_shaded, st_ref.raster.pixels_shaded);
        assert_int_equal(st.raster.depth_tests, st_ref.raster.depth_tests);
        n++;
    }
    ut_image_free(ref);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return n;
}

static void test_wide_rows_identical(void **state)
{
    static const ut_mode modes[4] = { UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_UNLIT,
                                      UT_MODE_HIDDEN };
    static const int tess[2] = { 2, 12 };
    static const char fmt[] = "size %d %d\nbackground 0.1 0.2 0.3\n"
                              "camera from 0 1 4 at 0 0.1 0 up 0 1 0 angle 40\n"
                              "light directional -0.5 -1 -0.7 color 3 2 1\nrender tess %d\n"
                              "rotate x -90\ninclude scenes/teapot.bpt\n";
    const char *wide = ut__raster_wide();
    char text[512];
    int m, v, t, th, n_cases = 0;
    (void)state;
    print_message("wide rows: %s\n", wide ? wide : "none on this CPU or build: every render "
                  "takes the SSE2 rows");
    for (t = 0; t < 2; t++)
        for (m = 0; m < 4; m++)
            for (v = 0; v < 2; v++)
                for (th = 1; th <= 2; th++) {
                    if (modes[m] == UT_MODE_HIDDEN && v)
                        continue;        /* hidden lines need the Z-buffer */
                    snprintf(text, sizeof text, fmt, 150, 110, tess[t]);
                    n_cases += wide_rows_case(text, 150, 110, modes[m], v, th);
                }
    snprintf(text, sizeof text, fmt, 1024, 1024, 16);
    for (th = 1; th <= 2; th++)
        n_cases += wide_rows_case(text, 1024, 1024, UT_MODE_GOURAUD, false, th);
    print_message("%d renders compared with the SSE2 rows\n", n_cases);
    {
        /* the wide lanes round to nearest whatever the mode; under another mode (which the
         * scalar and SSE2 code follow) they stand down */
        bool nearest = ut__raster_wide() != NULL, upward;
        assert_int_equal(fesetround(FE_UPWARD), 0);
        upward = ut__raster_wide() != NULL;
        fesetround(FE_TONEAREST);
        print_message("wide rows: %s to nearest, %s rounding upward\n",
                      nearest ? "on" : "off", upward ? "on" : "off");
        assert_false(upward);
        assert_true((ut__raster_wide() != NULL) == nearest);
    }
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    {
        /* with denormals read as zero and flushed (MXCSR.DAZ, FTZ) the wide rows still give
         * the SSE2 rows' image: their inside test's top-left bias is a normal number
         * (edges.h); one thread, so that the whole render runs under this thread's mode */
        unsigned csr = _mm_getcsr();
        const char *daz;
        int n;
        _mm_setcsr(csr | 0x8040u);
        daz = ut__raster_wide();
        snprintf(text, sizeof text, fmt, 150, 110, tess[1]);
        n = wide_rows_case(text, 150, 110, UT_MODE_GOURAUD, false, 1);
        _mm_setcsr(csr);
        print_message("wide rows with denormals as zero: %s, %d renders compared\n",
                      daz ? daz : "off", n);
        assert_true((daz != NULL) == (wide != NULL));
    }
#endif
}

/* One-thread renders into RGBA8 draw each block of triangles as it is prepared
 * (ut__raster_imm_*); that gives the image the bands give, byte for byte, with the same
 * counters: every shading mode (textured Spot in Phong, Gouraud and unlit with its
 * trilinear texture; the teapot with perspective-correct colour and near-plane clipping)
 * and the Z-buffer, against the same render through the bands (ut__test_switch "immediate"). */
static void test_immediate_identical(void **state)
{
    static const ut_mode modes[4] = { UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
                                      UT_MODE_PHONG };
    static const char *const teapot =
        "size 120 90\ncamera from 0 0.4 1.2 at 0 0.4 0 up 0 1 0 angle 70\n"
        "light directional -0.5 -1 -0.7 color 3 2 1\nrender tess 10\n"
        "rotate x -90\ninclude scenes/teapot.bpt\n";
    int sc_i, m, persp, n_cases = 0;
    (void)state;
    for (sc_i = 0; sc_i < 2; sc_i++)
        for (m = 0; m < 4; m++)
            for (persp = 0; persp < 2; persp++) {
                ut_context *ctx;
                ut_scene *sc = NULL;
                ut_image *imm, *bands;
                ut_render_opts o = { 0 };
                ut_render_stats a, b;
                size_t diff;
                if (persp && modes[m] != UT_MODE_GOURAUD)
                    continue;
                if (sc_i == 1 && !ut_feature_available(UT_FEATURE_PNG)) {
                    if (m == 0)
                        print_message("SKIP: immediate drawing of the textured Spot: PNG "
                                      "support is off (libpng-dev)\n");
                    continue;
                }
                ctx = th_ctx();
                if (sc_i == 0)
                    assert_int_equal(th_load(ctx, "t.utah", teapot, &sc), UT_OK);
                else
                    assert_int_equal(ut_scene_load(ctx, "scenes/spot.utah", &sc), UT_OK);
                o.mode = modes[m];
                o.threads = 1;
                o.width = 128;
                o.height = 96;
                o.raster.perspective_color = persp != 0;
                imm = th_image(ctx, 128, 96, UT_PIXEL_FORMAT_RGBA8);
                bands = th_image(ctx, 128, 96, UT_PIXEL_FORMAT_RGBA8);
                assert_int_equal(ut_render(ctx, sc, &o, imm, &a), UT_OK);
                ut__test_switch(ctx, "immediate", false);
                assert_int_equal(ut_render(ctx, sc, &o, bands, &b), UT_OK);
                diff = pixels_differ(imm, bands);
                print_message("%s %s%s: %zu pixels differ, %zu shaded, %zu and %zu bytes "
                              "allocated\n", sc_i ? "spot" : "teapot", ut_mode_name(o.mode),
                              persp ? " perspective colour" : "", diff, a.raster.pixels_shaded,
                              a.bytes_allocated, b.bytes_allocated);
                assert_int_equal(diff, 0);
                assert_int_equal(a.raster.pixels_shaded, b.raster.pixels_shaded);
                assert_int_equal(a.raster.depth_tests, b.raster.depth_tests);
                assert_int_equal(a.raster.depth_passes, b.raster.depth_passes);
                assert_int_equal(a.raster.triangles_drawn, b.raster.triangles_drawn);
                assert_int_equal(a.raster.triangles_split, b.raster.triangles_split);
                assert_true(a.raster.pixels_shaded > 1000);
                /* the stats say what ran: one full-frame depth buffer, or the bands' */
                assert_true(a.plan.immediate);
                assert_false(b.plan.immediate);
                assert_int_equal(a.plan.zbuffer_bytes, 128 * 96 * sizeof(float));
                assert_int_equal(b.plan.zbuffer_bytes, 128 * 16 * sizeof(float));
                if (sc_i == 0)            /* the camera inside the teapot's rim: clipped */
                    assert_true(a.raster.triangles_split > 0 &&
                                a.raster.triangles_clipped_away > 0);
                n_cases++;
                ut_image_free(imm);
                ut_image_free(bands);
                ut_scene_free(sc);
                ut_context_destroy(ctx);
            }
    assert_int_equal(n_cases, ut_feature_available(UT_FEATURE_PNG) ? 10 : 5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gouraud_plane_equations),
        cmocka_unit_test(test_phong_per_pixel),
        cmocka_unit_test(test_perspective_correct),
        cmocka_unit_test(test_wire_and_hidden),
        cmocka_unit_test(test_supersampling),
        cmocka_unit_test(test_corner_cache_invisible),
        cmocka_unit_test(test_off_screen_dropped),
        cmocka_unit_test(test_rgba8_equals_float),
        cmocka_unit_test(test_wide_rows_identical),
        cmocka_unit_test(test_immediate_identical),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
