/* utah/hw.h: old-hardware emulation reports (docs/hardware.md): cycle models of a TMS34020 over
 * VRAM, the SGI 4D/GTX raster subsystem and the i860 graphics unit, counted from a real
 * render (ut_render with opts.hw set fills ut_render_stats.hw), and each model's headline
 * figures beside the published ("seed") figures they must reproduce. */
#ifndef UTAH_HW_H
#define UTAH_HW_H
#include "core.h"
#ifdef __cplusplus
extern "C" {
#endif

#define UT_HW_ENGINES_MAX 20

/* What a model counted for one rendered frame.  machine is NULL when no model ran.  Times are
 * emulated (the old machine's), not the host's.  Counters that a model does not have stay 0. */
typedef struct ut_hw_report {
    const char *machine;          /* "tms34020", "sgi-gtx", "i860" or NULL */
    int         bpp;              /* framebuffer bits per pixel modelled (8, 16 or 24) */
    int         width, height;    /* framebuffer modelled (the sample grid under --ss) */
    uint64_t    mem_cycles;       /* memory cycles: TMS bus accesses, i860 64-bit loads and
                                     stores, SGI memory cycles of the busiest image engine */
    uint64_t    states;           /* machine states (TMS, 100 ns) or clocks (i860, 25 ns) */
    double      time_ms;          /* emulated frame time */
    double      mpixels_per_s;    /* covered pixels / time_ms */
    uint64_t    pixels;           /* covered samples of the triangles (hw pixel work) */
    uint64_t    spans, flat_spans;/* covered runs, and those with one colour */
    uint64_t    triangles;        /* triangles the model set up */
    /* TMS34020 */
    uint64_t    block_writes;     /* VRAM block writes (4 columns x 32 bits each) */
    uint64_t    pixel_writes;     /* single-pixel writes (Gouraud spans) */
    uint64_t    color_loads;      /* VLCOL: colour-register loads */
    uint64_t    clear_states;     /* FILL of the colour (and Z) buffer */
    /* SGI 4D/GTX */
    int         engines;          /* 20 */
    uint64_t    engine_pixels[UT_HW_ENGINES_MAX];   /* covered samples per image engine */
    double      imbalance;        /* max / mean of engine_pixels (4 x 5 interleave) */
    double      imbalance_scanline, imbalance_tiles;  /* the same work split by y mod 20 and
                                                         by 16 x 16 tiles mod 20 */
    double      ge_ms, raster_ms; /* geometry-engine and raster bottleneck times */
    double      quads_per_s;      /* triangles / 2 per emulated second */
    /* i860 */
    uint64_t    pixel_ops;        /* faddp, form, pst.d */
    uint64_t    z_ops;            /* faddz, fzchks (4 x 16-bit compares each) */
    uint64_t    flops;            /* vertex transforms, lighting, setup */
    uint64_t    vertices;
    double      triangles_per_s;
    const char *bottleneck;       /* the stage that sets the time, or NULL */
} ut_hw_report;

/* One headline figure: the model's value beside the seed's (a range seed_lo..seed_hi, equal
 * for a single number; both 0 when there is no seed figure). */
typedef struct ut_hw_figure {
    const char *what;
    const char *unit;
    double      model;
    double      seed_lo, seed_hi;
} ut_hw_figure;

#define UT_HW_FIGURES_MAX 16
typedef struct ut_hw_figures {
    size_t       n;
    ut_hw_figure f[UT_HW_FIGURES_MAX];
} ut_hw_figures;

/* The display the vram report sizes; 0 fields -> 1280 x 1024, 32 bpp, 60 Hz. */
typedef struct ut_hw_vram_desc {
    int    width, height, bpp;
    double hz;
} ut_hw_vram_desc;

/* The headline figures of machine "tms34020", "sgi-gtx", "i860" or "vram" (vram may be NULL;
 * only the vram report reads it), computed from the models.  UT_ERR_ARG for an unknown name,
 * UT_ERR_RANGE for a vram size outside 1..16384 px, 1..32 bpp or 1..1000 Hz.  Pure: no
 * context, no allocation; any thread. */
ut_status ut_hw_model_figures(const char *machine, const ut_hw_vram_desc *vram,
                              ut_hw_figures *out);

/* Relative difference of a figure from its seed: 0 inside the seed range, else
 * (model - nearest bound) / nearest bound; 0 without a seed (or for a NULL f). */
double ut_hw_figure_rel_diff(const ut_hw_figure *f);

/* The report as text lines ("tms34020: ...\n") or as one JSON object, into buf (always
 * NUL-terminated when cap > 0).  Returns the length the full text needs (as snprintf).  A
 * NULL r, or one whose machine is NULL, gives "" and "null"; a NULL buf only counts. */
size_t ut_hw_report_text(const ut_hw_report *r, char *buf, size_t cap);
size_t ut_hw_report_json(const ut_hw_report *r, char *buf, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
