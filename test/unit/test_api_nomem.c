/* test/unit/test_api_nomem.c: the allocation-failure sweep.  For every public operation (each
 * scene format loaded, each render mode, path, visibility and engine built in, tessellation,
 * mesh and image output, image input, scene building, volumes: their formats, renders and
 * isosurfaces), the N-th allocation through the
 * context's hooks fails, for N = 1, 2, ... until the operation makes fewer than N allocation
 * calls (every N: no stride).  Each failure must return UT_ERR_NOMEM with a message that says
 * so, leave no half-built output (out pointer NULL, no file, not even a temporary), and leak
 * nothing: after ut_context_destroy, no block or byte is live (th_counting).  An operation may
 * also succeed with its N-th allocation failed (a fallback, such as the immediate render's
 * full-frame depth buffer); then its output must equal that of a run with nothing failing
 * (the scene's counts, the image's bytes, the mesh's size).  Inputs are set up with the hooks
 * disarmed, in a fresh context for each N, so that every N sees the same sequence of
 * allocations (one worker thread, except where a case says).  Allocations that libpng,
 * OpenEXR, assimp, the OpenCL driver and open_memstream make themselves do not go through the
 * hooks and are not failed here (make SAN=1 check looks for their leaks). */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* One sweep: the counting allocator, the context of this N (0: the reference run, nothing
 * failing), a directory for files and what the reference run made (as bytes). */
typedef struct sweep {
    th_counting   cnt;
    ut_context   *ctx;
    long          n;
    const char   *dir;
    unsigned char ref[12 * 10 * 16];
    size_t        ref_n;
} sweep;

/* The output of a successful run, p[0 .. n): the reference run keeps it, every other run
 * must give the same bytes (a fallback changes how, not what). */
static void same_as_reference(sweep *sw, const void *p, size_t n)
{
    assert_true(n <= sizeof sw->ref);
    if (sw->n == 0) {
        memcpy(sw->ref, p, n);
        sw->ref_n = n;
        return;
    }
    assert_int_equal(n, sw->ref_n);
    assert_memory_equal(p, sw->ref, n);
}

static void arm(sweep *sw) { th_counting_arm(&sw->cnt, sw->n); }
static void disarm(sweep *sw) { th_counting_arm(&sw->cnt, 0); }

typedef ut_status (*op_fn)(sweep *sw, const void *arg);

/* Sweep op(sw, arg) over N; returns the number of allocation calls the op made. */
static long run_sweep(const char *name, op_fn op, const void *arg, int threads)
{
    sweep sw;
    long failures = 0, fallbacks = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    memset(&sw, 0, sizeof sw);
    sw.dir = th_fresh_dir(name);
    for (sw.n = 0;; sw.n++) {
        ut_status st;
        bool hit;
        size_t bytes;
        sw.ctx = th_counting_ctx(&sw.cnt, threads);
        st = op(&sw, arg);
        disarm(&sw);
        hit = sw.cnt.failed;
        if (sw.n == 0 && st != UT_OK)
            fail_msg("%s: %s '%s' with no allocation failing", name, ut_status_name(st),
                     ut_last_error(sw.ctx));
        if (st != UT_OK) {
            const char *msg = ut_last_error(sw.ctx);
            if (!hit || st != UT_ERR_NOMEM || !strstr(msg, "memory"))
                fail_msg("%s: allocation %ld failing (%s): %s '%s'", name, sw.n,
                         hit ? "hit" : "not reached", ut_status_name(st), msg);
            failures++;
        } else if (hit) {
            fallbacks++;
        }
        ut_context_destroy(sw.ctx);
        if (th_counting_live(&sw.cnt, &bytes) != 0 || bytes != 0)
            fail_msg("%s: allocation %ld failing: %ld blocks (%lu bytes) leaked", name, sw.n,
                     sw.cnt.live, (unsigned long)bytes);
        th_counting_fini(&sw.cnt);
        if (th_count_entries(sw.dir) != 0)
            fail_msg("%s: allocation %ld failing: a file was left behind", name, sw.n);
        if (sw.n > 0 && !hit)
            break;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    print_message("  %-22s %4ld allocations: %ld failed cleanly, %ld fell back (%.0f ms)\n",
                  name, sw.n - 1, failures, fallbacks,
                  (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6);
    assert_true(sw.n > 1);                 /* the operation allocates: the sweep tested it */
    th_remove_tree(sw.dir);
    return sw.n - 1;
}

/* ---- scene loads ------------------------------------------------------------------------ */

static ut_status op_load_file(sweep *sw, const void *arg)
{
    ut_scene *sc = (ut_scene *)1;
    ut_scene_info inf;
    ut_status st;
    arm(sw);
    st = ut_scene_load(sw->ctx, arg, &sc);
    disarm(sw);
    if (st != UT_OK) {
        assert_null(sc);
        return st;
    }
    ut_scene_get_info(sc, &inf);
    assert_true(inf.objects > 0 || ut_scene_volume_count(sc) > 0);
    same_as_reference(sw, &inf, sizeof inf);
    ut_scene_free(sc);
    return st;
}

/* A memory load: arg is "NAME\nTEXT". */
static ut_status op_load_memory(sweep *sw, const void *arg)
{
    const char *text = strchr(arg, '\n') + 1;
    char name[64];
    ut_scene *sc = (ut_scene *)1;
    ut_scene_info inf;
    ut_status st;
    snprintf(name, sizeof name, "%.*s", (int)(text - 1 - (const char *)arg), (const char *)arg);
    arm(sw);
    st = ut_scene_load_memory(sw->ctx, name, text, strlen(text), &sc);
    disarm(sw);
    if (st != UT_OK) {
        assert_null(sc);
        return st;
    }
    ut_scene_get_info(sc, &inf);
    assert_true(inf.objects > 0 || ut_scene_volume_count(sc) > 0);
    same_as_reference(sw, &inf, sizeof inf);
    ut_scene_free(sc);
    return st;
}

static void test_load(void **state)
{
    /* the tests run from the repository root */
    static const char *const files[] = {
        "scenes/cube.tri", "scenes/cube.utah",
        "scenes/balls-s1.nff", "scenes/teapot.bpt",
        "scenes/tube.utah",
        "test/fuzz/seeds/idx/loose.idx", "test/fuzz/seeds/obj/forms.obj",
        "test/fuzz/seeds/ply/pyramid_ascii.ply",
        "test/fuzz/seeds/ply/pyramid_le.ply",
        "test/fuzz/seeds/stl/pyramid_ascii.stl",
        "test/fuzz/seeds/stl/pyramid_binary.stl",
        "test/fuzz/seeds/off/pyramid_facecol.off",
        "test/fuzz/seeds/utah/curves_surfaces.utah",
        "test/fuzz/seeds/nrrd/raw.nrrd", "test/fuzz/seeds/nrrd/gzip.nrrd",
        "test/fuzz/seeds/mhd/local.mhd",
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        if (strstr(files[i], "gzip") && !ut_feature_available(UT_FEATURE_PNG)) {
            print_message("SKIP: test_api_nomem: %s needs zlib, which comes with libpng\n",
                          files[i]);
            continue;
        }
        run_sweep(strrchr(files[i], '/') + 1, op_load_file, files[i], 1);
    }
    run_sweep("mem.obj", op_load_memory,
              "a.obj\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n", 1);
    run_sweep("mem fields", op_load_memory, "a.utah\nfield sphere 5\nfield marschner-lobb 4 "
              "3 2\ntransfer 0 0 0 0 0\ntransfer 1 1 1 1 1\n", 1);
    if (ut_feature_available(UT_FEATURE_ASSIMP))
        run_sweep("mem.raw (assimp)", op_load_memory, "a.raw\n0 0 0 1 0 0 0 1 0\n", 1);
}

/* ---- renders ---------------------------------------------------------------------------- */

typedef struct render_case {
    const char     *name;
    const char     *scene;            /* a file, or NULL: scenes/cube.utah and two spheres */
    ut_render_opts  o;
    int             threads;
    ut_pixel_format fmt;              /* 0: RGBA8 */
} render_case;

/* scenes/cube.utah with a mirror sphere and a glass one (secondary rays in ray mode). */
static ut_scene *render_scene(ut_context *ctx, const char *file)
{
    ut_scene *sc = NULL;
    ut_material m = ut_material_default();
    int mirror, glass;
    assert_int_equal(ut_scene_load(ctx, file ? file : "scenes/cube.utah", &sc), UT_OK);
    if (file)
        return sc;
    m.ks = 0.5f;
    assert_int_equal(ut_scene_add_material(sc, &m, &mirror), UT_OK);
    m.ks = 0.2f;
    m.transmit = 0.6f;
    m.ior = 1.5f;
    assert_int_equal(ut_scene_add_material(sc, &m, &glass), UT_OK);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(0.9, 0.3, 0.9), 0.4, mirror, NULL), UT_OK);
    assert_int_equal(ut_scene_add_sphere(sc, ut_v3d(-0.9, 0.2, 0.9), 0.3, glass, NULL), UT_OK);
    return sc;
}

static ut_status op_render(sweep *sw, const void *arg)
{
    const render_case *rc = arg;
    ut_scene *sc = render_scene(sw->ctx, rc->scene);
    ut_image *img = th_image(sw->ctx, 12, 10, rc->fmt ? rc->fmt : UT_PIXEL_FORMAT_RGBA8);
    ut_render_opts o = rc->o;
    ut_render_stats stats;
    ut_status st;
    o.width = 12;
    o.height = 10;
    arm(sw);
    st = ut_render(sw->ctx, sc, &o, img, &stats);
    disarm(sw);
    if (st == UT_OK) {           /* whole: the scene covers pixels (no background-only image) */
        float c[4], bg[4];
        int x, y, differ = 0;
        ut_image_get(img, 0, 0, bg);
        for (y = 0; y < 10; y++)
            for (x = 0; x < 12; x++) {
                ut_image_get(img, x, y, c);
                differ += memcmp(c, bg, sizeof c) != 0;
            }
        assert_true(differ > 0);
        same_as_reference(sw, ut_image_cdata(img), 10 * ut_image_stride(img));
    }
    ut_image_free(img);
    ut_scene_free(sc);
    return st;
}

/* A textured scene in its own folder: a 4 x 4 PPM texture on a quad with uvs. */
static const char *texture_scene(void)
{
    static char path[512];
    const char *dir = th_fresh_dir("nomem_texture");
    ut_context *ctx = th_ctx();
    ut_image *img = th_pattern8(ctx, 4, 4);
    FILE *f;
    assert_int_equal(ut_image_write(img, th_join(dir, "t.ppm"), NULL), UT_OK);
    ut_image_free(img);
    ut_context_destroy(ctx);
    assert_non_null(f = fopen(th_join(dir, "quad.obj"), "w"));
    fputs("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
          "f 1/1 2/2 3/3 4/4\n", f);
    fclose(f);
    snprintf(path, sizeof path, "%s", th_join(dir, "tex.utah"));
    assert_non_null(f = fopen(path, "w"));
    fputs("camera from 0 0 4 at 0 0 0 up 0 1 0 angle 40\nlight point 1 2 4\n"
          "texture t t.ppm filter area\nmaterial m color 1 1 1 texture t\n"
          "use m\ninclude quad.obj\n", f);
    fclose(f);
    return path;
}

/* A volume scene: a sphere field and a transfer function, in its own folder. */
static const char *volume_scene(void)
{
    static char path[512];
    const char *dir = th_fresh_dir("nomem_volume");
    FILE *f;
    snprintf(path, sizeof path, "%s", th_join(dir, "vol.utah"));
    assert_non_null(f = fopen(path, "w"));
    fputs("camera from 0 0 4 at 0 0 0 up 0 1 0 angle 40\nlight point 1 2 4\n"
          "field sphere 9 radius 0.8\ntransfer -1 0 0 0 0\ntransfer 0.8 1 0.5 0.2 0.6\n", f);
    fclose(f);
    return path;
}

static ut_status op_isosurface(sweep *sw, const void *arg)
{
    ut_scene *sc = render_scene(sw->ctx, arg);
    ut_mesh *m = (ut_mesh *)1;
    ut_mesh_desc d;
    ut_status st;
    arm(sw);
    st = ut_scene_isosurface(sw->ctx, sc, 0, 0.0, &m);
    disarm(sw);
    if (st == UT_OK) {
        ut_mesh_get(m, &d);
        assert_true(d.n_tris > 0);
        same_as_reference(sw, &d.n_tris, sizeof d.n_tris);
        ut_mesh_free(m);
    } else {
        assert_null(m);
    }
    ut_scene_free(sc);
    return st;
}

static void test_volume(void **state)
{
    render_case cases[] = {
        { "volume composite", NULL, { .mode = UT_MODE_VOLUME }, 1, 0 },
        { "volume mip, 2 threads", NULL, { .mode = UT_MODE_VOLUME,
                                           .volume.method = UT_VOLUME_MIP }, 2, 0 },
        { "volume iso ref", NULL, { .mode = UT_MODE_VOLUME, .volume.method = UT_VOLUME_ISO,
                                    .raster.path = UT_PATH_REF }, 1, 0 },
    };
    const char *vol = volume_scene();
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cases[i].scene = vol;
        run_sweep(cases[i].name, op_render, &cases[i], cases[i].threads);
    }
    run_sweep("isosurface", op_isosurface, vol, 1);
}

static void test_render(void **state)
{
    render_case cases[] = {
        { "flat", NULL, { .mode = UT_MODE_FLAT }, 1, 0 },
        { "flat, 2 threads", NULL, { .mode = UT_MODE_FLAT }, 2, 0 },
        { "gouraud", NULL, { .mode = UT_MODE_GOURAUD }, 1, 0 },
        { "phong, float image", NULL, { .mode = UT_MODE_PHONG }, 1, UT_PIXEL_FORMAT_RGBAF32 },
        { "unlit", NULL, { .mode = UT_MODE_UNLIT }, 1, 0 },
        { "wire", NULL, { .mode = UT_MODE_WIRE, .lines.depth_cue = true }, 1, 0 },
        { "hidden", NULL, { .mode = UT_MODE_HIDDEN, .lines.depth_cue = true }, 1, 0 },
        { "hidden zbuffer", NULL, { .mode = UT_MODE_HIDDEN, .lines.method = UT_LINES_ZBUFFER },
          1, 0 },
        { "fixed", NULL, { .mode = UT_MODE_GOURAUD, .raster.path = UT_PATH_FIXED }, 1, 0 },
        { "painter", NULL, { .raster.visibility = UT_VISIBILITY_PAINTER }, 1, 0 },
        { "bsp", NULL, { .raster.visibility = UT_VISIBILITY_BSP,
                         .raster.bsp_root = UT_BSP_ROOT_FEWEST_SPLITS }, 1, 0 },
        { "ref", NULL, { .mode = UT_MODE_PHONG, .raster.path = UT_PATH_REF }, 1, 0 },
        { "ss2 tent3 alpha", NULL, { .raster.supersample = 2, .raster.filter = UT_FILTER_TENT3,
                                     .alpha = true }, 1, 0 },
        { "rgb555 tms34020", NULL, { .fb.format = UT_FB_FORMAT_RGB555, .fb.dither = true,
                                     .fb.hw = UT_HW_TMS34020 }, 1, 0 },
        { "sgi-gtx", NULL, { .fb.hw = UT_HW_SGI_GTX }, 1, 0 },
        { "i860", NULL, { .mode = UT_MODE_GOURAUD, .fb.hw = UT_HW_I860 }, 1, 0 },
        { "ray bvh", NULL, { .mode = UT_MODE_RAY }, 1, 0 },
        { "ray grid", NULL, { .mode = UT_MODE_RAY, .ray.accel = UT_ACCEL_GRID }, 1, 0 },
        { "ray none, alpha", NULL, { .mode = UT_MODE_RAY, .ray.accel = UT_ACCEL_NONE,
                                     .alpha = true }, 1, 0 },
        { "textured phong", NULL, { .mode = UT_MODE_PHONG }, 1, 0 },
        { "textured ray", NULL, { .mode = UT_MODE_RAY }, 1, 0 },
    };
    const char *tex = texture_scene();
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        if (!strncmp(cases[i].name, "textured", 8))
            cases[i].scene = tex;
        run_sweep(cases[i].name, op_render, &cases[i], cases[i].threads);
    }
}

/* --engine cl, where a device is there (else a printed skip). */
static void test_render_cl(void **state)
{
    render_case cases[] = {
        { "cl flat", NULL, { .mode = UT_MODE_FLAT, .engine.kind = UT_ENGINE_CL }, 1, 0 },
        { "cl ray", NULL, { .mode = UT_MODE_RAY, .engine.kind = UT_ENGINE_CL }, 1, 0 },
    };
    ut_context *ctx = th_ctx();
    size_t n = 0, i;
    ut_status st = ut_cl_devices(ctx, NULL, 0, &n);
    (void)state;
    ut_context_destroy(ctx);
    if (st != UT_OK || n == 0) {
        printf("SKIP: test_api_nomem: no OpenCL device for --engine cl\n");
        skip();
    }
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++)
        run_sweep(cases[i].name, op_render, &cases[i], cases[i].threads);
}

/* ---- tessellation and meshes ------------------------------------------------------------ */

static ut_status op_tessellate(sweep *sw, const void *arg)
{
    ut_scene *sc = NULL;
    ut_mesh *m = (ut_mesh *)1;
    ut_tess_opts o;
    ut_tess_stats s;
    ut_mesh_desc d;
    ut_status st;
    memset(&o, 0, sizeof o);
    o.tess = arg ? 0 : 3;             /* arg: adaptive (a coarse tolerance), measured */
    o.tol = arg ? 0.05 : 0;
    o.measure = arg != NULL;
    /* uniform: the 32 patches of the teapot; adaptive and measured: two of them */
    assert_int_equal(ut_scene_load(sw->ctx, arg ? "test/fuzz/seeds/bpt/teapot2.bpt"
                                                : "scenes/teapot.bpt", &sc), UT_OK);
    arm(sw);
    st = ut_scene_tessellate(sw->ctx, sc, &o, &m, &s);
    disarm(sw);
    if (st == UT_OK) {
        size_t counts[2];
        ut_mesh_get(m, &d);
        assert_true(d.n_tris > 0 && d.n_tris == s.triangles);
        counts[0] = d.n_tris;
        counts[1] = d.n_positions;
        same_as_reference(sw, counts, sizeof counts);
    } else {
        assert_null(m);
    }
    ut_mesh_free(m);
    ut_scene_free(sc);
    return st;
}

static const ut_vec3f quad_p[4] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0.5f }, { 0, 1, 0 } };
static const uint32_t quad_i[6] = { 0, 1, 2, 0, 2, 3 };

static ut_mesh *quad(ut_context *ctx)
{
    ut_mesh_desc d;
    ut_mesh *m = NULL;
    memset(&d, 0, sizeof d);
    d.n_positions = 4;
    d.positions = quad_p;
    d.n_tris = 2;
    d.pos_idx = quad_i;
    assert_int_equal(ut_mesh_create(ctx, &d, &m), UT_OK);
    return m;
}

/* arg 0: ut_mesh_create; 1: ut_mesh_smooth_normals; 2: ut_mesh_write_obj. */
static ut_status op_mesh(sweep *sw, const void *arg)
{
    int what = *(const int *)arg;
    ut_mesh *m = what ? quad(sw->ctx) : NULL, *out = (ut_mesh *)1;
    ut_mesh_desc d;
    ut_status st;
    memset(&d, 0, sizeof d);
    d.n_positions = 4;
    d.positions = quad_p;
    d.n_tris = 2;
    d.pos_idx = quad_i;
    arm(sw);
    if (what == 0)
        st = ut_mesh_create(sw->ctx, &d, &out);
    else if (what == 1)
        st = ut_mesh_smooth_normals(m, 180, &out);
    else
        st = ut_mesh_write_obj(sw->ctx, m, th_join(sw->dir, "m.obj"));
    disarm(sw);
    if (what == 2) {
        assert_int_equal(th_count_entries(sw->dir), st == UT_OK ? 1 : 0);
        remove(th_join(sw->dir, "m.obj"));
    } else if (st == UT_OK) {
        ut_mesh_get(out, &d);
        assert_int_equal(d.n_tris, 2);
        assert_true(what == 0 || d.n_normals > 0);
        ut_mesh_free(out);
    } else {
        assert_null(out);
    }
    ut_mesh_free(m);
    return st;
}

static void test_geom(void **state)
{
    static const int create = 0, smooth = 1, write = 2;
    (void)state;
    run_sweep("tessellate uniform", op_tessellate, NULL, 1);
    run_sweep("tessellate measured", op_tessellate, "adaptive", 1);
    run_sweep("mesh create", op_mesh, &create, 1);
    run_sweep("mesh smooth normals", op_mesh, &smooth, 1);
    run_sweep("mesh write obj", op_mesh, &write, 1);
}

/* ---- images ----------------------------------------------------------------------------- */

/* Write (ut_image_write) or encode a 5 x 3 image as file name arg (its extension the
 * format); a failed write leaves no file, a failed encode no buffer. */
static ut_status op_image_write(sweep *sw, const void *arg)
{
    const char *name = arg;
    bool encode = !strncmp(name, "enc.", 4);
    ut_image *img = th_gradient_hdr(sw->ctx, 5, 3);
    ut_write_opts o;
    void *data = (void *)1;
    size_t size = 9;
    ut_status st;
    memset(&o, 0, sizeof o);
    o.format = ut_file_format_from_path(name);
    o.png_alpha = true;
    arm(sw);
    st = encode ? ut_image_encode(img, &o, &data, &size)
                : ut_image_write(img, th_join(sw->dir, name), &o);
    disarm(sw);
    if (encode && st == UT_OK) {
        assert_true(data != NULL && size > 0);
        ut_buffer_free(sw->ctx, data);
    } else if (encode) {
        assert_null(data);
        assert_int_equal(size, 0);
    } else {
        assert_int_equal(th_count_entries(sw->dir), st == UT_OK ? 1 : 0);
        remove(th_join(sw->dir, name));
    }
    ut_image_free(img);
    return st;
}

/* Read file arg (a .rgbx is read as 5 x 3). */
static ut_status op_image_read(sweep *sw, const void *arg)
{
    const char *path = arg;
    ut_image *img = (ut_image *)1;
    ut_status st;
    arm(sw);
    st = strstr(path, ".rgbx") ? ut_image_read_rgbx(sw->ctx, path, 5, 3, &img)
                                : ut_image_read(sw->ctx, path, &img);
    disarm(sw);
    if (st == UT_OK) {
        assert_true(ut_image_width(img) > 0);
        ut_image_free(img);
    } else {
        assert_null(img);
    }
    return st;
}

/* arg 0: ut_image_create; 1: ut_image_convert; 2: ut_image_diff; 3: ut_image_wrap. */
static ut_status op_image(sweep *sw, const void *arg)
{
    int what = *(const int *)arg;
    ut_image *a = what ? th_pattern8(sw->ctx, 6, 4) : NULL, *out = (ut_image *)1;
    ut_image *b = what == 2 ? th_gradient_hdr(sw->ctx, 6, 4) : NULL;
    float px[6 * 4 * 4];
    ut_diff d;
    ut_status st;
    arm(sw);
    if (what == 0)
        st = ut_image_create(sw->ctx, 6, 4, UT_PIXEL_FORMAT_RGB565, &out);
    else if (what == 1)
        st = ut_image_convert(a, UT_PIXEL_FORMAT_RGBAF32, &out);
    else if (what == 2)
        st = ut_image_diff(a, b, &d);
    else
        st = ut_image_wrap(sw->ctx, 6, 4, UT_PIXEL_FORMAT_RGBAF32, px, 0, &out);
    disarm(sw);
    if (what == 2) {
        assert_true(st != UT_OK || d.pixels_differing > 0);
    } else if (st == UT_OK) {
        assert_int_equal(ut_image_width(out), 6);
        ut_image_free(out);
    } else {
        assert_null(out);
    }
    ut_image_free(a);
    ut_image_free(b);
    return st;
}

static void test_images(void **state)
{
    static const char *const writes[] = { "a.ppm", "a.rgbx", "a.png", "a.exr",
                                          "enc.ppm", "enc.rgbx", "enc.png", "enc.exr" };
    static const char *const reads[] = { "test/fuzz/seeds/ppm/rgb8_2x2.ppm",
                                         "test/fuzz/seeds/ppm/maxval65535.ppm",
                                         "test/fuzz/seeds/png/rgba16_3x2.png",
                                         "test/fuzz/seeds/png/palette_trns_4x1.png",
                                         "test/fuzz/seeds/exr/cube.exr", NULL };
    static const int create = 0, convert = 1, diff = 2, wrap = 3;
    char rgbx[512];
    size_t i;
    (void)state;
    for (i = 0; i < sizeof writes / sizeof writes[0]; i++) {
        ut_file_format f = ut_file_format_from_path(writes[i]);
        if ((f == UT_FILE_FORMAT_PNG && !ut_feature_available(UT_FEATURE_PNG)) ||
            (f == UT_FILE_FORMAT_EXR && !ut_feature_available(UT_FEATURE_EXR)))
            continue;
        run_sweep(writes[i], op_image_write, writes[i], 1);
    }
    {   /* a raw file to read back */
        ut_context *ctx = th_ctx();
        ut_image *img = th_pattern8(ctx, 5, 3);
        snprintf(rgbx, sizeof rgbx, "%s", th_join(th_fresh_dir("nomem_rgbx"), "a.rgbx"));
        assert_int_equal(ut_image_write(img, rgbx, NULL), UT_OK);
        ut_image_free(img);
        ut_context_destroy(ctx);
    }
    for (i = 0; i < sizeof reads / sizeof reads[0]; i++) {
        const char *path = reads[i] ? reads[i] : rgbx;
        ut_file_format f = ut_file_format_from_path(path);
        if ((f == UT_FILE_FORMAT_PNG && !ut_feature_available(UT_FEATURE_PNG)) ||
            (f == UT_FILE_FORMAT_EXR && !ut_feature_available(UT_FEATURE_EXR)))
            continue;
        run_sweep(strrchr(path, '/') + 1, op_image_read, path, 1);
    }
    run_sweep("image create", op_image, &create, 1);
    run_sweep("image convert", op_image, &convert, 1);
    run_sweep("image diff", op_image, &diff, 1);
    run_sweep("image wrap", op_image, &wrap, 1);
}

/* ---- building scenes -------------------------------------------------------------------- */

/* One scene built through the API: materials, a mesh, spheres, lights, a camera, textures of
 * every filter, a crease change (normals generated again), a transform. */
static ut_status op_build(sweep *sw, const void *arg)
{
    static const ut_tex_filter filters[] = { UT_TEX_FILTER_NEAREST, UT_TEX_FILTER_BILINEAR,
                                             UT_TEX_FILTER_TRILINEAR, UT_TEX_FILTER_AREA };
    ut_mesh *m = quad(sw->ctx);
    ut_image *tex = th_pattern8(sw->ctx, 8, 8);
    ut_material mat = ut_material_default();
    ut_light l;
    ut_camera cam;
    ut_mat4d r = ut_m4d_rotate_y(30);
    ut_scene *sc = (ut_scene *)1;
    ut_status st;
    int i, mi = -1, ti = -1;
    (void)arg;
    memset(&l, 0, sizeof l);
    l.position = ut_v3d(1, 2, 3);
    l.color = ut_v3f_from_d(ut_v3d(1, 1, 1));
    memset(&cam, 0, sizeof cam);
    cam.from = ut_v3d(0, 0, 5);
    cam.up = ut_v3d(0, 1, 0);
    cam.fov_deg = 40;
    cam.hither = 0.1;
    cam.yon = 100;
    arm(sw);
    st = ut_scene_create(sw->ctx, &sc);
    if (st != UT_OK) {
        disarm(sw);
        assert_null(sc);
        goto done;
    }
    for (i = 0; st == UT_OK && i < 4; i++) {
        ut_texture_opts to = { filters[i], UT_TEX_WRAP_CLAMP, i == 1 };
        if ((st = ut_scene_add_material(sc, &mat, &mi)) == UT_OK &&
            (st = ut_scene_add_texture(sc, tex, &to, &ti)) == UT_OK)
            st = ut_scene_set_material_texture(sc, mi, ti);
    }
    if (st == UT_OK)
        st = ut_scene_add_mesh(sc, m, mi, &r);
    if (st == UT_OK)
        st = ut_scene_add_sphere(sc, ut_v3d(0, 0, 0), 1, -1, NULL);
    if (st == UT_OK)
        st = ut_scene_add_light(sc, &l);
    if (st == UT_OK)
        st = ut_scene_set_camera(sc, &cam);
    if (st == UT_OK)
        st = ut_scene_set_crease(sc, 30);
    if (st == UT_OK)
        st = ut_scene_transform_objects(sc, &r);
    disarm(sw);
    ut_scene_free(sc);
done:
    ut_image_free(tex);
    ut_mesh_free(m);
    return st;
}

static void test_build(void **state)
{
    (void)state;
    run_sweep("scene build", op_build, NULL, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_load),
        cmocka_unit_test(test_render),
        cmocka_unit_test(test_volume),
        cmocka_unit_test(test_render_cl),
        cmocka_unit_test(test_geom),
        cmocka_unit_test(test_images),
        cmocka_unit_test(test_build),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    th_remove_tree(th_tmpdir());
    return rc;
}
