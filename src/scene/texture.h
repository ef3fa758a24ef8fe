/* src/scene/texture.h: a scene's textures.  A texture is an immutable set of
 * linear RGBA float levels built once from a ut_image and then read, without locks, by the
 * render workers.  Coordinates (include/utah/scene.h): (u, v) with v up; texel space
 * s = u W, t = (1 - v) H; texel (i, j) covers [i, i+1) x [j, j+1), centre (i + .5, j + .5).
 * Precision: nearest/bilinear/trilinear in float (bilinear weights err by ~2^-20 of a texel);
 * area in double: exact box means up to ~1e-12 relative for boxes of >= 1e-4 texel^2
 * (test_texture.c checks box means against brute-force sums to 1e-6).  Never installed. */
#ifndef UT_SRC_SCENE_TEXTURE_H
#define UT_SRC_SCENE_TEXTURE_H
#include "../core/core.h"
#include "utah/scene.h"

#define UT__TEX_MAX_LEVELS 17   /* 65536 -> 1 */

/* The levels (and table) the samplers of src/shade/texture.c read. */
typedef struct ut__texture {
    ut_context   *ctx;
    ut_tex_filter filter;          /* resolved: never DEFAULT */
    bool          repeat;          /* else clamp to edge */
    int           n_levels;        /* 1 unless trilinear */
    int           w[UT__TEX_MAX_LEVELS], h[UT__TEX_MAX_LEVELS];
    float        *level[UT__TEX_MAX_LEVELS];   /* RGBA, row 0 on top */
    double       *sat;             /* area: (W + 1) x (H + 1) RGBA sums, or NULL */
    size_t        bytes;
} ut__texture;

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

/* Inspection (tests, stats): level count, and level k's size and texels (RGBA, row 0 on
 * top); NULL when k is out of range. */
int          ut__texture_levels(const ut__texture *t);
const float *ut__texture_level(const ut__texture *t, int k, int *w, int *h);
ut_tex_filter ut__texture_filter(const ut__texture *t);
/* Bytes the texture holds (levels and table). */
size_t       ut__texture_bytes(const ut__texture *t);
#endif
