/* src/radiosity/hemicube.c: hemicube (Cohen & Greenberg 1985) and single-plane (Sillion &
 * Puech 1989) form factors.  The elements are drawn around element i's centroid by utah's
 * float rasterizer (src/raster) as an item buffer: flat colour j + 1 (exact in float below
 * 2^24), depth -near / Z (affine in screen space and, unlike 1 - near / Z, resolved to
 * float's relative precision at every distance; "less" keeps the nearest), one sample
 * at each cell centre; each cell adds its delta form factor, precomputed once per N:
 * top face cell (x, y) at distance 1: dA / (pi (x^2 + y^2 + 1)^2); side face cell (x, z)
 * with z the height above i's plane: z dA / (pi (x^2 + z^2 + 1)^2).  The error is
 * aliasing: O(1/N) in a small element's form factor, O(1/N^2) for smooth large ones. */
#include "radiosity.h"
#include "../raster/raster.h"
#include <math.h>
#include <string.h>

#define PLANE_HALF 3.0             /* the single plane spans [-3, 3]^2 at distance 1 */

/* The item buffer and the triangles of a row, kept from row to row (rows are computed one
 * at a time on one thread) and grown when the mesh has grown. */
struct ut__ffscratch {
    ut__rtri *tris;
    size_t    cap_tris;
    float    *img;
};

void ut__ff_cube_scratch_free(ut_context *ctx, ut__ffctx *f)
{
    if (f->scratch) {
        ut__free(ctx, f->scratch->tris);
        ut__free(ctx, f->scratch->img);
        ut__free(ctx, f->scratch);
        f->scratch = NULL;
    }
}

ut_status ut__ff_cube_tables(ut_context *ctx, ut__ffctx *f)
{
    int N = f->res, x, y;
    bool plane = f->method == UT_FF_PLANE;
    double half = plane ? PLANE_HALF : 1, dA = (2 * half / N) * (2 * half / N);
    f->plane_half = half;
    f->dtop = ut__alloc_array(ctx, (size_t)N * N, sizeof *f->dtop);
    f->dside = plane ? NULL : ut__alloc_array(ctx, (size_t)N * (N / 2), sizeof *f->dside);
    f->scratch = ut__calloc(ctx, 1, sizeof *f->scratch);
    if (f->scratch)
        f->scratch->img = ut__alloc_array(ctx, (size_t)N * N * 4, sizeof *f->scratch->img);
    if (!f->dtop || (!plane && !f->dside) || !f->scratch || !f->scratch->img)
        return ut__nomem(ctx, "the hemicube's delta form factors");
    for (y = 0; y < N; y++)
        for (x = 0; x < N; x++) {
            double px = half * (2 * (x + 0.5) / N - 1), py = half * (1 - 2 * (y + 0.5) / N);
            double r = px * px + py * py + 1;
            f->dtop[y * N + x] = dA / (UT__RAD_PI * r * r);
        }
    for (y = 0; !plane && y < N / 2; y++)
        for (x = 0; x < N; x++) {
            double px = 2 * (x + 0.5) / N - 1, pz = 1 - 2 * (y + 0.5) / N;
            double r = px * px + pz * pz + 1;
            f->dside[y * N + x] = pz * dA / (UT__RAD_PI * r * r);
        }
    return UT_OK;
}

typedef struct face {
    ut_vec3d right, up, axis;
    int      h;                    /* rows: N (top) or N / 2 (side: z in [0, 1]) */
    double   half;                 /* x, y range [-half, half] (top) */
    bool     side;
} face;

/* Element j's polygon in face coordinates, clipped to Z >= zn, as screen triangles. */
static size_t face_tris(const ut_radiosity *rad, const face *fc, ut_vec3d o, double zn, int N,
                        size_t j, float id, ut__rtri *out)
{
    const ut__rel *e = &rad->el[j];
    ut_vec3d in[4], c[5];
    size_t nt = 0;
    int k, m = 0;
    for (k = 0; k < e->nv; k++) {
        ut_vec3d d = ut__v3_sub(rad->vtx[e->v[k]].p, o);
        in[k] = ut__v3(ut__v3_dot(d, fc->right), ut__v3_dot(d, fc->up), ut__v3_dot(d, fc->axis));
    }
    for (k = 0; k < e->nv; k++) {
        ut_vec3d a = in[k], b = in[(k + 1) % e->nv];
        if (a.z >= zn)
            c[m++] = a;
        if ((a.z >= zn) != (b.z >= zn)) {
            double t = (zn - a.z) / (b.z - a.z);
            c[m++] = ut__v3_add(a, ut__v3_scale(ut__v3_sub(b, a), t));
        }
    }
    for (k = 1; k + 1 < m; k++) {
        ut__rtri *t = &out[nt++];
        int idx[3] = { 0, k, k + 1 }, v;
        memset(t, 0, sizeof *t);
        for (v = 0; v < 3; v++) {
            ut_vec3d p = c[idx[v]];
            double x = p.x / p.z, y = p.y / p.z;
            t->v[v].x = (float)((x / fc->half + 1) * 0.5 * N);
            t->v[v].y = fc->side ? (float)((1 - y) * fc->h) : (float)((1 - y / fc->half) * 0.5 * N);
            t->v[v].z = (float)(-zn / p.z);    /* the float Z-buffer's key: relative
                                                    precision at every distance */
            t->v[v].inv_w = (float)(1 / p.z);
        }
        t->rgba[0] = id;
        t->rgba[3] = 1;
    }
    return nt;
}

static ut_status draw_face(ut_context *ctx, const ut__ffctx *f, const face *fc, ut_vec3d o,
                           size_t i, ut__rtri *tris, float *img, double *row)
{
    const ut_radiosity *rad = f->rad;
    const double *dff = fc->side ? f->dside : f->dtop;
    double zn = 1e-7 * rad->diag;
    ut__raster_desc d;
    ut__raster_counts rc;
    size_t j, n = 0, p;
    int N = f->res;
    ut_status st;
    for (j = 0; j < rad->n_el; j++) {
        /* an element seen from behind receives nothing from i but still hides what lies
         * beyond it: drawn with id 0 */
        const ut__rel *ej = &rad->el[j];
        bool front = ut__v3_dot(ej->n, ut__v3_sub(o, ej->c)) > 0;
        if (j != i)
            n += face_tris(rad, fc, o, zn, N, j, front ? (float)(j + 1) : 0, tris + n);
    }
    memset(&d, 0, sizeof d);
    d.w = N;
    d.h = fc->h;
    d.ss = 1;
    d.depth_test = true;
    d.threads = f->threads;
    if ((st = ut__raster_draw(ctx, &d, tris, n, NULL, 0, img, &rc)) != UT_OK)
        return st;
    for (p = 0; p < (size_t)N * fc->h; p++) {
        float id = img[4 * p];
        if (id >= 1)
            row[(size_t)id - 1] += dff[p];
    }
    return UT_OK;
}

ut_status ut__ff_row_cube(ut_context *ctx, const ut__ffctx *f, size_t i, double *row)
{
    const ut_radiosity *rad = f->rad;
    const ut__rel *ei = &rad->el[i];
    ut_vec3d n = ei->n, u, v, o = ut__v3_add(ei->c, ut__v3_scale(n, 1e-7 * rad->diag));
    ut__rtri *tris;
    float *img;
    size_t j;
    int N = f->res, k;
    ut_status st;
    if (rad->n_el >= (1u << 24))
        return ut__fail(ctx, UT_ERR_RANGE, "radiosity: the %s item buffer holds fewer than "
                        "2^24 elements, the mesh has %zu", f->method == UT_FF_PLANE ? "plane"
                        : "hemicube", rad->n_el);
    u = fabs(n.x) < 0.6 ? ut__v3(1, 0, 0) : ut__v3(0, 1, 0);
    u = ut_v3d_normalize(ut__v3_sub(u, ut__v3_scale(n, ut__v3_dot(u, n))));
    v = ut__v3_cross(n, u);
    if (f->scratch->cap_tris < 3 * rad->n_el + 1) {
        ut__free(ctx, f->scratch->tris);
        f->scratch->cap_tris = 0;
        if (!(f->scratch->tris = ut__alloc_array(ctx, 3 * rad->n_el + 1, sizeof *tris)))
            return ut__nomem(ctx, "the hemicube's item buffer");
        f->scratch->cap_tris = 3 * rad->n_el + 1;
    }
    tris = f->scratch->tris;
    img = f->scratch->img;
    for (j = 0; j < rad->n_el; j++)
        row[j] = 0;
    {
        face top = { u, v, n, N, f->plane_half, false };
        if ((st = draw_face(ctx, f, &top, o, i, tris, img, row)) != UT_OK)
            return st;
    }
    for (k = 0; f->method == UT_FF_HEMICUBE && k < 4; k++) {
        ut_vec3d ax = k == 0 ? u : k == 1 ? v : k == 2 ? ut__v3_scale(u, -1) : ut__v3_scale(v, -1);
        face sd;
        sd.axis = ax;
        sd.up = n;
        sd.right = ut__v3_cross(ax, n);
        sd.h = N / 2;
        sd.half = 1;
        sd.side = true;
        if ((st = draw_face(ctx, f, &sd, o, i, tris, img, row)) != UT_OK)
            return st;
    }
    row[i] = 0;
    return UT_OK;
}
