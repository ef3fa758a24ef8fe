/* test/helpers.h: shared by the unit and hard-case tests (cmocka). */
#ifndef UT_TEST_HELPERS_H
#define UT_TEST_HELPERS_H
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "utah.h"
#include "counting.h"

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
/* A loaded scene sc rendered with o into a new RGBAF32 image of o's width and height (both
 * set), stats (may be NULL) cleared first; fails the test on any error. */
ut_image *th_render_scene(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                          ut_render_stats *stats);
/* Path of a test data file named as below ../shared ("data/nff/balls-s1.nff"): the copy in
 * test/data when there is one (test/data/PROVENANCE.md), else ../shared (or $UT_SHARED; the
 * tests run from the repo root).  When neither exists the test is skipped with a printed
 * reason (only the bunny, which may not be copied, lives outside test/data). */
const char *th_shared(const char *rel);
/* A temporary directory made for this process (removed by the runner). */
const char *th_tmpdir(void);
/* The image I/O tests' helpers.  th_need: is feature f built in (else prints "SKIP: test:
 * ..." and returns false)?  th_fresh_dir: a new directory name under th_tmpdir (made);
 * th_join: dir/file (a rotating static buffer); th_count_entries: the directory's entries;
 * th_write_bytes / th_slurp: a whole file (th_slurp's buffer malloc'd and 0-terminated, *n
 * (may be NULL) its size);
 * th_remove_tree: a directory and its files.  th_pattern8: an RGBA8 pattern that hits every
 * byte value in every channel; th_gradient_hdr: an RGBAF32 gradient with negative values and
 * values above 1.  th_expect_status: got == want and the context's message contains msg. */
bool           th_need(ut_feature f, const char *test);
const char    *th_fresh_dir(const char *name);
const char    *th_join(const char *dir, const char *file);
int            th_count_entries(const char *dir);
void           th_write_bytes(const char *path, const void *data, size_t n);
unsigned char *th_slurp(const char *path, size_t *n);
void           th_remove_tree(const char *dir);
ut_image      *th_pattern8(ut_context *ctx, int w, int h);
ut_image      *th_gradient_hdr(ut_context *ctx, int w, int h);
void           th_expect_status(ut_context *ctx, ut_status got, ut_status want, const char *msg);
/* dir/name written with data[0 .. n), then read back by ut_image_read. */
ut_status      th_read_bytes(ut_context *ctx, const char *dir, const char *name, const void *data,
                             size_t n, ut_image **out);
/* th_load_ok: th_load that fails the test on error; th_only_mesh: the one mesh object of a
 * scene (fails unless there is exactly one); th_v3_eq: a == (x, y, z) exactly. */
ut_scene      *th_load_ok(ut_context *ctx, const char *name, const char *text);
const ut_mesh *th_only_mesh(const ut_scene *sc);
bool           th_v3_eq(ut_vec3f a, float x, float y, float z);

/* A context of `threads` worker threads on the counting allocator c (test/counting.h; c
 * initialised here), failing the test on error. */
ut_context    *th_counting_ctx(th_counting *c, int threads);
#endif
