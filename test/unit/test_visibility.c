/* test/unit/test_visibility.c: painter's (Newell-Newell-Sancha) and BSP visibility against the
 * Z-buffer.  Oracle: the Z-buffer image of the same triangles; painter and BSP must match it
 * except on pixels adjacent to a polygon edge (the wire image, or the drawn pieces' edges, or
 * an analytic intersection line, dilated by 1 px), and the differing fraction stays below a
 * stated bound.  Also: split interpolants are unchanged (affine and perspective), coplanar
 * faces have a deterministic winner, random soups terminate with bounded splits. */
#include "helpers.h"
#include "raster/raster.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- images and edge masks ---- */

static ut_image *render8(ut_context *ctx, const ut_scene *sc, ut_render_opts o, int w, int h,
                         ut_render_stats *rs)
{
    ut_image *img = NULL;
    ut_status st;
    assert_int_equal(ut_image_create(ctx, w, h, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    o.width = w;
    o.height = h;
    st = ut_render(ctx, sc, &o, img, rs);
    if (st != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    return img;
}

/* 1 where the wire image differs from the background, dilated by one pixel (3 x 3). */
static uint8_t *wire_mask(ut_context *ctx, const ut_scene *sc, ut_render_opts o, int w, int h,
                          const uint8_t bg[3])
{
    ut_image *img;
    uint8_t *m = calloc((size_t)w * h, 1), *d = calloc((size_t)w * h, 1);
    const uint8_t *px;
    int x, y, i, j;
    assert_non_null(m);
    assert_non_null(d);
    o.mode = UT_MODE_WIRE;
    o.raster.visibility = UT_VISIBILITY_ZBUFFER;
    img = render8(ctx, sc, o, w, h, NULL);
    px = ut_image_cdata(img);
    for (i = 0; i < w * h; i++)
        m[i] = px[4 * i] != bg[0] || px[4 * i + 1] != bg[1] || px[4 * i + 2] != bg[2];
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            for (j = -1; j <= 1; j++)
                for (i = -1; i <= 1; i++)
                    if (x + i >= 0 && x + i < w && y + j >= 0 && y + j < h &&
                        m[(y + j) * w + x + i])
                        d[y * w + x] = 1;
    ut_image_free(img);
    free(m);
    return d;
}

typedef struct cmp { size_t differ, off_edge, total; } cmp;

static cmp compare8(const ut_image *ref, const ut_image *img, const uint8_t *mask)
{
    const uint8_t *a = ut_image_cdata(ref), *b = ut_image_cdata(img);
    int w = ut_image_width(ref), h = ut_image_height(ref), i;
    cmp c = { 0, 0, (size_t)w * h };
    for (i = 0; i < w * h; i++)
        if (memcmp(a + 4 * i, b + 4 * i, 3)) {
            c.differ++;
            if (!mask[i])
                c.off_edge++;
        }
    return c;
}

static const char *const vis_name[] = { "", "zbuffer", "painter", "bsp" };

/* Render sc with zbuffer, painter, bsp (heuristics 0 and 1); every differing pixel must lie
 * in mask and the differing fraction must stay below max_frac.  Returns painter's splits;
 * *bsp_splits gets heuristic 0's. */
static size_t check_scene(ut_context *ctx, const char *label, const ut_scene *sc,
                          ut_render_opts o, int w, int h, const uint8_t *mask, double max_frac,
                          size_t *bsp_splits)
{
    ut_render_stats rs;
    ut_image *ref, *img;
    size_t painter_splits = 0;
    int v, heur;
    o.raster.visibility = UT_VISIBILITY_ZBUFFER;
    ref = render8(ctx, sc, o, w, h, &rs);
    assert_true(rs.plan.zbuffer);
    {
        size_t i, on = 0;
        for (i = 0; i < (size_t)w * h; i++)
            on += mask[i];
        print_message("%s: the edge mask holds %.1f%% of the pixels\n", label,
                      100.0 * (double)on / ((double)w * h));
    }
    /* bsp: the screen-space tree with either root choice (heur 0, 1), the world-space tree
     * (heur 2) */
    for (v = UT_VISIBILITY_PAINTER; v <= UT_VISIBILITY_BSP; v++)
        for (heur = 0; heur <= (v == UT_VISIBILITY_BSP ? 2 : 0); heur++) {
            static const char *const bsp_name[3] = { " screen h0", " screen h1", " world" };
            cmp c;
            o.raster.visibility = (ut_visibility)v;
            o.raster.bsp_root = heur == 1 ? UT_BSP_ROOT_FEWEST_SPLITS : UT_BSP_ROOT_FIRST;
            o.raster.bsp_space = heur == 2 ? UT_BSP_SPACE_WORLD : UT_BSP_SPACE_SCREEN;
            img = render8(ctx, sc, o, w, h, &rs);
            c = compare8(ref, img, mask);
            print_message("%s %s%s: %lu of %lu pixels differ (%.4f%%), %lu off the edges; "
                          "%lu splits, %lu nodes\n",
                          label, vis_name[v], v == UT_VISIBILITY_BSP ? bsp_name[heur] : "",
                          (unsigned long)c.differ, (unsigned long)c.total,
                          100.0 * (double)c.differ / (double)c.total, (unsigned long)c.off_edge,
                          (unsigned long)rs.raster.order_splits,
                          (unsigned long)rs.raster.bsp_nodes);
            assert_false(rs.plan.zbuffer);
            assert_int_equal(rs.plan.zbuffer_bytes, 0);
            assert_int_equal(rs.raster.depth_tests, 0);
            assert_int_equal(c.off_edge, 0);
            assert_true((double)c.differ <= max_frac * (double)c.total);
            if (heur == 2) {        /* one world tree (built, or kept from an earlier view
                                       of the same scene), all of whose pieces were walked */
                assert_int_equal(rs.raster.bsp_world_builds + rs.raster.bsp_world_reused, 1);
                assert_true(rs.raster.bsp_pieces >= rs.raster.triangles_in);
            }
            if (v == UT_VISIBILITY_PAINTER)
                painter_splits = rs.raster.order_splits;
            else if (heur == 0 && bsp_splits)
                *bsp_splits = rs.raster.order_splits;
            ut_image_free(img);
        }
    ut_image_free(ref);
    return painter_splits;
}

/* (a) Two triangles piercing each other: red in the plane Z = 0, green in Z = 0.5 X + 0.3 Y.
 * They cross along 0.5 X + 0.3 Y = 0 in Z = 0, which the camera (on the z axis) sees as the
 * line 0.5 (x - 48) + 0.3 (48 - y) = 0 through the image centre.  Neither order is right, so
 * both methods must split; the visible boundary is that line, not a polygon edge. */
static void test_piercing(void **state)
{
    static const char text[] =
        "size 96 96\nbackground 0 0 0\n"
        "camera from 0 0 60 at 0 0 0 up 0 1 0 angle 60 hither 1 yon 1000\n"
        "material r color 1 0 0\nmaterial g color 0 1 0\n"
        "use r\ntriangle -25 -20 0 25 -20 0 0 25 0\n"
        "use g\ntriangle -28 -10 -17 28 -16 9.2 -4 26 5.8\n";
    static const uint8_t bg[3] = { 0, 0, 0 };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    uint8_t *mask;
    size_t ps, bs = 0;
    int x, y;
    (void)state;
    assert_int_equal(th_load(ctx, "a.utah", text, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    mask = wire_mask(ctx, sc, o, 96, 96, bg);
    for (y = 0; y < 96; y++)
        for (x = 0; x < 96; x++)
            if (fabs(0.5 * (x + 0.5 - 48) + 0.3 * (48 - (y + 0.5))) / sqrt(0.34) <= 1.5)
                mask[y * 96 + x] = 1;
    ps = check_scene(ctx, "piercing", sc, o, 96, 96, mask, 0.005, &bs);
    assert_true(ps > 0);
    assert_true(bs > 0);
    free(mask);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* (b) Three long quads, each over the next and under the previous (the classic cycle): stick
 * k runs along u_k = (-sin t_k, cos t_k), t_k = 120 k degrees, at distance 8 from the centre,
 * tilted in Z = 0.3 s along its own length s, so at each crossing one stick is 8.3 units
 * above the other.  No depth order exists: the painter must split (a cycle) and so must the
 * BSP.  The sticks do not intersect, so every visible boundary is a polygon edge. */
static void cycle_text(char *text, size_t size)
{
    int n, k;
    n = snprintf(text, size, "size 128 128\nbackground 0 0 0\n"
                 "camera from 0 0 90 at 0 0 0 up 0 1 0 angle 50 hither 1 yon 1000\n"
                 "material m0 color 1 0 0\nmaterial m1 color 0 1 0\nmaterial m2 color 0 0 1\n");
    for (k = 0; k < 3; k++) {
        double t = k * 2.0943951023931953, nx = cos(t), ny = sin(t), ux = -ny, uy = nx;
        double d = 8, L = 27, hw = 3, c[4][3];
        int i;
        for (i = 0; i < 4; i++) {
            double s = i < 2 ? -L : L, off = (i == 1 || i == 2) ? hw : -hw;
            c[i][0] = (d + off) * nx + s * ux;
            c[i][1] = (d + off) * ny + s * uy;
            c[i][2] = 0.3 * s;
        }
        n += snprintf(text + n, size - (size_t)n,
                      "use m%d\ntriangle %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n"
                      "triangle %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", k, c[0][0],
                      c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2],
                      c[0][0], c[0][1], c[0][2], c[2][0], c[2][1], c[2][2], c[3][0], c[3][1],
                      c[3][2]);
    }
    assert_true(n < (int)size);
}

static void test_cycle(void **state)
{
    static const uint8_t bg[3] = { 0, 0, 0 };
    char text[2048];
    int k;
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    uint8_t *mask;
    size_t ps, bs = 0;
    (void)state;
    cycle_text(text, sizeof text);
    assert_int_equal(th_load(ctx, "b.utah", text, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    mask = wire_mask(ctx, sc, o, 128, 128, bg);
    ps = check_scene(ctx, "cycle", sc, o, 128, 128, mask, 0.005, &bs);
    assert_true(ps > 0);
    assert_true(bs > 0);
    {
        /* every stick is seen above and below: each colour covers a fair area */
        ut_image *img;
        const uint8_t *p;
        int cnt[3] = { 0, 0, 0 }, i;
        o.raster.visibility = UT_VISIBILITY_PAINTER;
        img = render8(ctx, sc, o, 128, 128, NULL);
        p = ut_image_cdata(img);
        for (i = 0; i < 128 * 128; i++)
            for (k = 0; k < 3; k++)
                cnt[k] += p[4 * i + k] == 255;
        assert_true(cnt[0] > 500 && cnt[1] > 500 && cnt[2] > 500);
        ut_image_free(img);
    }
    free(mask);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* (b, seen around) The cycle from four cameras set on one scene through the API: from above
 * and from below (each stick's plane holds the origin with normal (-0.3 u_k, 1), so the two
 * eyes on the z axis are on opposite sides of every plane of the tree, the root's included)
 * and two oblique views.  Each image matches the Z-buffer's except next to polygon edges. */
static void test_world_views(void **state)
{
    static const uint8_t bg[3] = { 0, 0, 0 };
    static const double from[4][3] = {
        { 0, 0, 90 }, { 0, 0, -90 }, { 60, -40, 50 }, { -50, 30, -60 }
    };
    char text[2048], label[32];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    int v;
    (void)state;
    cycle_text(text, sizeof text);
    assert_int_equal(th_load(ctx, "b.utah", text, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_UNLIT;
    for (v = 0; v < 4; v++) {
        ut_camera cam;
        uint8_t *mask;
        memset(&cam, 0, sizeof cam);
        cam.from.x = from[v][0];
        cam.from.y = from[v][1];
        cam.from.z = from[v][2];
        cam.up.y = 1;
        cam.fov_deg = 50;
        cam.hither = 1;
        cam.yon = 1000;
        assert_int_equal(ut_scene_set_camera(sc, &cam), UT_OK);
        snprintf(label, sizeof label, "cycle view %d", v);
        mask = wire_mask(ctx, sc, o, 128, 128, bg);
        check_scene(ctx, label, sc, o, 128, 128, mask, 0.005, NULL);
        free(mask);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* (c) The sample scenes: the course cube (flat) and the teapot (flat and phong, whose
 * perspective-correct attributes go through the splits) at low resolution. */
static void test_sample_scenes(void **state)
{
    static const uint8_t sky[3] = { 20, 92, 192 };
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    uint8_t *mask;
    (void)state;
    memset(&o, 0, sizeof o);
    if (ut_scene_load(ctx, "scenes/cube.utah", &sc) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    mask = wire_mask(ctx, sc, o, 128, 128, sky);
    check_scene(ctx, "cube 128x128", sc, o, 128, 128, mask, 0.005, NULL);
    free(mask);
    ut_scene_free(sc);
    if (ut_scene_load(ctx, "scenes/demo.utah", &sc) != UT_OK)
        fail_msg("%s", ut_last_error(ctx));
    o.tess.n = 6;
    mask = wire_mask(ctx, sc, o, 160, 120, sky);
    check_scene(ctx, "teapot tess 6 160x120 flat", sc, o, 160, 120, mask, 0.01, NULL);
    o.mode = UT_MODE_PHONG;
    check_scene(ctx, "teapot tess 6 160x120 phong", sc, o, 160, 120, mask, 0.01, NULL);
    free(mask);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- direct tests of the order functions ---- */

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

static float frand(uint32_t *s, float lo, float hi)
{
    return lo + (hi - lo) * (float)(lcg(s) & 0xffff) / 65535.0f;
}

static void draw(ut_context *ctx, const ut__rtri *t, size_t n, const ut__rline *l, size_t nl,
                 bool depth, int w, int h, float *out)
{
    ut__raster_desc d;
    ut__raster_counts rc;
    memset(&d, 0, sizeof d);
    d.w = w;
    d.h = h;
    d.ss = 1;
    d.depth_test = depth;
    d.threads = 1;
    assert_int_equal(ut__raster_draw(ctx, &d, t, n, l, nl, out, &rc), UT_OK);
}

/* The pieces' edges as lines drawn into a mask (any line pixel), dilated by 1. */
static uint8_t *piece_mask(ut_context *ctx, const ut__rtri *t, size_t n, int w, int h)
{
    ut__rline *l = calloc(3 * n + 1, sizeof *l);
    float *img = calloc((size_t)w * h * 4, sizeof *img);
    uint8_t *m = calloc((size_t)w * h, 1);
    size_t i;
    int k, x, y, a, b;
    assert_non_null(l);
    assert_non_null(img);
    assert_non_null(m);
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++) {
            ut__rline *e = &l[3 * i + k];
            const ut__rvert *p = &t[i].v[k], *q = &t[i].v[(k + 1) % 3];
            e->x[0] = p->x; e->y[0] = p->y; e->x[1] = q->x; e->y[1] = q->y;
            e->rgba[0] = e->rgba[3] = 1;
        }
    draw(ctx, NULL, 0, l, 3 * n, false, w, h, img);
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            for (b = -1; b <= 1; b++)
                for (a = -1; a <= 1; a++)
                    if (x + a >= 0 && x + a < w && y + b >= 0 && y + b < h &&
                        img[4 * ((size_t)(y + b) * w + x + a)] > 0)
                        m[y * w + x] = 1;
    free(l);
    free(img);
    return m;
}

/* 300 random triangles (sizes up to 40 px, depths in [0.1, 0.9], random tilts) in 128 x 128:
 * both orders terminate within the split bound without falling back, and their images match
 * the Z-buffer's except next to the edges of the drawn pieces. */
static void test_random_soup(void **state)
{
    enum { N = 300, S = 128 };
    ut_context *ctx = th_ctx();
    ut__rtri *in = calloc(N, sizeof *in);
    float *zb = calloc(S * S * 4, sizeof(float)), *pa = calloc(S * S * 4, sizeof(float));
    uint32_t seed;
    int round, i, k, m;
    (void)state;
    assert_non_null(in);
    assert_non_null(zb);
    assert_non_null(pa);
    for (round = 0; round < 3; round++) {
        seed = 12345u + 977u * (uint32_t)round;
        for (i = 0; i < N; i++) {
            float cx = frand(&seed, -10, S + 10), cy = frand(&seed, -10, S + 10);
            float cz = frand(&seed, 0.2f, 0.8f), r = frand(&seed, 3, 40);
            for (k = 0; k < 3; k++) {
                in[i].v[k].x = cx + frand(&seed, -r, r);
                in[i].v[k].y = cy + frand(&seed, -r, r);
                in[i].v[k].z = cz + frand(&seed, -0.1f, 0.1f);
                in[i].v[k].inv_w = 1;
            }
            for (k = 0; k < 3; k++)
                in[i].rgba[k] = (float)(lcg(&seed) & 255) / 255.0f;
            in[i].rgba[3] = 1;
            in[i].prim = (uint32_t)i;
        }
        draw(ctx, in, N, NULL, 0, true, S, S, zb);
        for (m = 0; m < 3; m++) {
            ut__rtri *out = NULL;
            size_t n_out = 0, differ = 0, off = 0;
            ut__order_stats os;
            uint8_t *mask;
            ut_status st = m == 0 ? ut__order_painter(ctx, in, N, UT__INTERP_AFFINE, 0, &out,
                                                      &n_out, &os)
                                  : ut__order_bsp(ctx, in, N, UT__INTERP_AFFINE, 0, m - 1, &out,
                                                  &n_out, &os);
            assert_int_equal(st, UT_OK);
            assert_true(os.splits <= 16 * N + 1024);
            assert_int_equal(os.warnings, 0);
            assert_int_equal(os.polygons_out, n_out);
            assert_true(n_out >= N - os.dropped);
            draw(ctx, out, n_out, NULL, 0, false, S, S, pa);
            mask = piece_mask(ctx, out, n_out, S, S);
            for (i = 0; i < S * S; i++)
                if (memcmp(&zb[4 * i], &pa[4 * i], 3 * sizeof(float))) {
                    differ++;
                    off += !mask[i];
                }
            print_message("soup %d %s: %lu splits, %lu tests, %lu nodes, depth %lu, %lu out; "
                          "%lu pixels differ (%.3f%%), %lu off the edges\n", round,
                          m == 0 ? "painter" : m == 1 ? "bsp h0" : "bsp h1",
                          (unsigned long)os.splits, (unsigned long)os.tests,
                          (unsigned long)os.nodes, (unsigned long)os.depth,
                          (unsigned long)n_out, (unsigned long)differ, 100.0 * differ / (S * S),
                          (unsigned long)off);
            assert_int_equal(off, 0);
            assert_true(differ <= S * S / 50);
            free(mask);
            ut__free(ctx, out);
        }
    }
    free(in);
    free(zb);
    free(pa);
    ut_context_destroy(ctx);
}

/* Splitting keeps every interpolant: the pieces of a triangle with varying 1/w and three
 * attributes, cut by a piercing triangle's plane, shade each pixel as the whole triangle
 * does (attributes as colour), for affine and perspective interpolation. */
static void attr_shade(const void *user, const ut__rtri *t, const float *a, const float *dx,
                       const float *dy, float rgba[4])
{
    (void)user; (void)t; (void)dx; (void)dy;
    rgba[0] = a[0]; rgba[1] = a[1]; rgba[2] = a[2]; rgba[3] = 1;
}

static void test_split_interpolants(void **state)
{
    enum { S = 64 };
    ut_context *ctx = th_ctx();
    ut__rtri t[2], *out = NULL, pieces[16];
    float *whole = calloc(S * S * 4, sizeof(float)), *cut = calloc(S * S * 4, sizeof(float));
    static const float P[3][4] = { { 4, 6, 0.2f, 1.0f }, { 60, 10, 0.6f, 0.25f },
                                   { 20, 58, 0.8f, 0.1f } };
    int interp, i, k;
    (void)state;
    assert_non_null(whole);
    assert_non_null(cut);
    for (interp = 0; interp < 2; interp++) {
        ut__raster_desc d;
        ut__raster_counts rc;
        ut__order_stats os;
        size_t n_out = 0, np = 0, j;
        double worst = 0;
        memset(t, 0, sizeof t);
        for (k = 0; k < 3; k++) {
            t[0].v[k].x = P[k][0];
            t[0].v[k].y = P[k][1];
            t[0].v[k].z = P[k][2];
            t[0].v[k].inv_w = P[k][3];
            t[0].v[k].a[0] = (float)k == 0;
            t[0].v[k].a[1] = (float)k == 1;
            t[0].v[k].a[2] = 0.25f + 0.25f * (float)k;
        }
        /* a flat triangle at depth 0.5 across it: cuts it along its z = 0.5 line */
        t[1].v[0].x = 0; t[1].v[0].y = 0;
        t[1].v[1].x = 64; t[1].v[1].y = 0;
        t[1].v[2].x = 32; t[1].v[2].y = 64;
        for (k = 0; k < 3; k++) {
            t[1].v[k].z = 0.5f;
            t[1].v[k].inv_w = 0.5f;
        }
        t[1].prim = 1;
        assert_int_equal(ut__order_painter(ctx, t, 2, (ut__interp)interp, 3, &out, &n_out, &os),
                         UT_OK);
        assert_true(os.splits >= 1);
        for (j = 0; j < n_out; j++)
            if (out[j].prim == 0 && np < 16)
                pieces[np++] = out[j];
        assert_true(np >= 2);
        memset(&d, 0, sizeof d);
        d.w = S; d.h = S; d.ss = 1; d.n_attr = 3; d.interp = (ut__interp)interp;
        d.shade = attr_shade; d.threads = 1;
        d.background[0] = -1;
        assert_int_equal(ut__raster_draw(ctx, &d, t, 1, NULL, 0, whole, &rc), UT_OK);
        assert_int_equal(ut__raster_draw(ctx, &d, pieces, np, NULL, 0, cut, &rc), UT_OK);
        for (i = 0; i < S * S; i++)
            if (whole[4 * i] >= 0 && cut[4 * i] >= 0)
                for (k = 0; k < 3; k++) {
                    double e = fabs(whole[4 * i + k] - cut[4 * i + k]);
                    worst = e > worst ? e : worst;
                }
        print_message("%s: %lu pieces, worst attribute error %.2e\n",
                      interp ? "perspective" : "affine", (unsigned long)np, worst);
        assert_true(worst < 1e-5);
        ut__free(ctx, out);
    }
    free(whole);
    free(cut);
    ut_context_destroy(ctx);
}

/* Hard case: coplanar overlapping faces, tilted and seen in perspective (so their depths
 * differ by rounding pixel to pixel).  Painter and BSP: the lowest-numbered face is drawn
 * last and wins every pixel of the overlap (as the Z-buffer's "less" keeps the first of
 * exactly equal depths), in either scene order.  Oracle: the first face's pixels are exactly
 * those it covers when rendered alone (same vertices, same coverage rule). */
static int count_lit(const ut_image *img, int channel)
{
    const uint8_t *p = ut_image_cdata(img);
    int i, n = 0;
    for (i = 0; i < 64 * 64; i++)
        n += channel < 0 ? (p[4 * i] | p[4 * i + 1] | p[4 * i + 2]) != 0
                         : p[4 * i + channel] == 255;
    return n;
}

static void test_coplanar_winner(void **state)
{
    static const char *const mat[2] = { "r", "g" };
    static const double A[3][2] = { { -18, -15 }, { 17, -12 }, { -2, 19 } };
    static const double B[3][2] = { { -14, 16 }, { 16, 15 }, { 3, -18 } };
    static const char cam[] = "size 64 64\nbackground 0 0 0\n"
                              "camera from 0 0 40 at 0 0 0 up 0 1 0 angle 60 hither 1 yon 1000\n"
                              "material r color 1 0 0\nmaterial g color 0 1 0\n";
    char text[1024], tri[2][160];
    int first, v, k;
    (void)state;
    for (k = 0; k < 2; k++) {
        const double (*T)[2] = k ? B : A;
        /* both in the plane Z = 0.25 X + 0.125 Y, exactly (the corners are exact in float,
         * so the world-space tree sees one plane too) */
        snprintf(tri[k], sizeof tri[k], "triangle %g %g %g %g %g %g %g %g %g", T[0][0], T[0][1],
                 0.25 * T[0][0] + 0.125 * T[0][1], T[1][0], T[1][1],
                 0.25 * T[1][0] + 0.125 * T[1][1], T[2][0], T[2][1],
                 0.25 * T[2][0] + 0.125 * T[2][1]);
    }
    for (first = 0; first < 2; first++) {
        ut_context *ctx = th_ctx();
        ut_scene *sc = NULL;
        ut_image *img;
        ut_render_opts o = { .mode = UT_MODE_UNLIT };
        int alone, both;
        /* first alone, then both with the Z-buffer (their union) */
        snprintf(text, sizeof text, "%suse r\n%s\n", cam, tri[first]);
        assert_int_equal(th_load(ctx, "c.utah", text, &sc), UT_OK);
        img = render8(ctx, sc, o, 64, 64, NULL);
        alone = count_lit(img, -1);
        ut_image_free(img);
        ut_scene_free(sc);
        snprintf(text, sizeof text, "%suse %s\n%s\nuse %s\n%s\n", cam, mat[0], tri[first],
                 mat[1], tri[!first]);
        assert_int_equal(th_load(ctx, "c.utah", text, &sc), UT_OK);
        img = render8(ctx, sc, o, 64, 64, NULL);
        both = count_lit(img, -1);
        ut_image_free(img);
        for (v = UT_VISIBILITY_ZBUFFER; v <= UT_VISIBILITY_BSP + 1; v++) {
            int red, green;     /* BSP + 1: the world-space tree */
            o.raster.visibility = (ut_visibility)(v > UT_VISIBILITY_BSP ? UT_VISIBILITY_BSP : v);
            o.raster.bsp_space = v > UT_VISIBILITY_BSP ? UT_BSP_SPACE_WORLD
                                                       : UT_BSP_SPACE_SCREEN;
            img = render8(ctx, sc, o, 64, 64, NULL);
            red = count_lit(img, 0);
            green = count_lit(img, 1);
            print_message("coplanar, %s first, %s: first face alone %d px, union %d px; "
                          "red (first) %d, green %d\n", first ? "B" : "A",
                          v > UT_VISIBILITY_BSP ? "bsp world" : vis_name[v], alone, both, red,
                          green);
            assert_int_equal(red + green, both);
            if (v != UT_VISIBILITY_ZBUFFER)     /* the Z-buffer's winner is rounding noise */
                assert_int_equal(red, alone);
            ut_image_free(img);
        }
        ut_scene_free(sc);
        ut_context_destroy(ctx);
    }
}

/* Degenerate input: zero-area, edge-on and NaN triangles are dropped; no input is fine. */
static void test_degenerate(void **state)
{
    ut_context *ctx = th_ctx();
    ut__rtri t[4], *out = (ut__rtri *)1;
    ut__order_stats os;
    size_t n = 7;
    int m, k;
    (void)state;
    memset(t, 0, sizeof t);
    for (k = 0; k < 3; k++) {
        t[0].v[k].x = (float)k; t[0].v[k].y = (float)k;     /* collinear */
        t[1].v[k].x = 5; t[1].v[k].y = 5; t[1].v[k].z = (float)k;   /* a point in x, y */
        t[2].v[k].x = k == 1 ? NAN : (float)(10 * k); t[2].v[k].y = (float)(k == 2) * 9;
        t[3].v[k].x = (float)(k == 1) * 20; t[3].v[k].y = (float)(k == 2) * 20;
        t[3].v[k].z = 0.5f;
    }
    for (m = 0; m < 3; m++) {
        ut_status st = m == 0 ? ut__order_painter(ctx, t, 4, UT__INTERP_AFFINE, 0, &out, &n, &os)
                              : ut__order_bsp(ctx, t, 4, UT__INTERP_AFFINE, 0, m - 1, &out, &n,
                                              &os);
        assert_int_equal(st, UT_OK);
        assert_int_equal(n, 1);
        assert_int_equal(os.dropped, 3);
        assert_true(out[0].v[1].x == 20);
        ut__free(ctx, out);
        st = m == 0 ? ut__order_painter(ctx, NULL, 0, UT__INTERP_AFFINE, 0, &out, &n, NULL)
                    : ut__order_bsp(ctx, NULL, 0, UT__INTERP_AFFINE, 0, m - 1, &out, &n, NULL);
        assert_int_equal(st, UT_OK);
        assert_int_equal(n, 0);
        ut__free(ctx, out);
    }
    assert_int_equal(ut__order_bsp(ctx, t, 4, UT__INTERP_AFFINE, 0, 2, &out, &n, &os),
                     UT_ERR_RANGE);
    assert_null(out);
    ut_context_destroy(ctx);
}

/* Every allocation is checked: with the k-th allocation failing, for every k until the call
 * succeeds, the order functions give UT_ERR_NOMEM, hand back nothing, and leak nothing (the
 * sanitizer build checks leaks). */
typedef struct failing { long left; } failing;

static void *f_alloc(size_t n, void *user)
{
    failing *f = user;
    if (f->left >= 0 && f->left-- == 0)
        return NULL;
    return malloc(n);
}

static void *f_realloc(void *p, size_t n, void *user)
{
    failing *f = user;
    if (f->left >= 0 && f->left-- == 0)
        return NULL;
    return realloc(p, n);
}

static void f_free(void *p, void *user)
{
    (void)user;
    free(p);
}

static void test_alloc_failure(void **state)
{
    enum { N = 60 };
    ut__rtri in[N];
    uint32_t seed = 99;
    int i, k, m;
    (void)state;
    memset(in, 0, sizeof in);
    for (i = 0; i < N; i++) {
        float cx = frand(&seed, 0, 64), cy = frand(&seed, 0, 64), cz = frand(&seed, 0.2f, 0.8f);
        for (k = 0; k < 3; k++) {
            in[i].v[k].x = cx + frand(&seed, -20, 20);
            in[i].v[k].y = cy + frand(&seed, -20, 20);
            in[i].v[k].z = cz + frand(&seed, -0.2f, 0.2f);
            in[i].v[k].inv_w = 1;
        }
    }
    for (m = 0; m < 3; m++) {
        long fail_at;
        for (fail_at = 0;; fail_at++) {
            failing f = { -1 };
            ut_context_desc d;
            ut_context *ctx = NULL;
            ut__rtri *out = (ut__rtri *)1;
            size_t n_out = 5;
            ut_status st;
            memset(&d, 0, sizeof d);
            d.threads = 1;
            d.allocator.alloc_fn = f_alloc;
            d.allocator.realloc_fn = f_realloc;
            d.allocator.free_fn = f_free;
            d.allocator.user = &f;
            assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
            f.left = fail_at;
            st = m == 0 ? ut__order_painter(ctx, in, N, UT__INTERP_AFFINE, 0, &out, &n_out, NULL)
                        : ut__order_bsp(ctx, in, N, UT__INTERP_AFFINE, 0, m - 1, &out, &n_out,
                                        NULL);
            f.left = -1;
            if (st == UT_OK) {
                assert_true(n_out > 0);
                ut__free(ctx, out);
                ut_context_destroy(ctx);
                break;
            }
            assert_int_equal(st, UT_ERR_NOMEM);
            assert_null(out);
            assert_int_equal(n_out, 0);
            ut_context_destroy(ctx);
        }
        print_message("%s: succeeded once %ld allocations were allowed\n",
                      m == 0 ? "painter" : m == 1 ? "bsp h0" : "bsp h1", fail_at);
        assert_true(fail_at > 3);
    }
    {   /* a world-space BSP render of the cycle: out of memory or the image, nothing leaked */
        char text[2048];
        long fail_at;
        ut_render_opts o = { .mode = UT_MODE_UNLIT, .width = 32, .height = 32, .threads = 1 };
        o.raster.visibility = UT_VISIBILITY_BSP;
        o.raster.bsp_space = UT_BSP_SPACE_WORLD;
        cycle_text(text, sizeof text);
        for (fail_at = 0;; fail_at++) {
            failing f = { -1 };
            ut_context_desc d;
            ut_context *ctx = NULL;
            ut_scene *sc = NULL;
            ut_image *img = NULL;
            ut_status st;
            memset(&d, 0, sizeof d);
            d.threads = 1;
            d.allocator.alloc_fn = f_alloc;
            d.allocator.realloc_fn = f_realloc;
            d.allocator.free_fn = f_free;
            d.allocator.user = &f;
            assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
            assert_int_equal(th_load(ctx, "b.utah", text, &sc), UT_OK);
            assert_int_equal(ut_image_create(ctx, 32, 32, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
            f.left = fail_at;
            st = ut_render(ctx, sc, &o, img, NULL);
            f.left = -1;
            ut_image_free(img);
            ut_scene_free(sc);
            ut_context_destroy(ctx);
            if (st == UT_OK)
                break;
            assert_int_equal(st, UT_ERR_NOMEM);
        }
        print_message("bsp world render: succeeded once %ld allocations were allowed\n", fail_at);
        assert_true(fail_at > 3);
    }
}

/* Options: raster.bsp_root is range-checked, .utah "render bsp-heuristic N" sets it (0..1),
 * hidden lines need the Z-buffer. */
static void test_options(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *img = NULL;
    (void)state;
    assert_int_equal(ut_render_opts_resolve(ctx, NULL, &(ut_render_opts){ .raster.bsp_root = 3 },
                                            &o), UT_ERR_RANGE);
    assert_non_null(strstr(ut_last_error(ctx), "raster.bsp_root"));
    assert_int_equal(th_load(ctx, "o.utah", "render visibility bsp\nrender bsp-heuristic 1\n"
                             "triangle 0 0 0 1 0 0 0 1 0\n", &sc), UT_OK);
    assert_int_equal(ut_render_opts_resolve(ctx, sc, NULL, &o), UT_OK);
    assert_int_equal(o.raster.bsp_root, UT_BSP_ROOT_FEWEST_SPLITS);
    assert_int_equal(o.raster.visibility, UT_VISIBILITY_BSP);
    assert_int_equal(ut_image_create(ctx, 16, 16, UT_PIXEL_FORMAT_RGBA8, &img), UT_OK);
    assert_int_equal(ut_render(ctx, sc, NULL, img, NULL), UT_OK);
    assert_int_equal(ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_HIDDEN }, img, NULL),
                     UT_ERR_UNSUPPORTED);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    th_expect_fail("o.utah", "render bsp-heuristic 2\n", UT_ERR_RANGE, "o.utah:1:");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_piercing),
        cmocka_unit_test(test_cycle),
        cmocka_unit_test(test_world_views),
        cmocka_unit_test(test_sample_scenes),
        cmocka_unit_test(test_random_soup),
        cmocka_unit_test(test_split_interpolants),
        cmocka_unit_test(test_coplanar_winner),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_alloc_failure),
        cmocka_unit_test(test_options),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
