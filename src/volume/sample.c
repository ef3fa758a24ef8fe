/* src/volume/sample.c: reconstruction of a volume between its voxels (docs/volume.md,
 * "Reconstruction") and the transfer function.  Index space: voxel (i, j, k) at the integer
 * point (i, j, k); outside [0, n - 1] the border voxels repeat (clamped indices).
 *  - nearest: the voxel whose centre is nearest (ties round up);
 *  - trilinear: exact in double over the cell;
 *  - tricubic: the uniform cubic B-spline over 4 x 4 x 4 voxels (approximating: it smooths
 *    rather than interpolates, and reproduces linear fields exactly).
 * One body per voxel type (sample_tmpl.h), so a sample reads the voxels in their own type
 * without a per-voxel dispatch. */
#include "volume.h"
#include <math.h>

static size_t clampi(long i, int n)
{
    return i < 0 ? 0 : i >= n ? (size_t)n - 1 : (size_t)i;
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

#define UT_T uint8_t
#define UT_NAME(x) x##_u8
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T int8_t
#define UT_NAME(x) x##_i8
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T uint16_t
#define UT_NAME(x) x##_u16
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T int16_t
#define UT_NAME(x) x##_i16
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T uint32_t
#define UT_NAME(x) x##_u32
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T int32_t
#define UT_NAME(x) x##_i32
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T float
#define UT_NAME(x) x##_f32
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME
#define UT_T double
#define UT_NAME(x) x##_f64
#include "sample_tmpl.h"
#undef UT_T
#undef UT_NAME

double ut__vol_sample(const ut__volume *v, ut_volume_interp f, double x, double y, double z)
{
    switch (v->type) {
    case UT_VOXEL_U8: return sample_u8(v, f, x, y, z);
    case UT_VOXEL_I8: return sample_i8(v, f, x, y, z);
    case UT_VOXEL_U16: return sample_u16(v, f, x, y, z);
    case UT_VOXEL_I16: return sample_i16(v, f, x, y, z);
    case UT_VOXEL_U32: return sample_u32(v, f, x, y, z);
    case UT_VOXEL_I32: return sample_i32(v, f, x, y, z);
    case UT_VOXEL_F32: return sample_f32(v, f, x, y, z);
    case UT_VOXEL_F64: return sample_f64(v, f, x, y, z);
    case UT_VOXEL_DEFAULT: break;
    }
    return 0;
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
