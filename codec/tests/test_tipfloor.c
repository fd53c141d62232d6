/* The encoder's tip floor (SPEC section 9): procedural thin parts, twelve
 * needles on a sphere, whose tips the bounded base covers with triangles
 * larger than the tips. Without the floor (tip_rounds 0) the decoded output
 * holds a triangle facing away from the original at its closest point; with
 * it (the default) the original vertices near it are kept in the base and
 * the output has none. Flips are counted as codec/bench/bench_encoder does:
 * the stream written, read back and decoded, each decoded triangle's normal
 * against the original's face at its centroid's closest point.
 *   test_tipfloor [FACES HEIGHT LEVELS]  (defaults: 1280 1.5 4, the test's) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "surface.h"
#include "wss_codec.h"

/* A unit icosphere whose twelve icosahedron corners (its first twelve
 * vertices, wss_shape_make) are pulled out to radius 1 + height: needles
 * whose tips are single vertices with five faces around, their normals
 * pointing five ways within a few original edges, as on the tips of a
 * scanned animal's horns and hooves. (Smooth horns, round or flattened,
 * of the same length were remeshed without a flip.) */
static int make_needles(int faces, double height, WssMesh *m)
{
    int rc = wss_shape_make(WSS_SHAPE_SPHERE, faces, m);
    if (rc)
        return rc;
    for (int32_t v = 0; v < 12 && v < m->nv; v++)
        for (int k = 0; k < 3; k++)
            m->pos[3 * (int64_t)v + k] *= 1.0 + height;
    return 0;
}

/* Encodes with `rounds` of the tip floor (-1: the default), decodes the finest level from the
 * written stream and counts its flipped triangles; -1 on a failure. */
static int64_t flips_after(const WssMesh *m, const WssSurface *surf, int levels, int rounds, int32_t *base)
{
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = levels;
    if (rounds >= 0)
        s.tip_rounds = rounds;
    char err[512] = "";
    WssCoded c, back;
    WssEncodeStats st;
    uint8_t *bytes = NULL;
    size_t len = 0;
    int truncated = 1;
    int rc = wss_encode(m, &s, &c, &st, err, sizeof err);
    CHECK(rc == 0, "needles: encode (tip rounds %d): %s", rounds, err);
    if (rc)
        return -1;
    *base = st.base_faces;
    rc = wss_stream_write(&c, &bytes, &len, err, sizeof err);
    wss_coded_free(&c);
    rc = rc ? rc : wss_stream_read(bytes, len, &back, &truncated, err, sizeof err);
    free(bytes);
    CHECK(rc == 0 && !truncated, "needles: stream round trip: %s", err);
    if (rc)
        return -1;
    WssSemiRegular *sr = NULL;
    WssMesh out = {0};
    int64_t flips = -1;
    rc = wss_reconstruct(&back, levels, 1, &sr, err, sizeof err);
    if (!rc)
        rc = wss_sr_to_mesh(sr, &back.lattice, levels, 0, &out);
    CHECK(rc == 0, "needles: decode: %s", err);
    if (!rc)
        flips = wss_surface_count_flipped(surf, &out);
    wss_mesh_free(&out);
    wss_sr_free(sr);
    wss_coded_free(&back);
    return flips;
}

int main(int argc, char **argv)
{
    const int faces = argc > 3 ? atoi(argv[1]) : 1280;
    const double height = argc > 3 ? atof(argv[2]) : 1.5;
    const int levels = argc > 3 ? atoi(argv[3]) : 4;
    WssMesh m = {0};
    WssSurface *surf = NULL;
    CHECK(make_needles(faces, height, &m) == 0 && wss_surface_create(&m, &surf) == 0, "needles: build");
    if (failures)
        return 1;
    int32_t base0 = 0, base1 = 0;
    const int64_t before = flips_after(&m, surf, levels, 0, &base0);
    const int64_t after = flips_after(&m, surf, levels, -1, &base1);
    printf("needles (%d faces, height %.2f, level %d): without the tip floor %lld flipped (base %d faces), "
           "with it %lld (base %d faces)\n",
           m.nf, height, levels, (long long)before, base0, (long long)after, base1);
    CHECK(before > 0, "needles: the shape must show flips without the tip floor (%lld)", (long long)before);
    CHECK(after == 0, "needles: %lld flipped triangles with the tip floor", (long long)after);
    CHECK(base1 > base0, "needles: the tip floor's base (%d faces) must exceed the bounded one (%d)", base1, base0);
    wss_surface_free(surf);
    wss_mesh_free(&m);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("tipfloor: all checks passed\n");
    return failures != 0;
}
