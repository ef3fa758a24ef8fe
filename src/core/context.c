/* src/core/context.c: context creation, allocation hooks, features, clocks. */
#define _POSIX_C_SOURCE 200809L
#include "core.h"
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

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
            d.allocator.alloc_fn = ut__sys_alloc;
            d.allocator.realloc_fn = ut__sys_realloc;
            d.allocator.free_fn = ut__sys_free;
            d.allocator.user = NULL;
        }
    }
    if (d.threads < 0 || d.threads > 256 || d.cl_device < 0)
        return UT_ERR_RANGE;
    ctx = d.allocator.alloc_fn(sizeof *ctx, d.allocator.user);
    if (!ctx)
        return UT_ERR_NOMEM;
    memset(ctx, 0, sizeof *ctx);
    ctx->alloc = d.allocator;
    ctx->threads = d.threads ? d.threads : core_count();
    ctx->log_fn = d.log_fn;
    ctx->log_user = d.log_user;
    ctx->cl_device = d.cl_device;
    ctx->mem_budget = d.max_memory ? d.max_memory : ut__mem_default_budget();
    if (d.cl_cache_dir && *d.cl_cache_dir &&
        !(ctx->cl_cache_dir = ut__strdup(ctx, d.cl_cache_dir))) {
        ctx->alloc.free_fn(ctx, ctx->alloc.user);
        return UT_ERR_NOMEM;
    }
    *out = ctx;
    return UT_OK;
}

void ut_context_destroy(ut_context *ctx)
{
    int i;
    if (!ctx)
        return;
    for (i = 0; i < UT__EXT_SLOTS; i++)
        if (ctx->ext[i].cls && ctx->ext[i].state)
            ctx->ext[i].cls->destroy(ctx, ctx->ext[i].state);
    ut__pool_destroy(ctx);
    for (i = 0; i < UT__KEEP_SLOTS; i++)
        ut__free(ctx, ctx->keep[i].p);
    ut__free(ctx, ctx->cl_cache_dir);
    ut__spare_release(ctx);
    ctx->alloc.free_fn(ctx, ctx->alloc.user);
}

int ut_context_threads(const ut_context *ctx)
{
    return ctx ? ctx->threads : 1;
}

char *ut__strdup(ut_context *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = ut__alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* The slot kept for tag, or NULL. */
static ut__keep *keep_find(ut_context *ctx, const ut__keep_tag *tag)
{
    int i;
    for (i = 0; i < UT__KEEP_SLOTS; i++)
        if (ctx->keep[i].tag == tag)
            return &ctx->keep[i];
    return NULL;
}

/* The slot kept for tag, else a free one given to tag, else NULL. */
static ut__keep *keep_slot(ut_context *ctx, const ut__keep_tag *tag)
{
    ut__keep *k = keep_find(ctx, tag);
    if (!k && (k = keep_find(ctx, NULL)) != NULL) {
        k->tag = tag;
        k->p = NULL;
        k->bytes = 0;
    }
    return k;
}

void *ut__keep_take(ut_context *ctx, const ut__keep_tag *tag, size_t *bytes)
{
    ut__keep *k = keep_find(ctx, tag);
    void *p = k ? k->p : NULL;
    *bytes = p ? k->bytes : 0;
    if (k) {                          /* the slot is free until the block comes back */
        k->tag = NULL;
        k->p = NULL;
        k->bytes = 0;
    }
    return p;
}

void ut__keep_give(ut_context *ctx, const ut__keep_tag *tag, void *p, size_t bytes)
{
    ut__keep *k;
    if (!p)                           /* nothing new (a render that took none) */
        return;
    if (!(k = keep_slot(ctx, tag))) {
        ut__free(ctx, p);
        return;
    }
    if (p == k->p)
        return;
    ut__free(ctx, k->p);
    k->p = p;
    k->bytes = bytes;
}

void *ut__keep_arena(ut_context *ctx, const ut__keep_tag *tag, size_t bytes)
{
    ut__keep *k = keep_slot(ctx, tag);
    if (!k)
        return NULL;
    if (!k->p || bytes > k->bytes) {
        size_t cap = bytes + bytes / 4;     /* room for a somewhat larger next frame */
        void *p = ut__alloc(ctx, cap >= bytes ? cap : bytes);
        if (!p)
            return NULL;
        ut__free(ctx, k->p);
        k->p = p;
        k->bytes = cap >= bytes ? cap : bytes;
    }
    return k->p;
}

void *ut__keep_find(const ut_context *ctx, const char *what)
{
    int i;
    for (i = 0; i < UT__KEEP_SLOTS; i++)
        if (ctx->keep[i].tag && !strcmp(ctx->keep[i].tag->what, what))
            return ctx->keep[i].p;
    return NULL;
}

/* Frees every kept block over `over` bytes; returns whether any was freed. */
static bool keep_free_over(ut_context *ctx, size_t over, bool any_size)
{
    bool freed = false;
    int i;
    for (i = 0; i < UT__KEEP_SLOTS; i++)
        if (ctx->keep[i].p && (any_size || ctx->keep[i].bytes > over)) {
            ut__free(ctx, ctx->keep[i].p);
            ctx->keep[i].tag = NULL;
            ctx->keep[i].p = NULL;
            ctx->keep[i].bytes = 0;
            freed = true;
        }
    return freed;
}

void ut__keep_trim(ut_context *ctx)
{
    (void)keep_free_over(ctx, UT__KEEP_MAX, false);
}

bool ut__keep_drop(ut_context *ctx)
{
    return keep_free_over(ctx, 0, true);
}

bool ut__keep_any(const ut_context *ctx)
{
    int i;
    for (i = 0; i < UT__KEEP_SLOTS; i++)
        if (ctx->keep[i].p)
            return true;
    return false;
}

void *ut__ext_get(const ut_context *ctx, const ut__ext_class *cls)
{
    int i;
    for (i = 0; i < UT__EXT_SLOTS; i++)
        if (ctx->ext[i].cls == cls)
            return ctx->ext[i].state;
    return NULL;
}

ut_status ut__ext_set(ut_context *ctx, const ut__ext_class *cls, void *state)
{
    int i, free_slot = -1;
    for (i = 0; i < UT__EXT_SLOTS; i++) {
        if (ctx->ext[i].cls == cls) {
            void *old = ctx->ext[i].state;
            ctx->ext[i].state = NULL;
            if (old && old != state)
                cls->destroy(ctx, old);
            ctx->ext[i].state = state;
            if (!state)
                ctx->ext[i].cls = NULL;
            return UT_OK;
        }
        if (!ctx->ext[i].cls && free_slot < 0)
            free_slot = i;
    }
    if (!state)
        return UT_OK;
    if (free_slot < 0) {
        cls->destroy(ctx, state);
        return ut__nomem(ctx, cls->name);
    }
    ctx->ext[free_slot].cls = cls;
    ctx->ext[free_slot].state = state;
    return UT_OK;
}

void ut__test_switch(ut_context *ctx, const char *name, bool on)
{
    int i, free_slot = -1;
    for (i = 0; i < UT__TEST_SWITCHES; i++) {
        if (ctx->test_off[i] && !strcmp(ctx->test_off[i], name)) {
            if (on)
                ctx->test_off[i] = NULL;
            return;
        }
        if (!ctx->test_off[i] && free_slot < 0)
            free_slot = i;
    }
    if (!on && free_slot >= 0)
        ctx->test_off[free_slot] = name;
}

bool ut__test_off(const ut_context *ctx, const char *name)
{
    int i;
    for (i = 0; i < UT__TEST_SWITCHES; i++)
        if (ctx->test_off[i] && !strcmp(ctx->test_off[i], name))
            return true;
    return false;
}

ut_status ut__grow_to(ut_context *ctx, void **p, size_t *cap, size_t need, size_t elem)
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
    case UT_FEATURE_ASSIMP:
#ifdef UT_HAVE_ASSIMP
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
    case UT_FEATURE_ASSIMP: return "libassimp-dev";
    }
    return "?";
}

const char *ut_version(void) { return UT_VERSION_STRING; }

int ut_version_number(void)
{
    return UT_VERSION_MAJOR * 10000 + UT_VERSION_MINOR * 100 + UT_VERSION_PATCH;
}
