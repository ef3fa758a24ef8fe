/* src/scene/scene_impl.h: the internal layout of meshes, objects and scenes, shared by the
 * readers (src/io), geometry (src/geom) and the renderers.  Never installed. */
#ifndef UT_SRC_SCENE_IMPL_H
#define UT_SRC_SCENE_IMPL_H
#include "utah/render.h"
#include "../core/core.h"
#include "volume.h"

struct ut_mesh {
    ut_context *ctx;
    size_t    n_positions, n_normals, n_uvs, n_tris;
    ut_vec3f *positions, *normals;
    ut_vec2f *uvs;
    uint32_t *pos_idx, *nrm_idx, *uv_idx;  /* 3 per triangle; nrm/uv NULL when absent */
    ut_vec3f *front, *back;                /* per triangle, NULL when absent */
    ut_vec3d  origin;                      /* positions are relative to it (ut_mesh_desc) */
    ut_vec3f *colors;                      /* per position, NULL when absent */
};

/* How many of the n vectors a, from the first, are finite (n when all are): their floats
 * read as words, four at a time under SSE2 (a plain C twin), the exponent field plus one
 * carrying into the sign bit exactly when it is all ones (infinite or NaN). */
size_t ut__v3f_finite_prefix(const ut_vec3f *a, size_t n);

/* A growable mesh that readers fill and then turn into a ut_mesh (ut__mb_finish). */
typedef struct ut__mesh_builder {
    ut_context *ctx;
    ut_vec3d *positions; ut_vec3f *normals; size_t n_positions, n_normals, cap_p, cap_n;
    ut_vec2f *uvs; size_t n_uvs, cap_t;
    uint32_t *pos_idx, *nrm_idx, *uv_idx; size_t n_tris, cap_i, cap_ni, cap_ti;
    ut_vec3f *front, *back; size_t cap_f, cap_b;
    ut_vec3f *colors;                      /* per position (n_positions), owned; NULL: none */
    bool has_nrm_idx, has_uv_idx, has_colors;
} ut__mesh_builder;
void      ut__mb_init(ut__mesh_builder *mb, ut_context *ctx);
void      ut__mb_free(ut__mesh_builder *mb);
/* A position; the builder keeps them in double until ut__mb_finish makes them float,
 * relative to the mesh's origin. */
ut_status ut__mb_position(ut__mesh_builder *mb, ut_vec3f p);
ut_status ut__mb_position_d(ut__mesh_builder *mb, ut_vec3d p);
ut_status ut__mb_normal(ut__mesh_builder *mb, ut_vec3f n);
ut_status ut__mb_uv(ut__mesh_builder *mb, ut_vec2f t);
/* Room for positions, normals and triangles (per-face colours too when colours) beyond
 * those held: a reader's estimate from its file's length, taken only where it needs at most
 * half the memory budget's room (else nothing is reserved and the arrays grow as they fill).
 * UT_ERR_NOMEM only when an allocation fails. */
ut_status ut__mb_reserve(ut__mesh_builder *mb, size_t positions, size_t normals, size_t tris,
                         bool colours);
/* Whether np positions, nn normals and nt triangles fit in the arrays as they are (and in
 * the index range): the readers' hot loops then write them in place, else they take the
 * calls above. */
static inline bool ut__mb_room(const ut__mesh_builder *mb, size_t np, size_t nn, size_t nt)
{
    return mb->n_positions + np <= mb->cap_p && mb->n_normals + nn <= mb->cap_n &&
           3 * (mb->n_tris + nt) <= mb->cap_i && mb->n_positions + np < (size_t)UT_NO_INDEX &&
           mb->n_normals + nn < (size_t)UT_NO_INDEX && mb->n_tris + nt < (size_t)UT_NO_INDEX;
}
/* One triangle; n and t may be NULL (no normals / uvs at its corners); front and back may
 * be NULL (no per-face colour: if any triangle has colours, the others get the material's). */
ut_status ut__mb_tri(ut__mesh_builder *mb, const uint32_t v[3], const uint32_t *n,
                     const uint32_t *t, const ut_vec3f *front, const ut_vec3f *back);
/* A simple polygon of k >= 3 corners (indices as in ut__mb_tri, k each), triangulated by
 * ear clipping in its best-fit (Newell) plane: k - 2 triangles keeping the winding;
 * concave polygons are handled, a degenerate polygon is fanned. */
ut_status ut__mb_polygon(ut__mesh_builder *mb, size_t k, const uint32_t *v, const uint32_t *n,
                         const uint32_t *t, const ut_vec3f *front, const ut_vec3f *back);
/* The colour of a polygon from its corners' vertex colours: the mean of vcol[idx[0 .. k)]
 * (the meshes hold colours per face).  The readers' one rule for vertex colours. */
ut_vec3f  ut__mean_colour(const ut_vec3f *vcol, const uint32_t *idx, size_t k);
/* Move the contents into a new ut_mesh (mb is left empty; free it anyway). */
ut_status ut__mb_finish(ut__mesh_builder *mb, ut_mesh **out);

/* Vertex normals (normals.c): m's corners without a usable normal -- none, an index >=
 * n_given (generated before), or a zero-length given one -- get the angle-weighted normal
 * of the faces within crease_deg of their own, in place.  Normals [0, n_given) are kept
 * and keep their indices.  rep (may be NULL) counts repaired zero normals and crowded
 * vertices left faceted. */
typedef struct ut__smooth_report { size_t repaired, crowded; } ut__smooth_report;
ut_status ut__mesh_smooth(ut_mesh *m, size_t n_given, double crease_deg, ut__smooth_report *rep);
/* ut__mesh_smooth with every vertex smoothed pair by pair (the plain reference form). */
ut_status ut__mesh_smooth_plain(ut_mesh *m, size_t n_given, double crease_deg);
/* Drop the generated normals again (corners using them have none). */
void      ut__mesh_unsmooth(ut_mesh *m, size_t n_given);

typedef enum ut__obj_kind {
    UT__OBJ_MESH = 1, UT__OBJ_SPHERE, UT__OBJ_CONE, UT__OBJ_PATCHES,
    UT__OBJ_CURVE,             /* a Bezier chain or B-spline, drawn as lines */
    UT__OBJ_QUADRIC            /* f(x,y,z) = 0 in a box; mesh holds its tessellation */
} ut__obj_kind;

/* A curve (.utah "bezier" / "bspline"): degree, control points, and for a B-spline its
 * n_ctrl + degree + 1 knots (NULL for a Bezier chain of 3k+1 points). */
typedef struct ut__curve {
    int       degree;
    size_t    n_ctrl;
    ut_vec3d *ctrl;
    double   *knots;
    bool      control;         /* also draw the control polygon */
} ut__curve;

/* Bezier patches of degree du x dv (1..7 each); control points row-major, (du+1)*(dv+1) per
 * patch, starting at cp[first[i]]. */
typedef struct ut__patch_set {
    size_t    n;
    int      *du, *dv;
    size_t   *first;
    size_t    n_cp;
    ut_vec3d *cp;
} ut__patch_set;

/* Generated texture coordinates (.utah "map"; docs/formats.md): from the object-space
 * position, for triangles whose mesh gives no uvs. */
typedef enum ut__uv_map {
    UT__MAP_NONE = 0, UT__MAP_PLANAR, UT__MAP_SPHERICAL, UT__MAP_CYLINDRICAL
} ut__uv_map;

typedef struct ut__object {
    ut__obj_kind kind;
    int       material;        /* index into scene materials, or -1: default */
    ut_mat4d  xf;              /* object to world */
    char     *name;            /* may be NULL */
    ut_mesh  *mesh;            /* UT__OBJ_MESH (owned) */
    ut_vec3d  centre;          /* sphere: centre, radius */
    double    radius;
    ut_vec3d  base, apex;      /* cone: NFF base/apex centres and radii */
    double    base_radius, apex_radius;
    ut__patch_set patches;     /* UT__OBJ_PATCHES (owned) */
    ut__curve curve;           /* UT__OBJ_CURVE (owned); mesh is an empty mesh */
    double    quadric[10];     /* UT__OBJ_QUADRIC: a b c d e f g h j k of f = ax^2 + by^2 +
                                  cz^2 + 2dxy + 2eyz + 2fxz + 2gx + 2hy + 2jz + k, object
                                  space, inside the box [q_lo, q_hi]; mesh (owned) is its
                                  tessellation for the rasterizer */
    ut_vec3d  q_lo, q_hi;
    ut__uv_map uv_map;         /* 0: none */
    int       uv_axis;         /* the map's axis: 0 x, 1 y, 2 z */
    /* UT__OBJ_MESH vertex normals: smooth (the format lets utah generate them: not NFF),
     * the crease they were generated with (negative: off, the file's faces stay flat), the
     * mesh's normals [0, n_given) that came with it, and repaired zero-length ones;
     * normals_pending: generated when a render first needs them (ut__scene_normals) */
    bool      smooth;
    double    crease;
    size_t    n_given_normals, repaired_normals;
    bool      normals_pending;
} ut__object;

struct ut_scene {
    ut_context  *ctx;
    ut__object  *objects;   size_t n_objects, cap_objects;
    ut_material *materials; size_t n_materials, cap_materials;
    char       **material_names;             /* parallel to materials; NULL entries allowed */
    size_t       cap_material_names;
    ut_light    *lights;    size_t n_lights, cap_lights;
    ut_camera    camera;    bool has_camera;
    ut_vec3d     objview_dir, objview_up;    /* object view: direction from centre to eye */
    ut_vec3f     background; bool has_background;
    double       ambient;                    /* global ambient intensity Ia (default 1) */
    double       crease;                     /* for meshes added later (UT_CREASE_DEFAULT) */
    int          width, height;
    ut_render_opts settings;                 /* from "render" statements; unset fields 0 */
    /* textures (src/scene/scene_tex.c): owned, immutable, read by the render workers */
    struct ut__texture **textures; size_t n_textures, cap_textures;
    char       **texture_names;              /* parallel to textures; NULL entries allowed */
    size_t       cap_texture_names;
    int         *material_tex;               /* per material: texture index + 1, 0 = none; */
    size_t       n_material_tex, cap_material_tex;   /* materials >= n_material_tex: none */
    char       **warnings;                   /* what loading could not honour (owned) */
    size_t       n_warnings, cap_warnings, dropped_warnings;
    bool         far_warned;       /* ut__scene_check_far has warned */
    char       **files;                      /* every file loading read, once each (owned) */
    size_t       n_files, cap_files;
    bool         animated;                   /* a .utah expression read clock or frame */
    ut__volume **volumes;   size_t n_volumes, cap_volumes;   /* owned (volume.c) */
    ut__tf_point *tf;       size_t n_tf, cap_tf;             /* the transfer function */
};

/* At most this many warnings are kept; later ones are counted. */
#define UT__MAX_WARNINGS 64
/* Record a warning on the scene (printf format): input that was read but cannot be honoured
 * as written (a missing material library, an unreadable texture). */
void      ut__scene_warn(ut_scene *sc, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

ut_status ut__scene_new(ut_context *ctx, ut_scene **out);
/* Record path as a file the load read (once; ut_scene_file lists them). */
ut_status ut__scene_add_file(ut_scene *sc, const char *path);
/* Append an object; on success the scene owns obj's mesh / patches / name (on failure the
 * caller still does). */
/* Warn (once) when the scene's box lies farther from the world origin than
 * UT__FAR_RATIO times its diagonal: transforms in double then keep less than float
 * precision of its shape (docs/rendering.md, "Far from the origin"). */
#define UT__FAR_RATIO 67108864.0              /* 2^26 */
void      ut__scene_check_far(ut_scene *sc);
ut_status ut__scene_push(ut_scene *sc, const ut__object *obj);
/* Marks a mesh object's vertex normals (obj->smooth only) as pending: ut__scene_normals
 * generates them with its crease. */
void      ut__object_smooth(ut__object *obj);
/* Generates the pending vertex normals of every mesh object of sc, in place: the renders,
 * the solver and the tessellation that read vertex normals call it first (a scene is used
 * by one thread at a time). */
ut_status ut__scene_normals(const ut_scene *sc);
/* Free what an object owns (not the object itself). */
void      ut__object_release(ut_context *ctx, ut__object *obj);
/* Free the scene's textures (ut_scene_free calls it). */
void      ut__scene_free_textures(ut_scene *sc);
/* The texture of material i (i may be -1 or >= n_materials: NULL). */
const struct ut__texture *ut__scene_material_texture(const ut_scene *sc, int i);
/* Generated uvs of one triangle (.utah "map"; formulas in docs/formats.md) from its
 * object-space corners p and the object's object-space box [lo, hi]; axis 0 x, 1 y, 2 z. */
void      ut__map_uvs(ut__uv_map kind, int axis, ut_vec3d lo, ut_vec3d hi, const ut_vec3d p[3],
                      ut_vec2f uv[3]);
/* The box of n points (lo > hi when n == 0). */
void      ut__points_box(const ut_vec3f *pts, size_t n, ut_vec3d *lo, ut_vec3d *hi);
/* World-space bounds of one object (spheres and cones by their boxes). false if empty. */
bool      ut__object_bounds(const ut__object *o, ut_vec3d *lo, ut_vec3d *hi);
#endif
