/* Private parts of the semi-regular mesh: topology tables shared by the
 * synthesis kernels, lattice indexing and the spec's rounding rule. */
#ifndef WSS_SR_INTERNAL_H
#define WSS_SR_INTERNAL_H

#include <stdint.h>

#include "wss_codec.h"

#define WSS_LOOP_MAX_TRIG (2 * WSS_MAX_VALENCE + 2)

extern const int32_t wss_loop_beta_q30[WSS_MAX_VALENCE + 1];
extern const int32_t wss_loop_chi_q30[WSS_MAX_VALENCE + 1];
extern const int32_t wss_loop_cos_q30[WSS_LOOP_MAX_TRIG + 1];
extern const int32_t wss_loop_sin_q30[WSS_LOOP_MAX_TRIG + 1];

/* Q30 weights of the boundary (crease) rules; exact dyadic values except 1/6. */
#define WSS_Q30_ONE (INT64_C(1) << 30)
#define WSS_Q30_SIXTH INT64_C(178956971) /* round(2^30 / 6) */

/* The spec's rounding: x / 2^s rounded to nearest, halves towards +infinity,
 * i.e. floor((x + 2^(s-1)) / 2^s). Both gcc and clang define >> on negative
 * values as an arithmetic shift, which is that floor. */
_Static_assert((-3 >> 1) == -2, "arithmetic right shift required");
static inline int64_t wss_round_shift(int64_t x, int s)
{
    return (x + (INT64_C(1) << (s - 1))) >> s;
}

struct WssSrTopology {
    int finest;          /* level of `grid` */
    int32_t *grid;       /* nbf * grid_size(finest): vertex id of each lattice point */
    int64_t grid_size;   /* points per base triangle at the finest level */
    /* Base vertex fans: the faces around vertex v in counter-clockwise order,
     * fan_face[fan_off[v] .. fan_off[v+1]), with the corner v has in each. A
     * boundary vertex's fan starts at the face whose edge leaving v is on the
     * boundary. */
    int32_t *fan_off, *fan_face;
    uint8_t *fan_corner, *boundary_vertex;
    /* rank_uv[b], b = 1..finest: (u, v) at level b of the vertices born at
     * level b inside a base triangle, in id order (2 values per vertex). */
    uint16_t *rank_uv[WSS_MAX_LEVELS + 1];
    /* One allocation for every level's positions (pos[j] point into it once
     * level j is computed), so a new level costs no fresh page faults. */
    int32_t *pos_arena;
    int64_t pos_offset[WSS_MAX_LEVELS + 1];
    /* With wss_sr_alloc_positions_block: the block the arena starts
     * (NULL: the arena came from the heap), the scratch that follows it,
     * and after the scratch the caller's part of the block. */
    struct WssPageBlock *block;
    uint8_t *scratch;
    size_t scratch_bytes;
    uint8_t *tail;
};

/* Points of a level's triangular grid per base triangle, and the index of
 * (u, v) in it (rows of constant v, u increasing). */
static inline int64_t wss_grid_points(int64_t n)
{
    return (n + 1) * (n + 2) / 2;
}
static inline int64_t wss_grid_index(int64_t n, int64_t u, int64_t v)
{
    return v * (n + 1) - v * (v - 1) / 2 + u;
}

/* Edge frame: a point at s along edge k of a triangle (from corner k towards
 * corner k + 1) and r rows inwards, as (u, v) lattice coordinates, n = 2^j.
 * Each frame is an orientation-preserving lattice map of edge 0's. */
static inline void wss_edge_frame(int k, int64_t n, int64_t s, int64_t r, int64_t *u, int64_t *v)
{
    if (k == 0) {
        *u = s, *v = r;
    } else if (k == 1) {
        *u = n - s - r, *v = s;
    } else {
        *u = r, *v = n - s - r;
    }
}

/* New vertices inside one base triangle at level b >= 1. */
static inline int64_t wss_fresh_per_face(int b)
{
    const int64_t h = (int64_t)1 << (b - 1);
    return (h - 1) * 3 * h / 2;
}

/* Loop prediction of level j + 1 on the vertices of the base faces with
 * face_mask[t] != 0 only (NULL: all): a base vertex or edge when one of its
 * faces is marked. The others keep what the positions held (a region
 * decode's synthesis, SPEC 10.7). */
int wss_loop_predict_where(WssSemiRegular *sr, int j, const uint8_t *face_mask);
/* wss_sr_create without the lattice map (topo->grid), for a decode that
 * gives it a place in its block (wss_sr_alloc_positions_block) before any
 * use of it: everything else (edges, fans, counts) is there. */
int wss_sr_create_topology(const int32_t *tri, int32_t nbf, int32_t nbv, int levels,
                           WssSemiRegular **out, char *err, size_t errlen);
/* Allocates the positions of every level zeroed and lazily (pages a
 * restricted synthesis never writes are never touched), before
 * wss_sr_set_base. */
int wss_sr_alloc_positions_zeroed(WssSemiRegular *sr);
/* The same, with scratch_bytes of scratch after the positions (topo->scratch,
 * 64-byte aligned, contents undefined) and then tail_bytes more (topo->tail,
 * 64-byte aligned, zeroed) in one block of fresh pages (a WssPageBlock,
 * topo->block); a mesh made by wss_sr_create_topology gets its lattice map
 * there too, built at the block's start: a region decode's map, positions,
 * the reader's contexts, the synthesis's sparse details and the
 * coefficients fill huge pages together. Whoever keeps pointers into the
 * tail past wss_sr_free takes a reference to topo->block
 * (wss_page_block_retain). */
int wss_sr_alloc_positions_block(WssSemiRegular *sr, size_t scratch_bytes, size_t tail_bytes);

/* Large arrays (huge pages where the system has them: first touch of 4 KiB
 * pages is a large part of the cost of a fresh level), not zeroed; freed
 * blocks are kept for the next decode (alloc.c). Free with wss_free_large,
 * which also takes any other malloc'ed pointer (and NULL) to free(). */
void *wss_alloc_large(size_t bytes);
void wss_free_large(void *p);
/* Maps the pages of [p, p + bytes) writable in one call (Linux's
 * MADV_POPULATE_WRITE; elsewhere nothing), contents unchanged: for memory
 * that is about to be written page by page, one call instead of a fault per
 * page (a fault costs ~13 us of CPU time on a paravirtualised VM, the call
 * ~1 us a page and the first write after it ~6 us). */
void wss_prefault(void *p, size_t bytes);
/* Zeroed fresh pages for a block written mostly from its start, 2 MiB
 * aligned, with huge pages on its whole 2 MiB chunks and on a last partial
 * chunk at least half as large (Linux; elsewhere calloc); *mapped is what
 * wss_free_pages needs. NULL when out of memory. */
void *wss_alloc_pages(size_t bytes, size_t *mapped);
void wss_free_pages(void *p, size_t mapped);
/* A block of wss_alloc_pages shared by several owners (a region decode's
 * positions, which go with the mesh, and its coefficients, which go with
 * the WssCoded): created with one reference, unmapped when the last one is
 * released (NULL: nothing). NULL when out of memory. */
typedef struct WssPageBlock {
    uint8_t *p;
    size_t bytes, mapped;
    _Atomic int refs;
} WssPageBlock;
WssPageBlock *wss_page_block_new(size_t bytes);
void wss_page_block_retain(WssPageBlock *b);
void wss_page_block_release(WssPageBlock *b);
/* Whether p points into b's bytes (b or p NULL: no). */
int wss_page_block_holds(const WssPageBlock *b, const void *p);

/* Calls fn for every vertex of level j with its neighbours in counter-
 * clockwise order; a boundary vertex's ring runs from one boundary neighbour
 * to the other. */
typedef void (*WssRingFn)(void *ctx, int32_t v, const int32_t *ring, int m, int boundary);
void wss_sr_for_each_ring(const WssSemiRegular *sr, int j, WssRingFn fn, void *ctx);
/* The same, passing over the vertices whose three values in coeff (3 per
 * vertex of level j) are zero; coeff NULL: every vertex. */
void wss_sr_for_each_ring_where(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                WssRingFn fn, void *ctx);
/* The ring of vertex id (0 <= id < nv[j]) at level j, as the walks above
 * give it (the same neighbours in the same order), found from the id alone
 * through SPEC 2's numbering; returns its length, *boundary as they pass it.
 * For walks in id order over a few vertices (the nonzero details). */
int wss_sr_ring_of(const WssSemiRegular *sr, int j, int32_t id, int32_t *ring, int *boundary);
/* The same over the vertices of the base faces with face_mask[t] != 0 (a
 * base vertex or edge when one of its faces is marked; NULL: all); fn NULL
 * only counts. The base vertices and the points on base edges come first,
 * then each marked face's inner points, face by face; done (NULL: none) is
 * called with t = -1 after the former and with t after each face's inner
 * points, count being the vertices visited so far. An inner point's ring
 * lies in its own face, so a face's inner points are read by that face's
 * visits only (what lets wss_add_details_sparse write them face by face).
 * Returns the vertices visited. */
typedef void (*WssFaceDoneFn)(void *ctx, int32_t t, int64_t count);
int64_t wss_sr_for_each_ring_masked(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                    const uint8_t *face_mask, WssRingFn fn, WssFaceDoneFn done,
                                    void *ctx);

/* Vertex id of (t, u, v) at level j, read from the finest grid. */
static inline int32_t wss_sr_id(const WssSemiRegular *sr, int j, int64_t t, int64_t u, int64_t v)
{
    const struct WssSrTopology *tp = sr->topo;
    const int sh = tp->finest - j;
    const int64_t nf = (int64_t)1 << tp->finest;
    return tp->grid[t * tp->grid_size + wss_grid_index(nf, u << sh, v << sh)];
}

/* What a reader leaves for the synthesis (WssCoded.cache): the mesh it built
 * to lay out the packets, so that wss_reconstruct need not build it again.
 * Reached through a pointer, so that wss_reconstruct can take it from a
 * const WssCoded. */
/* An upper bound on the vertices of any level 1..level whose new positions
 * a restricted synthesis (WssCoded.face_levels) holds at once (what
 * wss_add_details_sparse holds, wss_sparse_details_peak): the base vertices
 * and edge points of the faces it gives details at that level, and one
 * base face's inner points. The sparse details take 16 bytes each. */
int64_t wss_restricted_details_bound(const WssSemiRegular *sr, const WssCoded *c, int level);

struct WssCodedCache {
    WssSemiRegular *sr; /* no positions set; NULL once taken */
    /* A reference to the block holding coefficients of a region decode
     * (the reader's mesh's, wss_sr_alloc_positions_block), or NULL: those
     * coefficients are not freed one by one. */
    WssPageBlock *block;
};

#endif /* WSS_SR_INTERNAL_H */
