/*
 * Surface-to-surface distance in the manner of Metro (P. Cignoni, C. Rocchini,
 * R. Scopigno, "Metro: measuring error on simplified surfaces", CGF 1998):
 * area-uniform samples on one surface, exact closest points on the other, both
 * ways. Closest point on a triangle: Ericson, Real-Time Collision Detection,
 * section 5.1.5 (Voronoi regions of the triangle's features).
 */
#include "surface.h"
#include "wss_codec.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

static void set_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

#ifdef WSS_HAVE_EMBREE

/* Cheap structural checks: the metric accepts any triangle soup with indices in
 * range and finite coordinates (decimated or remeshed results need not have
 * passed wss_mesh_validate). */
static int check_mesh(const WssMesh *m, const char *what, char *err, size_t errlen)
{
    if (!m || m->nv <= 0 || m->nf <= 0 || !m->pos || !m->tri) {
        set_err(err, errlen, "mesh %s: no vertices or no faces", what);
        return WSS_ERR_EMPTY;
    }
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++) {
        if (!isfinite(m->pos[i])) {
            set_err(err, errlen, "mesh %s: vertex %lld has a non-finite coordinate", what,
                    (long long)(i / 3));
            return WSS_ERR_NONFINITE;
        }
    }
    for (int64_t i = 0; i < 3 * (int64_t)m->nf; i++) {
        if (m->tri[i] < 0 || m->tri[i] >= m->nv) {
            set_err(err, errlen, "mesh %s: face %lld refers to vertex %d of %d", what,
                    (long long)(i / 3), m->tri[i], m->nv);
            return WSS_ERR_INDEX;
        }
    }
    return 0;
}

/* ------------------------------------------------------------ geometry */

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void sub3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}

static double tri_area(const WssMesh *m, int32_t f)
{
    const double *a = m->pos + 3 * m->tri[3 * f];
    const double *b = m->pos + 3 * m->tri[3 * f + 1];
    const double *c = m->pos + 3 * m->tri[3 * f + 2];
    double u[3], v[3];
    sub3(u, b, a);
    sub3(v, c, a);
    double n0 = u[1] * v[2] - u[2] * v[1];
    double n1 = u[2] * v[0] - u[0] * v[2];
    double n2 = u[0] * v[1] - u[1] * v[0];
    return 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2);
}

/* ------------------------------------------------------------ sampling */

/* splitmix64 (Steele, Lea, Flood 2014): a tiny, fixed PRNG, so that samples are
 * the same on every platform and library version. */
static inline uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double unit_random(uint64_t *s)
{
    return (double)(splitmix64(s) >> 11) * (1.0 / 9007199254740992.0);
}

/* ------------------------------------------------------------ Embree */

typedef struct Target {
    const WssMesh *m;
    RTCDevice dev;
    RTCScene scene;
    double maxabs;   /* largest coordinate magnitude */
    double margin;   /* absolute slack covering Embree's float copy of the mesh */
} Target;

typedef struct Query {
    const WssMesh *m;
    const double *p;  /* the query point in double */
    double best2;     /* squared distance to the closest triangle so far */
    int32_t best_f;
    double margin;
} Query;

static double face_dist2(const WssMesh *m, int32_t f, const double p[3])
{
    const int32_t *t = m->tri + 3 * (int64_t)f;
    double r[3];
    return wss_triangle_closest(p, m->pos + 3 * t[0], m->pos + 3 * t[1], m->pos + 3 * t[2], r);
}

/* Embree finds candidate triangles from float bounds; the distance is taken in
 * double here. The radius is shrunk to the best distance plus a margin larger
 * than the float rounding of the mesh, so no triangle that is closer in double
 * can be pruned by the float bounds. */
static bool point_query_cb(struct RTCPointQueryFunctionArguments *args)
{
    Query *q = (Query *)args->userPtr;
    int32_t f = (int32_t)args->primID;
    double d2 = face_dist2(q->m, f, q->p);
    if (d2 < q->best2) {
        q->best2 = d2;
        q->best_f = f;
        float r = (float)(sqrt(d2) * (1.0 + 1e-6) + q->margin);
        if (r < args->query->radius) {
            args->query->radius = r;
            return true;
        }
    }
    return false;
}

static void target_free(Target *t)
{
    if (t->scene)
        rtcReleaseScene(t->scene);
    t->scene = NULL;
}

static int target_build(Target *t, RTCDevice dev, const WssMesh *m, char *err, size_t errlen)
{
    memset(t, 0, sizeof *t);
    t->m = m;
    t->dev = dev;
    double maxabs = 0.0;
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++)
        maxabs = fmax(maxabs, fabs(m->pos[i]));
    /* float keeps 24 bits: each coordinate is off by at most 2^-24 of the
     * largest magnitude, and the query point too; 1e-6 covers both with room. */
    t->maxabs = maxabs;
    t->margin = 1e-6 * maxabs + DBL_MIN;

    t->scene = rtcNewScene(dev);
    if (!t->scene)
        goto fail;
    rtcSetSceneBuildQuality(t->scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g)
        goto fail;
    float *v = (float *)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                3 * sizeof(float), (size_t)m->nv);
    unsigned *ix = (unsigned *)rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), (size_t)m->nf);
    if (!v || !ix) {
        rtcReleaseGeometry(g);
        goto fail;
    }
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++)
        v[i] = (float)m->pos[i];
    for (int64_t i = 0; i < 3 * (int64_t)m->nf; i++)
        ix[i] = (unsigned)m->tri[i];
    rtcCommitGeometry(g);
    rtcAttachGeometry(t->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(t->scene);
    if (rtcGetDeviceError(dev) != RTC_ERROR_NONE)
        goto fail;
    return 0;
fail:
    set_err(err, errlen, "Embree could not build the search structure (%d faces)", m->nf);
    target_free(t);
    return WSS_ERR_NOMEM;
}

static double closest_dist2(const Target *t, const double p[3], int32_t *hint)
{
    Query q = {t->m, p, INFINITY, -1, t->margin};
    struct RTCPointQuery pq;
    pq.x = (float)p[0];
    pq.y = (float)p[1];
    pq.z = (float)p[2];
    pq.time = 0.0f;
    pq.radius = INFINITY;
    /* Consecutive samples lie on the same triangle, so the last answer is a
     * near-optimal start radius and the traversal visits few nodes. */
    if (*hint >= 0) {
        q.best2 = face_dist2(t->m, *hint, p);
        q.best_f = *hint;
        pq.radius = (float)(sqrt(q.best2) * (1.0 + 1e-6) + t->margin);
    }
    struct RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    rtcPointQuery(t->scene, &pq, &ctx, point_query_cb, &q);
    *hint = q.best_f;
    return q.best2;
}

typedef struct OneWay {
    double sum2, sum, max;
    int64_t n;
} OneWay;

/* Samples `n` area-uniform points on src and measures each against dst. The
 * count per triangle is its share of the total area with the rounding carried
 * over (stratified: every triangle gets within one sample of its share, and
 * the total is exactly n); inside a triangle the points are uniform by the
 * square-root mapping of two uniform numbers. Vertices are measured too, for
 * the maximum only: a one-sided Hausdorff distance between meshes is often
 * reached at a vertex, which random samples would only approach. */
static void one_way(const WssMesh *src, const Target *dst, int64_t n, uint64_t seed, OneWay *r)
{
    memset(r, 0, sizeof *r);
    double total = 0.0;
    for (int32_t f = 0; f < src->nf; f++)
        total += tri_area(src, f);
    /* A distance below 2^-46 of the coordinates' magnitude is within the
     * rounding of the closest-point computation (a few ulps, times a margin of
     * about 100): it counts as 0, so that a surface against itself measures
     * exactly 0 instead of rounding noise. */
    double maxabs = dst->maxabs;
    for (int64_t i = 0; i < 3 * (int64_t)src->nv; i++)
        maxabs = fmax(maxabs, fabs(src->pos[i]));
    const double zero = ldexp(maxabs, -46);
    uint64_t rng = seed;
    int32_t hint = -1;
    double acc = 0.0;
    int64_t done = 0;
    for (int32_t f = 0; f < src->nf && done < n; f++) {
        acc += (double)n * tri_area(src, f) / total;
        int64_t upto = f == src->nf - 1 ? n : (int64_t)floor(acc + 0.5);
        if (upto > n)
            upto = n;
        const int32_t *t = src->tri + 3 * (int64_t)f;
        const double *a = src->pos + 3 * t[0], *b = src->pos + 3 * t[1];
        const double *c = src->pos + 3 * t[2];
        for (; done < upto; done++) {
            double s = sqrt(unit_random(&rng)), u = unit_random(&rng);
            double wa = 1.0 - s, wb = s * (1.0 - u), wc = s * u;
            double p[3];
            for (int k = 0; k < 3; k++)
                p[k] = wa * a[k] + wb * b[k] + wc * c[k];
            double d = sqrt(closest_dist2(dst, p, &hint));
            d = d <= zero ? 0.0 : d;
            r->sum2 += d * d;
            r->sum += d;
            r->max = fmax(r->max, d);
        }
    }
    r->n = done;
    hint = -1;
    for (int32_t v = 0; v < src->nv; v++) {
        double d = sqrt(closest_dist2(dst, src->pos + 3 * (int64_t)v, &hint));
        r->max = fmax(r->max, d <= zero ? 0.0 : d);
    }
}

/* The sampling seed comes from the sampled mesh itself, not from its role (A or
 * B): swapping the arguments then swaps the one-sided figures exactly, and a
 * mesh measured against itself samples the same points both ways. */
static uint64_t mesh_seed(const WssMesh *m)
{
    uint64_t h = 0x5753534d45545249ull ^ (uint64_t)m->nv ^ ((uint64_t)m->nf << 32);
    for (int64_t i = 0; i < 3 * (int64_t)m->nv; i++) {
        uint64_t bits;
        memcpy(&bits, &m->pos[i], sizeof bits);
        h ^= bits;
        h = splitmix64(&h);
    }
    for (int64_t i = 0; i < 3 * (int64_t)m->nf; i++) {
        h ^= (uint32_t)m->tri[i];
        h = splitmix64(&h);
    }
    return h;
}

int wss_distance(const WssMesh *a, const WssMesh *b, int64_t samples_per_mesh,
                 WssDistance *d, char *err, size_t errlen)
{
    if (!d || samples_per_mesh < 0) {
        set_err(err, errlen, "wss_distance: bad argument");
        return WSS_ERR_INVAL;
    }
    memset(d, 0, sizeof *d);
    int ret = check_mesh(a, "A", err, errlen);
    if (ret == 0)
        ret = check_mesh(b, "B", err, errlen);
    if (ret)
        return ret;
    double area_a = 0.0, area_b = 0.0;
    for (int32_t f = 0; f < a->nf; f++)
        area_a += tri_area(a, f);
    for (int32_t f = 0; f < b->nf; f++)
        area_b += tri_area(b, f);
    if (!(area_a > 0.0) || !(area_b > 0.0)) {
        set_err(err, errlen, "mesh %s has zero total area", area_a > 0.0 ? "B" : "A");
        return WSS_ERR_DEGENERATE;
    }
    int64_t n = samples_per_mesh;
    if (n == 0) {
        int64_t nf = a->nf > b->nf ? a->nf : b->nf;
        n = 10 * nf > 1000000 ? 10 * nf : 1000000;
    }

    /* One worker thread: the build is small next to the queries, and results
     * do not depend on the machine's core count. */
    RTCDevice dev = rtcNewDevice("threads=1");
    if (!dev) {
        set_err(err, errlen, "Embree device could not be created");
        return WSS_ERR_NOMEM;
    }
    Target ta, tb;
    ret = target_build(&ta, dev, a, err, errlen);
    if (ret == 0) {
        ret = target_build(&tb, dev, b, err, errlen);
        if (ret)
            target_free(&ta);
    }
    if (ret) {
        rtcReleaseDevice(dev);
        return ret;
    }
    OneWay ab, ba;
    one_way(a, &tb, n, mesh_seed(a), &ab);
    one_way(b, &ta, n, mesh_seed(b), &ba);
    target_free(&ta);
    target_free(&tb);
    rtcReleaseDevice(dev);

    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int32_t v = 0; v < a->nv; v++) {
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], a->pos[3 * (int64_t)v + k]);
            hi[k] = fmax(hi[k], a->pos[3 * (int64_t)v + k]);
        }
    }
    double e[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    d->samples_a = ab.n;
    d->samples_b = ba.n;
    d->rms_ab = sqrt(ab.sum2 / (double)ab.n);
    d->rms_ba = sqrt(ba.sum2 / (double)ba.n);
    d->rms = fmax(d->rms_ab, d->rms_ba);
    d->hausdorff = fmax(ab.max, ba.max);
    d->mean = 0.5 * (ab.sum / (double)ab.n + ba.sum / (double)ba.n);
    d->diag = sqrt(dot3(e, e));
    d->psnr = d->rms > 0.0 ? 20.0 * log10(d->diag / d->rms) : INFINITY;
    return 0;
}

#else /* !WSS_HAVE_EMBREE */

int wss_distance(const WssMesh *a, const WssMesh *b, int64_t samples_per_mesh,
                 WssDistance *d, char *err, size_t errlen)
{
    (void)a;
    (void)b;
    (void)samples_per_mesh;
    if (d)
        memset(d, 0, sizeof *d);
    set_err(err, errlen, "this build has no Embree: the distance metric is unavailable");
    return WSS_ERR_UNSUPPORTED;
}

#endif
