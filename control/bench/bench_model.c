/* Equation 1 against measured frame times: for real meshes (and a torus),
 * levels 0-4, the tests' five views and an orbit with zoom (partly clipped
 * views among them), smooth and textured, desktop and mobile, the model's
 * time from the renderer's counters and from the base-mesh and exact
 * estimators, against the median of K frames (thread CPU time and wall
 * time), with the spread of the repeats. The profile is calibrated at the
 * start of the run (or read with --device FILE, one profile; then only its
 * renderer profile runs). --terms-sweep also calibrates the paper's terms
 * alone and the added terms one by one; --drift rescales every profile by
 * the drift check before each view (for a shared, loaded machine); --csv
 * writes every frame's counters and times. Beside the calibrated constants,
 * the same frames are predicted by constants refined online after each
 * earlier frame (wss_model_online_*, --lambda and --rho override its
 * forgetting factor and pull towards the prior), over all frames and over
 * the first frames after each change of object or mode. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "../tests/scenes.h"

static double clock_ms(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

typedef struct Err {
    double sum, max, sq;
    int n;
    double err[4096];
} Err;

static void add(Err *e, double x)
{
    x = fabs(x);
    e->sum += x, e->n++;
    e->max = x > e->max ? x : e->max;
    if (e->n <= 4096)
        e->err[e->n - 1] = x;
}

static double p95(Err *e)
{
    int n = e->n < 4096 ? e->n : 4096;
    if (!n)
        return 0;
    double *tmp = malloc((size_t)n * sizeof *tmp);
    memcpy(tmp, e->err, (size_t)n * sizeof *tmp);
    wss_median(tmp, n); /* sorts */
    double v = tmp[(int)(0.95 * (n - 1))];
    free(tmp);
    return v;
}

/* The views: the tests' five (two of them clip the sides, one the near plane)
 * and an orbit with zoom, as a user turns and approaches an object: azimuth
 * in steps of 47 degrees, elevation -25..50, distance 3 down to 0.45
 * diagonals (the last ones cut the sides), every third one shifted so that
 * the image's left border cuts it. */
#define NORBIT 12
static ScView views[SC_NVIEWS + NORBIT];
static char view_names[NORBIT][48];
static int nviews;

static void make_views(void)
{
    for (int i = 0; i < SC_NVIEWS; i++)
        views[nviews++] = sc_views[i];
    for (int i = 0; i < NORBIT; i++) {
        ScView v;
        v.az = fmod(15.0 + 47.0 * i, 360.0);
        v.el = -25.0 + 75.0 * ((i * 5) % NORBIT) / (NORBIT - 1);
        v.dist = 3.0 * pow(0.45 / 3.0, (double)i / (NORBIT - 1));
        v.shift = i % 3 == 2 ? 0.35 : 0.0;
        snprintf(view_names[i], sizeof view_names[i], "orbit %.0f,%.0f,%.2f%s", v.az, v.el,
                 v.dist, v.shift > 0 ? " shifted" : "");
        v.name = view_names[i];
        views[nviews++] = v;
    }
}

/* [profile][source: counters, base, exact][clock: cpu, wall][all, clipped] */
static Err errs[2][3][2][2];
static Err spread[2];
static FILE *csv; /* --csv FILE: one row per frame */
static int drift; /* --drift: rescale by the drift check before each view */
static const char *const src_name[3] = { "counters", "base estimate", "exact estimate" };

/* --terms-sweep: the counters' prediction by profiles calibrated with the
 * paper's Equation 1 alone and with the added terms one by one */
#define NVAR 4
static const unsigned var_terms[NVAR] = { 0, WSS_TERM_LIGHT, WSS_TERM_LIGHT | WSS_TERM_DRAWN,
                                          WSS_TERM_ALL };
static const char *const var_name[NVAR] = { "Equation 1 (paper)", "+ fast lighting path",
                                            "+ drawn triangles Fd", "+ spans with pixels Sd" };
static WssDeviceProfile variants[2][NVAR];
static int have_var[2][NVAR];
static Err verrs[2][NVAR][2];

/* Online refinement (wss_model_online_*): one state per profile and clock,
 * carried from object to object, so that each object's sequence follows the
 * previous one's (an abrupt change of workload). Every frame is predicted
 * before its update. [profile][source: counters, exact][clock][all, first
 * frames after a change]; calibrated constants over the same frames after a
 * change in cal_after. */
#define AFTER_CHANGE 10
static WssModelOnline online[2][2];
static Err oerrs[2][2][2][2];
static Err cal_after[2][2][2];
static int since_change[2];

static void run(const ScObject *o, const WssDeviceProfile *dp, int repeats, int verbose)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.profile = dp->profile;
    s.width = dp->width, s.height = dp->height;
    WssRender *r = NULL;
    WssEstimator *est = NULL;
    if (wss_render_open(&r, &s) || wss_estimator_open(&est))
        exit(1);
    WssTexture tex;
    int tsize = s.profile == WSS_PROFILE_MOBILE ? 128 : 256;
    wss_texture_checker(&tex, tsize, 8, 0xffffffffu, 0xff2040c0u);
    wss_render_set_texture(r, &tex);
    wss_texture_free(&tex);
    int pi = dp->profile == WSS_PROFILE_MOBILE;
    for (int mode = WSS_MODE_SMOOTH; mode <= WSS_MODE_TEX_PERSP; mode++) {
        if (!dp->have_mode[mode])
            continue;
        wss_model_mode_apply(mode, &s);
        wss_render_configure(r, &s);
        since_change[pi] = 0; /* another object or mode: an abrupt change */
        for (int vi = 0; vi < nviews; vi++) {
            /* --drift: the drift check rescales the profile before each view,
             * by each clock, as a player would on a shared machine */
            WssDeviceProfile dpc[2] = { *dp, *dp }, dpv[NVAR][2];
            for (int vr = 0; vr < NVAR; vr++)
                dpv[vr][0] = dpv[vr][1] = variants[pi][vr];
            for (int c = 0; drift && c < 2; c++) {
                wss_profile_drift_check_clock(&dpc[c], 40, c, NULL);
                for (int vr = 0; vr < NVAR; vr++)
                    if (have_var[pi][vr])
                        wss_profile_drift_check_clock(&dpv[vr][c], 40, c, NULL);
            }
            WssCamera cam;
            float model[16];
            sc_camera(o, &views[vi], s.width, s.height, &cam, model);
            for (int l = 0; l <= o->levels; l++) {
                ScMesh *d = (ScMesh *)&o->lv[l];
                d->m.uv = mode == WSS_MODE_SMOOTH ? NULL : d->uv;
                double tc[64], tw[64];
                WssRenderCounters k;
                for (int i = -1; i < repeats; i++) {
                    double c0 = clock_ms(CLOCK_THREAD_CPUTIME_ID), w0 = clock_ms(CLOCK_MONOTONIC);
                    wss_render_begin_frame(r);
                    wss_render_draw(r, &d->m, model, &cam, NULL);
                    wss_render_end_frame(r, &k);
                    double c1 = clock_ms(CLOCK_THREAD_CPUTIME_ID), w1 = clock_ms(CLOCK_MONOTONIC);
                    if (i >= 0)
                        tc[i] = c1 - c0, tw[i] = w1 - w0;
                }
                double mc = wss_median(tc, repeats), mw = wss_median(tw, repeats);
                /* spread: half the distance between the quartiles, relative */
                double sp = (tc[(3 * repeats) / 4] - tc[repeats / 4]) / 2 / mc;
                add(&spread[pi], sp);
                int clipped = k.clipped > 0 && k.clipped < k.V && !k.rejected;
                WssWorkload w[3];
                wss_workload_from_counters(&k, &s, &w[0]);
                WssEstimateObject eo;
                sc_estimate_object(o, 0, l, model, mode, &eo);
                wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &w[1]);
                sc_estimate_object(o, l, l, model, mode, &eo);
                wss_estimate(est, WSS_EST_EXACT, &eo, &cam, &s, &w[2]);
                if (csv)
                    fprintf(csv, "%s,%s,%s,%d,%d,%.6f,%.6f,%.4f,%lld,%lld,%lld,%lld,%lld,%lld,"
                            "%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld\n",
                            pi ? "mobile" : "desktop", wss_model_mode_name(mode), o->name, l, vi,
                            mc, mw, sp, (long long)k.V, (long long)k.F, (long long)k.Vc,
                            (long long)k.Fc, (long long)k.clipped, (long long)k.lit_clip,
                            (long long)k.light_evals, (long long)k.light_hits,
                            (long long)k.outside, (long long)k.culled, (long long)k.setup,
                            (long long)k.raster, (long long)k.drawn, (long long)k.S,
                            (long long)k.spans_drawn, (long long)k.P, (long long)k.written,
                            (long long)k.texels, (long long)k.box_small);
                for (int vr = 0; vr < NVAR; vr++) {
                    if (!have_var[pi][vr])
                        continue;
                    double pc = wss_model_frame_ms(&dpv[vr][0], &w[0], 1);
                    double pw = wss_model_frame_ms(&dpv[vr][1], &w[0], 1);
                    add(&verrs[pi][vr][0], (pc - mc) / mc);
                    add(&verrs[pi][vr][1], (pw - mw) / mw);
                }
                for (int c = 0; c < 2; c++) {
                    double meas = c ? mw : mc;
                    for (int src = 0; src < 2; src++) {
                        const WssWorkload *ws = &w[src ? 2 : 0];
                        double e = (wss_model_online_predict(&online[pi][c], ws, 1) - meas) / meas;
                        add(&oerrs[pi][src][c][0], e);
                        if (since_change[pi] < AFTER_CHANGE) {
                            add(&oerrs[pi][src][c][1], e);
                            const WssDeviceProfile *pc = drift ? &dpc[c] : dp;
                            add(&cal_after[pi][src][c],
                                (wss_model_frame_ms(pc, ws, 1) - meas) / meas);
                        }
                    }
                    /* after drawing: the frame's counters and time refine the constants */
                    wss_model_online_update(&online[pi][c], &w[0], 1, meas);
                }
                since_change[pi]++;
                for (int src = 0; src < 3; src++) {
                    double pred = wss_model_frame_ms(dp, &w[src], 1);
                    for (int c = 0; c < 2; c++) {
                        double meas = c ? mw : mc;
                        if (drift)
                            pred = wss_model_frame_ms(&dpc[c], &w[src], 1);
                        add(&errs[pi][src][c][0], (pred - meas) / meas);
                        if (clipped)
                            add(&errs[pi][src][c][1], (pred - meas) / meas);
                    }
                    if (verbose && src == 0)
                        printf("  %-12s %-10s L%d %-30s pred %8.3f  cpu %8.3f  wall %8.3f  "
                               "err %+6.1f%%  spread %4.1f%%  V %lld setup %lld S %lld P %lld\n",
                               o->name, wss_model_mode_name(mode), l, views[vi].name, pred,
                               mc, mw, 100 * (pred - mc) / mc, 100 * sp, (long long)k.V,
                               (long long)k.setup, (long long)k.S, (long long)k.P);
                }
            }
        }
    }
    for (int l = 0; l <= o->levels; l++)
        ((ScObject *)o)->lv[l].m.uv = NULL;
    wss_estimator_close(est);
    wss_render_close(r);
}

static void print_const(const char *name, const WssConstant *c)
{
    if (!c->n)
        return;
    printf("    %-22s %10.4g ns  R^2 %.4f  resid rms %5.2f%% max %5.2f%%  n %d/%d%s\n", name,
           c->value * 1e6, c->r2, 100 * c->resid_rms, 100 * c->resid_max, c->used, c->n,
           wss_constant_significant(c) ? "" : "  (not significant)");
}

static void print_profile(const WssDeviceProfile *p)
{
    print_const("Tfixed (ns = 1e-6 ms)", &p->tfixed);
    print_const("TMP", &p->tmp);
    print_const("TVL", &p->tvl);
    print_const("TL", &p->tl);
    print_const("TVL1 (fast path)", &p->tvl1);
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        if (!p->have_mode[m])
            continue;
        char name[64];
        const WssConstant *c[5] = { &p->trf[m], &p->trd[m], &p->trs[m], &p->trn[m], &p->trp[m] };
        static const char *const what[5] = { "TRF", "TRD", "TRS", "TRN", "TRP" };
        for (int j = 0; j < 5; j++) {
            snprintf(name, sizeof name, "%s %s", what[j], wss_model_mode_name(m));
            print_const(name, c[j]);
        }
    }
}

int main(int argc, char **argv)
{
    int repeats = 9, verbose = 0, sweep = 0;
    double lambda = 0, rho = 0; /* 0: wss_model_online_init's defaults */
    const char *device = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeats = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--device") && i + 1 < argc)
            device = argv[++i];
        else if (!strcmp(argv[i], "--csv") && i + 1 < argc) {
            csv = fopen(argv[++i], "w");
            if (!csv) {
                fprintf(stderr, "%s: cannot write\n", argv[i]);
                return 1;
            }
            fprintf(csv, "profile,mode,object,level,view,cpu_ms,wall_ms,spread,V,F,Vc,Fc,"
                    "clipped,lit_clip,light_evals,light_hits,outside,culled,setup,raster,"
                    "drawn,S,spans_drawn,P,written,texels,box_small\n");
        } else if (!strcmp(argv[i], "--drift")) {
            drift = 1;
        } else if (!strcmp(argv[i], "--lambda") && i + 1 < argc) {
            lambda = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--rho") && i + 1 < argc) {
            rho = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--terms-sweep")) {
            sweep = 1;
        } else if (!strcmp(argv[i], "--verbose"))
            verbose = 1;
        else {
            fprintf(stderr, "usage: %s [--repeat K] [--device FILE] [--csv FILE] [--terms-sweep] "
                    "[--drift] [--lambda F] [--rho R] [--verbose]\n",
                    argv[0]);
            return 2;
        }
    }
    repeats = repeats < 3 ? 3 : repeats > 64 ? 64 : repeats;
    make_views();
    WssDeviceProfile dp[2];
    int nprof = 0;
    char err[1024];
    if (device) {
        if (wss_profile_read(device, &dp[0], err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        nprof = 1;
    } else {
        for (int p = 0; p < 2; p++) {
            WssCalibrateSettings cs;
            wss_calibrate_default_settings(&cs);
            cs.profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
            cs.modes = 1u << WSS_MODE_SMOOTH | 1u << WSS_MODE_TEX_PERSP;
            if (wss_calibrate(&cs, &dp[nprof], err, sizeof err)) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            printf("calibrated %s: %d runs, %lld frames, %.1f s\n", p ? "mobile" : "desktop",
                   dp[nprof].runs, (long long)dp[nprof].frames, dp[nprof].seconds);
            print_profile(&dp[nprof]);
            for (int vr = 0; sweep && vr < NVAR - 1; vr++) {
                cs.terms = var_terms[vr];
                if (wss_calibrate(&cs, &variants[p][vr], err, sizeof err)) {
                    fprintf(stderr, "%s\n", err);
                    return 1;
                }
                have_var[p][vr] = 1;
            }
            variants[p][NVAR - 1] = dp[nprof];
            have_var[p][NVAR - 1] = sweep;
            nprof++;
        }
    }
    static const char *const real[] = { "bunny00.off", "elephant.off", "cow.off" };
    ScObject objs[4];
    int nobj = 0;
    if (sc_object_shape(WSS_SHAPE_TORUS, 400, 4, &objs[nobj]) == 0)
        nobj++;
    for (int i = 0; i < 3; i++)
        if (sc_object_real(real[i], 600, 4, &objs[nobj]) == 0)
            nobj++;
        else
            fprintf(stderr, "%s is not in the mesh cache: skipped\n", real[i]);
    for (int p = 0; p < nprof; p++) {
        int pi = dp[p].profile == WSS_PROFILE_MOBILE;
        for (int c = 0; c < 2; c++) {
            wss_model_online_init(&online[pi][c], &dp[p]);
            if (lambda > 0)
                online[pi][c].lambda = lambda;
            if (rho > 0)
                online[pi][c].rho = rho;
        }
        for (int i = 0; i < nobj; i++)
            run(&objs[i], &dp[p], repeats, verbose);
    }
    printf("Equation 1 against measured frame times (%d objects, levels 0-4, %d views, smooth "
           "and tex-persp, median of %d frames)\n", nobj, nviews, repeats);
    for (int p = 0; p < nprof; p++) {
        int pi = dp[p].profile == WSS_PROFILE_MOBILE;
        printf("%s profile: noise (half inter-quartile range of the repeats): mean %.2f%%, "
               "max %.2f%%\n", pi ? "mobile" : "desktop",
               100 * spread[pi].sum / (spread[pi].n ? spread[pi].n : 1), 100 * spread[pi].max);
        for (int vr = 0; vr < NVAR; vr++)
            for (int c = 0; c < 2; c++) {
                Err *e = &verrs[pi][vr][c];
                if (e->n)
                    printf("  terms: %-22s vs %-4s |error| mean %5.2f%%  p95 %5.2f%%  max %6.2f%%"
                           "\n", var_name[vr], c ? "wall" : "cpu", 100 * e->sum / e->n,
                           100 * p95(e), 100 * e->max);
            }
        for (int src = 0; src < 3; src++)
            for (int c = 0; c < 2; c++)
                for (int sub = 0; sub < 2; sub++) {
                    Err *e = &errs[pi][src][c][sub];
                    if (!e->n)
                        continue;
                    printf("  %-15s vs %-4s %-17s |error| mean %5.2f%%  p95 %5.2f%%  max %6.2f%%"
                           "  (%d frames)\n", src_name[src], c ? "wall" : "cpu",
                           sub ? "partially clipped" : "all", 100 * e->sum / e->n, 100 * p95(e),
                           100 * e->max, e->n);
                }
        for (int src = 0; src < 2; src++)
            for (int c = 0; c < 2; c++) {
                Err *e[3] = { &oerrs[pi][src][c][0], &oerrs[pi][src][c][1],
                              &cal_after[pi][src][c] };
                static const char *const what[3] = {
                    "online, all", "online, after change", "calibrated, after change" };
                for (int j = 0; j < 3; j++)
                    if (e[j]->n)
                        printf("  %-24s %-8s vs %-4s |error| mean %5.2f%%  p95 %5.2f%%  "
                               "max %6.2f%%  (%d frames)\n", what[j],
                               src ? "exact" : "counters", c ? "wall" : "cpu",
                               100 * e[j]->sum / e[j]->n, 100 * p95(e[j]), 100 * e[j]->max,
                               e[j]->n);
            }
    }
    for (int i = 0; i < nobj; i++)
        sc_object_free(&objs[i]);
    if (csv)
        fclose(csv);
    return 0;
}
