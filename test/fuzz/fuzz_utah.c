/* test/fuzz/fuzz_utah.c: libFuzzer target for the .utah scene reader (from memory).  Includes
 * resolve against the working directory; the reader refuses anything but regular files. */
#include "utah.h"
#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ut_context *ctx = NULL;
    ut_scene *sc = NULL;
    ut_context_desc d = { { 0 }, 1, 0, 0 };
    if (ut_context_create(&d, &ctx) != UT_OK)
        return 0;
    if (ut_scene_load_memory(ctx, "fuzz.utah", (const char *)data, size, &sc) == UT_OK)
        ut_scene_free(sc);
    ut_context_destroy(ctx);
    return 0;
}
