/* src/volume/mc_fe.h: what flying edges' passes share (mc_flying.c, whose comment describes
 * them, and mc_fe_signs.c, pass 1): the rows, the job, the sign rows' difference count. */
#ifndef UT_VOLUME_MC_FE_H
#define UT_VOLUME_MC_FE_H
#include "volume.h"
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

/* What a voxel row holds: its voxels [lo, hi] from its first crossed x edge to the end of
 * its last (lo > hi: none), its crossed x, y and z edges and the extra vertices and
 * triangles of its row of cells, then the first vertex and triangle of its block. */
typedef struct fe_row {
    int      lo, hi;
    uint32_t cx, cy, cz, ce;
    size_t   nt, v0, t0;
    int      clo, chi;               /* its row of cells' cells to visit: [clo, chi) (trim) */
    uint32_t nw;                     /* cells of the row of cells that take the walk, */
    int      wlo, whi;               /* from wlo to whi, */
    size_t   w0;                     /* their first record in fe_job.walks */
} fe_row;

/* Grids of fewer voxels run on one thread: the pool's start and the passes' barriers cost
 * more there than the work they share (measured on Marschner-Lobb 41^3). */
#define FE_SMALL 131072.0

/* Bytes past the signs that the 16-wide reads of a row's last voxels may touch. */
#define FE_PAD 32
/* A walked cell of a row that pass 4 makes after the row: its first triangle and extra
 * vertex, i, its cell edges' vertex ids. */
typedef struct fe_defer {
    size_t   t, v;
    int      i;
    uint32_t ids[12];
} fe_defer;

typedef struct fe_job {
    const ut__volume *v;
    double            iso;
    bool              flip, lorensen, general, trilinear_n;
    bool              affine;         /* i2w's last row is (0, 0, 0, 1) */
    bool              diagonal;       /* affine, and the rest of its 3 x 3 part +0.0 */
    float             th_f;           /* the largest float not above iso */
    int64_t           th_i;           /* floor(iso), clamped to +-2^40 */
    int               nx, ny, nz;
    unsigned char    *sign;           /* per voxel: 1 above the isovalue, else 0 */
    fe_row           *row;            /* per voxel row j + ny k */
    ut_vec3f         *pos, *nrm;
    uint32_t         *tri, *tri_n;    /* the mesh's position and normal indices (equal) */
    const ut__mc_edges *edges;        /* the constant tables (mc_table.c) */
    unsigned char     case_of[256];   /* per low column << 4 | high column: the case, */
    unsigned char     info[256];      /* its table's triangles (0 where walked or crossing
                                         nothing) | 128 where the cell walk makes it */
    uint32_t         *cells;          /* per worker, nx: a row's crossings (pass 4) */
    ut__mc_walk      *walks;          /* what pass 2 learnt of each walked cell, row order */
    unsigned char   (*counts)[2];     /* per walked cell: its triangles, extra vertices */
    fe_defer         *defer;          /* per worker, nx: pass 4's walked cells of a row */
    bool              own_walks;      /* walks is the call's own (scratch) */
} fe_job;

/* The bytes (each 0 or 1) where a[i] != b[i], i in [0, n): eight at a time, the sum of the
 * bytes of a ^ b gathered in the top byte by one multiplication (any byte order). */
static inline uint32_t count_differ(const unsigned char *a, const unsigned char *b, int n)
{
    uint32_t c = 0;
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t x, y;
        memcpy(&x, a + i, 8);
        memcpy(&y, b + i, 8);
        c += (uint32_t)(((x ^ y) * UINT64_C(0x0101010101010101)) >> 56);
    }
    for (; i < n; i++)
        c += a[i] ^ b[i];
    return c;
}

/* Pass 1 on layer k of the job at user: the signs of its voxel rows, their crossed x edges
 * and trims (mc_fe_signs.c). */
void ut__fe_pass_signs(void *user, size_t k, int worker);

#endif
