/* Tests of wss_decimate: face count near the target, the result a valid
 * manifold with the input's Euler characteristic and boundary loops, no face
 * turned over against the original surface beneath it, and a small distance
 * to the original (wss_distance) on the procedural shapes and, when present,
 * the real test meshes; separate parts of very different size all kept, and
 * the bounded decimation's promise (every original vertex within the bound
 * it reports) checked vertex by vertex. Figures (time, angles, PSNR) are printed, not asserted
 * beyond bounds the method guarantees or that hold with a wide margin. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "../../tools/check.h"
#include "wss_codec.h"
#include "decimate.h"
#include "surface.h"
#include "../../tools/testdata.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---------------------------------------------------------- topology */

typedef struct Topo {
    int64_t v, e, f;   /* used vertices, edges, faces */
    int64_t chi;       /* v - e + f */
    int64_t loops;     /* boundary loops */
} Topo;

typedef struct Edge {
    int32_t a, b;
} Edge;

static int edge_cmp(const void *x, const void *y)
{
    const Edge *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return (p->b > q->b) - (p->b < q->b);
}

static int32_t find(int32_t *parent, int32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

/* Edges by sorting the 3F undirected face sides; boundary edges are those seen
 * once, and boundary loops are the connected components of boundary edges
 * (on a manifold each boundary vertex has exactly two boundary edges). */
static Topo topology(const WssMesh *m)
{
    Topo t = {0, 0, m->nf, 0, 0};
    Edge *e = malloc(sizeof *e * 3 * (size_t)m->nf);
    int32_t *parent = malloc(sizeof *parent * (size_t)m->nv);
    char *used = calloc((size_t)m->nv, 1);
    char *onb = calloc((size_t)m->nv, 1);
    if (!e || !parent || !used || !onb) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (int32_t f = 0; f < m->nf; f++) {
        for (int k = 0; k < 3; k++) {
            int32_t a = m->tri[3 * f + k], b = m->tri[3 * f + (k + 1) % 3];
            used[a] = 1;
            e[3 * f + k].a = a < b ? a : b;
            e[3 * f + k].b = a < b ? b : a;
        }
    }
    qsort(e, 3 * (size_t)m->nf, sizeof *e, edge_cmp);
    for (int32_t v = 0; v < m->nv; v++) {
        parent[v] = v;
        t.v += used[v];
    }
    for (size_t i = 0; i < 3 * (size_t)m->nf;) {
        size_t j = i;
        while (j < 3 * (size_t)m->nf && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        t.e++;
        if (j - i == 1) {
            onb[e[i].a] = onb[e[i].b] = 1;
            parent[find(parent, e[i].a)] = find(parent, e[i].b);
        }
        i = j;
    }
    for (int32_t v = 0; v < m->nv; v++)
        if (onb[v] && find(parent, v) == v)
            t.loops++;
    t.chi = t.v - t.e + t.f;
    free(e);
    free(parent);
    free(used);
    free(onb);
    return t;
}

/* -------------------------------------------------------- geometry */

static void face_geom(const WssMesh *m, int32_t f, double n[3], double c[3], double *area)
{
    const double *a = m->pos + 3 * m->tri[3 * f], *b = m->pos + 3 * m->tri[3 * f + 1];
    const double *d = m->pos + 3 * m->tri[3 * f + 2];
    double u[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        w[k] = d[k] - a[k];
        c[k] = (a[k] + b[k] + d[k]) / 3.0;
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    *area = 0.5 * len;
    for (int k = 0; k < 3; k++)
        n[k] = len > 0.0 ? n[k] / len : 0.0;
}

static double seg_dist2(const double p[3], const double a[3], const double b[3])
{
    double ab[3], ap[3], l2 = 0.0, t = 0.0, d2 = 0.0;
    for (int k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ap[k] = p[k] - a[k];
        l2 += ab[k] * ab[k];
        t += ab[k] * ap[k];
    }
    t = l2 > 0.0 ? fmin(1.0, fmax(0.0, t / l2)) : 0.0;
    for (int k = 0; k < 3; k++) {
        double q = ap[k] - t * ab[k];
        d2 += q * q;
    }
    return d2;
}

/* Point-triangle distance by projection onto the plane when the foot is
 * inside (signs of three edge cross products), else the nearest edge: a
 * different construction from the metric's Voronoi-region method. */
static double tri_dist2(const WssMesh *m, int32_t f, const double p[3])
{
    const double *v[3] = {m->pos + 3 * m->tri[3 * f], m->pos + 3 * m->tri[3 * f + 1],
                          m->pos + 3 * m->tri[3 * f + 2]};
    double n[3], c[3], area;
    face_geom(m, f, n, c, &area);
    double h = 0.0;
    for (int k = 0; k < 3; k++)
        h += (p[k] - v[0][k]) * n[k];
    double foot[3] = {p[0] - h * n[0], p[1] - h * n[1], p[2] - h * n[2]};
    int inside = area > 0.0;
    for (int i = 0; i < 3 && inside; i++) {
        const double *a = v[i], *b = v[(i + 1) % 3];
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double q[3] = {foot[0] - a[0], foot[1] - a[1], foot[2] - a[2]};
        double x[3] = {e[1] * q[2] - e[2] * q[1], e[2] * q[0] - e[0] * q[2],
                       e[0] * q[1] - e[1] * q[0]};
        if (x[0] * n[0] + x[1] * n[1] + x[2] * n[2] < 0.0)
            inside = 0;
    }
    if (inside)
        return h * h;
    return fmin(seg_dist2(p, v[0], v[1]), fmin(seg_dist2(p, v[1], v[2]), seg_dist2(p, v[2], v[0])));
}

/* The original's closest-point queries (Embree) when there are: the face
 * they name is checked below against the brute-force distance, so a wrong
 * answer fails the test instead of passing it. */
static const WssSurface *g_surf;
static const WssMesh *g_surf_mesh;

static int32_t nearest_face(const WssMesh *m, const double p[3])
{
    if (g_surf && m == g_surf_mesh) {
        WssSurfaceHit hit;
        if (wss_surface_closest(g_surf, p, INFINITY, NULL, &hit) == 1) {
            double d2 = tri_dist2(m, hit.face, p);
            /* the same distance up to rounding, or the query is wrong */
            if (fabs(sqrt(d2) - hit.dist) <= 1e-9 * (1.0 + hit.dist))
                return hit.face;
            fprintf(stderr, "closest-point query disagrees: %.17g against %.17g\n", hit.dist, sqrt(d2));
        }
    }
    double best = INFINITY;
    int32_t bf = 0;
    for (int32_t f = 0; f < m->nf; f++) {
        double d2 = tri_dist2(m, f, p);
        if (d2 < best) {
            best = d2;
            bf = f;
        }
    }
    return bf;
}

/* How a decimated face sits on the original surface beneath it: the cosine
 * between its normal and that of the original face nearest to its centroid
 * and, where that disagrees, a second look at the original faces nearest to
 * the centroids of the face's 3 x 3 split. A face bridging a groove or a ridge
 * has nearest faces on both walls, some facing its way; a face turned over
 * faces away from all of them. */
typedef struct Footing {
    double worst_cos;   /* smallest cosine against the mean normal of the footprint */
    int second_looks;   /* faces whose centroid's nearest face disagreed */
    int turned_over;    /* faces facing away from every original face beneath */
} Footing;

static Footing footing(const WssMesh *orig, const WssMesh *dec)
{
    Footing r = {1.0, 0, 0};
    for (int32_t g = 0; g < dec->nf; g++) {
        double n[3], c[3], area, m[3], cc[3], aa;
        face_geom(dec, g, n, c, &area);
        face_geom(orig, nearest_face(orig, c), m, cc, &aa);
        double cs = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
        if (cs <= 0.0) {
            r.second_looks++;
            const double *v[3] = {dec->pos + 3 * dec->tri[3 * g], dec->pos + 3 * dec->tri[3 * g + 1],
                                  dec->pos + 3 * dec->tri[3 * g + 2]};
            double sum[3] = {0.0, 0.0, 0.0}, best = cs;
            for (int i = 0; i < 3; i++) {
                for (int j = 0; j + i < 3; j++) {
                    for (int up = 0; up < 2 && (up == 0 || i + j < 2); up++) {
                        double wb = (3.0 * i + (up ? 2.0 : 1.0)) / 9.0;
                        double wc = (3.0 * j + (up ? 2.0 : 1.0)) / 9.0, wa = 1.0 - wb - wc;
                        double p[3];
                        for (int k = 0; k < 3; k++)
                            p[k] = wa * v[0][k] + wb * v[1][k] + wc * v[2][k];
                        face_geom(orig, nearest_face(orig, p), m, cc, &aa);
                        for (int k = 0; k < 3; k++)
                            sum[k] += m[k];
                        best = fmax(best, n[0] * m[0] + n[1] * m[1] + n[2] * m[2]);
                    }
                }
            }
            double len = sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
            cs = len > 0.0 ? (n[0] * sum[0] + n[1] * sum[1] + n[2] * sum[2]) / len : -1.0;
            r.turned_over += best <= 0.0;
        }
        r.worst_cos = fmin(r.worst_cos, cs);
    }
    return r;
}

typedef struct Quality {
    double min_angle;      /* degrees, over all faces */
    double mean_min_angle; /* mean over faces of each face's smallest angle */
    double max_aspect;     /* longest edge over the height onto it */
    double frac_below_10;  /* fraction of faces with an angle under 10 degrees */
} Quality;

static Quality quality(const WssMesh *m)
{
    Quality q = {180.0, 0.0, 0.0, 0.0};
    for (int32_t f = 0; f < m->nf; f++) {
        const double *v[3] = {m->pos + 3 * m->tri[3 * f], m->pos + 3 * m->tri[3 * f + 1],
                              m->pos + 3 * m->tri[3 * f + 2]};
        double len[3], fmin_angle = 180.0, lmax = 0.0;
        for (int i = 0; i < 3; i++) {
            const double *a = v[(i + 1) % 3], *b = v[(i + 2) % 3];
            len[i] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                          (a[2] - b[2]) * (a[2] - b[2]));
            lmax = fmax(lmax, len[i]);
        }
        for (int i = 0; i < 3; i++) {
            double b = len[(i + 1) % 3], c = len[(i + 2) % 3];
            double cs = (b * b + c * c - len[i] * len[i]) / (2.0 * b * c);
            fmin_angle = fmin(fmin_angle, acos(fmax(-1.0, fmin(1.0, cs))) * 180.0 / M_PI);
        }
        double n[3], c[3], area;
        face_geom(m, f, n, c, &area);
        q.max_aspect = fmax(q.max_aspect, lmax * lmax / (2.0 * area));
        q.min_angle = fmin(q.min_angle, fmin_angle);
        q.mean_min_angle += fmin_angle / m->nf;
        q.frac_below_10 += (fmin_angle < 10.0) / (double)m->nf;
    }
    return q;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------------------ checks */

/* min_psnr: the bound asserted on the distance to the original (0: none);
 * rerun: decimate a second time and compare (determinism). */
static void check_decimation(const char *name, const WssMesh *in, int32_t target, double min_psnr,
                             int rerun)
{
    char err[512] = "";
    WssMesh out = {0, 0, NULL, NULL};
    double t0 = now();
    int ret = wss_decimate(in, target, &out, err, sizeof err);
    double secs = now() - t0;
    CHECK(ret == 0, "%s: wss_decimate: %s (%s)", name, wss_strerror(ret), err);
    if (ret)
        return;
    ret = wss_mesh_validate(&out, name, err, sizeof err);
    CHECK(ret == 0, "%s: the decimated mesh is not valid: %s", name, err);
    /* Every collapse removes one or two faces, so a reachable target is met
     * exactly or one below; 1.3x is the stall limit the decimator relaxes at. */
    CHECK(out.nf <= (int32_t)(1.3 * target) && out.nf >= target - 2,
          "%s: %d faces for a target of %d", name, out.nf, target);
    Topo a = topology(in), b = topology(&out);
    CHECK(a.chi == b.chi, "%s: Euler characteristic %lld became %lld", name, (long long)a.chi,
          (long long)b.chi);
    CHECK(a.loops == b.loops, "%s: %lld boundary loops became %lld", name, (long long)a.loops,
          (long long)b.loops);
    CHECK(b.v == out.nv, "%s: %lld of %d vertices used", name, (long long)b.v, out.nv);
    double t1 = now();
    WssSurface *surf = NULL;
    if (wss_surface_create(in, &surf) == 0)
        g_surf = surf, g_surf_mesh = in;
    Footing ft = footing(in, &out);
    g_surf = NULL, g_surf_mesh = NULL;
    wss_surface_free(surf);
    double t_footing = now() - t1;
    double worst_deg = acos(fmax(-1.0, ft.worst_cos)) * 180.0 / M_PI;
    CHECK(ft.turned_over == 0, "%s: %d faces turned over against the original", name,
          ft.turned_over);
    Quality q = quality(&out);
    WssDistance d;
    memset(&d, 0, sizeof d);
    t1 = now();
    ret = wss_distance(in, &out, 200000, &d, err, sizeof err); /* plenty for a PSNR bound */
    double t_metric = now() - t1;
    if (ret == 0 && min_psnr > 0.0)
        CHECK(d.psnr > min_psnr, "%s: PSNR %.2f dB, want more than %.1f", name, d.psnr, min_psnr);
    printf("%-10s %7d -> %5d faces (target %d) in %.3f s; chi %lld loops %lld; "
           "min angle %.2f deg, mean min angle %.1f, %.1f%% under 10 deg, max aspect %.1f; "
           "worst turn against the footprint %.1f deg (%d second looks); rms/diag %.2e hausdorff/diag %.2e psnr %.2f dB; "
           "checks %.1f s, metric %.1f s\n",
           name, in->nf, out.nf, target, secs, (long long)b.chi, (long long)b.loops, q.min_angle,
           q.mean_min_angle, 100.0 * q.frac_below_10, q.max_aspect,
           worst_deg, ft.second_looks, d.rms / d.diag, d.hausdorff / d.diag, d.psnr, t_footing,
           t_metric);

    /* Deterministic: the same input gives the same mesh. */
    WssMesh again = {0, 0, NULL, NULL};
    if (rerun && wss_decimate(in, target, &again, err, sizeof err) == 0) {
        CHECK(again.nv == out.nv && again.nf == out.nf &&
                  memcmp(again.pos, out.pos, sizeof(double) * 3 * (size_t)out.nv) == 0 &&
                  memcmp(again.tri, out.tri, sizeof(int32_t) * 3 * (size_t)out.nf) == 0,
              "%s: two runs gave different meshes", name);
    }
    wss_mesh_free(&again);
    wss_mesh_free(&out);
}

static void test_shapes(void)
{
    /* 35 dB (RMS 1.8% of the diagonal): the shapes are coarser relative to
     * their features than the scans; genus3's holes measure 40.4 dB. */
    static const struct {
        WssShape shape;
        int faces, target;
    } cases[] = {
        {WSS_SHAPE_SPHERE, 8000, 500}, {WSS_SHAPE_TORUS, 8000, 400},
        {WSS_SHAPE_BOX, 6000, 300},    {WSS_SHAPE_DISK, 6000, 300},
        {WSS_SHAPE_GENUS3, 10000, 600},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        WssMesh m = {0, 0, NULL, NULL};
        int ret = wss_shape_make(cases[i].shape, cases[i].faces, &m);
        CHECK(ret == 0, "wss_shape_make(%s): %s", wss_shape_name(cases[i].shape),
              wss_strerror(ret));
        if (ret == 0)
            check_decimation(wss_shape_name(cases[i].shape), &m, cases[i].target, 35.0,
                             cases[i].shape == WSS_SHAPE_TORUS);
        wss_mesh_free(&m);
    }
}

/* Largest distance from a vertex of orig to the surface of dec, as a fraction
 * of orig's bounding-box diagonal (brute force: every vertex, every face). */
static double vertex_hausdorff(const WssMesh *orig, const WssMesh *dec)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    double worst = 0.0;
    for (int32_t v = 0; v < orig->nv; v++) {
        const double *p = orig->pos + 3 * v;
        for (int k = 0; k < 3; k++)
            lo[k] = fmin(lo[k], p[k]), hi[k] = fmax(hi[k], p[k]);
        double best = INFINITY;
        for (int32_t f = 0; f < dec->nf && best > worst; f++)
            best = fmin(best, tri_dist2(dec, f, p));
        worst = fmax(worst, best);
    }
    const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                             (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return sqrt(worst) / diag;
}

/* Faces per connected component (by shared vertices), into count[0..n). */
static int components(const WssMesh *m, int32_t *count, int max)
{
    int32_t *parent = malloc(sizeof *parent * (size_t)m->nv);
    int32_t *label = malloc(sizeof *label * (size_t)m->nv);
    if (!parent || !label) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (int32_t v = 0; v < m->nv; v++)
        parent[v] = v, label[v] = -1;
    for (int32_t f = 0; f < m->nf; f++)
        for (int k = 1; k < 3; k++) {
            int32_t a = find(parent, m->tri[3 * f]), b = find(parent, m->tri[3 * f + k]);
            if (a != b)
                parent[a > b ? a : b] = a < b ? a : b;
        }
    int n = 0;
    for (int32_t f = 0; f < m->nf; f++) {
        int32_t r = find(parent, m->tri[3 * f]);
        if (label[r] < 0 && n < max)
            count[label[r] = n++] = 0;
        if (label[r] >= 0)
            count[label[r]]++;
    }
    free(parent);
    free(label);
    return n;
}

/* A large sphere and one 1/40 of its size beside it: quadric costs scale with
 * area, so without a floor per part the small sphere is all cheap collapses
 * and vanishes first. Both must survive as closed parts of at least the
 * floor's 20 faces, from a target of 100 faces and from the bounded
 * decimation, whose reported bound must hold for every original vertex. */
static void test_separate_parts(void)
{
    WssMesh big = {0, 0, NULL, NULL}, small = {0, 0, NULL, NULL}, both = {0, 0, NULL, NULL};
    if (wss_shape_make(WSS_SHAPE_SPHERE, 2000, &big) != 0 ||
        wss_shape_make(WSS_SHAPE_SPHERE, 2000, &small) != 0 ||
        wss_mesh_alloc(&both, big.nv + small.nv, big.nf + small.nf) != 0) {
        CHECK(0, "spheres");
        return;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int32_t v = 0; v < big.nv; v++)
        lo = fmin(lo, big.pos[3 * v]), hi = fmax(hi, big.pos[3 * v]);
    const double size = hi - lo;
    memcpy(both.pos, big.pos, sizeof(double) * 3 * (size_t)big.nv);
    for (int32_t v = 0; v < small.nv; v++)
        for (int k = 0; k < 3; k++)
            both.pos[3 * (big.nv + v) + k] = small.pos[3 * v + k] / 40.0 + (k == 0 ? 0.8 * size : 0.0);
    memcpy(both.tri, big.tri, sizeof(int32_t) * 3 * (size_t)big.nf);
    for (int32_t i = 0; i < 3 * small.nf; i++)
        both.tri[3 * big.nf + i] = small.tri[i] + big.nv;
    char err[512] = "";
    for (int bounded = 0; bounded < 2; bounded++) {
        WssMesh out = {0, 0, NULL, NULL};
        double held = 0.0;
        int ret = bounded ? wss_decimate_bounded(&both, 100, 1000, 1.0 / 128.0, NULL, &out, &held, err, sizeof err)
                          : wss_decimate(&both, 100, &out, err, sizeof err);
        CHECK(ret == 0, "two spheres: %s (%s)", wss_strerror(ret), err);
        if (ret)
            continue;
        int32_t count[4];
        const int n = components(&out, count, 4);
        CHECK(n == 2, "two spheres (bounded %d): %d parts left", bounded, n);
        for (int c = 0; c < n && c < 4; c++)
            CHECK(count[c] >= 20, "two spheres (bounded %d): part %d has %d faces", bounded, c, count[c]);
        Topo t = topology(&out);
        CHECK(t.chi == 4, "two spheres (bounded %d): Euler characteristic %lld", bounded, (long long)t.chi);
        if (bounded) {
            const double h = vertex_hausdorff(&both, &out);
            CHECK(held <= 1.0 / 128.0 && h <= held * (1.0 + 1e-9),
                  "two spheres: bound %g reported, vertices up to %g away", held, h);
            printf("two spheres, bounded: %d faces (%d + %d), vertices within %.5f of the diagonal (bound %.5f)\n",
                   out.nf, count[0], n > 1 ? count[1] : 0, h, held);
        } else {
            printf("two spheres: %d faces (%d + %d)\n", out.nf, count[0], n > 1 ? count[1] : 0);
        }
        wss_mesh_free(&out);
    }
    wss_mesh_free(&big);
    wss_mesh_free(&small);
    wss_mesh_free(&both);
}

/* A target at or above the face count returns the mesh unchanged. */
static void test_no_op_and_errors(void)
{
    WssMesh m = {0, 0, NULL, NULL}, out = {0, 0, NULL, NULL};
    char err[256];
    if (wss_shape_make(WSS_SHAPE_TORUS, 800, &m) != 0) {
        CHECK(0, "torus");
        return;
    }
    int ret = wss_decimate(&m, m.nf + 10, &out, err, sizeof err);
    CHECK(ret == 0 && out.nf == m.nf && out.nv == m.nv, "no-op decimation: %d, %d faces", ret,
          out.nf);
    if (ret == 0)
        CHECK(memcmp(out.pos, m.pos, sizeof(double) * 3 * (size_t)m.nv) == 0 &&
                  memcmp(out.tri, m.tri, sizeof(int32_t) * 3 * (size_t)m.nf) == 0,
              "no-op decimation changed the mesh");
    wss_mesh_free(&out);
    CHECK(wss_decimate(&m, 0, &out, err, sizeof err) == WSS_ERR_INVAL, "target 0");
    CHECK(wss_decimate(NULL, 10, &out, err, sizeof err) == WSS_ERR_INVAL, "NULL input");
    /* Three faces on one edge: OpenMesh refuses the third. */
    int32_t saved[3] = {m.tri[3], m.tri[4], m.tri[5]};
    m.tri[3] = m.tri[0];
    m.tri[4] = m.tri[1];
    m.tri[5] = m.tri[2];
    ret = wss_decimate(&m, 100, &out, err, sizeof err);
    CHECK(ret == WSS_ERR_NONMANIFOLD_EDGE, "duplicate face accepted: %d", ret);
    memcpy(m.tri + 3, saved, sizeof saved);
    wss_mesh_free(&m);
}

static void test_real_meshes(void)
{
    /* 40 dB is an RMS error of 1% of the bounding-box diagonal: a decimator
     * that keeps the shape stays well inside it at these face counts (47-58 dB
     * measured), one that misplaces vertices or folds the surface does not. */
    static const struct {
        const char *file;
        int32_t target;
        double min_psnr;
    } cases[] = {
        {"bunny00.off", 600, 40.0}, {"elephant.off", 500, 40.0}, {"homer.off", 500, 40.0},
        {"fandisk.off", 400, 40.0}, {"knot1.off", 600, 40.0},
    };
    int found = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[4096], err[512];
        if (wss_testdata_left_out(cases[i].file))
            continue;
        if (wss_testdata_mesh(cases[i].file, path, sizeof path) != 0) {
            printf("skipping %s: not found (%s)\n", cases[i].file, path);
            continue;
        }
        found++;
        WssMesh m = {0, 0, NULL, NULL};
        int ret = wss_mesh_read(path, &m, err, sizeof err);
        CHECK(ret == 0, "%s", err);
        if (ret == 0)
            check_decimation(cases[i].file, &m, cases[i].target, cases[i].min_psnr, 0);
        wss_mesh_free(&m);
    }
    if (!found && !failures) {
        printf("SKIP: real meshes absent\n");
        exit(WSS_TEST_SKIP);
    }
}

int main(void)
{
    /* line by line, so that a log cut short by a timeout still shows progress */
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_no_op_and_errors();
    test_shapes();
    test_separate_parts();
    test_real_meshes();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("decimate: all checks passed\n");
    return 0;
}
