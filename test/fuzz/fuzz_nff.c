/* test/fuzz/fuzz_nff.c: libFuzzer target for the .nff reader (src/io/rd_nff.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/nff). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.nff", data, size);
}
