/* test/fuzz/fuzz_off.c: libFuzzer target for the .off reader (src/io/rd_off.c); checks in
 * fuzz_reader.h.  Run with `make fuzz FUZZ_SECONDS=N` (seeds in test/fuzz/seeds/off). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.off", data, size);
}
