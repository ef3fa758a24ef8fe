/* src/io/rd_assimp.c: every other mesh format (glTF 2.0, Collada, 3DS, FBX, ...) through
 * assimp's C API, when the build has it (FEATURES=assimp, docs/formats.md "Formats through
 * assimp").  The node tree is walked with its transforms; each mesh instance becomes a mesh
 * object (triangles only: assimp triangulates, points and lines are dropped) with its
 * material mapped onto utah's, its texture a file or embedded (PNG, PPM or raw texels);
 * vertex colours become face colours.  The library is loaded on the context by the first
 * such file (dlopen of the soname the build found) and closed with the context.  Without
 * assimp, in the build or at run time, these extensions fail with UT_ERR_UNSUPPORTED naming
 * the package. */
#include "io.h"
#include <stdlib.h>
#include <string.h>

static const char *const assimp_ext[] = {
    "gltf", "glb", "dae", "3ds", "fbx", "x", "lwo", "ase", "ac", "ms3d", "md2", "md3", "md5mesh",
    "b3d", "smd", "xgl", "zgl", "cob", "irrmesh", "ogex", "3mf", "amf", "x3d", "blend", "dxf",
    "lws", "ifc", "q3o", "q3s", "raw", "ter", "hmp", "mdl", "csm", "iqm", "m3d", "sib"
};

bool ut__assimp_ext(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof assimp_ext / sizeof assimp_ext[0]; i++)
        if (ut__has_ext(name, assimp_ext[i]))
            return true;
    return false;
}

#ifndef UT_HAVE_ASSIMP
ut_status ut__read_assimp(ut_context *ctx, const char *path, const char *data, size_t n,
                          ut__read_state *rs)
{
    (void)data;
    (void)n;
    (void)rs;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s:1: expected a format this build reads: this "
                    "extension is read through assimp, which this build lacks (install %s and "
                    "rebuild with FEATURES=assimp, or convert the file to .obj, .ply or .stl)",
                    path, ut_feature_package(UT_FEATURE_ASSIMP));
}
#else
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <dlfcn.h>
#include <math.h>

#define MAX_NODE_DEPTH 256

/* The part of assimp's C API the reader calls, looked up in the loaded library. */
typedef struct ai_api {
    void *lib;
    const struct aiScene *(*import_file)(const char *, unsigned);
    const struct aiScene *(*import_memory)(const char *, unsigned, unsigned, const char *);
    const char *(*error_string)(void);
    void (*release)(const struct aiScene *);
    enum aiReturn (*color)(const struct aiMaterial *, const char *, unsigned, unsigned,
                           struct aiColor4D *);
    enum aiReturn (*floats)(const struct aiMaterial *, const char *, unsigned, unsigned,
                            ai_real *, unsigned *);
    enum aiReturn (*texture)(const struct aiMaterial *, enum aiTextureType, unsigned,
                             struct aiString *, enum aiTextureMapping *, unsigned *, ai_real *,
                             enum aiTextureOp *, enum aiTextureMapMode *, unsigned *);
} ai_api;

static void ai_destroy(ut_context *ctx, void *state)
{
    ai_api *a = state;
    if (a->lib)
        dlclose(a->lib);
    ut__free(ctx, a);
}

static const ut__ext_class ai_class = { "the assimp library", ai_destroy };

/* *fn = the symbol name of lib (memcpy: ISO C has no cast from void * to a function). */
static bool sym(void *lib, const char *name, void *fn, size_t size)
{
    void *p = dlsym(lib, name);
    if (p)
        memcpy(fn, &p, size);
    return p != NULL;
}

#define AI_SYM(a, field, name) \
    ((void)sizeof((a)->field = name), sym((a)->lib, #name, &(a)->field, sizeof (a)->field))

ut_status ut__assimp_load(ut_context *ctx, const char *path, const char *soname)
{
    ai_api *a;
    const char *why;
    if (ut__ext_get(ctx, &ai_class))
        return UT_OK;
    if (!(a = ut__calloc(ctx, 1, sizeof *a)))
        return ut__nomem(ctx, "the assimp library's table");
    a->lib = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
#ifdef UT_ASSIMP_LIBDIR
    if (!a->lib && !strchr(soname, '/')) {          /* where pkg-config found it at build time */
        char full[1024];
        if (snprintf(full, sizeof full, "%s/%s", UT_ASSIMP_LIBDIR, soname) < (int)sizeof full)
            a->lib = dlopen(full, RTLD_NOW | RTLD_LOCAL);
    }
#endif
    why = a->lib ? NULL : dlerror();
    if (a->lib && !(AI_SYM(a, import_file, aiImportFile) &&
                    AI_SYM(a, import_memory, aiImportFileFromMemory) &&
                    AI_SYM(a, error_string, aiGetErrorString) &&
                    AI_SYM(a, release, aiReleaseImport) &&
                    AI_SYM(a, color, aiGetMaterialColor) &&
                    AI_SYM(a, floats, aiGetMaterialFloatArray) &&
                    AI_SYM(a, texture, aiGetMaterialTexture)))
        why = dlerror();
    if (why || !a->lib) {
        ut_status st = ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s:1: expected assimp at run time to "
                                "read this format, found none: %s (install %s, or convert the "
                                "file to .obj, .ply or .stl)", path, why ? why : soname,
                                ut_feature_package(UT_FEATURE_ASSIMP));
        ai_destroy(ctx, a);
        return st;
    }
    return ut__ext_set(ctx, &ai_class, a);
}

typedef struct ai_reader {
    ut_context         *ctx;
    const ai_api       *ai;
    const char         *path;
    ut__read_state     *rs;
    const struct aiScene *scene;
    int                *material;          /* per aiMaterial: the scene material index */
    size_t              instances;
} ai_reader;

static float mean3c(struct aiColor4D c) { return (c.r + c.g + c.b) / 3; }

/* The AI_MATKEY_ macros expand to the key, its type and its index. */
static bool color_key(const ai_reader *r, const struct aiMaterial *m, const char *key,
                      unsigned type, unsigned index, struct aiColor4D *out)
{
    return r->ai->color(m, key, type, index, out) == aiReturn_SUCCESS;
}

static bool float_key(const ai_reader *r, const struct aiMaterial *m, const char *key,
                      unsigned type, unsigned index, float *out)
{
    ai_real v;
    if (r->ai->floats(m, key, type, index, &v, NULL) != aiReturn_SUCCESS)
        return false;
    *out = (float)v;
    return isfinite(*out);
}

/* An embedded texture ("*N"): a PNG or PPM file's bytes (mHeight 0), or raw BGRA texels. */
static ut_status embedded(ai_reader *r, const char *ref, ut_image **img)
{
    const struct aiScene *s = r->scene;
    char *end;
    unsigned long k = strtoul(ref + 1, &end, 10);
    const struct aiTexture *t;
    unsigned x, y;
    ut_status st;
    if (*end || end == ref + 1 || k >= s->mNumTextures || !s->mTextures[k])
        return ut__fail(r->ctx, UT_ERR_PARSE, "no embedded texture %s", ref);
    t = s->mTextures[k];
    if (t->mHeight == 0) {
        const unsigned char *bytes = (const unsigned char *)(const void *)t->pcData;
        if (!strcmp(t->achFormatHint, "png"))
            return ut__read_png(r->ctx, ref, bytes, t->mWidth, img, NULL);
        if (t->mWidth >= 2 && bytes[0] == 'P' && bytes[1] == '6')
            return ut__read_ppm(r->ctx, ref, bytes, t->mWidth, img, NULL);
        return ut__fail(r->ctx, UT_ERR_UNSUPPORTED, "embedded texture %s is '%s' (utah reads "
                        "PNG and PPM)", ref, t->achFormatHint);
    }
    if ((st = ut_image_create(r->ctx, (int)t->mWidth, (int)t->mHeight, UT_PIXEL_FORMAT_RGBA8,
                              img)) != UT_OK)
        return st;
    for (y = 0; y < t->mHeight; y++)
        for (x = 0; x < t->mWidth; x++) {
            const struct aiTexel *p = &t->pcData[(size_t)y * t->mWidth + x];
            float c[4];
            c[0] = p->r / 255.0f;
            c[1] = p->g / 255.0f;
            c[2] = p->b / 255.0f;
            c[3] = p->a / 255.0f;
            ut_image_set(*img, (int)x, (int)y, c);
        }
    return UT_OK;
}

/* The diffuse texture of m: embedded, or a file relative to the file's folder. */
static void texture(ai_reader *r, const struct aiMaterial *m, const char *dir, int idx)
{
    struct aiString p;
    ut_image *img = NULL;
    ut_texture_opts o;
    char *full = NULL;
    ut_status st;
    int ti;
    if (r->ai->texture(m, aiTextureType_DIFFUSE, 0, &p, NULL, NULL, NULL, NULL, NULL,
                       NULL) != aiReturn_SUCCESS &&
        r->ai->texture(m, aiTextureType_BASE_COLOR, 0, &p, NULL, NULL, NULL, NULL, NULL,
                       NULL) != aiReturn_SUCCESS)
        return;
    memset(&o, 0, sizeof o);
    if (p.data[0] == '*') {
        st = embedded(r, p.data, &img);
    } else {
        if (!(full = ut__path_join(r->ctx, dir, p.data)))
            return;
        st = ut_image_read(r->ctx, full, &img);
        if (st == UT_OK)
            st = ut__scene_add_file(r->rs->sc, full);
    }
    if (st == UT_OK && (st = ut_scene_add_texture(r->rs->sc, img, &o, &ti)) == UT_OK)
        st = ut_scene_set_material_texture(r->rs->sc, idx, ti);
    ut_image_free(img);
    if (st != UT_OK) {
        char inner[UT__ERR_CAP];
        ut__error_take(r->ctx, inner, sizeof inner);
        ut__scene_warn(r->rs->sc, "%s: texture '%s' not used (%s): the material uses its "
                       "diffuse colour", r->path, p.data, inner);
    }
    ut__free(r->ctx, full);
}

/* Materials: diffuse (or glTF base) colour, ambient, specular, shininess, opacity, ior, as
 * the .mtl mapping (docs/formats.md). */
static ut_status materials(ai_reader *r, const char *dir)
{
    unsigned i;
    if (!(r->material = ut__calloc(r->ctx, r->scene->mNumMaterials + 1, sizeof *r->material)))
        return ut__nomem(r->ctx, "assimp materials");
    for (i = 0; i < r->scene->mNumMaterials; i++) {
        const struct aiMaterial *am = r->scene->mMaterials[i];
        struct aiColor4D kd = { 0.8f, 0.8f, 0.8f, 1 }, c;
        ut_material m = ut_material_default();
        float f, k;
        ut_status st;
        if (!color_key(r, am, AI_MATKEY_BASE_COLOR, &kd))
            color_key(r, am, AI_MATKEY_COLOR_DIFFUSE, &kd);
        m.color.x = kd.r;
        m.color.y = kd.g;
        m.color.z = kd.b;
        m.kd = 1;
        k = mean3c(kd);
        m.ka = color_key(r, am, AI_MATKEY_COLOR_AMBIENT, &c) && k > 0 ? fminf(1, mean3c(c) / k)
                                                                     : 0.1f;
        m.ks = color_key(r, am, AI_MATKEY_COLOR_SPECULAR, &c) ? fminf(1, fmaxf(0, mean3c(c))) : 0;
        if (float_key(r, am, AI_MATKEY_SHININESS, &f) && f >= 0)
            m.shine = fminf(f, 10000);
        if (float_key(r, am, AI_MATKEY_OPACITY, &f) && f >= 0 && f <= 1)
            m.transmit = 1 - f;
        if (float_key(r, am, AI_MATKEY_REFRACTI, &f) && f >= 1 && f <= 10)
            m.ior = f;
        if (!(m.color.x >= 0 && m.color.y >= 0 && m.color.z >= 0 && m.ka >= 0))
            m = ut_material_default();
        if ((st = ut_scene_add_material(r->rs->sc, &m, &r->material[i])) != UT_OK)
            return st;
        texture(r, am, dir, r->material[i]);
    }
    return UT_OK;
}

static ut_mat4d xf_of(const struct aiMatrix4x4 *a)
{
    ut_mat4d m;
    const ai_real *v = &a->a1;
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            m.m[i][j] = v[4 * i + j];
    return m;
}

static bool finite3(struct aiVector3D v)
{
    return isfinite(v.x) && isfinite(v.y) && isfinite(v.z);
}

/* One aiMesh as a mesh object under the node transform xf. */
static ut_status mesh(ai_reader *r, const struct aiMesh *am, const ut_mat4d *xf)
{
    ut__mesh_builder mb;
    ut__read_state sub = *r->rs;
    const struct aiVector3D *uv = am->mTextureCoords[0];
    const struct aiColor4D *col = am->mColors[0];
    ut_status st = UT_OK;
    unsigned i, k;
    bool nrm = am->mNormals != NULL;
    ut__mb_init(&mb, r->ctx);
    for (i = 0; i < am->mNumVertices && st == UT_OK; i++) {
        struct aiVector3D p = am->mVertices[i];
        if (!finite3(p) || (nrm && !finite3(am->mNormals[i])) || (uv && !finite3(uv[i]))) {
            st = ut__fail(r->ctx, UT_ERR_PARSE, "%s:1: expected finite vertex data, found a "
                          "NaN or infinity in mesh '%s' vertex %u", r->path, am->mName.data, i);
            break;
        }
        st = ut__mb_position(&mb, (ut_vec3f){ (float)p.x, (float)p.y, (float)p.z });
        if (st == UT_OK && nrm)
            st = ut__mb_normal(&mb, (ut_vec3f){ (float)am->mNormals[i].x,
                                                (float)am->mNormals[i].y,
                                                (float)am->mNormals[i].z });
        if (st == UT_OK && uv)
            st = ut__mb_uv(&mb, (ut_vec2f){ (float)uv[i].x, (float)uv[i].y });
    }
    for (i = 0; i < am->mNumFaces && st == UT_OK; i++) {
        const struct aiFace *f = &am->mFaces[i];
        ut_vec3f c = { 0, 0, 0 };
        if (f->mNumIndices < 3)
            continue;                                  /* points and lines */
        for (k = 0; k < f->mNumIndices; k++) {
            if (f->mIndices[k] >= am->mNumVertices) {
                st = ut__fail(r->ctx, UT_ERR_RANGE, "%s:1: expected vertex indices below %u in "
                              "mesh '%s', found %u", r->path, am->mNumVertices, am->mName.data,
                              f->mIndices[k]);
                break;
            }
            if (col) {
                c.x += col[f->mIndices[k]].r / (float)f->mNumIndices;
                c.y += col[f->mIndices[k]].g / (float)f->mNumIndices;
                c.z += col[f->mIndices[k]].b / (float)f->mNumIndices;
            }
        }
        if (st == UT_OK)
            st = ut__mb_polygon(&mb, f->mNumIndices, f->mIndices, nrm ? f->mIndices : NULL,
                                uv ? f->mIndices : NULL, col ? &c : NULL, col ? &c : NULL);
    }
    if (st == UT_OK && mb.n_tris > 0) {
        sub.xf = ut_m4d_mul(&r->rs->xf, xf);
        if (r->rs->material < 0 && !col && am->mMaterialIndex < r->scene->mNumMaterials)
            sub.material = r->material[am->mMaterialIndex];
        st = ut__push_mesh(&mb, &sub);
        r->instances++;
    }
    ut__mb_free(&mb);
    return st;
}

static ut_status node(ai_reader *r, const struct aiNode *nd, const ut_mat4d *parent, int depth)
{
    ut_mat4d local = xf_of(&nd->mTransformation), xf = ut_m4d_mul(parent, &local);
    unsigned i;
    ut_status st;
    if (depth > MAX_NODE_DEPTH)
        return ut__fail(r->ctx, UT_ERR_RANGE, "%s:1: expected a node tree at most %d deep",
                        r->path, MAX_NODE_DEPTH);
    for (i = 0; i < nd->mNumMeshes; i++) {
        if (nd->mMeshes[i] >= r->scene->mNumMeshes)
            return ut__fail(r->ctx, UT_ERR_RANGE, "%s:1: expected mesh indices below %u, found "
                            "%u", r->path, r->scene->mNumMeshes, nd->mMeshes[i]);
        if ((st = mesh(r, r->scene->mMeshes[nd->mMeshes[i]], &xf)) != UT_OK)
            return st;
    }
    for (i = 0; i < nd->mNumChildren; i++)
        if ((st = node(r, nd->mChildren[i], &xf, depth + 1)) != UT_OK)
            return st;
    return UT_OK;
}

ut_status ut__read_assimp(ut_context *ctx, const char *path, const char *data, size_t n,
                          ut__read_state *rs)
{
    const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType |
                           aiProcess_ValidateDataStructure;
    const char *dot = strrchr(path, '.');
    ai_reader r;
    ut_mat4d id = ut_m4d_identity();
    char *dir;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.ctx = ctx;
    r.path = path;
    r.rs = rs;
    if (n > 0xffffffffu)
        return ut__fail(ctx, UT_ERR_RANGE, "%s:1: expected a file under 4 GB for assimp", path);
    if ((st = ut__assimp_load(ctx, path, UT_ASSIMP_SONAME)) != UT_OK)
        return st;
    r.ai = ut__ext_get(ctx, &ai_class);
    /* from the file when there is one, so that its .bin buffers and textures are found */
    r.scene = data ? r.ai->import_memory(data, (unsigned)n, flags, dot ? dot + 1 : "")
                   : r.ai->import_file(path, flags);
    if (!r.scene || !r.scene->mRootNode)
        return ut__fail(ctx, UT_ERR_PARSE, "%s:1: expected a file assimp can read, found: %s",
                        path, r.ai->error_string());
    if (!(dir = ut__strdup(ctx, path))) {
        r.ai->release(r.scene);
        return ut__nomem(ctx, "a path");
    }
    if (strrchr(dir, '/'))
        *strrchr(dir, '/') = '\0';
    else
        dir[0] = '\0';
    st = materials(&r, data ? "" : dir);
    if (st == UT_OK)
        st = node(&r, r.scene->mRootNode, &id, 0);
    if (st == UT_OK && r.instances == 0)
        st = ut__fail(ctx, UT_ERR_PARSE, "%s:1: expected at least one triangle mesh, found none "
                      "(assimp read %u meshes)", path, r.scene->mNumMeshes);
    ut__free(ctx, r.material);
    ut__free(ctx, dir);
    r.ai->release(r.scene);
    return st;
}
#endif
