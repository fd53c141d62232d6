/* Tests of the version-0 stream (wss_stream_write / wss_stream_read /
 * wss_stream_info): exact round trips of hand-built coded meshes, every
 * truncation length, and hand-damaged streams (bad magic, version, checksums,
 * counts, chunk contents) that must be rejected with WSS_ERR_CORRUPT. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_codec.h"
#include "coded_base.h"

static uint64_t rng = 777;
static uint32_t rnd(void)
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(rng >> 32);
}

/* CRC-32 bit by bit, straight from the polynomial (independent of the
 * table-driven one in the codec). */
static uint32_t crc32_bitwise(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

/* A chunk's checksum: CRC-32 of its length field followed by its payload
 * (the checksum field between them is left out). */
static uint32_t chunk_crc_of(const uint8_t *chunk, size_t payload_len)
{
    uint8_t *tmp = malloc(4 + payload_len);
    memcpy(tmp, chunk, 4);
    memcpy(tmp + 4, chunk + 8, payload_len);
    const uint32_t c = crc32_bitwise(tmp, 4 + payload_len);
    free(tmp);
    return c;
}

/* This file tests version 0, which wss_stream_write no longer writes by default. */
static int write_v0(const WssCoded *c, uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    WssWriteOptions o;
    wss_write_default_options(&o);
    o.version = 0;
    return wss_stream_write_ex(c, &o, bytes, len, err, errlen);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

#define HEADER 56

/* A coded mesh over a procedural shape: the base in Draco's order, random
 * coefficients (mostly small, some zero runs, a few near the limit). */
static int make_coded(WssShape shape, int faces, int levels, int32_t quant_step, WssCoded *c)
{
    size_t n[WSS_MAX_LEVELS + 1];
    const int rc = coded_levels_make(shape, faces, levels, quant_step, c, n);
    if (rc)
        return rc;
    const int32_t limit = INT32_MAX / quant_step;
    for (int j = 1; j <= levels; j++) {
        for (size_t i = 0; i < n[j]; i++) {
            const uint32_t r = rnd();
            int32_t v;
            if (r % 100 < 60u + 5u * (uint32_t)j)
                v = 0;
            else if (r % 1000 == 7)
                v = (int32_t)(rnd() % (uint32_t)limit);
            else
                v = (int32_t)(rnd() % 9);
            c->coeff[j][i] = (rnd() & 1) ? -v : v;
        }
        /* A run of zeros and the extremes, at the start of each level. */
        for (size_t i = 0; i < n[j] && i < 30; i++)
            c->coeff[j][i] = 0;
        if (n[j] > 40)
            c->coeff[j][31] = limit, c->coeff[j][32] = -limit;
    }
    return 0;
}

static int same_coded(const WssCoded *a, const WssCoded *b, int levels)
{
    if (memcmp(&a->lattice, &b->lattice, sizeof a->lattice) || a->nbv != b->nbv || a->nbf != b->nbf ||
        a->quant_step != b->quant_step || memcmp(a->base_q, b->base_q, 12 * (size_t)a->nbv) ||
        memcmp(a->base_tri, b->base_tri, 12 * (size_t)a->nbf))
        return 0;
    WssSemiRegular *sr = NULL;
    if (wss_sr_create(a->base_tri, a->nbf, a->nbv, levels, &sr, NULL, 0))
        return 0;
    int ok = 1;
    for (int j = 1; j <= levels && ok; j++)
        ok = a->coeff[j] && b->coeff[j] &&
             !memcmp(a->coeff[j], b->coeff[j], 12 * (size_t)sr->nv[j]);
    wss_sr_free(sr);
    return ok;
}

static void test_round_trip(WssShape shape, int faces, int levels, int32_t qs)
{
    WssCoded c;
    const char *name = wss_shape_name(shape);
    if (make_coded(shape, faces, levels, qs, &c)) {
        CHECK(0, "%s: could not build the coded mesh", name);
        return;
    }
    uint8_t *bytes = NULL;
    size_t len = 0;
    char err[256] = "";
    int rc = write_v0(&c, &bytes, &len, err, sizeof err);
    CHECK(rc == 0, "%s: write: %s", name, err);
    if (rc) {
        wss_coded_free(&c);
        return;
    }
    WssCoded d;
    int truncated = -1;
    rc = wss_stream_read(bytes, len, &d, &truncated, err, sizeof err);
    CHECK(rc == 0 && truncated == 0, "%s: read: %s", name, err);
    CHECK(!rc && d.levels == levels && same_coded(&c, &d, levels), "%s: round trip differs", name);
    wss_coded_free(&d);

    WssStreamInfo info;
    rc = wss_stream_info(bytes, len, &info, err, sizeof err);
    CHECK(rc == 0, "%s: info: %s", name, err);
    size_t sum = info.header_bytes;
    for (int j = 0; j <= levels; j++) {
        sum += info.part_bytes[j];
        CHECK(info.part_crc_ok[j] == 1, "%s: part %d checksum", name, j);
    }
    CHECK(sum == len && info.complete_levels == levels && info.trailing_bytes == 0 &&
              info.base_decoded && info.nbv == c.nbv && info.nbf == c.nbf,
          "%s: info does not add up", name);
    /* The level sizes are the semi-regular mesh's. */
    WssSemiRegular *sr = NULL;
    if (!wss_sr_create(c.base_tri, c.nbf, c.nbv, levels, &sr, NULL, 0)) {
        for (int j = 0; j <= levels; j++)
            CHECK(info.nv[j] == sr->nv[j] && info.nf[j] == sr->nf[j], "%s: level %d size", name, j);
        wss_sr_free(sr);
    }
    printf("%-7s base %4d faces, %4d vertices: header %zu, base %zu bytes (%.2f /vertex)", name, c.nbf,
           c.nbv, info.header_bytes, info.part_bytes[0], (double)info.part_bytes[0] / c.nbv);
    for (int j = 1; j <= levels; j++)
        printf(", L%d %zu (%.2f bits/coefficient)", j, info.part_bytes[j],
               8.0 * (double)info.part_bytes[j] / (3.0 * info.nv[j]));
    printf("\n");

    /* A base in any other order than Draco's is refused: its coefficients
     * would land on the wrong vertices. */
    int32_t t[3];
    memcpy(t, c.base_tri, sizeof t);
    memmove(c.base_tri, c.base_tri + 3, 12 * (size_t)(c.nbf - 1));
    memcpy(c.base_tri + 3 * (size_t)(c.nbf - 1), t, sizeof t);
    uint8_t *b2 = NULL;
    size_t l2 = 0;
    CHECK(write_v0(&c, &b2, &l2, err, sizeof err) == WSS_ERR_INVAL && !b2,
          "%s: a base out of the coder's order is written", name);
    free(bytes);
    wss_coded_free(&c);
}

/* Every prefix of a stream: a cut inside the header or base fails cleanly,
 * a cut after it returns the complete levels with truncated = 1. */
static void test_truncation(void)
{
    WssCoded c;
    if (make_coded(WSS_SHAPE_TORUS, 60, 3, 64, &c)) {
        CHECK(0, "torus");
        return;
    }
    uint8_t *bytes;
    size_t len;
    char err[256];
    if (write_v0(&c, &bytes, &len, err, sizeof err)) {
        CHECK(0, "write: %s", err);
        return;
    }
    WssStreamInfo info;
    wss_stream_info(bytes, len, &info, err, sizeof err);
    size_t end[WSS_MAX_LEVELS + 1];
    end[0] = info.header_bytes + info.part_bytes[0];
    for (int j = 1; j <= c.levels; j++)
        end[j] = end[j - 1] + info.part_bytes[j];
    for (size_t cut = 0; cut < len; cut++) {
        uint8_t *t = malloc(cut ? cut : 1); /* exactly cut bytes, for ASan */
        memcpy(t, bytes, cut);
        WssCoded d;
        int truncated = -1;
        err[0] = '\0';
        const int rc = wss_stream_read(cut ? t : NULL, cut, &d, &truncated, err, sizeof err);
        if (cut < end[0]) {
            CHECK(rc == WSS_ERR_CORRUPT && err[0], "cut %zu inside the header or base: %s", cut,
                  wss_strerror(rc));
        } else {
            int complete = 0;
            while (complete < c.levels && end[complete + 1] <= cut)
                complete++;
            CHECK(rc == 0 && truncated == 1 && d.levels == complete, "cut %zu: rc %d, levels %d of %d",
                  cut, rc, d.levels, complete);
            CHECK(!rc && same_coded(&c, &d, complete), "cut %zu: the complete levels differ", cut);
        }
        wss_coded_free(&d);
        free(t);
    }
    printf("truncation: %zu prefixes checked\n", len);
    free(bytes);
    wss_coded_free(&c);
}

static int read_rc(const uint8_t *b, size_t len, char *err, size_t errlen, int *truncated)
{
    WssCoded d;
    int t = 0;
    const int rc = wss_stream_read(b, len, &d, &t, err, errlen);
    wss_coded_free(&d);
    if (truncated)
        *truncated = t;
    return rc;
}

static void expect_corrupt(const char *what, const uint8_t *b, size_t len, const char *needle)
{
    char err[256] = "";
    const int rc = read_rc(b, len, err, sizeof err, NULL);
    CHECK(rc == WSS_ERR_CORRUPT, "%s: %s (%s)", what, wss_strerror(rc), err);
    CHECK(!needle || strstr(err, needle), "%s: the message \"%s\" does not say \"%s\"", what, err,
          needle);
}

static void test_damage(void)
{
    WssCoded c;
    if (make_coded(WSS_SHAPE_SPHERE, 80, 2, 16, &c)) {
        CHECK(0, "sphere");
        return;
    }
    uint8_t *bytes;
    size_t len;
    char err[256];
    if (write_v0(&c, &bytes, &len, err, sizeof err)) {
        CHECK(0, "write: %s", err);
        return;
    }
    CHECK(get32(bytes + 52) == crc32_bitwise(bytes, 52), "header checksum is not CRC-32");
    uint8_t *t = malloc(len + 16);
    const size_t base_at = HEADER, base_len = get32(bytes + HEADER);
    const size_t l1_at = HEADER + 8 + base_len, l1_len = get32(bytes + l1_at);
    CHECK(get32(bytes + l1_at + 4) == chunk_crc_of(bytes + l1_at, l1_len),
          "chunk checksum is not CRC-32 over length and payload");

#define FRESH() memcpy(t, bytes, len)
#define FIX_HEADER() put32(t + 52, crc32_bitwise(t, 52))
    FRESH(), t[0] = 'X';
    expect_corrupt("bad magic", t, len, "magic");
    FRESH(), t[4] = 1;
    expect_corrupt("bad version, stale checksum", t, len, "version");
    FRESH(), t[4] = 1, FIX_HEADER();
    expect_corrupt("bad version", t, len, "version");
    FRESH(), t[20] ^= 4;
    expect_corrupt("header byte flipped", t, len, "header checksum");
    FRESH(), put32(t + 44, 1u << 30), FIX_HEADER();
    expect_corrupt("huge vertex count", t, len, "counts");
    FRESH(), put32(t + 48, c.nbf + 1), FIX_HEADER();
    expect_corrupt("face count off by one", t, len, "header says");
    FRESH(), t[7] = 9, FIX_HEADER();
    expect_corrupt("too many levels", t, len, "levels");
    FRESH(), put32(t + 40, 0), FIX_HEADER();
    expect_corrupt("zero quantisation step", t, len, "quantisation");
    FRESH(), t[5] = 1, FIX_HEADER();
    expect_corrupt("unknown flags", t, len, "flags");
    FRESH(), t[base_at + 8 + base_len / 2] ^= 0x10;
    expect_corrupt("base byte flipped", t, len, "base mesh checksum");
    FRESH(), t[l1_at + 8 + l1_len / 2] ^= 0x01;
    expect_corrupt("level byte flipped", t, len, "level 1: the checksum");
    FRESH(), t[l1_at + 4] ^= 0x80;
    expect_corrupt("level checksum flipped", t, len, "checksum");
    /* Garbage with a valid checksum: the coefficient decoder must notice. */
    FRESH();
    for (size_t i = 0; i < l1_len; i++)
        t[l1_at + 8 + i] = (uint8_t)(0xFF - i);
    put32(t + l1_at + 4, chunk_crc_of(t + l1_at, l1_len));
    expect_corrupt("level garbage", t, len, "level 1");
    /* A valid but too short chunk for its coefficients. */
    FRESH();
    memmove(t + l1_at + 8 + l1_len / 2, t + l1_at + 8 + l1_len, len - (l1_at + 8 + l1_len));
    put32(t + l1_at, (uint32_t)(l1_len - l1_len / 2));
    put32(t + l1_at + 4, chunk_crc_of(t + l1_at, l1_len - l1_len / 2));
    expect_corrupt("level chunk cut and re-checksummed", t, len - l1_len / 2, "level 1");
    FRESH(), memset(t + len, 0, 16);
    expect_corrupt("trailing bytes", t, len + 3, "follow");
    expect_corrupt("empty", NULL, 0, NULL);
    expect_corrupt("text", (const uint8_t *)"OFF\n3 1 0\n", 10, "magic");

    /* Random single-bit flips anywhere: rejected, or read as a truncated
     * stream when the flip lengthens a level chunk past the end. */
    int rejected = 0, as_truncated = 0;
    for (int trial = 0; trial < 2000; trial++) {
        FRESH();
        t[rnd() % len] ^= (uint8_t)(1u << (rnd() % 8));
        int truncated = 0;
        const int rc = read_rc(t, len, err, sizeof err, &truncated);
        if (rc == WSS_ERR_CORRUPT)
            rejected++;
        else if (rc == 0 && truncated)
            as_truncated++;
        else
            CHECK(0, "trial %d: a damaged stream reads as whole (rc %d)", trial, rc);
    }
    printf("damage: 2000 bit flips, %d rejected, %d read as truncated\n", rejected, as_truncated);
    free(t);
    free(bytes);
    wss_coded_free(&c);
}

static void test_bad_write(void)
{
    WssCoded c;
    if (make_coded(WSS_SHAPE_DISK, 50, 1, 1000, &c))
        return;
    uint8_t *b = NULL;
    size_t len = 0;
    char err[256];
    c.coeff[1][5] = INT32_MAX / 1000 + 1;
    CHECK(write_v0(&c, &b, &len, err, sizeof err) == WSS_ERR_LIMIT && !b,
          "a coefficient beyond 2^31 / step is written");
    c.coeff[1][5] = 0;
    c.quant_step = 0;
    CHECK(write_v0(&c, &b, &len, err, sizeof err) == WSS_ERR_INVAL, "step 0 is written");
    c.quant_step = 1000;
    c.levels = 2; /* no coefficients for level 2 */
    CHECK(write_v0(&c, &b, &len, err, sizeof err) == WSS_ERR_INVAL, "missing level");
    c.levels = 0;
    CHECK(write_v0(&c, &b, &len, err, sizeof err) == 0, "base only: %s", err);
    WssCoded d;
    int truncated;
    CHECK(wss_stream_read(b, len, &d, &truncated, err, sizeof err) == 0 && d.levels == 0 &&
              !truncated && same_coded(&c, &d, 0),
          "base-only round trip: %s", err);
    wss_coded_free(&d);
    free(b);
    wss_coded_free(&c);
}

int main(void)
{
    const int32_t q[9] = {0, 0, 0, 256, 0, 0, 0, 256, 0}, tri[3] = {0, 1, 2};
    uint8_t *b = NULL;
    size_t len = 0;
    if (wss_base_encode(q, 3, tri, 1, &b, &len, NULL, 0) == WSS_ERR_UNSUPPORTED) {
        printf("this build has no Draco, so no stream can be written: skipped\n");
        return 77;
    }
    free(b);
    test_round_trip(WSS_SHAPE_SPHERE, 80, 3, 256);
    test_round_trip(WSS_SHAPE_TORUS, 200, 2, 1);
    test_round_trip(WSS_SHAPE_DISK, 100, 3, 37);
    test_round_trip(WSS_SHAPE_BOX, 100, 2, 4096);
    test_round_trip(WSS_SHAPE_GENUS3, 300, 1, 128);
    test_truncation();
    test_damage();
    test_bad_write();
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all stream checks passed\n");
    return 0;
}
