/* src/raster/records.h: what the Z-buffer kernels read of the rasterizers' triangles, the
 * same layouts on both sides (shared with the kernels: src/core/clc.h; the C side checks
 * them against its structs in cl_raster.c).
 *   A fixed-path setup, packed by ut__raster_prepare_fixed: UT_FXR_N int64 per triangle.
 *   A float-path triangle, ut__rtri itself, read by the kernel as UT_RT_N 4-byte words:
 *   per corner x y z 1/w and UT__RA_MAX attributes, then rgba, then prim. */
#ifndef UT_SRC_RASTER_RECORDS_H
#define UT_SRC_RASTER_RECORDS_H

/* the fixed setup: edges A, B, C (C with the top-left bias) and the biases, the doubled
 * area, corner depths and the depth step, corner colours (3 x 3) and their steps, corner
 * normals (3 x 3) and their steps, the object colour (Q.14), the material, the flat colour
 * (RGBA8 in a word), the sample box (x0, y0, x1, y1; x0 = -1: draws nothing) */
#define UT_FXR_A 0
#define UT_FXR_B 3
#define UT_FXR_C 6
#define UT_FXR_BIAS 9
#define UT_FXR_AREA2 12
#define UT_FXR_Z 13
#define UT_FXR_ZDX 16
#define UT_FXR_COL 17
#define UT_FXR_CDX 26
#define UT_FXR_NQ 29
#define UT_FXR_NDX 38
#define UT_FXR_CQ 41
#define UT_FXR_PRIM 44
#define UT_FXR_RGBA 45
#define UT_FXR_BOX 46
#define UT_FXR_N 50

/* the float triangle (ut__rtri): a corner is UT_RT_VERT words (x y z 1/w, 8 attributes) */
#define UT_RT_VERT 12
#define UT_RT_RGBA 36
#define UT_RT_PRIM 40
#define UT_RT_N 41
#endif
