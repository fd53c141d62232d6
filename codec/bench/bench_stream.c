/* Rate and distortion of the embedded stream: a coded mesh (read from a
 * complete stream of either version) is written as version 1 with the given
 * options, and byte prefixes of it are decoded and measured against the
 * original mesh (the project's metric: symmetric RMS, PSNR against the
 * original's diagonal). Prints one JSON object per operating point.
 *   bench_stream ORIGINAL STREAM [--regions N] [--level-shift S]
 *       [--tangent-shift S] [--order quality|level] [--base-layer-offset D] [--no-midpoint]
 *       [--samples N] [--v0] [--write OUT] [--half] B1 B2 ...
 * (byte prefixes; 0 = the whole stream). --write saves the version-1 stream;
 * --half prints a connected half of the regions (grown over shared corners
 * from region 0) and checks that decoding it, with its margin, gives the full
 * decode's positions on every face of the half. */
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

/* A connected half of the regions and the check of its decode. */
static int half_regions(const uint8_t *b, size_t len)
{
    char err[512] = "";
    WssCoded full;
    WssSemiRegular *sf = NULL;
    if (wss_stream_read_ex(b, len, NULL, &full, NULL, err, sizeof err) ||
        wss_reconstruct(&full, full.levels, 1, &sf, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    const int32_t nr = full.nregions;
    uint8_t *adj = calloc((size_t)nr * (size_t)nr, 1), *take = calloc((size_t)nr, 1);
    int32_t *vr = malloc((size_t)full.nbv * sizeof *vr);
    /* Regions meeting at a base vertex are neighbours. */
    for (int pass = 0; pass < 2; pass++)
        for (int32_t v = 0; v < full.nbv; v++)
            vr[v] = -1;
    for (int32_t f = 0; f < full.nbf; f++)
        for (int k = 0; k < 3; k++) {
            const int32_t v = full.base_tri[3 * f + k], r = full.face_region[f];
            if (vr[v] >= 0) {
                adj[(size_t)vr[v] * (size_t)nr + (size_t)r] = 1;
                adj[(size_t)r * (size_t)nr + (size_t)vr[v]] = 1;
            }
            vr[v] = r;
        }
    int32_t faces = 0, *queue = malloc((size_t)nr * sizeof *queue), head = 0, tail = 0;
    queue[tail++] = 0;
    take[0] = 1;
    while (head < tail && 2 * faces < full.nbf) {
        const int32_t r = queue[head++];
        for (int32_t f = 0; f < full.nbf; f++)
            faces += full.face_region[f] == r;
        for (int32_t s = 0; s < nr && 2 * faces < full.nbf; s++)
            if (adj[(size_t)r * (size_t)nr + (size_t)s] && !take[s]) {
                take[s] = 1;
                queue[tail++] = s;
            }
    }
    /* Regions queued but not reached stay out: the half is what was grown. */
    for (int32_t i = head; i < tail; i++)
        take[queue[i]] = 0;
    WssReadOptions ro;
    wss_read_default_options(&ro);
    ro.region_mask = take;
    ro.region_count = nr;
    WssCoded d;
    WssSemiRegular *sp = NULL;
    if (wss_stream_read_ex(b, len, &ro, &d, NULL, err, sizeof err) ||
        wss_reconstruct(&d, d.levels, 1, &sp, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    int same = 1;
    int32_t asked_faces = 0, decoded_regions = 0;
    for (int32_t r = 0; r < nr; r++)
        decoded_regions += d.region_decoded[r] != 0;
    for (int32_t t = 0; t < full.nbf; t++) {
        if (!take[full.face_region[t]])
            continue;
        asked_faces++;
        for (int j = 0; j <= d.levels; j++) {
            const int32_t n = 1 << j;
            for (int32_t v = 0; v <= n; v++)
                for (int32_t u = 0; u + v <= n; u++) {
                    const int32_t id = wss_sr_vertex(sf, j, t, u, v);
                    same &= !memcmp(sf->pos[j] + 3 * (size_t)id, sp->pos[j] + 3 * (size_t)id, 12);
                }
        }
    }
    printf("{\"regions\": %d, \"asked\": \"", nr);
    int first = 1;
    for (int32_t r = 0; r < nr; r++)
        if (take[r])
            printf("%s%d", first ? "" : ",", r), first = 0;
    printf("\", \"asked_faces\": %d, \"base_faces\": %d, \"regions_decoded\": %d, "
           "\"identical_on_asked_faces\": %s}\n",
           asked_faces, full.nbf, decoded_regions, same ? "true" : "false");
    wss_sr_free(sp);
    wss_sr_free(sf);
    wss_coded_free(&d);
    wss_coded_free(&full);
    free(adj), free(take), free(vr), free(queue);
    return same ? 0 : 1;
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
    int ncuts = 0, half = 0;
    const char *write = NULL;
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
        else if (!strcmp(a, "--base-layer-offset") && i + 1 < argc)
            wo.base_layer_offset = atoi(argv[++i]);
        else if (!strcmp(a, "--samples") && i + 1 < argc)
            samples = atoll(argv[++i]);
        else if (!strcmp(a, "--no-midpoint"))
            midpoint = 0;
        else if (!strcmp(a, "--v0"))
            wo.version = 0;
        else if (!strcmp(a, "--write") && i + 1 < argc)
            write = argv[++i];
        else if (!strcmp(a, "--half"))
            half = 1;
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
    if (write) {
        FILE *f = fopen(write, "wb");
        if (!f || fwrite(b, 1, len, f) != len || fclose(f))
            return fprintf(stderr, "cannot write %s\n", write), 1;
    }
    if (half)
        return half_regions(b, len);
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
