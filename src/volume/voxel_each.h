/* src/volume/voxel_each.h: the template UT_VOXEL_TMPL (a header's name, in quotes) included
 * once per voxel type (UT__VOXEL_TYPES' order), with UT_T the C type and UT_NAME(x) the name
 * x with the type's suffix (x_u8 ... x_f64); UT_T, UT_NAME and UT_VOXEL_TMPL are undefined
 * after.  No include guard: each use instantiates its own template. */
#define UT_T uint8_t
#define UT_NAME(x) x##_u8
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T int8_t
#define UT_NAME(x) x##_i8
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T uint16_t
#define UT_NAME(x) x##_u16
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T int16_t
#define UT_NAME(x) x##_i16
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T uint32_t
#define UT_NAME(x) x##_u32
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T int32_t
#define UT_NAME(x) x##_i32
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T float
#define UT_NAME(x) x##_f32
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#define UT_T double
#define UT_NAME(x) x##_f64
#include UT_VOXEL_TMPL
#undef UT_T
#undef UT_NAME
#undef UT_VOXEL_TMPL
