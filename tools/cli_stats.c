/* tools/cli_stats.c: the one JSON line of `utah render --stats`: timings, counts, the ray,
 * machine-model, OpenCL and fixed-path figures that apply, and what the render modelled. */
#include "cli.h"

static void plan_json(jw *w, const ut_render_plan *p)
{
    jw_object(w, "model");
    jw_str(w, "renderer", p->renderer);
    jw_bool(w, "zbuffer", p->zbuffer);
    jw_int(w, "zbuffer_bytes", (unsigned long)p->zbuffer_bytes);
    jw_bool(w, "immediate", p->immediate);
    jw_int(w, "sample_buffer_bytes", (unsigned long)p->sample_buffer_bytes);
    jw_bool(w, "lighting", p->lighting);
    jw_int(w, "lights", (unsigned long)p->lights_used);
    jw_bool(w, "shadow_rays", p->shadow_rays);
    jw_bool(w, "secondary_rays", p->secondary_rays);
    jw_bool(w, "opencl", p->opencl);
    jw_bool(w, "tessellation", p->tessellation);
    jw_end(w);
}

static void ray_json(jw *w, const ut_render_opts *o, const ut_render_stats *rs)
{
    jw_str(w, "accel", o->ray.accel == UT_ACCEL_GRID ? "grid"
                       : o->ray.accel == UT_ACCEL_NONE ? "none" : "bvh");
    jw_bool(w, "spd", o->ray.spd);
    jw_sint(w, "depth", o->ray.depth);
    jw_int(w, "primitives", (unsigned long)rs->ray.primitives);
    if (o->ray.accel != UT_ACCEL_GRID && o->ray.accel != UT_ACCEL_NONE)
        jw_str(w, "bvh", rs->ray.accel_reused ? "reused" : "built");
    jw_num(w, "accel_build_ms", rs->ray.build_ms, 3);
    jw_int(w, "accel_bytes", (unsigned long)rs->ray.accel_bytes);
    jw_int(w, "accel_nodes", (unsigned long)rs->ray.nodes);
    jw_int(w, "rays_eye", (unsigned long)rs->ray.eye);
    jw_int(w, "rays_eye_hit", (unsigned long)rs->ray.eye_hit);
    jw_int(w, "rays_reflect", (unsigned long)rs->ray.reflect);
    jw_int(w, "rays_refract", (unsigned long)rs->ray.refract);
    jw_int(w, "rays_shadow", (unsigned long)rs->ray.shadow);
    jw_int(w, "tests_triangle", (unsigned long)rs->ray.tests_triangle);
    jw_int(w, "tests_sphere", (unsigned long)rs->ray.tests_sphere);
    jw_int(w, "tests_cone", (unsigned long)rs->ray.tests_cone);
    jw_int(w, "tests_quadric", (unsigned long)rs->ray.tests_quadric);
    jw_int(w, "accel_node_tests", (unsigned long)rs->ray.node_tests);
}

void print_render_stats(ut_context *ctx, const cli *c, const ut_render_opts *o,
                        const ut_render_stats *rs, double t_parse, double t_write)
{
    jw w;
    ut_memory_info mem;
    jw_begin(&w, stdout);
    jw_str(&w, "scene", c->scene);
    jw_str(&w, "output", c->out);
    if (c->have_frames || c->have_frame)
        jw_sint(&w, "frame", (int)c->cur_frame);
    if (c->have_region) {
        char r[64];
        snprintf(r, sizeof r, "%d,%d,%d,%d", c->region[0], c->region[1], c->region[2],
                 c->region[3]);
        jw_str(&w, "region", r);
    }
    jw_sint(&w, "width", o->width);
    jw_sint(&w, "height", o->height);
    jw_str(&w, "mode", ut_mode_name(o->mode));
    jw_str(&w, "visibility", ut_visibility_name(o->raster.visibility));
    jw_str(&w, "path", ut_path_name(o->raster.path));
    jw_str(&w, "engine", rs->engine);
    jw_sint(&w, "threads", o->threads);
    jw_num(&w, "parse_ms", t_parse, 3);
    jw_num(&w, "setup_ms", rs->setup_ms, 3);
    jw_num(&w, "render_ms", rs->render_ms, 3);
    jw_num(&w, "write_ms", t_write, 3);
    jw_int(&w, "triangles_in", (unsigned long)(o->mode == UT_MODE_RAY ? rs->ray.triangles
                                                                       : rs->raster.triangles_in));
    jw_int(&w, "triangles_clipped_away", (unsigned long)rs->raster.triangles_clipped_away);
    jw_int(&w, "triangles_split", (unsigned long)rs->raster.triangles_split);
    jw_int(&w, "triangles_culled", (unsigned long)rs->raster.triangles_culled);
    jw_int(&w, "triangles_drawn", (unsigned long)rs->raster.triangles_drawn);
    jw_int(&w, "lines_drawn", (unsigned long)rs->raster.lines_drawn);
    jw_int(&w, "corners_reused", (unsigned long)rs->raster.corners_reused);
    jw_int(&w, "pixels_shaded", (unsigned long)rs->raster.pixels_shaded);
    jw_int(&w, "depth_tests", (unsigned long)rs->raster.depth_tests);
    jw_int(&w, "depth_passes", (unsigned long)rs->raster.depth_passes);
    jw_int(&w, "bytes_allocated", (unsigned long)rs->bytes_allocated);
    if (ut_context_memory(ctx, &mem) == UT_OK) {
        jw_num(&w, "memory_peak_mib", (double)mem.peak / 1048576.0, 3);
        jw_num(&w, "memory_budget_mib", mem.budget == (size_t)-1 ? -1.0
                                        : (double)mem.budget / 1048576.0, 0);
    }
    jw_int(&w, "order_splits", (unsigned long)rs->raster.order_splits);
    jw_int(&w, "bsp_nodes", (unsigned long)rs->raster.bsp_nodes);
    if (o->raster.visibility == UT_VISIBILITY_BSP && o->raster.bsp_space != UT_BSP_SPACE_SCREEN) {
        jw_int(&w, "bsp_world_builds", (unsigned long)rs->raster.bsp_world_builds);
        jw_str(&w, "bsp_tree", rs->raster.bsp_world_reused ? "reused"
                               : rs->raster.bsp_world_builds ? "built" : "none");
        jw_int(&w, "bsp_pieces", (unsigned long)rs->raster.bsp_pieces);
        jw_num(&w, "bsp_build_ms", rs->raster.bsp_build_ms, 3);
    }
    if (o->mode == UT_MODE_HIDDEN) {
        jw_str(&w, "lines", ut_line_method_name(o->lines.method));
        if (o->lines.method == UT_LINES_APPEL) {
            jw_int(&w, "contour_edges", (unsigned long)rs->raster.hidden_contour_edges);
            jw_int(&w, "intersection_lines", (unsigned long)rs->raster.hidden_intersections);
            jw_int(&w, "qi_recounts", (unsigned long)rs->raster.hidden_recounts);
        }
    }
    if (o->mode == UT_MODE_RAY)
        ray_json(&w, o, rs);
    if (o->mode == UT_MODE_RADIOSITY || (o->mode == UT_MODE_RAY && o->ray.radiosity))
        radiosity_json(&w, &o->radiosity, &rs->radiosity);
    if (o->mode == UT_MODE_VOLUME) {
        const ut_volume_stats *v = &rs->volume;
        jw_str(&w, "volume_method", ut_volume_method_name(o->volume.method));
        jw_str(&w, "interp", ut_volume_interp_name(o->volume.interp));
        jw_numg(&w, "step", o->volume.step);
        jw_int(&w, "volume_rays", (unsigned long)v->rays);
        jw_int(&w, "volume_rays_hit", (unsigned long)v->rays_hit);
        jw_int(&w, "volume_samples", (unsigned long)v->samples);
        jw_int(&w, "volume_samples_skipped", (unsigned long)v->samples_skipped);
        jw_int(&w, "volume_rays_terminated", (unsigned long)v->rays_terminated);
        jw_int(&w, "volume_blocks", (unsigned long)v->blocks);
        jw_int(&w, "volume_blocks_empty", (unsigned long)v->blocks_empty);
        jw_int(&w, "volume_bytes", (unsigned long)v->volume_bytes);
        jw_int(&w, "volume_accel_bytes", (unsigned long)v->accel_bytes);
    }
    if (rs->hw.machine) {
        char hj[4096];
        ut_hw_report_json(&rs->hw, hj, sizeof hj);
        jw_raw(&w, "hw", hj);
    }
    if (o->engine.kind == UT_ENGINE_CL) {
        jw_num(&w, "cl_build_ms", rs->cl.build_ms, 3);
        jw_str(&w, "cl_cache", rs->cl.cache == 1 ? "hit" : rs->cl.cache == 2 ? "miss"
                                                                              : "unused");
        jw_num(&w, "cl_upload_ms", rs->cl.upload_ms, 3);
        jw_num(&w, "cl_kernel_ms", rs->cl.kernel_ms, 3);
        jw_num(&w, "cl_download_ms", rs->cl.download_ms, 3);
    }
    if (o->raster.path == UT_PATH_FIXED) {
        jw_int(&w, "fixed_muls", (unsigned long)rs->raster.fixed_muls);
        jw_int(&w, "fixed_adds", (unsigned long)rs->raster.fixed_adds);
        jw_int(&w, "fixed_lookups", (unsigned long)rs->raster.fixed_lookups);
    }
    plan_json(&w, &rs->plan);
    jw_end(&w);
}
