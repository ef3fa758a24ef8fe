/* src/io/rd_idx.c: the course's indexed triangle file (docs/formats.md, ".idx"):
 *     Vertices [N]           then lines   i, (x, y, z)
 *     Triangles [M]          (optional)   then lines   Triangle i, j, k
 * Commas, parentheses, colons and blanks all separate tokens (any layout of them is accepted);
 * numbers are strict.  Triangles refer to the labels the Vertices list declares (whatever
 * their base: 0, 1 or sparse); an undeclared or duplicate label is an error.  One mesh with
 * the default (or the including file's) material, no per-face colours. */
#include "io.h"
#include <stdlib.h>
#include <string.h>

#define MAX_TOK 8          /* the most tokens a valid line has is 4 */
#define TOK_CAP 80         /* as the lexer: longer numbers are not numbers */

typedef struct idx_vert { uint32_t label, index; int line; } idx_vert;
typedef struct idx_tri { uint32_t label[3]; int line; } idx_tri;

typedef struct idx_line {
    int  n;                             /* tokens found, at most MAX_TOK + 1 */
    char tok[MAX_TOK + 1][TOK_CAP];
} idx_line;

typedef struct idx_reader {
    ut__lex          *lx;
    ut__mesh_builder  mb;
    idx_vert         *verts;
    size_t            n_verts, cap_verts;
    idx_tri          *tris;
    size_t            n_tris, cap_tris;
    int               section;          /* 0: none, 1: Vertices N, 2: Triangles M (counted) */
    unsigned long     declared;         /* the section's declared count */
    int               declared_line;
    size_t            in_section;       /* lines counted in the open section */
} idx_reader;


static bool is_sep(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || c == ',' || c == '(' ||
           c == ')' || c == ':';
}

/* Split the rest of the current line (up to '\n', end of input or a '#' comment) into
 * tokens, leaving lx->p at the end of the line.  Tokens are made printable for messages. */
static ut_status split_line(ut__lex *lx, idx_line *ln)
{
    const char *q = lx->p;
    ln->n = 0;
    for (;;) {
        const char *s;
        size_t len, i;
        while (q < lx->end && is_sep(*q))
            q++;
        if (q >= lx->end || *q == '\n' || *q == '#')
            break;
        s = q;
        while (q < lx->end && !is_sep(*q) && *q != '\n' && *q != '#')
            q++;
        len = (size_t)(q - s);
        if (ln->n > MAX_TOK)
            continue;                   /* already too many: the caller reports tok[MAX_TOK] */
        if (len >= TOK_CAP)
            len = TOK_CAP - 1;          /* truncated: no valid token is this long */
        for (i = 0; i < len; i++)
            ln->tok[ln->n][i] = (s[i] >= 32 && s[i] < 127) ? s[i] : '?';
        ln->tok[ln->n][len] = '\0';
        if ((size_t)(q - s) >= TOK_CAP) {
            lx->p = q;
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a number or keyword, found '%.40s...' "
                                "(too long)", ln->tok[ln->n]);
        }
        ln->n++;
    }
    while (q < lx->end && *q != '\n')
        q++;
    lx->p = q;
    return UT_OK;
}

/* A non-negative decimal integer below UT_NO_INDEX; digits only. */
static bool parse_label(const char *s, uint32_t *out)
{
    unsigned long long v = 0;
    if (!*s)
        return false;
    for (; *s; s++) {
        if (*s < '0' || *s > '9')
            return false;
        v = v * 10 + (unsigned)(*s - '0');
        if (v >= UT_NO_INDEX)
            return false;
    }
    *out = (uint32_t)v;
    return true;
}

static ut_status need_tokens(idx_reader *r, const idx_line *ln, int want, const char *what)
{
    if (ln->n < want)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected %s, found end of line", what);
    if (ln->n > want)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected end of line after %s, found '%s'",
                            what, ln->tok[want]);
    return UT_OK;
}

/* End a counted section: its line count must match what its header declared. */
static ut_status close_section(idx_reader *r)
{
    int s = r->section;
    r->section = 0;
    if (s && r->in_section != r->declared)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected %lu %s after '%s %lu' on line %d, "
                            "found %lu", r->declared, s == 1 ? "vertices" : "triangles",
                            s == 1 ? "Vertices" : "Triangles", r->declared, r->declared_line,
                            (unsigned long)r->in_section);
    return UT_OK;
}

static ut_status header(idx_reader *r, const idx_line *ln, int section)
{
    ut_status st;
    uint32_t n;
    if ((st = close_section(r)) != UT_OK)
        return st;
    if (ln->n == 1)
        return UT_OK;                   /* no count: nothing to check */
    if (ln->n > 2)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected end of line after '%s' and a count, "
                            "found '%s'", ln->tok[0], ln->tok[2]);
    if (!parse_label(ln->tok[1], &n)) {
        /* digits that only overflowed are an absurd count, anything else is no count */
        const char *c = ln->tok[1];
        while (*c >= '0' && *c <= '9')
            c++;
        if (*c == '\0')
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a %s count of at most %lu, "
                                "found %s", section == 1 ? "vertex" : "triangle",
                                (unsigned long)UT__MAX_ELEMENTS, ln->tok[1]);
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected a count (an integer >= 0) after '%s', "
                            "found '%s'", ln->tok[0], ln->tok[1]);
    }
    /* Every entry takes at least two bytes (a digit and a line end). */
    if (n > UT__MAX_ELEMENTS || n > ut__lex_left(r->lx) / 2)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a %s count the file can hold (at "
                            "most %lu), found %lu", section == 1 ? "vertex" : "triangle",
                            (unsigned long)(ut__lex_left(r->lx) / 2 < UT__MAX_ELEMENTS ?
                                            ut__lex_left(r->lx) / 2 : UT__MAX_ELEMENTS),
                            (unsigned long)n);
    r->section = section;
    r->declared = n;
    r->declared_line = r->lx->line;
    r->in_section = 0;
    return UT_OK;
}

static ut_status vertex_line(idx_reader *r, const idx_line *ln, uint32_t label)
{
    static const char *const axis[3] = { "x", "y", "z" };
    ut_status st;
    ut_vec3d p;
    double v[3];
    int i;
    if (r->section == 2 && (st = close_section(r)) != UT_OK)
        return st;
    if ((st = need_tokens(r, ln, 4, "a vertex 'i, (x, y, z)'")) != UT_OK)
        return st;
    for (i = 0; i < 3; i++) {
        double d;
        if (!ut__parse_double(ln->tok[1 + i], &d) || d > 3.0e38 || d < -3.0e38)
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected %s of vertex %lu (a finite number), "
                                "found '%s'", axis[i], (unsigned long)label, ln->tok[1 + i]);
        v[i] = d;
    }
    p.x = v[0]; p.y = v[1]; p.z = v[2];
    if (r->n_verts >= UT__MAX_ELEMENTS)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected at most %lu vertices",
                            (unsigned long)UT__MAX_ELEMENTS);
    if ((st = ut__grow(r->lx->ctx, (void **)&r->verts, &r->cap_verts, r->n_verts + 1,
                       sizeof *r->verts)) != UT_OK)
        return st;
    r->verts[r->n_verts].label = label;
    r->verts[r->n_verts].index = (uint32_t)r->mb.n_positions;
    r->verts[r->n_verts].line = r->lx->line;
    if ((st = ut__mb_position_d(&r->mb, p)) != UT_OK)
        return st;
    r->n_verts++;
    if (r->section == 1)
        r->in_section++;
    return UT_OK;
}

static ut_status triangle_line(idx_reader *r, const idx_line *ln)
{
    ut_status st;
    idx_tri t;
    int i;
    if (r->section == 1 && (st = close_section(r)) != UT_OK)
        return st;
    if ((st = need_tokens(r, ln, 4, "'Triangle i, j, k'")) != UT_OK)
        return st;
    for (i = 0; i < 3; i++)
        if (!parse_label(ln->tok[1 + i], &t.label[i]))
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected vertex label %d of the triangle "
                                "(an integer >= 0), found '%s'", i + 1, ln->tok[1 + i]);
    t.line = r->lx->line;
    if (r->n_tris >= UT__MAX_ELEMENTS)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected at most %lu triangles",
                            (unsigned long)UT__MAX_ELEMENTS);
    if ((st = ut__grow(r->lx->ctx, (void **)&r->tris, &r->cap_tris, r->n_tris + 1,
                       sizeof *r->tris)) != UT_OK)
        return st;
    r->tris[r->n_tris++] = t;
    if (r->section == 2)
        r->in_section++;
    return UT_OK;
}

static int cmp_vert(const void *a, const void *b)
{
    const idx_vert *x = a, *y = b;
    if (x->label != y->label)
        return x->label < y->label ? -1 : 1;
    return x->line < y->line ? -1 : x->line > y->line;
}

static const idx_vert *find_label(const idx_reader *r, uint32_t label)
{
    size_t lo = 0, hi = r->n_verts;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (r->verts[mid].label < label)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < r->n_verts && r->verts[lo].label == label ? &r->verts[lo] : NULL;
}

/* Triangles may come before or after the vertices they name: resolve them at the end. */
static ut_status resolve(idx_reader *r)
{
    size_t i;
    ut_status st;
    if (r->n_verts > 1)
        qsort(r->verts, r->n_verts, sizeof *r->verts, cmp_vert);
    for (i = 1; i < r->n_verts; i++)
        if (r->verts[i].label == r->verts[i - 1].label) {
            r->lx->line = r->verts[i].line;
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected a new vertex label, found %lu "
                                "again (first declared on line %d)",
                                (unsigned long)r->verts[i].label, r->verts[i - 1].line);
        }
    for (i = 0; i < r->n_tris; i++) {
        uint32_t v[3];
        int k;
        for (k = 0; k < 3; k++) {
            const idx_vert *d = find_label(r, r->tris[i].label[k]);
            if (!d) {
                r->lx->line = r->tris[i].line;
                if (r->n_verts == 0)
                    return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a declared vertex label, "
                                        "found %lu (no vertices are declared)",
                                        (unsigned long)r->tris[i].label[k]);
                return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a declared vertex label "
                                    "(%lu..%lu, %lu declared), found %lu",
                                    (unsigned long)r->verts[0].label,
                                    (unsigned long)r->verts[r->n_verts - 1].label,
                                    (unsigned long)r->n_verts,
                                    (unsigned long)r->tris[i].label[k]);
            }
            v[k] = d->index;
        }
        if ((st = ut__mb_tri(&r->mb, v, NULL, NULL, NULL, NULL)) != UT_OK)
            return st;
    }
    return UT_OK;
}

static ut_status read_all(idx_reader *r)
{
    ut__lex *lx = r->lx;
    idx_line ln;
    ut_status st;
    while (!ut__lex_eof(lx)) {
        uint32_t label;
        if ((st = split_line(lx, &ln)) != UT_OK)
            return st;
        if (ln.n == 0)
            continue;                   /* a line of separators only, e.g. "( )" */
        if (ut__word_is(ln.tok[0], "Vertices"))
            st = header(r, &ln, 1);
        else if (ut__word_is(ln.tok[0], "Triangles"))
            st = header(r, &ln, 2);
        else if (ut__word_is(ln.tok[0], "Triangle"))
            st = triangle_line(r, &ln);
        else if (parse_label(ln.tok[0], &label))
            st = vertex_line(r, &ln, label);
        else
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected 'Vertices', a vertex 'i, (x, y, z)' or "
                              "'Triangle i, j, k', found '%s'", ln.tok[0]);
        if (st != UT_OK)
            return st;
    }
    if ((st = close_section(r)) != UT_OK)
        return st;
    if (r->n_tris == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'Triangle i, j, k', found end of file");
    return resolve(r);
}

ut_status ut__read_idx(ut__lex *lx, ut__read_state *rs)
{
    idx_reader r;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    ut__mb_init(&r.mb, lx->ctx);
    if ((st = read_all(&r)) == UT_OK)
        st = ut__push_mesh(&r.mb, rs);
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.verts);
    ut__free(lx->ctx, r.tris);
    return st;
}
