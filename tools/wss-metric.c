/* wss-metric: the project's distance between two surfaces (Metro's symmetric
 * RMS and Hausdorff distances, through wss_distance). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"

static const char *const tool = "wss-metric";

static void usage(void)
{
    printf("Usage: %s A B [--samples N] [--json]\n"
           "Measures the distance between two surfaces: area-uniform samples on each,\n"
           "exact closest points on the other (Metro, Cignoni et al. 1998).\n\n"
           "  A, B          OFF, OBJ, PLY or STL meshes, or shape:NAME[:FACES]; A is the\n"
           "                reference whose bounding-box diagonal scales the PSNR\n"
           "  --samples N   samples on each surface (default: 1000000 or 10 per face of\n"
           "                the larger mesh, whichever is more)\n"
           "  --json        one JSON object on stdout (psnr is null when rms is 0)\n"
           "  -h, --help    this text\n\n"
           "Prints rms_ab and rms_ba (RMS of the distances from samples of A to B and\n"
           "of B to A), rms (the larger), hausdorff (largest distance either way), mean\n"
           "(mean of the two one-sided means), diag (A's bounding-box diagonal) and\n"
           "psnr = 20 log10(diag / rms) in dB, all distances in the meshes' units.\n",
           tool);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *in[2] = {NULL, NULL};
    long samples = 0;
    int json = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--samples")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "--samples needs a value");
            if (wss_tool_parse_long(argv[++i], 1, 2000000000L, &samples))
                wss_tool_usage_error(tool, "--samples must be a whole number from 1 to 2000000000");
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (a[0] == '-' && a[1]) {
            wss_tool_usage_error(tool, "unknown option %s", a);
        } else if (!in[0]) {
            in[0] = a;
        } else if (!in[1]) {
            in[1] = a;
        } else {
            wss_tool_usage_error(tool, "more than two inputs (%s, %s and %s)", in[0], in[1], a);
        }
    }
    if (!in[1])
        wss_tool_usage_error(tool, "two meshes are needed");

    WssMesh m[2] = {{0, 0, NULL, NULL}, {0, 0, NULL, NULL}};
    char err[512] = "";
    for (int k = 0; k < 2; k++) {
        if (wss_tool_load_mesh(in[k], &m[k], err, sizeof err) != 0) {
            wss_mesh_free(&m[0]);
            wss_tool_fail(tool, "%s", err);
        }
    }
    WssDistance d;
    double t0 = now();
    int rc = wss_distance(&m[0], &m[1], samples, &d, err, sizeof err);
    double secs = now() - t0;
    wss_mesh_free(&m[0]);
    wss_mesh_free(&m[1]);
    if (rc == WSS_ERR_UNSUPPORTED)
        wss_tool_fail(tool, "%s", err);
    if (rc)
        wss_tool_fail(tool, "%s vs %s: %s", in[0], in[1], err[0] ? err : wss_strerror(rc));

    if (json) {
        printf("{\"a\": \"");
        for (int k = 0; k < 2; k++) {
            /* file names need only quotes and backslashes escaped here */
            for (const char *c = in[k]; *c; c++) {
                if (*c == '"' || *c == '\\')
                    putchar('\\');
                if ((unsigned char)*c >= 0x20)
                    putchar(*c);
            }
            printf(k == 0 ? "\", \"b\": \"" : "\", ");
        }
        printf("\"rms_ab\": %.9g, \"rms_ba\": %.9g, \"rms\": %.9g, \"hausdorff\": %.9g, "
               "\"mean\": %.9g, \"diag\": %.9g, ",
               d.rms_ab, d.rms_ba, d.rms, d.hausdorff, d.mean, d.diag);
        if (isfinite(d.psnr))
            printf("\"psnr\": %.6f, ", d.psnr);
        else
            printf("\"psnr\": null, ");
        printf("\"samples_a\": %lld, \"samples_b\": %lld, \"seconds\": %.3f}\n",
               (long long)d.samples_a, (long long)d.samples_b, secs);
    } else {
        printf("rms_ab     %.9g\n", d.rms_ab);
        printf("rms_ba     %.9g\n", d.rms_ba);
        printf("rms        %.9g\n", d.rms);
        printf("hausdorff  %.9g\n", d.hausdorff);
        printf("mean       %.9g\n", d.mean);
        printf("diag       %.9g\n", d.diag);
        printf("psnr       %.6f\n", d.psnr);
        fprintf(stderr, "%s: %lld + %lld samples in %.3f s\n", tool, (long long)d.samples_a,
                (long long)d.samples_b, secs);
    }
    return 0;
}
