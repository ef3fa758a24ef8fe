/* src/io/rd_ply.c: the Stanford PLY polygon format (docs/formats.md, ".ply"), ASCII and binary
 * little- and big-endian. From "vertex": x y z, nx ny nz, red green blue (integer types
 * 0..max, float types any finite value >= 0), u v (or s t, texture_u texture_v); from "face":
 * the list vertex_indices (or vertex_index) of any integer type, and red green blue. Every
 * other element and property is read past and dropped. Polygons are ear-clipped into
 * triangles. Vertex colours become the mean colour of each face and stay per position as the
 * mesh's vertex colours (ut_mesh_desc.colors: the unlit mode interpolates them). Errors name
 * the header line, the ASCII body line, or the binary body's byte offset. */
#include "io.h"
#include <float.h>
#include <math.h>
#include <string.h>

#define MAX_PROPS 64
#define MAX_ELEMS 32
#define PRE_CAP   16           /* ASCII values read ahead in one pass over a line */

typedef enum ptype { P_NONE, P_I8, P_U8, P_I16, P_U16, P_I32, P_U32, P_F32, P_F64 } ptype;
static const struct { const char *a, *b; int size; } types[] = {
    { "", "", 0 }, { "char", "int8", 1 }, { "uchar", "uint8", 1 }, { "short", "int16", 2 },
    { "ushort", "uint16", 2 }, { "int", "int32", 4 }, { "uint", "uint32", 4 },
    { "float", "float32", 4 }, { "double", "float64", 8 }
};

/* What a property is for. */
typedef enum prole {
    R_SKIP, R_X, R_Y, R_Z, R_NX, R_NY, R_NZ, R_RED, R_GREEN, R_BLUE, R_U, R_V, R_INDICES
} prole;

typedef struct pprop {
    ptype type, count_type;    /* count_type != P_NONE: a list */
    prole role;
} pprop;

typedef struct pelem {
    char   name[32];
    size_t count;
    pprop  props[MAX_PROPS];
    int    n_props;
    bool   is_vertex, is_face;
    bool   prefetch;           /* ASCII, no list, at most PRE_CAP properties: read a line at once */
    size_t size;               /* binary bytes of an element without lists */
} pelem;

typedef enum pformat { F_ASCII, F_LE, F_BE } pformat;

typedef struct ply_reader {
    ut__lex          *lx;
    ut__mesh_builder  mb;
    pformat           format;
    pelem             elems[MAX_ELEMS];
    int               n_elems;
    const unsigned char *file, *p, *end;   /* the file, the binary body's cursor and end */
    ut_vec3f         *vcol;                /* per-vertex colours, or NULL */
    bool              has_n, has_uv, has_vcol, has_fcol;
    uint32_t         *fv;                  /* the current face's corners */
    size_t            cap_fv;
    size_t            n_faces;
    double            pre[PRE_CAP];        /* ASCII values read ahead: [i_pre, n_pre) left */
    int               n_pre, i_pre;
} ply_reader;

static bool is_float(ptype t) { return t == P_F32 || t == P_F64; }

static ptype type_of(const char *s)
{
    int i;
    for (i = 1; i < (int)(sizeof types / sizeof types[0]); i++)
        if (!strcmp(s, types[i].a) || !strcmp(s, types[i].b))
            return (ptype)i;
    return P_NONE;
}

static prole role_of(const pelem *e, const char *name, bool list)
{
    static const struct { const char *name; prole role; } vr[] = {
        { "x", R_X }, { "y", R_Y }, { "z", R_Z }, { "nx", R_NX }, { "ny", R_NY }, { "nz", R_NZ },
        { "red", R_RED }, { "green", R_GREEN }, { "blue", R_BLUE }, { "diffuse_red", R_RED },
        { "diffuse_green", R_GREEN }, { "diffuse_blue", R_BLUE }, { "u", R_U }, { "v", R_V },
        { "s", R_U }, { "t", R_V }, { "texture_u", R_U }, { "texture_v", R_V },
        { "texture_s", R_U }, { "texture_t", R_V }
    };
    size_t i;
    if (e->is_face) {
        if (list)
            return !strcmp(name, "vertex_indices") || !strcmp(name, "vertex_index") ? R_INDICES
                                                                                      : R_SKIP;
        return !strcmp(name, "red") ? R_RED : !strcmp(name, "green") ? R_GREEN :
               !strcmp(name, "blue") ? R_BLUE : R_SKIP;
    }
    if (!e->is_vertex || list)
        return R_SKIP;
    for (i = 0; i < sizeof vr / sizeof vr[0]; i++)
        if (!strcmp(name, vr[i].name))
            return vr[i].role;
    return R_SKIP;
}

/* ---- header ---- */

static ut_status header_property(ply_reader *r, pelem *e)
{
    ut__lex *lx = r->lx;
    char w[64], name[64];
    pprop pr;
    ut_status st;
    memset(&pr, 0, sizeof pr);
    if ((st = ut__lex_word(lx, false, w, sizeof w, "a property type")) != UT_OK)
        return st;
    if (!strcmp(w, "list")) {
        if ((st = ut__lex_word(lx, false, w, sizeof w, "the list's count type")) != UT_OK)
            return st;
        pr.count_type = type_of(w);
        if (pr.count_type == P_NONE || is_float(pr.count_type))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected an integer count type (uchar, "
                                "ushort, uint, char, short, int) after 'property list', found "
                                "'%s'", w);
        if ((st = ut__lex_word(lx, false, w, sizeof w, "the list's item type")) != UT_OK)
            return st;
    }
    pr.type = type_of(w);
    if (pr.type == P_NONE)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a property type (char uchar short ushort "
                            "int uint float double, or int8 .. float64), found '%s'", w);
    if ((st = ut__lex_word(lx, false, name, sizeof name, "a property name")) != UT_OK)
        return st;
    pr.role = role_of(e, name, pr.count_type != P_NONE);
    if (pr.role == R_INDICES && is_float(pr.type))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected an integer item type for '%s', found %s",
                            name, types[pr.type].a);
    if (e->n_props >= MAX_PROPS)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected at most %d properties per element",
                            MAX_PROPS);
    e->props[e->n_props++] = pr;
    return ut__lex_need_eol(lx, "the property");
}

static ut_status header_element(ply_reader *r)
{
    ut__lex *lx = r->lx;
    pelem *e;
    long n;
    ut_status st;
    if (r->n_elems >= MAX_ELEMS)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected at most %d elements", MAX_ELEMS);
    e = &r->elems[r->n_elems];
    memset(e, 0, sizeof *e);
    if ((st = ut__lex_word(lx, false, e->name, sizeof e->name, "an element name")) != UT_OK)
        return st;
    if ((st = ut__lex_long(lx, false, 0, (long)UT__MAX_ELEMENTS, &n, "the element count")) !=
        UT_OK)
        return st;
    if ((size_t)n > ut__lex_left(lx))
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a count the %lu bytes left in the file "
                            "can hold for element '%s', found %ld",
                            (unsigned long)ut__lex_left(lx), e->name, n);
    e->count = (size_t)n;
    e->is_vertex = !strcmp(e->name, "vertex");
    e->is_face = !strcmp(e->name, "face");
    r->n_elems++;
    return ut__lex_need_eol(lx, "the element");
}

static ut_status header(ply_reader *r)
{
    ut__lex *lx = r->lx;
    char w[64];
    ut_status st;
    if (ut__lex_word(lx, false, w, sizeof w, "'ply'") != UT_OK || strcmp(w, "ply"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'ply' on the first line (a PLY file)");
    ut__lex_next_line(lx);
    for (;;) {
        if (ut__lex_eof(lx))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'end_header', found end of file");
        if ((st = ut__lex_word(lx, true, w, sizeof w, "a header keyword")) != UT_OK)
            return st;
        if (!strcmp(w, "end_header"))
            break;
        if (!strcmp(w, "comment") || !strcmp(w, "obj_info")) {
            ut__lex_next_line(lx);
            continue;
        }
        if (!strcmp(w, "format")) {
            char f[32], v[16];
            if ((st = ut__lex_word(lx, false, f, sizeof f, "a format")) != UT_OK ||
                (st = ut__lex_word(lx, false, v, sizeof v, "the format version")) != UT_OK)
                return st;
            if (!strcmp(f, "ascii")) r->format = F_ASCII;
            else if (!strcmp(f, "binary_little_endian")) r->format = F_LE;
            else if (!strcmp(f, "binary_big_endian")) r->format = F_BE;
            else
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected ascii, binary_little_endian or "
                                    "binary_big_endian after 'format', found '%s'", f);
            if (strcmp(v, "1.0"))
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected format version 1.0, found '%s'",
                                    v);
            if ((st = ut__lex_need_eol(lx, "the format")) != UT_OK)
                return st;
        } else if (!strcmp(w, "element")) {
            if ((st = header_element(r)) != UT_OK)
                return st;
        } else if (!strcmp(w, "property")) {
            if (r->n_elems == 0)
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected an 'element' before 'property'");
            if ((st = header_property(r, &r->elems[r->n_elems - 1])) != UT_OK)
                return st;
        } else {
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a header line (format, element, "
                                "property, comment, obj_info, end_header), found '%s'", w);
        }
        ut__lex_next_line(lx);
    }
    /* the body starts after end_header's line break */
    while (lx->p < lx->end && (*lx->p == ' ' || *lx->p == '\t' || *lx->p == '\r'))
        lx->p++;
    if (lx->p < lx->end && *lx->p == '\n') {
        lx->p++;
        lx->line++;
    }
    return UT_OK;
}

/* Check what the elements provide against what the mesh needs. */
static ut_status check_roles(ply_reader *r)
{
    int i, j;
    bool have[R_INDICES + 1], vertex = false, face = false;
    memset(have, 0, sizeof have);
    for (i = 0; i < r->n_elems; i++) {
        const pelem *e = &r->elems[i];
        vertex |= e->is_vertex;
        face |= e->is_face;
        for (j = 0; j < e->n_props; j++) {
            if (e->is_face && (e->props[j].role == R_RED || e->props[j].role == R_GREEN ||
                               e->props[j].role == R_BLUE))
                r->has_fcol = true;
            else
                have[e->props[j].role] = true;
        }
    }
    if (!vertex || !have[R_X] || !have[R_Y] || !have[R_Z])
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected an element 'vertex' with properties "
                            "x, y and z in the header");
    if (!face || !have[R_INDICES])
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected an element 'face' with a list "
                            "property vertex_indices (or vertex_index) in the header");
    r->has_n = have[R_NX] && have[R_NY] && have[R_NZ];
    r->has_uv = have[R_U] && have[R_V];
    r->has_vcol = have[R_RED] && have[R_GREEN] && have[R_BLUE];
    r->has_fcol = r->has_fcol && !r->has_vcol;
    return UT_OK;
}

/* ---- body values ---- */

static uint64_t load_bits(const unsigned char *p, int size, bool be)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < size; i++)
        v |= (uint64_t)p[be ? size - 1 - i : i] << (8 * i);
    return v;
}

/* x == floor(x) without the call: below 2^52 by truncation, above it every double is one
 * (and a NaN is not). */
static bool is_integer(double x)
{
    return fabs(x) < 4503599627370496.0 ? (double)(int64_t)x == x : x == x;
}

/* load_bits with the common sizes spelled out (compilers make them one load, swapped for
 * big-endian). */
static UT__INLINE uint64_t bits_of(const unsigned char *p, int size, bool be)
{
    uint64_t a = p[0], b, c, d;
    switch (size) {
    case 1: return a;
    case 2: b = p[1]; return be ? a << 8 | b : b << 8 | a;
    case 4:
        b = p[1]; c = p[2]; d = p[3];
        return be ? a << 24 | b << 16 | c << 8 | d : d << 24 | c << 16 | b << 8 | a;
    default: return load_bits(p, size, be);
    }
}

/* The binary value of type t at p (format f) as a double; integers are exact. */
static UT__INLINE double decode(const unsigned char *p, ptype t, pformat f)
{
    uint64_t b = bits_of(p, types[t].size, f == F_BE);
    double d;
    switch (t) {
    case P_I8: return (double)(int8_t)(uint8_t)b;
    case P_U8: case P_U16: case P_U32: return (double)b;
    case P_I16: return (double)(int16_t)(uint16_t)b;
    case P_I32: return (double)(int32_t)(uint32_t)b;
    case P_F32: { uint32_t u = (uint32_t)b; float x; memcpy(&x, &u, 4); return x; }
    case P_F64: memcpy(&d, &b, 8); return d;
    default: return 0;
    }
}

/* The next value of type t as a double; integers are exact. */
static ut_status value(ply_reader *r, ptype t, double *out, const char *what)
{
    int size = types[t].size;
    if (r->format == F_ASCII) {
        ut_status st = UT_OK;
        if (r->i_pre < r->n_pre)
            *out = r->pre[r->i_pre++];
        else
            st = ut__lex_double(r->lx, true, out, what);
        if (st != UT_OK)
            return st;
        if (!is_float(t) && !is_integer(*out))
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected an integer for %s, found %g",
                                what, *out);
        return UT_OK;
    }
    if ((size_t)(r->end - r->p) < (size_t)size)
        return ut__fail(r->lx->ctx, UT_ERR_PARSE, "%s: byte %lu: expected %s, found end of file",
                        r->lx->name, (unsigned long)(r->p - r->file), what);
    *out = decode(r->p, t, r->format);
    r->p += size;
    if (!isfinite(*out))
        return ut__fail(r->lx->ctx, UT_ERR_PARSE, "%s: byte %lu: expected a finite number for "
                        "%s, found %g", r->lx->name, (unsigned long)(r->p - size - r->file), what,
                        *out);
    return UT_OK;
}

/* A failure at the current place of the body: its line (ASCII) or byte offset (binary). */
static ut_status body_fail(ply_reader *r, ut_status st, const char *fmt, const char *what,
                           double v)
{
    char msg[256];
    snprintf(msg, sizeof msg, fmt, what, v);
    if (r->format == F_ASCII)
        return ut__lex_fail(r->lx, st, "%s", msg);
    return ut__fail(r->lx->ctx, st, "%s: byte %lu: %s", r->lx->name,
                    (unsigned long)(r->p - r->file), msg);
}

/* A colour value: integer types scaled by their maximum (0..max), float types as given
 * (finite, >= 0: linear radiances such as a radiosity solution's may exceed 1). */
static const double colour_max[] = { 1, 127, 255, 32767, 65535, 2147483647.0, 4294967295.0,
                                     1, 1 };

static ut_status colour_value(ply_reader *r, ptype t, double v, const char *what, float *out)
{
    const double *max = colour_max;
    bool is_float = max[t] == 1;
    double c = v / max[t];
    if (is_float && !(c >= 0 && c <= FLT_MAX))
        return body_fail(r, UT_ERR_RANGE, "expected a finite %s colour >= 0 (a float type), "
                         "found %g", what, v);
    if (!is_float && !(c >= 0 && c <= 1))
        return body_fail(r, UT_ERR_RANGE, "expected a %s colour in 0..the integer type's "
                         "maximum, found %g", what, v);
    *out = (float)c;
    return UT_OK;
}

/* ---- body elements ---- */

typedef struct item {
    ut_vec3f p, n, col;
    ut_vec2f uv;
} item;

static ut_status face_end(ply_reader *r, size_t k, const item *it)
{
    ut_vec3f col = it->col;
    if (k < 3)
        return body_fail(r, UT_ERR_PARSE, "expected at least 3 %s in a face, found %g",
                         "vertex indices", (double)k);
    if (r->has_vcol)
        col = ut__mean_colour(r->vcol, r->fv, k);
    r->n_faces++;
    return ut__mb_polygon(&r->mb, k, r->fv, r->has_n ? r->fv : NULL, r->has_uv ? r->fv : NULL,
                          r->has_vcol || r->has_fcol ? &col : NULL,
                          r->has_vcol || r->has_fcol ? &col : NULL);
}

/* A list property: its count, then its items (vertex indices kept for a face). */
static ut_status list(ply_reader *r, const pelem *e, const pprop *pr, size_t *k)
{
    double d;
    size_t n, i, left;
    ut_status st;
    /* ASCII triangles ("3 i j k"): the count and the items read in one pass; anything else
     * (another count, a short line, a malformed number) leaves the cursor for value() */
    if (r->format == F_ASCII && pr->role == R_INDICES && r->i_pre >= r->n_pre) {
        ut__lex save = *r->lx;
        if (ut__lex_try_numbers(r->lx, true, r->pre, 4) && r->pre[0] == 3) {
            r->n_pre = 4;
            r->i_pre = 0;
        } else {
            *r->lx = save;
        }
    }
    if ((st = value(r, pr->count_type, &d, "a list count")) != UT_OK)
        return st;
    left = r->format == F_ASCII ? ut__lex_left(r->lx) : (size_t)(r->end - r->p);
    if (d < 0 || (d > (double)left && r->i_pre >= r->n_pre))   /* read ahead: they are there */
        return body_fail(r, UT_ERR_RANGE, "expected a %s list count no larger than the bytes "
                         "left, found %g", e->name, d);
    n = (size_t)d;
    if (pr->role == R_INDICES) {
        if ((st = ut__grow(r->lx->ctx, (void **)&r->fv, &r->cap_fv, n ? n : 1,
                           sizeof *r->fv)) != UT_OK)
            return st;
        *k = n;
    }
    /* the items on the count's line read in one pass where they are all plain numbers (else
     * value() reads them one by one, with its messages) */
    if (r->format == F_ASCII && n > 0 && n <= PRE_CAP && r->i_pre >= r->n_pre &&
        ut__lex_try_numbers(r->lx, false, r->pre, (int)n)) {
        r->n_pre = (int)n;
        r->i_pre = 0;
    }
    for (i = 0; i < n; i++) {
        if ((st = value(r, pr->type, &d, "a list item")) != UT_OK)
            return st;
        if (pr->role != R_INDICES)
            continue;
        if (d < 0 || d >= (double)r->mb.n_positions)
            return body_fail(r, UT_ERR_RANGE, "expected a %s in 0..the vertex count - 1, "
                             "found %g", "vertex index", d);
        r->fv[i] = (uint32_t)d;
    }
    r->n_pre = r->i_pre = 0;
    return UT_OK;
}

static ut_status read_item(ply_reader *r, const pelem *e)
{
    item it;
    size_t k = 0;
    int j;
    ut_status st;
    memset(&it, 0, sizeof it);
    r->n_pre = r->i_pre = 0;
    if (e->prefetch && ut__lex_try_numbers(r->lx, true, r->pre, e->n_props))
        r->n_pre = e->n_props;
    for (j = 0; j < e->n_props; j++) {
        const pprop *pr = &e->props[j];
        double d;
        if (pr->count_type != P_NONE) {
            if ((st = list(r, e, pr, &k)) != UT_OK)
                return st;
            continue;
        }
        if ((st = value(r, pr->type, &d, "a property value")) != UT_OK)
            return st;
        if (pr->role >= R_X && pr->role <= R_V && pr->role != R_RED && pr->role != R_GREEN &&
            pr->role != R_BLUE && fabs(d) > 3.0e38) {     /* it becomes a float */
            static const char *const names[] = { "", "x", "y", "z", "nx", "ny", "nz", "", "",
                                                 "", "u", "v" };
            char what[48];
            snprintf(what, sizeof what, "vertex %s", names[pr->role]);
            if (r->format != F_ASCII)
                r->p -= types[pr->type].size;            /* name the value's own offset */
            return body_fail(r, UT_ERR_RANGE, "expected a %s within float range, found %g",
                             what, d);
        }
        switch (pr->role) {
        case R_X: it.p.x = (float)d; break;
        case R_Y: it.p.y = (float)d; break;
        case R_Z: it.p.z = (float)d; break;
        case R_NX: it.n.x = (float)d; break;
        case R_NY: it.n.y = (float)d; break;
        case R_NZ: it.n.z = (float)d; break;
        case R_U: it.uv.x = (float)d; break;
        case R_V: it.uv.y = (float)d; break;
        case R_RED: st = colour_value(r, pr->type, d, "red", &it.col.x); break;
        case R_GREEN: st = colour_value(r, pr->type, d, "green", &it.col.y); break;
        case R_BLUE: st = colour_value(r, pr->type, d, "blue", &it.col.z); break;
        default: break;
        }
        if (st != UT_OK)
            return st;
    }
    if (e->is_face)
        return face_end(r, k, &it);
    if (!e->is_vertex)
        return UT_OK;
    if ((st = ut__mb_position(&r->mb, it.p)) != UT_OK)
        return st;
    if (r->has_n && (st = ut__mb_normal(&r->mb, it.n)) != UT_OK)
        return st;
    if (r->has_uv && (st = ut__mb_uv(&r->mb, it.uv)) != UT_OK)
        return st;
    if (r->has_vcol)
        r->vcol[r->mb.n_positions - 1] = it.col;
    return UT_OK;
}

/* ---- the common ASCII items in one pass ---- */

/* A vertex of plain numbers on one line (an element without lists), its values checked as
 * value(), read_item() and colour_value() check them and written into the builder in place
 * where it has room: the same values as read_item(); false leaves the lexer as it was, for
 * read_item() and its messages. */
static bool fast_vertex(ply_reader *r, const pelem *e)
{
    ut__lex *lx = r->lx, save = *lx;
    ut__mesh_builder *mb = &r->mb;
    double *d = r->pre;
    const unsigned char *p = r->p;
    size_t i = mb->n_positions;
    item it;
    int j;
    if (!ut__mb_room(mb, 1, r->has_n, 0) || (r->has_uv && mb->n_uvs >= mb->cap_t))
        return false;
    if (r->format != F_ASCII) {          /* binary: the element's bytes are all there */
        if ((size_t)(r->end - p) < e->size)
            return false;
        for (j = 0; j < e->n_props; j++) {
            d[j] = decode(p, e->props[j].type, r->format);
            p += types[e->props[j].type].size;
            if (!isfinite(d[j]) || fabs(d[j]) > 3.0e38)
                return false;
        }
    } else if (!ut__lex_try_numbers(lx, true, d, e->n_props)) {
        return false;
    }
    memset(&it, 0, sizeof it);
    for (j = 0; j < e->n_props; j++) {
        ptype t = e->props[j].type;
        float f = (float)d[j];
        double c = d[j] / colour_max[t];
        if (r->format == F_ASCII && !is_float(t) && !is_integer(d[j]))
            goto fail;
        switch (e->props[j].role) {
        case R_X: it.p.x = f; break;
        case R_Y: it.p.y = f; break;
        case R_Z: it.p.z = f; break;
        case R_NX: it.n.x = f; break;
        case R_NY: it.n.y = f; break;
        case R_NZ: it.n.z = f; break;
        case R_U: it.uv.x = f; break;
        case R_V: it.uv.y = f; break;
        case R_RED: case R_GREEN: case R_BLUE:
            if (!(c >= 0 && c <= (is_float(t) ? FLT_MAX : 1)))
                goto fail;
            (&it.col.x)[e->props[j].role - R_RED] = (float)c;
            break;
        default: break;
        }
    }
    mb->positions[i].x = it.p.x;
    mb->positions[i].y = it.p.y;
    mb->positions[i].z = it.p.z;
    mb->n_positions = i + 1;
    if (r->has_n)
        mb->normals[mb->n_normals++] = it.n;
    if (r->has_uv)
        mb->uvs[mb->n_uvs++] = it.uv;
    if (r->has_vcol)
        r->vcol[i] = it.col;
    r->p = p;
    return true;
fail:
    *lx = save;
    return false;
}

/* A triangle "3 i j k" on one line of a face element whose one property is its index list,
 * without colours, written in place where the builder has room and its index arrays are
 * those of the faces before: the same as list() and face_end(); false leaves the lexer as
 * it was, for them. */
static bool is_end(const ut__lex *lx, const char *q)
{
    return q >= lx->end || *q == ' ' || *q == '\n' || *q == '\t' || *q == '\r' || *q == '\f' ||
           *q == '\v';
}

/* "3 i j k" of plain digits (no sign, point or exponent) on one line after blanks and line
 * breaks, each index below np, read in place: what ut__lex_try_numbers reads them as (its
 * blanks, its token ends), without their conversion to double; false reads nothing. */
static bool digit_face(ut__lex *lx, size_t np, uint32_t v[3])
{
    const char *q = lx->p, *end = lx->end;
    int line = lx->line, k;
    while (q < end && (*q == ' ' || *q == '\t' || *q == '\r' || *q == '\n')) /* as try's */
        line += *q++ == '\n';
    if (end - q < 2 || q[0] != '3' || (q[1] != ' ' && q[1] != '\t'))
        return false;
    q++;
    for (k = 0; k < 3; k++) {
        uint64_t x = 0;
        const char *d0;
        while (q < end && (*q == ' ' || *q == '\t'))
            q++;
        d0 = q;
        while (q < end && (unsigned char)(*q - '0') < 10 && q - d0 < 10)
            x = x * 10 + (uint64_t)(*q++ - '0');
        if (q == d0 || x >= np || !is_end(lx, q))
            return false;
        v[k] = (uint32_t)x;
    }
    lx->p = q;
    lx->line = line;
    return true;
}

/* A binary "3 i j k" of the face list f, each index below the vertex count, read in place;
 * false reads nothing. */
static bool bin_face(ply_reader *r, const pprop *f, uint32_t v[3])
{
    const unsigned char *p = r->p;
    size_t cs = (size_t)types[f->count_type].size, is = (size_t)types[f->type].size;
    int k;
    if ((size_t)(r->end - p) < cs + 3 * is || decode(p, f->count_type, r->format) != 3)
        return false;
    for (k = 0; k < 3; k++) {
        double d = decode(p + cs + (size_t)k * is, f->type, r->format);
        if (!(d >= 0 && d < (double)r->mb.n_positions))
            return false;
        v[k] = (uint32_t)d;
    }
    r->p = p + cs + 3 * is;
    return true;
}

static bool fast_face(ply_reader *r, const pprop *f)
{
    ut__lex *lx = r->lx, save = *lx;
    ut__mesh_builder *mb = &r->mb;
    const double *d = r->pre;
    size_t t = mb->n_tris;
    uint32_t vi[3];
    int k;
    if (3 * (t + 1) > mb->cap_i || t + 1 >= (size_t)UT_NO_INDEX || mb->has_colors ||
        r->has_n != mb->has_nrm_idx || r->has_uv != mb->has_uv_idx ||
        (r->has_n && 3 * (t + 1) > mb->cap_ni) || (r->has_uv && 3 * (t + 1) > mb->cap_ti))
        return false;
    if (r->format != F_ASCII) {
        if (!bin_face(r, f, vi))
            return false;
    } else if (!digit_face(lx, mb->n_positions, vi)) {
        if (!ut__lex_try_numbers(lx, true, r->pre, 4))
            return false;
        if (d[0] != 3)
            goto fail;
        for (k = 1; k < 4; k++)
            if (!(d[k] >= 0 && d[k] < (double)mb->n_positions) || !is_integer(d[k]))
                goto fail;
        for (k = 0; k < 3; k++)
            vi[k] = (uint32_t)d[k + 1];
    }
    for (k = 0; k < 3; k++) {
        uint32_t v = vi[k];
        mb->pos_idx[3 * t + (size_t)k] = v;
        if (r->has_n)
            mb->nrm_idx[3 * t + (size_t)k] = v;
        if (r->has_uv)
            mb->uv_idx[3 * t + (size_t)k] = v;
    }
    mb->n_tris = t + 1;
    r->n_faces++;
    return true;
fail:
    *lx = save;
    return false;
}

/* Which elements take the paths above: 1 a vertex, 2 a face, 0 neither. */
static int fast_kind(const ply_reader *r, pelem *e)
{
    int k;
    e->size = 0;
    for (k = 0; k < e->n_props; k++)
        e->size += (size_t)types[e->props[k].type].size;
    if (e->is_face)
        return e->n_props == 1 && e->props[0].role == R_INDICES && !r->has_vcol &&
               !r->has_fcol ? 2 : 0;
    if (!e->is_vertex || e->n_props > PRE_CAP)
        return 0;
    for (k = 0; k < e->n_props; k++)
        if (e->props[k].count_type != P_NONE)
            return 0;
    return 1;
}

/* The builder's arrays for the counts the header declares (a face is a triangle at least). */
static ut_status reserve(ply_reader *r, const pelem *v)
{
    size_t faces = 0;
    int i;
    ut_status st;
    for (i = 0; i < r->n_elems; i++)
        if (r->elems[i].is_face)
            faces += r->elems[i].count;
    if ((st = ut__mb_reserve(&r->mb, v->count, r->has_n ? v->count : 0, faces, false)) !=
        UT_OK)
        return st;
    if (r->has_uv && r->mb.cap_p >= v->count &&
        (st = ut__grow(r->lx->ctx, (void **)&r->mb.uvs, &r->mb.cap_t, v->count,
                       sizeof *r->mb.uvs)) != UT_OK)
        return st;
    return UT_OK;
}

static ut_status body(ply_reader *r)
{
    int i;
    bool seen_vertex = false;
    for (i = 0; i < r->n_elems; i++) {
        pelem *e = &r->elems[i];
        size_t j;
        int k, fast;
        ut_status st;
        if (e->is_face && !seen_vertex)
            return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected the element 'vertex' before "
                                "'face' (faces index the vertices read before them)");
        if (e->is_vertex) {
            if (seen_vertex)
                return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected one element 'vertex', found "
                                    "a second");
            seen_vertex = true;
            if (r->has_vcol && e->count &&
                !(r->vcol = ut__alloc_array(r->lx->ctx, e->count, sizeof *r->vcol)))
                return ut__nomem(r->lx->ctx, "PLY vertex colours");
            if ((st = reserve(r, e)) != UT_OK)
                return st;
        }
        e->prefetch = r->format == F_ASCII && e->n_props <= PRE_CAP;
        for (k = 0; k < e->n_props; k++)
            e->prefetch = e->prefetch && e->props[k].count_type == P_NONE;
        fast = fast_kind(r, e);
        for (j = 0; j < e->count; j++)
            if (!(fast == 1 && fast_vertex(r, e)) && !(fast == 2 && fast_face(r, &e->props[0])) &&
                (st = read_item(r, e)) != UT_OK)
                return st;
    }
    if (r->format == F_ASCII ? !ut__lex_eof(r->lx) : r->p != r->end)
        return r->format == F_ASCII
                   ? ut__lex_fail(r->lx, UT_ERR_PARSE, "expected end of file after the last "
                                  "element")
                   : ut__fail(r->lx->ctx, UT_ERR_PARSE, "%s: byte %lu: expected end of file "
                              "after the last element, found %lu more bytes", r->lx->name,
                              (unsigned long)(r->p - r->file), (unsigned long)(r->end - r->p));
    if (r->n_faces == 0)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected at least one face, found none");
    return UT_OK;
}

ut_status ut__read_ply(ut__lex *lx, ut__read_state *rs)
{
    ply_reader r;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    r.file = (const unsigned char *)lx->p;
    lx->comment = 0;                  /* PLY comments are header lines ("comment ...") */
    ut__mb_init(&r.mb, lx->ctx);
    if ((st = header(&r)) == UT_OK && (st = check_roles(&r)) == UT_OK) {
        r.p = (const unsigned char *)lx->p;
        r.end = (const unsigned char *)lx->end;
        if ((st = body(&r)) == UT_OK) {
            r.mb.colors = r.vcol;         /* one per position, moved into the mesh */
            r.vcol = NULL;
            st = ut__push_mesh(&r.mb, rs);
        }
    }
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.vcol);
    ut__free(lx->ctx, r.fv);
    return st;
}
