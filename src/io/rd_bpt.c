/* src/io/rd_bpt.c: Bezier patch files (docs/formats.md, ".bpt"): a patch count, then per
 * patch a degree line "du dv" (1..7 each) and (du+1)*(dv+1) control points "x y z", row
 * by row (du+1 rows of dv+1 points, the layout of the classic teapot.bpt).  Whitespace-
 * separated, as fscanf-based readers take it; nothing may follow the last patch.  All
 * patches become one UT__OBJ_PATCHES object; the count is only checked, never trusted for
 * allocation beyond what the file holds. */
#include "io.h"
#include <limits.h>
#include <math.h>
#include <string.h>



static ut_status read_patches(ut__lex *lx, ut__patch_set *ps)
{
    ut_context *ctx = lx->ctx;
    size_t cap_du = 0, cap_dv = 0, cap_first = 0, cap_cp = 0, n, i;
    long count;
    ut_status st;
    if ((st = ut__lex_count(lx, &count, "the patch count")) != UT_OK)
        return st;
    if (count < 1)
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected a patch count >= 1, found %ld", count);
    /* A patch is at least a degree line and 4 points: far more than 2 bytes. */
    if ((unsigned long)count > UT__MAX_ELEMENTS || (unsigned long)count > ut__lex_left(lx) / 2)
        return ut__lex_fail(lx, UT_ERR_RANGE, "expected a patch count the file can hold, found "
                            "%ld (%lu bytes left)", count, (unsigned long)ut__lex_left(lx));
    n = (size_t)count;
    for (i = 0; i < n; i++) {
        long du, dv;
        size_t k, npts;
        char what[80];
        snprintf(what, sizeof what, "the u degree of patch %lu", (unsigned long)i + 1);
        if ((st = ut__lex_long(lx, true, 1, 7, &du, what)) != UT_OK)
            return st;
        snprintf(what, sizeof what, "the v degree of patch %lu", (unsigned long)i + 1);
        if ((st = ut__lex_long(lx, true, 1, 7, &dv, what)) != UT_OK)
            return st;
        npts = (size_t)(du + 1) * (size_t)(dv + 1);
        if ((st = ut__grow(ctx, (void **)&ps->du, &cap_du, i + 1, sizeof *ps->du)) != UT_OK ||
            (st = ut__grow(ctx, (void **)&ps->dv, &cap_dv, i + 1, sizeof *ps->dv)) != UT_OK ||
            (st = ut__grow(ctx, (void **)&ps->first, &cap_first, i + 1,
                           sizeof *ps->first)) != UT_OK ||
            (st = ut__grow(ctx, (void **)&ps->cp, &cap_cp, ps->n_cp + npts,
                           sizeof *ps->cp)) != UT_OK)
            return st;
        ps->du[i] = (int)du;
        ps->dv[i] = (int)dv;
        ps->first[i] = ps->n_cp;
        for (k = 0; k < npts; k++) {
            double v[3];
            int c;
            for (c = 0; c < 3; c++) {
                snprintf(what, sizeof what, "%c of control point %lu of patch %lu", "xyz"[c],
                         (unsigned long)k + 1, (unsigned long)i + 1);
                if ((st = ut__lex_double(lx, true, &v[c], what)) != UT_OK)
                    return st;
                if (fabs(v[c]) > 3.0e38)
                    return ut__lex_fail(lx, UT_ERR_RANGE, "expected %s, found %g (beyond float "
                                        "range)", what, v[c]);
            }
            ps->cp[ps->n_cp++] = ut_v3d(v[0], v[1], v[2]);
        }
        ps->n = i + 1;
    }
    if (!ut__lex_eof(lx)) {
        char tok[48];
        ut__lex_peek(lx, true, tok, sizeof tok);
        ut__printable(tok);
        return ut__lex_fail(lx, UT_ERR_PARSE, "expected end of file after %lu patches, found "
                            "'%s'", (unsigned long)n, tok);
    }
    return UT_OK;
}

ut_status ut__read_bpt(ut__lex *lx, ut__read_state *rs)
{
    ut__object o;
    ut_status st;
    memset(&o, 0, sizeof o);
    o.kind = UT__OBJ_PATCHES;
    o.material = rs->material;
    o.xf = rs->xf;
    if ((st = read_patches(lx, &o.patches)) == UT_OK)
        st = ut__scene_push(rs->sc, &o);
    if (st != UT_OK)
        ut__object_release(lx->ctx, &o);
    return st;
}
