/* src/hw/hw_tables.h: the timing tables of the hardware models, one per machine, in one place
 * (docs/hardware.md derives every figure from these).  Tags as in ../shared/hardware.md:
 * [V] read in the cited source, [V2] secondary source citing the primary, [D] derived
 * arithmetic, [F] a fit or an assumption the sources do not give, [R] seed/recalled. */
#ifndef UT_SRC_HW_TABLES_H
#define UT_SRC_HW_TABLES_H

/* ---- TMS34020 over 1 Mbit VRAM (TMS44C251 class) ---- */
typedef struct ut__tms_table {
    double t_state_ns;      /* 100: 34020A-40, CLKIN 40 MHz / 4 [V DS-34020 p.1] */
    int    bus_bits;        /* 32: LAD0-31 [V DS-34020 p.1] */
    int    page_states;     /* 1 state per page-mode access [V2 UG 5.4: 4 words in 5 states] */
    int    burst_open;      /* +1 state to open a page burst [V2 UG 5.4] */
    int    random_states;   /* 2: one memory cycle per pair of states [V2 UG 5.5] */
    int    block_cols;      /* 4 columns per block write [V DS-251 p.10] */
    int    vlcol_states;    /* 3: VLCOL, 2 visible + 1 hidden [V2 T20SV] */
    int    fill_setup;      /* 6: FILL/VFILL instruction setup, MAME's 4 + 2 [V MAME-GFX] */
    int    blt_setup;       /* 7: PIXBLT setup [V MAME-GFX] */
    int    blt_burst_words; /* 4: long words per PIXBLT burst [F: fits BYTE88's 142 Mbit/s] */
    int    span_setup;      /* 10: software span loop entry (endpoints, colour) [F] */
    int    tri_setup;       /* 100: software triangle setup (edge slopes) [F] */
    int    drav_states;     /* 5: Gouraud pixel = DRAV 4 + P (P = 0) + ADD 1 [V2 T20SV ch.15] */
    int    z_bits;          /* 16: software Z-buffer in a second bank [F] */
    int    z_compare;       /* 2: CMP + JRcc per pixel, building the column mask [F] */
} ut__tms_table;

static const ut__tms_table ut__tms = {
    100.0, 32, 1, 1, 2, 4, 3, 6, 7, 4, 10, 100, 5, 16, 2
};

/* ---- VRAM and DRAM parts of the period ---- */
typedef struct ut__vram_table {
    double vram_trc_ns;     /* 190: SMJ44C251B-10 random cycle [V DS-251 p.21] */
    double vram_tpc_ns;     /* 60: page-mode cycle [V DS-251 p.21] */
    double vram_serial_ns;  /* 30: minimum serial clock period [V DS-251 p.21] */
    int    vram_bits;       /* 1 Mbit (256K x 4) per chip [V DS-251] */
    int    vram_width;      /* 4 data bits per chip [V DS-251] */
    int    refresh_rows;    /* 512 rows every 8 ms [V DS-251; D] */
    double refresh_ms;
    double dram_trc_lo_ns, dram_trc_hi_ns;   /* 150-260: SMJ44C256 random cycle [V DS-256] */
    double dram_ta_lo_ns, dram_ta_hi_ns;     /* 80-150: RAS access [V DS-256] */
} ut__vram_table;

static const ut__vram_table ut__vram = {
    190.0, 60.0, 30.0, 1 << 20, 4, 512, 8.0, 150.0, 260.0, 80.0, 150.0
};

/* ---- geometry FLOPs per vertex, shared by the SGI and i860 models [D, hardware.md 6.0] ---- */
typedef struct ut__geom_table {
    int transform;          /* 28: 4x4 matrix x homogeneous vector, 16 mul + 12 add */
    int normal;             /* 15: 3x3 normal transform (9 mul + 6 add) */
    int per_light;          /* 40: N.L 5, N.H 5, H normalise 11, power 7, 3 x (a + d + s) 12 */
    int clip;               /* 6: six plane tests */
    int divide;             /* 8: 1/w and viewport (3 mul + 3 add + reciprocal 2) */
} ut__geom_table;

static const ut__geom_table ut__geom = { 28, 15, 40, 6, 8 };

/* ---- SGI IRIS 4D/GTX ---- */
typedef struct ut__sgi_table {
    int    engines;         /* 20 image engines, 5 wide x 4 high [R AJ88 via seed; V PSTECH] */
    int    span_procs;      /* 5: SP k owns columns x = k mod 5 [V PSTECH 7 (VGX)] */
    double ge_mflops;       /* 40: sustained geometry [V BJS88]; seed: 5 x 20 peak [R] */
    double pp_ns;           /* 1000: polygon processor per polygon [F] */
    double ep_ns;           /* 100: edge processor per column [F] */
    double sp_ns;           /* 100: span processor per pixel [F] */
    double ie_test_ns;      /* 150: IE Z read + compare, one DRAM page cycle [F; V DS-256] */
    double ie_write_ns;     /* 300: IE Z write + colour write on a pass [F] */
    int    ref_quad;        /* 10: the reference quad is 10 x 10 = 100 pixels [V NETLIB-SGI] */
    int    lights;          /* 1: the reference quad is lit by one light [F] */
} ut__sgi_table;

static const ut__sgi_table ut__sgi = { 20, 5, 40.0, 1000.0, 100.0, 100.0, 150.0, 300.0, 10, 1 };

/* ---- Intel i860 XR graphics unit ---- */
typedef struct ut__i860_table {
    double clock_ns;        /* 25: 40 MHz [V I860-WEB] */
    double mflops_eff;      /* 13: sustained (compiled) [R seed; V geekdot 10-40 range] */
    int    z_bits;          /* 16: fzchks compares 4 x 16-bit Z per op [V MAME-860] */
    int    span_setup;      /* 24 clocks: span prologue, alignment [F: 100 px tri = 800] */
    int    tri_setup_flops; /* 47: 3 edge slopes (24) + colour and Z planes (23) [D] */
} ut__i860_table;

static const ut__i860_table ut__i860 = { 25.0, 13.0, 16, 24, 47 };

#endif
