/* Robust least squares for the calibration of section 4.3 (Tack et al. 2004):
 * weighted normal equations on column-scaled regressors (Cholesky), standard
 * errors from the residual variance, and iterated rejection of samples beyond
 * a multiple of the median-absolute-deviation sigma (Rousseeuw and Croux 1993). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wss_control.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double wss_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Solves A x = b (k x k symmetric positive definite) in place by Cholesky;
 * inv receives A^-1. Returns -1 when A is not positive definite. */
static int cholesky_solve(int k, double A[WSS_FIT_MAX][WSS_FIT_MAX], double b[WSS_FIT_MAX],
                          double inv[WSS_FIT_MAX][WSS_FIT_MAX])
{
    double L[WSS_FIT_MAX][WSS_FIT_MAX] = { { 0 } };
    for (int i = 0; i < k; i++)
        for (int j = 0; j <= i; j++) {
            double s = A[i][j];
            for (int p = 0; p < j; p++)
                s -= L[i][p] * L[j][p];
            if (i == j) {
                if (!(s > 1e-12 * (A[i][i] > 0 ? A[i][i] : 1)))
                    return -1;
                L[i][i] = sqrt(s);
            } else {
                L[i][j] = s / L[j][j];
            }
        }
    /* columns of the inverse, then the solution */
    for (int c = 0; c <= k; c++) {
        double z[WSS_FIT_MAX], x[WSS_FIT_MAX];
        for (int i = 0; i < k; i++) {
            double s = c < k ? (i == c) : b[i];
            for (int p = 0; p < i; p++)
                s -= L[i][p] * z[p];
            z[i] = s / L[i][i];
        }
        for (int i = k - 1; i >= 0; i--) {
            double s = z[i];
            for (int p = i + 1; p < k; p++)
                s -= L[p][i] * x[p];
            x[i] = s / L[i][i];
        }
        for (int i = 0; i < k; i++) {
            if (c < k)
                inv[i][c] = x[i];
            else
                b[i] = x[i];
        }
    }
    return 0;
}

/* One weighted fit over the samples with keep[i] set. */
static int fit_once(int n, int k, const double *X, const double *y, const double *ref,
                    const double *w, const unsigned char *keep, WssFit *f)
{
    double scale[WSS_FIT_MAX];
    for (int j = 0; j < k; j++) {
        scale[j] = 0;
        for (int i = 0; i < n; i++)
            if (keep[i] && fabs(X[i * k + j]) > scale[j])
                scale[j] = fabs(X[i * k + j]);
        if (scale[j] == 0)
            return WSS_ERR_INVAL;
    }
    double A[WSS_FIT_MAX][WSS_FIT_MAX] = { { 0 } }, b[WSS_FIT_MAX] = { 0 };
    double inv[WSS_FIT_MAX][WSS_FIT_MAX];
    int used = 0;
    double sw = 0, swy = 0;
    for (int i = 0; i < n; i++) {
        if (!keep[i])
            continue;
        used++;
        for (int j = 0; j < k; j++) {
            double xj = X[i * k + j] / scale[j];
            b[j] += w[i] * xj * y[i];
            for (int l = 0; l <= j; l++)
                A[j][l] += w[i] * xj * X[i * k + l] / scale[l];
        }
        sw += w[i];
        swy += w[i] * y[i];
    }
    if (used <= k)
        return WSS_ERR_INVAL;
    for (int j = 0; j < k; j++)
        for (int l = j + 1; l < k; l++)
            A[j][l] = A[l][j];
    if (cholesky_solve(k, A, b, inv))
        return WSS_ERR_INVAL;
    double ybar = swy / sw, ss_res = 0, ss_tot = 0, rr = 0, rmax = 0;
    for (int i = 0; i < n; i++) {
        if (!keep[i])
            continue;
        double pred = 0;
        for (int j = 0; j < k; j++)
            pred += b[j] / scale[j] * X[i * k + j];
        double r = y[i] - pred;
        ss_res += w[i] * r * r;
        ss_tot += w[i] * (y[i] - ybar) * (y[i] - ybar);
        double d = ref ? ref[i] : y[i];
        double rel = d != 0 ? r / d : r;
        rr += rel * rel;
        rmax = fabs(rel) > rmax ? fabs(rel) : rmax;
    }
    double s2 = ss_res / (used - k);
    f->k = k, f->n = n, f->used = used;
    for (int j = 0; j < k; j++) {
        f->coef[j] = b[j] / scale[j];
        f->se[j] = sqrt(s2 * inv[j][j]) / scale[j];
    }
    f->r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 1.0;
    f->resid_rms = sqrt(rr / used);
    f->resid_max = rmax;
    return 0;
}

int wss_fit_linear(int n, int k, const double *X, const double *y, const double *ref,
                   double reject, WssFit *out)
{
    memset(out, 0, sizeof *out);
    if (n <= k || k < 1 || k > WSS_FIT_MAX)
        return WSS_ERR_INVAL;
    double *w = malloc((size_t)n * sizeof *w), *res = malloc((size_t)n * sizeof *res);
    unsigned char *keep = malloc((size_t)n);
    if (!w || !res || !keep) {
        free(w), free(res), free(keep);
        return WSS_ERR_NOMEM;
    }
    for (int i = 0; i < n; i++) {
        w[i] = ref ? (ref[i] != 0 ? 1.0 / (ref[i] * ref[i]) : 0.0) : 1.0;
        keep[i] = w[i] > 0;
    }
    int err = fit_once(n, k, X, y, ref, w, keep, out);
    for (int round = 0; !err && reject > 0 && round < 3; round++) {
        int m = 0;
        for (int i = 0; i < n; i++) {
            if (!keep[i])
                continue;
            double pred = 0;
            for (int j = 0; j < k; j++)
                pred += out->coef[j] * X[i * k + j];
            res[m++] = fabs(y[i] - pred) * sqrt(w[i]);
        }
        double *tmp = malloc((size_t)m * sizeof *tmp);
        if (!tmp)
            break;
        memcpy(tmp, res, (size_t)m * sizeof *tmp);
        double sigma = 1.4826 * wss_median(tmp, m);
        free(tmp);
        if (!(sigma > 0))
            break;
        int dropped = 0, idx = 0, left = 0;
        for (int i = 0; i < n; i++) {
            if (!keep[i])
                continue;
            if (res[idx++] > reject * sigma) {
                keep[i] = 0;
                dropped++;
            } else {
                left++;
            }
        }
        if (!dropped || left <= k + 1) {
            if (dropped) /* too few left: keep everything as it was */
                for (int i = 0; i < n; i++)
                    keep[i] = w[i] > 0;
            break;
        }
        WssFit f;
        if (fit_once(n, k, X, y, ref, w, keep, &f))
            break;
        *out = f;
    }
    free(w), free(res), free(keep);
    return err;
}

int wss_fit_nonneg(int n, int k, const double *X, const double *y, const double *ref,
                   double reject, unsigned nonneg, WssFit *out)
{
    int err = wss_fit_linear(n, k, X, y, ref, reject, out);
    if (err)
        return err;
    WssFit full = *out;
    double *Xr = malloc((size_t)n * (size_t)k * sizeof *Xr);
    if (!Xr)
        return WSS_ERR_NOMEM;
    unsigned zeroed = 0;
    for (;;) {
        /* the most negative constrained coefficient of the current fit */
        int worst = -1;
        for (int j = 0; j < k; j++)
            if ((nonneg >> j & 1u) && !(zeroed >> j & 1u) && out->coef[j] < 0 &&
                (worst < 0 || out->coef[j] < out->coef[worst]))
                worst = j;
        if (worst < 0)
            break;
        zeroed |= 1u << worst;
        int col[WSS_FIT_MAX], kr = 0;
        for (int j = 0; j < k; j++)
            if (!(zeroed >> j & 1u))
                col[kr++] = j;
        WssFit f;
        if (kr == 0) {
            /* every coefficient held at 0: the prediction is 0 */
            memset(out, 0, sizeof *out);
            out->k = k, out->n = n, out->used = full.used;
            break;
        }
        for (int i = 0; i < n; i++)
            for (int c = 0; c < kr; c++)
                Xr[i * kr + c] = X[i * k + col[c]];
        err = wss_fit_linear(n, kr, Xr, y, ref, reject, &f);
        if (err)
            break;
        memset(out->coef, 0, sizeof out->coef);
        memset(out->se, 0, sizeof out->se);
        for (int c = 0; c < kr; c++)
            out->coef[col[c]] = f.coef[c], out->se[col[c]] = f.se[c];
        out->k = k, out->n = f.n, out->used = f.used;
        out->r2 = f.r2, out->resid_rms = f.resid_rms, out->resid_max = f.resid_max;
    }
    free(Xr);
    if (err) {
        memset(out, 0, sizeof *out);
        return err;
    }
    for (int j = 0; j < k; j++)
        if (zeroed >> j & 1u)
            out->coef[j] = 0, out->se[j] = full.se[j];
    out->zeroed = zeroed;
    return 0;
}
