/* test/soak.h: the soak loop shared by test/unit/test_api_soak.c (which asserts on it) and
 * bench/bench_soak.c (which prints it): one context, on the counting allocator, renders a
 * cycle of SOAK_CYCLE small scenes over and over: every reader from memory (.utah .nff .obj
 * .tri .off .ply .stl) and one from a file (.bpt), every raster mode, the fixed and ref paths,
 * painter and BSP visibility and the ray tracer, each image written into a folder (PPM, raw
 * RGBx, PNG and EXR where built in; the same names every cycle), some read back, a
 * tessellation written as OBJ.  Figures: the median time of an iteration, the bytes and
 * blocks live after the first cycle and after the last (equal when nothing grows: kept render
 * scratch depends on where in the cycle a render is, hence whole cycles), the resident set
 * (/proc/self/statm) at the same two points, and the open descriptors (/proc/self/fd) before
 * the first iteration and after the last.  Header-only (static functions), no cmocka. */
#ifndef UT_TEST_SOAK_H
#define UT_TEST_SOAK_H
#include "counting.h"
#include <dirent.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

#define SOAK_CYCLE 10

typedef struct soak_figures {
    int    iterations;            /* done (a multiple of SOAK_CYCLE) */
    double ms_median, ms_min, ms_max;  /* one iteration */
    size_t live_start, live_end;  /* bytes live after the first cycle, after the last */
    long   blocks_start, blocks_end;
    long   live_after_destroy;    /* blocks live once the context is destroyed: 0 */
    long   rss_start_kb, rss_end_kb;
    int    fds_start, fds_end;
    int    files;                 /* entries in the output folder at the end */
    int    files_named;           /* the distinct names the iterations wrote */
} soak_figures;

static const char *const soak_text[SOAK_CYCLE] = {
    "a.utah\ncamera from 0 0 6 at 0 0 0 up 0 1 0 angle 40\nlight point 3 4 6\n"
    "sphere 0 0 0 1.2\ntriangle -2 -2 -1 2 -2 -1 0 2 -1\n",
    "b.nff\nv\nfrom 0 0 8\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 16 16\n"
    "b 0.1 0.2 0.3\nl 4 4 8\nf 1 0.5 0.2 1 0 0 0 0\ns 0 0 0 1.5\n"
    "p 4\n-2 -2 -1\n2 -2 -1\n2 2 -1\n-2 2 -1\n",
    "c.obj\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 0 1\n"
    "f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\nf 4 3 2 1\n",
    "d.tri\nTriangle 255 0 51 0 255 102\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0.5 1\n"
    "Triangle 0 0 0 255 255 255\n1 1 1 1 0 0\n2 2 2 0 1 0\n3 3 3.5 0 0 -1\n",
    NULL,                                                  /* a file: soak_bpt */
    "f.utah\ncamera from 0 1 6 at 0 0 0 up 0 1 0 angle 40\nlight point -3 4 6\n"
    "material m color 0.9 0.9 0.9 ks 0.5 shine 20\nuse m\nsphere 0.6 0 0 0.8\n"
    "sphere -0.8 0 0.5 0.6\n",
    "g.off\nOFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    "h.ply\nply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0.3\n0 1 0\n3 0 1 2\n3 0 2 3\n",
    "i.stl\nsolid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
    "vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 1 0\nouter loop\nvertex 0 0 0\n"
    "vertex 0 0 1\nvertex 1 0 0\nendloop\nendfacet\nendsolid s\n",
    "j.utah\ncamera from 3 2 5 at 0 0 0 up 0 1 0 angle 40\nlight directional -1 -1 -1\n"
    "sphere 0 0 0 1\nsphere 1 1 -1 0.7\ntriangle -2 -1 0 2 -1 0 0 -1 -2\n",
};
static const char soak_bpt[] = "test/fuzz/seeds/bpt/teapot2.bpt";

/* Iteration i's render options (a cycle of modes, paths and visibilities) and its output. */
static void soak_case(int i, ut_render_opts *o, const char **ext)
{
    static const ut_mode modes[SOAK_CYCLE] = {
        UT_MODE_FLAT, UT_MODE_GOURAUD, UT_MODE_PHONG, UT_MODE_WIRE, UT_MODE_HIDDEN,
        UT_MODE_RAY, UT_MODE_GOURAUD, UT_MODE_FLAT, UT_MODE_UNLIT, UT_MODE_RAY
    };
    static const char *const exts[4] = { "ppm", "rgbx", "png", "exr" };
    int k = i % SOAK_CYCLE;
    memset(o, 0, sizeof *o);
    o->width = 16;
    o->height = 12;
    o->mode = modes[k];
    o->tess.n = 3;
    if (k == 6)
        o->raster.path = UT_PATH_FIXED;
    if (k == 7)
        o->raster.visibility = UT_VISIBILITY_PAINTER;
    if (k == 8)
        o->raster.visibility = UT_VISIBILITY_BSP;
    if (k == 2)
        o->raster.path = UT_PATH_REF;
    if (k == 9)
        o->ray.accel = UT_ACCEL_GRID;
    *ext = exts[(i / SOAK_CYCLE + k) % 4];
    if ((!strcmp(*ext, "png") && !ut_feature_available(UT_FEATURE_PNG)) ||
        (!strcmp(*ext, "exr") && !ut_feature_available(UT_FEATURE_EXR)))
        *ext = "ppm";
}

static long soak_rss_kb(void)
{
    long pages = 0, rss = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f)
        return -1;
    if (fscanf(f, "%ld %ld", &pages, &rss) != 2)
        rss = -1;
    fclose(f);
    return rss < 0 ? -1 : rss * (sysconf(_SC_PAGESIZE) / 1024);
}

/* Entries in dir (without . and ..); -1 if it cannot be read. */
static int soak_entries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d)))
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

static double soak_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int soak_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* One iteration into dir; the failing call's name in *what. */
static ut_status soak_once(ut_context *ctx, const char *dir, int i, const char **what)
{
    const char *text = soak_text[i % SOAK_CYCLE], *ext;
    char name[32], path[1024];
    ut_scene *sc = NULL;
    ut_image *img = NULL, *back = NULL;
    ut_mesh *mesh = NULL;
    ut_render_opts o;
    ut_status st;
    soak_case(i, &o, &ext);
    if (text) {
        const char *nl = strchr(text, '\n');
        snprintf(name, sizeof name, "%.*s", (int)(nl - text), text);
        *what = "ut_scene_load_memory";
        st = ut_scene_load_memory(ctx, name, nl + 1, strlen(nl + 1), &sc);
    } else {
        *what = "ut_scene_load";
        st = ut_scene_load(ctx, soak_bpt, &sc);
    }
    if (st != UT_OK)
        goto done;
    *what = "ut_image_create";
    if ((st = ut_image_create(ctx, o.width, o.height, i % 3 ? UT_PIXEL_FORMAT_RGBA8
                                                            : UT_PIXEL_FORMAT_RGBAF32, &img)))
        goto done;
    *what = "ut_render";
    if ((st = ut_render(ctx, sc, &o, img, NULL)) != UT_OK)
        goto done;
    *what = "ut_image_write";
    snprintf(path, sizeof path, "%s/out%d.%s", dir, i % SOAK_CYCLE, ext);
    if ((st = ut_image_write(img, path, NULL)) != UT_OK)
        goto done;
    *what = "ut_image_read";
    if (i % 4 == 0 &&
        (st = !strcmp(ext, "rgbx") ? ut_image_read_rgbx(ctx, path, o.width, o.height, &back)
                                   : ut_image_read(ctx, path, &back)) != UT_OK)
        goto done;
    if (text)
        goto done;
    *what = "ut_scene_tessellate";
    if ((st = ut_scene_tessellate(ctx, sc, &(ut_tess_opts){ .tess = 3 }, &mesh, NULL)))
        goto done;
    *what = "ut_mesh_write_obj";
    snprintf(path, sizeof path, "%s/mesh.obj", dir);
    st = ut_mesh_write_obj(ctx, mesh, path);
done:
    ut_mesh_free(mesh);
    ut_image_free(back);
    ut_image_free(img);
    ut_scene_free(sc);
    return st;
}

/* The distinct files iterations 0 .. n-1 write: out0 .. out9 in each extension the cycle
 * gives them (the extensions rotate every cycle), and mesh.obj. */
static int soak_names(int n)
{
    char seen[4 * SOAK_CYCLE][16];
    int i, j, k = 0;
    for (i = 0; i < n && i < 4 * SOAK_CYCLE; i++) {
        ut_render_opts o;
        const char *ext;
        char name[16];
        soak_case(i, &o, &ext);
        snprintf(name, sizeof name, "%d.%s", i % SOAK_CYCLE, ext);
        for (j = 0; j < k && strcmp(seen[j], name); j++)
            ;
        if (j == k)
            memcpy(seen[k++], name, sizeof name);
    }
    return k + (n > 4);                  /* iteration 4 writes mesh.obj */
}

/* The number of iterations soak_run does for `iterations`: whole cycles, at least two. */
static int soak_rounded(int iterations)
{
    int n = (iterations + SOAK_CYCLE - 1) / SOAK_CYCLE * SOAK_CYCLE;
    return n < 2 * SOAK_CYCLE ? 2 * SOAK_CYCLE : n;
}

/* Run the soak: soak_rounded(iterations) iterations, threads worker threads, output into dir
 * (which must exist); times (may be NULL; soak_rounded(iterations) entries) gets each
 * iteration's ms in order.  On failure, err gets what failed and the library's message. */
static ut_status soak_run(const char *dir, int iterations, int threads, soak_figures *f,
                          double *times, char *err, size_t cap)
{
    th_counting cnt;
    ut_context_desc d = th_counting_desc(&cnt, threads);
    ut_context *ctx = NULL;
    ut_status st = UT_OK;
    double *ms;
    const char *what = "ut_context_create";
    int i = 0, n = soak_rounded(iterations);
    memset(f, 0, sizeof *f);
    err[0] = '\0';
    if (!(ms = malloc((size_t)n * sizeof *ms)) || !th_counting_init(&cnt)) {
        free(ms);
        snprintf(err, cap, "soak: no memory for the figures");
        return UT_ERR_NOMEM;
    }
    if ((st = ut_context_create(&d, &ctx)) != UT_OK)
        goto done;
    f->fds_start = soak_entries("/proc/self/fd");
    for (i = 0; i < n && st == UT_OK; i++) {
        double t0 = soak_now_ms();
        st = soak_once(ctx, dir, i, &what);
        ms[i] = soak_now_ms() - t0;
        if (i == SOAK_CYCLE - 1 || i == n - 1) {
            long *blocks = i == n - 1 ? &f->blocks_end : &f->blocks_start;
            *blocks = th_counting_live(&cnt, i == n - 1 ? &f->live_end : &f->live_start);
            *(i == n - 1 ? &f->rss_end_kb : &f->rss_start_kb) = soak_rss_kb();
        }
    }
    f->fds_end = soak_entries("/proc/self/fd");
    f->iterations = i;
    f->files_named = soak_names(i);
    if (st == UT_OK) {
        if (times)
            memcpy(times, ms, (size_t)n * sizeof *ms);
        qsort(ms, (size_t)n, sizeof *ms, soak_cmp);
        f->ms_median = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
        f->ms_min = ms[0];
        f->ms_max = ms[n - 1];
    }
done:
    if (st != UT_OK)
        snprintf(err, cap, "soak iteration %d: %s: %s '%s'", i ? i - 1 : 0, what,
                 ut_status_name(st), ctx ? ut_last_error(ctx) : "");
    ut_context_destroy(ctx);
    f->live_after_destroy = th_counting_live(&cnt, NULL);
    f->files = soak_entries(dir);
    th_counting_fini(&cnt);
    free(ms);
    return st;
}
#endif
