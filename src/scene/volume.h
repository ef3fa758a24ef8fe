/* src/scene/volume.h: the volume data model (docs/volume.md): voxels in their own type and
 * native byte order, the index-to-world transform, the value range; the transfer function;
 * the synthetic fields.  The readers (src/io) fill volumes, src/volume draws them.
 * Never installed. */
#ifndef UT_SRC_SCENE_VOLUME_H
#define UT_SRC_SCENE_VOLUME_H
#include "utah/volume.h"
#include "../core/core.h"

#define UT__VOL_MAX_DIM 65536              /* voxels along an axis */
/* Largest voxel count a volume may have; the fuzz build lowers it so that a tiny input
 * (a "field" statement, a gzip header) cannot exhaust memory. */
#ifdef UT_FUZZ
#define UT__VOL_MAX_VOXELS ((uint64_t)1 << 22)
#else
#define UT__VOL_MAX_VOXELS ((uint64_t)1 << 48)
#endif

typedef struct ut__volume {
    ut_context   *ctx;
    ut_voxel_type type;
    int           n[3];
    size_t        count;                  /* n[0] n[1] n[2] */
    void         *data;                   /* count voxels, x fastest, native byte order */
    ut_vec3d      origin, axes[3];        /* the volume's own space (ut_volume_info) */
    ut_mat4d      i2w, w2i;               /* index (i, j, k) to world and back */
    double        vmin, vmax;
    size_t        nan_voxels;
    int           material;               /* shading coefficients; -1: the default */
} ut__volume;

/* One transfer-function point: opacity a per voxel of the finest spacing. */
typedef struct ut__tf_point { double s, r, g, b, a; } ut__tf_point;

/* The size of a voxel of type t in bytes (0 for an unknown type). */
size_t    ut__voxel_size(ut_voxel_type t);
/* A volume of n[0] x n[1] x n[2] voxels of type t with unset voxels (the budget checked
 * first; dims of 0 or above UT__VOL_MAX_DIM give UT_ERR_RANGE naming what); the geometry
 * is the unit grid at the origin until ut__volume_place. */
ut_status ut__volume_new(ut_context *ctx, ut_voxel_type t, const int n[3], const char *what,
                         ut__volume **out);
void      ut__volume_free(ut__volume *v);
/* The geometry: voxel (i, j, k) at origin + i axes[0] + j axes[1] + k axes[2], then xf
 * (NULL: identity).  UT_ERR_RANGE when the axes are degenerate. */
ut_status ut__volume_place(ut__volume *v, ut_vec3d origin, const ut_vec3d axes[3],
                           const ut_mat4d *xf);
/* Decode count voxels of v's type from raw bytes in the given byte order into v (raw may
 * be v->data itself: swapped in place). */
void      ut__volume_decode(ut__volume *v, const unsigned char *raw, bool big_endian);
/* The range; NaN voxels become the range's minimum and are counted.  Infinite voxels are
 * an error (UT_ERR_PARSE, "NAME: byte N: expected finite voxels, found inf"). */
ut_status ut__volume_finish(ut__volume *v, const char *name, size_t data_offset);
/* The voxel types, for code written once per type: X(enum, C type, name suffix). */
#define UT__VOXEL_TYPES(X)                                                                \
    X(UT_VOXEL_U8, uint8_t, u8) X(UT_VOXEL_I8, int8_t, i8) X(UT_VOXEL_U16, uint16_t, u16)  \
    X(UT_VOXEL_I16, int16_t, i16) X(UT_VOXEL_U32, uint32_t, u32)                          \
    X(UT_VOXEL_I32, int32_t, i32) X(UT_VOXEL_F32, float, f32) X(UT_VOXEL_F64, double, f64)
/* Voxel at linear index i as a double (inline: the per-voxel loops call it). */
static inline double ut__voxel(const ut__volume *v, size_t i)
{
    switch (v->type) {
#define UT__VOXEL_AT(E, T, S)                                                             \
    case E: return ((const T *)v->data)[i];
    UT__VOXEL_TYPES(UT__VOXEL_AT)
#undef UT__VOXEL_AT
    case UT_VOXEL_DEFAULT: break;
    }
    return 0;
}
/* Append v to sc (sc owns it then, also on failure). */
struct ut_scene;
ut_status ut__scene_add_volume(struct ut_scene *sc, ut__volume *v);
/* Append a transfer-function point (s must not decrease; UT_ERR_RANGE otherwise). */
ut_status ut__scene_add_tf(struct ut_scene *sc, const ut__tf_point *p);

/* The synthetic fields on [-1, 1]^3 (docs/volume.md): Marschner-Lobb (alpha 0.25,
 * f_M 6) and the sphere R - |p|, analytic at any point. */
double    ut__marschner_lobb(double x, double y, double z);
double    ut__sphere_field(double x, double y, double z, double radius);
typedef enum ut__field { UT__FIELD_ML = 1, UT__FIELD_SPHERE } ut__field;
/* The field sampled at n[0] x n[1] x n[2] voxels spanning [-1, 1]^3 (voxel 0 at -1, the
 * last at +1; an axis of 1 voxel sits at 0), f32, under xf. */
ut_status ut__volume_field(ut_context *ctx, ut__field f, const int n[3], double radius,
                           const ut_mat4d *xf, ut__volume **out);
#endif
