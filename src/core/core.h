/* src/core/core.h: library-internal core: the context struct, allocation through the hooks,
 * error recording, kept scratch, subsystems created on first use, growable arrays and the
 * worker pool.  Never installed. */
#ifndef UT_SRC_CORE_H
#define UT_SRC_CORE_H
#include "utah/core.h"
#include "utah/render.h"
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

/* Scratch kept across renders (ut__keep_arena, ut__keep_take / ut__keep_give): large arrays
 * that would otherwise come back as fresh pages to fault in every frame whenever the C
 * library returns freed memory to the system.  A client names its block by the address of a
 * tag of its own (a static const ut__keep_tag); the context holds up to UT__KEEP_SLOTS of
 * them.  ut__keep_trim (called as ut_render returns) frees the blocks over UT__KEEP_MAX. */
typedef struct ut__keep_tag { const char *what; } ut__keep_tag;
#define UT__KEEP_SLOTS 16
#define UT__KEEP_MAX ((size_t)256 << 20)
typedef struct ut__keep {
    const ut__keep_tag *tag;           /* NULL: a free slot */
    void               *p;
    size_t              bytes;
} ut__keep;

/* A subsystem created on first use and destroyed with the context (the OpenCL state): its
 * class, a static const of the module that owns it, names it and says how to release it. */
typedef struct ut__ext_class {
    const char *name;
    void      (*destroy)(ut_context *ctx, void *state);
} ut__ext_class;
#define UT__EXT_SLOTS 6

/* Test switches: named internal fast paths a test can turn off to compare the results with
 * and without them (ut__test_switch); the module that owns a path documents its name. */
#define UT__TEST_SWITCHES 8

/* Freed blocks the context keeps for its next allocations (memory.c): at most this many. */
#define UT__SPARES 8

struct ut_context {
    ut_allocator alloc;
    int          threads;              /* resolved: >= 1 */
    void       (*log_fn)(void *user, const char *line);
    void        *log_user;
    char         err[UT__ERR_CAP];     /* the first unread failure, or the last one read */
    bool         err_pending;          /* err holds a failure not yet read or cleared */
    int          cl_device;            /* ut_context_desc.cl_device */
    char        *cl_cache_dir;         /* ut_context_desc.cl_cache_dir (a copy), or NULL */
    ut__pool    *pool;                 /* created on first parallel call */
    struct { const ut__ext_class *cls; void *state; } ext[UT__EXT_SLOTS];
    const char  *test_off[UT__TEST_SWITCHES];   /* switched-off paths, by name */
    ut__keep     keep[UT__KEEP_SLOTS];
    bool         cancelled;            /* a render's progress callback asked to stop */
    size_t       mem_budget;           /* bytes; (size_t)-1: none */
    size_t       mem_live, mem_peak;   /* bytes handed out and not freed; their maximum */
    bool         mem_refused;          /* an allocation was refused by the budget ... */
    size_t       mem_refused_ask, mem_refused_live;   /* ... asking this with this live */
    struct { void *base; size_t n; } spare[UT__SPARES];   /* freed blocks kept (memory.c) */
    int          n_spare;
    size_t       spare_bytes;
};

/* Stop handing out the items of parallel loops (a cancelled render): the running ones
 * finish, the rest are skipped, until ut__cancel_reset.  Calling thread only. */
void ut__cancel(ut_context *ctx);
void ut__cancel_reset(ut_context *ctx);

/* Test hook: on = false switches off the fast path `name` for ctx's later calls (so a
 * test can compare the results with and without it); on = true switches it back.  name
 * must be a string constant (it is kept, not copied). */
void ut__test_switch(ut_context *ctx, const char *name, bool on);
/* Whether the path `name` is switched off on ctx. */
bool ut__test_off(const ut_context *ctx, const char *name);

/* The state of subsystem cls on ctx, or NULL when it has not been created. */
void *ut__ext_get(const ut_context *ctx, const ut__ext_class *cls);
/* Make state (NULL: none) the state of cls on ctx, destroying the one it replaces.
 * UT_ERR_NOMEM when every slot is taken by another class (state is then destroyed). */
ut_status ut__ext_set(ut_context *ctx, const ut__ext_class *cls, void *state);

/* The default hooks (sysalloc.c): malloc, realloc and free, blocks of 4 MiB and more on
 * 2 MiB boundaries with transparent huge pages advised. */
void *ut__sys_alloc(size_t n, void *user);
void *ut__sys_realloc(void *p, size_t n, void *user);
void  ut__sys_free(void *p, void *user);

/* Allocation through ctx's hooks.  ut__calloc checks n * size for overflow and zeroes. */
void *ut__alloc(ut_context *ctx, size_t n);
void *ut__calloc(ut_context *ctx, size_t n, size_t size);
void *ut__realloc(ut_context *ctx, void *p, size_t n);
/* n * size bytes, overflow-checked, NOT zeroed (for buffers that are filled before use). */
void *ut__alloc_array(ut_context *ctx, size_t n, size_t size);
void  ut__free(ut_context *ctx, void *p);
/* The blocks ctx keeps back to its hooks (ut_context_destroy). */
void  ut__spare_release(ut_context *ctx);
char *ut__strdup(ut_context *ctx, const char *s);

/* The memory budget (memory.c).  ut__mem_check: UT_OK when bytes more fit in the budget,
 * else UT_ERR_NOMEM recorded as "WHAT needs N MiB, and the memory budget of B MiB has F
 * MiB free: ..." (call it before a large allocation whose size is known from a header or
 * the options, so that the job stops before it starts).  ut__mem_refusal: when the
 * budget refused an allocation since the last call, its explanation into buf ("needs N
 * MiB more with L MiB in use, over the memory budget of B MiB: ...") and true.
 * ut__mem_refusal_forget: a refusal that explains nothing (an optional block the caller
 * does without) is not reported later.  ut__mem_default_budget: ut_context_desc.max_memory's
 * default. */
ut_status ut__mem_check(ut_context *ctx, double bytes, const char *what);

/* The origin float positions of a shape of this size around centre are kept relative to:
 * centre when it lies farther out than 1024 times the size (float positions would keep
 * fewer than 14 bits of the shape), else (0, 0, 0), so that shapes near the world origin
 * keep their positions exactly as given.  Meshes (ut__mb_finish) and the tessellations of
 * spheres and cones use it. */
static inline ut_vec3d ut__far_origin(ut_vec3d centre, double size)
{
    double ax = centre.x < 0 ? -centre.x : centre.x, ay = centre.y < 0 ? -centre.y : centre.y;
    double az = centre.z < 0 ? -centre.z : centre.z;
    double d = ax > ay ? (ax > az ? ax : az) : (ay > az ? ay : az);
    ut_vec3d zero = { 0, 0, 0 };
    return d > 1024.0 * size && d >= 1024.0 ? centre : zero;
}
bool      ut__mem_refusal(ut_context *ctx, char *buf, size_t cap);
void      ut__mem_refusal_forget(ut_context *ctx);
size_t    ut__mem_default_budget(void);

/* tag's block, at least bytes long (replaced by a new one, contents lost, when shorter),
 * staying with the context for the next render; NULL when it cannot be had (no memory, or
 * every slot held by other tags).  Its contents are whatever was last written there. */
void *ut__keep_arena(ut_context *ctx, const ut__keep_tag *tag, size_t bytes);
/* For an array that grows by ut__grow: the block kept for tag (NULL and *bytes 0 when
 * there is none), now the caller's, until ut__keep_give hands it (or its reallocation,
 * bytes long) back.  Giving NULL (a render that took nothing, or lost what it took) or the
 * block kept already changes nothing; otherwise what was kept is freed.  A block that
 * finds no free slot is freed. */
void *ut__keep_take(ut_context *ctx, const ut__keep_tag *tag, size_t *bytes);
void  ut__keep_give(ut_context *ctx, const ut__keep_tag *tag, void *p, size_t bytes);
/* The block kept for the tag whose `what` is what (tests), or NULL. */
void *ut__keep_find(const ut_context *ctx, const char *what);
/* Frees every kept block over UT__KEEP_MAX. */
void  ut__keep_trim(ut_context *ctx);
/* Frees every kept block (a render retried as on a fresh context); whether there was one. */
bool  ut__keep_drop(ut_context *ctx);
/* Whether ctx keeps any block. */
bool  ut__keep_any(const ut_context *ctx);

/* Record a failure on ctx (printf format) and return st.  The message is kept only when no
 * failure is pending (unread): the first failure of a chain is the one the caller reads.
 * Every message, kept or not, goes to the log hook. */
ut_status ut__fail(ut_context *ctx, ut_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
ut_status ut__vfail(ut_context *ctx, ut_status st, const char *fmt, va_list ap);
/* UT_ERR_NOMEM with a message naming what was being allocated. */
ut_status ut__nomem(ut_context *ctx, const char *what);
/* The pending message ("" if none), left pending. */
const char *ut__error_peek(const ut_context *ctx);
/* The pending message into buf (cap bytes, NUL-terminated) and no longer pending, for a
 * caller that fails again with it wrapped ("X (included from F:L)"). */
void      ut__error_take(ut_context *ctx, char *buf, size_t cap);
/* Forget a pending failure that the library has handled itself (a fallback taken). */
void      ut__error_drop(ut_context *ctx);
bool      ut__error_pending(const ut_context *ctx);

/* Make room for need elements of size elem in *p (capacity *cap, grown geometrically).
 * On failure *p and *cap are untouched and UT_ERR_NOMEM is recorded. */
ut_status ut__grow_to(ut_context *ctx, void **p, size_t *cap, size_t need, size_t elem);
/* The index of the lowest set bit of m (m != 0). */
static inline int ut__lowest_bit(unsigned m)
{
#ifdef __GNUC__
    return __builtin_ctz(m);
#else
    int i = 0;
    while (!(m & 1u)) {
        m >>= 1;
        i++;
    }
    return i;
#endif
}

/* The hot case (room enough) inline: the readers call it per element. */
static inline ut_status ut__grow(ut_context *ctx, void **p, size_t *cap, size_t need,
                                 size_t elem)
{
    return need <= *cap ? UT_OK : ut__grow_to(ctx, p, cap, need, elem);
}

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

/* What a renderer reports besides its own counters: its setup and drawing times, its peak
 * transient memory and, on the OpenCL engine, the device that ran (owned by the context;
 * NULL: the CPU) and its timings. */
typedef struct ut__report {
    double      setup_ms, render_ms;
    size_t      bytes_allocated;
    const char *engine;
    ut_cl_stats cl;
} ut__report;

/* Monotonic wall-clock milliseconds. */
double ut__now_ms(void);

/* Case-insensitive comparison of the extension of path (without the dot) with ext. */
bool ut__has_ext(const char *path, const char *ext);
#endif
