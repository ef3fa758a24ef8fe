/* src/raster/fixed_impl.h: the fixed-point path's own state, shared by its setup
 * (fixed_setup.c: the snap, the integer setup, the one-time lighting, the kernels' records)
 * and its bands (fixed.c).  The row arithmetic is src/raster/edges.h's, which the kernels
 * run too.  Never installed. */
#ifndef UT_SRC_RASTER_FIXED_IMPL_H
#define UT_SRC_RASTER_FIXED_IMPL_H
#include "raster.h"
#include "edges.h"
#include <math.h>
#include <string.h>

#define UT__FX_SETUP_CHUNK 4096
/* Snapped coordinates must satisfy |X|, |Y| < 2^26 (Q.S sample units): at S = 8 that is
 * 2^18 samples, room for an 8192 x 8192 target at up to 16 x 16 supersampling (2^17).
 * Triangles with a vertex beyond it are rejected (counted in tris_degenerate), never
 * wrapped; the renderer clips to the view volume first, so only absurd input gets there. */
#define UT__FX_Q_LIMIT ((int64_t)1 << 26)
#define UT__FX_C_MAX ((int64_t)4 * 255 << UT_FX_CF)   /* colours saturate at 4.0 before
                                                         interpolation */
/* Setup operation counts (counted as written in fixed_setup.c): area 2 mul 5 add, edges
 * 3 x (2 mul, 4 add), Z step 3 mul 2 add 1 div, colour steps 3 x (3 mul 2 add 1 div). */
#define UT__FX_SETUP_MUL 11
#define UT__FX_SETUP_ADD 19
#define UT__FX_SETUP_MUL_GOURAUD 9
#define UT__FX_SETUP_ADD_GOURAUD 6

/* One triangle set up in integers. */
typedef struct ut__fx_setup {
    int64_t A[3], B[3], C[3];  /* edge k opposite vertex k, C with the top-left bias */
    int64_t bias[3];           /* 1 on edges that are neither top nor left */
    int64_t area2;             /* doubled area in Q.S^2, > 0 */
    int64_t Z[3];              /* vertex depths, 0 .. 2^zbits - 1 */
    int64_t zdx;               /* Z step per sample in x, Q.ZF */
    int64_t col[3][3];         /* vertex colours (Gouraud), Q.CF units of 1/255 */
    int64_t cdx[3];
    int32_t nq[3][3];          /* Phong: vertex normals, Q1.14 */
    int64_t ndx[3];            /* Phong: normal step per sample, Q.(14 + NF) */
    int32_t Cq[3];             /* object colour, Q.14 (fixed lighting) */
    uint32_t prim;
    uint32_t op_mul, op_add, op_look;   /* lighting done at setup */
    uint8_t rgba[4];           /* flat colour; alpha for Gouraud */
    int     x0, y0, x1, y1;    /* sample bounding box, inclusive */
    int     valid;
} ut__fx_setup;

/* One ut__raster_draw_fixed or ut__raster_prepare_fixed. */
typedef struct ut__fx_job {
    const ut__raster_desc *d;
    const ut__rtri *tris;
    size_t          n_tris;
    int             S, zbits;
    ut__fx_setup   *setups;
    uint32_t       *bin_tris;
    size_t         *bin_start;
    ut__bands       bands;           /* scratch: RGBA8 and uint32 depth samples */
    uint8_t        *out_u8;
    float          *out;
    int64_t        *rec;             /* OpenCL records (ut__raster_prepare_fixed) */
    size_t         *chunk_ops;       /* their setup operations: mul, add, look-up per chunk */
    bool            clip;            /* a scissor (raster.h): samples [sx0, sx1] of rows
                                        [sy0, sy1] only */
    int             sx0, sx1, sy0, sy1;
} ut__fx_job;

/* Colours are interpolated (Gouraud from attributes, or lit per vertex). */
static inline bool ut__fx_smooth(const ut__raster_desc *d)
{
    return d->color_attr || (d->lightfx && d->fixed_light == UT__FL_GOURAUD);
}

/* The description checks both entry points make; sets j->S and j->zbits. */
ut_status ut__fx_check_desc(ut_context *ctx, const ut__raster_desc *d, size_t n_tris,
                            ut__fx_job *j);
/* t set up into *s (s->valid 0 when it draws nothing: degenerate, off screen, beyond the
 * snap's range, not finite). */
void ut__fx_tri_setup(const ut__fx_job *j, const ut__rtri *t, ut__fx_setup *s);
/* The byte of a colour in [0, 1]: round(c 255), clamped (NaN 0). */
uint8_t ut__fx_unorm8(float c);
#endif
