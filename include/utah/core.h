/* utah/core.h: context, status codes, allocation hooks, vectors and 4x4 matrices.
 * Conventions (DESIGN.md): world space right-handed; matrices act on column vectors,
 * p' = M p, stored row-major as m[row][col]; angles in degrees where the name says _deg. */
#ifndef UTAH_CORE_H
#define UTAH_CORE_H
#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>
#ifdef __cplusplus
extern "C" {
#endif

#define UT_VERSION_MAJOR 0
#define UT_VERSION_MINOR 1
#define UT_VERSION_PATCH 0
#define UT_VERSION_STRING "0.1.0"
/* The version of the library linked in (the header's macros say what was compiled against):
 * "MAJOR.MINOR.PATCH", and MAJOR * 10000 + MINOR * 100 + PATCH. */
const char *ut_version(void);
int         ut_version_number(void);

/* Every fallible call returns one of these; ut_last_error(ctx) holds the message.  A call
 * that returns a status and is given NULL for a pointer that its paragraph does not say may
 * be NULL returns UT_ERR_ARG (recorded on the context, when it has one) and sets its out
 * pointer, when that is not the NULL one, to NULL.  Calls that return no status say what
 * they do with NULL. */
typedef enum ut_status {
    UT_OK = 0,
    UT_ERR_ARG,          /* a NULL or inconsistent argument (a programming error) */
    UT_ERR_PARSE,        /* bad input file: the message reads "FILE:LINE: expected X, found Y" */
    UT_ERR_NOMEM,        /* an allocation failed; nothing was left half-built */
    UT_ERR_RANGE,        /* an option or value outside its documented range (names the field) */
    UT_ERR_UNSUPPORTED,  /* feature not built in (libpng, OpenEXR, OpenCL) or not implemented yet */
    UT_ERR_IO,           /* open, read, write or rename failed (the message has errno's text) */
    UT_ERR_CANCELLED     /* the progress callback asked to stop (ut_render) */
} ut_status;

/* A short constant name for st ("UT_ERR_PARSE"); never NULL. */
const char *ut_status_name(ut_status st);

/* Allocation hooks: give all three or none (none: malloc/realloc/free).  realloc_fn(NULL, n)
 * must behave as alloc_fn(n); free_fn(NULL) must be a no-op. */
typedef struct ut_allocator {
    void *(*alloc_fn)(size_t n, void *user);
    void *(*realloc_fn)(void *p, size_t n, void *user);
    void  (*free_fn)(void *p, void *user);
    void   *user;
} ut_allocator;

/* Context description; the zero value (or a NULL pointer) means: default allocator, as many
 * worker threads as cores, no log hook, the first CPU OpenCL device, no kernel binary
 * cache.  log_fn, if set, receives every failure's message as it happens (the library
 * itself never prints).  The library reads no environment variables: the CLI maps
 * UTAH_CL_DEVICE, UTAH_CL_CACHE and XDG_CACHE_HOME onto cl_device and cl_cache_dir. */
typedef struct ut_context_desc {
    ut_allocator allocator;
    int   threads;                              /* 0 -> all cores; 1 -> no worker threads */
    void (*log_fn)(void *user, const char *line);
    void *log_user;
    /* --engine cl: the device N + 1, N numbered as ut_cl_devices lists them (0: the first
     * CPU device, else the first device); a render's own cl_device option wins over it */
    int   cl_device;
    /* --engine cl: a folder for built kernel binaries, keyed by source, device and driver
     * (created when missing; the string is copied).  NULL or "": no cache, every context
     * builds its programs from source on first use. */
    const char *cl_cache_dir;
    /* The memory budget, in bytes.  Every block the library allocates on the context
     * counts against it (images, scenes, textures, tessellations, render buffers, kept
     * scratch); a step whose size is known in advance (an image of W x H, a texture from
     * its file header, a tessellation, a render's sample buffers) is refused before it
     * starts, and any other allocation that would pass the budget is refused where it
     * happens.  Either way the call fails with UT_ERR_NOMEM and a message that names the
     * need and the budget in MiB.  0: the default, half of the memory the process may use
     * (the least of the machine's physical memory, the cgroup's memory.max and RLIMIT_AS),
     * at least 64 MiB; (size_t)-1: no budget. */
    size_t max_memory;
} ut_context_desc;

/* The context owns the allocator, the worker-thread pool (started lazily, on the first
 * parallel render), lazily created subsystems (OpenCL), the last error message and the
 * scratch a render keeps for the next one (its prepared triangles and a few large arrays,
 * up to 256 MB each, so that a frame does not fault in fresh pages; freed by
 * ut_context_destroy).  Use one context from one thread at a time; separate contexts are
 * independent.
 * On failure *out is NULL and the status says why. */
typedef struct ut_context ut_context;
ut_status   ut_context_create(const ut_context_desc *desc, ut_context **out);
void        ut_context_destroy(ut_context *ctx);          /* NULL: no-op */
/* Errors are sticky: the message of the first failure on ctx since the last read or clear
 * ("" if none; "FILE:LINE: expected X, found Y" for bad input), so a failure deep in a call
 * is not overwritten by the failures it causes on the way out.  Reading it clears the
 * pending state (the next failure records its own message); the text stays valid until
 * the next call on ctx.  A NULL ctx gives the constant "no context". */
const char *ut_last_error(ut_context *ctx);
/* Forget the pending failure: the next one is recorded (NULL: no-op). */
void        ut_clear_error(ut_context *ctx);
/* The context's memory: bytes allocated and not yet freed, their maximum since creation
 * (or ut_context_reset_peak), and the budget ((size_t)-1: none). */
typedef struct ut_memory_info { size_t live, peak, budget; } ut_memory_info;
ut_status   ut_context_memory(const ut_context *ctx, ut_memory_info *out);
void        ut_context_reset_peak(ut_context *ctx);     /* NULL: no-op */
/* Worker threads the context will use (after resolving 0 to the core count); NULL: 1. */
int         ut_context_threads(const ut_context *ctx);

/* Optional features, decided at build time by pkg-config (see the Makefile). */
typedef enum ut_feature {
    UT_FEATURE_PNG = 1,      /* libpng: .png read and write */
    UT_FEATURE_EXR = 2,      /* OpenEXR's C library (OpenEXRCore): .exr read and write */
    UT_FEATURE_OPENCL = 4,   /* OpenCL ICD loader: --engine cl */
    UT_FEATURE_ASSIMP = 8    /* assimp: glTF, Collada, 3DS, FBX ... scene files */
} ut_feature;
bool        ut_feature_available(ut_feature f);
/* The Debian package that provides f ("libpng-dev"), for "install X" messages. */
const char *ut_feature_package(ut_feature f);

/* ---- vectors and matrices (plain data) ----
 * NULL pointers: a NULL matrix argument reads as the identity (as an object's transform does
 * in ut_scene_add_mesh), so ut_m4d_mul(NULL, b) is *b and ut_m4d_apply_point(NULL, p) is p;
 * the functions that return bool return false, and write nothing, when out is NULL. */
typedef struct ut_vec2f { float x, y; } ut_vec2f;
typedef struct ut_vec3f { float x, y, z; } ut_vec3f;
typedef struct ut_vec4f { float x, y, z, w; } ut_vec4f;
typedef struct ut_vec2d { double x, y; } ut_vec2d;
typedef struct ut_vec3d { double x, y, z; } ut_vec3d;
typedef struct ut_vec4d { double x, y, z, w; } ut_vec4d;
typedef struct ut_mat4f { float m[4][4]; } ut_mat4f;
typedef struct ut_mat4d { double m[4][4]; } ut_mat4d;

ut_vec3d ut_v3d(double x, double y, double z);
ut_vec3d ut_v3d_add(ut_vec3d a, ut_vec3d b);
ut_vec3d ut_v3d_sub(ut_vec3d a, ut_vec3d b);
ut_vec3d ut_v3d_scale(ut_vec3d a, double s);
double   ut_v3d_dot(ut_vec3d a, ut_vec3d b);
ut_vec3d ut_v3d_cross(ut_vec3d a, ut_vec3d b);
double   ut_v3d_length(ut_vec3d a);
/* a / |a|; the zero vector (or one with a NaN) comes back as (0, 0, 0). */
ut_vec3d ut_v3d_normalize(ut_vec3d a);
ut_vec3f ut_v3f_from_d(ut_vec3d a);
ut_vec3d ut_v3d_from_f(ut_vec3f a);

ut_mat4d ut_m4d_identity(void);
ut_mat4d ut_m4d_mul(const ut_mat4d *a, const ut_mat4d *b);     /* a * b: b applies first */
ut_mat4d ut_m4d_translate(double x, double y, double z);
ut_mat4d ut_m4d_scale(double x, double y, double z);
ut_mat4d ut_m4d_rotate_x(double deg);
ut_mat4d ut_m4d_rotate_y(double deg);
ut_mat4d ut_m4d_rotate_z(double deg);
/* Rotation by deg about the axis (need not be unit; a zero axis gives the identity);
 * counter-clockwise looking down the axis towards the origin (right-hand rule). */
ut_mat4d ut_m4d_rotate_axis(ut_vec3d axis, double deg);
/* Shear: x += xy*y + xz*z, y += yx*x + yz*z, z += zx*x + zy*y. */
ut_mat4d ut_m4d_shear(double xy, double xz, double yx, double yz, double zx, double zy);
ut_mat4d ut_m4d_transpose(const ut_mat4d *a);
/* Inverse by cofactors; false (and *out untouched) if |det| is 0 or not finite. */
bool     ut_m4d_invert(const ut_mat4d *a, ut_mat4d *out);
/* The normal matrix: inverse transpose of the upper 3x3, in a 4x4 (no translation). */
bool     ut_m4d_normal_matrix(const ut_mat4d *a, ut_mat4d *out);
ut_vec3d ut_m4d_apply_point(const ut_mat4d *a, ut_vec3d p);    /* w = 1, divides by w' */
ut_vec3d ut_m4d_apply_vector(const ut_mat4d *a, ut_vec3d v);   /* w = 0 */
ut_vec4d ut_m4d_apply4(const ut_mat4d *a, ut_vec4d p);
/* Right-handed look-at (the eye looks down its -z); false if from == at or up || at-from. */
bool     ut_m4d_look_at(ut_vec3d from, ut_vec3d at, ut_vec3d up, ut_mat4d *out);
/* OpenGL-style perspective: fovy_deg full vertical angle, maps z = -near..-far to
 * clip-space z/w = -1..1; w_clip = -z_eye. */
ut_mat4d ut_m4d_perspective(double fovy_deg, double aspect, double near_, double far_);
/* Orthographic of height h (width h*aspect), centred on the axis. */
ut_mat4d ut_m4d_ortho(double h, double aspect, double near_, double far_);
ut_mat4f ut_m4f_from_d(const ut_mat4d *a);

#ifdef __cplusplus
}
#endif
#endif
