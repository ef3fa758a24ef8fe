/* src/core/image.c: images in memory and the pixel conversions between their formats.
 * DESIGN.md "Coordinates and images": row 0 on top, colour linear in [0, 1], 8-bit values are
 * round(clamp(c) * 255).  Exact: an 8-bit (5-, 6-bit) value survives get -> set unchanged. */
#include "image_impl.h"
#include <stdio.h>
#include <math.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

size_t ut_image_pixel_size(ut_pixel_format fmt)
{
    switch (fmt) {
    case UT_PIXEL_FORMAT_RGBA8: return 4;
    case UT_PIXEL_FORMAT_RGB555: return 2;
    case UT_PIXEL_FORMAT_RGB565: return 2;
    case UT_PIXEL_FORMAT_RGBAF32: return 16;
    case UT_PIXEL_FORMAT_DEPTH32F: return 4;
    case UT_PIXEL_FORMAT_DEFAULT: break;
    }
    return 0;
}

bool ut__image_has_alpha(ut_pixel_format fmt)
{
    return fmt == UT_PIXEL_FORMAT_RGBA8 || fmt == UT_PIXEL_FORMAT_RGBAF32;
}

/* What ut_image_create and ut_image_wrap share: the arguments checked (fn names the call in
 * messages), the default format resolved, and a new image header with no pixels yet. */
static ut_status image_header(ut_context *ctx, const char *fn, int width, int height,
                              ut_pixel_format fmt, ut_image **out)
{
    ut_image *img;
    size_t px;
    if (!out)
        return ctx ? ut__fail(ctx, UT_ERR_ARG, "%s: out is NULL", fn) : UT_ERR_ARG;
    *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    if (fmt == UT_PIXEL_FORMAT_DEFAULT)
        fmt = UT_PIXEL_FORMAT_RGBA8;
    if ((px = ut_image_pixel_size(fmt)) == 0)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: fmt %d is not a pixel format", fn, (int)fmt);
    if (width < 1 || width > 65536)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: width %d outside 1..65536", fn, width);
    if (height < 1 || height > 65536)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: height %d outside 1..65536", fn, height);
    if (!(img = ut__alloc(ctx, sizeof *img)))
        return ut__nomem(ctx, "an image");
    img->ctx = ctx;
    img->width = width;
    img->height = height;
    img->format = fmt;
    img->stride = (size_t)width * px;      /* <= 2^16 * 16: always fits */
    img->data = NULL;
    img->borrowed = false;
    *out = img;
    return UT_OK;
}

ut_status ut_image_create(ut_context *ctx, int width, int height, ut_pixel_format fmt,
                          ut_image **out)
{
    ut_image *img;
    ut_status st;
    if ((st = image_header(ctx, "ut_image_create", width, height, fmt, out)) != UT_OK)
        return st;
    img = *out;
    /* the total may not fit on a 32-bit size_t */
    if ((size_t)height > (size_t)-1 / img->stride) {
        size_t px = ut_image_pixel_size(img->format);
        ut__free(ctx, img);
        *out = NULL;
        return ut__fail(ctx, UT_ERR_NOMEM, "ut_image_create: %d x %d pixels of %zu bytes do "
                        "not fit in memory", width, height, px);
    }
    {
        char what[96];
        snprintf(what, sizeof what, "a %d x %d image of %zu-byte pixels", width, height,
                 ut_image_pixel_size(img->format));
        if ((st = ut__mem_check(ctx, (double)height * (double)img->stride, what)) != UT_OK) {
            ut__free(ctx, img);
            *out = NULL;
            return st;
        }
    }
    img->data = ut__calloc(ctx, (size_t)height, img->stride);
    if (!img->data) {
        size_t bytes = (size_t)height * img->stride;
        ut__free(ctx, img);
        *out = NULL;
        return ut__fail(ctx, UT_ERR_NOMEM, "out of memory allocating a %d x %d image (%zu "
                        "bytes)", width, height, bytes);
    }
    return UT_OK;
}

ut_status ut_image_wrap(ut_context *ctx, int width, int height, ut_pixel_format fmt,
                        void *pixels, size_t stride, ut_image **out)
{
    ut_image *img;
    ut_status st;
    size_t chan;
    if (out)
        *out = NULL;
    if (ctx && !pixels)
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_wrap: pixels is NULL");
    if ((st = image_header(ctx, "ut_image_wrap", width, height, fmt, out)) != UT_OK)
        return st;
    img = *out;
    /* channels: 1 byte (RGBA8), 2 (the packed 16-bit formats), 4 (float formats) */
    chan = img->format == UT_PIXEL_FORMAT_RGBA8 ? 1 : img->stride / (size_t)width == 2 ? 2 : 4;
    if (stride == 0)
        stride = img->stride;
    if (stride < img->stride || stride % chan || (uintptr_t)pixels % chan) {
        size_t row = img->stride;
        ut__free(ctx, img);
        *out = NULL;
        return ut__fail(ctx, UT_ERR_RANGE, "ut_image_wrap: stride %lu (a row is %lu bytes) or "
                        "the pixels' address is not a multiple of the channel size %lu",
                        (unsigned long)stride, (unsigned long)row, (unsigned long)chan);
    }
    img->stride = stride;
    img->data = pixels;
    img->borrowed = true;
    return UT_OK;
}

bool ut__image_contiguous(const ut_image *img)
{
    return img->stride == (size_t)img->width * ut_image_pixel_size(img->format);
}

void ut_image_free(ut_image *img)
{
    if (!img)
        return;
    if (!img->borrowed)
        ut__free(img->ctx, img->data);
    ut__free(img->ctx, img);
}

int ut_image_width(const ut_image *img) { return img ? img->width : 0; }
int ut_image_height(const ut_image *img) { return img ? img->height : 0; }
ut_pixel_format ut_image_format(const ut_image *img)
{
    return img ? img->format : UT_PIXEL_FORMAT_DEFAULT;
}
size_t ut_image_stride(const ut_image *img) { return img ? img->stride : 0; }
void *ut_image_data(ut_image *img) { return img ? img->data : NULL; }
const void *ut_image_cdata(const ut_image *img) { return img ? img->data : NULL; }

/* round(clamp(c) * maxv).  The product is formed in double: a float times maxv < 2^16 is
 * exact there, so floor(p + 0.5) is the correctly rounded value (ties round up). */
static unsigned quantize(float c, unsigned maxv)
{
    if (!(c > 0.0f))                  /* also NaN */
        return 0;
    if (c >= 1.0f)
        return maxv;
    return (unsigned)((double)c * maxv + 0.5);
}

uint8_t  ut__unorm8(float c) { return (uint8_t)quantize(c, 255); }

/* ut__unorm8 over n floats, eight at a time in SSE2 lanes that compute what quantize does:
 * max_ps(c, 0) is 0 for NaN (it returns its second operand then), the clamped value times
 * 255 is exact in double, and truncating c 255 + 0.5 >= 0 is its floor. */
void ut__unorm8_row(const float *src, uint8_t *dst, size_t n)
{
    size_t i = 0;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128d k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    for (; i + 8 <= n; i += 8) {
        __m128 a = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(src + i), zero), one);
        __m128 b = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(src + i + 4), zero), one);
        __m128i a0 = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(a), k255), half));
        __m128i a1 = _mm_cvttpd_epi32(_mm_add_pd(
            _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(a, a)), k255), half));
        __m128i b0 = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(b), k255), half));
        __m128i b1 = _mm_cvttpd_epi32(_mm_add_pd(
            _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(b, b)), k255), half));
        __m128i ia = _mm_unpacklo_epi64(a0, a1), ib = _mm_unpacklo_epi64(b0, b1);
        __m128i p = _mm_packus_epi16(_mm_packs_epi32(ia, ib), _mm_setzero_si128());
        _mm_storel_epi64((__m128i *)(void *)(dst + i), p);
    }
#endif
    for (; i < n; i++)
        dst[i] = (uint8_t)quantize(src[i], 255);
}

/* RGBA8 pixels to RGB8, dst <= src (in place when equal): four pixels a step as three
 * words on a little-endian host (each step loads its 16 bytes before it stores 12, and the
 * stores stay behind the loads), one pixel a step otherwise and for the tail. */
static void rgba8_to_rgb8(const uint8_t *src, uint8_t *dst, size_t n)
{
    size_t x = 0;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    for (; x + 4 <= n; x += 4) {
        uint32_t p[4], w[3];
        memcpy(p, src + 4 * x, 16);
        w[0] = (p[0] & 0xffffffu) | p[1] << 24;
        w[1] = (p[1] >> 8 & 0xffffu) | p[2] << 16;
        w[2] = (p[2] >> 16 & 0xffu) | p[3] << 8;
        memcpy(dst + 3 * x, w, 12);
    }
#endif
    for (; x < n; x++) {
        uint8_t r = src[4 * x], g = src[4 * x + 1], b = src[4 * x + 2];
        dst[3 * x] = r;
        dst[3 * x + 1] = g;
        dst[3 * x + 2] = b;
    }
}

void ut__image_row_rgb8(const ut_image *img, int y, bool srgb, uint8_t *rgb)
{
    if (img->format == UT_PIXEL_FORMAT_RGBA8 && !srgb) {
        rgba8_to_rgb8(img->data + (size_t)y * img->stride, rgb, (size_t)img->width);
        return;
    }
    ut__image_row_u8(img, y, srgb, rgb);
    rgba8_to_rgb8(rgb, rgb, (size_t)img->width);
}

uint16_t ut__unorm16(float c) { return (uint16_t)quantize(c, 65535); }

float ut__srgb_encode(float c)
{
    if (!(c > 0.0f))
        return 0.0f;
    if (c >= 1.0f)
        return 1.0f;
    if (c <= 0.0031308f)
        return 12.92f * c;
    return (float)(1.055 * pow((double)c, 1.0 / 2.4) - 0.055);
}

/* 5- and 6-bit fields widen to 8 bits by replicating their high bits (31 -> 255, 63 -> 255),
 * the mapping hardware DACs use; the 8-bit value is then read as v / 255. */
static float expand5(unsigned c) { return (float)((c << 3) | (c >> 2)) / 255.0f; }
static float expand6(unsigned c) { return (float)((c << 2) | (c >> 4)) / 255.0f; }

static void get_px(const ut_image *img, const unsigned char *p, float rgba[4])
{
    switch (img->format) {
    case UT_PIXEL_FORMAT_RGBA8:
        rgba[0] = p[0] / 255.0f;
        rgba[1] = p[1] / 255.0f;
        rgba[2] = p[2] / 255.0f;
        rgba[3] = p[3] / 255.0f;
        break;
    case UT_PIXEL_FORMAT_RGB555:
    case UT_PIXEL_FORMAT_RGB565: {
        uint16_t v;
        memcpy(&v, p, 2);
        if (img->format == UT_PIXEL_FORMAT_RGB555) {
            rgba[0] = expand5((v >> 10) & 31);
            rgba[1] = expand5((v >> 5) & 31);
        } else {
            rgba[0] = expand5((v >> 11) & 31);
            rgba[1] = expand6((v >> 5) & 63);
        }
        rgba[2] = expand5(v & 31);
        rgba[3] = 1.0f;
        break;
    }
    case UT_PIXEL_FORMAT_RGBAF32:
        memcpy(rgba, p, 16);
        break;
    case UT_PIXEL_FORMAT_DEPTH32F:
        memcpy(&rgba[0], p, 4);
        rgba[1] = rgba[2] = rgba[0];
        rgba[3] = 1.0f;
        break;
    case UT_PIXEL_FORMAT_DEFAULT:
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
        break;
    }
}

/* Float formats keep values outside [0, 1] (HDR, depth) but not NaN, which stores as 0. */
static float finite_or_zero(float c) { return c != c ? 0.0f : c; }

static void set_px(const ut_image *img, unsigned char *p, const float rgba[4])
{
    switch (img->format) {
    case UT_PIXEL_FORMAT_RGBA8:
        p[0] = ut__unorm8(rgba[0]);
        p[1] = ut__unorm8(rgba[1]);
        p[2] = ut__unorm8(rgba[2]);
        p[3] = ut__unorm8(rgba[3]);
        break;
    case UT_PIXEL_FORMAT_RGB555: {
        uint16_t v = (uint16_t)(quantize(rgba[0], 31) << 10 | quantize(rgba[1], 31) << 5 |
                                quantize(rgba[2], 31));
        memcpy(p, &v, 2);
        break;
    }
    case UT_PIXEL_FORMAT_RGB565: {
        uint16_t v = (uint16_t)(quantize(rgba[0], 31) << 11 | quantize(rgba[1], 63) << 5 |
                                quantize(rgba[2], 31));
        memcpy(p, &v, 2);
        break;
    }
    case UT_PIXEL_FORMAT_RGBAF32: {
        float f[4];
        int i;
        for (i = 0; i < 4; i++)
            f[i] = finite_or_zero(rgba[i]);
        memcpy(p, f, 16);
        break;
    }
    case UT_PIXEL_FORMAT_DEPTH32F: {
        float d = finite_or_zero(rgba[0]);
        memcpy(p, &d, 4);
        break;
    }
    case UT_PIXEL_FORMAT_DEFAULT:
        break;
    }
}

void ut_image_get(const ut_image *img, int x, int y, float rgba[4])
{
    if (!rgba)
        return;
    if (!img || x < 0 || y < 0 || x >= img->width || y >= img->height) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
        return;
    }
    get_px(img, img->data + (size_t)y * img->stride +
                    (size_t)x * ut_image_pixel_size(img->format), rgba);
}

void ut_image_set(ut_image *img, int x, int y, const float rgba[4])
{
    if (!img || !rgba || x < 0 || y < 0 || x >= img->width || y >= img->height)
        return;
    set_px(img, img->data + (size_t)y * img->stride +
                    (size_t)x * ut_image_pixel_size(img->format), rgba);
}

void ut__image_row_rgba(const ut_image *img, int y, float *rgba)
{
    size_t px = ut_image_pixel_size(img->format);
    const unsigned char *p = img->data + (size_t)y * img->stride;
    int x;
    if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
        memcpy(rgba, p, (size_t)img->width * 16);
        return;
    }
    for (x = 0; x < img->width; x++)
        get_px(img, p + (size_t)x * px, rgba + 4 * (size_t)x);
}

void ut__image_row_u8(const ut_image *img, int y, bool srgb, uint8_t *rgba)
{
    size_t px = ut_image_pixel_size(img->format);
    const unsigned char *p = img->data + (size_t)y * img->stride;
    int x, i;
    if (img->format == UT_PIXEL_FORMAT_RGBA8 && !srgb) {
        memcpy(rgba, p, (size_t)img->width * 4);
        return;
    }
    if (img->format == UT_PIXEL_FORMAT_RGBAF32 && !srgb && (uintptr_t)p % sizeof(float) == 0) {
        ut__unorm8_row((const float *)(const void *)p, rgba, (size_t)img->width * 4);
        return;
    }
    for (x = 0; x < img->width; x++) {
        float c[4];
        get_px(img, p + (size_t)x * px, c);
        for (i = 0; i < 3; i++)
            rgba[4 * (size_t)x + i] = ut__unorm8(srgb ? ut__srgb_encode(c[i]) : c[i]);
        rgba[4 * (size_t)x + 3] = ut__unorm8(c[3]);      /* alpha is never gamma-encoded */
    }
}

void ut_image_fill(ut_image *img, const float rgba[4])
{
    size_t px, i, n;
    unsigned char *p;
    if (!img || !rgba)
        return;
    /* Encode one pixel, then copy its bytes: every pixel gets exactly what ut_image_set gives. */
    px = ut_image_pixel_size(img->format);
    p = img->data;
    set_px(img, p, rgba);
    n = (size_t)img->width;
    for (i = 1; i < n; i++)
        memcpy(p + i * px, p, px);
    for (i = 1; i < (size_t)img->height; i++)
        memcpy(p + i * img->stride, p, n * px);
}

ut_status ut_image_convert(const ut_image *img, ut_pixel_format fmt, ut_image **out)
{
    ut_image *dst = NULL;
    ut_status st;
    int x, y;
    if (!out)
        return img ? ut__fail(img->ctx, UT_ERR_ARG, "ut_image_convert: out is NULL")
                   : UT_ERR_ARG;
    *out = NULL;
    if (!img)
        return UT_ERR_ARG;
    if ((st = ut_image_create(img->ctx, img->width, img->height, fmt, &dst)) != UT_OK)
        return st;
    if (dst->format == img->format) {
        for (y = 0; y < img->height; y++)
            memcpy(dst->data + (size_t)y * dst->stride, img->data + (size_t)y * img->stride,
                   dst->stride);
    } else {
        for (y = 0; y < img->height; y++)
            for (x = 0; x < img->width; x++) {
                float c[4];
                ut_image_get(img, x, y, c);
                ut_image_set(dst, x, y, c);
            }
    }
    *out = dst;
    return UT_OK;
}
