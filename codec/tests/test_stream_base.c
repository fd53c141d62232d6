/* Tests of the progressive base of the version-1 stream (conformance/SPEC.md,
 * section 10.9): the encoder's coarse base and its refinement planes.
 *  - the whole stream decodes to the encoder's own reconstruction (the base
 *    on the full lattice) at every level, and the decoded base and details
 *    are the encoder's;
 *  - every prefix length after the base decodes, with base coordinates no
 *    farther from the true ones than the planes not yet received allow;
 *  - a damaged refinement plane or head is rejected, and a prefix ending
 *    inside the head is an error like one ending inside the base;
 *  - the base chosen by rate is one of its two candidates and decodes;
 *  - a base with two vertices on one coarse point (coincident parts) still
 *    gets the default shift, and decodes exactly and at every prefix. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "touching_spheres.h"
#include "wss_codec.h"

#define UNIT (1 << WSS_GUARD_BITS)

static int encode(WssShape shape, int faces, int levels, int shift, WssCoded *c, WssEncodeStats *st)
{
    WssMesh m = {0};
    char err[256] = "";
    if (wss_shape_make(shape, faces, &m))
        return -1;
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = levels;
    s.base_shift = shift;
    const int rc = wss_encode(&m, &s, c, st, err, sizeof err);
    if (rc)
        fprintf(stderr, "encode: %s\n", err);
    wss_mesh_free(&m);
    return rc;
}

static int decode_md5(const uint8_t *b, size_t len, int level, char hex[33], WssCoded *c, int *trunc)
{
    char err[256] = "";
    int rc = wss_stream_read(b, len, c, trunc, err, sizeof err);
    if (rc)
        return rc;
    WssSemiRegular *sr = NULL;
    if ((rc = wss_reconstruct(c, level < 0 ? c->levels : level, 1, &sr, err, sizeof err)) != 0)
        return rc;
    uint8_t d[16];
    wss_sr_md5(sr, level < 0 ? c->levels : level, d, hex);
    wss_sr_free(sr);
    return 0;
}

/* Every level of the whole stream decodes to the encoder's reconstruction
 * (its md5s), with the encoder's base (the full-lattice one) and details. */
static void check_whole_stream(const uint8_t *b, size_t len, const WssCoded *c, const WssEncodeStats *st)
{
    for (int j = 0; j <= c->levels; j++) {
        WssCoded d;
        int trunc = 1;
        char hex[33] = "";
        CHECK(decode_md5(b, len, j, hex, &d, &trunc) == 0 && !trunc, "decoding level %d", j);
        CHECK(strcmp(hex, st->md5[j]) == 0, "level %d: md5 %s, the encoder's %s", j, hex, st->md5[j]);
        CHECK(d.nbv == c->nbv && !memcmp(d.base_q, c->base_q, 3 * (size_t)c->nbv * sizeof(int32_t)),
              "the decoded base is the encoder's full-lattice base");
        if (j == c->levels) {
            WssSemiRegular *sr = NULL;
            CHECK(wss_sr_create(c->base_tri, c->nbf, c->nbv, c->levels, &sr, NULL, 0) == 0, "topology");
            for (int k = 1; sr && k <= c->levels; k++)
                CHECK(!memcmp(d.coeff[k], c->coeff[k], 3 * (size_t)sr->nv[k] * sizeof(int32_t)),
                      "level %d details", k);
            wss_sr_free(sr);
        }
        wss_coded_free(&d);
    }
}

/* The offset of the base plane in layer l: the end of layer l-1's last
 * packet (the head's end for l = 0). */
static size_t plane_offset(const WssPacketInfo *pk, int32_t n, int layer, size_t head_end)
{
    size_t off = head_end;
    for (int32_t i = 0; i < n; i++)
        if (pk[i].layer == layer - 1)
            off = pk[i].offset + pk[i].length;
    return off;
}

static void test_full(void)
{
    WssCoded c;
    WssEncodeStats st;
    CHECK(encode(WSS_SHAPE_TORUS, 1200, 2, 5, &c, &st) == 0, "encoding a torus");
    CHECK(c.base_shift > 0 && c.base_shift <= 5, "base shift %d", c.base_shift);
    uint8_t *b = NULL;
    size_t len = 0;
    char err[256] = "";
    CHECK(wss_stream_write(&c, &b, &len, err, sizeof err) == 0, "%s", err);
    WssStreamInfo in;
    CHECK(wss_stream_info(b, len, &in, err, sizeof err) == 0, "%s", err);
    CHECK((in.flags & 1) && in.base_shift == c.base_shift, "flags %d, shift %d", in.flags,
          in.base_shift);
    CHECK(in.base_refine_bytes == 4 + (size_t)c.base_shift * (2 + (3 * (size_t)c.nbv + 7) / 8),
          "%zu refinement bytes", in.base_refine_bytes);
    /* Whole stream: the encoder's base, details and reconstruction. */
    check_whole_stream(b, len, &c, &st);
    /* Rewriting the decoded stream gives the same bytes (the coarse base is
     * a fixed point of coding). */
    {
        WssCoded d;
        int trunc = 0;
        uint8_t *b2 = NULL;
        size_t len2 = 0;
        CHECK(wss_stream_read(b, len, &d, &trunc, err, sizeof err) == 0, "%s", err);
        CHECK(wss_stream_write(&d, &b2, &len2, err, sizeof err) == 0, "%s", err);
        size_t at = 0;
        while (at < len && at < len2 && b[at] == b2[at])
            at++;
        CHECK(len2 == len && at == len, "rewritten: %zu bytes, %zu before, first difference at %zu",
              len2, len, at);
        free(b2);
        wss_coded_free(&d);
    }
    /* Version 0 cannot carry a progressive base. */
    {
        WssWriteOptions o;
        wss_write_default_options(&o);
        o.version = 0;
        uint8_t *b0 = NULL;
        size_t l0 = 0;
        CHECK(wss_stream_write_ex(&c, &o, &b0, &l0, err, sizeof err) == WSS_ERR_INVAL, "v0 refused");
        free(b0);
        o.version = 1;
        o.order = WSS_ORDER_LEVEL;
        CHECK(wss_stream_write_ex(&c, &o, &b0, &l0, err, sizeof err) == WSS_ERR_INVAL,
              "level-major refused");
        free(b0);
    }
    free(b);
    wss_coded_free(&c);
}

/* Every prefix of a small stream: below the head's end an error, from there
 * a decode whose base is within the planes not received. */
static void test_prefixes(void)
{
    WssCoded c;
    WssEncodeStats st;
    CHECK(encode(WSS_SHAPE_SPHERE, 320, 1, 4, &c, &st) == 0, "encoding a sphere");
    uint8_t *b = NULL;
    size_t len = 0;
    char err[256] = "";
    CHECK(wss_stream_write(&c, &b, &len, err, sizeof err) == 0, "%s", err);
    WssStreamInfo in;
    WssPacketInfo pk[4096];
    int32_t np = 0;
    CHECK(wss_stream_packets(b, len, &in, pk, 4096, &np, err, sizeof err) == 0 && np <= 4096, "%s",
          err);
    const size_t head_end = 68 + in.part_bytes[0] + 4;
    const size_t pbytes = 2 + (3 * (size_t)c.nbv + 7) / 8;
    int bad_prefix = 0, bad_base = 0, exact_after = 1;
    for (size_t n = 1; n <= len; n++) {
        WssCoded d;
        int trunc = 0;
        const int rc = wss_stream_read(b, n, &d, &trunc, err, sizeof err);
        if (n < head_end) {
            bad_prefix += rc == 0;
            continue;
        }
        if (rc) {
            bad_prefix++;
            fprintf(stderr, "prefix %zu: %s\n", n, err);
            continue;
        }
        /* Planes complete in this prefix. */
        int got = 0;
        for (int p = 0; p < in.base_shift; p++) {
            const size_t at = plane_offset(pk, np, in.base_first_layer + p, head_end);
            got += at + pbytes <= n;
        }
        const int missing = in.base_shift - got;
        for (int64_t i = 0; i < 3 * (int64_t)c.nbv; i++) {
            const int32_t e = d.base_q[i] - c.base_q[i];
            if (missing == 0 ? e != 0 : (e < 0 ? -e : e) >= (1 << missing) * UNIT)
                bad_base++;
        }
        if (missing == 0 && memcmp(d.base_q, c.base_q, 3 * (size_t)c.nbv * sizeof(int32_t)))
            exact_after = 0;
        WssSemiRegular *sr = NULL;
        CHECK(wss_reconstruct(&d, d.levels, 1, &sr, err, sizeof err) == 0, "prefix %zu: %s", n, err);
        wss_sr_free(sr);
        wss_coded_free(&d);
    }
    CHECK(bad_prefix == 0, "%d prefixes decoded when they should not or failed when they should not",
          bad_prefix);
    CHECK(bad_base == 0 && exact_after, "%d base coordinates outside the planes' interval", bad_base);

    /* Damage: every byte of every plane and of the head, one bit flipped. */
    uint8_t *x = malloc(len);
    int accepted = 0;
    for (int p = -1; p < in.base_shift; p++) {
        const size_t at = p < 0 ? head_end - 4 : plane_offset(pk, np, in.base_first_layer + p, head_end);
        const size_t span = p < 0 ? 4 : pbytes;
        for (size_t k = 0; k < span; k++) {
            memcpy(x, b, len);
            x[at + k] ^= (uint8_t)(1u << (k % 8));
            WssCoded d;
            int trunc = 0;
            if (wss_stream_read(x, len, &d, &trunc, err, sizeof err) == 0)
                accepted++, wss_coded_free(&d);
        }
    }
    CHECK(accepted == 0, "%d damaged refinement bytes accepted", accepted);
    free(x);
    free(b);
    wss_coded_free(&c);
}

/* The base chosen by rate: one of the four candidates (the bounded base,
 * those of the bounds 1/96 and 1/128, and the ceiling's, a quarter of the
 * faces), each encoded here on its own; either way a stream that decodes to
 * the encoder's reconstruction. */
static void test_by_rate(void)
{
    WssMesh m = {0};
    CHECK(wss_shape_make(WSS_SHAPE_TORUS, 2400, &m) == 0, "torus");
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = 1;
    WssCoded a, b;
    WssEncodeStats sa, sb;
    char err[256] = "";
    int32_t cand[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; k++) {
        WssEncodeSettings s2 = s;
        if (k == 1 || k == 2)
            s2.base_bound = k == 1 ? 1.0 / 96.0 : 1.0 / 128.0;
        else if (k == 3)
            s2.base_faces = m.nf / 4 < 200 ? 200 : m.nf / 4 > 2000 ? 2000 : m.nf / 4;
        CHECK(wss_encode(&m, &s2, &a, &sa, err, sizeof err) == 0, "%s", err);
        cand[k] = a.nbf;
        wss_coded_free(&a);
    }
    CHECK(cand[1] >= cand[0] && cand[2] >= cand[1], "tighter bounds keep at least as many faces: %d %d %d",
          cand[0], cand[1], cand[2]);
    CHECK(wss_encode(&m, &s, &a, &sa, err, sizeof err) == 0, "%s", err);
    s.base_by_rate = 1;
    CHECK(wss_encode(&m, &s, &b, &sb, err, sizeof err) == 0, "%s", err);
    CHECK(b.nbf == cand[0] || b.nbf == cand[1] || b.nbf == cand[2] || b.nbf == cand[3],
          "%d base faces by rate, candidates %d %d %d %d", b.nbf, cand[0], cand[1], cand[2], cand[3]);
    uint8_t *bytes = NULL;
    size_t len = 0;
    CHECK(wss_stream_write(&b, &bytes, &len, err, sizeof err) == 0, "%s", err);
    WssCoded d;
    int trunc = 1;
    char hex[33] = "";
    CHECK(decode_md5(bytes, len, 1, hex, &d, &trunc) == 0 && !trunc && !strcmp(hex, sb.md5[1]),
          "the chosen stream decodes to its encoder's reconstruction");
    wss_coded_free(&d);
    free(bytes);
    wss_coded_free(&a);
    wss_coded_free(&b);
    wss_mesh_free(&m);
}

/* Two spheres touching at one vertex (coincident parts): the encoder moves
 * one of the two shared base vertices a unit away, so they share their
 * coarse point at any shift. Their canonical keys (SPEC 8.2: triangle
 * counts and sums) still differ, so the progressive base keeps the default
 * shift (it used to drop to 0), the whole stream decodes to the encoder's
 * reconstruction with the encoder's base, and every prefix decodes. */
static void test_shared_coarse_point(void)
{
    WssMesh m = {0};
    CHECK(touching_spheres(&m) == 0, "two touching spheres");
    WssEncodeSettings s;
    wss_encode_default_settings(&s);
    s.levels = 2;
    WssCoded c;
    WssEncodeStats st;
    char err[256] = "";
    CHECK(wss_encode(&m, &s, &c, &st, err, sizeof err) == 0, "%s", err);
    CHECK(c.base_shift == s.base_shift, "base shift %d, asked %d", c.base_shift, s.base_shift);
    /* The test means something only if two base vertices share a coarse point. */
    int shared = 0;
    for (int32_t v = 0; v < c.nbv && !shared; v++)
        for (int32_t w = v + 1; w < c.nbv && !shared; w++) {
            int same = 1;
            for (int k = 0; k < 3; k++)
                same &= (c.base_q[3 * v + k] / UNIT) >> c.base_shift ==
                        (c.base_q[3 * w + k] / UNIT) >> c.base_shift;
            shared = same;
        }
    CHECK(shared, "two base vertices share a coarse point");
    uint8_t *b = NULL;
    size_t len = 0;
    CHECK(wss_stream_write(&c, &b, &len, err, sizeof err) == 0, "%s", err);
    check_whole_stream(b, len, &c, &st);
    /* Prefixes from the end of the base chunk on (the head and beyond). */
    WssStreamInfo in;
    CHECK(wss_stream_info(b, len, &in, err, sizeof err) == 0, "%s", err);
    const size_t first = in.header_bytes + in.part_bytes[0] + 4;
    int bad = 0;
    for (size_t n = first; n < len && !bad; n += 37) {
        WssCoded d;
        int trunc = 0;
        char hex[33] = "";
        bad = decode_md5(b, n, -1, hex, &d, &trunc) != 0;
        CHECK(!bad, "the %zu-byte prefix decodes", n);
        wss_coded_free(&d);
    }
    free(b);
    wss_coded_free(&c);
    wss_mesh_free(&m);
}

int main(void)
{
    test_shared_coarse_point();
    test_by_rate();
    test_full();
    test_prefixes();
    if (!failures)
        printf("test_stream_base: ok\n");
    return failures != 0;
}
