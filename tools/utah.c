/* tools/utah.c: the utah command line (DESIGN.md "CLI contract").  Thin: parses flags, calls
 * the library, maps statuses to exit codes: 0 ok, 1 bad input or failed check, 2 bad usage,
 * 3 missing feature or not built yet.  This file: usage, flags, the environment, main; the
 * commands: cli_scene.c (info, a frame of render, mesh, diff), cli_batch.c (render's frames,
 * regions and make rules; stitch), cli_radiosity.c (solve), cli_tools.c (hw, bench) and
 * cli_parse.c (option values). */
#include "cli.h"
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char commands_text[] =
    "  utah render SCENE -o OUT [options]   render to OUT (.png .exr .ppm .rgbx .svg)\n"
    "  utah info SCENE [options]            what the scene holds and what a render models\n"
    "  utah info --devices                  the OpenCL devices --engine cl can use\n"
    "  utah diff A B [--max-rmse X] [-W N -H N]   compare two images (rmse, psnr, max abs)\n"
    "  utah mesh IN -o OUT.obj|OUT.ply [--tol E | --tess N] [--crease D] [--flip] [--stats]\n"
    "            [--force]                  tessellate patches and surfaces to an OBJ or PLY mesh\n"
    "  utah hw REPORT ...                   tms34020 | sgi-gtx | i860 | vram [-W -H --bpp --hz]\n"
    "                                       (only vram takes options)\n"
    "  utah solve SCENE -o OUT.utah|OUT.ply radiosity solution as a mesh with vertex colours\n"
    "  utah stitch OUT PART... [--force]    assemble --region parts into the full image\n"
    "  utah bench [SUITE] [--csv F]         speed against error (runs what make bench built)\n"
    "  utah --version | --help | COMMAND --help\n"
    ;
static const char options_text[] =
    "options (render, info; --opt=value and -W640 forms too; -- ends the options):\n"
    "  -W N -H N            size (default: the scene's, else 256 x 256; one alone keeps\n"
    "                       the scene's aspect)\n"
    "  --mode M             wire | hidden | unlit | flat | gouraud | phong | ray | volume |\n"
    "                       radiosity\n"
    "  --visibility V       zbuffer | painter | bsp | scanline | warnock\n"
    "  --bsp-heuristic N    bsp root: 0 lowest-numbered polygon, 1 fewest splits (screen)\n"
    "  --bsp-space S        world (one tree over the world triangles, default) | screen\n"
    "  --view object|camera which of the scene's two views\n"
    "  --path float|fixed|ref   number path\n"
    "  --subpixel-bits N    fixed path snapping (4..8)\n"
    "  --ss N --filter F    N x N supersampling; box | tent3 | tent5 (weights over a pixel's\n"
    "                       own samples) | blur3 | blur5 (box, then a blur over pixels)\n"
    "  --aa area            exact visible area per pixel (unlit, flat, gouraud, wire,\n"
    "                       hidden with --lines appel)\n"
    "  --fb F               rgba8 | rgb555 | rgb565\n"
    "  --hw H               none | tms34020 | sgi-gtx | i860\n"
    "  --lighting L         phong | phong-reflect | hw2\n"
    "  --range LO:HI        output levels LO..HI of 255 (the course's 32:230)\n"
    "  --zbits N --dither   fixed-path Z bits (16|24|32); ordered dither\n"
    "  --depth-cue          wire/hidden: line intensity falls off with depth\n"
    "  --lines L            hidden: appel (exact visible segments, default) | zbuffer\n"
    "  --line-offset F      hidden zbuffer: slope factor of the faces' depth offset (1)\n"
    "  --perspective-color  gouraud: perspective-correct colours (default: plane equations)\n"
    ;
static const char options2_text[] =          /* C99 keeps a string literal within 4095 */
    "  --accel A            bvh | grid | none (ray mode)\n"
    "  --volume V           composite | mip | minip | average | iso | splat (volume mode)\n"
    "  --interp I           nearest | trilinear | tricubic (volume reconstruction)\n"
    "  --step S --iso V     volume sample spacing in voxels (default 0.5); the isovalue\n"
    "  --transfer FILE      'transfer S R G B A' lines replacing the scene's; --no-skip: no\n"
    "                       empty-space skipping; --sobel: Sobel gradients; --gradient-opacity:\n"
    "                       opacity scaled by the gradient's size\n"
    "  --spd                SPD timing protocol (ray mode)\n"
    "  --radiosity          ray mode: the meshes' diffuse term from a radiosity solve (the\n"
    "                       radiosity options below), Whitted's specular terms on top\n"
    "  --tess N | --tol E   patch tessellation\n"
    "  --crease DEG|off     vertex normals for meshes without them: faces within DEG\n"
    "                       (0..180) are smoothed together (default 60, or the scene's)\n"
    "  --engine cpu|cl      --cl-device N (from 0, as `utah info --devices` lists them;\n"
    "                       default: UTAH_CL_DEVICE, else the first CPU device)\n"
    "  --threads N --depth N\n"
    "  --max-memory SIZE    memory budget: 512M, 2G ... or none (default: half the\n"
    "                       memory this process may use)\n"
    "  --rotate x:DEG|AX,AY,AZ:DEG --translate X,Y,Z --scale S|X,Y,Z --shear 6 numbers\n"
    "                       transform every object (in order, after the scene's own)\n"
    "  --png16 --exr-float --srgb   output encoding\n"
    "  --png-level N        PNG deflate level 0..9 (default 1: utah's, the fastest that\n"
    "                       compresses; 0: stored; 9: smallest)\n"
    "  --force              replace an existing OUT that is not writable (read-only)\n"
    "  --alpha              coverage in alpha over a transparent background (PNG: RGBA,\n"
    "                       straight alpha; EXR: premultiplied)\n"
    "  --target rgbaf32|rgba8   the pixels ut_render draws into (default: rgba8 for 8-bit\n"
    "                       PNG, PPM and RGBx without --srgb, --alpha, --range or a 16-bit\n"
    "                       --fb, else rgbaf32)\n"
    "  --frames A-B[/STEP]  render frames A, A+STEP .. B in one process; -o holds %d or\n"
    "                       %04d for the frame number; clock runs 0..1 from A to B\n"
    "  --frame N[-M]        only frame N (to M) of the --frames range (its clock)\n"
    "  --region X0,Y0,X1,Y1 only these pixels of the full frame (X1, Y1 exclusive), the\n"
    "                       same as the full render's; their place in the file (EXR\n"
    "                       data window, PNG oFFs + text, PPM comment) and OUT.region\n"
    "  --deps FILE.d | -MD  a make rule: the outputs depend on every file read (-MD:\n"
    "                       OUT's name with .d)\n"
    "  --stats              one JSON line of timings, counts and what was modelled\n"
    "  --progress | --quiet\n"
    ;
static const char radiosity_text[] =
    "radiosity options (render --mode radiosity or --mode ray --radiosity, solve;\n"
    "docs/radiosity.md):\n"
    "  --form-factors F     hemicube | plane | analytic | ray (radiosity; default ray)\n"
    "  --solver S           jacobi | gauss-seidel | progressive | direct (default\n"
    "                       gauss-seidel); --tolerance E (1e-4) --max-iterations N\n"
    "  --max-edge L         element edge limit (default: the scene's diagonal / 8);\n"
    "                       --adapt G [--adapt-levels N]: split where B varies by G max(B-E)\n"
    "  --patch-edge L       substructuring: patches to edges <= L over the elements\n"
    "  --ff-res N --samples N   hemicube/plane N x N (64); ray visibility samples (16)\n"
    "  --exposure S         radiosity: draw the radiance B / pi times 2^S\n";
static const char exit_text[] =
    "exit status: 0 ok, 1 bad input or failed check, 2 bad usage, 3 missing feature\n";

/* utah CMD --help: the command's usage, and the options it takes. */
static const struct { const char *cmd, *text; bool options; } help_text[] = {
    { "render", "usage: utah render SCENE -o OUT [options]\n"
                "  render SCENE to OUT (.png .exr .ppm .rgbx, by extension; .svg: the lines\n"
                "  of --mode wire and hidden)\n", true },
    { "info", "usage: utah info SCENE [options]\n"
              "  what SCENE holds and what a render with these options models\n"
              "usage: utah info --devices\n"
              "  the OpenCL devices --engine cl can use, numbered for --cl-device\n", true },
    { "diff", "usage: utah diff A B [--max-rmse X] [-W N -H N]\n"
              "  per-channel and overall RMSE, PSNR and max abs error of two images; with\n"
              "  --max-rmse, exit 1 when the overall RMSE exceeds X; -W/-H give the size of\n"
              "  raw .rgbx inputs\n", false },
    { "mesh", "usage: utah mesh IN -o OUT.obj|OUT.ply [--tol E | --tess N] [--crease DEG|off] "
              "[--flip] [--stats] [--force]\n"
              "  every object of IN (patches and surfaces tessellated) as one mesh, OBJ text or\n"
              "  binary PLY by the extension; --stats\n"
              "  prints one JSON line with the triangle count and the tessellation error;\n"
              "  --force replaces an OUT that is not writable\n"
              "  a volume (IN holds no other object, or --iso V is given): the isosurface\n"
              "  v = V of its first volume (default: the middle of its range), marching cubes\n"
              "  (--mc decider: the asymptotic decider, the default; --mc lorensen: the plain\n"
              "  Lorensen-Cline table; --mc-normals voxel: the edge voxels' gradients, the\n"
              "  default; --mc-normals trilinear: the trilinear interpolant's gradient)\n",
      false },
    { "hw", "usage: utah hw tms34020|sgi-gtx|i860\n"
            "       utah hw vram [-W N -H N --bpp N --hz F]\n"
            "  a machine model's headline figures beside the published ones (docs/hardware.md);\n"
            "  the tms34020, sgi-gtx and i860 figures are the published cases and take no\n"
            "  options; -W -H --bpp --hz set the screen and refresh rate of the vram report\n",
      false },
    { "solve", "usage: utah solve SCENE -o OUT.utah|OUT.ply [radiosity options] [--stats]\n"
               "  [--force]\n"
               "  the radiosity solution of SCENE as a .utah mesh with vertex radiances B/pi,\n"
               "  which utah render draws (unlit) without solving; --stats prints one JSON\n"
               "  line with patches, elements, times, iterations, residual and energy\n", true },
    { "stitch", "usage: utah stitch OUT PART... [--force] [--png16] [--exr-float] [--alpha]\n"
                "  the parts utah render --region wrote as one image, each placed by its\n"
                "  file's metadata or else its PART.region; exit 1 naming the parts when\n"
                "  they overlap, leave pixels missing, belong to frames of other sizes, do\n"
                "  not match their regions or their metadata and PART.region disagree; give the\n"
                "  encoding options the parts were rendered with (--alpha: RGBA PNG)\n", false },
    { "bench", "usage: utah bench [SUITE] [--csv F] [--reps N]\n"
               "  run the speed-against-error programs `make bench` built beside this binary\n"
               "  SUITE: parse io raster visibility texture tess ray hw fixed ref radiosity\n"
               "  (default: all)\n",
      false },
};

static void print_help(FILE *f, const char *cmd)
{
    size_t i;
    for (i = 0; i < sizeof help_text / sizeof help_text[0]; i++)
        if (!strcmp(help_text[i].cmd, cmd)) {
            fputs(help_text[i].text, f);
            if (help_text[i].options)
                fprintf(f, "%s%s", strcmp(cmd, "solve") ? options_text : "",
                        strcmp(cmd, "solve") ? options2_text : "");
            if (help_text[i].options)
                fputs(radiosity_text, f);
            fputs(exit_text, f);
            return;
        }
    fputs("usage: utah COMMAND ...\n", f);
    fputs(commands_text, f);
    fputs(options_text, f);
    fputs(options2_text, f);
    fputs(radiosity_text, f);
    fputs(exit_text, f);
}

double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

int usage_error(const char *cmd, const char *fmt, const char *arg)
{
    fprintf(stderr, "utah %s: ", cmd);
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(utah %s --help lists its options)\n", cmd);
    return EXIT_USAGE;
}

/* The options that take a value (as the next word, "--opt=value" or "-W640"). */
static const char *const value_opts[] = {
    "-o", "-W", "-H", "--mode", "--visibility", "--view", "--path", "--filter", "--fb", "--hw",
    "--lighting", "--accel", "--engine", "--rotate", "--translate", "--scale", "--shear",
    "--subpixel-bits", "--ss", "--zbits", "--bsp-heuristic", "--bsp-space",
    "--tess", "--tol", "--crease",
    "--cl-device", "--threads", "--depth", "--line-offset", "--target", "--max-rmse", "--csv",
    "--reps", "--bpp", "--hz", "--max-memory", "--frames", "--frame", "--region", "--deps",
    "--range", "--aa", "--png-level", "--lines", "--volume", "--interp", "--step", "--iso",
    "--transfer", "--mc", "--mc-normals", "--form-factors", "--solver", "--max-edge",
    "--tolerance", "--ff-res",
    "--samples", "--adapt", "--adapt-levels", "--max-iterations", "--exposure", "--patch-edge"
};

static bool takes_value(const char *opt, size_t len)
{
    size_t i;
    for (i = 0; i < sizeof value_opts / sizeof value_opts[0]; i++)
        if (strlen(value_opts[i]) == len && !strncmp(value_opts[i], opt, len))
            return true;
    return false;
}

int normalize_args(int argc, char **argv, argvec *av)
{
    int i;
    bool ended = false;
    av->n = 0;
    av->v = malloc((size_t)(2 * argc + 1) * sizeof *av->v);
    av->operand = calloc((size_t)(2 * argc + 1), sizeof *av->operand);
    av->own = malloc((size_t)(argc + 1) * sizeof *av->own);
    av->n_own = 0;
    if (!av->v || !av->operand || !av->own) {
        fprintf(stderr, "utah: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    for (i = 0; i < argc; i++) {
        char *a = argv[i];
        const char *eq = strchr(a, '=');
        if (i < 2 || ended || a[0] != '-' || !a[1]) {
            av->operand[av->n] = i >= 2 && (ended || a[0] != '-' || !a[1]);
            av->v[av->n++] = a;
        } else if (!strcmp(a, "--")) {
            ended = true;
        } else if (a[1] == '-' && eq) {               /* --opt=value */
            size_t len = (size_t)(eq - a);
            char *name;
            if (!takes_value(a, len)) {
                fprintf(stderr, "utah %s: option '%.*s' takes no value\n(utah %s --help lists "
                        "its options)\n", argv[1], (int)len, a, argv[1]);
                return EXIT_USAGE;
            }
            if (!(name = malloc(len + 1))) {
                fprintf(stderr, "utah: out of memory\n");
                return EXIT_BAD_INPUT;
            }
            memcpy(name, a, len);
            name[len] = '\0';
            av->own[av->n_own++] = name;
            av->v[av->n++] = name;
            av->v[av->n++] = (char *)eq + 1;
        } else if (a[1] != '-' && a[2] && takes_value(a, 2)) {   /* -W640 */
            char *name = malloc(3);
            if (!name) {
                fprintf(stderr, "utah: out of memory\n");
                return EXIT_BAD_INPUT;
            }
            memcpy(name, a, 2);
            name[2] = '\0';
            av->own[av->n_own++] = name;
            av->v[av->n++] = name;
            av->v[av->n++] = a + 2;
        } else {
            av->v[av->n++] = a;
        }
    }
    av->v[av->n] = NULL;
    return 0;
}

void free_args(argvec *av)
{
    int i;
    for (i = 0; av->own && i < av->n_own; i++)
        free(av->own[i]);
    free(av->own);
    free(av->v);
    free(av->operand);
}

/* A flag without a value: set it in c; false if a is none. */
static bool flag_opt(cli *c, const char *a)
{
    if (!strcmp(a, "--dither")) c->o.fb.dither = true;
    else if (!strcmp(a, "--depth-cue")) c->o.lines.depth_cue = true;
    else if (!strcmp(a, "--perspective-color")) c->o.raster.perspective_color = true;
    else if (!strcmp(a, "--spd")) c->o.ray.spd = true;
    else if (!strcmp(a, "--radiosity")) c->o.ray.radiosity = true;
    else if (!strcmp(a, "--stats")) c->stats = true;
    else if (!strcmp(a, "--devices")) c->devices = true;
    else if (!strcmp(a, "--flip")) c->flip = true;
    else if (!strcmp(a, "--progress")) c->progress = true;
    else if (!strcmp(a, "--quiet")) c->quiet = true;
    else if (!strcmp(a, "--png16")) c->w.png_bits = 16;
    else if (!strcmp(a, "--exr-float")) c->w.exr_float = true;
    else if (!strcmp(a, "--srgb")) c->w.srgb = true;
    else if (!strcmp(a, "--alpha")) c->alpha = true;
    else if (!strcmp(a, "--force")) c->w.force = true;
    else return false;
    return true;
}

/* A memory size: a number with an optional K, M, G or T (powers of 1024; none: bytes),
 * or "none" (no budget).  Zero and sizes under 1 MiB are refused. */
/* A transform flag (--rotate, --translate, --scale, --shear) with value v into c->xf. */
static int xf_opt(cli *c, const char *a, const char *v)
{
    ut_mat4d m, inv;
    if (!parse_xf(a, v, &m))
        return usage_error(c->cmd, "bad value for the transform flag '%s' (--rotate "
                           "x:30 or 1,1,0:45, --translate 1,0,0, --scale 2 or 1,2,1, "
                           "--shear xy,xz,yx,yz,zx,zy)", a);
    if (!ut_m4d_invert(&m, &inv)) {      /* --scale 0, a shear that flattens */
        fprintf(stderr, "utah %s: bad value for %s: '%s' (the transform must be "
                "invertible)\n(utah %s --help lists its options)\n", c->cmd, a, v, c->cmd);
        return EXIT_USAGE;
    }
    c->xf = ut_m4d_mul(&m, &c->xf);      /* each flag applies after the ones before */
    c->have_xf = true;
    return 0;
}

#define VISIBILITIES "zbuffer painter bsp scanline warnock"   /* --visibility's words */

/* The --mode volume options that take numbers or files: is a one, and *ok whether its value
 * v is good (*takes: whether it takes one). */
static bool volume_opt(cli *c, const char *a, const char *v, bool *ok, bool *takes)
{
    if (!strcmp(a, "--step")) {
        *ok = parse_num(v, &c->o.volume.step) && c->o.volume.step >= 1.0 / 64 &&
              c->o.volume.step <= 16;
    } else if (!strcmp(a, "--iso")) {
        *ok = parse_num(v, &c->o.volume.iso);
        c->o.volume.has_iso = true;
    } else if (!strcmp(a, "--transfer")) {
        *ok = v && v[0];
        c->transfer = v;
    } else if (!strcmp(a, "--no-skip") || !strcmp(a, "--sobel") ||
               !strcmp(a, "--gradient-opacity")) {
        *(a[2] == 'n' ? &c->o.volume.no_skip : a[2] == 's' ? &c->o.volume.sobel
                                                          : &c->o.volume.gradient_opacity) = true;
        *takes = false;
    } else {
        return false;
    }
    return true;
}

/* Parse the words after the command into c; returns 0 or an exit code.  (long: one flat
 * table of the options, each a few lines, reads better than a split) */
static int parse_args(cli *c, const argvec *av)
{
    int i, rc, used;
    for (i = 2; i < av->n; i++) {
        const char *a = av->v[i];
        const char *v = i + 1 < av->n ? av->v[i + 1] : NULL;
        bool ok = true, takes = true;
        if (av->operand[i]) {         /* diff takes two operands, the others one */
            if (!c->scene) c->scene = a;
            else if (!c->second && !strcmp(c->cmd, "diff")) c->second = a;
            else return usage_error(c->cmd, "unexpected extra argument '%s'", a);
            continue;
        }
#define ENUM_OPT(flag, parser, field, allowed)                                  \
    if (!strcmp(a, flag)) {                                                     \
        if (!v || !parser(v, &c->o.field)) {                                    \
            fprintf(stderr, "utah %s: unknown value for " flag ": '%s' (expected one of: " \
                    allowed ")\n", c->cmd, v ? v : "(none)");                  \
            return EXIT_USAGE;                                                  \
        }                                                                       \
        i++;                                                                    \
        continue;                                                               \
    }
        ENUM_OPT("--mode", ut_mode_parse, mode,
                 "wire hidden unlit flat gouraud phong ray volume radiosity")
        ENUM_OPT("--volume", ut_volume_method_parse, volume.method,
                 "composite mip minip average iso splat")
        ENUM_OPT("--interp", ut_volume_interp_parse, volume.interp, "nearest trilinear tricubic")
        ENUM_OPT("--visibility", ut_visibility_parse, raster.visibility, VISIBILITIES)
        ENUM_OPT("--view", ut_view_parse, view, "object camera")
        ENUM_OPT("--bsp-space", ut_bsp_space_parse, raster.bsp_space, "world screen")
        ENUM_OPT("--path", ut_path_parse, raster.path, "float fixed ref")
        ENUM_OPT("--filter", ut_filter_parse, raster.filter, "box tent3 tent5 blur3 blur5")
        ENUM_OPT("--aa", ut_aa_parse, raster.aa, "samples area")
        ENUM_OPT("--lines", ut_line_method_parse, lines.method, "appel zbuffer")
        ENUM_OPT("--fb", ut_fb_format_parse, fb.format, "rgba8 rgb555 rgb565")
        ENUM_OPT("--hw", ut_hw_parse, fb.hw, "none tms34020 sgi-gtx i860")
        ENUM_OPT("--lighting", ut_lighting_parse, lighting, "phong phong-reflect hw2")
        ENUM_OPT("--accel", ut_accel_parse, ray.accel, "bvh grid none")
        ENUM_OPT("--engine", ut_engine_parse, engine.kind, "cpu cl")
#undef ENUM_OPT
        if ((rc = batch_opt(c, a, v, &used)) >= 0) {   /* --frames --region --deps ... */
            if (rc)
                return rc;
            i += used;
            continue;
        }
        if (!strcmp(a, "--rotate") || !strcmp(a, "--translate") || !strcmp(a, "--scale") ||
            !strcmp(a, "--shear")) {
            if ((rc = xf_opt(c, a, v)) != 0)
                return rc;
            i++;
            continue;
        }
        if (!strcmp(a, "-o")) {
            if (!v)
                return usage_error(c->cmd, "-o needs a file name%s", "");
            c->out = v;
        } else if (!strcmp(a, "-W") || !strcmp(a, "-H")) {
            ok = parse_int(v, 1, 65536, a[1] == 'W' ? &c->o.width : &c->o.height);
        } else if (!strcmp(a, "--subpixel-bits")) {
            ok = parse_int(v, 4, 8, &c->o.fixed.subpixel_bits);
        } else if (!strcmp(a, "--ss")) {
            ok = parse_int(v, 1, 16, &c->o.raster.supersample);
        } else if (!strcmp(a, "--zbits")) {
            ok = parse_int(v, 16, 32, &c->o.fixed.zbits) &&
                 (c->o.fixed.zbits == 16 || c->o.fixed.zbits == 24 || c->o.fixed.zbits == 32);
        } else if (!strcmp(a, "--bsp-heuristic")) {
            int h = 0;
            ok = parse_int(v, 0, 1, &h);
            c->o.raster.bsp_root = h ? UT_BSP_ROOT_FEWEST_SPLITS : UT_BSP_ROOT_FIRST;
        } else if (!strcmp(a, "--tess")) {
            ok = parse_int(v, 1, 1024, &c->o.tess.n);
        } else if (!strcmp(a, "--crease")) {
            c->have_crease = true;
            if (v && !strcmp(v, "off"))
                c->crease = UT_CREASE_OFF;
            else if (!parse_num(v, &c->crease) || c->crease < 0 || c->crease > 180)
                return usage_error(c->cmd, "bad value for --crease: '%s' (expected degrees "
                                   "0..180, or off)", v ? v : "(none)");
        } else if (!strcmp(a, "--tol")) {
            ok = parse_num(v, &c->o.tess.tol) && c->o.tess.tol > 0;
        } else if (!strcmp(a, "--mc")) {
            if (!v || (strcmp(v, "decider") && strcmp(v, "lorensen")))
                return usage_error(c->cmd, "unknown value for --mc: '%s' (expected one of: "
                                   "decider lorensen)", v ? v : "(none)");
            c->mc = v[0] == 'l' ? UT_MC_LORENSEN : UT_MC_DECIDER;
        } else if (!strcmp(a, "--mc-normals")) {
            if (!v || (strcmp(v, "voxel") && strcmp(v, "trilinear")))
                return usage_error(c->cmd, "unknown value for --mc-normals: '%s' (expected "
                                   "one of: voxel trilinear)", v ? v : "(none)");
            c->mc_normals = v[0] == 't' ? UT_MC_NORMALS_TRILINEAR : UT_MC_NORMALS_VOXEL;
        } else if (!strcmp(a, "--cl-device")) {
            int dv;
            ok = parse_int(v, 0, 63, &dv);      /* numbered from 0 as info --devices lists */
            c->o.engine.cl_device = dv + 1;
        } else if (!strcmp(a, "--threads") || !strcmp(a, "--depth")) {   /* 1..256, 1..64 */
            ok = a[2] == 't' ? parse_int(v, 1, 256, &c->o.threads)
                             : parse_int(v, 1, 64, &c->o.ray.depth);
        } else if (!strcmp(a, "--line-offset")) {
            ok = parse_num(v, &c->line_offset) && c->line_offset > 0 && c->line_offset <= 1000;
            c->o.lines.offset = (float)c->line_offset;
        } else if (!strcmp(a, "--target")) {
            if (!v || (strcmp(v, "rgbaf32") && strcmp(v, "rgba8")))
                return usage_error(c->cmd, "unknown value for --target: '%s' (expected one of: "
                                   "rgbaf32 rgba8)", v ? v : "(none)");
            c->target = !strcmp(v, "rgba8") ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32;
        } else if (!strcmp(a, "--png-level")) {
            ok = parse_int(v, 0, 9, &c->w.png_level);
            if (ok && c->w.png_level == 0)
                c->w.png_level = UT_PNG_LEVEL_STORE;
        } else if (!strcmp(a, "--range")) {
            ok = parse_range(v, &c->o.fb.range_lo, &c->o.fb.range_hi);
        } else if (volume_opt(c, a, v, &ok, &takes)) {
            ;
        } else if ((rc = radiosity_opt(c, a, v, &ok)) >= 0) {
            if (rc)
                return rc;
        } else if (!strcmp(a, "--max-memory")) {
            ok = parse_size(v, &c->max_memory);
        } else if (!strcmp(a, "--max-rmse")) {
            ok = parse_num(v, &c->max_rmse) && c->max_rmse >= 0;
            c->have_max_rmse = true;
        } else {
            takes = false;
            if (!flag_opt(c, a))
                return usage_error(c->cmd, "unknown option '%s'", a);
        }
        if (takes) {
            if (!v) {
                fprintf(stderr, "utah %s: %s needs a value\n(utah %s --help lists its "
                        "options)\n", c->cmd, a, c->cmd);
                return EXIT_USAGE;
            }
            if (!ok) {
                fprintf(stderr, "utah %s: bad value for %s: '%s'\n(utah %s --help lists its "
                        "options)\n", c->cmd, a, v, c->cmd);
                return EXIT_USAGE;
            }
            i++;
        }
    }
    return 0;
}

int exit_for(ut_status st)
{
    switch (st) {
    case UT_OK: return 0;
    case UT_ERR_UNSUPPORTED: return EXIT_MISSING;
    case UT_ERR_ARG: return EXIT_USAGE;
    default: return EXIT_BAD_INPUT;
    }
}

int fail(ut_context *ctx, ut_status st)
{
    fprintf(stderr, "utah: %s\n", ut_last_error(ctx));
    return exit_for(st);
}

/* Check before the work that OUT can be written: an existing writable directory, and no
 * existing file there that is not writable (unless --force). */
int check_target(const char *out, bool force)
{
    char dir[PATH_MAX];
    const char *slash = strrchr(out, '/');
    struct stat sb;
    if (slash) {
        size_t n = (size_t)(slash - out);
        if (n >= sizeof dir)
            n = sizeof dir - 1;
        memcpy(dir, out, n);
        dir[n] = '\0';
        if (n == 0)
            strcpy(dir, "/");
    } else {
        strcpy(dir, ".");
    }
    if (access(dir, W_OK) != 0) {
        fprintf(stderr, "utah: %s: cannot write into directory '%s': %s\n", out, dir,
                strerror(errno));
        return EXIT_BAD_INPUT;
    }
    /* root may write any file: a file with no write bit for anyone counts as read-only */
    if (!force && stat(out, &sb) == 0 && S_ISREG(sb.st_mode) &&
        (!(sb.st_mode & 0222) || access(out, W_OK) != 0)) {
        fprintf(stderr, "utah: %s: not replaced: the file is not writable (--force replaces "
                "it)\n", out);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* Does path end in .svg (any case)? */
bool is_svg(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && path[n - 4] == '.' && tolower((unsigned char)path[n - 3]) == 's' &&
           tolower((unsigned char)path[n - 2]) == 'v' &&
           tolower((unsigned char)path[n - 1]) == 'g';
}

/* Check before rendering that OUT can be written: a known extension whose feature is built
 * in, and check_target. */
int check_output(const char *cmd, const char *out, bool force)
{
    ut_file_format f = ut_file_format_from_path(out);
    if (!strcmp(cmd, "render") && is_svg(out))
        return check_target(out, force);
    if (f == UT_FILE_FORMAT_DEFAULT) {
        fprintf(stderr, "utah %s: %s: unknown output extension (expected .png .exr .ppm .rgbx"
                "%s)\n", cmd, out, strcmp(cmd, "render") ? "" : " .svg");
        return EXIT_USAGE;
    }
    if (f == UT_FILE_FORMAT_PNG && !ut_feature_available(UT_FEATURE_PNG)) {
        fprintf(stderr, "utah: %s: PNG output needs libpng, which this build lacks: install %s "
                        "and rebuild (or write .ppm)\n", out, ut_feature_package(UT_FEATURE_PNG));
        return EXIT_MISSING;
    }
    if (f == UT_FILE_FORMAT_EXR && !ut_feature_available(UT_FEATURE_EXR)) {
        fprintf(stderr, "utah: %s: EXR output needs OpenEXR, which this build lacks: install %s "
                        "and rebuild\n", out, ut_feature_package(UT_FEATURE_EXR));
        return EXIT_MISSING;
    }
    return check_target(out, force);
}

/* The environment's part of the context: UTAH_CL_DEVICE (the default --cl-device) and the
 * OpenCL binary cache in $XDG_CACHE_HOME/utah, else ~/.cache/utah, none when
 * UTAH_CL_CACHE=0.  Returns 0 or an exit code. */
static int env_config(ut_context_desc *d, char *cache, size_t cap)
{
    const char *dev = getenv("UTAH_CL_DEVICE"), *off = getenv("UTAH_CL_CACHE");
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int n = -1;
    if (dev && *dev) {
        if (!parse_int(dev, 0, 63, &n)) {
            fprintf(stderr, "utah: UTAH_CL_DEVICE=%s: expected a device number 0..63 "
                            "(utah info --devices lists them)\n", dev);
            return EXIT_BAD_INPUT;
        }
        d->cl_device = n + 1;
    }
    if (off && !strcmp(off, "0"))
        return 0;
    if (xdg && *xdg)
        n = snprintf(cache, cap, "%s/utah", xdg);
    else if (home && *home)
        n = snprintf(cache, cap, "%s/.cache/utah", home);
    else
        return 0;
    if (n > 0 && (size_t)n < cap)
        d->cl_cache_dir = cache;
    return 0;
}

/* Is --help or -h among the options (not after --)? */
static bool wants_help(const argvec *av)
{
    int i;
    for (i = 2; i < av->n; i++)
        if (!av->operand[i] && (!strcmp(av->v[i], "--help") || !strcmp(av->v[i], "-h")))
            return true;
    return false;
}

static int run(argvec *av)
{
    ut_context *ctx = NULL;
    ut_context_desc desc;
    char cache[PATH_MAX];
    cli c;
    int rc;
    memset(&c, 0, sizeof c);
    c.cmd = av->v[1];
    c.xf = ut_m4d_identity();
    if (strcmp(c.cmd, "render") && strcmp(c.cmd, "info") && strcmp(c.cmd, "diff") &&
        strcmp(c.cmd, "mesh") && strcmp(c.cmd, "hw") && strcmp(c.cmd, "bench") &&
        strcmp(c.cmd, "stitch") && strcmp(c.cmd, "solve")) {
        fprintf(stderr, "utah: unknown command '%s'\n", c.cmd);
        print_help(stderr, "");
        return EXIT_USAGE;
    }
    if (wants_help(av)) {                /* only helps: never runs the command */
        print_help(stdout, c.cmd);
        return 0;
    }
    if (!strcmp(c.cmd, "hw"))
        return cmd_hw(av->n, av->v);
    if (!strcmp(c.cmd, "bench"))
        return cmd_bench(av->n, av->v);
    if (strcmp(c.cmd, "stitch") && (rc = parse_args(&c, av)) != 0)
        return rc;
    if (c.o.raster.aa == UT_AA_AREA && (c.o.raster.supersample > 1 || c.o.raster.filter))
        return usage_error(c.cmd, "--aa area integrates each pixel exactly: drop --ss and "
                           "--filter (or use them without --aa area)%s", "");
    if (c.o.raster.aa == UT_AA_AREA && c.o.mode == UT_MODE_HIDDEN &&
        c.o.lines.method == UT_LINES_ZBUFFER)
        return usage_error(c.cmd, "--aa area covers exact vector lines: --mode hidden needs "
                           "--lines appel (the default) with it; --lines zbuffer takes --ss N%s",
                           "");
    memset(&desc, 0, sizeof desc);
    desc.threads = c.o.threads;
    desc.max_memory = c.max_memory;
    if ((rc = env_config(&desc, cache, sizeof cache)) != 0)
        return rc;
    if (ut_context_create(&desc, &ctx) != UT_OK) {
        fprintf(stderr, "utah: cannot create a context\n");
        return EXIT_BAD_INPUT;
    }
    if (!strcmp(c.cmd, "render"))
        rc = cmd_render(ctx, &c);
    else if (!strcmp(c.cmd, "info"))
        rc = cmd_info(ctx, &c);
    else if (!strcmp(c.cmd, "mesh"))
        rc = cmd_mesh(ctx, &c);
    else if (!strcmp(c.cmd, "stitch"))
        rc = cmd_stitch(ctx, av->n, av->v);
    else if (!strcmp(c.cmd, "solve"))
        rc = cmd_solve(ctx, &c);
    else
        rc = cmd_diff(ctx, &c);
    ut_context_destroy(ctx);
    return rc;
}

int main(int argc, char **argv)
{
    argvec av;
    int rc;
    if (argc < 2) {
        fputs("usage: utah COMMAND ...\n", stderr);
        fputs(commands_text, stderr);
        return EXIT_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        print_help(stdout, argc > 2 ? argv[2] : "");
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("utah %s (library %s; features:%s%s%s%s)\n", UT_VERSION_STRING, ut_version(),
               ut_feature_available(UT_FEATURE_PNG) ? " png" : "",
               ut_feature_available(UT_FEATURE_EXR) ? " exr" : "",
               ut_feature_available(UT_FEATURE_OPENCL) ? " cl" : "",
               ut_feature_available(UT_FEATURE_ASSIMP) ? " assimp" : "");
        return 0;
    }
    memset(&av, 0, sizeof av);
    cli_signals_install();
    rc = normalize_args(argc, argv, &av);
    if (rc == 0)
        rc = run(&av);
    free_args(&av);
    return rc;
}
