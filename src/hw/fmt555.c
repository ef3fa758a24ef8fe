/* src/hw/fmt555.c: 16-bit framebuffer formats (x1:5:5:5 and 5:6:5, MSDOCS-16) with optional
 * ordered Bayer 4 x 4 dither, applied to a finished image and expanded back to 8 bits by
 * high-bit replication (31 -> 255).  Contract in hw.h; tests: test_hw.c, test_fb_hard.c. */
#include "hw.h"
#include <math.h>

/* The 4 x 4 Bayer index matrix, rows y = 0..3 [DITHER, Flax-PSX / ImageSequence]. */
static const unsigned char bayer4[4][4] = {
    { 0, 8, 2, 10 }, { 12, 4, 14, 6 }, { 3, 11, 1, 9 }, { 15, 7, 13, 5 }
};

unsigned ut__fb_expand(unsigned q, int bits)
{
    return bits == 6 ? (q << 2) | (q >> 4) : (q << 3) | (q >> 2);
}

unsigned ut__fb_quantize(float c, int bits, bool dither, int x, int y)
{
    unsigned top = (1u << bits) - 1, q;
    double v;
    if (!(c > 0))          /* also NaN */
        return 0;
    if (c >= 1)
        return top;
    if (!dither)
        return (unsigned)floor((double)c * top + 0.5);
    /* the expanded levels lo = e(q) <= v < e(q + 1): e is monotonic and within one step of
     * q * 255 / top, so the first guess is off by at most one */
    v = (double)c * 255.0;
    q = (unsigned)(v * top / 255.0);
    if (q > top)
        q = top;
    while (q > 0 && ut__fb_expand(q, bits) > v)
        q--;
    while (q < top && ut__fb_expand(q + 1, bits) <= v)
        q++;
    if (q < top) {
        double lo = ut__fb_expand(q, bits), hi = ut__fb_expand(q + 1, bits);
        double t = (bayer4[y & 3][x & 3] + 0.5) / 16.0;
        if (t < (v - lo) / (hi - lo))
            q++;
    }
    return q;
}

uint16_t ut__fb_pack(const float rgb[3], ut_fb_format fmt, bool dither, int x, int y)
{
    unsigned r = ut__fb_quantize(rgb[0], 5, dither, x, y);
    unsigned b = ut__fb_quantize(rgb[2], 5, dither, x, y);
    if (fmt == UT_FB_FORMAT_RGB565)
        return (uint16_t)(r << 11 | ut__fb_quantize(rgb[1], 6, dither, x, y) << 5 | b);
    return (uint16_t)(r << 10 | ut__fb_quantize(rgb[1], 5, dither, x, y) << 5 | b);
}

/* The three 8-bit channels a framebuffer word shows. */
static void unpack8(uint16_t v, ut_fb_format fmt, unsigned out[3])
{
    if (fmt == UT_FB_FORMAT_RGB565) {
        out[0] = ut__fb_expand((v >> 11) & 31, 5);
        out[1] = ut__fb_expand((v >> 5) & 63, 6);
    } else {
        out[0] = ut__fb_expand((v >> 10) & 31, 5);
        out[1] = ut__fb_expand((v >> 5) & 31, 5);
    }
    out[2] = ut__fb_expand(v & 31, 5);
}

/* 8-bit input: the quantised level of every value at every Bayer position, looked up
 * (built with ut__fb_quantize itself, so the result is the same as per pixel). */
void ut__fb_apply_u8(uint8_t *rgba, int w, int h, int x0, int y0, ut_fb_format fmt,
                     bool dither)
{
    uint8_t lut5[16][256], lut6[16][256];
    int x, y, k, v, b;
    if (fmt != UT_FB_FORMAT_RGB555 && fmt != UT_FB_FORMAT_RGB565)
        return;
    for (b = 0; b < (dither ? 16 : 1); b++)
        for (v = 0; v < 256; v++) {
            lut5[b][v] = (uint8_t)ut__fb_expand(
                ut__fb_quantize((float)v / 255.0f, 5, dither, b & 3, b >> 2), 5);
            lut6[b][v] = (uint8_t)ut__fb_expand(
                ut__fb_quantize((float)v / 255.0f, 6, dither, b & 3, b >> 2), 6);
        }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            uint8_t *p = rgba + 4 * ((size_t)y * (size_t)w + (size_t)x);
            b = dither ? ((y + y0) & 3) * 4 + ((x + x0) & 3) : 0;
            for (k = 0; k < 3; k++)
                p[k] = k == 1 && fmt == UT_FB_FORMAT_RGB565 ? lut6[b][p[k]] : lut5[b][p[k]];
        }
}

void ut__fb_apply_f32(float *rgba, int w, int h, int x0, int y0, ut_fb_format fmt,
                      bool dither)
{
    int x, y, k;
    if (fmt != UT_FB_FORMAT_RGB555 && fmt != UT_FB_FORMAT_RGB565)
        return;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float *p = rgba + 4 * ((size_t)y * (size_t)w + (size_t)x);
            unsigned e[3];
            unpack8(ut__fb_pack(p, fmt, dither, x + x0, y + y0), fmt, e);
            for (k = 0; k < 3; k++)
                p[k] = (float)e[k] / 255.0f;
        }
}
