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
} Options;

/* Parses argv into o; --help prints the usage and exits 0, bad usage exits 2
 * with one line naming the problem. */
void play_parse_args(int argc, char **argv, Options *o);

#endif
