/* src/scene/scene.c: scenes and meshes: building, views, info (loading: src/io/load.c).
 * A scene owns its objects; a failed load returns no scene at all (nothing half-built). */
#include "scene_impl.h"
#include "core/mat.h"
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

ut_material ut_material_default(void)
{
    ut_material m;
    memset(&m, 0, sizeof m);
    m.color.x = m.color.y = m.color.z = 0.8f;
    m.ka = 0.1f;
    m.kd = 0.9f;
    m.ks = 0.0f;
    m.shine = 32.0f;
    m.transmit = 0.0f;
    m.ior = 1.0f;
    return m;
}

/* ---- meshes ---- */

size_t ut__v3f_finite_prefix(const ut_vec3f *a, size_t n)
{
    const unsigned char *b = (const unsigned char *)a;
    size_t i = 0, w;
    typedef char three_words[sizeof *a == 3 * sizeof(uint32_t) ? 1 : -1];
    (void)sizeof(three_words);
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    {
        const __m128i exp = _mm_set1_epi32(0x7f800000), one = _mm_set1_epi32(0x00800000);
        for (; i + 4 <= 3 * n; i += 4) {             /* stops at the block with a bad one */
            __m128i u = _mm_loadu_si128((const __m128i *)(const void *)(b + 4 * i));
            if (_mm_movemask_ps(_mm_castsi128_ps(_mm_add_epi32(_mm_and_si128(u, exp), one))))
                break;
        }
    }
#endif
    for (w = i; w < 3 * n; w++) {
        uint32_t u;
        memcpy(&u, b + sizeof u * w, sizeof u);
        if (((u & 0x7f800000u) + 0x00800000u) & 0x80000000u)
            return w / 3;
    }
    return n;
}

static ut_status check_idx(ut_context *ctx, const uint32_t *idx, size_t n_tris, size_t limit,
                           bool allow_none, const char *what)
{
    size_t i;
    if (!idx)
        return UT_OK;
    for (i = 0; i < 3 * n_tris; i++) {
        if (idx[i] == UT_NO_INDEX && allow_none)
            continue;
        if (idx[i] >= limit)
            return ut__fail(ctx, UT_ERR_RANGE, "mesh: %s index %lu of triangle %lu is out of "
                            "range (%lu available)", what, (unsigned long)idx[i],
                            (unsigned long)(i / 3), (unsigned long)limit);
    }
    return UT_OK;
}

void ut_mesh_free(ut_mesh *m)
{
    ut_context *ctx;
    if (!m)
        return;
    ctx = m->ctx;
    ut__free(ctx, m->positions);
    ut__free(ctx, m->normals);
    ut__free(ctx, m->uvs);
    ut__free(ctx, m->pos_idx);
    ut__free(ctx, m->nrm_idx);
    ut__free(ctx, m->uv_idx);
    ut__free(ctx, m->front);
    ut__free(ctx, m->back);
    ut__free(ctx, m->colors);
    ut__free(ctx, m);
}

static void *dup_array(ut_context *ctx, const void *src, size_t n, size_t elem, bool *fail)
{
    void *d;
    if (!src || n == 0)
        return NULL;
    d = ut__calloc(ctx, n, elem);
    if (!d) {
        *fail = true;
        return NULL;
    }
    memcpy(d, src, n * elem);
    return d;
}

ut_status ut_mesh_create(ut_context *ctx, const ut_mesh_desc *d, ut_mesh **out)
{
    ut_mesh *m;
    ut_status st;
    bool fail = false;
    size_t i;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx || !d)
        return ut__fail(ctx, UT_ERR_ARG, "ut_mesh_create: NULL argument");
    if ((d->n_positions && !d->positions) || (d->n_tris && !d->pos_idx) ||
        (d->n_normals && !d->normals) || (d->n_uvs && !d->uvs))
        return ut__fail(ctx, UT_ERR_ARG, "ut_mesh_create: a count without its array");
    if (d->n_positions >= UT_NO_INDEX || d->n_normals >= UT_NO_INDEX || d->n_uvs >= UT_NO_INDEX)
        return ut__fail(ctx, UT_ERR_RANGE, "ut_mesh_create: more than 2^32-1 vertices");
    if (!isfinite(d->origin.x) || !isfinite(d->origin.y) || !isfinite(d->origin.z))
        return ut__fail(ctx, UT_ERR_RANGE, "mesh: the origin is not finite");
    if ((i = ut__v3f_finite_prefix(d->positions, d->n_positions)) < d->n_positions)
        return ut__fail(ctx, UT_ERR_RANGE, "mesh: position %lu is not finite",
                        (unsigned long)i);
    if (d->colors && (i = ut__v3f_finite_prefix(d->colors, d->n_positions)) < d->n_positions)
        return ut__fail(ctx, UT_ERR_RANGE, "mesh: colour %lu is not finite",
                        (unsigned long)i);
    if ((i = ut__v3f_finite_prefix(d->normals, d->n_normals)) < d->n_normals)
        return ut__fail(ctx, UT_ERR_RANGE, "mesh: normal %lu is not finite",
                        (unsigned long)i);
    if ((st = check_idx(ctx, d->pos_idx, d->n_tris, d->n_positions, false, "position")) ||
        (st = check_idx(ctx, d->nrm_idx, d->n_tris, d->n_normals, true, "normal")) ||
        (st = check_idx(ctx, d->uv_idx, d->n_tris, d->n_uvs, true, "uv")))
        return st;
    m = ut__calloc(ctx, 1, sizeof *m);
    if (!m)
        return ut__nomem(ctx, "a mesh");
    m->ctx = ctx;
    m->n_positions = d->n_positions;
    m->n_normals = d->n_normals;
    m->n_uvs = d->n_uvs;
    m->n_tris = d->n_tris;
    m->origin = d->origin;
    m->positions = dup_array(ctx, d->positions, d->n_positions, sizeof(ut_vec3f), &fail);
    m->normals = dup_array(ctx, d->normals, d->n_normals, sizeof(ut_vec3f), &fail);
    m->uvs = dup_array(ctx, d->uvs, d->n_uvs, sizeof(ut_vec2f), &fail);
    m->pos_idx = dup_array(ctx, d->pos_idx, 3 * d->n_tris, sizeof(uint32_t), &fail);
    m->nrm_idx = dup_array(ctx, d->nrm_idx, 3 * d->n_tris, sizeof(uint32_t), &fail);
    m->uv_idx = dup_array(ctx, d->uv_idx, 3 * d->n_tris, sizeof(uint32_t), &fail);
    m->front = dup_array(ctx, d->front, d->n_tris, sizeof(ut_vec3f), &fail);
    m->back = dup_array(ctx, d->back, d->n_tris, sizeof(ut_vec3f), &fail);
    m->colors = dup_array(ctx, d->colors, d->n_positions, sizeof(ut_vec3f), &fail);
    if (fail) {
        ut_mesh_free(m);
        return ut__nomem(ctx, "a mesh");
    }
    *out = m;
    return UT_OK;
}

void ut_mesh_get(const ut_mesh *m, ut_mesh_desc *d)
{
    if (!d)
        return;
    memset(d, 0, sizeof *d);
    if (!m)
        return;
    d->n_positions = m->n_positions;
    d->positions = m->positions;
    d->n_normals = m->n_normals;
    d->normals = m->normals;
    d->n_uvs = m->n_uvs;
    d->uvs = m->uvs;
    d->n_tris = m->n_tris;
    d->pos_idx = m->pos_idx;
    d->nrm_idx = m->nrm_idx;
    d->uv_idx = m->uv_idx;
    d->front = m->front;
    d->back = m->back;
    d->origin = m->origin;
    d->colors = m->colors;
}

/* ---- scenes ---- */

ut_status ut__scene_new(ut_context *ctx, ut_scene **out)
{
    ut_scene *sc;
    *out = NULL;
    sc = ut__calloc(ctx, 1, sizeof *sc);
    if (!sc)
        return ut__nomem(ctx, "a scene");
    sc->ctx = ctx;
    sc->objview_dir = ut_v3d(0, 0, 1);
    sc->objview_up = ut_v3d(0, 1, 0);
    sc->ambient = 1.0;
    sc->crease = UT_CREASE_DEFAULT;
    *out = sc;
    return UT_OK;
}

ut_status ut_scene_create(ut_context *ctx, ut_scene **out)
{
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    return ut__scene_new(ctx, out);
}

void ut__object_release(ut_context *ctx, ut__object *o)
{
    ut_mesh_free(o->mesh);
    o->mesh = NULL;
    ut__free(ctx, o->name);
    o->name = NULL;
    ut__free(ctx, o->patches.du);
    ut__free(ctx, o->patches.dv);
    ut__free(ctx, o->patches.first);
    ut__free(ctx, o->patches.cp);
    memset(&o->patches, 0, sizeof o->patches);
    ut__free(ctx, o->curve.ctrl);
    ut__free(ctx, o->curve.knots);
    memset(&o->curve, 0, sizeof o->curve);
}

void ut_scene_free(ut_scene *sc)
{
    size_t i;
    ut_context *ctx;
    if (!sc)
        return;
    ctx = sc->ctx;
    for (i = 0; i < sc->n_objects; i++)
        ut__object_release(ctx, &sc->objects[i]);
    ut__free(ctx, sc->objects);
    for (i = 0; i < sc->n_materials; i++)
        ut__free(ctx, sc->material_names ? sc->material_names[i] : NULL);
    ut__free(ctx, sc->material_names);
    ut__free(ctx, sc->materials);
    ut__free(ctx, sc->lights);
    ut__scene_free_textures(sc);
    for (i = 0; i < sc->n_warnings; i++)
        ut__free(ctx, sc->warnings[i]);
    ut__free(ctx, sc->warnings);
    for (i = 0; i < sc->n_files; i++)
        ut__free(ctx, sc->files[i]);
    ut__free(ctx, sc->files);
    for (i = 0; i < sc->n_volumes; i++)
        ut__volume_free(sc->volumes[i]);
    ut__free(ctx, sc->volumes);
    ut__free(ctx, sc->tf);
    ut__free(ctx, sc);
}

ut_status ut__scene_add_file(ut_scene *sc, const char *path)
{
    size_t i;
    char *copy;
    for (i = 0; i < sc->n_files; i++)
        if (!strcmp(sc->files[i], path))
            return UT_OK;
    if (ut__grow(sc->ctx, (void **)&sc->files, &sc->cap_files, sc->n_files + 1,
                 sizeof *sc->files) != UT_OK || !(copy = ut__strdup(sc->ctx, path)))
        return ut__nomem(sc->ctx, "the list of files read");
    sc->files[sc->n_files++] = copy;
    return UT_OK;
}

const char *ut_scene_file(const ut_scene *sc, size_t i)
{
    return sc && i < sc->n_files ? sc->files[i] : NULL;
}

void ut__scene_warn(ut_scene *sc, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    char *copy;
    if (sc->n_warnings >= UT__MAX_WARNINGS) {
        sc->dropped_warnings++;
        return;
    }
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (ut__grow(sc->ctx, (void **)&sc->warnings, &sc->cap_warnings, sc->n_warnings + 1,
                 sizeof *sc->warnings) != UT_OK || !(copy = ut__strdup(sc->ctx, msg))) {
        ut__error_drop(sc->ctx);           /* a warning that cannot be kept is counted */
        sc->dropped_warnings++;
        return;
    }
    sc->warnings[sc->n_warnings++] = copy;
}

const char *ut_scene_warning(const ut_scene *sc, size_t i)
{
    if (!sc)
        return NULL;
    if (i < sc->n_warnings)
        return sc->warnings[i];
    if (i == sc->n_warnings && sc->dropped_warnings)
        return "more warnings were dropped";
    return NULL;
}

ut_status ut__scene_push(ut_scene *sc, const ut__object *obj)
{
    ut_status st = ut__grow(sc->ctx, (void **)&sc->objects, &sc->cap_objects, sc->n_objects + 1,
                            sizeof *sc->objects);
    ut__object *o;
    if (st != UT_OK)
        return st;
    o = &sc->objects[sc->n_objects++];
    *o = *obj;
    if (o->kind == UT__OBJ_MESH && o->mesh &&
        (o->mesh->origin.x != 0 || o->mesh->origin.y != 0 || o->mesh->origin.z != 0)) {
        /* the object's transform takes the mesh's relative positions: xf T(origin), in
         * double, so every consumer of xf sees them where they are */
        ut_mat4d t = ut_m4d_translate(o->mesh->origin.x, o->mesh->origin.y,
                                      o->mesh->origin.z);
        o->xf = ut_m4d_mul(&o->xf, &t);
    }
    return UT_OK;
}

ut_status ut_scene_add_material(ut_scene *sc, const ut_material *m, int *index_out)
{
    ut_status st;
    if (!sc || !m)
        return UT_ERR_ARG;
    if (sc->n_materials >= 1u << 24)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "more than 2^24 materials");
    st = ut__grow(sc->ctx, (void **)&sc->materials, &sc->cap_materials, sc->n_materials + 1,
                  sizeof *sc->materials);
    if (st == UT_OK)
        st = ut__grow(sc->ctx, (void **)&sc->material_names, &sc->cap_material_names,
                      sc->n_materials + 1, sizeof *sc->material_names);
    if (st != UT_OK)
        return st;
    sc->materials[sc->n_materials] = *m;
    sc->material_names[sc->n_materials] = NULL;
    if (index_out)
        *index_out = (int)sc->n_materials;
    sc->n_materials++;
    return UT_OK;
}

static ut_status check_material_index(ut_scene *sc, int material)
{
    if (material < -1 || (material >= 0 && (size_t)material >= sc->n_materials))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "material index %d out of range (%lu materials)",
                        material, (unsigned long)sc->n_materials);
    return UT_OK;
}

void ut__object_smooth(ut__object *o)
{
    o->normals_pending = o->kind == UT__OBJ_MESH && o->smooth && o->crease >= 0;
}

ut_status ut__scene_normals(const ut_scene *sc)
{
    size_t i;
    for (i = 0; sc && i < sc->n_objects; i++) {
        ut__object *o = &sc->objects[i];     /* the scene's objects, not the const header */
        ut__smooth_report rep;
        ut_status st;
        if (!o->normals_pending)
            continue;
        if ((st = ut__mesh_smooth(o->mesh, o->n_given_normals, o->crease, &rep)) != UT_OK)
            return st;
        o->repaired_normals = rep.repaired;
        o->normals_pending = false;
    }
    return UT_OK;
}

ut_status ut_scene_generate_normals(ut_scene *sc)
{
    return sc ? ut__scene_normals(sc) : UT_ERR_ARG;
}

ut_status ut_scene_add_mesh(ut_scene *sc, const ut_mesh *mesh, int material, const ut_mat4d *xf)
{
    ut__object o;
    ut_mesh_desc d;
    ut_status st;
    if (!sc || !mesh)
        return UT_ERR_ARG;
    if ((st = check_material_index(sc, material)) != UT_OK)
        return st;
    memset(&o, 0, sizeof o);
    o.kind = UT__OBJ_MESH;
    o.material = material;
    o.xf = xf ? *xf : ut_m4d_identity();
    o.smooth = true;
    o.crease = sc->crease;
    o.n_given_normals = mesh->n_normals;
    ut_mesh_get(mesh, &d);
    if ((st = ut_mesh_create(sc->ctx, &d, &o.mesh)) != UT_OK)
        return st;
    ut__object_smooth(&o);
    if ((st = ut__scene_push(sc, &o)) != UT_OK)
        ut_mesh_free(o.mesh);
    return st;
}

ut_status ut_scene_set_crease(ut_scene *sc, double crease_deg)
{
    size_t i;
    if (!sc)
        return UT_ERR_ARG;
    if (crease_deg != UT_CREASE_OFF && !(crease_deg >= 0 && crease_deg <= 180))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "crease angle: expected 0..180 degrees or off, "
                        "found %g", crease_deg);
    sc->crease = crease_deg;
    for (i = 0; i < sc->n_objects; i++) {
        ut__object *o = &sc->objects[i];
        if (o->kind != UT__OBJ_MESH || !o->smooth)
            continue;
        o->crease = crease_deg;
        if (crease_deg < 0) {                 /* off: back to the normals the file gave */
            ut__mesh_unsmooth(o->mesh, o->n_given_normals);
            o->repaired_normals = 0;
        }
        ut__object_smooth(o);
    }
    return UT_OK;
}

ut_status ut_scene_add_sphere(ut_scene *sc, ut_vec3d centre, double radius, int material,
                              const ut_mat4d *xf)
{
    ut__object o;
    ut_status st;
    if (!sc)
        return UT_ERR_ARG;
    if (!(radius > 0) || !isfinite(radius) || !isfinite(centre.x) || !isfinite(centre.y) ||
        !isfinite(centre.z))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "sphere: radius must be > 0 and values finite");
    if ((st = check_material_index(sc, material)) != UT_OK)
        return st;
    memset(&o, 0, sizeof o);
    o.kind = UT__OBJ_SPHERE;
    o.material = material;
    o.xf = xf ? *xf : ut_m4d_identity();
    o.centre = centre;
    o.radius = radius;
    return ut__scene_push(sc, &o);
}

ut_status ut_scene_add_light(ut_scene *sc, const ut_light *l)
{
    ut_status st;
    if (!sc || !l)
        return UT_ERR_ARG;
    if (l->kind == UT_LIGHT_KIND_DIRECTIONAL && ut_v3d_length(l->direction) == 0)
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected a directional light with a non-zero "
                        "direction, found %g %g %g", l->direction.x, l->direction.y,
                        l->direction.z);
    if (!(l->c1 >= 0 && l->c2 >= 0 && l->c3 >= 0))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected light attenuation coefficients >= 0, "
                        "found %g %g %g", l->c1, l->c2, l->c3);
    st = ut__grow(sc->ctx, (void **)&sc->lights, &sc->cap_lights, sc->n_lights + 1,
                  sizeof *sc->lights);
    if (st != UT_OK)
        return st;
    sc->lights[sc->n_lights++] = *l;
    return UT_OK;
}

ut_status ut_scene_set_camera(ut_scene *sc, const ut_camera *cam)
{
    ut_mat4d m;
    if (!sc || !cam)
        return UT_ERR_ARG;
    if (!ut_m4d_look_at(cam->from, cam->at, cam->up, &m)) {
        ut_vec3d d = ut_v3d_sub(cam->at, cam->from);
        if (!(ut_v3d_length(d) > 0))
            return ut__fail(sc->ctx, UT_ERR_RANGE, "expected a camera 'at' apart from 'from', "
                            "found both %g %g %g", cam->at.x, cam->at.y, cam->at.z);
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected a camera 'up' not parallel to the view "
                        "direction, found up %g %g %g along at - from = %g %g %g", cam->up.x,
                        cam->up.y, cam->up.z, d.x, d.y, d.z);
    }
    if (cam->projection == UT_PROJECTION_PERSPECTIVE && !(cam->fov_deg > 0 && cam->fov_deg < 180))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected a camera angle in (0, 180) degrees, "
                        "found %g", cam->fov_deg);
    if (cam->projection == UT_PROJECTION_ORTHO && !(cam->ortho_height > 0))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected an ortho view height > 0, found %g",
                        cam->ortho_height);
    if (!(cam->hither > 0) || !(cam->yon > cam->hither))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "expected camera distances 0 < hither < yon, "
                        "found hither %g, yon %g", cam->hither, cam->yon);
    sc->camera = *cam;
    sc->has_camera = true;
    return UT_OK;
}

void ut_scene_set_background(ut_scene *sc, ut_vec3f rgb)
{
    if (!sc)
        return;
    sc->background = rgb;
    sc->has_background = true;
}

ut_status ut_scene_transform_objects(ut_scene *sc, const ut_mat4d *m)
{
    ut_mat4d inv;
    size_t i;
    int r, c;
    if (!sc || !m)
        return UT_ERR_ARG;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++)
            if (!isfinite(m->m[r][c]))
                return ut__fail(sc->ctx, UT_ERR_RANGE, "scene transform: not finite");
    if (!ut_m4d_invert(m, &inv))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "scene transform: singular matrix");
    for (i = 0; i < sc->n_objects; i++)
        sc->objects[i].xf = ut_m4d_mul(m, &sc->objects[i].xf);
    ut__scene_check_far(sc);
    return UT_OK;
}

void ut__scene_check_far(ut_scene *sc)
{
    ut_scene_info inf;
    double e, d;
    if (sc->far_warned || !sc->n_objects)
        return;
    ut_scene_get_info(sc, &inf);
    if (!(inf.bounds_min.x <= inf.bounds_max.x))
        return;
    e = ut_v3d_length(ut_v3d_sub(inf.bounds_max, inf.bounds_min));
    d = 0.5 * ut_v3d_length(ut_v3d_add(inf.bounds_min, inf.bounds_max));
    if (d > UT__FAR_RATIO * e) {
        sc->far_warned = true;
        ut__scene_warn(sc, "the scene lies %.3g times its own size (%.3g) from the world "
                       "origin: beyond 2^26 times its size, its shape keeps less than float "
                       "precision; translate it nearer the origin", e > 0 ? d / e : d, e);
    }
}

void ut_scene_set_size(ut_scene *sc, int w, int h)
{
    if (!sc)
        return;
    sc->width = w > 0 ? w : 0;
    sc->height = h > 0 ? h : 0;
}

/* ---- bounds, info, views ---- */

static void grow_box(ut_vec3d *lo, ut_vec3d *hi, ut_vec3d p)
{
    if (p.x < lo->x) lo->x = p.x;
    if (p.y < lo->y) lo->y = p.y;
    if (p.z < lo->z) lo->z = p.z;
    if (p.x > hi->x) hi->x = p.x;
    if (p.y > hi->y) hi->y = p.y;
    if (p.z > hi->z) hi->z = p.z;
}

/* The 8 corners of an object-space box, transformed. */
static void grow_box_xf(ut_vec3d *lo, ut_vec3d *hi, const ut_mat4d *xf, ut_vec3d a, ut_vec3d b)
{
    int i;
    for (i = 0; i < 8; i++) {
        ut_vec3d c = ut_v3d(i & 1 ? b.x : a.x, i & 2 ? b.y : a.y, i & 4 ? b.z : a.z);
        grow_box(lo, hi, ut_m4d_apply_point(xf, c));
    }
}

/* The box of n float points under xf: the bits of each point through ut_m4d_apply_point.
 * Under the identity that product is p + 0 for a finite p (1 p + 0 q + 0 r + 0, w' = 1: only
 * the sign of a zero changes), and a point with an infinite or NaN coordinate comes out NaN
 * (w' is) and widens nothing; so there the box is taken in float and converted once. */
static void points_box(const ut_mat4d *xf, const ut_vec3f *p, size_t n, ut_vec3d *lo,
                       ut_vec3d *hi)
{
    const ut_mat4d id = ut_m4d_identity(), m = *xf;   /* m: no reloads through lo and hi */
    size_t i;
    if (memcmp(&m, &id, sizeof m) == 0) {
        float x0 = HUGE_VALF, y0 = HUGE_VALF, z0 = HUGE_VALF;
        float x1 = -HUGE_VALF, y1 = -HUGE_VALF, z1 = -HUGE_VALF;
        for (i = 0; i < n; i++) {
            ut_vec3f q = p[i];
            if (!(isfinite(q.x) && isfinite(q.y) && isfinite(q.z)))
                continue;
            x0 = q.x < x0 ? q.x : x0;
            y0 = q.y < y0 ? q.y : y0;
            z0 = q.z < z0 ? q.z : z0;
            x1 = q.x > x1 ? q.x : x1;
            y1 = q.y > y1 ? q.y : y1;
            z1 = q.z > z1 ? q.z : z1;
        }
        if (x0 <= x1) {
            grow_box(lo, hi, ut_v3d((double)x0 + 0.0, (double)y0 + 0.0, (double)z0 + 0.0));
            grow_box(lo, hi, ut_v3d((double)x1 + 0.0, (double)y1 + 0.0, (double)z1 + 0.0));
        }
        return;
    }
    for (i = 0; i < n; i++)
        grow_box(lo, hi, ut__m4_point(&m, ut__v3_from_f(p[i])));
}

bool ut__object_bounds(const ut__object *o, ut_vec3d *lo, ut_vec3d *hi)
{
    size_t i;
    *lo = ut_v3d(HUGE_VAL, HUGE_VAL, HUGE_VAL);
    *hi = ut_v3d(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    switch (o->kind) {
    case UT__OBJ_MESH:
        points_box(&o->xf, o->mesh->positions, o->mesh->n_positions, lo, hi);
        break;
    case UT__OBJ_SPHERE: {
        ut_vec3d r = ut_v3d(o->radius, o->radius, o->radius);
        grow_box_xf(lo, hi, &o->xf, ut_v3d_sub(o->centre, r), ut_v3d_add(o->centre, r));
        break;
    }
    case UT__OBJ_CONE: {
        double r = o->base_radius > o->apex_radius ? o->base_radius : o->apex_radius;
        ut_vec3d a = o->base, b = o->base, rr = ut_v3d(r, r, r);
        grow_box(&a, &b, o->apex);
        grow_box_xf(lo, hi, &o->xf, ut_v3d_sub(a, rr), ut_v3d_add(b, rr));
        break;
    }
    case UT__OBJ_PATCHES:   /* the convex hull property: control points bound the surface */
        for (i = 0; i < o->patches.n_cp; i++)
            grow_box(lo, hi, ut__m4_point(&o->xf, o->patches.cp[i]));
        break;
    case UT__OBJ_CURVE:     /* the convex hull property again */
        for (i = 0; i < o->curve.n_ctrl; i++)
            grow_box(lo, hi, ut__m4_point(&o->xf, o->curve.ctrl[i]));
        break;
    case UT__OBJ_QUADRIC:   /* its tessellation (the surface may not fill its box) */
        points_box(&o->xf, o->mesh->positions, o->mesh->n_positions, lo, hi);
        break;
    }
    return lo->x <= hi->x;
}

void ut_scene_get_info(const ut_scene *sc, ut_scene_info *inf)
{
    size_t i;
    if (!inf)
        return;
    memset(inf, 0, sizeof *inf);
    inf->bounds_min = ut_v3d(HUGE_VAL, HUGE_VAL, HUGE_VAL);
    inf->bounds_max = ut_v3d(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    inf->background = ut_v3f_from_d(ut_v3d(20 / 255.0, 92 / 255.0, 192 / 255.0));
    if (!sc)
        return;
    inf->objects = sc->n_objects;
    inf->animated = sc->animated;
    for (i = 0; i < sc->n_objects; i++) {
        const ut__object *o = &sc->objects[i];
        ut_vec3d lo, hi;
        switch (o->kind) {
        case UT__OBJ_MESH:
            inf->meshes++;
            inf->triangles += o->mesh->n_tris;
            inf->vertices += o->mesh->n_positions;
            if (o->smooth && o->mesh->n_normals > o->n_given_normals) {
                inf->smoothed_meshes++;
                inf->generated_normals += o->mesh->n_normals - o->n_given_normals;
            }
            inf->repaired_normals += o->repaired_normals;
            inf->pending_normal_meshes += o->normals_pending;
            break;
        case UT__OBJ_SPHERE: inf->spheres++; break;
        case UT__OBJ_CONE: inf->cones++; break;
        case UT__OBJ_PATCHES:
            inf->patch_sets++;
            inf->patches += o->patches.n;
            break;
        case UT__OBJ_CURVE: inf->curves++; break;
        case UT__OBJ_QUADRIC:
            inf->quadrics++;
            inf->triangles += o->mesh->n_tris;
            inf->vertices += o->mesh->n_positions;
            break;
        }
        if (ut__object_bounds(o, &lo, &hi)) {
            grow_box(&inf->bounds_min, &inf->bounds_max, lo);
            grow_box(&inf->bounds_min, &inf->bounds_max, hi);
        }
    }
    for (i = 0; i < sc->n_volumes; i++) {    /* the box of the voxel centres */
        const ut__volume *v = sc->volumes[i];
        grow_box_xf(&inf->bounds_min, &inf->bounds_max, &v->i2w, ut_v3d(0, 0, 0),
                    ut_v3d(v->n[0] - 1, v->n[1] - 1, v->n[2] - 1));
    }
    inf->lights = sc->n_lights;
    inf->materials = sc->n_materials;
    inf->textures = sc->n_textures;
    for (i = 0; i < sc->n_materials; i++) {
        if (sc->materials[i].transmit > 0)
            inf->transparent_materials++;
        if (sc->materials[i].ks > 0)
            inf->reflective_materials++;
    }
    inf->has_camera = sc->has_camera;
    inf->has_background = sc->has_background;
    if (sc->has_background)
        inf->background = sc->background;
    inf->width = sc->width;
    inf->height = sc->height;
}

bool ut_scene_get_light(const ut_scene *sc, size_t i, ut_light *out)
{
    if (!sc || !out || i >= sc->n_lights)
        return false;
    *out = sc->lights[i];
    return true;
}

bool ut_scene_get_material(const ut_scene *sc, size_t i, ut_material *out)
{
    if (!sc || !out || i >= sc->n_materials)
        return false;
    *out = sc->materials[i];
    return true;
}

ut_status ut_scene_view(const ut_scene *sc, ut_view view, double aspect, ut_camera *out)
{
    ut_scene_info inf;
    ut_vec3d c, dir, up;
    double r, dist, fov = 30.0, half;
    if (!sc || !out)
        return UT_ERR_ARG;
    if (!(aspect > 0) || !isfinite(aspect))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "view: aspect must be > 0");
    if (view == UT_VIEW_DEFAULT) {
        if (!sc->has_camera && sc->n_objects == 0 && sc->n_volumes == 0)
            return ut__fail(sc->ctx, UT_ERR_RANGE, "expected a scene with objects or a camera, "
                            "found neither: nothing to view");
        view = sc->has_camera ? UT_VIEW_CAMERA : UT_VIEW_OBJECT;
    }
    if (view == UT_VIEW_CAMERA) {
        if (!sc->has_camera)
            return ut__fail(sc->ctx, UT_ERR_ARG, "--view camera: the scene has no camera "
                            "(use --view object, or add a camera statement)");
        *out = sc->camera;
        return UT_OK;
    }
    ut_scene_get_info(sc, &inf);
    if (!(inf.bounds_min.x <= inf.bounds_max.x))
        return ut__fail(sc->ctx, UT_ERR_RANGE, "the object view: expected objects to frame, "
                        "found none");
    c = ut_v3d_scale(ut_v3d_add(inf.bounds_min, inf.bounds_max), 0.5);
    r = 0.5 * ut_v3d_length(ut_v3d_sub(inf.bounds_max, inf.bounds_min));
    if (!(r > 0))
        r = 1;
    /* The bounding sphere fills 90% of the smaller image side: along the vertical the half
     * angle is fov/2; along a narrower horizontal the half-width shrinks by aspect. */
    half = tan(fov * 3.14159265358979323846 / 360.0);
    if (aspect < 1)
        half *= aspect;
    dist = r / (0.9 * half);
    dist = sqrt(dist * dist + r * r);     /* tangent distance -> centre distance */
    dir = ut_v3d_normalize(sc->objview_dir);
    up = sc->objview_up;
    memset(out, 0, sizeof *out);
    out->from = ut_v3d_add(c, ut_v3d_scale(dir, dist));
    out->at = c;
    out->up = up;
    out->fov_deg = fov;
    out->ortho_height = 2 * r / 0.9;
    out->hither = (dist - r) * 0.5 > dist * 1e-4 ? (dist - r) * 0.5 : dist * 1e-4;
    out->yon = (dist + r) * 1.5;
    out->projection = UT_PROJECTION_PERSPECTIVE;
    return UT_OK;
}
