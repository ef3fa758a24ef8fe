/* test/unit/test_png_deflate.c: the fast PNG level's deflate (src/io/png_deflate.c) against
 * zlib's inflate, an independent decoder that also checks the Adler-32: every stream
 * inflates to the rows filtered Up (filter byte 2, the byte minus the byte above), whatever
 * the rows hold (noise over several blocks, runs, gradients, one pixel, rows longer than the
 * 32 KiB window or than a block, every pixel size).  The code lengths are checked against exact
 * references: within the limit, complete (Kraft sum 1), at the optimum cost of a
 * length-limited code (the test's own package-merge, on weights alone), and at Huffman's
 * cost (the test's own merge of the two lightest) where the limit does not bind.  Skipped
 * (with a printed reason) without zlib, which comes with libpng. */
#include "helpers.h"
#include "io/io.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef UT_HAVE_ZLIB
#include <zlib.h>

typedef struct sink_buf { unsigned char *p; size_t n, cap; int pieces; } sink_buf;

static ut_status to_buf(void *user, const unsigned char *p, size_t n)
{
    sink_buf *b = user;
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n);
        b->p = realloc(b->p, b->cap);
        assert_non_null(b->p);
    }
    memcpy(b->p + b->n, p, n);
    b->n += n;
    b->pieces++;
    return UT_OK;
}

/* Deflate h rows of raw_n bytes (pixel px bytes), inflate them with zlib, undo the Up
 * filter and compare; returns the stream's size. */
static size_t round_trip(const unsigned char *img, size_t raw_n, int h, int px)
{
    ut_context *ctx = th_ctx();
    ut__zrows *z = NULL;
    sink_buf b = { NULL, 0, 0, 0 };
    size_t fn = (raw_n + 1) * (size_t)h, i;
    uLongf got = (uLongf)fn;
    unsigned char *flat = malloc(fn + 1), *prev = calloc(raw_n, 1);
    int y;
    assert_non_null(flat);
    assert_non_null(prev);
    assert_int_equal(ut__zrows_begin(ctx, raw_n, raw_n + 5, px, to_buf, &b, &z), UT_OK);
    for (y = 0; y < h; y++) {
        unsigned char *row = ut__zrows_row(z);
        memcpy(row, img + raw_n * (size_t)y, raw_n);
        memset(row + raw_n, 0xA5, 5);          /* beyond the row: must not be coded */
        assert_int_equal(ut__zrows_put(z), UT_OK);
    }
    assert_int_equal(ut__zrows_end(z), UT_OK);
    ut__zrows_free(z);
    assert_int_equal(uncompress(flat, &got, b.p, (uLong)b.n), Z_OK);
    assert_int_equal(got, fn);
    for (y = 0; y < h; y++) {
        const unsigned char *f = flat + (raw_n + 1) * (size_t)y;
        assert_int_equal(f[0], 2);
        for (i = 0; i < raw_n; i++) {
            prev[i] = (unsigned char)(f[1 + i] + prev[i]);
            if (prev[i] != img[raw_n * (size_t)y + i])
                fail_msg("row %d byte %zu: %u, expected %u", y, i, prev[i],
                         img[raw_n * (size_t)y + i]);
        }
    }
    free(flat);
    free(prev);
    free(b.p);
    ut_context_destroy(ctx);
    return b.n;
}

static unsigned char *noise(size_t n, uint64_t seed)
{
    unsigned char *p = malloc(n);
    size_t i;
    assert_non_null(p);
    for (i = 0; i < n; i++) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        p[i] = (unsigned char)(seed >> 56);
    }
    return p;
}

/* Noise: nothing to match, several blocks of literals; a stream barely over the raw bytes. */
static void test_noise(void **state)
{
    unsigned char *img = noise(300 * 3 * 250, 7);
    size_t n;
    (void)state;
    n = round_trip(img, 300 * 3, 250, 3);
    assert_true(n < 300 * 3 * 250 * 101 / 100);
    free(img);
}

/* A flat frame with a smooth patch (a rendered image's kind): runs, the row above, the
 * pixel to the left; far smaller than the raw bytes. */
static void test_flat_and_gradients(void **state)
{
    enum { W = 640, H = 200 };
    unsigned char *img = malloc(W * 3 * H);
    size_t n;
    int x, y, c;
    (void)state;
    assert_non_null(img);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (c = 0; c < 3; c++) {
                bool in = (x - 320) * (x - 320) + (y - 100) * (y - 100) < 80 * 80;
                img[(y * W + x) * 3 + c] = (unsigned char)(in ? (x + 2 * y + 40 * c) / 3 : 20);
            }
    n = round_trip(img, W * 3, H, 3);
    assert_true(n < W * 3 * H / 20);
    memset(img, 77, W * 3 * H);
    assert_true(round_trip(img, W * 3, H, 3) < 1000);
    free(img);
}

/* The odd shapes: one pixel, one column, one row; pixel sizes 1 to 8; rows of exactly the
 * window (32768 bytes filtered) and longer, where the row above is out of reach. */
static void test_shapes(void **state)
{
    static const struct { size_t raw_n; int h, px; } c[] = {
        { 3, 1, 3 }, { 4, 1, 4 }, { 1, 1, 1 }, { 3, 40, 3 }, { 6, 33, 6 }, { 8, 19, 8 },
        { 2, 70, 2 }, { 32767, 3, 1 }, { 32768, 3, 1 }, { 33000, 4, 3 }, { 5, 2, 5 },
        { 70000, 3, 1 },                       /* a row of more tokens than a block */
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof c / sizeof c[0]; i++) {
        size_t n = c[i].raw_n * (size_t)c[i].h, k;
        unsigned char *img = noise(n, 11 + i);
        for (k = 0; k < n; k++)                /* runs and repeats among the noise */
            if ((k / 97) % 3 == 1)
                img[k] = (unsigned char)(k % 7 == 0 ? 9 : 0);
            else if ((k / 97) % 3 == 2 && k >= c[i].raw_n)
                img[k] = img[k - c[i].raw_n];
        round_trip(img, c[i].raw_n, c[i].h, c[i].px);
        free(img);
    }
}

/* Exact references for the code lengths.  Huffman's cost: the sum of the merged weights. */
static uint64_t huffman_cost(const uint32_t *freq, int n)
{
    uint64_t w[300], cost = 0;
    int m = 0, i;
    for (i = 0; i < n; i++)
        if (freq[i])
            w[m++] = freq[i];
    while (m > 1) {
        int a = 0, b = 1, j;
        if (w[b] < w[a])
            a = 1, b = 0;
        for (j = 2; j < m; j++)
            if (w[j] < w[a])
                b = a, a = j;
            else if (w[j] < w[b])
                b = j;
        w[a] += w[b];
        cost += w[a];
        w[b] = w[--m];
    }
    return cost;
}

static int by_weight(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Package-merge (Larmore and Hirschberg): the optimal cost within limit bits.  Each item
 * is a weight; the cost is the sum of the 2m - 2 smallest items of the last list, built by
 * pairing up the previous list and merging the leaves back in limit - 1 times. */
static uint64_t package_merge_cost(const uint32_t *freq, int n, int limit)
{
    uint64_t leaves[300], list[600], next[600], cost = 0;
    int m = 0, len, i, l;
    for (i = 0; i < n; i++)
        if (freq[i])
            leaves[m++] = freq[i];
    qsort(leaves, (size_t)m, sizeof *leaves, by_weight);
    memcpy(list, leaves, (size_t)m * sizeof *list);
    len = m;
    for (l = 1; l < limit; l++) {
        int k = 0;
        for (i = 0; i + 1 < len; i += 2)
            next[k++] = list[i] + list[i + 1];
        for (i = 0; i < m; i++)
            next[k++] = leaves[i];
        qsort(next, (size_t)k, sizeof *next, by_weight);
        memcpy(list, next, (size_t)k * sizeof *list);
        len = k;
    }
    for (i = 0; i < 2 * m - 2; i++)
        cost += list[i];
    return cost;
}

static void check_lengths(const uint32_t *freq, int n, int limit, bool optimal)
{
    unsigned char len[286];
    uint64_t cost = 0, best;
    double kraft = 0;
    int i, used = 0, nonzero = 0;
    ut__zrows_code_lengths(freq, n, limit, len);
    for (i = 0; i < n; i++) {
        assert_true(len[i] <= limit);
        if (freq[i])
            assert_true(len[i] > 0);
        if (len[i]) {
            kraft += 1.0 / (double)(1u << len[i]);
            used++;
        }
        cost += (uint64_t)freq[i] * len[i];
        nonzero += freq[i] != 0;
    }
    assert_true(used >= 2);
    assert_true(kraft == 1.0);                 /* complete: sums of powers of 2 are exact */
    best = nonzero >= 2 ? package_merge_cost(freq, n, limit) : cost;
    if (optimal)
        assert_true(cost == huffman_cost(freq, n));
    if (cost != best)
        fail_msg("n %d limit %d: cost %llu, optimum %llu", n, limit, (unsigned long long)cost,
                 (unsigned long long)best);
}

static void test_code_lengths(void **state)
{
    uint32_t f[286];
    uint64_t st = 5;
    int i, r;
    (void)state;
    memset(f, 0, sizeof f);
    f[10] = 5;                                 /* one symbol: a second one is added */
    check_lengths(f, 30, 15, false);
    memset(f, 0, sizeof f);
    check_lengths(f, 19, 7, false);            /* none used */
    for (i = 0; i < 286; i++)                  /* uniform: 8 or 9 bits */
        f[i] = 100;
    check_lengths(f, 286, 15, true);
    for (i = 0; i < 30; i++)                   /* Fibonacci: a 29-deep tree, limited to 15 */
        f[i] = i < 2 ? 1 : f[i - 1] + f[i - 2];
    check_lengths(f, 30, 15, false);
    for (i = 0; i < 19; i++)                   /* the code-length code's 7 bits */
        f[i] = i < 2 ? 1 : f[i - 1] + f[i - 2];
    check_lengths(f, 19, 7, false);
    for (r = 0; r < 300; r++) {                /* random, skewed: limited or not */
        int n = 2 + r % 285;
        for (i = 0; i < 286; i++) {
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            f[i] = i < n && (st >> 60) ? (uint32_t)((st >> 33) >> (st >> 59 & 31)) + 1 : 0;
        }
        f[r % n] += 1;
        check_lengths(f, n, 15, n <= 16);      /* 16 symbols: 15 levels at most */
        check_lengths(f, n < 19 ? n : 19, 7, false);
    }
}
#endif

#ifndef UT_HAVE_ZLIB
static void test_needs_zlib(void **state)
{
    (void)state;
    print_message("SKIP: test_png_deflate: PNG level 1 needs zlib (with libpng)\n");
    skip();
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
#ifndef UT_HAVE_ZLIB
        cmocka_unit_test(test_needs_zlib),
#else
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_flat_and_gradients),
        cmocka_unit_test(test_shapes),
        cmocka_unit_test(test_code_lengths),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
