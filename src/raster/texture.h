/* src/raster/texture.h: textures for the raster modes.  A texture is an immutable set of
 * linear RGBA float levels built once from a ut_image and then read, without locks, by the
 * render workers.  Coordinates (include/utah/scene.h): (u, v) with v up; texel space
 * s = u W, t = (1 - v) H; texel (i, j) covers [i, i+1) x [j, j+1), centre (i + .5, j + .5).
 * Precision: nearest/bilinear/trilinear in float (bilinear weights err by ~2^-20 of a texel);
 * area in double: exact box means up to ~1e-12 relative for boxes of >= 1e-4 texel^2
 * (test_texture.c checks box means against brute-force sums to 1e-6).  Never installed. */
#ifndef UT_SRC_RASTER_TEXTURE_H
#define UT_SRC_RASTER_TEXTURE_H
#include "../core/core.h"
#include "utah/scene.h"

#define UT__TEX_MAX_LEVELS 17   /* 65536 -> 1 */

typedef struct ut__texture ut__texture;

/* Build a texture from img (copied; 8-bit and packed formats expanded as ut_image_get does,
 * non-finite values stored as 0).  o may be NULL.  Trilinear builds the mip pyramid: level
 * k is max(1, W >> k) x max(1, H >> k), each texel the box-filtered mean of the area it
 * covers in level k - 1 (exactly the 2 x 2 mean where the size halves evenly); area builds
 * a double summed-area table of level 0.  Every allocation is checked; on failure *out is
 * NULL and nothing is left allocated. */
ut_status ut__texture_create(ut_context *ctx, const ut_image *img, const ut_texture_opts *o,
                             ut__texture **out);
/* The same with the mip levels given (a trilinear texture whose level k is levels[k]; n >= 1;
 * level k must be max(1, W >> k) x max(1, H >> k) of level 0's W x H, else UT_ERR_ARG):
 * user-made mipmaps, and the test hook for level selection.  Missing coarser levels are
 * built by the box filter. */
ut_status ut__texture_create_levels(ut_context *ctx, const ut_image *const *levels, int n,
                                    const ut_texture_opts *o, ut__texture **out);
void      ut__texture_free(ut__texture *t);             /* NULL: no-op */

/* The filtered colour at (u, v).  d is the footprint of the sample: d[0] = du/dx,
 * d[1] = dv/dx, d[2] = du/dy, d[3] = dv/dy, in uv units per pixel (or per sample under
 * supersampling); NULL (or a non-finite entry) means a point footprint: trilinear then reads
 * level 0 and area averages a one-texel box.  Nearest and bilinear ignore d.
 * Area: the pixel's footprint is the quadrilateral its four corners (+-1/2, +-1/2) map to;
 * its axis-aligned bounding box in texel space is [s - hs, s + hs] x [t - ht, t + ht] with
 * hs = W (|du/dx| + |du/dy|) / 2, ht = H (|dv/dx| + |dv/dy|) / 2, and the result is the exact
 * mean of the texture over that box (ut__texture_box).  Thread-safe (reads only). */
void ut__texture_sample(const ut__texture *t, float u, float v, const float *d, float rgba[4]);
/* The exact mean of the texture (level 0, wrapped or clamped by its wrap mode, each texel a
 * constant over its square) over the texel-space box [s0, s1] x [t0, t1] (s0 <= s1, t0 <= t1;
 * a box narrower than 1e-4 texel is widened to that about its centre).  Boxes within a 2 x 2
 * texel span are summed directly; larger ones use the summed-area table: the integral
 * F(s, t) over [0, s] x [0, t] is the bilinear interpolation of the table (exact, since F is
 * bilinear within each texel), extended periodically for repeat (k whole periods plus the
 * remainder: a box across the edge is split at it) or by the edge texels for clamp.
 * Only for textures built with UT_TEX_AREA (others: the direct sum, any box size). */
void ut__texture_box(const ut__texture *t, double s0, double t0, double s1, double t1,
                     float rgba[4]);

/* Inspection (tests, stats): level count, and level k's size and texels (RGBA, row 0 on
 * top); NULL when k is out of range. */
int          ut__texture_levels(const ut__texture *t);
const float *ut__texture_level(const ut__texture *t, int k, int *w, int *h);
ut_tex_filter ut__texture_filter(const ut__texture *t);
/* Bytes the texture holds (levels and table). */
size_t       ut__texture_bytes(const ut__texture *t);
#endif
