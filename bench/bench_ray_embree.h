/* bench/bench_ray_embree.h: bench_ray's Embree 3 peer, included by bench_ray.c once after
 * its rayjob, primary_dir and time_pass: the paired timing (time_pair), the peer's primary
 * and shadow passes over the same rays, and its scene of the same float triangles. */

#ifdef UT_BENCH_EMBREE
/* time_pass for two passes in alternation (a, b, a, b, ...), so that both sample the same
 * phases of a noisy machine; *ratio (may be NULL) gets the median over the reps of
 * time(b) / time(a), each pair taken a moment apart: the peer comparison is made so, over
 * at least PAIR_REPS pairs (a median of 5 pairs moved by several hundredths between runs). */
#define PAIR_REPS 11
static void time_pair(bench_ctx *b, ut_context *ctx, int threads, ut__task_fn fa,
                      ut__task_fn fb, rayjob *j, bench_result *ra, bench_result *rb,
                      double *ratio)
{
    double ta[64], tb[64], q[64];
    int r, reps = b->reps > PAIR_REPS ? b->reps : PAIR_REPS;
    for (r = 0; r < reps && r < 64; r++) {
        double t0 = bench_now_ms();
        if (ut__parallel_for(ctx, threads, RAY_H, fa, j) != UT_OK) {
            printf("ray: FAILED: %s\n", ut_last_error(ctx));
            exit(1);
        }
        ta[r] = bench_now_ms() - t0;
        t0 = bench_now_ms();
        if (ut__parallel_for(ctx, threads, RAY_H, fb, j) != UT_OK) {
            printf("ray: FAILED: %s\n", ut_last_error(ctx));
            exit(1);
        }
        tb[r] = bench_now_ms() - t0;
        q[r] = ta[r] > 0 ? tb[r] / ta[r] : 0;
    }
    if (ratio)
        *ratio = bench_stats(q, r).median;
    *ra = bench_stats(ta, r);
    *rb = bench_stats(tb, r);
}

static void embree_primary(void *user, size_t y, int wk)
{
    rayjob *j = user;
    struct RTCIntersectContext ic;
    int x;
    (void)wk;
    rtcInitIntersectContext(&ic);
    for (x = 0; x < RAY_W; x++) {
        struct RTCRayHit rh;
        ut_vec3d d;
        primary_dir(j, x, (int)y, &d);
        rh.ray.org_x = (float)j->from.x;
        rh.ray.org_y = (float)j->from.y;
        rh.ray.org_z = (float)j->from.z;
        rh.ray.dir_x = (float)d.x;
        rh.ray.dir_y = (float)d.y;
        rh.ray.dir_z = (float)d.z;
        rh.ray.tnear = 0;
        rh.ray.tfar = INFINITY;
        rh.ray.time = 0;
        rh.ray.mask = 0xffffffffu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(j->es, &ic, &rh);
        j->prim_peer[y * RAY_W + (size_t)x] =
            rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? UINT32_MAX : rh.hit.primID;
    }
}

/* tnear 1e-4 (the teapot is about 6 units across): float hit points need an epsilon. */
static void embree_shadow(void *user, size_t y, int wk)
{
    rayjob *j = user;
    struct RTCIntersectContext ic;
    size_t i;
    (void)wk;
    rtcInitIntersectContext(&ic);
    for (i = y * RAY_W; i < (y + 1) * RAY_W; i++) {
        struct RTCRay r;
        if (j->hit[i].prim == UINT32_MAX)
            continue;
        r.org_x = (float)j->org[i].x;
        r.org_y = (float)j->org[i].y;
        r.org_z = (float)j->org[i].z;
        r.dir_x = (float)j->ldir.x;
        r.dir_y = (float)j->ldir.y;
        r.dir_z = (float)j->ldir.z;
        r.tnear = 1e-4f;
        r.tfar = INFINITY;
        r.time = 0;
        r.mask = 0xffffffffu;
        r.id = 0;
        r.flags = 0;
        rtcOccluded1(j->es, &ic, &r);
        j->occl_peer[i] = r.tfar == -INFINITY;
    }
}

/* The same world-space triangles as utah's (as floats), one Embree triangle geometry. */
static int embree_build(const ut__rt *rt, RTCDevice dev, RTCScene *out, double *ms)
{
    double t0 = bench_now_ms();
    RTCScene es = rtcNewScene(dev);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), 3 * rt->n_prims);
    unsigned *ix = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                           3 * sizeof(unsigned), rt->n_prims);
    size_t i;
    int k;
    *out = NULL;
    if (!es || !g || !v || !ix) {
        if (g)
            rtcReleaseGeometry(g);
        if (es)
            rtcReleaseScene(es);
        return 1;
    }
    for (i = 0; i < rt->n_prims; i++)
        for (k = 0; k < 3; k++) {
            v[9 * i + 3 * (size_t)k + 0] = (float)rt->prims[i].p[k].x;
            v[9 * i + 3 * (size_t)k + 1] = (float)rt->prims[i].p[k].y;
            v[9 * i + 3 * (size_t)k + 2] = (float)rt->prims[i].p[k].z;
            ix[3 * i + (size_t)k] = (unsigned)(3 * i + (size_t)k);
        }
    rtcCommitGeometry(g);
    rtcAttachGeometry(es, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(es);
    *ms = bench_now_ms() - t0;
    *out = es;
    return rtcGetDeviceError(dev) != RTC_ERROR_NONE;
}
#endif

