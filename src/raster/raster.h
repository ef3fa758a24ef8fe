/* src/raster/raster.h: the rasterizer's interface.  It knows nothing of scenes: it takes
 * screen-space triangles and writes a colour and a depth buffer (DESIGN.md: row 0 on top,
 * samples at pixel centres, top-left rule, depth "less").  Never installed. */
#ifndef UT_SRC_RASTER_H
#define UT_SRC_RASTER_H
#include "../core/core.h"

/* One screen-space triangle: raster coordinates in pixels (x right, y down), depth in [0, 1]
 * (affine in screen space, so interpolating it linearly is perspective-correct), and a flat
 * colour (linear RGBA). */
typedef struct ut__rtri {
    float x[3], y[3], z[3];
    float rgba[4];
} ut__rtri;

typedef struct ut__target {
    int    w, h;
    float *color;       /* 4 floats per pixel, row 0 first */
    float *depth;       /* 1 float per pixel, or NULL: no depth test (draw in order) */
} ut__target;

typedef struct ut__raster_counts {
    size_t pixels_shaded, depth_tests, depth_passes, tris_degenerate;
} ut__raster_counts;

/* Float path, flat colour.  Coverage: pixel centre p is inside when each edge function
 * E(p) > 0, or E(p) == 0 on a top or left edge.  Each edge is evaluated with its endpoints
 * in a canonical (lexicographic) order and negated when reversed, so the two triangles of a
 * shared edge compute bit-identical values of opposite sign: no pixel is covered twice or
 * missed (test/hard/test_watertight.c).  Work is split into horizontal bands run on the
 * context's pool; each pixel is owned by one band and triangles are drawn in order, so the
 * image does not depend on the thread count. */
ut_status ut__raster_flat(ut_context *ctx, int threads, ut__target *t, const ut__rtri *tris,
                          size_t n, ut__raster_counts *counts);

/* Test hook: add 1 to cover[y * w + x] for every pixel the triangle covers (same rule). */
void ut__raster_cover(const ut__rtri *tri, int w, int h, uint32_t *cover);
#endif
