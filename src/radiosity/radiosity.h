/* src/radiosity/radiosity.h: the radiosity solver's internals (docs/radiosity.md): elements
 * (mesh.c), form factors (ff.c, hemicube.c), solvers (solve.c), the solution object
 * (radiosity.c).  All geometry in double, world space.  Never installed. */
#ifndef UT_SRC_RADIOSITY_H
#define UT_SRC_RADIOSITY_H
#include "utah/radiosity.h"
#include "../core/core.h"
#include "../ray/ray.h"

#define UT__RAD_PI 3.14159265358979323846

/* The radiance scale B / pi of a Lambertian surface of radiosity b, as the display and the
 * written solutions give it. */
static inline ut_vec3f ut__rad_radiance(ut_vec3f b, double scale)
{
    ut_vec3f r;
    r.x = (float)(b.x * (scale / UT__RAD_PI));
    r.y = (float)(b.y * (scale / UT__RAD_PI));
    r.z = (float)(b.z * (scale / UT__RAD_PI));
    return r;
}

/* An element: a planar convex polygon of 3 or 4 corners (indices into the vertices). */
typedef struct ut__rel {
    uint32_t v[4];
    int      nv;
    uint32_t patch;
    int      level;               /* adaptive splits above it */
    uint32_t sp;                  /* substructuring: its patch (an index of rad->pat) */
    bool     buried;              /* sees under 5 % of the unoccluded form factors (ray) */
    double   area;
    ut_vec3d n, c;                /* unit normal (front: counter-clockwise), centroid */
    double   rho[3], e[3], b[3];
} ut__rel;

/* A vertex, welded by exact position among elements of one surface (same material, normals
 * within 1e-6): a corner shared across a crease is two vertices. */
typedef struct ut__rvtx {
    ut_vec3d p, n;
    int      material;
} ut__rvtx;

struct ut_radiosity {
    ut_context *ctx;
    ut__rvtx   *vtx;  size_t n_vtx, cap_vtx;
    uint32_t   *hash; size_t hash_cap;        /* open addressing: vertex + 1, 0 empty */
    ut__rel    *el;   size_t n_el, cap_el;
    size_t      n_patches;
    ut__rel    *pat;  size_t n_pat;           /* substructuring: the patches over el */
    bool        cut_outlines;                 /* grid lines on parallel outlines in front */
    ut_vec3f   *vrgb;                         /* per vertex, after the solve */
    size_t      t_vertices;
    size_t      skipped_objects;              /* objects that are not meshes */
    double      diag;                         /* scene box diagonal */
    ut__rt      rt;                           /* occluders for the ray method */
    bool        has_rt;
};

/* ---- mesh.c ---- */
/* Patches from sc's mesh objects (consecutive coplanar triangle pairs that form a convex
 * quad become one quad patch), each subdivided uniformly to edges <= max_edge.  Checks the
 * materials (rho < 1). */
ut_status ut__rad_mesh(ut_radiosity *rad, const ut_scene *sc, double max_edge);
/* Split every element flagged in split[] into four (midpoints shared with neighbours of the
 * same level); radiosities are copied to the children. */
ut_status ut__rad_split(ut_radiosity *rad, const bool *split);
/* Flag in split[] the elements whose radiosity differs from one of their vertices' by more
 * than adapt times the largest reflected radiosity max (B - E); the count flagged. */
size_t    ut__rad_mark_splits(const ut_radiosity *rad, double adapt, bool *split);
/* Vertex radiosities (area-weighted), T-vertices from their edges, into rad->vrgb. */
ut_status ut__rad_vertices(ut_radiosity *rad);

/* ---- ff.c: one row F_i* of the form factors, for element i ---- */
typedef struct ut__ffctx {
    const ut_radiosity *rad;
    ut_ff_method method;
    int          res, samples, threads;
    /* hemicube / plane: the delta form factors (top: res x res; side: res x res/2) */
    double      *dtop, *dside;
    double       plane_half;                  /* the plane's half width (distance 1) */
    struct ut__ffscratch *scratch;            /* hemicube / plane: the rows' buffers */
} ut__ffctx;
ut_status ut__ff_init(ut_context *ctx, ut__ffctx *f, const ut_radiosity *rad, ut_ff_method m,
                      int res, int samples, int threads);
void      ut__ff_free(ut_context *ctx, ut__ffctx *f);
void      ut__ff_cube_scratch_free(ut_context *ctx, ut__ffctx *f);   /* hemicube.c */
/* row[j] = F_ij for every j (row[i] = 0).  Analytic and ray rows may run on workers; hemicube
 * and plane rows allocate (the rasterizer's scratch) and run on the calling thread. */
ut_status ut__ff_row(ut_context *ctx, const ut__ffctx *f, size_t i, double *row);
bool      ut__ff_parallel(const ut__ffctx *f);
/* gain[j] = the fraction of element i's outgoing power that reaches j: F_ji A_j / A_i from
 * j's side for the point methods, F_ij from the hemicube or plane at i. */
ut_status ut__ff_shot(ut_context *ctx, const ut__ffctx *f, size_t i, double *gain);
/* Analytic and ray rows without allocation (workers). */
void      ut__ff_row_point(const ut__ffctx *f, size_t i, double *row, int worker);
/* F from ei's centroid to polygon ej (0 when ei lies behind ej's front), i and j seeding the
 * ray method's samples; *unoccluded gets the analytic value before visibility. */
double    ut__ff_pair(const ut__ffctx *f, const ut__rel *ei, size_t i, const ut__rel *ej,
                      size_t j, int worker, double *unoccluded);
/* hemicube.c */
ut_status ut__ff_cube_tables(ut_context *ctx, ut__ffctx *f);
ut_status ut__ff_row_cube(ut_context *ctx, const ut__ffctx *f, size_t i, double *row);

/* ---- solve.c ---- */
typedef struct ut__solve_in {
    ut_rad_solver solver;
    double        tol;
    int           max_iter;
    const ut__ffctx *ff;
} ut__solve_in;
ut_status ut__rad_solve(ut_context *ctx, ut_radiosity *rad, const ut__solve_in *in,
                        ut_radiosity_stats *st);
/* The dense solve of rad's elements with the n_el x n_el matrix F (row-major) as in->solver
 * says (not progressive), with the reciprocity, row-sum, residual and energy figures. */
ut_status ut__rad_solve_matrix(ut_context *ctx, ut_radiosity *rad, const double *F,
                               const ut__solve_in *in, ut_radiosity_stats *s);
/* ---- substruct.c: patches over elements (Cohen, Greenberg, Immel & Brock 1986) ---- */
/* Solve with rad->el as the patches: each cut uniformly into elements of edges <= max_edge,
 * element-to-patch form factors, the patch system, the elements gathered from it; then the
 * adaptive passes o asks for, each gathering only the new elements' rows. */
ut_status ut__rad_substruct(ut_context *ctx, ut_radiosity *rad, const ut_radiosity_opts *o,
                            ut_radiosity_stats *s);
/* Dense solve of (I - rho F) B = E for the three channels (LU, partial pivoting, double);
 * F is n x n row-major.  Used as the direct solver and by the tests. */
ut_status ut__rad_direct(ut_context *ctx, size_t n, const double *F, const double (*rho)[3],
                         const double (*e)[3], double (*b)[3]);

/* ---- twopass.c: the radiosity radiance at a point of a solved surface ---- */
/* The element mesh as a traceable scene (one triangle per fan triangle of each element, in
 * element order) and which objects of the scene were solved. */
typedef struct ut__rad_term {
    const ut_radiosity *rad;
    ut__rt      rt;                   /* the element triangles */
    uint32_t   *tri_v;                /* 3 vertex indices per element triangle */
    bool       *solved;               /* per object of the solved scene: a mesh */
    size_t      n_obj;
    double      scale;                /* radiance = scale * B / pi */
    double      eps;                  /* the lookup window along the normal, world units */
} ut__rad_term;
/* t for rad, the solution of sc, drawn at scale times B / pi (finite, >= 0). */
ut_status ut__rad_term_init(ut_context *ctx, ut__rad_term *t, const ut_radiosity *rad,
                            const ut_scene *sc, double scale);
void      ut__rad_term_free(ut__rad_term *t);
/* ut__ray_desc.diffuse: the radiance at p (unit geometric normal ng, in a point inside the
 * hit triangle) on object obj, interpolated barycentrically from the vertex radiosities of
 * the element found along the normal within +-eps; false for an object not solved, or a
 * point with no element there. */
bool      ut__rad_term_at(const void *user, uint32_t obj, ut_vec3d p, ut_vec3d ng, ut_vec3d in,
                          double rgb[3]);
#endif
