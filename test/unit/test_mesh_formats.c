/* test/unit/test_mesh_formats.c: the PLY, STL and OFF readers.  The same pyramid written in
 * every form (PLY ASCII, binary little- and big-endian, with unknown elements and properties;
 * STL ASCII and binary, a binary header that starts "solid"; OFF and COFF) must give the same
 * positions and faces, colours scaled from their integer types and averaged per face, and
 * bad input must fail with the place (FILE:LINE, or FILE: byte N in a binary body).  The
 * Stanford bunny (PLY) loads whole from ../shared.  A Sense8 NFF file is told apart.  ASCII
 * faces read a line at a time load as the general path reads them, at the end of a file too. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const float pyr_v[5][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
                                   { 0.5f, 0.5f, 1 } };
static const int pyr_quad[4] = { 0, 3, 2, 1 };
static const int pyr_tri[4][3] = { { 0, 1, 4 }, { 1, 2, 4 }, { 2, 3, 4 }, { 3, 0, 4 } };
static const unsigned char pyr_rgb[5][3] = { { 255, 0, 0 }, { 0, 255, 0 }, { 0, 0, 255 },
                                             { 255, 255, 0 }, { 255, 255, 255 } };

/* A growing byte buffer. */
typedef struct buf { unsigned char d[4096]; size_t n; } buf;
static void put(buf *b, const void *p, size_t n)
{
    assert_true(b->n + n <= sizeof b->d);
    memcpy(b->d + b->n, p, n);
    b->n += n;
}
static void puts_(buf *b, const char *s) { put(b, s, strlen(s)); }
static void put_be(buf *b, const void *p, size_t n, bool be)
{
    unsigned char t[8];
    size_t i;
    for (i = 0; i < n; i++)
        t[i] = ((const unsigned char *)p)[be ? n - 1 - i : i];
    put(b, t, n);
}

static const char ply_head[] =
    "ply\nformat %s 1.0\ncomment a pyramid\nobj_info by hand\nelement vertex 5\n"
    "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
    "property uchar green\nproperty uchar blue\nproperty double confidence\n"
    "element face 5\nproperty list uchar int vertex_indices\nproperty short flags\n"
    "element edge 1\nproperty int vertex1\nproperty list ushort uint extra\nend_header\n";

static void ply_pyramid(buf *b, int format)        /* 0 ascii, 1 le, 2 be */
{
    char h[1024];
    int i, k;
    bool be = format == 2;
    b->n = 0;
    snprintf(h, sizeof h, ply_head, format == 0 ? "ascii" : be ? "binary_big_endian"
                                                                : "binary_little_endian");
    puts_(b, h);
    for (i = 0; i < 5; i++) {
        double conf = 0.25;
        if (format == 0) {
            snprintf(h, sizeof h, "%g %g %g %d %d %d %g\n", pyr_v[i][0], pyr_v[i][1], pyr_v[i][2],
                     pyr_rgb[i][0], pyr_rgb[i][1], pyr_rgb[i][2], conf);
            puts_(b, h);
            continue;
        }
        for (k = 0; k < 3; k++)
            put_be(b, &pyr_v[i][k], 4, be);
        put(b, pyr_rgb[i], 3);
        put_be(b, &conf, 8, be);
    }
    for (i = 0; i < 5; i++) {
        int n = i == 0 ? 4 : 3;
        const int *f = i == 0 ? pyr_quad : pyr_tri[i - 1];
        short flags = -7;
        unsigned char cn = (unsigned char)n;
        if (format == 0) {
            snprintf(h, sizeof h, "%d", n);
            puts_(b, h);
            for (k = 0; k < n; k++) {
                snprintf(h, sizeof h, " %d", f[k]);
                puts_(b, h);
            }
            puts_(b, " -7\n");
            continue;
        }
        put(b, &cn, 1);
        for (k = 0; k < n; k++)
            put_be(b, &f[k], 4, be);
        put_be(b, &flags, 2, be);
    }
    if (format == 0) {
        puts_(b, "3 2 7 9\n");
    } else {
        int v1 = 3;
        unsigned short cnt = 1;
        unsigned int x = 9;
        put_be(b, &v1, 4, be);
        put_be(b, &cnt, 2, be);
        put_be(b, &x, 4, be);
    }
}

static ut_scene *load_buf(ut_context *ctx, const char *name, const buf *b)
{
    ut_scene *sc = NULL;
    ut_status st = ut_scene_load_memory(ctx, name, (const char *)b->d, b->n, &sc);
    if (st != UT_OK)
        fail_msg("%s: %s", name, ut_last_error(ctx));
    return sc;
}

/* The pyramid's 6 triangles cover the 5 positions; with shared vertices, positions match. */
static void check_pyramid(const ut_mesh *m, bool shared)
{
    size_t i;
    int k;
    assert_int_equal(m->n_tris, 6);
    assert_int_equal(m->n_positions, shared ? 5 : 18);
    for (i = 0; i < (shared ? 5u : 0u); i++)
        assert_true(th_v3_eq(m->positions[i], pyr_v[i][0], pyr_v[i][1], pyr_v[i][2]));
    /* every side triangle of the file appears with its winding (a rotation of it) */
    for (k = 0; k < 4; k++) {
        bool found = false;
        for (i = 0; i < m->n_tris && !found; i++) {
            int r;
            for (r = 0; r < 3 && !found; r++) {
                int j, ok = 1;
                for (j = 0; j < 3; j++) {
                    ut_vec3f p = m->positions[m->pos_idx[3 * i + (size_t)((j + r) % 3)]];
                    const float *w = pyr_v[pyr_tri[k][j]];
                    ok &= th_v3_eq(p, w[0], w[1], w[2]);
                }
                found = ok;
            }
        }
        assert_true(found);
    }
}

static void test_ply_forms(void **state)
{
    ut_context *ctx = th_ctx();
    int f;
    (void)state;
    for (f = 0; f < 3; f++) {
        buf b;
        ut_scene *sc;
        const ut_mesh *m;
        size_t i;
        ply_pyramid(&b, f);
        sc = load_buf(ctx, "p.ply", &b);
        m = th_only_mesh(sc);
        check_pyramid(m, true);
        assert_non_null(m->front);
        for (i = 0; i < m->n_tris; i++) {      /* the mean of the face's vertex colours */
            ut_vec3f want = { 0, 0, 0 };
            int k;
            size_t t = i < 2 ? 0 : i - 1;      /* the quad's two triangles come first */
            int n = t == 0 ? 4 : 3;
            for (k = 0; k < n; k++) {
                int v = t == 0 ? pyr_quad[k] : pyr_tri[t - 1][k];
                want.x += pyr_rgb[v][0] / 255.0f / (float)n;
                want.y += pyr_rgb[v][1] / 255.0f / (float)n;
                want.z += pyr_rgb[v][2] / 255.0f / (float)n;
            }
            assert_true(fabsf(m->front[i].x - want.x) < 1e-6f);
            assert_true(fabsf(m->front[i].y - want.y) < 1e-6f);
            assert_true(fabsf(m->front[i].z - want.z) < 1e-6f);
        }
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

/* Normals, texture coordinates and face colours; index and count types of every width. */
static void test_ply_attributes(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    sc = th_load_ok(ctx, "a.ply",
                    "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\n"
                    "property double y\nproperty double z\nproperty float nx\nproperty float ny\n"
                    "property float nz\nproperty float s\nproperty float t\n"
                    "element face 2\nproperty list ushort ushort vertex_index\n"
                    "property ushort red\nproperty ushort green\nproperty ushort blue\n"
                    "end_header\n"
                    "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n"
                    "3 0 1 2 65535 0 0\n3 0 2 3 0 32768 0\n");
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, 2);
    assert_int_equal(m->n_normals, 4);
    assert_int_equal(m->n_uvs, 4);
    assert_int_equal(m->nrm_idx[4], 2);
    assert_int_equal(m->uv_idx[4], 2);
    assert_true(m->uvs[2].x == 1 && m->uvs[2].y == 1);
    assert_true(th_v3_eq(m->front[0], 1, 0, 0));
    assert_true(fabsf(m->front[1].y - 32768.0f / 65535.0f) < 1e-7f);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void expect_buf_fail(ut_context *ctx, const char *name, const buf *b, ut_status want,
                            const char *msg)
{
    ut_scene *sc = NULL;
    ut_status st = ut_scene_load_memory(ctx, name, (const char *)b->d, b->n, &sc);
    const char *e = ut_last_error(ctx);
    if (st != want || !strstr(e, msg))
        fail_msg("%s: status %d, message '%s' (wanted %d and '%s')", name, st, e, want, msg);
    assert_null(sc);
}

static void test_ply_errors(void **state)
{
    ut_context *ctx = th_ctx();
    buf b;
    size_t head;
    (void)state;
    th_expect_fail("e.ply", "plyx\n", UT_ERR_PARSE, "e.ply:1: expected 'ply'");
    th_expect_fail("e.ply", "ply\nformat ascii 2.0\n", UT_ERR_PARSE, "e.ply:2:");
    th_expect_fail("e.ply", "ply\nformat ebcdic 1.0\n", UT_ERR_PARSE, "e.ply:2:");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
                   UT_ERR_PARSE, "expected 'end_header'");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n"
                   "end_header\n", UT_ERR_PARSE, "e.ply:4: expected a property type");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                   "end_header\n0\n", UT_ERR_PARSE, "x, y and z");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 99999999\nproperty float x\n"
                   "end_header\n", UT_ERR_RANGE, "e.ply:3:");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement face 1\n"
                   "property list uchar float vertex_indices\nend_header\n", UT_ERR_PARSE,
                   "e.ply:4: expected an integer item type");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                   "3 0 1 3\n", UT_ERR_RANGE, "e.ply:13: expected a vertex index");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                   "2 0 1\n", UT_ERR_PARSE, "e.ply:13: expected at least 3 vertex indices");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nproperty float red\n"
                   "property float green\nproperty float blue\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n0 0 0 -1 0 0\n",
                   UT_ERR_RANGE, "e.ply:13: expected a finite red colour >= 0");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nproperty uchar red\n"
                   "property uchar green\nproperty uchar blue\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n0 0 0 300 0 0\n",
                   UT_ERR_RANGE, "e.ply:13: expected a red colour in 0..the integer type's");
    th_expect_fail("e.ply", "ply\nformat ascii 1.0\nelement face 1\n"
                   "property list uchar int vertex_indices\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n3 0 1 2\n", UT_ERR_PARSE,
                   "'vertex' before 'face'");
    /* binary: a truncated body, and a bad index, named by byte offset */
    ply_pyramid(&b, 1);
    head = strstr((const char *)b.d, "end_header\n") - (const char *)b.d + 11;
    b.n -= 3;
    expect_buf_fail(ctx, "t.ply", &b, UT_ERR_PARSE, "t.ply: byte ");
    ply_pyramid(&b, 2);
    head = strstr((const char *)b.d, "end_header\n") - (const char *)b.d + 11;
    b.d[head + 5 * 23 + 1 + 3] = 9;                    /* the quad's first index: 9 */
    expect_buf_fail(ctx, "t.ply", &b, UT_ERR_RANGE, "expected a vertex index");
    {
        char want[64];
        snprintf(want, sizeof want, "t.ply: byte %lu:", (unsigned long)(head + 5 * 23 + 5));
        expect_buf_fail(ctx, "t.ply", &b, UT_ERR_RANGE, want);
    }
    ply_pyramid(&b, 1);
    put(&b, "x", 1);
    expect_buf_fail(ctx, "t.ply", &b, UT_ERR_PARSE, "found 1 more bytes");
    ut_context_destroy(ctx);
}

static void stl_binary(buf *b, const char *header, uint32_t count, size_t tris)
{
    unsigned char h[80];
    size_t i;
    int k, j;
    b->n = 0;
    memset(h, ' ', sizeof h);
    memcpy(h, header, strlen(header));
    put(b, h, 80);
    put_be(b, &count, 4, false);
    for (i = 0; i < tris; i++) {
        const int *t = i < 2 ? (i == 0 ? (const int[]){ 0, 2, 1 } : (const int[]){ 0, 3, 2 })
                             : pyr_tri[i - 2];
        float zero = 0;
        unsigned short attr = 0;
        for (k = 0; k < 3; k++)
            put_be(b, &zero, 4, false);
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++)
                put_be(b, &pyr_v[t[k]][j], 4, false);
        put_be(b, &attr, 2, false);
    }
}

/* ASCII faces read a line at a time where they are triangles: a quad between two, a
 * triangle split over two lines, and the last one ending the file without a newline load as
 * the general path reads them; a short last face still fails where it ends. */
static void test_ply_face_lines(void **state)
{
    static const char head[] =
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
        "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n";
    /* the triangles as written; the quad's two (rows 1 and 2) are its ear clipper's */
    static const uint32_t want[5][3] = { { 0, 1, 4 }, { 0, 0, 0 }, { 0, 0, 0 }, { 1, 2, 4 },
                                         { 2, 3, 4 } };
    char text[512];
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    const ut_mesh *m;
    size_t i, k;
    (void)state;
    snprintf(text, sizeof text, "%s3 0 1 4\n4 0 3 2 1\n3 1\n2 4\n3 2 3 4", head);
    assert_int_equal(th_load(ctx, "f.ply", text, &sc), UT_OK);
    assert_int_equal(sc->n_objects, 1);
    m = sc->objects[0].mesh;
    assert_int_equal(m->n_tris, 5);
    for (i = 0; i < 5; i++)
        for (k = 0; k < 3; k++)
            if (i == 1 || i == 2)
                assert_true(m->pos_idx[3 * i + k] <= 3);          /* a corner of the quad */
            else
                assert_int_equal(m->pos_idx[3 * i + k], want[i][k]);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    snprintf(text, sizeof text, "%s3 0 1 4\n4 0 3 2 1\n3 1 2 4\n3 2 3", head);
    th_expect_fail("f.ply", text, UT_ERR_PARSE, "f.ply:18: expected a list item, found end");
}

static void test_stl(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    buf b;
    char text[4096];
    size_t n = 0, i;
    (void)state;
    stl_binary(&b, "solid but binary", 6, 6);          /* binary although it says solid */
    sc = load_buf(ctx, "p.stl", &b);
    check_pyramid(th_only_mesh(sc), false);
    ut_scene_free(sc);
    n += (size_t)snprintf(text + n, sizeof text - n, "solid one\n");
    for (i = 0; i < 6; i++) {
        const int *t = i < 2 ? (i == 0 ? (const int[]){ 0, 2, 1 } : (const int[]){ 0, 3, 2 })
                             : pyr_tri[i - 2];
        int k;
        n += (size_t)snprintf(text + n, sizeof text - n, " facet normal 0 0 1\n  outer loop\n");
        for (k = 0; k < 3; k++)
            n += (size_t)snprintf(text + n, sizeof text - n, "   vertex %g %g %g\n",
                                  pyr_v[t[k]][0], pyr_v[t[k]][1], pyr_v[t[k]][2]);
        n += (size_t)snprintf(text + n, sizeof text - n, "  endloop\n endfacet\n");
        if (i == 2)
            n += (size_t)snprintf(text + n, sizeof text - n, "endsolid one\nsolid two\n");
    }
    snprintf(text + n, sizeof text - n, "endsolid two\n");
    sc = th_load_ok(ctx, "p.stl", text);
    check_pyramid(th_only_mesh(sc), false);
    /* the repeated corners weld for smoothing: the base's two triangles share normals */
    assert_int_equal(ut_scene_set_crease(sc, 180), UT_OK);
    assert_true(th_only_mesh(sc)->n_normals == 5);
    ut_scene_free(sc);
    stl_binary(&b, "x", 7, 6);                       /* count and size disagree: not binary */
    expect_buf_fail(ctx, "p.stl", &b, UT_ERR_PARSE, "p.stl:1: expected 'solid'");
    stl_binary(&b, "x", 0, 0);
    expect_buf_fail(ctx, "p.stl", &b, UT_ERR_PARSE, "p.stl: byte 80: expected at least one");
    th_expect_fail("p.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                   "vertex 1 0 0\nendloop\n", UT_ERR_PARSE, "p.stl:6: expected 'vertex'");
    th_expect_fail("p.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\n",
                   UT_ERR_PARSE, "p.stl:4:");
    ut_context_destroy(ctx);
}

static void test_off(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    sc = th_load_ok(ctx, "p.off", "COFF\n# a pyramid\n5 5 8\n0 0 0 255 0 0 255\n"
                    "1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 255 255 0 255\n"
                    "0.5 0.5 1 255 255 255 255\n4 0 3 2 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n"
                    "3 3 0 4 0.25 0.5 1\n");
    m = th_only_mesh(sc);
    check_pyramid(m, true);
    assert_true(fabsf(m->front[0].x - 0.5f) < 1e-6f && fabsf(m->front[0].z - 0.25f) < 1e-6f);
    assert_true(th_v3_eq(m->front[5], 0.25f, 0.5f, 1));          /* the face's own colour */
    ut_scene_free(sc);
    sc = th_load_ok(ctx, "n.off", "STNOFF\n3 1 0\n0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n"
                    "0 1 0 0 0 1 0 1\n3 0 1 2\n");
    m = th_only_mesh(sc);
    assert_int_equal(m->n_normals, 3);
    assert_int_equal(m->n_uvs, 3);
    assert_true(m->uvs[2].y == 1);
    ut_scene_free(sc);
    th_expect_fail("p.off", "4OFF\n1 1 0\n", UT_ERR_UNSUPPORTED, "p.off:1:");
    th_expect_fail("p.off", "OFF BINARY\n", UT_ERR_UNSUPPORTED, "p.off:1:");
    th_expect_fail("p.off", "OFX\n", UT_ERR_PARSE, "p.off:1: expected the header");
    th_expect_fail("p.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", UT_ERR_RANGE,
                   "p.off:6:");
    th_expect_fail("p.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0 7\n3 0 1 2\n", UT_ERR_PARSE,
                   "p.off:5:");
    th_expect_fail("p.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", UT_ERR_PARSE,
                   "found end of file");
    th_expect_fail("p.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 300 0 0\n", UT_ERR_RANGE,
                   "p.off:6:");
    ut_context_destroy(ctx);
}

static void test_bunny_ply(void **state)
{
    const char *path = th_shared("data/bun_zipper.ply");
    ut_context *ctx;
    ut_scene *sc = NULL;
    ut_scene_info inf;
    (void)state;
    if (!path)
        return;
    ctx = th_ctx();
    assert_int_equal(ut_scene_load(ctx, path, &sc), UT_OK);
    assert_int_equal(ut_scene_generate_normals(sc), UT_OK);
    ut_scene_get_info(sc, &inf);
    /* the header's counts (element vertex 35947, element face 69451, all triangles) */
    assert_int_equal(inf.vertices, 35947);
    assert_int_equal(inf.triangles, 69451);
    assert_int_equal(inf.smoothed_meshes, 1);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_sense8_nff(void **state)
{
    (void)state;
    th_expect_fail("s.nff", "nff\nversion 2.0\nviewpos 0 0 0\n", UT_ERR_UNSUPPORTED,
                   "s.nff:1: expected Eric Haines' NFF");
}

static void test_fuzz_seeds_load(void **state)
{
    static const char *const seeds[] = {
        "test/fuzz/seeds/ply/pyramid_ascii.ply", "test/fuzz/seeds/ply/pyramid_le.ply",
        "test/fuzz/seeds/ply/pyramid_be.ply", "test/fuzz/seeds/stl/pyramid_ascii.stl",
        "test/fuzz/seeds/stl/pyramid_binary.stl", "test/fuzz/seeds/off/pyramid.off",
        "test/fuzz/seeds/off/pyramid_facecol.off"
    };
    ut_context *ctx = th_ctx();
    size_t i;
    (void)state;
    for (i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
        ut_scene *sc = NULL;
        if (ut_scene_load(ctx, seeds[i], &sc) != UT_OK)
            fail_msg("%s: %s", seeds[i], ut_last_error(ctx));
        check_pyramid(th_only_mesh(sc), !strstr(seeds[i], ".stl"));
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ply_forms),
        cmocka_unit_test(test_ply_attributes),
        cmocka_unit_test(test_ply_errors),
        cmocka_unit_test(test_ply_face_lines),
        cmocka_unit_test(test_stl),
        cmocka_unit_test(test_off),
        cmocka_unit_test(test_bunny_ply),
        cmocka_unit_test(test_sense8_nff),
        cmocka_unit_test(test_fuzz_seeds_load),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
