/* Subdivision codes and the selection they drive: Tack et al. 2004, section
 * 5.2.2, Figure 11 (codes and their three cases), Figure 12 (refinement
 * around split edges without cracks) and Figure 13 (inheritance).
 *
 * Why it is crack-free. A corner of a triangle is hot when it lies on a split
 * base edge. A triangle refines when it has a hot corner, and an edge gains
 * its midpoint exactly when one of its end points is hot. That rule reads
 * only the edge, so the two triangles beside an edge always agree on it:
 * with one hot corner the triangle keeps that corner's child and closes the
 * remaining quadrilateral with two temporary triangles (Figure 11.2); with two
 * or more every edge has its midpoint and the four children are drawn, those
 * with a hot corner refined further (Figure 11.4, 11.8). The midpoint of an
 * edge is hot exactly when the edge lies on a split base edge, and a child's
 * inner edges lie on one only when all three of the mother's do, which is
 * what the inheritance below writes down. */
#include <stdlib.h>
#include <string.h>

#include "sr_internal.h"
#include "adapt_internal.h"
#include "wss_adapt.h"

#define HOT_MASK 0x07u
#define SPLIT_MASK 0x38u

static int popcount3(unsigned x)
{
    return (int)(x & 1u) + (int)((x >> 1) & 1u) + (int)((x >> 2) & 1u);
}

unsigned wss_adapt_child_code(unsigned c, int i)
{
    const unsigned h0 = c & 1u, h1 = (c >> 1) & 1u, h2 = (c >> 2) & 1u;
    const unsigned s0 = (c >> 3) & 1u, s1 = (c >> 4) & 1u, s2 = (c >> 5) & 1u;
    const unsigned full = s0 & s1 & s2; /* inner edges lie on split edges only then */
    unsigned hot, split;
    switch (i) {
    case 0: /* (c0, m0, m2) */
        hot = h0 | s0 << 1 | s2 << 2;
        split = s0 | full << 1 | s2 << 2;
        break;
    case 1: /* (m0, c1, m1) */
        hot = s0 | h1 << 1 | s1 << 2;
        split = s0 | s1 << 1 | full << 2;
        break;
    case 2: /* (m2, m1, c2) */
        hot = s2 | s1 << 1 | h2 << 2;
        split = full | s1 << 1 | s2 << 2;
        break;
    default: /* (m0, m1, m2) */
        hot = s0 | s1 << 1 | s2 << 2;
        split = full | full << 1 | full << 2;
        break;
    }
    return hot | split << 3;
}

unsigned wss_adapt_code4(unsigned c)
{
    const int k = popcount3(c & HOT_MASK);
    if (k == 0)
        return 0;
    if (k == 1)
        return c & HOT_MASK;
    unsigned code = 0;
    for (int i = 0; i < 4; i++)
        if (wss_adapt_child_code(c, i) & HOT_MASK)
            code |= 1u << i;
    return code;
}

int wss_adapt_codes_from_edges(const WssSemiRegular *sr, const uint8_t *split, const uint8_t *drop,
                               uint8_t *codes)
{
    if (!sr || !split || !codes)
        return WSS_ERR_INVAL;
    uint8_t *vhot = calloc((size_t)sr->nbv, 1);
    if (!vhot)
        return WSS_ERR_NOMEM;
    for (int32_t e = 0; e < sr->nbe; e++)
        if (split[e])
            vhot[sr->base_edge[2 * e]] = vhot[sr->base_edge[2 * e + 1]] = 1;
    for (int32_t t = 0; t < sr->nbf; t++) {
        unsigned c = 0;
        for (int i = 0; i < 3; i++) {
            if (vhot[sr->base_tri[3 * t + i]])
                c |= WSS_ADAPT_HOT(i);
            if (split[sr->face_edge[3 * t + i]])
                c |= WSS_ADAPT_SPLIT(i);
        }
        if (drop && drop[t])
            c |= WSS_ADAPT_DROP;
        codes[t] = (uint8_t)c;
    }
    free(vhot);
    return 0;
}

/* ------------------------------------------------------------ counting */

typedef WssAdaptCountTable CountTable;

void wss_adapt_count_table(CountTable *ct, int levels)
{
    for (unsigned c = 0; c < 64; c++)
        ct->tris[c][0] = 1, ct->depth[c][0] = 0;
    for (int r = 1; r <= levels; r++) {
        for (unsigned c = 0; c < 64; c++) {
            const int k = popcount3(c & HOT_MASK);
            if (k == 0) {
                ct->tris[c][r] = 1, ct->depth[c][r] = 0;
            } else if (k == 1) {
                const int i = (c & 1u) ? 0 : (c & 2u) ? 1 : 2;
                const unsigned ch = wss_adapt_child_code(c, i);
                ct->tris[c][r] = 2 + ct->tris[ch][r - 1];
                ct->depth[c][r] = (int8_t)(1 + ct->depth[ch][r - 1]);
            } else {
                int64_t n = 0;
                int8_t d = 0;
                for (int i = 0; i < 4; i++) {
                    const unsigned ch = wss_adapt_child_code(c, i);
                    n += ct->tris[ch][r - 1];
                    if (ct->depth[ch][r - 1] > d)
                        d = ct->depth[ch][r - 1];
                }
                ct->tris[c][r] = n;
                ct->depth[c][r] = (int8_t)(1 + d);
            }
        }
    }
}

/* New vertices inside base edge e at `level`: 2^level - 1 on a split edge;
 * otherwise each hot end point refines the triangles at it, one halving per
 * level towards that end (the first midpoint shared when both ends are hot). */
int64_t wss_adapt_edge_vertices(int level, int split, int hot_ends)
{
    if (level == 0)
        return 0;
    if (split)
        return ((int64_t)1 << level) - 1;
    return hot_ends == 0 ? 0 : hot_ends == 1 ? level : 2 * level - 1;
}

int wss_adapt_count(const WssSemiRegular *sr, int level, const uint8_t *codes, int64_t *triangles,
                    int64_t *vertices)
{
    if (!sr || !codes || level < 0 || level > WSS_MAX_LEVELS)
        return WSS_ERR_INVAL;
    CountTable ct;
    wss_adapt_count_table(&ct, level);
    return wss_adapt_count_with(sr, level, codes, &ct, triangles, vertices);
}

int wss_adapt_count_with(const WssSemiRegular *sr, int level, const uint8_t *codes,
                         const CountTable *ctp, int64_t *triangles, int64_t *vertices)
{
    if (!sr || !codes || !ctp || level < 0 || level > WSS_MAX_LEVELS)
        return WSS_ERR_INVAL;
    int64_t nf = 0;
    for (int32_t t = 0; t < sr->nbf; t++)
        if (!(codes[t] & WSS_ADAPT_DROP))
            nf += ctp->tris[codes[t] & 0x3f][level];
    if (triangles)
        *triangles = nf;
    if (!vertices)
        return 0;
    /* Each base edge is counted once, by the lower-numbered kept face beside
     * it (both faces agree on its hot ends and split state by construction);
     * base vertices are all used unless some face is dropped. */
    int any_drop = 0;
    for (int32_t t = 0; t < sr->nbf && !any_drop; t++)
        any_drop = (codes[t] & WSS_ADAPT_DROP) != 0;
    uint8_t *vkept = any_drop ? calloc((size_t)sr->nbv, 1) : NULL;
    if (any_drop && !vkept)
        return WSS_ERR_NOMEM;
    int64_t nv = any_drop ? 0 : sr->nbv;
    for (int32_t t = 0; t < sr->nbf; t++) {
        const unsigned c = codes[t];
        if (c & WSS_ADAPT_DROP)
            continue;
        int64_t boundary = 3;
        for (int k = 0; k < 3; k++) {
            const int32_t e = sr->face_edge[3 * t + k];
            const int hot_ends = (int)((c >> k) & 1u) + (int)((c >> ((k + 1) % 3)) & 1u);
            const int64_t ev = wss_adapt_edge_vertices(level, (c & WSS_ADAPT_SPLIT(k)) != 0, hot_ends);
            const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
            const int32_t other = f0 == t ? f1 : f0;
            if (other < 0 || (codes[other] & WSS_ADAPT_DROP) || t < other)
                nv += ev;
            if (vkept)
                vkept[sr->base_tri[3 * t + k]] = 1;
            boundary += ev;
        }
        /* The patch is a triangulated disk: V = 1 + (F + B) / 2 (Euler). */
        nv += 1 + (ctp->tris[c & 0x3f][level] - boundary) / 2;
    }
    if (vkept) {
        for (int32_t v = 0; v < sr->nbv; v++)
            nv += vkept[v];
        free(vkept);
    }
    *vertices = nv;
    return 0;
}

/* wss_adapt_count_with for every level 0..max_level in one pass over the
 * base (the options list every level of each eps_t; the codes, hot ends and
 * split states are read once, not once per level). */
int wss_adapt_count_levels(const WssSemiRegular *sr, int max_level, const uint8_t *codes,
                           const CountTable *ctp, int64_t *triangles, int64_t *vertices)
{
    if (!sr || !codes || !ctp || !triangles || !vertices || max_level < 0 ||
        max_level > WSS_MAX_LEVELS)
        return WSS_ERR_INVAL;
    int any_drop = 0;
    for (int32_t t = 0; t < sr->nbf && !any_drop; t++)
        any_drop = (codes[t] & WSS_ADAPT_DROP) != 0;
    uint8_t *vkept = any_drop ? calloc((size_t)sr->nbv, 1) : NULL;
    if (any_drop && !vkept)
        return WSS_ERR_NOMEM;
    for (int l = 0; l <= max_level; l++)
        triangles[l] = 0, vertices[l] = any_drop ? 0 : sr->nbv;
    for (int32_t t = 0; t < sr->nbf; t++) {
        const unsigned c = codes[t];
        if (c & WSS_ADAPT_DROP)
            continue;
        int64_t boundary[WSS_MAX_LEVELS + 1];
        for (int l = 0; l <= max_level; l++)
            boundary[l] = 3;
        for (int k = 0; k < 3; k++) {
            const int32_t e = sr->face_edge[3 * t + k];
            const int hot_ends = (int)((c >> k) & 1u) + (int)((c >> ((k + 1) % 3)) & 1u);
            const int split = (c & WSS_ADAPT_SPLIT(k)) != 0;
            const int32_t f0 = sr->edge_face[2 * e], f1 = sr->edge_face[2 * e + 1];
            const int32_t other = f0 == t ? f1 : f0;
            const int mine = other < 0 || (codes[other] & WSS_ADAPT_DROP) || t < other;
            for (int l = 1; l <= max_level; l++) {
                const int64_t ev = wss_adapt_edge_vertices(l, split, hot_ends);
                if (mine)
                    vertices[l] += ev;
                boundary[l] += ev;
            }
            if (vkept)
                vkept[sr->base_tri[3 * t + k]] = 1;
        }
        for (int l = 0; l <= max_level; l++) {
            const int64_t f = ctp->tris[c & 0x3f][l];
            triangles[l] += f;
            vertices[l] += 1 + (f - boundary[l]) / 2;
        }
    }
    if (vkept) {
        int64_t kept = 0;
        for (int32_t v = 0; v < sr->nbv; v++)
            kept += vkept[v];
        for (int l = 0; l <= max_level; l++)
            vertices[l] += kept;
        free(vkept);
    }
    return 0;
}

int wss_adapt_needed(const WssSemiRegular *sr, int level, const uint8_t *codes, int8_t *need,
                     int64_t *points)
{
    if (!sr || !codes || !need || level < 0 || level > sr->levels)
        return WSS_ERR_INVAL;
    CountTable ct;
    wss_adapt_count_table(&ct, level);
    int64_t total = 0;
    for (int32_t t = 0; t < sr->nbf; t++) {
        if (codes[t] & WSS_ADAPT_DROP) {
            need[t] = -1;
            continue;
        }
        need[t] = ct.depth[codes[t] & 0x3f][level];
        total += wss_grid_points((int64_t)1 << need[t]);
    }
    if (points)
        *points = total;
    return 0;
}

/* ------------------------------------------------------------ selection */

typedef struct Walk {
    const WssSemiRegular *sr;
    int level;
    int32_t t;
    int32_t *tri;
    int64_t nf, max;
    int8_t *vlevel;  /* ids: vertex levels; templates (grid): triangle levels */
    int grid;        /* 1: write indices into a base triangle's finest grid, not ids */
} Walk;

static void emit(Walk *w, int j, const int64_t uv[6])
{
    if (w->nf >= w->max) {
        w->nf++; /* counted, not written: the caller reports the limit */
        return;
    }
    int32_t *o = w->tri + 3 * w->nf;
    if (w->grid) {
        const int sh = w->sr->topo->finest - j;
        const int64_t n = (int64_t)1 << w->sr->topo->finest;
        for (int i = 0; i < 3; i++)
            o[i] = (int32_t)wss_grid_index(n, uv[2 * i] << sh, uv[2 * i + 1] << sh);
        w->vlevel[w->nf++] = (int8_t)j;
        return;
    }
    w->nf++;
    for (int i = 0; i < 3; i++) {
        o[i] = wss_sr_id(w->sr, j, w->t, uv[2 * i], uv[2 * i + 1]);
        if (w->vlevel && w->vlevel[o[i]] < j)
            w->vlevel[o[i]] = (int8_t)j;
    }
}

/* The triangle with corners uv (level-j lattice points, counter-clockwise)
 * and code byte c: drawn whole, or as Figure 11's children and temporary
 * triangles, recursively. */
static void walk(Walk *w, int j, unsigned c, const int64_t uv[6])
{
    const int k = popcount3(c & HOT_MASK);
    if (j == w->level || k == 0) {
        emit(w, j, uv);
        return;
    }
    int64_t cc[6], m[6]; /* corners and edge midpoints at level j + 1 */
    for (int i = 0; i < 3; i++) {
        const int n = (i + 1) % 3;
        cc[2 * i] = 2 * uv[2 * i], cc[2 * i + 1] = 2 * uv[2 * i + 1];
        m[2 * i] = uv[2 * i] + uv[2 * n], m[2 * i + 1] = uv[2 * i + 1] + uv[2 * n + 1];
    }
#define SET(dst, src) (dst)[0] = (src)[0], (dst)[1] = (src)[1]
    /* Child i's corners in the order wss_adapt_child_code numbers them. */
    int64_t ch[4][6];
    SET(ch[0], cc), SET(ch[0] + 2, m), SET(ch[0] + 4, m + 4);
    SET(ch[1], m), SET(ch[1] + 2, cc + 2), SET(ch[1] + 4, m + 2);
    SET(ch[2], m + 4), SET(ch[2] + 2, m + 2), SET(ch[2] + 4, cc + 4);
    SET(ch[3], m), SET(ch[3] + 2, m + 2), SET(ch[3] + 4, m + 4);
    if (k == 1) {
        const int i = (c & 1u) ? 0 : (c & 2u) ? 1 : 2;
        const int n = (i + 1) % 3, p = (i + 2) % 3;
        walk(w, j + 1, wss_adapt_child_code(c, i), ch[i]);
        /* The quadrilateral m_i, c_n, c_p, m_p split along m_i c_p (Figure 11.2's dbc, dcf). */
        int64_t q[6];
        SET(q, m + 2 * i), SET(q + 2, cc + 2 * n), SET(q + 4, cc + 2 * p);
        emit(w, j + 1, q);
        SET(q, m + 2 * i), SET(q + 2, cc + 2 * p), SET(q + 4, m + 2 * p);
        emit(w, j + 1, q);
        return;
    }
    for (int i = 0; i < 4; i++)
        walk(w, j + 1, wss_adapt_child_code(c, i), ch[i]);
#undef SET
}

int wss_adapt_select(const WssSemiRegular *sr, int level, const uint8_t *codes, int32_t *tri,
                     int64_t max_tri, int64_t *nf, int8_t *vlevel)
{
    if (!sr || !codes || !nf || (!tri && max_tri > 0) || level < 0 || level > sr->levels)
        return WSS_ERR_INVAL;
    if (vlevel)
        memset(vlevel, -1, (size_t)sr->nv[level]);
    Walk w = {.sr = sr, .level = level, .tri = tri, .max = max_tri, .vlevel = vlevel};
    for (int32_t t = 0; t < sr->nbf; t++) {
        if (codes[t] & WSS_ADAPT_DROP)
            continue;
        w.t = t;
        const int64_t uv[6] = {0, 0, 1, 0, 0, 1};
        walk(&w, 0, codes[t] & 0x3f, uv);
    }
    *nf = w.nf;
    return w.nf > max_tri ? WSS_ERR_LIMIT : 0;
}

int wss_adapt_mesh(const WssSemiRegular *sr, const WssLattice *lat, int level, const int32_t *tri,
                   int64_t nf, const int8_t *vlevel, WssMesh *out, int32_t **vmap)
{
    if (!sr || !lat || !out || (!tri && nf > 0) || !vlevel || level < 0 || level > sr->levels ||
        nf > INT32_MAX)
        return WSS_ERR_INVAL;
    const int32_t nvl = sr->nv[level];
    int32_t *remap = malloc((size_t)nvl * sizeof *remap);
    if (!remap)
        return WSS_ERR_NOMEM;
    memset(remap, -1, (size_t)nvl * sizeof *remap);
    int32_t nv = 0;
    for (int64_t i = 0; i < 3 * nf; i++) {
        if (tri[i] < 0 || tri[i] >= nvl || vlevel[tri[i]] < 0 || !sr->pos[vlevel[tri[i]]]) {
            free(remap);
            return WSS_ERR_INVAL;
        }
        if (remap[tri[i]] < 0)
            remap[tri[i]] = nv++;
    }
    int rc = wss_mesh_alloc(out, nv, (int32_t)nf);
    int32_t *ids = vmap ? malloc((size_t)(nv ? nv : 1) * sizeof *ids) : NULL;
    if (rc || (vmap && !ids)) {
        free(remap), free(ids);
        wss_mesh_free(out);
        return rc ? rc : WSS_ERR_NOMEM;
    }
    for (int64_t i = 0; i < 3 * nf; i++) {
        const int32_t id = tri[i], o = remap[id];
        out->tri[i] = o;
        if (ids)
            ids[o] = id;
        wss_lattice_point(lat, sr->pos[vlevel[id]] + 3 * (size_t)id, out->pos + 3 * (size_t)o);
    }
    free(remap);
    if (vmap)
        *vmap = ids;
    return 0;
}

/* ------------------------------------------------------------ templates */

/* The fast selection: a base triangle's drawn triangles depend on its code
 * byte and the level only, so they are walked once per (code, level) into a
 * template of grid indices, and selecting is copying templates through each
 * base triangle's grid of vertex ids. Bit-identical to wss_adapt_select
 * (test_adapt compares them). */
int wss_adapt_templates_build(const WssSemiRegular *sr, int level, WssAdaptTemplates *out)
{
    if (!sr || !out || level < 0 || level > sr->levels)
        return WSS_ERR_INVAL;
    memset(out, 0, sizeof *out);
    CountTable ct;
    wss_adapt_count_table(&ct, level);
    int64_t total = 0;
    for (unsigned c = 0; c < 64; c++) {
        out->first[c] = total;
        total += ct.tris[c][level];
    }
    out->first[64] = total;
    out->level = level;
    out->index = malloc((size_t)(3 * total) * sizeof *out->index);
    out->tri_level = malloc((size_t)total);
    if (!out->index || !out->tri_level) {
        wss_adapt_templates_free(out);
        return WSS_ERR_NOMEM;
    }
    for (unsigned c = 0; c < 64; c++) {
        Walk w = {.sr = sr, .level = level, .tri = out->index + 3 * out->first[c],
                  .max = ct.tris[c][level], .vlevel = out->tri_level + out->first[c], .grid = 1};
        const int64_t uv[6] = {0, 0, 1, 0, 0, 1};
        walk(&w, 0, c, uv);
    }
    return 0;
}

void wss_adapt_templates_free(WssAdaptTemplates *t)
{
    if (!t)
        return;
    free(t->index);
    free(t->tri_level);
    memset(t, 0, sizeof *t);
}

int wss_adapt_select_fast(const WssSemiRegular *sr, const WssAdaptTemplates *tp, const uint8_t *codes,
                          int32_t *tri, int64_t max_tri, int64_t *nf, int8_t *vlevel)
{
    if (!sr || !tp || !tp->index || !codes || !nf || (!tri && max_tri > 0) ||
        tp->level > sr->levels)
        return WSS_ERR_INVAL;
    if (vlevel)
        memset(vlevel, -1, (size_t)sr->nv[tp->level]);
    const int64_t G = sr->topo->grid_size;
    int64_t n = 0;
    for (int32_t t = 0; t < sr->nbf; t++) {
        if (codes[t] & WSS_ADAPT_DROP)
            continue;
        const unsigned c = codes[t] & 0x3f;
        const int64_t a = tp->first[c], b = tp->first[c + 1];
        if (n + (b - a) > max_tri) {
            n += b - a;
            continue;
        }
        const int32_t *g = sr->topo->grid + t * G;
        const int32_t *src = tp->index + 3 * a;
        int32_t *o = tri + 3 * n;
        for (int64_t i = 0; i < 3 * (b - a); i++)
            o[i] = g[src[i]];
        if (vlevel) {
            for (int64_t f = a; f < b; f++) {
                const int8_t j = tp->tri_level[f];
                for (int k = 0; k < 3; k++) {
                    int8_t *vl = vlevel + o[3 * (f - a) + k];
                    *vl = *vl < j ? j : *vl;
                }
            }
        }
        n += b - a;
    }
    *nf = n;
    return n > max_tri ? WSS_ERR_LIMIT : 0;
}
