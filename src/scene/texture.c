/* src/scene/texture.c: texture construction: level 0, the mip pyramid, the summed-area
 * table (conventions and precision: texture.h).  Textures are immutable once made: the
 * samplers (src/shade/texture.c) only read, so render workers share one without locks. */
#include "texture.h"
#include "../core/image_impl.h"
#include <math.h>
#include <stdio.h>
#include <string.h>


/* ---- construction ---- */

void ut__texture_free(ut__texture *t)
{
    int k;
    if (!t)
        return;
    for (k = 0; k < t->n_levels; k++)
        ut__free(t->ctx, t->level[k]);
    ut__free(t->ctx, t->sat);
    ut__free(t->ctx, t);
}

/* IEC 61966-2-1 decoding of an encoded value in [0, 1]. */
static float srgb_decode(float c)
{
    if (!(c > 0))
        return 0;
    if (c >= 1)
        return 1;
    return c <= 0.04045f ? c / 12.92f : (float)pow((c + 0.055) / 1.055, 2.4);
}

/* Level storage for img: its pixels as linear floats (sRGB-decoded when asked; non-finite
 * values become 0, so no NaN can reach a pixel). */
static float *load_level(ut_context *ctx, const ut_image *img, bool srgb)
{
    int w = ut_image_width(img), h = ut_image_height(img), y;
    size_t i, n = (size_t)w * 4;
    float *p = ut__calloc(ctx, (size_t)w * (size_t)h, 4 * sizeof(float));
    if (!p)
        return NULL;
    for (y = 0; y < h; y++) {
        float *row = p + (size_t)y * n;
        ut__image_row_rgba(img, y, row);
        for (i = 0; i < n; i++) {
            if (!isfinite(row[i]))
                row[i] = 0;
            else if (srgb && i % 4 != 3)
                row[i] = srgb_decode(row[i]);
        }
    }
    return p;
}

/* 1-D box filter of n_src RGBA values (stride src_step floats) into n_dst <= n_src values:
 * destination i is the mean of the source over [i r, (i + 1) r), r = n_src / n_dst, with the
 * texels cut by the interval's ends weighted by their overlap (r = 2: the plain pair mean). */
static void box_1d(const float *src, size_t src_step, int n_src, float *dst, size_t dst_step,
                   int n_dst)
{
    double r = (double)n_src / n_dst;
    int i, k, c;
    for (i = 0; i < n_dst; i++) {
        double lo = i * r, hi = (i + 1) * r, acc[4] = { 0, 0, 0, 0 };
        int k0 = (int)floor(lo), k1 = (int)ceil(hi);
        if (k1 > n_src)
            k1 = n_src;
        for (k = k0; k < k1; k++) {
            double wt = fmin(hi, k + 1.0) - fmax(lo, (double)k);
            for (c = 0; c < 4; c++)
                acc[c] += wt * src[(size_t)k * src_step + (size_t)c];
        }
        for (c = 0; c < 4; c++)
            dst[(size_t)i * dst_step + (size_t)c] = (float)(acc[c] / (hi - lo));
    }
}

/* Level k from level k - 1: rows then columns (the box filter is separable). */
static ut_status build_level(ut__texture *t, int k)
{
    int sw = t->w[k - 1], sh = t->h[k - 1], dw = t->w[k], dh = t->h[k], x, y;
    const float *src = t->level[k - 1];
    float *tmp = ut__calloc(t->ctx, (size_t)dw * (size_t)sh, 4 * sizeof(float));
    float *dst = ut__calloc(t->ctx, (size_t)dw * (size_t)dh, 4 * sizeof(float));
    if (!tmp || !dst) {
        ut__free(t->ctx, tmp);
        ut__free(t->ctx, dst);
        return ut__nomem(t->ctx, "a texture mip level");
    }
    for (y = 0; y < sh; y++)
        box_1d(src + (size_t)y * sw * 4, 4, sw, tmp + (size_t)y * dw * 4, 4, dw);
    for (x = 0; x < dw; x++)
        box_1d(tmp + (size_t)x * 4, (size_t)dw * 4, sh, dst + (size_t)x * 4, (size_t)dw * 4, dh);
    ut__free(t->ctx, tmp);
    t->level[k] = dst;
    t->bytes += (size_t)dw * dh * 4 * sizeof(float);
    return UT_OK;
}

/* S(i, j) = the sum of texels x < i, y < j of level 0, in double. */
static ut_status build_sat(ut__texture *t)
{
    int W = t->w[0], H = t->h[0], i, j, c;
    size_t sw = (size_t)W + 1;
    const float *p = t->level[0];
    double *s = ut__calloc(t->ctx, sw * ((size_t)H + 1), 4 * sizeof(double));
    if (!s)
        return ut__nomem(t->ctx, "a texture summed-area table");
    for (j = 0; j < H; j++) {
        double row[4] = { 0, 0, 0, 0 };
        for (i = 0; i < W; i++)
            for (c = 0; c < 4; c++) {
                row[c] += p[4 * ((size_t)j * W + i) + c];
                s[4 * ((j + 1) * sw + i + 1) + c] = s[4 * (j * sw + i + 1) + c] + row[c];
            }
    }
    t->sat = s;
    t->bytes += sw * ((size_t)H + 1) * 4 * sizeof(double);
    return UT_OK;
}

static ut_status check_opts(ut_context *ctx, const ut_texture_opts *o)
{
    if (o && (o->filter < UT_TEX_FILTER_DEFAULT || o->filter > UT_TEX_FILTER_AREA))
        return ut__fail(ctx, UT_ERR_RANGE, "texture: filter %d is not a ut_tex_filter",
                        (int)o->filter);
    if (o && (o->wrap < UT_TEX_WRAP_DEFAULT || o->wrap > UT_TEX_WRAP_CLAMP))
        return ut__fail(ctx, UT_ERR_RANGE, "texture: wrap %d is not a ut_tex_wrap", (int)o->wrap);
    return UT_OK;
}

ut_status ut__texture_create_levels(ut_context *ctx, const ut_image *const *levels, int n,
                                    const ut_texture_opts *o, ut__texture **out)
{
    ut__texture *t;
    ut_status st;
    int k, W, H;
    bool srgb = o && o->srgb;
    if (!out)
        return UT_ERR_ARG;
    *out = NULL;
    if (!ctx)
        return UT_ERR_ARG;
    if (!levels || n < 1 || !levels[0])
        return ut__fail(ctx, UT_ERR_ARG, "texture: no image");
    if ((st = check_opts(ctx, o)) != UT_OK)
        return st;
    if (!(t = ut__calloc(ctx, 1, sizeof *t)))
        return ut__nomem(ctx, "a texture");
    t->ctx = ctx;
    t->filter = o && o->filter ? o->filter : UT_TEX_FILTER_TRILINEAR;
    if (n > 1)
        t->filter = UT_TEX_FILTER_TRILINEAR;
    t->repeat = !(o && o->wrap == UT_TEX_WRAP_CLAMP);
    W = ut_image_width(levels[0]);
    H = ut_image_height(levels[0]);
    t->n_levels = 1;
    if (t->filter == UT_TEX_FILTER_TRILINEAR)
        while ((W >> t->n_levels) > 0 || (H >> t->n_levels) > 0)
            t->n_levels++;
    if (n > t->n_levels) {
        int have = t->n_levels;
        ut__texture_free(t);
        return ut__fail(ctx, UT_ERR_ARG, "texture: %d levels given, a %d x %d image has %d",
                        n, W, H, have);
    }
    {
        double bytes = 0;
        char what[96];
        for (k = 0; k < t->n_levels; k++) {
            t->w[k] = W >> k > 0 ? W >> k : 1;
            t->h[k] = H >> k > 0 ? H >> k : 1;
            bytes += (double)t->w[k] * t->h[k] * 4 * sizeof(float);
        }
        if (t->filter == UT_TEX_FILTER_AREA)     /* the summed-area table, in double */
            bytes += ((double)W + 1) * ((double)H + 1) * 4 * sizeof(double);
        snprintf(what, sizeof what, "a %d x %d texture (float texels%s)", W, H,
                 t->n_levels > 1 ? " and mipmaps" : "");
        if ((st = ut__mem_check(ctx, bytes, what)) != UT_OK) {
            ut__texture_free(t);
            return st;
        }
    }
    for (k = 0; k < t->n_levels; k++) {
        if (k < n) {
            if (!levels[k] || ut_image_width(levels[k]) != t->w[k] ||
                ut_image_height(levels[k]) != t->h[k]) {
                ut__texture_free(t);
                return ut__fail(ctx, UT_ERR_ARG, "texture: level %d must be %d x %d", k,
                                t->w[k], t->h[k]);
            }
            if (!(t->level[k] = load_level(ctx, levels[k], srgb))) {
                ut__texture_free(t);
                return ut__nomem(ctx, "texture texels");
            }
            t->bytes += (size_t)t->w[k] * t->h[k] * 4 * sizeof(float);
        } else if ((st = build_level(t, k)) != UT_OK) {
            ut__texture_free(t);
            return st;
        }
    }
    if (t->filter == UT_TEX_FILTER_AREA && (st = build_sat(t)) != UT_OK) {
        ut__texture_free(t);
        return st;
    }
    t->bytes += sizeof *t;
    *out = t;
    return UT_OK;
}

ut_status ut__texture_create(ut_context *ctx, const ut_image *img, const ut_texture_opts *o,
                             ut__texture **out)
{
    return ut__texture_create_levels(ctx, &img, 1, o, out);
}

int ut__texture_levels(const ut__texture *t) { return t->n_levels; }
ut_tex_filter ut__texture_filter(const ut__texture *t) { return t->filter; }
size_t ut__texture_bytes(const ut__texture *t) { return t ? t->bytes : 0; }

const float *ut__texture_level(const ut__texture *t, int k, int *w, int *h)
{
    if (k < 0 || k >= t->n_levels)
        return NULL;
    if (w)
        *w = t->w[k];
    if (h)
        *h = t->h[k];
    return t->level[k];
}
