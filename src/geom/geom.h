/* src/geom/geom.h: internal geometry: homogeneous clipping, tessellation of primitives and
 * patches for the rasterizer.  Never installed. */
#ifndef UT_SRC_GEOM_H
#define UT_SRC_GEOM_H
#include "../scene/scene_impl.h"
#include "utah/geom.h"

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
    ut_vec3d origin;      /* pos is relative to it (a sphere's centre or a cone's base when
                             they lie farther out than 1024 times their size, else 0) */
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

/* Spheres and cones (and the surfaces of modelling statements) as the rasterizer tessellates
 * them, `segments` around; meshes and patches give an empty soup. */
ut_status ut__tess_object(ut_context *ctx, const ut__object *o, int segments, ut__tess *out);

/* ---- curves (curve.c; docs/rendering.md "Curves and surfaces") ---- */
#define UT__CURVE_MAX_DEPTH  24         /* flattening: at most 2^24 pieces per curve */
#define UT__BSPLINE_MAX_DEG  15
#define UT__BSPLINE_MAX_CTRL 4096
/* Cubic Bezier Q(t), t in [0, 1]: Bernstein form, the matrix form T M_B G_B (Horner on the
 * monomial coefficients), and Q'(t). */
ut_vec3d  ut__bez3_bernstein(const ut_vec3d p[4], double t);
ut_vec3d  ut__bez3_matrix(const ut_vec3d p[4], double t);
ut_vec3d  ut__bez3_deriv(const ut_vec3d p[4], double t);
/* de Casteljau at t = 1/2 (shift-and-add): l and r are the halves (p may alias neither). */
void      ut__bez3_split(const ut_vec3d p[4], ut_vec3d l[4], ut_vec3d r[4]);
/* The same in exact integers: l and r come out times 8 (3 more fraction bits); |p| < 2^59. */
void      ut__bez3_split_q(const int64_t p[4], int64_t l[4], int64_t r[4]);
/* Polyline within tol of the curve (control-hull flatness test, subdivision at 1/2, depth
 * <= UT__CURVE_MAX_DEPTH; tol below 1e-12 of the extent is raised to it).  *pts (n points,
 * the first p0, the last p3) is allocated on ctx; free with ut__free. */
ut_status ut__bez3_flatten(ut_context *ctx, const ut_vec3d p[4], double tol, ut_vec3d **pts,
                           size_t *n);
/* B-spline of degree deg with n_ctrl control points over n_ctrl + deg + 1 non-decreasing knots
 * (deg <= UT__BSPLINE_MAX_DEG, n_ctrl <= UT__BSPLINE_MAX_CTRL, a non-empty domain
 * [knots[deg], knots[n_ctrl]]). */
bool      ut__bspline_valid(int deg, const double *knots, size_t n_knots, size_t n_ctrl);
/* The n_ctrl basis values N_{i,deg}(t) by Cox-de Boor (0/0 = 0; the domain closed at its
 * right end, so t = knots[n_ctrl] gives the last point). */
void      ut__bspline_basis(int deg, const double *knots, size_t n_ctrl, double t, double *n);
ut_vec3d  ut__bspline_eval(int deg, const double *knots, size_t n_ctrl, const ut_vec3d *ctrl,
                           double t);
/* Uniform cubic B-spline segment T M_S G_S, t in [0, 1]. */
ut_vec3d  ut__bs3_matrix(const ut_vec3d p[4], double t);
/* Conversions to the Bezier points of the same cubic: q = M_B^-1 M_S p (a uniform B-spline
 * segment) and p = M_B^-1 M_I q (the cubic through q0..q3 at t = 0, 1/3, 2/3, 1). */
void      ut__bs3_to_bezier(const ut_vec3d p[4], ut_vec3d q[4]);
void      ut__interp3_to_bezier(const ut_vec3d q[4], ut_vec3d p[4]);
/* Boehm knot insertion of t in [knots[deg], knots[n_ctrl]): knots_out gets n_knots + 1
 * knots and ctrl_out n_ctrl + 1 points describing the same curve.  false if t is outside. */
bool      ut__bspline_insert(int deg, const double *knots, size_t n_ctrl, const ut_vec3d *ctrl,
                             double t, double *knots_out, ut_vec3d *ctrl_out);

/* ---- patches (patch.c) ---- */
#define UT__PATCH_MAX_N 1024            /* segments per patch side, adaptive or uniform */
/* A Bezier patch of degree du x dv (1..7), control points row-major cp[i * (dv+1) + j]:
 * Q(u, v) = sum B_i(u) B_j(v) P_ij.  Evaluation with dQ/du, dQ/dv (any of them may be NULL). */
void      ut__patch_eval(const ut_vec3d *cp, int du, int dv, double u, double v, ut_vec3d *p,
                         ut_vec3d *pu, ut_vec3d *pv);
/* Bicubic matrix form S M G M^T T^T with S = [u^3 u^2 u 1], T = [v^3 v^2 v 1] and G the
 * 4 x 4 control net; M = M_B (bspline false) or M_S (a uniform bicubic B-spline patch). */
ut_vec3d  ut__patch_eval_matrix(const ut_vec3d g[16], bool bspline, double u, double v);
/* The 16 Bezier points of a uniform bicubic B-spline patch: M_B^-1 M_S G M_S^T M_B^-T. */
void      ut__bspatch_to_bezier(const ut_vec3d g[16], ut_vec3d out[16]);
/* Unit normal dQ/du x dQ/dv at (u, v); where that vanishes (a collapsed edge or corner) the
 * limit normal from the second derivatives; never NaN, never zero. */
ut_vec3d  ut__patch_normal(const ut_vec3d *cp, int du, int dv, double u, double v);

/* An indexed tessellation of a patch set: per vertex the position, normal, the patch it came
 * from and its (u, v) there (for measuring the error); 3 indices per triangle. */
typedef struct ut__pmesh {
    ut_context *ctx;
    ut_vec3f *pos, *nrm;
    ut_vec2d *uv;
    uint32_t *patch;
    size_t    n_v, cap_v;
    uint32_t *tri;
    size_t    n_t, cap_t;
    double    tol;           /* the tolerance used (after clamping), 0 for uniform */
    bool      clamped;       /* the requested tolerance was below float resolution */
} ut__pmesh;
void      ut__pmesh_free(ut__pmesh *m);
/* Tessellate: uniform n x n per patch when n > 0, else adaptive to tol (object units).
 * Crack-free: every patch side is cut by a rule that depends only on that side's control
 * points (in a canonical direction), so two patches sharing a boundary curve share its
 * vertices bit for bit.  flip reverses the orientation (normals dQ/dv x dQ/du). */
ut_status ut__pmesh_build(ut_context *ctx, const ut__patch_set *ps, int n, double tol, bool flip,
                          ut__pmesh *out);
/* As a triangle soup for the rasterizer. */
ut_status ut__pmesh_soup(const ut__pmesh *m, ut__tess *out);
/* Error against the exact surface, sampled at `per_tri` barycentric points of every triangle
 * (a regular pattern plus points next to each vertex): positional distance |Q(u,v) - L(u,v)|
 * (L the linear interpolant) and the angle between the interpolated vertex normal and the
 * exact one. */
typedef struct ut__tess_err {
    double max_dist, rms_dist, max_angle_deg;
    size_t samples;
} ut__tess_err;
void      ut__pmesh_error(const ut__patch_set *ps, const ut__pmesh *m, bool flip,
                          ut__tess_err *e);
/* The tolerance (object units) that is a tenth of a pixel at the object's nearest point:
 * the camera's distance to the object's world bounds, the pixel size there (perspective:
 * 2 d tan(fov/2) / height; ortho: ortho_height / height), divided by the largest stretch of
 * the object transform.  Used when neither --tess nor --tol is given. */
double    ut__tess_screen_tol(const ut__object *o, const ut_camera *cam, int height);
/* Adaptive tessellation to tol as a soup (the rasterizer's hook). */
ut_status ut__tess_patches_tol(ut_context *ctx, const ut__patch_set *ps, double tol,
                               ut__tess *out);
/* ---- modelling (model.c; docs/formats.md ".utah curve and surface statements") ---- */
/* Revolve the profile (r, y) points about the y axis in seg steps (3..4096): position
 * (r cos t, y, -r sin t).  Normals per profile segment (faceted along the profile, smooth
 * around), or averaged at shared profile points when smooth.  Points with r = 0 close the
 * surface with a fan.  A profile with no segment of non-zero length off the axis sweeps no
 * surface: UT_ERR_RANGE ("expected a profile ..., found ..."). */
ut_status ut__model_revolve(ut_context *ctx, const ut_vec2d *prof, size_t n, int seg,
                            bool smooth, ut_mesh **out);
/* Extrude loops[0] (the outer polygon, in the (x, z) plane) minus the holes loops[1..] from
 * y = 0 to y = h: walls with flat normals and two caps (holes bridged in, ear-clipped).  A
 * loop of zero area, or a hole with a point outside the outline, is UT_ERR_RANGE. */
ut_status ut__model_extrude(ut_context *ctx, const ut_vec2d *const *loops, const size_t *n,
                            size_t n_loops, double h, ut_mesh **out);
/* f and grad f of the quadric q = (a b c d e f g h j k). */
double    ut__quadric_f(const double q[10], ut_vec3d p);
ut_vec3d  ut__quadric_grad(const double q[10], ut_vec3d p);
/* f = 0 inside [lo, hi] by marching tetrahedra on a grid of cubes (cells along the longest
 * side, 1..512), vertices at the exact roots along the edges, gradient normals.  No
 * crossing of f = 0 on the grid (an empty mesh) is UT_ERR_RANGE. */
ut_status ut__model_quadric(ut_context *ctx, const double q[10], ut_vec3d lo, ut_vec3d hi,
                            int cells, ut_mesh **out);
/* A curve object as a polyline within tol (object units): a Bezier chain by flattening
 * each cubic (other degrees by sampling), a B-spline by recursive bisection of each knot
 * span until the mid point is within tol of the chord (at least 8 pieces a span).  *pts is
 * allocated on ctx. */
ut_status ut__curve_polyline(ut_context *ctx, const ut__curve *c, double tol, ut_vec3d **pts,
                             size_t *n);
/* Appel's hidden lines (hidden.c; docs/rendering.md, "Hidden lines").  The input is in
 * screen space: v holds x, y in px (y down, the image 0..width x 0..height) and a depth z
 * that is affine over each face and smaller nearer (NDC z); tri the occluding faces
 * (corners index v; faces of zero screen area occlude nothing); edge the lines to draw
 * (ends index v).  Faces that share a corner index are joined there: a corner shared by
 * index is what lets an edge leave a face without being hidden by it.  Unless
 * no_intersections, every segment where two faces cross (and share no corner) is a further
 * line, number n_edge + k, lying on isect[k].face. */
typedef struct ut__hl_in {
    const double   (*v)[3];
    size_t           n_v;
    const uint32_t (*tri)[3];
    size_t           n_tri;
    const uint32_t (*edge)[2];
    size_t           n_edge;
    double           width, height;
    bool             no_intersections;
} ut__hl_in;
/* A visible piece of line src: ends p (x, y, z) at parameters t along it. */
typedef struct ut__hl_seg {
    double   p[2][3];
    double   t[2];
    uint32_t src;
} ut__hl_seg;
typedef struct ut__hl_isect {
    double   p[2][3];
    uint32_t face[2];
} ut__hl_isect;
typedef struct ut__hl_out {
    ut__hl_seg   *seg;             /* in line order, each line's pieces by t */
    size_t        n, cap;
    ut__hl_isect *isect;           /* the intersection lines */
    size_t        n_isect, cap_isect;
    size_t        contour_edges;   /* face edges of nonzero weight (silhouettes, borders) */
    size_t        direct_counts;   /* QI counted at a point */
    size_t        recounts;        /* lines whose carried QI failed the check */
} ut__hl_out;
/* The visible pieces (QI 0) of in's lines into *out (zeroed first; on failure freed). */
ut_status ut__hidden_lines(ut_context *ctx, const ut__hl_in *in, ut__hl_out *out);
void      ut__hl_out_free(ut_context *ctx, ut__hl_out *out);
#endif
