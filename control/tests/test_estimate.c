/* The estimators against the renderer's exact counters (V, F, Vc, Fc,
 * pclipped, pculled, S, P) on procedural shapes and, when the mesh cache is
 * there, real meshes, levels 0..3 (0..4 with --bench), five views of which
 * three clip, both profiles. Counts are compared by relative error, the two
 * fractions by absolute difference. The bounds checked follow from each
 * method (see check()); --bench also times the estimators against the frame. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "scenes.h"

enum { PV, PF, PVC, PFC, PCLIP, PCULL, PS, PP, PFD, PSD, PLF, NPAR };
static const char *const par_name[NPAR] = { "V", "F", "Vc", "Fc", "pclipped", "pculled", "S",
                                            "P", "Fd", "Sd", "fast" };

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
    err[PFD] = rel(e->Fd, m->Fd);
    err[PSD] = rel(e->Sd, m->Sd);
    err[PLF] = fabs(e->light_fast - m->light_fast);
}

/* Bounds per estimator, from how each one counts:
 * - exact: V, F, pclipped, Vc, Fc, S, P, Fd and Sd are counted by the
 *   renderer's own rules on the same float values (a different rounding can
 *   move a vertex across a plane or a corner across a row: 0.5%); the mobile
 *   profile projects in fixed point, so its corners may differ from the
 *   float ones by a sub-pixel step: 2% there for P, Fd and Sd; the lighting
 *   path exactly;
 * - base: V and F come from the semi-regular counts (exact); the rest is the
 *   flat base triangles standing for their curved children: P and the
 *   fractions within what Loop smoothing moves (25% of P, 0.1 for the
 *   fractions), S within 35% (children's row counts are continuous);
 *   the clipper terms are only checked on the mean (50%): they are the
 *   paper's known error source;
 * - bounds: only F, V (exact) and P within a factor 2.5 when not clipped. */
static void check(int est, int clipped, int mobile, const double err[NPAR],
                  const WssWorkload *m, const char *what)
{
    double lim[NPAR];
    for (int p = 0; p < NPAR; p++)
        lim[p] = 1e30;
    lim[PV] = lim[PF] = 1e-9;
    if (est == WSS_EST_EXACT) {
        lim[PCLIP] = lim[PCULL] = 0.005;
        lim[PVC] = lim[PFC] = lim[PS] = 0.005;
        lim[PP] = lim[PFD] = lim[PSD] = mobile ? 0.02 : 0.005;
        lim[PLF] = 0;
        if (m->Vc < 200)
            lim[PVC] = lim[PFC] = 1e30; /* few clipped triangles: one rounding is 1% */
    } else if (est == WSS_EST_BASE) {
        lim[PP] = m->P > 2000 ? 0.25 : 1e30;
        lim[PS] = m->P > 2000 ? 0.35 : 1e30;
        lim[PCLIP] = lim[PCULL] = 0.1;
        /* Fd and Sd by the Poisson extrapolation: within S's bound */
        lim[PFD] = lim[PSD] = m->P > 2000 ? 0.35 : 1e30;
        lim[PLF] = 0;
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

static void set_lights_n(WssRenderSettings *s, int n)
{
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        s->lights[i].enabled = i < n;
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
                    check(e, clipped, prof, err, &m, what);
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

/* wss_estimate_auto on deterministic cases of a torus at level 2 (base mesh
 * and mesh drawn both given): wholly outside (rejection only), wholly inside
 * with a loose target (base mesh without clipping terms), partly clipped
 * (base with them), a target the base cannot meet (exact, equal to
 * wss_estimate's), a negligible object (bounding volume), no lights (no
 * lighting terms). */
static void test_auto(const ScObject *o)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    WssEstimator *est = NULL;
    if (wss_estimator_open(&est))
        exit(1);
    WssDeviceProfile p;
    memset(&p, 0, sizeof p);
    p.scale = 1;
    p.tfixed.value = 0.05, p.tmp.value = 5e-6, p.tvl.value = 15e-6, p.tl.value = 2e-6;
    p.tvl1.value = 9e-6;
    p.have_mode[WSS_MODE_SMOOTH] = 1;
    p.trf[WSS_MODE_SMOOTH].value = 5e-6, p.trd[WSS_MODE_SMOOTH].value = 20e-6;
    p.trs[WSS_MODE_SMOOTH].value = 10e-6, p.trn[WSS_MODE_SMOOTH].value = 5e-6;
    p.trp[WSS_MODE_SMOOTH].value = 1e-6;
    const int L = 2;
    struct {
        int view;       /* sc_views index */
        double shift_x; /* extra model translation, diagonals along the camera's right */
        double target, budget;
        int lights;
        WssEstimateChoice want;
    } cases[] = {
        { 0, 40.0, 0.02, 10.0, 1, WSS_CHOICE_REJECTED },
        { 0, 0.0, 0.2, -1, 1, WSS_CHOICE_BASE_INSIDE },
        { 3, 0.0, 0.2, -1, 1, WSS_CHOICE_BASE },
        { 0, 0.0, 1e-6, -1, 1, WSS_CHOICE_EXACT },
        { 1, 0.0, 0.5, 1000.0, 1, WSS_CHOICE_BOUNDS },
        { 0, 0.0, 0.2, -1, 0, WSS_CHOICE_BASE_INSIDE },
    };
    /* budget -1: the object's own base-mesh time, so that a 20% target admits
     * the base estimate (7-12% expected error) and not the bounding volume
     * (35%) */
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        set_lights_n(&s, cases[i].lights);
        WssCamera cam;
        float model[16];
        sc_camera(o, &sc_views[cases[i].view], s.width, s.height, &cam, model);
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += (o->hi[k] - o->lo[k]) * (o->hi[k] - o->lo[k]);
        for (int k = 0; k < 3; k++)
            model[12 + k] += (float)(cases[i].shift_x * sqrt(d) * cam.view[k * 4]);
        WssEstimateObject eo;
        sc_estimate_object(o, 0, L, model, WSS_MODE_SMOOTH, &eo);
        eo.draw_pos = o->lv[L].pos, eo.draw_tri = o->lv[L].tri;
        WssWorkload w;
        double budget = cases[i].budget;
        if (budget < 0) {
            wss_estimate(est, WSS_EST_BASE, &eo, &cam, &s, &w);
            budget = wss_model_object_ms(&p, &w);
        }
        WssEstimateChoice c = WSS_CHOICE_COUNT;
        if (wss_estimate_auto(est, &eo, &cam, &s, &p, cases[i].target, budget, &w,
                              &c) != 0 || c != cases[i].want) {
            fprintf(stderr, "FAIL auto case %zu: chose %s, expected %s\n", i,
                    c < WSS_CHOICE_COUNT ? wss_estimate_choice_name(c) : "nothing",
                    wss_estimate_choice_name(cases[i].want));
            failures++;
            continue;
        }
        int bad = 0;
        if (c == WSS_CHOICE_REJECTED)
            bad = !w.rejected;
        if (c == WSS_CHOICE_BASE_INSIDE)
            bad = w.Vc != 0 || w.Fc != 0 || w.pclipped != 0;
        if (c == WSS_CHOICE_BASE)
            bad = !(w.Vc > 0) || !(w.pclipped > 0);
        if (c == WSS_CHOICE_EXACT) {
            WssEstimateObject x = eo;
            x.pos = eo.draw_pos, x.tri = eo.draw_tri;
            x.nv = (int32_t)eo.draw_nv, x.nf = (int32_t)eo.draw_nf, x.levels = 0;
            WssWorkload we;
            bad = wss_estimate(est, WSS_EST_EXACT, &x, &cam, &s, &we) != 0 ||
                  memcmp(&we, &w, sizeof w) != 0;
        }
        if (cases[i].lights == 0)
            bad |= w.L != 0 || w.light_fast != 0;
        if (bad) {
            fprintf(stderr, "FAIL auto case %zu (%s): workload not as the choice says\n", i,
                    wss_estimate_choice_name(c));
            failures++;
        }
    }
    wss_estimator_close(est);
}

/* wss_estimator_set_terms: with neither Fd nor Sd asked for, every estimator
 * at every level and view (desktop and mobile) gives Fd = Sd = 0 and all the
 * other fields the same to the last bit as with both; wss_profile_terms names
 * what a profile prices. */
static void test_terms(const ScObject *o)
{
    WssEstimator *all = NULL, *none = NULL;
    if (wss_estimator_open(&all) || wss_estimator_open(&none))
        exit(1);
    wss_estimator_set_terms(none, 0);
    for (int mob = 0; mob < 2; mob++) {
        WssRenderSettings s;
        wss_render_default_settings(&s);
        s.profile = mob ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        for (int vi = 0; vi < SC_NVIEWS; vi++)
            for (int L = 0; L <= 2; L++)
                for (int e = 0; e < WSS_EST_COUNT; e++) {
                    WssCamera cam;
                    float model[16];
                    sc_camera(o, &sc_views[vi], s.width, s.height, &cam, model);
                    WssEstimateObject eo;
                    sc_estimate_object(o, 0, L, model, WSS_MODE_SMOOTH, &eo);
                    WssWorkload a, b;
                    if (wss_estimate(all, e, &eo, &cam, &s, &a) ||
                        wss_estimate(none, e, &eo, &cam, &s, &b)) {
                        fprintf(stderr, "FAIL terms: estimate failed\n");
                        failures++;
                        continue;
                    }
                    int bad = b.Fd != 0 || b.Sd != 0;
                    a.Fd = a.Sd = 0;
                    bad |= memcmp(&a, &b, sizeof a) != 0;
                    if (bad) {
                        fprintf(stderr, "FAIL terms: %s, level %d, view %d, %s\n",
                                wss_estimator_name(e), L, vi, mob ? "mobile" : "desktop");
                        failures++;
                    }
                }
    }
    WssDeviceProfile p;
    memset(&p, 0, sizeof p);
    unsigned t0 = wss_profile_terms(&p);
    p.trd[WSS_MODE_FLAT].value = 1e-6;
    unsigned t1 = wss_profile_terms(&p);
    p.trn[WSS_MODE_SMOOTH].value = 1e-6;
    unsigned t2 = wss_profile_terms(&p);
    if (t0 != 0 || t1 != WSS_TERM_DRAWN || t2 != (WSS_TERM_DRAWN | WSS_TERM_SPANS)) {
        fprintf(stderr, "FAIL wss_profile_terms: %u %u %u\n", t0, t1, t2);
        failures++;
    }
    wss_estimator_close(all);
    wss_estimator_close(none);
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
        test_auto(&o);
        test_terms(&o);
        run_object(&o, bench, repeats);
        sc_object_free(&o);
        objects++;
    }
    static const char *const real[] = { "bunny00.off", "elephant.off", "cow.off" };
    int have_real = 0;
    for (int i = 0; i < 3; i++) {
        if (wss_testdata_left_out(real[i]))
            continue;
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
