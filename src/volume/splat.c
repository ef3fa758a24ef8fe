/* src/volume/splat.c: splatting (Westover 1990, as the course gives it; docs/volume.md):
 * every voxel whose transfer-function opacity is above zero is thrown onto the image as a
 * Gaussian footprint (a table of 256 weights over r^2), back to front along the index axis
 * closest to the view direction, C_d' = (1 - a_s) C_d + a_s C_s, a_s the voxel's opacity
 * (corrected to one voxel of the finest spacing) times the footprint's normalized weight.
 * The voxel's colour is lit at its centre with the central-difference gradient.  One
 * thread, the voxels in a fixed order: the image is the same every run. */
#include "volume.h"
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>

#define FOOT_N 256
#define FOOT_CUT 2.5              /* footprint radius in kernel sigmas */
#define SIGMA 0.7                 /* kernel sigma in voxels of the mean spacing */

typedef struct splat_job {
    const ut_scene     *sc;
    const ut__rview    *rv;
    const ut__vol_desc *d;
    double             *acc;      /* W x H premultiplied RGBA, back to front */
    double              foot[FOOT_N];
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

/* One voxel at index (i, j, k): its footprint composited over what is behind it. */
static void splat_voxel(const splat_job *sj, const ut__volume *v, const ut_material *m,
                        double step, double sigma_w, int i, int j, int k, size_t *n)
{
    double x[3] = { i, j, k }, c[4], px, py, scale, r, a;
    ut_vec3d p;
    int x0, x1, y0, y1, xx, yy, W = sj->d->width, H = sj->d->height;
    ut__vol_transfer(sj->sc, v, ut__voxel(v, (size_t)i + (size_t)v->n[0] *
                                                 ((size_t)j + (size_t)v->n[1] * k)), c);
    if (!(c[3] > 0))
        return;
    p = ut_m4d_apply_point(&v->i2w, ut_v3d(i, j, k));
    if (!project(sj, p, &px, &py, &scale))
        return;
    r = FOOT_CUT * sigma_w * scale;                 /* footprint radius, pixels */
    x0 = (int)floor(px - r);
    x1 = (int)ceil(px + r);
    y0 = (int)floor(py - r);
    y1 = (int)ceil(py + r);
    if (x1 < 0 || y1 < 0 || x0 >= W || y0 >= H)
        return;
    ut__vol_light(sj->rv, m, p, ut__vol_gradient(v, UT_INTERP_TRILINEAR, x, sj->d->sobel),
                  sj->rv->from, c);
    a = 1 - pow(1 - (c[3] < 1 ? c[3] : 1), step);
    (*n)++;
    for (yy = y0 < 0 ? 0 : y0; yy <= y1 && yy < H; yy++)
        for (xx = x0 < 0 ? 0 : x0; xx <= x1 && xx < W; xx++) {
            double dx = xx + 0.5 - px, dy = yy + 0.5 - py, q = (dx * dx + dy * dy) / (r * r);
            double as, *o;
            if (q >= 1)
                continue;
            as = a * sj->foot[(int)(q * (FOOT_N - 1))];
            as = as > 1 ? 1 : as;
            o = sj->acc + 4 * ((size_t)yy * W + xx);
            o[0] = (1 - as) * o[0] + as * c[0];
            o[1] = (1 - as) * o[1] + as * c[1];
            o[2] = (1 - as) * o[2] + as * c[2];
            o[3] = (1 - as) * o[3] + as;
        }
}

/* The slabs of axis `ax` from the farthest from the eye to the nearest. */
static void splat_volume(const splat_job *sj, const ut__volume *v, const ut_material *m,
                         size_t *n)
{
    ut_vec3d e = ut_m4d_apply_point(&v->w2i, sj->rv->from);
    ut_vec3d f = ut_m4d_apply_vector(&v->w2i, sj->rv->fwd);
    double ev[3] = { e.x, e.y, e.z }, fv[3] = { f.x, f.y, f.z }, d0 = HUGE_VAL, mean = 0, l[3];
    int ax = 0, a1, a2, s, lo, hi, o[3], k;
    for (k = 0; k < 3; k++) {
        l[k] = ut_v3d_length(ut_v3d(v->i2w.m[0][k], v->i2w.m[1][k], v->i2w.m[2][k]));
        d0 = l[k] < d0 ? l[k] : d0;
        mean += l[k] / 3;
        if (fabs(fv[k]) > fabs(fv[ax]))
            ax = k;
    }
    a1 = (ax + 1) % 3;
    a2 = (ax + 2) % 3;
    lo = 0;
    hi = v->n[ax] - 1;
    /* each step takes the end farther from the eye (orthographic: from the view's far side) */
    while (lo <= hi) {
        double dl = sj->rv->ortho ? -fv[ax] * lo : fabs(lo - ev[ax]);
        double dh = sj->rv->ortho ? -fv[ax] * hi : fabs(hi - ev[ax]);
        s = dl >= dh ? lo++ : hi--;
        for (o[a2] = 0; o[a2] < v->n[a2]; o[a2]++)
            for (o[a1] = 0; o[a1] < v->n[a1]; o[a1]++) {
                o[ax] = s;
                splat_voxel(sj, v, m, l[ax] / d0, SIGMA * mean, o[0], o[1], o[2], n);
            }
    }
}

ut_status ut__volume_splat(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                           const ut__rview *rv, ut_image *img, ut_volume_stats *stats)
{
    splat_job sj;
    size_t npx = (size_t)d->width * (size_t)d->height, i, n = 0;
    int k, x, y;
    ut_status st;
    memset(&sj, 0, sizeof sj);
    sj.sc = sc;
    sj.rv = rv;
    sj.d = d;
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
        splat_volume(&sj, v, &m, &n);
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
