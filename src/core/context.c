/* src/core/context.c: context creation, allocation hooks, features, clocks. */
#define _POSIX_C_SOURCE 200809L
#include "core.h"
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

static void *def_alloc(size_t n, void *user) { (void)user; return malloc(n); }
static void *def_realloc(void *p, size_t n, void *user) { (void)user; return realloc(p, n); }
static void  def_free(void *p, void *user) { (void)user; free(p); }

static int core_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        return 1;
    return n > 256 ? 256 : (int)n;
}

ut_status ut_context_create(const ut_context_desc *desc, ut_context **out)
{
    ut_context_desc d;
    ut_context *ctx;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    memset(&d, 0, sizeof d);
    if (desc)
        d = *desc;
    {
        int n_hooks = (d.allocator.alloc_fn != NULL) + (d.allocator.realloc_fn != NULL) +
                      (d.allocator.free_fn != NULL);
        if (n_hooks != 0 && n_hooks != 3)
            return UT_ERR_ARG;                /* all three hooks or none */
        if (n_hooks == 0) {
            d.allocator.alloc_fn = def_alloc;
            d.allocator.realloc_fn = def_realloc;
            d.allocator.free_fn = def_free;
            d.allocator.user = NULL;
        }
    }
    if (d.threads < 0 || d.threads > 256)
        return UT_ERR_RANGE;
    ctx = d.allocator.alloc_fn(sizeof *ctx, d.allocator.user);
    if (!ctx)
        return UT_ERR_NOMEM;
    memset(ctx, 0, sizeof *ctx);
    ctx->alloc = d.allocator;
    ctx->threads = d.threads ? d.threads : core_count();
    ctx->log_fn = d.log_fn;
    ctx->log_user = d.log_user;
    *out = ctx;
    return UT_OK;
}

void ut_context_destroy(ut_context *ctx)
{
    int i;
    if (!ctx)
        return;
    if (ctx->cl_free)
        ctx->cl_free(ctx);
    ut__pool_destroy(ctx);
    for (i = 0; i < UT__KEEP_N; i++)
        ut__free(ctx, ctx->keep[i]);
    ctx->alloc.free_fn(ctx, ctx->alloc.user);
}

int ut_context_threads(const ut_context *ctx)
{
    return ctx ? ctx->threads : 1;
}

void *ut__alloc(ut_context *ctx, size_t n)
{
    return ctx->alloc.alloc_fn(n ? n : 1, ctx->alloc.user);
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
    return ctx->alloc.realloc_fn(p, n ? n : 1, ctx->alloc.user);
}

void ut__free(ut_context *ctx, void *p)
{
    if (p)
        ctx->alloc.free_fn(p, ctx->alloc.user);
}

char *ut__strdup(ut_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = ut__alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

void *ut__keep_take(ut_context *ctx, int slot, size_t *bytes)
{
    void *p = ctx->keep[slot];
    *bytes = p ? ctx->keep_bytes[slot] : 0;
    ctx->keep[slot] = NULL;
    ctx->keep_bytes[slot] = 0;
    return p;
}

void ut__keep_give(ut_context *ctx, int slot, void *p, size_t bytes)
{
    if (!p || p == ctx->keep[slot])    /* nothing new (a render that took none) */
        return;
    ut__free(ctx, ctx->keep[slot]);
    ctx->keep[slot] = p;
    ctx->keep_bytes[slot] = bytes;
}

void *ut__keep_arena(ut_context *ctx, int slot, size_t bytes)
{
    if (!ctx->keep[slot] || bytes > ctx->keep_bytes[slot]) {
        size_t cap = bytes + bytes / 4;     /* room for a somewhat larger next frame */
        void *p = ut__alloc(ctx, cap >= bytes ? cap : bytes);
        if (!p)
            return NULL;
        ut__free(ctx, ctx->keep[slot]);
        ctx->keep[slot] = p;
        ctx->keep_bytes[slot] = cap >= bytes ? cap : bytes;
    }
    return ctx->keep[slot];
}

void ut__keep_trim(ut_context *ctx)
{
    int i;
    for (i = 0; i < UT__KEEP_N; i++)
        if (ctx->keep[i] && ctx->keep_bytes[i] > UT__KEEP_MAX) {
            ut__free(ctx, ctx->keep[i]);
            ctx->keep[i] = NULL;
            ctx->keep_bytes[i] = 0;
        }
}

ut_status ut__grow(ut_context *ctx, void **p, size_t *cap, size_t need, size_t elem)
{
    size_t ncap;
    void *np;
    if (need <= *cap)
        return UT_OK;
    ncap = *cap ? *cap : 16;
    while (ncap < need) {
        if (ncap > ((size_t)-1 / 2) / elem)
            return ut__nomem(ctx, "a growing array");
        ncap *= 2;
    }
    if (ncap > (size_t)-1 / elem)
        return ut__nomem(ctx, "a growing array");
    np = ut__realloc(ctx, *p, ncap * elem);
    if (!np)
        return ut__nomem(ctx, "a growing array");
    *p = np;
    *cap = ncap;
    return UT_OK;
}

double ut__now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

bool ut__has_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return false;
    return strcasecmp(dot + 1, ext) == 0;
}

bool ut_feature_available(ut_feature f)
{
    switch (f) {
    case UT_FEATURE_PNG:
#ifdef UT_HAVE_PNG
        return true;
#else
        return false;
#endif
    case UT_FEATURE_EXR:
#ifdef UT_HAVE_EXR
        return true;
#else
        return false;
#endif
    case UT_FEATURE_OPENCL:
#ifdef UT_HAVE_CL
        return true;
#else
        return false;
#endif
    }
    return false;
}

const char *ut_feature_package(ut_feature f)
{
    switch (f) {
    case UT_FEATURE_PNG: return "libpng-dev";
    case UT_FEATURE_EXR: return "libopenexr-dev";
    case UT_FEATURE_OPENCL: return "ocl-icd-opencl-dev opencl-headers pocl-opencl-icd";
    }
    return "?";
}
