/* test/unit/test_io_readers.c: the geometry readers (.tri .idx .obj .nff .bpt) on good input:
 * exact counts, values, colours, normals and index forms; a mapped (1 MiB or more) file as
 * its bytes from memory; every shared NFF/bpt/obj file
 * loads with the counts a plain text scan of the file (or data/README.md) gives.  The
 * polygon ear-clipper: test_earclip.c. */
#include "helpers.h"
#include "scene/scene_impl.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ut_scene *load_path(ut_context *ctx, const char *path)
{
    ut_scene *sc = NULL;
    if (ut_scene_load(ctx, path, &sc) != UT_OK)
        fail_msg("loading %s: %s", path, ut_last_error(ctx));
    assert_non_null(sc);
    return sc;
}

/* ---- .tri ---- */

static void test_tri_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    sc = th_load_ok(ctx, "a.tri",
                 "# two triangles\n"
                 "\n"
                 "Triangle 255 0 51   0 255 102\n"
                 "0 0 0  0 0 1\n"
                 "1 0 0  0 0 1   # a comment\n"
                 "\n"
                 "0 1 0  0 0.5 1\n"
                 "triangle 0 0 0 255 255 255\n"
                 "1 1 1 1 0 0\n"
                 "2 2 2 0 1 0\n"
                 "3 3 3.5 0 0 -1");
    assert_int_equal(sc->n_objects, 1);
    assert_int_equal(sc->objects[0].material, -1);
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, 2);
    assert_int_equal(m->n_positions, 6);
    assert_int_equal(m->n_normals, 6);
    assert_non_null(m->front);
    assert_non_null(m->back);
    assert_non_null(m->nrm_idx);
    assert_true(th_v3_eq(m->front[0], 1.0f, 0.0f, 0.2f));
    assert_true(th_v3_eq(m->back[0], 0.0f, 1.0f, 0.4f));
    assert_true(th_v3_eq(m->front[1], 0.0f, 0.0f, 0.0f));
    assert_true(th_v3_eq(m->back[1], 1.0f, 1.0f, 1.0f));
    assert_true(th_v3_eq(m->positions[m->pos_idx[2]], 0, 1, 0));
    assert_true(th_v3_eq(m->normals[m->nrm_idx[2]], 0, 0.5f, 1));
    assert_true(th_v3_eq(m->positions[m->pos_idx[5]], 3, 3, 3.5f));
    assert_true(th_v3_eq(m->normals[m->nrm_idx[5]], 0, 0, -1));
    assert_true(th_v3_eq(m->normals[m->nrm_idx[3]], 1, 0, 0));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- .idx ---- */

static void test_idx_labels(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    /* 0-based, with a declared count, the course's layout */
    sc = th_load_ok(ctx, "a.idx",
                 "Vertices 4\n"
                 "0, (0.0, 0.0, 0.0)\n"
                 "1, (1.0, 0.0, 0.0)\n"
                 "2, (1.0, 1.0, 0.0)\n"
                 "3, (0.0, 1.0, -2.5)\n"
                 "Triangles 2\n"
                 "Triangle 0, 1, 2\n"
                 "Triangle 0, 2, 3\n");
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, 2);
    assert_int_equal(m->n_positions, 4);
    assert_null(m->front);
    assert_null(m->nrm_idx);
    assert_true(th_v3_eq(m->positions[m->pos_idx[5]], 0, 1, -2.5f));
    assert_true(th_v3_eq(m->positions[m->pos_idx[1]], 1, 0, 0));
    ut_scene_free(sc);

    /* 1-based, loose punctuation, triangles before the vertices they name */
    sc = th_load_ok(ctx, "b.idx",
                 "Triangle 1 2 3\n"
                 "Vertices\n"
                 "1 (5 6 7)\n"
                 "2,(8,9,10)\n"
                 "  3 ,( 1e1 , -0.5 , 2 )  # trailing comment\n");
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, 1);
    assert_true(th_v3_eq(m->positions[m->pos_idx[0]], 5, 6, 7));
    assert_true(th_v3_eq(m->positions[m->pos_idx[2]], 10, -0.5f, 2));
    ut_scene_free(sc);

    /* sparse labels map to their own vertices */
    sc = th_load_ok(ctx, "c.idx",
                 "Vertices\n10, (1, 0, 0)\n7, (0, 1, 0)\n42, (0, 0, 1)\nTriangle 42, 10, 7\n");
    m = th_only_mesh(sc);
    assert_true(th_v3_eq(m->positions[m->pos_idx[0]], 0, 0, 1));
    assert_true(th_v3_eq(m->positions[m->pos_idx[1]], 1, 0, 0));
    assert_true(th_v3_eq(m->positions[m->pos_idx[2]], 0, 1, 0));
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- .obj ---- */

static void test_obj_index_forms(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    (void)state;
    sc = th_load_ok(ctx, "a.obj",
                 "# header\nmtllib x.mtl\no thing\ng group\ns 1\nusemtl red\n"
                 "v 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0 0.5 0.5 0.5\n"
                 "vt 0 0\nvt 1 0\nvt 1 1 0\nvt 0.25\n"
                 "vn 0 0 1\nvn 0 0 -1\n"
                 "weird statement 1 2 3\n"
                 "f 1 2 3\n"                      /* v */
                 "f 1/1 2/2 3/3\n"                /* v/t */
                 "f 1//2 2//2 3//1\n"             /* v//n */
                 "f 1/4/1 2/3/2 3/2/1\n"          /* v/t/n */
                 "f -4/-4/-2 -3/-3/-1 -2/-2/-2 -1/-1/-1\n"); /* relative, a quad */
    /* the normals as the file gives them: none generated */
    assert_int_equal(ut_scene_set_crease(sc, UT_CREASE_OFF), UT_OK);
    m = th_only_mesh(sc);
    assert_int_equal(m->n_positions, 4);
    assert_int_equal(m->n_uvs, 4);
    assert_int_equal(m->n_normals, 2);
    assert_int_equal(m->n_tris, 6);
    assert_non_null(m->uv_idx);
    assert_non_null(m->nrm_idx);
    /* face 1: plain */
    assert_int_equal(m->pos_idx[0], 0);
    assert_int_equal(m->pos_idx[2], 2);
    assert_int_equal(m->uv_idx[0], UT_NO_INDEX);
    assert_int_equal(m->nrm_idx[0], UT_NO_INDEX);
    /* face 2: uvs only */
    assert_int_equal(m->uv_idx[3], 0);
    assert_int_equal(m->uv_idx[5], 2);
    assert_int_equal(m->nrm_idx[4], UT_NO_INDEX);
    /* face 3: normals only */
    assert_int_equal(m->uv_idx[6], UT_NO_INDEX);
    assert_int_equal(m->nrm_idx[6], 1);
    assert_int_equal(m->nrm_idx[8], 0);
    /* face 4: both */
    assert_int_equal(m->uv_idx[9], 3);
    assert_int_equal(m->nrm_idx[10], 1);
    assert_true(m->uvs[3].x == 0.25f && m->uvs[3].y == 0.0f);
    /* face 5: -4 is the first of 4, so the quad is 0 1 2 3 again */
    {
        size_t t, c, seen[4] = { 0, 0, 0, 0 };
        for (t = 4; t < 6; t++)
            for (c = 0; c < 3; c++) {
                uint32_t v = m->pos_idx[3 * t + c];
                assert_true(v < 4);
                seen[v]++;
                assert_int_equal(m->uv_idx[3 * t + c], v);       /* -4..-1 -> 0..3 */
                assert_int_equal(m->nrm_idx[3 * t + c], (v & 1) ? 1 : 0);
            }
        assert_true(seen[0] >= 1 && seen[1] >= 1 && seen[2] >= 1 && seen[3] >= 1);
    }
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Face indices of 1 to 12 characters (leading zeros), each form (v, v/t, v//n, v/t/n), ended
 * by a blank, a tab, a slash, \r\n or the end of the file (where fewer than 8 bytes are left):
 * each read as the number it writes; out of range and zero are refused with their messages. */
static void test_obj_index_digits(void **state)
{
    enum { N = 100 };
    char *text = malloc(200000), *p;
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    uint32_t want[3 * N];
    int k, c, nf = 0;
    ut_status st;
    (void)state;
    assert_non_null(text);
    p = text;
    for (k = 0; k < N; k++)
        p += sprintf(p, "v %d %d %d\nvt 0.%d 0.5\nvn 0 0 1\n", k % 10, k / 10, k * k % 7, k);
    for (k = 0; k + 11 < N; k++) {
        if (k % 10 == 9)
            continue;
        p += sprintf(p, "f");
        for (c = 0; c < 3; c++) {
            int j = 1 + (c == 0 ? k : c == 1 ? k + 1 : k + 10), w = 1 + (3 * nf + c) % 12;
            static const char *const sep[] = { " ", "\t", " ", "  " };
            p += sprintf(p, "%s%0*d", sep[(nf + c) % 4], w, j);
            switch (nf % 4) {
            case 1: p += sprintf(p, "/%0*d", 1 + (w + 5) % 12, j); break;
            case 2: p += sprintf(p, "//%0*d", 1 + (w + 3) % 12, 1 + j % 7); break;
            case 3: p += sprintf(p, "/%d/%0*d", j, w, 1 + j % 7); break;
            default: break;
            }
            want[3 * nf + c] = (uint32_t)(j - 1);
        }
        nf++;
        if (k + 12 < N)
            p += sprintf(p, nf % 5 == 0 ? "\r\n" : "\n");
    }
    sc = th_load_ok(ctx, "digits.obj", text);
    m = th_only_mesh(sc);
    assert_int_equal(m->n_tris, nf);
    for (k = 0; k < 3 * nf; k++)
        if (m->pos_idx[k] != want[k])
            fail_msg("corner %d: vertex %u, expected %u", k, m->pos_idx[k], want[k]);
    ut_scene_free(sc);
    strcpy(p, "\nf 1 2 00000101\n");
    st = ut_scene_load_memory(ctx, "digits.obj", text, strlen(text), &sc);
    assert_int_equal(st, UT_ERR_RANGE);
    assert_non_null(strstr(ut_last_error(ctx), "vertex index in 1..100, found 00000101"));
    strcpy(p, "\nf 1 2 0000000\n");
    st = ut_scene_load_memory(ctx, "digits.obj", text, strlen(text), &sc);
    assert_int_equal(st, UT_ERR_RANGE);
    assert_non_null(strstr(ut_last_error(ctx), "found 0 in corner"));
    free(text);
    ut_context_destroy(ctx);
}

static void test_obj_spot(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut_mesh *m;
    ut_scene_info inf;
    (void)state;
    sc = load_path(ctx, "scenes/spot_triangulated.obj");     /* the copy in scenes/ */
    m = th_only_mesh(sc);
    assert_int_equal(m->n_positions, 2930);
    assert_int_equal(m->n_uvs, 3225);
    assert_int_equal(m->n_tris, 5856);
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.triangles, 5856);
    assert_int_equal(inf.vertices, 2930);
    ut_scene_free(sc);
    /* the quad version: 2928 quads -> 5856 triangles over the same vertices */
    sc = load_path(ctx, th_shared("data/spot/spot_quadrangulated.obj"));
    m = th_only_mesh(sc);
    assert_int_equal(m->n_positions, 2930);
    assert_int_equal(m->n_tris, 2 * 2928);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- .nff ---- */

static void test_nff_values(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    ut_scene_info inf;
    ut_material mat;
    ut_light l;
    const ut__object *o;
    size_t i, n_mesh = 0;
    (void)state;
    sc = th_load_ok(ctx, "a.nff",
                 "# a little of everything\n"
                 "b 0.1 0.2 0.3\n"
                 "v\nfrom 1 2 3\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.25\nresolution 320 200\n"
                 "l 4 5 6\n"
                 "l -1 -2 -3 0.5 0.25 1\n"
                 "s 1 1 1 0.5\n"                               /* default material */
                 "f 1 0.5 0 0.7 0.3 20 0.1 1.5\n"
                 "s 0 0 0 -2\n"
                 "c 0 0 0 1\n0 0 2 0.5\n"
                 "c 1 0 0 -0.5 1 0 1 -0.25\n"
                 "p 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                 "pp 3\n0 0 1 0 0 1\n1 0 1 0 1 0\n0 1 1 1 0 0\n"
                 "f 0 0 1 1 0 1 0 0\n"
                 "p 3 0 0 5 1 0 5 0 1 5\n");
    ut_scene_get_info(sc, &inf);
    assert_int_equal(inf.spheres, 2);
    assert_int_equal(inf.cones, 2);
    assert_int_equal(inf.lights, 2);
    assert_int_equal(inf.materials, 2);
    assert_int_equal(inf.meshes, 2);                  /* one per material run */
    assert_int_equal(inf.triangles, 2 + 1 + 1);
    assert_true(inf.has_background);
    assert_true(th_v3_eq(inf.background, 0.1f, 0.2f, 0.3f));
    assert_int_equal(inf.width, 320);
    assert_int_equal(inf.height, 200);
    assert_true(inf.has_camera);
    assert_true(sc->camera.from.x == 1 && sc->camera.from.y == 2 && sc->camera.from.z == 3);
    assert_true(sc->camera.up.z == 1 && sc->camera.at.x == 0);
    assert_true(sc->camera.fov_deg == 45);             /* NFF angle = full vertical angle */
    assert_true(sc->camera.hither == 0.25);
    assert_true(sc->camera.yon > sc->camera.hither);
    assert_true(sc->camera.projection == UT_PROJECTION_PERSPECTIVE);
    /* lights: white without a colour; both scaled by sqrt(2) / (2 * 2) (the SPD README's
     * scaling), and the ambient with them */
    assert_true(ut_scene_get_light(sc, 0, &l));
    assert_true(l.kind == UT_LIGHT_KIND_POINT && l.position.x == 4 && l.position.z == 6);
    {
        float f = (float)(sqrt(2.0) / 4);
        assert_true(th_v3_eq(l.color, f, f, f));
        assert_true(ut_scene_get_light(sc, 1, &l));
        assert_true(th_v3_eq(l.color, 0.5f * f, 0.25f * f, f));
        assert_true(fabs(sc->ambient - sqrt(2.0) / 4) < 1e-15);
    }
    /* material: colour Kd Ks Shine T ior; ior 0 reads as 1 */
    assert_true(ut_scene_get_material(sc, 0, &mat));
    assert_true(th_v3_eq(mat.color, 1, 0.5f, 0));
    assert_true(mat.kd == 0.7f && mat.ks == 0.3f && mat.shine == 20 && mat.transmit == 0.1f &&
                mat.ior == 1.5f);
    assert_true(ut_scene_get_material(sc, 1, &mat));
    assert_true(mat.ior == 1.0f && mat.kd == 1 && mat.ks == 0);
    for (i = 0; i < sc->n_objects; i++) {
        o = &sc->objects[i];
        switch (o->kind) {
        case UT__OBJ_SPHERE:
            if (o->material == -1)
                assert_true(o->centre.x == 1 && o->radius == 0.5);
            else
                assert_true(o->material == 0 && o->radius == 2);     /* |-2| */
            break;
        case UT__OBJ_CONE:
            assert_int_equal(o->material, 0);
            if (o->base.x == 0)
                assert_true(o->base_radius == 1 && o->apex.z == 2 && o->apex_radius == 0.5);
            else
                assert_true(o->base_radius == 0.5 && o->apex_radius == 0.25);
            break;
        case UT__OBJ_MESH:
            n_mesh++;
            if (o->material == 0) {
                const ut_mesh *m = o->mesh;
                /* p 4 (no normals) then pp 3 (per-vertex normals) */
                assert_int_equal(m->n_tris, 3);
                assert_int_equal(m->n_normals, 3);
                assert_non_null(m->nrm_idx);
                assert_int_equal(m->nrm_idx[0], UT_NO_INDEX);
                assert_true(th_v3_eq(m->normals[m->nrm_idx[6]], 0, 0, 1));
                assert_true(th_v3_eq(m->positions[m->pos_idx[7]], 1, 0, 1));
                assert_true(th_v3_eq(m->normals[m->nrm_idx[7]], 0, 1, 0));
            } else {
                assert_int_equal(o->material, 1);
                assert_int_equal(o->mesh->n_tris, 1);
                assert_null(o->mesh->nrm_idx);
            }
            break;
        default:
            fail_msg("unexpected object kind %d", (int)o->kind);
        }
    }
    assert_int_equal(n_mesh, 2);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A plain scan of an NFF file's text: spheres, cones, polygons and the triangles the
 * polygons make (k - 2 each).  Independent of the reader. */
typedef struct nff_counts { size_t s, c, p, tris; } nff_counts;
static nff_counts scan_nff(const char *text)
{
    nff_counts k = { 0, 0, 0, 0 };
    const char *q = text;
    while (*q) {
        const char *e = strchr(q, '\n');
        if (!strncmp(q, "s ", 2))
            k.s++;
        else if (!strncmp(q, "c ", 2) || !strncmp(q, "c\n", 2))
            k.c++;
        else if (!strncmp(q, "p ", 2) || !strncmp(q, "pp ", 3)) {
            long n = strtol(q + (q[1] == 'p' ? 3 : 2), NULL, 10);
            k.p++;
            k.tris += (size_t)(n - 2);
        }
        if (!e)
            break;
        q = e + 1;
    }
    return k;
}

static void check_nff_file(ut_context *ctx, const char *rel, size_t primitives)
{
    const char *path = th_shared(rel);
    char *text = (char *)th_slurp(path, NULL);
    nff_counts k = scan_nff(text);
    ut_scene *sc = load_path(ctx, path);
    ut_scene_info inf;
    ut_scene_get_info(sc, &inf);
    if (inf.spheres != k.s || inf.cones != k.c || inf.triangles != k.tris)
        fail_msg("%s: read %lu spheres %lu cones %lu triangles, the text has %lu %lu %lu", rel,
                 (unsigned long)inf.spheres, (unsigned long)inf.cones,
                 (unsigned long)inf.triangles, (unsigned long)k.s, (unsigned long)k.c,
                 (unsigned long)k.tris);
    assert_true(inf.has_camera);
    assert_true(inf.width == 512 || inf.width == 256);
    assert_true(inf.lights >= 1);
    assert_true(inf.has_background);
    /* fewer meshes than polygons: polygons are grouped by material */
    assert_true(inf.meshes <= inf.materials + 1);
    if (primitives)
        assert_int_equal(k.s + k.c + k.p, primitives);
    ut_scene_free(sc);
    free(text);
}

static void test_nff_shared_files(void **state)
{
    static const char *const names[] = { "balls", "gears", "jacks", "lattice", "mount", "rings",
                                         "shells", "sombrero", "teapot", "tetra", "tree" };
    /* data/README.md: the SPD benchmark sizes */
    static const struct { const char *file; size_t prims; } bench[] = {
        { "balls.nff", 7382 }, { "gears.nff", 9345 }, { "mount.nff", 8196 },
        { "rings.nff", 8401 }, { "teapot-s12.nff", 9264 }, { "tetra.nff", 4096 },
        { "tree.nff", 8191 } };
    ut_context *ctx = th_ctx();
    size_t i;
    char rel[128];
    (void)state;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(rel, sizeof rel, "data/nff/%s-s1.nff", names[i]);
        check_nff_file(ctx, rel, 0);
        snprintf(rel, sizeof rel, "data/nff/%s-s2.nff", names[i]);
        check_nff_file(ctx, rel, 0);
    }
    for (i = 0; i < sizeof bench / sizeof bench[0]; i++) {
        snprintf(rel, sizeof rel, "data/nff/bench/%s", bench[i].file);
        check_nff_file(ctx, rel, bench[i].prims);
    }
    ut_context_destroy(ctx);
}

/* The README: "teapot at size 1 holds 4 zero-area triangles"; they load (as triangles). */
static void test_nff_zero_area(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = load_path(ctx, th_shared("data/nff/teapot-s1.nff"));
    size_t i, t, zero = 0;
    (void)state;
    for (i = 0; i < sc->n_objects; i++) {
        const ut_mesh *m = sc->objects[i].mesh;
        if (sc->objects[i].kind != UT__OBJ_MESH)
            continue;
        for (t = 0; t < m->n_tris; t++) {
            ut_vec3d a = ut_v3d_from_f(m->positions[m->pos_idx[3 * t]]);
            ut_vec3d b = ut_v3d_from_f(m->positions[m->pos_idx[3 * t + 1]]);
            ut_vec3d c = ut_v3d_from_f(m->positions[m->pos_idx[3 * t + 2]]);
            ut_vec3d n = ut_v3d_cross(ut_v3d_sub(b, a), ut_v3d_sub(c, a));
            if (n.x == 0 && n.y == 0 && n.z == 0)
                zero++;
        }
    }
    assert_int_equal(zero, 4);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* ---- .bpt ---- */

/* A plain render of SPD balls (3 lights, scaled at load) is not saturated: at most 2 % of its
 * pixels are pure white (unscaled, 14 % were). */
static void test_nff_light_scaling(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_render_opts o;
    ut_image *img;
    size_t white = 0;
    int x, y;
    (void)state;
    assert_int_equal(ut_scene_load(ctx, "scenes/balls-s1.nff", &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.width = o.height = 96;
    o.mode = UT_MODE_RAY;
    img = th_image(ctx, 96, 96, UT_PIXEL_FORMAT_RGBAF32);
    assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
    for (y = 0; y < 96; y++)
        for (x = 0; x < 96; x++) {
            float p[4];
            ut_image_get(img, x, y, p);
            white += p[0] >= 1 && p[1] >= 1 && p[2] >= 1;
        }
    printf("  pure white: %lu of %d pixels\n", (unsigned long)white, 96 * 96);
    assert_true(white <= 96 * 96 / 50);
    ut_image_free(img);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

static void test_bpt_shared(void **state)
{
    static const struct { const char *rel; size_t n; } files[] = {
        { "data/teapot.bpt", 32 }, { "data/teacup.bpt", 26 }, { "data/teaspoon.bpt", 16 } };
    ut_context *ctx = th_ctx();
    size_t i, j;
    (void)state;
    for (i = 0; i < 3; i++) {
        ut_scene *sc = load_path(ctx, th_shared(files[i].rel));
        const ut__patch_set *ps;
        ut_scene_info inf;
        ut_scene_get_info(sc, &inf);
        assert_int_equal(inf.patch_sets, 1);
        assert_int_equal(inf.patches, files[i].n);
        assert_int_equal(sc->n_objects, 1);
        ps = &sc->objects[0].patches;
        assert_int_equal(ps->n, files[i].n);
        assert_int_equal(ps->n_cp, 16 * files[i].n);
        for (j = 0; j < ps->n; j++) {
            assert_int_equal(ps->du[j], 3);
            assert_int_equal(ps->dv[j], 3);
            assert_int_equal(ps->first[j], 16 * j);
        }
        if (i == 0)    /* the file's first point: "1.4 0.0 2.4" */
            assert_true(ps->cp[0].x == 1.4 && ps->cp[0].y == 0 && ps->cp[0].z == 2.4);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

static void test_bpt_degrees(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc;
    const ut__patch_set *ps;
    (void)state;
    sc = th_load_ok(ctx, "a.bpt", "2\n1 2\n0 0 0 1 0 0 2 0 0\n0 1 0 1 1 0 2 1 0\n"
                               "1 1\n0 0 5\n1 0 5\n0 1 5\n1 1 -5e-1\n");
    ps = &sc->objects[0].patches;
    assert_int_equal(ps->n, 2);
    assert_int_equal(ps->du[0], 1);
    assert_int_equal(ps->dv[0], 2);
    assert_int_equal(ps->first[1], 6);
    assert_int_equal(ps->n_cp, 10);
    assert_true(ps->cp[5].x == 2 && ps->cp[5].y == 1);
    assert_true(ps->cp[9].z == -0.5);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* A scene file of 1 MiB or more is mapped, not read: an OBJ of exactly 2 MiB (a page
 * multiple, so nothing follows its last byte in the mapping) ending in a face with no
 * newline loads with the counts and bounds it was written with, and as the same bytes
 * loaded from memory do. */
static void test_mapped_file(void **state)
{
    const size_t size = (size_t)2 << 20;
    const char *dir = th_fresh_dir("mapped");
    const char *path = th_join(dir, "big.obj");
    ut_context *ctx = th_ctx();
    char *text = malloc(size);
    size_t n = 0;
    int i, pad;
    ut_scene *a, *b = NULL;
    ut_scene_info ia, ib;
    FILE *f;
    (void)state;
    assert_non_null(text);
    for (i = 0; i < 40000; i++)
        n += (size_t)sprintf(text + n, "v %d.5 %d 0.25\n", i % 200, i / 200);
    for (i = 0; i + 201 < 40000 && n + 64 < size - 32; i += 2)
        n += (size_t)sprintf(text + n, "f %d %d %d\n", i + 1, i + 2, i + 202);
    pad = (int)(size - n - strlen("f 1 2 3") - 2);
    text[n++] = '#';
    memset(text + n, 'x', (size_t)pad);
    n += (size_t)pad;
    text[n++] = '\n';
    memcpy(text + n, "f 1 2 3", 7);
    n += 7;
    assert_int_equal(n, size);
    assert_non_null(f = fopen(path, "wb"));
    assert_int_equal(fwrite(text, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
    a = load_path(ctx, path);
    assert_int_equal(ut_scene_load_memory(ctx, "big.obj", text, n, &b), UT_OK);
    ut_scene_get_info(a, &ia);
    ut_scene_get_info(b, &ib);
    assert_true(ia.triangles > 1000);
    assert_int_equal(ia.triangles, ib.triangles);
    assert_true(ia.bounds_min.x == 0.5 && ia.bounds_max.x == 199.5);
    assert_true(ia.bounds_max.y == 199 && ia.bounds_min.z == 0.25);
    assert_memory_equal(&ia.bounds_min, &ib.bounds_min, sizeof ia.bounds_min);
    assert_memory_equal(&ia.bounds_max, &ib.bounds_max, sizeof ia.bounds_max);
    ut_scene_free(a);
    ut_scene_free(b);
    free(text);
    th_remove_tree(dir);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tri_values),
        cmocka_unit_test(test_idx_labels),
        cmocka_unit_test(test_obj_index_forms),
        cmocka_unit_test(test_obj_index_digits),
        cmocka_unit_test(test_obj_spot),
        cmocka_unit_test(test_nff_values),
        cmocka_unit_test(test_nff_shared_files),
        cmocka_unit_test(test_nff_zero_area),
        cmocka_unit_test(test_nff_light_scaling),
        cmocka_unit_test(test_bpt_shared),
        cmocka_unit_test(test_bpt_degrees),
        cmocka_unit_test(test_mapped_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
