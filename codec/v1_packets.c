/* The packet layer of the version-1 stream (conformance/SPEC.md, 10.1 to
 * 10.5): the coding layout, the bit-plane coding of one packet under the
 * contexts of its (region, level) (significance, sign and refinement
 * decisions as in SPIHT and Shapiro's embedded zerotree coder, with the
 * parent in the edge tree of Khodakovsky, Schroeder and Sweldens 2000, and
 * one decision for a quiet group of coefficients as in the run mode of
 * EBCOT's cleanup pass), and the section tables with the one walk over
 * them. */
#include <stdlib.h>
#include <string.h>

#include "sr_internal.h"
#include "stream_internal.h"
#include "v1_packets.h"

int wss_v1_get_varint(const uint8_t *p, size_t n, size_t *pos, uint32_t *out)
{
    uint64_t v = 0;
    for (int i = 0; i < 5; i++) {
        if (*pos >= n)
            return 0;
        const uint8_t b = p[(*pos)++];
        v |= (uint64_t)(b & 0x7F) << (7 * i);
        if (!(b & 0x80)) {
            if (v > UINT32_MAX || (i > 0 && b == 0))
                return 0; /* too large, or not the shortest form */
            *out = (uint32_t)v;
            return 1;
        }
    }
    return 0;
}

/* ------------------------------------------------------ coding layout */

/* Zeroed memory for a layout array: from lo->arena while it lasts (zero
 * already: it is handed out once, in order), else from the heap. */
static void *lo_calloc(Layout *lo, size_t bytes)
{
    const size_t n = (bytes + 63) & ~(size_t)63;
    if (lo->arena && n <= lo->arena_size - lo->arena_used) {
        void *p = lo->arena + lo->arena_used;
        lo->arena_used += n;
        return p;
    }
    return calloc(bytes ? bytes : 1, 1);
}

static void lo_free(const Layout *lo, void *p)
{
    const uint8_t *b = p;
    if (!(lo->arena && b >= lo->arena && b < lo->arena + lo->arena_size))
        free(p);
}

void wss_v1_layout_free(Layout *lo)
{
    lo_free(lo, lo->face_region);
    lo_free(lo, lo->owner);
    for (int j = 0; j <= WSS_MAX_LEVELS; j++) {
        lo_free(lo, lo->reg_off[j]);
        lo_free(lo, lo->reg_ids[j]);
        lo_free(lo, lo->parent[j]);
        lo_free(lo, lo->border[j]);
    }
    memset(lo, 0, sizeof *lo);
}

/* The parent of an odd vertex at local position (a, b) of its level-(j-2)
 * lattice cell (level-j units, 0 <= a, b < 4, one of them odd): the midpoint
 * of the level-(j-2) edge that its level-(j-1) edge halves or runs parallel
 * to (SPEC 10.4). */
static void parent_in_cell(int a, int b, int *pa, int *pb)
{
    if (b == 0)
        *pa = 2, *pb = 0;
    else if (a == 0)
        *pa = 0, *pb = 2;
    else if (a + b == 4)
        *pa = 2, *pb = 2;
    else if (a + b < 4) /* up cell: (1,2) (2,1) (1,1) */
        *pa = a == 1 && b == 2 ? 2 : a == 2 ? 0 : 2, *pb = a == 1 && b == 2 ? 0 : a == 2 ? 2 : 2;
    else /* down cell: (3,3) (3,2) (2,3) */
        *pa = a == 3 && b == 3 ? 2 : a == 3 ? 2 : 4, *pb = a == 3 && b == 3 ? 2 : a == 3 ? 4 : 2;
}

/* The level-j points of base edge e, a seam, set to distance 0 in d (the
 * points taken from face h, one of the edge's two faces). */
static inline void mark_seam(const WssSemiRegular *sr, int j, int32_t h, int32_t e, uint8_t *d)
{
    const int64_t n = (int64_t)1 << j;
    const int k = sr->face_edge[3 * h] == e ? 0 : sr->face_edge[3 * h + 1] == e ? 1 : 2;
    for (int64_t s = 0; s <= n; s++) {
        int64_t u, v;
        wss_edge_frame(k, n, s, 0, &u, &v);
        d[wss_sr_id(sr, j, h, u, v)] = 0;
    }
}

/* One Bellman-Ford relaxation of the edge a-b, both ways; 255 is a
 * distance not reached yet. */
static inline void relax_edge(uint8_t *d, int32_t a, int32_t b)
{
    if (d[b] < 255 && d[b] + 1 < d[a])
        d[a] = (uint8_t)(d[b] + 1);
    if (d[a] < 255 && d[a] + 1 < d[b])
        d[b] = (uint8_t)(d[a] + 1);
}

/* Border vertices of level j (SPEC 10.3): those within w = wss_v1_border_width
 * level-j edges of a seam vertex, one on a base edge whose two faces lie in
 * different regions (the only vertices on faces of two regions). Distances
 * by Bellman-Ford rounds over every base face's lattice: every level-j edge
 * lies in a base face, so w rounds of relaxing each face's edges give every
 * distance up to w exactly. */
static void border_vertices(const WssSemiRegular *sr, const int32_t *face_region, int j, int w,
                            int32_t nvj, uint8_t *border)
{
    const struct WssSrTopology *tp = sr->topo;
    const int64_t n = (int64_t)1 << j, nf = (int64_t)1 << tp->finest;
    const int sh = tp->finest - j;
    uint8_t *d = border; /* distances, capped, then turned into the flags */
    memset(d, 255, (size_t)nvj);
    for (int32_t e = 0; e < sr->nbe; e++) {
        const int32_t f = sr->edge_face[2 * e], g = sr->edge_face[2 * e + 1];
        if (f >= 0 && g >= 0 && face_region[f] != face_region[g])
            mark_seam(sr, j, f, e, d);
    }
    for (int round = 0; round < w; round++)
        for (int32_t t = 0; t < sr->nbf; t++) {
            const int32_t *g = tp->grid + (int64_t)t * tp->grid_size;
            for (int64_t v = 0; v <= n; v++) {
                const int32_t *r0 = g + wss_grid_index(nf, 0, v << sh);
                const int32_t *rp = v < n ? g + wss_grid_index(nf, 0, (v + 1) << sh) : NULL;
                for (int64_t u = 0; u + v <= n; u++) {
                    /* The edges to (u+1, v), (u, v+1) and (u-1, v+1), both ways. */
                    const int32_t a = r0[u << sh];
                    int32_t nb[3];
                    int m = 0;
                    if (u + v < n)
                        nb[m++] = r0[(u + 1) << sh], nb[m++] = rp[u << sh];
                    if (u > 0 && v < n)
                        nb[m++] = rp[(u - 1) << sh];
                    for (int i = 0; i < m; i++)
                        relax_edge(d, a, nb[i]);
                }
            }
        }
    for (int32_t v = 0; v < nvj; v++)
        border[v] = d[v] <= w;
}

int wss_v1_layout_regions(const WssSemiRegular *sr, int32_t region_size, int parts, Layout *lo)
{
    lo->parts = parts;
    if (!(lo->face_region = malloc((size_t)sr->nbf * sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    const int32_t nr = wss_v1_regions(sr, region_size, lo->face_region);
    if (nr < 0)
        return WSS_ERR_NOMEM;
    lo->nregions = nr;
    lo->nprec = nr * parts;
    return 0;
}

static int layout_levels_some(const WssSemiRegular *sr, int levels, int stream_levels,
                              const uint8_t *plev, Layout *lo);

int wss_v1_layout_build(const WssSemiRegular *sr, int levels, int stream_levels,
                        int32_t region_size, int parts, Layout *lo)
{
    const int rc = wss_v1_layout_regions(sr, region_size, parts, lo);
    return rc ? rc : wss_v1_layout_levels(sr, levels, stream_levels, NULL, lo);
}

int wss_v1_layout_levels(const WssSemiRegular *sr, int levels, int stream_levels,
                         const uint8_t *plev, Layout *lo)
{
    const int parts = lo->parts;
    lo->levels = levels;
    for (int j = 0; j <= levels; j++)
        lo->nv[j] = sr->nv[j];
    if (levels == 0)
        return 0;
    if (plev)
        return layout_levels_some(sr, levels, stream_levels, plev, lo);
    const int32_t nvl = sr->nv[levels];
    if (!(lo->owner = malloc((size_t)nvl * sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    for (int32_t v = 0; v < nvl; v++)
        lo->owner[v] = -1;
    /* A vertex belongs to the region of the lowest-numbered face it lies on.
     * sr's lattice map is at this finest level, so each face's block of it
     * lists exactly that face's vertices (wss_sr_id with no shift). */
    const struct WssSrTopology *tp = sr->topo;
    if (tp->finest != levels)
        return WSS_ERR_INVAL;
    for (int32_t t = 0; t < sr->nbf; t++) {
        const int32_t *g = tp->grid + (int64_t)t * tp->grid_size;
        const int32_t fr = lo->face_region[t];
        for (int64_t L = 0; L < tp->grid_size; L++)
            if (lo->owner[g[L]] < 0)
                lo->owner[g[L]] = fr;
    }
    const int32_t np = lo->nprec;
    /* parent_in_cell by the point's place in its level-(j-2) cell, (v & 3) * 4
     * + (u & 3): the parent's offset in level-(j-1) units from the cell's
     * corner, ((u & ~3) + pa) / 2 = (u >> 2) * 2 + pa / 2. */
    int8_t cell_pa[16], cell_pb[16];
    for (int c = 0; c < 16; c++) {
        int pa = 0, pb = 0;
        if ((c | c >> 2) & 1)
            parent_in_cell(c & 3, c >> 2, &pa, &pb);
        cell_pa[c] = (int8_t)(pa / 2), cell_pb[c] = (int8_t)(pb / 2);
    }
    /* One counter array for every level's lists (np + 1 entries). */
    int32_t *fill = malloc((size_t)np * sizeof(int32_t) + sizeof(int32_t));
    if (!fill)
        return WSS_ERR_NOMEM;
    int rc = 0;
    for (int j = 1; j <= levels && !rc; j++) {
        const int32_t nvj = sr->nv[j];
        if (parts == 2) {
            if (!(lo->border[j] = calloc((size_t)nvj, 1))) {
                rc = WSS_ERR_NOMEM;
                break;
            }
            if (j >= wss_v1_border_level(stream_levels))
                border_vertices(sr, lo->face_region, j, wss_v1_border_width(j, stream_levels),
                                nvj, lo->border[j]);
        }
        lo->reg_off[j] = calloc((size_t)np + 1, sizeof(int32_t));
        lo->reg_ids[j] = malloc((size_t)nvj * sizeof(int32_t));
        lo->parent[j] = malloc((size_t)nvj * sizeof(int32_t));
        if (!lo->reg_off[j] || !lo->reg_ids[j] || !lo->parent[j]) {
            rc = WSS_ERR_NOMEM;
            break;
        }
        /* The precincts' lists by a count and a fill over the vertices; the
         * precinct of v is the owner's region and, with two parts, the
         * border flag (wss_v1_precinct, with the test on parts taken out). */
        int32_t *off = lo->reg_off[j];
        const int32_t *own = lo->owner;
        const uint8_t *bj = lo->border[j];
        const int whole = j < lo->whole;
        if (whole) {
            off[1] = nvj;
        } else if (parts == 1) {
            for (int32_t v = 0; v < nvj; v++)
                off[own[v] + 1]++;
        } else {
            for (int32_t v = 0; v < nvj; v++)
                off[2 * own[v] + bj[v] + 1]++;
        }
        for (int32_t r = 0; r < np; r++)
            off[r + 1] += off[r];
        memcpy(fill, off, (size_t)np * sizeof(int32_t));
        int32_t *ids = lo->reg_ids[j];
        if (whole) {
            for (int32_t v = 0; v < nvj; v++)
                ids[v] = v;
        } else if (parts == 1) {
            for (int32_t v = 0; v < nvj; v++)
                ids[fill[own[v]]++] = v;
        } else {
            for (int32_t v = 0; v < nvj; v++)
                ids[fill[2 * own[v] + bj[v]]++] = v;
        }
        /* Parents: an even vertex's is itself at the level before (details of
         * a vertex at later levels hang below the node where it was born); a
         * vertex born at level 1 (a base edge's midpoint) and a base vertex
         * at level 1 are roots. A parent in another precinct counts as none
         * unless its level is coded whole (SPEC 10.4): the precincts of an
         * even vertex at levels j - 1 and j share the owner and differ only by
         * the border flag. -2 marks an odd
         * vertex not reached yet (one on a base edge is reached from each of
         * its faces and takes its parent from the first, as in id order of
         * the faces). */
        int32_t *par = lo->parent[j];
        if (j == 1) {
            for (int32_t v = 0; v < nvj; v++)
                par[v] = -1;
            continue;
        }
        const int32_t ne = sr->nv[j - 1];
        const uint8_t *bp = lo->border[j - 1];
        const int pwhole = j - 1 < lo->whole;
        for (int32_t v = 0; v < ne; v++)
            par[v] = pwhole || parts == 1 || bp[v] == bj[v] ? v : -1;
        for (int32_t v = ne; v < nvj; v++)
            par[v] = -2;
        const int64_t nj = (int64_t)1 << j;
        const int sh = tp->finest - j;
        const int64_t nf = (int64_t)1 << tp->finest;
        for (int32_t t = 0; t < sr->nbf; t++) {
            const int32_t *g = tp->grid + (int64_t)t * tp->grid_size;
            for (int64_t v = 0; v <= nj; v++) {
                /* Row v of the face's block (wss_sr_id, one lookup per row),
                 * and the rows of level j - 1 its parents lie on: (v >> 2) * 2
                 * + 0, 1 or 2, those inside the face. */
                const int32_t *row = g + wss_grid_index(nf, 0, v << sh);
                const int32_t *prow[3] = {NULL, NULL, NULL};
                for (int i = 0; i < 3; i++) {
                    const int64_t pv = (v >> 2) * 2 + i;
                    if (pv <= nj / 2)
                        prow[i] = g + wss_grid_index(nf, 0, pv << (sh + 1));
                }
                /* The odd points of the row: every one of an odd row, the
                 * odd u of an even one. */
                const int64_t du = (v & 1) ? 1 : 2;
                for (int64_t u = (v & 1) ? 0 : 1; u + v <= nj; u += du) {
                    const int32_t id = row[u << sh];
                    if (par[id] != -2)
                        continue;
                    const int c = (int)((v & 3) * 4 + (u & 3));
                    const int32_t pid =
                        prow[cell_pb[c]][((u >> 2) * 2 + cell_pa[c]) << (sh + 1)];
                    par[id] = pwhole || (own[pid] == own[id] && (parts == 1 || bp[pid] == bj[id]))
                                  ? pid
                                  : -1;
                }
            }
        }
    }
    free(fill);
    return rc;
}

/* Runs the statements that follow (t, j, w) for every point (u, v) of face
 * t's level-j lattice within w edges of the face's sides (in_band below; w >=
 * 2^j: every point), its vertex id in `id`, row by row (one lookup of the
 * finest map per row, `row_`; `next_` is row v + 1 when v < 2^j), without
 * visiting the others: rows v <= w whole, the others' two ends u <= w and
 * u >= 2^j - v - w, in increasing u. */
#define FOR_BAND_POINTS(sr, t, j, w, ...)                                                      \
    do {                                                                                       \
        const struct WssSrTopology *tp_ = (sr)->topo;                                          \
        const int64_t n_ = (int64_t)1 << (j), nf_ = (int64_t)1 << tp_->finest;                 \
        const int sh_ = tp_->finest - (j);                                                     \
        const int64_t w_ = (w);                                                                \
        const int32_t *g_ = tp_->grid + (int64_t)(t) * tp_->grid_size;                         \
        for (int64_t v = 0; v <= n_; v++) {                                                    \
            const int32_t *row_ = g_ + wss_grid_index(nf_, 0, v << sh_);                       \
            const int32_t *next_ = v < n_ ? g_ + wss_grid_index(nf_, 0, (v + 1) << sh_) : NULL; \
            (void)next_;                                                                       \
            const int64_t hi_ = n_ - v;                                                        \
            const int64_t a_ = v <= w_ || hi_ - w_ <= w_ + 1 ? hi_ : w_;                       \
            for (int64_t u = 0; u <= a_; u++) {                                                \
                const int32_t id = row_[u << sh_];                                             \
                __VA_ARGS__                                                                    \
            }                                                                                  \
            for (int64_t u = a_ < hi_ ? hi_ - w_ : hi_ + 1; u <= hi_; u++) {                   \
                const int32_t id = row_[u << sh_];                                             \
                __VA_ARGS__                                                                    \
            }                                                                                  \
        }                                                                                      \
    } while (0)

/* The face owning lattice point (u, v) of face t at a level of n = 2^j
 * edges: the lowest-numbered face whose closed triangle holds it (SPEC
 * 10.3): t inside, the lower face of its base edge on an edge, the lowest
 * face round its base vertex at a corner (fan_min). */
static inline int32_t point_owner_face(const WssSemiRegular *sr, const int32_t *fan_min,
                                       int32_t t, int64_t n, int64_t u, int64_t v)
{
    if (u > 0 && v > 0 && u + v < n)
        return t;
    const int k = v == 0 ? (u == 0 ? -1 : u == n ? -2 : 0) : u == 0 ? (v == n ? -3 : 2)
                                                           : u + v == n ? 1 : 3;
    if (k == 3)
        return t;
    if (k < 0)
        return fan_min[sr->base_tri[3 * t + (-1 - k)]];
    const int32_t e = sr->face_edge[3 * t + k];
    const int32_t f = sr->edge_face[2 * e], g = sr->edge_face[2 * e + 1];
    return f < 0 ? g : g < 0 ? f : f < g ? f : g;
}

/* A point of a face's level-j lattice (n = 2^j) within w edges of the
 * face's sides. */
static inline int in_band(int64_t n, int64_t u, int64_t v, int w)
{
    return u <= w || v <= w || n - u - v <= w;
}

/* wss_v1_layout_levels for the precincts q of the levels j <= plev[q] only:
 * a region decode (SPEC 10.7) reads the vertex lists and parents of the
 * precincts it decodes, and nothing else. A precinct's vertices lie on its
 * region's faces, so everything is computed on the faces of the regions
 * with a precinct decoded at level j, and on those whose region gives only
 * its border precinct there, on the points within W_j edges of the face's
 * sides (a border vertex is within W_j edges of a seam, and a path to a
 * seam leaves the face through a side first). The arrays indexed by vertex
 * are written there only (calloc: the other pages are never touched), and
 * there is no owner array: a point's precinct comes from its place on its
 * face (point_owner_face) and its border flag.
 * - Border flags by the rounds of border_vertices on those points: the
 *   distance of a vertex of such a region to the nearest seam, if at most
 *   W_j, is reached inside its region's faces (a path leaving them crosses
 *   a seam vertex first, SPEC 10.7) and through points within W_j of a
 *   seam, so it is exact; a point outside the band is no border vertex.
 * - Lists in increasing id order (a mark per vertex, then one scan).
 * - Parents of the listed vertices: the parent lies on the same face one
 *   level coarser, where the region is decoded too (plev does not grow with
 *   the level). */
static int layout_levels_some(const WssSemiRegular *sr, int levels, int stream_levels,
                              const uint8_t *plev, Layout *lo)
{
    const struct WssSrTopology *tp = sr->topo;
    if (tp->finest != levels)
        return WSS_ERR_INVAL;
    const int parts = lo->parts;
    const int32_t np = lo->nprec, nbf = sr->nbf, nvl = sr->nv[levels];
    /* Per region, the finest level of any of its precincts and of its inner
     * one (with parts = 1, its only one). */
    uint8_t *rany = calloc((size_t)lo->nregions, 1), *rin = calloc((size_t)lo->nregions, 1);
    int32_t *fan_min = malloc((size_t)sr->nbv * sizeof(int32_t));
    uint8_t *sel = lo_calloc(lo, (size_t)nvl), *dist = lo_calloc(lo, (size_t)nvl);
    int32_t *fill = malloc(((size_t)np + 1) * sizeof(int32_t));
    int rc = 0;
    if (!rany || !rin || !fan_min || !sel || !dist || !fill) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (int32_t q = 0; q < np; q++) {
        const uint8_t l = (uint8_t)(plev[q] < levels ? plev[q] : levels);
        if (l > rany[q / parts])
            rany[q / parts] = l;
        if (q % parts == 0)
            rin[q / parts] = l;
    }
    for (int32_t v = 0; v < sr->nbv; v++)
        fan_min[v] = INT32_MAX;
    for (int32_t t = 0; t < nbf; t++)
        for (int c = 0; c < 3; c++)
            if (t < fan_min[sr->base_tri[3 * t + c]])
                fan_min[sr->base_tri[3 * t + c]] = t;
    const int border_level = wss_v1_border_level(stream_levels);
    for (int j = 1; j <= levels; j++) {
        const int32_t nvj = sr->nv[j];
        const int64_t n = (int64_t)1 << j;
        /* Face t's points at level j: all of them (w = n), its band of w
         * edges (a region giving its border precinct only), or none (-1). */
        const int wj = parts == 2 && j >= border_level ? wss_v1_border_width(j, stream_levels) : 0;
        /* a level coded whole: every face, every point, all in precinct 0 */
        const int whole = j < lo->whole;
#define FACE_W(t)                                                                              \
    (whole ? (int)n                                                                            \
     : rany[lo->face_region[t]] < j ? -1                                                       \
     : rin[lo->face_region[t]] >= j || parts == 1 ? (int)n : wj)
        if (!(lo->border[j] = lo_calloc(lo, (size_t)nvj))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        if (parts == 2 && j >= border_level) {
            const int w = wj;
            uint8_t *d = dist; /* distances, capped, then turned into the flags */
            for (int32_t t = 0; t < nbf; t++) {
                const int fw = FACE_W(t);
                if (fw >= 0)
                    FOR_BAND_POINTS(sr, t, j, fw, { d[id] = 255; });
            }
            /* Seams: the base edges between two regions, from a face computed. */
            for (int32_t e = 0; e < sr->nbe; e++) {
                const int32_t f = sr->edge_face[2 * e], g = sr->edge_face[2 * e + 1];
                if (f < 0 || g < 0 || lo->face_region[f] == lo->face_region[g])
                    continue;
                const int32_t h = FACE_W(f) >= 0 ? f : FACE_W(g) >= 0 ? g : -1;
                if (h >= 0)
                    mark_seam(sr, j, h, e, d);
            }
            /* w rounds over the level-j edges between points computed, as in
             * border_vertices. */
            const int sh = tp->finest - j;
            for (int round = 0; round < w; round++)
                for (int32_t t = 0; t < nbf; t++) {
                    const int fw = FACE_W(t);
                    if (fw < 0)
                        continue;
                    FOR_BAND_POINTS(sr, t, j, fw, {
                        const int32_t a = id;
                        int32_t nb[3];
                        int m = 0;
                        if (u + v < n && in_band(n, u + 1, v, fw))
                            nb[m++] = row_[(u + 1) << sh];
                        if (u + v < n && in_band(n, u, v + 1, fw))
                            nb[m++] = next_[u << sh];
                        if (u > 0 && v < n && in_band(n, u - 1, v + 1, fw))
                            nb[m++] = next_[(u - 1) << sh];
                        for (int i = 0; i < m; i++)
                            relax_edge(d, a, nb[i]);
                    });
                }
            for (int32_t t = 0; t < nbf; t++) {
                const int fw = FACE_W(t);
                if (fw >= 0)
                    FOR_BAND_POINTS(sr, t, j, fw, { lo->border[j][id] = d[id] <= w; });
            }
        }
        /* The vertices listed at level j: those whose precinct is decoded
         * there, each taken once (from its owner face); par holds the
         * precinct until the lists are filled, in id order, by one scan of
         * the marks. */
        if (!(lo->reg_off[j] = lo_calloc(lo, ((size_t)np + 1) * sizeof(int32_t))) ||
            !(lo->parent[j] = lo_calloc(lo, (size_t)nvj * sizeof(int32_t)))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        int32_t *par = lo->parent[j];
        memset(fill, 0, ((size_t)np + 1) * sizeof(int32_t));
        for (int32_t t = 0; t < nbf; t++) {
            const int fw = FACE_W(t);
            if (fw < 0)
                continue;
            FOR_BAND_POINTS(sr, t, j, fw, {
                if (point_owner_face(sr, fan_min, t, n, u, v) != t)
                    continue;
                const int32_t q = whole ? 0 : parts * lo->face_region[t] + lo->border[j][id];
                if (whole || plev[q] >= j) {
                    sel[id] = (uint8_t)j;
                    par[id] = q;
                    fill[q + 1]++;
                }
            });
        }
        lo->reg_off[j][0] = 0;
        for (int32_t q = 0; q < np; q++)
            lo->reg_off[j][q + 1] = lo->reg_off[j][q] + fill[q + 1];
        if (!(lo->reg_ids[j] = lo_calloc(lo, ((size_t)lo->reg_off[j][np] + 1) * sizeof(int32_t)))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        memcpy(fill, lo->reg_off[j], (size_t)np * sizeof(int32_t));
        for (int32_t v = 0; v < nvj; v++)
            if (sel[v] == j)
                lo->reg_ids[j][fill[par[v]]++] = v;
        /* Parents of the listed vertices (the rule of wss_v1_layout_levels):
         * an even vertex is itself one level coarser, an odd one the
         * midpoint of parent_in_cell, both on the same face; a parent in
         * another precinct counts as none (SPEC 10.4). */
        const int32_t nvp = j >= 2 ? sr->nv[j - 1] : 0;
        for (int32_t t = 0; t < nbf; t++) {
            const int fw = FACE_W(t);
            if (fw < 0)
                continue;
            FOR_BAND_POINTS(sr, t, j, fw, {
                if (sel[id] != j || point_owner_face(sr, fan_min, t, n, u, v) != t)
                    continue;
                const int32_t q = par[id];
                int32_t pid = -1;
                if (j >= 2) {
                    int64_t pu = u / 2, pv = v / 2;
                    if (id >= nvp) {
                        int pa, pb;
                        parent_in_cell((int)(u & 3), (int)(v & 3), &pa, &pb);
                        pu = ((u & ~INT64_C(3)) + pa) / 2, pv = ((v & ~INT64_C(3)) + pb) / 2;
                    }
                    pid = id < nvp ? id : wss_sr_id(sr, j - 1, t, pu, pv);
                    const int32_t pr =
                        lo->face_region[point_owner_face(sr, fan_min, t, n / 2, pu, pv)];
                    if (!wss_v1_parent_visible(lo, j, parts * pr + lo->border[j - 1][pid], q))
                        pid = -1;
                }
                par[id] = pid;
            });
        }
#undef FACE_W
    }
done:
    free(rany);
    free(rin);
    free(fan_min);
    lo_free(lo, sel);
    lo_free(lo, dist);
    free(fill);
    return rc;
}

/* -------------------------------------------------- contexts (SPEC 10.5) */

/* Initial probability of a 0 of each context (Q16; SPEC 10.5 lists them),
 * indexed as the contexts are. Measured on the first 24 decisions of every
 * context of every (precinct, level) in the default streams of six meshes
 * (homer, cow, mushroom, elephant, knot1, bones), as (zeros + 1) / (decisions
 * + 2), clamped to [1024, 64512]; a context with fewer than 20 such
 * decisions there keeps the former start (57344 for sig, 63488 for group,
 * 32768 otherwise). This is CABAC's initialisation of each context from a
 * table (H.264, 9.3.1.1) with one entry per context instead of a function of
 * the quantiser. The four dense meshes of RESULTS.md were not used, so their
 * figures measure the tables on meshes they were not fitted to. */
static const uint16_t sig_p0[64] = {
    58704, 57344, 42833, 57344, 64512, 57344, 62457, 57344,
    64512, 57344, 58999, 57344, 42107, 57344, 27245, 57344,
    60299, 57344, 44042, 57344, 64512, 57344, 55028, 57344,
    63362, 57344, 50850, 57344, 52033, 57344, 37546, 57344,
    61511, 55130, 49136, 41432, 64512, 61657, 61732, 54158,
    53901, 46002, 44066, 38975, 9923, 12681, 7687, 10420,
    64512, 64512, 62795, 64061, 64512, 64512, 64297, 63918,
    62921, 59119, 59230, 53472, 55128, 57141, 52290, 54818,
};
static const uint16_t group_p0[16] = {
    54226, 8456, 64512, 63488, 59998, 9397, 64512, 34028,
    61014, 63488, 64512, 39322, 64512, 63488, 64512, 56599,
};
static const uint16_t sign_p0[6] = {
    47082, 63966, 8440, 32002, 62292, 2907,
};
static const uint16_t refine_p0[4] = {
    49525, 42304, 43773, 37779,
};

void wss_v1_models_init(Models *m)
{
    /* Every (precinct, level) starts its contexts afresh, so what each
     * context spends learning its statistics is paid in every one of them:
     * each starts at the probability measured for it (the tables above). */
    for (int i = 0; i < SIG_CTX; i++)
        wss_ec2_init(&m->sig[i], 1, sig_p0[i]);
    for (int i = 0; i < GROUP_CTX; i++)
        wss_ec2_init(&m->group[i], 1, group_p0[i]);
    for (int i = 0; i < 6; i++)
        wss_ec2_init(&m->sign[i / 3][i % 3], 1, sign_p0[i]);
    for (int i = 0; i < 4; i++)
        wss_ec2_init(&m->refine[i >> 1][i & 1], 1, refine_p0[i]);
}

/* Significance context of component k of a coefficient at plane p, from what
 * a decoder already holds (SPEC 10.5): the component class, whether the
 * vertex is new at this level, the parent's magnitude at this plane (pv: the
 * parent, -1 none), whether the previous vertex of the packet is significant
 * (w) and, for tangents, whether this vertex's normal component is (c0). */
static inline __attribute__((always_inline)) int sig_ctx(int k, int odd, const int32_t *pc,
                                                         int32_t pv, int w, int32_t c0, int p)
{
    int q = 0;
    if (pv >= 0) {
        const uint32_t pm = mag32(pc[3 * (int64_t)pv + k]) >> p;
        q = 1 + (pm >= 2 ? 2 : (int)pm);
    }
    return ((((k > 0) * 2 + odd) * 4 + q) * 2 + w) * 2 + (k > 0 && (mag32(c0) >> p) != 0);
}

/* Sign context (SPEC 10.5): the parent's sign where the parent is
 * significant at plane p (0 none, 1 positive, 2 negative). A detail and its
 * parent in the edge tree mostly share their sign: the surface bends the same
 * way over a patch and its sub-patches (measured on bunny00 and diplodocus:
 * with a positive parent 97% of normal details are positive, with a negative
 * one 88% are negative; tangents 94% both ways). */
static inline __attribute__((always_inline)) int sign_ctx(const int32_t *pc, int32_t pv, int k,
                                                          int p)
{
    if (pv < 0)
        return 0;
    const int32_t x = pc[3 * (int64_t)pv + k];
    return (mag32(x) >> p) ? 1 + (x < 0) : 0;
}

/* A group of GROUP_SIZE consecutive vertices of the packet is quiet for
 * component k at plane p when none of its coefficients is significant yet,
 * none of their parents is significant at p and, for a tangent, none of
 * their normal components is (SPEC 10.5): the neighbourhood in which a
 * coefficient rarely becomes significant, where EBCOT's cleanup pass (Taubman
 * 2000, JPEG 2000's run mode) codes one decision for a run of coefficients
 * instead of one each. *anypar: some vertex of the group has a parent. */
static inline __attribute__((always_inline)) int group_quiet(const int32_t *gi, int32_t gn, int k,
                                                             int p, const int32_t *cf,
                                                             const int32_t *pc, const int32_t *par,
                                                             int *anypar)
{
    int ap = 0;
    for (int32_t t = 0; t < gn; t++) {
        const int32_t v = gi[t];
        const int32_t *c = cf + 3 * (int64_t)v;
        const int32_t pv = par ? par[v] : -1;
        if ((mag32(c[k]) >> (p + 1)) || (k > 0 && (mag32(c[0]) >> p)))
            return 0;
        if (pv >= 0) {
            if (mag32(pc[3 * (int64_t)pv + k]) >> p)
                return 0;
            ap = 1;
        }
    }
    *anypar = ap;
    return 1;
}

/* The group decision's context: component class, whether the group's first
 * vertex is new at this level, whether any vertex of the group has a parent,
 * and w of the group's first vertex. */
static inline int group_ctx(int k, int odd, int anypar, int w)
{
    return (((k > 0) * 2 + odd) * 2 + anypar) * 2 + w;
}

/* w of the first vertex of the group at gi (SPEC 10.5): the packet's
 * previous vertex has m_k >> p != 0 (0 for the packet's first). */
static inline int group_w(const int32_t *gi, int32_t g0, int k, int p, const int32_t *cf)
{
    return g0 > 0 && (mag32(cf[3 * (int64_t)gi[-1] + k]) >> p) != 0;
}

/* The decoder's quiet-group test without a pass over the group's own
 * coefficients: go[k] holds the OR of the magnitudes decoded so far for
 * component k of the group (a packet's decoding ORs in every bit it sets), and
 * an OR of magnitudes is below 2^s exactly when each of them is, so
 * group_quiet's tests "m_k >> (p + 1) = 0" and "m_0 >> p = 0" over the group
 * are one shift each. Only the parents (of level j - 1, which a packet of
 * level j does not change) are scanned, once per packet for all the
 * components it codes: por[k] gets the OR of their magnitudes; returns
 * whether some vertex of the group has a parent (group_quiet's anypar). */
static inline __attribute__((always_inline)) int group_parent_or(const int32_t *gi, int32_t gn,
                                                                 const int32_t *par,
                                                                 const int32_t *pc, int kb,
                                                                 int ke, uint32_t por[3])
{
    int ap = 0;
    for (int32_t t = 0; t < gn; t++) {
        const int32_t pv = par[gi[t]];
        if (pv < 0)
            continue;
        ap = 1;
        for (int k = kb; k < ke; k++)
            por[k] |= mag32(pc[3 * (int64_t)pv + k]);
    }
    return ap;
}

/* ---------------------------------------------------- packet coding */

/* The bit plane each component of the packet codes (wss_v1_plane); a plane
 * outside 0..top codes nothing in this layer. */
static inline void packet_planes(const PacketJob *pj, int p[3])
{
    for (int k = 0; k < 3; k++)
        p[k] = wss_v1_plane(pj->lo, pj->l, pj->j, k);
}

static inline int plane_coded(const Layout *lo, int p)
{
    return p >= 0 && p <= lo->top;
}

/* The packet's vertices in groups of GROUP_SIZE, each group component by
 * component (SPEC 10.5): a quiet group's one decision "some coefficient of the
 * group becomes significant at this plane", then, for a group that is not
 * quiet or whose decision is 1, each coefficient's significance (with its
 * sign) or refinement decision in vertex order; the last coefficient of a
 * quiet group whose decision is 1 becomes significant without a decision
 * when all before it stayed 0. */
void wss_v1_encode_packet(const PacketJob *pj, WssEcEnc *e)
{
    const Layout *lo = pj->lo;
    const int j = pj->j;
    int p[3];
    packet_planes(pj, p);
    const int32_t *ids = lo->reg_ids[j] + lo->reg_off[j][pj->r];
    const int32_t count = lo->reg_off[j][pj->r + 1] - lo->reg_off[j][pj->r];
    const int32_t even = lo->nv[j - 1];
    const int32_t *par = lo->parent[j];
    const int32_t *cf = pj->c, *pc = pj->pc;
    Models *m = pj->m;
    for (int32_t g0 = 0; g0 < count; g0 += GROUP_SIZE) {
        const int32_t gn = count - g0 < GROUP_SIZE ? count - g0 : GROUP_SIZE;
        const int32_t *gi = ids + g0;
        for (int k = 0; k < 3; k++) {
            const int pk = p[k];
            if (!plane_coded(lo, pk))
                continue;
            int w = group_w(gi, g0, k, pk, cf), anypar = 0;
            const int quiet = group_quiet(gi, gn, k, pk, cf, pc, par, &anypar);
            if (quiet) {
                int bit = 0;
                for (int32_t t = 0; t < gn && !bit; t++)
                    bit = (int)(mag32(cf[3 * (int64_t)gi[t] + k]) >> pk) != 0;
                wss_ec2_encode(e, &m->group[group_ctx(k, gi[0] >= even, anypar, w)], bit);
                if (!bit)
                    continue;
            }
            int ones = 0;
            for (int32_t t = 0; t < gn; t++) {
                const int32_t v = gi[t];
                const int32_t *c = cf + 3 * (int64_t)v;
                const uint32_t mag = mag32(c[k]);
                const uint32_t high = mag >> (pk + 1);
                const int bit = (int)(mag >> pk) & 1;
                if (!high) {
                    if (!(quiet && t == gn - 1 && !ones))
                        wss_ec2_encode(e,
                                       &m->sig[sig_ctx(k, v >= even, pc, par ? par[v] : -1, w,
                                                       c[0], pk)],
                                       bit);
                    if (bit)
                        wss_ec2_encode(e, &m->sign[k > 0][sign_ctx(pc, par ? par[v] : -1, k, pk)],
                                       c[k] < 0);
                    ones |= bit;
                    w = bit;
                } else {
                    wss_ec2_encode(e, &m->refine[k > 0][high > 1], bit);
                    w = 1;
                }
            }
        }
    }
}

/* The decoding side. The body is written once and instantiated for each
 * range decoder (DEC names its decision function) and for the components a
 * packet codes (components KB..KE-1: a packet codes the normal only, the
 * tangents only, or all three, since p(l, j, 1) = p(l, j, 2)), so the inner
 * loop has no per-component plane test. */
#define DECODE_PACKET_BODY(DEC, KB, KE, GOR)                                                      \
    const int32_t *ids = lo->reg_ids[j] + lo->reg_off[j][pj->r];                                  \
    const int32_t count = lo->reg_off[j][pj->r + 1] - lo->reg_off[j][pj->r];                      \
    const int32_t even = lo->nv[j - 1];                                                           \
    const int32_t *par = lo->parent[j];                                                           \
    const int32_t *pc = pj->pc;                                                                   \
    int32_t *const cf = pj->c;                                                                    \
    Models *m = pj->m;                                                                            \
    uint32_t *const gor = (GOR) ? gor_in : NULL;                                                  \
    int any = 0;                                                                                  \
    for (int32_t g0 = 0; g0 < count; g0 += GROUP_SIZE) {                                          \
        const int32_t gn = count - g0 < GROUP_SIZE ? count - g0 : GROUP_SIZE;                     \
        const int32_t *gi = ids + g0;                                                             \
        uint32_t *const go = gor ? gor + 3 * (g0 / GROUP_SIZE) : NULL;                            \
        uint32_t por[3] = {0, 0, 0};                                                              \
        int pdone = !par, gpar = 0;                                                               \
        for (int k = (KB); k < (KE); k++) {                                                       \
            const int pk = p[k];                                                                  \
            int w = group_w(gi, g0, k, pk, cf), anypar = 0, quiet;                                \
            if (go) {                                                                             \
                /* The group's own magnitudes from their OR (group_parent_or);                    \
                 * its parents scanned once per packet, on the first                              \
                 * component whose own test passes. */                                            \
                quiet = !(go[k] >> (pk + 1)) && !((k > 0) && (go[0] >> pk));                      \
                if (quiet && !pdone) {                                                            \
                    gpar = group_parent_or(gi, gn, par, pc, KB, KE, por);                         \
                    pdone = 1;                                                                    \
                }                                                                                 \
                quiet = quiet && !(por[k] >> pk);                                                 \
                anypar = gpar;                                                                    \
            } else {                                                                              \
                quiet = group_quiet(gi, gn, k, pk, cf, pc, par, &anypar);                         \
            }                                                                                     \
            if (quiet && !DEC(d, &m->group[group_ctx(k, gi[0] >= even, anypar, w)]))              \
                continue;                                                                         \
            int ones = 0;                                                                         \
            uint32_t grown = 0;                                                                   \
            for (int32_t t = 0; t < gn; t++) {                                                    \
                const int32_t v = gi[t];                                                          \
                int32_t *c = cf + 3 * (int64_t)v;                                                 \
                const uint32_t high = mag32(c[k]) >> (pk + 1);                                    \
                if (!high) {                                                                      \
                    const int bit =                                                               \
                        (quiet && t == gn - 1 && !ones) ||                                        \
                        DEC(d, &m->sig[sig_ctx(k, v >= even, pc, par ? par[v] : -1, w, c[0], pk)]); \
                    if (bit) {                                                                    \
                        const int u = sign_ctx(pc, par ? par[v] : -1, k, pk);                     \
                        const int neg = DEC(d, &m->sign[k > 0][u]);                               \
                        c[k] = neg ? -(INT32_C(1) << pk) : (INT32_C(1) << pk);                    \
                        any |= INT32_C(1) << pk;                                                  \
                        grown |= UINT32_C(1) << pk;                                               \
                    }                                                                             \
                    ones |= bit;                                                                  \
                    w = bit;                                                                      \
                } else {                                                                          \
                    w = 1;                                                                        \
                    if (DEC(d, &m->refine[k > 0][high > 1])) {                                    \
                        c[k] = c[k] < 0 ? c[k] - (INT32_C(1) << pk) : c[k] + (INT32_C(1) << pk);  \
                        grown |= mag32(c[k]);                                                     \
                    }                                                                             \
                }                                                                                 \
            }                                                                                     \
            if (go)                                                                               \
                go[k] |= grown;                                                                   \
        }                                                                                         \
    }                                                                                             \
    return any;

/* An empty packet: every decision is 0 (SPEC 10.5: the bytes past the end
 * read as 0, and a zero code value stays below every split), so nothing
 * becomes significant and no refinement bit is set, but each decision still
 * adapts its context. No coefficient changes during the packet, so every
 * context the packet uses is known before it starts and the adaptations of
 * different contexts commute: the packet is, for each context, n adaptations
 * towards 0 where n counts its decisions. The pass below only counts (no
 * read-modify-write chain through the contexts), then each context takes its
 * n steps, and stops early at the fixed point of the slowest rate, where a
 * 0 no longer moves p. */
#define EMPTY_SLOTS (SIG_CTX + 4 + GROUP_CTX) /* sig, refine[k > 0][h > 1], group */

/* n adaptations of c towards 0 (wss_ec2_adapt(c, 0) n times): step by step
 * until both estimates stop moving at their slowest rates (a 0 no longer
 * changes them) and the count is at its cap. */
static void adapt_zeros(WssEcCtx2 *c, uint32_t n)
{
    for (; n; n--) {
        const WssEcCtx2 before = *c;
        wss_ec2_adapt(c, 0);
        if (before.f == c->f && before.s == c->s && before.n == c->n)
            break;
    }
}

static inline __attribute__((always_inline)) void count_empty_body(
    const PacketJob *pj, const Layout *lo, int j, const int *p, int kb, int ke, uint32_t *cnt)
{
    const int32_t *ids = lo->reg_ids[j] + lo->reg_off[j][pj->r];
    const int32_t count = lo->reg_off[j][pj->r + 1] - lo->reg_off[j][pj->r];
    const int32_t even = lo->nv[j - 1];
    const int32_t *par = lo->parent[j];
    const int32_t *pc = pj->pc;
    const int32_t *const cf = pj->c;
    for (int32_t g0 = 0; g0 < count; g0 += GROUP_SIZE) {
        const int32_t gn = count - g0 < GROUP_SIZE ? count - g0 : GROUP_SIZE;
        const int32_t *gi = ids + g0;
        for (int k = kb; k < ke; k++) {
            const int pk = p[k];
            int w = group_w(gi, g0, k, pk, cf), anypar = 0;
            if (group_quiet(gi, gn, k, pk, cf, pc, par, &anypar)) {
                cnt[SIG_CTX + 4 + group_ctx(k, gi[0] >= even, anypar, w)]++;
                continue;
            }
            for (int32_t t = 0; t < gn; t++) {
                const int32_t v = gi[t];
                const int32_t *c = cf + 3 * (int64_t)v;
                const uint32_t high = mag32(c[k]) >> (pk + 1);
                if (!high) {
                    cnt[sig_ctx(k, v >= even, pc, par ? par[v] : -1, w, c[0], pk)]++;
                    w = 0;
                } else {
                    cnt[SIG_CTX + 2 * (k > 0) + (high > 1)]++;
                    w = 1;
                }
            }
        }
    }
}

static void count_empty_n(const PacketJob *pj, const Layout *lo, int j, const int *p, uint32_t *cnt)
{
    count_empty_body(pj, lo, j, p, 0, 1, cnt);
}
static void count_empty_t(const PacketJob *pj, const Layout *lo, int j, const int *p, uint32_t *cnt)
{
    count_empty_body(pj, lo, j, p, 1, 3, cnt);
}
static void count_empty_a(const PacketJob *pj, const Layout *lo, int j, const int *p, uint32_t *cnt)
{
    count_empty_body(pj, lo, j, p, 0, 3, cnt);
}

/* Decodes an empty packet: the contexts' adaptations; nothing becomes
 * significant. */
void wss_v1_decode_packet_empty(const PacketJob *pj, EmptyState *es)
{
    const Layout *lo = pj->lo;
    const int j = pj->j;
    int p[3];
    packet_planes(pj, p);
    const int n = plane_coded(lo, p[0]), t = plane_coded(lo, p[1]);
    Models *m = pj->m;
    const int pmin = n && t ? (p[0] < p[1] ? p[0] : p[1]) : n ? p[0] : p[1];
    if ((n || t) && !(es->sig >> pmin) && !(es->parent_sig >> pmin)) {
        /* Every magnitude of the region's level and of its parents is below
         * 2^pmin: every group is quiet with w = 0 (10.5), so its one decision
         * has the context of its class (its first vertex new at the level or
         * not, a parent in the region or not), and the counts per context
         * are the region's group counts per class. */
        int32_t *cls = es->cls;
        if (cls[0] < 0) {
            const int32_t *ids = lo->reg_ids[j] + lo->reg_off[j][pj->r];
            const int32_t count = lo->reg_off[j][pj->r + 1] - lo->reg_off[j][pj->r];
            const int32_t even = lo->nv[j - 1];
            const int32_t *par = lo->parent[j];
            int32_t c4[4] = {0, 0, 0, 0};
            for (int32_t g0 = 0; g0 < count; g0 += GROUP_SIZE) {
                const int32_t gn = count - g0 < GROUP_SIZE ? count - g0 : GROUP_SIZE;
                int anypar = 0;
                for (int32_t i = g0; i < g0 + gn && par; i++)
                    anypar |= par[ids[i]] >= 0;
                c4[(ids[g0] >= even) * 2 + anypar]++;
            }
            memcpy(cls, c4, sizeof c4);
        }
        for (int x = 0; x < 4; x++) {
            const int odd = x >> 1, ap = x & 1;
            if (n && cls[x])
                adapt_zeros(&m->group[group_ctx(0, odd, ap, 0)], (uint32_t)cls[x]);
            if (t && cls[x])
                adapt_zeros(&m->group[group_ctx(1, odd, ap, 0)], 2 * (uint32_t)cls[x]);
        }
        return;
    }
    uint32_t cnt[EMPTY_SLOTS] = {0};
    if (n && t)
        count_empty_a(pj, lo, j, p, cnt);
    else if (n)
        count_empty_n(pj, lo, j, p, cnt);
    else if (t)
        count_empty_t(pj, lo, j, p, cnt);
    for (int x = 0; x < SIG_CTX; x++)
        if (cnt[x])
            adapt_zeros(&m->sig[x], cnt[x]);
    for (int x = 0; x < 4; x++)
        if (cnt[SIG_CTX + x])
            adapt_zeros(&m->refine[x >> 1][x & 1], cnt[SIG_CTX + x]);
    for (int x = 0; x < GROUP_CTX; x++)
        if (cnt[SIG_CTX + 4 + x])
            adapt_zeros(&m->group[x], cnt[SIG_CTX + 4 + x]);
}

#define DECODE_PACKET_VARIANTS(NAME, DEC, DTYPE, GOR)                                             \
    static inline __attribute__((always_inline)) int NAME##_body(                                 \
        const PacketJob *pj, DTYPE *d, const Layout *lo, int j, const int *p, int kb, int ke,     \
            uint32_t *gor_in)                                                                     \
    {                                                                                             \
        DECODE_PACKET_BODY(DEC, kb, ke, GOR)                                                      \
    }                                                                                             \
    /* The decoder is copied to a local whose address does not escape, so                      \
     * its state stays in registers (the coefficient stores could alias it). */                 \
    static inline __attribute__((always_inline)) int NAME##_local(                                \
        const PacketJob *pj, DTYPE *d, const Layout *lo, int j, const int *p, int kb, int ke,     \
            uint32_t *gor_in)                                                                     \
    {                                                                                             \
        DTYPE dl = *d;                                                                            \
        const int any = NAME##_body(pj, &dl, lo, j, p, kb, ke, gor_in);                           \
        *d = dl;                                                                                  \
        return any;                                                                               \
    }                                                                                             \
    static int NAME##_n(const PacketJob *pj, DTYPE *d, const Layout *lo, int j, const int *p,     \
        uint32_t *gor)                                                                            \
    {                                                                                             \
        return NAME##_local(pj, d, lo, j, p, 0, 1, gor);                                          \
    }                                                                                             \
    static int NAME##_t(const PacketJob *pj, DTYPE *d, const Layout *lo, int j, const int *p,     \
        uint32_t *gor)                                                                            \
    {                                                                                             \
        return NAME##_local(pj, d, lo, j, p, 1, 3, gor);                                          \
    }                                                                                             \
    static int NAME##_a(const PacketJob *pj, DTYPE *d, const Layout *lo, int j, const int *p,     \
        uint32_t *gor)                                                                            \
    {                                                                                             \
        return NAME##_local(pj, d, lo, j, p, 0, 3, gor);                                          \
    }                                                                                             \
    static int NAME##_all(const PacketJob *pj, DTYPE *d, uint32_t *gor)                           \
    {                                                                                             \
        const Layout *lo = pj->lo;                                                                \
        const int j = pj->j;                                                                      \
        int p[3];                                                                                 \
        packet_planes(pj, p);                                                                     \
        const int n = plane_coded(lo, p[0]), t = plane_coded(lo, p[1]);                           \
        return n && t ? NAME##_a(pj, d, lo, j, p, gor)                                            \
               : n    ? NAME##_n(pj, d, lo, j, p, gor)                                            \
               : t    ? NAME##_t(pj, d, lo, j, p, gor)                                            \
                      : 0;                                                                        \
    }

DECODE_PACKET_VARIANTS(wss_v1_decode_packet_fast, wss_ec2_decode, WssEcDec, 1)
DECODE_PACKET_VARIANTS(wss_v1_decode_packet_ref, wss_ec2_decode_ref, WssEcDecRef, 0)

int wss_v1_decode_packet_fast(const PacketJob *pj, WssEcDec *d, uint32_t *gor)
{
    return wss_v1_decode_packet_fast_all(pj, d, gor);
}

/* The reference: every group test a pass over the group (group_quiet). */
int wss_v1_decode_packet_ref(const PacketJob *pj, WssEcDecRef *d)
{
    return wss_v1_decode_packet_ref_all(pj, d, NULL);
}

/* Reads the table at *off: 1 read, 0 the stream ends inside it, or an error. */
int wss_v1_read_table(const uint8_t *b, size_t len, size_t off, int32_t np, Section *s,
                      char *err, size_t errlen)
{
    size_t pos = off;
    uint32_t tlen;
    if (!wss_v1_get_varint(b, len, &pos, &tlen)) {
        if (len - off < 5)
            return 0;
        return fail(err, errlen, WSS_ERR_CORRUPT, "bad section table length at byte %zu", off);
    }
    if (tlen > len - pos || len - pos - tlen < 4)
        return 0;
    const size_t tend = pos + tlen;
    if (get32(b + tend) != wss_crc32(0, b + off, tend - off))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the section table at byte %zu is damaged", off);
    int32_t i = 0, nonempty = 0;
    while (i < np) {
        uint32_t z, l;
        if (!wss_v1_get_varint(b, tend, &pos, &z) || z > (uint32_t)(np - i))
            return fail(err, errlen, WSS_ERR_CORRUPT, "bad run in the section table at byte %zu", off);
        for (uint32_t k = 0; k < z; k++)
            s->plen[i++] = 0;
        if (i == np)
            break;
        if (!wss_v1_get_varint(b, tend, &pos, &l) || l == UINT32_MAX)
            return fail(err, errlen, WSS_ERR_CORRUPT, "bad packet length in the table at byte %zu",
                        off);
        s->plen[i++] = l + 1;
        nonempty++;
    }
    if (tend - pos != 2 * (size_t)nonempty)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the section table at byte %zu has %zu bytes too many",
                    off, tend - pos);
    for (i = 0; i < np; i++)
        if (s->plen[i]) {
            s->check[i] = (uint16_t)(b[pos] | b[pos + 1] << 8);
            pos += 2;
        }
    s->start = off;
    s->end = tend + 4;
    s->data = tend + 4;
    return 1;
}

/* The walk over the sections from off (SPEC 10.1, 10.6 step 3): up to
 * max_sections tables and their packets, each packet given to fn. The one
 * walker of the reader, of its prefix scan and of wss_stream_packets.
 * Returns 0, a damaged table's error (negative) or what fn returned. */
int wss_v1_walk_packets(const uint8_t *b, size_t len, size_t off, const Layout *full, int order,
                        int32_t max_sections, SectionFn pre, PacketFn fn, void *ctx, Walk *w,
                        char *err, size_t errlen)
{
    const int32_t ns = wss_v1_section_count(full, order);
    const int32_t np = wss_v1_packets_per_section(full, order);
    memset(w, 0, sizeof *w);
    w->end = off;
    Section sec = {0};
    sec.plen = malloc(((size_t)np + 1) * sizeof *sec.plen);
    sec.check = malloc(((size_t)np + 1) * sizeof *sec.check);
    int rc = !sec.plen || !sec.check ? WSS_ERR_NOMEM : 0;
    for (int32_t s = 0; s < ns && s < max_sections && !rc && !w->truncated; s++) {
        if (pre) {
            const int t = pre(ctx, s, &off);
            if (t <= 0) {
                rc = t;
                w->truncated = t == 0;
                break;
            }
            w->end = off;
        }
        const int t = wss_v1_read_table(b, len, off, np, &sec, err, errlen);
        if (t <= 0) {
            rc = t;
            w->truncated = t == 0;
            break;
        }
        w->tables++;
        w->table_bytes += sec.end - sec.start;
        size_t p = sec.data;
        w->end = sec.end;
        for (int32_t i = 0; i < np && !rc; i++) {
            PacketRef pk = {s, i, 0, 0, 0, p, sec.plen[i], sec.plen[i] ? sec.check[i] : 0};
            if (pk.n > len - p) {
                w->truncated = 1;
                break;
            }
            wss_v1_packet_at(full, order, s, i, &pk.j, &pk.l, &pk.r);
            rc = fn(ctx, &pk);
            p += pk.n;
            w->end = p;
        }
        off = p;
    }
    free(sec.plen);
    free(sec.check);
    return rc;
}

