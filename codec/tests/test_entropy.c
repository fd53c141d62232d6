/* Tests of the adaptive binary range coder (codec/entropy.h): round trips of
 * random and skewed decisions and integers, the fast decoder held against
 * the reference decoder on every decision, code length against the source
 * entropy, and safety on truncated and hostile input. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "entropy.h"
#include "wss_codec.h"

static uint64_t rng_state;
static uint64_t rnd(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double uniform(void) { return (double)(rnd() >> 11) / 9007199254740992.0; }

#define NCTX 16

/* A decision sequence: the bit, and the context it uses (-1: bypass). */
typedef struct Seq {
    int n;
    uint8_t *bit;
    int8_t *ctx;
} Seq;

static Seq make_seq(int n, const double *p1)
{
    Seq s = {n, malloc((size_t)n), malloc((size_t)n)};
    for (int i = 0; i < n; i++) {
        const int c = (int)(rnd() % (NCTX + 1)) - 1;
        s.ctx[i] = (int8_t)c;
        s.bit[i] = (uint8_t)(uniform() < (c < 0 ? 0.5 : p1[c]));
    }
    return s;
}

static void encode_seq(const Seq *s, uint8_t **bytes, size_t *len)
{
    WssEcCtx ctx[NCTX];
    wss_ec_ctx_init(ctx, NCTX);
    WssEcEnc e;
    wss_ec_enc_init(&e);
    for (int i = 0; i < s->n; i++) {
        if (s->ctx[i] < 0)
            wss_ec_encode_bypass(&e, s->bit[i]);
        else
            wss_ec_encode(&e, &ctx[s->ctx[i]], s->bit[i]);
    }
    CHECK(wss_ec_enc_finish(&e, bytes, len) == 0, "finish failed");
}

/* Decodes s->n decisions from buf[0..len) with both decoders, checking on
 * every one that they agree (bit, range, consumed bytes). Returns how many
 * leading decisions equal s's, and sets *all_within to whether the reference
 * never consumed more than len bytes. */
static int decode_both(const Seq *s, const uint8_t *buf, size_t len, int *agree_until_overrun)
{
    WssEcCtx cr[NCTX], cf[NCTX];
    wss_ec_ctx_init(cr, NCTX);
    wss_ec_ctx_init(cf, NCTX);
    WssEcDecRef r;
    WssEcDec f;
    wss_ec_dec_ref_init(&r, buf, len);
    wss_ec_dec_init(&f, buf, len);
    int same = 0, prefix = 1;
    *agree_until_overrun = 1;
    for (int i = 0; i < s->n; i++) {
        int br, bf;
        if (s->ctx[i] < 0) {
            br = wss_ec_decode_bypass_ref(&r);
            bf = wss_ec_decode_bypass(&f);
        } else {
            br = wss_ec_decode_ref(&r, &cr[s->ctx[i]]);
            bf = wss_ec_decode(&f, &cf[s->ctx[i]]);
        }
        if (br != bf || r.range != f.range || wss_ec_dec_ref_consumed(&r) != wss_ec_dec_consumed(&f)) {
            CHECK(0, "decoders differ at decision %d (bits %d %d, consumed %zu %zu)", i, br, bf,
                  wss_ec_dec_ref_consumed(&r), wss_ec_dec_consumed(&f));
            return same;
        }
        /* A decision made from bytes that are all present must be the
         * encoder's; once the decoder needs bytes past len it may not be. */
        if (wss_ec_dec_ref_consumed(&r) <= len) {
            if (prefix && br != s->bit[i])
                *agree_until_overrun = 0;
        }
        if (prefix && br == s->bit[i])
            same++;
        else
            prefix = 0;
    }
    CHECK(r.error == f.error, "error flags differ");
    return same;
}

static double seq_entropy_bits(const Seq *s, const double *p1)
{
    double h = 0;
    for (int i = 0; i < s->n; i++) {
        const double p = s->ctx[i] < 0 ? 0.5 : p1[s->ctx[i]];
        h -= log2(s->bit[i] ? p : 1.0 - p);
    }
    return h;
}

static void test_round_trip(const char *name, const double *p1, int n)
{
    Seq s = make_seq(n, p1);
    uint8_t *buf;
    size_t len;
    encode_seq(&s, &buf, &len);
    int ok;
    CHECK(decode_both(&s, buf, len, &ok) == n, "%s: round trip differs", name);
    /* The decoder needs exactly the bytes the encoder wrote. */
    WssEcCtx ctx[NCTX];
    wss_ec_ctx_init(ctx, NCTX);
    WssEcDec f;
    wss_ec_dec_init(&f, buf, len);
    for (int i = 0; i < n; i++)
        (void)(s.ctx[i] < 0 ? wss_ec_decode_bypass(&f) : wss_ec_decode(&f, &ctx[s.ctx[i]]));
    CHECK(wss_ec_dec_consumed(&f) == len, "%s: consumed %zu of %zu bytes", name,
          wss_ec_dec_consumed(&f), len);
    /* Adaptive coding of a stationary source: an exponentially decaying
     * estimate over a window of W = 2^7 decisions costs about 1 / (4 W ln 2)
     * bits per decision above the self-information (its variance p(1-p)/2W
     * through the Kullback-Leibler divergence); allow twice that, plus 32
     * bytes for the first, faster-adapting decisions and the flush. */
    const double h = seq_entropy_bits(&s, p1) / 8.0;
    const double excess = 2.0 * n / (4.0 * 128.0 * log(2.0)) / 8.0 + 32.0;
    CHECK((double)len <= h + excess, "%s: %zu bytes for %.1f bytes of information", name, len, h);
    printf("%s: %d decisions, %zu bytes, information %.1f bytes\n", name, n, len, h);
    free(buf);
    free(s.bit);
    free(s.ctx);
}

static void test_truncation(void)
{
    double p1[NCTX];
    for (int c = 0; c < NCTX; c++)
        p1[c] = (c + 0.5) / NCTX;
    Seq s = make_seq(3000, p1);
    uint8_t *buf;
    size_t len;
    encode_seq(&s, &buf, &len);
    for (size_t cut = 0; cut <= len; cut++) {
        /* A copy of exactly cut bytes, so that ASan sees any read past it. */
        uint8_t *t = malloc(cut ? cut : 1);
        memcpy(t, buf, cut);
        int ok;
        const int same = decode_both(&s, cut ? t : NULL, cut, &ok);
        CHECK(ok, "cut %zu: a decision from present bytes differs", cut);
        if (cut == len)
            CHECK(same == s.n, "the whole stream does not decode");
        /* Past-the-end detection: a cut stream needs bytes it does not have. */
        WssEcCtx ctx[NCTX];
        wss_ec_ctx_init(ctx, NCTX);
        WssEcDec f;
        wss_ec_dec_init(&f, t, cut);
        for (int i = 0; i < s.n; i++)
            (void)(s.ctx[i] < 0 ? wss_ec_decode_bypass(&f) : wss_ec_decode(&f, &ctx[s.ctx[i]]));
        CHECK((wss_ec_dec_consumed(&f) > cut) == (cut < len), "cut %zu of %zu: consumed %zu", cut,
              len, wss_ec_dec_consumed(&f));
        free(t);
    }
    free(buf);
    free(s.bit);
    free(s.ctx);
}

/* Random and constant garbage: both decoders agree, nothing is read outside
 * the buffer, and the integer decoder stays within int32 or flags an error. */
static void test_hostile(void)
{
    for (int trial = 0; trial < 200; trial++) {
        const size_t len = (size_t)(rnd() % 64);
        uint8_t *b = malloc(len ? len : 1);
        const int kind = trial % 4;
        for (size_t i = 0; i < len; i++)
            b[i] = kind == 0 ? (uint8_t)rnd() : kind == 1 ? 0xFF : kind == 2 ? 0x00 : (uint8_t)(0xF0 | rnd());
        WssEcIntModel mr, mf;
        wss_ec_int_model_init(&mr);
        wss_ec_int_model_init(&mf);
        WssEcDecRef r;
        WssEcDec f;
        wss_ec_dec_ref_init(&r, b, len);
        wss_ec_dec_init(&f, b, len);
        for (int i = 0; i < 500; i++) {
            const int z = i % WSS_EC_ZERO_CTX;
            const int32_t vr = wss_ec_decode_int_ref(&r, &mr, z);
            const int32_t vf = wss_ec_decode_int(&f, &mf, z);
            if (vr != vf || r.error != f.error) {
                CHECK(0, "trial %d: integer %d differs (%d, %d)", trial, i, vr, vf);
                break;
            }
        }
        if (kind == 1 && len >= 8)
            CHECK(r.error, "all-0xFF input is not flagged");
        free(b);
    }
}

static int32_t random_int(int kind)
{
    switch (kind) {
    case 0: /* mostly zero, small magnitudes: typical fine-level details */
        if (uniform() < 0.8)
            return 0;
        return (int32_t)(floor(-log(1.0 - uniform()) * 2.0) + 1) * (rnd() & 1 ? -1 : 1);
    case 1: /* any magnitude up to 2^31 - 1 */
        return (int32_t)((rnd() >> 33) >> (rnd() % 31)) * (rnd() & 1 ? -1 : 1);
    default: { /* extremes */
        static const int32_t ext[] = {0, 1, -1, 2, -2, INT32_MAX, -INT32_MAX, 1 << 30, -(1 << 30),
                                      (1 << 30) - 1, 65535, -65536};
        return ext[rnd() % (sizeof ext / sizeof ext[0])];
    }
    }
}

static void test_integers(void)
{
    for (int kind = 0; kind < 3; kind++) {
        const int n = 20000;
        int32_t *v = malloc((size_t)n * sizeof *v);
        int *z = malloc((size_t)n * sizeof *z);
        WssEcIntModel m;
        wss_ec_int_model_init(&m);
        WssEcEnc e;
        wss_ec_enc_init(&e);
        for (int i = 0; i < n; i++) {
            v[i] = random_int(kind);
            z[i] = (int)(rnd() % WSS_EC_ZERO_CTX);
            wss_ec_encode_int(&e, &m, z[i], v[i]);
        }
        uint8_t *buf;
        size_t len;
        CHECK(wss_ec_enc_finish(&e, &buf, &len) == 0, "finish");
        WssEcIntModel mr, mf;
        wss_ec_int_model_init(&mr);
        wss_ec_int_model_init(&mf);
        WssEcDecRef r;
        WssEcDec f;
        wss_ec_dec_ref_init(&r, buf, len);
        wss_ec_dec_init(&f, buf, len);
        int bad = 0;
        for (int i = 0; i < n && bad < 5; i++) {
            const int32_t a = wss_ec_decode_int_ref(&r, &mr, z[i]);
            const int32_t b = wss_ec_decode_int(&f, &mf, z[i]);
            if (a != v[i] || b != v[i]) {
                CHECK(0, "kind %d, integer %d: %d decoded as %d (ref) and %d (fast)", kind, i, v[i], a, b);
                bad++;
            }
        }
        CHECK(!r.error && !f.error, "kind %d: error flag on a valid stream", kind);
        CHECK(wss_ec_dec_consumed(&f) == len && wss_ec_dec_ref_consumed(&r) == len,
              "kind %d: consumed %zu / %zu of %zu", kind, wss_ec_dec_consumed(&f),
              wss_ec_dec_ref_consumed(&r), len);
        printf("integers kind %d: %d values, %.3f bits each\n", kind, n, 8.0 * (double)len / n);
        free(buf);
        free(v);
        free(z);
    }
    /* INT32_MIN is outside the binarisation: the encoder says so. */
    WssEcIntModel m;
    wss_ec_int_model_init(&m);
    WssEcEnc e;
    wss_ec_enc_init(&e);
    wss_ec_encode_int(&e, &m, 0, INT32_MIN);
    uint8_t *buf;
    size_t len;
    CHECK(wss_ec_enc_finish(&e, &buf, &len) == WSS_ERR_INVAL && !buf, "INT32_MIN accepted");
}

static void test_empty(void)
{
    WssEcEnc e;
    wss_ec_enc_init(&e);
    uint8_t *buf;
    size_t len;
    CHECK(wss_ec_enc_finish(&e, &buf, &len) == 0 && buf, "empty finish");
    CHECK(len == 4, "an empty stream is %zu bytes", len);
    free(buf);
    WssEcDec f;
    wss_ec_dec_init(&f, NULL, 0);
    WssEcCtx c;
    wss_ec_ctx_init(&c, 1);
    for (int i = 0; i < 100; i++)
        CHECK(wss_ec_decode(&f, &c) == 0, "zeros past the end decode as 0");
}

/* The short ending of the v1 stream's packets: the same decisions from
 * fewer bytes, both decoders agreeing, and an all-zero sequence coded in no
 * bytes at all. */
static void test_finish_short(void)
{
    for (int trial = 0; trial < 200; trial++) {
        double p1[NCTX];
        for (int c = 0; c < NCTX; c++)
            p1[c] = trial % 3 == 0 ? 0.0 : uniform() * (trial % 2 ? 0.05 : 1.0);
        const int n = 1 + (int)(rnd() % 3000);
        Seq s = make_seq(n, p1);
        if (trial % 3 == 0)
            for (int i = 0; i < n; i++)
                s.bit[i] = 0;
        WssEcCtx ctx[NCTX];
        wss_ec_ctx_init(ctx, NCTX);
        WssEcEnc e;
        wss_ec_enc_init(&e);
        WssEcEnc e2;
        wss_ec_enc_init(&e2);
        WssEcCtx ctx2[NCTX];
        wss_ec_ctx_init(ctx2, NCTX);
        for (int i = 0; i < n; i++) {
            if (s.ctx[i] < 0)
                wss_ec_encode_bypass(&e, s.bit[i]), wss_ec_encode_bypass(&e2, s.bit[i]);
            else
                wss_ec_encode(&e, &ctx[s.ctx[i]], s.bit[i]),
                    wss_ec_encode(&e2, &ctx2[s.ctx[i]], s.bit[i]);
        }
        uint8_t *full = NULL, *shrt = NULL;
        size_t lf = 0, ls = 0;
        CHECK(wss_ec_enc_finish(&e, &full, &lf) == 0 && wss_ec_enc_finish_short(&e2, &shrt, &ls) == 0,
              "finish failed");
        CHECK(ls <= lf, "trial %d: short ending longer (%zu > %zu)", trial, ls, lf);
        int all_zero = 1;
        for (int i = 0; i < n; i++)
            all_zero &= s.bit[i] == 0;
        CHECK(!all_zero || ls == 0, "trial %d: zero decisions in %zu bytes", trial, ls);
        int ok = 0;
        const int same = decode_both(&s, shrt, ls, &ok);
        CHECK(same == n, "trial %d: short ending decodes %d of %d decisions", trial, same, n);
        free(full);
        free(shrt);
        free(s.bit);
        free(s.ctx);
    }
}

/* The version-1 packets' two-rate contexts (wss_ec2_*): both estimates stay
 * within [1, 65535] under long runs of one value; encoder and both decoders
 * agree on every decision of sequences whose statistics switch (what the
 * fast estimate is for), and the code is shorter there than with 8.3's
 * single-rate contexts. */
static void test_two_rate(void)
{
    WssEcCtx2 c;
    wss_ec2_init(&c, 1, 32768);
    for (int i = 0; i < 5000; i++)
        wss_ec2_adapt(&c, 1);
    CHECK(c.f >= 1 && c.s >= 1 && wss_ec2_p(&c) >= 1, "estimates below 1 after ones: %u %u", c.f, c.s);
    for (int i = 0; i < 5000; i++)
        wss_ec2_adapt(&c, 0);
    CHECK(c.f <= 65535 && c.s <= 65535 && wss_ec2_p(&c) <= 65535, "estimates above 65535");
    size_t two_total = 0, one_total = 0;
    for (int trial = 0; trial < 20; trial++) {
        const int n = 20000;
        uint8_t *bit = malloc((size_t)n);
        int8_t *ctx = malloc((size_t)n);
        /* Each context switches between a mostly-0 and a mostly-1 phase every
         * 200 to 2000 of its decisions. */
        double p1[NCTX];
        int left[NCTX];
        for (int k = 0; k < NCTX; k++)
            p1[k] = 0.03, left[k] = 200 + (int)(rnd() % 1800);
        for (int i = 0; i < n; i++) {
            const int k = (int)(rnd() % NCTX);
            if (--left[k] <= 0)
                p1[k] = 1.0 - p1[k], left[k] = 200 + (int)(rnd() % 1800);
            ctx[i] = (int8_t)k;
            bit[i] = uniform() < p1[k];
        }
        WssEcCtx2 m[NCTX], mr[NCTX], mf[NCTX];
        WssEcCtx m1[NCTX];
        wss_ec2_init(m, NCTX, 32768);
        wss_ec_ctx_init(m1, NCTX);
        WssEcEnc e, e1;
        wss_ec_enc_init(&e);
        wss_ec_enc_init(&e1);
        for (int i = 0; i < n; i++) {
            wss_ec2_encode(&e, &m[ctx[i]], bit[i]);
            wss_ec_encode(&e1, &m1[ctx[i]], bit[i]);
        }
        uint8_t *buf = NULL, *buf1 = NULL;
        size_t len = 0, len1 = 0;
        CHECK(wss_ec_enc_finish_short(&e, &buf, &len) == 0 && wss_ec_enc_finish(&e1, &buf1, &len1) == 0,
              "finish failed");
        WssEcDecRef r;
        WssEcDec f;
        wss_ec_dec_ref_init(&r, buf, len);
        wss_ec_dec_init(&f, buf, len);
        wss_ec2_init(mr, NCTX, 32768);
        wss_ec2_init(mf, NCTX, 32768);
        int bad = -1;
        for (int i = 0; i < n && bad < 0; i++) {
            const int a = wss_ec2_decode_ref(&r, &mr[ctx[i]]), b = wss_ec2_decode(&f, &mf[ctx[i]]);
            if (a != bit[i] || b != bit[i])
                bad = i;
        }
        CHECK(bad < 0, "trial %d: decision %d decoded wrongly", trial, bad);
        two_total += len;
        one_total += len1;
        free(buf), free(buf1), free(bit), free(ctx);
    }
    CHECK(two_total < one_total, "two-rate contexts %zu bytes, single-rate %zu on switching sources",
          two_total, one_total);
}

int main(void)
{
    rng_state = 12345;
    double p1[NCTX];
    for (int c = 0; c < NCTX; c++)
        p1[c] = uniform();
    test_round_trip("random", p1, 200000);
    for (int c = 0; c < NCTX; c++)
        p1[c] = c & 1 ? 0.002 : 0.997;
    test_round_trip("skewed", p1, 200000);
    for (int c = 0; c < NCTX; c++)
        p1[c] = 0.5;
    test_round_trip("uniform", p1, 50000);
    test_truncation();
    test_hostile();
    test_integers();
    test_empty();
    test_finish_short();
    test_two_rate();
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all entropy coder checks passed\n");
    return 0;
}
