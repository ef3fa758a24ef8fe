/* src/volume/cast.c: the volume ray caster (volume.h; docs/volume.md).  Per volume: the
 * index-space ray, the box of the voxel centres [0, n - 1]^3, samples at the midpoints of
 * steps of dt = step x the finest world spacing, opacity corrected as
 * a' = 1 - (1 - a)^(dt / d0) with d0 the finest spacing; volumes are drawn one after
 * the other in order of their entry distance along the ray (overlaps not interleaved). */
#include "volume.h"
#include "../ray/ray.h"
#include "../core/image_impl.h"
#include <math.h>
#include <string.h>

#define TILE 16

typedef struct vworker {
    size_t     rays_hit, samples, skipped, terminated;
    ut__tctx   tc;                 /* the scene's geometry, when it has some */
    ut__rcount cnt;
    char       pad[64];
} vworker;

typedef struct vjob {
    const ut_scene     *sc;
    const ut__vol_desc *d;
    ut__rview           view;
    ut_image           *img;
    ut__vol_prep           *vp;
    size_t              n_vp;
    double              step;
    vworker            *w;
    int                 tiles_x;
    ut__rt              rt;            /* the scene's objects (geometry in the volume) */
    bool                rt_built, geom;
} vjob;

/* The largest opacity the transfer function takes on [lo, hi]. */
static double tf_max_alpha(const ut_scene *sc, const ut__volume *v, double lo, double hi)
{
    double c[4], a;
    size_t i;
    ut__vol_transfer(sc, v, lo, c);
    a = c[3];
    ut__vol_transfer(sc, v, hi, c);
    a = c[3] > a ? c[3] : a;
    for (i = 0; i < sc->n_tf; i++)
        if (sc->tf[i].s > lo && sc->tf[i].s < hi && sc->tf[i].a > a)
            a = sc->tf[i].a;
    return a;
}

/* Block b's voxel range along an axis of n voxels: [8b - 2, 8b + 10] clipped to the axis. */
static void block_span(int b, int n, int *lo, int *hi)
{
    *lo = b * UT__VOL_BLOCK - 2 < 0 ? 0 : b * UT__VOL_BLOCK - 2;
    *hi = b * UT__VOL_BLOCK + UT__VOL_BLOCK + 2 > n - 1 ? n - 1
                                                        : b * UT__VOL_BLOCK + UT__VOL_BLOCK + 2;
}

/* The ranges of layer l per block column: over x, then over y, into yb (nb[1] x nb[0]
 * pairs); row and xb are scratch (n[0] values, n[1] x nb[0] pairs). */
static void layer_ranges(const ut__volume *v, const int nb[2], int l, double *row, double *xb,
                         double *yb)
{
    int i, j, bx, by, lo, hi;
    for (j = 0; j < v->n[1]; j++) {
        size_t base = (size_t)v->n[0] * ((size_t)j + (size_t)v->n[1] * l);
        for (i = 0; i < v->n[0]; i++)
            row[i] = ut__voxel(v, base + (size_t)i);
        for (bx = 0; bx < nb[0]; bx++) {
            double mn = HUGE_VAL, mx = -HUGE_VAL;
            block_span(bx, v->n[0], &lo, &hi);
            for (i = lo; i <= hi; i++) {
                mn = row[i] < mn ? row[i] : mn;
                mx = row[i] > mx ? row[i] : mx;
            }
            xb[2 * ((size_t)j * nb[0] + bx)] = mn;
            xb[2 * ((size_t)j * nb[0] + bx) + 1] = mx;
        }
    }
    for (by = 0; by < nb[1]; by++)
        for (bx = 0; bx < nb[0]; bx++) {
            double mn = HUGE_VAL, mx = -HUGE_VAL;
            block_span(by, v->n[1], &lo, &hi);
            for (j = lo; j <= hi; j++) {
                const double *r = xb + 2 * ((size_t)j * nb[0] + bx);
                mn = r[0] < mn ? r[0] : mn;
                mx = r[1] > mx ? r[1] : mx;
            }
            yb[2 * ((size_t)by * nb[0] + bx)] = mn;
            yb[2 * ((size_t)by * nb[0] + bx) + 1] = mx;
        }
}

/* The blocks: cells [8b, 8b + 8] per axis, their value range over the voxels any sample in
 * them reads (two more each side: the cubic B-spline's support), empty when composite
 * sees zero opacity or the isovalue lies outside the range.  The range is taken along x,
 * then y per layer, then z (the same minimum and maximum as over the box, each voxel read
 * once). */
static ut_status blocks(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d, double iso,
                        ut__vol_prep *p)
{
    const ut__volume *v = p->v;
    size_t nb, b, col;
    int k, bz, l, lo, hi;
    double *row, *xb, *yb;
    for (k = 0; k < 3; k++)
        p->nb[k] = v->n[k] > 1 ? (v->n[k] - 2) / UT__VOL_BLOCK + 1 : 1;
    nb = (size_t)p->nb[0] * (size_t)p->nb[1] * (size_t)p->nb[2];
    col = (size_t)p->nb[0] * (size_t)p->nb[1];
    row = ut__alloc_array(ctx, (size_t)v->n[0], sizeof *row);
    xb = ut__alloc_array(ctx, 2 * (size_t)v->n[1] * (size_t)p->nb[0], sizeof *xb);
    yb = ut__alloc_array(ctx, 2 * col * (size_t)v->n[2], sizeof *yb);
    if (!row || !xb || !yb || !(p->empty = ut__calloc(ctx, nb, 1))) {
        ut__free(ctx, row);
        ut__free(ctx, xb);
        ut__free(ctx, yb);
        return ut__nomem(ctx, "the volume's min/max blocks");
    }
    for (l = 0; l < v->n[2]; l++)
        layer_ranges(v, p->nb, l, row, xb, yb + 2 * col * (size_t)l);
    for (b = 0, bz = 0; bz < p->nb[2]; bz++)
        for (k = 0; (size_t)k < col; k++, b++) {
            double mn = HUGE_VAL, mx = -HUGE_VAL;
            block_span(bz, v->n[2], &lo, &hi);
            for (l = lo; l <= hi; l++) {
                const double *r = yb + 2 * (col * (size_t)l + (size_t)k);
                mn = r[0] < mn ? r[0] : mn;
                mx = r[1] > mx ? r[1] : mx;
            }
            if (d->method == UT_VOLUME_COMPOSITE)
                p->empty[b] = tf_max_alpha(sc, v, mn, mx) <= 0;
            else if (d->method == UT_VOLUME_ISO)
                p->empty[b] = iso < mn || iso > mx;
        }
    ut__free(ctx, row);
    ut__free(ctx, xb);
    ut__free(ctx, yb);
    return UT_OK;
}

static size_t block_of(const ut__vol_prep *p, const double x[3], int c[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        int b = (int)floor(x[k] / UT__VOL_BLOCK);
        c[k] = b < 0 ? 0 : b >= p->nb[k] ? p->nb[k] - 1 : b;
    }
    return (size_t)c[0] + (size_t)p->nb[0] * ((size_t)c[1] + (size_t)p->nb[1] * c[2]);
}

/* The index-space gradient at x: central differences of one voxel, or the 3D Sobel
 * operator (the x derivative (-1 0 1) smoothed by (1 2 1) x (1 2 1) across, / 32, and
 * likewise for y and z) over the 26 reconstructed neighbours; both are exact on linear
 * fields.  Then the world-space gradient through the transpose of the world-to-index
 * matrix. */
ut_vec3d ut__vol_gradient(const ut__volume *v, ut_volume_interp f, const double x[3],
                          bool sobel)
{
    double g[3] = { 0, 0, 0 }, m[12];
    int r, c;
    if (sobel) {
        double n[27];
        int a, b;
        for (c = 0; c < 3; c++)
            for (b = 0; b < 3; b++)
                for (a = 0; a < 3; a++)
                    n[9 * c + 3 * b + a] = a == 1 && b == 1 && c == 1 ? 0 :
                                 ut__vol_sample(v, f, x[0] + a - 1, x[1] + b - 1, x[2] + c - 1);
        ut__vc_sobel(n, g);
    } else {
        double s6[6];
        for (c = 0; c < 6; c++)
            s6[c] = ut__vol_sample(v, f, x[0] + (c == 1) - (c == 0), x[1] + (c == 3) - (c == 2),
                                   x[2] + (c == 5) - (c == 4));
        ut__vc_central(s6, g);
    }
    for (r = 0; r < 3; r++)
        for (c = 0; c < 4; c++)
            m[4 * r + c] = v->w2i.m[r][c];
    return ut__vc_world_grad(m, g);
}

void ut__vol_light(const ut__rview *rv, const ut_material *m, ut_vec3d p, ut_vec3d g,
                   ut_vec3d eye, double c[3])
{
    double len = ut_v3d_length(g), dif = 0, spec = 0;
    ut_vec3d n, vdir;
    size_t i;
    int k;
    if (!(len > 1e-300))
        return;
    n = ut_v3d_scale(g, -1 / len);
    vdir = ut_v3d_normalize(ut_v3d_sub(eye, p));
    for (i = 0; i < rv->n_lights; i++) {
        const ut_light *l = &rv->lights[i];
        ut_vec3d L = l->kind == UT_LIGHT_KIND_DIRECTIONAL
                         ? ut_v3d_scale(ut_v3d_normalize(l->direction), -1)
                         : ut_v3d_normalize(ut_v3d_sub(l->position, p));
        ut_vec3d h = ut_v3d_normalize(ut_v3d_add(L, vdir));
        double lc = (l->color.x + l->color.y + l->color.z) / 3;
        ut__vc_light_terms(n, L, h, lc, m->ks, m->shine, &dif, &spec);
    }
    for (k = 0; k < 3; k++)
        c[k] = ut__vc_shade(c[k], m->ka, rv->ambient, m->kd, dif, m->ks, spec);
}

/* The index-space ray and its parameter range inside the box [0, n - 1]^3. */
static bool enter(const ut__vol_prep *vp, const ut__ray *r, double o[3], double dir[3],
                  double *t0, double *t1)
{
    ut_vec3d oi = ut_m4d_apply_point(&vp->v->w2i, r->o), di = ut_m4d_apply_vector(&vp->v->w2i,
                                                                                  r->d);
    double lo = r->tmin, hi = r->tmax;
    int k;
    o[0] = oi.x; o[1] = oi.y; o[2] = oi.z;
    dir[0] = di.x; dir[1] = di.y; dir[2] = di.z;
    for (k = 0; k < 3; k++)
        if (!ut__vc_slab(o[k], dir[k], vp->v->n[k] - 1, &lo, &hi))
            return false;
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
}

typedef struct ray_acc {
    double c[3], a;                /* composite: premultiplied colour, opacity */
    double m, sum;                 /* mip/minip: the extreme; average: the sum */
    size_t n;
    bool   hit, done;
} ray_acc;

/* The first isovalue crossing in (ta, tb], refined by bisection; shades it into acc. */
static void iso_hit(const vjob *jb, const ut__vol_prep *vp, const ut__ray *r, const double o[3],
                    const double dir[3], double ta, double fa, double tb, ray_acc *acc)
{
    const ut__vol_desc *d = jb->d;
    double x[3], c[4], iso = d->iso;
    int it, k;
    for (it = 0; it < (d->ref ? 60 : 30); it++) {
        double tm = 0.5 * (ta + tb), fm;
        for (k = 0; k < 3; k++)
            x[k] = o[k] + tm * dir[k];
        fm = ut__vol_sample(vp->v, d->interp, x[0], x[1], x[2]) - iso;
        if ((fm >= 0) == (fa >= 0) && fm != 0) {
            ta = tm;
            fa = fm;
        } else {
            tb = tm;
        }
    }
    for (k = 0; k < 3; k++)
        x[k] = o[k] + tb * dir[k];
    if (jb->sc->n_tf) {
        ut__vol_transfer(jb->sc, vp->v, iso, c);
    } else {
        c[0] = vp->m.color.x;
        c[1] = vp->m.color.y;
        c[2] = vp->m.color.z;
    }
    ut__vol_light(&jb->view, &vp->m, ut_v3d_add(r->o, ut_v3d_scale(r->d, tb)),
                  ut__vol_gradient(vp->v, d->interp, x, d->sobel), r->o, c);
    for (k = 0; k < 3; k++)
        acc->c[k] = c[k];
    acc->a = 1;
    acc->done = acc->hit = true;
}

/* One sample at ray parameter t (index point x) into acc. */
static void take(const vjob *jb, const ut__vol_prep *vp, const ut__ray *r, const double x[3],
                 double t, double s, ray_acc *acc, vworker *w)
{
    const ut__vol_desc *d = jb->d;
    double c[4], a;
    ut_vec3d g;
    int k;
    switch (d->method) {
    case UT_VOLUME_MIP: acc->m = acc->n && acc->m > s ? acc->m : s; break;
    case UT_VOLUME_MINIP: acc->m = acc->n && acc->m < s ? acc->m : s; break;
    case UT_VOLUME_AVERAGE: acc->sum += s; break;
    default:
        ut__vol_transfer(jb->sc, vp->v, s, c);
        if (!(c[3] > 0))
            break;
        g = ut__vol_gradient(vp->v, d->interp, x, d->sobel);
        if (d->gradient_opacity) {    /* Levoy: opaque where the value changes fast */
            c[3] *= ut__vc_gradop(ut_v3d_length(g) * vp->d0, vp->v->vmin, vp->v->vmax);
        }
        a = ut__vc_correct(c[3], jb->step);   /* dt / d0 = step */
        ut__vol_light(&jb->view, &vp->m, ut_v3d_add(r->o, ut_v3d_scale(r->d, t)), g, r->o, c);
        for (k = 0; k < 3; k++)
            acc->c[k] += (1 - acc->a) * a * c[k];
        acc->a += (1 - acc->a) * a;
        if (!d->ref && acc->a >= UT__VOL_OPAQUE) {
            acc->done = true;
            w->terminated++;
        }
    }
    acc->n++;
}

/* March one volume along r into acc: samples at t0 + (k + 1/2) dt while inside. */
static void march(const vjob *jb, const ut__vol_prep *vp, const ut__ray *r, ray_acc *acc,
                  vworker *w)
{
    const ut__vol_desc *d = jb->d;
    double o[3], dir[3], t0, t1, dt = jb->step * vp->d0, prev_t = 0, prev_f = 0;
    bool skip = !d->no_skip && !d->ref && vp->empty &&
                (d->method == UT_VOLUME_COMPOSITE || d->method == UT_VOLUME_ISO);
    size_t k, nk, taken_in = (size_t)-1;    /* iso: the empty block a sample was taken in */
    if (!enter(vp, r, o, dir, &t0, &t1))
        return;
    acc->hit = true;
    nk = (size_t)ut__vc_steps(t0, t1, dt);      /* midpoints t0 + (k + 1/2) dt <= t1 */
    for (k = 0; k < nk && !acc->done; k++) {
        double t = t0 + (k + 0.5) * dt, x[3], s;
        int c[3], i;
        for (i = 0; i < 3; i++)
            x[i] = o[i] + t * dir[i];
        if (skip) {
            size_t b = block_of(vp, x, c);
            if (vp->empty[b] && (d->method == UT_VOLUME_COMPOSITE || taken_in == b)) {
                /* no sample up to the block's exit can contribute (composite), or all have
                 * the sign of the last one taken in it (iso) */
                double te = ut__vc_block_exit(o, dir, c);
                size_t kn = (size_t)ut__vc_skip_to(te, t0, dt, (long)k, (long)nk);
                w->skipped += kn - k;
                k = kn - 1;
                continue;
            }
            taken_in = vp->empty[b] ? b : (size_t)-1;
        }
        s = ut__vol_sample(vp->v, d->interp, x[0], x[1], x[2]);
        w->samples++;
        if (d->method == UT_VOLUME_ISO) {
            double f = s - d->iso;
            if (acc->n && (f == 0 || (f > 0) != (prev_f > 0)))
                iso_hit(jb, vp, r, o, dir, prev_t, prev_f, t, acc);
            else if (!acc->n && f == 0)
                iso_hit(jb, vp, r, o, dir, t, f, t, acc);
            prev_t = t;
            prev_f = f;
            acc->n++;
            continue;
        }
        take(jb, vp, r, x, t, s, acc, w);
    }
}

/* The eye ray through raster point (x, y), as the ray tracer's (src/ray/trace.c). */
static void eye_ray(const vjob *jb, double x, double y, ut__ray *r)
{
    const ut__rview *v = &jb->view;
    double nx = 2 * x / jb->d->width - 1, ny = 1 - 2 * y / jb->d->height;
    if (v->ortho) {
        r->o = ut_v3d_add(v->from, ut_v3d_add(ut_v3d_scale(v->right, nx * v->half_h * v->aspect),
                                              ut_v3d_scale(v->up, ny * v->half_h)));
        r->d = v->fwd;
        r->tmin = v->hither;
        r->tmax = v->yon;
    } else {
        ut_vec3d d = ut_v3d_add(v->fwd, ut_v3d_add(ut_v3d_scale(v->right, nx * v->tan_h *
                                                                           v->aspect),
                                                   ut_v3d_scale(v->up, ny * v->tan_h)));
        double len = ut_v3d_length(d);
        r->o = v->from;
        r->d = ut_v3d_scale(d, 1 / len);
        r->tmin = v->hither * len;
        r->tmax = v->yon * len;
    }
}

/* The entry distance of r into vp's box (HUGE_VAL: it misses). */
static double entry(const ut__vol_prep *vp, const ut__ray *r)
{
    double o[3], dir[3], t0, t1;
    return enter(vp, r, o, dir, &t0, &t1) ? t0 : HUGE_VAL;
}

/* Opaque geometry first: the closest object hit ends the ray there (r->tmax) and its lit
 * material colour replaces the background behind the volumes. */
static void geometry(const vjob *jb, vworker *w, ut__ray *r, ut_vec3d *bg)
{
    ut__hit h;
    ut_vec3d p, ng, ns;
    ut_material m;
    double c[3];
    const ut__prim *pr;
    ut__ray_setup(r);
    h.t = r->tmax;
    h.prim = 0xffffffffu;
    if (!ut__rt_closest(&w->tc, r, &h))
        return;
    pr = &jb->rt.prims[h.prim];
    ut__prim_surface(&jb->rt, r, &h, &p, &ng, &ns);
    m = pr->material >= 0 && (size_t)pr->material < jb->sc->n_materials
            ? jb->sc->materials[pr->material]
            : ut_material_default();
    c[0] = pr->material >= 0 ? m.color.x : pr->front.x;
    c[1] = pr->material >= 0 ? m.color.y : pr->front.y;
    c[2] = pr->material >= 0 ? m.color.z : pr->front.z;
    ut__vol_light(&jb->view, &m, p, ut_v3d_scale(ns, -1), r->o, c);
    *bg = ut_v3d(c[0], c[1], c[2]);
    r->tmax = h.t;
}

static void pixel(const vjob *jb, vworker *w, int x, int y, float out[4])
{
    const ut__vol_desc *d = jb->d;
    ray_acc acc;
    ut__ray r;
    double col[3] = { 0, 0, 0 }, a = 0, ent[8];
    size_t order[8], i, j, n = jb->n_vp < 8 ? jb->n_vp : 8;
    int k;
    ut_vec3d bg = jb->view.bg;
    eye_ray(jb, x + 0.5, y + 0.5, &r);
    if (jb->geom)
        geometry(jb, w, &r, &bg);
    for (i = 0; i < n; i++) {                       /* volumes by entry distance */
        ent[i] = entry(&jb->vp[i], &r);
        for (j = i; j > 0 && ent[order[j - 1]] > ent[i]; j--)
            order[j] = order[j - 1];
        order[j] = i;
    }
    for (i = 0; i < n && a < 1; i++) {
        const ut__vol_prep *vp = &jb->vp[order[i]];
        const ut__volume *v = vp->v;
        if (ent[order[i]] == HUGE_VAL)
            continue;
        memset(&acc, 0, sizeof acc);
        march(jb, vp, &r, &acc, w);
        if (!acc.hit)
            continue;
        w->rays_hit++;
        if (d->method == UT_VOLUME_MIP || d->method == UT_VOLUME_MINIP ||
            d->method == UT_VOLUME_AVERAGE) {
            double m = d->method == UT_VOLUME_AVERAGE ? (acc.n ? acc.sum / acc.n : v->vmin) :
                       acc.n ? acc.m : v->vmin;
            acc.c[0] = acc.c[1] = acc.c[2] = ut__vc_grey(m, v->vmin, v->vmax);
            acc.a = 1;
        }
        for (k = 0; k < 3; k++)
            col[k] += (1 - a) * acc.c[k];
        a += (1 - a) * acc.a;
    }
    {
        double b3[3];
        b3[0] = bg.x;
        b3[1] = bg.y;
        b3[2] = bg.z;
        for (k = 0; k < 3; k++)
            out[k] = (float)(d->alpha ? col[k] : col[k] + (1 - a) * b3[k]);
    }
    out[3] = d->alpha ? (float)a : 1.0f;
}

static void tile_task(void *user, size_t t, int worker)
{
    const vjob *jb = user;
    vworker *w = &jb->w[worker];
    int tx = (int)(t % (size_t)jb->tiles_x) * TILE, ty = (int)(t / (size_t)jb->tiles_x) * TILE;
    int x, y, k;
    for (y = ty; y < ty + TILE && y < jb->d->height; y++)
        for (x = tx; x < tx + TILE && x < jb->d->width; x++) {
            float v[4];
            ut_image *img = jb->img;
            pixel(jb, w, x, y, v);
            if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
                memcpy(img->data + (size_t)y * img->stride + (size_t)x * 16, v, sizeof v);
            } else {
                uint8_t *p = img->data + (size_t)y * img->stride + (size_t)x * 4;
                for (k = 0; k < 4; k++)
                    p[k] = ut__unorm8(v[k]);
            }
        }
}

static void tile_progress(void *user, size_t done, size_t n)
{
    const ut__vol_desc *d = user;
    d->progress.fn(d->progress.user, 0.05 + 0.95 * (double)done / (double)n);
}

void ut__vol_prep_free(ut_context *ctx, ut__vol_prep *vp, size_t n)
{
    size_t i;
    for (i = 0; vp && i < n; i++)
        ut__free(ctx, vp[i].empty);
    ut__free(ctx, vp);
}

ut_status ut__vol_prepare(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                          ut__vol_prep *vp, ut_volume_stats *stats)
{
    size_t i;
    ut_status st;
    int k;
    for (i = 0; i < sc->n_volumes; i++) {
        ut__vol_prep *p = &vp[i];
        const ut__volume *v = sc->volumes[i];
        double iso = d->has_iso ? d->iso : 0.5 * (v->vmin + v->vmax);
        p->v = v;
        p->d0 = HUGE_VAL;
        for (k = 0; k < 3; k++) {
            ut_vec3d a = ut_v3d(v->i2w.m[0][k], v->i2w.m[1][k], v->i2w.m[2][k]);
            double l = ut_v3d_length(a);
            p->d0 = l < p->d0 ? l : p->d0;
        }
        p->m = v->material >= 0 && (size_t)v->material < sc->n_materials
                   ? sc->materials[v->material]
                   : ut_material_default();
        if ((st = blocks(ctx, sc, d, iso, p)) != UT_OK)
            return st;
        stats->blocks += (size_t)p->nb[0] * p->nb[1] * p->nb[2];
        for (k = 0; k < p->nb[0] * p->nb[1] * p->nb[2]; k++)
            stats->blocks_empty += p->empty[k];
        stats->volume_bytes += v->count * ut__voxel_size(v->type);
        stats->accel_bytes += (size_t)p->nb[0] * p->nb[1] * p->nb[2];
    }
    return UT_OK;
}

ut_status ut__volume_render(ut_context *ctx, const ut_scene *sc, const ut__vol_desc *d,
                            ut_image *img, ut_volume_stats *stats, ut__report *rep)
{
    vjob jb;
    ut__ray_desc rd;
    ut__vol_desc dd = *d;
    ut_status st;
    double t0 = ut__now_ms(), t1;
    size_t i, n_tiles;
    int threads = d->threads > 0 ? d->threads : 1;
    memset(&jb, 0, sizeof jb);
    memset(&rd, 0, sizeof rd);
    rd.width = d->width;
    rd.height = d->height;
    rd.view = d->view;
    if ((st = ut__rview_setup(ctx, sc, &rd, &jb.view)) != UT_OK)
        return st;
    if (!sc->n_volumes)
        return ut__fail(ctx, UT_ERR_ARG, "--mode volume: the scene holds no volume (add a "
                        "'volume' or 'field' statement, or load a .nrrd, .nhdr or .mhd)");
    if (d->method == UT_VOLUME_SPLAT) {
        t1 = ut__now_ms();
        rep->setup_ms = t1 - t0;
        st = ut__volume_splat(ctx, sc, d, &jb.view, img, stats);
        rep->render_ms = ut__now_ms() - t1;
        ut__rview_free(ctx, &jb.view);
        return st;
    }
    if (!dd.has_iso && sc->n_volumes)
        dd.iso = 0.5 * (sc->volumes[0]->vmin + sc->volumes[0]->vmax);
    dd.has_iso = true;
    jb.sc = sc;
    jb.d = &dd;
    jb.img = img;
    jb.step = d->ref && d->step > UT__VOL_REF_STEP ? UT__VOL_REF_STEP : d->step;
    jb.n_vp = sc->n_volumes;
    if (!(jb.vp = ut__calloc(ctx, jb.n_vp, sizeof *jb.vp)) ||
        !(jb.w = ut__calloc(ctx, (size_t)threads, sizeof *jb.w))) {
        st = ut__nomem(ctx, "the volume caster");
        goto done;
    }
    if ((st = ut__vol_prepare(ctx, sc, &dd, jb.vp, stats)) != UT_OK)
        goto done;
    if (sc->n_objects) {                       /* geometry in the volume: its BVH */
        jb.rt_built = true;
        if ((st = ut__rt_build(ctx, sc, 16, UT_ACCEL_BVH, &jb.rt)) != UT_OK)
            goto done;
        jb.geom = jb.rt.n_prims > 0;
        for (i = 0; i < (size_t)threads; i++) {
            jb.w[i].tc.rt = &jb.rt;
            jb.w[i].tc.cnt = &jb.w[i].cnt;
        }
    }
    jb.tiles_x = (d->width + TILE - 1) / TILE;
    n_tiles = (size_t)jb.tiles_x * (size_t)((d->height + TILE - 1) / TILE);
    t1 = ut__now_ms();
    rep->setup_ms = t1 - t0;
    st = ut__parallel_for_progress(ctx, threads, n_tiles, tile_task, &jb,
                                   d->progress.fn ? tile_progress : NULL, (void *)d);
    rep->render_ms = ut__now_ms() - t1;
    stats->rays = (size_t)d->width * (size_t)d->height;
    for (i = 0; i < (size_t)threads; i++) {
        stats->rays_hit += jb.w[i].rays_hit;
        stats->samples += jb.w[i].samples;
        stats->samples_skipped += jb.w[i].skipped;
        stats->rays_terminated += jb.w[i].terminated;
    }
    rep->bytes_allocated = stats->accel_bytes + jb.n_vp * sizeof *jb.vp +
                           (size_t)threads * sizeof *jb.w;
done:
    ut__vol_prep_free(ctx, jb.vp, jb.n_vp);
    ut__free(ctx, jb.w);
    ut__rview_free(ctx, &jb.view);
    if (jb.rt_built)
        ut__rt_free(&jb.rt);
    return st;
}
