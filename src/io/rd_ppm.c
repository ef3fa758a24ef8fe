/* src/io/rd_ppm.c: binary PPM (P6) input from memory (netpbm's ppm(5)): "P6", width, height
 * and maxval (1..65535) separated by whitespace and '#' comments, then exactly one whitespace
 * byte and W * H * 3 samples (1 byte each below 256, else 2 bytes big-endian).  maxval 255
 * gives RGBA8 (exact bytes); any other gives RGBAF32 holding sample / maxval.  Every read is
 * bounds-checked; bytes after the first image are ignored (ppm(5) allows several images). */
#include "io.h"
#include "../core/image_impl.h"
#include <string.h>

typedef struct ppm_cur {
    ut_context          *ctx;
    const char          *name;
    const unsigned char *p, *end;
    int                  line;
    const unsigned char *meta;     /* the text after "# utah-region ", or NULL */
    size_t               meta_n;
    int                  meta_line, n_meta;
} ppm_cur;

static const char meta_key[] = "# utah-region ";

static bool is_space(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skip whitespace and comments (a '#' runs to the end of its line). */
static void skip_blanks(ppm_cur *c)
{
    while (c->p < c->end) {
        if (*c->p == '#') {
            const unsigned char *start = c->p;
            size_t k = sizeof meta_key - 1;
            while (c->p < c->end && *c->p != '\n')
                c->p++;
            if ((size_t)(c->p - start) >= k && !memcmp(start, meta_key, k)) {
                c->meta = start + k;
                c->meta_n = (size_t)(c->p - start) - k;
                if (c->meta_n && c->meta[c->meta_n - 1] == '\r')
                    c->meta_n--;
                c->meta_line = c->line;
                c->n_meta++;
            }
        } else if (is_space(*c->p)) {
            if (*c->p == '\n')
                c->line++;
            c->p++;
        } else {
            break;
        }
    }
}

static ut_status found_fail(ppm_cur *c, const char *what)
{
    char found[32];
    size_t k = 0;
    if (c->p >= c->end) {
        snprintf(found, sizeof found, "end of file");
    } else {
        found[k++] = '\'';
        while (c->p + k - 1 < c->end && k < 12 && !is_space(c->p[k - 1])) {
            unsigned char ch = c->p[k - 1];
            found[k] = (ch >= 32 && ch < 127) ? (char)ch : '?';
            k++;
        }
        found[k++] = '\'';
        found[k] = '\0';
    }
    return ut__fail(c->ctx, UT_ERR_PARSE, "%s:%d: expected %s, found %s", c->name, c->line,
                    what, found);
}

/* A decimal header field in [lo, hi]; above hi is UT_ERR_RANGE when range_err (sizes). */
static ut_status header_int(ppm_cur *c, const char *what, long lo, long hi, bool range_err,
                            long *out)
{
    long v = 0;
    const unsigned char *start;
    skip_blanks(c);
    start = c->p;
    while (c->p < c->end && *c->p >= '0' && *c->p <= '9') {
        if (v <= 100000000L)                   /* far above any limit; no overflow */
            v = v * 10 + (*c->p - '0');
        c->p++;
    }
    if (c->p == start || (c->p < c->end && !is_space(*c->p) && *c->p != '#')) {
        c->p = start;
        return found_fail(c, what);
    }
    if (v < lo || v > hi) {
        bool huge = v > 100000000L;
        return ut__fail(c->ctx, v > hi && range_err ? UT_ERR_RANGE : UT_ERR_PARSE,
                        "%s:%d: expected %s in %ld..%ld, found %s%ld", c->name, c->line, what,
                        lo, hi, huge ? "more than " : "", huge ? 100000000L : v);
    }
    *out = v;
    return UT_OK;
}

/* The header's "# utah-region" comment (one at most) into origin, when asked. */
static ut_status read_meta(ppm_cur *c, long w, long h, ut_image_origin *origin)
{
    if (!c->n_meta || !origin)
        return UT_OK;
    if (c->n_meta > 1)
        return ut__fail(c->ctx, UT_ERR_PARSE, "%s:%d: expected one '# utah-region' comment, "
                        "found %d", c->name, c->meta_line, c->n_meta);
    if (!ut__origin_parse((const char *)c->meta, c->meta_n, (int)w, (int)h, origin))
        return ut__fail(c->ctx, UT_ERR_PARSE, "%s:%d: expected 'full W H region X0 Y0 X1 Y1' "
                        "(a %ld x %ld region inside the frame) after '# utah-region', found "
                        "'%.*s'", c->name, c->meta_line, w, h,
                        (int)(c->meta_n > 60 ? 60 : c->meta_n), (const char *)c->meta);
    return UT_OK;
}

ut_status ut__read_ppm(ut_context *ctx, const char *name, const unsigned char *data, size_t n,
                       ut_image **out, ut_image_origin *origin)
{
    ppm_cur c;
    long w, h, maxval;
    uint64_t need, npx;
    size_t left, i, bps;
    ut_image *img = NULL;
    ut_status st;
    *out = NULL;
    c.ctx = ctx;
    c.name = name;
    c.p = data;
    c.end = data + n;
    c.line = 1;
    c.meta = NULL;
    c.meta_n = 0;
    c.meta_line = c.n_meta = 0;
    if (n < 2 || data[0] != 'P' || data[1] != '6') {
        if (n >= 2 && data[0] == 'P' && data[1] >= '1' && data[1] <= '5')
            return ut__fail(ctx, UT_ERR_PARSE, "%s:1: expected the binary PPM magic number "
                            "P6, found P%c (only P6 is read)", name, data[1]);
        return found_fail(&c, "the PPM magic number P6");
    }
    c.p += 2;
    if (c.p < c.end && !is_space(*c.p) && *c.p != '#')
        return found_fail(&c, "whitespace after P6");
    if ((st = header_int(&c, "a width", 1, 65536, true, &w)) != UT_OK ||
        (st = header_int(&c, "a height", 1, 65536, true, &h)) != UT_OK ||
        (st = header_int(&c, "a maxval", 1, 65535, false, &maxval)) != UT_OK)
        return st;
    /* Exactly one whitespace byte ends the header (header_int stopped on it or on '#'). */
    if (c.p >= c.end || !is_space(*c.p))
        return found_fail(&c, "one whitespace byte after the maxval");
    c.p++;
    if ((st = read_meta(&c, w, h, origin)) != UT_OK)
        return st;
    npx = (uint64_t)w * (uint64_t)h;
    if (npx > UT__MAX_READ_PIXELS)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: %ld x %ld pixels is more than this build reads",
                        name, w, h);
    bps = maxval < 256 ? 1 : 2;
    need = npx * 3 * bps;
    left = (size_t)(c.end - c.p);
    if ((uint64_t)left < need)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: expected %llu bytes of pixel data, found %zu",
                        name, (unsigned long long)need, left);
    st = ut_image_create(ctx, (int)w, (int)h,
                         maxval == 255 ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32, &img);
    if (st != UT_OK)
        return st;
    if (maxval == 255) {
        for (i = 0; i < (size_t)npx; i++) {
            memcpy(img->data + 4 * i, c.p + 3 * i, 3);
            img->data[4 * i + 3] = 255;
        }
    } else {
        float *f = (float *)(void *)img->data;
        const unsigned char *s = c.p;
        for (i = 0; i < (size_t)npx * 3; i++) {
            long v = bps == 1 ? s[i] : (long)s[2 * i] << 8 | s[2 * i + 1];
            if (v > maxval) {
                size_t px = i / 3;
                ut_image_free(img);
                return ut__fail(ctx, UT_ERR_PARSE, "%s: sample %ld of pixel (%zu, %zu) exceeds "
                                "the maxval %ld", name, v, px % (size_t)w, px / (size_t)w,
                                maxval);
            }
            f[i / 3 * 4 + i % 3] = (float)((double)v / (double)maxval);
        }
        for (i = 0; i < (size_t)npx; i++)
            f[4 * i + 3] = 1.0f;
    }
    *out = img;
    return UT_OK;
}
