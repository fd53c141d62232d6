/* wss-play's command line: its options and their parsing. */
#ifndef WSS_PLAY_ARGS_H
#define WSS_PLAY_ARGS_H

#include "wss_player.h"

#define PLAY_TOOL "wss-play"

/* What the command line asks for (defaults in play_parse_args). */
typedef struct Options {
    const char *in, *csv, *png_dir, *device;
    double budget, budget_fraction;
    WssControllerKind kind;
    long level, frames, repeat;
    long max_rebuilds; /* --max-rebuilds: adapted meshes rebuilt a frame at most (0: no limit) */
    int nlevels, levels[WSS_SCENE_MAX_OBJECTS]; /* --level L,L,... per object */
    WssEstimatorKind est;
    WssRenderProfile profile;
    int headless, json, pin, drift, cpu_clock, per_level, quality_error;
    int budget_predicted; /* 1: --budget-fraction of the predicted top level, not measured */
    int online; /* 1: Equation 1's constants refined online from the frames drawn */
    int adapt;  /* PlayAdaptMode (play_adapt.h): 0 uniform */
    /* the host's measurements taken out of the choices (with --model
     * calibrated --no-drift, each budget then draws the same meshes on any
     * machine state): --margin, the predictive controller's safety factor
     * held (0: learned); --overhead-ms, the control overhead each frame's
     * choice expects (< 0: the last frames' measured median); --rebuild-ns,
     * an adapted mesh's rebuild priced per triangle (< 0: measured) */
    double margin, overhead_ms, rebuild_ns;
    double scale; /* --scale: predictions scaled by it, no drift check (0: not given) */
} Options;

/* Parses argv into o; --help prints the usage and exits 0, bad usage exits 2
 * with one line naming the problem. */
void play_parse_args(int argc, char **argv, Options *o);

#endif
