/* src/hw/hw.h: old-hardware emulation inside the library (docs/hardware.md).  Framebuffer
 * formats (fmt555.c) and the cycle models (tms34020.c, sgi_ie.c, i860.c, vram.c), which count
 * from the spans the rasterizer reports through ut__raster_desc.span: emulation never forks
 * the rasterizer.  Never installed. */
#ifndef UT_SRC_HW_H
#define UT_SRC_HW_H
#include "../core/core.h"
#include "../raster/raster.h"
#include "utah/render.h"
#include "utah/hw.h"

/* ---- framebuffer formats (fmt555.c) ----
 * Quantisation of a linear colour c in [0, 1] (clamped, NaN -> 0) to an n-bit field
 * (n = 5, or 6 for the green of 5-6-5): without dither round(c * (2^n - 1)), i.e.
 * (v * 31 + 127) / 255 for an 8-bit v; with dither (ordered Bayer 4 x 4, B in 0..15 at
 * (x & 3, y & 3)) the two expanded levels lo <= 255 c < hi bracketing the value are chosen
 * between by (B + 0.5) / 16 < (255 c - lo) / (hi - lo), so a flat region's mean is the input
 * within (hi - lo) / 32 <= 9/32 of an 8-bit step (test_fb_hard.c).  Expansion replicates the
 * high bits: 5 -> 8 (q << 3) | (q >> 2), 6 -> 8 (q << 2) | (q >> 4): 31 -> 255. */
unsigned ut__fb_quantize(float c, int bits, bool dither, int x, int y);
unsigned ut__fb_expand(unsigned q, int bits);
/* One pixel as the framebuffer word (RGB555: 0RRRRRGGGGGBBBBB, RGB565: RRRRRGGGGGGBBBBB). */
uint16_t ut__fb_pack(const float rgb[3], ut_fb_format fmt, bool dither, int x, int y);
/* Quantise every pixel of an RGBA image (w x h, row 0 first) to fmt and expand it back in
 * place: 8-bit channels, or floats that become exact multiples of 1/255.  Alpha is kept.
 * The image's pixel (0, 0) is the frame's (x0, y0): the dither follows frame positions.
 * fmt RGBA8 (or DEFAULT): nothing happens. */
void ut__fb_apply_u8(uint8_t *rgba, int w, int h, int x0, int y0, ut_fb_format fmt,
                     bool dither);
void ut__fb_apply_f32(float *rgba, int w, int h, int x0, int y0, ut_fb_format fmt,
                      bool dither);

/* ---- counters per span owner (a band or an image engine) ---- */
typedef struct ut__hw_counts {
    uint64_t spans, flat_spans, pixels;
    uint64_t states, mem_cycles;            /* TMS states / i860 clocks */
    uint64_t block_writes, pixel_writes, color_loads;
    uint64_t pixel_ops, z_ops;
    uint32_t last_tri;
    bool     have_tri;
} ut__hw_counts;

/* One model run over one render. */
typedef struct ut__hw_run {
    ut_context    *ctx;
    ut_hw          hw;
    int            w, h, ss;       /* output size, samples per pixel axis */
    int            bpp;            /* framebuffer bits per pixel modelled */
    bool           zbuffer;
    int            n_owners;
    ut__hw_counts *own;            /* [n_owners] */
    uint32_t      *cover;          /* sgi: covered samples per output pixel, [w * h] */
    size_t         engine_samples[UT_HW_ENGINES_MAX];
} ut__hw_run;

/* Is hw a machine model (TMS34020, SGI 4D/GTX or i860)? */
bool ut__hw_models(ut_hw hw);
/* Set the span hook (and for sgi-gtx the 4 x 5 interleave over 20 engines) on rd for the
 * machine hw drawing into framebuffer format fb; *out is NULL when hw models nothing.
 * UT_ERR_NOMEM leaves nothing allocated. */
ut_status ut__hw_begin(ut_context *ctx, ut_hw hw, ut_fb_format fb, ut__raster_desc *rd,
                       ut__hw_run **out);
/* After ut__raster_draw: the report for the frame (tris are what was drawn; lights the
 * lights evaluated per vertex, 0 for unlit modes). */
void ut__hw_end(ut__hw_run *run, const ut__rtri *tris, size_t n_tris,
                const ut__raster_counts *rc, int lights, ut_hw_report *out);
void ut__hw_free(ut__hw_run *run);

/* ---- the models (each file: span cost, frame report, headline figures) ---- */
void ut__tms_span(ut__hw_run *run, const ut__span *s);
void ut__tms_finish(const ut__hw_run *run, size_t n_tris, ut_hw_report *r);
void ut__tms_figures(ut_hw_figures *f);
/* States of one VFILL (block write), FILL (no block write) and PIXBLT (copy) of w x h. */
uint64_t ut__tms_vfill_states(int w, int h, int bpp);
uint64_t ut__tms_fill_states(int w, int h, int bpp);
uint64_t ut__tms_pixblt_states(int w, int h, int bpp);

void ut__sgi_span(ut__hw_run *run, const ut__span *s);
void ut__sgi_finish(const ut__hw_run *run, const ut__rtri *tris, size_t n_tris, int lights,
                    ut_hw_report *r);
void ut__sgi_figures(ut_hw_figures *f);
/* Engine of output pixel (x, y) for the 4 x 5 pattern, y mod 20 scanlines, 16 x 16 tiles. */
int ut__sgi_owner(ut__interleave il, int w, int x, int y);
/* max / mean load of the 20 engines when pixel (x, y) carries cover[y * w + x] samples. */
double ut__sgi_imbalance(ut__interleave il, const uint32_t *cover, int w, int h);

void ut__i860_span(ut__hw_run *run, const ut__span *s);
void ut__i860_finish(const ut__hw_run *run, size_t n_tris, int lights, ut_hw_report *r);
void ut__i860_figures(ut_hw_figures *f);
/* Clocks of one span first..last (pixels) at bpp, Z-buffered or not, flat or shaded; the
 * op counts go to c (pixel_ops, z_ops, mem_cycles = 64-bit loads and stores). */
uint64_t ut__i860_span_clocks(int first, int last, int bpp, bool zbuf, bool flat,
                              ut__hw_counts *c);
/* FLOPs of one vertex: transform, clip, divide; lit: + normal + per light. */
int ut__geom_vertex_flops(int lights);

ut_status ut__vram_figures(const ut_hw_vram_desc *d, ut_hw_figures *f);

/* Append a figure (ignored when full). */
void ut__hw_fig(ut_hw_figures *f, const char *what, const char *unit, double model,
                double seed_lo, double seed_hi);
#endif
