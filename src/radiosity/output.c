/* src/radiosity/output.c: a solution as a scene to draw (the element mesh with its vertex
 * radiosities as vertex colours, which the unlit raster mode interpolates) and as a .utah
 * file (docs/formats.md, "mesh"), written atomically, that renders without solving. */
#include "radiosity.h"
#include "../io/io.h"
#include "utah/geom.h"
#include <math.h>
#include <string.h>

/* The view settings of sc carried over: camera, object view, background, size. */
static ut_status copy_view(const ut_scene *sc, ut_scene *d)
{
    ut_status st = UT_OK;
    if (sc->has_camera)
        st = ut_scene_set_camera(d, &sc->camera);
    d->objview_dir = sc->objview_dir;
    d->objview_up = sc->objview_up;
    if (sc->has_background)
        ut_scene_set_background(d, sc->background);
    ut_scene_set_size(d, sc->width, sc->height);
    return st;
}

ut_status ut_radiosity_scene(const ut_radiosity *rad, const ut_scene *sc, double scale,
                             ut_scene **out)
{
    ut_context *ctx;
    ut_mesh *m = NULL;
    ut_mesh_desc d;
    ut_vec3f *col = NULL;
    ut_scene *s = NULL;
    const ut_vec3f *rgb;
    ut_status st;
    size_t i;
    if (out)
        *out = NULL;
    if (!rad || !sc || !out)
        return rad ? ut__fail(rad->ctx, UT_ERR_ARG, "ut_radiosity_scene: NULL argument")
                   : UT_ERR_ARG;
    ctx = rad->ctx;
    if (!(scale >= 0) || !isfinite(scale))
        return ut__fail(ctx, UT_ERR_RANGE, "ut_radiosity_scene: expected a finite scale >= 0, "
                        "found %g", scale);
    if ((st = ut_radiosity_mesh(rad, &m, &rgb)) != UT_OK)
        return st;
    if (!(col = ut__alloc_array(ctx, m->n_positions ? m->n_positions : 1, sizeof *col))) {
        st = ut__nomem(ctx, "the solution's vertex colours");
        goto done;
    }
    for (i = 0; i < m->n_positions; i++)
        col[i] = ut__rad_radiance(rgb[i], scale);
    ut_mesh_get(m, &d);
    d.colors = col;
    {
        ut_mesh *coloured = NULL;
        st = ut_mesh_create(ctx, &d, &coloured);   /* copies d, which points into m */
        ut_mesh_free(m);
        m = coloured;
    }
    if (st != UT_OK)
        goto done;
    if ((st = ut_scene_create(ctx, &s)) != UT_OK || (st = copy_view(sc, s)) != UT_OK ||
        (st = ut_scene_set_crease(s, UT_CREASE_OFF)) != UT_OK ||
        (st = ut_scene_add_mesh(s, m, -1, NULL)) != UT_OK)
        goto done;
    *out = s;
    s = NULL;
done:
    ut_scene_free(s);
    ut_mesh_free(m);
    ut__free(ctx, col);
    return st;
}

/* The element mesh as binary PLY with the vertex radiances as float colours. */
static ut_status write_ply(const ut_radiosity *rad, const char *path, const ut_write_opts *opts)
{
    ut_mesh *m = NULL;
    const ut_vec3f *b;
    ut_vec3f *col;
    ut_status st;
    size_t i;
    if ((st = ut_radiosity_mesh(rad, &m, &b)) != UT_OK)
        return st;
    if (!(col = ut__alloc_array(rad->ctx, m->n_positions ? m->n_positions : 1, sizeof *col))) {
        ut_mesh_free(m);
        return ut__nomem(rad->ctx, "the solution's vertex colours");
    }
    for (i = 0; i < m->n_positions; i++)
        col[i] = ut__rad_radiance(b[i], 1);
    st = ut_mesh_write_ply(rad->ctx, m, col, path, opts);
    ut__free(rad->ctx, col);
    ut_mesh_free(m);
    return st;
}

ut_status ut_radiosity_write(const ut_radiosity *rad, const ut_scene *sc, const char *path,
                             const ut_write_opts *opts)
{
    ut_context *ctx;
    ut__outfile of;
    ut_status st;
    size_t i, nt = 0;
    if (!rad || !sc || !path)
        return rad ? ut__fail(rad->ctx, UT_ERR_ARG, "ut_radiosity_write: NULL argument")
                   : UT_ERR_ARG;
    ctx = rad->ctx;
    if (!rad->vrgb)
        return ut__fail(ctx, UT_ERR_ARG, "ut_radiosity_write: no vertex radiosities");
    if (ut__has_ext(path, "ply"))
        return write_ply(rad, path, opts);
    for (i = 0; i < rad->n_el; i++)
        nt += (size_t)rad->el[i].nv - 2;
    if ((st = ut__out_open(ctx, path, opts, &of)) != UT_OK)
        return st;
    fprintf(of.fp, "# utah radiosity solution: %lu patches, %lu elements; vertex colours are "
            "radiances (B / pi)\n", (unsigned long)(rad->n_pat ? rad->n_pat : rad->n_patches),
            (unsigned long)rad->n_el);   /* the patches --stats counts */
    if (sc->width > 0)
        fprintf(of.fp, "size %d %d\n", sc->width, sc->height);
    if (sc->has_background)
        fprintf(of.fp, "background %.9g %.9g %.9g\n", sc->background.x, sc->background.y,
                sc->background.z);
    fprintf(of.fp, "objectview %.17g %.17g %.17g up %.17g %.17g %.17g\n", sc->objview_dir.x,
            sc->objview_dir.y, sc->objview_dir.z, sc->objview_up.x, sc->objview_up.y,
            sc->objview_up.z);
    if (sc->has_camera) {
        const ut_camera *c = &sc->camera;
        fprintf(of.fp, "camera from %.17g %.17g %.17g at %.17g %.17g %.17g up %.17g %.17g %.17g "
                "hither %.17g yon %.17g", c->from.x, c->from.y, c->from.z, c->at.x, c->at.y,
                c->at.z, c->up.x, c->up.y, c->up.z, c->hither, c->yon);
        if (c->projection == UT_PROJECTION_ORTHO)
            fprintf(of.fp, " ortho %.17g\n", c->ortho_height);
        else
            fprintf(of.fp, " angle %.17g\n", c->fov_deg);
    }
    fprintf(of.fp, "render mode unlit\nmesh %lu %lu\n", (unsigned long)rad->n_vtx,
            (unsigned long)nt);
    for (i = 0; i < rad->n_vtx; i++) {
        ut_vec3f p = ut_v3f_from_d(rad->vtx[i].p), c = ut__rad_radiance(rad->vrgb[i], 1);
        fprintf(of.fp, "%.9g %.9g %.9g %.9g %.9g %.9g\n", p.x, p.y, p.z, c.x, c.y, c.z);
    }
    for (i = 0; i < rad->n_el; i++) {
        const ut__rel *e = &rad->el[i];
        int t;
        for (t = 1; t + 1 < e->nv; t++)
            fprintf(of.fp, "%lu %lu %lu\n", (unsigned long)e->v[0], (unsigned long)e->v[t],
                    (unsigned long)e->v[t + 1]);
    }
    return ut__out_commit(&of);
}
