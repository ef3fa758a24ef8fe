/* src/render/ref.c: the reference path (--path ref): scene -> world triangles -> lighting ->
 * clip -> divide -> coverage -> depth -> shade -> resolve, every number a double.  It follows
 * the float path's rules (docs/rendering.md) and DESIGN's conventions (samples at centres,
 * top-left rule, depth "less" from 1), and is kept short on purpose: it is the oracle, so it
 * has no bins, no incremental stepping and no shortcuts.  Rounding: each edge function is one
 * double expression relative to its first endpoint (relative error about 2^-52 of its terms),
 * in canonical endpoint order, so shared edges agree exactly and stay watertight. */
#include "ref.h"
#include "../core/image_impl.h"
#include "../core/mat.h"
#include "../core/tent.h"
#include "../geom/geom.h"
#include "../raster/raster.h"
#include "../shade/shade.h"
#include <math.h>
#include <string.h>

#define NA   UT__REF_NA
#define BAND 8                /* output rows per work item */

typedef struct cv { double p[4], a[NA]; } cv;             /* a clip-space vertex */
typedef ut__ref_tri tri;                                  /* a screen-space triangle */

typedef struct ref {
    ut_context     *ctx;
    const ut_scene *sc;
    ut__ref_desc    d;
    ut_mat4d        vp;                                   /* world -> clip */
    ut_vec3d        eye, view_dir;
    bool            ortho;
    ut_light        headlight;
    ut__lightenv    env;
    tri            *t;
    size_t          n, cap;
    double         *col, *dep;                            /* per worker band buffers */
    uint32_t       *hs;                                   /* scan-line, Warnock: per worker
                                                             the band's list and scratch */
    size_t          hs_words;
    size_t          band_samples;
    float          *out;                                  /* the drawn pixels' RGBA */
    int             rx0, ry0, rx1, ry1;                   /* the pixels drawn */
    size_t          band0;                                /* the first band drawn */
    ut_raster_stats *st;
    size_t         *shaded, *tests, *passes;              /* per band */
} ref;

static ut_vec3d to_eye(const ref *r, ut_vec3d p)
{
    return r->ortho ? ut_v3d_scale(r->view_dir, -1) : ut_v3d_normalize(ut_v3d_sub(r->eye, p));
}

/* ---- clipping: Sutherland-Hodgman on -w <= x, y, z <= w, crossings from the inside ---- */

static double plane_dist(const cv *v, int i)
{
    double c = v->p[i / 2];
    return i & 1 ? v->p[3] - c : v->p[3] + c;
}

static int clip(cv *poly, int n, int n_attr)
{
    cv tmp[UT__CLIP_MAX];
    int i, k, j;
    for (i = 0; i < 6 && n > 0; i++) {
        int m = 0;
        for (k = 0; k < n; k++) {
            const cv *a = &poly[k], *b = &poly[(k + 1) % n];
            double da = plane_dist(a, i), db = plane_dist(b, i);
            if (da >= 0)
                tmp[m++] = *a;
            if ((da >= 0) != (db >= 0)) {
                const cv *in = da >= 0 ? a : b, *out = da >= 0 ? b : a;
                double di = da >= 0 ? da : db, dout = da >= 0 ? db : da, t = di / (di - dout);
                cv *c = &tmp[m++];
                for (j = 0; j < 4; j++)
                    c->p[j] = in->p[j] + t * (out->p[j] - in->p[j]);
                for (j = 0; j < n_attr; j++)
                    c->a[j] = in->a[j] + t * (out->a[j] - in->a[j]);
            }
        }
        n = m;
        memcpy(poly, tmp, (size_t)n * sizeof *poly);
    }
    return n < 3 ? 0 : n;
}

/* ---- one world triangle: facing, colour, lighting (as vertex.c's emit_tri), clip, divide ---- */

static ut_vec4d clip_of(const ref *r, ut_vec3d w)
{
    return ut__m4_point4(&r->vp, w);
}

/* Whether the three colour attributes are interpolated: gouraud, or unlit with vertex
 * colours (a radiosity solution). */
static bool colour_attrs(const ref *r)
{
    return r->d.mode == UT_MODE_GOURAUD || (r->d.mode == UT_MODE_UNLIT && r->d.vertex_colors);
}

/* vc: the corners' vertex colours, or NULL (unlit with vertex colours: the face colour) */
static ut_status emit(ref *r, const ut_vec3d w[3], const ut_vec3d *vn_in, const double *m,
                      ut_vec3f front, ut_vec3f back, const ut_vec3f *vc)
{
    ut_vec3d ng = ut_v3d_cross(ut_v3d_sub(w[1], w[0]), ut_v3d_sub(w[2], w[0]));
    ut_vec3d cen = ut_v3d_scale(ut_v3d_add(ut_v3d_add(w[0], w[1]), w[2]), 1.0 / 3), vn[3];
    double S = r->d.ss, rgba[4] = { 0, 0, 0, 1 };
    cv poly[UT__CLIP_MAX];
    ut_vec3f c;
    float col[4];
    bool facing;
    int k, j, n, n_attr = colour_attrs(r) ? 3 : r->d.mode == UT_MODE_PHONG ? 6 : 0;
    ut_status st;
    memset(poly, 0, sizeof poly);
    r->st->triangles_in++;
    for (k = 0; k < 3; k++)
        if (!isfinite(w[k].x) || !isfinite(w[k].y) || !isfinite(w[k].z)) {
            r->st->triangles_culled++;
            return UT_OK;
        }
    ng = ut_v3d_normalize(ng);
    if (vn_in && ut_v3d_dot(ut_v3d_add(ut_v3d_add(vn_in[0], vn_in[1]), vn_in[2]), ng) < 0)
        ng = ut_v3d_scale(ng, -1);
    facing = r->ortho ? ut_v3d_dot(ng, r->view_dir) <= 0
                      : ut_v3d_dot(ng, ut_v3d_sub(r->eye, cen)) >= 0;
    if (!facing)
        ng = ut_v3d_scale(ng, -1);
    c = facing ? front : back;
    for (k = 0; k < 3; k++) {
        ut_vec4d p = clip_of(r, w[k]);
        /* the corner's own normal, turned to the viewer's side; else the face normal,
         * which already faces the viewer */
        vn[k] = vn_in ? ut_v3d_normalize(vn_in[k]) : ut_v3d(0, 0, 0);
        if (vn[k].x == 0 && vn[k].y == 0 && vn[k].z == 0)
            vn[k] = ng;
        else if (!facing)
            vn[k] = ut_v3d_scale(vn[k], -1);
        poly[k].p[0] = p.x;
        poly[k].p[1] = p.y;
        poly[k].p[2] = p.z;
        poly[k].p[3] = p.w;
        if (r->d.mode == UT_MODE_GOURAUD) {
            ut__light_eval(&r->env, m, c, w[k], vn[k], to_eye(r, w[k]), col);
            for (j = 0; j < 3; j++)
                poly[k].a[j] = col[j];
        } else if (n_attr == 3) {
            ut_vec3f v = vc ? vc[k] : c;
            poly[k].a[0] = v.x;
            poly[k].a[1] = v.y;
            poly[k].a[2] = v.z;
        } else if (r->d.mode == UT_MODE_PHONG) {
            double q[6] = { vn[k].x, vn[k].y, vn[k].z, w[k].x, w[k].y, w[k].z };
            memcpy(poly[k].a, q, sizeof q);
        }
    }
    if (r->d.mode == UT_MODE_FLAT) {       /* once per face at the centroid */
        ut__light_eval(&r->env, m, c, cen, ng, to_eye(r, cen), col);
        for (j = 0; j < 3; j++)
            rgba[j] = col[j];
    } else if (r->d.mode != UT_MODE_GOURAUD) {
        rgba[0] = c.x;
        rgba[1] = c.y;
        rgba[2] = c.z;
    }
    if (!(n = clip(poly, 3, n_attr))) {
        r->st->triangles_clipped_away++;
        return UT_OK;
    }
    r->st->triangles_split += (size_t)(n - 3);
    if ((st = ut__grow(r->ctx, (void **)&r->t, &r->cap, r->n + (size_t)(n - 2),
                       sizeof *r->t)) != UT_OK)
        return st;
    for (k = 1; k + 1 < n; k++) {                  /* a fan; divide and viewport */
        tri *t = &r->t[r->n];
        const cv *v[3] = { &poly[0], &poly[k], &poly[k + 1] };
        double lox = INFINITY, hix = -INFINITY, loy = INFINITY, hiy = -INFINITY;
        int W = r->d.width * r->d.ss, H = r->d.height * r->d.ss;
        for (j = 0; j < 3; j++) {
            double iw = 1 / v[j]->p[3];
            t->x[j] = (v[j]->p[0] * iw + 1) * 0.5 * r->d.width * S;
            t->y[j] = (1 - v[j]->p[1] * iw) * 0.5 * r->d.height * S;
            t->z[j] = v[j]->p[2] * iw * 0.5 + 0.5;
            t->iw[j] = iw;
            memcpy(t->a[j], v[j]->a, sizeof t->a[j]);
            lox = fmin(lox, t->x[j]);
            hix = fmax(hix, t->x[j]);
            loy = fmin(loy, t->y[j]);
            hiy = fmax(hiy, t->y[j]);
        }
        memcpy(t->rgba, rgba, sizeof rgba);
        t->m = m;
        /* samples with centre s + 0.5 in [lo, hi], inside the target */
        t->x0 = lox <= 0.5 ? 0 : (int)fmin(ceil(lox - 0.5), W);
        t->y0 = loy <= 0.5 ? 0 : (int)fmin(ceil(loy - 0.5), H);
        t->x1 = hix >= W - 0.5 ? W - 1 : (int)fmax(floor(hix - 0.5), -1);
        t->y1 = hiy >= H - 0.5 ? H - 1 : (int)fmax(floor(hiy - 0.5), -1);
        /* --aa area keeps every triangle that meets the image, sample or not */
        if ((r->d.area ? lox < W && hix > 0 && loy < H && hiy > 0
                       : t->x0 <= t->x1 && t->y0 <= t->y1) && isfinite(lox + hix + loy + hiy))
            r->n++;
    }
    return UT_OK;
}

/* Every object's triangles, tessellated as prepare.c's ut__prep_scene does for the same options. */
static ut_status walk_scene(ref *r)
{
    const ut_scene *sc = r->sc;
    ut_camera cam;
    ut_status st = UT_OK;
    ut_material def = ut_material_default();
    size_t i, k;
    if ((st = ut_scene_view(sc, r->d.view, (double)r->d.width / r->d.height, &cam)) != UT_OK)
        return st;
    for (i = 0; i < sc->n_objects && st == UT_OK; i++) {
        const ut__object *o = &sc->objects[i];
        const ut_material *mat = o->material >= 0 ? &sc->materials[o->material] : &def;
        const double *m = ut__lightenv_material(&r->env, o->material);
        const ut_mesh *me = o->kind == UT__OBJ_MESH ? o->mesh : NULL;
        ut__tess t;
        ut_mat4d nm;
        bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
        memset(&t, 0, sizeof t);
        if (o->kind == UT__OBJ_PATCHES && r->d.tess > 0)
            st = ut__tess_patches(r->ctx, &o->patches, r->d.tess, &t);
        else if (o->kind == UT__OBJ_PATCHES)
            st = ut__tess_patches_tol(r->ctx, &o->patches, r->d.tol > 0 ? r->d.tol
                                      : ut__tess_screen_tol(o, &cam, r->d.height), &t);
        else if (o->kind != UT__OBJ_MESH && o->kind != UT__OBJ_CURVE)
            st = ut__tess_object(r->ctx, o, 32, &t);
        for (k = 0; st == UT_OK && k < (me ? me->n_tris : t.n_tris); k++) {
            ut_vec3d w[3], vn[3];
            ut_vec3f vc[3];
            bool has_n = me ? me->nrm_idx != NULL && have_nm : t.nrm != NULL;
            int j;
            for (j = 0; j < 3; j++) {
                uint32_t ni = me && me->nrm_idx ? me->nrm_idx[3 * k + j] : UT_NO_INDEX;
                ut_vec3f p = me ? me->positions[me->pos_idx[3 * k + j]] : t.pos[3 * k + j];
                w[j] = ut_m4d_apply_point(&o->xf, me ? ut_v3d_from_f(p)
                                                      : ut_v3d_add(t.origin, ut_v3d_from_f(p)));
                vn[j] = ut_v3d(0, 0, 0);
                if (me && me->colors)
                    vc[j] = me->colors[me->pos_idx[3 * k + j]];
                if (me && ni == UT_NO_INDEX)
                    has_n = false;
                else if (have_nm && (me || t.nrm))
                    vn[j] = ut_m4d_apply_vector(&nm, ut_v3d_from_f(me ? me->normals[ni]
                                                                      : t.nrm[3 * k + j]));
            }
            if (me && me->front && o->material < 0)
                st = emit(r, w, has_n ? vn : NULL, m, me->front[k],
                          me->back ? me->back[k] : me->front[k], me->colors ? vc : NULL);
            else
                st = emit(r, w, has_n ? vn : NULL, m, mat->color, mat->color,
                          me && me->colors ? vc : NULL);
        }
        ut__tess_free(&t);
    }
    return st;
}

/* ---- coverage, depth and shading of one band of output rows ---- */

static void shade(const ref *r, const tri *t, const double l[3], double rgba[4])
{
    double a[NA], q[3], s = 0;
    int k, j;
    bool persp = r->d.mode == UT_MODE_PHONG || r->d.perspective_color;
    for (k = 0; k < 3; k++)
        s += q[k] = persp ? l[k] * t->iw[k] : l[k];
    for (j = 0; j < NA; j++)
        a[j] = (q[0] * t->a[0][j] + q[1] * t->a[1][j] + q[2] * t->a[2][j]) / s;
    memcpy(rgba, t->rgba, 4 * sizeof(double));
    if (colour_attrs(r)) {
        rgba[0] = a[0];
        rgba[1] = a[1];
        rgba[2] = a[2];
    } else if (r->d.mode == UT_MODE_PHONG) {
        ut_vec3d n = ut_v3d_normalize(ut_v3d(a[0], a[1], a[2])), p = ut_v3d(a[3], a[4], a[5]);
        ut_vec3f c = { (float)t->rgba[0], (float)t->rgba[1], (float)t->rgba[2] };
        float f[4];
        if (n.x == 0 && n.y == 0 && n.z == 0)
            n = to_eye(r, p);
        ut__light_eval(&r->env, t->m, c, p, n, to_eye(r, p), f);
        for (k = 0; k < 4; k++)
            rgba[k] = f[k];
    }
}

static void shade_cb(const void *user, const tri *t, const double l[3], double rgba[4])
{
    shade(user, t, l, rgba);
}

/* Sample rows [y0, y1) by the scan-line or Warnock method (hsr.c): the triangles meeting
 * them, in drawing order, then the method; no depth buffer. */
static void draw_hsr(ref *r, int worker, int y0, int y1, int W, double *col, size_t *shaded,
                     size_t *tests, size_t *passes)
{
    uint32_t *list = r->hs + (size_t)worker * r->hs_words, *scratch = list + r->n;
    size_t i, m = 0, cnt[3] = { 0, 0, 0 };
    for (i = 0; i < r->n; i++) {
        const tri *t = &r->t[i];
        double area = ut__ref_edge(t->x[0], t->y[0], t->x[1], t->y[1], t->x[2], t->y[2]);
        if (t->y1 >= y0 && t->y0 < y1 && area != 0 && isfinite(area))
            list[m++] = (uint32_t)i;
    }
    if (r->d.visibility == UT_VISIBILITY_SCANLINE)
        ut__hsr_scanline(r->t, list, m, W, y0, y1, col, shade_cb, r, scratch, cnt);
    else
        ut__hsr_warnock(r->t, list, m, W, y0, y1, col, shade_cb, r, scratch, cnt);
    *shaded += cnt[0];
    *tests += cnt[1];
    *passes += cnt[0];
}

static void draw_band(void *user, size_t band, int worker)
{
    ref *r = user;
    int S = r->d.ss, W = (r->rx1 - r->rx0) * S, H = r->ry1 * S, xs0 = r->rx0 * S;
    int xs1 = r->rx1 * S, y0 = (int)(band + r->band0) * BAND * S, y1, x, y, k;
    double *col = r->col + (size_t)worker * r->band_samples * 4;
    double *dep = r->hs ? NULL : r->dep + (size_t)worker * r->band_samples;
    const ut_vec3f *bg = &r->sc->background;
    double sky[3] = { 20 / 255.0, 92 / 255.0, 192 / 255.0 }, w[16], tot;
    size_t i, o, shaded = 0, tests = 0, passes = 0;
    /* the frame's bands, cut to the rows and columns drawn; samples indexed from (xs0, y0) */
    y1 = y0 + BAND * S > H ? H : y0 + BAND * S;
    y0 = y0 < r->ry0 * S ? r->ry0 * S : y0;
    for (o = 0; o < (size_t)(y1 - y0) * (size_t)W; o++) {
        col[4 * o + 0] = r->d.alpha ? 0 : r->sc->has_background ? bg->x : (float)sky[0];
        col[4 * o + 1] = r->d.alpha ? 0 : r->sc->has_background ? bg->y : (float)sky[1];
        col[4 * o + 2] = r->d.alpha ? 0 : r->sc->has_background ? bg->z : (float)sky[2];
        col[4 * o + 3] = r->d.alpha ? 0 : 1;
        if (dep)
            dep[o] = 1;
    }
    if (r->hs)                          /* scan-line or Warnock: no Z-buffer loop */
        draw_hsr(r, worker, y0, y1, W, col, &shaded, &tests, &passes);
    for (i = r->hs ? r->n : 0; i < r->n; i++) {
        const tri *t = &r->t[i];
        double area = ut__ref_edge(t->x[0], t->y[0], t->x[1], t->y[1], t->x[2], t->y[2]);
        if (t->y1 < y0 || t->y0 >= y1 || t->x1 < xs0 || t->x0 >= xs1 || area == 0 ||
            !isfinite(area))
            continue;
        for (y = t->y0 > y0 ? t->y0 : y0; y <= t->y1 && y < y1; y++)
            for (x = t->x0 > xs0 ? t->x0 : xs0; x <= t->x1 && x < xs1; x++) {
                double l[3], z, rgba[4];
                if (!ut__ref_cover(t, area, x + 0.5, y + 0.5, l, &z))
                    continue;
                o = (size_t)(y - y0) * (size_t)W + (size_t)(x - xs0);
                tests++;
                if (!(z < dep[o]))
                    continue;
                passes++;
                dep[o] = z;
                shade(r, t, l, rgba);
                for (k = 0; k < 4; k++)
                    col[4 * o + k] = rgba[k];
                shaded++;
            }
    }
    /* resolve: the mean of each pixel's S x S samples weighted by the filter's w_x w_y
     * (src/core/tent.h; box: all 1) */
    for (k = 0; k < S; k++)                    /* S <= 16 (the options' check) */
        w[k] = ut__tent_w((int)r->d.filter, S, k);
    tot = ut__tent_sum((int)r->d.filter, S);
    for (y = y0 / S; y < y1 / S; y++)
        for (x = 0; x < r->rx1 - r->rx0; x++)
            for (k = 0; k < 4; k++) {
                double acc = 0;
                int sx, sy;
                for (sy = 0; sy < S; sy++)
                    for (sx = 0; sx < S; sx++)
                        acc += w[sy] * w[sx] *
                               col[4 * ((size_t)(y * S + sy - y0) * W + x * S + sx) + k];
                r->out[4 * ((size_t)(y - r->ry0) * (size_t)(r->rx1 - r->rx0) + (size_t)x) + k] =
                    (float)(acc / (tot * tot));
            }
    r->shaded[band] = shaded;
    r->tests[band] = tests;
    r->passes[band] = passes;
}

static ut_status setup_camera(ref *r)
{
    ut_camera cam;
    ut_mat4d view, proj;
    double aspect = (double)r->d.width / r->d.height;
    ut_status st;
    if ((st = ut_scene_view(r->sc, r->d.view, aspect, &cam)) != UT_OK)
        return st;
    if (!ut_m4d_look_at(cam.from, cam.at, cam.up, &view))
        return ut__fail(r->ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to "
                        "the view direction");
    r->ortho = cam.projection == UT_PROJECTION_ORTHO;
    proj = r->ortho ? ut_m4d_ortho(cam.ortho_height, aspect, cam.hither, cam.yon)
                    : ut_m4d_perspective(cam.fov_deg, aspect, cam.hither, cam.yon);
    r->vp = ut_m4d_mul(&proj, &view);
    r->eye = cam.from;
    r->view_dir = ut_v3d_normalize(ut_v3d_sub(cam.at, cam.from));
    r->headlight.kind = UT_LIGHT_KIND_DIRECTIONAL;       /* no lights: a white headlight */
    r->headlight.direction = r->view_dir;
    r->headlight.color.x = r->headlight.color.y = r->headlight.color.z = 1;
    return ut__lightenv_init(r->ctx, &r->env, r->sc->n_lights ? r->sc->lights : &r->headlight,
                             r->sc->n_lights ? r->sc->n_lights : 1, r->sc->materials,
                             r->sc->n_materials, r->sc->ambient, r->d.lighting);
}

/* --aa area: the triangles' exact visible areas (area.c) over the background. */
static ut_status draw_area(ref *r, ut_image *img, ut_raster_stats *stats, ut__report *rep)
{
    const ut_vec3f *bg = &r->sc->background;
    double sky[3] = { 20 / 255.0, 92 / 255.0, 192 / 255.0 }, b[4];
    size_t px = (size_t)r->d.width * (size_t)r->d.height, i;
    double t1 = ut__now_ms();
    ut__area *a = NULL;
    float *out = img->format == UT_PIXEL_FORMAT_RGBAF32 ? (float *)(void *)img->data
                                                         : ut__alloc_array(r->ctx, px * 4,
                                                                           sizeof *out);
    ut_status st;
    b[0] = r->d.alpha ? 0 : r->sc->has_background ? bg->x : (float)sky[0];
    b[1] = r->d.alpha ? 0 : r->sc->has_background ? bg->y : (float)sky[1];
    b[2] = r->d.alpha ? 0 : r->sc->has_background ? bg->z : (float)sky[2];
    b[3] = r->d.alpha ? 0 : 1;
    if (!out)
        return ut__nomem(r->ctx, "the area coverage image");
    if ((st = ut__area_new(r->ctx, colour_attrs(r), &a)) == UT_OK)
        st = ut__area_draw(a, r->t, r->n, r->d.width, r->d.height, b, out, stats);
    if (st == UT_OK && img->format == UT_PIXEL_FORMAT_RGBA8)
        for (i = 0; i < 4 * px; i++)
            img->data[i] = ut__unorm8(out[i]);
    stats->triangles_drawn = r->n;
    rep->render_ms = ut__now_ms() - t1;
    rep->bytes_allocated = r->cap * sizeof *r->t +
                           (img->format == UT_PIXEL_FORMAT_RGBA8 ? px * 4 * sizeof(float) : 0);
    if (img->format != UT_PIXEL_FORMAT_RGBAF32)
        ut__free(r->ctx, out);
    ut__area_free(a);
    return st;
}

/* Kept across renders (ut__keep_take / ut__keep_give): the screen triangles. */
static const ut__keep_tag keep_tris = { "the reference path's triangles" };

ut_status ut__render_ref(ut_context *ctx, const ut_scene *sc, const ut__ref_desc *d,
                         ut_image *img, ut_raster_stats *stats, ut__report *rep)
{
    ref r;
    size_t i, n_bands, px;
    int threads = d->threads > 0 ? d->threads : 1;
    double t0 = ut__now_ms(), t1;
    ut_status st;
    memset(&r, 0, sizeof r);
    r.ctx = ctx;
    r.sc = sc;
    r.d = *d;
    r.st = stats;
    r.rx1 = d->width;
    r.ry1 = d->height;
    if (d->region.x1 > d->region.x0 && !d->area && d->visibility != UT_VISIBILITY_SCANLINE &&
        d->visibility != UT_VISIBILITY_WARNOCK) {
        r.rx0 = d->region.x0;
        r.ry0 = d->region.y0;
        r.rx1 = d->region.x1;
        r.ry1 = d->region.y1;
    }
    r.band0 = (size_t)r.ry0 / BAND;
    n_bands = ((size_t)r.ry1 + BAND - 1) / BAND - r.band0;
    {   /* the triangle array of the last render, kept (given back below) */
        size_t bytes;
        r.t = ut__keep_take(ctx, &keep_tris, &bytes);
        r.cap = bytes / sizeof *r.t;
    }
    if ((st = setup_camera(&r)) != UT_OK || (st = walk_scene(&r)) != UT_OK)
        goto done;
    t1 = ut__now_ms();
    rep->setup_ms = t1 - t0;
    px = (size_t)(r.rx1 - r.rx0) * (size_t)(r.ry1 - r.ry0);
    if (d->area) {
        st = draw_area(&r, img, stats, rep);
        goto done;
    }
    r.band_samples = (size_t)(r.rx1 - r.rx0) * d->ss * BAND * d->ss;
    if (d->visibility == UT_VISIBILITY_SCANLINE || d->visibility == UT_VISIBILITY_WARNOCK) {
        r.hs_words = r.n + ut__hsr_scratch(r.n, d->width * d->ss, BAND * d->ss);
        if (!(r.hs = ut__alloc_array(ctx, r.hs_words * (size_t)threads, sizeof *r.hs))) {
            st = ut__nomem(ctx, "the scan-line / Warnock lists");
            goto done;
        }
    }
    r.col = ut__alloc_array(ctx, r.band_samples * 4 * (size_t)threads, sizeof *r.col);
    r.dep = ut__alloc_array(ctx, r.hs ? 1 : r.band_samples * (size_t)threads, sizeof *r.dep);
    r.shaded = ut__calloc(ctx, 3 * n_bands, sizeof *r.shaded);
    r.out = img->format == UT_PIXEL_FORMAT_RGBAF32 ? (float *)(void *)img->data
                                            : ut__alloc_array(ctx, px * 4, sizeof *r.out);
    if (!r.col || !r.dep || !r.shaded || !r.out) {
        st = ut__nomem(ctx, "the reference path's buffers");
        goto done;
    }
    r.tests = r.shaded + n_bands;
    r.passes = r.tests + n_bands;
    if ((st = ut__parallel_for(ctx, threads, n_bands, draw_band, &r)) != UT_OK)
        goto done;
    if ((st = ut__resolve_blur(ctx, r.rx1 - r.rx0, r.ry1 - r.ry0, d->filter, r.out)) != UT_OK)
        goto done;
    if (img->format == UT_PIXEL_FORMAT_RGBA8)
        for (i = 0; i < 4 * px; i++)
            img->data[i] = ut__unorm8(r.out[i]);
    for (i = 0; i < n_bands; i++) {
        stats->pixels_shaded += r.shaded[i];
        stats->depth_tests += r.tests[i];
        stats->depth_passes += r.passes[i];
    }
    stats->triangles_drawn = r.n;
    rep->render_ms = ut__now_ms() - t1;
    rep->bytes_allocated = r.cap * sizeof *r.t + r.hs_words * (size_t)threads * sizeof *r.hs +
                           r.band_samples * (r.hs ? 4 : 5) * (size_t)threads * sizeof(double) +
                           3 * n_bands * sizeof(size_t) +
                           (img->format == UT_PIXEL_FORMAT_RGBA8 ? px * 4 * sizeof(float) : 0);
done:
    if (r.out && img->format != UT_PIXEL_FORMAT_RGBAF32)
        ut__free(ctx, r.out);
    ut__free(ctx, r.col);
    ut__free(ctx, r.dep);
    ut__free(ctx, r.hs);
    ut__free(ctx, r.shaded);
    ut__keep_give(ctx, &keep_tris, r.t, r.cap * sizeof *r.t);
    ut__lightenv_free(ctx, &r.env);
    return st;
}
