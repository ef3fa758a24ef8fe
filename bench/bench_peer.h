/* bench/bench_peer.h: a peer program in its paired mode, for the benches that judge a
 * target by pairs of runs a moment apart (bench_bvh against bench/embree_peer.py,
 * bench_volume against bench/volume_peer.py).  The peer is started once on its input, sets
 * itself up and says "ready" (lines before it are handed to the caller); then each request
 * line written gets one answer line read, and "quit" ends it.  A peer that cannot start or
 * that stops answering leaves its reason in why. */
#ifndef UT_BENCH_PEER_H
#define UT_BENCH_PEER_H
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

typedef struct bench_peer {
    FILE  *to, *from;
    pid_t  pid;
    bool   up;
    char   why[160];
} bench_peer;

/* Each line the peer prints before "ready" (without its newline), for the caller. */
typedef void (*bench_peer_line_fn)(void *user, const char *line);

/* Start python3 with argv (NULL-terminated, "python3" first), its stderr sent to /dev/null
 * when quiet; false (p->why says why: the peer's own "skip REASON" line, or its first line)
 * when it does not come to "ready". */
static bool bench_peer_start(bench_peer *p, char *const argv[], bool quiet,
                             bench_peer_line_fn fn, void *user)
{
    int to[2], from[2];
    char line[256] = "";
    memset(p, 0, sizeof *p);
    p->pid = -1;
    signal(SIGPIPE, SIG_IGN);         /* a peer that died: a failed write, not a killed bench */
    if (pipe(to) != 0 || pipe(from) != 0) {
        snprintf(p->why, sizeof p->why, "no pipe");
        return false;
    }
    fflush(NULL);                     /* the child must not write the bench's lines again */
    if ((p->pid = fork()) == 0) {
        dup2(to[0], 0);
        dup2(from[1], 1);
        close(to[0]);
        close(to[1]);
        close(from[0]);
        close(from[1]);
        if (quiet && freopen("/dev/null", "w", stderr) == NULL)
            _exit(125);
        execvp("python3", argv);
        {
            static const char msg[] = "skip all python3 not runnable\n";
            if (write(1, msg, sizeof msg - 1) < 0)
                _exit(126);
        }
        _exit(127);
    }
    close(to[0]);
    close(from[1]);
    p->to = p->pid < 0 ? NULL : fdopen(to[1], "w");
    p->from = p->pid < 0 ? NULL : fdopen(from[0], "r");
    while (p->to && p->from && fgets(line, sizeof line, p->from)) {
        line[strcspn(line, "\n")] = 0;
        if (!strcmp(line, "ready")) {
            p->up = true;
            return true;
        }
        if (!strncmp(line, "skip ", 5))
            break;
        if (fn)
            fn(user, line);
    }
    snprintf(p->why, sizeof p->why, "%.150s", p->pid < 0 ? "no fork"
             : !strncmp(line, "skip ", 5) ? line + 5
             : line[0] ? line : "the peer did not start");
    return false;
}

/* Request req answered: its line (no newline) into line; false (p->why) if the peer is gone
 * or answered "skip REASON". */
static bool bench_peer_ask(bench_peer *p, const char *req, char *line, size_t cap)
{
    if (!p->up)
        return false;
    if (fprintf(p->to, "%s\n", req) < 0 || fflush(p->to) != 0 ||
        !fgets(line, (int)cap, p->from)) {
        snprintf(p->why, sizeof p->why, "the peer stopped answering");
        p->up = false;
        return false;
    }
    line[strcspn(line, "\n")] = 0;
    if (strncmp(line, "skip ", 5))
        return true;
    snprintf(p->why, sizeof p->why, "%.150s", line + 5);
    return false;
}

/* Stop the peer, whatever bench_peer_start left. */
static void bench_peer_stop(bench_peer *p)
{
    int status;
    if (p->to) {
        fprintf(p->to, "quit\n");
        fclose(p->to);
    }
    if (p->from)
        fclose(p->from);
    if (p->pid > 0)
        waitpid(p->pid, &status, 0);
    p->to = p->from = NULL;
    p->pid = -1;
    p->up = false;
}

#endif
