/* Conformance of the integer Loop synthesis with OpenSubdiv's Far Loop
 * refinement: every vertex of levels 1..5 and the limit positions of level 5
 * within max(2 lattice units, 1e-6 of the diagonal). Vertex correspondence is
 * built exactly, level by level, through FindEdge / GetEdgeChildVertex and
 * GetVertexChildVertex, never by nearest neighbour. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "osd_ref.h"
#include "testdata.h"
#include "wss_codec.h"

#define LEVELS 5

static int failures;

/* Largest distance (in lattice units) between ours and OpenSubdiv's. */
static double deviation(const int32_t *ours, const double *ref, const int32_t *map, int32_t nv,
                        const WssLattice *lat)
{
    double worst = 0.0;
    for (int32_t v = 0; v < nv; v++) {
        double p[3], d2 = 0.0;
        wss_lattice_point(lat, ours + 3 * (int64_t)v, p);
        for (int k = 0; k < 3; k++) {
            const double d = (p[k] - ref[3 * (int64_t)map[v] + k]) / lat->step;
            d2 += d * d;
        }
        worst = fmax(worst, sqrt(d2));
    }
    return worst;
}

static void check_mesh(const char *name, const WssMesh *m)
{
    char err[256] = "";
    WssLattice lat;
    WssSemiRegular *sr = NULL;
    if (wss_lattice_fit(m, 16, &lat) ||
        wss_sr_create(m->tri, m->nf, m->nv, LEVELS, &sr, err, sizeof err)) {
        printf("FAIL %s: cannot build the semi-regular mesh: %s\n", name, err);
        failures++;
        return;
    }
    int32_t *q = malloc(3 * (size_t)m->nv * sizeof *q);
    double *base = malloc(3 * (size_t)m->nv * sizeof *base);
    for (int32_t v = 0; v < m->nv; v++) {
        wss_lattice_quantise(&lat, m->pos + 3 * v, q + 3 * v);
        wss_lattice_point(&lat, q + 3 * v, base + 3 * v);
    }
    wss_sr_set_base(sr, q);
    for (int j = 0; j < LEVELS; j++)
        wss_loop_predict(sr, j);
    WssOsdRef *osd = wss_osd_refine(m->tri, m->nf, m->nv, base, LEVELS);
    if (!osd) {
        printf("FAIL %s: OpenSubdiv refused the mesh\n", name);
        failures++;
        goto out;
    }
    double diag = 0.0;
    {
        double lo[3], hi[3];
        wss_mesh_bounds(m, lo, hi);
        for (int k = 0; k < 3; k++)
            diag += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        diag = sqrt(diag);
    }
    const double tol = fmax(2.0, 1e-6 * diag / lat.step);
    int32_t *map = malloc((size_t)m->nv * sizeof *map);
    for (int32_t v = 0; v < m->nv; v++)
        map[v] = v;
    printf("%-10s base %5d faces  deviation in lattice units (tolerance %.2f):", name, m->nf, tol);
    for (int j = 0; j < LEVELS; j++) {
        int32_t *next = malloc((size_t)sr->nv[j + 1] * sizeof *next);
        uint8_t *hit = calloc((size_t)sr->nv[j + 1], 1);
        int bad_map = wss_osd_vertex_count(osd, j + 1) != sr->nv[j + 1];
        for (int32_t v = 0; v < sr->nv[j]; v++)
            next[v] = wss_osd_vertex_child(osd, j, map[v]);
        for (int32_t id = sr->nv[j]; id < sr->nv[j + 1]; id++) {
            int32_t ab[2];
            wss_sr_parent_edge(sr, j, id, ab);
            next[id] = wss_osd_edge_child(osd, j, map[ab[0]], map[ab[1]]);
        }
        for (int32_t v = 0; v < sr->nv[j + 1] && !bad_map; v++) {
            if (next[v] < 0 || next[v] >= sr->nv[j + 1] || hit[next[v]])
                bad_map = 1;
            else
                hit[next[v]] = 1;
        }
        free(hit);
        free(map);
        map = next;
        if (bad_map) {
            printf("\nFAIL %s: level %d: the vertex correspondence is not a bijection\n", name, j + 1);
            failures++;
            break;
        }
        const double d = deviation(sr->pos[j + 1], wss_osd_positions(osd, j + 1), map, sr->nv[j + 1], &lat);
        printf(" L%d %.3f", j + 1, d);
        if (!(d <= tol)) {
            printf("\nFAIL %s: level %d deviates by %.3f lattice units\n", name, j + 1, d);
            failures++;
        }
        if (j + 1 == LEVELS) {
            const int32_t nv = sr->nv[LEVELS];
            int32_t *lim = malloc(3 * (size_t)nv * sizeof *lim);
            double *ref = malloc(3 * (size_t)nv * sizeof *ref);
            wss_loop_limit(sr, LEVELS, lim, NULL);
            if (wss_osd_limit(osd, ref) == 0) {
                const double dl = deviation(lim, ref, map, nv, &lat);
                printf(" limit %.3f", dl);
                if (!(dl <= tol)) {
                    printf("\nFAIL %s: limit positions deviate by %.3f lattice units\n", name, dl);
                    failures++;
                }
            } else {
                printf("\nFAIL %s: OpenSubdiv's limit evaluation failed\n", name);
                failures++;
            }
            free(lim);
            free(ref);
        }
    }
    printf("\n");
    free(map);
    wss_osd_free(osd);
out:
    free(q);
    free(base);
    wss_sr_free(sr);
}

int main(void)
{
    for (int s = 0; s < WSS_SHAPE_COUNT; s++) {
        WssMesh m = {0};
        if (wss_shape_make((WssShape)s, 400, &m) == 0)
            check_mesh(wss_shape_name((WssShape)s), &m);
        else
            failures++;
        wss_mesh_free(&m);
    }
    /* Decimated bases of real meshes: irregular valences, boundaries, creases. */
    static const struct { const char *file; int faces; } real[] = {
        {"bunny00.off", 500}, {"elephant.off", 400}, {"homer.off", 400},
        {"fandisk.off", 400}, {"knot1.off", 500},
    };
    int have = 0;
    for (size_t i = 0; i < sizeof real / sizeof real[0]; i++) {
        char path[4096], err[512] = "";
        WssMesh in = {0}, base = {0};
        if (wss_testdata_left_out(real[i].file) || wss_testdata_mesh(real[i].file, path, sizeof path) != 0)
            continue;
        have++;
        int rc = wss_mesh_read(path, &in, err, sizeof err);
        if (!rc)
            rc = wss_decimate(&in, real[i].faces, &base, err, sizeof err);
        if (rc) {
            printf("FAIL %s: %s\n", real[i].file, err);
            failures++;
        } else {
            check_mesh(real[i].file, &base);
        }
        wss_mesh_free(&in);
        wss_mesh_free(&base);
    }
    if (!have)
        printf("note: real meshes not found (run tools/fetch-meshes.sh); checked shapes only\n");
    printf("%s\n", failures ? "FAILED" : "all within tolerance");
    return failures != 0;
}
