/* test/cl_helpers.h: running a test kernel of the library's programs, for the unit tests
 * that check one kernel function against the C library (needs UT_HAVE_CL and cl/cl.h). */
#ifndef UT_TEST_CL_HELPERS_H
#define UT_TEST_CL_HELPERS_H
#include "helpers.h"
#include "cl/cl.h"
#include <math.h>

/* Skip the test (with the library's reason) unless `mode` runs on --engine cl here: a 4 x 4
 * render of the scene `text` (file name `file`, its extension picking the reader). */
static inline void th_cl_need(ut_context *ctx, const char *file, const char *text, ut_mode mode,
                              const char *label)
{
    ut_scene *sc = NULL;
    ut_image *img;
    ut_render_opts o;
    ut_status st;
    assert_int_equal(th_load(ctx, file, text, &sc), UT_OK);
    memset(&o, 0, sizeof o);
    o.mode = mode;
    o.engine.kind = UT_ENGINE_CL;
    img = th_image(ctx, 4, 4, UT_PIXEL_FORMAT_RGBAF32);
    st = ut_render(ctx, sc, &o, img, NULL);
    ut_image_free(img);
    ut_scene_free(sc);
    if (st == UT_ERR_UNSUPPORTED) {
        print_message("SKIP: --engine cl %s: %s\n", label, ut_last_error(ctx));
        ut_context_destroy(ctx);
        skip();
    }
    if (st != UT_OK)
        fail_msg("probe render: %s", ut_last_error(ctx));
}

/* sc rendered with o (its mode and size) on the C engine into a and on the OpenCL engine
 * into b (RGBAF32 images of o's size; stats into sa and sb), failing the test with the
 * library's message under `name`.  Returns the pixels with a channel more than 1/255
 * apart; *worst is the largest difference of any channel. */
static inline long th_cl_both(ut_context *ctx, const char *name, const ut_scene *sc,
                              ut_render_opts o, ut_image *a, ut_image *b, ut_render_stats *sa,
                              ut_render_stats *sb, double *worst)
{
    long bad = 0;
    int x, y, c;
    o.engine.kind = UT_ENGINE_CPU;
    if (ut_render(ctx, sc, &o, a, sa) != UT_OK)
        fail_msg("%s, C: %s", name, ut_last_error(ctx));
    o.engine.kind = UT_ENGINE_CL;
    if (ut_render(ctx, sc, &o, b, sb) != UT_OK)
        fail_msg("%s, CL: %s", name, ut_last_error(ctx));
    *worst = 0;
    for (y = 0; y < o.height; y++)
        for (x = 0; x < o.width; x++) {
            float ca[4], cb[4];
            double e = 0;
            ut_image_get(a, x, y, ca);
            ut_image_get(b, x, y, cb);
            for (c = 0; c < 4; c++)
                e = fmax(e, fabs((double)ca[c] - cb[c]));
            *worst = fmax(*worst, e);
            bad += e > 1.0 / 255;
        }
    return bad;
}

#ifdef UT_HAVE_CL
/* Kernel `name` of prog over n work-items: arguments 0 and 1 read-only buffers made from
 * in0 (b0 bytes) and in1 (b1 bytes), argument 2 a buffer of bo bytes read back into out.
 * Every OpenCL call must succeed; everything made here is released. */
static inline void th_cl_run3(ut_context *ctx, ut__cl *cl, cl_program prog, const char *name,
                              size_t n, const void *in0, size_t b0, const void *in1, size_t b1,
                              void *out, size_t bo)
{
    cl_int err;
    cl_kernel k = clCreateKernel(prog, name, &err);
    cl_mem a0, a1, o;
    assert_int_equal(err, CL_SUCCESS);
    assert_int_equal(ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, b0, in0, &a0, NULL), UT_OK);
    assert_int_equal(ut__cl_buffer(ctx, cl, CL_MEM_READ_ONLY, b1, in1, &a1, NULL), UT_OK);
    assert_int_equal(ut__cl_buffer(ctx, cl, CL_MEM_WRITE_ONLY, bo, NULL, &o, NULL), UT_OK);
    assert_int_equal(clSetKernelArg(k, 0, sizeof a0, &a0), CL_SUCCESS);
    assert_int_equal(clSetKernelArg(k, 1, sizeof a1, &a1), CL_SUCCESS);
    assert_int_equal(clSetKernelArg(k, 2, sizeof o, &o), CL_SUCCESS);
    assert_int_equal(clEnqueueNDRangeKernel(ut__cl_queue(cl), k, 1, NULL, &n, NULL, 0, NULL,
                                            NULL), CL_SUCCESS);
    assert_int_equal(clEnqueueReadBuffer(ut__cl_queue(cl), o, CL_TRUE, 0, bo, out, 0, NULL,
                                         NULL), CL_SUCCESS);
    clReleaseKernel(k);
    ut__cl_release(&a0);
    ut__cl_release(&a1);
    ut__cl_release(&o);
}
#endif
#endif
