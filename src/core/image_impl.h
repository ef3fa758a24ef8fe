/* src/core/image_impl.h: the layout of ut_image, shared by the rasterizer (direct pixel
 * access), the image codecs (src/io) and diff.  Never installed.
 * Conversions (src/core/image.c): 8-bit c = round(clamp(x) * 255), 5/6-bit likewise with 31/63,
 * NaN stores as 0; packed fields expand by replicating their high bits. */
#ifndef UT_SRC_IMAGE_IMPL_H
#define UT_SRC_IMAGE_IMPL_H
#include "utah/image.h"
#include "utah/render.h"
#include "core.h"

struct ut_image {
    ut_context     *ctx;
    int             width, height;   /* 1..65536 each */
    ut_pixel_format format;          /* never UT_PIXEL_FORMAT_DEFAULT */
    size_t          stride;          /* bytes per row: width * ut_image_pixel_size(format),
                                        or more for a wrapped image (ut_image_wrap) */
    unsigned char  *data;            /* height * stride bytes, row 0 (the top row) first */
    bool            borrowed;        /* data is the caller's (ut_image_wrap): not freed */
};
/* Are img's rows contiguous (stride == width * pixel size)?  The renderers draw only into
 * such images; ut_render gives them a contiguous copy of a padded wrapped image. */
bool ut__image_contiguous(const ut_image *img);

/* Largest pixel count a file reader accepts; the fuzz build lowers it so a tiny file that
 * declares a huge image cannot exhaust memory. */
#ifdef UT_FUZZ
#define UT__MAX_READ_PIXELS ((uint64_t)1 << 22)
#else
#define UT__MAX_READ_PIXELS ((uint64_t)65536 * 65536)
#endif

/* How samples become pixels: box, the mean of a pixel's samples; tent3 / tent5, their mean
 * weighted by src/core/tent.h (the values are that header's UT__TENT_*); blur3 / blur5, the
 * box mean, then the separable (1 2 1)/4 or (1 2 4 2 1)/10 over whole pixels. */
typedef enum ut__filter {
    UT__FILTER_BOX = 0, UT__FILTER_TENT3 = 1, UT__FILTER_TENT5 = 2, UT__FILTER_BLUR3,
    UT__FILTER_BLUR5
} ut__filter;
/* The filter a public choice names (UT_FILTER_DEFAULT: box). */
ut__filter ut__filter_of(ut_filter f);
/* Whether f is a whole-pixel blur (run after the resolve, on a float image). */
bool ut__filter_blurs(ut__filter f);
/* The pixel-level blur after a resolve, in place on rgba (w * h * 4 floats, row 0 first):
 * along rows, then along columns, the image clamped at its borders; any other filter:
 * nothing.  Used by the rasterizers and the ray tracer.  Allocates one w * h scratch image:
 * UT_ERR_NOMEM if it cannot. */
ut_status ut__resolve_blur(ut_context *ctx, int w, int h, ut__filter f, float *rgba);

/* round(clamp(c) * 255) (NaN -> 0), and the same with 65535, 31 and 63. */
uint8_t  ut__unorm8(float c);
uint16_t ut__unorm16(float c);
/* ut__unorm8 of src[0, n) into dst (SSE2 lanes where available, the same bytes). */
void     ut__unorm8_row(const float *src, uint8_t *dst, size_t n);
/* The sRGB transfer curve (IEC 61966-2-1) of clamp(c): linear -> encoded, in [0, 1]. */
float    ut__srgb_encode(float c);
/* Row y of img as width * 4 linear floats (R, G, B, A), as ut_image_get gives them. */
void     ut__image_row_rgba(const ut_image *img, int y, float *rgba);
/* Row y of img as width * 4 bytes R, G, B, A of ut__unorm8 (of the sRGB encoding if srgb). */
void     ut__image_row_u8(const ut_image *img, int y, bool srgb, uint8_t *rgba);
/* Row y as 8-bit R, G, B (ut__image_row_u8's values, alpha dropped); rgb holds width * 4
 * bytes (the other formats pass through RGBA8 in it). */
void     ut__image_row_rgb8(const ut_image *img, int y, bool srgb, uint8_t *rgb);
/* True for the formats that carry alpha (RGBA8, RGBAF32). */
bool     ut__image_has_alpha(ut_pixel_format fmt);
#endif
