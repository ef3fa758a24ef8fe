/* src/scene/volume.c: volumes as data (volume.h, docs/volume.md): allocation against the
 * memory budget, placement in world space, decoding raw voxels of either byte order into
 * their own type, the value range (NaN voxels read as the minimum, infinite ones refused),
 * the transfer function's points, the synthetic fields and the public queries. */
#include "scene_impl.h"
#include <math.h>
#include <string.h>

size_t ut__voxel_size(ut_voxel_type t)
{
    switch (t) {
    case UT_VOXEL_U8: case UT_VOXEL_I8: return 1;
    case UT_VOXEL_U16: case UT_VOXEL_I16: return 2;
    case UT_VOXEL_U32: case UT_VOXEL_I32: case UT_VOXEL_F32: return 4;
    case UT_VOXEL_F64: return 8;
    case UT_VOXEL_DEFAULT: break;
    }
    return 0;
}

const char *ut_voxel_type_name(ut_voxel_type t)
{
    static const char *const names[] = { "?", "u8", "i8", "u16", "i16", "u32", "i32", "f32",
                                         "f64" };
    return (int)t >= 1 && (int)t <= 8 ? names[t] : "?";
}

ut_status ut__volume_new(ut_context *ctx, ut_voxel_type t, const int n[3], const char *what,
                         ut__volume **out)
{
    ut__volume *v;
    size_t es = ut__voxel_size(t), count;
    ut_vec3d axes[3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    ut_status st;
    int k;
    *out = NULL;
    if (!es)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: expected a voxel type, found none", what);
    for (k = 0; k < 3; k++)
        if (n[k] < 1 || n[k] > UT__VOL_MAX_DIM)
            return ut__fail(ctx, UT_ERR_RANGE, "%s: expected dims of 1..%d voxels, found %d",
                            what, UT__VOL_MAX_DIM, n[k]);
    count = (size_t)n[0] * (size_t)n[1] * (size_t)n[2];
    if ((uint64_t)count > UT__VOL_MAX_VOXELS)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: expected at most %.0f voxels, found %d x %d x "
                        "%d", what, (double)UT__VOL_MAX_VOXELS, n[0], n[1], n[2]);
    if ((double)count * (double)es > (double)((size_t)-1 / 2))
        return ut__fail(ctx, UT_ERR_RANGE, "%s: expected voxels that fit in memory, found %d "
                        "x %d x %d", what,
                        n[0], n[1], n[2]);
    if ((st = ut__mem_check(ctx, (double)count * (double)es, what)) != UT_OK)
        return st;
    if (!(v = ut__calloc(ctx, 1, sizeof *v)))
        return ut__nomem(ctx, what);
    if (!(v->data = ut__alloc_array(ctx, count, es))) {
        ut__free(ctx, v);
        return ut__nomem(ctx, what);
    }
    v->ctx = ctx;
    v->type = t;
    memcpy(v->n, n, sizeof v->n);
    v->count = count;
    v->material = -1;
    ut__volume_place(v, ut_v3d(0, 0, 0), axes, NULL);
    *out = v;
    return UT_OK;
}

void ut__volume_free(ut__volume *v)
{
    if (!v)
        return;
    ut__free(v->ctx, v->data);
    ut__free(v->ctx, v);
}

ut_status ut__volume_place(ut__volume *v, ut_vec3d origin, const ut_vec3d axes[3],
                           const ut_mat4d *xf)
{
    ut_mat4d m = ut_m4d_identity(), w;
    int k;
    for (k = 0; k < 3; k++) {
        m.m[0][k] = axes[k].x;
        m.m[1][k] = axes[k].y;
        m.m[2][k] = axes[k].z;
    }
    m.m[0][3] = origin.x;
    m.m[1][3] = origin.y;
    m.m[2][3] = origin.z;
    w = xf ? ut_m4d_mul(xf, &m) : m;
    if (!ut_m4d_invert(&w, &v->w2i))
        return ut__fail(v->ctx, UT_ERR_RANGE, "expected independent volume axes, found a "
                        "degenerate (flat) voxel grid");
    v->i2w = w;
    v->origin = origin;
    for (k = 0; k < 3; k++)
        v->axes[k] = axes[k];
    return UT_OK;
}

void ut__volume_decode(ut__volume *v, const unsigned char *raw, bool big_endian)
{
    size_t es = ut__voxel_size(v->type), i, b;
    unsigned char *d = v->data;
    const uint16_t probe = 1;
    bool native_big = *(const unsigned char *)&probe == 0;
    if (raw != d)
        memcpy(d, raw, v->count * es);
    if (es == 1 || big_endian == native_big)
        return;
    for (i = 0; i < v->count; i++, d += es)      /* reverse each voxel's bytes in place */
        for (b = 0; b < es / 2; b++) {
            unsigned char t = d[b];
            d[b] = d[es - 1 - b];
            d[es - 1 - b] = t;
        }
}

static void set_voxel(ut__volume *v, size_t i, double x)
{
    if (v->type == UT_VOXEL_F32)
        ((float *)v->data)[i] = (float)x;
    else if (v->type == UT_VOXEL_F64)
        ((double *)v->data)[i] = x;
}

ut_status ut__volume_finish(ut__volume *v, const char *name, size_t data_offset)
{
    size_t i, es = ut__voxel_size(v->type);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    v->nan_voxels = 0;
    for (i = 0; i < v->count; i++) {
        double x = ut__voxel(v, i);
        if (x != x) {
            v->nan_voxels++;
            continue;
        }
        if (isinf(x))
            return ut__fail(v->ctx, UT_ERR_PARSE, "%s: byte %lu: expected finite voxels, found "
                            "%s", name, (unsigned long)(data_offset + i * es),
                            x > 0 ? "inf" : "-inf");
        lo = x < lo ? x : lo;
        hi = x > hi ? x : hi;
    }
    if (v->nan_voxels == v->count)
        lo = hi = 0;
    for (i = 0; v->nan_voxels && i < v->count; i++)   /* NaN reads as the minimum */
        if (ut__voxel(v, i) != ut__voxel(v, i))
            set_voxel(v, i, lo);
    v->vmin = lo;
    v->vmax = hi;
    return UT_OK;
}

ut_status ut__scene_add_volume(ut_scene *sc, ut__volume *v)
{
    ut_status st = ut__grow(sc->ctx, (void **)&sc->volumes, &sc->cap_volumes, sc->n_volumes + 1,
                            sizeof *sc->volumes);
    if (st != UT_OK) {
        ut__volume_free(v);
        return st;
    }
    sc->volumes[sc->n_volumes++] = v;
    return UT_OK;
}

ut_status ut__scene_add_tf(ut_scene *sc, const ut__tf_point *p)
{
    ut_status st;
    if (sc->n_tf && p->s < sc->tf[sc->n_tf - 1].s)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected transfer points in increasing scalar "
                        "order, found %g after %g", p->s, sc->tf[sc->n_tf - 1].s);
    if ((st = ut__grow(sc->ctx, (void **)&sc->tf, &sc->cap_tf, sc->n_tf + 1, sizeof *sc->tf)) !=
        UT_OK)
        return st;
    sc->tf[sc->n_tf++] = *p;
    return UT_OK;
}

/* Marschner and Lobb, "An evaluation of reconstruction filters for volume rendering"
 * (1994), eq. 2-3: rho = (1 - sin(pi z / 2) + alpha (1 + rho_r(r))) / (2 (1 + alpha)),
 * rho_r(r) = cos(2 pi f_M cos(pi r / 2)), r = sqrt(x^2 + y^2), alpha 0.25, f_M 6. */
double ut__marschner_lobb(double x, double y, double z)
{
    const double pi = 3.14159265358979323846, alpha = 0.25, fm = 6;
    double r = sqrt(x * x + y * y);
    double rr = cos(2 * pi * fm * cos(pi * r / 2));
    return (1 - sin(pi * z / 2) + alpha * (1 + rr)) / (2 * (1 + alpha));
}

double ut__sphere_field(double x, double y, double z, double radius)
{
    return radius - sqrt(x * x + y * y + z * z);
}

ut_status ut__volume_field(ut_context *ctx, ut__field f, const int n[3], double radius,
                           const ut_mat4d *xf, ut__volume **out)
{
    ut__volume *v;
    ut_vec3d axes[3] = { { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0, 0 } }, org;
    double h[3], o[3];
    float *d;
    ut_status st;
    int i, j, k;
    if ((st = ut__volume_new(ctx, UT_VOXEL_F32, n, "a synthetic field", &v)) != UT_OK)
        return st;
    for (k = 0; k < 3; k++) {
        h[k] = n[k] > 1 ? 2.0 / (n[k] - 1) : 1;
        o[k] = n[k] > 1 ? -1 : 0;
    }
    axes[0].x = h[0];
    axes[1].y = h[1];
    axes[2].z = h[2];
    org = ut_v3d(o[0], o[1], o[2]);
    if ((st = ut__volume_place(v, org, axes, xf)) != UT_OK) {
        ut__volume_free(v);
        return st;
    }
    d = v->data;
    for (k = 0; k < n[2]; k++)
        for (j = 0; j < n[1]; j++)
            for (i = 0; i < n[0]; i++) {
                double x = o[0] + i * h[0], y = o[1] + j * h[1], z = o[2] + k * h[2];
                *d++ = (float)(f == UT__FIELD_ML ? ut__marschner_lobb(x, y, z)
                                                 : ut__sphere_field(x, y, z, radius));
            }
    if ((st = ut__volume_finish(v, "a synthetic field", 0)) != UT_OK) {
        ut__volume_free(v);
        return st;
    }
    *out = v;
    return UT_OK;
}

size_t ut_scene_volume_count(const ut_scene *sc)
{
    return sc ? sc->n_volumes : 0;
}

size_t ut_scene_transfer_points(const ut_scene *sc)
{
    return sc ? sc->n_tf : 0;
}

ut_status ut_scene_get_volume(const ut_scene *sc, size_t i, ut_volume_info *out)
{
    const ut__volume *v;
    int k;
    if (!out)
        return UT_ERR_ARG;
    memset(out, 0, sizeof *out);
    if (!sc)
        return UT_ERR_ARG;
    if (i >= sc->n_volumes)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "ut_scene_get_volume: volume %lu of %lu",
                        (unsigned long)i, (unsigned long)sc->n_volumes);
    v = sc->volumes[i];
    for (k = 0; k < 3; k++) {
        out->dims[k] = v->n[k];
        out->axes[k] = v->axes[k];
        out->spacing[k] = ut_v3d_length(v->axes[k]);
    }
    out->type = v->type;
    out->origin = v->origin;
    out->min = v->vmin;
    out->max = v->vmax;
    out->nan_voxels = v->nan_voxels;
    out->bytes = v->count * ut__voxel_size(v->type);
    return UT_OK;
}
