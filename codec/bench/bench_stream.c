/* Rate and distortion of the embedded stream: a coded mesh (read from a
 * complete stream of either version) is written as version 1 with the given
 * options, and byte prefixes of it are decoded and measured against the
 * original mesh (the project's metric: symmetric RMS, PSNR against the
 * original's diagonal). Prints one JSON object per operating point.
 *   bench_stream ORIGINAL STREAM [--regions N] [--level-shift S]
 *       [--tangent-shift S] [--order quality|level] [--no-midpoint]
 *       [--samples N] [--v0] B1 B2 ... (byte prefixes; 0 = the whole stream) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/readfile.h"
#include "wss_codec.h"

static double psnr_of(const WssMesh *orig, const uint8_t *b, size_t len, int midpoint,
                      int64_t samples, int *level, size_t *used)
{
    char err[512];
    WssCoded c;
    WssReadStatus st;
    WssReadOptions ro;
    wss_read_default_options(&ro);
    ro.midpoint = midpoint;
    WssSemiRegular *sr = NULL;
    WssMesh out = {0};
    double psnr = NAN;
    if (wss_stream_read_ex(b, len, &ro, &c, &st, err, sizeof err)) {
        fprintf(stderr, "read: %s\n", err);
        return NAN;
    }
    *level = c.levels;
    *used = st.bytes_used;
    if (!wss_reconstruct(&c, c.levels, 1, &sr, err, sizeof err) &&
        !wss_sr_to_mesh(sr, &c.lattice, c.levels, 0, &out)) {
        WssDistance d;
        if (!wss_distance(orig, &out, samples, &d, err, sizeof err))
            psnr = d.psnr;
    }
    wss_mesh_free(&out);
    wss_sr_free(sr);
    wss_coded_free(&c);
    return psnr;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_stream ORIGINAL STREAM [options] B...\n");
        return 2;
    }
    WssWriteOptions wo;
    wss_write_default_options(&wo);
    int midpoint = 1;
    int64_t samples = 300000;
    size_t cuts[64];
    int ncuts = 0;
    for (int i = 3; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--regions") && i + 1 < argc)
            wo.regions = atoi(argv[++i]);
        else if (!strcmp(a, "--level-shift") && i + 1 < argc)
            wo.level_shift = atoi(argv[++i]);
        else if (!strcmp(a, "--tangent-shift") && i + 1 < argc)
            wo.tangent_shift = atoi(argv[++i]);
        else if (!strcmp(a, "--order") && i + 1 < argc)
            wo.order = !strcmp(argv[++i], "level") ? WSS_ORDER_LEVEL : WSS_ORDER_QUALITY;
        else if (!strcmp(a, "--samples") && i + 1 < argc)
            samples = atoll(argv[++i]);
        else if (!strcmp(a, "--no-midpoint"))
            midpoint = 0;
        else if (!strcmp(a, "--v0"))
            wo.version = 0;
        else if (ncuts < 64)
            cuts[ncuts++] = (size_t)atoll(a);
    }
    char err[512] = "";
    WssMesh orig = {0};
    if (wss_mesh_read(argv[1], &orig, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    uint8_t *in;
    size_t inlen;
    if (wss_tool_read_file(argv[2], SIZE_MAX, &in, &inlen, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    WssCoded c;
    int truncated;
    if (wss_stream_read(in, inlen, &c, &truncated, err, sizeof err) || truncated)
        return fprintf(stderr, "%s: %s\n", argv[2], err[0] ? err : "truncated"), 1;
    free(in);
    uint8_t *b = NULL;
    size_t len = 0;
    if (wss_stream_write_ex(&c, &wo, &b, &len, err, sizeof err))
        return fprintf(stderr, "write: %s\n", err), 1;
    WssStreamInfo info;
    wss_stream_info(b, len, &info, err, sizeof err);
    if (!ncuts)
        cuts[ncuts++] = 0;
    for (int k = 0; k < ncuts; k++) {
        const size_t n = cuts[k] == 0 || cuts[k] > len ? len : cuts[k];
        int level = 0;
        size_t used = 0;
        const double p = psnr_of(&orig, b, n, midpoint, samples, &level, &used);
        printf("{\"version\": %d, \"regions\": %d, \"level_shift\": %d, \"tangent_shift\": %d, "
               "\"order\": %d, \"midpoint\": %d, \"stream_bytes\": %zu, \"index_bytes\": %zu, "
               "\"bytes\": %zu, \"used\": %zu, \"level\": %d, \"psnr\": %.3f}\n",
               info.version, info.nregions, wo.level_shift, wo.tangent_shift, wo.order, midpoint,
               len, info.index_bytes, n, used, level, p);
        fflush(stdout);
    }
    free(b);
    wss_coded_free(&c);
    wss_mesh_free(&orig);
    return 0;
}
