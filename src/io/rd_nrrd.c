/* src/io/rd_nrrd.c: volume headers (docs/volume.md): NRRD (.nrrd with its data after the
 * blank line ending the header, .nhdr with a detached "data file"; Teem's NRRD0001-0005
 * field set, unknown fields and key/value pairs skipped) and MetaImage (.mhd, "Key = Value"
 * up to ElementDataFile, LOCAL or a file).  Raw or compressed (gzip / zlib) voxels of the
 * eight types, either byte order; the volume goes into the scene under the current
 * transform.  Errors are "FILE:LINE: expected X, found Y", or a byte offset in the data. */
#include "io.h"
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct vhdr {
    ut_voxel_type t;
    int           n[3];
    bool          have_n, have_axes, gz, big;
    double        sp[3];
    ut_vec3d      axes[3], origin;
    char          file[1024];         /* detached data, or "" */
    int           file_line;          /* the line naming it */
    long          skip, line_skip;    /* skip -1: the data ends the file */
    size_t        data_off;           /* attached data: where it starts */
} vhdr;

typedef struct line_reader {
    ut_context *ctx;
    const char *name, *p, *end;
    int         line;
    char        buf[4096];
} line_reader;

/* The next line into lr->buf (without its end); false at the end of the input.  A line
 * longer than the buffer is an error (*st). */
static bool next_line(line_reader *lr, ut_status *st)
{
    size_t k = 0;
    if (lr->p >= lr->end)
        return false;
    lr->line++;
    while (lr->p < lr->end && *lr->p != '\n') {
        if (k + 1 >= sizeof lr->buf) {
            *st = ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected a header line of at most "
                           "%lu characters, found a longer one", lr->name, lr->line,
                           (unsigned long)sizeof lr->buf - 1);
            return false;
        }
        lr->buf[k++] = *lr->p++;
    }
    if (lr->p < lr->end)
        lr->p++;
    while (k > 0 && (lr->buf[k - 1] == '\r' || lr->buf[k - 1] == ' ' || lr->buf[k - 1] == '\t'))
        k--;
    lr->buf[k] = '\0';
    return true;
}

static ut_status bad(const line_reader *lr, const char *what, const char *found)
{
    char f[64];
    size_t n = strcspn(found, " \t");            /* the first word, as the other readers */
    n = n < sizeof f - 1 ? n : sizeof f - 1;
    memcpy(f, found, n);
    f[n] = '\0';
    ut__printable(f);
    return ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected %s, found '%s'", lr->name, lr->line,
                    what, f);
}

/* k finite numbers from s, separated by blanks, commas or parentheses; the rest after. */
static bool numbers(const char *s, double *v, int k, const char **rest)
{
    int i;
    for (i = 0; i < k; i++) {
        char *e;
        while (*s == ' ' || *s == '\t' || *s == ',' || *s == '(' || *s == ')')
            s++;
        v[i] = strtod(s, &e);
        if (e == s || !isfinite(v[i]))
            return false;
        s = e;
    }
    while (*s == ' ' || *s == '\t' || *s == ',' || *s == ')')
        s++;
    if (rest)
        *rest = s;
    return rest || *s == '\0';
}

static ut_status dims(const line_reader *lr, const char *s, vhdr *h)
{
    double v[3];
    int k;
    if (!numbers(s, v, 3, NULL))
        return bad(lr, "3 sizes", s);
    for (k = 0; k < 3; k++) {
        if (!(v[k] >= 1 && v[k] <= UT__VOL_MAX_DIM) || v[k] != floor(v[k]))
            return ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected sizes of 1..%d voxels, "
                            "found %g", lr->name, lr->line, UT__VOL_MAX_DIM, v[k]);
        h->n[k] = (int)v[k];
    }
    h->have_n = true;
    return UT_OK;
}

static ut_status spacings(const line_reader *lr, const char *s, vhdr *h)
{
    double v[3];
    int k;
    if (!numbers(s, v, 3, NULL))
        return bad(lr, "3 spacings", s);
    for (k = 0; k < 3; k++) {
        if (!(v[k] > 0 && v[k] < 1e30))
            return ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected spacings > 0, found %g",
                            lr->name, lr->line, v[k]);
        h->sp[k] = v[k];
    }
    return UT_OK;
}

static ut_status integer(const line_reader *lr, const char *s, long lo, long hi, long *out,
                         const char *what)
{
    char *e;
    long v = strtol(s, &e, 10);
    if (e == s || *e || v < lo || v > hi)
        return bad(lr, what, s);
    *out = v;
    return UT_OK;
}

/* ---- NRRD ---- */

static ut_voxel_type nrrd_type(const char *s)
{
    static const struct { const char *n; ut_voxel_type t; } m[] = {
        { "uchar", UT_VOXEL_U8 }, { "unsigned char", UT_VOXEL_U8 }, { "uint8", UT_VOXEL_U8 },
        { "uint8_t", UT_VOXEL_U8 }, { "signed char", UT_VOXEL_I8 }, { "int8", UT_VOXEL_I8 },
        { "int8_t", UT_VOXEL_I8 }, { "short", UT_VOXEL_I16 }, { "short int", UT_VOXEL_I16 },
        { "signed short", UT_VOXEL_I16 }, { "signed short int", UT_VOXEL_I16 },
        { "int16", UT_VOXEL_I16 }, { "int16_t", UT_VOXEL_I16 }, { "ushort", UT_VOXEL_U16 },
        { "unsigned short", UT_VOXEL_U16 }, { "unsigned short int", UT_VOXEL_U16 },
        { "uint16", UT_VOXEL_U16 }, { "uint16_t", UT_VOXEL_U16 }, { "int", UT_VOXEL_I32 },
        { "signed int", UT_VOXEL_I32 }, { "int32", UT_VOXEL_I32 }, { "int32_t", UT_VOXEL_I32 },
        { "uint", UT_VOXEL_U32 }, { "unsigned int", UT_VOXEL_U32 }, { "uint32", UT_VOXEL_U32 },
        { "uint32_t", UT_VOXEL_U32 }, { "float", UT_VOXEL_F32 }, { "double", UT_VOXEL_F64 }
    };
    size_t i;
    for (i = 0; i < sizeof m / sizeof m[0]; i++)
        if (!strcmp(s, m[i].n))
            return m[i].t;
    return UT_VOXEL_DEFAULT;
}

static ut_status nrrd_directions(const line_reader *lr, const char *s, vhdr *h)
{
    double v[9];
    int k;
    if (!numbers(s, v, 9, NULL))
        return bad(lr, "3 space directions (x,y,z) (x,y,z) (x,y,z)", s);
    for (k = 0; k < 3; k++)
        h->axes[k] = ut_v3d(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    h->have_axes = true;
    return UT_OK;
}

/* One "field: value" line of a NRRD header. */
static ut_status nrrd_field(line_reader *lr, const char *f, const char *v, vhdr *h)
{
    long d = 0;
    ut_status st;
    if (!strcmp(f, "type")) {
        if (!(h->t = nrrd_type(v)))
            return bad(lr, "a NRRD type of 8 to 64 bits (uchar, short, ushort, int, uint, float, "
                       "double ...)", v);
    } else if (!strcmp(f, "dimension")) {
        if ((st = integer(lr, v, 1, 16, &d, "a dimension")) != UT_OK)
            return st;
        if (d != 3)
            return bad(lr, "dimension 3 (a scalar volume)", v);
    } else if (!strcmp(f, "sizes")) {
        return dims(lr, v, h);
    } else if (!strcmp(f, "spacings")) {
        return spacings(lr, v, h);
    } else if (!strcmp(f, "space directions")) {
        return nrrd_directions(lr, v, h);
    } else if (!strcmp(f, "space origin")) {
        double o[3];
        if (!numbers(v, o, 3, NULL))
            return bad(lr, "a space origin (x,y,z)", v);
        h->origin = ut_v3d(o[0], o[1], o[2]);
    } else if (!strcmp(f, "encoding")) {
        if (!strcmp(v, "gzip") || !strcmp(v, "gz"))
            h->gz = true;
        else if (strcmp(v, "raw"))
            return bad(lr, "encoding raw or gzip", v);
    } else if (!strcmp(f, "endian")) {
        if (strcmp(v, "big") && strcmp(v, "little"))
            return bad(lr, "endian big or little", v);
        h->big = !strcmp(v, "big");
    } else if (!strcmp(f, "data file") || !strcmp(f, "datafile")) {
        if (!v[0] || strlen(v) >= sizeof h->file || strchr(v, ' ') || !strncmp(v, "LIST", 4))
            return bad(lr, "one data file name", v);
        strcpy(h->file, v);
        h->file_line = lr->line;
    } else if (!strcmp(f, "byte skip")) {
        return integer(lr, v, -1, 1L << 40, &h->skip, "a byte skip (-1 or more)");
    } else if (!strcmp(f, "line skip")) {
        return integer(lr, v, 0, 1L << 30, &h->line_skip, "a line skip");
    }
    return UT_OK;                       /* any other field is skipped */
}

static ut_status nrrd_header(line_reader *lr, vhdr *h)
{
    ut_status st = UT_OK;
    if (!next_line(lr, &st))
        return st != UT_OK ? st : bad(lr, "the NRRD magic 'NRRD000N'", "");
    if (strncmp(lr->buf, "NRRD000", 7) || !isdigit((unsigned char)lr->buf[7]))
        return bad(lr, "the NRRD magic 'NRRD000N'", lr->buf);
    while (next_line(lr, &st)) {
        char *colon;
        if (!lr->buf[0])
            break;                              /* the blank line: data follows */
        if (lr->buf[0] == '#' || strstr(lr->buf, ":="))
            continue;                           /* comments and key/value pairs */
        if (!(colon = strstr(lr->buf, ": ")))
            return bad(lr, "'field: value'", lr->buf);
        *colon = '\0';
        if ((st = nrrd_field(lr, lr->buf, colon + 2, h)) != UT_OK)
            return st;
    }
    if (st != UT_OK)
        return st;
    if (!h->t || !h->have_n)
        return ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected the fields type and sizes, "
                        "found %s", lr->name, lr->line, h->t ? "no sizes" : "no type");
    return UT_OK;
}

/* ---- MetaImage ---- */

static ut_voxel_type met_type(const char *s)
{
    static const char *const names[] = { "MET_UCHAR", "MET_CHAR", "MET_USHORT", "MET_SHORT",
                                         "MET_UINT", "MET_INT", "MET_FLOAT", "MET_DOUBLE" };
    int i;
    for (i = 0; i < 8; i++)
        if (!strcmp(s, names[i]))
            return (ut_voxel_type)(i + 1);
    return UT_VOXEL_DEFAULT;
}

static ut_status met_bool(const line_reader *lr, const char *v, bool *out)
{
    if (ut__word_is(v, "true") || !strcmp(v, "1"))
        *out = true;
    else if (ut__word_is(v, "false") || !strcmp(v, "0"))
        *out = false;
    else
        return bad(lr, "True or False", v);
    return UT_OK;
}

/* One "Key = Value" line of a MetaImage header; *done after ElementDataFile. */
static ut_status met_field(line_reader *lr, const char *k, const char *v, vhdr *h, bool *done)
{
    double m[9];
    long d = 0;
    ut_status st;
    int i;
    if (!strcmp(k, "NDims")) {
        if ((st = integer(lr, v, 1, 16, &d, "NDims")) != UT_OK)
            return st;
        if (d != 3)
            return bad(lr, "NDims = 3", v);
    } else if (!strcmp(k, "DimSize")) {
        return dims(lr, v, h);
    } else if (!strcmp(k, "ElementSpacing")) {
        return spacings(lr, v, h);
    } else if (!strcmp(k, "ElementType")) {
        if (!(h->t = met_type(v)))
            return bad(lr, "an ElementType MET_UCHAR ... MET_DOUBLE", v);
    } else if (!strcmp(k, "Offset") || !strcmp(k, "Origin") || !strcmp(k, "Position")) {
        if (!numbers(v, m, 3, NULL))
            return bad(lr, "3 numbers", v);
        h->origin = ut_v3d(m[0], m[1], m[2]);
    } else if (!strcmp(k, "TransformMatrix") || !strcmp(k, "Rotation") ||
               !strcmp(k, "Orientation")) {
        if (!numbers(v, m, 9, NULL))
            return bad(lr, "9 numbers", v);
        for (i = 0; i < 3; i++)            /* row i: the direction of axis i (ITK) */
            h->axes[i] = ut_v3d(m[3 * i], m[3 * i + 1], m[3 * i + 2]);
        h->have_axes = true;
    } else if (!strcmp(k, "ElementByteOrderMSB") || !strcmp(k, "BinaryDataByteOrderMSB")) {
        return met_bool(lr, v, &h->big);
    } else if (!strcmp(k, "CompressedData")) {
        return met_bool(lr, v, &h->gz);
    } else if (!strcmp(k, "ElementNumberOfChannels")) {
        if (strcmp(v, "1"))
            return bad(lr, "ElementNumberOfChannels = 1 (a scalar volume)", v);
    } else if (!strcmp(k, "HeaderSize")) {
        return integer(lr, v, -1, 1L << 40, &h->skip, "a HeaderSize (-1 or more)");
    } else if (!strcmp(k, "ElementDataFile")) {
        if (!v[0] || strlen(v) >= sizeof h->file || !strncmp(v, "LIST", 4) || strchr(v, '%'))
            return bad(lr, "LOCAL or one data file name", v);
        if (strcmp(v, "LOCAL"))
            strcpy(h->file, v);
        h->file_line = lr->line;
        *done = true;
    }
    return UT_OK;
}

static ut_status met_header(line_reader *lr, vhdr *h)
{
    ut_status st = UT_OK;
    bool done = false;
    while (!done && next_line(lr, &st)) {
        char *eq, *k = lr->buf, *v, *e;
        if (!lr->buf[0])
            continue;
        if (!(eq = strchr(lr->buf, '=')))
            return bad(lr, "'Key = Value'", lr->buf);
        for (e = eq; e > k && (e[-1] == ' ' || e[-1] == '\t'); e--)
            ;
        *e = '\0';
        for (v = eq + 1; *v == ' ' || *v == '\t'; v++)
            ;
        if ((st = met_field(lr, k, v, h, &done)) != UT_OK)
            return st;
    }
    if (st != UT_OK)
        return st;
    if (!done || !h->t || !h->have_n)
        return ut__fail(lr->ctx, UT_ERR_PARSE, "%s:%d: expected DimSize, ElementType and a "
                        "last line ElementDataFile, found %s", lr->name, lr->line,
                        !h->have_n ? "no DimSize" : !h->t ? "no ElementType" :
                                                             "no ElementDataFile");
    return UT_OK;
}

/* ---- both ---- */

/* The volume of h, its voxels from the header's own bytes [data_off, n) or its detached
 * file (after the line and byte skips). */
static ut_status load_voxels(ut_context *ctx, const char *name, const char *data, size_t n,
                             const vhdr *h, const ut__read_state *rs, ut__volume **out)
{
    char *full = NULL, *buf = NULL;
    const char *use = name;
    size_t len = n, off = h->data_off, i;
    size_t need = (size_t)h->n[0] * (size_t)h->n[1] * (size_t)h->n[2] * ut__voxel_size(h->t);
    long lines;
    ut_status st;
    if (h->file[0]) {
        if (!(full = ut__path_join(ctx, rs->dir, h->file)))
            return ut__nomem(ctx, "a path");
        if ((st = ut__read_file(ctx, full, &buf, &len)) != UT_OK) {
            char file[80], *c;
            ut__free(ctx, full);
            ut__error_drop(ctx);
            snprintf(file, sizeof file, "%.79s", h->file);   /* cut to its first 79 bytes */
            ut__printable(file);
            for (c = file; *c; c++)               /* quoted input never reads as a place */
                *c = *c == '(' || *c == ')' ? '?' : *c;
            return ut__fail(ctx, st, "%s:%d: expected a readable data file, found '%s' "
                            "missing or unreadable", name, h->file_line, file);
        }
        data = buf;
        use = full;
        off = 0;
    }
    for (lines = h->line_skip, i = off; lines > 0 && i < len; i++)
        if (data[i] == '\n')
            lines--, off = i + 1;
    if (h->skip == -1 && !h->gz)
        off = len >= need ? len - need : off;
    else if (h->skip > 0)
        off += (size_t)h->skip;
    st = ut__volume_from(ctx, use, h->t, h->n, (const unsigned char *)data, len, off, h->gz,
                         h->big, out);
    ut__free(ctx, buf);
    ut__free(ctx, full);
    return st;
}

static ut_status read_volume(ut__lex *lx, ut__read_state *rs, bool nrrd)
{
    line_reader lr;
    vhdr h;
    ut__volume *v = NULL;
    ut_status st;
    int k;
    memset(&lr, 0, sizeof lr);
    memset(&h, 0, sizeof h);
    lr.ctx = lx->ctx;
    lr.name = lx->name;
    lr.p = lx->p;
    lr.end = lx->end;
    h.sp[0] = h.sp[1] = h.sp[2] = 1;
    if ((st = nrrd ? nrrd_header(&lr, &h) : met_header(&lr, &h)) != UT_OK)
        return st;
    h.data_off = (size_t)(lr.p - lx->p);
    if (!h.have_axes)
        for (k = 0; k < 3; k++)
            h.axes[k] = ut_v3d(k == 0, k == 1, k == 2);
    for (k = 0; k < 3; k++)   /* NRRD directions carry the spacing; MetaImage's do not */
        if (!nrrd || !h.have_axes)
            h.axes[k] = ut_v3d_scale(ut_v3d_normalize(h.axes[k]), h.sp[k]);
    if ((st = load_voxels(lx->ctx, lx->name, lx->p, (size_t)(lx->end - lx->p), &h, rs, &v)) !=
        UT_OK)
        return st;
    if ((st = ut__volume_place(v, h.origin, h.axes, &rs->xf)) != UT_OK) {
        ut__volume_free(v);
        lx->line = lr.line;
        return ut__lex_rewrap(lx, st);          /* "NAME:LINE: expected independent axes" */
    }
    v->material = rs->material;
    return ut__scene_add_volume(rs->sc, v);
}

ut_status ut__read_nrrd(ut__lex *lx, ut__read_state *rs)
{
    return read_volume(lx, rs, true);
}

ut_status ut__read_mhd(ut__lex *lx, ut__read_state *rs)
{
    return read_volume(lx, rs, false);
}
