/* src/geom/wbsp_keep.c: the world BSP kept on the context across renders (wbsp.h).  The tree
 * is a function of its input triangles alone (wbsp.c builds serially, with no option), so the
 * kept tree carries those triangles and a later request with the same bytes gets it back; the
 * walk, which depends on the view, runs per render.  One tree is kept. */
#include "wbsp.h"
#include <string.h>

typedef struct wbsp_keep {
    double   (*tri)[3][3];      /* the input the tree was built from */
    size_t     n;
    ut__wbsp  *tree;
} wbsp_keep;

static void keep_clear(ut_context *ctx, wbsp_keep *k)
{
    ut__free(ctx, k->tri);
    ut__wbsp_free(ctx, k->tree);
    k->tri = NULL;
    k->tree = NULL;
    k->n = 0;
}

static void keep_destroy(ut_context *ctx, void *state)
{
    keep_clear(ctx, state);
    ut__free(ctx, state);
}

static const ut__ext_class keep_class = { "the kept world BSP", keep_destroy };

/* The context's keep, created on first use; NULL when it cannot be had (nothing is kept). */
static wbsp_keep *keep_of(ut_context *ctx)
{
    wbsp_keep *k = ut__ext_get(ctx, &keep_class);
    if (k)
        return k;
    if (!(k = ut__calloc(ctx, 1, sizeof *k))) {
        ut__mem_refusal_forget(ctx);   /* no failure to explain: the tree is just not kept */
        return NULL;
    }
    if (ut__ext_set(ctx, &keep_class, k) != UT_OK) {   /* no slot: k is destroyed */
        ut__error_drop(ctx);
        return NULL;
    }
    return k;
}

ut_status ut__wbsp_get(ut_context *ctx, double (**tri)[3][3], size_t n, const ut__wbsp **out,
                       bool *reused)
{
    wbsp_keep *k = ut__test_off(ctx, "kept-trees") ? NULL : ut__ext_get(ctx, &keep_class);
    ut__wbsp *b = NULL;
    ut_status st;
    *out = NULL;
    *reused = false;
    if (k && k->tree && k->n == n && (n == 0 || !memcmp(k->tri, *tri, n * sizeof **tri))) {
        *out = k->tree;
        *reused = true;
        return UT_OK;
    }
    if (k)                               /* another tree: the old one goes before the build */
        keep_clear(ctx, k);
    if ((st = ut__wbsp_build(ctx, (const double (*)[3][3])*tri, n, &b)) != UT_OK)
        return st;
    *out = b;
    if (!ut__test_off(ctx, "kept-trees") && (k = keep_of(ctx)) != NULL) {
        k->tree = b;
        k->tri = *tri;
        k->n = n;
        *tri = NULL;
    }
    return UT_OK;
}

void ut__wbsp_release(ut_context *ctx, const ut__wbsp *b)
{
    const wbsp_keep *k = ut__ext_get(ctx, &keep_class);
    if (b && (!k || k->tree != b))
        ut__wbsp_free(ctx, (ut__wbsp *)b);
}

size_t ut__wbsp_kept_bytes(const ut_context *ctx)
{
    const wbsp_keep *k = ut__ext_get(ctx, &keep_class);
    return k && k->tree ? ut__wbsp_bytes(k->tree) + k->n * sizeof *k->tri : 0;
}

void ut__wbsp_kept_drop(ut_context *ctx)
{
    (void)ut__ext_set(ctx, &keep_class, NULL);
}
