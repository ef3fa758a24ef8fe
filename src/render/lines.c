/* src/render/lines.c: the lines of a raster frame: the edges of wire and hidden modes (each
 * world-space edge drawn once, whichever triangles share it), curves as polylines, and the
 * depth cue that dims a line with its distance from the eye. */
#include "render_impl.h"
#include "core/hash.h"

static uint64_t key_hash(const edge_key *k)
{
    uint64_t h = UT__FNV_BASIS;
    int i;
    for (i = 0; i < 6; i++)
        h = ut__fnv_word(h, k->b[i]);
    return ut__fnv_fold(h);
}

/* Insert; *fresh tells whether the edge was new. */
static ut_status edge_insert(ut_context *ctx, edge_set *s, const edge_key *k, bool *fresh)
{
    size_t i;
    if (2 * (s->n + 1) > s->cap) {
        edge_set g;
        size_t j;
        g.cap = s->cap ? 2 * s->cap : 1024;
        g.n = 0;
        g.keys = ut__calloc(ctx, g.cap, sizeof *g.keys);
        g.used = ut__calloc(ctx, g.cap, 1);
        if (!g.keys || !g.used) {
            ut__free(ctx, g.keys);
            ut__free(ctx, g.used);
            return ut__nomem(ctx, "the wireframe edge set");
        }
        for (j = 0; j < s->cap; j++)
            if (s->used[j]) {
                size_t p = (size_t)key_hash(&s->keys[j]) & (g.cap - 1);
                while (g.used[p])
                    p = (p + 1) & (g.cap - 1);
                g.used[p] = 1;
                g.keys[p] = s->keys[j];
                g.n++;
            }
        ut__free(ctx, s->keys);
        ut__free(ctx, s->used);
        *s = g;
    }
    i = (size_t)key_hash(k) & (s->cap - 1);
    while (s->used[i]) {
        if (!memcmp(&s->keys[i], k, sizeof *k)) {
            *fresh = false;
            return UT_OK;
        }
        i = (i + 1) & (s->cap - 1);
    }
    s->used[i] = 1;
    s->keys[i] = *k;
    s->n++;
    *fresh = true;
    return UT_OK;
}


float ut__line_cue(const prep *pr, ut_vec3d p)
{
    double d, t;
    if (!pr->o.lines.depth_cue)
        return 1;
    d = pr->ortho ? ut__v3_dot(ut__v3_sub(p, pr->eye), pr->view_dir)
                  : ut_v3d_length(ut__v3_sub(p, pr->eye));
    t = (d - pr->cue_near) / (pr->cue_far - pr->cue_near);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return (float)(1 - 0.75 * t);
}

/* The world segment a-b as a clipped screen line of colour c times `shade` and the depth cue
 * (nothing when it is clipped away). */
ut_status ut__emit_line(prep *pr, ut_vec3d a, ut_vec3d b, ut_vec3f c, float shade)
{
    ut__cvert ca, cb, out[2];
    ut__rvert r0, r1;
    ut__rline *l;
    ut_status st;
    float f;
    set_pos(&ca, clip_of(pr, a));
    set_pos(&cb, clip_of(pr, b));
    ca.attr[0] = ut__line_cue(pr, a);
    cb.attr[0] = ut__line_cue(pr, b);
    if (!ut__clip_line(&ca, &cb, 1, out))
        return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&pr->lines, &pr->cap_lines, pr->n_lines + 1,
                       sizeof *pr->lines)) != UT_OK)
        return st;
    l = &pr->lines[pr->n_lines++];
    to_raster(pr, &out[0], NULL, &r0, 1);
    to_raster(pr, &out[1], NULL, &r1, 1);
    l->x[0] = r0.x; l->y[0] = r0.y; l->z[0] = r0.z;
    l->x[1] = r1.x; l->y[1] = r1.y; l->z[1] = r1.z;
    f = 0.5f * (r0.a[0] + r1.a[0]) * shade;
    l->rgba[0] = c.x * f;
    l->rgba[1] = c.y * f;
    l->rgba[2] = c.z * f;
    l->rgba[3] = 1;
    return UT_OK;
}

/* The three edges of a world triangle as lines, each world edge once. */
ut_status ut__emit_edges(prep *pr, const ut_vec3d w[3], ut_vec3f c)
{
    int k;
    for (k = 0; k < 3; k++) {
        ut_vec3d a = w[k], b = w[(k + 1) % 3];
        edge_key key;
        bool fresh;
        ut_status st;
        uint32_t ka[3] = { ut__float_key((float)a.x), ut__float_key((float)a.y),
                           ut__float_key((float)a.z) };
        uint32_t kb[3] = { ut__float_key((float)b.x), ut__float_key((float)b.y),
                           ut__float_key((float)b.z) };
        bool swap = memcmp(ka, kb, sizeof ka) > 0;
        memcpy(key.b, swap ? kb : ka, sizeof ka);
        memcpy(key.b + 3, swap ? ka : kb, sizeof ka);
        if ((st = edge_insert(pr->ctx, &pr->edges, &key, &fresh)) != UT_OK)
            return st;
        if (fresh && (st = ut__emit_line(pr, a, b, c, 1.0f)) != UT_OK)
            return st;
    }
    return UT_OK;
}

/* A curve object as lines in the object's colour: its polyline within the tolerance (--tol,
 * else a tenth of a pixel), and its control polygon at half intensity when asked; wire and
 * hidden only. */
ut_status ut__emit_curve(prep *pr, const ut__object *o)
{
    ut_material m = o->material >= 0 ? pr->sc->materials[o->material] : ut_material_default();
    double tol =
        pr->o.tess.tol > 0 ? pr->o.tess.tol : ut__tess_screen_tol(o, &pr->cam, pr->o.height);
    ut_vec3d *pts = NULL;
    size_t n = 0, i;
    int pass;
    ut_vec3f half = { 0.5f * m.color.x, 0.5f * m.color.y, 0.5f * m.color.z };
    ut_status st = ut__curve_polyline(pr->ctx, &o->curve, tol, &pts, &n);
    for (pass = 0; pass < 2 && st == UT_OK; pass++) {
        const ut_vec3d *q = pass ? o->curve.ctrl : pts;
        size_t nq = pass ? (o->curve.control ? o->curve.n_ctrl : 0) : n;
        for (i = 0; i + 1 < nq && st == UT_OK; i++)
            st = pr->f->appel
                     ? ut__appel_add_line(pr, ut__m4_point(&o->xf, q[i]),
                                          ut__m4_point(&o->xf, q[i + 1]),
                                          pass ? half : m.color)
                     : ut__emit_line(pr, ut__m4_point(&o->xf, q[i]),
                                     ut__m4_point(&o->xf, q[i + 1]), m.color,
                                     pass ? 0.5f : 1.0f);
    }
    ut__free(pr->ctx, pts);
    return st;
}
