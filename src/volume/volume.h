/* src/volume/volume.h: the volume ray caster (docs/volume.md): eye rays as the ray tracer's
 * camera (src/ray), each volume's box in index space, samples every step voxels (of the
 * finest spacing) at the midpoints of the steps, nearest / trilinear / cubic B-spline
 * reconstruction, the transfer function, composite (front to back, opacity corrected for
 * the step, early termination at 0.99), MIP, MinIP, average and isosurfaces (first crossing,
 * bisection), gradient normals by central differences lit by the scene's lights, and
 * empty-space skipping by min/max blocks that leaves the image as it was.  Every pixel
 * depends on its own ray only: the image is the same for any thread count.
 * Never installed. */
#ifndef UT_SRC_VOLUME_H
#define UT_SRC_VOLUME_H
#include "../scene/scene_impl.h"
#include "../ray/ray.h"
#include "vcast.h"

#define UT__VOL_BLOCK 8          /* cells along each side of a min/max block */
#define UT__VOL_OPAQUE 0.99      /* composite stops at this accumulated opacity */
#define UT__VOL_REF_STEP 0.0625  /* --path ref: at most 1/16 voxel a step */

typedef struct ut__vol_desc {
    int              width, height, threads;
    ut_view          view;
    ut_volume_method method;
    ut_volume_interp interp;
    double           step;          /* voxels of the finest spacing */
    bool             has_iso, no_skip, ref, alpha;
    bool             sobel;         /* Sobel gradients (else central differences) */
    bool             gradient_opacity;   /* composite: opacity times |gradient| / (range / 8) */
    double           iso;
    int              cl_device;     /* --engine cl: device N + 1 (0: the context's) */
    ut_progress      progress;
} ut__vol_desc;

/* What the caster keeps per volume: its finest world spacing, material and min/max blocks
 * (per block of UT__VOL_BLOCK^3 cells: no sample inside can contribute). */
typedef struct ut__vol_prep {
    const ut__volume *v;
    double            d0;
    ut_material       m;
    int               nb[3];
    unsigned char    *empty;
} ut__vol_prep;
/* vp[i] for each of sc's volumes (vp zeroed, sc->n_volumes long): spacing, material and the
 * blocks for d's method and isovalue (the middle of each volume's range without one); the
 * blocks and bytes into stats.  Free with ut__vol_prep_free (also after a failure). */
ut_status ut__vol_prepare(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                          ut__vol_prep *vp, ut_volume_stats *stats);
void      ut__vol_prep_free(ut_context *ctx, ut__vol_prep *vp, size_t n);   /* and vp itself */

/* Reconstruct v at index-space point (x, y, z) with filter f (clamped at the border). */
double    ut__vol_sample(const ut__volume *v, ut_volume_interp f, double x, double y, double z);
/* The transfer function of sc at scalar s (rgba; the default ramp over v's range when sc
 * has no points). */
void      ut__vol_transfer(const ut_scene *sc, const ut__volume *v, double s, double rgba[4]);

/* The world-space gradient of v's reconstruction at index point x (central differences of
 * one voxel, or the 3D Sobel operator, through the transpose of the world-to-index
 * matrix). */
ut_vec3d  ut__vol_gradient(const ut__volume *v, ut_volume_interp f, const double x[3],
                           bool sobel);
/* Colour c lit at world point p with gradient g seen from eye, with material m and the
 * view's lights: c (ka Ia + kd sum |N.L|) + ks sum |N.H|^shine, N = -g / |g| (two-sided);
 * a zero gradient leaves c unlit. */
void      ut__vol_light(const ut__rview *rv, const ut_material *m, ut_vec3d p, ut_vec3d g,
                        ut_vec3d eye, double c[3]);
/* Splatting (splat.c): sc's volumes back to front into img through the view rv. */
ut_status ut__volume_splat(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                           const ut__rview *rv, ut_image *img, ut_volume_stats *stats);

/* A union-find over small arrays (a cell's corners): p[a] == a at a root; join keeps the
 * smaller root, so the roots do not depend on the order of the joins. */
static inline int ut__uf_root(const int *p, int a)
{
    while (p[a] != a)
        a = p[a];
    return a;
}
static inline void ut__uf_join(int *p, int a, int b)
{
    a = ut__uf_root(p, a);
    b = ut__uf_root(p, b);
    p[a > b ? a : b] = a < b ? a : b;
}
/* The corners of a cell (values f minus the isovalue, corner c = x + 2y + 4z) that the
 * trilinear interpolant joins inside the cell, for the set above the isovalue (above) or
 * the one below (a value at the isovalue counts as below): comp[c] is the same number for
 * corners of one component of that set, -1 for corners outside it (mc_interior.c). */
void      ut__mc_interior(const double f[8], bool above, signed char comp[8]);
/* Marching cubes (mcubes.c): a chunk of slabs [k0, k1), its counts, arrays and the
 * local vertex ids of the x and y grid edges on its bottom (k0) and top (k1) layers, by
 * which chunks are welded (mc_weld.c). */
typedef struct ut__mc_chunk {
    int       k0, k1;
    size_t    n_v, n_t;
    ut_vec3f *pos, *nrm;
    uint32_t *tri;
    int32_t  *bot[2], *top[2];
} ut__mc_chunk;
/* The n chunks welded in order into one mesh (layer: the slots of a layer). */
ut_status ut__mc_weld(ut_context *ctx, ut__mc_chunk *ch, size_t n, size_t layer,
                      ut_mesh **out);
/* ut_scene_isosurface_opts; reference: every cell through the general per-cell path (no
 * one-loop case table), the yardstick of the fast path's tests and bench row (mcubes.c). */
ut_status ut__isosurface(ut_context *ctx, const ut_scene *sc, size_t volume, double iso,
                         const ut_isosurface_opts *opts, bool reference, ut_mesh **out);
/* Draw sc's volumes into img (RGBA8 or RGBAF32 of d's size). */
ut_status ut__volume_render(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                            ut_image *img, ut_volume_stats *stats, ut__report *rep);
#endif
