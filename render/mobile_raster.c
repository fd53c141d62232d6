/* Mobile triangle set-up, spans and pixels (S * TRS and P * TRP of Equation
 * 1, Tack et al. 2004, for the paper's PocketGL profile): the desktop's
 * integer edge functions and top-left fill rule (Pineda 1988) with integer
 * quotient-and-remainder stepping, scissored to the screen (the only side
 * clipping this profile does); attribute planes in 16 fraction bits from one
 * integer reciprocal of the area per triangle; depth test on 2.30 depths,
 * intensity to colour through a table, nearest texel sampling with
 * perspective-correct (one integer division per pixel) or affine mapping.
 * Integer only: compiled with -mgeneral-regs-only on x86-64. */
#include "edge.h"
#include "mobile_internal.h"

/* floor(a / d) for d > 0 in integers: the division wss_edge_setup takes. */
static inline int64_t floordiv_rem(int64_t a, int64_t d, int64_t *rem)
{
    int64_t q = a / d, r = a % d;
    if (r < 0) {
        q--;
        r += d;
    }
    *rem = r;
    return q;
}

/* An attribute plane: value q(x, y) = q0 + gx (x - xa) + gy (y - ya), with
 * gx, gy per pixel in 16 fraction bits of the attribute's unit. */
typedef struct MPlane {
    int64_t q0, gx, gy;
} MPlane;

typedef struct Setup {
    int64_t e[4];       /* b - a and c - a in sub-pixels: dX1, dY1, dX2, dY2 */
    int64_t D;          /* twice the area, > 0 */
    int64_t inv;        /* 2^62 / D when D <= 2^31, else 0 */
} Setup;

static inline int64_t clamp62(wss_i128 v)
{
    const wss_i128 lim = (wss_i128)1 << 62;
    return (int64_t)(v > lim ? lim : v < -lim ? -lim : v);
}

/* num / D per sub-pixel, as per pixel (x 16) in 16 fraction bits: x 2^20. */
static inline int64_t grad(const Setup *s, wss_i128 num)
{
    const wss_i128 small = (wss_i128)1 << 62;
    if (s->inv && num < small && num > -small)
        return clamp62((num * s->inv) >> 42);
    return clamp62((num * ((wss_i128)1 << 20)) / s->D);
}

static void plane(const Setup *s, int64_t qa, int64_t qb, int64_t qc, MPlane *p)
{
    int64_t d1 = qb - qa, d2 = qc - qa;
    p->q0 = qa;
    p->gx = grad(s, (wss_i128)d1 * s->e[3] - (wss_i128)d2 * s->e[1]);
    p->gy = grad(s, (wss_i128)d2 * s->e[0] - (wss_i128)d1 * s->e[2]);
}

/* The plane's value (16 fraction bits) at a pixel centre px, py given in
 * sub-pixels relative to vertex a. */
static inline int64_t plane_at(const MPlane *p, int64_t px, int64_t py)
{
    const int64_t g = (int64_t)1 << 48, d = (int64_t)1 << 12;
    if (p->gx < g && p->gx > -g && p->gy < g && p->gy > -g && px < d && px > -d && py < d &&
        py > -d) /* the common small case: no product can leave 62 bits */
        return p->q0 * 65536 + ((p->gx * px + p->gy * py) >> WSS_SUBPIX_BITS);
    wss_i128 v = (wss_i128)p->q0 * 65536 +
                 (((wss_i128)p->gx * px + (wss_i128)p->gy * py) >> WSS_SUBPIX_BITS);
    return clamp62(v);
}

static inline uint32_t lut_at(const uint32_t *lut, int64_t acc)
{
    int64_t i = (acc + ((int64_t)1 << 23)) >> 24; /* 16.16 intensity x 2^16 to 8 bits */
    i = i < 0 ? 0 : i > WSS_RM_LUT_SIZE - 1 ? WSS_RM_LUT_SIZE - 1 : i;
    return lut[i];
}

/* round(t c / 255) per channel, exactly, as GL_MODULATE. */
static inline uint32_t modulate(uint32_t t, uint32_t c)
{
    uint32_t v = t & 0xff000000u;
    for (int s = 0; s < 24; s += 8) {
        uint32_t x = (t >> s & 0xff) * (c >> s & 0xff) + 128;
        v |= ((x + (x >> 8)) >> 8) << s;
    }
    return v;
}

static inline int32_t clamp_i32(int64_t v)
{
    return (int32_t)(v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : v);
}

/* Depths are 2.30 with a 2.30 step per pixel: the step's rounding moves a
 * span's far end by at most its length in units of 2^-30. The add is done
 * unsigned: past the span's last pixel it may leave the int32 range. */
static int span_flat(int32_t *zrow, uint32_t *crow, int n, int32_t z, int32_t dz, uint32_t col)
{
    int written = 0;
    uint32_t zu = (uint32_t)z;
    for (int x = 0; x < n; x++) {
        int32_t zz = (int32_t)zu;
        if (zz < zrow[x]) {
            zrow[x] = zz;
            crow[x] = col;
            written++;
        }
        zu += (uint32_t)dz;
    }
    return written;
}

static int span_smooth(int32_t *zrow, uint32_t *crow, int n, int32_t z, int32_t dz, int64_t i,
                       int64_t di, const uint32_t *lut)
{
    int written = 0;
    uint32_t zu = (uint32_t)z;
    for (int x = 0; x < n; x++) {
        int32_t zz = (int32_t)zu;
        if (zz < zrow[x]) {
            zrow[x] = zz;
            crow[x] = lut_at(lut, i);
            written++;
        }
        zu += (uint32_t)dz;
        i += di;
    }
    return written;
}

typedef struct TexSpan {
    const uint32_t *texels;
    int tw, th, pow2;
    int perspective;
    int64_t u, du, v, dv, w, dw; /* u, v (perspective: u/w, v/w) and 1/w, x 2^16 */
    int64_t ubase, vbase;        /* perspective: u, v of vertex a (16.16) */
} TexSpan;

static inline int wrap(int64_t i, int n, int pow2)
{
    if (pow2)
        return (int)(i & (n - 1));
    int64_t m = i % n;
    return (int)(m < 0 ? m + n : m);
}

static int span_texture(int32_t *zrow, uint32_t *crow, int n, int32_t z, int32_t dz, int64_t i,
                        int64_t di, const uint32_t *lut, TexSpan *t, int64_t *texels)
{
    int written = 0;
    uint32_t zu = (uint32_t)z;
    for (int x = 0; x < n; x++) {
        int32_t zz = (int32_t)zu;
        if (zz < zrow[x]) {
            zrow[x] = zz;
            written++;
            uint32_t col = lut_at(lut, i);
            if (!t->texels) {
                crow[x] = col;
            } else {
                int64_t u, v; /* 16.16 */
                if (t->perspective) {
                    int64_t w = t->w > 0 ? t->w : 1;
                    u = t->ubase + t->u / w, v = t->vbase + t->v / w;
                } else {
                    u = t->u >> 16, v = t->v >> 16;
                }
                int tx = wrap((u * t->tw) >> 16, t->tw, t->pow2);
                int ty = wrap((v * t->th) >> 16, t->th, t->pow2);
                crow[x] = modulate(t->texels[(size_t)ty * t->tw + tx], col);
                (*texels)++;
            }
        }
        zu += (uint32_t)dz;
        i += di;
        t->u += t->du, t->v += t->dv, t->w += t->dw;
    }
    return written;
}

static inline int bits64(uint64_t v) { return v ? 64 - __builtin_clzll(v) : 0; }

/* One triangle's shading state, its planes set up at its first span. */
typedef struct Tri {
    WssRender *r;
    const int32_t *pa, *pb, *pc; /* X, Y */
    const MVert *a, *b, *c;
    const MTex *ta, *tb, *tc;    /* textured shading only */
    WssRenderShading mode;
    uint32_t flat_col;
    int ready;
    MPlane pz, pi, pu, pv, pw;
    TexSpan ts;
    int64_t P, written, texels, spans;
} Tri;

static void setup_planes(Tri *t)
{
    const MVert *a = t->a, *b = t->b, *c = t->c;
    Setup s;
    s.e[0] = (int64_t)t->pb[0] - t->pa[0], s.e[1] = (int64_t)t->pb[1] - t->pa[1];
    s.e[2] = (int64_t)t->pc[0] - t->pa[0], s.e[3] = (int64_t)t->pc[1] - t->pa[1];
    s.D = s.e[0] * s.e[3] - s.e[2] * s.e[1];
    s.inv = s.D <= ((int64_t)1 << 31) ? (int64_t)(((uint64_t)1 << 62) / (uint64_t)s.D) : 0;
    plane(&s, a->z, b->z, c->z, &t->pz);
    if (t->mode != WSS_SHADE_FLAT)
        plane(&s, a->i, b->i, c->i, &t->pi);
    if (t->mode == WSS_SHADE_TEXTURE) {
        const WssTexture *tx = &t->r->tex;
        TexSpan *ts = &t->ts;
        ts->texels = tx->texels;
        ts->tw = tx->width, ts->th = tx->height;
        ts->pow2 = !(tx->width & (tx->width - 1)) && !(tx->height & (tx->height - 1));
        ts->perspective = t->r->s.tex_perspective;
        if (ts->perspective) {
            /* 1/w of the three corners scaled to 20 bits together */
            const MTex *A = t->ta, *B = t->tb, *C = t->tc;
            int64_t m = A->iw > B->iw ? A->iw : B->iw;
            m = C->iw > m ? C->iw : m;
            int sh = bits64((uint64_t)m) - 20;
            sh = sh < 0 ? 0 : sh;
            int64_t wa = A->iw >> sh, wb = B->iw >> sh, wc = C->iw >> sh;
            /* relative to vertex a: a coordinate that is the same at the
             * three corners comes out exactly, as on a texel edge */
            ts->ubase = A->u, ts->vbase = A->v;
            plane(&s, 0, ((int64_t)B->u - A->u) * wb, ((int64_t)C->u - A->u) * wc, &t->pu);
            plane(&s, 0, ((int64_t)B->v - A->v) * wb, ((int64_t)C->v - A->v) * wc, &t->pv);
            plane(&s, wa, wb, wc, &t->pw);
        } else {
            plane(&s, t->ta->u, t->tb->u, t->tc->u, &t->pu);
            plane(&s, t->ta->v, t->tb->v, t->tc->v, &t->pv);
        }
    }
    t->ready = 1;
}


/* Pixels xl..xr of row y. */
static inline __attribute__((always_inline)) void span(Tri *t, int64_t y, int64_t xl, int64_t xr)
{
    WssRender *r = t->r;
    if (!t->ready)
        setup_planes(t);
    const int half = WSS_SUBPIX / 2;
    int n = (int)(xr - xl + 1);
    t->P += n;
    t->spans++;
    int64_t px = WSS_SUBPIX * xl + half - t->pa[0], py = WSS_SUBPIX * y + half - t->pa[1];
    const int64_t rnd = 1 << 15;
    int32_t z = clamp_i32((plane_at(&t->pz, px, py) + rnd) >> 16);
    int32_t dz = clamp_i32((t->pz.gx + rnd) >> 16);
    size_t o = (size_t)y * r->w + (size_t)xl;
    int32_t *zrow = r->mdepth + o;
    uint32_t *crow = r->color + o;
    if (r->hits)
        for (int x = 0; x < n; x++)
            r->hits[o + x]++;
    const uint32_t *lut = r->mob->lut;
    if (t->mode == WSS_SHADE_FLAT) {
        t->written += span_flat(zrow, crow, n, z, dz, t->flat_col);
    } else if (t->mode == WSS_SHADE_SMOOTH) {
        int64_t i = plane_at(&t->pi, px, py);
        if (t->pi.gx == 0) /* the same colour along the row */
            t->written += span_flat(zrow, crow, n, z, dz, lut_at(lut, i));
        else
            t->written += span_smooth(zrow, crow, n, z, dz, i, t->pi.gx, lut);
    } else {
        TexSpan *ts = &t->ts;
        ts->u = plane_at(&t->pu, px, py), ts->du = t->pu.gx;
        ts->v = plane_at(&t->pv, px, py), ts->dv = t->pv.gx;
        if (ts->perspective)
            ts->w = plane_at(&t->pw, px, py), ts->dw = t->pw.gx;
        else
            ts->w = 1 << 16, ts->dw = 0;
        t->written += span_texture(zrow, crow, n, z, dz, plane_at(&t->pi, px, py),
                                   t->pi.gx, lut, ts, &t->texels);
    }
}

/* Small triangles: the edge functions evaluated at every pixel centre of the
 * bounding box, by additions (no divisions at all). */
static void rows_small(Tri *t, int64_t y0, int64_t y1, int64_t bx0, int64_t bx1)
{
    const int32_t *v[3] = { t->pa, t->pb, t->pc };
    int64_t A[3], B[3], dB[3];
    const int64_t half = WSS_SUBPIX / 2;
    for (int j = 0; j < 3; j++) {
        const int32_t *p = v[j], *q = v[(j + 1) % 3];
        int64_t dX = (int64_t)q[0] - p[0], dY = (int64_t)q[1] - p[1];
        int top_left = dY < 0 || (dY == 0 && dX > 0);
        A[j] = -(int64_t)WSS_SUBPIX * dY;
        B[j] = dX * (WSS_SUBPIX * y0 + half - p[1]) - dY * (half - p[0]) - (top_left ? 0 : 1) +
               A[j] * bx0;
        dB[j] = WSS_SUBPIX * dX;
    }
    for (int64_t y = y0; y <= y1; y++) {
        int64_t e0 = B[0], e1 = B[1], e2 = B[2];
        int64_t x = bx0;
        while (x <= bx1 && (e0 | e1 | e2) < 0)
            x++, e0 += A[0], e1 += A[1], e2 += A[2];
        if (x <= bx1) {
            int64_t xl = x;
            while (x <= bx1 && (e0 | e1 | e2) >= 0)
                x++, e0 += A[0], e1 += A[1], e2 += A[2];
            span(t, y, xl, x - 1);
        }
        B[0] += dB[0], B[1] += dB[1], B[2] += dB[2];
    }
}

/* Larger triangles: each edge's bound per row by an exact quotient and
 * remainder, stepped by additions. */
static void rows_edges(Tri *t, int64_t y0, int64_t y1, int64_t bx0, int64_t bx1)
{
    WssEdge e[3];
    int rows = (int)(y1 - y0 + 1);
    wss_edge_setup(&e[0], t->pa[0], t->pa[1], t->pb[0], t->pb[1], y0, rows, floordiv_rem);
    wss_edge_setup(&e[1], t->pb[0], t->pb[1], t->pc[0], t->pc[1], y0, rows, floordiv_rem);
    wss_edge_setup(&e[2], t->pc[0], t->pc[1], t->pa[0], t->pa[1], y0, rows, floordiv_rem);
    for (int64_t y = y0; y <= y1; y++) {
        int64_t xl = bx0, xr = bx1;
        if (wss_edge_row(e, &xl, &xr))
            span(t, y, xl, xr);
    }
}

void wss_rm_raster(WssRender *r, const MVert *a, const MVert *b, const MVert *c,
                   const MTex *ta, const MTex *tb, const MTex *tc, int flat_i, const int32_t box[4],
                   WssRenderCounters *k)
{
    const int32_t *pa = a->p, *pb = b->p, *pc = c->p;
    int64_t y0 = box[1], y1 = box[3], bx0 = box[0], bx1 = box[2];
    Tri t;
    t.r = r, t.pa = pa, t.pb = pb, t.pc = pc, t.a = a, t.b = b, t.c = c;
    t.ta = ta, t.tb = tb, t.tc = tc;
    t.mode = flat_i >= 0 ? WSS_SHADE_FLAT : r->s.shading;
    t.flat_col = flat_i >= 0 ? lut_at(r->mob->lut, (int64_t)flat_i << 16) : 0;
    t.ready = 0;
    t.P = t.written = t.texels = t.spans = 0;
    /* the bounding-box walk costs its area in additions, the edge walk six
     * 64-bit divisions: the first wins below about 8 x 8 pixels */
    k->raster++;
    if (bx1 - bx0 < 8 && y1 - y0 < 8) {
        k->box_small += (bx1 - bx0 + 1) * (y1 - y0 + 1);
        rows_small(&t, y0, y1, bx0, bx1);
    } else {
        rows_edges(&t, y0, y1, bx0, bx1);
    }
    k->P += t.P;
    k->written += t.written;
    k->texels += t.texels;
    k->spans_drawn += t.spans;
    k->drawn += t.ready;
}
