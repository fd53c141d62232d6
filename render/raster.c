/* Desktop triangle set-up and scan-line rasterisation (S * TRS in Equation 1
 * of Tack et al. 2004): integer edge functions on 1/16-pixel positions with a
 * top-left fill rule (as in Pineda 1988 and the Direct3D / OpenGL ES rules),
 * walked row by row with an exact quotient-and-remainder step per edge, so
 * that every span costs additions only and shared edges are covered once. */
#include "edge.h"

/* floor(a / d) for d > 0, exactly: a double division (much cheaper than a
 * 64-bit integer one) corrected by one step, |a| < 2^52. */
static inline int64_t fdiv(int64_t a, int64_t d, int64_t *rem)
{
    int64_t q = (int64_t)((double)a / (double)d);
    int64_t r = a - q * d;
    while (r < 0) {
        q--;
        r += d;
    }
    while (r >= d) {
        q++;
        r -= d;
    }
    *rem = r;
    return q;
}

/* Gradient of an attribute over the screen from its values at the corners. */
static inline void gradient(float qa, float qb, float qc, const float e[4], float inv,
                            float *gx, float *gy)
{
    float d1 = qb - qa, d2 = qc - qa;
    *gx = (d1 * e[3] - d2 * e[1]) * inv;
    *gy = (d2 * e[0] - d1 * e[2]) * inv;
}

static inline uint32_t pack(const float c[3])
{
    uint32_t v = 0xff000000u;
    for (int i = 0; i < 3; i++) {
        float x = c[i] + 0.5f;
        int q = (int)(x < 0 ? 0 : x > 255.0f ? 255.0f : x);
        v |= (uint32_t)q << (8 * i);
    }
    return v;
}

static void setup_planes(const WssRender *r, const RVert *a, const RVert *b, const RVert *c,
                         const float flat[3], Planes *pl, WssRenderShading *mode_out,
                         uint32_t *flat_rgba, float *xa_out, float *ya_out)
{
    const float s = 1.0f / WSS_SUBPIX;
    float xa = a->X * s, ya = a->Y * s;
    *xa_out = xa, *ya_out = ya;
    float ev[4] = { (b->X - a->X) * s, (b->Y - a->Y) * s, (c->X - a->X) * s, (c->Y - a->Y) * s };
    float inv = 1.0f / (ev[0] * ev[3] - ev[2] * ev[1]);
        gradient(a->z, b->z, c->z, ev, inv, &pl->zx, &pl->zy);
    WssRenderShading mode = r->s.shading;
    if (flat) {
        *flat_rgba = pack(flat);
        mode = WSS_SHADE_FLAT;
    } else {
        gradient(a->r, b->r, c->r, ev, inv, &pl->cx[0], &pl->cy[0]);
        gradient(a->g, b->g, c->g, ev, inv, &pl->cx[1], &pl->cy[1]);
        gradient(a->b, b->b, c->b, ev, inv, &pl->cx[2], &pl->cy[2]);
    }
    if (mode == WSS_SHADE_TEXTURE) {
        if (r->s.tex_perspective) {
            gradient(a->u * a->iw, b->u * b->iw, c->u * c->iw, ev, inv, &pl->ux, &pl->uy);
            gradient(a->v * a->iw, b->v * b->iw, c->v * c->iw, ev, inv, &pl->vx, &pl->vy);
            gradient(a->iw, b->iw, c->iw, ev, inv, &pl->wx, &pl->wy);
            pl->u0 = a->u * a->iw, pl->v0 = a->v * a->iw, pl->w0 = a->iw;
        } else {
            gradient(a->u, b->u, c->u, ev, inv, &pl->ux, &pl->uy);
            gradient(a->v, b->v, c->v, ev, inv, &pl->vx, &pl->vy);
            pl->u0 = a->u, pl->v0 = a->v;
            pl->w0 = 1.0f, pl->wx = pl->wy = 0.0f;
        }
    }
    /* planes are kept relative to vertex a: a0 is the value at (xa, ya) */
    pl->z0 = a->z;
    pl->c0[0] = a->r, pl->c0[1] = a->g, pl->c0[2] = a->b;

    *mode_out = mode;
}

void wss_rd_raster(WssRender *r, const RVert *a, const RVert *b, const RVert *c,
                   const float flat[3], WssRenderCounters *k)
{
    const int W = r->w, H = r->h;
    int32_t ymin = a->Y < b->Y ? a->Y : b->Y, ymax = a->Y > b->Y ? a->Y : b->Y;
    ymin = c->Y < ymin ? c->Y : ymin;
    ymax = c->Y > ymax ? c->Y : ymax;
    const int half = WSS_SUBPIX / 2;
    int64_t y0 = wss_floordiv((int64_t)ymin - half + WSS_SUBPIX - 1, WSS_SUBPIX);
    int64_t y1 = wss_floordiv((int64_t)ymax - half, WSS_SUBPIX);
    if (y0 < 0)
        y0 = 0;
    if (y1 > H - 1)
        y1 = H - 1;
    if (y0 > y1)
        return;
    k->S += y1 - y0 + 1;

    /* no pixel centre between the leftmost and the rightmost corner: done */
    int32_t xmin = a->X < b->X ? a->X : b->X, xmax = a->X > b->X ? a->X : b->X;
    xmin = c->X < xmin ? c->X : xmin;
    xmax = c->X > xmax ? c->X : xmax;
    int64_t bx0 = wss_floordiv((int64_t)xmin - half + WSS_SUBPIX - 1, WSS_SUBPIX);
    int64_t bx1 = wss_floordiv((int64_t)xmax - half, WSS_SUBPIX);
    bx0 = bx0 < 0 ? 0 : bx0;
    bx1 = bx1 > W - 1 ? W - 1 : bx1;
    if (bx0 > bx1)
        return;
    k->raster++;

    WssEdge e[3];
    int rows = (int)(y1 - y0 + 1);
    wss_edge_setup(&e[0], a->X, a->Y, b->X, b->Y, y0, rows, fdiv);
    wss_edge_setup(&e[1], b->X, b->Y, c->X, c->Y, y0, rows, fdiv);
    wss_edge_setup(&e[2], c->X, c->Y, a->X, a->Y, y0, rows, fdiv);

    Planes pl;
    WssRenderShading mode;
    uint32_t flat_rgba = 0;
    float xa = 0, ya = 0;
    int ready = 0;
    int64_t P = 0, written = 0, texels = 0, spans = 0;
    for (int64_t y = y0; y <= y1; y++) {
        int64_t xl = bx0, xr = bx1;
        if (!wss_edge_row(e, &xl, &xr))
            continue;
        if (!ready) {
            /* attribute planes are set up at the first span: most small
             * triangles of a fine mesh cover no pixel centre at all */
            setup_planes(r, a, b, c, flat, &pl, &mode, &flat_rgba, &xa, &ya);
            ready = 1;
        }
        int n = (int)(xr - xl + 1);
        P += n;
        spans++;
        float px = (float)xl + 0.5f - xa, py = (float)y + 0.5f - ya;
        float z = pl.z0 + pl.zx * px + pl.zy * py;
        float *zrow = r->depth + (size_t)y * W;
        uint32_t *crow = r->color + (size_t)y * W;
        if (r->hits)
            for (int x = 0; x < n; x++)
                r->hits[(size_t)y * W + xl + x]++;
        if (mode == WSS_SHADE_FLAT) {
            written += wss_rd_span_flat(zrow, crow, (int)xl, n, z, pl.zx, flat_rgba);
        } else if (mode == WSS_SHADE_SMOOTH) {
            float cs[3];
            for (int i = 0; i < 3; i++)
                cs[i] = pl.c0[i] + pl.cx[i] * px + pl.cy[i] * py;
            written += wss_rd_span_smooth(zrow, crow, (int)xl, n, z, pl.zx, cs, pl.cx);
        } else {
            written += wss_rd_span_texture(r, zrow, crow, (int)xl, n, px, py, &pl, &texels);
        }
    }
    k->P += P;
    k->written += written;
    k->texels += texels;
    k->spans_drawn += spans;
    k->drawn += ready;
}
