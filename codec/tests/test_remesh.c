/* Tests of the surface queries (analytic answers on a cube, a thin slab and
 * an icosphere, and brute force over every face) and of the remesher, run in
 * a closed loop without quantisation of the details: each level's targets
 * become the positions Loop predicts the next level from. Properties checked:
 * every target on the original surface, no folded target triangle (for the
 * convex shapes against the outward direction, independently of the
 * remesher's own test), the counts adding up, and a Hausdorff distance below
 * the longest target edge.
 *
 * The closed loop runs the encoder's check of each level too
 * (wss_remesh_unflip), after which no triangle may face away from the
 * original at its centroid's closest point, on any shape; on the box and the
 * slab, new vertices between two targets on one box edge stay on that edge.
 *
 * With arguments, `test_remesh MESH [BASE_FACES [LEVELS [PREFIX]]]` measures
 * the closed loop on a mesh file and prints the figures per level (PREFIX:
 * write each level's targets to PREFIX<level>.off), and `test_remesh
 * --compare ORIGINAL DECODED [FAR.off [FRACTION]]` counts the flipped
 * triangles of a decoded mesh (WSS_FLIP_LIST=1 lists them) and writes the
 * original faces farther than FRACTION of the diagonal from it. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "../../tools/check.h"
#include "wss_codec.h"
#include "../frame.h"
#include "../remesh.h"
#include "../surface.h"
#include "../../tools/testdata.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    return p;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double dist3(const double a[3], const double b[3])
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(dot3(d, d));
}

/* The box [lo, hi] as 12 triangles, counter-clockwise from outside. */
static void make_cuboid(WssMesh *m, const double lo[3], const double hi[3])
{
    if (wss_mesh_alloc(m, 8, 12)) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (int v = 0; v < 8; v++) {
        m->pos[3 * v + 0] = v & 1 ? hi[0] : lo[0];
        m->pos[3 * v + 1] = v & 2 ? hi[1] : lo[1];
        m->pos[3 * v + 2] = v & 4 ? hi[2] : lo[2];
    }
    static const int32_t tri[36] = {0, 2, 1, 1, 2, 3,  /* z = lo, -z */
                                    4, 5, 6, 5, 7, 6,  /* z = hi, +z */
                                    0, 1, 4, 1, 5, 4,  /* y = lo, -y */
                                    2, 6, 3, 3, 6, 7,  /* y = hi, +y */
                                    0, 4, 2, 2, 4, 6,  /* x = lo, -x */
                                    1, 3, 5, 3, 7, 5}; /* x = hi, +x */
    memcpy(m->tri, tri, sizeof tri);
}

/* ------------------------------------------------- independent references */

/* Distance from p to triangle abc: the projection on the plane when it falls
 * inside (barycentric signs), otherwise the nearest of the three sides. */
static double ref_point_triangle(const double p[3], const double *a, const double *b, const double *c)
{
    double u[3], w[3], n[3], ap[3];
    for (int k = 0; k < 3; k++)
        u[k] = b[k] - a[k], w[k] = c[k] - a[k], ap[k] = p[k] - a[k];
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    const double nn = dot3(n, n), h = dot3(ap, n) / nn;
    double q[3];
    for (int k = 0; k < 3; k++)
        q[k] = p[k] - h * n[k];
    const double *vs[3] = {a, b, c};
    int inside = 1;
    for (int e = 0; e < 3; e++) {
        const double *s0 = vs[e], *s1 = vs[(e + 1) % 3];
        double d[3], x[3], cr[3];
        for (int k = 0; k < 3; k++)
            d[k] = s1[k] - s0[k], x[k] = q[k] - s0[k];
        cr[0] = d[1] * x[2] - d[2] * x[1];
        cr[1] = d[2] * x[0] - d[0] * x[2];
        cr[2] = d[0] * x[1] - d[1] * x[0];
        inside &= dot3(cr, n) >= 0.0;
    }
    if (inside)
        return fabs(h) * sqrt(nn);
    double best = INFINITY;
    for (int e = 0; e < 3; e++) {
        const double *s0 = vs[e], *s1 = vs[(e + 1) % 3];
        double d[3], x[3];
        for (int k = 0; k < 3; k++)
            d[k] = s1[k] - s0[k], x[k] = p[k] - s0[k];
        double t = dot3(x, d) / dot3(d, d);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double r[3];
        for (int k = 0; k < 3; k++)
            r[k] = s0[k] + t * d[k];
        best = fmin(best, dist3(p, r));
    }
    return best;
}

/* Line o + t d against triangle abc (Cramer's rule on the 3x3 system):
 * returns 1 with *t when the line meets the closed triangle. */
static int ref_line_triangle(const double o[3], const double d[3], const double *a, const double *b,
                             const double *c, double *t)
{
    double e1[3], e2[3], s[3];
    for (int k = 0; k < 3; k++)
        e1[k] = b[k] - a[k], e2[k] = c[k] - a[k], s[k] = o[k] - a[k];
    /* o + t d = a + u e1 + v e2  <=>  [e1 e2 -d] (u v t)^T = s */
    const double m[3][3] = {{e1[0], e2[0], -d[0]}, {e1[1], e2[1], -d[1]}, {e1[2], e2[2], -d[2]}};
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (fabs(det) < 1e-300)
        return 0;
    double x[3];
    for (int col = 0; col < 3; col++) {
        double mm[3][3];
        memcpy(mm, m, sizeof mm);
        for (int r = 0; r < 3; r++)
            mm[r][col] = s[r];
        x[col] = (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1]) -
                  mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0]) +
                  mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0])) /
                 det;
    }
    const double eps = 1e-12;
    if (x[0] < -eps || x[1] < -eps || x[0] + x[1] > 1 + eps)
        return 0;
    *t = x[2];
    return 1;
}

/* ------------------------------------------------- surface query tests */

static void test_cube(void)
{
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    WssMesh m;
    make_cuboid(&m, lo, hi);
    WssSurface *s = NULL;
    int rc = wss_surface_create(&m, &s);
    CHECK(rc == 0, "create: %s", wss_strerror(rc));
    if (rc) {
        wss_mesh_free(&m);
        return;
    }
    for (int32_t f = 0; f < m.nf; f++)
        CHECK(wss_surface_boundary_edges(s, f) == 0, "cube face %d has a boundary edge", f);
    WssSurfaceHit h;
    /* Line through the centre along +x: both sides at t = 0.5; forward wins. */
    const double c[3] = {0.5, 0.5, 0.5}, dx[3] = {2, 0, 0};
    rc = wss_surface_line(s, c, dx, 1.0, NULL, &h);
    CHECK(rc == 1 && fabs(h.p[0] - 1) < 1e-12 && fabs(h.t - 0.25) < 1e-7 && fabs(h.dist - 0.5) < 1e-6,
          "rc %d p %g t %g", rc, h.p[0], h.t);
    /* Off-centre along z: the nearer side is below (t = -0.3). */
    const double o[3] = {0.25, 0.6, 0.3}, dz[3] = {0, 0, 1};
    rc = wss_surface_line(s, o, dz, 1.0, NULL, &h);
    CHECK(rc == 1 && fabs(h.p[2]) < 1e-12 && fabs(h.t + 0.3) < 1e-6 &&
              fabs(h.p[0] - 0.25) < 1e-6 && fabs(h.p[1] - 0.6) < 1e-6,
          "rc %d p %g %g %g t %g", rc, h.p[0], h.p[1], h.p[2], h.t);
    /* Only faces facing +z: the top at t = 0.7; a shorter line misses. */
    WssSurfaceFilter up = {dz, 0.5, NULL, 0, NULL, 0};
    rc = wss_surface_line(s, o, dz, 1.0, &up, &h);
    CHECK(rc == 1 && fabs(h.p[2] - 1) < 1e-12 && fabs(h.t - 0.7) < 1e-6, "rc %d t %g", rc, h.t);
    rc = wss_surface_line(s, o, dz, 0.5, &up, &h);
    CHECK(rc == 0, "tmax 0.5 facing up: rc %d", rc);
    /* A ball that only the top's hit point is in. */
    const double top[3] = {0.25, 0.6, 1.0};
    WssSurfaceFilter ball = {NULL, 0, NULL, 0, top, 0.1};
    rc = wss_surface_line(s, o, dz, 1.0, &ball, &h);
    CHECK(rc == 1 && fabs(h.p[2] - 1) < 1e-12, "ball: rc %d z %g", rc, h.p[2]);

    /* Closest points: a face, an edge, a corner, the inside. */
    const double q1[3] = {2, 0.5, 0.5}, q2[3] = {2, 2, 0.5}, q3[3] = {2, 2, 2}, q4[3] = {0.5, 0.5, 0.2};
    rc = wss_surface_closest(s, q1, INFINITY, NULL, &h);
    CHECK(rc == 1 && fabs(h.dist - 1) < 1e-12 && fabs(h.p[0] - 1) < 1e-12, "face: %g", h.dist);
    rc = wss_surface_closest(s, q2, INFINITY, NULL, &h);
    CHECK(rc == 1 && fabs(h.dist - sqrt(2.0)) < 1e-12 && fabs(h.p[2] - 0.5) < 1e-12, "edge: %g", h.dist);
    rc = wss_surface_closest(s, q3, INFINITY, NULL, &h);
    CHECK(rc == 1 && fabs(h.dist - sqrt(3.0)) < 1e-12, "corner: %g", h.dist);
    rc = wss_surface_closest(s, q4, INFINITY, NULL, &h);
    CHECK(rc == 1 && fabs(h.dist - 0.2) < 1e-12 && fabs(h.p[2]) < 1e-15, "inside: %g", h.dist);
    rc = wss_surface_closest(s, q4, INFINITY, &up, &h);
    CHECK(rc == 1 && fabs(h.dist - 0.8) < 1e-12 && fabs(h.p[2] - 1) < 1e-15, "inside, up: %g", h.dist);
    rc = wss_surface_closest(s, q4, 0.1, NULL, &h);
    CHECK(rc == 0, "radius 0.1: rc %d", rc);
    /* Marks: only the two faces of x = 1 are allowed. */
    int32_t *mark = calloc((size_t)m.nf, sizeof *mark);
    mark[10] = mark[11] = 7;
    WssSurfaceFilter marked = {NULL, 0, mark, 7, NULL, 0};
    rc = wss_surface_closest(s, q4, INFINITY, &marked, &h);
    CHECK(rc == 1 && (h.face == 10 || h.face == 11) && fabs(h.dist - 0.5) < 1e-12, "marked: f %d d %g",
          h.face, h.dist);
    rc = wss_surface_line(s, c, dx, 1.0, &marked, &h);
    CHECK(rc == 1 && (h.face == 10 || h.face == 11), "marked line: f %d", h.face);
    free(mark);
    wss_surface_free(s);
    wss_mesh_free(&m);
}

/* A slab 0.04 thick: from a point inside, the nearer sheet is the bottom; a
 * filter on the normal finds the top, which a remesh sample facing up wants. */
static void test_slab_queries(void)
{
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0.04};
    WssMesh m;
    make_cuboid(&m, lo, hi);
    WssSurface *s = NULL;
    int rc = wss_surface_create(&m, &s);
    CHECK(rc == 0, "create: %s", wss_strerror(rc));
    if (rc) {
        wss_mesh_free(&m);
        return;
    }
    const double o[3] = {0.4, 0.7, 0.01}, n[3] = {0, 0, 1};
    WssSurfaceFilter up = {n, 0.3, NULL, 0, NULL, 0};
    WssSurfaceHit h;
    rc = wss_surface_line(s, o, n, 0.5, NULL, &h);
    CHECK(rc == 1 && fabs(h.p[2]) < 1e-12, "unfiltered line: z %g", h.p[2]);
    rc = wss_surface_line(s, o, n, 0.5, &up, &h);
    CHECK(rc == 1 && fabs(h.p[2] - 0.04) < 1e-12 && fabs(h.t - 0.03) < 1e-6, "filtered line: z %g", h.p[2]);
    rc = wss_surface_closest(s, o, INFINITY, NULL, &h);
    CHECK(rc == 1 && fabs(h.dist - 0.01) < 1e-12, "unfiltered closest: %g", h.dist);
    rc = wss_surface_closest(s, o, INFINITY, &up, &h);
    CHECK(rc == 1 && fabs(h.dist - 0.03) < 1e-12 && fabs(h.p[2] - 0.04) < 1e-15, "filtered closest: %g",
          h.dist);
    wss_surface_free(s);
    wss_mesh_free(&m);
}

/* splitmix64: a fixed generator for the random queries. */
static uint64_t rng_next(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double rng_unit(uint64_t *x)
{
    return (double)(rng_next(x) >> 11) * (1.0 / 9007199254740992.0);
}

/* An icosphere against brute force over all faces with the independent
 * references above: closest distances and nearest line hits agree. */
static void test_icosphere(void)
{
    WssMesh m;
    int rc = wss_shape_make(WSS_SHAPE_SPHERE, 1280, &m);
    CHECK(rc == 0, "sphere: %s", wss_strerror(rc));
    WssSurface *s = NULL;
    if (rc || (rc = wss_surface_create(&m, &s)) != 0) {
        CHECK(0, "create: %s", wss_strerror(rc));
        wss_mesh_free(&m);
        return;
    }
    uint64_t seed = 12345;
    double worst_c = 0, worst_l = 0;
    int misses = 0;
    for (int i = 0; i < 300; i++) {
        double q[3], d[3];
        const double r = 0.3 + 1.4 * rng_unit(&seed);
        for (int k = 0; k < 3; k++)
            q[k] = rng_unit(&seed) - 0.5, d[k] = rng_unit(&seed) - 0.5;
        const double ql = sqrt(dot3(q, q));
        for (int k = 0; k < 3; k++)
            q[k] *= r / ql;
        WssSurfaceHit h;
        rc = wss_surface_closest(s, q, INFINITY, NULL, &h);
        double best = INFINITY;
        for (int32_t f = 0; f < m.nf; f++) {
            const int32_t *t = m.tri + 3 * f;
            best = fmin(best, ref_point_triangle(q, m.pos + 3 * t[0], m.pos + 3 * t[1], m.pos + 3 * t[2]));
        }
        CHECK(rc == 1, "closest: rc %d", rc);
        worst_c = fmax(worst_c, fabs(h.dist - best));
        /* The point returned is on the face returned. */
        const int32_t *t = m.tri + 3 * h.face;
        const double on = ref_point_triangle(h.p, m.pos + 3 * t[0], m.pos + 3 * t[1], m.pos + 3 * t[2]);
        CHECK(on < 1e-12, "closest point off its face by %g", on);

        double tb = INFINITY;
        int32_t fb = -1;
        for (int32_t f = 0; f < m.nf; f++) {
            const int32_t *tt = m.tri + 3 * f;
            double tf;
            if (ref_line_triangle(q, d, m.pos + 3 * tt[0], m.pos + 3 * tt[1], m.pos + 3 * tt[2], &tf) &&
                fabs(tf) < fabs(tb))
                tb = tf, fb = f;
        }
        rc = wss_surface_line(s, q, d, 10.0, NULL, &h);
        if (fb < 0) {
            misses += rc == 0;
            CHECK(rc == 0, "line hit %d where brute force finds none", h.face);
            continue;
        }
        CHECK(rc == 1, "line missed (brute force: face %d at t %g)", fb, tb);
        if (rc == 1) {
            worst_l = fmax(worst_l, fabs(h.t - tb));
            const int32_t *tt = m.tri + 3 * h.face;
            const double on2 = ref_point_triangle(h.p, m.pos + 3 * tt[0], m.pos + 3 * tt[1], m.pos + 3 * tt[2]);
            CHECK(on2 < 1e-12, "hit point off its face by %g", on2);
        }
    }
    /* Closest distances are exact in double; line parameters carry Embree's
     * float barycentrics. */
    CHECK(worst_c < 1e-12, "closest distance off by %g", worst_c);
    CHECK(worst_l < 1e-5, "line parameter off by %g", worst_l);
    printf("icosphere: closest within %.1e, line t within %.1e, %d lines outside\n", worst_c, worst_l,
           misses);
    wss_surface_free(s);
    wss_mesh_free(&m);
}

/* ------------------------------------------------- closed loop */

typedef struct LoopResult {
    int levels;
    WssRemeshLevelStats st[WSS_MAX_LEVELS + 1];
    double seconds[WSS_MAX_LEVELS + 1];   /* remesh time of each level */
    double off_surface[WSS_MAX_LEVELS + 1]; /* largest target distance to the surface */
    int64_t outward_flips[WSS_MAX_LEVELS + 1]; /* convex shapes: triangles facing inwards */
    int64_t closest_flips[WSS_MAX_LEVELS + 1]; /* against the normal at the centroid's closest point */
    int64_t flips_before[WSS_MAX_LEVELS + 1];  /* the same, before the check (its own count) */
    int64_t checked[WSS_MAX_LEVELS + 1];       /* vertices the check has moved (this or an earlier level) */
    int64_t crease_pairs[WSS_MAX_LEVELS + 1];  /* box: odd vertices whose parents are on one box edge */
    int64_t crease_misses[WSS_MAX_LEVELS + 1]; /* ... and that are not on it themselves */
    double max_edge[WSS_MAX_LEVELS + 1];
    WssMesh final[WSS_MAX_LEVELS + 1];      /* target meshes of each level (level >= 1) */
} LoopResult;

static void loop_result_free(LoopResult *r)
{
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        wss_mesh_free(&r->final[j]);
}

/* Level j's world position q on the lattice with its guard bits, as the
 * encoder's reconstruction carries it. */
static void to_lattice(const WssLattice *lat, const double p[3], int32_t q[3])
{
    for (int k = 0; k < 3; k++)
        q[k] = (int32_t)llround((p[k] - lat->origin[k]) / lat->step * (double)(1 << WSS_GUARD_BITS));
}

/* Runs base -> level `levels`. convex_center: for convex shapes, an inside
 * point the target triangles must face away from (NULL otherwise). */
/* Bit a * 2 + side set: p lies on the face of the box [lo, hi] with
 * coordinate a at lo (side 0) or hi (side 1). */
static unsigned box_sides(const double p[3], const double lo[3], const double hi[3])
{
    unsigned m = 0;
    for (int a = 0; a < 3; a++) {
        const double eps = 1e-9 * (hi[a] - lo[a]);
        m |= (fabs(p[a] - lo[a]) <= eps ? 1u : 0u) << (2 * a);
        m |= (fabs(p[a] - hi[a]) <= eps ? 1u : 0u) << (2 * a + 1);
    }
    return m;
}

static int popcount6(unsigned m)
{
    int n = 0;
    for (; m; m &= m - 1)
        n++;
    return n;
}

static int closed_loop(const WssMesh *orig, const WssMesh *base, int levels, const double *convex_center,
                       int box, int keep_meshes, LoopResult *res)
{
    memset(res, 0, sizeof *res);
    res->levels = levels;
    WssSurface *s = NULL;
    WssSemiRegular *sr = NULL;
    WssLattice lat;
    char err[256] = "";
    int rc = wss_surface_create(orig, &s);
    if (!rc)
        rc = wss_lattice_fit(orig, 16, &lat);
    if (!rc)
        rc = wss_sr_create(base->tri, base->nf, base->nv, levels, &sr, err, sizeof err);
    if (rc) {
        fprintf(stderr, "closed loop set-up: %s %s\n", wss_strerror(rc), err);
        wss_surface_free(s);
        return rc;
    }
    const int32_t nvmax = sr->nv[levels];
    const int64_t nfmax = sr->nf[levels];
    int32_t *q = xmalloc(3 * (size_t)nvmax * sizeof(int32_t));
    double *pred = xmalloc(3 * (size_t)nvmax * sizeof(double));
    double *normal = xmalloc(3 * (size_t)nvmax * sizeof(double));
    double *prev = xmalloc(3 * (size_t)nvmax * sizeof(double));
    double *target = xmalloc(3 * (size_t)nvmax * sizeof(double));
    int32_t *pface = xmalloc((size_t)nvmax * sizeof(int32_t));
    int32_t *face = xmalloc((size_t)nvmax * sizeof(int32_t));
    int32_t *frames = xmalloc(9 * (size_t)nvmax * sizeof(int32_t));
    int32_t *tri = xmalloc(3 * (size_t)nfmax * sizeof(int32_t));
    double *pos = xmalloc(3 * (size_t)nvmax * sizeof(double));
    uint8_t *moved = xmalloc((size_t)nvmax);
    uint8_t *checked = calloc((size_t)nvmax, 1); /* ever moved by the check */
    const double *fn = wss_surface_normals(s);

    for (int32_t v = 0; v < base->nv; v++)
        wss_lattice_quantise(&lat, base->pos + 3 * (int64_t)v, q + 3 * (int64_t)v);
    rc = wss_sr_set_base(sr, q);
    for (int32_t v = 0; v < base->nv && !rc; v++)
        wss_lattice_point(&lat, q + 3 * (int64_t)v, pred + 3 * (int64_t)v);
    if (!rc)
        rc = wss_remesh_base(s, base->nv, pred, prev, pface);
    for (int j = 0; j < levels && !rc; j++) {
        const int32_t nv1 = sr->nv[j + 1];
        if ((rc = wss_loop_predict(sr, j)) != 0 || (rc = wss_frames(sr, j + 1, frames)) != 0)
            break;
        for (int32_t v = 0; v < nv1; v++) {
            wss_lattice_point(&lat, sr->pos[j + 1] + 3 * (int64_t)v, pred + 3 * (int64_t)v);
            double *n = normal + 3 * (int64_t)v;
            for (int k = 0; k < 3; k++)
                n[k] = frames[9 * (int64_t)v + k];
            const double l = sqrt(dot3(n, n));
            for (int k = 0; k < 3; k++)
                n[k] /= l;
        }
        const double t0 = now();
        rc = wss_remesh_level(s, sr, j, pred, normal, prev, pface, target, face, &res->st[j + 1]);
        /* The encoder's check of the level, here on the targets themselves
         * (no quantisation): rounds until nothing moves. */
        res->flips_before[j + 1] = -1;
        for (int round = 0; round < 8 && !rc; round++) {
            memcpy(pos, target, 3 * (size_t)nv1 * sizeof(double));
            memset(moved, 0, (size_t)nv1);
            int64_t flips = 0;
            const int64_t n = wss_remesh_unflip(s, sr, j + 1, round, 0, pos, pred, NULL, NULL, target, face, moved,
                                                &flips, NULL);
            if (res->flips_before[j + 1] < 0)
                res->flips_before[j + 1] = flips;
            if (n < 0)
                rc = (int)n;
            if (n <= 0)
                break;
            for (int32_t v = 0; v < nv1; v++)
                checked[v] |= moved[v];
        }
        res->seconds[j + 1] = now() - t0;
        if (rc)
            break;
        /* Targets become the next level's reconstruction. */
        for (int32_t v = 0; v < nv1; v++)
            to_lattice(&lat, target + 3 * (int64_t)v, sr->pos[j + 1] + 3 * (int64_t)v);
        wss_sr_triangles(sr, j + 1, tri);
        const int64_t nf1 = sr->nf[j + 1];
        /* Independent checks of the targets. */
        double off = 0.0, emax = 0.0;
        for (int32_t v = 0; v < nv1; v++) {
            WssSurfaceHit h;
            wss_surface_closest(s, target + 3 * (int64_t)v, INFINITY, NULL, &h);
            /* The check may leave a vertex off the surface (towards its
             * prediction); the remesher's own targets are on it. */
            if (checked[v])
                res->checked[j + 1]++;
            else
                off = fmax(off, h.dist);
        }
        int64_t out_flips = 0, cl_flips = 0;
        for (int64_t t = 0; t < nf1; t++) {
            const double *a = target + 3 * (int64_t)tri[3 * t], *b = target + 3 * (int64_t)tri[3 * t + 1];
            const double *c = target + 3 * (int64_t)tri[3 * t + 2];
            double u[3], w[3], n[3], g[3];
            for (int k = 0; k < 3; k++)
                u[k] = b[k] - a[k], w[k] = c[k] - a[k], g[k] = (a[k] + b[k] + c[k]) / 3.0;
            emax = fmax(emax, fmax(dist3(a, b), fmax(dist3(b, c), dist3(c, a))));
            n[0] = u[1] * w[2] - u[2] * w[1];
            n[1] = u[2] * w[0] - u[0] * w[2];
            n[2] = u[0] * w[1] - u[1] * w[0];
            if (convex_center) {
                double ac[3];
                for (int k = 0; k < 3; k++)
                    ac[k] = a[k] - convex_center[k];
                out_flips += !(dot3(n, ac) > 0.0);
            }
            WssSurfaceHit h;
            wss_surface_closest(s, g, INFINITY, NULL, &h);
            cl_flips += !(dot3(n, fn + 3 * (int64_t)h.face) > 0.0);
        }
        if (box) {
            /* Parents on one edge of the box (two faces in common): the new
             * vertex must be on that edge too, not on one face beside it. */
            double lo[3], hi[3];
            wss_mesh_bounds(orig, lo, hi);
            for (int32_t v = sr->nv[j]; v < nv1; v++) {
                int32_t ab[2];
                wss_sr_parent_edge(sr, j, v, ab);
                const unsigned both = box_sides(target + 3 * (int64_t)ab[0], lo, hi) &
                                      box_sides(target + 3 * (int64_t)ab[1], lo, hi);
                if (popcount6(both) < 2 || checked[v])
                    continue;
                res->crease_pairs[j + 1]++;
                const int miss = (box_sides(target + 3 * (int64_t)v, lo, hi) & both) != both;
                res->crease_misses[j + 1] += miss;
            }
        }
        res->off_surface[j + 1] = off;
        res->outward_flips[j + 1] = out_flips;
        res->closest_flips[j + 1] = cl_flips;
        res->max_edge[j + 1] = emax;
        if (keep_meshes && nf1 <= INT32_MAX) {
            WssMesh *fm = &res->final[j + 1];
            if (wss_mesh_alloc(fm, nv1, (int32_t)nf1) == 0) {
                memcpy(fm->pos, target, 3 * (size_t)nv1 * sizeof(double));
                memcpy(fm->tri, tri, 3 * (size_t)nf1 * sizeof(int32_t));
            }
        }
        memcpy(prev, target, 3 * (size_t)nv1 * sizeof(double));
        memcpy(pface, face, (size_t)nv1 * sizeof(int32_t));
    }
    free(q), free(pred), free(normal), free(prev), free(target);
    free(pface), free(face), free(frames), free(tri), free(pos), free(moved), free(checked);
    wss_sr_free(sr);
    wss_surface_free(s);
    return rc;
}

static void print_levels(const char *name, const LoopResult *r)
{
    for (int j = 1; j <= r->levels; j++) {
        const WssRemeshLevelStats *st = &r->st[j];
        printf("%s L%d: samples %lld hits %lld fallbacks %lld boundary %lld creases %lld wrong-sheet %lld "
               "folds %lld repaired %lld (passes %d) left %lld | flips: before check %lld, closest %lld outward %lld | "
               "off-surface %.1e | max/rms %.3g/%.3g | %.3f s\n",
               name, j, (long long)st->samples, (long long)st->ray_hits, (long long)st->fallbacks,
               (long long)st->boundary, (long long)st->creases, (long long)st->wrong_sheet, (long long)st->folds,
               (long long)st->repaired, st->passes, (long long)st->folds_left,
               (long long)r->flips_before[j], (long long)r->closest_flips[j], (long long)r->outward_flips[j], r->off_surface[j],
               st->max_dist, st->rms_dist, r->seconds[j]);
    }
}

/* Shared checks of a closed-loop run on a procedural shape. */
static void check_loop(const char *name, const WssMesh *orig, const LoopResult *r, int convex, int smooth)
{
    double lo[3], hi[3];
    wss_mesh_bounds(orig, lo, hi);
    const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                             (hi[2] - lo[2]) * (hi[2] - lo[2]));
    for (int j = 1; j <= r->levels; j++) {
        const WssRemeshLevelStats *st = &r->st[j];
        CHECK(st->ray_hits + st->fallbacks + st->boundary + st->creases == st->samples,
              "%s L%d: hits %lld + fallbacks %lld + boundary %lld + creases %lld != samples %lld", name, j,
              (long long)st->ray_hits, (long long)st->fallbacks, (long long)st->boundary,
              (long long)st->creases, (long long)st->samples);
        CHECK(r->off_surface[j] <= 1e-12 * diag, "%s L%d: a target is %g off the surface", name, j,
              r->off_surface[j]);
        /* On smooth shapes nothing may fold. Across sharp creases, slivers
         * standing almost square to both faces remain (see the report). */
        /* After the check nothing faces away from the surface, creases and
         * thin parts included. */
        CHECK(r->closest_flips[j] == 0, "%s L%d: %lld triangles face away from the surface", name, j,
              (long long)r->closest_flips[j]);
        if (smooth) {
            CHECK(st->folds_left == 0, "%s L%d: %lld folded triangles left", name, j,
                  (long long)st->folds_left);
            if (convex)
                CHECK(r->outward_flips[j] == 0, "%s L%d: %lld triangles face inwards", name, j,
                      (long long)r->outward_flips[j]);
        }
        /* Every sampled point of a target triangle is within its longest
         * edge of a vertex, and the vertices are on the surface; the other
         * way, a hole or fold would leave original points far away. */
        if (r->final[j].nf) {
            WssDistance d;
            char err[200];
            int rc = wss_distance(orig, &r->final[j], 200000, &d, err, sizeof err);
            CHECK(rc == 0, "distance: %s", err);
            CHECK(d.hausdorff <= r->max_edge[j], "%s L%d: Hausdorff %g above the longest edge %g", name, j,
                  d.hausdorff, r->max_edge[j]);
            printf("%s L%d: PSNR %.1f dB, Hausdorff %.3g (longest edge %.3g)\n", name, j, d.psnr, d.hausdorff,
                   r->max_edge[j]);
        }
    }
}

static void run_shape(const char *name, WssMesh *orig, int32_t base_faces, int levels, int convex,
                      int smooth, int box)
{
    WssMesh base = {0};
    char err[256];
    int rc = wss_decimate(orig, base_faces, &base, err, sizeof err);
    CHECK(rc == 0, "%s decimate: %s", name, err);
    if (rc)
        return;
    double lo[3], hi[3], center[3];
    wss_mesh_bounds(orig, lo, hi);
    for (int k = 0; k < 3; k++)
        center[k] = 0.5 * (lo[k] + hi[k]);
    LoopResult r;
    rc = closed_loop(orig, &base, levels, convex ? center : NULL, box, 1, &r);
    CHECK(rc == 0, "%s closed loop: %s", name, wss_strerror(rc));
    printf("%s: %d faces, base %d\n", name, orig->nf, base.nf);
    if (!rc) {
        print_levels(name, &r);
        check_loop(name, orig, &r, convex, smooth);
        for (int j = 1; box && j <= levels; j++) {
            printf("%s L%d: %lld new vertices between parents on one edge, %lld off it\n", name, j,
                   (long long)r.crease_pairs[j], (long long)r.crease_misses[j]);
            /* Snapping puts them all on it; only the fold repair, which
             * runs after, may move one off. */
            CHECK(r.crease_misses[j] <= r.st[j].repaired, "%s L%d: %lld new vertices left the edge of their parents",
                  name, j, (long long)r.crease_misses[j]);
        }
        int64_t pairs = 0;
        for (int j = 1; j <= levels; j++)
            pairs += r.crease_pairs[j];
        CHECK(!box || pairs > 0, "%s: no parents on box edges", name);
    }
    loop_result_free(&r);
    wss_mesh_free(&base);
}

static void test_shapes(void)
{
    WssMesh m;
    if (wss_shape_make(WSS_SHAPE_SPHERE, 5120, &m) == 0) {
        run_shape("sphere", &m, 100, 4, 1, 1, 0);
        wss_mesh_free(&m);
    }
    /* A thin slab: 2 x 2 x 0.08, thinner than the base edges, so every
     * normal line through the top also meets the bottom. */
    if (wss_shape_make(WSS_SHAPE_BOX, 2400, &m) == 0) {
        for (int32_t v = 0; v < m.nv; v++)
            m.pos[3 * v + 2] *= 0.04;
        run_shape("slab", &m, 100, 4, 1, 0, 1);
        wss_mesh_free(&m);
    }
    if (wss_shape_make(WSS_SHAPE_BOX, 2400, &m) == 0) {
        run_shape("box", &m, 100, 4, 1, 0, 1);
        wss_mesh_free(&m);
    }
    if (wss_shape_make(WSS_SHAPE_TORUS, 4000, &m) == 0) {
        run_shape("torus", &m, 200, 3, 0, 1, 0);
        wss_mesh_free(&m);
    }
    if (wss_shape_make(WSS_SHAPE_DISK, 2000, &m) == 0) {
        run_shape("disk", &m, 100, 3, 0, 1, 0);
        wss_mesh_free(&m);
    }
}

/* ------------------------------------------------- real meshes */

static int measure(const char *path, int32_t base_faces, int levels, int strict, const char *dump)
{
    WssMesh orig = {0}, base = {0};
    char err[512];
    int rc = wss_mesh_read(path, &orig, err, sizeof err);
    if (rc) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    const char *name = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    double t0 = now();
    rc = wss_decimate(&orig, base_faces, &base, err, sizeof err);
    const double tdec = now() - t0;
    CHECK(rc == 0, "%s decimate: %s", name, err);
    if (rc) {
        wss_mesh_free(&orig);
        return 1;
    }
    LoopResult r;
    t0 = now();
    rc = closed_loop(&orig, &base, levels, NULL, 0, 1, &r);
    CHECK(rc == 0, "%s closed loop: %s", name, wss_strerror(rc));
    double total = 0.0;
    for (int j = 1; j <= levels; j++)
        total += r.seconds[j];
    printf("%s: %d faces, base %d (decimation %.2f s), remesh %.3f s over %d levels\n", name, orig.nf,
           base.nf, tdec, total, levels);
    if (!rc) {
        print_levels(name, &r);
        for (int j = 1; j <= levels; j++) {
            WssDistance d;
            if (dump) {
                char out[4200];
                snprintf(out, sizeof out, "%s%d.off", dump, j);
                if (wss_mesh_write(out, &r.final[j], err, sizeof err))
                    fprintf(stderr, "%s\n", err);
            }
            if (wss_distance(&orig, &r.final[j], 0, &d, err, sizeof err) == 0)
                printf("%s L%d: PSNR %.2f dB (rms %.3g, Hausdorff %.3g, diag %.4g)\n", name, j, d.psnr, d.rms,
                       d.hausdorff, d.diag);
        }
        double lo[3], hi[3];
        wss_mesh_bounds(&orig, lo, hi);
        const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                 (hi[2] - lo[2]) * (hi[2] - lo[2]));
        for (int j = 1; j <= levels && strict; j++) {
            CHECK(r.off_surface[j] <= 1e-12 * diag, "%s L%d: a target is %g off the surface", name, j,
                  r.off_surface[j]);
            CHECK(r.closest_flips[j] == 0, "%s L%d: %lld triangles face away from the surface", name, j,
                  (long long)r.closest_flips[j]);
        }
    }
    loop_result_free(&r);
    wss_mesh_free(&base);
    wss_mesh_free(&orig);
    return 0;
}

/* ------------------------------------------------- decoded outputs */

/* Triangles of `dec` that face away from `orig`: the normal of each triangle
 * against the normal of the original face holding its centroid's closest
 * point (zero area counts as flipped). Independent of the remesher's test. */
static int64_t count_flips(const WssSurface *orig, const WssMesh *dec)
{
    const double *fn = wss_surface_normals(orig);
    int64_t flips = 0;
    for (int32_t t = 0; t < dec->nf; t++) {
        const double *a = dec->pos + 3 * (int64_t)dec->tri[3 * t];
        const double *b = dec->pos + 3 * (int64_t)dec->tri[3 * t + 1];
        const double *c = dec->pos + 3 * (int64_t)dec->tri[3 * t + 2];
        double u[3], w[3], n[3], g[3];
        for (int k = 0; k < 3; k++)
            u[k] = b[k] - a[k], w[k] = c[k] - a[k], g[k] = (a[k] + b[k] + c[k]) / 3.0;
        n[0] = u[1] * w[2] - u[2] * w[1];
        n[1] = u[2] * w[0] - u[0] * w[2];
        n[2] = u[0] * w[1] - u[1] * w[0];
        WssSurfaceHit h;
        if (wss_surface_closest(orig, g, INFINITY, NULL, &h) != 1 || !(dot3(n, fn + 3 * (int64_t)h.face) > 0.0)) {
            flips++;
            if (getenv("WSS_FLIP_LIST"))
                printf("flip %d at %.4f %.4f %.4f: centroid %.2g off, edge %.2g, cos %.3f\n", t, g[0], g[1],
                       g[2], h.dist, sqrt(fmax(dot3(u, u), dot3(w, w))),
                       dot3(n, fn + 3 * (int64_t)h.face) / sqrt(dot3(n, n)));
        }
    }
    return flips;
}

/* `test_remesh --compare ORIGINAL DECODED [FAR.off [FRACTION]]`: flipped
 * triangles of DECODED, and the original faces whose farthest corner or
 * centroid is more than FRACTION (default 0.005) of the diagonal from
 * DECODED, written as a mesh to look at. */
static int compare(int argc, char **argv)
{
    WssMesh a = {0}, b = {0};
    char err[512];
    if (wss_mesh_read(argv[0], &a, err, sizeof err) || wss_mesh_read(argv[1], &b, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    WssSurface *sa = NULL, *sb = NULL;
    if (wss_surface_create(&a, &sa) || wss_surface_create(&b, &sb)) {
        fprintf(stderr, "cannot build the surfaces\n");
        return 1;
    }
    const int64_t flips = count_flips(sa, &b);
    const double diag = wss_surface_diag(sa);
    const double frac = argc > 3 ? atof(argv[3]) : 0.005;
    WssMesh far = {0};
    int32_t nfar = 0;
    uint8_t *is_far = calloc((size_t)a.nf, 1);
    for (int32_t f = 0; f < a.nf; f++) {
        double g[3] = {0, 0, 0}, worst = 0.0;
        for (int k = 0; k < 3; k++) {
            const double *p = a.pos + 3 * (int64_t)a.tri[3 * f + k];
            WssSurfaceHit h;
            wss_surface_closest(sb, p, INFINITY, NULL, &h);
            worst = fmax(worst, h.dist);
            for (int d = 0; d < 3; d++)
                g[d] += p[d] / 3.0;
        }
        WssSurfaceHit h;
        wss_surface_closest(sb, g, INFINITY, NULL, &h);
        worst = fmax(worst, h.dist);
        if (worst > frac * diag)
            is_far[f] = 1, nfar++;
    }
    printf("%s: %lld of %d triangles flipped; %d of %d original faces farther than %.4g of the diagonal\n",
           argv[1], (long long)flips, b.nf, nfar, a.nf, frac);
    if (argc > 2 && nfar > 0 && wss_mesh_alloc(&far, a.nv, nfar) == 0) {
        memcpy(far.pos, a.pos, 3 * (size_t)a.nv * sizeof(double));
        int32_t n = 0;
        for (int32_t f = 0; f < a.nf; f++)
            if (is_far[f])
                memcpy(far.tri + 3 * (int64_t)n++, a.tri + 3 * (int64_t)f, 3 * sizeof(int32_t));
        wss_mesh_compact(&far);
        if (wss_mesh_write(argv[2], &far, err, sizeof err))
            fprintf(stderr, "%s\n", err);
        wss_mesh_free(&far);
    }
    free(is_far);
    wss_surface_free(sa);
    wss_surface_free(sb);
    wss_mesh_free(&a);
    wss_mesh_free(&b);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 2 && !strcmp(argv[1], "--compare"))
        return compare(argc - 2, argv + 2);
    if (argc > 1) {
        const int32_t base = argc > 2 ? atoi(argv[2]) : 500;
        const int levels = argc > 3 ? atoi(argv[3]) : 4;
        measure(argv[1], base, levels, 0, argc > 4 ? argv[4] : NULL);
        return failures ? 1 : 0;
    }
    WssMesh probe;
    make_cuboid(&probe, (const double[3]){0, 0, 0}, (const double[3]){1, 1, 1});
    WssSurface *s = NULL;
    const int rc = wss_surface_create(&probe, &s);
    wss_surface_free(s);
    wss_mesh_free(&probe);
    if (rc == WSS_ERR_UNSUPPORTED) {
        printf("built without Embree: surface queries and remeshing are unavailable\n");
        return WSS_TEST_SKIP;
    }
    test_cube();
    test_slab_queries();
    test_icosphere();
    test_shapes();
    char path[4096];
    if (!wss_testdata_left_out("bunny00.off")) {
        if (wss_testdata_mesh("bunny00.off", path, sizeof path) == 0)
            measure(path, 500, 4, 1, NULL);
        else
            printf("bunny00.off not found (run tools/fetch-meshes.sh): real-mesh part skipped\n");
    }
    if (failures)
        fprintf(stderr, "%d failure(s)\n", failures);
    return failures ? 1 : 0;
}
