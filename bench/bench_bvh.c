/* bench/bench_bvh.c: BVH build speed and quality against Embree 4.
 * Scenes: the Stanford bunny (../shared/data/bun_zipper.ply, 69k triangles), the teapot
 * tessellated to 102k triangles (scenes/teapot.bpt, 40 x 40 per patch) and a 1M-triangle
 * latitude-longitude sphere made here.  Per scene: the BVH build alone (ut__bvh_build_kept
 * on the flattened primitives, kept trees off: references, binning, compaction, quads and
 * leaf slots) at 1 and 2 threads, its wall time in the row and, on the line after it, its
 * CPU time (user + system of every thread) and the wall time of each step
 * (ut__rt.phase_ms), with as error the nodes, leaf order entries and quads that differ
 * between the two builds (must be 0: the tree does not depend on the thread count); the
 * build's scratch is the block the context keeps, so builds after the first reuse its pages;
 * the SAH cost of the tree (0.125 per interior node, 1 per primitive test, each weighted by
 * its box area over the root's); 512 x 512 primary rays at 1 thread (ut__bvh_closest),
 * with the walk chosen at run time (AVX box tests) and with the SSE2 one, the error being
 * the % of rays whose hit (primitive, t) differs from the uniform grid's.
 * Embree's rows come from bench/embree_peer.py (python3 with embreex, which bundles
 * libembree4) in its paired mode: each utah build is followed by one rtcCommitScene at the
 * same thread count (then a pause of PEER_SETTLE_MS: a utah build started at once after one
 * of Embree's ran slower), and each pass of utah's primary rays (the walk chosen at run
 * time) by one rtcIntersect1 pass over the same rays (as floats), the error being the % of
 * rays whose hit primitive differs from utah's; --reps of each, at least MIN_PAIRS.
 * Each scene's physical limits follow its utah rows (limit_rows): a memcpy of the build's
 * bytes and the primary rays' loop without the walk.
 * Ray packets (src/ray/packet.c): the same rays in 4 x 2 pixel blocks, single rays and
 * packets of 8 with each lane test the CPU has (plain C, SSE2, AVX2), then shadow rays from
 * their hits to a point light above the scene (a block as one packet when all 8 hit), the
 * error being the % of rays whose result (primitive and t bit for bit; occluded or not)
 * differs from the single rays'.  Embree's rtcIntersect16 is not reachable through embreex
 * (rtcIntersect1 only): that row is skipped with the reason (bench_ray has it, through Embree
 * 3's C API).  Without python3 or embreex those rows are skipped with the reason.  Two targets
 * are printed as MET / NOT MET, each judged by the median over the pairs of Embree's time /
 * utah's (a ratio taken a moment apart, which a phase change of the machine moves far less
 * than a ratio of medians): the build at least half Embree's speed at the same thread count,
 * and primary rays at least 1x rtcIntersect1.
 * Usage: bench_bvh [--csv FILE] [--reps N] */
#include "bench_scenes.h"
#include "bench_peer.h"
#include "ray/ray.h"
#include <math.h>
#include <sys/resource.h>
#include <unistd.h>

#define RAYS_W 512
#define RAYS_H 512
#define N_RAYS ((size_t)RAYS_W * RAYS_H)

static const char *shared_root(void)
{
    const char *r = getenv("UT_SHARED");
    return r ? r : "../shared";
}

/* A unit sphere of 2 * rings * segs triangles (the pole rows degenerate). */
static ut_scene *sphere_scene(ut_context *ctx, int rings, int segs)
{
    size_t nv = (size_t)(rings + 1) * (size_t)(segs + 1), nt = 2 * (size_t)rings * segs, t = 0;
    ut_vec3f *pos = malloc(nv * sizeof *pos);
    uint32_t *idx = malloc(3 * nt * sizeof *idx);
    ut_mesh_desc md;
    ut_mesh *mesh = NULL;
    ut_scene *sc = NULL;
    int i, j;
    if (!pos || !idx)
        exit(1);
    for (i = 0; i <= rings; i++)
        for (j = 0; j <= segs; j++) {
            double th = 3.14159265358979323846 * i / rings, ph = 6.283185307179586 * j / segs;
            ut_vec3f *p = &pos[(size_t)i * (segs + 1) + j];
            p->x = (float)(sin(th) * cos(ph));
            p->y = (float)cos(th);
            p->z = (float)(sin(th) * sin(ph));
        }
    for (i = 0; i < rings; i++)
        for (j = 0; j < segs; j++) {
            uint32_t a = (uint32_t)(i * (segs + 1) + j), b = a + 1, c = a + (uint32_t)segs + 1,
                     d = c + 1;
            idx[t++] = a; idx[t++] = c; idx[t++] = b;
            idx[t++] = b; idx[t++] = c; idx[t++] = d;
        }
    memset(&md, 0, sizeof md);
    md.n_positions = nv;
    md.positions = pos;
    md.n_tris = nt;
    md.pos_idx = idx;
    if (ut_mesh_create(ctx, &md, &mesh) != UT_OK || ut_scene_create(ctx, &sc) != UT_OK ||
        ut_scene_add_mesh(sc, mesh, -1, NULL) != UT_OK) {
        fprintf(stderr, "bench: sphere: %s\n", ut_last_error(ctx));
        exit(1);
    }
    ut_mesh_free(mesh);
    free(pos);
    free(idx);
    return sc;
}

static double box_area(const float lo[3], const float hi[3])
{
    double x = (double)hi[0] - lo[0], y = (double)hi[1] - lo[1], z = (double)hi[2] - lo[2];
    return x >= 0 ? 2 * (x * y + y * z + z * x) : 0;
}

/* The binary tree's SAH cost (the builder's constants). */
static double sah_cost(const ut__rt *rt)
{
    double root = box_area(rt->nodes[0].lo, rt->nodes[0].hi), c = 0;
    size_t i;
    for (i = 0; i < rt->n_nodes; i++) {
        const ut__bvh_node *nd = &rt->nodes[i];
        c += box_area(nd->lo, nd->hi) / root * (nd->count ? (double)nd->count : 0.125);
    }
    return c;
}

/* 512 x 512 pinhole rays at the scene's box from +z (a 40 degree view that holds it). */
static void make_rays(const ut__rt *rt, double (*ray)[6])
{
    double c[3], r = 0, tn = tan(20 * 3.14159265358979323846 / 180);
    size_t x, y;
    int k;
    for (k = 0; k < 3; k++) {
        double h = 0.5 * (rt->hi[k] - rt->lo[k]);
        c[k] = 0.5 * (rt->lo[k] + rt->hi[k]);
        r += h * h;
    }
    r = sqrt(r);
    for (y = 0; y < RAYS_H; y++)
        for (x = 0; x < RAYS_W; x++) {
            double *q = ray[y * RAYS_W + x];
            q[0] = c[0] + 0.3 * r;
            q[1] = c[1] + 0.2 * r;
            q[2] = c[2] + 1.2 * r / tn;
            q[3] = c[0] + (2 * (x + 0.5) / RAYS_W - 1) * 1.2 * r - q[0];
            q[4] = c[1] + (1 - 2 * (y + 0.5) / RAYS_H) * 1.2 * r - q[1];
            q[5] = c[2] - q[2];
        }
}

/* The ray of q (origin, direction), set up. */
static void ray_of(const double q[6], ut__ray *r)
{
    r->o = ut__v3(q[0], q[1], q[2]);
    r->d = ut__v3(q[3], q[4], q[5]);
    r->tmin = 0;
    r->tmax = HUGE_VAL;
    ut__ray_setup(r);
}

/* Primary rays through ut__bvh_closest, or the grid's walk when mail is not NULL (its
 * mailboxes, n_prims zeros): the time, the hit primitive per ray into prim and its distance
 * into dist. */
static double trace_rays(const ut__rt *rt, double (*ray)[6], uint32_t *mail, uint32_t *prim,
                         double *dist)
{
    ut__rcount cnt;
    ut__tctx tc;
    size_t i;
    double t0 = bench_now_ms();
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = rt;
    tc.cnt = &cnt;
    tc.mail = mail;
    for (i = 0; i < N_RAYS; i++) {
        ut__ray r;
        ut__hit h;
        ray_of(ray[i], &r);
        h.t = HUGE_VAL;
        h.prim = UINT32_MAX;
        if (mail)
            ut__grid_closest(&tc, &r, &h);
        else
            ut__bvh_closest(&tc, &r, &h);
        prim[i] = h.prim;
        dist[i] = h.t;
    }
    return bench_now_ms() - t0;
}

/* The physical limits beside a scene's rows: a memcpy of as many bytes as the build reads
 * (a padded double box per primitive) and writes (the binary nodes, the leaf order, the
 * quads and the leaf slots), one thread; and the primary rays' loop of trace_rays with the
 * walk left out (each ray made and set up, a miss and a sum of its shear and 1/d along its
 * major axis stored): the floor under its rows. */
static void limit_rows(bench_ctx *b, const ut__rt *rt, const char *name, double (*ray)[6],
                       uint32_t *prim, double *dist)
{
    size_t bytes = rt->n_prims * sizeof *rt->box + rt->n_nodes * sizeof *rt->nodes +
                   rt->n_prims * sizeof *rt->order + rt->n_bvh4 * sizeof *rt->bvh4 +
                   rt->n_prims * (rt->leaf_f ? sizeof *rt->leaf_f : sizeof *rt->leaf);
    char label[96];
    double t[64];
    int r;
    size_t i;
    snprintf(label, sizeof label, "%s limit: memcpy of the build's %.1f MB", name,
             (double)bytes / 1e6);
    bench_row(b, "bvh", label, bench_memcpy_limit(bytes, b->reps), (double)bytes / 1e6, "MB/s",
              -1, NULL);
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = bench_now_ms();
        for (i = 0; i < N_RAYS; i++) {
            ut__ray q;
            ray_of(ray[i], &q);
            prim[i] = UINT32_MAX;
            dist[i] = q.sx + q.sy + q.sz + q.inv[q.kz];
        }
        t[r] = bench_now_ms() - t0;
    }
    snprintf(label, sizeof label, "%s limit: primary rays made, no walk", name);
    bench_row(b, "bvh", label, bench_stats(t, r), (double)N_RAYS / 1e6, "Mrays/s", -1, NULL);
}

/* The reference for the BVH's hits: the uniform grid's (another accelerator, the same
 * closest-hit rule) into gp, gd. */
static void grid_ref(ut_context *ctx, const ut_scene *sc, double (*ray)[6], uint32_t *gp,
                     double *gd)
{
    ut__rt g;
    uint32_t *mail;
    if (ut__rt_build(ctx, sc, 40, UT_ACCEL_GRID, &g) != UT_OK ||
        !(mail = calloc(g.n_prims, sizeof *mail)))
        exit(1);
    trace_rays(&g, ray, mail, gp, gd);
    ut__rt_free(&g);
    free(mail);
}

/* The % of rays whose primitive or distance differs from the reference's. */
static double ray_diff(const uint32_t *prim, const double *dist, const uint32_t *gp,
                       const double *gd)
{
    size_t i, diff = 0;
    for (i = 0; i < N_RAYS; i++)
        diff += gp[i] != prim[i] || (prim[i] != UINT32_MAX && gd[i] != dist[i]);
    return 100.0 * (double)diff / N_RAYS;
}

/* utah's primary-ray rows: the walk chosen at run time (AVX box tests where the CPU has
 * them), then the SSE2 walk, each against the grid. */
static void utah_ray_rows(bench_ctx *b, ut_context *ctx, const ut_scene *sc, ut__rt *rt,
                          const char *name, double (*ray)[6], uint32_t *prim, double *dist)
{
    uint32_t *gp = malloc(N_RAYS * sizeof *gp);
    double *gd = malloc(N_RAYS * sizeof *gd), t[64];
    char label[96];
    int r, w;
    bool avx = rt->walk_avx;
    if (!gp || !gd)
        exit(1);
    grid_ref(ctx, sc, ray, gp, gd);
    for (w = avx ? 0 : 1; w < 2; w++) {
        rt->walk_avx = w == 0;
        for (r = 0; r < b->reps && r < 64; r++)
            t[r] = trace_rays(rt, ray, NULL, prim, dist);
        snprintf(label, sizeof label, "%s primary 1t (utah, %s walk)", name,
                 w == 0 ? "AVX" : "SSE2");
        bench_row(b, "bvh", label, bench_stats(t, r), (double)N_RAYS / 1e6, "Mrays/s",
                  ray_diff(prim, dist, gp, gd), "% rays != grid");
    }
    if (!avx)
        printf("bvh: %s: the AVX walk row skipped: no AVX on this CPU\n", name);
    rt->walk_avx = avx;
    free(gp);
    free(gd);
}

/* The rays of 4 x 2 pixel block k (the pixels' rays in row order) set up for tracing. */
static void block_rays(double (*ray)[6], size_t k, ut__ray r[UT__PACKET])
{
    size_t bx = k % (RAYS_W / 4), by = k / (RAYS_W / 4);
    int i;
    for (i = 0; i < UT__PACKET; i++)
        ray_of(ray[(2 * by + (size_t)i / 4) * RAYS_W + 4 * bx + (size_t)i % 4], &r[i]);
}

/* Primary rays in 4 x 2 blocks (packets, or ray by ray: single), then shadow rays from their
 * hits towards a point light above the scene (a block's as one packet when all 8 hit, else
 * ray by ray, as the tracer does): the two times, the primary hits into prim / dist and
 * the shadow results into occl, the shadow rays' count into *n_shadow. */
static void block_trace(const ut__rt *rt, double (*ray)[6], bool packets, double ms[2],
                        uint32_t *prim, double *dist, uint8_t *occl, size_t *n_shadow)
{
    ut__rcount cnt;
    ut__tctx tc;
    size_t k, nb = N_RAYS / UT__PACKET;
    double t0, lp[3];
    int i, j;
    memset(&cnt, 0, sizeof cnt);
    memset(&tc, 0, sizeof tc);
    tc.rt = rt;
    tc.cnt = &cnt;
    for (j = 0; j < 3; j++)
        lp[j] = rt->hi[j] + (j == 1 ? 2 : 1) * (rt->hi[j] - rt->lo[j]);
    t0 = bench_now_ms();
    for (k = 0; k < nb; k++) {
        ut__ray r[UT__PACKET];
        ut__hit h[UT__PACKET];
        block_rays(ray, k, r);
        for (i = 0; i < UT__PACKET; i++) {
            h[i].t = HUGE_VAL;
            h[i].prim = UINT32_MAX;
        }
        if (packets)
            ut__bvh_closest8(&tc, r, h);
        else
            for (i = 0; i < UT__PACKET; i++)
                ut__bvh_closest(&tc, &r[i], &h[i]);
        for (i = 0; i < UT__PACKET; i++) {
            prim[k * UT__PACKET + i] = h[i].prim;
            dist[k * UT__PACKET + i] = h[i].t;
        }
    }
    ms[0] = bench_now_ms() - t0;
    *n_shadow = 0;
    t0 = bench_now_ms();
    for (k = 0; k < nb; k++) {
        ut__ray r[UT__PACKET], s[UT__PACKET];
        unsigned all = 0, o = 0;
        block_rays(ray, k, r);
        for (i = 0; i < UT__PACKET; i++) {
            size_t q = k * UT__PACKET + i;
            ut__d3 p = ut__v3_add(r[i].o, ut__v3_scale(r[i].d, dist[q]));
            if (prim[q] == UINT32_MAX)
                continue;
            all |= 1u << i;
            s[i].o = p;
            s[i].d = ut__v3(lp[0] - p.x, lp[1] - p.y, lp[2] - p.z);
            s[i].tmin = 1e-9;
            s[i].tmax = 1;
            ut__ray_setup(&s[i]);
            (*n_shadow)++;
        }
        if (packets && all == (1u << UT__PACKET) - 1)
            o = ut__bvh_any8(&tc, s);
        else
            for (i = 0; i < UT__PACKET; i++)
                if (all >> i & 1)
                    o |= (unsigned)ut__bvh_any(&tc, &s[i]) << i;
        for (i = 0; i < UT__PACKET; i++)
            occl[k * UT__PACKET + i] = (uint8_t)(o >> i & 1);
    }
    ms[1] = bench_now_ms() - t0;
}

/* Packet rows: primary and shadow rays single and in packets of 8 (each lane test the CPU
 * has), the error the % of rays whose result differs from the single rays'. */
static void packet_rows(bench_ctx *b, ut__rt *rt, const char *name, double (*ray)[6])
{
    static const char *const isa[3] = { "C", "SSE2", "AVX2" };
    uint32_t *sp = malloc(N_RAYS * sizeof *sp), *pp = malloc(N_RAYS * sizeof *pp);
    double *sd = malloc(N_RAYS * sizeof *sd), *pd = malloc(N_RAYS * sizeof *pd);
    uint8_t *so = malloc(N_RAYS), *po = malloc(N_RAYS);
    double t[2][64], ms[2];
    size_t ns = 0, i;
    int v, r, keep = rt->packet;
    char label[96];
    if (!sp || !pp || !sd || !pd || !so || !po)
        exit(1);
    for (v = -1; v <= keep; v++) {
        size_t d0 = 0, d1 = 0;
        if (v >= 0)
            rt->packet = v;
        for (r = 0; r < b->reps && r < 64; r++) {
            block_trace(rt, ray, v >= 0, ms, v < 0 ? sp : pp, v < 0 ? sd : pd, v < 0 ? so : po,
                        &ns);
            t[0][r] = ms[0];
            t[1][r] = ms[1];
        }
        for (i = 0; v >= 0 && i < N_RAYS; i++) {
            d0 += sp[i] != pp[i] || memcmp(&sd[i], &pd[i], sizeof sd[i]) != 0;
            d1 += so[i] != po[i];
        }
        if (v < 0)
            snprintf(label, sizeof label, "%s primary 1t (utah, single rays)", name);
        else
            snprintf(label, sizeof label, "%s primary 1t (utah, packet 8 %s)", name, isa[v]);
        bench_row(b, "bvh", label, bench_stats(t[0], r), (double)N_RAYS / 1e6, "Mrays/s",
                  v < 0 ? -1 : 100.0 * (double)d0 / N_RAYS, "% rays != single");
        snprintf(label, sizeof label, "%s shadow 1t (utah, %s%s)", name,
                 v < 0 ? "single rays" : "packet 8 ", v < 0 ? "" : isa[v]);
        bench_row(b, "bvh", label, bench_stats(t[1], r), (double)ns / 1e6, "Mrays/s",
                  v < 0 ? -1 : 100.0 * (double)d1 / (ns ? (double)ns : 1), "% rays != single");
    }
    printf("embree: %s: the rtcIntersect16 packet row skipped: embreex has rtcIntersect1 "
           "only (compare the rtcIntersect1 row)\n", name);
    rt->packet = keep;
    free(sp);
    free(pp);
    free(sd);
    free(pd);
    free(so);
    free(po);
}

/* The peer's scene file (bench/embree_peer.py's format); false when it cannot be written. */
static bool write_peer_file(const char *path, const ut__rt *rt, double (*ray)[6])
{
    FILE *f = fopen(path, "wb");
    uint32_t hd[2];
    size_t i;
    bool ok = f != NULL;
    hd[0] = (uint32_t)rt->n_prims;
    hd[1] = (uint32_t)N_RAYS;
    ok = ok && fwrite(hd, sizeof hd, 1, f) == 1;
    for (i = 0; ok && i < rt->n_prims; i++) {
        float v[9];
        int k;
        for (k = 0; k < 9; k++)
            v[k] = (float)ut__v3_comp(rt->prims[i].p[k / 3], k % 3);
        ok = fwrite(v, sizeof v, 1, f) == 1;
    }
    for (i = 0; ok && i < N_RAYS; i++) {
        float v[6];
        int k;
        for (k = 0; k < 6; k++)
            v[k] = (float)ray[i][k];
        ok = fwrite(v, sizeof v, 1, f) == 1;
    }
    if (f && fclose(f) != 0)
        ok = false;
    return ok;
}

/* The peer in its paired mode (bench/embree_peer.py SCENE serve, bench_peer.h). */
typedef bench_peer peer;

static bool peer_start(const char *path, peer *p)
{
    char *argv[] = { "python3", "bench/embree_peer.py", (char *)path, "serve", NULL };
    return bench_peer_start(p, argv, false, NULL, NULL);
}

/* The peer's ms for request req ("build 1", "build 2", "trace"); false (p->why) if it
 * skipped it or is gone. */
static bool peer_ask(peer *p, const char *req, double *ms)
{
    char line[256];
    int th;
    if (!bench_peer_ask(p, req, line, sizeof line))
        return false;
    if (sscanf(line, "build %d %lf", &th, ms) == 2 || sscanf(line, "trace1 %lf", ms) == 1)
        return true;
    snprintf(p->why, sizeof p->why, "%.150s", line);
    return false;
}

/* Stop the peer (whatever peer_start left); the hit primitives of its last trace into hits
 * (false: none). */
static bool peer_stop(peer *p, const char *path, int32_t *hits)
{
    char hp[300];
    FILE *h;
    bool ok;
    bench_peer_stop(p);
    snprintf(hp, sizeof hp, "%s.hits", path);
    ok = (h = fopen(hp, "rb")) != NULL && fread(hits, sizeof *hits, N_RAYS, h) == N_RAYS;
    if (h)
        fclose(h);
    remove(hp);
    return ok;
}

/* Per scene and thread count: utah's and Embree's median build ms and the median over the
 * pairs of Embree's ms / utah's (utah's speed relative to Embree's); per scene the same for
 * the primary rays (0: not measured). */
typedef struct versus { double utah, peer, ratio; } versus;
typedef struct targets { versus build[3][2], ray[3]; } targets;

/* CPU ms (user + system) of this process so far: the calling thread's and the workers'. */
static double self_cpu_ms(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
}

/* The scene's primitives (no accelerator), then its BVH built at th threads alone: rt and
 * the build's wall ms in rt->build_ms, its CPU ms (every thread's) into *cpu. */
static void build_once(ut_context *ctx, const ut_scene *sc, const char *name, int th,
                       ut__rt *rt, double *cpu)
{
    double t0, c0;
    if (ut__rt_build_threads(ctx, sc, 40, UT_ACCEL_NONE, th, rt) != UT_OK) {
        printf("bvh: %s: %s\n", name, ut_last_error(ctx));
        exit(1);
    }
    rt->accel = UT_ACCEL_BVH;
    c0 = self_cpu_ms();
    t0 = bench_now_ms();
    if (ut__bvh_build_kept(rt, th) != UT_OK) {
        printf("bvh: %s: %s\n", name, ut_last_error(ctx));
        exit(1);
    }
    rt->build_ms = bench_now_ms() - t0;
    *cpu = self_cpu_ms() - c0;
}

#define MIN_PAIRS 9             /* pairs of builds and of traces, whatever --reps says */
#define PEER_SETTLE_MS 20

/* The pairs (and utah's repetitions) a comparison takes: --reps, at least MIN_PAIRS. */
static int pairs_of(const bench_ctx *b)
{
    return b->reps < MIN_PAIRS ? MIN_PAIRS : b->reps < 64 ? b->reps : 64;
}

/* A paired comparison: utah's times t and the peer's pe over n pairs (the peer answered
 * n_peer of them: all, or no comparison), their medians and the median over the pairs of
 * pe / t.  The arrays are left as they are (bench_stats sorts: copies). */
static versus pair_stats(const double *t, const double *pe, int n, int n_peer)
{
    versus v = { 0, 0, 0 };
    double q[64], tc[64], pc[64];
    int r;
    if (n == 0 || n_peer < n)
        return v;
    for (r = 0; r < n; r++) {
        tc[r] = t[r];
        pc[r] = pe[r];
        q[r] = pe[r] / t[r];
    }
    v.utah = bench_stats(tc, n).median;
    v.peer = bench_stats(pc, n).median;
    v.ratio = bench_stats(q, n).median;
    return v;
}

/* Build the scene's BVH reps times at each thread count, each build followed by the peer's
 * (when it runs); rows, the per-step medians and the CPU time, and the determinism check. */
static void build_rows(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const char *name,
                       versus out[2], ut__rt *keep, peer *p)
{
    static const char *const step[UT__BVH_PHASES] = { "refs", "top", "subtrees", "nodes",
                                                      "quads", "leaves" };
    /* after each of Embree's builds: utah's two-thread teapot build started at once ran at
     * 0.54x of Embree's speed, after a 50 ms pause at 0.70x (Embree's threads still busy) */
    const struct timespec settle = { 0, PEER_SETTLE_MS * 1000000L };
    ut__rt rt[2];
    int th, k, n = pairs_of(b);
    for (th = 1; th <= 2; th++) {
        double t[64], pe[64], cpu[64], ph[UT__BVH_PHASES][64];
        int r, n_peer = 0;
        char label[96], req[16];
        size_t diff = 0;
        snprintf(req, sizeof req, "build %d", th);
        for (r = 0; r < n; r++) {
            build_once(ctx, sc, name, th, &rt[th - 1], &cpu[r]);
            t[r] = rt[th - 1].build_ms;
            if (n_peer == r && peer_ask(p, req, &pe[r])) {
                n_peer++;
                nanosleep(&settle, NULL);
            }
            for (k = 0; k < UT__BVH_PHASES; k++)
                ph[k][r] = rt[th - 1].phase_ms[k];
            if (r + 1 < n)
                ut__rt_free(&rt[th - 1]);
        }
        if (th == 2) {
            diff = rt[0].n_nodes != rt[1].n_nodes ? rt[0].n_nodes + rt[1].n_nodes : 0;
            for (k = 0; !diff && (size_t)k < rt[0].n_nodes; k++)
                diff += memcmp(&rt[0].nodes[k], &rt[1].nodes[k], sizeof rt[0].nodes[k]) != 0;
            diff += rt[0].n_prims != rt[1].n_prims ||
                    memcmp(rt[0].order, rt[1].order, rt[0].n_prims * sizeof *rt[0].order);
            diff += rt[0].n_bvh4 != rt[1].n_bvh4 ||
                    memcmp(rt[0].bvh4, rt[1].bvh4, rt[0].n_bvh4 * sizeof *rt[0].bvh4);
        }
        out[th - 1] = pair_stats(t, pe, r, n_peer);
        snprintf(label, sizeof label, "%s %lu tri build %dt (SAH %.3f)", name,
                 (unsigned long)rt[th - 1].n_prims, th, sah_cost(&rt[th - 1]));
        bench_row(b, "bvh", label, bench_stats(t, r), (double)rt[th - 1].n_prims / 1e6,
                  "Mtri/s", th == 2 ? (double)diff : -1, "nodes != 1t");
        printf("bvh: %s build %dt: CPU %.1f ms (median, every thread); wall ms by step:", name,
               th, bench_stats(cpu, r).median);
        for (k = 0; k < UT__BVH_PHASES; k++)
            printf(" %s %.1f", step[k], bench_stats(ph[k], r).median);
        printf("\n");
        snprintf(label, sizeof label, "%s build %dt (embree rtcCommitScene)", name, th);
        if (out[th - 1].ratio > 0)
            bench_row(b, "bvh", label, bench_stats(pe, r), (double)rt[th - 1].n_prims / 1e6,
                      "Mtri/s", -1, NULL);
    }
    ut__rt_free(&rt[1]);
    *keep = rt[0];
}

/* One scene: the peer started on its triangles and rays, utah's rows with the peer's
 * paired with them (each utah build or trace, then the peer's). */
static void scene_rows(bench_ctx *b, ut_context *ctx, const ut_scene *sc, const char *name,
                       versus build[2], versus *rays)
{
    ut__rt rt;
    double (*ray)[6] = malloc(N_RAYS * sizeof *ray), *dist = malloc(N_RAYS * sizeof(double));
    uint32_t *prim = malloc(N_RAYS * sizeof *prim);
    int32_t *hits = malloc(N_RAYS * sizeof *hits);
    char path[] = "/tmp/utah_bvh_XXXXXX", label[96];
    double tu[64], te[64];
    int fd, r, n_peer = 0;
    peer p;
    if (!ray || !prim || !hits || !dist)
        exit(1);
    if (ut__rt_build_threads(ctx, sc, 40, UT_ACCEL_NONE, 1, &rt) != UT_OK) {
        printf("bvh: %s: %s\n", name, ut_last_error(ctx));
        exit(1);
    }
    make_rays(&rt, ray);                /* the scene's box: the same for every build below */
    if ((fd = mkstemp(path)) < 0 || close(fd) != 0 || !write_peer_file(path, &rt, ray)) {
        memset(&p, 0, sizeof p);
        snprintf(p.why, sizeof p.why, "cannot write the scene file");
    } else {
        peer_start(path, &p);
    }
    ut__rt_free(&rt);
    build_rows(b, ctx, sc, name, build, &rt, &p);
    utah_ray_rows(b, ctx, sc, &rt, name, ray, prim, dist);
    limit_rows(b, &rt, name, ray, prim, dist);
    for (r = 0; r < pairs_of(b); r++) {        /* primary rays in pairs */
        tu[r] = trace_rays(&rt, ray, NULL, prim, dist);
        n_peer += n_peer == r && peer_ask(&p, "trace", &te[r]);
    }
    packet_rows(b, &rt, name, ray);
    if (peer_stop(&p, path, hits) && n_peer == r) {
        size_t i, diff = 0;
        for (i = 0; i < N_RAYS; i++)
            diff += (uint32_t)hits[i] != prim[i];
        *rays = pair_stats(tu, te, r, n_peer);
        snprintf(label, sizeof label, "%s primary 1t (embree rtcIntersect1)", name);
        bench_row(b, "bvh", label, bench_stats(te, r), (double)N_RAYS / 1e6, "Mrays/s",
                  100.0 * (double)diff / N_RAYS, "% rays");
    } else {
        printf("embree: %s: skipped: %s\n", name, p.why[0] ? p.why : "no numbers");
    }
    remove(path);
    ut__rt_free(&rt);
    free(ray);
    free(prim);
    free(hits);
    free(dist);
}

int main(int argc, char **argv)
{
    static const char *const names[3] = { "bunny", "teapot", "sphere" };
    bench_ctx b;
    ut_context *ctx = NULL;
    targets tg;
    char bun[512];
    int s, th, ok = 1, any = 0;
    bench_init(&b, argc, argv);
    memset(&tg, 0, sizeof tg);
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    ut__test_switch(ctx, "kept-trees", false);   /* each rep builds its tree (bench_frames) */
    bench_header("bvh: build ms and Mtri/s; primary rays 512x512; error: nodes != the 1t tree,"
                 " % rays != utah");
    snprintf(bun, sizeof bun, "%s/data/bun_zipper.ply", shared_root());
    for (s = 0; s < 3; s++) {
        ut_scene *sc = NULL;
        if (s == 0 && (access(bun, R_OK) != 0 || ut_scene_load(ctx, bun, &sc) != UT_OK)) {
            printf("bvh: bunny: skipped: %s not readable\n", bun);
            continue;
        }
        if (s == 1)
            sc = bench_teapot(ctx, RAYS_W, RAYS_H, 40);
        if (s == 2)
            sc = sphere_scene(ctx, 500, 1000);
        scene_rows(&b, ctx, sc, names[s], tg.build[s], &tg.ray[s]);
        ut_scene_free(sc);
    }
    for (s = 0; s < 3; s++)
        for (th = 0; th < 2; th++)
            if (tg.build[s][th].ratio > 0) {
                const versus *v = &tg.build[s][th];
                any = 1;
                ok &= v->ratio >= 0.5;
                printf("target: %s build %dt: utah %.1f ms, Embree %.1f ms (medians); utah is "
                       "%.2fx Embree's speed (the median of %d pairs)\n", names[s], th + 1,
                       v->utah, v->peer, v->ratio, pairs_of(&b));
            }
    printf("target: BVH build at least half Embree's speed: %s\n",
           any ? (ok ? "MET" : "NOT MET") : "not measured (no Embree peer)");
    for (s = 0, ok = 1, any = 0; s < 3; s++)
        if (tg.ray[s].ratio > 0) {
            any = 1;
            ok &= tg.ray[s].ratio >= 1.0;
            printf("target: %s primary 1t: utah %.1f ms, Embree %.1f ms (medians); %.2fx "
                   "rtcIntersect1 (the median of %d pairs)\n", names[s], tg.ray[s].utah,
                   tg.ray[s].peer, tg.ray[s].ratio, pairs_of(&b));
        }
    printf("target: primary rays at least 1x Embree's rtcIntersect1: %s\n",
           any ? (ok ? "MET" : "NOT MET") : "not measured (no Embree peer)");
    ut_context_destroy(ctx);
    return 0;
}
