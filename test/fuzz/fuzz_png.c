/* test/fuzz/fuzz_png.c: libFuzzer target for the PNG reader (ut__read_png, from memory, through
 * libpng).  Needs -DUT_HAVE_PNG and libpng (see docs/formats.md, "Fuzzing"); without
 * them it is an empty target.  Contract checked: no crash, no leak, no libpng longjmp escaping,
 * a failure returns no image and records a message. */
#include "io/io.h"
#include "core/image_impl.h"
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifdef UT_HAVE_PNG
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
    if (ut__read_png(ctx, "fuzz.png", data, size, &img, &origin) == UT_OK) {
        float c[4];
        ut_image_get(img, img->width - 1, img->height - 1, c);
        if (origin.full_width && (origin.x < 0 || origin.y < 0 ||
                                  origin.x + img->width > origin.full_width ||
                                  origin.y + img->height > origin.full_height))
            __builtin_trap();       /* utah-region metadata places the image in its frame */
        ut_image_free(img);
    } else if (img || !ut_last_error(ctx)[0]) {
        __builtin_trap();
    }
    ut_context_destroy(ctx);
    return 0;
}
#else
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    (void)data;
    (void)size;
    return 0;
}
#endif
