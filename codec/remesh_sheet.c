/* The sheet of the original surface a new vertex of the remesh may land on
 * (codec/remesh.c): the faces connected to its parents' targets within a
 * ball around their midpoint, facing the predicted normal, found breadth
 * first and capped (remesh_sheet.h), which replaces the parameter-domain
 * checks of normal meshes (Guskov et al., SIGGRAPH 2000, section 4) by a
 * local, topological one. */
#include "remesh_sheet.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#ifdef WSS_HAVE_EMBREE

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int push(WssSheet *c, int32_t f)
{
    if (c->n == c->cap) {
        const int64_t cap = c->cap ? 2 * c->cap : 1024;
        int32_t *p = realloc(c->comp, (size_t)cap * sizeof *p);
        if (!p)
            return WSS_ERR_NOMEM;
        c->comp = p, c->cap = cap;
    }
    c->comp[c->n++] = f;
    return 0;
}

int64_t wss_sheet_limit(int64_t nf, int64_t nbf, int j)
{
    const double per = (double)nf / ((double)(nbf > 0 ? nbf : 1) * ldexp(1.0, 2 * j));
    const double lim = WSS_SHEET_LIMIT_SCALE * ceil(per);
    return lim < WSS_SHEET_MIN_FACES ? WSS_SHEET_MIN_FACES : lim > WSS_SHEET_MAX_FACES ? WSS_SHEET_MAX_FACES : (int64_t)lim;
}

/* Breadth first over the faces around each face's corners (remesh_sheet.h). */
int wss_sheet_grow(WssSheet *c, const double center[3], double r, const double n[3], const int32_t *start,
                   int nstart, int32_t goal)
{
    if (c->cur > INT32_MAX - 4) {
        memset(c->stamp, 0, (size_t)c->m->nf * sizeof(int32_t));
        c->cur = 0;
    }
    c->cur += 2;
    c->n = 0;
    for (int i = 0; i < nstart; i++) {
        const int32_t f = start[i];
        if (f >= 0 && f < c->m->nf && c->stamp[f] != c->cur) {
            c->stamp[f] = c->cur;
            if (push(c, f))
                return WSS_ERR_NOMEM;
        }
    }
    if (goal >= 0 && c->stamp[goal] == c->cur)
        return 1;
    const double r2 = r * r;
    for (int64_t i = 0; i < c->n; i++) {
        const int32_t *t = c->m->tri + 3 * (int64_t)c->comp[i];
        for (int k = 0; k < 3; k++) {
            int32_t cnt;
            const int32_t *around = wss_surface_vertex_faces(c->s, t[k], &cnt);
            for (int32_t q = 0; q < cnt; q++) {
                const int32_t g = around[q];
                if (c->stamp[g] == c->cur || c->stamp[g] == c->cur + 1)
                    continue;
                double p[3];
                const bool in = dot3(c->fn + 3 * (int64_t)g, n) >= WSS_SHEET_WALK_MIN_DOT &&
                                wss_surface_face_closest(c->s, g, center, p) <= r2;
                if (in && c->n >= c->limit) {
                    c->capped++;
                    return 0;
                }
                c->stamp[g] = in ? c->cur : c->cur + 1;
                if (in && push(c, g))
                    return WSS_ERR_NOMEM;
                if (in && g == goal)
                    return 1;
            }
        }
    }
    return 0;
}

/* Closest point to q on the sheet's faces facing n by min_dot (any face when
 * n is NULL); 1 when there is one. */
int wss_sheet_closest(const WssSheet *c, const double q[3], const double *n, double min_dot,
                      double p[3], int32_t *face)
{
    double best = INFINITY, tmp[3];
    int32_t bf = -1;
    for (int64_t i = 0; i < c->n; i++) {
        const int32_t f = c->comp[i];
        if (n && dot3(c->fn + 3 * (int64_t)f, n) < min_dot)
            continue;
        const double d2 = wss_surface_face_closest(c->s, f, q, tmp);
        if (d2 < best)
            best = d2, bf = f, memcpy(p, tmp, sizeof tmp);
    }
    *face = bf;
    return bf >= 0;
}

/* Closest point to q on the original boundary edges of the sheet. */
int wss_sheet_boundary_closest(const WssSheet *c, const double q[3], double p[3], int32_t *face)
{
    double best = INFINITY, tmp[3];
    int32_t bf = -1;
    for (int64_t i = 0; i < c->n; i++) {
        const int32_t f = c->comp[i];
        const unsigned mask = wss_surface_boundary_edges(c->s, f);
        for (int k = 0; k < 3; k++) {
            if (!(mask & (1u << k)))
                continue;
            const double d2 = wss_surface_edge_closest(c->s, f, k, q, tmp);
            if (d2 < best)
                best = d2, bf = f, memcpy(p, tmp, sizeof tmp);
        }
    }
    *face = bf;
    return bf >= 0;
}

#endif /* WSS_HAVE_EMBREE */
