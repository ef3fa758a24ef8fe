/* src/core/thread.c: the context's worker pool (POSIX threads), started lazily.
 * ut__parallel_for hands out item indices under a mutex; the caller's thread works too.
 * The workers start with every signal blocked, so a signal sent to the process is taken by
 * one of the caller's threads: a handler of the caller's then runs where the caller can
 * hold it off (ut_write_opts' temp_fn: signals blocked while its temporary is created). */
#define _POSIX_C_SOURCE 200809L
#include "core.h"
#include <pthread.h>
#include <signal.h>

struct ut__pool {
    ut_context     *ctx;
    int             n_workers;
    pthread_t      *workers;
    pthread_mutex_t mu;
    pthread_cond_t  wake, done;
    /* the job in flight */
    ut__task_fn     fn;
    void           *user;
    size_t          n, next, finished;
    int             active;      /* workers allowed on this job */
    unsigned long   generation;
    int             busy;        /* workers numbered so far */
    bool            quit;
};

/* Take items of job `gen` until none is left; a worker that comes late never takes items of
 * a later job (its index may exceed that job's thread count). */
static void run_items(ut__pool *pl, int worker, unsigned long gen, ut__progress_fn progress,
                      void *progress_user)
{
    for (;;) {
        size_t i;
        pthread_mutex_lock(&pl->mu);
        if (pl->generation != gen || pl->next >= pl->n) {
            pthread_mutex_unlock(&pl->mu);
            return;
        }
        i = pl->next++;
        pthread_mutex_unlock(&pl->mu);
        pl->fn(pl->user, i, worker);
        pthread_mutex_lock(&pl->mu);
        if (++pl->finished == pl->n)
            pthread_cond_broadcast(&pl->done);
        i = pl->finished;
        pthread_mutex_unlock(&pl->mu);
        if (progress)
            progress(progress_user, i, pl->n);
    }
}

static void *worker_main(void *arg)
{
    ut__pool *pl = arg;
    unsigned long seen = 0;
    int my_index;
    pthread_mutex_lock(&pl->mu);
    my_index = pl->busy++;          /* start-up numbering: worker k joins jobs with active > k */
    pthread_mutex_unlock(&pl->mu);
    for (;;) {
        pthread_mutex_lock(&pl->mu);
        while (!pl->quit && pl->generation == seen)
            pthread_cond_wait(&pl->wake, &pl->mu);
        if (pl->quit) {
            pthread_mutex_unlock(&pl->mu);
            return NULL;
        }
        seen = pl->generation;
        if (my_index >= pl->active) {
            pthread_mutex_unlock(&pl->mu);
            continue;
        }
        pthread_mutex_unlock(&pl->mu);
        run_items(pl, my_index + 1, seen, NULL, NULL);
    }
}

static ut_status pool_create(ut_context *ctx, int n_workers)
{
    ut__pool *pl = ut__calloc(ctx, 1, sizeof *pl);
    int i;
    if (!pl)
        return ut__nomem(ctx, "the thread pool");
    pl->ctx = ctx;
    pl->workers = ut__calloc(ctx, (size_t)n_workers, sizeof *pl->workers);
    if (!pl->workers) {
        ut__free(ctx, pl);
        return ut__nomem(ctx, "the thread pool");
    }
    pthread_mutex_init(&pl->mu, NULL);
    pthread_cond_init(&pl->wake, NULL);
    pthread_cond_init(&pl->done, NULL);
    {
        sigset_t all, old;           /* a thread starts with its creator's mask */
        bool masked;
        sigfillset(&all);
        masked = pthread_sigmask(SIG_BLOCK, &all, &old) == 0;
        for (i = 0; i < n_workers; i++) {
            if (pthread_create(&pl->workers[i], NULL, worker_main, pl) != 0)
                break;
            pl->n_workers++;
        }
        if (masked)
            pthread_sigmask(SIG_SETMASK, &old, NULL);
    }
    if (pl->n_workers == 0) {
        pthread_mutex_destroy(&pl->mu);
        pthread_cond_destroy(&pl->wake);
        pthread_cond_destroy(&pl->done);
        ut__free(ctx, pl->workers);
        ut__free(ctx, pl);
        return ut__fail(ctx, UT_ERR_NOMEM, "could not start worker threads");
    }
    ctx->pool = pl;
    return UT_OK;
}

void ut__pool_destroy(ut_context *ctx)
{
    ut__pool *pl = ctx->pool;
    int i;
    if (!pl)
        return;
    pthread_mutex_lock(&pl->mu);
    pl->quit = true;
    pthread_cond_broadcast(&pl->wake);
    pthread_mutex_unlock(&pl->mu);
    for (i = 0; i < pl->n_workers; i++)
        pthread_join(pl->workers[i], NULL);
    pthread_mutex_destroy(&pl->mu);
    pthread_cond_destroy(&pl->wake);
    pthread_cond_destroy(&pl->done);
    ut__free(ctx, pl->workers);
    ut__free(ctx, pl);
    ctx->pool = NULL;
}

ut_status ut__parallel_for(ut_context *ctx, int threads, size_t n, ut__task_fn fn, void *user)
{
    return ut__parallel_for_progress(ctx, threads, n, fn, user, NULL, NULL);
}

ut_status ut__parallel_for_progress(ut_context *ctx, int threads, size_t n, ut__task_fn fn,
                                    void *user, ut__progress_fn progress, void *progress_user)
{
    ut__pool *pl;
    size_t i;
    unsigned long gen;
    if (threads <= 0)
        threads = ctx->threads;
    if (threads <= 1 || n <= 1) {
        for (i = 0; i < n && !ctx->cancelled; i++) {
            fn(user, i, 0);
            if (progress)
                progress(progress_user, i + 1, n);
        }
        return UT_OK;
    }
    if (ctx->cancelled)
        return UT_OK;
    if (!ctx->pool) {
        ut_status st = pool_create(ctx, ctx->threads > threads ? ctx->threads - 1 : threads - 1);
        if (st != UT_OK)
            return st;
    }
    pl = ctx->pool;
    pthread_mutex_lock(&pl->mu);
    pl->fn = fn;
    pl->user = user;
    pl->n = n;
    pl->next = 0;
    pl->finished = 0;
    pl->active = threads - 1;
    pl->generation++;
    pthread_cond_broadcast(&pl->wake);
    gen = pl->generation;
    pthread_mutex_unlock(&pl->mu);
    run_items(pl, 0, gen, progress, progress_user);
    pthread_mutex_lock(&pl->mu);
    while (pl->finished < pl->n)
        pthread_cond_wait(&pl->done, &pl->mu);
    pthread_mutex_unlock(&pl->mu);
    if (progress && !ctx->cancelled)       /* the last items may have finished on workers */
        progress(progress_user, n, n);
    return UT_OK;
}

void ut__cancel(ut_context *ctx)
{
    ut__pool *pl = ctx->pool;
    ctx->cancelled = true;
    if (!pl)
        return;
    pthread_mutex_lock(&pl->mu);
    if (pl->next < pl->n)
        pl->n = pl->next;                  /* the job is the items handed out so far */
    if (pl->finished >= pl->n)
        pthread_cond_broadcast(&pl->done);
    pthread_mutex_unlock(&pl->mu);
}

void ut__cancel_reset(ut_context *ctx)
{
    ctx->cancelled = false;
}
