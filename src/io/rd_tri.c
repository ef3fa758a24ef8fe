/* src/io/rd_tri.c: the course's .tri polygon file (docs/formats.md, ".tri"): blocks of
 * "Triangle fr fg fb br bg bb" (front and back colours 0..255) and three lines
 * "x y z nx ny nz".  One mesh per file: per-face colours (c / 255, linear) and per-corner
 * normals, stored as given.  '#' comments and blank lines may appear anywhere between lines. */
#include "io.h"
#include <string.h>

static ut_status colour(ut__lex *lx, ut_vec3f *c, const char *face)
{
    static const char *const name[3] = { "red", "green", "blue" };
    float v[3];
    char what[48];
    double fast[3];
    ut__lex save = *lx;
    int i;
    /* fast path: no message is built unless something is wrong (then re-read slowly) */
    if (ut__lex_try_numbers(lx, false, fast, 3) && fast[0] >= 0 && fast[0] <= 255 &&
        fast[1] >= 0 && fast[1] <= 255 && fast[2] >= 0 && fast[2] <= 255) {
        c->x = (float)(fast[0] / 255.0);
        c->y = (float)(fast[1] / 255.0);
        c->z = (float)(fast[2] / 255.0);
        return UT_OK;
    }
    *lx = save;
    for (i = 0; i < 3; i++) {
        double d;
        ut_status st;
        snprintf(what, sizeof what, "the %s %s colour (0..255)", face, name[i]);
        if ((st = ut__lex_double(lx, false, &d, what)) != UT_OK)
            return st;
        if (d < 0 || d > 255)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s, found %g", what, d);
        v[i] = (float)(d / 255.0);
    }
    c->x = v[0];
    c->y = v[1];
    c->z = v[2];
    return UT_OK;
}

/* One corner line: the first number may be preceded by blank and comment lines (so a
 * truncated block reports "found end of file"); the other five share its line. */
static ut_status corner(ut__lex *lx, int k, ut_vec3d *p, ut_vec3f *n)
{
    static const char *const name[6] = { "x", "y", "z", "nx", "ny", "nz" };
    double v[6];
    char what[64];
    double fast[6];
    ut__lex save = *lx;
    int i;
    if (ut__lex_try_numbers(lx, true, fast, 6) && ut__lex_eol(lx)) {
        p->x = fast[0]; p->y = fast[1]; p->z = fast[2];
        n->x = (float)fast[3]; n->y = (float)fast[4]; n->z = (float)fast[5];
        return UT_OK;
    }
    *lx = save;
    for (i = 0; i < 6; i++) {
        ut_status st;
        snprintf(what, sizeof what, "%s of vertex %d of the triangle", name[i], k + 1);
        if ((st = ut__lex_coord(lx, i == 0, &v[i], what)) != UT_OK)
            return st;
    }
    p->x = v[0]; p->y = v[1]; p->z = v[2];
    n->x = (float)v[3]; n->y = (float)v[4]; n->z = (float)v[5];
    snprintf(what, sizeof what, "vertex %d of the triangle (6 numbers)", k + 1);
    return ut__lex_need_eol(lx, what);
}

/* The common block after its keyword, in one pass: six colours in 0..255 ending the line,
 * three lines of six numbers, written in place where the builder has room and its triangles
 * so far have colours and normals (the first block goes the general way and starts them).
 * The same values as colour() and corner(); false leaves the lexer as it was, for them and
 * their messages. */
static bool fast_block(ut__lex *lx, ut__mesh_builder *mb)
{
    ut__lex save = *lx;
    double c[6], v[3][6];
    size_t t = mb->n_tris, i = mb->n_positions;
    int k;
    if (!mb->has_colors || !mb->has_nrm_idx || mb->has_uv_idx || mb->n_normals != i ||
        !ut__mb_room(mb, 3, 3, 1) || 3 * (t + 1) > mb->cap_ni || t + 1 > mb->cap_f ||
        t + 1 > mb->cap_b)
        return false;
    if (!ut__lex_try_numbers(lx, false, c, 6) || !ut__lex_at_eol(lx))
        goto fail;
    for (k = 0; k < 6; k++)
        if (!(c[k] >= 0 && c[k] <= 255))
            goto fail;
    for (k = 0; k < 3; k++)
        if (!ut__lex_try_numbers(lx, true, v[k], 6) || !ut__lex_at_eol(lx))
            goto fail;
    for (k = 0; k < 3; k++) {
        ut_vec3d *p = &mb->positions[i + (size_t)k];
        ut_vec3f *n = &mb->normals[i + (size_t)k];
        p->x = v[k][0]; p->y = v[k][1]; p->z = v[k][2];
        n->x = (float)v[k][3]; n->y = (float)v[k][4]; n->z = (float)v[k][5];
        mb->pos_idx[3 * t + (size_t)k] = mb->nrm_idx[3 * t + (size_t)k] = (uint32_t)(i + k);
    }
    mb->front[t].x = (float)(c[0] / 255.0);
    mb->front[t].y = (float)(c[1] / 255.0);
    mb->front[t].z = (float)(c[2] / 255.0);
    mb->back[t].x = (float)(c[3] / 255.0);
    mb->back[t].y = (float)(c[4] / 255.0);
    mb->back[t].z = (float)(c[5] / 255.0);
    mb->n_positions = mb->n_normals = i + 3;
    mb->n_tris = t + 1;
    return true;
fail:
    *lx = save;
    return false;
}

static ut_status read_all(ut__lex *lx, ut__mesh_builder *mb)
{
    char kw[32];
    ut_status st;
    const char *start = lx->p;
    bool reserved = false;
    while (!ut__lex_eof(lx)) {
        ut_vec3f front, back;
        uint32_t idx[3];
        int k;
        if (lx->end - lx->p > 8 && !memcmp(lx->p, "Triangle", 8) &&
            (lx->p[8] == ' ' || lx->p[8] == '\t')) {
            lx->p += 8;                   /* the keyword as the course writes it, in place */
        } else if ((st = ut__lex_word(lx, true, kw, sizeof kw, "'Triangle'")) != UT_OK) {
            return st;
        } else if (!ut__word_is(kw, "Triangle")) {
            ut__printable(kw);
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'Triangle', found '%s'", kw);
        }
        if (mb->n_tris == 16 && !reserved) {  /* room for blocks like the first ones */
            size_t e = ut__estimate_left(16, (size_t)(lx->p - start), ut__lex_left(lx));
            reserved = true;
            if ((st = ut__mb_reserve(mb, 3 * e, 3 * e, e, true)) != UT_OK)
                return st;
        }
        if (fast_block(lx, mb))
            continue;
        if ((st = colour(lx, &front, "front")) != UT_OK ||
            (st = colour(lx, &back, "back")) != UT_OK ||
            (st = ut__lex_need_eol(lx, "'Triangle' and its 6 colours")) != UT_OK)
            return st;
        /* Each block brings its own three corners; positions and normals share indices. */
        for (k = 0; k < 3; k++) {
            ut_vec3d p;
            ut_vec3f n;
            if ((st = corner(lx, k, &p, &n)) != UT_OK)
                return st;
            idx[k] = (uint32_t)mb->n_positions;
            if ((st = ut__mb_position_d(mb, p)) != UT_OK || (st = ut__mb_normal(mb, n)) != UT_OK)
                return st;
        }
        if ((st = ut__mb_tri(mb, idx, idx, NULL, &front, &back)) != UT_OK)
            return st;
    }
    if (mb->n_tris == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'Triangle', found end of file");
    return UT_OK;
}

ut_status ut__read_tri(ut__lex *lx, ut__read_state *rs)
{
    ut__mesh_builder mb;
    ut_status st;
    ut__mb_init(&mb, lx->ctx);
    if ((st = read_all(lx, &mb)) == UT_OK)
        st = ut__push_mesh(&mb, rs);
    ut__mb_free(&mb);
    return st;
}
