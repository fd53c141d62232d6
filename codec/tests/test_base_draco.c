/* Tests of the Draco base coding (wss_base_encode / wss_base_decode): every
 * coordinate and every oriented triangle comes back (as sets, Draco being
 * free to reorder), the decoded order is a fixed point of a second round
 * trip, bad input is refused, and damaged payloads fail without crashing.
 * Real meshes (decimated) are used when the mesh cache has them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "../../tools/testdata.h"
#include "wss_codec.h"

static int cmp_n(const int32_t *x, const int32_t *y, int n)
{
    for (int i = 0; i < n; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}

static int cmp_i32x3(const void *a, const void *b)
{
    return cmp_n(a, b, 3);
}

static int cmp_i32x9(const void *a, const void *b)
{
    return cmp_n(a, b, 9);
}

/* The triangles as 9 coordinates each, rotated so that the smallest corner
 * comes first (orientation kept), sorted: the mesh up to renumbering. */
static int32_t *triangle_set(const int32_t *q, const int32_t *tri, int32_t nf)
{
    int32_t *s = malloc(9 * (size_t)nf * sizeof *s);
    for (int32_t f = 0; f < nf; f++) {
        int first = 0;
        for (int k = 1; k < 3; k++)
            if (cmp_i32x3(q + 3 * tri[3 * f + k], q + 3 * tri[3 * f + first]) < 0)
                first = k;
        for (int k = 0; k < 3; k++)
            memcpy(s + 9 * f + 3 * k, q + 3 * tri[3 * f + (first + k) % 3], 12);
    }
    qsort(s, (size_t)nf, 36, cmp_i32x9);
    return s;
}

static int32_t *vertex_set(const int32_t *q, int32_t nv)
{
    int32_t *s = malloc(3 * (size_t)nv * sizeof *s);
    memcpy(s, q, 3 * (size_t)nv * sizeof *s);
    qsort(s, (size_t)nv, 12, cmp_i32x3);
    return s;
}

/* Quantises m to a 16-bit lattice and checks the lossless round trip.
 * Returns the payload size. */
static size_t check_mesh(const char *name, const WssMesh *m)
{
    WssLattice lat;
    CHECK(wss_lattice_fit(m, 16, &lat) == 0, "%s: lattice", name);
    int32_t *q = malloc(3 * (size_t)m->nv * sizeof *q);
    for (int32_t v = 0; v < m->nv; v++)
        wss_lattice_quantise(&lat, m->pos + 3 * (size_t)v, q + 3 * (size_t)v);
    char err[256] = "";
    uint8_t *bytes = NULL;
    size_t len = 0;
    int rc = wss_base_encode(q, m->nv, m->tri, m->nf, &bytes, &len, err, sizeof err);
    CHECK(rc == 0, "%s: encode: %s", name, err);
    int32_t *dq = NULL, *dt = NULL, nv = 0, nf = 0;
    rc = rc ? rc : wss_base_decode(bytes, len, &dq, &nv, &dt, &nf, err, sizeof err);
    CHECK(rc == 0, "%s: decode: %s", name, err);
    if (rc) {
        free(q);
        free(bytes);
        return 0;
    }
    CHECK(nv == m->nv && nf == m->nf, "%s: %d vertices, %d faces back for %d, %d", name, nv, nf,
          m->nv, m->nf);
    /* the connectivity's declared counts, read without decoding: the faces
     * exactly, the vertex slots at least the vertices */
    int64_t cv = 0, cf = 0;
    CHECK(wss_base_counts(bytes, len, &cv, &cf) == 0 && cf == m->nf && cv >= m->nv &&
              cv <= (int64_t)m->nv + m->nf,
          "%s: declared counts %lld / %lld for %d / %d", name, (long long)cv, (long long)cf, m->nv,
          m->nf);
    /* a head declaring 2^28 faces (a few bytes changed) is refused before
     * Draco allocates for it; the payload is copied and patched past the
     * vertex count's varint */
    uint8_t *big = malloc(len + 8);
    size_t o = 12;
    while (o < len && (bytes[o] & 0x80))
        o++;
    o++;
    size_t f = o;
    while (f < len && (bytes[f] & 0x80))
        f++;
    f++;
    memcpy(big, bytes, o);
    const uint8_t faces28[5] = {0x80, 0x80, 0x80, 0x80, 0x01}; /* 2^28 as a varint */
    memcpy(big + o, faces28, 5);
    memcpy(big + o + 5, bytes + f, len - f);
    const size_t blen = o + 5 + (len - f);
    int32_t *bq = NULL, *bt = NULL, bnv = 0, bnf = 0;
    CHECK(wss_base_decode(big, blen, &bq, &bnv, &bt, &bnf, err, sizeof err) == WSS_ERR_CORRUPT,
          "%s: a head of 2^28 faces is decoded", name);
    free(bq), free(bt), free(big);
    if (nv == m->nv && nf == m->nf) {
        int32_t *a = vertex_set(q, nv), *b = vertex_set(dq, nv);
        CHECK(!memcmp(a, b, 12 * (size_t)nv), "%s: the coordinates differ", name);
        free(a), free(b);
        a = triangle_set(q, m->tri, nf), b = triangle_set(dq, dt, nf);
        CHECK(!memcmp(a, b, 36 * (size_t)nf), "%s: the triangles differ", name);
        free(a), free(b);
        for (int32_t i = 0; i < 3 * nv; i++)
            if (dq[i] % (1 << WSS_GUARD_BITS)) {
                CHECK(0, "%s: coordinate %d is not a whole lattice unit", name, i);
                break;
            }
    }
    /* The decoded order is canonical: coding it again gives it back as is,
     * which the stream writer relies on. */
    uint8_t *b2 = NULL;
    size_t len2 = 0;
    int32_t *q2 = NULL, *t2 = NULL, nv2 = 0, nf2 = 0;
    rc = wss_base_encode(dq, nv, dt, nf, &b2, &len2, err, sizeof err);
    rc = rc ? rc : wss_base_decode(b2, len2, &q2, &nv2, &t2, &nf2, err, sizeof err);
    CHECK(rc == 0 && nv2 == nv && nf2 == nf && !memcmp(q2, dq, 12 * (size_t)nv) &&
              !memcmp(t2, dt, 12 * (size_t)nf),
          "%s: the decoded order is not a fixed point", name);
    /* Coding is deterministic: the same input gives the same bytes. */
    uint8_t *b3 = NULL;
    size_t len3 = 0;
    rc = wss_base_encode(dq, nv, dt, nf, &b3, &len3, err, sizeof err);
    CHECK(!rc && len3 == len2 && !memcmp(b2, b3, len2), "%s: coding is not deterministic", name);
    free(b3);
    printf("%-16s %6d vertices %6d faces: %6zu bytes, %.2f bytes/vertex (canonical order: %zu, %.2f)\n",
           name, m->nv, m->nf, len, (double)len / m->nv, len2, (double)len2 / m->nv);
    free(q), free(dq), free(dt), free(q2), free(t2), free(b2);
    free(bytes);
    return len;
}

/* Every cut and many single-byte changes of a payload: decoding fails or
 * returns a mesh whose indices are in range; it never crashes. */
static void check_damage(const char *name, const WssMesh *m)
{
    WssLattice lat;
    wss_lattice_fit(m, 16, &lat);
    int32_t *q = malloc(3 * (size_t)m->nv * sizeof *q);
    for (int32_t v = 0; v < m->nv; v++)
        wss_lattice_quantise(&lat, m->pos + 3 * (size_t)v, q + 3 * (size_t)v);
    uint8_t *bytes = NULL;
    size_t len = 0;
    char err[256];
    if (wss_base_encode(q, m->nv, m->tri, m->nf, &bytes, &len, err, sizeof err)) {
        CHECK(0, "%s: encode: %s", name, err);
        free(q);
        return;
    }
    int cut_ok = 0;
    for (size_t cut = 0; cut < len; cut++) {
        uint8_t *t = malloc(cut ? cut : 1);
        memcpy(t, bytes, cut);
        int32_t *dq = NULL, *dt = NULL, nv = 0, nf = 0;
        const int rc = wss_base_decode(cut ? t : NULL, cut, &dq, &nv, &dt, &nf, err, sizeof err);
        if (!rc) {
            cut_ok++;
            for (int64_t i = 0; i < 3 * (int64_t)nf; i++)
                if (dt[i] < 0 || dt[i] >= nv) {
                    CHECK(0, "%s: cut %zu: index out of range", name, cut);
                    break;
                }
        } else {
            CHECK(rc == WSS_ERR_CORRUPT, "%s: cut %zu: %s", name, cut, wss_strerror(rc));
            CHECK(!dq && !dt && !nv && !nf, "%s: cut %zu: outputs set on failure", name, cut);
        }
        free(dq), free(dt), free(t);
    }
    uint64_t s = 99;
    int flip_ok = 0;
    for (int trial = 0; trial < 400; trial++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        uint8_t *t = malloc(len);
        memcpy(t, bytes, len);
        t[(s >> 33) % len] ^= (uint8_t)(1u << ((s >> 20) & 7));
        int32_t *dq = NULL, *dt = NULL, nv = 0, nf = 0;
        const int rc = wss_base_decode(t, len, &dq, &nv, &dt, &nf, err, sizeof err);
        if (!rc) {
            flip_ok++;
            for (int64_t i = 0; i < 3 * (int64_t)nf; i++)
                if (dt[i] < 0 || dt[i] >= nv) {
                    CHECK(0, "%s: flip %d: index out of range", name, trial);
                    break;
                }
        }
        free(dq), free(dt), free(t);
    }
    printf("%s: %zu cuts (%d still decode), 400 bit flips (%d still decode), none crashed\n", name,
           len, cut_ok, flip_ok);
    free(q);
    free(bytes);
}

static void check_bad_input(void)
{
    WssMesh m = {0};
    wss_shape_make(WSS_SHAPE_SPHERE, 80, &m);
    int32_t *q = calloc(3 * (size_t)m.nv, sizeof *q);
    uint8_t *bytes = NULL;
    size_t len = 0;
    char err[256];
    q[4] = 3; /* not a whole lattice unit */
    CHECK(wss_base_encode(q, m.nv, m.tri, m.nf, &bytes, &len, err, sizeof err) == WSS_ERR_INVAL,
          "a fractional coordinate is accepted");
    q[4] = 0;
    m.tri[5] = m.nv;
    CHECK(wss_base_encode(q, m.nv, m.tri, m.nf, &bytes, &len, err, sizeof err) == WSS_ERR_INDEX,
          "an index out of range is accepted");
    CHECK(wss_base_encode(q, 0, m.tri, 0, &bytes, &len, err, sizeof err) == WSS_ERR_INVAL,
          "an empty mesh is accepted");
    CHECK(!bytes && !len, "outputs set on failure");
    int32_t *dq, *dt, nv, nf;
    const uint8_t junk[] = "not a draco mesh at all";
    CHECK(wss_base_decode(junk, sizeof junk, &dq, &nv, &dt, &nf, err, sizeof err) == WSS_ERR_CORRUPT,
          "junk is accepted");
    free(q);
    wss_mesh_free(&m);
}

/* Without Draco the base coder reports WSS_ERR_UNSUPPORTED: nothing to test. */
static int draco_missing(void)
{
    const int32_t q[9] = {0, 0, 0, 256, 0, 0, 0, 256, 0}, tri[3] = {0, 1, 2};
    uint8_t *b = NULL;
    size_t len = 0;
    const int rc = wss_base_encode(q, 3, tri, 1, &b, &len, NULL, 0);
    free(b);
    return rc == WSS_ERR_UNSUPPORTED;
}

int main(void)
{
    char err[256];
    if (draco_missing()) {
        printf("this build has no Draco: skipped\n");
        return 77;
    }
    static const int faces[] = {20, 200, 2000};
    for (int s = 0; s < WSS_SHAPE_COUNT; s++)
        for (int i = 0; i < 3; i++) {
            WssMesh m = {0};
            if (wss_shape_make((WssShape)s, faces[i], &m)) {
                CHECK(0, "shape %d", s);
                continue;
            }
            char name[64];
            snprintf(name, sizeof name, "%s:%d", wss_shape_name((WssShape)s), faces[i]);
            check_mesh(name, &m);
            if (i == 1)
                check_damage(name, &m);
            wss_mesh_free(&m);
        }
    check_bad_input();

    static const char *const real[] = {"bunny00.off", "elephant.off", "cow.off"};
    static const int32_t targets[] = {2000, 500}; /* each base decimates the one before */
    int found = 0;
    for (size_t r = 0; r < sizeof real / sizeof real[0]; r++) {
        char path[4096];
        if (wss_testdata_left_out(real[r]) || wss_testdata_mesh(real[r], path, sizeof path) != 0)
            continue;
        WssMesh in = {0};
        if (wss_mesh_read(path, &in, err, sizeof err) || wss_mesh_compact(&in)) {
            CHECK(0, "%s: %s", real[r], err);
            continue;
        }
        found++;
        for (int t = 0; t < 2; t++) {
            WssMesh base = {0};
            if (wss_decimate(&in, targets[t], &base, err, sizeof err)) {
                CHECK(0, "%s: decimate: %s", real[r], err);
                break;
            }
            char name[64];
            snprintf(name, sizeof name, "%.10s@%d", real[r], targets[t]);
            check_mesh(name, &base);
            wss_mesh_free(&in);
            in = base;
        }
        wss_mesh_free(&in);
    }
    if (!found)
        printf("real meshes absent: only procedural shapes were checked\n");
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("all base coding checks passed\n");
    return 0;
}
