/* test/fuzz/fuzz_ply.c: libFuzzer target for the .ply reader (src/io/rd_ply.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/ply). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.ply", data, size);
}
