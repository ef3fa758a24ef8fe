/* src/render/prepare.c: a whole scene through the vertex stage: tessellation per object,
 * then its triangles in chunks on the pool, each chunk into its own part of one kept block,
 * copied into place in scene order so that the result does not depend on the thread count;
 * serial where one edge set is shared (wire, hidden), on one thread, and under immediate
 * drawing, where each block of triangles is drawn while it is in the cache. */
#include "render_impl.h"

#define PREP_CHUNK 8192

/* Kept across renders (ut__keep_*): the prepared triangles, and the chunks' arrays. */
static const ut__keep_tag keep_tris = { "prepared triangles" };
static const ut__keep_tag keep_chunks = { "prepared triangles' chunks" };
#define BOX_BLOCK 2048          /* triangles prepared, then boxed while in the cache */
#define IMM_BLOCK 64            /* triangles prepared, then drawn (immediate drawing): their
                                   records (10.5 KB) stay in L1 from the vertex stage to the
                                   setup */

/* The boxes of tris[n_boxed .. n_tris) (pr->boxes grown to hold them). */
static ut_status box_new(prep *pr)
{
    ut_status st;
    if (!pr->want_boxes || pr->n_boxed == pr->n_tris)
        return UT_OK;
    if ((st = ut__grow(pr->ctx, (void **)&pr->boxes, &pr->cap_boxes, 4 * pr->n_tris,
                       sizeof *pr->boxes)) != UT_OK)
        return st;
    ut__raster_boxes(pr->tris + pr->n_boxed, pr->n_tris - pr->n_boxed, pr->o.width,
                     pr->o.height, pr->o.raster.supersample, pr->boxes + 4 * pr->n_boxed);
    pr->n_boxed = pr->n_tris;
    return UT_OK;
}

/* Immediate drawing: tris[0 .. n_tris) drawn now, then dropped. */
static void imm_flush(prep *pr)
{
    ut__raster_imm_draw(pr->imm, pr->tris, pr->n_tris);
    pr->n_imm += pr->n_tris;
    pr->n_tris = 0;
}

typedef struct prep_work {
    const ut__object *o;
    const ut__tess   *t;          /* NULL: the mesh itself */
    size_t            a, b;
    ut_vec3d          box[2];     /* the uv map's box */
    bool              mapped;
    ut__rtri         *tris;       /* fixed capacity, in the main thread's block */
    size_t            n_tris, cap;
    bool              own;        /* tris its own allocation (an overflow redone) */
    ut__prep_counts   counts;     /* the vertex stage's counters */
    size_t            dst;        /* where its triangles go in pr->tris */
    ut_status         status;
    bool              overflow;
} prep_work;

typedef struct prep_job {
    const prep *pr;
    prep_work  *w;
    cc_slot    *cc;            /* threads x CC_SLOTS, or NULL */
} prep_job;

static void prep_chunk(void *user, size_t i, int worker)
{
    prep_job *j = user;
    prep_work *w = &j->w[i];
    prep local = *j->pr;
    local.tris = w->tris;
    local.n_tris = 0;
    local.cap_tris = w->cap;
    local.fixed_cap = true;
    local.overflow = false;
    local.counts = &w->counts;
    local.cc = j->cc ? j->cc + (size_t)worker * CC_SLOTS : NULL;
    w->status = ut__prep_range(&local, w->o, w->t, w->a, w->b, w->mapped ? w->box : NULL);
    w->n_tris = local.n_tris;
    w->overflow = local.overflow;
}

static void place_chunk(void *user, size_t i, int worker)
{
    prep_job *j = user;
    const prep_work *w = &j->w[i];
    (void)worker;
    if (w->n_tris)
        memcpy(j->pr->tris + w->dst, w->tris, w->n_tris * sizeof *w->tris);
}

static void add_counts(ut__prep_counts *to, const ut__prep_counts *from)
{
    to->triangles_in += from->triangles_in;
    to->clipped_away += from->clipped_away;
    to->split += from->split;
    to->corners_reused += from->corners_reused;
    to->culled += from->culled;
}

/* Object o's tessellation into *t: spheres, cones and quadrics at fixed resolutions,
 * patches uniform (--tess) or adaptive (--tol, else a tenth of a pixel); curves emit their
 * lines here in wire and hidden modes (prepared serially) and draw nothing in the others. */
static ut_status tessellate(prep *pr, const ut__object *o, ut__tess *t)
{
    switch (o->kind) {
    case UT__OBJ_SPHERE:
        return ut__tess_sphere(pr->ctx, o->centre, o->radius, 32, t);
    case UT__OBJ_CONE:
        return ut__tess_cone(pr->ctx, o->base, o->base_radius, o->apex, o->apex_radius, 32, t);
    case UT__OBJ_PATCHES:
        if (pr->o.tess.n > 0)
            return ut__tess_patches(pr->ctx, &o->patches, pr->o.tess.n, t);
        return ut__tess_patches_tol(pr->ctx, &o->patches,
                                    pr->o.tess.tol > 0
                                        ? pr->o.tess.tol
                                        : ut__tess_screen_tol(o, &pr->cam, pr->o.height),
                                    t);
    case UT__OBJ_QUADRIC:
        return ut__tess_object(pr->ctx, o, 32, t);
    case UT__OBJ_CURVE:
        return pr->f->edges ? ut__emit_curve(pr, o) : UT_OK;
    case UT__OBJ_MESH:
        break;
    }
    return UT_OK;
}

/* Object i's n triangles straight into pr->tris, BOX_BLOCK at a time (boxed), or under
 * immediate drawing IMM_BLOCK at a time (drawn), while they are in the cache. */
static ut_status prep_serial(prep *pr, size_t i, const ut__object *o, const ut__tess *ot,
                             size_t n, const ut_vec3d *box)
{
    size_t blk = pr->imm ? IMM_BLOCK : BOX_BLOCK;
    size_t m = pr->imm ? (n < blk ? n : blk) : n, a;
    ut_status st;
    /* room for all (or a block), most triangles staying one */
    if ((st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris, pr->n_tris + m + m / 8 + 16,
                       sizeof *pr->tris)) != UT_OK)
        return st;
    for (a = 0; a < n; a += blk) {
        size_t b = a + blk < n ? a + blk : n;
        if ((st = ut__prep_range(pr, o, ot, a, b, box)) != UT_OK)
            return st;
        if (!pr->imm) {
            if ((st = box_new(pr)) != UT_OK)
                return st;
            continue;
        }
        imm_flush(pr);
        if (pr->o.progress.fn && (b / BOX_BLOCK != a / BOX_BLOCK || b == n))
            /* objects done, and this one's share, at most once a BOX_BLOCK */
            pr->o.progress.fn(pr->o.progress.user,
                              ((double)i + (double)b / (double)n) / (double)pr->sc->n_objects);
    }
    return UT_OK;
}

/* Object o's n triangles as chunks of PREP_CHUNK appended to *work; *need grows by their
 * capacities. */
static ut_status add_chunks(prep *pr, const ut__object *o, const ut__tess *ot, size_t n,
                            const ut_vec3d *box, prep_work **work, size_t *n_work,
                            size_t *cap_work, size_t *need)
{
    size_t a;
    ut_status st;
    for (a = 0; a < n; a += PREP_CHUNK) {
        prep_work *w;
        if ((st = ut__grow(pr->ctx, (void **)work, cap_work, *n_work + 1, sizeof **work)) !=
            UT_OK)
            return st;
        w = &(*work)[(*n_work)++];
        memset(w, 0, sizeof *w);
        w->o = o;
        w->t = ot;
        w->mapped = box != NULL;
        if (box) {
            w->box[0] = box[0];
            w->box[1] = box[1];
        }
        w->a = a;
        w->b = a + PREP_CHUNK < n ? a + PREP_CHUNK : n;
        /* most triangles stay one triangle; a clipped one becomes up to 7 */
        w->cap = (w->b - w->a) + (w->b - w->a) / 4 + 16;
        *need += w->cap;
    }
    return UT_OK;
}

/* n corner cache slots, zeroed (every slot unused), on a CC_ALIGN boundary (each slot
 * its own three cache lines) inside the allocation *raw (what is freed); NULL if none. */
static cc_slot *cc_new(ut_context *ctx, size_t n, void **raw)
{
    char *p = ut__calloc(ctx, n * sizeof(cc_slot) + CC_ALIGN, 1);
    *raw = p;
    return p ? (cc_slot *)(void *)(p + (CC_ALIGN - (uintptr_t)p % CC_ALIGN) % CC_ALIGN) : NULL;
}

/* The chunks on the pool, each into its part of one kept block (keep_chunks) with a corner
 * cache per worker when use_cc; those that overflowed their part redone here, growing as
 * needed; then all copied into pr->tris in order, in parallel too. */
static ut_status run_chunks(prep *pr, prep_work *work, size_t n_work, size_t need, bool use_cc)
{
    ut__rtri *block;
    cc_slot *cc = NULL;
    void *cc_raw = NULL;
    prep_job job;
    size_t i, at = 0, total = 0;
    ut_status st = UT_OK;
    /* workers beyond the chunks would idle: as many threads as chunks, at most */
    int nth = (size_t)pr->o.threads < n_work ? pr->o.threads : (int)n_work;
    if (need > (size_t)-1 / sizeof *block ||
        !(block = ut__keep_arena(pr->ctx, &keep_chunks, need * sizeof *block)))
        return ut__nomem(pr->ctx, "prepared triangles");
    for (i = 0; i < n_work; i++) {
        work[i].tris = block + at;
        at += work[i].cap;
    }
    if (use_cc && !(cc = cc_new(pr->ctx, (size_t)nth * CC_SLOTS, &cc_raw)))
        return ut__nomem(pr->ctx, "the corner cache");
    job.pr = pr;
    job.w = work;
    job.cc = cc;
    st = ut__parallel_for(pr->ctx, nth, n_work, prep_chunk, &job);
    for (i = 0; i < n_work && st == UT_OK; i++) {
        prep_work *w = &work[i];
        if (w->overflow) {
            prep local = *pr;
            local.tris = NULL;
            local.n_tris = local.cap_tris = 0;
            memset(&w->counts, 0, sizeof w->counts);
            local.counts = &w->counts;
            w->status = ut__prep_range(&local, w->o, w->t, w->a, w->b, w->mapped ? w->box : NULL);
            w->tris = local.tris;
            w->own = true;
            w->n_tris = local.n_tris;
        }
        if (w->status != UT_OK)
            st = w->status;
        total += w->n_tris;
    }
    if (st == UT_OK)
        st = ut__grow(pr->ctx, (void **)&pr->tris, &pr->cap_tris, pr->n_tris + total,
                      sizeof *pr->tris);
    for (i = 0; i < n_work && st == UT_OK; i++) {
        work[i].dst = pr->n_tris;
        pr->n_tris += work[i].n_tris;
        add_counts(pr->counts, &work[i].counts);
    }
    if (st == UT_OK)
        st = ut__parallel_for(pr->ctx, pr->o.threads, n_work, place_chunk, &job);
    ut__free(pr->ctx, cc_raw);
    return st;
}

/* Every object's triangles into pr->tris, in scene order.  Wire and hidden modes (one shared
 * edge set) and one-thread renders run on the calling thread, straight into pr->tris; the
 * others in chunks on the pool, then copied into place in order, so the result does not
 * depend on the thread count. */
ut_status ut__prep_scene(prep *pr)
{
    const ut_scene *sc = pr->sc;
    ut__tess *tess;
    cc_slot *cc = NULL;
    void *cc_raw = NULL;
    prep_work *work = NULL;
    size_t n_work = 0, cap_work = 0, i, need = 0;
    ut_status st = UT_OK;
    bool serial_edges = pr->o.mode == UT_MODE_WIRE || pr->o.mode == UT_MODE_HIDDEN;
    bool serial = serial_edges || pr->o.threads <= 1 || pr->f->wbsp, use_cc;
    tess = ut__calloc(pr->ctx, sc->n_objects ? sc->n_objects : 1, sizeof *tess);
    if (!tess)
        return ut__nomem(pr->ctx, "tessellations");
    /* the triangle array of the last render, kept (ut__keep_give in ut__prep_free) */
    if (!pr->tris) {
        size_t bytes;
        pr->tris = ut__keep_take(pr->ctx, &keep_tris, &bytes);
        pr->cap_tris = bytes / sizeof *pr->tris;
    }
    /* boxes at emit time on the serial path only: on the pool the raster's box pass runs in
     * parallel anyway, and a box array per chunk there would change the allocator's choices
     * so that every frame faults in fresh pages */
    pr->want_boxes &= serial;
    /* the corner caches, one per thread (workers may not allocate: run_chunks makes one per
     * worker that runs); not for textures (corners there carry uvs too) nor the edge modes */
    use_cc = pr->f->corner_cache && !ut__test_off(pr->ctx, "corner-cache");
    if (use_cc && serial && !(cc = cc_new(pr->ctx, CC_SLOTS, &cc_raw))) {
        ut__free(pr->ctx, tess);
        return ut__nomem(pr->ctx, "the corner cache");
    }
    pr->cc = cc;
    if (pr->f->wbsp)
        st = ut__wcap_begin(pr);
    for (i = 0; i < sc->n_objects && st == UT_OK; i++) {
        const ut__object *o = &sc->objects[i];
        const ut__tess *ot = o->kind == UT__OBJ_MESH ? NULL : &tess[i];
        ut_vec3d box[2] = { { 0, 0, 0 }, { 0, 0, 0 } };
        size_t n;
        bool mapped;
        if ((st = tessellate(pr, o, &tess[i])) != UT_OK)
            break;
        n = o->kind == UT__OBJ_MESH ? o->mesh->n_tris : tess[i].n_tris;
        mapped = ut__map_box(pr, o, ot, box);
        st = serial ? prep_serial(pr, i, o, ot, n, mapped ? box : NULL)
                    : add_chunks(pr, o, ot, n, mapped ? box : NULL, &work, &n_work, &cap_work,
                                 &need);
    }
    if (st == UT_OK && n_work)
        st = run_chunks(pr, work, n_work, need, use_cc);
    if (st == UT_OK && pr->wcap)
        st = ut__wcap_finish(pr);
    ut__wcap_free(pr);
    if (st == UT_OK && pr->imm)
        imm_flush(pr);
    else if (st == UT_OK)
        st = box_new(pr);                /* any left (curves) */
    for (i = 0; i < n_work; i++)
        if (work[i].own)
            ut__free(pr->ctx, work[i].tris);
    ut__free(pr->ctx, work);
    ut__free(pr->ctx, cc_raw);
    pr->cc = NULL;
    for (i = 0; i < sc->n_objects; i++)
        ut__tess_free(&tess[i]);
    ut__free(pr->ctx, tess);
    return st;
}

void ut__prep_free(prep *pr)
{
    ut__keep_give(pr->ctx, &keep_tris, pr->tris, pr->cap_tris * sizeof *pr->tris);
    ut__free(pr->ctx, pr->boxes);
    ut__free(pr->ctx, pr->lines);
    ut__free(pr->ctx, pr->vec);
    ut__appel_free(pr);
    pr->vec = NULL;
    ut__free(pr->ctx, pr->edges.keys);
    ut__free(pr->ctx, pr->edges.used);
    pr->tris = NULL;
    pr->boxes = NULL;
    pr->lines = NULL;
    pr->edges.keys = NULL;
    pr->edges.used = NULL;
}
