/* tools/cli_scene.c: the utah commands over scenes and images: info (what a scene holds and
 * what a render of it models), render, mesh (patches and surfaces to OBJ) and diff. */
#include "cli.h"
#include <unistd.h>

static void print_vec(const char *label, ut_vec3d v)
{
    printf("%s%.6g %.6g %.6g", label, v.x, v.y, v.z);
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
    if (o->mode == UT_MODE_VOLUME && o->volume.method == UT_VOLUME_SPLAT)
        printf("volume: splat, Gaussian footprints back to front on one thread\n");
    else if (o->mode == UT_MODE_VOLUME)
        printf("volume: %s, %s reconstruction, samples %g voxel apart%s%s\n",
               ut_volume_method_name(o->volume.method), ut_volume_interp_name(o->volume.interp),
               o->raster.path == UT_PATH_REF && o->volume.step > 0.0625 ? 0.0625 : o->volume.step,
               o->raster.path == UT_PATH_REF ? " (the double-precision reference)" : "",
               o->volume.no_skip || o->raster.path == UT_PATH_REF ? ", no empty-space skipping"
                                                                 : ", min/max-block skipping");
    if (!p->supported)
        printf("not supported in this build: %s\n", p->why_unsupported);
}

int scene_setup(ut_context *ctx, const cli *c, ut_scene *sc)
{
    ut_status st = UT_OK;
    const char *w;
    size_t i;
    if (c->have_crease)
        st = ut_scene_set_crease(sc, c->crease);
    if (st == UT_OK && c->transfer)
        st = ut_scene_load_transfer(ctx, sc, c->transfer);
    if (st == UT_OK && c->have_xf)
        st = ut_scene_transform_objects(sc, &c->xf);
    for (i = 0; st == UT_OK && !c->quiet && (w = ut_scene_warning(sc, i)) != NULL; i++)
        fprintf(stderr, "utah: warning: %s\n", w);
    if (st != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    return 0;
}

/* What --mode radiosity models of the scene (printed in that mode, or when a material
 * emits): the mesh triangles that become patches, the emitters, what is left out. */
static void print_radiosity(const ut_scene *sc, const ut_render_opts *o,
                            const ut_scene_info *inf)
{
    size_t i, emitters = 0, out = inf->spheres + inf->cones + inf->patch_sets + inf->quadrics;
    ut_material m;
    for (i = 0; i < inf->materials; i++)
        if (ut_scene_get_material(sc, i, &m) && (m.emit.x > 0 || m.emit.y > 0 || m.emit.z > 0))
            emitters++;
    if (o->mode == UT_MODE_RAY && o->ray.radiosity) {
        printf("two-pass: the radiosity of %lu mesh triangles (%lu emitting material(s)) is "
               "the diffuse and ambient term of the ray tracer's hits on them; highlights, "
               "reflection and refraction are Whitted's; %lu object(s) keep Whitted's local "
               "shading (docs/radiosity.md)\n", (unsigned long)inf->triangles,
               (unsigned long)emitters, (unsigned long)out);
        return;
    }
    if (o->mode != UT_MODE_RADIOSITY && !emitters)
        return;
    printf("radiosity: %lu mesh triangles as patches (coplanar pairs merged into quads), %lu "
           "emitting material(s), %lu object(s) left out (spheres, cones, patches, quadrics; "
           "diffuse only, docs/radiosity.md)\n", (unsigned long)inf->triangles,
           (unsigned long)emitters, (unsigned long)out);
}

/* --visibility bsp in world space: the tree a render builds (nodes, pieces after splits,
 * splits, depth), from a render of the frame into scratch (so only when asked for). */
static void print_bsp(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                      const ut_render_plan *p)
{
    ut_image *img = NULL;
    ut_render_stats rs;
    bool filled = o->mode == UT_MODE_UNLIT || o->mode == UT_MODE_FLAT ||
                  o->mode == UT_MODE_GOURAUD || o->mode == UT_MODE_PHONG;
    if (!p->supported || !filled || o->raster.visibility != UT_VISIBILITY_BSP ||
        o->raster.bsp_space == UT_BSP_SPACE_SCREEN)
        return;
    if (ut_image_create(ctx, o->width, o->height, UT_PIXEL_FORMAT_RGBA8, &img) != UT_OK ||
        ut_render(ctx, sc, o, img, &rs) != UT_OK)
        printf("bsp: world tree not built: %s\n", ut_last_error(ctx));
    else if (!rs.raster.bsp_world_builds)
        printf("bsp: world tree over its split bound: the screen-space tree draws\n");
    else
        printf("bsp: world tree of %lu nodes, %lu polygons after %lu splits, depth %lu\n",
               (unsigned long)rs.raster.bsp_nodes, (unsigned long)rs.raster.bsp_pieces,
               (unsigned long)rs.raster.order_splits, (unsigned long)rs.raster.bsp_depth);
    ut_image_free(img);
}

int cmd_info(ut_context *ctx, cli *c)
{
    ut_scene *sc = NULL;
    ut_scene_info inf;
    ut_render_opts o;
    ut_render_plan plan;
    ut_scene_time t = frame_time(c, c->have_frame ? c->frame_n : c->frame_a);
    ut_status st;
    size_t i;
    int rc;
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
    if ((st = ut_scene_load_frame(ctx, c->scene, &t, &sc)) != UT_OK)
        return fail(ctx, st);
    if ((rc = scene_setup(ctx, c, sc)) != 0)
        return rc;
    if ((st = ut_scene_generate_normals(sc)) != UT_OK)    /* so the counts below are true */
        return fail(ctx, st);
    ut_scene_get_info(sc, &inf);
    printf("scene: %s\n", c->scene);
    printf("objects: %lu (meshes %lu, spheres %lu, cones %lu, patch sets %lu, curves %lu, "
           "quadrics %lu)\n", (unsigned long)inf.objects, (unsigned long)inf.meshes,
           (unsigned long)inf.spheres, (unsigned long)inf.cones, (unsigned long)inf.patch_sets,
           (unsigned long)inf.curves, (unsigned long)inf.quadrics);
    printf("triangles: %lu, vertices: %lu, patches: %lu\n", (unsigned long)inf.triangles,
           (unsigned long)inf.vertices, (unsigned long)inf.patches);
    if (inf.smoothed_meshes || inf.repaired_normals)
        printf("normals: %lu generated in %lu mesh(es), %lu zero-length given ones "
               "replaced\n", (unsigned long)inf.generated_normals,
               (unsigned long)inf.smoothed_meshes, (unsigned long)inf.repaired_normals);
    if (inf.bounds_min.x <= inf.bounds_max.x) {
        print_vec("bounds: ", inf.bounds_min);
        print_vec(" .. ", inf.bounds_max);
        printf("\n");
    } else {
        printf("bounds: empty\n");
    }
    if (inf.animated)
        printf("animated: clock %g, frame %ld\n", t.clock, t.frame);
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
    for (i = 0; i < ut_scene_volume_count(sc); i++) {
        ut_volume_info vi;
        if (ut_scene_get_volume(sc, i, &vi) != UT_OK)
            continue;
        printf("volume %lu: dims %d x %d x %d, type %s, range %.6g .. %.6g, spacing %.6g %.6g "
               "%.6g, bytes %lu", (unsigned long)i, vi.dims[0], vi.dims[1], vi.dims[2],
               ut_voxel_type_name(vi.type), vi.min, vi.max, vi.spacing[0], vi.spacing[1],
               vi.spacing[2], (unsigned long)vi.bytes);
        if (vi.nan_voxels)
            printf(", %lu NaN voxels (read as the minimum)", (unsigned long)vi.nan_voxels);
        printf("\n");
    }
    if (ut_scene_volume_count(sc))
        printf("transfer function: %lu point(s)%s\n",
               (unsigned long)ut_scene_transfer_points(sc),
               ut_scene_transfer_points(sc) ? "" : " (the default ramp)");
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
        (st = ut_render_plan_make(ctx, sc, &o, cli_target(c), &plan)) != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    print_plan(&o, &plan, &inf);
    print_radiosity(sc, &o, &inf);
    print_bsp(ctx, sc, &o, &plan);
    ut_scene_free(sc);
    return 0;
}

/* "\rutah: rendering  45%  ETA 12 s" on stderr, at most once per percent; the estimate
 * (elapsed time scaled by what is left) once a second has passed; 100% ends the line with the
 * time taken. */
typedef struct progress_state { int last; double t0; } progress_state;
static bool show_progress(void *user, double f)
{
    progress_state *p = user;
    int pc = (int)(f * 100);
    double el = (now_ms() - p->t0) / 1000;
    if (pc == p->last)
        return true;
    p->last = pc;
    if (pc >= 100)
        fprintf(stderr, "\rutah: rendering 100%%  (%.1f s)          \n", el);
    else if (el >= 1 && f > 0.01)
        fprintf(stderr, "\rutah: rendering %3d%%  ETA %.0f s     ", pc, el * (1 - f) / f);
    else
        fprintf(stderr, "\rutah: rendering %3d%%", pc);
    fflush(stderr);
    return true;
}

ut_pixel_format cli_target(const cli *c)
{
    ut_file_format f = c->out ? ut_file_format_from_path(c->out) : UT_FILE_FORMAT_DEFAULT;
    if (c->target)
        return c->target;
    /* 5-/6-bit framebuffers and --range quantize twice: their floats round differently */
    if (c->w.srgb || c->alpha || (f == UT_FILE_FORMAT_PNG && c->w.png_bits == 16) ||
        c->o.fb.format == UT_FB_FORMAT_RGB555 || c->o.fb.format == UT_FB_FORMAT_RGB565 ||
        c->o.fb.range_lo || c->o.fb.range_hi)
        return UT_PIXEL_FORMAT_RGBAF32;
    return f == UT_FILE_FORMAT_PNG || f == UT_FILE_FORMAT_PPM || f == UT_FILE_FORMAT_RGBX
           ? UT_PIXEL_FORMAT_RGBA8 : UT_PIXEL_FORMAT_RGBAF32;
}

/* Load (at time t), set up and render the scene into k; the scene and image of a frame
 * before are reused when its numbers read neither clock nor frame. */
#define DRAWN_SVG (-2)                     /* draw's answer: the SVG is written */

/* -o OUT.svg: the lines as vectors (ut_render_lines), written at once; only the line modes
 * (exit 2 naming them otherwise). */
static int draw_svg(ut_context *ctx, cli *c, frame_keep *k, ut_render_stats *rs)
{
    ut_line_set ls;
    ut_status st;
    memset(rs, 0, sizeof *rs);
    if (c->have_region || (k->o.mode != UT_MODE_WIRE && k->o.mode != UT_MODE_HIDDEN) ||
        (k->o.mode == UT_MODE_HIDDEN && k->o.lines.method != UT_LINES_APPEL)) {
        fprintf(stderr, "utah render: %s: SVG output is for --mode wire and --mode hidden "
                "(with --lines appel, the default), whole frames; found --mode %s%s%s "
                "(write .png, .exr, .ppm or .rgbx)\n", c->out, ut_mode_name(k->o.mode),
                k->o.mode == UT_MODE_HIDDEN ? " --lines " : "",
                k->o.mode == UT_MODE_HIDDEN ? ut_line_method_name(k->o.lines.method) : "");
        return EXIT_USAGE;
    }
    if ((st = ut_render_lines(ctx, k->sc, &k->o, &ls)) != UT_OK)
        return fail(ctx, st);
    c->w.temp_fn = cli_temp_hook;
    st = ut_line_set_write_svg(ctx, &ls, c->out, &c->w);
    rs->raster.lines_drawn = ls.n;
    ut_line_set_free(ctx, &ls);
    return st != UT_OK ? fail(ctx, st) : DRAWN_SVG;
}

static int draw(ut_context *ctx, cli *c, const ut_scene_time *t, frame_keep *k,
                ut_render_stats *rs, double *t_parse, bool verbose, progress_state *ps)
{
    ut_scene_info inf;
    ut_render_plan plan;
    ut_status st;
    int rc;
    if (k->sc && k->img) {
        ut_scene_get_info(k->sc, &inf);
        if (!inf.animated) {
            memset(rs, 0, sizeof *rs);
            return -1;                       /* the same image as the frame before */
        }
    }
    ut_image_free(k->img);
    ut_scene_free(k->sc);
    k->img = NULL;
    k->sc = NULL;
    *t_parse = now_ms();
    st = ut_scene_load_frame(ctx, c->scene, t, &k->sc);
    *t_parse = now_ms() - *t_parse;
    if (st != UT_OK)
        return fail(ctx, st);
    ut_scene_get_info(k->sc, &inf);
    if (inf.objects == 0 && !inf.has_camera && !ut_scene_volume_count(k->sc)) {
        /* nothing to draw and nowhere to look */
        fprintf(stderr, "utah: %s: expected at least one object (or a camera), found an "
                "empty scene\n", c->scene);
        return EXIT_BAD_INPUT;
    }
    if ((rc = scene_setup(ctx, c, k->sc)) != 0) {
        k->sc = NULL;                        /* scene_setup freed it */
        return rc;
    }
    if ((st = ut_render_opts_resolve(ctx, k->sc, &c->o, &k->o)) != UT_OK ||
        (st = ut_render_plan_make(ctx, k->sc, &k->o, cli_target(c), &plan)) != UT_OK)
        return fail(ctx, st);
    if (!plan.supported) {
        fprintf(stderr, "utah: %s: %s\n", c->scene, plan.why_unsupported);
        return EXIT_MISSING;
    }
    if (c->have_region && (c->region[2] > k->o.width || c->region[3] > k->o.height)) {
        fprintf(stderr, "utah render: --region %d,%d,%d,%d lies outside the %d x %d frame\n"
                "(utah render --help lists its options)\n", c->region[0], c->region[1],
                c->region[2], c->region[3], k->o.width, k->o.height);
        return EXIT_USAGE;
    }
    if (is_svg(c->out))
        return draw_svg(ctx, c, k, rs);
    if (c->have_region) {                /* only these pixels, into an image their size */
        k->o.region.x0 = c->region[0];
        k->o.region.y0 = c->region[1];
        k->o.region.x1 = c->region[2];
        k->o.region.y1 = c->region[3];
        c->w.origin.placed = true;       /* the place in the file's metadata too */
        c->w.origin.x = c->region[0];
        c->w.origin.y = c->region[1];
        c->w.origin.full_width = k->o.width;
        c->w.origin.full_height = k->o.height;
    }
    if (verbose)
        fprintf(stderr, "utah: %s: loaded in %.1f ms; rendering %dx%d %s ...\n", c->scene,
                *t_parse, k->o.width, k->o.height, ut_mode_name(k->o.mode));
    if ((st = ut_image_create(ctx, c->have_region ? c->region[2] - c->region[0] : k->o.width,
                               c->have_region ? c->region[3] - c->region[1] : k->o.height,
                               cli_target(c), &k->img)) != UT_OK)
        return fail(ctx, st);
    if (verbose) {
        ps->t0 = now_ms();
        k->o.progress.fn = show_progress;
        k->o.progress.user = ps;
    }
    if ((st = ut_render(ctx, k->sc, &k->o, k->img, rs)) != UT_OK)
        return fail(ctx, st);
    k->o.progress.fn = NULL;
    if (rs->warning && !c->quiet)
        fprintf(stderr, "utah: warning: %s: %s\n", c->scene, rs->warning);
    return 0;
}

int render_frame(ut_context *ctx, cli *c, const ut_scene_time *t, frame_keep *k)
{
    progress_state ps = { -1, 0 };
    ut_render_stats rs;
    ut_status st;
    double t_parse = 0, t_write, t1;
    int rc;
    bool verbose = !c->quiet && (c->progress || isatty(2));
    if ((rc = check_output("render", c->out, c->w.force)) != 0)
        return rc;
    /* --alpha: coverage in alpha, premultiplied colour (EXR's convention; PNG gets RGBA with
     * straight alpha) */
    if (c->alpha) {
        c->o.alpha = true;
        c->w.premultiplied = true;
        c->w.png_alpha = true;
    }
    if ((rc = draw(ctx, c, t, k, &rs, &t_parse, verbose, &ps)) > 0)
        return rc;
    if (rc == DRAWN_SVG)                   /* written already */
        return 0;
    t_write = now_ms();
    c->w.temp_fn = cli_temp_hook;          /* a signal mid-write removes the temporary */
    st = ut_image_write(k->img, c->out, &c->w);
    t_write = now_ms() - t_write;
    if (st != UT_OK)
        return fail(ctx, st);
    t1 = t_parse + rs.setup_ms + rs.render_ms + t_write;
    if (verbose)
        fprintf(stderr, "utah: wrote %s (%dx%d) in %.1f ms total\n", c->out, k->o.width,
                k->o.height, t1);
    if (c->stats)
        print_render_stats(ctx, c, &k->o, &rs, t_parse, t_write);
    if (rs.hw.machine && !c->quiet) {      /* the cycle report of --hw, on stderr */
        char ht[4096];
        ut_hw_report_text(&rs.hw, ht, sizeof ht);
        fputs(ht, stderr);
    }
    return 0;
}

static ut_status read_image(ut_context *ctx, const char *path, const cli *c, ut_image **out)
{
    if (ut_file_format_from_path(path) == UT_FILE_FORMAT_RGBX)
        return ut_image_read_rgbx(ctx, path, c->o.width, c->o.height, out);
    return ut_image_read(ctx, path, out);
}

/* utah mesh IN -o OUT.obj|OUT.ply [--tol E | --tess N] [--flip] [--stats]: every object of
 * IN as one OBJ or PLY mesh; --stats prints one JSON line with the triangle count and the error. */
/* The mesh output of `utah mesh`: PLY for a .ply path, else OBJ. */
static ut_status write_mesh(ut_context *ctx, const ut_mesh *m, const char *path,
                            const ut_write_opts *w)
{
    size_t n = strlen(path);
    if (n >= 4 && !strcmp(path + n - 4, ".ply"))
        return ut_mesh_write_ply(ctx, m, NULL, path, w);
    return ut_mesh_write_obj_opts(ctx, m, path, w);
}

static size_t scene_objects(const ut_scene *sc)
{
    ut_scene_info inf;
    ut_scene_get_info(sc, &inf);
    return inf.objects;
}

/* utah mesh VOLUME --iso V: the first volume's isosurface (default: the middle of its
 * range) by marching cubes. */
static int mesh_volume(ut_context *ctx, cli *c, ut_scene *sc)
{
    ut_volume_info vi;
    ut_mesh *m = NULL;
    ut_mesh_desc md;
    ut_status st;
    double iso, t0 = now_ms(), ms;
    if ((st = ut_scene_get_volume(sc, 0, &vi)) != UT_OK) {
        ut_scene_free(sc);
        return fail(ctx, st);
    }
    iso = c->o.volume.has_iso ? c->o.volume.iso : 0.5 * (vi.min + vi.max);
    {
        ut_isosurface_opts io;
        memset(&io, 0, sizeof io);
        io.table = c->mc;
        io.normals = c->mc_normals;
        st = ut_scene_isosurface_opts(ctx, sc, 0, iso, &io, &m);
    }
    ms = now_ms() - t0;
    ut_scene_free(sc);
    if (st == UT_OK) {
        ut_mesh_get(m, &md);
        if (md.n_tris == 0) {
            fprintf(stderr, "utah mesh: %s: no surface at the isovalue %g (the volume's range "
                    "is %g .. %g)\n", c->scene, iso, vi.min, vi.max);
            ut_mesh_free(m);
            return EXIT_BAD_INPUT;
        }
        c->w.temp_fn = cli_temp_hook;
        st = write_mesh(ctx, m, c->out, &c->w);
    }
    if (st == UT_OK && c->stats) {
        jw w;
        jw_begin(&w, stdout);
        jw_str(&w, "input", c->scene);
        jw_str(&w, "output", c->out);
        jw_numg(&w, "iso", iso);
        jw_int(&w, "triangles", (unsigned long)md.n_tris);
        jw_int(&w, "vertices", (unsigned long)md.n_positions);
        jw_num(&w, "mesh_ms", ms, 3);
        jw_end(&w);
    }
    ut_mesh_free(m);
    return st == UT_OK ? 0 : fail(ctx, st);
}

int cmd_mesh(ut_context *ctx, cli *c)
{
    ut_scene *sc = NULL;
    ut_mesh *m = NULL;
    ut_tess_opts to;
    ut_tess_stats ts;
    ut_status st;
    int rc;
    size_t n = c->out ? strlen(c->out) : 0;
    if (!c->scene || !c->out)
        return usage_error(c->cmd, "needs IN and -o OUT.obj|OUT.ply%s", "");
    if (n < 4 || (strcmp(c->out + n - 4, ".obj") && strcmp(c->out + n - 4, ".ply")))
        return usage_error(c->cmd, "the output must be a .obj or .ply file, not '%s'", c->out);
    if (c->o.tess.n && c->o.tess.tol > 0)
        return usage_error(c->cmd, "give --tess or --tol, not both%s", "");
    if ((rc = check_target(c->out, c->w.force)) != 0)
        return rc;
    if ((st = ut_scene_load(ctx, c->scene, &sc)) != UT_OK)
        return fail(ctx, st);
    if ((rc = scene_setup(ctx, c, sc)) != 0)
        return rc;
    if (ut_scene_volume_count(sc) && (c->o.volume.has_iso || !scene_objects(sc)))
        return mesh_volume(ctx, c, sc);
    memset(&to, 0, sizeof to);
    to.tess = c->o.tess.n;
    to.tol = c->o.tess.tol;
    to.flip = c->flip;
    to.measure = c->stats;
    st = ut_scene_tessellate(ctx, sc, &to, &m, &ts);
    ut_scene_free(sc);
    if (st == UT_OK) {
        ut_mesh_desc md;
        ut_mesh_get(m, &md);
        if (md.n_tris == 0) {
            fprintf(stderr, "utah mesh: %s: no surface to tessellate (the scene holds no "
                    "triangles, patches or surfaces; curves are lines)\n", c->scene);
            ut_mesh_free(m);
            return EXIT_BAD_INPUT;
        }
    }
    if (st == UT_OK) {
        c->w.temp_fn = cli_temp_hook;      /* a signal mid-write removes the temporary */
        st = write_mesh(ctx, m, c->out, &c->w);
    }
    ut_mesh_free(m);
    if (st != UT_OK)
        return fail(ctx, st);
    if (ts.tol_clamped && !c->quiet)
        fprintf(stderr, "utah mesh: warning: the tolerance is below float resolution; "
                "clamped to %g\n", ts.tol);
    if (c->stats) {
        jw w;
        jw_begin(&w, stdout);
        jw_str(&w, "input", c->scene);
        jw_str(&w, "output", c->out);
        jw_int(&w, "triangles", (unsigned long)ts.triangles);
        jw_int(&w, "vertices", (unsigned long)ts.vertices);
        jw_int(&w, "patches", (unsigned long)ts.patches);
        jw_sint(&w, "tess", c->o.tess.n);
        jw_numg(&w, "tol", ts.tol);
        jw_bool(&w, "tol_clamped", ts.tol_clamped);
        jw_numg(&w, "max_error", ts.max_error);
        jw_numg(&w, "rms_error", ts.rms_error);
        jw_numg(&w, "max_normal_deg", ts.max_normal_deg);
        jw_int(&w, "samples", (unsigned long)ts.samples);
        jw_num(&w, "tess_ms", ts.ms, 3);
        jw_end(&w);
    }
    return 0;
}

int cmd_diff(ut_context *ctx, cli *c)
{
    ut_image *a = NULL, *b = NULL;
    ut_diff d;
    ut_status st;
    int i, rc = 0;
    static const char *const ch[4] = { "R", "G", "B", "A" };
    if (!c->scene || !c->second)
        return usage_error("diff", "needs two images: utah diff A B [--max-rmse X]%s", "");
    for (i = 0; i < 2; i++) {       /* raw RGBx has no header: the size must be given */
        const char *p = i ? c->second : c->scene;
        if (ut_file_format_from_path(p) == UT_FILE_FORMAT_RGBX && (!c->o.width || !c->o.height))
            return usage_error("diff", "%s is raw RGBx, which has no header: give its size "
                               "with -W N -H N", p);
    }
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
