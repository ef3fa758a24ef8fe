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
    }
    return "UT_ERR_UNKNOWN";
}

ut_status ut__vfail(ut_context *ctx, ut_status st, const char *fmt, va_list ap)
{
    if (!ctx)
        return st;
    vsnprintf(ctx->err, sizeof ctx->err, fmt, ap);
    if (ctx->log_fn)
        ctx->log_fn(ctx->log_user, ctx->err);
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
    return ut__fail(ctx, UT_ERR_NOMEM, "out of memory allocating %s", what);
}

void ut__clear_error(ut_context *ctx)
{
    if (ctx)
        ctx->err[0] = '\0';
}

const char *ut_last_error(const ut_context *ctx)
{
    return ctx ? ctx->err : "no context";
}
