/* src/io/wr_rgbx.c: the course homework's raw output: no header, W * H pixels of 4 bytes
 * R, G, B, x with x = 255, row 0 (the top row) first, left to right.  x is a constant pad
 * byte, not the image's alpha; 255 makes the file read as opaque by tools that take it as
 * RGBA.  8-bit values are round(clamp(c) * 255), sRGB-encoded if asked. */
#include "io.h"
#include "../core/image_impl.h"
#include <errno.h>
#include <string.h>

ut_status ut__write_rgbx(const ut_image *img, FILE *fp, const ut_write_opts *o)
{
    ut_context *ctx = img->ctx;
    uint8_t *row = ut__alloc(ctx, (size_t)img->width * 4);
    int x, y;
    if (!row)
        return ut__nomem(ctx, "an RGBx row");
    for (y = 0; y < img->height; y++) {
        ut__image_row_u8(img, y, o->srgb, row);
        for (x = 0; x < img->width; x++)
            row[4 * (size_t)x + 3] = 255;
        if (fwrite(row, 4, (size_t)img->width, fp) != (size_t)img->width) {
            ut__free(ctx, row);
            return ut__fail(ctx, UT_ERR_IO, "cannot write: %s", strerror(errno ? errno : EIO));
        }
    }
    ut__free(ctx, row);
    return UT_OK;
}
