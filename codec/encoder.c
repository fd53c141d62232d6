/* The encoder pipeline (conformance/SPEC.md "Encoding", informative): base
 * mesh by quadric decimation, lossless base coding, then level by level a
 * semi-regular remesh of the original surface (normal-mesh sampling,
 * codec/remesh.c) and closed-loop wavelet analysis: each level's details are
 * taken against the decoder's own reconstruction of the level, on every vertex
 * of the level (odd and even: Loop is approximating, so even vertices need
 * details to stay on the surface), in the local frame of the prediction. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "decimate.h"
#include "frame.h"
#include "remesh.h"
#include "sr_internal.h"
#include "stream_internal.h"
#include "surface.h"

#define FAIL(code, ...)                                                                            \
    do {                                                                                           \
        if (err && errlen)                                                                         \
            snprintf(err, errlen, __VA_ARGS__);                                                    \
        rc = (code);                                                                               \
        goto done;                                                                                 \
    } while (0)

/* Low bits of the base coordinates deferred to refinement planes (SPEC
 * 10.9): the coarse base of a default 16-bit lattice is on 1/128 of the
 * longest side, about the 1/64-diagonal fidelity the base is decimated to.
 * Deferring bits costs nothing measurable at full length (Draco's residuals
 * of a coarse base are as costly as the raw planes), and 9 gave the best
 * low-rate points of 0, 6 and 9 on cow and bunny00 (RESULTS.md,
 * "Progressive base"). */
#define WSS_DEFAULT_BASE_SHIFT 9

/* Re-encodes with a base floor at the output's flipped triangles (SPEC
 * section 9, encode_floored): at most this many. */
#define WSS_DEFAULT_TIP_ROUNDS 3

/* Re-encodes with the farthest original vertices kept in the base where
 * the output lost a part (SPEC section 9, encode_floored): at most this many. */
#define WSS_DEFAULT_LOST_ROUNDS 2

void wss_encode_default_settings(WssEncodeSettings *s)
{
    memset(s, 0, sizeof *s);
    s->base_faces = 0;
    s->levels = 4;
    s->bits = 16;
    s->quant = 1.0;
    s->even_details = 1;
    s->base_shift = WSS_DEFAULT_BASE_SHIFT;
    s->tip_rounds = WSS_DEFAULT_TIP_ROUNDS;
    s->lost_rounds = WSS_DEFAULT_LOST_ROUNDS;
}

/* Rounds of the reconstruction check per level (each on the reconstruction
 * of the details taken again); round r starts its regions r rings wide. */
#define UNFLIP_ROUNDS 3

/* The quantised details of one vertex: target - prediction in the
 * prediction's local frame f, in steps of qs fine units. */
static void analyse(const int32_t *f, const double *target, const double *pred, double unit, double qs,
                    int32_t *c)
{
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = (target[k] - pred[k]) / unit;
    for (int a = 0; a < 3; a++) {
        const double x =
            (d[0] * f[3 * a] + d[1] * f[3 * a + 1] + d[2] * f[3 * a + 2]) / (double)(1 << WSS_FRAME_BITS);
        c[a] = (int32_t)lrint(x / qs);
    }
}

/* The decoder's reconstruction of one vertex for a target, as the check
 * of a level scores its moves (WssRemeshQuantise). */
typedef struct QuantCtx {
    const WssLattice *lat;
    const int32_t *frames, *predq;
    const double *pred;
    double unit, qs;
    int32_t step;
} QuantCtx;

static void quantise_vertex(void *ctx, int32_t v, const double target[3], double out[3])
{
    const QuantCtx *q = ctx;
    const int32_t *f = q->frames + 9 * (int64_t)v;
    int32_t c[3], p[3];
    analyse(f, target, q->pred + 3 * (int64_t)v, q->unit, q->qs, c);
    for (int k = 0; k < 3; k++) {
        const int64_t x = (int64_t)c[0] * f[k] + (int64_t)c[1] * f[3 + k] + (int64_t)c[2] * f[6 + k];
        p[k] = (int32_t)(q->predq[3 * (int64_t)v + k] + wss_round_shift(x * q->step, WSS_FRAME_BITS));
    }
    wss_lattice_point(q->lat, p, out);
}

/* Base size (SPEC section 9): the smallest base, from WSS_BASE_MIN_FACES
 * faces (or the caller's base_faces) up, that keeps every original vertex within
 * WSS_BASE_MAX_DIST of the bounding-box diagonal (one-sided Hausdorff
 * distance, wss_decimate_bounded), but no more than a quarter of the mesh's
 * faces, within WSS_BASE_MIN_FACES..WSS_BASE_MAX_FACES; at that ceiling the
 * bound is the tightest the ceiling holds. The base is coded losslessly and
 * is a large share of a small mesh's bytes, so small meshes get a small base;
 * a mesh with thin parts or many separate ones gets the faces that carry
 * them, since a part the base lacks cannot be found again by the remesh. */
#define WSS_BASE_MIN_FACES 200
#define WSS_BASE_MAX_FACES 2000
#define WSS_BASE_MAX_DIST (1.0 / 64.0)

static int32_t default_base_ceiling(const WssMesh *m)
{
    const int64_t f = m->nf / 4;
    return (int32_t)(f < WSS_BASE_MIN_FACES ? WSS_BASE_MIN_FACES : f > WSS_BASE_MAX_FACES ? WSS_BASE_MAX_FACES : f);
}

static int cmp_point(const void *pa, const void *pb)
{
    const int32_t *a = pa, *b = pb;
    for (int k = 0; k < 3; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

/* Nonzero when two of the n lattice points are equal. */
static int duplicate_points(const int32_t *q, int32_t n)
{
    int32_t *s = malloc(3 * (size_t)n * sizeof *s);
    if (!s)
        return WSS_ERR_NOMEM;
    memcpy(s, q, 3 * (size_t)n * sizeof *s);
    qsort(s, (size_t)n, 3 * sizeof *s, cmp_point);
    int dup = 0;
    for (int32_t i = 1; i < n && !dup; i++)
        dup = cmp_point(s + 3 * (int64_t)(i - 1), s + 3 * (int64_t)i) == 0;
    free(s);
    return dup;
}

/* Base vertices of coincident parts (two surfaces touching at a point, e.g.
 * a scanned model's pieces) can land on one lattice point. The base's
 * positions are the encoder's choice (the details correct them), so each
 * later vertex of such a group is moved to the nearest free lattice point,
 * one whole unit at a time along +-x, +-y, +-z. Returns how many were moved,
 * or a negative error; duplicate_points says whether any remain. */
static int separate_points(int32_t *q, int32_t n, int bits)
{
    static const int dir[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 },
                                   { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
    const int32_t unit = 1 << WSS_GUARD_BITS, hi = ((1 << bits) - 1) << WSS_GUARD_BITS;
    int32_t *s = malloc(4 * (size_t)n * sizeof *s);
    if (!s)
        return WSS_ERR_NOMEM;
    int moved = 0;
    for (int round = 0; round < 4; round++) {
        /* rows of (x, y, z, vertex), sorted by point */
        for (int32_t v = 0; v < n; v++)
            memcpy(s + 4 * (int64_t)v, q + 3 * (int64_t)v, 3 * sizeof *s), s[4 * (int64_t)v + 3] = v;
        qsort(s, (size_t)n, 4 * sizeof *s, cmp_point);
        int any = 0;
        for (int32_t i = 1; i < n; i++) {
            if (cmp_point(s + 4 * (int64_t)(i - 1), s + 4 * (int64_t)i) != 0)
                continue;
            int32_t *p = q + 3 * (int64_t)s[4 * (int64_t)i + 3];
            for (int d = 0; d < 6; d++) {
                int32_t c[3];
                int ok = 1;
                for (int k = 0; k < 3; k++) {
                    c[k] = p[k] + (round + 1) * unit * dir[d][k];
                    ok &= c[k] >= 0 && c[k] <= hi;
                }
                /* free: not in the sorted table (moves of this round are
                 * checked again in the next) */
                int32_t lo = 0, up = n;
                while (ok && lo < up) {
                    int32_t mid = lo + (up - lo) / 2;
                    int c3 = cmp_point(s + 4 * (int64_t)mid, c);
                    if (c3 == 0)
                        ok = 0;
                    else if (c3 < 0)
                        lo = mid + 1;
                    else
                        up = mid;
                }
                if (ok) {
                    memcpy(p, c, sizeof c);
                    moved++, any = 1;
                    break;
                }
            }
        }
        if (!any)
            break;
    }
    free(s);
    return moved;
}

/* The key of the canonical order (SPEC 8.2 step 1) of each vertex of a base
 * with coordinates c: its point, its triangle count and the sums over its
 * triangles of their two other corners' coordinates, then the vertex (row of
 * 8: key[7] = v). Draco's renumbering keeps every key, so a key names the
 * same vertex before and after coding when no two vertices share one. */
static int64_t *canonical_keys(const int32_t *c, int32_t nv, const int32_t *tri, int32_t nf)
{
    int64_t *key = calloc(8 * (size_t)nv, sizeof *key);
    if (!key)
        return NULL;
    for (int32_t v = 0; v < nv; v++) {
        for (int k = 0; k < 3; k++)
            key[8 * (int64_t)v + k] = c[3 * (int64_t)v + k];
        key[8 * (int64_t)v + 7] = v;
    }
    for (int32_t f = 0; f < nf; f++)
        for (int k = 0; k < 3; k++) {
            int64_t *e = key + 8 * (int64_t)tri[3 * (int64_t)f + k];
            const int32_t b = tri[3 * (int64_t)f + (k + 1) % 3], d = tri[3 * (int64_t)f + (k + 2) % 3];
            e[3]++;
            for (int x = 0; x < 3; x++)
                e[4 + x] += (int64_t)c[3 * (int64_t)b + x] + c[3 * (int64_t)d + x];
        }
    return key;
}

static int cmp_key(const void *pa, const void *pb)
{
    const int64_t *a = pa, *b = pb;
    for (int k = 0; k < 7; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

/* Sorted canonical keys of a base (NULL: out of memory); *dup: whether two
 * vertices share one, which would leave their canonical order to Draco's. */
static int64_t *sorted_keys(const int32_t *c, int32_t nv, const int32_t *tri, int32_t nf, int *dup)
{
    int64_t *key = canonical_keys(c, nv, tri, nf);
    if (!key)
        return NULL;
    qsort(key, (size_t)nv, 8 * sizeof *key, cmp_key);
    *dup = 0;
    for (int32_t v = 1; v < nv && !*dup; v++)
        *dup = cmp_key(key + 8 * (int64_t)(v - 1), key + 8 * (int64_t)v) == 0;
    return key;
}

/* The decoded coarse base (dec, tri2: canonical order) gets the whole
 * coordinates q of the base vertex with the same canonical key over the
 * coarse base (coarse, tri: the encoder's order; keys all distinct). Two
 * vertices may share a coarse point (coincident parts, or points closer
 * than 2^K units): their triangles tell them apart. */
static int restore_low_bits(const int32_t *coarse, const int32_t *q, const int32_t *tri, int32_t n,
                            int32_t nf, int32_t *dec, const int32_t *tri2, int32_t ndec,
                            int32_t nf2)
{
    if (ndec != n || nf2 != nf)
        return WSS_ERR_DEGENERATE;
    int dup = 0;
    int64_t *ks = sorted_keys(coarse, n, tri, nf, &dup);
    int64_t *kd = ks ? canonical_keys(dec, n, tri2, nf) : NULL;
    if (!ks || !kd) {
        free(ks);
        return WSS_ERR_NOMEM;
    }
    int rc = dup ? WSS_ERR_DEGENERATE : 0;
    for (int32_t v = 0; v < n && !rc; v++) {
        const int64_t *e = bsearch(kd + 8 * (int64_t)v, ks, (size_t)n, 8 * sizeof *ks, cmp_key);
        if (!e)
            rc = WSS_ERR_DEGENERATE;
        else
            memcpy(dec + 3 * (int64_t)v, q + 3 * e[7], 3 * sizeof *dec);
    }
    free(ks);
    free(kd);
    return rc;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* World point of a lattice coordinate and back, in fine (guard-bit) units. */
static void to_world(const WssLattice *lat, const int32_t *q, double *p, int64_t n)
{
    for (int64_t i = 0; i < n; i++)
        wss_lattice_point(lat, q + 3 * i, p + 3 * i);
}

/* The tip floor (SPEC section 9): where the output still holds flipped
 * triangles after the check's repairs, they sit on tips of thin parts (a
 * cow's ear, horn or hoof, a small bone) whose base triangles are larger
 * than the tip: the original's normals around one such triangle point three
 * ways, and no placement of the level's vertices on the surface unfolds it
 * (RESULTS.md, "Untangling over disks"). What it takes is more base vertices
 * there: the original vertices near the flipped triangles are kept by the
 * decimator (locked) and the whole encode runs again, the ball growing by
 * TIP_GROWTH each round. Only a few flipped triangles are taken this way
 * (beyond TIP_MAX_FLIPS the cause is not a few tips), never after a work
 * cap stopped a repair (the re-encodes would cost as much again); a
 * round's output is kept only when it has fewer flipped triangles than the
 * best so far; rounds after the first run only within TIP_FACE_BUDGET
 * (encode_floored). */
#define TIP_MAX_FLIPS 64
#define TIP_RADIUS (1.0 / 128.0)
#define TIP_GROWTH 2.0
#define TIP_FACE_BUDGET 32768

/* What one encode leaves for the tip floor: the output's flipped
 * triangles (wss_remesh_count_flips on the finest level's reconstruction,
 * which is the decoder's output), the original vertices near them, and
 * whether a work cap stopped a repair (then a re-encode is not tried). */
typedef struct TipReport {
    int64_t flipped;
    int capped;
    uint8_t *near; /* in->nv bytes, caller-owned, may be NULL: set to 1 near a flipped triangle */
    double radius; /* ball around each flipped triangle's centroid, share of the diagonal */
    int64_t work;  /* surface work of the encode (wss_surface_work) */
    double *far;   /* in->nv, caller-owned, may be NULL: each original vertex's distance to
                      the output, as a share of the diagonal (measure_far) */
    int64_t lost;  /* with far: how many are farther than LOST_DIST */
    double farthest, diag; /* with far: the largest, and the diagonal (world units) */
} TipReport;

/* The lost-part floor (SPEC section 9): the bounded base keeps every
 * original vertex within 1/64 of the diagonal of the base, which can still
 * miss a part thinner than that (man: a Hausdorff distance of 0.9% of the
 * diagonal from level 1 to level 4, the RMS from the original to the output
 * three times the other way's; 73 dB at most); the remesh samples the
 * surface near each vertex's parents and never finds that part again. It
 * shows as original vertices whose distance to the output does not fall
 * with the levels. Where some are farther than LOST_DIST from the finest
 * level's reconstruction, the farthest, at least LOST_RADIUS apart, are
 * kept by the decimator (a few vertices a part: man 6 of its 96) and the
 * encode runs again; a round's output is kept only when fewer original
 * vertices are that far and it has no more flipped triangles. 1/256 is
 * above every finest-level distance of the meshes whose levels do converge
 * (bunny00 0.11%, homer 0.34%, refined_elephant 0.37% of the diagonal) and
 * below man's lost part (0.84%); RESULTS.md, "The lost-part floor". */
#define LOST_DIST (1.0 / 256.0)
#define LOST_RADIUS (1.0 / 64.0)
#define LOST_MAX_KEPT 64

/* Each original vertex's distance to the output (the level's triangles
 * at pos), as a share of the diagonal, into far, the largest into
 * *farthest; returns how many are farther than LOST_DIST, or a negative
 * error. One closest-point query a vertex on a search structure over the
 * output. */
static int64_t measure_far(const WssMesh *in, const WssSurface *surf, const WssSemiRegular *sr, int j,
                           const double *pos, double *far, double *farthest)
{
    WssMesh m = {0};
    WssSurface *out = NULL;
    int rc = wss_mesh_alloc(&m, (int32_t)sr->nv[j], (int32_t)sr->nf[j]);
    if (!rc) {
        memcpy(m.pos, pos, 3 * (size_t)sr->nv[j] * sizeof *pos);
        rc = wss_sr_triangles(sr, j, m.tri);
    }
    if (!rc)
        rc = wss_surface_create(&m, &out);
    int64_t n = 0;
    const double diag = wss_surface_diag(surf);
    *farthest = 0.0;
    for (int32_t v = 0; !rc && v < in->nv; v++) {
        WssSurfaceHit h;
        const int hit = wss_surface_closest(out, in->pos + 3 * (int64_t)v, INFINITY, NULL, &h) == 1;
        far[v] = hit ? h.dist / diag : 0.0;
        n += far[v] > LOST_DIST;
        *farthest = far[v] > *farthest ? far[v] : *farthest;
    }
    wss_surface_free(out);
    wss_mesh_free(&m);
    return rc ? (rc < 0 ? rc : -rc) : n;
}

typedef struct FarVertex {
    double d;
    int32_t v;
} FarVertex;

static int cmp_far(const void *pa, const void *pb)
{
    const FarVertex *a = pa, *b = pb;
    if (a->d != b->d)
        return a->d > b->d ? -1 : 1;
    return a->v < b->v ? -1 : a->v > b->v;
}

/* Marks in keep the original vertices farther than LOST_DIST, farthest
 * first, each at least LOST_RADIUS of the diagonal from those marked
 * before, at most LOST_MAX_KEPT; returns how many, or a negative error. */
static int32_t pick_lost(const WssMesh *in, const double *far, double diag, uint8_t *keep)
{
    int32_t n = 0;
    for (int32_t v = 0; v < in->nv; v++)
        n += far[v] > LOST_DIST;
    FarVertex *list = malloc((size_t)(n ? n : 1) * sizeof *list);
    if (!list)
        return WSS_ERR_NOMEM;
    n = 0;
    for (int32_t v = 0; v < in->nv; v++)
        if (far[v] > LOST_DIST)
            list[n].d = far[v], list[n++].v = v;
    qsort(list, (size_t)n, sizeof *list, cmp_far);
    int32_t picked[LOST_MAX_KEPT], np = 0;
    const double r2 = LOST_RADIUS * diag * LOST_RADIUS * diag;
    for (int32_t i = 0; i < n && np < LOST_MAX_KEPT; i++) {
        const double *p = in->pos + 3 * (int64_t)list[i].v;
        int near = 0;
        for (int32_t k = 0; k < np && !near; k++) {
            const double *q = in->pos + 3 * (int64_t)picked[k];
            const double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
            near = x * x + y * y + z * z < r2;
        }
        if (!near)
            picked[np++] = list[i].v;
    }
    for (int32_t k = 0; k < np; k++)
        keep[picked[k]] = 1;
    free(list);
    return np;
}

/* Marks the original vertices within r of each flipped triangle's
 * centroid, and the corners of the original face holding its closest
 * point (so that a tip smaller than the ball's resolution still gets a
 * vertex). A brute-force scan per triangle: the floor runs only on a few
 * flipped triangles (TIP_MAX_FLIPS). */
static void mark_near(const WssMesh *in, const WssSurface *surf, const int32_t *tri, const uint8_t *flag,
                      int64_t ntri, const double *pos, double r, uint8_t *near)
{
    for (int64_t t = 0; t < ntri; t++) {
        if (!flag[t])
            continue;
        double g[3];
        for (int k = 0; k < 3; k++)
            g[k] = (pos[3 * (int64_t)tri[3 * t] + k] + pos[3 * (int64_t)tri[3 * t + 1] + k] +
                    pos[3 * (int64_t)tri[3 * t + 2] + k]) / 3.0;
        WssSurfaceHit h;
        if (wss_surface_closest(surf, g, INFINITY, NULL, &h) == 1)
            for (int k = 0; k < 3; k++)
                near[in->tri[3 * (int64_t)h.face + k]] = 1;
        for (int32_t v = 0; v < in->nv; v++) {
            const double *p = in->pos + 3 * (int64_t)v;
            const double x = p[0] - g[0], y = p[1] - g[1], z = p[2] - g[2];
            if (x * x + y * y + z * z <= r * r)
                near[v] = 1;
        }
    }
}

static int encode_once(const WssMesh *in, const WssEncodeSettings *s, const uint8_t *keep, WssCoded *out,
                       WssEncodeStats *st, TipReport *tips, char *err, size_t errlen)
{
    if (!in || !s || !out)
        return WSS_ERR_INVAL;
    memset(out, 0, sizeof *out);
    WssEncodeStats local;
    if (!st)
        st = &local;
    memset(st, 0, sizeof *st);
    const double t_start = now_s();
    const clock_t c_start = clock();
    int rc = 0;
    WssMesh base = {0};
    WssSemiRegular *sr = NULL;
    WssSurface *surf = NULL;
    uint8_t *draco = NULL;
    int32_t *q = NULL, *coarse = NULL, *frames = NULL, *face = NULL, *prev_face = NULL, *predq = NULL;
    uint8_t *moved = NULL;
    double *rec = NULL, *pred = NULL, *normal = NULL, *target = NULL, *prev_target = NULL;
    const int L = s->levels;
    if (L < 1 || L > WSS_MAX_LEVELS)
        FAIL(WSS_ERR_LIMIT, "levels must be 1 to %d", WSS_MAX_LEVELS);
    if (!(s->quant > 0.0) || s->quant > 65536.0)
        FAIL(WSS_ERR_INVAL, "the quantisation step must be above 0 and at most 65536");
    const int32_t want = s->base_faces > 0 ? s->base_faces : WSS_BASE_MIN_FACES;
    double held = 0.0;

    /* 1. Base mesh. */
    if (in->nf > want) {
        /* An explicit --base-faces is a floor, not a size: the bounded walk
         * from the ceiling stops above it where a further step would take an
         * original vertex farther than the bound from the base (a thin part
         * lost: cow's ear, the thin bones), as for the default base. */
        const int32_t ceiling = default_base_ceiling(in);
        const double bound = s->base_bound > 0.0 ? s->base_bound : WSS_BASE_MAX_DIST;
        rc = wss_decimate_bounded(in, want, want > ceiling ? want : ceiling, bound, keep, &base, &held, err,
                                  errlen);
        if (rc != 0)
            goto done;
    } else if ((rc = wss_mesh_copy(&base, in)) != 0 || (rc = wss_mesh_compact(&base)) != 0) {
        FAIL(rc, "%s", wss_strerror(rc));
    }
    if (s->verbose && held > 0.0)
        fprintf(stderr, "encode: base mesh %d faces, original vertices within %.4g of the diagonal (%.2f s)\n",
                base.nf, held, now_s() - t_start);
    else if (s->verbose)
        fprintf(stderr, "encode: base mesh %d faces (%.2f s)\n", base.nf, now_s() - t_start);

    /* 2. Lattice over the original's box; base snapped to whole units. */
    if ((rc = wss_lattice_fit(in, s->bits, &out->lattice)) != 0)
        FAIL(rc, "cannot fit a %d-bit lattice to the mesh", s->bits);
    const WssLattice *lat = &out->lattice;
    if (!(q = malloc(3 * (size_t)base.nv * sizeof *q)))
        FAIL(WSS_ERR_NOMEM, "out of memory");
    for (int32_t v = 0; v < base.nv; v++)
        wss_lattice_quantise(lat, base.pos + 3 * (int64_t)v, q + 3 * (int64_t)v);

    /* Two base vertices on one lattice point would make a degenerate base (and
     * an ambiguous canonical order): separate them, and refuse with the reason
     * when that fails. */
    if ((rc = duplicate_points(q, base.nv)) > 0) {
        int moved = separate_points(q, base.nv, s->bits);
        if (moved < 0)
            FAIL(moved, "out of memory");
        if (s->verbose)
            fprintf(stderr, "encode: %d base vertices moved off a shared lattice point\n", moved);
        rc = duplicate_points(q, base.nv);
    }
    if (rc != 0)
        FAIL(rc < 0 ? rc : WSS_ERR_DEGENERATE,
             "two base vertices fall on one lattice point at %d bits (the mesh has coincident "
             "parts): try more --bits",
             s->bits);

    /* 3. Lossless base coding; everything after continues from its decode.
     * A progressive base (SPEC 10.9) codes the coarse base, whose canonical
     * order numbers the base; its low bits travel as refinement planes. The
     * shift drops where two coarse vertices would share a canonical key
     * (their order would depend on Draco's); sharing a coarse point only is
     * fine, the key's triangle sums tell them apart. */
    int shift = s->base_shift < 0 ? 0 : s->base_shift > 15 ? 15 : s->base_shift;
    if (shift >= s->bits)
        shift = s->bits - 1;
    if (shift > 0 && !(coarse = malloc(3 * (size_t)base.nv * sizeof *coarse)))
        FAIL(WSS_ERR_NOMEM, "out of memory");
    for (; shift > 0; shift--) {
        wss_base_coarse(q, base.nv, shift, coarse);
        int dup = 0;
        int64_t *keys = sorted_keys(coarse, base.nv, base.tri, base.nf, &dup);
        if (!keys)
            FAIL(WSS_ERR_NOMEM, "out of memory");
        free(keys);
        if (!dup)
            break;
    }
    size_t dlen = 0;
    rc = wss_base_encode(shift ? coarse : q, base.nv, base.tri, base.nf, &draco, &dlen, err, errlen);
    if (rc == 0) {
        int32_t *q2 = NULL, *tri2 = NULL, nv2 = 0, nf2 = 0;
        if ((rc = wss_base_decode(draco, dlen, &q2, &nv2, &tri2, &nf2, err, errlen)) != 0)
            goto done;
        out->base_q = q2, out->base_tri = tri2, out->nbv = nv2, out->nbf = nf2;
        if (shift && (rc = restore_low_bits(coarse, q, base.tri, base.nv, base.nf, q2, tri2, nv2,
                                            nf2)) != 0)
            FAIL(rc, "the coarse base does not match the base (%s)", wss_strerror(rc));
        out->base_shift = shift;
    } else if (rc == WSS_ERR_UNSUPPORTED) {
        rc = 0;
        out->nbv = base.nv, out->nbf = base.nf;
        out->base_q = q, q = NULL;
        if (!(out->base_tri = malloc(3 * (size_t)base.nf * sizeof(int32_t))))
            FAIL(WSS_ERR_NOMEM, "out of memory");
        memcpy(out->base_tri, base.tri, 3 * (size_t)base.nf * sizeof(int32_t));
    } else {
        goto done;
    }
    st->base_faces = out->nbf;

    /* 4. Semi-regular topology over the coded base, and the original's BVH. */
    if ((rc = wss_sr_create(out->base_tri, out->nbf, out->nbv, L, &sr, err, errlen)) != 0)
        goto done;
    if ((rc = wss_sr_set_base(sr, out->base_q)) != 0)
        FAIL(rc, "%s", wss_strerror(rc));
    {
        uint8_t digest[16];
        wss_sr_md5(sr, 0, digest, st->md5[0]);
    }
    if ((rc = wss_surface_create(in, &surf)) != 0)
        FAIL(rc, "cannot prepare the surface for queries: %s", wss_strerror(rc));
    const int64_t nmax = sr->nv[L];
    pred = malloc(3 * (size_t)nmax * sizeof *pred);
    normal = malloc(3 * (size_t)nmax * sizeof *normal);
    target = malloc(3 * (size_t)nmax * sizeof *target);
    prev_target = malloc(3 * (size_t)nmax * sizeof *prev_target);
    face = malloc((size_t)nmax * sizeof *face);
    prev_face = malloc((size_t)nmax * sizeof *prev_face);
    frames = malloc(9 * (size_t)nmax * sizeof *frames);
    predq = malloc(3 * (size_t)nmax * sizeof *predq);
    rec = malloc(3 * (size_t)nmax * sizeof *rec);
    moved = malloc((size_t)nmax);
    if (!pred || !normal || !target || !prev_target || !face || !prev_face || !frames || !predq || !rec ||
        !moved)
        FAIL(WSS_ERR_NOMEM, "out of memory");

    /* Level 0 targets: the base vertices' closest points on the original. */
    to_world(lat, sr->pos[0], pred, sr->nbv);
    if ((rc = wss_remesh_base(surf, sr->nbv, pred, prev_target, prev_face)) != 0)
        FAIL(rc, "cannot place the base vertices on the surface: %s", wss_strerror(rc));

    out->levels = L;
    out->quant_step = (int32_t)lrint(s->quant * (1 << WSS_GUARD_BITS));
    if (out->quant_step < 1)
        out->quant_step = 1;
    const double unit = lat->step / (1 << WSS_GUARD_BITS); /* world size of one fine unit */
    const double qs = (double)out->quant_step;
    int64_t last_flips = 0; /* flipped triangles of the last level's reconstruction */
    int last_known = 0;     /* 1: last_flips was counted after the last move */
    for (int j = 0; j < L; j++) {
        const int64_t nv = sr->nv[j + 1];
        /* 5. Loop prediction from the reconstruction of level j. */
        if ((rc = wss_loop_predict(sr, j)) != 0 || (rc = wss_frames(sr, j + 1, frames)) != 0)
            FAIL(rc, "%s", wss_strerror(rc));
        to_world(lat, sr->pos[j + 1], pred, nv);
        for (int64_t i = 0; i < 3 * nv; i++)
            normal[i] = frames[9 * (i / 3) + i % 3] / (double)(1 << WSS_FRAME_BITS);
        /* 6. Remesh: surface targets for every vertex of level j + 1. */
        WssRemeshLevelStats rs;
        memset(&rs, 0, sizeof rs);
        const int64_t work0 = wss_surface_work(surf);
        if ((rc = wss_remesh_level(surf, sr, j, pred, normal, prev_target, prev_face, target, face,
                                   &rs)) != 0)
            FAIL(rc, "remeshing level %d failed: %s", j + 1, wss_strerror(rc));
        const int64_t work1 = wss_surface_work(surf);
        if (s->verbose && rs.repair_capped)
            fprintf(stderr, "encode: level %d: fold repairs stopped at their work cap, %lld folds left\n",
                    j + 1, (long long)rs.folds_left);
        st->samples[j + 1] = rs.samples;
        st->fallbacks[j + 1] = rs.fallbacks;
        st->repaired[j + 1] = rs.repaired;
        /* 7. Details in the prediction's local frame, quantised. */
        int32_t *c = calloc(3 * (size_t)nv, sizeof *c);
        if (!c)
            FAIL(WSS_ERR_NOMEM, "out of memory");
        out->coeff[j + 1] = c;
        const int64_t first = s->even_details ? 0 : sr->nv[j];
        for (int64_t v = first; v < nv; v++)
            analyse(frames + 9 * v, target + 3 * v, pred + 3 * v, unit, qs, c + 3 * v);
        double en = 0.0, et = 0.0;
        for (int64_t v = first; v < nv; v++) {
            const int32_t *f = frames + 9 * v;
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = (target[3 * v + k] - pred[3 * v + k]) / unit;
            for (int a = 0; a < 3; a++) {
                const double x = (d[0] * f[3 * a] + d[1] * f[3 * a + 1] + d[2] * f[3 * a + 2]) /
                                 (double)(1 << WSS_FRAME_BITS);
                if (a == 0)
                    en += x * x;
                else
                    et += x * x;
            }
        }
        st->normal_energy[j + 1] = en + et > 0 ? en / (en + et) : 1.0;
        /* 8. The decoder's reconstruction of level j + 1, then its check
         * against the original (remesh_unflip.c): flipped triangles of the
         * reconstruction get new targets, whose details are taken again,
         * until none is left or a round moves nothing. */
        memcpy(predq, sr->pos[j + 1], 3 * (size_t)nv * sizeof *predq);
        wss_apply_details(sr, j + 1, frames, c, out->quant_step);
        to_world(lat, sr->pos[j + 1], rec, nv);
        int64_t flips = 0;
        int capped = 0;
        QuantCtx qc = {lat, frames, predq, pred, unit, qs, out->quant_step};
        last_known = 0;
        for (int round = 0; round < UNFLIP_ROUNDS; round++) {
            memset(moved, 0, (size_t)nv);
            const int64_t n = wss_remesh_unflip(surf, sr, j + 1, round, (int32_t)first, rec, pred,
                                                quantise_vertex, &qc, target, face, moved, &flips, &capped);
            if (n < 0)
                FAIL((int)n, "checking level %d failed: %s", j + 1, wss_strerror((int)n));
            last_flips = flips;
            if (n == 0) {
                last_known = 1;
                break;
            }
            for (int64_t v = first; v < nv; v++)
                if (moved[v])
                    analyse(frames + 9 * v, target + 3 * v, pred + 3 * v, unit, qs, c + 3 * v);
            memcpy(sr->pos[j + 1], predq, 3 * (size_t)nv * sizeof *predq);
            wss_apply_details(sr, j + 1, frames, c, out->quant_step);
            to_world(lat, sr->pos[j + 1], rec, nv);
            if (s->verbose)
                fprintf(stderr, "encode: level %d: check round %d: %lld flipped, %lld moved%s\n", j + 1,
                        round, (long long)flips, (long long)n, capped ? ", stopped at its work cap" : "");
            /* A capped round would spend as much again for less. */
            if (capped)
                break;
        }
        /* The finest level's last repair (remesh_unflip_last.c): only where
         * flipped triangles are left, so outputs without any are unchanged. */
        if (j == L - 1 && last_flips > 0 && !capped) {
            /* The tip floor marks the check's flipped triangles as well as
             * what the repair leaves: the repair may fix a triangle at a tip
             * by moving the pleat beside it. */
            if (tips && tips->near && last_flips <= TIP_MAX_FLIPS) {
                const int64_t ntri = sr->nf[L];
                int32_t *tri = malloc(3 * (size_t)ntri * sizeof *tri);
                uint8_t *flag = malloc((size_t)ntri);
                if (!tri || !flag) {
                    free(tri), free(flag);
                    FAIL(WSS_ERR_NOMEM, "out of memory");
                }
                wss_sr_triangles(sr, L, tri);
                if (wss_remesh_count_flips(surf, tri, ntri, rec, flag) <= TIP_MAX_FLIPS)
                    mark_near(in, surf, tri, flag, ntri, rec, tips->radius * wss_surface_diag(surf), tips->near);
                free(tri), free(flag);
            }
            memset(moved, 0, (size_t)nv);
            int64_t left = 0;
            const int64_t n = wss_remesh_unflip_last(surf, sr, j + 1, rec, quantise_vertex, &qc, target, face,
                                                     moved, &left);
            if (n < 0)
                FAIL((int)n, "checking level %d failed: %s", j + 1, wss_strerror((int)n));
            if (n > 0) {
                for (int64_t v = first; v < nv; v++)
                    if (moved[v])
                        analyse(frames + 9 * v, target + 3 * v, pred + 3 * v, unit, qs, c + 3 * v);
                memcpy(sr->pos[j + 1], predq, 3 * (size_t)nv * sizeof *predq);
                wss_apply_details(sr, j + 1, frames, c, out->quant_step);
                to_world(lat, sr->pos[j + 1], rec, nv);
                last_known = 0;
            }
            if (s->verbose)
                fprintf(stderr, "encode: level %d: last repair: %lld flipped -> %lld, %lld moved\n", j + 1,
                        (long long)last_flips, (long long)left, (long long)n);
        }
        if (tips && (capped || rs.repair_capped))
            tips->capped = 1;
        const int64_t work2 = wss_surface_work(surf);
        memcpy(pred, rec, 3 * (size_t)nv * sizeof *rec);
        double e_all = 0.0, e_even = 0.0;
        for (int64_t v = 0; v < nv; v++) {
            double d2 = 0.0;
            for (int k = 0; k < 3; k++) {
                const double d = (pred[3 * v + k] - target[3 * v + k]) / lat->step;
                d2 += d * d;
            }
            e_all += d2;
            if (v < sr->nv[j])
                e_even += d2;
        }
        st->remesh_rms[j + 1] = sqrt(e_all / (double)nv);
        st->even_rms[j + 1] = sqrt(e_even / (double)sr->nv[j]);
        if (s->verbose)
            fprintf(stderr,
                    "encode: level %d: %lld vertices, %lld samples, %lld fallbacks, %lld repaired, "
                    "%lld capped searches, rms to remesh %.3f units, normal energy %.1f%%, surface work "
                    "%.1f (remesh: %.1f sampling) + %.1f (check) per triangle (%.2f s)\n",
                    j + 1, (long long)nv, (long long)rs.samples, (long long)rs.fallbacks,
                    (long long)rs.repaired, (long long)rs.capped, st->remesh_rms[j + 1],
                    100 * st->normal_energy[j + 1], (double)(work1 - work0) / (double)sr->nf[j + 1],
                    (double)rs.work_sample / (double)sr->nf[j + 1],
                    (double)(work2 - work1) / (double)sr->nf[j + 1], now_s() - t_start);
        uint8_t digest[16];
        wss_sr_md5(sr, j + 1, digest, st->md5[j + 1]);
        memcpy(prev_target, target, 3 * (size_t)nv * sizeof *target);
        memcpy(prev_face, face, (size_t)nv * sizeof *face);
    }
    /* The output's flipped triangles, for the tip floor (encode_floored). */
    if (tips) {
        tips->work = wss_surface_work(surf);
        tips->flipped = last_flips;
        if (!last_known || (last_flips > 0 && last_flips <= TIP_MAX_FLIPS && tips->near)) {
            const int64_t ntri = sr->nf[L];
            int32_t *tri = malloc(3 * (size_t)ntri * sizeof *tri);
            uint8_t *flag = malloc((size_t)ntri);
            if (!tri || !flag) {
                free(tri), free(flag);
                FAIL(WSS_ERR_NOMEM, "out of memory");
            }
            wss_sr_triangles(sr, L, tri);
            tips->flipped = wss_remesh_count_flips(surf, tri, ntri, pred, flag);
            if (tips->near && tips->flipped > 0 && tips->flipped <= TIP_MAX_FLIPS)
                mark_near(in, surf, tri, flag, ntri, pred, tips->radius * wss_surface_diag(surf), tips->near);
            free(tri), free(flag);
        }
    }
    /* The original vertices far from the output, for the lost-part floor. */
    if (tips && tips->far) {
        const int64_t n = measure_far(in, surf, sr, L, pred, tips->far, &tips->farthest);
        if (n < 0)
            FAIL((int)n, "cannot measure the output against the original: %s", wss_strerror((int)n));
        tips->lost = n;
        tips->diag = wss_surface_diag(surf);
    }
done:
    st->seconds = now_s() - t_start;
    st->cpu_seconds = (double)(clock() - c_start) / CLOCKS_PER_SEC;
    wss_mesh_free(&base);
    wss_sr_free(sr);
    wss_surface_free(surf);
    free(draco);
    free(q), free(coarse), free(frames), free(face), free(prev_face);
    free(pred), free(normal), free(target), free(prev_target);
    free(predq), free(rec), free(moved);
    if (rc)
        wss_coded_free(out);
    return rc;
}

/* encode_once, then the tip floor's rounds and the lost-part floor's
 * (both above). */
static int encode_floored(const WssMesh *in, const WssEncodeSettings *s, WssCoded *out, WssEncodeStats *st,
                          char *err, size_t errlen)
{
    WssEncodeStats local;
    if (!st)
        st = &local;
    const int rounds = s->tip_rounds < 0 ? 0 : s->tip_rounds;
    const int lost_rounds = s->lost_rounds < 0 ? 0 : s->lost_rounds;
    /* keep: the tip floor's marks; used: the kept vertices of the output
     * chosen so far; far / far2: the chosen output's distances and the
     * next round's. */
    uint8_t *keep = rounds > 0 ? calloc((size_t)in->nv, 1) : NULL;
    uint8_t *used = lost_rounds > 0 ? calloc((size_t)in->nv, 1) : NULL;
    double *far = lost_rounds > 0 ? malloc((size_t)in->nv * sizeof *far) : NULL;
    double *far2 = lost_rounds > 0 ? malloc((size_t)in->nv * sizeof *far2) : NULL;
    uint8_t *snapshot = rounds > 0 || lost_rounds > 0 ? malloc((size_t)in->nv) : NULL;
    int rc = 0;
    if ((rounds > 0 && !keep) || (lost_rounds > 0 && (!used || !far || !far2)) ||
        ((rounds || lost_rounds) && !snapshot)) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    TipReport tips = {0, 0, keep, TIP_RADIUS, 0, far, 0, 0, 0};
    rc = encode_once(in, s, NULL, out, st, rounds > 0 || lost_rounds > 0 ? &tips : NULL, err, errlen);
    double secs = st->seconds, cpu = st->cpu_seconds;
    int64_t best = tips.flipped;
    const int32_t base0 = st->base_faces;
    int32_t last_kept = 0;
    int64_t encodes = 1;
    for (int r = 0; rc == 0 && r < rounds && best > 0 && best <= TIP_MAX_FLIPS && !tips.capped; r++) {
        /* Each round costs a whole encode, the decimation of the input
         * first (ChineseDragon-10kv, 19,994 faces: about 3 s CPU each at
         * level 4): the first round always runs, later ones only while the
         * encodes so far and the next decimate at most TIP_FACE_BUDGET input
         * faces in all (bones, 4,204 faces: up to seven encodes; the dragon
         * and larger meshes: one round). */
        if (r > 0 && (int64_t)(r + 2) * in->nf > TIP_FACE_BUDGET)
            break;
        int32_t kept = 0;
        for (int32_t v = 0; v < in->nv; v++)
            kept += keep[v] != 0;
        if (kept == last_kept)
            break; /* nothing new to keep: the same encode again */
        last_kept = kept;
        if (s->verbose)
            fprintf(stderr, "encode: %lld flipped triangles in the output (surface work %lld, input %d faces, "
                    "%.2f s CPU): again with %d original vertices kept\n",
                    (long long)best, (long long)tips.work, in->nf, cpu, kept);
        /* The kept vertices are added to the first base, not traded for
         * vertices elsewhere: the floor rises by two faces for each (a
         * vertex added inside a closed mesh adds two faces). */
        WssEncodeSettings s2 = *s;
        const int64_t floor = (int64_t)base0 + 2 * (int64_t)kept;
        s2.base_faces = floor > INT32_MAX ? INT32_MAX : (int32_t)floor;
        WssCoded alt;
        WssEncodeStats st2;
        TipReport t2 = {0, 0, keep, TIP_RADIUS, 0, far2, 0, 0, 0};
        for (int k = 0; k <= r; k++)
            t2.radius *= TIP_GROWTH;
        /* The next round's marks are added to this round's (a round not
         * kept marks its own flipped triangles too: they are tips as well);
         * a round that fails ends the floor. */
        memcpy(snapshot, keep, (size_t)in->nv);
        const int rc2 = encode_once(in, &s2, snapshot, &alt, &st2, &t2, NULL, 0);
        encodes++;
        if (rc2 != 0)
            break;
        secs += st2.seconds, cpu += st2.cpu_seconds;
        if (s->verbose)
            fprintf(stderr, "encode: %d base faces, %lld flipped triangles in the output%s\n", st2.base_faces,
                    (long long)t2.flipped, t2.flipped < best ? "" : ": not kept");
        tips.capped |= t2.capped;
        if (t2.flipped >= best) {
            wss_coded_free(&alt);
            continue;
        }
        wss_coded_free(out);
        *out = alt;
        *st = st2;
        best = t2.flipped;
        if (used) {
            memcpy(used, snapshot, (size_t)in->nv);
            double *t = far;
            far = far2, far2 = t;
            tips.lost = t2.lost, tips.farthest = t2.farthest, tips.diag = t2.diag;
        }
    }
    /* The lost-part floor: the chosen output's kept vertices and the
     * farthest of its lost ones kept in the base, the floor raised by two
     * faces for each new one; the same budget as the tip floor's rounds. */
    for (int r = 0; rc == 0 && r < lost_rounds && tips.lost > 0; r++) {
        if (r > 0 && (encodes + 1) * (int64_t)in->nf > TIP_FACE_BUDGET)
            break;
        memcpy(snapshot, used, (size_t)in->nv);
        const int32_t added = pick_lost(in, far, tips.diag, snapshot);
        if (added < 0) {
            rc = added;
            break;
        }
        if (s->verbose)
            fprintf(stderr, "encode: %lld original vertices farther than 1/%.0f of the diagonal from the "
                    "output (the farthest %.3g%%): again with %d more kept in the base\n",
                    (long long)tips.lost, 1.0 / LOST_DIST, 100 * tips.farthest, added);
        WssEncodeSettings s2 = *s;
        const int64_t floor = (int64_t)st->base_faces + 2 * (int64_t)added;
        s2.base_faces = floor > INT32_MAX ? INT32_MAX : (int32_t)floor;
        WssCoded alt;
        WssEncodeStats st2;
        TipReport t2 = {0, 0, NULL, TIP_RADIUS, 0, far2, 0, 0, 0};
        encodes++;
        if (encode_once(in, &s2, snapshot, &alt, &st2, &t2, NULL, 0) != 0)
            break;
        secs += st2.seconds, cpu += st2.cpu_seconds;
        const int better = t2.lost < tips.lost && t2.flipped <= best;
        if (s->verbose)
            fprintf(stderr,
                    "encode: %d base faces, %lld original vertices that far, %lld flipped triangles%s\n",
                    st2.base_faces, (long long)t2.lost, (long long)t2.flipped, better ? "" : ": not kept");
        if (!better) {
            wss_coded_free(&alt);
            break;
        }
        wss_coded_free(out);
        *out = alt;
        *st = st2;
        best = t2.flipped;
        tips.lost = t2.lost, tips.farthest = t2.farthest;
        memcpy(used, snapshot, (size_t)in->nv);
        double *t = far;
        far = far2, far2 = t;
    }
    st->seconds = secs, st->cpu_seconds = cpu;
done:
    free(keep), free(used), free(far), free(far2), free(snapshot);
    return rc;
}

/* The bytes at which c's default stream reaches `target` dB against the
 * original (the project's metric, 10^5 samples a side): prefixes growing by
 * 1/8 from the base's end are decoded until one reaches it, and the bytes
 * are interpolated, log-linear in PSNR, between it and the prefix before
 * (the steps alone would tie candidates within 12%); INFINITY when none
 * does, negative on an error. */
#define RATE_SAMPLES 100000
static double bytes_at_psnr(const WssMesh *in, const WssCoded *c, double target)
{
    uint8_t *b = NULL;
    size_t len = 0;
    WssStreamInfo info;
    if (wss_stream_write(c, &b, &len, NULL, 0) || wss_stream_info(b, len, &info, NULL, 0)) {
        free(b);
        return -1.0;
    }
    double found = INFINITY, prev_bytes = 0.0, prev_psnr = 0.0;
    double n = (double)(info.header_bytes + info.part_bytes[0] + 4);
    for (int done = 0; !done; n *= 1.125) {
        const size_t k = n >= (double)len ? len : (size_t)n;
        done = k == len;
        WssCoded d;
        int trunc = 0;
        WssSemiRegular *sr = NULL;
        WssMesh m = {0};
        WssDistance dist;
        int rc = wss_stream_read(b, k, &d, &trunc, NULL, 0);
        if (!rc) {
            rc = wss_reconstruct(&d, d.levels, 1, &sr, NULL, 0);
            if (!rc)
                rc = wss_sr_to_mesh(sr, &d.lattice, d.levels, 0, &m);
            if (!rc)
                rc = wss_distance(in, &m, RATE_SAMPLES, &dist, NULL, 0);
            wss_mesh_free(&m);
            wss_sr_free(sr);
            wss_coded_free(&d);
        }
        if (rc && k > info.header_bytes + info.part_bytes[0] + 4) {
            found = -1.0;
            break;
        }
        if (!rc && dist.psnr >= target) {
            found = (double)k;
            if (prev_bytes > 0.0 && prev_psnr < target && dist.psnr > prev_psnr)
                found = exp(log(prev_bytes) + (target - prev_psnr) / (dist.psnr - prev_psnr) *
                                                  (log((double)k) - log(prev_bytes)));
            break;
        }
        if (!rc)
            prev_bytes = (double)k, prev_psnr = dist.psnr;
    }
    free(b);
    return found;
}

/* The base chosen by rate (SPEC section 9): the bounded base, whose 1/64
 * fidelity bound can still drop a part that the remesh then never finds
 * (man: 73 dB at most without the lost-part floor), against the bases of
 * tighter bounds and of the ceiling; the one with the fewest bytes at
 * WSS_RATE_TARGET_DB wins (ties: the earlier). The bytes do not move with
 * the base's size alike on every mesh (bytes_at_psnr, at 1/64, 1/96, 1/128
 * and the ceiling): homer 3,596 / 2,964 / 2,809 / 2,757 (684 to 2,000
 * faces), mushroom 1,102 / 1,054 / 1,596 / 1,666 (259 to 1,152); RESULTS.md,
 * "The base by rate among four". */
#define WSS_RATE_TARGET_DB 60.0

int wss_encode(const WssMesh *in, const WssEncodeSettings *s, WssCoded *out, WssEncodeStats *st,
               char *err, size_t errlen)
{
    if (!in || !s || !out)
        return WSS_ERR_INVAL;
    if (!s->base_by_rate || s->base_faces > 0 || in->nf <= WSS_BASE_MIN_FACES)
        return encode_floored(in, s, out, st, err, errlen);
    WssEncodeStats local;
    if (!st)
        st = &local;
    int rc = encode_floored(in, s, out, st, err, errlen);
    if (rc)
        return rc;
    double best = bytes_at_psnr(in, out, WSS_RATE_TARGET_DB);
    double secs = st->seconds, cpu = st->cpu_seconds;
    if (s->verbose)
        fprintf(stderr, "encode: bytes at %.0f dB: %.0f with %d base faces\n", WSS_RATE_TARGET_DB, best,
                out->nbf);
    static const double bounds[] = {1.0 / 96.0, 1.0 / 128.0, 0.0};
    int32_t tried[4] = {out->nbf, 0, 0, 0};
    int ntried = 1;
    for (int k = 0; k < 3 && best >= 0.0; k++) {
        WssEncodeSettings s2 = *s;
        if (bounds[k] > 0.0)
            s2.base_bound = bounds[k];
        else if ((s2.base_faces = default_base_ceiling(in)) <= tried[0])
            continue; /* the bounded walk kept the ceiling's base */
        WssCoded alt;
        WssEncodeStats st2;
        if (encode_floored(in, &s2, &alt, &st2, NULL, 0) != 0)
            continue;
        secs += st2.seconds, cpu += st2.cpu_seconds;
        int seen = 0;
        for (int i = 0; i < ntried; i++)
            seen |= tried[i] == alt.nbf;
        if (seen) { /* the same base size as a candidate before: the same walk's stop */
            wss_coded_free(&alt);
            continue;
        }
        tried[ntried++] = alt.nbf;
        const double b = bytes_at_psnr(in, &alt, WSS_RATE_TARGET_DB);
        if (s->verbose)
            fprintf(stderr, "encode: bytes at %.0f dB: %.0f with %d base faces\n", WSS_RATE_TARGET_DB, b,
                    alt.nbf);
        if (b >= 0.0 && b < best) {
            wss_coded_free(out);
            *out = alt;
            *st = st2;
            best = b;
        } else {
            wss_coded_free(&alt);
        }
    }
    st->seconds = secs, st->cpu_seconds = cpu;
    return 0;
}
