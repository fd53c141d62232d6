/* The binary serialisation of a decoded level that conformance checksums are
 * taken over (conformance/SPEC.md, "Checksum"): independent of any text
 * format, so the md5 pins the decoder's integers themselves. */
#include <md5.h>
#include <stdio.h>
#include <stdlib.h>

#include "sr_internal.h"

static void put_u32(MD5_CTX *ctx, uint32_t x)
{
    const uint8_t b[4] = {(uint8_t)x, (uint8_t)(x >> 8), (uint8_t)(x >> 16), (uint8_t)(x >> 24)};
    MD5Update(ctx, b, 4);
}

int wss_sr_md5(const WssSemiRegular *sr, int j, uint8_t digest[16], char hex[33])
{
    if (!sr || !digest || j < 0 || j > sr->levels || !sr->pos[j] || sr->nf[j] > INT32_MAX)
        return WSS_ERR_INVAL;
    int32_t *tri = malloc(3 * (size_t)sr->nf[j] * sizeof(int32_t));
    if (!tri)
        return WSS_ERR_NOMEM;
    wss_sr_triangles(sr, j, tri);
    MD5_CTX ctx;
    MD5Init(&ctx);
    MD5Update(&ctx, (const uint8_t *)"WSSM", 4);
    put_u32(&ctx, (uint32_t)sr->nv[j]);
    put_u32(&ctx, (uint32_t)sr->nf[j]);
    for (int64_t i = 0; i < 3 * (int64_t)sr->nv[j]; i++)
        put_u32(&ctx, (uint32_t)sr->pos[j][i]);
    for (int64_t i = 0; i < 3 * sr->nf[j]; i++)
        put_u32(&ctx, (uint32_t)tri[i]);
    free(tri);
    MD5Final(digest, &ctx);
    if (hex)
        for (int i = 0; i < 16; i++)
            snprintf(hex + 2 * i, 3, "%02x", digest[i]);
    return 0;
}
