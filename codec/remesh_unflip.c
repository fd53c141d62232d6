/* The check of a reconstructed level against the original: a triangle is
 * flipped when it faces away from the original face holding its centroid's
 * closest point (the measure of the decoded output). Flipped regions are
 * repaired by umbrella-operator relaxation (Taubin, SIGGRAPH 1995, section 4)
 * of their vertices with re-projection onto the original, as in the
 * tangential smoothing step of isotropic remeshing (Botsch and Kobbelt, SGP
 * 2004, section 3). */
#include "remesh_unflip.h"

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

/* The cosine between the triangle's normal and the original's normal at its
 * centroid's closest point; -2 for zero area (no orientation). Flipped when
 * not positive. */
double wss_unflip_facing(const WssSurface *s, const double *fn, const double *pos, const int32_t *t)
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

bool wss_unflip_flipped(const WssSurface *s, const double *fn, const double *pos, const int32_t *t)
{
    return !(wss_unflip_facing(s, fn, pos, t) > 0.0);
}

int64_t wss_remesh_count_flips(const WssSurface *s, const int32_t *tri, int64_t ntri, const double *pos,
                               uint8_t *flag)
{
    const double *fn = wss_surface_normals(s);
    int64_t count = 0;
    for (int64_t i = 0; i < ntri; i++) {
        const bool f = wss_unflip_flipped(s, fn, pos, tri + 3 * i);
        count += f;
        if (flag)
            flag[i] = f;
    }
    return count;
}

/* The working copies of a level (targets, decoded positions, faces) and the
 * triangles around each vertex, from w->tri; false when out of memory (the
 * caller frees what was allocated). */
bool wss_unflip_work_init(Work *w, int32_t nv, int64_t ntri, const double *target, const double *pos,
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

void wss_unflip_work_free(Work *w)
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
int64_t wss_unflip_work_commit(const Work *w, int32_t from, int32_t nv, double *target, int32_t *face, uint8_t *moved)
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
void wss_unflip_put(Work *w, int32_t v, const double q[3], int32_t f)
{
    memcpy(w->t + 3 * (int64_t)v, q, 3 * sizeof(double));
    if (w->quant)
        w->quant(w->qctx, v, q, w->p + 3 * (int64_t)v);
    else
        memcpy(w->p + 3 * (int64_t)v, q, 3 * sizeof(double));
    w->pf[v] = f;
}

void wss_unflip_save(const Work *w, int32_t v, Saved *sv)
{
    memcpy(sv->t, w->t + 3 * (int64_t)v, sizeof sv->t);
    memcpy(sv->p, w->p + 3 * (int64_t)v, sizeof sv->p);
    sv->f = w->pf[v];
}

void wss_unflip_restore(Work *w, int32_t v, const Saved *sv)
{
    memcpy(w->t + 3 * (int64_t)v, sv->t, sizeof sv->t);
    memcpy(w->p + 3 * (int64_t)v, sv->p, sizeof sv->p);
    w->pf[v] = sv->f;
}

/* The neighbours of v in the level's triangles, each once, in the order its
 * triangles first give them (at most UNFLIP_RING_MAX); returns how many. */
int wss_unflip_ring(const Work *w, int32_t v, int32_t nb[UNFLIP_RING_MAX])
{
    int n = 0;
    for (int32_t i = w->off[v]; i < w->off[v + 1]; i++) {
        const int32_t *t = w->tri + 3 * (int64_t)w->vt[i];
        for (int k = 0; k < 3; k++) {
            bool dup = t[k] == v;
            for (int q = 0; q < n && !dup; q++)
                dup = nb[q] == t[k];
            if (!dup && n < UNFLIP_RING_MAX)
                nb[n++] = t[k];
        }
    }
    return n;
}

/* A vertex is on the mesh boundary when it has more neighbours than
 * triangles (a closed fan has as many of each). */
bool wss_unflip_on_border(const Work *w, int32_t v)
{
    int32_t nb[UNFLIP_RING_MAX];
    return wss_unflip_ring(w, v, nb) != w->off[v + 1] - w->off[v];
}

/* The squared shortest (mean: 0) or mean (mean: 1) length of v's ring
 * edges, in the decoder's positions. */
double wss_unflip_edge2(const Work *w, int32_t v, int mean)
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

bool wss_unflip_better(Score a, Score b)
{
    return a.flips < b.flips || (a.flips == b.flips && a.deficit > b.deficit + 1e-6);
}

Score wss_unflip_local_flips(Work *w, const int32_t *vs, int n)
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
            const double f = wss_unflip_facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)t);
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
            wss_unflip_put(w, vs[i], np[i], nf[i]);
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
    const double reach2 = REACH * REACH * wss_unflip_edge2(w, v, 0);
    const double sreach2 = SURFACE_REACH * SURFACE_REACH * wss_unflip_edge2(w, v, 1);
    Saved home, keep;
    wss_unflip_save(w, v, &home);
    keep = home;
    Score best = wss_unflip_local_flips(w, &v, 1);
    bool moved = false;
    for (int i = 0; i < nc && best.flips > 0; i++) {
        WssSurfaceHit h;
        const int have = wss_surface_closest(w->s, cand[i], INFINITY, NULL, &h) == 1;
        for (int proj = 0; proj < 2; proj++) {
            const double *q = proj ? h.p : cand[i];
            if ((proj && !have) || (i < nnear && dist2(q, home.t) > (proj ? sreach2 : reach2)))
                continue;
            wss_unflip_put(w, v, q, have ? h.face : home.f);
            const Score sc = wss_unflip_local_flips(w, &v, 1);
            if (wss_unflip_better(sc, best))
                best = sc, wss_unflip_save(w, v, &keep), moved = true;
        }
    }
    wss_unflip_restore(w, v, &keep);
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
        movable[i] = vs[i] >= fixed_below && !wss_unflip_on_border(w, vs[i]);
        nmov += movable[i];
        wss_unflip_save(w, vs[i], &save[i]);
        reach2[i] = REACH * REACH * wss_unflip_edge2(w, vs[i], 0);
        sreach2[i] = SURFACE_REACH * SURFACE_REACH * wss_unflip_edge2(w, vs[i], 1);
    }
    if (!nmov)
        return 0;
    Score best = wss_unflip_local_flips(w, vs, n);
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
                    wss_unflip_restore(w, v, &save[i]);
                else
                    wss_unflip_put(w, v, q, wss_surface_closest(w->s, q, INFINITY, NULL, &h) == 1 ? h.face : save[i].f);
            }
        }
        const Score now = wss_unflip_local_flips(w, vs, n);
        if (wss_unflip_better(now, best)) {
            best = now, improved = true;
            for (int i = 0; i < n; i++)
                wss_unflip_save(w, vs[i], &keep[i]);
        }
    }
    for (int i = 0; i < n; i++)
        wss_unflip_restore(w, vs[i], improved ? &keep[i] : &save[i]);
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
    if (!(touch = calloc((size_t)nv, 1)) || !wss_unflip_work_init(&w, nv, ntri, target, pos, face))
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
            if (!flag[t] || !wss_unflip_flipped(s, w.fn, w.p, tri + 3 * t))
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
                if (!flag[t] || !wss_unflip_flipped(s, w.fn, w.p, tri + 3 * t))
                    continue;
                for (int k = 0; k < 3; k++) {
                    const int32_t v = tri[3 * t + k];
                    if (v >= fixed_below && !wss_unflip_on_border(&w, v) && greedy_vertex(&w, v, pred))
                        touch[v] = 1;
                }
            }
        nleft = 0;
        for (int32_t v = 0; v < nv; v++) {
            if (!touch[v])
                continue;
            touch[v] = 0;
            for (int32_t q = w.off[v]; q < w.off[v + 1]; q++)
                flag[w.vt[q]] = wss_unflip_flipped(s, w.fn, w.p, tri + 3 * (int64_t)w.vt[q]);
        }
        for (int64_t t = 0; t < ntri; t++)
            nleft += flag[t];
    }
    /* The disks around what is left (untangle), each flipped triangle's
     * disk tried once per call. */
    if (nleft > 0 && !OVER() &&
        wss_unflip_disks(&w, nv, ntri, fixed_below, flag, wss_unflip_untangle, false, budget, &over) < 0) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
#undef OVER
    if (capped)
        *capped = over;
    rc += wss_unflip_work_commit(&w, fixed_below, nv, target, face, moved);
done:
    free(tri);
    free(flag);
    free(touch);
    wss_unflip_work_free(&w);
    return rc;
}

#else /* !WSS_HAVE_EMBREE */

/* Without Embree there is no original surface to check a level against:
 * no triangle counts as flipped, and the check and both repairs (the last
 * one's too, remesh_unflip_last.c) are unsupported. */
static int64_t unsupported(int64_t *flips, int *capped)
{
    if (flips)
        *flips = 0;
    if (capped)
        *capped = 0;
    return WSS_ERR_UNSUPPORTED;
}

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
    return unsupported(flips, capped);
}

int64_t wss_remesh_unflip_last(const WssSurface *s, const WssSemiRegular *sr, int level, const double *pos,
                               WssRemeshQuantise quant, void *qctx, double *target, int32_t *face,
                               uint8_t *moved, int64_t *flips)
{
    (void)s, (void)sr, (void)level, (void)pos, (void)quant, (void)qctx, (void)target, (void)face, (void)moved;
    return unsupported(flips, NULL);
}
#endif
