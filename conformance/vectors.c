/* Reading and writing the conformance vectors' base meshes (vectors.h). */
#include "vectors.h"

#include <stdio.h>
#include <stdlib.h>

#include "wss_codec.h"

int wss_base_read(const char *path, WssBase *b)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return WSS_ERR_IO;
    int version = 0, rc = WSS_ERR_PARSE;
    b->q = b->tri = NULL;
    if (fscanf(f, "WSSBASE %d %d %d", &version, &b->nv, &b->nf) != 3 || version != 1 ||
        b->nv <= 0 || b->nf <= 0 || b->nv > (1 << 24) || b->nf > (1 << 24))
        goto done;
    b->q = malloc(3 * (size_t)b->nv * sizeof(int32_t));
    b->tri = malloc(3 * (size_t)b->nf * sizeof(int32_t));
    if (!b->q || !b->tri) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (int64_t i = 0; i < 3 * (int64_t)b->nv; i++)
        if (fscanf(f, "%d", &b->q[i]) != 1)
            goto done;
    for (int64_t i = 0; i < 3 * (int64_t)b->nf; i++)
        if (fscanf(f, "%d", &b->tri[i]) != 1)
            goto done;
    rc = 0;
done:
    fclose(f);
    if (rc)
        wss_base_free(b);
    return rc;
}

int wss_base_write(const char *path, const WssBase *b)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return WSS_ERR_IO;
    fprintf(f, "WSSBASE 1\n%d %d\n", b->nv, b->nf);
    for (int32_t v = 0; v < b->nv; v++)
        fprintf(f, "%d %d %d\n", b->q[3 * v], b->q[3 * v + 1], b->q[3 * v + 2]);
    for (int32_t t = 0; t < b->nf; t++)
        fprintf(f, "%d %d %d\n", b->tri[3 * t], b->tri[3 * t + 1], b->tri[3 * t + 2]);
    return fclose(f) == 0 ? 0 : WSS_ERR_IO;
}

void wss_base_free(WssBase *b)
{
    free(b->q);
    free(b->tri);
    b->q = b->tri = NULL;
}
