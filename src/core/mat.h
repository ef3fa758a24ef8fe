/* src/core/mat.h: 4x4 matrix times point / vector as inline functions, for the per-vertex
 * loops of the renderers, over the double vectors of clc.h (the public ut_v3d_* and
 * ut_m4d_apply_* in math.c are these, so both give the same bits).  Never installed. */
#ifndef UT_SRC_CORE_MAT_H
#define UT_SRC_CORE_MAT_H
#include "clc.h"

static inline ut_vec3d ut__v3_from_f(ut_vec3f a) { return ut__v3(a.x, a.y, a.z); }

/* M (x, y, z, 1): the homogeneous result, no divide. */
static inline ut_vec4d ut__m4_point4(const ut_mat4d *m, ut_vec3d p)
{
    const double (*a)[4] = m->m;
    ut_vec4d c;
    c.x = a[0][0] * p.x + a[0][1] * p.y + a[0][2] * p.z + a[0][3];
    c.y = a[1][0] * p.x + a[1][1] * p.y + a[1][2] * p.z + a[1][3];
    c.z = a[2][0] * p.x + a[2][1] * p.y + a[2][2] * p.z + a[2][3];
    c.w = a[3][0] * p.x + a[3][1] * p.y + a[3][2] * p.z + a[3][3];
    return c;
}

/* M (x, y, z, 1) divided by w' (unless w' is 1 or 0). */
static inline ut_vec3d ut__m4_point(const ut_mat4d *m, ut_vec3d p)
{
    ut_vec4d c = ut__m4_point4(m, p);
    ut_vec3d r;
    r.x = c.x;
    r.y = c.y;
    r.z = c.z;
    if (c.w != 1 && c.w != 0) {
        r.x /= c.w;
        r.y /= c.w;
        r.z /= c.w;
    }
    return r;
}

/* M (x, y, z, 0). */
static inline ut_vec3d ut__m4_vector(const ut_mat4d *m, ut_vec3d v)
{
    const double (*a)[4] = m->m;
    ut_vec3d r;
    r.x = a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z;
    r.y = a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z;
    r.z = a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z;
    return r;
}
#endif
