/* src/cl/ray_abi.h: the contract between the ray kernels (kernels/ray.cl) and their host
 * (cl_ray.c), one copy for both sides (shared with the kernels: src/core/clc.h).  The scene
 * travels as plain int / double / float arrays in the layouts below, never as C structs
 * (OpenCL's alignment of double3 and bool differs from the host's).  The primitive kinds,
 * the stack bounds and the cutoff weight are src/ray/isect.h's; the material and light
 * records src/shade/phong.h's. */
#ifndef UT_SRC_CL_RAY_ABI_H
#define UT_SRC_CL_RAY_ABI_H

/* pi: ints per primitive: kind (ut__prim_kind), corner normals, flipped front, transform
 * index (-1: none), material (the default one sits after the scene's), quadric index */
#define UT_RY_PI_N 8
#define UT_RY_PI_KIND 0
#define UT_RY_PI_HAS_N 1
#define UT_RY_PI_FLIP 2
#define UT_RY_PI_XF 3
#define UT_RY_PI_MAT 4
#define UT_RY_PI_QUAD 5

/* pd: doubles per primitive: scale, radii, three points (a triangle's corners, a sphere's
 * or cone's centres), three float normals (exact in double), front and back colours */
#define UT_RY_PD_N 28
#define UT_RY_PD_SCALE 0
#define UT_RY_PD_R0 1
#define UT_RY_PD_R1 2
#define UT_RY_PD_P 3
#define UT_RY_PD_NRM 12
#define UT_RY_PD_FRONT 21
#define UT_RY_PD_BACK 24

/* leaf: doubles per BVH leaf slot: primitive, kind (or UT_RY_LEAF_SPHERE: a sphere without
 * transform, radius at 2, centre at UT_RY_PD_P), then a triangle's corners at UT_RY_PD_P */
#define UT_RY_LEAF_N 12
#define UT_RY_LEAF_SPHERE 16

/* xfs: per transform the forward and inverse matrices, row-major 4 x 4 */
#define UT_RY_XF_N 32

/* node_d (floats) / node_u (uints): the root's box (lo xyz, hi xyz) / its leaf start and
 * count (0 0 for an interior root), then per quad of the 4-wide BVH its boxes b[plane][child]
 * (24) / children's refs (4) then counts (4; UT__QUAD_EMPTY: an unused slot) */
#define UT_RY_NODE_D(nq) (6 + 24 * (nq))
#define UT_RY_NODE_U(nq) (2 + 8 * (nq))

/* view: doubles: eye, forward, right, up, tan of half the vertical field, aspect, half
 * height (orthographic), hither, yon, background, ambient */
#define UT_RY_VIEW_N 24
#define UT_RY_V_FROM 0
#define UT_RY_V_FWD 3
#define UT_RY_V_RIGHT 6
#define UT_RY_V_UP 9
#define UT_RY_V_TAN_H 12
#define UT_RY_V_ASPECT 13
#define UT_RY_V_HALF_H 14
#define UT_RY_V_HITHER 15
#define UT_RY_V_YON 16
#define UT_RY_V_BG 17
#define UT_RY_V_AMBIENT 20

/* cfg: ints: image size (a region's), supersampling, --spd, depth, lighting model
 * (src/shade/phong.h's UT_LM_*), orthographic, lights, binary BVH nodes, items per row (W, or
 * W + 1 corners under --spd), items in all, the resolve filter (image_impl.h's ut__filter),
 * the frame's size, the image's first pixel in the frame (0, 0 without a region) and the
 * shadow cache on (1) or off (0) */
#define UT_RY_CFG_N 17
#define UT_RY_C_WIDTH 0
#define UT_RY_C_HEIGHT 1
#define UT_RY_C_SS 2
#define UT_RY_C_SPD 3
#define UT_RY_C_DEPTH 4
#define UT_RY_C_MODEL 5
#define UT_RY_C_ORTHO 6
#define UT_RY_C_NLIGHTS 7
#define UT_RY_C_NNODES 8
#define UT_RY_C_ROW 9
#define UT_RY_C_ITEMS 10
#define UT_RY_C_FILTER 11
#define UT_RY_C_FULL_W 12
#define UT_RY_C_FULL_H 13
#define UT_RY_C_OFF_X 14
#define UT_RY_C_OFF_Y 15
#define UT_RY_C_SHADOW_CACHE 16
/* the lights the kernel's shadow cache keeps an occluder for (the first ones) */
#define UT_RY_OCC 8

/* counters (uints per item, ulongs per slot): eye rays, eye rays that hit, reflected,
 * refracted and shadow rays, tests per primitive kind, BVH node tests */
#define UT_RY_K_EYE 0
#define UT_RY_K_EYE_HIT 1
#define UT_RY_K_REFLECT 2
#define UT_RY_K_REFRACT 3
#define UT_RY_K_SHADOW 4
#define UT_RY_K_TESTS 5
#define UT_RY_K_NODES 9
#define UT_RY_K_N 10

/* the work-group size of ut_k_ray_trace (its counters are summed per group in local
 * memory); places per take from the shared counter of ut_k_ray_trace_blocks (a multiple of
 * UT_RY_LOCAL) */
#define UT_RY_LOCAL 64
#define UT_RY_BLOCK 128
/* ut_k_ray_trace_blocks walks the items in tiles of UT_RY_TILE_W x UT_RY_TILE_H (one block
 * each), row after row of tiles */
#define UT_RY_TILE_W 16
#define UT_RY_TILE_H 8

/* The arguments, in order: X(ID, kernel type, name), separated by SEP() (function-like,
 * so it passes through the lists unexpanded).  Both entry points take the scene arrays
 * first, then the first item and the count of the enqueue, the colours and the counters;
 * ut_k_ray_trace then its local scratch, ut_k_ray_trace_blocks the block counters, the
 * block size and the enqueue's index. */
#define UT_RY_SCENE_ARGS(X, SEP)                                                            \
    X(PI, __global const int *, pi) SEP() X(PD, __global const double *, pd)                 \
    SEP() X(NODE_D, __global const float *, node_d) SEP() X(NODE_U, __global const uint *, node_u) \
    SEP() X(LEAF, __global const double *, leaf) SEP() X(QUADS, __global const double *, quads)  \
    SEP() X(XFS, __global const double *, xfs) SEP() X(MATS, __global const double *, mats)      \
    SEP() X(LIGHTS, __global const double *, lights) SEP() X(VIEW, __global const double *, view) \
    SEP() X(CFG, __global const int *, cfg) SEP() X(FIRST, const int, first)                   \
    SEP() X(COUNT, const int, count) SEP() X(RGB, __global float *, rgb)                       \
    SEP() X(COUNTS, __global ulong *, counts)
#define UT_RY_TRACE_ARGS(X, SEP) UT_RY_SCENE_ARGS(X, SEP) SEP() X(SCRATCH, __local uint *, scratch)
#define UT_RY_BLOCKS_ARGS(X, SEP)                                                           \
    UT_RY_SCENE_ARGS(X, SEP) SEP() X(NEXT, __global int *, next) SEP() X(BLOCK, const int, block) \
    SEP() X(RUN, const int, run)

#define UT_RY_COMMA() ,
#define UT_RY_PARAM(id, type, name) type name
#define UT_RY_TRACE_INDEX(id, type, name) UT_RY_TRACE_##id
#define UT_RY_BLOCKS_INDEX(id, type, name) UT_RY_BLOCKS_##id
enum { UT_RY_TRACE_ARGS(UT_RY_TRACE_INDEX, UT_RY_COMMA), UT_RY_TRACE_NARGS };
enum { UT_RY_BLOCKS_ARGS(UT_RY_BLOCKS_INDEX, UT_RY_COMMA), UT_RY_BLOCKS_NARGS };
#endif
