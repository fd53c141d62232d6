/* Procedural shapes: validity, topology (Euler characteristic, boundary loops),
 * orientation (signed volume), size, determinism. The counts are recomputed
 * here independently of the validator's code. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_codec.h"

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static int32_t find(int32_t *p, int32_t x)
{
    while (p[x] != x)
        x = p[x] = p[p[x]];
    return x;
}

typedef struct {
    int64_t edges, boundary_edges, boundary_loops;
} Topo;

/* Undirected edges by sorting, boundary edges (one face), and the boundary's
 * connected components (each a loop on a manifold with boundary). */
static Topo topology(const WssMesh *m)
{
    Topo t = {0, 0, 0};
    size_t n = 3 * (size_t)m->nf;
    uint64_t *e = malloc(n * sizeof *e);
    int32_t *parent = malloc((size_t)m->nv * sizeof *parent);
    char *on_boundary = calloc((size_t)m->nv, 1);
    for (size_t c = 0; c < n; c++) {
        uint64_t a = (uint32_t)m->tri[c], b = (uint32_t)m->tri[c - c % 3 + (c + 1) % 3];
        e[c] = a < b ? a << 32 | b : b << 32 | a;
    }
    qsort(e, n, sizeof *e, cmp_u64);
    for (int32_t v = 0; v < m->nv; v++)
        parent[v] = v;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && e[j] == e[i])
            j++;
        t.edges++;
        if (j - i == 1) {
            int32_t a = (int32_t)(e[i] >> 32), b = (int32_t)(e[i] & 0xffffffffu);
            t.boundary_edges++;
            on_boundary[a] = on_boundary[b] = 1;
            parent[find(parent, a)] = find(parent, b);
        }
        i = j;
    }
    for (int32_t v = 0; v < m->nv; v++)
        if (on_boundary[v] && find(parent, v) == v)
            t.boundary_loops++;
    free(e);
    free(parent);
    free(on_boundary);
    return t;
}

static double signed_volume(const WssMesh *m)
{
    double vol = 0.0;
    for (int32_t f = 0; f < m->nf; f++) {
        const double *a = m->pos + 3 * m->tri[3 * f], *b = m->pos + 3 * m->tri[3 * f + 1],
                     *c = m->pos + 3 * m->tri[3 * f + 2];
        vol += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
               a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return vol / 6.0;
}

int main(void)
{
    /* genus and number of boundary loops of each shape */
    static const int genus[WSS_SHAPE_COUNT] = {0, 1, 0, 0, 3};
    static const int loops[WSS_SHAPE_COUNT] = {0, 0, 0, 1, 0};
    static const int requests[] = {200, 1000, 5000, 30000};

    for (int s = 0; s < WSS_SHAPE_COUNT; s++) {
        const char *name = wss_shape_name((WssShape)s);
        CHECK(name && wss_shape_from_name(name) == s, "shape %d name", s);
        for (size_t q = 0; q < sizeof requests / sizeof *requests; q++) {
            int want = requests[q];
            WssMesh m, again;
            int r = wss_shape_make((WssShape)s, want, &m);
            CHECK(r == 0, "%s %d: %s", name, want, wss_strerror(r));
            if (r != 0)
                continue;
            char err[256];
            r = wss_mesh_validate(&m, name, err, sizeof err);
            CHECK(r == 0, "%s %d: %s", name, want, err);
            CHECK(m.nf >= want / 2 && m.nf <= 2 * want, "%s: %d faces for %d", name, m.nf, want);

            Topo t = topology(&m);
            int64_t chi = (int64_t)m.nv - t.edges + m.nf;
            CHECK(chi == 2 - 2 * genus[s] - loops[s], "%s %d: V-E+F = %lld", name, want,
                  (long long)chi);
            CHECK(t.boundary_loops == loops[s], "%s: %lld boundary loops", name,
                  (long long)t.boundary_loops);
            CHECK((t.boundary_edges == 0) == (loops[s] == 0), "%s: %lld boundary edges", name,
                  (long long)t.boundary_edges);

            if (loops[s] == 0) {
                CHECK(signed_volume(&m) > 0, "%s: signed volume %g", name, signed_volume(&m));
            } else {
                /* The disk lies in z = 0 facing +z, its rim on the unit circle. */
                for (int32_t f = 0; f < m.nf; f++) {
                    const double *a = m.pos + 3 * m.tri[3 * f], *b = m.pos + 3 * m.tri[3 * f + 1],
                                 *c = m.pos + 3 * m.tri[3 * f + 2];
                    double nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                    CHECK(nz > 0, "disk face %d faces -z", f);
                }
                double rmax = 0;
                for (int32_t v = 0; v < m.nv; v++)
                    rmax = fmax(rmax, hypot(m.pos[3 * v], m.pos[3 * v + 1]));
                CHECK(fabs(rmax - 1.0) < 1e-12, "disk radius %.17g", rmax);
            }
            if (s == WSS_SHAPE_SPHERE)
                for (int32_t v = 0; v < m.nv; v++) {
                    const double *p = m.pos + 3 * v;
                    double len = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                    CHECK(fabs(len - 1.0) < 1e-12, "sphere vertex %d at radius %.17g", v, len);
                }
            if (s == WSS_SHAPE_BOX)
                for (int32_t v = 0; v < m.nv; v++) {
                    const double *p = m.pos + 3 * v;
                    double mx = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
                    CHECK(mx == 1.0, "box vertex %d off the cube surface", v);
                }

            /* Every vertex is used, and the same request builds the same mesh. */
            int32_t nv = m.nv;
            CHECK(wss_mesh_compact(&m) == 0 && m.nv == nv, "%s: unreferenced vertices", name);
            CHECK(wss_shape_make((WssShape)s, want, &again) == 0, "%s: second build", name);
            CHECK(again.nv == m.nv && again.nf == m.nf &&
                      memcmp(again.pos, m.pos, (size_t)m.nv * 3 * sizeof *m.pos) == 0 &&
                      memcmp(again.tri, m.tri, (size_t)m.nf * 3 * sizeof *m.tri) == 0,
                  "%s: not deterministic", name);
            wss_mesh_free(&again);
            wss_mesh_free(&m);
        }
    }
    WssMesh m;
    CHECK(wss_shape_make(WSS_SHAPE_COUNT, 100, &m) == WSS_ERR_INVAL, "unknown shape");
    CHECK(wss_shape_from_name("teapot") == -1 && wss_shape_name(WSS_SHAPE_COUNT) == NULL,
          "unknown name");
    if (failures)
        fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
