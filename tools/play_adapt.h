/* wss-play's non-uniform path (--adapt): an object's operating points made
 * of the non-uniform and view-dependent selections of codec/wss_adapt.h,
 * priced for the controller by control/wss_adapt_control.h, and the mesh of
 * the chosen one built for drawing (Tack et al. 2004, sections 5.2.2-5.2.4). */
#ifndef WSS_PLAY_ADAPT_H
#define WSS_PLAY_ADAPT_H

#include "play_objects.h"
#include "wss_adapt.h"
#include "wss_adapt_control.h"

typedef enum PlayAdaptMode {
    PLAY_ADAPT_UNIFORM = 0, /* the uniform levels only (no adapt context) */
    PLAY_ADAPT_CURVATURE,   /* static non-uniform: every level at every eps_t (curvature
                               criterion), the uniform levels among them (eps_t = 1) */
    PLAY_ADAPT_SILHOUETTE,  /* view-dependent: the same with silhouette splits, back-facing
                               and out-of-frustum patches dropped, for this frame's camera */
    PLAY_ADAPT_AUTO,        /* both lists together: the controller chooses, per object and
                               frame, whether view dependence pays */
} PlayAdaptMode;

/* The names --adapt takes and the CSV writes. */
const char *play_adapt_mode_name(PlayAdaptMode m);

/* An option's workload as the terms Equation 1 multiplies by the profile's
 * constants (wss_model_object_ms's order): V + Vc, (1 - pclipped) V, the
 * set-up triangles (1 - pculled)(F + Fc), Fd, S, Sd, P. */
#define PLAY_ADAPT_TERMS 7

/* What the pricing of one option keeps for the next frames. */
typedef struct PlayAdaptPrice {
    double T[PLAY_ADAPT_TERMS];    /* its terms at the reference workloads */
    double quality;                /* its quality at the reference workloads */
    WssAdaptWorkloadInfo info;     /* the levels its terms came from */
    double twin_F;                 /* > 0: view-dependent, culling as its static twin of
                                      this many triangles */
    double twin_V;                 /* ... and clipping as the twin's vertices (its count) */
    int exact;                     /* 1: a uniform level (eps_t 1, static): priced exactly */
} PlayAdaptPrice;

/* Default tolerance of the pricing cache (PlayAdapt.price_tol): two levels'
 * span ratios closer than this are mixed to first order (see term_factor in
 * play_adapt.c: relative error below tol^2 / 8), else by their power law. */
#define PLAY_ADAPT_PRICE_TOL 0.05

/* Default tolerance of the standing frontier (PlayAdapt.front_tol): the
 * options given out last are priced alone, not found again among every
 * option, while no option's cost can have moved against another's, nor one
 * quality against another, by more than this share (front_stale in
 * play_adapt.c). */
#define PLAY_ADAPT_FRONT_TOL 0.1

typedef struct PlayAdapt {
    PlayAdaptMode mode;
    WssAdapt *a;
    int levels;
    double centre[3], radius;      /* sphere around the object's bounding box (its own
                                      coordinates) */
    WssAdaptOption *stat;          /* static options, listed once at open (offered in
                                      curvature and auto modes; the twins of the
                                      view-dependent ones in every mode) */
    int nstat;
    WssAdaptOption *twins;         /* the same by level, then eps_t (the pricing's twins) */
    int utwin[WSS_MAX_LEVELS + 1]; /* index in twins of each level's eps_t = 1 (-1: none) */
    WssAdaptOption *vd;            /* view-dependent options, listed for vd_view */
    int nvd, have_vd;
    WssAdaptParams vd_view;
    int64_t vd_lists;              /* how many times they were listed */
    WssAdaptLister *lister;        /* ... incrementally (silhouette and auto modes) */
    int64_t vd_recounted;          /* base triangles counted again over the listings */
    WssAdaptOption *in;            /* this frame's options before pricing */
    int nin;
    WssOption *priced;             /* ... priced, cheapest first */
    int *src;                      /* index into `in` of each priced option */
    int *keep;                     /* index into `priced` of each option given out */
    int *out_src;                  /* index into `in` of each option given out */
    int nout;
    int cap;                       /* room of in, priced, src, keep */
    /* the drawn mesh of the last play_adapt_mesh that built one */
    WssRenderMesh m;
    float bounds[6];
    float *uv;
    int32_t *xpos;
    int32_t buf_nv;
    int64_t builds, rebuilds;      /* meshes asked for, and those rebuilt */
    WssAdaptOption built;          /* the static option pa->m was last built for */
    int have_built;                /* 1: pa->m holds it (a static adapted mesh) */
    /* auto mode's price of view dependence itself (price_overhead 1, set by the
     * player; 0 by default, which keeps the lists deterministic): what
     * listing the counts and keeping a view-dependent mesh cost a frame,
     * from measured times and the rate at which the view moves */
    int price_overhead;
    double vd_list_ms;             /* running mean of one listing's time */
    double vd_rate;                /* running mean of listings per frame */
    double vd_build_ms, vd_build_tris; /* view-dependent meshes rebuilt: time and
                                      triangles, summed (price_overhead only) */
    double vd_check_ms;            /* ... and kept: time summed over vd_checks frames */
    int64_t vd_checks;
    WssAdaptParams move_view;      /* the view at the last move (view_moved) */
    int have_move;
    double move_rate;              /* running mean of frames whose view moved by more than
                                      half WSS_ADAPT_LAG_ANGLE since the last such frame:
                                      the rate a view-dependent mesh is listed and rebuilt
                                      at, whatever is drawn */
    int static_streak;             /* frames drawn in a row without view dependence */
    int since_list;                /* frames since the last listing */
    /* The pricing cache (play_adapt_options, price_options in play_adapt.c):
     * an option is priced from scratch when it is new to the list or reads
     * a uniform level whose reference (its workload when last priced so)
     * cannot be followed (it changed between rejected and drawn, or a term
     * was 0); otherwise its terms follow those of the levels they came from
     * and are priced with this frame's profile. price_tol 0: only unchanged
     * levels reuse the prices, and the list is then bit for bit the one
     * priced from scratch. */
    double price_tol;              /* PLAY_ADAPT_PRICE_TOL after play_adapt_open */
    int have_ref, ref_levels, ref_quality;
    int in_valid;                  /* `in` holds the current list */
    int order_valid;               /* priced / src hold the last order of `in` */
    int fresh_from;                /* options of `in` from this index on are new */
    double ref_T[WSS_MAX_LEVELS + 1][PLAY_ADAPT_TERMS];
    double ref_q[WSS_MAX_LEVELS + 1]; /* the uniform levels' qualities there */
    int ref_rejected[WSS_MAX_LEVELS + 1];
    PlayAdaptPrice *price;         /* per option of `in` */
    int nout_priced;               /* options priced (those within max_level) */
    int64_t pricings, reuses;      /* options priced from scratch, and by the cache */
    /* The standing frontier (with prune): the options last given out, found
     * among every option, are priced alone on later frames while the
     * uniform levels' terms, the profile's constants and the qualities
     * moved against each other by at most front_tol since (front_stale in
     * play_adapt.c); front_tol 0 or price_tol 0: every frame finds it. */
    double front_tol;              /* PLAY_ADAPT_FRONT_TOL after play_adapt_open */
    int front_valid, nfront, front_max, front_quality, front_levels;
    int *front_src;                /* index into `in` of each option of the frontier */
    WssAdaptOption *front_in;      /* ... its option and price, copied in that order */
    PlayAdaptPrice *front_price;
    double front_T[WSS_MAX_LEVELS + 1][PLAY_ADAPT_TERMS];
    double front_coef[WSS_MAX_LEVELS + 1][8];
    double front_uq[WSS_MAX_LEVELS + 1];
    double front_add[2];           /* auto mode's added costs then (listing, per triangle) */
    int64_t front_finds, front_hits; /* frames that found the frontier, and that priced it alone */
    int off_pick;                  /* index into `in` of the option given out of view */
    int64_t off_hits;              /* frames given it (every level rejected, pruned) */
    /* --quality detail: the error each static option removes (world units^3,
     * wss_adapt_errors_removed), parallel to twins, and this frame's screen
     * scale (pixels per object unit, set by the player before each
     * play_adapt_options) */
    WssAdaptErrors err;
    double *removed;
    double px_per_unit;
} PlayAdapt;

/* What the controller maximises (wss-play --quality). */
enum {
    PLAY_QUALITY_TRIANGLES = 0, /* triangles predicted set up on screen */
    PLAY_QUALITY_EDGE = 1,      /* pixels x (1 - edge length share): P (1 - sqrt(F0 / T)) */
    PLAY_QUALITY_DETAIL = 2,    /* the geometric error removed, on screen (play_detail_quality) */
};

/* The detail quality of an option that removes `removed` (world units^3 of
 * an object of surface `area`, wss_adapt_errors_removed) and covers P pixels,
 * at px_per_unit pixels per object unit: P x the mean error removed in
 * pixels, P px_per_unit removed / area. Uniform and non-uniform options of
 * every object are measured alike, so the controller's knapsack over objects
 * maximises the error removed from the frame. */
double play_detail_quality(double P, double px_per_unit, double removed, double area);

/* Pixels per object unit at the object's bounding box centre (bounds: lo
 * xyz, hi xyz in its own coordinates; model its model matrix) for a picture
 * `height` pixels high: the projection's focal length in pixels over the
 * eye's distance to the centre in object units (at least the box's half
 * diagonal, so an object around the eye is not scaled without bound). */
double play_pixels_per_unit(const WssCamera *cam, int height, const float model[16],
                            const float bounds[6]);

/* Opens the adapt path of po (loaded with keep_sr) up to its top level; mode
 * PLAY_ADAPT_UNIFORM leaves pa empty. */
int play_adapt_open(PlayAdapt *pa, PlayAdaptMode mode, const PlayObject *po);
void play_adapt_close(PlayAdapt *pa);

/* The camera seen from the object: the eye and the six frustum planes in the
 * object's own coordinates (model: the object's model matrix, column-major),
 * as wss_adapt's view-dependent parameters take them. */
void play_adapt_view(const WssCamera *cam, const float model[16], WssAdaptParams *view);

/*
 * The controller's options of the object for this frame: the mode's options
 * (view-dependent ones listed again only when the view moved by more than
 * half WSS_ADAPT_LAG_ANGLE seen from the object), priced by
 * wss_adapt_control_options on ci (its uniform workloads are this frame's
 * estimates), then, with prune, kept only where the quality rises with the
 * cost (an option costing more than a cheaper one for no more quality is
 * never chosen by the predictive controller; the fixed and reactive ones
 * pick by level and need every option), and thinned to `max` spread evenly
 * in log cost when more remain (cheapest and dearest kept). Quality:
 * quality_error PLAY_QUALITY_TRIANGLES, the triangles predicted set up on
 * screen; PLAY_QUALITY_EDGE, P (1 - sqrt(F0 / T)); PLAY_QUALITY_DETAIL, the
 * geometric error the option removes on screen (play_detail_quality, at
 * pa->px_per_unit). A
 * view-dependent option gets the quality of the static option it refines the
 * visible surface like (same level, highest eps_t not above its own): it
 * draws the same triangles where they are seen. With price_overhead, each
 * view-dependent option also costs what keeping it costs a frame: the
 * listing and a rebuild of its triangles (the measured time of one listing,
 * and of a rebuild per triangle) at the rate the view moves (move_rate,
 * counted every frame whatever is drawn, so a cost learned from one frame's
 * rebuild is not charged to every frame), and the measured time of a frame
 * that keeps the mesh (its lag check); and while the object has been drawn without view
 * dependence for 8 frames the counts are listed at most every 8th frame (so
 * choosing static saves the listing too). With prune, the options given
 * out stand as the frontier on later frames, priced alone (by the cache, as
 * the whole list would price them), while the uniform levels' terms, the
 * profile's constants and the qualities move against each other by at most
 * front_tol (a factor common to all of them changes no choice); else every
 * option is priced and the frontier found again. Returns the count written
 * (at most max) or a negative code; play_adapt_source maps them back.
 */
int play_adapt_options(PlayAdapt *pa, const WssAdaptControlInput *ci, const WssAdaptParams *view,
                       int quality_error, int prune, WssOption *opt, int max);

/* Asks the processor for the lines the next play_adapt_options of pa reads
 * when its frontier stands (the context, the frontier's options and prices,
 * the uniform levels' entries): a player calls it before the object's
 * uniform estimate, whose time then hides the misses the frame's drawing
 * left (those, not the arithmetic, were most of the pricing's time). */
void play_adapt_prefetch(const PlayAdapt *pa);

/* The operating point of option k of the last play_adapt_options. */
const WssAdaptOption *play_adapt_source(const PlayAdapt *pa, int k);

/* The mesh to draw for operating point o: the uniform level's own mesh for a
 * static option at eps_t = 1, else wss_adapt_build's (for `view` when o is
 * view-dependent), with bounds, and texture coordinates (textured) or
 * fixed-point positions (mobile) made when it was rebuilt. *rebuilt: 1 when
 * a new selection was built. The mesh stays valid until the next call. */
int play_adapt_mesh(PlayAdapt *pa, const PlayObject *po, const WssAdaptOption *o,
                    const WssAdaptParams *view, int textured, int mobile,
                    const WssRenderMesh **m, int *rebuilt);

/*
 * Rebuilds spread over frames. A budget step can switch many objects to
 * adapted options in one frame, and each switch rebuilds a mesh (about 0.2 ms
 * with cold caches) that the controller's expected overhead, the median of
 * the last frames', does not know of. So a frame makes the rebuilds its
 * choice asks for only while their expected time fits in the frame's slack
 * (the controller's capacity less the chosen options' cost), the objects that
 * have waited longest first (then in object order), at least one a frame and
 * at most PLAY_ADAPT_REBUILDS_MAX; an object whose turn has not come keeps a
 * mesh it has (play_adapt_substitute) and waits. need[i]: 1 when object i's
 * choice needs a rebuild; cost[i] its expected time (ms; may be infinite);
 * wait[i] the frames it has waited (the caller's: reset when it is rebuilt,
 * raised when deferred). defer[i] receives 1 for each rebuild left for a later
 * frame. Returns the rebuilds made now.
 */
#define PLAY_ADAPT_REBUILDS_MAX 4
int play_adapt_plan_rebuilds(int n, const int *need, const double *cost, const int *wait,
                             double slack_ms, int max_rebuilds, int *defer);

/* Whether option o needs pa to build a new mesh: a static adapted option
 * (eps_t < 1) other than the one pa->m holds. View-dependent options are not
 * spread (their meshes follow the view, wss_adapt_build's lag). */
int play_adapt_needs_rebuild(const PlayAdapt *pa, const WssAdaptOption *o);

/* What an object whose rebuild waits draws instead: among the mesh pa holds
 * (pa->built, when it has one) and the uniform levels 0..levels, the dearest
 * whose cost (cost[] of the uniform levels, built_cost of the built option)
 * is at most the chosen option's chosen_cost, else the cheapest; writes it
 * to *o and its cost to *o_cost. Returns 1 when it is the built mesh. */
int play_adapt_substitute(const PlayAdapt *pa, const double *cost, int levels, double built_cost,
                          double chosen_cost, WssAdaptOption *o, double *o_cost);

/*
 * Rebuilds priced into the frame that makes them: each of the n options of
 * the last play_adapt_options (opt, in its order) that needs a rebuild
 * (play_adapt_needs_rebuild) costs ms_per_tri x its triangles more (the
 * measured time of a rebuild per triangle: a level-4 figure7 head of 90,000
 * triangles rebuilds in about 1.2 ms, a quarter of a 5 ms frame), so the
 * controller steps to another adapted mesh only when what it gains is worth
 * the rebuild within the budget, and keeps the mesh it has otherwise. The
 * list is then put cheapest first again and, with prune, options no better
 * than a cheaper one are left out; play_adapt_source follows. Returns the
 * new count. ms_per_tri <= 0: nothing changes.
 */
int play_adapt_charge_rebuilds(PlayAdapt *pa, WssOption *opt, int n, double ms_per_tri, int prune);

/* What play_adapt_charge_rebuilds adds to option o's cost (0 when it needs no
 * rebuild). */
double play_adapt_rebuild_charge(const PlayAdapt *pa, const WssAdaptOption *o, double ms_per_tri);

#endif
