/* src/core/hash.h: FNV-1a (64 bits) for the library's hash tables and cache keys, as inline
 * functions.  Tables use it only to choose buckets (what they output follows insertion
 * order), so it is no part of any numeric contract.  Never installed. */
#ifndef UT_SRC_CORE_HASH_H
#define UT_SRC_CORE_HASH_H
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define UT__FNV_BASIS 14695981039346656037ull

/* One word into the hash. */
static inline uint64_t ut__fnv_word(uint64_t h, uint64_t w) { return (h ^ w) * 1099511628211ull; }

/* n bytes into the hash, a byte at a time. */
static inline uint64_t ut__fnv_bytes(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    size_t i;
    for (i = 0; i < n; i++)
        h = ut__fnv_word(h, p[i]);
    return h;
}

/* The high bits folded down, for a table indexed by the low bits. */
static inline uint64_t ut__fnv_fold(uint64_t h) { return h ^ (h >> 29); }

/* The bits of a float or a double as a key, -0 and +0 one point. */
static inline uint32_t ut__float_key(float f)
{
    uint32_t u;
    if (f == 0)
        f = 0;
    memcpy(&u, &f, sizeof u);
    return u;
}

static inline uint64_t ut__double_key(double d)
{
    uint64_t u;
    if (d == 0)
        d = 0;
    memcpy(&u, &d, sizeof u);
    return u;
}
#endif
