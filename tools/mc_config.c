/* tools/mc_config.c: prints src/volume/mc_config.c, marching cubes' configuration table as
 * constants, from what ut__mc_configs builds (make mc-config writes the file; test_mc_flying
 * checks that the constants equal the build, entry by entry). */
#include "volume/volume.h"
#include <stdio.h>
#include <stdlib.h>

/* b[0 .. n) as a C initializer, compact: "{1,2,3}" ("{0}" for none). */
static int bytes(char *out, const unsigned char *b, int n)
{
    int q, k = sprintf(out, "{");
    for (q = 0; q < n; q++)
        k += sprintf(out + k, "%s%d", q ? "," : "", b[q]);
    return k + sprintf(out + k, "%s}", n ? "" : "0");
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
           " * checks them against it.  Case c's entries from first[c], one per subset of its\n"
           " * faces of 4 crossings joined (the bits in face order); per entry the loops' cell\n"
           " * edges, the loops' starts, the number of loops, the twice bits and the tube\n"
           " * (-1, -1) of the walk record, then the interior test's pairs (side, loops a and b,\n"
           " * their corners), and the triangles and extra vertices without a tube (the\n"
           " * decider's table, the plain one).  The elements left out are 0. */\n"
           "#include \"volume.h\"\n\n"
           "static const uint16_t first[257] = {\n");
    for (c = 0; c < 257; c++)
        printf("%s%d,%s", c % 12 ? " " : "    ", first[c], c % 12 == 11 || c == 256 ? "\n" : "");
    printf("};\n\nstatic const ut__mc_config table[UT__MC_CONFIGS] = {\n");
    for (c = 0; c < 256; c++)
        for (n = first[c]; n < first[c + 1]; n++) {
            const ut__mc_config *k = &t[n];
            char line[256];
            int m = sprintf(line, "{{");
            m += bytes(line + m, k->w.e, k->w.start[k->w.n]);
            m += sprintf(line + m, ",");
            m += bytes(line + m, k->w.start, k->w.n + 1);
            m += sprintf(line + m, ",%d,%d,{%d,%d}},%d,{", k->w.n, k->w.twice, k->w.tube[0],
                         k->w.tube[1], k->n_pair);
            for (q = 0; q < k->n_pair || (q == 0 && !k->n_pair); q++) {
                char pr[32];
                int l = bytes(pr, k->pair[q], k->n_pair ? 5 : 0);
                if (m + l > 88) {                     /* the line at most 100 columns */
                    printf("    %s\n", line);
                    m = sprintf(line, "    ");
                }
                m += sprintf(line + m, "%s%s", q ? "," : "", pr);
            }
            {
                char cn[40];
                int l = sprintf(cn, "},{%d,%d},{%d,%d}", k->n_t[0], k->n_t[1], k->n_v[0],
                                k->n_v[1]);
                if (m + l > 94) {                 /* the line at most 100 columns */
                    printf("    %s\n", line);
                    m = sprintf(line, "    ");
                }
                sprintf(line + m, "%s", cn);
            }
            printf("    %s},\n", line);
        }
    printf("};\n\nconst ut__mc_config *ut__mc_config_table(const uint16_t **f)\n{\n"
           "    *f = first;\n    return table;\n}\n");
    return 0;
}
