/* The version-1 writer's layer schedule chosen by rate (SPEC section 9,
 * item 5; on request: wss-encode --schedule-by-rate): the level shift S_l
 * and the tangent shift S_t of SPEC 10.2 are the writer's to choose, and
 * the best pair depends on the mesh (how fast its details shrink from level
 * to level, how much of them is tangential). The writer tries a few pairs
 * on the coded mesh, measures the bytes each stream needs to reach the
 * target PSNRs with the project's metric (the decoder's own reconstruction
 * of byte prefixes against the original, wss_distance) and keeps the pair
 * with the smallest product of those bytes among those no worse than the
 * caller's own pair at either target. Nothing else changes: the
 * coefficients are the same, a decoder reads S_l and S_t from the header. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "wss_codec.h"

/* Metric samples per surface of a measurement: the PSNR differences that
 * decide between schedules are tenths of a dB at a given prefix, and 10^5
 * samples give the same PSNR to about 0.02 dB (the base size chosen by rate,
 * encoder.c, uses the same). */
#define SCHEDULE_SAMPLES 50000

/* Steps in bytes by which a bracket of the target is searched for; inside
 * it, log(bytes) is linear in PSNR (as in bench_rd's summary). */
#define SCHEDULE_STEP 1.08

static const double targets[WSS_SCHEDULE_TARGETS] = {60.0, 70.0};

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double wss_prefix_psnr(const WssMesh *in, const uint8_t *b, size_t k, int64_t samples)
{
    WssCoded d;
    int trunc = 0;
    WssSemiRegular *sr = NULL;
    WssMesh m = {0};
    WssDistance dist;
    double p = -INFINITY;
    if (wss_stream_read(b, k, &d, &trunc, NULL, 0))
        return p;
    if (!wss_reconstruct(&d, d.levels, 1, &sr, NULL, 0) &&
        !wss_sr_to_mesh(sr, &d.lattice, d.levels, 0, &m) &&
        !wss_distance(in, &m, samples, &dist, NULL, 0))
        p = dist.psnr;
    wss_mesh_free(&m);
    wss_sr_free(sr);
    wss_coded_free(&d);
    return p;
}

/* Bytes of the stream b (len bytes, shortest decodable prefix lo) at which
 * the PSNR reaches target: from the guess, steps of SCHEDULE_STEP up or
 * down until two prefixes bracket the target, then log-linear between them.
 * NAN when even the whole stream stays below; lo when the shortest prefix is
 * already above. *evals counts the decodes. */
static double bytes_at(const WssMesh *in, const uint8_t *b, size_t len, size_t lo, double target,
                       double guess, int *evals)
{
    double k = guess < (double)lo ? (double)lo : guess > (double)len ? (double)len : guess;
    double pk = wss_prefix_psnr(in, b, (size_t)k, SCHEDULE_SAMPLES);
    ++*evals;
    if (pk >= target) {
        /* Down until below. */
        for (;;) {
            if (k <= (double)lo)
                return (double)lo;
            double k2 = floor(k / SCHEDULE_STEP);
            k2 = k2 < (double)lo ? (double)lo : k2;
            const double p2 = wss_prefix_psnr(in, b, (size_t)k2, SCHEDULE_SAMPLES);
            ++*evals;
            if (p2 < target) {
                if (!isfinite(p2))
                    return k;
                const double s = (target - p2) / (pk - p2);
                return exp(log(k2) + s * (log(k) - log(k2)));
            }
            k = k2, pk = p2;
        }
    }
    for (;;) {
        if (k >= (double)len)
            return NAN;
        double k2 = ceil(k * SCHEDULE_STEP);
        k2 = k2 > (double)len ? (double)len : k2;
        const double p2 = wss_prefix_psnr(in, b, (size_t)k2, SCHEDULE_SAMPLES);
        ++*evals;
        if (p2 >= target) {
            if (!isfinite(pk))
                return k2;
            const double s = (target - pk) / (p2 - pk);
            return exp(log(k) + s * (log(k2) - log(k)));
        }
        k = k2, pk = p2;
    }
}

/* The default candidates (S_l, S_t) besides the caller's own pair: one step
 * either way in each shift around the writer's defaults 1 and 4 (RESULTS.md,
 * "The layer schedule and the regions measured on the dense meshes"). */
static const int default_pairs[][2] = {
    {1, 3}, {1, 5}, {2, 4}, {0, 4},
};

/* Measures one schedule: bytes at each target, guesses from the previous
 * schedule's figures (or a tenth of the stream). Returns 0, or an error of
 * the writer. */
static int measure(const WssMesh *in, const WssCoded *c, const WssWriteOptions *o,
                   const double *guess, double *bytes, int *evals, char *err, size_t errlen)
{
    uint8_t *b = NULL;
    size_t len = 0;
    WssStreamInfo info;
    int rc = wss_stream_write_ex(c, o, &b, &len, err, errlen);
    if (!rc)
        rc = wss_stream_info(b, len, &info, err, errlen);
    if (rc) {
        free(b);
        return rc;
    }
    const size_t lo = info.header_bytes + info.part_bytes[0] + 4 < len
                          ? info.header_bytes + info.part_bytes[0] + 4
                          : len;
    for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++) {
        const double g = guess && isfinite(guess[t]) ? guess[t]
                         : t > 0 && isfinite(bytes[t - 1]) ? 2.5 * bytes[t - 1]
                                                           : 0.04 * (double)len;
        bytes[t] = bytes_at(in, b, len, lo, targets[t], g, evals);
    }
    free(b);
    return 0;
}

/* Sum of log bytes over the targets; +inf when a target is not reached. */
static double cost(const double *bytes)
{
    double s = 0;
    for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++)
        s += isfinite(bytes[t]) ? log(bytes[t]) : INFINITY;
    return s;
}

int wss_choose_schedule(const WssMesh *in, const WssCoded *c, const int (*pairs)[2], int npairs,
                        WssWriteOptions *o, WssScheduleChoice *ch, char *err, size_t errlen)
{
    if (!in || !c || !o || npairs < 0 || (npairs > 0 && !pairs))
        return WSS_ERR_INVAL;
    if (!pairs) {
        pairs = default_pairs;
        npairs = (int)(sizeof default_pairs / sizeof default_pairs[0]);
    }
    WssScheduleChoice tmp;
    if (!ch)
        ch = &tmp;
    memset(ch, 0, sizeof *ch);
    const double t0 = cpu_now();
    ch->level_shift = o->level_shift;
    ch->tangent_shift = o->tangent_shift;
    if (o->version != 1 || c->levels < 1) {
        for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++)
            ch->bytes[t] = ch->default_bytes[t] = NAN;
        return 0;
    }
    int rc = measure(in, c, o, NULL, ch->default_bytes, &ch->evals, err, errlen);
    if (rc)
        return rc;
    ch->candidates = 1;
    ch->pair[0][0] = o->level_shift, ch->pair[0][1] = o->tangent_shift;
    memcpy(ch->pair_bytes[0], ch->default_bytes, sizeof ch->pair_bytes[0]);
    memcpy(ch->bytes, ch->default_bytes, sizeof ch->bytes);
    double best = cost(ch->default_bytes);
    for (int i = 0; i < npairs && ch->candidates < WSS_SCHEDULE_MAX; i++) {
        WssWriteOptions w = *o;
        w.level_shift = pairs[i][0];
        w.tangent_shift = pairs[i][1];
        if (w.level_shift == o->level_shift && w.tangent_shift == o->tangent_shift)
            continue;
        double bytes[WSS_SCHEDULE_TARGETS];
        /* A schedule that gives too many layers (SPEC 10.1: at most 64) is
         * not a candidate; any other write error is one. */
        if (measure(in, c, &w, ch->default_bytes, bytes, &ch->evals, NULL, 0))
            continue;
        ch->pair[ch->candidates][0] = w.level_shift, ch->pair[ch->candidates][1] = w.tangent_shift;
        memcpy(ch->pair_bytes[ch->candidates], bytes, sizeof bytes);
        ch->candidates++;
        int worse = 0;
        for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++)
            worse |= !(bytes[t] <= ch->default_bytes[t]) && isfinite(ch->default_bytes[t]);
        const double s = cost(bytes);
        if (!worse && s < best) {
            best = s;
            ch->level_shift = w.level_shift;
            ch->tangent_shift = w.tangent_shift;
            memcpy(ch->bytes, bytes, sizeof bytes);
        }
    }
    o->level_shift = ch->level_shift;
    o->tangent_shift = ch->tangent_shift;
    ch->cpu_seconds = cpu_now() - t0;
    return 0;
}
