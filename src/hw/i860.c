/* src/hw/i860.c: the i860 XR model of hardware.md 4 and 6.4.  Spans are drawn by the graphics
 * unit on 64-bit words: faddp interpolates 4 16-bit lanes (two build 8 8-bit pixels, three a
 * 4-pixel 16-bit word), faddz 2 Z lanes (two build 4 16-bit Z), fzchks does 4 16-bit Z
 * compares, form and pst.d finish and store a word under the pixel mask.  FP-unit ops and
 * core ops (loads, stores, loop) dual-issue: a span costs max(fp, core) clocks plus its
 * prologue.  Geometry is FLOPs at the sustained rate.  Table: ut__i860 (hw_tables.h). */
#include "hw.h"
#include "hw_tables.h"

int ut__geom_vertex_flops(int lights)
{
    const ut__geom_table *g = &ut__geom;
    int f = g->transform + g->clip + g->divide;
    if (lights > 0)
        f += g->normal + lights * g->per_light;
    return f;
}

uint64_t ut__i860_span_clocks(int first, int last, int bpp, bool zbuf, bool flat,
                              ut__hw_counts *c)
{
    int ppw = 64 / bpp;                                   /* pixels per 64-bit word */
    uint64_t nc = (uint64_t)(last / ppw - first / ppw + 1);
    uint64_t nz = zbuf ? (uint64_t)(last / 4 - first / 4 + 1) : 0;
    uint64_t faddp = flat ? 0 : (bpp == 8 ? 2 : 3) * nc;
    uint64_t form = flat ? 0 : nc;
    uint64_t zops = 2 * nz + nz;                          /* faddz x 2, fzchks */
    uint64_t fp = faddp + form + zops;
    uint64_t core = nc + 2 * nz + (zbuf ? nz : nc);       /* pst.d, Z fld.d + fst.d, loop */
    c->pixel_ops += faddp + form + nc;
    c->z_ops += zops;
    c->mem_cycles += nc + 2 * nz;
    return (uint64_t)ut__i860.span_setup + (fp > core ? fp : core);
}

void ut__i860_span(ut__hw_run *run, const ut__span *s)
{
    ut__hw_counts *c = &run->own[s->owner];
    c->spans++;
    c->flat_spans += s->flat;
    c->pixels += (uint64_t)s->covered;
    c->states += ut__i860_span_clocks(s->first, s->last, run->bpp, run->zbuffer, s->flat, c);
}

/* FLOPs as clocks at the sustained rate. */
static double flop_clocks(double flops)
{
    return flops * 1e3 / ut__i860.mflops_eff / ut__i860.clock_ns;
}

void ut__i860_finish(const ut__hw_run *run, size_t n_tris, int lights, ut_hw_report *r)
{
    int i;
    double span_clocks = 0;
    for (i = 0; i < run->n_owners; i++) {
        const ut__hw_counts *c = &run->own[i];
        span_clocks += (double)c->states;
        r->pixel_ops += c->pixel_ops;
        r->z_ops += c->z_ops;
        r->mem_cycles += c->mem_cycles;
    }
    r->vertices = 3 * (uint64_t)n_tris;
    r->flops = r->vertices * (uint64_t)ut__geom_vertex_flops(lights) +
               (uint64_t)n_tris * (uint64_t)ut__i860.tri_setup_flops;
    r->states = (uint64_t)(span_clocks + flop_clocks((double)r->flops) + 0.5);
    r->time_ms = (double)r->states * ut__i860.clock_ns * 1e-6;
    r->bottleneck = span_clocks > flop_clocks((double)r->flops)
                        ? "graphics unit (spans)" : "floating point (geometry and setup)";
    r->triangles_per_s = r->time_ms > 0 ? (double)n_tris / (r->time_ms * 1e-3) : 0;
}

/* The reference triangle: 100 pixels in rows of 19, 17, ..., 1 (20 wide, 10 high), Gouraud,
 * Z-buffered, 8-bit pixels, vertices transformed (pre-lit colours); clocks averaged over the
 * 8 alignments of a 64-bit word. */
static double ref_tri_clocks(void)
{
    double sum = 0;
    int ox, r;
    for (ox = 0; ox < 8; ox++) {
        ut__hw_counts c = { 0 };
        for (r = 0; r < 10; r++)
            sum += (double)ut__i860_span_clocks(ox + r, ox + 18 - r, 8, true, false, &c);
    }
    return sum / 8 + flop_clocks(3.0 * ut__geom.transform + ut__i860.tri_setup_flops);
}

void ut__i860_figures(ut_hw_figures *f)
{
    const ut__i860_table *t = &ut__i860;
    double tri = ref_tri_clocks(), xf = flop_clocks(ut__geom.transform);
    ut__hw_counts c = { 0 };
    double span8 = (double)ut__i860_span_clocks(0, 1023, 8, true, false, &c) - t->span_setup;
    ut__hw_fig(f, "vector transformations (4x4, 28 FLOPs at 13 MFLOPS)", "per s",
               1e9 / (xf * t->clock_ns), 500000, 500000);
    ut__hw_fig(f, "Gouraud Z-buffered 100-pixel triangles", "per s", 1e9 / (tri * t->clock_ns),
               50000, 50000);
    ut__hw_fig(f, "clocks per 100-pixel triangle", "clocks", tri, 800, 800);
    ut__hw_fig(f, "Gouraud Z-buffered 8-bit span fill (long spans)", "Mpixel/s",
               1024 / (span8 * t->clock_ns) * 1e3, 0, 0);
    ut__hw_fig(f, "sustained floating point (seed; input)", "MFLOPS", t->mflops_eff, 13, 13);
    ut__hw_fig(f, "8-bit pixels per 64-bit pst.d", "pixels", 8, 8, 8);
    ut__hw_fig(f, "16-bit Z compares per fzchks", "compares", 4, 4, 4);
}
