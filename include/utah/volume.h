/* utah/volume.h: volumes in a scene (NRRD, MetaImage, raw files and synthetic fields; see
 * docs/volume.md), what they hold, their transfer function, and how --mode volume draws
 * them.  Volumes keep their own voxel type in memory. */
#ifndef UTAH_VOLUME_H
#define UTAH_VOLUME_H
#include "core.h"
#include "scene.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef enum ut_voxel_type {
    UT_VOXEL_DEFAULT = 0, UT_VOXEL_U8, UT_VOXEL_I8, UT_VOXEL_U16, UT_VOXEL_I16, UT_VOXEL_U32,
    UT_VOXEL_I32, UT_VOXEL_F32, UT_VOXEL_F64
} ut_voxel_type;

/* What volume i of a scene holds.  Voxel (i, j, k) sits at origin + i a + j b + k c in the
 * volume's own space (a, b, c: the axis directions, of lengths spacing[0..2]), which the
 * scene's transform then takes to world space. */
typedef struct ut_volume_info {
    int           dims[3];        /* voxels along each axis, >= 1 */
    ut_voxel_type type;           /* as stored in memory */
    double        spacing[3];     /* length of each axis step */
    ut_vec3d      origin;         /* voxel (0, 0, 0), the volume's own space */
    ut_vec3d      axes[3];        /* a, b, c */
    double        min, max;       /* the range of the voxel values (NaN voxels excluded) */
    size_t        nan_voxels;     /* NaN voxels, read as min (docs/volume.md) */
    size_t        bytes;          /* the voxels in memory */
} ut_volume_info;

/* The number of volumes in sc (0 for NULL). */
size_t      ut_scene_volume_count(const ut_scene *sc);
/* Volume i of sc into *out; UT_ERR_ARG for a NULL argument, UT_ERR_RANGE for i too large. */
ut_status   ut_scene_get_volume(const ut_scene *sc, size_t i, ut_volume_info *out);
/* "u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64"; "?" for anything else. */
const char *ut_voxel_type_name(ut_voxel_type t);
/* Replace sc's transfer function by the one in the file at path: "transfer S R G B A"
 * lines (and '#' comments), as the .utah statement (docs/volume.md).  Errors are
 * FILE:LINE (UT_ERR_PARSE) or UT_ERR_IO; on failure sc keeps its transfer function. */
ut_status   ut_scene_load_transfer(ut_context *ctx, ut_scene *sc, const char *path);
/* The isosurface v = iso of volume i of sc as a new mesh in world space (marching cubes
 * with the asymptotic decider on ambiguous faces; docs/volume.md): vertices welded along
 * the grid edges, normals toward lower values, triangles wound to face them.  A voxel
 * counts as above when v > iso.  UT_ERR_RANGE for i too large or a non-finite iso; the
 * mesh may have no triangles. */
ut_status   ut_scene_isosurface(ut_context *ctx, const ut_scene *sc, size_t i, double iso,
                                ut_mesh **out);
/* How marching cubes pairs the four crossings of an ambiguous face. */
typedef enum ut_mc_table {
    UT_MC_DEFAULT = 0,    /* the asymptotic decider */
    UT_MC_DECIDER,        /* the bilinear interpolant's saddle decides (consistent) */
    UT_MC_LORENSEN        /* the plain Lorensen-Cline table: the corners below the isovalue
                             stay apart, the above ones join; fanned from each loop's first
                             vertex, no centre vertices (docs/volume.md) */
} ut_mc_table;
/* How marching cubes makes its vertex normals (both toward lower values, unit length). */
typedef enum ut_mc_normals {
    UT_MC_NORMALS_DEFAULT = 0,    /* the voxel normal */
    UT_MC_NORMALS_VOXEL,          /* the gradients of the vertex's two edge voxels by central
                                     differences (one-sided at the grid's ends), interpolated
                                     along the edge (Lorensen and Cline) */
    UT_MC_NORMALS_TRILINEAR       /* central differences of the trilinear interpolant at
                                     +-0.5 voxel around the vertex */
} ut_mc_normals;
typedef struct ut_isosurface_opts {
    ut_mc_table   table;      /* 0 -> UT_MC_DECIDER */
    ut_mc_normals normals;    /* 0 -> UT_MC_NORMALS_VOXEL */
} ut_isosurface_opts;
/* ut_scene_isosurface with options (opts NULL: the defaults); UT_ERR_RANGE for an unknown
 * table or normals. */
ut_status   ut_scene_isosurface_opts(ut_context *ctx, const ut_scene *sc, size_t i, double iso,
                                     const ut_isosurface_opts *opts, ut_mesh **out);
/* The number of transfer-function points of sc (0: the default ramp, docs/volume.md). */
size_t      ut_scene_transfer_points(const ut_scene *sc);

#ifdef __cplusplus
}
#endif
#endif
