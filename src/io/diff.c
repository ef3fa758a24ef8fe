/* src/io/diff.c: image difference, the metric behind `utah diff` and the image tests.
 * Both images are read as linear floats (ut_image_get: 8-bit v -> v / 255), so errors are in
 * [0, 1] units whatever the formats.  Per channel: rmse = sqrt(mean d^2), max_abs = max |d|;
 * over the compared channels together: rmse_all = sqrt(sum d^2 / (pixels * channels)),
 * psnr = 20 log10(1 / rmse_all) (INFINITY when 0).  A NaN against a number counts as an
 * infinite difference (two NaNs as equal), so a NaN can never pass a tolerance.
 * Sums are in double: for 2^32 pixels the relative rounding error stays below 2^-20. */
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>

static double chan_diff(float a, float b)
{
    bool na = a != a, nb = b != b;
    if (na || nb)
        return na && nb ? 0.0 : INFINITY;
    return fabs((double)a - (double)b);
}

ut_status ut_image_diff(const ut_image *a, const ut_image *b, ut_diff *out)
{
    double sse[4] = {0, 0, 0, 0}, max_abs[4] = {0, 0, 0, 0}, sum = 0, worst = -1;
    float *ra, *rb;
    size_t npx, differing = 0;
    int nch, x, y, c, wx = 0, wy = 0;
    if (!a)
        return UT_ERR_ARG;
    if (!b || !out)
        return ut__fail(a->ctx, UT_ERR_ARG, "ut_image_diff: %s is NULL", !b ? "b" : "out");
    if (a->width != b->width || a->height != b->height)
        return ut__fail(a->ctx, UT_ERR_ARG, "ut_image_diff: sizes differ: %d x %d against "
                        "%d x %d", a->width, a->height, b->width, b->height);
    nch = ut__image_has_alpha(a->format) && ut__image_has_alpha(b->format) ? 4 : 3;
    ra = ut__alloc(a->ctx, (size_t)a->width * 16);
    rb = ut__alloc(a->ctx, (size_t)a->width * 16);
    if (!ra || !rb) {
        ut__free(a->ctx, ra);
        ut__free(a->ctx, rb);
        return ut__nomem(a->ctx, "image diff rows");
    }
    for (y = 0; y < a->height; y++) {
        ut__image_row_rgba(a, y, ra);
        ut__image_row_rgba(b, y, rb);
        for (x = 0; x < a->width; x++) {
            double px_max = 0;
            bool differs = false;
            for (c = 0; c < nch; c++) {
                double d = chan_diff(ra[4 * x + c], rb[4 * x + c]);
                sse[c] += d * d;
                if (d > max_abs[c])
                    max_abs[c] = d;
                if (d > px_max)
                    px_max = d;
                if (d > 1.0 / 510.0)            /* half an 8-bit step */
                    differs = true;
            }
            differing += differs;
            if (px_max > worst) {               /* strict: the first such pixel wins */
                worst = px_max;
                wx = x;
                wy = y;
            }
        }
    }
    ut__free(a->ctx, ra);
    ut__free(a->ctx, rb);

    memset(out, 0, sizeof *out);
    npx = (size_t)a->width * (size_t)a->height;
    for (c = 0; c < nch; c++) {
        out->rmse[c] = sqrt(sse[c] / (double)npx);
        out->max_abs[c] = max_abs[c];
        sum += sse[c];
        if (max_abs[c] > out->max_abs_all)
            out->max_abs_all = max_abs[c];
    }
    out->rmse_all = sqrt(sum / ((double)npx * nch));
    out->psnr = out->rmse_all > 0 ? 20.0 * log10(1.0 / out->rmse_all) : INFINITY;
    out->channels = nch;
    out->pixels_differing = differing;
    out->worst_x = wx;
    out->worst_y = wy;
    return UT_OK;
}
