/* src/ray/bvh_build.c: the bounding volume hierarchy's build, top-down with the surface area
 * heuristic over 16 centroid bins per axis (Wald 2007), depth-first node order (left child
 * next to its parent).  A range of at most LEAF_MAX references tries every split; a larger
 * one costs one pass over its references (box and index, contiguous: the three axes binned
 * at once) and one partition pass, which also gives the children's centroid boxes; their
 * boxes are the unions of their bins.  The top levels are split on the calling thread
 * (large ranges binned in fixed chunks on the workers); the subtrees below (from depth 4,
 * or of at most 8192 references) are built on the context's workers into slots fixed by
 * their ranges, then compacted in depth-first order: the same tree, byte for byte,
 * whatever the thread count.  References and node boxes are the primitives' padded boxes
 * rounded outwards to float (32-byte references and nodes).  The binary tree is then
 * collapsed into the 4-wide one that is walked and the leaf slots are filled
 * (bvh_slots.c). */
#include "ray.h"
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

#define BINS 16
#define LEAF_MAX 4
#define DEPTH_SAH UT__BVH_DEPTH_SAH  /* from this depth on: middle splits (isect.h) */

static const ut__keep_tag keep_scratch = { "the BVH build's scratch" };

/* A primitive reference while building: its padded box rounded outwards to float (lo xyz,
 * hi xyz, so the union of a range's boxes is the float box of its double boxes rounded
 * outwards, the node's box) and its index.  32 bytes; the lane after lo holds the index's
 * bits (masked off before any arithmetic), the lane after hi is 0.  The references of a
 * node's range are contiguous, so a pass over a node reads them in order. */
typedef struct bref {
    float    lo[3];
    uint32_t id;
    float    hi[3];
    float    zero;
} bref;

/* A range's box and the box of its centroids (lanes x y z and an unused one).  A centroid
 * is 0.5f (lo + hi) per axis in float, always computed the same way. */
typedef struct bounds {
    float lo[4], hi[4], clo[4], chi[4];
} bounds;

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

/* Per axis and bin: the count and the union of the boxes (lanes x y z and an unused one;
 * set only where the count is not 0). */
typedef struct bins {
    float    lo[3][BINS][4], hi[3][BINS][4];
    uint32_t cnt[3][BINS];
} bins;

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
    /* odd references go to a second set (two chains of dependent updates, not one), merged
     * into bn at the end: the same unions and counts */
    const __m128 clo = _mm_loadu_ps(bd->clo), s4 = _mm_loadu_ps(s);
    bins b2, *odd = n >= 64 ? &b2 : bn;
    bins_clear(bn);
    if (odd != bn)
        bins_clear(odd);
    for (i = 0; i + 1 < n; i += 2) {
        bin_ref(bn, &ref[i], clo, s4);
        bin_ref(odd, &ref[i + 1], clo, s4);
    }
    if (i < n)
        bin_ref(bn, &ref[i], clo, s4);
    if (odd != bn)
        bins_merge(bn, &b2);
#else
    int k;
    memset(bn->cnt, 0, sizeof bn->cnt);
    for (i = 0; i < n; i++)
        for (k = 0; k < 3; k++)
            if (s[k] != 0)
                bin_grow(bn, k, bin_of(cen(&ref[i], k), bd->clo[k], s[k]), &ref[i]);
#endif
}

/* Binning a large range on the context's workers: PAR_CHUNKS fixed chunks of the range,
 * each into its own bin set, merged in chunk order (so the bins are those of one pass,
 * whatever the thread count). */
#define PAR_CHUNKS 8
#define PAR_MIN 16384             /* ranges of at least this many references */
typedef struct pbin {
    ut_context   *ctx;
    int           threads;
    ut_status     st;             /* the first failure to run on the workers */
    const bref   *ref;
    size_t        n;
    const bounds *bd;
    const float  *s;
    bins          set[PAR_CHUNKS];
} pbin;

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
static size_t split(pbin *pb, bref *ref, size_t n, int depth, const bounds *bd, bounds *lb,
                    bounds *rb)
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

/* A subtree left for the parallel phase: range [a, b) of the references, rooted at slot
 * base of the scratch nodes, at depth depth; its node count once built, and the first of
 * the depth-first slots it takes in rt->nodes. */
typedef struct task {
    size_t a, b, base, n_nodes, out;
    int    depth;
    bounds bd;
} task;

/* The build: nodes go to scratch slots laid out by range (a subtree of n references at slot
 * s takes slots s .. s + 2n - 2: its left child at s + 1, its right child at s + 2 n_left),
 * so any subtree can be built on its own; the depth-first array is compacted from them, the
 * top nodes here and each subtree on a worker into the slots its node count reserves. */
#define TASKS_MAX 64
#define TASK_DEPTH 4              /* subtrees from this depth on are built in parallel */
#define TASK_MIN 8192             /* ... and ranges of at most this many references */
typedef struct build {
    ut__rt       *rt;
    bref         *ref;
    ut__bvh_node *tmp;
    task          tasks[TASKS_MAX];
    size_t        n_tasks, n_top; /* subtrees left to the workers, nodes built here */
    size_t        run[TASKS_MAX]; /* the tasks by decreasing size (ties: in order) */
    pbin          pb;             /* the top levels' binning */
    bool          chunked;        /* large ranges binned in chunks (test switch
                                   * "chunked-bins" off: in one pass, the same bins) */
} build;

/* The subtree of references [a, b) at scratch slot base, its nodes counted into *count.
 * defer: subtrees at TASK_DEPTH or of at most TASK_MIN references are left in bd->tasks
 * instead (when there is room). */
static void build_rec(build *bd, size_t base, size_t a, size_t b, int depth,
                      const bounds *nb, bool defer, size_t *count)
{
    ut__bvh_node *nd = &bd->tmp[base];
    bounds lb, rb;
    size_t m;
    if (defer && (depth >= TASK_DEPTH || b - a <= TASK_MIN) && bd->n_tasks < TASKS_MAX) {
        task *t = &bd->tasks[bd->n_tasks++];
        t->a = a;
        t->b = b;
        t->base = base;
        t->depth = depth;
        t->bd = *nb;
        t->n_nodes = 0;
        return;
    }
    (*count)++;
    memcpy(nd->lo, nb->lo, sizeof nd->lo);
    memcpy(nd->hi, nb->hi, sizeof nd->hi);
    m = split(defer && bd->chunked ? &bd->pb : NULL, bd->ref + a, b - a, depth, nb, &lb, &rb);
    if (m >= b - a) {
        nd->start = (uint32_t)a;
        nd->count = (uint32_t)(b - a);
        return;
    }
    nd->count = 0;
    nd->start = (uint32_t)(base + 2 * m);
    build_rec(bd, base + 1, a, a + m, depth + 1, &lb, defer, count);
    build_rec(bd, base + 2 * m, a + m, b, depth + 1, &rb, defer, count);
}

static void task_run(void *user, size_t i, int worker)
{
    build *bd = user;
    task *t = &bd->tasks[bd->run[i]];
    (void)worker;
    build_rec(bd, t->base, t->a, t->b, t->depth, &t->bd, false, &t->n_nodes);
}

/* bd->run: the tasks, largest range first (the workers finish together). */
static void task_order(build *bd)
{
    size_t i, j;
    for (i = 0; i < bd->n_tasks; i++) {
        size_t x = i, n = bd->tasks[i].b - bd->tasks[i].a;
        for (j = i; j > 0 && bd->tasks[bd->run[j - 1]].b - bd->tasks[bd->run[j - 1]].a < n;
             j--)
            bd->run[j] = bd->run[j - 1];
        bd->run[j] = x;
    }
}

/* Scratch slot old and its subtree into rt->nodes from *next on, depth first.  top: the
 * nodes built on the calling thread, the subtrees left to the workers only given their
 * slots (*ti: the next task, in the order build_rec left them, which is depth first). */
static void compact(build *bd, size_t old, size_t *next, bool top, size_t *ti)
{
    ut__bvh_node *out = bd->rt->nodes;
    size_t me;
    if (top && *ti < bd->n_tasks && bd->tasks[*ti].base == old) {
        bd->tasks[*ti].out = *next;
        *next += bd->tasks[(*ti)++].n_nodes;
        return;
    }
    me = (*next)++;
    out[me] = bd->tmp[old];
    if (!bd->tmp[old].count) {
        compact(bd, old + 1, next, top, ti);
        out[me].start = (uint32_t)*next;
        compact(bd, bd->tmp[old].start, next, top, ti);
    }
}

static void compact_run(void *user, size_t i, int worker)
{
    build *bd = user;
    size_t next = bd->tasks[i].out, ti = 0;
    (void)worker;
    compact(bd, bd->tasks[i].base, &next, false, &ti);
}

/* The references and the leaf order, in chunks of UT__BVH_CHUNK on the workers. */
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
    size_t i, a = c * UT__BVH_CHUNK;
    size_t b = a + UT__BVH_CHUNK < rt->n_prims ? a + UT__BVH_CHUNK : rt->n_prims;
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

static void order_run(void *user, size_t c, int worker)
{
    const fill *f = user;
    size_t i, a = c * UT__BVH_CHUNK, n = f->rt->n_prims;
    size_t b = a + UT__BVH_CHUNK < n ? a + UT__BVH_CHUNK : n;
    (void)worker;
    for (i = a; i < b; i++)
        f->rt->order[i] = f->ref[i].id;
}

/* The capacity rt->nodes has: that of an array grown one node at a time by ut__grow (16,
 * doubled), so the reported accelerator bytes do not depend on how the nodes were made. */
static size_t node_cap(size_t n)
{
    size_t cap = 16;
    while (cap < n)
        cap *= 2;
    return cap;
}

/* The references and the root's bounds (the chunks' merged in order: bounds_of's). */
static ut_status refs_make(build *bd, int threads, bounds *root)
{
    ut__rt *rt = bd->rt;
    size_t c, chunks = ut__bvh_chunks(rt->n_prims);
    ut_status st;
    fill fl;
    int k;
    fl.rt = rt;
    fl.ref = bd->ref;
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

/* rt->nodes depth first from the scratch slots and rt->order from the references. */
static ut_status nodes_make(build *bd, int threads, size_t *cap)
{
    ut__rt *rt = bd->rt;
    size_t i, next = 0, ti = 0;
    ut_status st;
    fill fl;
    rt->n_nodes = bd->n_top;
    for (i = 0; i < bd->n_tasks; i++)
        rt->n_nodes += bd->tasks[i].n_nodes;
    *cap = node_cap(rt->n_nodes);
    rt->nodes = ut__alloc_array(rt->ctx, *cap, sizeof *rt->nodes);  /* n_nodes filled */
    if (!rt->nodes)
        return ut__nomem(rt->ctx, "the BVH");
    compact(bd, 0, &next, true, &ti);
    fl.rt = rt;
    fl.ref = bd->ref;
    fl.bd = NULL;
    st = ut__parallel_for(rt->ctx, threads, bd->n_tasks, compact_run, bd);
    if (st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, ut__bvh_chunks(rt->n_prims), order_run, &fl);
    return st;
}

ut_status ut__bvh_build(ut__rt *rt, int threads)
{
    build bd;
    bounds root;
    size_t cap = 0;
    ut_status st = UT_OK;
    double t0 = ut__now_ms(), t1;
    memset(&bd, 0, sizeof bd);
    memset(rt->phase_ms, 0, sizeof rt->phase_ms);
    bd.rt = rt;
    rt->walk_avx = ut__bvh_avx_available() && !ut__test_off(rt->ctx, "avx-walk");
    rt->packet = ut__packet_isa(rt->ctx);
    if (rt->n_prims == 0)
        return UT_OK;
    rt->order = ut__alloc_array(rt->ctx, rt->n_prims, sizeof *rt->order);
    /* one block kept across builds: the references and the scratch nodes (32 + 64 bytes a
     * primitive), later the collapse's subtrees (fewer quads than primitives) */
    if (rt->n_prims <= SIZE_MAX / sizeof(ut__bvh_quad))
        bd.ref = ut__keep_arena(rt->ctx, &keep_scratch, rt->n_prims * sizeof(ut__bvh_quad));
    if (!rt->order || !bd.ref)
        st = ut__nomem(rt->ctx, "the BVH");
    bd.tmp = (ut__bvh_node *)(void *)(bd.ref + rt->n_prims);
    if (st == UT_OK)
        st = refs_make(&bd, threads, &root);
    t1 = ut__now_ms();
    rt->phase_ms[UT__BVH_PH_REFS] = t1 - t0;
    if (st == UT_OK) {
        bd.pb.ctx = rt->ctx;
        bd.pb.threads = threads;
        bd.chunked = !ut__test_off(rt->ctx, "chunked-bins");
        build_rec(&bd, 0, 0, rt->n_prims, 0, &root, true, &bd.n_top);
        st = bd.pb.st;
        task_order(&bd);
        rt->phase_ms[UT__BVH_PH_TOP] = (t0 = ut__now_ms()) - t1;
    }
    if (bd.n_tasks && st == UT_OK)
        st = ut__parallel_for(rt->ctx, threads, bd.n_tasks, task_run, &bd);
    rt->phase_ms[UT__BVH_PH_SUBTREES] = (t1 = ut__now_ms()) - t0;
    if (st == UT_OK)
        st = nodes_make(&bd, threads, &cap);
    rt->phase_ms[UT__BVH_PH_NODES] = (t0 = ut__now_ms()) - t1;
    if (st == UT_OK)
        st = ut__bvh_quads(rt, threads, (ut__bvh_quad *)(void *)bd.ref);
    rt->phase_ms[UT__BVH_PH_QUADS] = (t1 = ut__now_ms()) - t0;
    if (st == UT_OK)
        st = ut__bvh_leaves(rt, threads);
    rt->phase_ms[UT__BVH_PH_LEAVES] = ut__now_ms() - t1;
    rt->accel_bytes = cap * sizeof *rt->nodes +
                      rt->n_prims * (sizeof *rt->order +
                                     (rt->leaf_f ? sizeof *rt->leaf_f : sizeof *rt->leaf)) +
                      rt->cap_bvh4 * sizeof *rt->bvh4;
    return st;
}
