/* test/cl_helpers.h: running a test kernel of the library's programs, for the unit tests
 * that check one kernel function against the C library (needs UT_HAVE_CL and cl/cl.h). */
#ifndef UT_TEST_CL_HELPERS_H
#define UT_TEST_CL_HELPERS_H
#include "helpers.h"
#include "cl/cl.h"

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
