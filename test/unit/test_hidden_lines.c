/* test/unit/test_hidden_lines.c: Appel's hidden lines (src/geom/hidden.c) against a brute
 * force oracle: each line sampled densely, each sample visible when no face (other than
 * the line's own) holds it strictly inside and lies in front by more than 1e-9 of the
 * scene's depth span (the coplanar rule of hidden.c: coplanar faces never hide); every
 * visible piece found, nothing hidden drawn, and each end of a piece within 1e-9 of the
 * image size of a change of the oracle.  Scenes: random triangles (interpenetrating), a
 * random height field (folds and silhouettes), exact integer grids viewed square on
 * (collinear overlaps, vertices on edges), a cube (9 visible edges), two crossing
 * triangles (their intersection line, analytically), coplanar overlapping triangles with
 * T-junctions, and a cube with a quad in the plane of each face. */
#include "helpers.h"
#include "geom/geom.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 256.0
#define MAXV 1200
#define MAXT 1200
#define MAXE 2400

typedef struct scene2 {
    double   v[MAXV][3];
    uint32_t t[MAXT][3];
    uint32_t e[MAXE][2];
    size_t   nv, nt, ne;
    int      samples;         /* oracle samples per line; 0 -> 401 */
    double   eps;             /* in front: nearer by more than this (run_scene sets it) */
} scene2;

/* The rule's tolerance: 1e-9 of the depth span of the vertices (of their largest |z| when
 * the span is 0, else 1). */
static double depth_eps(const scene2 *s)
{
    double lo = INFINITY, hi = -INFINITY, m = 0;
    size_t i;
    for (i = 0; i < s->nv; i++) {
        lo = fmin(lo, s->v[i][2]);
        hi = fmax(hi, s->v[i][2]);
        m = fmax(m, fabs(s->v[i][2]));
    }
    return 1e-9 * (hi > lo ? hi - lo : m > 0 ? m : 1);
}

static uint64_t rng_state;
static double rnd(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* Perspective from the origin along +Z onto the 256 px image, depth -1/Z (affine over a
 * plane in screen space, smaller nearer). */
static void project(double X, double Y, double Z, double out[3])
{
    out[0] = W / 2 + 200 * X / Z;
    out[1] = W / 2 - 200 * Y / Z;
    out[2] = -1 / Z;
}

static double orient(const double *a, const double *b, double x, double y)
{
    return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
}

/* Oracle at (x, y, z): hidden by a face other than own0/own1 (or, own0 == UINT32_MAX, by a
 * face other than those holding both vertex va and vb)?  *near_edge: the point lies within
 * 1e-7 px of a face's outline (then the answer is a tie and the sample is skipped). */
static bool oracle_hidden(const scene2 *s, const double p[3], uint32_t va, uint32_t vb,
                          uint32_t own0, uint32_t own1, bool *near_edge)
{
    size_t i;
    *near_edge = false;
    for (i = 0; i < s->nt; i++) {
        const double *a = s->v[s->t[i][0]], *b = s->v[s->t[i][1]], *c = s->v[s->t[i][2]];
        double A = orient(a, b, c[0], c[1]), l0, l1, l2, z;
        int k, sh = 0;
        if (own0 != UINT32_MAX ? (i == own0 || i == own1) : 0)
            continue;
        for (k = 0; k < 3 && own0 == UINT32_MAX; k++)
            sh += s->t[i][k] == va || s->t[i][k] == vb;
        if (sh == 2 || A == 0)
            continue;
        l0 = orient(b, c, p[0], p[1]) / A;
        l1 = orient(c, a, p[0], p[1]) / A;
        l2 = orient(a, b, p[0], p[1]) / A;
        {
            double m = fmin(l0, fmin(l1, l2));
            double len = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                              (c[0] - a[0]) * (c[0] - a[0]) + (c[1] - a[1]) * (c[1] - a[1]));
            if (fabs(m) * fabs(A) / (len + 1e-300) < 1e-7)
                *near_edge = true;
            if (m <= 0)
                continue;
        }
        z = l0 * a[2] + l1 * b[2] + l2 * c[2];
        if (fabs(p[2] - z - s->eps) < 0.5 * s->eps)   /* at the tolerance: a tie */
            *near_edge = true;
        if (z < p[2] - s->eps)
            return true;
    }
    return false;
}

typedef struct check { size_t samples, visible, skipped, ends, recounts; } check;

static void point_at(const double *p, const double *q, double t, double out[3])
{
    int k;
    for (k = 0; k < 3; k++)
        out[k] = p[k] + t * (q[k] - p[k]);
}

/* One line against the oracle: dense samples, then each end of a piece. */
static void check_line(const scene2 *s, const ut__hl_out *o, uint32_t src, const double *p,
                       const double *q, uint32_t va, uint32_t vb, uint32_t o0, uint32_t o1,
                       check *ck)
{
    double len = hypot(q[0] - p[0], q[1] - p[1]), x[3];
    int i, n = s->samples ? s->samples : 401;
    size_t j;
    bool ne;
    for (i = 0; i < n; i++) {
        double t = (i + 0.5) / n;
        bool drawn = false, hid;
        for (j = 0; j < o->n; j++)
            if (o->seg[j].src == src && o->seg[j].t[0] <= t && t <= o->seg[j].t[1])
                drawn = true;
        point_at(p, q, t, x);
        hid = oracle_hidden(s, x, va, vb, o0, o1, &ne);
        ck->samples++;
        if (ne) {
            ck->skipped++;
            continue;
        }
        if (drawn == hid)
            fprintf(stderr, "line %u (%u-%u) t %.9f: drawn %d, oracle hidden %d\n", src, va,
                    vb, t, drawn, hid);
        assert_true(drawn != hid);
        ck->visible += drawn;
    }
    for (j = 0; j < o->n; j++) {
        const ut__hl_seg *g = &o->seg[j];
        int e;
        if (g->src != src)
            continue;
        for (e = 0; e < 2; e++) {
            double t = g->t[e], eps = 1e-9 * W / (len > 0 ? len : 1);
            bool h0, h1, n0, n1;
            if (t <= 0 || t >= 1)
                continue;
            point_at(p, q, t - eps, x);
            h0 = oracle_hidden(s, x, va, vb, o0, o1, &n0);
            point_at(p, q, t + eps, x);
            h1 = oracle_hidden(s, x, va, vb, o0, o1, &n1);
            if (n0 || n1)
                continue;          /* the change is at a face's outline: a tie */
            assert_true(h0 != h1);
            ck->ends++;
        }
    }
}

static ut__hl_in input_of(const scene2 *s, bool isect)
{
    ut__hl_in in;
    memset(&in, 0, sizeof in);
    in.v = (const double (*)[3])s->v;
    in.n_v = s->nv;
    in.tri = (const uint32_t (*)[3])s->t;
    in.n_tri = s->nt;
    in.edge = (const uint32_t (*)[2])s->e;
    in.n_edge = s->ne;
    in.width = in.height = W;
    in.no_intersections = !isect;
    return in;
}

static check run_scene(scene2 *s, bool isect, ut__hl_out *o)
{
    ut_context *ctx = th_ctx();
    ut__hl_in in;
    check ck = { 0, 0, 0, 0, 0 };
    size_t i;
    in = input_of(s, isect);
    s->eps = depth_eps(s);
    assert_int_equal(ut__hidden_lines(ctx, &in, o), UT_OK);
    for (i = 0; i < s->ne; i++)
        check_line(s, o, (uint32_t)i, s->v[s->e[i][0]], s->v[s->e[i][1]], s->e[i][0],
                   s->e[i][1], UINT32_MAX, UINT32_MAX, &ck);
    for (i = 0; i < o->n_isect; i++)
        check_line(s, o, (uint32_t)(s->ne + i), o->isect[i].p[0], o->isect[i].p[1],
                   UINT32_MAX, UINT32_MAX, o->isect[i].face[0], o->isect[i].face[1], &ck);
    fprintf(stderr, "  %zu lines, %zu intersection lines, %zu pieces, %zu contour edges, "
            "%zu recounts; samples %zu (%zu ties), ends checked %zu\n", s->ne, o->n_isect,
            o->n, o->contour_edges, o->recounts, ck.samples, ck.skipped, ck.ends);
    ck.recounts = o->recounts;
    ut__hl_out_free(ctx, o);
    ut_context_destroy(ctx);
    return ck;
}

static void add_tri_edges(scene2 *s, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t v[3] = { a, b, c };
    int k;
    s->t[s->nt][0] = a;
    s->t[s->nt][1] = b;
    s->t[s->nt++][2] = c;
    for (k = 0; k < 3; k++) {
        uint32_t x = v[k], y = v[(k + 1) % 3];
        size_t i;
        bool seen = false;
        for (i = 0; i < s->ne; i++)
            seen |= (s->e[i][0] == x && s->e[i][1] == y) || (s->e[i][0] == y && s->e[i][1] == x);
        if (!seen) {
            s->e[s->ne][0] = x;
            s->e[s->ne++][1] = y;
        }
    }
}

/* Random triangles in a box in front of the eye: overlaps, cycles and crossings. */
static void test_random_triangles(void **state)
{
    int round;
    (void)state;
    rng_state = 12345;
    for (round = 0; round < 8; round++) {
        static scene2 s;
        ut__hl_out o;
        check ck;
        int i, k;
        memset(&s, 0, sizeof s);
        for (i = 0; i < 10; i++) {
            double c[3] = { rnd() * 2 - 1, rnd() * 2 - 1, 4 + rnd() * 2 };
            for (k = 0; k < 3; k++)
                project(c[0] + rnd() - 0.5, c[1] + rnd() - 0.5, c[2] + rnd() - 0.5,
                        s.v[s.nv++]);
            add_tri_edges(&s, (uint32_t)s.nv - 3, (uint32_t)s.nv - 2, (uint32_t)s.nv - 1);
        }
        ck = run_scene(&s, true, &o);
        assert_true(ck.visible > 0);
        assert_true(ck.skipped * 100 < ck.samples);
        assert_int_equal(ck.recounts, 0);      /* general position: the carry holds */
    }
}

/* A height field seen from above at a slant: folds (silhouettes) and hidden valleys. */
static void test_height_field(void **state)
{
    int round;
    (void)state;
    rng_state = 777;
    for (round = 0; round < 3; round++) {
        static scene2 s;
        ut__hl_out o;
        check ck;
        int i, j, n = 7;
        memset(&s, 0, sizeof s);
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                double X = (i - 3) * 0.5, Zg = (j - 3) * 0.5, h = rnd() * 0.9;
                /* view tilted 30 degrees down */
                double Y = h - 1.2, Z = 5 + Zg;
                project(X, Y * 0.866 - Z * 0.5 + 2.5, Y * 0.5 + Z * 0.866, s.v[s.nv++]);
            }
        for (j = 0; j + 1 < n; j++)
            for (i = 0; i + 1 < n; i++) {
                uint32_t a = (uint32_t)(j * n + i), b = a + 1, c = a + (uint32_t)n, d = c + 1;
                add_tri_edges(&s, a, b, d);
                add_tri_edges(&s, a, d, c);
            }
        ck = run_scene(&s, true, &o);
        assert_true(ck.visible > 0);
        assert_true(ck.visible < ck.samples - ck.skipped);   /* something is hidden */
        assert_true(ck.recounts <= 2);
    }
}

/* Integer grids square on: two stacked quads offset by whole pixels, so that edges run
 * along edges and corners lie on edges; QI must not drift (no recount needed). */
static void test_exact_degenerate(void **state)
{
    static scene2 s;
    ut__hl_out o;
    check ck;
    int layer, i, j;
    (void)state;
    memset(&s, 0, sizeof s);
    for (layer = 0; layer < 3; layer++) {
        uint32_t base = (uint32_t)s.nv;
        for (j = 0; j < 3; j++)
            for (i = 0; i < 3; i++) {
                s.v[s.nv][0] = 64 + 32 * i + 32 * layer;
                s.v[s.nv][1] = 64 + 32 * j + 16 * layer;
                s.v[s.nv++][2] = 0.1 * (3 - layer);
            }
        for (j = 0; j < 2; j++)
            for (i = 0; i < 2; i++) {
                uint32_t a = base + (uint32_t)(j * 3 + i), b = a + 1, c = a + 3, d = c + 1;
                add_tri_edges(&s, a, b, d);
                add_tri_edges(&s, a, d, c);
            }
    }
    ck = run_scene(&s, false, &o);
    assert_true(ck.visible > 0);
    assert_true(ck.skipped < ck.samples);
}

static const int cube_edges[12][2] = { { 0, 1 }, { 1, 3 }, { 3, 2 }, { 2, 0 }, { 4, 5 },
                                       { 5, 7 }, { 7, 6 }, { 6, 4 }, { 0, 4 }, { 1, 5 },
                                       { 2, 6 }, { 3, 7 } };
static const int cube_faces[6][4] = { { 0, 1, 3, 2 }, { 4, 6, 7, 5 }, { 0, 4, 5, 1 },
                                      { 2, 3, 7, 6 }, { 0, 2, 6, 4 }, { 1, 5, 7, 3 } };

/* A unit cube turned about two axes, seen in perspective: 3 faces and 9 edges visible,
 * each whole, 3 hidden (the analytic count). */
static void test_cube_nine(void **state)
{
    ut_context *ctx = th_ctx();
    static scene2 s;
    ut__hl_in in;
    ut__hl_out o;
    int i, f, full = 0;
    double ca = cos(0.5), sa = sin(0.5), cb = cos(0.4), sb = sin(0.4);
    (void)state;
    memset(&s, 0, sizeof s);
    for (i = 0; i < 8; i++) {
        double x = (i & 1) - 0.5, y = (i >> 1 & 1) - 0.5, z = (i >> 2 & 1) - 0.5;
        double x1 = ca * x + sa * z, z1 = -sa * x + ca * z;
        double y2 = cb * y - sb * z1, z2 = sb * y + cb * z1;
        project(x1, y2, z2 + 3, s.v[s.nv++]);
    }
    for (f = 0; f < 6; f++) {
        const int *q = cube_faces[f];
        s.t[s.nt][0] = (uint32_t)q[0]; s.t[s.nt][1] = (uint32_t)q[1];
        s.t[s.nt++][2] = (uint32_t)q[2];
        s.t[s.nt][0] = (uint32_t)q[0]; s.t[s.nt][1] = (uint32_t)q[2];
        s.t[s.nt++][2] = (uint32_t)q[3];
    }
    for (i = 0; i < 12; i++) {
        s.e[i][0] = (uint32_t)cube_edges[i][0];
        s.e[i][1] = (uint32_t)cube_edges[i][1];
    }
    s.ne = 12;
    in = input_of(&s, true);
    assert_int_equal(ut__hidden_lines(ctx, &in, &o), UT_OK);
    for (i = 0; i < (int)o.n; i++)
        full += o.seg[i].t[0] == 0 && o.seg[i].t[1] == 1;
    assert_int_equal(o.n, 9);
    assert_int_equal(full, 9);
    assert_int_equal(o.n_isect, 0);
    assert_int_equal(o.contour_edges, 6);         /* the silhouette hexagon */
    assert_int_equal(o.recounts, 0);
    ut__hl_out_free(ctx, &o);
    ut_context_destroy(ctx);
}

/* A point of the plane through o spanned by a and b, projected. */
static void plane_point(scene2 *s, const double o[3], const double a[3], const double b[3],
                        double u, double v)
{
    project(o[0] + u * a[0] + v * b[0], o[1] + u * a[1] + v * b[1],
            o[2] + u * a[2] + v * b[2], s->v[s->nv++]);
}

static void plane_tri(scene2 *s, const double o[3], const double a[3], const double b[3],
                      const double uv[6])
{
    int k;
    for (k = 0; k < 3; k++)
        plane_point(s, o, a, b, uv[2 * k], uv[2 * k + 1]);
    add_tri_edges(s, (uint32_t)s->nv - 3, (uint32_t)s->nv - 2, (uint32_t)s->nv - 1);
}

/* Coplanar faces that overlap: three tilted planes, each with random triangles in it (no
 * shared vertices), one pair of them meeting along a collinear piece of an edge (a
 * T-junction, not a mesh edge), and free triangles crossing them.  An edge lying in a
 * coplanar face is not hidden by it; one behind several coplanar faces is hidden once. */
static void test_coplanar_overlaps(void **state)
{
    static const double tj[2][6] = { { -0.8, -0.4, 0.8, -0.4, -0.8, 0.9 },
                                     { -0.3, -0.4, 0.5, -0.4, 0.1, -0.9 } };
    int round;
    size_t recounts = 0;
    (void)state;
    rng_state = 4242;
    for (round = 0; round < 6; round++) {
        static scene2 s;
        ut__hl_out o;
        check ck;
        int p, i, k;
        memset(&s, 0, sizeof s);
        for (p = 0; p < 3; p++) {
            double o3[3] = { rnd() * 1.2 - 0.6, rnd() * 1.2 - 0.6, 4.2 + p * 0.7 };
            double a[3] = { 1, 0, rnd() - 0.5 }, b[3] = { 0, 1, rnd() - 0.5 };
            for (i = 0; i < 3; i++) {
                double uv[6];
                for (k = 0; k < 6; k++)
                    uv[k] = rnd() * 2 - 1;
                plane_tri(&s, o3, a, b, uv);
            }
            if (p == round % 3) {
                plane_tri(&s, o3, a, b, tj[0]);
                plane_tri(&s, o3, a, b, tj[1]);
            }
        }
        for (i = 0; i < 3; i++) {
            double c[3] = { rnd() * 2 - 1, rnd() * 2 - 1, 4 + rnd() * 2 };
            for (k = 0; k < 3; k++)
                project(c[0] + rnd() - 0.5, c[1] + rnd() - 0.5, c[2] + rnd() * 2 - 1,
                        s.v[s.nv++]);
            add_tri_edges(&s, (uint32_t)s.nv - 3, (uint32_t)s.nv - 2, (uint32_t)s.nv - 1);
        }
        ck = run_scene(&s, true, &o);
        assert_true(ck.visible > 0);
        assert_true(ck.visible < ck.samples - ck.skipped);
        assert_true(ck.skipped * 20 < ck.samples);   /* coplanar points are decided */
        recounts += ck.recounts;
    }
    print_message("coplanar overlaps: %zu recounts in 6 scenes\n", recounts);
    assert_true(recounts <= 3);       /* coplanar crossings are decided, not ties */
}

/* The cube of test_cube_nine with a quad (two triangles, five edges) in the plane of each
 * face, inside it: the front faces' quads are wholly visible (15 more whole pieces), the
 * back faces' hidden; then one more on a front face along its border (a T-junction with
 * the cube's edge), decided by the oracle. */
static void test_cube_decals(void **state)
{
    ut_context *ctx = th_ctx();
    static scene2 s;
    ut__hl_in in;
    ut__hl_out o;
    check ck;
    int i, f, full = 0;
    double ca = cos(0.5), sa = sin(0.5), cb = cos(0.4), sb = sin(0.4), w[8][3];
    (void)state;
    memset(&s, 0, sizeof s);
    for (i = 0; i < 8; i++) {
        double x = (i & 1) - 0.5, y = (i >> 1 & 1) - 0.5, z = (i >> 2 & 1) - 0.5;
        double x1 = ca * x + sa * z, z1 = -sa * x + ca * z;
        w[i][0] = x1;
        w[i][1] = cb * y - sb * z1;
        w[i][2] = sb * y + cb * z1 + 3;
        project(w[i][0], w[i][1], w[i][2], s.v[s.nv++]);
    }
    for (f = 0; f < 6; f++) {
        const int *q = cube_faces[f];
        s.t[s.nt][0] = (uint32_t)q[0]; s.t[s.nt][1] = (uint32_t)q[1];
        s.t[s.nt++][2] = (uint32_t)q[2];
        s.t[s.nt][0] = (uint32_t)q[0]; s.t[s.nt][1] = (uint32_t)q[2];
        s.t[s.nt++][2] = (uint32_t)q[3];
    }
    for (i = 0; i < 12; i++) {
        s.e[i][0] = (uint32_t)cube_edges[i][0];
        s.e[i][1] = (uint32_t)cube_edges[i][1];
    }
    s.ne = 12;
    for (f = 0; f < 7; f++) {            /* u in [0.2, 0.7], v in [0.3, 0.8] of face f */
        const int *q = cube_faces[f < 6 ? f : 0];
        double o3[3], a[3], b[3], u0 = f < 6 ? 0.2 : 0, u1 = f < 6 ? 0.7 : 0.4;
        int k;
        uint32_t base = (uint32_t)s.nv;
        for (k = 0; k < 3; k++) {
            o3[k] = w[q[0]][k];
            a[k] = w[q[1]][k] - w[q[0]][k];
            b[k] = w[q[3]][k] - w[q[0]][k];
        }
        for (k = 0; k < 4; k++)
            plane_point(&s, o3, a, b, k == 1 || k == 2 ? u1 : u0, k >= 2 ? 0.8 : 0.3);
        add_tri_edges(&s, base, base + 1, base + 2);
        add_tri_edges(&s, base, base + 2, base + 3);
        if (f == 5) {
            in = input_of(&s, true);
            assert_int_equal(ut__hidden_lines(ctx, &in, &o), UT_OK);
            for (i = 0; i < (int)o.n; i++)
                full += o.seg[i].t[0] == 0 && o.seg[i].t[1] == 1;
            print_message("cube with 6 quads: %zu pieces, %d whole, %zu contour, %zu "
                          "recounts\n", o.n, full, o.contour_edges, o.recounts);
            assert_int_equal(o.n, 9 + 15);
            assert_int_equal(full, 9 + 15);
            assert_int_equal(o.n_isect, 0);           /* coplanar faces do not cross */
            assert_int_equal(o.contour_edges, 6 + 6 * 4);
            assert_int_equal(o.recounts, 0);
            ut__hl_out_free(ctx, &o);
            ck = run_scene(&s, true, &o);
            assert_true(ck.skipped * 100 < ck.samples);
        }
    }
    ut_context_destroy(ctx);
    ck = run_scene(&s, true, &o);              /* ties: the samples on coincident edges */
    assert_true(ck.skipped * 10 < ck.samples);
}

/* The same through the renderer: a cube (faces wound outward) with a quad on a front face,
 * one on the back face and one along the border of a front face (its side on the cube's
 * edge): --stats counts 22 visible lines (9 edges and 3 diagonals of the cube, 5 sides and
 * diagonal of each front quad), no intersection lines and no recounts. */
static void test_cube_decals_render(void **state)
{
    static const char text[] =
            "size 96 96\n"
            "background 0 0 0\n"
            "camera from 2.3 1.7 3.1 at 0 0 0 up 0 1 0 angle 40 hither 0.1 yon 100\n"
            "material m color 1 1 1\n"
            "triangle -1 -1 1 1 -1 1 1 1 1\n"
            "triangle -1 -1 1 1 1 1 -1 1 1\n"
            "triangle -1 -1 -1 -1 1 -1 1 1 -1\n"
            "triangle -1 -1 -1 1 1 -1 1 -1 -1\n"
            "triangle 1 -1 -1 1 1 -1 1 1 1\n"
            "triangle 1 -1 -1 1 1 1 1 -1 1\n"
            "triangle -1 -1 -1 -1 -1 1 -1 1 1\n"
            "triangle -1 -1 -1 -1 1 1 -1 1 -1\n"
            "triangle -1 1 -1 -1 1 1 1 1 1\n"
            "triangle -1 1 -1 1 1 1 1 1 -1\n"
            "triangle -1 -1 -1 1 -1 -1 1 -1 1\n"
            "triangle -1 -1 -1 1 -1 1 -1 -1 1\n"
            "material d color 1 0 0\n"
            "triangle -0.5 -0.4 1 0.5 -0.4 1 0.5 0.6 1\n"
            "triangle -0.5 -0.4 1 0.5 0.6 1 -0.5 0.6 1\n"
            "triangle -0.5 -0.4 -1 -0.5 0.6 -1 0.5 0.6 -1\n"
            "triangle -0.5 -0.4 -1 0.5 0.6 -1 0.5 -0.4 -1\n"
            "triangle 1 0.2 -0.5 1 1 -0.5 1 1 0.5\n"
            "triangle 1 0.2 -0.5 1 1 0.5 1 0.2 0.5\n";
    ut_context *ctx = th_ctx();
    ut_render_opts o = { .mode = UT_MODE_HIDDEN };
    ut_render_stats rs;
    ut_image *img;
    (void)state;
    img = th_render(ctx, text, &o, &rs);
    print_message("cube with quads, rendered: %zu lines, %zu contour, %zu intersections, %zu "
                  "recounts\n", rs.raster.lines_drawn, rs.raster.hidden_contour_edges,
                  rs.raster.hidden_intersections, rs.raster.hidden_recounts);
    assert_int_equal(rs.raster.lines_drawn, 22);
    assert_int_equal(rs.raster.hidden_intersections, 0);
    assert_int_equal(rs.raster.hidden_recounts, 0);
    ut_image_free(img);
    ut_context_destroy(ctx);
}

/* Two triangles crossing: a horizontal one at depth -1/4 and a vertical one through it,
 * square on: their intersection line is y = 128, x from 100 to 156 (analytic). */
static void test_crossing_pair(void **state)
{
    static scene2 s;
    ut_context *ctx = th_ctx();
    ut__hl_in in;
    ut__hl_out o;
    check ck;
    double lo, hi;
    (void)state;
    memset(&s, 0, sizeof s);
    /* the horizontal one: depth varies with y, plane z = 0.5 + (y - 128) / 1024 */
    s.v[0][0] = 60;  s.v[0][1] = 20;  s.v[0][2] = 0.5 + (20 - 128) / 1024.0;
    s.v[1][0] = 196; s.v[1][1] = 20;  s.v[1][2] = s.v[0][2];
    s.v[2][0] = 128; s.v[2][1] = 236; s.v[2][2] = 0.5 + (236 - 128) / 1024.0;
    /* the other: constant depth 0.5 */
    s.v[3][0] = 100; s.v[3][1] = 60;  s.v[3][2] = 0.5;
    s.v[4][0] = 156; s.v[4][1] = 60;  s.v[4][2] = 0.5;
    s.v[5][0] = 128; s.v[5][1] = 200; s.v[5][2] = 0.5;
    s.nv = 6;
    add_tri_edges(&s, 0, 1, 2);
    add_tri_edges(&s, 3, 4, 5);
    in = input_of(&s, true);
    assert_int_equal(ut__hidden_lines(ctx, &in, &o), UT_OK);
    assert_int_equal(o.n_isect, 1);
    lo = fmin(o.isect[0].p[0][0], o.isect[0].p[1][0]);
    hi = fmax(o.isect[0].p[0][0], o.isect[0].p[1][0]);
    assert_true(fabs(o.isect[0].p[0][1] - 128) < 1e-9 * W);
    assert_true(fabs(o.isect[0].p[1][1] - 128) < 1e-9 * W);
    /* the second triangle's sides at y = 128: x = 100 + 28 * 68 / 140 and its mirror */
    assert_true(fabs(lo - (100 + 28.0 * 68 / 140)) < 1e-9 * W);
    assert_true(fabs(hi - (156 - 28.0 * 68 / 140)) < 1e-9 * W);
    ut__hl_out_free(ctx, &o);
    ut_context_destroy(ctx);
    ck = run_scene(&s, true, &o);
    assert_true(ck.visible > 0);
}

/* The teapot (scenes/teapot.bpt, tess 2: 256 triangles, welded) in perspective from above
 * the spout side: silhouettes, the lid, handle and spout crossing the body. */
static void test_teapot(void **state)
{
    ut_context *ctx = th_ctx();
    static scene2 s;
    ut_scene *sc = NULL;
    ut_mesh *m = NULL;
    ut_mesh_desc d;
    ut_tess_opts to;
    ut__hl_out o;
    check ck;
    size_t i;
    (void)state;
    memset(&s, 0, sizeof s);
    memset(&to, 0, sizeof to);
    to.tess = 2;
    assert_int_equal(ut_scene_load(ctx, "scenes/teapot.bpt", &sc), UT_OK);
    assert_int_equal(ut_scene_tessellate(ctx, sc, &to, &m, NULL), UT_OK);
    ut_mesh_get(m, &d);
    assert_true(d.n_positions <= MAXV && d.n_tris <= MAXT);
    for (i = 0; i < d.n_positions; i++) {
        /* teapot z up: turn it to y up, 25 degrees down, 9 units away */
        double X = d.positions[i].x, Y = d.positions[i].z - 1.5, Z = -d.positions[i].y;
        double c = cos(0.44), sn = sin(0.44);
        project(X, c * Y - sn * Z, sn * Y + c * Z + 9, s.v[s.nv++]);
    }
    for (i = 0; i < d.n_tris; i++)
        if (d.pos_idx[3 * i] != d.pos_idx[3 * i + 1] &&
            d.pos_idx[3 * i + 1] != d.pos_idx[3 * i + 2] &&
            d.pos_idx[3 * i] != d.pos_idx[3 * i + 2])
            add_tri_edges(&s, d.pos_idx[3 * i], d.pos_idx[3 * i + 1], d.pos_idx[3 * i + 2]);
    s.samples = 41;
    ck = run_scene(&s, true, &o);
    assert_true(ck.visible > 0);
    assert_true(ck.visible < ck.samples - ck.skipped);
    assert_true(ck.skipped * 4 < ck.samples);  /* the lid's rim lies on the body's */
    ut_mesh_free(m);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_triangles),
        cmocka_unit_test(test_height_field),
        cmocka_unit_test(test_exact_degenerate),
        cmocka_unit_test(test_cube_nine),
        cmocka_unit_test(test_crossing_pair),
        cmocka_unit_test(test_teapot),
        cmocka_unit_test(test_coplanar_overlaps),
        cmocka_unit_test(test_cube_decals),
        cmocka_unit_test(test_cube_decals_render),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
