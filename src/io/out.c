/* src/io/out.c: atomic output files (DESIGN.md: "an output file is written to a temporary name
 * and renamed at the end").  The temporary lives beside the target, "<dir>/.<base>.tmp-XXXXXX",
 * so the final rename(2) stays inside one file system and is atomic; until then an existing
 * target is untouched, and on any failure the temporary is removed. */
#define _POSIX_C_SOURCE 200809L
#include "io.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* The process umask, read without changing it where /proc allows (umask(2) can only be read
 * by setting it, which races with other threads creating files); elsewhere the set-and-restore
 * fallback is used. */
static mode_t current_umask(void)
{
    FILE *fp = fopen("/proc/self/status", "r");
    char line[256];
    mode_t m;
    if (fp) {
        while (fgets(line, sizeof line, fp)) {
            unsigned long v;
            char *end;
            if (strncmp(line, "Umask:", 6) != 0)
                continue;
            v = strtoul(line + 6, &end, 8);
            if (end != line + 6 && v <= 0777) {
                fclose(fp);
                return (mode_t)v;
            }
            break;
        }
        fclose(fp);
    }
    m = umask(022);
    umask(m);
    return m;
}

static ut_status out_fail(ut_context *ctx, const char *path, int err)
{
    return ut__fail(ctx, UT_ERR_IO, "%s: cannot write: %s", path, strerror(err));
}

static void out_free(ut__outfile *of)
{
    ut__free(of->ctx, of->path);
    ut__free(of->ctx, of->tmp);
    of->path = of->tmp = NULL;
}

ut_status ut__out_open(ut_context *ctx, const char *path, ut__outfile *of)
{
    const char *slash, *base;
    size_t dir_len, n;
    int fd, e;
    memset(of, 0, sizeof *of);
    of->ctx = ctx;
    if (!path || !path[0])
        return ut__fail(ctx, UT_ERR_ARG, "output path is empty");
    slash = strrchr(path, '/');
    base = slash ? slash + 1 : path;
    if (!base[0] || !strcmp(base, ".") || !strcmp(base, ".."))
        return ut__fail(ctx, UT_ERR_IO, "%s: cannot write: is a directory", path);
    dir_len = slash ? (size_t)(slash - path) + 1 : 0;        /* keeps the '/' */
    n = strlen(path) + sizeof ".tmp-XXXXXX" + 1;
    of->path = ut__strdup(ctx, path);
    of->tmp = ut__alloc(ctx, n);
    if (!of->path || !of->tmp) {
        out_free(of);
        return ut__fail(ctx, UT_ERR_NOMEM, "%s: out of memory allocating the temporary name",
                        path);
    }
    memcpy(of->tmp, path, dir_len);
    snprintf(of->tmp + dir_len, n - dir_len, ".%s.tmp-XXXXXX", base);
    fd = mkstemp(of->tmp);
    if (fd < 0) {
        e = errno;
        out_free(of);
        return out_fail(ctx, path, e);
    }
    /* mkstemp creates 0600; give the file the mode open(2) would give a new one. */
    if (fchmod(fd, 0666 & ~current_umask()) != 0 || !(of->fp = fdopen(fd, "wb"))) {
        e = errno;
        close(fd);
        remove(of->tmp);
        out_free(of);
        return out_fail(ctx, path, e);
    }
    return UT_OK;
}

ut_status ut__out_commit(ut__outfile *of)
{
    int e = 0;
    if (!of->fp || !of->tmp)
        return ut__fail(of->ctx, UT_ERR_ARG, "%s: output file is not open",
                        of->path ? of->path : "?");
    /* A full disk often shows only at the flush or the close: check each step. */
    errno = 0;
    if (fflush(of->fp) != 0 || ferror(of->fp))
        e = errno ? errno : EIO;
    if (fclose(of->fp) != 0 && !e)
        e = errno ? errno : EIO;
    of->fp = NULL;
    if (!e && rename(of->tmp, of->path) != 0)
        e = errno;
    if (e) {
        ut_status st = out_fail(of->ctx, of->path, e);
        remove(of->tmp);
        out_free(of);
        return st;
    }
    out_free(of);
    return UT_OK;
}

void ut__out_abort(ut__outfile *of)
{
    if (of->fp)
        fclose(of->fp);
    of->fp = NULL;
    if (of->tmp)
        remove(of->tmp);
    out_free(of);
}
