/* test/fuzz/fuzz_ppm.c: libFuzzer target for the binary PPM reader (ut__read_ppm, from
 * memory).  Contract checked: no read outside [data, data + size), no leak, no crash; an
 * accepted image has the declared size and every pixel readable. */
#include "io/io.h"
#include "core/image_impl.h"
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_image *img = NULL;
    ut_image_origin origin;
    memset(&d, 0, sizeof d);
    memset(&origin, 0, sizeof origin);
    d.threads = 1;
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 0;
    if (ut__read_ppm(ctx, "fuzz.ppm", data, size, &img, &origin) == UT_OK) {
        float c[4];
        ut_image_get(img, img->width - 1, img->height - 1, c);
        if (origin.full_width && (origin.x < 0 || origin.y < 0 ||
                                  origin.x + img->width > origin.full_width ||
                                  origin.y + img->height > origin.full_height))
            __builtin_trap();       /* utah-region metadata places the image in its frame */
        if (img->width < 1 || img->height < 1 || c[3] != 1.0f)
            __builtin_trap();
        ut_image_free(img);
    } else if (img || !ut_last_error(ctx)[0]) {
        __builtin_trap();           /* a failure returns no image and says why */
    }
    ut_context_destroy(ctx);
    return 0;
}
