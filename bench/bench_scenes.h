/* bench/bench_scenes.h: the scenes several benches share (header-only, like bench.h): the
 * teapot from scenes/teapot.bpt seen by the demo camera, as its patches or tessellated once
 * into a triangle mesh with normals (so that a frame measures transform, lighting, clipping
 * and rasterization, not patch evaluation); and the image comparison the error columns use.
 * Benches run from the top of the tree (make bench). */
#ifndef UT_BENCH_SCENES_H
#define UT_BENCH_SCENES_H
#include "bench.h"
#include "utah.h"
#include "geom/geom.h"
#include <math.h>

static const char bench_teapot_fmt[] =
    "size %d %d\ncamera from 0.4 3.6 9.6 at 0.25 1.2 0 up 0 1 0 angle 34\n"
    "light directional -0.5 -0.7 -0.5 color 1 0.95 0.85\n"
    "material porcelain color 0.92 0.88 0.78 ka 0.25 kd 0.85 ks 0.35 shine 60\n"
    "render tess %d\nrotate x -90\ninclude scenes/teapot.bpt\n";

/* Two planes crossing at a shallow angle 50 units from the eye, near/far 1e4: z-fighting. */
static const char bench_zfight_fmt[] =
    "size %d %d\nbackground 0 0 0\ncamera from 0 0 50 at 0 0 0 up 0 1 0 angle 30 hither 0.1 "
    "yon 1000\nmaterial r color 1 0 0\nmaterial g color 0 1 0\n"
    "use r\ntriangle -15 -15 0 15 -15 0 15 15 0\ntriangle -15 -15 0 15 15 0 -15 15 0\n"
    "use g\ntriangle -15 -15 -0.03 15 -15 0.03 15 15 0.03\n"
    "triangle -15 -15 -0.03 15 15 0.03 -15 15 -0.03\n";

/* Median time of reps renders into *res; false (nothing timed) when the render is refused
 * as unsupported (a path or mode not built for this case); other errors exit. */
static inline bool bench_time_render(bench_ctx *b, ut_context *ctx, ut_scene *sc,
                                     ut_render_opts o, ut_image *img, bench_result *res)
{
    double t[64];
    int r;
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        ut_status st = ut_render(ctx, sc, &o, img, NULL);
        if (st == UT_ERR_UNSUPPORTED)
            return false;
        if (st != UT_OK) {
            fprintf(stderr, "bench: %s\n", ut_last_error(ctx));
            exit(1);
        }
        t[r] = bench_now_ms() - t0;
    }
    *res = bench_stats(t, r);
    return true;
}

/* A scene from .utah text; exits with the message on failure (a bench, not a library). */
static inline ut_scene *bench_load(ut_context *ctx, const char *text)
{
    ut_scene *sc = NULL;
    if (ut_scene_load_memory(ctx, "bench.utah", text, strlen(text), &sc) != UT_OK) {
        fprintf(stderr, "bench: %s\n", ut_last_error(ctx));
        exit(1);
    }
    return sc;
}

static inline ut_scene *bench_teapot_patches(ut_context *ctx, int w, int h, int tess)
{
    char text[1024];
    snprintf(text, sizeof text, bench_teapot_fmt, w, h, tess);
    return bench_load(ctx, text);
}

/* Replace object 0 of sc by a mesh of the triangle soup t (positions and normals); t is
 * freed. */
static inline void bench_soup_to_mesh(ut_context *ctx, ut_scene *sc, ut__tess *t)
{
    ut__object *o = &sc->objects[0];
    ut_mesh_desc md;
    ut_mesh *mesh = NULL;
    uint32_t *idx = malloc(3 * t->n_tris * sizeof *idx);
    size_t i;
    if (!idx)
        exit(1);
    for (i = 0; i < 3 * t->n_tris; i++)
        idx[i] = (uint32_t)i;
    memset(&md, 0, sizeof md);
    md.n_positions = md.n_normals = 3 * t->n_tris;
    md.positions = t->pos;
    md.normals = t->nrm;
    md.n_tris = t->n_tris;
    md.pos_idx = md.nrm_idx = idx;
    if (ut_mesh_create(ctx, &md, &mesh) != UT_OK)
        exit(1);
    ut__object_release(ctx, o);     /* same transform, new geometry */
    o->kind = UT__OBJ_MESH;
    o->mesh = mesh;
    free(idx);
    ut__tess_free(t);
}

/* The teapot as a mesh of 2 * 32 * tess^2 triangles. */
static inline ut_scene *bench_teapot(ut_context *ctx, int w, int h, int tess)
{
    ut_scene *sc = bench_teapot_patches(ctx, w, h, tess);
    ut__tess t;
    if (ut__tess_patches(ctx, &sc->objects[0].patches, tess, &t) != UT_OK)
        exit(1);
    bench_soup_to_mesh(ctx, sc, &t);
    return sc;
}

/* RGB error of a against b: RMSE, max abs and the % of pixels with a channel off by more
 * than 1/255 (one 8-bit step). */
static inline void bench_compare(const ut_image *a, const ut_image *b, double *rmse,
                                 double *max_abs, double *pct)
{
    int x, y, k, w = ut_image_width(a), h = ut_image_height(a);
    double sum = 0;
    size_t n = 0;
    *max_abs = 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float ca[4], cb[4];
            int off = 0;
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            for (k = 0; k < 3; k++) {
                double d = fabs((double)ca[k] - cb[k]);
                sum += d * d;
                *max_abs = d > *max_abs ? d : *max_abs;
                off |= d > 1.0 / 255;
            }
            n += (size_t)off;
        }
    *rmse = sqrt(sum / (3.0 * w * h));
    *pct = 100.0 * (double)n / ((double)w * h);
}
#endif
