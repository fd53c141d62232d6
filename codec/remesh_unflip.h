/* The flip check's and the repairs' shared state and helpers: the check
 * and the first repair (codec/remesh_unflip.c) and the finest level's last
 * repair (codec/remesh_unflip_last.c). Internal to the remesher. */
#ifndef WSS_REMESH_UNFLIP_H
#define WSS_REMESH_UNFLIP_H

#include <stdbool.h>
#include <stdint.h>

#include "remesh.h"

#ifdef WSS_HAVE_EMBREE

/* A re-projected vertex must land on a face turned towards its ring's
 * surface normal by this much, so that thin parts do not swap sheets. */
#define PROJECT_MIN_DOT 0.3
/* How far a move off the surface (a blend towards the prediction, a
 * candidate left unprojected) may take a vertex, in its shortest edges: the
 * check must not trade a flip for a lost tip of a thin part (such moves
 * pull tips inwards). */
#define REACH 0.5
/* How far a move along the original surface (a relaxation step, a projected
 * candidate) may take a vertex, in the mean length of its ring's edges. The
 * shortest edge is no measure inside a pleat, where some edges have all but
 * collapsed and would freeze the vertices that must unfold them; a point on
 * the surface cannot pull a tip inwards the way an off-surface blend does.
 * Measured (bench_encoder, default base, flipped at L4 / L5): cow 37 / 107
 * with the shortest-edge reach for every move, 4 / 11 with this one; bones
 * 89 / 254 and 10 / 20. */
#define SURFACE_REACH 2.0

typedef struct Work {
    const WssSurface *s;
    const double *fn;
    const int32_t *tri;
    int32_t *off, *vt;      /* triangles around each vertex (CSR) */
    double *t;              /* working targets */
    double *p;              /* what the decoder makes of them */
    int32_t *pf;            /* working faces */
    uint8_t *vmark, *tmark;
    WssRemeshQuantise quant;
    void *qctx;
} Work;

/* A vertex's working state, to try a move and take it back. */
typedef struct Saved {
    double t[3], p[3];
    int32_t f;
} Saved;

/* Flipped triangles around the region's vertices, each once, and how far
 * they face away (sum of their cosines). */
typedef struct Score {
    int flips;
    double deficit;
} Score;

/* Rings grown at most, vertices of a disk at most, Gauss-Seidel sweeps. */
#define DISK_RINGS 8
#define DISK_MAX 1024
#define DISK_SWEEPS 400
/* Original points sampled near a disk for its distance to the original. */
#define DISK_SAMPLES 512
/* Triangles of a disk at most. */
#define DISK_TRIS (4 * DISK_MAX)

typedef struct Disk {
    int32_t *vs;      /* interior first (ni), then border (nv - ni) */
    int ni, nv;
    int32_t *tris;    /* triangles touching the interior */
    int nt;
    int32_t *nbr;     /* CSR ring of each interior vertex, local ids */
    int32_t *noff;
    double *x;        /* membrane positions, 3 per vertex */
    Saved *save, *keep;
    double *samples;  /* 3 per sample */
    int ns;
    int32_t *loc;     /* per level vertex: local id, or -1 */
    int32_t *fstamp;  /* per original face: visited by sample walk */
    int32_t fcur;
    int32_t *fq;      /* face queue of the sample walk */
    int64_t *edges;   /* 3 per triangle */
    int32_t *tstamp;  /* per level triangle: counted in the current pass */
    int32_t tcur;
} Disk;

/* The helpers the three files share, each described at its definition. */
#define UNFLIP_RING_MAX (2 * WSS_MAX_VALENCE + 8)
int wss_unflip_ring(const Work *w, int32_t v, int32_t nb[UNFLIP_RING_MAX]);
double wss_unflip_facing(const WssSurface *s, const double *fn, const double *pos, const int32_t *t);
bool wss_unflip_flipped(const WssSurface *s, const double *fn, const double *pos, const int32_t *t);
bool wss_unflip_work_init(Work *w, int32_t nv, int64_t ntri, const double *target, const double *pos, const int32_t *face);
void wss_unflip_work_free(Work *w);
int64_t wss_unflip_work_commit(const Work *w, int32_t from, int32_t nv, double *target, int32_t *face, uint8_t *moved);
void wss_unflip_put(Work *w, int32_t v, const double q[3], int32_t f);
void wss_unflip_save(const Work *w, int32_t v, Saved *sv);
void wss_unflip_restore(Work *w, int32_t v, const Saved *sv);
bool wss_unflip_on_border(const Work *w, int32_t v);
double wss_unflip_edge2(const Work *w, int32_t v, int mean);
bool wss_unflip_better(Score a, Score b);
Score wss_unflip_local_flips(Work *w, const int32_t *vs, int n);
bool wss_unflip_disk_alloc(Disk *d, const WssSurface *s, int32_t nv, int64_t ntri);
void wss_unflip_disk_clear(Disk *d);
double wss_unflip_disk_error(const Work *w, const Disk *d);
Score wss_unflip_disk_flips(Work *w, Disk *d);
void wss_unflip_disk_free(Disk *d);
int wss_unflip_disk_grow(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra);
/* A disk's untangling (wss_unflip_untangle, and the last repair's on a
 * corner's chart); 1 when it moved. */
typedef int (*UntangleFn)(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra);
int wss_unflip_disks(Work *w, int32_t nv, int64_t ntri, int32_t fixed_below, uint8_t *flag,
                     UntangleFn untangle, bool reflag, int64_t budget, bool *over);
void wss_unflip_disk_rings(const Work *w, Disk *d);
double wss_unflip_disk_ball(const Work *w, const Disk *d, double n[3], double c[3]);
void wss_unflip_disk_relax(Disk *d, int dim, double tol2);
void wss_unflip_disk_samples(const Work *w, Disk *d, const double n[3], const double center[3], double radius);
int wss_unflip_untangle(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra);

#endif /* WSS_HAVE_EMBREE */

#endif /* WSS_REMESH_UNFLIP_H */
