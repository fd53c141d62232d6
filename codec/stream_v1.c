/* The embedded version-1 stream (conformance/SPEC.md, section 10): the base
 * mesh as in version 0, then the quantised details coded by bit planes
 * (significance, sign and refinement decisions, as in Said and Pearlman's
 * SPIHT and Shapiro's embedded zerotree coder) under adaptive binary contexts
 * that look at the coefficient's parent in its edge tree (Khodakovsky,
 * Schroeder and Sweldens, "Progressive geometry compression", SIGGRAPH 2000).
 * Packets are cut by (level, quality layer, region of base triangles), as
 * JPEG 2000's are by (resolution, layer, precinct), and every packet's length
 * and checksum sits in a table in front of the packets it lists. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "entropy.h"
#include "sr_internal.h"
#include "stream_internal.h"
#include "v1_packets.h"

#define HEADER_BYTES 68
#define CHUNK_HEADER 8
#define MAX_BASE_COUNT (INT32_C(1) << 26)
#define MAX_QUANT_STEP (INT32_C(1) << 24)
#define MAX_TOP_PLANE 29
#define MAX_LEVEL_SHIFT 3
#define MAX_TANGENT_SHIFT 8

/* A growing output buffer. */
typedef struct Buf {
    uint8_t *p;
    size_t len, cap;
    int error;
} Buf;

static void buf_put(Buf *b, const void *src, size_t n)
{
    if (b->error)
        return;
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n)
            cap *= 2;
        uint8_t *np = realloc(b->p, cap);
        if (!np) {
            b->error = 1;
            return;
        }
        b->p = np, b->cap = cap;
    }
    if (n)
        memcpy(b->p + b->len, src, n);
    b->len += n;
}

/* Unsigned LEB128 varint (7 bits a byte, least significant group first). */
static void buf_varint(Buf *b, uint64_t v)
{
    uint8_t t[10];
    int n = 0;
    do {
        t[n] = (uint8_t)(v & 0x7F);
        v >>= 7;
        if (v)
            t[n] |= 0x80;
        n++;
    } while (v);
    buf_put(b, t, (size_t)n);
}

/* ------------------------------------------------------ regions */

/* The partition of the base faces into regions (SPEC 10.3): greedy growth
 * over edge adjacency, breadth first, from the lowest-numbered face not yet
 * taken, until a region has `size` faces or cannot grow. Deterministic, so a
 * decoder rebuilds it from the base mesh and the size. Returns the count. */
int32_t wss_v1_regions(const WssSemiRegular *sr, int32_t size, int32_t *face_region)
{
    const int32_t nf = sr->nbf;
    int32_t *queue = malloc((size_t)nf * sizeof *queue);
    if (!queue)
        return -1;
    for (int32_t f = 0; f < nf; f++)
        face_region[f] = -1;
    int32_t r = 0;
    for (int32_t seed = 0; seed < nf; seed++) {
        if (face_region[seed] >= 0)
            continue;
        int32_t head = 0, tail = 0, count = 0;
        queue[tail++] = seed;
        face_region[seed] = r;
        count++;
        while (head < tail && count < size) {
            const int32_t f = queue[head++];
            for (int k = 0; k < 3 && count < size; k++) {
                const int32_t e = sr->face_edge[3 * f + k];
                const int32_t g = sr->edge_face[2 * e] == f ? sr->edge_face[2 * e + 1]
                                                            : sr->edge_face[2 * e];
                if (g >= 0 && face_region[g] < 0) {
                    face_region[g] = r;
                    queue[tail++] = g;
                    count++;
                }
            }
        }
        r++;
    }
    free(queue);
    return r;
}

/* ------------------------------------------------------------ writer */

void wss_write_default_options(WssWriteOptions *o)
{
    o->version = 1;
    o->order = WSS_ORDER_QUALITY;
    /* 8 regions asked (16 before): every (precinct, level) learns its
     * contexts afresh and has its entries in each section table, so fewer,
     * larger regions cost fewer bytes at every rate (about 9% at 70 dB on
     * the dense meshes, RESULTS.md "The layer schedule and the regions"),
     * and a region decode's margin is the neighbours' border precincts. */
    o->regions = 8;
    o->level_shift = 1;
    o->tangent_shift = 4;
    o->base_layer_offset = 0;
    o->border = 1;
    o->whole = 1;
}

/* Bytes a level's coefficients take in a region decode's block, 64-byte aligned. */
static size_t coeff_block_bytes(int32_t nv)
{
    return (3 * (size_t)nv * sizeof(int32_t) + 63) & ~(size_t)63;
}

static int top_plane(const WssCoded *c, const int32_t *nv)
{
    uint32_t big = 0;
    for (int j = 1; j <= c->levels; j++)
        for (int64_t i = 0; i < 3 * (int64_t)nv[j]; i++) {
            const uint32_t m = mag32(c->coeff[j][i]);
            big = m > big ? m : big;
        }
    int t = 0;
    while (t < 31 && (big >> (t + 1)))
        t++;
    return t;
}

static void put_header(uint8_t *h, const WssCoded *c, int order, const Layout *lo, int32_t rsize)
{
    wss_header_put_common(h, c, 1);
    h[5] = (uint8_t)((c->base_shift ? WSS_FLAG_BASE_REFINE : 0) |
                     (lo->parts == 2 ? WSS_FLAG_BORDER : 0) | (lo->whole ? WSS_FLAG_WHOLE : 0));
    h[52] = (uint8_t)order;
    h[53] = (uint8_t)lo->top;
    h[54] = (uint8_t)lo->lshift;
    h[55] = (uint8_t)lo->tshift;
    put32(h + 56, (uint32_t)rsize);
    put32(h + 60, (uint32_t)lo->nregions);
    put32(h + 64, wss_crc32(0, h, 64));
}

int wss_stream_write_v1(const WssCoded *c, const WssWriteOptions *o, const uint8_t *base,
                        size_t base_len, uint8_t **bytes, size_t *len, char *err, size_t errlen)
{
    if (o->order != WSS_ORDER_QUALITY && o->order != WSS_ORDER_LEVEL)
        return fail(err, errlen, WSS_ERR_INVAL, "unknown packet order %d", o->order);
    if (o->regions < 1 || o->level_shift < 0 || o->level_shift > MAX_LEVEL_SHIFT ||
        o->tangent_shift < 0 || o->tangent_shift > MAX_TANGENT_SHIFT)
        return fail(err, errlen, WSS_ERR_INVAL, "region count or plane shifts out of range");
    WssSemiRegular *sr = NULL;
    int rc = wss_sr_create(c->base_tri, c->nbf, c->nbv, c->levels, &sr, err, errlen);
    if (rc)
        return rc;
    Layout lo = {0};
    lo.whole = o->whole ? wss_v1_whole_levels(c->levels) : 0;
    const int32_t rsize = (c->nbf + o->regions - 1) / o->regions;
    Models *models = NULL;
    Buf out = {0};
    WssEcEnc e;
    wss_ec_enc_init(&e);
    if ((rc = wss_v1_layout_build(sr, c->levels, c->levels, rsize, o->border ? 2 : 1, &lo)) != 0)
        goto done;
    lo.top = top_plane(c, lo.nv);
    if (lo.top > MAX_TOP_PLANE || ((INT64_C(2) << lo.top) - 1) * c->quant_step > INT32_MAX) {
        rc = fail(err, errlen, WSS_ERR_LIMIT, "a coefficient times the step exceeds 2^31");
        goto done;
    }
    lo.lshift = o->level_shift;
    lo.tshift = o->tangent_shift;
    lo.nlayers = wss_v1_nlayers(c->levels, lo.top, lo.lshift, lo.tshift);
    if (lo.nlayers > WSS_MAX_LAYERS) {
        rc = fail(err, errlen, WSS_ERR_LIMIT, "%d layers, more than %d", lo.nlayers,
                  WSS_MAX_LAYERS);
        goto done;
    }
    const size_t nm = (size_t)lo.nprec * (size_t)(c->levels + 1);
    if (!(models = malloc(nm * sizeof *models))) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (size_t i = 0; i < nm; i++)
        wss_v1_models_init(&models[i]);

    /* A progressive base (stream_base.c, SPEC 10.9): its planes in the
     * layers of a quality-major stream. */
    WssBaseRefine br = {0};
    if (c->base_shift) {
        if (o->order != WSS_ORDER_QUALITY || lo.nlayers < c->base_shift) {
            rc = fail(err, errlen, WSS_ERR_INVAL,
                      "a progressive base needs quality-major order and %d layers", c->base_shift);
            goto done;
        }
        br.shift = c->base_shift;
        br.first_layer = wss_base_refine_first_layer(lo.top, lo.lshift, br.shift, lo.nlayers,
                                                     o->base_layer_offset);
        br.nbv = c->nbv;
        br.packet_bytes = wss_base_refine_packet_bytes(c->nbv);
    }
    uint8_t h[HEADER_BYTES];
    put_header(h, c, o->order, &lo, rsize);
    buf_put(&out, h, sizeof h);
    uint8_t ch[CHUNK_HEADER];
    put32(ch, (uint32_t)base_len);
    put32(ch + 4, wss_crc32(wss_crc32(0, ch, 4), base, base_len));
    buf_put(&out, ch, sizeof ch);
    buf_put(&out, base, base_len);
    uint8_t *bpk = NULL;
    if (br.shift) {
        uint8_t bh[WSS_BASE_HEAD_BYTES];
        wss_base_refine_head(br.shift, br.first_layer, bh);
        buf_put(&out, bh, sizeof bh);
        if (!(bpk = malloc(br.packet_bytes))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
    }

    const int32_t ns = wss_v1_section_count(&lo, o->order);
    const int32_t np = wss_v1_packets_per_section(&lo, o->order);
    uint8_t **pk = calloc((size_t)np, sizeof *pk);
    size_t *pl = calloc((size_t)np, sizeof *pl);
    if (!pk || !pl) {
        free(pk), free(pl), free(bpk);
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (int32_t s = 0; s < ns && !rc; s++) {
        const int bplane = wss_base_refine_layer_plane(&br, (int)s);
        if (bplane >= 0) {
            wss_base_refine_packet(c->base_q, c->nbv, br.shift, bplane, bpk);
            buf_put(&out, bpk, br.packet_bytes);
        }
        for (int32_t i = 0; i < np && !rc; i++) {
            int j, l, r;
            wss_v1_packet_at(&lo, o->order, s, i, &j, &l, &r);
            PacketJob pj = {&lo, j, l, r, j > 1 ? c->coeff[j - 1] : NULL, c->coeff[j],
                            &models[(size_t)r * (size_t)(c->levels + 1) + (size_t)j]};
            wss_v1_encode_packet(&pj, &e);
            rc = wss_ec_enc_finish_short(&e, &pk[i], &pl[i]);
        }
        /* The section table: runs of empty packets and the lengths of the
         * others, then a 16-bit check of each non-empty packet. */
        Buf t = {0};
        int32_t i = 0;
        while (i < np && !rc) {
            int32_t z = 0;
            while (i + z < np && pl[i + z] == 0)
                z++;
            buf_varint(&t, (uint64_t)z);
            i += z;
            if (i < np) {
                buf_varint(&t, pl[i] - 1);
                i++;
            }
        }
        for (i = 0; i < np; i++)
            if (pl[i]) {
                const uint32_t k = wss_crc32(0, pk[i], pl[i]);
                const uint8_t k2[2] = {(uint8_t)k, (uint8_t)(k >> 8)};
                buf_put(&t, k2, 2);
            }
        Buf tl = {0};
        buf_varint(&tl, t.len);
        uint8_t crc[4];
        put32(crc, wss_crc32(wss_crc32(0, tl.p, tl.len), t.p, t.len));
        buf_put(&out, tl.p, tl.len);
        buf_put(&out, t.p, t.len);
        buf_put(&out, crc, 4);
        if (t.error || tl.error)
            rc = WSS_ERR_NOMEM;
        free(t.p);
        free(tl.p);
        for (i = 0; i < np; i++) {
            buf_put(&out, pk[i], pl[i]);
            free(pk[i]);
            pk[i] = NULL;
        }
    }
    for (int32_t i = 0; i < np; i++)
        free(pk[i]);
    free(pk);
    free(pl);
    free(bpk);
    if (!rc && out.error)
        rc = WSS_ERR_NOMEM;
done:
    wss_ec_enc_free(&e);
    free(models);
    wss_v1_layout_free(&lo);
    wss_sr_free(sr);
    if (rc) {
        free(out.p);
        if (rc == WSS_ERR_NOMEM)
            fail(err, errlen, rc, "out of memory writing the stream");
        return rc;
    }
    *bytes = out.p;
    *len = out.len;
    return 0;
}

/* ------------------------------------------------------------ reader */

int wss_v1_parse_header(const uint8_t *b, size_t len, WssStreamInfo *in, char *err, size_t errlen)
{
    if (len < HEADER_BYTES)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "the stream ends inside its version-1 header (%zu of %d bytes)", len,
                    HEADER_BYTES);
    if (get32(b + 64) != wss_crc32(0, b, 64))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the version-1 header checksum does not match");
    in->version = 1;
    in->header_bytes = HEADER_BYTES;
    uint32_t nbv, nbf;
    wss_header_get_common(b, in, &nbv, &nbf);
    in->order = b[52];
    in->top_plane = b[53];
    in->level_shift = b[54];
    in->tangent_shift = b[55];
    const uint32_t rsize = get32(b + 56), nreg = get32(b + 60);
    const WssLattice *l = &in->lattice;
    if (in->flags & ~(WSS_FLAG_BASE_REFINE | WSS_FLAG_BORDER | WSS_FLAG_WHOLE))
        return fail(err, errlen, WSS_ERR_CORRUPT, "unknown header flags 0x%02x", in->flags);
    if ((in->flags & WSS_FLAG_BASE_REFINE) && (in->order != WSS_ORDER_QUALITY || in->levels < 1))
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "a progressive base needs quality-major order and a level");
    if (l->bits < 8 || l->bits > 22)
        return fail(err, errlen, WSS_ERR_CORRUPT, "lattice bits %d are outside 8..22", l->bits);
    if (in->levels > WSS_MAX_LEVELS)
        return fail(err, errlen, WSS_ERR_CORRUPT, "%d levels, more than %d", in->levels,
                    WSS_MAX_LEVELS);
    if (!isfinite(l->origin[0]) || !isfinite(l->origin[1]) || !isfinite(l->origin[2]) ||
        !isfinite(l->step) || !(l->step > 0.0))
        return fail(err, errlen, WSS_ERR_CORRUPT, "the lattice origin or step is not finite");
    if (in->quant_step < 1 || in->quant_step > MAX_QUANT_STEP)
        return fail(err, errlen, WSS_ERR_CORRUPT, "quantisation step %d is outside 1..%d",
                    in->quant_step, MAX_QUANT_STEP);
    if (nbv < 3 || nbf < 1 || nbv > (uint32_t)MAX_BASE_COUNT || nbf > (uint32_t)MAX_BASE_COUNT)
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "impossible base mesh counts (%u vertices, %u faces)", nbv, nbf);
    if (in->order > WSS_ORDER_LEVEL)
        return fail(err, errlen, WSS_ERR_CORRUPT, "unknown packet order %d", in->order);
    if (in->top_plane > MAX_TOP_PLANE ||
        ((INT64_C(2) << in->top_plane) - 1) * in->quant_step > INT32_MAX)
        return fail(err, errlen, WSS_ERR_CORRUPT, "top plane %d is too high for step %d",
                    in->top_plane, in->quant_step);
    if (in->level_shift > MAX_LEVEL_SHIFT || in->tangent_shift > MAX_TANGENT_SHIFT)
        return fail(err, errlen, WSS_ERR_CORRUPT, "plane shifts %d and %d are out of range",
                    in->level_shift, in->tangent_shift);
    if (rsize < 1 || rsize > nbf || nreg < 1 || nreg > nbf)
        return fail(err, errlen, WSS_ERR_CORRUPT, "impossible region size %u or count %u", rsize,
                    nreg);
    in->nbv = (int32_t)nbv;
    in->nbf = (int32_t)nbf;
    in->region_size = (int32_t)rsize;
    in->nregions = (int32_t)nreg;
    in->nlayers = wss_v1_nlayers(in->levels, in->top_plane, in->level_shift, in->tangent_shift);
    return 0;
}

void wss_read_default_options(WssReadOptions *o)
{
    memset(o, 0, sizeof *o);
    o->max_level = -1;
    o->max_layer = -1;
    o->region_mask = NULL;
    o->region_count = 0;
    o->margin = 1;
    o->midpoint = 1;
    o->reference = 0;
    o->stop_level = 1;
    o->whole_synthesis = 0;
}

/* Vertex rings of the base faces around a set (SPEC 10.7): dist[f] holds 0
 * for the faces of the set and 255 for the others; on return, i + 1 for the
 * faces with a corner on a face at i, up to `rings`; 255 beyond. */
static int face_rings(const WssSemiRegular *sr, uint8_t *dist, int rings)
{
    const struct WssSrTopology *tp = sr->topo;
    const size_t nbv = sr->nbv > 0 ? (size_t)sr->nbv : 1;
    uint8_t *vmark = malloc(nbv);
    if (!vmark)
        return WSS_ERR_NOMEM;
    for (int k = 0; k < rings; k++) {
        /* A face joins ring k + 1 when one of its corners is a corner of a face of ring k. */
        memset(vmark, 0, nbv);
        for (int32_t f = 0; f < sr->nbf; f++)
            if (dist[f] == k)
                for (int c = 0; c < 3; c++)
                    vmark[sr->base_tri[3 * f + c]] = 1;
        for (int32_t v = 0; v < sr->nbv; v++)
            if (vmark[v])
                for (int32_t i = tp->fan_off[v]; i < tp->fan_off[v + 1]; i++)
                    if (dist[tp->fan_face[i]] > k + 1)
                        dist[tp->fan_face[i]] = (uint8_t)(k + 1);
    }
    free(vmark);
    return 0;
}

/* The margin level j needs in a decode to level L (SPEC 10.7): level 1 the
 * full WSS_REGION_MARGIN rings; a finer level only the owners of the vertices
 * within D_j <= 3 level-j edges of the asked faces, which lie on the first
 * ring of faces (2^j > 3 level-j edges cross at most one base face), so 2
 * rings; the finest level (D_L = 0) the owners of the asked faces' own
 * vertices, 1 ring. */
static int margin_rings(int j, int levels)
{
    return j <= 1 ? WSS_REGION_MARGIN : j >= levels ? 1 : 2;
}

/* The rings of base faces around the asked ones that the restricted
 * synthesis predicts (details 0) or gives details to (details 1) at level j
 * of a decode to level L (SPEC 10.7): the asked faces need the level-j
 * results within D_j level-j edges (D_L = 0, then at most 3) and the
 * predictions within D_j + 1 (their frames), which lie on the faces of ring
 * ceil(d / 2^j) or lower: at level L the details of ring 0 and the
 * predictions of ring 1, at 1 < j < L ring 1, at level 1 (L > 1) ring 2. */
static int synthesis_rings(int j, int levels, int details)
{
    return j >= levels ? !details : j <= 1 ? 2 : 1;
}

/* The finest level decoded of each precinct (rlev) for the asked regions
 * (want: flags in, and out: set for every region with a precinct decoded at
 * level 1). A region within a level's margin gives that level its packets;
 * with border precincts only its border ones, since the vertices of a region
 * within D_j <= 3 level-j edges of another region's faces are its border
 * vertices (SPEC 10.3, 10.7); an asked region gives all of its own. */
static int add_margin(const WssSemiRegular *sr, const Layout *lo, int levels, int border_level,
                      uint8_t *want, uint8_t *rlev, uint8_t *dist)
{
    const int32_t nregions = lo->nregions;
    for (int32_t f = 0; f < sr->nbf; f++)
        dist[f] = want[lo->face_region[f]] ? 0 : 255;
    const int rc = face_rings(sr, dist, WSS_REGION_MARGIN);
    if (rc)
        return rc;
    uint8_t *near = malloc((size_t)nregions);
    if (!near)
        return WSS_ERR_NOMEM;
    memset(near, 255, (size_t)nregions);
    for (int32_t f = 0; f < sr->nbf; f++)
        if (dist[f] < near[lo->face_region[f]])
            near[lo->face_region[f]] = dist[f];
    for (int32_t r = 0; r < nregions; r++) {
        int top = 0;
        for (int j = 1; j <= levels; j++)
            if (near[r] <= margin_rings(j, levels))
                top = j;
        /* The levels below border_level have no border precincts: there a
         * margin region gives its inner ones, which hold all its vertices. */
        const int inner = top < border_level - 1 ? top : border_level - 1;
        if (lo->parts == 2)
            rlev[2 * r] = (uint8_t)(want[r] ? levels : inner), rlev[2 * r + 1] = (uint8_t)top;
        else
            rlev[r] = (uint8_t)top;
        want[r] = near[r] <= WSS_REGION_MARGIN;
    }
    free(near);
    return 0;
}

/* Region r asked in opt->region_mask. */
static int want_asked(const WssReadOptions *opt, int32_t r)
{
    return r < opt->region_count && opt->region_mask[r] != 0;
}

/* What a prefix holds, from its section tables alone, before any packet is
 * decoded: whether it is truncated, the finest level with a complete
 * nonempty packet (a level whose packets are all empty has no significant
 * coefficient: SPEC 10.5, the bytes past a packet's end read as 0) and, per
 * region and level, the position in the stream of the last such packet.
 * An empty packet sets no coefficient and only adapts its contexts, so one
 * after the last nonempty packet of its region and level has no effect on
 * the output and need not be decoded. Returns 0 with *ok = 0 when a table
 * is damaged (the decoding loop then reports it as before). */
typedef struct Prefix {
    int ok, truncated, finest;
    int64_t *last; /* nregions * (levels + 1): packet index s * np + i, or -1 */
} Prefix;

/* The sections a decode of levels up to want_level and layers up to
 * max_layer (-1: all) reads: level-major sections of finer levels and
 * quality-major ones of later layers are not needed. */
static int32_t sections_wanted(int order, int want_level, int max_layer)
{
    if (order == WSS_ORDER_LEVEL)
        return want_level;
    return max_layer >= 0 ? max_layer + 1 : INT32_MAX;
}

typedef struct ScanCtx {
    Prefix *px;
    int32_t np;
    int want_level, max_layer;
    const uint8_t *bytes;
    size_t len;
    WssBaseRefine br; /* a copy: the scan only steps over the base's planes */
} ScanCtx;

/* Steps over the progressive base's plane in front of section s (SPEC 10.9). */
static int scan_base_planes(void *ctx, int32_t s, size_t *off)
{
    ScanCtx *sc = ctx;
    char err[8];
    return wss_base_refine_layer(sc->bytes, sc->len, off, &sc->br, (int)s, NULL, err, sizeof err);
}

static int scan_packet(void *ctx, const PacketRef *pk)
{
    const ScanCtx *sc = ctx;
    if (pk->n && pk->j <= sc->want_level && (sc->max_layer < 0 || pk->l <= sc->max_layer)) {
        Prefix *px = sc->px;
        px->last[(size_t)pk->r * (size_t)(sc->want_level + 1) + (size_t)pk->j] =
            (int64_t)pk->s * sc->np + pk->i;
        px->finest = pk->j > px->finest ? pk->j : px->finest;
    }
    return 0;
}

static int prefix_scan(const uint8_t *bytes, size_t len, size_t off, const WssStreamInfo *in,
                       const WssBaseRefine *base_refine, int want_level, int max_layer, Prefix *px)
{
    Layout full = {0};
    full.levels = in->levels, full.nregions = in->nregions, full.nlayers = in->nlayers;
    full.parts = in->flags & WSS_FLAG_BORDER ? 2 : 1;
    full.nprec = in->nregions * full.parts;
    const size_t nl = (size_t)full.nprec * (size_t)(want_level + 1);
    px->ok = 0, px->truncated = 0, px->finest = 0;
    if (!(px->last = malloc((nl ? nl : 1) * sizeof *px->last)))
        return WSS_ERR_NOMEM;
    for (size_t i = 0; i < nl; i++)
        px->last[i] = -1;
    ScanCtx sc = {px, wss_v1_packets_per_section(&full, in->order), want_level, max_layer,
                  bytes, len, *base_refine};
    Walk w;
    char err[8];
    const int rc = wss_v1_walk_packets(bytes, len, off, &full, in->order,
                                sections_wanted(in->order, want_level, max_layer),
                                scan_base_planes, scan_packet, &sc, &w, err, sizeof err);
    if (rc == WSS_ERR_NOMEM)
        return rc;
    px->ok = rc == 0;
    px->truncated = w.truncated;
    return 0;
}

/* What the reader's walk (read_packet) works on. */
typedef struct ReadCtx {
    const uint8_t *bytes;
    const WssReadOptions *opt;
    WssCoded *c;
    WssReadStatus *st;
    const Layout *lo;
    const Prefix *px;
    Models *models;
    const uint8_t *rlev;
    int32_t *last_layer, *empty_cls;
    uint32_t *empty_sig;
    uint32_t *gor;       /* the fast decoder's group magnitudes (PacketJob.gor); NULL: none */
    const int64_t *goff; /* (j, q) -> offset of precinct q's level-j groups in gor */
    int32_t np;
    int want_level, build_level, fast;
    int max_decoded, max_significant;
    char *err;
    size_t errlen;
    size_t len;
    WssBaseRefine *br;
} ReadCtx;

/* The progressive base's plane in front of section s, added to the base
 * (SPEC 10.9). */
static int read_base_planes(void *ctx, int32_t s, size_t *off)
{
    ReadCtx *rx = ctx;
    const int b = wss_base_refine_layer(rx->bytes, rx->len, off, rx->br, (int)s, rx->c->base_q,
                                        rx->err, rx->errlen);
    if (b > 0)
        rx->st->bytes_used = *off;
    return b;
}

/* One packet of the stream: checked and decoded if wanted (SPEC 10.6 step
 * 3), skipped by its length otherwise. */
static int read_packet(void *ctx, const PacketRef *pk)
{
    ReadCtx *rx = ctx;
    const WssReadOptions *opt = rx->opt;
    const int j = pk->j, l = pk->l, r = pk->r;
    const size_t n = pk->n;
    const uint8_t *data = rx->bytes + pk->off;
    /* a level coded whole is read by every decode that reaches it */
    const int lim = j < rx->lo->whole ? rx->want_level : rx->rlev[r];
    if (!(j <= lim && (opt->max_layer < 0 || l <= opt->max_layer))) {
        rx->st->packets_skipped++;
        rx->st->bytes_used = pk->off + n;
        return 0;
    }
    if (n && (uint16_t)wss_crc32(0, data, n) != pk->check)
        return fail(rx->err, rx->errlen, WSS_ERR_CORRUPT,
                    "packet (level %d, layer %d, region %d) at byte %zu: the checksum "
                    "does not match", j, l, r, pk->off);
    const size_t mi = (size_t)r * (size_t)(rx->want_level + 1) + (size_t)j;
    /* Levels above build_level have empty packets only; an empty packet
     * after the last nonempty one of its region and level has no effect on
     * the output (prefix_scan). */
    const int skip = rx->fast && !n &&
                     (j > rx->build_level || (int64_t)pk->s * rx->np + pk->i > rx->px->last[mi]);
    PacketJob pj = {rx->lo, j, l, r, j > 1 ? rx->c->coeff[j - 1] : NULL, rx->c->coeff[j],
                    &rx->models[mi]};
    int sig = 0;
    if (skip) {
        /* nothing to do */
    } else if (opt->reference) {
        WssEcDecRef d;
        wss_ec_dec_ref_init(&d, data, n);
        sig = wss_v1_decode_packet_ref(&pj, &d);
    } else if (n) {
        WssEcDec d;
        wss_ec_dec_init(&d, data, n);
        sig = wss_v1_decode_packet_fast(
            &pj, &d,
            rx->gor ? rx->gor + rx->goff[(size_t)j * (size_t)rx->lo->nprec + (size_t)r] : NULL);
    } else {
        /* the parents' (precinct, level): precinct 0 at a level coded whole */
        const size_t pmi = j - 1 < rx->lo->whole ? (size_t)j - 1 : mi - 1;
        EmptyState es = {rx->empty_sig[mi], j > 1 ? rx->empty_sig[pmi] : 0,
                         rx->empty_cls + 4 * mi};
        wss_v1_decode_packet_empty(&pj, &es);
    }
    rx->empty_sig[mi] |= (uint32_t)sig;
    rx->max_significant = sig && j > rx->max_significant ? j : rx->max_significant;
    rx->last_layer[mi] = l;
    rx->max_decoded = j > rx->max_decoded ? j : rx->max_decoded;
    rx->st->packets_decoded++;
    rx->st->packet_bytes += n;
    rx->st->bytes_used = pk->off + n;
    return 0;
}

/* Thread CPU time in ms, for the reader's stage profile (WssReadStatus). */
static double cpu_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

/* Adds the time since *t to stage k of the profile and restarts *t. */
static void stage_done(WssReadStatus *st, int k, double *t)
{
    const double now = cpu_ms();
    st->stage_ms[k] += now - *t;
    *t = now;
}

int wss_stream_read_v1(const uint8_t *bytes, size_t len, const WssReadOptions *opt, WssCoded *c,
                       WssReadStatus *st, char *err, size_t errlen)
{
    double tick = cpu_ms();
    WssStreamInfo in;
    memset(&in, 0, sizeof in);
    int rc = wss_v1_parse_header(bytes, len, &in, err, errlen);
    if (rc)
        return rc;
    c->lattice = in.lattice;
    c->quant_step = in.quant_step;
    size_t off = HEADER_BYTES;
    int32_t nv[WSS_MAX_LEVELS + 1];
    int64_t nf[WSS_MAX_LEVELS + 1];
    if ((rc = wss_stream_read_base(bytes, len, &off, &in, c, nv, nf, err, errlen)) != 0)
        return rc;
    WssBaseRefine br;
    if ((rc = wss_base_refine_begin(bytes, len, &off, &in, c, &br, err, errlen)) != 0)
        return rc;
    const int want_level = opt->max_level < 0 || opt->max_level > in.levels ? in.levels
                                                                             : opt->max_level;
    /* Zero details cost no bytes, so the vertex count is bounded by the
     * stream's length only loosely: far beyond it is a hostile header. */
    if (3 * (int64_t)nv[want_level] > ((int64_t)len + 1) * (INT64_C(1) << 19))
        return fail(err, errlen, WSS_ERR_CORRUPT,
                    "level %d: %lld vertices from a stream of %zu bytes", want_level,
                    (long long)nv[want_level], len);
    WssSemiRegular *sr = NULL;
    Layout lo = {0};
    Models *models = NULL;
    int models_owned = 0;
    uint8_t *want = NULL, *face_mark = NULL, *rlev = NULL;
    int32_t *last_layer = NULL, *empty_cls = NULL;
    uint32_t *empty_sig = NULL, *gor = NULL;
    int64_t *goff = NULL;
    char why[256] = "";
    /* The fast path decodes only what a prefix can change (prefix_scan): a
     * truncated stream that stops at its finest significant level needs the
     * mesh, the coding layout and the coefficients up to the finest level with
     * a nonempty packet only. The reference path does all the work, so the
     * tests comparing both check these shortcuts too. */
    Prefix px = {0};
    if (!opt->reference && (rc = prefix_scan(bytes, len, off, &in, &br, want_level,
                                             opt->max_layer, &px)) != 0)
        goto done;
    const int fast = !opt->reference && px.ok;
    const int build_level = fast && px.truncated && opt->stop_level ? px.finest : want_level;
    stage_done(st, WSS_STAGE_BASE, &tick);
    /* A region decode with a restricted synthesis (below) builds the
     * lattice map in its block of positions. */
    const int restricted = opt->region_mask && !opt->whole_synthesis;
    if ((rc = (restricted ? wss_sr_create_topology : wss_sr_create)(c->base_tri, c->nbf, c->nbv,
                                                                    build_level, &sr, why,
                                                                    sizeof why)) != 0) {
        rc = fail(err, errlen, rc == WSS_ERR_NOMEM ? rc : WSS_ERR_CORRUPT, "base mesh: %s", why);
        goto done;
    }
    stage_done(st, WSS_STAGE_MESH, &tick);
    const int parts = in.flags & WSS_FLAG_BORDER ? 2 : 1;
    if ((rc = wss_v1_layout_regions(sr, in.region_size, parts, &lo)) != 0)
        goto done;
    if (lo.nregions != in.nregions) {
        rc = fail(err, errlen, WSS_ERR_CORRUPT, "the header says %d regions, the base makes %d",
                  in.nregions, lo.nregions);
        goto done;
    }
    lo.whole = in.flags & WSS_FLAG_WHOLE ? wss_v1_whole_levels(in.levels) : 0;
    lo.top = in.top_plane;
    lo.lshift = in.level_shift;
    lo.tshift = in.tangent_shift;
    lo.nlayers = in.nlayers;
    const int32_t nprec = lo.nprec;
    const size_t nm = (size_t)nprec * (size_t)(want_level + 1);
    /* A region decode with a restricted synthesis: the faces each level
     * synthesises (SPEC 10.7), the rings of the margin around the asked
     * faces; coefficients allocated zeroed and lazily, so that the pages of
     * the precincts not decoded are never touched. */
    face_mark = malloc((size_t)c->nbf);
    if (!face_mark) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    if (restricted) {
        if (!(c->face_levels = malloc((size_t)c->nbf)) ||
            !(c->face_detail_levels = malloc((size_t)c->nbf))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        for (int32_t f = 0; f < c->nbf; f++)
            face_mark[f] = want_asked(opt, lo.face_region[f]) ? 0 : 255;
        if ((rc = face_rings(sr, face_mark, WSS_REGION_MARGIN)) != 0)
            goto done;
        for (int32_t f = 0; f < c->nbf; f++) {
            int top = 0, top_details = 0;
            for (int j = 1; j <= want_level; j++) {
                if (face_mark[f] <= synthesis_rings(j, want_level, 0))
                    top = j;
                if (face_mark[f] <= synthesis_rings(j, want_level, 1))
                    top_details = j;
            }
            c->face_levels[f] = (uint8_t)top;
            c->face_detail_levels[f] = (uint8_t)top_details;
        }
        /* The lattice map, the positions of every level, one scratch (first
         * the contexts of the packets, then, once they are decoded, the
         * synthesis's sparse details, wss_reconstruct) and the coefficients
         * of every level, in one block of huge pages. On a paravirtualised
         * machine a first touch of a 4 KiB page costs ~13 us of CPU time,
         * about as much as decoding a hundred coefficients, and a huge page
         * ~0.3 us per 4 KiB; the map and the positions are written whole
         * (the layout's arrays live there too, below), the scratch from its
         * start and the coefficients where the decoded precincts lie, so the
         * huge pages are mostly used. The finest level's coefficients, the
         * most sparsely written, come last: a part of them past the block's
         * whole 2 MiB chunks lies in 4 KiB pages (wss_alloc_pages), mapped
         * only where written. */
        const int64_t most = wss_restricted_details_bound(sr, c, build_level);
        size_t scratch = 4 * (size_t)most * sizeof(int32_t);
        scratch = scratch > nm * sizeof *models ? scratch : nm * sizeof *models;
        size_t coeff_bytes = 0;
        for (int j = 1; j <= build_level; j++)
            coeff_bytes += coeff_block_bytes(nv[j]);
        if ((rc = wss_sr_alloc_positions_block(sr, scratch, coeff_bytes)) != 0)
            goto done;
        models = (Models *)(void *)sr->topo->scratch;
        /* The coefficients outlive the mesh when the caller frees it first. */
        if (!(c->cache = calloc(1, sizeof *c->cache))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        c->cache->block = sr->topo->block;
        wss_page_block_retain(c->cache->block);
    } else {
        models = malloc((nm ? nm : 1) * sizeof *models);
        models_owned = 1;
    }
    want = calloc((size_t)lo.nregions, 1);
    rlev = malloc((size_t)nprec);
    last_layer = malloc((nm ? nm : 1) * sizeof *last_layer);
    empty_sig = calloc(nm ? nm : 1, sizeof *empty_sig);
    empty_cls = malloc(4 * (nm ? nm : 1) * sizeof *empty_cls);
    if (!models || !want || !rlev || !last_layer || !empty_sig || !empty_cls) {
        rc = WSS_ERR_NOMEM;
        goto done;
    }
    for (size_t i = 0; i < nm; i++)
        wss_v1_models_init(&models[i]), last_layer[i] = -1, empty_cls[4 * i] = -1;
    if (opt->region_mask) {
        for (int32_t r = 0; r < lo.nregions && r < opt->region_count; r++)
            want[r] = opt->region_mask[r] != 0;
        for (int32_t q = 0; q < nprec; q++)
            rlev[q] = want[q / parts] ? (uint8_t)want_level : 0;
        if (opt->margin && (rc = add_margin(sr, &lo, want_level, wss_v1_border_level(in.levels),
                                            want, rlev, face_mark)) != 0)
            goto done;
    } else {
        memset(want, 1, (size_t)lo.nregions);
        memset(rlev, want_level, (size_t)nprec);
    }
    /* The owners, precinct lists and parents: a region decode needs those
     * of the precincts it decodes only, on their regions' faces. With a
     * restricted synthesis, their arrays live in the block of positions the
     * synthesis fills next (zeroed when the read is done): on a
     * paravirtualised machine a first touch of a 4 KiB page costs ~13 us of
     * CPU time, about as much as decoding a hundred coefficients, and the
     * synthesis then starts on pages already mapped. */
    if (restricted) {
        lo.arena = (uint8_t *)sr->topo->pos_arena;
        for (int j = 0; j <= sr->levels; j++)
            lo.arena_size += 3 * (size_t)sr->nv[j] * sizeof(int32_t);
        /* Mapped in one call (its huge pages, and the 4 KiB pages of a
         * short last chunk, wss_alloc_pages): the layout and then the
         * synthesis write most of it (the pages of faces not synthesised
         * cost memory, not time). */
        wss_prefault(lo.arena, lo.arena_size);
    }
    if ((rc = wss_v1_layout_levels(sr, build_level, in.levels, opt->region_mask ? rlev : NULL,
                                   &lo)) != 0)
        goto done;
    /* The sections count levels the header announces, whatever level is asked. */
    Layout full = lo;
    full.levels = in.levels;
    size_t at = 0;
    for (int j = 1; j <= build_level; j++) {
        const size_t bytes = 3 * (size_t)nv[j] * sizeof(int32_t);
        if (restricted) {
            c->coeff[j] = (int32_t *)(void *)(sr->topo->tail + at); /* zeroed pages */
            at += coeff_block_bytes(nv[j]);
        } else if ((c->coeff[j] = wss_alloc_large(bytes)) != NULL) {
            memset(c->coeff[j], 0, bytes);
        }
        if (!c->coeff[j]) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
    }
    /* A region decode writes the coefficients of its precincts' vertices
     * only, on pages spread over the arrays (those in 4 KiB pages past the
     * block's huge pages stay untouched elsewhere): mapped in runs, in one
     * call each, rather than by a fault per page during the packets. */
    for (int j = 1; j <= build_level && restricted; j++) {
        const size_t bytes = 3 * (size_t)nv[j] * sizeof(int32_t);
        uint8_t *cb = (uint8_t *)c->coeff[j];
        const uintptr_t p0 = (uintptr_t)cb >> 12;
        const size_t npg = (size_t)((((uintptr_t)cb + bytes - 1) >> 12) - p0 + 1);
        uint8_t *pg = calloc(npg, 1);
        if (!pg) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        for (int32_t q = 0; q < nprec; q++)
            for (int32_t i = lo.reg_off[j][q]; i < lo.reg_off[j][q + 1]; i++) {
                const uintptr_t a = (uintptr_t)(cb + 12 * (size_t)lo.reg_ids[j][i]);
                pg[(a >> 12) - p0] = pg[((a + 11) >> 12) - p0] = 1;
            }
        for (size_t i = 0; i < npg;) {
            size_t k = i;
            while (k < npg && pg[k])
                k++;
            if (k > i)
                wss_prefault((void *)((p0 + i) << 12), (k - i) << 12);
            i = k + 1;
        }
        free(pg);
    }
    /* The fast decoder's group magnitudes (PacketJob.gor): 3 per group of
     * each (precinct, level), zero like the coefficients. */
    if (!opt->reference) {
        if (!(goff = malloc((size_t)(build_level + 1) * (size_t)nprec * sizeof *goff))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        int64_t groups = 0;
        for (int j = 1; j <= build_level; j++)
            for (int32_t q = 0; q < nprec; q++) {
                goff[(size_t)j * (size_t)nprec + (size_t)q] = 3 * groups;
                groups += (lo.reg_off[j][q + 1] - lo.reg_off[j][q] + GROUP_SIZE - 1) / GROUP_SIZE;
            }
        if (!(gor = calloc(groups ? 3 * (size_t)groups : 1, sizeof *gor))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
    }
    const int order = in.order;
    const int32_t ns = wss_v1_section_count(&full, order);
    ReadCtx rx = {bytes, opt, c, st, &lo, &px, models, rlev, last_layer, empty_cls, empty_sig,
                  gor, goff, wss_v1_packets_per_section(&full, order), want_level, build_level,
                  fast, 0, 0, err, errlen, len, &br};
    Walk w;
    stage_done(st, WSS_STAGE_LAYOUT, &tick);
    if ((rc = wss_v1_walk_packets(bytes, len, off, &full, order,
                           sections_wanted(order, want_level, opt->max_layer), read_base_planes,
                           read_packet, &rx, &w, err, errlen)) != 0)
        goto done;
    stage_done(st, WSS_STAGE_PACKETS, &tick);
    const int truncated = w.truncated, max_decoded = rx.max_decoded,
              max_significant = rx.max_significant;
    const int32_t s = w.tables;
    st->bytes_used = w.end;
    if (!truncated && s == ns && w.end != len) {
        rc = fail(err, errlen, WSS_ERR_CORRUPT, "%zu bytes follow the last packet", len - w.end);
        goto done;
    }
    st->truncated = truncated;
    st->layers_complete = order == WSS_ORDER_QUALITY ? (int)s : (truncated ? 0 : lo.nlayers);
    if (order == WSS_ORDER_LEVEL && !truncated && opt->max_layer >= 0 && opt->max_layer < lo.nlayers)
        st->layers_complete = opt->max_layer + 1;
    /* A truncated stream stops at the finest level its bits reach (SPEC 10.6
     * step 6): levels whose coefficients are all still zero would add Loop's
     * prediction only, at four times the vertices per level. */
    c->levels = !truncated        ? want_level
                : opt->stop_level ? max_significant
                                  : max_decoded;
    for (int j = c->levels + 1; j <= want_level; j++) {
        if (!wss_page_block_holds(c->cache ? c->cache->block : NULL, c->coeff[j]))
            wss_free_large(c->coeff[j]);
        c->coeff[j] = NULL;
    }
    /* Planes not received: a significant coefficient goes to the middle of
     * its interval of uncertainty (SPEC 10.8). With an even step the values
     * are given on a grid twice as fine (step halved), where the middle is a
     * whole number. */
    if (opt->midpoint && c->levels > 0) {
        int need = 0;
        for (int32_t r = 0; r < nprec; r++)
            for (int j = 1; j <= c->levels; j++)
                for (int k = 0; k < 3; k++) {
                    const int ll = last_layer[(size_t)r * (size_t)(want_level + 1) + (size_t)j];
                    const int pl = ll < 0 ? 0 : wss_v1_plane(&lo, ll, j, k);
                    need |= ll >= 0 && pl >= 1 && pl <= lo.top;
                }
        const int twice = need && c->quant_step % 2 == 0;
        int32_t *adds = need ? malloc(3 * (size_t)nprec * sizeof *adds) : NULL;
        if (need && !adds) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        for (int j = 1; j <= c->levels && need; j++) {
            for (int32_t r = 0; r < nprec; r++) {
                const int ll = last_layer[(size_t)r * (size_t)(want_level + 1) + (size_t)j];
                for (int k = 0; k < 3; k++) {
                    const int pl = ll < 0 ? 0 : wss_v1_plane(&lo, ll, j, k);
                    const int partial = ll >= 0 && pl >= 1 && pl <= lo.top;
                    adds[3 * r + k] = !partial ? 0
                                      : twice  ? (INT32_C(1) << pl) - 1
                                               : INT32_C(1) << (pl - 1);
                }
            }
            /* In id order, each vertex with its owner's offsets: a zero
             * coefficient stays zero, and at a low rate nearly all are. A
             * region decode's layout has no owners: there, the decoded
             * precincts' lists (the only nonzero coefficients). */
            int32_t *cf = c->coeff[j];
            const int32_t nq = lo.owner ? 1 : nprec;
            for (int32_t q = 0; q < nq; q++) {
                const int32_t n = lo.owner ? lo.nv[j] : lo.reg_off[j][q + 1] - lo.reg_off[j][q];
                const int32_t *ids = lo.owner ? NULL : lo.reg_ids[j] + lo.reg_off[j][q];
                for (int32_t i = 0; i < n; i++) {
                    const int32_t v = ids ? ids[i] : i;
                    int32_t *x = cf + 3 * (int64_t)v;
                    if (!(x[0] | x[1] | x[2]))
                        continue;
                    const int32_t *add = adds + 3 * (int64_t)(ids ? q : wss_v1_precinct(&lo, j, v));
                    for (int k = 0; k < 3; k++) {
                        const int32_t m = (int32_t)mag32(x[k]);
                        const int32_t y = (twice ? 2 * m : m) + (m ? add[k] : 0);
                        x[k] = x[k] < 0 ? -y : y;
                    }
                }
            }
        }
        free(adds);
        if (twice)
            c->quant_step /= 2;
    }
    wss_base_refine_finish(&br, c->nbv, c->base_q, opt->midpoint);
    c->base_shift = br.shift;
    c->nregions = lo.nregions;
    c->face_region = lo.face_region;
    lo.face_region = NULL;
    /* Decoded: at every level of the decode (margins thin out with the level),
     * all of its precincts. */
    for (int32_t r = 0; r < lo.nregions; r++)
        want[r] = want[r] && rlev[parts * r] >= c->levels && rlev[parts * r + parts - 1] >= c->levels;
    c->region_decoded = want;
    want = NULL;
    if (parts == 2) {
        if (!(c->region_levels = malloc((size_t)lo.nregions)) ||
            !(c->border_levels = malloc((size_t)lo.nregions))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        for (int32_t r = 0; r < lo.nregions; r++)
            c->region_levels[r] = rlev[2 * r], c->border_levels[r] = rlev[2 * r + 1];
        c->border_level = wss_v1_border_level(in.levels);
    } else {
        c->region_levels = rlev;
        rlev = NULL;
    }
    /* The positions start at zero (wss_sr_alloc_positions_zeroed): the
     * layout's part of them is cleared, the rest was never touched. */
    if (lo.arena)
        memset(lo.arena, 0, lo.arena_used);
    /* The synthesis takes this mesh over (wss_reconstruct) when it runs to
     * the level it was built for. */
    if (sr->levels == c->levels) {
        if (!c->cache && !(c->cache = calloc(1, sizeof *c->cache))) {
            rc = WSS_ERR_NOMEM;
            goto done;
        }
        c->cache->sr = sr;
        sr = NULL;
    }
    rc = 0;
    stage_done(st, WSS_STAGE_FINISH, &tick);
done:
    if (models_owned)
        free(models);
    free(want);
    free(rlev);
    free(face_mark);
    free(last_layer);
    free(empty_sig);
    free(empty_cls);
    free(gor);
    free(goff);
    free(px.last);
    wss_v1_layout_free(&lo);
    wss_sr_free(sr);
    if (rc == WSS_ERR_NOMEM)
        fail(err, errlen, rc, "out of memory reading the stream");
    return rc;
}

/* Faces whose synthesis a decode of the regions in `decoded` reproduces bit
 * for bit (SPEC 10.7): those with every face within WSS_REGION_MARGIN vertex
 * rings in a decoded region; and, for the decode c holds, those whose level-j
 * margin (margin_rings) lies in regions decoded to level j, at every level. */
int wss_region_exact_faces(const WssCoded *c, const uint8_t *decoded, uint8_t *exact)
{
    if (!c || !decoded || !exact || !c->face_region)
        return WSS_ERR_INVAL;
    WssSemiRegular *sr = NULL;
    int rc = wss_sr_create(c->base_tri, c->nbf, c->nbv, 0, &sr, NULL, 0);
    if (rc)
        return rc;
    uint8_t *dist = malloc((size_t)c->nbf), *lv = malloc((size_t)c->nbf);
    if (!dist || !lv) {
        free(dist), free(lv), wss_sr_free(sr);
        return WSS_ERR_NOMEM;
    }
    /* Distance in vertex rings from the faces not decoded. */
    for (int32_t f = 0; f < c->nbf; f++)
        dist[f] = decoded[c->face_region[f]] ? 255 : 0;
    rc = face_rings(sr, dist, WSS_REGION_MARGIN);
    for (int32_t f = 0; f < c->nbf; f++)
        exact[f] = dist[f] > WSS_REGION_MARGIN, lv[f] = c->region_levels != NULL;
    /* With border precincts a face's margin lies in its neighbours' border
     * packets (SPEC 10.3), and its own region's inner ones must be there too. */
    if (c->border_levels && c->region_levels)
        for (int32_t f = 0; f < c->nbf; f++)
            lv[f] = c->region_levels[c->face_region[f]] >= c->levels;
    for (int j = 1; j <= c->levels && c->region_levels && !rc; j++) {
        /* Below the first level with border precincts, the inner ones hold
         * every vertex of a region. */
        const uint8_t *ml =
            c->border_levels && j >= c->border_level ? c->border_levels : c->region_levels;
        const int m = margin_rings(j, c->levels);
        for (int32_t f = 0; f < c->nbf; f++)
            dist[f] = ml[c->face_region[f]] >= j ? 255 : 0;
        rc = face_rings(sr, dist, m);
        for (int32_t f = 0; f < c->nbf; f++)
            lv[f] &= dist[f] > m;
    }
    for (int32_t f = 0; f < c->nbf; f++)
        exact[f] |= lv[f];
    /* A restricted synthesis: the faces of each level's rings predicted
     * (synthesis_rings) and given their details at that level too. */
    for (int j = 1; j <= c->levels && c->face_levels && !rc; j++)
        for (int details = 0; details < 2 && !rc; details++) {
            const uint8_t *fl =
                details && c->face_detail_levels ? c->face_detail_levels : c->face_levels;
            const int m = synthesis_rings(j, c->levels, details);
            for (int32_t f = 0; f < c->nbf; f++)
                dist[f] = fl[f] >= j ? 255 : 0;
            rc = face_rings(sr, dist, m);
            for (int32_t f = 0; f < c->nbf; f++)
                exact[f] &= dist[f] > m;
        }
    free(dist);
    free(lv);
    wss_sr_free(sr);
    return rc;
}

typedef struct ListCtx {
    const uint8_t *bytes;
    WssStreamInfo *info;
    WssPacketInfo *packets;
    int32_t max, *count;
    size_t len;
    WssBaseRefine br;
} ListCtx;

/* The progressive base's plane in front of section s: stepped over, its
 * bytes counted (SPEC 10.9). */
static int list_base_planes(void *ctx, int32_t s, size_t *off)
{
    ListCtx *lx = ctx;
    const size_t o = *off;
    char err[8];
    const int b =
        wss_base_refine_layer(lx->bytes, lx->len, off, &lx->br, (int)s, NULL, err, sizeof err);
    lx->info->base_refine_bytes += *off - o;
    return b;
}

/* One packet for wss_stream_packets: listed, its check tested and its bytes
 * counted per level and layer. */
static int list_packet(void *ctx, const PacketRef *pk)
{
    ListCtx *lx = ctx;
    WssStreamInfo *info = lx->info;
    const int ok = !pk->n || (uint16_t)wss_crc32(0, lx->bytes + pk->off, pk->n) == pk->check;
    if (*lx->count < lx->max) {
        WssPacketInfo *pi = &lx->packets[*lx->count];
        const int parts = lx->info->flags & WSS_FLAG_BORDER ? 2 : 1;
        pi->level = pk->j, pi->layer = pk->l, pi->region = pk->r / parts;
        pi->border = pk->r % parts;
        pi->offset = pk->off, pi->length = pk->n, pi->check_ok = ok;
    }
    (*lx->count)++;
    info->packets++;
    info->packets_nonempty += pk->n > 0;
    info->part_bytes[pk->j] += pk->n;
    if (!ok)
        info->part_crc_ok[pk->j] = 0;
    else if (info->part_crc_ok[pk->j] < 0)
        info->part_crc_ok[pk->j] = 1;
    if (pk->l < WSS_MAX_LAYERS)
        info->layer_bytes[pk->l] += pk->n;
    return 0;
}

int wss_stream_packets(const uint8_t *bytes, size_t len, WssStreamInfo *info,
                       WssPacketInfo *packets, int32_t max, int32_t *count, char *err,
                       size_t errlen)
{
    if (!info || !count || (!bytes && len) || (max > 0 && !packets))
        return WSS_ERR_INVAL;
    memset(info, 0, sizeof *info);
    *count = 0;
    info->total_bytes = len;
    if (len < 5 || memcmp(bytes, WSS_STREAM_MAGIC, 4) != 0 || bytes[4] != 1)
        return fail(err, errlen, WSS_ERR_CORRUPT, "not a version-1 WSS stream");
    int rc = wss_v1_parse_header(bytes, len, info, err, errlen);
    if (rc)
        return rc;
    for (int j = 0; j <= WSS_MAX_LEVELS; j++)
        info->part_crc_ok[j] = -1;
    size_t off = HEADER_BYTES;
    if (len - off < CHUNK_HEADER)
        return 0;
    const size_t blen = get32(bytes + off);
    if (blen > len - off - CHUNK_HEADER)
        return 0;
    info->part_bytes[0] = CHUNK_HEADER + blen;
    info->part_crc_ok[0] =
        get32(bytes + off + 4) == wss_crc32(wss_crc32(0, bytes + off, 4), bytes + off + 8, blen);
    {
        WssCoded c;
        memset(&c, 0, sizeof c);
        int32_t nv[WSS_MAX_LEVELS + 1];
        int64_t nf[WSS_MAX_LEVELS + 1];
        size_t o = off;
        char why[256];
        if (info->part_crc_ok[0] &&
            !wss_stream_read_base(bytes, len, &o, info, &c, nv, nf, why, sizeof why)) {
            info->base_decoded = 1;
            for (int j = 0; j <= info->levels; j++)
                info->nv[j] = nv[j], info->nf[j] = nf[j];
        }
        wss_coded_free(&c);
    }
    off += CHUNK_HEADER + blen;
    WssBaseRefine br = {0};
    if (info->flags & WSS_FLAG_BASE_REFINE) {
        char why[256];
        const size_t o = off;
        if (wss_base_refine_begin(bytes, len, &off, info, NULL, &br, why, sizeof why))
            return 0;
        info->base_shift = br.shift, info->base_first_layer = br.first_layer;
        info->base_refine_bytes = off - o;
    }
    Layout lo = {0};
    lo.levels = info->levels;
    lo.nregions = info->nregions;
    lo.nlayers = info->nlayers;
    lo.parts = info->flags & WSS_FLAG_BORDER ? 2 : 1;
    lo.nprec = lo.nregions * lo.parts;
    const int order = info->order;
    const int32_t ns = wss_v1_section_count(&lo, order);
    const int32_t np = wss_v1_packets_per_section(&lo, order);
    /* A table lists np packets in at least one byte per run; more than the
     * stream's length is a hostile header. */
    if (np > 0 && (size_t)lo.nregions > len)
        return fail(err, errlen, WSS_ERR_CORRUPT, "%d regions in %zu bytes", lo.nregions, len);
    ListCtx lx = {bytes, info, packets, max, count, len, br};
    Walk w;
    rc = wss_v1_walk_packets(bytes, len, off, &lo, order, ns, list_base_planes, list_packet, &lx,
                             &w, err, errlen);
    info->index_bytes = w.table_bytes;
    if (rc == 0 && !w.truncated) {
        info->complete_levels = info->levels;
        info->trailing_bytes = len - w.end;
    }
    return rc;
}
