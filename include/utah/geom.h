/* utah/geom.h: tessellating a scene's patches and surfaces into one mesh, with the error of
 * the tessellation stated, and writing meshes as Wavefront OBJ (docs/rendering.md, "Curves
 * and surfaces").  Options are zero-default structs. */
#ifndef UTAH_GEOM_H
#define UTAH_GEOM_H
#include "core.h"
#include "scene.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef struct ut_tess_opts {     /* every field: 0 = the documented default */
    int    tess;                  /* > 0: uniform tess x tess per patch (1..1024) */
    double tol;                   /* adaptive tolerance in object units; 0 (with tess 0) ->
                                     1e-3 of each patch set's bounding-box diagonal */
    bool   flip;                  /* reverse orientation: normals dQ/dv x dQ/du (the Newell
                                     teapot's patches give inward dQ/du x dQ/dv) */
    bool   measure;               /* compute the error fields of ut_tess_stats (costs about
                                     15 patch evaluations per triangle) */
} ut_tess_opts;

typedef struct ut_tess_stats {
    size_t triangles, vertices;   /* of the whole mesh */
    size_t patches;               /* patches tessellated */
    double tol;                   /* the tolerance used (largest over patch sets), 0: uniform */
    bool   tol_clamped;           /* a tolerance was below float resolution and was raised */
    /* measure: over the patches, in object units: max and RMS of |Q(u,v) - L(u,v)| at 15
     * barycentric samples per triangle (a lattice plus one next to each corner; 7 above
     * 400000 triangles), Q the exact surface, L the triangle's linear interpolant; and the
     * largest angle between the interpolated vertex normal and the exact normal. */
    double max_error, rms_error, max_normal_deg;
    size_t samples;
    double ms;                    /* tessellation time (not the measurement) */
} ut_tess_stats;

/* One mesh (world space, every object's transform applied) holding every object of sc:
 * meshes as they are, patch sets tessellated by opts, spheres, cones and surfaces as the
 * rasterizer tessellates them.  Patches are crack-free: shared boundary curves give shared
 * vertices, and positions that are equal are merged into one index.  Normals are per vertex
 * (limit normals at collapsed edges).  opts and stats may be NULL.  tess outside 0..1024 or
 * a negative tol gives UT_ERR_RANGE; a scene without objects gives an empty mesh. */
ut_status ut_scene_tessellate(ut_context *ctx, const ut_scene *sc, const ut_tess_opts *opts,
                              ut_mesh **out, ut_tess_stats *stats);

/* Write mesh as Wavefront OBJ text (v, vn when the mesh has normals, f a//n or a b c),
 * atomically: a temporary file renamed over path at the end (UT_ERR_IO on failure, and no
 * partial file is left). */
ut_status ut_mesh_write_obj(ut_context *ctx, const ut_mesh *mesh, const char *path);
/* ut_mesh_write_obj with the output-file fields of opts (may be NULL): force, temp_fn and
 * temp_user, as ut_image_write takes them; its other fields are ignored.  An existing file
 * at path keeps its permission bits, and one that is not writable is replaced only with
 * force (else UT_ERR_IO). */
ut_status ut_mesh_write_obj_opts(ut_context *ctx, const ut_mesh *mesh, const char *path,
                                 const ut_write_opts *opts);
/* Write mesh as binary little-endian PLY, atomically and with the output-file fields of
 * opts (may be NULL) as ut_mesh_write_obj_opts.  Element vertex: float x y z (world
 * positions: origin + position), float nx ny nz when every position has one normal (all the
 * corners that use it carry the same normal), and float red green blue when vertex_rgb is
 * not NULL (one linear colour per position, as given, unclamped; a NaN or Inf is
 * UT_ERR_RANGE before anything is written).  Element face: list uchar int vertex_indices,
 * one triangle each.  More than 2^31 - 1 positions is UT_ERR_RANGE. */
ut_status ut_mesh_write_ply(ut_context *ctx, const ut_mesh *mesh, const ut_vec3f *vertex_rgb,
                            const char *path, const ut_write_opts *opts);

#ifdef __cplusplus
}
#endif
#endif
