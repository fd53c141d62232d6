/* The indexed triangle mesh: allocation, copies, bounds, compaction, and the
 * validation every mesh passes before the codec works on it (manifoldness by
 * sorting half-edges and joining the corners around each vertex into fans). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wss_codec.h"

int wss_mesh_alloc(WssMesh *m, int32_t nv, int32_t nf)
{
    if (!m)
        return WSS_ERR_INVAL;
    memset(m, 0, sizeof *m);
    if (nv < 0 || nf < 0 || nv > INT32_MAX / 3 || nf > INT32_MAX / 3)
        return WSS_ERR_LIMIT;
    /* Never malloc(0): an empty array is a valid non-NULL pointer here, so
     * callers need not tell "empty" from "failed". */
    m->pos = malloc((size_t)(nv ? nv : 1) * 3 * sizeof *m->pos);
    m->tri = malloc((size_t)(nf ? nf : 1) * 3 * sizeof *m->tri);
    if (!m->pos || !m->tri) {
        free(m->pos);
        free(m->tri);
        m->pos = NULL;
        m->tri = NULL;
        return WSS_ERR_NOMEM;
    }
    m->nv = nv;
    m->nf = nf;
    return WSS_OK;
}

void wss_mesh_free(WssMesh *m)
{
    if (!m)
        return;
    free(m->pos);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

int wss_mesh_copy(WssMesh *dst, const WssMesh *src)
{
    if (!dst || !src)
        return WSS_ERR_INVAL;
    int r = wss_mesh_alloc(dst, src->nv, src->nf);
    if (r < 0)
        return r;
    if (src->nv)
        memcpy(dst->pos, src->pos, (size_t)src->nv * 3 * sizeof *dst->pos);
    if (src->nf)
        memcpy(dst->tri, src->tri, (size_t)src->nf * 3 * sizeof *dst->tri);
    return WSS_OK;
}

void wss_mesh_bounds(const WssMesh *m, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = m && m->nv ? m->pos[k] : 0.0;
        hi[k] = lo[k];
    }
    if (!m)
        return;
    for (int32_t v = 1; v < m->nv; v++)
        for (int k = 0; k < 3; k++) {
            double x = m->pos[3 * v + k];
            if (x < lo[k])
                lo[k] = x;
            if (x > hi[k])
                hi[k] = x;
        }
}

int wss_mesh_compact(WssMesh *m)
{
    if (!m || (m->nv && !m->pos) || (m->nf && !m->tri))
        return WSS_ERR_INVAL;
    for (int64_t c = 0; c < 3 * (int64_t)m->nf; c++)
        if (m->tri[c] < 0 || m->tri[c] >= m->nv)
            return WSS_ERR_INDEX;
    int32_t *map = malloc((size_t)(m->nv ? m->nv : 1) * sizeof *map);
    if (!map)
        return WSS_ERR_NOMEM;
    for (int32_t v = 0; v < m->nv; v++)
        map[v] = -1;
    for (int64_t c = 0; c < 3 * (int64_t)m->nf; c++)
        map[m->tri[c]] = 0;
    /* Renumber in the old order, so that a compacted mesh keeps its vertex
     * order and compacting twice changes nothing. */
    int32_t n = 0;
    for (int32_t v = 0; v < m->nv; v++) {
        if (map[v] < 0)
            continue;
        if (n != v)
            memcpy(m->pos + 3 * (size_t)n, m->pos + 3 * (size_t)v, 3 * sizeof *m->pos);
        map[v] = n++;
    }
    for (int64_t c = 0; c < 3 * (int64_t)m->nf; c++)
        m->tri[c] = map[m->tri[c]];
    free(map);
    m->nv = n;
    return WSS_OK;
}

/* ------------------------------------------------------------ validation */

static int fail(char *err, size_t errlen, int code, const char *what, const char *fmt, ...)
{
    if (err && errlen) {
        int n = snprintf(err, errlen, "%s: ", what ? what : "mesh");
        if (n >= 0 && (size_t)n < errlen) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
            va_end(ap);
        }
    }
    return code;
}

/* One half-edge: the undirected edge as (low << 32 | high), and the corner
 * it starts from (3 * face + k runs from corner k to corner k + 1). */
typedef struct {
    uint64_t key;
    int64_t corner;
} HalfEdge;

/* LSD radix sort on the 62-bit keys, 16 bits a pass: linear in the number
 * of half-edges, and stable, so equal edges stay in face order. */
static int sort_halfedges(HalfEdge *a, size_t n)
{
    HalfEdge *tmp = malloc((n ? n : 1) * sizeof *tmp);
    size_t *count = malloc(65536 * sizeof *count);
    if (!tmp || !count) {
        free(tmp);
        free(count);
        return WSS_ERR_NOMEM;
    }
    /* An even number of passes ping-pongs the data back into a. */
    HalfEdge *src = a, *dst = tmp;
    for (int pass = 0; pass < 4; pass++) {
        int shift = 16 * pass;
        memset(count, 0, 65536 * sizeof *count);
        for (size_t i = 0; i < n; i++)
            count[(src[i].key >> shift) & 0xffff]++;
        size_t sum = 0;
        for (size_t d = 0; d < 65536; d++) {
            size_t c = count[d];
            count[d] = sum;
            sum += c;
        }
        for (size_t i = 0; i < n; i++)
            dst[count[(src[i].key >> shift) & 0xffff]++] = src[i];
        HalfEdge *t = src;
        src = dst;
        dst = t;
    }
    free(tmp);
    free(count);
    return WSS_OK;
}

static int64_t find_root(int64_t *parent, int64_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static void join(int64_t *parent, int64_t a, int64_t b)
{
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) {
        if (a < b)
            parent[b] = a;
        else
            parent[a] = b;
    }
}

/* Corner of face f (given by one of its corners' vertex) at vertex v. */
static int64_t corner_at(const int32_t *tri, int64_t f, int32_t v)
{
    for (int k = 0; k < 3; k++)
        if (tri[3 * f + k] == v)
            return 3 * f + k;
    return -1;
}

static int check_topology(const WssMesh *m, const char *what, char *err, size_t errlen)
{
    const int32_t *t = m->tri;
    size_t nh = 3 * (size_t)m->nf;
    HalfEdge *he = malloc((nh ? nh : 1) * sizeof *he);
    int64_t *parent = malloc((nh ? nh : 1) * sizeof *parent);
    int32_t *root_of = malloc((size_t)(m->nv ? m->nv : 1) * sizeof *root_of);
    int r = WSS_OK;
    if (!he || !parent || !root_of) {
        r = WSS_ERR_NOMEM;
        goto done;
    }
    for (size_t c = 0; c < nh; c++) {
        uint64_t a = (uint64_t)t[c], b = (uint64_t)t[c - c % 3 + (c + 1) % 3];
        he[c].key = a < b ? (a << 32 | b) : (b << 32 | a);
        he[c].corner = (int64_t)c;
        parent[c] = (int64_t)c;
    }
    if ((r = sort_halfedges(he, nh)) < 0)
        goto done;

    for (size_t i = 0; i < nh;) {
        size_t j = i + 1;
        while (j < nh && he[j].key == he[i].key)
            j++;
        int32_t lo = (int32_t)(he[i].key >> 32), hi = (int32_t)(he[i].key & 0xffffffffu);
        if (j - i > 2) {
            r = fail(err, errlen, WSS_ERR_NONMANIFOLD_EDGE, what,
                     "edge %d-%d has %zu faces (faces %lld, %lld, %lld)", lo, hi, j - i,
                     (long long)(he[i].corner / 3), (long long)(he[i + 1].corner / 3),
                     (long long)(he[i + 2].corner / 3));
            goto done;
        }
        if (j - i == 2) {
            int64_t c0 = he[i].corner, c1 = he[i + 1].corner;
            int32_t from0 = t[c0], from1 = t[c1];
            if (from0 == from1) {
                int32_t to = from0 == lo ? hi : lo;
                r = fail(err, errlen, WSS_ERR_NONMANIFOLD_EDGE, what,
                         "faces %lld and %lld both run edge %d->%d the same way "
                         "(inconsistent orientation)",
                         (long long)(c0 / 3), (long long)(c1 / 3), from0, to);
                goto done;
            }
            /* The two faces meet across this edge, so around each endpoint
             * their corners belong to the same fan. */
            int64_t f0 = c0 / 3, f1 = c1 / 3;
            join(parent, corner_at(t, f0, lo), corner_at(t, f1, lo));
            join(parent, corner_at(t, f0, hi), corner_at(t, f1, hi));
        }
        i = j;
    }

    for (int32_t v = 0; v < m->nv; v++)
        root_of[v] = -1;
    for (size_t c = 0; c < nh; c++) {
        int64_t rt = find_root(parent, (int64_t)c);
        int32_t v = t[c];
        /* A fan's root is its lowest corner, which fits in int32 only for
         * nf < 2^31 / 3; nf is bounded by that in wss_mesh_alloc. */
        if (root_of[v] < 0) {
            root_of[v] = (int32_t)rt;
        } else if (root_of[v] != (int32_t)rt) {
            r = fail(err, errlen, WSS_ERR_NONMANIFOLD_VERTEX, what,
                     "vertex %d is shared by faces %lld and %lld that are in different "
                     "fans (bowtie)",
                     v, (long long)(root_of[v] / 3), (long long)(rt / 3));
            goto done;
        }
    }
done:
    free(he);
    free(parent);
    free(root_of);
    return r;
}

int wss_mesh_validate(const WssMesh *m, const char *what, char *err, size_t errlen)
{
    if (err && errlen)
        err[0] = '\0';
    if (!m || m->nv < 0 || m->nf < 0 || (m->nv && !m->pos) || (m->nf && !m->tri))
        return fail(err, errlen, WSS_ERR_INVAL, what, "not a mesh (NULL arrays or negative counts)");
    if (m->nf == 0 || m->nv == 0)
        return fail(err, errlen, WSS_ERR_EMPTY, what, "no faces (%d vertices, %d faces)", m->nv,
                    m->nf);
    if (m->nf > INT32_MAX / 3)
        return fail(err, errlen, WSS_ERR_LIMIT, what, "%d faces is too many", m->nf);
    for (int32_t v = 0; v < m->nv; v++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(m->pos[3 * v + k]))
                return fail(err, errlen, WSS_ERR_NONFINITE, what,
                            "vertex %d has a non-finite coordinate (%c = %g)", v, "xyz"[k],
                            m->pos[3 * v + k]);
    for (int32_t f = 0; f < m->nf; f++) {
        const int32_t *c = m->tri + 3 * (size_t)f;
        for (int k = 0; k < 3; k++)
            if (c[k] < 0 || c[k] >= m->nv)
                return fail(err, errlen, WSS_ERR_INDEX, what,
                            "face %d refers to vertex %d, outside 0..%d", f, c[k], m->nv - 1);
        if (c[0] == c[1] || c[1] == c[2] || c[2] == c[0])
            return fail(err, errlen, WSS_ERR_DEGENERATE, what, "face %d repeats vertex %d", f,
                        c[0] == c[1] || c[0] == c[2] ? c[0] : c[1]);
        const double *a = m->pos + 3 * (size_t)c[0], *b = m->pos + 3 * (size_t)c[1],
                     *d = m->pos + 3 * (size_t)c[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        /* Exactly zero only: thin but real triangles (slivers) are the
         * decimator's business, not a reason to reject a file. */
        if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0)
            return fail(err, errlen, WSS_ERR_DEGENERATE, what,
                        "face %d (vertices %d %d %d) has zero area", f, c[0], c[1], c[2]);
    }
    return check_topology(m, what, err, errlen);
}
