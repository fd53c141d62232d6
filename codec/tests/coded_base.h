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

/* coded_base_make, then `levels` levels of step quant_step over it with
 * their coefficient arrays allocated and left for the caller to fill: n[j]
 * (j = 1..levels) gets each one's length, 3 per vertex of level j. 0 or the
 * failing call's code. */
static inline int coded_levels_make(WssShape shape, int faces, int levels, int32_t quant_step, WssCoded *c,
                                    size_t *n)
{
    int rc = coded_base_make(shape, faces, c);
    if (rc)
        return rc;
    char err[256];
    WssSemiRegular *sr = NULL;
    if ((rc = wss_sr_create(c->base_tri, c->nbf, c->nbv, levels, &sr, err, sizeof err)) != 0)
        return rc;
    c->levels = levels;
    c->quant_step = quant_step;
    for (int j = 1; j <= levels; j++) {
        n[j] = 3 * (size_t)sr->nv[j];
        c->coeff[j] = malloc(n[j] * sizeof(int32_t));
    }
    wss_sr_free(sr);
    return 0;
}

#endif
