/* src/io/png_deflate.c: PNG level 1, utah's deflate: a zlib stream (RFC 1950/1951) of PNG
 * scanlines (8- or 16-bit samples alike: the filter works on bytes), each filtered Up (filter
 * type 2: the byte minus the byte above, the first row against zeros), with matches sought
 * at three distances only: 1 (a run of one byte), the pixel's size (the pixel to the left)
 * and the filtered row's length (the byte above, where a row fits the 32 KiB window).  A
 * match is kept from 4 bytes, the longest of the three, greedily; the rest are literals.
 * Blocks of whole rows (up to BLOCK_TOKENS tokens) are coded with their own Huffman
 * codes (BTYPE 2) of the optimal lengths within 15 bits (7 for the code-length code), every
 * code complete.  The stream goes out one piece per block through the caller's sink.  No
 * hash tables and no window beyond the row above: a rendered image's background and flat or
 * linear shading become runs and repeats, the rest Huffman-coded residuals. */
#include "io.h"
#ifdef UT_HAVE_ZLIB
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
#include <emmintrin.h>
#endif

enum { BLOCK_TOKENS = 1 << 16, RING_ROWS = 4, NLIT = 286, NDIST = 30, NCL = 19,
       MIN_MATCH = 4, MAX_MATCH = 258, MAX_DIST = 32768 };

static const unsigned short len_base[29] = { 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23,
    27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258 };
static const unsigned char len_extra[29] = { 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2,
    3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0 };
static const unsigned char cl_order[NCL] = { 16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3,
    13, 2, 14, 1, 15 };

/* A token: a literal byte (< 256) or a match, 256 * (1 + k) + length - 3 with k the
 * candidate (0: distance 1, 1: the pixel size, 2: the row above). */
typedef uint16_t token;

struct ut__zrows {
    ut_context    *ctx;
    ut__zsink      sink;
    void          *user;
    size_t         raw_n;          /* bytes of a row, without the filter byte */
    size_t         raw_cap;        /* bytes of a raw ring slot (>= raw_n) */
    size_t         row_n;          /* raw_n + 1: a filtered row */
    int            rows;           /* rows put so far */
    int            slot;           /* ring slot of the next row */
    unsigned char *raw;            /* RING_ROWS + 1 raw rows */
    unsigned char *filt;           /* RING_ROWS + 1 filtered rows, contiguous */
    unsigned       dist[3];        /* the candidates' distances */
    int            ncand;          /* 3, or 2 where a row is longer than the window */
    token         *tok;
    size_t         ntok;
    uint32_t       lit_freq[NLIT], dist_freq[NDIST];
    unsigned char  len_code[256];  /* length - 3 -> length symbol - 257 */
    unsigned char  dcode[3], dextra_n[3];
    unsigned       dextra[3];
    uint32_t       adler;
    unsigned char *out;            /* one block's bytes: 6 a token at most, the header */
    uint64_t       bits;           /* pending bits, LSB first */
    int            nbits;
};

static unsigned reverse_bits(unsigned code, int n)
{
    unsigned r = 0;
    int i;
    for (i = 0; i < n; i++, code >>= 1)
        r = (r << 1) | (code & 1);
    return r;
}

/* The distance code of d (1..32768), its extra bit count and value. */
static void dist_code(unsigned d, unsigned char *code, unsigned char *nextra, unsigned *extra)
{
    unsigned v = d - 1, hi = 0, c;
    if (v < 4) {
        *code = (unsigned char)v;
        *nextra = 0;
        *extra = 0;
        return;
    }
    while ((v >> (hi + 1)) != 0)
        hi++;                                  /* hi = floor(log2 v) >= 2 */
    c = 2 * hi + ((v >> (hi - 1)) & 1);
    *code = (unsigned char)c;
    *nextra = (unsigned char)(hi - 1);
    *extra = v & ((1u << (hi - 1)) - 1);
}

typedef struct sym_freq { uint32_t freq; uint16_t sym; } sym_freq;

static int by_freq(const void *a, const void *b)
{
    const sym_freq *x = a, *y = b;
    if (x->freq != y->freq)
        return x->freq < y->freq ? -1 : 1;
    return x->sym < y->sym ? -1 : x->sym > y->sym;
}

void ut__zrows_code_lengths(const uint32_t *freq, int n, int limit, unsigned char *len)
{
    sym_freq s[NLIT];
    uint64_t cur[2 * NLIT], nxt[2 * NLIT];
    unsigned char leaf[15][2 * NLIT];          /* per list: its item is a leaf (or a package) */
    int depth[NLIT], size, m = 0, i, l, take;
    memset(len, 0, (size_t)n);
    for (i = 0; i < n; i++)
        if (freq[i]) {
            s[m].freq = freq[i];
            s[m++].sym = (uint16_t)i;
        }
    for (i = 0; m < 2; i++)                    /* a complete code needs two symbols */
        if (!freq[i] && (m == 0 || s[0].sym != i)) {
            s[m].freq = 0;
            s[m++].sym = (uint16_t)i;
        }
    qsort(s, (size_t)m, sizeof *s, by_freq);
    /* Package-merge: list 0 is the leaves in ascending weight; list l the pairs of list
     * l - 1 merged with the leaves (a leaf first on a tie).  The optimal code within limit
     * bits takes the first 2m - 2 items of the last list; a leaf's length is the number of
     * lists whose taken items hold it, and the taken items of a list are its first ones,
     * twice as many as the packages taken from the next. */
    for (i = 0; i < m; i++) {
        cur[i] = s[i].freq;
        leaf[0][i] = 1;
    }
    size = m;
    for (l = 1; l < limit; l++) {
        int a = 0, b = 0, k = 0, np = size / 2;
        while (a < m || b < np) {
            uint64_t pw = b < np ? cur[2 * b] + cur[2 * b + 1] : 0;
            if (a < m && (b >= np || s[a].freq <= pw)) {
                nxt[k] = s[a++].freq;
                leaf[l][k++] = 1;
            } else {
                nxt[k] = pw;
                leaf[l][k++] = 0;
                b++;
            }
        }
        memcpy(cur, nxt, (size_t)k * sizeof *cur);
        size = k;
    }
    memset(depth, 0, (size_t)m * sizeof *depth);
    for (take = 2 * m - 2, l = limit - 1; l >= 0; l--) {
        int c = 0;
        for (i = 0; i < take; i++)
            c += leaf[l][i];
        for (i = 0; i < c; i++)                /* the lightest c leaves */
            depth[i]++;
        take = 2 * (take - c);
    }
    for (i = 0; i < m; i++)
        len[s[i].sym] = (unsigned char)depth[i];
}

/* Canonical codes (RFC 1951 3.2.2), bit-reversed for the LSB-first writer. */
static void huff_codes(const unsigned char *len, int n, uint16_t *code)
{
    int count[16] = { 0 }, next[16], i, bl, c = 0;
    for (i = 0; i < n; i++)
        count[len[i]]++;
    count[0] = 0;
    for (bl = 1; bl < 16; bl++) {
        c = (c + count[bl - 1]) << 1;
        next[bl] = c;
    }
    for (i = 0; i < n; i++)
        code[i] = len[i] ? (uint16_t)reverse_bits((unsigned)next[len[i]]++, len[i]) : 0;
}

static inline void put(ut__zrows *z, unsigned char **o, uint64_t v, int n)
{
    z->bits |= v << z->nbits;
    z->nbits += n;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    memcpy(*o, &z->bits, 8);                   /* all 8 bytes; the whole ones advance */
#else
    {
        int i;
        for (i = 0; i < 8; i++)
            (*o)[i] = (unsigned char)(z->bits >> (8 * i));
    }
#endif
    *o += z->nbits >> 3;                       /* nbits <= 7 + 48 before the shift */
    z->bits >>= z->nbits & ~7;
    z->nbits &= 7;
}

/* The code lengths of lit then dist, run-length coded (16, 17, 18) into sym/extra. */
static int rle_lengths(const unsigned char *l, int n, unsigned char *sym, unsigned char *extra)
{
    int i = 0, k = 0;
    while (i < n) {
        int v = l[i], run = 1;
        while (i + run < n && l[i + run] == v)
            run++;
        i += run;
        if (v == 0) {
            for (; run >= 11; ) {
                int r = run < 138 ? run : 138;
                sym[k] = 18, extra[k++] = (unsigned char)(r - 11);
                run -= r;
            }
            if (run >= 3) {
                sym[k] = 17, extra[k++] = (unsigned char)(run - 3);
                run = 0;
            }
        } else {
            sym[k] = (unsigned char)v, extra[k++] = 0;
            for (run--; run >= 3; ) {
                int r = run < 6 ? run : 6;
                sym[k] = 16, extra[k++] = (unsigned char)(r - 3);
                run -= r;
            }
        }
        for (; run > 0; run--)
            sym[k] = (unsigned char)v, extra[k++] = 0;
    }
    return k;
}

/* Code the pending tokens as one block and hand its whole bytes to the sink. */
static ut_status flush_block(ut__zrows *z, bool last)
{
    unsigned char lens[NLIT + NDIST], cl_len[NCL], sym[NLIT + NDIST], extra[NLIT + NDIST];
    uint16_t lit_code[NLIT], dist_code_[NDIST], cl_code[NCL];
    uint32_t cl_freq[NCL] = { 0 }, lbits[256], dbits[3];
    unsigned char lbits_n[256], dbits_n[3];
    int nlit = NLIT, ndist = NDIST, ncl = NCL, nrle, i;
    unsigned char *o = z->out;
    size_t t, n;
    z->lit_freq[256] = 1;                      /* end of block */
    ut__zrows_code_lengths(z->lit_freq, NLIT, 15, lens);
    ut__zrows_code_lengths(z->dist_freq, NDIST, 15, lens + NLIT);
    while (nlit > 257 && !lens[nlit - 1])
        nlit--;
    while (ndist > 1 && !lens[NLIT + ndist - 1])
        ndist--;
    memmove(lens + nlit, lens + NLIT, (size_t)ndist);
    nrle = rle_lengths(lens, nlit + ndist, sym, extra);
    for (i = 0; i < nrle; i++)
        cl_freq[sym[i]]++;
    ut__zrows_code_lengths(cl_freq, NCL, 7, cl_len);
    huff_codes(cl_len, NCL, cl_code);
    while (ncl > 4 && !cl_len[cl_order[ncl - 1]])
        ncl--;
    huff_codes(lens, nlit, lit_code);
    huff_codes(lens + nlit, ndist, dist_code_);
    put(z, &o, (last ? 1u : 0u) | 2u << 1, 3);
    put(z, &o, (uint64_t)(nlit - 257) | (uint64_t)(ndist - 1) << 5 | (uint64_t)(ncl - 4) << 10,
        14);
    for (i = 0; i < ncl; i++)
        put(z, &o, cl_len[cl_order[i]], 3);
    for (i = 0; i < nrle; i++) {
        static const unsigned char rle_bits[3] = { 2, 3, 7 };
        put(z, &o, cl_code[sym[i]], cl_len[sym[i]]);
        if (sym[i] >= 16)
            put(z, &o, extra[i], rle_bits[sym[i] - 16]);
    }
    for (i = 0; i < 256; i++) {                /* a length symbol and its extra bits */
        int c = z->len_code[i];
        bool used = 257 + c < nlit;            /* the others have no code in this block */
        lbits[i] = used ? lit_code[257 + c] | (uint32_t)(i + 3 - len_base[c]) << lens[257 + c]
                        : 0;
        lbits_n[i] = used ? (unsigned char)(lens[257 + c] + len_extra[c]) : 0;
    }
    for (i = 0; i < z->ncand; i++) {
        int c = z->dcode[i];
        dbits[i] = dist_code_[c] | (uint32_t)z->dextra[i] << lens[nlit + c];
        dbits_n[i] = (unsigned char)(lens[nlit + c] + z->dextra_n[i]);
    }
    for (t = 0; t < z->ntok; t++) {
        token v = z->tok[t];
        if (v < 256) {
            put(z, &o, lit_code[v], lens[v]);
        } else {
            int k = (v >> 8) - 1, l = v & 255;
            put(z, &o, (uint64_t)lbits[l] | (uint64_t)dbits[k] << lbits_n[l],
                lbits_n[l] + dbits_n[k]);
        }
    }
    put(z, &o, lit_code[256], lens[256]);
    if (last) {
        if (z->nbits)
            put(z, &o, 0, 8 - z->nbits);      /* to a byte boundary */
        for (i = 3; i >= 0; i--)
            *o++ = (unsigned char)(z->adler >> (8 * i));
    }
    n = (size_t)(o - z->out);
    z->ntok = 0;
    memset(z->lit_freq, 0, sizeof z->lit_freq);
    memset(z->dist_freq, 0, sizeof z->dist_freq);
    return n ? z->sink(z->user, z->out, n) : UT_OK;
}

/* f = cur - up, bytewise (the Up filter). */
static void filter_up(unsigned char *restrict f, const unsigned char *restrict cur,
                      const unsigned char *restrict up, size_t n)
{
    size_t i = 0;
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    for (; i + 16 <= n; i += 16)
        _mm_storeu_si128((__m128i *)(f + i),
                         _mm_sub_epi8(_mm_loadu_si128((const __m128i *)(cur + i)),
                                      _mm_loadu_si128((const __m128i *)(up + i))));
#endif
    for (; i < n; i++)
        f[i] = (unsigned char)(cur[i] - up[i]);
}

/* Adler-32 (RFC 1950) of p[0..n) continued from a: zlib's, or under SSE2 16 bytes a step.
 * Over a step from (s1, s2): s1 += sum b_i, s2 += 16 s1 + sum (16 - i) b_i; the steps
 * between reductions (347: 5552 bytes, zlib's NMAX) keep every lane within 32 bits. */
static uint32_t adler(uint32_t a, const unsigned char *p, size_t n)
{
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    const uint32_t mod = 65521;
    uint64_t s1 = a & 0xffff, s2 = a >> 16;
    const __m128i zero = _mm_setzero_si128();
    const __m128i w_lo = _mm_setr_epi16(16, 15, 14, 13, 12, 11, 10, 9);
    const __m128i w_hi = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
    while (n >= 16) {
        size_t steps = n / 16 < 347 ? n / 16 : 347, j;
        __m128i v1 = zero, v1sum = zero, v2 = zero;
        uint32_t l1[4], lsum[4], l2[4];
        for (j = 0; j < steps; j++, p += 16) {
            __m128i b = _mm_loadu_si128((const __m128i *)p);
            v1sum = _mm_add_epi32(v1sum, v1);
            v1 = _mm_add_epi32(v1, _mm_sad_epu8(b, zero));
            v2 = _mm_add_epi32(v2, _mm_madd_epi16(_mm_unpacklo_epi8(b, zero), w_lo));
            v2 = _mm_add_epi32(v2, _mm_madd_epi16(_mm_unpackhi_epi8(b, zero), w_hi));
        }
        _mm_storeu_si128((__m128i *)l1, v1);
        _mm_storeu_si128((__m128i *)lsum, v1sum);
        _mm_storeu_si128((__m128i *)l2, v2);
        s2 += 16 * steps * s1 + 16 * ((uint64_t)lsum[0] + lsum[2]) +
              ((uint64_t)l2[0] + l2[1] + l2[2] + l2[3]);
        s1 += (uint64_t)l1[0] + l1[2];
        s1 %= mod;
        s2 %= mod;
        n -= 16 * steps;
    }
    for (; n > 0; n--) {
        s1 += *p++;
        s2 += s1;
    }
    return (uint32_t)((s2 % mod) << 16 | (s1 % mod));
#else
    return (uint32_t)adler32(a, p, (uInt)n);
#endif
}

/* Longest match of row position p (an offset into z->filt) at the candidates, from
 * MIN_MATCH bytes; lo: the first byte a match may start from; end: the row's end.  Returns
 * the length (0: none) and the candidate in *k. */
static size_t best_match(const ut__zrows *z, const unsigned char *f, size_t p, size_t lo,
                         size_t end, int *k)
{
    size_t best = 0, max = end - p < MAX_MATCH ? end - p : MAX_MATCH;
    uint32_t x, y;
    int c;
    memcpy(&x, f + p, 4);
    for (c = 0; c < z->ncand; c++) {
        size_t d = z->dist[c], l;
        if (p - lo < d)
            continue;
        memcpy(&y, f + p - d, 4);
        if (x != y)
            continue;
        for (l = 4; l + 8 <= max; l += 8) {
            uint64_t a, b;
            memcpy(&a, f + p + l, 8);
            memcpy(&b, f + p - d + l, 8);
            if (a != b)
                break;
        }
        while (l < max && f[p + l] == f[p - d + l])
            l++;
        if (l > best) {
            best = l;
            *k = c;
            if (l == max)
                break;
        }
    }
    return best;
}

/* Tokens of the filtered row at ring slot s. */
static void tokenize_row(ut__zrows *z, int s)
{
    const unsigned char *f = z->filt;
    size_t p = (size_t)s * z->row_n, end = p + z->row_n;
    size_t lo = z->rows > 0 ? p - z->row_n : p;     /* the row above is in the window */
    size_t nt = z->ntok;
    token *tok = z->tok;
    while (p < end) {
        int k = 0;
        size_t l = p + MIN_MATCH <= end ? best_match(z, f, p, lo, end, &k) : 0;
        if (l >= MIN_MATCH) {
            tok[nt++] = (token)(256 * (1 + k) + l - 3);
            z->lit_freq[257 + z->len_code[l - 3]]++;
            z->dist_freq[z->dcode[k]]++;
            p += l;
        } else {
            tok[nt++] = f[p];
            z->lit_freq[f[p]]++;
            p++;
        }
    }
    z->ntok = nt;
}

ut_status ut__zrows_begin(ut_context *ctx, size_t raw_n, size_t raw_cap, int pixel_bytes,
                          ut__zsink sink, void *user, ut__zrows **out)
{
    ut__zrows *z;
    size_t tok_cap;
    int c, l;
    *out = NULL;
    if (raw_n == 0 || raw_n > ((size_t)1 << 30) || raw_cap < raw_n ||
        raw_cap > ((size_t)1 << 31) || pixel_bytes < 1 || pixel_bytes > 8)
        return ut__fail(ctx, UT_ERR_RANGE, "a PNG row of %zu bytes, %d a pixel", raw_n,
                        pixel_bytes);
    z = ut__calloc(ctx, 1, sizeof *z);
    if (!z)
        return ut__nomem(ctx, "the PNG encoder");
    z->ctx = ctx;
    z->sink = sink;
    z->user = user;
    z->raw_n = raw_n;
    z->raw_cap = raw_cap;
    z->row_n = raw_n + 1;
    tok_cap = BLOCK_TOKENS + z->row_n;
    /* products checked (a 32-bit size_t); the filtered rows have 8 bytes of slack for the
     * 8-byte loads, the output 1200 bytes for a block's header (under 600), its end, the
     * trailer and the 8-byte stores, beside 48 bits a token */
    z->raw = ut__alloc_array(ctx, RING_ROWS + 1, raw_cap);
    z->filt = ut__alloc_array(ctx, RING_ROWS + 2, z->row_n + 8);
    z->tok = ut__alloc_array(ctx, tok_cap, sizeof *z->tok);
    z->out = ut__alloc_array(ctx, tok_cap + 200, 6);
    if (!z->raw || !z->filt || !z->tok || !z->out) {
        ut__zrows_free(z);
        return ut__nomem(ctx, "the PNG encoder's rows");
    }
    z->dist[0] = 1;
    z->dist[1] = (unsigned)pixel_bytes;
    z->dist[2] = (unsigned)z->row_n;
    z->ncand = z->row_n <= MAX_DIST ? 3 : 2;
    for (c = 0; c < z->ncand; c++)
        dist_code(z->dist[c], &z->dcode[c], &z->dextra_n[c], &z->dextra[c]);
    for (c = 0, l = 0; l < 256; l++) {
        while (c < 28 && l + 3 >= len_base[c + 1])
            c++;
        z->len_code[l] = (unsigned char)c;
    }
    z->adler = (uint32_t)adler32(0L, Z_NULL, 0);
    z->bits = 0x0178;                          /* CMF 0x78 (deflate, 32 KiB), FLG 0x01 */
    z->nbits = 16;
    *out = z;
    return UT_OK;
}

unsigned char *ut__zrows_row(ut__zrows *z)
{
    return z->raw + (size_t)z->slot * z->raw_cap;
}

ut_status ut__zrows_put(ut__zrows *z)
{
    const unsigned char *cur = z->raw + (size_t)z->slot * z->raw_cap;
    unsigned char *f = z->filt + (size_t)z->slot * z->row_n;
    ut_status st;
    if (z->ntok >= BLOCK_TOKENS) {       /* room for one more row's tokens */
        st = flush_block(z, false);
        if (st != UT_OK)
            return st;
    }
    f[0] = 2;                                  /* Up */
    if (z->rows == 0)
        memcpy(f + 1, cur, z->raw_n);
    else
        filter_up(f + 1, cur, cur - z->raw_cap, z->raw_n);
    z->adler = adler(z->adler, f, z->row_n);
    tokenize_row(z, z->slot);
    z->rows++;
    if (++z->slot == RING_ROWS + 1) {          /* the last row to the front, for "above" */
        memcpy(z->raw, cur, z->raw_n);
        memcpy(z->filt, f, z->row_n);
        z->slot = 1;
    }
    return UT_OK;
}

ut_status ut__zrows_end(ut__zrows *z)
{
    return flush_block(z, true);
}

void ut__zrows_free(ut__zrows *z)
{
    if (!z)
        return;
    ut__free(z->ctx, z->raw);
    ut__free(z->ctx, z->filt);
    ut__free(z->ctx, z->tok);
    ut__free(z->ctx, z->out);
    ut__free(z->ctx, z);
}
#else
typedef int ut__png_deflate_needs_zlib;        /* C99: a translation unit is never empty */
#endif
