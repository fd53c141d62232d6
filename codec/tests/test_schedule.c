/* Tests of the layer schedule chosen by rate (codec/schedule.c, SPEC 9
 * item 5), on a small generated mesh:
 *  - every pair's bytes at each target are bracketed: the stream's prefix a
 *    step longer reaches the target, the prefix a step shorter does not
 *    (prefixes decoded and measured here, independently of the chooser);
 *  - the pair chosen is the cheapest (smallest product of the bytes at the
 *    two targets) among those no worse than the caller's own at either, and
 *    the options come back with its shifts; a clearly worse schedule (every
 *    level's planes in the same layers, tangents 8 layers late) loses;
 *  - the choice is deterministic (the same pair measures the same in two
 *    calls) and leaves the coefficients alone: the
 *    whole stream written with the chosen shifts decodes to the same mesh. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_codec.h"

static const double target[WSS_SCHEDULE_TARGETS] = {60.0, 70.0};

/* The chooser's own sample count (schedule.c), so that a prefix measured
 * here has the PSNR it measured. */
#define SAMPLES 50000

static void write_with(const WssCoded *c, int ls, int ts, uint8_t **b, size_t *len)
{
    WssWriteOptions o;
    wss_write_default_options(&o);
    o.level_shift = ls, o.tangent_shift = ts;
    char err[256] = "";
    CHECK(wss_stream_write_ex(c, &o, b, len, err, sizeof err) == 0, "%s", err);
}

int main(void)
{
    WssMesh m = {0};
    CHECK(wss_shape_make(WSS_SHAPE_TORUS, 1200, &m) == 0, "torus");
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = 3;
    WssCoded c;
    char err[256] = "";
    if (wss_encode(&m, &s, &c, NULL, err, sizeof err)) {
        fprintf(stderr, "encode: %s\n", err);
        return 1;
    }

    /* The default pair against a clearly worse one (and, in a second call,
     * a close one). */
    static const int pairs[][2] = {{0, 8}};
    static const int pairs2[][2] = {{1, 3}};
    WssWriteOptions o;
    wss_write_default_options(&o);
    WssScheduleChoice ch, ch2;
    CHECK(wss_choose_schedule(&m, &c, pairs, 1, &o, &ch, err, sizeof err) == 0, "%s", err);
    CHECK(ch.candidates == 2, "%d pairs measured", ch.candidates);
    CHECK(ch.pair[0][0] == 1 && ch.pair[0][1] == 4, "the caller's pair first");
    CHECK(o.level_shift == ch.level_shift && o.tangent_shift == ch.tangent_shift, "options set");

    /* Brackets, measured here. */
    for (int i = 0; i < ch.candidates; i++) {
        uint8_t *b = NULL;
        size_t len = 0;
        write_with(&c, ch.pair[i][0], ch.pair[i][1], &b, &len);
        for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++) {
            const double x = ch.pair_bytes[i][t];
            CHECK(isfinite(x) && x > 0 && x <= (double)len, "pair %d target %d: %g bytes", i, t, x);
            if (!(isfinite(x) && x > 0 && x <= (double)len))
                continue;
            const size_t hi = (size_t)ceil(x * 1.08) < len ? (size_t)ceil(x * 1.08) : len;
            CHECK(wss_prefix_psnr(&m, b, hi, SAMPLES) >= target[t], "pair (%d, %d): %zu bytes below %.0f dB",
                  ch.pair[i][0], ch.pair[i][1], hi, target[t]);
            const size_t lo = (size_t)floor(x / 1.08);
            CHECK(wss_prefix_psnr(&m, b, lo, SAMPLES) < target[t], "pair (%d, %d): %zu bytes already at %.0f dB",
                  ch.pair[i][0], ch.pair[i][1], lo, target[t]);
        }
        free(b);
    }

    /* The choice: the cheapest of those no worse than the caller's pair. */
    int best = 0;
    double cost = log(ch.pair_bytes[0][0]) + log(ch.pair_bytes[0][1]);
    for (int i = 1; i < ch.candidates; i++) {
        if (!(ch.pair_bytes[i][0] <= ch.pair_bytes[0][0] && ch.pair_bytes[i][1] <= ch.pair_bytes[0][1]))
            continue;
        const double ci = log(ch.pair_bytes[i][0]) + log(ch.pair_bytes[i][1]);
        if (ci < cost)
            best = i, cost = ci;
    }
    CHECK(ch.level_shift == ch.pair[best][0] && ch.tangent_shift == ch.pair[best][1],
          "chose (%d, %d), the cheapest is (%d, %d)", ch.level_shift, ch.tangent_shift,
          ch.pair[best][0], ch.pair[best][1]);
    CHECK(!(ch.level_shift == 0 && ch.tangent_shift == 8), "the late tangents chosen");
    CHECK(ch.pair_bytes[1][1] > ch.pair_bytes[0][1], "tangents 8 layers late cost no more at 70 dB");
    printf("bytes at 60 / 70 dB: (1, 4) %.0f / %.0f, (0, 8) %.0f / %.0f; chosen (%d, %d), %d "
           "prefixes measured\n",
           ch.pair_bytes[0][0], ch.pair_bytes[0][1], ch.pair_bytes[1][0], ch.pair_bytes[1][1],
           ch.level_shift, ch.tangent_shift, ch.evals);

    /* Deterministic: the caller's pair measures the same in a second call,
     * whose choice follows the same rule. */
    WssWriteOptions o2;
    wss_write_default_options(&o2);
    CHECK(wss_choose_schedule(&m, &c, pairs2, 1, &o2, &ch2, err, sizeof err) == 0, "%s", err);
    CHECK(ch2.candidates == 2, "%d pairs measured", ch2.candidates);
    for (int t = 0; t < WSS_SCHEDULE_TARGETS; t++)
        CHECK(ch2.pair_bytes[0][t] == ch.pair_bytes[0][t], "the default pair, target %d", t);
    const int better = ch2.pair_bytes[1][0] <= ch2.pair_bytes[0][0] &&
                       ch2.pair_bytes[1][1] <= ch2.pair_bytes[0][1] &&
                       log(ch2.pair_bytes[1][0]) + log(ch2.pair_bytes[1][1]) <
                           log(ch2.pair_bytes[0][0]) + log(ch2.pair_bytes[0][1]);
    CHECK(ch2.level_shift == (better ? 1 : 1) && ch2.tangent_shift == (better ? 3 : 4),
          "second choice (%d, %d)", ch2.level_shift, ch2.tangent_shift);

    /* The same coefficients: the whole streams decode to the same mesh. */
    uint8_t *a = NULL, *b = NULL;
    size_t la = 0, lb = 0;
    write_with(&c, 1, 4, &a, &la);
    write_with(&c, ch.level_shift, ch.tangent_shift, &b, &lb);
    WssCoded da, db;
    int ta = 0, tb = 0;
    CHECK(wss_stream_read(a, la, &da, &ta, NULL, 0) == 0 && !ta, "default stream");
    CHECK(wss_stream_read(b, lb, &db, &tb, NULL, 0) == 0 && !tb, "chosen stream");
    WssStreamInfo info;
    CHECK(wss_stream_info(a, la, &info, NULL, 0) == 0, "info");
    int same = da.levels == db.levels && da.nbv == db.nbv && da.levels == 3;
    for (int j = 1; same && j <= da.levels; j++)
        same = !memcmp(da.coeff[j], db.coeff[j], 3 * sizeof(int32_t) * (size_t)info.nv[j]);
    CHECK(same, "the coefficients differ");
    wss_coded_free(&da);
    wss_coded_free(&db);
    free(a);
    free(b);

    /* Bad arguments. */
    CHECK(wss_choose_schedule(&m, &c, NULL, 3, &o2, NULL, NULL, 0) == WSS_ERR_INVAL, "pairs NULL");
    CHECK(wss_choose_schedule(NULL, &c, NULL, 0, &o2, NULL, NULL, 0) == WSS_ERR_INVAL, "no mesh");

    wss_coded_free(&c);
    wss_mesh_free(&m);
    return failures != 0;
}
