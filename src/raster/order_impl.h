/* src/raster/order_impl.h: what the painter's algorithm (painter.c) and the BSP tree
 * (bsp.c) share (order.c): the pool of screen-space polygons with their planes, the plane
 * side and overlap tests, splitting by a plane and the output in drawing order.  Never
 * installed. */
#ifndef UT_SRC_RASTER_ORDER_IMPL_H
#define UT_SRC_RASTER_ORDER_IMPL_H
#include "raster.h"
#include "../core/core.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NIL ((size_t)-1)
/* Each screen coordinate is taken to be off by up to 2 EPS S (S: the largest magnitude on that
 * axis), 4 to 8 float spacings: they come from a few float operations (divide, viewport).  A
 * looser band orders more nearly touching surfaces by index instead of depth, so more pixels
 * differ from the Z-buffer image (test/unit/test_visibility.c bounds the fraction). */
#define EPS (1.0 / 4194304.0)
#define FRONT_BIT 1           /* some vertex strictly on the viewer's side */
#define BACK_BIT 2            /* some vertex strictly on the far side */

/* A convex screen-space piece (always a triangle here) with its supporting plane.  Pieces of
 * a split keep their parent's plane, so the pieces of one polygon are exactly coplanar. */
typedef struct poly {
    ut__rtri t;
    double   n[3], o[3];      /* plane: s(p) = n . (p - o); n[2] < 0, so s > 0 faces the viewer */
    double   b[3];            /* per-axis rounding bound of n (side_tol) */
    double   ext[3];          /* extent of the polygon that defined the plane */
    double   tol_max;         /* the largest tolerance side() can give for this plane */
    double   area2;           /* signed doubled area in x, y */
    uint32_t idx;             /* input index; pieces keep their original's */
} poly;

/* What the painter's scan touches, kept small and apart from the polygons (cache). */
typedef struct phot {
    float  lo[3], hi[3];      /* extents (exact: the coordinates are floats) */
    size_t next, prev;        /* painter's list */
    bool   marked;            /* painter: moved to the front once */
} phot;

typedef struct ord {
    ut_context      *ctx;
    ut__interp       interp;
    int              n_attr;
    double           S[3];    /* coordinate magnitudes: max |x|, |y|, |z| over the input */
    poly            *p;
    phot            *h;       /* h[i] belongs to p[i] */
    size_t           n, cap, cap_h;
    size_t           max_splits;
    ut__order_stats *st;
    ut__rtri        *out;
    size_t           n_out, cap_out;
} ord;

/* FRONT_BIT | BACK_BIT of a's vertices against pl's plane (0: coplanar); s, c get each
 * vertex's signed distance and side (s may be NULL). */
int       ut__ord_classify(const ord *o, const poly *a, const poly *pl, double s[3], int c[3]);
/* Newell-Newell-Sancha: may pool entry ai be drawn before bi (ai never hides bi)? */
bool      ut__ord_can_precede(const ord *o, size_t ai, size_t bi);
/* Split pool entry ai by the plane of pi: the front pieces appended first (*nf), then the
 * back ones (*nb); *split false (nothing appended) if ai does not straddle the plane. */
ut_status ut__ord_split(ord *o, size_t ai, size_t pi, bool *split, size_t *nf, size_t *nb);
/* Append q's triangle to the output. */
ut_status ut__ord_emit(ord *o, const poly *q);
/* Count a warning and hand it to the context's log. */
void ut__ord_warn(ord *o, const char *what);
/* The scale, the stats and the pool of the non-degenerate input; freed by ut__ord_free, or
 * by ut__ord_finish, which hands the output over. */
ut_status ut__ord_init(ord *o, ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                       int n_attr, ut__order_stats *st);
void ut__ord_free(ord *o);
ut_status ut__ord_finish(ord *o, ut__rtri **out, size_t *n_out);
/* Does pool entry a straddle pl's plane (vertices strictly on both sides)? */
bool ut__ord_straddles(const ord *o, size_t a, size_t pl);
/* The plain order: farthest zmax first, then input index, then pool entry (qsort). */
typedef struct zkey { double z; uint32_t idx; size_t id; } zkey;
int       ut__ord_zkey_cmp(const void *pa, const void *pb);
/* Emit pool entries ids[0 .. m) sorted far to near by zmax, then input index. */
ut_status ut__ord_emit_sorted(ord *o, const size_t *ids, size_t m);
#endif
