/* src/io/io.h: internal reader/writer interfaces: the bounded lexer every text reader uses,
 * whole-file loading, the per-format readers and atomic output files.  Never installed.
 * Contract: a reader never reads past [p, end) of its buffer; every error is recorded as
 * "FILE:LINE: expected X, found Y" with UT_ERR_PARSE (or UT_ERR_RANGE for absurd sizes). */
#ifndef UT_SRC_IO_H
#define UT_SRC_IO_H
#include "../scene/scene_impl.h"
#include <stdio.h>

/* Limits against absurd declared counts (a count larger than the bytes left in the file can
 * describe is rejected too). */
#define UT__MAX_ELEMENTS  (1u << 28)
#define UT__MAX_INCLUDE_DEPTH 16

/* The animation variables of a load (.utah expressions): clock (0..1 over the sequence) and
 * the frame number; used is set when an expression reads either. */
typedef struct ut__expr_vars {
    double clock, frame;
    bool   used;
} ut__expr_vars;

typedef struct ut__lex {
    ut_context *ctx;
    const char *name;           /* file name for messages */
    const char *p, *end;        /* cursor and end of input (no NUL terminator needed) */
    int         line;           /* 1-based line of *p */
    char        comment;        /* comment character ('#'), or 0 for none */
    const char *start;          /* start of input (for columns) */
    ut__expr_vars *vars;        /* non-NULL: numbers may be expressions (.utah) */
} ut__lex;

void ut__lex_init(ut__lex *lx, ut_context *ctx, const char *name, const char *data, size_t n,
                  char comment);
/* The 1-based column of q (a pointer into the line lx is on). */
int  ut__lex_column(const ut__lex *lx, const char *q);
/* Evaluate the expression s[0..n) (docs/formats.md, "Expressions") with lx->vars; errors
 * read "FILE:LINE:COLUMN: expected X, found Y". */
ut_status ut__expr_eval(ut__lex *lx, const char *s, size_t n, double *out);
/* Skip blanks (spaces, tabs, \r) and comments; newlines too when cross_lines. */
void ut__lex_skip(ut__lex *lx, bool cross_lines);
bool ut__lex_eof(ut__lex *lx);                 /* after skipping blanks, lines and comments */
bool ut__lex_eol(ut__lex *lx);                 /* at end of line or input (skips blanks) */
/* Skip to the start of the next line. */
void ut__lex_next_line(ut__lex *lx);
/* Next token (a run of non-blank characters, not crossing lines unless cross_lines); the
 * token is copied NUL-terminated into buf (cap bytes; longer tokens are an error).  On end
 * of line/input: error "expected <what>, found end of line/file". */
ut_status ut__lex_word(ut__lex *lx, bool cross_lines, char *buf, size_t cap, const char *what);
/* The rest of the line up to a comment, blanks trimmed, into buf (may be empty; unprintable
 * characters replaced by '?'); longer than cap - 1 is an error naming what. */
ut_status ut__lex_rest(ut__lex *lx, char *buf, size_t cap, const char *what);
/* Peek the next token without consuming it (same rules); false at end of line/input. */
bool ut__lex_peek(ut__lex *lx, bool cross_lines, char *buf, size_t cap);
/* A finite decimal number; NaN, Inf, overflow or trailing junk are errors naming what. */
ut_status ut__lex_double(ut__lex *lx, bool cross_lines, double *out, const char *what);
ut_status ut__lex_float(ut__lex *lx, bool cross_lines, float *out, const char *what);
/* A position coordinate: ut__lex_float's checks, kept in double (mesh builders hold
 * positions in double until they pick the mesh's origin). */
ut_status ut__lex_coord(ut__lex *lx, bool cross_lines, double *out, const char *what);
/* The fast path of the hot loops: read n finite numbers within float range (the first may
 * cross lines when cross_first, the others stay on its line) and return true; on anything
 * else restore the lexer and return false, recording nothing, so that the caller can re-read
 * them one by one with their descriptions and get the exact error. */
bool ut__lex_try_numbers(ut__lex *lx, bool cross_first, double *v, int n);
/* An integer in [lo, hi]. */
ut_status ut__lex_long(ut__lex *lx, bool cross_lines, long lo, long hi, long *out,
                       const char *what);
/* The in-place number paths of the lexer on [s, end): Clinger's fast path or Eisel-Lemire,
 * strtod's value to the bit; returns where the number stops, or NULL where neither decides
 * (then the callers copy the token for strtod). */
const char *ut__scan_decimal(const char *s, const char *end, double *out);
/* Parse a whole token as a finite double (no lexer); false if not a number. */
bool ut__parse_double(const char *s, double *out);
/* Record "NAME:LINE: msg" (printf format) as st. */
ut_status ut__lex_fail(ut__lex *lx, ut_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* The pending failure (a callee's, without a place) again as "NAME:LINE: message". */
ut_status ut__lex_rewrap(ut__lex *lx, ut_status st);
/* A declared count (an integer on this or a following line).  Digits beyond a long are an
 * absurd count (UT_ERR_RANGE) like any other count the file cannot hold; anything else that
 * is not an integer is a parse error. */
ut_status ut__lex_count(ut__lex *lx, long *out, const char *what);
/* UT_OK at the end of the line (blanks and a comment allowed), else "expected end of line
 * after <after>, found '<token>'". */
ut_status ut__lex_need_eol(ut__lex *lx, const char *after);
/* ASCII case-insensitive equality of two words. */
bool ut__word_is(const char *a, const char *b);
/* Replace unprintable characters of s by '?' (for quoting input in messages). */
void ut__printable(char *s);
/* Bytes left from the cursor: the bound for declared counts. */
size_t ut__lex_left(const ut__lex *lx);

/* The elements a reader can expect in left bytes when n took used bytes: that rate, an
 * eighth more (the hint its builder reserves, ut__mb_reserve). */
static inline size_t ut__estimate_left(size_t n, size_t used, size_t left)
{
    double e = (double)left * (double)(n ? n : 1) / (double)(used ? used : 1) * 1.125 + 16;
    return e < (double)UT__MAX_ELEMENTS ? (size_t)e : (size_t)UT__MAX_ELEMENTS;
}
/* At the end of a line (or of the input) after a number read in place: the common case in
 * line, the rest (blanks, a comment) by ut__lex_eol. */
static inline bool ut__lex_at_eol(ut__lex *lx)
{
    return lx->p >= lx->end || *lx->p == '\n' || ut__lex_eol(lx);
}

/* Read a whole file into memory (NUL-terminated for convenience; *n excludes the NUL).
 * Missing file, a directory, or a read error give UT_ERR_IO with the path and errno text. */
ut_status ut__read_file(ut_context *ctx, const char *path, char **data, size_t *n);
/* A file's bytes for a reader: regular files of UT__MAP_MIN_BYTES or more are mapped
 * (read-only, private: the page cache's pages, neither copied nor zeroed), others and any
 * file mmap refuses are read by ut__read_file.  The bytes are not NUL-terminated; the same
 * errors and memory-budget check as ut__read_file.  ut__unmap_file releases either kind. */
#define UT__MAP_MIN_BYTES (1 << 20)
typedef struct ut__file_view {
    const char *data;
    size_t      n;
    bool        mapped;
} ut__file_view;
ut_status ut__map_file(ut_context *ctx, const char *path, ut__file_view *v);
void      ut__unmap_file(ut_context *ctx, ut__file_view *v);

/* One file of a load on the include stack: the file that included it, where, and its
 * identity (device and inode), so that an include cycle is found as a cycle. */
typedef struct ut__include {
    struct ut__include *up;    /* the including file; NULL for the top file */
    const char *name;          /* the path as opened (the top file: as given) */
    int         line;          /* the line of up's include statement */
    bool        have_id;       /* dev and ino are known (not for a scene from memory) */
    unsigned long long dev, ino;
    bool        reported;      /* an error inside already names the include chain */
} ut__include;

/* What a scene reader appends to: the scene, and the state a .utah file sets for the objects
 * it includes (the current object transform and material). */
typedef struct ut__read_state {
    ut_scene   *sc;
    ut_mat4d    xf;            /* object to world for objects read now */
    int         material;      /* -1: the file's own colours or the default material */
    double      crease;        /* for meshes read now (.utah "crease"; UT_CREASE_OFF: none) */
    int         depth;         /* include depth */
    const char *dir;           /* directory of the including file, for relative includes */
    ut__include *inc;          /* the file being read (NULL before the top file is opened) */
    int         at_line;       /* the line of the include statement ut__read_path reads for */
    ut__expr_vars *vars;       /* clock and frame for .utah expressions (never NULL in a load) */
} ut__read_state;

/* Finish mb into a mesh object with rs's transform, material and crease (its missing vertex
 * normals generated) and append it to rs->sc (on failure nothing is appended; mb is left
 * for the caller to free). */
ut_status ut__push_mesh(ut__mesh_builder *mb, const ut__read_state *rs);

/* The per-format readers: parse lx's whole input into rs->sc.  On failure the scene may hold
 * objects already read; ut_scene_load discards the whole scene then. */
ut_status ut__read_tri(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_idx(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_obj(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_nff(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_bpt(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_utah(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_ply(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_stl(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_off(ut__lex *lx, ut__read_state *rs);
/* The formats read through assimp (rd_assimp.c): is name's extension one, and read it (from
 * path itself when data is NULL, so that its side files are found; else from memory).
 * Without the assimp feature: UT_ERR_UNSUPPORTED naming the package. */
bool      ut__assimp_ext(const char *name);
/* Load assimp (the shared library soname, dlopen) onto ctx unless it is loaded already; it
 * stays until the context is destroyed.  UT_ERR_UNSUPPORTED naming path and the package when
 * it cannot be loaded or lacks a function the reader calls.  Only with UT_HAVE_ASSIMP. */
ut_status ut__assimp_load(ut_context *ctx, const char *path, const char *soname);
ut_status ut__read_assimp(ut_context *ctx, const char *path, const char *data, size_t n,
                          ut__read_state *rs);
/* The curve and surface statements of .utah (rd_utah_geom.c): is kw one, and read it. */
bool      ut__utah_geom_keyword(const char *kw);
ut_status ut__read_utah_geom(ut__lex *lx, ut__read_state *rs, const char *kw);
/* The volume statements of .utah (rd_volume.c): is kw one, and read it. */
bool      ut__utah_volume_keyword(const char *kw);
ut_status ut__read_utah_volume(ut__lex *lx, ut__read_state *rs, const char *kw);
/* Volume headers (rd_nrrd.c): NRRD (.nrrd, .nhdr) and MetaImage (.mhd). */
ut_status ut__read_nrrd(ut__lex *lx, ut__read_state *rs);
ut_status ut__read_mhd(ut__lex *lx, ut__read_state *rs);
/* "u8" ... "f64" to the type (UT_VOXEL_DEFAULT: not one). */
ut_voxel_type ut__voxel_type_parse(const char *s);
/* v's voxels from data[off, n): raw (exactly the bytes the dims need) or a zlib/gzip
 * stream (without zlib: UT_ERR_UNSUPPORTED); errors name the file and the byte offset.
 * ut__volume_from: a new volume of type t and dims n from them, its sizes checked against
 * the data before anything is allocated (a volume beyond the memory budget is UT_ERR_RANGE
 * at the data's offset); placed at the unit grid (ut__volume_place). */
ut_status ut__volume_data(ut_context *ctx, const char *name, const unsigned char *data,
                          size_t n, size_t off, bool compressed, bool big_endian, ut__volume *v);
ut_status ut__volume_from(ut_context *ctx, const char *name, ut_voxel_type t, const int n[3],
                          const unsigned char *data, size_t len, size_t off, bool compressed,
                          bool big_endian, ut__volume **out);
/* A material library (rd_mtl.c): its materials added to rs->sc under their names (found
 * with ut__find_material), textures relative to the library's folder. */
ut_status ut__read_mtl(ut_context *ctx, const char *path, ut__read_state *rs);
/* The latest material named name, or -2 when there is none. */
int       ut__find_material(const ut_scene *sc, const char *name);
/* dir/file, or file when it is absolute or dir is empty (NULL: no memory). */
char     *ut__path_join(ut_context *ctx, const char *dir, const char *file);
/* Read data (named name) by the extension of name into rs. */
ut_status ut__read_any(ut_context *ctx, const char *name, const char *data, size_t n,
                       ut__read_state *rs);
/* Read the file at path (relative to rs->dir unless absolute) into rs.  Below the top file
 * (an include at line rs->at_line of rs->inc), an unknown extension, an include cycle or
 * nesting deeper than UT__MAX_INCLUDE_DEPTH is an error at that line, and an error inside
 * the file gets the include chain appended once: "(included from B:3 <- A:1)". */
ut_status ut__read_path(ut_context *ctx, const char *path, ut__read_state *rs);

/* ---- atomic output ---- */
/* Output goes to "<dir>/.<base>.tmp-XXXXXX" (mkstemp; the base shortened to fit NAME_MAX)
 * and is renamed over path on commit; abort removes the temporary.  The directory must exist
 * and be writable (else UT_ERR_IO).  w (may be NULL) gives force (replace a file that is not
 * writable; else UT_ERR_IO and nothing is created) and the temporary-file hook, called with
 * the temporary's path once it exists and with NULL once it is renamed or removed.  A
 * replaced file's permission bits go to the new one. */
#define UT__OUT_BUFFER ((size_t)256 << 10)  /* a 3 MB image in 13 writes rather than 769 */
typedef struct ut__outfile {
    ut_context *ctx;
    FILE *fp;
    char *path, *tmp;
    char *buf;                     /* fp's buffer (UT__OUT_BUFFER bytes), or NULL: stdio's */
    bool keep_mode;                /* path existed: give the new file its mode */
    unsigned mode;                 /* its permission bits */
    void (*temp_fn)(void *user, const char *tmp_path);
    void *temp_user;
} ut__outfile;
ut_status ut__out_open(ut_context *ctx, const char *path, const ut_write_opts *w,
                       ut__outfile *of);
/* fflush + fsync-free close, check every error, rename; on failure the temp file is removed. */
ut_status ut__out_commit(ut__outfile *of);
void      ut__out_abort(ut__outfile *of);

/* Image file codecs (src/io/wr_*.c, rd_*.c): write to an open FILE, read from memory. */
ut_status ut__write_ppm(const ut_image *img, FILE *fp, const ut_write_opts *o);
ut_status ut__write_rgbx(const ut_image *img, FILE *fp, const ut_write_opts *o);
ut_status ut__write_png(const ut_image *img, FILE *fp, const ut_write_opts *o);
/* PNG level 1's deflate (png_deflate.c): rows (8- or 16-bit samples) filtered Up, matches
 * at the distances 1, the pixel and the row above only, per-block Huffman codes; a zlib
 * stream handed to sink one piece per block.  ut__zrows_row gives the buffer (raw_cap
 * bytes, the row its first raw_n) where the next row goes; ut__zrows_put codes it;
 * ut__zrows_end closes the stream.  Needs zlib (its adler32): built with libpng. */
typedef ut_status (*ut__zsink)(void *user, const unsigned char *p, size_t n);
typedef struct ut__zrows ut__zrows;
ut_status ut__zrows_begin(ut_context *ctx, size_t raw_n, size_t raw_cap, int pixel_bytes,
                          ut__zsink sink, void *user, ut__zrows **out);
unsigned char *ut__zrows_row(ut__zrows *z);
ut_status ut__zrows_put(ut__zrows *z);
ut_status ut__zrows_end(ut__zrows *z);
void ut__zrows_free(ut__zrows *z);             /* NULL: no-op */
/* The optimal prefix-code lengths of freq[0..n) (n <= 286) within limit (<= 15) bits, by
 * package-merge; every code is complete (at least two symbols get a length: where fewer are
 * used, unused ones are added). */
void ut__zrows_code_lengths(const uint32_t *freq, int n, int limit, unsigned char *len);
ut_status ut__write_exr(const ut_image *img, const char *tmp_path, const ut_write_opts *o);
/* The EXR file's bytes in memory (*data from the context's allocator). */
ut_status ut__encode_exr(const ut_image *img, const ut_write_opts *o, unsigned char **data,
                         size_t *size);
/* The readers take origin NULL (not asked) or zeroed, and fill it from the file's metadata
 * (ut_image_read_origin). */
ut_status ut__read_ppm(ut_context *ctx, const char *name, const unsigned char *data, size_t n,
                       ut_image **out, ut_image_origin *origin);
ut_status ut__read_png(ut_context *ctx, const char *name, const unsigned char *data, size_t n,
                       ut_image **out, ut_image_origin *origin);
ut_status ut__read_exr(ut_context *ctx, const char *path, ut_image **out,
                       ut_image_origin *origin);

/* The "utah-region" metadata text of PNG and PPM parts (src/io/origin.c):
 * "full W H region X0 Y0 X1 Y1", single spaces, decimal, X1 and Y1 exclusive. */
#define UT__ORIGIN_TEXT_CAP 96
/* The text for a w x h image at o (o->placed) into buf (UT__ORIGIN_TEXT_CAP bytes). */
void      ut__origin_text(const ut_image_origin *o, int w, int h, char *buf);
/* Parse n bytes of s (no NUL needed) as that text for a w x h image: the frame 1..65536 each
 * way, the region inside it and w x h.  False for anything else; *o is set only on success. */
bool      ut__origin_parse(const char *s, size_t n, int w, int h, ut_image_origin *o);
/* o (placed) fits a w x h image inside its frame: UT_OK, else UT_ERR_RANGE naming origin. */
ut_status ut__origin_check(ut_context *ctx, const ut_image_origin *o, int w, int h);
#endif
