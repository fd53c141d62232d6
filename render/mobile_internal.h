/* Private state of the mobile (fixed-point) pipeline, shared by render/mobile_*.c.
 * The per-object float work of mobile_setup.c ends in the integer fields
 * here, and the per-vertex, per-triangle and per-pixel files (compiled with
 * -mgeneral-regs-only on x86-64) read only those. */
#ifndef WSS_RENDER_MOBILE_INTERNAL_H
#define WSS_RENDER_MOBILE_INTERNAL_H

#include "internal.h"

__extension__ typedef __int128 wss_i128;

/* Guard band: vertices with |x| or |y| beyond 2^GUARD_BITS w (256 times the
 * half-viewport around its centre) or z beyond 2 w are clipped like the near
 * plane's; everything inside reaches screen space, where positions stay
 * below 2^25 sub-pixels and every edge function fits in 64 bits. */
#define WSS_RM_GUARD_BITS 8
#define WSS_RM_ZGUARD 2
#define CODE_GUARD 0x40          /* beyond the guard band (never with CODE_LIT) */
#define CODE_SIDES (CLIP_LEFT | CLIP_RIGHT | CLIP_BOTTOM | CLIP_TOP | CLIP_FAR)

/* Depth: window depth in [0, 1] as 2.30 fixed point; the clear value 1.0
 * rejects everything beyond the far plane in the depth test. */
#define WSS_RM_DEPTH_ONE (1 << 30)

/* Intensity to colour: 8 fraction bits, intensities 0 to 4. */
#define WSS_RM_LUT_BITS 10
#define WSS_RM_LUT_SIZE (1 << WSS_RM_LUT_BITS)

enum { MLIGHT_DIRECTIONAL = 0, MLIGHT_POINT, MLIGHT_SPOT };

typedef struct MLight {
    int type;
    int32_t dir[3];        /* directional: unit direction towards it, object space, 2.30 */
    int64_t pos[3];        /* point, spot: object-space position, 16.16 */
    int32_t diffuse;       /* intensity, 16.16 */
    int32_t ambient;       /* ambient intensity it adds (before attenuation), 16.16 */
    int attenuated;        /* 0: attenuation is 1 */
    int64_t k0, k1, k2;    /* 1 / att = (k0 + k1 d + (k2 d^2 >> 16)) / 2^16, d in 16.16 */
    int32_t spot_dir[3];   /* unit spot direction, object space, 2.30 */
    int32_t spot_cos;      /* cosine of the cut-off, 2.30; below -2^30: no cone */
    int spot_exp;          /* exponent, rounded to an integer */
} MLight;

typedef struct WssMobileState {
    /* clip = (M p + t) >> tshift, p in 16.16, M in Q(ms), clip in Q(cs) */
    int32_t m[4][3];
    int64_t t[4];
    int tshift;
    /* normals: eye-space lighting equals object-space lighting when the
     * modelview is a similarity; otherwise normals go through nrm (2.30) and
     * are renormalised per vertex */
    int similarity;
    int32_t nrm[9];
    int nshift;            /* position differences >> nshift stay below 2^27 */
    int nlights;
    MLight light[WSS_RENDER_MAX_LIGHTS];
    int32_t base_intensity; /* emission + global ambient, 16.16 */
    int lighting;          /* 0: every vertex gets intensity 1 */
    int64_t sx, sy;        /* W * 8, H * 8: sub-pixels per unit of x/w, y/w (and the
                              screen centre) */
    uint32_t lut[WSS_RM_LUT_SIZE]; /* colour of intensity i / 256 */
    float lut_key[4];      /* the base colour the table was made for (mobile_setup.c only) */
    int lut_ready;
} WssMobileState;

/* ---- per vertex (mobile_vertex.c) */
void wss_rm_transform(WssRender *r, const int32_t *xpos, WssRenderCounters *k);
void wss_rm_light(WssRender *r, const int32_t *xpos, WssRenderCounters *k);
void wss_rm_light_one(WssRender *r, const int32_t *xpos, int32_t i, WssRenderCounters *k);
/* Window position and depth of a clip-space point inside the guard band
 * (w >= 1), and 1/w into tx when it is not NULL: one 64-bit division for the
 * reciprocal of w, normalised to 31 bits, then 64-bit multiplications with
 * its top 23 bits (the guard band keeps |x|, |y| below 2^(e + 9) and z
 * below 2^(e + 2), so no product leaves 62 bits). */
static inline void wss_rm_project(const WssMobileState *ms, const int32_t c[4], MVert *o,
                                  MTex *tx)
{
    int64_t w = c[3] < 1 ? 1 : c[3];
    int e = 63 - __builtin_clzll((uint64_t)w); /* 2^e <= w < 2^(e+1) */
    int64_t rw = (int64_t)(((uint64_t)1 << (e + 31)) / (uint64_t)w); /* (2^30, 2^31] */
    int64_t r23 = rw >> 8;
    int64_t qx, qy, qz; /* x / w, y / w, z / w in 4.28 */
    if (e >= 5) {
        int sh = e - 5;
        qx = (c[0] * r23) >> sh, qy = (c[1] * r23) >> sh, qz = (c[2] * r23) >> sh;
    } else {
        int sh = 5 - e;
        qx = (c[0] * r23) * ((int64_t)1 << sh), qy = (c[1] * r23) * ((int64_t)1 << sh);
        qz = (c[2] * r23) * ((int64_t)1 << sh);
    }
    const int64_t half = (int64_t)1 << 27;
    o->p[0] = (int32_t)(((ms->sx << 28) + qx * ms->sx + half) >> 28);
    o->p[1] = (int32_t)(((ms->sy << 28) - qy * ms->sy + half) >> 28);
    o->z = (int32_t)((qz + ((int64_t)1 << 28)) * 2);  /* (z/w + 1) / 2 in 2.30 */
    if (tx)
        tx->iw = rw << (31 - e); /* 2^62 / w */
}

/* Area-weighted vertex normals (2.30) of the mesh into r->mnormals, from
 * the 16.16 positions, for meshes drawn lit without normals. */
void wss_rm_normals(WssRender *r, const int32_t *xpos);
/* the bounding box of xpos (16.16), for objects given without float positions */
void wss_rm_xbounds(int32_t nv, const int32_t *xpos, int32_t lo[3], int32_t hi[3]);

/* ---- per triangle (mobile_clip.c) */
void wss_rm_triangles(WssRender *r, const int32_t *xpos, WssRenderCounters *k);

/* ---- set-up, spans and pixels (mobile_raster.c) */
/* The pixel-centre box of a triangle, scissored to the screen: rows
 * box[1]..box[3] and columns box[0]..box[2]. Returns 0 when no row is left,
 * 1 when rows but no column are (the rows still count as spans, S), 2 when
 * the triangle can cover pixels. */
static inline int wss_rm_box(const WssRender *r, const int32_t *pa, const int32_t *pb,
                             const int32_t *pc, int32_t box[4])
{
    const int32_t half = WSS_SUBPIX / 2, up = WSS_SUBPIX - 1 - half;
    int32_t ymin = pa[1] < pb[1] ? pa[1] : pb[1], ymax = pa[1] > pb[1] ? pa[1] : pb[1];
    ymin = pc[1] < ymin ? pc[1] : ymin;
    ymax = pc[1] > ymax ? pc[1] : ymax;
    /* arithmetic shifts: floor division by the sub-pixel count */
    int32_t y0 = (ymin + up) >> WSS_SUBPIX_BITS, y1 = (ymax - half) >> WSS_SUBPIX_BITS;
    y0 = y0 < 0 ? 0 : y0;
    y1 = y1 > r->h - 1 ? r->h - 1 : y1;
    if (y0 > y1)
        return 0;
    int32_t xmin = pa[0] < pb[0] ? pa[0] : pb[0], xmax = pa[0] > pb[0] ? pa[0] : pb[0];
    xmin = pc[0] < xmin ? pc[0] : xmin;
    xmax = pc[0] > xmax ? pc[0] : xmax;
    int32_t x0 = (xmin + up) >> WSS_SUBPIX_BITS, x1 = (xmax - half) >> WSS_SUBPIX_BITS;
    x0 = x0 < 0 ? 0 : x0;
    x1 = x1 > r->w - 1 ? r->w - 1 : x1;
    box[0] = x0, box[1] = y0, box[2] = x1, box[3] = y1;
    return x0 > x1 ? 1 : 2;
}

/* Rasterises a triangle whose box wss_rm_box gave 2 (its rows already
 * counted in S). ta, tb, tc: the corners' texture coordinates, NULL unless
 * textured. */
void wss_rm_raster(WssRender *r, const MVert *a, const MVert *b, const MVert *c,
                   const MTex *ta, const MTex *tb, const MTex *tc, int flat_i, const int32_t box[4],
                   WssRenderCounters *k);

/* float bits decoded to fixed point with integer operations: the value times
 * 2^frac, rounded towards zero, saturated to +-2^31 */
static inline int32_t wss_rm_float_bits_to_fixed(uint32_t bits, int frac)
{
    int e = (int)(bits >> 23 & 0xff);
    if (e == 0)
        return 0; /* zero and denormals */
    int64_t mant = (int64_t)((bits & 0x7fffff) | 0x800000);
    int sh = e - 127 - 23 + frac;
    int64_t v;
    if (sh >= 0)
        v = sh > 30 ? INT32_MAX : mant << sh;
    else
        v = sh < -40 ? 0 : mant >> -sh;
    if (v > INT32_MAX)
        v = INT32_MAX;
    return (int32_t)((bits >> 31) ? -v : v);
}

#endif
