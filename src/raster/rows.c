/* src/raster/rows.c: the float path's row loops: a triangle's samples in a band's rows (or
 * an engine's pixels of them), their depth test and shading, with SSE2 row masks where the
 * CPU has them and a plain C twin (-DUT_NO_SIMD) that gives the same bits; the AVX-512 and
 * AVX2 rows are in rows_avx512.c and rows_avx2.c.  Conventions: raster.h; the edge
 * arithmetic: edges.h. */
#include "rast_impl.h"

/* Attributes at sample position (px, py) from its edge values w0, w1, w2. */
static void interp_attr(const ut__raster_desc *d, const ut__rast_setup *s, float w0, float w1,
                        float w2, float *attr)
{
    int k;
    if (d->interp == UT__INTERP_PERSPECTIVE) {
        float q0 = w0 * s->v[0]->inv_w, q1 = w1 * s->v[1]->inv_w, q2 = w2 * s->v[2]->inv_w;
        float iq = 1.0f / (q0 + q1 + q2);
        for (k = 0; k < d->n_attr; k++)
            attr[k] = (q0 * s->v[0]->a[k] + q1 * s->v[1]->a[k] + q2 * s->v[2]->a[k]) * iq;
    } else {
        float is = s->inv_area_f;               /* affine: one reciprocal per triangle */
        for (k = 0; k < d->n_attr; k++)
            attr[k] = (w0 * s->v[0]->a[k] + w1 * s->v[1]->a[k] + w2 * s->v[2]->a[k]) * is;
    }
}

/* Gouraud's plane equations straight into the sample (interp_attr's arithmetic). */
static inline void gouraud_sample(const ut__rast_setup *s, const ut__rtri *t, float w0, float w1,
                                  float w2, float *dst)
{
    float is = s->inv_area_f;
    const float *a0 = s->v[0]->a, *a1 = s->v[1]->a, *a2 = s->v[2]->a;
    dst[0] = (w0 * a0[0] + w1 * a1[0] + w2 * a2[0]) * is;
    dst[1] = (w0 * a0[1] + w1 * a1[1] + w2 * a2[1]) * is;
    dst[2] = (w0 * a0[2] + w1 * a1[2] + w2 * a2[2]) * is;
    dst[3] = t->rgba[3];
}

/* gouraud_sample then to_u8 of each channel, into dst[0..3]; in SSE2 lanes where available,
 * which do the same single-precision products and sums in the same order (and to_u8_row's
 * conversion). */
static inline void gouraud_u8(const ut__rast_setup *s, const ut__rtri *t, float w0, float w1,
                              float w2, uint8_t *dst)
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128d k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    const __m128 rgb = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    __m128 c = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(w0), _mm_loadu_ps(s->v[0]->a)),
                                     _mm_mul_ps(_mm_set1_ps(w1), _mm_loadu_ps(s->v[1]->a))),
                          _mm_mul_ps(_mm_set1_ps(w2), _mm_loadu_ps(s->v[2]->a)));
    __m128i lo, hi, p;
    c = _mm_mul_ps(c, _mm_set1_ps(s->inv_area_f));
    c = _mm_or_ps(_mm_and_ps(rgb, c), _mm_andnot_ps(rgb, _mm_set1_ps(t->rgba[3])));
    c = _mm_min_ps(_mm_max_ps(c, zero), one);
    lo = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(c), k255), half));
    hi = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(c, c)), k255),
                                     half));
    p = _mm_packs_epi32(_mm_unpacklo_epi64(lo, hi), _mm_setzero_si128());
    p = _mm_packus_epi16(p, _mm_setzero_si128());
    {
        int32_t v = _mm_cvtsi128_si32(p);
        memcpy(dst, &v, 4);
    }
#else
    float c[4];
    gouraud_sample(s, t, w0, w1, w2, c);
    ut__unorm8_row(c, dst, 4);
#endif
}

static void shade_sample(const ut__raster_desc *d, const ut__rast_setup *s, const ut__rtri *t,
                         float px, float py, float w0, float w1, float w2, float *dst)
{
    float attr[UT__RA_MAX];
    if (d->n_attr > 0)
        interp_attr(d, s, w0, w1, w2, attr);
    if (d->shade) {
        float ax[UT__RA_MAX], ay[UT__RA_MAX];
        int k;
        if (d->derivs && d->n_attr > 0) {
            /* one output pixel over = ss samples; the interpolant is exact off the triangle */
            float S = (float)d->ss;
            interp_attr(d, s, ut__rast_edge_eval(&s->e[0], px + S, py),
                        ut__rast_edge_eval(&s->e[1], px + S, py),
                        ut__rast_edge_eval(&s->e[2], px + S, py), ax);
            interp_attr(d, s, ut__rast_edge_eval(&s->e[0], px, py + S),
                        ut__rast_edge_eval(&s->e[1], px, py + S),
                        ut__rast_edge_eval(&s->e[2], px, py + S), ay);
            for (k = 0; k < d->n_attr; k++) {
                ax[k] -= attr[k];
                ay[k] -= attr[k];
            }
            d->shade(d->shade_user, t, attr, ax, ay, dst);
        } else {
            d->shade(d->shade_user, t, attr, NULL, NULL, dst);
        }
    } else if (d->color_attr) {
        dst[0] = attr[0];
        dst[1] = attr[1];
        dst[2] = attr[2];
        dst[3] = t->rgba[3];
    } else {
        memcpy(dst, t->rgba, 4 * sizeof(float));
    }
}

/* Does sample (x, y) belong to owner e under the description's interleave?  Ownership is
 * by output pixel, so all samples of a pixel go to one engine. */
static bool owns(const ut__raster_desc *d, int e, int x, int y)
{
    int px = x / d->ss, py = y / d->ss;
    switch (d->interleave) {
    case UT__IL_SGI: return (py % 4) * 5 + (px % 5) == e;
    case UT__IL_SCANLINE: return py % d->engines == e;
    case UT__IL_TILES: {
        int tiles_x = (d->w + 15) / 16;
        return ((py / 16) * tiles_x + px / 16) % d->engines == e;
    }
    default: return true;
    }
}

void ut__span_report(const ut__raster_desc *d, int y, int first, int last, int covered,
                     size_t ti, bool flat, int owner)
{
    ut__span sp;
    sp.y = y;
    sp.first = first;
    sp.last = last;
    sp.covered = covered;
    sp.tri = (uint32_t)ti;
    sp.flat = flat;
    sp.owner = owner;
    d->span(d->span_user, &sp);
}

/* Per-sample counters of one triangle. */
typedef struct tri_counts { size_t tests, passes, shaded; } tri_counts;

/* The covered sample x of a row (edge values w0, w1, w2): depth test, then shade.  Inlined
 * into both of draw_tri's loops (a call per sample cost about 5 % of a frame's
 * instructions). */
static UT__INLINE void draw_sample(const ut__rast_job *j, const ut__rast_setup *s,
                                   const ut__rtri *t, int x, double py, double w0, double w1,
                                   double w2, float *crow, uint8_t *brow, float *drow,
                                   tri_counts *n)
{
    const ut__raster_desc *d = j->d;
    float z = (float)((w0 * s->z[0] + w1 * s->z[1] + w2 * s->z[2]) * s->inv_area);
    if (d->depth_test) {
        n->tests++;
        if (!(z < drow[x]))
            return;
        n->passes++;
        drow[x] = z;
    }
    if (!d->tris_depth_only) {
        if (brow) {           /* straight into the 8-bit image (job.direct8) */
            float c[4];
            if (j->plain_gouraud) {
                gouraud_u8(s, t, (float)w0, (float)w1, (float)w2, &brow[4 * x]);
            } else {
                shade_sample(d, s, t, (float)(x + 0.5), (float)py, (float)w0, (float)w1,
                             (float)w2, c);
                ut__unorm8_row(c, &brow[4 * x], 4);
            }
        } else if (j->plain_gouraud) {
            gouraud_sample(s, t, (float)w0, (float)w1, (float)w2, &crow[4 * x]);
        } else {
            shade_sample(d, s, t, (float)(x + 0.5), (float)py, (float)w0, (float)w1,
                         (float)w2, &crow[4 * x]);
        }
        n->shaded++;
    }
}

/* Bit i set: sample xa + i of the row is inside all three edges (i < n <= UT_NARROW); w[k][i]
 * gets edge k's value there, (A_k (xa + i + 1/2) + B_k py) + C_k with r[k] = B_k py: the
 * same exact product and sums, in the same order, as the per-sample test, and SSE2 lanes
 * round as scalar code does.  Lanes past n may be set: the caller masks them. */
static unsigned row_mask(const ut__rast_setup *s, int xa, int n, const double r[3],
                         double w[3][UT_NARROW])
{
    unsigned m = 0;
    int i;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128d zero = _mm_setzero_pd(), two = _mm_set1_pd(2.0);
    const __m128d a0 = _mm_set1_pd(s->e[0].A), a1 = _mm_set1_pd(s->e[1].A);
    const __m128d a2 = _mm_set1_pd(s->e[2].A);
    const __m128d b0 = _mm_set1_pd(r[0]), b1 = _mm_set1_pd(r[1]), b2 = _mm_set1_pd(r[2]);
    const __m128d c0 = _mm_set1_pd(s->e[0].C), c1 = _mm_set1_pd(s->e[1].C);
    const __m128d c2 = _mm_set1_pd(s->e[2].C);
    const __m128d t0 = _mm_castsi128_pd(_mm_set1_epi32(s->e[0].top_left ? -1 : 0));
    const __m128d t1 = _mm_castsi128_pd(_mm_set1_epi32(s->e[1].top_left ? -1 : 0));
    const __m128d t2 = _mm_castsi128_pd(_mm_set1_epi32(s->e[2].top_left ? -1 : 0));
    __m128d px = _mm_set_pd(xa + 1.5, xa + 0.5);
    for (i = 0; i < n; i += 2) {          /* the three edges on two samples at a time */
        __m128d e0 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a0, px), b0), c0);
        __m128d e1 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a1, px), b1), c1);
        __m128d e2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(a2, px), b2), c2);
        __m128d in0 = _mm_or_pd(_mm_cmpgt_pd(e0, zero), _mm_and_pd(_mm_cmpeq_pd(e0, zero), t0));
        __m128d in1 = _mm_or_pd(_mm_cmpgt_pd(e1, zero), _mm_and_pd(_mm_cmpeq_pd(e1, zero), t1));
        __m128d in2 = _mm_or_pd(_mm_cmpgt_pd(e2, zero), _mm_and_pd(_mm_cmpeq_pd(e2, zero), t2));
        _mm_storeu_pd(&w[0][i], e0);
        _mm_storeu_pd(&w[1][i], e1);
        _mm_storeu_pd(&w[2][i], e2);
        m |= (unsigned)_mm_movemask_pd(_mm_and_pd(_mm_and_pd(in0, in1), in2)) << i;
        px = _mm_add_pd(px, two);
    }
#else
    for (i = 0; i < n; i++) {
        double px = xa + i + 0.5;
        bool in = true;
        int k;
        for (k = 0; k < 3; k++) {
            double e = s->e[k].A * px + r[k] + s->e[k].C;
            w[k][i] = e;
            in &= ut__inside(e, s->e[k].top_left);
        }
        m |= (unsigned)in << i;
    }
#endif
    return m;
}

/* Draw triangle ti's samples in rows [row0, row1) (buffer row 0 = sample row row0); owner is
 * the band or, with an interleave, the engine (which then draws only its own samples).
 * A row whose candidates (the box of a triangle at most UT_NARROW samples wide, else the
 * row span) number at most UT_NARROW is tested all at once into a bit mask, without a branch
 * per sample (most rows, in a fine mesh); a longer one finds the ends of its covered run
 * and fills between. */
void ut__rast_draw_tri(const ut__rast_job *j, size_t ti, const ut__rast_setup *s, int W,
                       int row0, int row1, float *col, uint8_t *col8, float *dep,
                       ut__raster_counts *c, int owner)
{
    const ut__raster_desc *d = j->d;
    const ut__rtri *t = &j->tris[ti];
    const ut__edge *e0 = &s->e[0], *e1 = &s->e[1], *e2 = &s->e[2];
    bool il = d->interleave != UT__IL_BANDS, narrow = s->x1 - s->x0 < UT_NARROW;
    tri_counts n = { 0, 0, 0 };
#ifdef UT__WIDE
    if (j->wide && !il &&
        (d->tris_depth_only || (col8 && !d->shade && (j->plain_gouraud || !d->color_attr)))) {
        if (j->wide == UT__ROWS_AVX512)
            ut__rast_draw_tri_wide(j, ti, s, W, row0, row1, col8, dep, c, owner);
        else
            ut__rast_draw_tri_avx2(j, ti, s, W, row0, row1, col8, dep, c, owner);
        return;
    }
#endif
#define INSIDE1(e, r, px) (int)ut__inside((e)->A * (px) + (r) + (e)->C, (e)->top_left)
#define INSIDE3(x) (INSIDE1(e0, r0, (x) + 0.5) & INSIDE1(e1, r1, (x) + 0.5) & \
                    INSIDE1(e2, r2, (x) + 0.5))     /* one branch, not three */
    int x, y, ya, yb, i;
    ut__rast_rows_of(j, s, row0, row1, &ya, &yb);
    for (y = ya; y <= yb; y++) {
        double py = y + 0.5;
        double r0 = e0->B * py, r1 = e1->B * py, r2 = e2->B * py;     /* exact */
        int xa, xb, first = -1, last = -1, covered = 0;
        float *crow = col ? col + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        uint8_t *brow = col8 ? col8 + 4 * (size_t)(y - row0) * (size_t)W : NULL;
        float *drow = dep ? dep + (size_t)(y - row0) * (size_t)W : NULL;
        ut__rast_run_of(j, s, narrow, py, &xa, &xb);
        if (!il && xb - xa < UT_NARROW) {
            /* a short run: all its candidates at once, a branch per covered sample only */
            double r[3], w[3][UT_NARROW];
            unsigned m;
            r[0] = r0;
            r[1] = r1;
            r[2] = r2;
            m = xa > xb ? 0 : row_mask(s, xa, xb - xa + 1, r, w) & ((2u << (xb - xa)) - 1);
            while (m) {
                i = ut__lowest_bit(m);
                m &= m - 1;
                if (first < 0)
                    first = xa + i;
                last = xa + i;
                covered++;
                draw_sample(j, s, t, xa + i, py, w[0][i], w[1][i], w[2][i], crow, brow, drow,
                            &n);
            }
        } else {
            /* Each edge value is monotone along the row (an exact product, then two
             * roundings, and rounding is monotone), so the covered samples form one
             * interval: find its ends, and the samples between need no test. */
            if (!il)
                UT__NARROW_RUN(xa, xb, INSIDE3);
            for (x = xa; x <= xb; x++) {
                double px = x + 0.5;
                if (il && (!owns(d, owner, x, y) || !INSIDE3(x)))
                    continue;
                if (first < 0)
                    first = x;
                last = x;
                covered++;
                draw_sample(j, s, t, x, py, e0->A * px + r0 + e0->C, e1->A * px + r1 + e1->C,
                            e2->A * px + r2 + e2->C, crow, brow, drow, &n);
            }
        }
        if (d->span && covered)
            ut__span_report(d, y, first, last, covered, ti, !d->shade && !d->color_attr,
                            owner);
    }
    c->depth_tests += n.tests;
    c->depth_passes += n.passes;
    c->pixels_shaded += n.shaded;
#undef INSIDE3
#undef INSIDE1
}

