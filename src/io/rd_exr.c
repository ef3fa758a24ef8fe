/* src/io/rd_exr.c: OpenEXR input through OpenEXRCore's C API: the first part of a file,
 * scanline or tiled (level 0 of a mip/rip-mapped file), any compression the library decodes.
 * Channels R, G, B (or Y alone, read as grey) and optional A, each half, float or uint, become
 * an RGBAF32 image of the data window (alpha 1 where A is absent; uint converts to float),
 * placed, when asked, at the data window's offset in the display window.
 * The file is read into memory and served through our own read callback, so the library's
 * messages land on the context, never on stderr. */
#include "io.h"
#include "../core/image_impl.h"
#include <string.h>

#ifndef UT_HAVE_EXR
ut_status ut__read_exr(ut_context *ctx, const char *path, ut_image **out,
                       ut_image_origin *origin)
{
    (void)origin;
    *out = NULL;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s: EXR input needs OpenEXR: install %s (apt-get "
                    "install %s) and rebuild", path, ut_feature_package(UT_FEATURE_EXR),
                    ut_feature_package(UT_FEATURE_EXR));
}
#else
/* OpenEXRCore's headers use anonymous unions (C11); they are fine in C99 compilers' gnu
 * modes but -pedantic would flag every one. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <openexr.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

typedef struct exr_src {
    const unsigned char *data;
    size_t               n;
    char                 msg[256];      /* the library's first message */
} exr_src;

/* Read-mode contexts take no lock, so asking for the user data here is safe. */
static void on_error(exr_const_context_t ec, exr_result_t code, const char *msg)
{
    void *user = NULL;
    (void)code;
    if (ec && exr_get_user_data(ec, &user) == EXR_ERR_SUCCESS && user) {
        exr_src *s = user;
        if (!s->msg[0])
            snprintf(s->msg, sizeof s->msg, "%s", msg ? msg : "error");
    }
}

static int64_t on_read(exr_const_context_t ec, void *user, void *buf, uint64_t sz,
                       uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
    const exr_src *s = user;
    (void)ec;
    (void)error_cb;
    if (offset >= s->n)
        return 0;
    if (sz > s->n - offset)
        sz = s->n - offset;         /* a short read; the library decides if that is an error */
    memcpy(buf, s->data + offset, (size_t)sz);
    return (int64_t)sz;
}

static int64_t on_size(exr_const_context_t ec, void *user)
{
    const exr_src *s = user;
    (void)ec;
    return (int64_t)s->n;
}

typedef struct exr_rd {
    ut_context           *ctx;
    const char           *path;
    exr_context_t         ec;
    exr_src               src;
    exr_decode_pipeline_t dec;
    bool                  have_dec, grey;
    ut_image             *img;
    float                *scratch;      /* 5 planes of one chunk: R, G, B, A, unused */
    size_t                scratch_cap;
} exr_rd;

static ut_status rd_fail(exr_rd *r, exr_result_t rv, const char *what)
{
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return ut__nomem(r->ctx, "EXR decoding");
    return ut__fail(r->ctx, UT_ERR_PARSE, "%s: %s: %s", r->path, what,
                    r->src.msg[0] ? r->src.msg : exr_get_default_error_message(rv));
}

static int channel_index(const exr_rd *r, const char *name)
{
    if (r->grey)
        return !strcmp(name, "Y") ? 0 : !strcmp(name, "A") ? 3 : -1;
    if (!strcmp(name, "R")) return 0;
    if (!strcmp(name, "G")) return 1;
    if (!strcmp(name, "B")) return 2;
    if (!strcmp(name, "A")) return 3;
    return -1;
}

/* Decode chunk ci into the image at (x0, y0) (relative to the data window).
 * OpenEXRCore 3.1.5 pitfalls, both seen here: its interleaved half -> float fast path
 * (chosen for an RGBA float destination with a 16-byte pixel stride) permutes the channels,
 * and a NULL decode pointer (the documented "skip this channel") crashes its generic unpacker.
 * So every channel decodes into a planar float scratch plane (pixel stride 4) - the plain
 * path - and channels we do not use all share one dummy plane; we copy into the image. */
static ut_status decode_chunk(exr_rd *r, const exr_chunk_info_t *ci, int64_t x0, int64_t y0)
{
    ut_image *img = r->img;
    float *f = (float *)(void *)img->data;
    exr_result_t rv;
    size_t plane, need, xx, yy;
    int c, k, used = 0;
    if (x0 < 0 || y0 < 0 || ci->width < 1 || ci->height < 1 || x0 + ci->width > img->width ||
        y0 + ci->height > img->height)
        return ut__fail(r->ctx, UT_ERR_PARSE, "%s: EXR chunk %d lies outside the data window",
                        r->path, (int)ci->idx);
    plane = (size_t)ci->width * (size_t)ci->height;
    need = plane * 5;
    if (ut__grow(r->ctx, (void **)&r->scratch, &r->scratch_cap, need, sizeof(float)) != UT_OK)
        return UT_ERR_NOMEM;
    rv = r->have_dec ? exr_decoding_update(r->ec, 0, ci, &r->dec)
                     : exr_decoding_initialize(r->ec, 0, ci, &r->dec);
    if (rv != EXR_ERR_SUCCESS)
        return rd_fail(r, rv, "bad EXR chunk");
    r->have_dec = true;
    for (c = 0; c < r->dec.channel_count; c++) {
        exr_coding_channel_info_t *ch = &r->dec.channels[c];
        k = channel_index(r, ch->channel_name);
        if (k >= 0 && (ch->width != ci->width || ch->height != ci->height))
            return ut__fail(r->ctx, UT_ERR_PARSE, "%s: EXR channel %s has %d x %d samples in "
                            "a %d x %d chunk", r->path, ch->channel_name, (int)ch->width,
                            (int)ch->height, (int)ci->width, (int)ci->height);
        if (k >= 0)
            used |= 1 << k;
        ch->decode_to_ptr = (uint8_t *)(r->scratch + plane * (size_t)(k >= 0 ? k : 4));
        ch->user_pixel_stride = 4;
        ch->user_line_stride = (int32_t)(ch->width > 0 ? ch->width : 1) * 4;
        ch->user_data_type = EXR_PIXEL_FLOAT;
        ch->user_bytes_per_element = 4;
    }
    rv = exr_decoding_choose_default_routines(r->ec, 0, &r->dec);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_decoding_run(r->ec, 0, &r->dec);
    if (rv != EXR_ERR_SUCCESS)
        return rd_fail(r, rv, "bad EXR pixel data");
    for (k = 0; k < 4; k++) {
        const float *src = r->scratch + plane * (size_t)k;
        if (!(used & (1 << k)))
            continue;
        for (yy = 0; yy < (size_t)ci->height; yy++) {
            float *dst = f + (((size_t)y0 + yy) * (size_t)img->width + (size_t)x0) * 4 + k;
            for (xx = 0; xx < (size_t)ci->width; xx++)
                dst[4 * xx] = src[yy * (size_t)ci->width + xx];
        }
    }
    return UT_OK;
}

static ut_status read_pixels(exr_rd *r, exr_storage_t storage, const exr_attr_box2i_t *dw)
{
    exr_chunk_info_t ci;
    exr_result_t rv;
    ut_status st;
    int64_t w = r->img->width, h = r->img->height;
    if (storage == EXR_STORAGE_SCANLINE) {
        int32_t lpc = 0;
        int64_t y;
        rv = exr_get_scanlines_per_chunk(r->ec, 0, &lpc);
        if (rv != EXR_ERR_SUCCESS || lpc < 1)
            return rd_fail(r, rv != EXR_ERR_SUCCESS ? rv : EXR_ERR_INVALID_ATTR, "bad EXR header");
        for (y = dw->min.y; y <= dw->max.y; y += lpc) {
            rv = exr_read_scanline_chunk_info(r->ec, 0, (int)y, &ci);
            if (rv != EXR_ERR_SUCCESS)
                return rd_fail(r, rv, "bad EXR chunk table");
            if (ci.width != w)
                return ut__fail(r->ctx, UT_ERR_PARSE, "%s: EXR chunk %d is %d pixels wide, "
                                "expected %d", r->path, (int)ci.idx, (int)ci.width, (int)w);
            if ((st = decode_chunk(r, &ci, 0, (int64_t)ci.start_y - dw->min.y)) != UT_OK)
                return st;
        }
    } else {
        int32_t tw = 0, th = 0;
        int64_t tx, ty;
        rv = exr_get_tile_sizes(r->ec, 0, 0, 0, &tw, &th);
        if (rv != EXR_ERR_SUCCESS || tw < 1 || th < 1)
            return rd_fail(r, rv != EXR_ERR_SUCCESS ? rv : EXR_ERR_INVALID_ATTR, "bad EXR tiles");
        /* Tile (tx, ty) of level 0 starts at (tx * tw, ty * th) in the data window. */
        for (ty = 0; ty * th < h; ty++)
            for (tx = 0; tx * tw < w; tx++) {
                rv = exr_read_tile_chunk_info(r->ec, 0, (int)tx, (int)ty, 0, 0, &ci);
                if (rv != EXR_ERR_SUCCESS)
                    return rd_fail(r, rv, "bad EXR tile table");
                if ((st = decode_chunk(r, &ci, tx * tw, ty * th)) != UT_OK)
                    return st;
            }
    }
    return UT_OK;
}

static ut_status read_exr(exr_rd *r)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_result_t rv;
    exr_storage_t storage;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *cl = NULL;
    int np = 0, i, found = 0;
    int64_t w, h;
    ut_status st;
    init.error_handler_fn = on_error;
    init.user_data = &r->src;
    init.read_fn = on_read;
    init.size_fn = on_size;
    init.max_image_width = 65536;
    init.max_image_height = 65536;
    init.max_tile_width = 65536;
    init.max_tile_height = 65536;
    rv = exr_start_read(&r->ec, r->path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        r->ec = NULL;
        return rd_fail(r, rv, "not a readable OpenEXR file");
    }
    if ((rv = exr_get_count(r->ec, &np)) != EXR_ERR_SUCCESS || np < 1)
        return rd_fail(r, rv != EXR_ERR_SUCCESS ? rv : EXR_ERR_FILE_BAD_HEADER, "bad EXR header");
    if ((rv = exr_get_storage(r->ec, 0, &storage)) != EXR_ERR_SUCCESS ||
        (rv = exr_get_data_window(r->ec, 0, &dw)) != EXR_ERR_SUCCESS ||
        (rv = exr_get_channels(r->ec, 0, &cl)) != EXR_ERR_SUCCESS || !cl)
        return rd_fail(r, rv != EXR_ERR_SUCCESS ? rv : EXR_ERR_MISSING_REQ_ATTR,
                       "bad EXR header");
    if (storage != EXR_STORAGE_SCANLINE && storage != EXR_STORAGE_TILED)
        return ut__fail(r->ctx, UT_ERR_UNSUPPORTED, "%s: deep EXR images are not supported",
                        r->path);
    w = (int64_t)dw.max.x - dw.min.x + 1;
    h = (int64_t)dw.max.y - dw.min.y + 1;
    if (w < 1 || h < 1)
        return ut__fail(r->ctx, UT_ERR_PARSE, "%s: expected a non-empty EXR data window, found "
                        "%lld x %lld", r->path, (long long)w, (long long)h);
    if (w > 65536 || h > 65536 || (uint64_t)w * (uint64_t)h > UT__MAX_READ_PIXELS)
        return ut__fail(r->ctx, UT_ERR_RANGE, "%s: EXR data window %lld x %lld is larger than "
                        "65536 x 65536", r->path, (long long)w, (long long)h);
    /* Which channels: R, G, B (all three) or Y, and A. */
    for (i = 0; i < cl->num_channels; i++) {
        const char *nm = cl->entries[i].name.str;
        if (!strcmp(nm, "R") || !strcmp(nm, "G") || !strcmp(nm, "B"))
            found |= 1 << (nm[0] == 'R' ? 0 : nm[0] == 'G' ? 1 : 2);
        else if (!strcmp(nm, "Y"))
            found |= 8;
        else if (!strcmp(nm, "RY") || !strcmp(nm, "BY"))
            found |= 16;
        else if (strcmp(nm, "A") != 0)
            continue;
        if (cl->entries[i].x_sampling != 1 || cl->entries[i].y_sampling != 1)
            return ut__fail(r->ctx, UT_ERR_UNSUPPORTED, "%s: EXR channel %s is subsampled "
                            "(%d x %d): not supported", r->path, nm,
                            (int)cl->entries[i].x_sampling, (int)cl->entries[i].y_sampling);
    }
    if ((found & 7) != 7) {
        if (found & 16)
            return ut__fail(r->ctx, UT_ERR_UNSUPPORTED, "%s: luminance/chroma (Y, RY, BY) EXR "
                            "images are not supported", r->path);
        if (!(found & 8))
            return ut__fail(r->ctx, UT_ERR_PARSE, "%s: expected EXR channels R, G and B (or Y), "
                            "found %d other channel%s", r->path, cl->num_channels,
                            cl->num_channels == 1 ? "" : "s");
        r->grey = true;
    }
    if ((st = ut_image_create(r->ctx, (int)w, (int)h, UT_PIXEL_FORMAT_RGBAF32, &r->img)) != UT_OK)
        return st;
    {
        float *f = (float *)(void *)r->img->data;
        size_t k, n = (size_t)w * (size_t)h;
        for (k = 0; k < n; k++)
            f[4 * k + 3] = 1.0f;
    }
    if ((st = read_pixels(r, storage, &dw)) != UT_OK)
        return st;
    if (r->grey) {
        float *f = (float *)(void *)r->img->data;
        size_t k, n = (size_t)w * (size_t)h;
        for (k = 0; k < n; k++)
            f[4 * k + 1] = f[4 * k + 2] = f[4 * k];
    }
    return UT_OK;
}

/* The data window's place in the display window (the frame), where the display window is
 * 1..65536 pixels each way; the offset is as the file says (EXR lets the data window
 * reach outside the display window). */
static void read_origin(exr_rd *r, ut_image_origin *o)
{
    exr_attr_box2i_t disp, dw;
    int64_t fw, fh;
    if (exr_get_display_window(r->ec, 0, &disp) != EXR_ERR_SUCCESS ||
        exr_get_data_window(r->ec, 0, &dw) != EXR_ERR_SUCCESS)
        return;
    fw = (int64_t)disp.max.x - disp.min.x + 1;
    fh = (int64_t)disp.max.y - disp.min.y + 1;
    if (fw < 1 || fh < 1 || fw > 65536 || fh > 65536 ||
        (int64_t)dw.min.x - disp.min.x < -65536 || (int64_t)dw.min.x - disp.min.x > 65536 ||
        (int64_t)dw.min.y - disp.min.y < -65536 || (int64_t)dw.min.y - disp.min.y > 65536)
        return;
    o->placed = true;
    o->full_width = (int)fw;
    o->full_height = (int)fh;
    o->x = (int)((int64_t)dw.min.x - disp.min.x);
    o->y = (int)((int64_t)dw.min.y - disp.min.y);
}

ut_status ut__read_exr(ut_context *ctx, const char *path, ut_image **out,
                       ut_image_origin *origin)
{
    exr_rd r;
    char *data = NULL;
    size_t n = 0;
    ut_status st;
    *out = NULL;
    if ((st = ut__read_file(ctx, path, &data, &n)) != UT_OK)
        return st;
    memset(&r, 0, sizeof r);
    r.ctx = ctx;
    r.path = path;
    r.src.data = (const unsigned char *)data;
    r.src.n = n;
    st = read_exr(&r);
    if (st == UT_OK && origin)
        read_origin(&r, origin);
    if (r.have_dec)
        exr_decoding_destroy(r.ec, &r.dec);
    if (r.ec)
        exr_finish(&r.ec);
    ut__free(ctx, r.scratch);
    ut__free(ctx, data);
    if (st != UT_OK) {
        ut_image_free(r.img);
        return st;
    }
    *out = r.img;
    return UT_OK;
}
#endif
