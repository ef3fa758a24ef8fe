/* test/fuzz/fuzz_tri.c: libFuzzer target for the .tri reader (src/io/rd_tri.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/tri). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.tri", data, size);
}
