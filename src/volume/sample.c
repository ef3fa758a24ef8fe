/* src/volume/sample.c: reconstruction of a volume between its voxels (docs/volume.md,
 * "Reconstruction") and the transfer function.  Index space: voxel (i, j, k) at the integer
 * point (i, j, k); outside [0, n - 1] the border voxels repeat (clamped indices).
 *  - nearest: the voxel whose centre is nearest (ties round up);
 *  - trilinear: exact in double over the cell;
 *  - tricubic: the uniform cubic B-spline over 4 x 4 x 4 voxels (approximating: it smooths
 *    rather than interpolates, and reproduces linear fields exactly). */
#include "volume.h"
#include <math.h>

static size_t clampi(long i, int n)
{
    return i < 0 ? 0 : i >= n ? (size_t)n - 1 : (size_t)i;
}

static double at(const ut__volume *v, long i, long j, long k)
{
    return ut__voxel(v, clampi(i, v->n[0]) + (size_t)v->n[0] * (clampi(j, v->n[1]) +
                                                               (size_t)v->n[1] *
                                                                   clampi(k, v->n[2])));
}

/* Cubic B-spline weights of the 4 voxels around t in [0, 1) (de Boor). */
static void bspline(double t, double w[4])
{
    double u = 1 - t;
    w[0] = u * u * u / 6;
    w[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
    w[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
    w[3] = t * t * t / 6;
}

double ut__vol_sample(const ut__volume *v, ut_volume_interp f, double x, double y, double z)
{
    double fx, fy, fz;
    long i, j, k;
    if (f == UT_INTERP_NEAREST)
        return at(v, (long)floor(x + 0.5), (long)floor(y + 0.5), (long)floor(z + 0.5));
    i = (long)floor(x);
    j = (long)floor(y);
    k = (long)floor(z);
    fx = x - i;
    fy = y - j;
    fz = z - k;
    if (f == UT_INTERP_TRICUBIC) {
        double wx[4], wy[4], wz[4], s = 0;
        int a, b, c;
        bspline(fx, wx);
        bspline(fy, wy);
        bspline(fz, wz);
        for (c = 0; c < 4; c++)
            for (b = 0; b < 4; b++) {
                double r = 0;
                for (a = 0; a < 4; a++)
                    r += wx[a] * at(v, i - 1 + a, j - 1 + b, k - 1 + c);
                s += wz[c] * wy[b] * r;
            }
        return s;
    }
    {
        double c00 = at(v, i, j, k) * (1 - fx) + at(v, i + 1, j, k) * fx;
        double c10 = at(v, i, j + 1, k) * (1 - fx) + at(v, i + 1, j + 1, k) * fx;
        double c01 = at(v, i, j, k + 1) * (1 - fx) + at(v, i + 1, j, k + 1) * fx;
        double c11 = at(v, i, j + 1, k + 1) * (1 - fx) + at(v, i + 1, j + 1, k + 1) * fx;
        double c0 = c00 * (1 - fy) + c10 * fy, c1 = c01 * (1 - fy) + c11 * fy;
        return c0 * (1 - fz) + c1 * fz;
    }
}

void ut__vol_transfer(const ut_scene *sc, const ut__volume *v, double s, double rgba[4])
{
    const ut__tf_point *p = sc->tf;
    size_t n = sc->n_tf, i;
    double t;
    if (!n) {                /* the default ramp: grey and opacity 0.1 rising with s */
        t = v->vmax > v->vmin ? (s - v->vmin) / (v->vmax - v->vmin) : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        rgba[0] = rgba[1] = rgba[2] = t;
        rgba[3] = 0.1 * t;
        return;
    }
    if (s <= p[0].s || n == 1) {
        i = 0;
        t = 0;
    } else if (s >= p[n - 1].s) {
        i = n - 2;
        t = 1;
    } else {
        for (i = 0; i + 2 < n && s >= p[i + 1].s; i++)
            ;
        t = p[i + 1].s > p[i].s ? (s - p[i].s) / (p[i + 1].s - p[i].s) : 1;
    }
    if (n == 1) {
        rgba[0] = p[0].r;
        rgba[1] = p[0].g;
        rgba[2] = p[0].b;
        rgba[3] = p[0].a;
        return;
    }
    rgba[0] = p[i].r + t * (p[i + 1].r - p[i].r);
    rgba[1] = p[i].g + t * (p[i + 1].g - p[i].g);
    rgba[2] = p[i].b + t * (p[i + 1].b - p[i].b);
    rgba[3] = p[i].a + t * (p[i + 1].a - p[i].a);
}
