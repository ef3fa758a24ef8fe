/* src/io/rd_png.c: PNG input from memory through libpng: grey, grey + alpha, RGB, RGBA and
 * palette images of 1..16 bits, interlaced or not, expanded to RGBA (tRNS becomes alpha, no
 * alpha gives 1).  Bit depths up to 8 give RGBA8 with the stored bytes; 16 gives RGBAF32 of
 * v / 65535.  Samples are taken as stored: gAMA/sRGB/iCCP chunks are not applied, so a linear
 * write reads back exactly.  libpng never prints: its messages go to the context. */
#include "io.h"
#include "../core/image_impl.h"
#include <string.h>

#ifndef UT_HAVE_PNG
ut_status ut__read_png(ut_context *ctx, const char *name, const unsigned char *data, size_t n,
                       ut_image **out, ut_image_origin *origin)
{
    (void)data;
    (void)origin;
    (void)n;
    *out = NULL;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s: PNG input needs libpng: install %s (apt-get "
                    "install %s) and rebuild", name, ut_feature_package(UT_FEATURE_PNG),
                    ut_feature_package(UT_FEATURE_PNG));
}
#else
#include <png.h>

typedef struct png_in {
    ut_context          *ctx;
    const unsigned char *data;
    size_t               n, pos;
    bool                 nomem, capped;
    char                 msg[256];
    ut_image            *img;          /* the result, being filled */
    unsigned char       *buf;          /* 16-bit rows before conversion */
    png_bytep           *rows;
} png_in;

static void on_error(png_structp png, png_const_charp msg)
{
    png_in *pi = png_get_error_ptr(png);
    snprintf(pi->msg, sizeof pi->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png;          /* benign problems (bad ancillary CRC, ...) are not reported */
    (void)msg;
}

/* libpng 1.6.39 allocates an ancillary chunk's declared length before reading it, so a 60-byte
 * file can ask for 2 GiB (found by test/fuzz/fuzz_png.c).  Nothing libpng needs is larger than
 * the input plus its row and zlib buffers (< 2 MiB at 65536 px wide), so larger requests are
 * refused and reported as bad data. */
#define PNG_ALLOC_SLACK ((size_t)8 << 20)

static png_voidp on_malloc(png_structp png, png_alloc_size_t n)
{
    png_in *pi = png_get_mem_ptr(png);
    void *p;
    if (n > pi->n + PNG_ALLOC_SLACK) {
        pi->capped = true;
        return NULL;
    }
    p = ut__alloc(pi->ctx, n);
    if (!p)
        pi->nomem = true;
    return p;
}

static void on_free(png_structp png, png_voidp p)
{
    png_in *pi = png_get_mem_ptr(png);
    ut__free(pi->ctx, p);
}

static void on_read(png_structp png, png_bytep dst, size_t n)
{
    png_in *pi = png_get_io_ptr(png);
    if (n > pi->n - pi->pos)
        png_error(png, "unexpected end of file");
    memcpy(dst, pi->data + pi->pos, n);
    pi->pos += n;
}

/* Deflate expands at most about 1032:1 (a 258-byte match per 2-bit code), so n bytes of file
 * hold at most ~1032 n bytes of filtered image data; 1040 n + 64 KiB leaves room.  A file that
 * declares more pixels than that is refused before the image is allocated. */
static bool size_plausible(uint64_t raw_bytes, size_t file_bytes)
{
    return raw_bytes <= (uint64_t)file_bytes * 1040 + 65536;
}

/* Everything after setjmp works through pi, which lives in the caller's frame: C99 7.13.2.1
 * makes only the automatic objects of the function that called setjmp indeterminate after a
 * longjmp, so nothing here needs volatile.  Returns false after a libpng error. */
static bool decode(png_in *pi, png_structp png, png_infop info)
{
    png_uint_32 w, h, y;
    int bits, ctype, interlace;
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_set_read_fn(png, pi, on_read);
    png_set_user_limits(png, 65536, 65536);
    png_set_chunk_malloc_max(png, 16u << 20);     /* ancillary chunks (text, ICC) <= 16 MiB */
    png_read_info(png, info);
    png_get_IHDR(png, info, &w, &h, &bits, &ctype, &interlace, NULL, NULL);
    if ((uint64_t)w * h > UT__MAX_READ_PIXELS)
        png_error(png, "image too large for this build");
    {
        /* Filtered bytes: a filter byte per row (per pass row when interlaced: < 8 per row). */
        uint64_t raw = (uint64_t)h * (((uint64_t)w * png_get_channels(png, info) *
                                       (unsigned)bits + 7) / 8 + 8);
        if (!size_plausible(raw, pi->n))
            png_error(png, "the declared size is larger than the file's data can hold");
    }
    /* Expand everything to 4 channels of 8 or 16 bits. */
    if (ctype == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY && bits < 8)
        png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(png);
    if (ctype == PNG_COLOR_TYPE_GRAY || ctype == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    if (!(ctype & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_add_alpha(png, bits == 16 ? 0xffff : 0xff, PNG_FILLER_AFTER);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    bits = png_get_bit_depth(png, info);
    if (png_get_channels(png, info) != 4 || (bits != 8 && bits != 16) ||
        png_get_rowbytes(png, info) != (size_t)w * 4 * ((size_t)bits / 8))
        png_error(png, "unexpected layout after expansion");
    if (ut_image_create(pi->ctx, (int)w, (int)h,
                        bits == 8 ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32,
                        &pi->img) != UT_OK) {
        pi->nomem = true;                 /* the size is within limits: memory ran out */
        png_error(png, "out of memory");
    }
    pi->rows = ut__calloc(pi->ctx, h, sizeof *pi->rows);
    if (bits == 16)
        pi->buf = ut__calloc(pi->ctx, (size_t)h, (size_t)w * 8);
    if (!pi->rows || (bits == 16 && !pi->buf)) {
        pi->nomem = true;
        png_error(png, "out of memory");
    }
    for (y = 0; y < h; y++)
        pi->rows[y] = bits == 8 ? pi->img->data + (size_t)y * pi->img->stride
                                : pi->buf + (size_t)y * w * 8;
    png_read_image(png, pi->rows);
    png_read_end(png, info);          /* text chunks after the pixels land in info too */
    if (bits == 16) {
        float *f = (float *)(void *)pi->img->data;
        const unsigned char *b = pi->buf;
        size_t i, cnt = (size_t)w * h * 4;
        for (i = 0; i < cnt; i++)
            f[i] = (float)((b[2 * i] << 8 | b[2 * i + 1]) / 65535.0);
    }
    return true;
}

/* The part's place (docs/formats.md, "Partial images"): the "utah-region" tEXt chunk (the
 * frame and the region) and the oFFs chunk in pixels (the offset alone), which must agree.
 * libpng's getters do not raise errors, so this runs outside decode's setjmp. */
static ut_status read_origin(ut_context *ctx, const char *name, png_structp png, png_infop info,
                             int w, int h, ut_image_origin *o)
{
    png_textp text = NULL;
    png_int_32 ox = 0, oy = 0;
    int unit = 0, nt = png_get_text(png, info, &text, NULL), i, found = 0;
    bool offs = png_get_oFFs(png, info, &ox, &oy, &unit) && unit == PNG_OFFSET_PIXEL;
    for (i = 0; i < nt; i++) {
        if (strcmp(text[i].key, "utah-region") != 0)
            continue;
        if (found++ || !ut__origin_parse(text[i].text, strlen(text[i].text), w, h, o))
            return ut__fail(ctx, UT_ERR_PARSE, "%s: expected one utah-region text 'full W H "
                            "region X0 Y0 X1 Y1' (a %d x %d region inside the frame), found "
                            "'%.60s'", name, w, h, found > 1 ? "a second one" : text[i].text);
    }
    if (found && offs && (ox != o->x || oy != o->y))
        return ut__fail(ctx, UT_ERR_PARSE, "%s: the oFFs chunk puts the image at (%ld, %ld), "
                        "its utah-region text at (%d, %d)", name, (long)ox, (long)oy, o->x,
                        o->y);
    if (!found && offs) {
        memset(o, 0, sizeof *o);
        o->placed = true;
        o->x = (int)ox;
        o->y = (int)oy;
    }
    return UT_OK;
}

ut_status ut__read_png(ut_context *ctx, const char *name, const unsigned char *data, size_t n,
                       ut_image **out, ut_image_origin *origin)
{
    png_in pi;
    png_structp png;
    png_infop info;
    ut_status st = UT_OK;
    *out = NULL;
    if (n < 8 || png_sig_cmp(data, 0, 8) != 0)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: not a PNG file (no PNG signature)", name);
    memset(&pi, 0, sizeof pi);
    pi.ctx = ctx;
    pi.data = data;
    pi.n = n;
    png = png_create_read_struct_2(PNG_LIBPNG_VER_STRING, &pi, on_error, on_warning, &pi,
                                   on_malloc, on_free);
    info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_read_struct(png ? &png : NULL, NULL, NULL);
        return ut__nomem(ctx, "the PNG reader");
    }
    if (!decode(&pi, png, info)) {
        if (pi.capped && !pi.nomem)
            st = ut__fail(ctx, UT_ERR_PARSE, "%s: bad PNG data: a chunk declares more bytes "
                          "than the file holds", name);
        else if (pi.nomem)
            st = ut__nomem(ctx, "PNG decoding");
        else
            st = ut__fail(ctx, UT_ERR_PARSE, "%s: bad PNG data: %s", name, pi.msg);
        ut_image_free(pi.img);
        pi.img = NULL;
    } else if (origin && (st = read_origin(ctx, name, png, info, pi.img->width,
                                           pi.img->height, origin)) != UT_OK) {
        ut_image_free(pi.img);
        pi.img = NULL;
    }
    png_destroy_read_struct(&png, &info, NULL);
    ut__free(ctx, pi.rows);
    ut__free(ctx, pi.buf);
    *out = pi.img;
    return st;
}
#endif
