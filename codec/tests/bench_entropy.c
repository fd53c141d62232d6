/* Benchmark of the range decoder (codec/entropy.h): the fast decoder against
 * the reference one on the same streams, in coded megabytes and millions of
 * decisions per second. Two workloads: coefficient-like signed integers
 * (mostly zero, small magnitudes) and context-coded decisions at assorted
 * probabilities. Timing only; correctness is test_entropy's. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "entropy.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); /* CPU time: the machine may be shared */
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t s = 42;
static double uniform(void)
{
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(s >> 11) / 9007199254740992.0;
}

#define N_INT 3000000
#define N_BIT 20000000
#define REPEAT 9

static volatile int64_t sink;

int main(void)
{
    /* Integers. */
    int32_t *v = malloc(N_INT * sizeof *v);
    WssEcIntModel m;
    wss_ec_int_model_init(&m);
    WssEcEnc e;
    wss_ec_enc_init(&e);
    for (int i = 0; i < N_INT; i++) {
        v[i] = uniform() < 0.7 ? 0 : (int32_t)(floor(-log(1.0 - uniform()) * 3.0) + 1) * (uniform() < 0.5 ? -1 : 1);
        wss_ec_encode_int(&e, &m, i % 3, v[i]);
    }
    uint8_t *ib;
    size_t ilen;
    wss_ec_enc_finish(&e, &ib, &ilen);

    /* Plain decisions over 64 contexts. */
    uint8_t *bits = malloc(N_BIT);
    double p1[64];
    for (int c = 0; c < 64; c++)
        p1[c] = pow(uniform(), 3.0);
    WssEcCtx ctx[64];
    wss_ec_ctx_init(ctx, 64);
    wss_ec_enc_init(&e);
    for (int i = 0; i < N_BIT; i++) {
        bits[i] = uniform() < p1[i & 63];
        wss_ec_encode(&e, &ctx[i & 63], bits[i]);
    }
    uint8_t *bb;
    size_t blen;
    wss_ec_enc_finish(&e, &bb, &blen);

    double best[2][2] = {{1e30, 1e30}, {1e30, 1e30}}; /* [workload][ref, fast] */
    int64_t decisions_int = 0;
    for (int r = 0; r < REPEAT; r++) {
        for (int fast = 0; fast < 2; fast++) {
            WssEcIntModel mm;
            wss_ec_int_model_init(&mm);
            int64_t acc = 0;
            double t0 = now();
            if (fast) {
                WssEcDec d;
                wss_ec_dec_init(&d, ib, ilen);
                for (int i = 0; i < N_INT; i++)
                    acc += wss_ec_decode_int(&d, &mm, i % 3);
            } else {
                WssEcDecRef d;
                wss_ec_dec_ref_init(&d, ib, ilen);
                for (int i = 0; i < N_INT; i++)
                    acc += wss_ec_decode_int_ref(&d, &mm, i % 3);
            }
            double t = now() - t0;
            sink += acc;
            if (t < best[0][fast])
                best[0][fast] = t;

            wss_ec_ctx_init(ctx, 64);
            acc = 0;
            t0 = now();
            if (fast) {
                WssEcDec d;
                wss_ec_dec_init(&d, bb, blen);
                for (int i = 0; i < N_BIT; i++)
                    acc += wss_ec_decode(&d, &ctx[i & 63]);
            } else {
                WssEcDecRef d;
                wss_ec_dec_ref_init(&d, bb, blen);
                for (int i = 0; i < N_BIT; i++)
                    acc += wss_ec_decode_ref(&d, &ctx[i & 63]);
            }
            t = now() - t0;
            sink += acc;
            if (t < best[1][fast])
                best[1][fast] = t;
        }
    }
    /* Decisions per integer: 1 for a zero, else sign, prefix and mantissa. */
    for (int i = 0; i < N_INT; i++) {
        if (!v[i]) {
            decisions_int++;
            continue;
        }
        uint32_t mag = (uint32_t)abs(v[i]);
        int ex = 0;
        while (mag >> (ex + 1))
            ex++;
        decisions_int += 2 + ex + (ex < 31) + ex;
    }
    const char *name[2] = {"integers", "decisions"};
    const double mb[2] = {(double)ilen / 1e6, (double)blen / 1e6};
    const double md[2] = {(double)decisions_int / 1e6, N_BIT / 1e6};
    for (int w = 0; w < 2; w++)
        printf("%-9s %8.3f MB coded, %6.1f M decisions: reference %7.1f MB/s %7.1f Mdec/s, "
               "fast %7.1f MB/s %7.1f Mdec/s, fast/reference %.2fx\n",
               name[w], mb[w], md[w], mb[w] / best[w][0], md[w] / best[w][0], mb[w] / best[w][1],
               md[w] / best[w][1], best[w][0] / best[w][1]);
    free(v), free(bits), free(ib), free(bb);
    return 0;
}
