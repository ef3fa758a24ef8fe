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

/* Edge a->b at p as (b - a) x (p - a), computed from the lexicographically smaller end so that
 * the two triangles sharing the edge get exact negations. */
static inline double ut__ref_edge(double ax, double ay, double bx, double by, double px,
                                  double py)
{
    bool swap = bx < ax || (bx == ax && by < ay);
    double e;
    if (swap)
        e = (ax - bx) * (py - by) - (ay - by) * (px - bx);
    else
        e = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
    return swap ? -e : e;
}

static inline bool ut__ref_top_left(double ax, double ay, double bx, double by)
{
    return by - ay < 0 || (by == ay && bx - ax > 0);
}

/* Whether t (area: its doubled signed area, ut__ref_edge of its corners, non-zero) covers
 * the sample at (px, py) under the top-left rule; then its barycentrics l and depth z. */
static inline bool ut__ref_cover(const ut__ref_tri *t, double area, double px, double py,
                                 double l[3], double *z)
{
    int v[3] = { 0, 1, 2 }, k;
    double e[3];
    if (area < 0) {                  /* orient so that every edge is >= 0 inside */
        v[1] = 2;
        v[2] = 1;
    }
    for (k = 0; k < 3; k++) {        /* e[k]: the edge opposite v[k] */
        int a = v[(k + 1) % 3], b = v[(k + 2) % 3];
        e[k] = ut__ref_edge(t->x[a], t->y[a], t->x[b], t->y[b], px, py);
        if (e[k] < 0 || (e[k] == 0 && !ut__ref_top_left(t->x[a], t->y[a], t->x[b], t->y[b])))
            return false;
    }
    for (k = 0; k < 3; k++)
        l[v[k]] = e[k] / (e[0] + e[1] + e[2]);
    *z = l[0] * t->z[0] + l[1] * t->z[1] + l[2] * t->z[2];
    return true;
}

/* Visible-surface methods without a Z-buffer over the reference path's triangles (hsr.c):
 * sample rows [y0, y1) of a W-sample-wide grid into col (RGBA doubles, (y - y0) W + x,
 * holding the background), each covered sample shaded by shade(user, t, l, rgba) with its
 * barycentrics.  The scan-line method (Watkins): an edge table of the triangles by first
 * row, an active list, and per row the covered spans cut at every span end, each piece's
 * nearest triangle found at its two ends and the piece split where the nearest changes.
 * Warnock's: the window recursively quartered until it is empty, holds one triangle, is
 * covered by a triangle in front of all the others, or is one sample.  Both take the
 * triangles that meet the rows (list, in drawing order) and scratch of ut__hsr_scratch(n)
 * indices; the counts are added to cnt[0] (samples shaded), cnt[1] (depth comparisons),
 * cnt[2] (spans or windows). */
typedef void (*ut__ref_shade_fn)(const void *user, const ut__ref_tri *t, const double l[3],
                                 double rgba[4]);
size_t ut__hsr_scratch(size_t n, int W, int rows);
void   ut__hsr_scanline(const ut__ref_tri *t, const uint32_t *list, size_t n, int W, int y0,
                        int y1, double *col, ut__ref_shade_fn shade, const void *user,
                        uint32_t *scratch, size_t cnt[3]);
void   ut__hsr_warnock(const ut__ref_tri *t, const uint32_t *list, size_t n, int W, int y0,
                       int y1, double *col, ut__ref_shade_fn shade, const void *user,
                       uint32_t *scratch, size_t cnt[3]);

/* What a reference render is asked for (filled from the frame descriptor). */
typedef struct ut__ref_desc {
    int         width, height;    /* the whole frame */
    ut_region   region;           /* the pixels drawn into img (its size); all 0: the frame */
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
    bool        vertex_colors;    /* unlit: meshes' vertex colours interpolated as gouraud's */
    ut_visibility visibility;     /* zbuffer (0), scanline or warnock (hsr.c) */
} ut__ref_desc;

/* Render sc into img (RGBA8 or RGBAF32 of d's size, or of d->region's, which the Z-buffer
 * method draws alone: its samples and resolve, every triangle set up in the frame's
 * coordinates; scan-line, Warnock and --aa area take no region) in double precision: the
 * raster modes unlit, flat, gouraud and phong with the Z-buffer, the same geometry, facing,
 * colour and lighting rules, sample positions and resolve filters as the float path
 * (textures are not sampled: the plan refuses textured scenes); the counts into *stats, the
 * times and scratch into *rep.  Rows are split over the context's pool and the image does
 * not depend on the thread count. */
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
