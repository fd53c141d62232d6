/* Whole-file input for the stream tools: the bytes of a file, or one line
 * naming the file and the problem. Header-only, shared by wss-decode and
 * wss-info. */
#ifndef WSS_TOOLS_READFILE_H
#define WSS_TOOLS_READFILE_H

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Reads at most `limit` bytes of path into a malloc'ed buffer (*bytes, *len).
 * Returns 0, or -1 with err set. */
static inline int wss_tool_read_file(const char *path, size_t limit, uint8_t **bytes, size_t *len,
                                     char *err, size_t errlen)
{
    *bytes = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, n = 0;
    uint8_t *b = malloc(cap);
    while (b && n < limit) {
        if (n == cap) {
            uint8_t *nb = cap <= SIZE_MAX / 2 ? realloc(b, cap * 2) : NULL;
            if (!nb) {
                free(b);
                b = NULL;
                break;
            }
            b = nb;
            cap *= 2;
        }
        const size_t want = cap - n < limit - n ? cap - n : limit - n;
        const size_t got = fread(b + n, 1, want, f);
        n += got;
        if (got < want)
            break;
    }
    const int bad = ferror(f);
    fclose(f);
    if (!b || bad) {
        snprintf(err, errlen, "%s: %s", path, b ? "read error" : "out of memory");
        free(b);
        return -1;
    }
    *bytes = b;
    *len = n;
    return 0;
}

#endif /* WSS_TOOLS_READFILE_H */
