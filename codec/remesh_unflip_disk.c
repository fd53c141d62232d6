/* Untangling the pleats the relaxation leaves over thin parts: a disk of
 * the level around a flipped triangle laid out again as a membrane on the
 * original (SPEC 9, item 2). Used by the first repair (remesh_unflip.c). */
#include "remesh_unflip.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE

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

/* The disk's mean squared distance to the original both ways: its
 * triangles' centroids and corners to the surface, the sampled original
 * points to its triangles (decoder positions). */
double wss_unflip_disk_error(const Work *w, const Disk *d)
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
Score wss_unflip_disk_flips(Work *w, Disk *d)
{
    Score sc = {0, 0.0};
    d->tcur++;
    for (int i = 0; i < d->nv; i++)
        for (int32_t q = w->off[d->vs[i]]; q < w->off[d->vs[i] + 1]; q++) {
            const int32_t t = w->vt[q];
            if (d->tstamp[t] == d->tcur)
                continue;
            d->tstamp[t] = d->tcur;
            const double f = wss_unflip_facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)t);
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
void wss_unflip_disk_clear(Disk *d)
{
    for (int i = 0; i < d->nv; i++)
        d->loc[d->vs[i]] = -1;
    d->nv = d->ni = d->nt = 0;
}

/* The disk around flipped triangle t: 1 when one was found (interior
 * vertices all movable, one border loop, Euler characteristic 1, and no
 * flipped triangle outside it touching its border). d->loc holds the local
 * ids until disk_clear, whatever the answer. */
int wss_unflip_disk_grow(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra)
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
            if (v < fixed_below || wss_unflip_on_border(w, v))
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
                if (!inside && (flag[tt] || wss_unflip_flipped(w->s, w->fn, w->p, c)))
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
void wss_unflip_disk_samples(const Work *w, Disk *d, const double n[3], const double center[3], double radius)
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
void wss_unflip_disk_rings(const Work *w, Disk *d)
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
bool wss_unflip_disk_alloc(Disk *d, const WssSurface *s, int32_t nv, int64_t ntri)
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

void wss_unflip_disk_free(Disk *d)
{
    free(d->vs), free(d->tris), free(d->nbr), free(d->noff), free(d->x), free(d->save), free(d->keep);
    free(d->samples), free(d->loc), free(d->fstamp), free(d->fq), free(d->edges), free(d->tstamp);
}

/* The disk's border: the sum of its vertices' original face normals (n),
 * their centroid (c) and the radius of the ball round c holding them
 * (returned); what the original points near the disk are sampled in
 * (wss_unflip_disk_samples). */
double wss_unflip_disk_ball(const Work *w, const Disk *d, double n[3], double c[3])
{
    for (int k = 0; k < 3; k++)
        n[k] = c[k] = 0.0;
    const int nb = d->nv - d->ni;
    for (int i = d->ni; i < d->nv; i++)
        for (int k = 0; k < 3; k++)
            n[k] += w->fn[3 * (int64_t)w->pf[d->vs[i]] + k], c[k] += w->t[3 * (int64_t)d->vs[i] + k] / nb;
    double radius = 0.0;
    for (int i = d->ni; i < d->nv; i++)
        radius = fmax(radius, sqrt(dist2(c, w->t + 3 * (int64_t)d->vs[i])));
    return radius;
}

/* The disk's interior laid out by Tutte's barycentric embedding with uniform
 * weights (Gauss-Seidel; Floater 1997, section 3): each interior vertex of
 * d->x (dim coordinates a vertex, 2 or 3) at its ring's centroid, the border
 * fixed, until no coordinate moves by more than sqrt(tol2) in a sweep or
 * after DISK_SWEEPS sweeps. */
void wss_unflip_disk_relax(Disk *d, int dim, double tol2)
{
    for (int sweep = 0; sweep < DISK_SWEEPS; sweep++) {
        double change = 0.0;
        for (int i = 0; i < d->ni; i++) {
            double sum[3] = {0, 0, 0};
            const int deg = d->noff[i + 1] - d->noff[i];
            for (int q = d->noff[i]; q < d->noff[i + 1]; q++)
                for (int k = 0; k < dim; k++)
                    sum[k] += d->x[dim * d->nbr[q] + k];
            for (int k = 0; k < dim; k++) {
                sum[k] /= deg;
                change = fmax(change, (sum[k] - d->x[dim * i + k]) * (sum[k] - d->x[dim * i + k]));
                d->x[dim * i + k] = sum[k];
            }
        }
        if (change <= tol2)
            break;
    }
}

/* Untangles the disk around flipped triangle t, grown `extra` rings past
 * the first clean border; 1 when it moved. The disk stays in d
 * (disk_clear). */
int wss_unflip_untangle(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra)
{
    if (!wss_unflip_disk_grow(w, d, t, fixed_below, flag, extra))
        return 0;
    /* The border's centroid, ball and mean normal on the original (which
     * only picks the original points the disk's distance is sampled at). */
    double n[3], c[3];
    const double radius = wss_unflip_disk_ball(w, d, n, c);
    wss_unflip_disk_rings(w, d);
    for (int i = 0; i < d->nv; i++) {
        memcpy(d->x + 3 * i, w->t + 3 * (int64_t)d->vs[i], 3 * sizeof(double));
        wss_unflip_save(w, d->vs[i], &d->save[i]);
    }
    /* The membrane: each interior vertex at its ring's centroid. */
    wss_unflip_disk_relax(d, 3, 1e-18 * radius * radius);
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
    wss_unflip_disk_samples(w, d, n, c, 1.25 * radius);
    Score best = wss_unflip_disk_flips(w, d);
    const double err0 = wss_unflip_disk_error(w, d);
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
                wss_unflip_restore(w, d->vs[i], &d->save[i]);
                continue;
            }
            if (mode % 2 == 1)
                hit = wss_surface_line(w->s, q, o, radius / sqrt(dot3(o, o)), &flt, &h) == 1;
            if (!hit)
                hit = wss_surface_closest(w->s, q, ball, &flt, &h) == 1;
            if (hit)
                wss_unflip_put(w, d->vs[i], h.p, h.face);
            else
                wss_unflip_restore(w, d->vs[i], &d->save[i]);
        }
        const Score now = wss_unflip_disk_flips(w, d);
        const double e1 = wss_unflip_better(now, best) ? wss_unflip_disk_error(w, d) : INFINITY;
        if (wss_unflip_better(now, best) && e1 <= err0) {
            best = now, improved = true;
            for (int i = 0; i < d->ni; i++)
                wss_unflip_save(w, d->vs[i], &d->keep[i]);
        }
    }
    for (int i = 0; i < d->ni; i++)
        wss_unflip_restore(w, d->vs[i], improved ? &d->keep[i] : &d->save[i]);
    return improved;
}

/* Each flipped triangle still flagged tries the disk around it once with
 * untangle, as first found and then two rings wider (extra 0 and 2); the
 * triangles of a disk tried are not tried again. With reflag, the triangles
 * round the vertices of a disk that moved are flagged (looked at again).
 * Stops once wss_surface_work passes budget (*over set; false on entry).
 * Returns 1 when a disk moved, 0 when none did, or WSS_ERR_NOMEM. */
int wss_unflip_disks(Work *w, int32_t nv, int64_t ntri, int32_t fixed_below, uint8_t *flag,
                     UntangleFn untangle, bool reflag, int64_t budget, bool *over)
{
    Disk d;
    const bool dok = wss_unflip_disk_alloc(&d, w->s, nv, ntri);
    uint8_t *tried = calloc((size_t)ntri, 1);
    int any = 0;
    if (dok && tried) {
        for (int64_t t = 0; t < ntri && !(*over || (*over = wss_surface_work(w->s) > budget)); t++) {
            if (!flag[t] || tried[t] || !wss_unflip_flipped(w->s, w->fn, w->p, w->tri + 3 * t))
                continue;
            for (int extra = 0; extra <= 2; extra += 2) {
                const int got = untangle(w, &d, w->tri + 3 * t, fixed_below, flag, extra);
                for (int i = 0; i < d.nt; i++)
                    tried[d.tris[i]] = 1;
                tried[t] = 1;
                for (int i = 0; got && reflag && i < d.nv; i++)
                    for (int32_t q = w->off[d.vs[i]]; q < w->off[d.vs[i] + 1]; q++)
                        flag[w->vt[q]] = 1;
                any |= got;
                wss_unflip_disk_clear(&d);
                if (got)
                    break;
            }
        }
    }
    wss_unflip_disk_free(&d);
    free(tried);
    return dok && tried ? any : WSS_ERR_NOMEM;
}

#endif
