/* Adaptive binary range coder: encoder, reference decoder, the fast decoder's
 * slow paths and the signed-integer binarisation (entropy.h; LZMA's range
 * coder by I. Pavlov, with CABAC-style adaptive binary contexts). */
#include "entropy.h"

#include <stdlib.h>

#include "wss_codec.h"

/* ------------------------------------------------------------- encoder */

void wss_ec_enc_init(WssEcEnc *e)
{
    memset(e, 0, sizeof *e);
    e->range = 0xFFFFFFFFu;
    e->held = 1; /* the leading zero byte, which is never written */
}

static void put_byte(WssEcEnc *e, uint8_t b)
{
    if (e->error)
        return;
    if (e->len == e->cap) {
        const size_t cap = e->cap ? 2 * e->cap : 256;
        uint8_t *nb = realloc(e->buf, cap);
        if (!nb) {
            e->error = WSS_ERR_NOMEM;
            return;
        }
        e->buf = nb;
        e->cap = cap;
    }
    e->buf[e->len++] = b;
}

/* Moves the top byte of low out. It is only final once we know no carry can
 * reach it: a byte of 0xFF is held back with the one before it until a byte
 * below 0xFF (or a carry) settles them all. */
static void shift_low(WssEcEnc *e)
{
    if ((uint32_t)e->low < 0xFF000000u || (e->low >> 32) != 0) {
        const uint8_t carry = (uint8_t)(e->low >> 32);
        uint8_t b = e->cache;
        do {
            /* The interval never leaves [0, 1), so the first byte is always 0
             * and is left out of the stream. */
            if (e->started)
                put_byte(e, (uint8_t)(b + carry));
            e->started = 1;
            b = 0xFF;
        } while (--e->held);
        e->cache = (uint8_t)((uint32_t)e->low >> 24);
    }
    e->held++;
    e->low = (uint32_t)e->low << 8;
}

static void encode_bound(WssEcEnc *e, uint32_t bound, int bit)
{
    if (bit) {
        e->low += bound;
        e->range -= bound;
    } else {
        e->range = bound;
    }
    while (e->range < WSS_EC_TOP) {
        e->range <<= 8;
        shift_low(e);
    }
}

void wss_ec_encode(WssEcEnc *e, WssEcCtx *c, int bit)
{
    encode_bound(e, (e->range >> WSS_EC_PROB_BITS) * c->p, bit != 0);
    wss_ec_adapt(c, bit != 0);
}

void wss_ec_encode_p(WssEcEnc *e, uint32_t p, int bit)
{
    encode_bound(e, (e->range >> WSS_EC_PROB_BITS) * p, bit);
}

void wss_ec_encode_bypass(WssEcEnc *e, int bit)
{
    encode_bound(e, (e->range >> WSS_EC_PROB_BITS) * WSS_EC_HALF, bit != 0);
}

int wss_ec_enc_finish(WssEcEnc *e, uint8_t **bytes, size_t *len)
{
    /* Four more bytes pin down low itself, which lies inside the interval. */
    for (int i = 0; i < 5; i++)
        shift_low(e);
    int rc = e->error;
    if (!rc && !e->buf && !(e->buf = malloc(1)))
        rc = WSS_ERR_NOMEM;
    if (rc) {
        free(e->buf);
        *bytes = NULL;
        *len = 0;
    } else {
        *bytes = e->buf;
        *len = e->len;
    }
    e->buf = NULL;
    wss_ec_enc_init(e);
    return rc;
}

int wss_ec_enc_finish_short(WssEcEnc *e, uint8_t **bytes, size_t *len)
{
    /* Any value in [low, low + range) decodes the same decisions; the one
     * with the most trailing zeros leaves the most zero bytes to drop. */
    const uint64_t hi = e->low + e->range; /* exclusive */
    for (int k = 32; k >= 0; k--) {
        const uint64_t mask = (UINT64_C(1) << k) - 1;
        const uint64_t v = (e->low + mask) & ~mask;
        if (v < hi) {
            e->low = v;
            break;
        }
    }
    int rc = wss_ec_enc_finish(e, bytes, len);
    if (!rc)
        while (*len > 0 && (*bytes)[*len - 1] == 0)
            (*len)--;
    return rc;
}

void wss_ec_enc_free(WssEcEnc *e)
{
    free(e->buf);
    wss_ec_enc_init(e);
}

/* A valid stream's code value is below the initial range 2^32 - 1; four 0xFF
 * bytes cannot start one. Both decoders replace it the same way. */
static uint32_t first_code(const uint8_t *buf, size_t len, int *error)
{
    uint32_t code = 0;
    for (size_t i = 0; i < 4; i++)
        code = code << 8 | (i < len ? buf[i] : 0u);
    if (code == 0xFFFFFFFFu) {
        *error = 1;
        code = 0xFFFFFFFEu;
    }
    return code;
}

/* ------------------------------------------------ reference decoder */

void wss_ec_dec_ref_init(WssEcDecRef *d, const uint8_t *buf, size_t len)
{
    memset(d, 0, sizeof *d);
    d->buf = buf;
    d->len = buf ? len : 0;
    d->range = 0xFFFFFFFFu;
    d->code = first_code(d->buf, d->len, &d->error);
    d->pos = 4;
}

static int decide_ref(WssEcDecRef *d, uint32_t bound)
{
    int bit;
    if (d->code < bound) {
        d->range = bound;
        bit = 0;
    } else {
        d->code -= bound;
        d->range -= bound;
        bit = 1;
    }
    while (d->range < WSS_EC_TOP) {
        const uint32_t b = d->pos < d->len ? d->buf[d->pos] : 0u;
        d->pos++;
        d->range <<= 8;
        d->code = d->code << 8 | b;
    }
    return bit;
}

int wss_ec_decode_ref(WssEcDecRef *d, WssEcCtx *c)
{
    const int bit = decide_ref(d, (d->range >> WSS_EC_PROB_BITS) * c->p);
    wss_ec_adapt(c, bit);
    return bit;
}

int wss_ec2_decode_ref(WssEcDecRef *d, WssEcCtx2 *c)
{
    const int bit = decide_ref(d, (d->range >> WSS_EC_PROB_BITS) * wss_ec2_p(c));
    wss_ec2_adapt(c, bit);
    return bit;
}

int wss_ec_decode_bypass_ref(WssEcDecRef *d)
{
    return decide_ref(d, (d->range >> WSS_EC_PROB_BITS) * WSS_EC_HALF);
}

/* ----------------------------------------------------- fast decoder */

void wss_ec_dec_init(WssEcDec *d, const uint8_t *buf, size_t len)
{
    static const uint8_t empty[1];
    memset(d, 0, sizeof *d);
    if (!buf)
        buf = empty, len = 0;
    d->p = buf + (len < 4 ? len : 4);
    d->end = buf + len;
    d->len = len;
    d->range = 0xFFFFFFFFu;
    d->win = (uint64_t)first_code(buf, len, &d->error) << 32;
    d->pulled = 4;
    d->k = 0;
    wss_ec_dec_refill(d);
}

void wss_ec_dec_refill_slow(WssEcDec *d)
{
    wss_ec_dec_refill_tail(d);
}

/* ------------------------------------------ signed integer binarisation */

void wss_ec_int_model_init(WssEcIntModel *m)
{
    wss_ec_ctx_init(m->zero, WSS_EC_ZERO_CTX);
    wss_ec_ctx_init(&m->sign, 1);
    wss_ec_ctx_init(m->prefix, WSS_EC_PREFIX_CTX);
    wss_ec_ctx_init(m->msb, 32);
}

static int floor_log2(uint32_t m)
{
    int e = 0;
    while (m >>= 1)
        e++;
    return e;
}

void wss_ec_encode_int(WssEcEnc *e, WssEcIntModel *m, int zctx, int32_t v)
{
    if (v == INT32_MIN) {
        e->error = WSS_ERR_INVAL;
        return;
    }
    wss_ec_encode(e, &m->zero[zctx], v != 0);
    if (!v)
        return;
    wss_ec_encode(e, &m->sign, v < 0);
    const uint32_t mag = (uint32_t)(v < 0 ? -v : v);
    const int ex = floor_log2(mag);
    for (int i = 0; i < ex; i++)
        wss_ec_encode(e, &m->prefix[i < WSS_EC_PREFIX_CTX ? i : WSS_EC_PREFIX_CTX - 1], 1);
    if (ex < 31)
        wss_ec_encode(e, &m->prefix[ex < WSS_EC_PREFIX_CTX ? ex : WSS_EC_PREFIX_CTX - 1], 0);
    for (int i = ex - 1; i >= 0; i--) {
        const int bit = (int)(mag >> i) & 1;
        if (i == ex - 1)
            wss_ec_encode(e, &m->msb[ex], bit);
        else
            wss_ec_encode_bypass(e, bit);
    }
}

/* The decoding side, written once for both decoders: DEC_BIT and DEC_BYPASS
 * name the decoder's functions. */
#define DECODE_INT_BODY(DEC_BIT, DEC_BYPASS)                                                      \
    if (!DEC_BIT(d, &m->zero[zctx]))                                                              \
        return 0;                                                                                 \
    const int neg = DEC_BIT(d, &m->sign);                                                         \
    int ex = 0;                                                                                   \
    while (ex < 31 && DEC_BIT(d, &m->prefix[ex < WSS_EC_PREFIX_CTX ? ex : WSS_EC_PREFIX_CTX - 1])) \
        ex++;                                                                                     \
    uint32_t mag = 1;                                                                             \
    for (int i = ex - 1; i >= 0; i--)                                                             \
        mag = mag << 1 | (uint32_t)(i == ex - 1 ? DEC_BIT(d, &m->msb[ex]) : DEC_BYPASS(d));       \
    if (mag > (uint32_t)INT32_MAX) {                                                              \
        d->error = 1;                                                                             \
        return 0;                                                                                 \
    }                                                                                             \
    return neg ? -(int32_t)mag : (int32_t)mag;

int32_t wss_ec_decode_int(WssEcDec *d, WssEcIntModel *m, int zctx)
{
    DECODE_INT_BODY(wss_ec_decode, wss_ec_decode_bypass)
}

int32_t wss_ec_decode_int_ref(WssEcDecRef *d, WssEcIntModel *m, int zctx)
{
    DECODE_INT_BODY(wss_ec_decode_ref, wss_ec_decode_bypass_ref)
}
