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

#define MAGIC "WSSC"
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

static int fail(char *err, size_t errlen, int rc, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char *err, size_t errlen, int rc, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return rc;
}

/* ---------------------------------------------------- little-endian fields */

static void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put_f64(uint8_t *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, sizeof v);
    for (int i = 0; i < 8; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static double get_f64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    double d;
    memcpy(&d, &v, sizeof d);
    return d;
}

/* CRC-32 of ISO 3309 / ITU-T V.42 (the one of zlib and PNG: reflected
 * polynomial 0xEDB88320, initial and final value 0xFFFFFFFF), table driven. */
uint32_t wss_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    static uint32_t table[256];
    static int ready;
    if (!ready) {
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++)
                c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
        ready = 1;
    }
    crc = ~crc;
    for (size_t i = 0; i < n; i++)
        crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
    return ~crc;
}
#define crc32_update wss_crc32

/* A chunk's checksum covers its length field and its payload. */
static uint32_t chunk_crc(const uint8_t *len_field, const uint8_t *payload, size_t n)
{
    return crc32_update(crc32_update(0, len_field, 4), payload, n);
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
static int check_base_order(const WssCoded *c, const uint8_t *payload, size_t n, char *err,
                            size_t errlen)
{
    int32_t *q = NULL, *tri = NULL, nv = 0, nf = 0;
    int rc = wss_base_decode(payload, n, &q, &nv, &tri, &nf, err, errlen);
    if (!rc && (nv != c->nbv || nf != c->nbf ||
                memcmp(q, c->base_q, 3 * (size_t)nv * sizeof *q) != 0 ||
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
    rc = wss_base_encode(c->base_q, c->nbv, c->base_tri, c->nbf, base, base_len, err, errlen);
    if (!rc)
        rc = check_base_order(c, *base, *base_len, err, errlen);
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
        rc = check_base_order(c, part[0], plen[0], err, errlen);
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
        memcpy(h, MAGIC, 4);
        h[4] = VERSION;
        h[5] = 0; /* flags */
        h[6] = (uint8_t)c->lattice.bits;
        h[7] = (uint8_t)c->levels;
        for (int k = 0; k < 3; k++)
            put_f64(h + 8 + 8 * k, c->lattice.origin[k]);
        put_f64(h + 32, c->lattice.step);
        put32(h + 40, (uint32_t)c->quant_step);
        put32(h + 44, (uint32_t)c->nbv);
        put32(h + 48, (uint32_t)c->nbf);
        put32(h + 52, crc32_update(0, h, 52));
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
    if (memcmp(b, MAGIC, m) != 0)
        return fail(err, errlen, WSS_ERR_CORRUPT, "not a WSS stream (bad magic)");
    if (len < HEADER_BYTES)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the stream ends inside its header (%zu of %d bytes)",
                    len, HEADER_BYTES);
    in->version = b[4];
    if (in->version != VERSION)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "stream version %d is not supported (this decoder reads version %d)",
                    in->version, VERSION);
    if (get32(b + 52) != crc32_update(0, b, 52))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the header checksum does not match");
    in->header_bytes = HEADER_BYTES;
    in->flags = b[5];
    in->lattice.bits = b[6];
    in->levels = b[7];
    for (int k = 0; k < 3; k++)
        in->lattice.origin[k] = get_f64(b + 8 + 8 * k);
    in->lattice.step = get_f64(b + 32);
    in->quant_step = (int32_t)get32(b + 40);
    const uint32_t nbv = get32(b + 44), nbf = get32(b + 48);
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
        free(c->coeff[j]);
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
