/* src/hw/hw_run.c: a hardware model riding along one render (the span hook and, for the
 * SGI model, the 4 x 5 interleave on the raster description), the frame report, the headline
 * figures of `utah hw`, and the report as text and JSON. */
#include "hw.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void on_span(void *user, const ut__span *s)
{
    ut__hw_run *run = user;
    if (s->owner < 0 || s->owner >= run->n_owners)
        return;                 /* cannot happen: owners are bands or engines */
    switch (run->hw) {
    case UT_HW_TMS34020: ut__tms_span(run, s); break;
    case UT_HW_SGI_GTX: ut__sgi_span(run, s); break;
    case UT_HW_I860: ut__i860_span(run, s); break;
    default: break;
    }
}

bool ut__hw_models(ut_hw hw)
{
    return hw == UT_HW_TMS34020 || hw == UT_HW_SGI_GTX || hw == UT_HW_I860;
}

ut_status ut__hw_begin(ut_context *ctx, ut_hw hw, ut_fb_format fb, ut__raster_desc *rd,
                       ut__hw_run **out)
{
    ut__hw_run *run;
    *out = NULL;
    if (!ut__hw_models(hw))
        return UT_OK;
    if (!(run = ut__calloc(ctx, 1, sizeof *run)))
        return ut__nomem(ctx, "the hardware model");
    run->ctx = ctx;
    run->hw = hw;
    run->w = rd->w;
    run->h = rd->h;
    run->ss = rd->ss;
    run->zbuffer = rd->depth_test;
    run->bpp = hw == UT_HW_SGI_GTX ? 24
               : (fb == UT_FB_FORMAT_RGB555 || fb == UT_FB_FORMAT_RGB565) ? 16 : 8;
    /* owners: 16-row bands of output rows, or the 20 engines */
    run->n_owners = hw == UT_HW_SGI_GTX ? 20 : (rd->h + 15) / 16 + 1;
    run->own = ut__calloc(ctx, (size_t)run->n_owners, sizeof *run->own);
    if (run->own && hw == UT_HW_SGI_GTX)
        run->cover = ut__calloc(ctx, (size_t)rd->w * (size_t)rd->h, sizeof *run->cover);
    if (!run->own || (hw == UT_HW_SGI_GTX && !run->cover)) {
        ut__hw_free(run);
        return ut__nomem(ctx, "the hardware model's counters");
    }
    rd->span = on_span;
    rd->span_user = run;
    if (hw == UT_HW_SGI_GTX) {
        rd->interleave = UT__IL_SGI;
        rd->engines = 20;
        rd->engine_samples = run->engine_samples;
    }
    *out = run;
    return UT_OK;
}

void ut__hw_end(ut__hw_run *run, const ut__rtri *tris, size_t n_tris,
                const ut__raster_counts *rc, int lights, ut_hw_report *r)
{
    int i;
    size_t n;
    memset(r, 0, sizeof *r);
    if (!run)
        return;
    /* triangles set up: the drawn ones (zero-area and off-screen ones never reach a model) */
    n = rc && rc->tris_degenerate <= n_tris ? n_tris - rc->tris_degenerate : n_tris;
    r->bpp = run->bpp;
    r->width = run->w * run->ss;
    r->height = run->h * run->ss;
    r->triangles = n;
    for (i = 0; i < run->n_owners; i++) {
        r->spans += run->own[i].spans;
        r->flat_spans += run->own[i].flat_spans;
        if (run->hw != UT_HW_SGI_GTX)
            r->pixels += run->own[i].pixels;
    }
    switch (run->hw) {
    case UT_HW_TMS34020:
        r->machine = "tms34020";
        ut__tms_finish(run, n, r);
        break;
    case UT_HW_SGI_GTX:
        r->machine = "sgi-gtx";
        ut__sgi_finish(run, tris, n_tris, lights, r);
        break;
    case UT_HW_I860:
        r->machine = "i860";
        ut__i860_finish(run, n, lights, r);
        break;
    default:
        break;
    }
    r->mpixels_per_s = r->time_ms > 0 ? (double)r->pixels / (r->time_ms * 1e3) : 0;
    if (r->time_ms > 0 && !r->triangles_per_s)
        r->triangles_per_s = (double)n / (r->time_ms * 1e-3);
}

void ut__hw_free(ut__hw_run *run)
{
    if (!run)
        return;
    ut__free(run->ctx, run->cover);
    ut__free(run->ctx, run->own);
    ut__free(run->ctx, run);
}

void ut__hw_fig(ut_hw_figures *f, const char *what, const char *unit, double model,
                double seed_lo, double seed_hi)
{
    ut_hw_figure *g;
    if (f->n >= UT_HW_FIGURES_MAX)
        return;
    g = &f->f[f->n++];
    g->what = what;
    g->unit = unit;
    g->model = model;
    g->seed_lo = seed_lo;
    g->seed_hi = seed_hi;
}

ut_status ut_hw_model_figures(const char *machine, const ut_hw_vram_desc *vram,
                              ut_hw_figures *out)
{
    if (!out)
        return UT_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!machine)
        return UT_ERR_ARG;
    if (!strcmp(machine, "tms34020"))
        ut__tms_figures(out);
    else if (!strcmp(machine, "sgi-gtx"))
        ut__sgi_figures(out);
    else if (!strcmp(machine, "i860"))
        ut__i860_figures(out);
    else if (!strcmp(machine, "vram"))
        return ut__vram_figures(vram, out);
    else
        return UT_ERR_ARG;
    return UT_OK;
}

double ut_hw_figure_rel_diff(const ut_hw_figure *f)
{
    if (!f || (f->seed_lo == 0 && f->seed_hi == 0))
        return 0;
    if (f->model < f->seed_lo)
        return (f->model - f->seed_lo) / f->seed_lo;
    if (f->model > f->seed_hi)
        return (f->model - f->seed_hi) / f->seed_hi;
    return 0;
}

/* snprintf that appends at *len and keeps counting past cap. */
static void put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static void put(char *buf, size_t cap, size_t *len, const char *fmt, ...)
{
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(*len < cap ? buf + *len : NULL, *len < cap ? cap - *len : 0, fmt, ap);
    va_end(ap);
    if (n > 0)
        *len += (size_t)n;
}

size_t ut_hw_report_text(const ut_hw_report *r, char *buf, size_t cap)
{
    size_t len = 0;
    int e;
    if (!buf)                         /* count only */
        cap = 0;
    if (cap)
        buf[0] = 0;
    if (!r || !r->machine)
        return 0;
    put(buf, cap, &len, "%s: %dx%d framebuffer at %d bpp, %lu triangles, %lu spans "
        "(%lu flat), %lu pixels\n", r->machine, r->width, r->height, r->bpp,
        (unsigned long)r->triangles, (unsigned long)r->spans, (unsigned long)r->flat_spans,
        (unsigned long)r->pixels);
    put(buf, cap, &len, "%s: emulated time %.3f ms, %.2f Mpixel/s, %.0f triangles/s, "
        "memory cycles %lu\n", r->machine, r->time_ms, r->mpixels_per_s, r->triangles_per_s,
        (unsigned long)r->mem_cycles);
    if (!strcmp(r->machine, "tms34020"))
        put(buf, cap, &len, "%s: %lu states of 100 ns (clears %lu), %lu block writes, "
            "%lu pixel writes, %lu colour loads\n", r->machine, (unsigned long)r->states,
            (unsigned long)r->clear_states, (unsigned long)r->block_writes,
            (unsigned long)r->pixel_writes, (unsigned long)r->color_loads);
    if (!strcmp(r->machine, "sgi-gtx")) {
        put(buf, cap, &len, "%s: %.0f quads/s; geometry %.3f ms (%lu FLOPs), raster %.3f ms\n",
            r->machine, r->quads_per_s, r->ge_ms, (unsigned long)r->flops, r->raster_ms);
        put(buf, cap, &len, "%s: imbalance max/mean 4x5 %.3f, scanline %.3f, 16x16 tiles %.3f\n",
            r->machine, r->imbalance, r->imbalance_scanline, r->imbalance_tiles);
        put(buf, cap, &len, "%s: engine pixels", r->machine);
        for (e = 0; e < r->engines; e++)
            put(buf, cap, &len, " %lu", (unsigned long)r->engine_pixels[e]);
        put(buf, cap, &len, "\n");
    }
    if (!strcmp(r->machine, "i860"))
        put(buf, cap, &len, "%s: %lu clocks of 25 ns, %lu pixel ops, %lu Z ops, %lu FLOPs "
            "(%lu vertices)\n", r->machine, (unsigned long)r->states,
            (unsigned long)r->pixel_ops, (unsigned long)r->z_ops, (unsigned long)r->flops,
            (unsigned long)r->vertices);
    if (r->bottleneck)
        put(buf, cap, &len, "%s: bottleneck: %s\n", r->machine, r->bottleneck);
    return len;
}

size_t ut_hw_report_json(const ut_hw_report *r, char *buf, size_t cap)
{
    size_t len = 0;
    int e;
    if (!buf)                         /* count only */
        cap = 0;
    if (cap)
        buf[0] = 0;
    if (!r || !r->machine) {
        put(buf, cap, &len, "null");
        return len;
    }
    put(buf, cap, &len, "{\"machine\":\"%s\",\"bpp\":%d,\"width\":%d,\"height\":%d,"
        "\"triangles\":%lu,\"spans\":%lu,\"flat_spans\":%lu,\"pixels\":%lu,"
        "\"mem_cycles\":%lu,\"states\":%lu,\"time_ms\":%.6f,\"mpixels_per_s\":%.4f,"
        "\"triangles_per_s\":%.1f", r->machine, r->bpp, r->width, r->height,
        (unsigned long)r->triangles, (unsigned long)r->spans, (unsigned long)r->flat_spans,
        (unsigned long)r->pixels, (unsigned long)r->mem_cycles, (unsigned long)r->states,
        r->time_ms, r->mpixels_per_s, r->triangles_per_s);
    if (!strcmp(r->machine, "tms34020"))
        put(buf, cap, &len, ",\"block_writes\":%lu,\"pixel_writes\":%lu,\"color_loads\":%lu,"
            "\"clear_states\":%lu", (unsigned long)r->block_writes,
            (unsigned long)r->pixel_writes, (unsigned long)r->color_loads,
            (unsigned long)r->clear_states);
    if (!strcmp(r->machine, "sgi-gtx")) {
        put(buf, cap, &len, ",\"quads_per_s\":%.1f,\"ge_ms\":%.6f,\"raster_ms\":%.6f,"
            "\"flops\":%lu,\"imbalance\":%.4f,\"imbalance_scanline\":%.4f,"
            "\"imbalance_tiles\":%.4f,\"engine_pixels\":[", r->quads_per_s, r->ge_ms,
            r->raster_ms, (unsigned long)r->flops, r->imbalance, r->imbalance_scanline,
            r->imbalance_tiles);
        for (e = 0; e < r->engines; e++)
            put(buf, cap, &len, "%s%lu", e ? "," : "", (unsigned long)r->engine_pixels[e]);
        put(buf, cap, &len, "]");
    }
    if (!strcmp(r->machine, "i860"))
        put(buf, cap, &len, ",\"pixel_ops\":%lu,\"z_ops\":%lu,\"flops\":%lu,\"vertices\":%lu",
            (unsigned long)r->pixel_ops, (unsigned long)r->z_ops, (unsigned long)r->flops,
            (unsigned long)r->vertices);
    put(buf, cap, &len, ",\"bottleneck\":\"%s\"}", r->bottleneck ? r->bottleneck : "");
    return len;
}
