/* The mobile profile against the desktop one on real meshes, same views and
 * lights: the pixels covered must agree (intersection over union >= 99%),
 * and with smooth shading the images too, since intensity lighting with a
 * white light and the default material is the desktop's full-colour
 * lighting (PSNR over the covered pixels >= 40 dB); flat shading (one
 * rounding of the colour less on desktop) and textured shading (the same
 * 128 x 128 texture, nearest) are held to 35 dB; meshes given without
 * normals and float positions (the mobile profile's normals are then its
 * own, in integers) to 40 dB. Skips without the meshes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "agreement.h"
#include "testdata.h"
#include "wss_codec.h"
#include "wss_render.h"

int main(void)
{
    const int W = 640, H = 480;
    const char *names[] = { "bunny00.off", "cow.off", "fandisk.off", "elephant.off", "knot1.off" };
    const char *views[] = { "30,20,1.5", "-120,-10,1.2", "200,60,2" };
    const char *shname[] = { "flat", "smooth", "texture" };
    const double min_psnr[] = { 35, 40, 35 };
    uint32_t *img = malloc((size_t)W * H * 4);
    WssRender *r[2] = { NULL, NULL };
    WssTexture tex;
    if (!img || wss_texture_checker(&tex, 128, 16, 0xffffffffu, 0xff3060c0u))
        return 1;
    int failures = 0, done = 0;
    double worst[3] = { INFINITY, INFINITY, INFINITY }, worst_iou = 1;
    for (int i = 0; i < 5; i++) {
        char path[4096], err[1024];
        if (wss_testdata_mesh(names[i], path, sizeof path)) {
            fprintf(stderr, "%s: not in the mesh cache\n", names[i]);
            continue;
        }
        WssMesh m = { 0 };
        if (wss_mesh_read(path, &m, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            failures++;
            continue;
        }
        size_t nv = (size_t)m.nv;
        float *pos = malloc(nv * 3 * sizeof *pos), *nrm = malloc(nv * 3 * sizeof *nrm);
        float *uv = malloc(nv * 2 * sizeof *uv);
        int32_t *xpos = malloc(nv * 3 * sizeof *xpos);
        for (size_t k = 0; k < nv * 3; k++)
            pos[k] = (float)m.pos[k];
        wss_render_vertex_normals(m.nv, pos, m.nf, m.tri, nrm);
        wss_render_planar_uv(m.nv, pos, uv);
        if (wss_render_to_fixed(m.nv, pos, xpos)) {
            fprintf(stderr, "%s: beyond 16.16\n", names[i]);
            failures++;
        }
        double lo[3], hi[3];
        wss_mesh_bounds(&m, lo, hi);
        for (int sh = 0; sh < 3; sh++) {
            for (int p = 0; p < 2; p++) {
                WssRenderSettings s;
                wss_render_default_settings(&s);
                s.width = W, s.height = H;
                s.profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
                s.shading = (WssRenderShading)sh;
                if (!r[p] && wss_render_open(&r[p], &s))
                    return 1;
                if (wss_render_configure(r[p], &s) || wss_render_set_texture(r[p], &tex))
                    return 1;
            }
            for (int v = 0; v < 3; v++) {
                double az, el, d;
                wss_camera_parse_view(views[v], &az, &el, &d);
                WssCamera cam;
                wss_camera_view(lo, hi, az, el, d, W, H, &cam);
                WssRenderMesh rm = { .nv = m.nv, .nf = m.nf, .pos = pos, .normal = nrm,
                                     .uv = sh == WSS_SHADE_TEXTURE ? uv : NULL, .tri = m.tri };
                WssRenderCounters k[2];
                wss_render_begin_frame(r[0]);
                int rc0 = wss_render_draw(r[0], &rm, NULL, &cam, &k[0]);
                memcpy(img, wss_render_color(r[0]), (size_t)W * H * 4);
                rm.xpos = xpos;
                wss_render_begin_frame(r[1]);
                int rc1 = wss_render_draw(r[1], &rm, NULL, &cam, &k[1]);
                if (rc0 || rc1) {
                    fprintf(stderr, "%s: draw failed (%d, %d)\n", names[i], rc0, rc1);
                    failures++;
                    continue;
                }
                Agreement g = compare(img, wss_render_color(r[1]), (size_t)W * H);
                int ok = g.iou >= 0.99 && g.psnr >= min_psnr[sh] && g.covered > 1000 &&
                         k[0].V == k[1].V && k[0].F == k[1].F;
                printf("%-13s %-8s view %-12s covered %7ld  IoU %.5f  PSNR %6.2f dB  "
                       "P %lld / %lld  %s\n",
                       names[i], shname[sh], views[v], g.covered, g.iou, g.psnr,
                       (long long)k[1].P, (long long)k[0].P, ok ? "ok" : "FAIL");
                failures += !ok;
                worst[sh] = g.psnr < worst[sh] ? g.psnr : worst[sh];
                worst_iou = g.iou < worst_iou ? g.iou : worst_iou;
                done++;
            }
        }
        /* without normals: the desktop computes them in float, the mobile
         * profile in integers from the 16.16 positions */
        {
            WssRenderSettings s;
            for (int p = 0; p < 2; p++) {
                wss_render_default_settings(&s);
                s.width = W, s.height = H;
                s.profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
                if (wss_render_configure(r[p], &s))
                    return 1;
            }
            WssCamera cam;
            wss_camera_view(lo, hi, 30, 20, 1.5, W, H, &cam);
            WssRenderMesh rm = { .nv = m.nv, .nf = m.nf, .pos = pos, .tri = m.tri };
            wss_render_begin_frame(r[0]);
            int rc0 = wss_render_draw(r[0], &rm, NULL, &cam, NULL);
            memcpy(img, wss_render_color(r[0]), (size_t)W * H * 4);
            rm.xpos = xpos;
            rm.pos = NULL; /* nothing float left */
            wss_render_begin_frame(r[1]);
            int rc1 = wss_render_draw(r[1], &rm, NULL, &cam, NULL);
            Agreement g = compare(img, wss_render_color(r[1]), (size_t)W * H);
            int ok = !rc0 && !rc1 && g.iou >= 0.99 && g.psnr >= 40;
            printf("%-13s smooth, no normals, 16.16 positions only: IoU %.5f  PSNR %6.2f dB  %s\n",
                   names[i], g.iou, g.psnr, ok ? "ok" : "FAIL");
            failures += !ok;
        }
        free(pos), free(nrm), free(uv), free(xpos);
        wss_mesh_free(&m);
    }
    wss_render_close(r[0]);
    wss_render_close(r[1]);
    wss_texture_free(&tex);
    free(img);
    if (!done) {
        fprintf(stderr, "no real meshes: skipped\n");
        return WSS_TEST_SKIP;
    }
    printf("worst: IoU %.5f, PSNR flat %.2f, smooth %.2f, texture %.2f dB\n", worst_iou,
           worst[0], worst[1], worst[2]);
    return failures ? 1 : 0;
}
