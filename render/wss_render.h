/*
 * WSS render: the built-in single-threaded software renderer.
 *
 * The pipeline is the OpenGL 1.x one that the rendering-time model of Tack et
 * al. 2004 (Equation 1) describes, stage by stage: per vertex transform and
 * clip codes (TMP), lighting and viewport mapping of the vertices inside the
 * view volume (TL, TVL), per triangle clipping, face culling and set-up (TRF),
 * scan-line spans (TRS) and per pixel depth test, shading and write (TRP).
 * Every stage counts exactly what it does (WssRenderCounters), so a model can
 * be fitted to its times and checked against its counts.
 *
 * Conventions:
 * - functions that can fail return 0 or a negative WSS_ERR_* code (the same
 *   codes as codec/wss_codec.h; wss_render_strerror names them).
 * - matrices are float[16], column-major as in OpenGL (m[col * 4 + row]).
 * - screen rows are stored top row first (row 0 is the top of the image);
 *   pixel centres are at (x + 0.5, y + 0.5).
 * - pointers passed in stay owned by the caller and are only read during the
 *   call, unless a function says otherwise.
 * - no allocation happens per frame: a context's buffers grow only when a
 *   bigger mesh than any before is drawn.
 */
#ifndef WSS_RENDER_H
#define WSS_RENDER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Error codes are the codec's WSS_ERR_* (only its error enum is used: the
 * renderer does not link the codec). */
#include "wss_codec.h"

/* A short static description of an error code. Never NULL. */
const char *wss_render_strerror(int code);

#define WSS_RENDER_MAX_LIGHTS 8
#define WSS_RENDER_MAX_SIZE 8192          /* largest width or height */
#define WSS_RENDER_MAX_TEXTURE 1024       /* desktop texture side limit */
#define WSS_RENDER_MAX_TEXTURE_MOBILE 128 /* mobile texture side limit */

typedef enum WssRenderProfile {
    WSS_PROFILE_DESKTOP = 0, /* float, 6-plane homogeneous clipping, RGB lighting */
    WSS_PROFILE_MOBILE,      /* integer only (16.16 positions), near-plane clipping (the
                                screen's sides in screen space: they change S and P only),
                                intensity lighting, nearest texels up to 128 x 128 */
} WssRenderProfile;

typedef enum WssRenderShading {
    WSS_SHADE_FLAT = 0,  /* one colour per triangle: its last (provoking) vertex's */
    WSS_SHADE_SMOOTH,    /* Gouraud: vertex colours interpolated */
    WSS_SHADE_TEXTURE,   /* Gouraud colour modulated by the texture (GL_MODULATE) */
} WssRenderShading;

typedef enum WssRenderCull {
    WSS_CULL_BACK = 0,   /* default, as glCullFace(GL_BACK) */
    WSS_CULL_FRONT,
    WSS_CULL_BOTH,       /* calibration: everything culled after lighting */
    WSS_CULL_NONE,
} WssRenderCull;

typedef enum WssLightType {
    WSS_LIGHT_DIRECTIONAL = 0, /* at infinity; position is the direction towards it */
    WSS_LIGHT_POINT,           /* at position, with attenuation */
    WSS_LIGHT_SPOT,            /* point light with a cone (spot_dir, cutoff, exponent) */
} WssLightType;

/* One light, in eye coordinates (the camera looks down -Z, +Y up), with the
 * meaning of the OpenGL 1.x light parameters. */
typedef struct WssLight {
    int enabled;           /* default 0 (light 0: 1) */
    WssLightType type;     /* default directional */
    float position[3];     /* direction towards the light, or its position; default (0,0,1) */
    float ambient[3];      /* default (0,0,0) */
    float diffuse[3];      /* default (1,1,1) */
    float specular[3];     /* default (1,1,1) */
    float attenuation[3];  /* constant, linear, quadratic; default (1,0,0); point and spot */
    float spot_dir[3];     /* default (0,0,-1) */
    float spot_exponent;   /* default 0 */
    float spot_cutoff;     /* degrees, 0..90; default 90 */
} WssLight;

/* Front material (OpenGL 1.x defaults). */
typedef struct WssMaterial {
    float ambient[3];      /* default (0.2,0.2,0.2) */
    float diffuse[3];      /* default (0.8,0.8,0.8) */
    float specular[3];     /* default (0,0,0) */
    float emission[3];     /* default (0,0,0) */
    float shininess;       /* 0..128, default 0 */
} WssMaterial;

typedef struct WssRenderSettings {
    int width, height;            /* pixels, default 640 x 480 */
    WssRenderProfile profile;     /* default desktop */
    WssRenderShading shading;     /* default smooth */
    int tex_perspective;          /* 1: perspective-correct (default), 0: affine */
    int tex_bilinear;             /* 1: bilinear, 0: nearest (default); mobile: nearest only */
    int lighting;                 /* 1 (default): lit; 0: vertex colour = material diffuse */
    WssLight lights[WSS_RENDER_MAX_LIGHTS]; /* default: light 0 directional along -Z */
    WssMaterial material;
    float global_ambient[3];      /* default (0.2,0.2,0.2) */
    WssRenderCull cull;           /* default back */
    int object_rejection;         /* 1 (default): objects wholly outside skip all work */
    int stage_timing;             /* 1: time each stage into the counters; default 0 */
    uint32_t clear_color;         /* RGBA8 as stored (R in the low byte); default black */
} WssRenderSettings;

/* The stages whose time is measured when stage_timing is on. */
typedef enum WssRenderStage {
    WSS_STAGE_CLEAR = 0,   /* begin_frame: colour and depth clear (Tfixed) */
    WSS_STAGE_TRANSFORM,   /* modelview-projection, clip codes (TMP) */
    WSS_STAGE_LIGHT,       /* lighting and viewport mapping (TL, TVL) */
    WSS_STAGE_TRIANGLE,    /* clipping, culling, set-up, spans and pixels (TRF, TRS, TRP) */
    WSS_STAGE_COUNT
} WssRenderStage;

/*
 * Exact workload counts, per object and summed per frame. With F + Fc
 * triangles reaching the triangle stage, every one of them ends in exactly one
 * of outside, culled and setup: F + Fc = outside + culled + setup.
 */
typedef struct WssRenderCounters {
    int64_t objects;      /* draw calls */
    int64_t rejected;     /* objects rejected whole (a = 0 in Equation 1): their V and F
                             are still recorded, every other count stays 0 */
    int64_t V;            /* vertices sent */
    int64_t F;            /* triangles sent */
    int64_t clipped;      /* vertices outside the view volume (any clip code set);
                             mobile: behind the near plane or outside the guard band */
    int64_t lit;          /* vertices lit in the lighting stage (V - clipped) */
    int64_t lit_clip;     /* outside vertices lit later because a clipped triangle uses them */
    int64_t light_evals;  /* vertex x enabled-light evaluations */
    int64_t light_hits;   /* of those, the ones that contributed (facing, inside the cone):
                             light_hits / light_evals is the model's pshaded */
    int64_t Vc;           /* vertices made by the clipper */
    int64_t Fc;           /* triangles made by the clipper beyond the one each replaces */
    int64_t outside;      /* triangles dropped by the clipper (wholly outside) */
    int64_t culled;       /* triangles dropped by face culling (or zero area) */
    int64_t setup;        /* triangles set up for rasterisation */
    int64_t S;            /* spans: scan-lines visited by set-up triangles */
    int64_t P;            /* pixels covered, reaching the depth test */
    int64_t written;      /* pixels that passed the depth test and were written */
    int64_t texels;       /* texels fetched (1 per written pixel nearest, 4 bilinear) */
    /* Where the rasteriser's time goes beyond S and P (set-up triangles):
     * raster <= setup, drawn <= raster, spans_drawn <= S. */
    int64_t raster;       /* set-up triangles whose pixel-centre box holds a centre: they
                             pay the edge set-up and walk their rows; the others stop
                             after the box test */
    int64_t drawn;        /* of those, the ones that cover a pixel centre (their attribute
                             planes are set up) */
    int64_t spans_drawn;  /* spans (rows) holding at least one pixel: one span-kernel call
                             each */
    int64_t box_small;    /* mobile: pixel centres in the boxes of the triangles walked
                             pixel by pixel (boxes under 8 x 8); desktop 0 */
    int64_t lit_fast;     /* of lit, the vertices lit by the one-directional-light fast
                             path (one light, directional, no specular; desktop: mesh
                             without texture coordinates; mobile: not textured, a
                             similarity modelview) */
    double ms[WSS_STAGE_COUNT]; /* stage times in milliseconds, when stage_timing */
} WssRenderCounters;

/* A mesh to draw. Vertices are shared by index. pos is required unless xpos
 * is given (mobile); normal and uv are optional. */
typedef struct WssRenderMesh {
    int32_t nv, nf;
    const float *pos;      /* 3 * nv object coordinates */
    const int32_t *xpos;   /* 3 * nv 16.16 fixed-point coordinates (mobile), or NULL */
    const float *normal;   /* 3 * nv unit normals, or NULL: computed per draw
                              (area-weighted, counted in the transform stage) */
    const float *uv;       /* 2 * nv texture coordinates, or NULL (texturing then
                              samples texel (0,0)) */
    const int32_t *tri;    /* 3 * nf vertex indices, counter-clockwise front faces */
    const float *bounds;   /* 6 floats: lo xyz, hi xyz of pos, or NULL (then computed
                              per draw when object rejection is on) */
} WssRenderMesh;

/* A camera: view (world to eye) and projection matrices. */
typedef struct WssCamera {
    float view[16];
    float proj[16];
    float znear, zfar;     /* as used to build proj */
} WssCamera;

/* An RGBA8 texture (R in the lowest byte of each uint32). Owned by the
 * caller of wss_texture_* and freed with wss_texture_free. */
typedef struct WssTexture {
    int width, height;     /* powers of two are not required */
    uint32_t *texels;      /* width * height, top row first */
} WssTexture;

typedef struct WssRender WssRender;

/* ------------------------------------------------------------ context */

/* Fills s with the defaults written beside each field. */
void wss_render_default_settings(WssRenderSettings *s);

/* Creates a context (framebuffer allocated, cleared to clear_color, depth 1).
 * s is copied. */
int wss_render_open(WssRender **out, const WssRenderSettings *s);

/* Replaces the settings (the framebuffer is reallocated if the size changes).
 * WSS_ERR_LIMIT, with nothing changed, when switching to the mobile profile
 * with a texture beyond its limit set. */
int wss_render_configure(WssRender *r, const WssRenderSettings *s);

/* The context's current settings (read-only). */
const WssRenderSettings *wss_render_settings(const WssRender *r);

void wss_render_close(WssRender *r);

/* Texture used by WSS_SHADE_TEXTURE; copied into the context. NULL removes
 * it. Larger than the profile's limit: WSS_ERR_LIMIT. */
int wss_render_set_texture(WssRender *r, const WssTexture *t);

/* ------------------------------------------------------------ frames */

/* Starts a frame: clears colour and depth, zeroes the frame counters. */
void wss_render_begin_frame(WssRender *r);

/* Draws one object with the model matrix `model` (NULL: identity) seen by cam.
 * If obj is not NULL it receives this object's counters. */
int wss_render_draw(WssRender *r, const WssRenderMesh *m, const float *model,
                    const WssCamera *cam, WssRenderCounters *obj);

/* Ends the frame; *frame (if not NULL) receives the frame's counters. */
void wss_render_end_frame(WssRender *r, WssRenderCounters *frame);

/* The framebuffer: width * height RGBA8 pixels and depths in [0, 1], top row
 * first. Valid until the next draw, configure or close (the mobile profile
 * keeps 2.30 fixed-point depths and converts them on this call). */
const uint32_t *wss_render_color(const WssRender *r);
const float *wss_render_depth(WssRender *r);

/* Writes the colour buffer as an RGB PNG. */
int wss_render_write_png(const WssRender *r, const char *path);

/* ------------------------------------------------------------ helpers */

/* Area-weighted vertex normals (sum of the faces' cross products, normalised;
 * unused vertices get (0,0,1)). normal: 3 * nv floats, caller-owned. */
void wss_render_vertex_normals(int32_t nv, const float *pos, int32_t nf, const int32_t *tri,
                               float *normal);

/* Planar texture coordinates: x and y of pos mapped over its bounding box to
 * [0, 1]. uv: 2 * nv floats, caller-owned. */
void wss_render_planar_uv(int32_t nv, const float *pos, float *uv);

/* 16.16 fixed-point copy of pos for the mobile profile. xpos: 3 * nv,
 * caller-owned. Coordinates beyond +-32767 give WSS_ERR_LIMIT. */
int wss_render_to_fixed(int32_t nv, const float *pos, int32_t *xpos);

/* The design notes' camera: on a sphere around the centre of the box lo..hi
 * at dist x the box diagonal, azimuth az degrees about +Y from +Z, elevation
 * el degrees, looking at the centre with +Y up; vertical field of view 45
 * degrees, aspect width / height, near 0.01 x diagonal, far (dist + 1) x
 * diagonal. */
void wss_camera_view(const double lo[3], const double hi[3], double az, double el,
                     double dist, int width, int height, WssCamera *cam);

/* Parses "AZ,EL,D" (as --view takes it); 0 or WSS_ERR_INVAL. */
int wss_camera_parse_view(const char *s, double *az, double *el, double *dist);

/* glFrustum's matrix, column-major. */
void wss_frustum(double l, double r, double b, double t, double n, double f, float m[16]);

/* A checkerboard of size x size texels in cells of `cell` texels, colours a
 * and b (RGBA8). */
int wss_texture_checker(WssTexture *t, int size, int cell, uint32_t a, uint32_t b);

/* Loads a PNG file (any libpng colour type) as RGBA8. */
int wss_texture_load_png(WssTexture *t, const char *path);

void wss_texture_free(WssTexture *t);

/* Writes width x height RGBA8 pixels (top row first) as an RGB PNG. */
int wss_png_write_rgba(const char *path, const uint32_t *rgba, int width, int height);

#ifdef __cplusplus
}
#endif

#endif /* WSS_RENDER_H */
