/* The coding layout of a region decode (v1_packets.c, SPEC 10.3 and 10.4):
 * built for the decoded precincts only (wss_v1_layout_levels with plev), it
 * must list exactly the vertices of the full layout for those precincts, in
 * the same order, with the same parents and border flags, whatever the set
 * of precincts and their levels. Also the bound on the sparse details of a
 * restricted synthesis, and the block of positions and scratch it lives in. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "frame.h"
#include "sr_internal.h"
#include "v1_packets.h"
#include "wss_codec.h"

static int failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                                   \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

static uint32_t g_rnd = 12345;
static uint32_t rnd(void)
{
    g_rnd = g_rnd * 1103515245u + 12345u;
    return g_rnd >> 8;
}

/* Compares the restricted layout with the full one on every listed vertex. */
static void compare(const WssSemiRegular *sr, int levels, int32_t rsize, int parts,
                    const uint8_t *plev, const Layout *full, const char *what)
{
    Layout lo = {0};
    int rc = wss_v1_layout_regions(sr, rsize, parts, &lo);
    rc = rc ? rc : wss_v1_layout_levels(sr, levels, levels, plev, &lo);
    CHECK(rc == 0, "%s: restricted layout failed (%d)", what, rc);
    if (rc) {
        wss_v1_layout_free(&lo);
        return;
    }
    CHECK(lo.owner == NULL, "%s: a restricted layout has no owners", what);
    int64_t listed = 0;
    for (int j = 1; j <= levels; j++)
        for (int32_t q = 0; q < lo.nprec; q++) {
            const int32_t n = lo.reg_off[j][q + 1] - lo.reg_off[j][q];
            if (plev[q] < j) {
                CHECK(n == 0, "%s: level %d precinct %d not asked but listed", what, j, q);
                continue;
            }
            const int32_t nf = full->reg_off[j][q + 1] - full->reg_off[j][q];
            CHECK(n == nf, "%s: level %d precinct %d lists %d vertices, the full layout %d", what,
                  j, q, n, nf);
            if (n != nf)
                continue;
            const int32_t *a = lo.reg_ids[j] + lo.reg_off[j][q];
            const int32_t *b = full->reg_ids[j] + full->reg_off[j][q];
            for (int32_t i = 0; i < n; i++) {
                CHECK(a[i] == b[i], "%s: level %d precinct %d item %d: vertex %d, full %d", what, j,
                      q, i, a[i], b[i]);
                if (a[i] != b[i])
                    break;
                CHECK(lo.parent[j][a[i]] == full->parent[j][a[i]],
                      "%s: level %d vertex %d: parent %d, full %d", what, j, a[i],
                      lo.parent[j][a[i]], full->parent[j][a[i]]);
                if (parts == 2)
                    CHECK(lo.border[j][a[i]] == full->border[j][a[i]],
                          "%s: level %d vertex %d: border flag differs", what, j, a[i]);
            }
            listed += n;
        }
    printf("%s: %lld vertices listed, as in the full layout\n", what, (long long)listed);
    wss_v1_layout_free(&lo);
}

/* The procedural base of `faces` faces in m and its semi-regular mesh of
 * `levels` levels in *sr; 0, or nonzero with the failure counted and
 * nothing left to free. */
static int make_base(WssShape shape, int faces, int levels, WssMesh *m, WssSemiRegular **sr)
{
    char err[256];
    if (wss_shape_make(shape, faces, m) ||
        wss_sr_create(m->tri, m->nf, m->nv, levels, sr, err, sizeof err)) {
        CHECK(0, "base of %d faces", faces);
        wss_mesh_free(m);
        return 1;
    }
    return 0;
}

static void test_base(WssShape shape, int faces, int levels, int32_t rsize)
{
    WssMesh m = {0};
    WssSemiRegular *sr = NULL;
    if (make_base(shape, faces, levels, &m, &sr))
        return;
    for (int parts = 1; parts <= 2; parts++) {
        Layout full = {0};
        CHECK(wss_v1_layout_build(sr, levels, levels, rsize, parts, &full) == 0, "full layout");
        const int32_t np = full.nprec;
        uint8_t *plev = malloc((size_t)np);
        for (int set = 0; set < 6; set++) {
            /* Every precinct at every level, none, one region, a region's
             * border alone, and random levels per precinct. */
            for (int32_t q = 0; q < np; q++) {
                const int32_t r = q / parts;
                plev[q] = set == 0   ? (uint8_t)levels
                          : set == 1 ? 0
                          : set == 2 ? (uint8_t)(r == full.nregions / 2 ? levels : 0)
                          : set == 3 ? (uint8_t)(q % parts == parts - 1 && r % 3 == 0 ? levels : 0)
                                     : (uint8_t)(rnd() % (unsigned)(levels + 1));
            }
            char what[128];
            snprintf(what, sizeof what, "%d faces, %d levels, %d regions, parts %d, set %d", m.nf,
                     levels, full.nregions, parts, set);
            compare(sr, levels, rsize, parts, plev, &full, what);
        }
        free(plev);
        wss_v1_layout_free(&full);
    }
    wss_sr_free(sr);
    wss_mesh_free(&m);
}

/* The scratch of a restricted synthesis (wss_restricted_details_bound): at
 * every level, the vertices the sparse details hold at once on the faces
 * given details there (every coefficient nonzero, the most there can be)
 * fit in it, whatever face levels a region decode sets. */
static void test_details_bound(WssShape shape, int faces, int levels)
{
    WssMesh m = {0};
    WssSemiRegular *sr = NULL;
    if (make_base(shape, faces, levels, &m, &sr))
        return;
    WssCoded c;
    memset(&c, 0, sizeof c);
    c.nbf = sr->nbf;
    uint8_t *fl = malloc((size_t)c.nbf), *fd = malloc((size_t)c.nbf), *mask = malloc((size_t)c.nbf);
    int32_t *ones = malloc(3 * (size_t)sr->nv[levels] * sizeof(int32_t));
    for (int64_t i = 0; i < 3 * (int64_t)sr->nv[levels]; i++)
        ones[i] = 1;
    for (int set = 0; set < 4; set++) {
        for (int32_t t = 0; t < c.nbf; t++) {
            fl[t] = (uint8_t)(set == 0 ? (uint32_t)levels : rnd() % (unsigned)(levels + 1));
            fd[t] = (uint8_t)(set == 3 ? 0u : rnd() % (unsigned)(fl[t] + 1));
        }
        c.face_levels = fl;
        c.face_detail_levels = set == 1 ? NULL : fd;
        const int64_t bound = wss_restricted_details_bound(sr, &c, levels);
        int64_t most = 0;
        for (int j = 1; j <= levels; j++) {
            const uint8_t *d = c.face_detail_levels ? c.face_detail_levels : fl;
            for (int32_t t = 0; t < c.nbf; t++)
                mask[t] = d[t] >= j;
            const int64_t n = wss_sparse_details_peak(sr, j, ones, mask);
            most = n > most ? n : most;
        }
        CHECK(most <= bound, "%d faces, set %d: %lld details, bound %lld", m.nf, set,
              (long long)most, (long long)bound);
        printf("%d faces, %d levels, set %d: at most %lld sparse details, bound %lld\n", m.nf,
               levels, set, (long long)most, (long long)bound);
    }
    /* The block of positions, scratch and tail: the positions and the tail
     * zeroed, every byte writable; the tail shared with a second owner. */
    const size_t scratch = 4 * (size_t)wss_restricted_details_bound(sr, &c, levels) * sizeof(int32_t);
    const size_t tail = 3 * (size_t)sr->nv[levels] * sizeof(int32_t) + 5;
    CHECK(wss_sr_alloc_positions_block(sr, scratch, tail) == 0, "positions block");
    const struct WssSrTopology *tp = sr->topo;
    int zero = 1;
    const uint8_t *pb = (const uint8_t *)tp->pos_arena;
    for (size_t i = 0; i < (size_t)(tp->scratch - pb); i++)
        zero &= pb[i] == 0;
    for (size_t i = 0; i < tail; i++)
        zero &= tp->tail[i] == 0;
    CHECK(zero, "the positions block is not zeroed");
    CHECK(tp->scratch_bytes == scratch && ((uintptr_t)tp->scratch & 63) == 0 &&
              ((uintptr_t)tp->tail & 63) == 0 && tp->tail >= tp->scratch + scratch,
          "scratch of %zu bytes, asked %zu", tp->scratch_bytes, scratch);
    memset(tp->scratch, 0xA5, tp->scratch_bytes);
    WssPageBlock *b = tp->block;
    uint8_t *tl = tp->tail;
    CHECK(wss_page_block_holds(b, tl + tail - 1) && !wss_page_block_holds(b, (const void *)((uintptr_t)tl + tail + 4096)) &&
              !wss_page_block_holds(b, NULL),
          "the block's extent");
    wss_page_block_retain(b);
    wss_sr_free(sr);
    sr = NULL;
    memset(tl, 0x5A, tail); /* still mapped: the second reference holds it */
    wss_page_block_release(b);
    /* A mesh made without its lattice map gets it in the block, the same. */
    char err[256];
    WssSemiRegular *whole = NULL, *part = NULL;
    CHECK(wss_sr_create(m.tri, m.nf, m.nv, levels, &whole, err, sizeof err) == 0 &&
              wss_sr_create_topology(m.tri, m.nf, m.nv, levels, &part, err, sizeof err) == 0 &&
              !part->topo->grid && wss_sr_alloc_positions_block(part, 64, 64) == 0,
          "mesh without its map");
    if (whole && part && part->topo->grid) {
        const size_t gb = (size_t)(whole->nbf * whole->topo->grid_size) * sizeof(int32_t);
        CHECK(wss_page_block_holds(part->topo->block, part->topo->grid) &&
                  part->topo->grid_size == whole->topo->grid_size &&
                  part->topo->finest == whole->topo->finest &&
                  !memcmp(part->topo->grid, whole->topo->grid, gb) &&
                  (uint8_t *)part->topo->pos_arena >= (uint8_t *)part->topo->grid + gb,
              "the map built in the block differs from wss_sr_create's");
    }
    wss_sr_free(whole);
    wss_sr_free(part);
    free(fl), free(fd), free(mask), free(ones);
    wss_sr_free(sr);
    wss_mesh_free(&m);
}

int main(void)
{
    test_details_bound(WSS_SHAPE_SPHERE, 320, 4);
    test_details_bound(WSS_SHAPE_DISK, 128, 3);
    /* A closed base and one with a boundary, two to four levels (border
     * precincts at levels 2 with two levels, 3 with three and four). */
    test_base(WSS_SHAPE_SPHERE, 320, 4, 14);
    test_base(WSS_SHAPE_SPHERE, 200, 3, 9);
    test_base(WSS_SHAPE_SPHERE, 80, 2, 7);
    test_base(WSS_SHAPE_DISK, 128, 4, 11);
    test_base(WSS_SHAPE_TORUS, 256, 4, 13);
    printf("%s\n", failures ? "FAILED" : "all layout checks passed");
    return failures ? 1 : 0;
}
