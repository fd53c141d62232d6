/* wss-encode: a triangle mesh to a WSS stream: base mesh, then wavelet
 * coefficients (version 1, embedded, by default; version 0 on request). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "common.h"

static const char *const tool = "wss-encode";

static void usage(void)
{
    printf("Usage: %s IN -o OUT.wss [--base-faces N] [--levels L] [--bits B] [--quant Q]\n"
           "                  [--order quality|level] [--regions N] [--level-shift S]\n"
           "                  [--tangent-shift S] [--base-by-rate] [--base-shift K]\n"
           "                  [--base-layer-offset D] [--tip-rounds N] [--lost-rounds N]\n"
           "                  [--no-border] [--regional-coarse]\n"
           "                  [--schedule-by-rate] [--stream-version 0|1] [--json] [-v]\n"
           "Encodes a triangle mesh as a WSS stream.\n\n"
           "  IN              OFF, OBJ, PLY or STL mesh, or shape:NAME[:FACES]\n"
           "  -o OUT.wss      the stream, written to a temporary file and renamed\n"
           "  --base-faces N  fewest base mesh triangles (default: 200); the base keeps\n"
           "                  more where fewer would leave an original vertex farther than\n"
           "                  1/64 of the box diagonal from it (thin parts), up to a quarter\n"
           "                  of the mesh's faces (within 200..2000) or N if larger\n"
           "  --levels L      finest level, 1 to %d (default 4)\n"
           "  --bits B        lattice bits over the longest side of the box, 8 to 22 (default 16)\n"
           "  --quant Q       detail quantisation step in lattice units (default 1)\n"
           "  --order O       packet order of the embedded stream: quality (default: layer by\n"
           "                  layer, so any byte prefix is the best stream of its size) or level\n"
           "  --regions N     regions of base triangles, decodable apart (default 8)\n"
           "  --level-shift S layers by which each finer level comes later, 0 to 3 (default 1)\n"
           "  --tangent-shift S  layers by which tangent components come later, 0 to 8\n"
           "                  (default 4)\n"
           "  --schedule-by-rate  instead of those two, the pair with the fewest bytes at 60\n"
           "                  and 70 dB among a few, measured on the stream's own prefixes\n"
           "                  (adds about 2.5 times the encoding time: bunny00 24 s CPU)\n"
           "  --base-by-rate  with the default base size, also encode the bases of the\n"
           "                  bounds 1/96 and 1/128 of the diagonal and of the ceiling (a\n"
           "                  quarter of the faces within 200..2000) and keep the stream with\n"
           "                  the fewest bytes at 60 dB (about four encodes and a measurement\n"
           "                  of each)\n"
           "  --base-shift K  progressive base: the base is coded without its K low bits,\n"
           "                  which follow as refinement planes among the layers, 0 to 15\n"
           "                  (default 9; 0: the base coded whole; version 0 always 0)\n"
           "  --base-layer-offset D  layers by which those planes come later than the\n"
           "                  default rule puts them, -16 to 16 (default 0)\n"
           "  --tip-rounds N  where the output still has flipped triangles (1 to 64, tips of\n"
           "                  thin parts), encode again up to N times with the original\n"
           "                  vertices near them kept in the base, 0 to 8 (default 3; 0: never)\n"
           "  --lost-rounds N where original vertices stay farther than 1/256 of the\n"
           "                  diagonal from the output (a thin part the base lost), encode\n"
           "                  again up to N times with the farthest kept in the base, 0 to 8\n"
           "                  (default 2; 0: never)\n"
           "  --no-border     one precinct per region: no border precincts (SPEC 10.3), so\n"
           "                  a region decode takes whole neighbouring regions\n"
           "  --regional-coarse  levels 1 and 2 by region as well (default: coded whole,\n"
           "                  one precinct each, which every decode reads; SPEC 10.3)\n"
           "  --stream-version V  1 (default): embedded stream; 0: level by level\n"
           "  --json          print a JSON summary on stdout\n"
           "  -v              progress lines on stderr\n"
           "  -h, --help      this text\n",
           tool, WSS_MAX_LEVELS);
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Writes bytes to path through a temporary file beside it and a rename, so a
 * failed write leaves no partial stream. */
static int write_atomic(const char *path, const uint8_t *bytes, size_t len, char *err, size_t errlen)
{
    const size_t n = strlen(path) + 16;
    char *tmp = malloc(n);
    if (!tmp)
        return snprintf(err, errlen, "%s: out of memory", path), -1;
    snprintf(tmp, n, "%s.XXXXXX", path);
    const int fd = mkstemp(tmp);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create a temporary file: %s", path, strerror(errno));
        free(tmp);
        return -1;
    }
    /* mkstemp makes the file private; give it the usual permissions. */
    const mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd, 0666 & ~mask);
    FILE *f = fdopen(fd, "wb");
    int ok = f && fwrite(bytes, 1, len, f) == len;
    const int e = errno;
    ok = f ? (fclose(f) == 0) && ok : (close(fd), 0);
    if (!ok || rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(ok ? errno : e));
        unlink(tmp);
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    long base_faces = 0, levels = -1, bits = -1, base_shift = -1, tip_rounds = -1, lost_rounds = -1;
    double quant = -1.0;
    int json = 0, verbose = 0, by_rate = 0, schedule_by_rate = 0;
    WssWriteOptions wo;
    wss_write_default_options(&wo);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--no-border")) {
            wo.border = 0;
        } else if (!strcmp(a, "--regional-coarse")) {
            wo.whole = 0;
        } else if (!strcmp(a, "--schedule-by-rate")) {
            schedule_by_rate = 1;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--base-faces") || !strcmp(a, "--levels") ||
                   !strcmp(a, "--bits") || !strcmp(a, "--quant") || !strcmp(a, "--order") ||
                   !strcmp(a, "--regions") || !strcmp(a, "--level-shift") ||
                   !strcmp(a, "--tangent-shift") || !strcmp(a, "--stream-version") ||
                   !strcmp(a, "--base-shift") || !strcmp(a, "--base-layer-offset") ||
                   !strcmp(a, "--tip-rounds") || !strcmp(a, "--lost-rounds")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            long x = 0;
            if (!strcmp(a, "-o")) {
                out = v;
            } else if (!strcmp(a, "--order")) {
                if (!strcmp(v, "quality"))
                    wo.order = WSS_ORDER_QUALITY;
                else if (!strcmp(v, "level"))
                    wo.order = WSS_ORDER_LEVEL;
                else
                    wss_tool_usage_error(tool, "--order must be quality or level");
            } else if (!strcmp(a, "--regions")) {
                if (wss_tool_parse_long(v, 1, 1000000, &x))
                    wss_tool_usage_error(tool, "--regions must be a whole number from 1");
                wo.regions = (int)x;
            } else if (!strcmp(a, "--level-shift")) {
                if (wss_tool_parse_long(v, 0, 3, &x))
                    wss_tool_usage_error(tool, "--level-shift must be 0 to 3");
                wo.level_shift = (int)x;
            } else if (!strcmp(a, "--tangent-shift")) {
                if (wss_tool_parse_long(v, 0, 8, &x))
                    wss_tool_usage_error(tool, "--tangent-shift must be 0 to 8");
                wo.tangent_shift = (int)x;
            } else if (!strcmp(a, "--base-shift")) {
                if (wss_tool_parse_long(v, 0, 15, &base_shift))
                    wss_tool_usage_error(tool, "--base-shift must be 0 to 15");
            } else if (!strcmp(a, "--tip-rounds")) {
                if (wss_tool_parse_long(v, 0, 8, &tip_rounds))
                    wss_tool_usage_error(tool, "--tip-rounds must be 0 to 8");
            } else if (!strcmp(a, "--lost-rounds")) {
                if (wss_tool_parse_long(v, 0, 8, &lost_rounds))
                    wss_tool_usage_error(tool, "--lost-rounds must be 0 to 8");
            } else if (!strcmp(a, "--base-layer-offset")) {
                if (wss_tool_parse_long(v, -16, 16, &x))
                    wss_tool_usage_error(tool, "--base-layer-offset must be -16 to 16");
                wo.base_layer_offset = (int)x;
            } else if (!strcmp(a, "--stream-version")) {
                if (wss_tool_parse_long(v, 0, 1, &x))
                    wss_tool_usage_error(tool, "--stream-version must be 0 or 1");
                wo.version = (int)x;
            } else if (!strcmp(a, "--base-faces")) {
                if (wss_tool_parse_long(v, 1, 100000000, &base_faces))
                    wss_tool_usage_error(tool, "--base-faces must be a whole number from 1");
            } else if (!strcmp(a, "--levels")) {
                if (wss_tool_parse_long(v, 1, WSS_MAX_LEVELS, &levels))
                    wss_tool_usage_error(tool, "--levels must be a whole number from 1 to %d",
                                         WSS_MAX_LEVELS);
            } else if (!strcmp(a, "--bits")) {
                if (wss_tool_parse_long(v, 8, 22, &bits))
                    wss_tool_usage_error(tool, "--bits must be a whole number from 8 to 22");
            } else {
                char *end = NULL;
                quant = strtod(v, &end);
                if (!*v || *end || !(quant > 0.0) || quant > 1e6)
                    wss_tool_usage_error(tool, "--quant must be a positive number");
            }
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--base-by-rate")) {
            by_rate = 1;
        } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
            verbose = 1;
        } else {
            wss_tool_operand(tool, a, &in);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input mesh");
    if (!out)
        wss_tool_usage_error(tool, "no output (-o OUT.wss)");

    char err[1024] = "";
    WssMesh m = {0};
    if (wss_tool_load_mesh(in, &m, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    int rc = wss_mesh_validate(&m, in, err, sizeof err);
    if (!rc)
        rc = wss_mesh_compact(&m);
    if (rc)
        wss_tool_fail(tool, "%s", err[0] ? err : wss_strerror(rc));

    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    if (base_faces > 0)
        s.base_faces = (int32_t)base_faces;
    if (levels > 0)
        s.levels = (int)levels;
    if (bits > 0)
        s.bits = (int)bits;
    if (quant > 0)
        s.quant = quant;
    s.base_by_rate = by_rate;
    if (base_shift >= 0)
        s.base_shift = (int)base_shift;
    if (tip_rounds >= 0)
        s.tip_rounds = (int)tip_rounds;
    if (lost_rounds >= 0)
        s.lost_rounds = (int)lost_rounds;
    /* Version 0 and level-major order have no place for the base's planes. */
    if (wo.version == 0 || wo.order == WSS_ORDER_LEVEL)
        s.base_shift = 0;
    s.verbose = verbose;

    WssCoded c = {0};
    WssEncodeStats st;
    memset(&st, 0, sizeof st);
    const double t0 = now();
    err[0] = '\0';
    if ((rc = wss_encode(&m, &s, &c, &st, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    /* The layer schedule chosen by rate (SPEC 9 item 5) for an embedded
     * quality-major stream, on request; the given shifts are its first
     * candidate. */
    WssScheduleChoice sch;
    memset(&sch, 0, sizeof sch);
    sch.level_shift = wo.level_shift, sch.tangent_shift = wo.tangent_shift;
    if (schedule_by_rate && wo.version == 1 && wo.order == WSS_ORDER_QUALITY) {
        if ((rc = wss_choose_schedule(&m, &c, NULL, 0, &wo, &sch, err, sizeof err)) != 0)
            wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
        if (verbose)
            fprintf(stderr, "%s: layer schedule S_l %d, S_t %d of %d measured (bytes at 60 / 70 dB "
                    "%.0f / %.0f, with 1 and 4 %.0f / %.0f), %.2f s CPU\n",
                    tool, sch.level_shift, sch.tangent_shift, sch.candidates, sch.bytes[0],
                    sch.bytes[1], sch.default_bytes[0], sch.default_bytes[1], sch.cpu_seconds);
    }
    uint8_t *bytes = NULL;
    size_t len = 0;
    if ((rc = wss_stream_write_ex(&c, &wo, &bytes, &len, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    const double seconds = now() - t0;
    if (write_atomic(out, bytes, len, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    WssStreamInfo info;
    if ((rc = wss_stream_info(bytes, len, &info, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", out, err);

    if (json) {
        printf("{\"input\": ");
        wss_tool_json_string(in);
        printf(", \"output\": ");
        wss_tool_json_string(out);
        printf(", \"input_vertices\": %d, \"input_faces\": %d, \"base_vertices\": %d, "
               "\"base_faces\": %d, \"levels\": %d, \"bits\": %d, \"quant_step\": %d, "
               "\"bytes\": %zu, \"header_bytes\": %zu, \"base_bytes\": %zu, \"seconds\": %.6f, "
               "\"stream_version\": %d, \"regions\": %d, \"layers\": %d, \"index_bytes\": %zu, "
               "\"base_shift\": %d, \"base_refine_bytes\": %zu, \"level_shift\": %d, "
               "\"tangent_shift\": %d, \"schedule_candidates\": %d, \"schedule_cpu_seconds\": %.3f, "
               "\"md5\": \"%s\", \"level\": [",
               m.nv, m.nf, c.nbv, c.nbf, c.levels, c.lattice.bits, c.quant_step, len,
               info.header_bytes, info.part_bytes[0], seconds, info.version, info.nregions,
               info.nlayers, info.index_bytes, info.base_shift, info.base_refine_bytes,
               wo.level_shift, wo.tangent_shift, sch.candidates, sch.cpu_seconds, st.md5[c.levels]);
        for (int j = 1; j <= c.levels; j++)
            printf("%s{\"level\": %d, \"vertices\": %d, \"faces\": %lld, \"bytes\": %zu, "
                   "\"samples\": %lld, \"fallbacks\": %lld, \"repaired\": %lld, "
                   "\"remesh_rms\": %.6g, \"even_rms\": %.6g, \"normal_energy\": %.6g}",
                   j > 1 ? ", " : "", j, info.nv[j], (long long)info.nf[j], info.part_bytes[j],
                   (long long)st.samples[j], (long long)st.fallbacks[j], (long long)st.repaired[j],
                   st.remesh_rms[j], st.even_rms[j], st.normal_energy[j]);
        printf("]}\n");
    } else {
        fprintf(stderr, "%s: %s (%d faces) -> %s: base %d faces, %d levels, %zu bytes in %.2f s\n",
                tool, in, m.nf, out, c.nbf, c.levels, len, seconds);
        fprintf(stderr, "  header %zu bytes, base %zu bytes (%.2f bytes/vertex)\n", info.header_bytes,
                info.part_bytes[0], (double)info.part_bytes[0] / c.nbv);
        if (info.base_shift)
            fprintf(stderr, "  base refinement: %d low bits in %zu bytes from layer %d\n",
                    info.base_shift, info.base_refine_bytes, info.base_first_layer);
        for (int j = 1; j <= c.levels; j++)
            fprintf(stderr,
                    "  level %d: %9d vertices %9zu bytes  fallbacks %lld, repaired %lld, "
                    "remesh RMS %.3g lattice units\n",
                    j, info.nv[j], info.part_bytes[j], (long long)st.fallbacks[j],
                    (long long)st.repaired[j], st.remesh_rms[j]);
    }
    free(bytes);
    wss_coded_free(&c);
    wss_mesh_free(&m);
    return 0;
}
