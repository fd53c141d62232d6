/*
 * WSS adapt control: the non-uniform operating points of one object
 * (codec/wss_adapt.h's wss_adapt_options) as the frame controller's option
 * list (wss_player.h), priced with Equation 1 (Tack et al. 2004, section 4)
 * on a workload made for each non-uniform mesh, as section 5.2.4 asks.
 *
 * Conventions are those of wss_control.h: 0 or a negative WSS_ERR_* code,
 * times in milliseconds, pointers passed in stay owned by the caller and are
 * only read during the call.
 */
#ifndef WSS_ADAPT_CONTROL_H
#define WSS_ADAPT_CONTROL_H

#include "wss_adapt.h"
#include "wss_control.h"
#include "wss_player.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How an option's spans (S, Sd) and pixels (P) are priced. */
typedef enum WssAdaptSpanRule {
    WSS_ADAPT_SPANS_BY_TRIANGLES = 0, /* default: S and Sd by the option's triangle count, a
                                         power law between the uniform levels bracketing it;
                                         P of its uniform level */
    WSS_ADAPT_SPANS_EPS_SWITCH,       /* section 5.2.3's rule: the base mesh's below
                                         eps_switch, the uniform level's from it on */
} WssAdaptSpanRule;

/* What the options are priced with. */
typedef struct WssAdaptControlInput {
    const WssDeviceProfile *profile; /* Equation 1's constants; must have the workloads' mode */
    const WssWorkload *uniform;      /* uniform[j], j = 0..max_level: the workload of uniform
                                        level j (estimated or measured, as the player has it
                                        for its uniform options); uniform[0] is the base mesh */
    int max_level;                   /* levels 0..max_level are priced; others are skipped */
    double eps_switch;               /* eps' (WSS_ADAPT_SPANS_EPS_SWITCH only): an option with
                                        eps_t below it takes S and P from the base mesh, from
                                        it on from its uniform level; default 0.5 (bunny00
                                        and elephant, RESULTS.md) */
    WssAdaptSpanRule span_rule;      /* default WSS_ADAPT_SPANS_BY_TRIANGLES */
    double pculled_vd;               /* pculled of view-dependent options (back-facing base
                                        triangles are dropped, the rest still culls); default
                                        0.45 (38-53% measured); < 0: as without */
    double scale;                    /* factor on every cost (the profile's drift scale);
                                        default 1 */
    const WssAdaptOption *twins;     /* static options (wss_adapt_options without eye)
                                        sorted by level, then eps_t ascending, or NULL
                                        (default): when given, a view-dependent option's
                                        pculled follows from its static twin (same level,
                                        highest eps_t not above its own) instead of
                                        pculled_vd: the triangles it drops are back-facing or
                                        outside the view, which the twin would have culled,
                                        so culled = max(0, twin culled - dropped), and
                                        likewise its vertices outside the frustum
                                        (pclipped); and its spans and pixels are the twin's
                                        (what is seen is refined alike) */
    int ntwins;
} WssAdaptControlInput;

/* The static twin of option o in ci->twins: the same level, the highest
 * eps_t not above o's; NULL if none. */
const WssAdaptOption *wss_adapt_control_twin(const WssAdaptControlInput *ci,
                                             const WssAdaptOption *o);

/* Defaults above; profile and uniform NULL, max_level 0. */
void wss_adapt_control_default_input(WssAdaptControlInput *ci);

/*
 * The workload of option o: V and F from its analytic counts; S, Sd and P
 * by ci->span_rule; the per-triangle fractions (clipped, culled, drawn, the
 * clipper's output) from the uniform level whose triangle count is nearest
 * o's (log scale); pculled = pculled_vd with view dependence. An option at
 * eps_t = 1 without view dependence is uniform level o->level: its workload
 * is uniform[o->level], unchanged.
 */
int wss_adapt_control_workload(const WssAdaptControlInput *ci, const WssAdaptOption *o,
                               WssWorkload *w);

/* Which uniform levels an option's workload was made from (for a caller that
 * re-prices a list when the uniform workloads move a little: each term then
 * follows the levels it came from). */
typedef struct WssAdaptWorkloadInfo {
    int density;         /* Vc, Fc, Fd, pclipped: the level of nearest triangle density */
    int span_lo, span_hi;/* S and Sd: between these two levels ... */
    double span_t;       /* ... at this power-law weight (0: span_lo's) */
    int pixels;          /* P: the option's level, or the base mesh's (eps' rule) */
    int culled;          /* pculled (and, view-dependent, pclipped): density, or the level
                            of the static twin's density */
} WssAdaptWorkloadInfo;

/* wss_adapt_control_workload, also saying in *info (if not NULL) which
 * levels each term came from; for eps_t = 1 without view dependence every
 * field names o->level. */
int wss_adapt_control_workload_info(const WssAdaptControlInput *ci, const WssAdaptOption *o,
                                    WssWorkload *w, WssAdaptWorkloadInfo *info);

/*
 * The controller's list for in[0..n-1] (at most max_out; options above
 * ci->max_level are skipped): cost_ms = Equation 1's bracket times scale,
 * triangles = the analytic count, and quality the controller's rule
 * P (1 - 2^-j) generalised to any triangle count T of an object of F0 base
 * triangles: P (1 - sqrt(F0 / T)), the screen-space edge length of a mesh
 * of T triangles spread evenly (exactly P (1 - 2^-j) at T = 4^j F0), with P
 * the pixels of the uniform level. Sorted cheapest first (ties: higher
 * quality, then higher eps_t first); src, if not NULL, receives for each
 * output its index in `in` (which carries view_dependent, absent from
 * WssOption). Returns the number written or a negative code.
 */
int wss_adapt_control_options(const WssAdaptControlInput *ci, const WssAdaptOption *in, int n,
                              WssOption *out, int *src, int max_out);

#ifdef __cplusplus
}
#endif

#endif /* WSS_ADAPT_CONTROL_H */
