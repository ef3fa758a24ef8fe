/* src/volume/mc_normal.c: marching cubes' vertex normals (docs/volume.md), both made
 * toward lower values and mapped to world space by the transpose of the world-to-index
 * matrix: the voxel normal (the default; Lorensen and Cline 1987, as vtkFlyingEdges3D), the
 * gradients of the two voxels of the vertex's grid edge by differences, interpolated by the
 * edge parameter; and the trilinear normal, central differences of the trilinear
 * interpolant at +-0.5 voxel around the vertex (six samples). */
#include "volume.h"
#include "../core/mat.h"
#include <math.h>

/* The 8 voxels of the cell from offset o into c (sy, sz: the row and layer strides). */
#define MC_CELL(T)                                                                        \
    do {                                                                                  \
        const T *p_ = (const T *)v->data + o;                                             \
        c[0] = p_[0];                                                                     \
        c[1] = p_[1];                                                                     \
        c[2] = p_[sy];                                                                    \
        c[3] = p_[sy + 1];                                                                \
        c[4] = p_[sz];                                                                    \
        c[5] = p_[sz + 1];                                                                \
        c[6] = p_[sz + sy];                                                               \
        c[7] = p_[sz + sy + 1];                                                           \
    } while (0)

/* ut__vol_sample's trilinear value at (x, y, z), by its arithmetic: inside the grid the
 * cell's index is the truncation (the floor of a coordinate >= 0); elsewhere its own. */
static inline double trilinear(const ut__volume *v, double x, double y, double z)
{
    long i, j, k;
    size_t o, sy = (size_t)v->n[0], sz = sy * (size_t)v->n[1];
    double c[8];
    if (!(x >= 0 && y >= 0 && z >= 0))
        return ut__vol_sample(v, UT_INTERP_TRILINEAR, x, y, z);
    i = (long)x;
    j = (long)y;
    k = (long)z;
    if (i + 1 >= v->n[0] || j + 1 >= v->n[1] || k + 1 >= v->n[2])
        return ut__vol_sample(v, UT_INTERP_TRILINEAR, x, y, z);
    o = (size_t)i + sy * (size_t)j + sz * (size_t)k;
    switch (v->type) {
#define CELL_CASE(E, T, S)                                                                \
    case E: MC_CELL(T); break;
    UT__VOXEL_TYPES(CELL_CASE)
#undef CELL_CASE
    default: return ut__vol_sample(v, UT_INTERP_TRILINEAR, x, y, z);
    }
    return ut__vc_lerp8_in(c, x - (double)i, y - (double)j, z - (double)k);
}
#undef MC_CELL

ut_vec3f ut__mc_normal(const ut__volume *v, const double x[3])
{
    double g[3];
    g[0] = trilinear(v, x[0] + 0.5, x[1], x[2]) - trilinear(v, x[0] - 0.5, x[1], x[2]);
    g[1] = trilinear(v, x[0], x[1] + 0.5, x[2]) - trilinear(v, x[0], x[1] - 0.5, x[2]);
    g[2] = trilinear(v, x[0], x[1], x[2] + 0.5) - trilinear(v, x[0], x[1], x[2] - 0.5);
    return ut__mc_world_normal(v, g[0], g[1], g[2]);
}

/* The derivative along one axis at voxel o (index i of n, stride s): the central difference
 * inside, the one-sided one at the grid's ends, 0 on an axis of one voxel. */
static inline double diff(const ut__volume *v, size_t o, int i, int n, size_t s)
{
    if (i > 0 && i + 1 < n)
        return 0.5 * (ut__voxel(v, o + s) - ut__voxel(v, o - s));
    if (n < 2)
        return 0;
    return i == 0 ? ut__voxel(v, o + s) - ut__voxel(v, o)
                  : ut__voxel(v, o) - ut__voxel(v, o - s);
}

/* The gradient of v at voxel c by differences (diff). */
static void voxel_gradient(const ut__volume *v, const int c[3], double g[3])
{
    size_t sy = (size_t)v->n[0], sz = sy * (size_t)v->n[1];
    size_t o = (size_t)c[0] + sy * (size_t)c[1] + sz * (size_t)c[2];
    g[0] = diff(v, o, c[0], v->n[0], 1);
    g[1] = diff(v, o, c[1], v->n[1], sy);
    g[2] = diff(v, o, c[2], v->n[2], sz);
}

void ut__mc_edge_vertex(const ut__volume *v, bool trilinear_n, int i, int j, int k, int axis,
                        double fa, double fb, ut_vec3f *pos, ut_vec3f *nrm)
{
    double t = fa / (fa - fb), x[3];           /* the signs differ: fa != fb */
    int c[3];
    ut_vec3d p;
    x[0] = c[0] = i;
    x[1] = c[1] = j;
    x[2] = c[2] = k;
    x[axis] += t;
    p = ut__m4_point(&v->i2w, ut_v3d(x[0], x[1], x[2]));     /* ut_m4d_apply_point */
    pos->x = (float)p.x;
    pos->y = (float)p.y;
    pos->z = (float)p.z;
    *nrm = ut__mc_edge_normal(v, trilinear_n, x, c, axis, t);
}

ut_vec3f ut__mc_edge_normal(const ut__volume *v, bool trilinear_n, const double x[3],
                            const int c[3], int axis, double t)
{
    double ga[3], gb[3], g[3];
    int d, b[3];
    if (trilinear_n)
        return ut__mc_normal(v, x);
    b[0] = c[0];
    b[1] = c[1];
    b[2] = c[2];
    b[axis]++;
    voxel_gradient(v, c, ga);
    voxel_gradient(v, b, gb);
    for (d = 0; d < 3; d++)
        g[d] = ga[d] + t * (gb[d] - ga[d]);
    return ut__mc_world_normal(v, g[0], g[1], g[2]);
}

/* The normal at index point x inside cell c: trilinear, or the voxel gradients of the
 * cell's corners interpolated trilinearly at x. */
ut_vec3f ut__mc_cell_normal(const ut__volume *v, bool trilinear_n, const double x[3],
                            const int c[3])
{
    double gc[8][3], q[8], g[3];
    int n, d, k[3];
    if (trilinear_n)
        return ut__mc_normal(v, x);
    for (n = 0; n < 8; n++) {
        k[0] = c[0] + (n & 1);
        k[1] = c[1] + (n >> 1 & 1);
        k[2] = c[2] + (n >> 2 & 1);
        voxel_gradient(v, k, gc[n]);
    }
    for (d = 0; d < 3; d++) {
        for (n = 0; n < 8; n++)
            q[n] = gc[n][d];
        g[d] = ut__vc_lerp8_in(q, x[0] - c[0], x[1] - c[1], x[2] - c[2]);
    }
    return ut__mc_world_normal(v, g[0], g[1], g[2]);
}

