/* src/raster/raster.h: the rasterizer's interface.  It knows nothing of scenes: it takes
 * screen-space triangles and lines and writes an RGBA float image (DESIGN.md: row 0 on top,
 * samples at pixel centres, top-left rule, depth "less").  Never installed.
 * Precision (float path): edge functions in double from the float corners (src/raster/edges.h:
 * exact products, one rounding per sum, so |E| errs by about 2^-52 of its terms); a shared
 * edge is evaluated from its canonical endpoint order on both sides, so the two values are
 * exact negations, which is what watertightness needs (test_watertight.c). */
#ifndef UT_SRC_RASTER_H
#define UT_SRC_RASTER_H
#include "../core/core.h"
#include "../core/image_impl.h"
#include "../shade/shade.h"
#include "records.h"

#define UT__RA_MAX 8          /* interpolated attributes per vertex */

/* A screen-space vertex: raster x, y in pixels (x right, y down) of the OUTPUT image (the
 * rasterizer scales by the supersampling factor itself), depth z (smaller is nearer, affine
 * in screen space: window z in [0, 1], or the float Z-buffer's key -hither / w in [-1, 0)
 * under perspective), 1/w of clip space (for perspective-correct attributes and the fixed
 * path's Z) and attributes. */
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

/* How pixel work is split among workers.  BANDS (the default): 16-row bands.  The others
 * model a machine's image engines (src/hw): `engines` owners, pixel (x, y) belonging to
 * SGI: (y mod 4) * 5 + (x mod 5) with engines = 20 (the 4D/GTX's 4 x 5 pattern, Akeley &
 * Jermoluk 1988); SCANLINE: y mod engines; TILES: the 16 x 16 tile index mod engines.  Each
 * engine is one work item drawing only its own pixels of every primitive into a shared
 * full-frame sample buffer (owners are disjoint, so there are no races). */
typedef enum ut__interleave { UT__IL_BANDS = 0, UT__IL_SGI, UT__IL_SCANLINE, UT__IL_TILES }
    ut__interleave;

/* A run of covered samples of one triangle in one sample row, for the hardware models:
 * first..last (inclusive) with `covered` samples inside (== last - first + 1 for convex
 * triangles), and whether the colour is constant along it (flat shading: one VRAM block
 * write can fill it).  owner is the band or engine that drew it. */
typedef struct ut__span {
    int      y, first, last, covered;
    uint32_t tri;
    bool     flat;
    int      owner;
} ut__span;
typedef void (*ut__span_fn)(void *user, const ut__span *s);
struct ut__raster_desc;
/* Hand d->span the covered run first..last (covered samples) of triangle ti in row y. */
void ut__span_report(const struct ut__raster_desc *d, int y, int first, int last, int covered,
                     size_t ti, bool flat, int owner);

typedef enum ut__fixed_light { UT__FL_NONE = 0, UT__FL_FLAT, UT__FL_GOURAUD, UT__FL_PHONG }
    ut__fixed_light;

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
    ut__interleave interleave;      /* work split (see above) */
    int          engines;           /* owners for the interleaves other than BANDS */
    size_t      *engine_samples;    /* out, [engines]: samples each engine wrote, or NULL */
    ut__span_fn  span;              /* per covered run, from workers: it must only touch
                                       state of span->owner (e.g. counters per owner) */
    void        *span_user;
    uint8_t     *out_u8;            /* box filter only: also (or instead: out NULL) write
                                       RGBA8 rows, round(clamp(c) * 255) */
    ut__progress_fn progress;       /* per finished band, on the calling thread, or NULL */
    void        *progress_user;
    int          subpixel_bits;     /* fixed path: 4..8, 0 -> 8 */
    int          zbits;             /* fixed path: 16, 24 or 32, 0 -> 24 */
    double       z_hither, z_scale; /* fixed path, perspective (z_hither > 0): window z from
                                       1/w in double, z_scale (1 - z_hither / w), not from
                                       the vertex's float z; 0: from z (orthographic) */
    const ut__lightfx *lightfx;     /* fixed path: light from attr[0..2] (the normal) and the
                                       colour t->rgba per face, vertex or sample */
    ut__fixed_light fixed_light;
    const int32_t *boxes;           /* float path, optional: ut__raster_boxes of the
                                       triangles for this w, h and ss, made by the caller
                                       while they were in its cache; NULL: made here */
    /* The scissor: only output pixels [clip_x0, clip_x1) x [clip_y0, clip_y1) of the w x h
     * frame are drawn and resolved, into out / out_u8 of the clip's size (its width a row);
     * all 0: the whole frame.  Binning, setups, samples and bands are the whole frame's, so
     * each pixel drawn has the bits it has in the whole frame (the whole-pixel blurs read
     * the clip's own pixels, clamped at its borders).  Bands only (no interleave). */
    int          clip_x0, clip_y0, clip_x1, clip_y1;
} ut__raster_desc;

/* The pixels d draws: its scissor, or the whole frame. */
static inline void ut__raster_clip(const ut__raster_desc *d, int *x0, int *y0, int *x1, int *y1)
{
    bool whole = !(d->clip_x0 | d->clip_y0 | d->clip_x1 | d->clip_y1);
    *x0 = whole ? 0 : d->clip_x0;
    *y0 = whole ? 0 : d->clip_y0;
    *x1 = whole ? d->w : d->clip_x1;
    *y1 = whole ? d->h : d->clip_y1;
}
/* The scissor in samples: whether there is one, and samples [sx[0], sx[1]] of sample rows
 * [sy[0], sy[1]] (inclusive) it keeps. */
static inline bool ut__raster_clip_samples(const ut__raster_desc *d, int sx[2], int sy[2])
{
    int x0, y0, x1, y1;
    ut__raster_clip(d, &x0, &y0, &x1, &y1);
    sx[0] = x0 * d->ss;
    sx[1] = x1 * d->ss - 1;
    sy[0] = y0 * d->ss;
    sy[1] = y1 * d->ss - 1;
    return x1 - x0 != d->w || y1 - y0 != d->h;
}
/* The scissor checked against the frame: false if it is not a non-empty part of it, or
 * comes with an interleave. */
bool ut__raster_clip_ok(const ut__raster_desc *d);

struct ut__raster_counts {
    size_t pixels_shaded;     /* samples written by triangles */
    size_t depth_tests, depth_passes, line_pixels;
    size_t tris_degenerate;   /* not drawn: zero area, not finite, or off screen */
    size_t scratch_bytes;     /* sample buffers of all workers, setups and bins */
    uint64_t ops[UT_OPS_N];   /* fixed path: integer operations executed (shade/fixed.h) */
};
typedef struct ut__raster_counts ut__raster_counts;

/* ---- the bands: the work split of both number paths (bands.c) ----
 * Horizontal bands of UT_BAND_ROWS output rows (src/raster/edges.h), each drawn by one
 * worker into its own scratch of sample colours and depths (of the sizes the path asks
 * for), with its own counters; bands are independent, so the image does not depend on the
 * thread count. */
typedef struct ut__bands {
    int     n_bands, threads;     /* threads: at most one per band run, at least 1 */
    int     band0, n_run;         /* the bands run: those the scissor's rows touch */
    size_t  px;                   /* samples of one band */
    size_t  color_size, depth_size;   /* bytes per sample of the scratch (0: none) */
    void   *color, *depth;        /* threads x px samples each, or NULL */
    struct ut__raster_counts *counts;   /* per band */
} ut__bands;
/* The bands of d for up to threads workers (0: the context's), with their scratch (not
 * cleared: each band clears its own) and counters.  UT_ERR_NOMEM leaves nothing allocated. */
ut_status ut__bands_init(ut_context *ctx, const struct ut__raster_desc *d, int threads,
                         size_t color_size, size_t depth_size, ut__bands *b);
/* fn(job, band, worker) for every band the scissor's rows touch, on the pool, d->progress
 * after each. */
ut_status ut__bands_run(ut_context *ctx, const struct ut__raster_desc *d, ut__bands *b,
                        ut__task_fn fn, void *job);
/* The sum of the bands' counters into total (its scratch_bytes: the bands' scratch) and
 * everything freed. */
void      ut__bands_finish(ut_context *ctx, ut__bands *b, struct ut__raster_counts *total);
/* Band band's output rows [prow0, prow1) and sample rows [row0, row1); its scratch of
 * worker `worker`. */
void  ut__band_rows(const struct ut__raster_desc *d, size_t band, int *prow0, int *prow1,
                    int *row0, int *row1);
void *ut__band_color(const ut__bands *b, int worker);
void *ut__band_depth(const ut__bands *b, int worker);

/* Binning shared by the float and fixed rasterizers: a counting sort of n primitives into
 * the n_bands bands of rows_per_band sample rows they touch, keeping drawing order.
 * rows(user, i, &r0, &r1) gives primitive i's sample rows, or false to skip it (rows above
 * the screen count as row 0).  *start gets n_bands + 1 offsets into *items (both
 * allocated; the caller frees them). */
typedef bool (*ut__rows_fn)(const void *user, size_t i, int *r0, int *r1);
ut_status ut__bin(ut_context *ctx, size_t n, ut__rows_fn rows, const void *user,
                  int rows_per_band, int n_bands, uint32_t **items, size_t **start);

/* The float path's sample box of each of tris[0 .. n) for a w x h image of ss x ss samples
 * per pixel (x0, y0, x1, y1 in samples, inclusive; y0 = -1 for a triangle not drawn: zero
 * area, not finite or off screen), 4 per triangle into boxes: what ut__raster_draw bins by
 * and sets triangles up from. */
void ut__raster_boxes(const ut__rtri *tris, size_t n, int w, int h, int ss, int32_t *boxes);

/* Draw tris then lines into out (w * h * 4 floats, row 0 first; may be NULL when d->out_u8
 * is set and the filter is box).  Work is split into
 * horizontal bands of 16 output rows run on the context's pool; each band is owned by one
 * worker, primitives are drawn in order, so the image does not depend on the thread count. */
ut_status ut__raster_draw(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                          size_t n_tris, const ut__rline *lines, size_t n_lines, float *out,
                          ut__raster_counts *counts);

/* Immediate drawing, for one thread, one sample per pixel, the box filter and RGBA8 only
 * (d->out_u8, which begin requires; no floats), no lines, depth-only triangles, span hook or
 * interleave (ut__raster_imm_ok says whether d, out_u8 aside, qualifies): the caller hands the
 * triangles in drawing order, a block at a time, and each is set up and drawn at once into
 * d->out_u8 and a full-frame depth buffer, with the same setup, rows and samples as the bands of
 * ut__raster_draw, so the image and the counters are those ut__raster_draw gives for all
 * of them; nothing is kept, boxed or binned.  begin fills the image with the background;
 * end hands back the counters (scratch_bytes: the depth buffer) and frees. */
typedef struct ut__raster_imm ut__raster_imm;
bool ut__raster_imm_ok(const ut__raster_desc *d, int threads);
ut_status ut__raster_imm_begin(ut_context *ctx, const ut__raster_desc *d,
                               ut__raster_imm **out);
void ut__raster_imm_draw(ut__raster_imm *im, const ut__rtri *tris, size_t n);
void ut__raster_imm_end(ut_context *ctx, ut__raster_imm *im, ut__raster_counts *counts);

/* Test hooks.  ut__raster_cover adds 1 to cover[y * w + x] for every pixel centre the
 * triangle covers, through ut__raster_draw's own band loop (its row masks, spans and run
 * ends; with wide, the wide rows ut__raster_wide() names, where it names any) at ss = 1;
 * ut__raster_cover_ref does the same by testing every sample of the box against the three
 * edges, the rule stated (the two must agree everywhere).  ut__raster_test_u8 is the
 * resolve's float -> byte conversion of n values. */
void ut__raster_cover(const ut__rtri *tri, int w, int h, bool wide, uint32_t *cover);
void ut__raster_cover_ref(const ut__rtri *tri, int w, int h, uint32_t *cover);
void ut__raster_test_u8(const float *src, uint8_t *dst, size_t n);
/* The wide rows this build and CPU have, in this rounding mode: "AVX-512", "AVX2" or NULL
 * (ut__test_switch name "wide-rows" keeps a context's renders off them, "avx512-rows" takes
 * the AVX2 rows where the AVX-512 rows would run). */
const char *ut__raster_wide(void);
/* The fixed-point path (fixed_setup.c, fixed.c; docs/rendering.md, "Fixed-point path"): as
 * ut__raster_draw, for triangles without a shader, flat (t->rgba) or with screen-affine colour
 * attributes (color_attr), box or tent filter, span hook, bands only.  Vertices are snapped to
 * 2^-subpixel_bits of a sample (|X|, |Y| < 2^26 grid units, else the triangle is rejected),
 * edges, Z (zbits) and colours are integers from there on; RGBA8 samples, integer box resolve
 * into d->out_u8 and/or out (bytes / 255).  Bit-identical for every thread count and machine.
 * Lines, shaders, interleaves and depth offsets: UT_ERR_UNSUPPORTED.  Error bounds: Z and
 * colours are the exact plane value rounded, except within 2^-8 of a rounding tie. */
ut_status ut__raster_draw_fixed(ut_context *ctx, const ut__raster_desc *d,
                                const ut__rtri *tris, size_t n_tris, const ut__rline *lines,
                                size_t n_lines, float *out, ut__raster_counts *counts);
/* Test hook: ut__raster_cover with the fixed path's snapping and integer edges (ss = 1). */
void ut__raster_cover_fixed(const ut__rtri *tri, int w, int h, int subpixel_bits,
                            uint32_t *cover);

/* ---- the OpenCL engine's view (src/cl/cl_raster.c, kernels/zbuf.cl) ----
 * Fixed path: the C setups packed into the records the kernel reads (records.h), so both
 * engines start from the same bits.  Float path: the kernel reads the ut__rtri array itself
 * (records.h's UT_RT_*) and sets each triangle up with the arithmetic of edges.h.  Both
 * come with the band bins of the C path. */
typedef struct ut__raster_prep {
    int64_t  *rec;            /* fixed path: UT_FXR_N words per triangle; on input NULL, or
                                 memory of rec_cap bytes to fill (kept by the caller) */
    size_t    rec_cap;
    bool      rec_owned;      /* rec was allocated here (freed by ut__raster_prep_free) */
    uint32_t *bin_tris;       /* triangle indices by band, in drawing order */
    size_t   *bin_start;      /* n_bands + 1 */
    int       n_bands;        /* bands of 16 output rows */
    size_t    n_degenerate;   /* triangles that draw nothing */
    uint64_t  ops[UT_OPS_N];  /* fixed path: operations of the setups */
    size_t    bytes;          /* host memory of the records and bins */
    const int32_t *boxes;     /* float path: ut__raster_boxes of the triangles, binned by */
    int32_t  *boxes_owned;    /* boxes, when made here (freed by ut__raster_prep_free) */
} ut__raster_prep;
/* Fixed path: the records (into p->rec when it is big enough) and the bins; float path: the
 * boxes (d->boxes, or made here) and the bins.  d is checked as ut__raster_draw_fixed /
 * ut__raster_draw check it.  On failure nothing is left allocated. */
ut_status ut__raster_prepare_fixed(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p);
ut_status ut__raster_prepare_float(ut_context *ctx, const ut__raster_desc *d,
                                   const ut__rtri *tris, size_t n, ut__raster_prep *p);
void      ut__raster_prep_free(ut_context *ctx, ut__raster_prep *p);

/* ---- visibility by drawing order (order.c) ----
 * Both take screen-space triangles in scene order and hand back a new array (*out, allocated
 * with the context's hooks; the caller frees it with ut__free) in back-to-front drawing order,
 * to be drawn with depth_test = false.  Polygons that must be split are cut by planes in screen
 * space (x, y, z), where perspective keeps planes planar and z affine: new vertices take x, y, z
 * and inv_w linearly, attributes linearly (UT__INTERP_AFFINE) or as a * inv_w over inv_w
 * (UT__INTERP_PERSPECTIVE), so every interpolant is unchanged; the pieces are fans.  Zero-area
 * and non-finite triangles are dropped.  Side tests: a point is on a plane when |n.(p - o)| is
 * within its first-order rounding bound for coordinates off by 2^-21 of the largest |x|, |y|,
 * |z| of the input (4 to 8 float spacings; order.c).  Coplanar overlapping faces: the
 * lowest-numbered is drawn last and wins (as the Z-buffer keeps the first of equal depths).
 * Work is bounded: at most 16 n + 1024 splits, then the rest goes out in plain depth order
 * (zmax, far first) and `warnings` counts it (also sent to the log hook).  UT_ERR_NOMEM on
 * allocation failure (nothing is returned); stats may be NULL. */
typedef struct ut__order_stats {
    size_t splits;            /* polygons cut in two by a plane */
    size_t polygons_out;      /* triangles handed back */
    size_t tests;             /* painter: pairwise overlap tests */
    size_t nodes, depth;      /* bsp: tree nodes and depth (root = 1) */
    size_t dropped;           /* degenerate or non-finite input triangles */
    size_t warnings;          /* split limit reached, unresolvable pairs */
} ut__order_stats;

/* The painter's algorithm of Newell, Newell and Sancha (1972): sort by farthest z, then before
 * drawing the farthest polygon P check every Q whose z extent overlaps P's (z, x and y extents,
 * P behind Q's plane, Q in front of P's plane, projections disjoint by separating edges); if all
 * fail and Q may go first (the tests with P and Q swapped), Q moves to the front and is marked;
 * if Q was marked already (a cycle) or neither order is provable (they pierce), P is split by
 * Q's plane, else Q by P's, else the first straddling pair among the moved polygons. */
ut_status ut__order_painter(ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                            int n_attr, ut__rtri **out, size_t *n_out, ut__order_stats *st);

/* A BSP tree with polygon splitting: the root is the lowest-numbered polygon (heuristic 0) or,
 * with heuristic 1, the one of up to 8 candidates spread evenly over the list (the lowest-
 * numbered among them) whose plane splits the fewest polygons (counted over the list, or over
 * 512 evenly spaced ones when it is longer).  Coplanar polygons stay in their node.  Drawn back
 * to front for a viewer at z = -infinity: far side, the node's polygons, near side.  Built and
 * walked without recursion.  heuristic outside 0..1: UT_ERR_RANGE. */
ut_status ut__order_bsp(ut_context *ctx, const ut__rtri *in, size_t n, ut__interp interp,
                        int n_attr, int heuristic, ut__rtri **out, size_t *n_out,
                        ut__order_stats *st);
#endif
