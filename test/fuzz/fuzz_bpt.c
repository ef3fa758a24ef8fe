/* test/fuzz/fuzz_bpt.c: libFuzzer target for the .bpt reader (src/io/rd_bpt.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/bpt). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.bpt", data, size);
}
