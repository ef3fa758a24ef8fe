/* src/volume/mc_fe_signs.c: flying edges' pass 1 (mc_flying.c's comment): per voxel row the
 * signs v > iso of its voxels, compared in the voxel's own type (16 at a time with SSE2, a
 * plain C twin), its crossed x edges and its trim. */
#include "mc_fe.h"

/* One sign row: v > iso is v > th_f for a float v (th_f the largest float not above iso),
 * v > th_i for an integer v (th_i = floor(iso)), compared in the voxel's own type; where th_i
 * lies outside the type's range every voxel is above or none is. */
static bool signs_all(int64_t th, int64_t lo, int64_t hi, unsigned char *s, int n)
{
    if (th >= lo && th < hi)
        return false;
    memset(s, th < lo, (size_t)n);
    return true;
}

#if defined(__SSE2__) && !defined(UT_NO_SIMD)
/* 16 signs from 16 masks of -1 (above) or 0: to 0 or 1. */
#define FE_PUT(m) _mm_storeu_si128((__m128i *)(s + i), _mm_and_si128((m), one))
/* 4 x 4 lanes of 32 bits from a[0..3] packed into 16 bytes (signed saturation keeps -1). */
static inline __m128i pack4(const __m128i a[4])
{
    return _mm_packs_epi16(_mm_packs_epi32(a[0], a[1]), _mm_packs_epi32(a[2], a[3]));
}

/* The SSE2 body of signs_row for types with an SSE2 comparison: voxels [0, *at) by 16. */
static void signs_sse(const fe_job *jb, const void *p, int n, unsigned char *s, int *at)
{
    const __m128i one = _mm_set1_epi8(1);
    __m128i a[4];
    int i = 0, q;
    switch (jb->v->type) {
    case UT_VOXEL_U8: case UT_VOXEL_I8: {    /* u8: both sides' top bit flipped */
        __m128i f = _mm_set1_epi8(jb->v->type == UT_VOXEL_U8 ? (char)0x80 : 0);
        __m128i t = _mm_xor_si128(_mm_set1_epi8((char)jb->th_i), f);
        for (; i + 16 <= n; i += 16)
            FE_PUT(_mm_cmpgt_epi8(_mm_xor_si128(_mm_loadu_si128((const __m128i *)
                                                                 ((const uint8_t *)p + i)), f), t));
        break;
    }
    case UT_VOXEL_U16: case UT_VOXEL_I16: {
        __m128i f = _mm_set1_epi16(jb->v->type == UT_VOXEL_U16 ? (short)0x8000 : 0);
        __m128i t = _mm_xor_si128(_mm_set1_epi16((short)jb->th_i), f);
        const uint16_t *h = p;
        for (; i + 16 <= n; i += 16)
            FE_PUT(_mm_packs_epi16(
                _mm_cmpgt_epi16(_mm_xor_si128(_mm_loadu_si128((const __m128i *)(h + i)), f), t),
                _mm_cmpgt_epi16(_mm_xor_si128(_mm_loadu_si128((const __m128i *)(h + i + 8)), f),
                                t)));
        break;
    }
    case UT_VOXEL_U32: case UT_VOXEL_I32: {
        __m128i f = _mm_set1_epi32(jb->v->type == UT_VOXEL_U32 ? INT32_MIN : 0);
        __m128i t = _mm_xor_si128(_mm_set1_epi32((int)(uint32_t)jb->th_i), f);
        const uint32_t *w = p;
        for (; i + 16 <= n; i += 16) {
            for (q = 0; q < 4; q++)
                a[q] = _mm_cmpgt_epi32(_mm_xor_si128(_mm_loadu_si128((const __m128i *)
                                                                     (w + i + 4 * q)), f), t);
            FE_PUT(pack4(a));
        }
        break;
    }
    case UT_VOXEL_F32: {
        __m128 t = _mm_set1_ps(jb->th_f);
        const float *x = p;
        for (; i + 16 <= n; i += 16) {
            for (q = 0; q < 4; q++)
                a[q] = _mm_castps_si128(_mm_cmpgt_ps(_mm_loadu_ps(x + i + 4 * q), t));
            FE_PUT(pack4(a));
        }
        break;
    }
    default: break;
    }
    *at = i;
}
#undef FE_PUT
#endif

/* The rest of a sign row from voxel i, one by one, against t of type T. */
#define FE_SIGNS(T, t)                                                                    \
    do {                                                                                  \
        for (; i < n; i++)                                                                \
            s[i] = (unsigned char)(((const T *)p)[i] > (T)(t));                           \
    } while (0)

/* The signs of voxel row base (n voxels) into s. */
static void signs_row(const fe_job *jb, size_t base, int n, unsigned char *s)
{
    const ut__volume *v = jb->v;
    const void *p = (const char *)v->data + base * ut__voxel_size(v->type);
    int64_t th = jb->th_i;
    int i = 0;
    switch (v->type) {
    case UT_VOXEL_U8: if (signs_all(th, 0, UINT8_MAX, s, n)) return; break;
    case UT_VOXEL_I8: if (signs_all(th, INT8_MIN, INT8_MAX, s, n)) return; break;
    case UT_VOXEL_U16: if (signs_all(th, 0, UINT16_MAX, s, n)) return; break;
    case UT_VOXEL_I16: if (signs_all(th, INT16_MIN, INT16_MAX, s, n)) return; break;
    case UT_VOXEL_U32: if (signs_all(th, 0, UINT32_MAX, s, n)) return; break;
    case UT_VOXEL_I32: if (signs_all(th, INT32_MIN, INT32_MAX, s, n)) return; break;
    default: break;
    }
#if defined(__SSE2__) && !defined(UT_NO_SIMD)
    signs_sse(jb, p, n, s, &i);
#endif
    switch (v->type) {
    case UT_VOXEL_U8: FE_SIGNS(uint8_t, th); break;
    case UT_VOXEL_I8: FE_SIGNS(int8_t, th); break;
    case UT_VOXEL_U16: FE_SIGNS(uint16_t, th); break;
    case UT_VOXEL_I16: FE_SIGNS(int16_t, th); break;
    case UT_VOXEL_U32: FE_SIGNS(uint32_t, th); break;
    case UT_VOXEL_I32: FE_SIGNS(int32_t, th); break;
    case UT_VOXEL_F32: FE_SIGNS(float, jb->th_f); break;
    case UT_VOXEL_F64: FE_SIGNS(double, jb->iso); break;
    case UT_VOXEL_DEFAULT:
        for (; i < n; i++)
            s[i] = (unsigned char)(ut__voxel(v, base + (size_t)i) - jb->iso > 0);
        break;
    }
}
#undef FE_SIGNS

/* Pass 1 on layer k.  v - iso > 0 (in double, as the cells' values) is v > iso: the
 * difference of two doubles is never 0 unless they are equal (signs_row compares so). */
void ut__fe_pass_signs(void *user, size_t k, int worker)
{
    const fe_job *jb = user;
    int j, n = jb->nx;
    (void)worker;
    for (j = 0; j < jb->ny; j++) {
        size_t r = (size_t)j + (size_t)jb->ny * k, base = r * (size_t)n;
        unsigned char *s = jb->sign + base;
        fe_row *w = &jb->row[r];
        uint32_t c = 0;
        signs_row(jb, base, n, s);
        c = count_differ(s, s + 1, n - 1);
        w->cx = c;
        w->lo = n;
        w->hi = -1;
        if (c) {
            for (w->lo = 0; s[w->lo] == s[w->lo + 1]; w->lo++)
                ;
            for (w->hi = n - 1; s[w->hi] == s[w->hi - 1]; w->hi--)
                ;
        }
    }
}
