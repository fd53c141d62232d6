/*
 * Adaptive binary range coder (internal): the carry-less-in-the-decoder
 * range coder of LZMA (Pavlov; 32-bit range, byte output with a cache byte
 * for carries, Subbotin-style normalisation below 2^24) on binary decisions,
 * with probabilities adapted by exponential decay as in H.264's CABAC and
 * VP8's bool coder, at a rate that slows as a context sees more decisions
 * (as AV1's symbol adaptation does). Used by the v0 stream's coefficients and
 * meant for the embedded v1 stream's bit planes and significance contexts.
 *
 * Two decoders give the same decisions bit for bit: a plain reference that
 * keeps the 32-bit code value and reads one byte per normalisation, and a fast
 * one that keeps the code at the top of a 64-bit window followed by up to 4
 * bytes of look-ahead (as dav1d's msac keeps its window), so normalising is a
 * shift and bytes are fetched several at a time. Both read zeros past the end of their
 * buffer, never past it, and report whether the decoding used bytes that were
 * not there.
 */
#ifndef WSS_ENTROPY_H
#define WSS_ENTROPY_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Probabilities are Q16 (1/65536 units) and stay within [1, 65535]. */
#define WSS_EC_PROB_BITS 16
#define WSS_EC_HALF (1u << (WSS_EC_PROB_BITS - 1))
#define WSS_EC_TOP (1u << 24) /* normalise when the range falls below this */

/* One adaptive context: the probability that the next decision is 0, and how
 * many decisions it has seen (up to a cap; it sets the adaptation rate). */
typedef struct WssEcCtx {
    uint16_t p;
    uint16_t n;
} WssEcCtx;

static inline void wss_ec_ctx_init(WssEcCtx *c, int count)
{
    for (int i = 0; i < count; i++)
        c[i].p = WSS_EC_HALF, c[i].n = 0;
}

/* Fast adaptation while a context is young, slow once it has statistics:
 * shift 4 for its first 8 decisions, then 5, 6 and, from 56 on, 7. */
static inline void wss_ec_adapt(WssEcCtx *c, int bit)
{
    const int shift = 4 + (c->n >= 8) + (c->n >= 24) + (c->n >= 56);
    if (bit)
        c->p = (uint16_t)(c->p - (c->p >> shift));
    else
        c->p = (uint16_t)(c->p + (((1u << WSS_EC_PROB_BITS) - c->p) >> shift));
    if (c->n < 56)
        c->n++;
}

/* ------------------------------------------------------------- encoder */

typedef struct WssEcEnc {
    uint8_t *buf;       /* output, owned by the encoder until wss_ec_enc_finish */
    size_t len, cap;
    uint64_t low;       /* lower end of the interval; bit 32 is a pending carry */
    uint32_t range;
    uint8_t cache;      /* last byte not yet written (a carry may still change it) */
    uint64_t held;      /* bytes held back: the cache byte and the 0xFF bytes after it */
    int started;        /* the first held byte is the always-zero one the stream omits */
    int error;          /* out of memory, or a value the binarisation cannot code */
} WssEcEnc;

void wss_ec_enc_init(WssEcEnc *e);
void wss_ec_encode(WssEcEnc *e, WssEcCtx *c, int bit);
/* A decision with probability p (Q16) of a 0, given by the caller. */
void wss_ec_encode_p(WssEcEnc *e, uint32_t p, int bit);
/* A decision with a fixed probability of one half (no context). */
void wss_ec_encode_bypass(WssEcEnc *e, int bit);
/* Flushes and hands the bytes over (*bytes is malloc'ed; the caller frees it,
 * even when the stream is empty). Returns 0 or WSS_ERR_NOMEM / WSS_ERR_INVAL
 * (an earlier error); the encoder is reset either way. */
int wss_ec_enc_finish(WssEcEnc *e, uint8_t **bytes, size_t *len);
/* The same with the shortest ending: low is moved to the value inside the
 * final interval with the most trailing zero bits, and trailing zero bytes are
 * dropped (both decoders read zeros past the end of their buffer, so they
 * decode the same decisions). A stream of decisions that are all 0 comes out
 * empty. The v1 stream's packets end this way. */
int wss_ec_enc_finish_short(WssEcEnc *e, uint8_t **bytes, size_t *len);
void wss_ec_enc_free(WssEcEnc *e);

/* ------------------------------------------------ reference decoder */

typedef struct WssEcDecRef {
    const uint8_t *buf; /* not owned */
    size_t len;
    size_t pos;         /* bytes consumed, counting the zeros read past the end */
    uint32_t range, code;
    int error;          /* the stream started with an impossible code value */
} WssEcDecRef;

void wss_ec_dec_ref_init(WssEcDecRef *d, const uint8_t *buf, size_t len);
int wss_ec_decode_ref(WssEcDecRef *d, WssEcCtx *c);
int wss_ec_decode_bypass_ref(WssEcDecRef *d);
static inline size_t wss_ec_dec_ref_consumed(const WssEcDecRef *d) { return d->pos; }

/* ----------------------------------------------------- fast decoder */

typedef struct WssEcDec {
    const uint8_t *p, *end; /* next byte to pull into the window; end of the buffer */
    size_t len;
    size_t pulled;      /* bytes pulled into the window, zeros past the end included */
    uint64_t win;       /* the code value in the high 32 bits, then k bits of look-ahead
                           and zeros below them */
    uint32_t range;
    int k;              /* look-ahead bits: a multiple of 8, 0..32 */
    int error;
} WssEcDec;

void wss_ec_dec_init(WssEcDec *d, const uint8_t *buf, size_t len);
void wss_ec_dec_refill_slow(WssEcDec *d);

/* Near the end: one byte at a time, zeros once the buffer is used up. Inline
 * so that a decoder kept in a local variable never has its address taken and
 * stays in registers across decisions. */
static inline void wss_ec_dec_refill_tail(WssEcDec *d)
{
    while (d->k < 32) {
        const uint64_t b = d->p < d->end ? *d->p++ : 0u;
        d->win |= b << (24 - d->k);
        d->pulled++;
        d->k += 8;
    }
}

/* Tops the look-ahead up to 32 bits, 4 bytes at a time away from the end. */
static inline void wss_ec_dec_refill(WssEcDec *d)
{
    if (d->end - d->p >= 4) {
        const uint32_t x = (uint32_t)d->p[0] << 24 | (uint32_t)d->p[1] << 16 |
                           (uint32_t)d->p[2] << 8 | d->p[3];
        const int n = (32 - d->k) >> 3;
        d->win |= (uint64_t)(x >> (32 - 8 * n)) << (32 - d->k - 8 * n);
        d->p += n;
        d->pulled += (size_t)n;
        d->k += 8 * n;
    } else {
        wss_ec_dec_refill_tail(d);
    }
}

static inline int wss_ec_decide(WssEcDec *d, uint32_t bound)
{
    /* The comparison on the whole window equals the one on the code value:
     * the look-ahead below it is less than 2^32. Selects instead of branches:
     * a decision near probability 1/2 is a branch the processor cannot guess. */
    const uint64_t b = (uint64_t)bound << 32;
    const int bit = d->win >= b;
    d->win -= b & (0 - (uint64_t)bit);
    d->range = bit ? d->range - bound : bound;
    /* After a decision range >= 2^8: at most two byte shifts, counted at once;
     * shifting the window moves look-ahead bytes into the code value. */
    const int shift = (__builtin_clz(d->range) >> 3) << 3;
    d->range <<= shift;
    d->win <<= shift;
    d->k -= shift;
    if (d->k < 16)
        wss_ec_dec_refill(d);
    return bit;
}

/* wss_ec_adapt without branches, for the fast decoder (the same update). */
static inline void wss_ec_adapt_select(WssEcCtx *c, int bit)
{
    const int shift = 4 + (c->n >= 8) + (c->n >= 24) + (c->n >= 56);
    const uint32_t p = c->p;
    const uint32_t up = p + (((1u << WSS_EC_PROB_BITS) - p) >> shift), down = p - (p >> shift);
    c->p = (uint16_t)(bit ? down : up);
    c->n = (uint16_t)(c->n + (c->n < 56));
}

static inline int wss_ec_decode(WssEcDec *d, WssEcCtx *c)
{
    const int bit = wss_ec_decide(d, (d->range >> WSS_EC_PROB_BITS) * c->p);
    wss_ec_adapt_select(c, bit);
    return bit;
}

static inline int wss_ec_decode_bypass(WssEcDec *d)
{
    return wss_ec_decide(d, (d->range >> WSS_EC_PROB_BITS) * WSS_EC_HALF);
}

/* Bytes of the buffer the decisions so far depend on (may exceed len). */
static inline size_t wss_ec_dec_consumed(const WssEcDec *d)
{
    return d->pulled - (size_t)(d->k >> 3);
}

/* ------------------------------------- two-rate contexts (version 1) */

/* A context of the version-1 stream's packets (SPEC 10.5): two estimates of
 * the probability of a 0 with one count, the decision coded with their mean.
 * The fast estimate adapts with shift 3 (a window of about 8 decisions), the
 * slow one with 8.3's schedule (shift 4, rising to 7 as the context sees
 * more decisions). This is the two-rate probability estimate of VVC's CABAC
 * (Bross et al., "Overview of the Versatile Video Coding (VVC) standard and
 * its applications", IEEE TCSVT 2021, section on entropy coding). A context
 * of the embedded stream serves every bit plane of a (precinct, level) in
 * turn, whose statistics change from plane to plane: the fast half follows
 * such a change within a few decisions while the slow half keeps the
 * precision of a long window (measured: RESULTS.md, "Two-rate contexts"). */
typedef struct WssEcCtx2 {
    uint16_t f, s; /* the fast and the slow estimate, Q16, within [1, 65535] */
    uint16_t n;    /* decisions seen, up to 56 (the slow rate's schedule) */
} WssEcCtx2;

#define WSS_EC2_FAST_SHIFT 3

static inline void wss_ec2_init(WssEcCtx2 *c, int count, uint16_t p)
{
    for (int i = 0; i < count; i++)
        c[i].f = c[i].s = p, c[i].n = 0;
}

/* The probability of a 0 a decision is coded with: within [1, 65535] since
 * both estimates are. */
static inline uint32_t wss_ec2_p(const WssEcCtx2 *c)
{
    return ((uint32_t)c->f + c->s + 1) >> 1;
}

/* Both estimates move towards the decision; without branches (a decision
 * near one half is a branch the processor cannot guess). An estimate in
 * [1, 65535] stays there: p - (p >> s) >= 1 and p + ((2^16 - p) >> s) <= 65535. */
static inline void wss_ec2_adapt(WssEcCtx2 *c, int bit)
{
    const int ss = 4 + (c->n >= 8) + (c->n >= 24) + (c->n >= 56);
    const uint32_t f = c->f, s = c->s;
    const uint32_t fu = f + ((65536u - f) >> WSS_EC2_FAST_SHIFT);
    const uint32_t fd = f - (f >> WSS_EC2_FAST_SHIFT);
    const uint32_t su = s + ((65536u - s) >> ss), sd = s - (s >> ss);
    c->f = (uint16_t)(bit ? fd : fu);
    c->s = (uint16_t)(bit ? sd : su);
    c->n = (uint16_t)(c->n + (c->n < 56));
}

static inline void wss_ec2_encode(WssEcEnc *e, WssEcCtx2 *c, int bit)
{
    wss_ec_encode_p(e, wss_ec2_p(c), bit != 0);
    wss_ec2_adapt(c, bit != 0);
}

static inline int wss_ec2_decode(WssEcDec *d, WssEcCtx2 *c)
{
    const int bit = wss_ec_decide(d, (d->range >> WSS_EC_PROB_BITS) * wss_ec2_p(c));
    wss_ec2_adapt(c, bit);
    return bit;
}

/* The same decision through the reference decoder. */
int wss_ec2_decode_ref(WssEcDecRef *d, WssEcCtx2 *c);

/* ------------------------------------------ signed integer binarisation */

/*
 * A signed integer v (|v| <= INT32_MAX) as: a zero flag (context chosen by
 * the caller from its neighbourhood, 0..WSS_EC_ZERO_CTX-1); for v != 0 a sign
 * (one context) and m = |v| in Exp-Golomb form: e = floor(log2 m) as a unary
 * prefix of e ones and a closing zero (omitted when e = 31), bin i with
 * context prefix[min(i, WSS_EC_PREFIX_CTX-1)]; then the e bits of m - 2^e,
 * most significant first, the first of them with context msb[e] and the rest
 * as bypass decisions.
 */
#define WSS_EC_ZERO_CTX 8
#define WSS_EC_PREFIX_CTX 16

typedef struct WssEcIntModel {
    WssEcCtx zero[WSS_EC_ZERO_CTX];
    WssEcCtx sign;
    WssEcCtx prefix[WSS_EC_PREFIX_CTX];
    WssEcCtx msb[32];
} WssEcIntModel;

void wss_ec_int_model_init(WssEcIntModel *m);
/* Sets e->error for v = INT32_MIN, which the binarisation does not cover. */
void wss_ec_encode_int(WssEcEnc *e, WssEcIntModel *m, int zctx, int32_t v);
/* Set d->error and return 0 when the decisions spell a value beyond INT32_MAX. */
int32_t wss_ec_decode_int(WssEcDec *d, WssEcIntModel *m, int zctx);
int32_t wss_ec_decode_int_ref(WssEcDecRef *d, WssEcIntModel *m, int zctx);

#endif /* WSS_ENTROPY_H */
