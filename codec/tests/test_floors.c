/* The encoder's two floors on the base (SPEC section 9, items 6 and 7), on
 * procedural thin parts: twelve needles on an icosphere (its icosahedron
 * corners pulled out).
 *
 * Tip floor: long needles, whose tips the bounded base covers with
 * triangles larger than the tips. Without the floor (tip_rounds 0) the
 * decoded output holds a triangle facing away from the original at its
 * closest point; with it (the default) the original vertices near it are
 * kept in the base and the output has none. Flips are counted as
 * codec/bench/bench_encoder does: each decoded triangle's normal against
 * the original's face at its centroid's closest point.
 *
 * Lost-part floor: short needles on a fine sphere, lower than the bounded
 * base's fidelity bound (1/64 of the diagonal), so that the base drops
 * them, and narrow enough that the remesh, which samples the surface near
 * each vertex's parents, does not find them again. Without the floor
 * (lost_rounds 0) original vertices stay farther than 1/256 of the diagonal
 * from the decoded output; with it (the default) the farthest are kept in
 * the base and the output comes closer to every original vertex.
 *
 * Both decode the written stream.
 *   test_floors [tip|lost FACES HEIGHT LEVELS]  (defaults: both cases, the test's sizes) */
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

/* Encodes m with the default settings but `levels` and one floor's rounds
 * (tip_rounds or lost_rounds; -1: the default), writes and reads the stream
 * and decodes the finest level into out; the base's faces into *base. */
static int encode_decode(const WssMesh *m, int levels, int lost, int rounds, WssMesh *out, int32_t *base)
{
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = levels;
    if (rounds >= 0 && lost)
        s.lost_rounds = rounds;
    else if (rounds >= 0)
        s.tip_rounds = rounds;
    char err[512] = "";
    WssCoded c, back;
    WssEncodeStats st;
    uint8_t *bytes = NULL;
    size_t len = 0;
    int truncated = 1;
    int rc = wss_encode(m, &s, &c, &st, err, sizeof err);
    CHECK(rc == 0, "needles: encode (%s rounds %d): %s", lost ? "lost" : "tip", rounds, err);
    if (rc)
        return rc;
    *base = st.base_faces;
    rc = wss_stream_write(&c, &bytes, &len, err, sizeof err);
    wss_coded_free(&c);
    rc = rc ? rc : wss_stream_read(bytes, len, &back, &truncated, err, sizeof err);
    free(bytes);
    CHECK(rc == 0 && !truncated, "needles: stream round trip: %s", err);
    if (rc)
        return rc ? rc : 1;
    WssSemiRegular *sr = NULL;
    rc = wss_reconstruct(&back, levels, 1, &sr, err, sizeof err);
    if (!rc)
        rc = wss_sr_to_mesh(sr, &back.lattice, levels, 0, out);
    CHECK(rc == 0, "needles: decode: %s", err);
    wss_sr_free(sr);
    wss_coded_free(&back);
    return rc;
}

static void tip_floor(int faces, double height, int levels)
{
    WssMesh m = {0};
    WssSurface *surf = NULL;
    CHECK(make_needles(faces, height, &m) == 0 && wss_surface_create(&m, &surf) == 0, "needles: build");
    int64_t flips[2] = {-1, -1};
    int32_t base[2] = {0, 0};
    for (int k = 0; k < 2 && surf; k++) {
        WssMesh out = {0};
        if (encode_decode(&m, levels, 0, k ? -1 : 0, &out, &base[k]) == 0)
            flips[k] = wss_surface_count_flipped(surf, &out);
        wss_mesh_free(&out);
    }
    printf("needles (%d faces, height %.2f, level %d): without the tip floor %lld flipped (base %d faces), "
           "with it %lld (base %d faces)\n",
           m.nf, height, levels, (long long)flips[0], base[0], (long long)flips[1], base[1]);
    CHECK(flips[0] > 0, "needles: the shape must show flips without the tip floor (%lld)", (long long)flips[0]);
    CHECK(flips[1] == 0, "needles: %lld flipped triangles with the tip floor", (long long)flips[1]);
    CHECK(base[1] > base[0], "needles: the tip floor's base (%d faces) must exceed the bounded one (%d)", base[1],
          base[0]);
    wss_surface_free(surf);
    wss_mesh_free(&m);
}

static void lost_floor(int faces, double height, int levels)
{
    WssMesh m = {0};
    WssSurface *ms = NULL;
    CHECK(make_needles(faces, height, &m) == 0 && wss_surface_create(&m, &ms) == 0, "needles: build");
    double farthest[2] = {0, 0}; /* largest original vertex distance to the output, share of the diagonal */
    int32_t far[2] = {-1, -1};   /* original vertices farther than 1/256 of the diagonal */
    int32_t base[2] = {0, 0};
    for (int k = 0; k < 2 && ms; k++) {
        WssMesh out = {0};
        WssSurface *os = NULL;
        if (encode_decode(&m, levels, 1, k ? -1 : 0, &out, &base[k]) == 0 && wss_surface_create(&out, &os) == 0) {
            far[k] = 0;
            for (int32_t v = 0; v < m.nv; v++) {
                WssSurfaceHit h;
                if (wss_surface_closest(os, m.pos + 3 * (int64_t)v, INFINITY, NULL, &h) != 1)
                    continue;
                const double d = h.dist / wss_surface_diag(ms);
                farthest[k] = d > farthest[k] ? d : farthest[k];
                far[k] += d > 1.0 / 256.0;
            }
        }
        wss_surface_free(os);
        wss_mesh_free(&out);
    }
    printf("needles (%d faces, height %.3f, level %d): without the lost-part floor %d original vertices "
           "farther than 1/256 of the diagonal, the farthest %.3f%% (base %d faces); with it %d, %.3f%% "
           "(base %d faces)\n",
           m.nf, height, levels, far[0], 100 * farthest[0], base[0], far[1], 100 * farthest[1], base[1]);
    CHECK(far[0] > 0, "needles: the shape must lose a part without the floor (%d far)", far[0]);
    CHECK(far[1] >= 0 && far[1] < far[0], "needles: %d far original vertices with the floor, %d without", far[1],
          far[0]);
    CHECK(farthest[1] < 0.75 * farthest[0], "needles: the farthest %.4f with the floor, %.4f without",
          farthest[1], farthest[0]);
    CHECK(base[1] > base[0], "needles: the floor's base (%d faces) must exceed the bounded one (%d)", base[1],
          base[0]);
    wss_surface_free(ms);
    wss_mesh_free(&m);
}

int main(int argc, char **argv)
{
    const int own = argc > 4;
    const char *which = argc > 1 ? argv[1] : "";
    if (!own || !strcmp(which, "tip"))
        tip_floor(own ? atoi(argv[2]) : 1280, own ? atof(argv[3]) : 1.5, own ? atoi(argv[4]) : 4);
    if (!own || !strcmp(which, "lost"))
        lost_floor(own ? atoi(argv[2]) : 20480, own ? atof(argv[3]) : 0.02, own ? atoi(argv[4]) : 3);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("floors: all checks passed\n");
    return failures != 0;
}
