/* src/io/lex.c: the bounded lexer behind every text reader, and whole-file loading.
 * It never reads past lx->end; numbers are read in place by Clinger's fast path or the
 * Eisel-Lemire algorithm where they decide them exactly, else copied into a small
 * NUL-terminated buffer for strtod, so input need not be terminated and every number equals
 * strtod's. */
#define _POSIX_C_SOURCE 200809L
#include "io.h"
#include "pow5.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <unistd.h>

void ut__lex_init(ut__lex *lx, ut_context *ctx, const char *name, const char *data, size_t n,
                  char comment)
{
    lx->ctx = ctx;
    lx->name = name;
    lx->p = data;
    lx->end = data + n;
    lx->line = 1;
    lx->comment = comment;
    lx->start = data;
    lx->vars = NULL;
}

int ut__lex_column(const ut__lex *lx, const char *q)
{
    const char *a = q;
    while (a > lx->start && a[-1] != '\n')
        a--;
    return (int)(q - a) + 1;
}

ut_status ut__lex_fail(ut__lex *lx, ut_status st, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return ut__fail(lx->ctx, st, "%s:%d: %s", lx->name, lx->line, msg);
}

ut_status ut__lex_rewrap(ut__lex *lx, ut_status st)
{
    char inner[UT__ERR_CAP];
    ut__error_take(lx->ctx, inner, sizeof inner);
    return ut__lex_fail(lx, st, "%s", inner);
}

size_t ut__lex_left(const ut__lex *lx)
{
    return (size_t)(lx->end - lx->p);
}

static bool is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

void ut__lex_skip(ut__lex *lx, bool cross_lines)
{
    while (lx->p < lx->end) {
        char c = *lx->p;
        if (is_blank(c)) {
            lx->p++;
        } else if (lx->comment && c == lx->comment) {
            while (lx->p < lx->end && *lx->p != '\n')
                lx->p++;
        } else if (c == '\n' && cross_lines) {
            lx->p++;
            lx->line++;
        } else {
            break;
        }
    }
}

bool ut__lex_eof(ut__lex *lx)
{
    ut__lex_skip(lx, true);
    return lx->p >= lx->end;
}

bool ut__lex_eol(ut__lex *lx)
{
    ut__lex_skip(lx, false);
    return lx->p >= lx->end || *lx->p == '\n';
}

void ut__lex_next_line(ut__lex *lx)
{
    while (lx->p < lx->end && *lx->p != '\n')
        lx->p++;
    if (lx->p < lx->end) {
        lx->p++;
        lx->line++;
    }
}

ut_status ut__lex_rest(ut__lex *lx, char *buf, size_t cap, const char *what)
{
    const char *a, *b;
    ut__lex_skip(lx, false);
    a = b = lx->p;
    while (b < lx->end && *b != '\n' && (!lx->comment || *b != lx->comment))
        b++;
    lx->p = b;
    while (b > a && (b[-1] == ' ' || b[-1] == '\t' || b[-1] == '\r'))
        b--;
    if ((size_t)(b - a) >= cap)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s of at most %lu characters", what,
                            (unsigned long)cap - 1);
    memcpy(buf, a, (size_t)(b - a));
    buf[b - a] = '\0';
    ut__printable(buf);
    return UT_OK;
}

/* A token: a run of non-blank characters; a number that may be an expression (expr) also
 * runs over blanks inside parentheses. */
static size_t token_len_in(const ut__lex *lx, bool expr)
{
    const char *q = lx->p;
    int depth = 0;
    while (q < lx->end && *q != '\n' && !(lx->comment && *q == lx->comment) &&
           (depth > 0 || !is_blank(*q))) {
        if (expr && *q == '(')
            depth++;
        else if (expr && *q == ')' && depth > 0)
            depth--;
        q++;
    }
    return (size_t)(q - lx->p);
}

static size_t token_len(const ut__lex *lx)
{
    return token_len_in(lx, false);
}

/* Show a token in a message: printable, at most 40 characters. */
static void show_token(const char *s, size_t n, char *buf, size_t cap)
{
    size_t i, j = 0;
    if (cap < 8)
        return;
    buf[j++] = '\'';
    for (i = 0; i < n && j + 5 < cap && i < 40; i++)
        buf[j++] = (s[i] >= 32 && s[i] < 127) ? s[i] : '?';
    if (i < n && j + 4 < cap) {
        buf[j++] = '.'; buf[j++] = '.'; buf[j++] = '.';
    }
    buf[j++] = '\'';
    buf[j] = '\0';
}

static ut_status fail_end(ut__lex *lx, const char *what)
{
    return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s, found end of %s", what,
                        lx->p >= lx->end ? "file" : "line");
}

bool ut__lex_peek(ut__lex *lx, bool cross_lines, char *buf, size_t cap)
{
    size_t n;
    ut__lex_skip(lx, cross_lines);
    if (lx->p >= lx->end || *lx->p == '\n')
        return false;
    n = token_len(lx);
    if (n + 1 > cap)
        n = cap - 1;
    memcpy(buf, lx->p, n);
    buf[n] = '\0';
    return true;
}

ut_status ut__lex_word(ut__lex *lx, bool cross_lines, char *buf, size_t cap, const char *what)
{
    size_t n;
    ut__lex_skip(lx, cross_lines);
    if (lx->p >= lx->end || *lx->p == '\n')
        return fail_end(lx, what);
    n = token_len(lx);
    if (n + 1 > cap) {
        char shown[64];
        show_token(lx->p, n, shown, sizeof shown);
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s, found %s (too long)", what, shown);
    }
    memcpy(buf, lx->p, n);
    buf[n] = '\0';
    lx->p += n;
    return UT_OK;
}

/* The 128-bit product a b: returns the high word, *lo the low one (32-bit pieces, the same
 * in every build). */
static uint64_t mul_128(uint64_t a, uint64_t b, uint64_t *lo)
{
    uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    *lo = (mid << 32) | (p00 & 0xffffffffu);
    return p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
}

/* Eisel-Lemire (Lemire, "Number Parsing at a Gigabyte per Second", 2021, section 5, as
 * fast_float computes it): w 10^q for an exact w != 0 of at most 19 digits, correctly
 * rounded to a normal double from w times the 128-bit truncated 5^q (src/io/pow5.h).  False
 * where the truncated product cannot decide, and for results that would be subnormal, zero
 * or infinite: strtod takes those. */
static bool eisel_lemire(uint64_t w, int q, double *out)
{
    uint64_t hi, lo, mant, bits;
    int64_t power2, t;
    int lz = 0, upper, shift;
    size_t idx;
    if (w == 0 || q < UT__POW5_MIN || q > UT__POW5_MAX)
        return false;
    while (!(w >> 63)) {
        w <<= 1;
        lz++;
    }
    idx = 2 * (size_t)(q - UT__POW5_MIN);
    hi = mul_128(w, ut__pow5_128[idx], &lo);
    if ((hi & 0x1ff) == 0x1ff) {           /* the low word may carry into the 55 bits kept */
        uint64_t lo2, h2 = mul_128(w, ut__pow5_128[idx + 1], &lo2);
        lo += h2;
        if (h2 > lo)
            hi++;
    }
    if (lo == UINT64_MAX && (q < -27 || q > 55))
        return false;                      /* the paper's undecided case */
    upper = (int)(hi >> 63);
    shift = upper + 64 - 52 - 3;
    mant = hi >> shift;
    t = (152170 + 65536) * (int64_t)q;     /* floor(q log2(10)) + 63, exactly for |q| < 10^4 */
    t = t >= 0 ? t / 65536 : -((-t + 65535) / 65536);
    power2 = t + 63 + upper - lz + 1023;
    if (power2 <= 0)
        return false;
    if (lo <= 1 && q >= -4 && q <= 23 && (mant & 3) == 1 && (mant << shift) == hi)
        mant &= ~(uint64_t)1;              /* exactly halfway: to even */
    mant += mant & 1;
    mant >>= 1;
    if (mant >= (uint64_t)2 << 52) {
        mant = (uint64_t)1 << 52;
        power2++;
    }
    mant &= ~((uint64_t)1 << 52);
    if (power2 >= 0x7ff)
        return false;
    bits = mant | (uint64_t)power2 << 52;
    memcpy(out, &bits, sizeof bits);
    return true;
}

/* The digits of [s, end) from s on, appended to *m (wrapping past 2^64, which only a
 * mantissa of more than 19 significant digits reaches: the caller rejects those); returns
 * where they stop. */
static UT__INLINE const char *digit_run(const char *s, const char *end, uint64_t *m)
{
    uint64_t v = *m;
    while (s < end && (unsigned char)(*s - '0') < 10)
        v = v * 10 + (uint64_t)(*s++ - '0');
    *m = v;
    return s;
}

/* The powers of ten that are exact doubles (Clinger's fast path). */
static const double pow10_exact[23] = { 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9,
                                        1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18,
                                        1e19, 1e20, 1e21, 1e22 };
/* Decimals read in place from [s, end): at most 19 significant digits m and a power of ten
 * e.  Clinger's fast path where m fits in 2^53 and |e| <= 22 (m * 10^e or m / 10^-e in one
 * correctly rounded operation of exact operands), else Eisel-Lemire: both equal strtod's.
 * Returns where the number's characters stop, or NULL when neither path decides (more
 * digits, subnormal or out-of-range results, a malformed number): the callers then take
 * strtod's path.  The digits run through one tight loop each side of the point; leading
 * zeros leave m at 0, so m is exact whenever the significant digits number 19 or fewer,
 * and they are counted only when all digits number more. */
static UT__COLD const char *scan_general(const char *s, const char *end, double *out)
{
    uint64_t m = 0;
    const char *d0, *d1, *f0 = NULL;
    long digits, frac = 0;
    int e = 0;
    bool neg = false;
    if (s < end && (*s == '-' || *s == '+'))
        neg = *s++ == '-';
    d0 = s;
    s = d1 = digit_run(s, end, &m);
    if (s < end && *s == '.') {
        f0 = s + 1;
        s = digit_run(f0, end, &m);
        frac = s - f0;
    }
    digits = (d1 - d0) + frac;
    if (digits == 0)
        return NULL;
    if (digits > 19) {                   /* leading zeros are not significant */
        const char *z = d0;
        while (z < s && (*z == '0' || *z == '.')) {
            digits -= *z == '0';
            z++;
        }
        if (digits > 19)
            return NULL;
    }
    if (s < end && (*s == 'e' || *s == 'E')) {
        int es = 1, ev = 0, nd = 0;
        s++;
        if (s < end && (*s == '-' || *s == '+'))
            es = *s++ == '-' ? -1 : 1;
        while (s < end && *s >= '0' && *s <= '9' && nd < 4) {
            ev = ev * 10 + (*s++ - '0');
            nd++;
        }
        if (nd == 0 || (s < end && *s >= '0' && *s <= '9'))
            return NULL;
        e = es * ev;
    }
    if (frac > 100000)
        return NULL;
    e -= (int)frac;
    if (m > ((uint64_t)1 << 53) || e < -22 || e > 22) {
        if (!eisel_lemire(m, e, out))
            return NULL;
    } else {
        *out = e >= 0 ? (double)m * pow10_exact[e] : (double)m / pow10_exact[-e];
    }
    if (neg)
        *out = -*out;
    return s;
}

/* The common decimal inline: 1 to 19 digits with at most 22 after the point, no exponent,
 * a mantissa within 2^53: Clinger's one correctly rounded operation, the same operands as
 * scan_general's; everything else goes to scan_general.  With coord, a number beyond float
 * range (only scan_general's can be: the inline ones stay within 2^53) is refused too, so
 * that the hot loops test no result of the division. */
static UT__INLINE const char *scan_number(const char *s, const char *end, double *out,
                                           bool coord)
{
    static const double sign[2] = { 1, -1 };
    const char *s0 = s, *d0, *d1;
    uint64_t m = 0;
    size_t frac = 0;
    int neg = s < end && *s == '-';
    s += s < end && (*s == '-' || *s == '+');
    d0 = s;
    s = d1 = digit_run(s, end, &m);
    if (s < end && *s == '.') {
        s = digit_run(s + 1, end, &m);
        frac = (size_t)(s - d1 - 1);
    }
    if ((size_t)(d1 - d0) + frac - 1 >= 19 || frac > 22 || m > ((uint64_t)1 << 53) ||
        (s < end && (*s == 'e' || *s == 'E'))) {
        s = scan_general(s0, end, out);
        return s && coord && fabs(*out) > 3.0e38 ? NULL : s;
    }
    /* no branch on the sign or on a point: dividing by 10^0 and multiplying by -1 are exact */
    *out = (double)m / pow10_exact[frac] * sign[neg];
    return s;
}

static UT__INLINE const char *scan_decimal(const char *s, const char *end, double *out)
{
    return scan_number(s, end, out, false);
}

const char *ut__scan_decimal(const char *s, const char *end, double *out)
{
    return scan_decimal(s, end, out);
}

static bool fast_decimal(const char *s, double *out)
{
    const char *end = s + strlen(s);
    double v;
    if (scan_decimal(s, end, &v) != end)
        return false;
    *out = v;
    return true;
}

/* A number read in place at the cursor by scan_decimal, ending where a token ends (a blank,
 * the line's end, a comment or the input's end), shorter than NUM_CAP as the copying path
 * requires: the cursor moves past it.  False leaves the cursor where it was. */
#define NUM_CAP 80
static bool lex_fast_number(ut__lex *lx, double *out)
{
    double v;
    const char *q = scan_decimal(lx->p, lx->end, &v);
    if (!q || q - lx->p >= NUM_CAP ||
        (q < lx->end && !is_blank(*q) && *q != '\n' && !(lx->comment && *q == lx->comment)))
        return false;
    lx->p = q;
    *out = v;
    return true;
}

bool ut__parse_double(const char *s, double *out)
{
    char *e;
    double v;
    const char *c;
    if (!*s)
        return false;
    if (fast_decimal(s, out))
        return true;
    /* strtod accepts "nan", "inf", hex floats: a scene number is decimal and finite. */
    for (c = s; *c; c++)
        if (!((*c >= '0' && *c <= '9') || *c == '.' || *c == '-' || *c == '+' || *c == 'e' ||
              *c == 'E'))
            return false;
    errno = 0;
    v = strtod(s, &e);
    if (e == s || *e != '\0' || !isfinite(v))
        return false;
    /* underflow to 0 or a denormal is fine (errno ERANGE with a finite result) */
    *out = v;
    return true;
}

/* An expression rather than a malformed number: an operator or parenthesis after the first
 * character, or a name the expressions know at the start (anything else keeps the plain
 * "expected a number" message). */
static bool looks_like_expr(const char *s, size_t n)
{
    static const char *const names[] = { "clock", "frame", "pi", "sin", "cos", "sqrt", "lerp" };
    size_t i;
    if (n > 0 && s[0] == '(')
        return true;
    for (i = 1; i < n; i++)
        if (s[i] == '(' || s[i] == ')' || s[i] == '*' || s[i] == '/' ||
            ((s[i] == '+' || s[i] == '-') && s[i - 1] != 'e' && s[i - 1] != 'E'))
            return true;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (n >= strlen(names[i]) && !strncmp(s, names[i], strlen(names[i])))
            return true;
    return false;
}

ut_status ut__lex_double(ut__lex *lx, bool cross_lines, double *out, const char *what)
{
    char buf[NUM_CAP], shown[64];
    size_t n;
    ut__lex_skip(lx, cross_lines);
    if (lx->p >= lx->end || *lx->p == '\n')
        return fail_end(lx, what);
    if (lex_fast_number(lx, out))
        return UT_OK;
    n = token_len_in(lx, lx->vars != NULL);
    if (n < sizeof buf) {
        memcpy(buf, lx->p, n);
        buf[n] = '\0';
        if (ut__parse_double(buf, out)) {
            lx->p += n;
            return UT_OK;
        }
    }
    if (lx->vars && looks_like_expr(lx->p, n)) {   /* .utah: an expression (src/io/expr.c) */
        ut_status st = ut__expr_eval(lx, lx->p, n, out);
        if (st == UT_OK)
            lx->p += n;
        return st;
    }
    show_token(lx->p, n, shown, sizeof shown);
    return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s (a finite number), found %s", what, shown);
}

/* The hot loop of ut__lex_try_numbers: blanks (and, for the first number when cross_first,
 * newlines and comments) skipped in place, each number read by scan_decimal and ending where
 * a token ends; false where anything else comes (the caller takes the general path). */
static bool try_in_place(ut__lex *lx, bool cross_first, double *v, int n)
{
    const char *p = lx->p, *end = lx->end;
    int line = lx->line, i;
    while (cross_first && p < end &&
           (*p == '\n' || is_blank(*p) || (lx->comment && *p == lx->comment))) {
        if (*p == '\n')
            line++;
        if (*p == lx->comment)
            while (p + 1 < end && p[1] != '\n')
                p++;
        p++;
    }
    for (i = 0; i < n; i++) {
        const char *q;
        while (p < end && (*p == ' ' || *p == '\t'))
            p++;
        if (p >= end || !(q = scan_number(p, end, &v[i], true)) || q - p >= NUM_CAP ||
            (q < end && *q != ' ' && *q != '\n' && !is_blank(*q) &&
             !(lx->comment && *q == lx->comment)))
            return false;
        p = q;
    }
    lx->p = p;
    lx->line = line;
    return true;
}

/* ut__lex_try_numbers where try_in_place refuses: each number by the lexer's own paths,
 * then strtod's (its own frame: the hot path's call saves nothing for it). */
static UT__COLD bool try_general(ut__lex *lx, bool cross_first, double *v, int n)
{
    ut__lex save;
    char buf[NUM_CAP];
    int i;
    save = *lx;
    for (i = 0; i < n; i++) {
        size_t len;
        ut__lex_skip(lx, i == 0 && cross_first);
        if (lx->p >= lx->end || *lx->p == '\n')
            break;
        if (lex_fast_number(lx, &v[i])) {
            if (fabs(v[i]) > 3.0e38)
                break;
            continue;
        }
        len = token_len(lx);
        if (len >= sizeof buf)
            break;
        memcpy(buf, lx->p, len);
        buf[len] = '\0';
        if (!ut__parse_double(buf, &v[i]) || fabs(v[i]) > 3.0e38)
            break;
        lx->p += len;
    }
    if (i == n)
        return true;
    *lx = save;
    return false;
}

bool ut__lex_try_numbers(ut__lex *lx, bool cross_first, double *v, int n)
{
    return try_in_place(lx, cross_first, v, n) || try_general(lx, cross_first, v, n);
}

ut_status ut__lex_coord(ut__lex *lx, bool cross_lines, double *out, const char *what)
{
    double d;
    ut_status st = ut__lex_double(lx, cross_lines, &d, what);
    if (st != UT_OK)
        return st;
    if (fabs(d) > 3.0e38)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s, found %g (beyond float range)",
                            what, d);
    *out = d;
    return UT_OK;
}

ut_status ut__lex_float(ut__lex *lx, bool cross_lines, float *out, const char *what)
{
    double d;
    ut_status st = ut__lex_coord(lx, cross_lines, &d, what);
    if (st == UT_OK)
        *out = (float)d;
    return st;
}

ut_status ut__lex_long(ut__lex *lx, bool cross_lines, long lo, long hi, long *out,
                       const char *what)
{
    char buf[32], shown[64];
    size_t n;
    ut__lex_skip(lx, cross_lines);
    if (lx->p >= lx->end || *lx->p == '\n')
        return fail_end(lx, what);
    {                                     /* in place: [+-] and 1..18 digits, strtol's value */
        const char *q = lx->p, *d0;
        bool neg = *q == '-';
        long long v = 0;                  /* 18 digits stay below 2^63 */
        q += neg || *q == '+';
        d0 = q;
        while (q < lx->end && (unsigned char)(*q - '0') < 10 && q - d0 < 18)
            v = v * 10 + (*q++ - '0');
        if (q > d0 && (q >= lx->end || is_blank(*q) || *q == '\n' ||
                       (lx->comment && *q == lx->comment))) {
            v = neg ? -v : v;
            if (v >= lo && v <= hi) {
                lx->p = q;
                *out = (long)v;
                return UT_OK;
            }
        }
    }
    n = token_len(lx);
    show_token(lx->p, n, shown, sizeof shown);
    if (n < sizeof buf) {
        char *e;
        long v;
        memcpy(buf, lx->p, n);
        buf[n] = '\0';
        errno = 0;
        v = strtol(buf, &e, 10);
        if (e != buf && *e == '\0' && errno == 0) {
            if (v < lo || v > hi)
                return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s in %ld..%ld, found %s",
                                    what, lo, hi, shown);
            lx->p += n;
            *out = v;
            return UT_OK;
        }
    }
    return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s (an integer), found %s", what, shown);
}

ut_status ut__read_file(ut_context *ctx, const char *path, char **data, size_t *n)
{
    FILE *fp;
    struct stat sb;
    char *buf = NULL;
    size_t cap = 0, len = 0;
    *data = NULL;
    *n = 0;
    if (stat(path, &sb) != 0)
        return ut__fail(ctx, UT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return ut__fail(ctx, UT_ERR_IO, "%s: is a directory, expected a file", path);
    if (!S_ISREG(sb.st_mode))   /* a FIFO or device could block or never end */
        return ut__fail(ctx, UT_ERR_IO, "%s: is not a regular file", path);
    {
        char what[300];
        snprintf(what, sizeof what, "%s: reading the file", path);
        if (ut__mem_check(ctx, (double)sb.st_size + 65537.0, what) != UT_OK)
            return UT_ERR_NOMEM;
    }
    fp = fopen(path, "rb");
    if (!fp)
        return ut__fail(ctx, UT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    if (sb.st_size > 0 && (double)sb.st_size < (double)((size_t)-1 / 2)) {
        /* the whole file and room to see its end in one block (it may still grow) */
        cap = (size_t)sb.st_size + 65537;
        if (!(buf = ut__alloc(ctx, cap))) {
            fclose(fp);
            return ut__nomem(ctx, path);
        }
    }
    for (;;) {
        size_t got;
        if (ut__grow(ctx, (void **)&buf, &cap, len + 65536 + 1, 1) != UT_OK) {
            fclose(fp);
            ut__free(ctx, buf);
            return ut__nomem(ctx, path);
        }
        got = fread(buf + len, 1, cap - len - 1, fp);
        len += got;
        if (got == 0)
            break;
    }
    if (ferror(fp)) {
        int e = errno;
        fclose(fp);
        ut__free(ctx, buf);
        return ut__fail(ctx, UT_ERR_IO, "%s: read error: %s", path, strerror(e));
    }
    fclose(fp);
    buf[len] = '\0';
    *data = buf;
    *n = len;
    return UT_OK;
}

ut_status ut__map_file(ut_context *ctx, const char *path, ut__file_view *v)
{
    struct stat sb;
    int fd;
    void *p;
    memset(v, 0, sizeof *v);
    /* stat first: opening a FIFO would block; O_NONBLOCK for one that appears meanwhile */
    fd = stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size >= UT__MAP_MIN_BYTES
         ? open(path, O_RDONLY | O_NONBLOCK) : -1;
    if (fd >= 0 && fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode) &&
        sb.st_size >= UT__MAP_MIN_BYTES && (double)sb.st_size < (double)((size_t)-1 / 2)) {
        char what[300];
        snprintf(what, sizeof what, "%s: reading the file", path);
        if (ut__mem_check(ctx, (double)sb.st_size + 65537.0, what) != UT_OK) {
            close(fd);
            return UT_ERR_NOMEM;
        }
        p = mmap(NULL, (size_t)sb.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
        close(fd);
        if (p != MAP_FAILED) {
            v->data = p;
            v->n = (size_t)sb.st_size;
            v->mapped = true;
            return UT_OK;
        }
    } else if (fd >= 0) {
        close(fd);
    }
    {
        char *buf;
        ut_status st = ut__read_file(ctx, path, &buf, &v->n);
        v->data = buf;
        return st;
    }
}

void ut__unmap_file(ut_context *ctx, ut__file_view *v)
{
    if (v->mapped)
        munmap((void *)(uintptr_t)v->data, v->n);
    else
        ut__free(ctx, (void *)(uintptr_t)v->data);
    memset(v, 0, sizeof *v);
}

ut_status ut__lex_count(ut__lex *lx, long *out, const char *what)
{
    char tok[32];
    const char *c;
    ut_status st = ut__lex_long(lx, true, LONG_MIN, LONG_MAX, out, what);
    if (st != UT_ERR_PARSE || !ut__lex_peek(lx, true, tok, sizeof tok))
        return st;                        /* (a failed read leaves the cursor at the token) */
    c = tok + (tok[0] == '-' || tok[0] == '+');
    if (!*c)
        return st;
    while (*c >= '0' && *c <= '9')
        c++;
    if (*c)
        return st;
    ut__printable(tok);
    return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s the file can hold, found %s", what, tok);
}

bool ut__word_is(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = (*a >= 'A' && *a <= 'Z') ? (char)(*a + 32) : *a;
        char y = (*b >= 'A' && *b <= 'Z') ? (char)(*b + 32) : *b;
        if (x != y)
            return false;
    }
    return *a == *b;
}

void ut__printable(char *s)
{
    for (; *s; s++)
        if (*s < 32 || *s > 126)
            *s = '?';
}

ut_status ut__lex_need_eol(ut__lex *lx, const char *after)
{
    char tok[48];
    if (ut__lex_eol(lx))
        return UT_OK;
    ut__lex_peek(lx, false, tok, sizeof tok);
    ut__printable(tok);
    return ut__lex_fail(lx, UT_ERR_PARSE, "expected end of line after %s, found '%s'", after, tok);
}
