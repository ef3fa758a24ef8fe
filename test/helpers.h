/* test/helpers.h: shared by the unit and hard-case tests (cmocka). */
#ifndef UT_TEST_HELPERS_H
#define UT_TEST_HELPERS_H
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "utah.h"

/* A fresh context with 1 worker thread (fails the test on error). */
ut_context *th_ctx(void);
/* Load a scene from a string; name's extension picks the reader.  Returns the status;
 * *out is the scene or NULL. */
ut_status th_load(ut_context *ctx, const char *name, const char *text, ut_scene **out);
/* Assert that loading text fails with status st and that the message contains want
 * (e.g. "x.tri:3:"), and that no scene is returned. */
void th_expect_fail(const char *name, const char *text, ut_status st, const char *want);
/* The coverage oracle: is raster point (px, py) inside triangle (x, y) under the top-left
 * rule (DESIGN.md), evaluated in double (exact when the inputs are small dyadic numbers)?
 * *on_edge (may be NULL) is incremented for each edge the point lies exactly on. */
bool th_inside_topleft(const double x[3], const double y[3], double px, double py,
                       int *on_edge);
/* A w x h image of fmt (fails the test on error). */
ut_image *th_image(ut_context *ctx, int w, int h, ut_pixel_format fmt);
/* Load .utah text and render it with opts (NULL: defaults) into a new RGBAF32 image of the
 * resolved size (the scene's `size`, else 256 x 256); stats may be NULL.  Fails the test with
 * the library's message on any error. */
ut_image *th_render(ut_context *ctx, const char *text, const ut_render_opts *opts,
                    ut_render_stats *stats);
/* Path of a file below ../shared (or $UT_SHARED; the tests run from the repo root).  When it
 * does not exist the test is skipped with a printed reason. */
const char *th_shared(const char *rel);
/* A temporary directory made for this process (removed by the runner). */
const char *th_tmpdir(void);
#endif
