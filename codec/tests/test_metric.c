/* Tests of wss_distance against analytic distances: a surface against itself,
 * a plane against a parallel plane, nested spheres (bounded by in- and
 * circumradius), a single displaced vertex (Hausdorff = the displacement and
 * RMS from the integral of a linear height over the displaced triangles). */
#include "../../tools/check.h"
#include "wss_codec.h"
#include "../../tools/testdata.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int rel_close(double x, double want, double tol)
{
    return fabs(x - want) <= tol * fabs(want);
}

static void mesh_make(WssMesh *m, int32_t nv, int32_t nf)
{
    m->nv = nv;
    m->nf = nf;
    m->pos = malloc(sizeof(double) * 3 * (size_t)nv);
    m->tri = malloc(sizeof(int32_t) * 3 * (size_t)nf);
    if (!m->pos || !m->tri) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
}

static void mesh_release(WssMesh *m)
{
    free(m->pos);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

/* n x n cells over [0,1]^2 at height z, two triangles per cell, facing +z. */
static void make_grid(WssMesh *m, int n, double z)
{
    mesh_make(m, (n + 1) * (n + 1), 2 * n * n);
    for (int j = 0; j <= n; j++) {
        for (int i = 0; i <= n; i++) {
            double *p = m->pos + 3 * (j * (n + 1) + i);
            p[0] = (double)i / n;
            p[1] = (double)j / n;
            p[2] = z;
        }
    }
    int32_t *t = m->tri;
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) {
            int32_t v00 = j * (n + 1) + i, v10 = v00 + 1, v01 = v00 + n + 1, v11 = v01 + 1;
            *t++ = v00; *t++ = v10; *t++ = v11;
            *t++ = v00; *t++ = v11; *t++ = v01;
        }
    }
}

/* Octahedron with each face split into k^2 triangles, vertices pushed onto the
 * sphere of radius r. Vertices are duplicated along the octahedron's edges
 * (a triangle soup is fine for the metric). */
static void make_sphere(WssMesh *m, int k, double r)
{
    static const double oct[8][3][3] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},   {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}},
        {{-1, 0, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}},
        {{0, -1, 0}, {-1, 0, 0}, {0, 0, -1}}, {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
    };
    int per = (k + 1) * (k + 2) / 2;
    mesh_make(m, 8 * per, 8 * k * k);
    int32_t *t = m->tri;
    for (int f = 0; f < 8; f++) {
        int32_t base = f * per;
        int idx = 0;
        for (int a = 0; a <= k; a++) {
            for (int b = 0; b <= k - a; b++, idx++) {
                double w1 = (double)a / k, w2 = (double)b / k, w0 = 1.0 - w1 - w2;
                double p[3], len = 0.0;
                for (int c = 0; c < 3; c++) {
                    p[c] = w0 * oct[f][0][c] + w1 * oct[f][1][c] + w2 * oct[f][2][c];
                    len += p[c] * p[c];
                }
                len = sqrt(len);
                for (int c = 0; c < 3; c++)
                    m->pos[3 * (base + idx) + c] = r * p[c] / len;
            }
        }
        /* row a starts at index a(2k + 3 - a)/2 */
#define ID(a, b) (base + (a) * (2 * k + 3 - (a)) / 2 + (b))
        for (int a = 0; a < k; a++) {
            for (int b = 0; b < k - a; b++) {
                *t++ = ID(a, b); *t++ = ID(a + 1, b); *t++ = ID(a, b + 1);
                if (b + 1 < k - a) {
                    *t++ = ID(a + 1, b); *t++ = ID(a + 1, b + 1); *t++ = ID(a, b + 1);
                }
            }
        }
#undef ID
    }
    if (t != m->tri + 3 * (size_t)m->nf) {
        fprintf(stderr, "sphere face count mismatch\n");
        exit(1);
    }
}

/* Smallest distance from the origin to a face's plane: the polytope's inradius
 * for a convex mesh around the origin. */
static double inradius(const WssMesh *m)
{
    double best = INFINITY;
    for (int32_t f = 0; f < m->nf; f++) {
        const double *a = m->pos + 3 * m->tri[3 * f], *b = m->pos + 3 * m->tri[3 * f + 1];
        const double *c = m->pos + 3 * m->tri[3 * f + 2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        best = fmin(best, fabs(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / len);
    }
    return best;
}

static double tri_area(const WssMesh *m, int32_t f)
{
    const double *a = m->pos + 3 * m->tri[3 * f], *b = m->pos + 3 * m->tri[3 * f + 1];
    const double *c = m->pos + 3 * m->tri[3 * f + 2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                   u[0] * v[1] - u[1] * v[0]};
    return 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

static int measure(const WssMesh *a, const WssMesh *b, int64_t n, WssDistance *d)
{
    char err[256] = "";
    int ret = wss_distance(a, b, n, d, err, sizeof err);
    if (ret == WSS_ERR_UNSUPPORTED) {
        printf("SKIP: %s\n", err);
        exit(WSS_TEST_SKIP);
    }
    CHECK(ret == 0, "wss_distance: %s (%s)", wss_strerror(ret), err);
    return ret;
}

static void test_self(void)
{
    WssMesh s;
    make_sphere(&s, 24, 1.0);
    WssDistance d;
    if (measure(&s, &s, 200000, &d) == 0) {
        CHECK(d.rms == 0.0 && d.hausdorff == 0.0 && d.mean == 0.0,
              "self distance rms %g hausdorff %g mean %g", d.rms, d.hausdorff, d.mean);
        CHECK(isinf(d.psnr) && d.psnr > 0, "self psnr %g", d.psnr);
        CHECK(rel_close(d.diag, 2.0 * sqrt(3.0), 1e-12), "diag %.17g", d.diag);
    }
    mesh_release(&s);
}

static void test_parallel_planes(void)
{
    const double dz = 0.0125;
    WssMesh a, b;
    make_grid(&a, 17, 0.0);
    make_grid(&b, 17, dz);
    WssDistance d;
    if (measure(&a, &b, 100000, &d) == 0) {
        CHECK(rel_close(d.rms_ab, dz, 1e-9), "rms_ab %.17g", d.rms_ab);
        CHECK(rel_close(d.rms_ba, dz, 1e-9), "rms_ba %.17g", d.rms_ba);
        CHECK(rel_close(d.rms, dz, 1e-9), "rms %.17g", d.rms);
        CHECK(rel_close(d.hausdorff, dz, 1e-9), "hausdorff %.17g", d.hausdorff);
        CHECK(rel_close(d.mean, dz, 1e-9), "mean %.17g", d.mean);
        CHECK(rel_close(d.psnr, 20.0 * log10(sqrt(2.0) / dz), 1e-9), "psnr %g", d.psnr);
    }
    mesh_release(&a);
    mesh_release(&b);
}

/* For convex polytopes around the origin, a point of either surface is at least
 * (inradius of the outer - circumradius of the inner) and at most
 * (circumradius of the outer - inradius of the inner) from the other. */
static void test_spheres(void)
{
    WssMesh a, b;
    make_sphere(&a, 16, 1.0);
    make_sphere(&b, 11, 1.5);
    double ra = inradius(&a), rb = inradius(&b);
    double lo = rb - 1.0, hi = 1.5 - ra;
    WssDistance d;
    if (measure(&a, &b, 300000, &d) == 0) {
        CHECK(d.rms_ab >= lo && d.rms_ab <= hi, "rms_ab %g not in [%g, %g]", d.rms_ab, lo, hi);
        CHECK(d.rms_ba >= lo && d.rms_ba <= hi, "rms_ba %g not in [%g, %g]", d.rms_ba, lo, hi);
        CHECK(d.mean >= lo && d.mean <= hi, "mean %g not in [%g, %g]", d.mean, lo, hi);
        CHECK(d.hausdorff >= d.rms && d.hausdorff <= hi, "hausdorff %g (rms %g, hi %g)",
              d.hausdorff, d.rms, hi);
        CHECK(d.rms == fmax(d.rms_ab, d.rms_ba), "rms is the larger one-sided rms");
        CHECK(d.samples_a == 300000 && d.samples_b == 300000, "samples %lld %lld",
              (long long)d.samples_a, (long long)d.samples_b);
    }
    /* Swapping the arguments swaps the one-sided figures exactly (samples are
     * seeded by the sampled mesh, not by its position in the call). */
    WssDistance e;
    if (measure(&b, &a, 300000, &e) == 0) {
        CHECK(e.rms_ab == d.rms_ba && e.rms_ba == d.rms_ab, "swap: %.17g %.17g vs %.17g %.17g",
              e.rms_ab, e.rms_ba, d.rms_ba, d.rms_ab);
        CHECK(e.hausdorff == d.hausdorff && e.mean == d.mean, "swap hausdorff/mean");
        CHECK(rel_close(e.diag, 3.0 * sqrt(3.0), 1e-12), "diag of the first argument");
    }
    mesh_release(&a);
    mesh_release(&b);
}

static void test_sample_counts(void)
{
    WssMesh a, b;
    make_grid(&a, 9, 0.0);
    make_grid(&b, 40, 0.01);
    WssDistance d;
    if (measure(&a, &b, 12345, &d) == 0)
        CHECK(d.samples_a == 12345 && d.samples_b == 12345, "samples %lld %lld",
              (long long)d.samples_a, (long long)d.samples_b);
    if (measure(&a, &b, 7, &d) == 0)
        CHECK(d.samples_a == 7 && d.samples_b == 7, "samples %lld %lld",
              (long long)d.samples_a, (long long)d.samples_b);
    if (measure(&a, &b, 0, &d) == 0)
        CHECK(d.samples_a == 1000000 && d.samples_b == 1000000, "default samples %lld %lld",
              (long long)d.samples_a, (long long)d.samples_b);
    mesh_release(&a);
    mesh_release(&b);
    make_grid(&a, 300, 0.0); /* 180,000 faces: 10 per face is more than a million */
    make_grid(&b, 5, 0.0);
    if (measure(&a, &b, 0, &d) == 0)
        CHECK(d.samples_a == 1800000 && d.samples_b == 1800000, "default samples %lld %lld",
              (long long)d.samples_a, (long long)d.samples_b);
    mesh_release(&a);
    mesh_release(&b);
}

/* One interior grid vertex raised by h: the raised surface's farthest point
 * from the plane is the apex, at exactly h, and the other way no point is
 * farther than h. Over each raised triangle the height is linear with corner
 * values (h, 0, 0), whose mean square over the triangle is h^2 / 6. */
static void test_moved_vertex(void)
{
    const int n = 10;
    const double h = 0.0625;
    WssMesh a, b;
    make_grid(&a, n, 0.0);
    make_grid(&b, n, 0.0);
    int32_t v = 4 * (n + 1) + 6;
    b.pos[3 * v + 2] = h;
    double raised = 0.0, total = 0.0;
    for (int32_t f = 0; f < b.nf; f++) {
        double ar = tri_area(&b, f);
        total += ar;
        if (b.tri[3 * f] == v || b.tri[3 * f + 1] == v || b.tri[3 * f + 2] == v)
            raised += ar;
    }
    double want_rms_ba = sqrt(h * h / 6.0 * raised / total);
    WssDistance d;
    if (measure(&a, &b, 1000000, &d) == 0) {
        CHECK(rel_close(d.hausdorff, h, 1e-12), "hausdorff %.17g want %.17g", d.hausdorff, h);
        CHECK(rel_close(d.rms_ba, want_rms_ba, 0.02), "rms_ba %.9g want %.9g", d.rms_ba,
              want_rms_ba);
        CHECK(d.rms_ab > 0.0 && d.rms_ab < d.rms_ba, "rms_ab %g rms_ba %g", d.rms_ab, d.rms_ba);
    }
    mesh_release(&a);
    mesh_release(&b);
}

static void test_bad_input(void)
{
    WssMesh a, b;
    make_grid(&a, 3, 0.0);
    make_grid(&b, 3, 0.0);
    WssDistance d;
    char err[256];
    b.tri[5] = b.nv;
    int ret = wss_distance(&a, &b, 100, &d, err, sizeof err);
    CHECK(ret == WSS_ERR_INDEX || ret == WSS_ERR_UNSUPPORTED, "index out of range: %d", ret);
    b.tri[5] = 0;
    b.pos[4] = NAN;
    ret = wss_distance(&a, &b, 100, &d, err, sizeof err);
    CHECK(ret == WSS_ERR_NONFINITE || ret == WSS_ERR_UNSUPPORTED, "nan: %d", ret);
    ret = wss_distance(&a, &a, -1, &d, err, sizeof err);
    CHECK(ret == WSS_ERR_INVAL || ret == WSS_ERR_UNSUPPORTED, "negative samples: %d", ret);
    mesh_release(&a);
    mesh_release(&b);
}

int main(void)
{
    test_self();
    test_parallel_planes();
    test_spheres();
    test_sample_counts();
    test_moved_vertex();
    test_bad_input();
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("metric: all checks passed\n");
    return 0;
}
