/* The progressive base of the version-1 stream (conformance/SPEC.md, section
 * 10.9). The base chunk codes every base coordinate without its K low bits
 * (Draco, lossless, on the coarse lattice u >> K); each of those bits is then
 * sent as one bit plane of the whole base, a fixed-size raw packet in front
 * of the section of the quality layer that carries it, so that a short
 * prefix pays for a coarse base and the base's precision grows with the
 * details'. Bits below a coarse base's prediction residual are about as
 * costly raw as inside Draco's entropy code (Draco codes the residual of a
 * parallelogram prediction, Touma and Gotsman 1998, whose low bits are
 * close to uniform), so deferring them costs little at full length.
 *
 * A bit plane of the base sits in the layers like a plane of a "level 0"
 * of details: its layer is chosen by the writer (the first plane's layer is
 * in the stream), by default one layer after level 1's plane of the same
 * weight. */
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"

#define UNIT (INT32_C(1) << WSS_GUARD_BITS)
/* |u| < 2^22 whole units (SPEC section 7). */
#define MAX_UNITS (INT32_C(1) << (30 - WSS_GUARD_BITS))

/* floor(u / 2^k) and u mod 2^k in 0..2^k-1, for any sign of u. */
static int32_t floor_shift(int32_t u, int k)
{
    const int32_t d = INT32_C(1) << k;
    const int32_t q = u / d;
    return q * d > u ? q - 1 : q;
}

size_t wss_base_refine_packet_bytes(int32_t nbv)
{
    return 2 + (3 * (size_t)nbv + 7) / 8;
}

int wss_base_refine_layer_plane(const WssBaseRefine *br, int layer)
{
    if (!br->shift || layer < br->first_layer || layer >= br->first_layer + br->shift)
        return -1;
    return br->shift - 1 - (layer - br->first_layer);
}

void wss_base_coarse(const int32_t *q, int32_t nbv, int shift, int32_t *coarse)
{
    for (int64_t i = 0; i < 3 * (int64_t)nbv; i++)
        coarse[i] = floor_shift(q[i] / UNIT, shift) * UNIT;
}

/* ------------------------------------------------------------ writer */

void wss_base_refine_head(int shift, int first_layer, uint8_t out[WSS_BASE_HEAD_BYTES])
{
    out[0] = (uint8_t)shift;
    out[1] = (uint8_t)first_layer;
    const uint32_t k = wss_crc32(0, out, 2);
    out[2] = (uint8_t)k, out[3] = (uint8_t)(k >> 8);
}

void wss_base_refine_packet(const int32_t *q, int32_t nbv, int shift, int plane, uint8_t *out)
{
    const size_t n = wss_base_refine_packet_bytes(nbv) - 2;
    uint8_t *p = out + 2;
    memset(p, 0, n);
    for (int64_t i = 0; i < 3 * (int64_t)nbv; i++) {
        const int32_t u = q[i] / UNIT;
        const int32_t low = u - floor_shift(u, shift) * (INT32_C(1) << shift);
        if ((low >> plane) & 1)
            p[i >> 3] |= (uint8_t)(1u << (i & 7));
    }
    const uint32_t k = wss_crc32(0, p, n);
    out[0] = (uint8_t)k, out[1] = (uint8_t)(k >> 8);
}

int wss_base_refine_first_layer(int top, int level_shift, int shift, int nlayers, int offset)
{
    /* Plane b of the base moves a vertex by 2^b units; level 1's normal plane
     * of the same weight is in layer top - b (with a step of one unit). The
     * base plane goes one layer after it: measured on cow and bunny00
     * (RESULTS.md, "Progressive base"), planes 2 layers earlier (ahead of
     * level 1's, as a coarser level's planes are) cost 0.5-1.5 dB between 3
     * and 16 KB on cow; a low base bit moves the whole surface near a base
     * vertex by less than the coarse base's own error. */
    (void)level_shift;
    int l = top - (shift - 1) + 1 + offset;
    if (l > nlayers - shift)
        l = nlayers - shift;
    return l < 0 ? 0 : l;
}

/* ------------------------------------------------------------ reader */

int wss_base_refine_begin(const uint8_t *b, size_t len, size_t *off, const WssStreamInfo *in,
                          WssCoded *c, WssBaseRefine *br, char *err, size_t errlen)
{
    memset(br, 0, sizeof *br);
    if (!(in->flags & WSS_FLAG_BASE_REFINE))
        return 0;
    if (len - *off < WSS_BASE_HEAD_BYTES)
        return fail(err, errlen, WSS_ERR_CORRUPT, "the stream ends inside the base refinement head");
    const uint8_t *h = b + *off;
    const uint32_t k = wss_crc32(0, h, 2);
    if (h[2] != (uint8_t)k || h[3] != (uint8_t)(k >> 8))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the base refinement head checksum does not match");
    const int shift = h[0], first = h[1];
    if (shift < 1 || shift > WSS_MAX_BASE_SHIFT || shift >= in->lattice.bits)
        return fail(err, errlen, WSS_ERR_CORRUPT, "base refinement of %d bits (1..%d, below the lattice's %d)",
                    shift, WSS_MAX_BASE_SHIFT, in->lattice.bits);
    if (first + shift > in->nlayers)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "base refinement planes in layers %d..%d, the stream has %d", first,
                    first + shift - 1, in->nlayers);
    /* Coarse units to whole units: each must stay inside the lattice's range
     * with any low bits. */
    const int64_t lo = -(int64_t)MAX_UNITS, hi = (int64_t)MAX_UNITS - (INT64_C(1) << shift);
    for (int64_t i = 0; c && i < 3 * (int64_t)c->nbv; i++) {
        const int64_t u = (int64_t)(c->base_q[i] / UNIT) * (INT64_C(1) << shift);
        if (u <= lo || u > hi)
            return fail(err, errlen, WSS_ERR_CORRUPT, "a coarse base coordinate is outside the lattice");
        c->base_q[i] = (int32_t)(u * UNIT);
    }
    *off += WSS_BASE_HEAD_BYTES;
    br->shift = shift;
    br->first_layer = first;
    br->nbv = in->nbv;
    br->packet_bytes = wss_base_refine_packet_bytes(in->nbv);
    br->received = 0;
    return 0;
}

int wss_base_refine_layer(const uint8_t *b, size_t len, size_t *off, WssBaseRefine *br, int layer,
                          int32_t *base_q, char *err, size_t errlen)
{
    const int plane = wss_base_refine_layer_plane(br, layer);
    if (plane < 0)
        return 1;
    if (len - *off < br->packet_bytes)
        return 0;
    const uint8_t *p = b + *off;
    if (base_q) {
        const size_t n = br->packet_bytes - 2;
        const uint32_t k = wss_crc32(0, p + 2, n);
        if (p[0] != (uint8_t)k || p[1] != (uint8_t)(k >> 8))
            return fail(err, errlen, WSS_ERR_CORRUPT,
                        "base refinement plane %d at byte %zu: the checksum does not match", plane,
                        *off);
        const int64_t nbits = 3 * (int64_t)br->nbv;
        if ((nbits & 7) && (p[2 + n - 1] >> (nbits & 7)))
            return fail(err, errlen, WSS_ERR_CORRUPT,
                        "base refinement plane %d: padding bits are not zero", plane);
        for (int64_t i = 0; i < nbits; i++)
            if ((p[2 + (i >> 3)] >> (i & 7)) & 1)
                base_q[i] += (INT32_C(1) << plane) * UNIT;
        br->received++;
    }
    *off += br->packet_bytes;
    return 1;
}

void wss_base_refine_finish(const WssBaseRefine *br, int32_t nbv, int32_t *base_q, int midpoint)
{
    const int missing = br->shift - br->received;
    if (!br->shift || missing < 1 || !midpoint)
        return;
    /* The middle of the interval of the bits not received, on whole units
     * (base vertices stay on the lattice, SPEC section 1). */
    const int32_t add = (INT32_C(1) << (missing - 1)) * UNIT;
    for (int64_t i = 0; i < 3 * (int64_t)nbv; i++)
        base_q[i] += add;
}
