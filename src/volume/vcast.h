/* src/volume/vcast.h: the volume caster's leaf arithmetic, one copy for the C caster
 * (sample.c, cast.c) and the OpenCL kernel (kernels/volume.cl), compiled as C99 and as
 * OpenCL C 1.2 (prelude src/core/clc.h): trilinear cells, B-spline weights and the
 * tricubic sum, central and Sobel gradients, the transfer function, opacity correction,
 * the lighting terms, the box and block tests, and the layouts of the arrays the kernel
 * reads.  Both sides evaluate each expression in the same
 * order, in double; they differ only where their math libraries (pow, sqrt) round apart.
 * Never installed. */
#ifndef UT_SRC_VOLUME_VCAST_H
#define UT_SRC_VOLUME_VCAST_H
#include "../core/clc.h"

/* voxel types as ut_voxel_type numbers them (include/utah/volume.h) */
#define UT_VC_U8 1
#define UT_VC_I8 2
#define UT_VC_U16 3
#define UT_VC_I16 4
#define UT_VC_U32 5
#define UT_VC_I32 6
#define UT_VC_F32 7
#define UT_VC_F64 8
/* methods and filters as ut_volume_method / ut_volume_interp number them */
#define UT_VC_COMPOSITE 1
#define UT_VC_MIP 2
#define UT_VC_MINIP 3
#define UT_VC_AVERAGE 4
#define UT_VC_ISO 5
#define UT_VC_NEAREST 1
#define UT_VC_TRILINEAR 2
#define UT_VC_TRICUBIC 3
#define UT_VC_BLOCK 8            /* UT__VOL_BLOCK */
#define UT_VC_OPAQUE 0.99        /* UT__VOL_OPAQUE */

/* vd: doubles per volume: the world-to-index matrix's first three rows (12), its finest
 * spacing, value range, material (ka kd ks shine, colour) */
#define UT_VC_VD_N 24
#define UT_VC_VD_W2I 0
#define UT_VC_VD_D0 12
#define UT_VC_VD_VMIN 13
#define UT_VC_VD_VMAX 14
#define UT_VC_VD_KA 15
#define UT_VC_VD_KD 16
#define UT_VC_VD_KS 17
#define UT_VC_VD_SHINE 18
#define UT_VC_VD_COLOR 19
/* vl: longs per volume: type, dims, blocks per axis, byte offset of the voxels in the
 * voxel buffer, offset of the blocks in the block buffer */
#define UT_VC_VL_N 10
#define UT_VC_VL_TYPE 0
#define UT_VC_VL_DIMS 1
#define UT_VC_VL_NB 4
#define UT_VC_VL_DATA 7
#define UT_VC_VL_BLOCKS 8
/* lights: doubles per light: directional (1) or point (0), direction, position, mean colour */
#define UT_VC_LT_N 8
#define UT_VC_LT_DIRL 0
#define UT_VC_LT_DIR 1
#define UT_VC_LT_POS 4
#define UT_VC_LT_LC 7
/* view: doubles: eye, forward, right, up, tan of half the field, aspect, half height, hither,
 * yon, background, ambient, step (voxels), isovalue */
#define UT_VC_V_N 24
#define UT_VC_V_FROM 0
#define UT_VC_V_FWD 3
#define UT_VC_V_RIGHT 6
#define UT_VC_V_UP 9
#define UT_VC_V_TAN_H 12
#define UT_VC_V_ASPECT 13
#define UT_VC_V_HALF_H 14
#define UT_VC_V_HITHER 15
#define UT_VC_V_YON 16
#define UT_VC_V_BG 17
#define UT_VC_V_AMBIENT 20
#define UT_VC_V_STEP 21
#define UT_VC_V_ISO 22
/* cfg: ints: size, method, filter, Sobel, gradient opacity, skipping, ref (no early
 * termination, 60 bisections), alpha, orthographic, lights, volumes, transfer points,
 * pixels per work-item */
#define UT_VC_C_N 16
#define UT_VC_C_WIDTH 0
#define UT_VC_C_HEIGHT 1
#define UT_VC_C_METHOD 2
#define UT_VC_C_INTERP 3
#define UT_VC_C_SOBEL 4
#define UT_VC_C_GRADOP 5
#define UT_VC_C_SKIP 6
#define UT_VC_C_REF 7
#define UT_VC_C_ALPHA 8
#define UT_VC_C_ORTHO 9
#define UT_VC_C_NLIGHTS 10
#define UT_VC_C_NVOLS 11
#define UT_VC_C_NTF 12
#define UT_VC_C_PER_ITEM 13      /* consecutive pixels a work-item casts */
/* counters: uints per pixel: rays that crossed a volume, samples, samples passed over, rays
 * ended early */
#define UT_VC_K_HIT 0
#define UT_VC_K_SAMPLES 1
#define UT_VC_K_SKIPPED 2
#define UT_VC_K_TERM 3
#define UT_VC_K_N 4
#define UT_VC_MAX_VOLS 8         /* volumes a ray composites (as cast.c) */

/* The kernel's arguments in order: X(ID, kernel type, name), separated by SEP(). */
#define UT_VC_ARGS(X, SEP)                                                                  \
    X(VOX, __global const uchar *, vox) SEP() X(BLK, __global const uchar *, blk)             \
    SEP() X(VD, __global const double *, vd) SEP() X(VL, __global const long *, vl)          \
    SEP() X(TF, __global const double *, tf) SEP() X(LIGHTS, __global const double *, lights) \
    SEP() X(VIEW, __global const double *, view) SEP() X(CFG, __global const int *, cfg)      \
    SEP() X(RGBA, __global float *, rgba) SEP() X(COUNTS, __global uint *, counts)
#define UT_VC_COMMA() ,
#define UT_VC_PARAM(id, type, name) type name
#define UT_VC_INDEX(id, type, name) UT_VC_ARG_##id
enum { UT_VC_ARGS(UT_VC_INDEX, UT_VC_COMMA), UT_VC_NARGS };

/* The transfer function's points: s r g b a.  In C the scene's ut__tf_point array, in a
 * kernel five doubles a point. */
#define UT_VC_TF_s 0
#define UT_VC_TF_r 1
#define UT_VC_TF_g 2
#define UT_VC_TF_b 3
#define UT_VC_TF_a 4
#ifdef UT__CL
typedef UT_G const double *ut__vc_tf;
#define UT_VC_TF(p, i, f) ((p)[5 * (i) + UT_VC_TF_##f])
#else
typedef const struct ut__tf_point *ut__vc_tf;
#define UT_VC_TF(p, i, f) ((p)[i].f)
#endif

#ifdef UT_HAVE_F64
/* Trilinear over a cell's 8 voxels p (x fastest: 000 100 010 110 001 101 011 111) at
 * fractions f: inside the grid (each lerp as a + f (b - a)) and at its border (as
 * a (1 - f) + b f); the C caster has always used the two forms, and both sides keep them. */
UT_INL double ut__vc_lerp8_in(const double p[8], double fx, double fy, double fz)
{
    double c00 = p[0] + fx * (p[1] - p[0]);
    double c10 = p[2] + fx * (p[3] - p[2]);
    double c01 = p[4] + fx * (p[5] - p[4]);
    double c11 = p[6] + fx * (p[7] - p[6]);
    double c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

UT_INL double ut__vc_lerp8_edge(const double p[8], double fx, double fy, double fz)
{
    double c00 = p[0] * (1 - fx) + p[1] * fx;
    double c10 = p[2] * (1 - fx) + p[3] * fx;
    double c01 = p[4] * (1 - fx) + p[5] * fx;
    double c11 = p[6] * (1 - fx) + p[7] * fx;
    double c0 = c00 * (1 - fy) + c10 * fy, c1 = c01 * (1 - fy) + c11 * fy;
    return c0 * (1 - fz) + c1 * fz;
}

/* Cubic B-spline weights of the 4 voxels around t in [0, 1) (de Boor). */
UT_INL void ut__vc_bspline(double t, double w[4])
{
    double u = 1 - t;
    w[0] = u * u * u / 6;
    w[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
    w[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
    w[3] = t * t * t / 6;
}

/* The tricubic B-spline sum over the 64 voxels c (x fastest, then y, then z) around a point
 * with weights wx, wy, wz. */
UT_INL double ut__vc_cubic64(const double c[64], const double wx[4], const double wy[4],
                             const double wz[4])
{
    double s = 0;
    int a, b, k;
    for (k = 0; k < 4; k++)
        for (b = 0; b < 4; b++) {
            double r = 0;
            for (a = 0; a < 4; a++)
                r += wx[a] * c[16 * k + 4 * b + a];
            s += wz[k] * wy[b] * r;
        }
    return s;
}

/* The 3D Sobel gradient from the samples n (x fastest, then y, then z; 27, the centre
 * unused) one voxel apart around a point: (-1 0 1) along each axis smoothed by
 * (1 2 1) x (1 2 1) across it, / 32; or central differences from the six samples c
 * (-x +x -y +y -z +z). */
UT_INL void ut__vc_sobel(const double n[27], double g[3])
{
    const double h[3] = { 1, 2, 1 };
    int b, c;
    g[0] = g[1] = g[2] = 0;
    for (c = 0; c < 3; c++)
        for (b = 0; b < 3; b++) {
            g[0] += h[b] * h[c] * (n[9 * c + 3 * b + 2] - n[9 * c + 3 * b]);
            g[1] += h[b] * h[c] * (n[9 * c + 6 + b] - n[9 * c + b]);
            g[2] += h[b] * h[c] * (n[18 + 3 * c + b] - n[3 * c + b]);
        }
    g[0] /= 32;
    g[1] /= 32;
    g[2] /= 32;
}

UT_INL void ut__vc_central(const double c[6], double g[3])
{
    g[0] = 0.5 * (c[1] - c[0]);
    g[1] = 0.5 * (c[3] - c[2]);
    g[2] = 0.5 * (c[5] - c[4]);
}

/* The grey of a value m over [vmin, vmax], clamped to [0, 1] (projections, the default
 * transfer ramp). */
UT_INL double ut__vc_grey(double m, double vmin, double vmax)
{
    double g = vmax > vmin ? (m - vmin) / (vmax - vmin) : 0;
    return g < 0 ? 0 : g > 1 ? 1 : g;
}

/* The transfer function's n points p at scalar s into rgba; without points the default ramp
 * over [vmin, vmax]: grey t, opacity 0.1 t. */
UT_INL void ut__vc_transfer(ut__vc_tf p, long n, double s, double vmin, double vmax,
                            double rgba[4])
{
    long i;
    double t;
    if (!n) {
        t = ut__vc_grey(s, vmin, vmax);
        rgba[0] = rgba[1] = rgba[2] = t;
        rgba[3] = 0.1 * t;
        return;
    }
    if (n == 1) {
        rgba[0] = UT_VC_TF(p, 0, r);
        rgba[1] = UT_VC_TF(p, 0, g);
        rgba[2] = UT_VC_TF(p, 0, b);
        rgba[3] = UT_VC_TF(p, 0, a);
        return;
    }
    if (s <= UT_VC_TF(p, 0, s)) {
        i = 0;
        t = 0;
    } else if (s >= UT_VC_TF(p, n - 1, s)) {
        i = n - 2;
        t = 1;
    } else {
        for (i = 0; i + 2 < n && s >= UT_VC_TF(p, i + 1, s); i++)
            ;
        t = UT_VC_TF(p, i + 1, s) > UT_VC_TF(p, i, s)
                ? (s - UT_VC_TF(p, i, s)) / (UT_VC_TF(p, i + 1, s) - UT_VC_TF(p, i, s))
                : 1;
    }
    rgba[0] = UT_VC_TF(p, i, r) + t * (UT_VC_TF(p, i + 1, r) - UT_VC_TF(p, i, r));
    rgba[1] = UT_VC_TF(p, i, g) + t * (UT_VC_TF(p, i + 1, g) - UT_VC_TF(p, i, g));
    rgba[2] = UT_VC_TF(p, i, b) + t * (UT_VC_TF(p, i + 1, b) - UT_VC_TF(p, i, b));
    rgba[3] = UT_VC_TF(p, i, a) + t * (UT_VC_TF(p, i + 1, a) - UT_VC_TF(p, i, a));
}

/* The opacity a of one finest voxel's length over a step of `step` of them. */
UT_INL double ut__vc_correct(double a, double step)
{
    return 1 - pow(1 - (a < 1 ? a : 1), step);
}

/* Levoy's gradient-magnitude modulation: the factor on the opacity for |g| d0 = gm. */
UT_INL double ut__vc_gradop(double gm, double vmin, double vmax)
{
    double full = (vmax - vmin) / 8;
    return full > 0 && gm < full ? gm / full : 1;
}

/* The index-space gradient g taken to world space by the transpose of the world-to-index
 * matrix, whose first three rows are m (row-major, 4 a row). */
UT_INL ut__d3 ut__vc_world_grad(const double m[12], const double g[3])
{
    return ut__v3(m[0] * g[0] + m[4] * g[1] + m[8] * g[2],
                  m[1] * g[0] + m[5] * g[1] + m[9] * g[2],
                  m[2] * g[0] + m[6] * g[1] + m[10] * g[2]);
}

/* One light's terms of the two-sided shading: |N.L| lc into *dif and |N.H|^shine lc into
 * *spec (H the unit halfway vector of the unit L and vdir). */
UT_INL void ut__vc_light_terms(ut__d3 n, ut__d3 L, ut__d3 h, double lc, double ks,
                               double shine, double *dif, double *spec)
{
    *dif += lc * fabs(ut__v3_dot(n, L));
    if (ks > 0)
        *spec += lc * pow(fabs(ut__v3_dot(n, h)), shine);
}

/* The lit colour: c (ka Ia + kd dif) + ks spec. */
UT_INL double ut__vc_shade(double c, double ka, double ambient, double kd, double dif,
                           double ks, double spec)
{
    return c * (ka * ambient + kd * dif) + ks * spec;
}

/* The slab [0, top] of one axis for the ray o + t dir narrowed into [*lo, *hi]; false when
 * the ray runs parallel to the slab outside it. */
UT_INL bool ut__vc_slab(double o, double dir, double top, double *lo, double *hi)
{
    double a, b;
    if (dir == 0)
        return !(o < 0 || o > top);
    a = (0 - o) / dir;
    b = (top - o) / dir;
    if (a > b) {
        double t = a;
        a = b;
        b = t;
    }
    *lo = a > *lo ? a : *lo;
    *hi = b < *hi ? b : *hi;
    return true;
}

/* Samples in [t0, t1] at the midpoints t0 + (k + 1/2) dt. */
UT_INL long ut__vc_steps(double t0, double t1, double dt)
{
    return (long)floor((t1 - t0) / dt + 0.5);
}

/* The ray parameter where the index-space ray o + t dir leaves block c. */
UT_INL double ut__vc_block_exit(const double o[3], const double dir[3], const int c[3])
{
    double t = HUGE_VAL;
    int k;
    for (k = 0; k < 3; k++) {
        double s;
        if (dir[k] > 0)
            s = ((c[k] + 1) * (double)UT_VC_BLOCK - o[k]) / dir[k];
        else if (dir[k] < 0)
            s = (c[k] * (double)UT_VC_BLOCK - o[k]) / dir[k];
        else
            continue;
        t = s < t ? s : t;
    }
    return t;
}

/* The first sample index past a block left at te, for sample k of nk (at least k + 1). */
UT_INL long ut__vc_skip_to(double te, double t0, double dt, long k, long nk)
{
    long kn = (long)ceil((te - t0) / dt - 0.5);
    kn = kn > k + 1 ? kn : k + 1;
    return kn < nk ? kn : nk;
}

#endif
#endif
