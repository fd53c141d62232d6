/*
 * WSS control: the rendering-time model of Tack et al. 2004 (Equation 1),
 * device profiles and their automatic calibration (section 4.3), and the
 * workload estimators that predict a frame before it is drawn (sections 4.2
 * and 5.1).
 *
 * Conventions:
 * - functions that can fail return 0 or a negative WSS_ERR_* code
 *   (codec/wss_codec.h); where they take `char *err, size_t errlen` they also
 *   write one line saying what was wrong into that caller-owned buffer (err
 *   may be NULL).
 * - times are in milliseconds; counts are doubles because estimates are not
 *   whole numbers.
 * - pointers passed in stay owned by the caller and are only read during the
 *   call, unless a function says otherwise.
 * - the estimators take no renderer: they cannot read the counters of the
 *   frame they predict (control/tests checks their object file for it).
 */
#ifndef WSS_CONTROL_H
#define WSS_CONTROL_H

#include <stdint.h>
#include <stdio.h>

#include "wss_codec.h"
#include "wss_render.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------ the model */

/* The rendering modes a profile is calibrated for: one per shading and
 * texture setting, since each has its own per-triangle, span and pixel cost.
 * The mobile profile has no bilinear modes. */
typedef enum WssModelMode {
    WSS_MODE_FLAT = 0,
    WSS_MODE_SMOOTH,
    WSS_MODE_TEX_PERSP,           /* texture, perspective-correct, nearest */
    WSS_MODE_TEX_AFFINE,          /* texture, affine, nearest */
    WSS_MODE_TEX_PERSP_BILINEAR,  /* desktop only */
    WSS_MODE_TEX_AFFINE_BILINEAR, /* desktop only */
    WSS_MODE_COUNT
} WssModelMode;

/* The mode that settings s draw in. */
WssModelMode wss_model_mode(const WssRenderSettings *s);

/* "flat", "smooth", "tex-persp", ... ; NULL for an unknown mode. */
const char *wss_model_mode_name(WssModelMode m);

/* 1 when profile p draws mode m. */
int wss_model_mode_supported(WssRenderProfile p, WssModelMode m);

/* Applies mode m to settings s (shading, tex_perspective, tex_bilinear). */
void wss_model_mode_apply(WssModelMode m, WssRenderSettings *s);

/*
 * The parameters of Equation 1 for one object (a workload). Measured ones
 * come from the renderer's counters (wss_workload_from_counters), predicted
 * ones from an estimator.
 */
typedef struct WssWorkload {
    int rejected;      /* 1: rejected whole (a = 0), only Tfixed is paid */
    WssModelMode mode; /* how the object is drawn */
    double V, F;       /* vertices and triangles sent */
    double Vc, Fc;     /* vertices and triangles the clipper makes */
    double pclipped;   /* fraction of V outside the view volume (not lit, not mapped) */
    double pculled;    /* fraction of F + Fc not set up: culled, zero area or outside;
                          (1 - pculled)(F + Fc) is the set-up triangle count */
    double S;          /* spans (rows visited by set-up triangles) */
    double P;          /* pixels reaching the depth test */
    double L;          /* enabled lights */
    double pshaded;    /* fraction of light evaluations that contribute; the paper fixes 0.5 */
    /* Terms beyond the paper's (see wss_model_object_ms): what the measured
     * renderer's time was found to depend on besides set-up triangles, S and P. */
    double Fd;         /* set-up triangles that cover at least one pixel centre: they pay
                          the attribute-plane set-up; the others (most triangles of a fine
                          mesh seen from afar) stop after their box or their edges */
    double Sd;         /* spans holding at least one pixel (span-kernel calls); S - Sd
                          rows are only stepped */
    double light_fast; /* fraction of the lit vertices that take the renderer's
                          one-directional-light fast path (0 or 1 for one object) */
} WssWorkload;

/* The workload the renderer counted for one object drawn with settings s
 * (its mode and lights). pshaded is the counted light_hits / light_evals. */
void wss_workload_from_counters(const WssRenderCounters *k, const WssRenderSettings *s,
                                WssWorkload *w);

/* ------------------------------------------------------ device profiles */

/* 2: the fast lighting path (tvl1), per-mode trd and trn; 3: the drift
 * check's reference ratio (reference), required; 4: the same keys, Tfixed an
 * empty frame's time and the triangle constants (TRD by default) fitted
 * over tall, wide, mesh-order and near-plane shapes besides the square grids
 * (a cached version 3 is calibrated again, not reused) */
#define WSS_DEVICE_PROFILE_VERSION 4

/* A fitted constant with its fit statistics. A constant is significant when
 * |value| >= 3 standard errors. */
typedef struct WssConstant {
    double value;      /* ms per unit (Tfixed: ms) */
    double se;         /* standard error of the value */
    double r2;         /* R^2 of the fit it came from */
    double resid_rms;  /* relative residuals of that fit: root mean square */
    double resid_max;  /* and largest magnitude */
    int n, used;       /* configurations fitted; kept after outlier rejection */
} WssConstant;

/* Equation 1's constants for one renderer profile at one frame size. */
typedef struct WssDeviceProfile {
    int version;                 /* WSS_DEVICE_PROFILE_VERSION */
    WssRenderProfile profile;
    int width, height;           /* frame size calibrated at (Tfixed depends on it) */
    char host[64];               /* host name */
    char build[128];             /* compiler, build type and project version */
    char date[32];               /* UTC, ISO 8601 */
    int runs;                    /* calibration runs (stages) */
    int64_t frames;              /* frames drawn by the calibration */
    double seconds;              /* its wall time */
    double pshaded;              /* pshaded measured while TL was fitted */
    WssConstant tfixed, tmp, tvl, tl;
    WssConstant tvl1;            /* per lit vertex on the one-directional-light fast path,
                                    its light included (replaces TVL + pshaded TL there) */
    int have_mode[WSS_MODE_COUNT];
    WssConstant trf[WSS_MODE_COUNT], trs[WSS_MODE_COUNT], trp[WSS_MODE_COUNT];
    WssConstant trd[WSS_MODE_COUNT]; /* per triangle drawn (Fd): attribute planes */
    WssConstant trn[WSS_MODE_COUNT]; /* per span with pixels (Sd): the span kernel's call */
    double scale;                /* speed factor applied to every prediction (drift
                                    check); 1 after calibration */
    double reference;            /* the drift check's own ratio (measured / predicted)
                                    right after calibration, on the calibrating machine:
                                    the model's error on its reference frames, which the
                                    check divides out so that its scale is a change of
                                    speed only; 1 when unknown */
} WssDeviceProfile;

/* 1 when c is significant (|value| >= 3 se). */
int wss_constant_significant(const WssConstant *c);

/* Equation 1's bracket for one object: the time it adds to a frame. A
 * rejected object costs 0. The profile must have w->mode. Beyond the paper,
 * lit vertices on the fast lighting path cost TVL1 instead of TVL + L pshaded
 * TL, and Fd TRD + Sd TRN are added to the triangle terms (constants that a
 * profile has at 0 add nothing). */
double wss_model_object_ms(const WssDeviceProfile *p, const WssWorkload *w);

/* A frame of n objects: Tfixed once plus each object's bracket, times
 * p->scale. w may be NULL when n is 0. */
double wss_model_frame_ms(const WssDeviceProfile *p, const WssWorkload *w, int n);

/* Writes the profile as versioned plain text (written to a temporary name
 * and renamed). */
int wss_profile_write(const char *path, const WssDeviceProfile *p, char *err, size_t errlen);

/* Reads a profile; WSS_ERR_PARSE for a file that is not one, WSS_ERR_UNSUPPORTED
 * for another version. */
int wss_profile_read(const char *path, WssDeviceProfile *p, char *err, size_t errlen);

/* This host's name and this build's identifier, as profiles record them. */
void wss_profile_host(char *buf, size_t len);
const char *wss_profile_build_id(void);

/* The cached profile's path for this host and build:
 * $XDG_CACHE_HOME/wss/ (or ~/.cache/wss/)
 * deviceVERSION-HOST-BUILDHASH-PROFILE-WxH.profile (VERSION: the format's).
 * Returns 0, or WSS_ERR_LIMIT when it does not fit in len. */
int wss_profile_cache_path(WssRenderProfile profile, int width, int height, char *buf,
                           size_t len);

/* ------------------------------------------------ online refinement */

/* Equation 1's constants as refined online: the parameters are one factor
 * per constant of the calibrated profile (the shared vertex constants and
 * Tfixed, and TRF, TRD, TRS, TRN, TRP per mode), so that the prior is
 * "all factors 1" whatever the constants' magnitudes. */
#define WSS_ONLINE_SHARED 5  /* Tfixed, TMP, TVL, TL, TVL1 */
#define WSS_ONLINE_PER_MODE 5 /* TRF, TRD, TRS, TRN, TRP */
#define WSS_ONLINE_PARAMS (WSS_ONLINE_SHARED + WSS_ONLINE_PER_MODE * WSS_MODE_COUNT)

typedef struct WssModelOnline {
    WssDeviceProfile prior;   /* the calibrated profile (a copy) */
    double lambda;            /* forgetting factor per frame; default 0.98 (a memory of
                                 about 50 frames) */
    double rho;               /* strength of the pull towards the prior, in frames whose
                                 whole time one factor explains; default 0.2 */
    double A[WSS_ONLINE_PARAMS * WSS_ONLINE_PARAMS]; /* forgotten sums of z z^T / y^2 */
    double b[WSS_ONLINE_PARAMS];                     /* and of z y / y^2 */
    double factor[WSS_ONLINE_PARAMS];                /* the current solution, >= 0 */
    int64_t frames;           /* updates taken */
    /* Persistence of the residual (what the constants cannot see: a shared
     * machine's slow episodes, a workload mix that lasts): the last frame's
     * log residual ln(measured / refined prediction) carries over to the next
     * prediction with the gain its own lag-1 autocorrelation earns (an AR(1)
     * predictor on the residuals, forgotten at lambda): 0 for independent
     * noise, near 1 when a slowdown lasts several frames. */
    int persist;              /* 1 (default): apply it; 0: the constants alone */
    double resid;             /* the last frame's log residual, clamped to +-0.5 (of the
                                 prediction without the persistence itself) */
    double r_xy, r_xx;        /* forgotten sums of r_k r_(k-1) and r_(k-1)^2 */
    double gain;              /* r_xy / r_xx clamped to [0, 1] */
    /* Outlier frames: a residual that had to be clamped (unless the frame
     * before was clamped the same way: then the episode lasts), or one that
     * jumped (by more than 0.15 from the frame before's) in a frame whose
     * workload changed class (the shares of its time in Tfixed, the vertex,
     * set-up, span and pixel terms moved by more than half of it), is
     * skipped: the residual before it carries on to the next frame, and it
     * does not enter r_xy, r_xx (the constants still learn from it): it says
     * something about that frame's workload, not about the machine's state
     * (clip-sweep's near-plane frame 201, priced at 1.6 times its time, made
     * the next frame, another workload, 16-38% too cheap). */
    int outliers;             /* 1 (default): as above; 0: every residual carried */
    int clamped;              /* the last residual's clamp: -1, 0 or +1 */
    double last_r;            /* the last residual, outlier or not */
    double share[5];          /* the last frame's shares of its predicted time */
} WssModelOnline;

/* Starts from profile p (copied): every factor 1, so that until the first
 * update wss_model_online_predict equals wss_model_frame_ms(p, ...). The
 * copy's scale stays fixed: the factors and the residual's persistence
 * absorb a change of speed, so a drift check of the caller's profile
 * afterwards does not reach o. */
void wss_model_online_init(WssModelOnline *o, const WssDeviceProfile *p);

/* The frame time (ms) of n objects with the refined constants, like
 * wss_model_frame_ms (Tfixed once, p->scale applied), times the persisting
 * part of the last residual, exp(gain x resid) (see persist). */
double wss_model_online_predict(const WssModelOnline *o, const WssWorkload *w, int n);

/* Takes one drawn frame: the renderer's counters of its n objects (as
 * workloads, wss_workload_from_counters) and its measured time. Recursive
 * weighted least squares with exponential forgetting (weights 1 / measured^2:
 * relative error), regularised towards the prior by rho (not forgotten), and
 * solved with every factor >= 0 (no constant becomes negative). A frame with
 * measured_ms <= 0 or a non-finite time is ignored. */
void wss_model_online_update(WssModelOnline *o, const WssWorkload *w, int n, double measured_ms);

/* The same, told the prediction the frame was controlled with (predicted_ms:
 * from the estimated workloads with o's refined profile or
 * wss_model_online_predict, persistence included). The constants are refined
 * from the counters as above; the residual's persistence then follows the
 * whole prediction's error, the estimator's included (a bias of the estimate
 * that lasts, such as spans under-estimated while a room fills, is carried
 * to the next frame like a slow episode of the machine). predicted_ms <= 0:
 * wss_model_online_update. */
void wss_model_online_update_predicted(WssModelOnline *o, const WssWorkload *w, int n,
                                       double measured_ms, double predicted_ms);

/* The refined constants as a profile (the prior's values times the factors;
 * fit statistics kept from the prior; its scale is the prior's times the
 * persisting residual's factor, so that wss_model_frame_ms of it is
 * wss_model_online_predict). */
void wss_model_online_profile(const WssModelOnline *o, WssDeviceProfile *out);

/* ---------------------------------------------------------- calibration */

typedef struct WssCalibrateSettings {
    WssRenderProfile profile;   /* default desktop */
    int width, height;          /* default 640 x 480 */
    int repeats;                /* frames per configuration, the median is fitted; default 7 */
    int64_t max_triangles;      /* largest triangle count run; default 1000000 */
    unsigned modes;             /* bit m: calibrate mode m; default all the profile has */
    int wall_clock;             /* 1: frames timed by the monotonic wall clock; 0 (default):
                                   by the thread's CPU time, which other processes sharing
                                   the core do not inflate */
    unsigned terms;             /* WSS_TERM_* fitted beyond Equation 1; default
                                   WSS_TERM_DRAWN */
    unsigned shapes;            /* WSS_SHAPES_* the triangle stages draw; default (and 0)
                                   all */
    int tfixed_empty;           /* 1 (default): Tfixed is an empty frame's time, measured;
                                   0: the clipped meshes' intercept (the paper's stage 1) */
    FILE *log;                  /* progress lines, or NULL (default) */
} WssCalibrateSettings;

/* The triangle stages' configurations (each mode's fit of TRF, TRS, TRP is
 * over all those chosen). */
#define WSS_SHAPES_RECT 1u  /* square jittered grids on rectangles, 3 to 500 cells a side */
#define WSS_SHAPES_ANISO 2u /* grids of tall or wide cells: few triangles of many rows,
                               many triangles of a row or two */
#define WSS_SHAPES_MESH 4u  /* jittered tori in mesh order seen whole at three sizes */
#define WSS_SHAPES_NEAR 8u  /* a few large triangles across the near plane (clipped) */
#define WSS_SHAPES_ALL 15u

/* The terms beyond the paper's Equation 1 a calibration may fit (the others
 * stay 0 in the profile, and the model reduces to the paper's). */
#define WSS_TERM_DRAWN 1u   /* Fd TRD */
#define WSS_TERM_SPANS 2u   /* Sd TRN */
#define WSS_TERM_LIGHT 4u   /* the fast lighting path's own TVL1 */
#define WSS_TERM_ALL 7u

void wss_calibrate_default_settings(WssCalibrateSettings *s);

/*
 * Runs section 4.3's procedure on the built-in renderer: a completely clipped
 * mesh with rejection off (TMP), an empty frame (Tfixed); a mesh inside the
 * view with both faces culled and lighting on without lights (TVL); the same
 * with the default light (TL); then per mode the triangle configurations of
 * s->shapes: grids of several triangle counts, sizes and cell shapes, tori in
 * mesh order, triangles across the near plane (TRF, TRS, TRP and the terms
 * of s->terms, TRD by default, fitted together). Each
 * stage is one run: 3 + one per mode. Fits are weighted by 1 / time^2 (they
 * minimise relative error), with outliers beyond 4 robust sigmas rejected.
 * Last, the drift check's reference sequence is timed against the fitted
 * constants with the calibration's clock (the median of three checks): its
 * ratio is stored as out->reference.
 */
int wss_calibrate(const WssCalibrateSettings *s, WssDeviceProfile *out, char *err,
                  size_t errlen);

/* The renderer's counters of each triangle-stage configuration that
 * settings s choose, drawn once in mode m (no timing): what a fit of that
 * mode's constants regresses on. Writes at most max entries to k and returns
 * their count, or a negative WSS_ERR_* code. For tests and benches. */
int wss_calibrate_triangle_counts(const WssCalibrateSettings *s, WssModelMode m,
                                  WssRenderCounters *k, int max);

/* Loads `device` when it is not NULL; else the cached profile for this host
 * and build (profile, size), calibrating and caching one when there is none
 * (with a line on log, which may be NULL). */
int wss_profile_obtain(const char *device, WssRenderProfile profile, int width, int height,
                       FILE *log, WssDeviceProfile *out, char *err, size_t errlen);

/* The drift check: draws a short reference sequence (frames of a torus and
 * a rectangle of triangles, about max_ms of work, 0: 300, at most 1000) and
 * sets p->scale to the median over its frames of measured / predicted (see
 * wss_drift_scale) divided by p->reference (the same ratio measured by the
 * calibration; none when it is not positive), so that a device whose speed
 * changed since calibration (load, clocks) is rescaled and one whose speed
 * did not keeps a scale of 1. *ratio (if not NULL) receives the new scale. */
int wss_profile_drift_check(WssDeviceProfile *p, double max_ms, double *ratio);

/* The same timed by the thread's CPU clock (wall_clock 0) or the monotonic
 * wall clock (1, what wss_profile_drift_check uses). */
int wss_profile_drift_check_clock(WssDeviceProfile *p, double max_ms, int wall_clock,
                                  double *ratio);

/* The drift check's arithmetic: the median of measured[i] / predicted[i]
 * over the n frames whose prediction is positive (predicted without the
 * profile's scale), divided by reference when it is positive (the profile's
 * own ratio at calibration); 0 when there is no such frame. The arrays are
 * not changed. */
double wss_drift_scale(const double *measured, const double *predicted, int n,
                       double reference);

/* ----------------------------------------------------------- fitting */

#define WSS_FIT_MAX 8

typedef struct WssFit {
    int k, n, used;               /* coefficients, samples, samples kept */
    double coef[WSS_FIT_MAX];
    double se[WSS_FIT_MAX];       /* standard errors */
    double r2;                    /* weighted R^2 of the kept samples */
    double resid_rms, resid_max;  /* relative residuals (r / y) of the kept samples */
    unsigned zeroed;              /* wss_fit_nonneg: bit j set when coefficient j was held
                                     at 0 (its se is then the unconstrained fit's) */
} WssFit;

/* Least squares y ~ X b over n samples of k regressors (X row-major n x k;
 * include a column of ones for an intercept). ref: NULL for equal weights,
 * else residuals are taken relative to ref[i] (weights 1 / ref[i]^2; e.g. the
 * whole frame time when y is a part of it).
 * reject: samples whose weighted residual exceeds reject times the robust
 * sigma (1.4826 median absolute residual) are dropped and the fit redone,
 * at most 3 times (0: no rejection). WSS_ERR_INVAL when n <= k or the
 * regressors are collinear. */
int wss_fit_linear(int n, int k, const double *X, const double *y, const double *ref,
                   double reject, WssFit *out);

/* The same with the coefficients whose bit is set in nonneg constrained to
 * be >= 0: while the fit gives one of them a negative value, the most
 * negative is held at 0 (its column dropped) and the others refitted (the
 * active-set idea of Lawson and Hanson's NNLS, 1974, chapter 23, without
 * re-admitting a dropped column: a handful of columns, dropped at most once
 * each). out->coef[j] is then 0 and bit j of out->zeroed set; the fit
 * statistics are the final fit's. Errors as wss_fit_linear's. */
int wss_fit_nonneg(int n, int k, const double *X, const double *y, const double *ref,
                   double reject, unsigned nonneg, WssFit *out);

/* Median of v[0..n-1] (v is reordered). n > 0. */
double wss_median(double *v, int n);

/* ----------------------------------------------------------- estimation */

typedef enum WssEstimatorKind {
    WSS_EST_BOUNDS = 0, /* the bounding box only: the object as the ellipsoid inscribed in it */
    WSS_EST_BASE,       /* section 4.2 on the base mesh, extrapolated to the level (5.1),
                           with the clipping terms counted per level */
    WSS_EST_EXACT,      /* every triangle of the mesh drawn: transform, clip, cull, rows
                           and areas, without rasterising */
    WSS_EST_COUNT
} WssEstimatorKind;

const char *wss_estimator_name(WssEstimatorKind e);

/* One object as an estimator sees it. */
typedef struct WssEstimateObject {
    int32_t nv, nf;
    const float *pos;      /* 3 * nv object coordinates: the base mesh (WSS_EST_BASE),
                              the mesh drawn (EXACT), unused by BOUNDS when bounds is set */
    const int32_t *tri;    /* 3 * nf, counter-clockwise front faces */
    const float *bounds;   /* 6 floats lo xyz, hi xyz of the drawn mesh, or NULL */
    const float *model;    /* model matrix (column-major), NULL: identity */
    int levels;            /* Loop levels between pos/tri and the mesh drawn (BASE, BOUNDS) */
    /* vertices and triangles of the mesh drawn when known (a semi-regular
     * mesh's nv[L], nf[L]); 0: F x 4^L and V = F / 2 */
    int64_t draw_nv, draw_nf;
    WssModelMode mode;
    /* the mesh drawn itself (draw_nv x 3 positions, draw_nf x 3 indices), or
     * NULL: wss_estimate_auto may then estimate it exactly; WSS_EST_BASE
     * walks the children of the base triangles near the near plane in it when
     * its triangles are listed base triangle by base triangle (a semi-regular
     * level: draw_nf == nf x 4^levels; see wss_estimate) */
    const float *draw_pos;
    const int32_t *draw_tri;
    /* 2 x nf floats: how far the mesh drawn strays from each base triangle,
     * in object units, and how far of that out of its plane
     * (wss_estimate_surface_offsets of the same object and level), or NULL:
     * each triangle's longest edge, a bound that Loop smoothing with details
     * of a fraction of an edge keeps */
    const float *tri_offset;
} WssEstimateObject;

typedef struct WssEstimator WssEstimator;

/* A context holding the per-vertex scratch buffers (grown on demand). */
int wss_estimator_open(WssEstimator **out);
void wss_estimator_close(WssEstimator *e);

/* Which of the counts beyond Equation 1 the estimates carry: WSS_TERM_DRAWN
 * (Fd) and WSS_TERM_SPANS (Sd); both after wss_estimator_open. A count not
 * asked for is left 0, and the base-mesh estimator then skips its Poisson
 * extrapolation (two exponentials per base triangle); every other count is
 * the same to the last bit. A profile that prices neither (the default,
 * Equation 1's own terms: wss_profile_terms) needs neither. */
void wss_estimator_set_terms(WssEstimator *e, unsigned terms);

/* The WSS_TERM_DRAWN / WSS_TERM_SPANS terms profile p prices (a TRD or TRN
 * of some mode not 0). */
unsigned wss_profile_terms(const WssDeviceProfile *p);

/* Predicts the workload of drawing o with camera cam and settings s (frame
 * size, profile, culling, lights, object rejection). Uses nothing but its
 * arguments. The mesh is taken to carry texture coordinates exactly when
 * o->mode is a texture mode (which decides the renderer's lighting path).
 * WSS_EST_BASE with o->draw_pos and o->draw_tri given (draw_nf == nf x
 * 4^levels, children listed base triangle by base triangle) and the box of
 * the mesh drawn across the near plane: the base triangles within a margin
 * of the near plane (from o->tri_offset) are replaced by
 * their children in the mesh drawn, each counted as a base triangle at level
 * 0, or as WSS_EST_EXACT counts it where a plane cuts it (there the base mesh
 * is not the surface drawn, and 1 / w^2 magnifies the difference); elsewhere,
 * and for every object not crossing the near plane, the counts are the same
 * to the last bit as without draw_pos. */
int wss_estimate(WssEstimator *e, WssEstimatorKind kind, const WssEstimateObject *o,
                 const WssCamera *cam, const WssRenderSettings *s, WssWorkload *out);

/* How many base triangles the last wss_estimate on e counted on their
 * children in the mesh drawn (the near-plane path above; 0: the estimate is
 * the one without draw_pos, and levels derived from it keep its accuracy). */
int32_t wss_estimator_near_triangles(const WssEstimator *e);

/* 1 when the box of the mesh drawn (o->bounds, else the box of o->pos), seen
 * with camera cam and o->model, has corners on both sides of the near plane:
 * the objects for which WSS_EST_BASE reads o->draw_pos. */
int wss_estimate_near_plane(const WssEstimateObject *o, const WssCamera *cam,
                            const WssRenderSettings *s);

/* offset[2f] (2 x nf floats, caller-owned): the largest distance of a vertex
 * of the mesh drawn (o->draw_pos, o->draw_tri, listed base triangle by base
 * triangle: draw_nf == nf x 4^levels) over base triangle f (o->pos, o->tri)
 * from that triangle, and offset[2f + 1] the largest from its plane, in
 * object units, rounded up: what WssEstimateObject.tri_offset takes. A property of the decoded meshes, not
 * of the view: compute it once per object and level. WSS_ERR_INVAL when o
 * does not have that layout. */
int wss_estimate_surface_offsets(const WssEstimateObject *o, float *offset);

/* What wss_estimate_auto chose for an object (log it as its name). */
typedef enum WssEstimateChoice {
    WSS_CHOICE_REJECTED = 0, /* wholly outside: the rejection test alone, a = 0 */
    WSS_CHOICE_BOUNDS,       /* the bounding volume: the object is so cheap that even that
                                estimate's expected error (35% of its time) is under target */
    WSS_CHOICE_BASE_INSIDE,  /* base mesh, wholly inside the view: no clipping terms */
    WSS_CHOICE_BASE,         /* base mesh with the clipping terms (partly clipped) */
    WSS_CHOICE_EXACT,        /* every triangle: base extrapolation too coarse for target */
    WSS_CHOICE_COUNT
} WssEstimateChoice;

const char *wss_estimate_choice_name(WssEstimateChoice c);

/*
 * "Model no more than a scene needs": the cheapest estimate of o whose
 * predicted error stays under target (a fraction of the frame budget
 * budget_ms, e.g. 0.02 for 2%). In order: the box rejection test (an object
 * wholly outside costs nothing more); the bounding volume when its expected
 * error (35% of the object's time it predicts) is under target x budget_ms;
 * the base mesh when o->levels > 0, with the clipping terms only when the box
 * crosses a view plane; the exact estimator when the base extrapolation's
 * expected error (7% of the object's time inside the view, 12% partly
 * clipped) exceeds target x budget_ms and the mesh drawn is at hand
 * (o->draw_pos and o->draw_tri, or o->levels == 0: pos is the mesh drawn).
 * Lighting terms are 0 without lights. p: the device profile (for the
 * object's predicted time); *choice (may be NULL) receives the choice.
 */
int wss_estimate_auto(WssEstimator *e, const WssEstimateObject *o, const WssCamera *cam,
                      const WssRenderSettings *s, const WssDeviceProfile *p, double target,
                      double budget_ms, WssWorkload *out, WssEstimateChoice *choice);

#ifdef __cplusplus
}
#endif

#endif /* WSS_CONTROL_H */
