/* src/io/rd_obj.c: Wavefront .obj geometry (docs/formats.md, ".obj"): v (with optional vertex
 * colours), vt, vn and f with every corner form (v, v/t, v//n, v/t/n), 1-based and negative
 * (relative) indices, polygons ear-clipped into triangles; mtllib and usemtl (materials from
 * rd_mtl.c).  One mesh per material used.  Other statements (o, g, s, l, p, curves ...) are
 * skipped, as OBJ readers conventionally do; but a malformed number or index in v/vt/vn/f is
 * an error, and so is an index of 0 or outside the elements defined so far. */
#include "io.h"
#include <string.h>

#define CORNER_CAP 96      /* longest corner token: three 20-digit indices and slashes fit */

typedef struct obj_reader {
    ut__lex          *lx;
    ut__read_state   *rs;
    ut__mesh_builder  mb;
    uint32_t         *fv, *ft, *fn;          /* the current face's corners */
    size_t            cap_fv, cap_ft, cap_fn;
    size_t            n_faces;
    ut_vec3f         *vcol;                  /* per position, when has_vcol */
    bool             *vcol_set;              /* [0, n_vcol_set): has this position one */
    size_t            cap_vcol, cap_vcol_set, n_vcol_set;
    bool              has_vcol;
    int               material;              /* usemtl's, or -1 */
    int              *tri_mat;               /* per triangle */
    size_t            cap_tri_mat;
} obj_reader;

/* "v x y z [w]" or "v x y z r g b [a]": w (rational curves) is checked and dropped; a vertex
 * colour (0..1, or 0..255 when a component is above 1) colours the faces around it. */
static ut_status st_v(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_vec3d p;
    ut_status st;
    double e[4], xyz[3];
    int extra = 0;
    if (ut__lex_try_numbers(lx, false, xyz, 3)) {      /* no message unless needed */
        p.x = xyz[0];
        p.y = xyz[1];
        p.z = xyz[2];
        if (ut__lex_eol(lx))
            return ut__mb_position_d(&r->mb, p);
    } else if ((st = ut__lex_coord(lx, false, &p.x, "x after 'v'")) != UT_OK ||
               (st = ut__lex_coord(lx, false, &p.y, "y after 'v'")) != UT_OK ||
               (st = ut__lex_coord(lx, false, &p.z, "z after 'v'")) != UT_OK) {
        return st;
    }
    while (extra < 4 && !ut__lex_eol(lx)) {
        if ((st = ut__lex_double(lx, false, &e[extra], "w or a colour after 'v x y z'")) != UT_OK)
            return st;
        extra++;
    }
    if ((st = ut__lex_need_eol(lx, "'v' and its numbers")) != UT_OK)
        return st;
    if ((st = ut__mb_position_d(&r->mb, p)) != UT_OK)
        return st;
    if (extra >= 3) {
        size_t i = r->mb.n_positions - 1;
        bool big = e[0] > 1 || e[1] > 1 || e[2] > 1;
        int k;
        if ((st = ut__grow(lx->ctx, (void **)&r->vcol, &r->cap_vcol, i + 1, sizeof *r->vcol)) ||
            (st = ut__grow(lx->ctx, (void **)&r->vcol_set, &r->cap_vcol_set, i + 1,
                           sizeof *r->vcol_set)))
            return st;
        for (k = 0; k < 3; k++) {
            double c = big ? e[k] / 255 : e[k];
            if (!(c >= 0 && c <= 1))
                return ut__lex_fail(lx, UT_ERR_RANGE, "expected a vertex colour in 0..1 (or "
                                    "0..255), found %g", e[k]);
            (&r->vcol[i].x)[k] = (float)c;
        }
        while (r->n_vcol_set < i)                /* the positions before it have none */
            r->vcol_set[r->n_vcol_set++] = false;
        r->vcol_set[i] = true;
        r->n_vcol_set = i + 1;
        r->has_vcol = true;
    }
    return UT_OK;
}

/* The colour of a face: the mean of its corners' vertex colours, when they all have one. */
static bool face_colour(const obj_reader *r, size_t k, ut_vec3f *c)
{
    size_t i;
    if (!r->has_vcol)
        return false;
    for (i = 0; i < k; i++)
        if (r->fv[i] >= r->n_vcol_set || !r->vcol_set[r->fv[i]])
            return false;
    *c = ut__mean_colour(r->vcol, r->fv, k);
    return true;
}

static ut_status st_vn(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_vec3f n;
    ut_status st;
    double xyz[3];
    if (ut__lex_try_numbers(lx, false, xyz, 3)) {      /* no message unless needed */
        n.x = (float)xyz[0];
        n.y = (float)xyz[1];
        n.z = (float)xyz[2];
        if ((st = ut__lex_need_eol(lx, "'vn x y z'")) != UT_OK)
            return st;
        return ut__mb_normal(&r->mb, n);
    }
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
    double uv[2];
    if (ut__lex_try_numbers(lx, false, uv, 2)) {      /* no message unless needed */
        t.x = (float)uv[0];
        t.y = (float)uv[1];
    } else {
        t.y = 0;
        if ((st = ut__lex_float(lx, false, &t.x, "u after 'vt'")) != UT_OK ||
            (!ut__lex_eol(lx) &&
             (st = ut__lex_float(lx, false, &t.y, "v after 'vt u'")) != UT_OK))
            return st;
    }
    if (!ut__lex_eol(lx)) {
        double w;
        if ((st = ut__lex_double(lx, false, &w, "w after 'vt u v'")) != UT_OK)
            return st;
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

/* A positive index in 1..count read in place at *pp, as index_of reads it; false (and *pp
 * unmoved) for anything else, which index_of then reports. */
static UT__INLINE bool fast_index(const char **pp, const char *end, size_t count, uint32_t *out)
{
    const char *q = *pp;
    uint64_t v = 0;                   /* wraps only past 19 digits, which are refused */
    ptrdiff_t nd;
#if defined(__GNUC__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    if (end - q >= 8) {               /* 1 to 7 digits from one 8-byte word */
        const uint64_t hi = 0xF0F0F0F0F0F0F0F0ull, zeros = 0x3030303030303030ull;
        uint64_t w, bad;
        memcpy(&w, q, 8);
        /* a byte is a digit when its high nibble is 3 and adding 6 keeps it so (a carry
         * out of a non-digit byte only disturbs the bytes after it) */
        bad = ((w & hi) ^ zeros) | (((w + 0x0606060606060606ull) & hi) ^ zeros);
        if (bad) {
            int len = __builtin_ctzll(bad) >> 3;
            if (len == 0)
                return false;
            /* the digits to the word's top (the first the most significant), then paired
             * up: bytes 10a + b, 16-bit lanes 100 ab + cd, the word 10^4 abcd + efgh */
            w = (w - zeros) << (64 - 8 * len);
            w = (w * 10 + (w >> 8)) & 0x00FF00FF00FF00FFull;
            w = (w * 100 + (w >> 16)) & 0x0000FFFF0000FFFFull;
            v = (w * 10000 + (w >> 32)) & 0xFFFFFFFFull;
            if (v == 0 || v > count)
                return false;
            *out = (uint32_t)(v - 1);
            *pp = q + len;
            return true;
        }
    }
#endif
    while (q < end && (unsigned char)(*q - '0') < 10)
        v = v * 10 + (uint64_t)(*q++ - '0');
    nd = q - *pp;
    if (nd == 0 || nd >= 12 || v == 0 || v > count)
        return false;
    *out = (uint32_t)(v - 1);
    *pp = q;
    return true;
}

/* The common corners (v, v/t, v//n, v/t/n of positive indices in range) read in place into
 * corner k; false leaves the cursor for the general path below (and its messages). */
static UT__INLINE bool fast_corner(obj_reader *r, size_t k, bool *any_t, bool *any_n)
{
    const ut__mesh_builder *mb = &r->mb;
    const char *q = r->lx->p, *end = r->lx->end;
    uint32_t v, t = UT_NO_INDEX, n = UT_NO_INDEX;
    if (!fast_index(&q, end, mb->n_positions, &v))
        return false;
    if (q < end && *q == '/') {
        q++;
        if (q < end && *q != '/' && !fast_index(&q, end, mb->n_uvs, &t))
            return false;
        if (q < end && *q == '/') {
            q++;
            if (!fast_index(&q, end, mb->n_normals, &n))
                return false;
        } else if (t == UT_NO_INDEX) {
            return false;
        }
    }
    if (q < end && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\n')
        return false;
    r->fv[k] = v;
    r->ft[k] = t;
    r->fn[k] = n;
    *any_t |= t != UT_NO_INDEX;
    *any_n |= n != UT_NO_INDEX;
    r->lx->p = q;
    return true;
}

static ut_status st_f(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut__mesh_builder *mb = &r->mb;
    size_t k = 0;
    bool any_t = false, any_n = false;
    ut_status st;
    for (;;) {                  /* the common corners in place, then the general loop below */
        const char *q = lx->p;
        while (q < lx->end && (*q == ' ' || *q == '\t'))
            q++;
        lx->p = q;
        if (q >= lx->end || *q < '0' || *q > '9')
            break;
        if ((k >= r->cap_fv || k >= r->cap_ft || k >= r->cap_fn) &&
            (st = grow_face(r, k + 1)) != UT_OK)
            return st;
        if (!fast_corner(r, k, &any_t, &any_n))
            break;
        k++;
    }
    while (!ut__lex_eol(lx)) {
        char tok[CORNER_CAP];
        const char *s1, *s2;
        size_t len;
        if ((st = grow_face(r, k + 1)) != UT_OK)
            return st;
        if (fast_corner(r, k, &any_t, &any_n)) {
            k++;
            continue;
        }
        if ((st = ut__lex_word(lx, false, tok, sizeof tok, "a face corner")) != UT_OK)
            return st;
        ut__printable(tok);
        len = strlen(tok);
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
    {
        size_t t0 = mb->n_tris, t;
        ut_vec3f c;
        bool coloured = face_colour(r, k, &c);
        if ((st = ut__mb_polygon(mb, k, r->fv, any_n ? r->fn : NULL, any_t ? r->ft : NULL,
                                 coloured ? &c : NULL, coloured ? &c : NULL)) != UT_OK)
            return st;
        if ((st = ut__grow(lx->ctx, (void **)&r->tri_mat, &r->cap_tri_mat, mb->n_tris,
                           sizeof *r->tri_mat)) != UT_OK)
            return st;
        for (t = t0; t < mb->n_tris; t++)
            r->tri_mat[t] = r->material;
    }
    return UT_OK;
}

/* "mtllib FILE ...": each library relative to the OBJ's folder; a missing one is a warning. */
static ut_status st_mtllib(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_status st;
    while (!ut__lex_eol(lx)) {
        char file[1024], *path;
        if ((st = ut__lex_word(lx, false, file, sizeof file, "a material library")) != UT_OK)
            return st;
        if (!(path = ut__path_join(lx->ctx, r->rs->dir, file)))
            return ut__nomem(lx->ctx, "a path");
        st = ut__read_mtl(lx->ctx, path, r->rs);
        if (st == UT_ERR_IO) {
            char inner[UT__ERR_CAP];
            ut__error_take(lx->ctx, inner, sizeof inner);
            ut__scene_warn(r->rs->sc, "%s:%d: material library not read (%s): its materials "
                           "are the default material", lx->name, lx->line, inner);
            st = UT_OK;
        }
        ut__free(lx->ctx, path);
        if (st != UT_OK) {
            char inner[UT__ERR_CAP];
            ut__error_take(lx->ctx, inner, sizeof inner);
            return ut__fail(lx->ctx, st, "%s (mtllib at %s:%d)", inner, lx->name, lx->line);
        }
    }
    return UT_OK;
}

/* "usemtl NAME" (the rest of the line, spaces allowed): the material of the faces after it
 * (an unknown name: the default, warned). */
static ut_status st_usemtl(obj_reader *r)
{
    ut__lex *lx = r->lx;
    char name[256];
    ut_status st;
    if ((st = ut__lex_rest(lx, name, sizeof name, "a material name")) != UT_OK)
        return st;
    r->material = ut__find_material(r->rs->sc, name);
    if (r->material < 0) {
        r->material = -1;
        ut__scene_warn(r->rs->sc, "%s:%d: usemtl '%s': no mtllib read defines it: the faces "
                       "use the default material", lx->name, lx->line, name);
    }
    return UT_OK;
}

/* The statement at the cursor when it is "v", "vn", "vt" or "f" followed by a space or a
 * tab: its reader and the keyword's length; NULL for anything else. */
typedef ut_status (*stmt_fn)(obj_reader *r);
static stmt_fn fast_statement(const ut__lex *lx, int *len)
{
    const char *q = lx->p;
    if (lx->end - q < 3)
        return NULL;
    if (q[1] == ' ' || q[1] == '\t') {
        *len = 1;
        return q[0] == 'v' ? st_v : q[0] == 'f' ? st_f : NULL;
    }
    if (q[0] != 'v' || (q[2] != ' ' && q[2] != '\t'))
        return NULL;
    *len = 2;
    return q[1] == 'n' ? st_vn : q[1] == 't' ? st_vt : NULL;
}

static ut_status read_all(obj_reader *r)
{
    ut__lex *lx = r->lx;
    ut_status st;
    for (;;) {
        char kw[16];
        int len;
        stmt_fn fn;
        /* a line starting with v or f starts with its statement: nothing to skip */
        if (!(lx->p < lx->end && (*lx->p == 'v' || *lx->p == 'f')) && ut__lex_eof(lx))
            break;
        if ((fn = fast_statement(lx, &len)) != NULL) {   /* v, vn, vt, f: keyword not copied */
            lx->p += len;
            if ((st = fn(r)) != UT_OK)
                return st;
            if (lx->p < lx->end && *lx->p == '\n') {     /* where the statements stop */
                lx->p++;
                lx->line++;
            } else {
                ut__lex_next_line(lx);
            }
            continue;
        }
        ut__lex_peek(lx, false, kw, sizeof kw);
        if (!strcmp(kw, "v") || !strcmp(kw, "vn") || !strcmp(kw, "vt") || !strcmp(kw, "f")) {
            ut__lex_word(lx, false, kw, sizeof kw, "a statement");
            st = kw[1] == 'n' ? st_vn(r) : kw[1] == 't' ? st_vt(r) : kw[0] == 'v' ? st_v(r) :
                 st_f(r);
            if (st != UT_OK)
                return st;
        } else if (!strcmp(kw, "mtllib") || !strcmp(kw, "usemtl")) {
            ut__lex_word(lx, false, kw, sizeof kw, "a statement");
            if ((st = kw[0] == 'm' ? st_mtllib(r) : st_usemtl(r)) != UT_OK)
                return st;
        }
        ut__lex_next_line(lx);           /* unknown statements: skipped whole */
    }
    if (r->n_faces == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least one face ('f'), found end of "
                            "file");
    return UT_OK;
}

/* The triangles of material m as their own mesh (the elements they use, renumbered). */
static ut_status push_part(obj_reader *r, int m, uint32_t *map_p, uint32_t *map_n,
                           uint32_t *map_t)
{
    const ut__mesh_builder *all = &r->mb;
    ut__mesh_builder mb;
    ut__read_state sub = *r->rs;
    size_t t;
    int k;
    ut_status st = UT_OK;
    ut__mb_init(&mb, r->lx->ctx);
    memset(map_p, 0xff, all->n_positions * sizeof *map_p);
    if (map_n)
        memset(map_n, 0xff, all->n_normals * sizeof *map_n);
    if (map_t)
        memset(map_t, 0xff, all->n_uvs * sizeof *map_t);
    for (t = 0; t < all->n_tris && st == UT_OK; t++) {
        uint32_t v[3], n[3], u[3];
        bool has_n = all->nrm_idx && map_n, has_t = all->uv_idx && map_t;
        if (r->tri_mat[t] != m)
            continue;
        for (k = 0; k < 3 && st == UT_OK; k++) {
            uint32_t pi = all->pos_idx[3 * t + (size_t)k];
            uint32_t ni = has_n ? all->nrm_idx[3 * t + (size_t)k] : UT_NO_INDEX;
            uint32_t ti = has_t ? all->uv_idx[3 * t + (size_t)k] : UT_NO_INDEX;
            if (map_p[pi] == UT_NO_INDEX) {
                map_p[pi] = (uint32_t)mb.n_positions;
                st = ut__mb_position_d(&mb, all->positions[pi]);
            }
            if (st == UT_OK && ni != UT_NO_INDEX && map_n[ni] == UT_NO_INDEX) {
                map_n[ni] = (uint32_t)mb.n_normals;
                st = ut__mb_normal(&mb, all->normals[ni]);
            }
            if (st == UT_OK && ti != UT_NO_INDEX && map_t[ti] == UT_NO_INDEX) {
                map_t[ti] = (uint32_t)mb.n_uvs;
                st = ut__mb_uv(&mb, all->uvs[ti]);
            }
            v[k] = map_p[pi];
            n[k] = ni == UT_NO_INDEX ? UT_NO_INDEX : map_n[ni];
            u[k] = ti == UT_NO_INDEX ? UT_NO_INDEX : map_t[ti];
        }
        if (st == UT_OK)                   /* colours matter only without a material */
            st = ut__mb_tri(&mb, v, has_n ? n : NULL, has_t ? u : NULL,
                            m < 0 && all->has_colors ? &all->front[t] : NULL,
                            m < 0 && all->has_colors ? &all->back[t] : NULL);
    }
    sub.material = m;
    if (st == UT_OK)
        st = ut__push_mesh(&mb, &sub);
    ut__mb_free(&mb);
    return st;
}

/* One mesh per material the faces use, in order of first use (a material set by an including
 * .utah file wins over usemtl: then one mesh). */
static ut_status push_meshes(obj_reader *r)
{
    ut_context *ctx = r->lx->ctx;
    const ut__mesh_builder *mb = &r->mb;
    uint32_t *map_p = NULL, *map_n = NULL, *map_t = NULL;
    bool *done;
    size_t t, n_mat = r->rs->sc->n_materials + 1;
    ut_status st = UT_OK;
    bool several = false;
    for (t = 1; t < mb->n_tris && !several; t++)
        several = r->tri_mat[t] != r->tri_mat[0];
    if (r->rs->material >= 0 || !several) {
        ut__read_state sub = *r->rs;
        if (r->rs->material < 0)
            sub.material = r->tri_mat[0];
        return ut__push_mesh(&r->mb, &sub);
    }
    done = ut__calloc(ctx, n_mat, sizeof *done);
    map_p = ut__alloc_array(ctx, mb->n_positions, sizeof *map_p);
    map_n = mb->n_normals ? ut__alloc_array(ctx, mb->n_normals, sizeof *map_n) : NULL;
    map_t = mb->n_uvs ? ut__alloc_array(ctx, mb->n_uvs, sizeof *map_t) : NULL;
    if (!done || !map_p || (mb->n_normals && !map_n) || (mb->n_uvs && !map_t))
        st = ut__nomem(ctx, "the OBJ material groups");
    for (t = 0; t < mb->n_tris && st == UT_OK; t++) {
        int m = r->tri_mat[t];
        if (done[m + 1])
            continue;
        done[m + 1] = true;
        st = push_part(r, m, map_p, map_n, map_t);
    }
    ut__free(ctx, done);
    ut__free(ctx, map_p);
    ut__free(ctx, map_n);
    ut__free(ctx, map_t);
    return st;
}

ut_status ut__read_obj(ut__lex *lx, ut__read_state *rs)
{
    obj_reader r;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    r.rs = rs;
    r.material = -1;
    ut__mb_init(&r.mb, lx->ctx);
    if ((st = read_all(&r)) == UT_OK)
        st = push_meshes(&r);
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.fv);
    ut__free(lx->ctx, r.ft);
    ut__free(lx->ctx, r.fn);
    ut__free(lx->ctx, r.vcol);
    ut__free(lx->ctx, r.vcol_set);
    ut__free(lx->ctx, r.tri_mat);
    return st;
}
