/* Mobile triangle stage ((1 - pculled) (F + Fc) TRF of Equation 1, Tack et
 * al. 2004, for the paper's PocketGL profile): trivial rejection by clip
 * codes, integer Sutherland-Hodgman clipping against the near plane (and
 * against the guard band, which only triangles reaching 256 half-viewports
 * off-centre meet), face culling by the sign of the 28.4 area; the screen
 * sides are left to the rasteriser's scissor, so they change S and P only.
 * Integer only: compiled with -mgeneral-regs-only on x86-64. */
#include "mobile_internal.h"

typedef struct CV {
    int32_t p[4];       /* clip coordinates */
    int32_t i, u, v;    /* intensity, texture coordinates (16.16) */
    int32_t orig;       /* mesh vertex, or -1 for a vertex the clipper made */
} CV;

#define NPLANES 7

/* Signed distance to plane k (inside >= 0): the near plane, then the guard
 * band's sides, its far bound and w >= 1. */
static int64_t plane_dist(const int32_t p[4], int k)
{
    int64_t x = p[0], y = p[1], z = p[2], w = p[3], g = w * (1 << WSS_RM_GUARD_BITS);
    switch (k) {
    case 0: return z + w;
    case 1: return g + x;
    case 2: return g - x;
    case 3: return g + y;
    case 4: return g - y;
    case 5: return WSS_RM_ZGUARD * w - z;
    default: return w - 1;
    }
}

/* Edge (a inside, b outside) meets the plane at t = da / (da - db), taken
 * from the inside end so that neighbours make the very same vertex. */
static void intersect(const CV *a, int64_t da, const CV *b, int64_t db, CV *o)
{
    int64_t t = (int64_t)(((wss_i128)da << 30) / (da - db)); /* 2.30, in [0, 1] */
    for (int c = 0; c < 4; c++)
        o->p[c] = (int32_t)(a->p[c] + (((int64_t)b->p[c] - a->p[c]) * t >> 30));
    o->i = (int32_t)(a->i + (((int64_t)b->i - a->i) * t >> 30));
    o->u = (int32_t)(a->u + (((int64_t)b->u - a->u) * t >> 30));
    o->v = (int32_t)(a->v + (((int64_t)b->v - a->v) * t >> 30));
    o->orig = -1;
}

static int clip_triangle(WssRender *r, const int32_t *xpos, const int32_t idx[3], MVert *out,
                         MTex *tout, WssRenderCounters *k)
{
    CV buf[2][NPLANES + 4];
    CV *in = buf[0], *tmp = buf[1];
    int n = 3;
    for (int j = 0; j < 3; j++) {
        int32_t i = idx[j];
        if (!(r->code[i] & CODE_LIT))
            wss_rm_light_one(r, xpos, i, k);
        for (int c = 0; c < 4; c++)
            in[j].p[c] = r->mclip[4 * i + c];
        in[j].i = r->mv[i].i;
        in[j].u = tout ? r->mtex[i].u : 0, in[j].v = tout ? r->mtex[i].v : 0;
        in[j].orig = i;
    }
    for (int plane = 0; plane < NPLANES && n >= 3; plane++) {
        int m = 0, out_any = 0;
        for (int j = 0; j < n && !out_any; j++)
            out_any = plane_dist(in[j].p, plane) < 0;
        if (!out_any)
            continue;
        const CV *prev = &in[n - 1];
        int64_t dprev = plane_dist(prev->p, plane);
        for (int j = 0; j < n; j++) {
            const CV *cur = &in[j];
            int64_t d = plane_dist(cur->p, plane);
            if (d >= 0) {
                if (dprev < 0)
                    intersect(cur, d, prev, dprev, &tmp[m++]);
                tmp[m++] = *cur;
            } else if (dprev >= 0) {
                intersect(prev, dprev, cur, d, &tmp[m++]);
            }
            prev = cur;
            dprev = d;
        }
        CV *sw = in;
        in = tmp;
        tmp = sw;
        n = m;
    }
    if (n < 3)
        return 0;
    for (int j = 0; j < n; j++) {
        MTex *tx = tout ? &tout[j] : NULL;
        if (in[j].orig >= 0) {
            out[j] = r->mv[in[j].orig]; /* inside every clipping plane: projected already */
            if (tx)
                *tx = r->mtex[in[j].orig];
        } else {
            k->Vc++;
            wss_rm_project(r->mob, in[j].p, &out[j], tx);
            out[j].i = in[j].i;
            if (tx)
                tx->u = in[j].u, tx->v = in[j].v;
        }
    }
    return n;
}

/* Twice the signed area in sub-pixel units (negative: front-facing). */
static inline int64_t area2(const MVert *a, const MVert *b, const MVert *c)
{
    return (int64_t)(b->p[0] - a->p[0]) * (c->p[1] - a->p[1]) -
           (int64_t)(c->p[0] - a->p[0]) * (b->p[1] - a->p[1]);
}

static inline void draw(WssRender *r, const MVert *a, const MVert *b, const MVert *c,
                        const MTex *ta, const MTex *tb, const MTex *tc, int64_t ar, int flat_i,
                        WssRenderCounters *k)
{
    k->setup++;
    int32_t box[4];
    int have = wss_rm_box(r, a->p, b->p, c->p, box);
    if (!have)
        return;
    k->S += box[3] - box[1] + 1;
    if (have < 2)
        return;
    if (ar < 0)
        wss_rm_raster(r, a, c, b, ta, tc, tb, flat_i, box, k);
    else
        wss_rm_raster(r, a, b, c, ta, tb, tc, flat_i, box, k);
}

void wss_rm_triangles(WssRender *r, const int32_t *xpos, WssRenderCounters *k)
{
    const WssRenderMesh *m = r->mesh;
    const int32_t *tri = m->tri;
    const uint8_t *code = r->code;
    const MVert *mv = r->mv;
    const MTex *mt = r->s.shading == WSS_SHADE_TEXTURE ? r->mtex : NULL;
    WssRenderCull cull = r->s.cull;
    int flat_mode = r->s.shading == WSS_SHADE_FLAT;
    int32_t nv = m->nv;
    MVert poly[NPLANES + 4];
    MTex ptex[NPLANES + 4];
    const int32_t ahead = 16; /* triangles: the vertices' cache misses are the cost */
    for (int32_t f = 0; f < m->nf; f++) {
        const int32_t *t = tri + 3 * f;
        if (f + ahead < m->nf) {
            const int32_t *tp = t + 3 * ahead;
            for (int j = 0; j < 3; j++)
                if ((uint32_t)tp[j] < (uint32_t)nv)
                    __builtin_prefetch(mv + tp[j]);
        }
        if ((uint32_t)t[0] >= (uint32_t)nv || (uint32_t)t[1] >= (uint32_t)nv ||
            (uint32_t)t[2] >= (uint32_t)nv) {
            k->outside++; /* a bad index draws nothing */
            continue;
        }
        unsigned c0 = code[t[0]], c1 = code[t[1]], c2 = code[t[2]];
        if (c0 & c1 & c2 & (CODE_SIDES | CLIP_NEAR)) {
            k->outside++; /* wholly beyond one plane of the view volume */
            continue;
        }
        if (!((c0 | c1 | c2) & (CLIP_NEAR | CODE_GUARD))) {
            const MVert *a = &mv[t[0]], *b = &mv[t[1]], *c = &mv[t[2]];
            int64_t ar = area2(a, b, c);
            if (!wss_cull_keep(cull, ar)) {
                k->culled++;
                continue;
            }
            if (mt)
                draw(r, a, b, c, mt + t[0], mt + t[1], mt + t[2], ar, flat_mode ? c->i : -1, k);
            else
                draw(r, a, b, c, NULL, NULL, NULL, ar, flat_mode ? c->i : -1, k);
            continue;
        }
        int n = clip_triangle(r, xpos, t, poly, mt ? ptex : NULL, k);
        if (n < 3) {
            k->outside++;
            continue;
        }
        k->Fc += n - 3;
        int64_t total = 0;
        for (int j = 1; j + 1 < n; j++)
            total += area2(&poly[0], &poly[j], &poly[j + 1]);
        if (!wss_cull_keep(cull, total)) {
            k->culled += n - 2;
            continue;
        }
        int fi = flat_mode ? mv[t[2]].i : -1;
        for (int j = 1; j + 1 < n; j++) {
            int64_t ar = area2(&poly[0], &poly[j], &poly[j + 1]);
            /* a sliver that snapping turned over or flattened is not drawn */
            if (ar == 0 || (ar < 0) != (total < 0)) {
                k->culled++;
                continue;
            }
            if (mt)
                draw(r, &poly[0], &poly[j], &poly[j + 1], &ptex[0], &ptex[j], &ptex[j + 1], ar, fi,
                     k);
            else
                draw(r, &poly[0], &poly[j], &poly[j + 1], NULL, NULL, NULL, ar, fi, k);
        }
    }
}
