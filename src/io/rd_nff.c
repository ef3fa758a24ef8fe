/* src/io/rd_nff.c: Eric Haines' Neutral File Format, as the Standard Procedural Databases
 * write it (docs/formats.md, ".nff"): v (viewpoint block), b, l, f, c, s, p, pp and '#'.
 * Like the SPD's own reader (fscanf), numbers may run across lines; every entity starts
 * with its keyword.  Spheres and cones stay analytic objects; consecutive polygons of one
 * material become one mesh (SPD scenes hold thousands), ear-clipped, pp normals kept.
 * Camera mapping (DESIGN "Coordinates"): see the comment at set_camera below. */
#include "io.h"
#include <limits.h>
#include <math.h>
#include <string.h>

typedef struct nff_reader {
    ut__lex          *lx;
    ut__read_state   *rs;
    ut__mesh_builder  mb;
    int               mb_material;     /* material of the polygons now in mb */
    int               material;        /* current: the including file's until the first 'f' */
    uint32_t         *pv, *pn;         /* the current polygon's corners */
    size_t            cap_pv, cap_pn;
    size_t            n_prims;
    const char       *mb_start;        /* where the polygons now in mb start */
    bool              reserved;        /* a builder's arrays were reserved (once a file) */
    bool              has_view, has_yon;
    ut_camera         cam;
} nff_reader;


/* Numbers are kept to float range, so meshes and bounds stay finite. */
static ut_status num(nff_reader *r, double *out, const char *what)
{
    ut_status st = ut__lex_double(r->lx, true, out, what);
    if (st == UT_OK && fabs(*out) > 3.0e38)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected %s, found %g (beyond float range)",
                            what, *out);
    return st;
}

/* Three numbers, named "x of <what>" and so on in messages. */
static ut_status vec3(nff_reader *r, ut_vec3d *v, const char *what)
{
    double *c[3];
    char name[112];
    ut_status st;
    int i;
    c[0] = &v->x; c[1] = &v->y; c[2] = &v->z;
    for (i = 0; i < 3; i++) {
        snprintf(name, sizeof name, "%c of %s", "xyz"[i], what);
        if ((st = num(r, c[i], name)) != UT_OK)
            return st;
    }
    return UT_OK;
}


/* A colour: 3 numbers >= 0 (values above 1 are allowed: renderers clamp at the end). */
static ut_status colour(nff_reader *r, bool cross_lines, ut_vec3f *c, const char *what)
{
    static const char *const part[3] = { "red", "green", "blue" };
    double v[3];
    char name[80];
    ut_status st;
    int i;
    for (i = 0; i < 3; i++) {
        snprintf(name, sizeof name, "%s of %s", part[i], what);
        if ((st = ut__lex_double(r->lx, cross_lines, &v[i], name)) != UT_OK)
            return st;
        if (v[i] > 3.0e38)
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected %s, found %g (beyond float "
                                "range)", name, v[i]);
        if (v[i] < 0)
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected %s >= 0, found %g", name, v[i]);
    }
    c->x = (float)v[0];
    c->y = (float)v[1];
    c->z = (float)v[2];
    return UT_OK;
}

static ut_status keyword(nff_reader *r, const char *want)
{
    char w[16], q[24];
    ut_status st;
    snprintf(q, sizeof q, "'%s'", want);
    if ((st = ut__lex_word(r->lx, true, w, sizeof w, q)) != UT_OK)
        return st;
    if (strcmp(w, want) != 0) {
        ut__printable(w);
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected '%s' in the viewpoint block, found "
                            "'%s'", want, w);
    }
    return UT_OK;
}

static bool next_is(nff_reader *r, const char *want)
{
    char w[16];
    return ut__lex_peek(r->lx, true, w, sizeof w) && strcmp(w, want) == 0;
}

/* v / from x y z / at x y z / up x y z / angle a / [hither h] / [yon y] / [resolution w h].
 * hither and resolution are optional as in the SPD reader (NFF before 2.7 had no hither);
 * yon is the Graphics Gems V extension and optional too. */
static ut_status ent_view(nff_reader *r)
{
    ut__lex *lx = r->lx;
    ut_camera *c = &r->cam;
    ut_mat4d m;
    ut_status st;
    double d;
    memset(c, 0, sizeof *c);
    c->projection = UT_PROJECTION_PERSPECTIVE;
    r->has_yon = false;
    if ((st = keyword(r, "from")) != UT_OK || (st = vec3(r, &c->from, "'from'")) ||
        (st = keyword(r, "at")) != UT_OK || (st = vec3(r, &c->at, "'at'")) ||
        (st = keyword(r, "up")) != UT_OK || (st = vec3(r, &c->up, "'up'")))
        return st;
    if (!ut_m4d_look_at(c->from, c->at, c->up, &m))
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected 'at' apart from 'from' and 'up' not "
                            "parallel to the view direction, found from %g %g %g, at %g %g %g, "
                            "up %g %g %g", c->from.x, c->from.y, c->from.z, c->at.x, c->at.y,
                            c->at.z, c->up.x, c->up.y, c->up.z);
    if ((st = keyword(r, "angle")) != UT_OK || (st = num(r, &c->fov_deg, "the view angle")))
        return st;
    if (!(c->fov_deg > 0 && c->fov_deg < 180))
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a view angle in (0, 180) degrees, found "
                            "%g", c->fov_deg);
    d = ut_v3d_length(ut_v3d_sub(c->at, c->from));
    c->hither = 1e-3 * d;                   /* default when the block has none */
    if (next_is(r, "hither")) {
        keyword(r, "hither");
        double h;
        if ((st = num(r, &h, "the hither distance")) != UT_OK)
            return st;
        if (h < 0)
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected a hither distance >= 0, found %g", h);
        if (h > 0)                          /* 0 (lattice writes it): keep the default */
            c->hither = h;
    }
    if (next_is(r, "yon")) {
        keyword(r, "yon");
        if ((st = num(r, &c->yon, "the yon distance")) != UT_OK)
            return st;
        if (!(c->yon > c->hither))
            return ut__lex_fail(lx, UT_ERR_RANGE, "expected a yon distance > hither (%g), found "
                                "%g", c->hither, c->yon);
        r->has_yon = true;
    }
    if (next_is(r, "resolution")) {
        long w, h;
        keyword(r, "resolution");
        if ((st = ut__lex_long(lx, true, 1, 65536, &w, "the x resolution")) != UT_OK ||
            (st = ut__lex_long(lx, true, 1, 65536, &h, "the y resolution")) != UT_OK)
            return st;
        ut_scene_set_size(r->rs->sc, (int)w, (int)h);
    }
    if (!(c->hither > 0))                   /* |at - from| so small that 1e-3 of it is 0 */
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a hither distance, or 'at' farther "
                            "from 'from', found hither 0");
    r->has_view = true;                     /* a later block replaces this one */
    return UT_OK;
}

/* l x y z [r g b]: a point light; the colour, when given, is on the same line, and a light
 * without one is white (NFF 2.7). */
static ut_status ent_light(nff_reader *r)
{
    ut_light l;
    ut_status st;
    char w[48];
    double d;
    memset(&l, 0, sizeof l);
    l.kind = UT_LIGHT_KIND_POINT;
    l.color.x = l.color.y = l.color.z = 1.0f;
    if ((st = vec3(r, &l.position, "the light position")) != UT_OK)
        return st;
    if (ut__lex_peek(r->lx, false, w, sizeof w) && ut__parse_double(w, &d) &&
        (st = colour(r, false, &l.color, "the light colour")) != UT_OK)
        return st;
    return ut_scene_add_light(r->rs->sc, &l);
}

static ut_status flush_mesh(nff_reader *r)
{
    ut__object o;
    ut_status st;
    if (r->mb.n_tris == 0)
        return UT_OK;
    memset(&o, 0, sizeof o);
    o.kind = UT__OBJ_MESH;
    o.material = r->mb_material;
    o.xf = r->rs->xf;
    if ((st = ut__mb_finish(&r->mb, &o.mesh)) != UT_OK)
        return st;
    if ((st = ut__scene_push(r->rs->sc, &o)) != UT_OK)
        ut_mesh_free(o.mesh);
    return st;
}

/* f r g b Kd Ks Shine T ior: becomes the material of everything after it.  NFF has no
 * ambient term: ka is the default's (0.1, as the SPD reader also assumes).  SPD writes
 * ior 0 for opaque materials, which is read as 1. */
static ut_status ent_fill(nff_reader *r)
{
    static const char *const name[5] = { "Kd", "Ks", "Shine", "T", "index of refraction" };
    ut_material m = ut_material_default();
    double v[5];
    ut_status st;
    int i;
    if ((st = colour(r, true, &m.color, "the fill colour")) != UT_OK)
        return st;
    for (i = 0; i < 5; i++) {
        char what[48];
        snprintf(what, sizeof what, "%s after the fill colour", name[i]);
        if ((st = num(r, &v[i], what)) != UT_OK)
            return st;
        if (v[i] < 0)
            return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected %s >= 0, found %g", name[i], v[i]);
    }
    m.kd = (float)v[0];
    m.ks = (float)v[1];
    m.shine = (float)v[2];
    m.transmit = (float)v[3];
    m.ior = v[4] == 0 ? 1.0f : (float)v[4];
    if ((st = flush_mesh(r)) != UT_OK)
        return st;
    return ut_scene_add_material(r->rs->sc, &m, &r->material);
}

static void object_init(nff_reader *r, ut__object *o, ut__obj_kind kind)
{
    memset(o, 0, sizeof *o);
    o->kind = kind;
    o->material = r->material;
    o->xf = r->rs->xf;
}

/* s x y z radius: a negative radius means "only the inside is visible" (NFF); utah keeps
 * the sphere (|radius|) and drops that flag. */
static ut_status ent_sphere(nff_reader *r)
{
    ut__object o;
    ut_status st;
    object_init(r, &o, UT__OBJ_SPHERE);
    if ((st = vec3(r, &o.centre, "the sphere centre")) != UT_OK ||
        (st = num(r, &o.radius, "the sphere radius")) != UT_OK)
        return st;
    o.radius = fabs(o.radius);
    r->n_prims++;
    return ut__scene_push(r->rs->sc, &o);
}

/* c base.xyz base_radius apex.xyz apex_radius (one line or two): an open cone or cylinder.
 * Both radii negative: inside visible (flag dropped, as for spheres). */
static ut_status ent_cone(nff_reader *r)
{
    ut__object o;
    ut_status st;
    object_init(r, &o, UT__OBJ_CONE);
    if ((st = vec3(r, &o.base, "the cone base centre")) != UT_OK ||
        (st = num(r, &o.base_radius, "the cone base radius")) != UT_OK ||
        (st = vec3(r, &o.apex, "the cone apex centre")) != UT_OK ||
        (st = num(r, &o.apex_radius, "the cone apex radius")) != UT_OK)
        return st;
    if (o.base_radius < 0 && o.apex_radius <= 0) {
        o.base_radius = -o.base_radius;
        o.apex_radius = -o.apex_radius;
    }
    if (o.base_radius < 0 || o.apex_radius < 0)
        return ut__lex_fail(r->lx, UT_ERR_RANGE, "expected cone radii both >= 0 or both < 0, "
                            "found %g and %g", o.base_radius, o.apex_radius);
    if (o.base.x == o.apex.x && o.base.y == o.apex.y && o.base.z == o.apex.z)
        return ut__lex_fail(r->lx, UT_ERR_PARSE, "expected the cone apex apart from its base, "
                            "found both at %g %g %g", o.base.x, o.base.y, o.base.z);
    r->n_prims++;
    return ut__scene_push(r->rs->sc, &o);
}

/* The common polygon, "p 3" and three lines of three numbers, read in one pass and written
 * in place where the builder has room and none of its triangles has normals: the same values
 * as the general path below; false leaves the lexer as it was, for that path. */
static bool fast_triangle(nff_reader *r)
{
    ut__lex *lx = r->lx, save = *lx;
    ut__mesh_builder *mb = &r->mb;
    double v[3][3];
    size_t i = mb->n_positions, t = mb->n_tris;
    int k;
    if (mb->has_nrm_idx || mb->has_uv_idx || mb->has_colors || !ut__mb_room(mb, 3, 0, 1))
        return false;
    for (k = 0; k < 3; k++)
        if (!ut__lex_try_numbers(lx, true, v[k], 3)) {
            *lx = save;
            return false;
        }
    for (k = 0; k < 3; k++) {
        ut_vec3d *p = &mb->positions[i + (size_t)k];
        p->x = v[k][0]; p->y = v[k][1]; p->z = v[k][2];
        mb->pos_idx[3 * t + (size_t)k] = (uint32_t)(i + (size_t)k);
    }
    mb->n_positions = i + 3;
    mb->n_tris = t + 1;
    return true;
}

/* Once a file, when a mesh reaches 16 triangles: its arrays reserved for as many more as the
 * bytes left hold at the rate of those 16. */
static ut_status reserve(nff_reader *r)
{
    ut__mesh_builder *mb = &r->mb;
    size_t e;
    if (r->reserved || mb->n_tris != 16)
        return UT_OK;
    r->reserved = true;
    e = ut__estimate_left(16, (size_t)(r->lx->p - r->mb_start), ut__lex_left(r->lx));
    return ut__mb_reserve(mb, e / 16 * (mb->n_positions + 1), e / 16 * (mb->n_normals + 1), e,
                          false);
}

/* p n / n lines x y z, or pp n / n lines x y z nx ny nz. */
static ut_status ent_poly(nff_reader *r, bool patch)
{
    ut__lex *lx = r->lx;
    ut__mesh_builder *mb = &r->mb;
    const char *kw = patch ? "pp" : "p";
    ut_status st;
    const char *count = patch ? "a vertex count after 'pp'" : "a vertex count after 'p'";
    long n;
    size_t i, k;
    char what[112];
    if (lx->end - lx->p > 2 && (lx->p[0] == ' ' || lx->p[0] == '\t') && lx->p[1] == '3' &&
        lx->p[2] == '\n') {
        lx->p += 2;                       /* the common count, in place */
        n = 3;
    } else if ((st = ut__lex_count(lx, &n, count)) != UT_OK) {
        return st;
    }
    if (n < 3)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a vertex count >= 3 after '%s', found %ld",
                            kw, n);
    /* each vertex needs 3 (or 6) numbers: a byte and a separator at least for each */
    if ((unsigned long)n > UT__MAX_ELEMENTS || (unsigned long)n > ut__lex_left(lx) / 2)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s the file can hold, found %ld (%lu "
                            "bytes left)", count, n,
                            (unsigned long)ut__lex_left(lx));
    k = (size_t)n;
    if (mb->n_tris > 0 && r->mb_material != r->material && (st = flush_mesh(r)) != UT_OK)
        return st;
    r->mb_material = r->material;
    if (mb->n_tris == 0)
        r->mb_start = lx->p;
    if ((st = reserve(r)) != UT_OK)
        return st;
    if (k == 3 && !patch && fast_triangle(r)) {
        r->n_prims++;
        return UT_OK;
    }
    if ((st = ut__grow(lx->ctx, (void **)&r->pv, &r->cap_pv, k, sizeof *r->pv)) != UT_OK ||
        (patch && (st = ut__grow(lx->ctx, (void **)&r->pn, &r->cap_pn, k, sizeof *r->pn))))
        return st;
    for (i = 0; i < k; i++) {
        ut_vec3d p, nn;
        double fast[3];
        if (ut__lex_try_numbers(lx, true, fast, 3)) {       /* no message unless needed */
            p = ut_v3d(fast[0], fast[1], fast[2]);
        } else {
            snprintf(what, sizeof what, "vertex %lu of %lu after '%s'",
                     (unsigned long)i + 1, (unsigned long)k, kw);
            if ((st = vec3(r, &p, what)) != UT_OK)
                return st;
        }
        r->pv[i] = (uint32_t)mb->n_positions;
        if ((st = ut__mb_position_d(mb, p)) != UT_OK)
            return st;
        if (patch && ut__lex_try_numbers(lx, true, fast, 3)) {
            nn = ut_v3d(fast[0], fast[1], fast[2]);
            r->pn[i] = (uint32_t)mb->n_normals;
            if ((st = ut__mb_normal(mb, ut_v3f_from_d(nn))) != UT_OK)
                return st;
        } else if (patch) {
            snprintf(what, sizeof what, "the normal of vertex %lu after 'pp'",
                     (unsigned long)i + 1);
            if ((st = vec3(r, &nn, what)) != UT_OK)
                return st;
            r->pn[i] = (uint32_t)mb->n_normals;
            if ((st = ut__mb_normal(mb, ut_v3f_from_d(nn))) != UT_OK)
                return st;
        }
    }
    r->n_prims++;
    return ut__mb_polygon(mb, k, r->pv, patch ? r->pn : NULL, NULL, NULL, NULL);
}

/* The NFF viewpoint onto utah's camera:
 *  - angle: NFF defines it "from the center of top pixel row to bottom pixel row and left
 *    column to right column".  The SPD timing protocol shoots its eye rays through the
 *    513 x 513 pixel corners of a 512 x 512 image, so those "rows" are the image's edges and
 *    the angle is the full edge-to-edge field of view: fov_deg = angle, applied vertically
 *    (SPD images are square; for other resolutions the vertical angle is kept).
 *  - hither: the near plane as given; when absent or 0 (SPD's lattice writes 0, meaning no
 *    near clipping) utah uses 1e-3 |at - from|, since a perspective depth needs hither > 0.
 *  - yon: NFF puts it at infinity.  Unless the block gives one, utah uses twice the distance
 *    from the eye to the farthest corner of the scene's bounding box when the file ends (so
 *    nothing in it is clipped and depth precision stays useful), and at least 100 x hither.
 *  - resolution: the scene's image size.
 * The camera, like the lights, is in world space: the including file's transform applies to
 * objects only. */
static ut_status set_camera(nff_reader *r)
{
    ut_scene *sc = r->rs->sc;
    ut_camera c = r->cam;
    if (!r->has_yon) {
        double far2 = 0;
        size_t i;
        for (i = 0; i < sc->n_objects; i++) {
            ut_vec3d lo, hi;
            int j;
            if (!ut__object_bounds(&sc->objects[i], &lo, &hi))
                continue;
            for (j = 0; j < 8; j++) {
                ut_vec3d q = ut_v3d(j & 1 ? hi.x : lo.x, j & 2 ? hi.y : lo.y, j & 4 ? hi.z : lo.z);
                ut_vec3d e = ut_v3d_sub(q, c.from);
                double d2 = ut_v3d_dot(e, e);
                if (d2 > far2)
                    far2 = d2;
            }
        }
        c.yon = 2 * sqrt(far2);
        if (!(c.yon >= 100 * c.hither))
            c.yon = 100 * c.hither;
    }
    return ut_scene_set_camera(sc, &c);
}

static ut_status read_all(nff_reader *r)
{
    ut__lex *lx = r->lx;
    ut_status st;
    char first[16];
    ut__lex_skip(lx, true);
    if (ut__lex_peek(lx, true, first, sizeof first) && ut__word_is(first, "nff"))
        return ut__lex_fail(lx, UT_ERR_UNSUPPORTED, "expected Eric Haines' NFF (the SPD format: "
                            "v, b, l, f, c, s, p, pp), found the header 'nff' of Sense8's "
                            "WorldToolKit NFF, a different format that utah does not read "
                            "(convert it to .obj, e.g. with assimp)");
    while (!ut__lex_eof(lx)) {
        char kw[16];
        if (lx->end - lx->p > 2 && lx->p[0] == 'p' && (lx->p[1] == ' ' || lx->p[1] == '\t')) {
            lx->p++;                      /* the common entity's keyword, in place */
            if ((st = ent_poly(r, false)) != UT_OK)
                return st;
            continue;
        }
        if ((st = ut__lex_word(lx, true, kw, sizeof kw, "an NFF entity")) != UT_OK)
            return st;
        if (!strcmp(kw, "v"))
            st = ent_view(r);
        else if (!strcmp(kw, "b")) {
            ut_vec3f c;
            if ((st = colour(r, true, &c, "the background colour")) == UT_OK)
                ut_scene_set_background(r->rs->sc, c);
        } else if (!strcmp(kw, "l"))
            st = ent_light(r);
        else if (!strcmp(kw, "f"))
            st = ent_fill(r);
        else if (!strcmp(kw, "c"))
            st = ent_cone(r);
        else if (!strcmp(kw, "s"))
            st = ent_sphere(r);
        else if (!strcmp(kw, "p"))
            st = ent_poly(r, false);
        else if (!strcmp(kw, "pp"))
            st = ent_poly(r, true);
        else {
            ut__printable(kw);
            st = ut__lex_fail(lx, UT_ERR_PARSE, "expected an NFF entity (v, b, l, f, c, s, p, "
                              "pp), found '%s'", kw);
        }
        if (st != UT_OK)
            return st;
    }
    if ((st = flush_mesh(r)) != UT_OK)
        return st;
    if (r->n_prims == 0)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a primitive (c, s, p or pp), found end "
                            "of file");
    return r->has_view ? set_camera(r) : UT_OK;
}

/* The SPD README's light scaling, the NFF default (NFF gives no intensities): each of the
 * file's n lights, and the scene's ambient Ia, at sqrt(n) / (2 n), so that n lights sum to
 * sqrt(n) / 2 and a plain render does not saturate. */
static void scale_lights(ut_scene *sc, size_t first)
{
    size_t i, n = sc->n_lights - first;
    double f;
    if (n == 0)
        return;
    f = sqrt((double)n) / (2.0 * (double)n);
    for (i = first; i < sc->n_lights; i++) {
        sc->lights[i].color.x *= (float)f;
        sc->lights[i].color.y *= (float)f;
        sc->lights[i].color.z *= (float)f;
    }
    sc->ambient = f;
}

ut_status ut__read_nff(ut__lex *lx, ut__read_state *rs)
{
    nff_reader r;
    ut_status st;
    size_t first_light = rs->sc->n_lights;
    memset(&r, 0, sizeof r);
    r.lx = lx;
    r.rs = rs;
    r.material = r.mb_material = rs->material;
    ut__mb_init(&r.mb, lx->ctx);
    st = read_all(&r);
    if (st == UT_OK)
        scale_lights(rs->sc, first_light);
    ut__mb_free(&r.mb);
    ut__free(lx->ctx, r.pv);
    ut__free(lx->ctx, r.pn);
    return st;
}
