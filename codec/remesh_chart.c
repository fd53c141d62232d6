/* The flat chart of the original surface around one of its vertices
 * (remesh_chart.h): the fan of faces unfolded by their angles at the vertex,
 * the angles scaled to a full turn (Welch and Witkin, SIGGRAPH 1994, section
 * 4.2; Floater, CAGD 14(3), 1997, section 6), distances kept. */
#include "remesh_chart.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586476925287

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void cross3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* The two corners after v in face f's order (its fan edges v->a, v->b). */
static int after(const WssMesh *m, int32_t f, int32_t v, int32_t *a, int32_t *b)
{
    *a = *b = -1;
    const int32_t *t = m->tri + 3 * (int64_t)f;
    for (int k = 0; k < 3; k++)
        if (t[k] == v) {
            *a = t[(k + 1) % 3], *b = t[(k + 2) % 3];
            return 1;
        }
    return 0;
}

int wss_chart_init(const WssSurface *s, int32_t v, WssCornerChart *ch)
{
    const WssMesh *m = wss_surface_mesh(s);
    const double *fn = wss_surface_normals(s);
    int32_t cnt = 0;
    const int32_t *around = wss_surface_vertex_faces(s, v, &cnt);
    if (!m || v < 0 || v >= m->nv || cnt < 3 || cnt > WSS_CHART_MAX_FACES)
        return 0;
    memset(ch, 0, sizeof *ch);
    ch->s = s, ch->v = v;
    memcpy(ch->c, m->pos + 3 * (int64_t)v, sizeof ch->c);
    /* The fan in order: the face after f begins with f's second edge. */
    ch->face[0] = around[0];
    for (ch->n = 1; ch->n < cnt; ch->n++) {
        int32_t a, b, next = -1;
        after(m, ch->face[ch->n - 1], v, &a, &b);
        for (int32_t i = 0; i < cnt && next < 0; i++) {
            int32_t a2, b2;
            if (after(m, around[i], v, &a2, &b2) && a2 == b)
                next = around[i];
        }
        for (int i = 0; i < ch->n && next >= 0; i++)
            if (ch->face[i] == next)
                return 0; /* the fan closes early: a non-manifold vertex */
        if (next < 0)
            return 0; /* an open fan: a boundary vertex */
        ch->face[ch->n] = next;
    }
    {
        int32_t a, b, a0, b0;
        after(m, ch->face[ch->n - 1], v, &a, &b);
        after(m, ch->face[0], v, &a0, &b0);
        if (b != a0)
            return 0;
    }
    ch->reach = INFINITY;
    for (int i = 0; i < ch->n; i++) {
        const int32_t f = ch->face[i];
        const double *n = fn + 3 * (int64_t)f;
        if (!(dot3(n, n) > 0.0))
            return 0;
        int32_t a, b;
        after(m, f, v, &a, &b);
        double ea[3], eb[3];
        for (int k = 0; k < 3; k++)
            ea[k] = m->pos[3 * (int64_t)a + k] - ch->c[k], eb[k] = m->pos[3 * (int64_t)b + k] - ch->c[k];
        const double la = sqrt(dot3(ea, ea)), lb = sqrt(dot3(eb, eb));
        if (!(la > 0.0) || !(lb > 0.0))
            return 0;
        for (int k = 0; k < 3; k++)
            ch->u[i][k] = ea[k] / la;
        cross3(ch->w[i], n, ch->u[i]);
        ch->angle[i] = acos(fmax(-1.0, fmin(1.0, dot3(ea, eb) / (la * lb))));
        ch->start[i] = ch->total;
        ch->total += ch->angle[i];
        /* The distance from v to the outer edge ab. */
        double ab[3], x[3];
        for (int k = 0; k < 3; k++)
            ab[k] = eb[k] - ea[k];
        cross3(x, ea, ab);
        ch->reach = fmin(ch->reach, sqrt(dot3(x, x) / dot3(ab, ab)));
    }
    return ch->total > 0.0;
}

int wss_chart_map(const WssCornerChart *ch, const double p[3], double tol, double uv[2])
{
    int best = -1;
    double best2 = INFINITY, q[3] = {0, 0, 0};
    for (int i = 0; i < ch->n; i++) {
        double x[3];
        const double d2 = wss_surface_face_closest(ch->s, ch->face[i], p, x);
        if (d2 < best2)
            best2 = d2, best = i, memcpy(q, x, sizeof q);
    }
    if (best < 0 || !(best2 <= tol * tol))
        return 0;
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = q[k] - ch->c[k];
    const double r = sqrt(dot3(d, d));
    /* The angle inside the face, from its first edge (0 .. its angle). */
    double a = r > 0.0 ? atan2(dot3(d, ch->w[best]), dot3(d, ch->u[best])) : 0.0;
    a = fmax(0.0, fmin(ch->angle[best], a));
    const double A = (ch->start[best] + a) * (TWO_PI / ch->total);
    uv[0] = r * cos(A), uv[1] = r * sin(A);
    return 1;
}

void wss_chart_unmap(const WssCornerChart *ch, const double uv[2], double p[3], int32_t *face)
{
    const double r = sqrt(uv[0] * uv[0] + uv[1] * uv[1]);
    double A = atan2(uv[1], uv[0]);
    if (A < 0.0)
        A += TWO_PI;
    const double a = A * (ch->total / (TWO_PI));
    int i = 0;
    while (i + 1 < ch->n && a >= ch->start[i + 1])
        i++;
    const double b = fmin(ch->angle[i], fmax(0.0, a - ch->start[i]));
    double q[3];
    for (int k = 0; k < 3; k++)
        q[k] = ch->c[k] + r * (cos(b) * ch->u[i][k] + sin(b) * ch->w[i][k]);
    /* Beyond the face's outer edge: its nearest point on the face. */
    wss_surface_face_closest(ch->s, ch->face[i], q, p);
    *face = ch->face[i];
}
