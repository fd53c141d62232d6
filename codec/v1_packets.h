/* The packet layer of the version-1 stream (conformance/SPEC.md, 10.1 to
 * 10.5), private to codec/: the coding layout both sides derive from the base
 * mesh, the contexts and the coding of one packet's bit planes, the order of
 * the packets in the sections and the walk over the section tables. The
 * stream's header, regions, margins and reconstruction are stream_v1.c's. */
#ifndef WSS_V1_PACKETS_H
#define WSS_V1_PACKETS_H

#include <stddef.h>
#include <stdint.h>

#include "entropy.h"
#include "wss_codec.h"

/* Everything both sides derive from the base mesh and the header: which
 * region owns each vertex, the precincts (SPEC 10.3: a region's vertices of a
 * level, or with border precincts its inner and its border vertices), each
 * precinct's vertices per level in id order, and each vertex's parent in its
 * edge tree (-1: a root, or a parent in another precinct, which the packets
 * of this one cannot see). Precinct q of region q / parts; with parts = 2,
 * q even is the region's inner part and q odd its border. */
typedef struct Layout {
    int levels, nregions, nlayers, top, lshift, tshift;
    int parts;                             /* precincts per region: 1, or 2 with border ones */
    int whole;                             /* levels j < whole are one precinct, 0 (SPEC 10.3,
                                              header flag bit 2); 0: none */
    int32_t nprec;                         /* nregions * parts: packets per (level, layer) */
    int32_t nv[WSS_MAX_LEVELS + 1];
    int32_t *face_region;                  /* nbf */
    int32_t *owner;                        /* nv[levels]: the owning region (NULL: a region decode) */
    uint8_t *border[WSS_MAX_LEVELS + 1];   /* nv[j] per level with parts = 2: a border vertex */
    int32_t *reg_off[WSS_MAX_LEVELS + 1];  /* nprec + 1 per level */
    int32_t *reg_ids[WSS_MAX_LEVELS + 1];  /* nv[j] per level */
    int32_t *parent[WSS_MAX_LEVELS + 1];   /* nv[j] per level j >= 2 */
    /* Zeroed memory a region decode's layout takes its arrays from, in
     * order, before the heap (NULL: the heap only): the block of positions
     * the restricted synthesis fills next, so that it starts on pages
     * already mapped; the reader zeroes arena_used bytes when done. */
    uint8_t *arena;
    size_t arena_size, arena_used;
} Layout;

/* Border vertices of level j lie within this many level-j edges of a seam
 * (SPEC 10.3) in a stream of L levels: the margin D_j that level j needs in a
 * decode to level L (SPEC 10.7: D_L = 0, D_(L-1) = 2, else 3); a decode to a
 * coarser level needs less at every level. */
static inline int wss_v1_border_width(int j, int levels)
{
    return j >= levels ? 0 : j == levels - 1 ? 2 : 3;
}

/* Level j has border precincts when its band is narrower than a base face
 * (2 W_j < 2^j): at the coarse levels the band would hold most of a
 * region's vertices, so a region decode gains little there, and splitting
 * the few vertices of those levels costs contexts and table entries. The
 * levels with them are j >= this level (SPEC 10.3). */
static inline int wss_v1_border_level(int levels)
{
    int j = 1;
    while (j < levels && 2 * wss_v1_border_width(j, levels) >= (1 << j))
        j++;
    return j;
}

/* The layout of levels 1..levels of a stream of stream_levels levels:
 * wss_v1_layout_regions, then wss_v1_layout_levels for every precinct. */
int wss_v1_layout_build(const WssSemiRegular *sr, int levels, int stream_levels,
                        int32_t region_size, int parts, Layout *lo);
/* The regions (SPEC 10.3): face_region, nregions, parts and nprec. */
int wss_v1_layout_regions(const WssSemiRegular *sr, int32_t region_size, int parts, Layout *lo);
/* Owners, precincts and parents of levels 1..levels, after the regions;
 * plev NULL: for every vertex; otherwise for the precincts q at the levels
 * j <= plev[q] only (a region decode): the other precincts' lists are empty,
 * there is no owner array, and border and parent are set only where those
 * lists need them (border on their regions' faces, parent of the listed
 * vertices). */
int wss_v1_layout_levels(const WssSemiRegular *sr, int levels, int stream_levels,
                         const uint8_t *plev, Layout *lo);

/* The coarse levels coded whole (header flag bit 2, SPEC 10.3): those below
 * the first level with border precincts. There a region's precinct would
 * hold a few dozen vertices, each (precinct, level) pays for learning its
 * contexts and for its table entries, and a region decode needs most of
 * those levels anyway (their margins are a face wide): precincts growing
 * towards the coarse levels, as JPEG 2000's precincts cover more of the
 * image at its lower resolutions. */
static inline int wss_v1_whole_levels(int levels)
{
    const int jb = wss_v1_border_level(levels);
    return jb > 1 ? jb : 0; /* Layout.whole: 0 when no level is below J_b */
}

/* The precinct of vertex v of level j. */
static inline int32_t wss_v1_precinct(const Layout *lo, int j, int32_t v)
{
    return j < lo->whole ? 0 : lo->parts == 1 ? lo->owner[v] : 2 * lo->owner[v] + lo->border[j][v];
}

/* A level-j vertex's parent (level j - 1) in precinct pq is visible to the
 * packets of precinct q (SPEC 10.4): in the same precinct, or at a level
 * coded whole, which every decode of level j has decoded. */
static inline int wss_v1_parent_visible(const Layout *lo, int j, int32_t pq, int32_t q)
{
    return j - 1 < lo->whole || pq == q;
}
void wss_v1_layout_free(Layout *lo);

/* Quality layers of a stream (SPEC 10.1). */
static inline int wss_v1_nlayers(int levels, int top, int ls, int ts)
{
    return levels ? top + 1 + (levels - 1) * ls + ts : 0;
}

/* The bit plane component k of level j's coefficients codes in layer l. */
static inline int wss_v1_plane(const Layout *lo, int l, int j, int k)
{
    return lo->top - l + (j - 1) * lo->lshift + (k > 0) * lo->tshift;
}

static inline uint32_t mag32(int32_t x)
{
    return x < 0 ? (uint32_t)0 - (uint32_t)x : (uint32_t)x;
}

/* Contexts of one (region, level) (SPEC 10.5). */
#define SIG_CTX 64
#define GROUP_CTX 16
#define GROUP_SIZE 32 /* vertices per group (SPEC 10.5) */
typedef struct Models {
    WssEcCtx2 sig[SIG_CTX];
    WssEcCtx2 group[GROUP_CTX];
    WssEcCtx2 sign[2][3];
    WssEcCtx2 refine[2][2];
} Models;

void wss_v1_models_init(Models *m);

/* One packet's coding: its level, layer and region, the coefficients. */
typedef struct PacketJob {
    const Layout *lo;
    int j, l, r;
    const int32_t *pc; /* level j-1 coefficients (NULL at level 1) */
    int32_t *c;        /* level j coefficients: the encoder's values, or those decoded so far */
    Models *m;
} PacketJob;

void wss_v1_encode_packet(const PacketJob *pj, WssEcEnc *e);
/* Decode a nonempty packet (fast or reference range decoder); return the OR
 * of 2^p over the planes p at which a coefficient became significant. */
/* gor (fast decoder only; NULL: none): the group magnitudes of the packet's
 * (precinct, level), for group g at gor[3 g + k] the OR of the magnitudes of
 * component k decoded so far, zero before its first packet and kept by the
 * decoder, which then tests a group's own coefficients without a pass over
 * them (group_parent_or); the output is the same with or without. */
int wss_v1_decode_packet_fast(const PacketJob *pj, WssEcDec *d, uint32_t *gor);
int wss_v1_decode_packet_ref(const PacketJob *pj, WssEcDecRef *d);

/* What the reader knows of a (region, level) for its empty packets: the OR
 * of 2^p over the planes at which its coefficients became significant (so
 * every magnitude is below twice its highest bit), that of its parents'
 * (precinct, level: precinct 0 when the parents' level is coded whole), and its group counts per class (the group's first vertex new at
 * the level or not, a vertex of the group with a parent in the region or
 * not), counted on first use (-1 before). */
typedef struct EmptyState {
    uint32_t sig, parent_sig;
    int32_t *cls; /* 4: odd * 2 + has_parent */
} EmptyState;

void wss_v1_decode_packet_empty(const PacketJob *pj, EmptyState *es);

/* ------------------------------------------------------------ order */

/* Packet (level j, layer l, precinct r) of a section: quality-major sections
 * are layers holding levels then precincts; level-major ones are levels
 * holding layers then precincts. */
static inline int32_t wss_v1_section_count(const Layout *lo, int order)
{
    return order == WSS_ORDER_LEVEL ? lo->levels : lo->nlayers;
}
static inline int32_t wss_v1_packets_per_section(const Layout *lo, int order)
{
    return (order == WSS_ORDER_LEVEL ? lo->nlayers : lo->levels) * lo->nprec;
}
static inline void wss_v1_packet_at(const Layout *lo, int order, int32_t s, int32_t i, int *j,
                                    int *l, int *r)
{
    *r = (int)(i % lo->nprec);
    if (order == WSS_ORDER_LEVEL)
        *j = (int)s + 1, *l = (int)(i / lo->nprec);
    else
        *l = (int)s, *j = (int)(i / lo->nprec) + 1;
}

/* A section's table, parsed: each packet's offset and length inside the
 * stream, and its 16-bit check. */
typedef struct Section {
    size_t start, end; /* bytes of the table (head and checksum included) */
    uint32_t *plen;
    uint16_t *check;
    size_t data;       /* offset of the first packet */
} Section;

/* Reads a varint of at most 5 bytes (values below 2^32); 0 on a bad or cut one. */
int wss_v1_get_varint(const uint8_t *p, size_t n, size_t *pos, uint32_t *out);
/* Reads the table at off: 1 read, 0 the stream ends inside it, or an error. */
int wss_v1_read_table(const uint8_t *b, size_t len, size_t off, int32_t np, Section *s,
                      char *err, size_t errlen);

/* One complete packet of a walk over the sections (wss_v1_walk_packets). */
typedef struct PacketRef {
    int32_t s, i;      /* section, and position in it */
    int j, l, r;       /* level, layer, precinct */
    size_t off, n;     /* where its payload is in the stream, and its length */
    uint16_t check;    /* the table's 16-bit check of a nonempty one */
} PacketRef;

/* Called for each complete packet in stream order; nonzero stops the walk
 * and is returned. */
typedef int (*PacketFn)(void *ctx, const PacketRef *pk);

typedef struct Walk {
    int32_t tables;     /* section tables read (a section cut inside its packets counts) */
    int truncated;      /* the stream ends inside a table or a packet */
    size_t end;         /* after the last packet or table walked */
    size_t table_bytes; /* of the tables read, heads and checksums included */
} Walk;

/* Called before section s's table (if not NULL), with *off where the
 * section starts: it may move *off past bytes that precede the table (the
 * progressive base's planes, SPEC 10.9). Returns 1 to go on, 0 when the
 * stream ends there (the walk stops as truncated), or an error code. */
typedef int (*SectionFn)(void *ctx, int32_t s, size_t *off);

int wss_v1_walk_packets(const uint8_t *b, size_t len, size_t off, const Layout *full, int order,
                        int32_t max_sections, SectionFn pre, PacketFn fn, void *ctx, Walk *w,
                        char *err, size_t errlen);

#endif /* WSS_V1_PACKETS_H */
