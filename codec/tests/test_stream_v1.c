/* Tests of the embedded version-1 stream (conformance/SPEC.md, section 10).
 *   test_stream_v1            round trips under every writer option, the
 *                             reference decoder against the fast one, every
 *                             truncation length, layer and level limits, region
 *                             decodes against the full decode, random damage
 *   test_stream_v1 reject     hand-made bad streams that must be rejected
 *   test_stream_v1 seeds DIR  writes small streams (a fuzzing corpus) into DIR */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "wss_codec.h"
#include "coded_base.h"

static uint64_t rng = 4242;
static uint32_t rnd(void)
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(rng >> 32);
}

/* CRC-32 bit by bit, independent of the codec's table. */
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

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static void put32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

#define HEADER 68

/* A coded mesh over a procedural shape, the base in Draco's order, with
 * random details whose size falls with the level, like a real encoder's. */
static int make_coded(WssShape shape, int faces, int levels, int32_t quant_step, WssCoded *c)
{
    size_t n[WSS_MAX_LEVELS + 1];
    const int rc = coded_levels_make(shape, faces, levels, quant_step, c, n);
    if (rc)
        return rc;
    for (int j = 1; j <= levels; j++) {
        for (size_t i = 0; i < n[j]; i++) {
            const uint32_t r = rnd();
            const int big = (int)(r % 8) < 6 - j; /* fewer large values at fine levels */
            int32_t v = (int32_t)(rnd() % (big ? 200u : 5u));
            if (i % 3)
                v /= 3; /* tangents smaller than normals */
            c->coeff[j][i] = (rnd() & 1) ? -v : v;
        }
    }
    return 0;
}

static int32_t nv_of(const WssCoded *c, int j)
{
    WssSemiRegular *sr = NULL;
    if (wss_sr_create(c->base_tri, c->nbf, c->nbv, j, &sr, NULL, 0))
        return -1;
    const int32_t n = sr->nv[j];
    wss_sr_free(sr);
    return n;
}

static int same_coeff(const WssCoded *a, const WssCoded *b, int levels)
{
    if (a->quant_step != b->quant_step || a->nbv != b->nbv || a->nbf != b->nbf)
        return 0;
    for (int j = 1; j <= levels; j++)
        if (!a->coeff[j] || !b->coeff[j] ||
            memcmp(a->coeff[j], b->coeff[j], 12 * (size_t)nv_of(a, j)))
            return 0;
    return 1;
}

/* Every decoded value is the true one with its low bits (below some plane)
 * cleared: what an embedded decoder without midpoints must give. */
static int is_bit_prefix(int32_t dec, int32_t truth)
{
    if (!dec)
        return 1;
    if ((dec < 0) != (truth < 0))
        return 0;
    const uint32_t d = dec < 0 ? (uint32_t)-dec : (uint32_t)dec;
    const uint32_t t = truth < 0 ? (uint32_t)-truth : (uint32_t)truth;
    for (int p = 0; p < 31; p++)
        if ((t & ~((1u << p) - 1)) == d)
            return 1;
    return 0;
}

/* Border precincts and the coarse levels coded whole (SPEC 10.3) in the
 * streams write_v1 writes. */
static int g_border = 1, g_whole = 1;

static int write_v1(const WssCoded *c, int order, int regions, int ls, int ts, uint8_t **b,
                    size_t *len)
{
    WssWriteOptions o;
    wss_write_default_options(&o);
    o.order = order, o.regions = regions, o.level_shift = ls, o.tangent_shift = ts;
    o.border = g_border;
    o.whole = g_whole;
    char err[256] = "";
    const int rc = wss_stream_write_ex(c, &o, b, len, err, sizeof err);
    if (rc)
        fprintf(stderr, "write: %s\n", err);
    return rc;
}

static void test_round_trips(const WssCoded *c)
{
    for (int order = 0; order < 2; order++)
        for (int regions = 1; regions <= 9; regions += 8)
            for (int ls = 0; ls <= 1; ls++)
                for (int ts = 0; ts <= 2; ts += 2) {
                    uint8_t *b = NULL;
                    size_t len = 0;
                    g_border = ls == 1 || order == 1; /* both kinds of stream */
                    g_whole = ts == 0 || regions == 1;
                    const int wrc = write_v1(c, order, regions, ls, ts, &b, &len);
                    g_border = 1, g_whole = 1;
                    if (wrc) {
                        CHECK(0, "write failed");
                        continue;
                    }
                    for (int ref = 0; ref < 2; ref++) {
                        WssReadOptions ro;
                        wss_read_default_options(&ro);
                        ro.reference = ref;
                        WssCoded d;
                        WssReadStatus st;
                        char err[256] = "";
                        const int rc = wss_stream_read_ex(b, len, &ro, &d, &st, err, sizeof err);
                        CHECK(rc == 0 && !st.truncated && st.bytes_used == len &&
                                  d.levels == c->levels && same_coeff(c, &d, c->levels),
                              "order %d regions %d shifts %d %d reference %d: %s", order, regions,
                              ls, ts, ref, err);
                        wss_coded_free(&d);
                    }
                    WssStreamInfo info;
                    char err[256] = "";
                    CHECK(wss_stream_info(b, len, &info, err, sizeof err) == 0 && info.version == 1 &&
                              info.complete_levels == c->levels && info.trailing_bytes == 0,
                          "info: %s", err);
                    free(b);
                }
}

/* Every prefix decodes (or, shorter than header and base, is refused), and
 * gives bit-plane prefixes of the true values; more bytes never decode fewer
 * packets; the prefixes also synthesise. */
static void test_truncations(const WssCoded *c, int order)
{
    uint8_t *b = NULL;
    size_t len = 0;
    if (write_v1(c, order, 5, 1, 1, &b, &len)) {
        CHECK(0, "write failed");
        return;
    }
    const size_t base_end = HEADER + 8 + get32(b + HEADER);
    int32_t last_packets = -1;
    size_t checked = 0;
    for (size_t cut = 0; cut <= len; cut++) {
        uint8_t *t = malloc(cut ? cut : 1);
        memcpy(t, b, cut);
        WssReadOptions ro;
        wss_read_default_options(&ro);
        ro.midpoint = 0;
        WssCoded d;
        WssReadStatus st;
        char err[256] = "";
        int rc = wss_stream_read_ex(cut ? t : NULL, cut, &ro, &d, &st, err, sizeof err);
        if (cut < base_end) {
            CHECK(rc == WSS_ERR_CORRUPT, "cut %zu inside header or base: rc %d", cut, rc);
        } else {
            CHECK(rc == 0 && st.truncated == (cut < len) && st.bytes_used <= cut,
                  "cut %zu: rc %d truncated %d used %zu: %s", cut, rc, st.truncated, st.bytes_used,
                  err);
            CHECK(st.packets_decoded >= last_packets, "cut %zu: fewer packets than before", cut);
            last_packets = st.packets_decoded;
            int ok = 1;
            for (int j = 1; j <= d.levels && ok && !rc; j++) {
                const int32_t n = 3 * nv_of(c, j);
                for (int32_t i = 0; i < n && ok; i++)
                    ok = is_bit_prefix(d.coeff[j][i], c->coeff[j][i]);
            }
            CHECK(ok, "cut %zu: a decoded value is not a bit-plane prefix of the true one", cut);
            wss_coded_free(&d);
            if (cut % 97 == 0 || cut == len) {
                /* With midpoints, and through the synthesis. */
                wss_read_default_options(&ro);
                rc = wss_stream_read_ex(t, cut, &ro, &d, &st, err, sizeof err);
                WssSemiRegular *sr = NULL;
                if (!rc)
                    rc = wss_reconstruct(&d, d.levels, 1, &sr, err, sizeof err);
                CHECK(rc == 0, "cut %zu: midpoint decode and synthesis: %s", cut, err);
                wss_sr_free(sr);
                wss_coded_free(&d);
            }
            checked++;
        }
        free(t);
    }
    printf("order %d: %zu bytes, %zu prefixes decoded\n", order, len, checked);
    free(b);
}

/* The finest level of c with a nonzero coefficient (0: none). */
static int finest_significant(const WssCoded *c)
{
    int k = 0;
    for (int j = 1; j <= c->levels; j++)
        for (int64_t i = 0; i < 3 * (int64_t)nv_of(c, j) && k < j; i++)
            if (c->coeff[j][i])
                k = j;
    return k;
}

/* max_layer k gives the same values as the prefix ending after section k
 * (quality-major), and max_level the full decode's coarser levels. */
static void test_limits(const WssCoded *c)
{
    uint8_t *b = NULL;
    size_t len = 0;
    if (write_v1(c, WSS_ORDER_QUALITY, 5, 1, 1, &b, &len)) {
        CHECK(0, "write failed");
        return;
    }
    WssStreamInfo info;
    char err[256] = "";
    wss_stream_info(b, len, &info, err, sizeof err);
    for (int k = 0; k < info.nlayers; k += 3) {
        WssReadOptions ro;
        wss_read_default_options(&ro);
        ro.midpoint = 0;
        ro.max_layer = k;
        WssCoded a, p;
        WssReadStatus st;
        int rc = wss_stream_read_ex(b, len, &ro, &a, &st, err, sizeof err);
        CHECK(rc == 0 && st.layers_complete == k + 1, "max layer %d: %s", k, err);
        /* The prefix up to the end of layer k's packets: the bytes the
         * decoder reported using. */
        ro.max_layer = -1;
        const size_t used = st.bytes_used;
        /* The prefix goes on to every level with a decoded packet only when
         * asked (the default stops at the finest significant one). */
        ro.stop_level = 0;
        rc = rc ? rc : wss_stream_read_ex(b, used, &ro, &p, &st, err, sizeof err);
        CHECK(rc == 0 && same_coeff(&a, &p, c->levels), "max layer %d against its prefix", k);
        wss_coded_free(&p);
        /* By default: the same coefficients down to the finest level with a
         * nonzero one, and nothing finer. */
        ro.stop_level = 1;
        const int sig = finest_significant(&a);
        rc = rc ? rc : wss_stream_read_ex(b, used, &ro, &p, &st, err, sizeof err);
        CHECK(rc == 0 && (st.truncated ? p.levels == sig : p.levels == c->levels) &&
                  same_coeff(&a, &p, p.levels),
              "max layer %d: its prefix stops at level %d, the finest significant is %d", k,
              p.levels, sig);
        wss_coded_free(&a);
        wss_coded_free(&p);
    }
    for (int L = 0; L < c->levels; L++) {
        WssReadOptions ro;
        wss_read_default_options(&ro);
        ro.max_level = L;
        WssCoded a;
        const int rc = wss_stream_read_ex(b, len, &ro, &a, NULL, err, sizeof err);
        CHECK(rc == 0 && a.levels == L && same_coeff(c, &a, L), "max level %d: %s", L, err);
        wss_coded_free(&a);
    }
    free(b);
}

/* Positions of every vertex of the exact faces, at every level, against the
 * full decode's. */
static int exact_faces_match(const WssSemiRegular *full, const WssSemiRegular *part,
                             const uint8_t *exact, int levels, int32_t *nexact)
{
    *nexact = 0;
    for (int32_t t = 0; t < full->nbf; t++) {
        if (!exact[t])
            continue;
        (*nexact)++;
        for (int j = 0; j <= levels; j++) {
            const int32_t n = 1 << j;
            for (int32_t v = 0; v <= n; v++)
                for (int32_t u = 0; u + v <= n; u++) {
                    const int32_t id = wss_sr_vertex(full, j, t, u, v);
                    if (memcmp(full->pos[j] + 3 * (size_t)id, part->pos[j] + 3 * (size_t)id, 12))
                        return 0;
                }
        }
    }
    return 1;
}

static void test_regions(const WssCoded *c, int regions, int border, int whole_levels)
{
    uint8_t *b = NULL;
    size_t len = 0;
    g_border = border, g_whole = whole_levels;
    const int wrc = write_v1(c, WSS_ORDER_QUALITY, regions, 1, 1, &b, &len);
    g_border = 1, g_whole = 1;
    if (wrc) {
        CHECK(0, "write failed");
        return;
    }
    char err[256] = "";
    WssCoded full;
    WssSemiRegular *sf = NULL;
    int rc = wss_stream_read_ex(b, len, NULL, &full, NULL, err, sizeof err);
    rc = rc ? rc : wss_reconstruct(&full, full.levels, 1, &sf, err, sizeof err);
    CHECK(rc == 0, "full decode: %s", err);
    const int32_t nr = full.nregions;
    uint8_t *mask = calloc((size_t)nr, 1), *exact = malloc((size_t)full.nbf);
    for (int pass = 0; pass < 3 && !rc; pass++) {
        /* One region, the first half, every other region. */
        for (int32_t r = 0; r < nr; r++)
            mask[r] = pass == 0 ? r == nr / 2 : pass == 1 ? r < nr / 2 : r % 2;
        for (int mode = 0; mode < 4; mode++) {
            /* With and without the margin; the synthesis on every face, or
             * restricted to what the asked faces need (SPEC 10.7). */
            const int margin = mode & 1, whole = !(mode & 2);
            WssReadOptions ro;
            wss_read_default_options(&ro);
            ro.region_mask = mask;
            ro.region_count = nr;
            ro.margin = margin;
            ro.whole_synthesis = whole;
            WssCoded d;
            WssReadStatus st;
            WssSemiRegular *sp = NULL;
            int r2 = wss_stream_read_ex(b, len, &ro, &d, &st, err, sizeof err);
            r2 = r2 ? r2 : wss_reconstruct(&d, d.levels, 1, &sp, err, sizeof err);
            CHECK(r2 == 0, "region decode: %s", err);
            if (r2)
                continue;
            int asked_in = 1;
            for (int32_t r = 0; r < nr; r++)
                asked_in &= !mask[r] || d.region_decoded[r];
            CHECK(asked_in, "an asked region was not decoded");
            wss_region_exact_faces(&d, d.region_decoded, exact);
            int32_t ne = 0;
            CHECK(exact_faces_match(sf, sp, exact, d.levels, &ne),
                  "pass %d margin %d whole %d: an exact face differs from the full decode", pass,
                  margin, whole);
            CHECK(whole == !d.face_levels, "face_levels set with whole synthesis %d", whole);
            if (margin) {
                /* With the margin, every face of an asked region is exact. */
                int all = 1;
                for (int32_t t = 0; t < d.nbf; t++)
                    all &= !mask[d.face_region[t]] || exact[t];
                CHECK(all, "pass %d whole %d: a face of an asked region is not exact", pass, whole);
            }
            int32_t nd = 0;
            for (int32_t r = 0; r < nr; r++)
                nd += d.region_decoded[r];
            printf("regions %d, border %d: pass %d margin %d whole %d: %d of %d regions decoded, "
                   "%d of %d faces exact, %d packets decoded, %d skipped\n",
                   nr, border, pass, margin, whole, nd, nr, ne, d.nbf, st.packets_decoded,
                   st.packets_skipped);
            /* A restricted synthesis's coefficients and positions share one
             * block of pages: each stays mapped and unchanged when the
             * other's owner is freed first. */
            const int levels = d.levels;
            int32_t nvj[WSS_MAX_LEVELS + 1];
            for (int j = 0; j <= levels; j++)
                nvj[j] = sp->nv[j];
            uint64_t before = 0, after = 0;
            for (int j = 1; j <= levels; j++)
                for (int64_t i = 0; i < 3 * (int64_t)nvj[j]; i++)
                    before = before * 31 + (uint32_t)(pass % 2 ? d.coeff[j][i] : sp->pos[j][i]);
            if (pass % 2)
                wss_sr_free(sp);
            else
                wss_coded_free(&d);
            for (int j = 1; j <= levels; j++)
                for (int64_t i = 0; i < 3 * (int64_t)nvj[j]; i++)
                    after = after * 31 + (uint32_t)(pass % 2 ? d.coeff[j][i] : sp->pos[j][i]);
            CHECK(before == after, "pass %d margin %d whole %d: values changed when the %s was freed",
                  pass, margin, whole, pass % 2 ? "mesh" : "coded mesh");
            if (pass % 2)
                wss_coded_free(&d);
            else
                wss_sr_free(sp);
        }
    }
    /* Prefixes: the region decode of the first half of the regions against
     * the full decode of the same bytes, on every face it reports exact (a
     * prefix may stop below the level its mesh was built for, and the
     * synthesis then takes a mesh and a scratch of its own). */
    for (int cut = 0; cut < 3 && !rc; cut++) {
        const size_t n = len >> (cut == 0 ? 4 : cut == 1 ? 3 : 1); /* 1/16, 1/8, 1/2 */
        WssCoded pf, d;
        WssSemiRegular *spf = NULL, *sp = NULL;
        for (int32_t r = 0; r < nr; r++)
            mask[r] = r < nr / 2;
        WssReadOptions ro;
        wss_read_default_options(&ro);
        ro.region_mask = mask;
        ro.region_count = nr;
        int r2 = wss_stream_read_ex(b, n, NULL, &pf, NULL, err, sizeof err);
        if (r2) {
            /* A prefix ending inside the base: both refuse it. */
            CHECK(wss_stream_read_ex(b, n, &ro, &d, NULL, err, sizeof err) != 0,
                  "prefix %zu: the region decode reads what the full one refuses", n);
            continue;
        }
        r2 = wss_reconstruct(&pf, pf.levels, 1, &spf, err, sizeof err);
        CHECK(r2 == 0, "prefix %zu: full decode: %s", n, err);
        int r3 = r2 ? r2 : wss_stream_read_ex(b, n, &ro, &d, NULL, err, sizeof err);
        r3 = r3 ? r3 : wss_reconstruct(&d, d.levels, 1, &sp, err, sizeof err);
        CHECK(r3 == 0, "prefix %zu: region decode: %s", n, err);
        if (!r3) {
            CHECK(d.levels == pf.levels, "prefix %zu: %d levels, the full decode %d", n, d.levels,
                  pf.levels);
            wss_region_exact_faces(&d, d.region_decoded, exact);
            int32_t ne = 0;
            CHECK(d.levels != pf.levels || exact_faces_match(spf, sp, exact, d.levels, &ne),
                  "prefix %zu: an exact face differs from the full decode", n);
            int all = 1;
            for (int32_t t = 0; t < d.nbf; t++)
                all &= !mask[d.face_region[t]] || exact[t];
            CHECK(all, "prefix %zu: a face of an asked region is not exact", n);
            printf("regions %d, border %d: prefix of %zu bytes, level %d: %d of %d faces exact\n",
                   nr, border, n, d.levels, ne, d.nbf);
            wss_sr_free(sp);
            wss_coded_free(&d);
        }
        wss_sr_free(spf);
        wss_coded_free(&pf);
    }
    free(mask);
    free(exact);
    wss_sr_free(sf);
    wss_coded_free(&full);
    free(b);
}

/* Random bit flips: refused as damaged, or read as a truncated stream (a
 * flip in a table's length can push its end past the stream's). Never a
 * complete decode. */
/* The coarse levels coded whole (SPEC 10.3, header flag bit 2): below the
 * first level with border precincts every packet but precinct 0's is empty;
 * the stream codes the same coefficients as one coded by region (both decode
 * to them exactly), in fewer nonempty packets. */
static void test_whole_levels(const WssCoded *c)
{
    uint8_t *b[2] = {NULL, NULL};
    size_t len[2] = {0, 0};
    int32_t nonempty[2] = {0, 0};
    const int jb = c->levels >= 3 ? 3 : c->levels; /* the rule of SPEC 10.3 */
    for (int w = 0; w < 2; w++) {
        g_whole = w;
        const int wrc = write_v1(c, WSS_ORDER_QUALITY, 24, 1, 1, &b[w], &len[w]);
        g_whole = 1;
        if (wrc) {
            CHECK(0, "write failed");
            return;
        }
        WssStreamInfo info;
        char err[256] = "";
        int32_t count = 0;
        WssPacketInfo *pk = calloc(100000, sizeof *pk);
        CHECK(pk && wss_stream_packets(b[w], len[w], &info, pk, 100000, &count, err,
                                       sizeof err) == 0 && count < 100000,
              "packets: %s", err);
        CHECK(((info.flags >> 2) & 1) == w, "whole %d: header flags 0x%02x", w, info.flags);
        int stray = 0, coarse = 0;
        for (int32_t i = 0; i < count && pk; i++) {
            nonempty[w] += pk[i].length > 0;
            if (pk[i].level < jb && pk[i].length > 0) {
                coarse++;
                stray += pk[i].region != 0 || pk[i].border != 0;
            }
        }
        CHECK(coarse > 0 && (w ? stray == 0 : stray > 0),
              "whole %d: %d nonempty packets below level %d, %d outside precinct 0", w, coarse,
              jb, stray);
        WssCoded d;
        CHECK(wss_stream_read_ex(b[w], len[w], NULL, &d, NULL, err, sizeof err) == 0 &&
                  same_coeff(c, &d, c->levels),
              "whole %d: decode: %s", w, err);
        wss_coded_free(&d);
        free(pk);
    }
    CHECK(nonempty[1] < nonempty[0], "nonempty packets: %d whole, %d by region", nonempty[1],
          nonempty[0]);
    printf("coarse levels whole: %zu bytes, %d nonempty packets; by region %zu, %d\n", len[1],
           nonempty[1], len[0], nonempty[0]);
    free(b[0]);
    free(b[1]);
}

static void test_damage(const WssCoded *c)
{
    uint8_t *b = NULL;
    size_t len = 0;
    if (write_v1(c, WSS_ORDER_QUALITY, 5, 1, 1, &b, &len)) {
        CHECK(0, "write failed");
        return;
    }
    int rejected = 0, truncated = 0;
    for (int i = 0; i < 1500; i++) {
        const size_t at = rnd() % len;
        const uint8_t bit = (uint8_t)(1u << (rnd() % 8));
        b[at] ^= bit;
        WssCoded d;
        WssReadStatus st;
        char err[256] = "";
        const int rc = wss_stream_read_ex(b, len, NULL, &d, &st, err, sizeof err);
        CHECK(rc == WSS_ERR_CORRUPT || (rc == 0 && st.truncated),
              "flip of byte %zu bit %u: rc %d, truncated %d", at, bit, rc, st.truncated);
        rejected += rc != 0;
        truncated += rc == 0;
        wss_coded_free(&d);
        b[at] ^= bit;
    }
    printf("damage: 1500 bit flips, %d rejected, %d read as truncated\n", rejected, truncated);
    free(b);
}

/* ------------------------------------------------ streams to reject */

static uint8_t *copy(const uint8_t *b, size_t len)
{
    uint8_t *t = malloc(len + 16);
    memcpy(t, b, len);
    return t;
}

static void expect_reject(const char *what, const uint8_t *b, size_t len, const char *needle)
{
    WssCoded d;
    char err[256] = "";
    int truncated = 0;
    const int rc = wss_stream_read(b, len, &d, &truncated, err, sizeof err);
    CHECK(rc == WSS_ERR_CORRUPT, "%s: rc %d (%s)", what, rc, err);
    CHECK(!needle || strstr(err, needle), "%s: the message \"%s\" does not say \"%s\"", what, err,
          needle);
    if (!rc)
        wss_coded_free(&d);
}

/* Sets a header byte and re-signs the header, so only the field is wrong. */
static void reject_header_field(const uint8_t *b, size_t len, size_t at, uint32_t value, int width,
                                const char *what, const char *needle)
{
    uint8_t *t = copy(b, len);
    if (width == 1)
        t[at] = (uint8_t)value;
    else
        put32(t + at, value);
    put32(t + 64, crc32_bitwise(t, 64));
    expect_reject(what, t, len, needle);
    free(t);
}

static int test_reject(void)
{
    WssCoded c;
    if (make_coded(WSS_SHAPE_SPHERE, 80, 2, 64, &c))
        return 77;
    uint8_t *b = NULL;
    size_t len = 0;
    if (write_v1(&c, WSS_ORDER_QUALITY, 4, 1, 1, &b, &len))
        return 1;
    expect_reject("empty", b, 0, "empty");
    expect_reject("cut in the header", b, 40, "header");
    uint8_t *t = copy(b, len);
    t[0] = 'X';
    expect_reject("bad magic", t, len, "magic");
    free(t);
    reject_header_field(b, len, 4, 2, 1, "version 2", "version");
    t = copy(b, len);
    t[20] ^= 1;
    expect_reject("stale header checksum", t, len, "checksum");
    free(t);
    reject_header_field(b, len, 5, 8, 1, "flags", "flags");
    /* The progressive-base flag on a stream without its head (SPEC 10.9). */
    reject_header_field(b, len, 5, 1, 1, "base refinement flag", "base refinement head");
    reject_header_field(b, len, 6, 30, 1, "lattice bits", "bits");
    reject_header_field(b, len, 7, 9, 1, "9 levels", "levels");
    reject_header_field(b, len, 40, 0, 4, "step 0", "step");
    reject_header_field(b, len, 48, 0x7FFFFFFF, 4, "face count", "base mesh counts");
    reject_header_field(b, len, 44, c.nbv + 1, 4, "vertex count against the base", "vertices");
    reject_header_field(b, len, 52, 2, 1, "packet order", "order");
    reject_header_field(b, len, 53, 30, 1, "top plane", "top plane");
    reject_header_field(b, len, 54, 4, 1, "level shift", "shifts");
    reject_header_field(b, len, 56, 0, 4, "region size 0", "region size");
    reject_header_field(b, len, 60, 1000000, 4, "region count", "region");
    reject_header_field(b, len, 60, (uint32_t)get32(b + 60) + 1, 4, "region count against the base",
                        "regions");
    /* Damaged base chunk. */
    t = copy(b, len);
    t[HEADER + 8 + 3] ^= 0x10;
    expect_reject("base payload", t, len, "base mesh");
    free(t);
    /* A packet whose check does not hold: the last byte of the stream is
     * inside the last non-empty packet. */
    t = copy(b, len);
    t[len - 1] ^= 0x01;
    expect_reject("packet check", t, len, "checksum");
    free(t);
    /* Bytes after the last packet. */
    t = copy(b, len);
    t[len] = 0;
    expect_reject("trailing byte", t, len + 1, "follow");
    free(t);
    /* A section table whose run of empty packets overruns the section, and
     * one with a length that is not in its shortest form, both re-signed. */
    const size_t s0 = HEADER + 8 + get32(b + HEADER);
    const uint8_t runs[][4] = {{0x7F, 0x00, 0x00, 0x00}, {0x80, 0x00, 0x00, 0x00}};
    const size_t run_len[] = {1, 2};
    for (int k = 0; k < 2; k++) {
        t = calloc(s0 + 16, 1);
        memcpy(t, b, s0);
        size_t p = s0;
        t[p++] = (uint8_t)run_len[k];
        memcpy(t + p, runs[k], run_len[k]);
        p += run_len[k];
        put32(t + p, crc32_bitwise(t + s0, 1 + run_len[k]));
        p += 4;
        expect_reject(k ? "non-shortest varint" : "run past the section", t, p, "table");
        free(t);
    }
    /* A damaged table. */
    t = copy(b, len);
    t[s0 + 1] ^= 0x04;
    expect_reject("table bytes", t, len, "table");
    free(t);
    free(b);
    wss_coded_free(&c);
    printf("reject: %s\n", failures ? "FAILED" : "every bad stream refused");
    return failures ? 1 : 0;
}

static int write_seeds(const char *dir)
{
    static const struct {
        WssShape s;
        int faces, levels, order, regions;
    } seeds[] = {{WSS_SHAPE_SPHERE, 80, 2, 0, 4}, {WSS_SHAPE_TORUS, 64, 2, 1, 3},
                 {WSS_SHAPE_DISK, 40, 3, 0, 2}, {WSS_SHAPE_BOX, 48, 1, 0, 1}};
    for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
        WssCoded c;
        if (make_coded(seeds[i].s, seeds[i].faces, seeds[i].levels, 64, &c))
            return 77;
        uint8_t *b = NULL;
        size_t len = 0;
        if (write_v1(&c, seeds[i].order, seeds[i].regions, 1, 1, &b, &len))
            return 1;
        char path[4096];
        snprintf(path, sizeof path, "%s/seed%zu.wss", dir, i);
        FILE *f = fopen(path, "wb");
        if (!f || fwrite(b, 1, len, f) != len || fclose(f))
            return fprintf(stderr, "cannot write %s\n", path), 1;
        free(b);
        wss_coded_free(&c);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "reject"))
        return test_reject();
    if (argc == 3 && !strcmp(argv[1], "seeds"))
        return write_seeds(argv[2]);
    WssCoded c, big;
    if (make_coded(WSS_SHAPE_SPHERE, 80, 3, 64, &c)) {
        fprintf(stderr, "no Draco: skipped\n");
        return 77;
    }
    test_round_trips(&c);
    test_limits(&c);
    test_damage(&c);
    wss_coded_free(&c);
    /* Every truncation of a small stream: 2 levels. */
    if (make_coded(WSS_SHAPE_SPHERE, 80, 2, 64, &c))
        return 1;
    test_truncations(&c, WSS_ORDER_QUALITY);
    test_truncations(&c, WSS_ORDER_LEVEL);
    wss_coded_free(&c);
    /* Regions need a base large enough for the margin to leave faces out. */
    if (make_coded(WSS_SHAPE_SPHERE, 1280, 2, 64, &big))
        return 1;
    test_regions(&big, 16, 0, 1);
    test_regions(&big, 16, 1, 1);
    test_regions(&big, 16, 1, 0);
    wss_coded_free(&big);
    /* Three levels: the margin thins out from level 1's to the finest one's. */
    if (make_coded(WSS_SHAPE_SPHERE, 320, 3, 64, &big))
        return 1;
    test_regions(&big, 24, 0, 1);
    test_regions(&big, 24, 1, 1);
    test_regions(&big, 24, 1, 0);
    test_whole_levels(&big);
    wss_coded_free(&big);
    /* Four levels: border precincts at levels 3 (W = 2) and 4 (W = 0) only. */
    if (make_coded(WSS_SHAPE_SPHERE, 320, 4, 64, &big))
        return 1;
    test_regions(&big, 24, 1, 1);
    test_regions(&big, 24, 1, 0);
    test_whole_levels(&big);
    wss_coded_free(&big);
    printf("%s\n", failures ? "FAILED" : "all version-1 stream checks passed");
    return failures ? 1 : 0;
}
