/* Integer edge functions of both pipelines (desktop raster.c and the
 * fixed-point mobile_raster.c): Pineda's (1988) E(x, y) = A x + B(y) on
 * 1/WSS_SUBPIX-pixel positions with the top-left fill rule of Direct3D and
 * OpenGL ES, walked row by row as an exact quotient and remainder per edge so
 * that each span costs additions only and a shared edge covers every pixel
 * centre once. One copy for both pipelines, so that they agree on coverage by
 * construction; the floor division is passed in because the desktop divides
 * in double precision while the mobile profile stays in integers
 * (-mgeneral-regs-only). Integer only. */
#ifndef WSS_RENDER_EDGE_H
#define WSS_RENDER_EDGE_H

#include <stdint.h>

#include "internal.h"

typedef struct WssEdge {
    int64_t q, rem;   /* floor(B / d) on the current row and B - q d, in [0, d) */
    int64_t dq, drem; /* the per-row step of B, divided the same way */
    int64_t d;        /* |A| (0 for a horizontal edge) */
    int64_t b, db;    /* horizontal edges: the edge function itself and its step */
    int kind;         /* 1 left bound, -1 right bound, 0 horizontal */
} WssEdge;

/* floor(a / d) and its remainder for d > 0. */
typedef int64_t (*WssEdgeDiv)(int64_t a, int64_t d, int64_t *rem);

/* Edge p -> q of a triangle with positive area (clockwise on the y-down
 * screen), set up for the row y0 of a triangle spanning `rows` rows. Inside
 * is E > 0, plus E == 0 on top and left edges; A = -16 dY, B(y) steps by
 * 16 dX a row. */
static inline void wss_edge_setup(WssEdge *e, int64_t px, int64_t py, int64_t qx, int64_t qy,
                                  int64_t y0, int rows, WssEdgeDiv div)
{
    int64_t dX = qx - px, dY = qy - py;
    int top_left = dY < 0 || (dY == 0 && dX > 0);
    int64_t A = -(int64_t)WSS_SUBPIX * dY;
    int64_t half = WSS_SUBPIX / 2;
    int64_t B = dX * (WSS_SUBPIX * y0 + half - py) - dY * (half - px) - (top_left ? 0 : 1);
    int64_t dB = WSS_SUBPIX * dX;
    if (A == 0) {
        *e = (WssEdge){.b = B, .db = dB, .kind = 0};
        return;
    }
    e->b = e->db = 0;
    e->kind = A > 0 ? 1 : -1;
    e->d = A > 0 ? A : -A;
    e->q = div(B, e->d, &e->rem);
    if (rows > 1) {
        e->dq = div(dB, e->d, &e->drem);
    } else {
        e->dq = 0, e->drem = 0;
    }
}

static inline void wss_edge_step(WssEdge *e)
{
    if (e->kind == 0) {
        e->b += e->db;
        return;
    }
    e->q += e->dq;
    e->rem += e->drem;
    if (e->rem >= e->d) {
        e->rem -= e->d;
        e->q++;
    }
}

/* The current row's span of a triangle's three edges, narrowed from the
 * bounding box columns [*xl, *xr]; steps the edges to the next row. Returns
 * 0 when the row has no pixel centre inside. */
static inline int wss_edge_row(WssEdge e[3], int64_t *xl, int64_t *xr)
{
    int empty = 0;
    for (int i = 0; i < 3; i++) {
        if (e[i].kind > 0) {
            if (-e[i].q > *xl)
                *xl = -e[i].q;
        } else if (e[i].kind < 0) {
            if (e[i].q < *xr)
                *xr = e[i].q;
        } else if (e[i].b < 0) {
            empty = 1;
        }
        wss_edge_step(&e[i]);
    }
    return !empty && *xl <= *xr;
}

#endif
