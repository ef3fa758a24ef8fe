/* tools/mc_config.c: prints src/volume/mc_config.c, marching cubes' configuration table as
 * constants, from what ut__mc_configs builds (make mc-config writes the file; test_mc_flying
 * checks that the constants equal the build, entry by entry). */
#include "volume/volume.h"
#include <stdio.h>
#include <stdlib.h>

static void bytes(const unsigned char *b, int n)
{
    int q;
    printf("{ ");
    for (q = 0; q < n; q++)
        printf("%d%s", b[q], q + 1 < n ? ", " : " ");
    printf("}");
}

int main(void)
{
    static ut__mc_config t[UT__MC_CONFIGS];
    uint16_t first[257];
    int c, n, q;
    if (ut__mc_configs(NULL, first) > UT__MC_PAIRS || first[256] != UT__MC_CONFIGS) {
        fprintf(stderr, "mc_config: %d configurations, UT__MC_CONFIGS %d: fix volume.h\n",
                first[256], UT__MC_CONFIGS);
        return 1;
    }
    (void)ut__mc_configs(t, first);
    printf("/* src/volume/mc_config.c: marching cubes' configurations as constants, printed by\n"
           " * tools/mc_config.c (make mc-config) from ut__mc_configs (mcubes.c); test_mc_flying\n"
           " * checks them against it.  Per entry: the loops' cell edges, the loops' starts, the\n"
           " * number of loops, the twice bits, the tube (-1, -1), then the interior test's\n"
           " * pairs (side, loops a and b, their corners). */\n"
           "#include \"volume.h\"\n\n"
           "static const uint16_t first[257] = {\n");
    for (c = 0; c < 257; c++)
        printf("%s%d,%s", c % 12 ? " " : "    ", first[c], c % 12 == 11 || c == 256 ? "\n" : "");
    printf("};\n\nstatic const ut__mc_config table[UT__MC_CONFIGS] = {\n");
    for (c = 0; c < 256; c++)
        for (n = first[c]; n < first[c + 1]; n++) {
            const ut__mc_config *k = &t[n];
            printf("    { { ");
            bytes(k->w.e, 12);
            printf(", ");
            bytes(k->w.start, 5);
            printf(", %d, %d, { %d, %d } },\n      %d, { ", k->w.n, k->w.twice, k->w.tube[0],
                   k->w.tube[1], k->n_pair);
            for (q = 0; q < k->n_pair || (q == 0 && !k->n_pair); q++) {
                if (q && q % 3 == 0)
                    printf("\n          ");
                bytes(k->pair[q], 5);
                printf("%s", q + 1 < k->n_pair ? ", " : "");
            }
            printf(" } }, /* case %d, joins %d */\n", c, n - first[c]);
        }
    printf("};\n\nconst ut__mc_config *ut__mc_config_table(const uint16_t **f)\n{\n"
           "    *f = first;\n    return table;\n}\n");
    return 0;
}
