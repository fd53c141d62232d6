/* libFuzzer target of the stream decoder: any bytes are read as a stream of
 * either version, whole and with a region mask; what decodes is synthesised
 * when it is small. The decoder must never crash, read out of bounds or
 * allocate without bound (conformance/SPEC.md, sections 8.4 and 10.9). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"
#include "wss_codec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int varint(const uint8_t *p, size_t n, size_t *pos, uint32_t *v)
{
    *v = 0;
    for (int i = 0; i < 5 && *pos < n; i++) {
        const uint8_t b = p[(*pos)++];
        *v |= (uint32_t)(b & 0x7F) << (7 * i);
        if (!(b & 0x80))
            return 1;
    }
    return 0;
}

/* Mutated bytes rarely keep their checksums; this recomputes the header's,
 * the base chunk's, each table's and each packet's (as far as the layout can
 * be followed), so the fuzzer reaches the parsing and the coefficient
 * decoding behind them. */
static void reseal(uint8_t *b, size_t n)
{
    if (n < 76 || b[4] != 1)
        return;
    put32(b + 64, wss_crc32(0, b, 64));
    const size_t blen = get32(b + 68);
    if (blen > n - 76)
        return;
    uint8_t *tmp = malloc(4 + blen);
    if (!tmp)
        return;
    memcpy(tmp, b + 68, 4);
    memcpy(tmp + 4, b + 76, blen);
    put32(b + 72, wss_crc32(0, tmp, 4 + blen));
    free(tmp);
    const uint32_t levels = b[7], nreg = get32(b + 60);
    const uint32_t nl = levels ? b[53] + 1u + (levels - 1) * b[54] + b[55] : 0;
    const uint64_t np = (uint64_t)(b[52] ? nl : levels) * nreg;
    const uint32_t ns = b[52] ? levels : nl;
    size_t off = 76 + blen;
    for (uint32_t s = 0; s < ns && np && np < 100000; s++) {
        size_t pos = off;
        uint32_t tlen;
        if (!varint(b, n, &pos, &tlen) || tlen > n - pos || n - pos - tlen < 4)
            return;
        const size_t tend = pos + tlen;
        uint64_t i = 0;
        size_t lens[4096], nl2 = 0;
        while (i < np && nl2 < 4096) {
            uint32_t z, l;
            if (!varint(b, tend, &pos, &z))
                break;
            i += z;
            if (i >= np || !varint(b, tend, &pos, &l))
                break;
            lens[nl2++] = (size_t)l + 1;
            i++;
        }
        size_t data = tend + 4;
        for (size_t k = 0; k < nl2 && pos + 2 <= tend; k++) {
            if (lens[k] > n - data)
                break;
            const uint32_t c = wss_crc32(0, b + data, lens[k]);
            b[pos] = (uint8_t)c, b[pos + 1] = (uint8_t)(c >> 8);
            pos += 2;
            data += lens[k];
        }
        put32(b + tend, wss_crc32(0, b + off, tend - off));
        off = data;
    }
}

static void decode(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    decode(data, size);
    uint8_t *copy = malloc(size ? size : 1);
    if (copy) {
        memcpy(copy, data, size);
        reseal(copy, size);
        decode(copy, size);
        free(copy);
    }
    return 0;
}

static void decode(const uint8_t *data, size_t size)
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
}
