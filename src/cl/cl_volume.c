/* src/cl/cl_volume.c: the volume ray caster on OpenCL (kernels/volume.cl; docs/volume.md,
 * "OpenCL").  The host prepares each volume as the C caster does (finest spacing, material,
 * min/max blocks: src/volume ut__vol_prepare), packs the volumes' geometry, the transfer
 * function, the lights, the view and the settings into the plain arrays of
 * src/volume/vcast.h, copies the voxels in their own type into one device buffer (each
 * volume at an 8-byte aligned offset), runs one work-item per pixel and stores the image as
 * cast.c does.  Contract: the C caster's image within 1/255 on >= 99.9% of pixels
 * (test_cl_volume.c).  Scenes with geometry and splatting stay on the C engine. */
#include "cl.h"
#include "../volume/volume.h"
#include "../core/image_impl.h"
#include <string.h>

#ifndef UT_HAVE_CL

ut_status ut__cl_render_volume(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                               ut_image *img, ut_volume_stats *stats, ut__report *rep)
{
    ut__cl *cl = NULL;
    (void)sc; (void)d; (void)img; (void)stats; (void)rep;
    return ut__cl_acquire(ctx, 0, &cl);      /* UT_ERR_UNSUPPORTED naming the packages */
}

#else

/* the shared numbering is the public enums' (vcast.h) */
typedef char ut__vc_check_enums[(UT_VC_U8 == UT_VOXEL_U8 && UT_VC_F64 == UT_VOXEL_F64 &&
                                 UT_VC_COMPOSITE == UT_VOLUME_COMPOSITE &&
                                 UT_VC_ISO == UT_VOLUME_ISO &&
                                 UT_VC_AVERAGE == UT_VOLUME_AVERAGE &&
                                 UT_VC_TRICUBIC == UT_INTERP_TRICUBIC &&
                                 UT_VC_NEAREST == UT_INTERP_NEAREST &&
                                 UT_VC_BLOCK == UT__VOL_BLOCK) ? 1 : -1];

#define PER_ITEM_CPU 32      /* pixels a work-item casts on a CPU device (work-groups of one:
                                PoCL runs each as plain scalar code, no lock-step loop) */

enum { B_VD = 0, B_VL, B_TF, B_LIGHTS, B_VIEW, B_CFG, B_HOST_N };

/* One render's host arrays and device buffers. */
typedef struct vcl {
    ut_context   *ctx;
    ut__cl       *cl;
    ut__vol_prep *vp;
    size_t        n_vp, n_px, vox_bytes, blk_bytes;
    double       *vd, *tf, *lights, view[UT_VC_V_N];
    cl_long      *vl;
    cl_int        cfg[UT_VC_C_N];
    float        *rgba;
    cl_uint      *counts;
    size_t        sizes[B_HOST_N];
    cl_mem        buf[UT_VC_NARGS];
    cl_kernel     kern;
    ut__cl_times  tm;
} vcl;

static void put3(double *d, ut_vec3d v)
{
    d[0] = v.x;
    d[1] = v.y;
    d[2] = v.z;
}

/* b rounded up to a multiple of 8 (each volume's voxels aligned for doubles) */
static size_t up8(size_t b) { return (b + 7) & ~(size_t)7; }

/* The per-volume records (vd, vl) and the voxel and block buffers' sizes. */
static void pack_volumes(vcl *t)
{
    size_t i, vox = 0, blk = 0;
    int r, c, k;
    for (i = 0; i < t->n_vp; i++) {
        const ut__vol_prep *p = &t->vp[i];
        const ut__volume *v = p->v;
        double *vd = t->vd + i * UT_VC_VD_N;
        cl_long *vl = t->vl + i * UT_VC_VL_N;
        for (r = 0; r < 3; r++)
            for (c = 0; c < 4; c++)
                vd[UT_VC_VD_W2I + 4 * r + c] = v->w2i.m[r][c];
        vd[UT_VC_VD_D0] = p->d0;
        vd[UT_VC_VD_VMIN] = v->vmin;
        vd[UT_VC_VD_VMAX] = v->vmax;
        vd[UT_VC_VD_KA] = p->m.ka;
        vd[UT_VC_VD_KD] = p->m.kd;
        vd[UT_VC_VD_KS] = p->m.ks;
        vd[UT_VC_VD_SHINE] = p->m.shine;
        put3(vd + UT_VC_VD_COLOR, ut_v3d_from_f(p->m.color));
        vl[UT_VC_VL_TYPE] = (cl_long)v->type;
        for (k = 0; k < 3; k++) {
            vl[UT_VC_VL_DIMS + k] = v->n[k];
            vl[UT_VC_VL_NB + k] = p->nb[k];
        }
        vl[UT_VC_VL_DATA] = (cl_long)vox;
        vl[UT_VC_VL_BLOCKS] = (cl_long)blk;
        vox += up8(v->count * ut__voxel_size(v->type));
        blk += (size_t)p->nb[0] * (size_t)p->nb[1] * (size_t)p->nb[2];
    }
    t->vox_bytes = vox;
    t->blk_bytes = blk;
}

/* The view, lights, transfer function and settings. */
static void pack_frame(vcl *t, const ut_scene *sc, const ut__vol_desc *d, const ut__rview *v,
                       double step, double iso)
{
    size_t i;
    put3(t->view + UT_VC_V_FROM, v->from);
    put3(t->view + UT_VC_V_FWD, v->fwd);
    put3(t->view + UT_VC_V_RIGHT, v->right);
    put3(t->view + UT_VC_V_UP, v->up);
    t->view[UT_VC_V_TAN_H] = v->tan_h;
    t->view[UT_VC_V_ASPECT] = v->aspect;
    t->view[UT_VC_V_HALF_H] = v->half_h;
    t->view[UT_VC_V_HITHER] = v->hither;
    t->view[UT_VC_V_YON] = v->yon;
    put3(t->view + UT_VC_V_BG, v->bg);
    t->view[UT_VC_V_AMBIENT] = v->ambient;
    t->view[UT_VC_V_STEP] = step;
    t->view[UT_VC_V_ISO] = iso;
    for (i = 0; i < v->n_lights; i++) {       /* cast.c's ut__vol_light reads these */
        const ut_light *l = &v->lights[i];
        double *p = t->lights + i * UT_VC_LT_N;
        p[UT_VC_LT_DIRL] = l->kind == UT_LIGHT_KIND_DIRECTIONAL;
        put3(p + UT_VC_LT_DIR, l->direction);
        put3(p + UT_VC_LT_POS, l->position);
        p[UT_VC_LT_LC] = (l->color.x + l->color.y + l->color.z) / 3;
    }
    for (i = 0; i < sc->n_tf; i++) {
        double *p = t->tf + 5 * i;
        p[UT_VC_TF_s] = sc->tf[i].s;
        p[UT_VC_TF_r] = sc->tf[i].r;
        p[UT_VC_TF_g] = sc->tf[i].g;
        p[UT_VC_TF_b] = sc->tf[i].b;
        p[UT_VC_TF_a] = sc->tf[i].a;
    }
    t->cfg[UT_VC_C_WIDTH] = d->width;
    t->cfg[UT_VC_C_HEIGHT] = d->height;
    t->cfg[UT_VC_C_METHOD] = (cl_int)d->method;
    t->cfg[UT_VC_C_INTERP] = (cl_int)d->interp;
    t->cfg[UT_VC_C_SOBEL] = d->sobel;
    t->cfg[UT_VC_C_GRADOP] = d->gradient_opacity;
    t->cfg[UT_VC_C_SKIP] = !d->no_skip && !d->ref;
    t->cfg[UT_VC_C_REF] = d->ref;
    t->cfg[UT_VC_C_ALPHA] = d->alpha;
    t->cfg[UT_VC_C_ORTHO] = v->ortho;
    t->cfg[UT_VC_C_NLIGHTS] = (cl_int)v->n_lights;
    t->cfg[UT_VC_C_NVOLS] = (cl_int)(t->n_vp < UT_VC_MAX_VOLS ? t->n_vp : UT_VC_MAX_VOLS);
    t->cfg[UT_VC_C_NTF] = (cl_int)sc->n_tf;
    t->cfg[UT_VC_C_PER_ITEM] = ut__cl_is_cpu(t->cl) ? PER_ITEM_CPU : 1;
}

/* The host arrays, in one zeroed allocation each (freed by vcl_free). */
static ut_status alloc_host(vcl *t, const ut_scene *sc, const ut__rview *v)
{
    size_t n_l = v->n_lights ? v->n_lights : 1, n_tf = sc->n_tf ? sc->n_tf : 1;
    t->sizes[B_VD] = t->n_vp * UT_VC_VD_N * sizeof *t->vd;
    t->sizes[B_VL] = t->n_vp * UT_VC_VL_N * sizeof *t->vl;
    t->sizes[B_TF] = n_tf * 5 * sizeof *t->tf;
    t->sizes[B_LIGHTS] = n_l * UT_VC_LT_N * sizeof *t->lights;
    t->sizes[B_VIEW] = sizeof t->view;
    t->sizes[B_CFG] = sizeof t->cfg;
    t->vd = ut__calloc(t->ctx, t->n_vp * UT_VC_VD_N, sizeof *t->vd);
    t->vl = ut__calloc(t->ctx, t->n_vp * UT_VC_VL_N, sizeof *t->vl);
    t->tf = ut__calloc(t->ctx, n_tf * 5, sizeof *t->tf);
    t->lights = ut__calloc(t->ctx, n_l * UT_VC_LT_N, sizeof *t->lights);
    t->rgba = ut__alloc_array(t->ctx, t->n_px * 4, sizeof *t->rgba);
    t->counts = ut__alloc_array(t->ctx, t->n_px * UT_VC_K_N, sizeof *t->counts);
    if (!t->vd || !t->vl || !t->tf || !t->lights || !t->rgba || !t->counts)
        return ut__nomem(t->ctx, "the OpenCL volume caster's arrays");
    return UT_OK;
}

/* The device buffers and the kernel's arguments. */
static ut_status upload(vcl *t)
{
    const void *host[B_HOST_N] = { t->vd, t->vl, t->tf, t->lights, t->view, t->cfg };
    static const int arg_of[B_HOST_N] = { UT_VC_ARG_VD, UT_VC_ARG_VL, UT_VC_ARG_TF,
                                          UT_VC_ARG_LIGHTS, UT_VC_ARG_VIEW, UT_VC_ARG_CFG };
    cl_command_queue q = ut__cl_queue(t->cl);
    ut_status st;
    size_t i;
    int k;
    double t0;
    for (k = 0; k < B_HOST_N; k++)
        if ((st = ut__cl_buffer(t->ctx, t->cl, CL_MEM_READ_ONLY, t->sizes[k], host[k],
                                &t->buf[arg_of[k]], &t->tm.upload_ms)) != UT_OK)
            return st;
    if ((st = ut__cl_buffer(t->ctx, t->cl, CL_MEM_READ_ONLY, t->vox_bytes, NULL,
                            &t->buf[UT_VC_ARG_VOX], NULL)) != UT_OK ||
        (st = ut__cl_buffer(t->ctx, t->cl, CL_MEM_READ_ONLY, t->blk_bytes, NULL,
                            &t->buf[UT_VC_ARG_BLK], NULL)) != UT_OK ||
        (st = ut__cl_buffer(t->ctx, t->cl, CL_MEM_WRITE_ONLY, t->n_px * 4 * sizeof *t->rgba,
                            NULL, &t->buf[UT_VC_ARG_RGBA], NULL)) != UT_OK ||
        (st = ut__cl_buffer(t->ctx, t->cl, CL_MEM_WRITE_ONLY,
                            t->n_px * UT_VC_K_N * sizeof *t->counts, NULL,
                            &t->buf[UT_VC_ARG_COUNTS], NULL)) != UT_OK)
        return st;
    t0 = ut__now_ms();
    for (i = 0; i < t->n_vp; i++) {           /* the voxels as they are, then the blocks */
        const ut__volume *v = t->vp[i].v;
        size_t nb = (size_t)t->vp[i].nb[0] * (size_t)t->vp[i].nb[1] * (size_t)t->vp[i].nb[2];
        if ((st = ut__cl_check(t->ctx, clEnqueueWriteBuffer(q, t->buf[UT_VC_ARG_VOX], CL_TRUE,
                                                            (size_t)t->vl[i * UT_VC_VL_N +
                                                                          UT_VC_VL_DATA],
                                                            v->count * ut__voxel_size(v->type),
                                                            v->data, 0, NULL, NULL),
                               "clEnqueueWriteBuffer (voxels)")) != UT_OK ||
            (st = ut__cl_check(t->ctx, clEnqueueWriteBuffer(q, t->buf[UT_VC_ARG_BLK], CL_TRUE,
                                                            (size_t)t->vl[i * UT_VC_VL_N +
                                                                          UT_VC_VL_BLOCKS],
                                                            nb, t->vp[i].empty, 0, NULL, NULL),
                               "clEnqueueWriteBuffer (min/max blocks)")) != UT_OK)
            return st;
    }
    t->tm.upload_ms += ut__now_ms() - t0;
    for (k = 0; k < UT_VC_NARGS; k++)
        if ((st = ut__cl_arg(t->ctx, t->kern, k, sizeof t->buf[k], &t->buf[k], "volume")) !=
            UT_OK)
            return st;
    return UT_OK;
}

/* Run the kernel over every pixel and read the colours and counters back (progress at the
 * start and after the kernel). */
static ut_status run(vcl *t, const ut_progress *pr)
{
    cl_command_queue q = ut__cl_queue(t->cl);
    size_t per = (size_t)t->cfg[UT_VC_C_PER_ITEM], local = per > 1 ? 1 : 64;
    size_t global = ((t->n_px + per - 1) / per + local - 1) / local * local;
    ut_status st;
    double t0 = ut__now_ms();
    if (pr->fn)
        pr->fn(pr->user, 0.1);
    if ((st = ut__cl_check(t->ctx, clEnqueueNDRangeKernel(q, t->kern, 1, NULL, &global, &local,
                                                          0, NULL, NULL),
                           "clEnqueueNDRangeKernel(ut_k_volume)")) != UT_OK ||
        (st = ut__cl_check(t->ctx, clFinish(q), "clFinish (ut_k_volume)")) != UT_OK)
        return st;
    t->tm.kernel_ms += ut__now_ms() - t0;
    if (pr->fn)
        pr->fn(pr->user, 0.95);
    t0 = ut__now_ms();
    if ((st = ut__cl_check(t->ctx, clEnqueueReadBuffer(q, t->buf[UT_VC_ARG_RGBA], CL_TRUE, 0,
                                                       t->n_px * 4 * sizeof *t->rgba, t->rgba,
                                                       0, NULL, NULL),
                           "clEnqueueReadBuffer (volume colours)")) != UT_OK ||
        (st = ut__cl_check(t->ctx, clEnqueueReadBuffer(q, t->buf[UT_VC_ARG_COUNTS], CL_TRUE, 0,
                                                       t->n_px * UT_VC_K_N * sizeof *t->counts,
                                                       t->counts, 0, NULL, NULL),
                           "clEnqueueReadBuffer (volume counters)")) != UT_OK)
        return st;
    t->tm.download_ms += ut__now_ms() - t0;
    return UT_OK;
}

/* The image as cast.c stores it, and the counters. */
static void finish(const vcl *t, const ut__vol_desc *d, ut_image *img, ut_volume_stats *stats)
{
    int x, y, k;
    size_t i;
    for (y = 0; y < d->height; y++)
        for (x = 0; x < d->width; x++) {
            const float *v = t->rgba + 4 * ((size_t)y * (size_t)d->width + (size_t)x);
            if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
                memcpy(img->data + (size_t)y * img->stride + (size_t)x * 16, v, 4 * sizeof *v);
            } else {
                uint8_t *p = img->data + (size_t)y * img->stride + (size_t)x * 4;
                for (k = 0; k < 4; k++)
                    p[k] = ut__unorm8(v[k]);
            }
        }
    stats->rays = t->n_px;
    for (i = 0; i < t->n_px; i++) {
        const cl_uint *c = t->counts + UT_VC_K_N * i;
        stats->rays_hit += c[UT_VC_K_HIT];
        stats->samples += c[UT_VC_K_SAMPLES];
        stats->samples_skipped += c[UT_VC_K_SKIPPED];
        stats->rays_terminated += c[UT_VC_K_TERM];
    }
}

static void vcl_free(vcl *t)
{
    int k;
    for (k = 0; k < UT_VC_NARGS; k++)
        ut__cl_release(&t->buf[k]);
    if (t->kern)
        clReleaseKernel(t->kern);
    ut__vol_prep_free(t->ctx, t->vp, t->n_vp);
    ut__free(t->ctx, t->vd);
    ut__free(t->ctx, t->vl);
    ut__free(t->ctx, t->tf);
    ut__free(t->ctx, t->lights);
    ut__free(t->ctx, t->rgba);
    ut__free(t->ctx, t->counts);
}

/* What the kernel does not draw: the caller's scene or settings for the C engine. */
static ut_status refuse(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d)
{
    if (!sc->n_volumes)
        return ut__fail(ctx, UT_ERR_ARG, "--mode volume: the scene holds no volume (add a "
                        "'volume' or 'field' statement, or load a .nrrd, .nhdr or .mhd)");
    if (sc->n_objects)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --mode volume draws volumes "
                        "only: a scene with geometry in the volume runs on --engine cpu");
    if (d->method == UT_VOLUME_SPLAT)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--volume splat runs on --engine cpu");
    return UT_OK;
}

ut_status ut__cl_render_volume(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                               ut_image *img, ut_volume_stats *stats, ut__report *rep)
{
    vcl t;
    ut__ray_desc rd;
    ut__rview v;
    ut__vol_desc dd = *d;
    cl_program prog;
    ut_status st;
    double t0 = ut__now_ms(), t1;
    memset(&t, 0, sizeof t);
    memset(&rd, 0, sizeof rd);
    memset(&v, 0, sizeof v);
    t.ctx = ctx;
    if ((st = refuse(ctx, sc, d)) != UT_OK || (st = ut__cl_acquire(ctx, d->cl_device, &t.cl)) !=
                                                  UT_OK)
        return st;
    if (!ut__cl_fp64(t.cl))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --mode volume needs double "
                        "precision (cl_khr_fp64), which the OpenCL device '%s' lacks",
                        ut__cl_device_name(t.cl));
    rep->engine = ut__cl_device_name(t.cl);
    if ((st = ut__cl_program(ctx, t.cl, UT__CL_PROG_VOLUME, &prog, &t.tm)) != UT_OK)
        return st;
    rd.width = d->width;
    rd.height = d->height;
    rd.view = d->view;
    if ((st = ut__rview_setup(ctx, sc, &rd, &v)) != UT_OK)
        return st;
    if (!dd.has_iso)
        dd.iso = 0.5 * (sc->volumes[0]->vmin + sc->volumes[0]->vmax);
    dd.has_iso = true;
    t.n_vp = sc->n_volumes;
    t.n_px = (size_t)d->width * (size_t)d->height;
    if (!(t.vp = ut__calloc(ctx, t.n_vp, sizeof *t.vp)))
        st = ut__nomem(ctx, "the volume caster");
    if (st == UT_OK && (st = ut__vol_prepare(ctx, sc, &dd, t.vp, stats)) == UT_OK &&
        (st = alloc_host(&t, sc, &v)) == UT_OK &&
        (st = ut__cl_kernel(ctx, t.cl, prog, "ut_k_volume", &t.kern)) == UT_OK) {
        pack_volumes(&t);
        pack_frame(&t, sc, &dd, &v, d->ref && d->step > UT__VOL_REF_STEP ? UT__VOL_REF_STEP
                                                                         : d->step, dd.iso);
        t1 = ut__now_ms();
        rep->setup_ms = t1 - t0 - t.tm.build_ms;
        if ((st = upload(&t)) == UT_OK && (st = run(&t, &d->progress)) == UT_OK) {
            finish(&t, d, img, stats);
            rep->render_ms = ut__now_ms() - t1;
            rep->bytes_allocated = stats->accel_bytes + 2 * (t.vox_bytes + t.blk_bytes) +
                                   t.n_px * (4 * sizeof *t.rgba + UT_VC_K_N * sizeof *t.counts);
            rep->cl.build_ms = t.tm.build_ms;
            rep->cl.upload_ms = t.tm.upload_ms;
            rep->cl.kernel_ms = t.tm.kernel_ms;
            rep->cl.download_ms = t.tm.download_ms;
            rep->cl.cache = t.tm.cache;
        }
    }
    vcl_free(&t);
    ut__rview_free(ctx, &v);
    return st;
}
#endif
