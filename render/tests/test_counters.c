/* Exact counters on scenes small enough to count by hand: a full-screen quad,
 * a triangle with one vertex outside (clipped into a quadrilateral), one
 * wholly outside (with and without object rejection), culling of both faces,
 * lights evaluated per lit vertex, texels per written pixel, occlusion; for
 * both profiles, with the mobile profile's designed differences: it clips
 * only the near plane (and the guard band), so the screen's sides change S
 * and P but never clipped, lit, Vc or Fc. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static int failures;
#define EQ(a, b)                                                                      \
    do {                                                                              \
        long long a_ = (long long)(a), b_ = (long long)(b);                          \
        if (a_ != b_) {                                                               \
            fprintf(stderr, "%s:%d: %s = %lld, expected %lld\n", __FILE__, __LINE__, #a, \
                    a_, b_);                                                          \
            failures++;                                                               \
        }                                                                             \
    } while (0)

/* Object x, y are pixel coordinates of a w x h image (y down), z = 0 on screen. */
static void pixel_camera(WssCamera *c, int w, int h)
{
    memset(c, 0, sizeof *c);
    c->view[0] = c->view[5] = c->view[10] = c->view[15] = 1;
    c->proj[0] = 2.0f / w;
    c->proj[12] = -1.0f;
    c->proj[5] = -2.0f / h;
    c->proj[13] = 1.0f;
    c->proj[10] = -1.0f;
    c->proj[15] = 1.0f;
}

static WssRenderProfile profile;

/* Draws with the camera cam, or the pixel camera when cam is NULL. */
static WssRenderCounters draw_cam(WssRenderSettings *s, const float *pos, int32_t nv,
                                  const int32_t *tri, int32_t nf, const float *uv,
                                  const WssCamera *cam_in)
{
    WssRender *r = NULL;
    WssRenderCounters k;
    memset(&k, 0, sizeof k);
    if (wss_render_open(&r, s)) {
        failures++;
        return k;
    }
    if (s->shading == WSS_SHADE_TEXTURE) {
        WssTexture t;
        wss_texture_checker(&t, 64, 8, 0xffffffffu, 0xff000000u);
        wss_render_set_texture(r, &t);
        wss_texture_free(&t);
    }
    WssCamera cam;
    if (cam_in)
        cam = *cam_in;
    else
        pixel_camera(&cam, s->width, s->height);
    float *nrm = malloc((size_t)nv * 3 * sizeof *nrm);
    for (int32_t i = 0; i < nv; i++)
        nrm[3 * i] = 0, nrm[3 * i + 1] = 0, nrm[3 * i + 2] = 1;
    WssRenderMesh m = { .nv = nv, .nf = nf, .pos = pos, .normal = nrm, .uv = uv, .tri = tri };
    wss_render_begin_frame(r);
    wss_render_draw(r, &m, NULL, &cam, NULL);
    wss_render_end_frame(r, &k);
    free(nrm);
    wss_render_close(r);
    if (!k.rejected) {
        EQ(k.F + k.Fc, k.outside + k.culled + k.setup);
        EQ(k.lit, k.V - k.clipped);
        /* set-up triangles: some stop at the box test, some cover no centre */
        if (k.raster > k.setup || k.drawn > k.raster || k.spans_drawn > k.S ||
            k.spans_drawn < k.drawn || k.P < k.spans_drawn) {
            fprintf(stderr, "raster %lld drawn %lld spans_drawn %lld out of order\n",
                    (long long)k.raster, (long long)k.drawn, (long long)k.spans_drawn);
            failures++;
        }
    }
    return k;
}

static WssRenderCounters draw(WssRenderSettings *s, const float *pos, int32_t nv,
                              const int32_t *tri, int32_t nf, const float *uv)
{
    return draw_cam(s, pos, nv, tri, nf, uv, NULL);
}

static void base(WssRenderSettings *s)
{
    wss_render_default_settings(s);
    s->width = 32;
    s->height = 16;
    s->cull = WSS_CULL_NONE;
    s->profile = profile;
}

/* Perspective: eye at the origin looking down -z, glFrustum(-1, 1, -1, 1, 1, 10). */
static void near_plane_scenes(int mob)
{
    WssRenderSettings s;
    base(&s);
    WssCamera cam;
    memset(&cam, 0, sizeof cam);
    cam.view[0] = cam.view[5] = cam.view[10] = cam.view[15] = 1;
    wss_frustum(-1, 1, -1, 1, 1, 10, cam.proj);
    cam.znear = 1, cam.zfar = 10;
    const int32_t t1[] = { 0, 1, 2 };
    /* one vertex behind the near plane (z = 0.5), the others well inside: the
     * near plane cuts edges 1-2 and 2-0 at z = -1, inside the sides, so both
     * profiles make a quadrilateral: two new vertices, one more triangle */
    const float a[] = { 0, 0, -2, 0.5f, 0.5f, -3, 0, 0.2f, 0.5f };
    WssRenderCounters k = draw_cam(&s, a, 3, t1, 1, NULL, &cam);
    EQ(k.clipped, 1); EQ(k.lit, 2); EQ(k.lit_clip, 1); EQ(k.Vc, 2); EQ(k.Fc, 1);
    EQ(k.setup, 2); EQ(k.outside, 0);
    int64_t P_a = k.P;
    /* the same with vertex 1 beyond the right plane (x / w = 1.5): the
     * desktop clips the quadrilateral again (the cut of edge 1-2 at x/w = 1.8
     * is dropped, two cuts on the right plane are made: Vc 3), the mobile
     * profile keeps its near-plane quadrilateral and scissors it */
    const float b[] = { -0.5f, 0, -2, 3, 0, -2, 0, 0.5f, 0.5f };
    k = draw_cam(&s, b, 3, t1, 1, NULL, &cam);
    EQ(k.lit_clip, mob ? 1 : 2); EQ(k.clipped, mob ? 1 : 2); EQ(k.lit, mob ? 2 : 1);
    EQ(k.Vc, mob ? 2 : 3); EQ(k.Fc, 1); EQ(k.setup, 2);
    /* the two profiles cover the same pixels: the drawn area is the same */
    static int64_t P_b[2], S_b[2];
    P_b[mob] = k.P, S_b[mob] = k.S;
    if (mob) {
        EQ(P_b[1], P_b[0]);
        if (S_b[1] > S_b[0])
            EQ(S_b[1], S_b[0]);
    }
    /* wholly behind the near plane */
    const float c[] = { 0, 0, 0.5f, 1, 0, 0.5f, 0, 1, 0.5f };
    s.object_rejection = 0;
    k = draw_cam(&s, c, 3, t1, 1, NULL, &cam);
    EQ(k.clipped, 3); EQ(k.lit, 0); EQ(k.outside, 1); EQ(k.Vc, 0); EQ(k.setup, 0);
    static int64_t P_a2[2];
    P_a2[mob] = P_a;
    if (mob)
        EQ(P_a2[1], P_a2[0]);
}

/* Beyond the guard band (x / w > 256) the mobile profile clips like the
 * near plane's; the desktop clips the same edge at its right plane. Both make
 * a quadrilateral from one triangle and cover the same pixels. */
static void guard_band_scenes(int mob)
{
    WssRenderSettings s;
    base(&s);
    const int32_t t1[] = { 0, 1, 2 };
    const float a[] = { 0, 0, 0, 8, 16, 0, 5000, 8, 0 }; /* x / w of vertex 2: 311.5 */
    WssRenderCounters k = draw(&s, a, 3, t1, 1, NULL);
    EQ(k.clipped, 1); EQ(k.lit, 2); EQ(k.lit_clip, 1); EQ(k.Vc, 2); EQ(k.Fc, 1);
    EQ(k.setup, 2); EQ(k.outside, 0);
    static int64_t P[2];
    P[mob] = k.P;
    if (mob)
        EQ(P[1], P[0]);
    /* within the guard band (x / w = 200): the mobile profile draws it whole */
    const float b[] = { 0, 0, 0, 8, 16, 0, 3216, 8, 0 };
    k = draw(&s, b, 3, t1, 1, NULL);
    EQ(k.clipped, mob ? 0 : 1); EQ(k.Vc, mob ? 0 : 2); EQ(k.Fc, mob ? 0 : 1);
    EQ(k.setup, mob ? 1 : 2); EQ(k.S, mob ? 16 : 32);
    /* beyond the far plane (window depth 1.25) on every vertex: outside */
    const float c[] = { 0, 0, -1.5f, 8, 16, -1.5f, 16, 8, -1.5f };
    s.object_rejection = 0;
    k = draw(&s, c, 3, t1, 1, NULL);
    EQ(k.outside, 1); EQ(k.setup, 0); EQ(k.P, 0);
}

/* Mobile textures: up to 128 texels a side, larger ones refused. */
static void texture_limits(void)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.profile = WSS_PROFILE_MOBILE;
    WssRender *r = NULL;
    if (wss_render_open(&r, &s)) {
        failures++;
        return;
    }
    WssTexture t;
    wss_texture_checker(&t, 128, 8, 0xffffffffu, 0xff000000u);
    EQ(wss_render_set_texture(r, &t), 0);
    wss_texture_free(&t);
    wss_texture_checker(&t, 256, 8, 0xffffffffu, 0xff000000u);
    EQ(wss_render_set_texture(r, &t), WSS_ERR_LIMIT);
    /* set on the desktop, then the switch to mobile is refused */
    s.profile = WSS_PROFILE_DESKTOP;
    EQ(wss_render_configure(r, &s), 0);
    EQ(wss_render_set_texture(r, &t), 0);
    s.profile = WSS_PROFILE_MOBILE;
    EQ(wss_render_configure(r, &s), WSS_ERR_LIMIT);
    EQ(wss_render_settings(r)->profile, WSS_PROFILE_DESKTOP);
    wss_texture_free(&t);
    wss_render_close(r);
}


static void scenes(void)
{
    int mob = profile == WSS_PROFILE_MOBILE;
    WssRenderSettings s;
    /* full-screen quad: every row visited by both triangles, every pixel once */
    const float quad[] = { 0, 0, 0, 32, 0, 0, 32, 16, 0, 0, 16, 0 };
    const int32_t qt[] = { 0, 1, 3, 1, 2, 3 };
    const float quv[] = { 0, 0, 1, 0, 1, 1, 0, 1 };
    base(&s);
    WssRenderCounters k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.V, 4); EQ(k.F, 2); EQ(k.clipped, 0); EQ(k.lit, 4); EQ(k.lit_clip, 0);
    EQ(k.Vc, 0); EQ(k.Fc, 0); EQ(k.culled, 0); EQ(k.setup, 2);
    EQ(k.S, 2 * 16); EQ(k.P, 32 * 16); EQ(k.written, 32 * 16); EQ(k.texels, 0);
    EQ(k.light_evals, 4);
    EQ(k.raster, 2); EQ(k.drawn, 2); EQ(k.spans_drawn, 2 * 16); EQ(k.box_small, 0);

    /* triangles that cost set-up only: no pixel-centre row (raster 0, S 0); a
     * row but no column (S 1); a sliver along the diagonal whose 3 x 3 box
     * holds centres that it misses (raster 1, S 3, nothing drawn) */
    const float tiny[] = { 0.6f, 0.6f, 0, 0.9f, 0.6f, 0, 0.6f, 0.9f, 0,
                           0.6f, 0.2f, 0, 0.9f, 0.2f, 0, 0.6f, 0.9f, 0,
                           0.2f, 0.0f, 0, 2.8f, 2.6f, 0, 0.3f, 0.0f, 0 };
    const int32_t tt3[] = { 0, 1, 2, 3, 4, 5, 6, 7, 8 };
    base(&s);
    k = draw(&s, tiny, 9, tt3, 3, NULL);
    EQ(k.setup, 3); EQ(k.raster, 1); EQ(k.drawn, 0); EQ(k.S, 4); EQ(k.spans_drawn, 0);
    EQ(k.P, 0); EQ(k.box_small, mob ? 9 : 0);

    /* back and front culling: in this y-down view the quad's triangles are
     * clockwise as OpenGL sees them, i.e. back faces */
    base(&s);
    s.cull = WSS_CULL_BACK;
    k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.culled, 2); EQ(k.P, 0); EQ(k.lit, 4);
    s.cull = WSS_CULL_FRONT;
    k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.culled, 0); EQ(k.P, 32 * 16);
    s.cull = WSS_CULL_BOTH;
    k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.culled, 2); EQ(k.setup, 0); EQ(k.S, 0); EQ(k.P, 0); EQ(k.lit, 4);
    EQ(k.light_evals, 4);

    /* lighting on with zero lights, and with three */
    base(&s);
    s.lights[0].enabled = 0;
    k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.lit, 4); EQ(k.light_evals, 0); EQ(k.light_hits, 0);
    s.lights[0].enabled = s.lights[3].enabled = s.lights[5].enabled = 1;
    s.lights[3].type = WSS_LIGHT_POINT;
    s.lights[3].position[2] = -5.0f; /* behind the quad: no diffuse contribution */
    k = draw(&s, quad, 4, qt, 2, NULL);
    EQ(k.light_evals, 12); EQ(k.light_hits, 8);

    /* one vertex beyond the left plane: a quadrilateral, two new vertices,
     * the outside vertex lit for interpolation only */
    const float tri1[] = { -8, 0, 0, 16, 8, 0, 8, 16, 0 };
    const int32_t t1[] = { 0, 1, 2 };
    base(&s);
    k = draw(&s, tri1, 3, t1, 1, NULL);
    if (!mob) {
        EQ(k.clipped, 1); EQ(k.lit, 2); EQ(k.lit_clip, 1); EQ(k.Vc, 2); EQ(k.Fc, 1);
        EQ(k.setup, 2); EQ(k.outside, 0);
    } else { /* mobile: one triangle scissored, rows 0..15 once */
        EQ(k.clipped, 0); EQ(k.lit, 3); EQ(k.lit_clip, 0); EQ(k.Vc, 0); EQ(k.Fc, 0);
        EQ(k.setup, 1); EQ(k.outside, 0); EQ(k.S, 16);
    }
    /* the triangle (-8,0) (16,8) (8,16) on the screen's x >= 0: the pixel
     * centres inside it, row by row from the edge equations, are
     * 0 0 0 2 5 8 11 14 15 13 11 9 7 5 3 1 */
    EQ(k.P, 104);
    if (mob) { /* one triangle, 13 rows with pixels */
        EQ(k.raster, 1); EQ(k.drawn, 1); EQ(k.spans_drawn, 13);
    }

    /* two vertices beyond the left plane: still a triangle */
    const float tri2[] = { -8, 0, 0, 16, 8, 0, -8, 16, 0 };
    k = draw(&s, tri2, 3, t1, 1, NULL);
    if (!mob) {
        EQ(k.clipped, 2); EQ(k.lit, 1); EQ(k.lit_clip, 2); EQ(k.Vc, 2); EQ(k.Fc, 0);
        EQ(k.setup, 1);
    } else {
        EQ(k.clipped, 0); EQ(k.lit, 3); EQ(k.lit_clip, 0); EQ(k.Vc, 0); EQ(k.Fc, 0);
        EQ(k.setup, 1); EQ(k.S, 16);
    }

    /* a corner cut by the left and the top planes: a pentagon */
    const float tri3[] = { -8, 6, 0, 16, -8, 0, 16, 12, 0 };
    k = draw(&s, tri3, 3, t1, 1, NULL);
    if (!mob) {
        EQ(k.clipped, 2); EQ(k.Vc, 4); EQ(k.Fc, 2); EQ(k.setup, 3);
    } else {
        EQ(k.clipped, 0); EQ(k.Vc, 0); EQ(k.Fc, 0); EQ(k.setup, 1); EQ(k.S, 12);
    }

    /* wholly outside: rejected as an object, or per triangle without rejection */
    const float out[] = { -30, 0, 0, -20, 0, 0, -25, 10, 0 };
    base(&s);
    k = draw(&s, out, 3, t1, 1, NULL);
    EQ(k.rejected, 1); EQ(k.V, 3); EQ(k.F, 1); EQ(k.clipped, 0); EQ(k.lit, 0);
    s.object_rejection = 0;
    k = draw(&s, out, 3, t1, 1, NULL);
    /* mobile: inside the guard band, so lit and projected, then rejected by its codes */
    EQ(k.rejected, 0); EQ(k.clipped, mob ? 0 : 3); EQ(k.lit, mob ? 3 : 0); EQ(k.outside, 1);
    EQ(k.Vc, 0);

    /* textured quad: one texel per written pixel (nearest), four (bilinear) */
    base(&s);
    s.shading = WSS_SHADE_TEXTURE;
    k = draw(&s, quad, 4, qt, 2, quv);
    EQ(k.P, 512); EQ(k.texels, 512);
    s.tex_bilinear = 1;
    k = draw(&s, quad, 4, qt, 2, quv);
    EQ(k.texels, mob ? 512 : 4 * 512); /* mobile: nearest only */

    /* occlusion: a second quad behind the first reaches the depth test and
     * loses; drawn the other way round both write */
    const float two[] = { 0, 0, 0.5f, 32, 0, 0.5f, 32, 16, 0.5f, 0, 16, 0.5f,
                          0, 0, -0.5f, 32, 0, -0.5f, 32, 16, -0.5f, 0, 16, -0.5f };
    const int32_t tt[] = { 0, 1, 3, 1, 2, 3, 4, 5, 7, 5, 6, 7 };
    base(&s);
    k = draw(&s, two, 8, tt, 4, NULL);
    /* proj[10] = -1: object z 0.5 is nearer (depth 0.25) than z -0.5 (0.75) */
    EQ(k.P, 2 * 512); EQ(k.written, 512);
    const int32_t tt2[] = { 4, 5, 7, 5, 6, 7, 0, 1, 3, 1, 2, 3 };
    k = draw(&s, two, 8, tt2, 4, NULL);
    EQ(k.P, 2 * 512); EQ(k.written, 2 * 512);

    near_plane_scenes(mob);
    guard_band_scenes(mob);
}

int main(void)
{
    for (int p = 0; p < 2; p++) {
        profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        int before = failures;
        scenes();
        fprintf(stderr, "%s profile: %d failures\n", p ? "mobile" : "desktop", failures - before);
    }
    texture_limits();
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
