/* The local frames' kernels: the integer square root against the plain
 * bit-by-bit one (every square, its neighbours, and the top of the range),
 * and frames computed only where a detail is nonzero against all frames. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "frame.h"
#include "sr_internal.h"

/* Bit-by-bit square root (the digit-by-digit method): the reference. */
static uint64_t isqrt_ref(uint64_t x)
{
    uint64_t r = 0, bit = UINT64_C(1) << 62;
    while (bit > x)
        bit >>= 2;
    while (bit) {
        if (x >= r + bit) {
            x -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

static void check_isqrt(uint64_t x)
{
    const uint64_t a = wss_isqrt64(x), b = isqrt_ref(x);
    CHECK(a == b, "isqrt(%" PRIu64 ") = %" PRIu64 ", reference %" PRIu64, x, a, b);
}

static void test_isqrt(void)
{
    for (uint64_t x = 0; x < 100000; x++)
        check_isqrt(x);
    /* Squares and their neighbours over the whole range, where a rounded
     * double root is most likely off by one. */
    for (uint64_t r = 1; r < (UINT64_C(1) << 32); r += r / 1024 + 1) {
        const uint64_t s = r * r;
        check_isqrt(s - 1);
        check_isqrt(s);
        if (r < UINT32_MAX)
            check_isqrt(s + 1);
        check_isqrt(s + r);
    }
    for (uint64_t d = 0; d < 4096; d++)
        check_isqrt(UINT64_MAX - d);
    uint64_t state = 0x9E3779B97F4A7C15u;
    for (int i = 0; i < 200000; i++) {
        state ^= state << 13, state ^= state >> 7, state ^= state << 17;
        check_isqrt(state >> (i % 64));
    }
}

/* Frames restricted to the nonzero details equal the full ones there. */
static void test_frames_where(void)
{
    WssMesh m;
    if (wss_shape_make(WSS_SHAPE_SPHERE, 320, &m)) {
        CHECK(0, "sphere");
        return;
    }
    WssSemiRegular *sr = NULL;
    char err[256];
    const int levels = 3;
    if (wss_sr_create(m.tri, m.nf, m.nv, levels, &sr, err, sizeof err)) {
        CHECK(0, "%s", err);
        wss_mesh_free(&m);
        return;
    }
    int32_t *q = malloc(3 * (size_t)m.nv * sizeof *q);
    for (int32_t i = 0; i < 3 * m.nv; i++)
        q[i] = (int32_t)(m.pos[i] * 100000.0);
    CHECK(!wss_sr_set_base(sr, q), "base");
    for (int j = 0; j < levels; j++) {
        CHECK(!wss_loop_predict(sr, j), "predict");
        const int32_t nv = sr->nv[j + 1];
        int32_t *all = calloc(9 * (size_t)nv, sizeof *all), *some = calloc(9 * (size_t)nv, sizeof *some);
        int32_t *coeff = calloc(3 * (size_t)nv, sizeof *coeff);
        for (int32_t v = 0; v < nv; v++)
            coeff[3 * v + (v % 3)] = v % 5 == 0 ? (v % 2 ? -3 : 7) : 0;
        CHECK(!wss_frames(sr, j + 1, all), "frames");
        CHECK(!wss_frames_where(sr, j + 1, some, coeff), "frames where");
        int32_t bad = 0, zero = 0;
        for (int32_t v = 0; v < nv; v++) {
            const int32_t *c = coeff + 3 * v;
            if (c[0] | c[1] | c[2])
                bad += memcmp(all + 9 * v, some + 9 * v, 9 * sizeof *all) != 0;
            else
                for (int k = 0; k < 9; k++)
                    zero += some[9 * v + k] != 0;
        }
        CHECK(bad == 0, "level %d: %d frames differ", j + 1, (int)bad);
        CHECK(zero == 0, "level %d: %d values written for zero details", j + 1, (int)zero);
        free(all), free(some), free(coeff);
    }
    free(q);
    wss_sr_free(sr);
    wss_mesh_free(&m);
}

int main(void)
{
    test_isqrt();
    test_frames_where();
    printf("%s\n", failures ? "FAILED" : "frame kernels agree with their references");
    return failures ? 1 : 0;
}
