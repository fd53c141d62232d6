#define _POSIX_C_SOURCE 200809L
/* Benchmark: level-5 Loop synthesis of a 600-face base of bunny00 (the
 * conformance vector bunny600.base: bunny00 decimated by wss_decimate and
 * quantised to 16 bits), ours against OpenSubdiv (TopologyRefiner uniform refinement + PrimvarRefiner
 * interpolation) in the same run. Reports medians of interleaved repeats
 * and their spread (the machine's noise). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "osd_ref.h"
#include "vectors.h"
#include "wss_codec.h"

#define LEVELS 5

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median and spread (interquartile range relative to the median). */
static double median(double *v, int n, double *spread)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    *spread = (v[(3 * n) / 4] - v[n / 4]) / v[n / 2];
    return v[n / 2];
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_synthesis VECTOR_DIR [REPEATS]\n");
        return 2;
    }
    int repeats = argc > 2 ? atoi(argv[2]) : 15;
    if (repeats < 3)
        repeats = 3;
    char path[4096], err[512] = "";
    snprintf(path, sizeof path, "%s/bunny600.base", argv[1]);
    WssBase base;
    if (wss_base_read(path, &base)) {
        fprintf(stderr, "bench_synthesis: cannot read %s\n", path);
        return 1;
    }
    const int32_t *q = base.q;
    double *bp = malloc(3 * (size_t)base.nv * sizeof *bp);
    for (int64_t i = 0; i < 3 * (int64_t)base.nv; i++)
        bp[i] = (double)q[i] / (1 << WSS_GUARD_BITS); /* lattice units */
    double *full = calloc((size_t)repeats, sizeof(double)), *posn = calloc((size_t)repeats, sizeof(double));
    double *ctopo = calloc((size_t)repeats, sizeof(double)), *ctri = calloc((size_t)repeats, sizeof(double));
    double *otopo = calloc((size_t)repeats, sizeof(double)), *ointerp = calloc((size_t)repeats, sizeof(double));
    int64_t faces = 0, ofaces = 0;
    for (int r = 0; r < repeats; r++) {
        /* Ours: topology (stencils, lattice maps), positions, triangle list. */
        double t0 = now_ms();
        WssSemiRegular *sr = NULL;
        if (wss_sr_create(base.tri, base.nf, base.nv, LEVELS, &sr, err, sizeof err)) {
            fprintf(stderr, "bench_synthesis: %s\n", err);
            return 1;
        }
        wss_sr_set_base(sr, q);
        const double t1 = now_ms();
        for (int j = 0; j < LEVELS; j++)
            wss_loop_predict(sr, j);
        const double t2 = now_ms();
        int32_t *tri = wss_buffer_alloc(3 * (size_t)sr->nf[LEVELS] * sizeof *tri);
        wss_sr_triangles(sr, LEVELS, tri);
        const double t3 = now_ms();
        /* Positions alone, as PrimvarRefiner::Interpolate is timed: into
         * buffers that exist already. */
        for (int j = 0; j < LEVELS; j++)
            wss_loop_predict(sr, j);
        const double t4 = now_ms();
        free(tri);
        faces = sr->nf[LEVELS];
        full[r] = t3 - t0;
        posn[r] = t4 - t3;
        ctopo[r] = t1 - t0;
        ctri[r] = t3 - t2;
        wss_sr_free(sr);
        /* OpenSubdiv, one run per repeat, interleaved with ours. */
        if (wss_osd_time(base.tri, base.nf, base.nv, bp, LEVELS, 1, &otopo[r], &ointerp[r], &ofaces)) {
            fprintf(stderr, "bench_synthesis: OpenSubdiv failed\n");
            return 1;
        }
    }
    double s_full, s_pos, s_ot, s_oi, s_ct, s_cr;
    const double m_ct = median(ctopo, repeats, &s_ct), m_cr = median(ctri, repeats, &s_cr);
    const double m_full = median(full, repeats, &s_full), m_pos = median(posn, repeats, &s_pos);
    const double m_ot = median(otopo, repeats, &s_ot), m_oi = median(ointerp, repeats, &s_oi);
    printf("base: bunny600.base (bunny00 decimated) %d faces; level %d: %lld faces (OpenSubdiv %lld)\n", base.nf,
           LEVELS, (long long)faces, (long long)ofaces);
    printf("repeats: %d (medians; spread = interquartile range / median)\n", repeats);
    printf("ours  full synthesis (topology + positions + triangles): %8.2f ms  spread %.0f%%\n", m_full, 100 * s_full);
    printf("ours    of which topology (wss_sr_create):              %8.2f ms  spread %.0f%%\n", m_ct, 100 * s_ct);
    printf("ours    of which triangle list (wss_sr_triangles):      %8.2f ms  spread %.0f%%\n", m_cr, 100 * s_cr);
    printf("ours  positions only (5 x wss_loop_predict, warm):             %8.2f ms  spread %.0f%%\n", m_pos, 100 * s_pos);
    printf("osd   topology (factory + RefineUniform):                %8.2f ms  spread %.0f%%\n", m_ot, 100 * s_ot);
    printf("osd   interpolation (PrimvarRefiner::Interpolate):       %8.2f ms  spread %.0f%%\n", m_oi, 100 * s_oi);
    printf("ratio full: osd (topology + interpolation) / ours full = %.1fx (target >= 10x)\n",
           (m_ot + m_oi) / m_full);
    printf("ratio positions: osd interpolation / ours positions   = %.1fx (target >= 1.5x)\n",
           m_oi / m_pos);
    free(bp), free(ctopo), free(ctri), free(full), free(posn), free(otopo), free(ointerp);
    wss_base_free(&base);
    return 0;
}
