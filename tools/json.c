/* tools/json.c: the JSON writer of tools/json.h. */
#include "json.h"
#include <math.h>

void json_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    fputc('"', f);
    for (; *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\b': fputs("\\b", f); break;
        case '\f': fputs("\\f", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*p < 0x20 || *p == 0x7f)
                fprintf(f, "\\u%04x", *p);
            else
                fputc(*p, f);
        }
    }
    fputc('"', f);
}

static void key(jw *w, const char *k)
{
    if (w->fields[w->depth]++)
        fputc(',', w->f);
    json_string(w->f, k);
    fputc(':', w->f);
}

void jw_begin(jw *w, FILE *f)
{
    w->f = f;
    w->depth = 0;
    w->fields[0] = 0;
    fputc('{', f);
}

void jw_object(jw *w, const char *k)
{
    key(w, k);
    fputc('{', w->f);
    if (w->depth + 1 < (int)(sizeof w->fields / sizeof w->fields[0]))
        w->depth++;
    w->fields[w->depth] = 0;
}

void jw_end(jw *w)
{
    fputc('}', w->f);
    if (w->depth == 0)
        fputc('\n', w->f);
    else
        w->depth--;
}

void jw_str(jw *w, const char *k, const char *v)
{
    key(w, k);
    if (v)
        json_string(w->f, v);
    else
        fputs("null", w->f);
}

void jw_int(jw *w, const char *k, unsigned long v)
{
    key(w, k);
    fprintf(w->f, "%lu", v);
}

void jw_sint(jw *w, const char *k, long v)
{
    key(w, k);
    fprintf(w->f, "%ld", v);
}

void jw_num(jw *w, const char *k, double v, int decimals)
{
    key(w, k);
    if (isfinite(v))
        fprintf(w->f, "%.*f", decimals, v);
    else
        fputs("null", w->f);
}

void jw_numg(jw *w, const char *k, double v)
{
    key(w, k);
    if (isfinite(v))
        fprintf(w->f, "%.6g", v);
    else
        fputs("null", w->f);
}

void jw_bool(jw *w, const char *k, bool v)
{
    key(w, k);
    fputs(v ? "true" : "false", w->f);
}

void jw_raw(jw *w, const char *k, const char *json)
{
    key(w, k);
    fputs(json, w->f);
}
