/* The estimators against the renderer's exact counters (V, F, Vc, Fc,
 * pclipped, pculled, S, P) on procedural shapes and, when the mesh cache is
 * there, real meshes, levels 0..3 (0..4 with --bench), five views of which
 * three clip, both profiles. Counts are compared by relative error, the two
 * fractions by absolute difference. The bounds checked follow from each
 * method (see check()); --bench also times the estimators against the frame. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "scenes.h"

enum { PV, PF, PVC, PFC, PCLIP, PCULL, PS, PP, NPAR };
static const char *const par_name[NPAR] = { "V", "F", "Vc", "Fc", "pclipped", "pculled", "S",
                                            "P" };

typedef struct Stat {
    double sum, max;
    int n;
} Stat;

/* [estimator][all, partially clipped][parameter] */
static Stat stat[WSS_EST_COUNT][2][NPAR];
static double ovh_sum[WSS_EST_COUNT][SC_LEVELS], ovh_n[WSS_EST_COUNT][SC_LEVELS];
static int failures;

static void add(Stat *s, double e)
{
    s->sum += e, s->n++;
    s->max = e > s->max ? e : s->max;
}

static double rel(double e, double m) { return fabs(e - m) / (fabs(m) > 1 ? fabs(m) : 1); }

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* The errors one case makes, per parameter. */
static void errors(const WssWorkload *e, const WssWorkload *m, double err[NPAR])
{
    err[PV] = rel(e->V, m->V);
    err[PF] = rel(e->F, m->F);
    err[PVC] = rel(e->Vc, m->Vc);
    err[PFC] = rel(e->Fc, m->Fc);
    err[PCLIP] = fabs(e->pclipped - m->pclipped);
    err[PCULL] = fabs(e->pculled - m->pculled);
    err[PS] = rel(e->S, m->S);
    err[PP] = rel(e->P, m->P);
}

/* Bounds per estimator, from how each one counts:
 * - exact: V, F, pclipped, Vc, Fc and S are counted by the renderer's own
 *   rules on the same float values (a different rounding can move a vertex
 *   across a plane or a corner across a row: 0.5%); P is the clipped area
 *   instead of the pixel centres, off by at most the pixels along the
 *   boundaries of the visible triangles: 5% of P on any view checked here
 *   (P > 2000 pixels);
 * - base: V and F come from the semi-regular counts (exact); the rest is the
 *   flat base triangles standing for their curved children: P and the
 *   fractions within what Loop smoothing moves (25% of P, 0.1 for the
 *   fractions), S within 35% (children's row counts are continuous);
 *   the clipper terms are only checked on the mean (50%): they are the
 *   paper's known error source;
 * - bounds: only F, V (exact) and P within a factor 2.5 when not clipped. */
static void check(int est, int clipped, const double err[NPAR], const WssWorkload *m,
                  const char *what)
{
    double lim[NPAR];
    for (int p = 0; p < NPAR; p++)
        lim[p] = 1e30;
    lim[PV] = lim[PF] = 1e-9;
    if (est == WSS_EST_EXACT) {
        lim[PCLIP] = lim[PCULL] = 0.005;
        lim[PVC] = lim[PFC] = lim[PS] = 0.005;
        lim[PP] = m->P > 2000 ? 0.05 : 1e30;
        if (m->Vc < 200)
            lim[PVC] = lim[PFC] = 1e30; /* few clipped triangles: one rounding is 1% */
    } else if (est == WSS_EST_BASE) {
        lim[PP] = m->P > 2000 ? 0.25 : 1e30;
        lim[PS] = m->P > 2000 ? 0.35 : 1e30;
        lim[PCLIP] = lim[PCULL] = 0.1;
    } else {
        lim[PP] = !clipped && m->P > 2000 ? 1.5 : 1e30;
    }
    for (int p = 0; p < NPAR; p++)
        if (err[p] > lim[p]) {
            fprintf(stderr, "FAIL %s: %s %s error %.4f > %.4f\n", what,
                    wss_estimator_name(est), par_name[p], err[p], lim[p]);
            failures++;
        }
}

static void run_object(const ScObject *o, int bench, int repeats)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    WssRender *r = NULL;
    WssEstimator *est = NULL;
    if (wss_render_open(&r, &s) || wss_estimator_open(&est)) {
        fprintf(stderr, "cannot open the renderer or the estimator\n");
        exit(1);
    }
    for (int prof = 0; prof < 2; prof++) {
        s.profile = prof ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        if (wss_render_configure(r, &s))
            exit(1);
        for (int vi = 0; vi < SC_NVIEWS; vi++) {
            const ScView *v = &sc_views[vi];
            WssCamera cam;
            float model[16];
            sc_camera(o, v, s.width, s.height, &cam, model);
            for (int l = 0; l <= o->levels; l++) {
                const ScMesh *d = &o->lv[l];
                WssRenderCounters k;
                double tf[64];
                int reps = bench ? repeats : 1;
                for (int i = 0; i < reps; i++) {
                    double t0 = now_ms();
                    wss_render_begin_frame(r);
                    wss_render_draw(r, &d->m, model, &cam, NULL);
                    wss_render_end_frame(r, &k);
                    tf[i] = now_ms() - t0;
                }
                double frame_ms = wss_median(tf, reps);
                WssWorkload m;
                wss_workload_from_counters(&k, &s, &m);
                int clipped = k.clipped > 0 && k.clipped < k.V && !k.rejected;
                for (int e = 0; e < WSS_EST_COUNT; e++) {
                    WssEstimateObject eo;
                    sc_estimate_object(o, e == WSS_EST_EXACT ? l : 0, l, model, WSS_MODE_SMOOTH,
                                       &eo);
                    WssWorkload w;
                    double te[64];
                    for (int i = 0; i < reps; i++) {
                        double t0 = now_ms();
                        if (wss_estimate(est, e, &eo, &cam, &s, &w)) {
                            fprintf(stderr, "estimate failed\n");
                            exit(1);
                        }
                        te[i] = now_ms() - t0;
                    }
                    if (bench) {
                        ovh_sum[e][l] += wss_median(te, reps) / frame_ms;
                        ovh_n[e][l]++;
                    }
                    if (k.rejected) {
                        if (!w.rejected) {
                            fprintf(stderr, "FAIL %s: rejection not predicted\n", o->name);
                            failures++;
                        }
                        continue;
                    }
                    double err[NPAR];
                    errors(&w, &m, err);
                    char what[256];
                    snprintf(what, sizeof what, "%s level %d %s %s", o->name, l, v->name,
                             prof ? "mobile" : "desktop");
                    check(e, clipped, err, &m, what);
                    for (int p = 0; p < NPAR; p++) {
                        add(&stat[e][0][p], err[p]);
                        if (clipped)
                            add(&stat[e][1][p], err[p]);
                    }
                }
            }
        }
    }
    wss_estimator_close(est);
    wss_render_close(r);
}

int main(int argc, char **argv)
{
    int bench = 0, repeats = 7;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--bench"))
            bench = 1;
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeats = atoi(argv[++i]);
    }
    repeats = repeats < 1 ? 1 : repeats > 64 ? 64 : repeats;
    int levels = bench ? 4 : 3;
    ScObject o;
    int objects = 0;
    if (sc_object_shape(WSS_SHAPE_TORUS, 400, levels, &o) == 0) {
        run_object(&o, bench, repeats);
        sc_object_free(&o);
        objects++;
    }
    static const char *const real[] = { "bunny00.off", "elephant.off", "cow.off" };
    int have_real = 0;
    for (int i = 0; i < 3; i++) {
        if (sc_object_real(real[i], 600, levels, &o) != 0) {
            fprintf(stderr, "%s is not in the mesh cache: skipped\n", real[i]);
            continue;
        }
        run_object(&o, bench, repeats);
        sc_object_free(&o);
        objects++, have_real++;
    }
    printf("estimators against the renderer's counters: %d objects (%d real), levels 0-%d, "
           "%d views, desktop and mobile\n", objects, have_real, levels, SC_NVIEWS);
    printf("counts: relative error; pclipped, pculled: absolute difference\n");
    for (int sub = 0; sub < 2; sub++) {
        printf("%s cases:\n", sub ? "partially clipped" : "all");
        printf("  %-9s", "estimator");
        for (int p = 0; p < NPAR; p++)
            printf(" %17s", par_name[p]);
        printf("\n  %-9s", "");
        for (int p = 0; p < NPAR; p++)
            printf(" %8s %8s", "mean", "max");
        printf("\n");
        for (int e = 0; e < WSS_EST_COUNT; e++) {
            printf("  %-9s", wss_estimator_name(e));
            for (int p = 0; p < NPAR; p++) {
                const Stat *st = &stat[e][sub][p];
                printf(" %8.4f %8.4f", st->n ? st->sum / st->n : 0, st->max);
            }
            printf("  (%d cases)\n", stat[e][sub][0].n);
        }
    }
    if (bench) {
        printf("estimator time / frame time (thread CPU time, medians of %d), by level drawn:\n",
               repeats);
        for (int e = 0; e < WSS_EST_COUNT; e++) {
            printf("  %-9s", wss_estimator_name(e));
            for (int l = 0; l <= levels; l++)
                printf("  L%d %7.2f%%", l, ovh_n[e][l] ? 100 * ovh_sum[e][l] / ovh_n[e][l] : 0);
            printf("\n");
        }
    }
    /* the clipper terms of the base estimator: bounded on the mean only */
    for (int p = PVC; p <= PFC; p++) {
        const Stat *st = &stat[WSS_EST_BASE][1][p];
        if (st->n && st->sum / st->n > 0.5) {
            fprintf(stderr, "FAIL base %s mean error %.3f > 0.5 on the clipped cases\n",
                    par_name[p], st->sum / st->n);
            failures++;
        }
    }
    if (failures) {
        fprintf(stderr, "%d failures\n", failures);
        return 1;
    }
    return have_real ? 0 : (objects ? 0 : WSS_TEST_SKIP);
}
