/* libFuzzer target of the stream decoder: any bytes are read as a stream of
 * either version, whole and with a region mask; what decodes is synthesised
 * when it is small. The decoder must never crash, read out of bounds or
 * allocate without bound (conformance/SPEC.md, sections 8.4 and 10.9). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "wss_codec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[256];
    WssCoded c;
    WssReadStatus st;
    if (!wss_stream_read_ex(data, size, NULL, &c, &st, err, sizeof err)) {
        WssSemiRegular *sr = NULL;
        if (c.levels <= 3 && c.nbf <= 4096 && !wss_reconstruct(&c, c.levels, 1, &sr, err, sizeof err))
            wss_sr_free(sr);
        wss_coded_free(&c);
    }
    /* Odd regions only, no margin, the reference decoder, fewer layers. */
    static const uint8_t mask[8] = {0, 1, 0, 1, 0, 1, 0, 1};
    WssReadOptions ro;
    wss_read_default_options(&ro);
    ro.region_mask = mask;
    ro.region_count = 8;
    ro.margin = 0;
    ro.reference = 1;
    ro.max_layer = 6;
    if (!wss_stream_read_ex(data, size, &ro, &c, &st, err, sizeof err)) {
        if (c.face_region) {
            uint8_t *exact = malloc((size_t)c.nbf);
            if (exact)
                wss_region_exact_faces(&c, c.region_decoded, exact);
            free(exact);
        }
        wss_coded_free(&c);
    }
    return 0;
}
