/* utah/scene.h: meshes, primitives, materials, lights, cameras and scenes, and loading
 * scene files (.tri .idx .obj .nff .bpt .utah .ply .stl .off; docs/formats.md).  World
 * space is right-handed; a camera is from/at/up, a full vertical field of view and a near
 * plane. */
#ifndef UTAH_SCENE_H
#define UTAH_SCENE_H
#include "core.h"
#include "image.h"
#ifdef __cplusplus
extern "C" {
#endif

#define UT_NO_INDEX 0xffffffffu      /* a corner with no normal / uv */

/* ---- meshes: triangles with per-corner indices ---- */
typedef struct ut_mesh ut_mesh;
/* Mesh arrays.  As input to ut_mesh_create they are borrowed and copied; from ut_mesh_get
 * they point into the mesh and live as long as it.  Colours are linear RGB in [0, 1]. */
typedef struct ut_mesh_desc {
    size_t          n_positions;
    const ut_vec3f *positions;
    size_t          n_normals;       /* may be 0 */
    const ut_vec3f *normals;
    size_t          n_uvs;           /* may be 0 */
    const ut_vec2f *uvs;
    size_t          n_tris;
    const uint32_t *pos_idx;         /* 3 per triangle, < n_positions */
    const uint32_t *nrm_idx;         /* 3 per triangle or NULL; UT_NO_INDEX allowed */
    const uint32_t *uv_idx;          /* 3 per triangle or NULL; UT_NO_INDEX allowed */
    const ut_vec3f *front;           /* per-triangle front-face colour, or NULL */
    const ut_vec3f *back;            /* per-triangle back-face colour, or NULL */
    /* positions are relative to origin (in double): a mesh far from the world origin keeps
     * its shape to float precision of its own size.  The readers set it to the box centre
     * of a mesh that lies farther out than 1024 times its size (else (0, 0, 0)). */
    ut_vec3d        origin;
    /* per-position colours (linear RGB, n_positions of them), or NULL.  The raster modes'
     * unlit mode interpolates them across each triangle (Gouraud, no lighting): what a
     * radiosity solution is drawn with (docs/radiosity.md); every other mode ignores them. */
    const ut_vec3f *colors;
} ut_mesh_desc;
/* Copies desc's arrays.  An index out of range, or a NaN/Inf value, gives UT_ERR_RANGE. */
ut_status ut_mesh_create(ut_context *ctx, const ut_mesh_desc *desc, ut_mesh **out);
void      ut_mesh_free(ut_mesh *mesh);                   /* NULL: no-op */
/* *out = the mesh's arrays (a NULL mesh gives a zero desc; a NULL out: no-op). */
void      ut_mesh_get(const ut_mesh *mesh, ut_mesh_desc *out);

/* Vertex normals for a mesh's corners that have none (docs/formats.md, "Vertex normals"):
 * the angle-weighted mean of the unit normals of the faces around the vertex (welded by
 * exact position) whose normals are within crease_deg of the corner's own face normal, so
 * edges sharper than the crease stay sharp.  0 keeps every edge sharp, 180 smooths them
 * all.  Given normals are kept; zero-length ones are replaced.  Corners whose face has no
 * neighbour within the crease keep the face normal.  A crease outside [0, 180] gives
 * UT_ERR_RANGE.  The result is a new mesh (the input is unchanged). */
#define UT_CREASE_DEFAULT 60.0
#define UT_CREASE_OFF     (-1.0)
ut_status ut_mesh_smooth_normals(const ut_mesh *mesh, double crease_deg, ut_mesh **out);

/* ---- materials, lights, cameras (plain data) ---- */
typedef struct ut_material {
    ut_vec3f color;          /* object colour (NFF "f r g b"), linear */
    float    ka, kd, ks;     /* ambient, diffuse, specular coefficients */
    float    shine;          /* specular exponent n */
    float    transmit;       /* transmittance T (NFF), 0 = opaque */
    float    ior;            /* index of refraction */
    /* radiant exitance of the surface for radiosity (docs/radiosity.md): linear RGB, relative
     * W/m^2, each >= 0; the raster and ray modes ignore it.  The radiosity reflectance is
     * rho = kd * color per channel. */
    ut_vec3f emit;
} ut_material;
/* color 0.8 grey, ka 0.1, kd 0.9, ks 0, shine 32, transmit 0, ior 1, emit 0 0 0. */
ut_material ut_material_default(void);

typedef enum ut_light_kind { UT_LIGHT_KIND_POINT = 0, UT_LIGHT_KIND_DIRECTIONAL } ut_light_kind;
typedef struct ut_light {
    ut_light_kind kind;
    ut_vec3d position;       /* point lights */
    ut_vec3d direction;      /* directional lights: the direction the light travels */
    ut_vec3f color;          /* linear RGB intensity */
    /* Attenuation f = min(1, 1 / (c1 + c2 d + c3 d^2)); all three 0 means none (f = 1). */
    double   c1, c2, c3;
} ut_light;

typedef enum ut_projection { UT_PROJECTION_PERSPECTIVE = 0, UT_PROJECTION_ORTHO } ut_projection;
typedef struct ut_camera {
    ut_vec3d from, at, up;
    double   fov_deg;        /* full vertical angle (perspective) */
    double   ortho_height;   /* height of the view volume (orthographic) */
    double   hither, yon;    /* near and far distances along the view axis, 0 < hither < yon */
    ut_projection projection;
} ut_camera;

/* ---- scenes ---- */
typedef struct ut_scene ut_scene;
ut_status ut_scene_create(ut_context *ctx, ut_scene **out);
void      ut_scene_free(ut_scene *sc);                   /* NULL: no-op */

/* Load a scene file, choosing the reader by extension (.tri .idx .obj .nff .bpt .utah .ply
 * .stl .off, case-insensitive).  Errors read "FILE:LINE: expected X, found Y" ("FILE: byte
 * N: ..." in a binary body); nothing is returned on failure.  Input that is read but cannot
 * be honoured as written is reported by ut_scene_warning. */
ut_status ut_scene_load(ut_context *ctx, const char *path, ut_scene **out);
/* The same, from memory; name is used in messages and picks the reader by its extension.
 * data may be NULL when size is 0 (an empty file). */
ut_status ut_scene_load_memory(ut_context *ctx, const char *name, const char *data, size_t size,
                               ut_scene **out);

/* The moment of an animation a .utah scene is loaded at: its expressions read clock (0 at
 * the first frame of the sequence, 1 at the last) and frame (the frame number); see
 * docs/formats.md, "Expressions".  The zero value is clock 0, frame 0. */
typedef struct ut_scene_time {
    double clock;
    long   frame;
} ut_scene_time;
/* ut_scene_load at time t (NULL: the zero time, as ut_scene_load).  The result records
 * whether an expression read clock or frame (ut_scene_info.animated). */
ut_status ut_scene_load_frame(ut_context *ctx, const char *path, const ut_scene_time *t,
                              ut_scene **out);
/* File i (0, 1, ... until NULL) that loading sc read: the scene file, its includes, material
 * libraries and textures, each once, as opened (relative names stay relative to the working
 * directory).  NULL for a NULL sc, a scene built through the API, or past the end.  The
 * string lives as long as sc. */
const char *ut_scene_file(const ut_scene *sc, size_t i);

/* Building a scene.  Material indices come from ut_scene_add_material (index_out may be
 * NULL); -1 means the default material.  xf is the object-to-world transform (NULL:
 * identity).  Meshes are copied.  The calls that return no status are no-ops on a NULL sc. */
ut_status ut_scene_add_material(ut_scene *sc, const ut_material *m, int *index_out);
ut_status ut_scene_add_mesh(ut_scene *sc, const ut_mesh *mesh, int material, const ut_mat4d *xf);
ut_status ut_scene_add_sphere(ut_scene *sc, ut_vec3d centre, double radius, int material,
                              const ut_mat4d *xf);
ut_status ut_scene_add_light(ut_scene *sc, const ut_light *light);
ut_status ut_scene_set_camera(ut_scene *sc, const ut_camera *cam);
void      ut_scene_set_background(ut_scene *sc, ut_vec3f rgb);
/* Apply m after every object's own transform (object-to-world becomes m * xf): the CLI's
 * --rotate/--translate/--scale/--shear overrides.  Lights and the camera stay put.  A
 * singular or non-finite m gives UT_ERR_RANGE and changes nothing. */
ut_status ut_scene_transform_objects(ut_scene *sc, const ut_mat4d *m);
/* The scene's own image size (0, 0: none). */
void      ut_scene_set_size(ut_scene *sc, int width, int height);
/* The crease angle of every mesh object whose vertex normals utah generates (not NFF
 * polygons, whose format says they are flat), overriding the files' "crease" statements,
 * and of meshes added later; their normals are generated again.  crease_deg in [0, 180],
 * or UT_CREASE_OFF: no generated normals (faceted, as the file gives them).  Anything else
 * gives UT_ERR_RANGE and changes nothing.  The default is UT_CREASE_DEFAULT. */
ut_status ut_scene_set_crease(ut_scene *sc, double crease_deg);
/* Generates the vertex normals of sc's mesh objects that are still pending.  Loading, adding
 * a mesh and ut_scene_set_crease leave them pending; the first ut_render, radiosity solve or
 * ut_scene_tessellate that reads vertex normals generates them (flat, unlit, wire and hidden
 * renders never do), and ut_scene_get_info counts them once generated.  Call it before
 * handing one scene to renders on several threads.  UT_ERR_NOMEM leaves them pending. */
ut_status ut_scene_generate_normals(ut_scene *sc);

/* ---- textures (docs/rendering.md, "Textures") ----
 * Texture coordinates (u, v) have v up, as .obj "vt": (0, 0) is the bottom-left corner of the
 * image and (1, 1) the top-right.  In texel space s = u W, t = (1 - v) H (t runs down the
 * image rows), texel (i, j) -- column i, row j from the top -- covers [i, i+1) x [j, j+1), so
 * its centre is at u = (i + 0.5) / W, v = 1 - (j + 0.5) / H. */
typedef enum ut_tex_filter {
    UT_TEX_FILTER_DEFAULT = 0,   /* trilinear */
    UT_TEX_FILTER_NEAREST,              /* the texel containing (s, t) */
    UT_TEX_FILTER_BILINEAR,             /* the 4 nearest texel centres, level 0 only */
    UT_TEX_FILTER_TRILINEAR,            /* bilinear in the two mip levels around the footprint's
                                    lambda = log2(max |d(s,t)/d(x,y)|), blended linearly */
    UT_TEX_FILTER_AREA                  /* the exact mean of the texels under the footprint's
                                    bounding box, fractional texels weighted by their overlap
                                    (summed-area table) */
} ut_tex_filter;
typedef enum ut_tex_wrap {
    UT_TEX_WRAP_DEFAULT = 0,     /* repeat */
    UT_TEX_WRAP_REPEAT,               /* the image tiles the plane */
    UT_TEX_WRAP_CLAMP                 /* the edge texels extend outwards (clamp to edge) */
} ut_tex_wrap;
typedef struct ut_texture_opts { /* every field: 0 = the documented default */
    ut_tex_filter filter;
    ut_tex_wrap   wrap;
    bool          srgb;          /* decode the image's values with the sRGB curve (default:
                                    they are linear, as utah's 8-bit outputs are) */
} ut_texture_opts;

/* Add a texture made from img's pixels (copied and converted to linear RGBA floats; the image
 * may be freed afterwards).  o may be NULL (all defaults).  *index_out (may be NULL) receives
 * its index, 0, 1, ... in order of addition.  Only what the filter needs is built: the mip
 * pyramid for trilinear (4/3 of the level-0 floats), the summed-area table for area (32 bytes
 * a texel, in double).  An unknown filter or wrap gives UT_ERR_RANGE naming the field;
 * UT_ERR_NOMEM leaves the scene unchanged.  Textures are immutable once added. */
ut_status ut_scene_add_texture(ut_scene *sc, const ut_image *img, const ut_texture_opts *o,
                               int *index_out);
/* Attach texture (an index from ut_scene_add_texture, or -1 for none) to material (an index
 * from ut_scene_add_material).  A textured material's colour C is the texture's colour at
 * the surface point wherever the triangle has texture coordinates (a mesh's uvs, or a .utah
 * "map"); elsewhere it is the material's color.  Out-of-range indices give UT_ERR_RANGE. */
ut_status ut_scene_set_material_texture(ut_scene *sc, int material, int texture);
/* The texture attached to material i, or -1 (none, i out of range, or sc NULL). */
int       ut_scene_material_texture(const ut_scene *sc, size_t i);

typedef enum ut_view { UT_VIEW_DEFAULT = 0, UT_VIEW_OBJECT, UT_VIEW_CAMERA } ut_view;
/* The camera for a view.  UT_VIEW_CAMERA: the scene's camera (UT_ERR_ARG if it has none).
 * UT_VIEW_OBJECT: frames the world bounds of every object: looks at their centre from the
 * scene's object-view direction (default +z, up +y) at the distance where the bounding
 * sphere fills 90% of the smaller image side at a 30-degree field of view.
 * UT_VIEW_DEFAULT: the camera view if the scene has a camera, else the object view. */
ut_status ut_scene_view(const ut_scene *sc, ut_view view, double aspect, ut_camera *out);

typedef struct ut_scene_info {
    size_t objects, meshes, triangles, vertices;
    size_t spheres, cones, patch_sets, patches;
    size_t lights, materials;
    ut_vec3d bounds_min, bounds_max;         /* world space; min > max when empty */
    bool     has_camera, has_background;
    ut_vec3f background;                     /* the scene's, or the sky (20, 92, 192)/255 */
    int      width, height;                  /* the scene's own size, or 0 */
    size_t   textures;                       /* textures loaded (.utah "texture") */
    size_t   transparent_materials;          /* transmit > 0 */
    size_t   reflective_materials;           /* ks > 0 */
    size_t   curves, quadrics;               /* .utah bezier/bspline; quadric */
    size_t   smoothed_meshes;                /* mesh objects with generated vertex normals */
    size_t   generated_normals;              /* normals generated in them */
    size_t   repaired_normals;               /* zero-length given normals replaced */
    bool     animated;                       /* a .utah expression read clock or frame */
    size_t   pending_normal_meshes;          /* mesh objects whose vertex normals are not
                                                generated yet (not counted above) */
} ut_scene_info;
/* *out = the counts, bounds and settings of sc (a NULL sc gives an empty scene's info; a
 * NULL out: no-op). */
void ut_scene_get_info(const ut_scene *sc, ut_scene_info *out);
/* Warning i of the scene (0, 1, ... until NULL; NULL for a NULL sc): what loading read but
 * could not honour as written, e.g. "a.obj:2: material library 'a.mtl' not found: the
 * faces use the default material".  At most 64 are kept; then one more says that later
 * ones were dropped.  The strings live as long as the scene. */
const char *ut_scene_warning(const ut_scene *sc, size_t i);
/* Light i (0 <= i < lights), material i; false when out of range or sc or out is NULL. */
bool ut_scene_get_light(const ut_scene *sc, size_t i, ut_light *out);
bool ut_scene_get_material(const ut_scene *sc, size_t i, ut_material *out);

#ifdef __cplusplus
}
#endif
#endif
