/* Automatic calibration of Equation 1 (Tack et al. 2004, section 4.3) on the
 * built-in renderer: a clipped torus with rejection off (Tfixed, TMP), a
 * culled one without and with lights (TVL, TL), and per rendering mode
 * rectangles of triangles of several counts, sizes and places (TRF, TRS, TRP
 * fitted together, so that TRF is not left to an intercept). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "wss_control.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_CONFIGS 64

typedef struct CalMesh {
    WssRenderMesh m;
    float *pos, *nrm, *uv;
    int32_t *xpos, *tri;
    float bounds[6];
} CalMesh;

static void say(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void say(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

static double clock_ms(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double now_ms(void) { return clock_ms(CLOCK_MONOTONIC); }

static void mesh_free(CalMesh *c)
{
    free(c->pos), free(c->nrm), free(c->uv), free(c->xpos), free(c->tri);
    memset(c, 0, sizeof *c);
}

static int mesh_alloc(CalMesh *c, int32_t nv, int32_t nf)
{
    memset(c, 0, sizeof *c);
    c->pos = malloc((size_t)nv * 3 * sizeof *c->pos);
    c->nrm = malloc((size_t)nv * 3 * sizeof *c->nrm);
    c->uv = malloc((size_t)nv * 2 * sizeof *c->uv);
    c->xpos = malloc((size_t)nv * 3 * sizeof *c->xpos);
    c->tri = malloc((size_t)nf * 3 * sizeof *c->tri);
    if (!c->pos || !c->nrm || !c->uv || !c->xpos || !c->tri) {
        mesh_free(c);
        return WSS_ERR_NOMEM;
    }
    c->m.nv = nv, c->m.nf = nf;
    return 0;
}

/* Normals, texture coordinates, the fixed-point copy and the bounds: all
 * made once, so that no frame pays for them. */
static int mesh_finish(CalMesh *c)
{
    wss_render_vertex_normals(c->m.nv, c->pos, c->m.nf, c->tri, c->nrm);
    wss_render_planar_uv(c->m.nv, c->pos, c->uv);
    int rc = wss_render_to_fixed(c->m.nv, c->pos, c->xpos);
    if (rc)
        return rc;
    for (int k = 0; k < 3; k++)
        c->bounds[k] = c->bounds[k + 3] = c->pos[k];
    for (int32_t i = 1; i < c->m.nv; i++)
        for (int k = 0; k < 3; k++) {
            float v = c->pos[3 * i + k];
            c->bounds[k] = v < c->bounds[k] ? v : c->bounds[k];
            c->bounds[k + 3] = v > c->bounds[k + 3] ? v : c->bounds[k + 3];
        }
    c->m.pos = c->pos, c->m.normal = c->nrm, c->m.tri = c->tri, c->m.xpos = c->xpos;
    c->m.bounds = c->bounds, c->m.uv = NULL;
    return 0;
}

/* A torus of nu x nv quads (V = nu nv, F = 2 V, as on real closed meshes),
 * radii 1 and 0.4, in the z = 0 plane. */
static int make_torus(CalMesh *c, int nu, int nv)
{
    int rc = mesh_alloc(c, nu * nv, 2 * nu * nv);
    if (rc)
        return rc;
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv, r = 1.0 + 0.4 * cos(b);
            float *p = c->pos + 3 * (i * nv + j);
            p[0] = (float)(r * cos(a)), p[1] = (float)(r * sin(a)), p[2] = (float)(0.4 * sin(b));
        }
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            int32_t a = i * nv + j, b = ((i + 1) % nu) * nv + j, d = i * nv + (j + 1) % nv,
                    e = ((i + 1) % nu) * nv + (j + 1) % nv;
            int32_t *t = c->tri + 6 * (i * nv + j);
            t[0] = a, t[1] = b, t[2] = e, t[3] = a, t[4] = e, t[5] = d;
        }
    return mesh_finish(c);
}

/* A deterministic uniform variate in [-0.5, 0.5) (xorshift64*). */
static double jitter(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    *state = x;
    return (double)((x * 0x2545F4914F6CDD1Dull) >> 11) / 9007199254740992.0 - 0.5;
}

/* An n x n grid of quads over [x0, x1] x [y0, y1] at z = 0, facing +z. The
 * inner vertices are moved at random by up to 0.35 of a cell each way: with
 * triangles of one shape, span lengths repeat and the rasteriser's branches
 * are all predicted, which real meshes never allow (the span cost fitted on
 * a regular grid came out at a third of a real mesh's). */
static int make_rect(CalMesh *c, int n, double x0, double x1, double y0, double y1)
{
    int rc = mesh_alloc(c, (n + 1) * (n + 1), 2 * n * n);
    if (rc)
        return rc;
    uint64_t st = 0x9E3779B97F4A7C15ull ^ (uint64_t)n;
    for (int i = 0; i <= n; i++)
        for (int j = 0; j <= n; j++) {
            float *p = c->pos + 3 * (i * (n + 1) + j);
            double u = j, v = i;
            if (i > 0 && i < n && j > 0 && j < n)
                u += 0.7 * jitter(&st), v += 0.7 * jitter(&st);
            p[0] = (float)(x0 + (x1 - x0) * u / n);
            p[1] = (float)(y0 + (y1 - y0) * v / n);
            p[2] = 0.0f;
        }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            int32_t a = i * (n + 1) + j, b = a + 1, d = a + n + 1, e = d + 1;
            int32_t *t = c->tri + 6 * (i * n + j);
            t[0] = a, t[1] = b, t[2] = e, t[3] = a, t[4] = e, t[5] = d;
        }
    rc = mesh_finish(c);
    if (!rc)
        for (int32_t v = 0; v < c->m.nv; v++) /* a flat sheet: the exact normal */
            c->nrm[3 * v] = 0, c->nrm[3 * v + 1] = 0, c->nrm[3 * v + 2] = 1;
    return rc;
}

/* The calibration camera: from (0, 0, D) down -z, 45 degrees vertical field. */
#define CAM_D 4.0
static void cal_camera(int w, int h, WssCamera *cam, double *half_w, double *half_h)
{
    memset(cam, 0, sizeof *cam);
    double n = 0.1, f = 100.0, t = n * tan(22.5 * M_PI / 180.0), r = t * w / h;
    wss_frustum(-r, r, -t, t, n, f, cam->proj);
    for (int i = 0; i < 4; i++)
        cam->view[i * 5] = 1.0f;
    cam->view[14] = (float)-CAM_D;
    cam->znear = (float)n, cam->zfar = (float)f;
    *half_w = r * CAM_D / n, *half_h = t * CAM_D / n;
}

/* Median frame time (clear, draw, end) of `repeats` frames after one warm-up;
 * the counters of the last frame go to k. */
static double time_frames(WssRender *r, const CalMesh *c, const float *model,
                          const WssCamera *cam, int repeats, int wall, WssRenderCounters *k,
                          int64_t *frames)
{
    double t[64];
    if (repeats > 64)
        repeats = 64;
    clockid_t id = wall ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
    for (int i = -1; i < repeats; i++) {
        double t0 = clock_ms(id);
        wss_render_begin_frame(r);
        wss_render_draw(r, &c->m, model, cam, NULL);
        wss_render_end_frame(r, k);
        double t1 = clock_ms(id);
        if (i >= 0)
            t[i] = t1 - t0;
    }
    *frames += repeats + 1;
    return wss_median(t, repeats);
}

static void to_constant(const WssFit *f, int j, WssConstant *c)
{
    c->value = f->coef[j];
    c->se = f->se[j];
    c->r2 = f->r2;
    c->resid_rms = f->resid_rms;
    c->resid_max = f->resid_max;
    c->n = f->n;
    c->used = f->used;
}

void wss_calibrate_default_settings(WssCalibrateSettings *s)
{
    memset(s, 0, sizeof *s);
    s->profile = WSS_PROFILE_DESKTOP;
    s->width = 640;
    s->height = 480;
    s->repeats = 7;
    s->max_triangles = 1000000;
    s->modes = (1u << WSS_MODE_COUNT) - 1;
}

/* The torus sizes of the vertex stages: geometric from 2,000 triangles to the
 * largest count asked for. */
static int torus_sizes(int64_t max_tris, int sizes[][2])
{
    int n = 0;
    for (double f = 2000; f <= (double)max_tris * 1.001 && n < 9; f *= 2.3) {
        int nu = (int)sqrt(f / 2 * 2.5); /* the long way round gets more quads */
        int nv = (int)(f / 2 / nu);
        nu = nu < 8 ? 8 : nu, nv = nv < 4 ? 4 : nv;
        sizes[n][0] = nu, sizes[n][1] = nv;
        n++;
    }
    return n;
}

/* One vertex stage: T = c + V x over the torus sizes. */
static int vertex_stage(WssRender *r, const WssCalibrateSettings *cs, const WssCamera *cam,
                        const float *model, int sizes[][2], int nsizes, WssFit *fit,
                        double *pshaded, int64_t *frames)
{
    double X[2 * 16], y[16], evals = 0, hits = 0;
    for (int i = 0; i < nsizes; i++) {
        CalMesh c;
        int rc = make_torus(&c, sizes[i][0], sizes[i][1]);
        if (rc)
            return rc;
        WssRenderCounters k;
        y[i] = time_frames(r, &c, model, cam, cs->repeats, cs->wall_clock, &k, frames);
        X[2 * i] = 1.0;
        X[2 * i + 1] = (double)k.V;
        evals += (double)k.light_evals, hits += (double)k.light_hits;
        if (cs->log)
            fprintf(cs->log, "  V %8lld  clipped %8lld  culled %8lld  %8.3f ms\n",
                    (long long)k.V, (long long)k.clipped, (long long)k.culled, y[i]);
        mesh_free(&c);
    }
    if (pshaded)
        *pshaded = evals > 0 ? hits / evals : 0.5;
    return wss_fit_linear(nsizes, 2, X, y, y, 4.0, fit);
}

/* One mode's rectangles: T - Tfixed - V x3 = setup TRF + S TRS + P TRP. */
static int mode_stage(WssRender *r, const WssCalibrateSettings *cs, const WssCamera *cam,
                      double hw, double hh, double tfixed, double x3, int textured,
                      WssFit *fit, int64_t *frames)
{
    static const int grid[] = { 4, 16, 45, 128, 360, 707 };
    /* rectangle width and height as fractions of the image, and centre offsets */
    static const double rect[][4] = {
        { 0.94, 0.92, 0.0, 0.0 },  { 0.5, 0.5, 0.2, -0.15 }, { 0.94, 0.12, 0.0, 0.3 },
        { 0.1, 0.92, -0.35, 0.0 }, { 0.25, 0.25, -0.3, 0.3 },
    };
    const int nrect = (int)(sizeof rect / sizeof rect[0]);
    double X[3 * MAX_CONFIGS], y[MAX_CONFIGS], T[MAX_CONFIGS];
    int n = 0;
    for (size_t g = 0; g < sizeof grid / sizeof grid[0]; g++) {
        int q = grid[g];
        if (2.0 * q * q > (double)cs->max_triangles * 1.001 && g > 2)
            break;
        for (int k = 0; k < nrect && n < MAX_CONFIGS; k++) {
            double cx = rect[k][2] * 2 * hw, cy = rect[k][3] * 2 * hh;
            double w = rect[k][0] * hw, h = rect[k][1] * hh;
            CalMesh c;
            int rc = make_rect(&c, q, cx - w, cx + w, cy - h, cy + h);
            if (rc)
                return rc;
            /* texture coordinates only where the mode uses them: they change
             * the lighting path a mesh takes */
            if (textured)
                c.m.uv = c.uv;
            WssRenderCounters kc;
            double t = time_frames(r, &c, NULL, cam, cs->repeats, cs->wall_clock, &kc, frames);
            T[n] = t;
            y[n] = t - tfixed - (double)kc.V * x3;
            X[3 * n] = (double)kc.setup;
            X[3 * n + 1] = (double)kc.S;
            X[3 * n + 2] = (double)kc.P;
            if (cs->log)
                fprintf(cs->log, "  F %8lld  setup %8lld  S %7lld  P %7lld  %8.3f ms\n",
                        (long long)kc.F, (long long)kc.setup, (long long)kc.S,
                        (long long)kc.P, t);
            n++;
            mesh_free(&c);
        }
    }
    return wss_fit_linear(n, 3, X, y, T, 4.0, fit);
}

int wss_calibrate(const WssCalibrateSettings *cs, WssDeviceProfile *out, char *err,
                  size_t errlen)
{
    memset(out, 0, sizeof *out);
    double t_start = now_ms();
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = cs->width, s.height = cs->height, s.profile = cs->profile;
    s.object_rejection = 0;
    WssRender *r = NULL;
    int rc = wss_render_open(&r, &s);
    if (rc) {
        say(err, errlen, "calibration: cannot open the renderer: %s", wss_render_strerror(rc));
        return rc;
    }
    WssCamera cam;
    double hw, hh;
    cal_camera(cs->width, cs->height, &cam, &hw, &hh);
    int sizes[16][2];
    int nsizes = torus_sizes(cs->max_triangles, sizes);
    WssFit f1, f2, f3;
    int64_t frames = 0;

    /* 1: wholly outside the left plane, nothing rejected: Tfixed + V TMP */
    float away[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    away[12] = (float)(-4.0 * hw);
    if (cs->log)
        fprintf(cs->log, "stage 1: clipped mesh, object rejection off (Tfixed, TMP)\n");
    rc = vertex_stage(r, cs, &cam, away, sizes, nsizes, &f1, NULL, &frames);
    /* 2: inside, both faces culled, lighting on with no light: + V TVL */
    if (!rc) {
        for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
            s.lights[i].enabled = 0;
        s.cull = WSS_CULL_BOTH;
        rc = wss_render_configure(r, &s);
        if (cs->log)
            fprintf(cs->log, "stage 2: culled mesh, lighting on, no lights (TVL)\n");
        if (!rc)
            rc = vertex_stage(r, cs, &cam, NULL, sizes, nsizes, &f2, NULL, &frames);
    }
    /* 3: the default light on: + V L pshaded TL */
    if (!rc) {
        s.lights[0].enabled = 1;
        rc = wss_render_configure(r, &s);
        if (cs->log)
            fprintf(cs->log, "stage 3: culled mesh, the default light (TL)\n");
        if (!rc)
            rc = vertex_stage(r, cs, &cam, NULL, sizes, nsizes, &f3, &out->pshaded, &frames);
    }
    if (rc) {
        wss_render_close(r);
        say(err, errlen, "calibration: a vertex stage failed: %s", wss_render_strerror(rc));
        return rc;
    }
    to_constant(&f1, 0, &out->tfixed);
    to_constant(&f1, 1, &out->tmp);
    to_constant(&f2, 1, &out->tvl);
    out->tvl.value = f2.coef[1] - f1.coef[1];
    out->tvl.se = sqrt(f2.se[1] * f2.se[1] + f1.se[1] * f1.se[1]);
    to_constant(&f3, 1, &out->tl);
    double ps = out->pshaded > 0 ? out->pshaded : 0.5;
    out->tl.value = (f3.coef[1] - f2.coef[1]) / ps;
    out->tl.se = sqrt(f3.se[1] * f3.se[1] + f2.se[1] * f2.se[1]) / ps;
    out->runs = 3;

    /* 4: per mode, the rectangles, drawn with the light of stage 3 */
    s.cull = WSS_CULL_BACK;
    WssTexture tex = { 0 };
    int tsize = cs->profile == WSS_PROFILE_MOBILE ? WSS_RENDER_MAX_TEXTURE_MOBILE : 256;
    rc = wss_texture_checker(&tex, tsize, 8, 0xffffffffu, 0xff2040c0u);
    if (!rc)
        rc = wss_render_set_texture(r, &tex);
    wss_texture_free(&tex);
    for (int m = 0; !rc && m < WSS_MODE_COUNT; m++) {
        if (!(cs->modes & (1u << m)) || !wss_model_mode_supported(cs->profile, m))
            continue;
        wss_model_mode_apply(m, &s);
        rc = wss_render_configure(r, &s);
        if (cs->log)
            fprintf(cs->log, "stage %d: rectangles, mode %s (TRF, TRS, TRP)\n", out->runs + 1,
                    wss_model_mode_name(m));
        WssFit f4;
        if (!rc)
            rc = mode_stage(r, cs, &cam, hw, hh, f1.coef[0], f3.coef[1],
                            s.shading == WSS_SHADE_TEXTURE, &f4, &frames);
        if (rc)
            break;
        to_constant(&f4, 0, &out->trf[m]);
        to_constant(&f4, 1, &out->trs[m]);
        to_constant(&f4, 2, &out->trp[m]);
        out->have_mode[m] = 1;
        out->runs++;
    }
    wss_render_close(r);
    if (rc) {
        say(err, errlen, "calibration: a rectangle stage failed: %s", wss_render_strerror(rc));
        return rc;
    }
    out->version = WSS_DEVICE_PROFILE_VERSION;
    out->profile = cs->profile;
    out->width = cs->width, out->height = cs->height;
    wss_profile_host(out->host, sizeof out->host);
    snprintf(out->build, sizeof out->build, "%s", wss_profile_build_id());
    time_t now = time(NULL);
    struct tm tmv;
    gmtime_r(&now, &tmv);
    strftime(out->date, sizeof out->date, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    out->frames = frames;
    out->scale = 1.0;
    out->seconds = (now_ms() - t_start) / 1000.0;
    return 0;
}

int wss_profile_drift_check(WssDeviceProfile *p, double max_ms, double *ratio)
{
    if (max_ms <= 0)
        max_ms = 500;
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = p->width, s.height = p->height, s.profile = p->profile;
    wss_model_mode_apply(WSS_MODE_SMOOTH, &s);
    WssRender *r = NULL;
    int rc = wss_render_open(&r, &s);
    if (rc)
        return rc;
    WssCamera cam;
    double hw, hh;
    cal_camera(p->width, p->height, &cam, &hw, &hh);
    CalMesh c;
    rc = make_torus(&c, 160, 64);
    if (rc) {
        wss_render_close(r);
        return rc;
    }
    /* as many frames as fit in max_ms, at least 5 */
    double t[64], pred = 0;
    int n = 0;
    double start = now_ms();
    while (n < 64 && (n < 5 || now_ms() - start < max_ms)) {
        WssRenderCounters k;
        double t0 = now_ms();
        wss_render_begin_frame(r);
        wss_render_draw(r, &c.m, NULL, &cam, NULL);
        wss_render_end_frame(r, &k);
        t[n++] = now_ms() - t0;
        WssWorkload w;
        wss_workload_from_counters(&k, &s, &w);
        double keep = p->scale;
        p->scale = 1.0;
        pred = wss_model_frame_ms(p, &w, 1);
        p->scale = keep;
    }
    mesh_free(&c);
    wss_render_close(r);
    double meas = wss_median(t + 1, n - 1); /* the first frame warms the caches */
    if (!(pred > 0))
        return WSS_ERR_INVAL;
    p->scale = meas / pred;
    if (ratio)
        *ratio = p->scale;
    return 0;
}
