/* src/volume/splat.c: splatting (Westover 1990, as the course gives it; docs/volume.md):
 * every voxel whose transfer-function opacity is above zero is thrown onto the image as a
 * Gaussian footprint (a table of 256 weights over r^2), back to front along the index axis
 * closest to the view direction, C_d' = (1 - a_s) C_d + a_s C_s, a_s the voxel's opacity
 * (corrected to one voxel of the finest spacing) times the footprint's normalized weight.
 * The voxel's colour is lit at its centre with the central-difference gradient.  Per slab
 * the splats are prepared in parallel (rows of the slab on the worker pool, each voxel's
 * record at its own index), then composited in parallel by bands of image rows, each band
 * taking the slab's splats in the serial order: every pixel sees the same splats in the
 * same order for any thread count, so the image is the same, bit for bit. */
#include "volume.h"
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>

#define FOOT_N 256
#define FOOT_CUT 2.5              /* footprint radius in kernel sigmas */
#define SIGMA 0.7                 /* kernel sigma in voxels of the mean spacing */

/* One voxel's splat: raster centre, radius (pixels), lit colour, corrected opacity; on:
 * false when the voxel is clear or its footprint misses the image. */
typedef struct splat_rec {
    double px, py, r, c[3], a;
    bool   on;
} splat_rec;

typedef struct splat_job {
    const ut_scene     *sc;
    const ut__rview    *rv;
    const ut__vol_desc *d;
    double             *acc;      /* W x H premultiplied RGBA, back to front */
    double              foot[FOOT_N];
    /* the slab being drawn: volume, material, axes, slab index, step, footprint sigma */
    const ut__volume   *v;
    const ut_material  *m;
    int                 ax, a1, a2, s, band_rows;
    double              step, sigma_w;
    splat_rec          *rec;      /* n[a1] x n[a2] records of the slab */
} splat_job;

/* Raster position and the pixels per world unit at world point p; false behind the eye. */
static bool project(const splat_job *sj, ut_vec3d p, double *x, double *y, double *scale)
{
    const ut__rview *v = sj->rv;
    ut_vec3d d = ut_v3d_sub(p, v->from);
    double z = ut_v3d_dot(d, v->fwd), W = sj->d->width, H = sj->d->height, nx, ny;
    if (v->ortho) {
        nx = ut_v3d_dot(d, v->right) / (v->half_h * v->aspect);
        ny = ut_v3d_dot(d, v->up) / v->half_h;
        *scale = H / (2 * v->half_h);
    } else {
        if (!(z > v->hither))
            return false;
        nx = ut_v3d_dot(d, v->right) / (z * v->tan_h * v->aspect);
        ny = ut_v3d_dot(d, v->up) / (z * v->tan_h);
        *scale = H / (2 * z * v->tan_h);
    }
    *x = (nx + 1) * 0.5 * W;
    *y = (1 - ny) * 0.5 * H;
    return true;
}

/* The splat of the voxel at index (i, j, k) into *s. */
static void prepare_voxel(const splat_job *sj, int i, int j, int k, splat_rec *s)
{
    const ut__volume *v = sj->v;
    double x[3] = { i, j, k }, c[4], scale;
    ut_vec3d p;
    int W = sj->d->width, H = sj->d->height;
    s->on = false;
    ut__vol_transfer(sj->sc, v, ut__voxel(v, (size_t)i + (size_t)v->n[0] *
                                                 ((size_t)j + (size_t)v->n[1] * k)), c);
    if (!(c[3] > 0))
        return;
    p = ut_m4d_apply_point(&v->i2w, ut_v3d(i, j, k));
    if (!project(sj, p, &s->px, &s->py, &scale))
        return;
    s->r = FOOT_CUT * sj->sigma_w * scale;          /* footprint radius, pixels */
    if ((int)ceil(s->px + s->r) < 0 || (int)ceil(s->py + s->r) < 0 ||
        (int)floor(s->px - s->r) >= W || (int)floor(s->py - s->r) >= H)
        return;
    ut__vol_light(sj->rv, sj->m, p, ut__vol_gradient(v, UT_INTERP_TRILINEAR, x, sj->d->sobel),
                  sj->rv->from, c);
    s->c[0] = c[0];
    s->c[1] = c[1];
    s->c[2] = c[2];
    s->a = 1 - pow(1 - (c[3] < 1 ? c[3] : 1), sj->step);
    s->on = true;
}

/* Row t (of axis a2) of the slab's records. */
static void prepare_task(void *user, size_t t, int worker)
{
    const splat_job *sj = user;
    int o[3], n1 = sj->v->n[sj->a1];
    (void)worker;
    o[sj->ax] = sj->s;
    o[sj->a2] = (int)t;
    for (o[sj->a1] = 0; o[sj->a1] < n1; o[sj->a1]++)
        prepare_voxel(sj, o[0], o[1], o[2], &sj->rec[t * (size_t)n1 + (size_t)o[sj->a1]]);
}

/* Splat s composited over what is behind it, on image rows [ya, yb). */
static void composite(const splat_job *sj, const splat_rec *s, int ya, int yb)
{
    int x0 = (int)floor(s->px - s->r), x1 = (int)ceil(s->px + s->r);
    int y0 = (int)floor(s->py - s->r), y1 = (int)ceil(s->py + s->r), xx, yy;
    int W = sj->d->width;
    for (yy = y0 < ya ? ya : y0; yy <= y1 && yy < yb; yy++)
        for (xx = x0 < 0 ? 0 : x0; xx <= x1 && xx < W; xx++) {
            double dx = xx + 0.5 - s->px, dy = yy + 0.5 - s->py;
            double q = (dx * dx + dy * dy) / (s->r * s->r), as, *o;
            if (q >= 1)
                continue;
            as = s->a * sj->foot[(int)(q * (FOOT_N - 1))];
            as = as > 1 ? 1 : as;
            o = sj->acc + 4 * ((size_t)yy * W + xx);
            o[0] = (1 - as) * o[0] + as * s->c[0];
            o[1] = (1 - as) * o[1] + as * s->c[1];
            o[2] = (1 - as) * o[2] + as * s->c[2];
            o[3] = (1 - as) * o[3] + as;
        }
}

/* Band t of image rows: the slab's splats in the serial order. */
static void band_task(void *user, size_t t, int worker)
{
    const splat_job *sj = user;
    size_t i, n = (size_t)sj->v->n[sj->a1] * (size_t)sj->v->n[sj->a2];
    int ya = (int)t * sj->band_rows, yb = ya + sj->band_rows;
    (void)worker;
    yb = yb < sj->d->height ? yb : sj->d->height;
    for (i = 0; i < n; i++)
        if (sj->rec[i].on && (int)ceil(sj->rec[i].py + sj->rec[i].r) >= ya &&
            (int)floor(sj->rec[i].py - sj->rec[i].r) < yb)
            composite(sj, &sj->rec[i], ya, yb);
}

/* The slabs of axis `ax` from the farthest from the eye to the nearest, each prepared and
 * composited on `threads` workers. */
static ut_status splat_volume(ut_context *ctx, splat_job *sj, const ut__volume *v,
                              const ut_material *m, int threads, size_t *n)
{
    ut_vec3d e = ut_m4d_apply_point(&v->w2i, sj->rv->from);
    ut_vec3d f = ut_m4d_apply_vector(&v->w2i, sj->rv->fwd);
    double ev[3] = { e.x, e.y, e.z }, fv[3] = { f.x, f.y, f.z }, d0 = HUGE_VAL, mean = 0, l[3];
    int ax = 0, a1, a2, lo, hi, k, bands;
    size_t i, n_rec;
    ut_status st = UT_OK;
    for (k = 0; k < 3; k++) {
        l[k] = ut_v3d_length(ut_v3d(v->i2w.m[0][k], v->i2w.m[1][k], v->i2w.m[2][k]));
        d0 = l[k] < d0 ? l[k] : d0;
        mean += l[k] / 3;
        if (fabs(fv[k]) > fabs(fv[ax]))
            ax = k;
    }
    a1 = (ax + 1) % 3;
    a2 = (ax + 2) % 3;
    n_rec = (size_t)v->n[a1] * (size_t)v->n[a2];
    if (!(sj->rec = ut__alloc_array(ctx, n_rec, sizeof *sj->rec)))
        return ut__nomem(ctx, "the splats of a slab");
    sj->v = v;
    sj->m = m;
    sj->ax = ax;
    sj->a1 = a1;
    sj->a2 = a2;
    sj->step = l[ax] / d0;
    sj->sigma_w = SIGMA * mean;
    bands = (sj->d->height + sj->band_rows - 1) / sj->band_rows;
    lo = 0;
    hi = v->n[ax] - 1;
    /* each step takes the end farther from the eye (orthographic: from the view's far side) */
    while (lo <= hi && st == UT_OK) {
        double dl = sj->rv->ortho ? -fv[ax] * lo : fabs(lo - ev[ax]);
        double dh = sj->rv->ortho ? -fv[ax] * hi : fabs(hi - ev[ax]);
        sj->s = dl >= dh ? lo++ : hi--;
        if ((st = ut__parallel_for(ctx, threads, (size_t)v->n[a2], prepare_task, sj)) ==
            UT_OK)
            st = ut__parallel_for(ctx, threads, (size_t)bands, band_task, sj);
        for (i = 0; i < n_rec; i++)
            *n += sj->rec[i].on;
    }
    ut__free(ctx, sj->rec);
    sj->rec = NULL;
    return st;
}

ut_status ut__volume_splat(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                           const ut__rview *rv, ut_image *img, ut_volume_stats *stats)
{
    splat_job sj;
    size_t npx = (size_t)d->width * (size_t)d->height, i, n = 0;
    int k, x, y, threads = d->threads > 0 ? d->threads : 1;
    ut_status st;
    memset(&sj, 0, sizeof sj);
    sj.sc = sc;
    sj.rv = rv;
    sj.d = d;
    sj.band_rows = (d->height + 4 * threads - 1) / (4 * threads);   /* 4 bands a thread */
    sj.band_rows = sj.band_rows > 0 ? sj.band_rows : 1;
    if ((st = ut__mem_check(ctx, (double)npx * 4 * sizeof(double), "the splat buffer")) !=
        UT_OK)
        return st;
    if (!(sj.acc = ut__calloc(ctx, npx * 4, sizeof *sj.acc)))
        return ut__nomem(ctx, "the splat buffer");
    /* the table over q = r^2 / R^2: exp(-r^2 / (2 sigma^2)) with R = FOOT_CUT sigma, scaled
     * so that a slab of splats one voxel apart sums to about 1 (the 2D Gaussian's integral
     * 2 pi sigma^2, sigma in voxels) */
    for (k = 0; k < FOOT_N; k++)
        sj.foot[k] = exp(-0.5 * FOOT_CUT * FOOT_CUT * k / (FOOT_N - 1.0)) /
                     (2 * 3.14159265358979323846 * SIGMA * SIGMA);
    for (i = 0; i < sc->n_volumes; i++) {
        const ut__volume *v = sc->volumes[i];
        ut_material m = v->material >= 0 && (size_t)v->material < sc->n_materials
                            ? sc->materials[v->material]
                            : ut_material_default();
        if ((st = splat_volume(ctx, &sj, v, &m, threads, &n)) != UT_OK) {
            ut__free(ctx, sj.acc);
            return st;
        }
        stats->volume_bytes += v->count * ut__voxel_size(v->type);
    }
    stats->rays = npx;
    stats->samples = n;                 /* splats thrown */
    for (y = 0; y < d->height; y++)
        for (x = 0; x < d->width; x++) {
            const double *a = sj.acc + 4 * ((size_t)y * d->width + x);
            const double bg[3] = { rv->bg.x, rv->bg.y, rv->bg.z };
            float v[4];
            for (k = 0; k < 3; k++)
                v[k] = (float)(d->alpha ? a[k] : a[k] + (1 - a[3]) * bg[k]);
            v[3] = d->alpha ? (float)a[3] : 1.0f;
            stats->rays_hit += a[3] > 0;
            if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
                memcpy(img->data + (size_t)y * img->stride + (size_t)x * 16, v, sizeof v);
            } else {
                uint8_t *p = img->data + (size_t)y * img->stride + (size_t)x * 4;
                for (k = 0; k < 4; k++)
                    p[k] = ut__unorm8(v[k]);
            }
        }
    ut__free(ctx, sj.acc);
    return UT_OK;
}
