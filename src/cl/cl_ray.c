/* src/cl/cl_ray.c: the ray tracer on OpenCL (kernels/ray.cl; docs/opencl.md, "Ray kernels").
 * The host builds the traceable scene and its BVH with src/ray (ut__rt_build), flattens
 * primitives, nodes, leaf order, quadrics, transforms, materials and lights into plain int /
 * double arrays (the layout below, never a C struct: OpenCL's alignment of double3 and
 * bool differs), traces rows of pixels (or --spd corners) in several enqueues, and finishes
 * the image with the C tracer's own corner mean, tent filter and store (ut__ray_finish).
 * Contract: the C tracer's image within 1/255 on >= 99.9% of pixels (test_cl_ray.c). */
#include "cl.h"
#include "../ray/ray.h"
#include "../shade/shade.h"
#include "ray_abi.h"
#include <math.h>
#include <string.h>

#ifndef UT_HAVE_CL

ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                            ut_image *img, ut_ray_stats *stats, ut__report *rep)
{
    ut__cl *cl = NULL;
    (void)sc; (void)d; (void)img; (void)stats; (void)rep;
    return ut__cl_acquire(ctx, 0, &cl);      /* UT_ERR_UNSUPPORTED naming the packages */
}

#else

/* The buffers: the scene arrays (the kernels' first arguments, in order), the colours, the
 * counters and the block counters (ut_k_ray_trace_blocks only). */
enum { BUF_PI = 0, BUF_PD, BUF_NODE_D, BUF_NODE_U, BUF_LEAF, BUF_QUADS, BUF_XFS, BUF_MATS,
       BUF_LIGHTS, BUF_VIEW, BUF_CFG, BUF_RGB, BUF_COUNTS, BUF_NEXT, BUF_N };
/* C99 static checks: the buffers' indices are both kernels' argument indices */
typedef char ut__ry_check_scene[((int)BUF_CFG == (int)UT_RY_TRACE_CFG &&
                                 (int)BUF_CFG == (int)UT_RY_BLOCKS_CFG &&
                                 (int)BUF_PI == (int)UT_RY_TRACE_PI &&
                                 (int)BUF_LEAF == (int)UT_RY_TRACE_LEAF) ? 1 : -1];
typedef char ut__ry_check_tail[((int)UT_RY_TRACE_COUNTS == (int)UT_RY_BLOCKS_COUNTS &&
                                (int)UT_RY_TRACE_RGB == (int)UT_RY_BLOCKS_RGB &&
                                (int)UT_RY_TRACE_FIRST == (int)UT_RY_BLOCKS_FIRST &&
                                (int)UT_RY_TRACE_COUNT == (int)UT_RY_BLOCKS_COUNT) ? 1 : -1];

#define ARENA_RGB 1         /* ut__cl_arena slots (0: the fixed Z-buffer's records) */
#define ARENA_COUNTS 2
#define ARENA_FLAT 3        /* flatten's arrays, one block */
#define CHUNK_ITEMS 131072  /* items per enqueue at most (progress between): the runs split
                               evenly, each a multiple of UT_RY_LOCAL */

typedef struct flat {
    int32_t  *pi;
    double   *pd, *quads, *xfs, *mats, *lights;
    float    *node_d;         /* the C BVH's float boxes as they are: root, then per quad */
    double   *leaf;           /* per BVH leaf slot: prim, kind, 0, a triangle's corners */
    uint32_t *node_u;
    double    view[UT_RY_VIEW_N];
    int32_t   cfg[UT_RY_CFG_N];
    size_t    n_mats;
} flat;

/* b rounded up to a multiple of 64 (each array of the flat block on its own cache lines) */
static size_t up64(size_t b) { return (b + 63) & ~(size_t)63; }

static void put3(double *d, ut_vec3d v)
{
    d[0] = v.x;
    d[1] = v.y;
    d[2] = v.z;
}

static void put3f(double *d, ut_vec3f v)
{
    d[0] = v.x;
    d[1] = v.y;
    d[2] = v.z;
}

/* The primitives (pi, pd) and the BVH leaf slots (leaf), in the layouts of ray_abi.h. */
static void flatten_prims(const ut__rt *rt, flat *f)
{
    size_t i, n = rt->n_prims;
    for (i = 0; i < n; i++) {
        const ut__prim *p = &rt->prims[i];
        int32_t *pi = f->pi + i * UT_RY_PI_N;
        double *pd = f->pd + i * UT_RY_PD_N;
        int k;
        pi[UT_RY_PI_KIND] = p->kind;
        pi[UT_RY_PI_HAS_N] = p->has_n;
        pi[UT_RY_PI_FLIP] = p->flip_front;
        pi[UT_RY_PI_XF] = p->xf;
        /* trace.c: a material index outside the scene's is the default material, which
         * sits after the scene's */
        pi[UT_RY_PI_MAT] = p->material >= 0 && (size_t)p->material < f->n_mats ? p->material
                                                                          : (int32_t)f->n_mats;
        pi[UT_RY_PI_QUAD] = p->kind == UT__PRIM_QUADRIC ? p->quad : 0;
        pd[UT_RY_PD_SCALE] = p->scale;
        pd[UT_RY_PD_R0] = p->r0;
        pd[UT_RY_PD_R1] = p->r1;
        for (k = 0; k < 3; k++) {
            put3(pd + UT_RY_PD_P + 3 * k, p->p[k]);
            put3f(pd + UT_RY_PD_NRM + 3 * k, p->n[k]);
        }
        put3f(pd + UT_RY_PD_FRONT, p->front);
        put3f(pd + UT_RY_PD_BACK, p->back);
    }
    for (i = 0; rt->order && i < n; i++) {   /* leaf slots: one contiguous run per leaf */
        const ut__prim *p = &rt->prims[rt->order[i]];
        double *l = f->leaf + i * UT_RY_LEAF_N;
        int k;
        l[0] = rt->order[i];
        l[1] = p->kind;
        for (k = 0; k < 3 && p->kind == UT__PRIM_TRI; k++)
            put3(l + UT_RY_PD_P + 3 * k, p->p[k]);
        if (p->kind == UT__PRIM_SPHERE && p->xf < 0) {   /* world sphere: centre, radius */
            l[1] = UT_RY_LEAF_SPHERE;
            l[2] = p->r0;
            put3(l + UT_RY_PD_P, p->p[0]);
        }
    }
}

/* The BVH: the root's box and leaf run, then the 4-wide quads as bvh.c holds them. */
static void flatten_nodes(const ut__rt *rt, flat *f)
{
    size_t i;
    if (rt->n_nodes) {
        int k;
        for (k = 0; k < 3; k++) {          /* the float boxes, exactly, as bvh.c tests them */
            f->node_d[k] = rt->nodes[0].lo[k];
            f->node_d[3 + k] = rt->nodes[0].hi[k];
        }
        f->node_u[0] = rt->nodes[0].count ? rt->nodes[0].start : 0;
        f->node_u[1] = rt->nodes[0].count;
    }
    for (i = 0; i < rt->n_bvh4; i++) {
        const ut__bvh_quad *q = &rt->bvh4[i];
        int k;
        for (k = 0; k < 24; k++)
            f->node_d[UT_RY_NODE_D(i) + (size_t)k] = q->b[k / 4][k % 4];
        for (k = 0; k < 4; k++) {
            f->node_u[UT_RY_NODE_U(i) + (size_t)k] = q->ref[k];
            f->node_u[UT_RY_NODE_U(i) + 4 + (size_t)k] = q->count[k];
        }
    }
}

/* The arrays, in one zeroed block kept across renders (ARENA_FLAT), so that a frame does
 * not fault in fresh pages for them. */
static ut_status flatten(ut_context *ctx, ut__cl *cl, const ut_scene *sc,
                         const ut__ray_desc *d, const ut__rt *rt, const ut__rview *v,
                         flat *f)
{
    size_t i, n = rt->n_prims, np = n ? n : 1, sz[9], at[9], total = 0;
    unsigned char *block;
    int r, c;
    memset(f, 0, sizeof *f);
    f->n_mats = sc->n_materials;
    if (np > SIZE_MAX / 1024 || rt->n_bvh4 > SIZE_MAX / 1024 || rt->n_quads > SIZE_MAX / 1024 ||
        rt->n_xfs > SIZE_MAX / 1024 || f->n_mats > SIZE_MAX / 1024 ||
        v->n_lights > SIZE_MAX / 1024)
        return ut__nomem(ctx, "the OpenCL ray tracer's scene arrays");
    sz[0] = np * UT_RY_PI_N * sizeof *f->pi;
    sz[1] = np * UT_RY_PD_N * sizeof *f->pd;
    sz[2] = UT_RY_NODE_D(rt->n_bvh4) * sizeof *f->node_d;
    sz[3] = UT_RY_NODE_U(rt->n_bvh4) * sizeof *f->node_u;
    sz[4] = (rt->n_quads ? rt->n_quads : 1) * 10 * sizeof *f->quads;
    sz[5] = (rt->n_xfs ? rt->n_xfs : 1) * UT_RY_XF_N * sizeof *f->xfs;
    sz[6] = (f->n_mats + 1) * UT_MT_N * sizeof *f->mats;
    sz[7] = (v->n_lights ? v->n_lights : 1) * UT_LT_N * sizeof *f->lights;
    sz[8] = np * UT_RY_LEAF_N * sizeof *f->leaf;
    for (i = 0; i < 9; i++) {
        if (up64(sz[i]) > SIZE_MAX / 2 - total)
            return ut__nomem(ctx, "the OpenCL ray tracer's scene arrays");
        at[i] = total;
        total += up64(sz[i]);
    }
    if (!(block = ut__cl_arena(ctx, cl, ARENA_FLAT, total)))
        return ut__nomem(ctx, "the OpenCL ray tracer's scene arrays");
    memset(block, 0, total);
    f->pi = (int32_t *)(void *)(block + at[0]);
    f->pd = (double *)(void *)(block + at[1]);
    f->node_d = (float *)(void *)(block + at[2]);
    f->node_u = (uint32_t *)(void *)(block + at[3]);
    f->quads = (double *)(void *)(block + at[4]);
    f->xfs = (double *)(void *)(block + at[5]);
    f->mats = (double *)(void *)(block + at[6]);
    f->lights = (double *)(void *)(block + at[7]);
    f->leaf = (double *)(void *)(block + at[8]);
    flatten_prims(rt, f);
    flatten_nodes(rt, f);
    for (i = 0; i < rt->n_quads; i++)
        memcpy(f->quads + 10 * i, rt->quads[i].q, 10 * sizeof(double));
    for (i = 0; i < rt->n_xfs; i++)
        for (r = 0; r < 4; r++)
            for (c = 0; c < 4; c++) {
                f->xfs[UT_RY_XF_N * i + 4 * r + c] = rt->xfs[i].fwd.m[r][c];
                f->xfs[UT_RY_XF_N * i + 16 + 4 * r + c] = rt->xfs[i].inv.m[r][c];
            }
    for (i = 0; i <= f->n_mats; i++) {      /* the records of src/shade/phong.h */
        ut_material m = i < f->n_mats ? sc->materials[i] : ut_material_default();
        ut__material_pack(&m, f->mats + UT_MT_N * i);
    }
    for (i = 0; i < v->n_lights; i++)
        ut__light_pack(&v->lights[i], f->lights + UT_LT_N * i);
    put3(f->view + UT_RY_V_FROM, v->from);
    put3(f->view + UT_RY_V_FWD, v->fwd);
    put3(f->view + UT_RY_V_RIGHT, v->right);
    put3(f->view + UT_RY_V_UP, v->up);
    f->view[UT_RY_V_TAN_H] = v->tan_h;
    f->view[UT_RY_V_ASPECT] = v->aspect;
    f->view[UT_RY_V_HALF_H] = v->half_h;
    f->view[UT_RY_V_HITHER] = v->hither;
    f->view[UT_RY_V_YON] = v->yon;
    put3(f->view + UT_RY_V_BG, v->bg);
    f->view[UT_RY_V_AMBIENT] = v->ambient;
    f->cfg[UT_RY_C_WIDTH] = d->width;
    f->cfg[UT_RY_C_HEIGHT] = d->height;
    f->cfg[UT_RY_C_SS] = d->ss;
    f->cfg[UT_RY_C_FILTER] = (int)d->filter;
    f->cfg[UT_RY_C_SPD] = d->spd;
    f->cfg[UT_RY_C_DEPTH] = d->depth;
    f->cfg[UT_RY_C_MODEL] = (int32_t)d->lighting;
    f->cfg[UT_RY_C_ORTHO] = v->ortho;
    f->cfg[UT_RY_C_NLIGHTS] = (int32_t)v->n_lights;
    f->cfg[UT_RY_C_NNODES] = (int32_t)rt->n_nodes;
    f->cfg[UT_RY_C_ROW] = d->spd ? d->width + 1 : d->width;
    f->cfg[UT_RY_C_ITEMS] = f->cfg[UT_RY_C_ROW] * (d->spd ? d->height + 1 : d->height);
    f->cfg[UT_RY_C_FULL_W] = d->full_w ? d->full_w : d->width;    /* a region: its frame */
    f->cfg[UT_RY_C_FULL_H] = d->full_h ? d->full_h : d->height;
    f->cfg[UT_RY_C_OFF_X] = d->off_x;
    f->cfg[UT_RY_C_OFF_Y] = d->off_y;
    f->cfg[UT_RY_C_SHADOW_CACHE] = !ut__test_off(ctx, "shadow-cache");
    return UT_OK;
}

/* The kernel's writes to buffer b (made over host, bytes long, USE_HOST_PTR) visible in
 * host: mapped (no copy on CPU devices; from a driver that maps a copy of its own, copied),
 * then unmapped. */
static ut_status read_back(ut_context *ctx, ut__cl *cl, cl_mem b, size_t bytes, void *host)
{
    cl_int err;
    ut_status st;
    void *m = clEnqueueMapBuffer(ut__cl_queue(cl), b, CL_TRUE, CL_MAP_READ, 0, bytes, 0, NULL,
                                 NULL, &err);
    if ((st = ut__cl_check(ctx, err, "clEnqueueMapBuffer (ray output)")) != UT_OK)
        return st;
    if (m != host)
        memcpy(host, m, bytes);
    if ((st = ut__cl_check(ctx, clEnqueueUnmapMemObject(ut__cl_queue(cl), b, m, 0, NULL, NULL),
                           "clEnqueueUnmapMemObject (ray output)")) != UT_OK)
        return st;
    return ut__cl_check(ctx, clFinish(ut__cl_queue(cl)), "clFinish (ray output)");
}

/* One ray render on the device: the scene arrays, the output, the kernel and its sizes. */
typedef struct trace {
    ut_context *ctx;
    ut__cl     *cl;
    flat        f;
    cl_kernel   kern;
    cl_mem      buf[BUF_N];
    size_t      sizes[BUF_N];
    float      *rgb;
    cl_ulong   *counts;
    cl_int     *next;
    size_t      n_items, n_iter, n_slots, n_runs, per_run, units;  /* n_iter: items walked */
    bool        blocks;        /* CPU devices: ut_k_ray_trace_blocks */
    ut__cl_times tm;
} trace;

/* The work split and the output arrays.  CPU devices: one work-item per compute unit taking
 * blocks of items from a counter (ut_k_ray_trace_blocks), counters summed per work-item and
 * enqueue; others: one work-item per item, counters summed per work-group (ut_k_ray_trace).
 * The colours and counters are kept across renders (no fresh pages to fault in each frame);
 * every item writes its colour and every group or work-item its counters, so neither needs
 * clearing. */
static ut_status outputs(trace *t)
{
    size_t row = (size_t)t->f.cfg[UT_RY_C_ROW];
    t->n_items = (size_t)t->f.cfg[UT_RY_C_ITEMS];
    t->blocks = ut__cl_is_cpu(t->cl);
    /* blocks: the items in tiles of UT_RY_TILE_W x UT_RY_TILE_H, the edge tiles' places
     * past the grid walked and skipped */
    t->n_iter = !t->blocks ? t->n_items
                : (row + UT_RY_TILE_W - 1) / UT_RY_TILE_W * UT_RY_BLOCK *
                      ((t->n_items / row + UT_RY_TILE_H - 1) / UT_RY_TILE_H);
    t->n_runs = (t->n_iter + CHUNK_ITEMS - 1) / CHUNK_ITEMS;
    t->per_run = ((t->n_iter + t->n_runs - 1) / t->n_runs + UT_RY_BLOCK - 1) / UT_RY_BLOCK *
                 UT_RY_BLOCK;     /* whole blocks (tiles), a multiple of UT_RY_LOCAL too */
    t->units = ut__cl_units(t->cl);
    t->n_slots = t->blocks ? t->n_runs * t->units : (t->n_items + UT_RY_LOCAL - 1) / UT_RY_LOCAL;
    t->rgb = t->n_items <= SIZE_MAX / (3 * sizeof *t->rgb)
                 ? ut__cl_arena(t->ctx, t->cl, ARENA_RGB, t->n_items * 3 * sizeof *t->rgb)
                 : NULL;
    t->counts = t->n_slots <= SIZE_MAX / (UT_RY_K_N * sizeof *t->counts)
                    ? ut__cl_arena(t->ctx, t->cl, ARENA_COUNTS,
                                   t->n_slots * UT_RY_K_N * sizeof *t->counts)
                    : NULL;
    if (t->blocks)        /* one counter per enqueue, from 0 */
        t->next = ut__calloc(t->ctx, t->n_runs, sizeof *t->next);
    if (!t->rgb || !t->counts || (t->blocks && !t->next))
        return ut__nomem(t->ctx, "the OpenCL ray tracer's output");
    return UT_OK;
}

/* Every buffer over its host array (USE_HOST_PTR: no copy on a CPU device, the output read
 * back by mapping), then the arguments but the enqueue's own. */
static ut_status upload(trace *t, const ut__rt *rt, const ut__rview *v)
{
    const flat *f = &t->f;
    const void *host[BUF_N] = { f->pi, f->pd, f->node_d, f->node_u, f->leaf, f->quads,
                                f->xfs, f->mats, f->lights, f->view, f->cfg, t->rgb,
                                t->counts, t->next };
    size_t np = rt->n_prims ? rt->n_prims : 1, *sizes = t->sizes;
    cl_mem *buf = t->buf;
    ut_status st;
    int k;
    sizes[BUF_PI] = np * UT_RY_PI_N * sizeof *f->pi;
    sizes[BUF_PD] = np * UT_RY_PD_N * sizeof *f->pd;
    sizes[BUF_NODE_D] = UT_RY_NODE_D(rt->n_bvh4) * sizeof *f->node_d;
    sizes[BUF_NODE_U] = UT_RY_NODE_U(rt->n_bvh4) * sizeof *f->node_u;
    sizes[BUF_LEAF] = rt->order ? rt->n_prims * UT_RY_LEAF_N * sizeof *f->leaf : 0;
    sizes[BUF_QUADS] = (rt->n_quads ? rt->n_quads : 1) * 10 * sizeof *f->quads;
    sizes[BUF_XFS] = (rt->n_xfs ? rt->n_xfs : 1) * UT_RY_XF_N * sizeof *f->xfs;
    sizes[BUF_MATS] = (f->n_mats + 1) * UT_MT_N * sizeof *f->mats;
    sizes[BUF_LIGHTS] = (v->n_lights ? v->n_lights : 1) * UT_LT_N * sizeof *f->lights;
    sizes[BUF_VIEW] = sizeof f->view;
    sizes[BUF_CFG] = sizeof f->cfg;
    sizes[BUF_RGB] = t->n_items * 3 * sizeof *t->rgb;
    sizes[BUF_COUNTS] = t->n_slots * UT_RY_K_N * sizeof *t->counts;
    sizes[BUF_NEXT] = t->n_runs * sizeof *t->next;
    for (k = 0; k < (t->blocks ? BUF_N : BUF_NEXT); k++) {
        cl_mem_flags fl = (k == BUF_NEXT ? CL_MEM_READ_WRITE
                           : k >= BUF_RGB ? CL_MEM_WRITE_ONLY : CL_MEM_READ_ONLY) |
                          CL_MEM_USE_HOST_PTR;
        if ((st = ut__cl_buffer(t->ctx, t->cl, fl, sizes[k], host[k], &buf[k],
                                &t->tm.upload_ms)) != UT_OK)
            return st;
    }
    for (k = 0; k <= BUF_CFG; k++)
        if ((st = ut__cl_arg(t->ctx, t->kern, k, sizeof buf[k], &buf[k], "scene")) != UT_OK)
            return st;
    if ((st = ut__cl_arg(t->ctx, t->kern, UT_RY_TRACE_RGB, sizeof buf[BUF_RGB], &buf[BUF_RGB],
                         "rgb")) != UT_OK ||
        (st = ut__cl_arg(t->ctx, t->kern, UT_RY_TRACE_COUNTS, sizeof buf[BUF_COUNTS],
                         &buf[BUF_COUNTS], "counts")) != UT_OK)
        return st;
    if (t->blocks) {
        cl_int a_block = UT_RY_BLOCK;
        if ((st = ut__cl_arg(t->ctx, t->kern, UT_RY_BLOCKS_NEXT, sizeof buf[BUF_NEXT],
                             &buf[BUF_NEXT], "next")) != UT_OK)
            return st;
        return ut__cl_arg(t->ctx, t->kern, UT_RY_BLOCKS_BLOCK, sizeof a_block, &a_block,
                          "block");
    }
    return ut__cl_arg(t->ctx, t->kern, UT_RY_TRACE_SCRATCH,
                      UT_RY_LOCAL * UT_RY_K_N * sizeof(cl_uint), NULL, "scratch");
}

/* The enqueues, per_run items each (progress between them), then the colours and the
 * counters read back. */
static ut_status run(trace *t, const ut__ray_desc *d)
{
    size_t first, r;
    double t0;
    ut_status st;
    if (d->progress.fn)
        d->progress.fn(d->progress.user, 0.1);
    for (first = 0, r = 0; first < t->n_iter; first += t->per_run, r++) {
        cl_int a_first = (cl_int)first, a_run = (cl_int)r;
        cl_int a_count = (cl_int)(t->n_iter - first < t->per_run ? t->n_iter - first
                                                                  : t->per_run);
        size_t global = t->blocks ? t->units
                                  : ((size_t)a_count + UT_RY_LOCAL - 1) / UT_RY_LOCAL *
                                        UT_RY_LOCAL;
        size_t local = t->blocks ? 1 : UT_RY_LOCAL;
        t0 = ut__now_ms();
        if ((st = ut__cl_arg(t->ctx, t->kern, UT_RY_TRACE_FIRST, sizeof a_first, &a_first,
                             "first")) != UT_OK ||
            (st = ut__cl_arg(t->ctx, t->kern, UT_RY_TRACE_COUNT, sizeof a_count, &a_count,
                             "count")) != UT_OK ||
            (t->blocks && (st = ut__cl_arg(t->ctx, t->kern, UT_RY_BLOCKS_RUN, sizeof a_run,
                                           &a_run, "run")) != UT_OK) ||
            (st = ut__cl_check(t->ctx, clEnqueueNDRangeKernel(ut__cl_queue(t->cl), t->kern, 1,
                                                              NULL, &global, &local, 0, NULL,
                                                              NULL),
                               "clEnqueueNDRangeKernel(ut_k_ray_trace)")) != UT_OK ||
            (st = ut__cl_check(t->ctx, clFinish(ut__cl_queue(t->cl)), "clFinish")) != UT_OK)
            return st;
        t->tm.kernel_ms += ut__now_ms() - t0;
        if (d->progress.fn)
            d->progress.fn(d->progress.user,
                           0.1 + 0.85 * (double)(first + (size_t)a_count) / (double)t->n_iter);
    }
    t0 = ut__now_ms();
    if ((st = read_back(t->ctx, t->cl, t->buf[BUF_RGB], t->sizes[BUF_RGB], t->rgb)) != UT_OK ||
        (st = read_back(t->ctx, t->cl, t->buf[BUF_COUNTS], t->sizes[BUF_COUNTS], t->counts)) !=
            UT_OK)
        return st;
    t->tm.download_ms += ut__now_ms() - t0;
    return UT_OK;
}

/* The counters summed, the scene's figures, the memory and the device's timings. */
static void report(const trace *t, const ut__rt *rt, ut_ray_stats *stats, ut__report *rep)
{
    size_t i;
    int k;
    for (i = 0; i < t->n_slots; i++) {
        const cl_ulong *c = t->counts + UT_RY_K_N * i;
        stats->eye += c[UT_RY_K_EYE];
        stats->eye_hit += c[UT_RY_K_EYE_HIT];
        stats->reflect += c[UT_RY_K_REFLECT];
        stats->refract += c[UT_RY_K_REFRACT];
        stats->shadow += c[UT_RY_K_SHADOW];
        stats->tests_triangle += c[UT_RY_K_TESTS + UT__PRIM_TRI];
        stats->tests_sphere += c[UT_RY_K_TESTS + UT__PRIM_SPHERE];
        stats->tests_cone += c[UT_RY_K_TESTS + UT__PRIM_CONE];
        stats->tests_quadric += c[UT_RY_K_TESTS + UT__PRIM_QUADRIC];
        stats->node_tests += c[UT_RY_K_NODES];
    }
    for (i = 0; i < rt->n_prims; i++)
        stats->triangles += rt->prims[i].kind == UT__PRIM_TRI;
    stats->primitives = rt->n_prims;
    stats->nodes = ut__bvh_size(rt);
    stats->accel_bytes = rt->accel_bytes;
    stats->build_ms = rt->build_ms;
    stats->accel_reused = rt->accel_reused;
    rep->bytes_allocated = rt->cap_prims * sizeof *rt->prims + rt->n_prims * sizeof *rt->box +
                           rt->cap_xfs * sizeof *rt->xfs + rt->accel_bytes;
    for (k = 0; k < (t->blocks ? BUF_N : BUF_NEXT); k++)
        rep->bytes_allocated += 2 * t->sizes[k];   /* the host array and the device buffer */
    rep->cl.build_ms = t->tm.build_ms;
    rep->cl.upload_ms = t->tm.upload_ms;
    rep->cl.kernel_ms = t->tm.kernel_ms;
    rep->cl.download_ms = t->tm.download_ms;
    rep->cl.cache = t->tm.cache;
}

ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                            ut_image *img, ut_ray_stats *stats, ut__report *rep)
{
    trace t;
    ut__rt rt;
    ut__rview v;
    cl_program prog;
    ut_status st;
    double t0 = ut__now_ms(), t1;
    int k;
    memset(&t, 0, sizeof t);
    memset(&rt, 0, sizeof rt);
    memset(&v, 0, sizeof v);
    t.ctx = ctx;
    if ((st = ut__cl_acquire(ctx, d->cl_device, &t.cl)) != UT_OK)
        return st;
    if (!ut__cl_fp64(t.cl))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --mode ray needs double precision "
                        "(cl_khr_fp64), which the OpenCL device '%s' lacks",
                        ut__cl_device_name(t.cl));
    rep->engine = ut__cl_device_name(t.cl);
    if ((st = ut__cl_program(ctx, t.cl, UT__CL_PROG_RAY, &prog, &t.tm)) != UT_OK)
        return st;
    if ((st = ut__rview_setup(ctx, sc, d, &v)) == UT_OK &&
        (st = ut__rt_build(ctx, sc, d->tess ? d->tess : 16, UT_ACCEL_BVH, &rt)) == UT_OK &&
        (st = flatten(ctx, t.cl, sc, d, &rt, &v, &t.f)) == UT_OK &&
        (st = outputs(&t)) == UT_OK &&
        (st = ut__cl_kernel(ctx, t.cl, prog,
                            t.blocks ? "ut_k_ray_trace_blocks" : "ut_k_ray_trace", &t.kern)) ==
            UT_OK) {
        t1 = ut__now_ms();
        rep->setup_ms = t1 - t0 - t.tm.build_ms;   /* the build is reported on its own */
        if ((st = upload(&t, &rt, &v)) == UT_OK && (st = run(&t, d)) == UT_OK &&
            (st = ut__ray_finish(ctx, d, t.rgb, img)) == UT_OK) {
            rep->render_ms = ut__now_ms() - t1;
            report(&t, &rt, stats, rep);
        }
    }
    for (k = 0; k < BUF_N; k++)
        ut__cl_release(&t.buf[k]);
    if (t.kern)
        clReleaseKernel(t.kern);
    ut__free(ctx, t.next);
    ut__rt_free(&rt);
    ut__rview_free(ctx, &v);
    return st;
}
#endif
