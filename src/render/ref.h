/* src/render/ref.h: the reference path (--path ref, docs/rendering.md "Reference path"):
 * every stage in plain double arithmetic, the oracle the float and fixed paths are measured
 * against (test/unit/test_ref.c).  Never installed. */
#ifndef UT_SRC_RENDER_REF_H
#define UT_SRC_RENDER_REF_H
#include "../scene/scene_impl.h"

/* Render sc into img (RGBA8 or RGBAF32) in double precision: the raster modes unlit, flat,
 * gouraud and phong with the Z-buffer, the same geometry, facing, colour and lighting rules,
 * sample positions and resolve filters as the float path.  o is resolved (every default
 * filled in, its size that of img); stats gets the counts and timings (its plan untouched).
 * Textured materials give UT_ERR_UNSUPPORTED; rows are split over the context's pool and the
 * image does not depend on the thread count. */
ut_status ut__render_ref(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                         ut_image *img, ut_render_stats *stats);
#endif
