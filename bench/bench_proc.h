/* bench/bench_proc.h: a whole child process timed as a user would see it (header-only,
 * like bench.h): wall time from fork to exit, and its CPU time (user + system) from the
 * children's resource usage. */
#ifndef UT_BENCH_PROC_H
#define UT_BENCH_PROC_H
#include "bench.h"
#include <fcntl.h>
#include <stdbool.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

/* CPU ms (user + system) of the finished children so far. */
static inline double children_cpu_ms(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0)
        return 0;
    return (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
}

/* The whole `utah render SCENE -o OUT --mode ray --spd -W 512 -H 512 --threads 1` process
 * (PPM output): its wall and CPU ms (from fork to exit); false when it fails. */
static inline bool utah_process(const char *cli, const char *scene, const char *out, double *wall,
                         double *cpu)
{
    double t0 = bench_now_ms(), c0 = children_cpu_ms();
    int status = 0;
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
        }
        execl(cli, cli, "render", scene, "-o", out, "--mode", "ray", "--spd", "-W", "512",
              "-H", "512", "--threads", "1", (char *)NULL);
        _exit(127);
    }
    if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
        WEXITSTATUS(status) != 0)
        return false;
    *wall = bench_now_ms() - t0;
    *cpu = children_cpu_ms() - c0;
    return true;
}

#endif
