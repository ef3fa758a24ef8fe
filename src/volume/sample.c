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
    ut__vc_transfer(sc->tf, (long)sc->n_tf, s, v->vmin, v->vmax, rgba);
}
