/* Agreement of two RGBA images of one view: the intersection over union of
 * their covered pixels (any non-black pixel: the background is black and
 * every lit surface has ambient light) and the PSNR of the colours over the
 * pixels either covers. Shared by the tests against Mesa and between the
 * two pipelines. */
#ifndef WSS_TEST_AGREEMENT_H
#define WSS_TEST_AGREEMENT_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

typedef struct Agreement {
    double iou, psnr;
    long covered;
} Agreement;

static inline Agreement compare(const uint32_t *a, const uint32_t *b, size_t n)
{
    long both = 0, any = 0;
    double se = 0;
    for (size_t i = 0; i < n; i++) {
        int ca = (a[i] & 0xffffff) != 0, cb = (b[i] & 0xffffff) != 0;
        both += ca && cb;
        any += ca || cb;
        if (ca || cb)
            for (int s = 0; s < 24; s += 8) {
                double d = (double)(a[i] >> s & 0xff) - (double)(b[i] >> s & 0xff);
                se += d * d;
            }
    }
    Agreement g = { any ? (double)both / any : 1.0, INFINITY, any };
    if (se > 0)
        g.psnr = 10 * log10(255.0 * 255.0 / (se / (3.0 * (double)any)));
    return g;
}

#endif
