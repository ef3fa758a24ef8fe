/* src/io/wr_obj.c: Wavefront OBJ output of a mesh (ut_mesh_write_obj), written atomically
 * through ut__outfile.  Numbers are printed with %.9g, which round-trips every float, so a
 * mesh read back has the same positions bit for bit (and stays watertight). */
#include "io.h"
#include "utah/geom.h"
#include <string.h>

ut_status ut_mesh_write_obj(ut_context *ctx, const ut_mesh *m, const char *path)
{
    return ut_mesh_write_obj_opts(ctx, m, path, NULL);
}

ut_status ut_mesh_write_obj_opts(ut_context *ctx, const ut_mesh *m, const char *path,
                                 const ut_write_opts *opts)
{
    ut__outfile of;
    ut_status st;
    size_t i;
    if (!ctx || !m || !path)
        return ut__fail(ctx, UT_ERR_ARG, "ut_mesh_write_obj: NULL argument");
    if ((st = ut__out_open(ctx, path, opts, &of)) != UT_OK)
        return st;
    fprintf(of.fp, "# utah mesh: %lu vertices, %lu normals, %lu triangles\n",
            (unsigned long)m->n_positions, (unsigned long)m->n_normals, (unsigned long)m->n_tris);
    for (i = 0; i < m->n_positions; i++)
        fprintf(of.fp, "v %.9g %.9g %.9g\n", m->positions[i].x, m->positions[i].y,
                m->positions[i].z);
    for (i = 0; i < m->n_normals; i++)
        fprintf(of.fp, "vn %.9g %.9g %.9g\n", m->normals[i].x, m->normals[i].y,
                m->normals[i].z);
    for (i = 0; i < m->n_tris; i++) {
        const uint32_t *p = m->pos_idx + 3 * i, *n = m->nrm_idx ? m->nrm_idx + 3 * i : NULL;
        if (n && n[0] != UT_NO_INDEX && n[1] != UT_NO_INDEX && n[2] != UT_NO_INDEX)
            fprintf(of.fp, "f %lu//%lu %lu//%lu %lu//%lu\n", (unsigned long)p[0] + 1,
                    (unsigned long)n[0] + 1, (unsigned long)p[1] + 1, (unsigned long)n[1] + 1,
                    (unsigned long)p[2] + 1, (unsigned long)n[2] + 1);
        else
            fprintf(of.fp, "f %lu %lu %lu\n", (unsigned long)p[0] + 1, (unsigned long)p[1] + 1,
                    (unsigned long)p[2] + 1);
    }
    return ut__out_commit(&of);
}
