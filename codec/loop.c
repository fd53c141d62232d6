/* Loop synthesis, fast kernel: one level of Loop subdivision (Loop 1987) over
 * the precomputed stencils of the semi-regular mesh, in the integer arithmetic
 * of conformance/SPEC.md ("Loop prediction"), plus limit positions and limit
 * normals (masks of Hoppe et al. 1994 as in OpenSubdiv's Sdc Loop scheme).
 * Every vertex but the base ones is regular (valence 6, or 4 on a boundary),
 * so their masks are dyadic and need no multiplication table. */
#include <math.h>
#include <stdlib.h>

#include "sr_internal.h"

/* Ring of base vertex v at level j, counter-clockwise; returns its length.
 * A boundary vertex's ring runs from one boundary neighbour to the other. */
static int base_ring(const WssSemiRegular *sr, int j, int32_t v, int32_t *ring)
{
    const struct WssSrTopology *tp = sr->topo;
    const int64_t n = (int64_t)1 << j;
    const int32_t o = tp->fan_off[v], deg = tp->fan_off[v + 1] - o;
    int64_t u, w;
    for (int32_t i = 0; i < deg; i++) {
        wss_edge_frame(tp->fan_corner[o + i], n, 1, 0, &u, &w);
        ring[i] = wss_sr_id(sr, j, tp->fan_face[o + i], u, w);
    }
    if (!tp->boundary_vertex[v])
        return deg;
    const int k = (tp->fan_corner[o + deg - 1] + 2) % 3;
    wss_edge_frame(k, n, n - 1, 0, &u, &w);
    ring[deg] = wss_sr_id(sr, j, tp->fan_face[o + deg - 1], u, w);
    return deg + 1;
}

/* Even rule at a base vertex: interior v + beta(n) (sum - n v) in Q30; a
 * boundary vertex takes the crease rule v + (a + b - 2 v) / 8. */
static void even_base(const WssSemiRegular *sr, int j, const int32_t *p, int32_t *q)
{
    int32_t ring[WSS_MAX_VALENCE + 1];
    for (int32_t v = 0; v < sr->nbv; v++) {
        const int n = base_ring(sr, j, v, ring);
        const int32_t *pv = p + 3 * (int64_t)v;
        for (int c = 0; c < 3; c++) {
            int64_t x;
            if (sr->topo->boundary_vertex[v]) {
                x = (int64_t)p[3 * (int64_t)ring[0] + c] + p[3 * (int64_t)ring[n - 1] + c] - 2 * (int64_t)pv[c];
                q[3 * (int64_t)v + c] = (int32_t)(pv[c] + wss_round_shift(x, 3));
            } else {
                x = -(int64_t)n * pv[c];
                for (int i = 0; i < n; i++)
                    x += p[3 * (int64_t)ring[i] + c];
                q[3 * (int64_t)v + c] =
                    (int32_t)(pv[c] + wss_round_shift(x * wss_loop_beta_q30[n], 30));
            }
        }
    }
}

int wss_loop_predict(WssSemiRegular *sr, int j)
{
    if (!sr || j < 0 || j >= sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    if (!sr->pos[j + 1] && !(sr->pos[j + 1] = malloc(3 * (size_t)sr->nv[j + 1] * sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    const int32_t *restrict p = sr->pos[j];
    int32_t *restrict q = sr->pos[j + 1];
    even_base(sr, j, p, q);

    /* Even rule at regular vertices: beta(6) = 1/16, crease 1/8. */
    const int32_t *r = sr->topo->ring[j];
    for (int64_t v = sr->nbv; v < sr->nv[j]; v++, r += 6) {
        const int32_t *pv = p + 3 * v;
        int32_t *qv = q + 3 * v;
        if (r[4] >= 0) {
            const int32_t *a = p + 3 * (int64_t)r[0], *b = p + 3 * (int64_t)r[1],
                          *c = p + 3 * (int64_t)r[2], *d = p + 3 * (int64_t)r[3],
                          *e = p + 3 * (int64_t)r[4], *f = p + 3 * (int64_t)r[5];
            for (int k = 0; k < 3; k++) {
                const int64_t x = (int64_t)a[k] + b[k] + c[k] + d[k] + e[k] + f[k] - 6 * (int64_t)pv[k];
                qv[k] = (int32_t)(pv[k] + wss_round_shift(x, 4));
            }
        } else {
            const int32_t *a = p + 3 * (int64_t)r[0], *d = p + 3 * (int64_t)r[3];
            for (int k = 0; k < 3; k++) {
                const int64_t x = (int64_t)a[k] + d[k] - 2 * (int64_t)pv[k];
                qv[k] = (int32_t)(pv[k] + wss_round_shift(x, 3));
            }
        }
    }

    /* Odd rule: 3/8 (a + b) + 1/8 (c + d) inside, 1/2 (a + b) on a boundary. */
    const int32_t *o = sr->topo->odd[j];
    int32_t *qo = q + 3 * (int64_t)sr->nv[j];
    const int64_t count = sr->nv[j + 1] - sr->nv[j];
    for (int64_t i = 0; i < count; i++, o += 4, qo += 3) {
        const int32_t *a = p + 3 * (int64_t)o[0], *b = p + 3 * (int64_t)o[1];
        if (o[2] >= 0) {
            const int32_t *c = p + 3 * (int64_t)o[2], *d = p + 3 * (int64_t)o[3];
            for (int k = 0; k < 3; k++)
                qo[k] = (int32_t)wss_round_shift(3 * ((int64_t)a[k] + b[k]) + c[k] + d[k], 3);
        } else {
            for (int k = 0; k < 3; k++)
                qo[k] = (int32_t)wss_round_shift((int64_t)a[k] + b[k], 1);
        }
    }
    return 0;
}

/* cos and sin of 2 pi i / N for i = 0..count-1 in Q30, by rotating with the
 * table's cos/sin(2 pi / N) in integers (no libm). */
static void trig_q30(int N, int count, int64_t *cs, int64_t *sn)
{
    const int64_t c1 = wss_loop_cos_q30[N], s1 = wss_loop_sin_q30[N];
    int64_t c = WSS_Q30_ONE, s = 0;
    for (int i = 0; i < count; i++) {
        cs[i] = c, sn[i] = s;
        const int64_t cn = wss_round_shift(c * c1 - s * s1, 30);
        s = wss_round_shift(s * c1 + c * s1, 30);
        c = cn;
    }
}

/* Limit normal from a counter-clockwise ring (Hoppe et al. 1994 tangent
 * masks as OpenSubdiv states them; their common scale factors are dropped,
 * which leaves the normal's direction unchanged). */
static void limit_normal(const int32_t *p, int32_t v, const int32_t *ring, int n, int boundary,
                         float *out)
{
    int64_t cs[WSS_LOOP_MAX_TRIG], sn[WSS_LOOP_MAX_TRIG];
    double t1[3], t2[3];
    const int32_t *pv = p + 3 * (int64_t)v;
#define D(i, k) ((double)((int64_t)p[3 * (int64_t)ring[i] + (k)] - pv[k]))
    if (!boundary) {
        trig_q30(n, n, cs, sn);
        for (int k = 0; k < 3; k++) {
            int64_t a = 0, b = 0;
            for (int i = 0; i < n; i++) {
                a += cs[i] * ((int64_t)p[3 * (int64_t)ring[i] + k] - pv[k]);
                b += sn[i] * ((int64_t)p[3 * (int64_t)ring[i] + k] - pv[k]);
            }
            t1[k] = (double)a, t2[k] = (double)b;
        }
    } else {
        const int m = n - 2; /* interior edges */
        if (m > 2)
            trig_q30(2 * (m + 1), m + 1, cs, sn); /* sin(i pi / (m + 1)) */
        for (int k = 0; k < 3; k++) {
            t1[k] = D(0, k) - D(n - 1, k);
            if (m == 0) {
                t2[k] = D(0, k) + D(1, k);
            } else if (m == 1) {
                t2[k] = D(1, k);
            } else if (m == 2) {
                t2[k] = D(1, k) + D(2, k) - 0.5 * (D(0, k) + D(3, k));
            } else {
                const double sin1 = (double)sn[1], cos1 = (double)cs[1];
                double x = -sin1 * (D(0, k) + D(n - 1, k));
                for (int i = 1; i <= m; i++)
                    x += 2.0 * ((double)WSS_Q30_ONE - cos1) / (double)WSS_Q30_ONE * (double)sn[i] * D(i, k);
                t2[k] = x;
            }
        }
    }
#undef D
    double nx = t1[1] * t2[2] - t1[2] * t2[1];
    double ny = t1[2] * t2[0] - t1[0] * t2[2];
    double nz = t1[0] * t2[1] - t1[1] * t2[0];
    double len = sqrt(nx * nx + ny * ny + nz * nz);
    if (!(len > 0.0)) { /* degenerate tangents: fall back to the ring's area normal */
        nx = ny = nz = 0.0;
        for (int i = 0; i + 1 < n + !boundary; i++) {
            const int32_t *a = p + 3 * (int64_t)ring[i], *b = p + 3 * (int64_t)ring[(i + 1) % n];
            const double ax = a[0] - pv[0], ay = a[1] - pv[1], az = a[2] - pv[2];
            const double bx = b[0] - pv[0], by = b[1] - pv[1], bz = b[2] - pv[2];
            nx += ay * bz - az * by, ny += az * bx - ax * bz, nz += ax * by - ay * bx;
        }
        len = sqrt(nx * nx + ny * ny + nz * nz);
    }
    const double inv = len > 0.0 ? 1.0 / len : 0.0;
    out[0] = (float)(nx * inv), out[1] = (float)(ny * inv), out[2] = (float)(nz * inv);
}

int wss_loop_limit(const WssSemiRegular *sr, int j, int32_t *limit, float *normals)
{
    if (!sr || !limit || j < 0 || j > sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    const int32_t *p = sr->pos[j];
    int32_t ring[WSS_MAX_VALENCE + 1];
    for (int32_t v = 0; v < sr->nbv; v++) {
        const int n = base_ring(sr, j, v, ring);
        const int boundary = sr->topo->boundary_vertex[v];
        const int32_t *pv = p + 3 * (int64_t)v;
        for (int c = 0; c < 3; c++) {
            int64_t x;
            if (boundary) {
                x = (int64_t)p[3 * (int64_t)ring[0] + c] + p[3 * (int64_t)ring[n - 1] + c] - 2 * (int64_t)pv[c];
                x *= WSS_Q30_SIXTH;
            } else {
                x = -(int64_t)n * pv[c];
                for (int i = 0; i < n; i++)
                    x += p[3 * (int64_t)ring[i] + c];
                x *= wss_loop_chi_q30[n];
            }
            limit[3 * (int64_t)v + c] = (int32_t)(pv[c] + wss_round_shift(x, 30));
        }
        if (normals)
            limit_normal(p, v, ring, n, boundary, normals + 3 * (int64_t)v);
    }
    const int32_t *r = sr->topo->ring[j];
    const int64_t chi6 = wss_loop_chi_q30[6];
    for (int64_t v = sr->nbv; v < sr->nv[j]; v++, r += 6) {
        const int32_t *pv = p + 3 * v;
        const int boundary = r[4] < 0;
        for (int c = 0; c < 3; c++) {
            int64_t x;
            if (boundary) {
                x = ((int64_t)p[3 * (int64_t)r[0] + c] + p[3 * (int64_t)r[3] + c] - 2 * (int64_t)pv[c]) *
                    WSS_Q30_SIXTH;
            } else {
                x = -6 * (int64_t)pv[c];
                for (int i = 0; i < 6; i++)
                    x += p[3 * (int64_t)r[i] + c];
                x *= chi6;
            }
            limit[3 * v + c] = (int32_t)(pv[c] + wss_round_shift(x, 30));
        }
        if (normals)
            limit_normal(p, (int32_t)v, r, boundary ? 4 : 6, boundary, normals + 3 * v);
    }
    return 0;
}
