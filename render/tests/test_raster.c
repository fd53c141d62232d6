/* Rasterisation rules: coverage of single triangles against a brute-force
 * evaluation of the fill rule at every pixel centre, meshes that tile the
 * screen covered exactly once (no gaps, no double hits on shared edges, with
 * and without clipping), closed meshes from many views, and clipping that
 * keeps coverage. Each test runs for both profiles: the mobile one clips the
 * screen's sides in screen space, so its tiling and clipping views make no
 * clipper vertices except at the near plane. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../tools/check.h"
#include "internal.h"
#include "wss_codec.h"

static WssRenderProfile profile; /* the profile under test */

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint32_t next(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

/* A camera whose object x, y are pixel coordinates (y down) of a w x h image
 * spanning [x0, x0 + w) x [y0, y0 + h); z in [-1, 1] maps to depth. */
static void pixel_camera(WssCamera *c, float x0, float y0, int w, int h)
{
    memset(c, 0, sizeof *c);
    c->view[0] = c->view[5] = c->view[10] = c->view[15] = 1;
    c->proj[0] = 2.0f / w;
    c->proj[12] = -1.0f - 2.0f * x0 / w;
    c->proj[5] = -2.0f / h;
    c->proj[13] = 1.0f + 2.0f * y0 / h;
    c->proj[10] = -1.0f;
    c->proj[15] = 1.0f;
}

static WssRender *open_ctx(int w, int h, WssRenderCull cull, WssRenderShading sh)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = w;
    s.height = h;
    s.cull = cull;
    s.shading = sh;
    s.lighting = 0;
    s.profile = profile;
    WssRender *r = NULL;
    if (wss_render_open(&r, &s)) {
        fprintf(stderr, "cannot open a context\n");
        exit(1);
    }
    return r;
}

/* Independent statement of the rule: pixel (x, y) is covered when its centre
 * is strictly inside all three edges or on a top or left one (screen y down,
 * positions snapped to 1/16 pixel). */
static int covered(const int64_t X[3], const int64_t Y[3], int x, int y)
{
    int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0)
        return 0;
    int o[3] = { 0, 1, 2 };
    if (area < 0)
        o[1] = 2, o[2] = 1;
    int64_t px = 16 * x + 8, py = 16 * y + 8;
    for (int e = 0; e < 3; e++) {
        int64_t ax = X[o[e]], ay = Y[o[e]], bx = X[o[(e + 1) % 3]], by = Y[o[(e + 1) % 3]];
        int64_t E = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
        int top = by == ay && bx > ax, left = by < ay;
        if (E < 0 || (E == 0 && !top && !left))
            return 0;
    }
    return 1;
}

static void test_single_triangles(void)
{
    const int W = 64, H = 64;
    WssRender *r = open_ctx(W, H, WSS_CULL_NONE, WSS_SHADE_SMOOTH);
    uint16_t *hits = calloc((size_t)W * H, sizeof *hits);
    wss_render_debug_hits(r, hits);
    WssCamera cam;
    pixel_camera(&cam, 0, 0, W, H);
    int32_t tri[3] = { 0, 1, 2 };
    for (int t = 0; t < 3000; t++) {
        float pos[9];
        int64_t X[3], Y[3];
        for (int k = 0; k < 3; k++) {
            /* coarse positions in some triangles, to make pixel centres fall on edges */
            int coarse = t % 3 == 0;
            X[k] = coarse ? 8 * (next() % 129) : next() % (W * 16 + 1);
            Y[k] = coarse ? 8 * (next() % 129) : next() % (H * 16 + 1);
            pos[3 * k] = X[k] / 16.0f;
            pos[3 * k + 1] = Y[k] / 16.0f;
            pos[3 * k + 2] = 0.0f;
        }
        memset(hits, 0, (size_t)W * H * sizeof *hits);
        WssRenderMesh m = { .nv = 3, .nf = 1, .pos = pos, .tri = tri };
        WssRenderCounters k;
        wss_render_begin_frame(r);
        wss_render_draw(r, &m, NULL, &cam, &k);
        int64_t expect = 0;
        int bad = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int c = covered(X, Y, x, y);
                expect += c;
                bad += hits[y * W + x] != c;
            }
        CHECK(bad == 0, "triangle %d: %d pixels differ from the rule", t, bad);
        CHECK(k.P == expect, "triangle %d: P %lld, rule %lld", t, (long long)k.P,
              (long long)expect);
        CHECK(k.written == k.P, "triangle %d: written %lld of %lld", t, (long long)k.written,
              (long long)k.P);
    }
    free(hits);
    wss_render_close(r);
}

/* A jittered grid of (n+1) x (n+1) vertices over [lo, hi]^2 in the z = 0 plane. */
static void grid(int n, float lo, float hi, int jitter, float **pos, int32_t **tri,
                 int32_t *nv, int32_t *nf)
{
    *nv = (n + 1) * (n + 1);
    *nf = 2 * n * n;
    *pos = malloc((size_t)*nv * 3 * sizeof **pos);
    *tri = malloc((size_t)*nf * 3 * sizeof **tri);
    float step = (hi - lo) / n;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            float *p = *pos + 3 * (j * (n + 1) + i);
            float dx = 0, dy = 0;
            if (jitter && i > 0 && j > 0 && i < n && j < n) {
                dx = step * 0.35f * ((float)(next() % 2001) / 1000.0f - 1.0f);
                dy = step * 0.35f * ((float)(next() % 2001) / 1000.0f - 1.0f);
            }
            p[0] = lo + i * step + dx;
            p[1] = lo + j * step + dy;
            p[2] = 0.0f;
        }
    int32_t *t = *tri;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            int32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            int flip = (i + j) & 1;
            *t++ = a, *t++ = b, *t++ = flip ? c : d;
            if (flip)
                *t++ = b, *t++ = d, *t++ = c;
            else
                *t++ = a, *t++ = d, *t++ = c;
        }
}

/* A grid larger than the view, seen from many directions, tiles the screen. */
static void test_tiling(void)
{
    const int W = 160, H = 120;
    WssRender *r = open_ctx(W, H, WSS_CULL_NONE, WSS_SHADE_SMOOTH);
    uint16_t *hits = calloc((size_t)W * H, sizeof *hits);
    wss_render_debug_hits(r, hits);
    float *pos;
    int32_t *tri, nv, nf;
    grid(40, -10.0f, 10.0f, 1, &pos, &tri, &nv, &nf);
    WssRenderMesh m = { .nv = nv, .nf = nf, .pos = pos, .tri = tri };
    double lo[3] = { -0.5, -0.5, -1.0 }, hi[3] = { 0.5, 0.5, 1.0 }; /* far plane beyond the corners */
    for (int v = 0; v < 24; v++) {
        WssCamera cam;
        wss_camera_view(lo, hi, -25 + 10 * (v % 6), -30 + 20 * (v / 6), 0.7, W, H, &cam);
        memset(hits, 0, (size_t)W * H * sizeof *hits);
        WssRenderCounters k;
        wss_render_begin_frame(r);
        wss_render_draw(r, &m, NULL, &cam, &k);
        int64_t zero = 0, many = 0;
        for (int i = 0; i < W * H; i++) {
            zero += hits[i] == 0;
            many += hits[i] > 1;
        }
        int gx0 = W, gx1 = -1, gy0 = H, gy1 = -1;
        for (int i = 0; i < W * H; i++)
            if (!hits[i]) {
                int x = i % W, y = i / W;
                gx0 = x < gx0 ? x : gx0, gx1 = x > gx1 ? x : gx1;
                gy0 = y < gy0 ? y : gy0, gy1 = y > gy1 ? y : gy1;
            }
        if (zero)
            fprintf(stderr, "gaps in x %d..%d y %d..%d\n", gx0, gx1, gy0, gy1);
        CHECK(zero == 0 && many == 0, "view %d: %lld gaps, %lld double hits", v,
              (long long)zero, (long long)many);
        CHECK(k.P == (int64_t)W * H, "view %d: P %lld", v, (long long)k.P);
        if (profile == WSS_PROFILE_DESKTOP)
            CHECK(k.Vc > 0 && k.Fc > 0, "view %d: the grid was clipped", v);
        else /* only vertices behind the near plane (or the guard band) make Vc */
            CHECK(k.Vc == 0 || k.clipped > 0, "view %d: Vc %lld, clipped %lld", v,
                  (long long)k.Vc, (long long)k.clipped);
        CHECK(k.F + k.Fc == k.outside + k.culled + k.setup, "view %d: triangle balance", v);
    }
    free(pos), free(tri), free(hits);
    wss_render_close(r);
}

/* The near plane cuts a tilted plane: z_eye = y_eye - 1.2 in a frustum with
 * near 1, so the ray through a pixel centre with slope b = y / -z meets it
 * at distance s = 1.2 / (1 + b), in front of the near plane for b < 0.2.
 * Rows clearly below that are covered exactly once, rows clearly above not
 * at all, whatever the pipeline clips. */
static void test_near_tiling(void)
{
    const int W = 160, H = 120;
    WssRender *r = open_ctx(W, H, WSS_CULL_NONE, WSS_SHADE_SMOOTH);
    uint16_t *hits = calloc((size_t)W * H, sizeof *hits);
    wss_render_debug_hits(r, hits);
    float *pos;
    int32_t *tri, nv, nf;
    grid(40, -10.0f, 10.0f, 1, &pos, &tri, &nv, &nf);
    WssRenderMesh m = { .nv = nv, .nf = nf, .pos = pos, .tri = tri };
    WssCamera cam;
    memset(&cam, 0, sizeof cam);
    cam.view[0] = cam.view[5] = cam.view[10] = cam.view[15] = 1;
    wss_frustum(-1, 1, -0.75, 0.75, 1, 100, cam.proj);
    const float c = 0.70710678f;
    float model[16] = { 1, 0, 0, 0, 0, c, c, 0, 0, -c, c, 0, 0, 0, -1.2f, 1 };
    WssRenderCounters k;
    wss_render_begin_frame(r);
    wss_render_draw(r, &m, model, &cam, &k);
    int bad = 0, rows = 0;
    for (int y = 0; y < H; y++) {
        double b = 0.75 * (1.0 - 2.0 * (y + 0.5) / H);
        if (b > 0.19 && b < 0.21)
            continue; /* the rows where the near plane cuts */
        rows++;
        int want = b < 0.2;
        for (int x = 0; x < W; x++)
            bad += hits[y * W + x] != want;
    }
    CHECK(bad == 0 && rows > 100, "%d pixels hit wrongly in %d rows", bad, rows);
    CHECK(k.Vc > 0 && k.Fc > 0 && k.clipped > 0, "the near plane clipped (Vc %lld)",
          (long long)k.Vc);
    CHECK(k.F + k.Fc == k.outside + k.culled + k.setup, "triangle balance");
    free(pos), free(tri), free(hits);
    wss_render_close(r);
}

/* Clipping keeps coverage: a mesh half outside the view covers the pixels
 * that the whole mesh covers in a wider image (ortho views whose pixel grids
 * line up, positions chosen so that clipped vertices are exact). */
static void test_clip_coverage(void)
{
    const int H = 64;
    float *pos;
    int32_t *tri, nv, nf;
    grid(15, -60.0f, 60.0f, 0, &pos, &tri, &nv, &nf);
    for (int32_t i = 0; i < nv; i++)
        pos[3 * i + 1] = pos[3 * i + 1] * 0.875f + 32.0f; /* rows from -20.5 to 84.5 */
    WssRenderMesh m = { .nv = nv, .nf = nf, .pos = pos, .tri = tri };
    WssRender *big = open_ctx(128, H, WSS_CULL_NONE, WSS_SHADE_SMOOTH);
    WssRender *half = open_ctx(64, H, WSS_CULL_NONE, WSS_SHADE_SMOOTH);
    uint16_t *hb = calloc(128 * H, sizeof *hb), *hh = calloc(64 * H, sizeof *hh);
    wss_render_debug_hits(big, hb);
    wss_render_debug_hits(half, hh);
    WssCamera cb, ch;
    pixel_camera(&cb, -64, 0, 128, H);
    pixel_camera(&ch, 0, 0, 64, H);
    WssRenderCounters kb, kh;
    wss_render_begin_frame(big);
    wss_render_draw(big, &m, NULL, &cb, &kb);
    wss_render_begin_frame(half);
    wss_render_draw(half, &m, NULL, &ch, &kh);
    int diff = 0, cov = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < 64; x++) {
            diff += hh[y * 64 + x] != hb[y * 128 + 64 + x];
            cov += hh[y * 64 + x] == 1;
        }
    CHECK(diff == 0, "%d pixels differ between the clipped and the whole mesh", diff);
    if (profile == WSS_PROFILE_DESKTOP)
        CHECK(cov > 0 && kh.Vc > 0 && kh.clipped > 0, "the half view did clip (Vc %lld)",
              (long long)kh.Vc);
    else /* the sides are the rasteriser's: no clipper vertices, fewer rows and pixels */
        CHECK(cov > 0 && kh.Vc == 0 && kh.Fc == 0 && kh.clipped == 0 && kh.P < kb.P,
              "the half view was scissored (Vc %lld, P %lld of %lld)", (long long)kh.Vc,
              (long long)kh.P, (long long)kb.P);
    free(pos), free(tri), free(hb), free(hh);
    wss_render_close(big);
    wss_render_close(half);
}

/* A closed convex mesh from many views: with culling off each pixel is hit by
 * the front and the back layer once (only outline pixels once), with back
 * faces culled never twice. */
static void test_closed_mesh(void)
{
    WssMesh sh = { 0 };
    if (wss_shape_make(WSS_SHAPE_SPHERE, 5000, &sh)) {
        fprintf(stderr, "no sphere\n");
        failures++;
        return;
    }
    const int W = 200, H = 150;
    float *pos = malloc((size_t)sh.nv * 3 * sizeof *pos);
    for (int32_t i = 0; i < sh.nv * 3; i++)
        pos[i] = (float)sh.pos[i];
    double lo[3], hi[3];
    wss_mesh_bounds(&sh, lo, hi);
    WssRenderMesh m = { .nv = sh.nv, .nf = sh.nf, .pos = pos, .tri = sh.tri };
    uint16_t *hits = calloc((size_t)W * H, sizeof *hits);
    for (int pass = 0; pass < 2; pass++) {
        WssRender *r = open_ctx(W, H, pass ? WSS_CULL_BACK : WSS_CULL_NONE, WSS_SHADE_SMOOTH);
        wss_render_debug_hits(r, hits);
        for (int v = 0; v < 20; v++) {
            WssCamera cam;
            wss_camera_view(lo, hi, 37.0 * v, -80 + 8.3 * v, 0.9 + 0.05 * v, W, H, &cam);
            memset(hits, 0, (size_t)W * H * sizeof *hits);
            WssRenderCounters k;
            wss_render_begin_frame(r);
            wss_render_draw(r, &m, NULL, &cam, &k);
            int bad = 0, inside = 0;
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++) {
                    int h = hits[y * W + x];
                    inside += h > 0;
                    if (pass == 1) {
                        bad += h > 1;
                        continue;
                    }
                    if (h > 2)
                        bad++;
                    if (h == 1) {
                        /* must be on the outline: next to an uncovered pixel */
                        int edge = x == 0 || y == 0 || x == W - 1 || y == H - 1;
                        for (int d = 0; d < 4 && !edge; d++) {
                            int nx = x + (d == 0) - (d == 1), ny = y + (d == 2) - (d == 3);
                            edge = hits[ny * W + nx] == 0;
                        }
                        bad += !edge;
                    }
                }
            CHECK(bad == 0, "pass %d view %d: %d pixels hit wrongly", pass, v, bad);
            CHECK(inside > 100, "pass %d view %d: the sphere is in view (%d)", pass, v, inside);
        }
        wss_render_close(r);
    }
    free(hits), free(pos);
    wss_mesh_free(&sh);
}

int main(void)
{
    for (int p = 0; p < 2; p++) {
        profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        int before = failures;
        test_single_triangles();
        test_tiling();
        test_near_tiling();
        test_clip_coverage();
        test_closed_mesh();
        fprintf(stderr, "%s profile: %d failures\n", p ? "mobile" : "desktop", failures - before);
    }
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    return failures ? 1 : 0;
}
