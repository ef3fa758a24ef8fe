/* src/io/rd_utah_geom.c: the curve and surface statements of .utah files (docs/formats.md,
 * ".utah curve and surface statements"): bezier, bspline, bspatch, revolve, extrude and
 * quadric.  Each makes one object with the current transform and material. */
#include "io.h"
#include "../geom/geom.h"
#include <math.h>
#include <string.h>

#define MAX_NUMS (3 * UT__BSPLINE_MAX_CTRL + 64)

static ut_status read_surface(ut__lex *lx, ut__read_state *rs, const char *kw);

bool ut__utah_geom_keyword(const char *kw)
{
    return !strcmp(kw, "bezier") || !strcmp(kw, "bspline") || !strcmp(kw, "bspatch") ||
           !strcmp(kw, "revolve") || !strcmp(kw, "extrude") || !strcmp(kw, "quadric") ||
           !strcmp(kw, "mesh");
}

/* Numbers up to the next word (or end of line) into v[0..*n); at most cap. */
static ut_status numbers(ut__lex *lx, double *v, size_t cap, size_t *n, const char *what)
{
    char tok[64];
    double d;
    ut_status st;
    *n = 0;
    while (ut__lex_peek(lx, false, tok, sizeof tok) && ut__parse_double(tok, &d)) {
        if (*n >= cap)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected at most %lu numbers for %s",
                                (unsigned long)cap, what);
        if ((st = ut__lex_double(lx, false, &v[*n], what)) != UT_OK)
            return st;
        if (fabs(v[*n]) > 1e30)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s within 1e30, found %g", what,
                                v[*n]);
        (*n)++;
    }
    return UT_OK;
}

static bool word_is(ut__lex *lx, const char *w)
{
    char tok[32];
    if (!ut__lex_peek(lx, false, tok, sizeof tok) || strcmp(tok, w))
        return false;
    ut__lex_word(lx, false, tok, sizeof tok, w);
    return true;
}

static ut_status push(ut__read_state *rs, ut__object *o)
{
    ut_status st = ut__scene_push(rs->sc, o);
    if (st != UT_OK)
        ut__object_release(rs->sc->ctx, o);
    return st;
}

static void obj_init(ut__read_state *rs, ut__object *o, ut__obj_kind kind)
{
    memset(o, 0, sizeof *o);
    o->kind = kind;
    o->material = rs->material;
    o->xf = rs->xf;
}

static ut_status empty_mesh(ut_context *ctx, ut_mesh **m)
{
    ut_mesh_desc d;
    memset(&d, 0, sizeof d);
    return ut_mesh_create(ctx, &d, m);
}

/* Do the n points v (x y z triples) all coincide? */
static bool all_same(const double *v, size_t n)
{
    size_t i;
    for (i = 3; i < 3 * n; i++)
        if (v[i] != v[i % 3])
            return false;
    return true;
}

/* Do the n points v (x y z triples) lie on one line (or coincide)? */
static bool collinear(const double *v, size_t n)
{
    ut_vec3d a = ut_v3d(v[0], v[1], v[2]), d = ut_v3d(0, 0, 0);
    size_t i;
    for (i = 1; i < n; i++) {
        ut_vec3d e = ut_v3d_sub(ut_v3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]), a);
        if (ut_v3d_length(d) == 0)
            d = e;
        else if (ut_v3d_length(ut_v3d_cross(d, e)) > 0)
            return false;
    }
    return true;
}

static ut_status curve(ut__lex *lx, ut__read_state *rs, bool bspline, double *v)
{
    ut_context *ctx = lx->ctx;
    ut__object o;
    size_t n = 0, nk = 0, i;
    long deg = 3;
    double *kn = NULL;
    ut_status st;
    enum { KNOTS_LIST, KNOTS_UNIFORM, KNOTS_CLAMPED } mode = KNOTS_LIST;
    obj_init(rs, &o, UT__OBJ_CURVE);
    if (bspline) {
        if ((st = ut__lex_long(lx, false, 1, UT__BSPLINE_MAX_DEG, &deg, "the degree")) != UT_OK)
            return st;
        if (word_is(lx, "uniform"))
            mode = KNOTS_UNIFORM;
        else if (word_is(lx, "clamped"))
            mode = KNOTS_CLAMPED;
        else if (!word_is(lx, "knots"))
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'knots', 'uniform' or 'clamped' "
                                "after the degree in 'bspline'");
        if (mode == KNOTS_LIST) {
            if (!(kn = ut__calloc(ctx, UT__BSPLINE_MAX_CTRL + UT__BSPLINE_MAX_DEG + 2,
                                  sizeof *kn)))
                return ut__nomem(ctx, "knots");
            if ((st = numbers(lx, kn, UT__BSPLINE_MAX_CTRL + UT__BSPLINE_MAX_DEG + 1, &nk,
                              "a knot")) != UT_OK)
                goto fail;
        }
        if (!word_is(lx, "points")) {
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected 'points' in 'bspline'");
            goto fail;
        }
    }
    if ((st = numbers(lx, v, 3 * UT__BSPLINE_MAX_CTRL, &n, "a control point coordinate")))
        goto fail;
    o.curve.control = word_is(lx, "control");
    if (n % 3 || n < 6 || (!bspline && (n / 3) % 3 != 1)) {
        st = ut__lex_fail(lx, UT_ERR_PARSE, bspline ? "expected control points as x y z "
                          "triples, found %lu numbers" : "expected 3k+1 control points (x y z "
                          "each; 4 for one cubic), found %lu numbers", (unsigned long)n);
        goto fail;
    }
    if (all_same(v, n / 3)) {
        st = ut__lex_fail(lx, UT_ERR_PARSE, "expected control points that are not all the "
                          "same, found %lu copies of %g %g %g", (unsigned long)(n / 3), v[0],
                          v[1], v[2]);
        goto fail;
    }
    o.curve.n_ctrl = n / 3;
    o.curve.degree = (int)deg;
    if (bspline) {
        size_t want = o.curve.n_ctrl + (size_t)deg + 1;
        if (o.curve.n_ctrl < (size_t)deg + 1) {
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected at least %ld control points for "
                              "degree %ld, found %lu", deg + 1, deg,
                              (unsigned long)o.curve.n_ctrl);
            goto fail;
        }
        if (mode != KNOTS_LIST) {
            if (!kn && !(kn = ut__calloc(ctx, want, sizeof *kn))) {
                st = ut__nomem(ctx, "knots");
                goto fail;
            }
            for (i = 0; i < want; i++)
                kn[i] = mode == KNOTS_UNIFORM ? (double)i
                        : (double)(i <= (size_t)deg ? 0 : i >= o.curve.n_ctrl ?
                                   o.curve.n_ctrl - (size_t)deg : i - (size_t)deg);
            nk = want;
        }
        if (!ut__bspline_valid((int)deg, kn, nk, o.curve.n_ctrl)) {
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected %lu non-decreasing knots (control "
                              "points + degree + 1) with a non-empty domain, found %lu",
                              (unsigned long)want, (unsigned long)nk);
            goto fail;
        }
        o.curve.knots = kn;
        kn = NULL;
    }
    if (!(o.curve.ctrl = ut__calloc(ctx, o.curve.n_ctrl, sizeof *o.curve.ctrl))) {
        st = ut__nomem(ctx, "control points");
        goto fail;
    }
    for (i = 0; i < o.curve.n_ctrl; i++)
        o.curve.ctrl[i] = ut_v3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    if ((st = empty_mesh(ctx, &o.mesh)) != UT_OK)
        goto fail;
    return push(rs, &o);
fail:
    ut__free(ctx, kn);
    ut__object_release(ctx, &o);
    return st;
}

/* bspatch: 16 points of a uniform bicubic B-spline patch, stored as its Bezier patch. */
static ut_status bspatch(ut__lex *lx, ut__read_state *rs, double *v)
{
    ut_context *ctx = lx->ctx;
    ut__object o;
    ut_vec3d g[16];
    size_t n, i;
    ut_status st;
    if ((st = numbers(lx, v, 48, &n, "a control point coordinate")) != UT_OK)
        return st;
    if (n != 48)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 16 control points (48 numbers) after "
                            "'bspatch', found %lu numbers", (unsigned long)n);
    if (collinear(v, 16))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 16 control points that span a surface, "
                            "found them all on one line");
    for (i = 0; i < 16; i++)
        g[i] = ut_v3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    obj_init(rs, &o, UT__OBJ_PATCHES);
    o.patches.n = 1;
    o.patches.n_cp = 16;
    o.patches.du = ut__calloc(ctx, 1, sizeof(int));
    o.patches.dv = ut__calloc(ctx, 1, sizeof(int));
    o.patches.first = ut__calloc(ctx, 1, sizeof(size_t));
    o.patches.cp = ut__calloc(ctx, 16, sizeof(ut_vec3d));
    if (!o.patches.du || !o.patches.dv || !o.patches.first || !o.patches.cp) {
        ut__object_release(ctx, &o);
        return ut__nomem(ctx, "a patch");
    }
    o.patches.du[0] = o.patches.dv[0] = 3;
    ut__bspatch_to_bezier(g, o.patches.cp);
    return push(rs, &o);
}

static ut_status revolve(ut__lex *lx, ut__read_state *rs, double *v)
{
    ut__object o;
    long seg;
    size_t n;
    bool smooth;
    ut_status st;
    if ((st = ut__lex_long(lx, false, 3, 4096, &seg, "the segment count (3..4096)")) != UT_OK)
        return st;
    smooth = word_is(lx, "smooth");
    if ((st = numbers(lx, v, MAX_NUMS, &n, "a profile coordinate")) != UT_OK)
        return st;
    if (n % 2 || n < 4)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least 2 profile points (r y pairs), "
                            "found %lu numbers", (unsigned long)n);
    obj_init(rs, &o, UT__OBJ_MESH);
    if ((st = ut__model_revolve(lx->ctx, (const ut_vec2d *)(const void *)v, n / 2, (int)seg,
                                smooth, &o.mesh)) != UT_OK)
        return ut__lex_rewrap(lx, st);
    return push(rs, &o);
}

static ut_status extrude(ut__lex *lx, ut__read_state *rs, double *v)
{
    ut__object o;
    double h;
    size_t n_loops = 0, n[64], used = 0;
    const ut_vec2d *loops[64];
    ut_status st;
    if ((st = ut__lex_double(lx, false, &h, "the height")) != UT_OK)
        return st;
    if (!(h > 0))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a height > 0, found %g", h);
    do {
        size_t k;
        if (n_loops >= 64)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected at most 63 holes in 'extrude'");
        if (used % 2)
            used++;
        if ((st = numbers(lx, v + used, MAX_NUMS - used, &k, "a polygon coordinate")) != UT_OK)
            return st;
        if (k % 2 || k < 6)
            return ut__lex_fail(lx, UT_ERR_PARSE, "expected at least 3 points (x z pairs) for "
                                "%s, found %lu numbers", n_loops ? "a hole" : "the outline",
                                (unsigned long)k);
        loops[n_loops] = (const ut_vec2d *)(const void *)(v + used);
        n[n_loops++] = k / 2;
        used += k;
    } while (word_is(lx, "hole"));
    obj_init(rs, &o, UT__OBJ_MESH);
    if ((st = ut__model_extrude(lx->ctx, loops, n, n_loops, h, &o.mesh)) != UT_OK)
        return ut__lex_rewrap(lx, st);
    return push(rs, &o);
}

/* The fuzz build polygonises quadrics coarsely, so that each input stays fast (the parser,
 * not the mesher's run time, is what it tests). */
#ifdef UT_FUZZ
#define QUADRIC_CELLS_CAP 6
#else
#define QUADRIC_CELLS_CAP 512
#endif

static ut_status quadric(ut__lex *lx, ut__read_state *rs, double *v)
{
    ut__object o;
    size_t n, i;
    long cells = 48;
    ut_status st;
    if ((st = numbers(lx, v, 10, &n, "a quadric coefficient")) != UT_OK)
        return st;
    if (n != 10)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 10 coefficients (a b c d e f g h j k) "
                            "after 'quadric', found %lu", (unsigned long)n);
    obj_init(rs, &o, UT__OBJ_QUADRIC);
    for (i = 0; i < 10; i++)
        o.quadric[i] = v[i];
    if (!word_is(lx, "bounds"))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'bounds X0 Y0 Z0 X1 Y1 Z1' in 'quadric'");
    if ((st = numbers(lx, v, 6, &n, "a bound")) != UT_OK)
        return st;
    if (n != 6 || !(v[3] > v[0] && v[4] > v[1] && v[5] > v[2]))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 6 numbers X0 Y0 Z0 X1 Y1 Z1 with X1 > X0, "
                            "Y1 > Y0, Z1 > Z0 after 'bounds'");
    o.q_lo = ut_v3d(v[0], v[1], v[2]);
    o.q_hi = ut_v3d(v[3], v[4], v[5]);
    if (word_is(lx, "cells") &&
        (st = ut__lex_long(lx, false, 1, 512, &cells, "the cell count (1..512)")) != UT_OK)
        return st;
    if (cells > QUADRIC_CELLS_CAP)
        cells = QUADRIC_CELLS_CAP;
    if ((st = ut__model_quadric(lx->ctx, o.quadric, o.q_lo, o.q_hi, (int)cells, &o.mesh)))
        return ut__lex_rewrap(lx, st);
    return push(rs, &o);
}

/* "mesh NV NT", then (across lines) NV vertices X Y Z R G B (colours >= 0, linear) and NT
 * triangles I J K (0-based, < NV): a mesh with vertex colours, as `utah solve` writes. */
static ut_status colour_mesh(ut__lex *lx, ut__read_state *rs)
{
    ut_context *ctx = lx->ctx;
    long nv, nt, i, k;
    ut_vec3f *pos = NULL, *col = NULL;
    uint32_t *idx = NULL;
    ut_mesh_desc d;
    ut__object o;
    ut_status st;
    if ((st = ut__lex_count(lx, &nv, "the vertex count")) != UT_OK ||
        (st = ut__lex_count(lx, &nt, "the triangle count")) != UT_OK)
        return st;
    if (nv < 1 || nt < 1 || (size_t)nv > ut__lex_left(lx) / 12 ||
        (size_t)nt > ut__lex_left(lx) / 6 || nv >= (long)UT_NO_INDEX)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected vertex and triangle counts >= 1 that "
                            "the file can hold, found %ld and %ld", nv, nt);
    pos = ut__alloc_array(ctx, (size_t)nv, sizeof *pos);
    col = ut__alloc_array(ctx, (size_t)nv, sizeof *col);
    idx = ut__alloc_array(ctx, 3 * (size_t)nt, sizeof *idx);
    if (!pos || !col || !idx) {
        st = ut__nomem(ctx, "a mesh");
        goto done;
    }
    for (i = 0; i < nv && st == UT_OK; i++) {
        float v[6];
        for (k = 0; k < 6 && st == UT_OK; k++)
            st = ut__lex_float(lx, true, &v[k], k < 3 ? "a vertex position" : "a vertex colour");
        if (st == UT_OK && (v[3] < 0 || v[4] < 0 || v[5] < 0))
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected vertex colours >= 0, found %g %g %g",
                              v[3], v[4], v[5]);
        pos[i].x = v[0], pos[i].y = v[1], pos[i].z = v[2];
        col[i].x = v[3], col[i].y = v[4], col[i].z = v[5];
    }
    for (i = 0; i < 3 * nt && st == UT_OK; i++) {
        long j;
        if ((st = ut__lex_long(lx, true, 0, nv - 1, &j, "a vertex index")) == UT_OK)
            idx[i] = (uint32_t)j;
    }
    if (st != UT_OK)
        goto done;
    memset(&d, 0, sizeof d);
    d.n_positions = (size_t)nv;
    d.positions = pos;
    d.colors = col;
    d.n_tris = (size_t)nt;
    d.pos_idx = idx;
    obj_init(rs, &o, UT__OBJ_MESH);
    if ((st = ut_mesh_create(ctx, &d, &o.mesh)) == UT_OK)
        st = push(rs, &o);
done:
    ut__free(ctx, pos);
    ut__free(ctx, col);
    ut__free(ctx, idx);
    return st;
}

ut_status ut__read_utah_geom(ut__lex *lx, ut__read_state *rs, const char *kw)
{
    if (!strcmp(kw, "mesh"))
        return colour_mesh(lx, rs);
    return read_surface(lx, rs, kw);
}

static ut_status read_surface(ut__lex *lx, ut__read_state *rs, const char *kw)
{
    double *v = ut__calloc(lx->ctx, MAX_NUMS, sizeof *v);
    ut_status st;
    if (!v)
        return ut__nomem(lx->ctx, "statement numbers");
    if (!strcmp(kw, "bezier") || !strcmp(kw, "bspline"))
        st = curve(lx, rs, kw[1] == 's', v);
    else if (!strcmp(kw, "bspatch"))
        st = bspatch(lx, rs, v);
    else if (!strcmp(kw, "revolve"))
        st = revolve(lx, rs, v);
    else if (!strcmp(kw, "extrude"))
        st = extrude(lx, rs, v);
    else
        st = quadric(lx, rs, v);
    ut__free(lx->ctx, v);
    return st;
}
