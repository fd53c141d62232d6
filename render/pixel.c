/* Desktop per-pixel stage (P * TRP in Equation 1 of Tack et al. 2004): depth
 * test (GL_LESS), shading and write along one span. Each kernel has a plain C
 * reference and an SSE2 version that computes the very same values (the same
 * float operations in the same order), compared by render/tests/test_pixel.c. */
#include "internal.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

static inline uint32_t pack_ref(float r, float g, float b)
{
    float c[3] = { r + 0.5f, g + 0.5f, b + 0.5f };
    uint32_t v = 0xff000000u;
    for (int i = 0; i < 3; i++) {
        float x = c[i] > 0.0f ? c[i] : 0.0f;
        x = x < 255.0f ? x : 255.0f;
        v |= (uint32_t)(int)x << (8 * i);
    }
    return v;
}

int wss_rd_span_flat_ref(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                         uint32_t rgba)
{
    int written = 0;
    for (int i = 0; i < n; i++) {
        float zi = z + dz * (float)i;
        if (zi < zrow[x0 + i]) {
            zrow[x0 + i] = zi;
            crow[x0 + i] = rgba;
            written++;
        }
    }
    return written;
}

int wss_rd_span_smooth_ref(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                           const float c[3], const float dc[3])
{
    int written = 0;
    for (int i = 0; i < n; i++) {
        float fi = (float)i;
        float zi = z + dz * fi;
        if (zi < zrow[x0 + i]) {
            zrow[x0 + i] = zi;
            crow[x0 + i] = pack_ref(c[0] + dc[0] * fi, c[1] + dc[1] * fi, c[2] + dc[2] * fi);
            written++;
        }
    }
    return written;
}

#if defined(__SSE2__)

static inline __m128 select_ps(__m128 m, __m128 a, __m128 b)
{
    return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));
}

static inline int popcount4(int mask)
{
    return (mask & 1) + (mask >> 1 & 1) + (mask >> 2 & 1) + (mask >> 3 & 1);
}

int wss_rd_span_flat(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                     uint32_t rgba)
{
    int written = 0, i = 0;
    const __m128 vz = _mm_set1_ps(z), vdz = _mm_set1_ps(dz), lane = _mm_setr_ps(0, 1, 2, 3);
    const __m128 col = _mm_castsi128_ps(_mm_set1_epi32((int)rgba));
    float *zp = zrow + x0;
    uint32_t *cp = crow + x0;
    for (; i + 4 <= n; i += 4) {
        __m128 fi = _mm_add_ps(_mm_set1_ps((float)i), lane);
        __m128 zi = _mm_add_ps(vz, _mm_mul_ps(vdz, fi));
        __m128 zb = _mm_loadu_ps(zp + i);
        __m128 m = _mm_cmplt_ps(zi, zb);
        int mask = _mm_movemask_ps(m);
        if (!mask)
            continue;
        _mm_storeu_ps(zp + i, select_ps(m, zi, zb));
        __m128 cb = _mm_loadu_ps((const float *)(cp + i));
        _mm_storeu_ps((float *)(cp + i), select_ps(m, col, cb));
        written += popcount4(mask);
    }
    for (; i < n; i++) {
        float zi = z + dz * (float)i;
        if (zi < zp[i]) {
            zp[i] = zi;
            cp[i] = rgba;
            written++;
        }
    }
    return written;
}

int wss_rd_span_smooth(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                       const float c[3], const float dc[3])
{
    int written = 0, i = 0;
    const __m128 vz = _mm_set1_ps(z), vdz = _mm_set1_ps(dz), lane = _mm_setr_ps(0, 1, 2, 3);
    const __m128 cr = _mm_set1_ps(c[0]), cg = _mm_set1_ps(c[1]), cb = _mm_set1_ps(c[2]);
    const __m128 dr = _mm_set1_ps(dc[0]), dg = _mm_set1_ps(dc[1]), db = _mm_set1_ps(dc[2]);
    const __m128 halfv = _mm_set1_ps(0.5f), zero = _mm_setzero_ps(), top = _mm_set1_ps(255.0f);
    const __m128i alpha = _mm_set1_epi32((int)0xff000000u);
    float *zp = zrow + x0;
    uint32_t *cp = crow + x0;
    for (; i + 4 <= n; i += 4) {
        __m128 fi = _mm_add_ps(_mm_set1_ps((float)i), lane);
        __m128 zi = _mm_add_ps(vz, _mm_mul_ps(vdz, fi));
        __m128 zb = _mm_loadu_ps(zp + i);
        __m128 m = _mm_cmplt_ps(zi, zb);
        int mask = _mm_movemask_ps(m);
        if (!mask)
            continue;
        _mm_storeu_ps(zp + i, select_ps(m, zi, zb));
        /* the reference's clamps: x > 0 ? x : 0, then x < 255 ? x : 255 */
        __m128 r = _mm_add_ps(_mm_add_ps(cr, _mm_mul_ps(dr, fi)), halfv);
        __m128 g = _mm_add_ps(_mm_add_ps(cg, _mm_mul_ps(dg, fi)), halfv);
        __m128 b = _mm_add_ps(_mm_add_ps(cb, _mm_mul_ps(db, fi)), halfv);
        r = _mm_min_ps(_mm_max_ps(r, zero), top);
        g = _mm_min_ps(_mm_max_ps(g, zero), top);
        b = _mm_min_ps(_mm_max_ps(b, zero), top);
        __m128i px = _mm_or_si128(_mm_cvttps_epi32(r), _mm_slli_epi32(_mm_cvttps_epi32(g), 8));
        px = _mm_or_si128(px, _mm_slli_epi32(_mm_cvttps_epi32(b), 16));
        px = _mm_or_si128(px, alpha);
        __m128 old = _mm_loadu_ps((const float *)(cp + i));
        _mm_storeu_ps((float *)(cp + i), select_ps(m, _mm_castsi128_ps(px), old));
        written += popcount4(mask);
    }
    for (; i < n; i++) {
        float fi = (float)i;
        float zi = z + dz * fi;
        if (zi < zp[i]) {
            zp[i] = zi;
            cp[i] = pack_ref(c[0] + dc[0] * fi, c[1] + dc[1] * fi, c[2] + dc[2] * fi);
            written++;
        }
    }
    return written;
}

#else

int wss_rd_span_flat(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                     uint32_t rgba)
{
    return wss_rd_span_flat_ref(zrow, crow, x0, n, z, dz, rgba);
}

int wss_rd_span_smooth(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                       const float c[3], const float dc[3])
{
    return wss_rd_span_smooth_ref(zrow, crow, x0, n, z, dz, c, dc);
}

#endif
