/* src/cl/cl.c: OpenCL platform and device choice, the context's lazily created OpenCL state,
 * program builds through the binary cache, and error codes turned into messages
 * (docs/opencl.md).  Without UT_HAVE_CL: stubs that say what to install. */
#define _POSIX_C_SOURCE 200809L
#include "cl.h"
#include "core/hash.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <errno.h>

#define NEED_CL "--engine cl needs OpenCL: install ocl-icd-opencl-dev opencl-headers " \
                "pocl-opencl-icd and rebuild"

#ifndef UT_HAVE_CL

ut_status ut__cl_acquire(ut_context *ctx, int dev, ut__cl **out)
{
    (void)dev;
    *out = NULL;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, NEED_CL);
}
const char *ut__cl_device_name(const ut__cl *cl) { (void)cl; return "none"; }
bool ut__cl_fp64(const ut__cl *cl) { (void)cl; return false; }
bool ut__cl_is_cpu(const ut__cl *cl) { (void)cl; return false; }
unsigned ut__cl_units(const ut__cl *cl) { (void)cl; return 1; }
void ut__cl_test_gpu_split(ut__cl *cl, bool on) { (void)cl; (void)on; }
const char *ut__cl_test_last_kernel(const ut__cl *cl) { (void)cl; return NULL; }
bool ut__cl_created(const ut_context *ctx) { (void)ctx; return false; }

ut_status ut_cl_devices(ut_context *ctx, ut_cl_device_info *out, size_t cap, size_t *n)
{
    if (n)
        *n = 0;
    if (!ctx || !n || (cap && !out))
        return ut__fail(ctx, UT_ERR_ARG, "ut_cl_devices: NULL argument");
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, NEED_CL);
}

#else

#define MAX_DEVICES 64
#ifndef CL_PLATFORM_NOT_FOUND_KHR
#define CL_PLATFORM_NOT_FOUND_KHR -1001   /* cl_khr_icd: the loader found no platform */
#endif

struct ut__cl {
    int              index;             /* in the flattened device list */
    int              requested;         /* what acquire was asked for (-1: default) */
    cl_platform_id   platform;
    cl_device_id     device;
    cl_context       context;
    cl_command_queue queue;
    cl_program       prog[UT__CL_PROGS];
    bool             fp64, cpu;
    unsigned         units;                     /* CL_DEVICE_MAX_COMPUTE_UNITS, >= 1 */
    bool             gpu_split;                 /* test hook: the GPU work splits on a CPU */
    const char      *last_kernel;               /* ut__cl_kernel's last name (tests) */
    cl_mem           keep[UT__CL_KEEP];         /* device buffers kept across renders */
    size_t           keep_cap[UT__CL_KEEP];
    char             name[256], version[128], driver[128], platform_name[256];
};

const char *ut__cl_errname(cl_int err)
{
    switch (err) {
#define E(x) case x: return #x;
    E(CL_SUCCESS) E(CL_DEVICE_NOT_FOUND) E(CL_DEVICE_NOT_AVAILABLE)
    E(CL_COMPILER_NOT_AVAILABLE) E(CL_MEM_OBJECT_ALLOCATION_FAILURE) E(CL_OUT_OF_RESOURCES)
    E(CL_OUT_OF_HOST_MEMORY) E(CL_PROFILING_INFO_NOT_AVAILABLE) E(CL_MEM_COPY_OVERLAP)
    E(CL_IMAGE_FORMAT_MISMATCH) E(CL_IMAGE_FORMAT_NOT_SUPPORTED) E(CL_BUILD_PROGRAM_FAILURE)
    E(CL_MAP_FAILURE) E(CL_MISALIGNED_SUB_BUFFER_OFFSET) E(CL_COMPILE_PROGRAM_FAILURE)
    E(CL_LINKER_NOT_AVAILABLE) E(CL_LINK_PROGRAM_FAILURE) E(CL_INVALID_VALUE)
    E(CL_INVALID_DEVICE_TYPE) E(CL_INVALID_PLATFORM) E(CL_INVALID_DEVICE) E(CL_INVALID_CONTEXT)
    E(CL_INVALID_QUEUE_PROPERTIES) E(CL_INVALID_COMMAND_QUEUE) E(CL_INVALID_HOST_PTR)
    E(CL_INVALID_MEM_OBJECT) E(CL_INVALID_BINARY) E(CL_INVALID_BUILD_OPTIONS)
    E(CL_INVALID_PROGRAM) E(CL_INVALID_PROGRAM_EXECUTABLE) E(CL_INVALID_KERNEL_NAME)
    E(CL_INVALID_KERNEL_DEFINITION) E(CL_INVALID_KERNEL) E(CL_INVALID_ARG_INDEX)
    E(CL_INVALID_ARG_VALUE) E(CL_INVALID_ARG_SIZE) E(CL_INVALID_KERNEL_ARGS)
    E(CL_INVALID_WORK_DIMENSION) E(CL_INVALID_WORK_GROUP_SIZE) E(CL_INVALID_WORK_ITEM_SIZE)
    E(CL_INVALID_GLOBAL_OFFSET) E(CL_INVALID_EVENT_WAIT_LIST) E(CL_INVALID_EVENT)
    E(CL_INVALID_OPERATION) E(CL_INVALID_BUFFER_SIZE) E(CL_INVALID_GLOBAL_WORK_SIZE)
    E(CL_PLATFORM_NOT_FOUND_KHR)
#undef E
    default: return "CL_UNKNOWN_ERROR";
    }
}

ut_status ut__cl_check(ut_context *ctx, cl_int err, const char *what)
{
    if (err == CL_SUCCESS)
        return UT_OK;
    return ut__fail(ctx, err == CL_OUT_OF_HOST_MEMORY || err == CL_MEM_OBJECT_ALLOCATION_FAILURE
                             ? UT_ERR_NOMEM : UT_ERR_IO,
                    "OpenCL: %s: %s (%d)", what, ut__cl_errname(err), (int)err);
}

ut_status ut__cl_arg(ut_context *ctx, cl_kernel k, int index, size_t size, const void *v,
                     const char *what)
{
    cl_int err = clSetKernelArg(k, (cl_uint)index, size, v);
    if (err == CL_SUCCESS)
        return UT_OK;
    return ut__fail(ctx, err == CL_OUT_OF_HOST_MEMORY ? UT_ERR_NOMEM : UT_ERR_IO,
                    "OpenCL: clSetKernelArg(%d, %s): %s (%d)", index, what, ut__cl_errname(err),
                    (int)err);
}

/* The flattened device list: platforms in ICD order, then their devices. */
static ut_status list_devices(ut_context *ctx, cl_platform_id *plat, cl_device_id *dev,
                              size_t *n)
{
    cl_platform_id ps[16];
    cl_uint np = 0, i;
    cl_int err = clGetPlatformIDs(16, ps, &np);
    *n = 0;
    if (err == CL_PLATFORM_NOT_FOUND_KHR || (err == CL_SUCCESS && np == 0))
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl: no OpenCL platform is installed "
                        "(the ICD loader found none): install pocl-opencl-icd (the CPU "
                        "driver) or a GPU vendor's driver");
    if (err != CL_SUCCESS)
        return ut__cl_check(ctx, err, "clGetPlatformIDs");
    if (np > 16)
        np = 16;
    for (i = 0; i < np && *n < MAX_DEVICES; i++) {
        cl_device_id ds[MAX_DEVICES];
        cl_uint nd = 0, k;
        err = clGetDeviceIDs(ps[i], CL_DEVICE_TYPE_ALL, MAX_DEVICES, ds, &nd);
        if (err == CL_DEVICE_NOT_FOUND)
            continue;
        if (err != CL_SUCCESS)
            return ut__cl_check(ctx, err, "clGetDeviceIDs");
        if (nd > MAX_DEVICES)
            nd = MAX_DEVICES;
        for (k = 0; k < nd && *n < MAX_DEVICES; k++) {
            plat[*n] = ps[i];
            dev[(*n)++] = ds[k];
        }
    }
    if (*n == 0)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl: the OpenCL platforms have no "
                        "devices: install pocl-opencl-icd (the CPU driver)");
    return UT_OK;
}

static void dev_string(cl_device_id d, cl_device_info what, char *buf, size_t cap)
{
    size_t got = 0;
    buf[0] = 0;
    if (clGetDeviceInfo(d, what, cap - 1, buf, &got) != CL_SUCCESS)
        buf[0] = 0;
    buf[cap - 1] = 0;
}

static bool dev_fp64(cl_device_id d)
{
    char ext[4096];
    dev_string(d, CL_DEVICE_EXTENSIONS, ext, sizeof ext);
    return strstr(ext, "cl_khr_fp64") != NULL;
}

static bool dev_is_cpu(cl_device_id d)
{
    cl_device_type t = 0;
    return clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof t, &t, NULL) == CL_SUCCESS &&
           (t & CL_DEVICE_TYPE_CPU);
}

ut_status ut_cl_devices(ut_context *ctx, ut_cl_device_info *out, size_t cap, size_t *n)
{
    cl_platform_id plat[MAX_DEVICES];
    cl_device_id dev[MAX_DEVICES];
    size_t nd = 0, i;
    ut_status st;
    if (!ctx || !n || (cap && !out))
        return ut__fail(ctx, UT_ERR_ARG, "ut_cl_devices: NULL argument");
    *n = 0;
    if ((st = list_devices(ctx, plat, dev, &nd)) != UT_OK)
        return st;
    for (i = 0; i < nd && i < cap; i++) {
        ut_cl_device_info *o = &out[i];
        size_t got = 0;
        memset(o, 0, sizeof *o);
        dev_string(dev[i], CL_DEVICE_NAME, o->name, sizeof o->name);
        dev_string(dev[i], CL_DEVICE_VERSION, o->version, sizeof o->version);
        dev_string(dev[i], CL_DRIVER_VERSION, o->driver, sizeof o->driver);
        if (clGetPlatformInfo(plat[i], CL_PLATFORM_NAME, sizeof o->platform - 1, o->platform,
                              &got) != CL_SUCCESS)
            o->platform[0] = 0;
        o->cpu = dev_is_cpu(dev[i]);
        o->fp64 = dev_fp64(dev[i]);
    }
    *n = nd;
    return UT_OK;
}

static void release_state(ut__cl *cl)
{
    int i;
    for (i = 0; i < UT__CL_KEEP; i++)
        if (cl->keep[i])
            clReleaseMemObject(cl->keep[i]);
    for (i = 0; i < UT__CL_PROGS; i++)
        if (cl->prog[i])
            clReleaseProgram(cl->prog[i]);
    if (cl->queue)
        clReleaseCommandQueue(cl->queue);
    if (cl->context)
        clReleaseContext(cl->context);
}

static void cl_destroy(ut_context *ctx, void *state)
{
    release_state(state);
    ut__free(ctx, state);
}

/* The context's OpenCL state, created by ut__cl_acquire. */
static const ut__ext_class cl_class = { "the OpenCL state", cl_destroy };

/* The index asked for: dev > 0 names device dev - 1; 0: the context's choice
 * (ut_context_desc.cl_device), else -1 (the first CPU device). */
static ut_status wanted_index(ut_context *ctx, int dev, int *idx)
{
    if (dev <= 0)
        dev = ctx->cl_device;
    *idx = dev > 0 ? dev - 1 : -1;
    if (*idx >= MAX_DEVICES)
        return ut__fail(ctx, UT_ERR_RANGE, "OpenCL device %d: expected a device number 0..%d "
                        "(utah info --devices lists them)", *idx, MAX_DEVICES - 1);
    return UT_OK;
}

ut_status ut__cl_acquire(ut_context *ctx, int dev, ut__cl **out)
{
    cl_platform_id plat[MAX_DEVICES];
    cl_device_id devs[MAX_DEVICES];
    size_t nd = 0, i;
    int idx, want;
    ut__cl *cl;
    cl_int err;
    ut_status st;
    cl_context_properties props[3];
    *out = NULL;
    if ((st = wanted_index(ctx, dev, &idx)) != UT_OK)
        return st;
    if ((cl = ut__ext_get(ctx, &cl_class)) != NULL && cl->requested == idx) {
        *out = cl;
        return UT_OK;
    }
    if ((st = list_devices(ctx, plat, devs, &nd)) != UT_OK)
        return st;
    if (idx >= (int)nd)
        return ut__fail(ctx, UT_ERR_RANGE, "--cl-device %d: there are %lu OpenCL devices "
                        "(0..%lu; utah info --devices lists them)", idx, (unsigned long)nd,
                        (unsigned long)nd - 1);
    want = idx;
    if (idx < 0) {
        idx = 0;
        for (i = 0; i < nd; i++)
            if (dev_is_cpu(devs[i])) {
                idx = (int)i;
                break;
            }
    }
    ut__ext_set(ctx, &cl_class, NULL);       /* another device: the old state goes */
    if (!(cl = ut__calloc(ctx, 1, sizeof *cl)))
        return ut__nomem(ctx, "the OpenCL state");
    cl->index = idx;
    cl->requested = want;
    cl->platform = plat[idx];
    cl->device = devs[idx];
    dev_string(cl->device, CL_DEVICE_NAME, cl->name, sizeof cl->name);
    dev_string(cl->device, CL_DEVICE_VERSION, cl->version, sizeof cl->version);
    dev_string(cl->device, CL_DRIVER_VERSION, cl->driver, sizeof cl->driver);
    if (clGetPlatformInfo(cl->platform, CL_PLATFORM_NAME, sizeof cl->platform_name - 1,
                          cl->platform_name, NULL) != CL_SUCCESS)
        cl->platform_name[0] = 0;
    cl->fp64 = dev_fp64(cl->device);
    cl->cpu = dev_is_cpu(cl->device);
    {
        cl_uint u = 0;
        cl->units = clGetDeviceInfo(cl->device, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof u, &u,
                                    NULL) == CL_SUCCESS && u > 0 ? u : 1;
    }
    props[0] = CL_CONTEXT_PLATFORM;
    props[1] = (cl_context_properties)cl->platform;
    props[2] = 0;
    cl->context = clCreateContext(props, 1, &cl->device, NULL, NULL, &err);
    if ((st = ut__cl_check(ctx, err, "clCreateContext")) == UT_OK) {
        cl->queue = clCreateCommandQueue(cl->context, cl->device, 0, &err);
        st = ut__cl_check(ctx, err, "clCreateCommandQueue");
    }
    if (st != UT_OK) {
        release_state(cl);
        ut__free(ctx, cl);
        return st;
    }
    if ((st = ut__ext_set(ctx, &cl_class, cl)) != UT_OK)
        return st;
    *out = cl;
    return UT_OK;
}

const char *ut__cl_device_name(const ut__cl *cl) { return cl->name; }
bool ut__cl_created(const ut_context *ctx) { return ut__ext_get(ctx, &cl_class) != NULL; }
bool ut__cl_fp64(const ut__cl *cl) { return cl->fp64; }
bool ut__cl_is_cpu(const ut__cl *cl) { return cl->cpu && !cl->gpu_split; }
unsigned ut__cl_units(const ut__cl *cl) { return cl->units; }
void ut__cl_test_gpu_split(ut__cl *cl, bool on) { cl->gpu_split = on; }
cl_context ut__cl_context(const ut__cl *cl) { return cl->context; }
cl_command_queue ut__cl_queue(const ut__cl *cl) { return cl->queue; }
cl_device_id ut__cl_device(const ut__cl *cl) { return cl->device; }

/* ---- programs ---- */

static const char *prog_name(ut__cl_prog which)
{
    return which == UT__CL_PROG_ZBUF ? "zbuf" : which == UT__CL_PROG_RAY ? "ray" : "volume";
}

static const char *prog_source(ut__cl_prog which)
{
    return which == UT__CL_PROG_ZBUF ? ut__cl_src_zbuf
           : which == UT__CL_PROG_RAY ? ut__cl_src_ray
                                      : ut__cl_src_volume;
}

/* -w: no warnings (a driver's compiler may print their count on the process's stderr, which
 * would reach the CLI's user; the kernels are checked by the C compiler's warnings through
 * the headers they share, and a failed build's log is still reported) */
#define BUILD_OPTIONS "-cl-std=CL1.2 -w"

/* The build log's first lines, with the source name the #line directive gave. */
static ut_status build_failed(ut_context *ctx, ut__cl *cl, cl_program p, const char *name,
                              cl_int err)
{
    char log[1536];
    size_t got = 0, i, lines = 0;
    log[0] = 0;
    if (clGetProgramBuildInfo(p, cl->device, CL_PROGRAM_BUILD_LOG, sizeof log - 1, log, &got) !=
        CL_SUCCESS) {
        /* the log is longer than the buffer: ask for all of it is not worth it here */
        log[0] = 0;
    }
    log[sizeof log - 1] = 0;
    for (i = 0; log[i]; i++)            /* keep the first 8 lines */
        if (log[i] == '\n' && ++lines == 8) {
            log[i] = 0;
            break;
        }
    while (i > 0 && (log[i - 1] == '\n' || log[i - 1] == ' '))
        log[--i] = 0;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "OpenCL: building %s for %s failed (%s):\n%s",
                    name, cl->name, ut__cl_errname(err), log[0] ? log : "(no build log)");
}

ut_status ut__cl_build_source(ut_context *ctx, ut__cl *cl, const char *name, const char *src,
                              cl_program *out)
{
    cl_int err;
    cl_program p;
    *out = NULL;
    p = clCreateProgramWithSource(cl->context, 1, &src, NULL, &err);
    if (err != CL_SUCCESS)
        return ut__cl_check(ctx, err, "clCreateProgramWithSource");
    err = clBuildProgram(p, 1, &cl->device, BUILD_OPTIONS, NULL, NULL);
    if (err != CL_SUCCESS) {
        ut_status st = build_failed(ctx, cl, p, name, err);
        clReleaseProgram(p);
        return st;
    }
    *out = p;
    return UT_OK;
}

/* mkdir -p (mode 0755); false if the directory cannot be made */
static bool mkdirs(char *path)
{
    char *p;
    struct stat sb;
    for (p = path + 1; *p; p++)
        if (*p == '/') {
            *p = 0;
            if (mkdir(path, 0755) != 0 && errno != EEXIST) {
                *p = '/';
                return false;
            }
            *p = '/';
        }
    if (mkdir(path, 0755) != 0 && errno != EEXIST)
        return false;
    return stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
}

/* The context's cache folder (ut_context_desc.cl_cache_dir, created), or false: no cache. */
static bool cache_dir(const ut_context *ctx, char *buf, size_t cap)
{
    int n;
    if (!ctx->cl_cache_dir)
        return false;
    n = snprintf(buf, cap, "%s", ctx->cl_cache_dir);
    if (n < 1 || (size_t)n >= cap)
        return false;
    return mkdirs(buf);
}

static char *read_all(ut_context *ctx, const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) > 0 && n < (1L << 30) &&
        fseek(f, 0, SEEK_SET) == 0 && (buf = ut__alloc(ctx, (size_t)n)) != NULL &&
        fread(buf, 1, (size_t)n, f) == (size_t)n) {
        *len = (size_t)n;
    } else {
        ut__free(ctx, buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

/* Store the program's binary: a temp file, then rename (a reader never sees half a file).
 * Failures only lose the cache entry. */
static void store_binary(ut_context *ctx, ut__cl *cl, cl_program p, const char *path)
{
    size_t size = 0;
    unsigned char *bin;
    char tmp[1200];
    FILE *f;
    if (clGetProgramInfo(p, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, NULL) != CL_SUCCESS ||
        size == 0 || !(bin = ut__alloc(ctx, size)))
        return;
    (void)cl;
    if (clGetProgramInfo(p, CL_PROGRAM_BINARIES, sizeof bin, &bin, NULL) == CL_SUCCESS &&
        snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) < (int)sizeof tmp &&
        (f = fopen(tmp, "wb")) != NULL) {
        bool ok = fwrite(bin, 1, size, f) == size;
        ok = (fclose(f) == 0) && ok;
        if (!ok || rename(tmp, path) != 0)
            remove(tmp);
    }
    ut__free(ctx, bin);
}

ut_status ut__cl_program(ut_context *ctx, ut__cl *cl, ut__cl_prog which, cl_program *out,
                         ut__cl_times *t)
{
    const char *src = prog_source(which);
    char dir[1024], path[1200];
    double t0 = ut__now_ms();
    bool cached;
    cl_int err;
    ut_status st;
    if (t) {
        t->build_ms = 0;
        t->cache = 0;
    }
    if (cl->prog[which]) {
        *out = cl->prog[which];
        return UT_OK;
    }
    cached = cache_dir(ctx, dir, sizeof dir);      /* (its mkdirs: at the first build only) */
    if (cached) {
        uint64_t h = UT__FNV_BASIS;
        size_t len = 0;
        unsigned char *bin;
        h = ut__fnv_bytes(h, src, strlen(src) + 1);
        h = ut__fnv_bytes(h, BUILD_OPTIONS, sizeof BUILD_OPTIONS);
        h = ut__fnv_bytes(h, cl->name, strlen(cl->name) + 1);
        h = ut__fnv_bytes(h, cl->version, strlen(cl->version) + 1);
        h = ut__fnv_bytes(h, cl->driver, strlen(cl->driver) + 1);
        h = ut__fnv_bytes(h, cl->platform_name, strlen(cl->platform_name) + 1);
        snprintf(path, sizeof path, "%s/%s-%016llx.bin", dir, prog_name(which),
                 (unsigned long long)h);
        if ((bin = (unsigned char *)read_all(ctx, path, &len)) != NULL) {
            cl_int bst = CL_SUCCESS;
            const unsigned char *b = bin;
            cl_program p = clCreateProgramWithBinary(cl->context, 1, &cl->device, &len, &b,
                                                     &bst, &err);
            ut__free(ctx, bin);
            if (err == CL_SUCCESS && bst == CL_SUCCESS &&
                clBuildProgram(p, 1, &cl->device, BUILD_OPTIONS, NULL, NULL) == CL_SUCCESS) {
                cl->prog[which] = p;
                *out = p;
                if (t) {
                    t->build_ms = ut__now_ms() - t0;
                    t->cache = 1;
                }
                return UT_OK;
            }
            if (err == CL_SUCCESS)
                clReleaseProgram(p);    /* a stale or broken entry: rebuild and replace it */
        }
    }
    {
        char name[64];
        snprintf(name, sizeof name, "kernels/%s.cl", prog_name(which));
        if ((st = ut__cl_build_source(ctx, cl, name, src, &cl->prog[which])) != UT_OK)
            return st;
    }
    if (cached)
        store_binary(ctx, cl, cl->prog[which], path);
    *out = cl->prog[which];
    if (t) {
        t->build_ms = ut__now_ms() - t0;
        t->cache = cached ? 2 : 0;
    }
    return UT_OK;
}

ut_status ut__cl_buffer(ut_context *ctx, ut__cl *cl, cl_mem_flags flags, size_t bytes,
                        const void *host, cl_mem *out, double *ms)
{
    cl_int err;
    double t0 = ut__now_ms();
    bool use = (flags & CL_MEM_USE_HOST_PTR) != 0;
    if (use && (!host || !bytes))
        flags &= ~(cl_mem_flags)CL_MEM_USE_HOST_PTR;
    use = (flags & CL_MEM_USE_HOST_PTR) != 0;
    *out = clCreateBuffer(cl->context, flags, bytes ? bytes : 1, use ? (void *)host : NULL,
                          &err);
    if (err != CL_SUCCESS) {
        *out = NULL;
        return ut__cl_check(ctx, err, "clCreateBuffer");
    }
    if (host && bytes && !use) {
        err = clEnqueueWriteBuffer(cl->queue, *out, CL_TRUE, 0, bytes, host, 0, NULL, NULL);
        if (err != CL_SUCCESS) {
            ut__cl_release(out);
            return ut__cl_check(ctx, err, "clEnqueueWriteBuffer");
        }
    }
    if (ms)
        *ms += ut__now_ms() - t0;
    return UT_OK;
}

ut_status ut__cl_kernel(ut_context *ctx, ut__cl *cl, cl_program prog, const char *name,
                        cl_kernel *out)
{
    cl_int err;
    char what[96];
    *out = clCreateKernel(prog, name, &err);
    if (err != CL_SUCCESS) {
        *out = NULL;
        snprintf(what, sizeof what, "clCreateKernel(%s)", name);
        return ut__cl_check(ctx, err, what);
    }
    cl->last_kernel = name;
    return UT_OK;
}

const char *ut__cl_test_last_kernel(const ut__cl *cl) { return cl->last_kernel; }

/* ut__cl_arena's blocks, kept by the context */
static const ut__keep_tag arena_tag[UT__CL_KEEP] = {
    { "OpenCL host scratch 0" }, { "OpenCL host scratch 1" }, { "OpenCL host scratch 2" },
    { "OpenCL host scratch 3" }
};

void *ut__cl_arena(ut_context *ctx, ut__cl *cl, int slot, size_t bytes)
{
    (void)cl;
    return ut__keep_arena(ctx, &arena_tag[slot], bytes);
}

ut_status ut__cl_keep(ut_context *ctx, ut__cl *cl, int slot, size_t bytes, cl_mem *out)
{
    if (bytes > cl->keep_cap[slot] || !cl->keep[slot]) {
        size_t cap = bytes + bytes / 4;
        cl_int err;
        cl_mem m = clCreateBuffer(cl->context, CL_MEM_READ_WRITE, cap ? cap : 1, NULL, &err);
        if (err != CL_SUCCESS)
            return ut__cl_check(ctx, err, "clCreateBuffer (scratch)");
        if (cl->keep[slot])
            clReleaseMemObject(cl->keep[slot]);
        cl->keep[slot] = m;
        cl->keep_cap[slot] = cap;
    }
    *out = cl->keep[slot];
    return UT_OK;
}

void ut__cl_release(cl_mem *m)
{
    if (*m)
        clReleaseMemObject(*m);
    *m = NULL;
}
#endif
