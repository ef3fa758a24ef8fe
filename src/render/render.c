/* src/render/render.c: ut_render: from a scene to screen-space triangles and the
 * rasterizer.  Stages: resolve options, plan (what to model), camera, per-object
 * transform + tessellation, per-face lighting (flat) in world space, homogeneous clipping,
 * perspective divide and viewport, raster.  Float path; modes other than unlit and flat,
 * other visibilities, paths, engines and supersampling are later issues (#3-#7) and say so. */
#include "../scene/scene_impl.h"
#include "../core/image_impl.h"
#include "../geom/geom.h"
#include "../raster/raster.h"
#include <math.h>
#include <string.h>

#define SKY_R (20 / 255.0f)
#define SKY_G (92 / 255.0f)
#define SKY_B (192 / 255.0f)

static const char *unsupported_reason(const ut_render_opts *o)
{
    if (o->mode != UT_MODE_UNLIT && o->mode != UT_MODE_FLAT)
        return "this --mode is not built yet (modes: unlit, flat)";
    if (o->visibility != UT_VIS_ZBUFFER)
        return "this --visibility is not built yet (zbuffer only)";
    if (o->path != UT_PATH_FLOAT)
        return "this --path is not built yet (float only)";
    if (o->engine == UT_ENGINE_CL)
        return ut_feature_available(UT_FEATURE_OPENCL)
                   ? "--engine cl is not built yet"
                   : "--engine cl needs OpenCL: install ocl-icd-opencl-dev opencl-headers "
                     "pocl-opencl-icd and rebuild";
    if (o->supersample != 1)
        return "--ss above 1 is not built yet";
    if (o->fb != UT_FB_RGBA8)
        return "this --fb is not built yet (rgba8 only)";
    if (o->hw != UT_HW_NONE)
        return "--hw emulation is not built yet";
    if (o->lighting != UT_LIGHTING_PHONG)
        return "--lighting hw2 is not built yet";
    return NULL;
}

static size_t object_tris(const ut__object *o)
{
    switch (o->kind) {
    case UT__OBJ_MESH: return o->mesh->n_tris;
    case UT__OBJ_SPHERE: return 2 * 32 * 15;
    case UT__OBJ_CONE: return 2 * 32;
    case UT__OBJ_PATCHES: return 2 * 8 * 8 * o->patches.n;
    }
    return 0;
}

ut_status ut_render_plan_make(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in,
                              ut_render_plan *p)
{
    ut_render_opts o;
    ut_status st;
    size_t i;
    if (!p)
        return UT_ERR_ARG;
    memset(p, 0, sizeof *p);
    if ((st = ut_render_opts_resolve(ctx, sc, in, &o)) != UT_OK)
        return st;
    p->why_unsupported = unsupported_reason(&o);
    p->supported = p->why_unsupported == NULL;
    p->zbuffer = o.mode != UT_MODE_RAY && o.mode != UT_MODE_WIRE &&
                 o.visibility == UT_VIS_ZBUFFER;
    if (p->zbuffer)
        p->zbuffer_bytes = (size_t)o.width * o.height * o.supersample * o.supersample *
                           sizeof(float);
    p->sample_buffer_bytes = (size_t)o.width * o.height * o.supersample * o.supersample * 16;
    p->lighting = o.mode != UT_MODE_UNLIT && o.mode != UT_MODE_WIRE;
    p->lights_used = p->lighting ? (sc && sc->n_lights ? sc->n_lights : 1) : 0;
    p->opencl = o.engine == UT_ENGINE_CL;
    if (sc)
        for (i = 0; i < sc->n_objects; i++) {
            p->triangles_in += object_tris(&sc->objects[i]);
            if (sc->objects[i].kind != UT__OBJ_MESH)
                p->tessellation = true;
        }
    if (o.mode == UT_MODE_RAY && sc) {
        p->shadow_rays = sc->n_lights > 0;
        for (i = 0; i < sc->n_materials; i++)
            if (sc->materials[i].ks > 0 || sc->materials[i].transmit > 0)
                p->secondary_rays = true;
    }
    return UT_OK;
}

/* ---- preparation: world-space triangles with a flat colour ---- */

typedef struct prep {
    ut_context     *ctx;
    const ut_scene *sc;
    ut_render_opts  o;
    ut_camera       cam;
    ut_mat4d        vp;          /* world -> clip */
    ut_vec3d        eye, view_dir;
    ut_light        headlight;   /* used when the scene has no lights */
    ut__rtri       *tris;
    size_t          n_tris, cap_tris;
    ut_render_stats *stats;
} prep;

/* Flat lighting at point p with unit normal n facing the viewer (docs/rendering.md):
 * I = Ia ka C + sum_lights f_att Ip (kd C max(0, N.L) + ks (N.H)^n). */
static void shade_flat(const prep *pr, const ut_material *m, ut_vec3f c, ut_vec3d p, ut_vec3d n,
                       float out[4])
{
    const ut_scene *sc = pr->sc;
    size_t nl = sc->n_lights ? sc->n_lights : 1, i;
    double r = sc->ambient * m->ka * c.x, g = sc->ambient * m->ka * c.y,
           b = sc->ambient * m->ka * c.z;
    ut_vec3d v = pr->cam.projection == UT_PROJ_ORTHO ? ut_v3d_scale(pr->view_dir, -1)
                                                     : ut_v3d_normalize(ut_v3d_sub(pr->eye, p));
    for (i = 0; i < nl; i++) {
        const ut_light *l = sc->n_lights ? &sc->lights[i] : &pr->headlight;
        ut_vec3d L;
        double d = 0, att = 1, ndl, spec = 0;
        if (l->kind == UT_LIGHT_DIRECTIONAL) {
            L = ut_v3d_normalize(ut_v3d_scale(l->direction, -1));
        } else {
            ut_vec3d toL = ut_v3d_sub(l->position, p);
            d = ut_v3d_length(toL);
            L = ut_v3d_normalize(toL);
            if (l->c1 > 0 || l->c2 > 0 || l->c3 > 0) {
                double den = l->c1 + l->c2 * d + l->c3 * d * d;
                att = den > 1 ? 1 / den : 1;
            }
        }
        ndl = ut_v3d_dot(n, L);
        if (ndl <= 0)
            continue;
        if (m->ks > 0) {
            ut_vec3d h = ut_v3d_normalize(ut_v3d_add(L, v));
            double ndh = ut_v3d_dot(n, h);
            spec = ndh > 0 ? m->ks * pow(ndh, m->shine) : 0;
        }
        r += att * l->color.x * (m->kd * c.x * ndl + spec);
        g += att * l->color.y * (m->kd * c.y * ndl + spec);
        b += att * l->color.z * (m->kd * c.z * ndl + spec);
    }
    out[0] = (float)r;
    out[1] = (float)g;
    out[2] = (float)b;
    out[3] = 1;
}

static ut_status emit_clipped(prep *pr, const ut_vec3d w[3], const float rgba[4])
{
    ut__cvert in[3], out[UT__CLIP_MAX];
    int k, n;
    for (k = 0; k < 3; k++) {
        ut_vec4d q = { w[k].x, w[k].y, w[k].z, 1 };
        ut_vec4d c = ut_m4d_apply4(&pr->vp, q);
        in[k].pos[0] = (float)c.x;
        in[k].pos[1] = (float)c.y;
        in[k].pos[2] = (float)c.z;
        in[k].pos[3] = (float)c.w;
    }
    n = ut__clip_polygon(in, 3, 0, out);
    if (n == 0) {
        pr->stats->triangles_clipped_away++;
        return UT_OK;
    }
    if (n > 3)
        pr->stats->triangles_split += (size_t)(n - 3);
    {
        ut_status st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris,
                                pr->n_tris + (size_t)(n - 2), sizeof *pr->tris);
        float W = (float)pr->o.width, H = (float)pr->o.height;
        float sx[UT__CLIP_MAX], sy[UT__CLIP_MAX], sz[UT__CLIP_MAX];
        if (st != UT_OK)
            return st;
        for (k = 0; k < n; k++) {
            float iw = 1.0f / out[k].pos[3];
            sx[k] = (out[k].pos[0] * iw + 1.0f) * 0.5f * W;
            sy[k] = (1.0f - out[k].pos[1] * iw) * 0.5f * H;
            sz[k] = out[k].pos[2] * iw * 0.5f + 0.5f;
        }
        for (k = 1; k + 1 < n; k++) {
            ut__rtri *t = &pr->tris[pr->n_tris++];
            t->x[0] = sx[0]; t->y[0] = sy[0]; t->z[0] = sz[0];
            t->x[1] = sx[k]; t->y[1] = sy[k]; t->z[1] = sz[k];
            t->x[2] = sx[k + 1]; t->y[2] = sy[k + 1]; t->z[2] = sz[k + 1];
            memcpy(t->rgba, rgba, sizeof t->rgba);
        }
    }
    return UT_OK;
}

/* One world-space triangle: pick the side facing the viewer, shade, clip, emit.
 * A triangle's front is the side its vertex normals point to when it has them (the course's
 * .tri files), else the counter-clockwise side. */
static ut_status emit_tri(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn, const ut_material *m,
                          ut_vec3f front, ut_vec3f back)
{
    ut_vec3d n = ut_v3d_cross(ut_v3d_sub(w[1], w[0]), ut_v3d_sub(w[2], w[0]));
    ut_vec3d cen = ut_v3d_scale(ut_v3d_add(ut_v3d_add(w[0], w[1]), w[2]), 1.0 / 3);
    ut_vec3d to_eye;
    bool facing;
    float rgba[4];
    int k;
    pr->stats->triangles_in++;
    for (k = 0; k < 3; k++)
        if (!isfinite(w[k].x) || !isfinite(w[k].y) || !isfinite(w[k].z)) {
            pr->stats->triangles_culled++;
            return UT_OK;
        }
    n = ut_v3d_normalize(n);
    if (vn) {
        ut_vec3d avg = ut_v3d_add(ut_v3d_add(vn[0], vn[1]), vn[2]);
        if (ut_v3d_dot(avg, n) < 0)
            n = ut_v3d_scale(n, -1);
    }
    to_eye = pr->cam.projection == UT_PROJ_ORTHO ? ut_v3d_scale(pr->view_dir, -1)
                                                 : ut_v3d_sub(pr->eye, cen);
    facing = ut_v3d_dot(n, to_eye) >= 0;
    if (!facing)
        n = ut_v3d_scale(n, -1);
    if (pr->o.mode == UT_MODE_UNLIT) {
        ut_vec3f c = facing ? front : back;
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z; rgba[3] = 1;
    } else {
        shade_flat(pr, m, facing ? front : back, cen, n, rgba);
    }
    return emit_clipped(pr, w, rgba);
}

static ut_status prep_soup(prep *pr, const ut__object *o, const ut__tess *t, const ut_material *m)
{
    ut_mat4d nm;
    size_t i;
    ut_status st;
    bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
    for (i = 0; i < t->n_tris; i++) {
        ut_vec3d w[3], vn[3];
        int k;
        for (k = 0; k < 3; k++) {
            w[k] = ut_m4d_apply_point(&o->xf, ut_v3d_from_f(t->pos[3 * i + k]));
            vn[k] = have_nm ? ut_m4d_apply_vector(&nm, ut_v3d_from_f(t->nrm[3 * i + k]))
                            : ut_v3d(0, 0, 0);
        }
        if ((st = emit_tri(pr, w, t->nrm ? vn : NULL, m, m->color, m->color)) != UT_OK)
            return st;
    }
    return UT_OK;
}

static ut_status prep_object(prep *pr, const ut__object *o)
{
    ut_material m = o->material >= 0 ? pr->sc->materials[o->material] : ut_material_default();
    ut__tess t;
    ut_status st = UT_OK;
    if (o->kind == UT__OBJ_MESH) {
        const ut_mesh *me = o->mesh;
        ut_mat4d nm;
        bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
        size_t i;
        for (i = 0; i < me->n_tris && st == UT_OK; i++) {
            ut_vec3d w[3], vn[3];
            bool has_n = me->nrm_idx != NULL;
            int k;
            for (k = 0; k < 3; k++) {
                w[k] = ut_m4d_apply_point(&o->xf,
                                          ut_v3d_from_f(me->positions[me->pos_idx[3 * i + k]]));
                if (has_n) {
                    uint32_t ni = me->nrm_idx[3 * i + k];
                    if (ni == UT_NO_INDEX || !have_nm)
                        has_n = false;
                    else
                        vn[k] = ut_m4d_apply_vector(&nm, ut_v3d_from_f(me->normals[ni]));
                }
            }
            /* A material set on the object (.utah "use") wins over per-face colours. */
            if (me->front && o->material < 0)
                st = emit_tri(pr, w, has_n ? vn : NULL, &m, me->front[i],
                              me->back ? me->back[i] : me->front[i]);
            else
                st = emit_tri(pr, w, has_n ? vn : NULL, &m, m.color, m.color);
        }
        return st;
    }
    memset(&t, 0, sizeof t);
    if (o->kind == UT__OBJ_SPHERE)
        st = ut__tess_sphere(pr->ctx, o->centre, o->radius, 32, &t);
    else if (o->kind == UT__OBJ_CONE)
        st = ut__tess_cone(pr->ctx, o->base, o->base_radius, o->apex, o->apex_radius, 32, &t);
    else
        st = ut__tess_patches(pr->ctx, &o->patches, pr->o.tess ? pr->o.tess : 8, &t);
    if (st == UT_OK)
        st = prep_soup(pr, o, &t, &m);
    ut__tess_free(&t);
    return st;
}

ut_status ut_render(ut_context *ctx, const ut_scene *sc, const ut_render_opts *in, ut_image *img,
                    ut_render_stats *stats_out)
{
    prep pr;
    ut_render_stats stats;
    ut_render_opts o;
    ut_status st;
    ut__target tg;
    ut__raster_counts rc;
    ut_mat4d view, proj;
    double t0 = ut__now_ms(), t1, aspect;
    size_t npx, i;
    ut_vec3f bg;
    if (!ctx || !sc || !img)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: NULL argument");
    memset(&stats, 0, sizeof stats);
    memset(&pr, 0, sizeof pr);
    {
        ut_render_opts req;
        memset(&req, 0, sizeof req);
        if (in)
            req = *in;
        if (req.width && req.width != img->width)
            return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts width %d differs from the image's "
                            "%d", req.width, img->width);
        if (req.height && req.height != img->height)
            return ut__fail(ctx, UT_ERR_ARG, "ut_render: opts height %d differs from the image's "
                            "%d", req.height, img->height);
        req.width = img->width;
        req.height = img->height;
        if ((st = ut_render_opts_resolve(ctx, sc, &req, &o)) != UT_OK)
            return st;
    }
    if (img->format != UT_PIXEL_RGBA8 && img->format != UT_PIXEL_RGBAF32)
        return ut__fail(ctx, UT_ERR_ARG, "ut_render: the target must be RGBA8 or RGBAF32");
    if ((st = ut_render_plan_make(ctx, sc, &o, &stats.plan)) != UT_OK)
        return st;
    if (!stats.plan.supported)
        return ut__fail(ctx, UT_ERR_UNSUPPORTED, "%s", stats.plan.why_unsupported);
    stats.engine = "cpu";
    aspect = (double)o.width / o.height;
    if ((st = ut_scene_view(sc, o.view, aspect, &pr.cam)) != UT_OK)
        return st;
    if (!ut_m4d_look_at(pr.cam.from, pr.cam.at, pr.cam.up, &view))
        return ut__fail(ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to the "
                        "view direction");
    proj = pr.cam.projection == UT_PROJ_ORTHO
               ? ut_m4d_ortho(pr.cam.ortho_height, aspect, pr.cam.hither, pr.cam.yon)
               : ut_m4d_perspective(pr.cam.fov_deg, aspect, pr.cam.hither, pr.cam.yon);
    pr.ctx = ctx;
    pr.sc = sc;
    pr.o = o;
    pr.vp = ut_m4d_mul(&proj, &view);
    pr.eye = pr.cam.from;
    pr.view_dir = ut_v3d_normalize(ut_v3d_sub(pr.cam.at, pr.cam.from));
    pr.stats = &stats;
    /* No lights in the scene: a white headlight along the view direction. */
    memset(&pr.headlight, 0, sizeof pr.headlight);
    pr.headlight.kind = UT_LIGHT_DIRECTIONAL;
    pr.headlight.direction = pr.view_dir;
    pr.headlight.color.x = pr.headlight.color.y = pr.headlight.color.z = 1;
    for (i = 0; i < sc->n_objects; i++)
        if ((st = prep_object(&pr, &sc->objects[i])) != UT_OK)
            goto done;
    t1 = ut__now_ms();
    stats.setup_ms = t1 - t0;

    npx = (size_t)o.width * (size_t)o.height;
    tg.w = o.width;
    tg.h = o.height;
    tg.color = ut__calloc(ctx, npx, 4 * sizeof(float));
    tg.depth = ut__calloc(ctx, npx, sizeof(float));
    if (!tg.color || !tg.depth) {
        ut__free(ctx, tg.color);
        ut__free(ctx, tg.depth);
        st = ut__nomem(ctx, "the colour and depth buffers");
        goto done;
    }
    stats.bytes_allocated = npx * (4 * sizeof(float) + sizeof(float)) +
                            pr.cap_tris * sizeof *pr.tris;
    bg = sc->has_background ? sc->background : (ut_vec3f){ SKY_R, SKY_G, SKY_B };
    for (i = 0; i < npx; i++) {
        tg.color[4 * i + 0] = bg.x;
        tg.color[4 * i + 1] = bg.y;
        tg.color[4 * i + 2] = bg.z;
        tg.color[4 * i + 3] = 1;
        tg.depth[i] = 1.0f;        /* far: NDC z = 1 */
    }
    st = ut__raster_flat(ctx, o.threads, &tg, pr.tris, pr.n_tris, &rc);
    if (st == UT_OK) {
        int x, y;
        for (y = 0; y < o.height; y++)
            for (x = 0; x < o.width; x++)
                ut_image_set(img, x, y, &tg.color[4 * ((size_t)y * o.width + x)]);
    }
    ut__free(ctx, tg.color);
    ut__free(ctx, tg.depth);
    stats.render_ms = ut__now_ms() - t1;
    stats.triangles_drawn = pr.n_tris - rc.tris_degenerate;
    stats.pixels_shaded = rc.pixels_shaded;
    stats.depth_tests = rc.depth_tests;
    stats.depth_passes = rc.depth_passes;
done:
    ut__free(ctx, pr.tris);
    if (stats_out)
        *stats_out = stats;
    return st;
}
