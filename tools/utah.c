/* tools/utah.c: the utah command line (DESIGN.md "CLI contract").  Thin: parses flags, calls
 * the library, maps statuses to exit codes: 0 ok, 1 bad input or failed check, 2 bad usage,
 * 3 missing feature or not built yet. */
#define _POSIX_C_SOURCE 200809L
#include "utah.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define EXIT_BAD_INPUT 1
#define EXIT_USAGE 2
#define EXIT_MISSING 3

static const char usage_text[] =
    "usage: utah COMMAND ...\n"
    "  utah render SCENE -o OUT [options]   render to OUT (.png .exr .ppm .rgbx)\n"
    "  utah info SCENE [options]            what the scene holds and what a render models\n"
    "  utah info --devices                  the OpenCL devices --engine cl can use\n"
    "  utah diff A B [--max-rmse X] [-W N -H N]   compare two images (rmse, psnr, max abs)\n"
    "  utah mesh IN -o OUT.obj [--tol E | --tess N] [--flip] [--stats]\n"
    "                                       tessellate patches and surfaces to an OBJ mesh\n"
    "  utah hw REPORT ...                   tms34020 | sgi-gtx | i860 | vram [-W -H --bpp --hz]\n"
    "  utah bench [SUITE] [--csv F]         speed against error (runs what make bench built)\n"
    "  utah --version | --help\n"
    "render/info options:\n"
    "  -W N -H N            size (default: the scene's, else 256 x 256)\n"
    "  --mode M             wire | hidden | unlit | flat | gouraud | phong | ray\n"
    "  --visibility V       zbuffer | painter | bsp\n"
    "  --bsp-heuristic N    bsp root: 0 lowest-numbered polygon, 1 fewest splits\n"
    "  --view object|camera which of the scene's two views\n"
    "  --path float|fixed|ref   number path\n"
    "  --subpixel-bits N    fixed path snapping (4..8)\n"
    "  --ss N --filter F    N x N supersampling; box | tent3 | tent5\n"
    "  --fb F               rgba8 | rgb555 | rgb565\n"
    "  --hw H               none | tms34020 | sgi-gtx | i860\n"
    "  --lighting L         phong | phong-reflect | hw2\n"
    "  --zbits N --dither   fixed-path Z bits (16|24|32); ordered dither\n"
    "  --depth-cue          wire/hidden: line intensity falls off with depth\n"
    "  --line-offset F      hidden: slope factor of the faces' depth offset (default 1)\n"
    "  --perspective-color  gouraud: perspective-correct colours (default: plane equations)\n"
    "  --accel A            bvh | grid | none (ray mode)\n"
    "  --spd                SPD timing protocol (ray mode)\n"
    "  --tess N | --tol E   patch tessellation\n"
    "  --engine cpu|cl      --cl-device N (from 0, as `utah info --devices` lists them;\n"
    "                       default: UTAH_CL_DEVICE, else the first CPU device)\n"
    "  --threads N --depth N\n"
    "  --rotate x:DEG|AX,AY,AZ:DEG --translate X,Y,Z --scale S|X,Y,Z --shear 6 numbers\n"
    "                       transform every object (in order, after the scene's own)\n"
    "  --png16 --exr-float --srgb   output encoding\n"
    "  --target rgbaf32|rgba8   the pixels ut_render draws into (default rgbaf32: floats,\n"
    "                       then the file's encoding; rgba8: 8-bit, as 8-bit outputs store)\n"
    "  --stats              one JSON line of timings, counts and what was modelled\n"
    "  --progress | --quiet\n"
    "exit status: 0 ok, 1 bad input or failed check, 2 bad usage, 3 missing feature\n";

typedef struct cli {
    const char    *cmd;
    const char    *scene, *out, *second;
    ut_render_opts o;
    ut_write_opts  w;
    ut_pixel_format target;        /* render: the image ut_render draws into */
    bool           stats, progress, quiet, devices;
    bool           flip;           /* mesh: reverse the orientation */
    double         max_rmse;
    bool           have_max_rmse;
    ut_mat4d       xf;             /* --rotate/--translate/--scale/--shear, in order */
    bool           have_xf;
} cli;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int usage_error(const char *cmd, const char *fmt, const char *arg)
{
    fprintf(stderr, "utah %s: ", cmd);
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(utah --help lists the options)\n");
    return EXIT_USAGE;
}

static bool parse_int(const char *s, long lo, long hi, int *out)
{
    char *e;
    long v;
    if (!s || !*s)
        return false;
    errno = 0;
    v = strtol(s, &e, 10);
    if (*e || errno || v < lo || v > hi)
        return false;
    *out = (int)v;
    return true;
}

static bool parse_num(const char *s, double *out)
{
    char *e;
    double v;
    if (!s || !*s)
        return false;
    errno = 0;
    v = strtod(s, &e);
    if (*e || errno || !isfinite(v))
        return false;
    *out = v;
    return true;
}

/* "a,b,c" (n numbers separated by commas) */
static bool parse_list(const char *s, double *v, int n)
{
    char buf[256], *tok, *save = NULL;
    int i = 0;
    if (!s || strlen(s) >= sizeof buf)
        return false;
    strcpy(buf, s);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (i >= n || !parse_num(tok, &v[i]))
            return false;
        i++;
    }
    return i == n;
}

/* One transform flag into m: --rotate x:DEG | AX,AY,AZ:DEG, --translate X,Y,Z,
 * --scale S | X,Y,Z, --shear XY,XZ,YX,YZ,ZX,ZY. */
static bool parse_xf(const char *flag, const char *v, ut_mat4d *m)
{
    double a[6];
    if (!v)
        return false;
    if (!strcmp(flag, "--translate")) {
        if (!parse_list(v, a, 3))
            return false;
        *m = ut_m4d_translate(a[0], a[1], a[2]);
    } else if (!strcmp(flag, "--scale")) {
        if (parse_list(v, a, 1))
            a[1] = a[2] = a[0];
        else if (!parse_list(v, a, 3))
            return false;
        *m = ut_m4d_scale(a[0], a[1], a[2]);
    } else if (!strcmp(flag, "--shear")) {
        if (!parse_list(v, a, 6))
            return false;
        *m = ut_m4d_shear(a[0], a[1], a[2], a[3], a[4], a[5]);
    } else {
        const char *colon = strrchr(v, ':');
        char axis[200];
        double deg;
        if (!colon || (size_t)(colon - v) >= sizeof axis || !parse_num(colon + 1, &deg))
            return false;
        memcpy(axis, v, (size_t)(colon - v));
        axis[colon - v] = '\0';
        if (!strcmp(axis, "x")) *m = ut_m4d_rotate_x(deg);
        else if (!strcmp(axis, "y")) *m = ut_m4d_rotate_y(deg);
        else if (!strcmp(axis, "z")) *m = ut_m4d_rotate_z(deg);
        else if (parse_list(axis, a, 3) && (a[0] != 0 || a[1] != 0 || a[2] != 0))
            *m = ut_m4d_rotate_axis(ut_v3d(a[0], a[1], a[2]), deg);
        else
            return false;
    }
    return true;
}

/* Parse argv[2..] into c; returns 0 or an exit code. */
static int parse_args(cli *c, int argc, char **argv)
{
    int i;
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        bool ok = true, takes = true;
#define ENUM_OPT(flag, parser, field)                                     \
    if (!strcmp(a, flag)) {                                               \
        if (!v || !parser(v, &c->o.field))                                \
            return usage_error(c->cmd, "unknown value for " flag ": '%s'", v ? v : "(none)"); \
        i++;                                                              \
        continue;                                                         \
    }
        ENUM_OPT("--mode", ut_mode_parse, mode)
        ENUM_OPT("--visibility", ut_visibility_parse, raster.visibility)
        ENUM_OPT("--view", ut_view_parse, view)
        ENUM_OPT("--path", ut_path_parse, raster.path)
        ENUM_OPT("--filter", ut_filter_parse, raster.filter)
        ENUM_OPT("--fb", ut_fb_format_parse, fb.format)
        ENUM_OPT("--hw", ut_hw_parse, fb.hw)
        ENUM_OPT("--lighting", ut_lighting_parse, lighting)
        ENUM_OPT("--accel", ut_accel_parse, ray.accel)
        ENUM_OPT("--engine", ut_engine_parse, engine.kind)
#undef ENUM_OPT
        if (!strcmp(a, "--rotate") || !strcmp(a, "--translate") || !strcmp(a, "--scale") ||
            !strcmp(a, "--shear")) {
            ut_mat4d m;
            if (!parse_xf(a, v, &m))
                return usage_error(c->cmd, "bad value for the transform flag '%s' (--rotate "
                                   "x:30 or 1,1,0:45, --translate 1,0,0, --scale 2 or 1,2,1, "
                                   "--shear xy,xz,yx,yz,zx,zy)", a);
            c->xf = ut_m4d_mul(&m, &c->xf);      /* each flag applies after the ones before */
            c->have_xf = true;
            i++;
            continue;
        }
        if (!strcmp(a, "-o")) {
            if (!v)
                return usage_error(c->cmd, "-o needs a file name%s", "");
            c->out = v;
        } else if (!strcmp(a, "-W")) {
            ok = parse_int(v, 1, 65536, &c->o.width);
        } else if (!strcmp(a, "-H")) {
            ok = parse_int(v, 1, 65536, &c->o.height);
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
        } else if (!strcmp(a, "--tol")) {
            ok = parse_num(v, &c->o.tess.tol) && c->o.tess.tol > 0;
        } else if (!strcmp(a, "--cl-device")) {
            int dv;
            ok = parse_int(v, 0, 63, &dv);      /* numbered from 0 as info --devices lists */
            c->o.engine.cl_device = dv + 1;
        } else if (!strcmp(a, "--threads")) {
            ok = parse_int(v, 1, 256, &c->o.threads);
        } else if (!strcmp(a, "--depth")) {
            ok = parse_int(v, 1, 64, &c->o.ray.depth);
        } else if (!strcmp(a, "--line-offset")) {
            double f;
            ok = parse_num(v, &f) && f > 0 && f <= 1000;
            c->o.lines.offset = (float)f;
        } else if (!strcmp(a, "--target")) {
            ok = v && (!strcmp(v, "rgbaf32") || !strcmp(v, "rgba8"));
            if (ok)
                c->target = !strcmp(v, "rgba8") ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32;
        } else if (!strcmp(a, "--max-rmse")) {
            ok = parse_num(v, &c->max_rmse) && c->max_rmse >= 0;
            c->have_max_rmse = true;
        } else {
            takes = false;
            if (!strcmp(a, "--dither")) c->o.fb.dither = true;
            else if (!strcmp(a, "--depth-cue")) c->o.lines.depth_cue = true;
            else if (!strcmp(a, "--perspective-color")) c->o.raster.perspective_color = true;
            else if (!strcmp(a, "--spd")) c->o.ray.spd = true;
            else if (!strcmp(a, "--stats")) c->stats = true;
            else if (!strcmp(a, "--devices")) c->devices = true;
            else if (!strcmp(a, "--flip")) c->flip = true;
            else if (!strcmp(a, "--progress")) c->progress = true;
            else if (!strcmp(a, "--quiet")) c->quiet = true;
            else if (!strcmp(a, "--png16")) c->w.png_bits = 16;
            else if (!strcmp(a, "--exr-float")) c->w.exr_float = true;
            else if (!strcmp(a, "--srgb")) c->w.srgb = true;
            else if (a[0] == '-' && a[1])
                return usage_error(c->cmd, "unknown option '%s'", a);
            else if (!c->scene) c->scene = a;
            else if (!c->second) c->second = a;
            else return usage_error(c->cmd, "unexpected argument '%s'", a);
        }
        if (takes) {
            if (!ok)
                return usage_error(c->cmd, "bad value for %s", a);
            i++;
        }
    }
    return 0;
}

static int exit_for(ut_status st)
{
    switch (st) {
    case UT_OK: return 0;
    case UT_ERR_UNSUPPORTED: return EXIT_MISSING;
    case UT_ERR_ARG: return EXIT_USAGE;
    default: return EXIT_BAD_INPUT;
    }
}

static int fail(ut_context *ctx, ut_status st)
{
    fprintf(stderr, "utah: %s\n", ut_last_error(ctx));
    return exit_for(st);
}

/* Check before rendering that OUT can be written: a known extension whose feature is built
 * in, and an existing writable directory. */
static int check_output(const char *cmd, const char *out)
{
    ut_file_format f = ut_file_format_from_path(out);
    char dir[PATH_MAX];
    const char *slash = strrchr(out, '/');
    if (f == UT_FILE_FORMAT_DEFAULT) {
        fprintf(stderr, "utah %s: %s: unknown output extension (expected .png .exr .ppm .rgbx)\n",
                cmd, out);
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
    return 0;
}

static void print_vec(const char *label, ut_vec3d v)
{
    printf("%s%.6g %.6g %.6g", label, v.x, v.y, v.z);
}

static void json_plan(const ut_render_plan *p)
{
    printf("\"model\":{\"renderer\":\"%s\",\"zbuffer\":%s,\"zbuffer_bytes\":%lu,\"immediate\":%s,"
           "\"sample_buffer_bytes\":%lu,"
           "\"lighting\":%s,\"lights\":%lu,\"shadow_rays\":%s,\"secondary_rays\":%s,"
           "\"opencl\":%s,\"tessellation\":%s}",
           p->renderer, p->zbuffer ? "true" : "false", (unsigned long)p->zbuffer_bytes,
           p->immediate ? "true" : "false",
           (unsigned long)p->sample_buffer_bytes, p->lighting ? "true" : "false",
           (unsigned long)p->lights_used, p->shadow_rays ? "true" : "false",
           p->secondary_rays ? "true" : "false", p->opencl ? "true" : "false",
           p->tessellation ? "true" : "false");
}

static void print_plan(const ut_render_opts *o, const ut_render_plan *p, const ut_scene_info *inf)
{
    printf("render: %dx%d, mode %s, visibility %s, view %s, path %s, %d thread(s)\n", o->width,
           o->height, ut_mode_name(o->mode), ut_visibility_name(o->raster.visibility),
           ut_view_name(o->view), ut_path_name(o->raster.path), o->threads);
    printf("renderer: %s on %s\n", p->renderer, p->opencl ? "OpenCL" : "the CPU");
    printf("models: ");
    if (p->zbuffer)
        printf("z-buffer (%lu bytes%s)", (unsigned long)p->zbuffer_bytes,
               p->immediate ? ", immediate drawing" : "");
    else
        printf("no z-buffer");
    if (p->lighting)
        printf(", lighting with %lu light(s)%s", (unsigned long)p->lights_used,
               inf->lights ? "" : " (no lights in the scene: a white headlight)");
    else
        printf(", no lighting");
    printf(", %s", p->tessellation ? "tessellation of primitives/patches" : "no tessellation");
    printf(", %s", o->mode == UT_MODE_RAY
                       ? (p->secondary_rays ? "secondary rays" : "no secondary rays")
                       : "no rays");
    printf(", %s\n", p->opencl ? "an OpenCL context" : "no OpenCL context");
    if (!p->supported)
        printf("not supported in this build: %s\n", p->why_unsupported);
}

static int cmd_info(ut_context *ctx, cli *c)
{
    ut_scene *sc = NULL;
    ut_scene_info inf;
    ut_render_opts o;
    ut_render_plan plan;
    ut_status st;
    size_t i;
    if (c->devices && !c->scene) {       /* the OpenCL devices, numbered as --cl-device */
        ut_cl_device_info dv[64];
        size_t n = 0;
        if ((st = ut_cl_devices(ctx, dv, 64, &n)) != UT_OK)
            return fail(ctx, st);
        for (i = 0; i < n && i < 64; i++)
            printf("%lu: %s (%s; %s; driver %s)%s%s%s\n", (unsigned long)i, dv[i].name,
                   dv[i].platform, dv[i].version, dv[i].driver, dv[i].cpu ? " cpu" : "",
                   dv[i].fp64 ? " fp64" : " no-fp64 (--path fixed only, no ray kernels)",
                   i == 0 || !dv[i].cpu ? "" : "");
        return 0;
    }
    if (!c->scene)
        return usage_error("info", "needs a SCENE file (or --devices)%s", "");
    if ((st = ut_scene_load(ctx, c->scene, &sc)) != UT_OK)
        return fail(ctx, st);
    if (c->have_xf && (st = ut_scene_transform_objects(sc, &c->xf)) != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    ut_scene_get_info(sc, &inf);
    printf("scene: %s\n", c->scene);
    printf("objects: %lu (meshes %lu, spheres %lu, cones %lu, patch sets %lu, curves %lu, "
           "quadrics %lu)\n", (unsigned long)inf.objects, (unsigned long)inf.meshes,
           (unsigned long)inf.spheres, (unsigned long)inf.cones, (unsigned long)inf.patch_sets,
           (unsigned long)inf.curves, (unsigned long)inf.quadrics);
    printf("triangles: %lu, vertices: %lu, patches: %lu\n", (unsigned long)inf.triangles,
           (unsigned long)inf.vertices, (unsigned long)inf.patches);
    if (inf.bounds_min.x <= inf.bounds_max.x) {
        print_vec("bounds: ", inf.bounds_min);
        print_vec(" .. ", inf.bounds_max);
        printf("\n");
    } else {
        printf("bounds: empty\n");
    }
    printf("views: object%s\n", inf.has_camera ? ", camera" : " (no camera in the scene)");
    if (inf.has_camera) {
        ut_camera cam;
        if (ut_scene_view(sc, UT_VIEW_CAMERA, 1, &cam) == UT_OK) {
            print_vec("camera: from ", cam.from);
            print_vec(" at ", cam.at);
            print_vec(" up ", cam.up);
            printf(" angle %g hither %g\n", cam.fov_deg, cam.hither);
        }
    }
    printf("lights: %lu\n", (unsigned long)inf.lights);
    for (i = 0; i < inf.lights; i++) {
        ut_light l;
        ut_scene_get_light(sc, i, &l);
        printf("  light %lu: %s ", (unsigned long)i,
               l.kind == UT_LIGHT_KIND_POINT ? "point" : "directional");
        print_vec("", l.kind == UT_LIGHT_KIND_POINT ? l.position : l.direction);
        printf(" colour %g %g %g\n", l.color.x, l.color.y, l.color.z);
    }
    printf("materials: %lu (%lu specular, %lu transparent), textures: %lu\n",
           (unsigned long)inf.materials, (unsigned long)inf.reflective_materials,
           (unsigned long)inf.transparent_materials, (unsigned long)inf.textures);
    printf("background: %g %g %g%s\n", inf.background.x, inf.background.y, inf.background.z,
           inf.has_background ? "" : " (sky default)");
    if (inf.width)
        printf("size: %d x %d\n", inf.width, inf.height);
    if ((st = ut_render_opts_resolve(ctx, sc, &c->o, &o)) != UT_OK ||
        (st = ut_render_plan_make(ctx, sc, &o, c->target ? c->target : UT_PIXEL_FORMAT_RGBAF32,
                                   &plan)) != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    print_plan(&o, &plan, &inf);
    ut_scene_free(sc);
    return 0;
}

/* "\rutah: rendering  45%" on stderr, at most once per percent. */
typedef struct progress_state { int last; } progress_state;
static void show_progress(void *user, double f)
{
    progress_state *p = user;
    int pc = (int)(f * 100);
    if (pc == p->last)
        return;
    p->last = pc;
    fprintf(stderr, "\rutah: rendering %3d%%", pc);
    if (pc >= 100)
        fputc('\n', stderr);
    fflush(stderr);
}

static int cmd_render(ut_context *ctx, cli *c)
{
    progress_state ps = { -1 };
    ut_scene *sc = NULL;
    ut_image *img = NULL;
    ut_render_opts o;
    ut_render_stats rs;
    ut_status st;
    double t_parse, t_write = 0, t1;
    int rc;
    bool verbose = !c->quiet && (c->progress || isatty(2));
    if (!c->scene)
        return usage_error("render", "needs a SCENE file%s", "");
    if (!c->out)
        return usage_error("render", "needs -o OUT (.png .exr .ppm .rgbx)%s", "");
    if ((rc = check_output("render", c->out)) != 0)
        return rc;
    t_parse = now_ms();
    st = ut_scene_load(ctx, c->scene, &sc);
    t_parse = now_ms() - t_parse;
    if (st != UT_OK)
        return fail(ctx, st);
    if (c->have_xf && (st = ut_scene_transform_objects(sc, &c->xf)) != UT_OK)
        goto out;
    if ((st = ut_render_opts_resolve(ctx, sc, &c->o, &o)) != UT_OK)
        goto out;
    {
        ut_render_plan plan;
        if ((st = ut_render_plan_make(ctx, sc, &o, c->target ? c->target : UT_PIXEL_FORMAT_RGBAF32,
                                       &plan)) != UT_OK)
            goto out;
        if (!plan.supported) {
            fprintf(stderr, "utah: %s: %s\n", c->scene, plan.why_unsupported);
            ut_scene_free(sc);
            return EXIT_MISSING;
        }
    }
    if (verbose)
        fprintf(stderr, "utah: %s: loaded in %.1f ms; rendering %dx%d %s ...\n", c->scene,
                t_parse, o.width, o.height, ut_mode_name(o.mode));
    if ((st = ut_image_create(ctx, o.width, o.height,
                               c->target ? c->target : UT_PIXEL_FORMAT_RGBAF32, &img)) != UT_OK)
        goto out;
    if (verbose) {
        o.progress.fn = show_progress;
        o.progress.user = &ps;
    }
    if ((st = ut_render(ctx, sc, &o, img, &rs)) != UT_OK)
        goto out;
    t_write = now_ms();
    st = ut_image_write(img, c->out, &c->w);
    t_write = now_ms() - t_write;
    if (st != UT_OK)
        goto out;
    t1 = t_parse + rs.setup_ms + rs.render_ms + t_write;
    if (verbose)
        fprintf(stderr, "utah: wrote %s (%dx%d) in %.1f ms total\n", c->out, o.width, o.height,
                t1);
    if (c->stats) {
        printf("{\"scene\":\"%s\",\"output\":\"%s\",\"width\":%d,\"height\":%d,\"mode\":\"%s\","
               "\"visibility\":\"%s\",\"path\":\"%s\",\"engine\":\"%s\",\"threads\":%d,"
               "\"parse_ms\":%.3f,\"setup_ms\":%.3f,\"render_ms\":%.3f,\"write_ms\":%.3f,"
               "\"triangles_in\":%lu,\"triangles_clipped_away\":%lu,\"triangles_split\":%lu,"
               "\"triangles_culled\":%lu,\"triangles_drawn\":%lu,\"lines_drawn\":%lu,"
               "\"corners_reused\":%lu,\"pixels_shaded\":%lu,"
               "\"depth_tests\":%lu,\"depth_passes\":%lu,\"bytes_allocated\":%lu,"
               "\"order_splits\":%lu,\"bsp_nodes\":%lu,",
               c->scene, c->out, o.width, o.height, ut_mode_name(o.mode),
               ut_visibility_name(o.raster.visibility), ut_path_name(o.raster.path), rs.engine,
               o.threads, t_parse, rs.setup_ms, rs.render_ms, t_write,
               (unsigned long)(o.mode == UT_MODE_RAY ? rs.ray.triangles : rs.raster.triangles_in),
               (unsigned long)rs.raster.triangles_clipped_away,
               (unsigned long)rs.raster.triangles_split, (unsigned long)rs.raster.triangles_culled,
               (unsigned long)rs.raster.triangles_drawn, (unsigned long)rs.raster.lines_drawn,
               (unsigned long)rs.raster.corners_reused, (unsigned long)rs.raster.pixels_shaded,
               (unsigned long)rs.raster.depth_tests, (unsigned long)rs.raster.depth_passes,
               (unsigned long)rs.bytes_allocated, (unsigned long)rs.raster.order_splits,
               (unsigned long)rs.raster.bsp_nodes);
        if (o.mode == UT_MODE_RAY)
            printf("\"accel\":\"%s\",\"spd\":%s,\"depth\":%d,\"primitives\":%lu,"
                   "\"accel_build_ms\":%.3f,\"accel_bytes\":%lu,\"accel_nodes\":%lu,"
                   "\"rays_eye\":%lu,\"rays_eye_hit\":%lu,\"rays_reflect\":%lu,"
                   "\"rays_refract\":%lu,\"rays_shadow\":%lu,\"tests_triangle\":%lu,"
                   "\"tests_sphere\":%lu,\"tests_cone\":%lu,\"tests_quadric\":%lu,"
                   "\"accel_node_tests\":%lu,",
                   o.ray.accel == UT_ACCEL_GRID   ? "grid"
                   : o.ray.accel == UT_ACCEL_NONE ? "none"
                                                  : "bvh",
                   o.ray.spd ? "true" : "false", o.ray.depth, (unsigned long)rs.ray.primitives,
                   rs.ray.build_ms, (unsigned long)rs.ray.accel_bytes, (unsigned long)rs.ray.nodes,
                   (unsigned long)rs.ray.eye, (unsigned long)rs.ray.eye_hit,
                   (unsigned long)rs.ray.reflect, (unsigned long)rs.ray.refract,
                   (unsigned long)rs.ray.shadow, (unsigned long)rs.ray.tests_triangle,
                   (unsigned long)rs.ray.tests_sphere, (unsigned long)rs.ray.tests_cone,
                   (unsigned long)rs.ray.tests_quadric, (unsigned long)rs.ray.node_tests);
        if (rs.hw.machine) {
            char hj[4096];
            ut_hw_report_json(&rs.hw, hj, sizeof hj);
            printf("\"hw\":%s,", hj);
        }
        if (o.engine.kind == UT_ENGINE_CL)
            printf("\"cl_build_ms\":%.3f,\"cl_cache\":\"%s\",\"cl_upload_ms\":%.3f,"
                   "\"cl_kernel_ms\":%.3f,\"cl_download_ms\":%.3f,", rs.cl.build_ms,
                   rs.cl.cache == 1 ? "hit" : rs.cl.cache == 2 ? "miss" : "unused",
                   rs.cl.upload_ms, rs.cl.kernel_ms, rs.cl.download_ms);
        if (o.raster.path == UT_PATH_FIXED)
            printf("\"fixed_muls\":%lu,\"fixed_adds\":%lu,\"fixed_lookups\":%lu,",
                   (unsigned long)rs.raster.fixed_muls, (unsigned long)rs.raster.fixed_adds,
                   (unsigned long)rs.raster.fixed_lookups);
        json_plan(&rs.plan);
        printf("}\n");
    }
    if (rs.hw.machine && !c->quiet) {      /* the cycle report of --hw, on stderr */
        char ht[4096];
        ut_hw_report_text(&rs.hw, ht, sizeof ht);
        fputs(ht, stderr);
    }
out:
    ut_image_free(img);
    ut_scene_free(sc);
    return st == UT_OK ? 0 : fail(ctx, st);
}

static ut_status read_image(ut_context *ctx, const char *path, const cli *c, ut_image **out)
{
    if (ut_file_format_from_path(path) == UT_FILE_FORMAT_RGBX) {
        if (!c->o.width || !c->o.height)
            return ut_image_read_rgbx(ctx, path, 0, 0, out);
        return ut_image_read_rgbx(ctx, path, c->o.width, c->o.height, out);
    }
    return ut_image_read(ctx, path, out);
}

/* utah mesh IN -o OUT.obj [--tol E | --tess N] [--flip] [--stats]: every object of IN as
 * one OBJ mesh; --stats prints one JSON line with the triangle count and the error. */
static int cmd_mesh(ut_context *ctx, cli *c)
{
    ut_scene *sc = NULL;
    ut_mesh *m = NULL;
    ut_tess_opts to;
    ut_tess_stats ts;
    ut_status st;
    size_t n = c->out ? strlen(c->out) : 0;
    if (!c->scene || !c->out)
        return usage_error(c->cmd, "needs IN and -o OUT.obj%s", "");
    if (n < 4 || strcmp(c->out + n - 4, ".obj"))
        return usage_error(c->cmd, "the output must be a .obj file, not '%s'", c->out);
    if (c->o.tess.n && c->o.tess.tol > 0)
        return usage_error(c->cmd, "give --tess or --tol, not both%s", "");
    if ((st = ut_scene_load(ctx, c->scene, &sc)) != UT_OK)
        return fail(ctx, st);
    if (c->have_xf && (st = ut_scene_transform_objects(sc, &c->xf)) != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    memset(&to, 0, sizeof to);
    to.tess = c->o.tess.n;
    to.tol = c->o.tess.tol;
    to.flip = c->flip;
    to.measure = c->stats;
    st = ut_scene_tessellate(ctx, sc, &to, &m, &ts);
    ut_scene_free(sc);
    if (st == UT_OK)
        st = ut_mesh_write_obj(ctx, m, c->out);
    ut_mesh_free(m);
    if (st != UT_OK)
        return fail(ctx, st);
    if (ts.tol_clamped && !c->quiet)
        fprintf(stderr, "utah mesh: warning: the tolerance is below float resolution; "
                "clamped to %g\n", ts.tol);
    if (c->stats)
        printf("{\"input\":\"%s\",\"output\":\"%s\",\"triangles\":%lu,\"vertices\":%lu,"
               "\"patches\":%lu,\"tess\":%d,\"tol\":%.6g,\"tol_clamped\":%s,"
               "\"max_error\":%.6g,\"rms_error\":%.6g,\"max_normal_deg\":%.6g,"
               "\"samples\":%lu,\"tess_ms\":%.3f}\n", c->scene, c->out,
               (unsigned long)ts.triangles, (unsigned long)ts.vertices,
               (unsigned long)ts.patches, c->o.tess.n, ts.tol, ts.tol_clamped ? "true" : "false",
               ts.max_error, ts.rms_error, ts.max_normal_deg, (unsigned long)ts.samples, ts.ms);
    return 0;
}

static int cmd_diff(ut_context *ctx, cli *c)
{
    ut_image *a = NULL, *b = NULL;
    ut_diff d;
    ut_status st;
    int i, rc = 0;
    static const char *const ch[4] = { "R", "G", "B", "A" };
    if (!c->scene || !c->second)
        return usage_error("diff", "needs two images: utah diff A B [--max-rmse X]%s", "");
    if ((st = read_image(ctx, c->scene, c, &a)) != UT_OK ||
        (st = read_image(ctx, c->second, c, &b)) != UT_OK) {
        ut_image_free(a);
        return fail(ctx, st);
    }
    st = ut_image_diff(a, b, &d);
    if (st != UT_OK) {
        rc = fail(ctx, st);
        if (rc == EXIT_USAGE)
            rc = EXIT_BAD_INPUT;    /* size mismatch: a failed check, not bad usage */
        goto out;
    }
    printf("%-8s %12s %12s\n", "channel", "rmse", "max_abs");
    for (i = 0; i < d.channels; i++)
        printf("%-8s %12.6f %12.6f\n", ch[i], d.rmse[i], d.max_abs[i]);
    printf("%-8s %12.6f %12.6f\n", "all", d.rmse_all, d.max_abs_all);
    if (isinf(d.psnr))
        printf("psnr     inf dB (identical)\n");
    else
        printf("psnr     %.3f dB\n", d.psnr);
    printf("pixels differing (> 1/510): %lu of %lu (%.4f%%); worst at (%d, %d)\n",
           (unsigned long)d.pixels_differing,
           (unsigned long)ut_image_width(a) * (unsigned long)ut_image_height(a),
           100.0 * (double)d.pixels_differing /
               ((double)ut_image_width(a) * ut_image_height(a)),
           d.worst_x, d.worst_y);
    if (c->have_max_rmse && d.rmse_all > c->max_rmse) {
        fprintf(stderr, "utah diff: rmse %.6f is above --max-rmse %g\n", d.rmse_all,
                c->max_rmse);
        rc = EXIT_BAD_INPUT;
    }
out:
    ut_image_free(a);
    ut_image_free(b);
    return rc;
}

/* utah hw tms34020|sgi-gtx|i860|vram [-W N -H N --bpp N --hz F]: each model's headline
 * figures beside the seed figures (docs/hardware.md). */
static int cmd_hw(int argc, char **argv)
{
    ut_hw_vram_desc vd;
    ut_hw_figures f;
    ut_status st;
    const char *m = argc > 2 ? argv[2] : NULL;
    size_t i;
    int k;
    memset(&vd, 0, sizeof vd);
    if (!m || m[0] == '-')
        return usage_error("hw", "needs a report: tms34020 | sgi-gtx | i860 | vram%s", "");
    for (k = 3; k < argc; k++) {
        const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
        char *end = NULL;
        if (!v)
            return usage_error("hw", "'%s' needs a value", a);
        if (!strcmp(a, "-W") || !strcmp(a, "-H") || !strcmp(a, "--bpp")) {
            int n;
            if (!parse_int(v, 1, 16384, &n))
                return usage_error("hw", "bad value for %s", a);
            *(!strcmp(a, "-W") ? &vd.width : !strcmp(a, "-H") ? &vd.height : &vd.bpp) = n;
        } else if (!strcmp(a, "--hz")) {
            vd.hz = strtod(v, &end);
            if (end == v || *end || !(vd.hz > 0))
                return usage_error("hw", "bad value for %s", a);
        } else {
            return usage_error("hw", "unknown option '%s'", a);
        }
        k++;
    }
    st = ut_hw_model_figures(m, &vd, &f);
    if (st == UT_ERR_ARG)
        return usage_error("hw", "unknown report '%s' (tms34020 | sgi-gtx | i860 | vram)", m);
    if (st != UT_OK) {
        fprintf(stderr, "utah hw: %s: size, bpp or rate out of range\n", m);
        return EXIT_BAD_INPUT;
    }
    printf("%-60s %14s %-9s %14s %8s\n", m, "model", "unit", "seed", "diff");
    for (i = 0; i < f.n; i++) {
        const ut_hw_figure *g = &f.f[i];
        char seed[48] = "-", diff[24] = "-";
        if (g->seed_lo != 0 || g->seed_hi != 0) {
            if (g->seed_lo == g->seed_hi)
                snprintf(seed, sizeof seed, "%.6g", g->seed_lo);
            else
                snprintf(seed, sizeof seed, "%.6g-%.6g", g->seed_lo, g->seed_hi);
            snprintf(diff, sizeof diff, "%+.1f%%", 100 * ut_hw_figure_rel_diff(g));
        }
        printf("%-60s %14.*f %-9s %14s %8s\n", g->what,
               g->model >= 1000 ? 0 : g->model >= 10 ? 2 : 4, g->model, g->unit, seed, diff);
    }
    return 0;
}

/* utah bench [SUITE] [--csv F] [--reps N]: run the speed-against-error programs that
 * `make bench` builds beside this binary (build/bench/bench_SUITE; all of them when SUITE is
 * omitted), passing the options through.  Exit 3 when they are not built. */
static int cmd_bench(int argc, char **argv)
{
    static const char *const suites[] = { "parse", "io", "raster", "visibility", "texture",
                                          "tess", "ray", "hw", "fixed", "ref" };
    const char *suite = argc > 2 && argv[2][0] != '-' ? argv[2] : NULL;
    char dir[PATH_MAX], path[PATH_MAX + 64], cmd[4 * PATH_MAX];
    const char *slash = strrchr(argv[0], '/');
    size_t i, n = 0, ran = 0;
    int k, rc = 0;
    if (slash && (size_t)(slash - argv[0]) < sizeof dir) {
        memcpy(dir, argv[0], (size_t)(slash - argv[0]));
        dir[slash - argv[0]] = '\0';
    } else {
        strcpy(dir, ".");
    }
    for (i = 0; i < sizeof suites / sizeof suites[0]; i++) {
        size_t len;
        if (suite && strcmp(suite, suites[i]))
            continue;
        n++;
        snprintf(path, sizeof path, "%s/bench/bench_%s", dir, suites[i]);
        if (access(path, X_OK) != 0)
            continue;
        len = (size_t)snprintf(cmd, sizeof cmd, "'%s'", path);
        for (k = suite ? 3 : 2; k < argc && len < sizeof cmd; k++) {
            if (strchr(argv[k], '\'')) {
                fprintf(stderr, "utah bench: quotes in arguments are not supported\n");
                return EXIT_USAGE;
            }
            len += (size_t)snprintf(cmd + len, sizeof cmd - len, " '%s'", argv[k]);
        }
        if (len >= sizeof cmd)
            return EXIT_USAGE;
        ran++;
        if (system(cmd) != 0)
            rc = EXIT_BAD_INPUT;
    }
    if (suite && n == 0) {
        fprintf(stderr, "utah bench: unknown suite '%s' (parse io raster visibility texture tess "
                        "ray hw fixed ref)\n", suite);
        return EXIT_USAGE;
    }
    if (ran == 0) {
        fprintf(stderr, "utah bench: no bench programs beside %s: run 'make bench' first\n",
                argv[0]);
        return EXIT_MISSING;
    }
    return rc;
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

int main(int argc, char **argv)
{
    ut_context *ctx = NULL;
    ut_context_desc desc;
    char cache[PATH_MAX];
    cli c;
    int rc;
    if (argc < 2) {
        fputs(usage_text, stderr);
        return EXIT_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("utah %s (features:%s%s%s)\n", UT_VERSION_STRING,
               ut_feature_available(UT_FEATURE_PNG) ? " png" : "",
               ut_feature_available(UT_FEATURE_EXR) ? " exr" : "",
               ut_feature_available(UT_FEATURE_OPENCL) ? " cl" : "");
        return 0;
    }
    memset(&c, 0, sizeof c);
    c.cmd = argv[1];
    c.xf = ut_m4d_identity();
    if (strcmp(c.cmd, "render") && strcmp(c.cmd, "info") && strcmp(c.cmd, "diff") &&
        strcmp(c.cmd, "mesh") && strcmp(c.cmd, "hw") && strcmp(c.cmd, "bench")) {
        fprintf(stderr, "utah: unknown command '%s'\n%s", c.cmd, usage_text);
        return EXIT_USAGE;
    }
    if (!strcmp(c.cmd, "hw"))
        return cmd_hw(argc, argv);
    if (!strcmp(c.cmd, "bench"))
        return cmd_bench(argc, argv);
    if ((rc = parse_args(&c, argc, argv)) != 0)
        return rc;
    memset(&desc, 0, sizeof desc);
    desc.threads = c.o.threads;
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
    else
        rc = cmd_diff(ctx, &c);
    ut_context_destroy(ctx);
    return rc;
}
