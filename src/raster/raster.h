/* src/raster/raster.h: the rasterizer's interface.  It knows nothing of scenes: it takes
 * screen-space triangles and lines and writes an RGBA float image (DESIGN.md: row 0 on top,
 * samples at pixel centres, top-left rule, depth "less").  Never installed.
 * Precision (float path): edge functions in float on coordinates < 2^16 px carry a relative
 * error of about 2^-22 of |E|; shared edges are evaluated identically from both sides
 * (canonical endpoint order), which is what watertightness needs (test_watertight.c). */
#ifndef UT_SRC_RASTER_H
#define UT_SRC_RASTER_H
#include "../core/core.h"

#define UT__RA_MAX 8          /* interpolated attributes per vertex */

/* A screen-space vertex: raster x, y in pixels (x right, y down) of the OUTPUT image (the
 * rasterizer scales by the supersampling factor itself), depth z in [0, 1] (affine in screen
 * space), 1/w of clip space (for perspective-correct attributes) and attributes. */
typedef struct ut__rvert {
    float x, y, z, inv_w;
    float a[UT__RA_MAX];
} ut__rvert;

typedef struct ut__rtri {
    ut__rvert v[3];
    float     rgba[4];        /* flat colour (when neither a shader nor colour attributes) */
    uint32_t  prim;           /* the caller's id, handed to the shader */
} ut__rtri;

/* A line segment in output raster coordinates with a flat colour. */
typedef struct ut__rline {
    float x[2], y[2], z[2];
    float rgba[4];
} ut__rline;

/* Per-sample shading: interpolated attributes in, linear RGBA out.  dadx and dady are the
 * attributes' derivatives per OUTPUT pixel in x and y (finite differences of the exact
 * interpolant one pixel over) when the description asks for them, else NULL: texture
 * footprints use them.  Called from worker threads: it must only read shared state. */
typedef void (*ut__shade_fn)(const void *user, const ut__rtri *t, const float *attr,
                             const float *dadx, const float *dady, float rgba[4]);

typedef enum ut__interp {
    UT__INTERP_AFFINE = 0,    /* screen-linear: Gouraud's plane equations c = Ax + By + C */
    UT__INTERP_PERSPECTIVE    /* a/w and 1/w interpolated, divided per sample */
} ut__interp;

typedef enum ut__filter { UT__FILTER_BOX = 0, UT__FILTER_TENT3, UT__FILTER_TENT5 } ut__filter;

typedef struct ut__raster_desc {
    int          w, h;              /* output size in pixels */
    int          ss;                /* N x N samples per pixel, 1..16 */
    ut__filter   filter;            /* box: mean of a pixel's samples; tent3/tent5: then the
                                       separable (1 2 1)/4 or (1 2 4 2 1)/10 over pixels */
    bool         depth_test;        /* z-buffer per sample; false: draw in order */
    bool         tris_depth_only;   /* triangles write depth, not colour (hidden lines) */
    float        offset_factor;     /* triangles' depth += factor * max|dz/dpx| + units * 2^-23 */
    float        offset_units;
    bool         lines_depth_test;  /* lines tested ("<=") against the depth buffer */
    int          n_attr;            /* attributes interpolated (0..UT__RA_MAX) */
    ut__interp   interp;
    bool         color_attr;        /* attr[0..2] is the colour (Gouraud) */
    ut__shade_fn shade;             /* per-sample shader, or NULL */
    bool         derivs;            /* hand the shader dadx/dady */
    const void  *shade_user;
    float        background[4];
    int          threads;           /* 0: the context's */
} ut__raster_desc;

typedef struct ut__raster_counts {
    size_t pixels_shaded;     /* samples written by triangles */
    size_t depth_tests, depth_passes, line_pixels;
    size_t tris_degenerate;   /* not drawn: zero area, not finite, or off screen */
    size_t scratch_bytes;     /* sample buffers of all workers, setups and bins */
} ut__raster_counts;

/* Draw tris then lines into out (w * h * 4 floats, row 0 first).  Work is split into
 * horizontal bands of 16 output rows run on the context's pool; each band is owned by one
 * worker, primitives are drawn in order, so the image does not depend on the thread count. */
ut_status ut__raster_draw(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                          size_t n_tris, const ut__rline *lines, size_t n_lines, float *out,
                          ut__raster_counts *counts);

/* Test hook: add 1 to cover[y * w + x] for every pixel centre the triangle covers (the rule
 * ut__raster_draw uses, at ss = 1). */
void ut__raster_cover(const ut__rtri *tri, int w, int h, uint32_t *cover);
#endif
