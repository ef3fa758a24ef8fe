/* src/render/ref.h: the reference path (--path ref, docs/rendering.md "Reference path"):
 * every stage in plain double arithmetic, the oracle the float and fixed paths are measured
 * against (test/unit/test_ref.c).  Never installed. */
#ifndef UT_SRC_RENDER_REF_H
#define UT_SRC_RENDER_REF_H
#include "../scene/scene_impl.h"
#include "../core/image_impl.h"

/* What a reference render is asked for (filled from the frame descriptor). */
typedef struct ut__ref_desc {
    int         width, height;
    int         ss;               /* ss x ss samples per pixel */
    ut__filter  filter;
    ut_mode     mode;             /* unlit, flat, gouraud or phong */
    ut_view     view;
    ut_lighting lighting;
    bool        perspective_color;
    int         tess;             /* patches: uniform tess x tess, 0: adaptive by tol */
    double      tol;              /* 0: a tenth of a pixel */
    int         threads;
    bool        alpha;            /* a transparent background: alpha is coverage */
} ut__ref_desc;

/* Render sc into img (RGBA8 or RGBAF32 of d's size) in double precision: the raster modes
 * unlit, flat, gouraud and phong with the Z-buffer, the same geometry, facing, colour and
 * lighting rules, sample positions and resolve filters as the float path (textures are
 * not sampled: the plan refuses textured scenes); the counts into *stats, the times and
 * scratch into *rep.  Rows are split over the context's pool and the image does not depend
 * on the thread count. */
ut_status ut__render_ref(ut_context *ctx, const ut_scene *sc, const ut__ref_desc *d,
                         ut_image *img, ut_raster_stats *stats, ut__report *rep);
#endif
