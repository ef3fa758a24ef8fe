/* src/cl/cl_raster.c: the Z-buffer kernels' host side (kernels/zbuf.cl; docs/opencl.md).
 * The C rasterizer's own setups and band bins (ut__raster_prepare_*) go to the device; the
 * kernels draw the bands in chunks small enough that the sample scratch stays under
 * CHUNK_BYTES, the host sums the per-work-item counters, reads the image back, and applies
 * the whole-pixel blurs with the C path's ut__resolve_blur. */
#include "cl.h"
#include "zbuf_abi.h"
#include "../raster/raster.h"
#include "../raster/edges.h"
#include "../core/image_impl.h"
#include <stddef.h>
#include <string.h>

#ifndef UT_HAVE_CL
ut_status ut__cl_raster_draw(ut_context *ctx, int cl_device, bool fixed,
                             const ut__raster_desc *d, const ut__rtri *tris, size_t n_tris,
                             float *out, ut__raster_counts *counts, const ut__cl_shading *sh,
                             ut__cl_times *times, const char **device)
{
    ut__cl *cl;
    (void)fixed; (void)d; (void)tris; (void)n_tris; (void)out; (void)counts; (void)sh;
    (void)times; (void)device;
    return ut__cl_acquire(ctx, cl_device, &cl);
}
#else

/* the float kernel reads ut__rtri as the words of src/raster/records.h */
typedef char rtri_is_its_words[sizeof(ut__rtri) == UT_RT_N * 4 &&
                               offsetof(ut__rtri, v[1]) == UT_RT_VERT * 4 &&
                               offsetof(ut__rtri, rgba) == UT_RT_RGBA * 4 &&
                               offsetof(ut__rtri, prim) == UT_RT_PRIM * 4 ? 1 : -1];
/* the fixed kernel's lighting tables are src/shade/fixed.h's, counted in its order */
typedef char ops_in_order[UT_ZB_C_ADD - UT_ZB_C_MUL == UT_OPS_ADD - UT_OPS_MUL &&
                          UT_ZB_C_LOOK - UT_ZB_C_MUL == UT_OPS_LOOK - UT_OPS_MUL ? 1 : -1];

#define CHUNK_BYTES ((size_t)64 << 20)   /* sample scratch of one enqueue */

typedef struct bufs {
    cl_mem rec, bins, bin_start, lh, coef, pow, env, mats, lights, out, out8, counts, order;
    cl_mem boxes, next;
} bufs;

static void release_all(bufs *b)
{
    ut__cl_release(&b->rec);
    ut__cl_release(&b->bins);
    ut__cl_release(&b->bin_start);
    ut__cl_release(&b->order);
    ut__cl_release(&b->boxes);
    ut__cl_release(&b->lh);
    ut__cl_release(&b->coef);
    ut__cl_release(&b->pow);
    ut__cl_release(&b->env);
    ut__cl_release(&b->mats);
    ut__cl_release(&b->lights);
    ut__cl_release(&b->out);
    ut__cl_release(&b->out8);
    ut__cl_release(&b->counts);
    ut__cl_release(&b->next);
}

/* The bands in the order they are taken: bit-reversed (0, n/2, n/4, 3n/4, ... for n a
 * power of two; others skipped).  A scheduler that deals each thread a contiguous run of
 * work-groups (PoCL's) would give a scene's busy middle rows to one thread in band order;
 * spread, every run gets its share.  CPU devices' work-items take bands from a counter in
 * this order. */
static void band_order(uint32_t *order, int n)
{
    int bits = 0, v, k = 0;
    while ((1 << bits) < n)
        bits++;
    for (v = 0; v < (1 << bits); v++) {
        int r = 0, b;
        for (b = 0; b < bits; b++)
            r |= ((v >> b) & 1) << (bits - 1 - b);
        if (r < n)
            order[k++] = (uint32_t)r;
    }
}

#define ARG(i, v) \
    (err == CL_SUCCESS ? (err = clSetKernelArg(j->k, (i), sizeof(v), &(v))) : err)
/* the common arguments have the same index in both kernels */
typedef char common_args_match[(int)UT_ZB_FIXED_GROUPS == (int)UT_ZB_FLOAT_GROUPS &&
                               (int)UT_ZB_FIXED_CLIP == (int)UT_ZB_FLOAT_CLIP &&
                               (int)UT_ZB_FIXED_OUT == (int)UT_ZB_FLOAT_OUT ? 1 : -1];

/* One draw: the inputs, the device state and what is sized from them. */
typedef struct job {
    ut_context            *ctx;
    ut__cl                *cl;
    bool                   fixed;
    const ut__raster_desc *d;
    const ut__rtri        *tris;
    size_t                 n_tris;
    const ut__cl_shading  *sh;
    ut__cl_times          *times;
    cl_kernel              k;
    cl_mem                 col, dep;      /* sample scratch kept by cl */
    ut__raster_prep        p;
    bufs                   b;
    uint32_t              *bstart, *order;
    int32_t               *lh, *zeros;
    uint64_t              *cnt;
    void                  *img, *direct;  /* a host copy of the image; where it is written */
    size_t                 out_bytes, n_px, local, chunk, slots, items, scratch;
    int                    flags;
    cl_int4                clip;          /* the scissor's pixels (ut__raster_clip) */
    int                    n_draw;        /* the bands drawn: those the scissor's rows meet */
} job;

/* The descriptions the kernels draw. */
static ut_status supported(ut_context *ctx, bool fixed, const ut__raster_desc *d,
                           size_t n_tris, const float *out, const ut__cl_shading *sh)
{
    if (n_tris >= UINT32_MAX || d->interleave != UT__IL_BANDS || d->span ||
        (d->shade && !(sh && sh->phong)) || d->ss < 1 || d->ss > 16 || (!out && !d->out_u8))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl: the Z-buffer kernels draw "
                        "bands of triangles with flat, gouraud or phong shading only");
    if (fixed && (d->color_attr && d->interp != UT__INTERP_AFFINE))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--path fixed interpolates colours "
                        "screen-affine only");
    return UT_OK;
}

static int zbuf_flags(bool fixed, const ut__raster_desc *d)
{
    int flags = (d->depth_test ? UT_ZB_F_DEPTH_TEST : 0) |
                (d->tris_depth_only ? UT_ZB_F_DEPTH_ONLY : 0);
    if (fixed) {
        bool gouraud = d->color_attr || (d->lightfx && d->fixed_light == UT__FL_GOURAUD);
        flags |= gouraud ? UT_ZB_F_GOURAUD : 0;
        flags |= d->lightfx && d->fixed_light == UT__FL_PHONG ? UT_ZB_F_PHONG : 0;
    } else {
        flags |= d->color_attr ? UT_ZB_F_GOURAUD : 0;
        flags |= d->shade ? UT_ZB_F_PHONG : 0;
        flags |= d->interp == UT__INTERP_PERSPECTIVE ? UT_ZB_F_PERSPECTIVE : 0;
    }
    return flags | (int)d->filter << UT_ZB_F_FILTER_SHIFT;
}

/* The C rasterizer's setups (fixed: into records kept across renders, no page faults on
 * the next frame; float: the kernel reads the triangles themselves) and bins, the bins'
 * starts and the order of the bands the scissor's rows meet, as 32-bit words. */
static ut_status prepare(job *j)
{
    ut_context *ctx = j->ctx;
    ut__raster_prep *p = &j->p;
    ut_status st;
    size_t i;
    int first;
    if (j->fixed) {
        p->rec_cap = (j->n_tris ? j->n_tris : 1) * UT_FXR_N * sizeof(int64_t);
        p->rec = ut__cl_arena(ctx, j->cl, 0, p->rec_cap);
        if (!p->rec)
            p->rec_cap = 0;
    }
    st = j->fixed ? ut__raster_prepare_fixed(ctx, j->d, j->tris, j->n_tris, p)
                  : ut__raster_prepare_float(ctx, j->d, j->tris, j->n_tris, p);
    if (st != UT_OK)
        return st;
    if (p->bin_start[p->n_bands] >= UINT32_MAX)
        return ut__fail(ctx, UT_ERR_RANGE, "--engine cl: more than 2^32 binned triangles");
    if (!(j->bstart = ut__alloc_array(ctx, (size_t)p->n_bands + 1, sizeof *j->bstart)) ||
        !(j->order = ut__alloc_array(ctx, (size_t)p->n_bands, sizeof *j->order)))
        return ut__nomem(ctx, "the OpenCL bins");
    for (i = 0; i <= (size_t)p->n_bands; i++)
        j->bstart[i] = (uint32_t)p->bin_start[i];
    first = j->clip.s[1] / UT_BAND_ROWS;
    j->n_draw = (j->clip.s[3] + UT_BAND_ROWS - 1) / UT_BAND_ROWS - first;
    band_order(j->order, j->n_draw);
    for (i = 0; i < (size_t)j->n_draw; i++)
        j->order[i] += (uint32_t)first;
    return UT_OK;
}

/* The kernel: on CPU devices one work-item per compute unit, each drawing whole bands (the
 * C loop, each triangle read once; the variant without the barrier, which PoCL compiles
 * into plain loops) that it takes from a counter; others a work-group per band, an item
 * per sample row. */
static ut_status kernel(job *j, cl_program prog)
{
    size_t wg = 0;
    cl_int err;
    ut_status st;
    j->local = ut__cl_is_cpu(j->cl) ? 1 : (size_t)UT_BAND_ROWS * (size_t)j->d->ss;
    if ((st = ut__cl_kernel(j->ctx, j->cl, prog,
                            j->local == 1 ? (j->fixed ? "ut_zbuf_fixed1" : "ut_zbuf_float1")
                                          : (j->fixed ? "ut_zbuf_fixed" : "ut_zbuf_float"),
                            &j->k)) != UT_OK)
        return st;
    err = clGetKernelWorkGroupInfo(j->k, ut__cl_device(j->cl), CL_KERNEL_WORK_GROUP_SIZE,
                                   sizeof wg, &wg, NULL);
    if ((st = ut__cl_check(j->ctx, err, "clGetKernelWorkGroupInfo")) != UT_OK)
        return st;
    if (wg < j->local)
        return ut__fail(j->ctx, UT_ERR_UNSUPPORTED, "--engine cl: --ss %d needs work-groups "
                        "of %lu items, the device allows %lu: use a smaller --ss", j->d->ss,
                        (unsigned long)j->local, (unsigned long)wg);
    return UT_OK;
}

/* The triangles, bins and band order on the device. */
static ut_status upload_inputs(job *j)
{
    ut_context *ctx = j->ctx;
    ut__cl *cl = j->cl;
    const ut__raster_prep *p = &j->p;
    double *up = &j->times->upload_ms;
    cl_mem_flags host = CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR;
    ut_status st;
    if ((st = ut__cl_buffer(ctx, cl, host,
                            j->fixed ? j->n_tris * UT_FXR_N * sizeof(int64_t)
                                     : j->n_tris * sizeof *j->tris,
                            j->fixed ? p->rec : (const void *)j->tris, &j->b.rec, up)) !=
            UT_OK ||
        (st = ut__cl_buffer(ctx, cl, host, p->bin_start[p->n_bands] * 4, p->bin_tris,
                            &j->b.bins, up)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, ((size_t)p->n_bands + 1) * 4, j->bstart,
                            &j->b.bin_start, up)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, (size_t)p->n_bands * 4, j->order,
                            &j->b.order, up)) != UT_OK)
        return st;
    if (!j->fixed)
        st = ut__cl_buffer(ctx, cl, host, (j->n_tris ? j->n_tris : 1) * 4 * sizeof *p->boxes,
                           p->boxes, &j->b.boxes, up);
    return st;
}

/* The fixed path's lighting tables (src/shade/fixed.h), or the float path's shading header
 * (zbuf_abi.h), materials and lights. */
static ut_status upload_shading(job *j)
{
    ut_context *ctx = j->ctx;
    ut__cl *cl = j->cl;
    double *up = &j->times->upload_ms;
    ut_status st;
    if (j->fixed) {
        const ut__lightfx *lf = j->d->lightfx;
        size_t nh = UT_LFX_H_N;
        if (!(j->lh = ut__calloc(ctx, nh, sizeof *j->lh)))
            return ut__nomem(ctx, "the OpenCL lighting header");
        if (lf)
            memcpy(j->lh, lf->hdr, sizeof lf->hdr);
        if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, nh * 4, j->lh, &j->b.lh, up)) !=
                UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, lf ? lf->n_mat * UT_LFX_COEF * 4 : 4,
                                lf ? lf->coef : NULL, &j->b.coef, up)) != UT_OK)
            return st;
        return ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY,
                             lf ? lf->n_mat * (UT_LFX_POW + 1) * 2 : 2, lf ? lf->pow : NULL,
                             &j->b.pow, up);
    } else {
        const ut__cl_shading *sh = j->sh;
        bool ph = sh && sh->phong;
        size_t nm = ph ? sh->env->n_materials + 1 : 1, nl = ph ? sh->env->n_lights : 0;
        double ev[UT_ZB_EV_N];
        memset(ev, 0, sizeof ev);
        if (ph) {
            ev[UT_ZB_EV_ORTHO] = sh->ortho;
            ev[UT_ZB_EV_EYE] = sh->eye.x;
            ev[UT_ZB_EV_EYE + 1] = sh->eye.y;
            ev[UT_ZB_EV_EYE + 2] = sh->eye.z;
            ev[UT_ZB_EV_VIEW] = sh->view_dir.x;
            ev[UT_ZB_EV_VIEW + 1] = sh->view_dir.y;
            ev[UT_ZB_EV_VIEW + 2] = sh->view_dir.z;
            ev[UT_ZB_EV_AMB] = sh->env->ambient;
            ev[UT_ZB_EV_MODEL] = (double)sh->env->model;
            ev[UT_ZB_EV_NL] = (double)nl;
            ev[UT_ZB_EV_NMAT] = (double)sh->env->n_materials;
        }
        if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, UT_ZB_EV_N * 8, ph ? ev : NULL,
                                &j->b.env, up)) != UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, nm * UT_MT_N * 8,
                                ph ? sh->env->materials : NULL, &j->b.mats, up)) != UT_OK)
            return st;
        return ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, (nl ? nl : 1) * UT_LT_N * 8,
                             nl ? sh->env->lights : NULL, &j->b.lights, up);
    }
}

/* The outputs and the scratch, in chunks of bands whose samples fit CHUNK_BYTES. */
static ut_status outputs(job *j, float *out)
{
    ut_context *ctx = j->ctx;
    const ut__raster_desc *d = j->d;
    int n_bands = j->n_draw;
    size_t W = (size_t)d->w * (size_t)d->ss;
    size_t slot = (size_t)UT_BAND_ROWS * (size_t)d->ss * W;    /* samples of one band */
    size_t per_band = slot * (j->fixed ? 4 + 4 : 16 + 4);
    ut_status st;
    j->chunk = CHUNK_BYTES / per_band;
    if (j->chunk < 1)
        j->chunk = 1;
    if (j->chunk > (size_t)n_bands)
        j->chunk = (size_t)n_bands;
    if (d->progress && j->chunk > (size_t)(n_bands + 7) / 8)   /* a progress line: 8 steps */
        j->chunk = (size_t)(n_bands + 7) / 8;
    /* bands drawn at once: CPU devices run one item per slot (no more items than the
     * enqueue's bands, nor than compute units), each with its own band of scratch */
    j->slots = j->local == 1 && ut__cl_units(j->cl) < j->chunk ? ut__cl_units(j->cl) : j->chunk;
    j->items = j->local == 1 ? j->slots : j->chunk * j->local;
    j->scratch = j->slots * per_band;
    /* the image: straight into the caller's bytes (fixed, or float with RGBA8 out only) or
     * floats (float path), else a host copy converted afterwards */
    if (d->out_u8 && (j->fixed || !out)) {
        j->direct = d->out_u8;
        j->out_bytes = j->n_px * 4;
        j->flags |= j->fixed ? 0 : UT_ZB_F_OUT8;
    } else if (!j->fixed) {
        j->direct = out;
        j->out_bytes = j->n_px * 16;
    } else if (!(j->img = ut__alloc_array(ctx, j->n_px, 4))) {
        return ut__nomem(ctx, "the OpenCL read-back buffers");
    } else {
        j->direct = j->img;
        j->out_bytes = j->n_px * 4;
    }
    if ((st = ut__cl_buffer(ctx, j->cl, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR, j->out_bytes,
                            j->direct, &j->b.out, NULL)) != UT_OK ||
        (st = ut__cl_buffer(ctx, j->cl, CL_MEM_WRITE_ONLY, 4, NULL, &j->b.out8, NULL)) !=
            UT_OK ||
        (st = ut__cl_keep(ctx, j->cl, 0, j->slots * slot * (j->fixed ? 4 : 16), &j->col)) !=
            UT_OK ||
        (st = ut__cl_keep(ctx, j->cl, 1, j->slots * slot * 4, &j->dep)) != UT_OK ||
        (st = ut__cl_buffer(ctx, j->cl, CL_MEM_WRITE_ONLY, j->items * UT_ZB_C_N * 8, NULL,
                            &j->b.counts, NULL)) != UT_OK)
        return st;
    if (!(j->cnt = ut__alloc_array(ctx, j->items * UT_ZB_C_N, sizeof *j->cnt)) ||
        !(j->zeros = ut__calloc(ctx, (size_t)n_bands, sizeof *j->zeros)))
        return ut__nomem(ctx, "the OpenCL read-back buffers");
    /* the band counters, one per enqueue (at its first band), from 0 */
    return ut__cl_buffer(ctx, j->cl, CL_MEM_READ_WRITE, (size_t)n_bands * sizeof *j->zeros,
                         j->zeros, &j->b.next, &j->times->upload_ms);
}

/* The arguments but the enqueue's band and count: those common to both paths
 * (src/cl/zbuf_abi.h) at the same indices, then each path's own. */
static ut_status set_args(job *j)
{
    const ut__raster_desc *d = j->d;
    bufs *b = &j->b;
    cl_int err = CL_SUCCESS;
    int c, na = d->n_attr, S = d->subpixel_bits ? d->subpixel_bits : 8;
    int zbits = d->zbits ? d->zbits : 24;
    ARG(UT_ZB_FIXED_TRIS, b->rec); ARG(UT_ZB_FIXED_BINS, b->bins);
    ARG(UT_ZB_FIXED_BIN_START, b->bin_start); ARG(UT_ZB_FIXED_W, d->w);
    ARG(UT_ZB_FIXED_H, d->h); ARG(UT_ZB_FIXED_SS, d->ss); ARG(UT_ZB_FIXED_FLAGS, j->flags);
    ARG(UT_ZB_FIXED_COL, j->col); ARG(UT_ZB_FIXED_DEP, j->dep);
    ARG(UT_ZB_FIXED_COUNTS, b->counts); ARG(UT_ZB_FIXED_ORDER, b->order);
    ARG(UT_ZB_FIXED_NEXT, b->next); ARG(UT_ZB_FIXED_CLIP, j->clip);
    if (j->fixed) {
        cl_uint bg = 0;
        for (c = 0; c < 4; c++)
            bg |= (cl_uint)ut__unorm8(d->background[c]) << (8 * c);
        ARG(UT_ZB_FIXED_BG, bg); ARG(UT_ZB_FIXED_OUT, b->out); ARG(UT_ZB_FIXED_SUBPIXEL, S);
        ARG(UT_ZB_FIXED_ZBITS, zbits); ARG(UT_ZB_FIXED_LH, b->lh);
        ARG(UT_ZB_FIXED_COEF, b->coef); ARG(UT_ZB_FIXED_POW, b->pow);
    } else {
        cl_float4 bg;
        /* with UT_ZB_F_OUT8 the image is bytes, in OUT8; OUT is then the dummy */
        cl_mem img_f = (j->flags & UT_ZB_F_OUT8) ? b->out8 : b->out;
        cl_mem img_8 = (j->flags & UT_ZB_F_OUT8) ? b->out : b->out8;
        for (c = 0; c < 4; c++)
            bg.s[c] = d->background[c];
        ARG(UT_ZB_FLOAT_BG, bg); ARG(UT_ZB_FLOAT_NA, na);
        ARG(UT_ZB_FLOAT_OUT, img_f); ARG(UT_ZB_FLOAT_OUT8, img_8);
        ARG(UT_ZB_FLOAT_ENV, b->env); ARG(UT_ZB_FLOAT_MATS, b->mats);
        ARG(UT_ZB_FLOAT_LIGHTS, b->lights); ARG(UT_ZB_FLOAT_BOXES, b->boxes);
    }
    return ut__cl_check(j->ctx, err, "clSetKernelArg (Z-buffer)");
}

/* The enqueues, a chunk of bands each, their counters summed into counts. */
static ut_status run(job *j, ut__raster_counts *counts)
{
    cl_command_queue q = ut__cl_queue(j->cl);
    int band0, n_bands = j->n_draw;
    ut_status st;
    for (band0 = 0; band0 < n_bands; band0 += (int)j->chunk) {
        size_t groups = (size_t)(n_bands - band0) < j->chunk ? (size_t)(n_bands - band0)
                                                             : j->chunk;
        size_t global = j->local == 1 ? j->slots : groups * j->local, i;
        cl_int n_groups = (cl_int)groups;
        double tk = ut__now_ms();
        if ((st = ut__cl_arg(j->ctx, j->k, UT_ZB_FIXED_BAND0, sizeof band0, &band0,
                             "band0")) != UT_OK ||
            (st = ut__cl_arg(j->ctx, j->k, UT_ZB_FIXED_GROUPS, sizeof n_groups, &n_groups,
                             "groups")) != UT_OK ||
            (st = ut__cl_check(j->ctx, clEnqueueNDRangeKernel(q, j->k, 1, NULL, &global,
                                                              &j->local, 0, NULL, NULL),
                               "clEnqueueNDRangeKernel (Z-buffer)")) != UT_OK ||
            (st = ut__cl_check(j->ctx, clFinish(q), "clFinish (Z-buffer)")) != UT_OK)
            return st;
        j->times->kernel_ms += ut__now_ms() - tk;
        tk = ut__now_ms();
        if ((st = ut__cl_check(j->ctx, clEnqueueReadBuffer(q, j->b.counts, CL_TRUE, 0,
                                                           global * UT_ZB_C_N * 8, j->cnt, 0,
                                                           NULL, NULL),
                               "clEnqueueReadBuffer (counters)")) != UT_OK)
            return st;
        j->times->download_ms += ut__now_ms() - tk;
        for (i = 0; i < global; i++) {
            const uint64_t *c = j->cnt + i * UT_ZB_C_N;
            counts->pixels_shaded += c[UT_ZB_C_SHADED];
            counts->depth_tests += c[UT_ZB_C_TESTS];
            counts->depth_passes += c[UT_ZB_C_PASSES];
            counts->ops[UT_OPS_MUL] += c[UT_ZB_C_MUL];
            counts->ops[UT_OPS_ADD] += c[UT_ZB_C_ADD];
            counts->ops[UT_OPS_LOOK] += c[UT_ZB_C_LOOK];
        }
        if (j->d->progress)
            j->d->progress(j->d->progress_user, (size_t)band0 + groups, (size_t)n_bands);
    }
    return UT_OK;
}

/* The device's writes to the image made visible in host memory: mapped (no copy on CPU
 * devices; a driver that maps a copy of its own is copied from). */
static ut_status read_image(job *j)
{
    cl_command_queue q = ut__cl_queue(j->cl);
    double tk = ut__now_ms();
    cl_int err;
    ut_status st;
    void *m = clEnqueueMapBuffer(q, j->b.out, CL_TRUE, CL_MAP_READ, 0, j->out_bytes, 0, NULL,
                                 NULL, &err);
    if ((st = ut__cl_check(j->ctx, err, "clEnqueueMapBuffer (image)")) != UT_OK)
        return st;
    if (m != j->direct)
        memcpy(j->direct, m, j->out_bytes);
    if ((st = ut__cl_check(j->ctx, clEnqueueUnmapMemObject(q, j->b.out, m, 0, NULL, NULL),
                           "clEnqueueUnmapMemObject (image)")) != UT_OK ||
        (st = ut__cl_check(j->ctx, clFinish(q), "clFinish (image)")) != UT_OK)
        return st;
    j->times->download_ms += ut__now_ms() - tk;
    return UT_OK;
}

ut_status ut__cl_raster_draw(ut_context *ctx, int cl_device, bool fixed,
                             const ut__raster_desc *d, const ut__rtri *tris, size_t n_tris,
                             float *out, ut__raster_counts *counts, const ut__cl_shading *sh,
                             ut__cl_times *times, const char **device)
{
    job j;
    cl_program prog;
    ut_status st;
    size_t i;
    memset(&j, 0, sizeof j);
    memset(counts, 0, sizeof *counts);
    if ((st = supported(ctx, fixed, d, n_tris, out, sh)) != UT_OK ||
        (st = ut__cl_acquire(ctx, cl_device, &j.cl)) != UT_OK)
        return st;
    *device = ut__cl_device_name(j.cl);
    if (!fixed && !ut__cl_fp64(j.cl))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --path float needs double "
                        "precision on the device (cl_khr_fp64; %s has none): the float "
                        "path's exact edge functions are doubles; use --path fixed",
                        ut__cl_device_name(j.cl));
    if ((st = ut__cl_program(ctx, j.cl, UT__CL_PROG_ZBUF, &prog, times)) != UT_OK)
        return st;
    j.ctx = ctx;
    j.fixed = fixed;
    j.d = d;
    j.tris = tris;
    j.n_tris = n_tris;
    j.sh = sh;
    j.times = times;
    if (!ut__raster_clip_ok(d))
        return ut__fail(ctx, UT_ERR_RANGE, "--engine cl: the scissor is not a part of the "
                        "%d x %d frame", d->w, d->h);
    ut__raster_clip(d, &j.clip.s[0], &j.clip.s[1], &j.clip.s[2], &j.clip.s[3]);
    j.n_px = (size_t)(j.clip.s[2] - j.clip.s[0]) * (size_t)(j.clip.s[3] - j.clip.s[1]);
    j.flags = zbuf_flags(fixed, d);
    if ((st = prepare(&j)) == UT_OK) {
        counts->tris_degenerate = j.p.n_degenerate;
        memcpy(counts->ops, j.p.ops, sizeof counts->ops);
    }
    if (st == UT_OK && (st = kernel(&j, prog)) == UT_OK && (st = upload_inputs(&j)) == UT_OK &&
        (st = upload_shading(&j)) == UT_OK && (st = outputs(&j, out)) == UT_OK &&
        (st = set_args(&j)) == UT_OK && (st = run(&j, counts)) == UT_OK &&
        (st = read_image(&j)) == UT_OK) {
        if (fixed && out) {              /* fixed path into floats: bytes / 255 */
            const uint8_t *px = j.direct;
            for (i = 0; i < j.n_px * 4; i++)
                out[i] = (float)px[i] / 255.0f;
        } else if (!fixed && out && d->out_u8) {
            for (i = 0; i < j.n_px * 4; i++)
                d->out_u8[i] = ut__unorm8(out[i]);
        }
        if (ut__filter_blurs(d->filter) && out)
            st = ut__resolve_blur(ctx, j.clip.s[2] - j.clip.s[0], j.clip.s[3] - j.clip.s[1],
                                  d->filter, out);
        counts->scratch_bytes = j.p.bytes + j.scratch + (j.img ? j.n_px * 4 : 0);
    }
    if (j.k)
        clReleaseKernel(j.k);
    release_all(&j.b);
    ut__raster_prep_free(ctx, &j.p);
    ut__free(ctx, j.bstart);
    ut__free(ctx, j.order);
    ut__free(ctx, j.lh);
    ut__free(ctx, j.zeros);
    ut__free(ctx, j.cnt);
    ut__free(ctx, j.img);
    return st;
}
#endif
