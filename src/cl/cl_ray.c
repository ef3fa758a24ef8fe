/* src/cl/cl_ray.c: the ray tracer on OpenCL (kernels/ray.cl).  Placeholder. */
#include "cl.h"

ut_status ut__cl_render_ray(ut_context *ctx, const ut_scene *sc, const ut_render_opts *o,
                            ut_image *img, ut_render_stats *stats)
{
    (void)sc; (void)o; (void)img; (void)stats;
    return ut__fail(ctx, UT_ERR_UNSUPPORTED, "--engine cl --mode ray is not built yet");
}
