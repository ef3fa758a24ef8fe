/* src/render/vertex.c: the raster frame's vertex stage: the camera and the lights, each
 * corner's transform (positions by the model matrix, normals by its inverse transpose)
 * through a cache of corners seen a little earlier, lighting per face (flat) or per vertex
 * (Gouraud) or the attributes for per-sample shading (Phong, textures), facing, homogeneous
 * clipping on six planes, the divide and the viewport into raster triangles. */
#include "render_impl.h"

/* The vertex stage's small hot functions (the corner cache's, corner(), to_raster) are
 * UT__INLINE: -O2 left them calls inside the larger ut__prep_range and emit_clipped. */


static uint32_t cc_bits(float f)        /* all bits: -0 is not +0 here */
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* The key of a corner, built in place (whole words, hashed and compared as they are). */
static UT__INLINE void cc_make(cc_key *k, const void *tag, ut_vec3f p, const ut_vec3f *n)
{
    k->tag = n ? (const char *)tag + 1 : tag;
    k->b[0] = cc_bits(p.x);
    k->b[1] = cc_bits(p.y);
    k->b[2] = cc_bits(p.z);
    k->b[3] = n ? cc_bits(n->x) : 0;
    k->b[4] = n ? cc_bits(n->y) : 0;
    k->b[5] = n ? cc_bits(n->z) : 0;
}

/* The slot: the top bits of 64-bit multiplications (low bits of a product see only the
 * low bits of its factors, and floats such as 0.5 have none set). */
static UT__INLINE uint32_t cc_hash(const cc_key *k)
{
    /* a multilinear sum (independent products, no chain through the words), then a mix;
     * the last term: whether the corner has a normal (the tag's low bit) */
    uint64_t h = k->b[0] * 0x9E3779B97F4A7C15ull + k->b[1] * 0xC2B2AE3D27D4EB4Full +
                 k->b[2] * 0x165667B19E3779F9ull + k->b[3] * 0xD6E8FEB86659FD93ull +
                 k->b[4] * 0xFF51AFD7ED558CCDull + k->b[5] * 0xC4CEB9FE1A85EC53ull +
                 ((uintptr_t)k->tag & 1u) * 0x94D049BB133111EBull;
    h ^= h >> 31;
    return (uint32_t)((h * 0x9E3779B97F4A7C15ull) >> (64 - CC_BITS));
}
typedef char cc_slots_are_2_to_the_bits[CC_SLOTS == 1 << CC_BITS ? 1 : -1];
typedef char cc_slot_fits_three_lines[sizeof(cc_slot) <= 3 * CC_ALIGN ? 1 : -1];

/* Equal keys (an unused slot's NULL tag equals none). */
static UT__INLINE bool cc_equal(const cc_key *a, const cc_key *b)
{
    /* written out: -O2 keeps the 6-word loop a loop, at 3 times the instructions */
    uint32_t diff = (a->b[0] ^ b->b[0]) | (a->b[1] ^ b->b[1]) | (a->b[2] ^ b->b[2]) |
                    (a->b[3] ^ b->b[3]) | (a->b[4] ^ b->b[4]) | (a->b[5] ^ b->b[5]);
    return diff == 0 && a->tag == b->tag;
}

ut_status ut__prep_camera(prep *pr)
{
    ut_mat4d view, proj;
    double aspect = (double)pr->o.width / pr->o.height;
    ut_status st;
    ut_scene_info inf;
    if ((st = ut_scene_view(pr->sc, pr->o.view, aspect, &pr->cam)) != UT_OK)
        return st;
    if (!ut_m4d_look_at(pr->cam.from, pr->cam.at, pr->cam.up, &view))
        return ut__fail(pr->ctx, UT_ERR_RANGE, "camera: from equals at, or up is parallel to "
                        "the view direction");
    pr->ortho = pr->cam.projection == UT_PROJECTION_ORTHO;
    proj = pr->ortho ? ut_m4d_ortho(pr->cam.ortho_height, aspect, pr->cam.hither, pr->cam.yon)
                     : ut_m4d_perspective(pr->cam.fov_deg, aspect, pr->cam.hither, pr->cam.yon);
    pr->vp = ut_m4d_mul(&proj, &view);
    pr->eye = pr->cam.from;
    pr->view_dir = ut__v3_normalize(ut__v3_sub(pr->cam.at, pr->cam.from));
    /* No lights in the scene: a white headlight along the view direction. */
    memset(&pr->headlight, 0, sizeof pr->headlight);
    pr->headlight.kind = UT_LIGHT_KIND_DIRECTIONAL;
    pr->headlight.direction = pr->view_dir;
    pr->headlight.color.x = pr->headlight.color.y = pr->headlight.color.z = 1;
    if ((st = ut__lightenv_init(pr->ctx, &pr->env, pr->sc->n_lights ? pr->sc->lights
                                                                    : &pr->headlight,
                                pr->sc->n_lights ? pr->sc->n_lights : 1, pr->sc->materials,
                                pr->sc->n_materials, pr->sc->ambient, pr->o.lighting)) != UT_OK)
        return st;
    /* depth cueing over the scene's bounding sphere (bounds cost a pass over every vertex:
     * only when asked) */
    if (pr->o.lines.depth_cue)
        ut_scene_get_info(pr->sc, &inf);
    if (pr->o.lines.depth_cue && inf.bounds_min.x <= inf.bounds_max.x) {
        ut_vec3d c = ut__v3_scale(ut__v3_add(inf.bounds_min, inf.bounds_max), 0.5);
        double r = 0.5 * ut_v3d_length(ut__v3_sub(inf.bounds_max, inf.bounds_min));
        double d = pr->ortho ? ut__v3_dot(ut__v3_sub(c, pr->eye), pr->view_dir)
                             : ut_v3d_length(ut__v3_sub(c, pr->eye));
        pr->cue_near = d - r > 0 ? d - r : 0;
        pr->cue_far = d + r > pr->cue_near ? d + r : pr->cue_near + 1;
    } else {
        pr->cue_near = 0;
        pr->cue_far = 1;
    }
    return UT_OK;
}


/* sl: the corners' cache slots (their outcodes and raster positions), or NULL */
static ut_status emit_clipped(prep *pr, ut__cvert in[3], int n_attr, const float rgba[4],
                              uint32_t prim, cc_slot *const *sl)
{
    ut__cvert clipped[UT__CLIP_MAX];
    const ut__cvert *out = in;
    const float *xyzw[3] = { NULL, NULL, NULL };
    unsigned codes = 0;
    int k, n = 3;
    ut_status st;
    for (k = 0; k < 3; k++) {
        if (sl && sl[k]) {
            codes |= sl[k]->outcode;
            xyzw[k] = sl[k]->xyzw;
        } else {
            codes |= ut__clip_outcode(in[k].pos);
        }
    }
    /* most triangles lie inside every plane: they go straight through */
    if (codes) {
        out = clipped;
        n = ut__clip_polygon(in, 3, n_attr, clipped);
        xyzw[0] = xyzw[1] = xyzw[2] = NULL;
    }
    if (n == 0) {
        pr->counts->clipped_away++;
        return UT_OK;
    }
    if (n > 3)
        pr->counts->split += (size_t)(n - 3);
    if (pr->fixed_cap) {
        if (pr->n_tris + (size_t)(n - 2) > pr->cap_tris) {
            pr->overflow = true;
            return UT_ERR_NOMEM;         /* not recorded: the chunk is redone serially */
        }
    } else if (pr->n_tris + (size_t)(n - 2) > pr->cap_tris &&   /* (room reserved: no call) */
               (st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris,
                              pr->n_tris + (size_t)(n - 2), sizeof *pr->tris)) != UT_OK) {
        return st;
    }
    for (k = 1; k + 1 < n; k++) {
        ut__rtri *t = &pr->tris[pr->n_tris++];
        to_raster(pr, &out[0], xyzw[0], &t->v[0], n_attr);
        to_raster(pr, &out[k], n == 3 ? xyzw[1] : NULL, &t->v[1], n_attr);
        to_raster(pr, &out[k + 1], n == 3 ? xyzw[2] : NULL, &t->v[2], n_attr);
        memcpy(t->rgba, rgba, sizeof t->rgba);
        t->prim = prim;
    }
    return UT_OK;
}


/* A corner's Gouraud colour into cv->attr[0..2]: lit with the face colour c (white under a
 * texture, which multiplies per sample) on the side it shows, or taken from its cache slot
 * when the slot holds that side lit with the same colour (then stored there). */
static UT__INLINE void gouraud_corner(prep *pr, const double *m, ut_vec3f c, bool textured,
                                      int side, ut_vec3d w, ut_vec3d vn, cc_slot *slot,
                                      ut__cvert *cv)
{
    float col[4];
    ut_vec3f white = { 1, 1, 1 };
    if (slot && slot->lit[side] && slot->colc[side][0] == c.x && slot->colc[side][1] == c.y &&
        slot->colc[side][2] == c.z) {
        cv->attr[0] = slot->col[side][0];
        cv->attr[1] = slot->col[side][1];
        cv->attr[2] = slot->col[side][2];
        return;
    }
    ut__light_eval(&pr->env, m, textured ? white : c, w, vn, to_eye(pr, w), col);
    cv->attr[0] = col[0];
    cv->attr[1] = col[1];
    cv->attr[2] = col[2];
    if (slot) {
        slot->lit[side] = true;
        memcpy(slot->col[side], col, sizeof slot->col[side]);
        slot->colc[side][0] = c.x;
        slot->colc[side][1] = c.y;
        slot->colc[side][2] = c.z;
    }
}

/* Flat mode's texture colour: the texture at the centroid's uv, its footprint the face's uv
 * extent. */
static ut_vec3f flat_texture(const ut__texture *tex, const ut_vec2f *uv)
{
    float fp[4] = { 0, 0, 0, 0 }, tc[4];
    float u0 = fminf(uv[0].x, fminf(uv[1].x, uv[2].x));
    float v0 = fminf(uv[0].y, fminf(uv[1].y, uv[2].y));
    ut_vec3f c;
    fp[0] = fmaxf(uv[0].x, fmaxf(uv[1].x, uv[2].x)) - u0;
    fp[3] = fmaxf(uv[0].y, fmaxf(uv[1].y, uv[2].y)) - v0;
    ut__texture_sample(tex, (uv[0].x + uv[1].x + uv[2].x) / 3, (uv[0].y + uv[1].y + uv[2].y) / 3,
                       fp, tc);
    c.x = tc[0];
    c.y = tc[1];
    c.z = tc[2];
    return c;
}

/* The fixed path's triangle: the normal (the face's, or the corners' vn) as attributes and
 * the object colour; the rasterizer lights them in integers (src/shade/fixed.h). */
static ut_status emit_normals(prep *pr, ut__cvert cv[3], const ut_vec3d *vn, ut_vec3d ng,
                              ut_vec3f c, uint32_t prim, cc_slot *const *sl)
{
    float rgba[4] = { 0, 0, 0, 1 };
    int k;
    for (k = 0; k < 3; k++) {
        ut_vec3d n = vn ? vn[k] : ng;
        cv[k].attr[0] = (float)n.x;
        cv[k].attr[1] = (float)n.y;
        cv[k].attr[2] = (float)n.z;
    }
    rgba[0] = c.x;
    rgba[1] = c.y;
    rgba[2] = c.z;
    return emit_clipped(pr, cv, 3, rgba, prim, sl);
}

/* Unlit frames with vertex colours: the corners' colours (or the face's) as attr[0..2]. */
static int vertex_colours(const prep *pr, ut__cvert cv[3], ut_vec3f c)
{
    int k;
    for (k = 0; k < 3; k++) {
        ut_vec3f vc = pr->vcol ? pr->vcol[k] : c;
        cv[k].attr[0] = vc.x;
        cv[k].attr[1] = vc.y;
        cv[k].attr[2] = vc.z;
    }
    return 3;
}

/* Corner k's normal: the corner cache's, the world BSP's interpolant as it is, or vn[k]
 * normalised. */
static UT__INLINE ut_vec3d corner_n(const prep *pr, const ut_vec3d *vn, cc_slot *const *sl,
                                    int k)
{
    return sl && sl[k] ? sl[k]->vu : pr->vn_raw ? vn[k] : ut__v3_normalize(vn[k]);
}

/* Whether the triangle w goes no further, counted: culled when a corner is not finite, or
 * clipped away when its corners hold cache slots sl whose outcodes share a plane (all three
 * outside it, where the clipper would keep nothing, tested on the same clip positions), in
 * a mode that draws nothing else of it (wire and hidden modes keep its edges).  Then no
 * facing, lighting or attributes are worked out. */
static UT__INLINE bool dropped(prep *pr, const ut_vec3d w[3], cc_slot *const *sl)
{
    ut_mode mode = pr->o.mode;
    int k;
    for (k = 0; k < 3; k++)
        if (!isfinite(w[k].x) || !isfinite(w[k].y) || !isfinite(w[k].z)) {
            pr->counts->culled++;
            return true;
        }
    if (sl && sl[0] && sl[1] && sl[2] && mode != UT_MODE_WIRE && mode != UT_MODE_HIDDEN &&
        (sl[0]->outcode & sl[1]->outcode & sl[2]->outcode) != 0) {
        pr->counts->clipped_away++;
        return true;
    }
    return false;
}

/* emit_tri when no world BSP is capturing (its pieces, after the walk, come here too) */
static ut_status emit_now(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn_in, int material,
                          const double *m, ut_vec3f front, ut_vec3f back,
                          const ut_vec2f *uv, cc_slot *const *sl)
{
    const ut_vec3d *fw = pr->face_w ? pr->face_w : w;     /* facing and flat lighting */
    ut_vec3d ng = ut__v3_cross(ut__v3_sub(fw[1], fw[0]), ut__v3_sub(fw[2], fw[0]));
    ut_vec3d cen = ut__v3_scale(ut__v3_add(ut__v3_add(fw[0], fw[1]), fw[2]), 1.0 / 3);
    ut_vec3d vn[3];
    bool own_n[3];                /* vn[k] is the corner's own unit normal, not the face's */
    ut__cvert cv[3];
    ut_mode mode = pr->o.mode;
    ut_vec3f c;
    float rgba[4] = { 0, 0, 0, 1 };
    bool facing;
    int k, n_attr = 0;
    uint32_t prim = material >= 0 ? (uint32_t)material : (uint32_t)pr->sc->n_materials;
    const ut__texture *tex = uv && pr->textured ? ut__scene_material_texture(pr->sc, material)
                                                : NULL;
    size_t n_before = pr->n_tris, i;
    ut_status st;
    if (tex)
        prim |= TEX_PRIM;
    pr->counts->triangles_in++;
    if (dropped(pr, w, sl))
        return UT_OK;
    ng = ut__v3_normalize(ng);
    if (vn_in) {
        ut_vec3d avg = ut__v3_add(ut__v3_add(vn_in[0], vn_in[1]), vn_in[2]);
        if (ut__v3_dot(avg, ng) < 0)
            ng = ut__v3_scale(ng, -1);
    }
    facing = pr->ortho ? ut__v3_dot(ng, pr->view_dir) <= 0
                       : ut__v3_dot(ng, ut__v3_sub(pr->eye, cen)) >= 0;
    if (!facing)
        ng = ut__v3_scale(ng, -1);
    c = facing ? front : back;
    for (k = 0; k < 3; k++) {
        /* zero-length or NaN vertex normals, or none, fall back to the face normal (which
         * already faces the viewer: it is not turned again): no NaN pixels */
        vn[k] = !vn_in ? ng : corner_n(pr, vn_in, sl, k);
        own_n[k] = vn_in && !(vn[k].x == 0 && vn[k].y == 0 && vn[k].z == 0);
        if (!own_n[k])
            vn[k] = ng;
        else if (!facing)
            vn[k] = ut__v3_scale(vn[k], -1);
        if (sl && sl[k])
            memcpy(cv[k].pos, sl[k]->pos, sizeof cv[k].pos);
        else
            set_pos(&cv[k], clip_of(pr, w[k]));
    }
    if (pr->f->fixed_light)
        return emit_normals(pr, cv, mode == UT_MODE_FLAT ? NULL : vn, ng, c, prim, sl);
    switch (mode) {
    case UT_MODE_WIRE:
        return ut__emit_edges(pr, w, front);
    case UT_MODE_HIDDEN:
        if (pr->f->appel)
            return ut__appel_add(pr, w, front);
        if ((st = ut__emit_edges(pr, w, front)) != UT_OK)
            return st;
        break;
    case UT_MODE_UNLIT:
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z;
        if (pr->f->vertex_colors) {
            n_attr = vertex_colours(pr, cv, c);
            break;
        }
        for (k = 0; k < 3 && tex; k++) {
            cv[k].attr[0] = uv[k].x;
            cv[k].attr[1] = uv[k].y;
        }
        n_attr = tex ? 2 : 0;
        break;
    case UT_MODE_GOURAUD:
        for (k = 0; k < 3; k++) {
            /* cacheable: untextured, and the corner's own normal (not the face's) */
            gouraud_corner(pr, m, c, tex != NULL, !facing, w[k], vn[k],
                           sl && sl[k] && !tex && own_n[k] ? sl[k] : NULL, &cv[k]);
            if (tex) {    /* (u, v, 1); made (u/w, v/w, 1/w) below when screen-linear */
                cv[k].attr[3] = uv[k].x;
                cv[k].attr[4] = uv[k].y;
                cv[k].attr[5] = 1;
            }
        }
        n_attr = tex ? 6 : 3;
        break;
    case UT_MODE_PHONG:
        for (k = 0; k < 3; k++) {
            cv[k].attr[0] = (float)vn[k].x;
            cv[k].attr[1] = (float)vn[k].y;
            cv[k].attr[2] = (float)vn[k].z;
            /* the position relative to the eye: float keeps it to the scene's own size
             * wherever the scene lies (the shader adds the eye back in double) */
            cv[k].attr[3] = (float)(w[k].x - pr->eye.x);
            cv[k].attr[4] = (float)(w[k].y - pr->eye.y);
            cv[k].attr[5] = (float)(w[k].z - pr->eye.z);
            if (tex) {
                cv[k].attr[6] = uv[k].x;
                cv[k].attr[7] = uv[k].y;
            }
        }
        rgba[0] = c.x; rgba[1] = c.y; rgba[2] = c.z;
        n_attr = tex ? 8 : 6;
        break;
    default:   /* flat: once per face at the centroid with the face normal */
        if (tex)
            c = flat_texture(tex, uv);
        ut__light_eval(&pr->env, m, c, cen, ng, to_eye(pr, cen), rgba);
        break;
    }
    st = emit_clipped(pr, cv, n_attr, rgba, prim, sl);
    if (tex && mode == UT_MODE_GOURAUD && !pr->o.raster.perspective_color)
        for (i = n_before; i < pr->n_tris; i++)
            for (k = 0; k < 3; k++) {
                ut__rvert *r = &pr->tris[i].v[k];
                r->a[3] *= r->inv_w;
                r->a[4] *= r->inv_w;
                r->a[5] = r->inv_w;
            }
    return st;
}

/* One world-space triangle with optional vertex normals.  The front is the side its vertex
 * normals point to when it has them, else the counter-clockwise side; the side facing the
 * viewer is shaded (its colour, and normals flipped towards the viewer).
 * sl: the corners' cache slots (prep_range filled w, vn and pos in them), or NULL */
static ut_status emit_tri(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn_in, int material,
                          const double *m, ut_vec3f front, ut_vec3f back,
                          const ut_vec2f *uv, cc_slot *const *sl)
{
    if (pr->wcap)                 /* world BSP: kept, drawn in the tree's order after the walk */
        return ut__wcap_add(pr, w, vn_in, material, m, front, back, uv);
    return emit_now(pr, w, vn_in, material, m, front, back, uv, sl);
}

/* The object-space box a uv map (planar/spherical/cylindrical) is taken over: the whole
 * mesh's or tessellation's, computed once per object; false when no map applies. */
bool ut__map_box(const prep *pr, const ut__object *o, const ut__tess *t, ut_vec3d box[2])
{
    if (!pr->textured || o->uv_map == UT__MAP_NONE)
        return false;
    if (t)
        ut__points_box(t->pos, 3 * t->n_tris, &box[0], &box[1]);
    else
        ut__points_box(o->mesh->positions, o->mesh->n_positions, &box[0], &box[1]);
    return true;
}

/* Corner k of a triangle: its world position *w and transformed normal *vn (when nf is not
 * NULL) from object-space pf and nf, through the corner cache when there is one (the slot
 * is returned, with pos filled too), else computed (NULL).  sl[0 .. k) are the slots the
 * triangle's earlier corners hold: a different corner mapping there is not cached. */
static UT__INLINE cc_slot *corner(prep *pr, const ut__object *o, const ut_mat4d *xf,
                                  const ut_mat4d *nm, ut_vec3f pf, const ut_vec3f *nf,
                                  cc_slot *const *sl, int k, ut_vec3d *w, ut_vec3d *vn)
{
    cc_key key;
    cc_slot *slot = NULL;
    int i;
    if (pr->cc) {
        cc_make(&key, o, pf, nf);
        slot = &pr->cc[cc_hash(&key)];
        if (cc_equal(&slot->key, &key)) {
            *w = slot->w;
            *vn = slot->vn;
            pr->counts->corners_reused++;
            return slot;
        }
        for (i = 0; i < k; i++)
            if (sl[i] == slot)
                slot = NULL;
    }
    *w = ut__m4_point(xf, ut__v3_from_f(pf));
    *vn = nf ? ut__m4_vector(nm, ut__v3_from_f(*nf)) : ut__v3(0, 0, 0);
    if (!pr->cc || !slot)
        return NULL;
    slot->key = key;
    slot->w = *w;
    slot->vn = *vn;
    slot->vu = ut__v3_normalize(*vn);
    set_pos_f(slot->pos, clip_of(pr, *w));
    raster_pos(pr, slot->pos, slot->xyzw);
    slot->outcode = (uint8_t)ut__clip_outcode(slot->pos);
    slot->lit[0] = slot->lit[1] = false;
    return slot;
}

ut_status ut__emit_world_tri(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn, int material,
                             const double *m, ut_vec3f front, ut_vec3f back, const ut_vec2f *uv)
{
    return emit_tri(pr, w, vn, material, m, front, back, uv, NULL);
}

#define PREP_AHEAD 8           /* triangles */

/* Triangles [a, b) of object o: a mesh's own, or those of its tessellation t; box is the
 * uv map's box (map_box) or NULL. */
ut_status ut__prep_range(prep *pr, const ut__object *o, const ut__tess *t, size_t a, size_t b,
                         const ut_vec3d *box)
{
    ut_material mat = o->material >= 0 ? pr->sc->materials[o->material]
                                       : ut_material_default();
    const double *m = ut__lightenv_material(&pr->env, o->material);
    const ut_mesh *me = t ? NULL : o->mesh;
    ut_mat4d nm, xf = o->xf;
    bool have_nm = ut_m4d_normal_matrix(&o->xf, &nm);
    bool map = box != NULL;
    ut_vec3d lo = map ? box[0] : ut__v3(0, 0, 0), hi = map ? box[1] : ut__v3(0, 0, 0);
    ut_status st = UT_OK;
    size_t i;
    if (t && (t->origin.x != 0 || t->origin.y != 0 || t->origin.z != 0)) {
        ut_mat4d to = ut_m4d_translate(t->origin.x, t->origin.y, t->origin.z);
        xf = ut_m4d_mul(&o->xf, &to);             /* the tessellation's relative positions */
    }
    for (i = a; i < b && st == UT_OK; i++) {
        ut_vec3d w[3], vn[3], p[3];
        ut_vec2f uv[3];
        ut_vec3f vcol[3];
        bool has_n, has_uv = false;
        int k;
        cc_slot *sl[3] = { NULL, NULL, NULL };
        if (!me) {
            for (k = 0; k < 3; k++) {
                p[k] = ut__v3_from_f(t->pos[3 * i + k]);
                sl[k] = corner(pr, o, &xf, &nm, t->pos[3 * i + k],
                               have_nm && t->nrm ? &t->nrm[3 * i + k] : NULL, sl, k, &w[k],
                               &vn[k]);
            }
            if (map)
                ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
            st = emit_tri(pr, w, t->nrm ? vn : NULL, o->material, m, mat.color, mat.color,
                          map ? uv : NULL, sl);
            continue;
        }
#ifdef __GNUC__
        if (i + PREP_AHEAD < b) {     /* streams the hardware prefetcher runs too short on */
            __builtin_prefetch(&me->positions[me->pos_idx[3 * (i + PREP_AHEAD)]]);
            if (me->nrm_idx && me->nrm_idx[3 * (i + PREP_AHEAD)] != UT_NO_INDEX)
                __builtin_prefetch(&me->normals[me->nrm_idx[3 * (i + PREP_AHEAD)]]);
        }
        if (pr->n_tris + PREP_AHEAD < pr->cap_tris)
            __builtin_prefetch((const char *)&pr->tris[pr->n_tris + PREP_AHEAD], 1);
#endif
        has_n = me->nrm_idx != NULL && have_nm;
        has_uv = pr->textured && me->uv_idx != NULL;
        for (k = 0; k < 3; k++) {
            const ut_vec3f *nf = NULL;
            p[k] = ut__v3_from_f(me->positions[me->pos_idx[3 * i + k]]);
            if (has_uv) {        /* the mesh's own uvs win over a map */
                uint32_t ti = me->uv_idx[3 * i + k];
                if (ti == UT_NO_INDEX)
                    has_uv = false;
                else
                    uv[k] = me->uvs[ti];
            }
            if (has_n) {
                uint32_t ni = me->nrm_idx[3 * i + k];
                if (ni == UT_NO_INDEX)
                    has_n = false;
                else
                    nf = &me->normals[ni];
            }
            sl[k] = corner(pr, o, &xf, &nm, me->positions[me->pos_idx[3 * i + k]], nf, sl, k,
                           &w[k], &vn[k]);
        }
        if (!has_uv && map) {
            ut__map_uvs(o->uv_map, o->uv_axis, lo, hi, p, uv);
            has_uv = true;
        }
        if (me->colors && pr->f->vertex_colors) {
            for (k = 0; k < 3; k++)
                vcol[k] = me->colors[me->pos_idx[3 * i + k]];
            pr->vcol = vcol;
        } else {
            pr->vcol = NULL;
        }
        /* A material set on the object (.utah "use") wins over per-face colours. */
        if (me->front && o->material < 0)
            st = emit_tri(pr, w, has_n ? vn : NULL, o->material, m, me->front[i],
                          me->back ? me->back[i] : me->front[i], has_uv ? uv : NULL, sl);
        else
            st = emit_tri(pr, w, has_n ? vn : NULL, o->material, m, mat.color, mat.color,
                          has_uv ? uv : NULL, sl);
        pr->vcol = NULL;
    }
    return st;
}
