/* src/core/math.c: double vectors and 4x4 matrices (column vectors, m[row][col]).
 * Plain double arithmetic; the inverse is by cofactors (exact up to rounding, no pivoting). */
#include "utah/core.h"
#include "mat.h"
#include <math.h>
#include <string.h>

#define UT_PI 3.14159265358979323846

ut_vec3d ut_v3d(double x, double y, double z) { return ut__v3(x, y, z); }
ut_vec3d ut_v3d_add(ut_vec3d a, ut_vec3d b) { return ut__v3_add(a, b); }
ut_vec3d ut_v3d_sub(ut_vec3d a, ut_vec3d b) { return ut__v3_sub(a, b); }
ut_vec3d ut_v3d_scale(ut_vec3d a, double s) { return ut__v3_scale(a, s); }
double ut_v3d_dot(ut_vec3d a, ut_vec3d b) { return ut__v3_dot(a, b); }
ut_vec3d ut_v3d_cross(ut_vec3d a, ut_vec3d b) { return ut__v3_cross(a, b); }
double ut_v3d_length(ut_vec3d a) { return sqrt(ut__v3_dot(a, a)); }
ut_vec3d ut_v3d_normalize(ut_vec3d a) { return ut__v3_normalize(a); }
ut_vec3f ut_v3f_from_d(ut_vec3d a)
{
    ut_vec3f v = { (float)a.x, (float)a.y, (float)a.z };
    return v;
}
ut_vec3d ut_v3d_from_f(ut_vec3f a) { return ut__v3_from_f(a); }

ut_mat4d ut_m4d_identity(void)
{
    ut_mat4d m;
    memset(&m, 0, sizeof m);
    m.m[0][0] = m.m[1][1] = m.m[2][2] = m.m[3][3] = 1;
    return m;
}

/* The public functions' rule (utah/core.h): a NULL matrix reads as the identity. */
static const ut_mat4d *or_identity(const ut_mat4d *a, ut_mat4d *id)
{
    if (a)
        return a;
    *id = ut_m4d_identity();
    return id;
}

ut_mat4d ut_m4d_mul(const ut_mat4d *a, const ut_mat4d *b)
{
    ut_mat4d r;
    int i, j, k;
    if (!a || !b)
        return *or_identity(a ? a : b, &r);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double s = 0;
            for (k = 0; k < 4; k++)
                s += a->m[i][k] * b->m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

ut_mat4d ut_m4d_translate(double x, double y, double z)
{
    ut_mat4d m = ut_m4d_identity();
    m.m[0][3] = x;
    m.m[1][3] = y;
    m.m[2][3] = z;
    return m;
}

ut_mat4d ut_m4d_scale(double x, double y, double z)
{
    ut_mat4d m = ut_m4d_identity();
    m.m[0][0] = x;
    m.m[1][1] = y;
    m.m[2][2] = z;
    return m;
}

/* Exact values at multiples of 90 degrees so that axis rotations stay exact. */
static void sincos_deg(double deg, double *s, double *c)
{
    double r = fmod(deg, 360.0);
    if (r < 0)
        r += 360.0;
    if (r == 0) { *s = 0; *c = 1; return; }
    if (r == 90) { *s = 1; *c = 0; return; }
    if (r == 180) { *s = 0; *c = -1; return; }
    if (r == 270) { *s = -1; *c = 0; return; }
    *s = sin(r * UT_PI / 180.0);
    *c = cos(r * UT_PI / 180.0);
}

ut_mat4d ut_m4d_rotate_x(double deg) { return ut_m4d_rotate_axis(ut_v3d(1, 0, 0), deg); }
ut_mat4d ut_m4d_rotate_y(double deg) { return ut_m4d_rotate_axis(ut_v3d(0, 1, 0), deg); }
ut_mat4d ut_m4d_rotate_z(double deg) { return ut_m4d_rotate_axis(ut_v3d(0, 0, 1), deg); }

/* Rodrigues: R = c I + s [a]x + (1 - c) a a^T, a unit. */
ut_mat4d ut_m4d_rotate_axis(ut_vec3d axis, double deg)
{
    ut_mat4d m = ut_m4d_identity();
    ut_vec3d a = ut_v3d_normalize(axis);
    double s, c, t;
    if (a.x == 0 && a.y == 0 && a.z == 0)
        return m;
    sincos_deg(deg, &s, &c);
    t = 1 - c;
    m.m[0][0] = c + t * a.x * a.x;
    m.m[0][1] = t * a.x * a.y - s * a.z;
    m.m[0][2] = t * a.x * a.z + s * a.y;
    m.m[1][0] = t * a.x * a.y + s * a.z;
    m.m[1][1] = c + t * a.y * a.y;
    m.m[1][2] = t * a.y * a.z - s * a.x;
    m.m[2][0] = t * a.x * a.z - s * a.y;
    m.m[2][1] = t * a.y * a.z + s * a.x;
    m.m[2][2] = c + t * a.z * a.z;
    return m;
}

ut_mat4d ut_m4d_shear(double xy, double xz, double yx, double yz, double zx, double zy)
{
    ut_mat4d m = ut_m4d_identity();
    m.m[0][1] = xy;
    m.m[0][2] = xz;
    m.m[1][0] = yx;
    m.m[1][2] = yz;
    m.m[2][0] = zx;
    m.m[2][1] = zy;
    return m;
}

ut_mat4d ut_m4d_transpose(const ut_mat4d *a)
{
    ut_mat4d r;
    int i, j;
    if (!a)
        return ut_m4d_identity();
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            r.m[i][j] = a->m[j][i];
    return r;
}

bool ut_m4d_invert(const ut_mat4d *a, ut_mat4d *out)
{
    ut_mat4d id;
    const double *m;
    double inv[16], det;
    int i;
    if (!out)
        return false;
    m = &or_identity(a, &id)->m[0][0];
    inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] +
             m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
    inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] -
             m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
    inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] +
             m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
    inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] -
              m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
    inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] -
             m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
    inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] +
             m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
    inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] -
             m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
    inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] +
              m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
    inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] +
             m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
    inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] -
             m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
    inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] +
              m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
    inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] -
              m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
    inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] -
             m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
    inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] +
             m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
    inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] -
              m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
    inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] +
              m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
    det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
    if (det == 0 || !isfinite(det))
        return false;
    for (i = 0; i < 16; i++)
        (&out->m[0][0])[i] = inv[i] / det;
    return true;
}

bool ut_m4d_normal_matrix(const ut_mat4d *a, ut_mat4d *out)
{
    ut_mat4d l, inv;
    int i;
    if (!out)
        return false;
    l = *or_identity(a, &inv);
    for (i = 0; i < 3; i++)
        l.m[i][3] = l.m[3][i] = 0;
    l.m[3][3] = 1;
    if (!ut_m4d_invert(&l, &inv))
        return false;
    *out = ut_m4d_transpose(&inv);
    return true;
}

ut_vec4d ut_m4d_apply4(const ut_mat4d *a, ut_vec4d p)
{
    ut_vec4d r;
    if (!a)
        return p;
    r.x = a->m[0][0] * p.x + a->m[0][1] * p.y + a->m[0][2] * p.z + a->m[0][3] * p.w;
    r.y = a->m[1][0] * p.x + a->m[1][1] * p.y + a->m[1][2] * p.z + a->m[1][3] * p.w;
    r.z = a->m[2][0] * p.x + a->m[2][1] * p.y + a->m[2][2] * p.z + a->m[2][3] * p.w;
    r.w = a->m[3][0] * p.x + a->m[3][1] * p.y + a->m[3][2] * p.z + a->m[3][3] * p.w;
    return r;
}

ut_vec3d ut_m4d_apply_point(const ut_mat4d *a, ut_vec3d p)
{
    return a ? ut__m4_point(a, p) : p;
}
ut_vec3d ut_m4d_apply_vector(const ut_mat4d *a, ut_vec3d v)
{
    return a ? ut__m4_vector(a, v) : v;
}

bool ut_m4d_look_at(ut_vec3d from, ut_vec3d at, ut_vec3d up, ut_mat4d *out)
{
    ut_vec3d f = ut_v3d_normalize(ut_v3d_sub(at, from));
    ut_vec3d s = ut_v3d_normalize(ut_v3d_cross(f, up));
    ut_vec3d u;
    ut_mat4d m = ut_m4d_identity();
    if (!out || ut_v3d_length(f) == 0 || ut_v3d_length(s) == 0)
        return false;
    u = ut_v3d_cross(s, f);
    m.m[0][0] = s.x; m.m[0][1] = s.y; m.m[0][2] = s.z;
    m.m[1][0] = u.x; m.m[1][1] = u.y; m.m[1][2] = u.z;
    m.m[2][0] = -f.x; m.m[2][1] = -f.y; m.m[2][2] = -f.z;
    m.m[0][3] = -ut_v3d_dot(s, from);
    m.m[1][3] = -ut_v3d_dot(u, from);
    m.m[2][3] = ut_v3d_dot(f, from);
    *out = m;
    return true;
}

ut_mat4d ut_m4d_perspective(double fovy_deg, double aspect, double n, double f)
{
    ut_mat4d m;
    double t = 1.0 / tan(fovy_deg * UT_PI / 360.0);
    memset(&m, 0, sizeof m);
    m.m[0][0] = t / aspect;
    m.m[1][1] = t;
    m.m[2][2] = (f + n) / (n - f);
    m.m[2][3] = 2 * f * n / (n - f);
    m.m[3][2] = -1;
    return m;
}

ut_mat4d ut_m4d_ortho(double h, double aspect, double n, double f)
{
    ut_mat4d m = ut_m4d_identity();
    m.m[0][0] = 2.0 / (h * aspect);
    m.m[1][1] = 2.0 / h;
    m.m[2][2] = -2.0 / (f - n);
    m.m[2][3] = -(f + n) / (f - n);
    return m;
}

ut_mat4f ut_m4f_from_d(const ut_mat4d *a)
{
    ut_mat4d id;
    ut_mat4f r;
    int i, j;
    a = or_identity(a, &id);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            r.m[i][j] = (float)a->m[i][j];
    return r;
}
