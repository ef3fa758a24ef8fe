/* test/unit/test_io_numbers.c: the readers' number parser.  Its fast paths (Clinger,
 * Eisel-Lemire) must give bit-identical results to the C library's strtod on every decimal
 * they accept, whether it is a NUL-terminated token or read in place from the lexer's
 * unterminated buffer (halfway cases, subnormals and 20+ digit mantissas, which go to
 * strtod, 17-19 digit mantissas and exponents beyond 10^22, which Eisel-Lemire decides); it
 * must reject NaN, Inf, hex, overflow and junk. */
#include "helpers.h"
#include "io/io.h"
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void test_matches_strtod(void **state)
{
    char buf[64];
    unsigned long long st = 99;
    int i, bad = 0;
    (void)state;
    for (i = 0; i < 300000; i++) {
        unsigned long long r;
        double v, want;
        st = st * 6364136223846793005ULL + 1442695040888963407ULL;
        r = st >> 20;
        switch ((st >> 60) & 3) {
        case 0: snprintf(buf, sizeof buf, "%.*f", (int)(r % 9),
                         (double)(r % 100000000) / (double)(1 + (r >> 40) % 1000) - 500.0); break;
        case 1: snprintf(buf, sizeof buf, "%llu.%llue%d", r % 1000000, (r >> 20) % 100000,
                         (int)((r >> 40) % 40) - 20); break;
        case 2: snprintf(buf, sizeof buf, "-0.%09llu", r % 1000000000ULL); break;
        default: snprintf(buf, sizeof buf, "%.17g",
                          (double)(r % 1000000007) / (double)((r >> 30) % 977 + 1)); break;
        }
        want = strtod(buf, NULL);
        if (!ut__parse_double(buf, &v) || memcmp(&v, &want, sizeof v) != 0) {
            if (bad++ < 5)
                print_error("'%s': got %.17g, strtod %.17g\n", buf, v, want);
        }
    }
    assert_int_equal(bad, 0);
}

static void test_rejects(void **state)
{
    static const char *const no[] = { "nan", "NaN", "inf", "-Inf", "infinity", "0x1p3", "1e999",
                                      "-1e400", "1.2.3", "1e", "e5", "--1", "1,5", "", ".", "+" };
    static const char *const yes[] = { "0", "-0", "1.", ".5", "+2.5e-3", "1e-400", "007",
                                       "123456789012345678901234567890" };
    size_t i;
    double v;
    (void)state;
    for (i = 0; i < sizeof no / sizeof no[0]; i++)
        if (ut__parse_double(no[i], &v))
            fail_msg("accepted '%s' as %g", no[i], v);
    for (i = 0; i < sizeof yes / sizeof yes[0]; i++)
        if (!ut__parse_double(yes[i], &v) || v != strtod(yes[i], NULL))
            fail_msg("rejected or misread '%s'", yes[i]);
}

/* Hard decimals: ties between neighbouring doubles (2^53 + 1, 2^-1074 halves), the last
 * exact power of ten and the first inexact one, subnormals, the smallest normal, long
 * mantissas, leading zeros beyond 19 digits. */
static const char *const hard[] = {
    "9007199254740992", "9007199254740993", "9007199254740994", "9007199254740995",
    "1e22", "1e23", "-1e-22", "1e-23", "8.98846567431158e307", "1.7976931348623157e308",
    "4.9406564584124654e-324", "2.4703282292062327e-324", "2.4703282292062328e-324",
    "2.2250738585072011e-308", "2.2250738585072014e-308", "0.1", "0.2", "0.3",
    "0.30000000000000004", "123456789012345678", "1234567890123456789", "12345678901234567890",
    "0.000000000000000000000000000001", "00000000000000000000000000001.5", "1.5e-0",
    "7.0e-10", "3.14159265358979323846264338327950288", "9999999999999999e6", "1e+22",
    "0.9999999999999999444888487687421729788184165954589843749",
    "0.9999999999999999444888487687421729788184165954589843751",
    "1.00000000000000011102230246251565404236316680908203125", "-0.0", "5e-324", "1e-400",
};

static void test_hard_cases(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof hard / sizeof hard[0]; i++) {
        double v = -1, want = strtod(hard[i], NULL);
        if (!ut__parse_double(hard[i], &v) || memcmp(&v, &want, sizeof v) != 0)
            fail_msg("'%s': got %.17g, strtod %.17g", hard[i], v, want);
    }
}

/* Eisel-Lemire on its own: the shortest round-trip decimals (%.17g) and shorter ones (%.Ne,
 * N = 1..18) of random normal doubles over the whole exponent range, and integers exactly
 * halfway between neighbouring doubles in [2^53, 2^56) (ties to even), decided in place
 * (not left to strtod) and equal to strtod to the bit. */
static void test_eisel_lemire(void **state)
{
    unsigned long long st = 12345;
    char buf[64];
    int i, bad = 0, undecided = 0, n = 0;
    (void)state;
    for (i = 0; i < 200000; i++) {
        uint64_t bits;
        double d, v = 0, want;
        const char *q;
        st = st * 6364136223846793005ULL + 1442695040888963407ULL;
        bits = (st >> 1) & ~(1ULL << 63);
        memcpy(&d, &bits, sizeof d);
        if (!isfinite(d) || d < 2.3e-308)
            continue;                      /* subnormals and their neighbours: strtod's */
        if (i % 2)
            snprintf(buf, sizeof buf, "%.17g", d);
        else
            snprintf(buf, sizeof buf, "%.*e", 1 + (int)(st >> 58) % 18, d);
        want = strtod(buf, NULL);
        q = ut__scan_decimal(buf, buf + strlen(buf), &v);
        n++;
        if (!q)
            undecided++;
        else if (*q || memcmp(&v, &want, sizeof v) != 0) {
            if (bad++ < 5)
                print_error("'%s': got %.17g, strtod %.17g\n", buf, v, want);
        }
    }
    for (i = 0; i < 30000; i++) {          /* 2^(53+k) + 2^k (2j + 1): a tie at spacing 2^(k+1) */
        int k = i % 3;
        unsigned long long m = (1ULL << (53 + k)) + (1ULL << k) * (2ULL * (unsigned)i + 1);
        double v = 0, want;
        const char *q;
        snprintf(buf, sizeof buf, "%llu", m);
        want = strtod(buf, NULL);
        q = ut__scan_decimal(buf, buf + strlen(buf), &v);
        if (!q || *q || memcmp(&v, &want, sizeof v) != 0) {
            if (bad++ < 10)
                print_error("tie '%s': got %.17g, strtod %.17g\n", buf, v, want);
        }
    }
    print_message("eisel-lemire: %d of %d random decimals left to strtod\n", undecided, n);
    assert_int_equal(bad, 0);
    assert_true(undecided * 1000 < n);
}

/* The lexer's in-place path: three numbers per line in a buffer of exactly its bytes (no
 * NUL after the last digit: under ASan a read past it fails), separated by blanks, tabs, a
 * comment or \r\n, each equal to strtod of the token. */
static void test_lexer_in_place(void **state)
{
    static const char *const sep[] = { " ", "\t", "  \t ", " #c\n", "\r\n", "\n" };
    ut_context *ctx = NULL;
    unsigned long long st = 7;
    char tok[3][64], line[256];
    int i, k, bad = 0;
    (void)state;
    assert_int_equal(ut_context_create(NULL, &ctx), UT_OK);
    for (i = 0; i < 20000; i++) {
        ut__lex lx;
        char *buf;
        size_t n = 0;
        for (k = 0; k < 3; k++) {
            unsigned long long r;
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            r = st >> 16;
            if (k == 2 && i % 7 == 0)
                snprintf(tok[k], sizeof tok[k], "%s", hard[r % (sizeof hard / sizeof hard[0])]);
            else if (r & 1)
                snprintf(tok[k], sizeof tok[k], "%.*g", 1 + (int)(r >> 8) % 19,
                         (double)(r >> 12) * 1e-6 - 1e3);
            else
                snprintf(tok[k], sizeof tok[k], "%lld.%0*llde%d", (long long)(r % 2001) - 1000,
                         (int)((r >> 12) % 12) + 1, (r >> 20) % 1000000000000ULL,
                         (int)((r >> 50) % 50) - 25);
            n += (size_t)snprintf(line + n, sizeof line - n, "%s%s", tok[k],
                                  k < 2 ? sep[(r >> 3) % 3] : sep[3 + (r >> 5) % 3]);
        }
        if (i % 3 == 0)                    /* one number ending the buffer */
            n = strlen(tok[0]);
        buf = malloc(n);
        assert_non_null(buf);
        memcpy(buf, line, n);
        ut__lex_init(&lx, ctx, "t", buf, n, '#');
        for (k = 0; k < (i % 3 ? 3 : 1); k++) {
            double v = -1, want = strtod(tok[k], NULL);
            if (ut__lex_double(&lx, false, &v, "a number") != UT_OK ||
                memcmp(&v, &want, sizeof v) != 0) {
                if (bad++ < 5)
                    print_error("'%s' in '%.*s': got %.17g, strtod %.17g (%s)\n", tok[k],
                                (int)n, buf, v, want, ut_last_error(ctx));
                ut_clear_error(ctx);
                break;
            }
        }
        free(buf);
    }
    ut_context_destroy(ctx);
    assert_int_equal(bad, 0);
}

/* The hot loops' entry points on unterminated buffers: ut__lex_try_numbers (the first
 * number after blank lines and comments, the rest on its line) equal to strtod and moving
 * the line count as the lines passed; ut__lex_long equal to strtol, with its range checked
 * (an integer outside [lo, hi] is UT_ERR_RANGE, a 19+ digit one or "1x" not read at all). */
static void test_try_numbers_and_longs(void **state)
{
    static const char *const pre[] = { "", "\n", " \n#c\n  ", "\r\n\t" };
    ut_context *ctx = NULL;
    unsigned long long st = 31;
    int i, k, bad = 0;
    (void)state;
    assert_int_equal(ut_context_create(NULL, &ctx), UT_OK);
    for (i = 0; i < 8000; i++) {
        char tok[4][64], line[400];
        double v[4];
        ut__lex lx;
        char *buf;
        size_t n;
        int lines;
        st = st * 6364136223846793005ULL + 1442695040888963407ULL;
        lines = (int)((st >> 40) % 4);
        n = (size_t)snprintf(line, sizeof line, "%s", pre[lines]);
        lines = lines == 0 ? 0 : lines == 3 ? 1 : lines == 1 ? 1 : 2;
        for (k = 0; k < 4; k++) {
            unsigned long long r;
            st = st * 6364136223846793005ULL + 1442695040888963407ULL;
            r = st >> 16;
            if (r & 1)
                snprintf(tok[k], sizeof tok[k], "%lld", (long long)(r >> 8) % 20001 - 10000);
            else
                snprintf(tok[k], sizeof tok[k], "%.*f", (int)(r >> 4) % 9,
                         (double)(r >> 12) * 1e-5 - 1e4);
            n += (size_t)snprintf(line + n, sizeof line - n, "%s%s", tok[k],
                                  k < 3 ? ((r >> 3) & 1 ? " " : "\t") : "");
        }
        buf = malloc(n);                   /* no NUL after the last digit */
        assert_non_null(buf);
        memcpy(buf, line, n);
        ut__lex_init(&lx, ctx, "t", buf, n, '#');
        if (!ut__lex_try_numbers(&lx, true, v, 4) || lx.p != buf + n || lx.line != 1 + lines)
            bad++;
        else
            for (k = 0; k < 4; k++)
                if (v[k] != strtod(tok[k], NULL) || signbit(v[k]) != signbit(strtod(tok[k], NULL)))
                    bad++;
        free(buf);
    }
    {
        static const char *const ints[] = { "0", "-0", "+17", "007", "123456789012345678",
                                            "-99", "2147483647" };
        static const char *const not_ints[] = { "1x", "1.5", "--1", "+", "1234567890123456789012" };
        size_t j;
        for (j = 0; j < sizeof ints / sizeof ints[0]; j++) {
            ut__lex lx;
            long out = -1;
            size_t len = strlen(ints[j]);
            char *buf = malloc(len);
            assert_non_null(buf);
            memcpy(buf, ints[j], len);
            ut__lex_init(&lx, ctx, "t", buf, len, 0);
            if (ut__lex_long(&lx, false, LONG_MIN, LONG_MAX, &out, "an integer") != UT_OK ||
                out != strtol(ints[j], NULL, 10) || lx.p != buf + len)
                fail_msg("'%s': read %ld", ints[j], out);
            ut__lex_init(&lx, ctx, "t", buf, len, 0);
            if (ut__lex_long(&lx, false, -50, 50, &out, "an integer") !=
                (labs(strtol(ints[j], NULL, 10)) <= 50 ? UT_OK : UT_ERR_RANGE))
                fail_msg("'%s' in -50..50: wrong status", ints[j]);
            free(buf);
            ut_clear_error(ctx);
        }
        for (j = 0; j < sizeof not_ints / sizeof not_ints[0]; j++) {
            ut__lex lx;
            long out = -1;
            ut__lex_init(&lx, ctx, "t", not_ints[j], strlen(not_ints[j]), 0);
            if (ut__lex_long(&lx, false, LONG_MIN, LONG_MAX, &out, "an integer") != UT_ERR_PARSE)
                fail_msg("'%s' read as the integer %ld", not_ints[j], out);
            ut_clear_error(ctx);
        }
    }
    ut_context_destroy(ctx);
    assert_int_equal(bad, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_strtod),
        cmocka_unit_test(test_rejects),
        cmocka_unit_test(test_hard_cases),
        cmocka_unit_test(test_eisel_lemire),
        cmocka_unit_test(test_lexer_in_place),
        cmocka_unit_test(test_try_numbers_and_longs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
