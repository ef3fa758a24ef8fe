/* src/cl/cl_raster.c: the Z-buffer kernels' host side (kernels/zbuf.cl; docs/opencl.md).
 * The C rasterizer's own setups and band bins (ut__raster_prepare_*) go to the device; the
 * kernels draw the bands in chunks small enough that the sample scratch stays under
 * CHUNK_BYTES, the host sums the per-work-item counters, reads the image back, and applies
 * the tent filters with the C path's ut__resolve_tent. */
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
 * power of two; others skipped).  PoCL's scheduler deals each of its threads a contiguous
 * run of work-groups: in band order the teapot's busy middle rows fell to one thread
 * (2 threads drew 1.3-1.5 times as fast as one); spread, every run gets its share.  (On
 * CPU devices the items now take bands from a counter, this order.) */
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
    (err == CL_SUCCESS ? (err = clSetKernelArg(k, (i), sizeof(v), &(v))) : err)
/* the common arguments have the same index in both kernels */
typedef char common_args_match[(int)UT_ZB_FIXED_GROUPS == (int)UT_ZB_FLOAT_GROUPS &&
                               (int)UT_ZB_FIXED_OUT == (int)UT_ZB_FLOAT_OUT ? 1 : -1];

ut_status ut__cl_raster_draw(ut_context *ctx, int cl_device, bool fixed,
                             const ut__raster_desc *d, const ut__rtri *tris, size_t n_tris,
                             float *out, ut__raster_counts *counts, const ut__cl_shading *sh,
                             ut__cl_times *times, const char **device)
{
    ut__cl *cl;
    cl_program prog;
    cl_kernel k = NULL;
    cl_mem col = NULL, dep = NULL;           /* scratch kept by cl */
    cl_command_queue q;
    cl_int err = CL_SUCCESS;
    ut__raster_prep p;
    bufs b;
    ut_status st;
    uint32_t *bstart = NULL, *order = NULL;
    int32_t *lh = NULL, *zeros = NULL;
    uint64_t *cnt = NULL;
    void *img = NULL, *direct = NULL;
    size_t out_bytes = 0;
    size_t i, local, W, slot, px_bytes, per_band, chunk, n_px = (size_t)d->w * (size_t)d->h;
    size_t wg = 0, scratch = 0, slots, items, units;
    int flags = 0, band0, S, zbits, na = d->n_attr;
    memset(&p, 0, sizeof p);
    memset(&b, 0, sizeof b);
    memset(counts, 0, sizeof *counts);
    if (n_tris >= UINT32_MAX || d->interleave != UT__IL_BANDS || d->span ||
        (d->shade && !(sh && sh->phong)) || d->ss < 1 || d->ss > 16 || (!out && !d->out_u8))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl: the Z-buffer kernels draw "
                        "bands of triangles with flat, gouraud or phong shading only");
    if (fixed && (d->color_attr && d->interp != UT__INTERP_AFFINE))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--path fixed interpolates colours "
                        "screen-affine only");
    if ((st = ut__cl_acquire(ctx, cl_device, &cl)) != UT_OK)
        return st;
    *device = ut__cl_device_name(cl);
    if (!fixed && !ut__cl_fp64(cl))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --path float needs double "
                        "precision on the device (cl_khr_fp64; %s has none): the float "
                        "path's exact edge functions are doubles; use --path fixed",
                        ut__cl_device_name(cl));
    if ((st = ut__cl_program(ctx, cl, UT__CL_PROG_ZBUF, &prog, times)) != UT_OK)
        return st;
    q = ut__cl_queue(cl);
    S = d->subpixel_bits ? d->subpixel_bits : 8;
    zbits = d->zbits ? d->zbits : 24;
    /* fixed: records into memory kept across renders (no page faults on the next frame);
     * float: the kernel reads the triangles themselves */
    if (fixed) {
        p.rec_cap = (n_tris ? n_tris : 1) * UT_FXR_N * sizeof(int64_t);
        p.rec = ut__cl_arena(ctx, cl, 0, p.rec_cap);
        if (!p.rec)
            p.rec_cap = 0;
    }
    st = fixed ? ut__raster_prepare_fixed(ctx, d, tris, n_tris, &p)
               : ut__raster_prepare_float(ctx, d, tris, n_tris, &p);
    if (st != UT_OK)
        return st;
    counts->tris_degenerate = p.n_degenerate;
    memcpy(counts->ops, p.ops, sizeof counts->ops);
    if (p.bin_start[p.n_bands] >= UINT32_MAX) {
        st = ut__fail(ctx, UT_ERR_RANGE, "--engine cl: more than 2^32 binned triangles");
        goto done;
    }
    if (!(bstart = ut__alloc_array(ctx, (size_t)p.n_bands + 1, sizeof *bstart)) ||
        !(order = ut__alloc_array(ctx, (size_t)p.n_bands, sizeof *order))) {
        st = ut__nomem(ctx, "the OpenCL bins");
        goto done;
    }
    for (i = 0; i <= (size_t)p.n_bands; i++)
        bstart[i] = (uint32_t)p.bin_start[i];
    band_order(order, p.n_bands);
    flags =
        (d->depth_test ? UT_ZB_F_DEPTH_TEST : 0) | (d->tris_depth_only ? UT_ZB_F_DEPTH_ONLY : 0);
    if (fixed) {
        flags |= d->color_attr || (d->lightfx && d->fixed_light == UT__FL_GOURAUD) ? UT_ZB_F_GOURAUD
                                                                                    : 0;
        flags |= d->lightfx && d->fixed_light == UT__FL_PHONG ? UT_ZB_F_PHONG : 0;
    } else {
        flags |= d->color_attr ? UT_ZB_F_GOURAUD : 0;
        flags |= d->shade ? UT_ZB_F_PHONG : 0;
        flags |= d->interp == UT__INTERP_PERSPECTIVE ? UT_ZB_F_PERSPECTIVE : 0;
    }
    /* CPU devices: one work-item per compute unit, each drawing whole bands (the C loop,
     * each triangle read once; the kernel variant without the barrier, which PoCL compiles
     * into plain loops) that it takes from a counter; others: a work-group per band, an
     * item per sample row */
    local = ut__cl_is_cpu(cl) ? 1 : (size_t)UT_BAND_ROWS * (size_t)d->ss;
    units = ut__cl_units(cl);
    if ((st = ut__cl_kernel(ctx, cl, prog,
                            local == 1 ? (fixed ? "ut_zbuf_fixed1" : "ut_zbuf_float1")
                                       : (fixed ? "ut_zbuf_fixed" : "ut_zbuf_float"),
                            &k)) != UT_OK)
        goto done;
    err = clGetKernelWorkGroupInfo(k, ut__cl_device(cl), CL_KERNEL_WORK_GROUP_SIZE, sizeof wg,
                                   &wg, NULL);
    if ((st = ut__cl_check(ctx, err, "clGetKernelWorkGroupInfo")) != UT_OK)
        goto done;
    if (wg < local) {
        st = ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl: --ss %d needs work-groups of "
                      "%lu items, the device allows %lu: use a smaller --ss", d->ss,
                      (unsigned long)local, (unsigned long)wg);
        goto done;
    }
    /* inputs */
    if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR,
                            fixed ? n_tris * UT_FXR_N * sizeof(int64_t)
                                  : n_tris * sizeof *tris,
                            fixed ? p.rec : (const void *)tris, &b.rec,
                            &times->upload_ms)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR,
                            p.bin_start[p.n_bands] * 4, p.bin_tris,
                            &b.bins, &times->upload_ms)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, ((size_t)p.n_bands + 1) * 4, bstart,
                            &b.bin_start, &times->upload_ms)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, (size_t)p.n_bands * 4, order,
                            &b.order, &times->upload_ms)) != UT_OK ||
        (!fixed && (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR,
                                       (n_tris ? n_tris : 1) * 4 * sizeof *p.boxes, p.boxes,
                                       &b.boxes, &times->upload_ms)) != UT_OK))
        goto done;
    if (fixed) {
        const ut__lightfx *lf = d->lightfx;
        size_t nh = UT_LFX_H_N;
        if (!(lh = ut__calloc(ctx, nh, sizeof *lh))) {
            st = ut__nomem(ctx, "the OpenCL lighting header");
            goto done;
        }
        if (lf)
            memcpy(lh, lf->hdr, sizeof lf->hdr);
        if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, nh * 4, lh, &b.lh,
                                &times->upload_ms)) != UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY,
                                lf ? lf->n_mat * UT_LFX_COEF * 4 : 4,
                                lf ? lf->coef : NULL, &b.coef, &times->upload_ms)) != UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY,
                                lf ? lf->n_mat * (UT_LFX_POW + 1) * 2 : 2,
                                lf ? lf->pow : NULL, &b.pow, &times->upload_ms)) != UT_OK)
            goto done;
    } else {
        bool ph = sh && sh->phong;
        size_t nm = ph ? sh->env->n_materials + 1 : 1, nl = ph ? sh->env->n_lights : 0;
        double ev[UT_ZB_EV_N];
        memset(ev, 0, sizeof ev);
        if (ph) {                            /* the shading header (zbuf_abi.h) */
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
        if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, UT_ZB_EV_N * 8,
                                ph ? ev : NULL, &b.env, &times->upload_ms)) != UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, nm * UT_MT_N * 8,
                                ph ? sh->env->materials : NULL, &b.mats,
                                &times->upload_ms)) != UT_OK ||
            (st = ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, (nl ? nl : 1) * UT_LT_N * 8,
                                nl ? sh->env->lights : NULL, &b.lights,
                                &times->upload_ms)) != UT_OK)
            goto done;
    }
    /* outputs and scratch: chunks of bands whose samples fit CHUNK_BYTES */
    W = (size_t)d->w * (size_t)d->ss;
    slot = (size_t)UT_BAND_ROWS * (size_t)d->ss * W;     /* samples of one band */
    px_bytes = fixed ? 4 + 4 : 16 + 4;
    per_band = slot * px_bytes;
    chunk = CHUNK_BYTES / per_band;
    if (chunk < 1)
        chunk = 1;
    if (chunk > (size_t)p.n_bands)
        chunk = (size_t)p.n_bands;
    if (d->progress && chunk > (size_t)(p.n_bands + 7) / 8)   /* a progress line: up to 8 steps */
        chunk = (size_t)(p.n_bands + 7) / 8;
    /* bands drawn at once: CPU devices run one item per slot (no more items than the
     * enqueue's bands, nor than compute units), each with its own band of scratch */
    slots = local == 1 && units < chunk ? units : chunk;
    items = local == 1 ? slots : chunk * local;
    scratch = slots * per_band;
    /* the image: straight into the caller's bytes (fixed, or float with RGBA8 out only) or
     * floats (float path), else a host copy converted afterwards */
    if (d->out_u8 && (fixed || !out)) {
        direct = d->out_u8;
        out_bytes = n_px * 4;
        flags |= fixed ? 0 : UT_ZB_F_OUT8;
    } else if (!fixed) {
        direct = out;
        out_bytes = n_px * 16;
    } else if (!(img = ut__alloc_array(ctx, n_px, 4))) {
        st = ut__nomem(ctx, "the OpenCL read-back buffers");
        goto done;
    } else {
        direct = img;
        out_bytes = n_px * 4;
    }
    if ((st = ut__cl_buffer(ctx, cl, CL_MEM_WRITE_ONLY | CL_MEM_USE_HOST_PTR, out_bytes, direct,
                            &b.out, NULL)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_WRITE_ONLY, 4, NULL, &b.out8, NULL)) != UT_OK ||
        (st = ut__cl_keep(ctx, cl, 0, slots * slot * (fixed ? 4 : 16), &col)) != UT_OK ||
        (st = ut__cl_keep(ctx, cl, 1, slots * slot * 4, &dep)) != UT_OK ||
        (st = ut__cl_buffer(ctx, cl, CL_MEM_WRITE_ONLY, items * UT_ZB_C_N * 8, NULL,
                            &b.counts, NULL)) != UT_OK)
        goto done;
    if (!(cnt = ut__alloc_array(ctx, items * UT_ZB_C_N, sizeof *cnt)) ||
        !(zeros = ut__calloc(ctx, (size_t)p.n_bands, sizeof *zeros))) {
        st = ut__nomem(ctx, "the OpenCL read-back buffers");
        goto done;
    }
    /* the band counters, one per enqueue (at its first band), from 0 */
    if ((st = ut__cl_buffer(ctx, cl, CL_MEM_READ_WRITE, (size_t)p.n_bands * sizeof *zeros,
                            zeros, &b.next, &times->upload_ms)) != UT_OK)
        goto done;
    /* the arguments common to both paths (src/cl/zbuf_abi.h) at the same indices */
    ARG(UT_ZB_FIXED_TRIS, b.rec); ARG(UT_ZB_FIXED_BINS, b.bins);
    ARG(UT_ZB_FIXED_BIN_START, b.bin_start); ARG(UT_ZB_FIXED_W, d->w);
    ARG(UT_ZB_FIXED_H, d->h); ARG(UT_ZB_FIXED_SS, d->ss); ARG(UT_ZB_FIXED_FLAGS, flags);
    ARG(UT_ZB_FIXED_COL, col); ARG(UT_ZB_FIXED_DEP, dep);
    ARG(UT_ZB_FIXED_COUNTS, b.counts); ARG(UT_ZB_FIXED_ORDER, b.order);
    ARG(UT_ZB_FIXED_NEXT, b.next);
    if (fixed) {
        cl_uint bg = 0;
        int c;
        for (c = 0; c < 4; c++)
            bg |= (cl_uint)ut__unorm8(d->background[c]) << (8 * c);
        ARG(UT_ZB_FIXED_BG, bg); ARG(UT_ZB_FIXED_OUT, b.out); ARG(UT_ZB_FIXED_SUBPIXEL, S);
        ARG(UT_ZB_FIXED_ZBITS, zbits); ARG(UT_ZB_FIXED_LH, b.lh); ARG(UT_ZB_FIXED_COEF, b.coef);
        ARG(UT_ZB_FIXED_POW, b.pow);
    } else {
        cl_float4 bg;
        int c;
        cl_mem img_f, img_8;
        for (c = 0; c < 4; c++)
            bg.s[c] = d->background[c];
        ARG(UT_ZB_FLOAT_BG, bg); ARG(UT_ZB_FLOAT_NA, na);
        img_f = (flags & UT_ZB_F_OUT8) ? b.out8 : b.out;
        img_8 = (flags & UT_ZB_F_OUT8) ? b.out : b.out8;
        /* with UT_ZB_F_OUT8 the image is bytes, in OUT8; OUT is then the dummy */
        ARG(UT_ZB_FLOAT_OUT, img_f);
        ARG(UT_ZB_FLOAT_OUT8, img_8);
        ARG(UT_ZB_FLOAT_ENV, b.env); ARG(UT_ZB_FLOAT_MATS, b.mats);
        ARG(UT_ZB_FLOAT_LIGHTS, b.lights); ARG(UT_ZB_FLOAT_BOXES, b.boxes);
    }
    if ((st = ut__cl_check(ctx, err, "clSetKernelArg (Z-buffer)")) != UT_OK)
        goto done;
    for (band0 = 0; band0 < p.n_bands; band0 += (int)chunk) {
        size_t groups = (size_t)p.n_bands - (size_t)band0 < chunk ? (size_t)p.n_bands - band0
                                                                  : chunk;
        size_t global = local == 1 ? slots : groups * local, j;
        cl_int n_groups = (cl_int)groups;
        double tk = ut__now_ms();
        if ((st = ut__cl_check(ctx, clSetKernelArg(k, UT_ZB_FIXED_BAND0, sizeof band0, &band0),
                               "clSetKernelArg (band)")) != UT_OK ||
            (st = ut__cl_check(ctx, clSetKernelArg(k, UT_ZB_FIXED_GROUPS, sizeof n_groups,
                                                   &n_groups),
                               "clSetKernelArg (groups)")) != UT_OK ||
            (st = ut__cl_check(ctx, clEnqueueNDRangeKernel(q, k, 1, NULL, &global, &local, 0,
                                                           NULL, NULL),
                               "clEnqueueNDRangeKernel (Z-buffer)")) != UT_OK ||
            (st = ut__cl_check(ctx, clFinish(q), "clFinish (Z-buffer)")) != UT_OK)
            goto done;
        times->kernel_ms += ut__now_ms() - tk;
        tk = ut__now_ms();
        if ((st = ut__cl_check(ctx, clEnqueueReadBuffer(q, b.counts, CL_TRUE, 0,
                                                        global * UT_ZB_C_N * 8, cnt, 0, NULL,
                                                        NULL),
                               "clEnqueueReadBuffer (counters)")) != UT_OK)
            goto done;
        times->download_ms += ut__now_ms() - tk;
        for (j = 0; j < global; j++) {
            const uint64_t *c = cnt + j * UT_ZB_C_N;
            counts->pixels_shaded += c[0];
            counts->depth_tests += c[1];
            counts->depth_passes += c[2];
            counts->ops[UT_OPS_MUL] += c[3];
            counts->ops[UT_OPS_ADD] += c[4];
            counts->ops[UT_OPS_LOOK] += c[5];
        }
        if (d->progress)
            d->progress(d->progress_user, (size_t)band0 + groups, (size_t)p.n_bands);
    }
    {
        /* map to make the device's writes visible in the host memory (no copy on CPUs) */
        double tk = ut__now_ms();
        void *m = clEnqueueMapBuffer(q, b.out, CL_TRUE, CL_MAP_READ, 0, out_bytes, 0, NULL,
                                     NULL, &err);
        if ((st = ut__cl_check(ctx, err, "clEnqueueMapBuffer (image)")) != UT_OK)
            goto done;
        if (m != direct)                 /* a driver that mapped a copy */
            memcpy(direct, m, out_bytes);
        if ((st = ut__cl_check(ctx, clEnqueueUnmapMemObject(q, b.out, m, 0, NULL, NULL),
                               "clEnqueueUnmapMemObject (image)")) != UT_OK ||
            (st = ut__cl_check(ctx, clFinish(q), "clFinish (image)")) != UT_OK)
            goto done;
        times->download_ms += ut__now_ms() - tk;
    }
    if (fixed && out) {                  /* fixed path into floats: bytes / 255 */
        const uint8_t *px = direct;
        for (i = 0; i < n_px * 4; i++)
            out[i] = (float)px[i] / 255.0f;
    } else if (!fixed && out && d->out_u8) {
        for (i = 0; i < n_px * 4; i++)
            d->out_u8[i] = ut__unorm8(out[i]);
    }
    if (d->filter != UT__FILTER_BOX && out)
        st = ut__resolve_tent(ctx, d->w, d->h, d->filter, out);
    counts->scratch_bytes = p.bytes + scratch + (img ? n_px * 4 : 0);
done:
    if (k)
        clReleaseKernel(k);
    release_all(&b);
    ut__raster_prep_free(ctx, &p);
    ut__free(ctx, bstart);
    ut__free(ctx, order);
    ut__free(ctx, lh);
    ut__free(ctx, zeros);
    ut__free(ctx, cnt);
    ut__free(ctx, img);
    return st;
}
#endif
