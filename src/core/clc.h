/* src/core/clc.h: the prelude of the headers that the C library and the OpenCL kernels share
 * (each of them compiles as C99 and as OpenCL C 1.2; tools/embed.sh inlines them into the
 * kernel sources).  It gives both sides the same vocabulary: fixed-width integer types, the
 * address space of kernel buffers (UT_G: __global in a kernel, nothing in C) and of tables
 * (UT_K), inline functions, no contraction of a * b + c into a fused multiply-add (so both
 * sides round each operation as written), a double 3-vector with its operations in one
 * fixed order of evaluation, and exact 64 x 64 -> 128-bit integer helpers.  What the two
 * sides compute from these is the same to the bit.  Never installed. */
#ifndef UT_SRC_CORE_CLC_H
#define UT_SRC_CORE_CLC_H

/* UT__CL: compiled as OpenCL C (the compiler's macro, or the device's) */
#if defined(__OPENCL_C_VERSION__) || defined(__OPENCL_VERSION__)
#define UT__CL 1
#endif

#ifdef UT__CL
#pragma OPENCL FP_CONTRACT OFF
#ifdef cl_khr_fp64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define UT_HAVE_F64 1
#endif
typedef char ut_i8;
typedef uchar ut_u8;
typedef short ut_i16;
typedef ushort ut_u16;
typedef int ut_i32;
typedef uint ut_u32;
typedef long ut_i64;
typedef ulong ut_u64;
#define UT_G __global
#define UT_K __constant
#define UT_INL static inline
/* a hot leaf forced inline there too (PoCL's clang otherwise keeps the triangle test and
 * the ray setup calls in the ray kernel) */
#define UT_INL_HOT static inline __attribute__((always_inline))
#define UT_INL_COLD static inline
#else
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include "utah/core.h"
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif
#define UT_HAVE_F64 1
typedef int8_t ut_i8;
typedef uint8_t ut_u8;
typedef int16_t ut_i16;
typedef uint16_t ut_u16;
typedef int32_t ut_i32;
typedef uint32_t ut_u32;
typedef int64_t ut_i64;
typedef uint64_t ut_u64;
#define UT_G
#define UT_K static const
#define UT_INL static inline
/* in C with GNU attributes: a hot leaf forced inline, a rarely taken one kept out of line */
#if defined(__GNUC__)
#define UT_INL_HOT static inline __attribute__((always_inline))
#define UT_INL_COLD static __attribute__((noinline, cold, unused))
#else
#define UT_INL_HOT static inline
#define UT_INL_COLD static inline
#endif
#endif

/* ---- double 3-vectors: double3 in a kernel, ut_vec3d in C ---- */
#ifdef UT_HAVE_F64
#ifdef UT__CL
typedef double3 ut__d3;
UT_INL ut__d3 ut__v3(double x, double y, double z) { return (double3)(x, y, z); }
UT_INL ut__d3 ut__v3_add(ut__d3 a, ut__d3 b) { return a + b; }
UT_INL ut__d3 ut__v3_sub(ut__d3 a, ut__d3 b) { return a - b; }
UT_INL ut__d3 ut__v3_scale(ut__d3 a, double s) { return a * s; }
/* component k (0 x, 1 y, 2 z) */
UT_INL double ut__v3_comp(ut__d3 a, int k) { return k == 0 ? a.x : k == 1 ? a.y : a.z; }
#else
typedef ut_vec3d ut__d3;
UT_INL ut__d3 ut__v3(double x, double y, double z)
{
    ut__d3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}
UT_INL ut__d3 ut__v3_add(ut__d3 a, ut__d3 b) { return ut__v3(a.x + b.x, a.y + b.y, a.z + b.z); }
UT_INL ut__d3 ut__v3_sub(ut__d3 a, ut__d3 b) { return ut__v3(a.x - b.x, a.y - b.y, a.z - b.z); }
UT_INL ut__d3 ut__v3_scale(ut__d3 a, double s) { return ut__v3(a.x * s, a.y * s, a.z * s); }
UT_INL double ut__v3_comp(ut__d3 a, int k) { return (&a.x)[k]; }
#endif
/* x x' + y y' + z z', summed left to right (never the builtin dot(), which may fuse) */
UT_INL double ut__v3_dot(ut__d3 a, ut__d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
UT_INL ut__d3 ut__v3_cross(ut__d3 a, ut__d3 b)
{
    return ut__v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
UT_INL double ut__v3_length(ut__d3 a) { return sqrt(ut__v3_dot(a, a)); }
UT_INL bool ut__v3_zero(ut__d3 a) { return a.x == 0 && a.y == 0 && a.z == 0; }
/* a / |a| as a * (1 / |a|), or 0 for a zero, infinite or NaN vector */
UT_INL ut__d3 ut__v3_normalize(ut__d3 a)
{
    double l = sqrt(ut__v3_dot(a, a));
    if (!(l > 0) || !isfinite(l))
        return ut__v3(0, 0, 0);
    return ut__v3_scale(a, 1.0 / l);
}
/* three doubles from memory */
UT_INL ut__d3 ut__v3_load(UT_G const double *p) { return ut__v3(p[0], p[1], p[2]); }
#endif

/* ---- exact integers ---- */

/* floor(a / b) for b > 0 */
UT_INL ut_i64 ut__floor_div(ut_i64 a, ut_i64 b)
{
    ut_i64 q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* A signed 128-bit integer in two's complement as two words. */
typedef struct ut__i128 { ut_u64 hi, lo; } ut__i128;

UT_INL ut__i128 ut__add128(ut__i128 a, ut__i128 b)
{
    ut__i128 r;
    r.lo = a.lo + b.lo;
    r.hi = a.hi + b.hi + (r.lo < a.lo ? 1u : 0u);
    return r;
}

UT_INL ut__i128 ut__neg128(ut__i128 a)
{
    ut__i128 r;
    r.lo = ~a.lo + 1;
    r.hi = ~a.hi + (r.lo == 0 ? 1u : 0u);
    return r;
}

UT_INL ut__i128 ut__shl128(ut__i128 a, int n)     /* 0 < n < 64 */
{
    ut__i128 r;
    r.hi = (a.hi << n) | (a.lo >> (64 - n));
    r.lo = a.lo << n;
    return r;
}

/* The exact product a b: the low word is the wrapped product; the high word is the
 * device's mul_hi in a kernel, and in C the four 32-bit partial products. */
UT_INL ut__i128 ut__mul128(ut_i64 a, ut_i64 b)
{
    ut__i128 r;
#ifdef UT__CL
    r.lo = (ulong)a * (ulong)b;
    r.hi = (ulong)mul_hi(a, b);
#else
    bool neg = (a < 0) != (b < 0);
    uint64_t ua = a < 0 ? 0 - (uint64_t)a : (uint64_t)a;
    uint64_t ub = b < 0 ? 0 - (uint64_t)b : (uint64_t)b;
    uint64_t a0 = ua & 0xffffffffu, a1 = ua >> 32, b0 = ub & 0xffffffffu, b1 = ub >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    r.lo = (mid << 32) | (p00 & 0xffffffffu);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    if (neg)
        r = ut__neg128(r);
#endif
    return r;
}

/* leading zero bits of v > 0 */
UT_INL int ut__clz64(ut_u64 v)
{
#ifdef UT__CL
    return (int)clz(v);
#elif defined(__GNUC__)
    return __builtin_clzll((unsigned long long)v);
#else
    int n = 0;
    while (!(v >> 63)) {
        v <<= 1;
        n++;
    }
    return n;
#endif
}

/* (u1 2^64 + u0) / v for u1 < v: the quotient, *rem the remainder.  Knuth's algorithm D in
 * 32-bit digits (Hacker's Delight, divlu). */
UT_INL ut_u64 ut__divlu(ut_u64 u1, ut_u64 u0, ut_u64 v, ut_u64 *rem)
{
    const ut_u64 b = (ut_u64)1 << 32;
    ut_u64 un1, un0, vn1, vn0, q1, q0, un32, un21, un10, rhat;
    int s = ut__clz64(v);
    v <<= s;
    vn1 = v >> 32;
    vn0 = v & 0xffffffffu;
    un32 = s ? (u1 << s) | (u0 >> (64 - s)) : u1;
    un10 = u0 << s;
    un1 = un10 >> 32;
    un0 = un10 & 0xffffffffu;
    q1 = un32 / vn1;
    rhat = un32 - q1 * vn1;
    while (q1 >= b || q1 * vn0 > b * rhat + un1) {
        q1 -= 1;
        rhat += vn1;
        if (rhat >= b)
            break;
    }
    un21 = un32 * b + un1 - q1 * v;
    q0 = un21 / vn1;
    rhat = un21 - q0 * vn1;
    while (q0 >= b || q0 * vn0 > b * rhat + un0) {
        q0 -= 1;
        rhat += vn1;
        if (rhat >= b)
            break;
    }
    *rem = (un21 * b + un0 - q0 * v) >> s;
    return q1 * b + q0;
}

/* round(n / d), ties up, for d > 0, saturated to +-lim (lim > 0): the exact quotient in
 * every build (the compiler's __int128 in C where it has one, else divlu). */
UT_INL ut_i64 ut__div128_round(ut__i128 n, ut_i64 d, ut_i64 lim)
{
    ut__i128 h;
    h.hi = 0;
    h.lo = (ut_u64)(d / 2);
    n = ut__add128(n, h);
#if !defined(UT__CL) && defined(__SIZEOF_INT128__) && !defined(UT_NO_INT128)
    {
        __extension__ typedef __int128 native128;
        native128 v = (native128)(((native128)(int64_t)n.hi * 65536 * 65536 * 65536 * 65536) +
                                  (native128)n.lo);
        native128 q = v / d;
        if (v % d != 0 && v < 0)
            q -= 1;
        return q >= lim ? lim : q <= -lim ? -lim : (ut_i64)q;
    }
#else
    {
        ut_u64 q, r = 0;
        bool neg = (n.hi >> 63) != 0;
        if (neg)
            n = ut__neg128(n);
        if (n.hi >= (ut_u64)d)
            return neg ? -lim : lim;
        q = ut__divlu(n.hi, n.lo, (ut_u64)d, &r);
        if (q >= (ut_u64)lim)
            return neg ? -lim : lim;
        if (neg)                          /* floor of a negative quotient */
            return -(ut_i64)q - (r != 0 ? 1 : 0);
        return (ut_i64)q;
    }
#endif
}
#endif
