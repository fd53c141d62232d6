/* Loop synthesis on the semi-regular mesh: the fast kernel equals the plain
 * reference bit for bit, the topology is a valid nested refinement, lattice
 * addressing agrees with the triangles, and limit normals face outwards. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_codec.h"

static WssSemiRegular *build(const WssMesh *m, int levels, WssLattice *lat)
{
    char err[256] = "";
    WssSemiRegular *sr = NULL;
    int rc = wss_sr_create(m->tri, m->nf, m->nv, levels, &sr, err, sizeof err);
    CHECK(rc == 0, "wss_sr_create: %s (%s)", wss_strerror(rc), err);
    if (rc)
        return NULL;
    wss_lattice_fit(m, 16, lat);
    int32_t *q = malloc(3 * (size_t)m->nv * sizeof *q);
    for (int32_t v = 0; v < m->nv; v++)
        wss_lattice_quantise(lat, m->pos + 3 * v, q + 3 * v);
    wss_sr_set_base(sr, q);
    free(q);
    return sr;
}

/* Every level: fast == reference; the counts follow V' = V + E, F' = 4F. */
static void test_fast_equals_reference(const WssMesh *m, const char *name, int levels)
{
    WssLattice lat;
    WssSemiRegular *a = build(m, levels, &lat), *b = build(m, levels, &lat);
    if (!a || !b)
        return;
    for (int j = 0; j < levels; j++) {
        CHECK(wss_loop_predict(a, j) == 0, "%s: predict level %d", name, j);
        CHECK(wss_loop_predict_ref(b, j) == 0, "%s: reference level %d", name, j);
        /* Both continue from the fast result so a difference is local. */
        const size_t bytes = 3 * (size_t)a->nv[j + 1] * sizeof(int32_t);
        int64_t diff = 0;
        for (int64_t i = 0; i < 3 * (int64_t)a->nv[j + 1]; i++)
            diff += a->pos[j + 1][i] != b->pos[j + 1][i];
        CHECK(diff == 0, "%s: level %d: %lld coordinates differ between kernels", name, j + 1,
              (long long)diff);
        memcpy(b->pos[j + 1], a->pos[j + 1], bytes);
        const int64_t edges = (int64_t)a->nv[j + 1] - a->nv[j];
        CHECK(a->nf[j + 1] == 4 * a->nf[j], "%s: face count", name);
        /* Euler: V - E + F is the same at every level. */
        const int64_t chi0 = (int64_t)a->nv[0] - a->nbe + a->nf[0];
        CHECK((int64_t)a->nv[j] - edges + a->nf[j] == chi0, "%s: Euler characteristic at level %d",
              name, j);
    }
    wss_sr_free(a);
    wss_sr_free(b);
}

/* Triangles are a closed (or bounded) manifold over all ids, the lattice
 * corners are the base vertices, and each new vertex's parents are joined by
 * an edge of the level before. */
static void test_topology(const WssMesh *m, const char *name, int levels)
{
    WssLattice lat;
    WssSemiRegular *sr = build(m, levels, &lat);
    if (!sr)
        return;
    for (int j = 0; j <= levels; j++) {
        int32_t *tri = malloc(3 * (size_t)sr->nf[j] * sizeof *tri);
        wss_sr_triangles(sr, j, tri);
        WssMesh t = {sr->nv[j], (int32_t)sr->nf[j], calloc(3 * (size_t)sr->nv[j], sizeof(double)), tri};
        /* Positions for validation: the lattice points' barycentric images. */
        for (int32_t f = 0; f < sr->nbf; f++) {
            const int32_t n = 1 << j;
            for (int32_t v = 0; v <= n; v++)
                for (int32_t u = 0; u <= n - v; u++) {
                    const int32_t id = wss_sr_vertex(sr, j, f, u, v);
                    CHECK(id >= 0 && id < sr->nv[j], "%s: lattice id", name);
                    for (int k = 0; k < 3; k++)
                        t.pos[3 * id + k] =
                            ((n - u - v) * m->pos[3 * m->tri[3 * f] + k] +
                             u * m->pos[3 * m->tri[3 * f + 1] + k] + v * m->pos[3 * m->tri[3 * f + 2] + k]) /
                            n;
                }
            CHECK(wss_sr_vertex(sr, j, f, 0, 0) == m->tri[3 * f] &&
                      wss_sr_vertex(sr, j, f, n, 0) == m->tri[3 * f + 1] &&
                      wss_sr_vertex(sr, j, f, 0, n) == m->tri[3 * f + 2],
                  "%s: corners of face %d at level %d", name, f, j);
        }
        char err[256] = "";
        const int rc = wss_mesh_validate(&t, name, err, sizeof err);
        CHECK(rc == 0, "%s: level %d does not validate: %s", name, j, err);
        /* Every id is used. */
        uint8_t *used = calloc((size_t)sr->nv[j], 1);
        for (int64_t i = 0; i < 3 * sr->nf[j]; i++)
            used[tri[i]] = 1;
        int32_t unused = 0;
        for (int32_t v = 0; v < sr->nv[j]; v++)
            unused += !used[v];
        CHECK(unused == 0, "%s: level %d has %d unused vertices", name, j, unused);
        free(used);
        if (j > 0) {
            /* Parents: the midpoint of a lattice edge of level j - 1. */
            for (int32_t id = sr->nv[j - 1]; id < sr->nv[j]; id++) {
                int32_t ab[2];
                CHECK(wss_sr_parent_edge(sr, j - 1, id, ab) == 0, "%s: parent edge", name);
                double d = 0;
                for (int k = 0; k < 3; k++) {
                    const double mid = 0.5 * (t.pos[3 * ab[0] + k] + t.pos[3 * ab[1] + k]);
                    d += fabs(mid - t.pos[3 * id + k]);
                }
                CHECK(d < 1e-9, "%s: vertex %d is not the midpoint of its parents", name, id);
            }
        }
        free(t.pos);
        free(tri);
    }
    wss_sr_free(sr);
}

/* Limit normals face the same way as the faces around them. */
static void test_normals(const WssMesh *m, const char *name, int levels)
{
    WssLattice lat;
    WssSemiRegular *sr = build(m, levels, &lat);
    if (!sr)
        return;
    for (int j = 0; j < levels; j++)
        wss_loop_predict(sr, j);
    const int32_t nv = sr->nv[levels];
    int32_t *lim = malloc(3 * (size_t)nv * sizeof *lim);
    float *nrm = malloc(3 * (size_t)nv * sizeof *nrm);
    double *fn = calloc(3 * (size_t)nv, sizeof *fn);
    int32_t *tri = malloc(3 * (size_t)sr->nf[levels] * sizeof *tri);
    CHECK(wss_loop_limit(sr, levels, lim, nrm) == 0, "%s: limit", name);
    wss_sr_triangles(sr, levels, tri);
    const int32_t *p = sr->pos[levels];
    for (int64_t f = 0; f < sr->nf[levels]; f++) {
        const int32_t *a = p + 3 * tri[3 * f], *b = p + 3 * tri[3 * f + 1], *c = p + 3 * tri[3 * f + 2];
        const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                             e1[0] * e2[1] - e1[1] * e2[0]};
        for (int s = 0; s < 3; s++)
            for (int k = 0; k < 3; k++)
                fn[3 * tri[3 * f + s] + k] += n[k];
    }
    int32_t bad = 0;
    double worst = 1.0;
    for (int32_t v = 0; v < nv; v++) {
        const double l = sqrt(fn[3 * v] * fn[3 * v] + fn[3 * v + 1] * fn[3 * v + 1] +
                              fn[3 * v + 2] * fn[3 * v + 2]);
        const double d = (nrm[3 * v] * fn[3 * v] + nrm[3 * v + 1] * fn[3 * v + 1] +
                          nrm[3 * v + 2] * fn[3 * v + 2]) / (l > 0 ? l : 1);
        worst = d < worst ? d : worst;
        bad += d < 0.5;
    }
    CHECK(bad == 0, "%s: %d limit normals disagree with the faces (worst cosine %.3f)", name, bad,
          worst);
    free(lim);
    free(nrm);
    free(fn);
    free(tri);
    wss_sr_free(sr);
}

/* Bad bases are refused with the right code. */
static void test_errors(void)
{
    char err[256];
    WssSemiRegular *sr = NULL;
    const int32_t three[] = {0, 1, 2, 0, 1, 3, 0, 1, 4}; /* edge (0,1) in three faces */
    CHECK(wss_sr_create(three, 3, 5, 2, &sr, err, sizeof err) == WSS_ERR_NONMANIFOLD_EDGE && !sr,
          "edge with three faces");
    const int32_t same[] = {0, 1, 2, 0, 1, 3}; /* both run 0 -> 1 */
    CHECK(wss_sr_create(same, 2, 4, 2, &sr, err, sizeof err) == WSS_ERR_NONMANIFOLD_EDGE,
          "edge run the same way twice");
    const int32_t bowtie[] = {0, 1, 2, 0, 3, 4};
    CHECK(wss_sr_create(bowtie, 2, 5, 2, &sr, err, sizeof err) == WSS_ERR_NONMANIFOLD_VERTEX,
          "bowtie: %s", err);
    const int32_t unused[] = {0, 1, 2};
    CHECK(wss_sr_create(unused, 1, 4, 1, &sr, err, sizeof err) == WSS_ERR_INVAL, "unused vertex");
    const int32_t range[] = {0, 1, 7};
    CHECK(wss_sr_create(range, 1, 3, 1, &sr, err, sizeof err) == WSS_ERR_INDEX, "index range");
    const int32_t twice[] = {0, 1, 2, 0, 2, 1}; /* a closed "pillow": valence 2 */
    CHECK(wss_sr_create(twice, 2, 3, 1, &sr, err, sizeof err) == WSS_ERR_VALENCE, "valence 2");
    const int32_t one[] = {0, 1, 2};
    CHECK(wss_sr_create(one, 1, 3, WSS_MAX_LEVELS + 1, &sr, err, sizeof err) == WSS_ERR_LIMIT,
          "too many levels");
}

/* A single triangle and a fan around one vertex: boundary rules everywhere. */
static void test_small(void)
{
    double pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3, 0.2, 0.5};
    int32_t tri[] = {0, 1, 2};
    WssMesh m = {3, 1, pos, tri};
    test_fast_equals_reference(&m, "triangle", 5);
    test_topology(&m, "triangle", 4);
    int32_t tet[] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3};
    WssMesh t = {4, 4, pos, tet};
    test_fast_equals_reference(&t, "tetrahedron", 5);
    test_topology(&t, "tetrahedron", 3);
    test_normals(&t, "tetrahedron", 3);
}

int main(void)
{
    test_errors();
    test_small();
    for (int s = 0; s < WSS_SHAPE_COUNT; s++) {
        WssMesh m = {0};
        if (wss_shape_make((WssShape)s, 300, &m) != 0) {
            CHECK(0, "cannot make shape %d", s);
            continue;
        }
        const char *name = wss_shape_name((WssShape)s);
        test_fast_equals_reference(&m, name, 4);
        test_topology(&m, name, 3);
        test_normals(&m, name, 3);
        wss_mesh_free(&m);
    }
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("loop: all checks passed\n");
    return failures != 0;
}
