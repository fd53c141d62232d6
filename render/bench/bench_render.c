/* Frame time (clear to last pixel) of the built-in renderer's desktop and
 * mobile (fixed-point) profiles against Mesa's OSMesa in the same run, on
 * the same scenes, 640x480, single-threaded:
 * a small-triangle scene (bunny00 decimated to 600 faces, Loop-subdivided to
 * level 4, --view 30,20,1.5) and a fill-heavy one (20 screen-filling quads
 * drawn back to front, --view 0,0,0.3). Frames of all renderers are
 * interleaved; the median of the repeats and the spread are printed. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "mesa_ref.h"
#include "testdata.h"
#include "wss_codec.h"
#include "wss_render.h"

typedef struct Scene {
    const char *name;
    WssMesh mesh;
    float *pos, *nrm;
    int32_t *xpos;
    double view[3];
} Scene;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void finish_scene(Scene *s)
{
    size_t n = (size_t)s->mesh.nv * 3;
    s->pos = malloc(n * sizeof *s->pos);
    s->nrm = malloc(n * sizeof *s->nrm);
    s->xpos = malloc(n * sizeof *s->xpos);
    for (size_t i = 0; i < n; i++)
        s->pos[i] = (float)s->mesh.pos[i];
    wss_render_vertex_normals(s->mesh.nv, s->pos, s->mesh.nf, s->mesh.tri, s->nrm);
    if (wss_render_to_fixed(s->mesh.nv, s->pos, s->xpos)) {
        free(s->xpos);
        s->xpos = NULL;
    }
}

static int small_scene(Scene *s)
{
    char path[4096], err[1024];
    if (wss_testdata_mesh("bunny00.off", path, sizeof path))
        return -1;
    WssMesh full = { 0 }, dec = { 0 };
    if (wss_mesh_read(path, &full, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    int rc = wss_decimate(&full, 600, &dec, err, sizeof err);
    if (!rc)
        rc = wss_subdivide_mesh(&dec, 4, 0, 0, &s->mesh, err, sizeof err);
    if (rc) {
        fprintf(stderr, "decimation or subdivision failed (%s): the full bunny00 is used\n",
                err);
        s->name = "bunny00 (full, 69.5k faces)";
        s->mesh = full;
        memset(&full, 0, sizeof full);
    } else {
        s->name = "bunny00 600 faces, level 4";
    }
    wss_mesh_free(&full);
    wss_mesh_free(&dec);
    s->view[0] = 30, s->view[1] = 20, s->view[2] = 1.5;
    finish_scene(s);
    return 0;
}

/* 20 quads over [-1, 1]^2 at z from -0.2 (drawn first) to 0.2 (last): seen
 * from 0.3 diagonals each one covers the whole image and passes the depth test. */
static int fill_scene(Scene *s)
{
    const int nq = 20;
    if (wss_mesh_alloc(&s->mesh, 4 * nq, 2 * nq))
        return -1;
    for (int q = 0; q < nq; q++) {
        double z = -0.2 + 0.4 * q / (nq - 1);
        double c[4][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 } };
        for (int k = 0; k < 4; k++) {
            double *p = s->mesh.pos + 3 * (4 * q + k);
            p[0] = c[k][0], p[1] = c[k][1], p[2] = z;
        }
        int32_t *t = s->mesh.tri + 6 * q, b = 4 * q;
        t[0] = b, t[1] = b + 1, t[2] = b + 2, t[3] = b, t[4] = b + 2, t[5] = b + 3;
    }
    s->name = "20 full-screen quads";
    s->view[0] = 0, s->view[1] = 0, s->view[2] = 0.3;
    finish_scene(s);
    return 0;
}

enum { OURS_DESKTOP, OURS_MOBILE, LLVMPIPE, SOFTPIPE, NREND };
static const char *rname[NREND] = { "ours desktop", "ours mobile", "mesa llvmpipe",
                                    "mesa softpipe" };

int main(int argc, char **argv)
{
    int repeat = 15, W = 640, H = 480, no_mesa = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--no-mesa")) /* our two profiles only */
            no_mesa = 1;
        else {
            fprintf(stderr, "usage: %s [--repeat K] [--no-mesa]\n", argv[0]);
            return 2;
        }
    }
    if (repeat < 1)
        repeat = 1;
    Scene sc[2];
    memset(sc, 0, sizeof sc);
    int nscene = 0;
    if (small_scene(&sc[nscene]) == 0)
        nscene++;
    else
        fprintf(stderr, "bunny00 is not in the mesh cache: the small-triangle scene is skipped\n");
    if (fill_scene(&sc[nscene]) == 0)
        nscene++;

    /* Mesa picks its gallium driver once per process: softpipe runs in a child
     * that draws when told to, so that its frames interleave with the others. */
    int cmd[2], res[2];
    pid_t child = -1;
    if (!no_mesa && pipe(cmd) == 0 && pipe(res) == 0) {
        child = fork();
        if (child == 0) {
            close(cmd[1]), close(res[0]);
            WssMesaRef *sp = wss_mesa_open("softpipe", W, H);
            int si;
            while (read(cmd[0], &si, sizeof si) == (ssize_t)sizeof si) {
                double ms = -1;
                if (sp && si >= 0 && si < nscene) {
                    Scene *s = &sc[si];
                    double lo[3], hi[3];
                    wss_mesh_bounds(&s->mesh, lo, hi);
                    WssCamera cam;
                    wss_camera_view(lo, hi, s->view[0], s->view[1], s->view[2], W, H, &cam);
                    WssRenderMesh rm = { .nv = s->mesh.nv, .nf = s->mesh.nf, .pos = s->pos,
                                         .normal = s->nrm, .tri = s->mesh.tri };
                    ms = wss_mesa_draw(sp, &rm, &cam, NULL);
                } else if (si == -2) {
                    const char *name = sp ? wss_mesa_renderer(sp) : "absent";
                    size_t len = strlen(name);
                    if (len > 200)
                        len = 200;
                    char buf[208];
                    memset(buf, 0, sizeof buf);
                    memcpy(buf, name, len);
                    if (write(res[1], buf, sizeof buf) != (ssize_t)sizeof buf)
                        break;
                    continue;
                }
                if (write(res[1], &ms, sizeof ms) != (ssize_t)sizeof ms)
                    break;
            }
            wss_mesa_close(sp);
            _exit(0);
        }
        close(cmd[0]), close(res[1]);
    }

    WssRender *ours[2] = { NULL, NULL };
    for (int p = 0; p < 2; p++) {
        WssRenderSettings s;
        wss_render_default_settings(&s);
        s.width = W, s.height = H;
        s.profile = p ? WSS_PROFILE_MOBILE : WSS_PROFILE_DESKTOP;
        if (wss_render_open(&ours[p], &s))
            return 1;
    }
    WssMesaRef *llvm = no_mesa ? NULL : wss_mesa_open("llvmpipe", W, H);
    printf("# %s: %s\n", rname[LLVMPIPE], llvm ? wss_mesa_renderer(llvm) : "absent");
    int have_soft = 0;
    if (child > 0) {
        int q = -2;
        char buf[208];
        if (write(cmd[1], &q, sizeof q) == (ssize_t)sizeof q &&
            read(res[0], buf, sizeof buf) == (ssize_t)sizeof buf) {
            buf[200] = '\0';
            printf("# %s: %s\n", rname[SOFTPIPE], buf);
            have_soft = strcmp(buf, "absent") != 0;
        }
    }

    double *t = malloc(sizeof *t * (size_t)repeat * NREND);
    for (int si = 0; si < nscene; si++) {
        Scene *s = &sc[si];
        double lo[3], hi[3];
        wss_mesh_bounds(&s->mesh, lo, hi);
        WssCamera cam;
        wss_camera_view(lo, hi, s->view[0], s->view[1], s->view[2], W, H, &cam);
        WssRenderMesh rm = { .nv = s->mesh.nv, .nf = s->mesh.nf, .pos = s->pos,
                             .normal = s->nrm, .tri = s->mesh.tri };
        WssRenderMesh rmx = rm;
        rmx.xpos = s->xpos;
        int have[NREND] = { 1, 1, llvm != NULL, have_soft };
        WssRenderCounters k[2];
        for (int rep = 0; rep < repeat + 1; rep++) {
            for (int ri = 0; ri < NREND; ri++) {
                if (!have[ri])
                    continue;
                double ms;
                if (ri <= OURS_MOBILE) {
                    WssRender *r = ours[ri];
                    double t0 = now_ms();
                    wss_render_begin_frame(r);
                    int rc = wss_render_draw(r, ri ? &rmx : &rm, NULL, &cam, NULL);
                    wss_render_end_frame(r, &k[ri]);
                    ms = now_ms() - t0;
                    if (rc) {
                        have[ri] = 0;
                        fprintf(stderr, "%s: %s\n", rname[ri], wss_render_strerror(rc));
                        continue;
                    }
                } else if (ri == LLVMPIPE) {
                    ms = wss_mesa_draw(llvm, &rm, &cam, NULL);
                } else {
                    ms = -1;
                    if (write(cmd[1], &si, sizeof si) != (ssize_t)sizeof si ||
                        read(res[0], &ms, sizeof ms) != (ssize_t)sizeof ms)
                        ms = -1;
                }
                if (ms < 0) {
                    have[ri] = 0;
                    continue;
                }
                if (rep > 0) /* the first round warms caches and JIT */
                    t[ri * repeat + rep - 1] = ms;
            }
        }
        printf("\nscene: %s, %d vertices, %d triangles, %dx%d, --view %g,%g,%g, %d repeats\n",
               s->name, s->mesh.nv, s->mesh.nf, W, H, s->view[0], s->view[1], s->view[2],
               repeat);
        for (int p = 0; p < 2; p++)
            if (have[p])
                printf("  counters (%s): S %lld  P %lld  written %lld  culled %lld  setup %lld  "
                       "Vc %lld  Fc %lld\n",
                       p ? "mobile" : "desktop", (long long)k[p].S, (long long)k[p].P,
                       (long long)k[p].written, (long long)k[p].culled, (long long)k[p].setup,
                       (long long)k[p].Vc, (long long)k[p].Fc);
        double med[NREND] = { 0 };
        for (int ri = 0; ri < NREND; ri++) {
            if (!have[ri])
                continue;
            double *v = t + ri * repeat;
            qsort(v, (size_t)repeat, sizeof *v, cmp_double);
            med[ri] = repeat % 2 ? v[repeat / 2] : 0.5 * (v[repeat / 2 - 1] + v[repeat / 2]);
            printf("  %-14s median %8.3f ms  min %8.3f  q1 %8.3f  q3 %8.3f  max %8.3f\n",
                   rname[ri], med[ri], v[0], v[repeat / 4], v[(3 * repeat) / 4], v[repeat - 1]);
        }
        for (int ri = LLVMPIPE; ri < NREND; ri++)
            if (have[ri] && have[OURS_DESKTOP])
                printf("  speed-up of ours desktop over %s: %.2fx\n", rname[ri],
                       med[ri] / med[OURS_DESKTOP]);
        if (have[OURS_MOBILE] && have[OURS_DESKTOP])
            printf("  mobile vs desktop: mobile takes %.1f%% of desktop's time (medians), "
                   "%.1f%% (minima)\n",
                   100.0 * med[OURS_MOBILE] / med[OURS_DESKTOP],
                   100.0 * t[OURS_MOBILE * repeat] / t[OURS_DESKTOP * repeat]);
    }
    free(t);
    wss_mesa_close(llvm);
    for (int i = 0; i < 2; i++)
        wss_render_close(ours[i]);
    if (child > 0) {
        close(cmd[1]);
        close(res[0]);
    }
    for (int si = 0; si < nscene; si++) {
        wss_mesh_free(&sc[si].mesh);
        free(sc[si].pos), free(sc[si].nrm), free(sc[si].xpos);
    }
    return 0;
}
