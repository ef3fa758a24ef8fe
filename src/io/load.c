/* src/io/load.c: scene loading: the reader for a file's extension (UT__SCENE_EXTS), include
 * files resolved against the including file's folder, nested at most UT__MAX_INCLUDE_DEPTH
 * deep, on a stack of open files (device and inode) that finds a cycle as a cycle, errors
 * inside an include given the include chain once, and whole scenes from a path or from
 * memory.  A failed load frees everything it read. */
#include "io.h"
#include <math.h>
#include <string.h>
#include <sys/stat.h>

#define UT__SCENE_EXTS \
    ".tri .idx .obj .nff .bpt .utah .ply .stl .off .nrrd .nhdr .mhd, or through assimp " \
    ".gltf .glb .dae .3ds .fbx ..."

ut_status ut__read_any(ut_context *ctx, const char *name, const char *data, size_t n,
                       ut__read_state *rs)
{
    ut__lex lx;
    ut__lex_init(&lx, ctx, name, data, n, '#');
    if (ut__has_ext(name, "tri"))
        return ut__read_tri(&lx, rs);
    if (ut__has_ext(name, "idx"))
        return ut__read_idx(&lx, rs);
    if (ut__has_ext(name, "obj"))
        return ut__read_obj(&lx, rs);
    if (ut__has_ext(name, "nff"))
        return ut__read_nff(&lx, rs);
    if (ut__has_ext(name, "bpt"))
        return ut__read_bpt(&lx, rs);
    if (ut__has_ext(name, "utah"))
        return ut__read_utah(&lx, rs);
    if (ut__has_ext(name, "ply"))
        return ut__read_ply(&lx, rs);
    if (ut__has_ext(name, "stl"))
        return ut__read_stl(&lx, rs);
    if (ut__has_ext(name, "off"))
        return ut__read_off(&lx, rs);
    if (ut__has_ext(name, "nrrd") || ut__has_ext(name, "nhdr"))
        return ut__read_nrrd(&lx, rs);
    if (ut__has_ext(name, "mhd"))
        return ut__read_mhd(&lx, rs);
    if (ut__assimp_ext(name))
        return ut__read_assimp(ctx, name, data, n, rs);
    return ut__fail(ctx, UT_ERR_ARG, "%s: unknown scene extension (expected " UT__SCENE_EXTS
                    ")", name);
}

static bool known_scene_ext(const char *name)
{
    static const char *const ext[] = { "tri", "idx", "obj", "nff", "bpt", "utah", "ply", "stl",
                                       "off", "nrrd", "nhdr", "mhd" };
    size_t i;
    for (i = 0; i < sizeof ext / sizeof ext[0]; i++)
        if (ut__has_ext(name, ext[i]))
            return true;
    return ut__assimp_ext(name);
}

/* The chain of includes above f, innermost first, into buf: "B:3 <- A:1", at most 6
 * places (the first three and the last three, with the count left out between them). */
static void chain_text(const ut__include *f, char *buf, size_t cap)
{
    const ut__include *g;
    size_t len = 0, n = 0, i = 0;
    buf[0] = '\0';
    for (g = f; g->up; g = g->up)
        n++;
    for (g = f; g->up && len < cap; g = g->up, i++) {
        int k = 0;
        if (n > 6 && i == 3)
            k = snprintf(buf + len, cap - len, " <- ... (%lu more)", (unsigned long)(n - 6));
        if (n <= 6 || i < 3 || i >= n - 3)
            k = snprintf(buf + len, cap - len, "%s%s:%d", i ? " <- " : "", g->up->name, g->line);
        if (k > 0)
            len += (size_t)k;
    }
}

/* The files from the top one down to f, then name: "A -> B -> C" (compacted as above). */
static void stack_text(const ut__include *f, const char *name, char *buf, size_t cap)
{
    const ut__include *g, *files[UT__MAX_INCLUDE_DEPTH + 2];
    size_t n = 0, len = 0, i;
    for (g = f; g && n < sizeof files / sizeof files[0]; g = g->up)
        files[n++] = g;
    buf[0] = '\0';
    for (i = n; i-- > 0 && len < cap;) {
        size_t at = n - 1 - i;                   /* from the top */
        int k = 0;
        if (n > 6 && at == 3)
            k = snprintf(buf + len, cap - len, "... (%lu more) -> ", (unsigned long)(n - 6));
        if (n <= 6 || at < 3 || at >= n - 3)
            k = snprintf(buf + len, cap - len, "%s -> ", files[i]->name);
        if (k > 0)
            len += (size_t)k;
    }
    if (len < cap)
        snprintf(buf + len, cap - len, "%s", name);
}

/* Mark f and every file above it: the message names the chain already. */
static void mark_reported(ut__include *f)
{
    for (; f; f = f->up)
        f->reported = true;
}

/* A failure at the include statement (line rs->at_line of the file rs->inc): "FILE:LINE:
 * msg", then the chain above that file once. */
static ut_status include_fail(ut_context *ctx, const ut__read_state *rs, ut_status st,
                              const char *msg)
{
    char chain[512];
    chain_text(rs->inc, chain, sizeof chain);
    mark_reported(rs->inc);
    if (chain[0])
        return ut__fail(ctx, st, "%s:%d: %s (included from %s)", rs->inc->name, rs->at_line,
                        msg, chain);
    return ut__fail(ctx, st, "%s:%d: %s", rs->inc->name, rs->at_line, msg);
}

/* Is the file f (its identity known) open already, above it on the stack? */
static bool on_stack(const ut__include *f)
{
    const ut__include *g;
    for (g = f->up; g && f->have_id; g = g->up)
        if (g->have_id && g->dev == f->dev && g->ino == f->ino)
            return true;
    return false;
}

/* The checks of an include before its file is read: extension, cycle, depth. */
static ut_status include_check(ut_context *ctx, const char *path, const ut__include *f,
                               const ut__read_state *rs)
{
    char msg[UT__ERR_CAP - 64], files[UT__ERR_CAP - 128];
    if (!known_scene_ext(path)) {
        snprintf(msg, sizeof msg, "expected a scene file (" UT__SCENE_EXTS "), found '%s'", path);
        return include_fail(ctx, rs, UT_ERR_PARSE, msg);
    }
    if (!on_stack(f) && rs->depth < UT__MAX_INCLUDE_DEPTH)
        return UT_OK;
    stack_text(rs->inc, f->name, files, sizeof files);
    mark_reported(rs->inc);
    if (on_stack(f))
        return ut__fail(ctx, UT_ERR_PARSE, "%s:%d: include cycle: %s", rs->inc->name,
                        rs->at_line, files);
    return ut__fail(ctx, UT_ERR_RANGE, "%s:%d: expected includes nested at most %d deep, found "
                    "%d: %s", rs->inc->name, rs->at_line, UT__MAX_INCLUDE_DEPTH, rs->depth + 1,
                    files);
}

ut_status ut__read_path(ut_context *ctx, const char *path, ut__read_state *rs)
{
    char *full = NULL, *dir = NULL, *slash;
    const char *use = path;
    ut__file_view view = { NULL, 0, false };
    ut_status st;
    ut__read_state sub;
    ut__include f;
    struct stat sb;
    if (!rs->inc && !known_scene_ext(path))       /* the top file: the caller named it */
        return ut__fail(ctx, UT_ERR_ARG, "%s: unknown scene extension (expected " UT__SCENE_EXTS
                        ")", path);
    if (path[0] != '/' && rs->dir && rs->dir[0]) {
        size_t ld = strlen(rs->dir), lp = strlen(path);
        full = ut__alloc(ctx, ld + lp + 2);
        if (!full)
            return ut__nomem(ctx, "a path");
        memcpy(full, rs->dir, ld);
        full[ld] = '/';
        memcpy(full + ld + 1, path, lp + 1);
        use = full;
    }
    memset(&f, 0, sizeof f);
    f.up = rs->inc;
    f.name = use;
    f.line = rs->at_line;
    if (stat(use, &sb) == 0) {
        f.have_id = true;
        f.dev = (unsigned long long)sb.st_dev;
        f.ino = (unsigned long long)sb.st_ino;
    }
    if (rs->inc && (st = include_check(ctx, path, &f, rs)) != UT_OK)
        goto done;
    if ((st = ut__map_file(ctx, use, &view)) != UT_OK ||
        (st = ut__scene_add_file(rs->sc, use)) != UT_OK)
        goto fail;
    if (!(dir = ut__strdup(ctx, use))) {
        st = ut__nomem(ctx, "a path");
        goto done;
    }
    slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        dir[0] = '\0';
    sub = *rs;
    sub.depth = rs->depth + (rs->inc != NULL);
    sub.dir = dir;
    sub.inc = &f;
    sub.at_line = 0;
    if (ut__assimp_ext(use))         /* assimp opens the file itself, for its side files */
        st = ut__read_assimp(ctx, use, NULL, 0, &sub);
    else
        st = ut__read_any(ctx, use, view.data, view.n, &sub);
fail:
    if (st == UT_ERR_ARG)            /* a callee's complaint about the file's content */
        st = UT_ERR_PARSE;
    /* an error inside an included file: the chain of includes once, innermost first */
    if (st != UT_OK && rs->inc && !f.reported) {
        char inner[UT__ERR_CAP], chain[512];
        ut__error_take(ctx, inner, sizeof inner);
        chain_text(&f, chain, sizeof chain);
        mark_reported(&f);
        st = ut__fail(ctx, st, "%s (included from %s)", inner, chain);
    }
done:
    ut__free(ctx, dir);
    ut__unmap_file(ctx, &view);
    ut__free(ctx, full);
    return st;
}

static void state_init(ut__read_state *rs, ut_scene *sc, ut__expr_vars *vars)
{
    memset(rs, 0, sizeof *rs);
    rs->vars = vars;
    rs->sc = sc;
    rs->xf = ut_m4d_identity();
    rs->material = -1;
    rs->crease = sc->crease;
    rs->dir = "";
}

ut_status ut_scene_load_frame(ut_context *ctx, const char *path, const ut_scene_time *t,
                              ut_scene **out)
{
    ut_scene *sc = NULL;
    ut__read_state rs;
    ut__expr_vars vars;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !path)
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_load: NULL argument");
    memset(&vars, 0, sizeof vars);
    if (t) {
        if (!isfinite(t->clock))
            return ut__fail(ctx, UT_ERR_RANGE, "ut_scene_load_frame: clock is not finite");
        vars.clock = t->clock;
        vars.frame = (double)t->frame;
    }
    if ((st = ut__scene_new(ctx, &sc)) != UT_OK)
        return st;
    state_init(&rs, sc, &vars);
    if ((st = ut__read_path(ctx, path, &rs)) != UT_OK) {
        ut_scene_free(sc);
        return st;
    }
    sc->animated = vars.used;
    ut__scene_check_far(sc);
    *out = sc;
    return UT_OK;
}

ut_status ut_scene_load(ut_context *ctx, const char *path, ut_scene **out)
{
    return ut_scene_load_frame(ctx, path, NULL, out);
}

ut_status ut_scene_load_memory(ut_context *ctx, const char *name, const char *data, size_t n,
                               ut_scene **out)
{
    ut_scene *sc = NULL;
    ut__read_state rs;
    ut__expr_vars vars;
    ut__include top;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !name || (!data && n))
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_load_memory: NULL argument");
    if ((st = ut__scene_new(ctx, &sc)) != UT_OK)
        return st;
    memset(&vars, 0, sizeof vars);
    state_init(&rs, sc, &vars);
    memset(&top, 0, sizeof top);
    top.name = name;                 /* no identity: a file may include its namesake */
    rs.inc = &top;
    if ((st = ut__read_any(ctx, name, data ? data : "", n, &rs)) != UT_OK) {
        ut_scene_free(sc);
        return st;
    }
    ut__scene_check_far(sc);
    *out = sc;
    return UT_OK;
}

/* A finished mesh as an object of the state's material and transform. */
ut_status ut__push_mesh(ut__mesh_builder *mb, const ut__read_state *rs)
{
    ut__object o;
    ut_status st;
    memset(&o, 0, sizeof o);
    o.kind = UT__OBJ_MESH;
    o.material = rs->material;
    o.xf = rs->xf;
    o.smooth = true;
    o.crease = rs->crease;
    if ((st = ut__mb_finish(mb, &o.mesh)) != UT_OK)
        return st;
    o.n_given_normals = o.mesh->n_normals;
    ut__object_smooth(&o);
    if ((st = ut__scene_push(rs->sc, &o)) != UT_OK)
        ut_mesh_free(o.mesh);
    return st;
}
