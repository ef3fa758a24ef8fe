/* examples/contact_sheet.c: renders sample scenes in every raster mode into one image, a
 * grid with a row per scene and a column per mode (the README's contact sheet):
 *   contact_sheet OUT.png TILE_W TILE_H SCENE...
 * Uses only utah.h.  Modes that this build cannot render are left as dark tiles. */
#include <utah.h>
#include <stdio.h>
#include <stdlib.h>

static const ut_mode modes[] = { UT_MODE_WIRE, UT_MODE_HIDDEN, UT_MODE_UNLIT, UT_MODE_FLAT,
                                 UT_MODE_GOURAUD, UT_MODE_PHONG };
#define N_MODES (int)(sizeof modes / sizeof modes[0])

int main(int argc, char **argv)
{
    ut_context *ctx = NULL;
    ut_image *sheet = NULL, *tile = NULL;
    int tw, th, s, m, x, y, n_scenes;
    const float dark[4] = { 0.1f, 0.1f, 0.1f, 1 };
    if (argc < 5) {
        fprintf(stderr, "usage: contact_sheet OUT TILE_W TILE_H SCENE...\n");
        return 2;
    }
    tw = atoi(argv[2]);
    th = atoi(argv[3]);
    n_scenes = argc - 4;
    if (tw < 8 || th < 8 || ut_context_create(NULL, &ctx) != UT_OK ||
        ut_image_create(ctx, tw * N_MODES, th * n_scenes, UT_PIXEL_FORMAT_RGBAF32, &sheet) !=
            UT_OK ||
        ut_image_create(ctx, tw, th, UT_PIXEL_FORMAT_RGBAF32, &tile) != UT_OK)
        return 1;
    ut_image_fill(sheet, dark);
    for (s = 0; s < n_scenes; s++) {
        ut_scene *sc = NULL;
        if (ut_scene_load(ctx, argv[4 + s], &sc) != UT_OK) {
            fprintf(stderr, "contact_sheet: %s\n", ut_last_error(ctx));
            return 1;
        }
        for (m = 0; m < N_MODES; m++) {
            ut_render_opts o = { 0 };
            o.mode = modes[m];
            o.raster.supersample = 2;
            if (ut_render(ctx, sc, &o, tile, NULL) != UT_OK) {
                fprintf(stderr, "contact_sheet: %s: %s\n", argv[4 + s], ut_last_error(ctx));
                continue;
            }
            for (y = 0; y < th; y++)
                for (x = 0; x < tw; x++) {
                    float p[4];
                    ut_image_get(tile, x, y, p);
                    ut_image_set(sheet, m * tw + x, s * th + y, p);
                }
        }
        ut_scene_free(sc);
    }
    if (ut_image_write(sheet, argv[1], NULL) != UT_OK) {
        fprintf(stderr, "contact_sheet: %s\n", ut_last_error(ctx));
        return 1;
    }
    printf("contact_sheet: wrote %s (%d x %d: %d scenes x %d modes)\n", argv[1], tw * N_MODES,
           th * n_scenes, n_scenes, N_MODES);
    ut_image_free(tile);
    ut_image_free(sheet);
    ut_context_destroy(ctx);
    return 0;
}
