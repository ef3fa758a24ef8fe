/* test/fuzz/fuzz_stl.c: libFuzzer target for the .stl reader (src/io/rd_stl.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/stl). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.stl", data, size);
}
