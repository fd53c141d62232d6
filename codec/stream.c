/* The stream's public entry points: writing with options (version 1 by
 * default, version 0 on request) and reading either version by its header
 * (conformance/SPEC.md, sections 8 and 10). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream_internal.h"

void wss_header_put_common(uint8_t *h, const WssCoded *c, int version)
{
    memcpy(h, WSS_STREAM_MAGIC, 4);
    h[4] = (uint8_t)version;
    h[5] = 0; /* flags */
    h[6] = (uint8_t)c->lattice.bits;
    h[7] = (uint8_t)c->levels;
    for (int k = 0; k < 3; k++)
        put_f64(h + 8 + 8 * k, c->lattice.origin[k]);
    put_f64(h + 32, c->lattice.step);
    put32(h + 40, (uint32_t)c->quant_step);
    put32(h + 44, (uint32_t)c->nbv);
    put32(h + 48, (uint32_t)c->nbf);
}

void wss_header_get_common(const uint8_t *b, WssStreamInfo *in, uint32_t *nbv, uint32_t *nbf)
{
    in->flags = b[5];
    in->lattice.bits = b[6];
    in->levels = b[7];
    for (int k = 0; k < 3; k++)
        in->lattice.origin[k] = get_f64(b + 8 + 8 * k);
    in->lattice.step = get_f64(b + 32);
    in->quant_step = (int32_t)get32(b + 40);
    *nbv = get32(b + 44);
    *nbf = get32(b + 48);
}

int wss_stream_write_ex(const WssCoded *c, const WssWriteOptions *o, uint8_t **bytes, size_t *len,
                        char *err, size_t errlen)
{
    if (!c || !bytes || !len)
        return WSS_ERR_INVAL;
    *bytes = NULL;
    *len = 0;
    WssWriteOptions def;
    if (!o) {
        wss_write_default_options(&def);
        o = &def;
    }
    if (o->version == 0)
        return wss_stream_write_v0(c, bytes, len, err, errlen);
    if (o->version != 1) {
        if (err && errlen)
            snprintf(err, errlen, "stream version %d cannot be written", o->version);
        return WSS_ERR_INVAL;
    }
    uint8_t *base = NULL;
    size_t base_len = 0;
    int rc = wss_stream_prepare(c, &base, &base_len, err, errlen);
    if (!rc)
        rc = wss_stream_write_v1(c, o, base, base_len, bytes, len, err, errlen);
    free(base);
    return rc;
}

int wss_stream_write(const WssCoded *c, uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    return wss_stream_write_ex(c, NULL, bytes, len, err, errlen);
}

/* The magic and version byte, common to every version. */
static int stream_version(const uint8_t *b, size_t len, char *err, size_t errlen)
{
    const char *why = NULL;
    if (len == 0)
        why = "the stream is empty";
    else if (memcmp(b, "WSSC", len < 4 ? len : 4) != 0)
        why = "not a WSS stream (bad magic)";
    else if (len < 5)
        why = "the stream ends inside its header";
    else if (b[4] > 1) {
        if (err && errlen)
            snprintf(err, errlen, "stream version %d is not supported (this decoder reads 0 and 1)",
                     b[4]);
        return WSS_ERR_CORRUPT;
    }
    if (why) {
        if (err && errlen)
            snprintf(err, errlen, "%s", why);
        return WSS_ERR_CORRUPT;
    }
    return b[4];
}

int wss_stream_read_ex(const uint8_t *bytes, size_t len, const WssReadOptions *opt, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen)
{
    if (!c || (!bytes && len))
        return WSS_ERR_INVAL;
    memset(c, 0, sizeof *c);
    WssReadStatus local;
    if (!st)
        st = &local;
    memset(st, 0, sizeof *st);
    if (err && errlen)
        err[0] = '\0';
    WssReadOptions def;
    if (!opt) {
        wss_read_default_options(&def);
        opt = &def;
    }
    int rc = stream_version(bytes, len, err, errlen);
    if (rc < 0)
        return rc;
    st->version = rc;
    rc = rc == 0 ? wss_stream_read_v0(bytes, len, opt->max_level, c, st, err, errlen)
                 : wss_stream_read_v1(bytes, len, opt, c, st, err, errlen);
    if (rc) {
        wss_coded_free(c);
        const int version = st->version;
        memset(st, 0, sizeof *st);
        st->version = version;
    }
    return rc;
}

int wss_stream_read(const uint8_t *bytes, size_t len, WssCoded *c, int *truncated, char *err,
                    size_t errlen)
{
    if (!truncated)
        return WSS_ERR_INVAL;
    WssReadStatus st;
    const int rc = wss_stream_read_ex(bytes, len, NULL, c, &st, err, errlen);
    *truncated = rc ? 0 : st.truncated;
    return rc;
}

int wss_stream_info(const uint8_t *bytes, size_t len, WssStreamInfo *info, char *err, size_t errlen)
{
    if (!info || (!bytes && len))
        return WSS_ERR_INVAL;
    memset(info, 0, sizeof *info);
    info->total_bytes = len;
    int rc = stream_version(bytes, len, err, errlen);
    if (rc < 0)
        return rc;
    if (rc == 0)
        return wss_stream_info_v0(bytes, len, info, err, errlen);
    int32_t count = 0;
    return wss_stream_packets(bytes, len, info, NULL, 0, &count, err, errlen);
}
