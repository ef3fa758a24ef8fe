/* src/volume/mc_interior.c: which corners of a cell the trilinear interpolant joins inside
 * the cell, the interior test of Marching Cubes 33 (Chernyaev 1995), in closed form.
 *
 * Take the set U = {g > 0} in the unit cell, g trilinear, and cut it by the planes z = t.
 * A slice is bilinear in (x, y), and each component of U in a slice holds one of the
 * slice's corners (a bilinear function is linear along the square's sides and has no
 * interior maximum), that is a point of one of the four z edges of the cell.  Along a z
 * edge g is linear, so the edge's part in U is one interval: one node per z edge.  Two
 * nodes are joined when some slice holds both in one component: two z edges on a common
 * face when their intervals meet (the segment between them is in U); two diagonal ones
 * when, at some t where both are positive and the other two are not, the slice's saddle
 * is above zero, i.e. q(t) = g_i g_j - g_k g_l > 0, a quadratic whose largest value on the
 * interval is at an end or at its vertex.  The components of U are the components of this
 * graph of four nodes (a path in U meets slice components that share z edges), so the test
 * is exact: no sampling and no tolerance beyond the sign of q. */
#include "volume.h"
#include <math.h>
#include <float.h>

/* {t in [0, 1] : a + t (b - a) > 0} as [lo, hi] (ends open where g is 0); empty: lo > hi */
static void positive(double a, double b, double *lo, double *hi)
{
    *lo = 1;
    *hi = 0;
    if (a > 0 && b > 0) {
        *lo = 0;
        *hi = 1;
    } else if (a > 0) {
        *lo = 0;
        *hi = a / (a - b);
    } else if (b > 0) {
        *lo = a / (a - b);
        *hi = 1;
    }
}

/* Whether z edges i and j (diagonal; k and l the other two) meet in a slice where k and l
 * are not positive: the largest q(t) on that t interval is above zero. */
static bool diagonal(const double g0[4], const double g1[4], const double lo[4],
                     const double hi[4], int i, int j, int k, int l)
{
    double d[4], a = lo[i] > lo[j] ? lo[i] : lo[j], b = hi[i] < hi[j] ? hi[i] : hi[j];
    double al, be, ga, t, q;
    int n, o[2];
    o[0] = k;
    o[1] = l;
    for (n = 0; n < 2; n++) {          /* the closed complement of the other's interval */
        int e = o[n];
        if (lo[e] > hi[e])
            continue;
        if (lo[e] <= 0 && hi[e] >= 1)
            return false;
        if (lo[e] <= 0)
            a = a > hi[e] ? a : hi[e];
        else
            b = b < lo[e] ? b : lo[e];
    }
    if (a > b)
        return false;
    for (n = 0; n < 4; n++)
        d[n] = g1[n] - g0[n];
    al = d[i] * d[j] - d[k] * d[l];
    be = g0[i] * d[j] + g0[j] * d[i] - g0[k] * d[l] - g0[l] * d[k];
    ga = g0[i] * g0[j] - g0[k] * g0[l];
    q = (al * a + be) * a + ga;
    t = (al * b + be) * b + ga;
    q = q > t ? q : t;
    if (al < 0) {
        t = -be / (2 * al);
        if (t > a && t < b) {
            t = (al * t + be) * t + ga;
            q = q > t ? q : t;
        }
    }
    return q > 0;
}

void ut__mc_interior(const double f[8], bool above, signed char comp[8])
{
    double g0[4], g1[4], lo[4], hi[4], big = 0, tiny;
    int p[4], e, c;
    for (c = 0; c < 8; c++)
        big = fabs(f[c]) > big ? fabs(f[c]) : big;
    /* a sample at the isovalue counts as below (v > iso is above): nudged down a little */
    tiny = big > 0 ? big * DBL_EPSILON : DBL_MIN;
    for (e = 0; e < 4; e++) {
        double a = f[e] != 0 ? f[e] : -tiny, b = f[e + 4] != 0 ? f[e + 4] : -tiny;
        g0[e] = above ? a : -a;
        g1[e] = above ? b : -b;
        positive(g0[e], g1[e], &lo[e], &hi[e]);
        p[e] = e;
    }
    /* z edges 0 (x 0, y 0), 1 (1, 0), 2 (0, 1), 3 (1, 1): sides 01 02 13 23, diagonals */
    for (e = 0; e < 4; e++) {
        int i = e < 2 ? 0 : e == 2 ? 1 : 2, j = e == 0 ? 1 : e == 1 ? 2 : 3;
        double a = lo[i] > lo[j] ? lo[i] : lo[j], b = hi[i] < hi[j] ? hi[i] : hi[j];
        if (lo[i] <= hi[i] && lo[j] <= hi[j] && a < b)
            ut__uf_join(p, i, j);
    }
    if (diagonal(g0, g1, lo, hi, 0, 3, 1, 2))
        ut__uf_join(p, 0, 3);
    if (diagonal(g0, g1, lo, hi, 1, 2, 0, 3))
        ut__uf_join(p, 1, 2);
    for (c = 0; c < 8; c++)
        comp[c] = (signed char)((c < 4 ? g0[c & 3] : g1[c & 3]) > 0 ? ut__uf_root(p, c & 3)
                                                                     : -1);
}
