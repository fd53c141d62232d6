/* A flat chart of the original surface around one of its vertices: the fan
 * of faces around the vertex unfolded by their angles and spread to a full
 * turn (the geodesic polar map of a cone, as in Welch and Witkin, "Free-form
 * shape design using triangulated surfaces", SIGGRAPH 1994, section 4.2, and
 * the angle scaling of Floater's shape-preserving parametrisation, CAGD
 * 14(3), 1997, section 6). Where three sheets meet at a corner (a box's
 * corner, a bone's end), the chart is the one plane in which the remesh's
 * triangles around the corner can be laid out without a fold; no single
 * normal of the surface there can play that part. Internal to the codec. */
#ifndef WSS_REMESH_CHART_H
#define WSS_REMESH_CHART_H

#include <stdint.h>

#include "surface.h"

#define WSS_CHART_MAX_FACES 32

typedef struct WssCornerChart {
    const WssSurface *s;
    int32_t v;                      /* the original vertex at the chart's origin */
    double c[3];                    /* its position */
    int n;                          /* faces of the fan, counter-clockwise */
    int32_t face[WSS_CHART_MAX_FACES];
    double start[WSS_CHART_MAX_FACES]; /* the fan angle where each face begins */
    double angle[WSS_CHART_MAX_FACES]; /* each face's angle at v */
    double u[WSS_CHART_MAX_FACES][3];  /* unit direction of each face's first edge */
    double w[WSS_CHART_MAX_FACES][3];  /* n_f x u: the in-face direction a quarter turn on */
    double total;                   /* angle sum at v (2 pi on a flat surface) */
    double reach;                   /* shortest distance from v to the fan's outer edges */
} WssCornerChart;

/* The chart around original vertex v of s; 0 when v has no closed fan of
 * nonzero-area faces (a boundary or degenerate vertex) or more than
 * WSS_CHART_MAX_FACES faces, 1 otherwise. s is borrowed. */
int wss_chart_init(const WssSurface *s, int32_t v, WssCornerChart *ch);

/* Chart coordinates of point p of the surface (within tol of a face of
 * the fan, INFINITY for any distance); 1, or 0 when p is off the fan. */
int wss_chart_map(const WssCornerChart *ch, const double p[3], double tol, double uv[2]);

/* The surface point of chart coordinates uv, and the fan face holding it
 * (a point beyond the fan's outer edge is clamped onto that face). */
void wss_chart_unmap(const WssCornerChart *ch, const double uv[2], double p[3], int32_t *face);

#endif
