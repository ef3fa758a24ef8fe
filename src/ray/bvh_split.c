/* src/ray/bvh_split.c: the BVH build's references and the split of one range (bvh_build.c
 * builds the tree from them).  The surface area heuristic over 16 centroid bins per axis
 * (Wald 2007): a range of at most LEAF_MAX references tries every split; a larger one costs
 * one pass over its references (box and index, contiguous: the three axes binned at once)
 * and one partition pass, which also gives the children's centroid boxes; their boxes are
 * the unions of their bins.  Large ranges are binned in fixed chunks on the workers, merged
 * in chunk order: the bins of one pass.  References are the primitives' padded boxes
 * rounded outwards to float (32 bytes). */
#include "ray.h"
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

#define BINS UT__BVH_BINS
#define LEAF_MAX 4
#define DEPTH_SAH UT__BVH_DEPTH_SAH  /* from this depth on: middle splits (isect.h) */
#define PAR_CHUNKS UT__BVH_PAR_CHUNKS
#define PAR_MIN UT__BVH_PAR_MIN
typedef ut__bvh_ref bref;          /* ray.h */
typedef ut__bvh_bounds bounds;
typedef ut__bvh_bins bins;
typedef ut__bvh_pbin pbin;

static inline float cen(const bref *r, int k)
{
    return (r->lo[k] + r->hi[k]) * 0.5f;
}

/* min and max as SSE2's min_ps(a, b) and max_ps(a, b) compute them, NaN included. */
static inline float fmin_(float a, float b)
{
    return a < b ? a : b;
}

static inline float fmax_(float a, float b)
{
    return a > b ? a : b;
}

static void bounds_empty(bounds *bd)
{
    int k;
    for (k = 0; k < 4; k++) {
        bd->lo[k] = bd->clo[k] = HUGE_VALF;
        bd->hi[k] = bd->chi[k] = -HUGE_VALF;
    }
}

/* The bounds of ref[0 .. n). */
static void bounds_of(const bref *ref, size_t n, bounds *bd)
{
    size_t i;
    int k;
    bounds_empty(bd);
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++) {
            float c = cen(&ref[i], k);
            bd->lo[k] = fmin_(ref[i].lo[k], bd->lo[k]);
            bd->hi[k] = fmax_(ref[i].hi[k], bd->hi[k]);
            bd->clo[k] = fmin_(c, bd->clo[k]);
            bd->chi[k] = fmax_(c, bd->chi[k]);
        }
}

/* The bin of centroid coordinate c in a range whose centroids start at lo, s bins per unit:
 * (c - lo) s truncated, clamped to 0 .. BINS - 1 (NaN: 0), as the SSE2 lanes compute it. */
static inline int bin_of(float c, float lo, float s)
{
    float x = fmin_(fmax_((c - lo) * s, 0.0f), (float)(BINS - 1));
    return (int)x;
}

/* Grow bin j of axis k by r's box (the first box is its union so far). */
#if !defined(__SSE2__) || defined(UT_NO_SIMD)
static inline void bin_grow(bins *bn, int k, int j, const bref *r)
{
    float *lo = bn->lo[k][j], *hi = bn->hi[k][j];
    int q;
    if (bn->cnt[k][j]++ == 0) {
        memcpy(lo, r->lo, 3 * sizeof *lo);
        memcpy(hi, r->hi, 3 * sizeof *hi);
    } else {
        for (q = 0; q < 3; q++) {
            lo[q] = fmin_(r->lo[q], lo[q]);
            hi[q] = fmax_(r->hi[q], hi[q]);
        }
    }
}
#endif

/* Merge bin set b2 into bn: the same unions and counts as binning both sets' references
 * into bn (min and max are exact, so the order does not matter). */
static void bins_merge(bins *bn, const bins *b2)
{
    int k, j, q;
    for (k = 0; k < 3; k++)
        for (j = 0; j < BINS; j++) {
            float *lo = bn->lo[k][j], *hi = bn->hi[k][j];
            const float *l2 = b2->lo[k][j], *h2 = b2->hi[k][j];
            if (!b2->cnt[k][j])
                continue;
            if (!bn->cnt[k][j]) {
                memcpy(lo, l2, 4 * sizeof *lo);
                memcpy(hi, h2, 4 * sizeof *hi);
            } else {
                for (q = 0; q < 3; q++) {
                    lo[q] = fmin_(l2[q], lo[q]);
                    hi[q] = fmax_(h2[q], hi[q]);
                }
            }
            bn->cnt[k][j] += b2->cnt[k][j];
        }
}

/* Each axis' bins per unit for the centroid box of bd (0: the axis is not binned). */
static void bins_scale(const bounds *bd, float s[4])
{
    int k;
    for (k = 0; k < 3; k++) {
        float ext = bd->chi[k] - bd->clo[k];
        s[k] = ext > 0 ? (float)BINS / ext : 0;
    }
    s[3] = 0;
}

#if defined(__SSE2__) && !defined(UT_NO_SIMD)
/* bn with no reference: counts 0, boxes empty (lo +inf, hi -inf, which min and max pass). */
static void bins_clear(bins *bn)
{
    const __m128 inf = _mm_set1_ps(HUGE_VALF), ninf = _mm_set1_ps(-HUGE_VALF);
    int k, j;
    for (k = 0; k < 3; k++)
        for (j = 0; j < BINS; j++) {
            _mm_storeu_ps(bn->lo[k][j], inf);
            _mm_storeu_ps(bn->hi[k][j], ninf);
        }
    memset(bn->cnt, 0, sizeof bn->cnt);
}

/* Reference r into its bin of each axis (an axis not binned has scale 0: its references
 * all go to bin 0, which nothing reads). */
static inline void bin_ref(bins *bn, const bref *r, __m128 clo, __m128 s4)
{
    const __m128 mask = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    __m128 l = _mm_and_ps(_mm_loadu_ps(r->lo), mask), h = _mm_loadu_ps(r->hi);
    __m128 x = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(_mm_add_ps(l, h), _mm_set1_ps(0.5f)), clo), s4);
    int b[4], k;
    x = _mm_min_ps(_mm_max_ps(x, _mm_setzero_ps()), _mm_set1_ps((float)(BINS - 1)));
    _mm_storeu_si128((__m128i *)(void *)b, _mm_cvttps_epi32(x));
    for (k = 0; k < 3; k++) {
        float *lo = bn->lo[k][b[k]], *hi = bn->hi[k][b[k]];
        _mm_storeu_ps(lo, _mm_min_ps(l, _mm_loadu_ps(lo)));
        _mm_storeu_ps(hi, _mm_max_ps(h, _mm_loadu_ps(hi)));
        bn->cnt[k][b[k]]++;
    }
}
#endif

/* Fill bn for ref[0 .. n) with the centroid bins of bd at scale s (one pass, the three
 * axes). */
static void bin_range(const bref *ref, size_t n, const bounds *bd, const float s[4], bins *bn)
{
    size_t i;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    /* references i mod 4 go to four sets (four chains of dependent updates, not one),
     * merged into bn at the end: the same unions and counts; a short range, two sets */
    const __m128 clo = _mm_loadu_ps(bd->clo), s4 = _mm_loadu_ps(s);
    bins b2[3], *set[4];
    int k, n_sets = n >= 512 ? 4 : n >= 64 ? 2 : 1;
    set[0] = bn;
    for (k = 1; k < 4; k++)
        set[k] = &b2[k - 1];
    for (k = 0; k < n_sets; k++)
        bins_clear(set[k]);
    i = 0;
    if (n_sets == 4)
        for (; i + 3 < n; i += 4) {
            bin_ref(set[0], &ref[i], clo, s4);
            bin_ref(set[1], &ref[i + 1], clo, s4);
            bin_ref(set[2], &ref[i + 2], clo, s4);
            bin_ref(set[3], &ref[i + 3], clo, s4);
        }
    if (n_sets == 2)
        for (; i + 1 < n; i += 2) {
            bin_ref(set[0], &ref[i], clo, s4);
            bin_ref(set[1], &ref[i + 1], clo, s4);
        }
    for (; i < n; i++)
        bin_ref(bn, &ref[i], clo, s4);
    for (k = 1; k < n_sets; k++)
        bins_merge(bn, set[k]);
#else
    int k;
    memset(bn->cnt, 0, sizeof bn->cnt);
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++)
            if (s[k] != 0)
                bin_grow(bn, k, bin_of(cen(&ref[i], k), bd->clo[k], s[k]), &ref[i]);
#endif
}

static void pbin_run(void *user, size_t c, int worker)
{
    pbin *pb = user;
    size_t a = pb->n * c / PAR_CHUNKS, b = pb->n * (c + 1) / PAR_CHUNKS;
    (void)worker;
    bin_range(pb->ref + a, b - a, pb->bd, pb->s, &pb->set[c]);
}

/* bn and s for ref[0 .. n) with bounds bd; on pb's workers when it is not NULL and the range
 * is large. */
static void bin_all(pbin *pb, const bref *ref, size_t n, const bounds *bd, bins *bn,
                    float s[4])
{
    size_t c;
    bins_scale(bd, s);
    if (!pb || n < PAR_MIN) {
        bin_range(ref, n, bd, s, bn);
        return;
    }
    pb->ref = ref;
    pb->n = n;
    pb->bd = bd;
    pb->s = s;
    for (c = 0; c < PAR_CHUNKS; c++)
        memset(pb->set[c].cnt, 0, sizeof pb->set[c].cnt);
    if (pb->st == UT_OK)
        pb->st = ut__parallel_for(pb->ctx, pb->threads, PAR_CHUNKS, pbin_run, pb);
    if (pb->st != UT_OK)                   /* the same bins on this thread */
        for (c = 0; c < PAR_CHUNKS; c++)
            pbin_run(pb, c, 0);
    memset(bn->cnt, 0, sizeof bn->cnt);
    for (c = 0; c < PAR_CHUNKS; c++)
        bins_merge(bn, &pb->set[c]);
}

/* The best SAH split of a range: its axis (-1: none) and bin, its cost, and the scale of
 * its axis' bins. */
typedef struct sah {
    int    axis, bin;
    double cost;
    float  s;
} sah;

/* lo, hi grown by bin j of axis. */
static void bin_box(const bins *bn, int axis, int j, float lo[4], float hi[4])
{
    const float *bl = bn->lo[axis][j], *bh = bn->hi[axis][j];
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    _mm_storeu_ps(lo, _mm_min_ps(_mm_loadu_ps(bl), _mm_loadu_ps(lo)));
    _mm_storeu_ps(hi, _mm_max_ps(_mm_loadu_ps(bh), _mm_loadu_ps(hi)));
#else
    int q;
    for (q = 0; q < 3; q++) {
        lo[q] = fmin_(bl[q], lo[q]);
        hi[q] = fmax_(bh[q], hi[q]);
    }
#endif
}

static void box_empty(float lo[4], float hi[4])
{
    int q;
    for (q = 0; q < 4; q++) {
        lo[q] = HUGE_VALF;
        hi[q] = -HUGE_VALF;
    }
}

/* The cost of splitting after bin j, for each j, is 0.125 + (A_l n_l + A_r n_r) / A over
 * the bins' boxes; the least wins, the first of equals (axis x y z, j ascending).  A bin
 * with no reference changes neither side, so its split costs what the one before it does
 * (or leaves a side empty) and is passed over: the sweeps run over the list of the bins
 * that have references (made without a branch per bin), the same choice as trying every
 * j.  The two sides' boxes (the unions of their bins) go to lb and rb. */
static void sah_best(const bins *bn, const bounds *bd, const float s[4], sah *best,
                     bounds *lb, bounds *rb)
{
    double pa = ut__fbox_area(bd->lo, bd->hi);
    int axis, j;
    best->axis = -1;
    best->bin = 0;
    best->cost = HUGE_VAL;
    for (axis = 0; axis < 3; axis++) {
        float llo[4], lhi[4];
        double rcost[BINS];
        const uint32_t *cnt = bn->cnt[axis];
        int occ[BINS], m = 0, i;
        size_t nl = 0, nr = 0;
        if (s[axis] == 0)
            continue;
        for (j = 0; j < BINS; j++) {
            occ[m] = j;
            m += cnt[j] != 0;
        }
        box_empty(llo, lhi);
        for (i = m - 1; i > 0; i--) {      /* right sweep: rcost[i], bins occ[i ..] */
            bin_box(bn, axis, occ[i], llo, lhi);
            nr += cnt[occ[i]];
            rcost[i] = ut__fbox_area(llo, lhi) * (double)nr;
        }
        box_empty(llo, lhi);
        for (i = 0; i < m - 1; i++) {      /* left sweep: split after bin occ[i] */
            double c;
            bin_box(bn, axis, occ[i], llo, lhi);
            nl += cnt[occ[i]];
            c = 0.125 + (ut__fbox_area(llo, lhi) * (double)nl + rcost[i + 1]) / pa;
            if (c < best->cost) {
                best->cost = c;
                best->axis = axis;
                best->bin = occ[i];
                best->s = s[axis];
            }
        }
    }
    if (best->axis < 0)
        return;
    bounds_empty(lb);
    bounds_empty(rb);
    for (j = 0; j < BINS; j++)
        if (bn->cnt[best->axis][j]) {
            if (j <= best->bin)
                bin_box(bn, best->axis, j, lb->lo, lb->hi);
            else
                bin_box(bn, best->axis, j, rb->lo, rb->hi);
        }
}

/* Partition ref[0 .. n) by the split sp (left: bin <= sp->bin), the centroid boxes of the two
 * sides into lb and rb; returns the left count. */
static size_t partition(bref *ref, size_t n, const bounds *bd, const sah *sp, bounds *lb,
                        bounds *rb)
{
    size_t lo_i = 0, hi_i = n;
    int ax = sp->axis;
    float clo = bd->clo[ax], s = sp->s;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const __m128 half = _mm_set1_ps(0.5f);
    const __m128 mask = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
    __m128 llo = _mm_set1_ps(HUGE_VALF), lhi = _mm_set1_ps(-HUGE_VALF), rlo = llo, rhi = lhi;
    while (lo_i < hi_i) {
        bref *r = &ref[lo_i];
        __m128 c = _mm_mul_ps(_mm_add_ps(_mm_and_ps(_mm_loadu_ps(r->lo), mask),
                                         _mm_loadu_ps(r->hi)), half);
        if (bin_of(cen(r, ax), clo, s) <= sp->bin) {
            llo = _mm_min_ps(c, llo);
            lhi = _mm_max_ps(c, lhi);
            lo_i++;
        } else {
            bref t = *r;
            rlo = _mm_min_ps(c, rlo);
            rhi = _mm_max_ps(c, rhi);
            *r = ref[--hi_i];
            ref[hi_i] = t;
        }
    }
    _mm_storeu_ps(lb->clo, llo);
    _mm_storeu_ps(lb->chi, lhi);
    _mm_storeu_ps(rb->clo, rlo);
    _mm_storeu_ps(rb->chi, rhi);
#else
    while (lo_i < hi_i) {
        bref *r = &ref[lo_i];
        bounds *side = bin_of(cen(r, ax), clo, s) <= sp->bin ? lb : rb;
        int k;
        for (k = 0; k < 3; k++) {
            float c = cen(r, k);
            side->clo[k] = fmin_(c, side->clo[k]);
            side->chi[k] = fmax_(c, side->chi[k]);
        }
        if (side == lb)
            lo_i++;
        else {
            bref t = *r;
            *r = ref[--hi_i];
            ref[hi_i] = t;
        }
    }
#endif
    return lo_i;
}

/* A range of at most LEAF_MAX references: every split into two non-empty sides is tried
 * (masks with reference 0 on the left, ascending: the first of equal costs wins), at the
 * cost sah_best computes; the least splits when it is below n (else a leaf).  Binned
 * centroids offer a subset of these splits, so the cost is never above theirs.  The
 * left side is put first (both sides in their order); returns the left count, or n. */
static size_t small_split(bref *ref, size_t n, const bounds *bd, bounds *lb, bounds *rb)
{
    double pa = ut__fbox_area(bd->lo, bd->hi), best = (double)n;
    unsigned mask, full = (1u << n) - 1, pick = 0;
    bref t[LEAF_MAX];
    size_t i, m = 0, nr;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    __m128 bl[LEAF_MAX], bh[LEAF_MAX];    /* lane 3 of bl (the index's bits) is not read */
    for (i = 0; i < n; i++) {
        bl[i] = _mm_loadu_ps(ref[i].lo);
        bh[i] = _mm_loadu_ps(ref[i].hi);
    }
#endif
    for (mask = 1; mask < full; mask += 2) {
        float llo[4], lhi[4], rlo[4], rhi[4];
        size_t nl = 0;
        double c;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
        __m128 s[4];                      /* left lo, hi, right lo, hi (fmin_, fmax_) */
        s[0] = s[2] = _mm_set1_ps(HUGE_VALF);
        s[1] = s[3] = _mm_set1_ps(-HUGE_VALF);
        for (i = 0; i < n; i++) {
            int r = mask >> i & 1 ? 0 : 2;
            nl += mask >> i & 1;
            s[r] = _mm_min_ps(bl[i], s[r]);
            s[r + 1] = _mm_max_ps(bh[i], s[r + 1]);
        }
        _mm_storeu_ps(llo, s[0]);
        _mm_storeu_ps(lhi, s[1]);
        _mm_storeu_ps(rlo, s[2]);
        _mm_storeu_ps(rhi, s[3]);
#else
        box_empty(llo, lhi);
        box_empty(rlo, rhi);
        for (i = 0; i < n; i++) {
            int q;
            float *lo = mask >> i & 1 ? llo : rlo, *hi = mask >> i & 1 ? lhi : rhi;
            nl += mask >> i & 1;
            for (q = 0; q < 3; q++) {
                lo[q] = fmin_(ref[i].lo[q], lo[q]);
                hi[q] = fmax_(ref[i].hi[q], hi[q]);
            }
        }
#endif
        c = 0.125 + (ut__fbox_area(llo, lhi) * (double)nl +
                     ut__fbox_area(rlo, rhi) * (double)(n - nl)) / pa;
        if (c < best) {
            best = c;
            pick = mask;
        }
    }
    if (!pick)
        return n;
    for (i = 0; i < n; i++)
        if (pick >> i & 1)
            t[m++] = ref[i];
    for (i = 0, nr = m; i < n; i++)
        if (!(pick >> i & 1))
            t[nr++] = ref[i];
    memcpy(ref, t, n * sizeof *ref);
    bounds_of(ref, m, lb);
    bounds_of(ref + m, n - m, rb);
    return m;
}

/* Split ref[0 .. n) (bounds bd) at depth depth (binned on pb's workers, or here when it is
 * NULL); returns the left count m (0 < m < n), with the two sides' bounds in lb and rb, or n
 * for a leaf. */
size_t ut__bvh_split(pbin *pb, bref *ref, size_t n, int depth, const bounds *bd,
                     bounds *lb, bounds *rb)
{
    sah sp;
    size_t m;
    int axis;
    if (n <= 1)
        return n;
    if (n <= LEAF_MAX && depth < DEPTH_SAH)
        return small_split(ref, n, bd, lb, rb);
    sp.axis = -1;
    sp.cost = HUGE_VAL;
    if (depth < DEPTH_SAH) {
        bins bn;
        float s[4];
        bin_all(pb, ref, n, bd, &bn, s);
        sah_best(&bn, bd, s, &sp, lb, rb);
    }
    if (sp.axis >= 0 && (sp.cost < (double)n || n > LEAF_MAX)) {
        m = partition(ref, n, bd, &sp, lb, rb);
        if (m > 0 && m < n)
            return m;
    }
    if (n <= LEAF_MAX)
        return n;
    /* The fallback (depth >= DEPTH_SAH, or no SAH split that separates the range): split
     * at the middle slot, m = n / 2, so each such level halves the range and the tree
     * stays within DEPTH_SAH + 64 levels.  A range of at most 64 primitives is first put in
     * centroid order along its widest centroid axis (insertion sort); a longer one is split
     * in the order the levels above left it, which bounds the depth but not the quality. */
    axis = bd->chi[0] - bd->clo[0] >= bd->chi[1] - bd->clo[1]
               ? (bd->chi[0] - bd->clo[0] >= bd->chi[2] - bd->clo[2] ? 0 : 2)
               : (bd->chi[1] - bd->clo[1] >= bd->chi[2] - bd->clo[2] ? 1 : 2);
    m = n / 2;
    if (n <= 64) {
        size_t x, y;
        for (x = 1; x < n; x++)
            for (y = x; y > 0 && cen(&ref[y], axis) < cen(&ref[y - 1], axis); y--) {
                bref t = ref[y];
                ref[y] = ref[y - 1];
                ref[y - 1] = t;
            }
    }
    bounds_of(ref, m, lb);
    bounds_of(ref + m, n - m, rb);
    return m;
}

/* The references, in chunks of UT__BVH_CHUNK on the workers. */
typedef struct fill {
    const ut__rt *rt;
    bref         *ref;
    bounds       *bd;             /* per chunk: the bounds of its references */
} fill;

/* References c UT__BVH_CHUNK .. from rt->box, and their bounds (bounds_of's). */
static void ref_run(void *user, size_t c, int worker)
{
    const fill *f = user;
    const ut__rt *rt = f->rt;
    size_t i, a = c * UT__BVH_CHUNK, b = ut__bvh_chunk_end(c, rt->n_prims);
    bounds *bd = &f->bd[c];
    (void)worker;
    bounds_empty(bd);
    for (i = a; i < b; i++) {
        bref *r = &f->ref[i];
        int k;
        for (k = 0; k < 3; k++) {
            float c0;
            r->lo[k] = ut__round_down_f(rt->box[i][k]);
            r->hi[k] = ut__round_up_f(rt->box[i][3 + k]);
            c0 = cen(r, k);
            bd->lo[k] = fmin_(r->lo[k], bd->lo[k]);
            bd->hi[k] = fmax_(r->hi[k], bd->hi[k]);
            bd->clo[k] = fmin_(c0, bd->clo[k]);
            bd->chi[k] = fmax_(c0, bd->chi[k]);
        }
        r->id = (uint32_t)i;
        r->zero = 0;
    }
}

/* The references and the root's bounds (the chunks' merged in order: bounds_of's). */
ut_status ut__bvh_refs(ut__rt *rt, int threads, bref *ref, bounds *root)
{
    size_t c, chunks = ut__bvh_chunks(rt->n_prims);
    ut_status st;
    fill fl;
    int k;
    fl.rt = rt;
    fl.ref = ref;
    fl.bd = ut__alloc_array(rt->ctx, chunks, sizeof *fl.bd);
    if (!fl.bd)
        return ut__nomem(rt->ctx, "the BVH");
    st = ut__parallel_for(rt->ctx, threads, chunks, ref_run, &fl);
    bounds_empty(root);
    for (c = 0; c < chunks && st == UT_OK; c++)
        for (k = 0; k < 3; k++) {
            root->lo[k] = fmin_(fl.bd[c].lo[k], root->lo[k]);
            root->hi[k] = fmax_(fl.bd[c].hi[k], root->hi[k]);
            root->clo[k] = fmin_(fl.bd[c].clo[k], root->clo[k]);
            root->chi[k] = fmax_(fl.bd[c].chi[k], root->chi[k]);
        }
    ut__free(rt->ctx, fl.bd);
    return st;
}
