/* test/fuzz/fuzz_idx.c: libFuzzer target for the .idx reader (src/io/rd_idx.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/idx). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.idx", data, size);
}
