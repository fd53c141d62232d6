/* wss-render: draws a mesh with the built-in software renderer under the
 * design notes' camera and lighting convention, prints the pipeline's exact
 * counters and the median frame time (clear to last pixel) of K repeats. */
#define _GNU_SOURCE /* sched_setaffinity, sched_getcpu: frames timed on one core */
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common.h"
#include "wss_render.h"

static const char *const tool = "wss-render";

static void usage(void)
{
    printf("Usage: %s IN [-o IMG.png] [options]\n"
           "Renders IN with the built-in software renderer and prints its counters.\n\n"
           "  IN                   OFF, OBJ, PLY or STL mesh, shape:NAME[:FACES], or a\n"
           "                       stream (.wss), decoded before the timing\n"
           "  --level L            the stream's level to draw (default its finest)\n"
           "  -o IMG.png           write the image (RGB PNG)\n"
           "  --size WxH           image size (default 640x480)\n"
           "  --view AZ,EL,D       camera: azimuth, elevation (degrees), distance in\n"
           "                       bounding-box diagonals (default 30,20,1.5)\n"
           "  --shading MODE       flat, smooth or texture (default smooth)\n"
           "  --profile P          desktop or mobile (default desktop)\n"
           "  --lights N           0 to 8 lights (default 1: white, directional, along\n"
           "                       the view; lights 2..N are attenuated point lights)\n"
           "  --texture FILE.png   texture for --shading texture (default: a checkerboard);\n"
           "                       the mesh gets planar texture coordinates over x and y\n"
           "  --affine             affine texture mapping (default perspective-correct)\n"
           "  --bilinear           bilinear texture sampling (desktop; default nearest)\n"
           "  --cull MODE          back, front, both or none (default back)\n"
           "  --repeat K           frames to time (default 1); the median is printed\n"
           "  --json               one JSON object on stdout\n"
           "  -h, --help           this text\n",
           tool);
}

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

/* Lights beyond the first: dim point lights spread around the viewer. */
static void extra_lights(WssRenderSettings *s, int n, double diag)
{
    for (int i = 0; i < WSS_RENDER_MAX_LIGHTS; i++)
        s->lights[i].enabled = i < n;
    for (int i = 1; i < n; i++) {
        WssLight *l = &s->lights[i];
        double a = 2 * 3.14159265358979 * i / (n - 1);
        l->type = WSS_LIGHT_POINT;
        l->position[0] = (float)(diag * cos(a));
        l->position[1] = (float)(diag * sin(a));
        l->position[2] = 0.0f;
        for (int c = 0; c < 3; c++)
            l->diffuse[c] = l->specular[c] = 0.25f;
        l->attenuation[0] = 1.0f;
        l->attenuation[1] = (float)(0.5 / diag);
    }
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *texfile = NULL;
    long w = 640, h = 480, lights = 1, repeat = 1, level = -1;
    double az = 30, el = 20, dist = 1.5;
    int json = 0, affine = 0, bilinear = 0;
    WssRenderShading shading = WSS_SHADE_SMOOTH;
    WssRenderProfile profile = WSS_PROFILE_DESKTOP;
    WssRenderCull cull = WSS_CULL_BACK;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--affine")) {
            affine = 1;
        } else if (!strcmp(a, "--bilinear")) {
            bilinear = 1;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--size") || !strcmp(a, "--view") ||
                   !strcmp(a, "--shading") || !strcmp(a, "--profile") ||
                   !strcmp(a, "--lights") || !strcmp(a, "--repeat") ||
                   !strcmp(a, "--texture") || !strcmp(a, "--cull") || !strcmp(a, "--level")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            if (!strcmp(a, "-o")) {
                out = v;
            } else if (!strcmp(a, "--texture")) {
                texfile = v;
            } else if (!strcmp(a, "--size")) {
                char *x = strchr(v, 'x');
                if (!x)
                    wss_tool_usage_error(tool, "--size must be WxH, e.g. 640x480");
                char wbuf[32];
                size_t len = (size_t)(x - v);
                if (len >= sizeof wbuf)
                    wss_tool_usage_error(tool, "--size must be WxH, e.g. 640x480");
                memcpy(wbuf, v, len);
                wbuf[len] = '\0';
                if (wss_tool_parse_long(wbuf, 1, WSS_RENDER_MAX_SIZE, &w) ||
                    wss_tool_parse_long(x + 1, 1, WSS_RENDER_MAX_SIZE, &h))
                    wss_tool_usage_error(tool, "--size must be WxH with sides from 1 to %d",
                                         WSS_RENDER_MAX_SIZE);
            } else if (!strcmp(a, "--view")) {
                if (wss_camera_parse_view(v, &az, &el, &dist))
                    wss_tool_usage_error(tool, "--view must be AZ,EL,D with D > 0");
            } else if (!strcmp(a, "--shading")) {
                if (!strcmp(v, "flat"))
                    shading = WSS_SHADE_FLAT;
                else if (!strcmp(v, "smooth"))
                    shading = WSS_SHADE_SMOOTH;
                else if (!strcmp(v, "texture"))
                    shading = WSS_SHADE_TEXTURE;
                else
                    wss_tool_usage_error(tool, "--shading must be flat, smooth or texture");
            } else if (!strcmp(a, "--profile")) {
                if (!strcmp(v, "desktop"))
                    profile = WSS_PROFILE_DESKTOP;
                else if (!strcmp(v, "mobile"))
                    profile = WSS_PROFILE_MOBILE;
                else
                    wss_tool_usage_error(tool, "--profile must be desktop or mobile");
            } else if (!strcmp(a, "--cull")) {
                const char *names[] = { "back", "front", "both", "none" };
                int found = -1;
                for (int k = 0; k < 4; k++)
                    if (!strcmp(v, names[k]))
                        found = k;
                if (found < 0)
                    wss_tool_usage_error(tool, "--cull must be back, front, both or none");
                cull = (WssRenderCull)found;
            } else if (!strcmp(a, "--level")) {
                if (wss_tool_parse_long(v, 0, WSS_MAX_LEVELS, &level))
                    wss_tool_usage_error(tool, "--level must be a whole number from 0 to %d",
                                         WSS_MAX_LEVELS);
            } else if (!strcmp(a, "--lights")) {
                if (wss_tool_parse_long(v, 0, WSS_RENDER_MAX_LIGHTS, &lights))
                    wss_tool_usage_error(tool, "--lights must be 0 to %d", WSS_RENDER_MAX_LIGHTS);
            } else if (wss_tool_parse_long(v, 1, 1000000, &repeat)) {
                wss_tool_usage_error(tool, "--repeat must be 1 to 1000000");
            }
        } else {
            wss_tool_operand(tool, a, &in);
        }
    }
    if (!in)
        wss_tool_usage_error(tool, "no input mesh");
    char err[1024] = "";
    WssMesh m = { 0 };
    if (wss_tool_load_input(in, (int)level, &m, err, sizeof err))
        wss_tool_fail(tool, "%s", err);

    /* per-object data that a player keeps between frames: float positions,
     * normals, texture coordinates, bounds; made once, outside the timing */
    size_t nv = (size_t)m.nv;
    float *pos = malloc(nv * 3 * sizeof *pos), *nrm = malloc(nv * 3 * sizeof *nrm);
    float *uv = malloc(nv * 2 * sizeof *uv);
    int32_t *xpos = malloc(nv * 3 * sizeof *xpos);
    if (!pos || !nrm || !uv || !xpos)
        wss_tool_fail(tool, "%s: out of memory", in);
    double lo[3], hi[3];
    wss_mesh_bounds(&m, lo, hi);
    for (size_t i = 0; i < nv * 3; i++)
        pos[i] = (float)m.pos[i];
    wss_render_vertex_normals(m.nv, pos, m.nf, m.tri, nrm);
    wss_render_planar_uv(m.nv, pos, uv);
    float bounds[6] = { (float)lo[0], (float)lo[1], (float)lo[2],
                        (float)hi[0], (float)hi[1], (float)hi[2] };
    WssRenderMesh rm = { .nv = m.nv, .nf = m.nf, .pos = pos, .normal = nrm,
                         .uv = shading == WSS_SHADE_TEXTURE ? uv : NULL, .tri = m.tri,
                         .bounds = bounds };
    if (profile == WSS_PROFILE_MOBILE) {
        int rc = wss_render_to_fixed(m.nv, pos, xpos);
        if (rc)
            wss_tool_fail(tool, "%s: coordinates beyond the mobile profile's 16.16 range", in);
        rm.xpos = xpos;
    }

    WssRenderSettings s;
    wss_render_default_settings(&s);
    s.width = (int)w;
    s.height = (int)h;
    s.profile = profile;
    s.shading = shading;
    s.tex_perspective = !affine;
    s.tex_bilinear = bilinear;
    s.cull = cull;
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (hi[2] - lo[2]) * (hi[2] - lo[2]));
    extra_lights(&s, (int)lights, diag > 0 ? diag : 1);
    WssRender *r = NULL;
    int rc = wss_render_open(&r, &s);
    if (rc)
        wss_tool_fail(tool, "cannot create the renderer: %s", wss_render_strerror(rc));
    if (shading == WSS_SHADE_TEXTURE) {
        WssTexture t;
        if (texfile)
            rc = wss_texture_load_png(&t, texfile);
        else
            rc = wss_texture_checker(&t, profile == WSS_PROFILE_MOBILE ? 128 : 256, 16,
                                     0xffffffffu, 0xff3060c0u);
        if (rc)
            wss_tool_fail(tool, "%s: %s", texfile ? texfile : "checkerboard",
                          wss_render_strerror(rc));
        rc = wss_render_set_texture(r, &t);
        wss_texture_free(&t);
        if (rc)
            wss_tool_fail(tool, "%s: %s (the %s profile takes textures up to %d texels a side)",
                          texfile ? texfile : "texture", wss_render_strerror(rc),
                          profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop",
                          profile == WSS_PROFILE_MOBILE ? WSS_RENDER_MAX_TEXTURE_MOBILE
                                                        : WSS_RENDER_MAX_TEXTURE);
    }
    WssCamera cam;
    wss_camera_view(lo, hi, az, el, dist, (int)w, (int)h, &cam);

    double *times = malloc((size_t)repeat * sizeof *times);
    if (!times)
        wss_tool_fail(tool, "out of memory");
    WssRenderCounters k;
    /* the timed frames stay on the core the tool started on: a migration in
     * the middle of a frame would time a cold cache (the tool contract's
     * frame time is wall time, clear to last pixel) */
    if (repeat > 1) {
        int cpu = sched_getcpu();
        cpu_set_t set;
        CPU_ZERO(&set);
        if (cpu >= 0) {
            CPU_SET(cpu, &set);
            (void)sched_setaffinity(0, sizeof set, &set);
        }
    }
    for (long i = 0; i < repeat; i++) {
        double t0 = now_ms();
        wss_render_begin_frame(r);
        rc = wss_render_draw(r, &rm, NULL, &cam, NULL);
        wss_render_end_frame(r, &k);
        times[i] = now_ms() - t0;
        if (rc)
            wss_tool_fail(tool, "%s: drawing failed: %s", in, wss_render_strerror(rc));
    }
    qsort(times, (size_t)repeat, sizeof *times, cmp_double);
    double median = repeat % 2 ? times[repeat / 2]
                               : 0.5 * (times[repeat / 2 - 1] + times[repeat / 2]);
    if (out && (rc = wss_render_write_png(r, out)) != 0)
        wss_tool_fail(tool, "%s: cannot write the image: %s", out, wss_render_strerror(rc));

    if (json) {
        printf("{\"input\": \"%s\", \"width\": %ld, \"height\": %ld, \"profile\": \"%s\", "
               "\"repeat\": %ld, \"median_ms\": %.4f, \"min_ms\": %.4f, \"max_ms\": %.4f, "
               "\"V\": %lld, \"F\": %lld, \"Vc\": %lld, \"Fc\": %lld, \"culled\": %lld, "
               "\"clipped\": %lld, \"outside\": %lld, \"setup\": %lld, \"lit\": %lld, "
               "\"lit_clip\": %lld, \"light_evals\": %lld, \"light_hits\": %lld, "
               "\"S\": %lld, \"P\": %lld, \"written\": %lld, \"texels\": %lld, "
               "\"raster\": %lld, \"drawn\": %lld, \"spans_drawn\": %lld, "
               "\"box_small\": %lld, \"lit_fast\": %lld, \"rejected\": %lld}\n",
               in, w, h, profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop", repeat, median,
               times[0], times[repeat - 1], (long long)k.V, (long long)k.F, (long long)k.Vc,
               (long long)k.Fc, (long long)k.culled, (long long)k.clipped,
               (long long)k.outside, (long long)k.setup, (long long)k.lit,
               (long long)k.lit_clip, (long long)k.light_evals, (long long)k.light_hits,
               (long long)k.S, (long long)k.P, (long long)k.written, (long long)k.texels,
               (long long)k.raster, (long long)k.drawn, (long long)k.spans_drawn,
               (long long)k.box_small, (long long)k.lit_fast, (long long)k.rejected);
    } else {
        printf("%s: %ldx%ld %s, median %.3f ms of %ld (min %.3f, max %.3f)\n", in, w, h,
               profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop", median, repeat, times[0],
               times[repeat - 1]);
        printf("V %lld  F %lld  clipped %lld  lit %lld  Vc %lld  Fc %lld  outside %lld  "
               "culled %lld  setup %lld\n",
               (long long)k.V, (long long)k.F, (long long)k.clipped, (long long)k.lit,
               (long long)k.Vc, (long long)k.Fc, (long long)k.outside, (long long)k.culled,
               (long long)k.setup);
        printf("S %lld  P %lld  written %lld  texels %lld  light evaluations %lld (%lld hit)%s\n",
               (long long)k.S, (long long)k.P, (long long)k.written, (long long)k.texels,
               (long long)k.light_evals, (long long)k.light_hits,
               k.rejected ? "  (object rejected whole)" : "");
        printf("rasterised %lld  drawn %lld  spans with pixels %lld  small boxes %lld\n",
               (long long)k.raster, (long long)k.drawn, (long long)k.spans_drawn,
               (long long)k.box_small);
    }
    free(times);
    wss_render_close(r);
    free(pos), free(nrm), free(uv), free(xpos);
    wss_mesh_free(&m);
    return 0;
}
