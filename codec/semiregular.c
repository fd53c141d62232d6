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

/* Sorts the half-edge keys as qsort with cmp_halfedge would (the order is
 * total: no two entries compare equal), by a counting pass on the lower
 * endpoint and an insertion sort of each endpoint's few entries: the qsort
 * was most of wss_sr_create, which every decode runs. */
static int sort_halfedges(HalfEdgeKey *keys, int64_t nh, int32_t nbv)
{
    int64_t *start = calloc((size_t)nbv + 1, sizeof *start);
    HalfEdgeKey *tmp = malloc((size_t)nh * sizeof *tmp);
    if (!start || !tmp) {
        free(start);
        free(tmp);
        return WSS_ERR_NOMEM;
    }
    for (int64_t h = 0; h < nh; h++)
        start[(keys[h].key >> 32) + 1]++;
    for (int32_t v = 0; v < nbv; v++)
        start[v + 1] += start[v];
    for (int64_t h = 0; h < nh; h++)
        tmp[start[keys[h].key >> 32]++] = keys[h];
    /* start[v] is now the end of v's entries. */
    for (int64_t lo = 0, v = 0; v < nbv; lo = start[v++]) {
        if (start[v] - lo > 32) { /* a vertex of high valence: bound the work */
            qsort(tmp + lo, (size_t)(start[v] - lo), sizeof *tmp, cmp_halfedge);
            continue;
        }
        for (int64_t i = lo + 1; i < start[v]; i++) {
            const HalfEdgeKey x = tmp[i];
            int64_t k = i;
            for (; k > lo && cmp_halfedge(&tmp[k - 1], &x) > 0; k--)
                tmp[k] = tmp[k - 1];
            tmp[k] = x;
        }
    }
    memcpy(keys, tmp, (size_t)nh * sizeof *keys);
    free(start);
    free(tmp);
    return 0;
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
    if (sort_halfedges(keys, nh, sr->nbv)) {
        free(keys);
        return WSS_ERR_NOMEM;
    }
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

/* Orders of the vertices born inside a base triangle, one table per level. */
static int build_rank_tables(WssSemiRegular *sr)
{
    for (int b = 1; b <= sr->levels; b++) {
        const int64_t nb = (int64_t)1 << b;
        uint16_t *r = malloc((size_t)(2 * wss_fresh_per_face(b) + 1) * sizeof(uint16_t));
        if (!r)
            return WSS_ERR_NOMEM;
        sr->topo->rank_uv[b] = r;
        for (int64_t v = 1; v < nb; v++)
            for (int64_t u = 1; u < nb - v; u++)
                if ((u | v) & 1) {
                    *r++ = (uint16_t)u;
                    *r++ = (uint16_t)v;
                }
    }
    return 0;
}

static int local_edge(const WssSemiRegular *sr, int32_t f, int32_t e)
{
    return sr->face_edge[3 * f] == e ? 0 : sr->face_edge[3 * f + 1] == e ? 1 : 2;
}

static int ctz64(int64_t x)
{
    int z = 0;
    while (!(x & 1))
        x >>= 1, z++;
    return z;
}

static size_t grid_bytes(const WssSemiRegular *sr)
{
    return (size_t)sr->nbf * (size_t)wss_grid_points((int64_t)1 << sr->levels) * sizeof(int32_t);
}

/* The finest lattice map, filled directly: a point inside a triangle born at
 * level b with rank r there has id nv[b-1] + nbe 2^(b-1) + t fresh(b) + r, so
 * one template per grid position serves every triangle; points on base edges
 * are numbered along their edge from its lower endpoint. Into storage
 * (grid_bytes(sr) bytes, the caller's), or NULL: allocated. */
static int build_grid(WssSemiRegular *sr, int32_t *storage)
{
    struct WssSrTopology *tp = sr->topo;
    const int J = sr->levels;
    const int64_t nJ = (int64_t)1 << J, G = wss_grid_points(nJ);
    int64_t *tbase = malloc((size_t)G * sizeof *tbase);
    int64_t *tmul = malloc((size_t)G * sizeof *tmul);
    tp->grid = storage ? storage : wss_alloc_large(grid_bytes(sr));
    if (!tbase || !tmul || !tp->grid) {
        free(tbase);
        free(tmul);
        return WSS_ERR_NOMEM;
    }
    tp->finest = J;
    tp->grid_size = G;
    for (int b = 1; b <= J; b++) {
        const uint16_t *r = tp->rank_uv[b];
        const int64_t count = wss_fresh_per_face(b);
        const int64_t first = sr->nv[b - 1] + (int64_t)sr->nbe * ((int64_t)1 << (b - 1));
        for (int64_t i = 0; i < count; i++) {
            const int64_t L = wss_grid_index(nJ, (int64_t)r[2 * i] << (J - b), (int64_t)r[2 * i + 1] << (J - b));
            tbase[L] = first + i;
            tmul[L] = count;
        }
    }
    for (int64_t t = 0; t < sr->nbf; t++) {
        int32_t *g = tp->grid + t * G;
        for (int64_t v = 1; v < nJ; v++) {
            const int64_t L0 = wss_grid_index(nJ, 0, v);
            for (int64_t u = 1; u < nJ - v; u++)
                g[L0 + u] = (int32_t)(tbase[L0 + u] + t * tmul[L0 + u]);
        }
        g[wss_grid_index(nJ, 0, 0)] = sr->base_tri[3 * t];
        g[wss_grid_index(nJ, nJ, 0)] = sr->base_tri[3 * t + 1];
        g[wss_grid_index(nJ, 0, nJ)] = sr->base_tri[3 * t + 2];
        for (int k = 0; k < 3; k++) {
            const int32_t e = sr->face_edge[3 * t + k];
            const int forward = sr->base_tri[3 * t + k] == sr->base_edge[2 * e];
            for (int64_t s = 1; s < nJ; s++) {
                const int z = ctz64(s), b = J - z;
                const int64_t pos = (forward ? s : nJ - s) >> z;
                int64_t u, v;
                wss_edge_frame(k, nJ, s, 0, &u, &v);
                g[wss_grid_index(nJ, u, v)] =
                    (int32_t)(sr->nv[b - 1] + (int64_t)e * ((int64_t)1 << (b - 1)) + (pos - 1) / 2);
            }
        }
    }
    free(tbase);
    free(tmul);
    return 0;
}

static int create(const int32_t *tri, int32_t nbf, int32_t nbv, int levels, int grid,
                  WssSemiRegular **out, char *err, size_t errlen)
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
        rc = build_rank_tables(sr);
    if (!rc && grid)
        rc = build_grid(sr, NULL);
    if (rc) {
        if (rc == WSS_ERR_NOMEM && err && errlen)
            snprintf(err, errlen, "out of memory building the semi-regular mesh");
        wss_sr_free(sr);
        return rc;
    }
    *out = sr;
    return 0;
}

int wss_sr_create(const int32_t *tri, int32_t nbf, int32_t nbv, int levels, WssSemiRegular **out,
                  char *err, size_t errlen)
{
    return create(tri, nbf, nbv, levels, 1, out, err, errlen);
}

int wss_sr_create_topology(const int32_t *tri, int32_t nbf, int32_t nbv, int levels,
                           WssSemiRegular **out, char *err, size_t errlen)
{
    return create(tri, nbf, nbv, levels, 0, out, err, errlen);
}

void wss_sr_free(WssSemiRegular *sr)
{
    if (!sr)
        return;
    struct WssSrTopology *tp = sr->topo;
    if (tp) {
        if (!wss_page_block_holds(tp->block, tp->grid))
            wss_free_large(tp->grid);
        free(tp->fan_off);
        free(tp->fan_face);
        free(tp->fan_corner);
        free(tp->boundary_vertex);
        for (int j = 0; j <= WSS_MAX_LEVELS; j++)
            free(tp->rank_uv[j]);
        if (tp->block)
            wss_page_block_release(tp->block);
        else
            wss_free_large(tp->pos_arena);
        free(tp);
    }
    free(sr->base_tri);
    free(sr->base_edge);
    free(sr->edge_face);
    free(sr->face_edge);
    free(sr);
}

static int64_t positions_layout(WssSemiRegular *sr)
{
    int64_t total = 0;
    for (int j = 0; j <= sr->levels; j++) {
        sr->topo->pos_offset[j] = total;
        total += 3 * (int64_t)sr->nv[j];
    }
    return total;
}

int wss_sr_alloc_positions_zeroed(WssSemiRegular *sr)
{
    struct WssSrTopology *tp = sr->topo;
    if (tp->pos_arena)
        return 0;
    /* calloc: fresh zero pages from the system for a large block, without a
     * pass that would touch them all. */
    if (!(tp->pos_arena = calloc((size_t)positions_layout(sr), sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    return 0;
}

int wss_sr_alloc_positions_block(WssSemiRegular *sr, size_t scratch_bytes, size_t tail_bytes)
{
    struct WssSrTopology *tp = sr->topo;
    if (tp->pos_arena)
        return 0;
    const size_t grid = tp->grid ? 0 : (grid_bytes(sr) + 63) & ~(size_t)63;
    const size_t pos = ((size_t)positions_layout(sr) * sizeof(int32_t) + 63) & ~(size_t)63;
    const size_t scr = (scratch_bytes + 63) & ~(size_t)63;
    WssPageBlock *b = wss_page_block_new(grid + pos + scr + tail_bytes);
    if (!b)
        return WSS_ERR_NOMEM;
    tp->block = b;
    if (grid) {
        /* Written whole, first: its pages, the huge ones, mapped in one call. */
        wss_prefault(b->p, grid);
        const int rc = build_grid(sr, (int32_t *)(void *)b->p);
        if (rc)
            return rc;
    }
    tp->pos_arena = (int32_t *)(void *)(b->p + grid);
    tp->scratch = b->p + grid + pos;
    tp->scratch_bytes = scratch_bytes;
    tp->tail = b->p + grid + pos + scr;
    return 0;
}

int wss_sr_set_base(WssSemiRegular *sr, const int32_t *q)
{
    if (!sr || !q)
        return WSS_ERR_INVAL;
    struct WssSrTopology *tp = sr->topo;
    if (!tp->pos_arena) {
        const int64_t total = positions_layout(sr);
        if (!(tp->pos_arena = wss_alloc_large((size_t)total * sizeof(int32_t))))
            return WSS_ERR_NOMEM;
    }
    sr->pos[0] = tp->pos_arena;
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

int wss_sr_locate(const WssSemiRegular *sr, int32_t id, int *level, int32_t *t, int32_t *u,
                  int32_t *v)
{
    if (!sr || id < 0 || id >= sr->nv[sr->levels])
        return WSS_ERR_INVAL;
    const struct WssSrTopology *tp = sr->topo;
    if (id < sr->nbv) {
        const int k = tp->fan_corner[tp->fan_off[id]];
        *level = 0;
        *t = tp->fan_face[tp->fan_off[id]];
        *u = k == 1, *v = k == 2;
        return 0;
    }
    int b = 1;
    while (id >= sr->nv[b])
        b++;
    const int64_t h = (int64_t)1 << (b - 1), nb = 2 * h;
    int64_t off = id - sr->nv[b - 1];
    *level = b;
    if (off < (int64_t)sr->nbe * h) {
        const int32_t e = (int32_t)(off / h);
        const int64_t pos = 2 * (off % h) + 1;
        const int32_t f = sr->edge_face[2 * e] >= 0 ? sr->edge_face[2 * e] : sr->edge_face[2 * e + 1];
        const int k = local_edge(sr, f, e);
        const int forward = sr->base_tri[3 * f + k] == sr->base_edge[2 * e];
        int64_t uu, vv;
        wss_edge_frame(k, nb, forward ? pos : nb - pos, 0, &uu, &vv);
        *t = f, *u = (int32_t)uu, *v = (int32_t)vv;
        return 0;
    }
    off -= (int64_t)sr->nbe * h;
    const int64_t fresh = wss_fresh_per_face(b), r = off % fresh;
    *t = (int32_t)(off / fresh);
    *u = tp->rank_uv[b][2 * r];
    *v = tp->rank_uv[b][2 * r + 1];
    return 0;
}

int wss_sr_parent_edge(const WssSemiRegular *sr, int j, int32_t id, int32_t ab[2])
{
    if (!sr || !ab || j < 0 || j >= sr->levels || id < sr->nv[j] || id >= sr->nv[j + 1])
        return WSS_ERR_INVAL;
    int level;
    int32_t t, u, v;
    wss_sr_locate(sr, id, &level, &t, &u, &v);
    /* The midpoint of a lattice edge of level j: horizontal, vertical or diagonal. */
    int64_t ua = u / 2, va = v / 2, ub = ua, vb = va;
    if (!(v & 1))
        ub = ua + 1;
    else if (!(u & 1))
        vb = va + 1;
    else
        ua = ua + 1, vb = va + 1;
    ab[0] = wss_sr_id(sr, j, t, ua, va);
    ab[1] = wss_sr_id(sr, j, t, ub, vb);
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
