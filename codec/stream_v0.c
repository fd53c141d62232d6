/* The version-0 stream (conformance/SPEC.md, section 8): a checked header,
 * the Draco-coded base mesh, then one chunk per level holding that level's
 * quantised wavelet coefficients under the adaptive binary range coder. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "entropy.h"
#include "sr_internal.h"
#include "stream_internal.h"

#define VERSION 0
#define HEADER_BYTES 56
#define CHUNK_HEADER 8
/* Counts a stream may announce (a base mesh far larger than any the encoder
 * makes, a detail step of at most 2^24 guard units). */
#define MAX_BASE_COUNT (INT32_C(1) << 26)
#define MAX_QUANT_STEP (INT32_C(1) << 24)
/* The coder spends at least -log2(1 - 2^-16) > 2^-16 bits on a decision, so
 * one byte cannot hold 2^19 decisions: a chunk announcing more coefficients
 * than this bound allows is damaged (and is refused before its coefficients
 * are allocated). Every coefficient costs at least one decision. */
#define MAX_COEFF_PER_BYTE (INT64_C(1) << 19)

/* CRC-32 of ISO 3309 / ITU-T V.42 (the one of zlib and PNG: reflected
 * polynomial 0xEDB88320, initial and final value 0xFFFFFFFF), table driven;
 * the table is crc_table[i] = i run through 8 shifts of the polynomial. */
static const uint32_t crc_table[256] = {
    0x00000000u, 0x77073096u, 0xEE0E612Cu, 0x990951BAu, 0x076DC419u, 0x706AF48Fu,
    0xE963A535u, 0x9E6495A3u, 0x0EDB8832u, 0x79DCB8A4u, 0xE0D5E91Eu, 0x97D2D988u,
    0x09B64C2Bu, 0x7EB17CBDu, 0xE7B82D07u, 0x90BF1D91u, 0x1DB71064u, 0x6AB020F2u,
    0xF3B97148u, 0x84BE41DEu, 0x1ADAD47Du, 0x6DDDE4EBu, 0xF4D4B551u, 0x83D385C7u,
    0x136C9856u, 0x646BA8C0u, 0xFD62F97Au, 0x8A65C9ECu, 0x14015C4Fu, 0x63066CD9u,
    0xFA0F3D63u, 0x8D080DF5u, 0x3B6E20C8u, 0x4C69105Eu, 0xD56041E4u, 0xA2677172u,
    0x3C03E4D1u, 0x4B04D447u, 0xD20D85FDu, 0xA50AB56Bu, 0x35B5A8FAu, 0x42B2986Cu,
    0xDBBBC9D6u, 0xACBCF940u, 0x32D86CE3u, 0x45DF5C75u, 0xDCD60DCFu, 0xABD13D59u,
    0x26D930ACu, 0x51DE003Au, 0xC8D75180u, 0xBFD06116u, 0x21B4F4B5u, 0x56B3C423u,
    0xCFBA9599u, 0xB8BDA50Fu, 0x2802B89Eu, 0x5F058808u, 0xC60CD9B2u, 0xB10BE924u,
    0x2F6F7C87u, 0x58684C11u, 0xC1611DABu, 0xB6662D3Du, 0x76DC4190u, 0x01DB7106u,
    0x98D220BCu, 0xEFD5102Au, 0x71B18589u, 0x06B6B51Fu, 0x9FBFE4A5u, 0xE8B8D433u,
    0x7807C9A2u, 0x0F00F934u, 0x9609A88Eu, 0xE10E9818u, 0x7F6A0DBBu, 0x086D3D2Du,
    0x91646C97u, 0xE6635C01u, 0x6B6B51F4u, 0x1C6C6162u, 0x856530D8u, 0xF262004Eu,
    0x6C0695EDu, 0x1B01A57Bu, 0x8208F4C1u, 0xF50FC457u, 0x65B0D9C6u, 0x12B7E950u,
    0x8BBEB8EAu, 0xFCB9887Cu, 0x62DD1DDFu, 0x15DA2D49u, 0x8CD37CF3u, 0xFBD44C65u,
    0x4DB26158u, 0x3AB551CEu, 0xA3BC0074u, 0xD4BB30E2u, 0x4ADFA541u, 0x3DD895D7u,
    0xA4D1C46Du, 0xD3D6F4FBu, 0x4369E96Au, 0x346ED9FCu, 0xAD678846u, 0xDA60B8D0u,
    0x44042D73u, 0x33031DE5u, 0xAA0A4C5Fu, 0xDD0D7CC9u, 0x5005713Cu, 0x270241AAu,
    0xBE0B1010u, 0xC90C2086u, 0x5768B525u, 0x206F85B3u, 0xB966D409u, 0xCE61E49Fu,
    0x5EDEF90Eu, 0x29D9C998u, 0xB0D09822u, 0xC7D7A8B4u, 0x59B33D17u, 0x2EB40D81u,
    0xB7BD5C3Bu, 0xC0BA6CADu, 0xEDB88320u, 0x9ABFB3B6u, 0x03B6E20Cu, 0x74B1D29Au,
    0xEAD54739u, 0x9DD277AFu, 0x04DB2615u, 0x73DC1683u, 0xE3630B12u, 0x94643B84u,
    0x0D6D6A3Eu, 0x7A6A5AA8u, 0xE40ECF0Bu, 0x9309FF9Du, 0x0A00AE27u, 0x7D079EB1u,
    0xF00F9344u, 0x8708A3D2u, 0x1E01F268u, 0x6906C2FEu, 0xF762575Du, 0x806567CBu,
    0x196C3671u, 0x6E6B06E7u, 0xFED41B76u, 0x89D32BE0u, 0x10DA7A5Au, 0x67DD4ACCu,
    0xF9B9DF6Fu, 0x8EBEEFF9u, 0x17B7BE43u, 0x60B08ED5u, 0xD6D6A3E8u, 0xA1D1937Eu,
    0x38D8C2C4u, 0x4FDFF252u, 0xD1BB67F1u, 0xA6BC5767u, 0x3FB506DDu, 0x48B2364Bu,
    0xD80D2BDAu, 0xAF0A1B4Cu, 0x36034AF6u, 0x41047A60u, 0xDF60EFC3u, 0xA867DF55u,
    0x316E8EEFu, 0x4669BE79u, 0xCB61B38Cu, 0xBC66831Au, 0x256FD2A0u, 0x5268E236u,
    0xCC0C7795u, 0xBB0B4703u, 0x220216B9u, 0x5505262Fu, 0xC5BA3BBEu, 0xB2BD0B28u,
    0x2BB45A92u, 0x5CB36A04u, 0xC2D7FFA7u, 0xB5D0CF31u, 0x2CD99E8Bu, 0x5BDEAE1Du,
    0x9B64C2B0u, 0xEC63F226u, 0x756AA39Cu, 0x026D930Au, 0x9C0906A9u, 0xEB0E363Fu,
    0x72076785u, 0x05005713u, 0x95BF4A82u, 0xE2B87A14u, 0x7BB12BAEu, 0x0CB61B38u,
    0x92D28E9Bu, 0xE5D5BE0Du, 0x7CDCEFB7u, 0x0BDBDF21u, 0x86D3D2D4u, 0xF1D4E242u,
    0x68DDB3F8u, 0x1FDA836Eu, 0x81BE16CDu, 0xF6B9265Bu, 0x6FB077E1u, 0x18B74777u,
    0x88085AE6u, 0xFF0F6A70u, 0x66063BCAu, 0x11010B5Cu, 0x8F659EFFu, 0xF862AE69u,
    0x616BFFD3u, 0x166CCF45u, 0xA00AE278u, 0xD70DD2EEu, 0x4E048354u, 0x3903B3C2u,
    0xA7672661u, 0xD06016F7u, 0x4969474Du, 0x3E6E77DBu, 0xAED16A4Au, 0xD9D65ADCu,
    0x40DF0B66u, 0x37D83BF0u, 0xA9BCAE53u, 0xDEBB9EC5u, 0x47B2CF7Fu, 0x30B5FFE9u,
    0xBDBDF21Cu, 0xCABAC28Au, 0x53B39330u, 0x24B4A3A6u, 0xBAD03605u, 0xCDD70693u,
    0x54DE5729u, 0x23D967BFu, 0xB3667A2Eu, 0xC4614AB8u, 0x5D681B02u, 0x2A6F2B94u,
    0xB40BBE37u, 0xC30C8EA1u, 0x5A05DF1Bu, 0x2D02EF8Du,
};

uint32_t wss_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    crc = ~crc;
    for (size_t i = 0; i < n; i++)
        crc = crc_table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

/* A chunk's checksum covers its length field and its payload. */
static uint32_t chunk_crc(const uint8_t *len_field, const uint8_t *payload, size_t n)
{
    return wss_crc32(wss_crc32(0, len_field, 4), payload, n);
}

/* -------------------------------------------------------- level sizes */

/* Vertices and triangles of levels 0..levels over a base (section 2:
 * V(b) = V(b-1) + E(b-1)), without building the finer levels. Fails when the
 * base topology is not one the synthesis accepts or a level is too large. */
static int level_sizes(const int32_t *tri, int32_t nbf, int32_t nbv, int levels, int32_t *nv,
                       int64_t *nf, char *err, size_t errlen)
{
    WssSemiRegular *sr = NULL;
    int rc = wss_sr_create(tri, nbf, nbv, 0, &sr, err, errlen);
    if (rc)
        return rc;
    const int64_t nbe = sr->nbe;
    wss_sr_free(sr);
    nv[0] = nbv;
    nf[0] = nbf;
    for (int j = 0; j < levels; j++) {
        const int64_t n = (int64_t)1 << j;
        const int64_t v = nv[j] + nbe * n + (int64_t)nbf * ((n - 1) * 3 * n / 2);
        if (v > INT32_MAX || (int64_t)nbf * wss_grid_points(2 * n) > INT32_MAX)
            return fail(err, errlen, WSS_ERR_LIMIT,
                        "level %d would have %lld vertices, more than supported", j + 1,
                        (long long)v);
        nv[j + 1] = (int32_t)v;
        nf[j + 1] = 4 * nf[j];
    }
    return 0;
}

/* ---------------------------------------------------- coefficient coding */

/* Context sets by (odd vertex, tangent component); the zero flag's context
 * by how large the same component of the previous vertex was (0, 1, more)
 * and, for tangent components, whether this vertex's normal one is zero. */
typedef struct LevelModels {
    WssEcIntModel m[2][2];
    int prev[3];
} LevelModels;

static void models_init(LevelModels *lm)
{
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            wss_ec_int_model_init(&lm->m[a][b]);
    lm->prev[0] = lm->prev[1] = lm->prev[2] = 0;
}

static int mag_class(int32_t v)
{
    return v == 0 ? 0 : (v == 1 || v == -1) ? 1 : 2;
}

static int zero_ctx(const LevelModels *lm, int k, int32_t normal)
{
    return lm->prev[k] + (k > 0 && normal != 0 ? 3 : 0);
}

static int encode_level(const int32_t *coeff, int32_t nv, int32_t nv_even, uint8_t **bytes,
                        size_t *len)
{
    LevelModels *lm = malloc(sizeof *lm);
    if (!lm)
        return WSS_ERR_NOMEM;
    models_init(lm);
    WssEcEnc e;
    wss_ec_enc_init(&e);
    for (int64_t v = 0; v < nv; v++) {
        const int32_t *c = coeff + 3 * v;
        const int odd = v >= nv_even;
        for (int k = 0; k < 3; k++) {
            wss_ec_encode_int(&e, &lm->m[odd][k > 0], zero_ctx(lm, k, k ? c[0] : 0), c[k]);
            lm->prev[k] = mag_class(c[k]);
        }
    }
    free(lm);
    return wss_ec_enc_finish(&e, bytes, len);
}

/* Decodes nv vertices' coefficients; 0 when the chunk's bytes were exactly
 * what the decisions needed and every value is within the limits. */
static int decode_level(const uint8_t *p, size_t n, int32_t nv, int32_t nv_even, int32_t quant_step,
                        int32_t *coeff, const char **why)
{
    LevelModels *lm = malloc(sizeof *lm);
    if (!lm)
        return WSS_ERR_NOMEM;
    models_init(lm);
    WssEcDec d;
    wss_ec_dec_init(&d, p, n);
    const int64_t limit = INT32_MAX / quant_step;
    *why = NULL;
    for (int64_t v = 0; v < nv && !*why; v++) {
        int32_t *c = coeff + 3 * v;
        const int odd = v >= nv_even;
        for (int k = 0; k < 3; k++) {
            c[k] = wss_ec_decode_int(&d, &lm->m[odd][k > 0], zero_ctx(lm, k, k ? c[0] : 0));
            lm->prev[k] = mag_class(c[k]);
            if (c[k] > limit || c[k] < -limit)
                *why = "a coefficient exceeds the limit";
        }
        if (wss_ec_dec_consumed(&d) > n)
            *why = "the coded coefficients run past the end of the chunk";
    }
    free(lm);
    if (!*why && d.error)
        *why = "the coded coefficients spell an impossible value";
    if (!*why && wss_ec_dec_consumed(&d) != n)
        *why = "the coded coefficients end before the chunk does";
    return *why ? WSS_ERR_CORRUPT : 0;
}

/* -------------------------------------------------------------- writer */

static int check_coded(const WssCoded *c, char *err, size_t errlen)
{
    const WssLattice *l = &c->lattice;
    if (l->bits < 8 || l->bits > 22 || !isfinite(l->step) || !(l->step > 0.0) ||
        !isfinite(l->origin[0]) || !isfinite(l->origin[1]) || !isfinite(l->origin[2]))
        return fail(err, errlen, WSS_ERR_INVAL, "the lattice is invalid");
    if (c->levels < 0 || c->levels > WSS_MAX_LEVELS)
        return fail(err, errlen, WSS_ERR_LIMIT, "level %d is outside 0..%d", c->levels,
                    WSS_MAX_LEVELS);
    if (c->quant_step < 1 || c->quant_step > MAX_QUANT_STEP)
        return fail(err, errlen, WSS_ERR_INVAL, "the quantisation step %d is outside 1..%d",
                    c->quant_step, MAX_QUANT_STEP);
    if (!c->base_q || !c->base_tri || c->nbv < 3 || c->nbf < 1 || c->nbv > MAX_BASE_COUNT ||
        c->nbf > MAX_BASE_COUNT)
        return fail(err, errlen, WSS_ERR_INVAL, "the base mesh is empty or too large");
    for (int j = 1; j <= c->levels; j++)
        if (!c->coeff[j])
            return fail(err, errlen, WSS_ERR_INVAL, "level %d has no coefficients", j);
    return 0;
}

/* The stream decodes the base in the base coder's order; the coefficients
 * are only right if the coded mesh is already in that order. */
static int check_base_order(const WssCoded *c, const int32_t *base_q, const uint8_t *payload,
                            size_t n, char *err, size_t errlen)
{
    int32_t *q = NULL, *tri = NULL, nv = 0, nf = 0;
    int rc = wss_base_decode(payload, n, &q, &nv, &tri, &nf, err, errlen);
    if (!rc && (nv != c->nbv || nf != c->nbf ||
                memcmp(q, base_q, 3 * (size_t)nv * sizeof *q) != 0 ||
                memcmp(tri, c->base_tri, 3 * (size_t)nf * sizeof *tri) != 0))
        rc = fail(err, errlen, WSS_ERR_INVAL,
                  "the base mesh is not in the base coder's order (take it from wss_base_decode)");
    free(q);
    free(tri);
    return rc;
}

int wss_stream_prepare(const WssCoded *c, uint8_t **base, size_t *base_len, char *err,
                       size_t errlen)
{
    *base = NULL;
    *base_len = 0;
    int rc = check_coded(c, err, errlen);
    if (rc)
        return rc;
    int32_t nv[WSS_MAX_LEVELS + 1];
    int64_t nf[WSS_MAX_LEVELS + 1];
    if ((rc = level_sizes(c->base_tri, c->nbf, c->nbv, c->levels, nv, nf, err, errlen)) != 0)
        return rc;
    const int64_t limit = INT32_MAX / c->quant_step;
    for (int j = 1; j <= c->levels; j++)
        for (int64_t i = 0; i < 3 * (int64_t)nv[j]; i++)
            if (c->coeff[j][i] > limit || c->coeff[j][i] < -limit)
                return fail(err, errlen, WSS_ERR_LIMIT,
                            "level %d: coefficient %lld times the step exceeds 2^31", j,
                            (long long)i);
    /* A progressive base (SPEC 10.9) codes the coarse coordinates, and its
     * numbering is that coarse base's canonical order. */
    int32_t *coarse = NULL;
    if (c->base_shift) {
        if (c->base_shift < 0 || c->base_shift > 15 || c->base_shift >= c->lattice.bits)
            return fail(err, errlen, WSS_ERR_INVAL, "base shift %d is outside 0..15",
                        c->base_shift);
        if (!(coarse = malloc(3 * (size_t)c->nbv * sizeof *coarse)))
            return fail(err, errlen, WSS_ERR_NOMEM, "out of memory");
        wss_base_coarse(c->base_q, c->nbv, c->base_shift, coarse);
    }
    const int32_t *bq = coarse ? coarse : c->base_q;
    rc = wss_base_encode(bq, c->nbv, c->base_tri, c->nbf, base, base_len, err, errlen);
    if (!rc)
        rc = check_base_order(c, bq, *base, *base_len, err, errlen);
    free(coarse);
    if (rc) {
        free(*base);
        *base = NULL;
    }
    return rc;
}

int wss_stream_write_v0(const WssCoded *c, uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    if (!c || !bytes || !len)
        return WSS_ERR_INVAL;
    *bytes = NULL;
    *len = 0;
    int rc = check_coded(c, err, errlen);
    if (rc)
        return rc;
    if (c->base_shift)
        return fail(err, errlen, WSS_ERR_INVAL,
                    "a progressive base (base shift %d) needs a version-1 stream", c->base_shift);
    int32_t nv[WSS_MAX_LEVELS + 1];
    int64_t nf[WSS_MAX_LEVELS + 1];
    if ((rc = level_sizes(c->base_tri, c->nbf, c->nbv, c->levels, nv, nf, err, errlen)) != 0)
        return rc;
    const int64_t limit = INT32_MAX / c->quant_step;
    for (int j = 1; j <= c->levels; j++)
        for (int64_t i = 0; i < 3 * (int64_t)nv[j]; i++)
            if (c->coeff[j][i] > limit || c->coeff[j][i] < -limit)
                return fail(err, errlen, WSS_ERR_LIMIT,
                            "level %d: coefficient %lld times the step exceeds 2^31", j,
                            (long long)i);

    uint8_t *part[WSS_MAX_LEVELS + 1] = {0};
    size_t plen[WSS_MAX_LEVELS + 1] = {0};
    rc = wss_base_encode(c->base_q, c->nbv, c->base_tri, c->nbf, &part[0], &plen[0], err, errlen);
    if (!rc)
        rc = check_base_order(c, c->base_q, part[0], plen[0], err, errlen);
    for (int j = 1; j <= c->levels && !rc; j++)
        rc = encode_level(c->coeff[j], nv[j], nv[j - 1], &part[j], &plen[j]);
    size_t total = HEADER_BYTES;
    for (int j = 0; j <= c->levels && !rc; j++) {
        if (plen[j] > UINT32_MAX)
            rc = fail(err, errlen, WSS_ERR_LIMIT, "part %d is larger than 4 GiB", j);
        total += CHUNK_HEADER + plen[j];
    }
    uint8_t *out = rc ? NULL : malloc(total);
    if (!rc && !out)
        rc = WSS_ERR_NOMEM;
    if (!rc) {
        uint8_t *h = out;
        wss_header_put_common(h, c, VERSION);
        put32(h + 52, wss_crc32(0, h, 52));
        uint8_t *p = out + HEADER_BYTES;
        for (int j = 0; j <= c->levels; j++) {
            put32(p, (uint32_t)plen[j]);
            put32(p + 4, chunk_crc(p, part[j], plen[j]));
            memcpy(p + CHUNK_HEADER, part[j], plen[j]);
            p += CHUNK_HEADER + plen[j];
        }
        *bytes = out;
        *len = total;
    }
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        free(part[j]);
    if (rc == WSS_ERR_NOMEM)
        fail(err, errlen, rc, "out of memory writing the stream");
    return rc;
}

/* -------------------------------------------------------------- reader */

/* The fixed header: everything but the chunks. */
static int parse_header(const uint8_t *b, size_t len, WssStreamInfo *in, char *err, size_t errlen)
{
    memset(in, 0, sizeof *in);
    in->total_bytes = len;
    if (len == 0)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the stream is empty");
    const size_t m = len < 4 ? len : 4;
    if (memcmp(b, WSS_STREAM_MAGIC, m) != 0)
        return fail(err, errlen, WSS_ERR_CORRUPT, "not a WSS stream (bad magic)");
    if (len < HEADER_BYTES)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the stream ends inside its header (%zu of %d bytes)",
                    len, HEADER_BYTES);
    in->version = b[4];
    if (in->version != VERSION)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "stream version %d is not supported (this decoder reads version %d)",
                    in->version, VERSION);
    if (get32(b + 52) != wss_crc32(0, b, 52))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the header checksum does not match");
    in->header_bytes = HEADER_BYTES;
    uint32_t nbv, nbf;
    wss_header_get_common(b, in, &nbv, &nbf);
    if (in->flags != 0)
        return fail(err, errlen, WSS_ERR_CORRUPT, "unknown header flags 0x%02x", in->flags);
    if (in->lattice.bits < 8 || in->lattice.bits > 22)
        return fail(err, errlen, WSS_ERR_CORRUPT, "lattice bits %d are outside 8..22",
                    in->lattice.bits);
    if (in->levels > WSS_MAX_LEVELS)
        return fail(err, errlen, WSS_ERR_CORRUPT, "%d levels, more than %d", in->levels,
                    WSS_MAX_LEVELS);
    const WssLattice *l = &in->lattice;
    if (!isfinite(l->origin[0]) || !isfinite(l->origin[1]) || !isfinite(l->origin[2]) ||
        !isfinite(l->step) || !(l->step > 0.0))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the lattice origin or step is not finite");
    if (in->quant_step < 1 || in->quant_step > MAX_QUANT_STEP)
        return fail(err, errlen, WSS_ERR_CORRUPT, "quantisation step %d is outside 1..%d",
                    in->quant_step, MAX_QUANT_STEP);
    if (nbv < 3 || nbf < 1 || nbv > (uint32_t)MAX_BASE_COUNT || nbf > (uint32_t)MAX_BASE_COUNT)
        return fail(err, errlen, WSS_ERR_CORRUPT, "impossible base mesh counts (%u vertices, %u faces)",
                    nbv, nbf);
    in->nbv = (int32_t)nbv;
    in->nbf = (int32_t)nbf;
    return 0;
}

/* One chunk at *off: 1 when it is wholly present (*payload, *n set), 0 when
 * the stream ends inside it. */
static int next_chunk(const uint8_t *b, size_t len, size_t *off, const uint8_t **payload, size_t *n,
                      int *crc_ok)
{
    if (len - *off < CHUNK_HEADER)
        return 0;
    const uint8_t *h = b + *off;
    const size_t clen = get32(h);
    if (clen > len - *off - CHUNK_HEADER)
        return 0;
    *payload = h + CHUNK_HEADER;
    *n = clen;
    *crc_ok = get32(h + 4) == chunk_crc(h, *payload, clen);
    *off += CHUNK_HEADER + clen;
    return 1;
}

int wss_stream_read_base(const uint8_t *b, size_t len, size_t *off, const WssStreamInfo *in,
                         WssCoded *c, int32_t *nv, int64_t *nf, char *err, size_t errlen)
{
    const uint8_t *payload;
    size_t n;
    int crc_ok;
    if (!next_chunk(b, len, off, &payload, &n, &crc_ok))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the stream ends inside the base mesh");
    if (!crc_ok)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the base mesh checksum does not match");
    /* Draco sizes its tables from the counts its payload declares: those
     * must be the header's (the split symbols' slots beside the vertices)
     * before it may allocate for them. */
    int64_t dv = 0, df = 0;
    if (wss_base_counts(payload, n, &dv, &df) != 0)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "base mesh: not a Draco 2.2 edgebreaker mesh without metadata");
    if (df != in->nbf || dv < in->nbv || dv > (int64_t)in->nbv + df)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "the base mesh's Draco head declares %lld vertex slots and %lld faces, the header "
                    "says %d vertices and %d faces", (long long)dv, (long long)df, in->nbv,
                    in->nbf);
    char why[256] = "";
    int rc = wss_base_decode(payload, n, &c->base_q, &c->nbv, &c->base_tri, &c->nbf, why, sizeof why);
    if (rc == WSS_ERR_UNSUPPORTED || rc == WSS_ERR_NOMEM)
        return fail(err, errlen, rc, "%s", why);
    if (rc)
        return fail(err, errlen, WSS_ERR_CORRUPT, "base mesh: %s", why);
    if (c->nbv != in->nbv || c->nbf != in->nbf)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "the base mesh has %d vertices and %d faces, the header says %d and %d", c->nbv,
                    c->nbf, in->nbv, in->nbf);
    rc = level_sizes(c->base_tri, c->nbf, c->nbv, in->levels, nv, nf, why, sizeof why);
    if (rc == WSS_ERR_NOMEM)
        return fail(err, errlen, rc, "out of memory");
    if (rc)
        return fail(err, errlen, WSS_ERR_CORRUPT, "base mesh: %s", why);
    return 0;
}

int wss_stream_read_v0(const uint8_t *bytes, size_t len, int max_level, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen)
{
    int truncated_flag = 0, *truncated = &truncated_flag;
    WssStreamInfo in;
    int rc = parse_header(bytes, len, &in, err, errlen);
    if (rc)
        return rc;
    c->lattice = in.lattice;
    c->quant_step = in.quant_step;
    int32_t nv[WSS_MAX_LEVELS + 1];
    int64_t nf[WSS_MAX_LEVELS + 1];
    size_t off = HEADER_BYTES;
    if ((rc = wss_stream_read_base(bytes, len, &off, &in, c, nv, nf, err, errlen)) != 0)
        goto fail;
    st->bytes_used = off;
    for (int j = 1; j <= in.levels; j++) {
        const uint8_t *payload;
        size_t n;
        int crc_ok;
        if (!next_chunk(bytes, len, &off, &payload, &n, &crc_ok)) {
            *truncated = 1;
            break;
        }
        if (3 * (int64_t)nv[j] > (int64_t)n * MAX_COEFF_PER_BYTE) {
            rc = fail(err, errlen, WSS_ERR_CORRUPT, "level %d: %lld coefficients cannot fit in %zu bytes",
                      j, 3 * (long long)nv[j], n);
            goto fail;
        }
        if (!crc_ok) {
            rc = fail(err, errlen, WSS_ERR_CORRUPT, "level %d: the checksum does not match", j);
            goto fail;
        }
        if (!(c->coeff[j] = wss_alloc_large(3 * (size_t)nv[j] * sizeof(int32_t)))) {
            rc = fail(err, errlen, WSS_ERR_NOMEM, "out of memory for level %d", j);
            goto fail;
        }
        const char *why = NULL;
        rc = decode_level(payload, n, nv[j], nv[j - 1], c->quant_step, c->coeff[j], &why);
        if (rc) {
            rc = why ? fail(err, errlen, rc, "level %d: %s", j, why) : rc;
            goto fail;
        }
        c->levels = j;
        st->bytes_used = off;
        st->packets_decoded++;
    }
    if (!*truncated && off != len) {
        rc = fail(err, errlen, WSS_ERR_CORRUPT, "%zu bytes follow the last level", len - off);
        goto fail;
    }
    /* Levels above the one asked were checked; they are dropped here. */
    for (int j = max_level + 1; max_level >= 0 && j <= c->levels; j++) {
        wss_free_large(c->coeff[j]);
        c->coeff[j] = NULL;
    }
    if (max_level >= 0 && max_level < c->levels)
        c->levels = max_level;
    st->truncated = *truncated;
    return 0;
fail:
    return rc;
}

int wss_stream_info_v0(const uint8_t *bytes, size_t len, WssStreamInfo *info, char *err, size_t errlen)
{
    if (!info || (!bytes && len))
        return WSS_ERR_INVAL;
    int rc = parse_header(bytes, len, info, err, errlen);
    if (rc)
        return rc;
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        info->part_crc_ok[j] = -1;
    size_t off = HEADER_BYTES;
    const uint8_t *payload = NULL;
    size_t n = 0;
    int crc_ok = 0;
    if (!next_chunk(bytes, len, &off, &payload, &n, &crc_ok))
        return 0;
    info->part_bytes[0] = CHUNK_HEADER + n;
    info->part_crc_ok[0] = crc_ok;
    if (crc_ok) {
        WssCoded c = {0};
        int32_t nv[WSS_MAX_LEVELS + 1];
        int64_t nf[WSS_MAX_LEVELS + 1];
        size_t o = HEADER_BYTES;
        char why[256];
        if (!wss_stream_read_base(bytes, len, &o, info, &c, nv, nf, why, sizeof why)) {
            info->base_decoded = 1;
            for (int j = 0; j <= info->levels; j++)
                info->nv[j] = nv[j], info->nf[j] = nf[j];
        }
        wss_coded_free(&c);
    }
    for (int j = 1; j <= info->levels; j++) {
        if (!next_chunk(bytes, len, &off, &payload, &n, &crc_ok))
            break;
        info->part_bytes[j] = CHUNK_HEADER + n;
        info->part_crc_ok[j] = crc_ok;
        info->complete_levels = j;
    }
    if (info->complete_levels == info->levels)
        info->trailing_bytes = len - off;
    return 0;
}
