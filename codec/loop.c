/* Loop synthesis, fast kernel: one level of Loop subdivision (Loop 1987) over
 * the precomputed stencils of the semi-regular mesh, in the integer arithmetic
 * of conformance/SPEC.md ("Loop prediction"), plus limit positions and limit
 * normals (masks of Hoppe et al. 1994 as in OpenSubdiv's Sdc Loop scheme).
 * Every vertex but the base ones is regular (valence 6, or 4 on a boundary),
 * so their masks are dyadic; the kernel walks the lattice rows of each base
 * triangle instead of reading stencil tables. */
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

/* Some face around base vertex v is marked in mask (NULL: all are). */
static inline int fan_marked(const struct WssSrTopology *tp, const uint8_t *mask, int32_t v)
{
    if (!mask)
        return 1;
    int in = 0;
    for (int32_t i = tp->fan_off[v]; i < tp->fan_off[v + 1]; i++)
        in |= mask[tp->fan_face[i]];
    return in;
}

/* Even rule at a base vertex: interior v + beta(n) (sum - n v) in Q30; a
 * boundary vertex takes the crease rule v + (a + b - 2 v) / 8. */
static void even_base(const WssSemiRegular *sr, int j, const int32_t *p, int32_t *q,
                      const uint8_t *mask)
{
    int32_t ring[WSS_MAX_VALENCE + 1];
    const struct WssSrTopology *tp = sr->topo;
    for (int32_t v = 0; v < sr->nbv; v++) {
        if (!fan_marked(tp, mask, v))
            continue;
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

static int32_t primary_face(const WssSemiRegular *sr, int32_t e)
{
    return sr->edge_face[2 * e] >= 0 ? sr->edge_face[2 * e] : sr->edge_face[2 * e + 1];
}

static int local_edge(const WssSemiRegular *sr, int32_t f, int32_t e)
{
    return sr->face_edge[3 * f] == e ? 0 : sr->face_edge[3 * f + 1] == e ? 1 : 2;
}

/* Base edge e from its first face f (primary_face) and from the other one, g
 * (-1 on a boundary), with the edge's place in each (k; kg is 0 without g). */
typedef struct EdgeFaces {
    int32_t f, g;
    int k, kg;
} EdgeFaces;

static inline EdgeFaces edge_faces(const WssSemiRegular *sr, int32_t e)
{
    EdgeFaces x;
    x.f = primary_face(sr, e);
    x.g = sr->edge_face[2 * e] == x.f ? sr->edge_face[2 * e + 1] : sr->edge_face[2 * e];
    x.k = local_edge(sr, x.f, e);
    x.kg = x.g >= 0 ? local_edge(sr, x.g, e) : 0;
    return x;
}

/* Neither face of the edge is marked in mask (NULL: every face is). */
static inline int edge_unmarked(const uint8_t *mask, EdgeFaces x)
{
    return mask && !mask[x.f] && !(x.g >= 0 && mask[x.g]);
}

static inline int32_t frame_id(const WssSemiRegular *sr, int j, int32_t t, int k, int64_t s,
                               int64_t r)
{
    int64_t u, v;
    wss_edge_frame(k, (int64_t)1 << j, s, r, &u, &v);
    return wss_sr_id(sr, j, t, u, v);
}

/* Ring of the level-j vertex at s along base edge e (s from the corner of
 * its first face's edge), counter-clockwise: 6 ids, or 4 on a boundary. */
static int edge_ring(const WssSemiRegular *sr, int j, int32_t f, int k, int32_t g, int kg,
                     int64_t s, int32_t *r)
{
    const int64_t n = (int64_t)1 << j;
    r[0] = frame_id(sr, j, f, k, s + 1, 0);
    r[1] = frame_id(sr, j, f, k, s, 1);
    r[2] = frame_id(sr, j, f, k, s - 1, 1);
    r[3] = frame_id(sr, j, f, k, s - 1, 0);
    if (g < 0)
        return 4;
    r[4] = frame_id(sr, j, g, kg, n - s, 1);
    r[5] = frame_id(sr, j, g, kg, n - s - 1, 1);
    return 6;
}

/* Regular even rule: beta(6) = 1/16 exactly, so (sum - 6 v) / 16. */
static inline void even6(const int32_t *restrict p, int32_t *restrict q, int64_t v, int64_t a,
                         int64_t b, int64_t c, int64_t d, int64_t e, int64_t f)
{
    for (int k = 0; k < 3; k++) {
        const int64_t pv = p[3 * v + k];
        const int64_t x = (int64_t)p[3 * a + k] + p[3 * b + k] + p[3 * c + k] + p[3 * d + k] +
                          p[3 * e + k] + p[3 * f + k] - 6 * pv;
        q[3 * v + k] = (int32_t)(pv + wss_round_shift(x, 4));
    }
}

/* Odd rule: 3/8 (a + b) + 1/8 (c + d). */
static inline void odd4(const int32_t *restrict p, int32_t *restrict q, int64_t id, int64_t a,
                        int64_t b, int64_t c, int64_t d)
{
    for (int k = 0; k < 3; k++)
        q[3 * id + k] = (int32_t)wss_round_shift(
            3 * ((int64_t)p[3 * a + k] + p[3 * b + k]) + p[3 * c + k] + p[3 * d + k], 3);
}

/* Ids of the level-j points at s = 0..count-1 along edge k of face t, r rows
 * inwards (edge frames as in wss_edge_frame). */
static void edge_row_ids(const WssSemiRegular *sr, int j, int32_t t, int k, int64_t r,
                         int64_t count, int32_t *out)
{
    for (int64_t s = 0; s < count; s++)
        out[s] = frame_id(sr, j, t, k, s, r);
}

/* Vertices on base edges: the even ones of level j and the new ones. The
 * ids of the edge's row and of the row next to it in each face are looked
 * up once per edge (each id served up to six rules before). */
static int predict_edges(const WssSemiRegular *sr, int j, const int32_t *p, int32_t *q,
                         const uint8_t *mask)
{
    const int64_t n = (int64_t)1 << j;
    int32_t *ids = malloc((size_t)(4 * n + 1) * sizeof *ids);
    if (!ids)
        return WSS_ERR_NOMEM;
    /* a: the edge, s = 0..n; b: the row inside f, c: inside g, s = 0..n-1;
     * o: the new points at 2s + 1 of level j + 1. */
    int32_t *a = ids, *b = a + n + 1, *cg = b + n, *o = cg + n;
    for (int32_t e = 0; e < sr->nbe; e++) {
        const EdgeFaces x = edge_faces(sr, e);
        if (edge_unmarked(mask, x))
            continue;
        const int32_t f = x.f, g = x.g;
        const int k = x.k, kg = x.kg;
        edge_row_ids(sr, j, f, k, 0, n + 1, a);
        edge_row_ids(sr, j, f, k, 1, n, b);
        if (g >= 0)
            edge_row_ids(sr, j, g, kg, 1, n, cg);
        for (int64_t s = 0; s < n; s++) {
            int64_t u, v;
            wss_edge_frame(k, 2 * n, 2 * s + 1, 0, &u, &v);
            o[s] = wss_sr_id(sr, j + 1, f, u, v);
        }
        if (g >= 0) {
            /* Ring of the point at s: a[s+1], b[s], b[s-1], a[s-1], cg[n-s], cg[n-s-1]
             * (edge_ring's order; the sum does not depend on it). */
            for (int64_t s = 1; s < n; s++)
                even6(p, q, a[s], a[s + 1], b[s], b[s - 1], a[s - 1], cg[n - s], cg[n - s - 1]);
            for (int64_t s = 0; s < n; s++)
                odd4(p, q, o[s], a[s], a[s + 1], b[s], cg[n - 1 - s]);
        } else {
            for (int64_t s = 1; s < n; s++)
                for (int c = 0; c < 3; c++) {
                    const int64_t pv = p[3 * (int64_t)a[s] + c];
                    const int64_t x = (int64_t)p[3 * (int64_t)a[s + 1] + c] + p[3 * (int64_t)a[s - 1] + c] - 2 * pv;
                    q[3 * (int64_t)a[s] + c] = (int32_t)(pv + wss_round_shift(x, 3));
                }
            for (int64_t s = 0; s < n; s++)
                for (int c = 0; c < 3; c++)
                    q[3 * (int64_t)o[s] + c] = (int32_t)wss_round_shift(
                        (int64_t)p[3 * (int64_t)a[s] + c] + p[3 * (int64_t)a[s + 1] + c], 1);
        }
    }
    free(ids);
    return 0;
}

/* Vertices strictly inside base triangles, row by row over the lattice. A
 * row of level j is a stride-2^(J-j) walk through the finest map. Each row
 * of level j is gathered once into a contiguous buffer (x, y, z per point),
 * the rules run over the flattened rows (component k of point u at 3u + k,
 * a neighbour at +-3: plain loops the compiler vectorises), and the new
 * row results are scattered to their ids; the former kernel read each
 * level-j point up to twelve times through the map. */
static void gather_row(const int32_t *restrict p, const int32_t *restrict ids, int sh, int64_t count,
                       int32_t *restrict out)
{
    for (int64_t u = 0; u < count; u++) {
        const int32_t *pu = p + 3 * (int64_t)ids[u << sh];
        out[3 * u] = pu[0], out[3 * u + 1] = pu[1], out[3 * u + 2] = pu[2];
    }
}

/* Odd rule over flattened rows: out[i] = round_shift(3 (a[i] + b[i]) + c[i] + d[i], 3). */
static void odd_rows(int32_t *restrict out, const int32_t *a, const int32_t *b, const int32_t *c,
                     const int32_t *d, int64_t count)
{
    for (int64_t i = 0; i < count; i++)
        out[i] = (int32_t)((3 * ((int64_t)a[i] + b[i]) + c[i] + d[i] + 4) >> 3);
}

static void scatter_row(int32_t *restrict q, const int32_t *restrict ids, int h, int64_t first,
                        int64_t step, int64_t count, const int32_t *restrict vals)
{
    for (int64_t i = 0; i < count; i++) {
        int32_t *qv = q + 3 * (int64_t)ids[(first + step * i) << h];
        qv[0] = vals[3 * i], qv[1] = vals[3 * i + 1], qv[2] = vals[3 * i + 2];
    }
}

static int predict_faces(const WssSemiRegular *sr, int j, const int32_t *restrict p,
                         int32_t *restrict q, const uint8_t *mask)
{
    const struct WssSrTopology *tp = sr->topo;
    const int sh = tp->finest - j, h = sh - 1; /* strides of level j and j + 1 */
    const int64_t n = (int64_t)1 << j, nJ = (int64_t)1 << tp->finest, w = 3 * (n + 1);
    if (n < 2)
        return 0; /* level 0 has no point inside a face, level 1 none from a row pair */
    int32_t *buf = malloc((size_t)(7 * w) * sizeof *buf);
    if (!buf)
        return WSS_ERR_NOMEM;
    int32_t *rows[3] = {buf, buf + w, buf + 2 * w};
    int32_t *out = buf + 3 * w, *tmp = buf + 5 * w;
    for (int64_t t = 0; t < sr->nbf; t++) {
        if (mask && !mask[t])
            continue;
        const int32_t *g = tp->grid + t * tp->grid_size;
        gather_row(p, g, sh, n + 1, rows[1]);
        for (int64_t v = 0; v < n; v++) {
            /* rows: [0] row v - 1, [1] row v, [2] row v + 1 (n - v points in it). */
            const int32_t *r0g = g + wss_grid_index(nJ, 0, v << sh);
            const int32_t *rpg = g + wss_grid_index(nJ, 0, (v + 1) << sh);
            const int32_t *o1 = g + wss_grid_index(nJ, 0, (2 * v + 1) << h);
            gather_row(p, rpg, sh, n - v, rows[2]);
            const int32_t *rm = rows[0], *r0 = rows[1], *rp = rows[2];
            const int64_t len = n - v; /* points u = 0..len in row v */
            if (v > 0) {
                /* Even vertices u = 1..len-1: r0 + round_shift(ring sum - 6 r0, 4). */
                for (int64_t i = 3; i < 3 * len; i++) {
                    const int64_t pv = r0[i];
                    const int64_t x = (int64_t)r0[i + 3] + rp[i] + rp[i - 3] + r0[i - 3] + rm[i] +
                                      rm[i + 3] - 6 * pv;
                    out[i] = (int32_t)(pv + ((x + 8) >> 4));
                }
                scatter_row(q, r0g, sh, 1, 1, len - 1, out + 3);
                /* Midpoints of (u, v)-(u+1, v), u = 0..len-1. */
                odd_rows(tmp, r0, r0 + 3, rp, rm + 3, 3 * len);
                scatter_row(q, r0g, h, 1, 2, len, tmp);
            }
            /* Midpoints of (u, v)-(u, v+1), u = 1..len-1. */
            odd_rows(out, r0 + 3, rp + 3, r0 + 6, rp, 3 * (len - 1));
            scatter_row(q, o1, h, 2, 2, len - 1, out);
            /* Midpoints of (u+1, v)-(u, v+1), u = 0..len-2. */
            odd_rows(tmp, r0 + 3, rp, r0, rp + 3, 3 * (len - 1));
            scatter_row(q, o1, h, 1, 2, len - 1, tmp);
            int32_t *const spare = rows[0];
            rows[0] = rows[1], rows[1] = rows[2], rows[2] = spare;
        }
    }
    free(buf);
    return 0;
}

int wss_loop_predict_where(WssSemiRegular *sr, int j, const uint8_t *face_mask)
{
    if (!sr || j < 0 || j >= sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    sr->pos[j + 1] = sr->topo->pos_arena + sr->topo->pos_offset[j + 1];
    const int32_t *p = sr->pos[j];
    int32_t *q = sr->pos[j + 1];
    even_base(sr, j, p, q, face_mask);
    const int rc = predict_edges(sr, j, p, q, face_mask);
    return rc ? rc : predict_faces(sr, j, p, q, face_mask);
}

int wss_loop_predict(WssSemiRegular *sr, int j)
{
    return wss_loop_predict_where(sr, j, NULL);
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

/* A vertex the walk may pass over: coeff given and its three values zero. */
static inline int ring_skipped(const int32_t *coeff, int32_t v)
{
    return coeff && !(coeff[3 * (int64_t)v] | coeff[3 * (int64_t)v + 1] | coeff[3 * (int64_t)v + 2]);
}

/* The one ring walk, inlined into both entry points so that the walk
 * without a mask tests neither a mask nor fn (call: fn is not NULL). */
static inline __attribute__((always_inline)) int64_t ring_walk(const WssSemiRegular *sr, int j,
                                                                const int32_t *coeff,
                                                                const uint8_t *face_mask, WssRingFn fn,
                                                                WssFaceDoneFn done, void *ctx, int call)
{
    int32_t ring[WSS_MAX_VALENCE + 1];
    const struct WssSrTopology *tp = sr->topo;
    int64_t count = 0;
    for (int32_t v = 0; v < sr->nbv; v++) {
        if (ring_skipped(coeff, v) || !fan_marked(tp, face_mask, v))
            continue;
        count++;
        if (call)
            fn(ctx, v, ring, base_ring(sr, j, v, ring), tp->boundary_vertex[v]);
    }
    /* Regular vertices: on base edges, then inside base triangles. */
    const int64_t n = (int64_t)1 << j;
    for (int32_t e = 0; e < sr->nbe; e++) {
        const EdgeFaces x = edge_faces(sr, e);
        if (edge_unmarked(face_mask, x))
            continue;
        for (int64_t s = 1; s < n; s++) {
            const int32_t id = frame_id(sr, j, x.f, x.k, s, 0);
            if (ring_skipped(coeff, id))
                continue;
            count++;
            if (!call)
                continue;
            const int m = edge_ring(sr, j, x.f, x.k, x.g, x.kg, s, ring);
            fn(ctx, id, ring, m, m == 4);
        }
    }
    if (done)
        done(ctx, -1, count);
    for (int32_t t = 0; t < sr->nbf; t++) {
        if (face_mask && !face_mask[t])
            continue;
        for (int64_t v = 1; v < n; v++)
            for (int64_t u = 1; u < n - v; u++) {
                const int32_t id = wss_sr_id(sr, j, t, u, v);
                if (ring_skipped(coeff, id))
                    continue;
                count++;
                if (!call)
                    continue;
                ring[0] = wss_sr_id(sr, j, t, u + 1, v);
                ring[1] = wss_sr_id(sr, j, t, u, v + 1);
                ring[2] = wss_sr_id(sr, j, t, u - 1, v + 1);
                ring[3] = wss_sr_id(sr, j, t, u - 1, v);
                ring[4] = wss_sr_id(sr, j, t, u, v - 1);
                ring[5] = wss_sr_id(sr, j, t, u + 1, v - 1);
                fn(ctx, id, ring, 6, 0);
            }
        if (done)
            done(ctx, t, count);
    }
    return count;
}

int64_t wss_sr_for_each_ring_masked(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                    const uint8_t *face_mask, WssRingFn fn, WssFaceDoneFn done,
                                    void *ctx)
{
    return ring_walk(sr, j, coeff, face_mask, fn, done, ctx, fn != NULL);
}

/* The masked walk with no mask: the same vertices in the same order. */
void wss_sr_for_each_ring_where(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                WssRingFn fn, void *ctx)
{
    (void)ring_walk(sr, j, coeff, NULL, fn, NULL, ctx, 1);
}

int wss_sr_ring_of(const WssSemiRegular *sr, int j, int32_t id, int32_t *ring, int *boundary)
{
    const struct WssSrTopology *tp = sr->topo;
    if (id < sr->nbv) {
        *boundary = tp->boundary_vertex[id];
        return base_ring(sr, j, id, ring);
    }
    /* The level b the vertex is born at, then its place in SPEC 2's
     * numbering: an edge's odd point, or a face's r-th new point. */
    int b = 1;
    while (id >= sr->nv[b])
        b++;
    const int64_t h = (int64_t)1 << (b - 1), n = (int64_t)1 << j;
    const int64_t rel = id - (int64_t)sr->nv[b - 1];
    if (rel < (int64_t)sr->nbe * h) {
        const int32_t e = (int32_t)(rel >> (b - 1));
        const int64_t pos = (2 * (rel & (h - 1)) + 1) << (j - b); /* from the lower endpoint */
        const EdgeFaces x = edge_faces(sr, e);
        const int64_t s = sr->base_tri[3 * x.f + x.k] == sr->base_edge[2 * e] ? pos : n - pos;
        const int m = edge_ring(sr, j, x.f, x.k, x.g, x.kg, s, ring);
        *boundary = m == 4;
        return m;
    }
    /* Ids below 2^31: the face and rank by a 32-bit division (a 64-bit
     * one costs several times as much on x86-64). */
    const uint32_t fresh = (uint32_t)wss_fresh_per_face(b);
    const uint32_t q = (uint32_t)(rel - (int64_t)sr->nbe * h);
    const uint32_t t = q / fresh, r = q - t * fresh;
    const int sh = tp->finest - j;
    const int64_t u = (int64_t)tp->rank_uv[b][2 * r] << (j - b);
    const int64_t v = (int64_t)tp->rank_uv[b][2 * r + 1] << (j - b);
    /* The six neighbours of an inner point lie on rows v - 1, v and v + 1
     * of its face (wss_sr_id, one row lookup each). */
    const int64_t nf = (int64_t)1 << tp->finest;
    const int32_t *g = tp->grid + (int64_t)t * tp->grid_size;
    const int32_t *r0 = g + wss_grid_index(nf, 0, v << sh);
    const int32_t *rn = g + wss_grid_index(nf, 0, (v + 1) << sh);
    const int32_t *rp = g + wss_grid_index(nf, 0, (v - 1) << sh);
    ring[0] = r0[(u + 1) << sh];
    ring[1] = rn[u << sh];
    ring[2] = rn[(u - 1) << sh];
    ring[3] = r0[(u - 1) << sh];
    ring[4] = rp[u << sh];
    ring[5] = rp[(u + 1) << sh];
    *boundary = 0;
    return 6;
}

void wss_sr_for_each_ring(const WssSemiRegular *sr, int j, WssRingFn fn, void *ctx)
{
    wss_sr_for_each_ring_where(sr, j, NULL, fn, ctx);
}

typedef struct LimitCtx {
    const int32_t *p;
    int32_t *limit;
    float *normals;
} LimitCtx;

/* Limit position and normal of one vertex: chi(m) inside, the crease mask
 * 2/3, 1/6, 1/6 on a boundary. */
static void limit_vertex(void *ctx, int32_t v, const int32_t *ring, int m, int boundary)
{
    const LimitCtx *c = ctx;
    const int32_t *p = c->p, *pv = p + 3 * (int64_t)v;
    for (int k = 0; k < 3; k++) {
        int64_t x;
        if (boundary) {
            x = ((int64_t)p[3 * (int64_t)ring[0] + k] + p[3 * (int64_t)ring[m - 1] + k] -
                 2 * (int64_t)pv[k]) * WSS_Q30_SIXTH;
        } else {
            x = -(int64_t)m * pv[k];
            for (int i = 0; i < m; i++)
                x += p[3 * (int64_t)ring[i] + k];
            x *= wss_loop_chi_q30[m];
        }
        c->limit[3 * (int64_t)v + k] = (int32_t)(pv[k] + wss_round_shift(x, 30));
    }
    if (c->normals)
        limit_normal(p, v, ring, m, boundary, c->normals + 3 * (int64_t)v);
}

int wss_loop_limit(const WssSemiRegular *sr, int j, int32_t *limit, float *normals)
{
    if (!sr || !limit || j < 0 || j > sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    LimitCtx c = {sr->pos[j], limit, normals};
    wss_sr_for_each_ring(sr, j, limit_vertex, &c);
    return 0;
}
