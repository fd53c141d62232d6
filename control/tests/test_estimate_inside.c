/* The base-mesh estimator on triangles whose corners lie exactly on the view
 * volume's planes and the image's border: with identity view and projection
 * matrices the clip coordinates are the object's (w = 1), a corner at x = -1
 * or 1 maps to sub-pixel 0 or 16 W, and a triangle over half the image has
 * exactly W H / 2 pixels of area. Such corners are inside (the clipper's
 * tests are strict: -w <= x <= w is kept), so the triangle takes the wholly
 * inside path and its integer-area shortcut (control/estimate.c,
 * inside_area), whose counts must be the exact ones: P = W H / 2, S = 2^L H
 * (rows of the base triangle times 2^L), no clipping, nothing culled. A
 * corner a hair beyond a plane takes the clipper's path, whose area must
 * stay within a pixel row of it; the other winding is culled. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "wss_control.h"
#include "wss_render.h"

static int failures;

#define CHECK(c, ...)                                                          \
    do {                                                                       \
        if (!(c)) {                                                            \
            fprintf(stderr, "FAIL line %d: ", __LINE__);                       \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
            failures++;                                                        \
        }                                                                      \
    } while (0)

static void identity(float m[16])
{
    memset(m, 0, 16 * sizeof *m);
    m[0] = m[5] = m[10] = m[15] = 1.0f;
}

/* Estimate of the triangles pos (nf of them, corners 3i..3i+2) at level L. */
static WssWorkload estimate(const float *pos, int nf, int L, const WssRenderSettings *s)
{
    WssCamera cam;
    identity(cam.view), identity(cam.proj);
    cam.znear = 1.0f, cam.zfar = 3.0f;
    int32_t tri[3 * 4];
    for (int i = 0; i < 3 * nf; i++)
        tri[i] = i;
    WssEstimateObject o = { 0 };
    o.nv = 3 * nf, o.nf = nf, o.pos = pos, o.tri = tri, o.levels = L;
    o.mode = WSS_MODE_SMOOTH;
    WssEstimator *e = NULL;
    WssWorkload w;
    memset(&w, 0, sizeof w);
    if (wss_estimator_open(&e) || wss_estimate(e, WSS_EST_BASE, &o, &cam, s, &w)) {
        fprintf(stderr, "FAIL: the estimate failed\n");
        failures++;
    }
    wss_estimator_close(e);
    return w;
}

int main(void)
{
    WssRenderSettings s;
    wss_render_default_settings(&s);
    for (int prof = 0; prof < 2; prof++)
    for (int zi = 0; zi < 3; zi++)
    for (int L = 1; L <= 3; L++) {
        s.profile = prof ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        s.cull = WSS_CULL_BACK;
        const double W = s.width, H = s.height, n = (double)(1 << L);
        const float z = zi == 0 ? 0.0f : zi == 1 ? -1.0f : 1.0f; /* on the near, far plane */
        /* the image's lower-left half, clockwise on screen (y down): kept */
        const float half[9] = { -1, -1, z, 1, -1, z, -1, 1, z };
        WssWorkload w = estimate(half, 1, L, &s);
        CHECK(w.P == W * H / 2, "P %.17g, want %g (profile %d, z %g, L %d)", w.P, W * H / 2,
              prof, z, L);
        CHECK(w.S == n * H, "S %.17g, want %g", w.S, n * H);
        CHECK(w.Vc == 0 && w.Fc == 0 && w.pclipped == 0, "clipped: Vc %g Fc %g pclipped %g",
              w.Vc, w.Fc, w.pclipped);
        CHECK(w.pculled == 0 && !w.rejected, "pculled %g, rejected %d", w.pculled, w.rejected);
        /* both halves: the whole image */
        const float both[18] = { -1, -1, z, 1, -1, z, -1, 1, z, 1, 1, z, -1, 1, z, 1, -1, z };
        w = estimate(both, 2, L, &s);
        CHECK(w.P == W * H, "both halves: P %.17g, want %g", w.P, W * H);
        CHECK(w.S == 2 * n * H, "both halves: S %.17g, want %g", w.S, 2 * n * H);
        /* the other winding: culled */
        const float back[9] = { -1, -1, z, -1, 1, z, 1, -1, z };
        w = estimate(back, 1, L, &s);
        CHECK(w.P == 0 && w.S == 0 && w.pculled == 1, "culled: P %g S %g pculled %g", w.P, w.S,
              w.pculled);
        /* a corner a hair beyond the right plane: the clipper's path */
        const float over = 1.0f + 0x1p-12f;
        const float cut[9] = { -1, -1, z, over, -1, z, -1, 1, z };
        w = estimate(cut, 1, L, &s);
        if (!prof) /* desktop clips the sides in clip space */
            CHECK(w.Vc > 0 && w.pclipped > 0, "cut: Vc %g pclipped %g", w.Vc, w.pclipped);
        CHECK(fabs(w.P - W * H / 2) <= H, "cut: P %.17g, want %g within a pixel column", w.P,
              W * H / 2);
    }
    if (failures)
        fprintf(stderr, "%d failures\n", failures);
    else
        printf("estimate-inside: all passed\n");
    return failures != 0;
}
