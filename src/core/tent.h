/* src/core/tent.h: the weights of the resolve filters over a pixel's own samples, one copy
 * for the C paths and the kernels (C99 and OpenCL C 1.2, src/core/clc.h).  Under --ss n the
 * sample i of n across a pixel (at (i + 0.5) / n, DESIGN "Coordinates") weighs
 * ut__tent_w(f, n, i) along x and again along y, and the pixel is
 * sum w_x w_y c / (sum w)^2: box 1; tent3 and tent5 the discrete tent min(i + 1, n - i),
 * (1 2 1) at n = 3, except tent5 at n = 5, the course's (1 2 4 2 1).  The weights are small
 * integers (at most 8 at n = 16, (sum w)^2 <= 5184), so every product and sum is exact. */
#ifndef UT_SRC_CORE_TENT_H
#define UT_SRC_CORE_TENT_H
#include "clc.h"

/* f: the value of image_impl.h's ut__filter; the whole-pixel blurs weigh samples as box */
#define UT__TENT_BOX 0
#define UT__TENT_3 1
#define UT__TENT_5 2

UT_INL int ut__tent_w(int f, int n, int i)
{
    int t = i + 1 < n - i ? i + 1 : n - i;
    if (f != UT__TENT_3 && f != UT__TENT_5)
        return 1;
    if (f == UT__TENT_5 && n == 5 && i == 2)
        return 4;
    return t;
}

/* the sum of ut__tent_w over a pixel's n samples along one axis */
UT_INL int ut__tent_sum(int f, int n)
{
    int i, s = 0;
    for (i = 0; i < n; i++)
        s += ut__tent_w(f, n, i);
    return s;
}
#endif
