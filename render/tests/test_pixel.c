/* The SSE2 span kernels against their plain C references: the same depth
 * and colour buffers and the same counts, on random spans over random buffers. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static uint64_t rng = 0x2545f4914f6cdd1dull;
static uint32_t next(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}
static float frand(float lo, float hi) { return lo + (hi - lo) * (float)(next() % 100001) / 100000.0f; }

int main(void)
{
    enum { N = 700 };
    float za[N], zb[N];
    uint32_t ca[N], cb[N];
    int failures = 0;
    for (int t = 0; t < 20000; t++) {
        for (int i = 0; i < N; i++) {
            za[i] = zb[i] = frand(0, 1);
            ca[i] = cb[i] = next();
        }
        int x0 = (int)(next() % 64), n = (int)(next() % (N - 64));
        float z = frand(0, 1), dz = frand(-0.002f, 0.002f);
        int wa, wb;
        if (t & 1) {
            uint32_t col = next();
            wa = wss_rd_span_flat_ref(za, ca, x0, n, z, dz, col);
            wb = wss_rd_span_flat(zb, cb, x0, n, z, dz, col);
        } else {
            /* colours that leave 0..255 a little, as snapping can make them */
            float c[3] = { frand(-2, 257), frand(-2, 257), frand(-2, 257) };
            float dc[3] = { frand(-0.5f, 0.5f), frand(-0.5f, 0.5f), frand(-0.5f, 0.5f) };
            wa = wss_rd_span_smooth_ref(za, ca, x0, n, z, dz, c, dc);
            wb = wss_rd_span_smooth(zb, cb, x0, n, z, dz, c, dc);
        }
        if (wa != wb || memcmp(za, zb, sizeof za) || memcmp(ca, cb, sizeof ca)) {
            fprintf(stderr, "span %d (%s, x0 %d, n %d): fast kernel differs (written %d, %d)\n",
                    t, t & 1 ? "flat" : "smooth", x0, n, wa, wb);
            if (++failures > 5)
                break;
        }
    }
    return failures ? 1 : 0;
}
