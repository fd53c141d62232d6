/* Conformance of the stream decoder: each line of
 * conformance/vectors/streams.md5 names a stream, an operating point and the
 * md5 (SPEC section 6) of the level it decodes to:
 *     FILE LEVEL BYTES LAYER REGIONS MD5
 * LEVEL, BYTES and LAYER are numbers or "-" (all); REGIONS is "-" or a
 * comma-separated list of regions (decoded with their margin). The full
 * decodes' md5s are the encoder's own reconstruction (wss-encode --json).
 * With --print, prints the lines with the md5s this decoder gives instead. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tools/readfile.h"
#include "wss_codec.h"

static int decode_md5(const uint8_t *b, size_t len, const char *level, const char *bytes,
                      const char *layer, const char *regions, char hex[33], char *err,
                      size_t errlen)
{
    WssReadOptions ro;
    wss_read_default_options(&ro);
    uint8_t mask[256] = {0};
    int32_t nmask = 0;
    if (strcmp(regions, "-")) {
        for (const char *s = regions; *s;) {
            const int r = atoi(s);
            if (r < 0 || r > 255)
                return snprintf(err, errlen, "bad region list %s", regions), -1;
            mask[r] = 1;
            nmask = r + 1 > nmask ? r + 1 : nmask;
            s = strchr(s, ',');
            if (!s)
                break;
            s++;
        }
        ro.region_mask = mask;
        ro.region_count = nmask;
    }
    if (strcmp(layer, "-"))
        ro.max_layer = atoi(layer);
    if (strcmp(level, "-"))
        ro.max_level = atoi(level);
    const size_t n = strcmp(bytes, "-") ? (size_t)atoll(bytes) : len;
    WssCoded c;
    WssSemiRegular *sr = NULL;
    int rc = wss_stream_read_ex(b, n < len ? n : len, &ro, &c, NULL, err, errlen);
    if (!rc)
        rc = wss_reconstruct(&c, c.levels, 1, &sr, err, errlen);
    if (!rc) {
        uint8_t d[16];
        wss_sr_md5(sr, c.levels, d, hex);
    }
    wss_sr_free(sr);
    wss_coded_free(&c);
    return rc;
}

int main(int argc, char **argv)
{
    const int print = argc == 3 && !strcmp(argv[2], "--print");
    if (argc != 2 && !print) {
        fprintf(stderr, "usage: test_stream_md5 VECTOR_DIR [--print]\n");
        return 2;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/streams.md5", argv[1]);
    FILE *list = fopen(path, "r");
    if (!list) {
        fprintf(stderr, "%s: cannot open\n", path);
        return 1;
    }
    char file[256], level[32], bytes[32], layer[32], regions[256], want[64];
    int checked = 0, failed = 0;
    while (fscanf(list, "%255s %31s %31s %31s %255s %63s", file, level, bytes, layer, regions,
                  want) == 6) {
        snprintf(path, sizeof path, "%s/%s", argv[1], file);
        uint8_t *b;
        size_t len;
        char err[8192] = "", hex[33] = "";
        if (wss_tool_read_file(path, SIZE_MAX, &b, &len, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            failed++;
            continue;
        }
        const int rc = decode_md5(b, len, level, bytes, layer, regions, hex, err, sizeof err);
        free(b);
        if (rc == WSS_ERR_UNSUPPORTED) {
            fprintf(stderr, "%s: %s: skipped\n", file, err);
            fclose(list);
            return 77;
        }
        if (print) {
            printf("%s %s %s %s %s %s\n", file, level, bytes, layer, regions, rc ? "ERROR" : hex);
            continue;
        }
        checked++;
        if (rc || strcmp(hex, want)) {
            fprintf(stderr, "%s level %s bytes %s layer %s regions %s: %s, expected %s\n", file,
                    level, bytes, layer, regions, rc ? err : hex, want);
            failed++;
        }
    }
    fclose(list);
    if (!print)
        printf("%d operating points checked, %d failed\n", checked, failed);
    return failed ? 1 : 0;
}
