/* Shared between adapt.c and adapt_criteria.c: the per-(code, levels left)
 * table the counts read, built once by a caller that counts many times. */
#ifndef WSS_ADAPT_INTERNAL_H
#define WSS_ADAPT_INTERNAL_H

#include "wss_adapt.h"

/* Triangles drawn by a triangle of code c with r levels left, and the depth
 * (levels below it) of its finest drawn triangle. */
typedef struct WssAdaptCountTable {
    int64_t tris[64][WSS_MAX_LEVELS + 1];
    int8_t depth[64][WSS_MAX_LEVELS + 1];
} WssAdaptCountTable;

void wss_adapt_count_table(WssAdaptCountTable *ct, int levels);

/* wss_adapt_count with a table built for at least `level` levels. */
int wss_adapt_count_with(const WssSemiRegular *sr, int level, const uint8_t *codes,
                         const WssAdaptCountTable *ct, int64_t *triangles, int64_t *vertices);

/* The same for every level 0..max_level at once: triangles[] and vertices[]
 * have max_level + 1 entries. */
int wss_adapt_count_levels(const WssSemiRegular *sr, int max_level, const uint8_t *codes,
                           const WssAdaptCountTable *ct, int64_t *triangles, int64_t *vertices);

/* New vertices inside a base edge at `level`: split, or with 0, 1 or 2 hot
 * end points (the patch's vertex count by Euler's formula needs them). */
int64_t wss_adapt_edge_vertices(int level, int split, int hot_ends);

/* Adds to sum the distances (lattice units) of the points born at level j
 * (>= 1, sr holding levels j - 1 and j) in base triangle t from the midpoints
 * of their parent edges at level j - 1, in lattice order, and returns it. An
 * odd lattice point (u, v) of level j lies on the edge between (u - 1, v) and
 * (u + 1, v) (u odd, v even), (u, v - 1) and (u, v + 1) (u even, v odd) or
 * (u + 1, v - 1) and (u - 1, v + 1) (both odd); the parents are even points,
 * whose ids name the same vertices at level j - 1 (nested numbering). Used by
 * the detail criterion and by the error a selection removes. */
double wss_adapt_born_distance(const WssSemiRegular *sr, int j, int32_t t, double sum);

#endif /* WSS_ADAPT_INTERNAL_H */
