/* bench/bench_parse.c: parse throughput (MB/s) of the .obj, .nff, .tri and ASCII .ply
 * readers on a generated 1M-triangle file each (a 708 x 707 grid of quads on a wavy sheet;
 * the first .obj file lacks vertex normals, the second gives them as vn), and of .bpt on the
 * teapot.  Per file three rows, medians with min and max of the repetitions (bench/bench.h):
 * ut_scene_load by the wall clock, the same loads by the process's CPU time (user + system:
 * what a loaded machine does not inflate by time slicing), and the physical limit beside
 * them: the file mapped from the page cache and every line end found by memchr (CPU time).
 * ut_scene_load leaves the normals a file lacks pending: the first .obj and the .ply get two
 * more rows, load + ut_scene_generate_normals (what a Gouraud render of them pays).  Then the
 * 300 MB/s target per reader (the .obj line: the one with vn; the .ply line: ASCII), judged
 * by the CPU-time median.  After the ASCII .ply, the same grid as a binary little-endian .ply
 * (as utah mesh writes it): its rows, no target line. */
#define _POSIX_C_SOURCE 200809L
#include "bench.h"
#include "utah.h"
#include <fcntl.h>
#include <math.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define GX 708
#define GY 707                       /* 2 * 708 * 707 = 1,001,112 triangles */

static double height(int i, int j) { return 0.1 * sin(i * 0.05) * cos(j * 0.07); }

/* n 4-byte values (floats or int32) little-endian. */
static void put_le(FILE *f, const void *v, int n)
{
    const unsigned char *b = v;
    int i, k;
    for (i = 0; i < n; i++) {
        uint32_t u;
        unsigned char o[4];
        memcpy(&u, b + 4 * i, 4);
        for (k = 0; k < 4; k++)
            o[k] = (unsigned char)(u >> (8 * k));
        fwrite(o, 1, 4, f);
    }
}

static long write_file(const char *path, const char *fmt)
{
    FILE *f = fopen(path, "w");
    long tris = 0;
    int i, j;
    if (!f)
        return -1;
    if (!strcmp(fmt, "ply-bin")) {     /* little-endian, as utah mesh writes it */
        fprintf(f, "ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                "property float x\nproperty float y\nproperty float z\nelement face %d\n"
                "property list uchar int vertex_indices\nend_header\n",
                (GX + 1) * (GY + 1), 2 * GX * GY);
        for (j = 0; j <= GY; j++)
            for (i = 0; i <= GX; i++) {
                float v[3];
                v[0] = (float)(i * 0.01);
                v[1] = (float)(j * 0.01);
                v[2] = (float)height(i, j);
                put_le(f, v, 3);
            }
        for (j = 0; j < GY; j++)
            for (i = 0; i < GX; i++) {
                int32_t a = j * (GX + 1) + i, b = a + 1, c = a + GX + 1, d = c + 1;
                int32_t q[6] = { a, b, d, a, d, c };
                unsigned char three = 3;
                int t;
                for (t = 0; t < 2; t++) {
                    fwrite(&three, 1, 1, f);
                    put_le(f, q + 3 * t, 3);
                }
                tris += 2;
            }
    } else if (!strcmp(fmt, "ply")) {
        fprintf(f, "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\n"
                "property float y\nproperty float z\nelement face %d\n"
                "property list uchar int vertex_indices\nend_header\n",
                (GX + 1) * (GY + 1), 2 * GX * GY);
        for (j = 0; j <= GY; j++)
            for (i = 0; i <= GX; i++)
                fprintf(f, "%.6f %.6f %.6f\n", i * 0.01, j * 0.01, height(i, j));
        for (j = 0; j < GY; j++)
            for (i = 0; i < GX; i++) {
                long a = (long)j * (GX + 1) + i, b = a + 1, c = a + GX + 1, d = c + 1;
                fprintf(f, "3 %ld %ld %ld\n3 %ld %ld %ld\n", a, b, d, a, d, c);
                tris += 2;
            }
    } else if (!strcmp(fmt, "obj") || !strcmp(fmt, "obj-vn")) {
        bool vn = fmt[3] == '-';          /* a normal per vertex: no normals to generate */
        for (j = 0; j <= GY; j++)
            for (i = 0; i <= GX; i++)
                fprintf(f, "v %.6f %.6f %.6f\n", i * 0.01, j * 0.01, height(i, j));
        if (vn)
            for (j = 0; j <= GY; j++)
                for (i = 0; i <= GX; i++)
                    fprintf(f, "vn %.6f %.6f 1\n", -0.005 * cos(i * 0.05) * cos(j * 0.07),
                            0.007 * sin(i * 0.05) * sin(j * 0.07));
        for (j = 0; j < GY; j++)
            for (i = 0; i < GX; i++) {
                long a = (long)j * (GX + 1) + i + 1, b = a + 1, c = a + GX + 1, d = c + 1;
                if (vn)
                    fprintf(f, "f %ld//%ld %ld//%ld %ld//%ld\nf %ld//%ld %ld//%ld %ld//%ld\n",
                            a, a, b, b, d, d, a, a, d, d, c, c);
                else
                    fprintf(f, "f %ld %ld %ld\nf %ld %ld %ld\n", a, b, d, a, d, c);
                tris += 2;
            }
    } else {
        if (!strcmp(fmt, "nff"))
            fprintf(f,
                    "v\nfrom 3.5 3.5 10\nat 3.5 3.5 0\nup 0 1 0\nangle 45\nhither 1\n"
                    "resolution 256 256\nb 0.1 0.1 0.1\nl 0 0 10\nf 0.8 0.8 0.8 0.7 0.3 10 0 1\n");
        for (j = 0; j < GY; j++)
            for (i = 0; i < GX; i++) {
                int t;
                for (t = 0; t < 2; t++) {
                    int ci[3][2] = { { i, j }, { i + 1, j }, { i + 1, j + 1 } };
                    int k;
                    if (t) { ci[1][0] = i + 1; ci[1][1] = j + 1; ci[2][0] = i; ci[2][1] = j + 1; }
                    if (!strcmp(fmt, "nff"))
                        fprintf(f, "p 3\n");
                    else
                        fprintf(f, "Triangle 200 180 160 90 90 90\n");
                    for (k = 0; k < 3; k++) {
                        double x = ci[k][0] * 0.01, y = ci[k][1] * 0.01;
                        double z = height(ci[k][0], ci[k][1]);
                        if (!strcmp(fmt, "nff"))
                            fprintf(f, "%.6f %.6f %.6f\n", x, y, z);
                        else
                            fprintf(f, "%.6f %.6f %.6f 0 0 1\n", x, y, z);
                    }
                    tris++;
                }
            }
    }
    if (fclose(f) != 0)
        return -1;
    return tris;
}

static double cpu_ms(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0;
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* The limit row: path mapped and its line ends counted by memchr, CPU time. */
static void limit_row(bench_ctx *b, const char *path)
{
    double t[64];
    int r, fd = open(path, O_RDONLY);
    size_t lines = 0;
    struct stat sb;
    char name[96];
    if (fd < 0 || fstat(fd, &sb) != 0 || sb.st_size <= 0) {
        if (fd >= 0)
            close(fd);
        return;
    }
    for (r = 0; r < b->reps && r < 64; r++) {
        double t0 = cpu_ms();
        size_t n = (size_t)sb.st_size;
        const char *p = mmap(NULL, n, PROT_READ, MAP_PRIVATE, fd, 0), *q, *end;
        if (p == MAP_FAILED) {
            close(fd);
            return;
        }
        lines = 0;
        for (q = p, end = p + n; (q = memchr(q, '\n', (size_t)(end - q))) != NULL; q++)
            lines++;
        munmap((void *)(uintptr_t)p, n);
        t[r] = cpu_ms() - t0;
    }
    close(fd);
    snprintf(name, sizeof name, "  limit: mmap + memchr, CPU (%lu lines)", (unsigned long)lines);
    bench_row(b, "parse", name, bench_stats(t, r), sb.st_size / 1e6, "MB/s", -1, "");
}

/* The wall and CPU rows of path; the CPU median MB/s, for the target lines. */
static double row(bench_ctx *b, ut_context *ctx, const char *label, const char *path,
                  long expect_tris, bool normals)
{
    double t[64], c[64];
    int r;
    long bytes;
    FILE *f = fopen(path, "rb");
    if (!f) {
        printf("%-44s skipped: cannot open %s\n", label, path);
        return 0;
    }
    fseek(f, 0, SEEK_END);
    bytes = ftell(f);
    fclose(f);
    for (r = 0; r < b->reps && r < 64; r++) {
        ut_scene *sc = NULL;
        ut_scene_info inf;
        double t0 = bench_now_ms(), c0 = cpu_ms();
        if (ut_scene_load(ctx, path, &sc) != UT_OK ||
            (normals && ut_scene_generate_normals(sc) != UT_OK)) {
            printf("%-44s FAILED: %s\n", label, ut_last_error(ctx));
            ut_scene_free(sc);
            return 0;
        }
        t[r] = bench_now_ms() - t0;
        c[r] = cpu_ms() - c0;
        ut_scene_get_info(sc, &inf);
        if (expect_tris >= 0 && (long)inf.triangles != expect_tris) {
            printf("%-44s FAILED: %lu triangles, expected %ld\n", label,
                   (unsigned long)inf.triangles, expect_tris);
            ut_scene_free(sc);
            return 0;
        }
        ut_scene_free(sc);
    }
    {
        bench_result br = bench_stats(t, r), bc = bench_stats(c, r);
        char name[96];
        bench_row(b, "parse", label, br, bytes / 1e6, "MB/s", -1, "");
        snprintf(name, sizeof name, "  the same, CPU time");
        bench_row(b, "parse", name, bc, bytes / 1e6, "MB/s", -1, "");
        if (!normals)
            limit_row(b, path);
        return bc.median > 0 ? bytes / 1e3 / bc.median : 0;
    }
}

int main(int argc, char **argv)
{
    bench_ctx b;
    ut_context *ctx = NULL;
    char dir[] = "/tmp/utah-bench-parse-XXXXXX", path[256];
    static const char *const fmts[] = { "obj", "obj-vn", "nff", "tri", "ply", "ply-bin" };
    static const char *const exts[] = { "obj", "obj", "nff", "tri", "ply", "ply" };
    double mbs[6];
    int k;
    bench_init(&b, argc, argv);
    if (ut_context_create(NULL, &ctx) != UT_OK || !mkdtemp(dir))
        return 1;
    bench_header("parse throughput (1M-triangle files; lossless, so no error column)");
    for (k = 0; k < 6; k++) {
        long tris;
        char label[64];
        snprintf(path, sizeof path, "%s/grid.%s", dir, exts[k]);
        tris = write_file(path, fmts[k]);
        if (tris < 0) {
            printf("cannot write %s\n", path);
            return 1;
        }
        snprintf(label, sizeof label, ".%s %ld triangles%s", exts[k], tris,
                 k == 1 ? " with vn" : k == 5 ? " binary" : "");
        mbs[k] = row(&b, ctx, label, path, tris, false);
        if (k == 0 || k == 4) {
            snprintf(label, sizeof label, ".%s %ld triangles + vertex normals", exts[k], tris);
            row(&b, ctx, label, path, tris, true);
        }
        remove(path);
    }
    for (k = 1; k < 5; k++)
        printf("target: .%s parsed at 300 MB/s or more, one thread: %s (%.0f MB/s, CPU time)\n",
               exts[k], mbs[k] >= 300 ? "MET" : "NOT MET", mbs[k]);
    row(&b, ctx, ".bpt teapot (32 patches)", "scenes/teapot.bpt", -1, false);
    rmdir(dir);
    ut_context_destroy(ctx);
    return 0;
}
