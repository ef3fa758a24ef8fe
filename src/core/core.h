/* src/core/core.h: library-internal core: the context struct, allocation through the hooks,
 * error recording, growable arrays and the worker pool.  Never installed. */
#ifndef UT_SRC_CORE_H
#define UT_SRC_CORE_H
#include "utah/core.h"
#include <stdarg.h>

#define UT__ERR_CAP 1024

/* Small functions of hot loops that -O2 leaves as calls inside their larger callers: forced
 * inline where the compiler takes the attribute (GCC, clang), a plain hint elsewhere; and a
 * rarely taken path kept out of line. */
#if defined(__GNUC__)
#define UT__INLINE inline __attribute__((always_inline))
#define UT__COLD __attribute__((noinline, cold))
#else
#define UT__INLINE inline
#define UT__COLD
#endif

typedef struct ut__pool ut__pool;

/* Scratch kept across renders (ut__keep_arena, ut__keep_take / ut__keep_give): a render's
 * large arrays, which would otherwise come back as fresh pages to fault in every frame
 * whenever the C library returns freed memory to the system.  ut_render frees the blocks
 * over UT__KEEP_MAX as it returns (ut__keep_trim). */
#define UT__KEEP_CL_N 4          /* the OpenCL engine's slots (ut__cl_arena) */
enum { UT__KEEP_TRIS = 0,        /* render.c: the prepared triangles (pr->tris) */
       UT__KEEP_CHUNKS,          /* render.c: the prepared triangles' per-chunk arrays */
       UT__KEEP_CORNERS,         /* ray/trace.c: the --spd corner colours */
       UT__KEEP_CL,              /* .. UT__KEEP_CL + UT__KEEP_CL_N - 1: src/cl */
       UT__KEEP_N = UT__KEEP_CL + UT__KEEP_CL_N };
#define UT__KEEP_MAX ((size_t)256 << 20)

struct ut_context {
    ut_allocator alloc;
    int          threads;              /* resolved: >= 1 */
    void       (*log_fn)(void *user, const char *line);
    void        *log_user;
    char         err[UT__ERR_CAP];
    ut__pool    *pool;                 /* created on first parallel call */
    struct ut__cl *cl;                 /* OpenCL state, created on the first --engine cl
                                          render (src/cl/cl.c) */
    void       (*cl_free)(ut_context *ctx);   /* set with cl: releases it */
    bool         test_no_corner_cache;  /* test hook (ut__test_corner_cache): renders
                                           compute every corner (src/render/render.c) */
    bool         test_no_wide;         /* test hook (ut__test_wide_raster): the float
                                          rasterizer keeps to its SSE2 rows */
    bool         test_no_immediate;    /* test hook (ut__test_immediate): one-thread
                                          renders bin into bands as others do */
    void        *keep[UT__KEEP_N];     /* scratch kept across renders, or NULL */
    size_t       keep_bytes[UT__KEEP_N];
};

/* Test hook: on = false makes ctx's renders skip the corner cache, so that a test can
 * compare images made with and without it. */
void ut__test_corner_cache(ut_context *ctx, bool on);
/* Test hook: on = false keeps ctx's float rasterization off its AVX-512 rows
 * (src/raster/rast.c), so that a test can compare the two; ut__raster_wide() says whether
 * this build and CPU have them at all. */
void ut__test_wide_raster(ut_context *ctx, bool on);
/* Test hook: on = false makes ctx's one-thread renders draw through the bands
 * (ut__raster_draw) instead of immediately (ut__raster_imm_*, src/render/render.c). */
void ut__test_immediate(ut_context *ctx, bool on);
bool ut__raster_wide(void);

/* Allocation through ctx's hooks.  ut__calloc checks n * size for overflow and zeroes. */
void *ut__alloc(ut_context *ctx, size_t n);
void *ut__calloc(ut_context *ctx, size_t n, size_t size);
void *ut__realloc(ut_context *ctx, void *p, size_t n);
/* n * size bytes, overflow-checked, NOT zeroed (for buffers that are filled before use). */
void *ut__alloc_array(ut_context *ctx, size_t n, size_t size);
void  ut__free(ut_context *ctx, void *p);
char *ut__strdup(ut_context *ctx, const char *s);

/* Slot's block, at least bytes long (replaced by a new one, contents lost, when shorter),
 * staying in the slot for the next render; NULL when it cannot be had.  Its contents are
 * whatever was last written there. */
void *ut__keep_arena(ut_context *ctx, int slot, size_t bytes);
/* For an array that grows by ut__grow: the block kept in slot (NULL and *bytes 0 when
 * there is none), now the caller's, the slot empty until ut__keep_give hands it (or its
 * reallocation, bytes long) back.  Giving NULL (a render that took nothing, or lost what
 * it took) or the slot's own block changes nothing; otherwise what the slot held is freed. */
void *ut__keep_take(ut_context *ctx, int slot, size_t *bytes);
void  ut__keep_give(ut_context *ctx, int slot, void *p, size_t bytes);
/* Frees every kept block over UT__KEEP_MAX. */
void  ut__keep_trim(ut_context *ctx);

/* Record a message on ctx (printf format), hand it to the log hook, return st. */
ut_status ut__fail(ut_context *ctx, ut_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
ut_status ut__vfail(ut_context *ctx, ut_status st, const char *fmt, va_list ap);
/* UT_ERR_NOMEM with a message naming what was being allocated. */
ut_status ut__nomem(ut_context *ctx, const char *what);
void      ut__clear_error(ut_context *ctx);

/* Make room for need elements of size elem in *p (capacity *cap, grown geometrically).
 * On failure *p and *cap are untouched and UT_ERR_NOMEM is recorded. */
ut_status ut__grow(ut_context *ctx, void **p, size_t *cap, size_t need, size_t elem);

/* Run fn(user, i, worker) for i in [0, n) on up to `threads` workers (0: the context's);
 * worker in [0, threads) names the thread running the item (for per-thread scratch).  Items
 * are handed out in order; fn must write only to state of item i (and its worker's
 * scratch), so results do not depend on the thread count.  Runs on the calling thread alone
 * when threads <= 1 or n <= 1.  Allocation hooks are never called from workers. */
typedef void (*ut__task_fn)(void *user, size_t i, int worker);
ut_status ut__parallel_for(ut_context *ctx, int threads, size_t n, ut__task_fn fn, void *user);
/* The same, calling progress(progress_user, done, n) on the CALLING thread after each item
 * it finishes (done counts the items finished by all threads so far). */
typedef void (*ut__progress_fn)(void *user, size_t done, size_t n);
ut_status ut__parallel_for_progress(ut_context *ctx, int threads, size_t n, ut__task_fn fn,
                                    void *user, ut__progress_fn progress, void *progress_user);
void      ut__pool_destroy(ut_context *ctx);

/* Monotonic wall-clock milliseconds. */
double ut__now_ms(void);

/* Case-insensitive comparison of the extension of path (without the dot) with ext. */
bool ut__has_ext(const char *path, const char *ext);
#endif
