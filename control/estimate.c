/* Workload estimators for Equation 1 (Tack et al. 2004): the base-mesh
 * estimator of section 4.2 with the level extrapolation of section 5.1 (F x 4,
 * V = F / 2, S x 2, P and the culled fraction kept), in which the clipper's
 * work is counted per level from where the view planes cross each base
 * triangle; an exact estimator over the mesh drawn (transform, clip, cull,
 * spans, areas; no rasterisation); and a bounding-volume estimator. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

#include "closest.h"
#include "wss_control.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define SUBPIX 16 /* the renderer's 1/16-pixel positions */
enum { P_LEFT = 1, P_RIGHT = 2, P_BOTTOM = 4, P_TOP = 8, P_NEAR = 16, P_FAR = 32 };
#define SIDES (P_LEFT | P_RIGHT | P_BOTTOM | P_TOP | P_FAR)
/* beside the six plane bits of a vertex's code: w <= 0 (or not a number), so
 * that a base triangle's "wholly inside, in front of the eye" test reads the
 * three code bytes only, not the clip coordinates (cache lines the frame
 * drawn before has evicted) */
#define P_BEHIND 64u
#define PLANES 0x3fu
#define MAXPOLY 16

struct WssEstimator {
    int32_t cap;
    float *clip;      /* 4 per vertex */
    uint8_t *code;
    int32_t *xy;      /* 2 per vertex: sub-pixel screen position (vertices inside) */
    unsigned terms;   /* WSS_TERM_DRAWN / WSS_TERM_SPANS: Fd / Sd wanted */
    /* the mesh drawn, for the base triangles near the near plane: its
     * vertices transformed on first use in a call (stamp == epoch) */
    int64_t dcap;
    float *dclip;
    uint8_t *dcode;
    int32_t *dxy;
    uint32_t *dstamp;
    uint32_t epoch;
    int32_t near_tris;  /* base triangles the last estimate took on their children */
};

/* What a frame's triangles add up to. */
typedef struct Acc {
    double clipped, Vc, Fc, setup, S, P, Fd, Sd;
} Acc;

/* Transformed vertices as the per-triangle counts read them: the base
 * mesh's (the estimator's clip, code, xy) or the mesh drawn's (dclip, ...). */
typedef struct Verts {
    const float *clip;
    const uint8_t *code;
    const int32_t *xy;
    unsigned terms;
} Verts;

static inline Verts base_verts(const WssEstimator *e)
{
    return (Verts){ e->clip, e->code, e->xy, e->terms };
}

/* The view of one object: matrices and the frame. */
typedef struct View {
    float mv[16];
    float mvp[16];
    int W, H;
    int mobile;
    WssRenderCull cull;
} View;

typedef struct PV {
    float p[4];
    double b[3];      /* barycentric position in the base triangle (BASE) */
    int orig;         /* corner 0..2, or -1 when the clipper made it */
} PV;

static const char *const est_names[WSS_EST_COUNT] = { "bounds", "base", "exact" };

const char *wss_estimator_name(WssEstimatorKind e)
{
    return (unsigned)e < WSS_EST_COUNT ? est_names[e] : NULL;
}

int wss_estimator_open(WssEstimator **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out)
        return WSS_ERR_NOMEM;
    (*out)->terms = WSS_TERM_DRAWN | WSS_TERM_SPANS;
    return 0;
}

void wss_estimator_set_terms(WssEstimator *e, unsigned terms)
{
    if (e)
        e->terms = terms & (WSS_TERM_DRAWN | WSS_TERM_SPANS);
}

unsigned wss_profile_terms(const WssDeviceProfile *p)
{
    unsigned t = 0;
    for (int m = 0; p && m < WSS_MODE_COUNT; m++) {
        t |= p->trd[m].value != 0.0 ? WSS_TERM_DRAWN : 0u;
        t |= p->trn[m].value != 0.0 ? WSS_TERM_SPANS : 0u;
    }
    return t;
}

void wss_estimator_close(WssEstimator *e)
{
    if (!e)
        return;
    free(e->clip), free(e->code), free(e->xy);
    free(e->dclip), free(e->dcode), free(e->dxy), free(e->dstamp);
    free(e);
}

static int grow(WssEstimator *e, int32_t nv)
{
    if (nv <= e->cap)
        return 0;
    free(e->clip), free(e->code), free(e->xy);
    e->clip = malloc((size_t)nv * 4 * sizeof *e->clip);
    e->code = malloc((size_t)nv);
    e->xy = malloc((size_t)nv * 2 * sizeof *e->xy);
    if (!e->clip || !e->code || !e->xy) {
        free(e->clip), free(e->code), free(e->xy);
        e->clip = NULL, e->code = NULL, e->xy = NULL, e->cap = 0;
        return WSS_ERR_NOMEM;
    }
    e->cap = nv;
    return 0;
}

/* Column-major product in float, summed in the renderer's order so that
 * clip codes and snapped positions come out the same as its own. */
static void mat_mul(float out[16], const float a[16], const float b[16])
{
    float t[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            t[c * 4 + r] = s;
        }
    memcpy(out, t, sizeof t);
}

static void make_view(const WssCamera *cam, const float *model, const WssRenderSettings *s,
                      View *v)
{
    static const float ident[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    mat_mul(v->mv, cam->view, model ? model : ident);
    mat_mul(v->mvp, cam->proj, v->mv);
    v->W = s->width, v->H = s->height;
    v->mobile = s->profile == WSS_PROFILE_MOBILE;
    v->cull = s->cull;
}

/* Which lighting path the renderer takes (render/light.c, mobile_vertex.c):
 * the fast one for one enabled directional light without specular (desktop:
 * light 0, no light ambient, a mesh without texture coordinates; mobile: not
 * textured, a similarity modelview). Textured modes are taken to carry
 * texture coordinates, the others not, as the tools draw them. */
static double light_fast(const WssRenderSettings *s, const View *v, WssModelMode mode)
{
    if (!s->lighting)
        return 0.0;
    int n = 0, first = -1;
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        if (s->lights[i].enabled) {
            n++;
            first = first < 0 ? i : first;
        }
    if (n != 1 || s->lights[first].type != WSS_LIGHT_DIRECTIONAL)
        return 0.0;
    int textured = mode >= WSS_MODE_TEX_PERSP;
    if (v->mobile) {
        if (textured)
            return 0.0;
        /* columns of the modelview orthogonal with equal lengths (mobile_setup.c) */
        double len[3];
        for (int j = 0; j < 3; j++)
            len[j] = sqrt((double)v->mv[4 * j] * v->mv[4 * j] +
                          (double)v->mv[4 * j + 1] * v->mv[4 * j + 1] +
                          (double)v->mv[4 * j + 2] * v->mv[4 * j + 2]);
        double sc = (len[0] + len[1] + len[2]) / 3.0;
        if (!(sc > 0))
            return 0.0;
        for (int j = 0; j < 3; j++) {
            if (fabs(len[j] - sc) > 1e-4 * sc)
                return 0.0;
            for (int k = j + 1; k < 3; k++) {
                double d = 0;
                for (int i = 0; i < 3; i++)
                    d += (double)v->mv[4 * j + i] * v->mv[4 * k + i];
                if (fabs(d) > 1e-4 * sc * sc)
                    return 0.0;
            }
        }
        return 1.0;
    }
    if (first != 0 || textured)
        return 0.0;
    for (int c = 0; c < 3; c++)
        if (s->material.specular[c] != 0.0f || s->lights[0].ambient[c] != 0.0f)
            return 0.0;
    return 1.0;
}

static inline unsigned clip_code(const float q[4])
{
    return (unsigned)(q[0] < -q[3]) | (unsigned)(q[0] > q[3]) << 1 |
           (unsigned)(q[1] < -q[3]) << 2 | (unsigned)(q[1] > q[3]) << 3 |
           (unsigned)(q[2] < -q[3]) << 4 | (unsigned)(q[2] > q[3]) << 5;
}

/* (int32_t)lrintf(x) without the library call (two per vertex transformed):
 * glibc's lrintf on x86-64 is the one instruction cvtss2si to a 64-bit
 * register in the current rounding mode, so this is the same value for every
 * x, out of range and NaN included (not the renderer's 32-bit conversion,
 * which differs beyond 2^31: corners far outside the image are rounded here
 * too). */
static inline int32_t round_lrintf(float x)
{
#if defined(__SSE2__) && defined(__x86_64__)
    return (int32_t)_mm_cvtss_si64(_mm_set_ss(x));
#else
    return (int32_t)lrintf(x);
#endif
}

/* Sub-pixel screen position, as the renderer's viewport mapping rounds it. */
static inline void to_screen(const View *v, const float q[4], int32_t xy[2])
{
    float iw = 1.0f / q[3];
    float sx = (q[0] * iw + 1.0f) * (0.5f * (float)v->W);
    float sy = (1.0f - q[1] * iw) * (0.5f * (float)v->H);
    xy[0] = round_lrintf(sx * (float)SUBPIX);
    xy[1] = round_lrintf(sy * (float)SUBPIX);
}

/* Vertex p to clip space (q), its clip code with the behind-the-eye bit
 * (*code) and, when the renderer would not clip it, its screen position (xy);
 * returns whether it is clipped. */
static inline int transform_vertex(const View *v, const float *p, float *q, uint8_t *code,
                                   int32_t *xy)
{
    const float *M = v->mvp;
    const float x = p[0], y = p[1], z = p[2];
    q[0] = M[0] * x + M[4] * y + M[8] * z + M[12];
    q[1] = M[1] * x + M[5] * y + M[9] * z + M[13];
    q[2] = M[2] * x + M[6] * y + M[10] * z + M[14];
    q[3] = M[3] * x + M[7] * y + M[11] * z + M[15];
    unsigned c = clip_code(q);
    *code = (uint8_t)(c | (q[3] > 0.0f ? 0u : P_BEHIND));
    /* the mobile profile clips only the near plane: sides go to the scissor */
    int is_clipped = v->mobile ? (c & P_NEAR) || q[3] <= 0.0f : c != 0;
    if (!is_clipped)
        to_screen(v, q, xy);
    return is_clipped;
}

#if defined(__SSE2__) && defined(__x86_64__)
/* transform_vertex with the four rows of the product in one register: each
 * lane is summed as transform_vertex sums its row ((M0 x + M4 y) + M8 z) +
 * M12, in float, without contraction, so q is the same to the last bit; the
 * six plane tests are two packed comparisons (false on NaN, as the scalar
 * ones), their lane bits interleaved into clip_code's order. */
static inline int transform_vertex_sse(const View *v, __m128 c0, __m128 c1, __m128 c2,
                                       __m128 c3, const float *p, float *q, uint8_t *code,
                                       int32_t *xy)
{
    /* lane bits 0..2 (x, y, z) of a comparison to clip_code's bits 0, 2, 4 */
    static const uint8_t spread[8] = { 0, 1, 4, 5, 16, 17, 20, 21 };
    __m128 r = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, _mm_set1_ps(p[0])),
                                                _mm_mul_ps(c1, _mm_set1_ps(p[1]))),
                                     _mm_mul_ps(c2, _mm_set1_ps(p[2]))),
                          c3);
    _mm_storeu_ps(q, r);
    __m128 w = _mm_shuffle_ps(r, r, _MM_SHUFFLE(3, 3, 3, 3));
    __m128 nw = _mm_xor_ps(w, _mm_set1_ps(-0.0f));
    unsigned lo = (unsigned)_mm_movemask_ps(_mm_cmplt_ps(r, nw)) & 7u;
    unsigned hi = (unsigned)_mm_movemask_ps(_mm_cmpgt_ps(r, w)) & 7u;
    unsigned c = spread[lo] | (unsigned)spread[hi] << 1;
    *code = (uint8_t)(c | (q[3] > 0.0f ? 0u : P_BEHIND));
    int is_clipped = v->mobile ? (c & P_NEAR) || q[3] <= 0.0f : c != 0;
    if (!is_clipped)
        to_screen(v, q, xy);
    return is_clipped;
}
#endif

static void transform(WssEstimator *e, const View *v, int32_t nv, const float *pos,
                      Acc *acc)
{
    double clipped = 0;
#if defined(__SSE2__) && defined(__x86_64__)
    const __m128 c0 = _mm_loadu_ps(v->mvp), c1 = _mm_loadu_ps(v->mvp + 4),
                 c2 = _mm_loadu_ps(v->mvp + 8), c3 = _mm_loadu_ps(v->mvp + 12);
    for (int32_t i = 0; i < nv; i++)
        clipped += transform_vertex_sse(v, c0, c1, c2, c3, pos + 3 * i, e->clip + 4 * i,
                                        &e->code[i], e->xy + 2 * i);
#else
    for (int32_t i = 0; i < nv; i++)
        clipped += transform_vertex(v, pos + 3 * i, e->clip + 4 * i, &e->code[i], e->xy + 2 * i);
#endif
    acc->clipped += clipped;
}

static inline int keep(WssRenderCull cull, int64_t a)
{
    if (a == 0)
        return 0;
    return cull == WSS_CULL_BACK ? a < 0 : cull == WSS_CULL_FRONT ? a > 0 : cull == WSS_CULL_NONE;
}

static inline int64_t area2(const int32_t *a, const int32_t *b, const int32_t *c)
{
    return (int64_t)(b[0] - a[0]) * (c[1] - a[1]) - (int64_t)(c[0] - a[0]) * (b[1] - a[1]);
}

static inline int64_t floordiv(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* The renderer's rasteriser without the pixels (raster.c, mobile_raster.c):
 * its pixel-centre box, then per row the span between the edges by the same
 * exact floor divisions and top-left rule, so that S, P and the drawn counts
 * Fd and Sd come out exactly as it counts them. a, b, c: sub-pixel corners
 * of a triangle with non-zero area, in either orientation. */
static void walk(const View *v, const int32_t *a, const int32_t *b, const int32_t *c,
                 Acc *acc)
{
    if (area2(a, b, c) < 0) { /* the renderer draws the corners clockwise on screen */
        const int32_t *t = b;
        b = c, c = t;
    }
    int32_t lo = a[1] < b[1] ? a[1] : b[1], hi = a[1] > b[1] ? a[1] : b[1];
    lo = c[1] < lo ? c[1] : lo;
    hi = c[1] > hi ? c[1] : hi;
    const int64_t half = SUBPIX / 2;
    int64_t y0 = floordiv((int64_t)lo - half + SUBPIX - 1, SUBPIX);
    int64_t y1 = floordiv((int64_t)hi - half, SUBPIX);
    y0 = y0 < 0 ? 0 : y0;
    y1 = y1 > v->H - 1 ? v->H - 1 : y1;
    if (y0 > y1)
        return;
    acc->S += (double)(y1 - y0 + 1);
    int32_t xlo = a[0] < b[0] ? a[0] : b[0], xhi = a[0] > b[0] ? a[0] : b[0];
    xlo = c[0] < xlo ? c[0] : xlo;
    xhi = c[0] > xhi ? c[0] : xhi;
    int64_t bx0 = floordiv((int64_t)xlo - half + SUBPIX - 1, SUBPIX);
    int64_t bx1 = floordiv((int64_t)xhi - half, SUBPIX);
    bx0 = bx0 < 0 ? 0 : bx0;
    bx1 = bx1 > v->W - 1 ? v->W - 1 : bx1;
    if (bx0 > bx1)
        return;
    /* per edge: E(x, y) = A x + B(y); the bound floor(B / |A|) and its
     * remainder are stepped row by row by those of dB (as raster.c does) */
    const int32_t *p[3] = { a, b, c }, *q[3] = { b, c, a };
    int64_t A[3], B[3], dB[3], Q[3], R[3], dQ[3], dR[3], D[3];
    for (int j = 0; j < 3; j++) {
        int64_t dX = (int64_t)q[j][0] - p[j][0], dY = (int64_t)q[j][1] - p[j][1];
        int top_left = dY < 0 || (dY == 0 && dX > 0);
        A[j] = -(int64_t)SUBPIX * dY;
        B[j] = dX * (SUBPIX * y0 + half - p[j][1]) - dY * (half - p[j][0]) - (top_left ? 0 : 1);
        dB[j] = SUBPIX * dX;
        D[j] = A[j] > 0 ? A[j] : -A[j];
        if (D[j]) {
            Q[j] = floordiv(B[j], D[j]), R[j] = B[j] - Q[j] * D[j];
            dQ[j] = dR[j] = 0; /* one row (most triangles of a fine mesh): no step */
            if (y1 > y0)
                dQ[j] = floordiv(dB[j], D[j]), dR[j] = dB[j] - dQ[j] * D[j];
        }
    }
    double P = 0, spans = 0;
    for (int64_t y = y0; y <= y1; y++) {
        int64_t xl = bx0, xr = bx1;
        int empty = 0;
        for (int j = 0; j < 3; j++) {
            if (A[j] > 0)
                xl = -Q[j] > xl ? -Q[j] : xl;
            else if (A[j] < 0)
                xr = Q[j] < xr ? Q[j] : xr;
            else if (B[j] < 0)
                empty = 1;
            if (D[j]) {
                Q[j] += dQ[j], R[j] += dR[j];
                if (R[j] >= D[j])
                    Q[j]++, R[j] -= D[j];
            } else {
                B[j] += dB[j];
            }
        }
        if (!empty && xl <= xr) {
            P += (double)(xr - xl + 1);
            spans++;
        }
    }
    acc->P += P;
    acc->Sd += spans;
    acc->Fd += spans > 0;
}

/* Of n set-up triangles sharing p pixel centres (or n rows sharing p pixels),
 * the expected number holding at least one: with the centres falling on the
 * triangles as a Poisson process of mean p / n each, n (1 - exp(-p / n)).
 * It is p for triangles far below a pixel and n for large ones; the level
 * extrapolation (section 5.1) and the bounding volume use it for Fd and Sd. */
static inline double holding(double n, double p)
{
    return n > 0 && p > 0 ? n * -expm1(-p / n) : 0.0;
}

/* Area in pixels of a screen polygon (pixel units) clipped to the image. */
static double screen_area(const View *v, const double (*pt)[2], int n)
{
    double buf[2][MAXPOLY + 8][2];
    int inside = 1;
    for (int i = 0; i < n; i++)
        inside &= pt[i][0] >= 0 && pt[i][0] <= v->W && pt[i][1] >= 0 && pt[i][1] <= v->H;
    const double (*cur)[2] = pt;
    int m = n;
    if (!inside) {
        int which = 0;
        for (int edge = 0; edge < 4 && m >= 3; edge++) {
            double (*out)[2] = buf[which];
            int k = 0;
            for (int i = 0; i < m; i++) {
                const double *p = cur[(i + m - 1) % m], *q = cur[i];
                double dp, dq;
                switch (edge) {
                case 0: dp = p[0], dq = q[0]; break;
                case 1: dp = v->W - p[0], dq = v->W - q[0]; break;
                case 2: dp = p[1], dq = q[1]; break;
                default: dp = v->H - p[1], dq = v->H - q[1]; break;
                }
                if ((dp >= 0) != (dq >= 0) && k < MAXPOLY + 7) {
                    double t = dp / (dp - dq);
                    out[k][0] = p[0] + t * (q[0] - p[0]);
                    out[k][1] = p[1] + t * (q[1] - p[1]);
                    k++;
                }
                if (dq >= 0 && k < MAXPOLY + 7) {
                    out[k][0] = q[0], out[k][1] = q[1];
                    k++;
                }
            }
            cur = (const double (*)[2])out;
            m = k;
            which ^= 1;
        }
    }
    double a = 0;
    for (int i = 0; i + 2 < m + 0 && m >= 3; i++) {
        const double *p0 = cur[0], *p1 = cur[i + 1], *p2 = cur[i + 2];
        a += (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
    }
    return fabs(a) * 0.5;
}

static inline double plane_dist(const float p[4], int k)
{
    switch (k) {
    case 0: return p[3] + p[0];
    case 1: return p[3] - p[0];
    case 2: return p[3] + p[1];
    case 3: return p[3] - p[1];
    case 4: return p[3] + p[2];
    default: return p[3] - p[2];
    }
}

/* Sutherland-Hodgman against the planes in mask (in the renderer's order,
 * intersections taken from the inside end). cross[k] receives the
 * barycentric length sum |db| of the cut along plane k. Returns the size. */
static int clip_poly(PV *poly, int n, unsigned mask, double cross[6])
{
    PV tmp[MAXPOLY];
    for (int plane = 0; plane < 6 && n >= 3; plane++) {
        if (!(mask & (1u << plane)))
            continue;
        int m = 0, made[2], nm = 0;
        const PV *prev = &poly[n - 1];
        float dprev = (float)plane_dist(prev->p, plane);
        for (int j = 0; j < n && m < MAXPOLY - 1; j++) {
            const PV *cur = &poly[j];
            float d = (float)plane_dist(cur->p, plane);
            const PV *in = NULL, *out = NULL;
            float din = 0, dout = 0;
            if (d >= 0 && dprev < 0)
                in = cur, din = d, out = prev, dout = dprev;
            else if (d < 0 && dprev >= 0)
                in = prev, din = dprev, out = cur, dout = d;
            if (in) {
                float t = din / (din - dout);
                PV *o = &tmp[m];
                for (int i = 0; i < 4; i++)
                    o->p[i] = in->p[i] + t * (out->p[i] - in->p[i]);
                for (int i = 0; i < 3; i++)
                    o->b[i] = in->b[i] + t * (out->b[i] - in->b[i]);
                o->orig = -1;
                if (nm < 2)
                    made[nm++] = m;
                m++;
            }
            if (d >= 0)
                tmp[m++] = *cur;
            prev = cur;
            dprev = d;
        }
        if (cross && nm == 2) {
            const double *p = tmp[made[0]].b, *q = tmp[made[1]].b;
            cross[plane] += fabs(p[0] - q[0]) + fabs(p[1] - q[1]) + fabs(p[2] - q[2]);
        }
        memcpy(poly, tmp, (size_t)m * sizeof *tmp);
        n = m;
    }
    return n;
}

/* Barycentric area of a polygon over the base triangle's, in [0, 1]. */
static double bary_fraction(const PV *poly, int n)
{
    double a = 0;
    for (int i = 1; i + 1 < n; i++)
        a += (poly[i].b[1] - poly[0].b[1]) * (poly[i + 1].b[2] - poly[0].b[2]) -
             (poly[i + 1].b[1] - poly[0].b[1]) * (poly[i].b[2] - poly[0].b[2]);
    a = fabs(a);
    return a > 1.0 ? 1.0 : a;
}

/* Which planes make the clipper work (desktop: all six; mobile: near only,
 * the guard band being met only 256 half-viewports off-centre). */
static inline unsigned geo_planes(const View *v) { return v->mobile ? P_NEAR : 0x3f; }

/* Exactly what the renderer does with triangle t (up to P, which is the
 * clipped area instead of the covered pixel centres). */
static void tri_exact(const Verts *e, const View *v, const int32_t *t, Acc *acc)
{
    unsigned c0 = e->code[t[0]] & PLANES, c1 = e->code[t[1]] & PLANES,
             c2 = e->code[t[2]] & PLANES;
    unsigned geo = geo_planes(v), drop = v->mobile ? (SIDES | P_NEAR) : 0x3f;
    if (!((c0 | c1 | c2) & geo)) {
        const int32_t *a = e->xy + 2 * t[0], *b = e->xy + 2 * t[1], *c = e->xy + 2 * t[2];
        if (c0 & c1 & c2 & drop)
            return; /* mobile: wholly beyond a side */
        int64_t ar = area2(a, b, c);
        if (!keep(v->cull, ar))
            return;
        acc->setup++;
        walk(v, a, b, c, acc);
        return;
    }
    if (c0 & c1 & c2 & drop)
        return;
    PV poly[MAXPOLY];
    for (int j = 0; j < 3; j++) {
        memcpy(poly[j].p, e->clip + 4 * t[j], sizeof poly[j].p);
        poly[j].b[0] = j == 0, poly[j].b[1] = j == 1, poly[j].b[2] = j == 2;
        poly[j].orig = j;
    }
    int n = clip_poly(poly, 3, (c0 | c1 | c2) & geo, NULL);
    if (n < 3)
        return;
    int32_t xy[MAXPOLY][2];
    for (int j = 0; j < n; j++) {
        if (poly[j].orig < 0)
            acc->Vc++;
        to_screen(v, poly[j].p, xy[j]);
    }
    acc->Fc += n - 3;
    int64_t total = 0;
    for (int j = 1; j + 1 < n; j++)
        total += area2(xy[0], xy[j], xy[j + 1]);
    if (!keep(v->cull, total))
        return;
    for (int j = 1; j + 1 < n; j++) {
        int64_t ar = area2(xy[0], xy[j], xy[j + 1]);
        if (ar == 0 || (ar < 0) != (total < 0))
            continue;
        acc->setup++;
        walk(v, xy[0], xy[j], xy[j + 1], acc);
    }
}

/* Base triangle t seen at level L (n = 2^L > 1): its 4^L children share its
 * culling, P and the fraction inside; the clipper meets about n * sum|db|
 * children along each plane that cuts it (the lattice lines b_i = k / n
 * crossed by the cut), each making two vertices and, half of the time (two
 * corners inside), one more triangle. */
/* tri_level for a base triangle wholly inside the view volume, in front of
 * the eye (no clip code, w > 0 at its corners): nothing is clipped, the
 * screen polygon is the triangle itself, and its corners' screen positions
 * are those transform() already rounded (the same to_screen of the same clip
 * coordinates), so the counts are exactly the general path's without its
 * polygon copies and repeated divisions. Most base triangles of a scene take
 * it; it is what keeps the estimate's cost per frame small beside a coarse
 * level's drawing (section 5.1: the estimate must cost much less than the
 * frame). */
/* The largest image side for which inside_area's shortcut is exact (below). */
#define INSIDE_EXACT_SIDE 65536

/* The visible area of a triangle whose sub-pixel corners a, b, c and doubled
 * signed area total are known: screen_area of its corners in pixels, without
 * the conversions and the comparisons in double when every corner lies in
 * the image. There the clip to the image changes nothing and screen_area's
 * one fan term is (the corners are multiples of 1/SUBPIX below 2^16, so
 * every difference, product and their difference is exact in double) total
 * / SUBPIX^2 exactly, halved: the same value to the last bit. pt >= 0 and pt
 * <= W in pixels are the integer tests xy >= 0 and xy <= SUBPIX W (pt is xy /
 * SUBPIX exactly). */
static inline double inside_area(const View *v, const int32_t *a, const int32_t *b,
                                 const int32_t *c, int64_t total)
{
    const uint32_t wx = (uint32_t)v->W * SUBPIX, wy = (uint32_t)v->H * SUBPIX;
    if (v->W <= INSIDE_EXACT_SIDE && v->H <= INSIDE_EXACT_SIDE && (uint32_t)a[0] <= wx &&
        (uint32_t)b[0] <= wx && (uint32_t)c[0] <= wx && (uint32_t)a[1] <= wy &&
        (uint32_t)b[1] <= wy && (uint32_t)c[1] <= wy)
        return fabs((double)total) / (2.0 * SUBPIX * SUBPIX);
    double pt[3][2] = { { a[0] / (double)SUBPIX, a[1] / (double)SUBPIX },
                        { b[0] / (double)SUBPIX, b[1] / (double)SUBPIX },
                        { c[0] / (double)SUBPIX, c[1] / (double)SUBPIX } };
    return screen_area(v, (const double (*)[2])pt, 3);
}

static inline void tri_inside(const Verts *e, const View *v, const int32_t *t, double n,
                       Acc *acc)
{
    double kids = n * n;
    const int32_t *a = e->xy + 2 * t[0], *b = e->xy + 2 * t[1], *c = e->xy + 2 * t[2];
    int64_t total = area2(a, b, c);
    if (!keep(v->cull, total))
        return;
    acc->setup += kids;
    double A_vis = inside_area(v, a, b, c, total);
    double A_ref = fabs((double)total) / (2.0 * SUBPIX * SUBPIX);
    int32_t ylo = a[1], yhi = a[1];
    ylo = b[1] < ylo ? b[1] : ylo, yhi = b[1] > yhi ? b[1] : yhi;
    ylo = c[1] < ylo ? c[1] : ylo, yhi = c[1] > yhi ? c[1] : yhi;
    double h = (double)(yhi - ylo) / SUBPIX;
    double S = A_ref > 0 ? n * h * A_vis / A_ref : 0.0;
    acc->S += S;
    acc->P += A_vis;
    if (e->terms & WSS_TERM_DRAWN)
        acc->Fd += holding(kids, A_vis);
    if (e->terms & WSS_TERM_SPANS)
        acc->Sd += holding(S, A_vis);
}

/* tri_level for a base triangle some plane cuts (codes c0..c2, plane bits
 * only, not all beyond one plane): the clipper's polygon. Out of line, so
 * that the loop over the base triangles, most of which take tri_inside,
 * does not pay this path's registers and stack. */
static void tri_cut(const Verts *e, const View *v, const int32_t *t, double n, unsigned c0,
                    unsigned c1, unsigned c2, Acc *acc, double *clipped_frac)
{
    unsigned any = c0 | c1 | c2, geo = geo_planes(v);
    double kids = n * n;
    PV poly[MAXPOLY];
    for (int j = 0; j < 3; j++) {
        memcpy(poly[j].p, e->clip + 4 * t[j], sizeof poly[j].p);
        poly[j].b[0] = j == 0, poly[j].b[1] = j == 1, poly[j].b[2] = j == 2;
        poly[j].orig = j;
    }
    double cross[6] = { 0 };
    int np = clip_poly(poly, 3, any & geo, cross);
    double frac_geo = np >= 3 ? bary_fraction(poly, np) : 0.0;
    *clipped_frac += 1.0 - frac_geo;
    if (np < 3)
        return;
    double straddle = 0, fc = 0, vc = 0;
    for (int k = 0; k < 6; k++)
        if (cross[k] > 0) {
            double m = n * cross[k];
            m = m < 1 ? 1 : m;
            straddle += m, vc += 2 * m, fc += 0.5 * m;
        }
    double frac_vis = frac_geo;
    if (v->mobile && (any & SIDES)) {
        /* the sides cut in screen space: their children are set up, scissored */
        double side_cross[6] = { 0 };
        PV vis[MAXPOLY];
        memcpy(vis, poly, (size_t)np * sizeof *poly);
        int nv2 = clip_poly(vis, np, any & SIDES, side_cross);
        frac_vis = nv2 >= 3 ? bary_fraction(vis, nv2) : 0.0;
        for (int k = 0; k < 6; k++)
            if (side_cross[k] > 0)
                straddle += n * side_cross[k] < 1 ? 1 : n * side_cross[k];
    }
    acc->Vc += vc;
    acc->Fc += fc;
    /* screen polygon of the part inside the clipping planes */
    double pt[MAXPOLY][2];
    int32_t xy[MAXPOLY][2];
    int64_t total = 0;
    for (int j = 0; j < np; j++) {
        to_screen(v, poly[j].p, xy[j]);
        pt[j][0] = xy[j][0] / (double)SUBPIX, pt[j][1] = xy[j][1] / (double)SUBPIX;
    }
    for (int j = 1; j + 1 < np; j++)
        total += area2(xy[0], xy[j], xy[j + 1]);
    if (!keep(v->cull, total))
        return;
    double set = kids * frac_vis + 0.5 * straddle;
    acc->setup += (set < kids ? set : kids) + fc;
    double A_vis = screen_area(v, (const double (*)[2])pt, np);
    double A_poly = fabs((double)total) / (2.0 * SUBPIX * SUBPIX);
    /* rows per unit area of the whole triangle when it is in front of the
     * eye, else of the part in front: children scale both by 1/n */
    double ylo, yhi, A_ref;
    if (e->clip[4 * t[0] + 3] > 0 && e->clip[4 * t[1] + 3] > 0 && e->clip[4 * t[2] + 3] > 0) {
        int32_t s[3][2];
        for (int j = 0; j < 3; j++)
            to_screen(v, e->clip + 4 * t[j], s[j]);
        A_ref = fabs((double)area2(s[0], s[1], s[2])) / (2.0 * SUBPIX * SUBPIX);
        ylo = yhi = s[0][1];
        for (int j = 1; j < 3; j++)
            ylo = s[j][1] < ylo ? s[j][1] : ylo, yhi = s[j][1] > yhi ? s[j][1] : yhi;
    } else {
        A_ref = A_poly;
        ylo = yhi = xy[0][1];
        for (int j = 1; j < np; j++)
            ylo = xy[j][1] < ylo ? xy[j][1] : ylo, yhi = xy[j][1] > yhi ? xy[j][1] : yhi;
    }
    double h = (yhi - ylo) / SUBPIX;
    double S = A_ref > 0 ? n * h * A_vis / A_ref : 0.0;
    acc->S += S;
    acc->P += A_vis;
    double set_t = (set < kids ? set : kids) + fc;
    if (e->terms & WSS_TERM_DRAWN)
        acc->Fd += holding(set_t, A_vis);
    if (e->terms & WSS_TERM_SPANS)
        acc->Sd += holding(S, A_vis);
}

static inline void tri_level(const Verts *e, const View *v, const int32_t *t, double n,
                             Acc *acc, double *clipped_frac)
{
    unsigned c0 = e->code[t[0]], c1 = e->code[t[1]], c2 = e->code[t[2]];
    if (!(c0 | c1 | c2)) { /* no plane bit, w > 0 at every corner */
        tri_inside(e, v, t, n, acc);
        return;
    }
    c0 &= PLANES, c1 &= PLANES, c2 &= PLANES;
    if (c0 & c1 & c2) {
        *clipped_frac += (c0 & c1 & c2 & geo_planes(v)) || (!v->mobile) ? 1.0 : 0.0;
        return;
    }
    tri_cut(e, v, t, n, c0, c1, c2, acc, clipped_frac);
}

static void bounds_of(const WssEstimateObject *o, float b[6])
{
    if (o->bounds) {
        memcpy(b, o->bounds, 6 * sizeof *b);
        return;
    }
    for (int k = 0; k < 3; k++)
        b[k] = b[k + 3] = o->nv > 0 ? o->pos[k] : 0.0f;
    for (int32_t i = 1; i < o->nv; i++)
        for (int k = 0; k < 3; k++) {
            float x = o->pos[3 * i + k];
            b[k] = x < b[k] ? x : b[k];
            b[k + 3] = x > b[k + 3] ? x : b[k + 3];
        }
}

/* Corner k (bit 0: x, 1: y, 2: z high) of box b (lo xyz, hi xyz) in clip space. */
static void box_corner(const View *v, const float b[6], int k, float q[4])
{
    const float p[3] = { k & 1 ? b[3] : b[0], k & 2 ? b[4] : b[1], k & 4 ? b[5] : b[2] };
    for (int i = 0; i < 4; i++)
        q[i] = v->mvp[i] * p[0] + v->mvp[4 + i] * p[1] + v->mvp[8 + i] * p[2] + v->mvp[12 + i];
}

/* The renderer's whole-object rejection: every box corner beyond one plane. */
static int box_rejected(const View *v, const float b[6])
{
    unsigned all = 0x3f;
    for (int k = 0; k < 8; k++) {
        float q[4];
        box_corner(v, b, k, q);
        all &= clip_code(q);
    }
    return all != 0;
}

/* ---------------------------------------- near the near plane: the mesh drawn */

/* Why the base mesh fails there (RESULTS.md, "Clip-sweep's near-plane
 * frames"): a base triangle and the decoded surface over it are a small
 * distance apart beside the object, but not beside w close to the near
 * plane, and the projection scales areas by 1 / w^2: at clip-sweep's near
 * plane (0.05) the base estimate counted 40,700 pixels where the level-3 mesh
 * drew 5,100-9,200. So the base triangles within a margin of the near plane
 * are replaced by their children in the mesh drawn, walked exactly (section
 * 4.2's estimator on the real geometry), and the others keep the section 5.1
 * extrapolation. The margin is how far the surface over a base triangle
 * strays from it (WssEstimateObject.tri_offset, measured once per object by
 * wss_estimate_surface_offsets: 0 for a flat interior, 0.1-0.6 of a longest
 * edge on curved shapes, up to 0.86 on the shipped meshes), or without it one
 * longest edge (Loop positions are convex combinations of the one-ring, and
 * the details are a fraction of an edge; control/tests/test_estimate_near.c
 * checks it on its meshes and holds the result against the renderer). */
#define NEAR_MARGIN_EDGES 1.0
/* Not only the triangles whose children may cross the plane: an offset
 * delta of the surface at depth w changes its projected area by about
 * 2 delta / w (areas go as 1 / w^2), so the children are taken up to 8
 * offsets (in z + w, which grows at about twice the depth's rate) in front of
 * the near plane, where that error falls below 25%, the base estimator's own
 * bound on P (control/tests/test_estimate.c); beyond, the base triangles'
 * errors are those of a view without the near plane. */
#define NEAR_DEPTH 16.0
#define NEAR_FLAT 1e-3

/* The near plane's signed distance in clip units, z + w (>= 0: in front). */
static inline float near_dist(const float q[4]) { return q[2] + q[3]; }

/* 1 when the box b has corners on both sides of the near plane. */
static int box_near(const View *v, const float b[6])
{
    int front = 0, behind = 0;
    for (int k = 0; k < 8; k++) {
        float q[4];
        box_corner(v, b, k, q);
        if (near_dist(q) >= 0)
            front = 1;
        else
            behind = 1;
    }
    return front && behind;
}

int32_t wss_estimator_near_triangles(const WssEstimator *e) { return e ? e->near_tris : 0; }

int wss_estimate_near_plane(const WssEstimateObject *o, const WssCamera *cam,
                            const WssRenderSettings *s)
{
    if (!o || !cam || !s || (!o->bounds && (!o->pos || o->nv <= 0)))
        return 0;
    View v;
    make_view(cam, o->model, s, &v);
    float b[6];
    bounds_of(o, b);
    return box_near(&v, b);
}

/* The length of the gradient of plane k's distance (plane_dist) in object
 * coordinates: clip units per object unit across the plane. */
static double plane_gradient(const View *v, int k)
{
    const float *M = v->mvp;
    double g[3];
    for (int c = 0; c < 3; c++) {
        double w = M[4 * c + 3], x = M[4 * c + k / 2];
        g[c] = k & 1 ? w - x : w + x;
    }
    return sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

/* Whether base triangle t (clip coordinates clip) takes its children in the
 * mesh drawn: the surface over it, within delta object units of it, may
 * reach in front of the near plane, and comes within NEAR_DEPTH offsets of
 * it, and is not wholly beyond one side plane (the children there are
 * clipped as their base triangle is: beside or behind the eye). edge: the
 * triangle's longest edge, or < 0 to have it measured (from pos) only when
 * the tests in clip space pass: the tests are a conjunction without side
 * effects, so their order changes no result, and most base triangles of a
 * floor the camera stands on fail those first. */
/* fmin and fmax (a NaN argument loses to a number) inline: the library calls
 * they compile to otherwise were a tenth of a floor's near-plane test. They
 * may differ from the library only in the sign of a zero result, which the
 * comparisons they feed cannot see. */
static inline double min_num(double a, double b)
{
    return isnan(a) ? b : isnan(b) ? a : a < b ? a : b;
}

static inline double max_num(double a, double b)
{
    return isnan(a) ? b : isnan(b) ? a : a > b ? a : b;
}

static double longest_edge(const float *pos, const int32_t *t);
static int near_children(const float *clip, const float *pos, const int32_t *t, double delta,
                         double normal, double g_near, const double g_side[4], double edge)
{
    const float *q[3] = { clip + 4 * t[0], clip + 4 * t[1], clip + 4 * t[2] };
    double d0 = near_dist(q[0]), d1 = near_dist(q[1]), d2 = near_dist(q[2]);
    double lo = min_num(d0, min_num(d1, d2)), hi = max_num(d0, max_num(d1, d2));
    double m = delta * g_near;
    /* may cross the plane (the whole offset), or lies where the offset out
     * of its plane is magnified (only that part changes the depth: a flat
     * object's boundary, moved within its plane by Loop smoothing, is not) */
    if (!(hi >= -m && (lo <= m || lo <= NEAR_DEPTH * normal * g_near)))
        return 0;
    for (int k = 0; k < 4; k++) {
        double ms = delta * g_side[k];
        if (plane_dist(q[0], k) < -ms && plane_dist(q[1], k) < -ms && plane_dist(q[2], k) < -ms)
            return 0;
    }
    /* a surface within a thousandth of an edge of its base triangle (a flat
     * interior) is the base triangle: its area changes by 2 delta / w, under
     * 1% even at clip-sweep's near plane */
    if (edge < 0)
        edge = longest_edge(pos, t);
    return !(delta <= NEAR_FLAT * edge);
}

/* The longest edge of base triangle t (indices checked by the caller). */
static double longest_edge(const float *pos, const int32_t *t)
{
    double e2 = 0;
    for (int j = 0; j < 3; j++) {
        const float *a = pos + 3 * t[j], *b = pos + 3 * t[(j + 1) % 3];
        double d2 = 0;
        for (int k = 0; k < 3; k++)
            d2 += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
        e2 = d2 > e2 ? d2 : e2;
    }
    return sqrt(e2);
}

/* x as a float not below it. */
static float round_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

int wss_estimate_surface_offsets(const WssEstimateObject *o, float *offset)
{
    if (!o || !offset || !o->pos || !o->tri || !o->draw_pos || !o->draw_tri || o->levels <= 0 ||
        o->levels > WSS_MAX_LEVELS || o->nf <= 0 ||
        o->draw_nf != (int64_t)o->nf << (2 * o->levels))
        return WSS_ERR_INVAL;
    int64_t kids = (int64_t)1 << (2 * o->levels);
    for (int32_t f = 0; f < o->nf; f++) {
        const int32_t *t = o->tri + 3 * f;
        double c[3][3];
        for (int j = 0; j < 3; j++) {
            if ((uint32_t)t[j] >= (uint32_t)o->nv)
                return WSS_ERR_INVAL;
            for (int k = 0; k < 3; k++)
                c[j][k] = o->pos[3 * t[j] + k];
        }
        double u[3], v[3], nrm[3];
        for (int k = 0; k < 3; k++)
            u[k] = c[1][k] - c[0][k], v[k] = c[2][k] - c[0][k];
        nrm[0] = u[1] * v[2] - u[2] * v[1];
        nrm[1] = u[2] * v[0] - u[0] * v[2];
        nrm[2] = u[0] * v[1] - u[1] * v[0];
        double len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        const int32_t *ct = o->draw_tri + 3 * (int64_t)f * kids;
        double worst = 0, normal = 0;
        for (int64_t i = 0; i < 3 * kids; i++) {
            if ((uint64_t)ct[i] >= (uint64_t)o->draw_nv)
                return WSS_ERR_INVAL;
            double p[3], q[3], dn = 0;
            for (int k = 0; k < 3; k++)
                p[k] = o->draw_pos[3 * (int64_t)ct[i] + k];
            /* closest.h: Ericson 5.1.5; the squared distance to q */
            const double d2 = wss_triangle_closest(p, c[0], c[1], c[2], q);
            for (int k = 0; k < 3; k++)
                dn += (p[k] - c[0][k]) * nrm[k];
            worst = d2 > worst ? d2 : worst;
            dn = len > 0 ? fabs(dn) / len : sqrt(d2);
            normal = dn > normal ? dn : normal;
        }
        offset[2 * f] = round_up(sqrt(worst));
        offset[2 * f + 1] = round_up(normal);
    }
    return 0;
}

static int grow_drawn(WssEstimator *e, int64_t nv)
{
    if (nv <= e->dcap)
        return 0;
    free(e->dclip), free(e->dcode), free(e->dxy), free(e->dstamp);
    e->dclip = malloc((size_t)nv * 4 * sizeof *e->dclip);
    e->dcode = malloc((size_t)nv);
    e->dxy = malloc((size_t)nv * 2 * sizeof *e->dxy);
    e->dstamp = calloc((size_t)nv, sizeof *e->dstamp);
    e->epoch = 0;
    if (!e->dclip || !e->dcode || !e->dxy || !e->dstamp) {
        free(e->dclip), free(e->dcode), free(e->dxy), free(e->dstamp);
        e->dclip = NULL, e->dcode = NULL, e->dxy = NULL, e->dstamp = NULL, e->dcap = 0;
        return WSS_ERR_NOMEM;
    }
    e->dcap = nv;
    return 0;
}

/* Vertex i of the mesh drawn, transformed as transform() does, once per
 * call. */
static void drawn_vertex(WssEstimator *e, const View *v, const float *pos, int32_t i)
{
    if (e->dstamp[i] == e->epoch)
        return;
    e->dstamp[i] = e->epoch;
    transform_vertex(v, pos + 3 * i, e->dclip + 4 * i, &e->dcode[i], e->dxy + 2 * i);
}

/* Base triangle f near the near plane: its kids children in the mesh drawn
 * (listed base triangle by base triangle), each counted as a base triangle
 * at level 0 (tri_level with n = 1: clipped polygon, its screen area and
 * rows; not the exact estimator's row walk, whose cost grows with the rows
 * and would make these frames' estimate cost a third of their drawing); the
 * clipped fraction is the children's mean. */
static void tri_drawn(WssEstimator *e, const View *v, const WssEstimateObject *o, int32_t f,
                      int64_t kids, Acc *acc, double *clipped_frac)
{
    const int32_t *ct = o->draw_tri + 3 * (int64_t)f * kids;
    const Verts dv = { e->dclip, e->dcode, e->dxy, e->terms };
    double clipped = 0;
    for (int64_t c = 0; c < kids; c++) {
        const int32_t *t = ct + 3 * c;
        if ((uint64_t)t[0] >= (uint64_t)o->draw_nv || (uint64_t)t[1] >= (uint64_t)o->draw_nv ||
            (uint64_t)t[2] >= (uint64_t)o->draw_nv)
            continue;
        for (int j = 0; j < 3; j++)
            drawn_vertex(e, v, o->draw_pos, t[j]);
        unsigned c0 = dv.code[t[0]], c1 = dv.code[t[1]], c2 = dv.code[t[2]];
        if (!(c0 | c1 | c2) || (c0 & c1 & c2 & PLANES)) {
            tri_level(&dv, v, t, 1.0, acc, &clipped);
            continue;
        }
        /* a child some plane cuts: the clipper's pieces walked as the
         * renderer walks them (they lie along the image border and the near
         * plane's cut, so they are few; the area rule of tri_level misses
         * the rows of a piece much larger than the image) */
        Acc a = { 0 };
        tri_exact(&dv, v, t, &a);
        acc->Vc += a.Vc, acc->Fc += a.Fc, acc->setup += a.setup;
        acc->S += a.S, acc->P += a.P, acc->Fd += a.Fd, acc->Sd += a.Sd;
        unsigned out = v->mobile ? (P_NEAR | P_BEHIND) : (PLANES | P_BEHIND);
        clipped += (((c0 & out) != 0) + ((c1 & out) != 0) + ((c2 & out) != 0)) / 3.0;
    }
    *clipped_frac += clipped / (double)kids;
}

/* The object as the ellipsoid inscribed in its box, projected about its
 * centre: its ellipse's area (clipped by the overlap of the ellipse's box
 * with the image) is P; half the triangles face the viewer; they are
 * equilateral and share P, so each spans sqrt(sqrt(3) P / F_front) rows. */
static void estimate_bounds(const View *v, const float b[6], double F, double V,
                            WssWorkload *w)
{
    const float *M = v->mvp;
    double c[3], q[4], axis[3][4];
    for (int k = 0; k < 3; k++)
        c[k] = 0.5 * ((double)b[k] + b[k + 3]);
    for (int i = 0; i < 4; i++) {
        q[i] = M[i] * c[0] + M[4 + i] * c[1] + M[8 + i] * c[2] + M[12 + i];
        for (int k = 0; k < 3; k++)
            axis[k][i] = M[4 * k + i] * 0.5 * ((double)b[k + 3] - b[k]);
    }
    double W = v->W, H = v->H, frac = 1.0, area, ex, ey, cx, cy;
    if (q[3] > 1e-9) {
        double J[2][3];
        for (int k = 0; k < 3; k++) {
            J[0][k] = 0.5 * W * (axis[k][0] * q[3] - q[0] * axis[k][3]) / (q[3] * q[3]);
            J[1][k] = -0.5 * H * (axis[k][1] * q[3] - q[1] * axis[k][3]) / (q[3] * q[3]);
        }
        double a = 0, bb = 0, cc = 0;
        for (int k = 0; k < 3; k++)
            a += J[0][k] * J[0][k], bb += J[0][k] * J[1][k], cc += J[1][k] * J[1][k];
        double det = a * cc - bb * bb;
        area = M_PI * sqrt(det > 0 ? det : 0);
        ex = sqrt(a), ey = sqrt(cc);
        cx = (q[0] / q[3] + 1) * 0.5 * W, cy = (1 - q[1] / q[3]) * 0.5 * H;
    } else {
        /* the centre is behind the eye: the object wraps the viewer */
        area = W * H, ex = W, ey = H, cx = W / 2, cy = H / 2;
    }
    double x0 = cx - ex, x1 = cx + ex, y0 = cy - ey, y1 = cy + ey;
    double ox = fmin(x1, W) - fmax(x0, 0), oy = fmin(y1, H) - fmax(y0, 0);
    if (ox <= 0 || oy <= 0)
        frac = 0;
    else
        frac = (ox * oy) / ((x1 - x0) * (y1 - y0));
    double P = area * frac;
    P = P < W * H ? P : W * H;
    double front = 0.5 * F * frac;
    w->V = V, w->F = F;
    w->pclipped = 1.0 - frac;
    w->P = P;
    w->S = front > 0 ? sqrt(sqrt(3.0) * P * front) : 0;
    w->Fd = holding(front, P);
    w->Sd = holding(w->S, P);
    /* the image border inside the ellipse's box cuts triangles of both faces */
    if (frac > 0 && frac < 1 && !v->mobile && front > 0) {
        double border = 0;
        border += x0 < 0 ? oy : 0;
        border += x1 > W ? oy : 0;
        border += y0 < 0 ? ox : 0;
        border += y1 > H ? ox : 0;
        double edge = sqrt(4.0 * (P / front) / sqrt(3.0));
        double cut = edge > 0 ? 2.0 * border / edge : 0;
        w->Vc = 2 * cut, w->Fc = 0.5 * cut;
    }
    double tris = w->F + w->Fc;
    w->pculled = tris > 0 ? 1.0 - (front + w->Fc) / tris : 0;
}

int wss_estimate(WssEstimator *e, WssEstimatorKind kind, const WssEstimateObject *o,
                 const WssCamera *cam, const WssRenderSettings *s, WssWorkload *out)
{
    memset(out, 0, sizeof *out);
    if (e)
        e->near_tris = 0;
    if (!e || !o || !cam || !s || o->nv < 0 || o->nf < 0 || o->levels < 0 ||
        o->levels > WSS_MAX_LEVELS || (unsigned)kind >= WSS_EST_COUNT)
        return WSS_ERR_INVAL;
    if (kind != WSS_EST_BOUNDS && (!o->pos || (o->nf > 0 && !o->tri)))
        return WSS_ERR_INVAL;
    if (kind == WSS_EST_BOUNDS && !o->bounds && !o->pos)
        return WSS_ERR_INVAL;
    View v;
    make_view(cam, o->model, s, &v);
    out->mode = o->mode;
    int lights = 0;
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        lights += s->lighting && s->lights[i].enabled;
    out->L = lights;
    out->pshaded = 0.5; /* as the paper fixes it */
    out->light_fast = light_fast(s, &v, o->mode);
    int levels = kind == WSS_EST_EXACT ? 0 : o->levels;
    double n = (double)(1 << levels);
    double F = o->draw_nf > 0 ? (double)o->draw_nf : o->nf * n * n;
    double V = o->draw_nv > 0 ? (double)o->draw_nv : levels ? F / 2 : o->nv;
    out->V = V, out->F = F;

    float b[6];
    if (s->object_rejection || kind == WSS_EST_BOUNDS) {
        bounds_of(o, b);
        if (s->object_rejection && box_rejected(&v, b)) {
            out->rejected = 1;
            return 0;
        }
    }
    if (kind == WSS_EST_BOUNDS) {
        estimate_bounds(&v, b, F, V, out);
        out->Fd = e->terms & WSS_TERM_DRAWN ? out->Fd : 0.0;
        out->Sd = e->terms & WSS_TERM_SPANS ? out->Sd : 0.0;
        return 0;
    }
    int rc = grow(e, o->nv);
    if (rc)
        return rc;
    Acc acc = { 0 };
    transform(e, &v, o->nv, o->pos, &acc);
    const Verts bv = base_verts(e);
    if (levels == 0) {
        for (int32_t f = 0; f < o->nf; f++) {
            const int32_t *t = o->tri + 3 * f;
            if ((uint32_t)t[0] >= (uint32_t)o->nv || (uint32_t)t[1] >= (uint32_t)o->nv ||
                (uint32_t)t[2] >= (uint32_t)o->nv)
                continue;
            tri_exact(&bv, &v, t, &acc);
        }
        out->pclipped = o->nv > 0 ? acc.clipped / o->nv : 0;
    } else {
        double clipped_frac = 0;
        int near = 0; /* the near-plane path is on */
        double g_near = 0, g_side[4] = { 0 };
        int64_t kids = (int64_t)1 << (2 * levels);
        if (o->draw_pos && o->draw_tri && o->draw_nv > 0 && o->draw_nf == o->nf * kids) {
            float bx[6];
            bounds_of(o, bx);
            if (box_near(&v, bx)) {
                near = 1;
                g_near = plane_gradient(&v, 4);
                for (int k = 0; k < 4; k++)
                    g_side[k] = plane_gradient(&v, k);
                rc = grow_drawn(e, o->draw_nv);
                if (rc)
                    return rc;
                if (++e->epoch == 0) {
                    memset(e->dstamp, 0, (size_t)e->dcap * sizeof *e->dstamp);
                    e->epoch = 1;
                }
            }
        }
        for (int32_t f = 0; f < o->nf; f++) {
            const int32_t *t = o->tri + 3 * f;
            if ((uint32_t)t[0] >= (uint32_t)o->nv || (uint32_t)t[1] >= (uint32_t)o->nv ||
                (uint32_t)t[2] >= (uint32_t)o->nv)
                continue;
            /* elsewhere nothing more is read per triangle; nor where the
             * surface is measured to lie on its base triangle (a flat
             * interior: near_children's flatness test refuses it whatever the
             * edge, which is never negative or NaN), whose edge length is a
             * square root per triangle over a whole floor */
            if (near && !(o->tri_offset && o->tri_offset[2 * f] <= 0.0f)) {
                double edge = o->tri_offset ? -1.0 : longest_edge(o->pos, t);
                double delta = o->tri_offset ? o->tri_offset[2 * f] : NEAR_MARGIN_EDGES * edge;
                double normal = o->tri_offset ? o->tri_offset[2 * f + 1] : delta;
                if (near_children(e->clip, o->pos, t, delta, normal, g_near, g_side, edge)) {
                    tri_drawn(e, &v, o, f, kids, &acc, &clipped_frac);
                    e->near_tris++;
                    continue;
                }
            }
            tri_level(&bv, &v, t, n, &acc, &clipped_frac);
        }
        out->pclipped = o->nf > 0 ? clipped_frac / o->nf : 0;
        /* the extrapolated counts are per base triangle: scale to the mesh drawn
         * when its exact size is known */
        double kf = o->nf > 0 ? F / (o->nf * n * n) : 1.0;
        acc.setup *= kf;
    }
    out->Vc = acc.Vc, out->Fc = acc.Fc;
    out->S = acc.S, out->P = acc.P;
    out->Fd = acc.Fd * (levels ? (o->nf > 0 ? F / (o->nf * n * n) : 1.0) : 1.0);
    out->Sd = acc.Sd;
    /* the exact walk counts them on the way (no cost to speak of): left 0
     * all the same when not asked for, as the other estimators leave them */
    out->Fd = e->terms & WSS_TERM_DRAWN ? out->Fd : 0.0;
    out->Sd = e->terms & WSS_TERM_SPANS ? out->Sd : 0.0;
    double tris = F + acc.Fc;
    out->pculled = tris > 0 ? 1.0 - acc.setup / tris : 0;
    return 0;
}

/* ------------------------------------------------ the cheapest estimate */

static const char *const choice_names[WSS_CHOICE_COUNT] = {
    "rejected", "bounds", "base-inside", "base", "exact",
};

const char *wss_estimate_choice_name(WssEstimateChoice c)
{
    return (unsigned)c < WSS_CHOICE_COUNT ? choice_names[c] : NULL;
}

/* Expected relative error of an object's predicted time by estimator, from
 * the estimators' measured count errors against the renderer's (RESULTS.md,
 * "Rendering-time model"): the bounding volume's P is off by 31% on average,
 * the base mesh's P and S by 5-7% inside the view and more where the clipper
 * works (Vc up to 38%). */
#define ERR_BOUNDS 0.35
#define ERR_BASE_INSIDE 0.07
#define ERR_BASE_CLIPPED 0.12

int wss_estimate_auto(WssEstimator *e, const WssEstimateObject *o, const WssCamera *cam,
                      const WssRenderSettings *s, const WssDeviceProfile *p, double target,
                      double budget_ms, WssWorkload *out, WssEstimateChoice *choice)
{
    WssEstimateChoice c = WSS_CHOICE_BOUNDS;
    memset(out, 0, sizeof *out);
    if (!e || !o || !cam || !s || !p || !(target >= 0) || !(budget_ms >= 0))
        return WSS_ERR_INVAL;
    /* the bounding volume first: it also makes the rejection test */
    int rc = wss_estimate(e, WSS_EST_BOUNDS, o, cam, s, out);
    if (rc)
        return rc;
    double allow = target * budget_ms;
    if (out->rejected) {
        c = WSS_CHOICE_REJECTED;
    } else if (ERR_BOUNDS * wss_model_object_ms(p, out) > allow) {
        /* the box against the clipping planes: wholly inside, no clipping terms */
        View v;
        make_view(cam, o->model, s, &v);
        float b[6];
        bounds_of(o, b);
        unsigned any = 0;
        for (int k = 0; k < 8; k++) {
            float pt[3] = { k & 1 ? b[3] : b[0], k & 2 ? b[4] : b[1], k & 4 ? b[5] : b[2] };
            float q[4];
            for (int i = 0; i < 4; i++)
                q[i] = v.mvp[i] * pt[0] + v.mvp[4 + i] * pt[1] + v.mvp[8 + i] * pt[2] +
                       v.mvp[12 + i];
            any |= clip_code(q);
        }
        int inside = !(any & geo_planes(&v));
        int exact_possible = o->levels == 0 || (o->draw_pos && o->draw_tri && o->draw_nv > 0);
        c = WSS_CHOICE_EXACT;
        if (o->levels > 0) {
            WssWorkload w;
            rc = wss_estimate(e, WSS_EST_BASE, o, cam, s, &w);
            if (rc)
                return rc;
            double err = (inside ? ERR_BASE_INSIDE : ERR_BASE_CLIPPED) * wss_model_object_ms(p, &w);
            if (err <= allow || !exact_possible) {
                *out = w;
                c = inside ? WSS_CHOICE_BASE_INSIDE : WSS_CHOICE_BASE;
            }
        }
        if (c == WSS_CHOICE_EXACT) {
            WssEstimateObject d = *o;
            if (o->levels > 0) {
                d.pos = o->draw_pos, d.tri = o->draw_tri;
                d.nv = (int32_t)o->draw_nv, d.nf = (int32_t)o->draw_nf;
                d.levels = 0;
            }
            rc = wss_estimate(e, WSS_EST_EXACT, &d, cam, s, out);
            if (rc)
                return rc;
        }
    }
    if (choice)
        *choice = c;
    return 0;
}
