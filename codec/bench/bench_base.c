/* The base mesh's error curve on the real meshes: for a ladder of face
 * targets, the decimated base's distance to the original (the project's
 * metric: symmetric RMS as PSNR over the diagonal, and the sampled Hausdorff
 * distance as a fraction of the diagonal), and the base that the encoder's
 * default picks (wss_decimate_bounded). The figures behind the default base
 * size rule of SPEC section 9. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../tools/testdata.h"
#include "decimate.h"
#include "wss_codec.h"

static double cpu_now(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static void report(const char *what, const WssMesh *m, const WssMesh *base, double held, double secs)
{
    char err[512];
    WssDistance d;
    if (wss_distance(m, base, 200000, &d, err, sizeof err)) {
        printf("| %s | failed: %s |\n", what, err);
        return;
    }
    printf(" %s: %d f, %.2f dB, H %.4f", what, base->nf, d.psnr, d.hausdorff / d.diag);
    if (held > 0.0)
        printf(" (bound %.4f)", held);
    printf(", %.2f s |", secs);
    fflush(stdout);
}

int main(int argc, char **argv)
{
    static const char *const names[] = {"bunny00", "elephant", "cow", "homer",
                                        "fandisk", "knot1", "mushroom", "bones"};
    static const int32_t targets[] = {200, 500, 1000, 2000};
    /* argv[1]: the bound of the bounded base (fraction of the diagonal). */
    const double bound = argc > 1 ? atof(argv[1]) : 1.0 / 64.0;
    int ran = 0;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char file[64], path[4096], err[512];
        snprintf(file, sizeof file, "%s.off", names[i]);
        if (wss_testdata_mesh(file, path, sizeof path) != 0)
            continue;
        WssMesh m = {0};
        if (wss_mesh_read(path, &m, err, sizeof err)) {
            fprintf(stderr, "bench_base: %s\n", err);
            return 1;
        }
        printf("| %s | %d |", names[i], m.nf);
        for (size_t t = 0; t < sizeof targets / sizeof targets[0]; t++) {
            WssMesh base = {0};
            char what[32];
            snprintf(what, sizeof what, "%d", targets[t]);
            const double t0 = cpu_now();
            if (wss_decimate(&m, targets[t], &base, err, sizeof err) == 0)
                report(what, &m, &base, 0.0, cpu_now() - t0);
            wss_mesh_free(&base);
        }
        WssMesh base = {0};
        double held = 0.0;
        const double t0 = cpu_now();
        /* the encoder's default ceiling: a quarter of the faces, within 200..2000 */
        const int32_t ceiling = m.nf / 4 < 200 ? 200 : m.nf / 4 > 2000 ? 2000 : m.nf / 4;
        if (wss_decimate_bounded(&m, 200, ceiling, bound, NULL, &base, &held, err, sizeof err) == 0)
            report("bounded", &m, &base, held, cpu_now() - t0);
        wss_mesh_free(&base);
        printf("\n");
        ran++;
        wss_mesh_free(&m);
    }
    if (!ran) {
        printf("bench_base: no test meshes found (tools/fetch-meshes.sh): skipped\n");
        return WSS_TEST_SKIP;
    }
    return 0;
}
