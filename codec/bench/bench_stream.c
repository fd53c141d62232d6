/* Rate and distortion of the embedded stream: a coded mesh (read from a
 * complete stream of either version) is written as version 1 with the given
 * options, and byte prefixes of it are decoded and measured against the
 * original mesh (the project's metric: symmetric RMS, PSNR against the
 * original's diagonal). Prints one JSON object per operating point.
 *   bench_stream ORIGINAL STREAM [--regions N] [--level-shift S]
 *       [--tangent-shift S] [--order quality|level] [--base-layer-offset D] [--no-midpoint]
 *       [--samples N] [--v0] [--no-border] [--regional-coarse] [--write OUT] [--half [--repeat N]
 *       [--whole-synthesis | --restricted-synthesis]] [--layer-ends] B1 B2 ...
 * (byte prefixes; 0 = the whole stream). --layer-ends prints, instead of
 * measuring prefixes, the stream's length up to the end of each quality layer
 * (quality-major streams): a decode stopping there gives the same mesh
 * whatever the payload's coding, so these compare codings of the same
 * coefficients at equal quality. --write saves the version-1 stream;
 * --half prints a connected half of the regions (grown over shared corners
 * from region 0) and checks that decoding it, with its margin, gives the full
 * decode's positions on every face of the half; with --repeat N (and
 * --write) it then times N decodes of all regions and N of the half,
 * alternately, each in a fresh process reading the written stream (thread
 * CPU time of read + synthesis, and what the decode adds to the process's
 * peak resident set), with the medians of its page faults and of the time
 * of each stage, all regions against the half ("stages_ms": [all, half]). */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../../tools/readfile.h"
#include "wss_codec.h"

/* whole_synthesis of the region decodes: -1 the library's default. */
static int g_whole = -1;

/* The stages a decode is timed in: the reader's (WSS_STAGE_*), then the
 * synthesis (wss_reconstruct). */
#define NREAD_STAGES 5
#define NSTAGES (NREAD_STAGES + 1)
static const char *const stage_names[NSTAGES] = {"base", "mesh", "layout", "packets",
                                                 "finish", "synthesis"};

static double thread_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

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

/* One decode of the stream in file (read and synthesis; mask NULL: all
 * regions), run by a fresh process (bench_stream --decode-once) so that each
 * starts from the same clean heap as a one-shot decoder: prints its thread
 * CPU time in ms and its peak resident set before and after the decode in
 * KiB (getrusage: the difference is what the decode added). */
static int decode_once(const char *file, const char *list, int whole)
{
    uint8_t *b;
    size_t len;
    char err[256];
    if (wss_tool_read_file(file, SIZE_MAX, &b, &len, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    uint8_t *mask = NULL;
    int32_t nr = 0;
    if (strcmp(list, "-")) {
        mask = calloc(100000, 1);
        for (const char *p = list; *p;) {
            const long r = strtol(p, (char **)&p, 10);
            if (r >= 0 && r < 100000)
                mask[r] = 1, nr = (int32_t)r + 1 > nr ? (int32_t)r + 1 : nr;
            if (*p == ',')
                p++;
            else
                break;
        }
    }
    struct rusage r0, r1;
    getrusage(RUSAGE_SELF, &r0);
    const double t0 = thread_ms();
    WssReadOptions ro;
    wss_read_default_options(&ro);
    ro.region_mask = mask;
    ro.region_count = nr;
    if (whole >= 0)
        ro.whole_synthesis = whole;
    WssCoded d;
    WssReadStatus st;
    WssSemiRegular *sp = NULL;
    if (wss_stream_read_ex(b, len, &ro, &d, &st, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    const double t1 = thread_ms();
    if (wss_reconstruct(&d, d.levels, 1, &sp, err, sizeof err))
        return fprintf(stderr, "%s\n", err), 1;
    const double t2 = thread_ms();
    getrusage(RUSAGE_SELF, &r1);
    /* ms, peak RSS before and after (KiB), page faults, then the stages:
     * the reader's (WSS_STAGE_*) and the synthesis. */
    printf("%.3f %ld %ld %ld", t2 - t0, r0.ru_maxrss, r1.ru_maxrss, r1.ru_minflt - r0.ru_minflt);
    for (int k = 0; k < NREAD_STAGES; k++)
        printf(" %.3f", st.stage_ms[k]);
    printf(" %.3f\n", t2 - t1);
    wss_sr_free(sp);
    wss_coded_free(&d);
    free(mask);
    free(b);
    return 0;
}

/* Runs decode_once in a fresh process of this program: ms, and the MB the
 * decode added to the peak resident set, its page faults and the ms of each
 * stage; -1 on failure. */
static double fresh_decode(const char *file, const char *list, double *mb, double *faults,
                           double *stage)
{
    char exe[4096], cmd[16384];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return -1.0;
    exe[n] = 0;
    snprintf(cmd, sizeof cmd, "'%s' --decode-once '%s' '%s' %d", exe, file, list, g_whole);
    FILE *p = popen(cmd, "r");
    double ms = -1.0;
    long k0 = 0, k1 = 0, flt = 0;
    if (!p || fscanf(p, "%lf %ld %ld %ld", &ms, &k0, &k1, &flt) != 4)
        ms = -1.0;
    for (int k = 0; k < NSTAGES && p && ms >= 0; k++)
        if (fscanf(p, "%lf", &stage[k]) != 1)
            ms = -1.0;
    if (p)
        pclose(p);
    *mb = (double)(k1 - k0) / 1024.0;
    *faults = (double)flt;
    return ms;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Median, low and high of n values (sorted in place). */
static void spread(double *x, int n, double *med, double *lo, double *hi)
{
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    *med = n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
    *lo = x[0], *hi = x[n - 1];
}

/* Time and memory of decoding all regions against the half, alternately,
 * each in a fresh process reading the stream from file; then the median of
 * each stage and of the page faults. */
static void time_half(const char *file, const uint8_t *take, int32_t nr, int repeat)
{
    double *t[2], *m[2], *f[2], *sg[2][NSTAGES];
    for (int k = 0; k < 2; k++) {
        t[k] = malloc((size_t)repeat * sizeof(double)), m[k] = malloc((size_t)repeat * sizeof(double));
        f[k] = malloc((size_t)repeat * sizeof(double));
        for (int i = 0; i < NSTAGES; i++)
            sg[k][i] = malloc((size_t)repeat * sizeof(double));
    }
    char *list = malloc(8 * (size_t)nr + 2);
    size_t at = 0;
    for (int32_t r = 0; r < nr; r++)
        if (take[r])
            at += (size_t)sprintf(list + at, "%s%d", at ? "," : "", r);
    list[at] = 0;
    const double bmin = 0.0;
    for (int i = 0; i < repeat; i++)
        for (int k = 0; k < 2; k++) {
            double stage[NSTAGES] = {0};
            t[k][i] = fresh_decode(file, k ? list : "-", &m[k][i], &f[k][i], stage);
            for (int s = 0; s < NSTAGES; s++)
                sg[k][s][i] = stage[s];
        }
    free(list);
    double tm[2], tl[2], th[2], mm[2], ml[2], mh[2], fm[2], lo, hi;
    for (int k = 0; k < 2; k++) {
        spread(t[k], repeat, &tm[k], &tl[k], &th[k]);
        spread(m[k], repeat, &mm[k], &ml[k], &mh[k]);
        spread(f[k], repeat, &fm[k], &lo, &hi);
    }
    printf("{\"repeat\": %d, \"baseline_mb\": %.2f, \"all_ms\": %.2f, \"all_ms_range\": [%.2f, %.2f], "
           "\"half_ms\": %.2f, \"half_ms_range\": [%.2f, %.2f], \"all_mb\": %.2f, \"half_mb\": %.2f, "
           "\"time_ratio\": %.3f, \"memory_ratio\": %.3f, \"all_faults\": %.0f, "
           "\"half_faults\": %.0f, \"stages_ms\": {",
           repeat, bmin / 1024.0, tm[0], tl[0], th[0], tm[1], tl[1], th[1], mm[0], mm[1],
           tm[1] / tm[0], mm[1] / mm[0], fm[0], fm[1]);
    for (int s = 0; s < NSTAGES; s++) {
        double a, h;
        spread(sg[0][s], repeat, &a, &lo, &hi);
        spread(sg[1][s], repeat, &h, &lo, &hi);
        printf("%s\"%s\": [%.2f, %.2f]", s ? ", " : "", stage_names[s], a, h);
    }
    printf("}}\n");
    for (int k = 0; k < 2; k++) {
        free(t[k]), free(m[k]), free(f[k]);
        for (int s = 0; s < NSTAGES; s++)
            free(sg[k][s]);
    }
}

/* A connected half of the regions and the check of its decode. */
static int half_regions(const uint8_t *b, size_t len, int repeat, const char *file)
{
    char err[512] = "";
    WssCoded full;
    WssSemiRegular *sf = NULL;
    WssReadStatus st_all;
    if (wss_stream_read_ex(b, len, NULL, &full, &st_all, err, sizeof err) ||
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
    if (g_whole >= 0)
        ro.whole_synthesis = g_whole;
    WssCoded d;
    WssReadStatus st;
    WssSemiRegular *sp = NULL;
    if (wss_stream_read_ex(b, len, &ro, &d, &st, err, sizeof err) ||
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
    int32_t touched = 0, border_only = 0;
    for (int32_t r = 0; r < nr; r++) {
        const int any = d.region_levels[r] || (d.border_levels && d.border_levels[r]);
        touched += any;
        border_only += any && d.border_levels && !d.region_levels[r];
    }
    printf("\", \"asked_faces\": %d, \"base_faces\": %d, \"regions_decoded\": %d, "
           "\"regions_with_packets_decoded\": %d, \"of_them_border_only\": %d, "
           "\"packets_decoded\": %d, \"packets_skipped\": %d, \"packet_bytes_half\": %zu, "
           "\"packet_bytes_all\": %zu, "
           "\"identical_on_asked_faces\": %s}\n",
           asked_faces, full.nbf, decoded_regions, touched, border_only, st.packets_decoded,
           st.packets_skipped, st.packet_bytes, st_all.packet_bytes, same ? "true" : "false");
    fflush(stdout);
    if (repeat > 0 && file)
        time_half(file, take, nr, repeat);
    wss_sr_free(sp);
    wss_sr_free(sf);
    wss_coded_free(&d);
    wss_coded_free(&full);
    free(adj), free(take), free(vr), free(queue);
    return same ? 0 : 1;
}

/* The stream's length up to the end of each layer's section (--layer-ends). */
static int print_layer_ends(const uint8_t *b, size_t len)
{
    char err[256];
    WssStreamInfo info;
    int32_t count = 0, n = 0;
    if (wss_stream_packets(b, len, &info, NULL, 0, &count, err, sizeof err))
        return fprintf(stderr, "packets: %s\n", err), 1;
    WssPacketInfo *pk = malloc(((size_t)count + 1) * sizeof *pk);
    if (!pk || wss_stream_packets(b, len, &info, pk, count, &n, err, sizeof err))
        return fprintf(stderr, "packets: %s\n", err), free(pk), 1;
    size_t end[WSS_MAX_LAYERS] = {0};
    for (int32_t i = 0; i < n; i++)
        if (pk[i].layer >= 0 && pk[i].layer < WSS_MAX_LAYERS &&
            pk[i].offset + pk[i].length > end[pk[i].layer])
            end[pk[i].layer] = pk[i].offset + pk[i].length;
    printf("{\"stream_bytes\": %zu, \"index_bytes\": %zu, \"layer_ends\": [", len,
           info.index_bytes);
    for (int l = 0; l < info.nlayers && l < WSS_MAX_LAYERS; l++)
        printf("%s%zu", l ? ", " : "", end[l]);
    printf("]}\n");
    free(pk);
    return 0;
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
    int ncuts = 0, half = 0, repeat = 0, layer_ends = 0;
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
        else if (!strcmp(a, "--repeat") && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else if (!strcmp(a, "--whole-synthesis"))
            g_whole = 1;
        else if (!strcmp(a, "--restricted-synthesis"))
            g_whole = 0;
        else if (!strcmp(a, "--no-border"))
            wo.border = 0;
        else if (!strcmp(a, "--regional-coarse"))
            wo.whole = 0;
        else if (!strcmp(a, "--layer-ends"))
            layer_ends = 1;
        else if (ncuts < 64)
            cuts[ncuts++] = (size_t)atoll(a);
    }
    if (argc >= 5 && !strcmp(argv[1], "--decode-once"))
        return decode_once(argv[2], argv[3], atoi(argv[4]));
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
        return half_regions(b, len, repeat, write);
    if (layer_ends)
        return print_layer_ends(b, len);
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
