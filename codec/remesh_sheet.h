/* The remesher's search region (codec/remesh_sheet.c): the sheet of the
 * original surface around a new vertex's parents, grown face by face from the
 * faces that hold the parents' targets, and the closest-point queries on it.
 * Internal to the codec; Embree builds only. */
#ifndef WSS_REMESH_SHEET_H
#define WSS_REMESH_SHEET_H

#include <stdint.h>

#include "surface.h"
#include "wss_codec.h"

/* Faces the sheet search crosses: a little past perpendicular, so it walks
 * round creases and rims but not onto a sheet facing the other way. */
#define WSS_SHEET_WALK_MIN_DOT -0.2

/* Most faces one sheet holds: WSS_SHEET_LIMIT_SCALE times the original faces
 * per triangle of the level being sampled, within WSS_SHEET_MIN_FACES ..
 * WSS_SHEET_MAX_FACES (wss_sheet_limit). A search ball of one parent edge
 * holds about 7 such triangles' worth of faces and a repair's, 1.5 edges,
 * about 16, so the limit stops only searches that wander along a much longer
 * edge than the level's typical one: the long edges of a minimal base over a
 * dense original (a mesh with many holes), where every search, and every
 * repair candidate, would otherwise visit much of the mesh. The search is
 * breadth first from the parents' faces, so a capped sheet is the part
 * nearest them. */
#define WSS_SHEET_LIMIT_SCALE 32
#define WSS_SHEET_MIN_FACES 256
#define WSS_SHEET_MAX_FACES 4096

/* The limit for sampling level j + 1 over nbf base triangles of an original
 * of nf faces. */
int64_t wss_sheet_limit(int64_t nf, int64_t nbf, int j);

typedef struct WssSheet {
    const WssSurface *s;
    const WssMesh *m;
    const double *fn;
    int32_t *stamp;  /* per face: cur = in the sheet, cur + 1 = rejected (caller-owned, nf zeros) */
    int32_t cur;
    int32_t *comp;   /* faces of the current sheet, in search order (grown here; caller frees) */
    int64_t n, cap;
    int64_t limit;   /* most faces of a sheet (wss_sheet_limit) */
    int64_t capped;  /* searches stopped at the limit */
} WssSheet;

/* Grows the sheet: the faces reachable from `start` (nstart face ids, < 0
 * skipped) through faces that meet the ball (center, r) and face n at least
 * WSS_SHEET_WALK_MIN_DOT, at most c->limit of them. The start faces are
 * in it regardless: they hold the parents' targets. With goal >= 0 the
 * search stops as soon as it reaches that face and returns 1 (0 when it
 * cannot). Negative WSS_ERR_* on failure. */
int wss_sheet_grow(WssSheet *c, const double center[3], double r, const double n[3], const int32_t *start,
                   int nstart, int32_t goal);

/* Closest point p to q on the sheet's faces facing n by min_dot (any face
 * when n is NULL) and its face; 1 when there is one. */
int wss_sheet_closest(const WssSheet *c, const double q[3], const double *n, double min_dot, double p[3],
                      int32_t *face);

/* Closest point p to q on the original boundary edges of the sheet. */
int wss_sheet_boundary_closest(const WssSheet *c, const double q[3], double p[3], int32_t *face);

#endif /* WSS_REMESH_SHEET_H */
