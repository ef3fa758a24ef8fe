/* src/io/expr.c: the number expressions of .utah scenes (docs/formats.md, "Expressions"):
 * + - * /, parentheses, unary minus, sin cos sqrt lerp, the constants pi, clock and frame.
 * A recursive-descent evaluator over one token of the source, in double; every error is
 * "FILE:LINE:COLUMN: expected X, found Y" at the column of the offending character. */
#include "io.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define MAX_NESTING 32

typedef struct expr {
    ut__lex       *lx;
    const char    *p, *end;      /* the token's characters left */
    ut__expr_vars *vars;
    int            depth;        /* parentheses and calls open */
} expr;

static bool is_space(char c)
{
    return c == ' ' || c == '\t';
}

static void skip(expr *e)
{
    while (e->p < e->end && is_space(*e->p))
        e->p++;
}

static bool is_alnum(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9');
}

/* "FILE:LINE:COL: expected WHAT, found ..." at e->p. */
static ut_status efail(expr *e, const char *what)
{
    char found[48];
    int col = ut__lex_column(e->lx, e->p);
    if (e->p >= e->end) {
        snprintf(found, sizeof found, "the end of the expression");
    } else {
        size_t n = 0, k = 1;      /* a name or number whole, else one character */
        if (is_alnum(*e->p) || *e->p == '.')
            while (e->p + k < e->end && k < 20 && (is_alnum(e->p[k]) || e->p[k] == '.'))
                k++;
        found[n++] = '\'';
        for (; n <= k; n++)
            found[n] = e->p[n - 1];
        found[n++] = '\'';
        found[n] = '\0';
        ut__printable(found);
    }
    return ut__fail(e->lx->ctx, UT_ERR_PARSE, "%s:%d:%d: expected %s, found %s", e->lx->name,
                    e->lx->line, col, what, found);
}

static ut_status value(expr *e, const char *at, double v, double *out, const char *op)
{
    if (!isfinite(v) || fabs(v) > 3.0e38) {
        e->p = at;
        return efail(e, op);
    }
    *out = v;
    return UT_OK;
}

static ut_status sum(expr *e, double *out);

static bool is_alpha(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

/* A decimal number: digits, '.', an exponent. */
static ut_status number(expr *e, double *out)
{
    char buf[80];
    const char *q = e->p;
    size_t n;
    while (q < e->end && ((*q >= '0' && *q <= '9') || *q == '.'))
        q++;
    if (q < e->end && (*q == 'e' || *q == 'E')) {
        const char *r = q + 1;
        if (r < e->end && (*r == '+' || *r == '-'))
            r++;
        if (r < e->end && *r >= '0' && *r <= '9') {
            q = r;
            while (q < e->end && *q >= '0' && *q <= '9')
                q++;
        }
    }
    n = (size_t)(q - e->p);
    if (n == 0 || n >= sizeof buf)
        return efail(e, "a number, a name or '('");
    memcpy(buf, e->p, n);
    buf[n] = '\0';
    if (!ut__parse_double(buf, out) || fabs(*out) > 3.0e38)
        return efail(e, "a finite number");
    e->p = q;
    return UT_OK;
}

static ut_status expect(expr *e, char c)
{
    char what[8] = "'?'";
    skip(e);
    if (e->p < e->end && *e->p == c) {
        e->p++;
        return UT_OK;
    }
    what[1] = c;
    return efail(e, what);
}

/* NAME ( args ): sin cos sqrt take one argument, lerp(a, b, t) = a + (b - a) * t. */
static ut_status call(expr *e, const char *name, size_t len, const char *at, double *out)
{
    double a[3];
    int n = len == 4 && !strncmp(name, "lerp", 4) ? 3 : 1, i;
    ut_status st;
    if ((st = expect(e, '(')) != UT_OK)
        return st;
    for (i = 0; i < n; i++) {
        if (i && (st = expect(e, ',')) != UT_OK)
            return st;
        if ((st = sum(e, &a[i])) != UT_OK)
            return st;
    }
    if ((st = expect(e, ')')) != UT_OK)
        return st;
    if (n == 3)
        return value(e, at, a[0] + (a[1] - a[0]) * a[2], out, "a finite lerp");
    if (len == 3 && !strncmp(name, "sin", 3))
        return value(e, at, sin(a[0]), out, "a finite sin argument");
    if (len == 3 && !strncmp(name, "cos", 3))
        return value(e, at, cos(a[0]), out, "a finite cos argument");
    if (a[0] < 0) {
        e->p = at;
        return efail(e, "sqrt of a number >= 0");
    }
    return value(e, at, sqrt(a[0]), out, "a finite sqrt");
}

/* primary: NUMBER | NAME | FUNC '(' ... ')' | '(' sum ')' | ('-' | '+') primary */
static ut_status primary(expr *e, double *out)
{
    const char *at;
    ut_status st;
    skip(e);
    at = e->p;
    if (e->p >= e->end)
        return efail(e, "a number, a name or '('");
    if (++e->depth > MAX_NESTING)
        return efail(e, "expressions nested at most 32 deep");
    if (*e->p == '-' || *e->p == '+') {
        bool neg = *e->p++ == '-';
        st = primary(e, out);
        if (st == UT_OK && neg)
            *out = -*out;
    } else if (*e->p == '(') {
        e->p++;
        if ((st = sum(e, out)) == UT_OK)
            st = expect(e, ')');
    } else if (is_alpha(*e->p)) {
        const char *name = e->p;
        size_t len;
        while (e->p < e->end && (is_alpha(*e->p) || (*e->p >= '0' && *e->p <= '9')))
            e->p++;
        len = (size_t)(e->p - name);
        st = UT_OK;
        if (len == 5 && !strncmp(name, "clock", 5) && e->vars) {
            *out = e->vars->clock;
            e->vars->used = true;
        } else if (len == 5 && !strncmp(name, "frame", 5) && e->vars) {
            *out = e->vars->frame;
            e->vars->used = true;
        } else if (len == 2 && !strncmp(name, "pi", 2)) {
            *out = 3.14159265358979323846;
        } else if ((len == 3 && (!strncmp(name, "sin", 3) || !strncmp(name, "cos", 3))) ||
                   (len == 4 && (!strncmp(name, "sqrt", 4) || !strncmp(name, "lerp", 4)))) {
            st = call(e, name, len, at, out);
        } else {
            e->p = name;
            st = efail(e, "clock, frame, pi, sin, cos, sqrt, lerp or a number");
        }
    } else {
        st = number(e, out);
    }
    e->depth--;
    return st;
}

/* product: primary { ('*' | '/') primary } */
static ut_status product(expr *e, double *out)
{
    ut_status st = primary(e, out);
    while (st == UT_OK) {
        const char *at;
        double b;
        char op;
        skip(e);
        if (e->p >= e->end || (*e->p != '*' && *e->p != '/'))
            break;
        at = e->p;
        op = *e->p++;
        if ((st = primary(e, &b)) != UT_OK)
            break;
        if (op == '/' && b == 0) {
            e->p = at;
            return efail(e, "a division by a non-zero number");
        }
        st = value(e, at, op == '*' ? *out * b : *out / b, out, "a finite product");
    }
    return st;
}

/* sum: product { ('+' | '-') product } */
static ut_status sum(expr *e, double *out)
{
    ut_status st = product(e, out);
    while (st == UT_OK) {
        const char *at;
        double b;
        char op;
        skip(e);
        if (e->p >= e->end || (*e->p != '+' && *e->p != '-'))
            break;
        at = e->p;
        op = *e->p++;
        if ((st = product(e, &b)) != UT_OK)
            break;
        st = value(e, at, op == '+' ? *out + b : *out - b, out, "a finite sum");
    }
    return st;
}

ut_status ut__expr_eval(ut__lex *lx, const char *s, size_t n, double *out)
{
    expr e;
    ut_status st;
    e.lx = lx;
    e.p = s;
    e.end = s + n;
    e.vars = lx->vars;
    e.depth = 0;
    if ((st = sum(&e, out)) != UT_OK)
        return st;
    skip(&e);
    if (e.p < e.end)
        return efail(&e, "an operator (+ - * /) or the end of the number");
    return UT_OK;
}
