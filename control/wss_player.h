/*
 * WSS player: scenes (objects, lights, a scripted camera path) and the frame
 * controller that picks each object's detail before the frame is drawn, after
 * Tack et al. 2004, section 5.2.4, extended to several objects sharing one
 * budget as a multiple-choice knapsack (Funkhouser and Sequin 1993).
 *
 * Conventions are those of wss_control.h: 0 or a negative WSS_ERR_* code;
 * `char *err, size_t errlen` receive one line naming the file and the line;
 * times in milliseconds; pointers passed in stay owned by the caller.
 */
#ifndef WSS_PLAYER_H
#define WSS_PLAYER_H

#include <stddef.h>
#include <stdint.h>

#include "wss_control.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- scenes */

#define WSS_SCENE_MAX_OBJECTS 64
#define WSS_SCENE_MAX_KEYS 64
#define WSS_SCENE_PATH_MAX 1024

typedef enum WssEase {
    WSS_EASE_LINEAR = 0, /* constant speed between two keys */
    WSS_EASE_SMOOTH,     /* smoothstep: starts and stops at rest */
} WssEase;

/* A keyframe: at `frame`, values v (camera: eye xyz then target xyz; object
 * motion: a translation xyz added to the placement). `ease` shapes the way
 * from this key to the next one. */
typedef struct WssSceneKey {
    int frame;
    double v[6];
    WssEase ease;
} WssSceneKey;

typedef struct WssSceneObject {
    char name[64];                    /* for messages and the CSV */
    char source[WSS_SCENE_PATH_MAX];  /* a mesh file or .wss stream (resolved), or
                                         shape:NAME[:FACES] */
    int levels;                       /* levels to encode a mesh to; default 3 */
    int base_faces;                   /* base mesh faces when encoding; default 0:
                                         the encoder's choice */
    double translate[3];              /* default 0 */
    double rotate_deg, rotate_axis[3];/* default 0 about +Y */
    double scale;                     /* uniform, default 1 */
    double fit;                       /* > 0: first centre the mesh on its bounding box
                                         and scale its diagonal to `fit`; default 0 */
    double pivot[3], fit_scale;       /* what `fit` means for the mesh loaded: set by the
                                         player (wss_scene_object_fit); default 0 and 1 */
    double spin_deg, spin_axis[3];    /* extra rotation per frame about the object's
                                         origin; default 0 */
    int nmoves;                       /* translation keys (added to translate) */
    WssSceneKey moves[WSS_SCENE_MAX_KEYS];
    int appear;                       /* first frame the object exists; default 0 */
    int textured;                     /* 1: drawn textured (planar coordinates) */
    char texture[WSS_SCENE_PATH_MAX]; /* PNG file (resolved), or "" for a checker */
    int checker_size, checker_cell;   /* the generated checker: default 128, 16 */
    float color[3];                   /* diffuse material; default 0.8 0.8 0.8 */
} WssSceneObject;

typedef struct WssScene {
    char name[128];
    int width, height;                /* default 640 x 480 */
    WssRenderShading shading;         /* untextured objects; default smooth */
    double fov_deg;                   /* vertical field of view; default 45 */
    double znear, zfar;               /* default 0.05 and 100 (scene units) */
    int frames;                       /* the path's length: `frames N`, else last key + 1 */
    int nlights;                      /* 0: the design notes' one headlight */
    WssLight lights[WSS_RENDER_MAX_LIGHTS];
    int ncam;                         /* camera keys (at least one) */
    WssSceneKey cam[WSS_SCENE_MAX_KEYS];
    int nobj;
    WssSceneObject obj[WSS_SCENE_MAX_OBJECTS];
} WssScene;

/*
 * Parses scene text. `what` names the text in messages (its file name);
 * relative file names in it are resolved against `dir` (NULL: as given) and
 * "mesh:NAME" against `mesh_dir` (the test-mesh cache; NULL: left as
 * "mesh:NAME").
 * On failure err reads "WHAT:LINE: problem". The format is described at the
 * top of control/scene.c and in the README.
 */
int wss_scene_parse(const char *text, const char *what, const char *dir, const char *mesh_dir,
                    WssScene *sc, char *err, size_t errlen);

/* Reads and parses a scene file (relative names resolved against its folder). */
int wss_scene_read(const char *path, const char *mesh_dir, WssScene *sc, char *err,
                   size_t errlen);

/* Interpolates keys k[0..n-1] (frames ascending) at `frame`: before the first
 * key the first holds, after the last the last holds; between two keys the
 * first one's ease applies. dim values go to out. n >= 1. */
void wss_scene_keys_at(const WssSceneKey *k, int n, int dim, double frame, double *out);

/* The camera at `frame`: look-at from the path (+Y up) and the scene's
 * perspective. */
void wss_scene_camera(const WssScene *sc, double frame, WssCamera *cam);

/* The object's model matrix at `frame` (column-major): translate(T + move) *
 * rotate(spin * frame) * rotate(rotate) * scale(scale * fit_scale) *
 * translate(-pivot). */
void wss_scene_object_model(const WssSceneObject *o, double frame, float model[16]);

/* Sets o's pivot and fit_scale from the bounds lo, hi of its mesh (a no-op
 * when o->fit is 0). */
void wss_scene_object_fit(WssSceneObject *o, const double lo[3], const double hi[3]);

/* 1 when the object exists at `frame` (frame >= appear). */
int wss_scene_object_present(const WssSceneObject *o, int frame);

/* ----------------------------------------------------------- controllers */

typedef enum WssControllerKind {
    WSS_CONTROL_PREDICTIVE = 0, /* estimate, then choose (the paper's section 5.2.4) */
    WSS_CONTROL_REACTIVE,       /* adjust from the last frame's measured time */
    WSS_CONTROL_FIXED,          /* one level throughout */
} WssControllerKind;

/*
 * One decoder operating point of one object: a level and a curvature
 * threshold eps_t (1: uniform subdivision; non-uniform modes add options with
 * eps_t < 1), its predicted cost (Equation 1's bracket, ms, with the
 * profile's scale) and its quality. What quality means is the caller's
 * choice; wss-play offers the predicted triangles set up on screen (default)
 * and the screen-space error removed, P * (1 - 2^-j) for an object covering P
 * pixels at level j (the projected edge length halves with each level).
 */
typedef struct WssOption {
    int level;
    double eps_t;
    double cost_ms;
    double quality;
    double triangles;  /* triangles sent (for reporting) */
} WssOption;

/* The options of one object, cheapest first. Option 0 is always affordable
 * in the sense that the controller never drops an object. */
typedef struct WssOptionList {
    int n;
    const WssOption *opt;
} WssOptionList;

/* The function the player gives the controller to list object i's options
 * for the frame about to be drawn; it fills at most max options into opt and
 * returns how many (or a negative error). */
typedef int (*WssOptionsFn)(void *user, int object, WssOption *opt, int max);

typedef struct WssControlSettings {
    WssControllerKind kind;  /* default predictive */
    double budget_ms;        /* frame budget including control overhead; default 33.3 */
    int fixed_level;         /* level of the fixed controller; default 0 */
    const int *fixed_levels; /* or one level per object (nobj entries, copied by
                                wss_controller_open); default NULL: fixed_level for all */
    double hysteresis;       /* predictive: keep last frame's choice while it fits and the
                                new one's quality is less than (1 + hysteresis) times
                                its quality, both summed over the objects whose choice
                                changes; default 0.05 */
    double react_down;       /* reactive: one level down when the last frame took more
                                than react_down x budget; default 1.0 */
    double react_up;         /* reactive: one level up when the last react_hold frames
                                all took less than react_up x budget; default 0.3 (a
                                level costs up to 4x) */
    int react_hold;          /* default 3 */
    int react_start;         /* reactive: level of the first frame; default 0 */
    int max_options;         /* options per object; default 16 */
    double margin_quantile;  /* predictive: the budget is divided by this quantile of the
                                recent frames' measured / predicted ratios (when above 1),
                                so that the model's own error spread is kept free; default
                                0.75 (levels cost 4x each other: a larger quantile drops
                                levels for errors the 5% tolerance absorbs); 0: no margin */
    int margin_frames;       /* how many recent frames (wss_controller_feedback) the
                                quantile is taken over, at most WSS_MARGIN_MAX_FRAMES;
                                the margin starts after 8; default 64 */
    double margin_fixed;     /* predictive: > 0 holds the margin at this factor (>= 1)
                                from the first frame on, whatever the measured frames
                                say, so that the choices do not follow the host's speed
                                (margin_quantile is then unused); default 0: learned */
} WssControlSettings;

#define WSS_MARGIN_MAX_FRAMES 256

void wss_control_default_settings(WssControlSettings *s);

typedef struct WssController WssController;

/* nobj objects; s is copied. */
int wss_controller_open(WssController **out, const WssControlSettings *s, int nobj);
void wss_controller_close(WssController *c);

/* What one frame's choice was. */
typedef struct WssChoice {
    double predicted_ms;   /* Tfixed + chosen costs (model only, before drawing) */
    double quality;        /* summed quality of the choice */
    double capacity_ms;    /* what was left for the objects: budget / margin - Tfixed -
                              overhead */
    double margin;         /* the safety factor applied (>= 1; 1: none) */
    int kept;              /* 1: hysteresis kept the previous choice */
} WssChoice;

/*
 * Chooses one option per object for the next frame: calls options() for each
 * object (present[i] == 0: the object is skipped and gets choice -1), then
 * picks. tfixed_ms is the frame's fixed cost (scaled), overhead_ms the
 * controller's own cost expected for this frame. choice[i] receives the
 * index into object i's list; the lists stay readable through
 * wss_controller_options until the next call.
 */
int wss_controller_choose(WssController *c, WssOptionsFn options, void *user,
                          const int *present, double tfixed_ms, double overhead_ms,
                          int *choice, WssChoice *info);

/* Object i's options of the last wss_controller_choose. */
WssOptionList wss_controller_options(const WssController *c, int i);

/* The measured time of the frame just drawn (including overhead): the
 * reactive controller's input; the predictive one keeps its ratio to the
 * frame's prediction (predicted_ms + overhead_ms) for its margin. Ignored by
 * the fixed kind. */
void wss_controller_feedback(WssController *c, double measured_ms);

/* The reactive controller's level for the next frame. */
int wss_controller_reactive_level(const WssController *c);

/*
 * The multiple-choice knapsack by greedy upgrades: every object starts at its
 * option 0; then, while some upgrade fits in the capacity, the one with the
 * largest quality gained per ms is taken (an upgrade may jump several
 * options, which walks the upper convex hull of each list). Optimal when
 * each list is convex (gains per ms decreasing) and the last upgrade fills
 * the capacity exactly; in general within the largest single gain of the
 * optimum. Then exchanges of two objects' options (one down, one up) that
 * fit and raise the quality are made while there are any. choice[i]
 * receives the option index. Returns the summed quality.
 */
double wss_knapsack_greedy(const WssOptionList *lists, int n, double capacity_ms, int *choice);

#ifdef __cplusplus
}
#endif

#endif /* WSS_PLAYER_H */
