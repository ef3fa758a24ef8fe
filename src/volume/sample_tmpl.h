/* src/volume/sample_tmpl.h: the reconstruction filters for one voxel type (sample.c
 * includes it once per type with UT_T the C type and UT_NAME(x) the names; they are
 * undefined after).  Index space and border rule as sample.c states them. */
static double UT_NAME(at)(const ut__volume *v, long i, long j, long k)
{
    return (double)((const UT_T *)v->data)[clampi(i, v->n[0]) +
                                           (size_t)v->n[0] * (clampi(j, v->n[1]) +
                                                              (size_t)v->n[1] *
                                                                  clampi(k, v->n[2]))];
}

static double UT_NAME(sample)(const ut__volume *v, ut_volume_interp f, double x, double y,
                              double z)
{
    double fx, fy, fz;
    long i, j, k;
    if (f == UT_INTERP_NEAREST)
        return UT_NAME(at)(v, (long)floor(x + 0.5), (long)floor(y + 0.5), (long)floor(z + 0.5));
    i = (long)floor(x);
    j = (long)floor(y);
    k = (long)floor(z);
    fx = x - i;
    fy = y - j;
    fz = z - k;
    if (f == UT_INTERP_TRICUBIC) {
        double wx[4], wy[4], wz[4], c[64];
        int n;
        ut__vc_bspline(fx, wx);
        ut__vc_bspline(fy, wy);
        ut__vc_bspline(fz, wz);
        for (n = 0; n < 64; n++)
            c[n] = UT_NAME(at)(v, i - 1 + (n & 3), j - 1 + (n >> 2 & 3), k - 1 + (n >> 4));
        return ut__vc_cubic64(c, wx, wy, wz);
    }
    if (i >= 0 && j >= 0 && k >= 0 && i + 1 < v->n[0] && j + 1 < v->n[1] && k + 1 < v->n[2]) {
        /* inside: the 8 voxels by offsets from the first (no clamping) */
        size_t sx = 1, sy = (size_t)v->n[0], sz = sy * (size_t)v->n[1];
        const UT_T *p = (const UT_T *)v->data + (size_t)i + sy * (size_t)j + sz * (size_t)k;
        double c[8];
        c[0] = p[0];
        c[1] = p[sx];
        c[2] = p[sy];
        c[3] = p[sy + sx];
        c[4] = p[sz];
        c[5] = p[sz + sx];
        c[6] = p[sz + sy];
        c[7] = p[sz + sy + sx];
        return ut__vc_lerp8_in(c, fx, fy, fz);
    }
    {
        double c[8];
        int n;
        for (n = 0; n < 8; n++)
            c[n] = UT_NAME(at)(v, i + (n & 1), j + (n >> 1 & 1), k + (n >> 2));
        return ut__vc_lerp8_edge(c, fx, fy, fz);
    }
}
