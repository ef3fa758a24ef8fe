/* src/cl/cl.h: the OpenCL host side (docs/opencl.md).  The context's OpenCL state (platform,
 * device, cl_context, queue and the built programs) hangs off ut_context and is created on the
 * first render that asks for --engine cl ("model only what a scene needs"); programs are
 * built from the sources embedded at build time (kernels/NAME.cl -> build/gen/cl_sources.c),
 * through a binary cache keyed by source hash + device + driver version.  Every OpenCL return
 * code becomes a ut_status with a message.  Without UT_HAVE_CL every entry point gives
 * UT_ERR_UNSUPPORTED naming the packages to install.  Never installed. */
#ifndef UT_SRC_CL_H
#define UT_SRC_CL_H
#include "../core/core.h"
#include "../shade/shade.h"
#include "../ray/ray.h"
#include "utah/render.h"
#ifdef UT_HAVE_CL
#include <CL/cl.h>
#endif

typedef struct ut__cl ut__cl;
#define UT__CL_KEEP 4     /* slots kept across renders (ut__cl_arena, ut__cl_keep) */

/* The embedded programs: kernels/zbuf.cl, kernels/ray.cl and kernels/volume.cl. */
typedef enum ut__cl_prog {
    UT__CL_PROG_ZBUF = 0, UT__CL_PROG_RAY, UT__CL_PROG_VOLUME, UT__CL_PROGS
} ut__cl_prog;

/* Timings and cache use of one render on the OpenCL engine (into ut_render_stats). */
typedef struct ut__cl_times {
    double build_ms;          /* program build or cache load (0: already built in this ctx) */
    double upload_ms, kernel_ms, download_ms;
    int    cache;             /* 0 not consulted, 1 hit, 2 miss (built, then stored) */
} ut__cl_times;

/* ctx's OpenCL state on device `dev` (N > 0: device N - 1 of ut_cl_devices' list; 0: the
 * context's ut_context_desc.cl_device, else the first CPU device, else the first device),
 * created on first use and kept by the context; a different device replaces it.  No platform:
 * UT_ERR_UNSUPPORTED with a message naming what to install. */
ut_status ut__cl_acquire(ut_context *ctx, int dev, ut__cl **out);
/* The device's name as the driver reports it, e.g. "pthread-skylake-avx512-..." (owned by
 * ctx; valid until ut_context_destroy or another device is acquired). */
const char *ut__cl_device_name(const ut__cl *cl);
/* Whether ctx holds an OpenCL state (created by a render that asked for one). */
bool ut__cl_created(const ut_context *ctx);
bool ut__cl_fp64(const ut__cl *cl);          /* cl_khr_fp64 */
bool ut__cl_is_cpu(const ut__cl *cl);        /* CL_DEVICE_TYPE_CPU (and not the hook below) */
unsigned ut__cl_units(const ut__cl *cl);     /* CL_DEVICE_MAX_COMPUTE_UNITS (at least 1) */
/* Test hook: treat a CPU device as a GPU for the kernels' work splits, so those variants
 * run in make check too: the Z-buffer kernels' work-groups of 16 x ss items with the
 * barrier, the ray tracer's work-item per item (ut_k_ray_trace, not _blocks). */
void ut__cl_test_gpu_split(ut__cl *cl, bool on);
/* The name of the kernel ut__cl_kernel last created on cl (tests assert which variant
 * ran); NULL before the first, and always without OpenCL. */
const char *ut__cl_test_last_kernel(const ut__cl *cl);

/* Embedded sources (generated; each starts with a #line directive naming its file). */
extern const char ut__cl_src_zbuf[];
extern const char ut__cl_src_ray[];
extern const char ut__cl_src_volume[];

/* ut_render's OpenCL paths: the Z-buffer kernels (cl_raster.c) are reached through
 * ut__raster_draw's description; the ray tracer (cl_ray.c) as ut__render_ray. */
ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                            ut_image *img, ut_ray_stats *stats, ut__report *rep);
/* The volume ray caster (cl_volume.c), as ut__volume_render for volumes without geometry
 * and every method but splatting (else UT_ERR_UNSUPPORTED saying so). */
struct ut__vol_desc;
ut_status ut__cl_render_volume(ut_context *ctx, const ut_scene *sc,
                               const struct ut__vol_desc *d, ut_image *img,
                               ut_volume_stats *stats, ut__report *rep);

/* The float path's phong shading for the kernel: the viewer (orthographic: along view_dir;
 * else from eye) and the frame's lighting records (src/shade). */
typedef struct ut__cl_shading {
    bool                phong;
    bool                ortho;
    ut_vec3d            eye, view_dir;
    const ut__lightenv *env;
} ut__cl_shading;
struct ut__raster_desc;
struct ut__rtri;
struct ut__raster_counts;
/* The Z-buffer kernels (cl_raster.c): as ut__raster_draw_fixed (fixed) or ut__raster_draw
 * (float: flat, colour attributes, or the phong shading sh; no other shader) for triangles
 * in bands, no lines, spans or interleaves; the device that ran into *device. */
ut_status ut__cl_raster_draw(ut_context *ctx, int cl_device, bool fixed,
                             const struct ut__raster_desc *d, const struct ut__rtri *tris,
                             size_t n_tris, float *out, struct ut__raster_counts *counts,
                             const ut__cl_shading *sh, ut__cl_times *times,
                             const char **device);

#ifdef UT_HAVE_CL
cl_context       ut__cl_context(const ut__cl *cl);
cl_command_queue ut__cl_queue(const ut__cl *cl);
cl_device_id     ut__cl_device(const ut__cl *cl);
/* The program `which`, built once per state: from the binary cache when it holds a binary
 * for this source, device and driver, else from source (and stored).  A failed build gives
 * UT_ERR_UNSUPPORTED with the build log's first lines (file:line of the kernel source).
 * t may be NULL; its build_ms and cache are set. */
ut_status ut__cl_program(ut_context *ctx, ut__cl *cl, ut__cl_prog which, cl_program *out,
                         ut__cl_times *t);
/* Test hook: build `src` (named `name` in messages) for cl's device, no cache. */
ut_status ut__cl_build_source(ut_context *ctx, ut__cl *cl, const char *name, const char *src,
                              cl_program *out);
/* UT_OK when err is CL_SUCCESS, else a recorded failure "OpenCL: WHAT: CL_NAME (code)"
 * (UT_ERR_NOMEM for the out-of-memory codes, UT_ERR_IO otherwise). */
ut_status   ut__cl_check(ut_context *ctx, cl_int err, const char *what);
/* clSetKernelArg(k, index, size, v), the failure naming the argument `what` */
ut_status   ut__cl_arg(ut_context *ctx, cl_kernel k, int index, size_t size, const void *v,
                       const char *what);
const char *ut__cl_errname(cl_int err);
/* A buffer of `bytes` (0 -> 1), filled from host when host != NULL (blocking write on cl's
 * queue; its time is added to *ms when ms != NULL).  With CL_MEM_USE_HOST_PTR in flags the
 * buffer is host itself (zero-copy on CPU devices; read results back by mapping it). */
ut_status ut__cl_buffer(ut_context *ctx, ut__cl *cl, cl_mem_flags flags, size_t bytes,
                        const void *host, cl_mem *out, double *ms);
void      ut__cl_release(cl_mem *m);       /* NULL-safe, sets *m = NULL */
/* Kernel `name` of prog into *out (NULL on failure, with the status naming it); cl
 * remembers the name (ut__cl_test_last_kernel). */
ut_status ut__cl_kernel(ut_context *ctx, ut__cl *cl, cl_program prog, const char *name,
                        cl_kernel *out);
/* Scratch kept across renders: host memory (ut__keep_arena under cl.c's tags, one per slot,
 * kept by the context; NULL if it cannot be had; not zeroed) and device buffers (kept in
 * cl, grown, never shrunk, freed with the state: do not release them).  Slots
 * 0..UT__CL_KEEP-1 of each; the Z-buffer kernels use 0 and 1, the ray tracer host
 * slots 1-3 (cl_ray.c). */
void     *ut__cl_arena(ut_context *ctx, ut__cl *cl, int slot, size_t bytes);
ut_status ut__cl_keep(ut_context *ctx, ut__cl *cl, int slot, size_t bytes, cl_mem *out);
#endif
#endif
