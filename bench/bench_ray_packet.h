/* bench/bench_ray_packet.h: bench_ray's packet rows, included by bench_ray.c once after its
 * rayjob and primary_ray.  The primary rays of the 512 x 512 view in
 * 4 x 4 pixel blocks: utah's packets (two 8-wide packets a block, rows 0-1 and 2-3, through
 * ut__bvh_closest8) and, when built with Embree 3, one rtcIntersect16 a block on the same
 * float triangles.  A task is a quarter of a block row (32 blocks, 512 rays), as a task of
 * the single-ray rows is one pixel row.  Error: for utah's packets, the percentage of rays
 * whose t or primitive differs from the single-ray walk's (must be 0); for Embree, whose
 * primitive differs from utah's. */

#define BLK 4
#define BLK_PER_TASK (RAY_W / BLK / 4)

typedef struct pkjob {
    rayjob   *j;
    ut__hit  *hit;          /* utah's packet hits, per pixel */
    uint32_t *prim16;       /* the rtcIntersect16 hit primitive per pixel */
} pkjob;

/* The first pixel column and row of task y's blocks. */
static void task_block(size_t y, int *x0, int *y0)
{
    *y0 = (int)(y / 4) * BLK;
    *x0 = (int)(y % 4) * BLK_PER_TASK * BLK;
}

static void utah_packet(void *user, size_t y, int wk)
{
    pkjob *pj = user;
    rayjob *j = pj->j;
    int x0, y0, b, half, i;
    task_block(y, &x0, &y0);
    for (b = 0; b < BLK_PER_TASK; b++)
        for (half = 0; half < 2; half++) {
            ut__ray r[UT__PACKET];
            ut__hit h[UT__PACKET];
            for (i = 0; i < UT__PACKET; i++) {
                int px = x0 + b * BLK + i % BLK, py = y0 + half * 2 + i / BLK;
                primary_ray(j, px, py, &r[i]);
                h[i].t = r[i].tmax;
                h[i].prim = UINT32_MAX;
            }
            ut__bvh_closest8(&j->wk[wk].tc, r, h);
            for (i = 0; i < UT__PACKET; i++) {
                int px = x0 + b * BLK + i % BLK, py = y0 + half * 2 + i / BLK;
                pj->hit[(size_t)py * RAY_W + (size_t)px] = h[i];
            }
        }
}

/* The percentage of rays whose packet hit differs (t or primitive) from the single ray's. */
static double packet_error(const pkjob *pj)
{
    size_t i, npx = (size_t)RAY_W * RAY_H, diff = 0;
    for (i = 0; i < npx; i++)
        diff += pj->hit[i].prim != pj->j->hit[i].prim || pj->hit[i].t != pj->j->hit[i].t;
    return 100.0 * (double)diff / (double)npx;
}

#ifdef UT_BENCH_EMBREE
static void embree_packet(void *user, size_t y, int wk)
{
    pkjob *pj = user;
    rayjob *j = pj->j;
    struct RTCIntersectContext ic;
    int x0, y0, b, i;
    (void)wk;
    rtcInitIntersectContext(&ic);
    task_block(y, &x0, &y0);
    for (b = 0; b < BLK_PER_TASK; b++) {
        RTC_ALIGN(64) struct RTCRayHit16 rh;
        RTC_ALIGN(64) int valid[16];
        for (i = 0; i < 16; i++) {
            ut_vec3d d;
            primary_dir(j, x0 + b * BLK + i % BLK, y0 + i / BLK, &d);
            valid[i] = -1;
            rh.ray.org_x[i] = (float)j->from.x;
            rh.ray.org_y[i] = (float)j->from.y;
            rh.ray.org_z[i] = (float)j->from.z;
            rh.ray.dir_x[i] = (float)d.x;
            rh.ray.dir_y[i] = (float)d.y;
            rh.ray.dir_z[i] = (float)d.z;
            rh.ray.tnear[i] = 0;
            rh.ray.tfar[i] = INFINITY;
            rh.ray.time[i] = 0;
            rh.ray.mask[i] = 0xffffffffu;
            rh.ray.id[i] = 0;
            rh.ray.flags[i] = 0;
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, j->es, &ic, &rh);
        for (i = 0; i < 16; i++)
            pj->prim16[(size_t)(y0 + i / BLK) * RAY_W + (size_t)(x0 + b * BLK + i % BLK)] =
                rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? UINT32_MAX : rh.hit.primID[i];
    }
}

#endif

/* One timed block pass of fn on th threads, in ms. */
static double packet_pass(ut_context *ctx, int th, ut__task_fn fn, pkjob *pj)
{
    double t0 = bench_now_ms();
    if (ut__parallel_for(ctx, th, RAY_H, fn, pj) != UT_OK) {
        printf("ray: FAILED: %s\n", ut_last_error(ctx));
        exit(1);
    }
    return bench_now_ms() - t0;
}

/* utah's packets and (when peer) rtcIntersect16 in alternation, as time_pair; *ratio gets
 * the median of the pairs' time(Embree) / time(utah). */
static void packet_pair(bench_ctx *b, ut_context *ctx, int th, pkjob *pj, bool peer,
                        bench_result *ru, bench_result *re, double *ratio)
{
    double ta[64], tb[64], q[64];
    int r, reps = b->reps > 11 ? b->reps : 11;
    (void)peer;
    for (r = 0; r < reps && r < 64; r++) {
        ta[r] = packet_pass(ctx, th, utah_packet, pj);
        tb[r] = 0;
#ifdef UT_BENCH_EMBREE
        if (peer)
            tb[r] = packet_pass(ctx, th, embree_packet, pj);
#endif
        q[r] = ta[r] > 0 ? tb[r] / ta[r] : 0;
    }
    *ratio = bench_stats(q, r).median;
    *ru = bench_stats(ta, r);
    *re = bench_stats(tb, r);
}

/* The packet rows of teapot size s at 1 and 2 threads (after the single-ray primary rows,
 * whose hits j->hit holds): utah's packets, and rtcIntersect16 beside them when peer. */
static int packet_rows(bench_ctx *b, ut_context *ctx, rayjob *j, int s, bool peer,
                       double pk[4][2], double p16[4][2], double pratio[4][2])
{
    size_t npx = (size_t)RAY_W * RAY_H;
    pkjob pj;
    char label[96];
    int th;
    pj.j = j;
    pj.hit = malloc(npx * sizeof *pj.hit);
    pj.prim16 = malloc(npx * sizeof *pj.prim16);
    if (!pj.hit || !pj.prim16) {
        printf("ray: out of memory\n");
        free(pj.hit);
        free(pj.prim16);
        return 1;
    }
    for (th = 1; th <= 2; th++) {
        bench_result ru, re;
        packet_pair(b, ctx, th, &pj, peer, &ru, &re, &pratio[s][th - 1]);
        snprintf(label, sizeof label, "teapot %lu tri primary packets 4x4 %dt",
                 (unsigned long)j->rt->n_prims, th);
        bench_row(b, "ray", label, ru, (double)npx / 1e6, "Mrays/s", packet_error(&pj),
                  "% rays");
        pk[s][th - 1] = (double)npx / 1e3 / ru.median;
        if (peer) {
            size_t i, diff = 0;
            for (i = 0; i < npx; i++)
                diff += pj.prim16[i] != j->hit[i].prim;
            snprintf(label, sizeof label, "embree %lu tri primary rtcIntersect16 %dt",
                     (unsigned long)j->rt->n_prims, th);
            bench_row(b, "ray", label, re, (double)npx / 1e6, "Mrays/s",
                      100.0 * (double)diff / (double)npx, "% rays");
            p16[s][th - 1] = (double)npx / 1e3 / re.median;
        }
    }
    free(pj.hit);
    free(pj.prim16);
    return 0;
}
