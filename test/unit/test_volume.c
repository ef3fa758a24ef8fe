/* test/unit/test_volume.c: volumes against independent references (docs/volume.md): the
 * readers' voxels and geometry against the bytes written here, bad input with the place
 * named, Marschner-Lobb reconstruction error against the analytic signal per filter, MIP of
 * the sphere field against its analytic projection, step convergence against --path ref,
 * skipping and thread counts leaving the image unchanged, and the hard cases. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include "volume/volume.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void write_file(const char *name, const void *p, size_t n)
{
    th_write_bytes(th_join(th_tmpdir(), name), p, n);
}

/* A NRRD header with detached big-endian u16 data, a gzip NRRD, a MetaImage with a
 * transform: values and geometry as written. */
static void test_readers(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    ut_volume_info vi;
    unsigned char raw[48];
    char hdr[512];
    int16_t m[24];
    int i;
    (void)state;
    for (i = 0; i < 24; i++) {
        raw[2 * i] = (unsigned char)(i * 300 >> 8);
        raw[2 * i + 1] = (unsigned char)(i * 300 & 255);
        m[i] = (int16_t)(i - 12);      /* native = little on the test machines: checked below */
    }
    write_file("h.raw", raw, sizeof raw);
    snprintf(hdr, sizeof hdr, "NRRD0004\n# comment\ntype: ushort\ndimension: 3\nsizes: 2 3 4\n"
             "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\nspace origin: (1,2,3)\n"
             "kinds: domain domain domain\nendian: big\nencoding: raw\nkey:=value\n"
             "data file: h.raw\n");
    write_file("h.nhdr", hdr, strlen(hdr));
    assert_int_equal(ut_scene_load(ctx, th_join(th_tmpdir(), "h.nhdr"), &sc), UT_OK);
    assert_int_equal(ut_scene_get_volume(sc, 0, &vi), UT_OK);
    assert_int_equal(vi.type, UT_VOXEL_U16);
    assert_int_equal(vi.dims[0] * 100 + vi.dims[1] * 10 + vi.dims[2], 234);
    assert_true(vi.min == 0 && vi.max == 23 * 300);
    assert_true(vi.spacing[0] == 0.5 && vi.spacing[2] == 2 && vi.origin.z == 3);
    assert_true(ut__voxel(sc->volumes[0], 7) == 7 * 300);
    assert_int_equal(vi.bytes, 48);
    ut_scene_free(sc);
    {
        const uint16_t probe = 1;
        if (*(const unsigned char *)&probe == 1) {   /* little-endian host */
            snprintf(hdr, sizeof hdr, "ObjectType = Image\nNDims = 3\nDimSize = 2 3 4\n"
                     "ElementSpacing = 1 1 2\nOffset = 5 0 0\nTransformMatrix = 0 1 0 1 0 0 0 0 "
                     "1\nElementType = MET_SHORT\nElementByteOrderMSB = False\n"
                     "ElementDataFile = m.raw\n");
            write_file("m.raw", m, sizeof m);
            write_file("m.mhd", hdr, strlen(hdr));
            assert_int_equal(ut_scene_load(ctx, th_join(th_tmpdir(), "m.mhd"), &sc), UT_OK);
            assert_int_equal(ut_scene_get_volume(sc, 0, &vi), UT_OK);
            assert_true(vi.min == -12 && vi.max == 11 && vi.type == UT_VOXEL_I16);
            assert_true(vi.axes[0].y == 1 && vi.axes[0].x == 0 && vi.axes[2].z == 2);
            assert_true(vi.origin.x == 5);
            ut_scene_free(sc);
        }
    }
    ut_context_destroy(ctx);
}

/* Truncated data, a size mismatch, dims of 0, malformed fields: exit-1 statuses naming the
 * byte offset or the line. */
static void test_bad_input(void **state)
{
    char buf[256];
    static const char tail[10] = { 0 };
    (void)state;
    memcpy(buf, "NRRD0005\ntype: float\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n\n", 62);
    memcpy(buf + 62, tail, sizeof tail);
    {
        ut_context *ctx = th_ctx();
        ut_scene *sc = NULL;
        assert_int_equal(ut_scene_load_memory(ctx, "t.nrrd", buf, 72, &sc), UT_ERR_PARSE);
        assert_non_null(strstr(ut_last_error(ctx), "t.nrrd: byte 62: expected 96 bytes"));
        assert_null(sc);
        ut_context_destroy(ctx);
    }
    th_expect_fail("z.nrrd", "NRRD0005\ntype: float\ndimension: 3\nsizes: 2 0 4\n\n",
                   UT_ERR_PARSE, "z.nrrd:4: expected sizes of 1..65536");
    th_expect_fail("b.nrrd", "NRRD0005\ntype: complex\n\n", UT_ERR_PARSE, "b.nrrd:2: expected");
    th_expect_fail("b.nrrd", "NRRD0005\ntype: float\nspacings: 1 x 1\n\n", UT_ERR_PARSE,
                   "b.nrrd:3: expected 3 spacings");
    th_expect_fail("n.nrrd", "PNG\n", UT_ERR_PARSE, "n.nrrd:1: expected the NRRD magic");
    th_expect_fail("m.mhd", "NDims = 3\nDimSize = 2 2\n", UT_ERR_PARSE, "m.mhd:2: expected 3");
    th_expect_fail("v.utah", "field sphere 0\n", UT_ERR_RANGE, "v.utah:1: expected a volume "
                   "dimension");
    th_expect_fail("v.utah", "transfer 0 0 0 0 2\n", UT_ERR_PARSE, "v.utah:1: expected a colour");
    th_expect_fail("v.utah", "volume nothere.raw dims 2 2 2\n", UT_ERR_PARSE, "v.utah:1:");
}

/* Reconstruction of Marschner-Lobb sampled at 41^3 against the analytic signal at 20000
 * points inside [-0.9, 0.9]^3: RMS error per filter.  Linear interpolation beats the
 * nearest voxel; the B-spline smooths the 6-cycle ripple (its error is the largest of the
 * three at this rate but stays bounded). */
static void test_ml_reconstruction(void **state)
{
    ut_context *ctx = th_ctx();
    ut__volume *v = NULL;
    int n[3] = { 41, 41, 41 }, f, i;
    double rms[4] = { 0 };
    unsigned s = 12345;
    (void)state;
    assert_int_equal(ut__volume_field(ctx, UT__FIELD_ML, n, 0, NULL, &v), UT_OK);
    for (f = UT_INTERP_NEAREST; f <= UT_INTERP_TRICUBIC; f++) {
        double e2 = 0;
        s = 12345;
        for (i = 0; i < 20000; i++) {
            double p[3], d;
            int k;
            for (k = 0; k < 3; k++) {
                s = s * 1103515245u + 12345u;
                p[k] = -0.9 + 1.8 * ((s >> 8) & 0xffff) / 65535.0;
            }
            d = ut__vol_sample(v, (ut_volume_interp)f, (p[0] + 1) * 20, (p[1] + 1) * 20,
                               (p[2] + 1) * 20) -
                ut__marschner_lobb(p[0], p[1], p[2]);
            e2 += d * d;
        }
        rms[f] = sqrt(e2 / 20000);
        printf("ML 41^3 %s: rms error %.5f\n", f == 1 ? "nearest" : f == 2 ? "trilinear" :
               "tricubic", rms[f]);
    }
    assert_true(rms[UT_INTERP_TRILINEAR] < rms[UT_INTERP_NEAREST]);
    assert_true(rms[UT_INTERP_TRILINEAR] < 0.05);
    assert_true(rms[UT_INTERP_TRICUBIC] < 0.12);
    ut__volume_free(v);
    ut_context_destroy(ctx);
}

static const char *const sphere_ortho[2] = {
    "size 64 64\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 40 ortho 2.2\n"
    "field sphere 65 radius 0.8\n",
    /* non-cubic voxels: spacings 1/32, 1/16, 1/8 */
    "size 64 64\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 40 ortho 2.2\n"
    "field sphere 65 33 17 radius 0.8\n"
};

/* MIP of R - |p| seen along z: the maximum along a ray at distance r from the centre is
 * R - r (the closest point); grey = (m - min) / (max - min) of the voxel range.  Cubic and
 * non-cubic voxels. */
static void test_mip_sphere(void **state)
{
    ut_context *ctx = th_ctx();
    int c;
    (void)state;
    for (c = 0; c < 2; c++) {
        ut_render_opts o;
        ut_scene *sc = th_load_ok(ctx, "s.utah", sphere_ortho[c]);
        ut_volume_info vi;
        ut_image *img;
        double worst = 0;
        int x, y;
        memset(&o, 0, sizeof o);
        o.mode = UT_MODE_VOLUME;
        o.volume.method = UT_VOLUME_MIP;
        o.volume.step = 0.25;
        assert_int_equal(ut_scene_get_volume(sc, 0, &vi), UT_OK);
        img = th_image(ctx, 64, 64, UT_PIXEL_FORMAT_RGBAF32);
        assert_int_equal(ut_render(ctx, sc, &o, img, NULL), UT_OK);
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                double px = -1.1 + 2.2 * (x + 0.5) / 64, py = 1.1 - 2.2 * (y + 0.5) / 64;
                const float *p = (const float *)ut_image_data(img) + 4 * (y * 64 + x);
                double r = sqrt(px * px + py * py), want;
                if (fabs(px) > 0.98 || fabs(py) > 0.98)
                    continue;                                 /* near the box's side */
                want = (0.8 - r - vi.min) / (vi.max - vi.min);
                worst = fabs(p[0] - want) > worst ? fabs(p[0] - want) : worst;
            }
        printf("MIP sphere %s: max error %.4f of the range\n", c ? "non-cubic" : "cubic",
               worst);
        assert_true(worst < 0.02);   /* trilinear on the grid: the cone tip's curvature */
        ut_image_free(img);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

static double image_diff(ut_image *a, ut_image *b)
{
    const float *p = (const float *)(const void *)ut_image_data(a);
    const float *q = (const float *)(const void *)ut_image_data(b);
    size_t i, n = (size_t)ut_image_width(a) * ut_image_height(a) * 4;
    double m = 0;
    for (i = 0; i < n; i++)
        m = fabs(p[i] - q[i]) > m ? fabs(p[i] - q[i]) : m;
    return m;
}

static const char ml_scene[] =
    "size 48 48\ncamera from 0 -3.5 1.5 at 0 0 0 up 0 0 1 angle 40\n"
    "light directional -1 1 -1\nfield marschner-lobb 41\n"
    "transfer 0 0 0 0 0\ntransfer 0.4 0 0 0 0\ntransfer 0.5 0.9 0.6 0.3 0.3\n"
    "transfer 0.6 0 0 0 0\n";

static ut_image *render_ml(ut_context *ctx, double step, ut_path path, int threads, bool skip)
{
    ut_render_opts o;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.volume.step = step;
    o.raster.path = path;
    o.threads = threads;
    o.volume.no_skip = !skip;
    return th_render(ctx, ml_scene, &o, NULL);
}

/* Opacity correction: the composite image changes little with the step, and its error
 * against --path ref (1/16-voxel steps) falls at least 1.8x as the step halves (first
 * order or better).  Skipping and thread
 * counts give the same image bit for bit. */
static void test_step_convergence(void **state)
{
    ut_context *ctx = th_ctx();
    ut_image *ref = render_ml(ctx, 0.5, UT_PATH_REF, 1, true);
    ut_image *a = render_ml(ctx, 1.0, UT_PATH_FLOAT, 1, true);
    ut_image *b = render_ml(ctx, 0.5, UT_PATH_FLOAT, 1, true);
    ut_image *c = render_ml(ctx, 0.25, UT_PATH_FLOAT, 2, true);
    ut_image *c1 = render_ml(ctx, 0.25, UT_PATH_FLOAT, 1, false);
    double ea = image_diff(a, ref), eb = image_diff(b, ref), ec = image_diff(c, ref);
    (void)state;
    printf("composite max error vs ref: step 1 %.4f, 0.5 %.4f, 0.25 %.4f\n", ea, eb, ec);
    assert_true(ec < eb / 1.8 && eb < ea / 1.8);     /* at least first order */
    assert_true(eb < 0.1);
    assert_true(image_diff(c, c1) == 0);
    ut_image_free(ref);
    ut_image_free(a);
    ut_image_free(b);
    ut_image_free(c);
    ut_image_free(c1);
    ut_context_destroy(ctx);
}

/* 1x1x1 and 2x2x2 volumes, non-cubic voxels, a camera inside the box, a volume behind the
 * camera, NaN voxels read as the minimum. */
static void test_hard_cases(void **state)
{
    ut_context *ctx = th_ctx();
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img;
    ut_scene *sc;
    ut_volume_info vi;
    float nanv[8] = { 1, 2, 3, 4, 5, 6, 7, 0 };
    (void)state;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    img = th_render(ctx, "size 16 16\nfield sphere 1\n", &o, &st);
    ut_image_free(img);
    img = th_render(ctx, "size 16 16\nfield sphere 2\n", &o, &st);
    assert_true(st.volume.rays_hit > 0);
    ut_image_free(img);
    img = th_render(ctx, "size 16 16\nscale 1 1 3\nfield sphere 9 5 3\n", &o, &st);
    assert_true(st.volume.rays_hit > 0);
    ut_image_free(img);
    img = th_render(ctx, "size 16 16\ncamera from 0 0 0.2 at 0 0 -1 up 0 1 0 angle 60\n"
                         "field sphere 17\n", &o, &st);
    assert_int_equal(st.volume.rays_hit, 256);      /* every ray starts inside */
    ut_image_free(img);
    img = th_render(ctx, "size 16 16\ncamera from 0 0 5 at 0 0 9 up 0 1 0 angle 40\n"
                         "field sphere 9\n", &o, &st);
    assert_int_equal(st.volume.rays_hit, 0);
    assert_non_null(st.warning);
    ut_image_free(img);
    nanv[7] = (float)NAN;
    write_file("nan.raw", nanv, sizeof nanv);
    {
        char text[256];
        const uint16_t probe = 1;
        snprintf(text, sizeof text, "volume %s dims 2 2 2 type f32 endian %s\n",
                 th_join(th_tmpdir(), "nan.raw"),
                 *(const unsigned char *)&probe == 1 ? "little" : "big");
        sc = th_load_ok(ctx, "n.utah", text);
        assert_int_equal(ut_scene_get_volume(sc, 0, &vi), UT_OK);
        assert_int_equal(vi.nan_voxels, 1);
        assert_true(vi.min == 1 && vi.max == 7 && ut__voxel(sc->volumes[0], 7) == 1);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

static int cmp_edge(const void *a, const void *b)
{
    const uint64_t *x = a, *y = b;
    return *x < *y ? -1 : *x > *y;
}

/* Closed and consistently wound: every directed edge once, and its reverse present. */
static void check_closed(const ut_mesh_desc *d)
{
    size_t n = 3 * d->n_tris, t, i;
    uint64_t *e = test_malloc(n * sizeof *e);
    for (t = 0; t < d->n_tris; t++)
        for (i = 0; i < 3; i++)
            e[3 * t + i] = (uint64_t)d->pos_idx[3 * t + i] << 32 |
                           d->pos_idx[3 * t + (i + 1) % 3];
    qsort(e, n, sizeof *e, cmp_edge);
    for (i = 0; i < n; i++) {
        uint64_t rev = (e[i] & 0xffffffffu) << 32 | e[i] >> 32;
        assert_true(i == 0 || e[i] != e[i - 1]);
        assert_non_null(bsearch(&rev, e, n, sizeof *e, cmp_edge));
    }
    test_free(e);
}

static void mesh_measure(const ut_mesh_desc *d, double *area, double *vol)
{
    size_t t;
    *area = *vol = 0;
    for (t = 0; t < d->n_tris; t++) {
        ut_vec3f a = d->positions[d->pos_idx[3 * t]], b = d->positions[d->pos_idx[3 * t + 1]];
        ut_vec3f c = d->positions[d->pos_idx[3 * t + 2]];
        double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
        double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
        double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
        *area += 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
        *vol += ((double)a.x * (b.y * c.z - b.z * c.y) - (double)a.y * (b.x * c.z - b.z * c.x) +
                 (double)a.z * (b.x * c.y - b.y * c.x)) / 6;
    }
}

/* Marching cubes on the sphere field R - |p|, R = 0.7: closed (Euler characteristic 2),
 * wound outward (positive volume), and area and volume converge to 4 pi R^2 and
 * 4/3 pi R^3 at second order (the error falls at least 3x as the grid spacing halves). */
static void test_mc_sphere(void **state)
{
    ut_context *ctx = th_ctx();
    const double pi = 3.14159265358979323846, R = 0.7;
    double last_a = 1, last_v = 1;
    int n;
    (void)state;
    for (n = 9; n <= 65; n = 2 * n - 1) {
        char text[64];
        ut_scene *sc;
        ut_mesh *m = NULL;
        ut_mesh_desc d;
        double a, v, ea, ev;
        snprintf(text, sizeof text, "field sphere %d radius 0.7\n", n);
        sc = th_load_ok(ctx, "s.utah", text);
        assert_int_equal(ut_scene_isosurface(ctx, sc, 0, 0.0, &m), UT_OK);
        ut_mesh_get(m, &d);
        check_closed(&d);
        assert_int_equal((long)d.n_positions - (long)d.n_tris / 2, 2);   /* V - E + F */
        mesh_measure(&d, &a, &v);
        ea = fabs(a / (4 * pi * R * R) - 1);
        ev = fabs(v / (4.0 / 3 * pi * R * R * R) - 1);
        printf("MC sphere %d^3: %lu triangles, area error %.2e, volume error %.2e\n", n,
               (unsigned long)d.n_tris, ea, ev);
        assert_true(v > 0);
        if (n > 9)
            assert_true(ea < last_a / 3 && ev < last_v / 3);
        last_a = ea;
        last_v = ev;
        ut_mesh_free(m);
        ut_scene_free(sc);
    }
    assert_true(last_a < 0.002 && last_v < 0.002);
    ut_context_destroy(ctx);
}

/* The mesh is the same, byte for byte, on 1, 2 and 3 worker threads (chunks of slabs
 * welded in order), on a volume of several chunks. */
static void test_mc_threads(void **state)
{
    ut_mesh_desc d[3];
    ut_mesh *m[3];
    ut_context *ctx[3];
    int t;
    (void)state;
    for (t = 0; t < 3; t++) {
        ut_context_desc cd;
        ut_scene *sc;
        memset(&cd, 0, sizeof cd);
        cd.threads = t + 1;
        assert_int_equal(ut_context_create(&cd, &ctx[t]), UT_OK);
        sc = th_load_ok(ctx[t], "m.utah", "field marschner-lobb 40 30 37\n");
        m[t] = NULL;
        assert_int_equal(ut_scene_isosurface(ctx[t], sc, 0, 0.5, &m[t]), UT_OK);
        ut_mesh_get(m[t], &d[t]);
        ut_scene_free(sc);
    }
    for (t = 1; t < 3; t++) {
        assert_int_equal(d[t].n_positions, d[0].n_positions);
        assert_int_equal(d[t].n_tris, d[0].n_tris);
        assert_memory_equal(d[t].positions, d[0].positions,
                            d[0].n_positions * sizeof *d[0].positions);
        assert_memory_equal(d[t].pos_idx, d[0].pos_idx, 3 * d[0].n_tris * sizeof(uint32_t));
    }
    for (t = 0; t < 3; t++) {
        ut_mesh_free(m[t]);
        ut_context_destroy(ctx[t]);
    }
}

/* Ambiguous faces everywhere: random integer voxels 0..3 inside a zero border, isovalues
 * between samples and equal to them: the surface stays closed and consistently wound. */
static void test_mc_ambiguous(void **state)
{
    ut_context *ctx = th_ctx();
    unsigned char vox[12 * 12 * 12];
    unsigned s = 7;
    double isos[3] = { 0.5, 1.0, 1.5 };
    int i, k;
    (void)state;
    for (i = 0; i < 12 * 12 * 12; i++) {
        int x = i % 12, y = i / 12 % 12, z = i / 144;
        s = s * 1103515245u + 12345u;
        vox[i] = (x == 0 || y == 0 || z == 0 || x == 11 || y == 11 || z == 11)
                     ? 0 : (unsigned char)((s >> 16) & 3);
    }
    write_file("amb.raw", vox, sizeof vox);
    for (k = 0; k < 3; k++) {
        char text[256];
        ut_scene *sc;
        ut_mesh *m = NULL;
        ut_mesh_desc d;
        snprintf(text, sizeof text, "volume %s dims 12 12 12 type u8\n",
                 th_join(th_tmpdir(), "amb.raw"));
        sc = th_load_ok(ctx, "a.utah", text);
        assert_int_equal(ut_scene_isosurface(ctx, sc, 0, isos[k], &m), UT_OK);
        ut_mesh_get(m, &d);
        assert_true(d.n_tris > 100);
        check_closed(&d);
        ut_mesh_free(m);
        ut_scene_free(sc);
    }
    ut_context_destroy(ctx);
}

/* Isolated voxels of 2 in zeros at the isovalue 1, where rows and cells crossing nothing
 * lie next to the few that cross: one inside makes an octahedron (6 vertices half a voxel
 * from it along the axes, 8 triangles); one in the corner (0, 0, 0) and one in the corner
 * (11, 9, 10) make one triangle of 3 vertices each, half a voxel along the axes inward. */
static void test_mc_isolated(void **state)
{
    static const int at[3][3] = { { 5, 4, 6 }, { 0, 0, 0 }, { 11, 9, 10 } };
    ut_context *ctx = th_ctx();
    unsigned char vox[12 * 10 * 11];
    char text[256];
    ut_scene *sc;
    ut_mesh *m = NULL;
    ut_mesh_desc d;
    size_t i;
    int near[3] = { 0, 0, 0 }, a, c;
    (void)state;
    memset(vox, 0, sizeof vox);
    for (c = 0; c < 3; c++)
        vox[at[c][0] + 12 * (at[c][1] + 10 * at[c][2])] = 2;
    write_file("iso.raw", vox, sizeof vox);
    snprintf(text, sizeof text, "volume %s dims 12 10 11 type u8 spacing 1 1 1\n",
             th_join(th_tmpdir(), "iso.raw"));
    sc = th_load_ok(ctx, "i.utah", text);
    assert_int_equal(ut_scene_isosurface(ctx, sc, 0, 1.0, &m), UT_OK);
    ut_mesh_get(m, &d);
    assert_int_equal(d.n_tris, 10);
    assert_int_equal(d.n_positions, 12);
    for (i = 0; i < d.n_positions; i++) {
        double p[3] = { d.positions[i].x + d.origin.x, d.positions[i].y + d.origin.y,
                        d.positions[i].z + d.origin.z };
        for (c = 0; c < 3; c++) {
            double off = 0;
            int axes = 0;
            for (a = 0; a < 3; a++) {
                off += fabs(p[a] - at[c][a]);
                axes += fabs(p[a] - at[c][a]) > 1e-6;
            }
            if (fabs(off - 0.5) < 1e-6 && axes == 1)
                near[c]++;
        }
    }
    assert_int_equal(near[0], 6);
    assert_int_equal(near[1], 3);
    assert_int_equal(near[2], 3);
    ut_mesh_free(m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

/* Opacity 1 in the first sample: one sample per ray that hits, each ray terminated, the
 * pixel the lit colour with full opacity.  An isovalue equal to voxel values (integers 0..3)
 * finds a surface.  Rays exactly along the box's edges (a 2 x 2 orthographic view of the
 * [-1, 1] box) are defined. */
static void test_hard_edges(void **state)
{
    ut_context *ctx = th_ctx();
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img;
    const float *p;
    size_t i;
    (void)state;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.alpha = true;
    img = th_render(ctx, "size 16 16\nfield sphere 9\ntransfer 0 1 0.5 0.25 1\n", &o, &st);
    assert_true(st.volume.rays_hit > 0);
    assert_int_equal(st.volume.rays_terminated, st.volume.rays_hit);
    assert_int_equal(st.volume.samples, st.volume.rays_hit);
    p = (const float *)ut_image_data(img);
    assert_true(p[4 * (8 * 16 + 8) + 3] == 1.0f);
    ut_image_free(img);
    o.alpha = false;
    o.volume.method = UT_VOLUME_ISO;
    o.volume.has_iso = true;
    o.volume.iso = 1;
    {
        unsigned char vox[27] = { 0 };
        char text[256];
        vox[13] = 3;                            /* the centre voxel of 3^3 */
        vox[12] = 1;                            /* a neighbour exactly at the isovalue */
        write_file("iso.raw", vox, sizeof vox);
        snprintf(text, sizeof text, "size 16 16\nvolume %s dims 3 3 3 type u8\n",
                 th_join(th_tmpdir(), "iso.raw"));
        img = th_render(ctx, text, &o, &st);
        assert_true(st.volume.rays_hit > 0);
        p = (const float *)ut_image_data(img);
        assert_true(fabs(p[4 * (8 * 16 + 8)] - 20 / 255.0) > 0.01);   /* not the sky */
        ut_image_free(img);
    }
    o.volume.method = UT_VOLUME_MIP;
    img = th_render(ctx, "size 2 2\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 40 ortho 4\n"
                         "field sphere 9\n", &o, &st);
    p = (const float *)ut_image_data(img);
    for (i = 0; i < 16; i++)
        assert_true(isfinite(p[i]));
    assert_int_equal(st.volume.rays_hit, 4);     /* each ray runs along a box edge */
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Splatting against the ray caster on a smooth field (the sphere field 33^3 under a soft
 * ramp, seen face-on and obliquely): the RMS difference stays small; splats from the same
 * scene are the same every run. */
static void test_splat(void **state)
{
    static const char *const cams[2] = { "camera from 0 0 4 at 0 0 0 up 0 1 0 angle 40\n",
                                         "camera from 2.5 1.5 2.5 at 0 0 0 up 0 1 0 angle 40\n" };
    ut_context *ctx = th_ctx();
    int c;
    (void)state;
    for (c = 0; c < 2; c++) {
        char text[512];
        ut_render_opts o;
        ut_image *ray, *sp, *sp2;
        const float *a, *b;
        double e2 = 0;
        int i;
        snprintf(text, sizeof text, "size 48 48\n%slight directional 0 0 -1\n"
                 "field sphere 33 radius 0.8\ntransfer -0.2 1 0.6 0.3 0\n"
                 "transfer 0.8 1 0.6 0.3 0.08\n", cams[c]);
        memset(&o, 0, sizeof o);
        o.mode = UT_MODE_VOLUME;
        ray = th_render(ctx, text, &o, NULL);
        o.volume.method = UT_VOLUME_SPLAT;
        sp = th_render(ctx, text, &o, NULL);
        sp2 = th_render(ctx, text, &o, NULL);
        a = (const float *)ut_image_data(ray);
        b = (const float *)ut_image_data(sp);
        for (i = 0; i < 48 * 48 * 4; i++)
            e2 += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
        printf("splat vs ray caster, view %d: rmse %.4f\n", c, sqrt(e2 / (48 * 48 * 4)));
        assert_true(sqrt(e2 / (48 * 48 * 4)) < 0.02);
        assert_true(image_diff(sp, sp2) == 0);
        ut_image_free(ray);
        ut_image_free(sp);
        ut_image_free(sp2);
    }
    ut_context_destroy(ctx);
}

/* Geometry in the volume: an opaque quad in front of the box hides it (no ray reaches a
 * volume, every pixel the quad's colour); a quad behind it shows where the volume is clear
 * instead of the background, and changes nothing where the volume is opaque. */
static void test_geometry(void **state)
{
    static const char base[] = "size 16 16\ncamera from 0 0 5 at 0 0 0 up 0 1 0 angle 30\n"
                               "light directional 0 0 -1\nfield sphere 17 radius 0.8\n"
                               "transfer 0 1 1 1 0\ntransfer 0.05 1 1 1 1\n";
    static const char quad[] = "material m color 1 0 0 ka 1 kd 0\nuse m\n"
                               "triangle -9 -9 %g 9 -9 %g 9 9 %g\n"
                               "triangle -9 -9 %g 9 9 %g -9 9 %g\n";
    ut_context *ctx = th_ctx();
    ut_render_opts o;
    ut_render_stats st;
    ut_image *img, *plain;
    char text[1024], q[256];
    const float *p, *b;
    int i;
    (void)state;
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    snprintf(q, sizeof q, quad, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0);
    snprintf(text, sizeof text, "%s%s", base, q);
    img = th_render(ctx, text, &o, &st);
    assert_int_equal(st.volume.rays_hit, 0);
    p = (const float *)ut_image_data(img);
    for (i = 0; i < 256; i++)
        assert_true(p[4 * i] == 1.0f && p[4 * i + 1] == 0.0f);
    ut_image_free(img);
    snprintf(q, sizeof q, quad, -2.0, -2.0, -2.0, -2.0, -2.0, -2.0);
    snprintf(text, sizeof text, "%s%s", base, q);
    img = th_render(ctx, text, &o, &st);
    plain = th_render(ctx, base, &o, NULL);
    p = (const float *)ut_image_data(img);
    b = (const float *)ut_image_data(plain);
    assert_true(p[0] == 1.0f && p[1] == 0.0f);                      /* a corner: the quad */
    assert_true(fabs(p[4 * (8 * 16 + 8)] - b[4 * (8 * 16 + 8)]) < 1e-6);  /* opaque centre */
    ut_image_free(img);
    ut_image_free(plain);
    ut_context_destroy(ctx);
}

/* Gradients: central differences and Sobel are exact on a linear field (f = x + 2y + 3z on
 * the unit grid, away from the border); gradient-opacity modulation lowers the coverage of
 * Marschner-Lobb (opacity scaled by |gradient| / (range / 8) <= 1). */
static void test_gradients(void **state)
{
    ut_context *ctx = th_ctx();
    float vox[6 * 6 * 6];
    char text[256];
    ut_scene *sc;
    ut_render_opts o;
    ut_image *a, *b;
    double sa = 0, sb = 0, x[3] = { 2.3, 2.6, 2.1 };
    int i, s;
    const uint16_t probe = 1;
    (void)state;
    for (i = 0; i < 216; i++)
        vox[i] = (float)(i % 6 + 2 * (i / 6 % 6) + 3 * (i / 36));
    write_file("lin.raw", vox, sizeof vox);
    snprintf(text, sizeof text, "volume %s dims 6 6 6 type f32 endian %s\n",
             th_join(th_tmpdir(), "lin.raw"), *(const unsigned char *)&probe ? "little" : "big");
    sc = th_load_ok(ctx, "l.utah", text);
    for (s = 0; s < 2; s++) {
        ut_vec3d g = ut__vol_gradient(sc->volumes[0], UT_INTERP_TRILINEAR, x, s == 1);
        assert_true(fabs(g.x - 1) < 1e-9 && fabs(g.y - 2) < 1e-9 && fabs(g.z - 3) < 1e-9);
    }
    ut_scene_free(sc);
    memset(&o, 0, sizeof o);
    o.mode = UT_MODE_VOLUME;
    o.alpha = true;
    a = th_render(ctx, ml_scene, &o, NULL);
    o.volume.gradient_opacity = true;
    o.volume.sobel = true;
    b = th_render(ctx, ml_scene, &o, NULL);
    for (i = 0; i < 48 * 48; i++) {
        sa += ((const float *)ut_image_data(a))[4 * i + 3];
        sb += ((const float *)ut_image_data(b))[4 * i + 3];
    }
    printf("coverage: %.1f, with gradient opacity %.1f\n", sa, sb);
    assert_true(sb < sa && sb > 0);
    ut_image_free(a);
    ut_image_free(b);
    ut_context_destroy(ctx);
}

/* The public volume calls with NULL arguments: UT_ERR_ARG, zeros, no output. */
static void test_null_contract(void **state)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = th_load_ok(ctx, "s.utah", "field sphere 3\n");
    ut_volume_info vi;
    ut_mesh *m = (ut_mesh *)&vi;
    (void)state;
    assert_int_equal(ut_scene_volume_count(NULL), 0);
    assert_int_equal(ut_scene_transfer_points(NULL), 0);
    assert_int_equal(ut_scene_get_volume(NULL, 0, &vi), UT_ERR_ARG);
    assert_int_equal(vi.dims[0], 0);
    assert_int_equal(ut_scene_get_volume(sc, 0, NULL), UT_ERR_ARG);
    assert_int_equal(ut_scene_get_volume(sc, 1, &vi), UT_ERR_RANGE);
    assert_int_equal(ut_scene_load_transfer(NULL, sc, "x"), UT_ERR_ARG);
    assert_int_equal(ut_scene_load_transfer(ctx, NULL, "x"), UT_ERR_ARG);
    assert_int_equal(ut_scene_load_transfer(ctx, sc, NULL), UT_ERR_ARG);
    assert_int_equal(ut_scene_isosurface(ctx, sc, 0, 0, NULL), UT_ERR_ARG);
    assert_int_equal(ut_scene_isosurface(NULL, sc, 0, 0, &m), UT_ERR_ARG);
    assert_null(m);
    m = (ut_mesh *)&vi;
    assert_int_equal(ut_scene_isosurface(ctx, NULL, 0, 0, &m), UT_ERR_ARG);
    assert_null(m);
    assert_int_equal(ut_scene_isosurface(ctx, sc, 1, 0, &m), UT_ERR_RANGE);
    assert_int_equal(ut_scene_isosurface(ctx, sc, 0, NAN, &m), UT_ERR_RANGE);
    assert_string_equal(ut_voxel_type_name((ut_voxel_type)99), "?");
    assert_string_equal(ut_voxel_type_name(UT_VOXEL_U16), "u16");
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_readers),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_ml_reconstruction),
        cmocka_unit_test(test_mip_sphere),
        cmocka_unit_test(test_step_convergence),
        cmocka_unit_test(test_hard_cases),
        cmocka_unit_test(test_mc_sphere),
        cmocka_unit_test(test_mc_ambiguous),
        cmocka_unit_test(test_mc_threads),
        cmocka_unit_test(test_mc_isolated),
        cmocka_unit_test(test_null_contract),
        cmocka_unit_test(test_hard_edges),
        cmocka_unit_test(test_splat),
        cmocka_unit_test(test_geometry),
        cmocka_unit_test(test_gradients),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
