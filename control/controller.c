/* The frame controllers. Predictive: Tack et al. 2004, section 5.2.4 (the
 * workload estimated on the base mesh before the frame, Equation 1 turned
 * into a choice of decoder parameters), with one budget shared by several
 * objects solved as a multiple-choice knapsack by greedy benefit per cost
 * (Funkhouser and Sequin 1993, section 4) and a hysteresis band against level
 * flicker. Reactive: the next level from the last measured frame time, the
 * rule of dynamic-resolution systems, kept as the baseline the paper argues
 * against. Fixed: one level. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wss_player.h"

struct WssController {
    WssControlSettings s;
    int nobj;
    WssOption *opt;     /* nobj x max_options */
    int *nopt;          /* options listed per object (0: absent this frame) */
    int *prev_level;    /* the last choice per object: level and eps_t, -1 none */
    double *prev_eps;
    int *prev_idx, *alt; /* scratch choices */
    int *fixed;          /* the fixed controller's level per object */
    WssOptionList *lists;
    int react_level, react_good, max_level;
    /* the margin's history: measured / predicted of the last frames (a ring) */
    double ratio[WSS_MARGIN_MAX_FRAMES];
    int nratio, head;
    double expected;     /* the last choice's predicted frame, overhead included */
};

void wss_control_default_settings(WssControlSettings *s)
{
    memset(s, 0, sizeof *s);
    s->kind = WSS_CONTROL_PREDICTIVE;
    s->budget_ms = 1000.0 / 30.0;
    s->fixed_level = 0;
    s->hysteresis = 0.05;
    s->react_down = 1.0;
    s->react_up = 0.3;
    s->react_hold = 3;
    s->react_start = 0;
    s->max_options = 16;
    s->margin_quantile = 0.75;
    s->margin_frames = 64;
}

int wss_controller_open(WssController **out, const WssControlSettings *s, int nobj)
{
    *out = NULL;
    if (!s || nobj < 0 || s->max_options < 1 || s->hysteresis < 0 || s->hysteresis >= 1 ||
        s->react_hold < 1 || !(s->budget_ms > 0) || !(s->margin_quantile >= 0) ||
        s->margin_quantile > 1 || s->margin_frames < 1 || s->margin_frames > WSS_MARGIN_MAX_FRAMES ||
        !(s->margin_fixed == 0 || (s->margin_fixed >= 1 && isfinite(s->margin_fixed))))
        return WSS_ERR_INVAL;
    WssController *c = calloc(1, sizeof *c);
    if (!c)
        return WSS_ERR_NOMEM;
    c->s = *s;
    c->nobj = nobj;
    size_t n = nobj > 0 ? (size_t)nobj : 1;
    c->opt = calloc(n * (size_t)s->max_options, sizeof *c->opt);
    c->nopt = calloc(n, sizeof *c->nopt);
    c->prev_level = malloc(n * sizeof *c->prev_level);
    c->prev_eps = calloc(n, sizeof *c->prev_eps);
    c->prev_idx = calloc(n, sizeof *c->prev_idx);
    c->alt = calloc(n, sizeof *c->alt);
    c->lists = calloc(n, sizeof *c->lists);
    c->fixed = calloc(n, sizeof *c->fixed);
    if (!c->fixed || !c->opt || !c->nopt || !c->prev_level || !c->prev_eps || !c->prev_idx || !c->alt ||
        !c->lists) {
        wss_controller_close(c);
        return WSS_ERR_NOMEM;
    }
    for (int i = 0; i < nobj; i++) {
        c->prev_level[i] = -1;
        c->fixed[i] = s->fixed_levels ? s->fixed_levels[i] : s->fixed_level;
    }
    c->s.fixed_levels = NULL; /* not kept: the caller owns it */
    c->react_level = s->react_start;
    c->max_level = WSS_MAX_LEVELS; /* until the first frame's options say */
    *out = c;
    return 0;
}

void wss_controller_close(WssController *c)
{
    if (!c)
        return;
    free(c->opt), free(c->nopt), free(c->prev_level), free(c->prev_eps);
    free(c->prev_idx), free(c->alt), free(c->lists), free(c->fixed);
    free(c);
}

double wss_knapsack_greedy(const WssOptionList *lists, int n, double capacity_ms, int *choice)
{
    double q = 0, left = capacity_ms;
    for (int i = 0; i < n; i++) {
        choice[i] = lists[i].n > 0 ? 0 : -1;
        if (lists[i].n > 0) {
            q += lists[i].opt[0].quality;
            left -= lists[i].opt[0].cost_ms;
        }
    }
    for (;;) {
        int bi = -1, bj = -1;
        double best = 0, best_dq = 0;
        for (int i = 0; i < n; i++) {
            if (choice[i] < 0)
                continue;
            const WssOption *cur = &lists[i].opt[choice[i]];
            for (int j = choice[i] + 1; j < lists[i].n; j++) {
                const WssOption *o = &lists[i].opt[j];
                double dq = o->quality - cur->quality, dc = o->cost_ms - cur->cost_ms;
                if (dq <= 0 || dc > left)
                    continue;
                double ratio = dc > 0 ? dq / dc : INFINITY;
                if (bi < 0 || ratio > best || (ratio == best && dq > best_dq))
                    bi = i, bj = j, best = ratio, best_dq = dq;
            }
        }
        if (bi < 0)
            break;
        left -= lists[bi].opt[bj].cost_ms - lists[bi].opt[choice[bi]].cost_ms;
        q += best_dq;
        choice[bi] = bj;
    }
    /* The greedy walk stops at the first upgrade that does not fit, which can
     * leave much of the capacity unused when levels cost 4x each other; pairs
     * of changes (one object down, another up) that fit and raise the quality
     * are then taken, the best first, until none is left. */
    /* Per object k and round: the most quality any of its options adds to
     * its current one, and the least cost change; a partner k whose best
     * cannot lift the pair above the best found so far, or whose cheapest
     * cannot make it fit, is skipped without visiting its options (exact:
     * the skipped pairs fail the test below; the slack covers the rounding
     * of a sum taken in another order). Objects beyond PAIR_BOUND_MAX are
     * visited in full. */
    enum { PAIR_BOUND_MAX = 64 };
    double gain[PAIR_BOUND_MAX], cheap[PAIR_BOUND_MAX];
    const int bounded = n <= PAIR_BOUND_MAX;
    for (int round = 0; round < 4 * n + 4; round++) {
        int bi = -1, bj = -1, bk = -1, bl = -1;
        double best_dq = 1e-12;
        for (int k = 0; k < n && bounded; k++) {
            gain[k] = -INFINITY, cheap[k] = INFINITY;
            if (choice[k] < 0)
                continue;
            const WssOption *ck = &lists[k].opt[choice[k]];
            for (int l = 0; l < lists[k].n; l++) {
                const double dq = lists[k].opt[l].quality - ck->quality;
                const double dc = lists[k].opt[l].cost_ms - ck->cost_ms;
                gain[k] = dq > gain[k] ? dq : gain[k];
                cheap[k] = dc < cheap[k] ? dc : cheap[k];
            }
        }
        /* the two largest gains and the two least cost changes over the
         * objects, for the best partner of i other than i itself */
        int g1 = -1, c1 = -1;
        double g2 = -INFINITY, c2 = INFINITY;
        for (int k = 0; k < n && bounded; k++) {
            if (choice[k] < 0)
                continue;
            if (g1 < 0 || gain[k] > gain[g1]) {
                g2 = g1 < 0 ? g2 : gain[g1];
                g1 = k;
            } else if (gain[k] > g2) {
                g2 = gain[k];
            }
            if (c1 < 0 || cheap[k] < cheap[c1]) {
                c2 = c1 < 0 ? c2 : cheap[c1];
                c1 = k;
            } else if (cheap[k] < c2) {
                c2 = cheap[k];
            }
        }
        for (int i = 0; i < n; i++) {
            if (choice[i] < 0)
                continue;
            const WssOption *ci = &lists[i].opt[choice[i]];
            const double gi = bounded ? (i == g1 ? g2 : g1 >= 0 ? gain[g1] : -INFINITY) : 0;
            const double ki = bounded ? (i == c1 ? c2 : c1 >= 0 ? cheap[c1] : INFINITY) : 0;
            for (int j = 0; j < lists[i].n; j++) {
                double dqi = lists[i].opt[j].quality - ci->quality;
                double dci = lists[i].opt[j].cost_ms - ci->cost_ms;
                if (bounded) {
                    const double sq = 1e-9 * (fabs(dqi) + fabs(gi) + fabs(best_dq));
                    const double sc = 1e-9 * (fabs(dci) + fabs(ki) + fabs(left));
                    if (dqi + gi < best_dq - sq || dci + ki > left + sc)
                        continue;
                }
                for (int k = 0; k < n; k++) {
                    if (k == i || choice[k] < 0)
                        continue;
                    if (bounded) {
                        const double sq = 1e-9 * (fabs(dqi) + fabs(gain[k]) + fabs(best_dq));
                        const double sc = 1e-9 * (fabs(dci) + fabs(cheap[k]) + fabs(left));
                        if (dqi + gain[k] < best_dq - sq || dci + cheap[k] > left + sc)
                            continue;
                    }
                    const WssOption *ck = &lists[k].opt[choice[k]];
                    for (int l = 0; l < lists[k].n; l++) {
                        double dq = dqi + lists[k].opt[l].quality - ck->quality;
                        double dc = dci + lists[k].opt[l].cost_ms - ck->cost_ms;
                        if (dq > best_dq && dc <= left)
                            bi = i, bj = j, bk = k, bl = l, best_dq = dq;
                    }
                }
            }
        }
        if (bi < 0)
            break;
        left -= lists[bi].opt[bj].cost_ms - lists[bi].opt[choice[bi]].cost_ms;
        left -= lists[bk].opt[bl].cost_ms - lists[bk].opt[choice[bk]].cost_ms;
        q += best_dq;
        choice[bi] = bj, choice[bk] = bl;
    }
    return q;
}

/* The option of list l closest to `level` from below (eps_t 1 preferred; of
 * equals, the first, i.e. the cheapest in a list sorted by cost), or 0 when
 * none is at or below it. The first option is not taken as the start: in a
 * non-uniform list it may be a higher level's (the base mesh at level L and
 * eps_t 0 can price below level 0 itself). */
static int option_at_level(const WssOptionList *l, int level)
{
    int best = -1;
    for (int j = 0; j < l->n; j++)
        if (l->opt[j].level <= level &&
            (best < 0 || l->opt[j].level > l->opt[best].level ||
             (l->opt[j].level == l->opt[best].level && l->opt[j].eps_t > l->opt[best].eps_t)))
            best = j;
    return best < 0 ? 0 : best;
}

static void totals(const WssOptionList *lists, int n, const int *choice, double *cost,
                   double *quality)
{
    *cost = 0;
    if (quality)
        *quality = 0;
    for (int i = 0; i < n; i++)
        if (choice[i] >= 0) {
            *cost += lists[i].opt[choice[i]].cost_ms;
            if (quality)
                *quality += lists[i].opt[choice[i]].quality;
        }
}

/* The qualities of two choices summed over the objects where they differ. */
static void changed_quality(const WssOptionList *lists, int n, const int *a, const int *b, double *qa,
                            double *qb)
{
    *qa = 0, *qb = 0;
    for (int i = 0; i < n; i++)
        if (a[i] != b[i]) {
            *qa += a[i] >= 0 ? lists[i].opt[a[i]].quality : 0;
            *qb += b[i] >= 0 ? lists[i].opt[b[i]].quality : 0;
        }
}

/* The safety margin (a factor >= 1 on the prediction): the margin_quantile
 * of the last margin_frames ratios measured / predicted, once 8 frames are
 * known. The controller then fills budget / margin, so that a frame the model
 * under-predicts as much as the recent ones' upper quartile still fits; the
 * ratios are of the whole prediction, so the estimator's error, the model's
 * and the machine's noise all count. */
static double margin(const WssController *c)
{
    if (c->s.margin_fixed > 0)
        return c->s.margin_fixed; /* frozen: the measured ratios are not read */
    if (!(c->s.margin_quantile > 0) || c->nratio < 8)
        return 1.0;
    double v[WSS_MARGIN_MAX_FRAMES];
    int n = c->nratio;
    memcpy(v, c->ratio, (size_t)n * sizeof v[0]);
    /* insertion sort: at most WSS_MARGIN_MAX_FRAMES values */
    for (int i = 1; i < n; i++) {
        double x = v[i];
        int j = i - 1;
        for (; j >= 0 && v[j] > x; j--)
            v[j + 1] = v[j];
        v[j + 1] = x;
    }
    double pos = c->s.margin_quantile * (n - 1);
    int i = (int)pos;
    double q = i + 1 < n ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v[n - 1];
    return q > 1.0 ? q : 1.0;
}

int wss_controller_choose(WssController *c, WssOptionsFn options, void *user,
                          const int *present, double tfixed_ms, double overhead_ms,
                          int *choice, WssChoice *info)
{
    const int max = c->s.max_options;
    int top = 0;
    for (int i = 0; i < c->nobj; i++) {
        c->nopt[i] = 0;
        if (present && !present[i])
            continue;
        int n = options(user, i, c->opt + (size_t)i * max, max);
        if (n < 0)
            return n;
        if (n == 0 || n > max)
            return WSS_ERR_INVAL;
        c->nopt[i] = n;
        for (int j = 0; j < n; j++)
            if (c->opt[(size_t)i * max + j].level > top)
                top = c->opt[(size_t)i * max + j].level;
    }
    for (int i = 0; i < c->nobj; i++)
        if (c->nopt[i]) {
            c->max_level = top;
            break;
        }
    for (int i = 0; i < c->nobj; i++)
        c->lists[i] = (WssOptionList){ c->nopt[i], c->opt + (size_t)i * max };

    WssChoice ci = { 0 };
    ci.margin = c->s.kind == WSS_CONTROL_PREDICTIVE ? margin(c) : 1.0;
    ci.capacity_ms = c->s.budget_ms / ci.margin - tfixed_ms - overhead_ms;
    if (c->s.kind == WSS_CONTROL_FIXED || c->s.kind == WSS_CONTROL_REACTIVE) {
        for (int i = 0; i < c->nobj; i++) {
            int level = c->s.kind == WSS_CONTROL_FIXED ? c->fixed[i] : c->react_level;
            choice[i] = c->nopt[i] ? option_at_level(&c->lists[i], level) : -1;
        }
    } else {
        /* the last frame's choice, objects new to the frame at their cheapest */
        int have_prev = 0;
        for (int i = 0; i < c->nobj; i++) {
            c->prev_idx[i] = -1;
            if (!c->nopt[i])
                continue;
            c->prev_idx[i] = 0;
            for (int j = 0; j < c->nopt[i]; j++)
                if (c->lists[i].opt[j].level == c->prev_level[i] &&
                    c->lists[i].opt[j].eps_t == c->prev_eps[i]) {
                    c->prev_idx[i] = j;
                    have_prev = 1;
                }
        }
        double pcost = 0;
        totals(c->lists, c->nobj, c->prev_idx, &pcost, NULL);
        if (have_prev && pcost <= ci.capacity_ms) {
            /* it still fits: leave it only for a clear gain that fits with room
             * to spare, so that a cost hovering at the budget does not toggle a
             * level every frame */
            double h = c->s.hysteresis;
            wss_knapsack_greedy(c->lists, c->nobj, ci.capacity_ms * (1 - h), c->alt);
            /* the gain is judged on the objects whose choice changes: on the
             * frame's total, one object of a large on-screen quality (house:
             * two walls at 5e5, thirteen objects at 1e2-1e3) would hide every
             * other object's gain inside the band and hold them at their
             * cheapest for hundreds of frames */
            double qold = 0, qnew = 0;
            changed_quality(c->lists, c->nobj, c->prev_idx, c->alt, &qold, &qnew);
            if (qnew >= (1 + h) * qold && qnew > qold) {
                memcpy(choice, c->alt, (size_t)c->nobj * sizeof *choice);
            } else {
                memcpy(choice, c->prev_idx, (size_t)c->nobj * sizeof *choice);
                ci.kept = 1;
            }
        } else {
            wss_knapsack_greedy(c->lists, c->nobj, ci.capacity_ms, choice);
        }
    }
    double cost, q;
    totals(c->lists, c->nobj, choice, &cost, &q);
    ci.predicted_ms = tfixed_ms + cost;
    ci.quality = q;
    c->expected = ci.predicted_ms + overhead_ms;
    for (int i = 0; i < c->nobj; i++)
        if (choice[i] >= 0) {
            c->prev_level[i] = c->lists[i].opt[choice[i]].level;
            c->prev_eps[i] = c->lists[i].opt[choice[i]].eps_t;
        } else {
            c->prev_level[i] = -1;
        }
    if (info)
        *info = ci;
    return 0;
}

WssOptionList wss_controller_options(const WssController *c, int i)
{
    return c->lists[i];
}

void wss_controller_feedback(WssController *c, double measured_ms)
{
    if (c->s.kind == WSS_CONTROL_PREDICTIVE) {
        if (c->expected > 0 && measured_ms > 0 && isfinite(measured_ms)) {
            int cap = c->s.margin_frames;
            c->ratio[c->head] = measured_ms / c->expected;
            c->head = (c->head + 1) % cap;
            c->nratio += c->nratio < cap;
        }
        c->expected = 0; /* one ratio per choice */
        return;
    }
    if (c->s.kind != WSS_CONTROL_REACTIVE)
        return;
    if (measured_ms > c->s.react_down * c->s.budget_ms) {
        if (c->react_level > 0)
            c->react_level--;
        c->react_good = 0;
    } else if (measured_ms < c->s.react_up * c->s.budget_ms) {
        if (++c->react_good >= c->s.react_hold) {
            if (c->react_level < c->max_level)
                c->react_level++;
            c->react_good = 0;
        }
    } else {
        c->react_good = 0;
    }
}

int wss_controller_reactive_level(const WssController *c) { return c->react_level; }
