/* test/fuzz/fuzz_nrrd.c: libFuzzer target for the .nrrd reader (src/io/rd_nrrd.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/nrrd). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.nrrd", data, size);
}
