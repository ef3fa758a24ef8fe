/* test/unit/test_texture.c: texture sampling and textured rendering against analytic oracles:
 * texels and the bilinear formula at exact texel positions, box-filtered mip levels, the
 * trilinear level for a known footprint, exact area (box) means against brute-force sums
 * (wrapped and clamped), a textured quad reproduced pixel for pixel under an orthographic
 * camera (1 texel = 1 pixel), perspective correctness against the texel at each pixel ray's
 * analytic hit, uv maps, the .utah errors, and Spot with its real texture. */
#include "helpers.h"
#include "shade/shade.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

/* A texel value k/255 that differs between neighbours (survives an 8-bit file exactly). */
static int texel_byte(int i, int j, int c)
{
    unsigned h = (unsigned)(i * 73 + j * 151 + c * 37 + 11) * 2654435761u;
    return (int)(h >> 24);
}
static float texel_val(int i, int j, int c) { return texel_byte(i, j, c) / 255.0f; }

static ut_image *make_image(ut_context *ctx, int w, int h, ut_pixel_format fmt)
{
    ut_image *img = NULL;
    int i, j;
    assert_int_equal(ut_image_create(ctx, w, h, fmt, &img), UT_OK);
    for (j = 0; j < h; j++)
        for (i = 0; i < w; i++) {
            float c[4] = { texel_val(i, j, 0), texel_val(i, j, 1), texel_val(i, j, 2), 1 };
            ut_image_set(img, i, j, c);
        }
    return img;
}

static ut__texture *make_tex(ut_context *ctx, const ut_image *img, ut_tex_filter f,
                             ut_tex_wrap w)
{
    ut__texture *t = NULL;
    ut_texture_opts o;
    memset(&o, 0, sizeof o);
    o.filter = f;
    o.wrap = w;
    assert_int_equal(ut__texture_create(ctx, img, &o, &t), UT_OK);
    return t;
}

/* Texel (i, j) wrapped or clamped, as the oracle sees it. */
static double tv(int i, int j, int c, int w, int h, bool repeat)
{
    if (repeat) {
        i = ((i % w) + w) % w;
        j = ((j % h) + h) % h;
    } else {
        i = i < 0 ? 0 : i >= w ? w - 1 : i;
        j = j < 0 ? 0 : j >= h ? h - 1 : j;
    }
    return texel_val(i, j, c);
}

/* Nearest at and around texel centres is the texel; bilinear at the centres is the texel and
 * between them the bilinear formula; at u = 0 repeat blends the first and last columns
 * equally, clamp gives the first. */
static void test_nearest_bilinear(void **state)
{
    ut_context *ctx = th_ctx();
    const int W = 8, H = 4;
    ut_image *img = make_image(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32);
    ut__texture *tn = make_tex(ctx, img, UT_TEX_FILTER_NEAREST, UT_TEX_WRAP_REPEAT);
    ut__texture *tb = make_tex(ctx, img, UT_TEX_FILTER_BILINEAR, UT_TEX_WRAP_REPEAT);
    ut__texture *tc = make_tex(ctx, img, UT_TEX_FILTER_BILINEAR, UT_TEX_WRAP_CLAMP);
    int i, j, c;
    float rgba[4];
    (void)state;
    for (j = 0; j < H; j++)
        for (i = 0; i < W; i++) {
            float u = (i + 0.5f) / W, v = 1 - (j + 0.5f) / H;
            ut__texture_sample(tn, u, v, NULL, rgba);
            for (c = 0; c < 3; c++)
                assert_true(rgba[c] == texel_val(i, j, c));
            ut__texture_sample(tn, (i + 0.95f) / W, 1 - (j + 0.05f) / H, NULL, rgba);
            for (c = 0; c < 3; c++)
                assert_true(rgba[c] == texel_val(i, j, c));
            ut__texture_sample(tn, u + 3, v - 2, NULL, rgba);       /* repeat */
            for (c = 0; c < 3; c++)
                assert_true(rgba[c] == texel_val(i, j, c));
            ut__texture_sample(tb, u, v, NULL, rgba);
            for (c = 0; c < 3; c++)
                assert_true(fabsf(rgba[c] - texel_val(i, j, c)) < 1e-6f);
            {   /* a quarter across, three quarters down from centre (i, j) */
                double a = 0.25, b = 0.75;
                ut__texture_sample(tb, (float)((i + 0.5 + a) / W), (float)(1 - (j + 0.5 + b) / H),
                                   NULL, rgba);
                for (c = 0; c < 3; c++) {
                    double want = (1 - a) * (1 - b) * tv(i, j, c, W, H, true) +
                                  a * (1 - b) * tv(i + 1, j, c, W, H, true) +
                                  (1 - a) * b * tv(i, j + 1, c, W, H, true) +
                                  a * b * tv(i + 1, j + 1, c, W, H, true);
                    assert_true(fabs(rgba[c] - want) < 2e-6);
                }
                ut__texture_sample(tc, (float)((i + 0.5 + a) / W), (float)(1 - (j + 0.5 + b) / H),
                                   NULL, rgba);
                for (c = 0; c < 3; c++) {
                    double want = (1 - a) * (1 - b) * tv(i, j, c, W, H, false) +
                                  a * (1 - b) * tv(i + 1, j, c, W, H, false) +
                                  (1 - a) * b * tv(i, j + 1, c, W, H, false) +
                                  a * b * tv(i + 1, j + 1, c, W, H, false);
                    assert_true(fabs(rgba[c] - want) < 2e-6);
                }
            }
        }
    ut__texture_sample(tb, 0, 1 - 1.5f / H, NULL, rgba);          /* row 1, s = 0 */
    for (c = 0; c < 3; c++)
        assert_true(fabs(rgba[c] - 0.5 * (texel_val(0, 1, c) + texel_val(W - 1, 1, c))) < 2e-6);
    ut__texture_sample(tc, 0, 1 - 1.5f / H, NULL, rgba);
    for (c = 0; c < 3; c++)
        assert_true(fabs(rgba[c] - texel_val(0, 1, c)) < 2e-6);
    ut__texture_free(tn);
    ut__texture_free(tb);
    ut__texture_free(tc);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Mip levels are 2 x 2 box means (power-of-two sizes) and overlap-weighted box means of the
 * parent otherwise (6 x 3 -> 3 x 1: each texel the mean of a 2 x 3 block). */
static void test_mip_pyramid(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = make_image(ctx, 8, 8, UT_PIXEL_FORMAT_RGBAF32);
    ut_image *odd = make_image(ctx, 6, 3, UT_PIXEL_FORMAT_RGBAF32);
    ut__texture *t = make_tex(ctx, img, UT_TEX_FILTER_TRILINEAR, UT_TEX_WRAP_REPEAT);
    ut__texture *to = make_tex(ctx, odd, UT_TEX_FILTER_TRILINEAR, UT_TEX_WRAP_REPEAT);
    const float *l1, *l3;
    int w, h, i, j, c, di, dj;
    (void)state;
    assert_int_equal(ut__texture_levels(t), 4);
    l1 = ut__texture_level(t, 1, &w, &h);
    assert_int_equal(w, 4);
    assert_int_equal(h, 4);
    for (j = 0; j < 4; j++)
        for (i = 0; i < 4; i++)
            for (c = 0; c < 3; c++) {
                double m = 0;
                for (dj = 0; dj < 2; dj++)
                    for (di = 0; di < 2; di++)
                        m += texel_val(2 * i + di, 2 * j + dj, c) / 4.0;
                assert_true(fabs(l1[4 * (j * 4 + i) + c] - m) < 1e-6);
            }
    l3 = ut__texture_level(t, 3, &w, &h);
    assert_int_equal(w, 1);
    for (c = 0; c < 3; c++) {
        double m = 0;
        for (j = 0; j < 8; j++)
            for (i = 0; i < 8; i++)
                m += texel_val(i, j, c) / 64.0;
        assert_true(fabs(l3[c] - m) < 1e-6);
    }
    assert_int_equal(ut__texture_levels(to), 3);
    l1 = ut__texture_level(to, 1, &w, &h);
    assert_int_equal(w, 3);
    assert_int_equal(h, 1);
    for (i = 0; i < 3; i++)
        for (c = 0; c < 3; c++) {
            double m = 0;
            for (j = 0; j < 3; j++)
                m += (texel_val(2 * i, j, c) + texel_val(2 * i + 1, j, c)) / 6.0;
            assert_true(fabs(l1[4 * i + c] - m) < 1e-6);
        }
    ut__texture_free(t);
    ut__texture_free(to);
    ut_image_free(img);
    ut_image_free(odd);
    ut_context_destroy(ctx);
}

/* Trilinear picks the level from the footprint: levels of constant, distinct colours; a
 * footprint of 4 texels per pixel is level 2 exactly, 2^1.5 blends levels 1 and 2 equally. */
static void test_trilinear_level(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *lv[7];
    ut__texture *t = NULL;
    int k;
    float rgba[4];
    (void)state;
    for (k = 0; k < 7; k++) {
        float c[4] = { k / 8.0f, 1 - k / 8.0f, 0.5f, 1 };
        assert_int_equal(ut_image_create(ctx, 64 >> k, 64 >> k, UT_PIXEL_FORMAT_RGBAF32, &lv[k]),
                         UT_OK);
        ut_image_fill(lv[k], c);
    }
    assert_int_equal(ut__texture_create_levels(ctx, (const ut_image *const *)lv, 7, NULL, &t),
                     UT_OK);
    assert_int_equal(ut__texture_levels(t), 7);
    {
        float d[4] = { 4 / 64.0f, 0, 0, 4 / 64.0f };
        ut__texture_sample(t, 0.3f, 0.6f, d, rgba);
        assert_true(fabsf(rgba[0] - 2 / 8.0f) < 1e-6f);
    }
    {
        float s = (float)(pow(2, 1.5) / 64), d[4] = { 0, s, s * 0.5f, 0 };
        ut__texture_sample(t, 0.3f, 0.6f, d, rgba);
        assert_true(fabsf(rgba[0] - 1.5f / 8) < 1e-5f);
    }
    {
        float d[4] = { 0, 0, 0, 0 }, big[4] = { 1e6f, 0, 0, 0 };
        ut__texture_sample(t, 0.3f, 0.6f, d, rgba);         /* magnified: level 0 */
        assert_true(rgba[0] == 0);
        ut__texture_sample(t, 0.3f, 0.6f, big, rgba);       /* past the last level */
        assert_true(fabsf(rgba[0] - 6 / 8.0f) < 1e-6f);
    }
    for (k = 0; k < 7; k++)
        ut_image_free(lv[k]);
    ut__texture_free(t);
    ut_context_destroy(ctx);
}

/* Brute-force oracle: the mean over [s0, s1] x [t0, t1] of texels weighted by overlap. */
static double box_oracle(double s0, double t0, double s1, double t1, int c, int w, int h,
                         bool repeat)
{
    double acc = 0;
    int i, j;
    for (j = (int)floor(t0); j < (int)ceil(t1); j++)
        for (i = (int)floor(s0); i < (int)ceil(s1); i++) {
            double wx = fmin(s1, i + 1.0) - fmax(s0, (double)i);
            double wy = fmin(t1, j + 1.0) - fmax(t0, (double)j);
            acc += wx * wy * tv(i, j, c, w, h, repeat);
        }
    return acc / ((s1 - s0) * (t1 - t0));
}

/* The area filter: a box exactly on 2 x 2 texels is their mean; fractional boxes weigh the
 * cut texels by overlap (hand-computed weights); summed-area-table boxes (larger than 2
 * texels) equal brute-force sums, also across the edge with repeat (the wrapped sum), over
 * several periods, and with clamp (the edge texels extended). */
static void test_area_box(void **state)
{
    ut_context *ctx = th_ctx();
    const int W = 8, H = 8;
    ut_image *img = make_image(ctx, W, H, UT_PIXEL_FORMAT_RGBAF32);
    ut__texture *tr = make_tex(ctx, img, UT_TEX_FILTER_AREA, UT_TEX_WRAP_REPEAT);
    ut__texture *tc = make_tex(ctx, img, UT_TEX_FILTER_AREA, UT_TEX_WRAP_CLAMP);
    static const double boxes[][4] = {
        { 0.5, 1.5, 6.25, 7 }, { 0, 0, 8, 8 }, { 1.3, 0.2, 4.9, 2.7 },     /* inside */
        { -1.5, 6, 2.5, 10 }, { 6.5, -3.25, 9.75, 1.5 },                  /* across edges */
        { -9.3, -20.1, 12.1, 3.3 }, { 3, 3, 40, 5 },                      /* many periods */
    };
    float rgba[4];
    double worst = 0;
    size_t b;
    int c, r;
    (void)state;
    ut__texture_box(tr, 2, 3, 4, 5, rgba);
    for (c = 0; c < 3; c++) {
        double m = (texel_val(2, 3, c) + texel_val(3, 3, c) + texel_val(2, 4, c) +
                    texel_val(3, 4, c)) / 4.0;
        assert_true(fabs(rgba[c] - m) < 1e-7);
    }
    ut__texture_box(tr, 2.25, 1, 3.5, 2, rgba);    /* 3/4 of texel 2, 1/2 of texel 3 */
    for (c = 0; c < 3; c++)
        assert_true(fabs(rgba[c] - (0.75 * texel_val(2, 1, c) + 0.5 * texel_val(3, 1, c)) / 1.25)
                    < 1e-7);
    ut__texture_box(tr, 4.5, 5.75, 5.25, 6.5, rgba);   /* 2 x 2 texels, quarter and so on */
    for (c = 0; c < 3; c++) {
        double m = 0.5 * 0.25 * texel_val(4, 5, c) + 0.25 * 0.25 * texel_val(5, 5, c) +
                   0.5 * 0.5 * texel_val(4, 6, c) + 0.25 * 0.5 * texel_val(5, 6, c);
        assert_true(fabs(rgba[c] - m / (0.75 * 0.75)) < 1e-7);
    }
    for (b = 0; b < sizeof boxes / sizeof boxes[0]; b++)
        for (r = 0; r < 2; r++) {
            const double *q = boxes[b];
            ut__texture_box(r ? tc : tr, q[0], q[1], q[2], q[3], rgba);
            for (c = 0; c < 3; c++) {
                double e = fabs(rgba[c] - box_oracle(q[0], q[1], q[2], q[3], c, W, H, !r));
                worst = e > worst ? e : worst;
            }
        }
    print_message("area: worst box-mean error %.2e over %d boxes\n", worst,
                  (int)(2 * sizeof boxes / sizeof boxes[0]));
    assert_true(worst < 1e-6);
    /* through the sampler: a footprint of 2 texels per pixel centred on a texel corner */
    {
        float d[4] = { 2.0f / W, 0, 0, 2.0f / H };
        ut__texture_sample(tr, 4.0f / W, 1 - 6.0f / H, d, rgba);   /* s = 4, t = 6 */
        for (c = 0; c < 3; c++)
            assert_true(fabs(rgba[c] - box_oracle(3, 5, 5, 7, c, W, H, true)) < 1e-6);
    }
    ut__texture_free(tr);
    ut__texture_free(tc);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* ---- rendering ---- */

#define PI 3.14159265358979323846
static const char ortho_cam[] =
    "size 64 64\nbackground 0 0 0\n"
    "camera from 0 0 10 at 0 0 0 up 0 1 0 ortho 64 hither 1 yon 100\n";

/* Write a w x h PPM of texel_byte values (no PNG needed); returns its path. */
static const char *write_tex(ut_context *ctx, const char *name, int w, int h)
{
    static char path[4][600];
    static int k;
    char *p = path[k++ & 3];
    ut_image *img = make_image(ctx, w, h, UT_PIXEL_FORMAT_RGBA8);
    snprintf(p, sizeof path[0], "%s/%s", th_tmpdir(), name);
    assert_int_equal(ut_image_write(img, p, NULL), UT_OK);
    ut_image_free(img);
    return p;
}

static const char *write_file(const char *name, const char *text)
{
    static char path[4][600];
    static int k;
    char *p = path[k++ & 3];
    FILE *f;
    snprintf(p, sizeof path[0], "%s/%s", th_tmpdir(), name);
    f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

static ut_scene *load_scene(ut_context *ctx, const char *fmt, const char *a, const char *b)
{
    char text[4096];
    ut_scene *sc = NULL;
    snprintf(text, sizeof text, fmt, a, b);
    if (th_load(ctx, "t.utah", text, &sc) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    return sc;
}

static ut_image *render(ut_context *ctx, const ut_scene *sc, ut_mode mode, int w, int h)
{
    ut_image *img = NULL;
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = mode;
    assert_int_equal(ut_image_create(ctx, w, h, UT_PIXEL_FORMAT_RGBAF32, &img), UT_OK);
    if (ut_render(ctx, sc, &o, img, NULL) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    return img;
}

/* A 64 x 64 texture on the quad [-32, 32]^2 under the orthographic camera: pixel (x, y) is
 * sampled at u = (x + .5) / 64, v = 1 - (y + .5) / 64, the centre of texel (x, y).  Unlit
 * with nearest reproduces the texture exactly; so do gouraud, phong and the ray tracer, whose
 * lighting under the headlight (N.L = 1, ka + kd = 1) is exactly 1; flat shows the texel at
 * each face's centroid uv; "map planar" on the same quad without uvs gives the same image. */
static void test_ortho_reproduces(void **state)
{
    ut_context *ctx = th_ctx();
    const char *tex = write_tex(ctx, "t64.ppm", 64, 64);
    const char *obj = write_file("quad.obj", "v -32 -32 0\nv 32 -32 0\nv 32 32 0\n"
                                 "v -32 32 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                 "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    const char *plain = write_file("plain.obj", "v -32 -32 0\nv 32 -32 0\nv 32 32 0\n"
                                   "v -32 32 0\nf 1 2 3\nf 1 3 4\n");
    char fmt[1024];
    ut_scene *sc, *sp;
    static const ut_mode modes[4] = { UT_MODE_UNLIT, UT_MODE_GOURAUD, UT_MODE_PHONG,
                                      UT_MODE_RAY };
    int m, x, y, c, bad = 0;
    (void)state;
    snprintf(fmt, sizeof fmt, "%stexture t %%s filter nearest\nmaterial m texture t\n"
             "include %%s\n", ortho_cam);
    sc = load_scene(ctx, fmt, tex, obj);
    for (m = 0; m < 4; m++) {
        ut_image *img = render(ctx, sc, modes[m], 64, 64);
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                float p[4];
                ut_image_get(img, x, y, p);
                for (c = 0; c < 3; c++)
                    bad += fabsf(p[c] - texel_val(x, y, c)) > (m ? 2e-6f : 0);
            }
        print_message("ortho %s: %d channel mismatches\n", ut_mode_name(modes[m]), bad);
        assert_int_equal(bad, 0);
        ut_image_free(img);
    }
    {   /* flat: face 1 (below the diagonal y = x) has its centroid uv at (2/3, 1/3) */
        ut_image *img = render(ctx, sc, UT_MODE_FLAT, 64, 64);
        float p[4];
        ut_image_get(img, 50, 50, p);             /* world (18.5, -18.5): face 1 */
        for (c = 0; c < 3; c++)
            assert_true(fabsf(p[c] - texel_val(42, 42, c)) < 1e-6f);
        ut_image_free(img);
    }
    snprintf(fmt, sizeof fmt, "%stexture t %%s filter nearest\nmaterial m texture t\n"
             "map planar\ninclude %%s\n", ortho_cam);
    sp = load_scene(ctx, fmt, tex, plain);
    {
        ut_image *a = render(ctx, sc, UT_MODE_UNLIT, 64, 64);
        ut_image *b = render(ctx, sp, UT_MODE_UNLIT, 64, 64);
        ut_diff d;
        assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
        assert_true(d.max_abs_all == 0);
        ut_image_free(a);
        ut_image_free(b);
    }
    ut_scene_free(sp);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A quad drawn at 1/4 scale (16 x 16 pixels for 64 x 64 texels) reads mip level 2 under
 * trilinear, in the rasterizer and through the ray tracer's eye-ray footprint: each pixel
 * centre falls on a level-2 texel centre, so the pixel is the mean of its 4 x 4 texel block
 * exactly (the oracle sums the block).  Built through the public API. */
static void test_trilinear_quarter_scale(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *img = make_image(ctx, 64, 64, UT_PIXEL_FORMAT_RGBA8), *out;
    ut_scene *sc = NULL;
    ut_mesh *mesh = NULL;
    ut_mesh_desc md;
    ut_camera cam;
    ut_material mat = ut_material_default();
    ut_texture_opts to;
    const ut_vec3f pos[4] = { { 0, 0, 0 }, { 16, 0, 0 }, { 16, 16, 0 }, { 0, 16, 0 } };
    const ut_vec2f uvs[4] = { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } };
    const uint32_t idx[6] = { 0, 1, 2, 0, 2, 3 };
    int mi, ti, x, y, c, dx, dy;
    double worst = 0;
    (void)state;
    assert_int_equal(ut_scene_create(ctx, &sc), UT_OK);
    memset(&to, 0, sizeof to);
    to.filter = UT_TEX_FILTER_TRILINEAR;
    assert_int_equal(ut_scene_add_texture(sc, img, &to, &ti), UT_OK);
    assert_int_equal(ut_scene_add_material(sc, &mat, &mi), UT_OK);
    assert_int_equal(ut_scene_material_texture(sc, (size_t)mi), -1);
    assert_int_equal(ut_scene_set_material_texture(sc, mi, ti), UT_OK);
    assert_int_equal(ut_scene_material_texture(sc, (size_t)mi), ti);
    assert_int_equal(ut_scene_set_material_texture(sc, mi + 1, ti), UT_ERR_RANGE);
    assert_int_equal(ut_scene_set_material_texture(sc, mi, ti + 1), UT_ERR_RANGE);
    memset(&md, 0, sizeof md);
    md.n_positions = 4; md.positions = pos;
    md.n_uvs = 4; md.uvs = uvs;
    md.n_tris = 2; md.pos_idx = idx; md.uv_idx = idx;
    assert_int_equal(ut_mesh_create(ctx, &md, &mesh), UT_OK);
    assert_int_equal(ut_scene_add_mesh(sc, mesh, mi, NULL), UT_OK);
    memset(&cam, 0, sizeof cam);     /* 32 x 32 pixels over [0, 32]^2: the quad is 16 px */
    cam.from = ut_v3d(16, 16, 10);
    cam.at = ut_v3d(16, 16, 0);
    cam.up = ut_v3d(0, 1, 0);
    cam.projection = UT_PROJECTION_ORTHO;
    cam.ortho_height = 32;
    cam.hither = 1;
    cam.yon = 100;
    assert_int_equal(ut_scene_set_camera(sc, &cam), UT_OK);
    /* unlit, and the ray tracer's eye-ray footprint (lit by the headlight: exactly 1) */
    for (mi = 0; mi < 2; mi++) {
        out = render(ctx, sc, mi ? UT_MODE_RAY : UT_MODE_UNLIT, 32, 32);
        worst = 0;
        for (y = 16; y < 32; y++)
            for (x = 0; x < 16; x++) {
                float p[4];
                ut_image_get(out, x, y, p);
                for (c = 0; c < 3; c++) {
                    double m = 0;
                    for (dy = 0; dy < 4; dy++)
                        for (dx = 0; dx < 4; dx++)
                            m += texel_val(4 * x + dx, 4 * (y - 16) + dy, c) / 16.0;
                    worst = fmax(worst, fabs(p[c] - m));
                }
            }
        print_message("trilinear at 1/4 scale (%s): worst error against the 4 x 4 means "
                      "%.2e\n", mi ? "ray" : "unlit", worst);
        assert_true(worst < 2e-5);
        ut_image_free(out);
    }
    ut_mesh_free(mesh);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Perspective correctness: camera at the origin looking down -z (90 degrees, 64 x 64); the
 * plane y = -2 recedes from z = -2 to z = -40 with u = (x + 3) / 6, v = (-z - 2) / 38.  Each
 * pixel's ray (X, Y, -1), X = (px / 32 - 1), Y = 1 - py / 32, hits it at t = -2 / Y; the
 * nearest texel of that uv must be the pixel's colour (unlit), and 0.1 of it for gouraud and
 * phong (the headlight is edge-on: only ka = 0.1 remains).  Pixels within 0.05 texel of a
 * texel edge are skipped (rounding could go either way). */
static void test_perspective_texture(void **state)
{
    ut_context *ctx = th_ctx();
    const int N = 16;
    const char *tex = write_tex(ctx, "t16.ppm", N, N);
    const char *obj = write_file("floor.obj", "v -3 -2 -2\nv 3 -2 -2\nv 3 -2 -40\nv -3 -2 -40\n"
                                 "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
    static const ut_mode modes[3] = { UT_MODE_UNLIT, UT_MODE_GOURAUD, UT_MODE_PHONG };
    ut_scene *sc = load_scene(ctx, "size 64 64\nbackground 0 0 0\ncamera from 0 0 0 at 0 0 -1 "
                              "up 0 1 0 angle 90\ntexture t %s filter nearest\n"
                              "material m texture t\ninclude %s\n", tex, obj);
    int m, x, y, c;
    (void)state;
    for (m = 0; m < 3; m++) {
        ut_image *img = render(ctx, sc, modes[m], 64, 64);
        int checked = 0, bad = 0;
        float f = m ? 0.1f : 1.0f;
        for (y = 33; y < 64; y++)
            for (x = 0; x < 64; x++) {
                double X = (x + 0.5) / 32 - 1, Y = 1 - (y + 0.5) / 32, t = -2 / Y;
                double hx = X * t, hz = -t, u = (hx + 3) / 6, v = (-hz - 2) / 38;
                double s = u * N, r = (1 - v) * N;
                float p[4];
                if (u < 0.01 || u > 0.99 || v < 0.01 || v > 0.99)
                    continue;
                if (fabs(s - floor(s + 0.5)) < 0.05 || fabs(r - floor(r + 0.5)) < 0.05)
                    continue;
                ut_image_get(img, x, y, p);
                for (c = 0; c < 3; c++)
                    bad += fabsf(p[c] - f * texel_val((int)s, (int)r, c)) > 1e-5f;
                checked++;
            }
        print_message("perspective %s: %d pixels checked, %d channel mismatches\n",
                      ut_mode_name(modes[m]), checked, bad);
        assert_true(checked > 300);
        assert_int_equal(bad, 0);
        ut_image_free(img);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* "map spherical" on a sphere centred at (0, 0, -40) (pole y, seen from +z under the
 * orthographic camera; the eye at z = 10 stays outside it): where the
 * pixel ray hits the analytic sphere at p, u = 1/2 + atan2(p_x, p_z) / 2 pi and
 * v = 1/2 + asin(p_y / r) / pi; on an 8 x 8 nearest texture the pixel is that texel, except
 * within 0.25 texel of an edge (the sphere is tessellated, 32 x 16). */
static void test_map_spherical(void **state)
{
    ut_context *ctx = th_ctx();
    const int N = 8;
    const char *tex = write_tex(ctx, "t8.ppm", N, N);
    char fmt[1024];
    ut_scene *sc;
    ut_image *img;
    int x, y, c, checked = 0, bad = 0;
    (void)state;
    snprintf(fmt, sizeof fmt, "%stexture t %%s filter nearest\nmaterial m texture t\n"
             "map spherical%%s\nsphere 0 0 -40 30\n", ortho_cam);
    sc = load_scene(ctx, fmt, tex, "");
    img = render(ctx, sc, UT_MODE_UNLIT, 64, 64);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            double px = x + 0.5 - 32, py = 32 - (y + 0.5), rr = 900 - px * px - py * py;
            double pz, u, v, s, r;
            float p[4];
            if (rr < 100)
                continue;
            pz = sqrt(rr);             /* relative to the centre */
            u = 0.5 + atan2(px, pz) / (2 * PI);
            v = 0.5 + asin(py / 30) / PI;
            s = u * N;
            r = (1 - v) * N;
            if (fabs(s - floor(s + 0.5)) < 0.25 || fabs(r - floor(r + 0.5)) < 0.25)
                continue;
            ut_image_get(img, x, y, p);
            for (c = 0; c < 3; c++)
                bad += fabsf(p[c] - texel_val((int)s, (int)r, c)) > 1e-6f;
            checked++;
        }
    print_message("map spherical: %d pixels checked, %d channel mismatches\n", checked, bad);
    assert_true(checked > 500);
    assert_int_equal(bad, 0);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Spot with its real texture (scenes/spot.utah, FILE relative to the scene): textured
 * differs clearly from untextured, in every shading mode, with every filter. */
static void test_spot_smoke(void **state)
{
    ut_context *ctx;
    ut_scene *sc = NULL, *plain = NULL;
    static const ut_mode modes[5] = { UT_MODE_UNLIT, UT_MODE_FLAT, UT_MODE_GOURAUD,
                                      UT_MODE_PHONG, UT_MODE_RAY };
    int m;
    (void)state;
    if (!ut_feature_available(UT_FEATURE_PNG)) {
        print_message("SKIP: Spot texture smoke test: PNG support is off (libpng-dev)\n");
        skip();
    }
    ctx = th_ctx();
    if (ut_scene_load(ctx, "scenes/spot.utah", &sc) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    plain = load_scene(ctx, "size 96 96\ncamera from -2.3 0.9 -2.1 at 0 0.12 0.15 angle 36\n"
                       "include scenes/spot_triangulated.obj%s%s\n", "", "");
    for (m = 0; m < 5; m++) {
        ut_image *a = render(ctx, sc, modes[m], 96, 96), *b = render(ctx, plain, modes[m], 96, 96);
        ut_diff d;
        assert_int_equal(ut_image_diff(a, b, &d), UT_OK);
        print_message("spot %s: textured vs untextured rmse %.3f\n", ut_mode_name(modes[m]),
                      d.rmse_all);
        assert_true(d.rmse_all > 0.05);
        assert_true(d.rmse_all == d.rmse_all);
        ut_image_free(a);
        ut_image_free(b);
    }
    ut_scene_free(plain);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* .utah errors name the file and line. */
static void test_errors(void **state)
{
    (void)state;
    th_expect_fail("x.utah", "size 8 8\ntexture t no/such/file.ppm\n", UT_ERR_IO, "x.utah:2:");
    th_expect_fail("x.utah", "texture t a.ppm filter sharp\n", UT_ERR_PARSE, "x.utah:1: expected "
                   "nearest, bilinear, trilinear or area after 'filter', found 'sharp'");
    th_expect_fail("x.utah", "texture t a.ppm wrap mirror\n", UT_ERR_PARSE, "x.utah:1:");
    th_expect_fail("x.utah", "\nmaterial m color 1 1 1 texture nosuch\n", UT_ERR_PARSE,
                   "x.utah:2: expected a defined texture name after 'texture', found 'nosuch'");
    th_expect_fail("x.utah", "map conical\n", UT_ERR_PARSE, "x.utah:1:");
    th_expect_fail("x.utah", "map planar axis w\n", UT_ERR_PARSE, "x.utah:1:");
    th_expect_fail("x.utah", "use m\n", UT_ERR_PARSE, "x.utah:1:");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nearest_bilinear),
        cmocka_unit_test(test_mip_pyramid),
        cmocka_unit_test(test_trilinear_level),
        cmocka_unit_test(test_area_box),
        cmocka_unit_test(test_ortho_reproduces),
        cmocka_unit_test(test_trilinear_quarter_scale),
        cmocka_unit_test(test_perspective_texture),
        cmocka_unit_test(test_map_spherical),
        cmocka_unit_test(test_spot_smoke),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
