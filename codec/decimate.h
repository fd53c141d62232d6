/* The encoder's side of the decimator (codec/decimate.cpp): the base mesh whose
 * size follows from an error bound instead of a face count. */
#ifndef WSS_DECIMATE_H
#define WSS_DECIMATE_H

#include "wss_codec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decimates like wss_decimate, first to max_faces, then on by steps of 1/8 of
 * the faces while every removed original vertex stays within max_dist (a
 * share of the bounding-box diagonal) of the face that holds it, down to
 * min_faces at most: the result is, within a step, the smallest base from
 * min_faces to max_faces whose one-sided Hausdorff distance from the
 * original's vertices is within max_dist, or the max_faces base when that one
 * already exceeds it. *held (may be NULL) receives the result's distance, as
 * a share of the diagonal (an upper bound: each vertex is measured to the
 * face it was handed to, not searched over the whole mesh). keep (in->nv
 * bytes, may be NULL): original vertices with keep[v] != 0 are never
 * collapsed away, so they are vertices of the result at their original
 * positions (the encoder's floor at tips, SPEC section 9). in is not
 * modified; *out is overwritten. */
int wss_decimate_bounded(const WssMesh *in, int32_t min_faces, int32_t max_faces,
                         double max_dist, const uint8_t *keep, WssMesh *out, double *held,
                         char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
