/* Tests of the large-block pool (codec/alloc.c) and of decodes on its reused,
 * dirty blocks: a block freed with wss_free_large comes back for the next
 * request it can hold, pointers it does not know go to free(), and version-1
 * decodes whose arrays are blocks left full of garbage by earlier ones give
 * the reference decoder's output bit for bit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "../sr_internal.h"
#include "wss_codec.h"
#include "coded_base.h"

static uint64_t rng = 977;
static uint32_t rnd(void)
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(rng >> 32);
}

static void test_pool(void)
{
    /* Reuse: a kept block serves a request of at most its size and at least
     * half of it. */
    uint8_t *a = wss_alloc_large(256 << 10);
    CHECK(a != NULL, "256 KiB");
    memset(a, 0x5A, 256 << 10);
    wss_free_large(a);
    uint8_t *b = wss_alloc_large(200 << 10);
    CHECK(b == a, "a 200 KiB request takes the kept 256 KiB block");
    memset(b, 1, 200 << 10);
    uint8_t *s = wss_alloc_large(100 << 10);
    CHECK(s != NULL && s != b, "a 100 KiB request does not take a live block");
    wss_free_large(s);
    wss_free_large(b);
    uint8_t *t = wss_alloc_large(100 << 10);
    CHECK(t == s, "the 100 KiB request takes the kept 100 KiB block, not the 256 KiB one");
    wss_free_large(t);

    /* Pointers the pool does not know, NULL and small blocks. */
    wss_free_large(NULL);
    wss_free_large(malloc(1000));
    wss_free_large(malloc(1 << 20));
    wss_free_large(wss_alloc_large(10));
    wss_free_large(wss_alloc_large(0));

    /* More live blocks than the pool records, freed in another order, then
     * asked for again: every block is usable whole. */
    enum { N = 100 };
    uint8_t *p[N];
    for (int i = 0; i < N; i++) {
        const size_t n = (size_t)(64 + 16 * (i % 7)) << 10;
        p[i] = wss_alloc_large(n);
        CHECK(p[i] != NULL, "block %d", i);
        memset(p[i], i, n);
    }
    for (int i = 0; i < N; i++)
        wss_free_large(p[(i * 37) % N]);
    for (int i = 0; i < N; i++) {
        const size_t n = (size_t)(64 + 16 * (i % 5)) << 10;
        p[i] = wss_alloc_large(n);
        CHECK(p[i] != NULL, "block %d again", i);
        memset(p[i], 255 - i, n);
    }
    for (int i = 0; i < N; i++)
        wss_free_large(p[i]);

    /* Huge-page sized blocks. */
    uint8_t *h = wss_alloc_large(5u << 20);
    CHECK(h != NULL, "5 MiB");
    memset(h, 7, 5u << 20);
    wss_free_large(h);
    uint8_t *h2 = wss_alloc_large(4u << 20);
    CHECK(h2 == h, "a 4 MiB request takes the kept 6 MiB block");
    wss_free_large(h2);
}

/* A coded mesh over a sphere with random details whose size falls with the
 * level (as test_stream_v1's). */
static int make_coded(int faces, int levels, WssCoded *c)
{
    size_t n[WSS_MAX_LEVELS + 1];
    const int rc = coded_levels_make(WSS_SHAPE_SPHERE, faces, levels, 2, c, n);
    if (rc)
        return rc;
    for (int j = 1; j <= levels; j++) {
        for (size_t i = 0; i < n[j]; i++) {
            const int big = (int)(rnd() % 8) < 6 - j;
            int32_t v = (int32_t)(rnd() % (big ? 200u : 5u));
            if (i % 3)
                v /= 3;
            c->coeff[j][i] = (rnd() & 1) ? -v : v;
        }
    }
    return 0;
}

/* md5 of the decode of the first n bytes up to max_level (-1: all). */
static int decode_md5(const uint8_t *bytes, size_t n, int max_level, int reference,
                      char md5[33], int *level)
{
    WssReadOptions o;
    wss_read_default_options(&o);
    o.max_level = max_level;
    o.reference = reference;
    WssCoded c;
    WssReadStatus st;
    char err[256];
    if (wss_stream_read_ex(bytes, n, &o, &c, &st, err, sizeof err))
        return fprintf(stderr, "read: %s\n", err), -1;
    WssSemiRegular *sr = NULL;
    int rc = wss_reconstruct(&c, c.levels, 1, &sr, err, sizeof err);
    if (!rc) {
        uint8_t d[16];
        rc = wss_sr_md5(sr, c.levels, d, md5);
        *level = c.levels;
    }
    wss_sr_free(sr);
    wss_coded_free(&c);
    return rc;
}

/* Leaves kept blocks of many sizes full of garbage for the next decode. */
static void dirty_pool(uint8_t fill)
{
    uint8_t *p[12];
    for (int i = 0; i < 12; i++) {
        const size_t n = (size_t)64 << 10 << (i / 2);
        if ((p[i] = wss_alloc_large(n + (i & 1) * (n / 3))) != NULL)
            memset(p[i], fill + i, n + (i & 1) * (n / 3));
    }
    for (int i = 0; i < 12; i++)
        wss_free_large(p[i]);
}

static void test_decodes(void)
{
    WssCoded c;
    CHECK(!make_coded(320, 4, &c), "coded mesh");
    uint8_t *bytes = NULL;
    size_t len = 0;
    char err[256];
    CHECK(!wss_stream_write(&c, &bytes, &len, err, sizeof err), "write: %s", err);
    wss_coded_free(&c);
    if (!bytes)
        return;
    const size_t cuts[] = {len / 20, len / 8, len / 3, len};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++)
        for (int ml = -1; ml <= 3; ml += 4) {
            char want[33], got[33];
            int lw = -1, lg = -1;
            if (decode_md5(bytes, cuts[i], ml, 1, want, &lw)) {
                CHECK(0, "reference decode of %zu bytes", cuts[i]);
                continue;
            }
            for (int r = 0; r < 3; r++) {
                dirty_pool((uint8_t)(0x11 * (r + 1)));
                CHECK(!decode_md5(bytes, cuts[i], ml, 0, got, &lg) && lg == lw &&
                          !strcmp(got, want),
                      "%zu of %zu bytes, max level %d, decode %d: level %d md5 %s, reference "
                      "level %d md5 %s",
                      cuts[i], len, ml, r, lg, got, lw, want);
            }
        }
    free(bytes);
}

int main(void)
{
    test_pool();
    test_decodes();
    return failures != 0;
}
