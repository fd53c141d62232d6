/* Local frames for wavelet details (conformance/SPEC.md "Local frame"): the
 * normal of the predicted 1-ring (the sum of its fan's cross products), and
 * two tangents, all in integers so the decoder rebuilds the encoder's frame
 * exactly. Normal-aligned details put most of the energy in one component,
 * as in normal meshes (Guskov et al. 2000). */
#include "frame.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sr_internal.h"

#define ONE (INT64_C(1) << WSS_FRAME_BITS)

uint64_t wss_isqrt64(uint64_t x)
{
    /* The double square root (correctly rounded, IEEE 754) lands within one
     * of the floor; the two corrections make it exact for every 64-bit x, the
     * result of the former bit-by-bit loop in a few cycles instead of 32
     * iterations (two roots per frame were most of the synthesis time). */
    /* Below 2^62 (every call from the frames) the signed conversions are
     * single instructions; the unsigned ones are not on x86-64. */
    uint64_t r = x < (UINT64_C(1) << 62) ? (uint64_t)(int64_t)sqrt((double)(int64_t)x)
                                         : (uint64_t)sqrt((double)x);
    if (r > UINT32_MAX)
        r = UINT32_MAX; /* (double)x rounds up to 2^64 near the top */
    while (r * r > x)
        r--;
    while (r < UINT32_MAX && (r + 1) * (r + 1) <= x)
        r++;
    return r;
}

static int64_t abs64(int64_t x)
{
    return x < 0 ? -x : x;
}

/* div_round(x 2^14, b): x 2^14 / b rounded to nearest, halves away from zero
 * (SPEC 6a step 3), for |x| <= b < 2^31 and inv = 1 / b, without an integer
 * division: the quotient of A = |x| 2^14 + floor(b / 2) (below 2^46) by b,
 * truncated from A * inv, is within one of floor(A / b) (relative error of
 * a few 2^-53 on a quotient below 2^15 + 1), and the two integer checks make
 * it exact. */
static inline int32_t q14_quotient(int64_t x, int64_t b, double inv)
{
    const int64_t a = abs64(x) * ONE + b / 2;
    int64_t q = (int64_t)((double)a * inv);
    q -= q * b > a;
    q += (q + 1) * b <= a;
    return (int32_t)(x < 0 ? -q : q);
}

int32_t wss_frame_quotient(int64_t x, int64_t len)
{
    return q14_quotient(x, len, 1.0 / (double)len);
}

/* The smallest s with m >> s below 2^bits (m >= 0): the bits of m above
 * `bits`, in one count instead of a loop. */
static inline int shift_below(int64_t m, int bits)
{
    const int len = m ? 64 - __builtin_clzll((uint64_t)m) : 0;
    return len > bits ? len - bits : 0;
}

/* Scales v down by a power of two until every component is below 2^limit_bits. */
static void fit_bits(int64_t v[3], int limit_bits)
{
    int64_t m = abs64(v[0]);
    m = abs64(v[1]) > m ? abs64(v[1]) : m;
    m = abs64(v[2]) > m ? abs64(v[2]) : m;
    const int s = shift_below(m, limit_bits);
    for (int k = 0; k < 3; k++)
        v[k] = v[k] >= 0 ? v[k] >> s : -((-v[k]) >> s);
}

/* v / |v| in Q14; returns 0 for the zero vector. */
static int normalise(int64_t v[3], int32_t out[3])
{
    fit_bits(v, 30);
    const uint64_t len = wss_isqrt64((uint64_t)(v[0] * v[0]) + (uint64_t)(v[1] * v[1]) +
                                     (uint64_t)(v[2] * v[2]));
    if (len == 0)
        return 0;
    /* One floating division for the three components (q14_quotient); each
     * |v_k| <= len, the floor of the root of their squares' sum. */
    const double inv = 1.0 / (double)len;
    for (int k = 0; k < 3; k++)
        out[k] = q14_quotient(v[k], (int64_t)len, inv);
    return 1;
}

/* Frames into frames[9 v], or (frames NULL) each vertex's new position
 * into the list out (v and x, y, z: 4 integers), applied after the walk. */
typedef struct FrameCtx {
    int32_t *p; /* the level's positions (the sparse path writes them at its end) */
    int32_t *frames;
    const int32_t *coeff;
    int32_t step;
    int32_t *out;
    int64_t n;
    /* The sparse path: entries of out kept to the end of the level. */
    int64_t held;
} FrameCtx;

/* Frames computed together by wss_frames_where: the normal sums (ring
 * gathers) of a batch, then its normalisations, whose square roots and
 * divisions wait on each other within a frame but not across frames. */
enum { BATCH = 32 };

/* Bit i set when vertex v0 + i (< nv) has a nonzero detail, i < 64: the
 * scan of a level's details without a branch per vertex (at a prefix the
 * zero and nonzero ones alternate unpredictably). */
static inline uint64_t nonzero_bits(const int32_t *coeff, int32_t v0, int32_t nv)
{
    const int count = nv - v0 < 64 ? nv - v0 : 64;
    const int32_t *c = coeff + 3 * (int64_t)v0;
    uint64_t bits = 0;
    for (int i = 0; i < count; i++)
        bits |= (uint64_t)((c[3 * i] | c[3 * i + 1] | c[3 * i + 2]) != 0) << i;
    return bits;
}

/* Component k of vertex v's position after its detail c in frame f (SPEC
 * 6b step 2), from its predicted position pv. */
static inline int32_t detail_position(const int32_t *pv, const int32_t *f, const int32_t *c,
                                      int32_t step, int k)
{
    const int64_t x = (int64_t)c[0] * f[k] + (int64_t)c[1] * f[3 + k] + (int64_t)c[2] * f[6 + k];
    /* Clamped to +-2^30, so no stream can make a coordinate wrap. */
    int64_t y = pv[k] + wss_round_shift(x * step, WSS_FRAME_BITS);
    y = y < -(INT64_C(1) << 30) ? -(INT64_C(1) << 30) : y;
    y = y > (INT64_C(1) << 30) ? (INT64_C(1) << 30) : y;
    return (int32_t)y;
}

/* SPEC 6a steps 1-2: the fan's normal sum of vertex v from its ring. */
static inline __attribute__((always_inline)) void frame_normal_sum(const int32_t *p, int32_t v, const int32_t *ring, int m,
                                    int boundary, int64_t nrm[3])
{
    const int32_t *pv = p + 3 * (int64_t)v;
    /* Ring differences, scaled to 24 bits so the cross products fit. */
    int64_t d[WSS_MAX_VALENCE + 1][3];
    int64_t big = 0;
    for (int i = 0; i < m; i++)
        for (int k = 0; k < 3; k++) {
            d[i][k] = (int64_t)p[3 * (int64_t)ring[i] + k] - pv[k];
            big = abs64(d[i][k]) > big ? abs64(d[i][k]) : big;
        }
    const int s = shift_below(big, 24);
    nrm[0] = nrm[1] = nrm[2] = 0;
    for (int i = 0; i + 1 < m + !boundary; i++) {
        const int64_t *a = d[i], *b = d[i + 1 < m ? i + 1 : 0];
        const int64_t ax = a[0] >> s, ay = a[1] >> s, az = a[2] >> s;
        const int64_t bx = b[0] >> s, by = b[1] >> s, bz = b[2] >> s;
        nrm[0] += ay * bz - az * by;
        nrm[1] += az * bx - ax * bz;
        nrm[2] += ax * by - ay * bx;
    }
}

/* SPEC 6a steps 3-5: the frame f[9] from the normal sum (nrm is changed).
 * tangents 0: the normal only, the tangents set to zero. A detail whose
 * tangential components are both zero adds round_shift(Q a n_k, 14) (SPEC 6b
 * step 2: b t1_k + c t2_k is 0 whatever the tangents), so its vertex needs
 * step 3 alone; that is most nonzero details at a prefix (the normal plane
 * comes first: 5,765 of 5,766 at level 3 of diplodocus's 70 dB prefix, 3,004
 * of 3,136 at level 2), and the tangent's square root and divisions are
 * half of a frame's arithmetic. */
static inline void frame_finish(int64_t nrm[3], int32_t *f, int tangents)
{
    if (!normalise(nrm, f)) {
        f[0] = f[1] = 0; /* degenerate ring: the spec's fallback normal +z */
        f[2] = (int32_t)ONE;
    }
    if (!tangents) {
        for (int i = 3; i < 9; i++)
            f[i] = 0;
        return;
    }
    /* First tangent: the coordinate axis least aligned with n, crossed with n. */
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (abs64(f[i]) < abs64(f[k]))
            k = i;
    const int64_t ax[3] = {k == 0, k == 1, k == 2};
    int64_t t1[3] = {ax[1] * f[2] - ax[2] * f[1], ax[2] * f[0] - ax[0] * f[2],
                     ax[0] * f[1] - ax[1] * f[0]};
    normalise(t1, f + 3);
    /* Second tangent: n x t1, back to Q14. */
    const int64_t n0 = f[0], n1 = f[1], n2 = f[2], u0 = f[3], u1 = f[4], u2 = f[5];
    f[6] = (int32_t)wss_round_shift(n1 * u2 - n2 * u1, WSS_FRAME_BITS);
    f[7] = (int32_t)wss_round_shift(n2 * u0 - n0 * u2, WSS_FRAME_BITS);
    f[8] = (int32_t)wss_round_shift(n0 * u1 - n1 * u0, WSS_FRAME_BITS);
}

static void frame_vertex(void *ctx, int32_t v, const int32_t *ring, int m, int boundary)
{
    FrameCtx *c = ctx;
    int32_t local[9];
    int32_t *f = c->frames ? c->frames + 9 * (int64_t)v : local;
    int64_t nrm[3];
    frame_normal_sum(c->p, v, ring, m, boundary, nrm);
    /* The sparse path (no frame array) applies the detail at once: its
     * tangents only when a tangential component is nonzero. */
    const int32_t *cv = c->frames ? NULL : c->coeff + 3 * (int64_t)v;
    frame_finish(nrm, f, !cv || (cv[1] | cv[2]) != 0);
    if (!c->frames) {
        const int32_t *pv = c->p + 3 * (int64_t)v;
        int32_t *o = c->out + 4 * c->n++;
        o[0] = v;
        for (int i = 0; i < 3; i++)
            o[1 + i] = detail_position(pv, f, c->coeff + 3 * (int64_t)v, c->step, i);
    }
}

int wss_frames_where(const WssSemiRegular *sr, int j, int32_t *frames, const int32_t *coeff)
{
    if (!sr || !frames || j < 0 || j > sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    FrameCtx c = {sr->pos[j], frames, NULL, 0, NULL, 0, 0};
    if (!coeff) {
        wss_sr_for_each_ring(sr, j, frame_vertex, &c);
        return 0;
    }
    /* A zero detail needs no frame, nor the walk round its ring: the
     * coefficients are scanned in id order (one sequential pass, where a
     * lattice walk would read them scattered) and only a nonzero vertex's
     * ring is looked up; most of a fine level's details are zero at a
     * prefix (bunny00's 70 dB prefix: 57 of 76,546 at level 4). */
    /* In batches (BATCH), the nonzero details found 64 at a time. */
    int32_t ring[WSS_MAX_VALENCE + 1], ids[BATCH];
    int64_t nrm[BATCH][3];
    uint8_t tan[BATCH];
    int count = 0;
    for (int32_t v0 = 0; v0 < sr->nv[j]; v0 += 64) {
        for (uint64_t bits = nonzero_bits(coeff, v0, sr->nv[j]); bits; bits &= bits - 1) {
            const int32_t v = v0 + __builtin_ctzll(bits);
            int boundary;
            const int m = wss_sr_ring_of(sr, j, v, ring, &boundary);
            /* An inner vertex of valence 6 (almost every one from level 2
             * on) with the ring's length a constant: its loops unrolled. */
            if (m == 6 && !boundary)
                frame_normal_sum(c.p, v, ring, 6, 0, nrm[count]);
            else
                frame_normal_sum(c.p, v, ring, m, boundary, nrm[count]);
            tan[count] = (coeff[3 * (int64_t)v + 1] | coeff[3 * (int64_t)v + 2]) != 0;
            ids[count++] = v;
            if (count == BATCH) {
                for (int i = 0; i < count; i++)
                    frame_finish(nrm[i], frames + 9 * (int64_t)ids[i], tan[i]);
                count = 0;
            }
        }
    }
    for (int i = 0; i < count; i++)
        frame_finish(nrm[i], frames + 9 * (int64_t)ids[i], tan[i]);
    return 0;
}

int wss_frames(const WssSemiRegular *sr, int j, int32_t *frames)
{
    return wss_frames_where(sr, j, frames, NULL);
}

void wss_apply_details(WssSemiRegular *sr, int j, const int32_t *frames, const int32_t *coeff,
                       int32_t step)
{
    int32_t *p = sr->pos[j];
    for (int32_t v0 = 0; v0 < sr->nv[j]; v0 += 64)
        for (uint64_t bits = nonzero_bits(coeff, v0, sr->nv[j]); bits; bits &= bits - 1) {
            const int64_t v = v0 + __builtin_ctzll(bits);
            const int32_t *f = frames + 9 * v, *c = coeff + 3 * v;
            int32_t y[3];
            for (int k = 0; k < 3; k++)
                y[k] = detail_position(p + 3 * v, f, c, step, k);
            for (int k = 0; k < 3; k++)
                p[3 * v + k] = y[k];
        }
}

/* What wss_add_details_sparse holds at once (SparseHold.peak): every
 * detail of the base vertices and edge points, plus one face's inner ones. */
typedef struct SparseHold {
    int64_t held, last, peak;
} SparseHold;

static void hold_count(void *ctx, int32_t t, int64_t count)
{
    SparseHold *h = ctx;
    if (t < 0)
        h->held = h->last = h->peak = count;
    else {
        h->peak = h->held + count - h->last > h->peak ? h->held + count - h->last : h->peak;
        h->last = count;
    }
}

int64_t wss_sparse_details_peak(const WssSemiRegular *sr, int j, const int32_t *coeff,
                                const uint8_t *face_mask)
{
    SparseHold h = {0, 0, 0};
    wss_sr_for_each_ring_masked(sr, j, coeff, face_mask, NULL, hold_count, &h);
    return h.peak;
}

static void write_details(int32_t *p, const int32_t *out, int64_t from, int64_t to)
{
    for (int64_t i = from; i < to; i++) {
        const int32_t *o = out + 4 * i;
        memcpy(p + 3 * (int64_t)o[0], o + 1, 3 * sizeof(int32_t));
    }
}

/* Every frame is taken from the prediction (SPEC 6a): a new position is
 * written only once no frame still to come reads the old one. The walk
 * (wss_sr_for_each_ring_masked) gives the base vertices and edge points
 * first, whose rings reach into the faces on both sides, then each face's
 * inner points, whose rings stay in their face: a face's inner points are
 * written as soon as the face is done, the others at the end, so the
 * scratch holds those of the edges and of one face at a time, not the
 * level's (a region half of diplodocus at level 4: 5,416 against 27,768). */
static void details_face_done(void *ctx, int32_t t, int64_t count)
{
    FrameCtx *c = ctx;
    (void)count;
    if (t < 0) {
        c->held = c->n;
        return;
    }
    write_details(c->p, c->out, c->held, c->n);
    c->n = c->held;
}

int wss_add_details_sparse(WssSemiRegular *sr, int j, const int32_t *coeff, int32_t step,
                           const uint8_t *face_mask, int32_t *scratch)
{
    if (!sr || !coeff || j < 1 || j > sr->levels || !sr->pos[j])
        return WSS_ERR_INVAL;
    int32_t *out = scratch;
    if (!out) {
        const int64_t peak = wss_sparse_details_peak(sr, j, coeff, face_mask);
        if (!peak)
            return 0;
        if (!(out = malloc(4 * (size_t)peak * sizeof *out)))
            return WSS_ERR_NOMEM;
    }
    FrameCtx c = {sr->pos[j], NULL, coeff, step, out, 0, 0};
    wss_sr_for_each_ring_masked(sr, j, coeff, face_mask, frame_vertex, details_face_done, &c);
    write_details(sr->pos[j], out, 0, c.n);
    if (!scratch)
        free(out);
    return 0;
}
