/* The check of a reconstructed level against the original: a triangle is
 * flipped when it faces away from the original face holding its centroid's
 * closest point (the measure of the decoded output). Flipped regions are
 * repaired by umbrella-operator relaxation (Taubin, SIGGRAPH 1995, section 4)
 * of their vertices with re-projection onto the original, as in the
 * tangential smoothing step of isotropic remeshing (Botsch and Kobbelt, SGP
 * 2004, section 3). */
#include "remesh.h"
#include "remesh_chart.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE

/* Work cap of one call, in surface work (wss_surface_work) per triangle of
 * the level: past it the check stops and keeps the moves made so far.
 * The test meshes use at most 208 (bones, levels 1 and 2, all rounds
 * together; 18-73 at levels 3 to 5); a base far from the surface (boeing's
 * coincident parts: 1,804 at level 1) would otherwise take minutes. */
#define CHECK_WORK 256
/* Relaxation sweeps per region, and the largest region (vertices). */
#define SWEEPS 8
#define MAX_REGION 192
/* Iterations of region relaxation and vertex passes per call; each one
 * widens the regions by a ring. */
#define ITERATIONS 4
/* Vertex-by-vertex passes over what the regions left. */
#define GREEDY_PASSES 4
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

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double dist2(const double a[3], const double b[3])
{
    const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

/* The cosine between the triangle's normal and the original's normal at its
 * centroid's closest point; -2 for zero area (no orientation). Flipped when
 * not positive. */
static double facing(const WssSurface *s, const double *fn, const double *pos, const int32_t *t)
{
    const double *a = pos + 3 * (int64_t)t[0], *b = pos + 3 * (int64_t)t[1], *c = pos + 3 * (int64_t)t[2];
    double u[3], w[3], n[3], g[3];
    for (int k = 0; k < 3; k++)
        u[k] = b[k] - a[k], w[k] = c[k] - a[k], g[k] = (a[k] + b[k] + c[k]) / 3.0;
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    const double nn = dot3(n, n);
    WssSurfaceHit h;
    if (!(nn > 0.0) || wss_surface_closest(s, g, INFINITY, NULL, &h) != 1)
        return -2.0;
    return dot3(n, fn + 3 * (int64_t)h.face) / sqrt(nn);
}

static bool flipped(const WssSurface *s, const double *fn, const double *pos, const int32_t *t)
{
    return !(facing(s, fn, pos, t) > 0.0);
}

int64_t wss_remesh_count_flips(const WssSurface *s, const int32_t *tri, int64_t ntri, const double *pos,
                               uint8_t *flag)
{
    const double *fn = wss_surface_normals(s);
    int64_t count = 0;
    for (int64_t i = 0; i < ntri; i++) {
        const bool f = flipped(s, fn, pos, tri + 3 * i);
        count += f;
        if (flag)
            flag[i] = f;
    }
    return count;
}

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

/* The working copies of a level (targets, decoded positions, faces) and the
 * triangles around each vertex, from w->tri; false when out of memory (the
 * caller frees what was allocated). */
static bool work_init(Work *w, int32_t nv, int64_t ntri, const double *target, const double *pos,
                      const int32_t *face)
{
    if (!(w->off = calloc((size_t)nv + 1, sizeof(int32_t))) ||
        !(w->vt = malloc(3 * (size_t)ntri * sizeof(int32_t))) ||
        !(w->t = malloc(3 * (size_t)nv * sizeof(double))) || !(w->p = malloc(3 * (size_t)nv * sizeof(double))) ||
        !(w->pf = malloc((size_t)nv * sizeof(int32_t))) || !(w->vmark = calloc((size_t)nv, 1)) ||
        !(w->tmark = calloc((size_t)ntri, 1)))
        return false;
    const int32_t *tri = w->tri;
    for (int64_t i = 0; i < 3 * ntri; i++)
        w->off[tri[i] + 1]++;
    for (int32_t v = 0; v < nv; v++)
        w->off[v + 1] += w->off[v];
    int32_t *fill = malloc((size_t)nv * sizeof(int32_t));
    if (!fill)
        return false;
    memcpy(fill, w->off, (size_t)nv * sizeof(int32_t));
    for (int64_t i = 0; i < 3 * ntri; i++)
        w->vt[fill[tri[i]]++] = (int32_t)(i / 3);
    free(fill);
    memcpy(w->t, target, 3 * (size_t)nv * sizeof(double));
    memcpy(w->p, pos, 3 * (size_t)nv * sizeof(double));
    memcpy(w->pf, face, (size_t)nv * sizeof(int32_t));
    return true;
}

static void work_free(Work *w)
{
    free(w->off);
    free(w->vt);
    free(w->t);
    free(w->p);
    free(w->pf);
    free(w->vmark);
    free(w->tmark);
}

/* Writes the working targets and faces of vertices from..nv-1 that differ
 * back to the caller's, marks them moved; the count newly marked. */
static int64_t work_commit(const Work *w, int32_t from, int32_t nv, double *target, int32_t *face, uint8_t *moved)
{
    int64_t n = 0;
    for (int32_t v = from; v < nv; v++) {
        const double *tv = w->t + 3 * (int64_t)v;
        if (dist2(tv, target + 3 * (int64_t)v) > 0.0 || w->pf[v] != face[v]) {
            memcpy(target + 3 * (int64_t)v, tv, 3 * sizeof(double));
            face[v] = w->pf[v];
            n += !moved[v];
            moved[v] = 1;
        }
    }
    return n;
}

/* Sets the working target of v, and its reconstruction. */
static void put(Work *w, int32_t v, const double q[3], int32_t f)
{
    memcpy(w->t + 3 * (int64_t)v, q, 3 * sizeof(double));
    if (w->quant)
        w->quant(w->qctx, v, q, w->p + 3 * (int64_t)v);
    else
        memcpy(w->p + 3 * (int64_t)v, q, 3 * sizeof(double));
    w->pf[v] = f;
}

/* A vertex's working state, to try a move and take it back. */
typedef struct Saved {
    double t[3], p[3];
    int32_t f;
} Saved;

static void save_vertex(const Work *w, int32_t v, Saved *sv)
{
    memcpy(sv->t, w->t + 3 * (int64_t)v, sizeof sv->t);
    memcpy(sv->p, w->p + 3 * (int64_t)v, sizeof sv->p);
    sv->f = w->pf[v];
}

static void restore_vertex(Work *w, int32_t v, const Saved *sv)
{
    memcpy(w->t + 3 * (int64_t)v, sv->t, sizeof sv->t);
    memcpy(w->p + 3 * (int64_t)v, sv->p, sizeof sv->p);
    w->pf[v] = sv->f;
}

/* A vertex is on the mesh boundary when it has more neighbours than
 * triangles (a closed fan has as many of each). */
static bool on_border(const Work *w, int32_t v)
{
    int32_t nb[2 * WSS_MAX_VALENCE + 8];
    int n = 0, ntri = 0;
    for (int32_t i = w->off[v]; i < w->off[v + 1]; i++, ntri++) {
        const int32_t *t = w->tri + 3 * (int64_t)w->vt[i];
        for (int k = 0; k < 3; k++) {
            bool dup = t[k] == v;
            for (int q = 0; q < n && !dup; q++)
                dup = nb[q] == t[k];
            if (!dup && n < (int)(sizeof nb / sizeof nb[0]))
                nb[n++] = t[k];
        }
    }
    return n != ntri;
}

/* The squared shortest (mean: 0) or mean (mean: 1) length of v's ring
 * edges, in the decoder's positions. */
static double edge2(const Work *w, int32_t v, int mean)
{
    double e2 = INFINITY, sum = 0.0;
    int n = 0;
    for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
        const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
        for (int k = 0; k < 3; k++)
            if (t[k] != v) {
                const double d = dist2(w->p + 3 * (int64_t)v, w->p + 3 * (int64_t)t[k]);
                e2 = fmin(e2, d), sum += sqrt(d), n++;
            }
    }
    if (mean && n)
        return (sum / n) * (sum / n);
    return isinf(e2) ? 0.0 : e2;
}

/* Flipped triangles around the region's vertices, each once, and how far
 * they face away (sum of their cosines). */
typedef struct Score {
    int flips;
    double deficit;
} Score;

static bool better(Score a, Score b)
{
    return a.flips < b.flips || (a.flips == b.flips && a.deficit > b.deficit + 1e-6);
}

static Score local_flips(Work *w, const int32_t *vs, int n)
{
    Score sc = {0, 0.0};
    int32_t seen[8 * MAX_REGION];
    int ns = 0;
    for (int i = 0; i < n; i++)
        for (int32_t q = w->off[vs[i]]; q < w->off[vs[i] + 1]; q++) {
            const int32_t t = w->vt[q];
            if (w->tmark[t])
                continue;
            w->tmark[t] = 1;
            if (ns < (int)(sizeof seen / sizeof seen[0]))
                seen[ns++] = t;
            const double f = facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)t);
            if (!(f > 0.0))
                sc.flips++, sc.deficit += f;
        }
    for (int i = 0; i < ns; i++)
        w->tmark[seen[i]] = 0;
    return sc;
}

/* One Jacobi sweep: every movable vertex to the surface point nearest its
 * ring's centroid, on faces facing the ring's surface normal, within reach
 * of where it started. */
static void relax(Work *w, const int32_t *vs, const uint8_t *movable, const Saved *home,
                  const double *reach2, int n)
{
    double np[MAX_REGION][3];
    int32_t nf[MAX_REGION];
    uint8_t go[MAX_REGION];
    for (int i = 0; i < n; i++) {
        const int32_t v = vs[i];
        go[i] = 0;
        if (!movable[i])
            continue;
        double c[3] = {0, 0, 0}, sn[3] = {0, 0, 0};
        int cnt = 0;
        for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
            const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
            for (int k = 0; k < 3; k++) {
                if (t[k] == v)
                    continue;
                for (int d = 0; d < 3; d++) {
                    c[d] += w->p[3 * (int64_t)t[k] + d];
                    sn[d] += w->fn[3 * (int64_t)w->pf[t[k]] + d];
                }
                cnt++;
            }
        }
        if (!cnt)
            continue;
        double r2 = 0.0;
        for (int d = 0; d < 3; d++)
            c[d] /= cnt;
        for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
            const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
            for (int k = 0; k < 3; k++)
                r2 = fmax(r2, dist2(c, w->p + 3 * (int64_t)t[k]));
        }
        /* Tangential move only (the centroid's offset less its component
         * along the surface normal at v): a plain umbrella step would pull
         * the rims of thin parts inwards and shrink them. */
        const double *pv = w->t + 3 * (int64_t)v, *nv = w->fn + 3 * (int64_t)w->pf[v];
        double off[3] = {c[0] - pv[0], c[1] - pv[1], c[2] - pv[2]};
        const double along = dot3(off, nv);
        for (int d = 0; d < 3; d++)
            c[d] = pv[d] + off[d] - along * nv[d];
        WssSurfaceFilter flt = {sn, PROJECT_MIN_DOT * sqrt(dot3(sn, sn)), NULL, 0, NULL, 0};
        WssSurfaceHit h;
        if (dot3(sn, sn) > 0.0 && wss_surface_closest(w->s, c, sqrt(r2), &flt, &h) == 1 &&
            dist2(h.p, home[i].t) <= reach2[i]) {
            memcpy(np[i], h.p, sizeof h.p);
            nf[i] = h.face;
            go[i] = 1;
        }
    }
    for (int i = 0; i < n; i++)
        if (go[i])
            put(w, vs[i], np[i], nf[i]);
}

/* The vertices of triangle t and `rings` rings around them. */
static int region(Work *w, const int32_t *t, int rings, int32_t *vs)
{
    int n = 0;
    for (int k = 0; k < 3; k++)
        if (!w->vmark[t[k]])
            w->vmark[t[k]] = 1, vs[n++] = t[k];
    int lo = 0;
    for (int r = 0; r < rings; r++) {
        const int hi = n;
        for (int i = lo; i < hi; i++)
            for (int32_t q = w->off[vs[i]]; q < w->off[vs[i] + 1]; q++) {
                const int32_t *tt = w->tri + 3 * (int64_t)w->vt[q];
                for (int k = 0; k < 3; k++)
                    if (!w->vmark[tt[k]] && n < MAX_REGION)
                        w->vmark[tt[k]] = 1, vs[n++] = tt[k];
            }
        lo = hi;
    }
    for (int i = 0; i < n; i++)
        w->vmark[vs[i]] = 0;
    return n;
}

/* One vertex's best place among a few candidates, by the flips around it:
 * halfway to each neighbour and the ring's centroid (within REACH shortest
 * edges), the prediction and halfway to it, each as is (a detail need not
 * end on the surface) and projected onto the original. 1 when it moved. */
static int greedy_vertex(Work *w, int32_t v, const double *pred)
{
    enum { MAXC = 2 * WSS_MAX_VALENCE + 16 };
    double cand[MAXC][3], ring[3] = {0, 0, 0};
    int nc = 0, cnt = 0;
    const double *tv = w->t + 3 * (int64_t)v;
    for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
        const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
        for (int k = 0; k < 3; k++) {
            if (t[k] == v || nc >= MAXC - 4)
                continue;
            const double *u = w->p + 3 * (int64_t)t[k];
            for (int d = 0; d < 3; d++)
                cand[nc][d] = 0.5 * (tv[d] + u[d]), ring[d] += u[d];
            nc++, cnt++;
        }
    }
    if (!cnt)
        return 0;
    for (int d = 0; d < 3; d++)
        cand[nc][d] = ring[d] / cnt;
    nc++;
    const int nnear = nc;
    if (pred) {
        memcpy(cand[nc++], pred + 3 * (int64_t)v, 3 * sizeof(double));
        for (int d = 0; d < 3; d++)
            cand[nc][d] = 0.5 * (tv[d] + pred[3 * (int64_t)v + d]);
        nc++;
    }
    const double reach2 = REACH * REACH * edge2(w, v, 0);
    const double sreach2 = SURFACE_REACH * SURFACE_REACH * edge2(w, v, 1);
    Saved home, keep;
    save_vertex(w, v, &home);
    keep = home;
    Score best = local_flips(w, &v, 1);
    bool moved = false;
    for (int i = 0; i < nc && best.flips > 0; i++) {
        WssSurfaceHit h;
        const int have = wss_surface_closest(w->s, cand[i], INFINITY, NULL, &h) == 1;
        for (int proj = 0; proj < 2; proj++) {
            const double *q = proj ? h.p : cand[i];
            if ((proj && !have) || (i < nnear && dist2(q, home.t) > (proj ? sreach2 : reach2)))
                continue;
            put(w, v, q, have ? h.face : home.f);
            const Score sc = local_flips(w, &v, 1);
            if (better(sc, best))
                best = sc, save_vertex(w, v, &keep), moved = true;
        }
    }
    restore_vertex(w, v, &keep);
    return moved;
}

/* Repairs the region around flipped triangle t: relaxation sweeps, then
 * pulls towards the prediction; keeps the best state. 1 when it moved. */
static int repair_region(Work *w, const int32_t *t, int rings, int32_t fixed_below, const double *pred)
{
    int32_t vs[MAX_REGION];
    uint8_t movable[MAX_REGION];
    double reach2[MAX_REGION], sreach2[MAX_REGION];
    Saved save[MAX_REGION], keep[MAX_REGION];
    const int n = region(w, t, rings, vs);
    int nmov = 0;
    for (int i = 0; i < n; i++) {
        movable[i] = vs[i] >= fixed_below && !on_border(w, vs[i]);
        nmov += movable[i];
        save_vertex(w, vs[i], &save[i]);
        reach2[i] = REACH * REACH * edge2(w, vs[i], 0);
        sreach2[i] = SURFACE_REACH * SURFACE_REACH * edge2(w, vs[i], 1);
    }
    if (!nmov)
        return 0;
    Score best = local_flips(w, vs, n);
    bool improved = false;
    for (int sweep = 1; sweep <= SWEEPS + 3 && best.flips > 0; sweep++) {
        if (sweep <= SWEEPS) {
            relax(w, vs, movable, save, sreach2, n);
        } else {
            /* Regions the relaxation cannot unfold (thin parts, pleats over
             * a part the base lacks) fall back towards the prediction, which
             * comes from a checked level: the details shrink there instead of
             * folding the surface. */
            static const double blend[3] = {0.5, 0.25, 0.0};
            if (!pred)
                break;
            const double b = blend[sweep - SWEEPS - 1];
            for (int i = 0; i < n; i++) {
                const int32_t v = vs[i];
                if (!movable[i])
                    continue;
                double q[3];
                for (int d = 0; d < 3; d++)
                    q[d] = pred[3 * (int64_t)v + d] + b * (save[i].t[d] - pred[3 * (int64_t)v + d]);
                WssSurfaceHit h;
                if (dist2(q, save[i].t) > reach2[i])
                    restore_vertex(w, v, &save[i]);
                else
                    put(w, v, q, wss_surface_closest(w->s, q, INFINITY, NULL, &h) == 1 ? h.face : save[i].f);
            }
        }
        const Score now = local_flips(w, vs, n);
        if (better(now, best)) {
            best = now, improved = true;
            for (int i = 0; i < n; i++)
                save_vertex(w, vs[i], &keep[i]);
        }
    }
    for (int i = 0; i < n; i++)
        restore_vertex(w, vs[i], improved ? &keep[i] : &save[i]);
    return improved;
}

/* ------------------------------------------------------------ untangling
 *
 * What the relaxation and the vertex moves leave are pleats over thin
 * parts: no move within two mean ring edges lowers the region's count. The
 * wider step grows the flipped region ring by ring to a disk whose border
 * touches no flipped triangle outside it, lays the interior out as the
 * disk's harmonic membrane over its fixed border (Tutte's barycentric
 * embedding, Proc. London Math. Soc. 1963, with uniform weights, solved by
 * Gauss-Seidel; Floater, CAGD 14(3), 1997, section 3, for the parametrisation
 * of a disk with a fixed border) and re-samples each interior vertex onto
 * the original's faces that face the membrane's normal there (the remesh's
 * own orientation, which tells the sides of a thin part apart where the
 * border wraps round it): its closest point, or where the line along that
 * normal meets them, from the membrane or from halfway to it; the disk is
 * tried as first found and two rings wider (room for a pleat's extra
 * area). A layout is kept only when the disk's flip count falls and its
 * mean squared distance to the original (both ways, sampled) does not
 * grow. Measured (bench_encoder, default base, flipped at L4 / L5): bones
 * 10 / 20 before, 6 / 16 with it; cow, elephant and homer unchanged. Steps
 * of a quarter too and disks four rings wider gave bones 5 / 16 (80.27 dB
 * at L5) for a third more encoding time there. */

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

/* The disk's mean squared distance to the original both ways: its
 * triangles' centroids and corners to the surface, the sampled original
 * points to its triangles (decoder positions). */
static double disk_error(const Work *w, const Disk *d)
{
    double a = 0.0, b = 0.0;
    for (int i = 0; i < d->nt; i++) {
        const int32_t *t = w->tri + 3 * (int64_t)d->tris[i];
        double g[3];
        for (int k = 0; k < 3; k++)
            g[k] = (w->p[3 * (int64_t)t[0] + k] + w->p[3 * (int64_t)t[1] + k] + w->p[3 * (int64_t)t[2] + k]) / 3.0;
        WssSurfaceHit h;
        if (wss_surface_closest(w->s, g, INFINITY, NULL, &h) == 1)
            a += h.dist * h.dist;
    }
    for (int i = 0; i < d->ni; i++) {
        WssSurfaceHit h;
        if (wss_surface_closest(w->s, w->p + 3 * (int64_t)d->vs[i], INFINITY, NULL, &h) == 1)
            a += h.dist * h.dist;
    }
    for (int s = 0; s < d->ns; s++) {
        double best = INFINITY;
        for (int i = 0; i < d->nt; i++) {
            const int32_t *t = w->tri + 3 * (int64_t)d->tris[i];
            double r[3];
            best = fmin(best, wss_triangle_closest(d->samples + 3 * s, w->p + 3 * (int64_t)t[0],
                                                   w->p + 3 * (int64_t)t[1],
                                                   w->p + 3 * (int64_t)t[2], r));
        }
        b += best;
    }
    return a / (d->nt + d->ni) + (d->ns ? b / d->ns : 0.0);
}

/* Flipped triangles around the disk's vertices, each once (local_flips for
 * a region larger than its buffer). */
static Score disk_flips(Work *w, Disk *d)
{
    Score sc = {0, 0.0};
    d->tcur++;
    for (int i = 0; i < d->nv; i++)
        for (int32_t q = w->off[d->vs[i]]; q < w->off[d->vs[i] + 1]; q++) {
            const int32_t t = w->vt[q];
            if (d->tstamp[t] == d->tcur)
                continue;
            d->tstamp[t] = d->tcur;
            const double f = facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)t);
            if (!(f > 0.0))
                sc.flips++, sc.deficit += f;
        }
    return sc;
}

static int cmp_i64(const void *x, const void *y)
{
    const int64_t a = *(const int64_t *)x, b = *(const int64_t *)y;
    return (a > b) - (a < b);
}

/* Forgets the disk's local ids. */
static void disk_clear(Disk *d)
{
    for (int i = 0; i < d->nv; i++)
        d->loc[d->vs[i]] = -1;
    d->nv = d->ni = d->nt = 0;
}

/* The disk around flipped triangle t: 1 when one was found (interior
 * vertices all movable, one border loop, Euler characteristic 1, and no
 * flipped triangle outside it touching its border). d->loc holds the local
 * ids until disk_clear, whatever the answer. */
static int disk_grow(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra)
{
    d->nv = d->ni = d->nt = 0;
    for (int k = 0; k < 3; k++)
        if (d->loc[t[k]] < 0)
            d->loc[t[k]] = d->nv, d->vs[d->nv++] = t[k];
    for (int r = 1; r <= DISK_RINGS; r++) {
        /* The current vertices become the interior; their neighbours the
         * border. */
        d->ni = d->nv;
        for (int i = 0; i < d->ni; i++) {
            const int32_t v = d->vs[i];
            if (v < fixed_below || on_border(w, v))
                return 0;
        }
        for (int i = 0; i < d->ni; i++)
            for (int32_t q = w->off[d->vs[i]]; q < w->off[d->vs[i] + 1]; q++) {
                const int32_t *tt = w->tri + 3 * (int64_t)w->vt[q];
                for (int k = 0; k < 3; k++)
                    if (d->loc[tt[k]] < 0) {
                        if (d->nv >= DISK_MAX)
                            return 0;
                        d->loc[tt[k]] = d->nv, d->vs[d->nv++] = tt[k];
                    }
            }
        /* A flipped triangle outside the disk touching its border: grow. */
        bool clean = true;
        for (int i = d->ni; i < d->nv && clean; i++)
            for (int32_t q = w->off[d->vs[i]]; q < w->off[d->vs[i] + 1] && clean; q++) {
                const int32_t tt = w->vt[q];
                const int32_t *c = w->tri + 3 * (int64_t)tt;
                bool inside = false;
                for (int k = 0; k < 3; k++)
                    inside |= d->loc[c[k]] >= 0 && d->loc[c[k]] < d->ni;
                if (!inside && (flag[tt] || flipped(w->s, w->fn, w->p, c)))
                    clean = false;
            }
        if (!clean || extra-- > 0)
            continue;
        /* The triangles touching the interior, and the disk's topology. */
        d->nt = 0;
        d->tcur++;
        for (int i = 0; i < d->ni; i++)
            for (int32_t q = w->off[d->vs[i]]; q < w->off[d->vs[i] + 1]; q++) {
                const int32_t tt = w->vt[q];
                if (d->tstamp[tt] == d->tcur)
                    continue;
                if (d->nt >= DISK_TRIS)
                    return 0;
                d->tstamp[tt] = d->tcur, d->tris[d->nt++] = tt;
            }
        /* Edges as sorted local pairs: E, and boundary edges (used once). */
        int64_t *e = d->edges;
        int ne = 0;
        for (int i = 0; i < d->nt; i++) {
            const int32_t *c = w->tri + 3 * (int64_t)d->tris[i];
            for (int k = 0; k < 3; k++) {
                const int64_t a = d->loc[c[k]], b = d->loc[c[(k + 1) % 3]];
                e[ne++] = a < b ? a * DISK_MAX + b : b * DISK_MAX + a;
            }
        }
        qsort(e, (size_t)ne, sizeof *e, cmp_i64);
        int nedge = 0, nbound = 0;
        int32_t *deg = d->noff; /* scratch: boundary degree per local vertex */
        memset(deg, 0, (size_t)d->nv * sizeof *deg);
        for (int i = 0; i < ne;) {
            int j = i;
            while (j < ne && e[j] == e[i])
                j++;
            nedge++;
            if (j - i == 1) {
                nbound++;
                deg[e[i] / DISK_MAX]++, deg[e[i] % DISK_MAX]++;
            } else if (j - i > 2) {
                return 0;
            }
            i = j;
        }
        if (d->nv - nedge + d->nt != 1 || nbound != d->nv - d->ni)
            return 0;
        for (int i = 0; i < d->nv; i++)
            if (deg[i] != (i < d->ni ? 0 : 2))
                return 0;
        return 1;
    }
    return 0;
}

/* Original points near the disk, on the faces facing n within the ball
 * (center, radius), found by a walk from the disk's faces. */
static void disk_samples(const Work *w, Disk *d, const double n[3], const double center[3], double radius)
{
    const WssMesh *m = wss_surface_mesh(w->s);
    if (d->fcur > INT32_MAX - 2) {
        memset(d->fstamp, 0, (size_t)m->nf * sizeof *d->fstamp);
        d->fcur = 0;
    }
    const int32_t cur = ++d->fcur;
    int nq = 0;
    for (int i = 0; i < d->nv && nq < DISK_SAMPLES; i++) {
        const int32_t f = w->pf[d->vs[i]];
        if (f >= 0 && d->fstamp[f] != cur)
            d->fstamp[f] = cur, d->fq[nq++] = f;
    }
    d->ns = 0;
    for (int i = 0; i < nq && d->ns < DISK_SAMPLES; i++) {
        const int32_t *t = m->tri + 3 * (int64_t)d->fq[i];
        double g[3];
        for (int k = 0; k < 3; k++)
            g[k] = (m->pos[3 * (int64_t)t[0] + k] + m->pos[3 * (int64_t)t[1] + k] + m->pos[3 * (int64_t)t[2] + k]) / 3.0;
        if (dot3(w->fn + 3 * (int64_t)d->fq[i], n) > 0.0 && dist2(g, center) <= radius * radius)
            memcpy(d->samples + 3 * d->ns++, g, sizeof g);
        for (int k = 0; k < 3; k++) {
            int32_t cnt;
            const int32_t *around = wss_surface_vertex_faces(w->s, t[k], &cnt);
            for (int32_t q = 0; q < cnt && nq < DISK_SAMPLES; q++) {
                const int32_t g2 = around[q];
                double x[3];
                if (d->fstamp[g2] == cur)
                    continue;
                d->fstamp[g2] = cur;
                if (wss_surface_face_closest(w->s, g2, center, x) <= radius * radius &&
                    dot3(w->fn + 3 * (int64_t)g2, n) > 0.0)
                    d->fq[nq++] = g2;
            }
        }
    }
}

/* The rings of the disk's interior vertices, in local ids (d->nbr,
 * d->noff). */
static void disk_rings(const Work *w, Disk *d)
{
    int nn = 0;
    for (int i = 0; i < d->ni; i++) {
        d->noff[i] = nn;
        const int32_t v = d->vs[i];
        for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
            const int32_t *tt = w->tri + 3 * (int64_t)w->vt[q];
            /* the vertex after v in the triangle: each ring neighbour once
             * in a closed fan */
            for (int k = 0; k < 3; k++)
                if (tt[k] == v)
                    d->nbr[nn++] = d->loc[tt[(k + 1) % 3]];
        }
    }
    d->noff[d->ni] = nn;
}

/* A disk's buffers for a level of nv vertices and ntri triangles over s;
 * false when out of memory (disk_free frees what was allocated). */
static bool disk_alloc(Disk *d, const WssSurface *s, int32_t nv, int64_t ntri)
{
    memset(d, 0, sizeof *d);
    d->vs = malloc(DISK_MAX * sizeof *d->vs);
    d->tris = malloc(DISK_TRIS * sizeof *d->tris);
    d->nbr = malloc(3 * DISK_TRIS * sizeof *d->nbr);
    d->noff = malloc((DISK_MAX + 1) * sizeof *d->noff);
    d->x = malloc(6 * DISK_MAX * sizeof *d->x);
    d->save = malloc(DISK_MAX * sizeof *d->save);
    d->keep = malloc(DISK_MAX * sizeof *d->keep);
    d->samples = malloc(3 * DISK_SAMPLES * sizeof *d->samples);
    d->loc = malloc((size_t)nv * sizeof *d->loc);
    d->fstamp = calloc((size_t)wss_surface_mesh(s)->nf, sizeof *d->fstamp);
    d->fq = malloc(DISK_SAMPLES * sizeof *d->fq);
    d->edges = malloc(3 * DISK_TRIS * sizeof *d->edges);
    d->tstamp = calloc((size_t)ntri, sizeof *d->tstamp);
    const bool ok = d->vs && d->tris && d->nbr && d->noff && d->x && d->save && d->keep && d->samples &&
                    d->loc && d->fstamp && d->fq && d->edges && d->tstamp;
    for (int32_t v = 0; ok && v < nv; v++)
        d->loc[v] = -1;
    return ok;
}

static void disk_free(Disk *d)
{
    free(d->vs), free(d->tris), free(d->nbr), free(d->noff), free(d->x), free(d->save), free(d->keep);
    free(d->samples), free(d->loc), free(d->fstamp), free(d->fq), free(d->edges), free(d->tstamp);
}

/* Untangles the disk around flipped triangle t, grown `extra` rings past
 * the first clean border; 1 when it moved. The disk stays in d
 * (disk_clear). */
static int untangle(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra)
{
    if (!disk_grow(w, d, t, fixed_below, flag, extra))
        return 0;
    /* The border's centroid, ball and mean normal on the original (which
     * only picks the original points the disk's distance is sampled at). */
    double n[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    const int nb = d->nv - d->ni;
    for (int i = d->ni; i < d->nv; i++)
        for (int k = 0; k < 3; k++)
            n[k] += w->fn[3 * (int64_t)w->pf[d->vs[i]] + k], c[k] += w->t[3 * (int64_t)d->vs[i] + k] / nb;
    double radius = 0.0;
    for (int i = d->ni; i < d->nv; i++)
        radius = fmax(radius, sqrt(dist2(c, w->t + 3 * (int64_t)d->vs[i])));
    disk_rings(w, d);
    for (int i = 0; i < d->nv; i++) {
        memcpy(d->x + 3 * i, w->t + 3 * (int64_t)d->vs[i], 3 * sizeof(double));
        save_vertex(w, d->vs[i], &d->save[i]);
    }
    /* The membrane: each interior vertex at its ring's centroid. */
    const double tol2 = 1e-18 * radius * radius;
    for (int sweep = 0; sweep < DISK_SWEEPS; sweep++) {
        double change = 0.0;
        for (int i = 0; i < d->ni; i++) {
            double sum[3] = {0, 0, 0};
            const int deg = d->noff[i + 1] - d->noff[i];
            for (int q = d->noff[i]; q < d->noff[i + 1]; q++)
                for (int k = 0; k < 3; k++)
                    sum[k] += d->x[3 * d->nbr[q] + k];
            for (int k = 0; k < 3; k++) {
                sum[k] /= deg;
                change = fmax(change, (sum[k] - d->x[3 * i + k]) * (sum[k] - d->x[3 * i + k]));
                d->x[3 * i + k] = sum[k];
            }
        }
        if (change <= tol2)
            break;
    }
    /* The membrane's normal at each interior vertex (area-weighted, the
     * remesh's own orientation): the side of a thin part a vertex belongs
     * to when the border wraps round it. */
    double *mn = d->x + 3 * (int64_t)DISK_MAX;
    for (int i = 0; i < d->ni; i++) {
        double *o = mn + 3 * i;
        o[0] = o[1] = o[2] = 0.0;
        const int32_t v = d->vs[i];
        for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
            const int32_t *tt = w->tri + 3 * (int64_t)w->vt[q];
            const double *a = d->x + 3 * d->loc[tt[0]], *b = d->x + 3 * d->loc[tt[1]], *cc = d->x + 3 * d->loc[tt[2]];
            double u[3], e[3];
            for (int k = 0; k < 3; k++)
                u[k] = b[k] - a[k], e[k] = cc[k] - a[k];
            o[0] += u[1] * e[2] - u[2] * e[1];
            o[1] += u[2] * e[0] - u[0] * e[2];
            o[2] += u[0] * e[1] - u[1] * e[0];
        }
    }
    disk_samples(w, d, n, c, 1.25 * radius);
    Score best = disk_flips(w, d);
    const double err0 = disk_error(w, d);
    bool improved = false;
    const double ball = 1.5 * radius;
    static const double step[2] = {1.0, 0.5};
    for (int mode = 0; mode < 4; mode++) {
        const double lam = step[mode / 2];
        for (int i = 0; i < d->ni; i++) {
            const double *o = mn + 3 * i;
            double q[3];
            for (int k = 0; k < 3; k++)
                q[k] = d->save[i].t[k] + lam * (d->x[3 * i + k] - d->save[i].t[k]);
            WssSurfaceFilter flt = {o, PROJECT_MIN_DOT * sqrt(dot3(o, o)), NULL, 0, c, ball};
            WssSurfaceHit h;
            int hit = 0;
            if (!(dot3(o, o) > 0.0)) {
                restore_vertex(w, d->vs[i], &d->save[i]);
                continue;
            }
            if (mode % 2 == 1)
                hit = wss_surface_line(w->s, q, o, radius / sqrt(dot3(o, o)), &flt, &h) == 1;
            if (!hit)
                hit = wss_surface_closest(w->s, q, ball, &flt, &h) == 1;
            if (hit)
                put(w, d->vs[i], h.p, h.face);
            else
                restore_vertex(w, d->vs[i], &d->save[i]);
        }
        const Score now = disk_flips(w, d);
        const double e1 = better(now, best) ? disk_error(w, d) : INFINITY;
        if (better(now, best) && e1 <= err0) {
            best = now, improved = true;
            for (int i = 0; i < d->ni; i++)
                save_vertex(w, d->vs[i], &d->keep[i]);
        }
    }
    for (int i = 0; i < d->ni; i++)
        restore_vertex(w, d->vs[i], improved ? &d->keep[i] : &d->save[i]);
    return improved;
}

int64_t wss_remesh_unflip(const WssSurface *s, const WssSemiRegular *sr, int level, int rings,
                          int32_t fixed_below, const double *pos, const double *pred, WssRemeshQuantise quant,
                          void *qctx, double *target, int32_t *face, uint8_t *moved, int64_t *flips, int *capped)
{
    if (!s || !sr || level < 1 || level > sr->levels || rings < 0 || !pos || !target || !face || !moved)
        return WSS_ERR_INVAL;
    const int32_t nv = sr->nv[level];
    const int64_t ntri = sr->nf[level];
    Work w = {s, wss_surface_normals(s), NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, quant, qctx};
    int32_t *tri = malloc(3 * (size_t)ntri * sizeof(int32_t));
    uint8_t *flag = malloc((size_t)ntri), *touch = NULL;
    int64_t rc = WSS_ERR_NOMEM;
    if (!tri || !flag)
        goto done;
    wss_sr_triangles(sr, level, tri);
    w.tri = tri;
    const int64_t nflip = wss_remesh_count_flips(s, tri, ntri, pos, flag);
    if (flips)
        *flips = nflip;
    if (capped)
        *capped = 0;
    rc = 0;
    if (nflip == 0)
        goto done;
    rc = WSS_ERR_NOMEM;
    if (!(touch = calloc((size_t)nv, 1)) || !work_init(&w, nv, ntri, target, pos, face))
        goto done;
    rc = 0;
    /* Iterations with growing regions; after each, only the triangles
     * around the vertices it moved are looked at again. */
    int64_t nleft = nflip;
    const int64_t budget = wss_surface_work(s) + CHECK_WORK * ntri;
    bool over = false;
#define OVER() (over || (over = wss_surface_work(s) > budget))
    for (int it = 0; it < ITERATIONS && nleft > 0 && !OVER(); it++) {
        for (int64_t t = 0; t < ntri && !OVER(); t++) {
            if (!flag[t] || !flipped(s, w.fn, w.p, tri + 3 * t))
                continue;
            int32_t vs[MAX_REGION];
            if (!repair_region(&w, tri + 3 * t, rings + it, fixed_below, pred))
                continue;
            const int n = region(&w, tri + 3 * t, rings + it, vs);
            for (int i = 0; i < n; i++)
                touch[vs[i]] = 1;
        }
        /* What the regions left, vertex by vertex. */
        for (int pass = 0; pass < GREEDY_PASSES; pass++)
            for (int64_t t = 0; t < ntri && !OVER(); t++) {
                if (!flag[t] || !flipped(s, w.fn, w.p, tri + 3 * t))
                    continue;
                for (int k = 0; k < 3; k++) {
                    const int32_t v = tri[3 * t + k];
                    if (v >= fixed_below && !on_border(&w, v) && greedy_vertex(&w, v, pred))
                        touch[v] = 1;
                }
            }
        nleft = 0;
        for (int32_t v = 0; v < nv; v++) {
            if (!touch[v])
                continue;
            touch[v] = 0;
            for (int32_t q = w.off[v]; q < w.off[v + 1]; q++)
                flag[w.vt[q]] = flipped(s, w.fn, w.p, tri + 3 * (int64_t)w.vt[q]);
        }
        for (int64_t t = 0; t < ntri; t++)
            nleft += flag[t];
    }
    /* The disks around what is left (untangle), each flipped triangle's
     * disk tried once per call. */
    if (nleft > 0 && !OVER()) {
        Disk d;
        const bool dok = disk_alloc(&d, s, nv, ntri);
        uint8_t *tried = calloc((size_t)ntri, 1);
        const bool ok = dok && tried;
        if (ok) {
            for (int64_t t = 0; t < ntri && !OVER(); t++) {
                if (!flag[t] || tried[t] || !flipped(s, w.fn, w.p, tri + 3 * t))
                    continue;
                for (int extra = 0; extra <= 2; extra += 2) {
                    const int got = untangle(&w, &d, tri + 3 * t, fixed_below, flag, extra);
                    for (int i = 0; i < d.nt; i++)
                        tried[d.tris[i]] = 1;
                    tried[t] = 1;
                    for (int i = 0; got && i < d.nv; i++)
                        touch[d.vs[i]] = 1;
                    disk_clear(&d);
                    if (got)
                        break;
                }
            }
        }
        disk_free(&d);
        free(tried);
        if (!ok) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
    }
#undef OVER
    if (capped)
        *capped = over;
    rc += work_commit(&w, fixed_below, nv, target, face, moved);
done:
    free(tri);
    free(flag);
    free(touch);
    work_free(&w);
    return rc;
}

/* ------------------------------------------------------ the last level
 *
 * What the check leaves at the finest level are triangles that straddle the
 * two sheets of a thin part (a bone's blade, a knife-edge rim): corners on
 * original faces whose normals are nearly opposite, within a fraction of
 * an original edge of each other, so that a plain closest point or a
 * relaxation step sends a vertex to the wrong sheet. At the finest level a
 * vertex's detail moves that vertex alone (no finer level is predicted from
 * it), so each corner of such a triangle may be re-placed on the sheet of
 * one of its ring neighbours: the closest point, on the faces facing that
 * neighbour's original normal, of the vertex itself, of points a quarter,
 * half and three quarters of the way to the neighbour, and of the ring's
 * centroid, and where that face has feature edges (a crease between two
 * sheets at an angle) the nearest point of each, within SURFACE_REACH mean
 * ring edges; the best by the flips around it is kept, as in
 * greedy_vertex. */
#define LAST_PASSES 6
#define LAST_SPLITS 4

static int sheet_vertex(Work *w, int32_t v)
{
    int32_t nb[2 * WSS_MAX_VALENCE + 8];
    int n = 0;
    double ring[3] = {0, 0, 0};
    for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
        const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
        for (int k = 0; k < 3; k++) {
            bool dup = t[k] == v;
            for (int i = 0; i < n && !dup; i++)
                dup = nb[i] == t[k];
            if (!dup && n < (int)(sizeof nb / sizeof nb[0]))
                nb[n++] = t[k];
        }
    }
    if (!n)
        return 0;
    for (int i = 0; i < n; i++)
        for (int d = 0; d < 3; d++)
            ring[d] += w->p[3 * (int64_t)nb[i] + d] / n;
    const double sreach2 = SURFACE_REACH * SURFACE_REACH * edge2(w, v, 1);
    Saved home, keep;
    save_vertex(w, v, &home);
    keep = home;
    Score best = local_flips(w, &v, 1);
    bool moved = false;
    /* Sheets: v's own and each neighbour's original normal. */
    for (int i = -1; i < n && best.flips > 0; i++) {
        const int32_t u = i < 0 ? v : nb[i];
        const double *nu = w->fn + 3 * (int64_t)(i < 0 ? home.f : w->pf[u]);
        if (!(dot3(nu, nu) > 0.0))
            continue;
        WssSurfaceFilter flt = {nu, PROJECT_MIN_DOT, NULL, 0, NULL, 0};
        for (int c = 0; c <= LAST_SPLITS && best.flips > 0; c++) {
            double q[3];
            if (c == LAST_SPLITS) {
                memcpy(q, ring, sizeof q);
            } else {
                if (i < 0 && c > 0)
                    continue;
                const double lam = (double)c / LAST_SPLITS;
                for (int d = 0; d < 3; d++)
                    q[d] = home.t[d] + lam * (w->p[3 * (int64_t)u + d] - home.t[d]);
            }
            WssSurfaceHit h;
            if (wss_surface_closest(w->s, q, sqrt(sreach2), &flt, &h) != 1 || dist2(h.p, home.t) > sreach2)
                continue;
            put(w, v, h.p, h.face);
            Score sc = local_flips(w, &v, 1);
            if (better(sc, best))
                best = sc, save_vertex(w, v, &keep), moved = true;
            /* On a crease (two sheets at an angle): the point of the
             * face's feature edges nearest q, so that the ring's triangles
             * fold along the crease instead of across it. */
            const unsigned fe = wss_surface_feature_edges(w->s, h.face);
            for (int k = 0; k < 3 && best.flips > 0; k++) {
                double e[3];
                if (!(fe & (1u << k)))
                    continue;
                wss_surface_edge_closest(w->s, h.face, k, q, e);
                if (dist2(e, home.t) > sreach2)
                    continue;
                put(w, v, e, h.face);
                sc = local_flips(w, &v, 1);
                if (better(sc, best))
                    best = sc, save_vertex(w, v, &keep), moved = true;
            }
        }
    }
    restore_vertex(w, v, &keep);
    return moved;
}

/* The flipped triangles around v and the least facing among its
 * triangles (facing). */
static Score ring_score(const Work *w, int32_t v, double *least)
{
    Score sc = {0, 0.0};
    *least = INFINITY;
    for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
        const double f = facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)w->vt[q]);
        *least = fmin(*least, f);
        if (!(f > 0.0))
            sc.flips++, sc.deficit += f;
    }
    return sc;
}

/* A vertex of a flipped triangle near a corner of the original, placed
 * anywhere on the corner's flat chart (remesh_chart.c) within its ring's
 * reach: the chart points of a (2 CHART_GRID + 1)^2 grid over the disk
 * around the vertex's own chart point reaching its farthest ring
 * neighbour. Where the original's sheets meet at a corner, the place that
 * unfolds the vertex's ring (the kernel of its ring's polygon on the
 * chart) can lie past a neighbour, on a third sheet, or beside the corner:
 * none of sheet_vertex's points, which follow one sheet's normal, reaches
 * it (bones: one level-5 vertex at the corner of faces 106, 108 and 116).
 * The chart is that of the corner of the vertex's face nearest it whose
 * fan holds the vertex and its ring. Kept: fewer flipped triangles around
 * the vertex, then the greatest least facing among them. */
#define CHART_GRID 8
static int chart_vertex(Work *w, int32_t v)
{
    double least0;
    const Score s0 = ring_score(w, v, &least0);
    if (s0.flips == 0)
        return 0;
    const WssMesh *m = wss_surface_mesh(w->s);
    const double *tv = w->t + 3 * (int64_t)v;
    int32_t cv[3];
    double cd[3];
    for (int k = 0; k < 3; k++) {
        cv[k] = m->tri[3 * (int64_t)w->pf[v] + k];
        cd[k] = dist2(m->pos + 3 * (int64_t)cv[k], tv);
        for (int i = k; i > 0 && cd[i] < cd[i - 1]; i--) {
            const double x = cd[i];
            const int32_t y = cv[i];
            cd[i] = cd[i - 1], cv[i] = cv[i - 1], cd[i - 1] = x, cv[i - 1] = y;
        }
    }
    const double tol = 1e-6 * wss_surface_diag(w->s);
    WssCornerChart ch;
    double uv[2], reach2 = 0.0;
    int k = 0;
    for (; k < 3; k++) {
        if (!wss_chart_init(w->s, cv[k], &ch) || !wss_chart_map(&ch, tv, tol, uv))
            continue;
        bool all = true;
        reach2 = 0.0;
        for (int32_t q = w->off[v]; q < w->off[v + 1] && all; q++) {
            const int32_t *t = w->tri + 3 * (int64_t)w->vt[q];
            for (int j = 0; j < 3 && all; j++) {
                double x[2];
                if (t[j] == v)
                    continue;
                all = wss_chart_map(&ch, w->t + 3 * (int64_t)t[j], tol, x) == 1;
                reach2 = fmax(reach2, (x[0] - uv[0]) * (x[0] - uv[0]) + (x[1] - uv[1]) * (x[1] - uv[1]));
            }
        }
        if (all)
            break;
    }
    if (k == 3 || !(reach2 > 0.0))
        return 0;
    const double reach = sqrt(reach2);
    Saved home, keep;
    save_vertex(w, v, &home);
    keep = home;
    Score best = s0;
    double best_least = least0;
    bool moved = false;
    for (int i = -CHART_GRID; i <= CHART_GRID; i++)
        for (int j = -CHART_GRID; j <= CHART_GRID; j++) {
            if (i * i + j * j > CHART_GRID * CHART_GRID || (i == 0 && j == 0))
                continue;
            const double q[2] = {uv[0] + reach * i / CHART_GRID, uv[1] + reach * j / CHART_GRID};
            double p[3], least;
            int32_t f;
            wss_chart_unmap(&ch, q, p, &f);
            put(w, v, p, f);
            const Score sc = ring_score(w, v, &least);
            if (sc.flips < best.flips || (sc.flips == best.flips && least > best_least))
                best = sc, best_least = least, save_vertex(w, v, &keep), moved = true;
        }
    /* Then a finer grid around the best point, one step across. */
    double c[2];
    if (moved && best.flips < s0.flips && wss_chart_map(&ch, keep.t, tol, c)) {
        for (int i = -CHART_GRID; i <= CHART_GRID; i++)
            for (int j = -CHART_GRID; j <= CHART_GRID; j++) {
                if (i * i + j * j > CHART_GRID * CHART_GRID || (i == 0 && j == 0))
                    continue;
                const double q[2] = {c[0] + reach * i / (CHART_GRID * CHART_GRID),
                                     c[1] + reach * j / (CHART_GRID * CHART_GRID)};
                double p[3], least;
                int32_t f;
                wss_chart_unmap(&ch, q, p, &f);
                put(w, v, p, f);
                const Score sc = ring_score(w, v, &least);
                if (sc.flips < best.flips || (sc.flips == best.flips && least > best_least))
                    best = sc, best_least = least, save_vertex(w, v, &keep);
            }
    }
    /* Only a move that lowers the flips is kept (see the last repair's
     * commit below). */
    moved = moved && best.flips < s0.flips;
    restore_vertex(w, v, moved ? &keep : &home);
    return moved;
}

/* What the sheet moves leave sits at a corner where three or more sheets
 * meet (bones: faces 106, 108 and 116 around one original vertex, at 77, 94
 * and 146 degrees): the level's triangles there fold over one another in
 * any one sheet's plane, and moving one vertex, or two, onto another sheet
 * only moves the fold. The disk around such a triangle (disk_grow, grown
 * `extra` rings past its first clean border) is laid out again in the flat
 * chart of the original around the corner (remesh_chart.c): its border's
 * chart points fixed, each interior vertex at its ring's centroid (Tutte's
 * barycentric embedding, by Gauss-Seidel; Floater 1997, section 3), then
 * mapped back onto the fan's faces. The corners of the original face
 * holding the triangle's centroid's closest point are tried nearest
 * first; a chart is used only when every vertex of the disk lies on its
 * fan. Kept as the membrane's untangle is: when the disk's flips fall and
 * its distance to the original does not grow. 1 when it moved. */
static int corner_untangle(Work *w, Disk *d, const int32_t *t, const uint8_t *flag, int extra)
{
    if (!disk_grow(w, d, t, 0, flag, extra))
        return 0;
    double g[3];
    for (int k = 0; k < 3; k++)
        g[k] = (w->p[3 * (int64_t)t[0] + k] + w->p[3 * (int64_t)t[1] + k] + w->p[3 * (int64_t)t[2] + k]) / 3.0;
    WssSurfaceHit h;
    if (wss_surface_closest(w->s, g, INFINITY, NULL, &h) != 1)
        return 0;
    const WssMesh *m = wss_surface_mesh(w->s);
    int32_t cv[3];
    double cd[3];
    for (int k = 0; k < 3; k++) {
        cv[k] = m->tri[3 * (int64_t)h.face + k];
        cd[k] = dist2(m->pos + 3 * (int64_t)cv[k], h.p);
        for (int i = k; i > 0 && cd[i] < cd[i - 1]; i--) {
            const double x = cd[i];
            const int32_t y = cv[i];
            cd[i] = cd[i - 1], cv[i] = cv[i - 1], cd[i - 1] = x, cv[i - 1] = y;
        }
    }
    /* A target is on the fan when within a millionth of the diagonal of it
     * (targets on a fan's edge or vertex belong to either face). */
    const double tol = 1e-6 * wss_surface_diag(w->s);
    WssCornerChart ch;
    int k = 0;
    for (; k < 3; k++) {
        if (!wss_chart_init(w->s, cv[k], &ch))
            continue;
        int i = 0;
        while (i < d->nv && wss_chart_map(&ch, w->t + 3 * (int64_t)d->vs[i], tol, d->x + 2 * i))
            i++;
        if (i == d->nv)
            break;
    }
    if (k == 3)
        return 0;
    disk_rings(w, d);
    for (int i = 0; i < d->nv; i++)
        save_vertex(w, d->vs[i], &d->save[i]);
    double r2 = 0.0;
    for (int i = d->ni; i < d->nv; i++)
        r2 = fmax(r2, d->x[2 * i] * d->x[2 * i] + d->x[2 * i + 1] * d->x[2 * i + 1]);
    const double tol2 = 1e-18 * r2;
    for (int sweep = 0; sweep < DISK_SWEEPS; sweep++) {
        double change = 0.0;
        for (int i = 0; i < d->ni; i++) {
            double sum[2] = {0, 0};
            const int deg = d->noff[i + 1] - d->noff[i];
            for (int q = d->noff[i]; q < d->noff[i + 1]; q++)
                sum[0] += d->x[2 * d->nbr[q]], sum[1] += d->x[2 * d->nbr[q] + 1];
            for (int c = 0; c < 2; c++) {
                sum[c] /= deg;
                change = fmax(change, (sum[c] - d->x[2 * i + c]) * (sum[c] - d->x[2 * i + c]));
                d->x[2 * i + c] = sum[c];
            }
        }
        if (change <= tol2)
            break;
    }
    /* The original points near the disk (for its distance): on the faces
     * facing the border's mean normal, within the border's ball. */
    double n[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    const int nb = d->nv - d->ni;
    for (int i = d->ni; i < d->nv; i++)
        for (int q = 0; q < 3; q++)
            n[q] += w->fn[3 * (int64_t)w->pf[d->vs[i]] + q], c[q] += w->t[3 * (int64_t)d->vs[i] + q] / nb;
    double radius = 0.0;
    for (int i = d->ni; i < d->nv; i++)
        radius = fmax(radius, sqrt(dist2(c, w->t + 3 * (int64_t)d->vs[i])));
    disk_samples(w, d, n, c, 1.25 * radius);
    const Score before = disk_flips(w, d);
    const double err0 = disk_error(w, d);
    for (int i = 0; i < d->ni; i++) {
        double p[3];
        int32_t f;
        wss_chart_unmap(&ch, d->x + 2 * i, p, &f);
        put(w, d->vs[i], p, f);
    }
    const Score now = disk_flips(w, d);
    if (better(now, before) && disk_error(w, d) <= err0)
        return 1;
    for (int i = 0; i < d->ni; i++)
        restore_vertex(w, d->vs[i], &d->save[i]);
    return 0;
}

/* The flagged triangles' flips counted again, their flags left on the ones
 * still flipped. */
static int64_t recount_flagged(const Work *w, const int32_t *tri, int64_t ntri, uint8_t *flag)
{
    int64_t n = 0;
    for (int64_t t = 0; t < ntri; t++)
        if (flag[t])
            n += flag[t] = flipped(w->s, w->fn, w->p, tri + 3 * t);
    return n;
}

/* One pass of single-vertex moves over the flagged triangles still flipped:
 * each corner off the border tried with move (the first that moves ends the
 * triangle's turn when first_only), the ring of a moved vertex flagged to be
 * looked at again. Whether any vertex moved. */
static bool move_flipped_corners(Work *w, const int32_t *tri, int64_t ntri, uint8_t *flag,
                                 int (*move)(Work *, int32_t), bool first_only)
{
    bool any = false;
    for (int64_t t = 0; t < ntri; t++) {
        if (!flag[t] || !flipped(w->s, w->fn, w->p, tri + 3 * t))
            continue;
        for (int k = 0; k < 3; k++) {
            const int32_t v = tri[3 * t + k];
            if (!on_border(w, v) && move(w, v)) {
                any = true;
                for (int32_t q = w->off[v]; q < w->off[v + 1]; q++)
                    flag[w->vt[q]] = 1;
                if (first_only)
                    break;
            }
        }
    }
    return any;
}

int64_t wss_remesh_unflip_last(const WssSurface *s, const WssSemiRegular *sr, int level, const double *pos,
                               WssRemeshQuantise quant, void *qctx, double *target, int32_t *face,
                               uint8_t *moved, int64_t *flips)
{
    if (!s || !sr || level < 1 || level > sr->levels || !pos || !target || !face || !moved)
        return WSS_ERR_INVAL;
    const int32_t nv = sr->nv[level];
    const int64_t ntri = sr->nf[level];
    Work w = {s, wss_surface_normals(s), NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, quant, qctx};
    int32_t *tri = malloc(3 * (size_t)ntri * sizeof(int32_t));
    uint8_t *flag = malloc((size_t)ntri);
    int64_t rc = WSS_ERR_NOMEM;
    if (!tri || !flag)
        goto done;
    wss_sr_triangles(sr, level, tri);
    w.tri = tri;
    int64_t nflip = wss_remesh_count_flips(s, tri, ntri, pos, flag);
    const int64_t nflip0 = nflip;
    rc = 0;
    if (nflip == 0)
        goto done;
    rc = WSS_ERR_NOMEM;
    if (!work_init(&w, nv, ntri, target, pos, face))
        goto done;
    rc = 0;
    for (int pass = 0; pass < LAST_PASSES && nflip > 0; pass++) {
        /* a moved vertex's ring is looked at again next pass */
        if (!move_flipped_corners(&w, tri, ntri, flag, sheet_vertex, false))
            break;
        nflip = recount_flagged(&w, tri, ntri, flag);
    }
    /* What the sheet moves leave, vertex by vertex on a corner's chart. */
    if (nflip > 0 && move_flipped_corners(&w, tri, ntri, flag, chart_vertex, true))
        nflip = recount_flagged(&w, tri, ntri, flag);
    /* What the sheet moves leave: the disks around it laid out in a
     * corner's chart (corner_untangle), each flipped triangle's disk tried
     * once, as first found and two rings wider. */
    if (nflip > 0) {
        Disk d;
        uint8_t *tried = calloc((size_t)ntri, 1);
        if (!disk_alloc(&d, s, nv, ntri) || !tried) {
            disk_free(&d);
            free(tried);
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        bool any = false;
        for (int64_t t = 0; t < ntri; t++) {
            if (!flag[t] || tried[t] || !flipped(s, w.fn, w.p, tri + 3 * t))
                continue;
            for (int extra = 0; extra <= 2; extra += 2) {
                const int got = corner_untangle(&w, &d, tri + 3 * t, flag, extra);
                for (int i = 0; i < d.nt; i++)
                    tried[d.tris[i]] = 1;
                tried[t] = 1;
                for (int i = 0; got && i < d.nv; i++)
                    for (int32_t q = w.off[d.vs[i]]; q < w.off[d.vs[i] + 1]; q++)
                        flag[w.vt[q]] = 1;
                any |= got;
                disk_clear(&d);
                if (got)
                    break;
            }
        }
        disk_free(&d);
        free(tried);
        if (any)
            nflip = recount_flagged(&w, tri, ntri, flag);
    }
    /* Kept only when the level's count falls: a move that only turns a
     * flipped triangle less far away also moves it, and the tip floor's
     * marks (encoder.c) would then miss the tip. */
    if (nflip < nflip0)
        rc += work_commit(&w, 0, nv, target, face, moved);
    if (nflip >= nflip0)
        nflip = nflip0;
done:
    if (flips)
        *flips = rc < 0 ? -1 : nflip;
    free(tri);
    free(flag);
    work_free(&w);
    return rc;
}

#else /* !WSS_HAVE_EMBREE */

int64_t wss_remesh_count_flips(const WssSurface *s, const int32_t *tri, int64_t ntri, const double *pos,
                               uint8_t *flag)
{
    (void)s, (void)tri, (void)ntri, (void)pos, (void)flag;
    return 0;
}

int64_t wss_remesh_unflip(const WssSurface *s, const WssSemiRegular *sr, int level, int rings,
                          int32_t fixed_below, const double *pos, const double *pred, WssRemeshQuantise quant,
                          void *qctx, double *target, int32_t *face, uint8_t *moved, int64_t *flips, int *capped)
{
    (void)s, (void)sr, (void)level, (void)rings, (void)fixed_below, (void)pos, (void)pred, (void)quant;
    (void)qctx, (void)target, (void)face, (void)moved;
    if (flips)
        *flips = 0;
    if (capped)
        *capped = 0;
    return WSS_ERR_UNSUPPORTED;
}

int64_t wss_remesh_unflip_last(const WssSurface *s, const WssSemiRegular *sr, int level, const double *pos,
                               WssRemeshQuantise quant, void *qctx, double *target, int32_t *face,
                               uint8_t *moved, int64_t *flips)
{
    (void)s, (void)sr, (void)level, (void)pos, (void)quant, (void)qctx, (void)target, (void)face, (void)moved;
    if (flips)
        *flips = 0;
    return WSS_ERR_UNSUPPORTED;
}

#endif
