/* Shared helpers of the command-line tools (common.h). */
#include "common.h"
#include "readfile.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wss_tool_fail(const char *tool, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", tool);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(WSS_EXIT_INPUT);
}

void wss_tool_usage_error(const char *tool, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", tool);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry '%s --help'.\n", tool);
    va_end(ap);
    exit(WSS_EXIT_USAGE);
}

int wss_tool_parse_long(const char *s, long lo, long hi, long *out)
{
    if (!s || !*s)
        return -1;
    char *end = NULL;
    errno = 0;
    const long v = strtol(s, &end, 10);
    if (errno || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int wss_tool_load_mesh(const char *in, WssMesh *m, char *err, size_t errlen)
{
    if (strncmp(in, "shape:", 6) != 0)
        return wss_mesh_read(in, m, err, errlen);
    char name[64];
    long faces = 2000;
    snprintf(name, sizeof name, "%s", in + 6);
    char *colon = strchr(name, ':');
    if (colon) {
        *colon = '\0';
        if (wss_tool_parse_long(colon + 1, 1, 10000000, &faces) != 0) {
            snprintf(err, errlen, "%s: the face count must be a whole number from 1 to 10000000", in);
            return WSS_ERR_INVAL;
        }
    }
    const int shape = wss_shape_from_name(name);
    if (shape < 0) {
        snprintf(err, errlen, "%s: unknown shape (sphere, torus, box, disk, genus3)", in);
        return WSS_ERR_INVAL;
    }
    const int rc = wss_shape_make((WssShape)shape, (int)faces, m);
    if (rc)
        snprintf(err, errlen, "%s: %s", in, wss_strerror(rc));
    return rc;
}

void wss_tool_operand(const char *tool, const char *a, const char **in)
{
    if (a[0] == '-' && a[1])
        wss_tool_usage_error(tool, "unknown option %s", a);
    if (*in)
        wss_tool_usage_error(tool, "more than one input (%s and %s)", *in, a);
    *in = a;
}

int wss_tool_load_input(const char *in, int level, WssMesh *m, char *err, size_t errlen)
{
    const size_t n = strlen(in);
    if (n <= 4 || strcmp(in + n - 4, ".wss") != 0) {
        if (level >= 0) {
            snprintf(err, errlen, "%s: a level is asked only of a stream (.wss)", in);
            return WSS_ERR_INVAL;
        }
        return wss_tool_load_mesh(in, m, err, errlen);
    }
    uint8_t *bytes;
    size_t len;
    if (wss_tool_read_file(in, SIZE_MAX, &bytes, &len, err, errlen))
        return WSS_ERR_IO;
    WssCoded c = { 0 };
    int truncated = 0;
    char why[900] = "";
    int rc = wss_stream_read(bytes, len, &c, &truncated, why, sizeof why);
    free(bytes);
    if (rc) {
        snprintf(err, errlen, "%s: %s", in, why[0] ? why : wss_strerror(rc));
        return rc;
    }
    if (level > c.levels) {
        snprintf(err, errlen, "%s: level %d asked, the stream holds levels 0 to %d", in, level,
                 c.levels);
        wss_coded_free(&c);
        return WSS_ERR_INVAL;
    }
    const int j = level < 0 ? c.levels : level;
    WssSemiRegular *sr = NULL;
    if ((rc = wss_reconstruct(&c, j, 1, &sr, why, sizeof why)) != 0)
        snprintf(err, errlen, "%s: %s", in, why[0] ? why : wss_strerror(rc));
    else if ((rc = wss_sr_to_mesh(sr, &c.lattice, j, 0, m)) != 0)
        snprintf(err, errlen, "%s: %s", in, wss_strerror(rc));
    wss_sr_free(sr);
    wss_coded_free(&c);
    return rc;
}

void wss_tool_json_string(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            printf("\\%c", *s);
        else if ((unsigned char)*s < 0x20)
            printf("\\u%04x", *s);
        else
            putchar(*s);
    }
    putchar('"');
}
