/* test/unit/test_io_fastpath.c: the readers' in-place paths (numbers read a line at a time,
 * OBJ corners, the .tri keyword, PLY lines read ahead) against their general paths.  Each
 * case writes one random mesh twice: in the common layout the fast paths take, and in a
 * layout every fast path refuses (numbers of 20+ digits, which only strtod decides; PLY
 * values one a line; OBJ relative indices; upper-case keywords).  Both must load into
 * byte-identical meshes: positions, indices, normals and colours.  The common layouts hold
 * more than 16 elements, so the readers' reservations from the file's length are taken.
 * Binary PLY likewise, in both byte orders. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NV 40
#define NT 60
#define TEXT_CAP 65536

typedef struct rnd_mesh {
    int    p[NV][3], n[NV][3];         /* thousandths */
    int    tri[NT][3];
    int    col[NT][3];                 /* 0..255 */
    bool   extra;                      /* PLY: vertex colours and uvs too */
} rnd_mesh;

static void make_mesh(rnd_mesh *m, unsigned long long seed)
{
    int i, k;
    for (i = 0; i < NV; i++)
        for (k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            m->p[i][k] = (int)((seed >> 33) % 20001) - 10000;
            m->n[i][k] = (int)((seed >> 17) % 2001) - 1000 + (k == 2 ? 3000 : 0);
        }
    for (i = 0; i < NT; i++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        m->tri[i][0] = (int)((seed >> 33) % NV);
        m->tri[i][1] = (m->tri[i][0] + 1 + (int)((seed >> 20) % (NV - 2))) % NV;
        do
            m->tri[i][2] = (int)((seed = seed * 6364136223846793005ULL + 1) >> 40) % NV;
        while (m->tri[i][2] == m->tri[i][0] || m->tri[i][2] == m->tri[i][1]);
        for (k = 0; k < 3; k++)
            m->col[i][k] = (int)((seed >> (8 * k + 3)) & 255);
    }
}

/* A thousandth as a decimal: "-1.234", or with 20 zeros more (only strtod decides it). */
static int put_num(char *s, size_t cap, int v, bool longhand)
{
    return snprintf(s, cap, "%s%d.%03d%s", v < 0 ? "-" : "", abs(v) / 1000, abs(v) % 1000,
                    longhand ? "00000000000000000000" : "");
}

static size_t put3(char *s, size_t cap, const int *v, bool longhand, const char *sep)
{
    size_t n = 0;
    int k;
    for (k = 0; k < 3; k++) {
        n += (size_t)put_num(s + n, cap - n, v[k], longhand);
        n += (size_t)snprintf(s + n, cap - n, "%s", k < 2 ? sep : "");
    }
    return n;
}

static void write_obj(const rnd_mesh *m, bool slow, char *s)
{
    size_t n = 0;
    int i;
    for (i = 0; i < NV; i++) {
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "v ");
        n += put3(s + n, TEXT_CAP - n, m->p[i], slow, slow ? " \t" : " ");
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "\nvn ");
        n += put3(s + n, TEXT_CAP - n, m->n[i], slow, " ");
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "\nvt ");
        n += (size_t)put_num(s + n, TEXT_CAP - n, m->n[i][0], slow);
        n += (size_t)snprintf(s + n, TEXT_CAP - n, " ");
        n += (size_t)put_num(s + n, TEXT_CAP - n, m->n[i][1], slow);
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "\n");
    }
    for (i = 0; i < NT; i++) {
        int k, base = slow ? -NV : 1;
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "f");
        for (k = 0; k < 3; k++) {
            int c = m->tri[i][k] + base;
            n += (size_t)snprintf(s + n, TEXT_CAP - n, " %d/%d/%d", c, c, c);
        }
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "\n");
    }
}

static void write_tri(const rnd_mesh *m, bool slow, char *s)
{
    size_t n = 0;
    int i, k;
    for (i = 0; i < NT; i++) {
        const int *c = m->col[i];
        n += (size_t)snprintf(s + n, TEXT_CAP - n, slow ? "TRIANGLE %d.00000000000000000000"
                              " %d %d 9 9 9\n" : "Triangle %d %d %d 9 9 9\n", c[0], c[1], c[2]);
        for (k = 0; k < 3; k++) {
            n += put3(s + n, TEXT_CAP - n, m->p[m->tri[i][k]], slow, " ");
            n += (size_t)snprintf(s + n, TEXT_CAP - n, " ");
            n += put3(s + n, TEXT_CAP - n, m->n[m->tri[i][k]], slow, " ");
            n += (size_t)snprintf(s + n, TEXT_CAP - n, "\n");
        }
    }
}

static void write_nff(const rnd_mesh *m, bool slow, char *s)
{
    size_t n = 0;
    int i, k;
    n += (size_t)snprintf(s + n, TEXT_CAP - n, "f 1 0 0 1 0 0 0 1\n");
    for (i = 0; i < NT; i++) {
        n += (size_t)snprintf(s + n, TEXT_CAP - n, slow ? "p +3\n" : "p 3\n");
        for (k = 0; k < 3; k++) {
            n += put3(s + n, TEXT_CAP - n, m->p[m->tri[i][k]], slow, " ");
            n += (size_t)snprintf(s + n, TEXT_CAP - n, "\n");
        }
    }
}

/* With m->extra the vertices carry colours (uchar) and uvs too; without, every third face's
 * indices are signed ("+7": a number, not plain digits). */
static void write_ply(const rnd_mesh *m, bool slow, char *s)
{
    size_t n = 0;
    int i;
    n += (size_t)snprintf(s + n, TEXT_CAP - n, "ply\nformat ascii 1.0\nelement vertex %d\n"
                          "property float x\nproperty float y\nproperty float z\n"
                          "property float nx\nproperty float ny\nproperty float nz\n%s"
                          "element face %d\nproperty list uchar int vertex_indices\n"
                          "end_header\n", NV, m->extra ? "property uchar red\nproperty uchar "
                          "green\nproperty uchar blue\nproperty float u\nproperty float v\n" : "",
                          NT);
    for (i = 0; i < NV; i++) {
        n += put3(s + n, TEXT_CAP - n, m->p[i], slow, slow ? "\n" : " ");
        n += (size_t)snprintf(s + n, TEXT_CAP - n, slow ? "\n" : " ");
        n += put3(s + n, TEXT_CAP - n, m->n[i], slow, slow ? "\n" : " ");
        if (m->extra)
            n += (size_t)snprintf(s + n, TEXT_CAP - n, slow ? "\n%d\n%d\n%d\n%d.5\n%d.25"
                                  : " %d %d %d %d.5 %d.25", abs(m->p[i][0]) % 256,
                                  abs(m->p[i][1]) % 256, abs(m->p[i][2]) % 256, m->n[i][0],
                                  m->n[i][1]);
        n += (size_t)snprintf(s + n, TEXT_CAP - n, "\n");
    }
    for (i = 0; i < NT; i++)
        n += (size_t)snprintf(s + n, TEXT_CAP - n, slow ? "3\n%d\n%d\n%d\n" : i % 3 == 2 &&
                              !m->extra ? "3 +%d %d +%d\n" : "3 %d %d %d\n",
                              m->tri[i][0], m->tri[i][1], m->tri[i][2]);
}

static void same_array(const void *a, const void *b, size_t n, const char *what,
                       const char *fmt)
{
    if ((a == NULL) != (b == NULL))
        fail_msg("%s: %s present in one mesh only", fmt, what);
    if (a && memcmp(a, b, n) != 0)
        fail_msg("%s: %s differ between the fast and the general paths", fmt, what);
}

static void test_fast_equals_general(void **state)
{
    static const char *const ext[] = { "obj", "tri", "nff", "ply" };
    static void (*const writer[])(const rnd_mesh *, bool, char *) = {
        write_obj, write_tri, write_nff, write_ply
    };
    ut_context *ctx = th_ctx();
    char *text[2];
    int f, round;
    (void)state;
    text[0] = malloc(TEXT_CAP);
    text[1] = malloc(TEXT_CAP);
    assert_non_null(text[0]);
    assert_non_null(text[1]);
    for (round = 0; round < 3; round++)
        for (f = 0; f < 4; f++) {
            rnd_mesh rm;
            ut_scene *sc[2];
            const ut_mesh *m[2];
            char name[16];
            int k;
            make_mesh(&rm, 1000u * (unsigned)round + (unsigned)f + 1);
            rm.extra = round == 2;
            snprintf(name, sizeof name, "a.%s", ext[f]);
            for (k = 0; k < 2; k++) {
                writer[f](&rm, k == 1, text[k]);
                sc[k] = th_load_ok(ctx, name, text[k]);
                m[k] = th_only_mesh(sc[k]);
            }
            assert_int_equal(m[0]->n_tris, NT);
            assert_int_equal(m[1]->n_tris, m[0]->n_tris);
            assert_int_equal(m[1]->n_positions, m[0]->n_positions);
            assert_int_equal(m[1]->n_normals, m[0]->n_normals);
            same_array(m[0]->positions, m[1]->positions,
                       m[0]->n_positions * sizeof *m[0]->positions, "positions", name);
            same_array(m[0]->pos_idx, m[1]->pos_idx, 3 * m[0]->n_tris * sizeof *m[0]->pos_idx,
                       "position indices", name);
            same_array(m[0]->normals, m[1]->normals, m[0]->n_normals * sizeof *m[0]->normals,
                       "normals", name);
            same_array(m[0]->nrm_idx, m[1]->nrm_idx, 3 * m[0]->n_tris * sizeof *m[0]->nrm_idx,
                       "normal indices", name);
            assert_int_equal(m[1]->n_uvs, m[0]->n_uvs);
            same_array(m[0]->uvs, m[1]->uvs, m[0]->n_uvs * sizeof *m[0]->uvs, "uvs", name);
            same_array(m[0]->uv_idx, m[1]->uv_idx, 3 * m[0]->n_tris * sizeof *m[0]->uv_idx,
                       "uv indices", name);
            same_array(m[0]->front, m[1]->front, m[0]->n_tris * sizeof *m[0]->front,
                       "front colours", name);
            same_array(m[0]->back, m[1]->back, m[0]->n_tris * sizeof *m[0]->back,
                       "back colours", name);
            same_array(m[0]->colors, m[1]->colors, m[0]->n_positions * sizeof *m[0]->colors,
                       "vertex colours", name);
            if (f == 3)
                assert_true((m[0]->colors != NULL) == rm.extra);
            ut_scene_free(sc[0]);
            ut_scene_free(sc[1]);
        }
    free(text[0]);
    free(text[1]);
    ut_context_destroy(ctx);
}

/* Binary PLY: the element read in place (x y z as floats, faces "3 i j k") against the
 * general path, which takes a vertex of more than 16 properties (13 padding floats here) and
 * a face with a second property (a flags byte); little-endian, then big-endian. */
/* v's low size bytes, least significant first unless be. */
static size_t put_bytes(unsigned char *s, size_t n, uint32_t v, size_t size, bool be)
{
    size_t i;
    for (i = 0; i < size; i++)
        s[n + (be ? size - 1 - i : i)] = (unsigned char)(v >> (8 * i));
    return n + size;
}

static size_t write_ply_bin(const rnd_mesh *m, bool slow, bool be, unsigned char *s)
{
    size_t n = (size_t)snprintf((char *)s, TEXT_CAP, "ply\nformat binary_%s_endian 1.0\n"
                                "element vertex %d\nproperty float x\nproperty float y\n"
                                "property float z\n", be ? "big" : "little", NV);
    int i, k;
    for (k = 0; slow && k < 13; k++)
        n += (size_t)snprintf((char *)s + n, TEXT_CAP - n, "property float pad%d\n", k);
    n += (size_t)snprintf((char *)s + n, TEXT_CAP - n, "element face %d\nproperty list uchar "
                          "int vertex_indices\n%send_header\n", NT,
                          slow ? "property uchar flags\n" : "");
    for (i = 0; i < NV; i++)
        for (k = 0; k < 3 + (slow ? 13 : 0); k++) {
            float f = k < 3 ? (float)m->p[i][k] / 1000.0f : (float)k;
            uint32_t u;
            memcpy(&u, &f, 4);
            n = put_bytes(s, n, u, 4, be);
        }
    for (i = 0; i < NT; i++) {
        n = put_bytes(s, n, 3, 1, be);
        for (k = 0; k < 3; k++)
            n = put_bytes(s, n, (uint32_t)m->tri[i][k], 4, be);
        if (slow)
            n = put_bytes(s, n, 7, 1, be);
    }
    return n;
}

static void test_binary_ply_fast_equals_general(void **state)
{
    ut_context *ctx = th_ctx();
    unsigned char *text = malloc(TEXT_CAP);
    int be;
    (void)state;
    assert_non_null(text);
    for (be = 0; be < 2; be++) {
        rnd_mesh rm;
        ut_scene *sc[2];
        const ut_mesh *m[2];
        int k;
        make_mesh(&rm, 77u + (unsigned)be);
        for (k = 0; k < 2; k++) {
            size_t n = write_ply_bin(&rm, k == 1, be == 1, text);
            assert_int_equal(ut_scene_load_memory(ctx, "b.ply", (const char *)text, n, &sc[k]),
                             UT_OK);
            m[k] = th_only_mesh(sc[k]);
        }
        assert_int_equal(m[0]->n_tris, NT);
        assert_int_equal(m[1]->n_tris, NT);
        assert_int_equal(m[0]->n_positions, NV);
        assert_int_equal(m[1]->n_positions, NV);
        same_array(m[0]->positions, m[1]->positions, NV * sizeof *m[0]->positions, "positions",
                   "b.ply");
        same_array(m[0]->pos_idx, m[1]->pos_idx, 3 * NT * sizeof *m[0]->pos_idx,
                   "position indices", "b.ply");
        for (k = 0; k < 3; k++)                      /* and the values are the file's */
            assert_true(m[0]->positions[m[0]->pos_idx[k]].x ==
                        (float)rm.p[rm.tri[0][k]][0] / 1000.0f);
        ut_scene_free(sc[0]);
        ut_scene_free(sc[1]);
    }
    free(text);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fast_equals_general),
        cmocka_unit_test(test_binary_ply_fast_equals_general),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
