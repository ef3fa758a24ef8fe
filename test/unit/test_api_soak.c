/* test/unit/test_api_soak.c: one context through SOAK_ITERATIONS iterations of the soak loop
 * (test/soak.h: every reader, mode, path and visibility, image writes and reads, a
 * tessellation), with 2 worker threads.  Nothing may grow: the bytes and blocks live after
 * the last cycle equal those after the first, the resident set grows by less than
 * SOAK_RSS_SLACK_KB (not checked under AddressSanitizer), no file descriptor stays open, the
 * output folder holds only the files the cycle names (atomic writes leave no temporaries),
 * and the context's destroy frees every block. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include "soak.h"

#ifndef SOAK_ITERATIONS
#define SOAK_ITERATIONS 1000
#endif
/* The allowance for the C library's own heap (stdio buffers, libpng, OpenEXR, the thread
 * stacks' first touches) between the first cycle and the last. */
#define SOAK_RSS_SLACK_KB 4096
/* Under AddressSanitizer freed blocks wait in its quarantine (256 MB by default), so the
 * resident set grows with the bytes freed, not with the bytes live: the RSS bound is not
 * checked there (the live bytes and blocks still are). */
#if defined(__SANITIZE_ADDRESS__)
#define SOAK_CHECK_RSS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SOAK_CHECK_RSS 0
#endif
#endif
#ifndef SOAK_CHECK_RSS
#define SOAK_CHECK_RSS 1
#endif

static void test_soak(void **state)
{
    const char *dir = th_fresh_dir("soak");
    soak_figures f;
    char err[1024];
    ut_status st;
    (void)state;
    st = soak_run(dir, SOAK_ITERATIONS, 2, &f, NULL, err, sizeof err);
    if (st != UT_OK)
        fail_msg("%s", err);
    print_message("  %d iterations, median %.2f ms (max %.2f); live %lu -> %lu bytes, "
                  "%ld -> %ld blocks; RSS %ld -> %ld KiB; fds %d -> %d\n", f.iterations,
                  f.ms_median, f.ms_max, (unsigned long)f.live_start,
                  (unsigned long)f.live_end, f.blocks_start, f.blocks_end, f.rss_start_kb,
                  f.rss_end_kb, f.fds_start, f.fds_end);
    assert_int_equal(f.iterations, SOAK_ITERATIONS);
    assert_true(f.live_start > 0);
    assert_int_equal(f.live_end, f.live_start);
    assert_int_equal(f.blocks_end, f.blocks_start);
    assert_int_equal(f.live_after_destroy, 0);
    assert_true(f.rss_start_kb > 0);
    if (SOAK_CHECK_RSS)
        assert_true(f.rss_end_kb - f.rss_start_kb < SOAK_RSS_SLACK_KB);
    else
        print_message("  (AddressSanitizer: the RSS bound is not checked)\n");
    assert_true(f.fds_start > 0);
    assert_int_equal(f.fds_end, f.fds_start);
    assert_int_equal(f.files, f.files_named);           /* no temporaries, nothing else */
    th_remove_tree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_soak),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(th_tmpdir());
    return rc;
}
