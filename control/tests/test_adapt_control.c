/* Non-uniform options for the controller (control/wss_adapt_control.h): on a
 * procedural sphere's options, the list is sorted cheapest first, the uniform
 * levels are in it exactly (cost and quality of their own workloads, by the
 * uniform rule), view-dependent options carry the measured pculled, and for
 * budgets across the whole range the greedy knapsack picks the option of
 * highest quality that fits, which is the one of highest eps_t at its level
 * that fits. Synthetic profile and workloads: no timing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_adapt_control.h"

#define LEVELS 3

static void make_profile(WssDeviceProfile *p)
{
    memset(p, 0, sizeof *p);
    p->version = WSS_DEVICE_PROFILE_VERSION;
    p->width = 640, p->height = 480;
    p->tfixed.value = 0.2;
    p->tmp.value = 2e-5, p->tvl.value = 1e-5, p->tl.value = 1e-5;
    p->have_mode[WSS_MODE_SMOOTH] = 1;
    p->trf[WSS_MODE_SMOOTH].value = 6e-5;
    p->trd[WSS_MODE_SMOOTH].value = 1e-5;
    p->trs[WSS_MODE_SMOOTH].value = 4e-5;
    p->trn[WSS_MODE_SMOOTH].value = 1e-5;
    p->trp[WSS_MODE_SMOOTH].value = 3e-6;
    p->scale = 1;
}

int main(void)
{
    WssMesh m = {0};
    CHECK(wss_shape_make(WSS_SHAPE_SPHERE, 160, &m) == 0, "shape");
    char err[256] = "";
    WssSemiRegular *sr = NULL;
    CHECK(wss_sr_create(m.tri, m.nf, m.nv, LEVELS, &sr, err, sizeof err) == 0, "sr: %s", err);
    if (!sr)
        return 1;
    WssLattice lat;
    wss_lattice_fit(&m, 16, &lat);
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    for (int32_t v = 0; v < m.nv; v++)
        wss_lattice_quantise(&lat, m.pos + 3 * v, q + 3 * v);
    wss_sr_set_base(sr, q);
    free(q);
    for (int j = 0; j < LEVELS; j++)
        CHECK(wss_loop_predict(sr, j) == 0, "predict");
    WssAdapt *a = NULL;
    CHECK(wss_adapt_open(sr, &lat, LEVELS, &a) == 0, "open");
    double lo[3], hi[3], eye[3];
    wss_mesh_bounds(&m, lo, hi);
    for (int k = 0; k < 3; k++)
        eye[k] = 0.5 * (lo[k] + hi[k]) + (k == 2 ? 1.5 * (hi[0] - lo[0]) * 1.7 : 0);
    WssAdaptOption in[1024];
    const int n = wss_adapt_options(a, eye, LEVELS, in, 1024);
    CHECK(n > 4 * (LEVELS + 1), "options: %d", n);

    /* Uniform workloads: growing S with the level, P nearly constant. */
    WssWorkload uni[LEVELS + 1];
    for (int j = 0; j <= LEVELS; j++) {
        memset(&uni[j], 0, sizeof uni[j]);
        uni[j].mode = WSS_MODE_SMOOTH;
        uni[j].V = sr->nv[j], uni[j].F = sr->nf[j];
        uni[j].pculled = 0.5, uni[j].pclipped = 0;
        uni[j].S = 1500.0 * (1 << j), uni[j].Sd = 1400.0 * (1 << j);
        uni[j].P = 40000 + 200 * j;
        uni[j].Fd = 0.5 * sr->nf[j] / (1 + j);
        uni[j].L = 1, uni[j].pshaded = 0.5, uni[j].light_fast = 1;
    }
    WssDeviceProfile prof;
    make_profile(&prof);
    WssAdaptControlInput ci;
    wss_adapt_control_default_input(&ci);
    ci.profile = &prof, ci.uniform = uni, ci.max_level = LEVELS;
    /* The greedy knapsack is exact on convex lists: the checks of the
     * choice below use section 5.2.3's span rule, whose costs are convex
     * here; the default rule is checked for its spans. */
    WssAdaptControlInput by_tri = ci;
    CHECK(ci.span_rule == WSS_ADAPT_SPANS_BY_TRIANGLES, "default span rule");
    ci.span_rule = WSS_ADAPT_SPANS_EPS_SWITCH;
    WssOption out[1024];
    int src[1024];
    const int k = wss_adapt_control_options(&ci, in, n, out, src, 1024);
    CHECK(k == n, "controller options: %d of %d", k, n);

    int sorted = 1;
    for (int i = 1; i < k; i++)
        sorted &= out[i].cost_ms >= out[i - 1].cost_ms;
    CHECK(sorted, "not sorted cheapest first");
    for (int j = 0; j <= LEVELS; j++) {
        int found = 0;
        for (int i = 0; i < k; i++)
            if (out[i].level == j && out[i].eps_t == 1.0 && !in[src[i]].view_dependent) {
                found++;
                CHECK(out[i].triangles == sr->nf[j], "level %d: %g triangles", j, out[i].triangles);
                CHECK(out[i].cost_ms == wss_model_object_ms(&prof, &uni[j]),
                      "level %d: cost %g, its workload's %g", j, out[i].cost_ms,
                      wss_model_object_ms(&prof, &uni[j]));
                CHECK(out[i].quality == uni[j].P * (1 - ldexp(1.0, -j)), "level %d: quality", j);
            }
        CHECK(found == 1, "uniform level %d: %d options", j, found);
    }
    int vd = 0;
    for (int i = 0; i < n; i++) {
        if (!in[i].view_dependent)
            continue;
        WssWorkload w;
        CHECK(wss_adapt_control_workload(&ci, &in[i], &w) == 0, "workload");
        CHECK(w.pculled == ci.pculled_vd && w.F == (double)in[i].triangles &&
                  w.V == (double)in[i].vertices,
              "view-dependent workload");
        vd++;
    }
    CHECK(vd > 0, "no view-dependent option");
    /* With the static twins: a view-dependent option's culled triangles and
     * clipped vertices are the twin's (at its density level's fractions)
     * less those it drops, never below 0; in full view (no vertex clipped)
     * none is clipped. */
    WssAdaptOption twins[1024];
    const int nt = wss_adapt_options(a, NULL, LEVELS, twins, 1024);
    for (int i = 1; i < nt; i++)
        for (int j = i; j > 0 && (twins[j].level < twins[j - 1].level ||
                                  (twins[j].level == twins[j - 1].level &&
                                   twins[j].eps_t < twins[j - 1].eps_t)); j--) {
            const WssAdaptOption t = twins[j];
            twins[j] = twins[j - 1], twins[j - 1] = t;
        }
    WssAdaptControlInput tci = by_tri;
    tci.twins = twins, tci.ntwins = nt;
    int checked = 0;
    for (int pass = 0; pass < 2; pass++) {
        for (int j = 0; j <= LEVELS; j++)
            uni[j].pclipped = pass ? 0.8 : 0.0;
        for (int i = 0; i < n; i++) {
            if (!in[i].view_dependent)
                continue;
            const WssAdaptOption *t = wss_adapt_control_twin(&tci, &in[i]);
            WssWorkload w, tw;
            WssAdaptWorkloadInfo info;
            CHECK(t && wss_adapt_control_workload_info(&tci, &in[i], &w, &info) == 0, "twin");
            if (!t || t->triangles < in[i].triangles || t->vertices < in[i].vertices)
                continue;
            CHECK(wss_adapt_control_workload(&tci, t, &tw) == 0, "twin workload");
            const double clipped = uni[info.culled].pclipped * (double)t->vertices -
                                   (double)(t->vertices - in[i].vertices);
            const double want = clipped > 0 ? clipped / (double)in[i].vertices : 0.0;
            CHECK(fabs(w.pclipped - want) < 1e-12 && (pass || w.pclipped == 0),
                  "view-dependent pclipped %g, want %g", w.pclipped, want);
            checked++;
        }
    }
    for (int j = 0; j <= LEVELS; j++)
        uni[j].pclipped = 0;
    CHECK(checked > 0, "no view-dependent option with a twin");
    /* Spans by the triangle count (the default rule): within the uniform
     * levels' range, never fewer for more triangles at the same level. */
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++) {
            if (in[i].level != in[k].level || in[i].triangles >= in[k].triangles)
                continue;
            WssWorkload wi, wk;
            CHECK(wss_adapt_control_workload(&by_tri, &in[i], &wi) == 0 &&
                      wss_adapt_control_workload(&by_tri, &in[k], &wk) == 0, "workloads");
            CHECK(wi.S <= wk.S + 1e-9 && wi.S >= uni[0].S - 1e-9 && wk.S <= uni[in[k].level].S + 1e-9,
                  "spans: %g triangles %g spans, %g triangles %g spans", (double)in[i].triangles,
                  wi.S, (double)in[k].triangles, wk.S);
        }

    /* Budgets from below the cheapest to above the dearest. */
    const double c0 = out[0].cost_ms, c1 = out[k - 1].cost_ms;
    for (int b = 0; b <= 200; b++) {
        const double cap = c0 + (c1 - c0) * (b / 190.0);
        WssOptionList l = {.n = k, .opt = out};
        int choice = -1;
        wss_knapsack_greedy(&l, 1, cap, &choice);
        CHECK(choice >= 0 && choice < k, "choice %d", choice);
        if (choice < 0 || choice >= k)
            continue;
        const WssOption *c = &out[choice];
        CHECK(c->cost_ms <= cap || choice == 0, "budget %g: chosen option costs %g", cap, c->cost_ms);
        double qbest = out[0].quality;
        for (int i = 0; i < k; i++)
            if (out[i].cost_ms <= cap && out[i].quality > qbest)
                qbest = out[i].quality;
        CHECK(c->quality == qbest, "budget %g: quality %g, best that fits %g", cap, c->quality,
              qbest);
        for (int i = 0; i < k; i++)
            if (out[i].level == c->level && out[i].cost_ms <= cap &&
                in[src[i]].view_dependent == in[src[choice]].view_dependent)
                CHECK(out[i].eps_t <= c->eps_t || out[i].triangles <= c->triangles,
                      "budget %g: level %d eps_t %g fits above the chosen %g", cap, c->level,
                      out[i].eps_t, c->eps_t);
    }
    CHECK(wss_adapt_control_options(NULL, in, n, out, src, 1024) < 0, "NULL input accepted");
    wss_adapt_close(a);
    wss_sr_free(sr);
    wss_mesh_free(&m);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
