/* src/scene/normals.c: vertex normals for the corners of a mesh that have none (docs/formats.md,
 * "Vertex normals").  A corner's normal is the angle-weighted sum (Thuermer and Wuethrich) of
 * the unit normals of the faces around its vertex whose normals lie within the crease angle
 * of its own face's: edges sharper than the crease stay sharp.  Vertices are welded by exact
 * position first, so meshes that repeat a position per face (STL, OBJ with uv seams) smooth
 * across the repeat.  Given normals are kept; a zero-length given normal counts as missing
 * (repaired).  A corner whose only face within the crease is its own takes its face normal;
 * a triangle whose three corners all do so keeps no normals (the renderers use its face
 * normal, exactly as before).  Degenerate (zero-area) faces contribute nothing. */
#include "scene_impl.h"
#include "../core/clc.h"
#include <math.h>
#include <string.h>

/* A vertex shared by more corners than this is smoothed in linear time when every face
 * around it is within half the crease of their mean (then every pair is within the crease),
 * else its corners take their face normals: the exact pairwise test is quadratic. */
#define CROWDED 2048
/* Faces whose normals differ by the crease angle itself are smoothed together (cosines
 * compared with this slack, so a cube at crease 90 is smooth, as the angle says). */
#define COS_SLACK 1e-9

typedef struct smooth {
    ut_context *ctx;
    ut_mesh    *m;
    size_t      n_given;       /* normals [0, n_given) are given, the rest generated */
    double      cos_crease;
    ut_vec3d   *fn;            /* unit face normals; zero for degenerate faces */
    unsigned char *valid;      /* per face: not degenerate */
    float      *angle;         /* corner angles (radians) */
    uint32_t   *weld;          /* position -> its welded representative */
    size_t     *first;         /* CSR of corners by welded vertex: first[v] .. first[v+1] */
    uint32_t   *corners;
    bool       *need;          /* per corner: no usable given normal */
    ut_vec3f   *gen;           /* per corner: the generated normal (stored in float) */
    bool       *lone;          /* per corner: no face but its own within the crease */
    ut_vec3f   *normals;       /* the new normal array */
    size_t      n_normals, cap_normals;
    uint32_t   *nidx;          /* the new per-corner normal indices */
    size_t      repaired, crowded;
    bool        plain;         /* every vertex by smooth_plain (the tests' reference) */
} smooth;

static uint32_t float_bits(float f)
{
    uint32_t u;
    if (f == 0)
        f = 0;              /* -0 and +0 weld */
    memcpy(&u, &f, sizeof u);
    return u;
}

/* A weld table entry: a position's bits (-0 as +0) and its index, so a probe compares the
 * entry without reading the position array (finite floats: equal bits, equal values). */
typedef struct weld_key { uint32_t x, y, z, i; } weld_key;

static weld_key key_of(ut_vec3f p, size_t i)
{
    weld_key k;
    k.x = float_bits(p.x);
    k.y = float_bits(p.y);
    k.z = float_bits(p.z);
    k.i = (uint32_t)i;
    return k;
}

static size_t hash_key(weld_key k, size_t mask)
{
    uint64_t h = k.x * 0x9e3779b97f4a7c15ull;
    h ^= k.y * 0xc2b2ae3d27d4eb4full + (h >> 29);
    h ^= k.z * 0x165667b19e3779f9ull + (h >> 31);
    return (size_t)(h ^ (h >> 33)) & mask;
}

/* weld[i]: the first position equal to position i (open addressing over a power of two). */
static ut_status weld_positions(smooth *s)
{
    const ut_mesh *m = s->m;
    size_t cap = 16, mask, i;
    weld_key *table;
    while (cap < 2 * m->n_positions)
        cap *= 2;
    mask = cap - 1;
    if (!(table = ut__alloc_array(s->ctx, cap, sizeof *table)))
        return ut__nomem(s->ctx, "the vertex weld table");
    memset(table, 0xff, cap * sizeof *table);
    for (i = 0; i < m->n_positions; i++) {
        weld_key k = key_of(m->positions[i], i);
        size_t h = hash_key(k, mask);
        while (table[h].i != UT_NO_INDEX &&
               (table[h].x != k.x || table[h].y != k.y || table[h].z != k.z))
            h = (h + 1) & mask;
        if (table[h].i == UT_NO_INDEX)
            table[h] = k;
        s->weld[i] = table[h].i;
    }
    ut__free(s->ctx, table);
    return UT_OK;
}

static ut_vec3d v3d(ut_vec3f f) { return ut__v3(f.x, f.y, f.z); }

/* ut_v3f_from_d inline (the per-corner loops). */
static ut_vec3f v3f(ut_vec3d d)
{
    ut_vec3f v;
    v.x = (float)d.x;
    v.y = (float)d.y;
    v.z = (float)d.z;
    return v;
}

/* Face normals and corner angles, in double. */
static void faces(smooth *s)
{
    const ut_mesh *m = s->m;
    size_t t;
    int k;
    for (t = 0; t < m->n_tris; t++) {
        ut_vec3d p[3], n;
        double len;
        for (k = 0; k < 3; k++)
            p[k] = v3d(m->positions[m->pos_idx[3 * t + k]]);
        n = ut__v3_cross(ut__v3_sub(p[1], p[0]), ut__v3_sub(p[2], p[0]));
        len = ut__v3_length(n);
        s->valid[t] = len > 0 && isfinite(len);
        s->fn[t] = s->valid[t] ? ut__v3_scale(n, 1 / len) : ut__v3(0, 0, 0);
        for (k = 0; k < 3; k++) {
            ut_vec3d a = ut__v3_sub(p[(k + 1) % 3], p[k]), b = ut__v3_sub(p[(k + 2) % 3], p[k]);
            double c = ut__v3_length(ut__v3_cross(a, b)), d = ut__v3_dot(a, b);
            s->angle[3 * t + k] = (float)(c > 0 || d != 0 ? atan2(c, d) : 0);
        }
    }
}

static bool valid_face(const smooth *s, size_t t)
{
    return s->valid[t] != 0;
}

/* Corners by welded vertex (counting sort). */
static void corner_lists(smooth *s)
{
    const ut_mesh *m = s->m;
    size_t i, n = 3 * m->n_tris;
    for (i = 0; i <= m->n_positions; i++)
        s->first[i] = 0;
    for (i = 0; i < n; i++)
        s->first[s->weld[m->pos_idx[i]] + 1]++;
    for (i = 0; i < m->n_positions; i++)
        s->first[i + 1] += s->first[i];
    for (i = 0; i < n; i++)
        s->corners[s->first[s->weld[m->pos_idx[i]]]++] = (uint32_t)i;
    for (i = m->n_positions; i > 0; i--)        /* first[] was advanced to the ends */
        s->first[i] = s->first[i - 1];
    s->first[0] = 0;
}

/* A vertex shared by more corners than CROWDED (the linear-time mean test). */
static void smooth_crowded(smooth *s, const uint32_t *cs, size_t k)
{
    size_t i, j;
    ut_vec3d mean = ut__v3(0, 0, 0);
    double cos_half = cos(acos(s->cos_crease < -1 ? -1 : s->cos_crease) / 2) - COS_SLACK;
    bool tight = true;
    for (j = 0; j < k; j++)
        mean = ut__v3_add(mean, ut__v3_scale(s->fn[cs[j] / 3], s->angle[cs[j]]));
    if (ut__v3_length(mean) > 0) {
        mean = ut__v3_normalize(mean);
        for (j = 0; j < k && tight; j++)
            tight = !valid_face(s, cs[j] / 3) || ut__v3_dot(mean, s->fn[cs[j] / 3]) >= cos_half;
    } else {
        tight = false;
    }
    for (i = 0; i < k; i++) {
        s->gen[cs[i]] = v3f(tight ? mean : s->fn[cs[i] / 3]);
        s->lone[cs[i]] = !tight;
    }
    s->crowded += !tight;
}

/* The generated normals of the corners around one welded vertex, pair by pair: the plain
 * form, which the grouped form below reproduces bit for bit. */
static void smooth_plain(smooth *s, const uint32_t *cs, size_t k)
{
    size_t i, j;
    for (i = 0; i < k; i++) {
        size_t c = cs[i], t = c / 3, others = 0;
        ut_vec3d sum = ut__v3(0, 0, 0);
        if (!s->need[c] || !valid_face(s, t))
            continue;
        for (j = 0; j < k; j++) {
            size_t u = cs[j] / 3;
            if (!valid_face(s, u) || ut__v3_dot(s->fn[t], s->fn[u]) < s->cos_crease)
                continue;
            sum = ut__v3_add(sum, ut__v3_scale(s->fn[u], s->angle[cs[j]]));
            others += u != t;
        }
        s->lone[c] = others == 0 || !(ut__v3_length(sum) > 0);
        s->gen[c] = v3f(s->lone[c] ? s->fn[t] : ut__v3_normalize(sum));
    }
}

/* The grouped form for at most GROUP corners: the faces gathered once, each pair's crease
 * test done once (the dot product is symmetric), the scaled face normals formed once, and
 * the normal of a corner whose set of faces within the crease equals the previous corner's
 * reused.  Every corner's sum adds the same terms in the same order as smooth_plain. */
#define GROUP 64
static void smooth_grouped(smooth *s, const uint32_t *cs, size_t k)
{
    ut_vec3d fn[GROUP], w[GROUP], sum = ut__v3(0, 0, 0);
    uint64_t within[GROUP], valid = 0, last = 0;
    size_t i, j, others = 0;
    for (j = 0; j < k; j++) {
        size_t u = cs[j] / 3;
        within[j] = 0;
        fn[j] = s->fn[u];
        if (valid_face(s, u)) {
            valid |= (uint64_t)1 << j;
            w[j] = ut__v3_scale(fn[j], s->angle[cs[j]]);
        }
    }
    for (i = 0; i < k; i++)
        for (j = i; j < k && (valid >> i & 1); j++)
            if ((valid >> j & 1) && ut__v3_dot(fn[i], fn[j]) >= s->cos_crease) {
                within[i] |= (uint64_t)1 << j;
                within[j] |= (uint64_t)1 << i;
            }
    for (i = 0; i < k; i++) {
        size_t c = cs[i], t = c / 3;
        if (!s->need[c] || !(valid >> i & 1))
            continue;
        if (within[i] != last || !last) {
            last = within[i];
            sum = ut__v3(0, 0, 0);
            for (j = 0; j < k; j++)
                if (last >> j & 1)
                    sum = ut__v3_add(sum, w[j]);
        }
        for (others = 0, j = 0; j < k; j++)
            others += (last >> j & 1) && cs[j] / 3 != t;
        s->lone[c] = others == 0 || !(ut__v3_length(sum) > 0);
        s->gen[c] = v3f(s->lone[c] ? fn[i] : ut__v3_normalize(sum));
    }
}

static void smooth_vertex(smooth *s, const uint32_t *cs, size_t k)
{
    if (k > CROWDED)
        smooth_crowded(s, cs, k);
    else if (k <= GROUP && !s->plain)
        smooth_grouped(s, cs, k);
    else
        smooth_plain(s, cs, k);
}

static ut_status add_normal(smooth *s, ut_vec3f n, uint32_t *out)
{
    ut_status st;
    if (s->n_normals >= (size_t)UT_NO_INDEX - 1)
        return ut__fail(s->ctx, UT_ERR_RANGE, "mesh: more than 2^32-2 normals");
    st = ut__grow(s->ctx, (void **)&s->normals, &s->cap_normals, s->n_normals + 1,
                  sizeof *s->normals);
    if (st != UT_OK)
        return st;
    s->normals[s->n_normals] = n;
    *out = (uint32_t)s->n_normals++;
    return UT_OK;
}

/* Does triangle t take normals: it has a needing corner that is not lone, or a given
 * normal (then its needing corners must have one too, the renderers use all three or none). */
static bool takes_normals(const smooth *s, size_t t)
{
    bool any_given = false, any_smooth = false;
    int k;
    for (k = 0; k < 3; k++) {
        size_t c = 3 * t + (size_t)k;
        any_given |= !s->need[c];
        any_smooth |= s->need[c] && !s->lone[c];
    }
    return valid_face(s, t) && (any_given || any_smooth);
}

static bool same_v3f(ut_vec3f a, ut_vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* New normal indices around one welded vertex: given ones kept, generated ones appended,
 * equal ones shared (searched among the last DEDUP corners, which covers every ordinary
 * vertex). */
#define DEDUP 32
static ut_status assign_vertex(smooth *s, const uint32_t *cs, size_t k)
{
    const ut_mesh *m = s->m;
    size_t i, j;
    for (i = 0; i < k; i++) {
        size_t c = cs[i];
        ut_status st;
        if (!s->need[c]) {
            s->nidx[c] = m->nrm_idx[c];
            continue;
        }
        s->nidx[c] = UT_NO_INDEX;
        if (!takes_normals(s, c / 3))
            continue;
        for (j = i; j > 0 && i - j < DEDUP; j--) {
            size_t d = cs[j - 1];
            if (s->need[d] && s->nidx[d] != UT_NO_INDEX && same_v3f(s->gen[d], s->gen[c])) {
                s->nidx[c] = s->nidx[d];
                break;
            }
        }
        if (s->nidx[c] == UT_NO_INDEX && (st = add_normal(s, s->gen[c], &s->nidx[c])) != UT_OK)
            return st;
    }
    return UT_OK;
}

/* Whether corner c needs a normal (none given, out of range, or a zero one: repaired). */
static bool corner_needs(const smooth *s, size_t c, bool *zero)
{
    const ut_mesh *m = s->m;
    uint32_t ni = m->nrm_idx ? m->nrm_idx[c] : UT_NO_INDEX;
    *zero = ni < s->n_given && m->normals[ni].x == 0 && m->normals[ni].y == 0 &&
            m->normals[ni].z == 0;
    return ni == UT_NO_INDEX || ni >= s->n_given || *zero;
}

/* How many corners need a normal; where any does, which ones, and the given normals copied
 * as the start of the new array (a mesh whose corners all have given normals is left as it
 * is, with nothing allocated). */
static ut_status mark_needs(smooth *s, size_t *n_need)
{
    const ut_mesh *m = s->m;
    size_t c, i, zeros = 0;
    bool zero;
    *n_need = 0;
    for (i = 0; i < s->n_given; i++)
        zeros += m->normals[i].x == 0 && m->normals[i].y == 0 && m->normals[i].z == 0;
    if (m->nrm_idx && !zeros) {                /* no repairs: a corner needs an index */
        for (c = 0; c < 3 * m->n_tris; c++)
            *n_need += m->nrm_idx[c] >= s->n_given;
    } else {
        for (c = 0; c < 3 * m->n_tris; c++) {
            *n_need += corner_needs(s, c, &zero);
            s->repaired += zero;
        }
    }
    if (*n_need == 0)
        return UT_OK;
    if (!(s->need = ut__alloc_array(s->ctx, 3 * m->n_tris, sizeof *s->need)))
        return ut__nomem(s->ctx, "vertex normals");
    for (c = 0; c < 3 * m->n_tris; c++)
        s->need[c] = corner_needs(s, c, &zero);
    if (s->n_given && ut__grow(s->ctx, (void **)&s->normals, &s->cap_normals, s->n_given,
                               sizeof *s->normals) != UT_OK)
        return ut__nomem(s->ctx, "vertex normals");
    for (i = 0; i < s->n_given; i++) {
        uint32_t dummy;
        ut_status st = add_normal(s, m->normals[i], &dummy);
        if (st != UT_OK)
            return st;
    }
    return UT_OK;
}

static void smooth_free(smooth *s)
{
    ut_context *ctx = s->ctx;
    ut__free(ctx, s->fn);
    ut__free(ctx, s->valid);
    ut__free(ctx, s->angle);
    ut__free(ctx, s->weld);
    ut__free(ctx, s->first);
    ut__free(ctx, s->corners);
    ut__free(ctx, s->need);
    ut__free(ctx, s->gen);
    ut__free(ctx, s->lone);
    ut__free(ctx, s->normals);
    ut__free(ctx, s->nidx);
}

static ut_status smooth_run(smooth *s)
{
    ut_mesh *m = s->m;
    size_t n = 3 * m->n_tris, v, n_need;
    ut_status st;
    if ((st = mark_needs(s, &n_need)) != UT_OK)
        return st;
    if (n_need == 0)
        return UT_OK;
    s->fn = ut__alloc_array(s->ctx, m->n_tris, sizeof *s->fn);
    s->valid = ut__alloc_array(s->ctx, m->n_tris, sizeof *s->valid);
    s->angle = ut__alloc_array(s->ctx, n, sizeof *s->angle);
    s->weld = ut__alloc_array(s->ctx, m->n_positions, sizeof *s->weld);
    s->first = ut__alloc_array(s->ctx, m->n_positions + 1, sizeof *s->first);
    s->corners = ut__alloc_array(s->ctx, n, sizeof *s->corners);
    s->gen = ut__calloc(s->ctx, n, sizeof *s->gen);
    s->lone = ut__calloc(s->ctx, n, sizeof *s->lone);
    s->nidx = ut__alloc_array(s->ctx, n, sizeof *s->nidx);
    if (!s->fn || !s->valid || !s->angle || !s->weld || !s->first || !s->corners || !s->gen ||
        !s->lone || !s->nidx)
        return ut__nomem(s->ctx, "vertex normals");
    if ((st = weld_positions(s)) != UT_OK)
        return st;
    faces(s);
    corner_lists(s);
    for (v = 0; v < m->n_positions; v++)
        smooth_vertex(s, s->corners + s->first[v], s->first[v + 1] - s->first[v]);
    for (v = 0; v < m->n_positions; v++)
        if ((st = assign_vertex(s, s->corners + s->first[v], s->first[v + 1] - s->first[v])) !=
            UT_OK)
            return st;
    return UT_OK;
}

static ut_status mesh_smooth(ut_mesh *m, size_t n_given, double crease_deg,
                             ut__smooth_report *rep, bool plain)
{
    smooth s;
    ut_status st;
    size_t c;
    bool any = false;
    memset(&s, 0, sizeof s);
    s.ctx = m->ctx;
    s.m = m;
    s.plain = plain;
    s.n_given = n_given < m->n_normals ? n_given : m->n_normals;
    s.cos_crease = cos(crease_deg * (3.14159265358979323846 / 180)) - COS_SLACK;
    if ((st = smooth_run(&s)) != UT_OK) {
        smooth_free(&s);
        return st;
    }
    if (rep) {
        rep->repaired = s.repaired;
        rep->crowded = s.crowded;
    }
    if (!s.nidx) {                  /* nothing needed a normal: the mesh is unchanged */
        smooth_free(&s);
        return UT_OK;
    }
    for (c = 0; c < 3 * m->n_tris && !any; c++)
        any = s.nidx[c] != UT_NO_INDEX;
    ut__free(m->ctx, m->normals);
    ut__free(m->ctx, m->nrm_idx);
    m->normals = s.normals;
    m->n_normals = s.n_normals;
    m->nrm_idx = any ? s.nidx : NULL;
    if (!any)
        ut__free(m->ctx, s.nidx);
    s.normals = NULL;
    s.nidx = NULL;
    smooth_free(&s);
    return UT_OK;
}

ut_status ut__mesh_smooth(ut_mesh *m, size_t n_given, double crease_deg, ut__smooth_report *rep)
{
    return mesh_smooth(m, n_given, crease_deg, rep, false);
}

ut_status ut__mesh_smooth_plain(ut_mesh *m, size_t n_given, double crease_deg)
{
    return mesh_smooth(m, n_given, crease_deg, NULL, true);
}

void ut__mesh_unsmooth(ut_mesh *m, size_t n_given)
{
    size_t c;
    bool any = false;
    if (n_given >= m->n_normals || !m->nrm_idx)
        return;
    for (c = 0; c < 3 * m->n_tris; c++) {
        if (m->nrm_idx[c] != UT_NO_INDEX && m->nrm_idx[c] >= n_given)
            m->nrm_idx[c] = UT_NO_INDEX;
        any |= m->nrm_idx[c] != UT_NO_INDEX;
    }
    m->n_normals = n_given;
    if (!any) {
        ut__free(m->ctx, m->nrm_idx);
        m->nrm_idx = NULL;
    }
}

ut_status ut_mesh_smooth_normals(const ut_mesh *mesh, double crease_deg, ut_mesh **out)
{
    ut_mesh_desc d;
    ut_status st;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!mesh)
        return UT_ERR_ARG;
    if (!(crease_deg >= 0 && crease_deg <= 180))
        return ut__fail(mesh->ctx, UT_ERR_RANGE, "ut_mesh_smooth_normals: the crease angle must "
                        "be in [0, 180] degrees, found %g", crease_deg);
    ut_mesh_get(mesh, &d);
    if ((st = ut_mesh_create(mesh->ctx, &d, out)) != UT_OK)
        return st;
    if ((st = ut__mesh_smooth(*out, mesh->n_normals, crease_deg, NULL)) != UT_OK) {
        ut_mesh_free(*out);
        *out = NULL;
    }
    return st;
}
