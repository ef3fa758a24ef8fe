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
    bool           have_frames, have_frame;   /* --frames A-B[/STEP], --frame N[-M] */
    long           frame_a, frame_b, frame_step, frame_n, frame_m;
    long           cur_frame;      /* render: the frame being rendered */
    bool           have_region;    /* --region X0,Y0,X1,Y1 (pixels, end exclusive) */
    int            region[4];
    const char    *deps;           /* --deps FILE.d */
    bool           md;             /* -MD: OUT's name with .d for its extension */
    const char    *transfer;       /* --transfer FILE */
    ut_mc_table    mc;             /* mesh --mc decider|lorensen */
    ut_mc_normals  mc_normals;     /* mesh --mc-normals voxel|trilinear */
} cli;

/* What one render of a sequence keeps for the next: the scene and the image it drew (a
 * scene whose numbers read neither clock nor frame draws the same image every frame). */
typedef struct frame_keep {
    ut_scene      *sc;
    ut_image      *img;
    ut_render_opts o;
} frame_keep;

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
bool   parse_list(const char *s, double *v, int n);       /* "a,b,c": exactly n numbers */
bool   parse_xf(const char *flag, const char *v, ut_mat4d *m);  /* --rotate/--translate/... */
bool   parse_range(const char *v, int *lo_out, int *hi_out);    /* LO:HI, 0 <= LO < HI <= 255 */
bool   parse_size(const char *s, size_t *out);                  /* 512M, 2G, none */
int    exit_for(ut_status st);
int    fail(ut_context *ctx, ut_status st);   /* the context's error on stderr, the exit code */
int    check_target(const char *out, bool force);
bool   is_svg(const char *path);
int    check_output(const char *cmd, const char *out, bool force);
/* The pixel format render draws into: --target, else RGBA8 when OUT is stored in 8 bits
 * without gamma or alpha (PNG without --png16, PPM, RGBx; no --srgb, no --alpha, no 5-/6-bit
 * --fb, no --range: then a render into RGBA8 gives the same bytes), else RGBAF32. */
ut_pixel_format cli_target(const cli *c);
/* tools/cli_scene.c */
/* The command line's changes to a loaded scene (--crease, then the transforms); 0 or an
 * exit code (the scene is freed then). */
int    scene_setup(ut_context *ctx, const cli *c, ut_scene *sc);
int    cmd_info(ut_context *ctx, cli *c);
/* One frame (t: its time, NULL for a still) to c->out, keeping the scene and image in k
 * (freed by the caller with ut_scene_free/ut_image_free); 0 or an exit code. */
int    render_frame(ut_context *ctx, cli *c, const ut_scene_time *t, frame_keep *k);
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
/* tools/cli_batch.c: --frames, --frame, --region, --deps/-MD and utah stitch.  batch_opt
 * parses one of its options (-1: a is none of them; else 0 or an exit code, *used = 1
 * when it took the value v). */
int    batch_opt(cli *c, const char *a, const char *v, int *used);
ut_scene_time frame_time(const cli *c, long frame);  /* clock (frame - A)/(B - A), 0 if A = B */
int    cmd_render(ut_context *ctx, cli *c);
int    cmd_stitch(ut_context *ctx, int argc, char **argv);
/* tools/cli_radiosity.c: radiosity_opt parses one radiosity option (-1: a is none of them;
 * else 0 or an exit code, *ok whether its value v is good); the --stats object; the
 * not-converged warning; utah solve. */
int    radiosity_opt(cli *c, const char *a, const char *v, bool *ok);
void   radiosity_json(jw *w, const ut_radiosity_opts *o, const ut_radiosity_stats *s);
void   radiosity_warn(const cli *c, const ut_radiosity_stats *s);
int    cmd_solve(ut_context *ctx, cli *c);
/* tools/cli_tools.c */
int    cmd_hw(int argc, char **argv);
int    cmd_bench(int argc, char **argv);
#endif
