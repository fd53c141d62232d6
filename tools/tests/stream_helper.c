/* Test helper of the tool tests: builds a v0 stream from a procedural shape
 * straight through the library (base through Draco, deterministic pseudo-
 * random coefficients), and prints the md5 that wss_reconstruct gives for a
 * stream, so the tools' output can be held against the library's.
 *   stream_helper make SHAPE FACES LEVELS OUT.wss
 *   stream_helper md5 IN.wss LEVEL DETAILS(0|1) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "readfile.h"
#include "wss_codec.h"

static int make(const char *shape, int faces, int levels, const char *out)
{
    char err[512] = "";
    WssMesh m = {0};
    WssCoded c;
    memset(&c, 0, sizeof c);
    const int s = wss_shape_from_name(shape);
    if (s < 0 || wss_shape_make((WssShape)s, faces, &m) || wss_lattice_fit(&m, 16, &c.lattice))
        return fprintf(stderr, "bad shape %s\n", shape), 1;
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    for (int32_t v = 0; v < m.nv; v++)
        wss_lattice_quantise(&c.lattice, m.pos + 3 * (size_t)v, q + 3 * (size_t)v);
    uint8_t *b = NULL;
    size_t len = 0;
    int rc = wss_base_encode(q, m.nv, m.tri, m.nf, &b, &len, err, sizeof err);
    if (!rc)
        rc = wss_base_decode(b, len, &c.base_q, &c.nbv, &c.base_tri, &c.nbf, err, sizeof err);
    free(b);
    free(q);
    WssSemiRegular *sr = NULL;
    if (!rc)
        rc = wss_sr_create(c.base_tri, c.nbf, c.nbv, levels, &sr, err, sizeof err);
    if (rc == WSS_ERR_UNSUPPORTED)
        return fprintf(stderr, "%s\n", err), 77;
    if (rc)
        return fprintf(stderr, "%s\n", err), 1;
    c.levels = levels;
    c.quant_step = 64;
    uint64_t r = 1;
    for (int j = 1; j <= levels; j++) {
        const size_t n = 3 * (size_t)sr->nv[j];
        c.coeff[j] = malloc(n * sizeof(int32_t));
        for (size_t i = 0; i < n; i++) {
            r = r * 6364136223846793005ull + 1442695040888963407ull;
            const int v = (int)((r >> 40) % 7) - 3;
            c.coeff[j][i] = (r >> 33) % 3 ? 0 : v * (64 >> j);
        }
    }
    wss_sr_free(sr);
    WssWriteOptions wo;
    wss_write_default_options(&wo);
    wo.version = 0;
    rc = wss_stream_write_ex(&c, &wo, &b, &len, err, sizeof err);
    wss_coded_free(&c);
    wss_mesh_free(&m);
    if (rc)
        return fprintf(stderr, "%s\n", err), 1;
    FILE *f = fopen(out, "wb");
    if (!f || fwrite(b, 1, len, f) != len || fclose(f))
        return fprintf(stderr, "cannot write %s\n", out), 1;
    free(b);
    return 0;
}

static int md5(const char *in, int level, int details)
{
    char err[512] = "";
    uint8_t *b;
    size_t len;
    if (wss_tool_read_file(in, SIZE_MAX, &b, &len, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    WssCoded c;
    int truncated;
    WssSemiRegular *sr = NULL;
    int rc = wss_stream_read(b, len, &c, &truncated, err, sizeof err);
    free(b);
    if (!rc)
        rc = wss_reconstruct(&c, level, details, &sr, err, sizeof err);
    if (rc)
        return fprintf(stderr, "%s\n", err), 1;
    uint8_t digest[16];
    char hex[33];
    wss_sr_md5(sr, level, digest, hex);
    printf("%s\n", hex);
    wss_sr_free(sr);
    wss_coded_free(&c);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 6 && !strcmp(argv[1], "make"))
        return make(argv[2], atoi(argv[3]), atoi(argv[4]), argv[5]);
    if (argc == 5 && !strcmp(argv[1], "md5"))
        return md5(argv[2], atoi(argv[3]), atoi(argv[4]));
    fprintf(stderr, "usage: stream_helper make SHAPE FACES LEVELS OUT | md5 IN LEVEL DETAILS\n");
    return 2;
}
