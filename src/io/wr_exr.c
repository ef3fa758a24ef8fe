/* src/io/wr_exr.c: OpenEXR output through OpenEXRCore's C API: one scanline part, ZIP
 * compressed (16 lines a chunk), channels R, G, B (and A when the image has alpha; the file
 * lists them sorted: A, B, G, R), half or 32-bit float, linear values as stored (no clamp, no
 * gamma); a part of a frame is its data window inside the frame's display window.
 * Float -> half rounds to nearest even (relative error <= 2^-11 in the normal range).
 * Bytes go through our own write callback, so no library message reaches stderr. */
#define _POSIX_C_SOURCE 200809L
#include "io.h"
#include "../core/image_impl.h"
#include <errno.h>
#include <string.h>

#ifndef UT_HAVE_EXR
ut_status ut__write_exr(const ut_image *img, const char *tmp_path, const ut_write_opts *o)
{
    (void)tmp_path;
    (void)o;
    return ut__fail(img->ctx, UT_ERR_UNSUPPORTED, "EXR output needs OpenEXR: install %s "
                    "(apt-get install %s) and rebuild", ut_feature_package(UT_FEATURE_EXR),
                    ut_feature_package(UT_FEATURE_EXR));
}

ut_status ut__encode_exr(const ut_image *img, const ut_write_opts *o, unsigned char **data,
                         size_t *size)
{
    (void)data;
    (void)size;
    return ut__write_exr(img, NULL, o);
}
#else
#include <fcntl.h>
#include <unistd.h>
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

/* Where the bytes go: a file (fd), or memory (mem, grown to the furthest byte written). */
typedef struct exr_sink {
    int fd;
    int write_errno;
    ut_context *ctx;
    unsigned char *mem;
    size_t mem_size, mem_cap;
    bool nomem;
} exr_sink;

/* Write-mode contexts hold a lock while they report errors, so the handler must not call back
 * into the library (exr_get_user_data would deadlock); the result code says what went wrong. */
static void on_error(exr_const_context_t ec, exr_result_t code, const char *msg)
{
    (void)ec;
    (void)code;
    (void)msg;
}

static int64_t on_write(exr_const_context_t ec, void *user, const void *buf, uint64_t sz,
                        uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
    exr_sink *s = user;
    const unsigned char *p = buf;
    uint64_t done = 0;
    (void)ec;
    (void)error_cb;
    if (s->fd < 0) {                           /* memory */
        size_t end = (size_t)(offset + sz);
        if (end < offset || ut__grow(s->ctx, (void **)&s->mem, &s->mem_cap, end, 1) != UT_OK) {
            s->nomem = true;
            return -1;
        }
        if (offset > s->mem_size)
            memset(s->mem + s->mem_size, 0, (size_t)offset - s->mem_size);
        memcpy(s->mem + offset, buf, (size_t)sz);
        if (end > s->mem_size)
            s->mem_size = end;
        return (int64_t)sz;
    }
    while (done < sz) {
        ssize_t n = pwrite(s->fd, p + done, (size_t)(sz - done), (off_t)(offset + done));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            s->write_errno = n < 0 ? errno : EIO;
            return -1;
        }
        done += (uint64_t)n;
    }
    return (int64_t)sz;
}

static int channel_index(const char *name)
{
    if (!strcmp(name, "R")) return 0;
    if (!strcmp(name, "G")) return 1;
    if (!strcmp(name, "B")) return 2;
    if (!strcmp(name, "A")) return 3;
    return -1;
}

static ut_status exr_fail(ut_context *ctx, const exr_sink *s, exr_result_t rv, const char *what)
{
    if (s->nomem)
        return ut__nomem(ctx, "the EXR bytes");
    if (s->write_errno)
        return ut__fail(ctx, UT_ERR_IO, "cannot write: %s", strerror(s->write_errno));
    if (rv == EXR_ERR_OUT_OF_MEMORY)
        return ut__nomem(ctx, "the EXR writer");
    return ut__fail(ctx, UT_ERR_IO, "EXR: %s: %s", what, exr_get_default_error_message(rv));
}

/* The file, or (sink->fd < 0) memory, through the sink. */
static ut_status write_exr_sink(const ut_image *img, const char *name, exr_sink *sink,
                                const ut_write_opts *o);

ut_status ut__write_exr(const ut_image *img, const char *tmp_path, const ut_write_opts *o)
{
    exr_sink sink;
    ut_status st;
    memset(&sink, 0, sizeof sink);
    sink.fd = open(tmp_path, O_WRONLY | O_TRUNC);
    if (sink.fd < 0)
        return ut__fail(img->ctx, UT_ERR_IO, "cannot write: %s", strerror(errno));
    st = write_exr_sink(img, tmp_path, &sink, o);
    if (close(sink.fd) != 0 && st == UT_OK)
        st = ut__fail(img->ctx, UT_ERR_IO, "cannot write: %s", strerror(errno));
    return st;
}

ut_status ut__encode_exr(const ut_image *img, const ut_write_opts *o, unsigned char **data,
                         size_t *size)
{
    exr_sink sink;
    ut_status st;
    memset(&sink, 0, sizeof sink);
    sink.fd = -1;
    sink.ctx = img->ctx;
    st = write_exr_sink(img, "memory", &sink, o);
    if (st != UT_OK) {
        ut__free(img->ctx, sink.mem);
        return st;
    }
    *data = sink.mem;
    *size = sink.mem_size;
    return UT_OK;
}

/* The required attributes: the display window is the frame, the data window the image
 * (max inclusive, in the frame's pixels: a part of a frame at its origin, else the frame
 * itself); *top is the data window's first row. */
static exr_result_t init_windows(exr_context_t ec, int part, const ut_image *img,
                                 const ut_write_opts *o, int32_t *top)
{
    exr_attr_box2i_t disp, data;
    exr_attr_v2f_t centre;
    const ut_image_origin *g = &o->origin;
    memset(&centre, 0, sizeof centre);
    data.min.x = g->placed ? g->x : 0;
    data.min.y = g->placed ? g->y : 0;
    data.max.x = data.min.x + img->width - 1;
    data.max.y = data.min.y + img->height - 1;
    disp.min.x = disp.min.y = 0;
    disp.max.x = g->placed ? g->full_width - 1 : data.max.x;
    disp.max.y = g->placed ? g->full_height - 1 : data.max.y;
    *top = data.min.y;
    return exr_initialize_required_attr(ec, part, &disp, &data, 1.0f, &centre, 1.0f,
                                        EXR_LINEORDER_INCREASING_Y, EXR_COMPRESSION_ZIP);
}

static ut_status write_exr_sink(const ut_image *img, const char *name, exr_sink *sink_in,
                                const ut_write_opts *o)
{
    ut_context *ctx = img->ctx;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_context_t ec = NULL;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    exr_pixel_type_t type = o->exr_float ? EXR_PIXEL_FLOAT : EXR_PIXEL_HALF;
    exr_sink sink = *sink_in;
    exr_result_t rv;
    ut_status st = UT_OK;
    const char *what = "start";
    bool have_enc = false;
    int part = 0, nch = ut__image_has_alpha(img->format) ? 4 : 3, c;
    int32_t lpc = 0, y0, y, top = 0;
    float *buf = NULL;
    static const char *const names[4] = {"R", "G", "B", "A"};

    sink.write_errno = 0;
    init.error_handler_fn = on_error;
    init.user_data = &sink;
    init.write_fn = on_write;
    rv = exr_start_write(&ec, name, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv == EXR_ERR_SUCCESS) {
        what = "header";
        rv = exr_add_part(ec, "rgba", EXR_STORAGE_SCANLINE, &part);
    }
    if (rv == EXR_ERR_SUCCESS)
        rv = init_windows(ec, part, img, o, &top);
    for (c = 0; c < nch && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ec, part, names[c], type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ec);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ec, part, &lpc);
    if (rv == EXR_ERR_SUCCESS && (lpc < 1 || lpc > 256))
        rv = EXR_ERR_UNKNOWN;
    if (rv != EXR_ERR_SUCCESS) {
        st = exr_fail(ctx, &sink, rv, what);
        goto done;
    }
    buf = ut__alloc(ctx, (size_t)img->width * 16 * (size_t)lpc);
    if (!buf) {
        st = ut__nomem(ctx, "an EXR chunk");
        goto done;
    }
    what = "pixels";
    /* One chunk of lpc rows at a time: interleaved RGBA floats, which the library packs into
     * the planar per-line layout of the file and converts to half where asked. */
    for (y0 = 0; y0 < img->height; y0 += lpc) {
        exr_chunk_info_t ci;
        rv = exr_write_scanline_chunk_info(ec, part, top + y0, &ci);
        if (rv == EXR_ERR_SUCCESS)
            rv = have_enc ? exr_encoding_update(ec, part, &ci, &enc)
                          : exr_encoding_initialize(ec, part, &ci, &enc);
        if (rv != EXR_ERR_SUCCESS)
            break;
        have_enc = true;
        if (ci.start_y != top + y0 || ci.height < 1 || ci.height > lpc || ci.width != img->width) {
            rv = EXR_ERR_UNKNOWN;
            break;
        }
        for (y = 0; y < ci.height; y++)
            ut__image_row_rgba(img, y0 + y, buf + (size_t)y * img->width * 4);
        for (c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int k = channel_index(ch->channel_name);
            if (k < 0) {
                rv = EXR_ERR_UNKNOWN;
                break;
            }
            ch->user_pixel_stride = 16;
            ch->user_line_stride = img->width * 16;
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_bytes_per_element = 4;
            ch->encode_from_ptr = (const uint8_t *)(buf + k);
        }
        if (rv == EXR_ERR_SUCCESS && y0 == 0)
            rv = exr_encoding_choose_default_routines(ec, part, &enc);
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_encoding_run(ec, part, &enc);
        if (rv != EXR_ERR_SUCCESS)
            break;
    }
    if (rv != EXR_ERR_SUCCESS)
        st = exr_fail(ctx, &sink, rv, what);
done:
    if (have_enc)
        exr_encoding_destroy(ec, &enc);
    /* exr_finish writes the chunk offset table: its result matters. */
    rv = exr_finish(&ec);
    if (st == UT_OK && rv != EXR_ERR_SUCCESS)
        st = exr_fail(ctx, &sink, rv, "offset table");
    ut__free(ctx, buf);
    *sink_in = sink;
    return st;
}
#endif
