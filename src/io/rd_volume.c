/* src/io/rd_volume.c: voxel data and the .utah volume statements (docs/volume.md): raw or
 * zlib/gzip-compressed voxels checked against the size their header declares (errors name
 * the byte offset), "volume" (a raw file), "field" (the synthetic fields), "transfer" (a
 * transfer-function point), and transfer-function files. */
#include "io.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#ifdef UT_HAVE_ZLIB
#include <zlib.h>
#endif

static const struct { const char *name; ut_voxel_type t; } voxel_types[] = {
    { "u8", UT_VOXEL_U8 }, { "i8", UT_VOXEL_I8 }, { "u16", UT_VOXEL_U16 },
    { "i16", UT_VOXEL_I16 }, { "u32", UT_VOXEL_U32 }, { "i32", UT_VOXEL_I32 },
    { "f32", UT_VOXEL_F32 }, { "f64", UT_VOXEL_F64 }
};

ut_voxel_type ut__voxel_type_parse(const char *s)
{
    size_t i;
    for (i = 0; i < sizeof voxel_types / sizeof voxel_types[0]; i++)
        if (!strcmp(s, voxel_types[i].name))
            return voxel_types[i].t;
    return UT_VOXEL_DEFAULT;
}

#ifdef UT_HAVE_ZLIB
static ut_status inflate_voxels(ut_context *ctx, const char *name, const unsigned char *p,
                                size_t n, size_t off, ut__volume *v)
{
    size_t need = v->count * ut__voxel_size(v->type), got;
    z_stream zs;
    int rc;
    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK)      /* zlib or gzip header, detected */
        return ut__nomem(ctx, "the inflate state");
    zs.next_in = (unsigned char *)(size_t)p;      /* zlib's API is not const */
    zs.next_out = v->data;
    rc = Z_OK;
    while (rc == Z_OK && zs.total_out < need) {
        size_t in_left = n - zs.total_in, out_left = need - zs.total_out;
        zs.avail_in = in_left > 1u << 30 ? 1u << 30 : (unsigned)in_left;
        zs.avail_out = out_left > 1u << 30 ? 1u << 30 : (unsigned)out_left;
        rc = inflate(&zs, Z_NO_FLUSH);
        if (rc == Z_BUF_ERROR && zs.total_in < n)
            rc = Z_OK;                             /* more input to hand over */
    }
    got = zs.total_out;
    inflateEnd(&zs);
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: byte %lu: expected a zlib or gzip stream of "
                        "voxels, found corrupt data", name, (unsigned long)(off + zs.total_in));
    if (got < need)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: byte %lu: expected %lu bytes of voxels from "
                        "the compressed stream, found %lu (the stream ends early)", name,
                        (unsigned long)(off + zs.total_in), (unsigned long)need,
                        (unsigned long)got);
    return UT_OK;
}
#endif

ut_status ut__volume_data(ut_context *ctx, const char *name, const unsigned char *data,
                          size_t n, size_t off, bool compressed, bool big_endian, ut__volume *v)
{
    size_t need = v->count * ut__voxel_size(v->type), have = off <= n ? n - off : 0;
    if (compressed) {
#ifdef UT_HAVE_ZLIB
        ut_status st;
        if ((st = inflate_voxels(ctx, name, data + (off <= n ? off : n), have, off, v)) != UT_OK)
            return st;
        ut__volume_decode(v, v->data, big_endian);
        return ut__volume_finish(v, name, off);
#else
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s: byte %lu: expected raw voxels, found a "
                        "compressed stream (it needs zlib, which comes with libpng: install "
                        "libpng-dev and rebuild)", name, (unsigned long)off);
#endif
    }
    if (have != need)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: byte %lu: expected %lu bytes of voxels "
                        "(%d x %d x %d %s), found %lu (%s)", name, (unsigned long)off,
                        (unsigned long)need, v->n[0], v->n[1], v->n[2],
                        ut_voxel_type_name(v->type), (unsigned long)have,
                        have < need ? "truncated" : "the header disagrees with the file size");
    ut__volume_decode(v, data + off, big_endian);
    return ut__volume_finish(v, name, off);
}

ut_status ut__volume_from(ut_context *ctx, const char *name, ut_voxel_type t, const int n[3],
                          const unsigned char *data, size_t len, size_t off, bool compressed,
                          bool big_endian, ut__volume **out)
{
    size_t need = (size_t)n[0] * (size_t)n[1] * (size_t)n[2] * ut__voxel_size(t);
    size_t have = off <= len ? len - off : 0;
    ut_status st;
    *out = NULL;
    if (!compressed && have != need)
        return ut__fail(ctx, UT_ERR_PARSE, "%s: byte %lu: expected %lu bytes of voxels "
                        "(%d x %d x %d %s), found %lu (%s)", name, (unsigned long)off,
                        (unsigned long)need, n[0], n[1], n[2], ut_voxel_type_name(t),
                        (unsigned long)have,
                        have < need ? "truncated" : "the header disagrees with the file size");
    if (compressed && need / 1032 > have + 64)   /* deflate expands at most 1032:1 */
        return ut__fail(ctx, UT_ERR_PARSE, "%s: byte %lu: expected %lu bytes of voxels from "
                        "the compressed stream, found a stream of %lu bytes (too short to hold "
                        "them)", name, (unsigned long)off, (unsigned long)need,
                        (unsigned long)have);
    if (ut__mem_check(ctx, (double)need, name) != UT_OK) {
        char why[UT__ERR_CAP - 128];
        ut__error_take(ctx, why, sizeof why);     /* the budget's refusal, placed */
        return ut__fail(ctx, UT_ERR_RANGE, "%s: byte %lu: expected voxels that fit the memory "
                        "budget, found more (%s)", name, (unsigned long)off, why);
    }
    if ((st = ut__volume_new(ctx, t, n, name, out)) != UT_OK)
        return st;
    if ((st = ut__volume_data(ctx, name, data, len, off, compressed, big_endian, *out)) !=
        UT_OK) {
        ut__volume_free(*out);
        *out = NULL;
    }
    return st;
}

bool ut__utah_volume_keyword(const char *kw)
{
    return !strcmp(kw, "volume") || !strcmp(kw, "field") || !strcmp(kw, "transfer") ||
           !strcmp(kw, "isosurface");
}

static ut_status dims3(ut__lex *lx, int n[3], bool one_or_three)
{
    long d;
    ut_status st;
    int k;
    char w[32];
    for (k = 0; k < 3; k++) {
        if (k > 0 && one_or_three && !(ut__lex_peek(lx, false, w, sizeof w) &&
                                       ut__parse_double(w, &(double){ 0 }))) {
            n[1] = n[2] = n[0];
            return UT_OK;
        }
        if ((st = ut__lex_long(lx, false, 1, UT__VOL_MAX_DIM, &d, "a volume dimension")) != UT_OK)
            return st;
        n[k] = (int)d;
    }
    return UT_OK;
}

/* volume FILE dims NX NY NZ type T [endian big|little] [spacing SX SY SZ] [skip BYTES] */
static ut_status st_volume(ut__lex *lx, ut__read_state *rs)
{
    char file[1024], kw[32], val[32], *full = NULL, *data = NULL;
    int n[3] = { 0, 0, 0 }, line = lx->line;
    size_t len = 0;
    double sp[3] = { 1, 1, 1 };
    long skip = 0;
    bool big = false;
    ut_voxel_type t = UT_VOXEL_DEFAULT;
    ut__volume *v = NULL;
    ut_vec3d axes[3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };
    ut_status st;
    int k;
    if ((st = ut__lex_word(lx, false, file, sizeof file, "a raw voxel file name")) != UT_OK)
        return st;
    while (!ut__lex_eol(lx)) {
        if ((st = ut__lex_word(lx, false, kw, sizeof kw, "dims, type, endian, spacing or "
                               "skip")) != UT_OK)
            return st;
        if (!strcmp(kw, "dims")) {
            st = dims3(lx, n, false);
        } else if (!strcmp(kw, "spacing")) {
            for (k = 0; k < 3 && st == UT_OK; k++)
                if ((st = ut__lex_double(lx, false, &sp[k], "a voxel spacing")) == UT_OK &&
                    !(sp[k] > 0 && sp[k] < 1e30))
                    st = ut__lex_fail(lx, UT_ERR_PARSE, "expected a spacing > 0, found %g",
                                      sp[k]);
        } else if (!strcmp(kw, "skip")) {
            st = ut__lex_long(lx, false, 0, 1L << 40, &skip, "the bytes to skip");
        } else if (!strcmp(kw, "type") || !strcmp(kw, "endian")) {
            if ((st = ut__lex_word(lx, false, val, sizeof val, kw)) != UT_OK)
                return st;
            if (kw[0] == 't' && !(t = ut__voxel_type_parse(val)))
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected a voxel type (u8 i8 u16 i16 "
                                    "u32 i32 f32 f64), found '%s'", val);
            if (kw[0] == 'e' && strcmp(val, "big") && strcmp(val, "little"))
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected big or little after 'endian', "
                                    "found '%s'", val);
            big = kw[0] == 'e' ? !strcmp(val, "big") : big;
        } else {
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected dims, type, endian, spacing or skip "
                                "in 'volume', found '%s'", kw);
        }
        if (st != UT_OK)
            return st;
    }
    if (!n[0] || !t)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'dims NX NY NZ' and 'type T' in "
                            "'volume', found %s", !n[0] ? "no dims" : "no type");
    axes[0].x = sp[0];
    axes[1].y = sp[1];
    axes[2].z = sp[2];
    if (!(full = ut__path_join(lx->ctx, rs->dir, file)))
        return ut__nomem(lx->ctx, "a path");
    if ((st = ut__read_file(lx->ctx, full, &data, &len)) != UT_OK) {
        char why[UT__ERR_CAP - 128];
        ut__free(lx->ctx, full);
        ut__error_take(lx->ctx, why, sizeof why);
        lx->line = line;
        return ut__lex_fail(lx, st, "expected a readable raw voxel file, found %s", why);
    }
    if ((st = ut__volume_from(lx->ctx, full, t, n, (const unsigned char *)data, len,
                              (size_t)skip, false, big, &v)) == UT_OK &&
        (st = ut__volume_place(v, ut_v3d(0, 0, 0), axes, &rs->xf)) != UT_OK)
        ut__volume_free(v);
    ut__free(lx->ctx, data);
    ut__free(lx->ctx, full);
    if (st != UT_OK) {
        lx->line = line;
        return ut__lex_rewrap(lx, st);
    }
    v->material = rs->material;
    return ut__scene_add_volume(rs->sc, v);
}

/* field marschner-lobb|sphere N [NY NZ] [radius R] */
static ut_status st_field(ut__lex *lx, ut__read_state *rs)
{
    char kind[32], w[32];
    int n[3];
    double radius = 0.75;
    ut__volume *v = NULL;
    ut_status st;
    ut__field f;
    if ((st = ut__lex_word(lx, false, kind, sizeof kind, "marschner-lobb or sphere")) != UT_OK)
        return st;
    if (strcmp(kind, "marschner-lobb") && strcmp(kind, "sphere"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected marschner-lobb or sphere after 'field', "
                            "found '%s'", kind);
    f = kind[0] == 'm' ? UT__FIELD_ML : UT__FIELD_SPHERE;
    if ((st = dims3(lx, n, true)) != UT_OK)
        return st;
    if (f == UT__FIELD_SPHERE && ut__lex_peek(lx, false, w, sizeof w) && !strcmp(w, "radius")) {
        ut__lex_word(lx, false, w, sizeof w, "radius");
        if ((st = ut__lex_double(lx, false, &radius, "the sphere radius")) != UT_OK)
            return st;
        if (!(radius > 0 && radius < 1e30))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a radius > 0, found %g", radius);
    }
    if (ut__mem_check(lx->ctx, 4.0 * n[0] * n[1] * n[2], "a synthetic field") != UT_OK) {
        char why[UT__ERR_CAP - 128];
        ut__error_take(lx->ctx, why, sizeof why);
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a field that fits the memory budget, "
                            "found more (%s)", why);
    }
    if ((st = ut__volume_field(lx->ctx, f, n, radius, &rs->xf, &v)) != UT_OK)
        return st == UT_ERR_NOMEM ? st : ut__lex_rewrap(lx, st);
    v->material = rs->material;
    return ut__scene_add_volume(rs->sc, v);
}

/* transfer S R G B A */
static ut_status tf_point(ut__lex *lx, ut__tf_point *p)
{
    double c[5];
    ut_status st;
    int k;
    for (k = 0; k < 5; k++)
        if ((st = ut__lex_double(lx, false, &c[k], k ? "a colour or opacity in 0..1" :
                                 "a scalar value")) != UT_OK)
            return st;
    for (k = 1; k < 5; k++)
        if (!(c[k] >= 0 && c[k] <= 1))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected a colour or opacity in 0..1 after "
                                "'transfer', found %g", c[k]);
    p->s = c[0];
    p->r = c[1];
    p->g = c[2];
    p->b = c[3];
    p->a = c[4];
    return UT_OK;
}

static ut_status add_tf(ut__lex *lx, ut_scene *sc)
{
    ut__tf_point p;
    ut_status st;
    if ((st = tf_point(lx, &p)) != UT_OK)
        return st;
    if ((st = ut__scene_add_tf(sc, &p)) != UT_OK)
        return ut__lex_rewrap(lx, st);
    return UT_OK;
}

/* isosurface V [volume N]: the surface v = V of volume N (from 1, in the order the scene
 * read them; default the last read so far) by marching cubes (ut_scene_isosurface), in world
 * space already (the volume's own transform), added as a mesh with the current material. */
static ut_status st_isosurface(ut__lex *lx, ut__read_state *rs)
{
    double iso;
    long n = (long)rs->sc->n_volumes;
    char w[32];
    ut_mesh *m = NULL;
    ut_mesh_desc md;
    ut_status st;
    if ((st = ut__lex_double(lx, false, &iso, "an isovalue")) != UT_OK)
        return st;
    if (ut__lex_peek(lx, false, w, sizeof w) && !strcmp(w, "volume")) {
        ut__lex_word(lx, false, w, sizeof w, "volume");
        if ((st = ut__lex_long(lx, false, 1, n > 0 ? n : 1, &n, "a volume number")) != UT_OK)
            return st;
    }
    if (!rs->sc->n_volumes)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a volume or field statement before "
                            "'isosurface', found none");
    if ((st = ut_scene_isosurface(lx->ctx, rs->sc, (size_t)n - 1, iso, &m)) != UT_OK)
        return st == UT_ERR_NOMEM ? st : ut__lex_rewrap(lx, st);
    ut_mesh_get(m, &md);
    if (!md.n_tris)
        ut__scene_warn(rs->sc, "%s:%d: the isosurface at %g of volume %ld is empty", lx->name,
                       lx->line, iso, n);
    else
        st = ut_scene_add_mesh(rs->sc, m, rs->material, NULL);
    ut_mesh_free(m);
    return st;
}

ut_status ut__read_utah_volume(ut__lex *lx, ut__read_state *rs, const char *kw)
{
    if (!strcmp(kw, "isosurface"))
        return st_isosurface(lx, rs);
    if (!strcmp(kw, "volume"))
        return st_volume(lx, rs);
    if (!strcmp(kw, "field"))
        return st_field(lx, rs);
    return add_tf(lx, rs->sc);
}

ut_status ut_scene_load_transfer(ut_context *ctx, ut_scene *sc, const char *path)
{
    ut_scene tmp;
    ut__lex lx;
    char *data = NULL, kw[32];
    size_t n;
    ut_status st;
    if (!ctx || !sc || !path)
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_load_transfer: NULL argument");
    if ((st = ut__read_file(ctx, path, &data, &n)) != UT_OK)
        return st;
    memset(&tmp, 0, sizeof tmp);
    tmp.ctx = ctx;
    ut__lex_init(&lx, ctx, path, data, n, '#');
    while (st == UT_OK && !ut__lex_eof(&lx)) {
        if ((st = ut__lex_word(&lx, false, kw, sizeof kw, "'transfer'")) != UT_OK)
            break;
        if (strcmp(kw, "transfer"))
            st = ut__lex_fail(&lx, UT_ERR_PARSE, "expected 'transfer S R G B A', found '%s'",
                              kw);
        else if ((st = add_tf(&lx, &tmp)) == UT_OK && !ut__lex_eol(&lx))
            st = ut__lex_need_eol(&lx, "the 5 numbers of 'transfer'");
        ut__lex_next_line(&lx);
    }
    if (st == UT_OK && !tmp.n_tf)
        st = ut__fail(ctx, UT_ERR_PARSE, "%s:%d: expected at least one 'transfer' line, found "
                      "none", path, lx.line);
    ut__free(ctx, data);
    if (st != UT_OK) {
        ut__free(ctx, tmp.tf);
        return st;
    }
    ut__free(ctx, sc->tf);
    sc->tf = tmp.tf;
    sc->n_tf = tmp.n_tf;
    sc->cap_tf = tmp.cap_tf;
    return UT_OK;
}
