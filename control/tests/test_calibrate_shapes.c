/* The triangle stages' configurations (control/calibrate.c): their counts
 * are what each mode's fit regresses on, so they are checked without timing.
 * Each kind does what it is there for (tall cells: many rows per set-up
 * triangle; wide cells: long spans; the near-plane shapes are clipped), and
 * a fit of times made from known per-triangle, per-row and per-pixel costs
 * over their counts recovers those costs, also with a cost per drawn
 * triangle (one covering a pixel centre) beside the per-set-up one. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "../../tools/check.h"
#include "wss_control.h"

#define MAXC 128

/* A deterministic factor in [1 - a, 1 + a] (a linear congruential step). */
static double noise(uint64_t *s, double a)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return 1.0 + a * (2.0 * (double)(*s >> 11) / 9007199254740992.0 - 1.0);
}

/* Times ms = (setup a + drawn d + S b + P c) x noise, fitted on the columns
 * chosen (0 setup, 1 drawn, 2 S, 3 P) with every coefficient held >= 0. */
static int fit_known(const WssRenderCounters *k, int n, const double truth[4], const int *cols,
                     int ncol, WssFit *f)
{
    double *X = malloc((size_t)n * (size_t)ncol * sizeof *X), *y = malloc((size_t)n * sizeof *y);
    if (!X || !y) {
        free(X), free(y);
        return WSS_ERR_NOMEM;
    }
    uint64_t st = 12345;
    for (int i = 0; i < n; i++) {
        double c[4] = { (double)k[i].setup, (double)k[i].drawn, (double)k[i].S, (double)k[i].P };
        y[i] = (c[0] * truth[0] + c[1] * truth[1] + c[2] * truth[2] + c[3] * truth[3]) *
               noise(&st, 0.05);
        for (int j = 0; j < ncol; j++)
            X[i * ncol + j] = c[cols[j]];
    }
    int rc = wss_fit_nonneg(n, ncol, X, y, y, 4.0, (1u << ncol) - 1, f);
    free(X), free(y);
    return rc;
}

int main(void)
{
    WssCalibrateSettings cs;
    wss_calibrate_default_settings(&cs);
    /* up to 100,000 triangles a configuration: fast under the sanitizers */
    cs.max_triangles = 100000;
    CHECK(cs.shapes == WSS_SHAPES_ALL, "all shapes by default");
    static WssRenderCounters all[MAXC], rect[MAXC], kind[MAXC];
    int n = wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, all, MAXC);
    CHECK(n > 60, "%d configurations", n);
    if (n <= 60)
        return 1;
    for (int i = 0; i < n; i++)
        CHECK(all[i].setup > 0 && all[i].P > 0, "configuration %d draws nothing", i);
    cs.shapes = WSS_SHAPES_RECT;
    int nr = wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, rect, MAXC);
    CHECK(nr > 20 && nr < n, "%d square grids of %d", nr, n);

    /* tall cells: few set-up triangles of many rows and a few pixels a row */
    cs.shapes = WSS_SHAPES_ANISO;
    int na = wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, kind, MAXC);
    int tall = 0, wide = 0;
    for (int i = 0; i < na; i++) {
        double rows = (double)kind[i].S / (double)kind[i].setup;
        double run = (double)kind[i].P / (double)kind[i].S;
        tall += kind[i].setup <= 1000 && rows >= 50 && run <= 5;
        wide += rows <= 3 && run >= 20;
    }
    CHECK(tall >= 5 && wide >= 2, "tall %d, wide %d of %d", tall, wide, na);
    /* the near-plane shapes are clipped: the clipper makes triangles */
    cs.shapes = WSS_SHAPES_NEAR;
    int nn = wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, kind, MAXC);
    CHECK(nn >= 5, "%d near-plane shapes", nn);
    for (int i = 0; i < nn; i++)
        CHECK(kind[i].Fc > 0 && kind[i].clipped > 0, "near-plane shape %d is not clipped", i);
    /* the tori are seen whole, about half their faces turned away */
    cs.shapes = WSS_SHAPES_MESH;
    int nm = wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, kind, MAXC);
    CHECK(nm >= 6, "%d tori", nm);
    for (int i = 0; i < nm; i++)
        CHECK(kind[i].clipped == 0 && kind[i].culled > kind[i].F / 4 &&
                  kind[i].culled < 3 * kind[i].F / 4,
              "torus %d: clipped %lld culled %lld of %lld", i, (long long)kind[i].clipped,
              (long long)kind[i].culled, (long long)kind[i].F);
    /* the counts are the renderer's: the same on a second listing */
    cs.shapes = WSS_SHAPES_ALL;
    CHECK(wss_calibrate_triangle_counts(&cs, WSS_MODE_SMOOTH, kind, MAXC) == n);
    CHECK(kind[n - 1].S == all[n - 1].S && kind[n / 2].P == all[n / 2].P);

    /* Known costs: 40 ns a set-up triangle, 10 ns a row, 1 ns a pixel, 5%
     * noise. Every shape: each within 15% and 4 standard errors. */
    const double truth[4] = { 40e-6, 0, 10e-6, 1e-6 };
    const int c_setup[3] = { 0, 2, 3 };
    WssFit fa, fr;
    CHECK(fit_known(all, n, truth, c_setup, 3, &fa) == 0);
    const double want[3] = { truth[0], truth[2], truth[3] };
    for (int j = 0; j < 3; j++)
        CHECK(fabs(fa.coef[j] - want[j]) <= 0.15 * want[j] &&
                  fabs(fa.coef[j] - want[j]) <= 4 * fa.se[j] + 1e-12,
              "coefficient %d: %.3g ns, truth %.3g (se %.2g)", j, fa.coef[j] * 1e6,
              want[j] * 1e6, fa.se[j] * 1e6);
    /* the square grids alone recover them too: on counts that follow the
     * model, their set-up triangles and rows are not collinear */
    CHECK(fit_known(rect, nr, truth, c_setup, 3, &fr) == 0);
    CHECK(fabs(fr.coef[0] - truth[0]) <= 0.15 * truth[0], "squares: %.3g ns a triangle",
          fr.coef[0] * 1e6);
    /* the per-drawn-triangle cost (WSS_TERM_DRAWN) beside the set-up one:
     * 5 ns a set-up triangle, 50 a drawn one; both recovered from every shape */
    const double truth2[4] = { 5e-6, 50e-6, 10e-6, 1e-6 };
    const int c_both[4] = { 0, 1, 2, 3 };
    WssFit fb;
    CHECK(fit_known(all, n, truth2, c_both, 4, &fb) == 0);
    for (int j = 0; j < 4; j++)
        CHECK(fabs(fb.coef[j] - truth2[j]) <= 0.25 * truth2[j],
              "coefficient %d: %.3g ns, truth %.3g", j, fb.coef[j] * 1e6, truth2[j] * 1e6);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
