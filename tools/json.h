/* tools/json.h: the one JSON writer of the utah command (--stats lines): objects of string,
 * integer, number and boolean fields, strings escaped as RFC 8259 asks (quote, backslash and
 * every control character; other bytes, UTF-8 included, pass through). */
#ifndef UTAH_TOOLS_JSON_H
#define UTAH_TOOLS_JSON_H
#include <stdbool.h>
#include <stdio.h>

typedef struct jw {
    FILE *f;
    int   fields[8];           /* fields written in each open object */
    int   depth;
} jw;

void jw_begin(jw *w, FILE *f);                 /* "{" */
void jw_end(jw *w);                            /* "}" and, at depth 0, a newline */
void jw_object(jw *w, const char *key);        /* "key":{ ... closed by jw_end */
void jw_str(jw *w, const char *key, const char *v);      /* NULL: null */
void jw_int(jw *w, const char *key, unsigned long v);
void jw_sint(jw *w, const char *key, long v);
void jw_num(jw *w, const char *key, double v, int decimals);  /* non-finite: null */
void jw_numg(jw *w, const char *key, double v);          /* %.6g; non-finite: null */
void jw_bool(jw *w, const char *key, bool v);
/* "key":JSON, where json is already a JSON value (the library's hw report). */
void jw_raw(jw *w, const char *key, const char *json);
/* s as a JSON string literal, quotes included. */
void json_string(FILE *f, const char *s);
#endif
