/* src/core/sysalloc.c: the default allocation hooks (a context created without its own):
 * the C library's malloc, realloc and free, with blocks of 4 MiB and more (images, depth
 * buffers, large scene arrays) placed on 2 MiB boundaries and marked for transparent huge
 * pages where the system has them (Linux madvise MADV_HUGEPAGE).  Such a block then faults
 * in 2 MiB at a time instead of 4 KiB: a 1024 x 1024 RGBA8 image is 2 faults, not 1024, and
 * its first touch and its release cost a fraction (docs/performance.md).  The bytes are the
 * same either way; where huge pages are off or unknown the advice does nothing. */
#define _DEFAULT_SOURCE
#include "core.h"
#include <stdint.h>
#include <stdlib.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#define HUGE_PAGE ((size_t)2 << 20)
#define HUGE_MIN  ((size_t)4 << 20)

/* Advise the whole huge pages inside [p, p + n). */
static void advise_huge(void *p, size_t n)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    uintptr_t a = ((uintptr_t)p + HUGE_PAGE - 1) & ~(uintptr_t)(HUGE_PAGE - 1);
    uintptr_t b = ((uintptr_t)p + n) & ~(uintptr_t)(HUGE_PAGE - 1);
    if (b > a)
        (void)madvise((void *)a, b - a, MADV_HUGEPAGE);     /* advice: failure changes nothing */
#else
    (void)p;
    (void)n;
#endif
}

void *ut__sys_alloc(size_t n, void *user)
{
    void *p = NULL;
    (void)user;
    if (n < HUGE_MIN)
        return malloc(n);
    if (posix_memalign(&p, HUGE_PAGE, n) != 0)
        return NULL;
    advise_huge(p, n);
    return p;
}

void *ut__sys_realloc(void *p, size_t n, void *user)
{
    void *q = realloc(p, n);
    (void)user;
    if (q && n >= HUGE_MIN)
        advise_huge(q, n);
    return q;
}

void ut__sys_free(void *p, void *user)
{
    (void)user;
    free(p);
}
