/* src/hw/tms34020.c: the TMS34020 "bus" model of hardware.md 6.1-6.2 over 1 Mbit VRAM: a
 * flat span is one VFILL (block writes of 4 columns x 32 bits, the column mask trimming the
 * ends for free), a shaded span is a DRAV loop (one write per pixel), clears are VFILLs, and a
 * Z-buffer (16 bits, a second bank; the '20 has none) costs a read and a write per Z word and
 * a compare per pixel, which also builds the block write's column mask.  Timing table:
 * ut__tms in hw_tables.h.  Counts are exact integers; only the table's [F] entries are
 * assumptions (docs/hardware.md). */
#include "hw.h"
#include "hw_tables.h"

/* pixels per block write and per bus word at bpp */
static int block_px(int bpp) { return ut__tms.block_cols * ut__tms.bus_bits / bpp; }

uint64_t ut__tms_vfill_states(int w, int h, int bpp)
{
    const ut__tms_table *t = &ut__tms;
    uint64_t per_row = (uint64_t)t->burst_open +
                       (uint64_t)((w + block_px(bpp) - 1) / block_px(bpp)) * t->page_states;
    return (uint64_t)t->fill_setup + (uint64_t)h * per_row;
}

uint64_t ut__tms_fill_states(int w, int h, int bpp)
{
    const ut__tms_table *t = &ut__tms;
    int ppw = t->bus_bits / bpp;
    uint64_t per_row = (uint64_t)t->burst_open + (uint64_t)((w + ppw - 1) / ppw) * t->page_states;
    return (uint64_t)t->fill_setup + (uint64_t)h * per_row;
}

/* A copy in bursts of B long words: a read burst opening a row (B + 1 states) and a write
 * burst whose accesses overlap as hidden states (B): 9 states per 128 bits for B = 4. */
uint64_t ut__tms_pixblt_states(int w, int h, int bpp)
{
    const ut__tms_table *t = &ut__tms;
    uint64_t words = ((uint64_t)w * (uint64_t)bpp + (uint64_t)t->bus_bits - 1) /
                     (uint64_t)t->bus_bits;
    uint64_t bursts = (words + (uint64_t)t->blt_burst_words - 1) / (uint64_t)t->blt_burst_words;
    uint64_t per_burst = (uint64_t)(2 * t->blt_burst_words * t->page_states + t->burst_open);
    return (uint64_t)t->blt_setup + (uint64_t)h * bursts * per_burst;
}

void ut__tms_span(ut__hw_run *run, const ut__span *s)
{
    const ut__tms_table *t = &ut__tms;
    ut__hw_counts *c = &run->own[s->owner];
    c->spans++;
    c->pixels += (uint64_t)s->covered;
    c->states += (uint64_t)t->span_setup;
    if (s->flat) {
        int g = block_px(run->bpp);
        uint64_t nbw = (uint64_t)(s->last / g - s->first / g + 1);
        c->flat_spans++;
        if (!c->have_tri || c->last_tri != s->tri) {      /* a new colour: VLCOL */
            c->color_loads++;
            c->states += (uint64_t)t->vlcol_states;
            c->mem_cycles++;
            c->last_tri = s->tri;
            c->have_tri = true;
        }
        c->block_writes += nbw;
        c->mem_cycles += nbw;
        c->states += (uint64_t)(t->fill_setup + t->burst_open) + nbw * (uint64_t)t->page_states;
    } else {
        c->pixel_writes += (uint64_t)s->covered;
        c->mem_cycles += (uint64_t)s->covered;
        c->states += (uint64_t)s->covered * (uint64_t)t->drav_states;
    }
    if (run->zbuffer) {
        int zpw = t->bus_bits / t->z_bits;
        uint64_t nz = (uint64_t)(s->last / zpw - s->first / zpw + 1);
        c->mem_cycles += 2 * nz;
        c->states += (uint64_t)t->burst_open + 2 * nz * (uint64_t)t->page_states +
                     (uint64_t)s->covered * (uint64_t)t->z_compare;
    }
}

void ut__tms_finish(const ut__hw_run *run, size_t n_tris, ut_hw_report *r)
{
    const ut__tms_table *t = &ut__tms;
    int W = run->w * run->ss, H = run->h * run->ss, i;
    uint64_t clear = ut__tms_vfill_states(W, H, run->bpp);
    if (run->zbuffer)
        clear += ut__tms_vfill_states(W, H, t->z_bits);
    r->clear_states = clear;
    r->states = clear + (uint64_t)n_tris * (uint64_t)t->tri_setup;
    r->mem_cycles = (uint64_t)H * (uint64_t)((W + block_px(run->bpp) - 1) / block_px(run->bpp));
    if (run->zbuffer)
        r->mem_cycles += (uint64_t)H * (uint64_t)((W + block_px(t->z_bits) - 1) /
                                                  block_px(t->z_bits));
    r->block_writes = r->mem_cycles;
    for (i = 0; i < run->n_owners; i++) {
        const ut__hw_counts *c = &run->own[i];
        r->states += c->states;
        r->mem_cycles += c->mem_cycles;
        r->block_writes += c->block_writes;
        r->pixel_writes += c->pixel_writes;
        r->color_loads += c->color_loads;
    }
    r->time_ms = (double)r->states * t->t_state_ns * 1e-6;
    r->bottleneck = "the GSP's memory bus (one CPU: states add up)";
}

void ut__tms_figures(ut_hw_figures *f)
{
    const ut__tms_table *t = &ut__tms;
    double ns = t->t_state_ns;
    uint64_t s;
    ut__hw_fig(f, "VFILL block-write fill, 8 bpp, peak (16 px per state)", "Mpixel/s",
               block_px(8) / ns * 1e3, 160, 160);
    s = ut__tms_vfill_states(640, 480, 8);
    ut__hw_fig(f, "VFILL 640x480x8 screen clear", "Mpixel/s", 640.0 * 480 / (s * ns) * 1e3,
               160, 160);
    s = ut__tms_pixblt_states(640, 480, 8);
    ut__hw_fig(f, "PIXBLT 640x480x8 copy (bursts of 4 long words)", "Mpixel/s",
               640.0 * 480 / (s * ns) * 1e3, 18, 18);
    s = ut__tms_fill_states(640, 480, 8);
    ut__hw_fig(f, "FILL without block write, 640x480x8", "Mpixel/s",
               640.0 * 480 / (s * ns) * 1e3, 0, 0);
    ut__hw_fig(f, "VFILL 640x480x16 (5-5-5) clear", "ms",
               (double)ut__tms_vfill_states(640, 480, 16) * ns * 1e-6, 0, 0);
    ut__hw_fig(f, "VFILL 640x480x8 back-buffer clear (double-buffered)", "ms",
               (double)ut__tms_vfill_states(640, 480, 8) * ns * 1e-6, 0, 0);
    ut__hw_fig(f, "Gouraud span pixel (DRAV + ADD), no Z", "Mpixel/s",
               1e3 / (t->drav_states * ns), 0, 0);
    ut__hw_fig(f, "VRAM for 640x480x16 = two 640x480x8 buffers", "bytes", 640.0 * 480 * 2, 0,
               0);
}
