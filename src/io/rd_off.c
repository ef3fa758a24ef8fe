/* src/io/rd_off.c: Geomview's OFF polygon files (docs/formats.md, ".off"): the header
 * [ST][C][N]OFF, "nv nf ne", nv vertex lines "x y z [nx ny nz] [r g b [a]] [s t]" in that
 * order for the prefixes given, and nf face lines "k i1 .. ik [r g b [a]]".  Colours are
 * integers 0..255 or numbers 0..1 (a colour with a number above 1 is read as 0..255);
 * vertex colours become the mean colour of each face.  '#' starts a comment.  4OFF, nOFF
 * and the binary form are refused with a message. */
#include "io.h"
#include <float.h>
#include <math.h>
#include <string.h>

typedef struct off_reader {
    ut__lex          *lx;
    ut__mesh_builder  mb;
    bool              st, c, n;          /* the header's prefixes */
    ut_vec3f         *vcol;
    uint32_t         *fv;
    size_t            cap_fv;
} off_reader;

/* "r g b [a]" to the end of the line, if present: true in *have. */
static ut_status colour(off_reader *r, ut_vec3f *c, bool *have)
{
    ut__lex *lx = r->lx;
    double v[4];
    int n = 0, i;
    bool big = false;
    ut_status st;
    *have = false;
    while (n < 4 && !ut__lex_eol(lx)) {
        if ((st = ut__lex_double(lx, false, &v[n], "a colour component")) != UT_OK)
            return st;
        big |= v[n] > 1;
        n++;
    }
    if (n == 0)
        return UT_OK;
    if (n < 3)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a colour of 3 or 4 numbers, found %d", n);
    for (i = 0; i < 3; i++) {
        double x = big ? v[i] / 255 : v[i];
        if (!(x >= 0 && x <= 1))
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected colour components in 0..1 or "
                                "0..255, found %g", v[i]);
        (&c->x)[i] = (float)x;
    }
    *have = true;
    return UT_OK;
}

static ut_status vertex(off_reader *r, size_t i)
{
    ut__lex *lx = r->lx;
    ut_vec3d p;
    ut_vec3f n;
    double v[8];
    int rem = 0, want_st = r->st ? 2 : 0, nc, k;
    bool big = false;
    ut_status st;
    if ((st = ut__lex_coord(lx, true, &p.x, "a vertex x")) != UT_OK ||
        (st = ut__lex_coord(lx, false, &p.y, "the vertex y")) != UT_OK ||
        (st = ut__lex_coord(lx, false, &p.z, "the vertex z")) != UT_OK ||
        (st = ut__mb_position_d(&r->mb, p)) != UT_OK)
        return st;
    if (r->n) {
        if ((st = ut__lex_float(lx, false, &n.x, "the normal x")) != UT_OK ||
            (st = ut__lex_float(lx, false, &n.y, "the normal y")) != UT_OK ||
            (st = ut__lex_float(lx, false, &n.z, "the normal z")) != UT_OK ||
            (st = ut__mb_normal(&r->mb, n)) != UT_OK)
            return st;
    }
    while (rem < 8 && !ut__lex_eol(lx))
        if ((st = ut__lex_double(lx, false, &v[rem++], "a vertex colour or texture "
                                 "coordinate")) != UT_OK)
            return st;
    nc = rem - want_st;
    if (r->c ? nc != 3 && nc != 4 : nc != 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected %s%s after the vertex position%s, "
                            "found %d more numbers", r->c ? "a colour (r g b [a])" : "",
                            r->st ? (r->c ? " and s t" : "s t") : r->c ? "" : "nothing",
                            r->n ? " and normal" : "", rem);
    if (r->c) {
        for (k = 0; k < 3; k++)
            big |= v[k] > 1;
        for (k = 0; k < 3; k++) {
            double x = big ? v[k] / 255 : v[k];
            if (!(x >= 0 && x <= 1))
                return ut__lex_fail(lx, UT_ERR_RANGE, "expected colour components in 0..1 or "
                                    "0..255, found %g", v[k]);
            (&r->vcol[i].x)[k] = (float)x;
        }
    }
    if (r->st) {
        ut_vec2f t;
        if (!(fabs(v[rem - 2]) <= FLT_MAX && fabs(v[rem - 1]) <= FLT_MAX))
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected texture coordinates within float "
                                "range, found %g %g", v[rem - 2], v[rem - 1]);
        t.x = (float)v[rem - 2];
        t.y = (float)v[rem - 1];
        if ((st = ut__mb_uv(&r->mb, t)) != UT_OK)
            return st;
    }
    return ut__lex_need_eol(lx, "the vertex");
}

static ut_status face(off_reader *r)
{
    ut__lex *lx = r->lx;
    long k, j;
    ut_vec3f col = { 0, 0, 0 };
    bool have = false;
    ut_status st;
    if ((st = ut__lex_long(lx, true, 0, 1 << 20, &k, "a face's vertex count")) != UT_OK)
        return st;
    if (k < 3)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a face of at least 3 vertices, found %ld",
                            k);
    if ((st = ut__grow(lx->ctx, (void **)&r->fv, &r->cap_fv, (size_t)k, sizeof *r->fv)) != UT_OK)
        return st;
    for (j = 0; j < k; j++) {
        long v;
        if ((st = ut__lex_long(lx, false, 0, (long)r->mb.n_positions - 1, &v,
                               "a vertex index (0-based, below the vertex count)")) != UT_OK)
            return st;
        r->fv[j] = (uint32_t)v;
    }
    if ((st = colour(r, &col, &have)) != UT_OK)
        return st;
    if (r->c && !have) {
        col = ut__mean_colour(r->vcol, r->fv, (size_t)k);
        have = true;
    }
    if ((st = ut__lex_need_eol(lx, "the face")) != UT_OK)
        return st;
    return ut__mb_polygon(&r->mb, (size_t)k, r->fv, r->n ? r->fv : NULL, r->st ? r->fv : NULL,
                          have ? &col : NULL, have ? &col : NULL);
}

static ut_status header(off_reader *r, long *nv, long *nf)
{
    ut__lex *lx = r->lx;
    char w[32], *s = w;
    long ne;
    ut_status st;
    if ((st = ut__lex_word(lx, true, w, sizeof w, "the OFF header")) != UT_OK)
        return st;
    if (!strncmp(s, "ST", 2)) { r->st = true; s += 2; }
    if (*s == 'C') { r->c = true; s++; }
    if (*s == 'N') { r->n = true; s++; }
    if (!strcmp(s, "4OFF") || !strcmp(s, "nOFF"))
        return ut__lex_fail(lx, UT_ERR_UNSUPPORTED, "expected a 3D OFF file, found '%s' (4D "
                            "and n-dimensional OFF are not read)", w);
    if (strcmp(s, "OFF"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected the header [ST][C][N]OFF, found '%s'",
                            w);
    if (!ut__lex_eol(lx)) {
        char b[16];
        if (ut__lex_peek(lx, false, b, sizeof b) && !strcmp(b, "BINARY"))
            return ut__lex_fail(lx, UT_ERR_UNSUPPORTED, "expected an ASCII OFF file, found "
                                "'%s BINARY' (binary OFF is not read)", w);
    }
    if ((st = ut__lex_count(lx, nv, "the vertex count")) != UT_OK ||
        (st = ut__lex_long(lx, false, 0, (long)UT__MAX_ELEMENTS, nf, "the face count")) !=
            UT_OK)
        return st;
    if (!ut__lex_eol(lx) &&
        (st = ut__lex_long(lx, false, 0, (long)UT__MAX_ELEMENTS, &ne, "the edge count")) != UT_OK)
        return st;
    if ((size_t)*nv > ut__lex_left(lx) || (size_t)*nf > ut__lex_left(lx))
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected counts the file can hold, found %ld "
                            "vertices and %ld faces in %lu bytes", *nv, *nf,
                            (unsigned long)ut__lex_left(lx));
    return ut__lex_need_eol(lx, "the counts");
}

ut_status ut__read_off(ut__lex *lx, ut__read_state *rs)
{
    off_reader r;
    long nv = 0, nf = 0, i;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    ut__mb_init(&r.mb, lx->ctx);
    if ((st = header(&r, &nv, &nf)) != UT_OK)
        goto done;
    if (r.c && nv > 0 && !(r.vcol = ut__alloc_array(lx->ctx, (size_t)nv, sizeof *r.vcol))) {
        st = ut__nomem(lx->ctx, "OFF vertex colours");
        goto done;
    }
    for (i = 0; i < nv && st == UT_OK; i++)
        st = vertex(&r, (size_t)i);
    for (i = 0; i < nf && st == UT_OK; i++)
        st = face(&r);
    if (st == UT_OK && !ut__lex_eof(lx))
        st = ut__lex_fail(lx, UT_ERR_PARSE, "expected end of file after %ld faces", nf);
    if (st == UT_OK && nf == 0)
        st = ut__lex_fail(lx, UT_ERR_PARSE, "expected at least one face, found a count of 0");
    if (st == UT_OK)
        st = ut__push_mesh(&r.mb, rs);
done:
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.vcol);
    ut__free(lx->ctx, r.fv);
    return st;
}
