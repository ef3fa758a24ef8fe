/* src/io/wr_ply.c: binary little-endian PLY output of a mesh (ut_mesh_write_ply), written
 * atomically through ut__outfile.  Positions are the mesh's world positions (origin +
 * position) as float: bit for bit the mesh's own floats when its origin is (0, 0, 0), so
 * rd_ply.c reads them back exactly.  Bytes are put one by one: the file is little-endian
 * whatever the host's order. */
#include "io.h"
#include "utah/geom.h"
#include <math.h>
#include <string.h>

static void put_u32(unsigned char *b, uint32_t v)
{
    b[0] = (unsigned char)(v & 0xff);
    b[1] = (unsigned char)((v >> 8) & 0xff);
    b[2] = (unsigned char)((v >> 16) & 0xff);
    b[3] = (unsigned char)(v >> 24);
}

static void put_f32(unsigned char *b, float f)
{
    uint32_t v;
    memcpy(&v, &f, sizeof v);
    put_u32(b, v);
}

static bool finite3(ut_vec3f v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* The normal of each position when every corner that uses the position has a normal and all
 * of them are the same vector (bit for bit); else NULL (no normals written).  Positions no
 * triangle uses get (0, 0, 0).  *nomem is set when the table cannot be allocated. */
static ut_vec3f *position_normals(ut_context *ctx, const ut_mesh_desc *d, bool *nomem)
{
    ut_vec3f *pn;
    unsigned char *seen;
    size_t i;
    *nomem = false;
    if (!d->nrm_idx || !d->n_normals || !d->n_positions)
        return NULL;
    pn = ut__calloc(ctx, d->n_positions, sizeof *pn);
    seen = ut__calloc(ctx, d->n_positions, 1);
    if (!pn || !seen) {
        *nomem = true;
        goto none;
    }
    for (i = 0; i < 3 * d->n_tris; i++) {
        uint32_t p = d->pos_idx[i], n = d->nrm_idx[i];
        if (n == UT_NO_INDEX || n >= d->n_normals)
            goto none;
        if (!seen[p]) {
            pn[p] = d->normals[n];
            seen[p] = 1;
        } else if (memcmp(&pn[p], &d->normals[n], sizeof pn[p])) {
            goto none;
        }
    }
    ut__free(ctx, seen);
    return pn;
none:
    ut__free(ctx, seen);
    ut__free(ctx, pn);
    return NULL;
}

static void write_header(FILE *fp, const ut_mesh_desc *d, bool normals, bool rgb)
{
    fprintf(fp, "ply\nformat binary_little_endian 1.0\ncomment utah mesh\n"
            "element vertex %lu\nproperty float x\nproperty float y\nproperty float z\n",
            (unsigned long)d->n_positions);
    if (normals)
        fputs("property float nx\nproperty float ny\nproperty float nz\n", fp);
    if (rgb)
        fputs("property float red\nproperty float green\nproperty float blue\n", fp);
    fprintf(fp, "element face %lu\nproperty list uchar int vertex_indices\nend_header\n",
            (unsigned long)d->n_tris);
}

static void write_body(FILE *fp, const ut_mesh_desc *d, const ut_vec3f *pn,
                       const ut_vec3f *rgb)
{
    unsigned char b[36];
    size_t i;
    for (i = 0; i < d->n_positions; i++) {
        size_t k = 12;
        ut_vec3f p = d->positions[i];
        put_f32(b, (float)(d->origin.x + p.x));
        put_f32(b + 4, (float)(d->origin.y + p.y));
        put_f32(b + 8, (float)(d->origin.z + p.z));
        if (pn) {
            put_f32(b + k, pn[i].x);
            put_f32(b + k + 4, pn[i].y);
            put_f32(b + k + 8, pn[i].z);
            k += 12;
        }
        if (rgb) {
            put_f32(b + k, rgb[i].x);
            put_f32(b + k + 4, rgb[i].y);
            put_f32(b + k + 8, rgb[i].z);
            k += 12;
        }
        fwrite(b, 1, k, fp);
    }
    for (i = 0; i < d->n_tris; i++) {
        b[0] = 3;
        put_u32(b + 1, d->pos_idx[3 * i]);
        put_u32(b + 5, d->pos_idx[3 * i + 1]);
        put_u32(b + 9, d->pos_idx[3 * i + 2]);
        fwrite(b, 1, 13, fp);
    }
}

ut_status ut_mesh_write_ply(ut_context *ctx, const ut_mesh *m, const ut_vec3f *vertex_rgb,
                            const char *path, const ut_write_opts *opts)
{
    ut_mesh_desc d;
    ut__outfile of;
    ut_vec3f *pn;
    ut_status st;
    bool nomem;
    size_t i;
    if (!ctx || !m || !path)
        return ut__fail(ctx, UT_ERR_ARG, "ut_mesh_write_ply: NULL argument");
    ut_mesh_get(m, &d);
    if (d.n_positions > INT32_MAX)
        return ut__fail(ctx, UT_ERR_RANGE, "%s: expected at most 2^31 - 1 vertices for PLY's "
                        "int indices, found %lu", path, (unsigned long)d.n_positions);
    for (i = 0; vertex_rgb && i < d.n_positions; i++)
        if (!finite3(vertex_rgb[i]))
            return ut__fail(ctx, UT_ERR_RANGE, "%s: expected finite vertex colours, found "
                            "%g %g %g at vertex %lu", path, vertex_rgb[i].x, vertex_rgb[i].y,
                            vertex_rgb[i].z, (unsigned long)i);
    pn = position_normals(ctx, &d, &nomem);
    if (nomem)
        return ut__nomem(ctx, "PLY vertex normals");
    if ((st = ut__out_open(ctx, path, opts, &of)) != UT_OK) {
        ut__free(ctx, pn);
        return st;
    }
    write_header(of.fp, &d, pn != NULL, vertex_rgb != NULL);
    write_body(of.fp, &d, pn, vertex_rgb);
    ut__free(ctx, pn);
    return ut__out_commit(&of);
}
