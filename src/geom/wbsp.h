/* src/geom/wbsp.h: a BSP tree over world-space triangles, built once and walked back to front
 * for any number of views (wbsp.c).  Never installed.
 *
 * Build: the root of each subtree is, among up to UT__WBSP_CANDIDATES candidates spread
 * evenly over the subtree's list (the first is the lowest-numbered), the one whose plane
 * splits the fewest polygons of the list (counted over the whole list when it holds at most
 * UT__WBSP_SAMPLE, else over that many evenly spaced ones); "fewest" is the smaller split
 * count, ties go to the lower-numbered candidate.  The choice depends only on the input, so
 * the tree is deterministic.  Polygons in the root's plane stay in the node; those that
 * straddle it are cut in double (Sutherland-Hodgman, pieces fanned into triangles).  Each
 * piece keeps its source triangle's index and, per corner, the barycentric weights of that
 * corner in its source triangle, so any attribute is interpolated exactly as a linear
 * function over the source.  A vertex is on a plane when its signed distance is within
 * 2^-30 times the largest coordinate magnitude of the input.  Triangles with a zero or
 * non-finite normal are dropped.  Work is bounded: at most 16 n + 1024 splits, then
 * UT_ERR_RANGE (nothing is returned).
 *
 * Walk: back to front from the viewer: for a perspective eye, a node's far side is the side
 * of its plane that does not hold the eye; for an orthographic view direction d, the far side
 * is the one d points into (n . d > 0: the back).  An eye on a plane (or d parallel to it)
 * sees the node's polygons edge-on: the back subtree is drawn first.  A node's own polygons
 * go out in descending source order (the lowest-numbered of coplanar faces is drawn last
 * and wins, as with the Z-buffer). */
#ifndef UT_SRC_GEOM_WBSP_H
#define UT_SRC_GEOM_WBSP_H
#include "../core/core.h"
#include <stdint.h>

#define UT__WBSP_CANDIDATES 8
#define UT__WBSP_SAMPLE     512

typedef struct ut__wbsp_piece {
    double   p[3][3];         /* corners, world space */
    double   w[3][3];         /* w[k]: corner k's barycentric weights in the source triangle */
    double   n[3], d;         /* plane n . x = d (unit n, the source triangle's) */
    uint32_t src;             /* source triangle index */
} ut__wbsp_piece;

typedef struct ut__wbsp_stats {
    size_t nodes, pieces, splits, depth, dropped;
} ut__wbsp_stats;

typedef struct ut__wbsp ut__wbsp;

/* The tree over n triangles (tri[i][k]: corner k of triangle i); *out is NULL on failure. */
ut_status ut__wbsp_build(ut_context *ctx, const double (*tri)[3][3], size_t n, ut__wbsp **out);
void      ut__wbsp_free(ut_context *ctx, ut__wbsp *b);
void      ut__wbsp_stats_get(const ut__wbsp *b, ut__wbsp_stats *st);
size_t    ut__wbsp_bytes(const ut__wbsp *b);   /* the tree's memory */
/* Piece i (i < stats.pieces). */
const ut__wbsp_piece *ut__wbsp_piece_at(const ut__wbsp *b, size_t i);
/* The pieces' indices in back-to-front order into order[0 .. stats.pieces): ortho false, v is
 * the eye position; ortho true, v is the view direction (any length, not zero). */
ut_status ut__wbsp_order(ut_context *ctx, const ut__wbsp *b, bool ortho, const double v[3],
                         size_t *order);

/* The tree kept on the context across renders (wbsp_keep.c): the tree over tri[0 .. n), as
 * ut__wbsp_build makes it, taken from ctx's kept tree when that was built from the same n
 * triangles, byte for byte (*reused true; the input is compared in full, so no collision can
 * give a wrong tree), else built and kept in its place, the keep then taking over *tri (set
 * to NULL).  One tree at a time: ut__wbsp_release it before the next call.  A failed build
 * (UT_ERR_RANGE: over the split bound) keeps nothing.  Test switch "kept-trees" off: built
 * every time, nothing kept. */
ut_status ut__wbsp_get(ut_context *ctx, double (**tri)[3][3], size_t n, const ut__wbsp **out,
                       bool *reused);
void      ut__wbsp_release(ut_context *ctx, const ut__wbsp *b);  /* frees all but the kept */
size_t    ut__wbsp_kept_bytes(const ut_context *ctx);            /* 0: none kept */
void      ut__wbsp_kept_drop(ut_context *ctx);
#endif
