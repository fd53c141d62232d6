/* The finest level's last repair of flipped triangles (SPEC 9, item 2):
 * corners re-placed on a neighbour's sheet, on a corner's flat chart, and the
 * disk around a corner laid out on that chart. */
#include "remesh_unflip.h"
#include "remesh_chart.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE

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
    int32_t nb[UNFLIP_RING_MAX];
    const int n = wss_unflip_ring(w, v, nb);
    double ring[3] = {0, 0, 0};
    if (!n)
        return 0;
    for (int i = 0; i < n; i++)
        for (int d = 0; d < 3; d++)
            ring[d] += w->p[3 * (int64_t)nb[i] + d] / n;
    const double sreach2 = SURFACE_REACH * SURFACE_REACH * wss_unflip_edge2(w, v, 1);
    Saved home, keep;
    wss_unflip_save(w, v, &home);
    keep = home;
    Score best = wss_unflip_local_flips(w, &v, 1);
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
            wss_unflip_put(w, v, h.p, h.face);
            Score sc = wss_unflip_local_flips(w, &v, 1);
            if (wss_unflip_better(sc, best))
                best = sc, wss_unflip_save(w, v, &keep), moved = true;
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
                wss_unflip_put(w, v, e, h.face);
                sc = wss_unflip_local_flips(w, &v, 1);
                if (wss_unflip_better(sc, best))
                    best = sc, wss_unflip_save(w, v, &keep), moved = true;
            }
        }
    }
    wss_unflip_restore(w, v, &keep);
    return moved;
}

/* The flipped triangles around v and the least facing among its
 * triangles (facing). */
static Score ring_score(const Work *w, int32_t v, double *least)
{
    Score sc = {0, 0.0};
    *least = INFINITY;
    for (int32_t q = w->off[v]; q < w->off[v + 1]; q++) {
        const double f = wss_unflip_facing(w->s, w->fn, w->p, w->tri + 3 * (int64_t)w->vt[q]);
        *least = fmin(*least, f);
        if (!(f > 0.0))
            sc.flips++, sc.deficit += f;
    }
    return sc;
}

/* The corners of original face f, nearest p first (ties in the face's
 * order). */
static void nearest_corners(const Work *w, int32_t f, const double p[3], int32_t cv[3])
{
    const WssMesh *m = wss_surface_mesh(w->s);
    double cd[3];
    for (int k = 0; k < 3; k++) {
        cv[k] = m->tri[3 * (int64_t)f + k];
        cd[k] = dist2(m->pos + 3 * (int64_t)cv[k], p);
        for (int i = k; i > 0 && cd[i] < cd[i - 1]; i--) {
            const double x = cd[i];
            const int32_t y = cv[i];
            cd[i] = cd[i - 1], cv[i] = cv[i - 1], cd[i - 1] = x, cv[i - 1] = y;
        }
    }
}

/* chart_vertex's grid (below): (2 CHART_GRID + 1)^2 points. */
#define CHART_GRID 8

/* v tried at the chart points of the grid of step reach / div round c
 * (within CHART_GRID steps, c itself left out); a point better than the best
 * so far (fewer flips round v, then a greater least facing) becomes the best,
 * its state saved in keep. Whether any did; v is left at the last point. */
static bool chart_grid(Work *w, int32_t v, const WssCornerChart *ch, const double c[2], double reach, int div,
                       Score *best, double *best_least, Saved *keep)
{
    bool better = false;
    for (int i = -CHART_GRID; i <= CHART_GRID; i++)
        for (int j = -CHART_GRID; j <= CHART_GRID; j++) {
            if (i * i + j * j > CHART_GRID * CHART_GRID || (i == 0 && j == 0))
                continue;
            const double q[2] = {c[0] + reach * i / div, c[1] + reach * j / div};
            double p[3], least;
            int32_t f;
            wss_chart_unmap(ch, q, p, &f);
            wss_unflip_put(w, v, p, f);
            const Score sc = ring_score(w, v, &least);
            if (sc.flips < best->flips || (sc.flips == best->flips && least > *best_least))
                *best = sc, *best_least = least, wss_unflip_save(w, v, keep), better = true;
        }
    return better;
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
static int chart_vertex(Work *w, int32_t v)
{
    double least0;
    const Score s0 = ring_score(w, v, &least0);
    if (s0.flips == 0)
        return 0;
    const double *tv = w->t + 3 * (int64_t)v;
    int32_t cv[3];
    nearest_corners(w, w->pf[v], tv, cv);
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
    wss_unflip_save(w, v, &home);
    keep = home;
    Score best = s0;
    double best_least = least0;
    bool moved = chart_grid(w, v, &ch, uv, reach, CHART_GRID, &best, &best_least, &keep);
    /* Then a finer grid around the best point, one step across. */
    double c[2];
    if (moved && best.flips < s0.flips && wss_chart_map(&ch, keep.t, tol, c))
        chart_grid(w, v, &ch, c, reach, CHART_GRID * CHART_GRID, &best, &best_least, &keep);
    /* Only a move that lowers the flips is kept (see the last repair's
     * commit below). */
    moved = moved && best.flips < s0.flips;
    wss_unflip_restore(w, v, moved ? &keep : &home);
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
static int corner_untangle(Work *w, Disk *d, const int32_t *t, int32_t fixed_below, const uint8_t *flag, int extra)
{
    if (!wss_unflip_disk_grow(w, d, t, fixed_below, flag, extra))
        return 0;
    double g[3];
    for (int k = 0; k < 3; k++)
        g[k] = (w->p[3 * (int64_t)t[0] + k] + w->p[3 * (int64_t)t[1] + k] + w->p[3 * (int64_t)t[2] + k]) / 3.0;
    WssSurfaceHit h;
    if (wss_surface_closest(w->s, g, INFINITY, NULL, &h) != 1)
        return 0;
    int32_t cv[3];
    nearest_corners(w, h.face, h.p, cv);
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
    wss_unflip_disk_rings(w, d);
    for (int i = 0; i < d->nv; i++)
        wss_unflip_save(w, d->vs[i], &d->save[i]);
    double r2 = 0.0;
    for (int i = d->ni; i < d->nv; i++)
        r2 = fmax(r2, d->x[2 * i] * d->x[2 * i] + d->x[2 * i + 1] * d->x[2 * i + 1]);
    wss_unflip_disk_relax(d, 2, 1e-18 * r2);
    /* The original points near the disk (for its distance): on the faces
     * facing the border's mean normal, within the border's ball. */
    double n[3], c[3];
    const double radius = wss_unflip_disk_ball(w, d, n, c);
    wss_unflip_disk_samples(w, d, n, c, 1.25 * radius);
    const Score before = wss_unflip_disk_flips(w, d);
    const double err0 = wss_unflip_disk_error(w, d);
    for (int i = 0; i < d->ni; i++) {
        double p[3];
        int32_t f;
        wss_chart_unmap(&ch, d->x + 2 * i, p, &f);
        wss_unflip_put(w, d->vs[i], p, f);
    }
    const Score now = wss_unflip_disk_flips(w, d);
    if (wss_unflip_better(now, before) && wss_unflip_disk_error(w, d) <= err0)
        return 1;
    for (int i = 0; i < d->ni; i++)
        wss_unflip_restore(w, d->vs[i], &d->save[i]);
    return 0;
}

/* The flagged triangles' flips counted again, their flags left on the ones
 * still flipped. */
static int64_t recount_flagged(const Work *w, const int32_t *tri, int64_t ntri, uint8_t *flag)
{
    int64_t n = 0;
    for (int64_t t = 0; t < ntri; t++)
        if (flag[t])
            n += flag[t] = wss_unflip_flipped(w->s, w->fn, w->p, tri + 3 * t);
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
        if (!flag[t] || !wss_unflip_flipped(w->s, w->fn, w->p, tri + 3 * t))
            continue;
        for (int k = 0; k < 3; k++) {
            const int32_t v = tri[3 * t + k];
            if (!wss_unflip_on_border(w, v) && move(w, v)) {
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
    if (!wss_unflip_work_init(&w, nv, ntri, target, pos, face))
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
        bool over = false;
        const int any = wss_unflip_disks(&w, nv, ntri, 0, flag, corner_untangle, true, INT64_MAX, &over);
        if (any < 0) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        if (any)
            nflip = recount_flagged(&w, tri, ntri, flag);
    }
    /* Kept only when the level's count falls: a move that only turns a
     * flipped triangle less far away also moves it, and the tip floor's
     * marks (encoder.c) would then miss the tip. */
    if (nflip < nflip0)
        rc += wss_unflip_work_commit(&w, 0, nv, target, face, moved);
    if (nflip >= nflip0)
        nflip = nflip0;
done:
    if (flips)
        *flips = rc < 0 ? -1 : nflip;
    free(tri);
    free(flag);
    wss_unflip_work_free(&w);
    return rc;
}

#endif /* WSS_HAVE_EMBREE; without it remesh_unflip.c answers for the last repair */
