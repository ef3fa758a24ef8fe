/* src/core/error.c: the sticky per-context error message and status names. */
#include "core.h"
#include <stdio.h>
#include <string.h>

const char *ut_status_name(ut_status st)
{
    switch (st) {
    case UT_OK: return "UT_OK";
    case UT_ERR_ARG: return "UT_ERR_ARG";
    case UT_ERR_PARSE: return "UT_ERR_PARSE";
    case UT_ERR_NOMEM: return "UT_ERR_NOMEM";
    case UT_ERR_RANGE: return "UT_ERR_RANGE";
    case UT_ERR_UNSUPPORTED: return "UT_ERR_UNSUPPORTED";
    case UT_ERR_IO: return "UT_ERR_IO";
    case UT_ERR_CANCELLED: return "UT_ERR_CANCELLED";
    }
    return "UT_ERR_UNKNOWN";
}

ut_status ut__vfail(ut_context *ctx, ut_status st, const char *fmt, va_list ap)
{
    char msg[UT__ERR_CAP], why[400];
    if (!ctx)
        return st;
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (st == UT_ERR_NOMEM && ut__mem_refusal(ctx, why, sizeof why)) {
        size_t n = strlen(msg);
        snprintf(msg + n, sizeof msg - n, " (%s)", why);
    }
    if (!ctx->err_pending) {          /* the first failure since the last read is kept */
        memcpy(ctx->err, msg, sizeof msg);
        ctx->err_pending = true;
    }
    if (ctx->log_fn)
        ctx->log_fn(ctx->log_user, msg);
    return st;
}

ut_status ut__fail(ut_context *ctx, ut_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    st = ut__vfail(ctx, st, fmt, ap);
    va_end(ap);
    return st;
}

ut_status ut__nomem(ut_context *ctx, const char *what)
{
    char why[400];
    if (ctx && ut__mem_refusal(ctx, why, sizeof why))
        return ut__fail(ctx, UT_ERR_NOMEM, "%s %s", what, why);
    return ut__fail(ctx, UT_ERR_NOMEM, "out of memory allocating %s", what);
}

const char *ut__error_peek(const ut_context *ctx)
{
    return ctx && ctx->err_pending ? ctx->err : "";
}

void ut__error_take(ut_context *ctx, char *buf, size_t cap)
{
    const char *m = ut__error_peek(ctx);
    size_t n = strlen(m);
    if (cap == 0)
        return;
    if (n >= cap)
        n = cap - 1;
    memcpy(buf, m, n);
    buf[n] = '\0';
    if (ctx)
        ctx->err_pending = false;
}

void ut__error_drop(ut_context *ctx)
{
    if (ctx)
        ctx->err_pending = false;
}

bool ut__error_pending(const ut_context *ctx)
{
    return ctx && ctx->err_pending;
}

void ut_clear_error(ut_context *ctx)
{
    if (ctx) {
        ctx->err[0] = '\0';
        ctx->err_pending = false;
    }
}

const char *ut_last_error(ut_context *ctx)
{
    if (!ctx)
        return "no context";
    ctx->err_pending = false;         /* read: the next failure records its own message */
    return ctx->err;
}
