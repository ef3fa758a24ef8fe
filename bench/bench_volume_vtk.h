/* bench/bench_volume_vtk.h: bench_volume's VTK ray-casting peer in its paired mode
 * (bench/volume_peer.py render ... serve, through bench_peer.h), included by bench_volume.c
 * once after its peer, peer_line and peer_volume: VTK's row, its error and the target
 * line judged by pairs of frames. */
#include "bench_peer.h"

/* The peer's lines before "ready" in its paired mode: its one row into the peer_line (tris
 * 0 until it comes), anything else (a skip) printed. */
static void vtk_line(void *user, const char *line)
{
    peer_line *l = user;
    if (sscanf(line, "%47s ms %lf %lf %lf tris %ld", l->name, &l->r.median, &l->r.min,
               &l->r.max, &l->tris) != 5)
        printf("%-44s %s\n", "", line);
}

#define VTK_PAIRS 9

/* Utah's frame at o (one render, timed) and VTK's (one "render" request), VTK_PAIRS times
 * in alternation: the median over the pairs of VTK's ms / utah's (0: the peer stopped), and
 * both sides' medians. */
static double vtk_pairs(ut_context *ctx, ut_scene *sc, const ut_render_opts *o, ut_image *img,
                        bench_peer *vp, double *ms_utah, double *ms_vtk)
{
    double tu[VTK_PAIRS], tv[VTK_PAIRS], q[VTK_PAIRS];
    char line[256];
    int r;
    for (r = 0; r < VTK_PAIRS; r++) {
        double t0 = bench_now_ms();
        if (ut_render(ctx, sc, o, img, NULL) != UT_OK) {
            fprintf(stderr, "bench_volume: %s\n", ut_last_error(ctx));
            exit(1);
        }
        tu[r] = bench_now_ms() - t0;
        if (!bench_peer_ask(vp, "render", line, sizeof line) ||
            sscanf(line, "render %lf", &tv[r]) != 1 || !(tv[r] > 0))
            return 0;
        q[r] = tv[r] / tu[r];
    }
    *ms_utah = bench_stats(tu, VTK_PAIRS).median;
    *ms_vtk = bench_stats(tv, VTK_PAIRS).median;
    return bench_stats(q, VTK_PAIRS).median;
}

/* VTK's vtkFixedPointVolumeRayCastMapper on CThead (scene sc, its camera, lights, material
 * and transfer function, at o's size and step 0.5, on o->threads threads), its RMSE against
 * ref, and the target line: the fastest of utah's n steps (ms[], err[], on as many threads)
 * whose error is at most VTK's, timed against VTK in VTK_PAIRS pairs (vtk_pairs). */
static void vtk_render_row(bench_ctx *b, ut_context *ctx, const peer *p, ut_scene *sc,
                           const ut_render_opts *o, ut_image *img, const ut_image *ref, int n,
                           const double steps[], const double ms[], const double err[])
{
    const ut__volume *v = sc->volumes[0];
    ut_material mat = v->material >= 0 ? sc->materials[v->material] : ut_material_default();
    const ut_camera *c = &sc->camera;
    char *argv[] = { "python3", "bench/volume_peer.py", "render", (char *)p->raw,
                     (char *)p->json, (char *)p->img, "serve", NULL };
    double rmse, max_abs, pct, d0 = v->i2w.m[0][0], ratio = 0, mu = 0, mv = 0;
    ut_render_opts ob = *o;
    bench_peer vp;
    peer_line l;
    FILE *f;
    size_t i;
    char name[64];
    int x, y, k, best = -1, w = o->width, h = o->height;
    for (k = 1; k < 3; k++)
        d0 = v->i2w.m[k][k] < d0 ? v->i2w.m[k][k] : d0;
    if (!p->dir[0] || !(f = peer_volume(p, sc, b->reps, 0))) {
        printf("%-44s skipped: %s\n", "vtk fixed-point", p->dir[0] ? "cannot write" : p->why);
        return;
    }
    fprintf(f, ",\n \"size\": [%d, %d], \"step\": 0.5, \"d0\": %.17g, \"angle\": %.17g,\n"
            " \"threads\": %d,\n", w, h, d0, c->fov_deg, o->threads);
    fprintf(f, " \"from\": [%.17g, %.17g, %.17g], \"at\": [%.17g, %.17g, %.17g],"
            " \"up\": [%.17g, %.17g, %.17g],\n", c->from.x, c->from.y, c->from.z, c->at.x,
            c->at.y, c->at.z, c->up.x, c->up.y, c->up.z);
    fprintf(f, " \"material\": [%g, %g, %g, %g],\n \"transfer\": [", mat.ka, mat.kd, mat.ks,
            mat.shine);
    for (i = 0; i < sc->n_tf; i++)
        fprintf(f, "%s[%.17g, %g, %g, %g, %g]", i ? ", " : "", sc->tf[i].s, sc->tf[i].r,
                sc->tf[i].g, sc->tf[i].b, sc->tf[i].a);
    fprintf(f, "],\n \"lights\": [");
    for (i = 0, k = 0; i < sc->n_lights; i++)
        if (sc->lights[i].kind == UT_LIGHT_KIND_DIRECTIONAL)
            fprintf(f, "%s[[%g, %g, %g], [%g, %g, %g]]", k++ ? ", " : "",
                    sc->lights[i].direction.x, sc->lights[i].direction.y,
                    sc->lights[i].direction.z, sc->lights[i].color.x, sc->lights[i].color.y,
                    sc->lights[i].color.z);
    fprintf(f, "]}\n");
    memset(&l, 0, sizeof l);
    memset(&vp, 0, sizeof vp);
    if (fclose(f) != 0 || !bench_peer_start(&vp, argv, true, vtk_line, &l) || l.tris != -1 ||
        !(f = fopen(p->img, "rb"))) {
        printf("%-44s skipped: %s\n", "vtk fixed-point", vp.why[0] ? vp.why
               : "no image from bench/volume_peer.py");
        bench_peer_stop(&vp);
        return;
    }
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            float px[4] = { 0, 0, 0, 1 };
            if (fread(px, sizeof *px, 3, f) != 3)
                px[0] = px[1] = px[2] = 0;
            ut_image_set(img, x, y, px);
        }
    fclose(f);
    bench_compare(img, ref, &rmse, &max_abs, &pct);
    snprintf(name, sizeof name, "cthead vtkFixedPointVolumeRayCast %d thr", o->threads);
    bench_row(b, SUITE, name, l.r, (double)w * h / 1e6, "Mray/s", rmse, "rmse");
    printf("%-44s max abs %.3g, %.3f%% pixels off by > 1/255 (step 0.5)\n", "", max_abs,
           pct);
    for (k = 0; k < n; k++)
        if (ms[k] > 0 && err[k] <= rmse && (best < 0 || ms[k] < ms[best]))
            best = k;
    if (best >= 0) {
        ob.volume.step = steps[best];
        ratio = vtk_pairs(ctx, sc, &ob, img, &vp, &mu, &mv);
    }
    bench_peer_stop(&vp);
    printf("target: ray caster at least 2x VTK fixed-point mapper's frame rate at equal or "
           "lower error, %d thread%s: %s", o->threads, o->threads > 1 ? "s" : "",
           ratio >= 2 ? "MET" : "NOT MET");
    if (ratio > 0)
        printf(" (%.2fx at step %g, rmse %.4f against VTK's %.4f; the median of %d pairs, "
               "utah %.1f ms, VTK %.1f ms)\n", ratio, steps[best], err[best], rmse, VTK_PAIRS,
               mu, mv);
    else if (best >= 0)
        printf(" (no pairs: %s)\n", vp.why[0] ? vp.why : "the peer stopped");
    else
        printf(" (no step of utah's at or below VTK's error)\n");
}
