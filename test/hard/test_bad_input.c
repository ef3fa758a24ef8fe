/* test/hard/test_bad_input.c: bad input for every geometry reader (.tri .idx .obj .nff
 * .bpt): empty files, truncated blocks, non-numbers, NaN/Inf, indices 0 / out of range /
 * negative beyond the list, short polygons, absurd counts; degenerate .utah modelling
 * statements; numbers beyond float range in the text readers (.utah .nff .stl .off .ply)
 * and inf/NaN floats in binary PLY and STL (byte offsets).  Each case checks the status,
 * that the message starts with "NAME:LINE:" at the right line, and that no scene comes
 * back.  Every input is handed over in a heap block of exactly its size with no NUL after
 * it, so AddressSanitizer (make check SAN=1) catches any read past the end.  Inputs the
 * fuzz targets (test/fuzz) find go at the end of each table (none so far: 5 x 30 s clean).
 * test_bad_after_fast puts the error after 20 good elements, past the in-place paths. */
#include "helpers.h"
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct bad_case {
    const char *name;          /* the file name: its extension picks the reader */
    const char *text;
    ut_status   st;
    int         line;          /* the message must start with "name:line:" */
    const char *want;          /* and contain this (NULL: anything) */
} bad_case;

static void expect_fail(const bad_case *c)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = (ut_scene *)&ctx;           /* any non-NULL value: must come back NULL */
    size_t n = strlen(c->text);
    char *buf = malloc(n ? n : 1);
    char prefix[96];
    const char *msg;
    ut_status got;
    assert_non_null(buf);
    memcpy(buf, c->text, n);
    got = ut_scene_load_memory(ctx, c->name, buf, n, &sc);
    msg = ut_last_error(ctx);
    snprintf(prefix, sizeof prefix, "%s:%d:", c->name, c->line);
    if (got != c->st || strncmp(msg, prefix, strlen(prefix)) != 0 ||
        (c->want && !strstr(msg, c->want)))
        print_error("input %s \"%.60s\":\n  got %s '%s'\n  wanted %s '%s ...%s'\n", c->name,
                    c->text, ut_status_name(got), msg, ut_status_name(c->st), prefix,
                    c->want ? c->want : "");
    assert_int_equal(got, c->st);
    assert_null(sc);
    assert_int_equal(strncmp(msg, prefix, strlen(prefix)), 0);
    if (c->want)
        assert_non_null(strstr(msg, c->want));
    free(buf);
    ut_context_destroy(ctx);
}

static void run_cases(const bad_case *cases, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        expect_fail(&cases[i]);
}

#define TRI1 "Triangle 255 0 0 0 0 255\n"
#define V3 "v 0 0 0\nv 1 0 0\nv 0 1 0\n"

static void test_bad_tri(void **state)
{
    static const bad_case cases[] = {
        { "e.tri", "", UT_ERR_PARSE, 1, "expected 'Triangle', found end of file" },
        { "e.tri", "# only a comment\n\n", UT_ERR_PARSE, 3, "found end of file" },
        /* truncated blocks */
        { "t.tri", TRI1 "0 0 0 0 0 1\n1 0 0 0 0 1\n", UT_ERR_PARSE, 4,
          "expected x of vertex 3 of the triangle" },
        { "t.tri", TRI1 "0 0 0 0 0 1\n1 0 0 0 0", UT_ERR_PARSE, 3, "found end of file" },
        { "t.tri", "Triangle 255 0 0 0 0", UT_ERR_PARSE, 1, "found end of file" },
        { "t.tri", TRI1 "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n" TRI1 "0 0 0 0 0 1\n",
          UT_ERR_PARSE, 7, "found end of file" },
        { "t.tri", TRI1 "0 0 0 0 0 1\n" TRI1, UT_ERR_PARSE, 3, "found 'Triangle'" },
        { "s.tri", TRI1 "0 0 0 0 0\n1 0 0 0 0 1\n0 1 0 0 0 1\n", UT_ERR_PARSE, 2,
          "found end of line" },
        { "s.tri", "Triangle 255 0 0 0 0\n", UT_ERR_PARSE, 1, "found end of line" },
        /* non-numbers, NaN, Inf, overflow */
        { "n.tri", "Triangle 255 x 0 0 0 255\n", UT_ERR_PARSE, 1, "found 'x'" },
        { "n.tri", TRI1 "0 0 nan 0 0 1\n", UT_ERR_PARSE, 2, "found 'nan'" },
        { "n.tri", TRI1 "0 0 0 0 0 1\n0 0 0 0 -inf 1\n", UT_ERR_PARSE, 3, "'-inf'" },
        { "n.tri", TRI1 "0 0 1e999 0 0 1\n", UT_ERR_PARSE, 2, "1e999" },
        { "n.tri", TRI1 "0 0 1e39 0 0 1\n", UT_ERR_PARSE, 2, "beyond float range" },
        { "n.tri", "Triangle 255 0 0 0 0 NaN\n", UT_ERR_PARSE, 1, "'NaN'" },
        { "n.tri", TRI1 "0x10 0 0 0 0 1\n", UT_ERR_PARSE, 2, "'0x10'" },
        /* colours outside 0..255 */
        { "c.tri", "Triangle 256 0 0 0 0 0\n", UT_ERR_RANGE, 1, "0..255" },
        { "c.tri", "# c\nTriangle 0 0 0 0 -1 0\n", UT_ERR_RANGE, 2, "back green" },
        /* structure */
        { "k.tri", "Triangel 1 2 3 4 5 6\n", UT_ERR_PARSE, 1, "expected 'Triangle'" },
        { "k.tri", TRI1 "0 0 0 0 0 1 7\n", UT_ERR_PARSE, 2, "found '7'" },
        { "k.tri", "Triangle 1 2 3 4 5 6 7\n", UT_ERR_PARSE, 1, "found '7'" },
        { "k.tri", "Triangle 1 2 3 4 5 6\r\n0 0 0 0 0 1\r\nbad 0 0 0 0 1\r\n", UT_ERR_PARSE, 3,
          "found 'bad'" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

#define IDX3 "Vertices\n0, (0, 0, 0)\n1, (1, 0, 0)\n2, (0, 1, 0)\n"

static void test_bad_idx(void **state)
{
    static const bad_case cases[] = {
        { "e.idx", "", UT_ERR_PARSE, 1, "found end of file" },
        { "e.idx", IDX3, UT_ERR_PARSE, 5, "expected 'Triangle i, j, k', found end of file" },
        /* references */
        { "r.idx", IDX3 "Triangle 0, 1, 3\n", UT_ERR_RANGE, 5, "found 3" },
        { "r.idx", "Vertices\n1 (0 0 0)\n2 (1 0 0)\n3 (0 1 0)\nTriangle 0 1 2\n", UT_ERR_RANGE, 5,
          "found 0" },
        { "r.idx", "Triangle 0, 1, 2\n", UT_ERR_RANGE, 1, "no vertices" },
        { "r.idx", IDX3 "Triangle -1, 0, 1\n", UT_ERR_PARSE, 5, "found '-1'" },
        { "r.idx", IDX3 "Triangle 0, 1, 99999999999\n", UT_ERR_PARSE, 5, "99999999999" },
        { "r.idx", IDX3 "Triangle 0, 1\n", UT_ERR_PARSE, 5, "found end of line" },
        { "r.idx", IDX3 "Triangle 0, 1, 2, 0\n", UT_ERR_PARSE, 5, "found '0'" },
        { "d.idx", IDX3 "1, (5, 5, 5)\nTriangle 0, 1, 2\n", UT_ERR_PARSE, 5, "again" },
        /* numbers */
        { "n.idx", "Vertices\n0, (0, x, 0)\n", UT_ERR_PARSE, 2, "found 'x'" },
        { "n.idx", "Vertices\n0, (0, nan, 0)\n", UT_ERR_PARSE, 2, "found 'nan'" },
        { "n.idx", "Vertices\n0, (0, 0, inf)\n", UT_ERR_PARSE, 2, "found 'inf'" },
        { "n.idx", "Vertices\n0, (0, 0, 1e40)\n", UT_ERR_PARSE, 2, "found '1e40'" },
        { "n.idx", "Vertices\n0, (0, 0)\n", UT_ERR_PARSE, 2, "found end of line" },
        { "n.idx", "Vertices\n0.5, (0, 0, 0)\n", UT_ERR_PARSE, 2, "found '0.5'" },
        /* declared counts */
        { "a.idx", "Vertices 99999999999\n", UT_ERR_RANGE, 1, "99999999999" },
        { "a.idx", "# big\nVertices 100000\n0 (0 0 0)\n", UT_ERR_RANGE, 2, "100000" },
        { "a.idx", "Vertices 3\n0 (0 0 0)\n1 (1 0 0)\nTriangle 0 1 1\n", UT_ERR_PARSE, 4,
          "expected 3 vertices" },
        { "a.idx", IDX3 "Triangles 2\nTriangle 0 1 2\n", UT_ERR_PARSE, 7, "expected 2 triangles" },
        { "a.idx", "Vertices x\n", UT_ERR_PARSE, 1, "found 'x'" },
        { "u.idx", IDX3 "Quad 0 1 2 3\n", UT_ERR_PARSE, 5, "found 'Quad'" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

static void test_bad_obj(void **state)
{
    static const bad_case cases[] = {
        { "e.obj", "", UT_ERR_PARSE, 1, "face" },
        { "e.obj", V3 "vn 0 0 1\n", UT_ERR_PARSE, 5, "found end of file" },
        /* indices: 0, out of range, negative beyond the list */
        { "i.obj", V3 "f 1 2 0\n", UT_ERR_RANGE, 4, "found 0" },
        { "i.obj", V3 "f 1 2 4\n", UT_ERR_RANGE, 4, "1..3" },
        { "i.obj", V3 "f -1 -2 -4\n", UT_ERR_RANGE, 4, "-3..-1" },
        { "i.obj", V3 "f 1 2 99999999999999999999999\n", UT_ERR_RANGE, 4, NULL },
        { "i.obj", "f 1 2 3\n" V3, UT_ERR_RANGE, 1, "no vertex" },
        { "i.obj", V3 "f 1/1 2/1 3/1\n", UT_ERR_RANGE, 4, "no texture" },
        { "i.obj", V3 "vt 0 0\nf 1/1 2/2 3/1\n", UT_ERR_RANGE, 5, "texture index in 1..1" },
        { "i.obj", V3 "vt 0 0\nf 1/1 2/-2 3/1\n", UT_ERR_RANGE, 5, "-1..-1" },
        { "i.obj", V3 "vn 0 0 1\nf 1//1 2//2 3//1\n", UT_ERR_RANGE, 5, "normal index" },
        { "i.obj", V3 "vn 0 0 1\nf 1//1 2//0 3//1\n", UT_ERR_RANGE, 5, "found 0" },
        /* malformed numbers and corners */
        { "n.obj", "v 0 0 0x\n", UT_ERR_PARSE, 1, "'0x'" },
        { "n.obj", "v 0 nan 0\n", UT_ERR_PARSE, 1, "'nan'" },
        { "n.obj", "# c\nv 0 0 0\nvn inf 0 0\n", UT_ERR_PARSE, 3, "'inf'" },
        { "n.obj", "vt 1e999 0\n", UT_ERR_PARSE, 1, "1e999" },
        { "n.obj", "v 0 0\n", UT_ERR_PARSE, 1, "found end of line" },
        { "n.obj", "v 0 0 0 1 1 1 1 1\n", UT_ERR_PARSE, 1, "expected end of line" },
        { "n.obj", "v 0 0 0 w\n", UT_ERR_PARSE, 1, "found 'w'" },
        { "n.obj", "vn 0 0 1 2\n", UT_ERR_PARSE, 1, "found '2'" },
        { "c.obj", V3 "f 1/1/1/1 2 3\n", UT_ERR_PARSE, 4, "1/1/1/1" },
        { "c.obj", V3 "f 1/ 2/ 3/\n", UT_ERR_PARSE, 4, "after '/'" },
        { "c.obj", V3 "f 1// 2// 3//\n", UT_ERR_PARSE, 4, "second '/'" },
        { "c.obj", V3 "f a b c\n", UT_ERR_PARSE, 4, "found 'a'" },
        { "c.obj", V3 "f 1.5 2 3\n", UT_ERR_PARSE, 4, "found '1.5'" },
        { "c.obj", V3 "f /1 2 3\n", UT_ERR_PARSE, 4, "vertex index" },
        /* short faces */
        { "f.obj", V3 "f 1 2\n", UT_ERR_PARSE, 4, "at least 3" },
        { "f.obj", V3 "f\n", UT_ERR_PARSE, 4, "found 0" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

#define VIEW "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 64 64\n"

static void test_bad_nff(void **state)
{
    static const bad_case cases[] = {
        { "e.nff", "", UT_ERR_PARSE, 1, "found end of file" },
        { "e.nff", "# nothing\nb 0 0 0\n" VIEW, UT_ERR_PARSE, 10, "expected a primitive" },
        { "u.nff", "q 1 2 3\n", UT_ERR_PARSE, 1, "found 'q'" },
        { "u.nff", "s 0 0 0 1\nsphere 0 0 0 1\n", UT_ERR_PARSE, 2, "found 'sphere'" },
        /* truncated entities */
        { "t.nff", "s 0 0 0", UT_ERR_PARSE, 1, "expected the sphere radius" },
        { "t.nff", "s 0 0 0\n", UT_ERR_PARSE, 2, "found end of file" },
        { "t.nff", "p 3\n0 0 0\n1 0 0\n", UT_ERR_PARSE, 4, "vertex 3 of 3" },
        { "t.nff", "pp 3\n0 0 0 0 0 1\n1 0 0\n", UT_ERR_PARSE, 4, "normal of vertex 2" },
        { "t.nff", "c 0 0 0 1\n0 0 1\n", UT_ERR_PARSE, 3, "apex radius" },
        { "t.nff", "f 1 1 1 1 0 0 0\n", UT_ERR_PARSE, 2, "index of refraction" },
        /* numbers */
        { "n.nff", "s 0 0 zero 1\n", UT_ERR_PARSE, 1, "found 'zero'" },
        { "n.nff", "s 0 0 0 nan\n", UT_ERR_PARSE, 1, "'nan'" },
        { "n.nff", "\n\ns 0 Inf 0 1\n", UT_ERR_PARSE, 3, "'Inf'" },
        { "n.nff", "s 0 0 0 1e300\n", UT_ERR_RANGE, 1, "beyond float range" },
        { "n.nff", "p 3\n0 0 0\n1 0 0\n0 1 -inf\n", UT_ERR_PARSE, 4, "'-inf'" },
        /* polygon counts */
        { "p.nff", "p 2\n0 0 0\n1 0 0\n", UT_ERR_PARSE, 1, ">= 3" },
        { "p.nff", "s 0 0 0 1\np -3\n", UT_ERR_PARSE, 2, ">= 3" },
        { "p.nff", "p 100000\n0 0 0\n1 0 0\n0 1 0\n", UT_ERR_RANGE, 1, "100000" },
        { "p.nff", "p 99999999999\n0 0 0\n", UT_ERR_RANGE, 1, NULL },
        { "p.nff", "p 2147483647\n0 0 0\n", UT_ERR_RANGE, 1, NULL },
        { "p.nff", "p three\n", UT_ERR_PARSE, 1, "found 'three'" },
        /* viewpoint */
        { "v.nff", "v\nfrom 0 0 0\nup 0 0 1\n", UT_ERR_PARSE, 3, "expected 'at'" },
        { "v.nff", "v\nfrom 0 0 0\nat 0 0 0\nup 0 0 1\nangle 40\n", UT_ERR_PARSE, 4,
          "parallel" },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 0 1\nangle 40\n", UT_ERR_PARSE, 4,
          "parallel" },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 0\n", UT_ERR_RANGE, 5, "(0, 180)" },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 180\n", UT_ERR_RANGE, 5, NULL },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither -1\n", UT_ERR_RANGE, 6,
          "hither" },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nresolution 0 10\n",
          UT_ERR_RANGE, 6, "1..65536" },
        { "v.nff", "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nyon 0.5\n",
          UT_ERR_RANGE, 7, "yon" },
        /* values */
        { "x.nff", "c 0 0 0 1 0 0 0 0.5\n", UT_ERR_PARSE, 1, "apart from its base" },
        { "x.nff", "c 0 0 0 1 0 0 1 -0.5\n", UT_ERR_RANGE, 1, "radii" },
        { "x.nff", "f 1 1 1 -1 0 0 0 1\n", UT_ERR_RANGE, 1, "Kd" },
        { "x.nff", "f 1 -1 1 1 0 0 0 1\n", UT_ERR_RANGE, 1, "fill colour" },
        { "x.nff", "b 0 0 -0.5\n", UT_ERR_RANGE, 1, "background" },
        { "x.nff", "l 0 0 0 1 1\ns 0 0 0 1\n", UT_ERR_PARSE, 1, "found end of line" },
        { "x.nff", "l 0 0 0 1 1 -1\n", UT_ERR_RANGE, 1, "light colour" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

#define P11 "1 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"

static void test_bad_bpt(void **state)
{
    static const bad_case cases[] = {
        { "e.bpt", "", UT_ERR_PARSE, 1, "expected the patch count, found end of file" },
        { "e.bpt", "\n# x\n", UT_ERR_PARSE, 3, "found end of file" },
        { "c.bpt", "0\n", UT_ERR_PARSE, 1, ">= 1" },
        { "c.bpt", "-2\n" P11, UT_ERR_PARSE, 1, ">= 1" },
        { "c.bpt", "1000000\n" P11, UT_ERR_RANGE, 1, "1000000" },
        { "c.bpt", "99999999999\n" P11, UT_ERR_RANGE, 1, NULL },
        { "c.bpt", "two\n" P11, UT_ERR_PARSE, 1, "found 'two'" },
        { "d.bpt", "1\n8 3\n", UT_ERR_RANGE, 2, "1..7" },
        { "d.bpt", "1\n3 0\n", UT_ERR_RANGE, 2, "1..7" },
        { "d.bpt", "1\n3.0 3\n", UT_ERR_PARSE, 2, "'3.0'" },
        { "t.bpt", "1\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1\n", UT_ERR_PARSE, 7, "found end of file" },
        { "t.bpt", "1\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1", UT_ERR_PARSE, 6, "z of control point 4" },
        { "t.bpt", "2\n" P11, UT_ERR_PARSE, 7, "u degree of patch 2" },
        { "n.bpt", "1\n1 1\n0 0 0\n1 nan 0\n", UT_ERR_PARSE, 4, "'nan'" },
        { "n.bpt", "1\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1 inf\n", UT_ERR_PARSE, 6, "'inf'" },
        { "n.bpt", "1\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1e39\n", UT_ERR_RANGE, 6, "float range" },
        { "j.bpt", "1\n" P11 "junk\n", UT_ERR_PARSE, 7, "expected end of file after 1 patches" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

/* Degenerate modelling statements: each would make an object with no surface (or a curve
 * with no length), so each is an error at its line. */
static void test_bad_utah_models(void **state)
{
    static const bad_case cases[] = {
        { "r.utah", "revolve 8 0 0 0 0\n", UT_ERR_RANGE, 1,
          "expected a profile with a segment of non-zero length off the axis" },
        { "r.utah", "\nrevolve 8 0 0 0 1 0 2\n", UT_ERR_RANGE, 2, "found 3 points" },
        { "r.utah", "revolve 8 1 1 1 1\n", UT_ERR_RANGE, 1, "sweep no surface" },
        { "x.utah", "extrude 1 0 0 1 1 2 2\n", UT_ERR_RANGE, 1,
          "expected an outline of non-zero area, found area 0" },
        { "x.utah", "extrude 1 0 0 4 0 4 4 hole 1 1 1 1 1 1\n", UT_ERR_RANGE, 1,
          "expected hole 1 of non-zero area" },
        { "x.utah", "extrude 1 0 0 4 0 4 4 0 4 hole 5 5 6 5 6 6\n", UT_ERR_RANGE, 1,
          "expected hole 1 inside the outline, found its point 1 (5 5) outside" },
        { "x.utah", "extrude 1 0 0 4 0 4 4 0 4 hole 1 1 2 1 9 2\n", UT_ERR_RANGE, 1,
          "found its point 3 (9 2) outside" },
        { "q.utah", "quadric 1 1 1 0 0 0 0 0 0 1 bounds -1 -1 -1 1 1 1\n", UT_ERR_RANGE, 1,
          "expected the quadric's surface f = 0 to cross the bounds, found no crossing" },
        { "q.utah", "quadric 1 1 1 0 0 0 0 0 0 -1 bounds 2 2 2 3 3 3\n", UT_ERR_RANGE, 1,
          "found no crossing" },
        { "c.utah", "bezier 1 2 3 1 2 3 1 2 3 1 2 3\n", UT_ERR_PARSE, 1,
          "expected control points that are not all the same, found 4 copies of 1 2 3" },
        { "c.utah", "bspline 1 uniform points 0 0 0 0 0 0\n", UT_ERR_PARSE, 1,
          "found 2 copies of 0 0 0" },
        { "p.utah", "bspatch 0 0 0 1 0 0 2 0 0 3 0 0 4 0 0 5 0 0 6 0 0 7 0 0 8 0 0 9 0 0 "
          "10 0 0 11 0 0 12 0 0 13 0 0 14 0 0 15 0 0\n", UT_ERR_PARSE, 1,
          "expected 16 control points that span a surface, found them all on one line" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

/* Numbers beyond float range, in every text reader that stores floats, rejected at their
 * line with the value shown. */
static void test_beyond_float(void **state)
{
    static const bad_case cases[] = {
        { "f.utah", "sphere 0 0 0 1\ntriangle 1e39 0 0 1 0 0 0 1 0\n", UT_ERR_PARSE, 2,
          "found 1e+39 (beyond float range)" },
        { "f.utah", "material m color 1 1 1 shine 1e39\n", UT_ERR_PARSE, 1, "float range" },
        { "f.nff", "f 1e39 0 0 0 0 0 0 0\ns 0 0 0 1\n", UT_ERR_RANGE, 1,
          "expected red of the fill colour, found 1e+39 (beyond float range)" },
        { "f.stl", "solid x\nfacet normal 0 0 4e38\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
          "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n", UT_ERR_PARSE, 2,
          "expected a facet normal component, found 4e+38 (beyond float range)" },
        { "f.off", "OFF\n3 1 0\n0 0 0\n1 0 -1e39\n0 1 0\n3 0 1 2\n", UT_ERR_PARSE, 4,
          "beyond float range" },
        { "f.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nproperty float u\nproperty float v\nelement face 1\n"
          "property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 0 -5e38\n"
          "0 1 0 0 0\n3 0 1 2\n", UT_ERR_RANGE, 13,
          "expected a vertex v within float range, found -5e+38" },
        { "f.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
          "end_header\n0 0 1e39\n1 0 0\n0 1 0\n3 0 1 2\n", UT_ERR_RANGE, 10,
          "expected a vertex z within float range, found 1e+39" },
    };
    (void)state;
    run_cases(cases, sizeof cases / sizeof cases[0]);
}

/* Binary PLY and STL: an inf or NaN float (or a double beyond float range) is rejected
 * with the byte offset of the value (or of the facet). */
static void expect_binary_fail(const char *name, const unsigned char *data, size_t n,
                               const char *want)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = NULL;
    char *buf = malloc(n);
    ut_status got;
    assert_non_null(buf);
    memcpy(buf, data, n);
    got = ut_scene_load_memory(ctx, name, buf, n, &sc);
    if (got != UT_ERR_PARSE && got != UT_ERR_RANGE)
        print_error("%s: got %s '%s'\n", name, ut_status_name(got), ut_last_error(ctx));
    assert_true(got == UT_ERR_PARSE || got == UT_ERR_RANGE);
    assert_null(sc);
    if (!strstr(ut_last_error(ctx), want))
        print_error("%s: '%s' lacks '%s'\n", name, ut_last_error(ctx), want);
    assert_non_null(strstr(ut_last_error(ctx), want));
    free(buf);
    ut_context_destroy(ctx);
}

static void put_f32(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    p[0] = (unsigned char)u; p[1] = (unsigned char)(u >> 8);
    p[2] = (unsigned char)(u >> 16); p[3] = (unsigned char)(u >> 24);
}

static void test_binary_floats(void **state)
{
    static const char ply_head[] = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    unsigned char stl[134], ply[256];
    size_t h = sizeof ply_head - 1, i;
    char want[64];
    (void)state;
    memset(stl, 0, sizeof stl);
    stl[80] = 1;                                 /* one triangle */
    put_f32(stl + 84 + 12 + 12 + 4, 1.0f);       /* corners (0 0 0) (0 1 0) (0 0 0) */
    put_f32(stl + 84 + 8, (float)NAN);           /* the normal's z */
    expect_binary_fail("n.stl", stl, sizeof stl, "n.stl: byte 84: expected a finite facet "
                       "normal in triangle 0");
    put_f32(stl + 84 + 8, 1.0f);
    put_f32(stl + 84 + 12 + 24 + 4, (float)INFINITY);   /* the third corner's y */
    expect_binary_fail("v.stl", stl, sizeof stl, "v.stl: byte 120: expected a finite vertex "
                       "coordinate in triangle 0");
    memcpy(ply, ply_head, h);
    for (i = 0; i < 9; i++)
        put_f32(ply + h + 4 * i, (float)(i == 4));
    put_f32(ply + h + 4 * 7, (float)NAN);        /* vertex 2's y */
    ply[h + 36] = 3;
    memset(ply + h + 37, 0, 12);
    ply[h + 41] = 1;
    ply[h + 45] = 2;
    snprintf(want, sizeof want, "n.ply: byte %lu: expected a finite number",
             (unsigned long)(h + 28));
    expect_binary_fail("n.ply", ply, h + 49, want);
}

/* good, 20 times, then bad: the error past the readers' in-place paths and the arrays they
 * reserve after 16 elements, at the line counted by hand. */
static void expect_after(const char *name, const char *head, const char *good, const char *bad,
                         ut_status st, int line, const char *want)
{
    char text[2048];
    size_t n = (size_t)snprintf(text, sizeof text, "%s", head);
    int i;
    bad_case c;
    for (i = 0; i < 20; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "%s", good);
    snprintf(text + n, sizeof text - n, "%s", bad);
    assert_true(n + strlen(bad) < sizeof text);
    c.name = name;
    c.text = text;
    c.st = st;
    c.line = line;
    c.want = want;
    expect_fail(&c);
}

static void test_bad_after_fast(void **state)
{
    static const char tri[] = "Triangle 1 2 3 4 5 6\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n";
    static const char nff[] = "p 3\n0 0 0\n1 0 0\n0 1 0\n";
    static const char ply[] = "ply\nformat ascii 1.0\nelement vertex 21\nproperty float x\n"
        "property float y\nproperty float z\nelement face 21\n"
        "property list uchar int vertex_indices\nend_header\n";   /* 9 lines */
    char head[512];
    int i;
    size_t n;
    (void)state;
    /* tri: 4 lines a block, so block 21 starts at line 81 */
    expect_after("a.tri", "", tri, "Triangle 300 0 0 0 0 0\n", UT_ERR_RANGE, 81,
                 "expected the front red colour (0..255), found 300");
    expect_after("b.tri", "", tri, "Triangle 1 2 3 4 5 6\n0 0 0 0 0 1\n1 0 0 0 0\n",
                 UT_ERR_PARSE, 83, "expected nz of vertex 2 of the triangle, found end of line");
    expect_after("c.tri", "", tri, "Triangle 1 2 3 4 5 6 # c\n0 0 0 0 0 1\n1 0 x 0 0 1\n",
                 UT_ERR_PARSE, 83, "found 'x'");
    /* nff: the fill line, then 4 lines a polygon, so polygon 21 starts at line 82 */
    expect_after("a.nff", "f 1 1 1 1 0 0 0 1\n", nff, "p 3\n0 0 0\n1 0 x\n0 1 0\n",
                 UT_ERR_PARSE, 84, "found 'x'");
    expect_after("b.nff", "f 1 1 1 1 0 0 0 1\n", nff, "p 3\n0 0 0\n1 0 0\n0 1e39 0\n",
                 UT_ERR_RANGE, 85, "beyond float range");
    expect_after("c.nff", "f 1 1 1 1 0 0 0 1\n", nff, "p 2\n0 0 0\n1 0 0\n", UT_ERR_PARSE,
                 82, "expected a vertex count >= 3 after 'p', found 2");
    /* ply: 9 header lines, 21 vertex lines, then faces from line 31 */
    n = (size_t)snprintf(head, sizeof head, "%s", ply);
    for (i = 0; i < 21; i++)
        n += (size_t)snprintf(head + n, sizeof head - n, "%d 0.5 1\n", i);
    expect_after("a.ply", head, "3 0 1 2\n", "3 0 21 2\n", UT_ERR_RANGE, 51,
                 "expected a vertex index in 0..the vertex count - 1, found 21");
    expect_after("b.ply", head, "3 0 1 2\n", "3 0 1.5 2\n", UT_ERR_PARSE, 51,
                 "expected an integer for a list item, found 1.5");
    expect_after("c.ply", head, "3 0 1 2\n", "", UT_ERR_PARSE, 51,
                 "expected a list count, found end of file");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_tri),
        cmocka_unit_test(test_bad_idx),
        cmocka_unit_test(test_bad_obj),
        cmocka_unit_test(test_bad_nff),
        cmocka_unit_test(test_bad_bpt),
        cmocka_unit_test(test_bad_utah_models),
        cmocka_unit_test(test_beyond_float),
        cmocka_unit_test(test_binary_floats),
        cmocka_unit_test(test_bad_after_fast),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
