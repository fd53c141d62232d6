/* OpenSubdiv as the reference for the codec's Loop synthesis: a C face of a
 * thin C++ adapter (conformance/osd_ref.cpp). Positions are doubles. */
#ifndef WSS_OSD_REF_H
#define WSS_OSD_REF_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct WssOsdRef WssOsdRef;

/* Refines the triangle mesh (tri: 3 * nf ids over nv vertices, pos: 3 * nv)
 * uniformly `levels` times with the Loop scheme and boundary interpolation
 * VTX_BOUNDARY_EDGE_ONLY, and interpolates the positions to every level.
 * Returns NULL on failure (the message, if any, goes to stderr). */
WssOsdRef *wss_osd_refine(const int32_t *tri, int32_t nf, int32_t nv, const double *pos,
                          int levels);
void wss_osd_free(WssOsdRef *r);

int32_t wss_osd_vertex_count(const WssOsdRef *r, int level);
/* Positions of a level (3 * count doubles, owned by r). */
const double *wss_osd_positions(const WssOsdRef *r, int level);
/* Child vertex at level + 1 of vertex v of level (GetVertexChildVertex). */
int32_t wss_osd_vertex_child(const WssOsdRef *r, int level, int32_t v);
/* Child vertex at level + 1 of edge (a, b) of level (FindEdge and
 * GetEdgeChildVertex), or -1 when there is no such edge. */
int32_t wss_osd_edge_child(const WssOsdRef *r, int level, int32_t a, int32_t b);
/* Limit positions of the last level's vertices (PrimvarRefiner::Limit),
 * 3 * count doubles into out. */
int wss_osd_limit(const WssOsdRef *r, double *out);

/* Times, in milliseconds, of building the refiner and refining `levels`
 * times (topology) and of interpolating positions to the last level; the
 * median of `repeats` runs each. */
int wss_osd_time(const int32_t *tri, int32_t nf, int32_t nv, const double *pos, int levels,
                 int repeats, double *topology_ms, double *interpolate_ms, int64_t *faces);

#ifdef __cplusplus
}
#endif

#endif /* WSS_OSD_REF_H */
