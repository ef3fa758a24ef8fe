/* src/geom/clip.c: homogeneous clipping on the six planes of the view volume.
 * Plane distances d = w + x, w - x, w + y, w - y, w + z, w - z (inside: d >= 0).  Points are
 * floats; the crossing parameter t = d_in / (d_in - d_out) is in [0, 1] and computed from
 * the inside corner, which makes the cut of a shared edge identical for both triangles. */
#include "geom.h"
#include <math.h>

static float plane_dist(const float p[4], int plane)
{
    switch (plane) {
    case 0: return p[3] + p[0];
    case 1: return p[3] - p[0];
    case 2: return p[3] + p[1];
    case 3: return p[3] - p[1];
    case 4: return p[3] + p[2];
    default: return p[3] - p[2];
    }
}

unsigned ut__clip_outcode(const float pos[4])
{
    unsigned code = 0;
    int i;
    for (i = 0; i < 6; i++)
        if (!(plane_dist(pos, i) >= 0))       /* NaN counts as outside */
            code |= 1u << i;
    return code;
}

static void lerp_vert(const ut__cvert *a, const ut__cvert *b, float t, int n_attr, ut__cvert *o)
{
    int i;
    for (i = 0; i < 4; i++)
        o->pos[i] = a->pos[i] + t * (b->pos[i] - a->pos[i]);
    for (i = 0; i < n_attr; i++)
        o->attr[i] = a->attr[i] + t * (b->attr[i] - a->attr[i]);
}

int ut__clip_polygon(const ut__cvert *in, int n, int n_attr, ut__cvert *out)
{
    ut__cvert buf[2][UT__CLIP_MAX + 1];
    unsigned all_or = 0, all_and = ~0u;
    int i, plane, cur = 0, count = n;
    if (n < 3 || n > UT__CLIP_MAX)
        return 0;
    for (i = 0; i < n; i++) {
        unsigned c = ut__clip_outcode(in[i].pos);
        all_or |= c;
        all_and &= c;
    }
    if (all_and)                 /* every corner outside one plane: nothing is visible */
        return 0;
    for (i = 0; i < n; i++)
        buf[0][i] = in[i];
    if (all_or) {
        for (plane = 0; plane < 6; plane++) {
            const ut__cvert *src = buf[cur];
            ut__cvert *dst = buf[cur ^ 1];
            int m = 0;
            if (!(all_or & (1u << plane)))
                continue;
            for (i = 0; i < count; i++) {
                const ut__cvert *a = &src[i], *b = &src[(i + 1) % count];
                float da = plane_dist(a->pos, plane), db = plane_dist(b->pos, plane);
                bool ina = da >= 0, inb = db >= 0;
                if (ina)
                    dst[m++] = *a;
                if (ina != inb && m <= UT__CLIP_MAX) {
                    if (ina)
                        lerp_vert(a, b, da / (da - db), n_attr, &dst[m++]);
                    else
                        lerp_vert(b, a, db / (db - da), n_attr, &dst[m++]);
                }
                if (m > UT__CLIP_MAX)
                    break;
            }
            count = m;
            cur ^= 1;
            if (count < 3)
                return 0;
        }
    }
    for (i = 0; i < count; i++)
        out[i] = buf[cur][i];
    return count;
}

bool ut__clip_line(const ut__cvert *a, const ut__cvert *b, int n_attr, ut__cvert out[2])
{
    float t0 = 0, t1 = 1;
    int plane;
    for (plane = 0; plane < 6; plane++) {
        float da = plane_dist(a->pos, plane), db = plane_dist(b->pos, plane);
        if (!(da >= 0) && !(db >= 0))
            return false;               /* both outside (or NaN) */
        if (!(da >= 0) || !(db >= 0)) {
            float t = da / (da - db);
            if (!isfinite(t))
                return false;
            if (da < 0) {
                if (t > t0) t0 = t;
            } else if (t < t1) {
                t1 = t;
            }
        }
    }
    if (!(t0 < t1))
        return false;
    lerp_vert(a, b, t0, n_attr, &out[0]);
    lerp_vert(a, b, t1, n_attr, &out[1]);
    return true;
}
