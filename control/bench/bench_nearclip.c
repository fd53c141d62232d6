/* Clip-sweep's near-plane frames timed alone: the knot (knot1.off decimated
 * to the scene's 400 base faces, Loop level 3 without details) at the
 * scene's pose of frames where it passes the near plane (201, 219) and of
 * ordinary frames beside them, drawn K times with the caches warm (draw after
 * draw) and cold (64 MiB touched before each draw), thread CPU time. Beside
 * each median: Equation 1's price from the renderer's counters with the
 * cached device profile, per term, so that a row or pixel cost of these
 * frames' few large triangles different from the profile's shows as a
 * ratio measured / priced apart from the other frames'. The profile is used
 * as cached (no drift check): on a loaded machine every ratio is above 1,
 * and only their differences between frames and cache states mean something.
 * Each frame is also drawn with every triangle culled after the clipper
 * (culled_ms: Tfixed, the vertex stage and the clipper), so that the set-up
 * triangles, rows and pixels are timed apart (drawn_ms = ms_median -
 * culled_ms, beside their price drawn_priced); row -1 is frame 201's pose
 * moved far away with object rejection off, calibration stage 1's
 * configuration (Tfixed + V TMP) on the knot itself.
 * Usage:
 * bench_nearclip SCENE [--repeat K] [--profile desktop|mobile] [--device FILE]
 * (a device profile file instead of the cached one). */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "../tests/scenes.h"
#include "wss_player.h"

static double cpu_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

#define EVICT_BYTES (64u << 20)

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_nearclip SCENE [--repeat K] [--profile desktop|mobile] "
                        "[--device FILE]\n");
        return 2;
    }
    int repeat = 15;
    const char *device = NULL;
    WssRenderProfile prof = WSS_PROFILE_DESKTOP;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--device") && i + 1 < argc)
            device = argv[++i];
        else if (!strcmp(argv[i], "--profile") && i + 1 < argc)
            prof = !strcmp(argv[++i], "mobile") ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
    }
    repeat = repeat < 3 ? 3 : repeat > 99 ? 99 : repeat;
    static WssScene sc;
    char err[1024];
    if (wss_scene_read(argv[1], NULL, &sc, err, sizeof err)) {
        fprintf(stderr, "bench_nearclip: %s\n", err);
        return 1;
    }
    ScObject o;
    if (sc_object_real("knot1.off", 400, 3, &o)) {
        fprintf(stderr, "bench_nearclip: knot1.off not in the mesh cache\n");
        return 77;
    }
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = o.lv[3].bounds[k], hi[k] = o.lv[3].bounds[k + 3];
    wss_scene_object_fit(&sc.obj[0], lo, hi);
    WssDeviceProfile p;
    if (wss_profile_obtain(device, prof, sc.width, sc.height, stderr, &p, err, sizeof err)) {
        fprintf(stderr, "bench_nearclip: %s\n", err);
        return 1;
    }
    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.profile = prof;
    s.width = sc.width, s.height = sc.height;
    WssRender *r = NULL;
    if (wss_render_open(&r, &s) || wss_render_configure(r, &s))
        return 1;
    unsigned char *evict = malloc(EVICT_BYTES);
    if (!evict)
        return 1;
    memset(evict, 1, EVICT_BYTES);
    volatile unsigned char *ev = evict; /* the eviction's accesses are kept */
    /* -1: frame 201's pose moved far away (every triangle outside one plane,
     * rejected by its clip codes) with object rejection off */
    const int frames[] = { -1, 150, 190, 196, 199, 200, 201, 219, 220, 223 };
    printf("frame cache   ms_median  ms_iqr%%  priced  ratio  fixed+vertex  setup  spans  pixels"
           "      S       P  setup_tris  culled_ms  drawn_ms  drawn_priced\n");
    for (size_t fi = 0; fi < sizeof frames / sizeof frames[0]; fi++) {
        WssCamera cam;
        float model[16];
        int fno = frames[fi] < 0 ? 201 : frames[fi];
        wss_scene_camera(&sc, fno, &cam);
        wss_scene_object_model(&sc.obj[0], fno, model);
        s.object_rejection = frames[fi] >= 0;
        if (wss_render_configure(r, &s))
            return 1;
        if (frames[fi] < 0)
            model[12] += 1e5f;
        for (int cold = 0; cold < 2; cold++) {
            double t[99];
            WssRenderCounters k = { 0 };
            for (int i = 0; i < repeat; i++) {
                if (cold)
                    for (size_t b = 0; b < EVICT_BYTES; b += 64)
                        ev[b]++; /* a read and a write per cache line */
                double t0 = cpu_ms();
                wss_render_begin_frame(r);
                wss_render_draw(r, &o.lv[3].m, model, &cam, NULL);
                wss_render_end_frame(r, &k);
                t[i] = cpu_ms() - t0;
            }
            double q[99];
            memcpy(q, t, sizeof t);
            double med = wss_median(q, repeat);
            memcpy(q, t, sizeof t);
            wss_median(q, repeat); /* sorted */
            double iqr = q[(3 * repeat) / 4] - q[repeat / 4];
            WssWorkload w;
            wss_workload_from_counters(&k, &s, &w);
            double sc_ = p.scale > 0 ? p.scale : 1.0;
            double all = wss_model_frame_ms(&p, &w, 1);
            WssWorkload v = w;
            v.F = v.Fc = v.Fd = v.S = v.Sd = v.P = 0;
            double vert = wss_model_frame_ms(&p, &v, 1);
            int m = p.have_mode[w.mode] ? (int)w.mode : WSS_MODE_SMOOTH;
            double spans = (w.S * p.trs[m].value + w.Sd * p.trn[m].value) * sc_;
            double pix = w.P * p.trp[m].value * sc_;
            /* the same frame with every triangle culled after the clipper:
             * what the set-up triangles, their rows and pixels took is the
             * difference (the vertex stage and the clipper are the same) */
            double tc[99];
            WssRenderSettings sc2 = s;
            sc2.cull = WSS_CULL_BOTH;
            if (wss_render_configure(r, &sc2))
                return 1;
            for (int i = 0; i < repeat; i++) {
                if (cold)
                    for (size_t b = 0; b < EVICT_BYTES; b += 64)
                        ev[b]++;
                double t0 = cpu_ms();
                wss_render_begin_frame(r);
                wss_render_draw(r, &o.lv[3].m, model, &cam, NULL);
                wss_render_end_frame(r, NULL);
                tc[i] = cpu_ms() - t0;
            }
            if (wss_render_configure(r, &s))
                return 1;
            double culled = wss_median(tc, repeat);
            printf("%5d %-5s %10.4f %7.1f %8.4f %6.3f %13.4f %6.4f %6.4f %7.4f %6.0f %7.0f %6.0f"
                   "  %9.4f %9.4f %12.4f\n",
                   frames[fi], cold ? "cold" : "warm", med, med > 0 ? 100 * iqr / med : 0, all,
                   all > 0 ? med / all : 0, vert, all - vert - spans - pix, spans, pix, w.S, w.P,
                   (1 - w.pculled) * (w.F + w.Fc), culled, med - culled, all - vert);
        }
    }
    free(evict);
    wss_render_close(r);
    sc_object_free(&o);
    return 0;
}
