/* src/raster/rast_impl.h: the float rasterizer's own state, shared by its stage files:
 * triangle setup (this header), binning (bin.c), the bands (bands.c, rast.c), the
 * row loops (rows.c, and rows_avx512.c or rows_avx2.c where the CPU has them), lines (lines.c)
 * and the
 * resolve (resolve.c).  The leaf arithmetic is src/raster/edges.h's, which the kernels run
 * too.  Never installed. */
#ifndef UT_SRC_RASTER_RAST_IMPL_H
#define UT_SRC_RASTER_RAST_IMPL_H
#include "raster.h"
#include "edges.h"
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif
/* UT__WIDE: the AVX-512 and AVX2 row loops (rows_avx512.c, rows_avx2.c), each compiled for
 * its target alone and chosen at run time (ut__rast_rows_pick), where GNU C on x86-64 can do
 * both. */
#if defined(__GNUC__) && defined(__x86_64__) && defined(__SSE2__) && !defined(UT_NO_SIMD) && \
    !defined(UT_NO_WIDE) && !defined(_WIN32)     /* (MinGW: no 64-byte stack alignment) */
#define UT__WIDE 1
#endif

#define UT__PREFETCH 6          /* triangles ahead */
#define UT__SETUP_CHUNK 4096    /* triangles per work item of the setup and box passes */

/* A triangle set up for drawing: its edges (e[k] opposite corner v[k]), the row-span
 * lines (edges.h) of one wider than a row mask, depths, the reciprocal doubled area and
 * the sample box. */
typedef struct ut__rast_setup {
    ut__edge e[3];
    double   span[12];
    const ut__rvert *v[3];      /* in edge order */
    float    z[3];
    double   inv_area;          /* 1 / (w0 + w1 + w2): the edge values sum to the doubled area */
    float    inv_area_f;        /* (float)inv_area, for the float attribute interpolation */
    int      x0, y0, x1, y1;    /* sample bounding box, inclusive */
    bool     valid;
} ut__rast_setup;

/* One ut__raster_draw (or immediate drawing): what the band and row loops read. */
typedef struct ut__rast_job {
    const ut__raster_desc *d;
    const ut__rtri  *tris;
    size_t           n_tris;
    const ut__rline *lines;
    size_t           n_lines;
    float           *out;            /* RGBA floats, or NULL */
    uint8_t         *out_u8;         /* RGBA bytes, or NULL */
    bool             plain_gouraud;  /* screen-linear colour attributes, no shader: the
                                        samples take the Gouraud plane equations directly */
    int              wide;           /* the wide rows that may run: 0 (SSE2 rows only),
                                        UT__ROWS_AVX2 or UT__ROWS_AVX512 */
    bool             direct8;        /* one sample per pixel, box, bytes only, no lines:
                                        bands shade straight into out_u8 (what the resolve
                                        would write: to_u8 of each sample) */
    ut__rast_setup  *setups;         /* interleaves: one per triangle (every engine draws
                                        every triangle); bands set up as they draw */
    const int32_t   *boxes;          /* per triangle: its sample box x0, y0, x1, y1, or
                                        y0 = -1 when not drawn (binning and bands' setups) */
    int32_t         *own_boxes;      /* boxes, when made here (else the caller's) */
    uint32_t        *bin_tris;       /* triangle indices by band, in drawing order */
    size_t          *bin_tri_start;  /* n_bands + 1 */
    uint32_t        *bin_lines;
    size_t          *bin_line_start;
    float           *frame_color;    /* interleaves: the full frame of samples */
    float           *frame_depth;
    ut__raster_counts *counts;       /* interleaves: per engine (+ 1 for the lines) */
    ut__bands        bands;          /* bands: their scratch and counters (bands.c) */
    bool             clip;           /* a scissor (raster.h): only samples [sx0, sx1] of
                                        rows [sy0, sy1] are drawn */
    int              sx0, sx1, sy0, sy1;
} ut__rast_job;

/* The job's scissor in samples from d's (raster.h), when d has one. */
static inline void ut__rast_clip_init(ut__rast_job *j, const ut__raster_desc *d)
{
    int sx[2], sy[2];
    j->clip = ut__raster_clip_samples(d, sx, sy);
    j->sx0 = sx[0];
    j->sx1 = sx[1];
    j->sy0 = sy[0];
    j->sy1 = sy[1];
}

/* The sample rows [*ya, *yb] of setup s that band rows [row0, row1) and the scissor hold
 * (empty when *ya > *yb).  Each sample's value is its own (no stepping), so a row or run
 * cut by the scissor keeps the values the whole frame gives it. */
static inline void ut__rast_rows_of(const ut__rast_job *j, const ut__rast_setup *s, int row0,
                                    int row1, int *ya, int *yb)
{
    *ya = s->y0 > row0 ? s->y0 : row0;
    *yb = s->y1 < row1 - 1 ? s->y1 : row1 - 1;
    if (j->clip) {
        *ya = *ya > j->sy0 ? *ya : j->sy0;
        *yb = *yb < j->sy1 ? *yb : j->sy1;
    }
}

/* The candidate samples [*xa, *xb] of s on the sample row through py (its whole box when
 * narrow), cut to the scissor. */
static inline void ut__rast_run_of(const ut__rast_job *j, const ut__rast_setup *s, bool narrow,
                                   double py, int *xa, int *xb)
{
    if (narrow) {
        *xa = s->x0;
        *xb = s->x1;
    } else {
        ut__row_span(s->span, s->x0, s->x1, py, xa, xb);
    }
    if (j->clip) {
        *xa = *xa > j->sx0 ? *xa : j->sx0;
        *xb = *xb < j->sx1 ? *xb : j->sx1;
    }
}

/* ---- setup (inlined into the band loop: a call per triangle costs about 1.5 % of a
 * frame's instructions) ---- */

/* The scaled corners of t (x, y times s samples per pixel) and its doubled signed area. */
static UT__INLINE double ut__rast_scaled(const ut__rtri *t, float s, float x[3], float y[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        x[k] = t->v[k].x * s;
        y[k] = t->v[k].y * s;
    }
    return ut__tri_area2(x, y);
}

/* The scaled corners, doubled area and sample box inside [0, W) x [0, H) of t: false if
 * it is degenerate, not finite or off screen. */
static UT__INLINE bool ut__rast_box(const ut__rtri *t, float s, int W, int H, float x[3],
                                    float y[3], double *area, int box[4])
{
    int k;
    *area = ut__rast_scaled(t, s, x, y);
    for (k = 0; k < 3; k++)
        if (!isfinite(x[k]) || !isfinite(y[k]) || !isfinite(t->v[k].z))
            return false;
    if (*area == 0 || !isfinite(*area))
        return false;
    return ut__tri_box(x, y, W, H, box);
}

/* The rest of the setup from ut__rast_box's outputs: the corners in edge order, the
 * edges, and the row-span lines of a triangle wider than a row mask. */
static UT__INLINE void ut__rast_setup_boxed(const ut__rtri *t, const float x[3],
                                            const float y[3], double area, const int box[4],
                                            float zoff, ut__rast_setup *st)
{
    float xo[3], yo[3];
    int k, ord[3];
    ut__tri_order(area, ord);
    st->inv_area = 1.0 / fabs(area);
    st->inv_area_f = (float)st->inv_area;
    for (k = 0; k < 3; k++) {
        xo[k] = x[ord[k]];
        yo[k] = y[ord[k]];
        st->v[k] = &t->v[ord[k]];
        st->z[k] = t->v[ord[k]].z + zoff;
    }
    ut__tri_edges(xo, yo, st->e);
    if (box[2] - box[0] >= UT_NARROW)   /* narrower ones use their box, not row spans */
        ut__span_lines(xo, yo, st->e, st->span);
    st->x0 = box[0];
    st->y0 = box[1];
    st->x1 = box[2];
    st->y1 = box[3];
    st->valid = true;
}

/* The whole setup at s samples per pixel; false if degenerate, not finite or off screen. */
static inline bool ut__rast_setup_tri(const ut__rtri *t, float s, int W, int H, float zoff,
                                      ut__rast_setup *st)
{
    float x[3], y[3];
    double area;
    int box[4];
    st->valid = false;
    if (!ut__rast_box(t, s, W, H, x, y, &area, box))
        return false;
    ut__rast_setup_boxed(t, x, y, area, box, zoff, st);
    return true;
}

static inline double ut__rast_edge_eval(const ut__edge *e, double px, double py)
{
    return e->A * px + e->B * py + e->C;
}

/* Slope-scaled depth offset (glPolygonOffset's form): factor * max(|dz/dx|, |dz/dy|) per
 * output pixel + units * 2^-23 (the float depth resolution just below 1). */
static inline float ut__rast_depth_offset(const ut__rtri *t, float factor, float units)
{
    float x1 = t->v[1].x - t->v[0].x, y1 = t->v[1].y - t->v[0].y;
    float x2 = t->v[2].x - t->v[0].x, y2 = t->v[2].y - t->v[0].y;
    float z1 = t->v[1].z - t->v[0].z, z2 = t->v[2].z - t->v[0].z;
    float area = x1 * y2 - y1 * x2, dzdx, dzdy, m;
    if (factor == 0 && units == 0)
        return 0;
    if (area == 0 || !isfinite(area))
        return units * (1.0f / 8388608.0f);
    dzdx = (z1 * y2 - z2 * y1) / area;
    dzdy = (z2 * x1 - z1 * x2) / area;
    m = fmaxf(fabsf(dzdx), fabsf(dzdy));
    return factor * m + units * (1.0f / 8388608.0f);
}

/* Start fetching a triangle's three cache lines (164 bytes). */
static inline void ut__rast_prefetch(const ut__rtri *t)
{
#ifdef __GNUC__
    const char *p = (const char *)t;
    __builtin_prefetch(p);
    __builtin_prefetch(p + 64);
    __builtin_prefetch(p + 128);
#else
    (void)t;
#endif
}

/* ---- the stages' entry points ---- */

/* rows.c: triangle ti's samples in sample rows [row0, row1) (buffer row 0 = row0) of a
 * W-sample-wide buffer: floats col, or bytes col8 (direct8), and depth dep; owner is the
 * band or, with an interleave, the engine (which then draws only its own samples). */
void ut__rast_draw_tri(const ut__rast_job *j, size_t ti, const ut__rast_setup *s, int W,
                       int row0, int row1, float *col, uint8_t *col8, float *dep,
                       ut__raster_counts *c, int owner);
/* rows_avx512.c, rows_avx2.c: whether the AVX-512 (AVX2) rows can run on this CPU in this
 * rounding mode, and those rows (for bands: triangles that write depth only, or RGBA8 with a
 * flat or a plain Gouraud colour); the same samples, values and counts as ut__rast_draw_tri.
 * rast.c: the rows a job of ctx takes (the test switches "wide-rows" off: neither;
 * "avx512-rows" off: AVX2 where AVX-512 would run). */
#define UT__ROWS_AVX2   1
#define UT__ROWS_AVX512 2
bool ut__rast_wide_available(void);
bool ut__rast_avx2_available(void);
int ut__rast_rows_pick(const ut_context *ctx);
#ifdef UT__WIDE
void ut__rast_draw_tri_wide(const ut__rast_job *j, size_t ti, const ut__rast_setup *s, int W,
                            int row0, int row1, uint8_t *col8, float *dep,
                            ut__raster_counts *c, int owner);
void ut__rast_draw_tri_avx2(const ut__rast_job *j, size_t ti, const ut__rast_setup *s, int W,
                            int row0, int row1, uint8_t *col8, float *dep,
                            ut__raster_counts *c, int owner);
/* The wide rows' kind of triangle: 0 depth only, 1 a flat colour, 2 plain Gouraud. */
static inline int ut__rast_wide_kind(const ut__rast_job *j, const uint8_t *col8)
{
    return !col8 || j->d->tris_depth_only ? 0 : j->plain_gouraud ? 2 : 1;
}
/* The wide rows' base pixel of triangle ti: kind 1 its RGBA8 colour, kind 2 alpha << 24. */
static inline uint32_t ut__rast_wide_word(const ut__rast_job *j, size_t ti, int kind)
{
    const float *c = j->tris[ti].rgba;
    if (kind == 1)
        return (uint32_t)ut__to_u8(c[0]) | (uint32_t)ut__to_u8(c[1]) << 8 |
               (uint32_t)ut__to_u8(c[2]) << 16 | (uint32_t)ut__to_u8(c[3]) << 24;
    return kind == 2 ? (uint32_t)ut__to_u8(c[3]) << 24 : 0;
}
#endif
/* lines.c: a line into a band's rows [row0, row1); the sample rows a line can touch. */
void ut__rast_draw_line(const ut__rast_job *j, const ut__rline *l, int W, int row0, int row1,
                        float *col, float *dep, ut__raster_counts *c);
bool ut__rast_line_rows(const ut__raster_desc *d, const ut__rline *l, int *r0, int *r1);
/* resolve.c: n copies of an item of size bytes; the box resolve of output rows
 * [prow0, prow1) whose samples start at col. */
void ut__rast_fill(void *dst, const void *item, size_t size, size_t n);
void ut__rast_resolve_rows(const ut__rast_job *j, const float *col, int prow0, int prow1);
/* bin.c: the boxes of the n triangles (d->boxes, or made here: then also *owned, which the
 * caller frees) and the bins of the bands their rows touch; *n_skipped counts those not
 * drawn.  On failure nothing is left allocated. */
ut_status ut__rast_box_and_bin(ut_context *ctx, const ut__raster_desc *d,
                               const ut__rtri *tris, size_t n, int threads, int n_bands,
                               const int32_t **boxes, int32_t **owned, uint32_t **items,
                               size_t **start, size_t *n_skipped);
#endif
