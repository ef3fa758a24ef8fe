/* src/render/ref.h: the reference path (--path ref, docs/rendering.md "Reference path"):
 * every stage in plain double arithmetic, the oracle the float and fixed paths are measured
 * against (test/unit/test_ref.c).  Never installed. */
#ifndef UT_SRC_RENDER_REF_H
#define UT_SRC_RENDER_REF_H
#include "../scene/scene_impl.h"
#include "../core/image_impl.h"

#define UT__REF_NA 6   /* attributes: gouraud colour (3), phong normal + position (6) */

/* A screen-space triangle of the reference path: x, y in samples (pixels under --aa area),
 * z in [0, 1], 1/w and the attributes per corner, the flat colour, the material record
 * (shade.h) and the sample bounding box. */
typedef struct ut__ref_tri {
    double x[3], y[3], z[3], iw[3], a[3][UT__REF_NA];
    double rgba[4];
    const double *m;
    int    x0, y0, x1, y1;
} ut__ref_tri;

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
    bool        area;             /* --aa area: exact area coverage (area.c), ss 1 */
} ut__ref_desc;

/* Render sc into img (RGBA8 or RGBAF32 of d's size) in double precision: the raster modes
 * unlit, flat, gouraud and phong with the Z-buffer, the same geometry, facing, colour and
 * lighting rules, sample positions and resolve filters as the float path (textures are
 * not sampled: the plan refuses textured scenes); the counts into *stats, the times and
 * scratch into *rep.  Rows are split over the context's pool and the image does not depend
 * on the thread count. */
/* Exact area coverage (area.c): each pixel the integral of the visible colour over its
 * square, from n screen triangles t in drawing order (x, y in pixels; unlit and flat colours
 * constant, gouraud screen-affine), over background bg (RGBA), into out (w * h RGBA).  One
 * thread; the fragments and visible pieces counted into st (depth_tests, pixels_shaded).
 * UT_ERR_NOMEM when its scratch cannot grow. */
typedef struct ut__area ut__area;
ut_status ut__area_new(ut_context *ctx, bool gouraud, ut__area **out);
void      ut__area_free(ut__area *s);             /* NULL: no-op */
ut_status ut__area_draw(ut__area *s, const ut__ref_tri *t, size_t n, int w, int h,
                        const double bg[4], float *out, ut_raster_stats *st);

ut_status ut__render_ref(ut_context *ctx, const ut_scene *sc, const ut__ref_desc *d,
                         ut_image *img, ut_raster_stats *stats, ut__report *rep);
#endif
