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
#include <math.h>
#include <string.h>

#ifndef UT_HAVE_CL

ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                            ut_image *img, ut_render_stats *stats)
{
    ut__cl *cl = NULL;
    (void)sc; (void)o; (void)img; (void)stats;
    return ut__cl_acquire(ctx, 0, &cl);      /* UT_ERR_UNSUPPORTED naming the packages */
}

#else

/* The layout shared with kernels/ray.cl (same names there). */
enum { PI_N = 8, PI_KIND = 0, PI_HAS_N, PI_FLIP, PI_XF, PI_MAT, PI_QUAD };
enum { PD_N = 28, PD_SCALE = 0, PD_R0 = 1, PD_R1 = 2, PD_P = 3, PD_NRM = 12, PD_FRONT = 21,
       PD_BACK = 24 };
enum { LEAF_N = 12, LEAF_SPHERE = 16 };   /* leaf slot: prim, kind (LEAF_SPHERE: a sphere
                                             without transform), radius, a triangle's
                                             corners or the centre at PD_P as in pd */
enum { MAT_N = UT_MT_N, LIGHT_N = UT_LT_N, XF_N = 32, VIEW_N = 24, CFG_N = 16 };
enum { V_FROM = 0, V_FWD = 3, V_RIGHT = 6, V_UP = 9, V_TAN_H = 12, V_ASPECT, V_HALF_H,
       V_HITHER, V_YON, V_BG, V_AMBIENT = 20 };
enum { C_WIDTH = 0, C_HEIGHT, C_SS, C_SPD, C_DEPTH, C_MODEL, C_ORTHO, C_NLIGHTS, C_NNODES,
       C_ROW, C_ITEMS };
enum { K_EYE = 0, K_EYE_HIT, K_REFLECT, K_REFRACT, K_SHADOW, K_TESTS, K_NODES = 9, K_N = 10 };
enum { BUF_PI = 0, BUF_PD, BUF_NODE_D, BUF_NODE_U, BUF_ORDER, BUF_QUADS, BUF_XFS, BUF_MATS,
       BUF_LIGHTS, BUF_VIEW, BUF_CFG, BUF_IN, BUF_RGB = BUF_IN, BUF_COUNTS, BUF_NEXT, BUF_N };
/* kernel arguments after the buffers BUF_PI .. BUF_CFG (0-10) */
enum { ARG_FIRST = 11, ARG_COUNT, ARG_RGB, ARG_COUNTS, ARG_SCRATCH, ARG_NEXT = ARG_SCRATCH,
       ARG_BLOCK, ARG_RUN };

/* node_d / node_u entries: the root's box (6 floats) / leaf start and count (0 0 for a quad),
 * then per quad of rt->bvh4 its 24 floats b[plane][child] / ref[4] then count[4] */
#define NODE_D(nq) (6 + 24 * (nq))
#define NODE_U(nq) (2 + 8 * (nq))
#define LOCAL 64            /* work-group size: the counters are summed per group */
#define BLOCK 32            /* CPU devices: items per take from the shared counter */
#define ARENA_RGB 1         /* ut__cl_arena slots (0: the fixed Z-buffer's records) */
#define ARENA_COUNTS 2
#define ARENA_FLAT 3        /* flatten's arrays, one block */
#define CHUNK_ITEMS 131072  /* items per enqueue at most (progress between): the runs split
                               evenly, each a multiple of LOCAL */

typedef struct flat {
    int32_t  *pi;
    double   *pd, *quads, *xfs, *mats, *lights;
    float    *node_d;         /* the C BVH's float boxes as they are: root, then per quad */
    double   *leaf;           /* per BVH leaf slot: prim, kind, 0, a triangle's corners */
    uint32_t *node_u;
    double    view[VIEW_N];
    int32_t   cfg[CFG_N];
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

/* The arrays, in one zeroed block kept across renders (ARENA_FLAT: a frame's
 * fresh calloc'd pages had been 30 % of its page faults). */
static ut_status flatten(ut_context *ctx, ut__cl *cl, const ut_scene *sc,
                         const ut_render_opts *o, const ut__rt *rt, const ut__rview *v,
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
    sz[0] = np * PI_N * sizeof *f->pi;
    sz[1] = np * PD_N * sizeof *f->pd;
    sz[2] = NODE_D(rt->n_bvh4) * sizeof *f->node_d;
    sz[3] = NODE_U(rt->n_bvh4) * sizeof *f->node_u;
    sz[4] = (rt->n_quads ? rt->n_quads : 1) * 10 * sizeof *f->quads;
    sz[5] = (rt->n_xfs ? rt->n_xfs : 1) * XF_N * sizeof *f->xfs;
    sz[6] = (f->n_mats + 1) * MAT_N * sizeof *f->mats;
    sz[7] = (v->n_lights ? v->n_lights : 1) * LIGHT_N * sizeof *f->lights;
    sz[8] = np * LEAF_N * sizeof *f->leaf;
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
    for (i = 0; i < n; i++) {
        const ut__prim *p = &rt->prims[i];
        int32_t *pi = f->pi + i * PI_N;
        double *pd = f->pd + i * PD_N;
        int k;
        pi[PI_KIND] = p->kind;
        pi[PI_HAS_N] = p->has_n;
        pi[PI_FLIP] = p->flip_front;
        pi[PI_XF] = p->xf;
        /* trace.c: a material index outside the scene's is the default material, which
         * sits after the scene's */
        pi[PI_MAT] = p->material >= 0 && (size_t)p->material < f->n_mats ? p->material
                                                                          : (int32_t)f->n_mats;
        pi[PI_QUAD] = p->kind == UT__PRIM_QUADRIC ? p->quad : 0;
        pd[PD_SCALE] = p->scale;
        pd[PD_R0] = p->r0;
        pd[PD_R1] = p->r1;
        for (k = 0; k < 3; k++) {
            put3(pd + PD_P + 3 * k, p->p[k]);
            put3f(pd + PD_NRM + 3 * k, p->n[k]);
        }
        put3f(pd + PD_FRONT, p->front);
        put3f(pd + PD_BACK, p->back);
    }
    for (i = 0; rt->order && i < n; i++) {   /* leaf slots: one contiguous run per leaf */
        const ut__prim *p = &rt->prims[rt->order[i]];
        double *l = f->leaf + i * LEAF_N;
        int k;
        l[0] = rt->order[i];
        l[1] = p->kind;
        for (k = 0; k < 3 && p->kind == UT__PRIM_TRI; k++)
            put3(l + PD_P + 3 * k, p->p[k]);
        if (p->kind == UT__PRIM_SPHERE && p->xf < 0) {   /* world sphere: centre, radius */
            l[1] = LEAF_SPHERE;
            l[2] = p->r0;
            put3(l + PD_P, p->p[0]);
        }
    }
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
            f->node_d[6 + 24 * i + (size_t)k] = q->b[k / 4][k % 4];
        for (k = 0; k < 4; k++) {
            f->node_u[2 + 8 * i + (size_t)k] = q->ref[k];
            f->node_u[2 + 8 * i + 4 + (size_t)k] = q->count[k];
        }
    }
    for (i = 0; i < rt->n_quads; i++)
        memcpy(f->quads + 10 * i, rt->quads[i].q, 10 * sizeof(double));
    for (i = 0; i < rt->n_xfs; i++)
        for (r = 0; r < 4; r++)
            for (c = 0; c < 4; c++) {
                f->xfs[XF_N * i + 4 * r + c] = rt->xfs[i].fwd.m[r][c];
                f->xfs[XF_N * i + 16 + 4 * r + c] = rt->xfs[i].inv.m[r][c];
            }
    for (i = 0; i <= f->n_mats; i++) {      /* the records of src/shade/phong.h */
        ut_material m = i < f->n_mats ? sc->materials[i] : ut_material_default();
        ut__material_pack(&m, f->mats + MAT_N * i);
    }
    for (i = 0; i < v->n_lights; i++)
        ut__light_pack(&v->lights[i], f->lights + LIGHT_N * i);
    put3(f->view + V_FROM, v->from);
    put3(f->view + V_FWD, v->fwd);
    put3(f->view + V_RIGHT, v->right);
    put3(f->view + V_UP, v->up);
    f->view[V_TAN_H] = v->tan_h;
    f->view[V_ASPECT] = v->aspect;
    f->view[V_HALF_H] = v->half_h;
    f->view[V_HITHER] = v->hither;
    f->view[V_YON] = v->yon;
    put3(f->view + V_BG, v->bg);
    f->view[V_AMBIENT] = v->ambient;
    f->cfg[C_WIDTH] = o->width;
    f->cfg[C_HEIGHT] = o->height;
    f->cfg[C_SS] = o->supersample;
    f->cfg[C_SPD] = o->spd;
    f->cfg[C_DEPTH] = o->depth;
    f->cfg[C_MODEL] = (int32_t)o->lighting;
    f->cfg[C_ORTHO] = v->ortho;
    f->cfg[C_NLIGHTS] = (int32_t)v->n_lights;
    f->cfg[C_NNODES] = (int32_t)rt->n_nodes;
    f->cfg[C_ROW] = o->spd ? o->width + 1 : o->width;
    f->cfg[C_ITEMS] = f->cfg[C_ROW] * (o->spd ? o->height + 1 : o->height);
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

ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                            ut_image *img, ut_render_stats *stats)
{
    ut__cl *cl = NULL;
    ut__cl_times tm;
    ut__rt rt;
    ut__rview v;
    flat f;
    cl_program prog;
    cl_kernel kern = NULL;
    cl_mem buf[BUF_N];
    ut_status st;
    double t0 = ut__now_ms(), t1, t;
    float *rgb = NULL;
    cl_ulong *counts = NULL;
    cl_int *next = NULL;
    size_t n_items, n_slots, i, first, n_runs, per_run, sizes[BUF_N], units = 0, run;
    bool blocks;
    int tess = o->tess ? o->tess : 16, k;
    memset(&tm, 0, sizeof tm);
    memset(&f, 0, sizeof f);
    memset(buf, 0, sizeof buf);
    memset(&rt, 0, sizeof rt);
    if ((st = ut__cl_acquire(ctx, o->cl_device, &cl)) != UT_OK)
        return st;
    if (!ut__cl_fp64(cl))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --mode ray needs double precision "
                        "(cl_khr_fp64), which the OpenCL device '%s' lacks",
                        ut__cl_device_name(cl));
    stats->engine = ut__cl_device_name(cl);
    if ((st = ut__cl_program(ctx, cl, UT__CL_PROG_RAY, &prog, &tm)) != UT_OK)
        return st;
    if ((st = ut__rview_setup(ctx, sc, o, &v)) != UT_OK)
        goto done;
    if ((st = ut__rt_build(ctx, sc, tess, UT_ACCEL_BVH, &rt)) != UT_OK)
        goto done;
    if ((st = flatten(ctx, cl, sc, o, &rt, &v, &f)) != UT_OK)
        goto done;
    n_items = (size_t)f.cfg[C_ITEMS];
    n_runs = (n_items + CHUNK_ITEMS - 1) / CHUNK_ITEMS;
    per_run = ((n_items + n_runs - 1) / n_runs + LOCAL - 1) / LOCAL * LOCAL;
    /* CPU devices: one work-item per compute unit taking blocks of items from a counter
     * (ut_k_ray_trace_blocks), counters summed per work-item and enqueue; others: one
     * work-item per item, counters summed per work-group (ut_k_ray_trace) */
    blocks = ut__cl_is_cpu(cl);
    units = ut__cl_units(cl);
    n_slots = blocks ? n_runs * units : (n_items + LOCAL - 1) / LOCAL;
    /* kept across renders (no fresh pages to fault in each frame); every item writes its
     * colour and every group or work-item its counters, so neither needs clearing */
    rgb = n_items <= SIZE_MAX / (3 * sizeof *rgb)
              ? ut__cl_arena(ctx, cl, ARENA_RGB, n_items * 3 * sizeof *rgb) : NULL;
    counts = n_slots <= SIZE_MAX / (K_N * sizeof *counts)
                 ? ut__cl_arena(ctx, cl, ARENA_COUNTS, n_slots * K_N * sizeof *counts)
                 : NULL;
    if (blocks)
        next = ut__calloc(ctx, n_runs, sizeof *next);  /* one counter per enqueue, from 0 */
    if (!rgb || !counts || (blocks && !next)) {
        st = ut__nomem(ctx, "the OpenCL ray tracer's output");
        goto done;
    }
    if ((st = ut__cl_kernel(ctx, cl, prog, blocks ? "ut_k_ray_trace_blocks" : "ut_k_ray_trace",
                            &kern)) != UT_OK)
        goto done;
    t1 = ut__now_ms();
    stats->setup_ms = t1 - t0 - tm.build_ms;   /* the build is reported on its own */
    {
        /* every buffer over its host array (USE_HOST_PTR): no copy on a CPU device, and
         * the output read back by mapping (read_back) */
        const void *host[BUF_N] = { f.pi, f.pd, f.node_d, f.node_u, f.leaf, f.quads, f.xfs,
                                    f.mats, f.lights, f.view, f.cfg, rgb, counts, next };
        size_t np = rt.n_prims ? rt.n_prims : 1;
        sizes[BUF_PI] = np * PI_N * sizeof *f.pi;
        sizes[BUF_PD] = np * PD_N * sizeof *f.pd;
        sizes[BUF_NODE_D] = NODE_D(rt.n_bvh4) * sizeof *f.node_d;
        sizes[BUF_NODE_U] = NODE_U(rt.n_bvh4) * sizeof *f.node_u;
        sizes[BUF_ORDER] = rt.order ? rt.n_prims * LEAF_N * sizeof *f.leaf : 0;
        sizes[BUF_QUADS] = (rt.n_quads ? rt.n_quads : 1) * 10 * sizeof *f.quads;
        sizes[BUF_XFS] = (rt.n_xfs ? rt.n_xfs : 1) * XF_N * sizeof *f.xfs;
        sizes[BUF_MATS] = (f.n_mats + 1) * MAT_N * sizeof *f.mats;
        sizes[BUF_LIGHTS] = (v.n_lights ? v.n_lights : 1) * LIGHT_N * sizeof *f.lights;
        sizes[BUF_VIEW] = sizeof f.view;
        sizes[BUF_CFG] = sizeof f.cfg;
        sizes[BUF_RGB] = n_items * 3 * sizeof *rgb;
        sizes[BUF_COUNTS] = n_slots * K_N * sizeof *counts;
        sizes[BUF_NEXT] = n_runs * sizeof *next;
        for (k = 0; k < (blocks ? BUF_N : BUF_NEXT); k++) {
            cl_mem_flags fl = (k == BUF_NEXT ? CL_MEM_READ_WRITE
                               : k >= BUF_RGB ? CL_MEM_WRITE_ONLY : CL_MEM_READ_ONLY) |
                              CL_MEM_USE_HOST_PTR;
            if ((st = ut__cl_buffer(ctx, cl, fl, sizes[k], host[k], &buf[k],
                                    &tm.upload_ms)) != UT_OK)
                goto done;
        }
    }
    for (k = 0; k <= BUF_CFG; k++)
        if ((st = ut__cl_check(ctx, clSetKernelArg(kern, (cl_uint)k, sizeof buf[k], &buf[k]),
                               "clSetKernelArg")) != UT_OK)
            goto done;
    if ((st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_RGB, sizeof buf[BUF_RGB],
                                               &buf[BUF_RGB]), "clSetKernelArg(rgb)")) != UT_OK ||
        (st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_COUNTS, sizeof buf[BUF_COUNTS],
                                               &buf[BUF_COUNTS]), "clSetKernelArg(counts)"))
            != UT_OK)
        goto done;
    if (blocks) {
        cl_int a_block = BLOCK;
        if ((st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_NEXT, sizeof buf[BUF_NEXT],
                                                   &buf[BUF_NEXT]), "clSetKernelArg(next)"))
                != UT_OK ||
            (st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_BLOCK, sizeof a_block, &a_block),
                               "clSetKernelArg(block)")) != UT_OK)
            goto done;
    } else if ((st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_SCRATCH,
                                                      LOCAL * K_N * sizeof(cl_uint), NULL),
                                  "clSetKernelArg(scratch)")) != UT_OK) {
        goto done;
    }
    if (o->progress)
        o->progress(o->progress_user, 0.1);
    for (first = 0, run = 0; first < n_items; first += per_run, run++) {
        cl_int a_first = (cl_int)first, a_run = (cl_int)run;
        cl_int a_count = (cl_int)(n_items - first < per_run ? n_items - first : per_run);
        size_t global = blocks ? units : ((size_t)a_count + LOCAL - 1) / LOCAL * LOCAL;
        size_t local = blocks ? 1 : LOCAL;
        t = ut__now_ms();
        if ((st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_FIRST, sizeof a_first, &a_first),
                               "clSetKernelArg(first)")) != UT_OK ||
            (st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_COUNT, sizeof a_count, &a_count),
                               "clSetKernelArg(count)")) != UT_OK ||
            (blocks && (st = ut__cl_check(ctx, clSetKernelArg(kern, ARG_RUN, sizeof a_run,
                                                              &a_run),
                                          "clSetKernelArg(run)")) != UT_OK) ||
            (st = ut__cl_check(ctx, clEnqueueNDRangeKernel(ut__cl_queue(cl), kern, 1, NULL,
                                                           &global, &local, 0, NULL, NULL),
                               "clEnqueueNDRangeKernel(ut_k_ray_trace)")) != UT_OK ||
            (st = ut__cl_check(ctx, clFinish(ut__cl_queue(cl)), "clFinish")) != UT_OK)
            goto done;
        tm.kernel_ms += ut__now_ms() - t;
        if (o->progress)
            o->progress(o->progress_user,
                        0.1 + 0.85 * (double)(first + (size_t)a_count) / (double)n_items);
    }
    t = ut__now_ms();
    if ((st = read_back(ctx, cl, buf[BUF_RGB], sizes[BUF_RGB], rgb)) != UT_OK ||
        (st = read_back(ctx, cl, buf[BUF_COUNTS], sizes[BUF_COUNTS], counts)) != UT_OK)
        goto done;
    tm.download_ms += ut__now_ms() - t;
    if ((st = ut__ray_finish(ctx, o, rgb, img)) != UT_OK)
        goto done;
    stats->render_ms = ut__now_ms() - t1;
    for (i = 0; i < n_slots; i++) {
        const cl_ulong *c = counts + K_N * i;
        stats->rays_eye += c[K_EYE];
        stats->rays_eye_hit += c[K_EYE_HIT];
        stats->rays_reflect += c[K_REFLECT];
        stats->rays_refract += c[K_REFRACT];
        stats->rays_shadow += c[K_SHADOW];
        stats->tests_triangle += c[K_TESTS + UT__PRIM_TRI];
        stats->tests_sphere += c[K_TESTS + UT__PRIM_SPHERE];
        stats->tests_cone += c[K_TESTS + UT__PRIM_CONE];
        stats->tests_quadric += c[K_TESTS + UT__PRIM_QUADRIC];
        stats->accel_node_tests += c[K_NODES];
    }
    for (i = 0; i < rt.n_prims; i++)
        stats->triangles_in += rt.prims[i].kind == UT__PRIM_TRI;
    stats->primitives = rt.n_prims;
    stats->accel_nodes = ut__bvh_size(&rt);
    stats->accel_bytes = rt.accel_bytes;
    stats->accel_build_ms = rt.build_ms;
    stats->bytes_allocated = rt.cap_prims * sizeof *rt.prims + rt.n_prims * sizeof *rt.box +
                             rt.cap_xfs * sizeof *rt.xfs + rt.accel_bytes;
    for (k = 0; k < (blocks ? BUF_N : BUF_NEXT); k++)
        stats->bytes_allocated += 2 * sizes[k];   /* the host array and the device buffer */
    stats->cl_build_ms = tm.build_ms;
    stats->cl_upload_ms = tm.upload_ms;
    stats->cl_kernel_ms = tm.kernel_ms;
    stats->cl_download_ms = tm.download_ms;
    stats->cl_cache = tm.cache;
done:
    for (k = 0; k < BUF_N; k++)
        ut__cl_release(&buf[k]);
    if (kern)
        clReleaseKernel(kern);
    ut__free(ctx, next);
    ut__rt_free(&rt);
    ut__rview_free(ctx, &v);
    return st;
}
#endif
