/* tools/cli.h: what the utah command's files share: the parsed command line, the exit
 * codes, the helpers of tools/utah.c and the commands. */
#ifndef UTAH_TOOLS_CLI_H
#define UTAH_TOOLS_CLI_H
#define _POSIX_C_SOURCE 200809L
#include "utah.h"
#include "json.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define EXIT_BAD_INPUT 1
#define EXIT_USAGE 2
#define EXIT_MISSING 3

typedef struct cli {
    const char    *cmd;
    const char    *scene, *out, *second;
    ut_render_opts o;
    ut_write_opts  w;
    ut_pixel_format target;        /* render: the image ut_render draws into */
    bool           stats, progress, quiet, devices;
    bool           flip;           /* mesh: reverse the orientation */
    bool           alpha;          /* --alpha: coverage in alpha */
    double         max_rmse;
    bool           have_max_rmse;
    ut_mat4d       xf;             /* --rotate/--translate/--scale/--shear, in order */
    bool           have_xf;
    double         crease;         /* --crease DEG | off */
    bool           have_crease;
    size_t         max_memory;     /* --max-memory (0: the library's default) */
    double         line_offset;    /* --line-offset as given */
    const char    *transfer;       /* --transfer FILE */
} cli;

/* The command line in getopt_long style: "--opt=value" and "-W640" split into two words,
 * "--" ending the options (the words after it are operands even when they start with '-'). */
typedef struct argvec {
    int    n;
    char **v;                      /* v[0] the program, v[1] the command */
    bool  *operand;                /* per word: an operand, not an option */
    char **own;                    /* the option names split off, freed by free_args */
    int    n_own;
} argvec;

/* tools/utah.c */
int    normalize_args(int argc, char **argv, argvec *av);
void   free_args(argvec *av);
double now_ms(void);
int    usage_error(const char *cmd, const char *fmt, const char *arg);
bool   parse_int(const char *s, long lo, long hi, int *out);
bool   parse_num(const char *s, double *out);
int    exit_for(ut_status st);
int    fail(ut_context *ctx, ut_status st);   /* the context's error on stderr, the exit code */
int    check_target(const char *out, bool force);
int    check_output(const char *cmd, const char *out, bool force);
/* tools/cli_scene.c */
/* The command line's changes to a loaded scene (--crease, then the transforms); 0 or an
 * exit code (the scene is freed then). */
int    scene_setup(ut_context *ctx, const cli *c, ut_scene *sc);
int    cmd_info(ut_context *ctx, cli *c);
int    cmd_render(ut_context *ctx, cli *c);
int    cmd_mesh(ut_context *ctx, cli *c);
int    cmd_diff(ut_context *ctx, cli *c);
/* tools/cli_stats.c: the --stats line of utah render (tools/json.h's writer) */
void   print_render_stats(ut_context *ctx, const cli *c, const ut_render_opts *o,
                          const ut_render_stats *rs, double t_parse, double t_write);
/* tools/cli_signal.c: remove the temporary output file on SIGINT, SIGTERM and SIGHUP.
 * cli_temp_hook is ut_write_opts' temp_fn; cli_signals_install sets the handlers (signals
 * ignored on entry stay ignored). */
void   cli_temp_hook(void *user, const char *path);
void   cli_signals_install(void);
/* tools/cli_tools.c */
int    cmd_hw(int argc, char **argv);
int    cmd_bench(int argc, char **argv);
#endif
