/* utah/scene.h: meshes, primitives, materials, lights, cameras and scenes, and loading
 * scene files (.tri .idx .obj .nff .bpt .utah; docs/formats.md).  World space is
 * right-handed; a camera is from/at/up, a full vertical field of view and a near plane. */
#ifndef UTAH_SCENE_H
#define UTAH_SCENE_H
#include "core.h"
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
} ut_mesh_desc;
/* Copies desc's arrays.  An index out of range, or a NaN/Inf value, gives UT_ERR_RANGE. */
ut_status ut_mesh_create(ut_context *ctx, const ut_mesh_desc *desc, ut_mesh **out);
void      ut_mesh_free(ut_mesh *mesh);                   /* NULL: no-op */
void      ut_mesh_get(const ut_mesh *mesh, ut_mesh_desc *out);

/* ---- materials, lights, cameras (plain data) ---- */
typedef struct ut_material {
    ut_vec3f color;          /* object colour (NFF "f r g b"), linear */
    float    ka, kd, ks;     /* ambient, diffuse, specular coefficients */
    float    shine;          /* specular exponent n */
    float    transmit;       /* transmittance T (NFF), 0 = opaque */
    float    ior;            /* index of refraction */
} ut_material;
/* color 0.8 grey, ka 0.1, kd 0.9, ks 0, shine 32, transmit 0, ior 1. */
ut_material ut_material_default(void);

typedef enum ut_light_kind { UT_LIGHT_POINT = 0, UT_LIGHT_DIRECTIONAL } ut_light_kind;
typedef struct ut_light {
    ut_light_kind kind;
    ut_vec3d position;       /* point lights */
    ut_vec3d direction;      /* directional lights: the direction the light travels */
    ut_vec3f color;          /* linear RGB intensity */
    /* Attenuation f = min(1, 1 / (c1 + c2 d + c3 d^2)); all three 0 means none (f = 1). */
    double   c1, c2, c3;
} ut_light;

typedef enum ut_projection { UT_PROJ_PERSPECTIVE = 0, UT_PROJ_ORTHO } ut_projection;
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

/* Load a scene file, choosing the reader by extension (.tri .idx .obj .nff .bpt .utah, case-
 * insensitive).  Errors read "FILE:LINE: expected X, found Y"; nothing is returned on failure. */
ut_status ut_scene_load(ut_context *ctx, const char *path, ut_scene **out);
/* The same, from memory; name is used in messages and picks the reader by its extension. */
ut_status ut_scene_load_memory(ut_context *ctx, const char *name, const char *data, size_t size,
                               ut_scene **out);

/* Building a scene.  Material indices come from ut_scene_add_material; -1 means the default
 * material.  xf is the object-to-world transform (NULL: identity).  Meshes are copied. */
ut_status ut_scene_add_material(ut_scene *sc, const ut_material *m, int *index_out);
ut_status ut_scene_add_mesh(ut_scene *sc, const ut_mesh *mesh, int material, const ut_mat4d *xf);
ut_status ut_scene_add_sphere(ut_scene *sc, ut_vec3d centre, double radius, int material,
                              const ut_mat4d *xf);
ut_status ut_scene_add_light(ut_scene *sc, const ut_light *light);
ut_status ut_scene_set_camera(ut_scene *sc, const ut_camera *cam);
void      ut_scene_set_background(ut_scene *sc, ut_vec3f rgb);
/* The scene's own image size (0, 0: none). */
void      ut_scene_set_size(ut_scene *sc, int width, int height);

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
    size_t   transparent_materials;          /* transmit > 0 */
    size_t   reflective_materials;           /* ks > 0 */
} ut_scene_info;
void ut_scene_get_info(const ut_scene *sc, ut_scene_info *out);
/* Light i (0 <= i < lights), material i; false when out of range. */
bool ut_scene_get_light(const ut_scene *sc, size_t i, ut_light *out);
bool ut_scene_get_material(const ut_scene *sc, size_t i, ut_material *out);

#ifdef __cplusplus
}
#endif
#endif
