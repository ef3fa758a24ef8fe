/* src/geom/hidden_impl.h: the state of Appel's hidden lines shared by hidden.c (the faces,
 * the contour and each line's QI) and hidden_isect.c (the intersection lines); the
 * tolerances of docs/rendering.md "Hidden lines (Appel)".  Never installed. */
#ifndef UT_SRC_GEOM_HIDDEN_IMPL_H
#define UT_SRC_GEOM_HIDDEN_IMPL_H
#include "geom.h"

#define HL_COPLANAR 1e-9     /* depth: a face is in front when nearer by more than this
                                times the depth span of the vertices (hl.eps_z) */
#define HL_MERGE 1e-10       /* breakpoints closer than this times the image size are one
                                (and at a line's end none; a line that short draws nothing) */
#define HL_TIE   1e-9        /* relative: a crossing at equal depths, or a piercing on a
                                face's outline, within this is a tie (counted directly) */
#define HL_NONE  UINT32_MAX

typedef struct hl_face {
    uint32_t v[3];
    double   area2;          /* orient(v0, v1, v2) in screen space; 0: no occluder */
    int      box[4];         /* grid cells x0, y0, x1, y1 */
    double   lo[3], hi[3];   /* its box in x, y, z: the quick rejections */
} hl_face;

typedef struct hl_edge {     /* an edge of the faces, ends in index order (a < b) */
    uint32_t a, b;
    int      weight;         /* faces on its left (a -> b) less faces on its right */
    uint32_t face[2];        /* its first two faces (HL_NONE: none) */
    uint32_t n_faces;
} hl_edge;

typedef struct hl_grid {
    int       n, cells;      /* n x n cells over the image */
    double    cw, ch;        /* cell size, px */
    uint32_t *start, *ids;   /* cell c holds ids[start[c] .. start[c + 1]) */
} hl_grid;

typedef struct hl_brk { double t; int d; } hl_brk;

typedef struct hl {
    ut_context       *ctx;
    const ut__hl_in  *in;
    hl_face          *f;
    hl_edge          *e;             /* every face edge once */
    size_t            n_e, cap_e;
    uint32_t         *contour;       /* edges of nonzero weight */
    size_t            n_contour;
    hl_grid           gf, gc;        /* faces, contour edges */
    uint32_t         *stamp_f, *stamp_c;
    uint32_t          tick;
    hl_brk           *brk;
    size_t            n_brk, cap_brk;
    bool              tie;           /* the line's breakpoints hold a tie */
    int              *qi;            /* QI of each piece of the line */
    size_t            cap_qi;
    ut__hl_out       *out;
    double            eps_z;         /* HL_COPLANAR x the depth span */
} hl;

/* One drawn segment: ends p, q (x, y, z) and the faces it lies on (never its occluders). */
typedef struct hl_line {
    const double *p, *q;
    uint32_t      va, vb;            /* its vertices (HL_NONE for an intersection line) */
    uint32_t      own[2];            /* intersection line: its two faces */
    double        lo[3], hi[3];      /* its box */
} hl_line;

/* Do boxes a and b overlap in x and y, and does a reach nearer than b's farthest? */
static inline bool boxes_meet(const double alo[3], const double ahi[3], const double blo[3],
                       const double bhi[3])
{
    return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] &&
           alo[2] <= bhi[2];
}

static inline const double *vtx(const hl *h, uint32_t i)
{
    return h->in->v[i];
}
/* Every crossing of two faces as an extra line into h->out (hidden_isect.c). */
ut_status ut__hl_intersections(hl *h);
#endif
