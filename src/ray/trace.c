/* src/ray/trace.c: the Whitted ray tracer (docs/rendering.md, "Ray tracing") over the
 * traceable scene of rt_scene.c: eye rays through the rasterizer's camera (pixel centres,
 * N x N regular supersampling with the box filter, then the raster's tent3/tent5 pass if
 * asked; --spd: the 513 x 513 pixel corners), local light from ut__light_eval with shadow
 * rays, textures on textured triangles, mirror reflection weighted by Ks and Snell refraction
 * weighted by T, 16 x 16 tiles on the worker pool.
 * Every pixel depends on its own rays only: the image is the same for any thread count. */
#include "ray.h"
#include "../core/image_impl.h"
#include "../core/mat.h"
#include "../shade/shade.h"
#include <math.h>
#include <string.h>

#define TILE 16
/* the --spd corner colours, kept across renders (ut__keep_arena) */
static const ut__keep_tag keep_corners = { "the SPD corner colours" };

/* ---- shading ---- */

typedef struct worker {
    ut__tctx   tc;
    ut__rcount cnt;
    uint32_t  *vis;               /* the lights a shadow ray reached (n_lights) */
    uint32_t  *occ;               /* per light, the primitive that last blocked a shadow ray
                                   * towards it in this task (UINT32_MAX: none) */
    size_t     eye, eye_hit, reflect, refract, shadow;
    char       pad[64];           /* keeps the next worker's tc off this one's counters */
} worker;

typedef struct job {
    const ut__rt   *rt;
    const ut_scene *sc;
    const ut__ray_desc *d;
    ut_image       *img;
    worker         *w;
    const ut_light *lights;       /* the scene's, or the headlight */
    size_t          n_lights;
    ut__lightenv    env;          /* the same lights and the materials as records */
    ut_vec3d        bg;
    ut_vec3d        from, fwd, right, up;
    double          tan_h, aspect, half_h;   /* perspective: tan(fov/2); ortho: height/2 */
    bool            ortho;
    double          hither, yon;
    int             tiles_x;
    float          *corners;      /* --spd: (W+1) x (H+1) RGB, or RGB and hit under alpha */
    int             cs;           /* floats a corner: 3, or 4 under alpha */
    float          *pix;          /* tent filters: the box-resolved W x H RGBA, or NULL */
    bool            packets;      /* eye rays in 4 x 2 BVH packets (switch "single-rays" off) */
    bool            shadow_cache; /* occ first (switch "shadow-cache" off: not) */
} job;

static void shade(const job *jb, worker *w, const ut__ray *r, int depth, double weight,
                  double out[3]);

static void spawn(const job *jb, worker *w, ut_vec3d p, ut_vec3d side, double scale,
                  ut_vec3d dir, int depth, double weight, double out[3])
{
    ut__ray s;
    s.o = ut__offset(p, side, scale);
    s.d = dir;
    s.tmin = 0;
    s.tmax = HUGE_VAL;
    ut__ray_setup(&s);
    shade(jb, w, &s, depth, weight, out);
}

/* The texture colour of a textured triangle hit (as the rasterizer: the texture's colour is C).
 * Eye rays filter over a ray-cone footprint: the pixel's spread at the hit distance (the
 * sample's under supersampling), widened by 1 / |cos| of the incidence, times the lengths of
 * the uv gradients in the triangle's plane (isotropic); secondary rays sample at a point. */
static ut_vec3f texel(const job *jb, const ut__hit *h, const ut__prim *pr, int depth,
                      ut_vec3d dn, ut_vec3d ng, ut_vec3f C)
{
    const ut__texture *t = ut__scene_material_texture(jb->sc, pr->material);
    const double *b = h->b;
    float u, v, d[4], rgba[4];
    bool point = depth > 1;
    if (!t)
        return C;
    u = (float)(b[0] * pr->uv[0].x + b[1] * pr->uv[1].x + b[2] * pr->uv[2].x);
    v = (float)(b[0] * pr->uv[0].y + b[1] * pr->uv[1].y + b[2] * pr->uv[2].y);
    point |= pr->uv_grad[0] == 0 && pr->uv_grad[1] == 0;     /* degenerate: no footprint */
    if (!point) {                 /* the gradients are the triangle's (rt_scene.c add_tri) */
        double n = jb->d->spd ? 1 : jb->d->ss > 1 ? jb->d->ss : 1;
        double spread = (jb->ortho ? 2 * jb->half_h : 2 * jb->tan_h * h->t) /
                        ((jb->d->full_h ? jb->d->full_h : jb->d->height) * n);
        double cosv = fabs(ut__v3_dot(dn, ng)), wdt = spread / (cosv > 0.05 ? cosv : 0.05);
        d[0] = (float)(wdt * pr->uv_grad[0]);
        d[1] = d[2] = 0;
        d[3] = (float)(wdt * pr->uv_grad[1]);
    }
    ut__texture_sample(t, u, v, point ? NULL : d, rgba);
    C.x = rgba[0];
    C.y = rgba[1];
    C.z = rgba[2];
    return C;
}

/* A hit's surface as shading reads it: the primitive, the point, the geometric and shading
 * normals, and the same facing the incoming ray. */
typedef struct surf {
    const ut__prim *pr;
    ut_vec3d p, ng, ns, dn, nf, nsf;
    bool entering;
} surf;

static void surface(const ut__rt *rt, const ut__ray *r, const ut__hit *h, surf *f)
{
    f->pr = &rt->prims[h->prim];
    ut__prim_surface(rt, r, h, &f->p, &f->ng, &f->ns);
    f->dn = ut__v3_normalize(r->d);
    f->entering = ut__v3_dot(f->dn, f->ng) < 0;
    f->nf = f->entering ? f->ng : ut__v3_scale(f->ng, -1);     /* faces the incoming ray */
    f->nsf = f->entering ? f->ns : ut__v3_scale(f->ns, -1);
}

/* The shadow ray from the hit f towards light l; false when the surface faces away from it
 * (no shadow ray: SPD rule 10). */
static bool shadow_ray(const surf *f, const ut_light *l, ut__ray *s)
{
    ut_vec3d L = l->kind == UT_LIGHT_KIND_DIRECTIONAL ? ut__v3_scale(l->direction, -1)
                                                      : ut__v3_sub(l->position, f->p);
    if (!(ut__v3_dot(f->nsf, L) > 0))
        return false;
    s->o = ut__offset(f->p, ut__v3_dot(L, f->nf) >= 0 ? f->nf : ut__v3_scale(f->nf, -1),
                      f->pr->scale);
    if (l->kind == UT_LIGHT_KIND_DIRECTIONAL) {
        s->d = ut__v3_normalize(L);
        s->tmax = HUGE_VAL;
    } else {
        s->d = ut__v3_sub(l->position, s->o);     /* the light at t = 1 */
        s->tmax = 1;
    }
    s->tmin = 0;
    ut__ray_setup(s);
    return true;
}

/* The lights whose shadow rays a packet has traced already (PK_LIGHTS at most). */
#define PK_LIGHTS 8
enum { OCC_UNKNOWN = -1, OCC_CLEAR = 0, OCC_BLOCKED = 1 };

static void shade_hit(const job *jb, worker *w, const ut__ray *r, const ut__hit *h,
                      const signed char *occl, int depth, double weight, double out[3]);

/* Whitted: I = Ia ka C + sum over lights reached (N.L > 0, shadow ray unblocked) of
 * Il (kd C N.L + ks (N.H)^shine) [src/shade/phong.h] + ks I(reflected) + T I(refracted).
 * Two-pass (d->diffuse): on a solved surface Ia ka C + Il kd C N.L is the radiosity's B / pi. */
static void shade(const job *jb, worker *w, const ut__ray *r, int depth, double weight,
                  double out[3])
{
    ut__hit h;
    h.t = r->tmax;
    h.prim = UINT32_MAX;
    if (!ut__rt_closest(&w->tc, r, &h)) {
        out[0] = jb->bg.x;
        out[1] = jb->bg.y;
        out[2] = jb->bg.z;
        return;
    }
    shade_hit(jb, w, r, &h, NULL, depth, weight, out);
}

/* Whether shadow ray s towards light i is blocked.  With the shadow cache (Haines and
 * Greenberg's, "The Light Buffer", 1986) the primitive that last blocked a shadow ray
 * towards that light in this task is tested first: blocked is a property of the ray (some
 * primitive hit in (tmin, tmax)), which the accelerator finds whenever one exists, so the
 * answer is the same with or without the cache; only the tests counted change. */
static int shadow_test(const job *jb, worker *w, size_t i, const ut__ray *s)
{
    uint32_t c = w->occ[i];
    if (jb->shadow_cache && c != UINT32_MAX && ut__prim_any(&w->tc, c, s))
        return OCC_BLOCKED;
    if (!ut__rt_any(&w->tc, s))
        return OCC_CLEAR;
    w->occ[i] = w->cnt.occluder;
    return OCC_BLOCKED;
}

/* shade after the closest hit h; occl (or NULL): per light below PK_LIGHTS, its shadow ray's
 * result when a packet traced it already. */
static void shade_hit(const job *jb, worker *w, const ut__ray *r, const ut__hit *h,
                      const signed char *occl, int depth, double weight, double out[3])
{
    const ut__prim *pr;
    const double *m;
    surf sf;
    ut_vec3d p, ng, dn, nf, nsf, V;
    ut_vec3f C;
    float col[4];
    double kr, kt, rd[3];
    bool entering;
    size_t i, nv = 0;
    if (depth == 1)
        w->eye_hit++;
    surface(jb->rt, r, h, &sf);
    pr = sf.pr;
    p = sf.p;
    ng = sf.ng;
    dn = sf.dn;
    nf = sf.nf;
    nsf = sf.nsf;
    entering = sf.entering;
    V = ut__v3_scale(dn, -1);
    m = ut__lightenv_material(&jb->env, pr->material);
    C = entering ? pr->front : pr->back;
    if (pr->has_uv)
        C = texel(jb, h, pr, depth, dn, ng, C);
    rd[0] = rd[1] = rd[2] = 0;
    if (jb->d->diffuse) {         /* the radiosity's radiance replaces ambient and diffuse */
        ut_vec3d in = pr->kind != UT__PRIM_TRI ? p : ut__v3_scale(ut__v3_add(ut__v3_add(
                          pr->p[0], pr->p[1]), pr->p[2]), 1.0 / 3);
        if (jb->d->diffuse(jb->d->diffuse_user, pr->obj, p, ng, in, rd))
            C.x = C.y = C.z = 0;
    }
    for (i = 0; i < jb->n_lights; i++) {
        ut__ray s;
        int o = occl && i < PK_LIGHTS ? occl[i] : OCC_UNKNOWN;
        if (!shadow_ray(&sf, &jb->lights[i], &s))
            continue;
        w->shadow++;
        if (o == OCC_UNKNOWN)
            o = shadow_test(jb, w, i, &s);
        if (o == OCC_CLEAR)
            w->vis[nv++] = (uint32_t)i;
    }
    /* the local light of the lights reached (phong.h), a float colour */
    ut__light_eval_some(&jb->env, m, C, p, nsf, V, w->vis, nv, col);
    out[0] = col[0] + rd[0];
    out[1] = col[1] + rd[1];
    out[2] = col[2] + rd[2];
    if (depth >= jb->d->depth)
        return;
    kr = m[UT_MT_KS];
    kt = m[UT_MT_TRANSMIT];
    if (kt > 0) {
        double eta = entering ? 1.0 / m[UT_MT_IOR] : m[UT_MT_IOR];
        ut_vec3d tdir;
        if (!ut__transmit_dir(dn, nsf, nf, eta, &tdir)) {  /* total internal reflection */
            kr += kt;
            kt = 0;
        } else if (jb->d->spd || weight * kt >= UT__RAY_CUTOFF) {
            double c3[3];
            w->refract++;
            spawn(jb, w, p, ut__v3_scale(nf, -1), pr->scale, tdir, depth + 1, weight * kt, c3);
            for (i = 0; i < 3; i++)
                out[i] += kt * c3[i];
        }
    }
    /* SPD rule 8: rays hitting reflective or transmitting surfaces spawn reflection rays,
     * so under --spd a transmitter with Ks = 0 spawns one too (of weight 0) */
    if ((kr > 0 && (jb->d->spd || weight * kr >= UT__RAY_CUTOFF)) ||
        (jb->d->spd && m[UT_MT_TRANSMIT] > 0)) {
        double c3[3];
        w->reflect++;
        spawn(jb, w, p, nf, pr->scale, ut__reflect_dir(dn, nsf, nf), depth + 1, weight * kr,
              c3);
        for (i = 0; i < 3; i++)
            out[i] += kr * c3[i];
    }
}

/* The eye ray through raster point (x, y) (row 0 at the top), as the rasterizer's camera. */
static void eye_ray(const job *jb, double x, double y, ut__ray *r)
{
    const ut__ray_desc *rd = jb->d;    /* x, y: raster points of the whole frame */
    double nx = 2 * x / (rd->full_w ? rd->full_w : rd->width) - 1;
    double ny = 1 - 2 * y / (rd->full_h ? rd->full_h : rd->height);
    if (jb->ortho) {
        r->o = ut__v3_add(jb->from, ut__v3_add(ut__v3_scale(jb->right, nx * jb->half_h *
                                                                        jb->aspect),
                                               ut__v3_scale(jb->up, ny * jb->half_h)));
        r->d = jb->fwd;
        r->tmin = jb->hither;
        r->tmax = jb->yon;
    } else {
        ut_vec3d d = ut__v3_add(jb->fwd,
                                ut__v3_add(ut__v3_scale(jb->right, nx * jb->tan_h * jb->aspect),
                                           ut__v3_scale(jb->up, ny * jb->tan_h)));
        double len = ut__v3_length(d);
        r->o = jb->from;
        r->d = ut__v3_scale(d, 1 / len);
        r->tmin = jb->hither * len;      /* view depth = t / len along the unit ray */
        r->tmax = jb->yon * len;
    }
    ut__ray_setup(r);
}

/* One eye ray's colour; returns whether it hit (under alpha a miss is transparent black). */
static bool sample(const job *jb, worker *w, double x, double y, double c[3])
{
    ut__ray r;
    size_t hits = w->eye_hit;
    eye_ray(jb, x, y, &r);
    w->eye++;
    shade(jb, w, &r, 1, 1.0, c);
    if (w->eye_hit != hits)
        return true;
    if (jb->d->alpha)
        c[0] = c[1] = c[2] = 0;
    return false;
}

static void store_pixel(ut_image *img, int x, int y, const float v[4])
{
    int k;
    if (img->format == UT_PIXEL_FORMAT_RGBAF32) {
        memcpy(img->data + (size_t)y * img->stride + (size_t)x * 16, v, 4 * sizeof *v);
    } else {
        uint8_t *d = img->data + (size_t)y * img->stride + (size_t)x * 4;
        for (k = 0; k < 4; k++)
            d[k] = ut__unorm8(v[k]);
    }
}

/* The box-resolved colour and alpha of pixel (x, y): into the image, or into jb->pix for the
 * tent. */
static void put_pixel(const job *jb, int x, int y, const double c[3], double alpha)
{
    float v[4];
    v[0] = (float)c[0];
    v[1] = (float)c[1];
    v[2] = (float)c[2];
    v[3] = (float)alpha;
    if (jb->pix)
        memcpy(jb->pix + 4 * ((size_t)y * jb->d->width + x), v, sizeof v);
    else
        store_pixel(jb->img, x, y, v);
}

/* Eight eye rays through raster points (x[k], y[k]) as one BVH packet: the colours and hits
 * sample gives them one at a time.  When every lane hits, the shadow rays towards each of
 * the first PK_LIGHTS lights go as one packet too where every lane's surface faces it. */
static void sample8(const job *jb, worker *w, const double *x, const double *y,
                    double c[][3], bool *hit)
{
    ut__ray r[UT__PACKET], s[UT__PACKET];
    ut__hit h[UT__PACKET];
    signed char occl[UT__PACKET][PK_LIGHTS];
    unsigned got;
    int k;
    for (k = 0; k < UT__PACKET; k++) {
        eye_ray(jb, x[k], y[k], &r[k]);
        h[k].t = r[k].tmax;
        h[k].prim = UINT32_MAX;
        memset(occl[k], OCC_UNKNOWN, sizeof occl[k]);
    }
    w->eye += UT__PACKET;
    got = ut__bvh_closest8(&w->tc, r, h);
    if (got == (1u << UT__PACKET) - 1) {
        surf sf[UT__PACKET];
        size_t li;
        for (k = 0; k < UT__PACKET; k++)
            surface(jb->rt, &r[k], &h[k], &sf[k]);
        for (li = 0; li < jb->n_lights && li < PK_LIGHTS; li++) {
            unsigned o;
            for (k = 0; k < UT__PACKET && shadow_ray(&sf[k], &jb->lights[li], &s[k]); k++)
                ;
            if (k < UT__PACKET)
                continue;
            o = ut__bvh_any8(&w->tc, s);
            for (k = 0; k < UT__PACKET; k++)
                occl[k][li] = (signed char)(o >> k & 1 ? OCC_BLOCKED : OCC_CLEAR);
        }
    }
    for (k = 0; k < UT__PACKET; k++) {
        hit[k] = got >> k & 1;
        if (hit[k]) {
            shade_hit(jb, w, &r[k], &h[k], occl[k], 1, 1.0, c[k]);
        } else if (jb->d->alpha) {
            c[k][0] = c[k][1] = c[k][2] = 0;
        } else {
            c[k][0] = jb->bg.x;
            c[k][1] = jb->bg.y;
            c[k][2] = jb->bg.z;
        }
    }
}

/* The bw x bh pixels from (x0, y0) (4 x 2 at most): each sample position of the pixels at
 * once, as one packet when the job uses packets and the block is whole, else ray by ray;
 * each pixel's samples are summed in the same order either way. */
static void block(const job *jb, worker *w, int x0, int y0, int bw, int bh)
{
    int ss = jb->d->ss, f = (int)jb->d->filter, tw = ut__tent_sum(f, ss), n = bw * bh;
    int hit[UT__PACKET] = { 0 }, a, b, k;
    double acc[UT__PACKET][3], c[UT__PACKET][3], sx[UT__PACKET], sy[UT__PACKET];
    bool hb[UT__PACKET], pk = jb->packets && n == UT__PACKET;
    memset(acc, 0, sizeof acc);
    for (b = 0; b < ss; b++)
        for (a = 0; a < ss; a++) {
            int wab = ut__tent_w(f, ss, b) * ut__tent_w(f, ss, a);
            for (k = 0; k < n; k++) {
                sx[k] = ut__subsample(x0 + k % bw + jb->d->off_x, a, ss);
                sy[k] = ut__subsample(y0 + k / bw + jb->d->off_y, b, ss);
            }
            if (pk)
                sample8(jb, w, sx, sy, c, hb);
            else
                for (k = 0; k < n; k++)
                    hb[k] = sample(jb, w, sx[k], sy[k], c[k]);
            for (k = 0; k < n; k++) {
                hit[k] += wab * hb[k];
                ut__acc3(acc[k], c[k], wab);
            }
        }
    for (k = 0; k < n; k++) {
        ut__div3(acc[k], tw * tw);
        put_pixel(jb, x0 + k % bw, y0 + k / bw, acc[k],
                  jb->d->alpha ? (double)hit[k] / (tw * tw) : 1);
    }
}

/* A task starts with an empty shadow cache, so that what it counts does not depend on the
 * worker it runs on, nor on the tasks that worker ran before. */
static void forget_occluders(const job *jb, worker *w)
{
    size_t i;
    for (i = 0; i < jb->n_lights; i++)
        w->occ[i] = UINT32_MAX;
}

/* A tile in blocks of 4 x 2 pixels (TILE is a multiple of both). */
static void tile_task(void *user, size_t i, int wi)
{
    const job *jb = user;
    worker *w = &jb->w[wi];
    forget_occluders(jb, w);
    int tx = (int)(i % (size_t)jb->tiles_x) * TILE, ty = (int)(i / (size_t)jb->tiles_x) * TILE;
    int x, y, W = jb->d->width, H = jb->d->height;
    for (y = ty; y < ty + TILE && y < H; y += 2)
        for (x = tx; x < tx + TILE && x < W; x += 4)
            block(jb, w, x, y, W - x < 4 ? W - x : 4, H - y < 2 ? H - y : 2);
}

/* --spd: the bw x bh corners from (x0, y0) (4 x 2 at most), each traced once, as one packet
 * when the job uses packets and the block is whole (sample8), else ray by ray. */
static void corner_block(const job *jb, worker *w, int x0, int y0, int bw, int bh)
{
    double c[UT__PACKET][3], sx[UT__PACKET], sy[UT__PACKET];
    bool hb[UT__PACKET];
    int k, n = bw * bh, W1 = jb->d->width + 1;
    for (k = 0; k < n; k++) {
        sx[k] = x0 + k % bw + jb->d->off_x;
        sy[k] = y0 + k / bw + jb->d->off_y;
    }
    if (jb->packets && n == UT__PACKET)
        sample8(jb, w, sx, sy, c, hb);
    else
        for (k = 0; k < n; k++)
            hb[k] = sample(jb, w, sx[k], sy[k], c[k]);
    for (k = 0; k < n; k++) {
        float *d = jb->corners + (size_t)jb->cs * ((size_t)(y0 + k / bw) * W1 + x0 + k % bw);
        d[0] = (float)c[k][0];
        d[1] = (float)c[k][1];
        d[2] = (float)c[k][2];
        if (jb->cs == 4)
            d[3] = hb[k] ? 1.0f : 0.0f;
    }
}

/* --spd: tiles of pixel corners (W + 1) x (H + 1) in blocks of 4 x 2 corners. */
static void corner_task(void *user, size_t i, int wi)
{
    const job *jb = user;
    worker *w = &jb->w[wi];
    forget_occluders(jb, w);
    int W1 = jb->d->width + 1, H1 = jb->d->height + 1;
    int tx = (int)(i % (size_t)jb->tiles_x) * TILE, ty = (int)(i / (size_t)jb->tiles_x) * TILE;
    int x, y, xe = tx + TILE < W1 ? tx + TILE : W1, ye = ty + TILE < H1 ? ty + TILE : H1;
    for (y = ty; y < ye; y += 2)
        for (x = tx; x < xe; x += 4)
            corner_block(jb, w, x, y, xe - x < 4 ? xe - x : 4, ye - y < 2 ? ye - y : 2);
}

/* The image from colours traced elsewhere (the OpenCL engine), as tile_task / corner_task
 * and the passes after them would store them: rgb holds W x H box-resolved pixels or, under
 * --spd, (W + 1) x (H + 1) corners, each already rounded to float. */
/* ut__ray_finish's rows: FINISH_ROWS of them a task. */
#define FINISH_ROWS 16
typedef struct finish_job {
    const job   *jb;
    const float *rgb;
} finish_job;

static void finish_task(void *user, size_t i, int wi)
{
    const finish_job *fj = user;
    const ut__ray_desc *d = fj->jb->d;
    int x, y, k, W1 = d->width + 1, y0 = (int)i * FINISH_ROWS;
    (void)wi;
    for (y = y0; y < y0 + FINISH_ROWS && y < d->height; y++)
        for (x = 0; x < d->width; x++) {
            double c[3];
            if (d->spd) {
                const float *a = fj->rgb + 3 * ((size_t)y * W1 + x), *b = a + 3 * W1;
                for (k = 0; k < 3; k++)
                    c[k] = 0.25 * ((double)a[k] + a[k + 3] + b[k] + b[k + 3]);
            } else {
                const float *a = fj->rgb + 3 * ((size_t)y * d->width + x);
                for (k = 0; k < 3; k++)
                    c[k] = a[k];
            }
            put_pixel(fj->jb, x, y, c, 1);
        }
}

ut_status ut__ray_finish(ut_context *ctx, const ut__ray_desc *d, const float *rgb,
                         ut_image *img)
{
    job jb;
    finish_job fj;
    ut_status st = UT_OK;
    int x, y;
    memset(&jb, 0, sizeof jb);
    jb.d = d;
    jb.img = img;
    if (ut__filter_blurs(d->filter)) {
        size_t n = (size_t)d->width * (size_t)d->height * 4;
        if (!(jb.pix = ut__calloc(ctx, n, sizeof *jb.pix)))
            return ut__nomem(ctx, "the tent filter's image");
    }
    fj.jb = &jb;
    fj.rgb = rgb;
    if ((st = ut__parallel_for(ctx, d->threads, ((size_t)d->height + FINISH_ROWS - 1) /
                               FINISH_ROWS, finish_task, &fj)) != UT_OK) {
        ut__free(ctx, jb.pix);
        return st;
    }
    if (jb.pix) {
        st = ut__resolve_blur(ctx, d->width, d->height,
                              d->filter,
                              jb.pix);
        for (y = 0; st == UT_OK && y < d->height; y++)
            for (x = 0; x < d->width; x++)
                store_pixel(img, x, y, jb.pix + 4 * ((size_t)y * d->width + x));
    }
    ut__free(ctx, jb.pix);
    return st;
}

static void tile_progress(void *user, size_t done, size_t n)
{
    const ut__ray_desc *d = user;
    d->progress.fn(d->progress.user, 0.1 + 0.9 * (double)done / (double)n);
}

ut_status ut__rview_setup(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                          ut__rview *v)
{
    ut_camera cam;
    ut_status st;
    int fw = d->full_w ? d->full_w : d->width, fh = d->full_h ? d->full_h : d->height;
    memset(v, 0, sizeof *v);
    if ((st = ut_scene_view(sc, d->view, (double)fw / fh, &cam)) != UT_OK)
        return st;
    v->from = cam.from;
    v->fwd = ut__v3_normalize(ut__v3_sub(cam.at, cam.from));
    v->right = ut__v3_normalize(ut__v3_cross(v->fwd, cam.up));
    if (v->right.x == 0 && v->right.y == 0 && v->right.z == 0)
        return ut__fail(ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to the "
                        "view direction");
    v->up = ut__v3_cross(v->right, v->fwd);
    v->ortho = cam.projection == UT_PROJECTION_ORTHO;
    v->tan_h = tan(cam.fov_deg * 3.14159265358979323846 / 360);
    v->half_h = cam.ortho_height / 2;
    v->aspect = (double)fw / fh;
    v->hither = cam.hither;
    v->yon = cam.yon > cam.hither ? cam.yon : HUGE_VAL;
    v->bg = sc->has_background ? ut__v3_from_f(sc->background)
                               : ut__v3(20 / 255.0, 92 / 255.0, 192 / 255.0);
    v->ambient = sc->ambient;
    if (sc->n_lights) {
        v->lights = sc->lights;
        v->n_lights = sc->n_lights;
    } else {                    /* as the rasterizer: a white headlight along the view */
        memset(&v->head, 0, sizeof v->head);
        v->head.kind = UT_LIGHT_KIND_DIRECTIONAL;
        v->head.direction = v->fwd;
        v->head.color.x = v->head.color.y = v->head.color.z = 1;
        v->lights = &v->head;
        v->n_lights = 1;
    }
    return UT_OK;
}

void ut__rview_free(ut_context *ctx, ut__rview *v)
{
    (void)ctx;
    memset(v, 0, sizeof *v);
}

/* The workers' scratch: the lights a shadow ray reached, the shadow cache and, for the grid,
 * the mailboxes;
 * *scratch grows by their bytes. */
static ut_status workers(ut_context *ctx, job *jb, const ut__rt *rt, int threads,
                         size_t *scratch)
{
    int k;
    if (!(jb->w = ut__calloc(ctx, (size_t)threads, sizeof *jb->w)))
        return ut__nomem(ctx, "ray workers");
    for (k = 0; k < threads; k++) {
        worker *w = &jb->w[k];
        w->tc.rt = rt;
        w->tc.cnt = &w->cnt;
        w->vis = ut__calloc(ctx, 2 * jb->n_lights, sizeof *w->vis);
        w->occ = w->vis ? w->vis + jb->n_lights : NULL;
        if (jb->d->accel == UT_ACCEL_GRID)
            w->tc.mail = ut__calloc(ctx, rt->n_prims ? rt->n_prims : 1, sizeof *w->tc.mail);
        if (!w->vis || (jb->d->accel == UT_ACCEL_GRID && !w->tc.mail))
            return ut__nomem(ctx, "ray worker scratch");
        *scratch += 2 * jb->n_lights * sizeof *w->vis +
                    (jb->d->accel == UT_ACCEL_GRID ? rt->n_prims * sizeof *w->tc.mail : 0);
    }
    return UT_OK;
}

/* The workers' counters summed, and the scene's and the accelerator's figures. */
static void count(const job *jb, const ut__rt *rt, int threads, ut_ray_stats *stats)
{
    const ut__ray_desc *d = jb->d;
    size_t i;
    int k;
    for (k = 0; k < threads; k++) {
        const worker *w = &jb->w[k];
        stats->eye += w->eye;
        stats->eye_hit += w->eye_hit;
        stats->reflect += w->reflect;
        stats->refract += w->refract;
        stats->shadow += w->shadow;
        stats->tests_triangle += w->cnt.tests[UT__PRIM_TRI];
        stats->tests_sphere += w->cnt.tests[UT__PRIM_SPHERE];
        stats->tests_cone += w->cnt.tests[UT__PRIM_CONE];
        stats->tests_quadric += w->cnt.tests[UT__PRIM_QUADRIC];
        stats->node_tests += w->cnt.node_tests;
    }
    for (i = 0; i < rt->n_prims; i++)
        stats->triangles += rt->prims[i].kind == UT__PRIM_TRI;
    stats->primitives = rt->n_prims;
    stats->nodes = d->accel == UT_ACCEL_BVH    ? ut__bvh_size(rt)
                   : d->accel == UT_ACCEL_GRID ? (size_t)rt->grid.n[0] * rt->grid.n[1] *
                                                     rt->grid.n[2]
                                               : 0;
    stats->accel_bytes = rt->accel_bytes;
    stats->build_ms = rt->build_ms;
    stats->accel_reused = rt->accel_reused;
}

ut_status ut__render_ray(ut_context *ctx, const ut_scene *sc, const ut__ray_desc *d,
                         ut_image *img, ut_ray_stats *stats, ut__report *rep)
{
    ut__rt rt;
    job jb;
    ut__rview v;
    ut_status st;
    double t0 = ut__now_ms(), t1;
    int threads = d->threads, k;
    size_t n_tiles, scratch = 0;
    int tess = d->tess ? d->tess : 16;
    memset(&jb, 0, sizeof jb);
    memset(&rt, 0, sizeof rt);
    if ((st = ut__rview_setup(ctx, sc, d, &v)) != UT_OK)
        return st;
    jb.from = v.from;
    jb.fwd = v.fwd;
    jb.right = v.right;
    jb.up = v.up;
    jb.ortho = v.ortho;
    jb.tan_h = v.tan_h;
    jb.half_h = v.half_h;
    jb.aspect = v.aspect;
    jb.hither = v.hither;
    jb.yon = v.yon;
    jb.d = d;
    jb.sc = sc;
    jb.img = img;
    jb.bg = v.bg;
    jb.lights = v.lights;
    jb.n_lights = v.n_lights;
    if ((st = ut__lightenv_init(ctx, &jb.env, v.lights, v.n_lights, sc->materials,
                                sc->n_materials, v.ambient, d->lighting)) != UT_OK ||
        (st = ut__rt_build_threads(ctx, sc, tess, d->accel, threads, &rt)) != UT_OK)
        goto done;
    jb.rt = &rt;
    jb.packets = rt.accel == UT_ACCEL_BVH && ut__test_off(ctx, "single-rays");
    jb.shadow_cache = !ut__test_off(ctx, "shadow-cache");
    if ((st = workers(ctx, &jb, &rt, threads, &scratch)) != UT_OK)
        goto done;
    if (ut__filter_blurs(d->filter)) {
        size_t n = (size_t)d->width * (size_t)d->height * 4;
        if (!(jb.pix = ut__calloc(ctx, n, sizeof *jb.pix))) {
            st = ut__nomem(ctx, "the tent filter's image");
            goto done;
        }
        scratch += 2 * n * sizeof *jb.pix;
    }
    if (d->spd) {
        /* kept across renders (ut__keep_arena): every corner is written before it is read */
        size_t n;
        jb.cs = d->alpha ? 4 : 3;
        n = (size_t)(d->width + 1) * (size_t)(d->height + 1) * (size_t)jb.cs;
        if (n > (size_t)-1 / sizeof *jb.corners ||
            !(jb.corners = ut__keep_arena(ctx, &keep_corners, n * sizeof *jb.corners))) {
            st = ut__nomem(ctx, "the SPD corner colours");
            goto done;
        }
        scratch += n * sizeof *jb.corners;
        jb.tiles_x = (d->width + 1 + TILE - 1) / TILE;
        n_tiles = (size_t)jb.tiles_x * (size_t)((d->height + 1 + TILE - 1) / TILE);
    } else {
        jb.tiles_x = (d->width + TILE - 1) / TILE;
        n_tiles = (size_t)jb.tiles_x * (size_t)((d->height + TILE - 1) / TILE);
    }
    t1 = ut__now_ms();
    rep->setup_ms = t1 - t0;
    if (d->progress.fn)
        d->progress.fn(d->progress.user, 0.1);
    st = ut__parallel_for_progress(ctx, threads, n_tiles, d->spd ? corner_task : tile_task, &jb,
                                   d->progress.fn ? tile_progress : NULL, (void *)d);
    if (st == UT_OK && d->spd) {   /* each pixel: the mean of its four corners */
        int x, y, W1 = d->width + 1;
        for (y = 0; y < d->height; y++)
            for (x = 0; x < d->width; x++) {
                const float *a = jb.corners + (size_t)jb.cs * ((size_t)y * W1 + x);
                const float *b = a + (size_t)jb.cs * W1;
                int cs = jb.cs;
                double c[3];
                for (k = 0; k < 3; k++)
                    c[k] = 0.25 * ((double)a[k] + a[k + cs] + b[k] + b[k + cs]);
                /* alpha: the fraction of the pixel's four corner rays that hit */
                put_pixel(&jb, x, y, c, cs == 4 ? 0.25 * ((double)a[3] + a[7] + b[3] + b[7])
                                                : 1);
            }
    }
    if (st == UT_OK && jb.pix) {   /* the tent over the box-resolved pixels, as the raster */
        int x, y;
        st = ut__resolve_blur(ctx, d->width, d->height,
                              d->filter,
                              jb.pix);
        for (y = 0; st == UT_OK && y < d->height; y++)
            for (x = 0; x < d->width; x++)
                store_pixel(img, x, y, jb.pix + 4 * ((size_t)y * d->width + x));
    }
    rep->render_ms = ut__now_ms() - t1;
    count(&jb, &rt, threads, stats);
    rep->bytes_allocated = rt.cap_prims * sizeof *rt.prims + rt.n_prims * sizeof *rt.box +
                             rt.cap_xfs * sizeof *rt.xfs + rt.accel_bytes + scratch +
                             (size_t)threads * sizeof *jb.w;
done:
    if (jb.w)
        for (k = 0; k < threads; k++) {
            ut__free(ctx, jb.w[k].vis);
            ut__free(ctx, jb.w[k].tc.mail);
        }
    ut__lightenv_free(ctx, &jb.env);
    ut__free(ctx, jb.w);
    ut__free(ctx, jb.pix);
    ut__rview_free(ctx, &v);
    ut__rt_free(&rt);
    return st;
}
