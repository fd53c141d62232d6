/* Writes the synthesis conformance vectors' base meshes (vectors.h) and
 * prints their checksum list. Run once when vectors are added:
 *     make_vectors conformance/vectors > conformance/vectors/synthesis.md5
 * Bases: the procedural shapes and a decimated bunny00 (irregular valences,
 * boundary loops), quantised to a 16-bit lattice. */
#include <stdio.h>
#include <stdlib.h>

#include "testdata.h"
#include "vectors.h"
#include "wss_codec.h"

#define LEVELS 5

static int emit(const char *dir, const char *name, const WssMesh *m)
{
    WssLattice lat;
    WssBase b = {m->nv, m->nf, malloc(3 * (size_t)m->nv * sizeof(int32_t)), m->tri};
    if (!b.q || wss_lattice_fit(m, 16, &lat))
        return 1;
    for (int32_t v = 0; v < m->nv; v++)
        wss_lattice_quantise(&lat, m->pos + 3 * v, b.q + 3 * v);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.base", dir, name);
    int rc = wss_base_write(path, &b);
    WssSemiRegular *sr = NULL;
    char err[256];
    if (!rc)
        rc = wss_sr_create(b.tri, b.nf, b.nv, LEVELS, &sr, err, sizeof err);
    if (!rc)
        rc = wss_sr_set_base(sr, b.q);
    for (int j = 0; j < LEVELS && !rc; j++) {
        rc = wss_loop_predict(sr, j);
        uint8_t d[16];
        char hex[33];
        if (!rc && !(rc = wss_sr_md5(sr, j + 1, d, hex)))
            printf("%s %d %s\n", name, j + 1, hex);
    }
    wss_sr_free(sr);
    free(b.q);
    return rc != 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_vectors DIR > DIR/synthesis.md5\n");
        return 2;
    }
    int bad = 0;
    for (int s = 0; s < WSS_SHAPE_COUNT; s++) {
        WssMesh m = {0};
        bad |= wss_shape_make((WssShape)s, 400, &m) || emit(argv[1], wss_shape_name((WssShape)s), &m);
        wss_mesh_free(&m);
    }
    char path[4096], err[512];
    WssMesh in = {0}, base = {0};
    if (wss_testdata_mesh("bunny00.off", path, sizeof path) == 0 &&
        wss_mesh_read(path, &in, err, sizeof err) == 0 &&
        wss_decimate(&in, 600, &base, err, sizeof err) == 0)
        bad |= emit(argv[1], "bunny600", &base);
    else
        fprintf(stderr, "make_vectors: bunny00 unavailable, its vector was not written\n");
    wss_mesh_free(&in);
    wss_mesh_free(&base);
    return bad;
}
