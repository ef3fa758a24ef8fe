/* src/io/origin.c: the "utah-region" text that places a PNG or PPM part in its frame
 * (docs/formats.md, "Partial images"): "full W H region X0 Y0 X1 Y1", decimal numbers
 * separated by single spaces, X1 and Y1 exclusive.  The parser reads only the n bytes it is
 * given and accepts nothing but that exact shape. */
#include "io.h"
#include <stdio.h>
#include <string.h>

void ut__origin_text(const ut_image_origin *o, int w, int h, char *buf)
{
    snprintf(buf, UT__ORIGIN_TEXT_CAP, "full %d %d region %d %d %d %d", o->full_width,
             o->full_height, o->x, o->y, o->x + w, o->y + h);
}

/* A decimal number 0..65536 (at most 5 digits, no sign) at s[*i], then stop or one space. */
static bool number(const char *s, size_t n, size_t *i, bool last, long *out)
{
    size_t start = *i;
    long v = 0;
    while (*i < n && s[*i] >= '0' && s[*i] <= '9' && *i - start < 5)
        v = v * 10 + (s[(*i)++] - '0');
    if (*i == start || v > 65536)
        return false;
    *out = v;
    if (last)
        return *i == n;
    return *i < n && s[(*i)++] == ' ';
}

/* The literal word w and one space at s[*i]. */
static bool word(const char *s, size_t n, size_t *i, const char *w)
{
    size_t k = strlen(w);
    if (n - *i < k + 1 || memcmp(s + *i, w, k) != 0 || s[*i + k] != ' ')
        return false;
    *i += k + 1;
    return true;
}

bool ut__origin_parse(const char *s, size_t n, int w, int h, ut_image_origin *o)
{
    long v[6];
    size_t i = 0;
    int k;
    if (!word(s, n, &i, "full"))
        return false;
    for (k = 0; k < 2; k++)
        if (!number(s, n, &i, false, &v[k]))
            return false;
    if (!word(s, n, &i, "region"))
        return false;
    for (k = 2; k < 6; k++)
        if (!number(s, n, &i, k == 5, &v[k]))
            return false;
    if (v[0] < 1 || v[1] < 1 || v[4] > v[0] || v[5] > v[1] || v[4] - v[2] != w ||
        v[5] - v[3] != h)
        return false;
    memset(o, 0, sizeof *o);
    o->placed = true;
    o->full_width = (int)v[0];
    o->full_height = (int)v[1];
    o->x = (int)v[2];
    o->y = (int)v[3];
    return true;
}

ut_status ut__origin_check(ut_context *ctx, const ut_image_origin *o, int w, int h)
{
    if (o->full_width < 1 || o->full_height < 1 || o->full_width > 65536 ||
        o->full_height > 65536 || o->x < 0 || o->y < 0 || o->x > o->full_width - w ||
        o->y > o->full_height - h)
        return ut__fail(ctx, UT_ERR_RANGE, "origin: a %d x %d image at (%d, %d) does not lie "
                        "inside a %d x %d frame", w, h, o->x, o->y, o->full_width,
                        o->full_height);
    return UT_OK;
}
