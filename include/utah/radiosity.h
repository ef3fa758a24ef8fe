/* utah/radiosity.h: the view-independent diffuse global illumination of a scene's meshes
 * (docs/radiosity.md): meshing into patches and elements, form factors by hemicube, single
 * plane, analytic contour integral or ray-cast visibility, and the solvers of
 * (I - rho F) B = E.  Radiosity B and exitance E are linear RGB in the units of the
 * materials' emit (relative W/m^2); rho = kd * color per channel. */
#ifndef UTAH_RADIOSITY_H
#define UTAH_RADIOSITY_H
#include "core.h"
#include "scene.h"
#include "image.h"
#ifdef __cplusplus
extern "C" {
#endif

typedef enum ut_ff_method {
    UT_FF_DEFAULT = 0,       /* ray */
    UT_FF_HEMICUBE,          /* five N x N item-buffer faces drawn by utah's rasterizer */
    UT_FF_PLANE,             /* one N x N plane over the element (Sillion & Puech 1989) */
    UT_FF_ANALYTIC,          /* point-to-polygon contour integral, no occlusion */
    UT_FF_RAY                /* the analytic value times the cos-weighted visible fraction
                                of `samples` rays through the BVH (Wallace et al. 1989) */
} ut_ff_method;

typedef enum ut_rad_solver {
    UT_RAD_SOLVER_DEFAULT = 0,   /* gauss-seidel */
    UT_RAD_SOLVER_JACOBI,
    UT_RAD_SOLVER_GAUSS_SEIDEL,
    UT_RAD_SOLVER_PROGRESSIVE,   /* Cohen et al. 1988: shooting, one row of F per shot */
    UT_RAD_SOLVER_DIRECT         /* LU with partial pivoting in double: the exact reference */
} ut_rad_solver;

typedef struct ut_radiosity_opts {   /* every field: 0 = the documented default */
    ut_ff_method  form_factors;
    ut_rad_solver solver;
    double max_edge;          /* element edge limit, world units; 0 -> scene diagonal / 8 */
    double tolerance;         /* iterative: relative residual; progressive: unshot power
                                 fraction; 0 -> 1e-4 */
    int    max_iterations;    /* iterations or shots; 0 -> 100000 */
    int    resolution;        /* hemicube / plane: N (2..4096, even); 0 -> 64 */
    int    samples;           /* ray: visibility rays per element pair (1..4096); 0 -> 16 */
    double adapt;             /* adaptive subdivision: split an element whose radiosity
                                 differs from a corner's by more than adapt times the largest
                                 reflected radiosity B - E; 0: off */
    int    adapt_levels;      /* adaptive passes (1..8); 0 -> 2 */
    int    threads;           /* 0: the context's */
    double patch_edge;        /* substructuring (Cohen et al. 1986): patches cut to edges
                                 <= patch_edge, each split 1 -> 4 until its elements' edges
                                 are <= max_edge; element-to-patch form factors, the patch
                                 system solved, the elements gathered from it (analytic and
                                 ray, not progressive); 0: off, every element a patch */
} ut_radiosity_opts;

typedef struct ut_radiosity_stats {
    size_t patches, elements, vertices;
    size_t t_vertices;        /* vertices on another element's edge, set from that edge */
    size_t split;             /* elements split by adaptive subdivision */
    double ff_ms, solve_ms;   /* form-factor time (all rows, also inside progressive) */
    int    iterations;        /* sweeps, or shots for progressive */
    double residual;          /* max over elements and channels |B - E - rho F B| / max B */
    bool   converged;         /* the tolerance was met (direct: always) */
    double reciprocity;       /* max |A_i F_ij - A_j F_ji| / max(A_i F_ij, A_j F_ji) over
                                 pairs where either is above 1e-9 (not for progressive) */
    double row_min, row_max;  /* least and largest sum_j F_ij (not for progressive) */
    /* power, summed over the three channels: emitted sum E A; absorbed sum (1 - rho) H A;
     * escaped sum B A - sum A_i F_ij B_j (what leaves without reaching an element);
     * emitted - absorbed - escaped is the residual's share (reported as balance) */
    double emitted, absorbed, escaped, balance;
} ut_radiosity_stats;

/* A solution: the element mesh, its radiosities and its vertex radiosities. */
typedef struct ut_radiosity ut_radiosity;

/* Solve the radiosity of sc's mesh objects (spheres, cones, patches, curves and volumes are
 * left out; a warning on the context log says so).  Surfaces are one-sided: the front is the
 * counter-clockwise side.  A material with rho >= 1 in a channel gives UT_ERR_RANGE naming
 * it; a scene without mesh triangles gives UT_ERR_RANGE.  opts and stats may be NULL. */
ut_status ut_radiosity_solve(ut_context *ctx, const ut_scene *sc, const ut_radiosity_opts *opts,
                             ut_radiosity **out, ut_radiosity_stats *stats);
void      ut_radiosity_free(ut_radiosity *rad);               /* NULL: no-op */

/* The element mesh (world space, triangles; quads split along their first diagonal) as a new
 * mesh, and a pointer to its n_positions vertex radiosities (area-weighted means of the
 * elements around each vertex, T-vertices set from the edge they lie on), valid as long as
 * rad.  vertex_rgb may be NULL. */
ut_status ut_radiosity_mesh(const ut_radiosity *rad, ut_mesh **out, const ut_vec3f **vertex_rgb);
/* Element count and element i's radiosity, area and patch; false when i is out of range. */
size_t    ut_radiosity_elements(const ut_radiosity *rad);
bool      ut_radiosity_element(const ut_radiosity *rad, size_t i, ut_vec3d *b, double *area,
                               size_t *patch);

/* A new scene to draw the solution with: the element mesh with vertex colours
 * scale * B / pi, the radiance of the Lambertian surfaces (the unlit raster mode interpolates
 * them, no lighting), and sc's camera, object view,
 * background and size.  scale: finite, >= 0. */
ut_status ut_radiosity_scene(const ut_radiosity *rad, const ut_scene *sc, double scale,
                             ut_scene **out);
/* Write the solution as a .utah scene (sc's size, background, views and one "mesh" statement
 * of the elements with their vertex radiances B / pi; docs/formats.md), or, for a path ending
 * in .ply (any case), the element mesh as binary PLY (ut_mesh_write_ply) with the radiances as
 * float vertex colours; atomically (opts: the output-file fields, as ut_mesh_write_obj_opts;
 * may be NULL).  `utah render` draws the .utah in the unlit mode without solving. */
ut_status ut_radiosity_write(const ut_radiosity *rad, const ut_scene *sc, const char *path,
                             const ut_write_opts *opts);

/* The form factor from differential area (point p, unit normal n) to the polygon q[0..k)
 * (planar, k >= 3), unoccluded: the contour integral (1 / 2 pi) sum_e gamma_e (n . u_e) of
 * the part of the polygon in front of p's plane.  The polygon's own side is not looked at. */
double    ut_ff_point_polygon(ut_vec3d p, ut_vec3d n, const ut_vec3d *q, int k);

#ifdef __cplusplus
}
#endif
#endif
