/* src/raster/rast.c: ut__raster_draw, the float path (raster.h): triangles and lines binned
 * into bands of samples drawn on the pool (or, for the hardware models' interleaves, one
 * full frame drawn by engines that own pixels), then resolved; and the coverage test
 * hooks.  The top-left rule, per-sample depth "less", flat / attribute / shader colour,
 * slope-scaled depth offset, supersampling and the resolve filters: raster.h. */
#include "rast_impl.h"

/* Triangle i's setup (it is drawn: j->boxes has its box), its depth offset included. */
static void setup_of(const ut__rast_job *j, size_t i, ut__rast_setup *s)
{
    const ut__raster_desc *d = j->d;
    const ut__rtri *t = &j->tris[i];
    float zoff = d->depth_test ? ut__rast_depth_offset(t, d->offset_factor, d->offset_units)
                               : 0;
    float x[3], y[3];
    double area = ut__rast_scaled(t, (float)d->ss, x, y);
    ut__rast_setup_boxed(t, x, y, area, &j->boxes[4 * i], zoff, s);
}

/* Fill n RGBA samples with one colour. */
static void fill4(float *dst, const float rgba[4], size_t n)
{
    ut__rast_fill(dst, rgba, 4 * sizeof(float), n);
}

/* One band: cleared to the background and far depth, its triangles (then lines) in drawing
 * order, resolved. */
static void draw_band(void *user, size_t band, int worker)
{
    ut__rast_job *j = user;
    const ut__raster_desc *d = j->d;
    ut__raster_counts *c = &j->bands.counts[band];
    int W = d->w * d->ss, prow0, prow1, row0, row1;
    float *col = ut__band_color(&j->bands, worker);
    float *dep = ut__band_depth(&j->bands, worker);
    uint8_t *col8;
    size_t n, i;
    ut__band_rows(d, band, &prow0, &prow1, &row0, &row1);
    col8 = j->direct8 ? j->out_u8 + 4 * (size_t)prow0 * (size_t)d->w : NULL;
    n = (size_t)(row1 - row0) * (size_t)W;
    if (col8) {
        uint8_t bg[4];
        for (i = 0; i < 4; i++)
            bg[i] = ut__to_u8(d->background[i]);
        ut__rast_fill(col8, bg, 4, n);
    } else {
        fill4(col, d->background, n);
    }
    if (dep) {
        float one = 1.0f;
        ut__rast_fill(dep, &one, sizeof one, n);
    }
    for (i = j->bin_tri_start[band]; i < j->bin_tri_start[band + 1]; i++) {
        const int32_t *box = &j->boxes[4 * j->bin_tris[i]];
        ut__rast_setup s;
        if (j->clip && (box[2] < j->sx0 || box[0] > j->sx1 || box[3] < j->sy0 ||
                        box[1] > j->sy1))
            continue;        /* outside the scissor: none of its samples is drawn */
        /* a band's triangles lie all over the array: fetch a few ahead */
        if (i + UT__PREFETCH < j->bin_tri_start[band + 1])
            ut__rast_prefetch(&j->tris[j->bin_tris[i + UT__PREFETCH]]);
        /* set up here, not in a per-triangle array: a triangle is small and most lie in
         * one band, so this is about as much arithmetic and far less memory traffic */
        setup_of(j, j->bin_tris[i], &s);
        ut__rast_draw_tri(j, j->bin_tris[i], &s, W, row0, row1, col, col8, dep, c,
                          (int)band);
    }
    if (col8)               /* direct8 has no lines, and its samples are the pixels */
        return;
    for (i = j->bin_line_start[band]; i < j->bin_line_start[band + 1]; i++)
        ut__rast_draw_line(j, &j->lines[j->bin_lines[i]], W, row0, row1, col, dep, c);
    ut__rast_resolve_rows(j, col, prow0, prow1);
}

/* One image engine of an interleave: its own samples of every triangle, in order, into the
 * shared full-frame buffers (j->frame_*). */
static void draw_engine(void *user, size_t e, int worker)
{
    ut__rast_job *j = user;
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S;
    size_t i;
    (void)worker;
    for (i = 0; i < j->n_tris; i++)
        if (j->setups[i].valid)
            ut__rast_draw_tri(j, i, &j->setups[i], W, 0, d->h * S, j->frame_color, NULL,
                              j->frame_depth, &j->counts[e], (int)e);
}

/* Interleaves: every triangle's setup (every engine draws every triangle). */
static void setup_chunk(void *user, size_t chunk, int worker)
{
    ut__rast_job *j = user;
    size_t i, end = (chunk + 1) * UT__SETUP_CHUNK;
    (void)worker;
    if (end > j->n_tris)
        end = j->n_tris;
    for (i = chunk * UT__SETUP_CHUNK; i < end; i++) {
        j->setups[i].valid = j->boxes[4 * i + 1] >= 0;
        if (j->setups[i].valid)
            setup_of(j, i, &j->setups[i]);
    }
}

/* The interleaved split: one full frame of samples, `engines` work items, then the lines
 * (on this thread: a line crosses every engine's pixels) and the resolve. */
static ut_status draw_interleaved(ut_context *ctx, ut__rast_job *j, int threads,
                                  ut__raster_counts *counts)
{
    const ut__raster_desc *d = j->d;
    int S = d->ss, W = d->w * S, H = d->h * S, e;
    size_t n = (size_t)W * (size_t)H, i;
    ut_status st;
    if (d->engines < 1 || d->engines > 1024)
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad engine count %d", d->engines);
    if (!(j->setups = ut__alloc_array(ctx, j->n_tris ? j->n_tris : 1, sizeof *j->setups)))
        return ut__nomem(ctx, "triangle setup");
    if ((st = ut__parallel_for(ctx, threads, (j->n_tris + UT__SETUP_CHUNK - 1) /
                                                 UT__SETUP_CHUNK,
                               setup_chunk, j)) != UT_OK)
        return st;
    j->frame_color = ut__calloc(ctx, n, 4 * sizeof(float));
    j->frame_depth = ut__calloc(ctx, n, sizeof(float));
    j->counts = ut__calloc(ctx, (size_t)d->engines + 1, sizeof *j->counts);
    if (!j->frame_color || !j->frame_depth || !j->counts)
        return ut__nomem(ctx, "the interleaved frame buffers");
    fill4(j->frame_color, d->background, n);
    for (i = 0; i < n; i++)
        j->frame_depth[i] = 1.0f;
    if ((st = ut__parallel_for(ctx, threads, (size_t)d->engines, draw_engine, j)) != UT_OK)
        return st;
    for (i = 0; i < j->n_lines; i++)
        ut__rast_draw_line(j, &j->lines[i], W, 0, H, j->frame_color, j->frame_depth,
                           &j->counts[d->engines]);
    ut__rast_resolve_rows(j, j->frame_color, 0, d->h);
    for (e = 0; e <= d->engines; e++) {
        counts->pixels_shaded += j->counts[e].pixels_shaded;
        counts->depth_tests += j->counts[e].depth_tests;
        counts->depth_passes += j->counts[e].depth_passes;
        counts->line_pixels += j->counts[e].line_pixels;
        if (d->engine_samples && e < d->engines)
            d->engine_samples[e] = j->counts[e].pixels_shaded;
    }
    counts->scratch_bytes = n * 5 * sizeof(float) +
                            j->n_tris * (sizeof *j->setups +
                                         (j->own_boxes ? 4 * sizeof *j->boxes : 0));
    if (ut__filter_blurs(d->filter) && j->out)
        st = ut__resolve_blur(ctx, d->w, d->h, d->filter, j->out);
    return st;
}

static bool line_rows_of(const void *user, size_t i, int *r0, int *r1)
{
    const ut__rast_job *j = user;
    return ut__rast_line_rows(j->d, &j->lines[i], r0, r1);
}

ut_status ut__raster_draw(ut_context *ctx, const ut__raster_desc *d, const ut__rtri *tris,
                          size_t n_tris, const ut__rline *lines, size_t n_lines, float *out,
                          ut__raster_counts *counts)
{
    ut__rast_job j;
    int n_bands, threads = d->threads > 0 ? d->threads : ctx->threads;
    ut_status st;
    bool need_depth = d->depth_test || d->lines_depth_test;
    memset(counts, 0, sizeof *counts);
    if (d->w < 1 || d->h < 1 || d->ss < 1 || d->ss > 16 || d->n_attr < 0 ||
        d->n_attr > UT__RA_MAX || n_tris >= UINT32_MAX || n_lines >= UINT32_MAX ||
        !ut__raster_clip_ok(d))
        return ut__fail(ctx, UT_ERR_ARG, "raster: bad description");
    memset(&j, 0, sizeof j);
    ut__rast_clip_init(&j, d);
    j.d = d;
    j.tris = tris;
    j.n_tris = n_tris;
    j.lines = lines;
    j.n_lines = n_lines;
    j.out = out;
    j.out_u8 = d->out_u8;
    j.plain_gouraud = !d->shade && d->color_attr && d->interp == UT__INTERP_AFFINE;
    j.wide = ut__rast_rows_pick(ctx);
    n_bands = (d->h + UT_BAND_ROWS - 1) / UT_BAND_ROWS;
    if ((st = ut__rast_box_and_bin(ctx, d, tris, n_tris, threads, n_bands, &j.boxes,
                                   &j.own_boxes, &j.bin_tris, &j.bin_tri_start,
                                   &counts->tris_degenerate)) != UT_OK ||
        (st = ut__bin(ctx, n_lines, line_rows_of, &j, UT_BAND_ROWS * d->ss, n_bands,
                      &j.bin_lines, &j.bin_line_start)) != UT_OK)
        goto done;
    if (d->interleave != UT__IL_BANDS) {
        st = draw_interleaved(ctx, &j, threads, counts);
        goto done;
    }
    j.direct8 = d->ss == 1 && !ut__filter_blurs(d->filter) && !out && j.out_u8 && !n_lines &&
                !j.clip;           /* a scissor's bytes go through the resolve, to its size */
    if ((st = ut__bands_init(ctx, d, threads, j.direct8 ? 0 : 4 * sizeof(float),
                             need_depth ? sizeof(float) : 0, &j.bands)) != UT_OK)
        goto done;
    st = ut__bands_run(ctx, d, &j.bands, draw_band, &j);
    ut__bands_finish(ctx, &j.bands, counts);
    counts->scratch_bytes += (j.own_boxes ? n_tris * 4 * sizeof *j.boxes : 0) +
                             (j.bin_tri_start[n_bands] + j.bin_line_start[n_bands]) * 4;
    if (st == UT_OK && ut__filter_blurs(d->filter) && out)
        st = ut__resolve_blur(ctx, j.clip ? (j.sx1 + 1 - j.sx0) / d->ss : d->w,
                              j.clip ? (j.sy1 + 1 - j.sy0) / d->ss : d->h, d->filter, out);
done:
    ut__free(ctx, j.setups);
    ut__free(ctx, j.own_boxes);
    ut__free(ctx, j.bin_tris);
    ut__free(ctx, j.bin_tri_start);
    ut__free(ctx, j.bin_lines);
    ut__free(ctx, j.bin_line_start);
    ut__free(ctx, j.frame_color);
    ut__free(ctx, j.frame_depth);
    ut__free(ctx, j.counts);
    return st;
}

/* ut__raster_cover's span hook: each run adds 1 over [first, last]; a run whose covered
 * count is not its length (a hole: impossible for one triangle) adds 1000 more at its
 * first sample, so that the caller's "covered once" check fails. */
typedef struct cover_job { uint32_t *cover; int w; } cover_job;
static void cover_span(void *user, const ut__span *sp)
{
    const cover_job *cj = user;
    uint32_t *row = cj->cover + (size_t)sp->y * (size_t)cj->w;
    int x;
    for (x = sp->first; x <= sp->last; x++)
        row[x]++;
    if (sp->covered != sp->last - sp->first + 1)
        row[sp->first] += 1000;
}

int ut__rast_rows_pick(const ut_context *ctx)
{
    if (ut__test_off(ctx, "wide-rows"))
        return 0;
    if (ut__rast_wide_available() && !ut__test_off(ctx, "avx512-rows"))
        return UT__ROWS_AVX512;
    return ut__rast_avx2_available() ? UT__ROWS_AVX2 : 0;
}

const char *ut__raster_wide(void)
{
#ifdef UT__WIDE
    if (ut__rast_wide_available())
        return "AVX-512";
    if (ut__rast_avx2_available())
        return "AVX2";
#endif
    return NULL;
}

void ut__raster_cover(const ut__rtri *tri, int w, int h, bool wide, uint32_t *cover)
{
    ut__raster_desc d;
    cover_job cj;
    ut__rast_job j;
    ut__rast_setup s;
    ut__raster_counts c;
    memset(&d, 0, sizeof d);
    memset(&j, 0, sizeof j);
    memset(&c, 0, sizeof c);
    d.w = w;
    d.h = h;
    d.ss = 1;
    d.tris_depth_only = true;          /* no depth test: nothing written but the spans */
    d.span = cover_span;
    d.span_user = &cj;
    cj.cover = cover;
    cj.w = w;
    j.d = &d;
    j.tris = tri;
    j.n_tris = 1;
    j.wide = !wide ? 0 : ut__rast_wide_available() ? UT__ROWS_AVX512
                       : ut__rast_avx2_available() ? UT__ROWS_AVX2 : 0;
    if (ut__rast_setup_tri(tri, 1.0f, w, h, 0, &s))
        ut__rast_draw_tri(&j, 0, &s, w, 0, h, NULL, NULL, NULL, &c, 0);
}

void ut__raster_cover_ref(const ut__rtri *tri, int w, int h, uint32_t *cover)
{
    ut__rast_setup s;
    int x, y;
    if (!ut__rast_setup_tri(tri, 1.0f, w, h, 0, &s))
        return;
    for (y = s.y0; y <= s.y1; y++)
        for (x = s.x0; x <= s.x1; x++) {
            double px = x + 0.5, py = y + 0.5;
            if (ut__inside(ut__rast_edge_eval(&s.e[0], px, py), s.e[0].top_left) &&
                ut__inside(ut__rast_edge_eval(&s.e[1], px, py), s.e[1].top_left) &&
                ut__inside(ut__rast_edge_eval(&s.e[2], px, py), s.e[2].top_left))
                cover[(size_t)y * (size_t)w + (size_t)x]++;
        }
}


