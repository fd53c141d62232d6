/* Semi-regular remeshing for the encoder, after normal meshes (Guskov, Vidimce,
 * Sweldens, Schroeder, SIGGRAPH 2000, section 4: a new vertex is where the line
 * along the predicted normal pierces the surface) and displaced subdivision
 * surfaces (Lee, Moreton, Hoppe, SIGGRAPH 2000, section 4.2: shooting along
 * the domain normal). Their parameter-domain checks are replaced by a local
 * search region: a sample must lie on the sheet of the original surface that
 * is connected to its parents' targets within one parent-edge length. New
 * vertices between two targets on the original's sharp edges are snapped
 * onto those edges, as feature vertices are kept on feature curves in
 * feature-sensitive remeshing (Vorsatz, Roessl, Kobbelt, Seidel, Computer
 * Graphics Forum 20(3), 2001). */
#include "remesh.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE

#include "remesh_sheet.h"
#include "sr_internal.h"

/* A sample's face must face the predicted normal this much; 0.3 (73 degrees)
 * rejects the far side of ears and plates and keeps both sides of a crease
 * of up to about 145 degrees. */
#define SAMPLE_MIN_DOT 0.3
/* Radius of the search region around the parents' midpoint, and of the
 * normal line, in parent-edge lengths. */
#define REACH 1.0
/* Repair passes over the folded triangles: the first moves their own new
 * corners, later ones also the new vertices around them. Folds that survive
 * a few passes rarely yield to more, and each pass costs. */
#define MAX_PASSES 5
/* Work cap of the fold repairs of one level, in surface work
 * (wss_surface_work) per triangle of the level: past it the repairs stop
 * and the folds left stay (the check of the reconstruction comes after).
 * The test meshes use at most 121 for the whole remesh of a level (elephant,
 * level 1; 2-64 at levels 3 to 5); a base far from the surface (boeing's
 * coincident parts: 4,839 at level 1) would otherwise take minutes. */
#define REPAIR_WORK 256
/* Crease snapping gives up when the nearest feature point is farther from
 * the parents' midpoint than this share of the parent edge: a 90-degree
 * corner between two creases puts it at 0.35. */
#define SNAP_OFF 0.25

/* The search region of a sample: remesh_sheet.c. */
typedef WssSheet Ctx;

/* ------------------------------------------------------------ folds */

#define SMOOTH_MAX 256

/* Area-weighted normal of the original faces within rho of p, found by a
 * walk from face f (at most SMOOTH_MAX faces): the surface's orientation at
 * the scale of a target triangle, which scan noise does not turn over. */
static void smooth_normal(const WssSurface *s, const double p[3], int32_t f, double rho, double out[3])
{
    const WssMesh *m = wss_surface_mesh(s);
    const double *fn = wss_surface_normals(s);
    int32_t seen[SMOOTH_MAX];
    /* faces tested, in O(1): open addressing, 4 slots per face of seen[] */
    int32_t slot[4 * SMOOTH_MAX];
    memset(slot, 0xff, sizeof slot);
    int n = 0, used = 1;
    seen[n++] = f;
    slot[((uint32_t)f * 2654435761u) >> 22] = f;
    out[0] = out[1] = out[2] = 0.0;
    for (int i = 0; i < n; i++) {
        const int32_t *t = m->tri + 3 * (int64_t)seen[i];
        const double *a = m->pos + 3 * (int64_t)t[0], *b = m->pos + 3 * (int64_t)t[1];
        const double *c = m->pos + 3 * (int64_t)t[2];
        const double area = 0.5 * sqrt(fmax(0.0, dist2(a, b) * dist2(a, c) -
                                                   0.25 * pow(dist2(b, c) - dist2(a, b) - dist2(a, c), 2)));
        for (int k = 0; k < 3; k++)
            out[k] += area * fn[3 * (int64_t)seen[i] + k];
        for (int k = 0; k < 3 && n < SMOOTH_MAX; k++) {
            int32_t cnt;
            const int32_t *around = wss_surface_vertex_faces(s, t[k], &cnt);
            for (int32_t q = 0; q < cnt && n < SMOOTH_MAX; q++) {
                const int32_t g = around[q];
                uint32_t h = ((uint32_t)g * 2654435761u) >> 22;
                while (slot[h] >= 0 && slot[h] != g)
                    h = (h + 1) & (4 * SMOOTH_MAX - 1);
                if (slot[h] >= 0)
                    continue; /* in, or out: the same answer again */
                double x[3];
                const bool in = wss_surface_face_closest(s, g, p, x) <= rho * rho;
                if (in)
                    seen[n++] = g;
                /* faces found out are remembered too while the table is at
                 * most half full (the accepted always fit: a quarter) */
                if (in || used < 2 * SMOOTH_MAX)
                    slot[h] = g, used++;
            }
        }
    }
}

/* How well a unit triangle normal nt agrees with the surface at target p of
 * face f: the cosine with f's normal or, when that is poor, the best cosine
 * among the faces that hold p too (p on an edge or corner of f: creases,
 * snapped corners), or, when that is not positive either, the cosine with
 * the surface's normal smoothed over rho around p. */
static double agree(const WssSurface *s, const double *fn, const double p[3], int32_t f,
                    const double nt[3], double rho)
{
    double best = dot3(nt, fn + 3 * (int64_t)f);
    if (best > 0.5)
        return best;
    const WssMesh *m = wss_surface_mesh(s);
    const double eps = 1e-9 * wss_surface_diag(s);
    for (int k = 0; k < 3; k++) {
        int32_t cnt;
        const int32_t *around = wss_surface_vertex_faces(s, m->tri[3 * (int64_t)f + k], &cnt);
        for (int32_t i = 0; i < cnt; i++) {
            const int32_t g = around[i];
            const double d = dot3(nt, fn + 3 * (int64_t)g);
            double q[3];
            if (d > best && wss_surface_face_closest(s, g, p, q) <= eps * eps)
                best = d;
        }
    }
    if (best > 0.0)
        return best;
    double sn[3];
    smooth_normal(s, p, f, rho, sn);
    const double l = sqrt(dot3(sn, sn));
    return l > 0.0 ? fmax(best, dot3(nt, sn) / l) : best;
}

/* Quality of a target triangle: the least agreement of its normal with the
 * surface at its three vertices (smoothed over a quarter of its longest edge
 * where the faces there disagree); -2 for zero area, which has no orientation
 * and would crease the decoded surface. A triangle is folded when this is
 * not positive: then it faces away from the surface at one of its corners. */
static double quality(const WssSurface *s, const double *fn, const double *target,
                      const int32_t *face, const int32_t *t)
{
    const double *a = target + 3 * (int64_t)t[0], *b = target + 3 * (int64_t)t[1];
    const double *c = target + 3 * (int64_t)t[2];
    double u[3], w[3], n[3];
    for (int k = 0; k < 3; k++)
        u[k] = b[k] - a[k], w[k] = c[k] - a[k];
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    const double e2 = fmax(dot3(u, u), fmax(dot3(w, w), dist2(b, c)));
    const double nn = dot3(n, n);
    if (!(nn > 1e-20 * e2 * e2))
        return -2.0;
    const double inv = 1.0 / sqrt(nn);
    for (int k = 0; k < 3; k++)
        n[k] *= inv;
    double q = 1.0;
    const double rho = 0.25 * sqrt(e2);
    for (int i = 0; i < 3; i++)
        q = fmin(q, agree(s, fn, target + 3 * (int64_t)t[i], face[t[i]], n, rho));
    return q;
}

static bool folded(const WssSurface *s, const double *fn, const double *target, const int32_t *face,
                   const int32_t *t)
{
    return quality(s, fn, target, face, t) <= 0.0;
}

int64_t wss_remesh_count_folds(const WssSurface *s, const int32_t *tri, int64_t ntri,
                               const double *target, const int32_t *face)
{
    const double *fn = wss_surface_normals(s);
    int64_t count = 0;
    for (int64_t i = 0; i < ntri; i++)
        count += folded(s, fn, target, face, tri + 3 * i);
    return count;
}

/* ------------------------------------------------------------ sampling */

typedef struct Level {
    const WssSemiRegular *sr;
    int j;
    const double *pred, *normal;
    double *target;
    int32_t *face;
} Level;

/* An odd vertex of level j + 1 lies on the boundary when it splits a base
 * boundary edge: those come first in the numbering, h per base edge. */
static bool on_boundary(const WssSemiRegular *sr, int j, int32_t v)
{
    const int64_t h = (int64_t)1 << j, off = (int64_t)v - sr->nv[j];
    if (off >= (int64_t)sr->nbe * h)
        return false;
    const int64_t e = off / h;
    return sr->edge_face[2 * e] < 0 || sr->edge_face[2 * e + 1] < 0;
}

/* The parents of v, the midpoint of their targets and the search radius. */
static void parents(const Level *lv, int32_t v, int32_t ab[2], double mid[3], double *r)
{
    wss_sr_parent_edge(lv->sr, lv->j, v, ab);
    const double *pa = lv->target + 3 * (int64_t)ab[0], *pb = lv->target + 3 * (int64_t)ab[1];
    for (int k = 0; k < 3; k++)
        mid[k] = 0.5 * (pa[k] + pb[k]);
    *r = REACH * sqrt(dist2(pa, pb));
}

/* Places v at the surface point nearest q on its sheet (the boundary when v
 * is on one); used by the fallbacks and the repairs. 1 when placed. */
static int place_closest(Ctx *c, const Level *lv, int32_t v, const double q[3], bool boundary)
{
    double p[3];
    int32_t f;
    const double *n = lv->normal + 3 * (int64_t)v;
    if ((boundary && wss_sheet_boundary_closest(c, q, p, &f)) || wss_sheet_closest(c, q, n, SAMPLE_MIN_DOT, p, &f) ||
        wss_sheet_closest(c, q, NULL, 0.0, p, &f)) {
        memcpy(lv->target + 3 * (int64_t)v, p, sizeof p);
        lv->face[v] = f;
        return 1;
    }
    return 0;
}

/* Last resort when the sheet is empty (no parent face known): the whole
 * surface's closest point facing n, or any. */
static int place_global(const WssSurface *s, const Level *lv, int32_t v, const double q[3])
{
    WssSurfaceFilter flt = {0};
    flt.normal = lv->normal + 3 * (int64_t)v;
    flt.min_dot = SAMPLE_MIN_DOT;
    WssSurfaceHit h;
    int rc = wss_surface_closest(s, q, INFINITY, &flt, &h);
    if (rc == 0)
        rc = wss_surface_closest(s, q, INFINITY, NULL, &h);
    if (rc <= 0)
        return rc < 0 ? rc : WSS_ERR_EMPTY;
    memcpy(lv->target + 3 * (int64_t)v, h.p, sizeof h.p);
    lv->face[v] = h.face;
    return 0;
}

/* Whether p, a point of face f, lies on a feature edge of the original
 * (of f, or of a face around f's corners, when p is on a corner). Only points
 * placed exactly on an edge count: original vertices and snapped points. */
static bool on_feature(const Ctx *c, const double p[3], int32_t f)
{
    const double eps = 1e-9 * wss_surface_diag(c->s);
    const int32_t *t = c->m->tri + 3 * (int64_t)f;
    for (int k = 0; k < 3; k++) {
        int32_t cnt;
        const int32_t *around = wss_surface_vertex_faces(c->s, t[k], &cnt);
        for (int32_t i = 0; i < cnt; i++) {
            const unsigned mask = wss_surface_feature_edges(c->s, around[i]);
            for (int e = 0; e < 3; e++) {
                double q[3];
                if ((mask & (1u << e)) && wss_surface_edge_closest(c->s, around[i], e, p, q) <= eps * eps)
                    return true;
            }
        }
    }
    return false;
}

/* Crease snapping: when both parents' targets are on feature edges, the new
 * vertex goes to the point of the feature edges (near the parents, on their
 * sheet) closest to the parents' midpoint, so that the remesh follows the
 * crease instead of cutting across it with slivers. Not when that point is
 * far from the midpoint: the parents are then on two different creases, or
 * on two sides of a strip. 1 when placed. */
static int snap_feature(Ctx *c, const Level *lv, int32_t v, const int32_t ab[2], const double mid[3],
                        double r)
{
    const double *pa = lv->target + 3 * (int64_t)ab[0], *pb = lv->target + 3 * (int64_t)ab[1];
    if (!on_feature(c, pa, lv->face[ab[0]]) || !on_feature(c, pb, lv->face[ab[1]]))
        return 0;
    const int32_t start[2] = {lv->face[ab[0]], lv->face[ab[1]]};
    int rc = wss_sheet_grow(c, mid, r, lv->normal + 3 * (int64_t)v, start, 2, -1);
    if (rc < 0)
        return rc;
    double best = INFINITY, p[3], tmp[3];
    int32_t bf = -1;
    for (int64_t i = 0; i < c->n; i++) {
        const int32_t f = c->comp[i];
        const unsigned mask = wss_surface_feature_edges(c->s, f);
        for (int k = 0; k < 3; k++) {
            if (!(mask & (1u << k)))
                continue;
            const double d2 = wss_surface_edge_closest(c->s, f, k, mid, tmp);
            if (d2 < best)
                best = d2, bf = f, memcpy(p, tmp, sizeof tmp);
        }
    }
    if (bf < 0 || best > SNAP_OFF * SNAP_OFF * dist2(pa, pb))
        return 0;
    memcpy(lv->target + 3 * (int64_t)v, p, sizeof p);
    lv->face[v] = bf;
    return 1;
}

static int sample(Ctx *c, const Level *lv, int32_t v, WssRemeshLevelStats *st)
{
    int32_t ab[2];
    double mid[3], r;
    parents(lv, v, ab, mid, &r);
    r = fmax(r, 1e-12 * wss_surface_diag(c->s));
    const int32_t start[2] = {lv->face[ab[0]], lv->face[ab[1]]};
    const double *n = lv->normal + 3 * (int64_t)v, *p = lv->pred + 3 * (int64_t)v;
    const bool boundary = on_boundary(lv->sr, lv->j, v);
    WssSurfaceHit h;
    int rc;
    if (!boundary && (rc = snap_feature(c, lv, v, ab, mid, r)) != 0) {
        if (rc < 0)
            return rc;
        st->creases++;
        return 0;
    }
    if (!boundary) {
        /* Fast path: the nearest acceptable hit in the ball, then a search
         * from the parents' faces that stops once it reaches the hit's face,
         * inside the smallest ball (with room) that holds parents and hit. */
        WssSurfaceFilter flt = {n, SAMPLE_MIN_DOT, NULL, 0, mid, r};
        if ((rc = wss_surface_line(c->s, p, n, r, &flt, &h)) < 0)
            return rc;
        if (rc == 1) {
            const double reach = fmin(r, 1.25 * fmax(sqrt(dist2(h.p, mid)), 0.5 * r / REACH));
            if ((rc = wss_sheet_grow(c, mid, reach, n, start, 2, h.face)) < 0)
                return rc;
            if (rc == 1)
                goto hit;
        }
    }
    if ((rc = wss_sheet_grow(c, mid, r, n, start, 2, -1)) < 0)
        return rc;
    if (c->n == 0) {
        st->fallbacks++;
        return place_global(c->s, lv, v, p);
    }
    if (boundary) {
        double q[3];
        int32_t f;
        if (wss_sheet_boundary_closest(c, p, q, &f)) {
            memcpy(lv->target + 3 * (int64_t)v, q, sizeof q);
            lv->face[v] = f;
            st->boundary++;
            return 0;
        }
    }
    WssSurfaceFilter flt = {n, SAMPLE_MIN_DOT, c->stamp, c->cur, mid, r};
    if ((rc = wss_surface_line(c->s, p, n, r, &flt, &h)) < 0)
        return rc;
    if (rc == 0) {
        st->fallbacks++;
        place_closest(c, lv, v, p, false);
        return 0;
    }
hit:
    memcpy(lv->target + 3 * (int64_t)v, h.p, sizeof h.p);
    lv->face[v] = h.face;
    st->ray_hits++;
    return 0;
}

/* ------------------------------------------------------------ repair */

typedef struct Incidence {
    int32_t *off, *tri;  /* triangles around each vertex of level j + 1 (CSR) */
} Incidence;

static int incidence_build(Incidence *in, const int32_t *tri, int64_t ntri, int32_t nv)
{
    if (!(in->off = calloc((size_t)nv + 1, sizeof(int32_t))) ||
        !(in->tri = malloc(3 * (size_t)ntri * sizeof(int32_t))))
        return WSS_ERR_NOMEM;
    for (int64_t i = 0; i < 3 * ntri; i++)
        in->off[tri[i] + 1]++;
    for (int32_t v = 0; v < nv; v++)
        in->off[v + 1] += in->off[v];
    int32_t *fill = malloc((size_t)nv * sizeof(int32_t));
    if (!fill)
        return WSS_ERR_NOMEM;
    memcpy(fill, in->off, (size_t)nv * sizeof(int32_t));
    for (int64_t i = 0; i < 3 * ntri; i++)
        in->tri[fill[tri[i]]++] = (int32_t)(i / 3);
    free(fill);
    return 0;
}

typedef struct Score {
    int bad;         /* folded triangles around the vertices, plus 1 per wrong sheet */
    double worst;    /* lowest quality among them */
} Score;

static bool better(Score a, Score b)
{
    return a.bad < b.bad || (a.bad == b.bad && a.worst > b.worst + 1e-9);
}

typedef struct Repair {
    Ctx *c;
    const Level *lv;
    Incidence in;
    int32_t *tri;
    int64_t ntri;
    int32_t nv0;
    uint8_t *moved;   /* per odd vertex */
    uint8_t *vmark;   /* per odd vertex, for de-duplication */
    uint8_t *tmark;   /* per triangle, for de-duplication */
} Repair;

/* Triangles shared by two vertices of the set count twice, before and after
 * a move alike, so comparisons stay fair. */
static Score score_set(const Repair *r, const int32_t *vs, int n)
{
    Score sc = {0, 2.0};
    const Level *lv = r->lv;
    for (int j = 0; j < n; j++) {
        const int32_t v = vs[j];
        for (int32_t i = r->in.off[v]; i < r->in.off[v + 1]; i++) {
            const double q = quality(r->c->s, r->c->fn, lv->target, lv->face,
                                     r->tri + 3 * (int64_t)r->in.tri[i]);
            sc.bad += q <= 0.0;
            sc.worst = fmin(sc.worst, q);
        }
        sc.bad += dot3(r->c->fn + 3 * (int64_t)lv->face[v], lv->normal + 3 * (int64_t)v) < 0.0;
    }
    return sc;
}

/* Places v at the surface point nearest q on the sheet around its parents. */
static int place_near_parents(Repair *r, int32_t v, const double q[3])
{
    const Level *lv = r->lv;
    int32_t ab[2];
    double mid[3], rad;
    parents(lv, v, ab, mid, &rad);
    rad = fmax(rad, 1e-12 * wss_surface_diag(r->c->s));
    const int32_t start[3] = {lv->face[v], lv->face[ab[0]], lv->face[ab[1]]};
    const double *at = q ? q : mid;
    const double reach = fmax(1.5 * rad, 1.1 * sqrt(dist2(at, mid)));
    const int rc = wss_sheet_grow(r->c, mid, reach, lv->normal + 3 * (int64_t)v, start, 3, -1);
    if (rc < 0)
        return rc;
    place_closest(r->c, lv, v, at, on_boundary(lv->sr, lv->j, v));
    return 0;
}

/* Tries a few surface points for v and keeps the one with the fewest folded
 * triangles around it, then the best worst triangle: the points nearest its
 * parents' midpoint (the midpoint subdivision of level j), its ring's
 * centroid (tangential relaxation, projected back), halfway there, its
 * prediction, and two points along the parent edge. The current place is a
 * candidate too, so a move never makes the neighbourhood worse. */
static int repair_vertex(Repair *r, int32_t v)
{
    const Level *lv = r->lv;
    int32_t ab[2];
    double mid[3], rad, ring[3] = {0, 0, 0};
    parents(lv, v, ab, mid, &rad);
    int cnt = 0;
    for (int32_t i = r->in.off[v]; i < r->in.off[v + 1]; i++) {
        const int32_t *t = r->tri + 3 * (int64_t)r->in.tri[i];
        for (int k = 0; k < 3; k++) {
            if (t[k] == v)
                continue;
            for (int d = 0; d < 3; d++)
                ring[d] += lv->target[3 * (int64_t)t[k] + d];
            cnt++;
        }
    }
    for (int d = 0; d < 3 && cnt; d++)
        ring[d] /= cnt;
    double *tv = lv->target + 3 * (int64_t)v;
    const double *pa = lv->target + 3 * (int64_t)ab[0], *pb = lv->target + 3 * (int64_t)ab[1];
    const double *pv = lv->pred + 3 * (int64_t)v;
    double cand[6][3];
    for (int d = 0; d < 3; d++) {
        cand[0][d] = mid[d];
        cand[1][d] = ring[d];
        cand[2][d] = 0.5 * (tv[d] + ring[d]);
        cand[3][d] = pv[d];
        cand[4][d] = 0.75 * pa[d] + 0.25 * pb[d];
        cand[5][d] = 0.25 * pa[d] + 0.75 * pb[d];
    }
    double keep[3];
    memcpy(keep, tv, sizeof keep);
    int32_t keep_face = lv->face[v];
    const double orig[3] = {tv[0], tv[1], tv[2]};
    const int32_t orig_face = lv->face[v];
    Score best = score_set(r, &v, 1);
    int moved = 0;
    for (int i = 0; i < 6 && best.bad > 0; i++) {
        const int rc = place_near_parents(r, v, cand[i]);
        if (rc < 0)
            return rc;
        const Score sc = score_set(r, &v, 1);
        if (better(sc, best)) {
            best = sc, moved = 1;
            memcpy(keep, tv, sizeof keep);
            keep_face = lv->face[v];
        }
        memcpy(tv, orig, sizeof orig);
        lv->face[v] = orig_face;
    }
    memcpy(tv, keep, sizeof keep);
    lv->face[v] = keep_face;
    r->moved[v - r->nv0] |= (uint8_t)moved;
    return 0;
}

#define MAX_REGION 64

/* A folded triangle's odd corners (widened: the odd vertices of every
 * triangle around its corners): first all of them at once to the points
 * nearest their parents' midpoints, kept if that is better, since a fold
 * that spans two new vertices needs both to move; then one by one. */
static int repair_region(Repair *r, const int32_t *t, bool widen)
{
    const Level *lv = r->lv;
    int32_t vs[MAX_REGION];
    int n = 0;
    for (int k = 0; k < 3; k++) {
        const int32_t lo = widen ? r->in.off[t[k]] : 0, hi = widen ? r->in.off[t[k] + 1] : 1;
        for (int32_t i = lo; i < hi; i++) {
            const int32_t *tt = widen ? r->tri + 3 * (int64_t)r->in.tri[i] : t;
            for (int m = widen ? 0 : k; m < (widen ? 3 : k + 1); m++) {
                const int32_t u = tt[m];
                if (u >= r->nv0 && !r->vmark[u - r->nv0] && n < MAX_REGION) {
                    r->vmark[u - r->nv0] = 1;
                    vs[n++] = u;
                }
            }
        }
    }
    for (int i = 0; i < n; i++)
        r->vmark[vs[i] - r->nv0] = 0;
    if (n == 0)
        return 0;
    double save[MAX_REGION][3];
    int32_t save_face[MAX_REGION];
    for (int i = 0; i < n; i++) {
        memcpy(save[i], lv->target + 3 * (int64_t)vs[i], sizeof save[i]);
        save_face[i] = lv->face[vs[i]];
    }
    const Score before = score_set(r, vs, n);
    int rc = 0;
    for (int i = 0; i < n && !rc; i++)
        rc = place_near_parents(r, vs[i], NULL);
    if (rc < 0)
        return rc;
    if (better(score_set(r, vs, n), before)) {
        for (int i = 0; i < n; i++)
            r->moved[vs[i] - r->nv0] = 1;
    } else {
        for (int i = 0; i < n; i++) {
            memcpy(lv->target + 3 * (int64_t)vs[i], save[i], sizeof save[i]);
            lv->face[vs[i]] = save_face[i];
        }
    }
    for (int i = 0; i < n && !rc; i++)
        if (score_set(r, &vs[i], 1).bad > 0)
            rc = repair_vertex(r, vs[i]);
    return rc;
}

/* Folded triangles around the vertices in `from` (every triangle when from is
 * NULL), each once, into out; returns how many. */
static int64_t folded_triangles(Repair *r, const int32_t *from, int64_t nfrom, int32_t *out)
{
    int64_t n = 0;
    const int64_t count = from ? nfrom : r->ntri;
    for (int64_t i = 0; i < count; i++) {
        const int32_t lo = from ? r->in.off[from[i]] : 0, hi = from ? r->in.off[from[i] + 1] : 1;
        for (int32_t q = lo; q < hi; q++) {
            const int64_t t = from ? r->in.tri[q] : i;
            if (r->tmark[t] || !folded(r->c->s, r->c->fn, r->lv->target, r->lv->face, r->tri + 3 * t))
                continue;
            r->tmark[t] = 1;
            out[n++] = (int32_t)t;
        }
    }
    for (int64_t i = 0; i < n; i++)
        r->tmark[out[i]] = 0;
    return n;
}

static int repair(Ctx *c, const Level *lv, const uint8_t *wrong, WssRemeshLevelStats *st)
{
    const WssSemiRegular *sr = lv->sr;
    const int j1 = lv->j + 1;
    Repair r = {c, lv, {NULL, NULL}, NULL, sr->nf[j1], sr->nv[lv->j], NULL, NULL, NULL};
    const int32_t nv = sr->nv[j1], nodd = nv - r.nv0;
    int32_t *folds = NULL, *touched = NULL;
    int rc = WSS_ERR_NOMEM;
    if (!(r.tri = malloc(3 * (size_t)r.ntri * sizeof(int32_t))) ||
        !(r.moved = calloc((size_t)nodd + 1, 1)) || !(r.vmark = calloc((size_t)nodd + 1, 1)) ||
        !(r.tmark = calloc((size_t)r.ntri, 1)))
        goto done;
    wss_sr_triangles(sr, j1, r.tri);
    int64_t nfold = 0, nwrong = 0;
    for (int32_t i = 0; i < nodd; i++)
        nwrong += wrong[i];
    /* The first scan needs no incidence: it walks every triangle. */
    if (!(folds = malloc((size_t)r.ntri * sizeof(int32_t))))
        goto done;
    nfold = folded_triangles(&r, NULL, 0, folds);
    st->folds = nfold;
    if (nfold == 0 && nwrong == 0) {
        rc = 0;
        goto done;
    }
    if ((rc = incidence_build(&r.in, r.tri, r.ntri, nv)) != 0)
        goto done;
    rc = WSS_ERR_NOMEM;
    if (!(touched = malloc(3 * (size_t)r.ntri * sizeof(int32_t) + (size_t)nodd * sizeof(int32_t))))
        goto done;
    rc = 0;
    const int64_t budget = wss_surface_work(c->s) + REPAIR_WORK * r.ntri;
    bool over = false;
#define OVER() (over || (over = wss_surface_work(c->s) > budget))
    for (int32_t i = 0; i < nodd && !rc && !OVER(); i++)
        if (wrong[i])
            rc = repair_vertex(&r, r.nv0 + i);
    int pass = 0;
    for (; pass < MAX_PASSES && nfold && !rc && !OVER(); pass++) {
        int64_t nt = 0;
        for (int64_t i = 0; i < nfold && !rc && !OVER(); i++) {
            const int32_t *t = r.tri + 3 * (int64_t)folds[i];
            if (!folded(c->s, c->fn, lv->target, lv->face, t))
                continue;
            rc = repair_region(&r, t, pass >= 1);
            for (int k = 0; k < 3; k++)
                touched[nt++] = t[k];
        }
        nfold = folded_triangles(&r, touched, nt, folds);
    }
#undef OVER
    st->passes = pass;
    st->repair_capped = over;
    if (rc)
        goto done;
    for (int32_t i = 0; i < nodd; i++)
        st->repaired += r.moved[i];
    st->folds_left = wss_remesh_count_folds(c->s, r.tri, r.ntri, lv->target, lv->face);
done:
    free(r.tri);
    free(r.moved);
    free(r.vmark);
    free(r.tmark);
    free(r.in.off);
    free(r.in.tri);
    free(folds);
    free(touched);
    return rc;
}

/* ------------------------------------------------------------ entry points */

int wss_remesh_base(const WssSurface *s, int32_t nbv, const double *pos, double *target,
                    int32_t *face)
{
    if (!s || nbv < 0 || (nbv && (!pos || !target || !face)))
        return WSS_ERR_INVAL;
    for (int32_t v = 0; v < nbv; v++) {
        WssSurfaceHit h;
        const int rc = wss_surface_closest(s, pos + 3 * (int64_t)v, INFINITY, NULL, &h);
        if (rc <= 0)
            return rc < 0 ? rc : WSS_ERR_EMPTY;
        memcpy(target + 3 * (int64_t)v, h.p, sizeof h.p);
        face[v] = h.face;
    }
    return 0;
}

int wss_remesh_level(const WssSurface *s, const WssSemiRegular *sr, int j, const double *pred,
                     const double *normal, const double *prev_target, const int32_t *prev_face,
                     double *target, int32_t *face, WssRemeshLevelStats *st)
{
    if (!s || !sr || j < 0 || j >= sr->levels || !pred || !normal || !prev_target || !prev_face ||
        !target || !face)
        return WSS_ERR_INVAL;
    WssRemeshLevelStats local;
    if (!st)
        st = &local;
    memset(st, 0, sizeof *st);
    const int32_t nv0 = sr->nv[j], nv1 = sr->nv[j + 1];
    memcpy(target, prev_target, 3 * (size_t)nv0 * sizeof(double));
    memcpy(face, prev_face, (size_t)nv0 * sizeof(int32_t));
    const WssMesh *m = wss_surface_mesh(s);
    Ctx c = {s, m, wss_surface_normals(s), calloc((size_t)m->nf, sizeof(int32_t)), 0, NULL, 0, 0,
             wss_sheet_limit(m->nf, sr->nbf, j), 0};
    uint8_t *wrong = calloc((size_t)(nv1 - nv0) + 1, 1);
    int rc = c.stamp && wrong ? 0 : WSS_ERR_NOMEM;
    const Level lv = {sr, j, pred, normal, target, face};
    const int64_t work_start = wss_surface_work(s);
    for (int32_t v = nv0; v < nv1 && !rc; v++) {
        rc = sample(&c, &lv, v, st);
        st->samples++;
        if (!rc && dot3(c.fn + 3 * (int64_t)face[v], normal + 3 * (int64_t)v) < 0.0) {
            wrong[v - nv0] = 1;
            st->wrong_sheet++;
        }
    }
    const int64_t work0 = wss_surface_work(s);
    st->work_sample = work0 - work_start;
    if (!rc)
        rc = repair(&c, &lv, wrong, st);
    st->work_repair = wss_surface_work(s) - work0;
    if (!rc) {
        double sum2 = 0.0;
        for (int32_t v = nv0; v < nv1; v++) {
            const double d2 = dist2(target + 3 * (int64_t)v, pred + 3 * (int64_t)v);
            sum2 += d2;
            st->max_dist = fmax(st->max_dist, sqrt(d2));
        }
        st->rms_dist = nv1 > nv0 ? sqrt(sum2 / (nv1 - nv0)) : 0.0;
    }
    st->capped = c.capped;
    free(c.stamp);
    free(c.comp);
    free(wrong);
    return rc;
}

#else /* !WSS_HAVE_EMBREE */

int wss_remesh_base(const WssSurface *s, int32_t nbv, const double *pos, double *target,
                    int32_t *face)
{
    (void)s, (void)nbv, (void)pos, (void)target, (void)face;
    return WSS_ERR_UNSUPPORTED;
}

int wss_remesh_level(const WssSurface *s, const WssSemiRegular *sr, int j, const double *pred,
                     const double *normal, const double *prev_target, const int32_t *prev_face,
                     double *target, int32_t *face, WssRemeshLevelStats *st)
{
    (void)s, (void)sr, (void)j, (void)pred, (void)normal, (void)prev_target, (void)prev_face;
    (void)target, (void)face;
    if (st)
        memset(st, 0, sizeof *st);
    return WSS_ERR_UNSUPPORTED;
}

int64_t wss_remesh_count_folds(const WssSurface *s, const int32_t *tri, int64_t ntri,
                               const double *target, const int32_t *face)
{
    (void)s, (void)tri, (void)ntri, (void)target, (void)face;
    return 0;
}

#endif
