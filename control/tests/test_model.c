/* Fits recover known coefficients (and drop a planted outlier), Equation 1
 * gives its analytic value for hand-made workloads, a frame adds Tfixed once,
 * and a device profile survives a write and a read. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../tools/check.h"
#include "wss_control.h"

static void test_fit(void)
{
    /* y = 0.5 + 2 x1 + 3 x2 with a deterministic +-1% ripple, one sample 50% off */
    enum { N = 40 };
    double X[3 * N], y[N];
    for (int i = 0; i < N; i++) {
        double x1 = 1 + i, x2 = (i * 7) % 11;
        X[3 * i] = 1, X[3 * i + 1] = x1, X[3 * i + 2] = x2;
        y[i] = (0.5 + 2 * x1 + 3 * x2) * (1 + 0.01 * ((i % 3) - 1));
    }
    y[17] *= 1.5;
    WssFit f;
    CHECK(wss_fit_linear(N, 3, X, y, y, 4.0, &f) == 0);
    CHECK(f.used == N - 1);
    CHECK(fabs(f.coef[1] - 2) < 0.05 && fabs(f.coef[2] - 3) < 0.1);
    CHECK(f.r2 > 0.99 && f.resid_max < 0.03);
    CHECK(f.se[1] > 0 && fabs(f.coef[1]) > 3 * f.se[1]);
    /* without rejection the outlier stays and the residuals show it */
    WssFit g;
    CHECK(wss_fit_linear(N, 3, X, y, y, 0, &g) == 0);
    CHECK(g.used == N && g.resid_max > 0.2);
    /* collinear regressors are refused */
    for (int i = 0; i < N; i++)
        X[3 * i + 2] = 2 * X[3 * i + 1];
    CHECK(wss_fit_linear(N, 3, X, y, NULL, 0, &g) == WSS_ERR_INVAL);
    double v[5] = { 5, 1, 4, 2, 3 };
    CHECK(wss_median(v, 5) == 3);
    double u[4] = { 4, 1, 3, 2 };
    CHECK(wss_median(u, 4) == 2.5);
}

/* The fit with coefficients held >= 0: a coefficient the data make
 * negative is held at 0 and the others refitted; one that is positive is
 * left as the plain fit has it; none of the constrained ones is ever
 * negative, whatever the data. */
static void test_fit_nonneg(void)
{
    enum { N = 30 };
    double X[3 * N], y[N], X2[2 * N];
    for (int i = 0; i < N; i++) {
        double a = 1 + i, b = 1 + (i * 7) % 13;
        X[3 * i] = a, X[3 * i + 1] = b, X[3 * i + 2] = a + 0.5 * b + (i % 4);
        /* y = -1 a + 2 b + 3 c with a small deterministic ripple */
        y[i] = (-1 * a + 2 * b + 3 * X[3 * i + 2]) * (1 + 0.002 * ((i % 3) - 1));
        X2[2 * i] = b, X2[2 * i + 1] = X[3 * i + 2];
    }
    WssFit u, f, g;
    CHECK(wss_fit_linear(N, 3, X, y, y, 0, &u) == 0 && u.coef[0] < -0.5 && u.zeroed == 0);
    /* unconstrained coefficients are left alone */
    CHECK(wss_fit_nonneg(N, 3, X, y, y, 0, 0u, &f) == 0 && f.zeroed == 0);
    CHECK(f.coef[0] == u.coef[0] && f.coef[2] == u.coef[2]);
    /* the first held at 0: the fit of the other two columns alone */
    CHECK(wss_fit_nonneg(N, 3, X, y, y, 0, 7u, &f) == 0);
    CHECK(f.zeroed == 1u && f.coef[0] == 0.0 && f.se[0] == u.se[0] && f.k == 3);
    CHECK(wss_fit_linear(N, 2, X2, y, y, 0, &g) == 0);
    CHECK(fabs(f.coef[1] - g.coef[0]) <= 1e-12 * fabs(g.coef[0]));
    CHECK(fabs(f.coef[2] - g.coef[1]) <= 1e-12 * fabs(g.coef[1]));
    CHECK(f.r2 == g.r2 && f.coef[1] >= 0 && f.coef[2] >= 0);
    /* positive data: the same as the plain fit */
    for (int i = 0; i < N; i++)
        y[i] = 1 * X[3 * i] + 2 * X[3 * i + 1] + 3 * X[3 * i + 2];
    CHECK(wss_fit_linear(N, 3, X, y, y, 4.0, &u) == 0);
    CHECK(wss_fit_nonneg(N, 3, X, y, y, 4.0, 7u, &f) == 0 && f.zeroed == 0);
    CHECK(f.coef[0] == u.coef[0] && f.coef[1] == u.coef[1] && f.coef[2] == u.coef[2]);
    /* hostile data (pseudo-random signs and sizes): never a negative
     * constrained coefficient */
    uint64_t st = 12345;
    for (int t = 0; t < 200; t++) {
        for (int i = 0; i < N; i++) {
            for (int j = 0; j < 3; j++) {
                st = st * 6364136223846793005ull + 1442695040888963407ull;
                X[3 * i + j] = 1 + (double)(st >> 40) / (1 << 20);
            }
            st = st * 6364136223846793005ull + 1442695040888963407ull;
            y[i] = 1 + (double)(st >> 40) / (1 << 18);
        }
        int rc = wss_fit_nonneg(N, 3, X, y, y, 4.0, 7u, &f);
        CHECK(rc == 0 || rc == WSS_ERR_INVAL);
        for (int j = 0; rc == 0 && j < 3; j++)
            CHECK(f.coef[j] >= 0 && isfinite(f.coef[j]) && (f.coef[j] == 0) == !!(f.zeroed >> j & 1u));
    }
}

static void make_profile(WssDeviceProfile *p)
{
    memset(p, 0, sizeof *p);
    p->version = WSS_DEVICE_PROFILE_VERSION;
    p->profile = WSS_PROFILE_DESKTOP;
    p->width = 640, p->height = 480;
    snprintf(p->host, sizeof p->host, "testhost");
    snprintf(p->build, sizeof p->build, "%s", wss_profile_build_id());
    snprintf(p->date, sizeof p->date, "2024-01-01T00:00:00Z");
    p->runs = 4, p->frames = 100, p->seconds = 1.5, p->pshaded = 0.5, p->scale = 1.0;
    p->reference = 1.234567;
    p->tfixed.value = 0.05, p->tmp.value = 5e-6, p->tvl.value = 15e-6, p->tl.value = 2e-6;
    p->have_mode[WSS_MODE_SMOOTH] = 1;
    p->trf[WSS_MODE_SMOOTH].value = 5e-6;
    p->trs[WSS_MODE_SMOOTH].value = 20e-6;
    p->trp[WSS_MODE_SMOOTH].value = 1e-6;
    p->trd[WSS_MODE_SMOOTH].value = 3e-6;
    p->trn[WSS_MODE_SMOOTH].value = 2e-6;
    p->tvl1.value = 8e-6;
    p->tmp.se = 1e-7, p->tmp.r2 = 0.999, p->tmp.n = 8, p->tmp.used = 7;
}

static void test_model(void)
{
    WssDeviceProfile p;
    make_profile(&p);
    WssWorkload w = { 0 };
    w.mode = WSS_MODE_SMOOTH;
    w.V = 1000, w.F = 2000, w.Vc = 10, w.Fc = 4, w.pclipped = 0.1, w.pculled = 0.5;
    w.S = 3000, w.P = 20000, w.L = 1, w.pshaded = 0.5;
    double want = 1010 * 5e-6 + 0.9 * 1000 * (0.5 * 2e-6 + 15e-6) + 0.5 * 2004 * 5e-6 +
                  3000 * 20e-6 + 20000 * 1e-6;
    CHECK(fabs(wss_model_object_ms(&p, &w) - want) < 1e-12);
    WssWorkload two[2] = { w, w };
    two[1].rejected = 1;
    CHECK(fabs(wss_model_frame_ms(&p, two, 2) - (0.05 + want)) < 1e-12);
    p.scale = 2;
    CHECK(fabs(wss_model_frame_ms(&p, two, 1) - 2 * (0.05 + want)) < 1e-12);
    CHECK(fabs(wss_model_frame_ms(&p, NULL, 0) - 0.1) < 1e-12);

    /* the counters' workload: pculled counts all that is not set up */
    WssRenderCounters k = { 0 };
    k.objects = 1, k.V = 100, k.F = 200, k.clipped = 25, k.Fc = 2, k.setup = 101;
    k.light_evals = 75, k.light_hits = 30;
    WssRenderSettings s;
    wss_render_default_settings(&s);
    wss_workload_from_counters(&k, &s, &w);
    CHECK(w.pclipped == 0.25 && fabs(w.pculled - 0.5) < 1e-12 && w.L == 1);
    CHECK(fabs(w.pshaded - 0.4) < 1e-12 && w.mode == WSS_MODE_SMOOTH && !w.rejected);
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        wss_model_mode_apply(m, &s);
        CHECK(wss_model_mode(&s) == (WssModelMode)m);
    }
    CHECK(!wss_model_mode_supported(WSS_PROFILE_MOBILE, WSS_MODE_TEX_PERSP_BILINEAR));
    k.drawn = 80, k.spans_drawn = 300, k.lit = 75, k.lit_fast = 75;
    wss_workload_from_counters(&k, &s, &w);
    CHECK(w.Fd == 80 && w.Sd == 300 && w.light_fast == 1.0);
}

/* The terms beyond the paper: the fast lighting path replaces TVL + L
 * pshaded TL by TVL1; drawn triangles and spans with pixels add TRD, TRN. */
static void test_model_terms(void)
{
    WssDeviceProfile p;
    make_profile(&p);
    p.tvl1.value = 9e-6;
    p.trd[WSS_MODE_SMOOTH].value = 30e-6;
    p.trn[WSS_MODE_SMOOTH].value = 4e-6;
    WssWorkload w = { 0 };
    w.mode = WSS_MODE_SMOOTH;
    w.V = 1000, w.F = 2000, w.pclipped = 0.2, w.pculled = 0.5, w.L = 1, w.pshaded = 0.5;
    w.S = 3000, w.P = 20000, w.Fd = 700, w.Sd = 2500;
    double tri = 0.5 * 2000 * 5e-6 + 700 * 30e-6 + 3000 * 20e-6 + 2500 * 4e-6 + 20000 * 1e-6;
    double general = 0.8 * 1000 * (0.5 * 2e-6 + 15e-6), fast = 0.8 * 1000 * 9e-6;
    CHECK(fabs(wss_model_object_ms(&p, &w) - (1000 * 5e-6 + general + tri)) < 1e-12);
    w.light_fast = 1;
    CHECK(fabs(wss_model_object_ms(&p, &w) - (1000 * 5e-6 + fast + tri)) < 1e-12);
    w.light_fast = 0.25;
    CHECK(fabs(wss_model_object_ms(&p, &w) -
               (1000 * 5e-6 + 0.25 * fast + 0.75 * general + tri)) < 1e-12);
    /* a profile without the fast path's constant charges the general path */
    p.tvl1.value = 0;
    w.light_fast = 1;
    CHECK(fabs(wss_model_object_ms(&p, &w) - (1000 * 5e-6 + general + tri)) < 1e-12);
}

/* The drift check's arithmetic: the median ratio of measured to predicted
 * over frames with a positive prediction. */
static void test_drift(void)
{
    const double meas[] = { 2.0, 3.0, 1.0, 8.0, 5.0, 1.0 };
    const double pred[] = { 1.0, 2.0, 1.0, 2.0, 0.0, -1.0 };
    /* ratios 2, 1.5, 1, 4 (the last two frames are skipped): median 1.75 */
    CHECK(fabs(wss_drift_scale(meas, pred, 6, 0) - 1.75) < 1e-15);
    CHECK(fabs(wss_drift_scale(meas, pred, 3, 0) - 1.5) < 1e-15);
    CHECK(wss_drift_scale(meas, pred + 4, 2, 0) == 0.0);
    CHECK(wss_drift_scale(meas, pred, 0, 0) == 0.0);
    /* the calibration's own ratio is divided out: a machine as fast as when
     * it was calibrated gets a scale of 1 */
    CHECK(fabs(wss_drift_scale(meas, pred, 6, 1.75) - 1.0) < 1e-15);
    CHECK(fabs(wss_drift_scale(meas, pred, 6, 1.25) - 1.4) < 1e-15);
    CHECK(fabs(wss_drift_scale(meas, pred, 6, -1) - 1.75) < 1e-15);
    CHECK(wss_drift_scale(meas, pred + 4, 2, 1.25) == 0.0);
    /* the check itself sets the scale it returns (its value is the machine's) */
    WssDeviceProfile p;
    make_profile(&p);
    p.tvl1.value = 9e-6;
    p.width = 160, p.height = 120;
    double ratio = 0;
    CHECK(wss_profile_drift_check(&p, 20, &ratio) == 0);
    CHECK(ratio > 0 && p.scale == ratio);
}

static void test_profile_file(void)
{
    WssDeviceProfile p, q;
    make_profile(&p);
    char path[256], err[512];
    snprintf(path, sizeof path, "/tmp/wss-test-profile-%ld.profile", (long)getpid());
    CHECK(wss_profile_write(path, &p, err, sizeof err) == 0);
    CHECK(wss_profile_read(path, &q, err, sizeof err) == 0);
    CHECK(q.width == 640 && q.height == 480 && q.profile == WSS_PROFILE_DESKTOP);
    CHECK(!strcmp(q.host, "testhost") && !strcmp(q.build, p.build));
    CHECK(fabs(q.tmp.value - p.tmp.value) < 1e-14 && q.tmp.n == 8 && q.tmp.used == 7);
    CHECK(q.have_mode[WSS_MODE_SMOOTH] && !q.have_mode[WSS_MODE_FLAT]);
    CHECK(fabs(q.trs[WSS_MODE_SMOOTH].value - 20e-6) < 1e-14);
    CHECK(fabs(q.trd[WSS_MODE_SMOOTH].value - p.trd[WSS_MODE_SMOOTH].value) < 1e-14);
    CHECK(fabs(q.trn[WSS_MODE_SMOOTH].value - p.trn[WSS_MODE_SMOOTH].value) < 1e-14);
    CHECK(fabs(q.tvl1.value - p.tvl1.value) < 1e-14);
    CHECK(q.reference == 1.234567 && q.scale == 1.0);
    /* a profile without the reference ratio is incomplete */
    FILE *fr = fopen(path, "r");
    char text[8192];
    size_t len = fread(text, 1, sizeof text - 1, fr);
    fclose(fr);
    text[len] = '\0';
    char *ref = strstr(text, "reference ");
    CHECK(ref != NULL);
    if (ref) {
        fr = fopen(path, "w");
        fwrite(text, 1, (size_t)(ref - text), fr);
        fputs(strchr(ref, '\n') + 1, fr);
        fclose(fr);
        CHECK(wss_profile_read(path, &q, err, sizeof err) == WSS_ERR_PARSE);
        CHECK(strstr(err, "reference") != NULL);
    }
    /* the previous versions (no reference ratio; before that no fast-path
     * and drawn terms) are refused */
    for (int v = 1; v <= 2; v++) {
        FILE *f0 = fopen(path, "w");
        fprintf(f0, "wss-device-profile %d\n", v);
        fclose(f0);
        CHECK(wss_profile_read(path, &q, err, sizeof err) == WSS_ERR_UNSUPPORTED);
    }
    /* a future version and a damaged file are refused with a message */
    FILE *f = fopen(path, "w");
    fprintf(f, "wss-device-profile 99\n");
    fclose(f);
    err[0] = 0;
    CHECK(wss_profile_read(path, &q, err, sizeof err) == WSS_ERR_UNSUPPORTED && err[0]);
    f = fopen(path, "w");
    fprintf(f, "wss-device-profile %d\nsize 640 480\ntmp 1 2 3\n", WSS_DEVICE_PROFILE_VERSION);
    fclose(f);
    CHECK(wss_profile_read(path, &q, err, sizeof err) == WSS_ERR_PARSE);
    remove(path);
    CHECK(wss_profile_read(path, &q, err, sizeof err) == WSS_ERR_IO);
    char cache[4200];
    CHECK(wss_profile_cache_path(WSS_PROFILE_MOBILE, 320, 240, cache, sizeof cache) == 0);
    CHECK(strstr(cache, "mobile-320x240.profile") != NULL);
    /* the format's version is in the cache's name */
    char want[32];
    snprintf(want, sizeof want, "/device%d-", WSS_DEVICE_PROFILE_VERSION);
    CHECK(strstr(cache, want) != NULL);
}

/* A small calibration runs through (its constants are this machine's: only
 * its structure is checked) and its profile survives a write and a read. */
static void test_calibrate_small(void)
{
    WssCalibrateSettings cs;
    wss_calibrate_default_settings(&cs);
    cs.max_triangles = 10000, cs.repeats = 1;
    cs.modes = 1u << WSS_MODE_SMOOTH;
    cs.width = 160, cs.height = 120;
    cs.terms = WSS_TERM_ALL;
    WssDeviceProfile p, q;
    char err[512], path[256];
    CHECK(wss_calibrate(&cs, &p, err, sizeof err) == 0);
    CHECK(p.runs == 4 && p.have_mode[WSS_MODE_SMOOTH] && !p.have_mode[WSS_MODE_FLAT]);
    CHECK(p.tvl1.n > 0 && p.trd[WSS_MODE_SMOOTH].n > 0 && p.trn[WSS_MODE_SMOOTH].n > 0);
    CHECK(isfinite(p.tmp.value) && isfinite(p.trp[WSS_MODE_SMOOTH].value) && p.scale == 1.0);
    /* the drift check's own ratio is measured and stored */
    CHECK(isfinite(p.reference) && p.reference > 0);
    /* the triangle constants are costs: never negative */
    CHECK(p.trf[WSS_MODE_SMOOTH].value >= 0 && p.trd[WSS_MODE_SMOOTH].value >= 0 &&
          p.trs[WSS_MODE_SMOOTH].value >= 0 && p.trn[WSS_MODE_SMOOTH].value >= 0 &&
          p.trp[WSS_MODE_SMOOTH].value >= 0);
    snprintf(path, sizeof path, "/tmp/wss-test-cal-%ld.profile", (long)getpid());
    CHECK(wss_profile_write(path, &p, err, sizeof err) == 0);
    CHECK(wss_profile_read(path, &q, err, sizeof err) == 0);
    CHECK(fabs(q.trd[WSS_MODE_SMOOTH].value - p.trd[WSS_MODE_SMOOTH].value) <=
          1e-8 * fabs(p.trd[WSS_MODE_SMOOTH].value));
    CHECK(fabs(q.reference - p.reference) <= 1e-6 * p.reference);
    remove(path);
    /* the paper's terms only (the default): the added constants stay 0 */
    wss_calibrate_default_settings(&cs);
    CHECK(cs.terms == 0);
    cs.max_triangles = 10000, cs.repeats = 1;
    cs.modes = 1u << WSS_MODE_SMOOTH;
    cs.width = 160, cs.height = 120;
    CHECK(wss_calibrate(&cs, &p, err, sizeof err) == 0);
    CHECK(p.tvl1.value == 0 && p.trd[WSS_MODE_SMOOTH].value == 0 &&
          p.trn[WSS_MODE_SMOOTH].value == 0);
}

int main(void)
{
    test_fit();
    test_fit_nonneg();
    test_model();
    test_model_terms();
    test_drift();
    test_profile_file();
    test_calibrate_small();
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
