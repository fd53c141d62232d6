/* Criteria on the base mesh (Tack et al. 2004, section 5.2.1): the static
 * curvature criterion (split the common edge of two faces whose unit normals'
 * dot product is below a threshold) and the dynamic silhouette criterion
 * (split the common edge of a front- and a back-facing face, after Benichou
 * and Elber 1999), with back-facing base triangles dropped by a normal-cone
 * test (Shirman and Abi-Ezzi 1993), and the operating points they reach.
 *
 * eps_t mapping. The paper has eps_t = 0 give the base mesh and eps_t = 1
 * uniform subdivision, but a plain "dot < eps_t" test gives neither end
 * exactly (edges with a dot product below 0 split at eps_t = 0, flat edges
 * never split at 1). Here eps_t is the share of base edges split, taken in
 * order of increasing dot product: the same criterion, whose threshold is the
 * dot product at rank eps_t * edges of the sorted distribution
 * (wss_adapt_dot_threshold), with both end points exact and the triangle count
 * growing smoothly with eps_t whatever the mesh's distribution of angles.
 *
 * The detail criterion (wss_adapt_set_criterion) keeps that mapping and only
 * ranks the edges otherwise: by what splitting them buys, the distance of the
 * odd vertices of levels 1..L inside the edge's two faces from the midpoint
 * of their parent edge at the level above (the flat triangle drawn when that
 * vertex is not). That distance is the Loop prediction's displacement plus
 * the decoded wavelet detail (section 3 of the paper): the geometric error an
 * unsplit patch shows, whether it comes from curvature or from details. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "adapt_internal.h"
#include "sr_internal.h"
#include "wss_adapt.h"

/* Extra half-angle of every normal cone. The cones bound the faces of each
 * level of the patch; a drawn mixed-level triangle joins points of finer
 * levels, whose normal can lean a little outside them. bench_adapt counts
 * the front-facing triangles this ever drops (none on the meshes measured). */
#define CONE_MARGIN 0.10

#define HALF_PI 1.57079632679489661923

struct WssAdapt {
    const WssSemiRegular *sr;
    WssLattice lat;
    int level;
    double *normal;     /* 3 * nbf unit base face normals (lattice coordinates) */
    double *centroid;   /* 3 * nbf base face centroids */
    double *dot;        /* nbe normal dot products (1 on boundary edges) */
    int32_t *order;     /* nbe edges in the order they split: order_dot or order_detail */
    int32_t *order_dot; /* nbe edges by increasing dot, ties by index */
    int32_t *order_detail; /* nbe edges by decreasing detail score, ties by index */
    double *face_detail;/* nbf summed odd-vertex displacements per base triangle */
    double *cone;       /* 11 * nbf: axis xyz, sin and cos of (half-angle + margin),
                           bounding sphere centre xyz and radius, sin and cos of
                           (half-angle + margin + WSS_ADAPT_LAG_ANGLE) */
    double *cone_angle; /* nbf half-angles with the margin */
    /* wss_adapt_build's state: templates per level (built on first use),
     * float world positions per level, and buffers that only grow. */
    WssAdaptTemplates tmpl[WSS_MAX_LEVELS + 1];
    float *fpos[WSS_MAX_LEVELS + 1];
    float *fnrm[WSS_MAX_LEVELS + 1]; /* unit area-weighted vertex normals of each uniform level */
    uint8_t *codes, *prev;  /* this build's and the last build's codes */
    int prev_level;         /* level of the last build, -1 before the first */
    double prev_eps;
    int prev_vd;
    double build_eye[3];   /* lattice coordinates of the eye of the last view-dependent build */
    int build_nplanes;     /* frustum planes of that build (world coordinates) */
    double build_plane[6][4];
    double obj_centre[3], obj_radius; /* a sphere around every patch (lattice coordinates) */
    WssAdaptDrawn last;
    int8_t *vlevel;     /* nv[level], kept at -1 between builds */
    int32_t *map;       /* nv[level], kept at -1 between builds */
    int32_t *tri, *ids;
    float *pos, *nrm;
    int64_t tri_cap, vert_cap;
};

static int codes_with_margin(const WssAdapt *a, const WssAdaptParams *p, double extra,
                             uint8_t *codes);

static void sub3(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}
static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double unit_normal(const double *p0, const double *p1, const double *p2, double *n)
{
    double a[3], b[3];
    sub3(p1, p0, a), sub3(p2, p0, b);
    n[0] = a[1] * b[2] - a[2] * b[1];
    n[1] = a[2] * b[0] - a[0] * b[2];
    n[2] = a[0] * b[1] - a[1] * b[0];
    const double l = sqrt(dot3(n, n));
    if (l > 0)
        n[0] /= l, n[1] /= l, n[2] /= l;
    return l;
}
static void load(const int32_t *q, double *p)
{
    p[0] = q[0], p[1] = q[1], p[2] = q[2];
}

typedef struct EdgeKey {
    double dot;
    int32_t e;
} EdgeKey;
static int cmp_edge(const void *pa, const void *pb)
{
    const EdgeKey *a = pa, *b = pb;
    if (a->dot != b->dot)
        return a->dot < b->dot ? -1 : 1;
    return (a->e > b->e) - (a->e < b->e);
}

/* Visits the lattice triangles of base triangle t at level j with their
 * corner positions (lattice coordinates as doubles). */
typedef void (*TriFn)(void *ctx, const double *p0, const double *p1, const double *p2);
static void for_each_patch_triangle(const WssSemiRegular *sr, int j, int32_t t, TriFn fn, void *ctx)
{
    const int64_t n = (int64_t)1 << j;
    const int32_t *q = sr->pos[j];
    for (int64_t v = 0; v < n; v++) {
        for (int64_t u = 0; u < n - v; u++) {
            double a[3], b[3], c[3], d[3];
            load(q + 3 * (size_t)wss_sr_id(sr, j, t, u, v), a);
            load(q + 3 * (size_t)wss_sr_id(sr, j, t, u + 1, v), b);
            load(q + 3 * (size_t)wss_sr_id(sr, j, t, u, v + 1), c);
            fn(ctx, a, b, c);
            if (u + 1 < n - v) {
                load(q + 3 * (size_t)wss_sr_id(sr, j, t, u + 1, v + 1), d);
                fn(ctx, b, d, c);
            }
        }
    }
}

typedef struct ConeAcc {
    double sum[3], axis[3], mincos;
    double lo[3], hi[3], centre[3], r2;
    int pass;
} ConeAcc;

static void cone_visit(void *ctx, const double *p0, const double *p1, const double *p2)
{
    ConeAcc *c = ctx;
    double n[3];
    const double area = unit_normal(p0, p1, p2, n);
    const double *p[3] = {p0, p1, p2};
    if (c->pass == 0) {
        for (int k = 0; k < 3; k++)
            c->sum[k] += n[k];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                c->lo[k] = p[i][k] < c->lo[k] ? p[i][k] : c->lo[k];
                c->hi[k] = p[i][k] > c->hi[k] ? p[i][k] : c->hi[k];
            }
        return;
    }
    if (area > 0) {
        const double cs = dot3(n, c->axis);
        c->mincos = cs < c->mincos ? cs : c->mincos;
    }
    for (int i = 0; i < 3; i++) {
        double d[3];
        sub3(p[i], c->centre, d);
        const double r2 = dot3(d, d);
        c->r2 = r2 > c->r2 ? r2 : c->r2;
    }
}

static void build_cone(const WssAdapt *a, int32_t t, double *out, double *angle)
{
    const WssSemiRegular *sr = a->sr;
    ConeAcc c;
    memset(&c, 0, sizeof c);
    for (int k = 0; k < 3; k++)
        c.lo[k] = INFINITY, c.hi[k] = -INFINITY;
    for (c.pass = 0; c.pass < 2; c.pass++) {
        if (c.pass == 1) {
            const double l = sqrt(dot3(c.sum, c.sum));
            for (int k = 0; k < 3; k++) {
                c.axis[k] = l > 0 ? c.sum[k] / l : a->normal[3 * t + k];
                c.centre[k] = 0.5 * (c.lo[k] + c.hi[k]);
            }
            c.mincos = 1;
        }
        for (int j = 0; j <= a->level; j++)
            if (sr->pos[j])
                for_each_patch_triangle(sr, j, t, cone_visit, &c);
    }
    double half = acos(c.mincos < -1 ? -1 : c.mincos > 1 ? 1 : c.mincos) + CONE_MARGIN;
    *angle = half;
    out[0] = c.axis[0], out[1] = c.axis[1], out[2] = c.axis[2];
    out[3] = sin(half), out[4] = cos(half);
    out[5] = c.centre[0], out[6] = c.centre[1], out[7] = c.centre[2];
    out[8] = sqrt(c.r2);
    out[9] = sin(half + WSS_ADAPT_LAG_ANGLE), out[10] = cos(half + WSS_ADAPT_LAG_ANGLE);
}

double wss_adapt_born_distance(const WssSemiRegular *sr, int j, int32_t t, double sum)
{
    const int64_t n = (int64_t)1 << j;
    const int32_t *q = sr->pos[j], *qp = sr->pos[j - 1];
    for (int64_t v = 0; v <= n; v++)
        for (int64_t u = 0; u + v <= n; u++) {
            if (!(u & 1) && !(v & 1))
                continue;
            int64_t du = (u & 1) ? 1 : 0, dv = (v & 1) ? 1 : 0;
            if (du && dv)
                dv = -1; /* the diagonal: (u + 1, v - 1) to (u - 1, v + 1) */
            const int32_t a = wss_sr_id(sr, j, t, u + du, v + dv);
            const int32_t b = wss_sr_id(sr, j, t, u - du, v - dv);
            const int32_t m = wss_sr_id(sr, j, t, u, v);
            double d2 = 0;
            for (int k = 0; k < 3; k++) {
                const double d = q[3 * (size_t)m + k] -
                    0.5 * ((double)qp[3 * (size_t)a + k] + qp[3 * (size_t)b + k]);
                d2 += d * d;
            }
            sum += sqrt(d2);
        }
    return sum;
}

/* Summed distance of the odd vertices of base triangle t at levels 1..level
 * (those sr holds) from the midpoints of their parent edges at the level
 * above (one running sum over the levels). */
static double face_detail(const WssSemiRegular *sr, int level, int32_t t)
{
    double sum = 0;
    for (int j = 1; j <= level; j++)
        if (sr->pos[j] && sr->pos[j - 1])
            sum = wss_adapt_born_distance(sr, j, t, sum);
    return sum;
}

/* The unit vertex normals of uniform level j (area-weighted sums of its face
 * normals, as the design notes' renderer computes them), so that a rebuilt
 * mixed-level mesh reads its normals instead of summing them again: each
 * drawn vertex takes the normal of the level it is drawn at. */
static int level_normals(const WssSemiRegular *sr, int j, const float *fp, float **out)
{
    const int64_t nf = sr->nf[j];
    int32_t *tri = malloc(3 * (size_t)nf * sizeof *tri);
    double *acc = calloc(3 * (size_t)sr->nv[j], sizeof *acc);
    float *n = malloc(3 * (size_t)sr->nv[j] * sizeof *n);
    if (!tri || !acc || !n) {
        free(tri), free(acc), free(n);
        return WSS_ERR_NOMEM;
    }
    wss_sr_triangles(sr, j, tri);
    for (int64_t f = 0; f < nf; f++) {
        const int32_t *t = tri + 3 * f;
        double p[3][3], c[3];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                p[i][k] = fp[3 * (size_t)t[i] + k];
        double e1[3], e2[3];
        sub3(p[1], p[0], e1), sub3(p[2], p[0], e2);
        c[0] = e1[1] * e2[2] - e1[2] * e2[1];
        c[1] = e1[2] * e2[0] - e1[0] * e2[2];
        c[2] = e1[0] * e2[1] - e1[1] * e2[0];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                acc[3 * (size_t)t[i] + k] += c[k];
    }
    for (int32_t v = 0; v < sr->nv[j]; v++) {
        const double *q = acc + 3 * (size_t)v;
        const double l = sqrt(dot3(q, q));
        for (int k = 0; k < 3; k++)
            n[3 * (size_t)v + k] = l > 0 ? (float)(q[k] / l) : (k == 2 ? 1.0f : 0.0f);
    }
    free(tri), free(acc);
    *out = n;
    return 0;
}

int wss_adapt_set_criterion(WssAdapt *a, WssAdaptCriterion c)
{
    if (!a || (c != WSS_ADAPT_CURVATURE && c != WSS_ADAPT_DETAIL))
        return WSS_ERR_INVAL;
    a->order = c == WSS_ADAPT_DETAIL ? a->order_detail : a->order_dot;
    a->prev_level = -1; /* the next build selects anew */
    return 0;
}

void wss_adapt_close(WssAdapt *a)
{
    if (!a)
        return;
    free(a->normal), free(a->centroid), free(a->dot), free(a->order_dot), free(a->cone);
    free(a->order_detail), free(a->face_detail);
    free(a->cone_angle);
    for (int j = 0; j <= WSS_MAX_LEVELS; j++) {
        wss_adapt_templates_free(&a->tmpl[j]);
        free(a->fpos[j]), free(a->fnrm[j]);
    }
    free(a->codes), free(a->prev), free(a->vlevel), free(a->map), free(a->tri), free(a->ids), free(a->pos);
    free(a->nrm);
    free(a);
}

int wss_adapt_open(const WssSemiRegular *sr, const WssLattice *lat, int level, WssAdapt **out)
{
    if (!sr || !lat || !out || level < 0 || level > sr->levels || !sr->pos[0])
        return WSS_ERR_INVAL;
    *out = NULL;
    WssAdapt *a = calloc(1, sizeof *a);
    if (!a)
        return WSS_ERR_NOMEM;
    a->sr = sr, a->lat = *lat, a->level = level;
    a->normal = malloc(3 * (size_t)sr->nbf * sizeof(double));
    a->centroid = malloc(3 * (size_t)sr->nbf * sizeof(double));
    a->dot = malloc((size_t)sr->nbe * sizeof(double));
    a->order_dot = malloc((size_t)sr->nbe * sizeof(int32_t));
    a->order_detail = malloc((size_t)sr->nbe * sizeof(int32_t));
    a->face_detail = calloc((size_t)sr->nbf, sizeof(double));
    a->order = a->order_dot;
    a->cone = malloc(11 * (size_t)sr->nbf * sizeof(double));
    a->cone_angle = malloc((size_t)sr->nbf * sizeof(double));
    if (!a->normal || !a->centroid || !a->dot || !a->order_dot || !a->order_detail ||
        !a->face_detail || !a->cone || !a->cone_angle) {
        wss_adapt_close(a);
        return WSS_ERR_NOMEM;
    }
    for (int32_t t = 0; t < sr->nbf; t++) {
        double p[3][3];
        for (int i = 0; i < 3; i++)
            load(sr->pos[0] + 3 * (size_t)sr->base_tri[3 * t + i], p[i]);
        unit_normal(p[0], p[1], p[2], a->normal + 3 * t);
        for (int k = 0; k < 3; k++)
            a->centroid[3 * t + k] = (p[0][k] + p[1][k] + p[2][k]) / 3;
    }
    EdgeKey *keys = malloc((size_t)sr->nbe * sizeof *keys);
    if (!keys) {
        wss_adapt_close(a);
        return WSS_ERR_NOMEM;
    }
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
        a->dot[e] = (f0 < 0 || f1 < 0) ? 1.0 : dot3(a->normal + 3 * f0, a->normal + 3 * f1);
        keys[e].dot = a->dot[e], keys[e].e = e;
    }
    qsort(keys, (size_t)sr->nbe, sizeof *keys, cmp_edge);
    for (int32_t e = 0; e < sr->nbe; e++)
        a->order_dot[e] = keys[e].e;
    for (int32_t t = 0; t < sr->nbf; t++)
        a->face_detail[t] = face_detail(sr, level, t);
    /* Highest score first: the key is the negated score, so the same sort
     * (increasing key, ties by index) applies. */
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
        keys[e].dot = -((f0 >= 0 ? a->face_detail[f0] : 0) + (f1 >= 0 ? a->face_detail[f1] : 0));
        keys[e].e = e;
    }
    qsort(keys, (size_t)sr->nbe, sizeof *keys, cmp_edge);
    for (int32_t e = 0; e < sr->nbe; e++)
        a->order_detail[e] = keys[e].e;
    free(keys);
    for (int32_t t = 0; t < sr->nbf; t++)
        build_cone(a, t, a->cone + 11 * t, a->cone_angle + t);
    {
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int32_t t = 0; t < sr->nbf; t++)
            for (int k = 0; k < 3; k++) {
                const double *c = a->cone + 11 * t;
                lo[k] = fmin(lo[k], c[5 + k] - c[8]), hi[k] = fmax(hi[k], c[5 + k] + c[8]);
            }
        for (int k = 0; k < 3; k++)
            a->obj_centre[k] = 0.5 * (lo[k] + hi[k]);
        for (int32_t t = 0; t < sr->nbf; t++) {
            const double *c = a->cone + 11 * t;
            double d[3];
            sub3(c + 5, a->obj_centre, d);
            a->obj_radius = fmax(a->obj_radius, sqrt(dot3(d, d)) + c[8]);
        }
    }
    a->codes = malloc((size_t)sr->nbf);
    a->prev = malloc((size_t)sr->nbf);
    a->prev_level = -1;
    a->vlevel = malloc((size_t)sr->nv[level]);
    a->map = malloc((size_t)sr->nv[level] * sizeof *a->map);
    if (!a->codes || !a->prev || !a->vlevel || !a->map) {
        wss_adapt_close(a);
        return WSS_ERR_NOMEM;
    }
    memset(a->vlevel, -1, (size_t)sr->nv[level]);
    memset(a->map, -1, (size_t)sr->nv[level] * sizeof *a->map);
    for (int j = 0; j <= level; j++) {
        if (!sr->pos[j])
            continue;
        a->fpos[j] = malloc(3 * (size_t)sr->nv[j] * sizeof(float));
        if (!a->fpos[j]) {
            wss_adapt_close(a);
            return WSS_ERR_NOMEM;
        }
        for (int32_t v = 0; v < sr->nv[j]; v++) {
            double w[3];
            wss_lattice_point(lat, sr->pos[j] + 3 * (size_t)v, w);
            for (int k = 0; k < 3; k++)
                a->fpos[j][3 * (size_t)v + k] = (float)w[k];
        }
        if (level_normals(sr, j, a->fpos[j], &a->fnrm[j]) != 0) {
            wss_adapt_close(a);
            return WSS_ERR_NOMEM;
        }
    }
    *out = a;
    return 0;
}

int wss_adapt_prepare(WssAdapt *a)
{
    if (!a)
        return WSS_ERR_INVAL;
    for (int j = 0; j <= a->level; j++) {
        int rc = 0;
        if (!a->tmpl[j].index && (rc = wss_adapt_templates_build(a->sr, j, &a->tmpl[j])) != 0)
            return rc;
    }
    return 0;
}

int wss_adapt_build(WssAdapt *a, const WssAdaptParams *p, WssAdaptDrawn *out)
{
    if (!a || !p || !out || p->level < 0 || p->level > a->level)
        return WSS_ERR_INVAL;
    const WssSemiRegular *sr = a->sr;
    const int L = p->level;
    for (int j = 0; j <= L; j++)
        if (!a->fpos[j])
            return WSS_ERR_INVAL;
    int rc = 0;
    if (!a->tmpl[L].index && (rc = wss_adapt_templates_build(sr, L, &a->tmpl[L])) != 0)
        return rc;
    double eye[3];
    const double lscale = (double)(1 << WSS_GUARD_BITS) / a->lat.step;
    for (int k = 0; k < 3; k++)
        eye[k] = (p->eye[k] - a->lat.origin[k]) * lscale;
    const int same_frustum = p->nplanes == a->build_nplanes &&
        (p->nplanes <= 0 ||
         !memcmp(p->plane, a->build_plane, (size_t)p->nplanes * sizeof p->plane[0]));
    if (p->view_dependent && a->prev_vd && a->prev_level == L && a->prev_eps == p->eps_t &&
        same_frustum) {
        /* Seen from any point X of the object, the eye has turned by at most
         * asin(moved / (|build eye - centre| - radius)) since the last
         * rebuild, whose drops hold while that stays below
         * WSS_ADAPT_LAG_ANGLE: below half of it the last mesh stands without
         * running the criteria (their per-frame cost, section 5.2.4). */
        double d[3];
        sub3(eye, a->build_eye, d);
        const double moved = sqrt(dot3(d, d));
        sub3(a->build_eye, a->obj_centre, d);
        const double gap = sqrt(dot3(d, d)) - a->obj_radius;
        if (gap > 0 && moved <= sin(0.5 * WSS_ADAPT_LAG_ANGLE) * gap) {
            memcpy(a->codes, a->prev, (size_t)sr->nbf);
            *out = a->last;
            out->changed = 0;
            return 0;
        }
    }
    if (!p->view_dependent && !a->prev_vd && a->prev_level == L && a->prev_eps == p->eps_t) {
        /* Static codes depend only on eps_t and the criterion (whose change
         * resets prev_level): the same parameters give the same mesh, known
         * without running the criteria again (section 5.2.4). */
        memcpy(a->codes, a->prev, (size_t)sr->nbf);
        *out = a->last;
        out->changed = 0;
        return 0;
    }
    /* The plain cone test first: what must be true of the mesh drawn now. */
    if ((rc = codes_with_margin(a, p, 0, a->codes)) != 0)
        return rc;
    /* Section 5.2.4: the mesh is adapted only when its parameters change;
     * with the same codes at the same level the last mesh stands. */
    int keep = a->prev_level == L && memcmp(a->codes, a->prev, (size_t)sr->nbf) == 0;
    if (!keep && p->view_dependent && a->prev_vd && a->prev_level == L &&
        a->prev_eps == p->eps_t) {
        /* A moving eye changes some silhouette edge almost every frame. The
         * last mesh stays drawable while nothing it dropped has turned
         * towards the eye (else a hole would show) and it lacks at most
         * WSS_ADAPT_LAG of the silhouette splits the eye now asks for. */
        int64_t split_now = 0, missing = 0;
        keep = 1;
        for (int32_t t = 0; t < sr->nbf && keep; t++) {
            const unsigned now = a->codes[t], was = a->prev[t];
            if ((was & WSS_ADAPT_DROP) && !(now & WSS_ADAPT_DROP))
                keep = 0;
            for (int k = 0; k < 3; k++) {
                split_now += (now & WSS_ADAPT_SPLIT(k)) != 0;
                missing += (now & WSS_ADAPT_SPLIT(k)) && !(was & WSS_ADAPT_SPLIT(k));
            }
        }
        keep = keep && missing <= WSS_ADAPT_LAG * (double)split_now;
    }
    if (keep) {
        memcpy(a->codes, a->prev, (size_t)sr->nbf);
        *out = a->last;
        out->changed = 0;
        return 0;
    }
    /* A rebuilt view-dependent mesh drops only what faces away by a further
     * WSS_ADAPT_LAG_ANGLE (wss_adapt_codes), so that it stays valid while the
     * eye turns. */
    if (p->view_dependent && (rc = wss_adapt_codes(a, p, a->codes)) != 0)
        return rc;
    a->prev_level = -1; /* until this build completes */
    const WssAdaptTemplates *tp = &a->tmpl[L];
    int64_t nf = 0;
    for (int32_t t = 0; t < sr->nbf; t++)
        if (!(a->codes[t] & WSS_ADAPT_DROP))
            nf += tp->first[(a->codes[t] & 0x3f) + 1] - tp->first[a->codes[t] & 0x3f];
    if (nf > INT32_MAX)
        return WSS_ERR_LIMIT;
    if (nf > a->tri_cap) {
        int32_t *t = realloc(a->tri, 3 * (size_t)nf * sizeof *t);
        if (!t)
            return WSS_ERR_NOMEM;
        a->tri = t, a->tri_cap = nf;
    }
    /* Every drawn vertex is a corner: at most 3 nf of them, and never more
     * than the level's vertices. */
    const int64_t vmax = 3 * nf < sr->nv[L] ? 3 * nf : sr->nv[L];
    if (vmax > a->vert_cap) {
        int32_t *ids = realloc(a->ids, (size_t)vmax * sizeof *ids);
        if (ids)
            a->ids = ids;
        float *pos = realloc(a->pos, 3 * (size_t)vmax * sizeof *pos);
        if (pos)
            a->pos = pos;
        float *nrm = realloc(a->nrm, 3 * (size_t)vmax * sizeof *nrm);
        if (nrm)
            a->nrm = nrm;
        if (!ids || !pos || !nrm)
            return WSS_ERR_NOMEM;
        a->vert_cap = vmax;
    }
    /* The templates copied through each base triangle's ids (as
     * wss_adapt_select_fast), each triangle's level onto its corners;
     * a->vlevel is all -1 here (reset after each build). */
    const int64_t G = sr->topo->grid_size;
    int32_t *o = a->tri;
    for (int32_t t = 0; t < sr->nbf; t++) {
        if (a->codes[t] & WSS_ADAPT_DROP)
            continue;
        const unsigned c = a->codes[t] & 0x3f;
        const int32_t *g = sr->topo->grid + t * G, *src = tp->index + 3 * tp->first[c];
        for (int64_t i = tp->first[c]; i < tp->first[c + 1]; i++, src += 3, o += 3) {
            const int8_t j = tp->tri_level[i];
            for (int k = 0; k < 3; k++) {
                const int32_t id = g[src[k]];
                o[k] = id;
                a->vlevel[id] = a->vlevel[id] < j ? j : a->vlevel[id];
            }
        }
    }
    int32_t nv = 0;
    for (int64_t i = 0; i < 3 * nf; i++) {
        const int32_t id = a->tri[i];
        if (a->map[id] < 0) {
            const float *src = a->fpos[a->vlevel[id]] + 3 * (size_t)id;
            float *dst = a->pos + 3 * (size_t)nv;
            dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
            const float *sn = a->fnrm[a->vlevel[id]] + 3 * (size_t)id;
            float *dn = a->nrm + 3 * (size_t)nv;
            dn[0] = sn[0], dn[1] = sn[1], dn[2] = sn[2];
            a->ids[nv] = id;
            a->map[id] = nv++;
        }
        a->tri[i] = a->map[id];
    }
    for (int32_t v = 0; v < nv; v++) {
        a->map[a->ids[v]] = -1;
        a->vlevel[a->ids[v]] = -1;
    }
    out->nv = nv, out->nf = (int32_t)nf;
    out->pos = a->pos, out->normal = a->nrm, out->tri = a->tri, out->ids = a->ids;
    out->changed = 1;
    out->codes = a->prev;
    a->last = *out;
    memcpy(a->prev, a->codes, (size_t)sr->nbf);
    a->prev_level = L, a->prev_eps = p->eps_t, a->prev_vd = p->view_dependent;
    memcpy(a->build_eye, eye, sizeof eye);
    a->build_nplanes = p->view_dependent && p->nplanes > 0 ? p->nplanes : 0;
    if (a->build_nplanes)
        memcpy(a->build_plane, p->plane, (size_t)a->build_nplanes * sizeof p->plane[0]);
    return 0;
}

static int32_t split_count(const WssAdapt *a, double eps_t)
{
    const double e = eps_t < 0 ? 0 : eps_t > 1 ? 1 : eps_t;
    return (int32_t)floor(e * a->sr->nbe + 0.5);
}

double wss_adapt_dot_threshold(const WssAdapt *a, double eps_t)
{
    if (!a)
        return NAN;
    const int32_t n = split_count(a, eps_t);
    if (n <= 0)
        return -INFINITY;
    if (n >= a->sr->nbe)
        return INFINITY;
    return a->dot[a->order_dot[n]];
}

/* The patch of base triangle t lies wholly back-facing for an eye at `eye`
 * (lattice coordinates) when every direction from the eye into its bounding
 * sphere makes an acute angle with every normal of its cone: the angle
 * between the axis and the direction to the centre, plus the cone's
 * half-angle, plus the sphere's angular radius, stays below 90 degrees. */
static int patch_back_facing(const WssAdapt *a, int32_t t, const double *eye, double extra)
{
    const double *c = a->cone + 11 * t;
    double d[3];
    sub3(c + 5, eye, d);
    const double l2 = dot3(d, d), r = c[8];
    if (l2 <= r * r)
        return 0;
    const double l = sqrt(l2);
    /* angle(axis, d) < 90 degrees - S with S = (half-angle + extra) + asin(r / l),
     * i.e. cos(angle) > sin(S) while S < 90 degrees, the sum taken through
     * sines and cosines (no inverse trigonometry per face). */
    if (a->cone_angle[t] + extra >= HALF_PI)
        return 0;
    const double sb = r / l, cb = sqrt(1 - sb * sb);
    const double sa = extra == 0 ? c[3] : c[9], ca = extra == 0 ? c[4] : c[10];
    const double cs = ca * cb - sa * sb, sn = sa * cb + ca * sb; /* of S, below 180 degrees */
    if (cs <= 0)
        return 0; /* S reaches 90 degrees: some normal may face the eye */
    return dot3(c, d) / l > sn;
}

/* The view's part of the codes for p (view dependence on): drop[nbf]
 * receives the base triangles dropped (back-facing by the cone test plus
 * extra, or outside the frustum) and vsplit[nbe] is set on the silhouette
 * edges (their two faces on either side of the eye). Independent of eps_t,
 * so the options compute it once for every eps_t. */
static int view_parts(const WssAdapt *a, const WssAdaptParams *p, double extra, uint8_t *drop,
                      uint8_t *vsplit)
{
    const WssSemiRegular *sr = a->sr;
    uint8_t *front = calloc((size_t)sr->nbf, 1);
    if (!front)
        return WSS_ERR_NOMEM;
    double eye[3];
    const double scale = (double)(1 << WSS_GUARD_BITS) / a->lat.step;
    for (int k = 0; k < 3; k++)
        eye[k] = (p->eye[k] - a->lat.origin[k]) * scale;
    /* The frustum's planes in lattice coordinates (x = x_lat / scale +
     * origin), normalised so that the plane's value is a distance. */
    double pl[6][4];
    const int np = p->nplanes < 0 ? 0 : p->nplanes > 6 ? 6 : p->nplanes;
    for (int k = 0; k < np; k++) {
        const double *q = p->plane[k];
        const double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / scale;
        const double d0 = q[0] * a->lat.origin[0] + q[1] * a->lat.origin[1] +
                          q[2] * a->lat.origin[2] + q[3];
        for (int c = 0; c < 3; c++)
            pl[k][c] = len > 0 ? q[c] / scale / len : 0;
        pl[k][3] = len > 0 ? d0 / len : 1;
    }
    for (int32_t t = 0; t < sr->nbf; t++) {
        double d[3];
        sub3(eye, a->centroid + 3 * t, d);
        front[t] = dot3(a->normal + 3 * t, d) > 0;
        drop[t] = (uint8_t)patch_back_facing(a, t, eye, extra);
        /* Outside the frustum: the patch's bounding sphere wholly on the
         * outer side of one plane (no margin: a patch coming into view
         * undrops, which makes wss_adapt_build rebuild). */
        const double *sc = a->cone + 11 * t + 5;
        for (int k = 0; k < np && !drop[t]; k++)
            drop[t] = dot3(pl[k], sc) + pl[k][3] < -sc[3];
    }
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
        vsplit[e] = f0 >= 0 && f1 >= 0 && front[f0] != front[f1];
    }
    free(front);
    return 0;
}

/* Codes for eps_t from the view's part (drop and vsplit NULL: static). split
 * is scratch of nbe bytes. */
static int codes_for_eps(const WssAdapt *a, double eps_t, const uint8_t *drop,
                         const uint8_t *vsplit, uint8_t *split, uint8_t *codes)
{
    const WssSemiRegular *sr = a->sr;
    if (vsplit)
        memcpy(split, vsplit, (size_t)sr->nbe);
    else
        memset(split, 0, (size_t)sr->nbe);
    const int32_t n = split_count(a, eps_t);
    for (int32_t i = 0; i < n; i++)
        split[a->order[i]] = 1;
    return wss_adapt_codes_from_edges(sr, split, drop, codes);
}

static int codes_with_margin(const WssAdapt *a, const WssAdaptParams *p, double extra,
                             uint8_t *codes)
{
    if (!a || !p || !codes || p->level < 0 || p->level > a->level || !(p->eps_t >= 0) ||
        !(p->eps_t <= 1))
        return WSS_ERR_INVAL;
    const WssSemiRegular *sr = a->sr;
    uint8_t *split = malloc((size_t)sr->nbe);
    uint8_t *vsplit = p->view_dependent ? malloc((size_t)sr->nbe) : NULL;
    uint8_t *drop = p->view_dependent ? malloc((size_t)sr->nbf) : NULL;
    int rc = !split || (p->view_dependent && (!drop || !vsplit)) ? WSS_ERR_NOMEM : 0;
    if (!rc && p->view_dependent)
        rc = view_parts(a, p, extra, drop, vsplit);
    if (!rc)
        rc = codes_for_eps(a, p->eps_t, drop, vsplit, split, codes);
    free(split), free(drop), free(vsplit);
    return rc;
}

int wss_adapt_codes(const WssAdapt *a, const WssAdaptParams *p, uint8_t *codes)
{
    return codes_with_margin(a, p, p && p->view_dependent ? WSS_ADAPT_LAG_ANGLE : 0, codes);
}

/* ------------------------------------------------------------ options */

static int cmp_option(const void *pa, const void *pb)
{
    const WssAdaptOption *a = pa, *b = pb;
    if (a->triangles != b->triangles)
        return a->triangles < b->triangles ? -1 : 1;
    if (a->eps_t != b->eps_t)
        return a->eps_t > b->eps_t ? -1 : 1;
    if (a->level != b->level)
        return a->level - b->level;
    return a->view_dependent - b->view_dependent;
}

int wss_adapt_options(const WssAdapt *a, const double *eye, int max_level, WssAdaptOption *opts,
                      int max_opts)
{
    WssAdaptParams v = {0};
    if (eye)
        memcpy(v.eye, eye, sizeof v.eye);
    return wss_adapt_options_view(a, eye ? &v : NULL, max_level, opts, max_opts);
}

int wss_adapt_options_view(const WssAdapt *a, const WssAdaptParams *view, int max_level,
                           WssAdaptOption *opts, int max_opts)
{
    if (!a || (!opts && max_opts > 0) || max_opts < 0 || max_level < 0 || max_level > a->level)
        return WSS_ERR_INVAL;
    /* view->view_dependent 1: the view-dependent options only */
    const int first = view && view->view_dependent ? 1 : 0, modes = view ? 2 : 1;
    const int cap = (max_level + 1) * (WSS_ADAPT_EPS_STEPS + 1) * modes;
    WssAdaptOption *all = malloc((size_t)cap * sizeof *all);
    uint8_t *codes = malloc((size_t)a->sr->nbf);
    if (!all || !codes) {
        free(all), free(codes);
        return WSS_ERR_NOMEM;
    }
    WssAdaptCountTable *ct = malloc(sizeof *ct);
    if (!ct) {
        free(all), free(codes);
        return WSS_ERR_NOMEM;
    }
    wss_adapt_count_table(ct, max_level);
    int n = 0, rc = 0;
    uint8_t *split = malloc((size_t)a->sr->nbe), *vsplit = malloc((size_t)a->sr->nbe);
    uint8_t *drop = malloc((size_t)a->sr->nbf);
    if (!split || !vsplit || !drop)
        rc = WSS_ERR_NOMEM;
    for (int vd = first; vd < modes && !rc; vd++) {
        if (vd) {
            /* as wss_adapt_codes draws it: the drops with the lag margin */
            WssAdaptParams v = *view;
            v.view_dependent = 1;
            rc = view_parts(a, &v, WSS_ADAPT_LAG_ANGLE, drop, vsplit);
        }
        /* From eps_t = 1 down, so the first of equal counts has the highest
         * eps_t; the codes do not depend on the level, only the counts do. */
        int64_t last[WSS_MAX_LEVELS + 1];
        for (int level = 0; level <= max_level; level++)
            last[level] = -1;
        for (int s = WSS_ADAPT_EPS_STEPS; s >= 0 && !rc; s--) {
            const double eps_t = (double)s / WSS_ADAPT_EPS_STEPS;
            rc = codes_for_eps(a, eps_t, vd ? drop : NULL, vd ? vsplit : NULL, split, codes);
            int64_t tris[WSS_MAX_LEVELS + 1], verts[WSS_MAX_LEVELS + 1];
            if (!rc)
                rc = wss_adapt_count_levels(a->sr, max_level, codes, ct, tris, verts);
            for (int level = 0; level <= max_level && !rc; level++) {
                WssAdaptOption o = {.level = level, .eps_t = eps_t, .view_dependent = vd,
                                    .triangles = tris[level], .vertices = verts[level]};
                if (o.triangles == last[level])
                    continue;
                last[level] = o.triangles;
                all[n++] = o;
            }
        }
    }
    free(codes);
    free(ct);
    free(split), free(vsplit), free(drop);
    if (rc) {
        free(all);
        return rc;
    }
    qsort(all, (size_t)n, sizeof *all, cmp_option);
    const int m = n < max_opts ? n : max_opts;
    if (m > 0)
        memcpy(opts, all, (size_t)m * sizeof *all);
    free(all);
    return m;
}

/* ------------------------------------------------- incremental listing */

/*
 * The view-dependent counts kept between listings (wss_adapt_lister_*). The
 * code of base triangle t at eps_t step s follows from the view's part (its
 * drop, its edges' silhouette splits, its corners' silhouette-hot state)
 * and the criterion's part (an edge splits when its rank is below the
 * step's split count, a corner is hot when its lowest-ranked edge does), so
 * a triangle's contribution to every (step, level) count is known without
 * the other triangles' codes. A new view changes the contribution only of
 * the triangles whose own drop or edges' or corners' view state changed,
 * and of their edge neighbours (whose edge ownership in the vertex count
 * follows the drops): only those are counted again.
 */
struct WssAdaptLister {
    const WssAdapt *a;
    const int32_t *order;   /* the criterion the counts were made with */
    int max_level, have;
    WssAdaptCountTable ct;
    int32_t nsplit[WSS_ADAPT_EPS_STEPS + 1]; /* split count of each step */
    int32_t *rank;          /* nbe: position of each edge in the criterion's order */
    int32_t *estep, *vstep; /* nbe, nbv: the first step splitting the edge, or one of the
                               vertex's edges (WSS_ADAPT_EPS_STEPS + 1: none) */
    int32_t *vf_first, *vf; /* faces around each vertex (CSR) */
    uint8_t *drop, *vsplit; /* the view's part of the last listing */
    uint8_t *ndrop, *nvsplit;
    int32_t *vhot;          /* nbv: silhouette edges at each vertex */
    int32_t *kept;          /* nbv: kept faces at each vertex */
    int32_t *mark;          /* nbf: stamp of the triangles counted again */
    int32_t *list, stamp;
    int32_t *dv, *vseen, *vlist; /* nbv: change of vhot, its stamp, the vertices changed */
    int64_t ndropped, kept_vertices;
    /* the counts' differences between consecutive steps (step 0: its counts) */
    int64_t tris[WSS_ADAPT_EPS_STEPS + 1][WSS_MAX_LEVELS + 1];
    int64_t verts[WSS_ADAPT_EPS_STEPS + 1][WSS_MAX_LEVELS + 1]; /* without the base vertices */
};

/* Adds (sign 1) or removes (-1) triangle t's contribution to every (step,
 * level) count under the lister's current view state; the same sums as
 * wss_adapt_count_levels over the codes of codes_for_eps. The code of t
 * changes only at the steps where one of its corners turns hot or one of its
 * edges splits (at most six), so the contribution is computed once per run
 * of steps with one code and added to the counts' differences between
 * consecutive steps (summed when the options are made). */
static void lister_contrib(WssAdaptLister *l, int32_t t, int sign)
{
    const WssAdapt *a = l->a;
    const WssSemiRegular *sr = a->sr;
    if (l->drop[t])
        return;
    const int L = l->max_level;
    int own[3];
    int first[6]; /* the step from which corner k (0-2) is hot, edge k (3-5) splits */
    for (int k = 0; k < 3; k++) {
        const int32_t v = sr->base_tri[3 * t + k], e = sr->face_edge[3 * t + k];
        first[k] = l->vhot[v] > 0 ? 0 : l->vstep[v];
        first[3 + k] = l->vsplit[e] ? 0 : l->estep[e];
        const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
        const int32_t other = f0 == t ? f1 : f0;
        own[k] = other < 0 || l->drop[other] || t < other;
    }
    for (int s = 0; s <= WSS_ADAPT_EPS_STEPS;) {
        unsigned c = 0;
        int next = WSS_ADAPT_EPS_STEPS + 1;
        for (int k = 0; k < 3; k++) {
            if (first[k] <= s)
                c |= WSS_ADAPT_HOT(k);
            else if (first[k] < next)
                next = first[k];
            if (first[3 + k] <= s)
                c |= WSS_ADAPT_SPLIT(k);
            else if (first[3 + k] < next)
                next = first[3 + k];
        }
        int64_t boundary[WSS_MAX_LEVELS + 1], mine[WSS_MAX_LEVELS + 1];
        for (int j = 0; j <= L; j++)
            boundary[j] = 3, mine[j] = 0;
        for (int k = 0; k < 3; k++) {
            const int hot_ends = (int)((c >> k) & 1u) + (int)((c >> ((k + 1) % 3)) & 1u);
            const int split = (c & WSS_ADAPT_SPLIT(k)) != 0;
            for (int j = 1; j <= L; j++) {
                const int64_t ev = wss_adapt_edge_vertices(j, split, hot_ends);
                boundary[j] += ev;
                if (own[k])
                    mine[j] += ev;
            }
        }
        /* steps s .. next - 1 have code c */
        for (int j = 0; j <= L; j++) {
            const int64_t f = l->ct.tris[c][j], nv = mine[j] + 1 + (f - boundary[j]) / 2;
            l->tris[s][j] += sign * f, l->verts[s][j] += sign * nv;
            if (next <= WSS_ADAPT_EPS_STEPS)
                l->tris[next][j] -= sign * f, l->verts[next][j] -= sign * nv;
        }
        s = next;
    }
}

void wss_adapt_lister_close(WssAdaptLister *l)
{
    if (!l)
        return;
    free(l->rank), free(l->estep), free(l->vstep), free(l->vf_first), free(l->vf);
    free(l->drop), free(l->vsplit), free(l->ndrop), free(l->nvsplit);
    free(l->vhot), free(l->kept), free(l->mark), free(l->list);
    free(l->dv), free(l->vseen), free(l->vlist);
    free(l);
}

int wss_adapt_lister_open(const WssAdapt *a, int max_level, WssAdaptLister **out)
{
    if (!a || !out || max_level < 0 || max_level > a->level)
        return WSS_ERR_INVAL;
    *out = NULL;
    const WssSemiRegular *sr = a->sr;
    WssAdaptLister *l = calloc(1, sizeof *l);
    if (!l)
        return WSS_ERR_NOMEM;
    l->a = a, l->max_level = max_level;
    wss_adapt_count_table(&l->ct, max_level);
    const size_t nv = (size_t)sr->nbv, ne = (size_t)sr->nbe, nf = (size_t)sr->nbf;
    l->rank = malloc((ne ? ne : 1) * sizeof *l->rank);
    l->estep = malloc((ne ? ne : 1) * sizeof *l->estep);
    l->vstep = malloc((nv ? nv : 1) * sizeof *l->vstep);
    l->vf_first = calloc(nv + 1, sizeof *l->vf_first);
    l->vf = malloc((nf ? 3 * nf : 1) * sizeof *l->vf);
    l->drop = calloc(nf ? nf : 1, 1), l->ndrop = calloc(nf ? nf : 1, 1);
    l->vsplit = calloc(ne ? ne : 1, 1), l->nvsplit = calloc(ne ? ne : 1, 1);
    l->vhot = calloc(nv ? nv : 1, sizeof *l->vhot);
    l->kept = calloc(nv ? nv : 1, sizeof *l->kept);
    l->mark = calloc(nf ? nf : 1, sizeof *l->mark);
    l->list = malloc((nf ? nf : 1) * sizeof *l->list);
    l->dv = calloc(nv ? nv : 1, sizeof *l->dv);
    l->vseen = calloc(nv ? nv : 1, sizeof *l->vseen);
    l->vlist = malloc((nv ? nv : 1) * sizeof *l->vlist);
    if (!l->dv || !l->vseen || !l->vlist || !l->rank || !l->estep || !l->vstep || !l->vf_first || !l->vf || !l->drop || !l->ndrop ||
        !l->vsplit || !l->nvsplit || !l->vhot || !l->kept || !l->mark || !l->list) {
        wss_adapt_lister_close(l);
        return WSS_ERR_NOMEM;
    }
    for (size_t t = 0; t < 3 * nf; t++)
        l->vf_first[sr->base_tri[t] + 1]++;
    for (size_t v = 0; v < nv; v++)
        l->vf_first[v + 1] += l->vf_first[v];
    for (size_t t = 0; t < nf; t++)
        for (int k = 0; k < 3; k++) {
            const int32_t v = sr->base_tri[3 * t + k];
            l->vf[l->vf_first[v] + l->kept[v]++] = (int32_t)t;
        }
    memset(l->kept, 0, nv * sizeof *l->kept);
    for (int s = 0; s <= WSS_ADAPT_EPS_STEPS; s++)
        l->nsplit[s] = split_count(a, (double)s / WSS_ADAPT_EPS_STEPS);
    *out = l;
    return 0;
}

/* The criterion's part: the step from which each edge splits, and each
 * vertex turns hot. */
static void lister_ranks(WssAdaptLister *l)
{
    const WssSemiRegular *sr = l->a->sr;
    l->order = l->a->order;
    for (int32_t i = 0; i < sr->nbe; i++)
        l->rank[l->order[i]] = i;
    for (int32_t v = 0; v < sr->nbv; v++)
        l->vstep[v] = WSS_ADAPT_EPS_STEPS + 1;
    for (int32_t e = 0; e < sr->nbe; e++) {
        int s = 0;
        while (s <= WSS_ADAPT_EPS_STEPS && l->nsplit[s] <= l->rank[e])
            s++;
        l->estep[e] = s;
        for (int k = 0; k < 2; k++) {
            const int32_t v = sr->base_edge[2 * e + k];
            l->vstep[v] = s < l->vstep[v] ? s : l->vstep[v];
        }
    }
}

static void lister_touch(WssAdaptLister *l, int32_t t, int32_t *n)
{
    if (l->mark[t] != l->stamp)
        l->mark[t] = l->stamp, l->list[(*n)++] = t;
}

int wss_adapt_lister_options(WssAdaptLister *l, const WssAdaptParams *view, WssAdaptOption *opts,
                             int max_opts, int64_t *recounted)
{
    if (!l || !view || (!opts && max_opts > 0) || max_opts < 0)
        return WSS_ERR_INVAL;
    const WssAdapt *a = l->a;
    const WssSemiRegular *sr = a->sr;
    WssAdaptParams v = *view;
    v.view_dependent = 1;
    /* the view's part as the options count it: drops with the lag margin */
    int rc = view_parts(a, &v, WSS_ADAPT_LAG_ANGLE, l->ndrop, l->nvsplit);
    if (rc)
        return rc;
    if (++l->stamp == INT32_MAX) {
        memset(l->mark, 0, (size_t)sr->nbf * sizeof *l->mark);
        memset(l->vseen, 0, (size_t)sr->nbv * sizeof *l->vseen);
        l->stamp = 1;
    }
    int32_t n = 0;
    if (!l->have || l->order != a->order) {
        /* from nothing: every triangle, with the old state emptied */
        lister_ranks(l);
        memset(l->tris, 0, sizeof l->tris), memset(l->verts, 0, sizeof l->verts);
        memset(l->drop, 1, (size_t)sr->nbf); /* dropped: contributes nothing */
        memset(l->vsplit, 0, (size_t)sr->nbe);
        memset(l->vhot, 0, (size_t)sr->nbv * sizeof *l->vhot);
        memset(l->kept, 0, (size_t)sr->nbv * sizeof *l->kept);
        l->ndropped = sr->nbf, l->kept_vertices = 0;
        for (int32_t t = 0; t < sr->nbf; t++)
            lister_touch(l, t, &n);
    } else {
        for (int32_t t = 0; t < sr->nbf; t++)
            if (l->ndrop[t] != l->drop[t]) {
                lister_touch(l, t, &n);
                for (int k = 0; k < 3; k++) {
                    const int32_t e = sr->face_edge[3 * t + k];
                    const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
                    const int32_t other = f0 == t ? f1 : f0;
                    if (other >= 0)
                        lister_touch(l, other, &n);
                }
            }
    }
    /* Silhouette edges that changed: their faces (split bits), and every
     * face around a corner whose silhouette-hot state flips (net of all its
     * edges' changes). */
    int32_t nvx = 0;
    for (int32_t e = 0; e < sr->nbe; e++) {
        if (l->nvsplit[e] == l->vsplit[e])
            continue;
        for (int k = 0; k < 2; k++) {
            const int32_t f = sr->edge_face[2 * e + k];
            if (f >= 0)
                lister_touch(l, f, &n);
            const int32_t vx = sr->base_edge[2 * e + k];
            if (l->vseen[vx] != l->stamp)
                l->vseen[vx] = l->stamp, l->vlist[nvx++] = vx;
            l->dv[vx] += l->nvsplit[e] ? 1 : -1;
        }
    }
    for (int32_t i = 0; i < nvx; i++) {
        const int32_t vx = l->vlist[i];
        if ((l->vhot[vx] > 0) != (l->vhot[vx] + l->dv[vx] > 0))
            for (int32_t q = l->vf_first[vx]; q < l->vf_first[vx + 1]; q++)
                lister_touch(l, l->vf[q], &n);
    }
    /* off with the touched triangles' contributions under the old view ... */
    for (int32_t i = 0; i < n; i++)
        lister_contrib(l, l->list[i], -1);
    /* ... the new view's state ... */
    for (int32_t i = 0; i < nvx; i++) {
        const int32_t vx = l->vlist[i];
        l->vhot[vx] += l->dv[vx], l->dv[vx] = 0;
    }
    for (int32_t i = 0; i < n; i++) {
        const int32_t t = l->list[i];
        if (l->ndrop[t] == l->drop[t])
            continue;
        const int d = l->ndrop[t] ? 1 : -1;
        l->ndropped += d;
        for (int k = 0; k < 3; k++) {
            int32_t *c = &l->kept[sr->base_tri[3 * t + k]];
            const int was = *c > 0;
            *c -= d;
            l->kept_vertices += (*c > 0) - was;
        }
    }
    memcpy(l->drop, l->ndrop, (size_t)sr->nbf);
    memcpy(l->vsplit, l->nvsplit, (size_t)sr->nbe);
    /* ... and on with them under the new one */
    for (int32_t i = 0; i < n; i++)
        lister_contrib(l, l->list[i], 1);
    l->have = 1;
    if (recounted)
        *recounted = n;
    /* the options, as wss_adapt_options_view lists them */
    WssAdaptOption all[(WSS_MAX_LEVELS + 1) * (WSS_ADAPT_EPS_STEPS + 1)];
    int m = 0;
    int64_t last[WSS_MAX_LEVELS + 1];
    for (int j = 0; j <= l->max_level; j++)
        last[j] = -1;
    const int64_t base_v = l->ndropped ? l->kept_vertices : sr->nbv;
    int64_t tris[WSS_ADAPT_EPS_STEPS + 1][WSS_MAX_LEVELS + 1];
    int64_t verts[WSS_ADAPT_EPS_STEPS + 1][WSS_MAX_LEVELS + 1];
    for (int s = 0; s <= WSS_ADAPT_EPS_STEPS; s++)
        for (int j = 0; j <= l->max_level; j++) {
            tris[s][j] = l->tris[s][j] + (s ? tris[s - 1][j] : 0);
            verts[s][j] = l->verts[s][j] + (s ? verts[s - 1][j] : 0);
        }
    for (int s = WSS_ADAPT_EPS_STEPS; s >= 0; s--)
        for (int j = 0; j <= l->max_level; j++) {
            const WssAdaptOption o = {.level = j, .eps_t = (double)s / WSS_ADAPT_EPS_STEPS,
                                      .view_dependent = 1, .triangles = tris[s][j],
                                      .vertices = verts[s][j] + base_v};
            if (o.triangles == last[j])
                continue;
            last[j] = o.triangles;
            all[m++] = o;
        }
    qsort(all, (size_t)m, sizeof *all, cmp_option);
    const int k = m < max_opts ? m : max_opts;
    if (k > 0)
        memcpy(opts, all, (size_t)k * sizeof *all);
    return k;
}
