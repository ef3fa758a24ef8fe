/* src/io/out.c: atomic output files (DESIGN.md: "an output file is written to a temporary name
 * and renamed at the end").  The temporary lives beside the target, "<dir>/.<base>.tmp-XXXXXX"
 * (the base shortened so that the name fits the directory's NAME_MAX), so the final rename(2)
 * stays inside one file system and is atomic; until then an existing target is untouched, and
 * on any failure the temporary is removed.  A replaced file keeps its permission bits; one
 * that is not writable is replaced only when the caller forces it. */
#define _POSIX_C_SOURCE 200809L
#include "io.h"
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

/* ".tmp-XXXXXX" and the leading dot: what the temporary adds to the base name */
#define TMP_SUFFIX ".tmp-XXXXXX"
#define TMP_EXTRA (sizeof TMP_SUFFIX)          /* the suffix, and the dot in front */
/* NAME_MAX where pathconf cannot say (POSIX file systems and Linux's all allow 255) */
#define NAME_MAX_FALLBACK 255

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

/* mkstemp on of->tmp, and the hook told of the file (w's temp_fn, if any) with the calling
 * thread's signals blocked from before the file exists until the hook returns: a handler that
 * removes the temporary it was told of never runs while the file exists untold. */
static int create_temp(ut__outfile *of, const ut_write_opts *w)
{
    sigset_t all, old;
    bool hook = w && w->temp_fn;
    int fd, e, masked = 0;
    if (hook) {
        sigfillset(&all);
        masked = pthread_sigmask(SIG_BLOCK, &all, &old) == 0;
    }
    fd = mkstemp(of->tmp);
    e = errno;
    if (fd >= 0 && hook) {
        of->temp_fn = w->temp_fn;
        of->temp_user = w->temp_user;
        of->temp_fn(of->temp_user, of->tmp);
    }
    if (masked)
        pthread_sigmask(SIG_SETMASK, &old, NULL);
    errno = e;
    return fd;
}

static ut_status out_fail(ut_context *ctx, const char *path, int err)
{
    return ut__fail(ctx, UT_ERR_IO, "%s: cannot write: %s", path, strerror(err));
}

static void out_free(ut__outfile *of)
{
    ut__free(of->ctx, of->path);
    ut__free(of->ctx, of->tmp);
    ut__free(of->ctx, of->buf);                /* fp is closed by now */
    of->path = of->tmp = of->buf = NULL;
}

/* The temporary is gone (renamed or removed): tell the caller's hook. */
static void temp_gone(ut__outfile *of)
{
    if (of->temp_fn)
        of->temp_fn(of->temp_user, NULL);
}

/* NAME_MAX of the directory dir ("" for the current one). */
static size_t name_max(const char *dir)
{
    long v;
    errno = 0;
    v = pathconf(dir[0] ? dir : ".", _PC_NAME_MAX);
    return v > (long)TMP_EXTRA && v < 65536 ? (size_t)v : NAME_MAX_FALLBACK;
}

/* An existing regular file at path: its permission bits into *mode, and whether it may be
 * replaced (writable for this user and, since root may write anything, with a write bit for
 * someone).  *exists is false when there is no such file. */
static void existing_file(const char *path, bool *exists, mode_t *mode, bool *writable)
{
    struct stat sb;
    *exists = stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
    *mode = *exists ? sb.st_mode & 0777 : 0;
    *writable = !*exists || ((sb.st_mode & 0222) && access(path, W_OK) == 0);
}

ut_status ut__out_open(ut_context *ctx, const char *path, const ut_write_opts *w,
                       ut__outfile *of)
{
    const char *slash, *base;
    size_t dir_len, n, keep, max;
    bool exists, writable;
    mode_t old_mode, mode;
    int fd, e;
    memset(of, 0, sizeof *of);
    of->ctx = ctx;
    if (!path || !path[0])
        return ut__fail(ctx, UT_ERR_ARG, "output path is empty");
    slash = strrchr(path, '/');
    base = slash ? slash + 1 : path;
    if (!base[0] || !strcmp(base, ".") || !strcmp(base, ".."))
        return ut__fail(ctx, UT_ERR_IO, "%s: cannot write: is a directory", path);
    existing_file(path, &exists, &old_mode, &writable);
    if (!writable && !(w && w->force))
        return ut__fail(ctx, UT_ERR_IO, "%s: not replaced: the file is not writable (force "
                        "replaces it)", path);
    dir_len = slash ? (size_t)(slash - path) + 1 : 0;        /* keeps the '/' */
    keep = strlen(base);
    n = dir_len + keep + TMP_EXTRA + 1;
    of->path = ut__strdup(ctx, path);
    of->tmp = ut__alloc(ctx, n);
    if (!of->path || !of->tmp) {
        out_free(of);
        return ut__fail(ctx, UT_ERR_NOMEM, "%s: out of memory allocating the temporary name",
                        path);
    }
    /* ".<base>.tmp-XXXXXX" within NAME_MAX: the base cut (at a UTF-8 character boundary)
     * when it is too long; the random part keeps names apart */
    memcpy(of->tmp, path, dir_len);
    of->tmp[dir_len] = '\0';
    max = name_max(of->tmp);
    if (keep + TMP_EXTRA > max) {
        keep = max - TMP_EXTRA;
        while (keep > 0 && ((unsigned char)base[keep] & 0xC0) == 0x80)
            keep--;
    }
    snprintf(of->tmp + dir_len, n - dir_len, ".%.*s" TMP_SUFFIX, (int)keep, base);
    fd = create_temp(of, w);
    if (fd < 0) {
        e = errno;
        out_free(of);
        return out_fail(ctx, path, e);
    }
    /* mkstemp creates 0600.  A new file gets the mode open(2) would give it; a replaced one
     * its old mode, with the owner's write bit until the commit (the EXR writer opens the
     * temporary again by name). */
    of->keep_mode = exists;
    of->mode = (unsigned)old_mode;
    mode = exists ? old_mode | S_IWUSR : 0666 & ~current_umask();
    if (fchmod(fd, mode) != 0 || !(of->fp = fdopen(fd, "wb"))) {
        e = errno;
        close(fd);
        remove(of->tmp);
        temp_gone(of);
        out_free(of);
        return out_fail(ctx, path, e);
    }
    /* A larger buffer than stdio's (a block of the file system): without memory for it the
     * same bytes go out through stdio's own. */
    of->buf = ut__alloc(ctx, UT__OUT_BUFFER);
    if (of->buf && setvbuf(of->fp, of->buf, _IOFBF, UT__OUT_BUFFER) != 0) {
        ut__free(ctx, of->buf);
        of->buf = NULL;
    }
    if (!of->buf)
        ut__mem_refusal_forget(ctx);           /* no failure to explain: stdio's buffer */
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
    if (!e && of->keep_mode && fchmod(fileno(of->fp), (mode_t)of->mode) != 0)
        e = errno;
    if (fclose(of->fp) != 0 && !e)
        e = errno ? errno : EIO;
    of->fp = NULL;
    if (!e && rename(of->tmp, of->path) != 0)
        e = errno;
    if (e) {
        ut_status st = out_fail(of->ctx, of->path, e);
        remove(of->tmp);
        temp_gone(of);
        out_free(of);
        return st;
    }
    temp_gone(of);
    out_free(of);
    return UT_OK;
}

void ut__out_abort(ut__outfile *of)
{
    if (of->fp)
        fclose(of->fp);
    of->fp = NULL;
    if (of->tmp) {
        remove(of->tmp);
        temp_gone(of);
    }
    out_free(of);
}
