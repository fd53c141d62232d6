/* Bit-exactness of the synthesis: each (base, level) of
 * conformance/vectors/synthesis.md5 must decode to the recorded md5, with the
 * fast kernel and, up to level 3, with the reference kernel. The same list
 * is checked by every build (gcc, clang, -O0, -O3, sanitizers). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vectors.h"
#include "wss_codec.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_synthesis_md5 VECTOR_DIR\n");
        return 2;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/synthesis.md5", argv[1]);
    FILE *list = fopen(path, "r");
    if (!list) {
        fprintf(stderr, "%s: cannot open\n", path);
        return 1;
    }
    char name[256], want[64];
    int level, checked = 0, failed = 0;
    while (fscanf(list, "%255s %d %63s", name, &level, want) == 3) {
        WssBase b;
        snprintf(path, sizeof path, "%s/%s.base", argv[1], name);
        if (wss_base_read(path, &b)) {
            fprintf(stderr, "%s: cannot read\n", path);
            failed++;
            continue;
        }
        for (int kernel = 0; kernel < (level <= 3 ? 2 : 1); kernel++) {
            WssSemiRegular *sr = NULL;
            char err[256], hex[33] = "";
            uint8_t d[16];
            int rc = wss_sr_create(b.tri, b.nf, b.nv, level, &sr, err, sizeof err);
            if (!rc)
                rc = wss_sr_set_base(sr, b.q);
            for (int j = 0; j < level && !rc; j++)
                rc = kernel ? wss_loop_predict_ref(sr, j) : wss_loop_predict(sr, j);
            if (!rc)
                rc = wss_sr_md5(sr, level, d, hex);
            const int ok = !rc && !strcmp(hex, want);
            printf("%s %-8s level %d %s %s\n", ok ? "ok  " : "FAIL", name, level,
                   kernel ? "reference" : "fast     ", rc ? wss_strerror(rc) : hex);
            failed += !ok;
            checked++;
            wss_sr_free(sr);
        }
        wss_base_free(&b);
    }
    fclose(list);
    printf("%d checked, %d failed\n", checked, failed);
    return failed || !checked;
}
