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

#define UT_VOXEL_TMPL "sample_tmpl.h"
#include "voxel_each.h"

double ut__vol_sample(const ut__volume *v, ut_volume_interp f, double x, double y, double z)
{
    switch (v->type) {
#define SAMPLE_CASE(E, T, S)                                                              \
    case E: return sample_##S(v, f, x, y, z);
    UT__VOXEL_TYPES(SAMPLE_CASE)
#undef SAMPLE_CASE
    case UT_VOXEL_DEFAULT: break;
    }
    return 0;
}

void ut__vol_transfer(const ut_scene *sc, const ut__volume *v, double s, double rgba[4])
{
    ut__vc_transfer(sc->tf, (long)sc->n_tf, s, v->vmin, v->vmax, rgba);
}
