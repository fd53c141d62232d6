/* Recounts a wss-play run: draws every frame of the run's CSV again at the
 * levels it chose (the renderer's counters are deterministic, its time is
 * not needed) and prints each drawn object's workload as the model takes it
 * (wss_workload_from_counters), so that a rendering-time model can be
 * replayed offline on a run's measured times (control/bench/replay.py):
 * model variants are then compared on the same measured frames, without a
 * machine's run-to-run spread. The scene's objects load as wss-play loads
 * them (tools/play_objects.c, the same stream cache); uniform levels only.
 * Usage: bench_recount SCENE desktop|mobile RUN.csv > RUN.rc
 * One line per frame: the frame number, then per drawn object
 * rejected:mode:V:F:Vc:Fc:pclipped:pculled:S:P:L:pshaded:Fd:Sd:light_fast:raster:written:texels. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "play_objects.h"
#include "testdata.h"
#include "wss_player.h"

/* The scene's render settings per object, as wss-play makes them. */
static void object_settings(const WssScene *sc, WssRenderProfile prof, int i,
                            WssRenderSettings *s)
{
    wss_render_default_settings(s);
    s->width = sc->width, s->height = sc->height, s->profile = prof;
    s->shading = sc->shading;
    if (sc->nlights > 0) {
        for (int j = 0; j < WSS_RENDER_MAX_LIGHTS; j++)
            s->lights[j].enabled = 0;
        for (int j = 0; j < sc->nlights; j++) {
            WssLight l = s->lights[j];
            l.enabled = 1;
            l.type = sc->lights[j].type;
            memcpy(l.position, sc->lights[j].position, sizeof l.position);
            memcpy(l.diffuse, sc->lights[j].diffuse, sizeof l.diffuse);
            memcpy(l.specular, sc->lights[j].specular, sizeof l.specular);
            s->lights[j] = l;
        }
    }
    if (sc->obj[i].textured)
        s->shading = WSS_SHADE_TEXTURE;
    else if (s->shading == WSS_SHADE_TEXTURE)
        s->shading = WSS_SHADE_SMOOTH;
    memcpy(s->material.diffuse, sc->obj[i].color, sizeof sc->obj[i].color);
}

int main(int argc, char **argv)
{
    if (argc != 4 || (strcmp(argv[2], "desktop") && strcmp(argv[2], "mobile"))) {
        fprintf(stderr, "usage: bench_recount SCENE desktop|mobile RUN.csv\n");
        return 2;
    }
    WssRenderProfile prof = !strcmp(argv[2], "mobile") ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
    static WssScene sc;
    char err[1200], mesh_dir[4096];
    int have = wss_testdata_dir(mesh_dir, sizeof mesh_dir) == 0;
    if (wss_scene_read(argv[1], have ? mesh_dir : NULL, &sc, err, sizeof err)) {
        fprintf(stderr, "bench_recount: %s\n", err);
        return 1;
    }
    int n = sc.nobj;
    PlayObject *obj = calloc((size_t)n, sizeof *obj);
    WssRenderSettings *os = calloc((size_t)n, sizeof *os);
    int *lv = calloc((size_t)n, sizeof *lv);
    FILE *f = fopen(argv[3], "r");
    if (!obj || !os || !lv || !f) {
        fprintf(stderr, "bench_recount: %s: cannot open (or out of memory)\n", argv[3]);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        if (play_object_load(&sc.obj[i], prof, 0, stderr, &obj[i], err, sizeof err)) {
            fprintf(stderr, "bench_recount: %s: %s\n", sc.name, err);
            return 1;
        }
        const float *b = obj[i].lv[0].bounds;
        double lo[3] = { b[0], b[1], b[2] }, hi[3] = { b[3], b[4], b[5] };
        wss_scene_object_fit(&sc.obj[i], lo, hi);
        object_settings(&sc, prof, i, &os[i]);
    }
    WssRender *r = NULL;
    if (wss_render_open(&r, &os[0]))
        return 1;
    static char line[1 << 16];
    if (!fgets(line, sizeof line, f) || strncmp(line, "frame,", 6)) {
        fprintf(stderr, "bench_recount: %s: not a wss-play CSV\n", argv[3]);
        return 1;
    }
    int rc = 0;
    while (!rc && fgets(line, sizeof line, f)) {
        int frame = atoi(line);
        char *p = line;
        for (int c = 0; c < 7 && p; c++) /* the level column is the eighth */
            p = strchr(p, ',') ? strchr(p, ',') + 1 : NULL;
        if (!p) {
            fprintf(stderr, "bench_recount: %s: frame %d: no level column\n", argv[3], frame);
            return 1;
        }
        for (int i = 0; i < n; i++) {
            lv[i] = (int)strtol(p, &p, 10);
            if (lv[i] > obj[i].levels) {
                fprintf(stderr, "bench_recount: %s: frame %d: level %d beyond %d\n", argv[3],
                        frame, lv[i], obj[i].levels);
                return 1;
            }
            if (*p == '|')
                p++;
        }
        WssCamera cam;
        wss_scene_camera(&sc, frame, &cam);
        printf("%d", frame);
        wss_render_begin_frame(r);
        for (int i = 0; i < n && !rc; i++) {
            if (lv[i] < 0 || !wss_scene_object_present(&sc.obj[i], frame))
                continue;
            float model[16];
            wss_scene_object_model(&sc.obj[i], frame, model);
            rc = wss_render_configure(r, &os[i]);
            if (!rc && sc.obj[i].textured)
                rc = wss_render_set_texture(r, &obj[i].tex);
            WssRenderCounters k;
            if (!rc)
                rc = wss_render_draw(r, &obj[i].lv[lv[i]].m, model, &cam, &k);
            if (rc)
                break;
            WssWorkload w;
            wss_workload_from_counters(&k, &os[i], &w);
            printf(" %d:%d:%.0f:%.0f:%.0f:%.0f:%.9g:%.9g:%.0f:%.0f:%.0f:%.9g:%.0f:%.0f:%.9g"
                   ":%lld:%lld:%lld",
                   w.rejected, (int)w.mode, w.V, w.F, w.Vc, w.Fc, w.pclipped, w.pculled, w.S, w.P,
                   w.L, w.pshaded, w.Fd, w.Sd, w.light_fast, (long long)k.raster,
                   (long long)k.written, (long long)k.texels);
        }
        wss_render_end_frame(r, NULL);
        printf("\n");
    }
    if (rc)
        fprintf(stderr, "bench_recount: %s: %s\n", argv[3], wss_render_strerror(rc));
    fclose(f);
    wss_render_close(r);
    for (int i = 0; i < n; i++)
        play_object_free(&obj[i]);
    free(obj), free(os), free(lv);
    return rc ? 1 : 0;
}
