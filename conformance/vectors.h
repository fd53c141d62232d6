/* Synthesis conformance vectors: base meshes stored as lattice integers, so a
 * checksum depends on the synthesis alone (not on libm, a decimator or a text
 * parser). Format of a .base file, all decimal integers:
 *     WSSBASE 1
 *     nv nf
 *     nv lines "x y z" (lattice coordinates, WSS_GUARD_BITS fractional bits)
 *     nf lines "a b c" (vertex ids, counter-clockwise)
 */
#ifndef WSS_VECTORS_H
#define WSS_VECTORS_H

#include <stdint.h>

typedef struct WssBase {
    int32_t nv, nf;
    int32_t *q;    /* 3 * nv */
    int32_t *tri;  /* 3 * nf */
} WssBase;

int wss_base_read(const char *path, WssBase *b);
int wss_base_write(const char *path, const WssBase *b);
void wss_base_free(WssBase *b);

#endif
