/* wss-info: what a WSS stream holds: header fields, the parts and their
 * sizes and checksums, vertices and faces per level, and whether the whole
 * stream decodes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "readfile.h"

static const char *const tool = "wss-info";

static void usage(void)
{
    printf("Usage: %s IN.wss [--json] [--packets]\n"
           "Prints the header, levels, part sizes and checksum state of a WSS stream; for the\n"
           "embedded stream (version 1) also its regions, quality layers and packets.\n\n"
           "  --json       one JSON object on stdout\n"
           "  --packets    the table of every packet: level, layer, region, offset, bytes\n"
           "  -h, --help   this text\n",
           tool);
}

static const char *crc_word(int state)
{
    return state > 0 ? "ok" : state == 0 ? "MISMATCH" : "absent";
}

int main(int argc, char **argv)
{
    const char *in = NULL;
    int json = 0, list = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--packets")) {
            list = 1;
        } else {
            wss_tool_operand(tool, a, &in);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input stream");

    char err[1024] = "";
    uint8_t *bytes;
    size_t len;
    if (wss_tool_read_file(in, SIZE_MAX, &bytes, &len, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    WssStreamInfo info;
    int rc = wss_stream_info(bytes, len, &info, err, sizeof err);
    if (rc) {
        free(bytes);
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    }
    WssPacketInfo *packets = NULL;
    int32_t npackets = 0;
    size_t *region_bytes = NULL;
    if (info.version == 1) {
        int32_t count = 0;
        wss_stream_packets(bytes, len, &info, NULL, 0, &count, err, sizeof err);
        packets = malloc(((size_t)count + 1) * sizeof *packets);
        region_bytes = calloc((size_t)info.nregions + 1, sizeof *region_bytes);
        if (!packets || !region_bytes)
            wss_tool_fail(tool, "%s: out of memory", in);
        wss_stream_packets(bytes, len, &info, packets, count, &npackets, err, sizeof err);
        for (int32_t i = 0; i < npackets; i++)
            if (packets[i].region < info.nregions)
                region_bytes[packets[i].region] += packets[i].length;
    }
    /* The full check: every chunk decoded as a decoder would. */
    WssCoded c;
    int truncated = 0;
    char why[1024] = "";
    const int drc = wss_stream_read(bytes, len, &c, &truncated, why, sizeof why);
    wss_coded_free(&c);
    free(bytes);
    const char *status = drc ? "damaged" : truncated ? "truncated" : "complete";

    const WssLattice *l = &info.lattice;
    if (json) {
        printf("{\"file\": ");
        wss_tool_json_string(in);
        printf(", \"bytes\": %zu, \"version\": %d, \"flags\": %d, \"bits\": %d, "
               "\"origin\": [%.17g, %.17g, %.17g], \"step\": %.17g, \"quant_step\": %d, "
               "\"base_vertices\": %d, \"base_faces\": %d, \"levels\": %d, \"complete_levels\": %d, "
               "\"header_bytes\": %zu, \"trailing_bytes\": %zu, \"status\": \"%s\", \"message\": ",
               len, info.version, info.flags, l->bits, l->origin[0], l->origin[1], l->origin[2],
               l->step, info.quant_step, info.nbv, info.nbf, info.levels, info.complete_levels,
               info.header_bytes, info.trailing_bytes, status);
        wss_tool_json_string(drc ? why : "");
        printf(", \"parts\": [");
        for (int j = 0; j <= info.levels; j++) {
            printf("%s{\"level\": %d, \"bytes\": %zu, \"checksum\": \"%s\"", j ? ", " : "", j,
                   info.part_bytes[j], crc_word(info.part_crc_ok[j]));
            if (info.base_decoded)
                printf(", \"vertices\": %d, \"faces\": %lld", info.nv[j], (long long)info.nf[j]);
            printf("}");
        }
        printf("]");
        if (info.version == 1) {
            printf(", \"order\": \"%s\", \"layers\": %d, \"regions\": %d, \"region_size\": %d, "
                   "\"top_plane\": %d, \"level_shift\": %d, \"tangent_shift\": %d, "
                   "\"index_bytes\": %zu, \"packets\": %d, \"packets_nonempty\": %d, \"layer_bytes\": [",
                   info.order ? "level" : "quality", info.nlayers, info.nregions, info.region_size,
                   info.top_plane, info.level_shift, info.tangent_shift, info.index_bytes,
                   info.packets, info.packets_nonempty);
            for (int l = 0; l < info.nlayers && l < WSS_MAX_LAYERS; l++)
                printf("%s%zu", l ? ", " : "", info.layer_bytes[l]);
            printf("], \"base_shift\": %d, \"base_first_layer\": %d, \"base_refine_bytes\": %zu",
                   info.base_shift, info.base_first_layer, info.base_refine_bytes);
            printf(", \"region_bytes\": [");
            for (int32_t r = 0; r < info.nregions; r++)
                printf("%s%zu", r ? ", " : "", region_bytes[r]);
            printf("]");
            if (list) {
                printf(", \"packet_table\": [");
                for (int32_t i = 0; i < npackets; i++)
                    printf("%s{\"level\": %d, \"layer\": %d, \"region\": %d, \"offset\": %zu, "
                           "\"bytes\": %zu, \"check\": \"%s\"}",
                           i ? ", " : "", packets[i].level, packets[i].layer, packets[i].region,
                           packets[i].offset, packets[i].length, packets[i].check_ok ? "ok" : "MISMATCH");
                printf("]");
            }
        }
        printf("}\n");
    } else {
        printf("%s: WSS stream version %d, %zu bytes, %s\n", in, info.version, len, status);
        if (drc)
            printf("  problem: %s\n", why);
        printf("  lattice: %d bits, origin (%.9g, %.9g, %.9g), step %.9g\n", l->bits, l->origin[0],
               l->origin[1], l->origin[2], l->step);
        printf("  quantisation step: %d (1/%d lattice units)\n", info.quant_step,
               1 << WSS_GUARD_BITS);
        printf("  base mesh: %d vertices, %d faces; levels: %d (%d complete)\n", info.nbv, info.nbf,
               info.levels, info.complete_levels);
        printf("  %-8s %12s %14s %12s  %s\n", "part", "vertices", "faces", "bytes", "checksum");
        printf("  %-8s %12s %14s %12zu  %s\n", "header", "", "", info.header_bytes, "ok");
        for (int j = 0; j <= info.levels; j++) {
            char name[16], nv[16] = "?", nf[24] = "?";
            snprintf(name, sizeof name, j ? "level %d" : "base", j);
            if (info.base_decoded) {
                snprintf(nv, sizeof nv, "%d", info.nv[j]);
                snprintf(nf, sizeof nf, "%lld", (long long)info.nf[j]);
            }
            printf("  %-8s %12s %14s %12zu  %s\n", name, nv, nf, info.part_bytes[j],
                   crc_word(info.part_crc_ok[j]));
        }
        if (info.version == 1) {
            printf("  embedded: %s-major packets, %d quality layers (top plane %d, level shift %d, "
                   "tangent shift %d)\n",
                   info.order ? "level" : "quality", info.nlayers, info.top_plane, info.level_shift,
                   info.tangent_shift);
            printf("  regions: %d (about %d base faces each); index %zu bytes; %d packets, %d "
                   "non-empty\n",
                   info.nregions, info.region_size, info.index_bytes, info.packets,
                   info.packets_nonempty);
            /* header flag bits 1 and 2 (SPEC 10.1, 10.3) */
            printf("  precincts: %s%s\n",
                   info.flags & 2 ? "regions with border precincts" : "one per region",
                   info.flags & 4 ? "; the levels below the first with border precincts coded "
                                    "whole, one precinct each"
                                  : "");
            if (info.base_shift)
                printf("  progressive base: %d low bits as planes in layers %d..%d, %zu bytes\n",
                       info.base_shift, info.base_first_layer,
                       info.base_first_layer + info.base_shift - 1, info.base_refine_bytes);
            printf("  layer bytes:");
            for (int l = 0; l < info.nlayers && l < WSS_MAX_LAYERS; l++)
                printf(" %zu", info.layer_bytes[l]);
            printf("\n  region bytes:");
            for (int32_t r = 0; r < info.nregions; r++)
                printf(" %zu", region_bytes[r]);
            printf("\n");
            if (list) {
                printf("  %6s %6s %6s %10s %8s  %s\n", "level", "layer", "region", "offset", "bytes",
                       "check");
                for (int32_t i = 0; i < npackets; i++)
                    printf("  %6d %6d %6d %10zu %8zu  %s\n", packets[i].level, packets[i].layer,
                           packets[i].region, packets[i].offset, packets[i].length,
                           packets[i].check_ok ? "ok" : "MISMATCH");
            }
        }
        if (info.trailing_bytes)
            printf("  %zu bytes follow the last level\n", info.trailing_bytes);
    }
    fflush(stdout);
    free(packets);
    free(region_bytes);
    if (drc)
        wss_tool_fail(tool, "%s: %s", in, why[0] ? why : wss_strerror(drc));
    return 0;
}
