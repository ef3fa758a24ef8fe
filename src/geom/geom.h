/* src/geom/geom.h: internal geometry: homogeneous clipping, tessellation of primitives and
 * patches for the rasterizer.  Never installed. */
#ifndef UT_SRC_GEOM_H
#define UT_SRC_GEOM_H
#include "../scene/scene_impl.h"

#define UT__CLIP_ATTRS 8              /* attributes carried through clipping */
#define UT__CLIP_MAX   (3 + 6)        /* a triangle clipped by 6 planes has at most 9 corners */

/* A clip-space vertex: position (x, y, z, w) before the divide, and attributes that are
 * interpolated linearly in clip space (which is perspective-correct after the divide). */
typedef struct ut__cvert {
    float pos[4];
    float attr[UT__CLIP_ATTRS];
} ut__cvert;

/* Clip a convex polygon (n <= 3 in practice) against the six planes -w <= x, y, z <= w
 * (Sutherland-Hodgman).  out must hold UT__CLIP_MAX vertices; returns the count (0 when
 * nothing is left, else >= 3).  Each crossing point is computed from the inside corner
 * towards the outside one, so an edge shared by two triangles is cut at the same point in
 * both.  Triangles behind the eye (w <= 0) are removed by the near plane z >= -w, since
 * -w <= z <= w implies w >= 0.  n_attr attributes are interpolated. */
int ut__clip_polygon(const ut__cvert *in, int n, int n_attr, ut__cvert *out);
/* Clip the segment a-b against the same six planes (Liang-Barsky in clip space); false when
 * nothing is left, else out[0..1] are the ends of the visible part. */
bool ut__clip_line(const ut__cvert *a, const ut__cvert *b, int n_attr, ut__cvert out[2]);
/* Outcode bits of one vertex (bit i set: outside plane i). */
unsigned ut__clip_outcode(const float pos[4]);

/* A triangle soup in object space, with optional per-corner normals. */
typedef struct ut__tess {
    ut_context *ctx;
    ut_vec3f *pos;        /* 3 per triangle */
    ut_vec3f *nrm;        /* 3 per triangle, or NULL */
    size_t n_tris, cap;
} ut__tess;
void      ut__tess_free(ut__tess *t);
/* Uniform n x n tessellation of every Bezier patch (any degree 1..7) of ps; normals from
 * dQ/du x dQ/dv, with the limit normal where an edge collapses to a point. */
ut_status ut__tess_patches(ut_context *ctx, const ut__patch_set *ps, int n, ut__tess *out);
/* Sphere as a latitude/longitude mesh of `segments` around and segments/2 up. */
ut_status ut__tess_sphere(ut_context *ctx, ut_vec3d c, double r, int segments, ut__tess *out);
/* NFF cone/cylinder side (no caps, as NFF defines it). */
ut_status ut__tess_cone(ut_context *ctx, ut_vec3d base, double rb, ut_vec3d apex, double ra,
                        int segments, ut__tess *out);
#endif
