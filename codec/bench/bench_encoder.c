/* Benchmark of the encoder front end on real meshes: fidelity of the decoded
 * levels 4 and 5 from a 500-face base (the project's metric: Metro-style
 * symmetric RMS, PSNR against the original's diagonal), flipped triangles in
 * the decoded output, bytes of the v0 stream, and encoding time (CPU and
 * wall). A flipped triangle faces away from the original's normal at the
 * closest point of its centroid. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/testdata.h"
#include "surface.h"
#include "wss_codec.h"

/* Decodes level `level` of a stream and measures it against the original. */
static void measure(const WssMesh *orig, const WssSurface *surf, const uint8_t *bytes, size_t len,
                    int level, double *psnr, int64_t *flips)
{
    char err[512];
    WssCoded c;
    int truncated;
    WssSemiRegular *sr = NULL;
    WssMesh out = {0};
    *psnr = NAN, *flips = -1;
    if (wss_stream_read(bytes, len, &c, &truncated, err, sizeof err))
        return;
    if (!wss_reconstruct(&c, level, 1, &sr, err, sizeof err) &&
        !wss_sr_to_mesh(sr, &c.lattice, level, 0, &out)) {
        WssDistance d;
        if (!wss_distance(orig, &out, 0, &d, err, sizeof err))
            *psnr = d.psnr;
        *flips = wss_surface_count_flipped(surf, &out);
    }
    wss_mesh_free(&out);
    wss_sr_free(sr);
    wss_coded_free(&c);
}

int main(int argc, char **argv)
{
    static const char *const names[] = {"bunny00", "elephant", "cow", "homer",
                                        "fandisk", "knot1", "mushroom", "bones"};
    const int base_faces = argc > 1 ? atoi(argv[1]) : 500;
    int ran = 0;
    printf("| mesh | faces | base | L4 PSNR dB | L4 flipped | L4 bytes | L4 encode CPU s | L5 PSNR dB "
           "| L5 flipped | L5 bytes | L5 encode CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char file[64], path[4096], err[512];
        /* Further arguments: only the meshes named. */
        int named = argc <= 2;
        for (int a = 2; a < argc && !named; a++)
            named = !strcmp(argv[a], names[i]);
        if (!named)
            continue;
        snprintf(file, sizeof file, "%s.off", names[i]);
        if (wss_testdata_mesh(file, path, sizeof path) != 0)
            continue;
        WssMesh m = {0};
        WssSurface *surf = NULL;
        if (wss_mesh_read(path, &m, err, sizeof err) || wss_surface_create(&m, &surf)) {
            fprintf(stderr, "bench_encoder: %s\n", err);
            return 1;
        }
        printf("| %s | %d |", names[i], m.nf);
        for (int L = 4; L <= 5; L++) {
            WssEncodeSettings s;
            wss_encode_default_settings(&s);
            s.base_faces = base_faces;
            s.levels = L;
            WssCoded c;
            WssEncodeStats st;
            uint8_t *bytes = NULL;
            size_t len = 0;
            if (wss_encode(&m, &s, &c, &st, err, sizeof err) ||
                wss_stream_write(&c, &bytes, &len, err, sizeof err)) {
                printf(" failed: %s |", err);
                continue;
            }
            double psnr;
            int64_t flips;
            measure(&m, surf, bytes, len, L, &psnr, &flips);
            if (L == 4)
                printf(" %d |", st.base_faces);
            printf(" %.2f | %lld | %zu | %.2f |", psnr, (long long)flips, len, st.cpu_seconds);
            fflush(stdout);
            free(bytes);
            wss_coded_free(&c);
        }
        printf("\n");
        ran++;
        wss_surface_free(surf);
        wss_mesh_free(&m);
    }
    if (!ran) {
        printf("bench_encoder: no test meshes found (tools/fetch-meshes.sh): skipped\n");
        return WSS_TEST_SKIP;
    }
    return 0;
}
