/* src/volume/mc_fe_tmpl.h: flying edges' vertex stage for one voxel type (mc_flying.c
 * includes it once per type with UT_T the C type and UT_NAME(x) the names; they are
 * undefined after): the edge vertices of a layer of voxel rows, with the arithmetic of
 * ut__mc_edge_vertex and ut__mc_edge_normal (the same operations in the same order, in
 * double), the voxels read in their own type. */

/* The voxel gradient at p, voxel i of a row of nx, by differences (mc_normal.c's diff):
 * along x central inside the row, one-sided at its ends; along y and z by the row's y, z. */
UT_INL_HOT ut_vec3d UT_NAME(grad)(const UT_T *p, int i, int nx, fe_diff y, fe_diff z)
{
    ut_vec3d g;
    if (i > 0 && i + 1 < nx) {
        g.x = 0.5 * ((double)p[1] - (double)p[-1]);
    } else {
        fe_diff x = diff_of(i, nx, 1);
        g.x = x.c * ((double)p[x.up] - (double)*(p - x.down));
    }
    g.y = y.c * ((double)p[y.up] - (double)*(p - y.down));
    g.z = z.c * ((double)p[z.up] - (double)*(p - z.down));
    return g;
}

/* The parameter of the isovalue on the grid edge from p to p + step (the signs differ). */
UT_INL_HOT double UT_NAME(param)(const fe_job *jb, const UT_T *p, size_t step)
{
    double fa = (double)p[0] - jb->iso, fb = (double)p[step] - jb->iso;
    return fa / (fa - fb);                      /* the signs differ: fa != fb */
}

/* The vertex n at parameter t on the grid edge from p (voxel i of its row, at index point
 * (x, y, z)) to p + step along axis; the far end is voxel ib of its row, with the
 * differences yb, zb. */
UT_INL_HOT void UT_NAME(vertex)(const fe_job *jb, size_t n, const UT_T *p, size_t step,
                                   int axis, int i, double t, double x, double y, double z,
                                   fe_diff ya, fe_diff za, int ib, fe_diff yb, fe_diff zb,
                                   ut_vec3d *gw)
{
    ut_vec3d ga, gb;
    if (axis == 0)
        x += t;
    else if (axis == 1)
        y += t;
    else
        z += t;
    if (jb->trilinear_n) {
        ga = gb = ut_v3d(0, 0, 0);
    } else {
        ga = UT_NAME(grad)(p, i, jb->nx, ya, za);
        gb = UT_NAME(grad)(p + step, ib, jb->nx, yb, zb);
    }
    put_vertex(jb, n, x, y, z, t, ga, gb, gw);
}

/* The vertices n, n + 1, ... of the nc crossed edges c along axis (step) of the voxel row p
 * at (y, z), in batches of FE_BATCH: the batch's parameters, then its positions and
 * gradients, then its normals made unit (batch_normals), so that the divisions and square
 * roots of a batch overlap instead of each ending a vertex's chain. */
UT_INL_HOT void UT_NAME(edges)(const fe_job *jb, size_t n, const UT_T *p, size_t step,
                                  int axis, const uint32_t *c, int nc, double y, double z,
                                  fe_diff ya, fe_diff za, fe_diff yb, fe_diff zb)
{
    ut_vec3d gw[FE_BATCH];
    double t[FE_BATCH];
    int q, q0, nb;
    for (q0 = 0; q0 < nc; q0 += nb, n += (size_t)nb) {
        nb = nc - q0 < FE_BATCH ? nc - q0 : FE_BATCH;
        for (q = 0; q < nb; q++)
            t[q] = UT_NAME(param)(jb, p + c[q0 + q], step);
        for (q = 0; q < nb; q++) {
            int i = (int)c[q0 + q];
            UT_NAME(vertex)(jb, n + (size_t)q, p + i, step, axis, i, t[q], i, y, z, ya, za,
                            axis == 0 ? i + 1 : i, yb, zb, &gw[q]);
        }
        batch_normals(jb, n, gw, nb);
    }
}

/* Pass 4's edge vertices of layer k's voxel rows (pass_vertices), each row's crossed edges
 * of an axis listed first (crossings) into c, nx long. */
static void UT_NAME(layer)(const fe_job *jb, int k, uint32_t *c)
{
    const UT_T *vox = (const UT_T *)jb->v->data;
    int j, nx = jb->nx, ny = jb->ny, nc;
    size_t sy = (size_t)nx, sz = sy * (size_t)ny;
    fe_diff za = diff_of(k, jb->nz, sz), zb = diff_of(k + 1, jb->nz, sz);
    double z = k;
    for (j = 0; j < ny; j++) {
        size_t r = (size_t)j + (size_t)ny * (size_t)k, base = r * sy, n = jb->row[r].v0;
        const unsigned char *s = jb->sign + base;
        const fe_row *w = &jb->row[r];
        const UT_T *p = vox + base;
        fe_diff ya = diff_of(j, ny, sy), yb = diff_of(j + 1, ny, sy);
        double y = j;
        int a = 0, b = -1;
        nc = crossings(s, 1, w->lo, w->hi - 1, c);
        UT_NAME(edges)(jb, n, p, 1, 0, c, nc, y, z, ya, za, ya, za);
        n += (size_t)nc;
        if (w->cy) {
            span(w, w + 1, s, s + sy, nx, &a, &b);
            nc = crossings(s, sy, a, b, c);
            UT_NAME(edges)(jb, n, p, sy, 1, c, nc, y, z, ya, za, yb, za);
            n += (size_t)nc;
        }
        if (w->cz) {
            span(w, w + ny, s, s + sz, nx, &a, &b);
            nc = crossings(s, sz, a, b, c);
            UT_NAME(edges)(jb, n, p, sz, 2, c, nc, y, z, ya, za, ya, zb);
        }
    }
}
