/* src/io/wr_ppm.c: binary PPM (P6) output: "P6\nW H\n255\n" (a part of a frame with the
 * comment line "# utah-region full W H region X0 Y0 X1 Y1" after "P6"), then W * H * 3 bytes
 * R, G, B, row 0 (the top row) first.  8-bit values are round(clamp(c) * 255),
 * sRGB-encoded if asked; alpha is dropped. */
#include "io.h"
#include "../core/image_impl.h"
#include <errno.h>
#include <string.h>

ut_status ut__write_ppm(const ut_image *img, FILE *fp, const ut_write_opts *o)
{
    ut_context *ctx = img->ctx;
    uint8_t *row = ut__alloc(ctx, (size_t)img->width * 4);
    int y;
    if (!row)
        return ut__nomem(ctx, "a PPM row");
    if (fputs("P6\n", fp) < 0)
        goto io_fail;
    if (o->origin.placed) {
        char text[UT__ORIGIN_TEXT_CAP];
        ut__origin_text(&o->origin, img->width, img->height, text);
        if (fprintf(fp, "# utah-region %s\n", text) < 0)
            goto io_fail;
    }
    if (fprintf(fp, "%d %d\n255\n", img->width, img->height) < 0)
        goto io_fail;
    for (y = 0; y < img->height; y++) {
        ut__image_row_rgb8(img, y, o->srgb, row);
        if (fwrite(row, 3, (size_t)img->width, fp) != (size_t)img->width)
            goto io_fail;
    }
    ut__free(ctx, row);
    return UT_OK;
io_fail:
    ut__free(ctx, row);
    return ut__fail(ctx, UT_ERR_IO, "cannot write: %s", strerror(errno ? errno : EIO));
}
