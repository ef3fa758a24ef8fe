/* test/unit/test_io_numbers.c: the readers' number parser.  Its fast path (Clinger) must
 * give bit-identical results to the C library's strtod on every decimal it accepts; it must
 * reject NaN, Inf, hex, overflow and junk. */
#include "helpers.h"
#include "io/io.h"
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_strtod),
        cmocka_unit_test(test_rejects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
