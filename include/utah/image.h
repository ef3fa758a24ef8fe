/* utah/image.h: images, their files (PNG, OpenEXR, PPM, raw RGBx) and image difference.
 * Row 0 is the top row; pixel (x, y) covers [x, x+1) x [y, y+1).  Colour is linear RGB in
 * [0, 1]; 8-bit values are round(clamp(c) * 255) (DESIGN.md, "Coordinates and images"). */
#ifndef UTAH_IMAGE_H
#define UTAH_IMAGE_H
#include "core.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef enum ut_pixel_format {
    UT_PIXEL_FORMAT_DEFAULT = 0, /* in ut_image_create: RGBA8 */
    UT_PIXEL_FORMAT_RGBA8, /* 4 bytes: R, G, B, A */
    UT_PIXEL_FORMAT_RGB555, /* uint16: 0RRRRRGGGGGBBBBB (bit 15 unused) */
    UT_PIXEL_FORMAT_RGB565, /* uint16: RRRRRGGGGGGBBBBB */
    UT_PIXEL_FORMAT_RGBAF32, /* 4 floats: linear R, G, B, A (the "rgbf32" format, with alpha) */
    UT_PIXEL_FORMAT_DEPTH32F /* 1 float: depth, smaller is nearer */
} ut_pixel_format;

/* Opaque image; row y starts y * stride bytes after row 0 (stride = width * bytes per pixel
 * for images utah allocates, possibly more for wrapped ones). */
typedef struct ut_image ut_image;

/* A width x height image of format fmt, cleared to zero.  1 <= width, height <= 65536 and
 * width * height * pixel size must fit in memory, else UT_ERR_RANGE / UT_ERR_NOMEM. */
ut_status ut_image_create(ut_context *ctx, int width, int height, ut_pixel_format fmt,
                          ut_image **out);
/* An image over the caller's own pixel buffer (a window's, a texture upload's, OSMesa
 * style): width x height of fmt, row y at pixels + y * stride (stride 0: width * pixel size;
 * at least that, a multiple of the channel size, pixels aligned to it, else UT_ERR_RANGE).
 * Nothing is copied or cleared; the buffer must outlive the image, and ut_image_free leaves
 * it alone.  Every image call works on it; ut_render draws into it (through a contiguous
 * copy when the stride pads the rows, so a failed render leaves the buffer as it was). */
ut_status ut_image_wrap(ut_context *ctx, int width, int height, ut_pixel_format fmt,
                        void *pixels, size_t stride, ut_image **out);
void      ut_image_free(ut_image *img);                  /* NULL: no-op */
/* The image's size, format, row stride and pixels; for a NULL img: 0, 0,
 * UT_PIXEL_FORMAT_DEFAULT, 0 and NULL. */
int       ut_image_width(const ut_image *img);
int       ut_image_height(const ut_image *img);
ut_pixel_format ut_image_format(const ut_image *img);
size_t    ut_image_pixel_size(ut_pixel_format fmt);      /* bytes per pixel; 0 if unknown */
size_t    ut_image_stride(const ut_image *img);          /* bytes per row */
void     *ut_image_data(ut_image *img);                  /* row 0 first */
const void *ut_image_cdata(const ut_image *img);
/* Read pixel (x, y) as linear RGBA floats (8-bit and packed formats expanded: 5-bit c maps
 * to (c << 3 | c >> 2) / 255, replicating the high bits; depth gives (d, d, d, 1)).
 * Out-of-range x, y (or a NULL img) give (0, 0, 0, 0); a NULL rgba: no-op. */
void      ut_image_get(const ut_image *img, int x, int y, float rgba[4]);
/* Store linear RGBA (clamped to [0, 1] and rounded for integer formats).  Out of range, or
 * img or rgba NULL: no-op. */
void      ut_image_set(ut_image *img, int x, int y, const float rgba[4]);
/* Fill every pixel with rgba (img or rgba NULL: no-op). */
void      ut_image_fill(ut_image *img, const float rgba[4]);
/* A new image of format fmt holding img's pixels converted by ut_image_get/ut_image_set. */
ut_status ut_image_convert(const ut_image *img, ut_pixel_format fmt, ut_image **out);

/* ---- files ---- */
typedef enum ut_file_format {
    UT_FILE_FORMAT_DEFAULT =
        0, /* from the path's extension: .png .exr .ppm .rgbx (case-insensitive) */
    UT_FILE_FORMAT_PNG,
    UT_FILE_FORMAT_EXR,
    UT_FILE_FORMAT_PPM,
    UT_FILE_FORMAT_RGBX
} ut_file_format;

/* The format a path's extension names; UT_FILE_FORMAT_DEFAULT if none is known. */
ut_file_format ut_file_format_from_path(const char *path);

#define UT_PNG_LEVEL_DEFAULT 1     /* utah's own deflate: the fastest that compresses, about
                                      as small as zlib's level 1 on rendered images
                                      (docs/formats.md) */
#define UT_PNG_LEVEL_STORE   (-1)  /* png_level for zlib level 0 */

/* Where an image lies in a larger frame (a part made by ut_render_opts.region): its pixel
 * (0, 0) is pixel (x, y) of a full_width x full_height frame.  placed false: the file says
 * nothing of a frame (the image is a whole one).  full_width and full_height are 0 where the
 * file gives only the offset (a PNG oFFs chunk without utah's text; docs/formats.md). */
typedef struct ut_image_origin {
    bool placed;
    int  x, y;                     /* px, the frame's top-left pixel is (0, 0) */
    int  full_width, full_height;  /* px */
} ut_image_origin;

typedef struct ut_write_opts {
    ut_file_format format;  /* 0 -> from the extension; unknown extension -> UT_ERR_ARG */
    int  png_bits;          /* 0 -> 8; or 16 */
    int  png_level;         /* 0 -> UT_PNG_LEVEL_DEFAULT; 1: utah's deflate (rows filtered
                               Up, runs and repeats); 2..9: zlib's level, rows unfiltered
                               up to 3, adaptively filtered (libpng's choice per row) from
                               4 on; UT_PNG_LEVEL_STORE for zlib level 0 (stored,
                               uncompressed); other values UT_ERR_RANGE */
    bool exr_float;         /* false: EXR channels are half; true: 32-bit float */
    bool srgb;              /* encode 8/16-bit outputs with the sRGB curve (default linear) */
    bool png_alpha;         /* write RGBA PNG (default RGB) */
    bool premultiplied;     /* the colours are premultiplied by alpha (ut_render's alpha
                               option): PNG, whose alpha is straight, divides them by it
                               (alpha 0: black); EXR, premultiplied by convention, and the
                               raw formats store them as they are */
    /* A part of a frame (origin.placed): EXR writes it as the data window inside the
     * frame's display window, PNG as an oFFs chunk and a "utah-region" text chunk, PPM as a
     * "# utah-region" comment (docs/formats.md, "Partial images"); raw RGBx holds no
     * metadata.  The image must lie inside the frame (1..65536 each way), else
     * UT_ERR_RANGE naming "origin". */
    ut_image_origin origin;
    bool force;             /* replace an existing file at path that is not writable (this
                               user may not write it, or no one has its write bit); without
                               it such a file is left alone and the write is UT_ERR_IO */
    /* The temporary-file hook: called with the temporary's path right after it is created,
     * and with NULL once it has been renamed over path or removed, so that a program can
     * remove it when it is killed mid-write (a signal handler keeps a copy of the path: the
     * string is valid only during the call).  The calling thread's signals are blocked from
     * just before the file is created until the first call returns, and the context's
     * worker threads block every signal, so no handler runs while the file exists and the
     * hook has not been told.  Other threads of the process (the caller's own, an OpenCL
     * driver's) may still take a signal sent to the process: block it in them.  NULL: no
     * hook. */
    void (*temp_fn)(void *user, const char *tmp_path);
    void  *temp_user;
} ut_write_opts;

/* Write img to path.  The data goes to a temporary file ".NAME.tmp-XXXXXX" in the same
 * directory (NAME shortened so that the temporary's name fits the directory's NAME_MAX: any
 * legal output name works), which is renamed over path only when complete: on any failure
 * nothing is left behind and an existing file at path is untouched.  A new file gets the
 * mode 0666 less the umask; a replaced one keeps its permission bits; one that is not
 * writable is not replaced unless opts->force (UT_ERR_IO naming it).  PNG needs
 * UT_FEATURE_PNG and EXR UT_FEATURE_EXR, else UT_ERR_UNSUPPORTED naming the package.  opts
 * may be NULL. */
ut_status ut_image_write(const ut_image *img, const char *path, const ut_write_opts *opts);
/* The bytes ut_image_write would put in a file of opts->format (which must be set), into
 * *data (*size bytes) from the image's context's allocator: free them with ut_buffer_free.
 * The same features are needed (UT_ERR_UNSUPPORTED otherwise); on failure *data is NULL. */
ut_status ut_image_encode(const ut_image *img, const ut_write_opts *opts, void **data,
                          size_t *size);
/* Free data from ut_image_encode; ctx must be the image's context (data NULL: no-op; ctx
 * NULL: nothing is freed). */
void      ut_buffer_free(ut_context *ctx, void *data);

/* Read a PNG (8/16 bit, grey/RGB/RGBA/palette), EXR (any RGB(A) half/float/uint scanline or
 * tiled image) or binary PPM (P6, maxval 1..65535) file.  The result is RGBA8 for 8-bit PNG
 * and PPM with maxval 255, else RGBAF32.  Raw .rgbx has no header: read it with
 * ut_image_read_rgbx and the size. */
ut_status ut_image_read(ut_context *ctx, const char *path, ut_image **out);
/* ut_image_read, and where the file places the image in a frame: an EXR's data window within
 * its display window (placed where the display window is 1..65536 a side and the offset
 * within 65536 each way; the image is its data window), a PNG's "utah-region"
 * text and oFFs chunks (which must agree), a PPM's "# utah-region" comment; origin->placed
 * is false where the file says nothing.  Malformed utah-region metadata is UT_ERR_PARSE
 * naming it.  origin is zeroed first (and left so on failure). */
ut_status ut_image_read_origin(ut_context *ctx, const char *path, ut_image **out,
                               ut_image_origin *origin);
ut_status ut_image_read_rgbx(ut_context *ctx, const char *path, int width, int height,
                             ut_image **out);

/* ---- difference ---- */
typedef struct ut_diff {
    double rmse[4], max_abs[4];  /* per channel R, G, B, A, in [0, 1] units */
    double rmse_all, max_abs_all;/* over the compared channels together */
    double psnr;                 /* 20 log10(1 / rmse_all) dB; INFINITY when equal */
    int    channels;             /* 3, or 4 when both images carry alpha */
    size_t pixels_differing;     /* pixels with any channel differing by more than 1/510 */
    int    worst_x, worst_y;     /* where max_abs_all occurs (first such pixel in scan order) */
} ut_diff;
/* Compare a and b pixel by pixel as linear floats.  Sizes must be equal (else UT_ERR_ARG,
 * recorded on a's context).
 * Alpha is compared only when both formats have it (RGBA8 and RGBAF32). */
ut_status ut_image_diff(const ut_image *a, const ut_image *b, ut_diff *out);

#ifdef __cplusplus
}
#endif
#endif
