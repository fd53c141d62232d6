/* The encoder against the decoder: the decoder's synthesis of every level,
 * from the written and re-read stream, is bit-identical to the encoder's own
 * reconstruction; a decimated sphere remeshes to within the quantisation
 * error of the original; per-level distances to the remesh are reported. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "surface.h"
#include "../../tools/testdata.h"
#include "touching_spheres.h"
#include "wss_codec.h"

/* Encodes, writes, reads back and decodes every level; returns the decoded
 * finest level (caller frees) or NULL. */
static WssSemiRegular *round_trip(const char *name, const WssMesh *m, int base_faces, int levels,
                                  WssCoded *coded, WssEncodeStats *st)
{
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.base_faces = base_faces;
    s.levels = levels;
    char err[512] = "";
    int rc = wss_encode(m, &s, coded, st, err, sizeof err);
    CHECK(rc == 0, "%s: encode: %s", name, err);
    if (rc)
        return NULL;
    uint8_t *bytes = NULL;
    size_t len = 0;
    rc = wss_stream_write(coded, &bytes, &len, err, sizeof err);
    CHECK(rc == 0, "%s: stream write: %s", name, err);
    WssCoded back;
    int truncated = 1;
    rc = rc ? rc : wss_stream_read(bytes, len, &back, &truncated, err, sizeof err);
    free(bytes);
    CHECK(rc == 0 && !truncated && back.levels == levels, "%s: stream read: %s", name, err);
    if (rc)
        return NULL;
    WssSemiRegular *last = NULL;
    printf("%-8s base %d faces, %zu bytes\n", name, st->base_faces, len);
    for (int j = 0; j <= levels; j++) {
        WssSemiRegular *sr = NULL;
        rc = wss_reconstruct(&back, j, 1, &sr, err, sizeof err);
        CHECK(rc == 0, "%s: reconstruct level %d: %s", name, j, err);
        if (rc)
            break;
        uint8_t d[16];
        char hex[33];
        wss_sr_md5(sr, j, d, hex);
        CHECK(!strcmp(hex, st->md5[j]), "%s: level %d decodes to %s, the encoder had %s", name, j,
              hex, st->md5[j]);
        if (j > 0)
            printf("  level %d: md5 %s, RMS to remesh %.3f lattice units (even vertices %.3f), "
                   "%lld samples, %lld fallbacks, %lld repaired\n",
                   j, hex, st->remesh_rms[j], st->even_rms[j], (long long)st->samples[j],
                   (long long)st->fallbacks[j], (long long)st->repaired[j]);
        if (j == levels)
            last = sr;
        else
            wss_sr_free(sr);
    }
    wss_coded_free(&back);
    return last;
}

static void test_sphere(void)
{
    WssMesh m = {0};
    CHECK(wss_shape_make(WSS_SHAPE_SPHERE, 20000, &m) == 0, "sphere");
    WssCoded coded;
    WssEncodeStats st;
    WssSemiRegular *sr = round_trip("sphere", &m, 120, 3, &coded, &st);
    if (sr) {
        /* Every reconstructed vertex within the quantisation error of the
         * original surface: half a unit per axis, plus the frame's rounding. */
        WssSurface *surf = NULL;
        CHECK(wss_surface_create(&m, &surf) == 0, "surface");
        double worst = 0.0;
        for (int32_t v = 0; v < sr->nv[3]; v++) {
            double p[3];
            WssSurfaceHit hit;
            wss_lattice_point(&coded.lattice, sr->pos[3] + 3 * (int64_t)v, p);
            if (wss_surface_closest(surf, p, INFINITY, NULL, &hit) == 1)
                worst = fmax(worst, hit.dist / coded.lattice.step);
        }
        printf("  sphere: worst vertex distance to the original %.3f lattice units\n", worst);
        CHECK(worst <= 1.0, "sphere: a vertex is %.3f lattice units off the original", worst);
        for (int j = 1; j <= 3; j++)
            CHECK(st.remesh_rms[j] < 0.6, "sphere: level %d RMS %.3f units", j, st.remesh_rms[j]);
        wss_surface_free(surf);
        wss_sr_free(sr);
    }
    wss_coded_free(&coded);
    wss_mesh_free(&m);
}

static void test_real(const char *file, int levels)
{
    char path[4096], err[512];
    WssMesh m = {0};
    if (wss_testdata_left_out(file))
        return;
    if (wss_testdata_mesh(file, path, sizeof path) != 0) {
        printf("note: %s absent, skipped\n", file);
        return;
    }
    CHECK(wss_mesh_read(path, &m, err, sizeof err) == 0, "%s: %s", file, err);
    WssCoded coded;
    WssEncodeStats st;
    wss_sr_free(round_trip(file, &m, 400, levels, &coded, &st));
    wss_coded_free(&coded);
    wss_mesh_free(&m);
}

/* Two spheres touching at one vertex (coincident parts, as scanned pieces
 * can be): their shared lattice point is separated, not refused, and the
 * stream still decodes to the encoder's reconstruction. */
static void test_coincident(void)
{
    WssMesh m = {0};
    CHECK(touching_spheres(&m) == 0, "two touching spheres");
    WssCoded coded;
    WssEncodeStats st;
    WssSemiRegular *sr = round_trip("touching", &m, 0, 1, &coded, &st);
    CHECK(sr != NULL, "two spheres touching at a vertex are encoded");
    wss_sr_free(sr);
    wss_coded_free(&coded);
    wss_mesh_free(&m);
}

int main(void)
{
    test_coincident();
    test_sphere();
    test_real("fandisk.off", 3);
    test_real("bunny00.off", 3);
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("encoder: all checks passed\n");
    return failures != 0;
}
