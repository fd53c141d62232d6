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

/* The normalisation's quotient against SPEC 6a's div_round in integers:
 * small values exhaustively, exact multiples and halves, the top of the range
 * and random pairs. */
static int64_t div_round_ref(int64_t a, int64_t b)
{
    return a >= 0 ? (a + b / 2) / b : -((-a + b / 2) / b);
}

static void check_quotient(int64_t x, int64_t len)
{
    const int64_t a = wss_frame_quotient(x, len), b = div_round_ref(x * 16384, len);
    CHECK(a == b, "quotient(%" PRId64 ", %" PRId64 ") = %" PRId64 ", reference %" PRId64, x, len,
          a, b);
}

static void test_quotient(void)
{
    for (int64_t len = 1; len < 300; len++)
        for (int64_t x = -len; x <= len; x++)
            check_quotient(x, len);
    const int64_t top = (INT64_C(1) << 31) - 1;
    for (int64_t len = top; len > top - 2000; len--) {
        check_quotient(len, len), check_quotient(-len, len);
        check_quotient(len - 1, len), check_quotient(len / 2, len), check_quotient(-(len / 3), len);
    }
    uint64_t state = 0x2545F4914F6CDD1Du;
    for (int i = 0; i < 400000; i++) {
        state ^= state << 13, state ^= state >> 7, state ^= state << 17;
        const int64_t len = 1 + (int64_t)((state >> 20) % (uint64_t)top >> (i % 31));
        state ^= state << 13, state ^= state >> 7, state ^= state << 17;
        int64_t x = (int64_t)(state % (uint64_t)(len + 1));
        /* Points where x 2^14 / len is an integer or a half, where a
         * truncated product is most likely one off. */
        if (i % 4 == 1 && len % 2 == 0)
            x = len / 2;
        check_quotient(i % 2 ? -x : x, len);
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
        int32_t bad = 0, zero = 0, normal_only = 0;
        for (int32_t v = 0; v < nv; v++) {
            const int32_t *c = coeff + 3 * v;
            if (c[1] | c[2]) {
                bad += memcmp(all + 9 * v, some + 9 * v, 9 * sizeof *all) != 0;
            } else if (c[0]) {
                /* Normal only: the normal, and zero tangents. */
                normal_only++;
                bad += memcmp(all + 9 * v, some + 9 * v, 3 * sizeof *all) != 0;
                for (int k = 3; k < 9; k++)
                    bad += some[9 * v + k] != 0;
            } else {
                for (int k = 0; k < 9; k++)
                    zero += some[9 * v + k] != 0;
            }
        }
        CHECK(normal_only > 0, "level %d: no normal-only detail tested", j + 1);
        CHECK(bad == 0, "level %d: %d frames differ", j + 1, (int)bad);
        CHECK(zero == 0, "level %d: %d values written for zero details", j + 1, (int)zero);
        /* The positions the details give are the same with either frames. */
        int32_t *pred = malloc(3 * (size_t)nv * sizeof *pred);
        memcpy(pred, sr->pos[j + 1], 3 * (size_t)nv * sizeof *pred);
        wss_apply_details(sr, j + 1, all, coeff, 37);
        int32_t *with_all = malloc(3 * (size_t)nv * sizeof *with_all);
        memcpy(with_all, sr->pos[j + 1], 3 * (size_t)nv * sizeof *with_all);
        memcpy(sr->pos[j + 1], pred, 3 * (size_t)nv * sizeof *pred);
        wss_apply_details(sr, j + 1, some, coeff, 37);
        CHECK(!memcmp(with_all, sr->pos[j + 1], 3 * (size_t)nv * sizeof *with_all),
              "level %d: positions differ", j + 1);
        CHECK(memcmp(with_all, pred, 3 * (size_t)nv * sizeof *pred), "level %d: no detail applied",
              j + 1);
        free(pred), free(with_all);
        free(all), free(some), free(coeff);
    }
    free(q);
    wss_sr_free(sr);
    wss_mesh_free(&m);
}

/* The ring of a vertex found from its id equals the one the lattice walk
 * passes, neighbours, order and boundary flag, at every level of a closed
 * and of an open mesh (base, edge and face vertices of every birth level). */
typedef struct RingCheck {
    const WssSemiRegular *sr;
    int j;
    int32_t seen, bad;
} RingCheck;

static void ring_check(void *ctx, int32_t v, const int32_t *ring, int m, int boundary)
{
    RingCheck *c = ctx;
    int32_t mine[WSS_MAX_VALENCE + 1];
    int b = -1;
    const int n = wss_sr_ring_of(c->sr, c->j, v, mine, &b);
    c->seen++;
    c->bad += n != m || b != boundary || memcmp(mine, ring, (size_t)m * sizeof *ring) != 0;
}

static void test_ring_of(void)
{
    const int shapes[] = {WSS_SHAPE_SPHERE, WSS_SHAPE_DISK, WSS_SHAPE_TORUS};
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        WssMesh m;
        if (wss_shape_make(shapes[i], 200, &m)) {
            CHECK(0, "shape %d", shapes[i]);
            continue;
        }
        WssSemiRegular *sr = NULL;
        char err[256];
        if (wss_sr_create(m.tri, m.nf, m.nv, 4, &sr, err, sizeof err)) {
            CHECK(0, "%s", err);
            wss_mesh_free(&m);
            continue;
        }
        for (int j = 0; j <= 4; j++) {
            RingCheck c = {sr, j, 0, 0};
            wss_sr_for_each_ring(sr, j, ring_check, &c);
            CHECK(c.seen == sr->nv[j], "shape %d level %d: %d of %d vertices walked", shapes[i], j,
                  (int)c.seen, (int)sr->nv[j]);
            CHECK(c.bad == 0, "shape %d level %d: %d rings differ", shapes[i], j, (int)c.bad);
        }
        wss_sr_free(sr);
        wss_mesh_free(&m);
    }
}

int main(void)
{
    test_isqrt();
    test_quotient();
    test_frames_where();
    test_ring_of();
    printf("%s\n", failures ? "FAILED" : "frame kernels agree with their references");
    return failures ? 1 : 0;
}
