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

#endif /* WSS_ADAPT_INTERNAL_H */
