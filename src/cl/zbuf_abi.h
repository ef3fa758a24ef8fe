/* src/cl/zbuf_abi.h: the contract between the Z-buffer kernels (kernels/zbuf.cl) and their
 * host (cl_raster.c), one copy for both sides (shared with the kernels: src/core/clc.h):
 * the flags, the counters each work-item returns, the float path's shading header, and the
 * kernels' arguments in order (the triangle records themselves: src/raster/records.h). */
#ifndef UT_SRC_CL_ZBUF_ABI_H
#define UT_SRC_CL_ZBUF_ABI_H

/* flags */
#define UT_ZB_F_DEPTH_TEST 1
#define UT_ZB_F_DEPTH_ONLY 2
#define UT_ZB_F_GOURAUD 4        /* fixed: smooth colours; float: colour attributes */
#define UT_ZB_F_PHONG 8
#define UT_ZB_F_PERSPECTIVE 16   /* float: attributes a/w over 1/w */
#define UT_ZB_F_OUT8 32          /* float: write RGBA8 (round(clamp(c) 255)) instead of floats */
#define UT_ZB_F_FILTER_SHIFT 6   /* the bits from here: the resolve filter (ut__filter) */

/* counters per work-item (ulong), summed by the host; MUL..LOOK are src/shade/fixed.h's
 * ops in that order */
#define UT_ZB_C_SHADED 0
#define UT_ZB_C_TESTS 1
#define UT_ZB_C_PASSES 2
#define UT_ZB_C_MUL 3
#define UT_ZB_C_ADD 4
#define UT_ZB_C_LOOK 5
#define UT_ZB_C_N 6

/* the float path's phong shading header (doubles): ortho, eye xyz, view direction xyz,
 * ambient, model (src/shade/phong.h's UT_LM_*), lights, materials (the scene's; the
 * default one follows them); then the light and material records of src/shade/phong.h */
#define UT_ZB_EV_ORTHO 0
#define UT_ZB_EV_EYE 1
#define UT_ZB_EV_VIEW 4
#define UT_ZB_EV_AMB 7
#define UT_ZB_EV_MODEL 8
#define UT_ZB_EV_NL 9
#define UT_ZB_EV_NMAT 10
#define UT_ZB_EV_N 11

/* The arguments of the four entry points, in order: X(ID, kernel type, name), separated by
 * SEP().  The first seventeen are common to both paths (with a path's own type where it
 * differs: the triangles, the background, the image), so the host sets them by the same
 * index: triangles, bins and their starts, the image's size and supersampling, flags, the
 * first band of the enqueue, the background, the sample scratch (colour, depth), the image,
 * the counters, the band order, the band counter, the enqueue's band count and the scissor
 * (x0, y0, x1, y1: the output pixels drawn, the image their size; 0, 0, w, h: all).  The
 * kernel declares its parameters from these lists (UT_ZB_PARAM) and the host indexes them
 * (UT_ZB_FIXED_*, UT_ZB_FLOAT_*). */
#define UT_ZB_COMMON_ARGS(X, SEP, TRIS_T, BG_T, COL_T, DEP_T, OUT_T)                       \
    X(TRIS, TRIS_T, tris) SEP() X(BINS, __global const uint *, bin_tris)                    \
    SEP() X(BIN_START, __global const uint *, bin_start) SEP() X(W, int, w) SEP() X(H, int, h)  \
    SEP() X(SS, int, ss) SEP() X(FLAGS, int, flags) SEP() X(BAND0, int, band0)                   \
    SEP() X(BG, BG_T, bg) SEP() X(COL, COL_T, col_all) SEP() X(DEP, DEP_T, dep_all)             \
    SEP() X(OUT, OUT_T, out) SEP() X(COUNTS, __global ulong *, counts)                        \
    SEP() X(ORDER, __global const uint *, order) SEP() X(NEXT, __global int *, next)          \
    SEP() X(GROUPS, int, groups) SEP() X(CLIP, int4, clip)
/* the fixed path: then subpixel bits, Z bits and the lighting tables (src/shade/fixed.h) */
#define UT_ZB_FIXED_ARGS(X, SEP)                                                            \
    UT_ZB_COMMON_ARGS(X, SEP, __global const long *, uint, __global uchar *,                \
                      __global uint *, __global uchar *)                                    \
    SEP() X(SUBPIXEL, int, S) SEP() X(ZBITS, int, zbits) SEP() X(LH, __global const int *, lh)   \
    SEP() X(COEF, __global const int *, coef) SEP() X(POW, __global const ushort *, pw)
/* the float path: then the attribute count, the byte image (with UT_ZB_F_OUT8: the image
 * is here, and OUT is a dummy), the shading header, materials and lights, and the sample
 * boxes the triangles were binned by */
#define UT_ZB_FLOAT_ARGS(X, SEP)                                                            \
    UT_ZB_COMMON_ARGS(X, SEP, __global const float *, float4, __global float4 *,           \
                      __global float *, __global float4 *)                                  \
    SEP() X(NA, int, na) SEP() X(OUT8, __global uchar *, out8)                                 \
    SEP() X(ENV, __global const double *, env) SEP() X(MATS, __global const double *, mats)    \
    SEP() X(LIGHTS, __global const double *, lights) SEP() X(BOXES, __global const int *, boxes)

/* the separator: a function-like macro, so that it passes through the lists unexpanded */
#define UT_ZB_COMMA() ,
/* a kernel parameter from a list entry */
#define UT_ZB_PARAM(id, type, name) type name
/* the host's indices */
#define UT_ZB_FIXED_INDEX(id, type, name) UT_ZB_FIXED_##id
#define UT_ZB_FLOAT_INDEX(id, type, name) UT_ZB_FLOAT_##id
enum { UT_ZB_FIXED_ARGS(UT_ZB_FIXED_INDEX, UT_ZB_COMMA), UT_ZB_FIXED_NARGS };
enum { UT_ZB_FLOAT_ARGS(UT_ZB_FLOAT_INDEX, UT_ZB_COMMA), UT_ZB_FLOAT_NARGS };
#endif
