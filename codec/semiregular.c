/* Semi-regular meshes: the nested vertex numbering, lattice addressing of every
 * vertex by (base triangle, u, v), and the stencil tables Loop synthesis runs
 * over. The mesh is the base mesh's uniform 1-to-4 refinement as in Lounsbery,
 * DeRose and Warren (1997) and progressive geometry compression (Khodakovsky,
 * Schroeder and Sweldens 2000); the numbering is conformance/SPEC.md's. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sr_internal.h"

#define FAIL(code, ...)                                                                            \
    do {                                                                                           \
        if (err && errlen)                                                                         \
            snprintf(err, errlen, __VA_ARGS__);                                                    \
        return (code);                                                                             \
    } while (0)

typedef struct HalfEdgeKey {
    uint64_t key; /* lower endpoint << 32 | higher endpoint */
    int32_t he;   /* 3 * face + corner of the half-edge's start */
} HalfEdgeKey;

static int cmp_halfedge(const void *pa, const void *pb)
{
    const HalfEdgeKey *a = pa, *b = pb;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return (a->he > b->he) - (a->he < b->he);
}

static int32_t other_face(const WssSemiRegular *sr, int32_t e, int32_t f)
{
    return sr->edge_face[2 * e] == f ? sr->edge_face[2 * e + 1] : sr->edge_face[2 * e];
}

/* Edges of the base mesh, numbered in the order of (lower, higher) endpoint;
 * rejects edges with more than two faces or two faces running them the same
 * way. */
static int build_edges(WssSemiRegular *sr, char *err, size_t errlen)
{
    const int64_t nh = 3 * (int64_t)sr->nbf;
    HalfEdgeKey *keys = malloc((size_t)nh * sizeof *keys);
    if (!keys)
        return WSS_ERR_NOMEM;
    for (int64_t h = 0; h < nh; h++) {
        const uint32_t a = (uint32_t)sr->base_tri[h];
        const uint32_t b = (uint32_t)sr->base_tri[h - h % 3 + (h % 3 + 1) % 3];
        keys[h].key = a < b ? ((uint64_t)a << 32 | b) : ((uint64_t)b << 32 | a);
        keys[h].he = (int32_t)h;
    }
    qsort(keys, (size_t)nh, sizeof *keys, cmp_halfedge);
    int32_t ne = 0;
    for (int64_t h = 0; h < nh; h++)
        ne += h == 0 || keys[h].key != keys[h - 1].key;
    sr->nbe = ne;
    sr->base_edge = malloc(2 * (size_t)ne * sizeof(int32_t));
    sr->edge_face = malloc(2 * (size_t)ne * sizeof(int32_t));
    sr->face_edge = malloc((size_t)nh * sizeof(int32_t));
    if (!sr->base_edge || !sr->edge_face || !sr->face_edge) {
        free(keys);
        return WSS_ERR_NOMEM;
    }
    int32_t e = -1;
    int rc = 0;
    for (int64_t h = 0; h < nh && !rc; h++) {
        const int32_t lo = (int32_t)(keys[h].key >> 32), hi = (int32_t)(keys[h].key & 0xffffffffu);
        if (h == 0 || keys[h].key != keys[h - 1].key) {
            e++;
            sr->base_edge[2 * e] = lo;
            sr->base_edge[2 * e + 1] = hi;
            sr->edge_face[2 * e] = sr->edge_face[2 * e + 1] = -1;
        }
        const int32_t he = keys[h].he;
        const int dir = sr->base_tri[he] != lo; /* 0: runs lower -> higher */
        if (h >= 2 && keys[h].key == keys[h - 2].key) {
            if (err && errlen)
                snprintf(err, errlen, "edge (%d, %d) has more than two faces", lo, hi);
            rc = WSS_ERR_NONMANIFOLD_EDGE;
        } else if (sr->edge_face[2 * e + dir] >= 0) {
            if (err && errlen)
                snprintf(err, errlen, "faces %d and %d run edge (%d, %d) the same way",
                         sr->edge_face[2 * e + dir], he / 3, lo, hi);
            rc = WSS_ERR_NONMANIFOLD_EDGE;
        } else {
            sr->edge_face[2 * e + dir] = he / 3;
            sr->face_edge[he] = e;
        }
    }
    free(keys);
    return rc;
}

/* Orders the faces around every base vertex counter-clockwise (crossing edge
 * k + 2 of a face moves to the next one) and rejects vertices whose faces
 * form more than one fan, or whose valence the weight tables do not cover. */
static int build_fans(WssSemiRegular *sr, char *err, size_t errlen)
{
    struct WssSrTopology *tp = sr->topo;
    const int32_t nbv = sr->nbv, nbf = sr->nbf;
    tp->fan_off = calloc((size_t)nbv + 1, sizeof(int32_t));
    tp->fan_face = malloc(3 * (size_t)nbf * sizeof(int32_t));
    tp->fan_corner = malloc(3 * (size_t)nbf);
    tp->boundary_vertex = calloc((size_t)nbv, 1);
    int32_t *inc = malloc(3 * (size_t)nbf * sizeof(int32_t));
    int32_t *fill = calloc((size_t)nbv, sizeof(int32_t));
    int rc = 0;
    if (!tp->fan_off || !tp->fan_face || !tp->fan_corner || !tp->boundary_vertex || !inc || !fill) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (int64_t h = 0; h < 3 * (int64_t)nbf; h++)
        tp->fan_off[sr->base_tri[h] + 1]++;
    for (int32_t v = 0; v < nbv; v++) {
        if (tp->fan_off[v + 1] == 0) {
            if (err && errlen)
                snprintf(err, errlen, "vertex %d is used by no face", v);
            rc = WSS_ERR_INVAL;
            goto done;
        }
        tp->fan_off[v + 1] += tp->fan_off[v];
    }
    for (int64_t h = 0; h < 3 * (int64_t)nbf; h++) {
        const int32_t v = sr->base_tri[h];
        inc[tp->fan_off[v] + fill[v]++] = (int32_t)h;
    }
    for (int32_t v = 0; v < nbv && !rc; v++) {
        const int32_t o = tp->fan_off[v], deg = tp->fan_off[v + 1] - o;
        int32_t start = inc[o], starts = 0;
        for (int32_t i = 0; i < deg; i++) {
            const int32_t h = inc[o + i];
            if (other_face(sr, sr->face_edge[h], h / 3) < 0) {
                start = h;
                starts++;
            }
        }
        if (starts > 1) {
            if (err && errlen)
                snprintf(err, errlen, "the faces around vertex %d form more than one fan", v);
            rc = WSS_ERR_NONMANIFOLD_VERTEX;
            break;
        }
        tp->boundary_vertex[v] = starts == 1;
        int32_t h = start, count = 0;
        do {
            const int32_t f = h / 3, k = h % 3;
            tp->fan_face[o + count] = f;
            tp->fan_corner[o + count] = (uint8_t)k;
            count++;
            const int32_t g = other_face(sr, sr->face_edge[3 * f + (k + 2) % 3], f);
            if (g < 0 || count > deg)
                break;
            int kg = 0;
            while (kg < 3 && sr->base_tri[3 * g + kg] != v)
                kg++;
            h = 3 * g + kg;
        } while (h != start);
        const int32_t valence = deg + tp->boundary_vertex[v];
        if (count != deg) {
            if (err && errlen)
                snprintf(err, errlen, "the faces around vertex %d form more than one fan", v);
            rc = WSS_ERR_NONMANIFOLD_VERTEX;
        } else if (valence > WSS_MAX_VALENCE || (!tp->boundary_vertex[v] && valence < 3)) {
            if (err && errlen)
                snprintf(err, errlen, "vertex %d has valence %d (supported: 3 to %d)", v, valence,
                         WSS_MAX_VALENCE);
            rc = WSS_ERR_VALENCE;
        }
    }
done:
    free(inc);
    free(fill);
    return rc;
}

/* Id of the new vertex at odd position s (level j + 1 units, from corner k)
 * on edge k of face t. */
static int32_t edge_point_id(const WssSemiRegular *sr, int j, int32_t t, int k, int64_t s)
{
    const int64_t n = (int64_t)1 << j, n2 = 2 * n;
    const int32_t e = sr->face_edge[3 * t + k];
    const int64_t pos = sr->base_tri[3 * t + k] == sr->base_edge[2 * e] ? s : n2 - s;
    return (int32_t)(sr->nv[j] + (int64_t)e * n + (pos - 1) / 2);
}

/* Lattice maps, level by level up to the finest: a point born at an earlier
 * level keeps its id; new points on base edges and inside base triangles get
 * the next ids in the spec's order. */
static int build_grids(WssSemiRegular *sr)
{
    struct WssSrTopology *tp = sr->topo;
    const int64_t nbf = sr->nbf;
    int32_t *grid = malloc(3 * (size_t)nbf * sizeof(int32_t));
    if (!grid)
        return WSS_ERR_NOMEM;
    memcpy(grid, sr->base_tri, 3 * (size_t)nbf * sizeof(int32_t));
    for (int j = 0; j < sr->levels; j++) {
        const int64_t n = (int64_t)1 << j, n2 = 2 * n;
        const int64_t g1 = wss_grid_points(n), g2 = wss_grid_points(n2);
        const int64_t fresh = (n - 1) * 3 * n / 2;
        int32_t *next = malloc((size_t)(nbf * g2) * sizeof(int32_t));
        if (!next) {
            free(grid);
            return WSS_ERR_NOMEM;
        }
        for (int64_t t = 0; t < nbf; t++) {
            int64_t id = sr->nv[j] + (int64_t)sr->nbe * n + t * fresh;
            int32_t *out = next + t * g2;
            const int32_t *prev = grid + t * g1;
            for (int64_t v = 0; v <= n2; v++) {
                for (int64_t u = 0; u <= n2 - v; u++) {
                    int32_t vid;
                    if (!(u & 1) && !(v & 1))
                        vid = prev[wss_grid_index(n, u / 2, v / 2)];
                    else if (v == 0)
                        vid = edge_point_id(sr, j, (int32_t)t, 0, u);
                    else if (u == 0)
                        vid = edge_point_id(sr, j, (int32_t)t, 2, n2 - v);
                    else if (u + v == n2)
                        vid = edge_point_id(sr, j, (int32_t)t, 1, v);
                    else
                        vid = (int32_t)id++;
                    *out++ = vid;
                }
            }
        }
        free(grid);
        grid = next;
    }
    tp->grid = grid;
    tp->finest = sr->levels;
    tp->grid_size = wss_grid_points((int64_t)1 << sr->levels);
    return 0;
}

static inline int32_t frame_id(const WssSemiRegular *sr, int j, int32_t t, int k, int64_t s,
                               int64_t r)
{
    int64_t u, v;
    wss_edge_frame(k, (int64_t)1 << j, s, r, &u, &v);
    return wss_sr_id(sr, j, t, u, v);
}

static int local_edge(const WssSemiRegular *sr, int32_t f, int32_t e)
{
    return sr->face_edge[3 * f] == e ? 0 : sr->face_edge[3 * f + 1] == e ? 1 : 2;
}

/* Odd stencils of level j -> j + 1: ends and opposite vertices of the level-j
 * edge each new vertex splits. */
static int build_odd(WssSemiRegular *sr, int j)
{
    const int64_t n = (int64_t)1 << j, n2 = 2 * n;
    const int64_t count = sr->nv[j + 1] - sr->nv[j];
    int32_t *odd = malloc((size_t)(4 * count) * sizeof(int32_t));
    if (!odd)
        return WSS_ERR_NOMEM;
    int32_t *o = odd;
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f = sr->edge_face[2 * e] >= 0 ? sr->edge_face[2 * e] : sr->edge_face[2 * e + 1];
        const int32_t g = other_face(sr, e, f);
        const int k = local_edge(sr, f, e);
        const int forward = sr->base_tri[3 * f + k] == sr->base_edge[2 * e];
        const int kg = g >= 0 ? local_edge(sr, g, e) : 0;
        for (int64_t i = 0; i < n; i++, o += 4) {
            const int64_t s = forward ? i : n - 1 - i;
            o[0] = frame_id(sr, j, f, k, s, 0);
            o[1] = frame_id(sr, j, f, k, s + 1, 0);
            /* A boundary edge takes the two-point rule: no opposite vertices. */
            o[2] = g >= 0 ? frame_id(sr, j, f, k, s, 1) : -1;
            o[3] = g >= 0 ? frame_id(sr, j, g, kg, n - 1 - s, 1) : -1;
        }
    }
    for (int32_t t = 0; t < sr->nbf; t++) {
        for (int64_t v = 1; v < n2; v++) {
            for (int64_t u = 1; u < n2 - v; u++) {
                if (!(u & 1) && !(v & 1))
                    continue; /* an even vertex: born at an earlier level */
                if (v % 2 == 0) { /* splits an edge along u */
                    const int64_t a = (u - 1) / 2, b = v / 2;
                    o[0] = wss_sr_id(sr, j, t, a, b), o[1] = wss_sr_id(sr, j, t, a + 1, b);
                    o[2] = wss_sr_id(sr, j, t, a, b + 1), o[3] = wss_sr_id(sr, j, t, a + 1, b - 1);
                } else if (u % 2 == 0) { /* splits an edge along v */
                    const int64_t a = u / 2, b = (v - 1) / 2;
                    o[0] = wss_sr_id(sr, j, t, a, b), o[1] = wss_sr_id(sr, j, t, a, b + 1);
                    o[2] = wss_sr_id(sr, j, t, a + 1, b), o[3] = wss_sr_id(sr, j, t, a - 1, b + 1);
                } else { /* splits a diagonal edge */
                    const int64_t a = (u - 1) / 2, b = (v - 1) / 2;
                    o[0] = wss_sr_id(sr, j, t, a + 1, b), o[1] = wss_sr_id(sr, j, t, a, b + 1);
                    o[2] = wss_sr_id(sr, j, t, a, b), o[3] = wss_sr_id(sr, j, t, a + 1, b + 1);
                }
                o += 4;
            }
        }
    }
    sr->topo->odd[j] = odd;
    return 0;
}

/* Rings of level j's vertices other than base vertices: six neighbours in
 * counter-clockwise order (four on a boundary base edge). */
static int build_ring(WssSemiRegular *sr, int j)
{
    const int64_t n = (int64_t)1 << j;
    const int64_t count = sr->nv[j] - sr->nbv;
    int32_t *ring = malloc((size_t)(6 * count + 1) * sizeof(int32_t));
    if (!ring)
        return WSS_ERR_NOMEM;
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f = sr->edge_face[2 * e] >= 0 ? sr->edge_face[2 * e] : sr->edge_face[2 * e + 1];
        const int32_t g = other_face(sr, e, f);
        const int k = local_edge(sr, f, e);
        const int kg = g >= 0 ? local_edge(sr, g, e) : 0;
        for (int64_t s = 1; s < n; s++) {
            const int32_t id = frame_id(sr, j, f, k, s, 0);
            int32_t *r = ring + 6 * (int64_t)(id - sr->nbv);
            r[0] = frame_id(sr, j, f, k, s + 1, 0);
            r[1] = frame_id(sr, j, f, k, s, 1);
            r[2] = frame_id(sr, j, f, k, s - 1, 1);
            r[3] = frame_id(sr, j, f, k, s - 1, 0);
            r[4] = g >= 0 ? frame_id(sr, j, g, kg, n - s, 1) : -1;
            r[5] = g >= 0 ? frame_id(sr, j, g, kg, n - s - 1, 1) : -1;
        }
    }
    for (int32_t t = 0; t < sr->nbf; t++) {
        for (int64_t v = 1; v < n; v++) {
            for (int64_t u = 1; u < n - v; u++) {
                const int32_t id = wss_sr_id(sr, j, t, u, v);
                int32_t *r = ring + 6 * (int64_t)(id - sr->nbv);
                r[0] = wss_sr_id(sr, j, t, u + 1, v);
                r[1] = wss_sr_id(sr, j, t, u, v + 1);
                r[2] = wss_sr_id(sr, j, t, u - 1, v + 1);
                r[3] = wss_sr_id(sr, j, t, u - 1, v);
                r[4] = wss_sr_id(sr, j, t, u, v - 1);
                r[5] = wss_sr_id(sr, j, t, u + 1, v - 1);
            }
        }
    }
    sr->topo->ring[j] = ring;
    return 0;
}

int wss_sr_create(const int32_t *tri, int32_t nbf, int32_t nbv, int levels, WssSemiRegular **out,
                  char *err, size_t errlen)
{
    if (!out)
        return WSS_ERR_INVAL;
    *out = NULL;
    if (!tri || nbf <= 0 || nbv <= 0)
        FAIL(WSS_ERR_EMPTY, "the base mesh has no faces");
    if (levels < 0 || levels > WSS_MAX_LEVELS)
        FAIL(WSS_ERR_LIMIT, "level %d is outside 0..%d", levels, WSS_MAX_LEVELS);
    for (int64_t h = 0; h < 3 * (int64_t)nbf; h++) {
        if (tri[h] < 0 || tri[h] >= nbv)
            FAIL(WSS_ERR_INDEX, "face %lld refers to vertex %d of %d", (long long)(h / 3), tri[h],
                 nbv);
        if (h % 3 == 2 && (tri[h] == tri[h - 1] || tri[h] == tri[h - 2] || tri[h - 1] == tri[h - 2]))
            FAIL(WSS_ERR_DEGENERATE, "face %lld repeats a vertex", (long long)(h / 3));
    }
    WssSemiRegular *sr = calloc(1, sizeof *sr);
    if (!sr)
        return WSS_ERR_NOMEM;
    sr->topo = calloc(1, sizeof *sr->topo);
    sr->base_tri = malloc(3 * (size_t)nbf * sizeof(int32_t));
    if (!sr->topo || !sr->base_tri) {
        wss_sr_free(sr);
        return WSS_ERR_NOMEM;
    }
    memcpy(sr->base_tri, tri, 3 * (size_t)nbf * sizeof(int32_t));
    sr->nbf = nbf;
    sr->nbv = nbv;
    sr->levels = levels;
    int rc = build_edges(sr, err, errlen);
    if (!rc)
        rc = build_fans(sr, err, errlen);
    if (!rc) {
        sr->nv[0] = nbv;
        sr->nf[0] = nbf;
        for (int j = 0; j < levels; j++) {
            const int64_t n = (int64_t)1 << j;
            const int64_t nv = sr->nv[j] + (int64_t)sr->nbe * n + (int64_t)nbf * ((n - 1) * 3 * n / 2);
            const int64_t points = (int64_t)nbf * wss_grid_points(2 * n);
            if (nv > INT32_MAX || points > INT32_MAX) {
                if (err && errlen)
                    snprintf(err, errlen, "level %d would have %lld vertices, more than supported",
                             j + 1, (long long)nv);
                rc = WSS_ERR_LIMIT;
                break;
            }
            sr->nv[j + 1] = (int32_t)nv;
            sr->nf[j + 1] = sr->nf[j] * 4;
        }
    }
    if (!rc)
        rc = build_grids(sr);
    for (int j = 0; j <= levels && !rc; j++) {
        rc = build_ring(sr, j);
        if (!rc && j < levels)
            rc = build_odd(sr, j);
    }
    if (rc) {
        if (rc == WSS_ERR_NOMEM && err && errlen)
            snprintf(err, errlen, "out of memory building the semi-regular mesh");
        wss_sr_free(sr);
        return rc;
    }
    *out = sr;
    return 0;
}

void wss_sr_free(WssSemiRegular *sr)
{
    if (!sr)
        return;
    struct WssSrTopology *tp = sr->topo;
    if (tp) {
        free(tp->grid);
        free(tp->fan_off);
        free(tp->fan_face);
        free(tp->fan_corner);
        free(tp->boundary_vertex);
        for (int j = 0; j <= WSS_MAX_LEVELS; j++) {
            free(tp->ring[j]);
            if (j < WSS_MAX_LEVELS)
                free(tp->odd[j]);
        }
        free(tp);
    }
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        free(sr->pos[j]);
    free(sr->base_tri);
    free(sr->base_edge);
    free(sr->edge_face);
    free(sr->face_edge);
    free(sr);
}

int wss_sr_set_base(WssSemiRegular *sr, const int32_t *q)
{
    if (!sr || !q)
        return WSS_ERR_INVAL;
    if (!sr->pos[0] && !(sr->pos[0] = malloc(3 * (size_t)sr->nbv * sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    memcpy(sr->pos[0], q, 3 * (size_t)sr->nbv * sizeof(int32_t));
    return 0;
}

int wss_sr_triangles(const WssSemiRegular *sr, int j, int32_t *tri)
{
    if (!sr || !tri || j < 0 || j > sr->levels)
        return WSS_ERR_INVAL;
    const int64_t n = (int64_t)1 << j;
    const int sh = sr->topo->finest - j;
    const int64_t nfine = (int64_t)1 << sr->topo->finest;
    for (int32_t t = 0; t < sr->nbf; t++) {
        const int32_t *g = sr->topo->grid + t * sr->topo->grid_size;
        for (int64_t v = 0; v < n; v++) {
            const int32_t *row0 = g + wss_grid_index(nfine, 0, v << sh);
            const int32_t *row1 = g + wss_grid_index(nfine, 0, (v + 1) << sh);
            for (int64_t u = 0; u < n - v; u++) {
                *tri++ = row0[u << sh];
                *tri++ = row0[(u + 1) << sh];
                *tri++ = row1[u << sh];
                if (u + 1 < n - v) {
                    *tri++ = row0[(u + 1) << sh];
                    *tri++ = row1[(u + 1) << sh];
                    *tri++ = row1[u << sh];
                }
            }
        }
    }
    return 0;
}

int32_t wss_sr_vertex(const WssSemiRegular *sr, int j, int32_t t, int32_t u, int32_t v)
{
    if (!sr || j < 0 || j > sr->levels || t < 0 || t >= sr->nbf || u < 0 || v < 0 ||
        (int64_t)u + v > ((int64_t)1 << j))
        return -1;
    return wss_sr_id(sr, j, t, u, v);
}

int wss_sr_parent_edge(const WssSemiRegular *sr, int j, int32_t id, int32_t ab[2])
{
    if (!sr || !ab || j < 0 || j >= sr->levels || id < sr->nv[j] || id >= sr->nv[j + 1])
        return WSS_ERR_INVAL;
    const int32_t *o = sr->topo->odd[j] + 4 * (int64_t)(id - sr->nv[j]);
    ab[0] = o[0];
    ab[1] = o[1];
    return 0;
}

int wss_sr_to_mesh(const WssSemiRegular *sr, const WssLattice *lat, int j, int limit, WssMesh *out)
{
    if (!sr || !lat || !out || j < 0 || j > sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    if (sr->nf[j] > INT32_MAX)
        return WSS_ERR_LIMIT;
    int rc = wss_mesh_alloc(out, sr->nv[j], (int32_t)sr->nf[j]);
    if (rc)
        return rc;
    const int32_t *q = sr->pos[j];
    int32_t *lim = NULL;
    if (limit) {
        lim = malloc(3 * (size_t)sr->nv[j] * sizeof(int32_t));
        if (!lim || (rc = wss_loop_limit(sr, j, lim, NULL)) != 0) {
            free(lim);
            wss_mesh_free(out);
            return rc ? rc : WSS_ERR_NOMEM;
        }
        q = lim;
    }
    for (int32_t v = 0; v < sr->nv[j]; v++)
        wss_lattice_point(lat, q + 3 * (int64_t)v, out->pos + 3 * (int64_t)v);
    free(lim);
    return wss_sr_triangles(sr, j, out->tri);
}

int wss_subdivide_mesh(const WssMesh *in, int levels, int bits, int limit, WssMesh *out, char *err,
                       size_t errlen)
{
    if (!in || !out)
        return WSS_ERR_INVAL;
    WssLattice lat;
    int rc = wss_lattice_fit(in, bits ? bits : 16, &lat);
    if (rc)
        FAIL(rc, "cannot fit a %d-bit lattice to the mesh", bits ? bits : 16);
    WssSemiRegular *sr = NULL;
    rc = wss_sr_create(in->tri, in->nf, in->nv, levels, &sr, err, errlen);
    if (rc)
        return rc;
    int32_t *q = malloc(3 * (size_t)in->nv * sizeof(int32_t));
    if (!q) {
        wss_sr_free(sr);
        return WSS_ERR_NOMEM;
    }
    for (int32_t v = 0; v < in->nv; v++)
        wss_lattice_quantise(&lat, in->pos + 3 * (int64_t)v, q + 3 * (int64_t)v);
    rc = wss_sr_set_base(sr, q);
    free(q);
    for (int j = 0; j < levels && !rc; j++)
        rc = wss_loop_predict(sr, j);
    if (!rc)
        rc = wss_sr_to_mesh(sr, &lat, levels, limit, out);
    wss_sr_free(sr);
    if (rc && err && errlen)
        snprintf(err, errlen, "%s", wss_strerror(rc));
    return rc;
}
