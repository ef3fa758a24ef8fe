/* src/raster/lines.c: lines of one output pixel's width into a band's samples, depth-tested
 * ("<=") for hidden lines, and the sample rows a line can touch (for its bins). */
#include "rast_impl.h"

/* A line of one output pixel's width (ss samples) by a DDA over sample centres along its
 * major axis.  Endpoints are ordered along that axis first, so a segment drawn from either
 * end covers the same samples; the interval is half-open [start, end), so segments meeting
 * at a vertex do not both draw it. */
void ut__rast_draw_line(const ut__rast_job *j, const ut__rline *l, int W, int row0, int row1,
                        float *col, float *dep, ut__raster_counts *c)
{
    const ut__raster_desc *d = j->d;
    float S = (float)d->ss;
    float x0 = l->x[0] * S, y0 = l->y[0] * S, z0 = l->z[0];
    float x1 = l->x[1] * S, y1 = l->y[1] * S, z1 = l->z[1];
    int H = d->h * d->ss, half = d->ss / 2, i, k;
    bool xmajor;
    if (!isfinite(x0) || !isfinite(y0) || !isfinite(x1) || !isfinite(y1))
        return;
    xmajor = fabsf(x1 - x0) >= fabsf(y1 - y0);
    if ((xmajor && (x1 < x0 || (x1 == x0 && y1 < y0))) || (!xmajor && y1 < y0)) {
        float t;
        t = x0; x0 = x1; x1 = t;
        t = y0; y0 = y1; y1 = t;
        t = z0; z0 = z1; z1 = t;
    }
    {
        float a = xmajor ? x0 : y0, b = xmajor ? x1 : y1;
        float lo = xmajor ? 0 : (float)row0, hi = xmajor ? (float)W : (float)row1;
        int i0, i1;
        if (b - a <= 0 || a >= hi || b <= lo)
            return;
        i0 = (int)ceilf(fmaxf(a - 0.5f, lo - 1));
        i1 = (int)ceilf(fminf(b - 0.5f, hi)) - 1;     /* last centre < b */
        if (i0 < (int)lo) i0 = (int)lo;
        for (i = i0; i <= i1; i++) {
            float cm = i + 0.5f, t = (cm - a) / (b - a), minor, z;
            int m;
            if (t < 0 || t >= 1)
                continue;
            minor = xmajor ? y0 + t * (y1 - y0) : x0 + t * (x1 - x0);
            z = z0 + t * (z1 - z0);
            if (!(minor > -2.0f * S) || !(minor < (xmajor ? (float)H : (float)W) + 2.0f * S))
                continue;
            m = (int)floorf(minor) - half;
            for (k = 0; k < d->ss; k++, m++) {
                int x = xmajor ? i : m, y = xmajor ? m : i;
                size_t o;
                if (x < 0 || x >= W || y < row0 || y >= row1 || y >= H)
                    continue;
                o = (size_t)(y - row0) * (size_t)W + (size_t)x;
                if (d->lines_depth_test) {
                    c->depth_tests++;
                    if (!(z <= dep[o]))
                        continue;
                    c->depth_passes++;
                }
                memcpy(&col[4 * o], l->rgba, 4 * sizeof(float));
                c->line_pixels++;
            }
        }
    }
}

/* Sample rows a line can touch: its y extent widened by its width. */
bool ut__rast_line_rows(const ut__raster_desc *d, const ut__rline *l, int *r0, int *r1)
{
    float S = (float)d->ss;
    float y0 = fminf(l->y[0], l->y[1]) * S - S, y1 = fmaxf(l->y[0], l->y[1]) * S + S;
    float H = (float)(d->h * d->ss);
    if (!(y1 >= 0) || !(y0 < H))
        return false;
    *r0 = y0 <= 0 ? 0 : (int)y0;
    *r1 = y1 >= H ? d->h * d->ss - 1 : (int)y1;
    return true;
}
