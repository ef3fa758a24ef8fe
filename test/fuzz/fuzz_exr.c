/* test/fuzz/fuzz_exr.c: libFuzzer target for the EXR reader.  OpenEXRCore opens files by name,
 * so each input is written to a per-process temporary file first.  Needs -DUT_HAVE_EXR (the
 * fuzz rule adds it when OpenEXR is built in); without it this is an empty target.  Contract:
 * no crash or leak; a failure returns no image and records a message; an image placed in a
 * frame (the data window in the display window) names a non-empty frame. */
#define _POSIX_C_SOURCE 200809L
#include "utah.h"
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
#ifdef UT_HAVE_EXR
    char path[64];
    FILE *f;
    ut_context_desc d;
    ut_context *ctx = NULL;
    ut_image *img = NULL;
    ut_image_origin origin;
    snprintf(path, sizeof path, "/tmp/utah-fuzz-exr-%ld.exr", (long)getpid());
    f = fopen(path, "wb");
    if (!f)
        return 0;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return 0;
    }
    fclose(f);
    memset(&d, 0, sizeof d);
    d.threads = 1;
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 0;
    if (ut_image_read_origin(ctx, path, &img, &origin) == UT_OK) {
        if (origin.placed && (origin.full_width < 1 || origin.full_height < 1))
            __builtin_trap();       /* a placed EXR image names its display window */
        ut_image_free(img);
    } else if (img || !ut_last_error(ctx)[0] || origin.placed) {
        __builtin_trap();
    }
    ut_context_destroy(ctx);
    remove(path);
#else
    (void)data;
    (void)size;
#endif
    return 0;
}
