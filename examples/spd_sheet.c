/* examples/spd_sheet.c: ray traces SPD scenes under the SPD timing protocol (--spd: 512 x
 * 512, pixel-corner rays, depth 5) and lays them out as a grid of tiles, each the 512 x 512
 * render reduced by the 2 x 2 (or larger) box (the README's SPD sheet):
 *   spd_sheet OUT.png TILE COLUMNS SCENE...      (TILE divides 512)
 * Uses only utah.h.  Scenes that fail to load or render are left as dark tiles. */
#include <utah.h>
#include <stdio.h>
#include <stdlib.h>

#define SPD_SIZE 512

int main(int argc, char **argv)
{
    ut_context *ctx = NULL;
    ut_image *sheet = NULL, *img = NULL;
    int tile, cols, rows, f, s, x, y, a, b, k, n_scenes, rc = 0;
    const float dark[4] = { 0.1f, 0.1f, 0.1f, 1 };
    if (argc < 5) {
        fprintf(stderr, "usage: spd_sheet OUT TILE COLUMNS SCENE...\n");
        return 2;
    }
    tile = atoi(argv[2]);
    cols = atoi(argv[3]);
    n_scenes = argc - 4;
    if (tile < 8 || tile > SPD_SIZE || SPD_SIZE % tile || cols < 1) {
        fprintf(stderr, "spd_sheet: TILE must divide %d, COLUMNS >= 1\n", SPD_SIZE);
        return 2;
    }
    f = SPD_SIZE / tile;
    rows = (n_scenes + cols - 1) / cols;
    if (ut_context_create(NULL, &ctx) != UT_OK)
        return 1;
    if (ut_image_create(ctx, tile * cols, tile * rows, UT_PIXEL_FORMAT_RGBAF32, &sheet) != UT_OK ||
        ut_image_create(ctx, SPD_SIZE, SPD_SIZE, UT_PIXEL_FORMAT_RGBAF32, &img) != UT_OK) {
        fprintf(stderr, "spd_sheet: %s\n", ut_last_error(ctx));
        ut_image_free(sheet);
        ut_context_destroy(ctx);
        return 1;
    }
    ut_image_fill(sheet, dark);
    for (s = 0; s < n_scenes; s++) {
        ut_scene *sc = NULL;
        ut_render_opts o = { 0 };
        ut_render_stats st;
        int ox = (s % cols) * tile, oy = (s / cols) * tile;
        o.mode = UT_MODE_RAY;
        o.ray.spd = true;
        if (ut_scene_load(ctx, argv[4 + s], &sc) != UT_OK ||
            ut_render(ctx, sc, &o, img, &st) != UT_OK) {
            fprintf(stderr, "spd_sheet: %s: %s\n", argv[4 + s], ut_last_error(ctx));
            ut_scene_free(sc);
            rc = 1;
            continue;
        }
        printf("spd_sheet: %s: %.0f ms\n", argv[4 + s], st.setup_ms + st.render_ms);
        for (y = 0; y < tile; y++)
            for (x = 0; x < tile; x++) {
                float acc[4] = { 0, 0, 0, 0 }, p[4];
                for (b = 0; b < f; b++)
                    for (a = 0; a < f; a++) {
                        ut_image_get(img, x * f + a, y * f + b, p);
                        for (k = 0; k < 4; k++)
                            acc[k] += p[k] / (float)(f * f);
                    }
                ut_image_set(sheet, ox + x, oy + y, acc);
            }
        ut_scene_free(sc);
    }
    if (ut_image_write(sheet, argv[1], NULL) != UT_OK) {
        fprintf(stderr, "spd_sheet: %s\n", ut_last_error(ctx));
        rc = 1;
    } else {
        printf("spd_sheet: wrote %s (%d x %d: %d scenes)\n", argv[1], tile * cols, tile * rows,
               n_scenes);
    }
    ut_image_free(img);
    ut_image_free(sheet);
    ut_context_destroy(ctx);
    return rc;
}
