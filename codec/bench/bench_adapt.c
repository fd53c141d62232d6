/* Non-uniform adaptation figures (Tack et al. 2004, section 5.2): the table
 * of triangles against (eps_t, level) counted on the base mesh (Figure 15)
 * and checked against the selection, the granularity of the reachable counts,
 * where the model's parameters switch from the base mesh's to the uniform
 * mesh's (eps'), image quality against triangles and time for uniform, static
 * and view-dependent selection, Table 1 (view dependence as a share of the
 * time without it, two views, levels 1-3) with the rule that switches it on,
 * and the adaptation's overhead as a share of the frame.
 *
 * Usage: bench_adapt [--meshes a,b] [--repeat K] [--out DIR] [--device FILE]
 * Timings are medians of K frames (the thread's CPU time, clear to last
 * pixel); run it pinned (taskset -c 1). Writes DIR/adapt-*.dat and, with gnuplot,
 * DIR/adapt-quality.png. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../tools/testdata.h"
#include "wss_adapt.h"
#include "wss_codec.h"
#include "wss_control.h"
#include "wss_render.h"

#define LMAX 4
#define W 640
#define H 480
#define PI 3.14159265358979323846

static int repeat = 7;
static const char *only = NULL; /* --only SECTION: run that section alone */
#define RUN(name) (!only || !strcmp(only, name))

/* The thread's CPU time: the machine is shared, and other processes running
 * on the same core would inflate wall-clock frames (as the calibration does,
 * control/wss_control.h). */
static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
/* Reading the thread's CPU clock is a system call, slow on this virtual
 * machine (about 8 us): the time two back-to-back readings differ by is taken
 * off every interval measured. */
static double clock_cost;

static int cmp_d(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* A drawable mesh: float positions, normals, triangles. */
typedef struct Draw {
    int32_t nv, nf;
    float *pos, *nrm;
    int32_t *tri;
} Draw;

static void draw_free(Draw *d)
{
    free(d->pos), free(d->nrm), free(d->tri);
    memset(d, 0, sizeof *d);
}

static void draw_from_mesh(const WssMesh *m, Draw *d)
{
    d->nv = m->nv, d->nf = m->nf;
    d->pos = malloc(3 * (size_t)m->nv * sizeof *d->pos);
    d->nrm = malloc(3 * (size_t)m->nv * sizeof *d->nrm);
    d->tri = malloc(3 * (size_t)m->nf * sizeof *d->tri);
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++)
        d->pos[i] = (float)m->pos[i];
    memcpy(d->tri, m->tri, 3 * (size_t)m->nf * sizeof *d->tri);
    wss_render_vertex_normals(d->nv, d->pos, d->nf, d->tri, d->nrm);
}

typedef struct Obj {
    const char *name;
    WssMesh orig;
    WssCoded coded;
    WssSemiRegular *sr;
    WssAdapt *adapt;
    double lo[3], hi[3];
    WssRender *r;
    uint32_t *ref; /* the original mesh's image at the current view */
    WssCamera cam;
    double eye[3];
} Obj;

/* The selection of params as a drawable mesh; *overhead_ms (if not NULL):
 * codes + select + vertex buffer (the per-change work a player does), and
 * *normal_ms the normals of the new mesh. */
static int adapt_draw(Obj *o, const WssAdaptParams *p, Draw *d, double *overhead_ms,
                      double *normal_ms, int64_t *analytic)
{
    WssAdaptDrawn dr;
    const double t0 = now_ms();
    int rc = wss_adapt_build(o->adapt, p, &dr);
    const double t1 = now_ms();
    if (rc)
        return rc;
    d->nv = dr.nv, d->nf = dr.nf;
    d->pos = malloc(3 * (size_t)(dr.nv + 1) * sizeof *d->pos);
    d->tri = malloc(3 * (size_t)(dr.nf + 1) * sizeof *d->tri);
    d->nrm = malloc(3 * (size_t)(dr.nv + 1) * sizeof *d->nrm);
    memcpy(d->pos, dr.pos, 3 * (size_t)dr.nv * sizeof *d->pos);
    memcpy(d->tri, dr.tri, 3 * (size_t)dr.nf * sizeof *d->tri);
    const double t2 = now_ms();
    wss_render_vertex_normals(d->nv, d->pos, d->nf, d->tri, d->nrm);
    const double t3 = now_ms();
    if (overhead_ms)
        *overhead_ms = t1 - t0 - clock_cost;
    if (normal_ms)
        *normal_ms = t3 - t2 - clock_cost;
    if (analytic)
        *analytic = dr.nf;
    return 0;
}

/* Median frame time of drawing d; counters and (if psnr) the image's PSNR
 * against the reference image. */
static double time_draw(Obj *o, const Draw *d, WssRenderCounters *k, double *psnr)
{
    WssRenderMesh rm = {.nv = d->nv, .nf = d->nf, .pos = d->pos, .normal = d->nrm, .tri = d->tri};
    double t[64];
    for (int i = 0; i < repeat; i++) {
        const double t0 = now_ms();
        wss_render_begin_frame(o->r);
        wss_render_draw(o->r, &rm, NULL, &o->cam, NULL);
        wss_render_end_frame(o->r, k);
        t[i] = now_ms() - t0 - clock_cost;
    }
    if (psnr && o->ref) {
        const uint32_t *c = wss_render_color(o->r);
        double se = 0;
        for (int i = 0; i < W * H; i++)
            for (int s = 0; s < 24; s += 8) {
                const double e = (double)((c[i] >> s) & 255u) - (double)((o->ref[i] >> s) & 255u);
                se += e * e;
            }
        const double mse = se / (3.0 * W * H);
        *psnr = mse > 0 ? 10 * log10(255.0 * 255.0 / mse) : 99.0;
    }
    return median(t, repeat);
}

/* Camera and eye for a view, without the reference image. */
static void set_camera(Obj *o, double az, double el, double dist)
{
    wss_camera_view(o->lo, o->hi, az, el, dist, W, H, &o->cam);
    double diag = 0, c[3];
    for (int k = 0; k < 3; k++) {
        diag += (o->hi[k] - o->lo[k]) * (o->hi[k] - o->lo[k]);
        c[k] = 0.5 * (o->lo[k] + o->hi[k]);
    }
    diag = sqrt(diag);
    const double a = az * PI / 180, e = el * PI / 180;
    o->eye[0] = c[0] + dist * diag * cos(e) * sin(a);
    o->eye[1] = c[1] + dist * diag * sin(e);
    o->eye[2] = c[2] + dist * diag * cos(e) * cos(a);
}

static void set_view(Obj *o, double az, double el, double dist)
{
    set_camera(o, az, el, dist);
    Draw d;
    draw_from_mesh(&o->orig, &d);
    WssRenderCounters k;
    free(o->ref);
    o->ref = NULL;
    time_draw(o, &d, &k, NULL);
    o->ref = malloc((size_t)W * H * sizeof *o->ref);
    memcpy(o->ref, wss_render_color(o->r), (size_t)W * H * sizeof *o->ref);
    draw_free(&d);
}

static int obj_open(Obj *o, const char *name)
{
    char path[4096], err[512] = "";
    memset(o, 0, sizeof *o);
    o->name = name;
    snprintf(err, sizeof err, "%s.off", name);
    if (wss_testdata_mesh(err, path, sizeof path)) {
        fprintf(stderr, "%s: not in the mesh folder, skipped\n", name);
        return -1;
    }
    if (wss_mesh_read(path, &o->orig, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    WssEncodeSettings es;
    wss_encode_default_settings(&es);
    es.levels = LMAX;
    es.base_faces = 500;
    int rc = wss_encode(&o->orig, &es, &o->coded, NULL, err, sizeof err);
    if (!rc)
        rc = wss_reconstruct(&o->coded, LMAX, 1, &o->sr, err, sizeof err);
    if (!rc)
        rc = wss_adapt_open(o->sr, &o->coded.lattice, LMAX, &o->adapt);
    if (rc) {
        fprintf(stderr, "%s: %s %s\n", name, wss_strerror(rc), err);
        return -1;
    }
    wss_mesh_bounds(&o->orig, o->lo, o->hi);
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = W, s.height = H;
    wss_render_open(&o->r, &s);
    set_view(o, 30, 20, 1.5);
    return 0;
}

static void obj_close(Obj *o)
{
    wss_render_close(o->r);
    wss_adapt_close(o->adapt);
    wss_sr_free(o->sr);
    wss_coded_free(&o->coded);
    wss_mesh_free(&o->orig);
    free(o->ref);
}

/* Figure 15: triangles against (eps_t, level), counted on the base mesh and
 * checked against the selection. Returns the number of mismatches. */
static int table_counts(Obj *o)
{
    const WssSemiRegular *sr = o->sr;
    uint8_t *codes = malloc((size_t)sr->nbf);
    int bad = 0;
    printf("\n### %s: triangles by (eps_t, level), base %d triangles\n\n| eps_t |", o->name, sr->nbf);
    for (int l = 0; l <= LMAX; l++)
        printf(" L%d |", l);
    printf("\n|---|");
    for (int l = 0; l <= LMAX; l++)
        printf("---|");
    printf("\n");
    double count_us = 0;
    int counts = 0;
    for (int e = 0; e <= 10; e++) {
        printf("| %.1f |", e / 10.0);
        for (int l = 0; l <= LMAX; l++) {
            WssAdaptParams p = {.level = l, .eps_t = e / 10.0};
            wss_adapt_codes(o->adapt, &p, codes);
            int64_t nf = 0, sel = 0;
            const double t0 = now_ms();
            wss_adapt_count(sr, l, codes, &nf, NULL);
            count_us += (now_ms() - t0 - clock_cost) * 1e3, counts++;
            int32_t *tri = malloc((size_t)(3 * nf + 3) * sizeof *tri);
            wss_adapt_select(sr, l, codes, tri, nf, &sel, NULL);
            free(tri);
            bad += sel != nf;
            printf(" %lld |", (long long)nf);
        }
        printf("\n");
    }
    printf("\nAnalytic count equals the selection's in every cell: %s (mean count time %.1f us)\n",
           bad ? "NO" : "yes", count_us / counts);
    free(codes);
    return bad;
}

static void granularity(Obj *o)
{
    WssAdaptOption opts[4096];
    double t0 = now_ms();
    const int n = wss_adapt_options(o->adapt, NULL, LMAX, opts, 4096);
    const double t_static = now_ms() - t0 - clock_cost;
    t0 = now_ms();
    const int nv = wss_adapt_options(o->adapt, o->eye, LMAX, opts + n, 4096 - n);
    const double t_view = now_ms() - t0 - clock_cost;
    printf("\n%s: wss_adapt_options to level %d: %d static options in %.2f ms, %d with view "
           "dependence in %.2f ms\n",
           o->name, LMAX, n, t_static, nv, t_view);
    int64_t v[4096];
    int m = 0;
    for (int i = 0; i < n; i++)
        if (m == 0 || opts[i].triangles != v[m - 1])
            v[m++] = opts[i].triangles;
    double r[4096], worst = 1;
    for (int i = 1; i < m; i++) {
        r[i - 1] = (double)v[i] / (double)v[i - 1];
        worst = r[i - 1] > worst ? r[i - 1] : worst;
    }
    printf("\n%s: %d static options, %d distinct triangle counts from %lld to %lld; neighbour "
           "ratio median %.3f, largest %.3f (uniform steps: 4)\n",
           o->name, n, m, (long long)v[0], (long long)v[m - 1], median(r, m - 1), worst);
}

/* eps': where the adapted mesh's S and P come closer to the uniform mesh's
 * than to the base mesh's (the renderer's exact counters). */
static void eps_switch(Obj *o, int level)
{
    WssRenderCounters kb, ku, k;
    Draw d;
    WssAdaptParams p = {.level = level, .eps_t = 0};
    adapt_draw(o, &p, &d, NULL, NULL, NULL);
    time_draw(o, &d, &kb, NULL);
    draw_free(&d);
    p.eps_t = 1;
    adapt_draw(o, &p, &d, NULL, NULL, NULL);
    time_draw(o, &d, &ku, NULL);
    draw_free(&d);
    printf("\n%s level %d: base S %lld P %lld, uniform S %lld P %lld\n\n"
           "| eps_t | F | S | P | S err vs base | S err vs uniform | P err vs base | P err vs uniform |\n"
           "|---|---|---|---|---|---|---|---|\n",
           o->name, level, (long long)kb.S, (long long)kb.P, (long long)ku.S, (long long)ku.P);
    double sw_s = -1, sw_p = -1;
    for (int e = 0; e <= 16; e++) {
        p.eps_t = e / 16.0;
        adapt_draw(o, &p, &d, NULL, NULL, NULL);
        time_draw(o, &d, &k, NULL);
        draw_free(&d);
        const double sb = fabs((double)kb.S / k.S - 1), su = fabs((double)ku.S / k.S - 1);
        const double pb = fabs((double)kb.P / k.P - 1), pu = fabs((double)ku.P / k.P - 1);
        if (sw_s < 0 && su < sb)
            sw_s = p.eps_t;
        if (sw_p < 0 && pu < pb)
            sw_p = p.eps_t;
        printf("| %.4f | %lld | %lld | %lld | %.1f%% | %.1f%% | %.2f%% | %.2f%% |\n", p.eps_t,
               (long long)k.F, (long long)k.S, (long long)k.P, 100 * sb, 100 * su, 100 * pb,
               100 * pu);
    }
    printf("\n%s: eps' (uniform parameters closer from here on): S %.4f, P %.4f\n", o->name, sw_s,
           sw_p);
}

typedef struct Point {
    int level, vd;
    double eps, ms, psnr;
    int64_t tris;
} Point;

/* Quality against triangles and time; the equal-time comparison. Modes: 0
 * uniform (eps_t 1), 1 static curvature, 2 view-dependent (curvature), 3
 * static detail criterion. */
static void quality(Obj *o, const char *dir)
{
    enum { MAXO = 4096 };
    WssAdaptOption *opts = malloc(2 * MAXO * sizeof *opts);
    int *mode = malloc(2 * MAXO * sizeof *mode);
    int n = wss_adapt_options(o->adapt, o->eye, LMAX, opts, MAXO);
    for (int i = 0; i < n; i++)
        mode[i] = opts[i].view_dependent ? 2 : opts[i].eps_t == 1.0 ? 0 : 1;
    wss_adapt_set_criterion(o->adapt, WSS_ADAPT_DETAIL);
    const int nd = wss_adapt_options(o->adapt, NULL, LMAX, opts + n, MAXO);
    for (int i = n; i < n + nd; i++)
        mode[i] = 3;
    /* The uniform points are those of the curvature list already. */
    int m = n;
    for (int i = n; i < n + nd; i++)
        if (opts[i].eps_t < 1.0)
            opts[m] = opts[i], mode[m++] = 3;
    n = m;
    Point *pt = malloc((size_t)n * sizeof *pt);
    char path[4096];
    snprintf(path, sizeof path, "%s/adapt-quality-%s.dat", dir, o->name);
    FILE *f = fopen(path, "w");
    fprintf(f, "# mode(0 uniform 1 static curvature 2 view-dependent 3 static detail) level eps_t "
               "triangles ms psnr_db\n");
    for (int i = 0; i < n; i++) {
        wss_adapt_set_criterion(o->adapt, mode[i] == 3 ? WSS_ADAPT_DETAIL : WSS_ADAPT_CURVATURE);
        WssAdaptParams p = {.level = opts[i].level, .eps_t = opts[i].eps_t,
                            .view_dependent = opts[i].view_dependent};
        memcpy(p.eye, o->eye, sizeof p.eye);
        Draw d;
        WssRenderCounters k;
        adapt_draw(o, &p, &d, NULL, NULL, NULL);
        pt[i] = (Point){opts[i].level, mode[i], opts[i].eps_t, 0, 0, opts[i].triangles};
        pt[i].ms = time_draw(o, &d, &k, &pt[i].psnr);
        draw_free(&d);
        fprintf(f, "%d %d %.5f %lld %.4f %.3f\n", mode[i], pt[i].level, pt[i].eps,
                (long long)pt[i].tris, pt[i].ms, pt[i].psnr);
    }
    wss_adapt_set_criterion(o->adapt, WSS_ADAPT_CURVATURE);
    fclose(f);
    printf("\n%s: quality at equal time (PSNR of the image against the original mesh's, "
           "view 30,20,1.5; best PSNR among the points of a mode whose time is at most the "
           "uniform level's)\n\n| uniform level | ms | PSNR dB | static curvature | "
           "view-dep. | static detail | detail at equal triangles |\n"
           "|---|---|---|---|---|---|---|\n",
           o->name);
    for (int l = 0; l <= LMAX; l++) {
        const Point *u = NULL;
        for (int i = 0; i < n; i++)
            if (pt[i].vd == 0 && pt[i].level == l)
                u = &pt[i];
        if (!u)
            continue;
        const Point *best[4] = {NULL, NULL, NULL, NULL}, *tri_best = NULL;
        for (int i = 0; i < n; i++) {
            if (pt[i].vd == 0)
                continue;
            if (pt[i].vd == 3 && pt[i].tris <= u->tris &&
                (!tri_best || pt[i].psnr > tri_best->psnr))
                tri_best = &pt[i];
            if (pt[i].ms > u->ms)
                continue;
            const Point **b = &best[pt[i].vd];
            if (!*b || pt[i].psnr > (*b)->psnr)
                *b = &pt[i];
        }
        printf("| %d | %.3f | %.2f |", l, u->ms, u->psnr);
        const Point *col[4] = {best[1], best[2], best[3], tri_best};
        for (int c = 0; c < 4; c++) {
            const Point *b = col[c];
            if (b)
                printf(" %.2f (L%d, %.3f, %.3f ms) |", b->psnr, b->level, b->eps, b->ms);
            else
                printf(" — |");
        }
        printf("\n");
    }
    free(pt), free(opts), free(mode);
}

/* Table 1: view dependence against the same (level, eps_t) without it. The
 * two cases are chosen on the analytic counts alone (no rendering): over 60
 * views and eps_t in {0.25, 0.5, 0.75, 1}, the lowest ratio of triangles with
 * and without view dependence at level 3 (a) and the highest (b). */
static void table1(Obj *o, const WssDeviceProfile *prof)
{
    double best = 1e9, worst = -1e9, va[2] = {0, 0}, vb[2] = {0, 0}, ea = 1, eb = 0.25;
    uint8_t *codes = malloc((size_t)o->sr->nbf);
    const double grid[] = {0.25, 0.5, 0.75, 1.0};
    for (int g = 0; g < 4; g++)
        for (int az = 0; az < 360; az += 30)
            for (int el = -60; el <= 60; el += 30) {
                set_camera(o, az, el, 1.5);
                WssAdaptParams p = {.level = 3, .eps_t = grid[g], .view_dependent = 1};
                memcpy(p.eye, o->eye, sizeof p.eye);
                int64_t fv, fs;
                wss_adapt_codes(o->adapt, &p, codes);
                wss_adapt_count(o->sr, 3, codes, &fv, NULL);
                p.view_dependent = 0;
                wss_adapt_codes(o->adapt, &p, codes);
                wss_adapt_count(o->sr, 3, codes, &fs, NULL);
                const double r = (double)fv / fs;
                if (r < best)
                    best = r, va[0] = az, va[1] = el, ea = grid[g];
                if (r > worst)
                    worst = r, vb[0] = az, vb[1] = el, eb = grid[g];
            }
    free(codes);
    printf("\n%s: Table 1: view-dependent time as %% of the time without view "
           "dependence (render only / render + overhead); a: view %g,%g,1.5, eps_t %.2f (triangle "
           "ratio at L3 %.2f); b: view %g,%g,1.5, eps_t %.2f (%.2f)\n\n"
           "| level | a render | a +overhead | a: rule (predicted) | a: pculled off / on | "
           "b render | b +overhead | b: rule (predicted) | b: pculled off / on |\n"
           "|---|---|---|---|---|---|---|---|---|\n",
           o->name, va[0], va[1], ea, best, vb[0], vb[1], eb, worst);
    WssEstimator *est = NULL;
    wss_estimator_open(&est);
    WssRenderSettings rs;
    wss_render_default_settings(&rs);
    rs.width = W, rs.height = H;
    for (int l = 1; l <= 3; l++) {
        printf("| %d |", l);
        for (int v = 0; v < 2; v++) {
            const double *view = v ? vb : va, eps = v ? eb : ea;
            set_camera(o, view[0], view[1], 1.5);
            double ms[2], over[2], pred[2], culled[2];
            for (int vd = 0; vd < 2; vd++) {
                WssAdaptParams p = {.level = l, .eps_t = eps, .view_dependent = vd};
                memcpy(p.eye, o->eye, sizeof p.eye);
                Draw d = {0};
                WssRenderCounters k;
                double ov[16];
                for (int r = 0; r < 5; r++) {
                    if (r)
                        draw_free(&d);
                    adapt_draw(o, &p, &d, &ov[r], NULL, NULL);
                }
                over[vd] = median(ov, 5);
                ms[vd] = time_draw(o, &d, &k, NULL);
                culled[vd] = (double)(k.culled + k.outside) / (double)(k.F + k.Fc);
                pred[vd] = -1;
                if (prof) {
                    /* The rule: Equation 1 on the base mesh's parameters with the
                     * selection's analytic counts; view dependence: pculled = 0
                     * (section 5.2.3). */
                    float *bp = malloc(3 * (size_t)o->sr->nbv * sizeof *bp);
                    for (int32_t i = 0; i < o->sr->nbv; i++) {
                        double w[3];
                        wss_lattice_point(&o->coded.lattice, o->sr->pos[0] + 3 * i, w);
                        for (int c = 0; c < 3; c++)
                            bp[3 * i + c] = (float)w[c];
                    }
                    WssEstimateObject eo = {.nv = o->sr->nbv, .nf = o->sr->nbf, .pos = bp,
                                            .tri = o->sr->base_tri, .levels = l,
                                            .draw_nv = d.nv, .draw_nf = d.nf,
                                            .mode = WSS_MODE_SMOOTH};
                    WssWorkload wl;
                    if (wss_estimate(est, WSS_EST_BASE, &eo, &o->cam, &rs, &wl) == 0) {
                        wl.V = d.nv, wl.F = d.nf;
                        if (vd)
                            wl.pculled = 0;
                        pred[vd] = wss_model_frame_ms(prof, &wl, 1);
                    }
                    free(bp);
                }
                draw_free(&d);
            }
            printf(" %.0f%% | %.0f%% | %s (%.0f%%) | %.2f / %.2f |", 100 * ms[1] / ms[0],
                   100 * (ms[1] + over[1]) / (ms[0] + over[0]),
                   pred[0] < 0 ? "—" : pred[1] < pred[0] ? "on" : "off",
                   pred[0] > 0 ? 100 * pred[1] / pred[0] : 0, culled[0], culled[1]);
        }
        printf("\n");
    }
    wss_estimator_close(est);
    set_view(o, 30, 20, 1.5);
}

/* Overhead of criteria + codes + selection + vertex buffer (wss_adapt_build)
 * as a share of the frame it produces: per rebuild, and over an orbit where
 * the mesh is rebuilt only on frames whose codes change. */
static void overhead(Obj *o)
{
    printf("\n%s: adaptation overhead per rebuild (wss_adapt_build: criteria, codes, selection, "
           "vertex buffer; normals apart), medians of %d, as %% of the frame drawn; orbit: 360 "
           "frames, 1 degree apart, view-dependent, rebuilt when the codes change\n\n"
           "| level | mode | triangles | frame ms | rebuild ms | %% | normals ms | orbit: "
           "rebuilds | orbit: overhead %% |\n|---|---|---|---|---|---|---|---|---|\n",
           o->name, repeat);
    for (int l = 1; l <= LMAX; l++)
        for (int vd = 0; vd < 2; vd++) {
            WssAdaptParams p = {.level = l, .eps_t = 0.25, .view_dependent = vd};
            WssAdaptParams p0 = {.level = l, .eps_t = 0};
            memcpy(p.eye, o->eye, sizeof p.eye);
            double ov[64], nm[64];
            Draw d = {0}, d0 = {0};
            for (int r = 0; r < repeat; r++) {
                if (r)
                    draw_free(&d);
                adapt_draw(o, &p0, &d0, NULL, NULL, NULL); /* so the next build is a rebuild */
                draw_free(&d0);
                adapt_draw(o, &p, &d, &ov[r], &nm[r], NULL);
            }
            WssRenderCounters k;
            const double ms = time_draw(o, &d, &k, NULL);
            const double om = median(ov, repeat), nmm = median(nm, repeat);
            draw_free(&d);
            printf("| %d | %s | %d | %.3f | %.4f | %.1f%% | %.3f |", l,
                   vd ? "view-dep." : "static", (int)k.F, ms, om, 100 * om / ms, nmm);
            if (!vd) {
                printf(" | |\n");
                continue;
            }
            /* The orbit: build (returns at once when nothing changed), normals
             * when rebuilt, one frame. */
            double build = 0, frames = 0;
            int rebuilds = 0;
            WssRenderMesh rm = {0};
            Draw cur = {0};
            for (int f = 0; f < 360; f++) {
                set_camera(o, 30 + f, 20, 1.5);
                memcpy(p.eye, o->eye, sizeof p.eye);
                WssAdaptDrawn dr;
                double t0 = now_ms();
                wss_adapt_build(o->adapt, &p, &dr);
                if (dr.changed || f == 0) {
                    draw_free(&cur);
                    cur.nv = dr.nv, cur.nf = dr.nf;
                    cur.pos = (float *)dr.pos;
                    cur.tri = (int32_t *)dr.tri;
                    /* The context's normals (each vertex's at the level it is
                     * drawn at): nothing is summed per rebuild. */
                    cur.nrm = (float *)dr.normal;
                    rebuilds += dr.changed;
                    rm = (WssRenderMesh){.nv = cur.nv, .nf = cur.nf, .pos = cur.pos,
                                         .normal = cur.nrm, .tri = cur.tri};
                }
                const double t1 = now_ms();
                wss_render_begin_frame(o->r);
                wss_render_draw(o->r, &rm, NULL, &o->cam, NULL);
                wss_render_end_frame(o->r, &k);
                build += t1 - t0 - clock_cost, frames += now_ms() - t1 - clock_cost;
                /* The context owns pos, tri and the normals. */
                cur.pos = NULL, cur.tri = NULL, cur.nrm = NULL;
            }
            /* The criteria alone, which run every frame. */
            uint8_t *codes = malloc((size_t)o->sr->nbf);
            double cm[64];
            for (int r = 0; r < repeat; r++) {
                const double t0 = now_ms();
                for (int q = 0; q < 100; q++)
                    wss_adapt_codes(o->adapt, &p, codes);
                cm[r] = (now_ms() - t0) / 100;
            }
            free(codes);
            printf(" %d | %.2f%% (criteria %.1f us a frame) |\n", rebuilds, 100 * build / frames,
                   1e3 * median(cm, repeat));
            set_camera(o, 30, 20, 1.5);
        }
}

/* (b) memory: lattice points the needed base triangles hold against uniform. */
static void needed(Obj *o)
{
    uint8_t *codes = malloc((size_t)o->sr->nbf);
    int8_t *need = malloc((size_t)o->sr->nbf);
    printf("\n%s: partial decoding (b) at level %d: lattice points needed / uniform\n\n", o->name,
           LMAX);
    for (int vd = 0; vd < 2; vd++)
        for (int e = 1; e <= 4; e++) {
            WssAdaptParams p = {.level = LMAX, .eps_t = e * 0.1, .view_dependent = vd};
            memcpy(p.eye, o->eye, sizeof p.eye);
            wss_adapt_codes(o->adapt, &p, codes);
            int64_t pts = 0;
            wss_adapt_needed(o->sr, LMAX, codes, need, &pts);
            const int64_t uni = (int64_t)o->sr->nbf * (((1 << LMAX) + 1) * ((1 << LMAX) + 2) / 2);
            printf("- %s eps_t %.1f: %lld / %lld points (%.0f%%)\n", vd ? "view-dep." : "static",
                   p.eps_t, (long long)pts, (long long)uni, 100.0 * pts / uni);
        }
    free(codes);
    free(need);
}

int main(int argc, char **argv)
{
    const char *meshes = "bunny00,elephant", *dir = ".", *device = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--meshes") && i + 1 < argc)
            meshes = argv[++i];
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--out") && i + 1 < argc)
            dir = argv[++i];
        else if (!strcmp(argv[i], "--device") && i + 1 < argc)
            device = argv[++i];
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            only = argv[++i];
        else {
            fprintf(stderr, "usage: bench_adapt [--meshes a,b] [--repeat K] [--out DIR] "
                            "[--device FILE] [--only table|granularity|eps|needed|overhead|"
                            "quality|table1]\n");
            return 2;
        }
    }
    repeat = repeat < 1 ? 1 : repeat > 63 ? 63 : repeat;
    double cc[51];
    for (int i = 0; i < 51; i++) {
        const double t0 = now_ms();
        cc[i] = now_ms() - t0;
    }
    clock_cost = median(cc, 51);
    printf("Clock reading cost taken off every interval: %.2f us\n", 1e3 * clock_cost);
    WssDeviceProfile prof;
    char err[512];
    const int have_prof = RUN("table1") &&
        wss_profile_obtain(device, WSS_PROFILE_DESKTOP, W, H, stderr, &prof, err, sizeof err) == 0;
    if (!have_prof)
        fprintf(stderr, "no device profile (%s): the rule column is left out\n", err);
    char list[1024];
    snprintf(list, sizeof list, "%s", meshes);
    int bad = 0;
    for (char *name = strtok(list, ","); name; name = strtok(NULL, ",")) {
        Obj o;
        if (obj_open(&o, name)) {
            obj_close(&o);
            continue;
        }
        if (RUN("table"))
            bad += table_counts(&o);
        if (RUN("granularity"))
            granularity(&o);
        if (RUN("eps"))
            eps_switch(&o, LMAX);
        if (RUN("needed"))
            needed(&o);
        if (RUN("overhead"))
            overhead(&o);
        if (RUN("quality"))
            quality(&o, dir);
        if (RUN("table1"))
            table1(&o, have_prof ? &prof : NULL);
        fflush(stdout);
        obj_close(&o);
    }
    char cmd[8192];
    snprintf(cmd, sizeof cmd,
             "cd '%s' && gnuplot -e \"set terminal pngcairo size 1200,500; set output "
             "'adapt-quality.png'; set multiplot layout 1,2; set key bottom right; set xlabel "
             "'triangles'; set ylabel 'image PSNR (dB)'; set logscale x; plot for [f in "
             "system('ls adapt-quality-*.dat')] for [m=0:3] f using ((\\$1==m)?\\$4:1/0):6 "
             "title sprintf('%%s %%s', f[15:strlen(f)-4], m==0?'uniform':m==1?'curvature':m==2?'view-dep.':'detail') "
             "with points; set xlabel 'frame ms'; plot for [f in system('ls adapt-quality-*.dat')] "
             "for [m=0:3] f using ((\\$1==m)?\\$5:1/0):6 title sprintf('%%s %%s', "
             "f[15:strlen(f)-4], m==0?'uniform':m==1?'curvature':m==2?'view-dep.':'detail') with points; unset "
             "multiplot\" 2>/dev/null",
             dir);
    if (RUN("quality") && system(cmd) != 0)
        fprintf(stderr, "gnuplot did not run: no adapt-quality.png\n");
    return bad ? 1 : 0;
}
