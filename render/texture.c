/* Textures and the desktop textured span: perspective-correct (u/w, v/w, 1/w
 * interpolated, one division per pixel, as in Heckbert and Moreton 1991) or
 * affine mapping, nearest or bilinear sampling with GL_REPEAT wrapping and
 * GL_MODULATE (OpenGL 1.x, sections 3.8.8 and 3.8.13). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

int wss_texture_checker(WssTexture *t, int size, int cell, uint32_t a, uint32_t b)
{
    t->width = t->height = 0;
    t->texels = NULL;
    if (size < 1 || size > WSS_RENDER_MAX_TEXTURE || cell < 1)
        return WSS_ERR_INVAL;
    t->texels = malloc((size_t)size * size * sizeof *t->texels);
    if (!t->texels)
        return WSS_ERR_NOMEM;
    for (int y = 0; y < size; y++)
        for (int x = 0; x < size; x++)
            t->texels[(size_t)y * size + x] = ((x / cell + y / cell) & 1) ? b : a;
    t->width = t->height = size;
    return 0;
}

void wss_texture_free(WssTexture *t)
{
    if (!t)
        return;
    free(t->texels);
    t->texels = NULL;
    t->width = t->height = 0;
}

static inline int wrap(int i, int n)
{
    i %= n;
    return i < 0 ? i + n : i;
}

static inline uint32_t modulate(uint32_t t, float r, float g, float b)
{
    float c[3] = { r, g, b };
    uint32_t v = t & 0xff000000u;
    for (int i = 0; i < 3; i++) {
        float x = (float)(t >> (8 * i) & 0xff) * c[i] * (1.0f / 255.0f) + 0.5f;
        x = x > 0.0f ? x : 0.0f;
        x = x < 255.0f ? x : 255.0f;
        v |= (uint32_t)(int)x << (8 * i);
    }
    return v;
}

static inline uint32_t lerp_texel(uint32_t a, uint32_t b, uint32_t c, uint32_t d, float fx,
                                  float fy)
{
    uint32_t v = 0;
    for (int i = 0; i < 32; i += 8) {
        float ta = (float)(a >> i & 0xff), tb = (float)(b >> i & 0xff);
        float tc = (float)(c >> i & 0xff), td = (float)(d >> i & 0xff);
        float top = ta + (tb - ta) * fx, bot = tc + (td - tc) * fx;
        v |= (uint32_t)(int)(top + (bot - top) * fy + 0.5f) << i;
    }
    return v;
}

int wss_rd_span_texture(const WssRender *r, float *zrow, uint32_t *crow, int x0, int n,
                        float px, float py, const Planes *pl, int64_t *texels)
{
    const WssTexture *t = &r->tex;
    int written = 0;
    int tw = t->width, th = t->height;
    int bil = r->s.tex_bilinear;
    for (int i = 0; i < n; i++) {
        float x = px + (float)i;
        float z = pl->z0 + pl->zx * x + pl->zy * py;
        if (!(z < zrow[x0 + i]))
            continue;
        zrow[x0 + i] = z;
        written++;
        float cr = pl->c0[0] + pl->cx[0] * x + pl->cy[0] * py;
        float cg = pl->c0[1] + pl->cx[1] * x + pl->cy[1] * py;
        float cb = pl->c0[2] + pl->cx[2] * x + pl->cy[2] * py;
        if (!t->texels) {
            crow[x0 + i] = modulate(0xffffffffu, cr, cg, cb);
            continue;
        }
        float u = pl->u0 + pl->ux * x + pl->uy * py;
        float v = pl->v0 + pl->vx * x + pl->vy * py;
        float w = pl->w0 + pl->wx * x + pl->wy * py;
        if (w != 1.0f && w != 0.0f) {
            u /= w;
            v /= w;
        }
        uint32_t tex;
        if (!bil) {
            int tx = wrap((int)floorf(u * (float)tw), tw);
            int ty = wrap((int)floorf(v * (float)th), th);
            tex = t->texels[(size_t)ty * tw + tx];
            *texels += 1;
        } else {
            float fu = u * (float)tw - 0.5f, fv = v * (float)th - 0.5f;
            float iu = floorf(fu), iv = floorf(fv);
            int ax = wrap((int)iu, tw), bx = wrap((int)iu + 1, tw);
            int ay = wrap((int)iv, th), by = wrap((int)iv + 1, th);
            const uint32_t *T = t->texels;
            tex = lerp_texel(T[(size_t)ay * tw + ax], T[(size_t)ay * tw + bx],
                             T[(size_t)by * tw + ax], T[(size_t)by * tw + bx], fu - iu, fv - iv);
            *texels += 4;
        }
        crow[x0 + i] = modulate(tex, cr, cg, cb);
    }
    return written;
}
