/* examples/render_min.c: the smallest complete use of libutah, through utah.h alone.
 * Builds a scene (one square facing the camera, one light), renders it flat-shaded with the
 * Z-buffer and checks the image against the analytic lighting value; optionally writes it.
 * Build: cc -std=c99 render_min.c $(pkg-config --static --cflags --libs utah)
 * Exit status 0 when the image is right. */
#include <utah.h>
#include <math.h>
#include <stdio.h>

int main(int argc, char **argv)
{
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    ut_mesh *quad = NULL;
    ut_image *img = NULL;
    const ut_vec3f pos[4] = { { -1, -1, 0 }, { 1, -1, 0 }, { 1, 1, 0 }, { -1, 1, 0 } };
    const uint32_t idx[6] = { 0, 1, 2, 0, 2, 3 };
    ut_mesh_desc md = { 0 };
    ut_material m = ut_material_default();
    ut_light sun = { 0 };
    ut_camera cam = { 0 };
    float c[4], want = 0.1f * 0.5f + 0.9f * 0.5f;   /* Ia ka C + kd C (N.L), C = 0.5, N.L = 1 */
    int mat, ok;

    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    md.n_positions = 4; md.positions = pos; md.n_tris = 2; md.pos_idx = idx;
    m.color.x = m.color.y = m.color.z = 0.5f;
    sun.kind = UT_LIGHT_KIND_DIRECTIONAL;
    sun.direction = ut_v3d(0, 0, -1);
    sun.color.x = sun.color.y = sun.color.z = 1;
    cam.from = ut_v3d(0, 0, 4); cam.at = ut_v3d(0, 0, 0); cam.up = ut_v3d(0, 1, 0);
    cam.fov_deg = 45; cam.hither = 0.1; cam.yon = 100;
    if (ut_scene_create(ctx, &sc) || ut_mesh_create(ctx, &md, &quad) ||
        ut_scene_add_material(sc, &m, &mat) || ut_scene_add_mesh(sc, quad, mat, NULL) ||
        ut_scene_add_light(sc, &sun) || ut_scene_set_camera(sc, &cam) ||
        ut_image_create(ctx, 64, 64, UT_PIXEL_FORMAT_RGBAF32, &img) ||
        ut_render(ctx, sc, &(ut_render_opts){ .mode = UT_MODE_FLAT }, img, NULL) ||
        (argc > 1 && ut_image_write(img, argv[1], NULL))) {
        fprintf(stderr, "render_min: %s\n", ut_last_error(ctx));
        return 1;
    }
    ut_image_get(img, 32, 32, c);
    ok = fabsf(c[0] - want) < 1e-5f && fabsf(c[2] - want) < 1e-5f;
    ut_image_get(img, 0, 0, c);                  /* a corner shows the sky background */
    ok = ok && fabsf(c[2] - 192 / 255.0f) < 1e-6f;
    printf("render_min: centre %.4f (want %.4f): %s\n", want, want, ok ? "ok" : "WRONG");
    ut_image_free(img);
    ut_mesh_free(quad);
    ut_scene_free(sc);
    ut_context_destroy(ctx);
    return ok ? 0 : 1;
}
