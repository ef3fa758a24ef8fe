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
/* Marching cubes (mc_chunked.c): a chunk of slabs [k0, k1), its counts, arrays and the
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
/* The mesh of these arrays (indices in range by construction), taking them over when it
 * can (ut_mesh_create says why when it cannot: the arrays are then freed); tri_n, a copy
 * of tri, becomes the normal indices (NULL: the copy is made here); mc_weld.c. */
ut_status ut__mc_mesh(ut_context *ctx, ut_vec3f *pos, ut_vec3f *nrm, uint32_t *tri,
                      uint32_t *tri_n, size_t nv, size_t nt, ut_mesh **out);

/* Marching cubes' cell machinery (mcubes.c), shared by its two drivers. */
/* A corner-sign case (bit c: corner c above) whose faces have at most 2 crossings each
 * and whose crossings chain into one loop: its loop's cell edges in the order the cell
 * walk takes them (n: 0 for the other cases, which take the walk). */
typedef struct ut__mc_case {
    signed char   n, e[12];
    signed char   next[12];   /* every case: the segments of its faces with 2 crossings, from
                                 an exit crossing's cell edge to the enter's (else -1) */
    unsigned char amb;        /* bit f: face f has 4 crossings (its segments take the decider) */
} ut__mc_case;
/* The cell edge joining corners a and b (-1: none); the one-loop cases; the corner bits of
 * a column's 4 signs at x = 0. */
typedef struct ut__mc_edges {
    signed char   of[8][8];
    ut__mc_case   cases[256];
    unsigned char spread[16];
} ut__mc_edges;
/* One run of cells: counting (pos NULL: ids and counts only) or filling arrays sized by the
 * count.  The cell's grid-edge vertex ids come from ids (flying edges: made elsewhere) or,
 * ids NULL, from the slab's edge slots (chunked: made on first use). */
typedef struct ut__mc {
    const ut__volume   *v;
    double              iso;
    ut_vec3f           *pos, *nrm;             /* NULL while counting */
    uint32_t           *tri;
    size_t              n_v, n_t;              /* the next vertex and triangle */
    const uint32_t     *ids;                   /* per cell edge, or NULL */
    int32_t            *xe[2], *ye[2], *ze;    /* vertex per grid edge of the slab, or -1 */
    const double       *lv[2];                 /* the slab's bottom and top voxels, minus iso */
    int                 row_lo, row_hi;        /* the slab's rows of cells visited (lo > hi:
                                                  none): the edge slot rows it may set */
    const ut__mc_edges *edges;
    bool                lorensen;              /* the plain table (mcubes.c's comment) */
    bool                trilinear_n;           /* trilinear normals, else voxel normals */
    bool                face_table;            /* the faces with 2 crossings from the case's
                                                  next (else from the face walk) */
} ut__mc;
/* What the cell walk learns of a cell from its values: its loops' cell edges one loop after
 * the other (loop l: e[start[l] .. start[l + 1]), n loops), which loops pass an ambiguous
 * face twice (bit l of twice) and the two loops joined by a tube (-1: none). */
typedef struct ut__mc_walk {
    unsigned char e[12], start[5], n, twice;
    signed char   tube[2];
} ut__mc_walk;
/* The edge and case tables into t (built from the face pairing; the cases' entries past n
 * are left as they were). */
void      ut__mc_tables(ut__mc_edges *t);
/* The same tables as constants (mc_table.c), the entries past n 0. */
const ut__mc_edges *ut__mc_table(void);
/* A cell of a one-loop case cs (its table entry, n > 0): its loop fanned from its first
 * vertex, the vertices made on first use (the chunked driver's slots). */
void      ut__mc_loop_cell(ut__mc *m, const ut__mc_case *cs, const double f[8], int i, int j,
                           int k, bool flip);
/* Cell (i, j, k) with values f minus iso: its face segments chained into loops, each a disc
 * or two of them a tube (mcubes.c's comment), triangles wound the other way when flip. */
void      ut__mc_cell(ut__mc *m, const double f[8], int i, int j, int k, bool flip);
/* Index-space gradient (g0, g1, g2) as v's vertex normal: through the transpose of the
 * world-to-index matrix, negated (ut__mc_world_gradient), then unit length (ut__mc_unit; a
 * zero gradient stays zero); the values come in registers, never through an array.  The
 * two halves are apart so that a batch of vertices can take the first for all of them,
 * then the second (the square roots and divisions of many vertices then overlap). */
static inline ut_vec3d ut__mc_world_gradient(const ut__volume *v, double g0, double g1,
                                             double g2)
{
    const double (*a)[4] = v->w2i.m;
    ut_vec3d gw;
    gw.x = -(a[0][0] * g0 + a[1][0] * g1 + a[2][0] * g2);
    gw.y = -(a[0][1] * g0 + a[1][1] * g1 + a[2][1] * g2);
    gw.z = -(a[0][2] * g0 + a[1][2] * g1 + a[2][2] * g2);
    return gw;
}
static inline ut_vec3f ut__mc_unit(ut_vec3d gw)
{
    ut_vec3f n;
    double len = ut__v3_length(gw);  /* ut_v3d_normalize, inline, one square root */
    if (len > 0)
        gw = isfinite(len) ? ut__v3_scale(gw, 1.0 / len) : ut__v3(0, 0, 0);
    n.x = (float)gw.x;
    n.y = (float)gw.y;
    n.z = (float)gw.z;
    return n;
}
static inline ut_vec3f ut__mc_world_normal(const ut__volume *v, double g0, double g1,
                                           double g2)
{
    return ut__mc_unit(ut__mc_world_gradient(v, g0, g1, g2));
}
/* A case of corner signs with the decider's joins on its faces of 4 crossings: what the
 * cell walk learns of it without the values, the loops in w (tube -1, -1), and the pairs of
 * loops the interior test tries, in order (side 1 above or 0 below, loops a and b, the
 * corners of a and b on that side: a tube where the interpolant joins them); and the
 * triangles and extra vertices w makes without a tube (ut__mc_cell_replay's own count),
 * [0] with the decider's table, [1] with the plain one. */
#define UT__MC_PAIRS   6
#define UT__MC_CONFIGS 656
typedef struct ut__mc_config {
    ut__mc_walk   w;
    unsigned char n_pair, pair[UT__MC_PAIRS][5];
    unsigned char n_t[2], n_v[2];
} ut__mc_config;
/* Every case's configurations into t (UT__MC_CONFIGS; NULL: none written): case c's from
 * first[c], the join bits of its faces of 4 crossings in face order as the index past it
 * (the plain table's, all joined, last); first[256] their number.  Returns the most pairs
 * a configuration has (at most UT__MC_PAIRS kept). */
int       ut__mc_configs(ut__mc_config *t, uint16_t first[257]);
/* The same as constants (mc_config.c). */
const ut__mc_config *ut__mc_config_table(const uint16_t **first);
/* What the cell walk learns of a cell of case c with values f (minus iso), from its
 * configuration in t, first: the record ut__mc_cell_learn makes, into w; returns the
 * configuration (its counts hold where w has no tube). */
const ut__mc_config *ut__mc_cell_config(const ut__mc_config *t, const uint16_t *first, int c,
                                        const double f[8], bool lorensen, ut__mc_walk *w);
/* ut__mc_cell, also keeping what it learns of the cell in w (flying edges' counting pass,
 * whose m->ids are replaced by the cell edges' numbers while the loops are found). */
void      ut__mc_cell_learn(ut__mc *m, const double f[8], int i, int j, int k, bool flip,
                            ut__mc_walk *w);
/* ut__mc_cell on a cell whose walk w learnt: the same vertices and triangles, made from w
 * and the vertex ids m->ids without looking at the faces again. */
void      ut__mc_cell_replay(ut__mc *m, const ut__mc_walk *w, int i, int j, int k, bool flip);
/* The negated trilinear gradient at index point x, in world space, unit length
 * (mc_normal.c). */
ut_vec3f  ut__mc_normal(const ut__volume *v, const double x[3]);
/* The normal of the vertex at index point x on the grid edge from voxel c along axis, at
 * parameter t: trilinear (ut__mc_normal) or the voxel normal, the gradients of voxels c and
 * c + axis by differences interpolated by t, negated, in world space, unit length. */
ut_vec3f  ut__mc_edge_normal(const ut__volume *v, bool trilinear_n, const double x[3],
                             const int c[3], int axis, double t);
/* The vertex on the grid edge from voxel (i, j, k) along axis whose ends hold fa and fb (the
 * values minus iso, of opposite signs): its world position and its normal, for both drivers
 * (flying edges and the chunked walk give the same bits). */
void      ut__mc_edge_vertex(const ut__volume *v, bool trilinear_n, int i, int j, int k,
                             int axis, double fa, double fb, ut_vec3f *pos, ut_vec3f *nrm);
/* The normal at index point x inside cell c: trilinear, or the voxel gradients of the
 * cell's 8 corners interpolated trilinearly at x. */
ut_vec3f  ut__mc_cell_normal(const ut__volume *v, bool trilinear_n, const double x[3],
                             const int c[3]);
/* Whether the index-to-world transform of v keeps the handedness. */
bool      ut__mc_keeps_hand(const ut__volume *v);
/* The paths of ut__isosurface: flying edges with the one-loop case table (the default);
 * flying edges with every crossed cell walked face by face (the yardstick of the case
 * table: the same bytes); the chunked slab walk with per-layer edge slots and a weld (the
 * yardstick of flying edges: the same triangles over the same vertices, in another order). */
enum { UT__MC_FAST = 0, UT__MC_GENERAL = 1, UT__MC_CHUNKED = 2 };
/* ut_scene_isosurface_opts on one of the paths above (mc_flying.c). */
ut_status ut__isosurface(ut_context *ctx, const ut_scene *sc, size_t volume, double iso,
                         const ut_isosurface_opts *opts, int path, ut_mesh **out);
/* The chunked path on v (mc_chunked.c). */
ut_status ut__mc_chunked(ut_context *ctx, const ut__volume *v, double iso, bool lorensen,
                         bool trilinear_n, ut_mesh **out);
/* Draw sc's volumes into img (RGBA8 or RGBAF32 of d's size). */
ut_status ut__volume_render(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                            ut_image *img, ut_volume_stats *stats, ut__report *rep);
#endif
