/* Online refinement of Equation 1's constants (Tack et al. 2004, section
 * 4.1; the paper calibrates once, section 4.3). Calibration frames and a
 * scene's frames run under different conditions (load on a shared machine,
 * caches, triangle shapes), so after each drawn frame the renderer's exact
 * counters of that frame and its measured time refine the constants used to
 * predict the next one. The prediction stays predictive: a frame is predicted
 * from updates of earlier frames only.
 *
 * Parametrisation: Equation 1 is linear in its constants, t = sum_i x_i c_i.
 * With c_i = f_i c0_i (c0: the calibrated value) it is linear in the factors
 * f_i with regressors z_i = x_i c0_i (milliseconds each term costs at the
 * calibrated value), and the prior is f = 1 for every constant whatever its
 * magnitude. The factors minimise
 *   sum_k lambda^(K-k) ((z_k . f - y_k) / y_k)^2 + rho |f - 1|^2,   f >= 0
 * (recursive weighted least squares with exponential forgetting: A and b are
 * the forgotten normal equations, updated in O(d^2) per frame; the ridge term
 * is not forgotten, so a constant the recent frames do not excite stays at its
 * calibrated value instead of drifting). The non-negativity is kept by an
 * active set: a factor the unconstrained solution drives below 0 is fixed at
 * 0 and the others solved again (Lawson and Hanson's NNLS idea, on a system
 * small enough to re-solve).
 *
 * On top of the constants, the residual's persistence: on a shared machine
 * the same workload takes 5.5 ms for some frames and 7.5 ms for the next
 * ten (other processes' use of caches and memory), which no constant of
 * Equation 1 can follow within a frame or two. The log residual
 * r_k = ln(y_k / t_k) of each frame (t_k: its prediction from its own
 * counters, before its update; or, given the prediction the frame was
 * controlled with, that one without the persistence's factor, so that the
 * estimator's lasting errors are carried too) is an AR(1) series; the next
 * frame is predicted as t exp(g r_k) with g the series' lag-1 autocorrelation
 * sum r_k r_(k-1) / sum r_(k-1)^2, forgotten like the normal equations and
 * kept in [0, 1] (independent noise gives g near 0: nothing carried; a
 * lasting slowdown gives g near 1). Still predictive: r_k is frame k's,
 * known before frame k + 1 is drawn. An outlier frame's residual (clamped,
 * or jumping with a change of the workload's class: see
 * WssModelOnline.outliers) is skipped (the series goes on from the frame
 * before it), since the AR(1) view holds for the machine's state, which
 * lasts, not for one frame's odd workload. */
#include <math.h>
#include <string.h>

#include "wss_control.h"

#define D WSS_ONLINE_PARAMS

enum { P_TFIXED, P_TMP, P_TVL, P_TL, P_TVL1 };

static int mode_index(const WssDeviceProfile *p, const WssWorkload *w)
{
    /* the same fallback as wss_model_object_ms */
    return (unsigned)w->mode < WSS_MODE_COUNT && p->have_mode[w->mode] ? (int)w->mode
                                                                      : WSS_MODE_SMOOTH;
}

/* z: the regressors of a frame of n objects (each term's time at the prior's
 * constants, the profile's scale included), mirroring wss_model_object_ms. */
static void regressors(const WssDeviceProfile *p, const WssWorkload *w, int n, double z[D])
{
    memset(z, 0, D * sizeof z[0]);
    double sc = p->scale > 0 ? p->scale : 1.0;
    z[P_TFIXED] = p->tfixed.value;
    for (int i = 0; i < n; i++) {
        const WssWorkload *o = &w[i];
        if (o->rejected)
            continue;
        z[P_TMP] += (o->V + o->Vc) * p->tmp.value;
        double lf = o->light_fast < 0 ? 0 : o->light_fast > 1 ? 1 : o->light_fast;
        double lit = (1.0 - o->pclipped) * o->V;
        /* without a fast-path constant the fast path is charged the general one */
        double gen = p->tvl1.value != 0.0 ? (1.0 - lf) * lit : lit;
        z[P_TVL] += gen * p->tvl.value;
        z[P_TL] += gen * o->L * o->pshaded * p->tl.value;
        if (p->tvl1.value != 0.0)
            z[P_TVL1] += lf * lit * p->tvl1.value;
        int md = mode_index(p, o), m = WSS_ONLINE_SHARED + WSS_ONLINE_PER_MODE * md;
        z[m + 0] += (1.0 - o->pculled) * (o->F + o->Fc) * p->trf[md].value;
        z[m + 1] += o->Fd * p->trd[md].value;
        z[m + 2] += o->S * p->trs[md].value;
        z[m + 3] += o->Sd * p->trn[md].value;
        z[m + 4] += o->P * p->trp[md].value;
    }
    for (int j = 0; j < D; j++)
        z[j] *= sc;
}

/* Solves (A + rho I) f = b + rho 1 over the free factors (the fixed ones are
 * 0) by Cholesky; returns 0, or -1 when not positive definite (cannot happen
 * with rho > 0, kept as a guard). */
static int solve_free(const WssModelOnline *o, const int *fixed, double f[D])
{
    /* a factor no frame has excited (its regressor was always 0) is the
     * prior's exactly, without a round-off of the solve */
    int idx[D], k = 0;
    for (int j = 0; j < D; j++)
        if (!fixed[j] && o->A[j * D + j] > 0)
            idx[k++] = j;
    double L[D * D], y[D];
    for (int a = 0; a < k; a++) {
        for (int c = 0; c <= a; c++) {
            double s = o->A[idx[a] * D + idx[c]] + (a == c ? o->rho : 0.0);
            for (int q = 0; q < c; q++)
                s -= L[a * D + q] * L[c * D + q];
            if (a == c) {
                if (!(s > 0))
                    return -1;
                L[a * D + a] = sqrt(s);
            } else {
                L[a * D + c] = s / L[c * D + c];
            }
        }
    }
    for (int a = 0; a < k; a++) {
        double s = o->b[idx[a]] + o->rho;
        for (int q = 0; q < a; q++)
            s -= L[a * D + q] * y[q];
        y[a] = s / L[a * D + a];
    }
    for (int a = k - 1; a >= 0; a--) {
        double s = y[a];
        for (int q = a + 1; q < k; q++)
            s -= L[q * D + a] * y[q];
        y[a] = s / L[a * D + a];
    }
    for (int j = 0; j < D; j++)
        f[j] = fixed[j] ? 0.0 : 1.0;
    for (int a = 0; a < k; a++)
        f[idx[a]] = y[a];
    return 0;
}

void wss_model_online_init(WssModelOnline *o, const WssDeviceProfile *p)
{
    memset(o, 0, sizeof *o);
    o->prior = *p;
    o->lambda = 0.98;
    o->rho = 0.2;
    for (int j = 0; j < D; j++)
        o->factor[j] = 1.0;
    o->persist = 1;
    o->outliers = 1;
}

/* The constants' prediction, without the residual's persistence. */
static double predict_constants(const WssModelOnline *o, const double z[D])
{
    double t = 0.0;
    for (int j = 0; j < D; j++)
        t += z[j] * o->factor[j];
    return t;
}

/* The factor the last residual carries into the next prediction. */
static double persist_factor(const WssModelOnline *o)
{
    return o->persist ? exp(o->gain * o->resid) : 1.0;
}

double wss_model_online_predict(const WssModelOnline *o, const WssWorkload *w, int n)
{
    double z[D];
    regressors(&o->prior, w, n, z);
    return predict_constants(o, z) * persist_factor(o);
}

/* The shares of a frame's predicted time (regressors z at factors f) in
 * Tfixed, the vertex terms, set-up, spans and pixels: its workload's class. */
static void time_shares(const WssModelOnline *o, const double z[D], double sh[5])
{
    double t = 0;
    memset(sh, 0, 5 * sizeof sh[0]);
    for (int j = 0; j < D; j++) {
        double c = z[j] * o->factor[j];
        int g = j == P_TFIXED ? 0 : j < WSS_ONLINE_SHARED ? 1 : 0;
        if (j >= WSS_ONLINE_SHARED) {
            int k = (j - WSS_ONLINE_SHARED) % WSS_ONLINE_PER_MODE; /* TRF TRD TRS TRN TRP */
            g = k < 2 ? 2 : k < 4 ? 3 : 4;
        }
        sh[g] += c, t += c;
    }
    for (int g = 0; g < 5; g++)
        sh[g] = t > 0 ? sh[g] / t : 0;
}

/* Takes frame k's log residual into the AR(1) state (see the top); z: its
 * regressors, for its class. */
static void update_persistence(WssModelOnline *o, double t, double y, double lam,
                               const double z[D])
{
    if (!(t > 0))
        return;
    double r = log(y / t);
    int clamped = r > 0.5 ? 1 : r < -0.5 ? -1 : 0;
    r = r > 0.5 ? 0.5 : r < -0.5 ? -0.5 : r; /* one preempted frame stays one */
    double sh[5], moved = 0;
    time_shares(o, z, sh);
    for (int g = 0; g < 5; g++)
        moved += fabs(sh[g] - o->share[g]);
    /* a class change alone is not enough: a slowdown of the machine shows
     * the same residual on another workload, and is carried */
    int jumped = fabs(r - o->last_r) > 0.15;
    int outlier = o->outliers && o->frames >= 1 &&
                  ((clamped && clamped != o->clamped) || (moved > 0.5 && jumped));
    memcpy(o->share, sh, sizeof sh);
    o->clamped = clamped;
    o->last_r = r;
    if (outlier)
        return; /* skipped: the state before it carries on to the next frame */
    if (o->frames >= 1) {
        /* pairs (r_(k-1), r_k): the first frame has no predecessor */
        o->r_xy = lam * o->r_xy + o->resid * r;
        o->r_xx = lam * o->r_xx + o->resid * o->resid;
    }
    o->resid = r;
    /* a small floor under r_xx (residuals of 1%, a few frames' worth) keeps
     * g at 0 until the series has shown its correlation */
    double g = o->r_xy / (o->r_xx + 4e-4);
    o->gain = g < 0 ? 0 : g > 1 ? 1 : g;
}

void wss_model_online_update(WssModelOnline *o, const WssWorkload *w, int n, double measured_ms)
{
    wss_model_online_update_predicted(o, w, n, measured_ms, 0.0);
}

void wss_model_online_update_predicted(WssModelOnline *o, const WssWorkload *w, int n,
                                       double measured_ms, double predicted_ms)
{
    if (!(measured_ms > 0) || !isfinite(measured_ms))
        return;
    double z[D];
    regressors(&o->prior, w, n, z);
    double wt = 1.0 / (measured_ms * measured_ms);
    double lam = o->lambda > 0 && o->lambda <= 1 ? o->lambda : 0.98;
    /* the residual of the prediction before the persistence's own factor */
    double t = predicted_ms > 0 && isfinite(predicted_ms) ? predicted_ms / persist_factor(o)
                                                          : predict_constants(o, z);
    update_persistence(o, t, measured_ms, lam, z);
    for (int a = 0; a < D; a++) {
        o->b[a] = lam * o->b[a] + wt * z[a] * measured_ms;
        for (int c = 0; c < D; c++)
            o->A[a * D + c] = lam * o->A[a * D + c] + wt * z[a] * z[c];
    }
    o->frames++;
    if (!(o->rho > 0))
        o->rho = 0.2;
    /* active set: fix the most negative factor at 0 and solve again, until
     * none is negative (at most D rounds) */
    int fixed[D] = { 0 };
    double f[D];
    for (int round = 0; round < D; round++) {
        if (solve_free(o, fixed, f))
            return; /* keep the previous factors */
        int worst = -1;
        for (int j = 0; j < D; j++)
            if (!fixed[j] && f[j] < 0 && (worst < 0 || f[j] < f[worst]))
                worst = j;
        if (worst < 0)
            break;
        fixed[worst] = 1;
    }
    for (int j = 0; j < D; j++)
        o->factor[j] = f[j] > 0 ? f[j] : 0.0;
}

void wss_model_online_profile(const WssModelOnline *o, WssDeviceProfile *out)
{
    *out = o->prior;
    out->scale = (o->prior.scale > 0 ? o->prior.scale : 1.0) * persist_factor(o);
    out->tfixed.value *= o->factor[P_TFIXED];
    out->tmp.value *= o->factor[P_TMP];
    out->tvl.value *= o->factor[P_TVL];
    out->tl.value *= o->factor[P_TL];
    out->tvl1.value *= o->factor[P_TVL1];
    for (int m = 0; m < WSS_MODE_COUNT; m++) {
        const double *f = &o->factor[WSS_ONLINE_SHARED + WSS_ONLINE_PER_MODE * m];
        out->trf[m].value *= f[0];
        out->trd[m].value *= f[1];
        out->trs[m].value *= f[2];
        out->trn[m].value *= f[3];
        out->trp[m].value *= f[4];
    }
}
