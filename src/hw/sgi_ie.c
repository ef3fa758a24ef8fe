/* src/hw/sgi_ie.c: the SGI IRIS 4D/GTX raster model of hardware.md 3 and 6.5.  The frame is
 * drawn with the rasterizer's 4 x 5 interleave over 20 image engines (IE e owns pixels with
 * (y mod 4) * 5 + (x mod 5) = e; span processor k = x mod 5 feeds IEs k, k+5, k+10, k+15).
 * Each stage accumulates its work over the frame and, with FIFOs between them, the slowest
 * sets the time: geometry (FLOPs / sustained MFLOPS), polygon processor, edge processor (per
 * column), the busiest span processor and the busiest IE.  Table: ut__sgi (hw_tables.h). */
#include "hw.h"
#include "hw_tables.h"
#include <math.h>

int ut__sgi_owner(ut__interleave il, int w, int x, int y)
{
    switch (il) {
    case UT__IL_SCANLINE: return y % 20;
    case UT__IL_TILES: return ((y / 16) * ((w + 15) / 16) + x / 16) % 20;
    default: return (y % 4) * 5 + x % 5;
    }
}

double ut__sgi_imbalance(ut__interleave il, const uint32_t *cover, int w, int h)
{
    uint64_t load[20] = { 0 }, max = 0, sum = 0;
    int x, y, e;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            load[ut__sgi_owner(il, w, x, y)] += cover[(size_t)y * (size_t)w + (size_t)x];
    for (e = 0; e < 20; e++) {
        sum += load[e];
        max = load[e] > max ? load[e] : max;
    }
    return sum ? (double)max * 20.0 / (double)sum : 1.0;
}

/* Owner s->owner saw its own samples of one run: count them per engine and per pixel (each
 * pixel belongs to one engine, so the per-pixel counts are written by one worker only). */
void ut__sgi_span(ut__hw_run *run, const ut__span *s)
{
    ut__hw_counts *c = &run->own[s->owner];
    int x, py = s->y / run->ss;
    c->spans++;
    c->flat_spans += s->flat;
    c->pixels += (uint64_t)s->covered;
    for (x = s->first; x <= s->last; x++) {
        int px = x / run->ss;
        if (px % 5 == s->owner % 5)
            run->cover[(size_t)py * (size_t)run->w + (size_t)px]++;
    }
}

/* The stage times of one frame, in ns. */
typedef struct sgi_stages { double ge, pp, ep, sp, ie; } sgi_stages;

static const char *slowest(const sgi_stages *t, double *max)
{
    static const char *const names[5] = {
        "geometry engines", "polygon processor", "edge processor", "span processors",
        "image engines"
    };
    double v[5];
    int i, k = 0;
    v[0] = t->ge; v[1] = t->pp; v[2] = t->ep; v[3] = t->sp; v[4] = t->ie;
    for (i = 1; i < 5; i++)
        if (v[i] > v[k])
            k = i;
    *max = v[k];
    return names[k];
}

/* IE and SP times from per-engine covered and written samples. */
static void raster_stages(const uint64_t cov[20], const uint64_t wr[20], sgi_stages *t)
{
    const ut__sgi_table *tb = &ut__sgi;
    int e;
    t->sp = t->ie = 0;
    for (e = 0; e < 20; e++) {
        double ie = (double)cov[e] * tb->ie_test_ns + (double)wr[e] * tb->ie_write_ns;
        t->ie = ie > t->ie ? ie : t->ie;
    }
    for (e = 0; e < tb->span_procs; e++) {
        double sp = (double)(cov[e] + cov[e + 5] + cov[e + 10] + cov[e + 15]) * tb->sp_ns;
        t->sp = sp > t->sp ? sp : t->sp;
    }
}

void ut__sgi_finish(const ut__hw_run *run, const ut__rtri *tris, size_t n_tris, int lights,
                    ut_hw_report *r)
{
    const ut__sgi_table *tb = &ut__sgi;
    uint64_t cov[20], wr[20], columns = 0;
    sgi_stages t;
    double tmax;
    size_t i;
    int e, k;
    for (e = 0; e < 20; e++) {
        cov[e] = run->own[e].pixels;
        wr[e] = run->engine_samples[e];
        r->engine_pixels[e] = cov[e];
        r->pixels += cov[e];
    }
    for (i = 0; i < n_tris; i++) {      /* the edge processor walks each covered column */
        float x0 = tris[i].v[0].x, x1 = x0;
        for (k = 1; k < 3; k++) {
            x0 = tris[i].v[k].x < x0 ? tris[i].v[k].x : x0;
            x1 = tris[i].v[k].x > x1 ? tris[i].v[k].x : x1;
        }
        x0 = x0 < 0 ? 0 : x0;
        x1 = x1 > (float)run->w ? (float)run->w : x1;
        if (x1 > x0)
            columns += (uint64_t)(ceil((double)x1 * run->ss) - floor((double)x0 * run->ss));
    }
    r->engines = 20;
    r->imbalance = ut__sgi_imbalance(UT__IL_SGI, run->cover, run->w, run->h);
    r->imbalance_scanline = ut__sgi_imbalance(UT__IL_SCANLINE, run->cover, run->w, run->h);
    r->imbalance_tiles = ut__sgi_imbalance(UT__IL_TILES, run->cover, run->w, run->h);
    r->vertices = 3 * (uint64_t)n_tris;
    r->flops = r->vertices * (uint64_t)ut__geom_vertex_flops(lights);
    t.ge = (double)r->flops / tb->ge_mflops * 1e3;
    t.pp = (double)n_tris * tb->pp_ns;
    t.ep = (double)columns * tb->ep_ns;
    raster_stages(cov, wr, &t);
    r->bottleneck = slowest(&t, &tmax);
    r->ge_ms = t.ge * 1e-6;
    r->raster_ms = (t.pp > t.ep ? t.pp : t.ep);
    r->raster_ms = (r->raster_ms > t.sp ? r->raster_ms : t.sp);
    r->raster_ms = (r->raster_ms > t.ie ? r->raster_ms : t.ie) * 1e-6;
    r->time_ms = tmax * 1e-6;
    for (e = 0, r->mem_cycles = 0; e < 20; e++)    /* the busiest IE: 1 + 2 per write */
        if (cov[e] + 2 * wr[e] > r->mem_cycles)
            r->mem_cycles = cov[e] + 2 * wr[e];
    r->quads_per_s = r->time_ms > 0 ? (double)n_tris / 2 / (r->time_ms * 1e-3) : 0;
}

/* The reference quad: 10 x 10 pixels, Gouraud, Z-buffered, lit by one light, every pixel
 * written; its IE loads averaged over the 20 alignments of the pattern. */
static double ref_quad_ns(double *imbalance, double *ge_ns)
{
    const ut__sgi_table *tb = &ut__sgi;
    int n = tb->ref_quad, ox, oy, x, y, e;
    double worst = 0, tmax;
    sgi_stages t;
    for (oy = 0; oy < 4; oy++)
        for (ox = 0; ox < 5; ox++) {
            uint64_t cov[20] = { 0 };
            double m = 0;
            for (y = 0; y < n; y++)
                for (x = 0; x < n; x++)
                    cov[ut__sgi_owner(UT__IL_SGI, 0, x + ox, y + oy)]++;
            for (e = 0; e < 20; e++)
                m = (double)cov[e] > m ? (double)cov[e] : m;
            worst += m / 20;
        }
    *imbalance = worst / ((double)n * n / 20);
    t.ge = 4.0 * ut__geom_vertex_flops(tb->lights) / tb->ge_mflops * 1e3;
    t.pp = tb->pp_ns;
    t.ep = n * tb->ep_ns;
    t.ie = worst * (tb->ie_test_ns + tb->ie_write_ns);
    t.sp = (double)n * n / tb->span_procs * tb->sp_ns;
    slowest(&t, &tmax);
    *ge_ns = t.ge;
    return tmax;
}

void ut__sgi_figures(ut_hw_figures *f)
{
    const ut__sgi_table *tb = &ut__sgi;
    double imb, ge_ns, quad_ns = ref_quad_ns(&imb, &ge_ns);
    ut__hw_fig(f, "Gouraud Z-buffered lit 100-pixel quads", "quads/s", 1e9 / quad_ns, 100000,
               100000);
    ut__hw_fig(f, "geometry FLOPs per lit vertex (one light)", "FLOPs",
               ut__geom_vertex_flops(tb->lights), 0, 0);
    ut__hw_fig(f, "geometry time per quad at 40 MFLOPS sustained", "us", ge_ns * 1e-3, 0, 0);
    ut__hw_fig(f, "geometry rate used: 40 sustained (BJS88) vs seed 5 x 20 peak", "MFLOPS",
               tb->ge_mflops, 100, 100);
    ut__hw_fig(f, "IE load of the reference quad, max / mean", "x", imb, 0, 0);
    ut__hw_fig(f, "IE fill limit, 20 engines, Z-buffered", "Mpixel/s",
               tb->engines * 1e3 / (tb->ie_test_ns + tb->ie_write_ns), 0, 0);
    ut__hw_fig(f, "image engines", "engines", tb->engines, 20, 20);
}
