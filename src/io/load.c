/* src/io/load.c: scene loading: the reader for a file's extension (UT__SCENE_EXTS), include
 * files resolved against the including file's folder, nested at most UT__MAX_INCLUDE_DEPTH
 * deep, and whole scenes from a path or from memory.  A failed load frees everything it
 * read. */
#include "io.h"
#include <string.h>

#define UT__SCENE_EXTS \
    ".tri .idx .obj .nff .bpt .utah .ply .stl .off, or through assimp .gltf .glb .dae .3ds .fbx ..."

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
    if (ut__assimp_ext(name))
        return ut__read_assimp(ctx, name, data, n, rs);
    return ut__fail(ctx, UT_ERR_ARG, "%s: unknown scene extension (expected " UT__SCENE_EXTS
                    ")", name);
}

static bool known_scene_ext(const char *name)
{
    static const char *const ext[] = { "tri", "idx", "obj", "nff", "bpt", "utah", "ply", "stl",
                                       "off" };
    size_t i;
    for (i = 0; i < sizeof ext / sizeof ext[0]; i++)
        if (ut__has_ext(name, ext[i]))
            return true;
    return ut__assimp_ext(name);
}

ut_status ut__read_path(ut_context *ctx, const char *path, ut__read_state *rs)
{
    char *full = NULL, *data = NULL, *dir = NULL, *slash;
    const char *use = path;
    size_t n;
    ut_status st;
    ut__read_state sub;
    if (rs->depth > UT__MAX_INCLUDE_DEPTH)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: includes nested deeper than %d (a cycle?)",
                        path, UT__MAX_INCLUDE_DEPTH);
    if (!known_scene_ext(path))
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
    if ((st = ut__read_file(ctx, use, &data, &n)) != UT_OK)
        goto done;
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
    sub.depth = rs->depth + 1;
    sub.dir = dir;
    if (ut__assimp_ext(use))         /* assimp opens the file itself, for its side files */
        st = ut__read_assimp(ctx, use, NULL, 0, &sub);
    else
        st = ut__read_any(ctx, use, data, n, &sub);
done:
    ut__free(ctx, dir);
    ut__free(ctx, data);
    ut__free(ctx, full);
    return st;
}

static void state_init(ut__read_state *rs, ut_scene *sc)
{
    memset(rs, 0, sizeof *rs);
    rs->sc = sc;
    rs->xf = ut_m4d_identity();
    rs->material = -1;
    rs->crease = sc->crease;
    rs->dir = "";
}

ut_status ut_scene_load(ut_context *ctx, const char *path, ut_scene **out)
{
    ut_scene *sc = NULL;
    ut__read_state rs;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !path)
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_load: NULL argument");
    if ((st = ut__scene_new(ctx, &sc)) != UT_OK)
        return st;
    state_init(&rs, sc);
    rs.depth = 0;
    if ((st = ut__read_path(ctx, path, &rs)) != UT_OK) {
        ut_scene_free(sc);
        return st;
    }
    *out = sc;
    return UT_OK;
}

ut_status ut_scene_load_memory(ut_context *ctx, const char *name, const char *data, size_t n,
                               ut_scene **out)
{
    ut_scene *sc = NULL;
    ut__read_state rs;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !name || (!data && n))
        return ut__fail(ctx, UT_ERR_ARG, "ut_scene_load_memory: NULL argument");
    if ((st = ut__scene_new(ctx, &sc)) != UT_OK)
        return st;
    state_init(&rs, sc);
    if ((st = ut__read_any(ctx, name, data ? data : "", n, &rs)) != UT_OK) {
        ut_scene_free(sc);
        return st;
    }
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
    if ((st = ut__object_smooth(&o)) != UT_OK || (st = ut__scene_push(rs->sc, &o)) != UT_OK)
        ut_mesh_free(o.mesh);
    return st;
}
