/* tools/cli_signal.c: a render or mesh interrupted by SIGINT, SIGTERM or SIGHUP leaves no
 * temporary file behind.  The library reports the temporary's path through ut_write_opts'
 * temp_fn; it is copied here, and the handler (async-signal-safe: unlink, sigaction, raise)
 * removes it and dies by the same signal with its default action, so the parent sees the
 * signal as the cause.  Signals ignored on entry (nohup, a background job) stay ignored.
 * This is the CLI's one piece of static state. */
#include "cli.h"
#include <signal.h>
#include <unistd.h>

static char temp_path[4096];
static volatile sig_atomic_t have_temp;

static void on_signal(int sig)
{
    struct sigaction dfl;
    if (have_temp)
        unlink(temp_path);
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, NULL);
    raise(sig);                 /* pending until the handler returns, then fatal */
}

void cli_temp_hook(void *user, const char *path)
{
    size_t n = path ? strlen(path) : 0;
    (void)user;
    have_temp = 0;              /* the handler never sees a half-copied path */
    if (path && n < sizeof temp_path) {
        memcpy(temp_path, path, n + 1);
        have_temp = 1;
    }
}

void cli_signals_install(void)
{
    static const int sigs[] = { SIGINT, SIGTERM, SIGHUP };
    struct sigaction sa, old;
    size_t i;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (i = 0; i < sizeof sigs / sizeof sigs[0]; i++)
        sigaddset(&sa.sa_mask, sigs[i]);   /* one handler at a time */
    for (i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        if (sigaction(sigs[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue;
        sigaction(sigs[i], &sa, NULL);
    }
}
