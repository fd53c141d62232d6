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

#define MAX_CONFIGS 128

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

/* A deterministic uniform variate in [-0.5, 0.5) (xorshift64*). */
static double jitter(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    *state = x;
    return (double)((x * 0x2545F4914F6CDD1Dull) >> 11) / 9007199254740992.0 - 0.5;
}

/* A torus of nu x nv quads (V = nu nv, F = 2 V, as on real closed meshes),
 * radii 1 and 0.4, in the z = 0 plane; jit > 0 moves each vertex by up to
 * jit / 2 of a quad along both angles and the tube's radius by up to jit / 2
 * of it, so that triangles have the irregular sizes and slopes of a scan. */
static int make_torus_jittered(CalMesh *c, int nu, int nv, double jit, uint64_t seed)
{
    int rc = mesh_alloc(c, nu * nv, 2 * nu * nv);
    if (rc)
        return rc;
    uint64_t st = 0xA0761D6478BD642Full ^ (seed * 0xE7037ED1A0B428DBull);
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++) {
            double du = jit > 0 ? jit * jitter(&st) : 0, dv = jit > 0 ? jit * jitter(&st) : 0;
            double dr = jit > 0 ? 1.0 + jit * jitter(&st) : 1.0;
            double a = 2 * M_PI * (i + du) / nu, b = 2 * M_PI * (j + dv) / nv;
            double r = 1.0 + 0.4 * dr * cos(b);
            float *p = c->pos + 3 * (i * nv + j);
            p[0] = (float)(r * cos(a)), p[1] = (float)(r * sin(a));
            p[2] = (float)(0.4 * dr * sin(b));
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

static int make_torus(CalMesh *c, int nu, int nv) { return make_torus_jittered(c, nu, nv, 0, 0); }

/* An nx x ny grid of quads (nx columns, ny rows), a rectangle of half-sizes
 * hx, hy about (cx, cy) turned by `angle` radians in the z = 0 plane, facing
 * +z. The inner vertices are moved at random by up to jit / 2 of a cell each
 * way: with triangles of one shape, span lengths repeat and the rasteriser's
 * branches are all predicted, which real meshes never allow (the span cost
 * fitted on a regular grid came out at a third of a real mesh's); the turn
 * and the jitter give the fit the mix of shapes, slopes and sizes that meshes
 * have. Unequal nx and ny make cells taller than wide (few set-up triangles of
 * many rows each) or wider than tall (many of a row or two). */
static int make_grid(CalMesh *c, int nx, int ny, double cx, double cy, double hx, double hy,
                     double angle, double jit, uint64_t seed)
{
    int rc = mesh_alloc(c, (nx + 1) * (ny + 1), 2 * nx * ny);
    if (rc)
        return rc;
    /* square grids keep the sequence they always had (the reference frames) */
    uint64_t st = 0x9E3779B97F4A7C15ull ^ (uint64_t)nx ^ (nx == ny ? 0 : (uint64_t)ny << 20) ^
                  (seed * 0xD1B54A32D192ED03ull);
    double ca = cos(angle), sa = sin(angle);
    for (int i = 0; i <= ny; i++)
        for (int j = 0; j <= nx; j++) {
            float *p = c->pos + 3 * (i * (nx + 1) + j);
            double u = j, v = i;
            if (i > 0 && i < ny && j > 0 && j < nx)
                u += jit * jitter(&st), v += jit * jitter(&st);
            double x = hx * (2.0 * u / nx - 1.0), y = hy * (2.0 * v / ny - 1.0);
            p[0] = (float)(cx + ca * x - sa * y);
            p[1] = (float)(cy + sa * x + ca * y);
            p[2] = 0.0f;
        }
    for (int i = 0; i < ny; i++)
        for (int j = 0; j < nx; j++) {
            int32_t a = i * (nx + 1) + j, b = a + 1, d = a + nx + 1, e = d + 1;
            int32_t *t = c->tri + 6 * (i * nx + j);
            t[0] = a, t[1] = b, t[2] = e, t[3] = a, t[4] = e, t[5] = d;
        }
    rc = mesh_finish(c);
    if (!rc)
        for (int32_t v = 0; v < c->m.nv; v++) /* a flat sheet: the exact normal */
            c->nrm[3 * v] = 0, c->nrm[3 * v + 1] = 0, c->nrm[3 * v + 2] = 1;
    return rc;
}

static int make_rect(CalMesh *c, int n, double cx, double cy, double hx, double hy,
                     double angle, double jit, uint64_t seed)
{
    return make_grid(c, n, n, cx, cy, hx, hy, angle, jit, seed);
}

/* The textured modes' texture: a checker as large as the profile allows
 * (the mobile pipeline's limit), set on r. */
static int set_checker(WssRender *r, WssRenderProfile profile)
{
    WssTexture tex = { 0 };
    int tsize = profile == WSS_PROFILE_MOBILE ? WSS_RENDER_MAX_TEXTURE_MOBILE : 256;
    int rc = wss_texture_checker(&tex, tsize, 8, 0xffffffffu, 0xff2040c0u);
    if (!rc)
        rc = wss_render_set_texture(r, &tex);
    wss_texture_free(&tex);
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

/* Frames with nothing drawn (the clear and the end of the frame, which every
 * frame pays): their median, and its standard error from the median absolute
 * deviation. */
static void empty_frame(WssRender *r, const WssCalibrateSettings *cs, double *ms, double *se,
                        int64_t *frames)
{
    enum { N = 31 };
    double t[N], d[N];
    clockid_t id = cs->wall_clock ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
    WssRenderCounters k;
    for (int i = -2; i < N; i++) {
        double t0 = clock_ms(id);
        wss_render_begin_frame(r);
        wss_render_end_frame(r, &k);
        double t1 = clock_ms(id);
        if (i >= 0)
            t[i] = t1 - t0;
    }
    *frames += N + 2;
    double m = wss_median(t, N);
    for (int i = 0; i < N; i++)
        d[i] = fabs(t[i] - m);
    /* 1.4826 MAD is sigma for normal noise; the median's error is 1.25 sigma / sqrt(N) */
    *ms = m;
    *se = 1.25 * 1.4826 * wss_median(d, N) / sqrt((double)N);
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
    /* Equation 1's own terms by default. The drawn triangles' cost (Fd TRD)
     * describes this renderer better than the per-set-up-triangle TRF (a
     * set-up triangle that covers no pixel centre stops after its box test;
     * fitted over the tall, wide, mesh-order and near-plane shapes, TRF comes
     * out at 0-6 ns and not significant, a drawn triangle at ~50 ns), and
     * replayed on recorded frames it lowered the pooled error by 0.05-0.4
     * points; but estimating Fd on the base mesh costs the player 0.2-0.45
     * points of frame time, which took the curvature adaptation's overhead
     * on house above 3%, and live rounds of both profiles side by side did
     * not tell them apart (RESULTS.md, "The triangle stages calibrated on
     * shapes that scenes draw" and "Equation 1's terms by default again").
     * By the rule of modelling no more than the scenes need, TRD, the span
     * and the fast-light terms are opt-in (--terms). */
    s->terms = 0;
    s->shapes = WSS_SHAPES_ALL;
    s->tfixed_empty = 1;
}

/* The torus sizes of the vertex stages: geometric from 2,000 triangles to the
 * largest count asked for. */
static int torus_sizes(int64_t max_tris, int sizes[][2])
{
    /* steps of 2.3x, smaller when the largest count leaves fewer than six
     * sizes (the fits need more samples than coefficients) */
    double top = (double)max_tris > 4000 ? (double)max_tris : 4000;
    double step = pow(top / 2000.0, 1.0 / 5.0);
    step = step > 2.3 ? 2.3 : step;
    int n = 0;
    for (double f = 2000; f <= top * 1.001 && n < 9; f *= step) {
        int nu = (int)sqrt(f / 2 * 2.5); /* the long way round gets more quads */
        int nv = (int)(f / 2 / nu);
        nu = nu < 8 ? 8 : nu, nv = nv < 4 ? 4 : nv;
        sizes[n][0] = nu, sizes[n][1] = nv;
        n++;
    }
    return n;
}

/* Enables lights first .. first + n - 1 (directional, towards +z in eye
 * space), the others off. */
static void set_lights(WssRenderSettings *s, int first, int n)
{
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        s->lights[i].enabled = i >= first && i < first + n;
}

/* One vertex stage: T = c + V x (+ light evaluations y when several light
 * counts are run) over the torus sizes; nl light counts (lights from index
 * 1, which keeps the renderer off its one-light fast path), or nl = 0: the
 * settings as they are. */
static int vertex_stage(WssRender *r, WssRenderSettings *s, const WssCalibrateSettings *cs,
                        const WssCamera *cam, const float *model, int sizes[][2], int nsizes,
                        const int *lights, int nl, WssFit *fit, double *pshaded,
                        int64_t *frames)
{
    double X[3 * 48], y[48], evals = 0, hits = 0;
    int n = 0, k = nl > 1 ? 3 : 2;
    for (int li = 0; li < (nl ? nl : 1); li++) {
        if (nl) {
            set_lights(s, 1, lights[li]);
            int rc = wss_render_configure(r, s);
            if (rc)
                return rc;
        }
        /* the largest sizes once per light count only where they are needed */
        int every = nl > 1 && nsizes >= 6 ? 2 : 1;
        for (int i = every > 1 ? li % 2 : 0; i < nsizes && n < 48; i += every) {
            CalMesh c;
            int rc = make_torus(&c, sizes[i][0], sizes[i][1]);
            if (rc)
                return rc;
            WssRenderCounters kc;
            y[n] = time_frames(r, &c, model, cam, cs->repeats, cs->wall_clock, &kc, frames);
            X[k * n] = 1.0;
            X[k * n + 1] = (double)kc.V;
            if (k == 3)
                X[k * n + 2] = (double)kc.light_evals;
            evals += (double)kc.light_evals, hits += (double)kc.light_hits;
            if (cs->log)
                fprintf(cs->log, "  V %8lld  clipped %8lld  culled %8lld  light evals %8lld  "
                        "%8.3f ms\n", (long long)kc.V, (long long)kc.clipped,
                        (long long)kc.culled, (long long)kc.light_evals, y[n]);
            n++;
            mesh_free(&c);
        }
    }
    if (pshaded)
        *pshaded = evals > 0 ? hits / evals : 0.5;
    return wss_fit_linear(n, k, X, y, y, 4.0, fit);
}

/* The rectangles of the triangle stages: half-width and half-height as
 * fractions of the view's, the centre in fractions of its full size, the
 * turn in degrees and the jitter (each inside the view: no clipping). The
 * jitter is strong everywhere: with a regular and a lightly jittered grid
 * among them, the common fit over-predicted those by 24-30% and
 * under-predicted the jittered ones (span lengths that repeat let the
 * rasteriser's branches be predicted, which real meshes do not allow). */
static const double rects[][6] = {
    { 0.94, 0.92, 0.0, 0.0, 0, 0.7 },     { 0.5, 0.5, 0.05, -0.15, 20, 0.7 },
    { 0.94, 0.12, 0.0, 0.3, 0, 0.7 },     { 0.1, 0.92, -0.35, 0.0, 0, 0.7 },
    { 0.25, 0.25, -0.3, 0.25, 45, 0.7 },  { 0.06, 0.06, 0.3, 0.25, 30, 0.7 },
    { 0.7, 0.35, 0.0, -0.15, -15, 0.6 },  { 0.35, 0.7, 0.15, 0.05, 70, 0.7 },
    { 0.15, 0.5, 0.35, -0.1, 10, 0.7 },
};
static const int grids[] = { 3, 8, 20, 45, 100, 220, 500 };

/* Grids of unequal cells, as the rectangles above plus columns and rows: on
 * square cells the set-up triangles and the rows they visit grow together
 * (rows = set-up triangles x cell height), so the fit could not tell a
 * triangle's cost from its rows' (the desktop's TRF came out at 0 or below
 * and TRS took the triangles' cost; clip-sweep's near-plane frames, ~40
 * set-up triangles of ~70 rows each, were then over-priced by 13-26%,
 * RESULTS.md "The worst frames"). Tall cells give few triangles of hundreds
 * of rows and a few pixels each; wide cells many triangles of a row or two
 * with long spans. */
static const double grids_aniso[][8] = {
    { 0.9, 0.9, 0.0, 0.0, 0, 0.5, 64, 2 },     { 0.3, 0.9, -0.2, 0.0, 3, 0.5, 40, 3 },
    { 0.1, 0.8, 0.3, 0.0, -4, 0.5, 16, 2 },    { 0.05, 0.6, -0.35, 0.0, 2, 0.5, 8, 1 },
    { 0.6, 0.5, 0.1, 0.1, 8, 0.5, 96, 4 },     { 0.2, 0.9, 0.0, 0.0, -6, 0.5, 24, 1 },
    { 0.9, 0.4, 0.0, 0.2, 0, 0.5, 180, 6 },    { 0.5, 0.9, 0.0, 0.0, 12, 0.4, 150, 2 },
    { 0.9, 0.9, 0.0, 0.0, 0, 0.5, 2, 200 },    { 0.5, 0.5, 0.1, -0.1, 4, 0.5, 4, 150 },
    { 0.9, 0.2, 0.0, 0.3, -3, 0.5, 3, 60 },    { 0.3, 0.3, -0.2, 0.2, 88, 0.5, 40, 3 },
    { 0.9, 0.9, 0.0, 0.0, 0, 0.5, 8, 400 },    { 0.7, 0.7, 0.0, 0.0, 30, 0.6, 60, 240 },
    { 0.7, 0.7, 0.0, 0.0, -20, 0.6, 240, 60 },
};

/* Jittered tori in mesh order, seen whole (back faces culled, silhouettes,
 * triangles of every slope): quads around the ring x scale. */
static const int tori_mesh[][2] = { { 40, 20 }, { 100, 50 }, { 240, 120 } };
static const double tori_scale[] = { 1.0, 0.4, 0.15 };

/* A few large triangles across the near plane: a floor under the eye
 * (height below it, columns, rows), a wall beside it (negative height: the
 * distance to its side), both from 20 units ahead to 2 behind; and a coarse
 * torus around the eye. The clipper makes their triangles, which cover
 * hundreds of rows each. */
static const double near_planes[][3] = {
    { 0.3, 2, 2 }, { 0.3, 4, 4 }, { 0.8, 3, 6 }, { 0.15, 6, 6 }, { 0.5, 8, 8 },
    { -0.25, 2, 4 }, { -0.6, 4, 4 },
};
static const int near_tori[][2] = { { 12, 6 }, { 40, 20 } };

/* The configuration list: kind and index into its table. */
enum { CFG_RECT, CFG_ANISO, CFG_TORUS, CFG_NEAR_PLANE, CFG_NEAR_TORUS };
static const char *const kind_names[] = { "rect", "aniso", "mesh", "near", "near" };
typedef struct TriConfig {
    int kind, a, b;
} TriConfig;
#define COUNT(t) ((int)(sizeof t / sizeof t[0]))

static int list_configs(const WssCalibrateSettings *cs, TriConfig *out, int max)
{
    int n = 0;
    unsigned sh = cs->shapes ? cs->shapes : WSS_SHAPES_ALL;
    if (sh & WSS_SHAPES_RECT)
        for (int g = 0; g < COUNT(grids); g++) {
            int q = grids[g];
            if (2.0 * q * q > (double)cs->max_triangles * 1.001 && g > 2)
                break;
            for (int i = 0; i < COUNT(rects) && n < max; i++)
                out[n++] = (TriConfig){ CFG_RECT, g, i };
        }
    if (sh & WSS_SHAPES_ANISO)
        for (int i = 0; i < COUNT(grids_aniso) && n < max; i++)
            if (2.0 * grids_aniso[i][6] * grids_aniso[i][7] <= (double)cs->max_triangles)
                out[n++] = (TriConfig){ CFG_ANISO, i, 0 };
    if (sh & WSS_SHAPES_MESH)
        for (int i = 0; i < COUNT(tori_mesh); i++)
            for (int j = 0; j < COUNT(tori_scale) && n < max; j++)
                if (2.0 * tori_mesh[i][0] * tori_mesh[i][1] <= (double)cs->max_triangles)
                    out[n++] = (TriConfig){ CFG_TORUS, i, j };
    if (sh & WSS_SHAPES_NEAR) {
        for (int i = 0; i < COUNT(near_planes) && n < max; i++)
            out[n++] = (TriConfig){ CFG_NEAR_PLANE, i, 0 };
        for (int i = 0; i < COUNT(near_tori) && n < max; i++)
            out[n++] = (TriConfig){ CFG_NEAR_TORUS, i, 0 };
    }
    return n;
}

/* Moves every vertex by x -> R x + t (R: rows of a rotation) and remakes the
 * normals, the fixed-point copy and the bounds. */
static int place(CalMesh *c, const double R[9], const double t[3])
{
    for (int32_t v = 0; v < c->m.nv; v++) {
        float *p = c->pos + 3 * v;
        double x = p[0], y = p[1], z = p[2];
        for (int k = 0; k < 3; k++)
            p[k] = (float)(R[3 * k] * x + R[3 * k + 1] * y + R[3 * k + 2] * z + t[k]);
    }
    return mesh_finish(c);
}

/* Configuration f as a mesh in world space (the calibration camera at
 * z = CAM_D looking down -z). */
static int make_config(const TriConfig *f, double hw, double hh, CalMesh *c)
{
    int rc;
    if (f->kind == CFG_RECT) {
        const double *r = rects[f->b];
        return make_rect(c, grids[f->a], r[2] * 2 * hw, r[3] * 2 * hh, r[0] * hw, r[1] * hh,
                         r[4] * M_PI / 180.0, r[5], (uint64_t)(f->a * 16 + f->b));
    }
    if (f->kind == CFG_ANISO) {
        const double *r = grids_aniso[f->a];
        return make_grid(c, (int)r[6], (int)r[7], r[2] * 2 * hw, r[3] * 2 * hh, r[0] * hw,
                         r[1] * hh, r[4] * M_PI / 180.0, r[5], (uint64_t)(200 + f->a));
    }
    if (f->kind == CFG_TORUS || f->kind == CFG_NEAR_TORUS) {
        const int *q = f->kind == CFG_TORUS ? tori_mesh[f->a] : near_tori[f->a];
        rc = make_torus_jittered(c, q[0], q[1], 0.6, (uint64_t)(300 + 8 * f->kind + f->a));
        if (rc)
            return rc;
        /* seen whole: tilted 55 degrees about x; around the eye: stood up
         * (80 degrees) and moved to just in front of it, so that the ring
         * passes through the near plane */
        double s = f->kind == CFG_TORUS ? tori_scale[f->b] : 2.5;
        double ang = (f->kind == CFG_TORUS ? 55.0 : 80.0) * M_PI / 180.0;
        double ca = cos(ang) * s, sa = sin(ang) * s;
        double R[9] = { s, 0, 0, 0, ca, -sa, 0, sa, ca };
        double t[3] = { 0, 0, f->kind == CFG_TORUS ? 0.0 : CAM_D - 1.5 };
        return place(c, R, t);
    }
    /* the floor or the wall: a grid of 2 x 22 units, facing up (or inwards) */
    const double *r = near_planes[f->a];
    rc = make_grid(c, (int)r[1], (int)r[2], 0, 0, 1.0, 11.0, 0, 0.5, (uint64_t)(400 + f->a));
    if (rc)
        return rc;
    /* (x, y, 0) -> floor (x, -h, CAM_D - 9 - y): normal +y; wall: (h', x, .)
     * with the normal towards the eye's side */
    double zc = CAM_D - 9.0;
    if (r[0] > 0) {
        double R[9] = { 1, 0, 0, 0, 0, 1, 0, -1, 0 };
        double t[3] = { 0, -r[0], zc };
        return place(c, R, t);
    }
    double R[9] = { 0, 0, -1, 1, 0, 0, 0, -1, 0 };
    double t[3] = { -r[0], 0, zc };
    return place(c, R, t);
}

/* One mode's triangle configurations: T - Tfixed - (the vertex stages'
 * prediction) = setup TRF [+ Fd TRD] + S TRS [+ Sd TRN] + P TRP. The vertex
 * part comes from the profile so far (p: the triangle constants still 0). */
static int mode_stage(WssRender *r, const WssRenderSettings *s, const WssCalibrateSettings *cs,
                      const WssCamera *cam, double hw, double hh, const WssDeviceProfile *p,
                      WssModelMode mode, int *col, int k, WssFit *fit, int64_t *frames)
{
    TriConfig cfg[MAX_CONFIGS];
    int ncfg = list_configs(cs, cfg, MAX_CONFIGS);
    double X[WSS_FIT_MAX * MAX_CONFIGS], y[MAX_CONFIGS], T[MAX_CONFIGS];
    int n = 0;
    int textured = mode >= WSS_MODE_TEX_PERSP;
    for (int i = 0; i < ncfg; i++) {
        CalMesh c;
        int rc = make_config(&cfg[i], hw, hh, &c);
        if (rc)
            return rc;
        /* texture coordinates only where the mode uses them, as the tools
         * draw: they choose the lighting path */
        if (textured)
            c.m.uv = c.uv;
        WssRenderCounters kc;
        double t = time_frames(r, &c, NULL, cam, cs->repeats, cs->wall_clock, &kc, frames);
        WssWorkload w;
        wss_workload_from_counters(&kc, s, &w);
        w.mode = WSS_MODE_SMOOTH; /* p has no triangle constants: any mode */
        T[n] = t;
        y[n] = t - wss_model_frame_ms(p, &w, 1);
        double all[5] = { (double)kc.setup, (double)kc.drawn, (double)kc.S,
                          (double)kc.spans_drawn, (double)kc.P };
        for (int j = 0; j < k; j++)
            X[k * n + j] = all[col[j]];
        if (cs->log)
            fprintf(cs->log, "  %-5s F %8lld  Fc %6lld  setup %8lld  raster %8lld  "
                    "drawn %8lld  S %7lld  Sd %7lld  P %7lld  %8.3f ms, triangles' part "
                    "%8.4f ms\n", kind_names[cfg[i].kind], (long long)kc.F, (long long)kc.Fc,
                    (long long)kc.setup, (long long)kc.raster, (long long)kc.drawn,
                    (long long)kc.S, (long long)kc.spans_drawn, (long long)kc.P, t, y[n]);
        n++;
        mesh_free(&c);
    }
    /* Every triangle constant is a cost: held >= 0. Unconstrained, the
     * desktop's TRF came out at -3.6 to -10 ns in most calibrations on the
     * square grids alone (not significant: their finest grids' set-up
     * triangles mostly cover no pixel centre and cost little, the coarse
     * ones' cover many; the drawn count TRD separates the two), and a
     * negative constant cannot be refined online into a positive one (a
     * factor >= 0 times a negative value): mesh frames then put their set-up
     * triangles' cost on TRS and over-price frames of few tall triangles
     * (RESULTS.md, "The worst frames", cause (c)). */
    int rc = wss_fit_nonneg(n, k, X, y, T, 4.0, (1u << k) - 1, fit);
    if (!rc && fit->zeroed && cs->log) {
        WssFit u;
        if (wss_fit_linear(n, k, X, y, T, 4.0, &u) == 0) {
            static const char *const what[5] = { "TRF", "TRD", "TRS", "TRN", "TRP" };
            fprintf(cs->log, "  unconstrained fit (R^2 %.5f):", u.r2);
            for (int j = 0; j < k; j++)
                fprintf(cs->log, " %s %.6g", what[col[j]], u.coef[j]);
            fprintf(cs->log, " ms; held at 0:");
            for (int j = 0; j < k; j++)
                if (fit->zeroed >> j & 1u)
                    fprintf(cs->log, " %s", what[col[j]]);
            fprintf(cs->log, "\n");
        }
    }
    return rc;
}

int wss_calibrate_triangle_counts(const WssCalibrateSettings *cs, WssModelMode mode,
                                  WssRenderCounters *k, int max)
{
    if (!cs || !k || max < 0 || !wss_model_mode_supported(cs->profile, mode))
        return WSS_ERR_INVAL;
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = cs->width, s.height = cs->height, s.profile = cs->profile;
    s.object_rejection = 0;
    s.cull = WSS_CULL_BACK;
    set_lights(&s, 0, 1);
    wss_model_mode_apply(mode, &s);
    WssRender *r = NULL;
    int rc = wss_render_open(&r, &s);
    if (rc)
        return rc;
    rc = set_checker(r, cs->profile);
    WssCamera cam;
    double hw, hh;
    cal_camera(cs->width, cs->height, &cam, &hw, &hh);
    TriConfig cfg[MAX_CONFIGS];
    int n = list_configs(cs, cfg, MAX_CONFIGS);
    n = n < max ? n : max;
    for (int i = 0; !rc && i < n; i++) {
        CalMesh c;
        rc = make_config(&cfg[i], hw, hh, &c);
        if (rc)
            break;
        if (mode >= WSS_MODE_TEX_PERSP)
            c.m.uv = c.uv;
        wss_render_begin_frame(r);
        wss_render_draw(r, &c.m, NULL, &cam, NULL);
        wss_render_end_frame(r, &k[i]);
        mesh_free(&c);
    }
    wss_render_close(r);
    return rc ? rc : n;
}

/* The drift check's reference sequence: a lit torus of 20,480 triangles
 * seen whole, and a jittered rectangle of 5,000 triangles over a quarter of
 * the image, alternately, timed from the clear to the last pixel as the
 * player measures its frames. The calibration draws the same frames between
 * its stages, so that the ratio it stores and the one a later check measures
 * are of the same frames. */
typedef struct RefSeq {
    WssRender *r;
    WssRenderSettings s;
    WssCamera cam;
    CalMesh c[2];
    int drawn;
} RefSeq;

/* Smooth shading, or the first mode of have[] (whose constants price the
 * frames). */
static WssModelMode ref_mode(const int *have)
{
    if (have[WSS_MODE_SMOOTH])
        return WSS_MODE_SMOOTH;
    for (int m = 0; m < WSS_MODE_COUNT; m++)
        if (have[m])
            return (WssModelMode)m;
    return WSS_MODE_SMOOTH;
}

static void ref_close(RefSeq *q)
{
    mesh_free(&q->c[0]);
    mesh_free(&q->c[1]);
    wss_render_close(q->r);
    memset(q, 0, sizeof *q);
}

static int ref_open(RefSeq *q, WssRenderProfile profile, int width, int height,
                    WssModelMode mode)
{
    memset(q, 0, sizeof *q);
    wss_render_default_settings(&q->s);
    q->s.width = width, q->s.height = height, q->s.profile = profile;
    wss_model_mode_apply(mode, &q->s);
    int rc = wss_render_open(&q->r, &q->s);
    if (rc)
        return rc;
    double hw, hh;
    cal_camera(width, height, &q->cam, &hw, &hh);
    rc = make_torus(&q->c[0], 128, 80);
    if (!rc)
        rc = make_rect(&q->c[1], 50, 0.1 * hw, 0.0, 0.5 * hw, 0.5 * hh, 0.3, 0.7, 7);
    if (rc)
        ref_close(q);
    return rc;
}

/* The sequence's next frame: its time on clock id and its workload. The
 * first frame of each mesh warms the caches: it returns 0 and nothing is
 * measured; else 1. */
static int ref_frame(RefSeq *q, clockid_t id, double *ms, WssWorkload *w)
{
    WssRenderCounters k;
    int i = q->drawn++;
    double t0 = clock_ms(id);
    wss_render_begin_frame(q->r);
    wss_render_draw(q->r, &q->c[i % 2].m, NULL, &q->cam, NULL);
    wss_render_end_frame(q->r, &k);
    double t1 = clock_ms(id);
    if (i < 2)
        return 0;
    wss_workload_from_counters(&k, &q->s, w);
    *ms = t1 - t0;
    return 1;
}

/* The reference frames the calibration draws between its stages: measured
 * times and workloads, priced with the fitted constants at its end. */
enum { REF_PER_STAGE = 8, REF_MAX = 128 };
typedef struct RefFrames {
    RefSeq q;
    int open, n;
    clockid_t id;
    double meas[REF_MAX];
    WssWorkload w[REF_MAX];
} RefFrames;

static void ref_take(RefFrames *f)
{
    /* the stage before evicted the sequence: each mesh's first frame warms
     * the caches again, as in a check */
    f->q.drawn = 0;
    for (int i = 0; f->open && i < REF_PER_STAGE + 2 && f->n < REF_MAX; i++)
        f->n += ref_frame(&f->q, f->id, &f->meas[f->n], &f->w[f->n]);
}

static double ref_ratio(const RefFrames *f, const WssDeviceProfile *p)
{
    double pred[REF_MAX];
    WssDeviceProfile u = *p;
    u.scale = 1.0;
    for (int i = 0; i < f->n; i++)
        pred[i] = wss_model_frame_ms(&u, &f->w[i], 1);
    return wss_drift_scale(f->meas, pred, f->n, 0);
}

/* A line on log for each constant that is not significant (|value| < 3 se). */
static void warn_constant(FILE *log, const char *name, const WssConstant *c)
{
    if (log && !wss_constant_significant(c))
        fprintf(log, "warning: %s = %.4g ms is not significant (standard error %.2g): "
                "the calibration cannot tell it from 0 on this device\n", name, c->value,
                c->se);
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
    unsigned terms = cs->terms;
    RefFrames ref;
    int have[WSS_MODE_COUNT];
    for (int m = 0; m < WSS_MODE_COUNT; m++)
        have[m] = (cs->modes & (1u << m)) && wss_model_mode_supported(cs->profile, m);
    ref.open = ref_open(&ref.q, cs->profile, cs->width, cs->height, ref_mode(have)) == 0;
    ref.n = 0;
    ref.id = cs->wall_clock ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;

    /* 1: wholly outside the left plane, nothing rejected: Tfixed + V TMP */
    float away[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    away[12] = (float)(-4.0 * hw);
    if (cs->log)
        fprintf(cs->log, "stage 1: clipped mesh, object rejection off (Tfixed, TMP)\n");
    rc = vertex_stage(r, &s, cs, &cam, away, sizes, nsizes, NULL, 0, &f1, NULL, &frames);
    double empty_ms = 0, empty_se = 0;
    if (!rc)
        empty_frame(r, cs, &empty_ms, &empty_se, &frames);
    if (cs->log && !rc)
        fprintf(cs->log, "  empty frame %.4f ms (se %.2g); the clipped meshes' intercept "
                "%.4f ms\n", empty_ms, empty_se, f1.coef[0]);
    ref_take(&ref);
    /* 2: inside, both faces culled, lighting on through the general path with
     * 0, 2 and 4 lights: + V TVL + evaluations pshaded TL (the paper's stages 2
     * and 3 in one run) */
    static const int general_lights[] = { 0, 2, 4 };
    if (!rc) {
        s.cull = WSS_CULL_BOTH;
        if (cs->log)
            fprintf(cs->log, "stage 2: culled mesh, lighting on, 0, 2, 4 lights (TVL, TL)\n");
        rc = vertex_stage(r, &s, cs, &cam, NULL, sizes, nsizes, general_lights, 3, &f2,
                          &out->pshaded, &frames);
        ref_take(&ref);
    }
    /* 3: the default light, which the renderer lights on its fast path: + V TVL1 */
    if (!rc) {
        set_lights(&s, 0, 1);
        rc = wss_render_configure(r, &s);
        if (cs->log)
            fprintf(cs->log, "stage 3: culled mesh, the default light's fast path (TVL1)\n");
        if (!rc)
            rc = vertex_stage(r, &s, cs, &cam, NULL, sizes, nsizes, NULL, 0, &f3, NULL, &frames);
        ref_take(&ref);
    }
    if (rc) {
        wss_render_close(r);
        if (ref.open)
            ref_close(&ref.q);
        say(err, errlen, "calibration: a vertex stage failed: %s", wss_render_strerror(rc));
        return rc;
    }
    to_constant(&f1, 0, &out->tfixed);
    if (cs->tfixed_empty) {
        out->tfixed.value = empty_ms;
        out->tfixed.se = empty_se;
    }
    to_constant(&f1, 1, &out->tmp);
    to_constant(&f2, 1, &out->tvl);
    out->tvl.value = f2.coef[1] - f1.coef[1];
    out->tvl.se = sqrt(f2.se[1] * f2.se[1] + f1.se[1] * f1.se[1]);
    to_constant(&f2, 2, &out->tl);
    double ps = out->pshaded > 0 ? out->pshaded : 0.5;
    out->tl.value = f2.coef[2] / ps; /* per evaluation = pshaded TL */
    out->tl.se = f2.se[2] / ps;
    if (terms & WSS_TERM_LIGHT) {
        to_constant(&f3, 1, &out->tvl1);
        out->tvl1.value = f3.coef[1] - f1.coef[1];
        out->tvl1.se = sqrt(f3.se[1] * f3.se[1] + f1.se[1] * f1.se[1]);
    }
    out->runs = 3;
    out->scale = 1.0;

    /* 4: per mode, the rectangles, drawn with the default light; their vertex
     * part is predicted by the constants so far alone */
    WssDeviceProfile pv = *out;
    s.cull = WSS_CULL_BACK;
    rc = set_checker(r, cs->profile);
    int col[5], k = 0;
    col[k++] = 0;
    if (terms & WSS_TERM_DRAWN)
        col[k++] = 1;
    col[k++] = 2;
    if (terms & WSS_TERM_SPANS)
        col[k++] = 3;
    col[k++] = 4;
    for (int m = 0; !rc && m < WSS_MODE_COUNT; m++) {
        if (!(cs->modes & (1u << m)) || !wss_model_mode_supported(cs->profile, m))
            continue;
        wss_model_mode_apply(m, &s);
        rc = wss_render_configure(r, &s);
        if (cs->log)
            fprintf(cs->log, "stage %d: rectangles, mode %s (TRF%s, TRS%s, TRP)\n",
                    out->runs + 1, wss_model_mode_name(m),
                    terms & WSS_TERM_DRAWN ? ", TRD" : "", terms & WSS_TERM_SPANS ? ", TRN" : "");
        WssFit f4;
        if (!rc)
            rc = mode_stage(r, &s, cs, &cam, hw, hh, &pv, m, col, k, &f4, &frames);
        if (rc)
            break;
        WssConstant *dst[5] = { &out->trf[m], &out->trd[m], &out->trs[m], &out->trn[m],
                                &out->trp[m] };
        for (int j = 0; j < k; j++)
            to_constant(&f4, j, dst[col[j]]);
        out->have_mode[m] = 1;
        out->runs++;
        ref_take(&ref);
    }
    wss_render_close(r);
    if (rc) {
        if (ref.open)
            ref_close(&ref.q);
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
    /* The drift check's own ratio on this calibration: its reference frames,
     * drawn between the stages with the clock the fit was timed by (so that
     * they see the machine as the stages did: a load that comes and goes
     * during a calibration is in both), priced by the fitted constants. On
     * the quiet rounds the check's ratio was 1.21-1.27 desktop and 1.43-1.45
     * mobile on an idle machine (RESULTS.md, "The worst frames"): the
     * constants' error on a lit torus and a rectangle, not a change of speed,
     * which the check divides out later. */
    out->reference = ref_ratio(&ref, out);
    if (ref.open)
        ref_close(&ref.q);
    if (!(out->reference > 0)) {
        say(err, errlen, "calibration: the drift check's reference frames failed");
        return WSS_ERR_INVAL;
    }
    out->scale = 1.0;
    out->frames = frames;
    out->seconds = (now_ms() - t_start) / 1000.0;
    warn_constant(cs->log, "Tfixed", &out->tfixed);
    warn_constant(cs->log, "TMP", &out->tmp);
    warn_constant(cs->log, "TVL", &out->tvl);
    warn_constant(cs->log, "TL", &out->tl);
    if (terms & WSS_TERM_LIGHT)
        warn_constant(cs->log, "TVL1", &out->tvl1);
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        if (!out->have_mode[m])
            continue;
        char name[64];
        static const char *const what[5] = { "TRF", "TRD", "TRS", "TRN", "TRP" };
        const WssConstant *src[5] = { &out->trf[m], &out->trd[m], &out->trs[m], &out->trn[m],
                                      &out->trp[m] };
        for (int j = 0; j < k; j++) {
            snprintf(name, sizeof name, "%s (%s)", what[col[j]], wss_model_mode_name(m));
            warn_constant(cs->log, name, src[col[j]]);
        }
    }
    return 0;
}

double wss_drift_scale(const double *measured, const double *predicted, int n,
                       double reference)
{
    double *q = n > 0 ? malloc((size_t)n * sizeof *q) : NULL;
    if (!q)
        return 0.0;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (predicted[i] > 0 && measured[i] >= 0)
            q[m++] = measured[i] / predicted[i];
    double v = m ? wss_median(q, m) : 0.0;
    free(q);
    return reference > 0 ? v / reference : v;
}

/* The drift check: the reference sequence for about max_ms. */
int wss_profile_drift_check(WssDeviceProfile *p, double max_ms, double *ratio)
{
    return wss_profile_drift_check_clock(p, max_ms, 1, ratio);
}

int wss_profile_drift_check_clock(WssDeviceProfile *p, double max_ms, int wall_clock,
                                  double *ratio)
{
    clockid_t id = wall_clock ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
    if (!(max_ms > 0))
        max_ms = 300;
    max_ms = max_ms > 1000 ? 1000 : max_ms;
    RefSeq q;
    int rc = ref_open(&q, p->profile, p->width, p->height, ref_mode(p->have_mode));
    if (rc)
        return rc;
    enum { MAXF = 128 };
    double meas[MAXF], pred[MAXF];
    int n = 0;
    double keep = p->scale;
    p->scale = 1.0;
    double start = now_ms();
    while (n < MAXF && (n < 4 || now_ms() - start < max_ms)) {
        WssWorkload w;
        if (!ref_frame(&q, id, &meas[n], &w))
            continue;
        pred[n] = wss_model_frame_ms(p, &w, 1);
        n++;
    }
    p->scale = keep;
    ref_close(&q);
    double sc = wss_drift_scale(meas, pred, n, p->reference);
    if (!(sc > 0))
        return WSS_ERR_INVAL;
    p->scale = sc;
    if (ratio)
        *ratio = sc;
    return 0;
}
