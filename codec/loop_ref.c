/* Loop synthesis, plain reference kernel: the same spec rules (Loop 1987,
 * conformance/SPEC.md "Loop prediction") computed from nothing but level j's
 * triangle list and the lattice addressing, with generic adjacency and the
 * Q30 weights everywhere. Slow and simple on purpose: it checks the fast
 * kernel's stencil tables and dyadic shortcuts. */
#include <stdlib.h>
#include <string.h>

#include "sr_internal.h"

typedef struct RefEdge {
    uint64_t key;     /* lower << 32 | higher */
    int32_t opp;      /* vertex opposite the edge in one face */
} RefEdge;

static int cmp_edge(const void *pa, const void *pb)
{
    const RefEdge *a = pa, *b = pb;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return (a->opp > b->opp) - (a->opp < b->opp);
}

static uint64_t edge_key(int32_t a, int32_t b)
{
    return a < b ? ((uint64_t)(uint32_t)a << 32 | (uint32_t)b)
                 : ((uint64_t)(uint32_t)b << 32 | (uint32_t)a);
}

/* Index of the first half-edge with that key, or -1. */
static int64_t find_edge(const RefEdge *e, int64_t n, uint64_t key)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (e[mid].key < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && e[lo].key == key ? lo : -1;
}

/* Odd rule for the new vertex that splits edge (a, b) of level j. */
static void odd_ref(const RefEdge *e, int64_t ne, const int32_t *p, int32_t a, int32_t b, int32_t *q)
{
    const int64_t h = find_edge(e, ne, edge_key(a, b));
    const int two = h >= 0 && h + 1 < ne && e[h + 1].key == e[h].key;
    for (int k = 0; k < 3; k++) {
        int64_t x;
        if (two) {
            x = 3 * (WSS_Q30_ONE / 8) * ((int64_t)p[3 * (int64_t)a + k] + p[3 * (int64_t)b + k]) +
                (WSS_Q30_ONE / 8) * ((int64_t)p[3 * (int64_t)e[h].opp + k] + p[3 * (int64_t)e[h + 1].opp + k]);
        } else {
            x = (WSS_Q30_ONE / 2) * ((int64_t)p[3 * (int64_t)a + k] + p[3 * (int64_t)b + k]);
        }
        q[k] = (int32_t)wss_round_shift(x, 30);
    }
}

int wss_loop_predict_ref(WssSemiRegular *sr, int j)
{
    if (!sr || j < 0 || j >= sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    sr->pos[j + 1] = sr->topo->pos_arena + sr->topo->pos_offset[j + 1];
    const int64_t nf = sr->nf[j], nv = sr->nv[j], nh = 3 * nf;
    const int32_t *p = sr->pos[j];
    int32_t *q = sr->pos[j + 1];
    int32_t *tri = malloc((size_t)nh * sizeof(int32_t));
    RefEdge *e = malloc((size_t)nh * sizeof(RefEdge));
    int32_t *valence = calloc((size_t)nv, sizeof(int32_t));
    int32_t *nbound = calloc((size_t)nv, sizeof(int32_t));
    int64_t *sum = calloc(3 * (size_t)nv, sizeof(int64_t));
    int64_t *bsum = calloc(3 * (size_t)nv, sizeof(int64_t));
    int rc = 0;
    if (!tri || !e || !valence || !nbound || !sum || !bsum) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    wss_sr_triangles(sr, j, tri);
    for (int64_t h = 0; h < nh; h++) {
        const int64_t f = h / 3, k = h % 3;
        e[h].key = edge_key(tri[h], tri[3 * f + (k + 1) % 3]);
        e[h].opp = tri[3 * f + (k + 2) % 3];
    }
    qsort(e, (size_t)nh, sizeof *e, cmp_edge);

    /* Each vertex's neighbour sum, and the sum over boundary neighbours. */
    for (int64_t h = 0; h < nh; h++) {
        if (h > 0 && e[h].key == e[h - 1].key)
            continue;
        const int32_t a = (int32_t)(e[h].key >> 32), b = (int32_t)(e[h].key & 0xffffffffu);
        const int boundary = !(h + 1 < nh && e[h + 1].key == e[h].key);
        valence[a]++, valence[b]++;
        for (int k = 0; k < 3; k++) {
            sum[3 * (int64_t)a + k] += p[3 * (int64_t)b + k];
            sum[3 * (int64_t)b + k] += p[3 * (int64_t)a + k];
            if (boundary) {
                bsum[3 * (int64_t)a + k] += p[3 * (int64_t)b + k];
                bsum[3 * (int64_t)b + k] += p[3 * (int64_t)a + k];
            }
        }
        if (boundary)
            nbound[a]++, nbound[b]++;
    }
    for (int64_t v = 0; v < nv; v++) {
        for (int k = 0; k < 3; k++) {
            const int64_t pv = p[3 * v + k];
            int64_t x;
            if (nbound[v])
                x = (WSS_Q30_ONE / 8) * (bsum[3 * v + k] - 2 * pv);
            else
                x = (int64_t)wss_loop_beta_q30[valence[v]] * (sum[3 * v + k] - valence[v] * pv);
            q[3 * v + k] = (int32_t)(pv + wss_round_shift(x, 30));
        }
    }

    /* New vertices, found through the lattice: the midpoint of two lattice
     * neighbours of level j is an odd point of level j + 1. */
    const int64_t n = (int64_t)1 << j;
    for (int32_t t = 0; t < sr->nbf; t++) {
        for (int64_t v = 0; v < n; v++) {
            for (int64_t u = 0; u < n - v; u++) {
                /* The three edges of the "up" triangle at (u, v). */
                const int64_t ends[3][4] = {{u, v, u + 1, v}, {u, v, u, v + 1}, {u + 1, v, u, v + 1}};
                for (int s = 0; s < 3; s++) {
                    const int32_t a = wss_sr_id(sr, j, t, ends[s][0], ends[s][1]);
                    const int32_t b = wss_sr_id(sr, j, t, ends[s][2], ends[s][3]);
                    const int32_t id = wss_sr_id(sr, j + 1, t, ends[s][0] + ends[s][2],
                                                 ends[s][1] + ends[s][3]);
                    odd_ref(e, nh, p, a, b, q + 3 * (int64_t)id);
                }
            }
        }
    }
done:
    free(tri);
    free(e);
    free(valence);
    free(nbound);
    free(sum);
    free(bsum);
    return rc;
}
