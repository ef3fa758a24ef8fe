/* tools/cli_batch.c: the batch side of utah render (docs/batch.md): --frames A-B[/STEP] and
 * --frame N[-M] (one process renders a sequence or a block of it; the same bits either way),
 * --region X0,Y0,X1,Y1 (a part of the full frame, its place in the file's metadata and a
 * sidecar OUT.region),
 * --deps FILE.d and -MD (a make rule naming every file the render read), and utah stitch
 * (regions back into the full image, refusing missing, overlapping or mismatched parts). */
#include "cli.h"
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <unistd.h>

/* A frame number: 0 .. 999999999. */
static bool frame_num(const char *s, size_t n, long *out)
{
    char buf[16];
    int v;
    if (n == 0 || n >= sizeof buf)
        return false;
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (!parse_int(buf, 0, 999999999, &v))
        return false;
    *out = v;
    return true;
}

/* "A-B[/STEP]" or "A" (one frame). */
static int parse_frames(cli *c, const char *v)
{
    const char *dash = strchr(v, '-'), *slash = strchr(v, '/');
    const char *b = dash ? dash + 1 : v;
    size_t na = (size_t)((dash ? dash : slash ? slash : v + strlen(v)) - v);
    c->frame_step = 1;
    if (!frame_num(v, na, &c->frame_a) ||
        !frame_num(b, (size_t)((slash ? slash : b + strlen(b)) - b), &c->frame_b) ||
        (slash && !frame_num(slash + 1, strlen(slash + 1), &c->frame_step)) ||
        (slash && slash < b))
        return usage_error("render", "bad value for --frames: '%s' (expected A-B or A-B/STEP: "
                           "frame numbers 0..999999999, STEP >= 1)", v);
    if (c->frame_b < c->frame_a) {
        fprintf(stderr, "utah render: --frames %s is reversed: the last frame comes before the "
                "first\n(utah render --help lists its options)\n", v);
        return EXIT_USAGE;
    }
    if (c->frame_step < 1)
        return usage_error("render", "--frames %s: STEP must be at least 1", v);
    c->have_frames = true;
    return 0;
}

/* "X0,Y0,X1,Y1": pixels of the full frame, X1 and Y1 exclusive, non-empty. */
static int parse_region(cli *c, const char *v)
{
    char buf[128], *tok, *save = NULL;
    int i = 0;
    if (strlen(v) < sizeof buf) {
        strcpy(buf, v);
        for (tok = strtok_r(buf, ",", &save); tok && i < 4; tok = strtok_r(NULL, ",", &save))
            if (!parse_int(tok, 0, 65536, &c->region[i++]))
                break;
        if (i == 4 && !tok && c->region[2] > c->region[0] && c->region[3] > c->region[1]) {
            c->have_region = true;
            return 0;
        }
    }
    return usage_error("render", "bad value for --region: '%s' (expected X0,Y0,X1,Y1: pixels of "
                       "the full frame, X0 < X1, Y0 < Y1, the end exclusive)", v);
}

int batch_opt(cli *c, const char *a, const char *v, int *used)
{
    *used = 1;
    if (!strcmp(a, "-MD")) {
        *used = 0;
        c->md = true;
        return 0;
    }
    if (strcmp(a, "--frames") && strcmp(a, "--frame") && strcmp(a, "--region") &&
        strcmp(a, "--deps"))
        return -1;
    if (!v) {
        fprintf(stderr, "utah %s: %s needs a value\n(utah %s --help lists its options)\n",
                c->cmd, a, c->cmd);
        return EXIT_USAGE;
    }
    if (!strcmp(a, "--frames"))
        return parse_frames(c, v);
    if (!strcmp(a, "--region"))
        return parse_region(c, v);
    if (!strcmp(a, "--deps")) {
        c->deps = v;
        return 0;
    }
    {
        const char *dash = strchr(v, '-');
        size_t n = dash ? (size_t)(dash - v) : strlen(v);
        if (!frame_num(v, n, &c->frame_n) ||
            !frame_num(dash ? dash + 1 : v, dash ? strlen(dash + 1) : n, &c->frame_m) ||
            c->frame_m < c->frame_n)
            return usage_error("render", "bad value for --frame: '%s' (expected a frame number "
                               "0..999999999, or N-M with N <= M)", v);
    }
    c->have_frame = true;
    return 0;
}

/* The output name's frame field: exactly one %d, %0Nd or %Nd (N <= 9); %% is a '%'.  Returns
 * the number of fields, or -1 for any other conversion. */
static int frame_fields(const char *pat)
{
    int n = 0;
    const char *p;
    for (p = pat; *p; p++) {
        if (*p != '%')
            continue;
        if (p[1] == '%') {
            p++;
            continue;
        }
        p++;
        if (*p == '0')
            p++;
        if (*p >= '1' && *p <= '9')
            p++;
        if (*p != 'd')
            return -1;
        n++;
    }
    return n;
}

/* The frame's file name from the pattern (checked by frame_fields). */
ut_scene_time frame_time(const cli *c, long frame)
{
    ut_scene_time t;
    t.frame = frame;
    t.clock = c->have_frames && c->frame_b > c->frame_a
                  ? (double)(frame - c->frame_a) / (double)(c->frame_b - c->frame_a) : 0.0;
    return t;
}

static bool frame_name(const char *pat, long frame, char *buf, size_t cap)
{
    int n;
    if (frame_fields(pat) == 0) {
        n = snprintf(buf, cap, "%s", pat);
    } else {
        /* the pattern holds one integer conversion: nothing else reaches printf */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
#endif
        n = snprintf(buf, cap, pat, (int)frame);
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
    }
    return n > 0 && (size_t)n < cap;
}

/* Write a file atomically: to a temporary beside it (removed on SIGINT, SIGTERM or SIGHUP
 * by cli_signal.c), renamed when complete. */
static FILE *open_temp(const char *path, char *tmp, size_t cap)
{
    int n = snprintf(tmp, cap, "%s.tmp-%ld", path, (long)getpid());
    FILE *fp;
    if (n <= 0 || (size_t)n >= cap || !(fp = fopen(tmp, "w")))
        return NULL;
    cli_temp_hook(NULL, tmp);
    return fp;
}

static int commit_temp(FILE *fp, const char *tmp, const char *path)
{
    int bad = ferror(fp);
    bool ok = fclose(fp) == 0 && !bad && rename(tmp, path) == 0;
    cli_temp_hook(NULL, NULL);
    if (!ok) {
        fprintf(stderr, "utah: %s: cannot write: %s\n", path, strerror(errno));
        remove(tmp);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* OUT.region: the part's place in the full frame (docs/batch.md). */
static int write_sidecar(const cli *c, const frame_keep *k)
{
    char path[PATH_MAX], tmp[PATH_MAX + 32];
    FILE *fp;
    if (snprintf(path, sizeof path, "%s.region", c->out) >= (int)sizeof path ||
        !(fp = open_temp(path, tmp, sizeof tmp))) {
        fprintf(stderr, "utah: %s.region: cannot write: %s\n", c->out, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    fprintf(fp, "utah-region 1\nfull %d %d\nregion %d %d %d %d\n", k->o.width, k->o.height,
            c->region[0], c->region[1], c->region[2], c->region[3]);
    return commit_temp(fp, tmp, path);
}

/* A make file name: spaces, '#', '$' and ':' escaped as make reads them. */
static void put_make_name(FILE *fp, const char *s)
{
    for (; *s; s++) {
        if (*s == '$')
            fputc('$', fp);
        else if (*s == ' ' || *s == '#' || *s == ':' || *s == '\\')
            fputc('\\', fp);
        fputc(*s, fp);
    }
}

/* "TARGETS: FILES" and, as gcc -MP does, an empty rule per file (a deleted include does not
 * stop make).  Targets: every output (and sidecar) this command wrote. */
static int write_deps(const char *dpath, const ut_scene *sc, char **outs, long n_outs,
                      bool region)
{
    char tmp[PATH_MAX + 32];
    const char *f;
    FILE *fp = open_temp(dpath, tmp, sizeof tmp);
    long i;
    size_t j;
    if (!fp) {
        fprintf(stderr, "utah: %s: cannot write: %s\n", dpath, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    for (i = 0; i < n_outs; i++) {
        put_make_name(fp, outs[i]);
        if (region) {
            fputc(' ', fp);
            put_make_name(fp, outs[i]);
            fputs(".region", fp);
        }
        fputs(i + 1 < n_outs ? " \\\n" : ":", fp);
    }
    for (j = 0; (f = ut_scene_file(sc, j)) != NULL; j++) {
        fputs(" \\\n  ", fp);
        put_make_name(fp, f);
    }
    fputc('\n', fp);
    for (j = 0; (f = ut_scene_file(sc, j)) != NULL; j++) {
        fputc('\n', fp);
        put_make_name(fp, f);
        fputs(":\n", fp);
    }
    return commit_temp(fp, tmp, dpath);
}

/* -MD: OUT with its extension replaced by .d */
static bool md_name(const char *out, char *buf, size_t cap)
{
    const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
    size_t n = dot && (!slash || dot > slash) ? (size_t)(dot - out) : strlen(out);
    if (n + 3 > cap)
        return false;
    memcpy(buf, out, n);
    strcpy(buf + n, ".d");
    return true;
}

/* "utah: frame 12 (3 of 10) done; ETA 14 s" after each frame of a sequence on a terminal. */
static void frame_progress(const cli *c, long i, long n, double t0)
{
    double el = (now_ms() - t0) / 1000;
    if (c->quiet || !(c->progress || isatty(2)) || n < 2)
        return;
    fprintf(stderr, "utah: frame %ld (%ld of %ld) done in %.1f s overall", c->cur_frame, i + 1,
            n, el);
    if (i + 1 < n)
        fprintf(stderr, "; ETA %.0f s", el * (double)(n - i - 1) / (double)(i + 1));
    fputc('\n', stderr);
}

static int render_all(ut_context *ctx, cli *c, const char *pat, char **outs, long n,
                      frame_keep *k)
{
    double t0 = now_ms();
    long i;
    int rc = 0;
    for (i = 0; i < n && rc == 0; i++) {
        long f = c->have_frame ? c->frame_n + i : c->frame_a + i * c->frame_step;
        ut_scene_time t = frame_time(c, f);
        if (!(outs[i] = malloc(PATH_MAX)) || !frame_name(pat, f, outs[i], PATH_MAX)) {
            fprintf(stderr, "utah render: %s: cannot make the name of frame %ld\n", pat, f);
            return EXIT_BAD_INPUT;
        }
        c->out = outs[i];
        c->cur_frame = f;
        rc = render_frame(ctx, c, c->have_frames || c->have_frame ? &t : NULL, k);
        if (rc == 0 && c->have_region)
            rc = write_sidecar(c, k);
        if (rc == 0)
            frame_progress(c, i, n, t0);
        else if (c->have_frames || c->have_frame)
            fprintf(stderr, "utah render: stopped at frame %ld (clock %g)%s\n", f, t.clock,
                    i ? "; the frames before it are written" : "");
    }
    return rc;
}

int cmd_render(ut_context *ctx, cli *c)
{
    frame_keep k;
    const char *pat = c->out;
    char **outs, dname[PATH_MAX];
    long n = 1, i;
    int rc, fields;
    if (!c->scene)
        return usage_error("render", "needs a SCENE file%s", "");
    if (!c->out)
        return usage_error("render", "needs -o OUT (.png .exr .ppm .rgbx)%s", "");
    if (c->have_frame && c->have_frames &&
        (c->frame_n < c->frame_a || c->frame_m > c->frame_b))
        return usage_error("render", "--frame lies outside the --frames range%s", "");
    if (c->have_frames && !c->have_frame)
        n = (c->frame_b - c->frame_a) / c->frame_step + 1;
    else if (c->have_frame)
        n = c->frame_m - c->frame_n + 1;
    if ((fields = frame_fields(pat)) < 0 || fields > 1)
        return usage_error("render", "-o %s: the name may hold one frame field (%%d, %%04d), "
                           "and %%%% for a '%%', nothing else", pat);
    if (n > 1 && fields == 0)
        return usage_error("render", "-o %s: a sequence of frames needs %%d (or %%04d) in the "
                           "output name, where the frame number goes", pat);
    if (!(outs = calloc((size_t)n, sizeof *outs))) {
        fprintf(stderr, "utah: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    memset(&k, 0, sizeof k);
    rc = render_all(ctx, c, pat, outs, n, &k);
    if (rc == 0 && c->deps)
        rc = write_deps(c->deps, k.sc, outs, n, c->have_region);
    for (i = 0; rc == 0 && c->md && i < n; i++)
        rc = md_name(outs[i], dname, sizeof dname)
                 ? write_deps(dname, k.sc, &outs[i], 1, c->have_region) : EXIT_USAGE;
    for (i = 0; i < n; i++)
        free(outs[i]);
    free(outs);
    ut_image_free(k.img);
    ut_scene_free(k.sc);
    return rc;
}

/* ---- utah stitch OUT PART... ---- */

typedef struct part {
    const char *path;
    int full[2], r[4];             /* the frame's size; x0 y0 x1 y1 */
    ut_image *img;
} part;

/* PART.region into p: 0, -1 when there is none, or an exit code. */
static int read_sidecar(part *p)
{
    char path[PATH_MAX], word[32];
    FILE *fp;
    int ver = 0, got;
    errno = 0;
    if (snprintf(path, sizeof path, "%s.region", p->path) >= (int)sizeof path ||
        !(fp = fopen(path, "r")))
        return -1;
    got = fscanf(fp, "%31s %d", word, &ver) == 2 && !strcmp(word, "utah-region") && ver == 1 &&
          fscanf(fp, " full %d %d", &p->full[0], &p->full[1]) == 2 &&
          fscanf(fp, " region %d %d %d %d", &p->r[0], &p->r[1], &p->r[2], &p->r[3]) == 4;
    fclose(fp);
    if (!got || p->full[0] < 1 || p->full[1] < 1 || p->full[0] > 65536 || p->full[1] > 65536 ||
        p->r[0] < 0 || p->r[1] < 0 || p->r[2] <= p->r[0] || p->r[3] <= p->r[1] ||
        p->r[2] > p->full[0] || p->r[3] > p->full[1]) {
        fprintf(stderr, "utah stitch: %s.region: expected 'utah-region 1', 'full W H' and "
                "'region X0 Y0 X1 Y1' inside the frame, found something else\n", p->path);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* The refusal of a part with no place: its file names none (or only an offset) and its
 * sidecar cannot be read (errno from read_sidecar's open, 0 for a name too long). */
static int no_region(const part *p, bool offset_only)
{
    fprintf(stderr, "utah stitch: %s: no region: the file names no place in a frame%s and "
            "%s.region cannot be read (%s); a part is made by utah render --region\n",
            p->path, offset_only ? " (only an offset)" : "", p->path,
            errno ? strerror(errno) : "its name is too long");
    return EXIT_BAD_INPUT;
}

/* The part read (p->img) and its place: the file's own metadata where it has some (EXR data
 * window, PNG oFFs + utah-region text, PPM comment), PART.region otherwise (always for raw
 * RGBx, whose size it gives); where both exist they must agree.  0 or an exit code. */
static int read_part(ut_context *ctx, part *p)
{
    ut_image_origin g;
    ut_status st;
    int rc, w, h;
    if (ut_file_format_from_path(p->path) == UT_FILE_FORMAT_RGBX) {   /* no header: sidecar */
        if ((rc = read_sidecar(p)) != 0)
            return rc > 0 ? rc : no_region(p, false);
        st = ut_image_read_rgbx(ctx, p->path, p->r[2] - p->r[0], p->r[3] - p->r[1], &p->img);
        return st == UT_OK ? 0 : fail(ctx, st);
    }
    if ((st = ut_image_read_origin(ctx, p->path, &p->img, &g)) != UT_OK)
        return fail(ctx, st);
    w = ut_image_width(p->img);
    h = ut_image_height(p->img);
    if ((rc = read_sidecar(p)) > 0)
        return rc;
    if (rc == 0 && g.placed && g.x == 0 && g.y == 0 && g.full_width == w && g.full_height == h)
        g.placed = false;     /* a whole image of its own frame (any EXR): the sidecar says */
    if (rc < 0 && (!g.placed || !g.full_width))
        return no_region(p, g.placed);
    if (rc == 0 && g.placed &&
        (g.x != p->r[0] || g.y != p->r[1] ||
         (g.full_width && (g.full_width != p->full[0] || g.full_height != p->full[1])))) {
        fprintf(stderr, "utah stitch: %s: its metadata puts it at (%d, %d) of a %d x %d frame, "
                "but %s.region at (%d, %d) of a %d x %d one\n", p->path, g.x, g.y,
                g.full_width, g.full_height, p->path, p->r[0], p->r[1], p->full[0], p->full[1]);
        return EXIT_BAD_INPUT;
    }
    if (rc < 0) {
        p->full[0] = g.full_width;
        p->full[1] = g.full_height;
        p->r[0] = g.x;
        p->r[1] = g.y;
        p->r[2] = g.x + w;
        p->r[3] = g.y + h;
        if (g.x < 0 || g.y < 0 || p->r[2] > g.full_width || p->r[3] > g.full_height) {
            fprintf(stderr, "utah stitch: %s: its metadata puts its %d x %d pixels at (%d, %d), "
                    "outside the %d x %d frame\n", p->path, w, h, g.x, g.y, g.full_width,
                    g.full_height);
            return EXIT_BAD_INPUT;
        }
    }
    if (w != p->r[2] - p->r[0] || h != p->r[3] - p->r[1]) {
        fprintf(stderr, "utah stitch: %s is %d x %d, but its region %d,%d,%d,%d is %d x %d\n",
                p->path, w, h, p->r[0], p->r[1], p->r[2], p->r[3], p->r[2] - p->r[0],
                p->r[3] - p->r[1]);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

static bool covers(const part *p, long x, long y)
{
    return x >= p->r[0] && x < p->r[2] && y >= p->r[1] && y < p->r[3];
}

/* Part i against the ones before it: the same frame, no overlap.  0 or exit 1 naming them. */
static int check_part(const part *ps, int i)
{
    int j;
    if (ps[i].full[0] != ps[0].full[0] || ps[i].full[1] != ps[0].full[1]) {
        fprintf(stderr, "utah stitch: %s is a part of a %d x %d frame, but %s of a %d x %d "
                "one\n", ps[i].path, ps[i].full[0], ps[i].full[1], ps[0].path,
                ps[0].full[0], ps[0].full[1]);
        return EXIT_BAD_INPUT;
    }
    for (j = 0; j < i; j++)
        if (ps[i].r[0] < ps[j].r[2] && ps[j].r[0] < ps[i].r[2] && ps[i].r[1] < ps[j].r[3] &&
            ps[j].r[1] < ps[i].r[3]) {
            fprintf(stderr, "utah stitch: %s (%d,%d,%d,%d) and %s (%d,%d,%d,%d) overlap\n",
                    ps[j].path, ps[j].r[0], ps[j].r[1], ps[j].r[2], ps[j].r[3], ps[i].path,
                    ps[i].r[0], ps[i].r[1], ps[i].r[2], ps[i].r[3]);
            return EXIT_BAD_INPUT;
        }
    return 0;
}

/* Every pixel in a part (they do not overlap, so their areas add): 0 or exit 1. */
static int check_cover(const part *ps, int n)
{
    double area = 0;
    int i;
    for (i = 0; i < n; i++)
        area += (double)(ps[i].r[2] - ps[i].r[0]) * (ps[i].r[3] - ps[i].r[1]);
    if (area < (double)ps[0].full[0] * ps[0].full[1]) {
        /* the first uncovered pixel lies at x in {0, every x1}, y in {0, every y1} */
        long x = 0, y = 0, cx, cy;
        bool found = false;
        for (cy = -1; cy < n && !found; cy++)
            for (cx = -1; cx < n && !found; cx++) {
                bool in = false;
                x = cx < 0 ? 0 : ps[cx].r[2];
                y = cy < 0 ? 0 : ps[cy].r[3];
                if (x >= ps[0].full[0] || y >= ps[0].full[1])
                    continue;
                for (i = 0; i < n && !in; i++)
                    in = covers(&ps[i], x, y);
                found = !in;
            }
        fprintf(stderr, "utah stitch: the parts leave pixels of the %d x %d frame missing, "
                "(%ld, %ld) among them\n", ps[0].full[0], ps[0].full[1], x, y);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* Read each part in turn, check it against the ones before and copy it into *out (the first
 * part's pixel format), then check that they cover the frame: the full image and one part
 * in memory at a time. */
static int assemble(ut_context *ctx, part *ps, int n, ut_image **out)
{
    ut_status st;
    int i, y, rc;
    for (i = 0; i < n; i++) {
        int w;
        size_t px;
        if ((rc = read_part(ctx, &ps[i])) != 0 || (rc = check_part(ps, i)) != 0)
            return rc;
        w = ps[i].r[2] - ps[i].r[0];
        if (!*out && (st = ut_image_create(ctx, ps[0].full[0], ps[0].full[1],
                                           ut_image_format(ps[i].img), out)) != UT_OK)
            return fail(ctx, st);
        if (ut_image_format(ps[i].img) != ut_image_format(*out)) {
            ut_image *cv = NULL;
            if ((st = ut_image_convert(ps[i].img, ut_image_format(*out), &cv)) != UT_OK)
                return fail(ctx, st);
            ut_image_free(ps[i].img);
            ps[i].img = cv;
        }
        px = ut_image_pixel_size(ut_image_format(*out));
        for (y = ps[i].r[1]; y < ps[i].r[3]; y++)
            memcpy((char *)ut_image_data(*out) + (size_t)y * ut_image_stride(*out) +
                   (size_t)ps[i].r[0] * px, (const char *)ut_image_cdata(ps[i].img) +
                   (size_t)(y - ps[i].r[1]) * ut_image_stride(ps[i].img), (size_t)w * px);
        ut_image_free(ps[i].img);
        ps[i].img = NULL;
    }
    return check_cover(ps, n);
}

int cmd_stitch(ut_context *ctx, int argc, char **argv)
{
    ut_write_opts w;
    ut_image *full = NULL;
    const char *out = NULL;
    part *ps;
    int i, n = 0, rc;
    memset(&w, 0, sizeof w);
    if (!(ps = calloc((size_t)argc, sizeof *ps))) {
        fprintf(stderr, "utah: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    for (i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--force")) w.force = true;
        else if (!strcmp(argv[i], "--png16")) w.png_bits = 16;
        else if (!strcmp(argv[i], "--exr-float")) w.exr_float = true;
        else if (!strcmp(argv[i], "--alpha")) w.png_alpha = true;
        else if (argv[i][0] == '-' && argv[i][1]) {
            free(ps);
            return usage_error("stitch", "unknown option '%s'", argv[i]);
        } else if (!out) out = argv[i];
        else ps[n++].path = argv[i];
    }
    if (!out || n == 0) {
        free(ps);
        return usage_error("stitch", "needs OUT and at least one PART: utah stitch OUT "
                           "PART...%s", "");
    }
    if ((rc = check_output("stitch", out, w.force)) == 0 &&
        (rc = assemble(ctx, ps, n, &full)) == 0) {
        ut_status st;
        w.temp_fn = cli_temp_hook;
        if ((st = ut_image_write(full, out, &w)) != UT_OK)
            rc = fail(ctx, st);
    }
    for (i = 0; i < n; i++)
        ut_image_free(ps[i].img);
    free(ps);
    ut_image_free(full);
    return rc;
}
