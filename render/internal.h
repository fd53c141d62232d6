/* Private parts of the renderer shared by its stage files (not installed). */
#ifndef WSS_RENDER_INTERNAL_H
#define WSS_RENDER_INTERNAL_H

#include "wss_render.h"

/* Sub-pixel precision of screen positions: 1/16 pixel (4 bits). */
#define WSS_SUBPIX_BITS 4
#define WSS_SUBPIX (1 << WSS_SUBPIX_BITS)

/* Clip-code bits, one per plane of the canonical view volume (-w <= x, y, z <= w). */
enum {
    CLIP_LEFT = 1, CLIP_RIGHT = 2, CLIP_BOTTOM = 4, CLIP_TOP = 8, CLIP_NEAR = 16, CLIP_FAR = 32,
};

/* A vertex after viewport mapping: snapped sub-pixel position, window depth,
 * 1/w, colour in 0..255 and texture coordinates. */
typedef struct RVert {
    int32_t X, Y;        /* screen position in 1/WSS_SUBPIX pixels, y down */
    float z, iw;         /* window depth in [0, 1], 1 / w_clip */
    float r, g, b;       /* 0..255 */
    float u, v;
    float pad;
} RVert;

/* The attributes a triangle's pixels need, as screen-space planes
 * a(x, y) = a0 + dx * x + dy * y (x, y pixel centres). */
typedef struct Planes {
    float z0, zx, zy;
    float c0[3], cx[3], cy[3];      /* colour */
    float u0, ux, uy, v0, vx, vy;   /* u, v (perspective: u/w, v/w) */
    float w0, wx, wy;               /* 1/w (perspective texturing) */
} Planes;

/* Mobile pipeline vertex (all integer): 28.4 screen position (y down), 2.30
 * window depth, 16.16 intensity: 16 bytes, so that culling and set-up read
 * one quarter of a cache line a corner. */
typedef struct MVert {
    int32_t p[2];
    int32_t z;
    int32_t i;
} MVert;

/* Its texture coordinates (16.16) and 2^62 / w_clip, apart: only textured
 * shading reads them. */
typedef struct MTex {
    int32_t u, v;
    int64_t iw;
} MTex;

struct WssMobileState;           /* mobile_internal.h */

struct WssRender {
    WssRenderSettings s;
    int w, h;
    uint32_t *color;
    float *depth;
    int32_t *mdepth;             /* mobile: 2.30 fixed-point depth */

    /* per-vertex buffers, grown to the biggest mesh drawn */
    int32_t cap;
    float *clip;                 /* 4 * cap clip coordinates */
    uint8_t *code;               /* cap clip codes; bit 7: lit */
    RVert *sv;                   /* cap screen vertices */
    MVert *mv;                   /* cap mobile screen vertices */
    int32_t *mclip;              /* 4 * cap mobile clip coordinates (per-object scale) */
    float *normals;              /* 3 * cap normals computed when the mesh has none */
    MTex *mtex;                  /* cap mobile texture coordinates */
    int64_t *mnormals;           /* 3 * cap mobile normals computed per draw (2.30) */
    struct WssMobileState *mob;  /* mobile per-object state, made at its first draw */

    /* per-object state */
    float mvm[16];               /* modelview */
    float mvp[16];               /* projection x modelview */
    float nrm[9];                /* normal matrix (inverse transpose of modelview, 3x3) */
    const WssRenderMesh *mesh;
    const float *obj_normals;

    WssTexture tex;              /* copy of the texture, or empty */
    uint16_t *hits;              /* tests: per-pixel coverage counts, or NULL */

    WssRenderCounters frame;
};

#define CODE_LIT 0x80

/* ---- matrices (camera.c) */
void wss_rd_mat_mul(float out[16], const float a[16], const float b[16]);
void wss_rd_normal_matrix(const float mv[16], float n[9]);

/* ---- desktop stages */
void wss_rd_transform(WssRender *r, WssRenderCounters *k);
void wss_rd_light(WssRender *r, WssRenderCounters *k);
void wss_rd_light_one(WssRender *r, int32_t i, WssRenderCounters *k);
void wss_rd_viewport(const WssRender *r, const float clip[4], RVert *o);
void wss_rd_triangles(WssRender *r, WssRenderCounters *k);
int wss_rd_clip_triangle(WssRender *r, const int32_t idx[3], RVert *out, WssRenderCounters *k);
void wss_rd_raster(WssRender *r, const RVert *a, const RVert *b, const RVert *c,
                   const float flat[3], WssRenderCounters *k);

/* ---- per-pixel span kernels (pixel.c); return the pixels written */
int wss_rd_span_flat(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                     uint32_t rgba);
int wss_rd_span_smooth(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                       const float c[3], const float dc[3]);
int wss_rd_span_flat_ref(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                         uint32_t rgba);
int wss_rd_span_smooth_ref(float *zrow, uint32_t *crow, int x0, int n, float z, float dz,
                           const float c[3], const float dc[3]);
int wss_rd_span_texture(const WssRender *r, float *zrow, uint32_t *crow, int x0, int n,
                        float px, float py, const Planes *pl, int64_t *texels);

/* ---- mobile pipeline (mobile_*.c, integer only) */
int wss_rm_prepare(WssRender *r);   /* per object, float allowed: matrices to fixed point */
int wss_rm_draw(WssRender *r, const int32_t *xpos, WssRenderCounters *k, double *ms);

/* floor(a / b) for b > 0 */
static inline int64_t wss_floordiv(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* 1 when a triangle (or clipped polygon) of twice this signed screen area is
 * drawn under the culling mode; zero-area ones never are (both pipelines). */
static inline int wss_cull_keep(WssRenderCull cull, int64_t a)
{
    if (a == 0)
        return 0;
    switch (cull) {
    case WSS_CULL_BACK: return a < 0;
    case WSS_CULL_FRONT: return a > 0;
    case WSS_CULL_NONE: return 1;
    default: return 0;
    }
}

/* Test hook: count per-pixel coverage into hits (width * height), or stop (NULL). */
void wss_render_debug_hits(WssRender *r, uint16_t *hits);

#endif
