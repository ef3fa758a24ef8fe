/* src/geom/model.c: modelling: surfaces of revolution from a 2D profile, extrusion of a 2D
 * polygon with holes, quadric implicit surfaces polygonised on a grid, and curves as
 * polylines for the wire and hidden-line modes (docs/formats.md, ".utah curve and surface
 * statements"; docs/rendering.md, "Curves and surfaces").  Meshes come out through the mesh
 * builder, positions float, computed in double. */
#include "geom.h"
#include <math.h>
#include <string.h>

#define UT_PI 3.14159265358979323846

/* A triangle wound counter-clockwise about n (swapped when its geometric normal disagrees). */
static ut_status tri_n(ut__mesh_builder *mb, const ut_vec3d p[3], const ut_vec3d n[3])
{
    ut_vec3d g = ut_v3d_cross(ut_v3d_sub(p[1], p[0]), ut_v3d_sub(p[2], p[0]));
    ut_vec3d s = ut_v3d_add(ut_v3d_add(n[0], n[1]), n[2]);
    uint32_t v[3], w[3];
    int k, o[3] = { 0, 1, 2 };
    ut_status st;
    if (ut_v3d_dot(g, s) < 0) {
        o[1] = 2;
        o[2] = 1;
    }
    for (k = 0; k < 3; k++) {
        v[k] = (uint32_t)mb->n_positions;
        w[k] = (uint32_t)mb->n_normals;
        if ((st = ut__mb_position_d(mb, p[o[k]])) != UT_OK ||
            (st = ut__mb_normal(mb, ut_v3f_from_d(ut_v3d_normalize(n[o[k]])))) != UT_OK)
            return st;
    }
    return ut__mb_tri(mb, v, w, NULL, NULL, NULL);
}

ut_status ut__model_revolve(ut_context *ctx, const ut_vec2d *prof, size_t n, int seg, bool smooth,
                            ut_mesh **out)
{
    ut__mesh_builder mb;
    ut_status st = UT_OK;
    size_t i;
    int j;
    *out = NULL;
    if (n < 2 || seg < 3 || seg > 4096)
        return ut__fail(ctx, UT_ERR_RANGE, "revolve: expected >= 2 profile points and "
                        "3..4096 segments, found %lu and %d", (unsigned long)n, seg);
    /* a segment sweeps an area when it has a length and is not on the axis */
    for (i = 0; i + 1 < n; i++)
        if ((prof[i].x != 0 || prof[i + 1].x != 0) &&
            (prof[i].x != prof[i + 1].x || prof[i].y != prof[i + 1].y))
            break;
    if (i + 1 >= n)
        return ut__fail(ctx, UT_ERR_RANGE, "expected a profile with a segment of non-zero "
                        "length off the axis (r > 0), found %lu points that sweep no surface",
                        (unsigned long)n);
    ut__mb_init(&mb, ctx);
    for (i = 0; i + 1 < n && st == UT_OK; i++) {
        ut_vec2d a = prof[i], b = prof[i + 1];
        /* the outward normal of segment a-b in the (r, y) plane: (dy, -dr) */
        ut_vec2d na = { b.y - a.y, -(b.x - a.x) }, nb = na;
        if (smooth && i > 0) {
            ut_vec2d q = prof[i - 1];
            na.x += a.y - q.y;
            na.y += -(a.x - q.x);
        }
        if (smooth && i + 2 < n) {
            ut_vec2d q = prof[i + 2];
            nb.x += q.y - b.y;
            nb.y += -(q.x - b.x);
        }
        for (j = 0; j < seg && st == UT_OK; j++) {
            double t0 = 2 * UT_PI * j / seg, t1 = 2 * UT_PI * (j + 1) / seg;
            double c0 = cos(t0), s0 = sin(t0), c1 = cos(t1), s1 = sin(t1);
            ut_vec3d p[4], m[4], tp[3], tn[3];
            p[0] = ut_v3d(a.x * c0, a.y, -a.x * s0);
            p[1] = ut_v3d(a.x * c1, a.y, -a.x * s1);
            p[2] = ut_v3d(b.x * c1, b.y, -b.x * s1);
            p[3] = ut_v3d(b.x * c0, b.y, -b.x * s0);
            m[0] = ut_v3d(na.x * c0, na.y, -na.x * s0);
            m[1] = ut_v3d(na.x * c1, na.y, -na.x * s1);
            m[2] = ut_v3d(nb.x * c1, nb.y, -nb.x * s1);
            m[3] = ut_v3d(nb.x * c0, nb.y, -nb.x * s0);
            if (a.x != 0) {
                tp[0] = p[0]; tp[1] = p[1]; tp[2] = p[2];
                tn[0] = m[0]; tn[1] = m[1]; tn[2] = m[2];
                st = tri_n(&mb, tp, tn);
            }
            if (b.x != 0 && st == UT_OK) {
                tp[0] = p[0]; tp[1] = p[2]; tp[2] = p[3];
                tn[0] = m[0]; tn[1] = m[2]; tn[2] = m[3];
                st = tri_n(&mb, tp, tn);
            }
        }
    }
    if (st == UT_OK)
        st = ut__mb_finish(&mb, out);
    ut__mb_free(&mb);
    return st;
}

static double area2(const ut_vec2d *p, size_t n)
{
    double a = 0;
    size_t i;
    for (i = 0; i < n; i++)
        a += p[i].x * p[(i + 1) % n].y - p[(i + 1) % n].x * p[i].y;
    return a;
}

static bool seg_cross(ut_vec2d a, ut_vec2d b, ut_vec2d c, ut_vec2d d)
{
    double d1 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    double d2 = (b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x);
    double d3 = (d.x - c.x) * (a.y - c.y) - (d.y - c.y) * (a.x - c.x);
    double d4 = (d.x - c.x) * (b.y - c.y) - (d.y - c.y) * (b.x - c.x);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/* Is p inside the polygon (crossing number; a point on an edge may go either way)? */
static bool point_inside(ut_vec2d p, const ut_vec2d *poly, size_t n)
{
    bool in = false;
    size_t i, j;
    for (i = 0, j = n - 1; i < n; j = i++)
        if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
            p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) +
                      poly[i].x)
            in = !in;
    return in;
}

/* loops[0] is the outer polygon, the others holes; counts in n[].  Caps: the holes are
 * bridged into the outer loop (from each hole's vertex of largest x to the nearest outer
 * vertex the bridge reaches without crossing an edge), then ear-clipped by the mesh
 * builder.  The polygon lies in the (x, z) plane; it is extruded from y = 0 to y = h. */
ut_status ut__model_extrude(ut_context *ctx, const ut_vec2d *const *loops, const size_t *n,
                            size_t n_loops, double h, ut_mesh **out)
{
    ut__mesh_builder mb;
    ut_status st = UT_OK;
    ut_vec2d *ring = NULL;
    size_t n_ring = 0, cap = 0, l, i, total = 0;
    int cap_side;
    *out = NULL;
    if (n_loops < 1 || n[0] < 3 || !(h > 0))
        return ut__fail(ctx, UT_ERR_RANGE, "extrude: expected an outer loop of >= 3 points "
                        "and a height > 0, found %lu points and %g",
                        n_loops ? (unsigned long)n[0] : 0ul, h);
    for (l = 0; l < n_loops; l++) {
        if (n[l] < 3)
            return ut__fail(ctx, UT_ERR_RANGE, "extrude: expected a hole of >= 3 points, "
                            "found %lu", (unsigned long)n[l]);
        if (!(fabs(area2(loops[l], n[l])) > 0))       /* collinear or repeated points */
            return ut__fail(ctx, UT_ERR_RANGE, l ? "expected hole %lu of non-zero area, found "
                            "area 0 (its points are collinear)" : "expected an outline of "
                            "non-zero area, found area 0 (its points are collinear)",
                            (unsigned long)l);
        for (i = 0; l > 0 && i < n[l]; i++)
            if (!point_inside(loops[l][i], loops[0], n[0]))
                return ut__fail(ctx, UT_ERR_RANGE, "expected hole %lu inside the outline, found "
                                "its point %lu (%g %g) outside", (unsigned long)l,
                                (unsigned long)i + 1, loops[l][i].x, loops[l][i].y);
        total += n[l] + 2;
    }
    ut__mb_init(&mb, ctx);
    /* walls: one quad per edge of every loop, flat normals facing out of the solid (holes
     * wound opposite to the outer loop) */
    for (l = 0; l < n_loops && st == UT_OK; l++) {
        double sgn = (area2(loops[l], n[l]) > 0) == (l == 0) ? 1 : -1;
        for (i = 0; i < n[l] && st == UT_OK; i++) {
            ut_vec2d a = loops[l][i], b = loops[l][(i + 1) % n[l]];
            /* edge a->b in (x, z); counter-clockwise loop in (x, z) has its outside to the
             * right of the edge direction: (dz, -dx) */
            ut_vec3d nn = ut_v3d(sgn * (b.y - a.y), 0, -sgn * (b.x - a.x)), tp[3], tn[3];
            ut_vec3d p0 = ut_v3d(a.x, 0, a.y), p1 = ut_v3d(b.x, 0, b.y);
            ut_vec3d p2 = ut_v3d(b.x, h, b.y), p3 = ut_v3d(a.x, h, a.y);
            tn[0] = tn[1] = tn[2] = nn;
            tp[0] = p0; tp[1] = p1; tp[2] = p2;
            st = tri_n(&mb, tp, tn);
            tp[0] = p0; tp[1] = p2; tp[2] = p3;
            if (st == UT_OK)
                st = tri_n(&mb, tp, tn);
        }
    }
    /* the bridged ring: outer counter-clockwise, holes clockwise */
    if (st == UT_OK && (st = ut__grow(ctx, (void **)&ring, &cap, total, sizeof *ring)) == UT_OK) {
        bool ccw = area2(loops[0], n[0]) > 0;
        for (i = 0; i < n[0]; i++)
            ring[n_ring++] = loops[0][ccw ? i : n[0] - 1 - i];
        for (l = 1; l < n_loops && st == UT_OK; l++) {
            const ut_vec2d *hp = loops[l];
            size_t m = 0, best = (size_t)-1, k, q;
            double bd = HUGE_VAL;
            bool hccw = area2(hp, n[l]) > 0;
            for (k = 1; k < n[l]; k++)
                if (hp[k].x > hp[m].x)
                    m = k;
            for (k = 0; k < n_ring; k++) {
                double d = hypot(ring[k].x - hp[m].x, ring[k].y - hp[m].y);
                bool ok = d < bd;
                for (q = 0; q < n_ring && ok; q++)
                    ok = !seg_cross(hp[m], ring[k], ring[q], ring[(q + 1) % n_ring]);
                for (q = 1; q < n_loops && ok; q++) {
                    size_t e;
                    for (e = 0; e < n[q] && ok; e++)
                        ok = !seg_cross(hp[m], ring[k], loops[q][e], loops[q][(e + 1) % n[q]]);
                }
                if (ok) {
                    bd = d;
                    best = k;
                }
            }
            if (best == (size_t)-1) {
                st = ut__fail(ctx, UT_ERR_RANGE, "expected hole %lu inside the outline, found "
                              "it outside (no bridge from it reaches the outline)",
                              (unsigned long)l);
                break;
            }
            /* ring[..best], hole from m around (clockwise), hole[m], ring[best], rest */
            memmove(ring + best + 1 + n[l] + 2, ring + best + 1,
                    (n_ring - best - 1) * sizeof *ring);
            for (k = 0; k <= n[l]; k++) {
                size_t idx = hccw ? (m + n[l] - k % n[l]) % n[l] : (m + k) % n[l];
                ring[best + 1 + k] = hp[idx];
            }
            ring[best + 1 + n[l] + 1] = ring[best];
            n_ring += n[l] + 2;
        }
    }
    for (cap_side = 0; cap_side < 2 && st == UT_OK; cap_side++) {
        uint32_t *idx = ut__calloc(ctx, n_ring, sizeof *idx), *nid;
        size_t base = mb.n_positions;
        double y = cap_side ? h : 0;
        if (!idx || !(nid = ut__calloc(ctx, n_ring, sizeof *nid))) {
            ut__free(ctx, idx);
            st = ut__nomem(ctx, "extrusion caps");
            break;
        }
        for (i = 0; i < n_ring && st == UT_OK; i++) {
            /* a ring counter-clockwise in (x, z) winds about -y (x cross z = -y): right
             * for the bottom; the top takes it reversed */
            size_t r = cap_side ? n_ring - 1 - i : i;
            idx[i] = (uint32_t)(base + i);
            nid[i] = (uint32_t)mb.n_normals;
            st = ut__mb_position_d(&mb, ut_v3d(ring[r].x, y, ring[r].y));
            if (st == UT_OK)
                st = ut__mb_normal(&mb, ut_v3f_from_d(ut_v3d(0, cap_side ? 1 : -1, 0)));
        }
        if (st == UT_OK)
            st = ut__mb_polygon(&mb, n_ring, idx, nid, NULL, NULL, NULL);
        ut__free(ctx, idx);
        ut__free(ctx, nid);
    }
    ut__free(ctx, ring);
    if (st == UT_OK)
        st = ut__mb_finish(&mb, out);
    ut__mb_free(&mb);
    return st;
}

/* ---- quadrics ---- */

double ut__quadric_f(const double q[10], ut_vec3d p)
{
    return q[0] * p.x * p.x + q[1] * p.y * p.y + q[2] * p.z * p.z + 2 * q[3] * p.x * p.y +
           2 * q[4] * p.y * p.z + 2 * q[5] * p.x * p.z + 2 * q[6] * p.x + 2 * q[7] * p.y +
           2 * q[8] * p.z + q[9];
}

ut_vec3d ut__quadric_grad(const double q[10], ut_vec3d p)
{
    return ut_v3d(2 * (q[0] * p.x + q[3] * p.y + q[5] * p.z + q[6]),
                  2 * (q[1] * p.y + q[3] * p.x + q[4] * p.z + q[7]),
                  2 * (q[2] * p.z + q[4] * p.y + q[5] * p.x + q[8]));
}

/* The root of f on the segment a-b (f(a), f(b) of opposite signs): f restricted to the line
 * is the quadratic f(a + t (b-a)) = A t^2 + B t + C, solved without cancellation; the vertex
 * lies on the surface up to rounding. */
static ut_vec3d edge_root(const double q[10], ut_vec3d a, ut_vec3d b, double fa, double fb)
{
    ut_vec3d d = ut_v3d_sub(b, a), mid = ut_v3d_add(a, ut_v3d_scale(d, 0.5));
    double fm = ut__quadric_f(q, mid);
    /* through (0, fa), (1/2, fm), (1, fb) exactly, as f is quadratic along the line */
    double A = 2 * fa - 4 * fm + 2 * fb, B = -3 * fa + 4 * fm - fb, C = fa, t;
    if (fabs(A) < 1e-14 * (fabs(B) + fabs(C))) {
        t = -C / B;
    } else {
        double disc = B * B - 4 * A * C, s = sqrt(disc > 0 ? disc : 0);
        double qq = -0.5 * (B + (B < 0 ? -s : s)), t0 = qq / A, t1 = qq != 0 ? C / qq : t0;
        t = t0 >= 0 && t0 <= 1 ? t0 : t1;
    }
    if (!(t >= 0 && t <= 1))
        t = fa / (fa - fb);
    return ut_v3d_add(a, ut_v3d_scale(d, t));
}

/* The quadric f = 0 inside [lo, hi] by marching tetrahedra: cells cubes of the longest side
 * over `cells`, each cut into the 6 tetrahedra around its main diagonal (the Kuhn
 * triangulation, consistent across neighbouring cells, so the mesh has no cracks inside the
 * box).  Vertices are the exact roots on the tetrahedra's edges, computed from the edge's
 * lower grid point first so both cells sharing an edge get the same bits; normals are the
 * normalised gradient (zero where the gradient vanishes, e.g. a cone's apex: the renderer
 * then uses the face normal). */
ut_status ut__model_quadric(ut_context *ctx, const double q[10], ut_vec3d lo, ut_vec3d hi,
                            int cells, ut_mesh **out)
{
    static const int tets[6][4] = { { 0, 1, 3, 7 }, { 0, 1, 5, 7 }, { 0, 2, 3, 7 },
                                    { 0, 2, 6, 7 }, { 0, 4, 5, 7 }, { 0, 4, 6, 7 } };
    ut__mesh_builder mb;
    ut_status st = UT_OK;
    double ext = fmax(hi.x - lo.x, fmax(hi.y - lo.y, hi.z - lo.z)), h;
    int nx, ny, nz, i, j, k, t;
    *out = NULL;
    if (!(ext > 0) || cells < 1 || cells > 512)
        return ut__fail(ctx, UT_ERR_RANGE, "quadric: expected bounds of positive size and "
                        "1..512 cells, found size %g and %d cells", ext, cells);
    h = ext / cells;
    nx = (int)ceil((hi.x - lo.x) / h - 1e-9);
    ny = (int)ceil((hi.y - lo.y) / h - 1e-9);
    nz = (int)ceil((hi.z - lo.z) / h - 1e-9);
    nx = nx < 1 ? 1 : nx;
    ny = ny < 1 ? 1 : ny;
    nz = nz < 1 ? 1 : nz;
    ut__mb_init(&mb, ctx);
    for (i = 0; i < nx && st == UT_OK; i++)
        for (j = 0; j < ny && st == UT_OK; j++)
            for (k = 0; k < nz && st == UT_OK; k++) {
                ut_vec3d c[8];
                double f[8];
                int v;
                for (v = 0; v < 8; v++) {
                    int a = i + (v & 1), b = j + ((v >> 1) & 1), e = k + ((v >> 2) & 1);
                    c[v] = ut_v3d(a == nx ? hi.x : lo.x + a * h, b == ny ? hi.y : lo.y + b * h,
                                  e == nz ? hi.z : lo.z + e * h);
                    f[v] = ut__quadric_f(q, c[v]);
                    if (f[v] == 0)
                        f[v] = 1e-300;        /* on the surface: count as outside */
                }
                for (t = 0; t < 6 && st == UT_OK; t++) {
                    const int *T = tets[t];
                    ut_vec3d p[4], nn[4];
                    int in[4], out_[4], ni = 0, no = 0, x;
                    for (x = 0; x < 4; x++) {
                        if (f[T[x]] < 0) in[ni++] = T[x];
                        else out_[no++] = T[x];
                    }
                    if (ni == 0 || no == 0)
                        continue;
                    /* the crossing edges, each from its lower corner index */
                    {
                        int ne = 0, a2, b2;
                        for (a2 = 0; a2 < ni; a2++)
                            for (b2 = 0; b2 < no; b2++) {
                                int u = in[a2] < out_[b2] ? in[a2] : out_[b2];
                                int w = in[a2] < out_[b2] ? out_[b2] : in[a2];
                                p[ne] = edge_root(q, c[u], c[w], f[u], f[w]);
                                nn[ne] = ut__quadric_grad(q, p[ne]);
                                ne++;
                            }
                        if (ne == 3) {
                            st = tri_n(&mb, p, nn);
                        } else {    /* 2 in, 2 out: the quad (i0o0, i0o1, i1o1, i1o0) */
                            ut_vec3d tp[3], tn[3];
                            tp[0] = p[0]; tp[1] = p[1]; tp[2] = p[3];
                            tn[0] = nn[0]; tn[1] = nn[1]; tn[2] = nn[3];
                            st = tri_n(&mb, tp, tn);
                            tp[0] = p[0]; tp[1] = p[3]; tp[2] = p[2];
                            tn[0] = nn[0]; tn[1] = nn[3]; tn[2] = nn[2];
                            if (st == UT_OK)
                                st = tri_n(&mb, tp, tn);
                        }
                    }
                }
            }
    if (st == UT_OK && mb.n_tris == 0)
        st = ut__fail(ctx, UT_ERR_RANGE, "expected the quadric's surface f = 0 to cross the "
                      "bounds, found no crossing on the %d x %d x %d grid", nx, ny, nz);
    if (st == UT_OK)
        st = ut__mb_finish(&mb, out);
    ut__mb_free(&mb);
    return st;
}

/* ---- curves as polylines ---- */

typedef struct poly {
    ut_context *ctx;
    ut_vec3d *p;
    size_t n, cap;
} poly;

static ut_status poly_add(poly *pl, ut_vec3d q)
{
    ut_status st = ut__grow(pl->ctx, (void **)&pl->p, &pl->cap, pl->n + 1, sizeof *pl->p);
    if (st == UT_OK)
        pl->p[pl->n++] = q;
    return st;
}

static double chord_dist(ut_vec3d q, ut_vec3d a, ut_vec3d b)
{
    ut_vec3d ab = ut_v3d_sub(b, a), aq = ut_v3d_sub(q, a);
    double l2 = ut_v3d_dot(ab, ab), t = l2 > 0 ? ut_v3d_dot(aq, ab) / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return ut_v3d_length(ut_v3d_sub(aq, ut_v3d_scale(ab, t)));
}

static ut_status bisect(poly *pl, const ut__curve *c, double a, double b, ut_vec3d pa,
                        ut_vec3d pb, double tol, int depth)
{
    double m = 0.5 * (a + b);
    ut_vec3d pm = ut__bspline_eval(c->degree, c->knots, c->n_ctrl, c->ctrl, m);
    ut_status st;
    if (depth >= 20 || (depth >= 3 && chord_dist(pm, pa, pb) <= tol))
        return poly_add(pl, pb);
    if ((st = bisect(pl, c, a, m, pa, pm, tol, depth + 1)) != UT_OK)
        return st;
    return bisect(pl, c, m, b, pm, pb, tol, depth + 1);
}

ut_status ut__curve_polyline(ut_context *ctx, const ut__curve *c, double tol, ut_vec3d **pts,
                             size_t *n)
{
    poly pl;
    ut_status st = UT_OK;
    size_t i;
    *pts = NULL;
    *n = 0;
    memset(&pl, 0, sizeof pl);
    pl.ctx = ctx;
    if (!c->knots) {                  /* a chain of cubics p0..p3, p3..p6, ... */
        for (i = 0; i + 3 < c->n_ctrl && st == UT_OK; i += 3) {
            ut_vec3d *q = NULL;
            size_t m, k;
            st = ut__bez3_flatten(ctx, c->ctrl + i, tol, &q, &m);
            for (k = i ? 1 : 0; k < m && st == UT_OK; k++)
                st = poly_add(&pl, q[k]);
            ut__free(ctx, q);
        }
    } else {
        size_t s;
        ut_vec3d prev = ut__bspline_eval(c->degree, c->knots, c->n_ctrl, c->ctrl,
                                         c->knots[c->degree]);
        st = poly_add(&pl, prev);
        for (s = (size_t)c->degree; s < c->n_ctrl && st == UT_OK; s++) {
            double a = c->knots[s], b = c->knots[s + 1];
            ut_vec3d pb;
            if (!(b > a))
                continue;
            pb = ut__bspline_eval(c->degree, c->knots, c->n_ctrl, c->ctrl, b);
            st = bisect(&pl, c, a, b, prev, pb, tol, 0);
            prev = pb;
        }
    }
    if (st != UT_OK) {
        ut__free(ctx, pl.p);
        return st;
    }
    *pts = pl.p;
    *n = pl.n;
    return UT_OK;
}
