/* test/counting.h: a counting allocator for ut_context_desc.allocator, without cmocka, so that
 * the unit tests (through helpers.h) and the bench programs (bench_soak.c) share it.  Safe
 * from worker threads (one mutex).  It keeps the blocks and bytes live (live_bytes counts what
 * was asked for; peak_bytes its largest value) and injects failures: once armed with
 * fail_at = N > 0, the N-th allocation call after th_counting_arm (alloc_fn, or realloc_fn
 * growing or moving a block) returns NULL and sets failed; every other call succeeds. */
#ifndef UT_TEST_COUNTING_H
#define UT_TEST_COUNTING_H
#include "utah.h"
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

typedef struct th_counting {
    pthread_mutex_t lock;
    long   calls, fail_at;
    bool   failed;
    long   live;
    size_t live_bytes, peak_bytes;
} th_counting;

/* Each block carries its size in front, in a header aligned for any type. */
typedef union th_block { size_t n; long double ld; void *p; long long ll; } th_block;

static inline bool th__counting_fails(th_counting *c)
{
    if (c->fail_at > 0 && ++c->calls == c->fail_at) {
        c->failed = true;
        return true;
    }
    return false;
}

static inline void th__counting_add(th_counting *c, long blocks, size_t plus, size_t minus)
{
    c->live += blocks;
    c->live_bytes = c->live_bytes + plus - minus;
    if (c->live_bytes > c->peak_bytes)
        c->peak_bytes = c->live_bytes;
}

static inline void *th__counting_alloc(size_t n, void *user)
{
    th_counting *c = user;
    th_block *b = NULL;
    pthread_mutex_lock(&c->lock);
    if (!th__counting_fails(c) && n <= (size_t)-1 - sizeof *b && (b = malloc(sizeof *b + n))) {
        b->n = n;
        th__counting_add(c, 1, n, 0);
    }
    pthread_mutex_unlock(&c->lock);
    return b ? b + 1 : NULL;
}

static inline void *th__counting_realloc(void *p, size_t n, void *user)
{
    th_counting *c = user;
    th_block *old = p ? (th_block *)p - 1 : NULL, *b = NULL;
    size_t was;
    if (!p)
        return th__counting_alloc(n, user);
    pthread_mutex_lock(&c->lock);
    was = old->n;
    if ((n <= was || !th__counting_fails(c)) && n <= (size_t)-1 - sizeof *b &&
        (b = realloc(old, sizeof *b + n))) {
        b->n = n;
        th__counting_add(c, 0, n, was);
    }
    pthread_mutex_unlock(&c->lock);
    return b ? b + 1 : NULL;
}

static inline void th__counting_free(void *p, void *user)
{
    th_counting *c = user;
    th_block *b = p ? (th_block *)p - 1 : NULL;
    if (!b)
        return;
    pthread_mutex_lock(&c->lock);
    th__counting_add(c, -1, 0, b->n);
    pthread_mutex_unlock(&c->lock);
    free(b);
}

/* Zero counters, nothing armed; false if the mutex could not be made. */
static inline bool th_counting_init(th_counting *c)
{
    memset(c, 0, sizeof *c);
    return pthread_mutex_init(&c->lock, NULL) == 0;
}

static inline void th_counting_fini(th_counting *c) { pthread_mutex_destroy(&c->lock); }

/* calls = 0 and failed = false; fail_at 0 disarms (failed is then kept). */
static inline void th_counting_arm(th_counting *c, long fail_at)
{
    pthread_mutex_lock(&c->lock);
    c->calls = 0;
    c->fail_at = fail_at;
    if (fail_at > 0)
        c->failed = false;
    pthread_mutex_unlock(&c->lock);
}

/* A context description of `threads` worker threads on c's hooks. */
static inline ut_context_desc th_counting_desc(th_counting *c, int threads)
{
    ut_context_desc d;
    memset(&d, 0, sizeof d);
    d.threads = threads;
    d.allocator.alloc_fn = th__counting_alloc;
    d.allocator.realloc_fn = th__counting_realloc;
    d.allocator.free_fn = th__counting_free;
    d.allocator.user = c;
    return d;
}

/* Blocks live, and *bytes (may be NULL) their bytes, read under the lock. */
static inline long th_counting_live(th_counting *c, size_t *bytes)
{
    long live;
    pthread_mutex_lock(&c->lock);
    live = c->live;
    if (bytes)
        *bytes = c->live_bytes;
    pthread_mutex_unlock(&c->lock);
    return live;
}
#endif
