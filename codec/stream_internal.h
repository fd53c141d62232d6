/* Private parts shared by the stream formats: the checksum, the base mesh
 * chunk (the same in every version) and each version's entry points, which
 * codec/stream.c dispatches to by the header's version. */
#ifndef WSS_STREAM_INTERNAL_H
#define WSS_STREAM_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "wss_codec.h"

/* Writes one line of what was wrong into err (if any) and returns rc: the
 * stream readers' and writers' way of failing. */
static inline int fail(char *err, size_t errlen, int rc, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static inline int fail(char *err, size_t errlen, int rc, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return rc;
}

/* Little-endian fields of every version's syntax (SPEC sections 8 and 10). */
static inline void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static inline uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline void put_f64(uint8_t *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, sizeof v);
    for (int i = 0; i < 8; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
static inline double get_f64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    double d;
    memcpy(&d, &v, sizeof d);
    return d;
}

/* CRC-32 of ISO 3309 / ITU-T V.42 (zlib's and PNG's), continuing from crc
 * (0 to start). */
uint32_t wss_crc32(uint32_t crc, const uint8_t *p, size_t n);

/* The magic every version's header starts with, and the fields of bytes 4..51
 * that every version shares (SPEC 8.1 and 10.1): version, flags 0, lattice
 * bits, levels, origin, step, quantisation step, base counts. */
#define WSS_STREAM_MAGIC "WSSC"
void wss_header_put_common(uint8_t *h, const WssCoded *c, int version);
/* Reads flags, lattice, levels and quantisation step into in, and the base
 * counts (unchecked) into *nbv, *nbf. */
void wss_header_get_common(const uint8_t *b, WssStreamInfo *in, uint32_t *nbv, uint32_t *nbf);

/* Reads and checks the base mesh chunk at *off (SPEC 8.2) into c, and the
 * vertex and triangle counts of levels 0..in->levels. */
int wss_stream_read_base(const uint8_t *b, size_t len, size_t *off, const WssStreamInfo *in,
                         WssCoded *c, int32_t *nv, int64_t *nf, char *err, size_t errlen);

/* Version 0 (stream_v0.c). */
int wss_stream_write_v0(const WssCoded *c, uint8_t **bytes, size_t *len, char *err, size_t errlen);
int wss_stream_read_v0(const uint8_t *bytes, size_t len, int max_level, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen);
int wss_stream_info_v0(const uint8_t *bytes, size_t len, WssStreamInfo *info, char *err,
                       size_t errlen);
/* Checks a coded mesh and codes its base (in the base coder's order). */
int wss_stream_prepare(const WssCoded *c, uint8_t **base, size_t *base_len, char *err,
                       size_t errlen);

/* Version 1 (stream_v1.c). */
int wss_stream_write_v1(const WssCoded *c, const WssWriteOptions *o, const uint8_t *base,
                        size_t base_len, uint8_t **bytes, size_t *len, char *err, size_t errlen);
int wss_stream_read_v1(const uint8_t *bytes, size_t len, const WssReadOptions *opt, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen);
int wss_v1_parse_header(const uint8_t *b, size_t len, WssStreamInfo *in, char *err, size_t errlen);
int wss_stream_info_v1(const uint8_t *bytes, size_t len, WssStreamInfo *info, WssPacketInfo *packets,
                       int32_t max_packets, char *err, size_t errlen);
int32_t wss_v1_regions(const WssSemiRegular *sr, int32_t size, int32_t *face_region);

/* The progressive base (stream_base.c, SPEC 10.9): header flag, head bytes
 * after the base chunk, and the reader's state. */
#define WSS_FLAG_BASE_REFINE 0x01
/* Border precincts (SPEC 10.3): each region's vertices near another region
 * coded in packets of their own. */
#define WSS_FLAG_BORDER 0x02
/* The levels below the first with border precincts coded whole, as one
 * precinct (SPEC 10.3). */
#define WSS_FLAG_WHOLE 0x04
#define WSS_BASE_HEAD_BYTES 4
#define WSS_MAX_BASE_SHIFT 15
typedef struct WssBaseRefine {
    int shift;           /* K low bits of every base coordinate sent as planes; 0: none */
    int first_layer;     /* layer of plane K-1; plane b is in layer first_layer + K-1-b */
    int32_t nbv;
    size_t packet_bytes; /* bytes of each plane's packet: check and bits */
    int received;        /* planes decoded so far, from K-1 down */
} WssBaseRefine;
size_t wss_base_refine_packet_bytes(int32_t nbv);
/* The base plane layer `layer` carries, or -1. */
int wss_base_refine_layer_plane(const WssBaseRefine *br, int layer);
/* q's coordinates without their `shift` low bits (whole units of the coarse
 * lattice, times 2^WSS_GUARD_BITS as the base coder takes them). */
void wss_base_coarse(const int32_t *q, int32_t nbv, int shift, int32_t *coarse);
void wss_base_refine_head(int shift, int first_layer, uint8_t out[WSS_BASE_HEAD_BYTES]);
/* Plane `plane` of the low bits of q: wss_base_refine_packet_bytes(nbv) bytes. */
void wss_base_refine_packet(const int32_t *q, int32_t nbv, int shift, int plane, uint8_t *out);
/* The writer's layer for plane shift-1 (offset 0: the default rule). */
int wss_base_refine_first_layer(int top, int level_shift, int shift, int nlayers, int offset);
/* After the base chunk at *off: reads the head when the header's flag says
 * so (else br->shift = 0) and turns c's coarse base into whole units. */
int wss_base_refine_begin(const uint8_t *b, size_t len, size_t *off, const WssStreamInfo *in,
                          WssCoded *c, WssBaseRefine *br, char *err, size_t errlen);
/* Before the table of layer `layer`'s section: its base plane, if any, at
 * *off: added into base_q (checked) or skipped (base_q NULL). 1 read or no
 * plane there, 0 the stream ends inside it, or an error. */
int wss_base_refine_layer(const uint8_t *b, size_t len, size_t *off, WssBaseRefine *br, int layer,
                          int32_t *base_q, char *err, size_t errlen);
/* Planes not received: the middle of their interval (midpoint) or 0. */
void wss_base_refine_finish(const WssBaseRefine *br, int32_t nbv, int32_t *base_q, int midpoint);

#endif
