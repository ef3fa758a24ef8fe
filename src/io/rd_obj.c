/* src/io/rd_obj.c: Wavefront .obj geometry (docs/formats.md, ".obj"): v, vt, vn and f with
 * every corner form (v, v/t, v//n, v/t/n), 1-based and negative (relative) indices, polygons
 * ear-clipped into triangles.  One mesh per file.  Statements other than v/vt/vn/f (o, g, s,
 * usemtl, mtllib, l, p, curves ...) are skipped, as OBJ readers conventionally do; but a
 * malformed number or index in v/vt/vn/f is an error, and so is an index of 0 or outside
 * the elements defined so far. */
#include "io.h"
#include <string.h>

#define CORNER_CAP 96      /* longest corner token: three 20-digit indices and slashes fit */

typedef struct obj_reader {
    ut__lex          *lx;
    ut__mesh_builder  mb;
    uint32_t         *fv, *ft, *fn;          /* the current face's corners */
    size_t            cap_fv, cap_ft, cap_fn;
    size_t            n_faces;
} obj_reader;

/* "v x y z [w | r g b]": w (rational curves) and vertex colours (a common extension) are
 * checked as numbers and dropped. */
static ut_status st_v(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_vec3f p;
    ut_status st;
    int extra = 0;
    if ((st = ut__lex_float(lx, false, &p.x, "x after 'v'")) != UT_OK ||
        (st = ut__lex_float(lx, false, &p.y, "y after 'v'")) != UT_OK ||
        (st = ut__lex_float(lx, false, &p.z, "z after 'v'")) != UT_OK)
        return st;
    while (extra < 4 && !ut__lex_eol(lx)) {
        double d;
        if ((st = ut__lex_double(lx, false, &d, "w or a colour after 'v x y z'")) != UT_OK)
            return st;
        extra++;
    }
    if ((st = ut__lex_need_eol(lx, "'v' and its numbers")) != UT_OK)
        return st;
    return ut__mb_position(&r->mb, p);
}

static ut_status st_vn(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_vec3f n;
    ut_status st;
    if ((st = ut__lex_float(lx, false, &n.x, "x after 'vn'")) != UT_OK ||
        (st = ut__lex_float(lx, false, &n.y, "y after 'vn'")) != UT_OK ||
        (st = ut__lex_float(lx, false, &n.z, "z after 'vn'")) != UT_OK ||
        (st = ut__lex_need_eol(lx, "'vn x y z'")) != UT_OK)
        return st;
    return ut__mb_normal(&r->mb, n);
}

/* "vt u [v [w]]": w (3D textures) is checked and dropped; v defaults to 0. */
static ut_status st_vt(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_vec2f t;
    ut_status st;
    t.y = 0;
    if ((st = ut__lex_float(lx, false, &t.x, "u after 'vt'")) != UT_OK)
        return st;
    if (!ut__lex_eol(lx)) {
        if ((st = ut__lex_float(lx, false, &t.y, "v after 'vt u'")) != UT_OK)
            return st;
        if (!ut__lex_eol(lx)) {
            double w;
            if ((st = ut__lex_double(lx, false, &w, "w after 'vt u v'")) != UT_OK)
                return st;
        }
    }
    if ((st = ut__lex_need_eol(lx, "'vt u v'")) != UT_OK)
        return st;
    return ut__mb_uv(&r->mb, t);
}

/* One index of a corner: a signed decimal integer; i > 0 counts from 1, i < 0 back from
 * the last element defined so far (-1 is the last). */
static ut_status index_of(obj_reader *r, const char *s, size_t len, size_t count,
                          const char *kind, const char *tok, uint32_t *out)
{
    const char *c = s, *e = s + len;
    bool neg = false;
    unsigned long long v = 0;
    bool big = false;
    if (c < e && (*c == '-' || *c == '+'))
        neg = *c++ == '-';
    if (c == e)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected a %s index (an integer) in corner "
                            "'%s', found '%.*s'", kind, tok, (int)len, s);
    for (; c < e; c++) {
        if (*c < '0' || *c > '9')
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected a %s index (an integer) in "
                                "corner '%s', found '%.*s'", kind, tok, (int)len, s);
        if (v < (1ull << 40))
            v = v * 10 + (unsigned)(*c - '0');
        else
            big = true;
    }
    if (v == 0 && !big)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a %s index (1-based, or negative "
                            "from the end), found 0 in corner '%s'", kind, tok);
    if (big || v > count) {
        if (count == 0)
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a %s index, found %.*s in corner "
                                "'%s' (no %s defined yet)", kind, (int)len, s, tok, kind);
        if (neg)
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a relative %s index in -%lu..-1, "
                                "found %.*s in corner '%s'", kind, (unsigned long)count,
                                (int)len, s, tok);
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected a %s index in 1..%lu, found %.*s in "
                            "corner '%s'", kind, (unsigned long)count, (int)len, s, tok);
    }
    *out = (uint32_t)(neg ? count - v : v - 1);
    return UT_OK;
}

static ut_status grow_face(obj_reader *r, size_t need)
{
    ut_context *ctx = r->lx->ctx;
    ut_status st;
    if ((st = ut__grow(ctx, (void **)&r->fv, &r->cap_fv, need, sizeof *r->fv)) != UT_OK ||
        (st = ut__grow(ctx, (void **)&r->ft, &r->cap_ft, need, sizeof *r->ft)) != UT_OK ||
        (st = ut__grow(ctx, (void **)&r->fn, &r->cap_fn, need, sizeof *r->fn)) != UT_OK)
        return st;
    return UT_OK;
}

static ut_status st_f(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut__mesh_builder *mb = &r->mb;
    size_t k = 0;
    bool any_t = false, any_n = false;
    ut_status st;
    while (!ut__lex_eol(lx)) {
        char tok[CORNER_CAP];
        const char *s1, *s2;
        size_t len;
        if ((st = ut__lex_word(lx, false, tok, sizeof tok, "a face corner")) != UT_OK)
            return st;
        ut__printable(tok);
        len = strlen(tok);
        if ((st = grow_face(r, k + 1)) != UT_OK)
            return st;
        s1 = memchr(tok, '/', len);
        s2 = s1 ? memchr(s1 + 1, '/', len - (size_t)(s1 + 1 - tok)) : NULL;
        if (s2 && memchr(s2 + 1, '/', len - (size_t)(s2 + 1 - tok)))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a corner v, v/t, v//n or v/t/n, "
                                "found '%s'", tok);
        if ((st = index_of(r, tok, s1 ? (size_t)(s1 - tok) : len, mb->n_positions, "vertex",
                           tok, &r->fv[k])) != UT_OK)
            return st;
        r->ft[k] = r->fn[k] = UT_NO_INDEX;
        if (s1) {
            const char *t0 = s1 + 1, *t1 = s2 ? s2 : tok + len;
            if (t1 > t0) {
                if ((st = index_of(r, t0, (size_t)(t1 - t0), mb->n_uvs, "texture", tok,
                                   &r->ft[k])) != UT_OK)
                    return st;
                any_t = true;
            } else if (!s2) {
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected a texture index after '/' in "
                                    "corner '%s'", tok);
            }
            if (s2) {
                const char *n0 = s2 + 1;
                size_t nl = (size_t)(tok + len - n0);
                if (nl == 0)
                    return ut__lex_fail(lx, UT_ERR_PARSE, "expected a normal index after the "
                                        "second '/' in corner '%s'", tok);
                if ((st = index_of(r, n0, nl, mb->n_normals, "normal", tok, &r->fn[k])) != UT_OK)
                    return st;
                any_n = true;
            }
        }
        k++;
    }
    if (k < 3)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least 3 vertices after 'f', found %lu",
                            (unsigned long)k);
    r->n_faces++;
    return ut__mb_polygon(mb, k, r->fv, any_n ? r->fn : NULL, any_t ? r->ft : NULL, NULL, NULL);
}

static ut_status read_all(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_status st;
    while (!ut__lex_eof(lx)) {
        char kw[16];
        ut__lex_peek(lx, false, kw, sizeof kw);
        if (!strcmp(kw, "v") || !strcmp(kw, "vn") || !strcmp(kw, "vt") || !strcmp(kw, "f")) {
            ut__lex_word(lx, false, kw, sizeof kw, "a statement");
            st = kw[1] == 'n' ? st_vn(r) : kw[1] == 't' ? st_vt(r) : kw[0] == 'v' ? st_v(r) :
                 st_f(r);
            if (st != UT_OK)
                return st;
        }
        ut__lex_next_line(lx);           /* unknown statements: skipped whole */
    }
    if (r->n_faces == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least one face ('f'), found end of "
                            "file");
    return UT_OK;
}

ut_status ut__read_obj(ut__lex *lx, ut__read_state *rs)
{
    obj_reader r;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    ut__mb_init(&r.mb, lx->ctx);
    if ((st = read_all(&r)) == UT_OK)
        st = ut__push_mesh(&r.mb, rs);
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.fv);
    ut__free(lx->ctx, r.ft);
    ut__free(lx->ctx, r.fn);
    return st;
}
