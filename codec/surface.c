/* Surface queries over the original mesh: Embree 3 finds candidate faces from
 * its float BVH, every distance and point is then computed in double (closest
 * point on a triangle: Ericson, Real-Time Collision Detection, 5.1.5, in
 * closest.h). */
#include "surface.h"

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE
#include <embree3/rtcore.h>

struct WssSurface {
    const WssMesh *m;
    double *fn;              /* 3 * nf unit normals */
    int32_t *vf_off, *vf;    /* faces around each vertex (CSR) */
    uint8_t *bmask;          /* boundary edges per face */
    uint8_t *fmask;          /* feature (sharp) edges per face */
    double diag;
    double margin;           /* covers Embree's float copy of the mesh and the query */
    RTCDevice dev;
    RTCScene scene;
    /* Queries answered so far (wss_surface_work): reached through a pointer
     * so that const queries may count. */
    int64_t work_count, *work;
};

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void sub3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[0] - b[0], r[1] = a[1] - b[1], r[2] = a[2] - b[2];
}

static inline const double *corner(const WssMesh *m, int32_t f, int k)
{
    return m->pos + 3 * (int64_t)m->tri[3 * (int64_t)f + k];
}

int64_t wss_surface_work(const WssSurface *s)
{
    return s ? *s->work : 0;
}

double wss_surface_face_closest(const WssSurface *s, int32_t f, const double q[3], double p[3])
{
    ++*s->work;
    return wss_triangle_closest(q, corner(s->m, f, 0), corner(s->m, f, 1), corner(s->m, f, 2), p);
}

double wss_surface_edge_closest(const WssSurface *s, int32_t f, int k, const double q[3], double p[3])
{
    return wss_segment_closest(q, corner(s->m, f, k), corner(s->m, f, (k + 1) % 3), p);
}

const WssMesh *wss_surface_mesh(const WssSurface *s)
{
    return s->m;
}

const double *wss_surface_normals(const WssSurface *s)
{
    return s->fn;
}

const int32_t *wss_surface_vertex_faces(const WssSurface *s, int32_t v, int32_t *count)
{
    *count = s->vf_off[v + 1] - s->vf_off[v];
    return s->vf + s->vf_off[v];
}

unsigned wss_surface_boundary_edges(const WssSurface *s, int32_t f)
{
    return s->bmask[f];
}

unsigned wss_surface_feature_edges(const WssSurface *s, int32_t f)
{
    return s->fmask[f];
}

double wss_surface_diag(const WssSurface *s)
{
    return s->diag;
}

static bool face_accepted(const WssSurface *s, const WssSurfaceFilter *flt, int32_t f)
{
    if (!flt)
        return true;
    if (flt->mark && flt->mark[f] != flt->mark_value)
        return false;
    if (flt->normal && dot3(s->fn + 3 * (int64_t)f, flt->normal) < flt->min_dot)
        return false;
    return true;
}

static bool point_accepted(const WssSurfaceFilter *flt, const double p[3])
{
    if (!flt || !flt->center)
        return true;
    double d[3];
    sub3(d, p, flt->center);
    return dot3(d, d) <= flt->radius * flt->radius;
}

/* ------------------------------------------------------------ build */

static int build_adjacency(WssSurface *s)
{
    const WssMesh *m = s->m;
    if (!(s->vf_off = calloc((size_t)m->nv + 1, sizeof(int32_t))) ||
        !(s->vf = malloc(3 * (size_t)m->nf * sizeof(int32_t))) ||
        !(s->bmask = calloc((size_t)m->nf, 1)) || !(s->fmask = calloc((size_t)m->nf, 1)))
        return WSS_ERR_NOMEM;
    const double feature_cos = cos(WSS_SURFACE_FEATURE_DEG * 3.14159265358979323846 / 180.0);
    for (int64_t i = 0; i < 3 * (int64_t)m->nf; i++)
        s->vf_off[m->tri[i] + 1]++;
    for (int32_t v = 0; v < m->nv; v++)
        s->vf_off[v + 1] += s->vf_off[v];
    int32_t *fill = malloc((size_t)m->nv * sizeof(int32_t));
    if (!fill)
        return WSS_ERR_NOMEM;
    memcpy(fill, s->vf_off, (size_t)m->nv * sizeof(int32_t));
    for (int32_t f = 0; f < m->nf; f++)
        for (int k = 0; k < 3; k++)
            s->vf[fill[m->tri[3 * (int64_t)f + k]]++] = f;
    free(fill);
    /* An edge is on the boundary when no other face around its first end
     * also holds its second end. */
    for (int32_t f = 0; f < m->nf; f++) {
        for (int k = 0; k < 3; k++) {
            const int32_t a = m->tri[3 * (int64_t)f + k], b = m->tri[3 * (int64_t)f + (k + 1) % 3];
            bool shared = false, sharp = false;
            for (int32_t i = s->vf_off[a]; i < s->vf_off[a + 1] && !shared; i++) {
                const int32_t g = s->vf[i];
                const int32_t *t = m->tri + 3 * (int64_t)g;
                shared = g != f && (t[0] == b || t[1] == b || t[2] == b);
                sharp = shared && dot3(s->fn + 3 * (int64_t)f, s->fn + 3 * (int64_t)g) < feature_cos;
            }
            if (!shared)
                s->bmask[f] |= (uint8_t)(1u << k);
            if (sharp)
                s->fmask[f] |= (uint8_t)(1u << k);
        }
    }
    return 0;
}

static void line_filter(const struct RTCFilterFunctionNArguments *args);

static int build_scene(WssSurface *s)
{
    const WssMesh *m = s->m;
    if (!(s->dev = rtcNewDevice("threads=1")))
        return WSS_ERR_NOMEM;
    if (!(s->scene = rtcNewScene(s->dev)))
        return WSS_ERR_NOMEM;
    rtcSetSceneBuildQuality(s->scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(s->dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g)
        return WSS_ERR_NOMEM;
    float *v = (float *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                3 * sizeof(float), (size_t)m->nv);
    unsigned *ix = (unsigned *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                       3 * sizeof(unsigned), (size_t)m->nf);
    if (!v || !ix) {
        rtcReleaseGeometry(g);
        return WSS_ERR_NOMEM;
    }
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++)
        v[i] = (float)m->pos[i];
    for (int64_t i = 0; i < 3 * (int64_t)m->nf; i++)
        ix[i] = (unsigned)m->tri[i];
    rtcSetGeometryIntersectFilterFunction(g, line_filter);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s->scene);
    return rtcGetDeviceError(s->dev) == RTC_ERROR_NONE ? 0 : WSS_ERR_NOMEM;
}

int wss_surface_create(const WssMesh *m, WssSurface **out)
{
    if (!m || !out || m->nv <= 0 || m->nf <= 0 || !m->pos || !m->tri)
        return WSS_ERR_INVAL;
    *out = NULL;
    WssSurface *s = calloc(1, sizeof *s);
    if (!s)
        return WSS_ERR_NOMEM;
    s->m = m;
    s->work = &s->work_count;
    double lo[3], hi[3], maxabs = 0.0;
    wss_mesh_bounds(m, lo, hi);
    for (int k = 0; k < 3; k++)
        maxabs = fmax(maxabs, fmax(fabs(lo[k]), fabs(hi[k])));
    s->diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
    /* float keeps 24 bits: 1e-6 of the largest magnitude covers the rounding
     * of the mesh and of the query point with room. */
    s->margin = 1e-6 * maxabs + DBL_MIN;
    int rc = 0;
    if (!(s->fn = malloc(3 * (size_t)m->nf * sizeof(double))))
        rc = WSS_ERR_NOMEM;
    for (int32_t f = 0; f < m->nf && !rc; f++) {
        double u[3], w[3], n[3];
        sub3(u, corner(m, f, 1), corner(m, f, 0));
        sub3(w, corner(m, f, 2), corner(m, f, 0));
        n[0] = u[1] * w[2] - u[2] * w[1];
        n[1] = u[2] * w[0] - u[0] * w[2];
        n[2] = u[0] * w[1] - u[1] * w[0];
        const double len = sqrt(dot3(n, n));
        for (int k = 0; k < 3; k++)
            s->fn[3 * (int64_t)f + k] = len > 0.0 ? n[k] / len : 0.0;
    }
    if (!rc)
        rc = build_adjacency(s);
    if (!rc)
        rc = build_scene(s);
    if (rc) {
        wss_surface_free(s);
        return rc;
    }
    *out = s;
    return 0;
}

void wss_surface_free(WssSurface *s)
{
    if (!s)
        return;
    if (s->scene)
        rtcReleaseScene(s->scene);
    if (s->dev)
        rtcReleaseDevice(s->dev);
    free(s->fn);
    free(s->vf_off);
    free(s->vf);
    free(s->bmask);
    free(s->fmask);
    free(s);
}

/* ------------------------------------------------------------ closest point */

typedef struct PointCtx {
    const WssSurface *s;
    const WssSurfaceFilter *flt;
    const double *q;
    double best2;
    int32_t best_f;
    double best_p[3];
} PointCtx;

/* The distance is exact in double; Embree's radius (float) is shrunk to it
 * plus the margin, so that no face nearer in double is pruned by the float
 * bounds. */
static bool point_cb(struct RTCPointQueryFunctionArguments *args)
{
    PointCtx *c = (PointCtx *)args->userPtr;
    const int32_t f = (int32_t)args->primID;
    if (!face_accepted(c->s, c->flt, f))
        return false;
    double p[3];
    const double d2 = wss_surface_face_closest(c->s, f, c->q, p);
    if (!(d2 < c->best2) || !point_accepted(c->flt, p))
        return false;
    c->best2 = d2;
    c->best_f = f;
    memcpy(c->best_p, p, sizeof p);
    const float r = (float)(sqrt(d2) * (1.0 + 1e-6) + c->s->margin);
    if (r < args->query->radius) {
        args->query->radius = r;
        return true;
    }
    return false;
}

int wss_surface_closest(const WssSurface *s, const double q[3], double radius,
                        const WssSurfaceFilter *flt, WssSurfaceHit *hit)
{
    if (!s || !q || !hit || !(radius >= 0.0))
        return WSS_ERR_INVAL;
    ++*s->work;
    PointCtx c = {s, flt, q, radius * radius, -1, {0, 0, 0}};
    if (isinf(radius))
        c.best2 = INFINITY;
    struct RTCPointQuery pq;
    pq.x = (float)q[0];
    pq.y = (float)q[1];
    pq.z = (float)q[2];
    pq.time = 0.0f;
    pq.radius = isinf(radius) ? INFINITY : (float)(radius * (1.0 + 1e-6) + s->margin);
    struct RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    rtcPointQuery(s->scene, &pq, &ctx, point_cb, &c);
    if (c.best_f < 0)
        return 0;
    hit->face = c.best_f;
    memcpy(hit->p, c.best_p, sizeof c.best_p);
    hit->dist = sqrt(c.best2);
    hit->t = 0.0;
    return 1;
}

/* ------------------------------------------------------------ lines */

/* Embree passes the context pointer to the filter: the query's own data
 * follows the context it begins with. */
typedef struct LineCtx {
    struct RTCIntersectContext ctx;
    const WssSurface *s;
    const WssSurfaceFilter *flt;
} LineCtx;

static void hit_point(const WssSurface *s, int32_t f, double u, double v, double p[3])
{
    const double *a = corner(s->m, f, 0), *b = corner(s->m, f, 1), *c = corner(s->m, f, 2);
    for (int k = 0; k < 3; k++)
        p[k] = (1.0 - u - v) * a[k] + u * b[k] + v * c[k];
}

/* rtcore_ray.h's RTCHitN accessors are C++ only: the same structure-of-arrays
 * layout (u, v after the three normal components, then primID) read in C. */
static inline float hitn_u(const struct RTCHitN *h, unsigned n, unsigned i)
{
    return ((const float *)h)[3 * n + i];
}
static inline float hitn_v(const struct RTCHitN *h, unsigned n, unsigned i)
{
    return ((const float *)h)[4 * n + i];
}
static inline unsigned hitn_prim(const struct RTCHitN *h, unsigned n, unsigned i)
{
    return ((const unsigned *)h)[5 * n + i];
}

static void line_filter(const struct RTCFilterFunctionNArguments *args)
{
    const LineCtx *c = (const LineCtx *)args->context;
    for (unsigned i = 0; i < args->N; i++) {
        if (args->valid[i] != -1)
            continue;
        const int32_t f = (int32_t)hitn_prim(args->hit, args->N, i);
        bool ok = face_accepted(c->s, c->flt, f);
        if (ok && c->flt && c->flt->center) {
            double p[3];
            hit_point(c->s, f, hitn_u(args->hit, args->N, i), hitn_v(args->hit, args->N, i), p);
            ok = point_accepted(c->flt, p);
        }
        if (!ok)
            args->valid[i] = 0;
    }
}

/* One cast from o along sign * d; 1 with the hit when there is one. */
static int cast(const WssSurface *s, const double o[3], const double d[3], double sign, double tmax,
                const WssSurfaceFilter *flt, WssSurfaceHit *hit)
{
    /* Start a little behind o, so that a face through o is found by one of
     * the two casts whatever the float rounding of the origin. */
    const double dl = sqrt(dot3(d, d));
    const double back = 4.0 * s->margin / dl;
    LineCtx c;
    rtcInitIntersectContext(&c.ctx);
    c.s = s;
    c.flt = flt;
    struct RTCRayHit rh;
    rh.ray.org_x = (float)(o[0] - sign * back * d[0]);
    rh.ray.org_y = (float)(o[1] - sign * back * d[1]);
    rh.ray.org_z = (float)(o[2] - sign * back * d[2]);
    rh.ray.dir_x = (float)(sign * d[0]);
    rh.ray.dir_y = (float)(sign * d[1]);
    rh.ray.dir_z = (float)(sign * d[2]);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = (float)(tmax + 2.0 * back);
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s->scene, &c.ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    hit->face = (int32_t)rh.hit.primID;
    hit_point(s, hit->face, rh.hit.u, rh.hit.v, hit->p);
    double op[3];
    sub3(op, hit->p, o);
    hit->t = dot3(op, d) / (dl * dl);
    hit->dist = fabs(hit->t) * dl;
    return fabs(hit->t) <= tmax;
}

int wss_surface_line(const WssSurface *s, const double o[3], const double d[3], double tmax,
                     const WssSurfaceFilter *flt, WssSurfaceHit *hit)
{
    if (!s || !o || !d || !hit || !(tmax >= 0.0) || !(dot3(d, d) > 0.0))
        return WSS_ERR_INVAL;
    ++*s->work;
    WssSurfaceHit h[2];
    const int fwd = cast(s, o, d, 1.0, tmax, flt, &h[0]);
    const int bwd = cast(s, o, d, -1.0, tmax, flt, &h[1]);
    if (!fwd && !bwd)
        return 0;
    /* Ties (a face through o seen both ways) go to the forward cast. */
    *hit = fwd && (!bwd || h[0].dist <= h[1].dist) ? h[0] : h[1];
    return 1;
}

/* The acceptance measure of a decoded output (RESULTS, "Encoder front end"):
 * the encoder's own check (wss_remesh_count_flips) also counts zero-area
 * triangles, which have no orientation to compare. */
int64_t wss_surface_count_flipped(const WssSurface *s, const WssMesh *m)
{
    const double *fn = wss_surface_normals(s);
    int64_t flips = 0;
    for (int32_t f = 0; f < m->nf; f++) {
        const int32_t *t = m->tri + 3 * (int64_t)f;
        const double *a = m->pos + 3 * (int64_t)t[0], *b = m->pos + 3 * (int64_t)t[1],
                     *c = m->pos + 3 * (int64_t)t[2];
        double u[3], w[3], g[3];
        sub3(u, b, a);
        sub3(w, c, a);
        for (int k = 0; k < 3; k++)
            g[k] = (a[k] + b[k] + c[k]) / 3;
        const double n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                              u[0] * w[1] - u[1] * w[0] };
        WssSurfaceHit hit;
        if (wss_surface_closest(s, g, INFINITY, NULL, &hit) != 1)
            continue;
        if (dot3(n, fn + 3 * (int64_t)hit.face) < 0)
            flips++;
    }
    return flips;
}

#else /* !WSS_HAVE_EMBREE */

int64_t wss_surface_count_flipped(const WssSurface *s, const WssMesh *m)
{
    (void)s, (void)m;
    return 0;
}

struct WssSurface {
    int unused;
};

int wss_surface_create(const WssMesh *m, WssSurface **out)
{
    (void)m;
    if (out)
        *out = NULL;
    return WSS_ERR_UNSUPPORTED;
}

void wss_surface_free(WssSurface *s)
{
    (void)s;
}

const WssMesh *wss_surface_mesh(const WssSurface *s)
{
    (void)s;
    return NULL;
}

const double *wss_surface_normals(const WssSurface *s)
{
    (void)s;
    return NULL;
}

const int32_t *wss_surface_vertex_faces(const WssSurface *s, int32_t v, int32_t *count)
{
    (void)s, (void)v;
    *count = 0;
    return NULL;
}

unsigned wss_surface_boundary_edges(const WssSurface *s, int32_t f)
{
    (void)s, (void)f;
    return 0;
}

unsigned wss_surface_feature_edges(const WssSurface *s, int32_t f)
{
    (void)s, (void)f;
    return 0;
}

double wss_surface_diag(const WssSurface *s)
{
    (void)s;
    return 0.0;
}

int64_t wss_surface_work(const WssSurface *s)
{
    (void)s;
    return 0;
}

double wss_surface_face_closest(const WssSurface *s, int32_t f, const double q[3], double p[3])
{
    (void)s, (void)f, (void)q, (void)p;
    return INFINITY;
}

double wss_surface_edge_closest(const WssSurface *s, int32_t f, int k, const double q[3], double p[3])
{
    (void)s, (void)f, (void)k, (void)q, (void)p;
    return INFINITY;
}

int wss_surface_closest(const WssSurface *s, const double q[3], double radius,
                        const WssSurfaceFilter *flt, WssSurfaceHit *hit)
{
    (void)s, (void)q, (void)radius, (void)flt, (void)hit;
    return WSS_ERR_UNSUPPORTED;
}

int wss_surface_line(const WssSurface *s, const double o[3], const double d[3], double tmax,
                     const WssSurfaceFilter *flt, WssSurfaceHit *hit)
{
    (void)s, (void)o, (void)d, (void)tmax, (void)flt, (void)hit;
    return WSS_ERR_UNSUPPORTED;
}

#endif

