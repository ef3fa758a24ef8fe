/* test/fuzz/fuzz_obj.c: libFuzzer target for the .obj reader (src/io/rd_obj.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/obj). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.obj", data, size);
}
