/* Closest points in double: on a segment, and on a triangle by the Voronoi
 * regions of its vertices, then its edges, then its interior (Ericson,
 * Real-Time Collision Detection, section 5.1.5), a zero-area triangle by its
 * three sides. Header-only: the remesher's and the metric's surface queries
 * (surface.c, metric.c) and the estimators' offsets (control/estimate.c,
 * which link nothing of the codec) share this one definition. */
#ifndef WSS_CLOSEST_H
#define WSS_CLOSEST_H

#include <string.h>

static inline double wss_closest_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void wss_closest_sub3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[0] - b[0], r[1] = a[1] - b[1], r[2] = a[2] - b[2];
}

/* r = a + v ab + w ac. */
static inline void wss_closest_lerp(double r[3], const double a[3], const double ab[3], const double ac[3],
                                    double v, double w)
{
    for (int k = 0; k < 3; k++)
        r[k] = a[k] + v * ab[k] + w * ac[k];
}

/* Closest point r on segment ab to p; returns the squared distance. */
static inline double wss_segment_closest(const double p[3], const double a[3], const double b[3], double r[3])
{
    double ab[3], ap[3], d[3];
    wss_closest_sub3(ab, b, a);
    wss_closest_sub3(ap, p, a);
    const double len2 = wss_closest_dot3(ab, ab);
    double t = len2 > 0.0 ? wss_closest_dot3(ap, ab) / len2 : 0.0;
    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
    for (int k = 0; k < 3; k++)
        r[k] = a[k] + t * ab[k];
    wss_closest_sub3(d, p, r);
    return wss_closest_dot3(d, d);
}

/* Closest point r on triangle abc to p; returns the squared distance. Each
 * region's test reuses the dot products of the tests before it. */
static inline double wss_triangle_closest(const double p[3], const double a[3], const double b[3],
                                          const double c[3], double r[3])
{
    double ab[3], ac[3], ap[3], bp[3], cp[3], d[3];
    wss_closest_sub3(ab, b, a);
    wss_closest_sub3(ac, c, a);
    wss_closest_sub3(ap, p, a);
    const double d1 = wss_closest_dot3(ab, ap), d2 = wss_closest_dot3(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        memcpy(r, a, 3 * sizeof(double));
        return wss_closest_dot3(ap, ap);
    }
    wss_closest_sub3(bp, p, b);
    const double d3 = wss_closest_dot3(ab, bp), d4 = wss_closest_dot3(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) {
        memcpy(r, b, 3 * sizeof(double));
        return wss_closest_dot3(bp, bp);
    }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        wss_closest_lerp(r, a, ab, ac, d1 / (d1 - d3), 0.0);
        goto done;
    }
    wss_closest_sub3(cp, p, c);
    const double d5 = wss_closest_dot3(ab, cp), d6 = wss_closest_dot3(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) {
        memcpy(r, c, 3 * sizeof(double));
        return wss_closest_dot3(cp, cp);
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        wss_closest_lerp(r, a, ab, ac, 0.0, d2 / (d2 - d6));
        goto done;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        wss_closest_lerp(r, a, ab, ac, 1.0 - w, w);
        goto done;
    }
    const double sum = va + vb + vc;
    if (!(sum > 0.0)) {
        /* Zero area: no interior region, only the three sides. */
        double r1[3], r2[3];
        double e0 = wss_segment_closest(p, a, b, r);
        const double e1 = wss_segment_closest(p, b, c, r1);
        const double e2 = wss_segment_closest(p, c, a, r2);
        if (e1 < e0)
            e0 = e1, memcpy(r, r1, sizeof r1);
        if (e2 < e0)
            e0 = e2, memcpy(r, r2, sizeof r2);
        return e0;
    }
    wss_closest_lerp(r, a, ab, ac, vb / sum, vc / sum);
done:
    wss_closest_sub3(d, p, r);
    return wss_closest_dot3(d, d);
}

#endif /* WSS_CLOSEST_H */
