/* src/io/wr_png.c: PNG output through libpng: RGB or RGBA, 8 or 16 bits per channel, values
 * round(clamp(c) * (2^bits - 1)) of linear colour (untagged), or of its sRGB encoding (with an
 * sRGB chunk) when opts->srgb; deflated at opts->png_level: level 1 by utah's deflate
 * (png_deflate.c; libpng writes the chunks around its IDAT pieces), the others by libpng's
 * zlib, rows unfiltered up to level 3; a part of a frame carries an oFFs chunk (pixels) and a
 * "utah-region" tEXt chunk.
 * libpng's errors and warnings never reach stderr: they are
 * recorded on the image's context; its memory comes from the context's allocator. */
#include "io.h"
#include "../core/image_impl.h"
#include <errno.h>
#include <string.h>

#ifndef UT_HAVE_PNG
ut_status ut__write_png(const ut_image *img, FILE *fp, const ut_write_opts *o)
{
    (void)fp;
    (void)o;
    return ut__fail(img->ctx, UT_ERR_UNSUPPORTED, "PNG output needs libpng: install %s "
                    "(apt-get install %s) and rebuild", ut_feature_package(UT_FEATURE_PNG),
                    ut_feature_package(UT_FEATURE_PNG));
}
#else
#include <png.h>

typedef struct png_out {
    ut_context *ctx;
    FILE       *fp;
    int         write_errno;       /* != 0: the failure was fwrite's */
    bool        nomem;
    char        msg[256];
    unsigned char *row;            /* one row of PNG samples */
    ut__zrows  *z;                 /* level 1: utah's deflate of the rows */
    ut_status   z_status;          /* != UT_OK: ut__zrows_begin failed (its message kept) */
    float      *frow;              /* one row of linear RGBA floats */
    int         level;             /* zlib level 0..9 */
    char        key[12];           /* "utah-region" */
    char        text[UT__ORIGIN_TEXT_CAP];
} png_out;

static void on_error(png_structp png, png_const_charp msg)
{
    png_out *po = png_get_error_ptr(png);
    snprintf(po->msg, sizeof po->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png;                     /* nothing we write should warn; never print */
    (void)msg;
}

static png_voidp on_malloc(png_structp png, png_alloc_size_t n)
{
    png_out *po = png_get_mem_ptr(png);
    void *p = ut__alloc(po->ctx, n);
    if (!p)
        po->nomem = true;
    return p;
}

static void on_free(png_structp png, png_voidp p)
{
    png_out *po = png_get_mem_ptr(png);
    ut__free(po->ctx, p);
}

static void on_write(png_structp png, png_bytep data, size_t n)
{
    png_out *po = png_get_io_ptr(png);
    if (fwrite(data, 1, n, po->fp) != n) {
        po->write_errno = errno ? errno : EIO;
        png_error(png, "write failed");
    }
}

/* A piece of level 1's zlib stream as one IDAT chunk (libpng's chunk writer: its CRC, its
 * error path on a failed write). */
static ut_status on_idat(void *user, const unsigned char *p, size_t n)
{
    png_write_chunk(user, (png_const_bytep)"IDAT", p, n);
    return UT_OK;
}

static void on_flush(png_structp png)
{
    (void)png;                     /* ut__out_commit flushes and checks */
}

/* Row y as PNG samples: 8-bit R,G,B[,A] or 16-bit big-endian. */
static void pack_row(const ut_image *img, int y, const ut_write_opts *o, int bits, int chans,
                     float *frow, unsigned char *out)
{
    int x, i;
    bool straight = o->premultiplied && chans == 4;
    if (bits == 8 && !straight) {
        if (chans == 3)
            ut__image_row_rgb8(img, y, o->srgb, out);
        else
            ut__image_row_u8(img, y, o->srgb, out);
        return;
    }
    ut__image_row_rgba(img, y, frow);
    for (x = 0; x < img->width; x++) {
        float a = frow[4 * (size_t)x + 3];
        for (i = 0; i < chans; i++) {
            float c = frow[4 * (size_t)x + i];
            if (straight && i < 3)             /* PNG stores straight alpha */
                c = a > 0 ? c / a : 0;
            c = o->srgb && i < 3 ? ut__srgb_encode(c) : c;
            if (bits == 8) {
                out[(size_t)x * chans + i] = ut__unorm8(c);
            } else {
                uint16_t v = ut__unorm16(c);
                unsigned char *q = out + ((size_t)x * chans + i) * 2;
                q[0] = (unsigned char)(v >> 8);
                q[1] = (unsigned char)(v & 255);
            }
        }
    }
}

/* The libpng calls, with setjmp here and all state in po (the caller's frame), so no
 * automatic object of this function is used after a longjmp (C99 7.13.2.1).  Returns false
 * after a libpng error. */
static bool encode(png_out *po, png_structp png, png_infop info, const ut_image *img,
                   const ut_write_opts *o, int bits, int chans)
{
    int y;
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_set_write_fn(png, po, on_write, on_flush);
    png_set_compression_level(png, po->level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, po->level <= 3 ? PNG_FILTER_NONE : PNG_ALL_FILTERS);
    png_set_IHDR(png, info, (png_uint_32)img->width, (png_uint_32)img->height, bits,
                 chans == 4 ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (o->srgb)
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    if (o->origin.placed) {      /* before IDAT; docs/formats.md, "Partial images" */
        png_text t;
        memset(&t, 0, sizeof t);
        ut__origin_text(&o->origin, img->width, img->height, po->text);
        t.compression = PNG_TEXT_COMPRESSION_NONE;
        t.key = po->key;
        t.text = po->text;
        png_set_text(png, info, &t, 1);
        png_set_oFFs(png, info, o->origin.x, o->origin.y, PNG_OFFSET_PIXEL);
    }
    png_write_info(png, info);
    if (po->level == 1) {        /* IDAT and IEND by hand: libpng's own IDAT is zlib's */
        size_t w = (size_t)img->width, px = (size_t)(chans * bits / 8);
        /* pack_row passes 8-bit rows through RGBA8 in the row it fills */
        po->z_status = ut__zrows_begin(po->ctx, w * px, bits == 8 ? w * 4 : w * px, (int)px,
                                       on_idat, png, &po->z);
        if (po->z_status != UT_OK)
            return false;
        for (y = 0; y < img->height; y++) {
            pack_row(img, y, o, bits, chans, po->frow, ut__zrows_row(po->z));
            if (ut__zrows_put(po->z) != UT_OK)
                return false;
        }
        if (ut__zrows_end(po->z) != UT_OK)
            return false;
        png_write_chunk(png, (png_const_bytep)"IEND", NULL, 0);
        return true;
    }
    for (y = 0; y < img->height; y++) {
        pack_row(img, y, o, bits, chans, po->frow, po->row);
        png_write_row(png, po->row);
    }
    png_write_end(png, info);
    return true;
}

ut_status ut__write_png(const ut_image *img, FILE *fp, const ut_write_opts *o)
{
    ut_context *ctx = img->ctx;
    png_out po;
    png_structp png;
    png_infop info;
    ut_status st = UT_OK;
    int bits = o->png_bits ? o->png_bits : 8;
    int chans = o->png_alpha ? 4 : 3;
    int level = o->png_level == 0 ? UT_PNG_LEVEL_DEFAULT
                : o->png_level == UT_PNG_LEVEL_STORE ? 0 : o->png_level;
    if (bits != 8 && bits != 16)
        return ut__fail(ctx, UT_ERR_RANGE, "png_bits is %d, expected 8 or 16", o->png_bits);
    if (level < 0 || level > 9)
        return ut__fail(ctx, UT_ERR_RANGE, "png_level is %d, expected 1..9 or "
                        "UT_PNG_LEVEL_STORE (-1)", o->png_level);
    memset(&po, 0, sizeof po);
    po.level = level;
    memcpy(po.key, "utah-region", 12);
    po.ctx = ctx;
    po.fp = fp;
    po.row = level == 1 ? NULL : ut__alloc(ctx, (size_t)img->width * 8);  /* level 1: its own */
    po.frow = ut__alloc(ctx, (size_t)img->width * 16);
    if ((!po.row && level != 1) || !po.frow) {
        ut__free(ctx, po.row);
        ut__free(ctx, po.frow);
        return ut__nomem(ctx, "a PNG row");
    }
    png = png_create_write_struct_2(PNG_LIBPNG_VER_STRING, &po, on_error, on_warning, &po,
                                    on_malloc, on_free);
    info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_write_struct(png ? &png : NULL, NULL);
        ut__free(ctx, po.row);
        ut__free(ctx, po.frow);
        return ut__nomem(ctx, "the PNG writer");
    }
    if (!encode(&po, png, info, img, o, bits, chans)) {
        if (po.z_status != UT_OK)
            st = po.z_status;
        else if (po.write_errno)
            st = ut__fail(ctx, UT_ERR_IO, "cannot write: %s", strerror(po.write_errno));
        else if (po.nomem)
            st = ut__nomem(ctx, "PNG compression");
        else
            st = ut__fail(ctx, UT_ERR_IO, "PNG: %s", po.msg);
    }
    png_destroy_write_struct(&png, &info);
    ut__zrows_free(po.z);
    ut__free(ctx, po.row);
    ut__free(ctx, po.frow);
    return st;
}
#endif
