/* Online refinement of Equation 1's constants (control/model_online.c) on
 * synthetic frames: workloads drawn by a fixed pseudo-random sequence, their
 * "measured" time computed from known true constants (the prior's times
 * known factors) with a bounded relative noise. Checks: with no update the
 * prediction is wss_model_frame_ms's (several objects, mixed modes, both
 * lighting paths, with and without a fast-path constant); a few frames keep
 * the factors near the prior and leave unexcited constants at it; the
 * factors converge to the true ones and the predictions to the noise; hostile
 * measurements never make a constant negative; after an abrupt change of
 * workload (another mode and triangle size) the prediction is no worse than
 * the prior's and recovers; the residual's persistence follows a device
 * whose speed changes in episodes (the same workload slower for tens of
 * frames) and carries nothing over for independent noise, and, told the
 * prediction each frame was chosen with, an estimator's lasting bias; an
 * outlier frame's residual (a preempted frame, a workload the model
 * over-prices) is not carried to the next. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_control.h"

static uint64_t rng = 88172645463325252ull;
static double urand(void) /* [0, 1), xorshift64 */
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
static double uni(double a, double b) { return a + (b - a) * urand(); }

static void set(WssConstant *c, double v) { memset(c, 0, sizeof *c), c->value = v; }

/* Constants of the order the desktop profile has (ms per unit). */
static void prior_profile(WssDeviceProfile *p)
{
    memset(p, 0, sizeof *p);
    p->version = WSS_DEVICE_PROFILE_VERSION;
    p->width = 640, p->height = 480;
    p->scale = 1.0;
    p->pshaded = 0.5;
    set(&p->tfixed, 0.4);
    set(&p->tmp, 2.0e-5);
    set(&p->tvl, 1.5e-5);
    set(&p->tl, 1.0e-5);
    set(&p->tvl1, 1.2e-5);
    for (int m = WSS_MODE_SMOOTH; m <= WSS_MODE_TEX_PERSP; m++) {
        p->have_mode[m] = 1;
        double k = m == WSS_MODE_SMOOTH ? 1.0 : 1.6;
        set(&p->trf[m], 3.0e-5 * k);
        set(&p->trd[m], 6.0e-5 * k);
        set(&p->trs[m], 1.0e-5 * k);
        set(&p->trn[m], 2.0e-5 * k);
        set(&p->trp[m], 3.0e-6 * k);
    }
}

static const double true_factor[10] = { 1.25, 0.8, 1.3, 0.7, 1.15, /* shared */
                                        1.2, 0.75, 1.35, 0.85, 1.1 /* per mode */ };

static void truth_profile(const WssDeviceProfile *prior, WssDeviceProfile *t)
{
    *t = *prior;
    t->tfixed.value *= true_factor[0];
    t->tmp.value *= true_factor[1];
    t->tvl.value *= true_factor[2];
    t->tl.value *= true_factor[3];
    t->tvl1.value *= true_factor[4];
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        t->trf[m].value *= true_factor[5];
        t->trd[m].value *= true_factor[6];
        t->trs[m].value *= true_factor[7];
        t->trn[m].value *= true_factor[8];
        t->trp[m].value *= true_factor[9];
    }
}

/* One object's workload: small triangles (fine mesh from afar; big = 0) or
 * large ones (few triangles, many pixels per triangle). */
static void workload(WssWorkload *w, WssModelMode mode, int big)
{
    memset(w, 0, sizeof *w);
    w->mode = mode;
    w->V = big ? uni(200, 3000) : uni(5e3, 2e5);
    w->F = 2 * w->V;
    w->Vc = uni(0, 0.05) * w->V;
    w->Fc = 2 * w->Vc;
    w->pclipped = uni(0, 0.4);
    w->pculled = uni(0.35, 0.65);
    double setup = (1 - w->pculled) * (w->F + w->Fc);
    w->Fd = uni(0.1, 1.0) * setup;
    w->S = setup * (big ? uni(20, 200) : uni(1, 4));
    w->Sd = uni(0.3, 1.0) * w->S;
    w->P = big ? uni(5e4, 3e5) : setup * uni(0.5, 6);
    w->L = (double)(int)uni(0, 3);
    w->pshaded = uni(0.3, 0.7);
    w->light_fast = w->L == 1 && urand() < 0.5 ? 1.0 : 0.0;
}

static double measured(const WssDeviceProfile *truth, const WssWorkload *w, int n, double noise)
{
    return wss_model_frame_ms(truth, w, n) * (1 + uni(-noise, noise));
}

static double factor_of(const WssModelOnline *o, int j, WssModelMode m)
{
    return j < WSS_ONLINE_SHARED ? o->factor[j]
                                 : o->factor[WSS_ONLINE_SHARED + WSS_ONLINE_PER_MODE * m +
                                             (j - WSS_ONLINE_SHARED)];
}

static void test_no_update_is_the_model(void)
{
    WssDeviceProfile p;
    prior_profile(&p);
    p.scale = 1.3;
    for (int variant = 0; variant < 2; variant++) {
        if (variant)
            p.tvl1.value = 0; /* a profile without the fast path's constant */
        WssModelOnline o;
        wss_model_online_init(&o, &p);
        for (int k = 0; k < 50; k++) {
            WssWorkload w[3];
            for (int i = 0; i < 3; i++)
                workload(&w[i], urand() < 0.5 ? WSS_MODE_SMOOTH : WSS_MODE_TEX_PERSP, k & 1);
            w[2].rejected = k % 5 == 0;
            double a = wss_model_online_predict(&o, w, 3), b = wss_model_frame_ms(&p, w, 3);
            CHECK(fabs(a - b) <= 1e-12 * b, "variant %d frame %d: %.15g != %.15g", variant, k, a,
                  b);
        }
    }
}

static void test_prior_with_few_frames(void)
{
    WssDeviceProfile p, t;
    prior_profile(&p);
    truth_profile(&p, &t);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    for (int k = 0; k < 3; k++) {
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, 0);
        wss_model_online_update(&o, &w, 1, measured(&t, &w, 1, 0.01));
    }
    /* three frames cannot identify ten constants: the ridge keeps every
     * factor near 1 (the true ones lie in 0.7..1.35) */
    for (int j = 0; j < WSS_ONLINE_PARAMS; j++)
        CHECK(o.factor[j] >= 0.5 && o.factor[j] <= 1.5, "factor %d = %g after 3 frames", j,
              o.factor[j]);
    /* constants no frame used stay exactly at the prior */
    for (int j = 0; j < WSS_ONLINE_PER_MODE; j++)
        CHECK(factor_of(&o, WSS_ONLINE_SHARED + j, WSS_MODE_TEX_PERSP) == 1.0,
              "tex-persp factor %d moved to %g without a textured frame", j,
              factor_of(&o, WSS_ONLINE_SHARED + j, WSS_MODE_TEX_PERSP));
    CHECK(factor_of(&o, WSS_ONLINE_SHARED, WSS_MODE_FLAT) == 1.0, "flat TRF moved");
}

static void test_converges(void)
{
    WssDeviceProfile p, t;
    prior_profile(&p);
    truth_profile(&p, &t);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    /* a long memory (200 frames) and a weak pull towards the prior: the
     * constants of one mode are nearly collinear over such frames (all grow
     * with the triangle count), so the default pull keeps them partly at the
     * prior along those directions */
    o.lambda = 0.995;
    o.rho = 0.005;
    const double noise = 0.005;
    for (int k = 0; k < 3000; k++) {
        WssWorkload w[2];
        int n = 1 + (k % 3 == 0);
        for (int i = 0; i < n; i++)
            workload(&w[i], (k + i) & 1 ? WSS_MODE_TEX_PERSP : WSS_MODE_SMOOTH, (k / 2 + i) & 1);
        wss_model_online_update(&o, w, n, measured(&t, w, n, noise));
    }
    /* predictions of fresh frames: within a few times the noise (the
     * residual bias of the constants the frames excite least) */
    double sum = 0, max = 0, prior_sum = 0;
    for (int k = 0; k < 200; k++) {
        WssWorkload w;
        workload(&w, k & 1 ? WSS_MODE_TEX_PERSP : WSS_MODE_SMOOTH, (k / 2) & 1);
        double y = wss_model_frame_ms(&t, &w, 1);
        double e = fabs(wss_model_online_predict(&o, &w, 1) - y) / y;
        sum += e, max = e > max ? e : max;
        prior_sum += fabs(wss_model_frame_ms(&p, &w, 1) - y) / y;
    }
    CHECK(sum / 200 <= 2 * noise, "mean error %.4f after refinement (noise %.4f)", sum / 200,
          noise);
    CHECK(max <= 5 * noise, "max error %.4f after refinement", max);
    CHECK(prior_sum / 200 >= 0.05, "the synthetic truth is too close to the prior (%.4f)",
          prior_sum / 200);
    /* the constants that carry most of these frames' time: Tfixed, TRF, TRS,
     * TRP, in both modes */
    static const int big[4] = { 0, WSS_ONLINE_SHARED + 0, WSS_ONLINE_SHARED + 2,
                                WSS_ONLINE_SHARED + 4 };
    for (int m = WSS_MODE_SMOOTH; m <= WSS_MODE_TEX_PERSP; m++)
        for (int i = 0; i < 4; i++) {
            int j = big[i];
            double f = factor_of(&o, j, (WssModelMode)m);
            double want = true_factor[j]; /* per-mode j index the same table */
            CHECK(fabs(f - want) <= 0.05 * want, "mode %d constant %d: factor %.4f, true %.4f", m,
                  j, f, want);
        }
}

static void test_never_negative(void)
{
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    o.lambda = 0.9; /* short memory: hostile frames dominate quickly */
    for (int k = 0; k < 400; k++) {
        WssWorkload w;
        workload(&w, k & 1 ? WSS_MODE_TEX_PERSP : WSS_MODE_SMOOTH, (k / 3) & 1);
        /* times unrelated to the workload, from 5% to 4x the prior's */
        double y = wss_model_frame_ms(&p, &w, 1) * (k % 7 == 0 ? 4.0 : uni(0.05, 1.0));
        wss_model_online_update(&o, &w, 1, y);
        for (int j = 0; j < WSS_ONLINE_PARAMS; j++)
            CHECK(o.factor[j] >= 0 && isfinite(o.factor[j]), "frame %d: factor %d = %g", k, j,
                  o.factor[j]);
        WssDeviceProfile q;
        wss_model_online_profile(&o, &q);
        CHECK(q.trf[WSS_MODE_SMOOTH].value >= 0 && q.trp[WSS_MODE_TEX_PERSP].value >= 0 &&
                  q.tmp.value >= 0 && q.tfixed.value >= 0,
              "frame %d: a negative constant", k);
        CHECK(wss_model_online_predict(&o, &w, 1) >= 0, "frame %d: negative time", k);
    }
    /* bad measurements are ignored */
    WssModelOnline before = o;
    WssWorkload w;
    workload(&w, WSS_MODE_SMOOTH, 0);
    wss_model_online_update(&o, &w, 1, 0.0);
    wss_model_online_update(&o, &w, 1, -1.0);
    wss_model_online_update(&o, &w, 1, NAN);
    CHECK(!memcmp(before.factor, o.factor, sizeof o.factor) && before.frames == o.frames,
          "a non-positive or NaN time changed the state");
}

static void test_abrupt_change(void)
{
    WssDeviceProfile p, t;
    prior_profile(&p);
    truth_profile(&p, &t);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    /* a scene of one fine smooth object seen from afar ... */
    for (int k = 0; k < 300; k++) {
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, 0);
        wss_model_online_update(&o, &w, 1, measured(&t, &w, 1, 0.01));
    }
    /* ... then a coarse textured object close up joins it */
    double worst_gain = -1e9, last = 0;
    for (int k = 0; k < 150; k++) {
        WssWorkload w[2];
        workload(&w[0], WSS_MODE_SMOOTH, 0);
        workload(&w[1], WSS_MODE_TEX_PERSP, 1);
        double y = wss_model_frame_ms(&t, w, 2);
        double e = fabs(wss_model_online_predict(&o, w, 2) - y) / y;
        double e0 = fabs(wss_model_frame_ms(&p, w, 2) - y) / y;
        CHECK(e <= 0.5, "frame %d after the change: error %.3f", k, e);
        if (k < 5)
            worst_gain = e - e0 > worst_gain ? e - e0 : worst_gain;
        last = e;
        wss_model_online_update(&o, w, 2, y * (1 + uni(-0.01, 0.01)));
    }
    /* right after the change the refined constants are at least about as
     * good as the prior's (the new object's mode was never refined, the
     * shared constants were) */
    CHECK(worst_gain <= 0.01, "first frames after the change: %.3f worse than the prior",
          worst_gain);
    CHECK(last <= 0.03, "150 frames after the change: error %.3f", last);
}

/* Mean relative error over frames 2..block-1 of each speed episode, and the
 * gain at the end, with the residual's persistence on or off. The truth is
 * the prior itself run 1.3x slower in every other episode of `block`
 * frames, plus independent noise of +-noise. */
static double episodes(int persist, int block, double noise, double *gain)
{
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    o.persist = persist;
    rng = 1234567u;
    double sum = 0;
    int cnt = 0;
    for (int k = 0; k < 20 * block; k++) {
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, (k / 3) & 1);
        double speed = (k / block) & 1 ? 1.3 : 1.0;
        double y = speed * measured(&p, &w, 1, noise);
        double e = fabs(wss_model_online_predict(&o, &w, 1) - y) / y;
        if (k >= 4 * block && k % block >= 2)
            sum += e, cnt++;
        wss_model_online_update(&o, &w, 1, y);
    }
    *gain = o.gain;
    return sum / cnt;
}

static void test_persistence(void)
{
    double g_on, g_off, g_iid;
    double on = episodes(1, 20, 0.002, &g_on), off = episodes(0, 20, 0.002, &g_off);
    /* episodes of 20 frames: the residual lasts, the gain learns it */
    CHECK(g_on >= 0.7, "gain %.3f over lasting episodes", g_on);
    CHECK(on <= 0.5 * off, "within episodes: error %.4f with persistence, %.4f without", on,
          off);
    CHECK(on <= 0.04, "within episodes: error %.4f with persistence", on);
    /* one frame per episode (the speed alternates every frame): the
     * residual's autocorrelation is negative, nothing is carried over */
    episodes(1, 1, 0.002, &g_iid);
    CHECK(g_iid <= 0.05, "gain %.3f for alternating frames", g_iid);
    /* independent noise only: the gain stays small */
    double g_noise;
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    rng = 99u;
    for (int k = 0; k < 500; k++) {
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, k & 1);
        wss_model_online_update(&o, &w, 1, measured(&p, &w, 1, 0.05));
    }
    g_noise = o.gain;
    CHECK(g_noise <= 0.3, "gain %.3f for independent noise", g_noise);
    /* the refined profile carries the same factor: frame_ms of it is predict */
    WssDeviceProfile q;
    wss_model_online_profile(&o, &q);
    WssWorkload w;
    workload(&w, WSS_MODE_SMOOTH, 0);
    double a = wss_model_frame_ms(&q, &w, 1), b = wss_model_online_predict(&o, &w, 1);
    CHECK(fabs(a - b) <= 1e-12 * b, "profile %.15g, predict %.15g", a, b);
}

/* An estimator that under-estimates one term for a while (the spans, by 25%,
 * over stretches of 30 frames): the constants are refined from the counts
 * and cannot see it; told the prediction the frames were chosen with, the
 * persistence carries that bias to the next frame. */
static double estimator_bias(int told)
{
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    rng = 4242u;
    double sum = 0;
    int cnt = 0;
    for (int k = 0; k < 600; k++) {
        WssWorkload w, est;
        workload(&w, WSS_MODE_SMOOTH, 1);
        est = w;
        if ((k / 30) & 1)
            est.S *= 0.75, est.Sd *= 0.75;
        double pred = wss_model_online_predict(&o, &est, 1);
        double y = measured(&p, &w, 1, 0.002);
        if (k >= 120 && k % 30 >= 2)
            sum += fabs(pred - y) / y, cnt++;
        if (told)
            wss_model_online_update_predicted(&o, &w, 1, y, pred);
        else
            wss_model_online_update(&o, &w, 1, y);
    }
    return sum / cnt;
}

static void test_estimator_bias(void)
{
    double plain = estimator_bias(0), told = estimator_bias(1);
    CHECK(told <= 0.5 * plain, "estimator bias: error %.4f told the prediction, %.4f not", told,
          plain);
    /* predicted_ms <= 0 is the plain update */
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline a, b;
    wss_model_online_init(&a, &p);
    wss_model_online_init(&b, &p);
    for (int k = 0; k < 20; k++) {
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, k & 1);
        double y = measured(&p, &w, 1, 0.05);
        wss_model_online_update(&a, &w, 1, y);
        wss_model_online_update_predicted(&b, &w, 1, y, 0.0);
    }
    CHECK(!memcmp(a.factor, b.factor, sizeof a.factor) && a.gain == b.gain && a.resid == b.resid,
          "update_predicted with no prediction differs from update");
}

/* Outlier frames (WssModelOnline.outliers): speed episodes as in
 * test_persistence, and in the middle of each slow episode one frame of
 * another class (large triangles instead of small) that takes 0.7 of what the
 * model prices (a workload the model over-prices), or one frame preempted
 * (three times its time). The frame after it is predicted with the episode's
 * residual when the outlier is skipped, with the outlier's when not. */
static double after_outliers(int skip, int spike, double *gain)
{
    WssDeviceProfile p;
    prior_profile(&p);
    WssModelOnline o;
    wss_model_online_init(&o, &p);
    o.outliers = skip;
    rng = 777u;
    double sum = 0;
    int cnt = 0;
    for (int k = 0; k < 400; k++) {
        int slow = (k / 20) & 1, odd = slow && k % 20 == 10;
        WssWorkload w;
        workload(&w, WSS_MODE_SMOOTH, odd && !spike);
        double y = (slow ? 1.3 : 1.0) * measured(&p, &w, 1, 0.002);
        if (odd)
            y *= spike ? 3.0 : 0.7;
        double e = fabs(wss_model_online_predict(&o, &w, 1) - y) / y;
        if (k >= 80 && slow && k % 20 == 11)
            sum += e, cnt++;
        wss_model_online_update(&o, &w, 1, y);
    }
    *gain = o.gain;
    return sum / cnt;
}

static void test_outliers(void)
{
    for (int spike = 0; spike < 2; spike++) {
        double g_skip, g_keep;
        double skip = after_outliers(1, spike, &g_skip), keep = after_outliers(0, spike, &g_keep);
        const char *what = spike ? "a preempted frame" : "a frame of another class";
        CHECK(skip <= 0.5 * keep, "after %s: error %.4f skipped, %.4f carried", what, skip,
              keep);
        CHECK(skip <= 0.05, "after %s: error %.4f skipped", what, skip);
        CHECK(g_skip >= 0.7, "after %s: the gain fell to %.3f", what, g_skip);
    }
}

int main(void)
{
    test_no_update_is_the_model();
    test_prior_with_few_frames();
    test_converges();
    test_never_negative();
    test_abrupt_change();
    test_persistence();
    test_estimator_bias();
    test_outliers();
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
