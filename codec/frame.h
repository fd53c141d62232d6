/* The local frame wavelet details are expressed in (conformance/SPEC.md,
 * "Local frame"): a unit normal and two unit tangents in Q14 integers,
 * computed from the predicted positions alone, so encoder and decoder derive
 * the same frame bit for bit. */
#ifndef WSS_FRAME_H
#define WSS_FRAME_H

#include <stdint.h>

#include "wss_codec.h"

#define WSS_FRAME_BITS 14 /* unit length = 2^14 */

typedef struct WssFrame {
    int32_t n[3], t1[3], t2[3]; /* Q14 unit vectors; n outward */
} WssFrame;

/* Frames of every vertex of level j from sr->pos[j]: 9 integers per vertex,
 * n, t1, t2 (caller-owned, 9 * nv[j]). */
int wss_frames(const WssSemiRegular *sr, int j, int32_t *frames);

/* The same for the vertices whose detail in coeff (3 per vertex, level j) is
 * nonzero; the other frames are left as they were (wss_apply_details does not
 * read them). A vertex whose tangential components (b, c) are both zero gets
 * its normal and zero tangents, which wss_apply_details turns into the same
 * position as the full frame. coeff NULL: every vertex, as wss_frames. */
int wss_frames_where(const WssSemiRegular *sr, int j, int32_t *frames, const int32_t *coeff);

/* Adds the dequantised details of level j: p += round(step (a n + b t1 + c t2) / 2^14). */
void wss_apply_details(WssSemiRegular *sr, int j, const int32_t *frames, const int32_t *coeff,
                       int32_t step);

/* Adds level j's details as wss_frames_where and wss_apply_details do,
 * bit for bit, holding a frame only while its vertex's new position is
 * computed, and a new position only until no frame still to come reads the
 * old one: 16 bytes per held vertex (those with a nonzero detail on base
 * vertices and edges, and on one face's inside at a time) instead of 36 per
 * vertex of the level (what a region decode saves, SPEC 10.7); with
 * face_mask, on the vertices of the marked base faces only (a base vertex or
 * edge when one of its faces is marked). scratch, when not NULL, holds at
 * least 4 * wss_sparse_details_peak int32 and is used instead of a buffer of
 * its own: one scratch for every level of a synthesis reuses the pages the
 * coarser levels touched (a first touch costs more than the arithmetic,
 * alloc.c). */
int wss_add_details_sparse(WssSemiRegular *sr, int j, const int32_t *coeff, int32_t step,
                           const uint8_t *face_mask, int32_t *scratch);
/* The vertices wss_add_details_sparse holds at once for these arguments. */
int64_t wss_sparse_details_peak(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                const uint8_t *face_mask);

/* x 2^14 / len rounded to nearest, halves away from zero (SPEC 6a's
 * div_round of a normalisation), for |x| <= len < 2^31: what the frames
 * compute without an integer division (exposed for its test). */
int32_t wss_frame_quotient(int64_t x, int64_t len);

/* Integer square root: floor(sqrt(x)) for x >= 0. */
uint64_t wss_isqrt64(uint64_t x);

#endif
