/* src/io/wr_svg.c: a line set as SVG 1.1 text (docs/formats.md, "SVG output"): plain text
 * that any browser or vector editor reads and no library writes.  Fixed formatting (%.6f
 * for coordinates, integer 0..255 channels), so the same set always gives the same bytes;
 * written atomically through out.c. */
#include "io.h"
#include <errno.h>
#include <math.h>
#include <string.h>

static int byte_of(float c)
{
    double v = c > 0 ? (c < 1 ? c : 1) : 0;      /* NaN -> 0 */
    return (int)floor(v * 255 + 0.5);
}

static int svg_body(FILE *fp, const ut_line_set *s)
{
    size_t i;
    if (fprintf(fp, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                    "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
                    "width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n"
                    "<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" "
                    "fill=\"rgb(%d,%d,%d)\"/>\n"
                    "<g fill=\"none\" stroke-width=\"1\" stroke-linecap=\"round\">\n",
                s->width, s->height, s->width, s->height, s->width, s->height,
                byte_of(s->background[0]), byte_of(s->background[1]),
                byte_of(s->background[2])) < 0)
        return -1;
    for (i = 0; i < s->n; i++) {
        const ut_line2d *l = &s->lines[i];
        if (!isfinite(l->x0) || !isfinite(l->y0) || !isfinite(l->x1) || !isfinite(l->y1))
            continue;
        if (fprintf(fp, "<line x1=\"%.6f\" y1=\"%.6f\" x2=\"%.6f\" y2=\"%.6f\" "
                        "stroke=\"rgb(%d,%d,%d)\"/>\n",
                    l->x0, l->y0, l->x1, l->y1, byte_of(l->rgb[0]), byte_of(l->rgb[1]),
                    byte_of(l->rgb[2])) < 0)
            return -1;
    }
    return fprintf(fp, "</g>\n</svg>\n") < 0 ? -1 : 0;
}

ut_status ut_line_set_write_svg(ut_context *ctx, const ut_line_set *s, const char *path,
                                const ut_write_opts *opts)
{
    ut__outfile of;
    ut_status st;
    if (!ctx || !s || !path || (s->n && !s->lines))
        return ut__fail(ctx, UT_ERR_ARG, "ut_line_set_write_svg: NULL argument");
    if ((st = ut__out_open(ctx, path, opts, &of)) != UT_OK)
        return st;
    if (svg_body(of.fp, s) != 0) {
        int e = errno ? errno : EIO;
        ut__out_abort(&of);
        return ut__fail(ctx, UT_ERR_IO, "%s: cannot write: %s", path, strerror(e));
    }
    return ut__out_commit(&of);
}
