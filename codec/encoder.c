/* The encoder pipeline: base mesh by decimation, lossless base coding,
 * semi-regular remeshing level by level and closed-loop wavelet analysis
 * against the decoder's own reconstruction. */
#include <string.h>

#include "wss_codec.h"

void wss_encode_default_settings(WssEncodeSettings *s)
{
    memset(s, 0, sizeof *s);
    s->base_faces = 0;
    s->levels = 4;
    s->bits = 16;
    s->quant = 1.0;
}

int wss_encode(const WssMesh *in, const WssEncodeSettings *s, WssCoded *out, WssEncodeStats *stats,
               char *err, size_t errlen)
{
    (void)in, (void)s, (void)out, (void)stats, (void)err, (void)errlen;
    return WSS_ERR_UNSUPPORTED;
}
