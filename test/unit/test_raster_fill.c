/* test/unit/test_raster_fill.c: the frame clears' fill (ut__rast_fill, src/raster/resolve.c:
 * doubling copies up to a 4 KB block, then that block over the rest) against its definition,
 * every item a copy of the given one, for item sizes 1, 4, 12 and 16 (a byte, an RGBA8 pixel
 * or a depth, three floats, an RGBA float sample) and counts around the block's edges and
 * beyond, with nothing written past the last item. */
#include "helpers.h"
#include "raster/rast_impl.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CANARY 64

static void test_fill_items(void **state)
{
    static const size_t sizes[4] = { 1, 4, 12, 16 };
    static const size_t counts[] = { 0, 1, 2, 3, 255, 256, 257, 341, 342, 343, 1023, 1024,
                                     1025, 4095, 4096, 4097, 10000, 100003 };
    const size_t n_counts = sizeof counts / sizeof counts[0];
    unsigned char item[16], *buf;
    size_t s, c, i, checked = 0;
    (void)state;
    for (i = 0; i < sizeof item; i++)
        item[i] = (unsigned char)(0x11 * (i + 1));
    buf = malloc(16 * 100003 + CANARY);
    assert_non_null(buf);
    for (s = 0; s < 4; s++)
        for (c = 0; c < n_counts; c++) {
            size_t size = sizes[s], n = counts[c];
            memset(buf, 0xA5, size * n + CANARY);
            ut__rast_fill(buf, item, size, n);
            for (i = 0; i < n; i++)
                assert_memory_equal(buf + i * size, item, size);
            for (i = 0; i < CANARY; i++)
                assert_int_equal(buf[size * n + i], 0xA5);
            checked += n;
        }
    print_message("%zu items checked\n", checked);
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fill_items),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
