/* wss-decode: a WSS stream (or its first bytes) to a mesh at one level, with
 * the checksum of the decoded level (conformance/SPEC.md, section 6). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "readfile.h"

static const char *const tool = "wss-decode";

static void usage(void)
{
    printf("Usage: %s IN.wss -o OUT.{off,obj,ply,stl} [--level L] [--bytes B] [--no-details]\n"
           "                  [--md5] [--limit]\n"
           "Decodes a WSS stream to a mesh.\n\n"
           "  -o OUT         output mesh; the format follows the extension\n"
           "  --level L      the level to decode (default: the finest in the stream)\n"
           "  --bytes B      decode only the first B bytes (the complete levels they hold);\n"
           "                 a truncated stream is not an error\n"
           "  --no-details   the pure Loop prediction from the base mesh\n"
           "  --md5          print the md5 of the decoded level's binary serialisation\n"
           "  --limit        write Loop limit positions instead of control points\n"
           "  -h, --help     this text\n",
           tool);
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    long level = -1, bytes_limit = -1;
    int details = 1, md5 = 0, limit = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--level") || !strcmp(a, "--bytes")) {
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
        } else if (!strcmp(a, "--no-details")) {
            details = 0;
        } else if (!strcmp(a, "--md5")) {
            md5 = 1;
        } else if (!strcmp(a, "--limit")) {
            limit = 1;
        } else if (a[0] == '-' && a[1]) {
            wss_tool_usage_error(tool, "unknown option %s", a);
        } else if (!in) {
            in = a;
        } else {
            wss_tool_usage_error(tool, "more than one input (%s and %s)", in, a);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input stream");
    if (!out && !md5)
        wss_tool_usage_error(tool, "no output (-o OUT, or --md5)");

    char err[1024] = "";
    uint8_t *bytes;
    size_t len;
    if (wss_tool_read_file(in, bytes_limit >= 0 ? (size_t)bytes_limit : SIZE_MAX, &bytes, &len, err,
                           sizeof err))
        wss_tool_fail(tool, "%s", err);
    WssCoded c;
    int truncated = 0;
    int rc = wss_stream_read(bytes, len, &c, &truncated, err, sizeof err);
    free(bytes);
    if (rc)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    if (truncated)
        fprintf(stderr, "%s: %s: the stream is truncated after %zu bytes; it holds levels 0 to %d\n",
                tool, in, len, c.levels);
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
    if ((rc = wss_reconstruct(&c, (int)level, details, &sr, err, sizeof err)) != 0)
        wss_tool_fail(tool, "%s: %s", in, err[0] ? err : wss_strerror(rc));
    if (md5) {
        uint8_t digest[16];
        char hex[33];
        wss_sr_md5(sr, (int)level, digest, hex);
        printf("%s\n", hex);
    }
    if (out) {
        WssMesh o = {0};
        if ((rc = wss_sr_to_mesh(sr, &c.lattice, (int)level, limit, &o)) != 0)
            wss_tool_fail(tool, "%s: %s", in, wss_strerror(rc));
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
