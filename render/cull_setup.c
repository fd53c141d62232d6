/* Desktop triangle stage ((1 - pculled) (F + Fc) TRF in Equation 1 of Tack et
 * al. 2004): trivial accept and reject by clip codes, clipping of the rest,
 * face culling by the sign of the window-space area (OpenGL 1.x, section
 * 2.6.1 and 3.5.1), then set-up and rasterisation of what is left. */
#include "internal.h"

/* Twice the signed area in sub-pixel units; negative for a triangle that is
 * counter-clockwise in OpenGL's y-up window, i.e. front-facing. */
static inline int64_t area2(const RVert *a, const RVert *b, const RVert *c)
{
    return (int64_t)(b->X - a->X) * (c->Y - a->Y) - (int64_t)(c->X - a->X) * (b->Y - a->Y);
}

static inline void draw(WssRender *r, const RVert *a, const RVert *b, const RVert *c,
                        int64_t ar, const float flat[3], WssRenderCounters *k)
{
    k->setup++;
    if (ar < 0)
        wss_rd_raster(r, a, c, b, flat, k);
    else
        wss_rd_raster(r, a, b, c, flat, k);
}

void wss_rd_triangles(WssRender *r, WssRenderCounters *k)
{
    const WssRenderMesh *m = r->mesh;
    const int32_t *tri = m->tri;
    const uint8_t *code = r->code;
    const RVert *sv = r->sv;
    WssRenderCull cull = r->s.cull;
    int flat_mode = r->s.shading == WSS_SHADE_FLAT;
    int32_t nv = m->nv;
    RVert poly[12];
    for (int32_t f = 0; f < m->nf; f++) {
        const int32_t *t = tri + 3 * f;
        if ((uint32_t)t[0] >= (uint32_t)nv || (uint32_t)t[1] >= (uint32_t)nv ||
            (uint32_t)t[2] >= (uint32_t)nv) {
            k->outside++; /* a bad index draws nothing */
            continue;
        }
        unsigned c0 = code[t[0]] & 0x3f, c1 = code[t[1]] & 0x3f, c2 = code[t[2]] & 0x3f;
        if ((c0 | c1 | c2) == 0) {
            const RVert *a = &sv[t[0]], *b = &sv[t[1]], *c = &sv[t[2]];
            int64_t ar = area2(a, b, c);
            if (!wss_cull_keep(cull, ar)) {
                k->culled++;
                continue;
            }
            float fc[3] = { c->r, c->g, c->b };
            draw(r, a, b, c, ar, flat_mode ? fc : NULL, k);
            continue;
        }
        if (c0 & c1 & c2) {
            k->outside++;
            continue;
        }
        int n = wss_rd_clip_triangle(r, t, poly, k);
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
        const RVert *pv = &r->sv[t[2]];
        float fc[3] = { pv->r, pv->g, pv->b };
        for (int j = 1; j + 1 < n; j++) {
            int64_t ar = area2(&poly[0], &poly[j], &poly[j + 1]);
            /* a sliver that snapping turned over or flattened is not drawn */
            if (ar == 0 || (ar < 0) != (total < 0)) {
                k->culled++;
                continue;
            }
            draw(r, &poly[0], &poly[j], &poly[j + 1], ar, flat_mode ? fc : NULL, k);
        }
    }
}
