/* src/io/image_file.c: the public image file calls: pick the codec by format or extension,
 * check the feature before any file is created, write through an atomic output file (temp +
 * rename, src/io/out.c) or encode to memory (the same codecs into a memory stream), and read
 * by extension (a file that is not what its extension says is a UT_ERR_PARSE naming it). */
#define _POSIX_C_SOURCE 200809L
#include "io.h"
#include "../core/image_impl.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *const expected_out = "(expected .png .exr .ppm .rgbx)";

ut_file_format ut_file_format_from_path(const char *path)
{
    if (!path)
        return UT_FILE_FORMAT_DEFAULT;
    if (ut__has_ext(path, "png")) return UT_FILE_FORMAT_PNG;
    if (ut__has_ext(path, "exr")) return UT_FILE_FORMAT_EXR;
    if (ut__has_ext(path, "ppm")) return UT_FILE_FORMAT_PPM;
    if (ut__has_ext(path, "rgbx")) return UT_FILE_FORMAT_RGBX;
    return UT_FILE_FORMAT_DEFAULT;
}

/* The extension of path for messages ("" if none). */
static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    return (!dot || (slash && dot < slash)) ? "" : dot;
}

static ut_status missing_feature(ut_context *ctx, const char *path, ut_feature f,
                                 const char *what)
{
    const char *pkg = ut_feature_package(f);
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s: %s needs %s: install %s (apt-get install %s) "
                    "and rebuild", path, what, f == UT_FEATURE_PNG ? "libpng" : "OpenEXR", pkg,
                    pkg);
}

/* The options of a write or encode checked: the format (from path's extension when unset)
 * known and built in, the PNG depth valid. */
static ut_status check_opts(ut_context *ctx, const char *path, ut_write_opts *o)
{
    if (o->format == UT_FILE_FORMAT_DEFAULT) {
        o->format = ut_file_format_from_path(path);
        if (o->format == UT_FILE_FORMAT_DEFAULT) {
            const char *ext = extension(path);
            if (!ext[0])
                return ut__fail(ctx, UT_ERR_ARG, "%s: no output extension %s", path,
                                expected_out);
            return ut__fail(ctx, UT_ERR_ARG, "%s: unknown output extension '%s' %s", path, ext,
                            expected_out);
        }
    } else if (o->format < UT_FILE_FORMAT_PNG || o->format > UT_FILE_FORMAT_RGBX) {
        return ut__fail(ctx, UT_ERR_RANGE, "%s: format is %d, not a ut_file_format", path,
                        (int)o->format);
    }
    if (o->format == UT_FILE_FORMAT_PNG) {
        if (!ut_feature_available(UT_FEATURE_PNG))
            return missing_feature(ctx, path, UT_FEATURE_PNG, "PNG output");
        if (o->png_bits != 0 && o->png_bits != 8 && o->png_bits != 16)
            return ut__fail(ctx, UT_ERR_RANGE, "%s: png_bits is %d, expected 8 or 16", path,
                            o->png_bits);
        if (o->png_level != UT_PNG_LEVEL_STORE && (o->png_level < 0 || o->png_level > 9))
            return ut__fail(ctx, UT_ERR_RANGE, "%s: png_level is %d, expected 1..9 (0: the "
                            "default) or UT_PNG_LEVEL_STORE", path, o->png_level);
    }
    if (o->format == UT_FILE_FORMAT_EXR && !ut_feature_available(UT_FEATURE_EXR))
        return missing_feature(ctx, path, UT_FEATURE_EXR, "EXR output");
    return UT_OK;
}

ut_status ut_image_encode(const ut_image *img, const ut_write_opts *opts, void **data,
                          size_t *size)
{
    ut_write_opts o;
    ut_context *ctx;
    ut_status st;
    char *mem = NULL;
    size_t n = 0;
    FILE *fp;
    if (data)
        *data = NULL;
    if (size)
        *size = 0;
    if (!img)
        return UT_ERR_ARG;
    ctx = img->ctx;
    if (!opts || !data || !size)
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_encode: NULL argument");
    o = *opts;
    if (o.format == UT_FILE_FORMAT_DEFAULT)
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_encode: opts.format must name the format");
    if ((st = check_opts(ctx, "ut_image_encode", &o)) != UT_OK ||
        (o.origin.placed && (st = ut__origin_check(ctx, &o.origin, img->width,
                                                   img->height)) != UT_OK))
        return st;
    if (o.format == UT_FILE_FORMAT_EXR)
        return ut__encode_exr(img, &o, (unsigned char **)data, size);
    if (!(fp = open_memstream(&mem, &n)))
        return ut__fail(ctx, UT_ERR_NOMEM, "ut_image_encode: no memory stream: %s",
                        strerror(errno));
    st = o.format == UT_FILE_FORMAT_PNG ? ut__write_png(img, fp, &o)
         : o.format == UT_FILE_FORMAT_PPM ? ut__write_ppm(img, fp, &o)
                                          : ut__write_rgbx(img, fp, &o);
    if (fclose(fp) != 0 && st == UT_OK)
        st = ut__fail(ctx, UT_ERR_NOMEM, "ut_image_encode: the memory stream failed");
    if (st == UT_OK) {              /* into the context's allocator, as the caller frees it */
        if (!(*data = ut__alloc(ctx, n ? n : 1)))
            st = ut__nomem(ctx, "the encoded image");
        else {
            memcpy(*data, mem, n);
            *size = n;
        }
    }
    free(mem);
    return st;
}

void ut_buffer_free(ut_context *ctx, void *data)
{
    if (ctx)
        ut__free(ctx, data);
}

ut_status ut_image_write(const ut_image *img, const char *path, const ut_write_opts *opts)
{
    ut_write_opts o;
    ut_context *ctx;
    ut__outfile of;
    ut_status st;
    void (*log_fn)(void *, const char *);
    if (!img)
        return UT_ERR_ARG;
    ctx = img->ctx;
    if (!path || !path[0])
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_write: path is NULL or empty");
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if ((st = check_opts(ctx, path, &o)) != UT_OK)
        return st;
    if (o.origin.placed && ut__origin_check(ctx, &o.origin, img->width, img->height) != UT_OK) {
        char msg[UT__ERR_CAP];
        ut__error_take(ctx, msg, sizeof msg);
        return ut__fail(ctx, UT_ERR_RANGE, "%s: %s", path, msg);
    }
    if ((st = ut__out_open(ctx, path, &o, &of)) != UT_OK)
        return st;
    /* The codecs record messages without the path; the log hook should see only the final
     * "PATH: ..." message, so it is held back while they run (one thread per context). */
    log_fn = ctx->log_fn;
    ctx->log_fn = NULL;
    switch (o.format) {
    case UT_FILE_FORMAT_PNG: st = ut__write_png(img, of.fp, &o); break;
    case UT_FILE_FORMAT_EXR: st = ut__write_exr(img, of.tmp, &o); break;
    case UT_FILE_FORMAT_PPM: st = ut__write_ppm(img, of.fp, &o); break;
    default: st = ut__write_rgbx(img, of.fp, &o); break;
    }
    ctx->log_fn = log_fn;
    if (st != UT_OK) {
        char msg[UT__ERR_CAP];
        ut__error_take(ctx, msg, sizeof msg);
        ut__out_abort(&of);
        return ut__fail(ctx, st, "%s: %s", path, msg);
    }
    return ut__out_commit(&of);
}

static ut_status read_image(ut_context *ctx, const char *path, ut_image **out,
                            ut_image_origin *origin)
{
    char *data = NULL;
    size_t n = 0;
    ut_status st;
    ut_file_format f;
    if (!out)
        return ctx ? ut__fail(ctx, UT_ERR_ARG, "ut_image_read: out is NULL") : UT_ERR_ARG;
    *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    if (!path || !path[0])
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_read: path is NULL or empty");
    f = ut_file_format_from_path(path);
    switch (f) {
    case UT_FILE_FORMAT_PNG:
        if (!ut_feature_available(UT_FEATURE_PNG))
            return missing_feature(ctx, path, UT_FEATURE_PNG, "PNG input");
        break;
    case UT_FILE_FORMAT_EXR:
        if (!ut_feature_available(UT_FEATURE_EXR))
            return missing_feature(ctx, path, UT_FEATURE_EXR, "EXR input");
        return ut__read_exr(ctx, path, out, origin);
    case UT_FILE_FORMAT_PPM:
        break;
    case UT_FILE_FORMAT_RGBX:
        return ut__fail(ctx, UT_ERR_ARG, "%s: raw RGBx files have no header: read them with "
                        "ut_image_read_rgbx and the size", path);
    default:
        return ut__fail(ctx, UT_ERR_ARG, "%s: unknown image extension '%s' (expected .png .exr "
                        ".ppm)", path, extension(path));
    }
    if ((st = ut__read_file(ctx, path, &data, &n)) != UT_OK)
        return st;
    if (f == UT_FILE_FORMAT_PNG)
        st = ut__read_png(ctx, path, (const unsigned char *)data, n, out, origin);
    else
        st = ut__read_ppm(ctx, path, (const unsigned char *)data, n, out, origin);
    ut__free(ctx, data);
    return st;
}

ut_status ut_image_read(ut_context *ctx, const char *path, ut_image **out)
{
    return read_image(ctx, path, out, NULL);
}

ut_status ut_image_read_origin(ut_context *ctx, const char *path, ut_image **out,
                               ut_image_origin *origin)
{
    ut_status st;
    if (!origin) {
        if (out)
            *out = NULL;
        return ctx ? ut__fail(ctx, UT_ERR_ARG, "ut_image_read_origin: origin is NULL")
                   : UT_ERR_ARG;
    }
    memset(origin, 0, sizeof *origin);
    if ((st = read_image(ctx, path, out, origin)) != UT_OK)
        memset(origin, 0, sizeof *origin);
    return st;
}

ut_status ut_image_read_rgbx(ut_context *ctx, const char *path, int width, int height,
                             ut_image **out)
{
    struct stat sb;
    char *data = NULL;
    size_t n = 0, want, i;
    ut_image *img = NULL;
    ut_status st;
    if (!out)
        return ctx ? ut__fail(ctx, UT_ERR_ARG, "ut_image_read_rgbx: out is NULL") : UT_ERR_ARG;
    *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    if (!path || !path[0])
        return ut__fail(ctx, UT_ERR_ARG, "ut_image_read_rgbx: path is NULL or empty");
    if (width < 1 || width > 65536 || height < 1 || height > 65536)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: size %d x %d outside 1..65536", path, width,
                        height);
    if ((uint64_t)width * (uint64_t)height * 4 > (size_t)-1)
        return ut__fail(ctx, UT_ERR_NOMEM, "%s: %d x %d does not fit in memory", path, width,
                        height);
    want = (size_t)width * (size_t)height * 4;
    /* Check the size before reading a wrong file whole. */
    if (stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && (uint64_t)sb.st_size != want)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: expected %zu bytes of raw RGBx data (%d x %d x "
                        "4), found %lld", path, want, width, height, (long long)sb.st_size);
    if ((st = ut__read_file(ctx, path, &data, &n)) != UT_OK)
        return st;
    if (n != want) {
        ut__free(ctx, data);
        return ut__fail(ctx, UT_ERR_PARSE, "%s: expected %zu bytes of raw RGBx data (%d x %d x "
                        "4), found %zu", path, want, width, height, n);
    }
    if ((st = ut_image_create(ctx, width, height, UT_PIXEL_FORMAT_RGBA8, &img)) != UT_OK) {
        ut__free(ctx, data);
        return st;
    }
    /* The x byte is padding, not alpha: the image is opaque. */
    memcpy(img->data, data, want);
    for (i = 3; i < want; i += 4)
        img->data[i] = 255;
    ut__free(ctx, data);
    *out = img;
    return UT_OK;
}
