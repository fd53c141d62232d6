/* The Draco side of the rate-distortion benchmark (bench_rd.c): whole meshes
 * coded by Google's Draco library the way its draco_encoder tool codes them,
 * so that the two codecs are compared in one process with one clock. */
#ifndef WSS_RD_DRACO_H
#define WSS_RD_DRACO_H

#include <stddef.h>
#include <stdint.h>

#include "wss_codec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Encodes m's positions (as 32-bit floats, like a mesh file read by the
 * tool) and triangles with `draco_encoder -qp qp -cl cl`: position
 * quantisation of qp bits and speed 10 - cl for encoding and decoding.
 * *bytes is malloc'ed (caller frees). 0 or a WSS_ERR_* code with err set. */
int rd_draco_encode(const WssMesh *m, int qp, int cl, uint8_t **bytes, size_t *len, char *err,
                    size_t errlen);

/* Decodes bytes into *out (caller frees with wss_mesh_free). */
int rd_draco_decode(const uint8_t *bytes, size_t len, WssMesh *out, char *err, size_t errlen);

/* Decodes bytes once and returns the time of Decoder::DecodeMeshFromBuffer
 * alone, in milliseconds (the decoded mesh is freed outside the timed
 * span): the calling thread's CPU time if thread_clock, else wall time;
 * negative when decoding fails. */
double rd_draco_decode_ms(const uint8_t *bytes, size_t len, int thread_clock);

#ifdef __cplusplus
}
#endif

#endif /* WSS_RD_DRACO_H */
