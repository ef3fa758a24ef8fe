/* src/core/memory.c: allocation through the context's hooks, and the memory budget.
 * Every block carries a header holding its size, so the context knows the bytes it has
 * live; an allocation that would take them past the budget is refused before the hooks are
 * called.  The refusal is remembered (what was asked, what was live) until the caller's
 * failure is recorded: the UT_ERR_NOMEM message then says that the budget, not the system,
 * said no, and what to change.  The hooks are never called from worker threads
 * (ut__parallel_for), so the counters need no lock.
 *
 * With the default hooks, a freed block of 64 KiB to 16 MiB is kept on the context (up to
 * UT__SPARES blocks and 16 MiB, an eighth of the budget at most) and handed out again by
 * the next allocation that fits it (its size at most twice the ask): a mesh or an image
 * made again and again reuses the pages of the last one instead of the C library
 * returning them to the system and faulting fresh zeroed ones in (its trim of the heap's
 * top).  Kept blocks are not live bytes; ut_context_destroy returns them.  Under
 * AddressSanitizer a kept block is poisoned, so a use after its free is still reported. */
#define _POSIX_C_SOURCE 200809L
#include "core.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* The header before every block: the size asked for; 16 bytes keep malloc's alignment. */
#define MEM_HDR 16

#define SPARE_MIN   ((size_t)64 << 10)
#define SPARE_MAX   ((size_t)16 << 20)
#define SPARE_BYTES ((size_t)16 << 20)

#if defined(__SANITIZE_ADDRESS__)
#define UT_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UT_ASAN 1
#endif
#endif
#ifdef UT_ASAN
#include <sanitizer/asan_interface.h>
#define SPARE_POISON(p, n)   ASAN_POISON_MEMORY_REGION(p, n)
#define SPARE_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#else
#define SPARE_POISON(p, n)   ((void)(p), (void)(n))
#define SPARE_UNPOISON(p, n) ((void)(p), (void)(n))
#endif

/* Whether ctx keeps freed blocks of n bytes (its hooks the default ones). */
static bool spare_kind(const ut_context *ctx, size_t n)
{
    return n >= SPARE_MIN && n <= SPARE_MAX && ctx->alloc.free_fn == ut__sys_free;
}

/* A kept block for n bytes (the smallest of those of n to 2 n), out of the spares; NULL:
 * none. */
static unsigned char *spare_take(ut_context *ctx, size_t n)
{
    int i, best = -1;
    unsigned char *p;
    if (!ctx->n_spare || !spare_kind(ctx, n))
        return NULL;
    for (i = 0; i < ctx->n_spare; i++)
        if (ctx->spare[i].n >= n && ctx->spare[i].n / 2 <= n &&
            (best < 0 || ctx->spare[i].n < ctx->spare[best].n))
            best = i;
    if (best < 0)
        return NULL;
    p = ctx->spare[best].base;
    SPARE_UNPOISON(p, ctx->spare[best].n + MEM_HDR);
    ctx->spare_bytes -= ctx->spare[best].n;
    ctx->spare[best] = ctx->spare[--ctx->n_spare];
    return p;
}

/* Keep block base of n bytes (its header's size) where there is room; false: none. */
static bool spare_keep(ut_context *ctx, unsigned char *base, size_t n)
{
    size_t cap = ctx->mem_budget / 8 < SPARE_BYTES ? ctx->mem_budget / 8 : SPARE_BYTES;
    if (!spare_kind(ctx, n) || ctx->n_spare == UT__SPARES || ctx->spare_bytes + n > cap)
        return false;
    SPARE_POISON(base, n + MEM_HDR);
    ctx->spare[ctx->n_spare].base = base;
    ctx->spare[ctx->n_spare++].n = n;
    ctx->spare_bytes += n;
    return true;
}

void ut__spare_release(ut_context *ctx)
{
    while (ctx->n_spare) {
        --ctx->n_spare;
        SPARE_UNPOISON(ctx->spare[ctx->n_spare].base, ctx->spare[ctx->n_spare].n + MEM_HDR);
        ctx->alloc.free_fn(ctx->spare[ctx->n_spare].base, ctx->alloc.user);
    }
    ctx->spare_bytes = 0;
}

static bool mem_reserve(ut_context *ctx, size_t n)
{
    if (n > ctx->mem_budget || ctx->mem_live > ctx->mem_budget - n) {
        ctx->mem_refused = true;
        ctx->mem_refused_ask = n;
        ctx->mem_refused_live = ctx->mem_live;
        return false;
    }
    ctx->mem_live += n;
    if (ctx->mem_live > ctx->mem_peak)
        ctx->mem_peak = ctx->mem_live;
    return true;
}

void *ut__alloc(ut_context *ctx, size_t n)
{
    unsigned char *p;
    if (!n)
        n = 1;
    if (n > (size_t)-1 - MEM_HDR || !mem_reserve(ctx, n))
        return NULL;
    if (!(p = spare_take(ctx, n)) && !(p = ctx->alloc.alloc_fn(n + MEM_HDR, ctx->alloc.user))) {
        ctx->mem_live -= n;
        return NULL;
    }
    memcpy(p, &n, sizeof n);
    return p + MEM_HDR;
}

void *ut__calloc(ut_context *ctx, size_t n, size_t size)
{
    void *p;
    if (size && n > (size_t)-1 / size)
        return NULL;
    p = ut__alloc(ctx, n * size);
    if (p)
        memset(p, 0, (n * size) != 0 ? n * size : 1);
    return p;
}

void *ut__alloc_array(ut_context *ctx, size_t n, size_t size)
{
    if (size && n > (size_t)-1 / size)
        return NULL;
    return ut__alloc(ctx, n * size);
}

void *ut__realloc(ut_context *ctx, void *p, size_t n)
{
    unsigned char *base, *q;
    size_t old;
    if (!p)
        return ut__alloc(ctx, n);
    if (!n)
        n = 1;
    base = (unsigned char *)p - MEM_HDR;
    memcpy(&old, base, sizeof old);
    if (n > (size_t)-1 - MEM_HDR || (n > old && !mem_reserve(ctx, n - old)))
        return NULL;
    if (!(q = ctx->alloc.realloc_fn(base, n + MEM_HDR, ctx->alloc.user))) {
        if (n > old)
            ctx->mem_live -= n - old;
        return NULL;
    }
    if (n < old)
        ctx->mem_live -= old - n;
    memcpy(q, &n, sizeof n);
    return q + MEM_HDR;
}

void ut__free(ut_context *ctx, void *p)
{
    unsigned char *base;
    size_t n;
    if (!p)
        return;
    base = (unsigned char *)p - MEM_HDR;
    memcpy(&n, base, sizeof n);
    ctx->mem_live -= n;
    if (!spare_keep(ctx, base, n))
        ctx->alloc.free_fn(base, ctx->alloc.user);
}

static size_t mib_up(size_t bytes)
{
    return bytes / ((size_t)1 << 20) + (bytes % ((size_t)1 << 20) != 0);
}

ut_status ut__mem_check(ut_context *ctx, double bytes, const char *what)
{
    double room = (double)ctx->mem_budget - (double)ctx->mem_live;
    if (bytes <= room)
        return UT_OK;
    ctx->mem_refused = false;
    return ut__fail(ctx, UT_ERR_NOMEM,
                    "%s needs %.0f MiB, and the memory budget of %zu MiB has %.0f MiB free: "
                    "raise it (--max-memory, ut_context_desc.max_memory) or make the job "
                    "smaller", what, ceil(bytes / 1048576.0), mib_up(ctx->mem_budget),
                    floor((room > 0 ? room : 0) / 1048576.0));
}

void ut__mem_refusal_forget(ut_context *ctx)
{
    ctx->mem_refused = false;
}

bool ut__mem_refusal(ut_context *ctx, char *buf, size_t cap)
{
    if (!ctx->mem_refused)
        return false;
    ctx->mem_refused = false;
    snprintf(buf, cap, "needs %zu MiB more with %zu MiB in use, over the memory budget of "
             "%zu MiB: raise it (--max-memory, ut_context_desc.max_memory) or make the job "
             "smaller", mib_up(ctx->mem_refused_ask), mib_up(ctx->mem_refused_live),
             mib_up(ctx->mem_budget));
    return true;
}

/* A number from the first line of a file ("max" or unreadable: 0). */
static size_t file_number(const char *path)
{
    FILE *f = fopen(path, "r");
    unsigned long long v = 0;
    if (f) {
        if (fscanf(f, "%llu", &v) != 1)
            v = 0;
        fclose(f);
    }
    return v > (size_t)-1 ? (size_t)-1 : (size_t)v;
}

size_t ut__mem_default_budget(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    size_t avail = (size_t)-1, cg;
    struct rlimit rl;
    if (pages > 0 && page > 0 && (double)pages * (double)page < (double)(size_t)-1)
        avail = (size_t)pages * (size_t)page;
    if ((cg = file_number("/sys/fs/cgroup/memory.max")) != 0 && cg < avail)
        avail = cg;
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY &&
        (double)rl.rlim_cur < (double)avail)
        avail = (size_t)rl.rlim_cur;
    if (avail == (size_t)-1)
        return (size_t)4 << 30;
    avail /= 2;
    return avail < ((size_t)64 << 20) ? (size_t)64 << 20 : avail;
}

ut_status ut_context_memory(const ut_context *ctx, ut_memory_info *out)
{
    if (!ctx || !out)
        return UT_ERR_ARG;
    out->live = ctx->mem_live;
    out->peak = ctx->mem_peak;
    out->budget = ctx->mem_budget;
    return UT_OK;
}

void ut_context_reset_peak(ut_context *ctx)
{
    if (ctx)
        ctx->mem_peak = ctx->mem_live;
}
