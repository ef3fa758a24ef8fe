/* src/render/twopass.c: --mode ray --radiosity, the two-pass method (docs/radiosity.md,
 * "Two-pass: radiosity and ray tracing"): the radiosity of the scene's meshes solved with
 * the frame's radiosity options, then the Whitted tracer with the solution's interpolated
 * radiance as the diffuse and ambient terms of the solved surfaces. */
#include "frame.h"
#include "../ray/ray.h"
#include "../radiosity/radiosity.h"
#include <math.h>

ut_status ut__render_twopass(ut_context *ctx, const ut_scene *sc, const ut__frame *f,
                             ut__ray_desc *d, ut_image *img, ut_render_stats *stats,
                             ut__report *rep)
{
    ut_radiosity *rad = NULL;
    ut_radiosity_stats rs;
    ut_radiosity_opts ro = f->o.radiosity;
    ut__rad_term term;
    ut_status st;
    double t0 = ut__now_ms(), solve_ms;
    if (!ro.threads)
        ro.threads = f->o.threads;
    if ((st = ut_radiosity_solve(ctx, sc, &ro, &rad, &rs)) != UT_OK)
        return st;
    if ((st = ut__rad_term_init(ctx, &term, rad, sc, pow(2.0, f->o.exposure))) == UT_OK) {
        solve_ms = ut__now_ms() - t0;
        d->diffuse = ut__rad_term_at;
        d->diffuse_user = &term;
        st = ut__render_ray(ctx, sc, d, img, &stats->ray, rep);
        rep->setup_ms += solve_ms;
        rep->bytes_allocated += term.rt.cap_prims * sizeof *term.rt.prims +
                                term.rt.accel_bytes;
        stats->radiosity = rs;
    }
    ut__rad_term_free(&term);
    ut_radiosity_free(rad);
    return st;
}
