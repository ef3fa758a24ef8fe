/* src/core/filter.c: the whole-pixel blurs (blur3, blur5) both the rasterizers and the ray
 * tracer apply after a resolve, and the public filter names' internal values (the weights
 * over a pixel's own samples: src/core/tent.h). */
#include "image_impl.h"

/* The separable pixel-level blur after the resolve, clamped at the borders (image_impl.h). */
ut_status ut__resolve_blur(ut_context *ctx, int w, int h, ut__filter f, float *rgba)
{
    static const float k3[3] = { 1, 2, 1 }, k5[5] = { 1, 2, 4, 2, 1 };
    const float *kw = f == UT__FILTER_BLUR3 ? k3 : k5;
    int r = f == UT__FILTER_BLUR3 ? 1 : 2, pass, x, y, i, c;
    float norm = f == UT__FILTER_BLUR3 ? 4.0f : 10.0f;
    size_t npx = (size_t)w * (size_t)h;
    float *tmp;
    if (!ut__filter_blurs(f) || w < 1 || h < 1)
        return UT_OK;
    if (!(tmp = ut__calloc(ctx, npx, 4 * sizeof(float))))
        return ut__nomem(ctx, "the resolve filter buffer");
    for (pass = 0; pass < 2; pass++) {
        const float *src = pass ? tmp : rgba;
        float *dst = pass ? rgba : tmp;
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++)
                for (c = 0; c < 4; c++) {
                    float acc = 0;
                    for (i = -r; i <= r; i++) {
                        int xx = pass ? x : x + i, yy = pass ? y + i : y;
                        if (xx < 0) xx = 0;
                        if (xx >= w) xx = w - 1;
                        if (yy < 0) yy = 0;
                        if (yy >= h) yy = h - 1;
                        acc += kw[i + r] * src[4 * ((size_t)yy * w + xx) + c];
                    }
                    dst[4 * ((size_t)y * w + x) + c] = acc / norm;
                }
    }
    ut__free(ctx, tmp);
    return UT_OK;
}

ut__filter ut__filter_of(ut_filter f)
{
    switch (f) {
    case UT_FILTER_TENT3: return UT__FILTER_TENT3;
    case UT_FILTER_TENT5: return UT__FILTER_TENT5;
    case UT_FILTER_BLUR3: return UT__FILTER_BLUR3;
    case UT_FILTER_BLUR5: return UT__FILTER_BLUR5;
    default: return UT__FILTER_BOX;
    }
}

bool ut__filter_blurs(ut__filter f)
{
    return f == UT__FILTER_BLUR3 || f == UT__FILTER_BLUR5;
}
