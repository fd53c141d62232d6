/* Agreement with Mesa: the same meshes, view and lighting convention drawn
 * through OSMesa (llvmpipe) and through our desktop pipeline must cover the
 * same pixels (intersection over union >= 99.5%) and give the same image
 * (PSNR >= 35 dB over the covered pixels) with smooth shading. Skips when
 * OSMesa or the real meshes are missing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "agreement.h"
#include "mesa_ref.h"
#include "testdata.h"
#include "wss_codec.h"

int main(void)
{
    const int W = 640, H = 480;
    WssMesaRef *mesa = wss_mesa_open("llvmpipe", W, H);
    if (!mesa) {
        fprintf(stderr, "OSMesa is not available: skipped\n");
        return WSS_TEST_SKIP;
    }
    const char *names[] = { "bunny00.off", "cow.off", "fandisk.off", "elephant.off" };
    const char *views[] = { "30,20,1.5", "-120,-10,1.2", "200,60,2" };
    uint32_t *ours = malloc((size_t)W * H * 4), *ref = malloc((size_t)W * H * 4);
    int failures = 0, done = 0;
    WssRenderSettings s;
    wss_render_default_settings(&s);
    WssRender *r = NULL;
    if (wss_render_open(&r, &s))
        return 1;
    for (int i = 0; i < 4; i++) {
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
        float *pos = malloc((size_t)m.nv * 3 * sizeof *pos);
        float *nrm = malloc((size_t)m.nv * 3 * sizeof *nrm);
        for (int32_t k = 0; k < m.nv * 3; k++)
            pos[k] = (float)m.pos[k];
        wss_render_vertex_normals(m.nv, pos, m.nf, m.tri, nrm);
        WssRenderMesh rm = { .nv = m.nv, .nf = m.nf, .pos = pos, .normal = nrm, .tri = m.tri };
        double lo[3], hi[3];
        wss_mesh_bounds(&m, lo, hi);
        for (int v = 0; v < 3; v++) {
            double az, el, d;
            wss_camera_parse_view(views[v], &az, &el, &d);
            WssCamera cam;
            wss_camera_view(lo, hi, az, el, d, W, H, &cam);
            wss_render_begin_frame(r);
            wss_render_draw(r, &rm, NULL, &cam, NULL);
            memcpy(ours, wss_render_color(r), (size_t)W * H * 4);
            if (wss_mesa_draw(mesa, &rm, &cam, ref) < 0) {
                fprintf(stderr, "%s: OSMesa failed\n", names[i]);
                failures++;
                continue;
            }
            Agreement g = compare(ours, ref, (size_t)W * H);
            int ok = g.iou >= 0.995 && g.psnr >= 35 && g.covered > 1000;
            printf("%-14s view %-12s covered %7ld  coverage IoU %.5f  PSNR %6.2f dB  %s\n",
                   names[i], views[v], g.covered, g.iou, g.psnr, ok ? "ok" : "FAIL");
            failures += !ok;
            done++;
        }
        free(pos), free(nrm);
        wss_mesh_free(&m);
    }
    wss_render_close(r);
    wss_mesa_close(mesa);
    free(ours), free(ref);
    if (!done) {
        fprintf(stderr, "no real meshes: skipped\n");
        return WSS_TEST_SKIP;
    }
    return failures ? 1 : 0;
}
