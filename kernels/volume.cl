/* kernels/volume.cl: the volume ray caster on OpenCL (docs/volume.md, "OpenCL").  One
 * work-item per pixel: the eye ray through its centre, each volume's index-space segment,
 * samples at the midpoints of the steps, the reconstruction, transfer function, gradients,
 * lighting, compositing, projections, isosurface bisection and block skipping of
 * src/volume/cast.c and sample.c, in double, in their order of operations.  The voxels stay
 * in their own type in one byte buffer (each volume at its offset, read through a pointer
 * of its type).  The leaf arithmetic is src/volume/vcast.h's, the code the C caster runs;
 * the loops here follow cast.c's.  Layouts and arguments: vcast.h. */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF
#include "../src/core/clc.h"
#include "../src/volume/vcast.h"

typedef struct vol {
    __global const uchar  *data;
    __global const uchar  *empty;      /* per block: nothing inside can contribute */
    __global const double *vd;
    int    type, n[3], nb[3];
    double m[12];                       /* world-to-index, first three rows */
} vol;

typedef struct job {
    __global const double *tf, *lights, *view;
    __global const int    *cfg;
    int    method, interp, sobel, gradop, skip, ref, ntf, nlights;
    double step, iso, ambient;
    uint   cnt[UT_VC_K_N];
} job;

static long clampi(long i, int n) { return i < 0 ? 0 : i >= n ? n - 1 : i; }

static double at_index(const vol *v, size_t idx)
{
    switch (v->type) {
    case UT_VC_U8: return (double)v->data[idx];
    case UT_VC_I8: return (double)((__global const char *)v->data)[idx];
    case UT_VC_U16: return (double)((__global const ushort *)v->data)[idx];
    case UT_VC_I16: return (double)((__global const short *)v->data)[idx];
    case UT_VC_U32: return (double)((__global const uint *)v->data)[idx];
    case UT_VC_I32: return (double)((__global const int *)v->data)[idx];
    case UT_VC_F32: return (double)((__global const float *)v->data)[idx];
    default: return ((__global const double *)v->data)[idx];
    }
}

static double at(const vol *v, long i, long j, long k)
{
    return at_index(v, (size_t)clampi(i, v->n[0]) +
                           (size_t)v->n[0] * ((size_t)clampi(j, v->n[1]) +
                                              (size_t)v->n[1] * (size_t)clampi(k, v->n[2])));
}

/* sample_tmpl.h's sample */
static double sample(const vol *v, int f, double x, double y, double z)
{
    double fx, fy, fz, c[8];
    long i, j, k;
    int n;
    if (f == UT_VC_NEAREST)
        return at(v, (long)floor(x + 0.5), (long)floor(y + 0.5), (long)floor(z + 0.5));
    i = (long)floor(x);
    j = (long)floor(y);
    k = (long)floor(z);
    fx = x - i;
    fy = y - j;
    fz = z - k;
    if (f == UT_VC_TRICUBIC) {
        double wx[4], wy[4], wz[4], cu[64];
        ut__vc_bspline(fx, wx);
        ut__vc_bspline(fy, wy);
        ut__vc_bspline(fz, wz);
        for (n = 0; n < 64; n++)
            cu[n] = at(v, i - 1 + (n & 3), j - 1 + (n >> 2 & 3), k - 1 + (n >> 4));
        return ut__vc_cubic64(cu, wx, wy, wz);
    }
    if (i >= 0 && j >= 0 && k >= 0 && i + 1 < v->n[0] && j + 1 < v->n[1] && k + 1 < v->n[2]) {
        size_t sy = (size_t)v->n[0], sz = sy * (size_t)v->n[1];
        size_t p = (size_t)i + sy * (size_t)j + sz * (size_t)k;
        c[0] = at_index(v, p);
        c[1] = at_index(v, p + 1);
        c[2] = at_index(v, p + sy);
        c[3] = at_index(v, p + sy + 1);
        c[4] = at_index(v, p + sz);
        c[5] = at_index(v, p + sz + 1);
        c[6] = at_index(v, p + sz + sy);
        c[7] = at_index(v, p + sz + sy + 1);
        return ut__vc_lerp8_in(c, fx, fy, fz);
    }
    for (n = 0; n < 8; n++)
        c[n] = at(v, i + (n & 1), j + (n >> 1 & 1), k + (n >> 2));
    return ut__vc_lerp8_edge(c, fx, fy, fz);
}

/* cast.c's ut__vol_gradient */
static double3 gradient(const vol *v, int f, const double x[3], int sobel)
{
    double g[3];
    int c;
    if (sobel) {
        double n[27];
        int a, b;
        for (c = 0; c < 3; c++)
            for (b = 0; b < 3; b++)
                for (a = 0; a < 3; a++)
                    n[9 * c + 3 * b + a] = a == 1 && b == 1 && c == 1 ? 0 :
                                 sample(v, f, x[0] + a - 1, x[1] + b - 1, x[2] + c - 1);
        ut__vc_sobel(n, g);
    } else {
        double s6[6];
        for (c = 0; c < 6; c++)
            s6[c] = sample(v, f, x[0] + (c == 1) - (c == 0), x[1] + (c == 3) - (c == 2),
                           x[2] + (c == 5) - (c == 4));
        ut__vc_central(s6, g);
    }
    return ut__vc_world_grad(v->m, g);
}

/* cast.c's ut__vol_light */
static void light(const job *jb, const vol *v, double3 p, double3 g, double3 eye, double c[3])
{
    double len = ut__v3_length(g), dif = 0, spec = 0;
    double ks = v->vd[UT_VC_VD_KS], shine = v->vd[UT_VC_VD_SHINE];
    double3 n, vdir;
    int i, k;
    if (!(len > 1e-300))
        return;
    n = ut__v3_scale(g, -1 / len);
    vdir = ut__v3_normalize(ut__v3_sub(eye, p));
    for (i = 0; i < jb->nlights; i++) {
        __global const double *l = jb->lights + (size_t)i * UT_VC_LT_N;
        double3 L = l[UT_VC_LT_DIRL] != 0
                        ? ut__v3_scale(ut__v3_normalize(ut__v3_load(l + UT_VC_LT_DIR)), -1)
                        : ut__v3_normalize(ut__v3_sub(ut__v3_load(l + UT_VC_LT_POS), p));
        double3 h = ut__v3_normalize(ut__v3_add(L, vdir));
        ut__vc_light_terms(n, L, h, l[UT_VC_LT_LC], ks, shine, &dif, &spec);
    }
    for (k = 0; k < 3; k++)
        c[k] = ut__vc_shade(c[k], v->vd[UT_VC_VD_KA], jb->ambient, v->vd[UT_VC_VD_KD], dif, ks,
                            spec);
}

typedef struct acc {
    double c[3], a, m, sum;
    long   n;
    bool   hit, done;
} acc;

static double3 at_t(double3 o, double3 d, double t) { return ut__v3_add(o, ut__v3_scale(d, t)); }

/* cast.c's iso_hit */
static void iso_hit(job *jb, const vol *v, double3 ro, double3 rd, const double o[3],
                    const double dir[3], double ta, double fa, double tb, acc *ac)
{
    double x[3], c[4];
    int it, k;
    for (it = 0; it < (jb->ref ? 60 : 30); it++) {
        double tm = 0.5 * (ta + tb), fm;
        for (k = 0; k < 3; k++)
            x[k] = o[k] + tm * dir[k];
        fm = sample(v, jb->interp, x[0], x[1], x[2]) - jb->iso;
        if ((fm >= 0) == (fa >= 0) && fm != 0) {
            ta = tm;
            fa = fm;
        } else {
            tb = tm;
        }
    }
    for (k = 0; k < 3; k++)
        x[k] = o[k] + tb * dir[k];
    if (jb->ntf) {
        ut__vc_transfer(jb->tf, jb->ntf, jb->iso, v->vd[UT_VC_VD_VMIN], v->vd[UT_VC_VD_VMAX], c);
    } else {
        for (k = 0; k < 3; k++)
            c[k] = v->vd[UT_VC_VD_COLOR + k];
    }
    light(jb, v, at_t(ro, rd, tb), gradient(v, jb->interp, x, jb->sobel), ro, c);
    for (k = 0; k < 3; k++)
        ac->c[k] = c[k];
    ac->a = 1;
    ac->done = ac->hit = true;
}

/* cast.c's take */
static void take(job *jb, const vol *v, double3 ro, double3 rd, const double x[3], double t,
                 double s, acc *ac)
{
    double c[4], a;
    double3 g;
    int k;
    switch (jb->method) {
    case UT_VC_MIP: ac->m = ac->n && ac->m > s ? ac->m : s; break;
    case UT_VC_MINIP: ac->m = ac->n && ac->m < s ? ac->m : s; break;
    case UT_VC_AVERAGE: ac->sum += s; break;
    default:
        ut__vc_transfer(jb->tf, jb->ntf, s, v->vd[UT_VC_VD_VMIN], v->vd[UT_VC_VD_VMAX], c);
        if (!(c[3] > 0))
            break;
        g = gradient(v, jb->interp, x, jb->sobel);
        if (jb->gradop)
            c[3] *= ut__vc_gradop(ut__v3_length(g) * v->vd[UT_VC_VD_D0], v->vd[UT_VC_VD_VMIN],
                                  v->vd[UT_VC_VD_VMAX]);
        a = ut__vc_correct(c[3], jb->step);
        light(jb, v, at_t(ro, rd, t), g, ro, c);
        for (k = 0; k < 3; k++)
            ac->c[k] += (1 - ac->a) * a * c[k];
        ac->a += (1 - ac->a) * a;
        if (!jb->ref && ac->a >= UT_VC_OPAQUE) {
            ac->done = true;
            jb->cnt[UT_VC_K_TERM]++;
        }
    }
    ac->n++;
}

/* The index-space ray and its range in the box [0, n - 1]^3 (cast.c's enter). */
static bool enter(const vol *v, double3 ro, double3 rd, double tmin, double tmax, double o[3],
                  double dir[3], double *t0, double *t1)
{
    int k;
    *t0 = tmin;
    *t1 = tmax;
    for (k = 0; k < 3; k++) {   /* ut_m4d_apply_point / _vector on the rows */
        o[k] = v->m[4 * k] * ro.x + v->m[4 * k + 1] * ro.y + v->m[4 * k + 2] * ro.z +
               v->m[4 * k + 3];
        dir[k] = v->m[4 * k] * rd.x + v->m[4 * k + 1] * rd.y + v->m[4 * k + 2] * rd.z;
    }
    for (k = 0; k < 3; k++)
        if (!ut__vc_slab(o[k], dir[k], v->n[k] - 1, t0, t1))
            return false;
    return *t0 <= *t1;
}

static long block_of(const vol *v, const double x[3], int c[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        int b = (int)floor(x[k] / UT_VC_BLOCK);
        c[k] = b < 0 ? 0 : b >= v->nb[k] ? v->nb[k] - 1 : b;
    }
    return (long)c[0] + (long)v->nb[0] * ((long)c[1] + (long)v->nb[1] * c[2]);
}

/* cast.c's march */
static void march(job *jb, const vol *v, double3 ro, double3 rd, double tmin, double tmax,
                  acc *ac)
{
    double o[3], dir[3], t0, t1, dt = jb->step * v->vd[UT_VC_VD_D0], prev_t = 0, prev_f = 0;
    bool skip = jb->skip && (jb->method == UT_VC_COMPOSITE || jb->method == UT_VC_ISO);
    long k, nk, taken_in = -1;
    if (!enter(v, ro, rd, tmin, tmax, o, dir, &t0, &t1))
        return;
    ac->hit = true;
    nk = ut__vc_steps(t0, t1, dt);
    for (k = 0; k < nk && !ac->done; k++) {
        double t = t0 + (k + 0.5) * dt, x[3], s;
        int c[3], i;
        for (i = 0; i < 3; i++)
            x[i] = o[i] + t * dir[i];
        if (skip) {
            long b = block_of(v, x, c);
            if (v->empty[b] && (jb->method == UT_VC_COMPOSITE || taken_in == b)) {
                long kn = ut__vc_skip_to(ut__vc_block_exit(o, dir, c), t0, dt, k, nk);
                jb->cnt[UT_VC_K_SKIPPED] += (uint)(kn - k);
                k = kn - 1;
                continue;
            }
            taken_in = v->empty[b] ? b : -1;
        }
        s = sample(v, jb->interp, x[0], x[1], x[2]);
        jb->cnt[UT_VC_K_SAMPLES]++;
        if (jb->method == UT_VC_ISO) {
            double f = s - jb->iso;
            if (ac->n && (f == 0 || (f > 0) != (prev_f > 0)))
                iso_hit(jb, v, ro, rd, o, dir, prev_t, prev_f, t, ac);
            else if (!ac->n && f == 0)
                iso_hit(jb, v, ro, rd, o, dir, t, f, t, ac);
            prev_t = t;
            prev_f = f;
            ac->n++;
            continue;
        }
        take(jb, v, ro, rd, x, t, s, ac);
    }
}

static void vol_load(vol *v, int i, __global const uchar *vox, __global const uchar *blk,
                     __global const double *vd, __global const long *vl)
{
    __global const long *l = vl + (size_t)i * UT_VC_VL_N;
    int k;
    v->vd = vd + (size_t)i * UT_VC_VD_N;
    v->data = vox + l[UT_VC_VL_DATA];
    v->empty = blk + l[UT_VC_VL_BLOCKS];
    v->type = (int)l[UT_VC_VL_TYPE];
    for (k = 0; k < 3; k++) {
        v->n[k] = (int)l[UT_VC_VL_DIMS + k];
        v->nb[k] = (int)l[UT_VC_VL_NB + k];
    }
    for (k = 0; k < 12; k++)
        v->m[k] = v->vd[UT_VC_VD_W2I + k];
}

/* cast.c's eye_ray */
static void eye_ray(__global const double *vw, __global const int *cfg, double x, double y,
                    double3 *o, double3 *d, double *tmin, double *tmax)
{
    double nx = 2 * x / cfg[UT_VC_C_WIDTH] - 1, ny = 1 - 2 * y / cfg[UT_VC_C_HEIGHT];
    double3 from = ut__v3_load(vw + UT_VC_V_FROM), fwd = ut__v3_load(vw + UT_VC_V_FWD);
    double3 right = ut__v3_load(vw + UT_VC_V_RIGHT), up = ut__v3_load(vw + UT_VC_V_UP);
    double aspect = vw[UT_VC_V_ASPECT];
    if (cfg[UT_VC_C_ORTHO]) {
        double hh = vw[UT_VC_V_HALF_H];
        *o = ut__v3_add(from, ut__v3_add(ut__v3_scale(right, nx * hh * aspect),
                                         ut__v3_scale(up, ny * hh)));
        *d = fwd;
        *tmin = vw[UT_VC_V_HITHER];
        *tmax = vw[UT_VC_V_YON];
    } else {
        double th = vw[UT_VC_V_TAN_H];
        double3 dd = ut__v3_add(fwd, ut__v3_add(ut__v3_scale(right, nx * th * aspect),
                                                ut__v3_scale(up, ny * th)));
        double len = ut__v3_length(dd);
        *o = from;
        *d = ut__v3_scale(dd, 1 / len);
        *tmin = vw[UT_VC_V_HITHER] * len;
        *tmax = vw[UT_VC_V_YON] * len;
    }
}

static void job_init(job *jb, __global const double *tf, __global const double *lights,
                     __global const double *view, __global const int *cfg)
{
    int k;
    jb->tf = tf;
    jb->lights = lights;
    jb->view = view;
    jb->cfg = cfg;
    jb->method = cfg[UT_VC_C_METHOD];
    jb->interp = cfg[UT_VC_C_INTERP];
    jb->sobel = cfg[UT_VC_C_SOBEL];
    jb->gradop = cfg[UT_VC_C_GRADOP];
    jb->skip = cfg[UT_VC_C_SKIP];
    jb->ref = cfg[UT_VC_C_REF];
    jb->ntf = cfg[UT_VC_C_NTF];
    jb->nlights = cfg[UT_VC_C_NLIGHTS];
    jb->step = view[UT_VC_V_STEP];
    jb->iso = view[UT_VC_V_ISO];
    jb->ambient = view[UT_VC_V_AMBIENT];
    for (k = 0; k < UT_VC_K_N; k++)
        jb->cnt[k] = 0;
}

/* Pixel gid: volumes in order of their entry distance (cast.c's pixel, without geometry). */
static void pixel(__global const uchar *vox, __global const uchar *blk,
                  __global const double *vd, __global const long *vl,
                  __global const double *tf, __global const double *lights,
                  __global const double *view, __global const int *cfg,
                  __global float *rgba, __global uint *counts, int gid)
{
    int w = cfg[UT_VC_C_WIDTH];
    int nv = min(cfg[UT_VC_C_NVOLS], UT_VC_MAX_VOLS), order[UT_VC_MAX_VOLS], i, j, k;
    double ent[UT_VC_MAX_VOLS], col[3] = { 0, 0, 0 }, a = 0, tmin, tmax;
    double3 ro, rd;
    job jb;
    job_init(&jb, tf, lights, view, cfg);
    eye_ray(view, cfg, gid % w + 0.5, gid / w + 0.5, &ro, &rd, &tmin, &tmax);
    for (i = 0; i < nv; i++) {
        vol v;
        double o[3], dir[3], t0, t1;
        vol_load(&v, i, vox, blk, vd, vl);
        ent[i] = enter(&v, ro, rd, tmin, tmax, o, dir, &t0, &t1) ? t0 : HUGE_VAL;
        for (j = i; j > 0 && ent[order[j - 1]] > ent[i]; j--)
            order[j] = order[j - 1];
        order[j] = i;
    }
    for (i = 0; i < nv && a < 1; i++) {
        vol v;
        acc ac;
        if (ent[order[i]] == HUGE_VAL)
            continue;
        vol_load(&v, order[i], vox, blk, vd, vl);
        for (k = 0; k < 3; k++)
            ac.c[k] = 0;
        ac.a = ac.m = ac.sum = 0;
        ac.n = 0;
        ac.hit = ac.done = false;
        march(&jb, &v, ro, rd, tmin, tmax, &ac);
        if (!ac.hit)
            continue;
        jb.cnt[UT_VC_K_HIT]++;
        if (jb.method == UT_VC_MIP || jb.method == UT_VC_MINIP || jb.method == UT_VC_AVERAGE) {
            double vmin = v.vd[UT_VC_VD_VMIN];
            double m = jb.method == UT_VC_AVERAGE ? (ac.n ? ac.sum / ac.n : vmin)
                       : ac.n ? ac.m : vmin;
            ac.c[0] = ac.c[1] = ac.c[2] = ut__vc_grey(m, vmin, v.vd[UT_VC_VD_VMAX]);
            ac.a = 1;
        }
        for (k = 0; k < 3; k++)
            col[k] += (1 - a) * ac.c[k];
        a += (1 - a) * ac.a;
    }
    for (k = 0; k < 3; k++)
        rgba[4 * (size_t)gid + k] = (float)(cfg[UT_VC_C_ALPHA] ? col[k]
                                            : col[k] + (1 - a) * view[UT_VC_V_BG + k]);
    rgba[4 * (size_t)gid + 3] = cfg[UT_VC_C_ALPHA] ? (float)a : 1.0f;
    for (k = 0; k < UT_VC_K_N; k++)
        counts[UT_VC_K_N * (size_t)gid + k] = jb.cnt[k];
}

/* Pixels [gid * per, gid * per + per) of the image, one after the other (CPU devices take
 * many a work-item, in work-groups of one; other devices one, in groups of 64). */
__kernel void ut_k_volume(UT_VC_ARGS(UT_VC_PARAM, UT_VC_COMMA))
{
    int per = cfg[UT_VC_C_PER_ITEM], n = cfg[UT_VC_C_WIDTH] * cfg[UT_VC_C_HEIGHT];
    int p0 = (int)get_global_id(0) * per, p;
    for (p = p0; p < p0 + per && p < n; p++)
        pixel(vox, blk, vd, vl, tf, lights, view, cfg, rgba, counts, p);
}
