/* tools/cli_parse.c: the values of the command line's options: integers, numbers, comma
 * lists, transforms, ranges and memory sizes.  Each returns false on anything it does not
 * take whole (the caller says what it expected). */
#include "cli.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

bool parse_int(const char *s, long lo, long hi, int *out)
{
    char *e;
    long v;
    if (!s || !*s)
        return false;
    errno = 0;
    v = strtol(s, &e, 10);
    if (*e || errno || v < lo || v > hi)
        return false;
    *out = (int)v;
    return true;
}

bool parse_num(const char *s, double *out)
{
    char *e;
    double v;
    if (!s || !*s)
        return false;
    errno = 0;
    v = strtod(s, &e);
    if (*e || errno || !isfinite(v))
        return false;
    *out = v;
    return true;
}

/* "a,b,c" (n numbers separated by commas) */
bool parse_list(const char *s, double *v, int n)
{
    char buf[256], *tok, *save = NULL;
    int i = 0;
    if (!s || strlen(s) >= sizeof buf)
        return false;
    strcpy(buf, s);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (i >= n || !parse_num(tok, &v[i]))
            return false;
        i++;
    }
    return i == n;
}

/* One transform flag into m: --rotate x:DEG | AX,AY,AZ:DEG, --translate X,Y,Z,
 * --scale S | X,Y,Z, --shear XY,XZ,YX,YZ,ZX,ZY. */
bool parse_xf(const char *flag, const char *v, ut_mat4d *m)
{
    double a[6];
    if (!v)
        return false;
    if (!strcmp(flag, "--translate")) {
        if (!parse_list(v, a, 3))
            return false;
        *m = ut_m4d_translate(a[0], a[1], a[2]);
    } else if (!strcmp(flag, "--scale")) {
        if (parse_list(v, a, 1))
            a[1] = a[2] = a[0];
        else if (!parse_list(v, a, 3))
            return false;
        *m = ut_m4d_scale(a[0], a[1], a[2]);
    } else if (!strcmp(flag, "--shear")) {
        if (!parse_list(v, a, 6))
            return false;
        *m = ut_m4d_shear(a[0], a[1], a[2], a[3], a[4], a[5]);
    } else {
        const char *colon = strrchr(v, ':');
        char axis[200];
        double deg;
        if (!colon || (size_t)(colon - v) >= sizeof axis || !parse_num(colon + 1, &deg))
            return false;
        memcpy(axis, v, (size_t)(colon - v));
        axis[colon - v] = '\0';
        if (!strcmp(axis, "x")) *m = ut_m4d_rotate_x(deg);
        else if (!strcmp(axis, "y")) *m = ut_m4d_rotate_y(deg);
        else if (!strcmp(axis, "z")) *m = ut_m4d_rotate_z(deg);
        else if (parse_list(axis, a, 3) && (a[0] != 0 || a[1] != 0 || a[2] != 0))
            *m = ut_m4d_rotate_axis(ut_v3d(a[0], a[1], a[2]), deg);
        else
            return false;
    }
    return true;
}

/* --range LO:HI, 0 <= LO < HI <= 255 */
bool parse_range(const char *v, int *lo_out, int *hi_out)
{
    char *end = NULL;
    long lo = v ? strtol(v, &end, 10) : -1, hi = -1;
    if (end && *end == ':')
        hi = strtol(end + 1, &end, 10);
    if (!end || *end || lo < 0 || lo >= hi || hi > 255)
        return false;
    *lo_out = (int)lo;
    *hi_out = (int)hi;
    return true;
}

/* A memory size: a number of bytes with an optional K, M, G or T (binary, "iB" or "B"
 * after it allowed), at least 1 MiB; "none" is (size_t)-1. */
bool parse_size(const char *s, size_t *out)
{
    double v, unit = 1;
    char *end;
    if (!s)
        return false;
    if (!strcmp(s, "none")) {
        *out = (size_t)-1;
        return true;
    }
    v = strtod(s, &end);
    if (end == s || !(v > 0))
        return false;
    switch (*end) {
    case 'K': case 'k': unit = 1024.0; end++; break;
    case 'M': case 'm': unit = 1048576.0; end++; break;
    case 'G': case 'g': unit = 1073741824.0; end++; break;
    case 'T': case 't': unit = 1099511627776.0; end++; break;
    default: break;
    }
    if (*end == 'i' && unit > 1)
        end++;
    if (*end == 'B' || *end == 'b')
        end++;
    v *= unit;
    if (*end || v < 1048576.0 || v >= 18446744073709551615.0)
        return false;
    *out = (size_t)v;
    return true;
}
