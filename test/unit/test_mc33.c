/* test/unit/test_mc33.c: marching cubes' interior test (Marching Cubes 33) against the
 * trilinear interpolant.  The reference is computed here, independently of the library: the
 * interpolant sampled on a (R + 1)^3 grid over the cell, the components of {f > 0} and of
 * {f <= 0} counted by a 6-connected flood fill (two neighbouring samples on one side are
 * joined by the axis segment between them, on which f is linear: the grid never joins what
 * the interpolant keeps apart, so its counts only fall toward the true ones as R grows).
 * Inside a cell the surface pieces separate the cell into those components, which form a
 * tree, so the cell's surface has A + B - 1 connected pieces.  Checked: one-cell volumes,
 * random and per corner pattern (a tunnel between corners 0 and 7, patterns with up to four
 * ambiguous faces), where the mesh's pieces equal that count; the number of loops on the
 * boundary (regions of the corners joined by cell edges and by the asymptotic decider on
 * the faces, minus one) says where a tunnel replaced two discs.  A closed torus keeps its
 * Euler characteristic 0, random volumes stay closed and consistently wound, a closed
 * random volume with tunnel cells has the Euler characteristic of the sampled interpolant's
 * set above the isovalue, and the mesh is the same for 1, 2 and 3 threads. */
#include "helpers.h"
#include "volume/volume.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double tri(const double v[8], double x, double y, double z)
{
    double a = v[0] + x * (v[1] - v[0]), b = v[2] + x * (v[3] - v[2]);
    double c = v[4] + x * (v[5] - v[4]), d = v[6] + x * (v[7] - v[6]);
    double p = a + y * (b - a), q = c + y * (d - c);
    return p + z * (q - p);
}

/* Components of {f > 0} plus those of {f <= 0}, minus one (0 when one side is empty),
 * on the (r + 1)^3 sample grid. */
static int ref_pieces(const double v[8], int r)
{
    int n = r + 1, total = n * n * n, i, comps[2] = { 0, 0 };
    unsigned char *side = malloc((size_t)total), *done = calloc((size_t)total, 1);
    int *stack = malloc(sizeof *stack * (size_t)total);
    assert_non_null(side);
    assert_non_null(done);
    assert_non_null(stack);
    for (i = 0; i < total; i++)
        side[i] = tri(v, (double)(i % n) / r, (double)(i / n % n) / r,
                      (double)(i / (n * n)) / r) > 0;
    for (i = 0; i < total; i++) {
        int top = 0;
        if (done[i])
            continue;
        comps[side[i]]++;
        done[i] = 1;
        stack[top++] = i;
        while (top) {
            int p = stack[--top], x = p % n, y = p / n % n, z = p / (n * n), d;
            int nb[6] = { x > 0 ? p - 1 : -1, x < r ? p + 1 : -1, y > 0 ? p - n : -1,
                          y < r ? p + n : -1, z > 0 ? p - n * n : -1,
                          z < r ? p + n * n : -1 };
            for (d = 0; d < 6; d++)
                if (nb[d] >= 0 && !done[nb[d]] && side[nb[d]] == side[p]) {
                    done[nb[d]] = 1;
                    stack[top++] = nb[d];
                }
        }
    }
    free(side);
    free(done);
    free(stack);
    return comps[0] && comps[1] ? comps[0] + comps[1] - 1 : 0;
}

/* Loops on the cell's boundary: corner regions (cell edges, and on a face whose signs
 * alternate the diagonal pair the bilinear saddle value favours) minus one. */
static int boundary_loops(const double v[8])
{
    static const int face[6][4] = { { 0, 2, 6, 4 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 },
                                    { 2, 3, 7, 6 }, { 0, 1, 3, 2 }, { 4, 5, 7, 6 } };
    int p[8], c, d, f, regions = 0;
    for (c = 0; c < 8; c++)
        p[c] = c;
    for (c = 0; c < 8; c++)
        for (d = 0; d < 3; d++) {
            int e = c ^ (1 << d), a, b;
            if ((v[c] > 0) != (v[e] > 0))
                continue;
            for (a = c; p[a] != a; a = p[a])
                ;
            for (b = e; p[b] != b; b = p[b])
                ;
            p[a] = b;
        }
    for (f = 0; f < 6; f++) {
        const int *q = face[f];
        double s0 = v[q[0]], s1 = v[q[1]], s2 = v[q[2]], s3 = v[q[3]];
        if ((s0 > 0) == (s2 > 0) && (s1 > 0) == (s3 > 0) && (s0 > 0) != (s1 > 0)) {
            double den = s0 + s2 - s1 - s3;
            bool above = den != 0 && (s0 * s2 - s1 * s3) / den > 0;
            int x = (s0 > 0) == above ? q[0] : q[1], y = (s0 > 0) == above ? q[2] : q[3];
            for (; p[x] != x; x = p[x])
                ;
            for (; p[y] != y; y = p[y])
                ;
            p[x] = y;
        }
    }
    for (c = 0; c < 8; c++)
        regions += p[c] == c;
    return regions - 1;
}

/* A context of `threads` threads. */
static ut_context *ctx_of(int threads)
{
    ut_context *ctx = NULL;
    ut_context_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.threads = threads;
    assert_int_equal(ut_context_create(&cd, &ctx), UT_OK);
    return ctx;
}

/* Volume nx x ny x nz of f32 voxels v meshed at iso. */
static ut_mesh *mesh_of(ut_context *ctx, const float *v, int nx, int ny, int nz, double iso)
{
    char path[512], text[768];
    ut_scene *sc;
    ut_mesh *m = NULL;
    snprintf(path, sizeof path, "%s/mc33.raw", th_tmpdir());
    th_write_bytes(path, v, (size_t)nx * ny * nz * sizeof *v);
    snprintf(text, sizeof text, "volume %s dims %d %d %d type f32\n", path, nx, ny, nz);
    sc = th_load_ok(ctx, "mc33.utah", text);
    assert_int_equal(ut_scene_isosurface(ctx, sc, 0, iso, &m), UT_OK);
    ut_scene_free(sc);
    return m;
}

static int find(int *p, int a)
{
    while (p[a] != a)
        a = p[a] = p[p[a]];
    return a;
}

/* Connected pieces of a mesh (triangles joined by shared vertices). */
static int pieces(const ut_mesh_desc *d)
{
    int *p = malloc(sizeof *p * (d->n_positions + 1)), n = 0;
    bool *used = calloc(d->n_positions + 1, sizeof *used);
    size_t i;
    assert_non_null(p);
    assert_non_null(used);
    for (i = 0; i < d->n_positions; i++)
        p[i] = (int)i;
    for (i = 0; i < 3 * d->n_tris; i++) {
        int a = find(p, (int)d->pos_idx[i]), b = find(p, (int)d->pos_idx[3 * (i / 3)]);
        used[d->pos_idx[i]] = true;
        p[a] = b;
    }
    for (i = 0; i < d->n_positions; i++)
        n += used[i] && find(p, (int)i) == (int)i;
    free(p);
    free(used);
    return n;
}

/* One cell of values v0 (rounded to float, as the volume holds them) at iso 0: the mesh's
 * pieces against the reference, refined to a 96^3 and a 192^3 grid when the 24^3 one
 * differs; *loops gets the boundary's loops.  Any other count is a failure (the seeded
 * cells hold no connection thinner than the finest grid). */
static int check_cell(const double v0[8], int *loops)
{
    double v[8];
    float f[8];
    ut_context *ctx = ctx_of(1);
    ut_mesh *m;
    ut_mesh_desc d;
    int c, got, want;
    for (c = 0; c < 8; c++) {
        f[c] = (float)v0[c];
        v[c] = f[c];
    }
    m = mesh_of(ctx, f, 2, 2, 2, 0);
    ut_mesh_get(m, &d);
    got = pieces(&d);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
    want = ref_pieces(v, 24);
    if (got != want)
        want = ref_pieces(v, 96);
    if (got != want)
        want = ref_pieces(v, 192);
    if (got != want)             /* fewer: a wrong join, or one thinner than the grid */
        fail_msg("cell %g %g %g %g %g %g %g %g: %d pieces, the interpolant %d", v[0], v[1],
                 v[2], v[3], v[4], v[5], v[6], v[7], got, want);
    *loops = boundary_loops(v);
    return got;
}

static unsigned rnd(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* float-exact values in (0, 1] */
static double mag(unsigned *s) { return (double)(rnd(s) % 4096 + 1) / 4096.0; }

/* widely spread magnitudes, (0, 1]: the tunnels need unequal corners */
static double spread(unsigned *s) { double m = mag(s); return 0.02 + 0.98 * m * m * m; }

static void test_case4_by_hand(void **state)
{
    /* corners 0 and 7 at a, the rest at -b: along the diagonal f = a - 3 (a + b) t (1 - t),
     * above zero at t = 1/2 when a > 3b: one tube; otherwise the corners stay apart */
    double tube[8] = { 1, -0.25, -0.25, -0.25, -0.25, -0.25, -0.25, 1 };
    double apart[8] = { 1, -0.5, -0.5, -0.5, -0.5, -0.5, -0.5, 1 };
    int loops, c;
    (void)state;
    assert_int_equal(check_cell(tube, &loops), 1);
    assert_int_equal(loops, 2);
    assert_int_equal(check_cell(apart, &loops), 2);
    for (c = 0; c < 8; c++) {           /* the same below the isovalue */
        tube[c] = -tube[c];
        apart[c] = -apart[c];
    }
    assert_int_equal(check_cell(tube, &loops), 1);
    assert_int_equal(check_cell(apart, &loops), 2);
}

static void test_case13_by_hand(void **state)
{
    /* corners 0 3 5 6 above, every face ambiguous; the faces leave three loops and the
     * interpolant joins two of them by a tunnel (the grid reference says 2 pieces) */
    double v[8] = { 0.435, -0.617, -0.59, 0.848, -0.431, 0.275, 0.642, -0.709 };
    int loops;
    (void)state;
    assert_int_equal(check_cell(v, &loops), 2);
    assert_int_equal(loops, 3);
}

/* Random magnitudes on fixed corner patterns (above: the bits of mask), each ambiguous
 * in the interior: cases 4, 6, 7, 10, 12 and 13 of the classic table. */
static void test_patterns(void **state)
{
    static const struct { int mask; const char *name; } pat[] = {
        { 0x81, "4 (corners 0 7)" },   { 0x83, "6 (0 1 7)" },   { 0x16, "7 (1 2 4)" },
        { 0x99, "10 (0 3 4 7)" },      { 0x87, "12 (0 1 2 7)" }, { 0x69, "13 (0 3 5 6)" },
    };
    unsigned s = 12345;
    int p, k, c;
    (void)state;
    for (p = 0; p < (int)(sizeof pat / sizeof pat[0]); p++) {
        int tunnels = 0, discs = 0;
        for (k = 0; k < 100; k++) {
            double v[8], w = k & 1 ? 0.3 : 1;  /* odd cells: the side below weaker */
            int loops, got;
            for (c = 0; c < 8; c++)
                v[c] = (pat[p].mask >> c & 1) ? spread(&s) : -w * spread(&s);
            got = check_cell(v, &loops);
            tunnels += got < loops;
            discs += got == loops;
            assert_true(got == loops || got == loops - 1);
        }
        print_message("case %-16s 100 cells: %d with a tunnel, %d discs only\n", pat[p].name,
                      tunnels, discs);
        assert_true(discs > 0);
        if (pat[p].mask != 0x69)      /* case 13's tunnels are rare: test_case13_by_hand */
            assert_true(tunnels > 0);
    }
}

static void test_random_cells(void **state)
{
    unsigned s = 777;
    int k, c, tunnels = 0;
    (void)state;
    for (k = 0; k < 400; k++) {
        double v[8];
        int loops;
        for (c = 0; c < 8; c++)
            v[c] = 2 * mag(&s) - 1.0;
        tunnels += check_cell(v, &loops) < loops;
    }
    print_message("400 random cells: %d with a tunnel\n", tunnels);
    assert_true(tunnels > 0);
}

/* Case 3 (two corners of one side diagonal on a face F, the other six on the other side):
 * where F separates them the interior test never joins them (the library then skips it:
 * mcubes.c's two_on_a_face), for both sides, magnitudes from 2^-40 to 2^40, samples at the
 * isovalue among the six and faces near the decider's tie; and the sampled interpolant
 * agrees on 24 cells away from the tie (two pieces; the float volume keeps their faces). */
static void test_case3(void **state)
{
    static const int diag[12][2] = { { 0, 3 }, { 1, 2 }, { 4, 7 }, { 5, 6 }, { 0, 5 }, { 1, 4 },
                                     { 2, 7 }, { 3, 6 }, { 0, 6 }, { 2, 4 }, { 1, 7 }, { 3, 5 } };
    unsigned s = 4242;
    int k, c, tested = 0, checked = 0;
    (void)state;
    for (k = 0; k < 40000; k++) {
        const int *d = diag[k % 12];
        int side = k / 12 % 2, other[2], n = 0, loops;
        double v[8], sc = ldexp(1.0, (int)(rnd(&s) % 81) - 40), fq, fo;
        signed char comp[8];
        for (c = 0; c < 8; c++) {
            bool on = c == d[0] || c == d[1];
            double m = spread(&s) * sc;
            if (!on && rnd(&s) % 16 == 0)
                m = 0;                           /* at the isovalue: counts as below */
            v[c] = on == (side == 1) ? m : -m;
            if (side == 0 && !on && m == 0)
                v[c] = sc;                       /* above needs v > 0 */
            if (side == 1 && on && m == 0)
                v[c] = sc;
        }
        for (c = 0; c < 8; c++)                  /* F's other two corners */
            if (c != d[0] && c != d[1] && ((c ^ d[0]) & (c ^ d[1])) == 0 &&
                ((c ^ d[0]) & ((c ^ d[0]) - 1)) == 0)     /* one step from P, and from Q */
                other[n++] = c;
        assert_int_equal(n, 2);
        if (k % 3 == 0) {                        /* near the tie: |P Q| just under |R S| */
            double t = v[other[0]] * v[other[1]];
            v[d[1]] = (side ? 1 : -1) * t / fabs(v[d[0]]) * (1 - 1e-12);
            if (v[d[1]] == 0)
                continue;
        }
        fq = v[d[0]] * v[d[1]];
        fo = v[other[0]] * v[other[1]];
        if (!(fq < fo))                          /* F joins them: one loop, nothing to test */
            continue;
        ut__mc_interior(v, side == 1, comp);
        assert_true(comp[d[0]] >= 0 && comp[d[1]] >= 0);
        if (comp[d[0]] == comp[d[1]])
            fail_msg("case 3 joined inside: %g %g %g %g %g %g %g %g (side %d)", v[0], v[1],
                     v[2], v[3], v[4], v[5], v[6], v[7], side);
        tested++;
        if (k % 3 && ++checked <= 24 && sc >= 1.0 / 1024 && sc <= 1024) {
            assert_int_equal(check_cell(v, &loops), 2);
            assert_int_equal(loops, 2);
        }
    }
    print_message("case 3: %d separated cells, none joined inside\n", tested);
    assert_true(tested > 10000);
}

/* Every edge in two triangles, the opposite ways: V - E + F of a closed mesh. */
static long closed_euler(const ut_mesh_desc *d)
{
    size_t i, n = 3 * d->n_tris, j;
    uint64_t *key = malloc(sizeof *key * (n ? n : 1));
    assert_non_null(key);
    for (i = 0; i < n; i++) {
        uint64_t a = d->pos_idx[i], b = d->pos_idx[i % 3 == 2 ? i - 2 : i + 1];
        key[i] = a << 32 | b;
    }
    for (i = 0; i < n; i++) {            /* its reverse exactly once */
        uint64_t r = key[i] << 32 | key[i] >> 32;
        int found = 0;
        for (j = 0; j < n; j++)
            found += key[j] == r;
        assert_int_equal(found, 1);
    }
    free(key);
    return (long)d->n_positions - (long)(n / 2) + (long)d->n_tris;
}

static void test_closed(void **state)
{
    enum { N = 14, M = 7 };
    float t[N * N * N], r[M * M * M];
    unsigned s = 99;
    ut_context *ctx = ctx_of(1);
    ut_mesh *m;
    ut_mesh_desc d;
    int i;
    (void)state;
    for (i = 0; i < N * N * N; i++) {    /* torus R 0.55, r 0.25 on [-1, 1]^3 */
        double x = -1 + 2.0 * (i % N) / (N - 1), y = -1 + 2.0 * (i / N % N) / (N - 1);
        double z = -1 + 2.0 * (i / (N * N)) / (N - 1), q = sqrt(x * x + y * y) - 0.55;
        t[i] = (float)(0.25 - sqrt(q * q + z * z));
    }
    m = mesh_of(ctx, t, N, N, N, 0);
    ut_mesh_get(m, &d);
    assert_true(d.n_tris > 100);
    assert_int_equal(closed_euler(&d), 0);
    assert_int_equal(pieces(&d), 1);
    ut_mesh_free(m);
    for (i = 0; i < M * M * M; i++) {    /* random inside, zero on the border */
        int x = i % M, y = i / M % M, z = i / (M * M);
        bool in = x && y && z && x < M - 1 && y < M - 1 && z < M - 1;
        r[i] = in ? (float)(2 * mag(&s) - 1) : -1.0f;
    }
    m = mesh_of(ctx, r, M, M, M, 0);
    ut_mesh_get(m, &d);
    assert_true(d.n_tris > 50);
    (void)closed_euler(&d);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

/* The piecewise-trilinear field of the n^3 voxels v at global point (x, y, z) in voxels. */
static double field(const float *v, int n, double x, double y, double z)
{
    double c[8];
    int i = (int)x < n - 1 ? (int)x : n - 2, j = (int)y < n - 1 ? (int)y : n - 2;
    int k = (int)z < n - 1 ? (int)z : n - 2, q;
    for (q = 0; q < 8; q++)
        c[q] = v[(i + (q & 1)) + n * (j + (q >> 1 & 1)) + n * n * (k + (q >> 2))];
    return tri(c, x - i, y - j, z - k);
}

/* Twice the Euler characteristic of {f > 0} of the field of v, sampled r times a voxel: the
 * cubical complex of the samples above (vertices, and the edges, squares and cubes whose
 * corners are all above), V - E + F - C.  The boundary surface of a solid has twice the
 * solid's Euler characteristic. */
static long sampled_euler2(const float *v, int n, int r)
{
    int m = (n - 1) * r + 1, x, y, z, a, b, d;
    unsigned char *up = malloc((size_t)m * m * m);
    long chi = 0;
    assert_non_null(up);
    for (z = 0; z < m; z++)
        for (y = 0; y < m; y++)
            for (x = 0; x < m; x++)
                up[x + m * (y + m * z)] = field(v, n, (double)x / r, (double)y / r,
                                                (double)z / r) > 0;
    for (z = 0; z < m; z++)
        for (y = 0; y < m; y++)
            for (x = 0; x < m; x++) {
                int dim[3] = { x + 1 < m, y + 1 < m, z + 1 < m };
                for (a = 0; a < 8; a++) {   /* the cells at this corner: axes in bits a */
                    int all = 1, k = 0;
                    for (d = 0; d < 3; d++)
                        if (a >> d & 1) {
                            all &= dim[d];
                            k++;
                        }
                    for (b = 0; all && b < 8; b++)
                        if ((b & a) == b)
                            all &= up[(x + (b & 1)) + m * ((y + (b >> 1 & 1)) +
                                                           m * (z + (b >> 2)))];
                    chi += all ? (k & 1 ? -1 : 1) : 0;
                }
            }
    free(up);
    return 2 * chi;
}

/* A closed random volume where the interior test finds tunnels: the cells whose boundary
 * loops outnumber the interpolant's pieces (on the sample grid, which never joins what the
 * interpolant keeps apart, so each counted tunnel is one) are counted, and the closed
 * surface's Euler characteristic (its genus and pieces) is the sampled interpolant's: a
 * tube drawn as two discs would add 2 to it. */
static void test_closed_tunnels(void **state)
{
    enum { N = 7 };
    float r[N * N * N];
    unsigned s = 6;
    ut_context *ctx = ctx_of(1);
    ut_mesh *m;
    ut_mesh_desc d;
    int i, c, tunnels = 0;
    long chi, want;
    (void)state;
    for (i = 0; i < N * N * N; i++) {
        int x = i % N, y = i / N % N, z = i / (N * N);
        bool in = x && y && z && x < N - 1 && y < N - 1 && z < N - 1;
        r[i] = in ? (float)(2 * spread(&s) * (rnd(&s) & 1 ? 1 : -0.6)) : -1.0f;
    }
    for (i = 0; i < (N - 1) * (N - 1) * (N - 1); i++) {
        int x = i % (N - 1), y = i / (N - 1) % (N - 1), z = i / ((N - 1) * (N - 1));
        double v[8];
        for (c = 0; c < 8; c++)
            v[c] = r[(x + (c & 1)) + N * (y + (c >> 1 & 1)) + N * N * (z + (c >> 2))];
        tunnels += boundary_loops(v) > ref_pieces(v, 24);
    }
    m = mesh_of(ctx, r, N, N, N, 0);
    ut_mesh_get(m, &d);
    chi = closed_euler(&d);
    want = sampled_euler2(r, N, 16);
    print_message("closed random 7^3: %d tunnel cells, Euler characteristic %ld (sampled %ld), "
                  "%d pieces\n", tunnels, chi, want, pieces(&d));
    assert_true(tunnels > 0);
    assert_int_equal(chi, want);
    ut_mesh_free(m);
    ut_context_destroy(ctx);
}

static void test_threads(void **state)
{
    enum { N = 24 };
    static float v[N * N * N];
    unsigned s = 4242;
    ut_context *ctx[3];
    ut_mesh *m[3];
    ut_mesh_desc d[3];
    int i, t;
    (void)state;
    for (i = 0; i < N * N * N; i++)
        v[i] = (float)(2 * mag(&s) - 1);
    for (t = 0; t < 3; t++) {
        ctx[t] = ctx_of(t + 1);
        m[t] = mesh_of(ctx[t], v, N, N, N, 0);
        ut_mesh_get(m[t], &d[t]);
    }
    for (t = 1; t < 3; t++) {
        assert_int_equal(d[t].n_positions, d[0].n_positions);
        assert_int_equal(d[t].n_tris, d[0].n_tris);
        assert_memory_equal(d[t].positions, d[0].positions,
                            d[0].n_positions * sizeof *d[0].positions);
        assert_memory_equal(d[t].pos_idx, d[0].pos_idx, 3 * d[0].n_tris * sizeof(uint32_t));
    }
    for (t = 0; t < 3; t++) {
        ut_mesh_free(m[t]);
        ut_context_destroy(ctx[t]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_case4_by_hand),
        cmocka_unit_test(test_case13_by_hand),
        cmocka_unit_test(test_patterns),
        cmocka_unit_test(test_random_cells),
        cmocka_unit_test(test_case3),
        cmocka_unit_test(test_closed),
        cmocka_unit_test(test_closed_tunnels),
        cmocka_unit_test(test_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
