/* src/ray/bvh_walk.h: the BVH walks (closest hit, any hit), included by bvh.c once per slab
 * test: WALK_FN(name) names them, WALK_ATTR gives their target, WALK_SRAY, WALK_SRAY_INIT
 * and WALK_SLAB4 are the ray's form and the four-children test (bvh.c), which all compute
 * the same numbers; the visits, hits and counts are therefore the same.  Never installed. */

/* Closest hit: of the children entered, the nearest (ties: the lower slot) is gone on into
 * at once and the others wait, the farthest deepest, so they are popped nearest first: the
 * order of pushing them all sorted and popping.  Any hit: the lowest slot entered is gone
 * into and the others wait in slot order.  A quad costs one box test per child it has, in
 * node_tests (and the root's box one).  A quad leaves at most 3 entries waiting, and a
 * walk passes through at most DEPTH_SAH + 64 quads (each spans one binary level or more):
 * under STACK. */
WALK_ATTR static bool WALK_FN(closest)(const ut__tctx *tc, const ut__ray *r, ut__hit *h)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    bool hit = false;
    WALK_SRAY s;
    if (!bvh_start(tc, r, h->t, &ref, &count))
        return false;
    WALK_SRAY_INIT(&s, r);
    for (;;) {
        if (count) {
            hit |= rt->leaf_f ? ut__leaf_hit_f(tc, rt->leaf_f + ref, count, r, h)
                              : ut__leaf_hit(tc, rt->leaf + ref, count, r, h);
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += (size_t)ut__quad_children(q);
            mask = WALK_SLAB4(q, &s, r, h->t, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp].count = q->count[c];         \
                     stack[sp++].near = t[c]; PREFETCH_NODE(rt, q->ref[c], q->count[c]); \
                   } while (0)
#define TWO(a, b) do { if (t[a] <= t[b]) { WAIT(b); TAKE(a); } else { WAIT(a); TAKE(b); } \
                     } while (0)
            UT__QUAD_CLOSEST_SWITCH(mask, t)          /* isect.h: the visiting order */
#undef TWO
#undef TAKE
#undef WAIT
        }
        do {        /* a node entered beyond the best hit found since its push is pruned */
            if (sp == 0) {
                tc->cnt->node_tests += nt;
                return hit;
            }
            sp--;
        } while (stack[sp].near > h->t);
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}

WALK_ATTR static bool WALK_FN(any)(const ut__tctx *tc, const ut__ray *r)
{
    const ut__rt *rt = tc->rt;
    const ut__bvh_quad *quads = rt->bvh4;
    entry stack[STACK];
    uint32_t ref, count;
    int sp = 0;
    size_t nt = 1;
    WALK_SRAY s;
    if (!bvh_start(tc, r, r->tmax, &ref, &count))
        return false;
    WALK_SRAY_INIT(&s, r);
    for (;;) {
        if (count) {
            if (rt->leaf_f ? ut__leaf_any_f(tc, rt->leaf_f + ref, count, r)
                           : ut__leaf_any(tc, rt->leaf + ref, count, r)) {
                tc->cnt->node_tests += nt;
                return true;
            }
        } else {
            const ut__bvh_quad *q = &quads[ref];
            double t[4];
            int mask;
            nt += (size_t)ut__quad_children(q);
            mask = WALK_SLAB4(q, &s, r, r->tmax, t);
#define TAKE(c) do { ref = q->ref[c]; count = q->count[c]; } while (0)
#define WAIT(c) do { stack[sp].ref = q->ref[c]; stack[sp++].count = q->count[c]; } while (0)
            UT__QUAD_ANY_SWITCH(mask)
#undef TAKE
#undef WAIT
        }
        if (sp == 0) {
            tc->cnt->node_tests += nt;
            return false;
        }
        sp--;
        ref = stack[sp].ref;
        count = stack[sp].count;
    }
}
