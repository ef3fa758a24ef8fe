/* test/fuzz/fuzz_mhd.c: libFuzzer target for the .mhd reader (src/io/rd_nrrd.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/mhd). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.mhd", data, size);
}
