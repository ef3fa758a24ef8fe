/* src/hw/vram.c: why VRAM - the access rate a display refresh needs against DRAM and VRAM
 * cycle times (hardware.md 2 and 6.3; timing table ut__vram in hw_tables.h). */
#include "hw.h"
#include "hw_tables.h"
#include <math.h>

/* Total (active + blanking) timings of VESA modes at 60 Hz [V VESA]; other sizes: GTF-like
 * 24 % horizontal and 4 % vertical blanking [F]. */
typedef struct vesa_mode { int w, h, htotal, vtotal; double mhz; } vesa_mode;
static const vesa_mode vesa60[] = {
    { 640, 480, 800, 525, 25.175 }, { 800, 600, 1056, 628, 40.0 },
    { 1024, 768, 1344, 806, 65.0 }, { 1280, 1024, 1688, 1066, 108.0 },
};

ut_status ut__vram_figures(const ut_hw_vram_desc *in, ut_hw_figures *f)
{
    const ut__vram_table *t = &ut__vram;
    int w = in && in->width ? in->width : 1280, h = in && in->height ? in->height : 1024;
    int bpp = in && in->bpp ? in->bpp : 32;
    double hz = in && in->hz > 0 ? in->hz : 60, px_s, avg_ns, real_ns = 0, chips, serial_bits;
    double px_per_clock, bw;
    bool seed_mode;
    size_t i;
    if (w < 1 || w > 16384 || h < 1 || h > 16384 || bpp < 1 || bpp > 32 || !(hz >= 1) ||
        hz > 1000)
        return UT_ERR_RANGE;
    seed_mode = w == 1280 && h == 1024 && bpp == 32 && hz == 60;
    px_s = (double)w * h * hz;
    avg_ns = 1e9 / px_s;
    for (i = 0; i < sizeof vesa60 / sizeof vesa60[0]; i++)
        if (vesa60[i].w == w && vesa60[i].h == h && hz == 60)
            real_ns = 1e3 / vesa60[i].mhz;
    if (real_ns == 0)
        real_ns = 1e9 / ((double)w * 1.24 * h * 1.04 * hz);
    bw = px_s * bpp / 8 / 1e6;
    chips = ceil((double)w * h * bpp / t->vram_bits);
    serial_bits = chips * t->vram_width;
    px_per_clock = floor(serial_bits / bpp);
    ut__hw_fig(f, "access time a refresh needs (active pixels per second)", "ns", avg_ns,
               seed_mode ? 12.7 : 0, seed_mode ? 12.7 : 0);
    ut__hw_fig(f, "pixel period at the real pixel clock (with blanking)", "ns", real_ns, 0, 0);
    ut__hw_fig(f, "DRAM random cycle, SMJ44C256 fastest grade", "ns", t->dram_trc_lo_ns,
               100, 200);
    ut__hw_fig(f, "DRAM RAS access, slowest grade", "ns", t->dram_ta_hi_ns, 100, 200);
    ut__hw_fig(f, "DRAM cycles short per pixel (tRC / access time needed)", "x",
               t->dram_trc_lo_ns / avg_ns, 0, 0);
    ut__hw_fig(f, "display bandwidth", "MB/s", bw, 0, 0);
    ut__hw_fig(f, "1 Mbit VRAMs for the frame", "chips", chips, 0, 0);
    ut__hw_fig(f, "serial port width", "bits", serial_bits, 0, 0);
    ut__hw_fig(f, "serial clock needed (pixels per shift x pixel period)", "ns",
               px_per_clock * real_ns, 0, 0);
    ut__hw_fig(f, "VRAM serial clock minimum, SMJ44C251B-10", "ns", t->vram_serial_ns, 0, 0);
    ut__hw_fig(f, "random port lost to row transfers (one per line)", "%",
               100.0 * h * hz * t->vram_trc_ns * 1e-9, 0, 0);
    ut__hw_fig(f, "random port lost to refresh", "%",
               100.0 * t->refresh_rows / (t->refresh_ms * 1e-3) * t->vram_trc_ns * 1e-9, 0, 0);
    return UT_OK;
}
