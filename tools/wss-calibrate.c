/* wss-calibrate: runs the calibration of Equation 1 (Tack et al. 2004,
 * section 4.3) on the built-in renderer and writes the device profile;
 * prints every constant with its fit statistics, the runs and the time. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "wss_control.h"

static const char *const tool = "wss-calibrate";

static void usage(void)
{
    printf("Usage: %s [options] -o DEVICE.profile\n"
           "Calibrates the rendering-time model on the built-in renderer.\n\n"
           "  -o FILE              the device profile to write (plain text)\n"
           "  --profile P          desktop or mobile (default desktop)\n"
           "  --size WxH           frame size (default 640x480)\n"
           "  --repeat K           frames per configuration, median fitted (default 7)\n"
           "  --max-triangles N    largest triangle count run (default 1000000)\n"
           "  --modes LIST         comma-separated modes (default: all of the profile):\n"
           "                       flat, smooth, tex-persp, tex-affine, tex-persp-bilinear,\n"
           "                       tex-affine-bilinear\n"
           "  --paper              fit the paper's Equation 1 only (same as --terms none)\n"
           "  --terms LIST         the terms fitted beyond Equation 1, comma-separated:\n"
           "                       light (TVL1), drawn (TRD), spans (TRN), all, none\n"
           "                       (default none)\n"
           "  --shapes LIST        the triangle stages' configurations, comma-separated:\n"
           "                       rect (square grids), aniso (tall and wide cells), mesh\n"
           "                       (tori in mesh order), near (across the near plane), all\n"
           "                       (default all)\n"
           "  --tfixed HOW         empty (default: an empty frame measured) or intercept\n"
           "                       (the clipped meshes' fit, the paper's stage 1)\n"
           "  --verbose            every configuration's counts and time on stderr\n"
           "  --json               the result as one JSON object on stdout\n"
           "  -h, --help           this text\n",
           tool);
}

static void print_const(const char *name, const WssConstant *c, const char *unit)
{
    int sig = wss_constant_significant(c);
    printf("  %-26s %12.4g %-9s R^2 %.5f  resid rms %5.2f%% max %5.2f%%  n %2d/%-2d%s\n", name,
           c->value * (strcmp(unit, "ms") ? 1e6 : 1.0), unit, c->r2, 100 * c->resid_rms,
           100 * c->resid_max, c->used, c->n,
           sig ? "" : "  WARNING: not significant (|value| < 3 standard errors)");
}

static void json_const(const char *name, const WssConstant *c, int *first)
{
    printf("%s\"%s\":{\"value_ms\":%.9g,\"se\":%.4g,\"r2\":%.6f,\"resid_rms\":%.5f,"
           "\"resid_max\":%.5f,\"n\":%d,\"used\":%d,\"significant\":%s}",
           *first ? "" : ",", name, c->value, c->se, c->r2, c->resid_rms, c->resid_max, c->n,
           c->used, wss_constant_significant(c) ? "true" : "false");
    *first = 0;
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    WssCalibrateSettings cs;
    wss_calibrate_default_settings(&cs);
    int json = 0, verbose = 0;
    unsigned modes = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--verbose")) {
            verbose = 1;
        } else if (!strcmp(a, "--paper")) {
            cs.terms = 0;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--profile") || !strcmp(a, "--size") ||
                   !strcmp(a, "--repeat") || !strcmp(a, "--max-triangles") ||
                   !strcmp(a, "--modes") || !strcmp(a, "--terms") || !strcmp(a, "--shapes") ||
                   !strcmp(a, "--tfixed")) {
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            long n;
            if (!strcmp(a, "-o")) {
                out = v;
            } else if (!strcmp(a, "--terms")) {
                char buf[128];
                snprintf(buf, sizeof buf, "%s", v);
                cs.terms = 0;
                for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
                    if (!strcmp(t, "light"))
                        cs.terms |= WSS_TERM_LIGHT;
                    else if (!strcmp(t, "drawn"))
                        cs.terms |= WSS_TERM_DRAWN;
                    else if (!strcmp(t, "spans"))
                        cs.terms |= WSS_TERM_SPANS;
                    else if (!strcmp(t, "all"))
                        cs.terms |= WSS_TERM_ALL;
                    else if (strcmp(t, "none"))
                        wss_tool_usage_error(tool, "--terms takes light, drawn, spans, all "
                                                   "or none");
                }
            } else if (!strcmp(a, "--shapes")) {
                char buf[128];
                snprintf(buf, sizeof buf, "%s", v);
                cs.shapes = 0;
                for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
                    if (!strcmp(t, "rect"))
                        cs.shapes |= WSS_SHAPES_RECT;
                    else if (!strcmp(t, "aniso"))
                        cs.shapes |= WSS_SHAPES_ANISO;
                    else if (!strcmp(t, "mesh"))
                        cs.shapes |= WSS_SHAPES_MESH;
                    else if (!strcmp(t, "near"))
                        cs.shapes |= WSS_SHAPES_NEAR;
                    else if (!strcmp(t, "all"))
                        cs.shapes |= WSS_SHAPES_ALL;
                    else
                        wss_tool_usage_error(tool, "--shapes takes rect, aniso, mesh, near or "
                                                   "all");
                }
                if (!cs.shapes)
                    wss_tool_usage_error(tool, "--shapes needs at least one shape");
            } else if (!strcmp(a, "--tfixed")) {
                if (!strcmp(v, "empty"))
                    cs.tfixed_empty = 1;
                else if (!strcmp(v, "intercept"))
                    cs.tfixed_empty = 0;
                else
                    wss_tool_usage_error(tool, "--tfixed must be empty or intercept");
            } else if (!strcmp(a, "--profile")) {
                if (!strcmp(v, "desktop"))
                    cs.profile = WSS_PROFILE_DESKTOP;
                else if (!strcmp(v, "mobile"))
                    cs.profile = WSS_PROFILE_MOBILE;
                else
                    wss_tool_usage_error(tool, "--profile must be desktop or mobile");
            } else if (!strcmp(a, "--size")) {
                int w, h;
                char tail;
                if (sscanf(v, "%dx%d%c", &w, &h, &tail) != 2 || w < 1 || h < 1 ||
                    w > WSS_RENDER_MAX_SIZE || h > WSS_RENDER_MAX_SIZE)
                    wss_tool_usage_error(tool, "--size must be WxH with sides from 1 to %d",
                                         WSS_RENDER_MAX_SIZE);
                cs.width = w, cs.height = h;
            } else if (!strcmp(a, "--repeat")) {
                if (wss_tool_parse_long(v, 1, 64, &n))
                    wss_tool_usage_error(tool, "--repeat must be 1 to 64");
                cs.repeats = (int)n;
            } else if (!strcmp(a, "--max-triangles")) {
                if (wss_tool_parse_long(v, 10000, 8000000, &n))
                    wss_tool_usage_error(tool, "--max-triangles must be 10000 to 8000000");
                cs.max_triangles = n;
            } else {
                char buf[256];
                snprintf(buf, sizeof buf, "%s", v);
                for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
                    int m = 0;
                    while (m < WSS_MODE_COUNT && strcmp(tok, wss_model_mode_name(m)))
                        m++;
                    if (m == WSS_MODE_COUNT)
                        wss_tool_usage_error(tool, "unknown mode '%s'", tok);
                    modes |= 1u << m;
                }
            }
        } else {
            wss_tool_usage_error(tool, "unknown argument '%s'", a);
        }
    }
    if (!out)
        wss_tool_usage_error(tool, "-o DEVICE.profile is required");
    if (modes) {
        for (int m = 0; m < WSS_MODE_COUNT; m++)
            if ((modes & (1u << m)) && !wss_model_mode_supported(cs.profile, m))
                wss_tool_usage_error(tool, "the %s profile has no mode %s",
                                     cs.profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop",
                                     wss_model_mode_name(m));
        cs.modes = modes;
    }
    cs.log = verbose ? stderr : NULL;
    WssDeviceProfile p;
    char err[1024];
    if (wss_calibrate(&cs, &p, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    if (wss_profile_write(out, &p, err, sizeof err))
        wss_tool_fail(tool, "%s", err);
    if (json) {
        int first = 1;
        printf("{\"profile\":\"%s\",\"size\":[%d,%d],\"host\":\"%s\",\"build\":\"%s\","
               "\"date\":\"%s\",\"runs\":%d,\"frames\":%lld,\"seconds\":%.3f,"
               "\"pshaded\":%.4f,\"reference\":%.4f,\"constants\":{",
               p.profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop", p.width, p.height, p.host,
               p.build, p.date, p.runs, (long long)p.frames, p.seconds, p.pshaded, p.reference);
        json_const("tfixed", &p.tfixed, &first);
        json_const("tmp", &p.tmp, &first);
        json_const("tvl", &p.tvl, &first);
        json_const("tl", &p.tl, &first);
        if (p.tvl1.n)
            json_const("tvl1", &p.tvl1, &first);
        for (int m = 0; m < WSS_MODE_COUNT; m++) {
            if (!p.have_mode[m])
                continue;
            char name[64];
            snprintf(name, sizeof name, "trf.%s", wss_model_mode_name(m));
            json_const(name, &p.trf[m], &first);
            snprintf(name, sizeof name, "trs.%s", wss_model_mode_name(m));
            json_const(name, &p.trs[m], &first);
            snprintf(name, sizeof name, "trp.%s", wss_model_mode_name(m));
            json_const(name, &p.trp[m], &first);
            if (p.trd[m].n) {
                snprintf(name, sizeof name, "trd.%s", wss_model_mode_name(m));
                json_const(name, &p.trd[m], &first);
            }
            if (p.trn[m].n) {
                snprintf(name, sizeof name, "trn.%s", wss_model_mode_name(m));
                json_const(name, &p.trn[m], &first);
            }
        }
        printf("}}\n");
        return 0;
    }
    printf("device profile %s (%s, %dx%d)\n", out,
           p.profile == WSS_PROFILE_MOBILE ? "mobile" : "desktop", p.width, p.height);
    printf("  host %s, build %s, date %s\n", p.host, p.build, p.date);
    printf("  %d runs (3 vertex stages + %d modes), %lld frames, %.1f s\n", p.runs, p.runs - 3,
           (long long)p.frames, p.seconds);
    printf("  constants (ns per unit; Tfixed in ms); pshaded while fitting TL %.3f\n",
           p.pshaded);
    printf("  the drift check's own ratio (measured / predicted) on its frames drawn between "
           "the stages: %.3f\n",
           p.reference);
    print_const("Tfixed", &p.tfixed, "ms");
    print_const("TMP (per vertex)", &p.tmp, "ns");
    print_const("TVL (per lit vertex)", &p.tvl, "ns");
    print_const("TL (per light hit)", &p.tl, "ns");
    if (p.tvl1.n)
        print_const("TVL1 (lit, fast path)", &p.tvl1, "ns");
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        if (!p.have_mode[m])
            continue;
        char name[64];
        snprintf(name, sizeof name, "TRF %s", wss_model_mode_name(m));
        print_const(name, &p.trf[m], "ns");
        snprintf(name, sizeof name, "TRS %s", wss_model_mode_name(m));
        print_const(name, &p.trs[m], "ns");
        snprintf(name, sizeof name, "TRP %s", wss_model_mode_name(m));
        print_const(name, &p.trp[m], "ns");
        if (p.trd[m].n) {
            snprintf(name, sizeof name, "TRD %s", wss_model_mode_name(m));
            print_const(name, &p.trd[m], "ns");
        }
        if (p.trn[m].n) {
            snprintf(name, sizeof name, "TRN %s", wss_model_mode_name(m));
            print_const(name, &p.trn[m], "ns");
        }
    }
    return 0;
}
