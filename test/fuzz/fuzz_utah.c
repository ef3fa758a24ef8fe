/* test/fuzz/fuzz_utah.c: libFuzzer target for the .utah reader (src/io/rd_utah.c,
 * rd_utah_geom.c); checks in fuzz_reader.h.  Includes resolve against the working directory;
 * the reader refuses anything but regular files.  Run with `make fuzz FUZZ_SECONDS=N`
 * (seeds in test/fuzz/seeds/utah). */
#include "fuzz_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_load("fuzz.utah", data, size);
}
