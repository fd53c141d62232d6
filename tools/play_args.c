/* wss-play's command line (see usage()). */
#include "play_args.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"
#include "play_adapt.h"

static const char *const tool = PLAY_TOOL;

static void usage(void)
{
    printf(
        "Usage: %s IN|SCENE [options]\n"
        "Plays a scene, choosing each object's level per frame to fit a time budget.\n\n"
        "  IN|SCENE               a shipped scene (figure7, house, clip-sweep), a .scene\n"
        "                         file, or one stream/mesh/shape:NAME on an orbit\n"
        "  --budget-ms X          frame budget in ms, control overhead included (default 33.3)\n"
        "  --budget-fraction F    budget = F x the costliest frame of the path with every\n"
        "                         object at its top level, measured: the frames of the\n"
        "                         highest predicted top-level cost drawn at the top levels\n"
        "                         with the run's clock and --repeat (instead of --budget-ms)\n"
        "  --budget-predicted     with --budget-fraction: the predicted cost instead (the\n"
        "                         calibrated constants times the drift check's scale)\n"
        "  --controller C         predictive (default), reactive or fixed\n"
        "  --level L[,L...]       the fixed controller's level (default 0), or one per object\n"
        "  --adapt MODE           the operating points offered per object: uniform levels\n"
        "                         (uniform, default); curvature (every level at every\n"
        "                         eps_t of the curvature criterion, static); silhouette\n"
        "                         (view-dependent: silhouette edges split, back-facing and\n"
        "                         out-of-frustum patches dropped, per frame); auto (both:\n"
        "                         the controller chooses). With --controller fixed the\n"
        "                         level's eps_t = 1 option of the mode is drawn\n"
        "  --estimator E          base (default), exact or bounds\n"
        "  --model M              online (default: the calibrated constants refined after\n"
        "                         every frame from its counters and measured time, then\n"
        "                         used to predict the next) or calibrated (as calibrated,\n"
        "                         scaled by the drift check)\n"
        "  --quality Q            what the predictive controller maximises: triangles (the\n"
        "                         predicted triangles set up on screen; default without\n"
        "                         --adapt), error (the screen-space error removed: pixels\n"
        "                         x (1 - 2^-level)) or detail (the geometric error removed\n"
        "                         on screen: per patch and level the decoded details'\n"
        "                         distance from the coarser surface, x pixels x pixels per\n"
        "                         object unit; default with --adapt, any mode)\n"
        "  --max-rebuilds N       with --adapt: adapted meshes rebuilt a frame at most, and\n"
        "                         beyond the first only while their expected time fits in\n"
        "                         the frame's slack; a waiting object draws a mesh it has\n"
        "                         (default %d; 0: every rebuild in the frame that asks)\n"
        "  --margin M             the predictive controller's safety factor held at M\n"
        "                         (>= 1; 1: none) instead of learned from the recent\n"
        "                         frames' measured / predicted times\n"
        "  --overhead-ms X        the control overhead every frame's choice expects, held\n"
        "                         at X ms (default: the median of the last 8 frames' own)\n"
        "  --rebuild-ns X         with --adapt: a rebuild priced and planned at X ns per\n"
        "                         triangle (default: this run's rebuilds, measured). With\n"
        "                         --model calibrated, --no-drift (or --scale), --margin and\n"
        "                         --overhead-ms the choices use no time measured in the\n"
        "                         run (auto mode's listing price aside): every run of a\n"
        "                         budget draws the same meshes, only the times differ\n"
        "  --per-level            estimate every level on its own (default: the base and\n"
        "                         bounds estimators run once, at the top level, and the\n"
        "                         lower levels are derived from it)\n"
        "  --profile P            desktop (default) or mobile\n"
        "  --device FILE          device profile (default: cached for this host and build,\n"
        "                         calibrated automatically when missing)\n"
        "  --no-drift             skip the start-up drift check\n"
        "  --scale S              scale the predictions by S instead of the drift check's\n"
        "                         measure (implies --no-drift)\n"
        "  --headless             no window: draw, time and log only\n"
        "  --frames N             frames (default: the scene's path length)\n"
        "  --csv FILE             one row per frame (- for stdout)\n"
        "  --repeat K             draws per frame, the median is the measured time\n"
        "                         (default 9 headless, 1 in a window)\n"
        "  --png-dir DIR          write every frame as DIR/frame_NNNNN.png\n"
        "  --no-pin               do not pin to one core\n"
        "  --clock wall|cpu       what measured_ms is and the reactive controller sees: the\n"
        "                         wall time (default) or the thread's processor time, which\n"
        "                         other processes sharing the core do not inflate (the\n"
        "                         calibration's clock; the drift check then uses it too)\n"
        "  --json                 the summary as one JSON object on stdout\n"
        "  -h, --help             this text\n",
        tool, PLAY_ADAPT_REBUILDS_MAX);
}

void play_parse_args(int argc, char **argv, Options *o)
{
    memset(o, 0, sizeof *o);
    o->quality_error = -1; /* not given: the player's default */
    o->budget = 1000.0 / 30.0, o->kind = WSS_CONTROL_PREDICTIVE, o->repeat = -1;
    o->est = WSS_EST_BASE, o->profile = WSS_PROFILE_DESKTOP, o->pin = 1, o->drift = 1;
    o->frames = -1, o->online = 1, o->max_rebuilds = PLAY_ADAPT_REBUILDS_MAX;
    o->margin = 0, o->overhead_ms = -1, o->rebuild_ns = -1; /* measured */
    int adapt_given = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            exit(0);
        } else if (!strcmp(a, "--headless")) {
            o->headless = 1;
        } else if (!strcmp(a, "--json")) {
            o->json = 1;
        } else if (!strcmp(a, "--no-pin")) {
            o->pin = 0;
        } else if (!strcmp(a, "--no-drift")) {
            o->drift = 0;
        } else if (!strcmp(a, "--budget-predicted")) {
            o->budget_predicted = 1;
        } else if (!strcmp(a, "--per-level")) {
            o->per_level = 1;
        } else if (a[0] == '-' && a[1] == '-') {
            static const char *const valued[] = {
                "--budget-ms", "--budget-fraction", "--controller", "--level", "--adapt",
                "--estimator", "--profile", "--device", "--frames", "--csv", "--repeat",
                "--png-dir", "--clock", "--quality", "--model", "--max-rebuilds", "--margin",
                "--overhead-ms", "--rebuild-ns", "--scale" };
            int known = 0;
            for (size_t k = 0; k < sizeof valued / sizeof *valued; k++)
                known |= !strcmp(a, valued[k]);
            if (!known)
                wss_tool_usage_error(tool, "unknown option %s", a);
            if (i + 1 >= argc)
                wss_tool_usage_error(tool, "%s needs a value", a);
            const char *v = argv[++i];
            char *end = NULL;
            if (!strcmp(a, "--budget-ms") || !strcmp(a, "--budget-fraction")) {
                double x = strtod(v, &end);
                if (!*v || *end || !(x > 0) || !isfinite(x))
                    wss_tool_usage_error(tool, "%s must be a number > 0", a);
                if (!strcmp(a, "--budget-ms"))
                    o->budget = x;
                else
                    o->budget_fraction = x;
            } else if (!strcmp(a, "--margin")) {
                double x = strtod(v, &end);
                if (!*v || *end || !(x >= 1) || !isfinite(x))
                    wss_tool_usage_error(tool, "--margin must be a number >= 1");
                o->margin = x;
            } else if (!strcmp(a, "--scale")) {
                double x = strtod(v, &end);
                if (!*v || *end || !(x > 0) || !isfinite(x))
                    wss_tool_usage_error(tool, "--scale must be a number > 0");
                o->scale = x, o->drift = 0;
            } else if (!strcmp(a, "--overhead-ms") || !strcmp(a, "--rebuild-ns")) {
                double x = strtod(v, &end);
                const int over = !strcmp(a, "--overhead-ms");
                if (!*v || *end || !(over ? x >= 0 : x > 0) || !isfinite(x))
                    wss_tool_usage_error(tool, "%s must be a number %s", a, over ? ">= 0" : "> 0");
                if (over)
                    o->overhead_ms = x;
                else
                    o->rebuild_ns = x;
            } else if (!strcmp(a, "--controller")) {
                if (!strcmp(v, "predictive"))
                    o->kind = WSS_CONTROL_PREDICTIVE;
                else if (!strcmp(v, "reactive"))
                    o->kind = WSS_CONTROL_REACTIVE;
                else if (!strcmp(v, "fixed"))
                    o->kind = WSS_CONTROL_FIXED;
                else
                    wss_tool_usage_error(tool, "--controller must be predictive, reactive or "
                                               "fixed");
            } else if (!strcmp(a, "--level")) {
                char buf[512];
                snprintf(buf, sizeof buf, "%s", v);
                o->nlevels = 0;
                for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
                    if (o->nlevels == WSS_SCENE_MAX_OBJECTS ||
                        wss_tool_parse_long(t, 0, WSS_MAX_LEVELS, &o->level))
                        wss_tool_usage_error(tool, "--level must be L or L,L,... (one per "
                                                   "object) with levels 0 to %d", WSS_MAX_LEVELS);
                    o->levels[o->nlevels++] = (int)o->level;
                }
                if (o->nlevels == 0)
                    wss_tool_usage_error(tool, "--level needs a level");
                o->level = o->levels[0];
            } else if (!strcmp(a, "--adapt")) {
                adapt_given = 1;
                if (!strcmp(v, "uniform"))
                    o->adapt = PLAY_ADAPT_UNIFORM;
                else if (!strcmp(v, "curvature"))
                    o->adapt = PLAY_ADAPT_CURVATURE;
                else if (!strcmp(v, "silhouette"))
                    o->adapt = PLAY_ADAPT_SILHOUETTE;
                else if (!strcmp(v, "auto"))
                    o->adapt = PLAY_ADAPT_AUTO;
                else
                    wss_tool_usage_error(tool, "--adapt must be uniform, curvature, "
                                               "silhouette or auto");
            } else if (!strcmp(a, "--estimator")) {
                if (!strcmp(v, "base"))
                    o->est = WSS_EST_BASE;
                else if (!strcmp(v, "exact"))
                    o->est = WSS_EST_EXACT;
                else if (!strcmp(v, "bounds"))
                    o->est = WSS_EST_BOUNDS;
                else
                    wss_tool_usage_error(tool, "--estimator must be base, exact or bounds");
            } else if (!strcmp(a, "--profile")) {
                if (!strcmp(v, "desktop"))
                    o->profile = WSS_PROFILE_DESKTOP;
                else if (!strcmp(v, "mobile"))
                    o->profile = WSS_PROFILE_MOBILE;
                else
                    wss_tool_usage_error(tool, "--profile must be desktop or mobile");
            } else if (!strcmp(a, "--quality")) {
                if (!strcmp(v, "triangles"))
                    o->quality_error = PLAY_QUALITY_TRIANGLES;
                else if (!strcmp(v, "error"))
                    o->quality_error = PLAY_QUALITY_EDGE;
                else if (!strcmp(v, "detail"))
                    o->quality_error = PLAY_QUALITY_DETAIL;
                else
                    wss_tool_usage_error(tool, "--quality must be triangles, error or detail");
            } else if (!strcmp(a, "--model")) {
                if (!strcmp(v, "online"))
                    o->online = 1;
                else if (!strcmp(v, "calibrated"))
                    o->online = 0;
                else
                    wss_tool_usage_error(tool, "--model must be online or calibrated");
            } else if (!strcmp(a, "--clock")) {
                if (!strcmp(v, "wall"))
                    o->cpu_clock = 0;
                else if (!strcmp(v, "cpu"))
                    o->cpu_clock = 1;
                else
                    wss_tool_usage_error(tool, "--clock must be wall or cpu");
            } else if (!strcmp(a, "--device")) {
                o->device = v;
            } else if (!strcmp(a, "--frames")) {
                if (wss_tool_parse_long(v, 1, 10000000, &o->frames))
                    wss_tool_usage_error(tool, "--frames must be 1 to 10000000");
            } else if (!strcmp(a, "--csv")) {
                o->csv = v;
            } else if (!strcmp(a, "--max-rebuilds")) {
                if (wss_tool_parse_long(v, 0, 1000000, &o->max_rebuilds))
                    wss_tool_usage_error(tool, "--max-rebuilds must be 0 to 1000000");
            } else if (!strcmp(a, "--repeat")) {
                if (wss_tool_parse_long(v, 1, 1000, &o->repeat))
                    wss_tool_usage_error(tool, "--repeat must be 1 to 1000");
            } else {
                o->png_dir = v;
            }
        } else {
            wss_tool_operand(tool, a, &o->in);
        }
    }
    if (!o->in)
        wss_tool_usage_error(tool, "no scene or stream given");
    if (o->repeat < 0)
        o->repeat = o->headless ? 9 : 1;
    if (o->csv && !o->headless)
        wss_tool_usage_error(tool, "--csv needs --headless");
    /* --quality's default: the geometric error removed whenever --adapt is
     * given (uniform included, so the modes are compared on one measure:
     * it gives higher image quality at equal time than the triangle count,
     * RESULTS.md), else the triangles set up on screen as before */
    if (o->quality_error < 0)
        o->quality_error = adapt_given ? PLAY_QUALITY_DETAIL : PLAY_QUALITY_TRIANGLES;
}

