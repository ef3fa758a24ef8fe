/* kernels/light.cl: src/render/light.c's ut__light_eval for both kernel programs (the
 * Z-buffer kernels' phong shading and the ray tracer's local light); tools/embed.sh puts
 * it in front of kernels/zbuf.cl and kernels/ray.cl.  Double precision, the C operand
 * order, FP_CONTRACT off; compiled only where the device has doubles (the fixed-point
 * Z-buffer kernels need none).  Lights are LIGHT_FIELDS doubles at the
 * front of the caller's light record: kind (0 point, 1 directional), position xyz,
 * direction xyz, colour rgb, c1 c2 c3; materials start ka kd ks shine. */
#pragma OPENCL FP_CONTRACT OFF
#define LIGHTING_PHONG 1
#define LIGHTING_HW2 2
#define LIGHTING_PHONG_REFLECT 3

#ifdef cl_khr_fp64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

static double ldot(double3 a, double3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

/* light.c's unit(): a / |a|, 0 for a zero or non-finite vector */
static double3 lunit(double3 a)
{
    double l2 = a.x * a.x + a.y * a.y + a.z * a.z, s;
    if (!(l2 > 0) || !(l2 < HUGE_VAL))
        return (double3)(0, 0, 0);
    s = 1.0 / sqrt(l2);
    return a * s;
}

/* x^n = exp(n log x) for 0 < x < inf, in a few dozen operations: PoCL's pow is general and
 * took a fifth of the SPD teapot's ray kernel (a Shine of 4.81884).  log x from
 * x = m 2^e, m in [sqrt(1/2), sqrt(2)): 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.172, by
 * its series to s^21 (the next term is under 2^-60 of the sum), plus e ln 2 (ln 2 in two
 * parts, Cody & Waite); exp y as 2^k exp(r), r = y - k ln 2, |r| <= ln 2 / 2, by Taylor to
 * r^14 (the next term under 2^-59).  Relative error a few ulps times (1 + |n log x|):
 * about 1e-15 for specular bases and exponents, where the C path's pow() is within an
 * ulp (results in the subnormal range keep only their absolute error, as pow's do); the
 * images are compared within 1/255 and are measured equal. */
static double pow_pos(double x, double n)
{
    const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
    long bits = as_long(x);
    int e = (int)((bits >> 52) & 0x7ff) - 1022, k;    /* x = m 2^e, m in [1/2, 1): frexp */
    double m = as_double((bits & 0x800fffffffffffffL) | 0x3fe0000000000000L), s, s2, l, y, r,
           p;
    if (e == -1022)                       /* subnormal x (frexp's bits are not these) */
        return pow(x, n);
    if (m < M_SQRT1_2) {
        m *= 2;
        e--;
    }
    s = (m - 1) / (m + 1);
    s2 = s * s;
    p = 1.0 / 21;
    p = p * s2 + 1.0 / 19;
    p = p * s2 + 1.0 / 17;
    p = p * s2 + 1.0 / 15;
    p = p * s2 + 1.0 / 13;
    p = p * s2 + 1.0 / 11;
    p = p * s2 + 1.0 / 9;
    p = p * s2 + 1.0 / 7;
    p = p * s2 + 1.0 / 5;
    p = p * s2 + 1.0 / 3;
    l = 2 * s * (p * s2 + 1);             /* log m */
    y = n * (e * ln2_hi + (e * ln2_lo + l));
    if (!(y > -746))
        return 0;
    if (y > 709.782712893384)             /* log(DBL_MAX) */
        return HUGE_VAL;
    k = (int)floor(y * M_LOG2E + 0.5);    /* any integer near y / ln 2 will do */
    r = (y - k * ln2_hi) - k * ln2_lo;
    p = 1.0 / 87178291200.0;              /* 1/14! */
    p = p * r + 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1;
    p = p * r + 1;                        /* exp r */
    if (k > -1022 && k < 1023)            /* 2^k from its bits: ldexp */
        return p * as_double((long)(k + 1023) << 52);
    return ldexp(p, k);
}

/* x^n for the specular term: by squaring when n is a whole number, else pow_pos (x > 0
 * finite) or pow.  Squaring rounds at each of its log2(n) + popcount(n) products: a
 * relative error of about n 2^-53, far below the float output.  src/render/light.c has the
 * same function for whole n (with pow otherwise), so both engines round alike there. */
static double spow(double x, double n)
{
    if (n == floor(n) && n >= 0 && n < 65536) {
        uint e = (uint)n;
        double r = 1;
        while (e) {
            if (e & 1)
                r *= x;
            x *= x;
            e >>= 1;
        }
        return r;
    }
    if (x > 0 && x < HUGE_VAL && n == n && fabs(n) < 65536)
        return pow_pos(x, n);
    return pow(x, n);
}

/* The ambient start of ut__light_eval into rgb: 0.2 C (hw2), else Ia ka C. */
static void light_ambient(int model, double ambient, __global const double *m, double3 C,
                          double rgb[3])
{
    if (model == LIGHTING_HW2) {
        rgb[0] = 0.2 * C.x; rgb[1] = 0.2 * C.y; rgb[2] = 0.2 * C.z;
    } else {
        rgb[0] = ambient * m[0] * C.x;
        rgb[1] = ambient * m[0] * C.y;
        rgb[2] = ambient * m[0] * C.z;
    }
}

/* One light's term of ut__light_eval added to rgb: P the point, N the unit normal facing
 * the viewer, V the unit vector to the eye, C the object colour (float values). */
static void light_term(__global const double *l, __global const double *m, int model,
                       double3 C, double3 P, double3 N, double3 V, double rgb[3])
{
    double3 L;
    double att = 1, ndl, spec = 0, ir = l[7], ig = l[8], ib = l[9];
    double ks = m[2], shine = m[3];
    float kd = (float)m[1];
    if (l[0] != 0) {                        /* directional */
        L = lunit((double3)(-l[4], -l[5], -l[6]));
    } else {
        double3 toL = (double3)(l[1] - P.x, l[2] - P.y, l[3] - P.z);
        double d = sqrt(ldot(toL, toL));
        L = lunit(toL);
        if (l[10] > 0 || l[11] > 0 || l[12] > 0) {
            double den = l[10] + l[11] * d + l[12] * d * d;
            att = den > 1 ? 1 / den : 1;
        }
    }
    ndl = ldot(N, L);
    if (!(ndl > 0))
        return;
    if (model == LIGHTING_HW2) {
        double mx = fmax(ir, fmax(ig, ib));
        double3 R = (double3)(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
        double rv = ldot(R, V);
        if (mx > 0) { ir /= mx; ig /= mx; ib /= mx; }
        spec = rv > 0 ? 0.2 * spow(rv, shine) : 0;
        rgb[0] += att * (0.6 * C.x * ir * ndl + spec * ir);
        rgb[1] += att * (0.6 * C.y * ig * ndl + spec * ig);
        rgb[2] += att * (0.6 * C.z * ib * ndl + spec * ib);
        return;
    }
    if (ks > 0 && model == LIGHTING_PHONG_REFLECT) {
        double3 R = (double3)(2 * ndl * N.x - L.x, 2 * ndl * N.y - L.y, 2 * ndl * N.z - L.z);
        double rv = ldot(R, V);
        spec = rv > 0 ? ks * spow(rv, shine) : 0;
    } else if (ks > 0) {
        double3 hv = lunit((double3)(L.x + V.x, L.y + V.y, L.z + V.z));
        double ndh = ldot(N, hv);
        spec = ndh > 0 ? ks * spow(ndh, shine) : 0;
    }
    /* m->kd * C.x is a float product in light.c */
    rgb[0] += att * ir * ((double)(kd * (float)C.x) * ndl + spec);
    rgb[1] += att * ig * ((double)(kd * (float)C.y) * ndl + spec);
    rgb[2] += att * ib * ((double)(kd * (float)C.z) * ndl + spec);
}
#endif
