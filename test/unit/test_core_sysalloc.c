/* test/unit/test_core_sysalloc.c: the default allocation hooks (src/core/sysalloc.c).  A
 * block of 4 MiB or more through a context without hooks starts on a 2 MiB boundary (its
 * header included), holds what was written through reallocations that grow and shrink it,
 * and where the kernel has transparent huge pages its mapping carries the huge-page advice
 * (VmFlags "hg" in /proc/self/smaps); a small block is plain malloc's.  A freed block of
 * 64 KiB to 16 MiB is kept by the context and handed to the next allocation it fits (up
 * to twice the ask), not to smaller ones, not past an eighth of the budget, and never with
 * the caller's own hooks, whose free sees every block when the caller frees it; under
 * AddressSanitizer a kept block is poisoned until it is handed out again. */
#include "helpers.h"
#include "core/core.h"
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define MIB ((size_t)1 << 20)

#if defined(__SANITIZE_ADDRESS__)
#define ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ASAN 1
#endif
#endif
#ifdef ASAN
#include <sanitizer/asan_interface.h>
#endif

/* Does the mapping holding p carry the huge-page advice?  -1: /proc/self/smaps unreadable. */
static int advised(const void *p)
{
    char line[512];
    unsigned long a, b;
    bool in = false;
    int found = 0;
    FILE *f = fopen("/proc/self/smaps", "r");
    if (!f)
        return -1;
    while (fgets(line, sizeof line, f)) {
        if (sscanf(line, "%lx-%lx ", &a, &b) == 2 && strchr(line, '-') < strchr(line, ' '))
            in = (unsigned long)p >= a && (unsigned long)p < b;
        else if (in && !strncmp(line, "VmFlags:", 8))
            found = strstr(line, " hg") != NULL;
    }
    fclose(f);
    return found;
}

static void test_large_blocks(void **state)
{
    ut_context *ctx = th_ctx();
    ut_memory_info mi;
    unsigned char *p, *q;
    size_t i, live0;
    (void)state;
    assert_int_equal(ut_context_memory(ctx, &mi), UT_OK);
    live0 = mi.live;
    p = ut__alloc(ctx, 6 * MIB);
    assert_non_null(p);
    assert_int_equal(((uintptr_t)p - 16) % (2 * MIB), 0);    /* the block, header and all */
    for (i = 0; i < 6 * MIB; i++)
        p[i] = (unsigned char)(i * 7 + (i >> 12));
    if (access("/sys/kernel/mm/transparent_hugepage/enabled", R_OK) == 0 && advised(p) >= 0)
        assert_int_equal(advised(p + 2 * MIB), 1);
    else
        printf("  (no transparent huge pages here: the advice is not checked)\n");
    q = ut__realloc(ctx, p, 13 * MIB);                       /* grows: contents kept */
    assert_non_null(q);
    for (i = 0; i < 6 * MIB; i++)
        if (q[i] != (unsigned char)(i * 7 + (i >> 12)))
            fail_msg("byte %zu changed by growing", i);
    memset(q + 6 * MIB, 0xa5, 7 * MIB);
    p = ut__realloc(ctx, q, 5 * MIB);                        /* shrinks: the prefix kept */
    assert_non_null(p);
    for (i = 0; i < 5 * MIB; i++)
        if (p[i] != (unsigned char)(i * 7 + (i >> 12)))
            fail_msg("byte %zu changed by shrinking", i);
    ut__free(ctx, p);
    p = ut__alloc(ctx, 1000);                                /* small: malloc's alignment */
    assert_non_null(p);
    assert_int_equal((uintptr_t)p % 16, 0);
    ut__free(ctx, p);
    assert_int_equal(ut_context_memory(ctx, &mi), UT_OK);
    assert_int_equal(mi.live, live0);                        /* every block returned */
    ut_context_destroy(ctx);
}

static void test_spares(void **state)
{
    ut_context *ctx = th_ctx();
    ut_memory_info mi;
    unsigned char *p, *q, *r;
    (void)state;
    p = ut__alloc(ctx, 200000);
    assert_non_null(p);
    memset(p, 1, 200000);
    ut__free(ctx, p);
#ifdef ASAN
    assert_true(__asan_address_is_poisoned(p + 100000));    /* kept, not usable */
#endif
    q = ut__alloc(ctx, 60000);                 /* below the kept sizes: not the kept block */
    r = ut__alloc(ctx, 90000);                 /* under half its size: not it either */
    assert_non_null(q);
    assert_non_null(r);
    assert_ptr_not_equal(q, p);
    assert_ptr_not_equal(r, p);
    ut__free(ctx, q);
    ut__free(ctx, r);
    q = ut__alloc(ctx, 150000);                /* fits: the kept block again */
    assert_ptr_equal(q, p);
#ifdef ASAN
    assert_false(__asan_address_is_poisoned(q + 149999));
#endif
    assert_int_equal(ut_context_memory(ctx, &mi), UT_OK);
    assert_int_equal(mi.live, 150000);         /* kept bytes are not live; the ask is */
    memset(q, 2, 150000);
    ut__free(ctx, q);
    ut_context_destroy(ctx);                   /* returns the kept blocks (leak-checked) */
}

static int counted_frees;
static void *counting_alloc(size_t n, void *user)
{
    (void)user;
    return malloc(n);
}
static void *counting_realloc(void *p, size_t n, void *user)
{
    (void)user;
    return realloc(p, n);
}
static void counting_free(void *p, void *user)
{
    (void)user;
    if (p)
        counted_frees++;
    free(p);
}

static void test_no_spares(void **state)
{
    ut_context_desc d;
    ut_context *ctx;
    unsigned char *p;
    int before;
    (void)state;
    memset(&d, 0, sizeof d);                   /* the caller's hooks: nothing kept */
    d.allocator.alloc_fn = counting_alloc;
    d.allocator.realloc_fn = counting_realloc;
    d.allocator.free_fn = counting_free;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    p = ut__alloc(ctx, 300000);
    assert_non_null(p);
    before = counted_frees;
    ut__free(ctx, p);
    assert_int_equal(counted_frees, before + 1);
    ut_context_destroy(ctx);
    memset(&d, 0, sizeof d);                   /* a budget of 1 MiB keeps 128 KiB at most */
    d.max_memory = (size_t)1 << 20;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    p = ut__alloc(ctx, 300000);
    assert_non_null(p);
    ut__free(ctx, p);
    assert_int_equal(ctx->n_spare, 0);
    p = ut__alloc(ctx, 100000);
    assert_non_null(p);
    ut__free(ctx, p);
    assert_int_equal(ctx->n_spare, 1);
    ut_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_large_blocks),
        cmocka_unit_test(test_spares),
        cmocka_unit_test(test_no_spares),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
