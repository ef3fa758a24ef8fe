/* src/io/rd_stl.c: STL triangle soups (docs/formats.md, ".stl"), binary and ASCII.  A file
 * is binary when its size is exactly 84 + 50 n for the count n at byte 80 (binary files
 * whose 80-byte header starts with "solid" are common), else ASCII ("solid ... facet normal
 * ... outer loop, vertex x3, endloop, endfacet ... endsolid", several solids allowed).  The
 * facet normals are checked and dropped: the vertex order (counter-clockwise seen from
 * outside) gives each face's side, and shading normals are generated with the crease
 * angle, the repeated corners welded.  The binary attribute word is dropped. */
#include "io.h"
#include <math.h>
#include <string.h>

static float le_float(const unsigned char *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                 (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static ut_status read_binary(ut__lex *lx, ut__mesh_builder *mb, size_t n)
{
    const unsigned char *b = (const unsigned char *)lx->p;
    size_t i;
    int k, j;
    for (i = 0; i < n; i++) {
        const unsigned char *t = b + 84 + 50 * i;
        uint32_t v[3];
        float nn[3];
        for (j = 0; j < 3; j++)
            nn[j] = le_float(t + 4 * j);
        if (!isfinite(nn[0]) || !isfinite(nn[1]) || !isfinite(nn[2]))
            return ut__fail(lx->ctx, UT_ERR_PARSE, "%s: byte %lu: expected a finite facet normal "
                            "in triangle %lu, found %g %g %g", lx->name,
                            (unsigned long)(84 + 50 * i), (unsigned long)i, nn[0], nn[1], nn[2]);
        for (k = 0; k < 3; k++) {
            ut_vec3f p;
            ut_status st;
            float c[3];
            for (j = 0; j < 3; j++)
                c[j] = le_float(t + 12 + 12 * k + 4 * j);
            if (!isfinite(c[0]) || !isfinite(c[1]) || !isfinite(c[2]))
                return ut__fail(lx->ctx, UT_ERR_PARSE, "%s: byte %lu: expected a finite vertex "
                                "coordinate in triangle %lu, found %g %g %g", lx->name,
                                (unsigned long)(84 + 50 * i + 12 + 12 * (size_t)k),
                                (unsigned long)i, c[0], c[1], c[2]);
            p.x = c[0];
            p.y = c[1];
            p.z = c[2];
            v[k] = (uint32_t)mb->n_positions;
            if ((st = ut__mb_position(mb, p)) != UT_OK)
                return st;
        }
        {
            ut_status st = ut__mb_tri(mb, v, NULL, NULL, NULL, NULL);
            if (st != UT_OK)
                return st;
        }
    }
    if (n == 0)
        return ut__fail(lx->ctx, UT_ERR_PARSE, "%s: byte 80: expected at least one triangle in "
                        "a binary STL file, found a count of 0", lx->name);
    return UT_OK;
}

static ut_status keyword(ut__lex *lx, const char *want)
{
    char w[32];
    ut_status st;
    char what[48];
    snprintf(what, sizeof what, "'%s'", want);
    if ((st = ut__lex_word(lx, true, w, sizeof w, what)) != UT_OK)
        return st;
    if (strcmp(w, want))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected '%s', found '%s'", want, w);
    return UT_OK;
}

static ut_status facet(ut__lex *lx, ut__mesh_builder *mb)
{
    float nn[3];
    uint32_t v[3];
    ut_status st;
    int k, j;
    if ((st = keyword(lx, "normal")) != UT_OK)
        return st;
    for (j = 0; j < 3; j++)
        if ((st = ut__lex_float(lx, false, &nn[j], "a facet normal component")) != UT_OK)
            return st;
    if ((st = keyword(lx, "outer")) != UT_OK || (st = keyword(lx, "loop")) != UT_OK)
        return st;
    for (k = 0; k < 3; k++) {
        ut_vec3d p;
        if ((st = keyword(lx, "vertex")) != UT_OK ||
            (st = ut__lex_coord(lx, false, &p.x, "x after 'vertex'")) != UT_OK ||
            (st = ut__lex_coord(lx, false, &p.y, "y after 'vertex'")) != UT_OK ||
            (st = ut__lex_coord(lx, false, &p.z, "z after 'vertex'")) != UT_OK)
            return st;
        v[k] = (uint32_t)mb->n_positions;
        if ((st = ut__mb_position_d(mb, p)) != UT_OK)
            return st;
    }
    if ((st = keyword(lx, "endloop")) != UT_OK || (st = keyword(lx, "endfacet")) != UT_OK)
        return st;
    return ut__mb_tri(mb, v, NULL, NULL, NULL, NULL);
}

static ut_status read_ascii(ut__lex *lx, ut__mesh_builder *mb)
{
    ut_status st;
    char w[32];
    if (!ut__lex_peek(lx, true, w, sizeof w) || strcmp(w, "solid"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'solid' (an ASCII STL file) or a binary "
                            "STL file of 84 + 50 n bytes");
    while (!ut__lex_eof(lx)) {
        if ((st = keyword(lx, "solid")) != UT_OK)
            return st;
        ut__lex_next_line(lx);              /* the solid's name */
        for (;;) {
            if ((st = ut__lex_word(lx, true, w, sizeof w, "'facet' or 'endsolid'")) != UT_OK)
                return st;
            if (!strcmp(w, "endsolid"))
                break;
            if (strcmp(w, "facet"))
                return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'facet' or 'endsolid', found "
                                    "'%s'", w);
            if ((st = facet(lx, mb)) != UT_OK)
                return st;
        }
        ut__lex_next_line(lx);
    }
    if (mb->n_tris == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least one facet, found none");
    return UT_OK;
}

ut_status ut__read_stl(ut__lex *lx, ut__read_state *rs)
{
    ut__mesh_builder mb;
    ut_status st;
    size_t size = (size_t)(lx->end - lx->p);
    ut__mb_init(&mb, lx->ctx);
    lx->comment = 0;
    if (size >= 84) {
        const unsigned char *b = (const unsigned char *)lx->p;
        size_t n = (size_t)b[80] | (size_t)b[81] << 8 | (size_t)b[82] << 16 |
                   (size_t)b[83] << 24;
        if ((size - 84) / 50 == n && (size - 84) % 50 == 0) {
            st = read_binary(lx, &mb, n);
            goto done;
        }
    }
    st = read_ascii(lx, &mb);
done:
    if (st == UT_OK)
        st = ut__push_mesh(&mb, rs);
    ut__mb_free(&mb);
    return st;
}
