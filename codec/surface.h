/* Queries on an original triangle mesh kept in double precision: closest
 * point and line intersection through an Embree 3 BVH, with filters on the
 * face normal, on a caller's face marks and on a ball. Internal to the codec.
 * Every query is deterministic and single-threaded; a surface may be queried
 * from one thread at a time. Without Embree, wss_surface_create returns
 * WSS_ERR_UNSUPPORTED. */
#ifndef WSS_SURFACE_H
#define WSS_SURFACE_H

#include <stdint.h>

#include "closest.h"
#include "wss_codec.h"

typedef struct WssSurface WssSurface;

/* Which faces and points a query accepts. Zero-initialise for "all". */
typedef struct WssSurfaceFilter {
    const double *normal;   /* if not NULL: only faces f with dot(n_f, normal) >= min_dot */
    double min_dot;         /* normal need not be unit; n_f is */
    const int32_t *mark;    /* if not NULL: only faces f with mark[f] == mark_value */
    int32_t mark_value;
    const double *center;   /* if not NULL: only points within radius of center */
    double radius;
} WssSurfaceFilter;

typedef struct WssSurfaceHit {
    int32_t face;           /* original face holding the point */
    double p[3];            /* the point, on that face, in double */
    double dist;            /* closest point: |p - q|; line: |t| |d| */
    double t;               /* line only: parameter of p along o + t d */
} WssSurfaceHit;

/* Builds the search structure, unit face normals (zero for zero-area faces),
 * vertex-to-face lists and boundary edges of m. m is borrowed: it must stay
 * alive and unchanged until wss_surface_free. */
int wss_surface_create(const WssMesh *m, WssSurface **out);
void wss_surface_free(WssSurface *s);

const WssMesh *wss_surface_mesh(const WssSurface *s);
/* 3 * nf unit normals, counter-clockwise faces facing outward. */
const double *wss_surface_normals(const WssSurface *s);
/* Triangles of m (a decoded output) whose normal faces away from the original
 * face holding the closest point of their centroid; zero-area ones are not
 * counted. The measure of "no flipped triangles". */
int64_t wss_surface_count_flipped(const WssSurface *s, const WssMesh *m);
/* Faces around vertex v: *count of them. */
const int32_t *wss_surface_vertex_faces(const WssSurface *s, int32_t v, int32_t *count);
/* Bit k set: edge k of face f (corners k and k + 1 mod 3) has no other face. */
unsigned wss_surface_boundary_edges(const WssSurface *s, int32_t f);
/* Bit k set: edge k of face f is a feature (sharp) edge, where the normals
 * of f and its neighbour differ by more than WSS_SURFACE_FEATURE_DEG. */
#define WSS_SURFACE_FEATURE_DEG 45.0
unsigned wss_surface_feature_edges(const WssSurface *s, int32_t f);
/* Bounding-box diagonal of the mesh. */
double wss_surface_diag(const WssSurface *s);

/* Work done on s so far: face tests (wss_surface_face_closest) plus
 * closest-point and line queries, each counted once. Deterministic, so
 * that callers can cap their work by it. */
int64_t wss_surface_work(const WssSurface *s);

/* Closest point r on triangle abc to p, wss_triangle_closest, is closest.h's. */

/* Closest point on face f to q (Ericson, Real-Time Collision Detection,
 * 5.1.5), in double; returns the squared distance and writes the point. */
double wss_surface_face_closest(const WssSurface *s, int32_t f, const double q[3], double p[3]);

/* Closest point on edge k of face f (corners k and k + 1 mod 3) to q;
 * returns the squared distance and writes the point. */
double wss_surface_edge_closest(const WssSurface *s, int32_t f, int k, const double q[3], double p[3]);

/* Closest point of the accepted faces to q within `radius` (INFINITY for no
 * bound). Returns 1 with *hit filled, 0 when no accepted face is that near,
 * or a negative WSS_ERR_*. With a ball in the filter, a face counts by its
 * closest point to q. */
int wss_surface_closest(const WssSurface *s, const double q[3], double radius,
                        const WssSurfaceFilter *flt, WssSurfaceHit *hit);

/* Intersections of the line o + t d, |t| <= tmax, with accepted faces: the
 * one with the smallest |t| (both directions are cast). d need not be unit;
 * tmax is in units of |d|. The point is rebuilt in double from the face and
 * the barycentric coordinates, so it lies on the face. Returns 1, 0 (no hit)
 * or a negative WSS_ERR_*. */
int wss_surface_line(const WssSurface *s, const double o[3], const double d[3], double tmax,
                     const WssSurfaceFilter *flt, WssSurfaceHit *hit);

#endif /* WSS_SURFACE_H */
