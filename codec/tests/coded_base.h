/* The base of a test's coded mesh: a procedural shape on its lattice, coded
 * and decoded by Draco so that the base is in Draco's order, as a real
 * stream's is. The tests then give it coefficients of their own.
 * Header-only, for the codec's unit tests. */
#ifndef WSS_TESTS_CODED_BASE_H
#define WSS_TESTS_CODED_BASE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wss_codec.h"

/* c zeroed, then its lattice and base filled; 0 or the failing call's code. */
static inline int coded_base_make(WssShape shape, int faces, WssCoded *c)
{
    memset(c, 0, sizeof *c);
    WssMesh m = {0};
    char err[256];
    if (wss_shape_make(shape, faces, &m) || wss_lattice_fit(&m, 16, &c->lattice))
        return -1;
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    for (int32_t v = 0; v < m.nv; v++)
        wss_lattice_quantise(&c->lattice, m.pos + 3 * (size_t)v, q + 3 * (size_t)v);
    uint8_t *b = NULL;
    size_t len = 0;
    int rc = wss_base_encode(q, m.nv, m.tri, m.nf, &b, &len, err, sizeof err);
    if (!rc)
        rc = wss_base_decode(b, len, &c->base_q, &c->nbv, &c->base_tri, &c->nbf, err, sizeof err);
    free(b);
    free(q);
    wss_mesh_free(&m);
    if (rc)
        fprintf(stderr, "base coding: %s\n", err);
    return rc;
}

#endif
