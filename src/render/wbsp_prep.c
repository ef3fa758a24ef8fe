/* src/render/wbsp_prep.c: --visibility bsp in world space.  The vertex stage's triangles are
 * captured in world space (positions, corner normals, uvs, vertex colours, material), one BSP
 * tree (src/geom/wbsp.c; kept on the context across renders, wbsp_keep.c) is built over them,
 * and its pieces go back to front from the viewer through the vertex stage again, each
 * corner's attributes interpolated from its barycentric weights in the source triangle;
 * clipping and projection follow the walk.  Serial: the drawing order is the walk's. */
#include "render_impl.h"
#include "../geom/wbsp.h"

typedef struct wcap_tri {
    ut_vec3d      w[3], vn[3];
    ut_vec2f      uv[3];
    ut_vec3f      vcol[3], front, back;
    const double *m;
    int           material;
    bool          has_n, has_uv, has_vcol;
    bool          unit_n;         /* every corner normal is a unit vector (none was zero) */
} wcap_tri;

struct ut__wcap {
    wcap_tri *t;
    size_t    n, cap;
};

ut_status ut__wcap_begin(prep *pr)
{
    pr->wcap = ut__calloc(pr->ctx, 1, sizeof *pr->wcap);
    return pr->wcap ? UT_OK : ut__nomem(pr->ctx, "the world BSP capture");
}

void ut__wcap_free(prep *pr)
{
    if (!pr->wcap)
        return;
    ut__free(pr->ctx, pr->wcap->t);
    ut__free(pr->ctx, pr->wcap);
    pr->wcap = NULL;
}

ut_status ut__wcap_add(prep *pr, const ut_vec3d w[3], const ut_vec3d *vn, int material,
                       const double *m, ut_vec3f front, ut_vec3f back, const ut_vec2f *uv)
{
    ut__wcap *c = pr->wcap;
    wcap_tri *t;
    int k;
    ut_status st = ut__grow(pr->ctx, (void **)&c->t, &c->cap, c->n + 1, sizeof *c->t);
    if (st != UT_OK)
        return st;
    t = &c->t[c->n++];
    memset(t, 0, sizeof *t);
    t->m = m;
    t->material = material;
    t->front = front;
    t->back = back;
    t->has_n = vn != NULL;
    t->has_uv = uv != NULL;
    t->has_vcol = pr->vcol != NULL;
    t->unit_n = true;
    for (k = 0; k < 3; k++) {
        t->w[k] = w[k];
        if (vn) {             /* as the vertex stage does at a corner */
            t->vn[k] = ut__v3_normalize(vn[k]);
            if (t->vn[k].x == 0 && t->vn[k].y == 0 && t->vn[k].z == 0) {
                t->vn[k] = vn[k];
                t->unit_n = false;
            }
        }
        if (uv)
            t->uv[k] = uv[k];
        if (pr->vcol)
            t->vcol[k] = pr->vcol[k];
    }
    return UT_OK;
}

/* Piece q of source t through the vertex stage, its corners' attributes from the weights. */
static ut_status emit_piece(prep *pr, const wcap_tri *t, const ut__wbsp_piece *q)
{
    ut_vec3d w[3], vn[3];
    ut_vec2f uv[3];
    ut_vec3f vcol[3];
    int k, j;
    ut_status st;
    for (k = 0; k < 3; k++) {
        const double *b = q->w[k];
        /* from the source corners (a source corner comes back exactly) */
        w[k] = ut__v3_add(t->w[0], ut__v3_add(ut__v3_scale(ut__v3_sub(t->w[1], t->w[0]), b[1]),
                                              ut__v3_scale(ut__v3_sub(t->w[2], t->w[0]), b[2])));
        vn[k] = ut__v3(0, 0, 0);
        uv[k].x = uv[k].y = 0;
        vcol[k].x = vcol[k].y = vcol[k].z = 0;
        for (j = 0; j < 3; j++) {
            vn[k] = ut__v3_add(vn[k], ut__v3_scale(t->vn[j], b[j]));
            uv[k].x += (float)(b[j] * t->uv[j].x);
            uv[k].y += (float)(b[j] * t->uv[j].y);
            vcol[k].x += (float)(b[j] * t->vcol[j].x);
            vcol[k].y += (float)(b[j] * t->vcol[j].y);
            vcol[k].z += (float)(b[j] * t->vcol[j].z);
        }
    }
    pr->vcol = t->has_vcol ? vcol : NULL;
    pr->face_w = t->w;
    pr->vn_raw = t->unit_n;
    st = ut__emit_world_tri(pr, w, t->has_n ? vn : NULL, t->material, t->m, t->front, t->back,
                            t->has_uv ? uv : NULL);
    pr->vcol = NULL;
    pr->face_w = NULL;
    pr->vn_raw = false;
    return st;
}

/* o: the centre of the captured triangles' box (finite corners only; 0 when none): the tree
 * is built around it, so its on-plane tolerance scales with the scene's extent, not with its
 * distance from the world origin. */
static void centre_of(const ut__wcap *c, double o[3])
{
    double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
    size_t i;
    int k, a;
    for (i = 0; i < c->n; i++)
        for (k = 0; k < 3; k++) {
            const double p[3] = { c->t[i].w[k].x, c->t[i].w[k].y, c->t[i].w[k].z };
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
                continue;
            for (a = 0; a < 3; a++) {
                lo[a] = p[a] < lo[a] ? p[a] : lo[a];
                hi[a] = p[a] > hi[a] ? p[a] : hi[a];
            }
        }
    for (a = 0; a < 3; a++)
        o[a] = lo[a] <= hi[a] ? 0.5 * lo[a] + 0.5 * hi[a] : 0;
}

/* Source triangle t through the vertex stage as it is. */
static ut_status emit_source(prep *pr, const wcap_tri *t)
{
    ut_status st;
    pr->vcol = t->has_vcol ? t->vcol : NULL;
    st = ut__emit_world_tri(pr, t->w, t->has_n ? t->vn : NULL, t->material, t->m, t->front,
                            t->back, t->has_uv ? t->uv : NULL);
    pr->vcol = NULL;
    return st;
}

ut_status ut__wcap_finish(prep *pr)
{
    ut__wcap *c = pr->wcap;
    double (*tri)[3][3] = NULL;
    size_t *order = NULL, i;
    const ut__wbsp *b = NULL;
    ut__wbsp_stats bs;
    double v[3], o[3], t0 = ut__now_ms();
    bool reused;
    ut_status st;
    int k;
    pr->wcap = NULL;                     /* the pieces are emitted, not captured */
    if (c->n && !(tri = ut__calloc(pr->ctx, c->n, sizeof *tri))) {
        st = ut__nomem(pr->ctx, "the world BSP triangles");
        goto done;
    }
    centre_of(c, o);
    for (i = 0; i < c->n; i++)
        for (k = 0; k < 3; k++) {
            tri[i][k][0] = c->t[i].w[k].x - o[0];
            tri[i][k][1] = c->t[i].w[k].y - o[1];
            tri[i][k][2] = c->t[i].w[k].z - o[2];
        }
    st = ut__wbsp_get(pr->ctx, &tri, c->n, &b, &reused);   /* kept across renders */
    if (st == UT_ERR_RANGE) {            /* over the split bound: the screen-space tree */
        if (pr->ctx->log_fn)
            pr->ctx->log_fn(pr->ctx->log_user,
                            "bsp: world split limit reached, using the screen-space tree");
        pr->wbsp_screen = true;
        for (i = 0, st = UT_OK; i < c->n && st == UT_OK; i++)
            st = emit_source(pr, &c->t[i]);
        goto done;
    }
    if (st != UT_OK)
        goto done;
    ut__wbsp_stats_get(b, &bs);
    pr->counts->bsp_build_ms += ut__now_ms() - t0;
    pr->counts->bsp_builds += !reused;
    pr->counts->bsp_reused += reused;
    pr->counts->bsp_nodes = bs.nodes;
    pr->counts->bsp_splits = bs.splits;
    pr->counts->bsp_pieces = bs.pieces;
    pr->counts->bsp_depth = bs.depth;
    if (bs.pieces && !(order = ut__calloc(pr->ctx, bs.pieces, sizeof *order))) {
        st = ut__nomem(pr->ctx, "the world BSP order");
        goto done;
    }
    v[0] = pr->ortho ? pr->view_dir.x : pr->eye.x - o[0];
    v[1] = pr->ortho ? pr->view_dir.y : pr->eye.y - o[1];
    v[2] = pr->ortho ? pr->view_dir.z : pr->eye.z - o[2];
    if ((st = ut__wbsp_order(pr->ctx, b, pr->ortho, v, order)) != UT_OK)
        goto done;
    for (i = 0; i < bs.pieces && st == UT_OK; i++) {
        const ut__wbsp_piece *q = ut__wbsp_piece_at(b, order[i]);
        st = emit_piece(pr, &c->t[q->src], q);
    }
done:
    ut__free(pr->ctx, order);
    ut__free(pr->ctx, tri);              /* NULL when the keep took it */
    ut__wbsp_release(pr->ctx, b);
    pr->wcap = c;
    ut__wcap_free(pr);
    return st;
}
