/* A test mesh of two spheres that touch at one point: the second is the
 * first mirrored through the first's vertex 0 (so its own vertex 0 lands on
 * it), its faces reversed to keep the orientation outward. 2 x 80 faces, below
 * the smallest default base, so the base holds the shared point itself:
 * coincident parts, as scans have. Header-only, for the codec's unit tests. */
#ifndef WSS_TESTS_TOUCHING_SPHERES_H
#define WSS_TESTS_TOUCHING_SPHERES_H

#include "wss_codec.h"

static inline int touching_spheres(WssMesh *m)
{
    WssMesh a = { 0 };
    int rc = wss_shape_make(WSS_SHAPE_SPHERE, 80, &a);
    if (rc || a.nf > 100 || (rc = wss_mesh_alloc(m, 2 * a.nv, 2 * a.nf)) != 0) {
        wss_mesh_free(&a);
        return rc ? rc : WSS_ERR_INVAL;
    }
    for (int32_t v = 0; v < a.nv; v++)
        for (int k = 0; k < 3; k++) {
            m->pos[3 * v + k] = a.pos[3 * v + k];
            m->pos[3 * (a.nv + v) + k] = 2.0 * a.pos[k] - a.pos[3 * v + k];
        }
    for (int32_t f = 0; f < a.nf; f++)
        for (int k = 0; k < 3; k++) {
            m->tri[3 * f + k] = a.tri[3 * f + k];
            m->tri[3 * (a.nf + f) + k] = a.nv + a.tri[3 * f + (2 - k)];
        }
    wss_mesh_free(&a);
    return 0;
}

#endif
