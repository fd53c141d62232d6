/* wss-decode: a WSS stream (or its first bytes, or some of its regions and
 * layers) to a mesh at one level, with the checksum of the decoded level
 * (conformance/SPEC.md, sections 6, 8 and 10). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"
#include "readfile.h"

static const char *const tool = "wss-decode";

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

/* "3,5,7" into mask flags (mask has room for n); 0 on success. */
static int parse_regions(const char *s, uint8_t *mask, long n, long *maxr)
{
    *maxr = -1;
    while (*s) {
        char *end = NULL;
        const long r = strtol(s, &end, 10);
        if (end == s || r < 0 || r >= n || (*end && *end != ','))
            return -1;
        mask[r] = 1;
        *maxr = r > *maxr ? r : *maxr;
        s = *end ? end + 1 : end;
    }
    return *maxr < 0 ? -1 : 0;
}

static void usage(void)
{
    printf("Usage: %s IN.wss -o OUT.{off,obj,ply,stl} [--level L] [--bytes B] [--no-details]\n"
           "                  [--md5] [--limit] [--layer N] [--regions R,R,...] [--no-margin]\n"
           "                  [--no-midpoint] [--all-levels] [--whole-synthesis]\n"
           "                  [--restricted-synthesis] [--all-faces] [--json]\n"
           "Decodes a WSS stream to a mesh.\n\n"
           "  -o OUT         output mesh; the format follows the extension\n"
           "  --level L      the level to decode (default: the finest in the stream)\n"
           "  --bytes B      decode only the first B bytes: their complete packets (version 1:\n"
           "                 every level, to the bit planes received; version 0: whole\n"
           "                 levels); a truncated stream is not an error; version 1 stops\n"
           "                 at the finest level holding a nonzero detail\n"
           "  --no-details   the pure Loop prediction from the base mesh\n"
           "  --md5          print the md5 of the decoded level's binary serialisation\n"
           "  --limit        write Loop limit positions instead of control points\n"
           "  --layer N      decode quality layers 0 to N only (version 1)\n"
           "  --regions LIST decode only these regions (comma-separated numbers, version 1),\n"
           "                 with the margin that makes their faces exact; the mesh written\n"
           "                 holds the faces the decode reproduces exactly\n"
           "  --all-faces    with --regions: write every face (those outside the exact\n"
           "                 part are not the stream's surface)\n"
           "  --no-margin    with --regions: decode the regions listed and nothing else\n"
           "  --whole-synthesis  with --regions: synthesise every base face (the faces\n"
           "                 outside the regions and their margin get Loop's prediction)\n"
           "  --restricted-synthesis  with --regions: synthesise only the faces the listed\n"
           "                 regions need (SPEC 10.7), the others keep zero positions\n"
           "  --all-levels   with --bytes: go on to the finest level with a decoded packet,\n"
           "                 even when its details are all zero (Loop's prediction)\n"
           "  --no-midpoint  bit planes not received count as zero, not as the middle of\n"
           "                 their interval\n"
           "  --json         one JSON object on stdout: level, bytes_used, truncated,\n"
           "                 decode_ms (parse, entropy decoding and synthesis), md5, ...\n"
           "  -h, --help     this text\n",
           tool);
}

/* A region decode reproduces only some base faces exactly (SPEC 10.7); the
 * others hold Loop's prediction or, with the restricted synthesis, positions
 * never computed. The mesh written keeps the exact faces' triangles (level j
 * lists 4^j triangles per base face, SPEC 2) and the vertices they use. */
static int keep_exact_faces(const WssCoded *c, int level, WssMesh *m)
{
    if (!c->face_region || !c->region_decoded)
        return 0;
    int all = 1;
    for (int32_t r = 0; r < c->nregions; r++)
        all &= c->region_decoded[r] != 0;
    if (all)
        return 0;
    uint8_t *ex = malloc((size_t)c->nbf);
    int32_t *map = malloc((size_t)m->nv * sizeof *map);
    if (!ex || !map || wss_region_exact_faces(c, c->region_decoded, ex)) {
        free(ex);
        free(map);
        return -1;
    }
    const int64_t per = (int64_t)1 << (2 * level);
    int32_t nf = 0, nv = 0;
    for (int32_t v = 0; v < m->nv; v++)
        map[v] = -1;
    for (int32_t t = 0; t < m->nf; t++) {
        if (!ex[t / per])
            continue;
        for (int k = 0; k < 3; k++) {
            const int32_t v = m->tri[3 * (int64_t)t + k];
            if (map[v] < 0)
                map[v] = nv++;
            m->tri[3 * (int64_t)nf + k] = map[v];
        }
        nf++;
    }
    /* vertices are numbered in order of first use, so they move out of place */
    double *pos = malloc(((size_t)nv + 1) * 3 * sizeof *pos);
    if (!pos) {
        free(ex);
        free(map);
        return -1;
    }
    for (int32_t v = 0; v < m->nv; v++)
        if (map[v] >= 0)
            memcpy(pos + 3 * (int64_t)map[v], m->pos + 3 * (int64_t)v, 3 * sizeof *pos);
    free(m->pos);
    m->pos = pos;
    m->nv = nv;
    m->nf = nf;
    free(ex);
    free(map);
    return 0;
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    long level = -1, bytes_limit = -1, layer = -1;
    int details = 1, md5 = 0, limit = 0, json = 0, all_faces = 0;
    WssReadOptions ro;
    wss_read_default_options(&ro);
    enum { MAX_REGIONS = 1 << 16 };
    static uint8_t mask[MAX_REGIONS];
    const char *regions = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--level") || !strcmp(a, "--bytes") ||
                   !strcmp(a, "--layer") || !strcmp(a, "--regions")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            if (!strcmp(a, "-o"))
                out = v;
            else if (!strcmp(a, "--level") && wss_tool_parse_long(v, 0, WSS_MAX_LEVELS, &level))
                wss_tool_usage_error(tool, "--level must be a whole number from 0 to %d",
                                     WSS_MAX_LEVELS);
            else if (!strcmp(a, "--bytes") && wss_tool_parse_long(v, 0, 0x7FFFFFFFFFFFFFFFL, &bytes_limit))
                wss_tool_usage_error(tool, "--bytes must be a whole number of bytes");
            else if (!strcmp(a, "--layer") && wss_tool_parse_long(v, 0, WSS_MAX_LAYERS - 1, &layer))
                wss_tool_usage_error(tool, "--layer must be a whole number from 0 to %d",
                                     WSS_MAX_LAYERS - 1);
            else if (!strcmp(a, "--regions"))
                regions = v;
        } else if (!strcmp(a, "--no-details")) {
            details = 0;
        } else if (!strcmp(a, "--md5")) {
            md5 = 1;
        } else if (!strcmp(a, "--limit")) {
            limit = 1;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--all-faces")) {
            all_faces = 1;
        } else if (!strcmp(a, "--no-margin")) {
            ro.margin = 0;
        } else if (!strcmp(a, "--whole-synthesis")) {
            ro.whole_synthesis = 1;
        } else if (!strcmp(a, "--restricted-synthesis")) {
            ro.whole_synthesis = 0;
        } else if (!strcmp(a, "--no-midpoint")) {
            ro.midpoint = 0;
        } else if (!strcmp(a, "--all-levels")) {
            ro.stop_level = 0;
        } else {
            wss_tool_operand(tool, a, &in);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input stream");
    if (!out && !md5 && !json)
        wss_tool_usage_error(tool, "no output (-o OUT, --md5 or --json)");
    long maxr = -1;
    if (regions && parse_regions(regions, mask, MAX_REGIONS, &maxr))
        wss_tool_usage_error(tool, "--regions must be a comma-separated list of region numbers");
    if (regions) {
        ro.region_mask = mask;
        ro.region_count = (int32_t)maxr + 1;
    }
    ro.max_layer = (int)layer;
    ro.max_level = (int)level;

    char err[1024] = "";
    uint8_t *bytes;
    size_t len;
    if (wss_tool_read_file(in, bytes_limit >= 0 ? (size_t)bytes_limit : SIZE_MAX, &bytes, &len, err,
                           sizeof err))
        wss_tool_fail(tool, "%s", err);
    WssCoded c;
    WssReadStatus st;
    const double t0 = now_ms();
    int rc = wss_stream_read_ex(bytes, len, &ro, &c, &st, err, sizeof err);
    const double t1 = now_ms();
    free(bytes);
    if (rc)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    const int truncated = st.truncated;
    if (truncated)
        fprintf(stderr,
                "%s: %s: the stream is truncated after %zu bytes (complete packets up to byte "
                "%zu); it holds levels 0 to %d\n",
                tool, in, len, st.bytes_used, c.levels);
    if (level < 0) {
        level = c.levels;
    } else if (level > c.levels) {
        if (!truncated)
            wss_tool_fail(tool, "%s: level %ld asked, the stream has levels 0 to %d", in, level,
                          c.levels);
        fprintf(stderr, "%s: %s: decoding level %d instead of %ld\n", tool, in, c.levels, level);
        level = c.levels;
    }

    WssSemiRegular *sr = NULL;
    const double t2 = now_ms();
    if ((rc = wss_reconstruct(&c, (int)level, details, &sr, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    const double t3 = now_ms();
    uint8_t digest[16];
    char hex[33];
    wss_sr_md5(sr, (int)level, digest, hex);
    if (json) {
        int32_t nexact = -1;
        if (c.face_region && c.region_decoded) {
            uint8_t *ex = malloc((size_t)c.nbf);
            if (ex && !wss_region_exact_faces(&c, c.region_decoded, ex)) {
                nexact = 0;
                for (int32_t f = 0; f < c.nbf; f++)
                    nexact += ex[f];
            }
            free(ex);
        }
        int32_t ndec = 0;
        for (int32_t r = 0; r < c.nregions; r++)
            ndec += c.region_decoded[r] != 0;
        printf("{\"level\": %ld, \"bytes_used\": %zu, \"bytes_given\": %zu, \"truncated\": %s, "
               "\"decode_ms\": %.3f, \"parse_ms\": %.3f, \"synthesis_ms\": %.3f, "
               "\"version\": %d, \"vertices\": %d, \"faces\": %lld, \"packets_decoded\": %d, "
               "\"layers_complete\": %d, \"regions\": %d, \"regions_decoded\": %d, "
               "\"exact_base_faces\": %d, \"md5\": \"%s\"}\n",
               level, st.bytes_used, len, truncated ? "true" : "false", (t1 - t0) + (t3 - t2),
               t1 - t0, t3 - t2, st.version, sr->nv[level], (long long)sr->nf[level],
               st.packets_decoded, st.layers_complete, c.nregions, ndec, nexact, hex);
    } else if (md5) {
        printf("%s\n", hex);
    }
    if (out) {
        WssMesh o = {0};
        if ((rc = wss_sr_to_mesh(sr, &c.lattice, (int)level, limit, &o)) != 0)
            wss_tool_fail(tool, "%s: %s", in, wss_strerror(rc));
        if (!all_faces && keep_exact_faces(&c, (int)level, &o))
            wss_tool_fail(tool, "%s: out of memory", in);
        if ((rc = wss_mesh_write(out, &o, err, sizeof err)) != 0)
            wss_tool_fail(tool, "%s", err[0] ? err : wss_strerror(rc));
        wss_mesh_free(&o);
    }
    fprintf(stderr, "%s: %s: level %ld, %d vertices, %lld faces%s\n", tool, in, level,
            sr->nv[level], (long long)sr->nf[level], details ? "" : " (no details)");
    wss_sr_free(sr);
    wss_coded_free(&c);
    return 0;
}
