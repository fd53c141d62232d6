/* The encoder's semi-regular remesher: per level, a target point on the
 * original surface for every vertex of the level, normal-mesh style (new
 * vertices where the predicted normal line meets the surface), with checks
 * that keep the targets on the right sheet and the target triangles unfolded.
 * Internal to the codec. Without Embree every function returns
 * WSS_ERR_UNSUPPORTED. */
#ifndef WSS_REMESH_H
#define WSS_REMESH_H

#include <stdint.h>

#include "surface.h"
#include "wss_codec.h"

/* What one level's remesh did (counts of odd vertices unless stated). */
typedef struct WssRemeshLevelStats {
    int64_t samples;      /* odd vertices given a new target */
    int64_t ray_hits;     /* placed where the normal line met the surface */
    int64_t fallbacks;    /* the line found nothing acceptable: closest point used */
    int64_t boundary;     /* on a boundary edge: closest point of the original boundary */
    int64_t creases;      /* both parents on sharp edges: snapped onto the original's sharp edges */
    int64_t wrong_sheet;  /* first sample on a face facing away from the predicted normal */
    int64_t folds;        /* level j+1 target triangles folded before any repair */
    int64_t repaired;     /* odd vertices moved to undo a fold or a wrong sheet */
    int64_t folds_left;   /* folded target triangles left after the last repair pass */
    int passes;           /* repair passes run */
    int64_t capped;       /* sheet searches stopped at their face limit (remesh_sheet.h) */
    int64_t work_sample;  /* surface work (wss_surface_work) of the sampling */
    int64_t work_repair;  /* and of the fold repairs */
    int repair_capped;    /* 1 when the repairs stopped at their work cap */
    double max_dist;      /* largest |target - prediction| over odd vertices (world units) */
    double rms_dist;      /* RMS of the same */
} WssRemeshLevelStats;

/* Targets of the base vertices: the closest surface point to each of the nbv
 * positions pos (3 * nbv world doubles) and its face. For vertices the
 * decimation kept, that is the original vertex. target (3 * nbv) and face
 * (nbv) are caller-owned. */
int wss_remesh_base(const WssSurface *s, int32_t nbv, const double *pos, double *target,
                    int32_t *face);

/* Targets of level j + 1 of sr (j + 1 <= sr->levels; only sr's topology is
 * read). pred and normal: 3 * nv[j + 1] world doubles, the prediction of
 * level j + 1 and a unit normal per vertex of it; prev_target and prev_face:
 * the targets of level j (3 * nv[j]) and their faces (nv[j]). Even vertices
 * (ids below nv[j]) keep their level-j target; odd ones get a new surface
 * point near their prediction. target (3 * nv[j + 1]) and face (nv[j + 1])
 * are caller-owned outputs; st may be NULL. Deterministic. */
int wss_remesh_level(const WssSurface *s, const WssSemiRegular *sr, int j, const double *pred,
                     const double *normal, const double *prev_target, const int32_t *prev_face,
                     double *target, int32_t *face, WssRemeshLevelStats *st);

/* Number of target triangles that are folded: zero area, or a normal that
 * faces away from the original surface at one of their corners (at the
 * corner's face, or any face holding the corner's target). This is the test
 * wss_remesh_level repairs against. tri: 3 * ntri ids into target and face. */
int64_t wss_remesh_count_folds(const WssSurface *s, const int32_t *tri, int64_t ntri,
                               const double *target, const int32_t *face);

/* Number of triangles of a mesh pos (world doubles, indexed by tri: 3 * ntri)
 * that are flipped against the original: zero area, or a normal that faces
 * away from the original face holding the closest point of the triangle's
 * centroid (the measure of a decoded output). flag (ntri, may be NULL)
 * receives 1 for each flipped triangle. */
int64_t wss_remesh_count_flips(const WssSurface *s, const int32_t *tri, int64_t ntri, const double *pos,
                               uint8_t *flag);

/* What the decoder reconstructs for vertex v of the level being checked when
 * its target is `target`: out gets the point (the quantisation of its
 * details). ctx is the caller's. */
typedef void (*WssRemeshQuantise)(void *ctx, int32_t v, const double target[3], double out[3]);

/* The check of level `level` of sr as reconstructed (pos: 3 * nv[level]
 * world doubles): the flipped triangles (wss_remesh_count_flips; *flips gets
 * their number when flips is not NULL) are repaired by relaxing their
 * vertices, and those within `rings` rings of them (more in later
 * iterations), on the original surface; a region the relaxation cannot
 * unfold is moved towards its prediction pred (3 * nv[level] world doubles,
 * may be NULL), with details halved, quartered or dropped; what is left is
 * tried vertex by vertex. Every move is scored on what the decoder will
 * draw (quant, or the targets themselves when quant is NULL) and kept only
 * when fewer triangles are flipped around it (or as many, facing away
 * less). Vertices on the mesh boundary and those with ids below fixed_below
 * stay (0: every vertex may move; nv[level - 1]: only the odd ones). The
 * new points go into target and face (3 * nv[level], nv[level]: the current
 * targets on entry), and moved[v] is set to 1 for each vertex moved
 * (nv[level] bytes, caller-owned, not cleared). What the moves leave is
 * untangled over disks with a clean border (remesh_unflip_disk.c). The work of
 * one call is capped (CHECK_WORK surface queries per triangle); *capped
 * (may be NULL) gets 1 when the cap stopped it. Returns the number of
 * vertices newly marked, or a negative WSS_ERR_*. Deterministic. */
int64_t wss_remesh_unflip(const WssSurface *s, const WssSemiRegular *sr, int level, int rings,
                          int32_t fixed_below, const double *pos, const double *pred, WssRemeshQuantise quant,
                          void *qctx, double *target, int32_t *face, uint8_t *moved, int64_t *flips,
                          int *capped);

/* The finest level's last repair (nothing is predicted from it, so a move
 * changes one vertex alone): each corner of a flipped triangle left by the
 * check may move onto the sheet of one of its ring neighbours (closest
 * points on the original faces facing that neighbour's normal, or on those
 * faces' feature edges, within two mean ring edges), kept when fewer
 * triangles around it are flipped (or as many, facing away less); the
 * moves are written only when the level's count falls. Arguments as
 * wss_remesh_unflip (every vertex but the mesh boundary may move); *flips
 * (may be NULL) gets the flipped triangles left. Returns the number of
 * vertices newly marked, or a negative WSS_ERR_*. Deterministic. */
int64_t wss_remesh_unflip_last(const WssSurface *s, const WssSemiRegular *sr, int level, const double *pos,
                               WssRemeshQuantise quant, void *qctx, double *target, int32_t *face,
                               uint8_t *moved, int64_t *flips);

/* The remesher's and its check's small vector helpers. */
static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double dist2(const double a[3], const double b[3])
{
    const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

#endif /* WSS_REMESH_H */
