/* test/helpers.c: see helpers.h. */
#define _POSIX_C_SOURCE 200809L
#include "helpers.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

ut_context *th_ctx(void)
{
    ut_context *ctx = NULL;
    ut_context_desc d;
    memset(&d, 0, sizeof d);
    d.threads = 1;
    assert_int_equal(ut_context_create(&d, &ctx), UT_OK);
    assert_non_null(ctx);
    return ctx;
}

ut_status th_load(ut_context *ctx, const char *name, const char *text, ut_scene **out)
{
    return ut_scene_load_memory(ctx, name, text, strlen(text), out);
}

void th_expect_fail(const char *name, const char *text, ut_status st, const char *want)
{
    ut_context *ctx = th_ctx();
    ut_scene *sc = (ut_scene *)1;
    ut_status got = th_load(ctx, name, text, &sc);
    if (got != st || !strstr(ut_last_error(ctx), want))
        print_error("loading %s: got %s '%s', wanted %s containing '%s'\n", name,
                    ut_status_name(got), ut_last_error(ctx), ut_status_name(st), want);
    assert_int_equal(got, st);
    assert_null(sc);
    assert_non_null(strstr(ut_last_error(ctx), want));
    ut_context_destroy(ctx);
}

bool th_inside_topleft(const double x[3], const double y[3], double px, double py,
                       int *on_edge)
{
    double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    int k;
    for (k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        double ax = x[a], ay = y[a], bx = x[b], by = y[b], e, dx, dy;
        if (area < 0) {       /* orient so that the interior is on the positive side */
            double t = ax;
            ax = bx; bx = t;
            t = ay; ay = by; by = t;
        }
        dx = bx - ax;
        dy = by - ay;
        e = dx * (py - ay) - dy * (px - ax);
        if (on_edge)
            *on_edge += e == 0;
        /* e == 0 is inside only on a top edge (dy == 0, dx > 0) or a left edge (dy < 0) */
        if (e < 0 || (e == 0 && !(dy < 0 || (dy == 0 && dx > 0))))
            return false;
    }
    return true;
}

ut_image *th_image(ut_context *ctx, int w, int h, ut_pixel_format fmt)
{
    ut_image *img = NULL;
    assert_int_equal(ut_image_create(ctx, w, h, fmt, &img), UT_OK);
    assert_non_null(img);
    return img;
}

ut_image *th_render(ut_context *ctx, const char *text, const ut_render_opts *opts,
                    ut_render_stats *stats)
{
    ut_scene *sc = NULL;
    ut_image *img;
    ut_render_opts o, res;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (th_load(ctx, "t.utah", text, &sc) != UT_OK)
        fail_msg("load: %s", ut_last_error(ctx));
    if (ut_render_opts_resolve(ctx, sc, &o, &res) != UT_OK)
        fail_msg("options: %s", ut_last_error(ctx));
    img = th_image(ctx, res.width, res.height, UT_PIXEL_FORMAT_RGBAF32);
    if (ut_render(ctx, sc, &o, img, stats) != UT_OK)
        fail_msg("render: %s", ut_last_error(ctx));
    ut_scene_free(sc);
    return img;
}

const char *th_shared(const char *rel)
{
    static char buf[4][512];
    static int k;
    const char *root = getenv("UT_SHARED");
    char *b = buf[k++ & 3];
    snprintf(b, sizeof buf[0], "%s/%s", root ? root : "../shared", rel);
    if (access(b, R_OK) != 0) {
        /* CI and sessions have ../shared beside the checkout; a bare clone may not */
        print_message("SKIP: %s not found (the shared data folder; set UT_SHARED)\n", b);
        skip();
    }
    return b;
}

const char *th_tmpdir(void)
{
    static char dir[256];
    if (!dir[0]) {
        const char *base = getenv("UT_TEST_TMP");
        snprintf(dir, sizeof dir, "%s/ut-test-XXXXXX", base ? base : "/tmp");
        if (!mkdtemp(dir))
            fail_msg("mkdtemp failed");
    }
    return dir;
}
